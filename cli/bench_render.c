/* bench_render.c: `burnish bench render FILE`: the frame time of the runtime's
 * metal shading on llvmpipe through OSMesa: the core PBR baseline (Schlick +
 * one environment lookup), + the fitted (Lazanyi) Fresnel, + box projection,
 * + the localized search at linear {8, 16, 32} x secant {0, 1, 2, 4}; each as
 * a ratio to the baseline measured in the same run.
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
#include "cli.h"
#include "cli_render.h"

static const char help[] =
    "usage: burnish bench render FILE.gltf|.glb [options]\n"
    "\n"
    "Median frame time of the dynamic metals' shading on llvmpipe (OSMesa), for\n"
    "the core PBR baseline (Schlick + one environment lookup), the fitted Fresnel,\n"
    "box projection and the localized search at linear {8, 16, 32} x secant\n"
    "{0, 1, 2, 4}, each as a ratio to the baseline measured in the same run.\n"
    "FILE is a baked level (burnish bake); the camera frames its first dynamic\n"
    "metal unless told otherwise.\n"
    "\n"
    "  --size WxH        frame size (default 512x512)\n"
    "  --frames N        timed frames per configuration (>= 20, default 30)\n"
    "  --warmup N        untimed frames per configuration before (default 3)\n"
    "  --fill F          the first dynamic metal's bounding sphere spans F x the smaller field of\n"
    "                    view (default 1.6: the metal covers most of the frame)\n"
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
    double *t;
    int n;
    double median, min, max, ratio, ratio_min;
} config;

enum { O_SIZE = 256, O_FRAMES, O_WARMUP, O_FILL, O_CAMERA, O_LOOK_AT, O_YFOV, O_CSV, O_MD };

static bn_result render_timed(bn_rt_context *ctx, bn_rt_frames *fr, const bn_rt_asset *a, bn_rt_frame_desc *fd,
                              double *ms, bn_error *err)
{
    double t0 = bn_time_now();
    bn_result r = bn_rt_render_frame(fr, a, fd, NULL, err);
    if (r == BN_OK)
        r = bn_rt_swap(ctx, err); /* OSMesa: glFinish */
    if (ms)
        *ms = (bn_time_now() - t0) * 1e3;
    return r;
}

/* "model name, N cores" from /proc/cpuinfo and sysconf (Linux). */
static void machine_string(char *out, size_t cap)
{
    char model[256] = "unknown CPU", line[512];
    FILE *f = fopen("/proc/cpuinfo", "r");
    while (f && fgets(line, sizeof line, f)) {
        char *c = strchr(line, ':');
        if (strncmp(line, "model name", 10) == 0 && c) {
            c++;
            while (*c == ' ' || *c == '\t')
                c++;
            c[strcspn(c, "\n")] = '\0';
            snprintf(model, sizeof model, "%s", c);
            break;
        }
    }
    if (f)
        fclose(f);
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    snprintf(out, cap, "%s, %ld core%s", model, n, n == 1 ? "" : "s");
}

static void set_config(bn_rt_frame_desc *fd, const config *c)
{
    fd->fresnel = c->fresnel;
    fd->method = c->method;
    fd->linear_steps = c->linear;
    fd->linear_min = 0; /* a fixed count: linear samples per ray */
    fd->secant_steps = c->method == BN_RT_METHOD_LOCALIZED ? (c->secant == 0 ? BN_RT_SECANT_NONE : c->secant) : 0;
}

int bn_bench_render(int argc, char **argv)
{
    static const struct option opts[] = {
        {"size", required_argument, 0, O_SIZE},     {"frames", required_argument, 0, O_FRAMES},
        {"warmup", required_argument, 0, O_WARMUP}, {"fill", required_argument, 0, O_FILL},
        {"camera", required_argument, 0, O_CAMERA}, {"look-at", required_argument, 0, O_LOOK_AT},
        {"yfov", required_argument, 0, O_YFOV},     {"csv", required_argument, 0, O_CSV},
        {"markdown", required_argument, 0, O_MD},   {"quiet", no_argument, 0, 'q'},
        {"help", no_argument, 0, 'h'},              {0, 0, 0, 0},
    };
    const char *cmd = "bench render", *csv = NULL, *md = NULL;
    int w = 512, h = 512, frames = 30, warmup = 3, quiet = 0;
    double fill = 1.6;
    bn_cli_camera_opts cam_opts;
    memset(&cam_opts, 0, sizeof cam_opts);
    cam_opts.camera = -1;
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "qh", opts, NULL)) != -1) {
        switch (c) {
        case O_SIZE: if (!bn_cli_parse_size(cmd, optarg, &w, &h)) return BN_EXIT_USAGE; break;
        case O_FRAMES: if (!bn_cli_parse_int(cmd, "--frames", optarg, 20, 1000, &frames)) return BN_EXIT_USAGE; break;
        case O_WARMUP: if (!bn_cli_parse_int(cmd, "--warmup", optarg, 0, 1000, &warmup)) return BN_EXIT_USAGE; break;
        case O_FILL: if (!bn_cli_parse_double(cmd, "--fill", optarg, 0.05, 2.0, &fill)) return BN_EXIT_USAGE; break;
        case O_CAMERA: if (!bn_cli_parse_int(cmd, "--camera", optarg, 0, 1 << 20, &cam_opts.camera)) return BN_EXIT_USAGE; break;
        case O_LOOK_AT: if (!bn_cli_parse_look_at(cmd, optarg, &cam_opts)) return BN_EXIT_USAGE; break;
        case O_YFOV: if (!bn_cli_parse_double(cmd, "--yfov", optarg, 1.0, 170.0, &cam_opts.yfov_deg)) return BN_EXIT_USAGE; break;
        case O_CSV: csv = optarg; break;
        case O_MD: md = optarg; break;
        case 'q': quiet = 1; break;
        case 'h': fputs(help, stdout); return BN_EXIT_OK;
        default: fputs(help, stderr); return BN_EXIT_USAGE;
        }
    }
    if (optind + 1 != argc) {
        bn_cli_error(cmd, optind >= argc ? "no asset given (a baked level; see burnish bench render --help)"
                                         : "one asset at a time");
        return BN_EXIT_USAGE;
    }
    const char *file = argv[optind];
    if (cam_opts.look_at && cam_opts.camera >= 0) {
        bn_cli_error(cmd, "--camera and --look-at exclude each other");
        return BN_EXIT_USAGE;
    }

    /* the table of the issue: baseline, + fitted Fresnel, + box, + localized */
    static const int lin[3] = {8, 16, 32}, sec[4] = {0, 1, 2, 4};
    config cf[3 + 12];
    int nc = 0;
    memset(cf, 0, sizeof cf);
    snprintf(cf[nc].name, sizeof cf[nc].name, "baseline: Schlick + classical");
    cf[nc].fresnel = BN_RT_FRESNEL_SCHLICK;
    cf[nc++].method = BN_RT_METHOD_CLASSICAL;
    snprintf(cf[nc].name, sizeof cf[nc].name, "+ fitted Fresnel");
    cf[nc].fresnel = BN_RT_FRESNEL_FITTED;
    cf[nc++].method = BN_RT_METHOD_CLASSICAL;
    snprintf(cf[nc].name, sizeof cf[nc].name, "+ box projection");
    cf[nc].fresnel = BN_RT_FRESNEL_FITTED;
    cf[nc++].method = BN_RT_METHOD_BOX;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) {
            snprintf(cf[nc].name, sizeof cf[nc].name, "+ localized %d x %d", lin[i], sec[j]);
            cf[nc].fresnel = BN_RT_FRESNEL_FITTED;
            cf[nc].method = BN_RT_METHOD_LOCALIZED;
            cf[nc].linear = lin[i];
            cf[nc++].secant = sec[j];
        }

    int rc = BN_EXIT_INTERNAL;
    bn_error err = {0};
    bn_rt_context *ctx = NULL;
    bn_rt_asset *asset = NULL;
    bn_rt_frames *fr = NULL;
    bn_rt_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.width = w;
    cd.height = h;
    bn_result r = bn_rt_context_create(&cd, &ctx, &err);
    if (r != BN_OK) {
        bn_cli_error(cmd, "no OpenGL 4.5 context: %s", err.msg);
        goto done;
    }
    bn_cli_warn_ctx wc = {cmd, quiet, 0};
    bn_rt_asset_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.path = file;
    ad.warn = bn_cli_print_warning;
    ad.warn_user = &wc;
    r = bn_rt_asset_load(ctx, &ad, &asset, &err);
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s", err.msg);
        rc = bn_cli_asset_exit_code(r);
        goto done;
    }
    bn_rt_camera cam;
    r = bn_cli_camera(asset, &cam_opts, 0.0, (double)w / (double)h, &cam, &err);
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s: %s", file, err.msg);
        rc = BN_EXIT_INVALID;
        goto done;
    }
    if (!cam_opts.look_at && cam_opts.camera < 0) { /* frame the first dynamic metal */
        int node = bn_rt_asset_first_metal_node(asset);
        double mn[3], mx[3];
        if (node < 0 || !bn_rt_asset_node_bounds(asset, node, 0.0, mn, mx)) {
            bn_cli_error(cmd, "%s: no dynamic metal (a BURNISH_metals material with a loaded probe) to measure", file);
            rc = BN_EXIT_INVALID;
            goto done;
        }
        bn_rt_camera_frame_bounds(&cam, mn, mx, fill, (double)w / (double)h);
    }
    if ((r = bn_rt_frames_create(ctx, NULL, &fr, &err)) != BN_OK) {
        bn_cli_error(cmd, "%s", err.msg);
        goto done;
    }
    bn_rt_frame_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.camera = &cam;
    fd.width = w;
    fd.height = h;
    /* the metals' share of the frame: samples passed by their draws */
    long long metal_px = 0;
    int metal_draws = 0, static_draws = 0;
    set_config(&fd, &cf[0]);
    fd.count_samples = 1;
    bn_rt_frame_stats st;
    r = bn_rt_render_frame(fr, asset, &fd, &st, &err);
    fd.count_samples = 0;
    const char *model = NULL;
    for (int k = 0; r == BN_OK && k < st.draws; k++) {
        if (st.draw[k].kind == BN_RT_DRAW_METAL) {
            metal_px += st.draw[k].samples;
            metal_draws++;
            if (!model)
                model = bn_rt_asset_material_fresnel(asset, st.draw[k].material);
        } else {
            static_draws++;
        }
    }
    for (int i = 0; i < nc && r == BN_OK; i++) {
        set_config(&fd, &cf[i]);
        r = bn_rt_frames_prepare(fr, asset, &fd, &err);
        cf[i].t = malloc((size_t)frames * sizeof *cf[i].t);
        if (!cf[i].t) {
            bn_cli_error(cmd, "out of memory");
            goto done;
        }
    }
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s: %s", file, err.msg);
        goto done;
    }
    if (model) /* "+ Lazanyi Fresnel" for the sample level's silver */
        snprintf(cf[1].name, sizeof cf[1].name, "+ %c%s Fresnel (fitted)", model[0] - 'a' + 'A', model + 1);
    if (metal_draws == 0) {
        bn_cli_error(cmd, "%s: no dynamic metal (a BURNISH_metals material with a loaded probe) to measure", file);
        rc = BN_EXIT_INVALID;
        goto done;
    }
    if (!quiet)
        fprintf(stderr, "bench render: %d configurations x (%d warm-up + %d timed frames) ...\n", nc, warmup, frames);
    for (int i = 0; i < nc && r == BN_OK; i++) {
        set_config(&fd, &cf[i]);
        for (int k = 0; k < warmup && r == BN_OK; k++)
            r = render_timed(ctx, fr, asset, &fd, NULL, &err);
    }
    for (int k = 0; k < frames && r == BN_OK; k++) /* round robin */
        for (int i = 0; i < nc && r == BN_OK; i++) {
            set_config(&fd, &cf[i]);
            r = render_timed(ctx, fr, asset, &fd, &cf[i].t[cf[i].n++], &err);
        }
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s: %s", file, err.msg);
        goto done;
    }
    for (int i = 0; i < nc; i++) {
        cf[i].median = bn_median(cf[i].t, cf[i].n);
        cf[i].min = cf[i].max = cf[i].t[0];
        for (int k = 1; k < cf[i].n; k++) {
            cf[i].min = fmin(cf[i].min, cf[i].t[k]);
            cf[i].max = fmax(cf[i].max, cf[i].t[k]);
        }
        cf[i].ratio = cf[i].median / cf[0].median;
        cf[i].ratio_min = cf[i].min / cf[0].min;
    }
    int def = -1;
    for (int i = 0; i < nc; i++)
        if (cf[i].method == BN_RT_METHOD_LOCALIZED && cf[i].linear == BN_RT_DEFAULT_LINEAR &&
            cf[i].secant == BN_RT_DEFAULT_SECANT)
            def = i;

    /* ---- the table ---- */
    char machine[320];
    machine_string(machine, sizeof machine);
    printf("burnish bench render: %s at %dx%d through OSMesa\n", file, w, h);
    printf("machine: %s\nrenderer: %s; %s\n", machine, bn_rt_renderer(ctx), bn_rt_version(ctx));
    printf("no GPU machine was lent for this run: llvmpipe (CPU rasterizer) only; the EGL table at\n"
           "1920x1080 on a GPU is not measured\n");
    printf("camera at (%.3f, %.3f, %.3f) looking (%.3f, %.3f, %.3f); %d static and %d metal draws;\n"
           "metal pixels %lld of %d (%.1f %% of the frame)\n",
           cam.position[0], cam.position[1], cam.position[2], cam.forward[0], cam.forward[1], cam.forward[2],
           static_draws, metal_draws, metal_px, w * h, 100.0 * (double)metal_px / ((double)w * h));
    printf("frame = bn_rt_render_frame + glFinish (wall clock); median of %d frames per configuration,\n"
           "timed round robin after %d warm-up frames each; x base = median / the baseline's median;\n"
           "(min) = the same for the fastest frames, less sensitive to other processes on the machine\n\n",
           frames, warmup);
    printf("%-32s %-8s %-10s %6s %6s %10s %9s %9s %8s %8s\n", "configuration", "fresnel", "method", "linear",
           "secant", "median ms", "min ms", "max ms", "x base", "(min)");
    for (int i = 0; i < nc; i++) {
        char l[16] = "-", s[16] = "-";
        if (cf[i].method == BN_RT_METHOD_LOCALIZED) {
            snprintf(l, sizeof l, "%d", cf[i].linear);
            snprintf(s, sizeof s, "%d", cf[i].secant);
        }
        printf("%-32s %-8s %-10s %6s %6s %10.3f %9.3f %9.3f %8.2f %8.2f\n", cf[i].name,
               bn_rt_fresnel_name(cf[i].fresnel), bn_rt_method_name(cf[i].method), l, s, cf[i].median, cf[i].min,
               cf[i].max, cf[i].ratio, cf[i].ratio_min);
    }
    int pass = def >= 0 && cf[def].ratio <= 2.0;
    if (def >= 0)
        printf("\ntarget: the default localized reflection (linear %d x secant %d) <= 2x the baseline: %s (%.2fx)\n",
               BN_RT_DEFAULT_LINEAR, BN_RT_DEFAULT_SECANT, pass ? "PASS" : "FAIL", cf[def].ratio);
    rc = BN_EXIT_OK;
    if (csv) {
        bn_atomic_file af;
        if (bn_atomic_open(&af, csv, &err) == BN_OK) {
            fprintf(af.f, "configuration,fresnel,method,linear,secant,frames,median_ms,min_ms,max_ms,ratio_to_baseline,"
                          "ratio_of_minimums,width,height,metal_pixels,renderer\n");
            for (int i = 0; i < nc; i++)
                fprintf(af.f, "\"%s\",%s,%s,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%lld,\"%s\"\n", cf[i].name,
                        bn_rt_fresnel_name(cf[i].fresnel), bn_rt_method_name(cf[i].method), cf[i].linear, cf[i].secant,
                        cf[i].n, cf[i].median, cf[i].min, cf[i].max, cf[i].ratio, cf[i].ratio_min, w, h, metal_px,
                        bn_rt_renderer(ctx));
            if (bn_atomic_commit(&af, &err) != BN_OK) {
                bn_cli_error(cmd, "%s", err.msg);
                rc = BN_EXIT_OUTPUT;
            }
        } else {
            bn_cli_error(cmd, "%s", err.msg);
            rc = BN_EXIT_OUTPUT;
        }
    }
    if (md) {
        bn_atomic_file af;
        if (bn_atomic_open(&af, md, &err) == BN_OK) {
            FILE *f = af.f;
            fprintf(f, "Median frame time at %dx%d on %s (OSMesa; %s), %d frames per configuration timed round "
                       "robin after %d warm-up frames each; metal pixels %.1f %% of the frame. No GPU machine was lent: "
                       "the EGL table at 1920x1080 is not measured.\n\n",
                    w, h, bn_rt_renderer(ctx), machine, frames, warmup, 100.0 * (double)metal_px / ((double)w * h));
            fprintf(f, "| configuration | Fresnel | method | linear | secant | median ms | min ms | × baseline | (min) |\n"
                       "|---|---|---|---|---|---|---|---|---|\n");
            for (int i = 0; i < nc; i++) {
                char l[16] = "–", s[16] = "–";
                if (cf[i].method == BN_RT_METHOD_LOCALIZED) {
                    snprintf(l, sizeof l, "%d", cf[i].linear);
                    snprintf(s, sizeof s, "%d", cf[i].secant);
                }
                fprintf(f, "| %s%s%s | %s | %s | %s | %s | %.3f | %.3f | %.2f | %.2f |\n", i == def ? "**" : "",
                        cf[i].name, i == def ? "** (default)" : "", bn_rt_fresnel_name(cf[i].fresnel),
                        bn_rt_method_name(cf[i].method), l, s, cf[i].median, cf[i].min, cf[i].ratio, cf[i].ratio_min);
            }
            if (def >= 0)
                fprintf(f, "\nTarget: the default localized reflection (%d x %d) ≤ 2× the baseline: **%s** (%.2f×).\n",
                        BN_RT_DEFAULT_LINEAR, BN_RT_DEFAULT_SECANT, pass ? "PASS" : "FAIL", cf[def].ratio);
            if (bn_atomic_commit(&af, &err) != BN_OK) {
                bn_cli_error(cmd, "%s", err.msg);
                rc = BN_EXIT_OUTPUT;
            }
        } else {
            bn_cli_error(cmd, "%s", err.msg);
            rc = BN_EXIT_OUTPUT;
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
