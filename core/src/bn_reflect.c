/* bn_reflect.c: localized reflections from a probe: the cube sampler, classical
 * lookup, box projection and the distance-impostor search. The algorithms,
 * their formulas and guards are documented in bn_reflect.h; this file follows
 * that text step by step, and shaders/common_reflect.glsl follows this file
 * expression by expression (same order of operations, so that the two agree
 * to rounding).
 */
#include "bn/bn_reflect.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

#include "bn/bn_cubemap.h"

/* >>sampler */

/* Channels of a texel: 1 (distance) or 3 (R, G, B). */
static void texel_read(const bn_cube_level *L, int nch, int f, int i, int j, float *out)
{
    size_t s = (size_t)L->size, idx = ((size_t)f * s + (size_t)j) * s + (size_t)i;
    if (nch == 1) {
        out[0] = L->distance ? L->distance[idx] : 0.0f;
    } else {
        for (int c = 0; c < 3; c++)
            out[c] = L->rgb ? L->rgb[idx * 3 + (size_t)c] : 0.0f;
    }
}

/* Texel (i, j) of face f, where i and j may lie one texel beyond the face:
 * beyond one edge, the adjacent face's texel holding the direction of the
 * virtual texel centre; beyond two (a cube corner), the mean of the three
 * texels meeting there (GL seamless filtering; see bn_reflect.h). */
static void texel_seamless(const bn_cube_level *L, int nch, int f, int i, int j, float *out)
{
    int n = L->size;
    int in_i = i >= 0 && i < n, in_j = j >= 0 && j < n;
    if (in_i && in_j) {
        texel_read(L, nch, f, i, j, out);
        return;
    }
    if (!in_i && !in_j) {
        int ci = i < 0 ? 0 : n - 1, cj = j < 0 ? 0 : n - 1;
        float a[3], b[3], c[3];
        texel_read(L, nch, f, ci, cj, a);
        texel_seamless(L, nch, f, i, cj, b);
        texel_seamless(L, nch, f, ci, j, c);
        for (int k = 0; k < nch; k++)
            out[k] = (a[k] + b[k] + c[k]) * (1.0f / 3.0f);
        return;
    }
    /* The virtual centre lies a half texel beyond the edge; its direction is
     * well inside a texel of the neighbour (unit_reflect checks the mapping),
     * so the double addressing is exact here. */
    double s = ((double)i + 0.5) / (double)n, t = ((double)j + 0.5) / (double)n;
    int ni, nj;
    bn_cube_face nf = bn_cube_texel_from_dir(bn_cube_dir_from_face_st((bn_cube_face)f, s, t), n, &ni, &nj);
    texel_read(L, nch, (int)nf, ni, nj, out);
}

static int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

static void sample(const bn_reflect_sampler *smp, int nch, bn_vec3f dir, float *out)
{
    for (int k = 0; k < nch; k++)
        out[k] = 0.0f;
    if (!smp || !smp->level || smp->level->size < 1)
        return;
    const bn_cube_level *L = smp->level;
    int n = L->size;
    float s, t;
    int f = (int)bn_cube_face_st_from_dirf(dir, &s, &t);
    float fn = (float)n;
    if (smp->filter != BN_REFLECT_BILINEAR) {
        int i = clampi((int)floorf(s * fn), 0, n - 1), j = clampi((int)floorf(t * fn), 0, n - 1);
        texel_read(L, nch, f, i, j, out);
        return;
    }
    float u = s * fn - 0.5f, v = t * fn - 0.5f;
    float fu = floorf(u), fv = floorf(v);
    float wa = u - fu, wb = v - fv;
    int i0 = (int)fu, j0 = (int)fv;
    float t00[3], t10[3], t01[3], t11[3];
    texel_seamless(L, nch, f, i0, j0, t00);
    texel_seamless(L, nch, f, i0 + 1, j0, t10);
    texel_seamless(L, nch, f, i0, j0 + 1, t01);
    texel_seamless(L, nch, f, i0 + 1, j0 + 1, t11);
    for (int k = 0; k < nch; k++) {
        float r0 = t00[k] + wa * (t10[k] - t00[k]);
        float r1 = t01[k] + wa * (t11[k] - t01[k]);
        out[k] = r0 + wb * (r1 - r0);
    }
}

float bn_reflect_sample_distf(const bn_reflect_sampler *smp, bn_vec3f dir)
{
    float d;
    sample(smp, 1, dir, &d);
    return d;
}

bn_vec3f bn_reflect_sample_rgbf(const bn_reflect_sampler *smp, bn_vec3f dir)
{
    float c[3];
    sample(smp, 3, dir, c);
    return bn_v3f(c[0], c[1], c[2]);
}

/* >>classical */

bn_vec3f bn_reflect_classicalf(const bn_reflect_sampler *radiance, bn_vec3f R)
{
    return bn_reflect_sample_rgbf(radiance, R);
}

/* >>box projection */

#define BN__BOX_DIR(V3, S, SMAX, SQRT, MK)                                                     \
    {                                                                                      \
        int fl = 0;                                                                        \
        S dd = -1, lr = SQRT(R.x * R.x + R.y * R.y + R.z * R.z);                           \
        V3 res = MK(0, 0, 0);                                                              \
        if (!(lr > 0 && lr <= SMAX)) { /* zero, overflowing or NaN R */                    \
            fl = BN_REFLECT_BAD_INPUT | BN_REFLECT_FALLBACK;                               \
        } else {                                                                           \
            V3 e = MK(R.x / lr, R.y / lr, R.z / lr);                                       \
            res = e;                                                                       \
            int inside = x.x >= bmin.x && x.y >= bmin.y && x.z >= bmin.z && x.x <= bmax.x && \
                         x.y <= bmax.y && x.z <= bmax.z;                                   \
            if (!inside) {                                                                 \
                fl = BN_REFLECT_OUTSIDE | BN_REFLECT_FALLBACK;                             \
            } else {                                                                       \
                /* the nearest exit plane; an axis with e_i == 0 never limits the ray */  \
                S tmin = SMAX;                                                             \
                if (e.x != 0) { S ti = ((e.x > 0 ? bmax.x : bmin.x) - x.x) / e.x; tmin = ti < tmin ? ti : tmin; } \
                if (e.y != 0) { S ti = ((e.y > 0 ? bmax.y : bmin.y) - x.y) / e.y; tmin = ti < tmin ? ti : tmin; } \
                if (e.z != 0) { S ti = ((e.z > 0 ? bmax.z : bmin.z) - x.z) / e.z; tmin = ti < tmin ? ti : tmin; } \
                tmin = tmin > 0 ? tmin : 0; /* x on the boundary, heading out */          \
                V3 h = MK(x.x - o.x + e.x * tmin, x.y - o.y + e.y * tmin, x.z - o.z + e.z * tmin); \
                int ok = tmin < SMAX && (h.x != 0 || h.y != 0 || h.z != 0) &&               \
                         isfinite(h.x) && isfinite(h.y) && isfinite(h.z);                  \
                if (ok) {                                                                  \
                    res = h;                                                               \
                    dd = tmin;                                                             \
                } else { /* an infinite box, or H at o */                                 \
                    fl = BN_REFLECT_FALLBACK;                                              \
                }                                                                          \
            }                                                                              \
        }                                                                                  \
        if (flags)                                                                         \
            *flags = fl;                                                                   \
        if (d)                                                                             \
            *d = dd;                                                                       \
        return res;                                                                        \
    }

bn_vec3f bn_reflect_box_dirf(bn_vec3f x, bn_vec3f R, bn_vec3f o, bn_vec3f bmin, bn_vec3f bmax, int *flags, float *d)
BN__BOX_DIR(bn_vec3f, float, FLT_MAX, sqrtf, bn_v3f)

bn_vec3d bn_reflect_box_dir(bn_vec3d x, bn_vec3d R, bn_vec3d o, bn_vec3d bmin, bn_vec3d bmax, int *flags, double *d)
BN__BOX_DIR(bn_vec3d, double, DBL_MAX, sqrt, bn_v3d)

#undef BN__BOX_DIR

bn_reflect_hitf bn_reflect_boxf(const bn_reflect_sampler *radiance, bn_vec3f x, bn_vec3f R, bn_vec3f o, bn_vec3f bmin,
                                bn_vec3f bmax)
{
    bn_reflect_hitf h = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, -1.0f, 0, 0, 0};
    float d = -1.0f;
    h.dir = bn_reflect_box_dirf(x, R, o, bmin, bmax, &h.flags, &d);
    h.d = d;
    /* the hit: H = o + dir; a fallback has no point, x stands for it */
    h.hit = (h.flags & BN_REFLECT_FALLBACK) ? x : bn_add3f(o, h.dir);
    if (!bn_finite3f(h.hit))
        h.hit = bn_v3f(0, 0, 0);
    if (h.flags & BN_REFLECT_BAD_INPUT) /* no direction to read */
        return h;
    h.radiance = bn_reflect_sample_rgbf(radiance, h.dir);
    h.fetches = 1;
    return h;
}

/* >>impostor search */

/* The classical fallback: direction R, hit o + R D_R (D_R clamped to
 * [0, far]; read here unless the search already did). */
static bn_reflect_hitf fallback(bn_reflect_hitf h, const bn_reflect_sampler *dist, const bn_reflect_sampler *radiance,
                                bn_vec3f e, bn_vec3f o, float far, int have_dr, float dr)
{
    if (!have_dr) {
        dr = bn_reflect_sample_distf(dist, e);
        h.fetches++;
    }
    float drc = dr > 0.0f ? (dr < far ? dr : far) : 0.0f;
    h.hit = bn_madd3f(o, e, drc);
    h.dir = e;
    h.d = -1.0f;
    h.radiance = bn_reflect_sample_rgbf(radiance, e);
    h.fetches++;
    h.flags |= BN_REFLECT_FALLBACK;
    return h;
}

bn_reflect_hitf bn_reflect_impostorf(const bn_reflect_sampler *dist, const bn_reflect_sampler *radiance, bn_vec3f x,
                                     bn_vec3f R, bn_vec3f o, float far, int lin_min, int lin_max, int secant_steps,
                                     int options)
{
    bn_reflect_hitf h = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, -1.0f, 0, 0, 0};
    float lr = bn_len3f(R);
    bn_vec3f l = bn_sub3f(x, o);
    float a = bn_len3f(l);
    /* bad input: zeros, no fetch */
    if (!bn_finite3f(x) || !bn_finite3f(o) || !(lr > 0.0f && lr <= FLT_MAX) || !(far > 0.0f && far <= FLT_MAX) ||
        !(a <= FLT_MAX)) {
        h.flags = BN_REFLECT_BAD_INPUT | BN_REFLECT_FALLBACK;
        return h;
    }
    bn_vec3f e = bn_scale3f(R, 1.0f / lr);
    lin_min = clampi(lin_min, 1, BN_REFLECT_MAX_LIN);
    lin_max = clampi(lin_max, 0, BN_REFLECT_MAX_LIN);
    secant_steps = clampi(secant_steps, 0, BN_REFLECT_MAX_SECANT);

    /* x at o: the classical lookup is exact there */
    if (!(a > (float)BN_REFLECT_ORIGIN_EPS * (bn_len3f(x) + bn_len3f(o)))) {
        h.flags = BN_REFLECT_AT_ORIGIN;
        return fallback(h, dist, radiance, e, o, far, 0, 0.0f);
    }

    /* 1. linear search in t, d = a t / (1 - t) */
    float sde = bn_dot3f(l, e) / a;
    int n = (int)((1.0f - sde) * 0.5f * (float)lin_max);
    n = clampi(n, lin_min, BN_REFLECT_MAX_LIN);
    const float t0 = (float)BN_REFLECT_T0;
    float dt = (1.0f - t0) / (float)n;
    int under = 0, found = 0, sky = 0;
    float tl = 0.0f, dl = 0.0f, ql = 0.0f, dp = 0.0f, qp = 0.0f;
    for (int k = 0; k < n; k++) {
        float t = t0 + (float)k * dt;
        float d = a * t / (1.0f - t);
        bn_vec3f p = bn_madd3f(l, e, d);
        float ra = bn_reflect_sample_distf(dist, p);
        h.fetches++;
        h.steps++;
        if (!(ra > 0.0f)) { /* empty texel: restart the bracket */
            under = 0;
            continue;
        }
        float lp = bn_len3f(p);
        if (ra >= far && lp >= far) { /* behind a sky texel and beyond far: the ray escaped */
            sky = 1;
            break;
        }
        float q = lp / ra;
        if (q < 1.0f) {
            under = 1;
            tl = t, dl = d, ql = q;
            continue;
        }
        if (under) {
            dp = d, qp = q;
            found = 1;
            break;
        }
        /* an overshoot with no undershoot before it: x is hidden from o */
    }

    /* 3. close a final undershoot at t = 1 with the classical distance */
    int end = 0, have_dr = 0;
    float dr = 0.0f, hl = 0.0f, hp = 0.0f;
    if (!found && !sky && under && !(options & BN_REFLECT_OPT_2007)) {
        dr = bn_reflect_sample_distf(dist, e);
        h.fetches++;
        have_dr = 1;
        if (dr > 0.0f && dr < far) {
            end = 1;
            hl = (1.0f - tl) * (ql - 1.0f);
            hp = a / dr;
        } else if (dr >= far) {
            sky = 1;
        }
    }
    if (!found && !end) {
        h.flags = BN_REFLECT_NO_BRACKET | (sky ? BN_REFLECT_SKY : 0);
        return fallback(h, dist, radiance, e, o, far, have_dr, dr);
    }

    /* 2. secant steps; the bracket's upper end is t = 1 while in_t */
    int in_t = end, at_end = end;
    float dest = dp;
    for (int i = 0; i < secant_steps; i++) {
        float dnew, tnew = 0.0f;
        if (in_t) {
            float den = hp - hl;
            if (!(den > 0.0f)) {
                h.flags |= BN_REFLECT_GUARDED;
                break;
            }
            float w = bn_clampf(-hl / den, 0.0f, 1.0f);
            tnew = tl + (1.0f - tl) * w;
            if (!(tnew < 1.0f)) { /* the estimate is the end itself */
                h.flags |= BN_REFLECT_GUARDED;
                break;
            }
            dnew = a * tnew / (1.0f - tnew);
        } else {
            float den = qp - ql;
            if (!(den > 0.0f)) {
                h.flags |= BN_REFLECT_GUARDED;
                break;
            }
            float w = bn_clampf((1.0f - ql) / den, 0.0f, 1.0f);
            dnew = dl + (dp - dl) * w;
        }
        dest = dnew;
        at_end = 0;
        if (i == secant_steps - 1)
            break;
        bn_vec3f p = bn_madd3f(l, e, dnew);
        float ra = bn_reflect_sample_distf(dist, p);
        h.fetches++;
        if (!(ra > 0.0f)) {
            h.flags |= BN_REFLECT_GUARDED;
            break;
        }
        float q = bn_len3f(p) / ra;
        if (fabsf(q - 1.0f) <= (float)BN_REFLECT_SECANT_EPS)
            break; /* converged: d_new is on the surface */
        if (q < 1.0f) {
            dl = dnew, ql = q;
            if (in_t) {
                tl = tnew;
                hl = (1.0f - tnew) * (q - 1.0f);
            }
        } else {
            dp = dnew, qp = q;
            in_t = 0;
        }
    }
    if (at_end) { /* an end bracket with no secant estimate: the end is direction R */
        h.flags |= BN_REFLECT_END;
        return fallback(h, dist, radiance, e, o, far, have_dr, dr);
    }

    /* 4. the hit and its radiance */
    bn_vec3f p = bn_madd3f(l, e, dest);
    h.hit = bn_madd3f(x, e, dest);
    h.dir = p;
    h.d = dest;
    h.radiance = bn_reflect_sample_rgbf(radiance, p);
    h.fetches++;
    h.flags |= BN_REFLECT_FOUND | (end ? BN_REFLECT_END : 0);
    return h;
}
