/* bn_vpl.c: VPL shading with priority visibility (Thesis IV). The formulas,
 * modes and guards are documented at the head of bn_vpl.h; this file follows
 * that text step by step, and shaders/common_vpl.glsl follows this file
 * expression by expression (same order of operations, so that the two agree
 * to rounding and take the same decisions but where a value lies within
 * rounding of a threshold).
 */
#include "bn/bn_vpl.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "bn/bn_brdf.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_shading.h"

/* core glTF's dielectric F0 (ior 1.5) exactly, for the double reference
 * (the float forms use bn_shading.h's BN_SHADING_DIELECTRIC_F0) */
#define VPL_DIELECTRIC_F0 0.04

static float comp3f(bn_vec3f v, int c) { return c == 0 ? v.x : (c == 1 ? v.y : v.z); }

/* [0, 1]; NaN -> 0 (comparisons, as bn_fresnel.h) */
static float sat01f(float x)
{
    x = x > 0.0f ? x : 0.0f;
    return x < 1.0f ? x : 1.0f;
}
/* [0, FLT_MAX]; NaN -> 0, +inf -> FLT_MAX */
static float satmaxf(float x)
{
    x = x > 0.0f ? x : 0.0f;
    return x < FLT_MAX ? x : FLT_MAX;
}
static bn_vec3f satmax3f(bn_vec3f v) { return bn_v3f(satmaxf(v.x), satmaxf(v.y), satmaxf(v.z)); }

/* >>brdf */

static float fresnel_metalf(const bn_vpl_material *m, int c, float voh)
{
    float f0 = comp3f(m->f0, c), fa = comp3f(m->fa, c), fb = comp3f(m->fb, c);
    switch (m->fresnel) {
    case BN_VPL_FRESNEL_SCHLICK: return bn_fresnel_schlick_f(f0, voh);
    case BN_VPL_FRESNEL_LAZANYI: return bn_fresnel_lazanyi_f(f0, fa, fb, voh);
    case BN_VPL_FRESNEL_F82TINT: return bn_fresnel_f82tint_f(f0, fa, voh);
    case BN_VPL_FRESNEL_RATIONAL: return bn_fresnel_rational_f(f0, fa, fb, voh);
    case BN_VPL_FRESNEL_CONDUCTOR: return bn_fresnel_conductor_f(f0, fa, voh);
    default: return bn_fresnel_schlick_f(sat01f(comp3f(m->base_color, c)), voh);
    }
}

static double fresnel_metal(const bn_vpl_material *m, int c, double voh)
{
    double f0 = comp3f(m->f0, c), fa = comp3f(m->fa, c), fb = comp3f(m->fb, c);
    switch (m->fresnel) {
    case BN_VPL_FRESNEL_SCHLICK: return bn_fresnel_schlick_d(f0, voh);
    case BN_VPL_FRESNEL_LAZANYI: return bn_fresnel_lazanyi_d(f0, fa, fb, voh);
    case BN_VPL_FRESNEL_F82TINT: return bn_fresnel_f82tint_d(f0, fa, voh);
    case BN_VPL_FRESNEL_RATIONAL: return bn_fresnel_rational_d(f0, fa, fb, voh);
    case BN_VPL_FRESNEL_CONDUCTOR: return bn_fresnel_conductor_d(f0, fa, voh);
    default: return bn_fresnel_schlick_d(sat01f(comp3f(m->base_color, c)), voh);
    }
}

bn_vec3f bn_vpl_brdff(const bn_vpl_material *m, bn_vec3f n, bn_vec3f v, bn_vec3f l)
{
    bn_vec3f hv = bn_add3f(v, l);
    float hl = sqrtf(bn_dot3f(hv, hv));
    bn_vec3f h = hl > 0.0f ? bn_scale3f(hv, 1.0f / hl) : n; /* v = -l: V below is 0 */
    float nov = bn_dot3f(n, v), nol = bn_dot3f(n, l), noh = bn_dot3f(n, h), voh = bn_dot3f(v, h);
    float alpha = bn_ggx_alphaf(m->roughness);
    bn_vec3f base = bn_v3f(sat01f(m->base_color.x), sat01f(m->base_color.y), sat01f(m->base_color.z));
    if (m->lobes == BN_VPL_LOBES_DIFFUSE) { /* bn_shading_brdff's diffuse term alone */
        float fd = bn_fresnel_schlick_f(BN_SHADING_DIELECTRIC_F0, voh);
        float kd = (1.0f - fd) * (1.0f / BN_PIf), im = 1.0f - sat01f(m->metallic);
        return bn_v3f(im * (kd * base.x), im * (kd * base.y), im * (kd * base.z));
    }
    bn_vec3f fm = bn_v3f(fresnel_metalf(m, 0, voh), fresnel_metalf(m, 1, voh), fresnel_metalf(m, 2, voh));
    /* core glTF's mix, the one definition of bn_shading.h */
    return bn_shading_brdff(base, sat01f(m->metallic), fm, alpha, nov, nol, noh, bn_ggx_sin2f(n, h), voh);
}

bn_vec3d bn_vpl_brdf(const bn_vpl_material *m, bn_vec3d n, bn_vec3d v, bn_vec3d l)
{
    bn_vec3d hv = bn_add3d(v, l);
    double hl = sqrt(bn_dot3d(hv, hv));
    bn_vec3d h = hl > 0.0 ? bn_scale3d(hv, 1.0 / hl) : n;
    double nov = bn_dot3d(n, v), nol = bn_dot3d(n, l), noh = bn_dot3d(n, h), voh = bn_dot3d(v, h);
    double alpha = bn_ggx_alpha(m->roughness);
    double dv = bn_ggx_d(noh, alpha) * bn_ggx_v(nov, nol, alpha);
    double fd = bn_fresnel_schlick_d(VPL_DIELECTRIC_F0, voh);
    double kd = (1.0 - fd) / BN_PI;
    double mm = sat01f(m->metallic), im = 1.0 - mm;
    double o[3];
    for (int c = 0; c < 3; c++)
        o[c] = m->lobes == BN_VPL_LOBES_DIFFUSE
                   ? im * (kd * sat01f(comp3f(m->base_color, c)))
                   : im * (kd * sat01f(comp3f(m->base_color, c)) + fd * dv) + mm * (fresnel_metal(m, c, voh) * dv);
    return bn_v3d(o[0], o[1], o[2]);
}

/* >>one VPL */

bn_vec3f bn_vpl_contribf(const bn_vpl_material *m, float clamp_dist, bn_vec3f x, bn_vec3f n, bn_vec3f v, bn_vec3f y,
                         bn_vec3f ny, bn_vec3f phi)
{
    bn_vec3f zero = bn_v3f(0.0f, 0.0f, 0.0f);
    if (!m || !bn_finite3f(x) || !bn_finite3f(n) || !bn_finite3f(v) || !bn_finite3f(y) || !bn_finite3f(ny) ||
        !bn_finite3f(phi))
        return zero;
    bn_vec3f s = bn_sub3f(x, y);
    float d2 = bn_dot3f(s, s);
    if (!(d2 > 0.0f && d2 <= FLT_MAX)) /* x = y (spec: 0), or too far apart to square */
        return zero;
    float d = sqrtf(d2);
    bn_vec3f w = bn_scale3f(s, 1.0f / d);
    float cy = bn_dot3f(ny, w), cx = -bn_dot3f(n, w);
    if (!(cy > 0.0f && cx > 0.0f))
        return zero;
    float cl = clamp_dist > (float)BN_VPL_MIN_CLAMP ? clamp_dist : (float)BN_VPL_MIN_CLAMP;
    float cl2 = cl * cl;
    float g = cy * cx / (d2 > cl2 ? d2 : cl2);
    bn_vec3f f = bn_vpl_brdff(m, n, v, bn_neg3f(w));
    float k = g * (1.0f / BN_PIf);
    bn_vec3f o;
    o.x = f.x * ((phi.x > 0.0f ? phi.x : 0.0f) * k);
    o.y = f.y * ((phi.y > 0.0f ? phi.y : 0.0f) * k);
    o.z = f.z * ((phi.z > 0.0f ? phi.z : 0.0f) * k);
    return satmax3f(o);
}

bn_vec3d bn_vpl_contrib(const bn_vpl_material *m, double clamp_dist, bn_vec3d x, bn_vec3d n, bn_vec3d v, bn_vec3d y,
                        bn_vec3d ny, bn_vec3d phi)
{
    bn_vec3d zero = bn_v3d(0.0, 0.0, 0.0);
    if (!m || !bn_finite3d(x) || !bn_finite3d(n) || !bn_finite3d(v) || !bn_finite3d(y) || !bn_finite3d(ny) ||
        !bn_finite3d(phi))
        return zero;
    bn_vec3d s = bn_sub3d(x, y);
    double d2 = bn_dot3d(s, s);
    if (!(d2 > 0.0 && d2 <= DBL_MAX))
        return zero;
    double d = sqrt(d2);
    bn_vec3d w = bn_scale3d(s, 1.0 / d);
    double cy = bn_dot3d(ny, w), cx = -bn_dot3d(n, w);
    if (!(cy > 0.0 && cx > 0.0))
        return zero;
    double cl = clamp_dist > BN_VPL_MIN_CLAMP ? clamp_dist : BN_VPL_MIN_CLAMP;
    double g = cy * cx / fmax(d2, cl * cl);
    bn_vec3d f = bn_vpl_brdf(m, n, v, bn_neg3d(w));
    double k = g / BN_PI;
    return bn_v3d(f.x * fmax(phi.x, 0.0) * k, f.y * fmax(phi.y, 0.0) * k, f.z * fmax(phi.z, 0.0) * k);
}

/* >>visibility */

int bn_vpl_visiblef(const bn_reflect_sampler *dist, const bn_vpl_probe *probe, bn_vec3f x, bn_vec3f y, int *fetches)
{
    if (!probe)
        return 1;
    bn_vec3f s = bn_sub3f(y, x);
    float L = bn_len3f(s);
    if (!(L > 0.0f && L <= FLT_MAX)) /* x = y (no contribution), or non-finite */
        return 1;
    bn_vec3f e = bn_scale3f(s, 1.0f / L);
    /* no radiance sampler: the search's final read returns 0 (GLSL reads the
     * distance map again, and a compiler drops the unused value) */
    bn_reflect_hitf h = bn_reflect_impostorf(dist, NULL, x, e, probe->o, probe->far, probe->lin_min, probe->lin_max,
                                             probe->secant_steps, 0);
    if (fetches)
        *fetches += h.fetches;
    float d;
    if ((h.flags & BN_REFLECT_FOUND) != 0)
        d = h.d;
    else if ((h.flags & BN_REFLECT_AT_ORIGIN) != 0) /* x at o: the classical distance is exact */
        d = bn_len3f(bn_sub3f(h.hit, x));
    else /* no bracket, sky, bad input: nothing between */
        return 1;
    float eps = (float)BN_VPL_VIS_EPS;
    return !(d > eps * L && d < (1.0f - eps) * L);
}

/* >>the sum */

typedef struct impostor_vis {
    const bn_reflect_sampler *dist;
    const bn_vpl_probe *probe;
} impostor_vis;

static int impostor_visible(void *user, int j, bn_vec3f x, bn_vec3f y, int *fetches)
{
    (void)j;
    const impostor_vis *iv = user;
    return bn_vpl_visiblef(iv->dist, iv->probe, x, y, fetches);
}

bn_vpl_resultf bn_vpl_shadef(const bn_vpl_set *set, const bn_reflect_sampler *dist, const bn_vpl_probe *probe,
                             const bn_vpl_material *m, bn_vec3f x, bn_vec3f n, bn_vec3f v, int mode, float tau,
                             uint32_t seed)
{
    impostor_vis iv = {dist, probe};
    return bn_vpl_shade_customf(set, impostor_visible, &iv, NULL, m, x, n, v, mode, tau, seed);
}

static uint32_t ward_key(float c, int shift)
{
    uint32_t u;
    memcpy(&u, &c, sizeof u);
    return u >> shift;
}

/* Add c (key k) to the histogram H of `bins` bins relative to the running
 * top key; a larger key slides the histogram (bn_vpl.h). */
static void ward_push(float *H, int bins, uint32_t *top, int *have_top, uint32_t k, float c)
{
    if (!*have_top) {
        *top = k;
        *have_top = 1;
    } else if (k > *top) {
        uint32_t du = k - *top;
        int s = du < (uint32_t)bins ? (int)du : bins;
        int first = bins - 1 - s > 0 ? bins - 1 - s : 0;
        float tail = 0.0f;
        for (int i = first; i < bins; i++)
            tail += H[i];
        for (int i = bins - 2; i >= 0; i--)
            H[i] = i >= s ? H[i - s] : 0.0f;
        H[bins - 1] = tail;
        *top = k;
    }
    uint32_t db = *top - k;
    int b = db < (uint32_t)(bins - 1) ? (int)db : bins - 1;
    H[b] += c;
}

bn_vpl_resultf bn_vpl_shade_customf(const bn_vpl_set *set, bn_vpl_visibility_fn vis, void *user,
                                    const bn_vpl_options *opt, const bn_vpl_material *m, bn_vec3f x, bn_vec3f n,
                                    bn_vec3f v, int mode, float tau, uint32_t seed)
{
    bn_vpl_resultf r;
    memset(&r, 0, sizeof r);
    int bins = BN_VPL_WARD_BINS, shift = BN_VPL_WARD_SHIFT;
    if (opt && opt->ward_bins > 0)
        bins = opt->ward_bins < 2 ? 2 : (opt->ward_bins > BN_VPL_MAX_BINS ? BN_VPL_MAX_BINS : opt->ward_bins);
    if (opt && opt->ward_shift > 0)
        shift = opt->ward_shift > 30 ? 30 : opt->ward_shift;
    if (!set || !m)
        return r;
    int count = set->count;
    if (!set->position || !set->normal || !set->flux || count < 0)
        count = 0;
    if (!bn_finite3f(x) || !bn_finite3f(n) || !bn_finite3f(v))
        return r;
    float nl = bn_len3f(n), vl = bn_len3f(v);
    if (!(nl > 0.0f && nl <= FLT_MAX && vl > 0.0f && vl <= FLT_MAX))
        return r;
    n = bn_scale3f(n, 1.0f / nl);
    v = bn_scale3f(v, 1.0f / vl);
    tau = tau > 0.0f ? (tau < FLT_MAX ? tau : FLT_MAX) : 0.0f;
    if (mode < BN_VPL_UNSHADOWED || mode > BN_VPL_ROULETTE) /* DEFAULT, OFF, unknown */
        mode = BN_VPL_UNSHADOWED;
    int passes = (mode == BN_VPL_WARD || mode == BN_VPL_ROULETTE) ? 2 : 1;

    float H[BN_VPL_MAX_BINS];
    for (int b = 0; b < bins; b++)
        H[b] = 0.0f;
    uint32_t top = 0;
    int have_top = 0, kstar = bins - 1;
    float C = 0.0f, T = 0.0f, tauC = 0.0f, tested_sum = 0.0f, passed_sum = 0.0f;
    bn_vec3f acc = bn_v3f(0, 0, 0), rest = bn_v3f(0, 0, 0), unsh = bn_v3f(0, 0, 0);
    for (int pass = 0; pass < passes; pass++) {
        if (pass == 1 && mode == BN_VPL_WARD && tau > 0.0f) {
            /* k*: the first bin, from the top, where Ward's rule can hold */
            float Tb = 0.0f;
            for (int b = 0; b < bins; b++) {
                float sb = Tb + H[b];
                if (H[b] > 0.0f && C - sb < tau * sb) {
                    kstar = b;
                    break;
                }
                Tb = sb;
            }
            T = Tb;
        }
        if (pass == 1 && mode == BN_VPL_ROULETTE)
            tauC = tau * C;
        for (int j = 0; j < count; j++) {
            size_t q = (size_t)j * 3;
            bn_vec3f y = bn_v3f(set->position[q], set->position[q + 1], set->position[q + 2]);
            bn_vec3f ny = bn_v3f(set->normal[q], set->normal[q + 1], set->normal[q + 2]);
            bn_vec3f phi = bn_v3f(set->flux[q], set->flux[q + 1], set->flux[q + 2]);
            bn_vec3f c3 = bn_vpl_contribf(m, set->clamp_dist, x, n, v, y, ny, phi);
            float c = bn_luminancef(c3);
            if (!(c >= FLT_MIN))
                continue;
            float wgt = 1.0f;
            if (pass == 0) {
                C += c;
                unsh = bn_add3f(unsh, c3);
                r.contributing++;
                if (mode == BN_VPL_WARD)
                    ward_push(H, bins, &top, &have_top, ward_key(c, shift), c);
                if (mode != BN_VPL_FULL) {
                    if (mode == BN_VPL_UNSHADOWED)
                        r.skipped++;
                    continue;
                }
            } else if (mode == BN_VPL_WARD) {
                uint32_t db = top - ward_key(c, shift);
                int b = db < (uint32_t)(bins - 1) ? (int)db : bins - 1;
                if (b > kstar || (b == kstar && tau > 0.0f && C - T < tau * T)) {
                    rest = bn_add3f(rest, c3);
                    r.skipped++;
                    continue;
                }
                tested_sum += c;
                if (b == kstar)
                    T += c;
            } else { /* roulette */
                float p = tauC > 0.0f ? c / tauC : 1.0f;
                if (p < 1.0f) {
                    if (!(bn_vpl_uniformf(seed, (uint32_t)j) < p)) {
                        r.skipped++;
                        continue;
                    }
                    wgt = tauC / c;
                }
            }
            r.tested++;
            int vj = vis ? vis(user, j, x, y, &r.fetches) : 1;
            if (vj) {
                r.visible++;
                passed_sum += c;
                acc = bn_madd3f(acc, c3, wgt);
            }
        }
    }
    if (mode == BN_VPL_UNSHADOWED)
        acc = unsh;
    if (mode == BN_VPL_WARD && tested_sum > 0.0f) {
        float ratio = passed_sum / tested_sum;
        ratio = ratio < 1.0f ? ratio : 1.0f;
        acc = bn_madd3f(acc, rest, ratio);
    }
    r.radiance = satmax3f(acc);
    r.unshadowed = satmax3f(unsh);
    r.total = satmaxf(C);
    return r;
}

static const char *const mode_names[BN_VPL_MODE_COUNT] = {"default", "off", "unshadowed", "full", "ward", "roulette"};

const char *bn_vpl_mode_name(bn_vpl_mode m)
{
    return (int)m >= 0 && m < BN_VPL_MODE_COUNT ? mode_names[m] : "?";
}

int bn_vpl_mode_from_name(const char *s)
{
    for (int i = 1; s && i < BN_VPL_MODE_COUNT; i++) /* "default" is not a name to ask for */
        if (strcmp(s, mode_names[i]) == 0)
            return i;
    return -1;
}
