/* reflection.c: `burnish bench reflection`: Thesis II's run time against
 * error. A mirror-like silver sphere and a mirror-like cube in the Cornell box
 * (both inner blocks static: occluders box projection cannot represent),
 * baked once with the probe at the object's rest position, then moved by the
 * level's animation to 0, 10, 25 and 50 % of the room's half size from the
 * probe centre (samples/cornell/make_cornell_reflection.mjs), and shrunk to
 * 2 % at the centre (its shaded points then sit at the probe centre).
 *
 * Per object and displacement, the same view (looking at the object from the
 * front and below along --view, framed by its bounds: the object reflects the
 * floor and both blocks) is rendered
 *   - by the runtime (OSMesa, llvmpipe): classical environment mapping, box
 *     projection, the localized impostor search at linear {4, 8, 16, 32} x
 *     secant {0, 1, 2, 4}, and the runtime's converged search ("reference"
 *     method: the impostor's own exact answer);
 *   - by the reference renderer (bn_reference.h, two seeds; their mean is the
 *     truth, their difference its noise).
 * Error over the metal pixels (the reference's primary hits on the object,
 * eroded by a pixel so that silhouettes do not count): relative RMSE =
 * sqrt(sum (x - r)^2 / sum r^2) over the pixels' RGB (also on min(L, 1), what
 * the present pass shows at exposure 1, where the ceiling light's reflection,
 * 17 x the walls' radiance, no longer dominates), and the largest absolute
 * difference. Time: the median over --frames rounds of one frame of
 * every variant in turn (round robin) of bn_rt_render_frame + glFinish,
 * wall clock; ratios against classical in the same run.
 *
 * Storage: the 50 % views again with the probe's distance channel rounded to
 * HALF (the spec stores it as FLOAT): the error of each impostor setting
 * with each.
 */
#include <errno.h>
#include <float.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bn/bn_atomic.h"
#include "bn/bn_bake.h"
#include "bn/bn_exr.h"
#include "bn/bn_reference.h"
#include "bn/bn_runtime.h"
#include "bn/bn_timer.h"
#include "harness.h"

#define CMD "bench reflection"

static const char help[] =
    "usage: burnish bench reflection --sphere LEVEL --cube LEVEL [options]\n"
    "\n"
    "Thesis II, run time against error: the levels of\n"
    "samples/cornell/make_cornell_reflection.mjs (a mirror-like silver sphere, a cube) are\n"
    "baked, then rendered at 0, 10, 25, 50 % of the room's half size from the probe centre\n"
    "(and shrunk to the centre) by the runtime (classical, box projection, the impostor\n"
    "search at linear {4,8,16,32} x secant {0,1,2,4}, the converged search) and by the\n"
    "reference renderer; relative RMSE and max abs error over the metal pixels, median\n"
    "frame time (llvmpipe), the targets PASS/FAIL.\n"
    "\n"
    "  --sphere LEVEL      cornell_refl_sphere.gltf (unbaked)\n"
    "  --cube LEVEL        cornell_refl_cube.gltf (unbaked)\n"
    "  --probe-size N      probe face size (default 128)\n"
    "  --probe-spp N       rays per probe texel (default 16)\n"
    "  --size N            frame size N x N (default 160)\n"
    "  --spp N             reference samples per pixel per seed (default 64; two seeds)\n"
    "  --frames N          timed rounds (default 21)\n"
    "  --fill F            the object's bounds span F x the field of view (default 1.2)\n"
    "  --view DX,DY,DZ     the direction from the object to the camera (default -0.3,-0.6,-0.75:\n"
    "                      from the front, below: the object reflects the floor and both blocks)\n"
    "  --threads N         bake and reference threads (default: all cores)\n"
    "  --work DIR          bake and image folder (default: a temporary folder, removed)\n"
    "  --csv FILE          every row as CSV\n"
    "  --markdown FILE     the tables and targets as Markdown (docs/BENCHMARKS.md)\n"
    "  --plot-pareto FILE.png        error against time at 50 % (gnuplot)\n"
    "  --plot-displacement FILE.png  error against displacement (gnuplot)\n"
    "  --images DIR        PNGs of every view: the reference and classical, box, impostor 8 x 1,\n"
    "                      the converged search (sRGB, exposure 1)\n"
    "  --data-dir DIR      measured metals\n"
    "  -q, --quiet         no progress\n"
    "  -h, --help\n"
    "\n"
    "exit codes: 0 done (targets are reported, not enforced), 1 usage, 2 a level cannot be\n"
    "read, 3 a level is invalid, 4 an output cannot be written, 5 internal error.\n";

enum { NCASE = 5, NVAR_MAX = 24, NOBJ = 2 };
static const double case_time[NCASE] = {0, 1, 2, 3, 4};
static const char *case_name[NCASE] = {"0%", "10%", "25%", "50%", "centre"};
static const double case_disp[NCASE] = {0, 10, 25, 50, 0};
static const int lin_set[4] = {4, 8, 16, 32}, sec_set[4] = {0, 1, 2, 4};

typedef struct variant {
    char name[32];
    bn_rt_method method;
    int linear, secant;      /* localized */
    int reads;               /* texture reads per lookup (docs/runtime.md) */
} variant;

typedef struct result {
    double rel, maxabs, ms;  /* error vs the reference, median frame time */
    double rel_ldr;          /* the same on min(L, 1) (what the present pass shows at exposure 1) */
} result;

typedef struct objdata {
    const char *name;
    const char *level;
    char baked[PATH_MAX];
    double bake_s;
    int probe_size;
    result res[NCASE][NVAR_MAX];
    result half[NVAR_MAX];   /* the 50 % view, distance stored as HALF */
    double noise[NCASE];     /* the reference mean's relative noise */
    double ref_s[NCASE];     /* reference render time (both seeds) */
    int pixels[NCASE];
    double spread_centre;    /* largest relative RMSE between two runtime images at the centre */
} objdata;

typedef struct bench {
    int size, spp, frames, probe_size, probe_spp, threads, quiet;
    double fill;
    double view[3];          /* from the object toward the camera */
    const char *data_dir;
    char work[PATH_MAX];
    variant var[NVAR_MAX];
    int nvar;
    objdata obj[NOBJ];
    char machine[300], renderer[300];
    const char *images;
    const bn_bench_io *io;
} bench;

static void make_variants(bench *b, int probe_size)
{
    b->nvar = 0;
    variant *v = &b->var[b->nvar++];
    snprintf(v->name, sizeof v->name, "classical");
    v->method = BN_RT_METHOD_CLASSICAL, v->linear = v->secant = 0, v->reads = 1;
    v = &b->var[b->nvar++];
    snprintf(v->name, sizeof v->name, "box projection");
    v->method = BN_RT_METHOD_BOX, v->linear = v->secant = 0, v->reads = 1;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            v = &b->var[b->nvar++];
            snprintf(v->name, sizeof v->name, "impostor %d x %d", lin_set[i], sec_set[j]);
            v->method = BN_RT_METHOD_LOCALIZED, v->linear = lin_set[i], v->secant = sec_set[j];
            v->reads = lin_set[i] + sec_set[j] + 2; /* + the classical distance and the radiance */
        }
    v = &b->var[b->nvar++];
    snprintf(v->name, sizeof v->name, "converged search");
    v->method = BN_RT_METHOD_REFERENCE, v->linear = 4 * probe_size, v->secant = 8;
    v->reads = 4 * probe_size + 8 + 2;
}

static void set_variant(bn_rt_frame_desc *fd, const variant *v)
{
    fd->method = v->method;
    fd->linear_steps = v->method == BN_RT_METHOD_LOCALIZED ? v->linear : 0;
    fd->linear_min = 0;
    fd->secant_steps = v->method == BN_RT_METHOD_LOCALIZED ? (v->secant == 0 ? BN_RT_SECANT_NONE : v->secant) : 0;
    fd->fresnel = BN_RT_FRESNEL_FITTED;
}

/* ---- the bake's log (user: the bn_bench_io) ---- */

static void bake_log(void *user, int verbose, const char *line)
{
    const bn_bench_io *io = user;
    if (!verbose)
        fprintf(io->err, "%s %s: bake: %s\n", io->prog, CMD, line);
}

/* ---- the HALF distance copy of a baked level ---- */

static float half_round(float x)
{
    /* round to the nearest IEEE binary16 value (finite range; the distances
     * are within the probe's far, a power of two <= 65504) */
    if (!(x > 0))
        return x;
    int e;
    frexpf(x, &e);                    /* x = m 2^e, m in [0.5, 1) */
    int sh = e - 11;                  /* 11 significant bits */
    if (e < -13)
        sh = -24;                     /* subnormal halves: a fixed step of 2^-24 */
    float q = ldexpf(1.0f, sh);
    return rintf(x / q) * q;
}

static int copy_file(const char *from, const char *to)
{
    FILE *a = fopen(from, "rb"), *b = a ? fopen(to, "wb") : NULL;
    int ok = a && b;
    char buf[65536];
    size_t n;
    while (ok && (n = fread(buf, 1, sizeof buf, a)) > 0)
        ok = fwrite(buf, 1, n, b) == n;
    if (a)
        fclose(a);
    if (b && fclose(b) != 0)
        ok = 0;
    return ok;
}

/* dir/stem.gltf, .bin and the probe EXR with HALF distances, into half_dir. */
static bn_result make_half_copy(const char *baked, const char *half_dir, char *out, size_t cap, bn_error *err)
{
    char dir[PATH_MAX], stem[PATH_MAX], a[PATH_MAX + 64], b[PATH_MAX + 64];
    snprintf(dir, sizeof dir, "%s", baked);
    char *sl = strrchr(dir, '/');
    const char *base = sl ? sl + 1 : baked;
    snprintf(stem, sizeof stem, "%s", base);
    char *dot = strrchr(stem, '.');
    if (dot)
        *dot = '\0';
    if (sl)
        *sl = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    mkdir(half_dir, 0755);
    const char *ext[2] = {".gltf", ".bin"};
    for (int k = 0; k < 2; k++) {
        snprintf(a, sizeof a, "%s/%s%s", dir, stem, ext[k]);
        snprintf(b, sizeof b, "%s/%s%s", half_dir, stem, ext[k]);
        if (!copy_file(a, b))
            return bn_error_set(err, BN_ERR_IO, "%s: cannot copy to %s", a, b);
    }
    snprintf(a, sizeof a, "%s/%s.probe0.radiance.exr", dir, stem);
    snprintf(b, sizeof b, "%s/%s.probe0.radiance.exr", half_dir, stem);
    bn_cube_chain c;
    bn_exr_read_info info;
    bn_result r = bn_exr_read_cube_chain(a, &c, &info, err);
    if (r != BN_OK)
        return r;
    for (int l = 0; l < c.levels; l++) {
        size_t n = (size_t)6 * c.level[l].size * c.level[l].size;
        for (size_t i = 0; c.level[l].distance && i < n; i++)
            c.level[l].distance[i] = half_round(c.level[l].distance[i]);
    }
    bn_exr_write_options o = {BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_HALF, "radiance"};
    r = bn_exr_write_cube_chain(b, &c, &o, err);
    bn_cube_chain_free(&c);
    snprintf(out, cap, "%s/%s.gltf", half_dir, stem);
    return r;
}

static int var_index(const bench *b, bn_rt_method m, int lin, int sec);

/* ---- one object ---- */

/* dir/object_case_name.png of a linear RGBA image (rows bottom to top). */
static void save_png(const bench *b, const char *obj, int ci, const char *name, const float *rgba)
{
    const bn_bench_io *io = b->io;
    if (!b->images)
        return;
    int n = b->size * b->size;
    unsigned char *px = malloc((size_t)n * 4);
    if (!px)
        return;
    for (int p = 0; p < n; p++) {
        for (int k = 0; k < 3; k++)
            px[4 * p + k] = bn_bench_srgb8(rgba[4 * p + k]);
        px[4 * p + 3] = 255;
    }
    char path[PATH_MAX + 128], nm[64];
    snprintf(nm, sizeof nm, "%s", name);
    for (char *q = nm; *q; q++)
        if (*q == ' ')
            *q = '_';
    snprintf(path, sizeof path, "%s/%s_%s_%s.png", b->images, obj, case_name[ci] + (ci == 4 ? 0 : 0), nm);
    for (char *q = strrchr(path, '/'); q && *q; q++)
        if (*q == '%')
            *q = 'p';
    bn_error err = {0};
    if (bn_rt_write_png_rgba8(path, b->size, b->size, px, &err) != BN_OK)
        bn_bench_error(io, CMD, "%s", err.msg);
    free(px);
}

static bn_result view_camera(const bench *b, const bn_rt_asset *a, int node, double t, bn_rt_camera *cam, bn_error *err)
{
    double mn[3], mx[3];
    if (!bn_rt_asset_node_bounds(a, node, t, mn, mx))
        return bn_error_set(err, BN_ERR_INVALID, "the dynamic metal has no bounds");
    double c[3], eye[3], u[3] = {b->view[0], b->view[1], b->view[2]};
    double ul = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int k = 0; k < 3; k++) {
        c[k] = 0.5 * (mn[k] + mx[k]);
        eye[k] = c[k] + 3.0 * u[k] / ul;
    }
    bn_rt_camera_look_at(cam, eye, c, NULL, 45.0 * 3.14159265358979323846 / 180.0);
    bn_rt_camera_frame_bounds(cam, mn, mx, b->fill, 1.0);
    return BN_OK;
}

/* Render the runtime variants of one view into imgs (nvar x n x 4) and time them round robin. */
static bn_result runtime_view(const bench *b, bn_rt_context *ctx, bn_rt_frames *fr, const bn_rt_asset *a,
                              const bn_rt_camera *cam, double t, float *imgs, double *ms, int timed, bn_error *err)
{
    int n = b->size * b->size;
    bn_rt_frame_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.camera = cam;
    fd.width = b->size;
    fd.height = b->size;
    fd.time = t;
    fd.output = BN_RT_OUTPUT_HDR;
    bn_result r = BN_OK;
    for (int v = 0; v < b->nvar && r == BN_OK; v++) {
        set_variant(&fd, &b->var[v]);
        r = bn_rt_frames_prepare(fr, a, &fd, err);
        if (r == BN_OK)
            r = bn_rt_render_frame(fr, a, &fd, NULL, err);
        if (r == BN_OK)
            r = bn_rt_frame_read_rgba32f(fr, imgs + (size_t)v * n * 4, NULL, NULL, err);
    }
    if (r != BN_OK || !timed)
        return r;
    int rounds = b->frames;
    double *tt = malloc((size_t)b->nvar * rounds * sizeof *tt);
    if (!tt)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    for (int v = 0; v < b->nvar && r == BN_OK; v++) /* warm-up */
        for (int k = 0; k < 2 && r == BN_OK; k++) {
            set_variant(&fd, &b->var[v]);
            r = bn_bench_frame_timed(ctx, fr, a, &fd, NULL, err);
        }
    for (int k = 0; k < rounds && r == BN_OK; k++)
        for (int v = 0; v < b->nvar && r == BN_OK; v++) {
            set_variant(&fd, &b->var[v]);
            r = bn_bench_frame_timed(ctx, fr, a, &fd, &tt[(size_t)v * rounds + k], err);
        }
    for (int v = 0; v < b->nvar && r == BN_OK; v++)
        ms[v] = bn_median(tt + (size_t)v * rounds, rounds);
    free(tt);
    return r;
}

static bn_result run_object(bench *b, objdata *o, bn_rt_context *ctx, bn_rt_frames *fr, bn_error *err)
{
    const bn_bench_io *io = b->io;
    /* bake */
    char out_dir[PATH_MAX + 32];
    snprintf(out_dir, sizeof out_dir, "%s/%s", b->work, o->name);
    snprintf(o->baked, sizeof o->baked, "%s/%s.gltf", out_dir, o->name);
    if (!b->quiet)
        fprintf(io->err, "%s %s: baking %s (probe %d, %d spp)\n", io->prog, CMD, o->level, b->probe_size, b->probe_spp);
    bn_result r = bn_bench_bake_level(io, o->level, o->baked, b->data_dir, "silver=Ag", b->probe_size, b->probe_spp,
                                BN_BAKE_SPECULAR_AUTO, b->threads, bake_log, &o->bake_s, err);
    o->probe_size = b->probe_size;
    if (r != BN_OK)
        return r;
    bn_rt_asset *a = NULL, *ah = NULL;
    bn_ref_scene *rs = NULL;
    bn_rt_asset_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.path = o->baked;
    int n = b->size * b->size;
    float *imgs = malloc((size_t)b->nvar * n * 4 * sizeof(float));
    unsigned char *mask = malloc((size_t)n);
    double *ms = calloc((size_t)b->nvar, sizeof(double));
    if (!imgs || !mask || !ms) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        goto done;
    }
    int node = -1;
    if ((r = bn_bench_open_level(ctx, o->baked, b->data_dir, b->threads, &a, &node, &rs, err)) != BN_OK)
        goto done;
    for (int ci = 0; ci < NCASE && r == BN_OK; ci++) {
        double t = case_time[ci];
        bn_rt_camera cam;
        if ((r = view_camera(b, a, node, t, &cam, err)) != BN_OK)
            break;
        /* the reference: two seeds */
        if (!b->quiet)
            fprintf(io->err, "%s %s: %s %s: reference (2 x %d spp)\n", io->prog, CMD, o->name, case_name[ci], b->spp);
        float *ref = malloc((size_t)n * 4 * sizeof(float));
        if (!ref) {
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
            break;
        }
        if ((r = bn_bench_ref_pair(rs, a, &cam, t, b->size, b->spp, mask, ref, &o->pixels[ci], &o->noise[ci],
                                   &o->ref_s[ci], err)) != BN_OK) {
            free(ref);
            break;
        }
        /* the runtime */
        if (!b->quiet)
            fprintf(io->err, "%s %s: %s %s: runtime (%d variants, %d rounds)\n", io->prog, CMD, o->name,
                    case_name[ci], b->nvar, b->frames);
        r = runtime_view(b, ctx, fr, a, &cam, t, imgs, ms, 1, err);
        for (int v = 0; v < b->nvar && r == BN_OK; v++) {
            bn_bench_rel_rmse_max(imgs + (size_t)v * n * 4, ref, mask, n, &o->res[ci][v].rel, &o->res[ci][v].maxabs);
            o->res[ci][v].rel_ldr = bn_bench_rel_rmse_ldr(imgs + (size_t)v * n * 4, ref, mask, n);
            o->res[ci][v].ms = ms[v];
        }
        if (r == BN_OK && b->images) {
            save_png(b, o->name, ci, "reference", ref);
            int keep[5] = {var_index(b, BN_RT_METHOD_CLASSICAL, 0, 0), var_index(b, BN_RT_METHOD_BOX, 0, 0),
                           var_index(b, BN_RT_METHOD_LOCALIZED, 8, 1), var_index(b, BN_RT_METHOD_LOCALIZED, 16, 1),
                           var_index(b, BN_RT_METHOD_REFERENCE, 0, 0)};
            for (int k = 0; k < 5; k++)
                save_png(b, o->name, ci, b->var[keep[k]].name, imgs + (size_t)keep[k] * n * 4);
            /* |converged search - reference| x 4 over the mask (out of it: dark blue) */
            float *df = malloc((size_t)n * 4 * sizeof(float));
            const float *cv = imgs + (size_t)keep[4] * n * 4;
            for (int p = 0; df && p < n; p++)
                for (int k = 0; k < 4; k++)
                    df[4 * p + k] = mask[p] ? 4.0f * fabsf(cv[4 * p + k] - ref[4 * p + k]) : (k == 2 ? 0.05f : 0.0f);
            if (df)
                save_png(b, o->name, ci, "diff converged x4", df);
            free(df);
        }
        if (r == BN_OK && ci == 4) {
            /* agreement at the centre: the largest difference between two runtime images */
            double mxs = 0, dummy;
            for (int v = 0; v < b->nvar; v++)
                for (int u = 0; u < v; u++) {
                    double e;
                    bn_bench_rel_rmse_max(imgs + (size_t)v * n * 4, imgs + (size_t)u * n * 4, mask, n, &e, &dummy);
                    mxs = fmax(mxs, e);
                }
            o->spread_centre = mxs;
        }
        if (r == BN_OK && ci == 3) {
            /* HALF distances at 50 % */
            char hdir[PATH_MAX + 64], hgltf[PATH_MAX + 128];
            snprintf(hdir, sizeof hdir, "%s/%s_half", b->work, o->name);
            r = make_half_copy(o->baked, hdir, hgltf, sizeof hgltf, err);
            if (r == BN_OK) {
                bn_rt_asset_desc hd = ad;
                hd.path = hgltf;
                r = bn_rt_asset_load(ctx, &hd, &ah, err);
            }
            if (r == BN_OK)
                r = runtime_view(b, ctx, fr, ah, &cam, t, imgs, ms, 0, err);
            for (int v = 0; v < b->nvar && r == BN_OK; v++)
                bn_bench_rel_rmse_max(imgs + (size_t)v * n * 4, ref, mask, n, &o->half[v].rel, &o->half[v].maxabs);
            bn_rt_asset_free(ah);
            ah = NULL;
        }
        free(ref);
    }
done:
    free(imgs);
    free(mask);
    free(ms);
    bn_ref_scene_close(rs);
    bn_rt_asset_free(a);
    return r;
}

/* ---- outputs ---- */

/* The best impostor setting with reads <= max_reads at a case (index into var), -1. */
static int best_impostor(const bench *b, const objdata *o, int ci, int max_reads)
{
    int best = -1;
    for (int v = 0; v < b->nvar; v++)
        if (b->var[v].method == BN_RT_METHOD_LOCALIZED && b->var[v].reads <= max_reads &&
            (best < 0 || o->res[ci][v].rel < o->res[ci][best].rel))
            best = v;
    return best;
}

static int var_index(const bench *b, bn_rt_method m, int lin, int sec)
{
    for (int v = 0; v < b->nvar; v++)
        if (b->var[v].method == m && (m != BN_RT_METHOD_LOCALIZED || (b->var[v].linear == lin && b->var[v].secant == sec)))
            return v;
    return -1;
}

typedef struct target_row {
    char what[160], value[200];
    int pass;
} target_row;

static int targets(const bench *b, target_row *t)
{
    int nt = 0;
    for (int oi = 0; oi < NOBJ; oi++) {
        const objdata *o = &b->obj[oi];
        int bi = best_impostor(b, o, 3, 16), cl = var_index(b, BN_RT_METHOD_CLASSICAL, 0, 0);
        int bx = var_index(b, BN_RT_METHOD_BOX, 0, 0);
        double e = bi >= 0 ? o->res[3][bi].rel : NAN, ec = o->res[3][cl].rel, eb = o->res[3][bx].rel;
        snprintf(t[nt].what, sizeof t[nt].what, "%s at 50 %%: best impostor with <= 16 reads <= 1/10 of classical", o->name);
        t[nt].pass = bi >= 0 && e <= ec / 10;
        snprintf(t[nt].value, sizeof t[nt].value, "%s: %.4f vs classical %.4f (1/%.1f)", bi >= 0 ? b->var[bi].name : "-",
                 e, ec, ec / e);
        nt++;
        snprintf(t[nt].what, sizeof t[nt].what, "%s at 50 %%: best impostor with <= 16 reads <= 1/5 of box projection", o->name);
        t[nt].pass = bi >= 0 && e <= eb / 5;
        snprintf(t[nt].value, sizeof t[nt].value, "%s: %.4f vs box %.4f (1/%.1f)", bi >= 0 ? b->var[bi].name : "-", e,
                 eb, eb / e);
        nt++;
        /* at the centre: every method within 2 x the reference's noise of the others */
        double lo = INFINITY, hi = 0;
        for (int v = 0; v < b->nvar; v++) {
            lo = fmin(lo, o->res[4][v].rel);
            hi = fmax(hi, o->res[4][v].rel);
        }
        snprintf(t[nt].what, sizeof t[nt].what, "%s at the probe centre: all methods agree within noise", o->name);
        t[nt].pass = hi - lo <= 2 * o->noise[4];
        snprintf(t[nt].value, sizeof t[nt].value,
                 "errors %.4f .. %.4f (spread %.4f <= 2 x reference noise %.4f); runtime images differ by <= %.4f",
                 lo, hi, hi - lo, o->noise[4], o->spread_centre);
        nt++;
    }
    return nt;
}

static void print_report(const bench *b, FILE *f, int md)
{
    target_row t[8];
    int nt = targets(b, t);
    if (md) {
        fprintf(f, "Machine: %s; renderer %s. Frames %dx%d; probe %d^2 x 6, %d rays per texel; reference %d spp x 2 "
                   "seeds; median of %d round-robin frames.\n\n",
                b->machine, b->renderer, b->size, b->size, b->probe_size, b->probe_spp, b->spp, b->frames);
        fprintf(f, "Command: `burnish bench reflection --sphere samples/cornell/cornell_refl_sphere.gltf --cube "
                   "samples/cornell/cornell_refl_cube.gltf --probe-size %d --probe-spp %d --size %d --spp %d --frames %d "
                   "--fill %g --view %g,%g,%g` (`make bench` adds the outputs).\n\n",
                b->probe_size, b->probe_spp, b->size, b->spp, b->frames, b->fill, b->view[0], b->view[1], b->view[2]);
    } else {
        fprintf(f, "machine: %s\nrenderer: %s\n", b->machine, b->renderer);
    }
    for (int oi = 0; oi < NOBJ; oi++) {
        const objdata *o = &b->obj[oi];
        int cl = var_index(b, BN_RT_METHOD_CLASSICAL, 0, 0);
        if (md) {
            fprintf(f, "**%s** (bake %.1f s). Relative RMSE over the metal pixels against the reference, per "
                       "displacement from the probe centre; max abs error and median frame time at 50 %%.\n\n",
                    o->name, o->bake_s);
            fprintf(f, "| method | reads | 0 %% | 10 %% | 25 %% | 50 %% | centre | 50 %%, min(L, 1) | max abs 50 %% | ms 50 %% |"
                       " x classical | 50 %%, HALF distance |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        } else {
            fprintf(f, "\n%s (bake %.1f s): relative RMSE vs the reference; max abs and median ms at 50 %%\n", o->name,
                    o->bake_s);
            fprintf(f, "%-20s %6s %8s %8s %8s %8s %8s %8s %10s %8s %8s %10s\n", "method", "reads", "0%", "10%", "25%",
                    "50%", "centre", "50% LDR", "max abs", "ms", "x class", "50% HALF");
        }
        for (int v = 0; v < b->nvar; v++) {
            const result *r = o->res[0] + v;
            (void)r;
            if (md)
                fprintf(f, "| %s | %d | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.2f | %.2f | %.4f |\n",
                        b->var[v].name, b->var[v].reads, o->res[0][v].rel, o->res[1][v].rel, o->res[2][v].rel,
                        o->res[3][v].rel, o->res[4][v].rel, o->res[3][v].rel_ldr, o->res[3][v].maxabs, o->res[3][v].ms,
                        o->res[3][v].ms / o->res[3][cl].ms, o->half[v].rel);
            else
                fprintf(f, "%-20s %6d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %10.4f %8.2f %8.2f %10.4f\n",
                        b->var[v].name, b->var[v].reads, o->res[0][v].rel, o->res[1][v].rel, o->res[2][v].rel,
                        o->res[3][v].rel, o->res[4][v].rel, o->res[3][v].rel_ldr, o->res[3][v].maxabs, o->res[3][v].ms,
                        o->res[3][v].ms / o->res[3][cl].ms, o->half[v].rel);
        }
        if (md)
            fprintf(f, "| *reference noise* | | %.4f | %.4f | %.4f | %.4f | %.4f | | | | | |\n\n"
                       "Metal pixels: %d, %d, %d, %d, %d; reference time (both seeds): %.0f, %.0f, %.0f, %.0f, %.0f s.\n\n",
                    o->noise[0], o->noise[1], o->noise[2], o->noise[3], o->noise[4], o->pixels[0], o->pixels[1],
                    o->pixels[2], o->pixels[3], o->pixels[4], o->ref_s[0], o->ref_s[1], o->ref_s[2], o->ref_s[3],
                    o->ref_s[4]);
        else
            fprintf(f, "%-20s %6s %8.4f %8.4f %8.4f %8.4f %8.4f\nmetal pixels %d %d %d %d %d\n", "reference noise", "",
                    o->noise[0], o->noise[1], o->noise[2], o->noise[3], o->noise[4], o->pixels[0], o->pixels[1],
                    o->pixels[2], o->pixels[3], o->pixels[4]);
    }
    if (md)
        fprintf(f, "Targets:\n\n| | target | measured |\n|---|---|---|\n");
    else
        fprintf(f, "\ntargets:\n");
    for (int i = 0; i < nt; i++) {
        if (md)
            fprintf(f, "| %s | %s | %s |\n", t[i].pass ? "PASS" : "FAIL", t[i].what, t[i].value);
        else
            fprintf(f, "  %s  %s: %s\n", t[i].pass ? "PASS" : "FAIL", t[i].what, t[i].value);
    }
}

static void write_tables(const void *user, FILE *f, int csv)
{
    const bench *b = user;
    if (csv) {
        fprintf(f, "object,case,displacement_pct,method,linear,secant,reads,median_ms,rel_rmse,max_abs,ref_noise,"
                      "metal_pixels,rel_rmse_ldr\n");
        for (int oi = 0; oi < NOBJ; oi++)
            for (int ci = 0; ci < NCASE; ci++)
                for (int v = 0; v < b->nvar; v++) {
                    const objdata *o = &b->obj[oi];
                    fprintf(f, "%s,%s,%g,%s,%d,%d,%d,%.4f,%.6g,%.6g,%.6g,%d,%.6g\n", o->name, case_name[ci],
                            case_disp[ci], b->var[v].name, b->var[v].linear, b->var[v].secant, b->var[v].reads,
                            o->res[ci][v].ms, o->res[ci][v].rel, o->res[ci][v].maxabs, o->noise[ci], o->pixels[ci],
                            o->res[ci][v].rel_ldr);
                }
        for (int oi = 0; oi < NOBJ; oi++)
            for (int v = 0; v < b->nvar; v++)
                fprintf(f, "%s,50%% half distance,50,%s,%d,%d,%d,,%.6g,%.6g,%.6g,%d,\n", b->obj[oi].name,
                        b->var[v].name, b->var[v].linear, b->var[v].secant, b->var[v].reads, b->obj[oi].half[v].rel,
                        b->obj[oi].half[v].maxabs, b->obj[oi].noise[3], b->obj[oi].pixels[3]);
    } else {
        print_report(b, f, 1);
    }
}

static int run_gnuplot(const bench *b, const char *png, const char *script_body, bn_error *err)
{
    char gp[PATH_MAX + 32];
    snprintf(gp, sizeof gp, "%s/plot.gp", b->work);
    return bn_bench_gnuplot_png(gp, png, 1000, 620, script_body, err);
}

static int plot_pareto(const bench *b, const char *png, bn_error *err)
{
    char dat[PATH_MAX + 32];
    snprintf(dat, sizeof dat, "%s/pareto.dat", b->work);
    FILE *f = fopen(dat, "w");
    if (!f) {
        bn_error_set(err, BN_ERR_IO, "%s: %s", dat, strerror(errno));
        return -1;
    }
    for (int oi = 0; oi < NOBJ; oi++) {
        fprintf(f, "# %s\n", b->obj[oi].name);
        for (int v = 0; v < b->nvar; v++) {
            char label[40];
            snprintf(label, sizeof label, "%s", b->var[v].name);
            if (b->var[v].method == BN_RT_METHOD_LOCALIZED)
                snprintf(label, sizeof label, "%dx%d", b->var[v].linear, b->var[v].secant);
            else if (b->var[v].method == BN_RT_METHOD_BOX)
                snprintf(label, sizeof label, "box");
            else if (b->var[v].method == BN_RT_METHOD_REFERENCE)
                snprintf(label, sizeof label, "converged");
            fprintf(f, "%.4f %.6g \"%s\"\n", b->obj[oi].res[3][v].ms, fmax(b->obj[oi].res[3][v].rel, 1e-5), label);
        }
        fprintf(f, "\n\n");
    }
    fclose(f);
    char body[4096];
    snprintf(body, sizeof body,
             "set title 'Thesis II at 50 %% displacement: error against frame time (llvmpipe, %dx%d)'\n"
             "set logscale xy\nset grid\nset xlabel 'median frame time (ms, log scale)'\n"
             "set ylabel 'relative RMSE over the metal pixels vs the reference'\nset key top right\n"
             "plot '%s' index 0 using 1:2 with points pt 7 ps 1.2 title 'sphere', "
             "'' index 0 using 1:2:3 with labels offset 0,0.8 font ',7' notitle, "
             "'' index 1 using 1:2 with points pt 5 ps 1.2 title 'cube', "
             "'' index 1 using 1:2:3 with labels offset 0,-0.8 font ',7' notitle, "
             "%.6g with lines dt 2 lc rgb '#808080' title 'sphere: reference noise', "
             "%.6g with lines dt 3 lc rgb '#404040' title 'cube: reference noise'\n",
             b->size, b->size, dat, fmax(b->obj[0].noise[3], 1e-5), fmax(b->obj[1].noise[3], 1e-5));
    return run_gnuplot(b, png, body, err);
}

static int plot_displacement(const bench *b, const char *png, bn_error *err)
{
    char dat[PATH_MAX + 32];
    snprintf(dat, sizeof dat, "%s/displacement.dat", b->work);
    FILE *f = fopen(dat, "w");
    if (!f) {
        bn_error_set(err, BN_ERR_IO, "%s: %s", dat, strerror(errno));
        return -1;
    }
    /* columns: displacement, classical, box, 8x1, 16x1, best <= 16 reads, converged, noise */
    for (int oi = 0; oi < NOBJ; oi++) {
        const objdata *o = &b->obj[oi];
        fprintf(f, "# %s\n", o->name);
        int cl = var_index(b, BN_RT_METHOD_CLASSICAL, 0, 0), bx = var_index(b, BN_RT_METHOD_BOX, 0, 0);
        int i81 = var_index(b, BN_RT_METHOD_LOCALIZED, 8, 1), i161 = var_index(b, BN_RT_METHOD_LOCALIZED, 16, 1);
        int cv = var_index(b, BN_RT_METHOD_REFERENCE, 0, 0);
        for (int ci = 0; ci < 4; ci++) {
            int bi = best_impostor(b, o, ci, 16);
            fprintf(f, "%g %.6g %.6g %.6g %.6g %.6g %.6g %.6g\n", case_disp[ci], o->res[ci][cl].rel, o->res[ci][bx].rel,
                    o->res[ci][i81].rel, o->res[ci][i161].rel, bi >= 0 ? o->res[ci][bi].rel : NAN, o->res[ci][cv].rel,
                    o->noise[ci]);
        }
        fprintf(f, "\n\n");
    }
    fclose(f);
    char body[4096];
    snprintf(body, sizeof body,
             "set multiplot layout 1,2 title 'Thesis II: error against the displacement from the probe centre'\n"
             "set logscale y\nset grid\nset xlabel 'displacement (%% of the room half size)'\n"
             "set ylabel 'relative RMSE vs the reference'\nset key top left font ',8'\n"
             "do for [i=0:1] {\n"
             "  set title (i == 0 ? 'sphere' : 'cube')\n"
             "  plot '%s' index i using 1:2 with linespoints lw 2 title 'classical', "
             "'' index i using 1:3 with linespoints lw 2 title 'box projection', "
             "'' index i using 1:4 with linespoints title 'impostor 8x1', "
             "'' index i using 1:5 with linespoints title 'impostor 16x1', "
             "'' index i using 1:6 with linespoints lw 2 title 'best impostor <= 16 reads', "
             "'' index i using 1:7 with linespoints dt 2 title 'converged search', "
             "'' index i using 1:8 with lines dt 3 lc rgb '#606060' title 'reference noise'\n"
             "}\nunset multiplot\n",
             dat);
    return run_gnuplot(b, png, body, err);
}

int bn_bench_reflection(const bn_bench_io *io, int argc, char **argv)
{
    enum { O_SPHERE = 256, O_CUBE, O_FILL, O_PARETO, O_DISP, O_IMAGES, O_VIEW };
    static const struct option opts[] = {
        {"sphere", required_argument, 0, O_SPHERE}, {"cube", required_argument, 0, O_CUBE},
        BN_BENCH_RUN_OPTIONS,                       BN_BENCH_REF_OPTIONS,
        {"fill", required_argument, 0, O_FILL},     {"plot-pareto", required_argument, 0, O_PARETO},
        {"plot-displacement", required_argument, 0, O_DISP}, {"images", required_argument, 0, O_IMAGES},
        {"view", required_argument, 0, O_VIEW},     {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0},
    };
    static bench b; /* large: the results of every case */
    memset(&b, 0, sizeof b);
    b.io = io;
    bn_bench_opts o = {.size = 160, .spp = 64, .frames = 21, .probe_size = 128, .probe_spp = 16};
    b.fill = 1.2;
    b.view[0] = -0.3, b.view[1] = -0.6, b.view[2] = -0.75;
    const char *pareto = NULL, *disp = NULL;
    b.obj[0].name = "sphere";
    b.obj[1].name = "cube";
    int c, v;
    optind = 1;
    while ((c = getopt_long(argc, argv, "qh", opts, NULL)) != -1) {
        switch (c) {
        case O_SPHERE: b.obj[0].level = optarg; break;
        case O_CUBE: b.obj[1].level = optarg; break;
        case O_FILL: if (!bn_bench_parse_double(io, CMD, "--fill", optarg, 0.1, 2.0, &b.fill)) return BN_BENCH_EXIT_USAGE; break;
        case O_PARETO: pareto = optarg; break;
        case O_DISP: disp = optarg; break;
        case O_IMAGES: b.images = optarg; break;
        case O_VIEW: {
            int used = 0;
            if (sscanf(optarg, "%lf,%lf,%lf%n", &b.view[0], &b.view[1], &b.view[2], &used) != 3 || optarg[used] ||
                !(b.view[0] * b.view[0] + b.view[1] * b.view[1] + b.view[2] * b.view[2] > 0)) {
                bn_bench_error(io, CMD, "--view: expected DX,DY,DZ (not all 0), got \"%s\"", optarg);
                return BN_BENCH_EXIT_USAGE;
            }
            break;
        }
        case 'h': return bn_bench_help(io, help, 1);
        default:
            if ((v = bn_bench_other_opt(io, CMD, help, c, optarg, &o)) >= 0)
                return v;
        }
    }
    b.size = o.size, b.frames = o.frames, b.threads = o.threads, b.quiet = o.quiet;
    b.spp = o.spp, b.probe_size = o.probe_size, b.probe_spp = o.probe_spp;
    const char *csv = o.csv, *md = o.md, *work = o.work, *data = o.data;
    if (!bn_bench_required(io, CMD, argc, argv, optind, b.obj[0].level && b.obj[1].level,
                           "--sphere and --cube are required (see --help)"))
        return BN_BENCH_EXIT_USAGE;
    const char *levels[NOBJ];
    for (int oi = 0; oi < NOBJ; oi++)
        levels[oi] = b.obj[oi].level;
    int irc = bn_bench_check_levels(io, CMD, levels, NOBJ);
    if (irc == BN_BENCH_EXIT_OK)
        irc = bn_bench_data_dir(io, CMD, data, &b.data_dir);
    if (irc != BN_BENCH_EXIT_OK)
        return irc;
    int temp = !work;
    int wrc = bn_bench_work_dir(io, CMD, work, b.work, sizeof b.work);
    if (wrc != BN_BENCH_EXIT_OK)
        return wrc;
    if (b.images && mkdir(b.images, 0755) != 0 && errno != EEXIST) {
        bn_bench_error(io, CMD, "%s: %s", b.images, strerror(errno));
        return BN_BENCH_EXIT_OUTPUT;
    }
    make_variants(&b, b.probe_size);
    bn_bench_machine(b.machine, sizeof b.machine);
    int rc = BN_BENCH_EXIT_INTERNAL;
    bn_error err = {0};
    bn_rt_context *ctx = NULL;
    bn_rt_frames *fr = NULL;
    if (bn_bench_open_gl(io, CMD, b.size, b.size, &ctx, &fr, b.renderer, sizeof b.renderer) != BN_BENCH_EXIT_OK)
        goto done;
    for (int oi = 0; oi < NOBJ; oi++) {
        bn_result r = run_object(&b, &b.obj[oi], ctx, fr, &err);
        if (r != BN_OK) {
            bn_bench_error(io, CMD, "%s: %s", b.obj[oi].level, err.msg);
            rc = bn_bench_level_exit(r);
            goto done;
        }
    }
    print_report(&b, io->out, 0);
    rc = BN_BENCH_EXIT_OK;
    if ((csv && bn_bench_write_table(io, CMD, csv, write_tables, &b, 1) != 0) ||
        (md && bn_bench_write_table(io, CMD, md, write_tables, &b, 0) != 0))
        rc = BN_BENCH_EXIT_OUTPUT;
    if (pareto && plot_pareto(&b, pareto, &err) != 0) {
        bn_bench_error(io, CMD, "%s: %s", pareto, err.msg);
        rc = BN_BENCH_EXIT_OUTPUT;
    }
    if (disp && plot_displacement(&b, disp, &err) != 0) {
        bn_bench_error(io, CMD, "%s: %s", disp, err.msg);
        rc = BN_BENCH_EXIT_OUTPUT;
    }
done:
    bn_rt_frames_destroy(fr);
    bn_rt_context_destroy(ctx);
    if (temp) {
        static const char *sub[4] = {"sphere", "sphere_half", "cube", "cube_half"};
        for (int k = 0; k < 4; k++) {
            char p[PATH_MAX + 32];
            snprintf(p, sizeof p, "%s/%s", b.work, sub[k]);
            bn_bench_rmtree(p);
        }
        bn_bench_rmtree(b.work);
    }
    return rc;
}
