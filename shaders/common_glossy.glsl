// common_glossy.glsl: glossy reflection of a probe's environment (Thesis
// III), the GLSL twin of core/include/bn/bn_glossy.h (bn_glossy_Xf <->
// glossy_X, bn_glossy_resultf <-> glossy_result, bn_fresnel_model <->
// glossy_fresnel_model): (1) the texels of one downsampled level of the
// radiance chain as area lights at their stored distance ("clusters", with
// the far-field, disc and AUTO localizations of the solid angle), the level
// from the roughness; (2) the GGX-prefiltered specular chain under the split
// sum, times the project's own E_F (DFG) table of the material's Fresnel.
// The method, its formulas and every guard are documented at the head of
// bn_glossy.h; this file follows core/src/bn_glossy.c expression by
// expression (same order of operations and of the sums).
// Parity: tests/parity/test_parity_glossy.c (table in shaders/README.md).
// Normative: spec/BURNISH_metals/README.md#probe-images,
// #cube-faces-and-texel-addressing, #distance, #the-radiance-chain,
// #the-specular-chain, #fresnel-models, #shading-a-metal.
//
// Textures:
//   - clusters read one level of the radiance chain texel by texel: the
//     chain's cube textures seen as 2D arrays (a texture view of the cube:
//     layer f = face f as the baker lays it out, texel (i, j) of face f at
//     texelFetch(ivec3(i, j, f), lod)); radiance .rgb, distance .r;
//   - the specular chain is a samplerCube (trilinear, seamless) read at
//     integer levels (textureLod at level i is that level's bilinear value,
//     as C's BN_REFLECT_BILINEAR) and mixed here, as C mixes;
//   - the chain's roughness values, a material's Fresnel LUT: sampler1D read
//     with texelFetch (the float bits of C's arrays);
//   - the E_F table (RGB32F) and Karis' scale/bias table (RG32F): n x n
//     sampler2D, texel (m, r) the entry at mu = (m + 0.5) / n, roughness =
//     (r + 0.5) / n, read with texelFetch and lerped here as C lerps.
// A level without a distance channel (C's NULL distance) has no GLSL form:
// the runtime's probes always carry one (spec rule 31).
//
// Constants are the C values; the runtime injects them as defines
// (BN_GLOSSY_DISC_K, BN_GLOSSY_MIN_NOV, BN_GLOSSY_SURFACE_EPS,
// BN_GLOSSY_LEVEL_C), the defaults below are C's.
//
// NaN: C defines what a non-finite input gives (BAD_INPUT, zeros); the same
// tests are written here, but GLSL leaves NaN undefined (GLSL 4.50 section
// 4.7.1) and a driver that assumes no NaN may compile them away.

#ifndef COMMON_GLOSSY_GLSL
#define COMMON_GLOSSY_GLSL

#include "common_brdf.glsl"
#include "common_cubemap.glsl"
#include "common_fresnel.glsl"
#include "common_shading.glsl"

#ifndef BN_GLOSSY_DISC_K
#define BN_GLOSSY_DISC_K 8.0
#endif
#ifndef BN_GLOSSY_MIN_NOV
#define BN_GLOSSY_MIN_NOV 1e-4
#endif
#ifndef BN_GLOSSY_SURFACE_EPS
#define BN_GLOSSY_SURFACE_EPS 1e-6
#endif
#ifndef BN_GLOSSY_LEVEL_C
#define BN_GLOSSY_LEVEL_C 2.44
#endif

const float GLOSSY_DISC_K = float(BN_GLOSSY_DISC_K);
const float GLOSSY_MIN_NOV = float(BN_GLOSSY_MIN_NOV);
const float GLOSSY_SURFACE_EPS = float(BN_GLOSSY_SURFACE_EPS);
const float GLOSSY_LEVEL_C = float(BN_GLOSSY_LEVEL_C);
const int GLOSSY_MIN_FACE = 2;  // bn_glossy.h BN_GLOSSY_MIN_FACE
const int GLOSSY_MAX_FACE = 16; // BN_GLOSSY_MAX_FACE
const float GLOSSY_FLT_MAX = 3.40282347e38; // C's FLT_MAX
const float GLOSSY_PI = 3.14159265358979323846;
const float GLOSSY_TWO_PI = 2.0 * GLOSSY_PI;

// Localization modes (bn_glossy_mode).
const int GLOSSY_AUTO = 0;
const int GLOSSY_FAR_FIELD = 1;
const int GLOSSY_DISC = 2;
const int GLOSSY_UNLOCALIZED = 3;

// Result flags (BN_GLOSSY_*).
const int GLOSSY_MIRROR = 1;
const int GLOSSY_BAD_INPUT = 2;
const int GLOSSY_GUARDED = 4;

// Fresnel kinds (bn_fresnel_fit.h bn_fresnel_kind).
const int GLOSSY_FRESNEL_SCHLICK = 1;
const int GLOSSY_FRESNEL_F82TINT = 2;
const int GLOSSY_FRESNEL_LAZANYI = 3;
const int GLOSSY_FRESNEL_RATIONAL = 4;
const int GLOSSY_FRESNEL_LUT = 5;
const int GLOSSY_FRESNEL_CONDUCTOR = 6;

// bn_fresnel_model: the parameters per channel; the LUT's nodes are the
// sampler1D passed next to it (one RGB texel per node).
struct glossy_fresnel_model {
    int kind;   // GLOSSY_FRESNEL_*; anything else gives 1
    vec3 f0;    // every kind but conductor
    vec3 a;     // lazanyi a, rational a
    vec3 alpha; // lazanyi alpha
    vec3 tint;  // f82tint
    vec3 t;     // rational t
    vec3 n;     // conductor
    vec3 k;
    int lut_size;
};

struct glossy_result {
    vec3 radiance; // reflected radiance toward v
    int flags;     // GLOSSY_*
    int lit;       // texels summed (in front of the surface)
    int disc;      // of those, localized with the disc form
    int distant;   // of those, directions at infinity (sky)
    int skipped;   // texels dropped by a guard
};

bool glossy__finite3(vec3 a) { return !any(isnan(a)) && !any(isinf(a)); }
// bn_clampf: x < lo ? lo : (x > hi ? hi : x)
float glossy__clamp(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
// bn_norm3f: the zero vector stays zero
vec3 glossy__norm(vec3 a)
{
    float l = sqrt(dot(a, a));
    return l > 0.0 ? a * (1.0 / l) : a;
}

// ---- helpers ----

float glossy__area_element(float u, float v) { return atan(u * v, sqrt(u * u + v * v + 1.0)); }

// Exact solid angle of texel (i, j) of an n x n face (bn_glossy_texel_solid_anglef).
float glossy_texel_solid_angle(int i, int j, int n)
{
    float inv = 2.0 / float(n);
    float u0 = -1.0 + inv * float(i), u1 = u0 + inv;
    float v0 = -1.0 + inv * float(j), v1 = v0 + inv;
    return glossy__area_element(u1, v1) - glossy__area_element(u0, v1) - glossy__area_element(u1, v0) +
           glossy__area_element(u0, v0);
}

// Centre direction of texel (i, j) of face f, normalized (bn_glossy_texel_dirf).
vec3 glossy_texel_dir(int face, int i, int j, int n)
{
    float s = (float(i) + 0.5) / float(n), t = (float(j) + 0.5) / float(n);
    return glossy__norm(cube_dir_from_face_st(face, s, t));
}

// The localized solid angle (bn_glossy_solid_anglef); disc = 1 where the disc
// form was used.
float glossy_solid_angle(float dw, float d, float rs, float cos_o, int mode, out int disc)
{
    disc = 0;
    if (mode == GLOSSY_UNLOCALIZED)
        return dw;
    float q = d / rs, q2 = q * q;
    q2 = q2 < GLOSSY_FLT_MAX ? q2 : GLOSSY_FLT_MAX; // r* -> 0: every form at its limit
    if (mode == GLOSSY_FAR_FIELD) {
        float w = dw * q2;
        return w < GLOSSY_TWO_PI ? w : GLOSSY_TWO_PI;
    }
    float c = cos_o > 0.0 ? cos_o : 0.0;
    c = c < 1.0 ? c : 1.0;
    // T = tan^2(phi) of the disc with 2 pi (1 - cos phi) = dw, without cancellation
    float e = GLOSSY_TWO_PI - dw;
    float T = dw * (2.0 * GLOSSY_TWO_PI - dw) / (e * e);
    float y = T * q2 * c;
    y = y < 1e30 ? y : 1e30; // beyond, the disc form is 2 pi in float
    const float k2 = GLOSSY_DISC_K * GLOSSY_DISC_K;
    if (mode == GLOSSY_DISC || y * k2 > 1.0) {
        disc = 1;
        float s = sqrt(1.0 + y);
        return GLOSSY_TWO_PI * (y / (s * (s + 1.0)));
    }
    return dw * q2 * c;
}

float glossy__fresnel1(glossy_fresnel_model m, int c, float mu)
{
    if (m.kind == GLOSSY_FRESNEL_SCHLICK)
        return fresnel_schlick(m.f0[c], mu);
    if (m.kind == GLOSSY_FRESNEL_F82TINT)
        return fresnel_f82tint(m.f0[c], m.tint[c], mu);
    if (m.kind == GLOSSY_FRESNEL_LAZANYI)
        return fresnel_lazanyi(m.f0[c], m.a[c], m.alpha[c], mu);
    if (m.kind == GLOSSY_FRESNEL_RATIONAL)
        return fresnel_rational(m.f0[c], m.t[c], m.a[c], mu);
    if (m.kind == GLOSSY_FRESNEL_CONDUCTOR)
        return fresnel_conductor(m.n[c], m.k[c], mu);
    return 1.0;
}

// The material's Fresnel per channel at mu (bn_glossy_fresnelf through
// bn_fresnel_model_eval_f; an unknown kind gives 1).
vec3 glossy_fresnel(glossy_fresnel_model m, sampler1D lut, float mu)
{
    if (m.kind == GLOSSY_FRESNEL_LUT)
        return fresnel_lut(lut, m.lut_size, mu);
    return vec3(glossy__fresnel1(m, 0, mu), glossy__fresnel1(m, 1, mu), glossy__fresnel1(m, 2, mu));
}

// ---- (1) clusters ----

// The face size of the cluster level for a roughness: the smallest power of
// two M in [2, 16] with M >= BN_GLOSSY_LEVEL_C / alpha (bn_glossy_cluster_facef).
int glossy_cluster_face(float roughness)
{
    float x = GLOSSY_LEVEL_C / ggx_alpha(roughness);
    int M = GLOSSY_MIN_FACE;
    while (float(M) < x && M < GLOSSY_MAX_FACE)
        M *= 2;
    return M;
}

// The level with faces of `face` texels in a chain of level-0 face `size`
// and `levels` levels (bn_glossy_cluster_lod).
int glossy_cluster_lod(int size, int levels, int face)
{
    int lod = 0;
    while ((size >> (lod + 1)) >= face && face > 0)
        lod++;
    int hi = levels - 1;
    lod = lod < hi ? lod : hi;
    return lod > 0 ? lod : 0;
}

// The cluster sum at x over level `lod` of the radiance chain (radiance and
// distance as 2D arrays of the cube's faces); far the probe's far value;
// mode GLOSSY_AUTO, FAR_FIELD, DISC or UNLOCALIZED (bn_glossy_clustersf).
glossy_result glossy_clusters(sampler2DArray radiance, sampler2DArray distance, int lod, float far, vec3 o, vec3 x,
                              vec3 n, vec3 v, float roughness, glossy_fresnel_model fresnel, sampler1D lut, int mode)
{
    glossy_result r = glossy_result(vec3(0.0), 0, 0, 0, 0, 0);
    float ln = sqrt(dot(n, n)), lv = sqrt(dot(v, v));
    int M = textureSize(radiance, lod).x;
    if (M < 1 || !glossy__finite3(o) || !glossy__finite3(x) || !(ln > 0.0 && ln <= GLOSSY_FLT_MAX) ||
        !(lv > 0.0 && lv <= GLOSSY_FLT_MAX) || !(far > 0.0 && far <= GLOSSY_FLT_MAX) || isnan(roughness)) {
        r.flags = GLOSSY_BAD_INPUT;
        return r;
    }
    n = n * (1.0 / ln);
    v = v * (1.0 / lv);
    float rough = glossy__clamp(roughness, 0.0, 1.0);
    if (!(rough * rough > GGX_MIN_ALPHA)) {
        r.flags = GLOSSY_MIRROR;
        return r;
    }
    float alpha = ggx_alpha(rough);
    float nov = glossy__clamp(dot(n, v), GLOSSY_MIN_NOV, 1.0);
    float ar = 0.0, ag = 0.0, ab = 0.0;
    for (int j = 0; j < M; j++)
        for (int i = 0; i < M; i++) {
            float dw = glossy_texel_solid_angle(i, j, M);
            for (int f = 0; f < 6; f++) {
                vec3 L = texelFetch(radiance, ivec3(i, j, f), lod).rgb;
                float d = texelFetch(distance, ivec3(i, j, f), lod).r;
                if (!glossy__finite3(L)) {
                    r.skipped++;
                    continue;
                }
                vec3 u = glossy_texel_dir(f, i, j, M);
                bool distant = mode == GLOSSY_UNLOCALIZED || !(d > 0.0 && d < far);
                int disc = 0;
                vec3 w = u;
                float dws = dw;
                if (!distant) {
                    vec3 e = (o + u * d) - x;
                    float rs = sqrt(dot(e, e));
                    if (!(rs > GLOSSY_SURFACE_EPS * d) || !(rs <= GLOSSY_FLT_MAX)) {
                        r.skipped++;
                        continue;
                    }
                    w = e * (1.0 / rs);
                    dws = glossy_solid_angle(dw, d, rs, dot(u, w), mode, disc);
                }
                float nol = dot(n, w);
                if (!(nol > 0.0))
                    continue;
                vec3 h = glossy__norm(v + w);
                float noh = dot(n, h), voh = dot(v, h);
                float k = ggx_d(noh, alpha) * ggx_v(nov, nol, alpha) * nol * dws;
                vec3 F = glossy_fresnel(fresnel, lut, voh);
                ar += L.x * F.x * k;
                ag += L.y * F.y * k;
                ab += L.z * F.z * k;
                r.lit++;
                r.disc += disc;
                r.distant += distant ? 1 : 0;
            }
        }
    r.radiance = vec3(ar, ag, ab);
    if (r.skipped > 0)
        r.flags |= GLOSSY_GUARDED;
    return r;
}

// ---- (2) prefiltered ----

// L_spec(dir, lod(r)) * dfg: the level of r (shading_specular_lod, twin of
// bn_shading_specular_lodf), the two levels around it, each bilinear,
// mixed linearly; count clamped to the chain's levels; a zero or non-finite
// dir gives 0 (bn_glossy_prefilteredf).
vec3 glossy_prefiltered(samplerCube specular, sampler1D roughness, int count, vec3 dir, float r, vec3 dfg)
{
    float ld = sqrt(dot(dir, dir));
    int levels = textureQueryLevels(specular);
    if (levels < 1 || !glossy__finite3(dir) || !(ld > 0.0 && ld <= GLOSSY_FLT_MAX))
        return vec3(0.0);
    count = count < levels ? count : levels;
    float lod = shading_specular_lod(roughness, count, r); // bn_shading_specular_lodf
    int i0 = int(floor(lod));
    int i1 = i0 + 1 < count ? i0 + 1 : (count > 0 ? count - 1 : 0);
    float w = lod - float(i0);
    vec3 a = textureLod(specular, dir, float(i0)).rgb, b = textureLod(specular, dir, float(i1)).rgb;
    vec3 L = a + (b - a) * w;
    return L * dfg;
}

// Bilinear read of an n x n table at (mu, roughness), texel centres, clamped
// to the edge texels; mu and roughness clamped to [0, 1] (NaN -> 0).
vec4 glossy__table(sampler2D table, int n, float mu, float rough)
{
    mu = mu > 0.0 ? mu : 0.0;
    mu = mu < 1.0 ? mu : 1.0;
    rough = rough > 0.0 ? rough : 0.0;
    rough = rough < 1.0 ? rough : 1.0;
    float hi = float(n - 1);
    float x = glossy__clamp(mu * float(n) - 0.5, 0.0, hi), y = glossy__clamp(rough * float(n) - 0.5, 0.0, hi);
    int x0 = int(floor(x)), y0 = int(floor(y));
    int x1 = x0 + 1 < n ? x0 + 1 : n - 1, y1 = y0 + 1 < n ? y0 + 1 : n - 1;
    float tx = x - float(x0), ty = y - float(y0);
    vec4 a = texelFetch(table, ivec2(x0, y0), 0), b = texelFetch(table, ivec2(x1, y0), 0);
    vec4 d = texelFetch(table, ivec2(x0, y1), 0), e = texelFetch(table, ivec2(x1, y1), 0);
    vec4 top = a + (b - a) * tx, bot = d + (e - d) * tx;
    return top + (bot - top) * ty;
}

// E_F(n.v, roughness) per channel from the material's table (bn_glossy_dfgf);
// n < 1 gives 0.
vec3 glossy_dfg(sampler2D table, int n, float nov, float roughness)
{
    return n >= 1 ? glossy__table(table, n, nov, roughness).rgb : vec3(0.0);
}

// Karis' F0 scale + bias from a bn_ggx_dfg_table (RG) (bn_glossy_dfg_schlickf).
vec3 glossy_dfg_schlick(sampler2D table, int n, float nov, float roughness, vec3 f0)
{
    vec2 sb = n >= 1 ? glossy__table(table, n, nov, roughness).rg : vec2(0.0);
    return vec3(f0.x * sb.x + sb.y, f0.y * sb.x + sb.y, f0.z * sb.x + sb.y);
}

#endif
