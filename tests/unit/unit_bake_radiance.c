/* unit_bake_radiance: the bake's VPL stage and static radiance on the
 * synthetic room of bake_fixture.h: energy of the light paths, their
 * sources, direct light against closed forms, clustering, determinism,
 * scale invariance, self-shadowing. The visibility modes and the
 * adversarial inputs: unit_bake_radiance_vis. Prints the figures it measures
 * (one line each, "measure: ..."). */
#include "bake_radiance_test.h"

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

int main(void)
{
    check_energy();
    check_sources();
    check_direct();
    check_clustering();
    check_determinism();
    check_scale();
    check_self_shadow();
    printf("measure: non-finite values in all outputs: %zu\n", nonfinite);
    CHECK(nonfinite == 0);
    return bn_test_report("unit_bake_radiance");
}
