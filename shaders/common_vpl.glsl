// common_vpl.glsl: shading with virtual point lights and priority visibility
// (Thesis IV), the GLSL twin of core/include/bn/bn_vpl.h (bn_vpl_X[f] <->
// vpl_X, bn_vpl_resultf <-> vpl_result, bn_vpl_material <-> vpl_material,
// bn_vpl_probe <-> vpl_probe): the contribution of one VPL, the sum over the
// set, and shadow tests only where a VPL matters (unshadowed, full, Ward 1991
// with a histogram, Russian roulette), visibility traced in the probe's
// distance impostor with reflect_impostor (common_reflect.glsl). The
// formulas, modes and guards are documented at the head of bn_vpl.h; this
// file follows core/src/bn_vpl.c expression by expression.
// Parity: tests/parity/test_parity_vpl.c. Normative:
// spec/BURNISH_metals/README.md#virtual-point-lights, #shading-a-metal,
// #virtualLights, #distance.
//
// The VPL set. The three accessors of #virtualLights (VEC3 float, tightly
// packed) are uploaded as they are into three std430 shader storage buffers
// of floats, bound at BN_VPL_POSITION_BINDING, BN_VPL_NORMAL_BINDING and
// BN_VPL_FLUX_BINDING (defaults 8, 9, 10; the runtime may define others).
// VPL j is element 3 j .. 3 j + 2. The loop runs over vpl_set.count (a
// uniform the caller passes), clamped to what the buffers hold
// (.length() / 3): no count is a literal here.
//
// Constants are the C values; the runtime injects them as defines
// (BN_VPL_WARD_BINS, BN_VPL_WARD_SHIFT, BN_VPL_VIS_EPS, BN_VPL_MIN_CLAMP), the
// defaults below are C's.
//
// NaN: C defines what a non-finite input gives (zeros, bn_vpl.h); the same
// tests are written here, but GLSL leaves NaN undefined (GLSL 4.50 section
// 4.7.1) and a driver that assumes no NaN may compile them away. GPUs flush
// denormals (4.1.4): a VPL is active from c_j >= FLT_MIN on both sides.

#ifndef COMMON_VPL_GLSL
#define COMMON_VPL_GLSL

#include "common_fresnel.glsl"
#include "common_brdf.glsl"
#include "common_reflect.glsl"
#include "common_shading.glsl"

#ifndef BN_VPL_WARD_BINS
#define BN_VPL_WARD_BINS 32
#endif
#ifndef BN_VPL_WARD_SHIFT
#define BN_VPL_WARD_SHIFT 22
#endif
#ifndef BN_VPL_VIS_EPS
#define BN_VPL_VIS_EPS 0.05
#endif
#ifndef BN_VPL_MIN_CLAMP
#define BN_VPL_MIN_CLAMP 1e-6
#endif
#ifndef BN_VPL_POSITION_BINDING
#define BN_VPL_POSITION_BINDING 8
#endif
#ifndef BN_VPL_NORMAL_BINDING
#define BN_VPL_NORMAL_BINDING 9
#endif
#ifndef BN_VPL_FLUX_BINDING
#define BN_VPL_FLUX_BINDING 10
#endif

const int VPL_WARD_BINS = BN_VPL_WARD_BINS;
const uint VPL_WARD_SHIFT = uint(BN_VPL_WARD_SHIFT);
const float VPL_VIS_EPS = float(BN_VPL_VIS_EPS);
const float VPL_MIN_CLAMP = float(BN_VPL_MIN_CLAMP);
const float VPL_FLT_MAX = 3.40282347e38; // C's FLT_MAX
const float VPL_FLT_MIN = 1.17549435e-38; // C's FLT_MIN
const float VPL_PI = 3.14159265358979323846;

// Modes (bn_vpl.h BN_VPL_*).
// The values of bn_vpl_mode (bn_vpl.h); DEFAULT (0) and OFF (1) never reach
// vpl_shade: like an unknown value they give UNSHADOWED.
const int VPL_UNSHADOWED = 2;
const int VPL_FULL = 3;
const int VPL_WARD = 4;
const int VPL_ROULETTE = 5;

// The metal lobe's Fresnel (bn_vpl.h BN_VPL_FRESNEL_*).
const int VPL_FRESNEL_CORE = 0;      // Schlick with F0 = base_color
const int VPL_FRESNEL_SCHLICK = 1;   // schlick(f0)
const int VPL_FRESNEL_LAZANYI = 2;   // lazanyi(f0, a = fa, alpha = fb)
const int VPL_FRESNEL_F82TINT = 3;   // f82tint(f0, tint = fa)
const int VPL_FRESNEL_RATIONAL = 4;  // rational(f0, t = fa, a = fb)
const int VPL_FRESNEL_CONDUCTOR = 5; // conductor(n = f0, k = fa)

// Lobes the VPLs light (bn_vpl.h BN_VPL_LOBES_*).
const int VPL_LOBES_ALL = 0;
const int VPL_LOBES_DIFFUSE = 1; // (1 - m) (1 - F_d) base / pi only (a dynamic metal: its probe has the rest)

struct vpl_material {
    vec3 base_color; // linear baseColor
    float metallic;  // m, clamped to [0, 1]
    float roughness; // perceptual; alpha = ggx_alpha(roughness)
    int fresnel;     // VPL_FRESNEL_*
    vec3 f0;
    vec3 fa;
    vec3 fb;
    int lobes;       // VPL_LOBES_*
};

struct vpl_set {
    int count;        // VPLs to read (clamped to the buffers' length / 3)
    float clamp_dist; // the geometry-term clamp (metres)
};

struct vpl_probe {
    vec3 o;      // reference point
    float far;   // the probe's far value
    int lin_min; // reflect_impostor counts (bn_vpl.h: 10, 30, 4 measured best)
    int lin_max;
    int secant_steps;
};

struct vpl_result {
    vec3 radiance;   // the estimate of sum_j c_j V_j
    vec3 unshadowed; // sum_j c_j
    float total;     // C (luminance)
    int contributing; // VPLs with c_j >= FLT_MIN (the active ones; "active" is reserved in GLSL)
    int tested;      // visibility tests made
    int skipped;     // active VPLs not tested
    int visible;     // tests that found the VPL visible
    int fetches;     // texture reads of the tests
    int cut;         // 1: a loop over the set ended before its end (llvmpipe's loop limit, see vpl_shade)
};

layout(std430, binding = BN_VPL_POSITION_BINDING) readonly buffer vpl_position_buffer { float vpl_position[]; };
layout(std430, binding = BN_VPL_NORMAL_BINDING) readonly buffer vpl_normal_buffer { float vpl_normal[]; };
layout(std430, binding = BN_VPL_FLUX_BINDING) readonly buffer vpl_flux_buffer { float vpl_flux[]; };

// ---- hash ----

// PCG hash (Jarzynski & Olano 2020, "Hash Functions for GPU Rendering", JCGT 9(3)).
uint vpl_pcg(uint v)
{
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}
// The hash of (seed, j): pcg(j + pcg(seed)).
uint vpl_hash(uint seed, uint j) { return vpl_pcg(j + vpl_pcg(seed)); }
// Uniform in [0, 1): the top 24 bits times 2^-24 (exact in float, as C).
float vpl_uniform(uint seed, uint j) { return float(vpl_hash(seed, j) >> 8u) * (1.0 / 16777216.0); }

// ---- BRDF ----

float vpl__sat01(float x) { return clamp(x, 0.0, 1.0); }
vec3 vpl__satmax3(vec3 v) { return clamp(v, vec3(0.0), vec3(VPL_FLT_MAX)); }
bool vpl__finite3(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

float vpl__fresnel_metal(vpl_material m, int c, float voh)
{
    float f0 = m.f0[c], fa = m.fa[c], fb = m.fb[c];
    if (m.fresnel == VPL_FRESNEL_SCHLICK)
        return fresnel_schlick(f0, voh);
    if (m.fresnel == VPL_FRESNEL_LAZANYI)
        return fresnel_lazanyi(f0, fa, fb, voh);
    if (m.fresnel == VPL_FRESNEL_F82TINT)
        return fresnel_f82tint(f0, fa, voh);
    if (m.fresnel == VPL_FRESNEL_RATIONAL)
        return fresnel_rational(f0, fa, fb, voh);
    if (m.fresnel == VPL_FRESNEL_CONDUCTOR)
        return fresnel_conductor(f0, fa, voh);
    return fresnel_schlick(vpl__sat01(m.base_color[c]), voh);
}

// f_r(x; l, v), not times n.l; n, v, l unit (bn_vpl_brdff): core glTF's
// mix (shading_brdf, common_shading.glsl) with the metal lobe's F_B(v.h).
vec3 vpl_brdf(vpl_material m, vec3 n, vec3 v, vec3 l)
{
    vec3 hv = v + l;
    float hl = sqrt(dot(hv, hv));
    vec3 h = hl > 0.0 ? hv * (1.0 / hl) : n; // v = -l: V below is 0
    float nov = dot(n, v), nol = dot(n, l), noh = dot(n, h), voh = dot(v, h);
    float alpha = ggx_alpha(m.roughness);
    vec3 base = vec3(vpl__sat01(m.base_color.x), vpl__sat01(m.base_color.y), vpl__sat01(m.base_color.z));
    if (m.lobes == VPL_LOBES_DIFFUSE) { // shading_brdf's diffuse term alone
        float fd = fresnel_schlick(SHADING_DIELECTRIC_F0, voh);
        float kd = (1.0 - fd) * (1.0 / SHADING_PI), im = 1.0 - vpl__sat01(m.metallic);
        return vec3(im * (kd * base.x), im * (kd * base.y), im * (kd * base.z));
    }
    vec3 fm = vec3(vpl__fresnel_metal(m, 0, voh), vpl__fresnel_metal(m, 1, voh), vpl__fresnel_metal(m, 2, voh));
    return shading_brdf(base, vpl__sat01(m.metallic), fm, alpha, nov, nol, noh, ggx_sin2(n, h), voh);
}

// ---- one VPL ----

// c_j = f_r Phi / pi max(0, n_j.w) max(0, -n.w) / max(|x - y|^2, clamp^2),
// w = (x - y) / |x - y|; 0 where x = y (bn_vpl_contribf).
vec3 vpl_contrib(vpl_material m, float clamp_dist, vec3 x, vec3 n, vec3 v, vec3 y, vec3 ny, vec3 phi)
{
    if (!vpl__finite3(x) || !vpl__finite3(n) || !vpl__finite3(v) || !vpl__finite3(y) || !vpl__finite3(ny) ||
        !vpl__finite3(phi))
        return vec3(0.0);
    vec3 s = x - y;
    float d2 = dot(s, s);
    if (!(d2 > 0.0 && d2 <= VPL_FLT_MAX)) // x = y (spec: 0), or too far apart to square
        return vec3(0.0);
    float d = sqrt(d2);
    vec3 w = s * (1.0 / d);
    float cy = dot(ny, w), cx = -dot(n, w);
    if (!(cy > 0.0 && cx > 0.0))
        return vec3(0.0);
    float cl = clamp_dist > VPL_MIN_CLAMP ? clamp_dist : VPL_MIN_CLAMP;
    float cl2 = cl * cl;
    float g = cy * cx / (d2 > cl2 ? d2 : cl2);
    vec3 f = vpl_brdf(m, n, v, -w);
    float k = g * (1.0 / VPL_PI);
    vec3 o;
    o.x = f.x * ((phi.x > 0.0 ? phi.x : 0.0) * k);
    o.y = f.y * ((phi.y > 0.0 ? phi.y : 0.0) * k);
    o.z = f.z * ((phi.z > 0.0 ? phi.z : 0.0) * k);
    return vpl__satmax3(o);
}

// ---- visibility ----

// True when the impostor shows no static surface strictly between x and y:
// the first crossing d of the ray x + t e (e = (y - x) / L) found by
// reflect_impostor shadows the VPL iff eps L < d < (1 - eps) L (bn_vpl_visiblef).
// fetches += the search's texture reads (the radiance read re-reads the
// distance map; its value is unused).
bool vpl_visible(samplerCube dist, vpl_probe probe, vec3 x, vec3 y, inout int fetches)
{
    vec3 s = y - x;
    float L = length(s);
    if (!(L > 0.0 && L <= VPL_FLT_MAX)) // x = y (no contribution), or non-finite
        return true;
    vec3 e = s * (1.0 / L);
    reflect_hit h = reflect_impostor(dist, dist, x, e, probe.o, probe.far, probe.lin_min, probe.lin_max,
                                     probe.secant_steps, 0);
    fetches += h.fetches;
    float d;
    if ((h.flags & REFLECT_FOUND) != 0)
        d = h.d;
    else if ((h.flags & REFLECT_AT_ORIGIN) != 0) // x at o: the classical distance is exact
        d = length(h.hit - x);
    else // no bracket, sky, bad input: nothing between
        return true;
    return !(d > VPL_VIS_EPS * L && d < (1.0 - VPL_VIS_EPS) * L);
}

// ---- the sum ----

// Shade x (normal n, view v; normalized here) with every VPL of the SSBOs,
// mode VPL_*, threshold tau, roulette seed `seed` (bn_vpl_shadef).
vpl_result vpl_shade(vpl_set set, samplerCube dist, vpl_probe probe, vpl_material m, vec3 x, vec3 n, vec3 v,
                     int mode, float tau, uint seed)
{
    vpl_result r = vpl_result(vec3(0.0), vec3(0.0), 0.0, 0, 0, 0, 0, 0, 0);
    int count = set.count;
    count = min(count, vpl_position.length() / 3);
    count = min(count, vpl_normal.length() / 3);
    count = min(count, vpl_flux.length() / 3);
    count = max(count, 0);
    if (!vpl__finite3(x) || !vpl__finite3(n) || !vpl__finite3(v))
        return r;
    float nl = length(n), vl = length(v);
    if (!(nl > 0.0 && nl <= VPL_FLT_MAX && vl > 0.0 && vl <= VPL_FLT_MAX))
        return r;
    n = n * (1.0 / nl);
    v = v * (1.0 / vl);
    tau = tau > 0.0 ? (tau < VPL_FLT_MAX ? tau : VPL_FLT_MAX) : 0.0;
    if (mode < VPL_UNSHADOWED || mode > VPL_ROULETTE)
        mode = VPL_UNSHADOWED;
    int passes = (mode == VPL_WARD || mode == VPL_ROULETTE) ? 2 : 1;

    float H[VPL_WARD_BINS];
    for (int b = 0; b < VPL_WARD_BINS; b++)
        H[b] = 0.0;
    uint top = 0u;
    bool have_top = false;
    int kstar = VPL_WARD_BINS - 1;
    float C = 0.0, T = 0.0, tauC = 0.0, tested_sum = 0.0, passed_sum = 0.0;
    vec3 acc = vec3(0.0), rest = vec3(0.0), unsh = vec3(0.0);
    for (int pass = 0; pass < passes; pass++) {
        if (pass == 1 && mode == VPL_WARD && tau > 0.0) {
            // k*: the first bin, from the top, where Ward's rule can hold
            float Tb = 0.0;
            for (int b = 0; b < VPL_WARD_BINS; b++) {
                float sb = Tb + H[b];
                if (H[b] > 0.0 && C - sb < tau * sb) {
                    kstar = b;
                    break;
                }
                Tb = sb;
            }
            T = Tb;
        }
        if (pass == 1 && mode == VPL_ROULETTE)
            tauC = tau * C;
        // j outlives the loop: llvmpipe ends every loop of an invocation once
        // their iterations together reach 65535 (gallivm's
        // LP_MAX_TGSI_LOOP_ITERATIONS, a guard against endless loops; a GPU
        // has none), which 4096 VPLs with impostor searches exceed; such a
        // sum is silently short, so it is flagged (r.cut) for the stats
        int j = 0;
        for (; j < count; j++) {
            int q = j * 3;
            vec3 y = vec3(vpl_position[q], vpl_position[q + 1], vpl_position[q + 2]);
            vec3 ny = vec3(vpl_normal[q], vpl_normal[q + 1], vpl_normal[q + 2]);
            vec3 phi = vec3(vpl_flux[q], vpl_flux[q + 1], vpl_flux[q + 2]);
            vec3 c3 = vpl_contrib(m, set.clamp_dist, x, n, v, y, ny, phi);
            float c = shading_luminance(c3);
            if (!(c >= VPL_FLT_MIN))
                continue;
            float wgt = 1.0;
            if (pass == 0) {
                C += c;
                unsh += c3;
                r.contributing++;
                if (mode == VPL_WARD) {
                    // bn_vpl.c ward_push, inline (no array copy through a
                    // parameter): a larger key slides the histogram, the
                    // bins that fall off its end join the catch-all
                    uint k = floatBitsToUint(c) >> VPL_WARD_SHIFT;
                    if (!have_top) {
                        top = k;
                        have_top = true;
                    } else if (k > top) {
                        uint du = k - top;
                        int s = du < uint(VPL_WARD_BINS) ? int(du) : VPL_WARD_BINS;
                        int first = VPL_WARD_BINS - 1 - s > 0 ? VPL_WARD_BINS - 1 - s : 0;
                        float tail = 0.0;
                        for (int i = first; i < VPL_WARD_BINS; i++)
                            tail += H[i];
                        for (int i = VPL_WARD_BINS - 2; i >= 0; i--)
                            H[i] = i >= s ? H[i - s] : 0.0;
                        H[VPL_WARD_BINS - 1] = tail;
                        top = k;
                    }
                    uint db = top - k;
                    int b = db < uint(VPL_WARD_BINS - 1) ? int(db) : VPL_WARD_BINS - 1;
                    H[b] += c;
                }
                if (mode != VPL_FULL) {
                    if (mode == VPL_UNSHADOWED)
                        r.skipped++;
                    continue;
                }
            } else if (mode == VPL_WARD) {
                uint db = top - (floatBitsToUint(c) >> VPL_WARD_SHIFT);
                int b = db < uint(VPL_WARD_BINS - 1) ? int(db) : VPL_WARD_BINS - 1;
                if (b > kstar || (b == kstar && tau > 0.0 && C - T < tau * T)) {
                    rest += c3;
                    r.skipped++;
                    continue;
                }
                tested_sum += c;
                if (b == kstar)
                    T += c;
            } else { // roulette
                float p = tauC > 0.0 ? c / tauC : 1.0;
                if (p < 1.0) {
                    if (!(vpl_uniform(seed, uint(j)) < p)) {
                        r.skipped++;
                        continue;
                    }
                    wgt = tauC / c;
                }
            }
            r.tested++;
            bool vj = vpl_visible(dist, probe, x, y, r.fetches);
            if (vj) {
                r.visible++;
                passed_sum += c;
                acc += c3 * wgt;
            }
        }
        if (j < count)
            r.cut = 1;
    }
    if (mode == VPL_UNSHADOWED)
        acc = unsh;
    if (mode == VPL_WARD && tested_sum > 0.0) {
        float ratio = passed_sum / tested_sum;
        ratio = ratio < 1.0 ? ratio : 1.0;
        acc += rest * ratio;
    }
    r.radiance = vpl__satmax3(acc);
    r.unshadowed = vpl__satmax3(unsh);
    r.total = clamp(C, 0.0, VPL_FLT_MAX);
    return r;
}

#endif
