/* render.c: `burnish bench render FILE`: the frame time of the runtime's
 * metal shading on llvmpipe through OSMesa: the core PBR baseline (Schlick +
 * one environment lookup), + the fitted (Lazanyi) Fresnel, + box projection,
 * + the localized search at linear {8, 16, 32} x secant {0, 1, 2, 4}, the
 * glossy paths (Thesis III: clusters 6 x {4, 8, 16}^2, the prefiltered split
 * sum), the full metal shading of the level (the frame's defaults: every
 * method where it applies); then a second block (its own baseline, the
 * framing of --vpl-fill) with the metal lit by the VPLs (Thesis IV) at 256,
 * 1024, 4096 VPLs without visibility, with Ward's and with the roulette's
 * priority visibility, their share of visibility tests skipped (counted on
 * the GPU), and the static scene's VPL term; each as a ratio to the baseline
 * measured in the same block.
 *
 * Timing: a frame is bn_rt_render_frame (the HDR pass and the present pass)
 * followed by glFinish (bn_rt_swap on OSMesa), wall clock (CLOCK_MONOTONIC).
 * Every configuration's shaders are built first, then every configuration
 * renders --warmup untimed frames, then --frames rounds each render one
 * timed frame of every configuration in turn (round robin), so that the
 * machine's drift and the bursts of other processes weigh on all of them
 * alike; the median of a configuration's frames is its time, and its ratio
 * is that median over the baseline's.
 *
 * The camera frames the first dynamic metal so that it covers most of the
 * frame (the bounds' sphere overfills the view by --fill; the coverage is
 * measured with occlusion queries and printed): the table is the cost of the
 * metal shading, with the static scene around it.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bn/bn_atomic.h"
#include "bn/bn_runtime.h"
#include "bn/bn_timer.h"
#include "harness.h"

static const char help[] =
    "usage: burnish bench render FILE.gltf|.glb [options]\n"
    "\n"
    "Median frame time of the dynamic metals' shading on llvmpipe (OSMesa), for\n"
    "the core PBR baseline (Schlick + one environment lookup), the fitted Fresnel,\n"
    "box projection, the localized search at linear {8, 16, 32} x secant\n"
    "{0, 1, 2, 4}, the clusters at 6 x {4, 8, 16}^2 lights, the prefiltered split\n"
    "sum (a probe with a GGX chain: bake --specular 1), the full metal shading of\n"
    "the level (the defaults), and, for a level with VPLs (bake --static-gi), the\n"
    "metal lit by 256 / 1024 / 4096 VPLs without and with priority visibility\n"
    "(Ward, roulette) and the share of visibility tests skipped; each as a ratio\n"
    "to the baseline measured in the same run (the VPL rows in a block of their\n"
    "own, with its own baseline). FILE is a baked level (burnish bake); the\n"
    "camera frames its first dynamic metal unless told otherwise.\n"
    "\n"
    "  --size WxH        frame size (default 512x512)\n"
    "  --frames N        timed frames per configuration (>= 20, default 30)\n"
    "  --warmup N        untimed frames per configuration before (default 3)\n"
    "  --fill F          the first dynamic metal's bounding sphere spans F x the smaller field of\n"
    "                    view (default 1.6: the metal covers most of the frame)\n"
    "  --vpl-fill F      the same for the VPL block (default 0.8: the whole metal in view)\n"
    "  --slow-frames N   timed frames of the slow rows, the clusters and the VPL block (>= 1,\n"
    "                    default 3: such a frame takes seconds on llvmpipe), after 1 warm-up\n"
    "                    frame, interleaved in the first rounds of their block's round robin\n"
    "  --vpl-threshold T the priority threshold tau of Ward and the roulette (default 0.1)\n"
    "  --no-vpl          skip the VPL block\n"
    "  --camera N, --look-at EX,EY,EZ,TX,TY,TZ[,UX,UY,UZ], --yfov DEG\n"
    "                    the camera (default: camera 0's direction, framing the first dynamic metal\n"
    "                    by --fill; --camera N: that camera as it is)\n"
    "  The frames are timed round robin: each round renders one frame of every configuration.\n"
    "  --csv FILE        write the table as CSV\n"
    "  --markdown FILE   write the table as Markdown (docs/runtime.md embeds it)\n"
    "  -q, --quiet       no warnings\n"
    "  -h, --help\n"
    "\n"
    "exit codes: 0 done, 1 usage, 2 the asset cannot be read, 3 the asset is invalid\n"
    "(or has no dynamic metal), 4 an output cannot be written, 5 internal error.\n";

typedef struct config {
    char name[64];
    bn_rt_fresnel fresnel;
    bn_rt_method method;
    int linear, secant; /* 0: not used by the method */
    bn_rt_glossy glossy;
    int face;           /* clusters: the level's face size, 0 the rule's */
    bn_vpl_mode vpl, vpl_static;
    int vpl_count;      /* 0: all */
    int full;           /* the frame's defaults: the full metal shading */
    int block;          /* 0 the metal block, 1 the VPL block */
    int frames;         /* timed frames of this configuration */
    double *t;
    int n;
    double median, min, max, ratio, ratio_min;
    long long active, tested; /* VPL rows: the counters of the metal draws */
    long long cut;            /* VPL rows: fragments whose VPL loop llvmpipe's limit ended early */
} config;

enum {
    O_SIZE = 256, O_FRAMES, O_WARMUP, O_FILL, O_CSV, O_MD, O_VPL_FILL, O_VPL_FRAMES,
    O_VPL_TAU, O_NO_VPL
};

/* The configuration's frame settings. The rows of the first block render
 * no VPL term anywhere (its cost is the VPL block's); the full rows take the
 * frame's defaults for the metals' Fresnel, method and glossy path, and the
 * row's VPL settings (none in the first block, the defaults in the second). */
static void set_config(bn_rt_frame_desc *fd, const config *c)
{
    fd->fresnel = c->fresnel;
    fd->method = c->method;
    fd->linear_steps = c->linear;
    fd->linear_min = 0; /* a fixed count: linear samples per ray */
    fd->secant_steps = c->method == BN_RT_METHOD_LOCALIZED ? (c->secant == 0 ? BN_RT_SECANT_NONE : c->secant) : 0;
    fd->glossy = c->glossy;
    fd->cluster_face = c->face;
    fd->vpl = c->vpl;
    fd->vpl_static = c->vpl_static;
    fd->vpl_count = c->vpl_count;
    if (c->full) {
        fd->fresnel = BN_RT_FRESNEL_DEFAULT;
        fd->method = BN_RT_METHOD_DEFAULT;
        fd->linear_steps = 0;
        fd->secant_steps = 0;
    }
}

static void add(config *cf, int *nc, const char *name, bn_rt_fresnel fresnel, bn_rt_method method, int block)
{
    config *c = &cf[(*nc)++];
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    c->fresnel = fresnel;
    c->method = method;
    c->vpl = c->vpl_static = BN_VPL_OFF;
    c->glossy = BN_RT_GLOSSY_MIRROR; /* the first block's mirror lookups, whatever the metal's roughness */
    c->block = block;
}

/* Frame a first dynamic metal by `fill` (the camera's direction kept). */
static int frame_metal(const bn_rt_asset *a, bn_rt_camera *cam, double fill, double aspect)
{
    int node = bn_rt_asset_first_metal_node(a);
    double mn[3], mx[3];
    if (node < 0 || !bn_rt_asset_node_bounds(a, node, 0.0, mn, mx))
        return 0;
    bn_rt_camera_frame_bounds(cam, mn, mx, fill, aspect);
    return 1;
}

/* The metals' share of the frame (samples passed), and which methods the
 * frame's metal draws ran (I always; II a reflection ray's lookup, III
 * clusters or the split sum, IV VPLs on a metal). */
static bn_result survey(bn_rt_frames *fr, const bn_rt_asset *a, bn_rt_frame_desc *fd, long long *metal_px,
                        int *metal_draws, int *static_draws, const char **model, char *methods, size_t cap,
                        bn_error *err)
{
    bn_rt_frame_stats st;
    fd->count_samples = 1;
    bn_result r = bn_rt_render_frame(fr, a, fd, &st, err);
    fd->count_samples = 0;
    *metal_px = 0;
    *metal_draws = *static_draws = 0;
    int m2 = 0, m3 = 0, m4 = 0, vpl_static = 0;
    for (int k = 0; r == BN_OK && k < st.draws; k++) {
        const bn_rt_draw_stats *d = &st.draw[k];
        if (d->kind == BN_RT_DRAW_METAL) {
            *metal_px += d->samples;
            (*metal_draws)++;
            if (model && !*model)
                *model = bn_rt_asset_material_fresnel(a, d->material);
            m2 |= d->path == BN_RT_PATH_MIRROR || d->path == BN_RT_PATH_PREFILTERED;
            m3 |= d->path == BN_RT_PATH_CLUSTERS || d->path == BN_RT_PATH_PREFILTERED;
            m4 |= d->vpl != BN_VPL_OFF;
        } else {
            (*static_draws)++;
            vpl_static |= d->vpl != BN_VPL_OFF;
        }
    }
    if (methods)
        snprintf(methods, cap, "I fitted Fresnel%s%s%s%s", m2 ? ", II localized lookup" : "",
                 m3 ? ", III glossy (clusters / split sum)" : "", m4 ? ", IV VPLs on the metal" : "",
                 vpl_static ? "; VPLs on the static scene" : "");
    return r;
}

/* Round robin over the block's configurations: round k renders one timed
 * frame of every configuration with k < its frame count. */
static bn_result run_block(const bn_bench_io *io, bn_rt_context *ctx, bn_rt_frames *fr, const bn_rt_asset *a,
                           bn_rt_frame_desc *fd,
                           config *cf, int nc, int block, int warmup, int quiet, bn_error *err)
{
    bn_result r = BN_OK;
    int rounds = 0, n = 0;
    for (int i = 0; i < nc; i++)
        if (cf[i].block == block) {
            rounds = cf[i].frames > rounds ? cf[i].frames : rounds;
            n++;
        }
    if (!quiet)
        fprintf(io->err, "bench render: block %d: %d configurations, up to %d rounds ...\n", block + 1, n, rounds);
    for (int i = 0; i < nc && r == BN_OK; i++) {
        if (cf[i].block != block)
            continue;
        set_config(fd, &cf[i]);
        int slow = block == 1 || cf[i].glossy == BN_RT_GLOSSY_CLUSTERS;
        for (int k = 0; k < (slow ? 1 : warmup) && r == BN_OK; k++)
            r = bn_bench_frame_timed(ctx, fr, a, fd, NULL, err);
    }
    for (int k = 0; k < rounds && r == BN_OK; k++)
        for (int i = 0; i < nc && r == BN_OK; i++) {
            if (cf[i].block != block || k >= cf[i].frames)
                continue;
            set_config(fd, &cf[i]);
            r = bn_bench_frame_timed(ctx, fr, a, fd, &cf[i].t[cf[i].n++], err);
        }
    return r;
}

static void row_cells(const config *c, char *l, char *s, size_t cap, const char *dash)
{
    snprintf(l, cap, "%s", dash);
    snprintf(s, cap, "%s", dash);
    if (c->method == BN_RT_METHOD_LOCALIZED && c->linear > 0) {
        snprintf(l, cap, "%d", c->linear);
        snprintf(s, cap, "%d", c->secant);
    }
}

static const char *glossy_cell(const config *c) { return c->full ? "auto" : bn_rt_glossy_name(c->glossy); }

static void vpl_cell(const config *c, char *out, size_t cap)
{
    if (c->full && c->vpl == BN_VPL_DEFAULT) {
        snprintf(out, cap, "defaults");
        return;
    }
    if (c->vpl == BN_VPL_OFF && c->vpl_static == BN_VPL_OFF) {
        snprintf(out, cap, "-");
        return;
    }
    char n[16] = "all";
    if (c->vpl_count > 0)
        snprintf(n, sizeof n, "%d", c->vpl_count);
    if (c->vpl != BN_VPL_OFF)
        snprintf(out, cap, "%s %s", n, bn_vpl_mode_name(c->vpl));
    else
        snprintf(out, cap, "%s static %s", n, bn_vpl_mode_name(c->vpl_static));
}

/* a dagger: llvmpipe's loop limit (65535 iterations per shader invocation,
 * all loops together; bn_rt_draw_stats.vpl_cut) ended some of the row's VPL
 * sums early, so its time is that of a shorter loop */
static void skip_cell(const config *c, char *out, size_t cap)
{
    if (c->active > 0)
        snprintf(out, cap, "%.1f %%%s", 100.0 * (1.0 - (double)c->tested / (double)c->active), c->cut > 0 ? " †" : "");
    else
        snprintf(out, cap, "-");
}

static void cut_note(FILE *f)
{
    fprintf(f, "† the VPL loop of some of the metal's fragments ended early (%s): the row's time is that of a shorter "
               "loop.\n", bn_bench_vpl_cut_why);
}


int bn_bench_render(const bn_bench_io *io, int argc, char **argv)
{
    static const struct option opts[] = {
        {"size", required_argument, 0, O_SIZE},     {"frames", required_argument, 0, O_FRAMES},
        {"warmup", required_argument, 0, O_WARMUP}, {"fill", required_argument, 0, O_FILL},
        BN_BENCH_CAMERA_OPTIONS,
        {"csv", required_argument, 0, O_CSV},
        {"markdown", required_argument, 0, O_MD},   {"vpl-fill", required_argument, 0, O_VPL_FILL},
        {"slow-frames", required_argument, 0, O_VPL_FRAMES}, {"vpl-threshold", required_argument, 0, O_VPL_TAU},
        {"no-vpl", no_argument, 0, O_NO_VPL},       {"quiet", no_argument, 0, 'q'},
        {"help", no_argument, 0, 'h'},              {0, 0, 0, 0},
    };
    const char *cmd = "bench render", *csv = NULL, *md = NULL;
    int w = 512, h = 512, frames = 30, warmup = 3, quiet = 0, vpl_frames = 3, no_vpl = 0;
    double fill = 1.6, vpl_fill = 0.8, tau = BN_VPL_TAU_RUNTIME;
    bn_bench_camera_opts cam_opts;
    memset(&cam_opts, 0, sizeof cam_opts);
    cam_opts.camera = -1;
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "qh", opts, NULL)) != -1) {
        switch (c) {
        case O_SIZE: if (!bn_bench_parse_size(io, cmd, optarg, &w, &h)) return BN_BENCH_EXIT_USAGE; break;
        case O_FRAMES: if (!bn_bench_parse_int(io, cmd, "--frames", optarg, 20, 1000, &frames)) return BN_BENCH_EXIT_USAGE; break;
        case O_WARMUP: if (!bn_bench_parse_int(io, cmd, "--warmup", optarg, 0, 1000, &warmup)) return BN_BENCH_EXIT_USAGE; break;
        case O_FILL: if (!bn_bench_parse_double(io, cmd, "--fill", optarg, 0.05, 2.0, &fill)) return BN_BENCH_EXIT_USAGE; break;
        case O_VPL_FILL: if (!bn_bench_parse_double(io, cmd, "--vpl-fill", optarg, 0.05, 2.0, &vpl_fill)) return BN_BENCH_EXIT_USAGE; break;
        case O_VPL_FRAMES: if (!bn_bench_parse_int(io, cmd, "--slow-frames", optarg, 1, 1000, &vpl_frames)) return BN_BENCH_EXIT_USAGE; break;
        case O_VPL_TAU: if (!bn_bench_parse_double(io, cmd, "--vpl-threshold", optarg, 1e-6, 1e6, &tau)) return BN_BENCH_EXIT_USAGE; break;
        case O_NO_VPL: no_vpl = 1; break;
        case BN_BENCH_O_CAMERA:
        case BN_BENCH_O_LOOK_AT:
        case BN_BENCH_O_YFOV:
            if (bn_bench_parse_camera_opt(io, cmd, c, optarg, &cam_opts) < 0)
                return BN_BENCH_EXIT_USAGE;
            break;
        case O_CSV: csv = optarg; break;
        case O_MD: md = optarg; break;
        case 'q': quiet = 1; break;
        case 'h': return bn_bench_help(io, help, 1);
        default: return bn_bench_help(io, help, 0);
        }
    }
    if (optind + 1 != argc) {
        bn_bench_error(io, cmd, optind >= argc ? "no asset given (a baked level; see burnish bench render --help)"
                                         : "one asset at a time");
        return BN_BENCH_EXIT_USAGE;
    }
    const char *file = argv[optind];
    if (cam_opts.look_at && cam_opts.camera >= 0) {
        bn_bench_error(io, cmd, "--camera and --look-at exclude each other");
        return BN_BENCH_EXIT_USAGE;
    }

    enum { MAX_CONFIGS = 48 };
    config cf[MAX_CONFIGS];
    int nc = 0;
    memset(cf, 0, sizeof cf);
    int rc = BN_BENCH_EXIT_INTERNAL;
    bn_error err = {0};
    bn_rt_context *ctx = NULL;
    bn_rt_asset *asset = NULL;
    bn_rt_frames *fr = NULL;
    bn_result r;
    if ((rc = bn_bench_open_gl(io, cmd, w, h, &ctx, NULL, NULL, 0)) != BN_BENCH_EXIT_OK)
        goto done;
    bn_bench_warn_ctx wc = {cmd, quiet, 0, NULL};
    if ((rc = bn_bench_load_asset(io, cmd, ctx, file, 0, &wc, &asset)) != BN_BENCH_EXIT_OK)
        goto done;
    rc = BN_BENCH_EXIT_INTERNAL;
    bn_rt_asset_info info;
    bn_rt_asset_get_info(asset, &info);
    bn_rt_camera cam, vcam;
    r = bn_bench_camera(asset, &cam_opts, 0.0, (double)w / (double)h, &cam, &err);
    if (r != BN_OK) {
        bn_bench_error(io, cmd, "%s: %s", file, err.msg);
        rc = BN_BENCH_EXIT_INVALID;
        goto done;
    }
    vcam = cam;
    if (!cam_opts.look_at && cam_opts.camera < 0) { /* frame the first dynamic metal */
        if (!frame_metal(asset, &cam, fill, (double)w / (double)h) ||
            !frame_metal(asset, &vcam, vpl_fill, (double)w / (double)h)) {
            bn_bench_error(io, cmd, "%s: no dynamic metal (a BURNISH_metals material with a loaded probe) to measure", file);
            rc = BN_BENCH_EXIT_INVALID;
            goto done;
        }
    }
    if ((r = bn_rt_frames_create(ctx, NULL, &fr, &err)) != BN_OK) {
        bn_bench_error(io, cmd, "%s", err.msg);
        goto done;
    }

    /* ---- the configurations ---- */
    /* block 1: the metal shading methods (baseline, + fitted Fresnel, + box, + localized) */
    static const int lin[3] = {8, 16, 32}, sec[4] = {0, 1, 2, 4};
    add(cf, &nc, "baseline: Schlick + classical", BN_RT_FRESNEL_SCHLICK, BN_RT_METHOD_CLASSICAL, 0);
    add(cf, &nc, "+ fitted Fresnel", BN_RT_FRESNEL_FITTED, BN_RT_METHOD_CLASSICAL, 0);
    add(cf, &nc, "+ box projection", BN_RT_FRESNEL_FITTED, BN_RT_METHOD_BOX, 0);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) {
            char name[64];
            snprintf(name, sizeof name, "+ localized %d x %d", lin[i], sec[j]);
            add(cf, &nc, name, BN_RT_FRESNEL_FITTED, BN_RT_METHOD_LOCALIZED, 0);
            cf[nc - 1].linear = lin[i];
            cf[nc - 1].secant = sec[j];
        }
    /* the glossy paths (Thesis III) on the same metal, whatever its roughness:
     * their cost does not depend on it */
    static const int faces[3] = {4, 8, 16};
    for (int i = 0; i < 3; i++) {
        char name[64];
        snprintf(name, sizeof name, "+ clusters 6 x %d^2", faces[i]);
        add(cf, &nc, name, BN_RT_FRESNEL_FITTED, BN_RT_METHOD_LOCALIZED, 0);
        cf[nc - 1].glossy = BN_RT_GLOSSY_CLUSTERS;
        cf[nc - 1].face = faces[i];
    }
    /* the split sum needs the probe's GGX chain */
    int have_chain = 0;
    {
        bn_rt_frame_desc pd;
        memset(&pd, 0, sizeof pd);
        pd.camera = &cam;
        pd.glossy = BN_RT_GLOSSY_PREFILTERED;
        pd.vpl = pd.vpl_static = BN_VPL_OFF;
        bn_rt_frame_stats st;
        r = bn_rt_render_frame(fr, asset, &pd, &st, &err);
        for (int k = 0; r == BN_OK && k < st.draws; k++)
            have_chain |= st.draw[k].kind == BN_RT_DRAW_METAL && st.draw[k].path == BN_RT_PATH_PREFILTERED;
    }
    if (have_chain) {
        add(cf, &nc, "+ prefiltered (localized dir)", BN_RT_FRESNEL_FITTED, BN_RT_METHOD_LOCALIZED, 0);
        cf[nc - 1].glossy = BN_RT_GLOSSY_PREFILTERED;
        cf[nc - 1].linear = BN_RT_DEFAULT_LINEAR;
        cf[nc - 1].secant = BN_RT_DEFAULT_SECANT;
    }
    int full = nc;
    add(cf, &nc, "full metal shading (defaults)", BN_RT_FRESNEL_FITTED, BN_RT_METHOD_LOCALIZED, 0);
    cf[full].full = 1;
    cf[full].glossy = BN_RT_GLOSSY_AUTO;
    for (int i = 0; i < nc; i++)
        cf[i].frames = cf[i].glossy == BN_RT_GLOSSY_CLUSTERS ? vpl_frames : frames;
    /* block 2: the VPLs on the metal (every lobe, the probe not read), the
     * static scene's term off so that the row is the metal's; then the
     * static scene's term alone */
    int vbase = -1;
    if (!no_vpl && info.vpls > 0) {
        vbase = nc;
        add(cf, &nc, "baseline: Schlick + classical", BN_RT_FRESNEL_SCHLICK, BN_RT_METHOD_CLASSICAL, 1);
        cf[vbase].frames = vpl_frames;
        static const int counts[3] = {256, 1024, 4096};
        static const bn_vpl_mode modes[3] = {BN_VPL_UNSHADOWED, BN_VPL_WARD, BN_VPL_ROULETTE};
        static const char *const mnames[3] = {"no visibility", "Ward", "roulette"};
        for (int i = 0; i < 3; i++) {
            if (counts[i] > info.vpls)
                continue;
            for (int j = 0; j < 3; j++) {
                char name[64];
                snprintf(name, sizeof name, "metal: %d VPLs, %s", counts[i], mnames[j]);
                add(cf, &nc, name, BN_RT_FRESNEL_FITTED, BN_RT_METHOD_LOCALIZED, 1);
                cf[nc - 1].glossy = BN_RT_GLOSSY_VPL;
                cf[nc - 1].vpl = modes[j];
                cf[nc - 1].vpl_count = counts[i];
                cf[nc - 1].frames = vpl_frames;
            }
        }
        char name[64];
        snprintf(name, sizeof name, "baseline + static: %d VPLs, no vis.", info.vpls);
        add(cf, &nc, name, BN_RT_FRESNEL_SCHLICK, BN_RT_METHOD_CLASSICAL, 1);
        cf[nc - 1].vpl_static = BN_VPL_UNSHADOWED;
        cf[nc - 1].frames = vpl_frames;
        add(cf, &nc, "full shading incl. the static VPLs", BN_RT_FRESNEL_FITTED, BN_RT_METHOD_LOCALIZED, 1);
        cf[nc - 1].full = 1;
        cf[nc - 1].glossy = BN_RT_GLOSSY_AUTO;
        cf[nc - 1].vpl = cf[nc - 1].vpl_static = BN_VPL_DEFAULT;
        cf[nc - 1].frames = vpl_frames;
    }

    bn_rt_frame_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.camera = &cam;
    fd.width = w;
    fd.height = h;
    fd.vpl_threshold = tau;
    /* the metals' share of the frame: samples passed by their draws */
    long long metal_px = 0, vmetal_px = 0;
    int metal_draws = 0, static_draws = 0, vd = 0, vs = 0;
    const char *model = NULL;
    char methods[256] = "", vmethods[256] = "";
    set_config(&fd, &cf[0]);
    if (r == BN_OK)
        r = survey(fr, asset, &fd, &metal_px, &metal_draws, &static_draws, &model, NULL, 0, &err);
    set_config(&fd, &cf[full]);
    if (r == BN_OK)
        r = survey(fr, asset, &fd, &metal_px, &metal_draws, &static_draws, NULL, methods, sizeof methods, &err);
    if (r == BN_OK && vbase >= 0) {
        fd.camera = &vcam;
        set_config(&fd, &cf[nc - 1]);
        r = survey(fr, asset, &fd, &vmetal_px, &vd, &vs, NULL, vmethods, sizeof vmethods, &err);
        /* the share of visibility tests skipped on the metal (counters: a
         * permutation of its own, untimed) */
        for (int i = vbase; i < nc && r == BN_OK; i++) {
            set_config(&fd, &cf[i]);
            fd.count_vpl = 1;
            bn_rt_frame_stats st;
            r = bn_rt_render_frame(fr, asset, &fd, &st, &err);
            fd.count_vpl = 0;
            for (int k = 0; r == BN_OK && k < st.draws; k++)
                if (st.draw[k].kind == BN_RT_DRAW_METAL && st.draw[k].vpl_active > 0) {
                    cf[i].active += st.draw[k].vpl_active;
                    cf[i].tested += st.draw[k].vpl_tested;
                    cf[i].cut += st.draw[k].vpl_cut > 0 ? st.draw[k].vpl_cut : 0;
                }
        }
        fd.camera = &cam;
    }
    for (int i = 0; i < nc && r == BN_OK; i++) {
        fd.camera = cf[i].block ? &vcam : &cam;
        set_config(&fd, &cf[i]);
        r = bn_rt_frames_prepare(fr, asset, &fd, &err);
        cf[i].t = malloc((size_t)cf[i].frames * sizeof *cf[i].t);
        if (!cf[i].t) {
            bn_bench_error(io, cmd, "out of memory");
            goto done;
        }
    }
    if (r != BN_OK) {
        bn_bench_error(io, cmd, "%s: %s", file, err.msg);
        goto done;
    }
    if (model) /* "+ Lazanyi Fresnel" for the sample level's silver */
        snprintf(cf[1].name, sizeof cf[1].name, "+ %c%s Fresnel (fitted)", model[0] - 'a' + 'A', model + 1);
    if (metal_draws == 0) {
        bn_bench_error(io, cmd, "%s: no dynamic metal (a BURNISH_metals material with a loaded probe) to measure", file);
        rc = BN_BENCH_EXIT_INVALID;
        goto done;
    }
    fd.camera = &cam;
    r = run_block(io, ctx, fr, asset, &fd, cf, nc, 0, warmup, quiet, &err);
    if (r == BN_OK && vbase >= 0) {
        fd.camera = &vcam;
        r = run_block(io, ctx, fr, asset, &fd, cf, nc, 1, warmup, quiet, &err);
    }
    if (r != BN_OK) {
        bn_bench_error(io, cmd, "%s: %s", file, err.msg);
        goto done;
    }
    for (int i = 0; i < nc; i++) {
        const config *b = &cf[cf[i].block ? vbase : 0];
        cf[i].median = bn_median(cf[i].t, cf[i].n);
        cf[i].min = cf[i].max = cf[i].t[0];
        for (int k = 1; k < cf[i].n; k++) {
            cf[i].min = fmin(cf[i].min, cf[i].t[k]);
            cf[i].max = fmax(cf[i].max, cf[i].t[k]);
        }
        cf[i].ratio = cf[i].median / bn_median(b->t, b->n);
        cf[i].ratio_min = cf[i].min / b->min;
    }
    /* the baselines' own ratios after the loop (their min was needed above) */
    int def = -1;
    for (int i = 0; i < nc; i++)
        if (!cf[i].full && cf[i].glossy == BN_RT_GLOSSY_MIRROR && cf[i].block == 0 &&
            cf[i].method == BN_RT_METHOD_LOCALIZED && cf[i].linear == BN_RT_DEFAULT_LINEAR &&
            cf[i].secant == BN_RT_DEFAULT_SECANT)
            def = i;

    /* ---- the table ---- */
    char machine[320];
    bn_bench_machine(machine, sizeof machine);
    printf("burnish bench render: %s at %dx%d through OSMesa\n", file, w, h);
    printf("machine: %s\nrenderer: %s; %s\n", machine, bn_rt_renderer(ctx), bn_rt_version(ctx));
    printf("no GPU machine was lent for this run: llvmpipe (CPU rasterizer) only; the EGL table at\n"
           "1920x1080 on a GPU is not measured\n");
    printf("camera at (%.3f, %.3f, %.3f) looking (%.3f, %.3f, %.3f); %d static and %d metal draws;\n"
           "metal pixels %lld of %d (%.1f %% of the frame); %d VPLs in the level\n",
           cam.position[0], cam.position[1], cam.position[2], cam.forward[0], cam.forward[1], cam.forward[2],
           static_draws, metal_draws, metal_px, w * h, 100.0 * (double)metal_px / ((double)w * h), info.vpls);
    printf("frame = bn_rt_render_frame + glFinish (wall clock); median of %d frames per configuration\n"
           "(the clusters: %d), timed round robin after %d warm-up frames each (the clusters: 1);\n"
           "x base = median / the baseline's median; (min) = the same for the fastest frames, less\n"
           "sensitive to other processes on the machine; no row of this block renders a VPL term (the\n"
           "VPL block measures it)\n\n",
           frames, vpl_frames, warmup);
    printf("%-34s %-8s %-10s %-11s %6s %6s %6s %10s %9s %9s %8s %8s\n", "configuration", "fresnel", "method",
           "glossy", "linear", "secant", "frames", "median ms", "min ms", "max ms", "x base", "(min)");
    for (int i = 0; i < nc; i++) {
        if (cf[i].block != 0)
            continue;
        char l[16], s[16];
        row_cells(&cf[i], l, s, sizeof l, "-");
        printf("%-34s %-8s %-10s %-11s %6s %6s %6d %10.3f %9.3f %9.3f %8.2f %8.2f\n", cf[i].name,
               bn_rt_fresnel_name(cf[i].fresnel), bn_rt_method_name(cf[i].method), glossy_cell(&cf[i]), l, s,
               cf[i].n, cf[i].median, cf[i].min, cf[i].max, cf[i].ratio, cf[i].ratio_min);
    }
    int pass = def >= 0 && cf[def].ratio <= 2.0;
    if (def >= 0)
        printf("\ntarget: the default localized reflection (linear %d x secant %d) <= 2x the baseline: %s (%.2fx)\n",
               BN_RT_DEFAULT_LINEAR, BN_RT_DEFAULT_SECANT, pass ? "PASS" : "FAIL", cf[def].ratio);
    int pass_full = cf[full].ratio <= 3.0;
    printf("target: the full metal shading of the level (the defaults: %s) <= 3x the baseline: %s (%.2fx)\n", methods,
           pass_full ? "PASS" : "FAIL", cf[full].ratio);
    if (vbase >= 0) {
        printf("\nVPL block: camera framing the metal by %.2f (metal pixels %lld, %.1f %% of the frame); %d timed "
               "frames per configuration after 1 warm-up, round robin with this block's baseline; priority "
               "threshold %g; the VPLs light every lobe of the metal (--glossy vpl), the probe is not read; "
               "skipped = the share of the metal's active VPL contributions whose visibility was not tested "
               "(counted on the GPU)\n\n",
               vpl_fill, vmetal_px, 100.0 * (double)vmetal_px / ((double)w * h), vpl_frames, tau);
        printf("%-38s %-18s %10s %10s %10s %10s %9s %9s\n", "configuration", "vpl", "median ms", "min ms", "max ms",
               "x base", "(min)", "skipped");
        for (int i = vbase; i < nc; i++) {
            char v[48], sk[24];
            vpl_cell(&cf[i], v, sizeof v);
            skip_cell(&cf[i], sk, sizeof sk);
            printf("%-38s %-18s %10.3f %10.3f %10.3f %10.2f %9.2f %9s\n", cf[i].name, v, cf[i].median, cf[i].min,
                   cf[i].max, cf[i].ratio, cf[i].ratio_min, sk);
        }
        printf("(the last row: %s)\n", vmethods);
        for (int i = vbase; i < nc; i++)
            if (cf[i].cut > 0) {
                cut_note(io->out);
                break;
            }
    }
    rc = BN_BENCH_EXIT_OK;
    if (csv) {
        bn_atomic_file af;
        if (bn_atomic_open(&af, csv, &err) == BN_OK) {
            fprintf(af.f, "configuration,block,fresnel,method,glossy,cluster_face,vpl,vpl_count,linear,secant,frames,"
                          "median_ms,min_ms,max_ms,ratio_to_baseline,ratio_of_minimums,vpl_tests_skipped,width,height,"
                          "metal_pixels,renderer\n");
            for (int i = 0; i < nc; i++) {
                char v[48], sk[24];
                vpl_cell(&cf[i], v, sizeof v);
                skip_cell(&cf[i], sk, sizeof sk);
                fprintf(af.f, "\"%s\",%d,%s,%s,%s,%d,\"%s\",%d,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%s,%d,%d,%lld,\"%s\"\n",
                        cf[i].name, cf[i].block + 1, bn_rt_fresnel_name(cf[i].fresnel), bn_rt_method_name(cf[i].method),
                        glossy_cell(&cf[i]), cf[i].face, v, cf[i].vpl_count, cf[i].linear, cf[i].secant, cf[i].n,
                        cf[i].median, cf[i].min, cf[i].max, cf[i].ratio, cf[i].ratio_min,
                        cf[i].active > 0 ? sk : "", w, h, cf[i].block ? vmetal_px : metal_px, bn_rt_renderer(ctx));
            }
            if (bn_atomic_commit(&af, &err) != BN_OK) {
                bn_bench_error(io, cmd, "%s", err.msg);
                rc = BN_BENCH_EXIT_OUTPUT;
            }
        } else {
            bn_bench_error(io, cmd, "%s", err.msg);
            rc = BN_BENCH_EXIT_OUTPUT;
        }
    }
    if (md) {
        bn_atomic_file af;
        if (bn_atomic_open(&af, md, &err) == BN_OK) {
            FILE *f = af.f;
            fprintf(f, "Median frame time at %dx%d on %s (OSMesa; %s), %d frames per configuration (the clusters: "
                       "%d) timed round robin after %d warm-up frames each (the clusters: 1); metal pixels %.1f %% of "
                       "the frame; no VPL term in this table. No GPU machine was lent: the EGL table at 1920x1080 is "
                       "not measured.\n\n",
                    w, h, bn_rt_renderer(ctx), machine, frames, vpl_frames, warmup,
                    100.0 * (double)metal_px / ((double)w * h));
            fprintf(f, "| configuration | Fresnel | method | glossy | linear | secant | median ms | min ms | × baseline | (min) |\n"
                       "|---|---|---|---|---|---|---|---|---|---|\n");
            for (int i = 0; i < nc; i++) {
                if (cf[i].block != 0)
                    continue;
                char l[16], s[16];
                row_cells(&cf[i], l, s, sizeof l, "–");
                int bold = i == def || i == full;
                fprintf(f, "| %s%s%s | %s | %s | %s | %s | %s | %.3f | %.3f | %.2f | %.2f |\n", bold ? "**" : "",
                        cf[i].name, bold ? "**" : "", cf[i].full ? "fitted" : bn_rt_fresnel_name(cf[i].fresnel),
                        cf[i].full ? "localized" : bn_rt_method_name(cf[i].method), glossy_cell(&cf[i]), l, s,
                        cf[i].median, cf[i].min, cf[i].ratio, cf[i].ratio_min);
            }
            if (def >= 0)
                fprintf(f, "\nTarget: the default localized reflection (%d x %d) ≤ 2× the baseline: **%s** (%.2f×).\n",
                        BN_RT_DEFAULT_LINEAR, BN_RT_DEFAULT_SECANT, pass ? "PASS" : "FAIL", cf[def].ratio);
            fprintf(f, "Target: the full metal shading of the level (the defaults: %s) ≤ 3× the baseline: **%s** "
                       "(%.2f×).\n",
                    methods, pass_full ? "PASS" : "FAIL", cf[full].ratio);
            if (vbase >= 0) {
                fprintf(f, "\nThe VPL block: the metal framed by %.2f (%.1f %% of the frame), %d timed frames per "
                           "configuration, round robin with its own baseline; priority threshold %g; skipped = the "
                           "share of the metal's active VPL contributions not tested (counted on the GPU).\n\n",
                        vpl_fill, 100.0 * (double)vmetal_px / ((double)w * h), vpl_frames, tau);
                fprintf(f, "| configuration | VPLs | median ms | min ms | × baseline | (min) | tests skipped |\n"
                           "|---|---|---|---|---|---|---|\n");
                for (int i = vbase; i < nc; i++) {
                    char v[48], sk[24];
                    vpl_cell(&cf[i], v, sizeof v);
                    skip_cell(&cf[i], sk, sizeof sk);
                    fprintf(f, "| %s | %s | %.1f | %.1f | %.1f | %.1f | %s |\n", cf[i].name, v, cf[i].median,
                            cf[i].min, cf[i].ratio, cf[i].ratio_min, sk);
                }
                for (int i = vbase; i < nc; i++)
                    if (cf[i].cut > 0) {
                        fputc('\n', f);
                        cut_note(f);
                        break;
                    }
            }
            if (bn_atomic_commit(&af, &err) != BN_OK) {
                bn_bench_error(io, cmd, "%s", err.msg);
                rc = BN_BENCH_EXIT_OUTPUT;
            }
        } else {
            bn_bench_error(io, cmd, "%s", err.msg);
            rc = BN_BENCH_EXIT_OUTPUT;
        }
    }
done:
    for (int i = 0; i < nc; i++)
        free(cf[i].t);
    bn_rt_frames_destroy(fr);
    bn_rt_asset_free(asset);
    bn_rt_context_destroy(ctx);
    return rc;
}
