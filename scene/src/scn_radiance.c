/* scn_radiance.c: the static radiance leaving a diffuse surface
 * point y toward wo:
 *
 *     L_s(y -> wo) = Le(y) + rho(y) / pi * E(y),
 *
 * E = direct irradiance from the punctual lights (one shadow ray each), from
 * the emissive triangles (RAD_EMISSIVE_SAMPLES light samples by the power
 * CDF, shadow rays, no MIS) and from the sky (RAD_SKY_SAMPLES cosine samples,
 * shadow rays to infinity), plus the indirect irradiance of the VPLs of depth
 * >= 1 (the VPLs of depth 0 sit on the emitters: that light is the direct
 * term). A VPL j contributes, spec "Virtual point lights":
 *
 *     E_j = Phi_j / pi * max(0, n_j . w) max(0, -n_x . w) / max(|x - y_j|^2, clamp^2) * V,
 *     w = (x - y_j) / |x - y_j|,
 *
 * and 0 where x = y_j. Visibility follows Thesis IV's priority scheme: the
 * unshadowed contribution c_j (the luminance of E_j without V) of every VPL
 * first, then shadow rays by mode:
 *   BN_VPL_FULL  a ray for every VPL with c_j > 0 (the reference);
 *   BN_VPL_WARD  Ward 1991: rays in decreasing c_j until the untested rest
 *                U < tau x the tested total T; the rest scaled by the tested
 *                ratio sum(V c) / sum(c). Biased, bounded: |error| <= U <
 *                tau / (1 + tau) x C in luminance (C = sum c_j);
 *   BN_VPL_ROULETTE  a ray with probability p_j = min(1, c_j / (tau C)),
 *                weight V / p_j, untraced VPLs add 0 (unbiased; expected rays
 *                <= #{c_j >= tau C} + 1 / tau).
 *
 * Self-shadowing: ray origins move off y along the geometric normal by
 *     eps(p) = 32 FLT_EPSILON x (scene diagonal + max|p_i|)
 * (32 float ulps of the size of the vertex coordinates and of the point), and
 * a shadow ray of length d stops eps(x) + 32 FLT_EPSILON d before its target
 * (itself lifted off its surface by eps there): the hit-distance term. Every
 * term is proportional to the scene's scale, so a level at 1e-3 m and one at
 * 1e3 m shade alike (unit_bake_radiance checks 1e-3 relative).
 * scn_surface carries no hit distance; the scn_vpl walk adds 32 ulps of it.
 *
 * Non-finite values never leave scn_radiance_eval: VPLs are filtered at
 * prepare, inputs are checked and clamped, the output is clamped to
 * [0, FLT_MAX]. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "scn/scn.h"
#include "bn/bn_checked.h"
#include "bn/bn_math.h"

enum { RAD_EMISSIVE_SAMPLES = 16, RAD_SKY_SAMPLES = 16, RAD_BLOCK = 256, RAD_KEYS = 1024 };
#define RAD_MAX_COORD 1e30f /* |coordinates| beyond this are refused: differences stay finite */

struct scn_radiance {
    const scn_scene *s;
    bn_vpl_mode vis;
    double tau;
    float clamp2;
    double eps_scene;
    size_t n;                     /* VPLs of depth >= 1 */
    float *px, *py, *pz;          /* positions */
    float *nx, *ny, *nz;          /* unit normals */
    float *fr, *fg, *fb, *fy;     /* flux / pi per channel, and its luminance */
    float *block;
};


static int finite_coord3(const float v[3])
{
    for (int k = 0; k < 3; k++)
        if (!isfinite(v[k]) || fabsf(v[k]) > RAD_MAX_COORD)
            return 0;
    return 1;
}

/* A unit copy of v, or 0 when v is not a usable direction. */
static int unit3(const float v[3], double out[3])
{
    if (!isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]))
        return 0;
    double l = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    if (!(l > 1e-3) || !isfinite(l))
        return 0;
    for (int k = 0; k < 3; k++)
        out[k] = v[k] / l;
    return 1;
}

static double eps_at(const scn_radiance *r, const float p[3])
{
    double m = fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
    return r->eps_scene + 32.0 * FLT_EPSILON * m;
}

/* Unblocked from o (already lifted) to t (already lifted)? Counts the ray. */
static int visible(const scn_radiance *r, const double o[3], double eps_o, const double t[3], double *rays)
{
    double d[3] = {t[0] - o[0], t[1] - o[1], t[2] - o[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double tmax = len - eps_o - 32.0 * FLT_EPSILON * len;
    if (!(tmax > 0) || !isfinite(len))
        return 1; /* the target is within the offset: nothing can be between */
    float of[3] = {(float)o[0], (float)o[1], (float)o[2]};
    float df[3] = {(float)(d[0] / len), (float)(d[1] / len), (float)(d[2] / len)};
    *rays += 1;
    return !scn_trace_occluded(r->s, of, df, 0.0f, (float)tmax);
}

/* KHR_lights_punctual's spot falloff (its reference code): t = saturate((cos -
 * cos_outer) / max(0.001, cos_inner - cos_outer)), attenuation t^2 (steep
 * just inside the outer cone, level toward the inner one). */
static double spot_falloff(double cos_outer, double cos_inner, double ct)
{
    double t = (ct - cos_outer) / fmax(0.001, cos_inner - cos_outer);
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    return t * t;
}

/* ---- prepare / free ---- */

bn_result scn_radiance_prepare(const scn_scene *s, const scn_vpls *v, double clamp_distance, bn_vpl_mode vis,
                               double tau, scn_radiance **out, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "scn_radiance_prepare: no output");
    *out = NULL;
    if (!s || !v)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "scn_radiance_prepare: no scene or VPL set");
    if (vis != BN_VPL_WARD && vis != BN_VPL_ROULETTE && vis != BN_VPL_FULL)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "unknown visibility mode %d", (int)vis);
    if (!(tau >= 0) || !isfinite(tau))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "the VPL threshold must be finite and >= 0");
    scn_radiance *r = calloc(1, sizeof *r);
    if (!r)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    r->s = s;
    r->vis = vis;
    r->tau = tau;
    double diag = s->diagonal > 0 && isfinite(s->diagonal) ? s->diagonal : 0.0;
    r->eps_scene = 32.0 * FLT_EPSILON * diag;
    double clamp = clamp_distance > 0 && isfinite(clamp_distance) ? clamp_distance : 0.01 * (diag > 0 ? diag : 1.0);
    float c2 = (float)(clamp * clamp);
    r->clamp2 = c2 > FLT_MIN && isfinite(c2) ? c2 : FLT_MIN;

    /* the VPLs of depth >= 1 with finite data and positive flux, in the set's order */
    size_t n = 0, count = v->position && v->normal && v->flux && v->depth ? v->count : 0;
    for (size_t i = 0; i < count; i++)
        n += v->depth[i] >= 1;
    size_t np = (n + RAD_BLOCK - 1) / RAD_BLOCK * RAD_BLOCK; /* padded with zeros: flux 0, c = 0 */
    r->block = bn_calloc_array(np ? 10 * np : 1, sizeof(float));
    if (!r->block) {
        free(r);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %zu VPLs", n);
    }
    float *b = r->block;
    r->px = b, r->py = b + np, r->pz = b + 2 * np, r->nx = b + 3 * np, r->ny = b + 4 * np, r->nz = b + 5 * np;
    r->fr = b + 6 * np, r->fg = b + 7 * np, r->fb = b + 8 * np, r->fy = b + 9 * np;
    size_t k = 0;
    for (size_t i = 0; i < count; i++) {
        if (v->depth[i] < 1)
            continue;
        const float *p = v->position + 3 * i, *f = v->flux + 3 * i;
        double nn[3], fl[3];
        if (!finite_coord3(p) || !unit3(v->normal + 3 * i, nn))
            continue;
        for (int q = 0; q < 3; q++)
            fl[q] = f[q] > 0 && isfinite(f[q]) ? f[q] / BN_PI : 0.0;
        double y = bn_luminance_d(fl);
        if (!(y > 0) || !isfinite((float)y))
            continue;
        r->px[k] = p[0], r->py[k] = p[1], r->pz[k] = p[2];
        r->nx[k] = (float)nn[0], r->ny[k] = (float)nn[1], r->nz[k] = (float)nn[2];
        r->fr[k] = (float)fl[0], r->fg[k] = (float)fl[1], r->fb[k] = (float)fl[2], r->fy[k] = (float)y;
        k++;
    }
    /* the arrays keep stride np; entries k.. stay zero (filtered VPLs leave more padding) */
    r->n = k;
    *out = r;
    return BN_OK;
}

void scn_radiance_free(scn_radiance *r)
{
    if (!r)
        return;
    free(r->block);
    free(r);
}

/* ---- direct light ---- */

static void direct_punctual(const scn_radiance *r, const double x[3], const double ns[3], const double o[3],
                            double eps, double E[3], double *rays)
{
    const scn_scene *s = r->s;
    for (size_t i = 0; i < s->light_count; i++) {
        const scn_light *l = &s->lights[i];
        double I[3];
        for (int c = 0; c < 3; c++)
            I[c] = l->intensity[c] > 0 && isfinite(l->intensity[c]) ? l->intensity[c] : 0.0;
        if (!(bn_luminance_d(I) > 0))
            continue;
        double ld[3];
        if (!unit3(l->direction, ld))
            ld[0] = 0, ld[1] = 0, ld[2] = -1;
        double w[3], g;
        if (l->type == SCN_LIGHT_DIRECTIONAL) {
            w[0] = -ld[0], w[1] = -ld[1], w[2] = -ld[2];
            double cx = ns[0] * w[0] + ns[1] * w[1] + ns[2] * w[2];
            if (!(cx > 0))
                continue;
            float of[3] = {(float)o[0], (float)o[1], (float)o[2]}, df[3] = {(float)w[0], (float)w[1], (float)w[2]};
            *rays += 1;
            if (scn_trace_occluded(s, of, df, 0.0f, INFINITY))
                continue;
            g = cx;
        } else {
            if (!finite_coord3(l->position))
                continue;
            double d[3] = {l->position[0] - x[0], l->position[1] - x[1], l->position[2] - x[2]};
            double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if (!(d2 > 0) || !isfinite(d2))
                continue; /* a light at the shaded point */
            double dist = sqrt(d2);
            for (int k = 0; k < 3; k++)
                w[k] = d[k] / dist;
            double cx = ns[0] * w[0] + ns[1] * w[1] + ns[2] * w[2];
            if (!(cx > 0))
                continue;
            /* KHR_lights_punctual: range window max(min(1 - (d/range)^4, 1), 0) / d^2 */
            double att = 1.0 / d2;
            if (l->range > 0 && isfinite(l->range)) {
                double q = dist / l->range, win = 1.0 - q * q * q * q;
                att *= win < 0 ? 0 : (win > 1 ? 1 : win);
            }
            if (l->type == SCN_LIGHT_SPOT) {
                double co = bn_clampd(l->cos_outer, -1.0, 1.0), ci = bn_clampd(l->cos_inner, co, 1.0);
                double ct = -(w[0] * ld[0] + w[1] * ld[1] + w[2] * ld[2]);
                att *= spot_falloff(co, ci, ct);
            }
            if (!(att > 0))
                continue;
            double t[3] = {l->position[0], l->position[1], l->position[2]};
            if (!visible(r, o, eps, t, rays))
                continue;
            g = cx * att;
        }
        for (int c = 0; c < 3; c++)
            E[c] += I[c] * g;
    }
}

/* E from the emissive triangles: sum over samples of
 * Le cos_x cos_l / d^2 x A_t / p_t, over RAD_EMISSIVE_SAMPLES. */
static void direct_emissive(const scn_radiance *r, const double x[3], const double ns[3], const double o[3],
                            double eps, scn_rng *rng, double E[3], double *rays)
{
    const scn_scene *s = r->s;
    if (!s->emissive_count || !s->emissive_tri || !s->emissive_cdf)
        return;
    double acc[3] = {0, 0, 0};
    for (int i = 0; i < RAD_EMISSIVE_SAMPLES; i++) {
        double u0 = scn_rng_double(rng), u1 = scn_rng_double(rng), u2 = scn_rng_double(rng);
        double p_t;
        size_t k = scn_cdf_pick(s->emissive_cdf, s->emissive_count, u0, &p_t, NULL);
        uint32_t t = s->emissive_tri[k];
        if (!(p_t > 0) || t >= s->tri_count)
            continue;
        const float *v = s->position + 9 * (size_t)t;
        double e1[3] = {v[3] - v[0], v[4] - v[1], v[5] - v[2]}, e2[3] = {v[6] - v[0], v[7] - v[1], v[8] - v[2]};
        double cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        double area2 = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
        if (!(area2 > 0) || !isfinite(area2))
            continue; /* zero-area emitter */
        double n[3] = {cr[0] / area2, cr[1] / area2, cr[2] / area2};
        double su = sqrt(u1), bu = su * (1.0 - u2), bv = su * u2;
        double p[3];
        for (int q = 0; q < 3; q++)
            p[q] = v[q] + bu * e1[q] + bv * e2[q];
        double d[3] = {p[0] - x[0], p[1] - x[1], p[2] - x[2]};
        double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (!(d2 > 0) || !isfinite(d2))
            continue;
        double dist = sqrt(d2), w[3] = {d[0] / dist, d[1] / dist, d[2] / dist};
        double cx = ns[0] * w[0] + ns[1] * w[1] + ns[2] * w[2];
        double cl = -(n[0] * w[0] + n[1] * w[1] + n[2] * w[2]);
        if (cl < 0 && s->materials[s->material[t]].double_sided) {
            cl = -cl;
            n[0] = -n[0], n[1] = -n[1], n[2] = -n[2];
        }
        if (!(cx > 0) || !(cl > 0))
            continue;
        scn_hit h = {1, (float)dist, t, (float)bu, (float)bv};
        float wf[3] = {(float)w[0], (float)w[1], (float)w[2]};
        scn_surface sf;
        scn_surface_at(s, &h, wf, &sf);
        double le[3];
        for (int c = 0; c < 3; c++)
            le[c] = sf.emission[c] > 0 && isfinite(sf.emission[c]) ? sf.emission[c] : 0.0;
        if (!(bn_luminance_d(le) > 0))
            continue;
        float pf[3] = {(float)p[0], (float)p[1], (float)p[2]};
        double e_l = eps_at(r, pf), tg[3] = {p[0] + n[0] * e_l, p[1] + n[1] * e_l, p[2] + n[2] * e_l};
        if (!visible(r, o, eps, tg, rays))
            continue;
        double g = cx * cl / d2 * (0.5 * area2) / p_t;
        for (int c = 0; c < 3; c++)
            acc[c] += le[c] * g;
    }
    for (int c = 0; c < 3; c++)
        E[c] += acc[c] / RAD_EMISSIVE_SAMPLES;
}

/* E from the sky: pi / S x sum of L(w) V(w) over cosine-distributed w. */
static void direct_sky(const scn_radiance *r, const double ns[3], const double ng[3], const double o[3],
                       scn_rng *rng, double E[3], double *rays)
{
    const scn_scene *s = r->s;
    if (!s->has_sky || !s->sky.rgb)
        return;
    bn_vec3d n = bn_v3d(ns[0], ns[1], ns[2]), t, b;
    bn_basis3d(n, &t, &b);
    double acc[3] = {0, 0, 0};
    float of[3] = {(float)o[0], (float)o[1], (float)o[2]};
    for (int i = 0; i < RAD_SKY_SAMPLES; i++) {
        double u1 = scn_rng_double(rng), u2 = scn_rng_double(rng);
        double ct = sqrt(1.0 - u1), st = sqrt(u1), phi = 2.0 * BN_PI * u2;
        bn_vec3d w = bn_add3d(bn_add3d(bn_scale3d(t, st * cos(phi)), bn_scale3d(b, st * sin(phi))), bn_scale3d(n, ct));
        if (!(w.x * ng[0] + w.y * ng[1] + w.z * ng[2] > 0))
            continue;
        float wf[3] = {(float)w.x, (float)w.y, (float)w.z}, L[3];
        *rays += 1;
        if (scn_trace_occluded(s, of, wf, 0.0f, INFINITY))
            continue;
        scn_sky_radiance(s, wf, L);
        for (int c = 0; c < 3; c++)
            acc[c] += L[c] > 0 && isfinite(L[c]) ? L[c] : 0.0;
    }
    for (int c = 0; c < 3; c++)
        E[c] += BN_PI * acc[c] / RAD_SKY_SAMPLES;
}

/* ---- VPL indirect light ---- */

/* The clamped geometry term of VPLs j0 .. j0 + m - 1 at x (normal n), and
 * their unshadowed contributions c = (flux luminance / pi) g. Written as
 * (cos_x |d|) / max(d^2, FLT_MIN) x (cos_j |d|) / max(d^2, clamp^2) so no
 * step overflows or divides 0 by 0 (x = y_j gives 0). A plain loop over SoA
 * arrays, a whole block at a time (the arrays are padded to RAD_BLOCK with
 * zero-flux entries), so that even GCC's -O2 cost model vectorizes it. */
static void vpl_terms(const scn_radiance *r, size_t j0, const float x[3], const float n[3], float *restrict g,
                      float *restrict cj)
{
    const float *restrict px = r->px + j0, *restrict py = r->py + j0, *restrict pz = r->pz + j0;
    const float *restrict nx = r->nx + j0, *restrict ny = r->ny + j0, *restrict nz = r->nz + j0;
    const float *restrict fy = r->fy + j0;
    const float x0 = x[0], x1 = x[1], x2 = x[2], n0 = n[0], n1 = n[1], n2 = n[2], c2 = r->clamp2;
    for (size_t k = 0; k < RAD_BLOCK; k++) { /* a whole block: the arrays are padded */
        float dx = px[k] - x0, dy = py[k] - x1, dz = pz[k] - x2;
        float d2 = dx * dx + dy * dy + dz * dz;
        float a = n0 * dx + n1 * dy + n2 * dz;          /* |d| cos at x */
        float b = -(nx[k] * dx + ny[k] * dy + nz[k] * dz); /* |d| cos at y_j */
        a = a > 0.0f ? a : 0.0f;
        b = b > 0.0f ? b : 0.0f;
        float lo = d2 > FLT_MIN ? d2 : FLT_MIN, cl = d2 > c2 ? d2 : c2;
        float gk = (a / lo) * (b / cl);
        g[k] = gk;
        cj[k] = fy[k] * gk;
    }
}

/* Monotone bin of a positive float: its bits >> 21 (exponent and the top two
 * mantissa bits), i.e. each octave in four linear quarters [1, 1.25), ...
 * [1.75, 2) x 2^e: a bin's members are within a factor 1.25 of each other;
 * larger key = larger value. */
static unsigned c_key(float c)
{
    uint32_t u;
    memcpy(&u, &c, sizeof u);
    return (unsigned)(u >> 21) & (RAD_KEYS - 1);
}

static void vpl_indirect(const scn_radiance *r, const double xd[3], const double nd[3], const double o[3],
                         double eps, scn_rng *rng, double E[3], scn_radiance_stats *st, double *rays)
{
    if (r->n == 0)
        return;
    /* The roulette draws come from a stream of their own, seeded by one draw
     * of the caller's stream that every visibility mode makes: the probe rays
     * and light samples of a bake are then the same in every mode, and a
     * comparison of modes (burnish bench bake) measures visibility alone. */
    uint64_t rseed = ((uint64_t)scn_rng_u32(rng) << 32) | scn_rng_u32(rng);
    scn_rng roulette;
    scn_rng_seed(&roulette, rseed, 0x524f554c45545445ULL);
    float x[3] = {(float)xd[0], (float)xd[1], (float)xd[2]}, n[3] = {(float)nd[0], (float)nd[1], (float)nd[2]};
    float g[RAD_BLOCK], cj[RAD_BLOCK];
    double C = 0;
    double H[RAD_KEYS];
    int ward = r->vis == BN_VPL_WARD;
    if (ward)
        memset(H, 0, sizeof H);
    /* pass 1: C (and Ward's histogram) */
    for (size_t j0 = 0; j0 < r->n; j0 += RAD_BLOCK) {
        size_t m = r->n - j0 < RAD_BLOCK ? r->n - j0 : RAD_BLOCK;
        vpl_terms(r, j0, x, n, g, cj);
        for (size_t k = 0; k < m; k++)
            C += cj[k];
        if (ward)
            for (size_t k = 0; k < m; k++)
                if (cj[k] > 0)
                    H[c_key(cj[k])] += cj[k];
    }
    if (!(C > 0) || !isfinite(C))
        return;
    /* Ward 1991 wants the c_j in decreasing order and tests them until the
     * untested rest U = C - T is below tau T (T: the tested sum). A sort per
     * point is too slow for thousands of VPLs; instead the c_j fall into
     * quarter-octave bins (c_key: one histogram pass), the bins are scanned
     * from the largest down to the bin k* in which U < tau T becomes true,
     * every bin above k* is tested, and inside k* members are tested in set
     * order (the set is sorted by flux luminance) until U < tau T holds. The
     * only departure from the exact decreasing order is the order inside bin
     * k*, whose members are within a factor 1.25 of each other: the stopping
     * rule, and so the bound U < tau T, is Ward's, and the members tested
     * from bin k* are at most 1.25 x (plus one) those the exact order tests
     * there. (unit_bake_radiance: 1.002 x the exact count.) */
    unsigned kstar = 0;
    double T_above = 0;
    if (ward && r->tau > 0) {
        double T = 0;
        for (int key = RAD_KEYS - 1; key >= 0; key--) {
            if (H[key] > 0 && C - (T + H[key]) < r->tau * (T + H[key])) {
                kstar = (unsigned)key;
                break;
            }
            T += H[key];
        }
        T_above = T;
    }
    double tauC = r->tau * C;
    double acc[3] = {0, 0, 0}, rest[3] = {0, 0, 0}, tested = 0, passed = 0, traced = 0, skipped = 0;
    for (size_t j0 = 0; j0 < r->n; j0 += RAD_BLOCK) {
        size_t m = r->n - j0 < RAD_BLOCK ? r->n - j0 : RAD_BLOCK;
        vpl_terms(r, j0, x, n, g, cj);
        for (size_t k = 0; k < m; k++) {
            float c = cj[k];
            if (!(c > 0))
                continue;
            size_t j = j0 + k;
            double w = 1.0;
            if (r->vis == BN_VPL_WARD) {
                unsigned key = c_key(c);
                if (key < kstar || (key == kstar && r->tau > 0 && C - T_above < r->tau * T_above)) {
                    rest[0] += (double)r->fr[j] * g[k];
                    rest[1] += (double)r->fg[j] * g[k];
                    rest[2] += (double)r->fb[j] * g[k];
                    skipped++;
                    continue;
                }
                tested += c;
                if (key == kstar)
                    T_above += c; /* the tested sum so far (bins above k* and this bin's tested members) */
            } else if (r->vis == BN_VPL_ROULETTE) {
                double p = tauC > 0 ? c / tauC : 1.0;
                if (p < 1.0) {
                    if (!(scn_rng_double(&roulette) < p)) {
                        skipped++;
                        continue;
                    }
                    w = 1.0 / p;
                }
            }
            const float pj[3] = {r->px[j], r->py[j], r->pz[j]};
            double ej = eps_at(r, pj);
            double t[3] = {r->px[j] + r->nx[j] * ej, r->py[j] + r->ny[j] * ej, r->pz[j] + r->nz[j] * ej};
            traced++;
            if (!visible(r, o, eps, t, rays))
                continue;
            passed += c;
            acc[0] += w * r->fr[j] * g[k];
            acc[1] += w * r->fg[j] * g[k];
            acc[2] += w * r->fb[j] * g[k];
        }
    }
    if (r->vis == BN_VPL_WARD && tested > 0) {
        double ratio = passed / tested;
        ratio = ratio > 1 ? 1 : ratio;
        for (int q = 0; q < 3; q++)
            acc[q] += ratio * rest[q];
    }
    for (int q = 0; q < 3; q++)
        E[q] += acc[q];
    if (st) {
        st->shadow_traced += traced;
        st->shadow_skipped += skipped;
    }
}

/* ---- the evaluation ---- */

void scn_radiance_eval(const scn_radiance *r, const scn_surface *y, const float wo[3], scn_rng *rng, float out[3],
                        scn_radiance_stats *st)
{
    (void)wo; /* Lambertian: the same radiance in every direction */
    double L[3] = {0, 0, 0}, rays = 0;
    if (r && y) {
        for (int c = 0; c < 3; c++) /* NaN and negative -> 0, +inf -> FLT_MAX */
            L[c] = y->emission[c] > 0 ? (y->emission[c] < FLT_MAX ? y->emission[c] : FLT_MAX) : 0.0;
        double rho[3], ns[3], ng[3];
        for (int c = 0; c < 3; c++)
            rho[c] = y->albedo[c] > 0 && isfinite(y->albedo[c]) ? (y->albedo[c] < 1 ? y->albedo[c] : 1.0) : 0.0;
        int hn = unit3(y->ns, ns), hg = unit3(y->ng, ng);
        if (!hn && hg)
            memcpy(ns, ng, sizeof ns), hn = 1;
        if (!hg && hn)
            memcpy(ng, ns, sizeof ng), hg = 1;
        if (hn && hg && finite_coord3(y->p) && (rho[0] > 0 || rho[1] > 0 || rho[2] > 0)) {
            scn_rng local;
            if (!rng) {
                scn_rng_seed(&local, 0x5241444c4f43414cULL, 0);
                rng = &local;
            }
            double x[3] = {y->p[0], y->p[1], y->p[2]};
            double eps = eps_at(r, y->p);
            double o[3] = {x[0] + ng[0] * eps, x[1] + ng[1] * eps, x[2] + ng[2] * eps};
            double E[3] = {0, 0, 0};
            direct_punctual(r, x, ns, o, eps, E, &rays);
            direct_emissive(r, x, ns, o, eps, rng, E, &rays);
            direct_sky(r, ns, ng, o, rng, E, &rays);
            vpl_indirect(r, x, ns, o, eps, rng, E, st, &rays);
            for (int c = 0; c < 3; c++)
                L[c] += rho[c] / BN_PI * (E[c] > 0 && isfinite(E[c]) ? E[c] : 0.0);
        }
    }
    for (int c = 0; c < 3; c++) {
        double v = L[c];
        out[c] = v > 0 && isfinite(v) ? (float)(v < FLT_MAX ? v : FLT_MAX) : 0.0f;
    }
    if (st)
        st->rays += rays;
}
