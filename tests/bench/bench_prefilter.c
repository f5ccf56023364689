/* bench_prefilter.c: our GGX prefilter (bake_prefilter.c) against Filament's
 * cmgen, both against a brute-force convolution (make bench; never ctest).
 *
 *   bench_prefilter --env ENV.exr [--out DIR] [--cmgen PATH|none] [--runs N]
 *                   [--texels N] [--size N] [--samples N] [--threads N]
 *
 * 1. ENV (a lat-long EXR, OpenEXR LatLongMap convention, +Y up) becomes a
 *    size^2 cube with the baker's own probe renderer: an empty scene with ENV
 *    as its sky, 16 stratified rays per texel (bake_probe_render), then the
 *    box mip chain.
 * 2. Orientation, proved with markers: a synthetic lat-long with six coloured
 *    discs at known directions is converted by us and by cmgen; each disc must
 *    land on the texel bn_cube_texel_from_dir gives (ours), and cmgen's face
 *    files are mapped to the GL cube by the one axis-reflection that puts all
 *    six discs where they belong (cmgen's face images are GL-addressed: row 0
 *    at t = 0; its default "mirroring" step is what the search finds).
 * 3. Our chain at cmgen's roughness per level (cmgen prints it: level l of its
 *    5-level 256 chain has perceptual roughness 1 - sqrt(1 - l/4), Filament's
 *    lodToPerceptualRoughness: 0, 0.134, 0.293, 0.5, 1), timed per level
 *    (bake_prefilter_ggx one level at a time; median of --runs runs), at
 *    several sample counts.
 * 4. cmgen --format=exr --size=256 --ibl-ld=DIR ENV in the same run, --runs
 *    times; its per-level time is read from its own "Level N" lines as they
 *    arrive on the pipe (so a level's time includes writing that level's six
 *    HALF EXR faces, a few ms). Threads: both use every core.
 * 5. Error: at --texels random texels per level (fixed seed), each result
 *    against a brute-force reference computed in double from that tool's own
 *    level 0 (ours: our cube; cmgen: its m0, which is its input cube): the sum
 *    over every level-0 texel of L D(h) max(0, R.l) times the texel's exact
 *    solid angle, where the lobe is sharp each texel split into m x m cells
 *    read bilinearly. Both results are rounded to HALF first (what both
 *    write). rel RMSE = sqrt(sum |x - ref|^2 / sum |ref|^2) over texels and
 *    channels; max = the largest |x - ref| / |ref| of a texel (RGB norms).
 * Prints a table; writes DIR/prefilter.csv and DIR/prefilter.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bake.h"
#include "bn/bn_brdf.h"
#include "bn/bn_cubemap.h"
#include "bn/bn_exr.h"
#include "bn/bn_timer.h"

enum { MAX_LEVELS = 8, MAX_SWEEP = 8, MAX_RUNS = 15 };
static const char *const face_name[6] = {"px", "nx", "py", "ny", "pz", "nz"};

typedef struct opts {
    const char *env, *out, *cmgen;
    int runs, texels, size, samples, threads;
} opts;

static void shade_none(void *user, const scn_surface *y, const float wo[3], scn_rng *rng, float out[3])
{
    (void)user, (void)y, (void)wo, (void)rng;
    out[0] = out[1] = out[2] = 0.0f;
}

/* lat-long -> cube with the baker's probe renderer (sky only) */
static int latlong_to_cube(const bn_image_rgbf *img, int size, int threads, bn_cube_chain *out)
{
    scn_scene s;
    memset(&s, 0, sizeof s);
    s.has_sky = 1;
    s.sky = *img;
    s.sky_scale = 1.0f;
    const double o[3] = {0, 0, 0};
    bn_error err = {0};
    if (bake_probe_render(&s, o, size, 16, 1.0, shade_none, NULL, 1, threads, out, NULL, &err) != BN_OK) {
        fprintf(stderr, "bench_prefilter: %s\n", err.msg);
        return 0;
    }
    return 1;
}

/* ---- HALF rounding (round to nearest even, 11 significant bits) ---- */
static float to_half(float x)
{
    if (!(fabsf(x) >= 6.103515625e-05f))
        return x; /* subnormal range: not reached by these environments */
    int e;
    double m = frexp((double)x, &e);
    return (float)ldexp(nearbyint(ldexp(m, 11)), e - 11);
}

/* ---- markers ---- */

typedef struct marker {
    double d[3];
    float rgb[3];
} marker;

static void markers_init(marker m[6])
{
    static const double dirs[6][3] = {{0.35, 0.5, 0.79}, {-0.7, 0.25, 0.4},  {0.2, -0.6, -0.55},
                                      {0.85, -0.15, -0.4}, {-0.3, 0.9, -0.2}, {-0.4, -0.3, -0.85}};
    static const float cols[6][3] = {{100, 0, 0}, {0, 100, 0}, {0, 0, 100}, {100, 100, 0}, {0, 100, 100}, {100, 0, 100}};
    for (int k = 0; k < 6; k++) {
        double l = sqrt(dirs[k][0] * dirs[k][0] + dirs[k][1] * dirs[k][1] + dirs[k][2] * dirs[k][2]);
        for (int a = 0; a < 3; a++)
            m[k].d[a] = dirs[k][a] / l, m[k].rgb[a] = cols[k][a];
    }
}

/* OpenEXR LatLongMap pixel (x, y) -> direction (the inverse of scn_sky_radiance) */
static bn_vec3d latlong_dir(double x, double y, int w, int h)
{
    double lon = -2.0 * BN_PI * (x / (w - 1) - 0.5), lat = -BN_PI * (y / (h - 1) - 0.5);
    return bn_v3d(cos(lat) * sin(lon), sin(lat), cos(lat) * cos(lon));
}

static int marker_image(bn_image_rgbf *img, const marker m[6])
{
    img->width = 512, img->height = 256;
    img->rgb = calloc((size_t)img->width * img->height * 3, sizeof(float));
    if (!img->rgb)
        return 0;
    double cr = cos(2.5 * BN_PI / 180.0);
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            bn_vec3d d = latlong_dir(x, y, img->width, img->height);
            float *p = img->rgb + ((size_t)y * img->width + x) * 3;
            p[0] = p[1] = p[2] = 0.01f;
            for (int k = 0; k < 6; k++)
                if (d.x * m[k].d[0] + d.y * m[k].d[1] + d.z * m[k].d[2] > cr)
                    memcpy(p, m[k].rgb, sizeof m[k].rgb);
        }
    return 1;
}

/* the direction of marker m in a cube (6 faces of n^2, GL layout): the centroid
 * of the texels that show its colour, weighted by how strongly they do */
static bn_vec3d marker_centroid(const float *rgb, int n, const marker *m)
{
    double c[3] = {0, 0, 0};
    for (size_t t = 0; t < (size_t)6 * n * n; t++) {
        double on = 1e30, off = 0;
        for (int k = 0; k < 3; k++) {
            if (m->rgb[k] > 0)
                on = fmin(on, rgb[t * 3 + k]);
            else
                off = fmax(off, rgb[t * 3 + k]);
        }
        double w = on - off;
        if (w < 0.05 * m->rgb[0] + 0.05 * m->rgb[1] + 0.05 * m->rgb[2])
            continue;
        bn_vec3d d = bn_cube_dir_from_texel((bn_cube_face)(t / ((size_t)n * n)), (int)(t % n), (int)(t / n % n), n);
        c[0] += w * d.x, c[1] += w * d.y, c[2] += w * d.z;
    }
    return bn_norm3d(bn_v3d(c[0], c[1], c[2]));
}

/* angle in degrees between marker m's direction under reflection `flip` and d */
static double marker_error(const marker *m, int flip, bn_vec3d d)
{
    bn_vec3d e = bn_v3d(flip & 1 ? -m->d[0] : m->d[0], flip & 2 ? -m->d[1] : m->d[1], flip & 4 ? -m->d[2] : m->d[2]);
    return acos(bn_clampd(bn_dot3d(e, d), -1.0, 1.0)) * 180.0 / BN_PI;
}

/* cmgen texel of direction d under reflection `flip` (bit a: negate axis a) */
static size_t mapped_texel(bn_vec3d d, int flip, int n)
{
    bn_vec3d e = bn_v3d(flip & 1 ? -d.x : d.x, flip & 2 ? -d.y : d.y, flip & 4 ? -d.z : d.z);
    int i, j;
    bn_cube_face f = bn_cube_texel_from_dir(e, n, &i, &j);
    return ((size_t)f * n + j) * n + i;
}

/* ---- cmgen ---- */

typedef struct cmgen_run {
    int levels;
    double t_level[MAX_LEVELS]; /* seconds per level */
    double rough[MAX_LEVELS];   /* perceptual roughness it printed */
    double t_total;             /* "IBL prefiltering..." to exit */
} cmgen_run;

static int shell_safe(const char *s)
{
    return strchr(s, '\'') == NULL;
}

static int run_cmgen(const char *cmgen, const char *input, int size, const char *dir, cmgen_run *r)
{
    char cmd[4096];
    if (!shell_safe(cmgen) || !shell_safe(input) || !shell_safe(dir))
        return 0;
    snprintf(cmd, sizeof cmd, "'%s' --format=exr --size=%d '--ibl-ld=%s' '%s' 2>&1", cmgen, size, dir, input);
    memset(r, 0, sizeof *r);
    FILE *p = popen(cmd, "r");
    if (!p)
        return 0;
    char line[512];
    size_t len = 0;
    double t_start = -1, t_lv[MAX_LEVELS + 1];
    int c, nl = 0;
    while ((c = fgetc(p)) != EOF) {
        if (c != '\n' && c != '\r') {
            if (len + 1 < sizeof line)
                line[len++] = (char)c;
            continue;
        }
        line[len] = 0;
        len = 0;
        double now = bn_time_now();
        const char *lv = strstr(line, "Level ");
        if (strstr(line, "IBL prefiltering"))
            t_start = now;
        else if (lv && nl < MAX_LEVELS) {
            int idx = atoi(lv + 6);
            const char *pr = strstr(lv, "(perceptual) = ");
            if (idx == nl) {
                t_lv[nl] = now;
                r->rough[nl] = pr ? atof(pr + 15) : -1;
                nl++;
            }
        }
    }
    int status = pclose(p);
    double t_end = bn_time_now();
    if (status != 0 || nl == 0 || t_start < 0)
        return 0;
    t_lv[nl] = t_end;
    r->levels = nl;
    for (int l = 0; l < nl; l++)
        r->t_level[l] = t_lv[l + 1] - t_lv[l];
    r->t_total = t_end - t_start;
    return 1;
}

/* read cmgen's faces DIR/STEM/m<l>_<face>.exr of level l into a GL cube level
 * under the orientation `flip` */
static int read_cmgen_level(const char *dir, const char *stem, int l, int flip, bn_cube_level *dst)
{
    int n = dst->size;
    bn_image_rgbf faces[6];
    memset(faces, 0, sizeof faces);
    int ok = 1;
    for (int f = 0; f < 6 && ok; f++) {
        char path[4096];
        bn_error err = {0};
        snprintf(path, sizeof path, "%s/%s/m%d_%s.exr", dir, stem, l, face_name[f]);
        if (bn_exr_read_rgb(path, &faces[f], &err) != BN_OK || faces[f].width != n || faces[f].height != n) {
            fprintf(stderr, "bench_prefilter: %s: %s\n", path, err.code ? err.msg : "unexpected size");
            ok = 0;
        }
    }
    for (int f = 0; f < 6 && ok; f++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                size_t src = mapped_texel(bn_cube_dir_from_texel((bn_cube_face)f, i, j, n), flip, n);
                size_t sf = src / ((size_t)n * n), sp = src % ((size_t)n * n);
                memcpy(dst->rgb + (((size_t)f * n + j) * n + i) * 3, faces[sf].rgb + sp * 3, 3 * sizeof(float));
            }
    for (int f = 0; f < 6; f++)
        bn_image_rgbf_free(&faces[f]);
    return ok;
}

/* ---- brute-force reference ---- */

typedef struct bf_src {
    int n;
    size_t count;
    double *dir, *omega, *rgb;
    float *pad; /* 6 faces of (n + 2)^2 RGB with a seam border */
} bf_src;

static void bf_free(bf_src *b)
{
    free(b->dir);
    free(b->omega);
    free(b->rgb);
    free(b->pad);
    memset(b, 0, sizeof *b);
}

static int bf_build(const bn_cube_level *l0, bf_src *b)
{
    int n = l0->size, m = n + 2;
    b->n = n;
    b->count = (size_t)6 * n * n;
    b->dir = malloc(b->count * 3 * sizeof(double));
    b->omega = malloc(b->count * sizeof(double));
    b->rgb = malloc(b->count * 3 * sizeof(double));
    b->pad = malloc((size_t)6 * m * m * 3 * sizeof(float));
    if (!b->dir || !b->omega || !b->rgb || !b->pad)
        return 0;
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                size_t t = ((size_t)f * n + j) * n + i;
                bn_vec3d d = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
                b->dir[t * 3] = d.x, b->dir[t * 3 + 1] = d.y, b->dir[t * 3 + 2] = d.z;
                b->omega[t] = bn_cube_texel_solid_angle(i, j, n);
                for (int c = 0; c < 3; c++)
                    b->rgb[t * 3 + c] = l0->rgb[t * 3 + c];
            }
    for (int f = 0; f < 6; f++)
        for (int j = -1; j <= n; j++)
            for (int i = -1; i <= n; i++) {
                int sf = f, si = i, sj = j;
                if (i < 0 || j < 0 || i >= n || j >= n)
                    sf = (int)bn_cube_texel_from_dir(
                        bn_cube_dir_from_face_st((bn_cube_face)f, (i + 0.5) / n, (j + 0.5) / n), n, &si, &sj);
                memcpy(b->pad + ((size_t)f * m * m + (size_t)(j + 1) * m + (i + 1)) * 3,
                       l0->rgb + (((size_t)sf * n + sj) * n + si) * 3, 3 * sizeof(float));
            }
    return 1;
}

static void bf_bilinear(const bf_src *b, int f, double s, double t, double out[3])
{
    int n = b->n, m = n + 2;
    double x = s * n + 0.5, y = t * n + 0.5;
    int x0 = (int)x, y0 = (int)y;
    x0 = x0 > n ? n : x0;
    y0 = y0 > n ? n : y0;
    double fx = x - x0, fy = y - y0;
    const float *p = b->pad + ((size_t)f * m * m + (size_t)y0 * m + x0) * 3, *q = p + (size_t)m * 3;
    for (int c = 0; c < 3; c++) {
        double a = p[c] + (p[3 + c] - p[c]) * fx, bb = q[c] + (q[3 + c] - q[c]) * fx;
        out[c] = a + (bb - a) * fy;
    }
}

/* the reference in direction r (unit) for GGX alpha; `refine` multiplies the
 * sub-cell count (the self-check) */
static void bf_reference(const bf_src *b, bn_vec3d r, double alpha, int refine, double out[3])
{
    int n = b->n;
    double texel = 2.0 / n;
    int m = (int)ceil(8.0 * texel / alpha); /* cells per texel edge where the lobe is sharp: even, <= 8 */
    m = (m <= 1 ? 1 : (m > 8 ? 8 : m + (m & 1))) * refine;
    double cos_sub = cos(fmin(20.0 * alpha + 4.0 * texel, BN_PI));
    double num[3] = {0, 0, 0}, den = 0;
    for (size_t t = 0; t < b->count; t++) {
        const double *d = b->dir + t * 3;
        double c = r.x * d[0] + r.y * d[1] + r.z * d[2];
        if (m > 1 && c > cos_sub) {
            int f = (int)(t / ((size_t)n * n)), j = (int)(t / n % n), i = (int)(t % n);
            for (int bj = 0; bj < m; bj++)
                for (int bi = 0; bi < m; bi++) {
                    double s = (i + (bi + 0.5) / m) / n, tt = (j + (bj + 0.5) / m) / n;
                    double sc = 2 * s - 1, tc = 2 * tt - 1, q = 1 + sc * sc + tc * tc;
                    bn_vec3d e = bn_norm3d(bn_cube_dir_from_face_st((bn_cube_face)f, s, tt));
                    double cc = bn_dot3d(r, e);
                    if (cc <= 0)
                        continue;
                    double w = bn_ggx_d(sqrt(0.5 * (1 + cc)), alpha) * cc * (texel / m) * (texel / m) / (q * sqrt(q));
                    double l[3];
                    bf_bilinear(b, f, s, tt, l);
                    for (int k = 0; k < 3; k++)
                        num[k] += w * l[k];
                    den += w;
                }
            continue;
        }
        if (c <= 0)
            continue;
        double w = bn_ggx_d(sqrt(0.5 * (1 + c)), alpha) * c * b->omega[t];
        for (int k = 0; k < 3; k++)
            num[k] += w * b->rgb[t * 3 + k];
        den += w;
    }
    for (int k = 0; k < 3; k++)
        out[k] = num[k] / den;
}

typedef struct bf_job {
    const bf_src *src;
    const bn_vec3d *dirs;
    double alpha;
    int refine;
    double *out; /* 3 per direction */
} bf_job;

static void bf_task(void *user, size_t task, int thread)
{
    (void)thread;
    bf_job *jb = user;
    bf_reference(jb->src, jb->dirs[task], jb->alpha, jb->refine, jb->out + task * 3);
}

/* ---- error of a level at the sampled texels ---- */

typedef struct level_err {
    double rmse, max;
} level_err;

static level_err error_at(const bn_cube_level *lv, const size_t *tex, const double *ref, int count)
{
    double se = 0, sr = 0, mx = 0;
    for (int k = 0; k < count; k++) {
        double e2 = 0, r2 = 0;
        for (int c = 0; c < 3; c++) {
            double x = to_half(lv->rgb[tex[k] * 3 + c]), y = ref[k * 3 + c];
            e2 += (x - y) * (x - y);
            r2 += y * y;
        }
        se += e2;
        sr += r2;
        mx = fmax(mx, sqrt(e2 / fmax(r2, 1e-30)));
    }
    level_err e = {sqrt(se / fmax(sr, 1e-30)), mx};
    return e;
}

/* the solid-angle mean of a level's R + G + B */
static double level_mean(const bn_cube_level *lv)
{
    int n = lv->size;
    double m = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double om = bn_cube_texel_solid_angle(i, j, n);
            for (int f = 0; f < 6; f++) {
                const float *p = lv->rgb + (((size_t)f * n + j) * n + i) * 3;
                m += om * ((double)p[0] + p[1] + p[2]);
            }
        }
    return m / (4.0 * BN_PI);
}

/* ---- main ---- */

static int parse(int argc, char **argv, opts *o)
{
    o->env = NULL, o->out = "build/bench", o->cmgen = "cmgen";
    o->runs = 3, o->texels = 256, o->size = 256, o->samples = 0, o->threads = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!v)
            return 0;
        if (!strcmp(a, "--env"))
            o->env = v;
        else if (!strcmp(a, "--out"))
            o->out = v;
        else if (!strcmp(a, "--cmgen"))
            o->cmgen = v;
        else if (!strcmp(a, "--runs"))
            o->runs = atoi(v);
        else if (!strcmp(a, "--texels"))
            o->texels = atoi(v);
        else if (!strcmp(a, "--size"))
            o->size = atoi(v);
        else if (!strcmp(a, "--samples"))
            o->samples = atoi(v);
        else if (!strcmp(a, "--threads"))
            o->threads = atoi(v);
        else
            return 0;
        i++;
    }
    return o->env && o->runs >= 1 && o->runs <= MAX_RUNS && o->texels >= 1 && o->size >= 32 &&
           !(o->size & (o->size - 1));
}

/* the directory part and stem of a path: "a/b/Env.exr" -> "Env" */
static void stem_of(const char *path, char *stem, size_t cap)
{
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    snprintf(stem, cap, "%s", b);
    char *dot = strrchr(stem, '.');
    if (dot)
        *dot = 0;
}

int main(int argc, char **argv)
{
    opts o;
    if (!parse(argc, argv, &o)) {
        fprintf(stderr, "usage: bench_prefilter --env ENV.exr [--out DIR] [--cmgen PATH|none] [--runs N<=15] "
                        "[--texels N] [--size POT>=32] [--samples N] [--threads N]\n");
        return 2;
    }
    int threads = scn_thread_count(o.threads);
    char work[4096];
    snprintf(work, sizeof work, "%s/prefilter-work", o.out);
    mkdir(o.out, 0777);
    mkdir(work, 0777);
    bn_error err = {0};
    bn_image_rgbf env;
    if (bn_exr_read_rgb(o.env, &env, &err) != BN_OK) {
        fprintf(stderr, "bench_prefilter: %s\n", err.msg);
        return 1;
    }

    /* ---- orientation: markers through our conversion and through cmgen ---- */
    marker mk[6];
    markers_init(mk);
    bn_image_rgbf mimg;
    bn_cube_chain mcube;
    if (!marker_image(&mimg, mk) || !latlong_to_cube(&mimg, 64, threads, &mcube))
        return 1;
    /* a texel of the 64^2 marker cube is 1.4 degrees at a face centre: a
     * marker's centroid must be within 1 degree of where it belongs */
    double worst_ours = 0;
    for (int k = 0; k < 6; k++)
        worst_ours = fmax(worst_ours, marker_error(&mk[k], 0, marker_centroid(mcube.level[0].rgb, 64, &mk[k])));
    int ours_ok = worst_ours < 1.0;
    printf("orientation: our lat-long -> cube puts the 6 markers within %.2f degrees of their directions: %s\n",
           worst_ours, ours_ok ? "yes" : "NO");
    int have_cmgen = strcmp(o.cmgen, "none") != 0, flip = -1;
    char mpath[4096], mdir[4096];
    snprintf(mpath, sizeof mpath, "%s/markers.exr", work);
    snprintf(mdir, sizeof mdir, "%s/markers", work);
    cmgen_run cr;
    if (have_cmgen && (bn_exr_write_rgb(mpath, &mimg, BN_EXR_PIXEL_FLOAT, &err) != BN_OK ||
                       !run_cmgen(o.cmgen, mpath, 64, mdir, &cr))) {
        printf("cmgen: not run (%s): only our results are reported\n",
               err.code ? err.msg : "cannot run it; install libfilament-tools");
        have_cmgen = 0;
    }
    if (have_cmgen) {
        bn_cube_chain cm;
        bn_cube_chain_alloc(&cm, 64, 1, 0, &err);
        bn_image_rgbf faces[6];
        int ok = 1;
        for (int f = 0; f < 6; f++) {
            char p[4096];
            snprintf(p, sizeof p, "%s/markers/m0_%s.exr", mdir, face_name[f]);
            memset(&faces[f], 0, sizeof faces[f]);
            ok &= bn_exr_read_rgb(p, &faces[f], &err) == BN_OK && faces[f].width == 64 && faces[f].height == 64;
        }
        /* the six faces as stored (no mapping), then the reflection that fits */
        for (int f = 0; f < 6 && ok; f++)
            memcpy(cm.level[0].rgb + (size_t)f * 64 * 64 * 3, faces[f].rgb, (size_t)64 * 64 * 3 * sizeof(float));
        int fits = 0;
        double worst_cm = 0;
        for (int fl = 0; fl < 8 && ok; fl++) {
            double w = 0;
            for (int k = 0; k < 6; k++)
                w = fmax(w, marker_error(&mk[k], fl, marker_centroid(cm.level[0].rgb, 64, &mk[k])));
            if (w < 1.0)
                flip = flip < 0 ? fl : flip, fits++, worst_cm = w;
        }
        for (int f = 0; f < 6; f++)
            bn_image_rgbf_free(&faces[f]);
        bn_cube_chain_free(&cm);
        if (fits != 1) {
            printf("cmgen: %d axis reflections fit its marker output: its orientation is unknown, not compared\n", fits);
            have_cmgen = 0;
        } else {
            printf("orientation: cmgen's face files, read as GL faces (row 0 at t = 0), hold direction d at our "
                   "texel of (%s%s%s) (markers within %.2f degrees)\n",
                   flip & 1 ? "-x" : "x", flip & 2 ? ", -y" : ", y", flip & 4 ? ", -z" : ", z", worst_cm);
        }
    }
    bn_cube_chain_free(&mcube);
    bn_image_rgbf_free(&mimg);

    /* ---- the environment as a cube ---- */
    double t0 = bn_time_now();
    bn_cube_chain cube;
    if (!latlong_to_cube(&env, o.size, threads, &cube))
        return 1;
    double t_convert = bn_time_now() - t0;
    int levels = 5;
    while ((o.size >> (levels - 1)) < 16 && levels > 1)
        levels--;
    double rough[MAX_LEVELS];
    for (int l = 0; l < levels; l++) /* cmgen's mapping (Filament lodToPerceptualRoughness) */
        rough[l] = levels > 1 ? 1.0 - sqrt(1.0 - (double)l / (levels - 1)) : 0.0;
    printf("environment %s: %dx%d lat-long -> 6x%d^2 cube (16 rays per texel) in %.3f s; %d threads\n", o.env,
           env.width, env.height, o.size, t_convert, threads);

    /* ---- sampled texels and references ---- */
    bn_vec3d *dirs = malloc((size_t)levels * o.texels * sizeof *dirs);
    size_t *tex = malloc((size_t)levels * o.texels * sizeof *tex);
    double *ref_ours = malloc((size_t)levels * o.texels * 3 * sizeof(double));
    double *ref_cm = malloc((size_t)levels * o.texels * 3 * sizeof(double));
    if (!dirs || !tex || !ref_ours || !ref_cm)
        return 1;
    scn_rng rng;
    scn_rng_seed(&rng, 2024, 7);
    for (int l = 0; l < levels; l++) {
        int n = o.size >> l;
        for (int k = 0; k < o.texels; k++) {
            int f = (int)(scn_rng_u32(&rng) % 6), i = (int)(scn_rng_u32(&rng) % (unsigned)n),
                j = (int)(scn_rng_u32(&rng) % (unsigned)n);
            tex[l * o.texels + k] = ((size_t)f * n + j) * n + i;
            dirs[l * o.texels + k] = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
        }
    }
    bf_src bs;
    memset(&bs, 0, sizeof bs);
    t0 = bn_time_now();
    if (!bf_build(&cube.level[0], &bs))
        return 1;
    for (int l = 0; l < levels; l++) {
        double *ref = ref_ours + (size_t)l * o.texels * 3;
        if (rough[l] <= 0) { /* the input itself */
            for (int k = 0; k < o.texels; k++)
                for (int c = 0; c < 3; c++)
                    ref[k * 3 + c] = cube.level[0].rgb[tex[l * o.texels + k] * 3 + c];
            continue;
        }
        bf_job jb = {&bs, dirs + (size_t)l * o.texels, bn_ggx_alpha(rough[l]), 1, ref};
        scn_parallel_for(threads, (size_t)o.texels, bf_task, &jb);
    }
    /* self-check of the reference: twice the sub-cells on 32 texels of level 1 */
    double self = 0;
    if (levels > 1) {
        int cnt = o.texels < 32 ? o.texels : 32;
        double *fine = malloc((size_t)cnt * 3 * sizeof(double));
        bf_job jb = {&bs, dirs + o.texels, bn_ggx_alpha(rough[1]), 2, fine};
        scn_parallel_for(threads, (size_t)cnt, bf_task, &jb);
        for (int k = 0; k < cnt * 3; k++)
            self = fmax(self, fabs(fine[k] - ref_ours[(size_t)o.texels * 3 + k]) / fmax(fabs(fine[k]), 1e-12));
        free(fine);
    }
    printf("brute force: %d texels per level in %.1f s; halving its cells changes it by at most %.2e (relative)\n",
           o.texels, bn_time_now() - t0, self);

    /* ---- timing, interleaved run after run: ours at the main sample count
     * (each level alone, then the whole chain), then cmgen, so that both see
     * the same machine (other load moves both) ---- */
    int sweep[MAX_SWEEP] = {16, 32, 64, 128, 256}, nsweep = 5;
    int main_samples = o.samples > 0 ? o.samples : 64; /* PREFILTER_DEFAULT_SAMPLES */
    int in_sweep = 0, ms = 0;
    for (int s = 0; s < nsweep; s++)
        in_sweep |= sweep[s] == main_samples;
    if (!in_sweep)
        sweep[nsweep++] = main_samples;
    for (int s = 0; s < nsweep; s++)
        ms = sweep[s] == main_samples ? s : ms;
    double t_ours[MAX_SWEEP][MAX_LEVELS];
    level_err e_ours[MAX_SWEEP][MAX_LEVELS];
    int identical = 1;
    double t_whole = 0;
    double t_cm[MAX_LEVELS] = {0}, t_cm_total = 0, cm_rough[MAX_LEVELS] = {0};
    level_err e_cm[MAX_LEVELS];
    memset(e_cm, 0, sizeof e_cm);
    char stem[256], ldir[4096];
    stem_of(o.env, stem, sizeof stem);
    snprintf(ldir, sizeof ldir, "%s/ld", work);
    double tl[MAX_LEVELS][MAX_RUNS], tt[MAX_RUNS], tlo[MAX_LEVELS][MAX_RUNS], two[MAX_RUNS];
    bn_cube_chain keep[MAX_LEVELS];
    memset(keep, 0, sizeof keep);
    for (int run = 0; run < o.runs; run++) {
        for (int l = 0; l < levels; l++) {
            bn_cube_chain_free(&keep[l]);
            double ts = bn_time_now();
            if (bake_prefilter_ggx(&cube, o.size >> l, &rough[l], 1, main_samples, threads, &keep[l], &err) != BN_OK) {
                fprintf(stderr, "bench_prefilter: %s\n", err.msg);
                return 1;
            }
            tlo[l][run] = bn_time_now() - ts;
        }
        bn_cube_chain whole;
        double ts = bn_time_now();
        if (bake_prefilter_ggx(&cube, o.size, rough, levels, main_samples, threads, &whole, &err) != BN_OK)
            return 1;
        two[run] = bn_time_now() - ts;
        for (int l = 0; l < levels; l++) /* one call for the whole chain gives the same levels */
            identical &= memcmp(whole.level[l].rgb, keep[l].level[0].rgb,
                                (size_t)6 * whole.level[l].size * whole.level[l].size * 3 * sizeof(float)) == 0;
        bn_cube_chain_free(&whole);
        if (have_cmgen) {
            if (!run_cmgen(o.cmgen, o.env, o.size, ldir, &cr) || cr.levels != levels) {
                printf("cmgen: failed or gave %d levels (expected %d): not compared\n", cr.levels, levels);
                have_cmgen = 0;
                continue;
            }
            for (int l = 0; l < levels; l++)
                tl[l][run] = cr.t_level[l];
            tt[run] = cr.t_total;
        }
    }
    double mean_ours[MAX_LEVELS], mean_cm[MAX_LEVELS] = {0};
    for (int l = 0; l < levels; l++) {
        mean_ours[l] = level_mean(&keep[l].level[0]);
        t_ours[ms][l] = bn_median(tlo[l], o.runs);
        e_ours[ms][l] = error_at(&keep[l].level[0], tex + (size_t)l * o.texels, ref_ours + (size_t)l * o.texels * 3,
                                 o.texels);
        bn_cube_chain_free(&keep[l]);
    }
    t_whole = bn_median(two, o.runs);

    /* ---- ours at the other sample counts ---- */
    for (int s = 0; s < nsweep; s++) {
        if (s == ms)
            continue;
        for (int l = 0; l < levels; l++) {
            double t[MAX_RUNS];
            bn_cube_chain one;
            memset(&one, 0, sizeof one);
            for (int run = 0; run < o.runs; run++) {
                bn_cube_chain_free(&one);
                double ts = bn_time_now();
                if (bake_prefilter_ggx(&cube, o.size >> l, &rough[l], 1, sweep[s], threads, &one, &err) != BN_OK) {
                    fprintf(stderr, "bench_prefilter: %s\n", err.msg);
                    return 1;
                }
                t[run] = bn_time_now() - ts;
            }
            t_ours[s][l] = bn_median(t, o.runs);
            e_ours[s][l] = error_at(&one.level[0], tex + (size_t)l * o.texels, ref_ours + (size_t)l * o.texels * 3,
                                    o.texels);
            bn_cube_chain_free(&one);
        }
    }

    /* ---- cmgen's output ---- */
    if (have_cmgen) {
        for (int l = 0; l < levels; l++) {
            t_cm[l] = bn_median(tl[l], o.runs);
            cm_rough[l] = cr.rough[l];
            if (fabs(cm_rough[l] - rough[l]) > 1e-3)
                printf("cmgen: level %d has roughness %.4f, ours %.4f\n", l, cm_rough[l], rough[l]);
        }
        t_cm_total = bn_median(tt, o.runs);
        bn_cube_chain cm;
        if (bn_cube_chain_alloc(&cm, o.size, levels, 0, &err) != BN_OK)
            return 1;
        for (int l = 0; l < levels && have_cmgen; l++) {
            have_cmgen = read_cmgen_level(ldir, stem, l, flip, &cm.level[l]);
            mean_cm[l] = have_cmgen ? level_mean(&cm.level[l]) : 0;
        }
        if (have_cmgen) {
            /* the two level-0 cubes (two resamplings of the same lat-long):
             * their means, and the median texel difference (a sun moved by
             * a fraction of a texel changes its texels a lot) */
            double m0_cm = 0, m0_ours = 0;
            size_t nt = (size_t)6 * o.size * o.size;
            float *rel = malloc(nt * sizeof(float));
            for (size_t k = 0; k < nt; k++) {
                double om = bn_cube_texel_solid_angle((int)(k % o.size), (int)(k / o.size % o.size), o.size);
                double a = 0, b = 0, d = 0;
                for (int c = 0; c < 3; c++) {
                    a += cm.level[0].rgb[k * 3 + c], b += cube.level[0].rgb[k * 3 + c];
                    d += fabs(cm.level[0].rgb[k * 3 + c] - cube.level[0].rgb[k * 3 + c]);
                }
                m0_cm += om * a, m0_ours += om * b;
                if (rel)
                    rel[k] = (float)(d / fmax(b, 1e-6));
            }
            double med = 0;
            if (rel) {
                double *tmp = malloc(1024 * sizeof(double));
                for (int k = 0; tmp && k < 1024; k++) /* a median of 1024 spread texels */
                    tmp[k] = rel[(size_t)k * (nt / 1024)];
                med = tmp ? bn_median(tmp, 1024) : 0;
                free(tmp);
                free(rel);
            }
            printf("cmgen's level 0 vs ours (two resamplings of the lat-long): means differ by %.2f%%, median "
                   "texel by %.2f%%\n",
                   100.0 * fabs(m0_cm - m0_ours) / m0_ours, 100.0 * med);
            bf_src cs;
            memset(&cs, 0, sizeof cs);
            if (!bf_build(&cm.level[0], &cs))
                return 1;
            for (int l = 0; l < levels; l++) {
                double *ref = ref_cm + (size_t)l * o.texels * 3;
                if (rough[l] <= 0) {
                    for (int k = 0; k < o.texels; k++)
                        for (int c = 0; c < 3; c++)
                            ref[k * 3 + c] = cm.level[0].rgb[tex[l * o.texels + k] * 3 + c];
                } else {
                    bf_job jb = {&cs, dirs + (size_t)l * o.texels, bn_ggx_alpha(rough[l]), 1, ref};
                    scn_parallel_for(threads, (size_t)o.texels, bf_task, &jb);
                }
                e_cm[l] = error_at(&cm.level[l], tex + (size_t)l * o.texels, ref, o.texels);
            }
            bf_free(&cs);
        }
        bn_cube_chain_free(&cm);
    }

    /* ---- report ---- */
    char csv[4096], md[4096];
    snprintf(csv, sizeof csv, "%s/prefilter.csv", o.out);
    snprintf(md, sizeof md, "%s/prefilter.md", o.out);
    FILE *fc = fopen(csv, "w"), *fm = fopen(md, "w");
    if (!fc || !fm) {
        fprintf(stderr, "bench_prefilter: cannot write %s / %s\n", csv, md);
        return 1;
    }
    fprintf(fc, "table,level,size,roughness,cmgen_roughness,samples,ours_ms,cmgen_ms,cmgen_over_ours,ours_rel_rmse,"
                "ours_rel_max,cmgen_rel_rmse,cmgen_rel_max\n");
    fprintf(fm, "GGX prefilter, 6x%d^2 cube of `%s`, %d threads; time = median of %d runs; error vs a brute-force "
                "double-precision convolution at %d random texels per level (HALF-rounded results).\n\n",
            o.size, stem, threads, o.runs, o.texels);
    fprintf(fm, "| level | size | roughness | ours samples | ours ms | cmgen ms | cmgen / ours | ours rel RMSE | ours max "
                "| cmgen rel RMSE | cmgen max |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    printf("\n%-5s %5s %9s %7s %10s %10s %8s %13s %9s %13s %9s\n", "level", "size", "roughness", "samples", "ours ms",
           "cmgen ms", "ratio", "ours relRMSE", "ours max", "cmgen relRMSE", "cmgen max");
    for (int l = 0; l < levels; l++) {
        double to = t_ours[ms][l] * 1e3, tc = t_cm[l] * 1e3;
        char ratio[32] = "-", cms[32] = "-", cre[32] = "-", cmx[32] = "-";
        if (have_cmgen) {
            snprintf(ratio, sizeof ratio, "%.1f", tc / to);
            snprintf(cms, sizeof cms, "%.1f", tc);
            snprintf(cre, sizeof cre, "%.2e", e_cm[l].rmse);
            snprintf(cmx, sizeof cmx, "%.2e", e_cm[l].max);
        }
        long spp = main_samples; /* as bake_prefilter.c counts them */
        for (int sz = o.size >> l; 2 * sz < o.size; sz *= 2)
            spp *= 2;
        char sps[32] = "copy";
        if (rough[l] > 0)
            snprintf(sps, sizeof sps, "%ld", spp);
        printf("%-5d %5d %9.4f %7s %10.1f %10s %8s %13.2e %9.2e %13s %9s\n", l, o.size >> l, rough[l], sps, to, cms,
               ratio, e_ours[ms][l].rmse, e_ours[ms][l].max, cre, cmx);
        fprintf(fm, "| %d | %d | %.4f | %s | %.1f | %s | %s | %.2e | %.2e | %s | %s |\n", l, o.size >> l, rough[l], sps,
                to, cms, ratio, e_ours[ms][l].rmse, e_ours[ms][l].max, cre, cmx);
        fprintf(fc, "main,%d,%d,%.6f,%.4f,%d,%.3f,%.3f,%.3f,%.4e,%.4e,%.4e,%.4e\n", l, o.size >> l, rough[l],
                cm_rough[l], main_samples, to, tc, have_cmgen ? tc / to : 0.0, e_ours[ms][l].rmse, e_ours[ms][l].max,
                e_cm[l].rmse, e_cm[l].max);
    }
    printf("%-5s %5s %9s %7s %10.1f %10.1f %8.1f   (ours: one call for the chain; cmgen: \"IBL prefiltering\" to exit)\n",
           "all", "", "", "", t_whole * 1e3, t_cm_total * 1e3, have_cmgen ? t_cm_total / t_whole : 0.0);
    fprintf(fm, "| all | | | | %.1f | %.1f | %.1f | | | | |\n", t_whole * 1e3, t_cm_total * 1e3,
            have_cmgen ? t_cm_total / t_whole : 0.0);
    fprintf(fm, "\nPer level, ours is one bake_prefilter_ggx call for that level alone (each call splits the hot texels "
                "and builds its mip source again, %s); \"all\" is one call for the whole chain, as the baker makes it.\n",
            "which the whole chain does once");
    if (have_cmgen)
        fprintf(fm, "\ncmgen's levels are timed from its own \"Level N\" lines (each includes writing that level's six "
                    "HALF EXR faces); its roughness per level, as it prints it: ");
    for (int l = 0; l < levels && have_cmgen; l++)
        fprintf(fm, "%s%.3f", l ? ", " : "", cm_rough[l]);
    fprintf(fm, "%s\n\nOurs at other sample counts (the count of the finest levels; doubled per further halving; time ms / "
                "rel RMSE / max):\n\n| samples |",
            have_cmgen ? "." : "");
    for (int l = 0; l < levels; l++)
        fprintf(fm, " level %d (r %.3f) |", l, rough[l]);
    fprintf(fm, "\n|---|");
    for (int l = 0; l < levels; l++)
        fprintf(fm, "---|");
    fprintf(fm, "\n");
    printf("\nours by sample count (ms / rel RMSE / max):\n");
    for (int s = 0; s < nsweep; s++) {
        printf("%6d", sweep[s]);
        fprintf(fm, "| %d |", sweep[s]);
        for (int l = 0; l < levels; l++) {
            printf("  %8.1f %.2e %.2e", t_ours[s][l] * 1e3, e_ours[s][l].rmse, e_ours[s][l].max);
            fprintf(fm, " %.1f / %.2e / %.2e |", t_ours[s][l] * 1e3, e_ours[s][l].rmse, e_ours[s][l].max);
            fprintf(fc, "sweep,%d,%d,%.6f,,%d,%.3f,,,%.4e,%.4e,,\n", l, o.size >> l, rough[l], sweep[s],
                    t_ours[s][l] * 1e3, e_ours[s][l].rmse, e_ours[s][l].max);
        }
        printf("\n");
        fprintf(fm, "\n");
    }
    printf("mean radiance of each level / level 0's (energy kept by the normalized lobe):\n  ours ");
    fprintf(fm, "\nMean radiance of each level / level 0's (a normalized lobe keeps it): ours");
    for (int l = 0; l < levels; l++) {
        printf(" %.4f", mean_ours[l] / mean_ours[0]);
        fprintf(fm, "%s %.4f", l ? "," : "", mean_ours[l] / mean_ours[0]);
    }
    if (have_cmgen) {
        printf("\n  cmgen");
        fprintf(fm, "; cmgen");
        for (int l = 0; l < levels; l++) {
            printf(" %.4f", mean_cm[l] / mean_cm[0]);
            fprintf(fm, "%s %.4f", l ? "," : "", mean_cm[l] / mean_cm[0]);
        }
    }
    printf("\n");
    fprintf(fm, ".\n");
    printf("one call for the whole chain == one call per level: %s\n", identical ? "yes (bit-identical)" : "NO");
    fclose(fc);
    fclose(fm);
    printf("wrote %s and %s\n", csv, md);
    bf_free(&bs);
    free(dirs);
    free(tex);
    free(ref_ours);
    free(ref_cm);
    bn_cube_chain_free(&cube);
    bn_image_rgbf_free(&env);
    return identical ? 0 : 1;
}
