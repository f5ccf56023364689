/* unit_bake_radiance: baker stages 3 (VPLs, clustering) and 4 (static
 * radiance with the VPL priority scheme) on the synthetic room of
 * bake_fixture.h: energy of the light paths, clustering, determinism,
 * visibility modes against the full reference, scale invariance, direct
 * light against closed forms, adversarial inputs. Prints the figures it
 * measures (one line each, "measure: ..."). */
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

static double lum(const float c[3]) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

static void count_finite(const float *v, size_t n)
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

static void tctx_init(tctx *t, long paths, int depth, int vpl_out, unsigned long seed, int threads)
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
static void build_emitters(scn_scene *s)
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

static int room_build(tctx *t, const bake_fixture_desc *fd)
{
    if (!bake_fixture_room(&t->c.level.scene, fd))
        return 0;
    build_emitters(&t->c.level.scene);
    t->c.vpl_clamp = 0.01 * t->c.level.scene.diagonal;
    bn_error err = {0};
    return scn_trace_build(&t->c.level.scene, 1, &err) == BN_OK;
}

/* A constant lat-long sky of radiance L0, with the loader's CDF and power. */
static void add_sky(scn_scene *s, float L0)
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

static void tctx_free(tctx *t)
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
static size_t probe_points(const scn_scene *s, const double o[3], size_t m, scn_surface *out)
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
static void shade(const scn_radiance *r, const scn_surface *p, size_t n, uint64_t seed, float *out,
                  scn_radiance_stats *st)
{
    for (size_t i = 0; i < n; i++) {
        scn_rng rng;
        scn_rng_seed(&rng, seed, i);
        scn_radiance_eval(r, &p[i], p[i].ng, &rng, out + 3 * i, st);
    }
    count_finite(out, 3 * n);
}

static scn_radiance *prepare(const bake_ctx *c, bn_vpl_mode vis, double tau)
{
    scn_radiance *r = NULL;
    bn_error err = {0};
    bn_result res = scn_radiance_prepare(&c->level.scene, &c->vpls_all, c->vpl_clamp, vis, tau, &r, &err);
    CHECK_MSG(res == BN_OK && r, "prepare: %s", err.msg);
    return r;
}

static double depth_flux(const scn_vpls *v, int depth, int channel)
{
    double s = 0;
    for (size_t i = 0; i < v->count; i++)
        if (v->depth[i] == depth || depth < 0)
            s += channel < 0 ? lum(v->flux + 3 * i) : v->flux[3 * i + channel];
    return s;
}

static void check_vpl_set(const scn_vpls *v, const char *what)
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

static bake_fixture_desc grey_room(float rho, float le, double light_size, int block)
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

static bake_fixture_desc cornell_room(double size, int block)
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

static void check_energy(void)
{
    const float rho = 0.5f, le = 4.0f;
    const long N = 20000;
    const int D = 6;
    tctx t;
    tctx_init(&t, N, D, 0, 7, 2);
    bake_fixture_desc fd = grey_room(rho, le, 0.3, 0);
    CHECK(room_build(&t, &fd));
    /* the light quad reflects like the walls, so every surface has albedo rho
     * and the series is exact: E[flux of depth k] = Phi_e rho^k */
    for (int c = 0; c < 3; c++)
        t.c.level.scene.materials[3].base_color[c] = rho;
    bn_error err = {0};
    CHECK(bake_vpl(&t.c, &err) == BN_OK);
    double phi_e = BN_PI * le * 0.3 * 0.3; /* pi L A, one-sided */
    for (int k = 0; k <= D; k++) {
        double got = depth_flux(&t.c.vpls_all, k, 1), want = phi_e * pow(rho, k);
        /* depth 0 and 1 are exact (every path lands on a wall); at depth k >= 2 a
         * path survives k - 1 roulettes with p = rho^(k-1) and then carries
         * Phi_e rho / N: a binomial, relative sigma sqrt((1 - p) / (N p)); 4 sigma
         * (Halton points do better than independent ones) */
        double p = pow(rho, k - 1 > 0 ? k - 1 : 0);
        double tol = k <= 1 ? 1e-4 : 4.0 * sqrt((1.0 - p) / ((double)N * p));
        printf("measure: energy depth %d: flux %.6g, Phi_e rho^k %.6g, ratio %.5f (tolerance %.4f)\n", k, got, want,
               got / want, tol);
        CHECK_MSG(fabs(got / want - 1.0) <= tol, "depth %d: %g vs %g", k, got, want);
    }
    CHECK(t.st.vpls_baked == t.c.vpls_all.count && t.st.vpls_written == t.c.vpls_all.count);
    CHECK(t.st.stage[BN_STAGE_VPL].rays > N);
    check_vpl_set(&t.c.vpls_all, "energy");
    tctx_free(&t);
}

/* ---- punctual and sky sources: flux into a room ---- */

static void check_sources(void)
{
    const float rho = 0.5f;
    const long N = 20000;
    bn_error err = {0};
    /* point light in a closed room: every path lands, depth 1 = 4 pi I rho exactly */
    {
        tctx t;
        tctx_init(&t, N, 1, 0, 3, 2);
        bake_fixture_desc fd = grey_room(rho, 0, 0, 0);
        CHECK(room_build(&t, &fd));
        t.c.level.scene.lights = calloc(1, sizeof(scn_light));
        t.c.level.scene.light_count = 1;
        scn_light *l = &t.c.level.scene.lights[0];
        l->type = SCN_LIGHT_POINT;
        l->position[0] = 0.1f, l->position[1] = 0.2f, l->position[2] = -0.1f;
        l->direction[2] = -1;
        l->intensity[0] = l->intensity[1] = l->intensity[2] = 2.0f;
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        double got = depth_flux(&t.c.vpls_all, 1, 1), want = 4 * BN_PI * 2.0 * rho;
        printf("measure: point light: depth-1 flux %.6g, 4 pi I rho %.6g\n", got, want);
        CHECK_NEAR(got / want, 1.0, 1e-4);
        CHECK(depth_flux(&t.c.vpls_all, 0, 1) == 0); /* punctual lights are not in the set */
        /* range window: less flux, nothing beyond the range */
        l->range = 0.6f;
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        double ranged = depth_flux(&t.c.vpls_all, 1, 1);
        CHECK(ranged < got && ranged > 0);
        int beyond = 0;
        for (size_t i = 0; i < t.c.vpls_all.count; i++) {
            const float *p = t.c.vpls_all.position + 3 * i;
            double d = sqrt(pow(p[0] - 0.1, 2) + pow(p[1] - 0.2, 2) + pow(p[2] + 0.1, 2));
            beyond += d > 0.6 * (1 + 1e-5);
        }
        CHECK(beyond == 0);
        /* a spot light pointing down: 2 pi I ((1 - cos_i) + (cos_i - cos_o) / 3) rho
         * (KHR's t^2 falloff), the weight f in [0, 1] per path: sigma <= sqrt((1 -
         * m) / (N m)), m = E[f] */
        l->range = 0;
        l->type = SCN_LIGHT_SPOT;
        l->direction[0] = 0, l->direction[1] = -1, l->direction[2] = 0;
        l->cos_outer = (float)cos(40 * BN_PI / 180), l->cos_inner = (float)cos(25 * BN_PI / 180);
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        got = depth_flux(&t.c.vpls_all, 1, 1);
        double co = l->cos_outer, ci = l->cos_inner;
        want = 2 * BN_PI * 2.0 * ((1 - ci) + (ci - co) / 3) * rho;
        double m = ((1 - ci) + (ci - co) / 3) / (1 - co), tol = 5 * sqrt((1 - m) / (N * m));
        printf("measure: spot light: depth-1 flux %.6g, closed form %.6g, ratio %.5f (tolerance %.4f)\n", got, want,
               got / want, tol);
        CHECK_NEAR(got / want, 1.0, tol);
        /* every VPL of the spot lies inside its outer cone (seen from the light) */
        int outside = 0;
        for (size_t i = 0; i < t.c.vpls_all.count; i++) {
            const float *p = t.c.vpls_all.position + 3 * i;
            double d[3] = {p[0] - 0.1, p[1] - 0.2, p[2] + 0.1}, len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            outside += -d[1] / len < co - 1e-5;
        }
        CHECK(outside == 0);
        tctx_free(&t);
    }
    /* directional light straight down into an open-top room: flux E x 1 m^2
     * enters; a path from the disc (radius R = diagonal / 2) enters with
     * p = 1 / (pi R^2): binomial sigma sqrt((1 - p) / (N p)) */
    {
        tctx t;
        tctx_init(&t, N, 1, 0, 5, 2);
        bake_fixture_desc fd = grey_room(rho, 0, 0, 0);
        fd.open_top = 1;
        CHECK(room_build(&t, &fd));
        t.c.level.scene.lights = calloc(1, sizeof(scn_light));
        t.c.level.scene.light_count = 1;
        scn_light *l = &t.c.level.scene.lights[0];
        l->type = SCN_LIGHT_DIRECTIONAL;
        l->direction[1] = -1;
        l->intensity[0] = l->intensity[1] = l->intensity[2] = 3.0f;
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        double got = depth_flux(&t.c.vpls_all, 1, 1), want = 3.0 * 1.0 * rho;
        double R = 0.5 * t.c.level.scene.diagonal, p = 1.0 / (BN_PI * R * R), tol = 5 * sqrt((1 - p) / (N * p));
        printf("measure: directional light: depth-1 flux %.6g, E A rho %.6g, ratio %.5f (tolerance %.4f)\n", got,
               want, got / want, tol);
        CHECK_NEAR(got / want, 1.0, tol);
        tctx_free(&t);
    }
    /* a constant sky around the open-top room (a convex hull of area 6):
     * depth 1 = pi L0 6 rho (Cauchy); a path hits with p = 6/4 / (pi R^2) */
    {
        tctx t;
        tctx_init(&t, N, 1, 0, 9, 2);
        bake_fixture_desc fd = grey_room(rho, 0, 0, 0);
        fd.open_top = 1;
        CHECK(room_build(&t, &fd));
        add_sky(&t.c.level.scene, 1.5f);
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        double got = depth_flux(&t.c.vpls_all, 1, 1), want = BN_PI * 1.5 * 6.0 * rho;
        double R = 0.5 * t.c.level.scene.diagonal, p = 1.5 / (BN_PI * R * R), tol = 5 * sqrt((1 - p) / (N * p));
        printf("measure: sky: depth-1 flux %.6g, pi L0 A rho %.6g, ratio %.5f (tolerance %.4f)\n", got, want,
               got / want, tol);
        CHECK_NEAR(got / want, 1.0, tol);
        /* the sky's direct light at the floor's centre: E = pi L0 F, F the view
         * factor to the 1 x 1 opening 1 above (4 corner rectangles 0.5 x 0.5) */
        bake_ctx c0 = t.c;
        memset(&c0.vpls_all, 0, sizeof c0.vpls_all);
        scn_radiance *r = prepare(&c0, BN_VPL_FULL, 0.1);
        scn_surface y;
        memset(&y, 0, sizeof y);
        y.p[1] = -0.5f;
        y.ng[1] = y.ns[1] = 1.0f;
        y.albedo[0] = y.albedo[1] = y.albedo[2] = rho;
        double X = 0.5, F = 4 * (2 * X / sqrt(1 + X * X) * atan(X / sqrt(1 + X * X))) / (2 * BN_PI);
        double sum = 0;
        const int M = 2000;
        for (int i = 0; i < M; i++) {
            scn_rng rng;
            scn_rng_seed(&rng, 11, (uint64_t)i);
            float out[3];
            scn_radiance_eval(r, &y, y.ns, &rng, out, NULL);
            count_finite(out, 3);
            sum += out[1];
        }
        double Ls = sum / M, Lw = rho / BN_PI * BN_PI * 1.5 * F;
        /* 16 cosine samples per point, M points: Bernoulli(F), 4 sigma */
        double tol2 = 4 * sqrt((1 - F) / (F * 16.0 * M));
        printf("measure: sky direct at the floor centre: %.6g, closed form %.6g, ratio %.5f (tolerance %.4f)\n", Ls,
               Lw, Ls / Lw, tol2);
        CHECK_NEAR(Ls / Lw, 1.0, tol2);
        scn_radiance_free(r);
        tctx_free(&t);
    }
}

/* ---- direct light against closed forms ---- */

static double corner_factor(double a, double b, double h)
{
    /* view factor from a point to a parallel a x b rectangle with a corner above it at height h */
    double X = a / h, Y = b / h;
    return (X / sqrt(1 + X * X) * atan(Y / sqrt(1 + X * X)) + Y / sqrt(1 + Y * Y) * atan(X / sqrt(1 + Y * Y))) /
           (2 * BN_PI);
}

static void check_direct(void)
{
    const float rho = 0.5f, le = 4.0f;
    tctx t;
    tctx_init(&t, 1000, 1, 0, 1, 1);
    bake_fixture_desc fd = grey_room(rho, le, 0.3, 0);
    CHECK(room_build(&t, &fd));
    bake_ctx c0 = t.c; /* no VPLs: direct light only */
    scn_radiance *r = prepare(&c0, BN_VPL_FULL, 0.1);
    scn_surface y;
    memset(&y, 0, sizeof y);
    y.p[1] = -0.5f;
    y.ng[1] = y.ns[1] = 1.0f;
    y.albedo[0] = y.albedo[1] = y.albedo[2] = rho;
    double h = 0.99 * 0.5 + 0.5, F = 4 * corner_factor(0.15, 0.15, h);
    double sum = 0, sum2 = 0;
    const int M = 400;
    for (int i = 0; i < M; i++) {
        scn_rng rng;
        scn_rng_seed(&rng, 3, (uint64_t)i);
        float out[3];
        scn_radiance_eval(r, &y, y.ns, &rng, out, NULL);
        count_finite(out, 3);
        sum += out[1];
        sum2 += (double)out[1] * out[1];
    }
    double mean = sum / M, sd = sqrt(fmax(0, sum2 / M - mean * mean)), want = rho / BN_PI * BN_PI * le * F;
    double tol = 5 * sd / sqrt(M) / want + 1e-6;
    printf("measure: emitter direct at the floor centre: %.6g, closed form %.6g, ratio %.5f (tolerance %.4f)\n", mean,
           want, mean / want, tol);
    CHECK_NEAR(mean / want, 1.0, tol);
    scn_radiance_free(r);

    /* punctual lights: exact (one shadow ray each) */
    t.c.level.scene.lights = calloc(1, sizeof(scn_light));
    t.c.level.scene.light_count = 1;
    scn_light *l = &t.c.level.scene.lights[0];
    t.c.level.scene.materials[3].emission[0] = t.c.level.scene.materials[3].emission[1] = t.c.level.scene.materials[3].emission[2] = 0;
    t.c.level.scene.emissive_count = 0;
    c0 = t.c;
    r = prepare(&c0, BN_VPL_FULL, 0.1);
    float out[3];
    scn_rng rng;
    scn_rng_seed(&rng, 1, 1);
    l->type = SCN_LIGHT_POINT;
    l->position[0] = 0.2f, l->position[1] = 0.3f, l->position[2] = 0.0f;
    l->intensity[0] = l->intensity[1] = l->intensity[2] = 5.0f;
    double d2 = 0.04 + 0.64, ct = 0.8 / sqrt(d2);
    scn_radiance_eval(r, &y, y.ns, &rng, out, NULL);
    CHECK_NEAR(out[1], rho / BN_PI * 5.0 * ct / d2, 1e-5 * out[1]);
    l->range = 1.0f;
    scn_radiance_eval(r, &y, y.ns, &rng, out, NULL);
    CHECK_NEAR(out[1], rho / BN_PI * 5.0 * ct / d2 * (1 - d2 * d2), 1e-5 * out[1]);
    l->range = 0;
    l->type = SCN_LIGHT_SPOT;
    l->direction[0] = 0, l->direction[1] = -1, l->direction[2] = 0;
    l->cos_outer = 0.5f, l->cos_inner = 0.9f; /* ct = 0.970: inside the inner cone */
    scn_radiance_eval(r, &y, y.ns, &rng, out, NULL);
    CHECK_NEAR(out[1], rho / BN_PI * 5.0 * ct / d2, 1e-5 * out[1]);
    l->cos_inner = 0.99f; /* in the falloff band: KHR's t^2 */
    double s = (ct - 0.5) / (0.99 - 0.5);
    s = s * s;
    scn_radiance_eval(r, &y, y.ns, &rng, out, NULL);
    CHECK_NEAR(out[1], rho / BN_PI * 5.0 * ct / d2 * s, 1e-5 * out[1]);
    l->type = SCN_LIGHT_DIRECTIONAL; /* inside the closed room: the ceiling blocks it */
    scn_radiance_eval(r, &y, y.ns, &rng, out, NULL);
    CHECK(out[1] == 0.0f);
    scn_radiance_free(r);
    tctx_free(&t);
}

/* ---- (b) clustering ---- */

static void check_clustering(void)
{
    tctx t;
    tctx_init(&t, 8000, 4, 256, 1, 2);
    bake_fixture_desc fd = cornell_room(1.0, 1);
    CHECK(room_build(&t, &fd));
    bn_error err = {0};
    CHECK(bake_vpl(&t.c, &err) == BN_OK);
    const scn_vpls *a = &t.c.vpls_all, *o = &t.c.vpls_out;
    CHECK(a->count > 1000);
    CHECK(o->count == 256);
    CHECK(t.st.vpls_baked == a->count && t.st.vpls_written == o->count);
    double worst = 0;
    for (int c = 0; c < 3; c++) {
        double sa = depth_flux(a, -1, c), so = depth_flux(o, -1, c);
        worst = fmax(worst, fabs(so - sa) / sa);
    }
    printf("measure: clustering %zu -> %zu VPLs: worst relative flux change %.3g\n", a->count, o->count, worst);
    CHECK(worst <= 1e-6);
    check_vpl_set(a, "all");
    check_vpl_set(o, "clustered");
    int inside = 1, light_down = 1;
    for (size_t i = 0; i < o->count; i++)
        for (int k = 0; k < 3; k++)
            inside &= fabsf(o->position[3 * i + k]) <= 0.5f + 1e-5f;
    for (size_t i = 0; i < a->count; i++)
        if (a->depth[i] == 0)
            light_down &= a->normal[3 * i + 1] < -0.999f && fabsf(a->position[3 * i + 1] - 0.495f) < 1e-4f;
    CHECK(inside);
    CHECK(light_down);
    /* the clustered set lights probe-like points like the whole set (FULL
     * visibility, the same streams: the direct part cancels) */
    {
        enum { M = 64 };
        scn_surface pts[M];
        double po[3] = {0.1, 0.05, 0.2};
        size_t n = probe_points(&t.c.level.scene, po, M, pts);
        /* every VPL counts as a light here (depth 1): the written set mixes the
         * emitter's VPLs (depth 0) with the ceiling's next to them */
        bake_ctx ca = t.c, cc = t.c, c0 = t.c;
        int32_t *da = malloc(sizeof(int32_t) * a->count), *dc = malloc(sizeof(int32_t) * o->count);
        for (size_t i = 0; i < a->count; i++)
            da[i] = 1;
        for (size_t i = 0; i < o->count; i++)
            dc[i] = 1;
        ca.vpls_all.depth = da;
        cc.vpls_all = t.c.vpls_out;
        cc.vpls_all.depth = dc;
        memset(&c0.vpls_all, 0, sizeof c0.vpls_all);
        scn_radiance *ra = prepare(&ca, BN_VPL_FULL, 0.1), *rc = prepare(&cc, BN_VPL_FULL, 0.1);
        scn_radiance *rd = prepare(&c0, BN_VPL_FULL, 0.1);
        float La[3 * M], Lc[3 * M], Ld[3 * M];
        shade(ra, pts, n, 1, La, NULL);
        shade(rc, pts, n, 1, Lc, NULL);
        shade(rd, pts, n, 1, Ld, NULL);
        double e = 0, ref = 0, ei = 0, refi = 0;
        for (size_t i = 0; i < n; i++) {
            double la = lum(La + 3 * i), lc = lum(Lc + 3 * i), ld = lum(Ld + 3 * i);
            e += (la - lc) * (la - lc);
            ref += la * la;
            ei += ((la - ld) - (lc - ld)) * ((la - ld) - (lc - ld));
            refi += (la - ld) * (la - ld);
        }
        printf("measure: clustered (%zu) vs all (%zu) VPLs as lights, FULL visibility at %zu points: relative RMSE of "
               "L_s %.4g, of the VPL part %.4g\n",
               o->count, a->count, n, sqrt(e / ref), sqrt(ei / refi));
        CHECK(sqrt(ei / refi) < 0.12); /* measured 0.071 (0.078 before the quantized keys) */
        scn_radiance_free(ra);
        scn_radiance_free(rc);
        scn_radiance_free(rd);
        free(da);
        free(dc);
    }
    /* vpl_out = 0 or >= the count: the written set is the whole set */
    t.d.vpl_out = 0;
    CHECK(bake_vpl(&t.c, &err) == BN_OK);
    CHECK(t.c.vpls_out.count == t.c.vpls_all.count &&
          memcmp(t.c.vpls_out.flux, t.c.vpls_all.flux, 3 * sizeof(float) * t.c.vpls_all.count) == 0);
    t.d.vpl_out = (int)t.c.vpls_all.count + 5;
    CHECK(bake_vpl(&t.c, &err) == BN_OK);
    CHECK(t.c.vpls_out.count == t.c.vpls_all.count);
    /* down to one cluster: the flux-weighted centroid */
    t.d.vpl_out = 1;
    CHECK(bake_vpl(&t.c, &err) == BN_OK);
    CHECK(t.c.vpls_out.count == 1);
    for (int c = 0; c < 3; c++)
        CHECK_NEAR(t.c.vpls_out.flux[c], depth_flux(&t.c.vpls_all, -1, c), 1e-6 * depth_flux(&t.c.vpls_all, -1, c));
    check_vpl_set(&t.c.vpls_out, "one cluster");
    /* vpl_depth 0: the starts on the emitter only, one per path */
    t.d.vpl_depth = 0;
    t.d.vpl_out = 0;
    CHECK(bake_vpl(&t.c, &err) == BN_OK);
    int all0 = t.c.vpls_all.count == (size_t)t.d.vpl_paths;
    for (size_t i = 0; i < t.c.vpls_all.count; i++)
        all0 &= t.c.vpls_all.depth[i] == 0;
    CHECK(all0);
    tctx_free(&t);
}

/* ---- (c) determinism ---- */

static int same_set(const scn_vpls *a, const scn_vpls *b)
{
    if (a->count != b->count)
        return 0;
    size_t n = a->count;
    return n == 0 || (!memcmp(a->position, b->position, 3 * n * sizeof(float)) &&
                      !memcmp(a->normal, b->normal, 3 * n * sizeof(float)) &&
                      !memcmp(a->flux, b->flux, 3 * n * sizeof(float)) &&
                      !memcmp(a->depth, b->depth, n * sizeof(int32_t)));
}

typedef struct par_shade {
    const scn_radiance *r;
    const scn_surface *p;
    float *out;
} par_shade;

static void par_shade_task(void *user, size_t task, int thread)
{
    (void)thread;
    par_shade *ps = user;
    scn_rng rng;
    scn_rng_seed(&rng, 99, task);
    scn_radiance_eval(ps->r, &ps->p[task], ps->p[task].ng, &rng, ps->out + 3 * task, NULL);
}

static void check_determinism(void)
{
    enum { M = 48 };
    tctx t1, t2, t3;
    bake_fixture_desc fd = cornell_room(1.0, 1);
    tctx_init(&t1, 3000, 4, 128, 42, 1);
    tctx_init(&t2, 3000, 4, 128, 42, 2);
    tctx_init(&t3, 3000, 4, 128, 43, 2);
    CHECK(room_build(&t1, &fd) && room_build(&t2, &fd) && room_build(&t3, &fd));
    bn_error err = {0};
    CHECK(bake_vpl(&t1.c, &err) == BN_OK && bake_vpl(&t2.c, &err) == BN_OK && bake_vpl(&t3.c, &err) == BN_OK);
    CHECK(same_set(&t1.c.vpls_all, &t2.c.vpls_all));
    CHECK(same_set(&t1.c.vpls_out, &t2.c.vpls_out));
    CHECK(!same_set(&t1.c.vpls_all, &t3.c.vpls_all)); /* another seed: other paths */
    CHECK(t1.st.stage[BN_STAGE_VPL].rays == t2.st.stage[BN_STAGE_VPL].rays);
    /* the same seed again */
    scn_vpls keep = t2.c.vpls_all;
    memset(&t2.c.vpls_all, 0, sizeof keep);
    scn_vpls keep_out = t2.c.vpls_out;
    memset(&t2.c.vpls_out, 0, sizeof keep_out);
    t2.st.stage[BN_STAGE_VPL].rays = 0;
    CHECK(bake_vpl(&t2.c, &err) == BN_OK);
    CHECK(same_set(&keep, &t2.c.vpls_all) && same_set(&keep_out, &t2.c.vpls_out));
    scn_vpls_free(&keep);
    scn_vpls_free(&keep_out);

    double o[3] = {0.1, 0.05, 0.2};
    scn_surface pts[M];
    size_t n = probe_points(&t1.c.level.scene, o, M, pts);
    CHECK(n == M);
    for (int mode = 0; mode < 3; mode++) {
        bn_vpl_mode vis = mode == 0 ? BN_VPL_WARD : mode == 1 ? BN_VPL_ROULETTE : BN_VPL_FULL;
        scn_radiance *r1 = prepare(&t1.c, vis, 0.1), *r2 = prepare(&t2.c, vis, 0.1);
        float a[3 * M], b[3 * M], c1[3 * M], c2[3 * M];
        shade(r1, pts, n, 5, a, NULL);
        shade(r2, pts, n, 5, b, NULL);
        CHECK_MSG(!memcmp(a, b, sizeof a), "mode %d: radiance differs between the 1- and 2-thread VPL sets", mode);
        /* evaluation in a parallel loop: per-task streams, any thread count */
        par_shade p1 = {r1, pts, c1}, p2 = {r1, pts, c2};
        CHECK(scn_parallel_for(1, n, par_shade_task, &p1) == BN_OK);
        CHECK(scn_parallel_for(2, n, par_shade_task, &p2) == BN_OK);
        CHECK_MSG(!memcmp(c1, c2, sizeof c1), "mode %d: parallel evaluation differs", mode);
        count_finite(c1, 3 * n);
        scn_radiance_free(r1);
        scn_radiance_free(r2);
    }
    printf("measure: determinism: %zu VPLs (%zu clustered), identical at 1 and 2 threads and for the same seed\n",
           t1.c.vpls_all.count, t1.c.vpls_out.count);
    tctx_free(&t1);
    tctx_free(&t2);
    tctx_free(&t3);
}

/* ---- (d) visibility modes ---- */

/* The unshadowed VPL luminance at y, straight from the spec's formula
 * (an independent implementation: double precision, no SoA). */
static double unshadowed(const bake_ctx *c, const scn_surface *y)
{
    const scn_vpls *v = &c->vpls_all;
    double C = 0, c2 = c->vpl_clamp * c->vpl_clamp;
    for (size_t j = 0; j < v->count; j++) {
        if (v->depth[j] < 1)
            continue;
        const float *p = v->position + 3 * j, *n = v->normal + 3 * j;
        double w[3] = {y->p[0] - p[0], y->p[1] - p[1], y->p[2] - p[2]};
        double d2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
        if (!(d2 > 0))
            continue;
        double d = sqrt(d2);
        double cj = (n[0] * w[0] + n[1] * w[1] + n[2] * w[2]) / d;
        double cx = -(y->ns[0] * w[0] + y->ns[1] * w[1] + y->ns[2] * w[2]) / d;
        if (cj > 0 && cx > 0)
            C += lum(v->flux + 3 * j) / BN_PI * cj * cx / fmax(d2, c2);
    }
    return C;
}

static int cmp_desc_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x > y ? -1 : (x < y ? 1 : 0);
}

/* Shadow rays of the exact Ward procedure at y (a full sort): the length of
 * the shortest prefix of the decreasing c_j with C - T < tau T. */
static double exact_ward_rays(const bake_ctx *c, const scn_surface *y, double tau, double *buf)
{
    const scn_vpls *v = &c->vpls_all;
    size_t m = 0;
    double C = 0, c2 = c->vpl_clamp * c->vpl_clamp;
    for (size_t j = 0; j < v->count; j++) {
        if (v->depth[j] < 1)
            continue;
        const float *p = v->position + 3 * j, *n = v->normal + 3 * j;
        double w[3] = {y->p[0] - p[0], y->p[1] - p[1], y->p[2] - p[2]};
        double d2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
        if (!(d2 > 0))
            continue;
        double d = sqrt(d2);
        double cj = (n[0] * w[0] + n[1] * w[1] + n[2] * w[2]) / d;
        double cx = -(y->ns[0] * w[0] + y->ns[1] * w[1] + y->ns[2] * w[2]) / d;
        if (cj > 0 && cx > 0) {
            buf[m] = lum(v->flux + 3 * j) / BN_PI * cj * cx / fmax(d2, c2);
            C += buf[m++];
        }
    }
    qsort(buf, m, sizeof *buf, cmp_desc_double);
    double T = 0;
    for (size_t i = 0; i < m; i++) {
        T += buf[i];
        if (C - T < tau * T)
            return (double)(i + 1);
    }
    return (double)m;
}

static void check_visibility(void)
{
    enum { M = 96, K = 64 };
    const float rho = 0.6f;
    const double tau = 0.1;
    tctx t;
    tctx_init(&t, 4000, 4, 0, 2, 2);
    bake_fixture_desc fd = grey_room(rho, 8.0f, 0.3, 1);
    CHECK(room_build(&t, &fd));
    bn_error err = {0};
    CHECK(bake_vpl(&t.c, &err) == BN_OK);
    size_t nv = 0;
    for (size_t i = 0; i < t.c.vpls_all.count; i++)
        nv += t.c.vpls_all.depth[i] >= 1;
    /* a probe beside the block: it sees the block's sides and shadowed floor */
    double o[3] = {0.25, 0.1, 0.2};
    scn_surface pts[M];
    size_t n = probe_points(&t.c.level.scene, o, M, pts);
    CHECK(n == M);

    bake_ctx c0 = t.c;
    memset(&c0.vpls_all, 0, sizeof c0.vpls_all);
    scn_radiance *rd = prepare(&c0, BN_VPL_FULL, tau);
    scn_radiance *rf = prepare(&t.c, BN_VPL_FULL, tau);
    scn_radiance *rw = prepare(&t.c, BN_VPL_WARD, tau);
    scn_radiance *rr = prepare(&t.c, BN_VPL_ROULETTE, tau);
    static float Ld[3 * M], Lf[3 * M], Lw[3 * M], Lr[3 * M];
    scn_radiance_stats sf = {0}, sw = {0}, sr = {0}, sd = {0};
    shade(rd, pts, n, 1, Ld, &sd);
    shade(rf, pts, n, 1, Lf, &sf);
    shade(rw, pts, n, 1, Lw, &sw);

    /* Ward: the VPL part (same streams: the direct part is identical and
     * cancels) within rho/pi x tau/(1+tau) x C of the reference */
    double se = 0, sref = 0, sbound = 0, worst = 0;
    int within = 1;
    for (size_t i = 0; i < n; i++) {
        double vf = lum(Lf + 3 * i) - lum(Ld + 3 * i), vw = lum(Lw + 3 * i) - lum(Ld + 3 * i);
        double C = unshadowed(&t.c, &pts[i]);
        double bound = rho / BN_PI * tau / (1 + tau) * C;
        double slack = 1e-5 * lum(Lf + 3 * i) + 1e-4 * bound;
        within &= fabs(vw - vf) <= bound + slack;
        worst = fmax(worst, bound > 0 ? fabs(vw - vf) / bound : 0);
        se += (vw - vf) * (vw - vf);
        sref += lum(Lf + 3 * i) * lum(Lf + 3 * i);
        sbound += bound * bound;
    }
    double rmse_w = sqrt(se / sref), rmse_bound = sqrt(sbound / sref);
    double *buf = malloc(sizeof(double) * (t.c.vpls_all.count + 1)), exact = 0;
    for (size_t i = 0; i < n; i++)
        if (pts[i].albedo[0] > 0 || pts[i].albedo[1] > 0 || pts[i].albedo[2] > 0) /* not on the black emitter */
            exact += exact_ward_rays(&t.c, &pts[i], tau, buf);
    free(buf);
    /* the binned selection: never fewer rays than exact Ward, a few % more */
    CHECK(sw.shadow_traced >= exact * (1 - 1e-4) && sw.shadow_traced <= exact * 1.05 + n);
    CHECK_MSG(within, "Ward exceeds its bound tau/(1+tau) C at some point");
    CHECK(rmse_w <= rmse_bound);
    CHECK(rmse_w < 0.02);
    CHECK(sf.shadow_skipped == 0);

    /* Russian roulette: E[RR - FULL] = 0 per point over K streams */
    double rays_rr = 0, pooled = 0, pooled_var = 0, se_r = 0, worst_z = 0;
    static double D[M][K];
    for (int k = 0; k < K; k++) {
        float Ldk[3 * M];
        shade(rd, pts, n, 1000 + k, Ldk, NULL);
        shade(rr, pts, n, 1000 + k, Lr, &sr);
        for (size_t i = 0; i < n; i++) {
            double vf = lum(Lf + 3 * i) - lum(Ld + 3 * i);
            D[i][k] = (lum(Lr + 3 * i) - lum(Ldk + 3 * i)) - vf;
            if (k == 0)
                se_r += D[i][k] * D[i][k];
        }
    }
    rays_rr = sr.shadow_traced / K;
    int unbiased = 1;
    for (size_t i = 0; i < n; i++) {
        double m = 0, v = 0;
        for (int k = 0; k < K; k++)
            m += D[i][k];
        m /= K;
        for (int k = 0; k < K; k++)
            v += (D[i][k] - m) * (D[i][k] - m);
        v /= (K - 1);
        double sem = sqrt(v / K);
        double z = sem > 0 ? fabs(m) / sem : (fabs(m) > 1e-6 * lum(Lf + 3 * i) ? INFINITY : 0);
        worst_z = fmax(worst_z, z);
        unbiased &= z <= 5.0 || fabs(m) <= 1e-5 * lum(Lf + 3 * i);
        pooled += m;
        pooled_var += v / K;
    }
    double pooled_z = fabs(pooled) / sqrt(pooled_var);
    CHECK_MSG(unbiased, "RR: some point's mean over %d streams is > 5 sigma from FULL (worst z %.2f)", K, worst_z);
    CHECK_MSG(pooled_z <= 4.0, "RR: pooled z %.2f", pooled_z);
    /* expected rays <= #{c_j >= tau C} + 1/tau per point: at most n_v of course */
    CHECK(sw.shadow_traced < sf.shadow_traced);
    CHECK(rays_rr < sf.shadow_traced);
    CHECK(sw.shadow_traced + sw.shadow_skipped == sf.shadow_traced);
    CHECK(rays_rr <= (double)n * (nv < 10 ? nv : 10) + (double)n / tau + 1);
    printf("measure: visibility: %zu VPLs of depth >= 1, %zu probe points, tau %.2f\n", nv, n, tau);
    printf("measure: shadow rays FULL %.0f (%.1f per point), WARD %.0f (%.1f per point, %.2f%% of FULL), RR %.0f "
           "(mean of %d streams, %.1f per point, %.2f%% of FULL)\n",
           sf.shadow_traced, sf.shadow_traced / n, sw.shadow_traced, sw.shadow_traced / n,
           100 * sw.shadow_traced / sf.shadow_traced, rays_rr, K, rays_rr / n, 100 * rays_rr / sf.shadow_traced);
    printf("measure: exact Ward (sorted c_j) would trace %.0f (%.2f%% of FULL); the binned selection traces %.3f x "
           "that\n",
           exact, 100 * exact / sf.shadow_traced, sw.shadow_traced / exact);
    printf("measure: WARD vs FULL relative RMSE %.4g (bound sqrt(sum b^2)/sqrt(sum L^2) = %.4g; worst point %.3f "
           "of its bound)\n",
           rmse_w, rmse_bound, worst);
    printf("measure: RR one stream vs FULL relative RMSE %.4g; mean over %d streams: worst |z| %.2f, pooled z %.2f\n",
           sqrt(se_r / sref), K, worst_z, pooled_z);
    /* a sweep over tau: rays against the relative RMSE (one RR stream) */
    const double taus[5] = {0.02, 0.05, 0.1, 0.2, 0.5};
    for (int q = 0; q < 5; q++) {
        scn_radiance *w = prepare(&t.c, BN_VPL_WARD, taus[q]), *u = prepare(&t.c, BN_VPL_ROULETTE, taus[q]);
        scn_radiance_stats s1 = {0}, s2 = {0};
        shade(w, pts, n, 1, Lw, &s1);
        shade(u, pts, n, 1, Lr, &s2);
        double e1 = 0, e2 = 0;
        int ok = 1;
        for (size_t i = 0; i < n; i++) {
            double f = lum(Lf + 3 * i), a = lum(Lw + 3 * i), b = lum(Lr + 3 * i);
            e1 += (a - f) * (a - f);
            e2 += (b - f) * (b - f);
            double bound = rho / BN_PI * taus[q] / (1 + taus[q]) * unshadowed(&t.c, &pts[i]);
            ok &= fabs(a - f) <= bound * (1 + 1e-4) + 1e-5 * f;
        }
        CHECK_MSG(ok, "Ward tau %g exceeds its bound", taus[q]);
        printf("measure: tau %.2f: WARD %.1f rays/point (%.2f%% of FULL), rel. RMSE %.3g; RR %.1f rays/point "
               "(%.3f%%), rel. RMSE %.3g\n",
               taus[q], s1.shadow_traced / n, 100 * s1.shadow_traced / sf.shadow_traced, sqrt(e1 / sref),
               s2.shadow_traced / n, 100 * s2.shadow_traced / sf.shadow_traced, sqrt(e2 / sref));
        scn_radiance_free(w);
        scn_radiance_free(u);
    }
    scn_radiance_free(rd);
    scn_radiance_free(rf);
    scn_radiance_free(rw);
    scn_radiance_free(rr);
    tctx_free(&t);
}

/* ---- (e) scale invariance ---- */

static void check_scale(void)
{
    enum { M = 64 };
    const double scales[3] = {1e-3, 1.0, 1e3};
    static float L[2][3][3 * M];
    size_t counts[3] = {0, 0, 0};
    double flux[3] = {0, 0, 0};
    scn_surface pts[3][M];
    size_t n[3] = {0, 0, 0};
    for (int si = 0; si < 3; si++) {
        double s = scales[si];
        tctx t;
        tctx_init(&t, 3000, 3, 0, 4, 2);
        bake_fixture_desc fd = cornell_room(s, 1);
        CHECK(room_build(&t, &fd));
        bn_error err = {0};
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        counts[si] = t.c.vpls_all.count;
        flux[si] = depth_flux(&t.c.vpls_all, -1, -1) / (s * s);
        double o[3] = {0.1 * s, 0.05 * s, 0.2 * s};
        n[si] = probe_points(&t.c.level.scene, o, M, pts[si]);
        for (int m = 0; m < 2; m++) {
            scn_radiance *r = prepare(&t.c, m == 0 ? BN_VPL_WARD : BN_VPL_FULL, 0.1);
            shade(r, pts[si], n[si], 8, L[m][si], NULL);
            scn_radiance_free(r);
        }
        tctx_free(&t);
    }
    CHECK(n[0] == M && n[1] == M && n[2] == M);
    CHECK(counts[0] == counts[1] && counts[1] == counts[2]);
    CHECK_NEAR(flux[0] / flux[1], 1.0, 1e-4);
    CHECK_NEAR(flux[2] / flux[1], 1.0, 1e-4);
    for (int m = 0; m < 2; m++) {
        double worst = 0;
        for (int si = 0; si < 3; si += 2)
            for (size_t i = 0; i < M; i++)
                for (int c = 0; c < 3; c++) {
                    double a = L[m][si][3 * i + c], b = L[m][1][3 * i + c];
                    double rel = fabs(a - b) / fmax(fmax(fabs(a), fabs(b)), 1e-12);
                    worst = fmax(worst, rel);
                }
        printf("measure: scale 1e-3 / 1 / 1e3 (%s): %zu VPLs each, worst relative L_s difference %.3g over %d points\n",
               m == 0 ? "WARD" : "FULL", counts[1], worst, M);
        CHECK_MSG(worst <= 1e-3, "scale invariance (%s): %g", m == 0 ? "WARD" : "FULL", worst);
    }
}

/* ---- self-shadowing: a convex empty room lit by a point light, where no
 * VPL is hidden from any point: FULL must equal the unshadowed sum ---- */

static void check_self_shadow(void)
{
    enum { M = 64 };
    const double scales[3] = {1e-3, 1.0, 1e3};
    const float rho = 0.5f;
    for (int si = 0; si < 3; si++) {
        double s = scales[si];
        tctx t;
        tctx_init(&t, 2000, 3, 0, 6, 2);
        bake_fixture_desc fd = grey_room(rho, 0, 0, 0);
        fd.size = s;
        CHECK(room_build(&t, &fd));
        t.c.level.scene.lights = calloc(1, sizeof(scn_light));
        t.c.level.scene.light_count = 1;
        scn_light *l = &t.c.level.scene.lights[0];
        l->type = SCN_LIGHT_POINT;
        l->position[0] = (float)(0.1 * s), l->position[1] = (float)(0.3 * s), l->position[2] = (float)(-0.2 * s);
        l->intensity[0] = l->intensity[1] = l->intensity[2] = (float)(s * s); /* the same irradiance at every scale */
        bn_error err = {0};
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        scn_surface pts[M];
        double o[3] = {-0.3 * s, -0.2 * s, 0.35 * s}; /* off-centre: grazing views of walls and corners */
        size_t n = probe_points(&t.c.level.scene, o, M, pts);
        bake_ctx c0 = t.c;
        memset(&c0.vpls_all, 0, sizeof c0.vpls_all);
        scn_radiance *rd = prepare(&c0, BN_VPL_FULL, 0.1), *rf = prepare(&t.c, BN_VPL_FULL, 0.1);
        float Ld[3 * M], Lf[3 * M];
        shade(rd, pts, n, 1, Ld, NULL);
        shade(rf, pts, n, 1, Lf, NULL);
        double worst = 0;
        for (size_t i = 0; i < n; i++) {
            double vf = lum(Lf + 3 * i) - lum(Ld + 3 * i), want = rho / BN_PI * unshadowed(&t.c, &pts[i]);
            worst = fmax(worst, fabs(vf - want) / want);
        }
        printf("measure: self-shadowing at scale %g: worst |FULL - unshadowed| / unshadowed %.3g over %zu points\n", s,
               worst, n);
        CHECK_MSG(worst <= 1e-4, "scale %g: a VPL is falsely occluded (%g)", s, worst);
        scn_radiance_free(rd);
        scn_radiance_free(rf);
        tctx_free(&t);
    }
}

/* ---- (f) adversarial inputs ---- */

static void check_adversarial(void)
{
    bn_error err = {0};
    size_t nf0 = nonfinite;
    /* a VPL exactly at the shaded point, and worse */
    {
        tctx t;
        tctx_init(&t, 2000, 3, 0, 1, 2);
        bake_fixture_desc fd = cornell_room(1.0, 0);
        CHECK(room_build(&t, &fd));
        scn_surface y;
        float dn[3] = {0, -1, 0};
        scn_hit h;
        scn_trace_closest(&t.c.level.scene, (float[3]){0.1f, 0.0f, 0.1f}, dn, 0, INFINITY, &h);
        CHECK(h.hit);
        scn_surface_at(&t.c.level.scene, &h, dn, &y);
        enum { NV = 9 };
        static float P[3 * NV], N[3 * NV], F[3 * NV];
        static int32_t Dp[NV];
        const float nan = NAN, inf = INFINITY;
        float pos[NV][3] = {{y.p[0], y.p[1], y.p[2]},
                            {y.p[0], y.p[1] + 1e-30f, y.p[2]},
                            {y.p[0], nextafterf(y.p[1], 0.0f), y.p[2]},
                            {0.2f, 0.4f, 0.1f},
                            {inf, 0, 0},
                            {0.1f, 0.3f, nan},
                            {0.1f, 0.3f, 0.1f},
                            {3e38f, -3e38f, 3e38f},
                            {0.3f, 0.2f, 0.0f}};
        float nrm[NV][3] = {{0, 1, 0},  {0, -1, 0}, {0, -1, 0}, {0, 0, 0}, {0, -1, 0},
                            {0, -1, 0}, {nan, 1, 0}, {0, -1, 0},
                            {0, -1e-30f, 0}};
        float fl[NV][3];
        for (int i = 0; i < NV; i++)
            fl[i][0] = fl[i][1] = fl[i][2] = 1.0f;
        memcpy(P, pos, sizeof P);
        memcpy(N, nrm, sizeof N);
        memcpy(F, fl, sizeof F);
        for (int i = 0; i < NV; i++)
            Dp[i] = 1;
        bake_ctx c1 = t.c, c0 = t.c;
        c1.vpls_all.count = 1; /* the VPL at the point only */
        c1.vpls_all.position = P, c1.vpls_all.normal = N, c1.vpls_all.flux = F, c1.vpls_all.depth = Dp;
        memset(&c0.vpls_all, 0, sizeof c0.vpls_all);
        for (int mode = 0; mode < 3; mode++) {
            bn_vpl_mode vis = mode == 0 ? BN_VPL_WARD : mode == 1 ? BN_VPL_ROULETTE : BN_VPL_FULL;
            scn_radiance *r1 = prepare(&c1, vis, 0.1), *r0 = prepare(&c0, vis, 0.1);
            float a[3], b[3];
            scn_radiance_stats st = {0};
            shade(r1, &y, 1, 3, a, &st);
            shade(r0, &y, 1, 3, b, NULL);
            CHECK_MSG(!memcmp(a, b, sizeof a), "a VPL at the shaded point must contribute 0");
            CHECK(st.shadow_traced == 0 && st.shadow_skipped == 0);
            scn_radiance_free(r1);
            scn_radiance_free(r0);
            /* all the broken ones together, huge flux among them */
            c1.vpls_all.count = NV;
            F[3 * 8] = F[3 * 8 + 1] = F[3 * 8 + 2] = 3e38f;
            F[3 * 3 + 1] = nan;
            scn_radiance *rb = prepare(&c1, vis, 0.1);
            shade(rb, &y, 1, 3, a, NULL);
            scn_radiance_free(rb);
            c1.vpls_all.count = 1;
            F[3 * 8] = F[3 * 8 + 1] = F[3 * 8 + 2] = 1;
            F[3 * 3 + 1] = 1;
        }
        /* broken surfaces */
        scn_radiance *r = prepare(&t.c, BN_VPL_WARD, 0.1);
        scn_surface bad = y;
        float out[3];
        bad.p[0] = NAN;
        scn_radiance_eval(r, &bad, bad.ng, NULL, out, NULL);
        count_finite(out, 3);
        bad = y;
        bad.ns[0] = bad.ns[1] = bad.ns[2] = NAN;
        bad.ng[0] = bad.ng[1] = bad.ng[2] = 0;
        bad.emission[0] = INFINITY, bad.emission[1] = NAN, bad.emission[2] = -1;
        scn_radiance_eval(r, &bad, bad.ng, NULL, out, NULL);
        count_finite(out, 3);
        CHECK(out[0] == FLT_MAX && out[1] == 0 && out[2] == 0);
        bad = y;
        bad.albedo[0] = 1e30f, bad.albedo[1] = NAN, bad.albedo[2] = -5;
        scn_radiance_eval(r, &bad, bad.ng, NULL, out, NULL);
        count_finite(out, 3);
        scn_radiance_free(r);
        tctx_free(&t);
    }
    /* a shaded point on the emitter (given an albedo, so E is evaluated there too) */
    {
        tctx t;
        tctx_init(&t, 2000, 3, 0, 1, 2);
        bake_fixture_desc fd = cornell_room(1.0, 0);
        CHECK(room_build(&t, &fd));
        for (int c = 0; c < 3; c++)
            t.c.level.scene.materials[3].base_color[c] = 0.5f;
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        float up[3] = {0, 1, 0};
        scn_hit h;
        scn_trace_closest(&t.c.level.scene, (float[3]){0.01f, 0.0f, 0.02f}, up, 0, INFINITY, &h);
        CHECK(h.hit && t.c.level.scene.material[h.tri] == 3);
        scn_surface y;
        scn_surface_at(&t.c.level.scene, &h, up, &y);
        scn_radiance *r = prepare(&t.c, BN_VPL_WARD, 0.1);
        float out[3];
        shade(r, &y, 1, 1, out, NULL);
        CHECK(out[0] >= 17.0f && out[1] >= 12.0f && out[2] >= 4.0f);
        /* a depth-0 VPL (on the emitter) sits exactly at a shaded point: the
         * radiance stage ignores depth 0, so put one of depth 1 there */
        bake_ctx c1 = t.c;
        float P[3] = {y.p[0], y.p[1], y.p[2]}, N[3] = {y.ns[0], y.ns[1], y.ns[2]}, F[3] = {5, 5, 5};
        int32_t Dp[1] = {1};
        c1.vpls_all.count = 1, c1.vpls_all.position = P, c1.vpls_all.normal = N, c1.vpls_all.flux = F;
        c1.vpls_all.depth = Dp;
        scn_radiance *r1 = prepare(&c1, BN_VPL_FULL, 0.1);
        shade(r1, &y, 1, 1, out, NULL);
        scn_radiance_free(r1);
        scn_radiance_free(r);
        tctx_free(&t);
    }
    /* zero-area emissive triangles, chosen half of the time by the CDF */
    {
        tctx t;
        tctx_init(&t, 2000, 3, 64, 1, 2);
        bake_fixture_desc fd = cornell_room(1.0, 1);
        CHECK(bake_fixture_room(&t.c.level.scene, &fd));
        scn_scene *s = &t.c.level.scene;
        size_t n0 = s->tri_count, n1 = n0 + 2;
        s->position = realloc(s->position, n1 * 9 * sizeof(float));
        s->normal = realloc(s->normal, n1 * 9 * sizeof(float));
        s->uv0 = realloc(s->uv0, n1 * 6 * sizeof(float));
        s->material = realloc(s->material, n1 * sizeof(int32_t));
        s->node = realloc(s->node, n1 * sizeof(int32_t));
        float deg[2][9] = {{0.1f, 0.2f, 0.1f, 0.1f, 0.2f, 0.1f, 0.1f, 0.2f, 0.1f},  /* a point */
                           {0.0f, 0.1f, 0.0f, 0.1f, 0.1f, 0.0f, 0.2f, 0.1f, 0.0f}}; /* a line */
        for (int k = 0; k < 2; k++) {
            memcpy(s->position + 9 * (n0 + k), deg[k], sizeof deg[k]);
            memset(s->normal + 9 * (n0 + k), 0, 9 * sizeof(float));
            memset(s->uv0 + 6 * (n0 + k), 0, 6 * sizeof(float));
            s->material[n0 + k] = 3;
            s->node[n0 + k] = 0;
        }
        s->tri_count = n1;
        build_emitters(s); /* skips them: power 0 */
        size_t ne = s->emissive_count;
        s->emissive_tri = realloc(s->emissive_tri, (ne + 2) * sizeof(uint32_t));
        s->emissive_cdf = realloc(s->emissive_cdf, (ne + 2) * sizeof(double));
        for (size_t i = 0; i < ne; i++)
            s->emissive_cdf[i] *= 0.5;
        s->emissive_tri[ne] = (uint32_t)n0, s->emissive_cdf[ne] = 0.75;
        s->emissive_tri[ne + 1] = (uint32_t)n0 + 1, s->emissive_cdf[ne + 1] = 1.0;
        s->emissive_count = ne + 2;
        t.c.vpl_clamp = 0.01 * s->diagonal;
        CHECK(scn_trace_build(s, 1, &err) == BN_OK);
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        check_vpl_set(&t.c.vpls_all, "zero-area emitters");
        check_vpl_set(&t.c.vpls_out, "zero-area emitters, clustered");
        CHECK(t.c.vpls_all.count > 0);
        scn_surface pts[32];
        double o[3] = {0.2, 0.1, 0.2};
        size_t n = probe_points(s, o, 32, pts);
        static const bn_vpl_mode modes[3] = {BN_VPL_ROULETTE, BN_VPL_WARD, BN_VPL_FULL};
        for (int mode = 0; mode < 3; mode++) {
            scn_radiance *r = prepare(&t.c, modes[mode], 0.1);
            float out[3 * 32];
            shade(r, pts, n, 2, out, NULL);
            scn_radiance_free(r);
        }
        tctx_free(&t);
    }
    /* an empty scene: no triangles; with no light, then with a point light */
    {
        tctx t;
        tctx_init(&t, 500, 3, 16, 1, 2);
        CHECK(scn_trace_build(&t.c.level.scene, 1, &err) == BN_OK);
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        CHECK(t.c.vpls_all.count == 0 && t.c.vpls_out.count == 0 && t.st.vpls_baked == 0);
        t.c.level.scene.lights = calloc(1, sizeof(scn_light));
        t.c.level.scene.light_count = 1;
        t.c.level.scene.lights[0].type = SCN_LIGHT_POINT;
        t.c.level.scene.lights[0].position[1] = 1.0f;
        t.c.level.scene.lights[0].intensity[0] = t.c.level.scene.lights[0].intensity[1] = t.c.level.scene.lights[0].intensity[2] = 1;
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        CHECK(t.c.vpls_all.count == 0);
        scn_surface y;
        memset(&y, 0, sizeof y);
        y.ng[1] = y.ns[1] = 1;
        y.albedo[0] = y.albedo[1] = y.albedo[2] = 0.5f;
        static const bn_vpl_mode modes[3] = {BN_VPL_ROULETTE, BN_VPL_WARD, BN_VPL_FULL};
        for (int mode = 0; mode < 3; mode++) {
            scn_radiance *r = prepare(&t.c, modes[mode], 0.1);
            float out[3];
            shade(r, &y, 1, 1, out, NULL);
            CHECK_NEAR(out[0], 0.5 / BN_PI, 1e-6); /* I / d^2 = 1, no occluder */
            t.c.level.scene.lights[0].position[1] = 0.0f; /* the light at the shaded point */
            shade(r, &y, 1, 1, out, NULL);
            CHECK(out[0] == 0);
            t.c.level.scene.lights[0].position[1] = 1.0f;
            scn_radiance_free(r);
        }
        tctx_free(&t);
    }
    /* a room without lights */
    {
        tctx t;
        tctx_init(&t, 1000, 3, 16, 1, 2);
        bake_fixture_desc fd = grey_room(0.5f, 0, 0, 1);
        CHECK(room_build(&t, &fd));
        CHECK(bake_vpl(&t.c, &err) == BN_OK);
        CHECK(t.c.vpls_all.count == 0 && t.c.vpls_out.count == 0);
        scn_surface pts[16];
        double o[3] = {0.2, 0.1, 0.2};
        size_t n = probe_points(&t.c.level.scene, o, 16, pts);
        scn_radiance *r = prepare(&t.c, BN_VPL_WARD, 0.1);
        float out[3 * 16];
        shade(r, pts, n, 1, out, NULL);
        int zero = 1;
        for (size_t i = 0; i < 3 * n; i++)
            zero &= out[i] == 0;
        CHECK(zero);
        scn_radiance_free(r);
        tctx_free(&t);
    }
    /* bad options */
    {
        tctx t;
        tctx_init(&t, 10, 1, 0, 1, 1);
        scn_radiance *r = NULL;
        CHECK(scn_radiance_prepare(&t.c.level.scene, &t.c.vpls_all, t.c.vpl_clamp, BN_VPL_WARD, NAN, &r, &err) == BN_ERR_INVALID_ARG && !r);
        CHECK(scn_radiance_prepare(&t.c.level.scene, &t.c.vpls_all, t.c.vpl_clamp, BN_VPL_WARD, -1, &r, &err) == BN_ERR_INVALID_ARG && !r);
        CHECK(scn_radiance_prepare(&t.c.level.scene, &t.c.vpls_all, t.c.vpl_clamp, (bn_vpl_mode)7, 0.1, &r, &err) == BN_ERR_INVALID_ARG && !r);
        CHECK(scn_radiance_prepare(&t.c.level.scene, &t.c.vpls_all, t.c.vpl_clamp, BN_VPL_UNSHADOWED, 0.1, &r, &err) == BN_ERR_INVALID_ARG && !r);
        scn_radiance_free(NULL);
    }
    printf("measure: adversarial: non-finite outputs %zu\n", nonfinite - nf0);
}

int main(void)
{
    check_energy();
    check_sources();
    check_direct();
    check_clustering();
    check_determinism();
    check_visibility();
    check_scale();
    check_self_shadow();
    check_adversarial();
    printf("measure: non-finite values in all outputs: %zu\n", nonfinite);
    CHECK(nonfinite == 0);
    return bn_test_report("unit_bake_radiance");
}
