/* bake_radiance_test.h: what unit_bake_radiance and unit_bake_radiance_vis
 * share: the synthetic rooms of bake_fixture.h as bake contexts, their
 * emitters and sky, probe points, shading, the VPL-set checks, and the count
 * of non-finite outputs (one per test program). */
#ifndef BAKE_RADIANCE_TEST_H
#define BAKE_RADIANCE_TEST_H

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bake.h"
#include "bake_fixture.h"
#include "bn/bn_math.h"
#include "bn_test.h"

static size_t nonfinite; /* non-finite values seen in any output */

static inline double lum(const float c[3]) { return bn_luminance_f(c); }

static inline void count_finite(const float *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            nonfinite++;
}

/* ---- a baking context around a fixture scene ---- */

typedef struct tctx {
    bake_ctx c;
    bn_bake_desc d;
    bn_bake_stats st;
} tctx;

static inline void tctx_init(tctx *t, long paths, int depth, int vpl_out, unsigned long seed, int threads)
{
    memset(t, 0, sizeof *t);
    t->d.vpl_paths = paths;
    t->d.vpl_depth = depth;
    t->d.vpl_out = vpl_out;
    t->d.vpl_threshold = 0.1;
    t->d.visibility = BN_VPL_WARD;
    t->d.sky_scale = 1.0;
    t->d.seed = seed;
    t->d.threads = threads;
    t->c.desc = &t->d;
    t->c.stats = &t->st;
    t->c.threads = threads;
}

/* The loader's emitter table (bake_load.c does the same for a glTF level):
 * power pi Y(Le) A per emitting side, a normalized CDF. */
static inline void build_emitters(scn_scene *s)
{
    free(s->emissive_tri);
    free(s->emissive_cdf);
    s->emissive_tri = calloc(s->tri_count ? s->tri_count : 1, sizeof(uint32_t));
    s->emissive_cdf = calloc(s->tri_count ? s->tri_count : 1, sizeof(double));
    double acc = 0;
    size_t k = 0;
    for (size_t t = 0; t < s->tri_count; t++) {
        const scn_material *m = &s->materials[s->material[t]];
        double y = lum(m->emission);
        if (!(y > 0))
            continue;
        const float *p = s->position + 9 * t;
        double e1[3] = {p[3] - p[0], p[4] - p[1], p[5] - p[2]}, e2[3] = {p[6] - p[0], p[7] - p[1], p[8] - p[2]};
        double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        double area = 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        double pw = BN_PI * y * area * (m->double_sided ? 2 : 1);
        if (!(pw > 0))
            continue;
        acc += pw;
        s->emissive_tri[k] = (uint32_t)t;
        s->emissive_cdf[k++] = acc;
    }
    s->emissive_count = k;
    s->emissive_power = acc;
    for (size_t i = 0; i < k; i++)
        s->emissive_cdf[i] /= acc;
}

static inline int room_build(tctx *t, const bake_fixture_desc *fd)
{
    if (!bake_fixture_room(&t->c.level.scene, fd))
        return 0;
    build_emitters(&t->c.level.scene);
    t->c.vpl_clamp = 0.01 * t->c.level.scene.diagonal;
    bn_error err = {0};
    return scn_trace_build(&t->c.level.scene, 1, &err) == BN_OK;
}

/* A constant lat-long sky of radiance L0, with the loader's CDF and power. */
static inline void add_sky(scn_scene *s, float L0)
{
    int w = 16, h = 8;
    s->sky.width = w;
    s->sky.height = h;
    s->sky.rgb = malloc(sizeof(float) * 3 * w * h);
    s->sky_cdf = malloc(sizeof(double) * w * h);
    for (int i = 0; i < 3 * w * h; i++)
        s->sky.rgb[i] = L0;
    double acc = 0;
    for (int y = 0; y < h; y++) {
        double lat = BN_PI * (0.5 - (y + 0.5) / h);
        for (int x = 0; x < w; x++) {
            acc += L0 * cos(lat);
            s->sky_cdf[y * w + x] = acc;
        }
    }
    s->sky_power = acc * (2.0 * BN_PI * BN_PI) / (w * h);
    for (int i = 0; i < w * h; i++)
        s->sky_cdf[i] /= acc;
    s->sky_scale = 1.0f;
    s->has_sky = 1;
}

static inline void tctx_free(tctx *t)
{
    scn_vpls_free(&t->c.vpls_all);
    scn_vpls_free(&t->c.vpls_out);
    free(t->c.level.scene.sky.rgb);
    free(t->c.level.scene.sky_cdf);
    t->c.level.scene.sky.rgb = NULL;
    t->c.level.scene.sky_cdf = NULL;
    scn_scene_free(&t->c.level.scene);
}

/* Surfaces seen from o along m Fibonacci-sphere directions ("probe-like"). */
static inline size_t probe_points(const scn_scene *s, const double o[3], size_t m, scn_surface *out)
{
    size_t n = 0;
    for (size_t i = 0; i < m; i++) {
        double z = 1.0 - (2.0 * i + 1.0) / (double)m, r = sqrt(1.0 - z * z), phi = 2.399963229728653 * (double)i;
        float d[3] = {(float)(r * cos(phi)), (float)z, (float)(r * sin(phi))};
        float of[3] = {(float)o[0], (float)o[1], (float)o[2]};
        scn_hit h;
        scn_trace_closest(s, of, d, 0.0f, INFINITY, &h);
        if (!h.hit)
            continue;
        scn_surface_at(s, &h, d, &out[n++]);
    }
    return n;
}

/* Evaluate L_s at every point with the per-point stream (seed, i). */
static inline void shade(const scn_radiance *r, const scn_surface *p, size_t n, uint64_t seed, float *out,
                  scn_radiance_stats *st)
{
    for (size_t i = 0; i < n; i++) {
        scn_rng rng;
        scn_rng_seed(&rng, seed, i);
        scn_radiance_eval(r, &p[i], p[i].ng, &rng, out + 3 * i, st);
    }
    count_finite(out, 3 * n);
}

static inline scn_radiance *prepare(const bake_ctx *c, bn_vpl_mode vis, double tau)
{
    scn_radiance *r = NULL;
    bn_error err = {0};
    bn_result res = scn_radiance_prepare(&c->level.scene, &c->vpls_all, c->vpl_clamp, vis, tau, &r, &err);
    CHECK_MSG(res == BN_OK && r, "prepare: %s", err.msg);
    return r;
}

static inline double depth_flux(const scn_vpls *v, int depth, int channel)
{
    double s = 0;
    for (size_t i = 0; i < v->count; i++)
        if (v->depth[i] == depth || depth < 0)
            s += channel < 0 ? lum(v->flux + 3 * i) : v->flux[3 * i + channel];
    return s;
}

static inline void check_vpl_set(const scn_vpls *v, const char *what)
{
    int sorted = 1, unit = 1, ok = 1;
    for (size_t i = 0; i < v->count; i++) {
        const float *n = v->normal + 3 * i, *f = v->flux + 3 * i;
        double l = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        unit &= fabs(l - 1.0) <= 1e-3;
        ok &= f[0] >= 0 && f[1] >= 0 && f[2] >= 0;
        if (i > 0 && lum(v->flux + 3 * i) > lum(v->flux + 3 * (i - 1)))
            sorted = 0;
    }
    count_finite(v->position, 3 * v->count);
    count_finite(v->normal, 3 * v->count);
    count_finite(v->flux, 3 * v->count);
    CHECK_MSG(sorted, "%s: not sorted by decreasing flux luminance", what);
    CHECK_MSG(unit, "%s: a normal is not unit", what);
    CHECK_MSG(ok, "%s: a negative flux", what);
}

static inline bake_fixture_desc grey_room(float rho, float le, double light_size, int block)
{
    bake_fixture_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.size = 1.0;
    fd.wall_albedo[0] = fd.wall_albedo[1] = fd.wall_albedo[2] = rho;
    fd.light_radiance[0] = fd.light_radiance[1] = fd.light_radiance[2] = le;
    fd.light_size = light_size;
    fd.block = block;
    return fd;
}

static inline bake_fixture_desc cornell_room(double size, int block)
{
    bake_fixture_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.size = size;
    fd.wall_albedo[0] = fd.wall_albedo[1] = fd.wall_albedo[2] = 0.73f;
    fd.left_red_right_green = 1;
    fd.light_radiance[0] = 17.0f, fd.light_radiance[1] = 12.0f, fd.light_radiance[2] = 4.0f;
    fd.light_size = 0.3 * size;
    fd.block = block;
    return fd;
}

/* ---- (a) energy: a closed room of albedo rho ---- */

/* The unshadowed VPL luminance at y, straight from the spec's formula
 * (an independent implementation: double precision, no SoA). */
/* The unshadowed luminance c_j of bounce VPL j at y, or -1 where j is not a
 * bounce VPL, sits at y, or the two do not face each other. */
static inline double vpl_cj(const bake_ctx *c, const scn_surface *y, size_t j)
{
    const scn_vpls *v = &c->vpls_all;
    double c2 = c->vpl_clamp * c->vpl_clamp;
    if (v->depth[j] < 1)
        return -1;
    const float *p = v->position + 3 * j, *n = v->normal + 3 * j;
    double w[3] = {y->p[0] - p[0], y->p[1] - p[1], y->p[2] - p[2]};
    double d2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    if (!(d2 > 0))
        return -1;
    double d = sqrt(d2);
    double cj = (n[0] * w[0] + n[1] * w[1] + n[2] * w[2]) / d;
    double cx = -(y->ns[0] * w[0] + y->ns[1] * w[1] + y->ns[2] * w[2]) / d;
    if (!(cj > 0 && cx > 0))
        return -1;
    return lum(v->flux + 3 * j) / BN_PI * cj * cx / fmax(d2, c2);
}

static inline double unshadowed(const bake_ctx *c, const scn_surface *y)
{
    double C = 0;
    for (size_t j = 0; j < c->vpls_all.count; j++) {
        double cj = vpl_cj(c, y, j);
        if (cj >= 0)
            C += cj;
    }
    return C;
}

#endif
