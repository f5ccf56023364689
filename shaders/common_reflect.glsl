// common_reflect.glsl: localized reflections from a probe (Thesis II), the
// GLSL twin of core/include/bn/bn_reflect.h (bn_reflect_X[f] <-> reflect_X,
// bn_reflect_hitf <-> reflect_hit): classical environment mapping, box
// projection (Lagarde & Zanuttini 2012) and the distance-impostor search
// (Szirmay-Kalos et al. 2005; Umenhoffer et al. 2007, GPU Gems 3 ch. 17).
// The algorithm, its formulas and every guard are documented at the head of
// bn_reflect.h; this file follows core/src/bn_reflect.c expression by
// expression. Parity: tests/parity/test_parity_reflect.c (shaders/README.md).
// Normative data: spec/BURNISH_metals/README.md#probe-images, #distance,
// #influence-box.
//
// Textures, as the baker lays them out (bn_exr.h): face f of a level uploads
// as-is to GL_TEXTURE_CUBE_MAP_POSITIVE_X + f. The distance map is a
// samplerCube whose .r is the distance from the probe position o (GL_R32F);
// the radiance map's .rgb is the radiance. The filter is the texture's state,
// not a parameter: GL_NEAREST is C's BN_REFLECT_NEAREST, GL_LINEAR with
// GL_TEXTURE_CUBE_MAP_SEAMLESS enabled is BN_REFLECT_BILINEAR. Every read is
// textureLod(map, dir, 0.0): level 0 of what is bound (set
// GL_TEXTURE_BASE_LEVEL to read another level of a chain).
//
// Counts are parameters, so that the caller binds them from uniforms:
// lin_min, lin_max (linear steps; 2007: 10, 30), secant_steps (2007: 1).
// The caps and thresholds are the C constants; the runtime may inject the C
// values as defines (BN_REFLECT_*), the defaults below are C's.
//
// NaN: C defines what a non-finite input gives (BAD_INPUT, zeros); GLSL
// leaves NaN undefined (GLSL 4.50 section 4.7.1), so the same tests are
// written here, and a driver that assumes no NaN may compile them away.

#ifndef COMMON_REFLECT_GLSL
#define COMMON_REFLECT_GLSL

#ifndef BN_REFLECT_T0
#define BN_REFLECT_T0 0.01
#endif
#ifndef BN_REFLECT_MAX_LIN
#define BN_REFLECT_MAX_LIN 1024
#endif
#ifndef BN_REFLECT_MAX_SECANT
#define BN_REFLECT_MAX_SECANT 64
#endif
#ifndef BN_REFLECT_ORIGIN_EPS
#define BN_REFLECT_ORIGIN_EPS 1e-6
#endif
#ifndef BN_REFLECT_SECANT_EPS
#define BN_REFLECT_SECANT_EPS 1e-5
#endif

const float REFLECT_T0 = float(BN_REFLECT_T0);
const int REFLECT_MAX_LIN = BN_REFLECT_MAX_LIN;
const int REFLECT_MAX_SECANT = BN_REFLECT_MAX_SECANT;
const float REFLECT_ORIGIN_EPS = float(BN_REFLECT_ORIGIN_EPS);
const float REFLECT_SECANT_EPS = float(BN_REFLECT_SECANT_EPS);
const float REFLECT_FLT_MAX = 3.40282347e38; // C's FLT_MAX

// Result flags (bn_reflect.h BN_REFLECT_*).
const int REFLECT_FOUND = 1;
const int REFLECT_FALLBACK = 2;
const int REFLECT_AT_ORIGIN = 4;
const int REFLECT_NO_BRACKET = 8;
const int REFLECT_SKY = 16;
const int REFLECT_BAD_INPUT = 32;
const int REFLECT_END = 64;
const int REFLECT_GUARDED = 128;
const int REFLECT_OUTSIDE = 256;

// Options of reflect_impostor (BN_REFLECT_OPT_*).
const int REFLECT_OPT_2007 = 1; // no end bracket: the GPU Gems 3 search

struct reflect_hit {
    vec3 hit;      // world-space hit point (fallback: o + R D_R)
    vec3 dir;      // cube-map lookup direction: hit - o, or R
    vec3 radiance; // radiance read in dir
    float d;       // ray parameter of hit along unit R, or -1 (fallback)
    int flags;     // REFLECT_*
    int fetches;   // texture reads (distance and radiance)
    int steps;     // linear-search samples read
};

// ---- the sampler ----

float reflect_sample_dist(samplerCube smp, vec3 dir) { return textureLod(smp, dir, 0.0).r; }
vec3 reflect_sample_rgb(samplerCube smp, vec3 dir) { return textureLod(smp, dir, 0.0).rgb; }

bool reflect__finite3(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

// ---- (a) classical environment mapping ----

vec3 reflect_classical(samplerCube radiance, vec3 R) { return reflect_sample_rgb(radiance, R); }

// ---- (b) box projection ----

// The lookup direction H - o; flags REFLECT_OUTSIDE | REFLECT_FALLBACK when
// it returned R instead; d the ray parameter of H along unit R, or -1.
vec3 reflect_box_dir(vec3 x, vec3 R, vec3 o, vec3 bmin, vec3 bmax, out int flags, out float d)
{
    int fl = 0;
    float dd = -1.0, lr = sqrt(R.x * R.x + R.y * R.y + R.z * R.z);
    vec3 res = vec3(0.0);
    if (!(lr > 0.0 && lr <= REFLECT_FLT_MAX)) {
        fl = REFLECT_BAD_INPUT | REFLECT_FALLBACK;
    } else {
        vec3 e = vec3(R.x / lr, R.y / lr, R.z / lr);
        res = e;
        bool inside = x.x >= bmin.x && x.y >= bmin.y && x.z >= bmin.z && x.x <= bmax.x && x.y <= bmax.y &&
                      x.z <= bmax.z;
        if (!inside) {
            fl = REFLECT_OUTSIDE | REFLECT_FALLBACK;
        } else {
            // the nearest exit plane; an axis with e_i == 0 never limits the ray
            float tmin = REFLECT_FLT_MAX;
            if (e.x != 0.0) { float ti = ((e.x > 0.0 ? bmax.x : bmin.x) - x.x) / e.x; tmin = ti < tmin ? ti : tmin; }
            if (e.y != 0.0) { float ti = ((e.y > 0.0 ? bmax.y : bmin.y) - x.y) / e.y; tmin = ti < tmin ? ti : tmin; }
            if (e.z != 0.0) { float ti = ((e.z > 0.0 ? bmax.z : bmin.z) - x.z) / e.z; tmin = ti < tmin ? ti : tmin; }
            tmin = tmin > 0.0 ? tmin : 0.0; // x on the boundary, heading out
            vec3 h = vec3(x.x - o.x + e.x * tmin, x.y - o.y + e.y * tmin, x.z - o.z + e.z * tmin);
            bool ok = tmin < REFLECT_FLT_MAX && (h.x != 0.0 || h.y != 0.0 || h.z != 0.0) && reflect__finite3(h);
            if (ok) {
                res = h;
                dd = tmin;
            } else { // an infinite box, or H at o
                fl = REFLECT_FALLBACK;
            }
        }
    }
    flags = fl;
    d = dd;
    return res;
}

// Box projection and the radiance read there (one fetch); a fallback's hit is x;
// a bad R reads nothing (radiance 0).
reflect_hit reflect_box(samplerCube radiance, vec3 x, vec3 R, vec3 o, vec3 bmin, vec3 bmax)
{
    reflect_hit h = reflect_hit(vec3(0.0), vec3(0.0), vec3(0.0), -1.0, 0, 0, 0);
    float d;
    h.dir = reflect_box_dir(x, R, o, bmin, bmax, h.flags, d);
    h.d = d;
    h.hit = (h.flags & REFLECT_FALLBACK) != 0 ? x : o + h.dir;
    if (!reflect__finite3(h.hit))
        h.hit = vec3(0.0);
    if ((h.flags & REFLECT_BAD_INPUT) != 0) // no direction to read
        return h;
    h.radiance = reflect_sample_rgb(radiance, h.dir);
    h.fetches = 1;
    return h;
}

// ---- (c) the distance-impostor search ----

// The classical fallback: direction R, hit o + R D_R (D_R clamped to [0, far]).
reflect_hit reflect__fallback(reflect_hit h, samplerCube dist, samplerCube radiance, vec3 e, vec3 o, float far,
                              bool have_dr, float dr)
{
    if (!have_dr) {
        dr = reflect_sample_dist(dist, e);
        h.fetches++;
    }
    float drc = dr > 0.0 ? (dr < far ? dr : far) : 0.0;
    h.hit = o + e * drc;
    h.dir = e;
    h.d = -1.0;
    h.radiance = reflect_sample_rgb(radiance, e);
    h.fetches++;
    h.flags |= REFLECT_FALLBACK;
    return h;
}

// Linear search + secant refinement of the ray x + R d in the distance map
// (bn_reflect_impostorf). x, R, o world space; far the probe's far value.
reflect_hit reflect_impostor(samplerCube dist, samplerCube radiance, vec3 x, vec3 R, vec3 o, float far, int lin_min,
                             int lin_max, int secant_steps, int options)
{
    reflect_hit h = reflect_hit(vec3(0.0), vec3(0.0), vec3(0.0), -1.0, 0, 0, 0);
    float lr = length(R);
    vec3 l = x - o;
    float a = length(l);
    if (!reflect__finite3(x) || !reflect__finite3(o) || !(lr > 0.0 && lr <= REFLECT_FLT_MAX) ||
        !(far > 0.0 && far <= REFLECT_FLT_MAX) || !(a <= REFLECT_FLT_MAX)) {
        h.flags = REFLECT_BAD_INPUT | REFLECT_FALLBACK;
        return h;
    }
    vec3 e = R * (1.0 / lr);
    lin_min = clamp(lin_min, 1, REFLECT_MAX_LIN);
    lin_max = clamp(lin_max, 0, REFLECT_MAX_LIN);
    secant_steps = clamp(secant_steps, 0, REFLECT_MAX_SECANT);

    // x at o: the classical lookup is exact there
    if (!(a > REFLECT_ORIGIN_EPS * (length(x) + length(o)))) {
        h.flags = REFLECT_AT_ORIGIN;
        return reflect__fallback(h, dist, radiance, e, o, far, false, 0.0);
    }

    // 1. linear search in t, d = a t / (1 - t)
    float sde = dot(l, e) / a;
    int n = int((1.0 - sde) * 0.5 * float(lin_max));
    n = clamp(n, lin_min, REFLECT_MAX_LIN);
    float dt = (1.0 - REFLECT_T0) / float(n);
    bool under = false, found = false, sky = false;
    float tl = 0.0, dl = 0.0, ql = 0.0, dp = 0.0, qp = 0.0;
    for (int k = 0; k < n; k++) {
        float t = REFLECT_T0 + float(k) * dt;
        float d = a * t / (1.0 - t);
        vec3 p = l + e * d;
        float ra = reflect_sample_dist(dist, p);
        h.fetches++;
        h.steps++;
        if (!(ra > 0.0)) { // empty texel: restart the bracket
            under = false;
            continue;
        }
        float lp = length(p);
        if (ra >= far && lp >= far) { // behind a sky texel and beyond far: the ray escaped
            sky = true;
            break;
        }
        float q = lp / ra;
        if (q < 1.0) {
            under = true;
            tl = t;
            dl = d;
            ql = q;
            continue;
        }
        if (under) {
            dp = d;
            qp = q;
            found = true;
            break;
        }
        // an overshoot with no undershoot before it: x is hidden from o
    }

    // 3. close a final undershoot at t = 1 with the classical distance
    bool end = false, have_dr = false;
    float dr = 0.0, hl = 0.0, hp = 0.0;
    if (!found && !sky && under && (options & REFLECT_OPT_2007) == 0) {
        dr = reflect_sample_dist(dist, e);
        h.fetches++;
        have_dr = true;
        if (dr > 0.0 && dr < far) {
            end = true;
            hl = (1.0 - tl) * (ql - 1.0);
            hp = a / dr;
        } else if (dr >= far) {
            sky = true;
        }
    }
    if (!found && !end) {
        h.flags = REFLECT_NO_BRACKET | (sky ? REFLECT_SKY : 0);
        return reflect__fallback(h, dist, radiance, e, o, far, have_dr, dr);
    }

    // 2. secant steps; the bracket's upper end is t = 1 while in_t
    bool in_t = end, at_end = end;
    float dest = dp;
    for (int i = 0; i < secant_steps; i++) {
        float dnew, tnew = 0.0;
        if (in_t) {
            float den = hp - hl;
            if (!(den > 0.0)) {
                h.flags |= REFLECT_GUARDED;
                break;
            }
            float w = clamp(-hl / den, 0.0, 1.0);
            tnew = tl + (1.0 - tl) * w;
            if (!(tnew < 1.0)) { // the estimate is the end itself
                h.flags |= REFLECT_GUARDED;
                break;
            }
            dnew = a * tnew / (1.0 - tnew);
        } else {
            float den = qp - ql;
            if (!(den > 0.0)) {
                h.flags |= REFLECT_GUARDED;
                break;
            }
            float w = clamp((1.0 - ql) / den, 0.0, 1.0);
            dnew = dl + (dp - dl) * w;
        }
        dest = dnew;
        at_end = false;
        if (i == secant_steps - 1)
            break;
        vec3 p = l + e * dnew;
        float ra = reflect_sample_dist(dist, p);
        h.fetches++;
        if (!(ra > 0.0)) {
            h.flags |= REFLECT_GUARDED;
            break;
        }
        float q = length(p) / ra;
        if (abs(q - 1.0) <= REFLECT_SECANT_EPS)
            break; // converged: d_new is on the surface
        if (q < 1.0) {
            dl = dnew;
            ql = q;
            if (in_t) {
                tl = tnew;
                hl = (1.0 - tnew) * (q - 1.0);
            }
        } else {
            dp = dnew;
            qp = q;
            in_t = false;
        }
    }
    if (at_end) { // an end bracket with no secant estimate: the end is direction R
        h.flags |= REFLECT_END;
        return reflect__fallback(h, dist, radiance, e, o, far, have_dr, dr);
    }

    // 4. the hit and its radiance
    vec3 p = l + e * dest;
    h.hit = x + e * dest;
    h.dir = p;
    h.d = dest;
    h.radiance = reflect_sample_rgb(radiance, p);
    h.fetches++;
    h.flags |= REFLECT_FOUND | (end ? REFLECT_END : 0);
    return h;
}

#endif
