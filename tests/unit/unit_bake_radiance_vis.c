/* unit_bake_radiance_vis: the static radiance's VPL visibility modes (full,
 * Ward, roulette) against the full reference and Ward's exact sort, and
 * adversarial inputs (degenerate and zero-area emitters, points on
 * emitters, non-finite values), on the synthetic room of bake_fixture.h.
 * Prints the figures it measures (one line each, "measure: ..."). */
#include "bake_radiance_test.h"


static int cmp_desc_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x > y ? -1 : (x < y ? 1 : 0);
}

/* Shadow rays of the exact Ward procedure at y (a full sort): the length of
 * the shortest prefix of the decreasing c_j with C - T < tau T. */
static double exact_ward_rays(const bake_ctx *c, const scn_surface *y, double tau, double *buf)
{
    size_t m = 0;
    double C = 0;
    for (size_t j = 0; j < c->vpls_all.count; j++) {
        double cj = vpl_cj(c, y, j);
        if (cj >= 0) {
            buf[m] = cj;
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
    check_visibility();
    check_adversarial();
    printf("measure: non-finite values in all outputs: %zu\n", nonfinite);
    CHECK(nonfinite == 0);
    return bn_test_report("unit_bake_radiance_vis");
}
