#version 450 core
// surface_metal.frag: a dynamic metal (a BURNISH_metals material with a
// probe), shaded as spec/BURNISH_metals/README.md#shading-a-metal says:
// core glTF's BRDF with the metal lobe's Fresnel replaced by the material's
// fitted model (Thesis I), for the punctual lights; plus the probe term of
// the permutation's glossy path (spec #glossy-reflections):
//   MIRROR       F(n.v) times the radiance the reflection ray sees, from the
//                method of the permutation (Thesis II and its baselines,
//                common_reflect.glsl), read at the lobe's level;
//   PREFILTERED  the GGX chain in the method's lookup direction times the
//                material's E_F(n.v, roughness) (split sum, common_glossy.glsl);
//   CLUSTERS     the texels of one radiance level as localized area lights
//                (Thesis III, common_glossy.glsl): no reflection ray;
//   VPL          no probe term: the VPLs light every lobe (Thesis IV; a
//                comparison of the estimators, not a default);
// plus, with BN_HAS_VPL, the VPL term (surface_vpl.glsl): the diffuse lobe of
// the dielectric part (BN_VPL_LOBES 1), or every lobe on the VPL path.
//
// Permutation defines (runtime/src/rt_render_program.c compiles only what a draw
// needs):
//   FRESNEL_MODEL_{SCHLICK,F82TINT,LAZANYI,RATIONAL,LUT,CONDUCTOR}  the model evaluated
//   REFLECT_METHOD_{NONE,CLASSICAL,BOX,LOCALIZED}                    the lookup (NONE: no probe term)
//   GLOSSY_PATH_{MIRROR,PREFILTERED,CLUSTERS,VPL}                    the probe term
//   DEBUG_VIEW_{NONE,FRESNEL,REFLECTION,ITERATIONS,HIT_DISTANCE,PATH,VPL}  the output
//   BN_HAS_SPECULAR_CHAIN  MIRROR: classical / box read the probe's GGX chain by roughness
//   BN_METAL_DIELECTRIC    the material's metallic can be < 1 (factor or texture): the
//                          dielectric lobe's probe term is computed too
//   BN_HAS_VPL, BN_VPL_*   the VPL term (surface_vpl.glsl)
//   BN_HAS_PROBE_DIFFUSE   no VPL term and metallic can be < 1: the dielectric texels'
//                          diffuse lobe from the probe's irradiance (surface_probe.glsl)
//   BN_HAS_* , BN_ALPHA_MASK  material features (surface_material.glsl)
// Counts and thresholds are uniforms from the frame and the probe's data:
// u_linear_min, u_linear_max, u_secant_steps, u_search_options, u_probe_*,
// u_cluster_lod, u_cluster_mode, u_dfg_size.

#include "surface_material.glsl"
#include "surface_lights.glsl"
#include "common_fresnel.glsl"
#include "common_brdf.glsl"
#include "common_cubemap.glsl"
#include "common_reflect.glsl"
#include "common_shading.glsl"
#if defined(GLOSSY_PATH_PREFILTERED) || defined(GLOSSY_PATH_CLUSTERS)
#include "common_glossy.glsl"
#endif
#if defined(BN_HAS_VPL)
#include "surface_vpl.glsl"
#endif
#if !defined(GLOSSY_PATH_MIRROR) && !defined(GLOSSY_PATH_PREFILTERED) && !defined(GLOSSY_PATH_CLUSTERS) && \
    !defined(GLOSSY_PATH_VPL)
#error "surface_metal.frag: no GLOSSY_PATH_* defined"
#endif

// The fitted model's parameters per channel (unused ones are not set).
uniform vec3 u_f0, u_fa, u_falpha, u_ftint, u_ft, u_ior, u_extinction;
layout(binding = BN_UNIT_LUT) uniform sampler1D u_lut; // FRESNEL_MODEL_LUT: one RGB texel per node
uniform int u_lut_size;

// The probe (spec #probe-images): radiance (trilinear, seamless) and
// distance (nearest) cube maps with every level, the optional GGX chain.
layout(binding = BN_UNIT_RADIANCE) uniform samplerCube u_radiance;
layout(binding = BN_UNIT_DISTANCE) uniform samplerCube u_distance;
layout(binding = BN_UNIT_SPECULAR) uniform samplerCube u_specular;
layout(binding = BN_UNIT_SPECULAR_ROUGHNESS) uniform sampler1D u_specular_roughness;
uniform int u_specular_levels;
uniform vec3 u_probe_position;
uniform float u_probe_far;
uniform int u_probe_size, u_probe_levels;
uniform vec3 u_box_min, u_box_max;
// The clusters: the radiance chain's cubes seen as 2D arrays of their faces
// (texture views), the level of the draw's face size, the localization.
layout(binding = BN_UNIT_RADIANCE_LAYERS) uniform sampler2DArray u_radiance_layers;
layout(binding = BN_UNIT_DISTANCE_LAYERS) uniform sampler2DArray u_distance_layers;
uniform int u_cluster_lod, u_cluster_mode;
// The prefiltered path: the material's E_F table (RGB) and, for the
// dielectric lobe, Karis' scale and bias (RG), u_dfg_size^2 entries each.
layout(binding = BN_UNIT_DFG) uniform sampler2D u_dfg;
layout(binding = BN_UNIT_KARIS) uniform sampler2D u_karis;
uniform int u_dfg_size;

// The localized search: linear samples (u_linear_min for rays heading away
// from the probe position .. u_linear_max for rays through it), secant
// steps, options (common_reflect.glsl REFLECT_OPT_*).
uniform int u_linear_min, u_linear_max, u_secant_steps, u_search_options;
uniform float u_debug_max_reads; // DEBUG_VIEW_ITERATIONS: reads mapped to red

layout(location = 0) out vec4 o_color;

// ---- Thesis I: the material's Fresnel model, per channel ----

vec3 metal_fresnel(float mu)
{
#if defined(FRESNEL_MODEL_SCHLICK)
    return vec3(fresnel_schlick(u_f0.r, mu), fresnel_schlick(u_f0.g, mu), fresnel_schlick(u_f0.b, mu));
#elif defined(FRESNEL_MODEL_F82TINT)
    return vec3(fresnel_f82tint(u_f0.r, u_ftint.r, mu), fresnel_f82tint(u_f0.g, u_ftint.g, mu),
                fresnel_f82tint(u_f0.b, u_ftint.b, mu));
#elif defined(FRESNEL_MODEL_LAZANYI)
    return vec3(fresnel_lazanyi(u_f0.r, u_fa.r, u_falpha.r, mu), fresnel_lazanyi(u_f0.g, u_fa.g, u_falpha.g, mu),
                fresnel_lazanyi(u_f0.b, u_fa.b, u_falpha.b, mu));
#elif defined(FRESNEL_MODEL_RATIONAL)
    return vec3(fresnel_rational(u_f0.r, u_ft.r, u_fa.r, mu), fresnel_rational(u_f0.g, u_ft.g, u_fa.g, mu),
                fresnel_rational(u_f0.b, u_ft.b, u_fa.b, mu));
#elif defined(FRESNEL_MODEL_LUT)
    return fresnel_lut(u_lut, u_lut_size, mu);
#elif defined(FRESNEL_MODEL_CONDUCTOR)
    return vec3(fresnel_conductor(u_ior.r, u_extinction.r, mu), fresnel_conductor(u_ior.g, u_extinction.g, mu),
                fresnel_conductor(u_ior.b, u_extinction.b, mu));
#else
#error "surface_metal.frag: no FRESNEL_MODEL_* defined"
#endif
}

vec3 surface_fresnel_metal(float mu) { return metal_fresnel(mu); }

#if defined(GLOSSY_PATH_CLUSTERS)
// The material's model as common_glossy.glsl takes it (bn_fresnel_model).
glossy_fresnel_model metal_glossy_model()
{
    glossy_fresnel_model m;
#if defined(FRESNEL_MODEL_SCHLICK)
    m.kind = GLOSSY_FRESNEL_SCHLICK;
#elif defined(FRESNEL_MODEL_F82TINT)
    m.kind = GLOSSY_FRESNEL_F82TINT;
#elif defined(FRESNEL_MODEL_LAZANYI)
    m.kind = GLOSSY_FRESNEL_LAZANYI;
#elif defined(FRESNEL_MODEL_RATIONAL)
    m.kind = GLOSSY_FRESNEL_RATIONAL;
#elif defined(FRESNEL_MODEL_LUT)
    m.kind = GLOSSY_FRESNEL_LUT;
#else
    m.kind = GLOSSY_FRESNEL_CONDUCTOR;
#endif
    m.f0 = u_f0;
    m.a = u_fa;
    m.alpha = u_falpha;
    m.tint = u_ftint;
    m.t = u_ft;
    m.n = u_ior;
    m.k = u_extinction;
    m.lut_size = u_lut_size;
    return m;
}
#endif

// ---- Thesis II and its baselines: what the reflection ray sees ----

struct metal_probe_result {
    vec3 radiance;
    float d;   // distance from x to the hit along R; -1: none (classical, fallback)
    int reads; // texture reads of the lookup
    vec3 dir;  // the lookup direction (from the probe position)
};

// The lookup of the permutation's method at level 0. x world position, R
// unit reflection direction.
metal_probe_result metal_lookup(vec3 x, vec3 R)
{
    metal_probe_result p;
    p.radiance = vec3(0.0);
    p.d = -1.0;
    p.reads = 0;
    p.dir = R;
#if defined(REFLECT_METHOD_NONE)
    return p;
#elif defined(REFLECT_METHOD_CLASSICAL)
    p.radiance = reflect_classical(u_radiance, R);
    p.reads = 1;
#elif defined(REFLECT_METHOD_BOX)
    reflect_hit h = reflect_box(u_radiance, x, R, u_probe_position, u_box_min, u_box_max);
    p.radiance = h.radiance;
    p.d = h.d;
    p.reads = h.fetches;
    p.dir = h.dir;
#elif defined(REFLECT_METHOD_LOCALIZED)
    // ---- the call site of the distance-impostor search ----
    reflect_hit h = reflect_impostor(u_distance, u_radiance, x, R, u_probe_position, u_probe_far, u_linear_min,
                                     u_linear_max, u_secant_steps, u_search_options);
    p.radiance = h.radiance;
    p.d = (h.flags & REFLECT_FALLBACK) != 0 ? -1.0 : h.d;
    p.reads = h.fetches;
    p.dir = h.dir;
#else
#error "surface_metal.frag: no REFLECT_METHOD_* defined"
#endif
    return p;
}

// The mirror path: the lookup, its radiance re-read at the roughness's level
// when that is not 0 (the lookup functions read level 0).
metal_probe_result metal_probe(vec3 x, vec3 R, float alpha, float roughness)
{
    float lod = shading_probe_lod(alpha, u_probe_size, u_probe_levels);
    metal_probe_result p = metal_lookup(x, R);
#if defined(REFLECT_METHOD_NONE)
    return p;
#endif
#if defined(BN_HAS_SPECULAR_CHAIN)
    p.radiance = textureLod(u_specular, p.dir, shading_specular_lod(u_specular_roughness, u_specular_levels, roughness)).rgb;
    p.reads++;
#else
    if (lod > 0.0) {
        p.radiance = textureLod(u_radiance, p.dir, lod).rgb;
        p.reads++;
    }
#endif
    return p;
}

// ---- the probe term of the glossy path ----

struct metal_env_result {
    vec3 env;      // the probe term (the dielectric and metal lobes, before occlusion)
    vec3 radiance; // what the lobe saw, before the Fresnel weight (the reflection view)
    float d;       // the lookup's hit distance, -1: none
    int reads;     // texture reads
};

metal_env_result metal_env(surface s, vec3 x, vec3 v, vec3 R, float nov, vec3 F)
{
    metal_env_result e;
    e.env = vec3(0.0);
    e.radiance = vec3(0.0);
    e.d = -1.0;
    e.reads = 0;
#if defined(GLOSSY_PATH_MIRROR)
    metal_probe_result p = metal_probe(x, R, ggx_alpha(s.roughness), s.roughness);
    e.env = shading_env(s.metallic, F, nov, p.radiance);
    e.radiance = p.radiance;
    e.d = p.d;
    e.reads = p.reads;
#elif defined(GLOSSY_PATH_PREFILTERED) && !defined(REFLECT_METHOD_NONE)
    // the split sum: L_spec(dir, lod(roughness)) x (m E_F + (1 - m) Karis(0.04))
    metal_probe_result p = metal_lookup(x, R);
    vec3 L = glossy_prefiltered(u_specular, u_specular_roughness, u_specular_levels, p.dir, s.roughness, vec3(1.0));
    vec3 k = glossy_dfg(u_dfg, u_dfg_size, nov, s.roughness) * s.metallic;
#if defined(BN_METAL_DIELECTRIC)
    k += glossy_dfg_schlick(u_karis, u_dfg_size, nov, s.roughness, vec3(SHADING_DIELECTRIC_F0)) * (1.0 - s.metallic);
#endif
    e.env = L * k;
    e.radiance = L;
    e.d = p.d;
    e.reads = p.reads + 2;
#elif defined(GLOSSY_PATH_CLUSTERS) && !defined(REFLECT_METHOD_NONE)
    // Thesis III: the cluster sum carries F_B(v.h) D V (n.l) dw* of the metal lobe
    glossy_result g = glossy_clusters(u_radiance_layers, u_distance_layers, u_cluster_lod, u_probe_far,
                                      u_probe_position, x, s.n, v, s.roughness, metal_glossy_model(), u_lut,
                                      u_cluster_mode);
    vec3 w = vec3(s.metallic);
#if defined(BN_METAL_DIELECTRIC)
    // the dielectric lobe: the same sum with Schlick(0.04) in place of F_B,
    // taken as the ratio of the two at n.v (the split sum's assumption)
    float fd = fresnel_schlick(SHADING_DIELECTRIC_F0, nov);
    w += (1.0 - s.metallic) * vec3(F.r > 0.0 ? fd / F.r : 0.0, F.g > 0.0 ? fd / F.g : 0.0, F.b > 0.0 ? fd / F.b : 0.0);
#endif
    e.env = g.radiance * w;
    e.radiance = vec3(F.r > 0.0 ? g.radiance.r / F.r : 0.0, F.g > 0.0 ? g.radiance.g / F.g : 0.0,
                      F.b > 0.0 ? g.radiance.b / F.b : 0.0);
    int M = textureSize(u_radiance_layers, u_cluster_lod).x;
    e.reads = 12 * M * M; // radiance and distance of every texel
#endif
    return e;
}

// ---- debug views ----

// sRGB-encoded colour -> linear (IEC 61966-2-1), so that the present pass's
// encoding shows the ramp's colours.
vec3 metal__linear(vec3 c)
{
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}

// Blue -> cyan -> green -> yellow -> red over t in [0, 1].
vec3 metal__ramp(float t)
{
    t = clamp(t, 0.0, 1.0) * 4.0;
    vec3 c = t < 1.0 ? mix(vec3(0.0, 0.0, 1.0), vec3(0.0, 1.0, 1.0), t)
           : t < 2.0 ? mix(vec3(0.0, 1.0, 1.0), vec3(0.0, 1.0, 0.0), t - 1.0)
           : t < 3.0 ? mix(vec3(0.0, 1.0, 0.0), vec3(1.0, 1.0, 0.0), t - 2.0)
                     : mix(vec3(1.0, 1.0, 0.0), vec3(1.0, 0.0, 0.0), t - 3.0);
    return metal__linear(c);
}

#if defined(BN_HAS_PROBE_DIFFUSE)
// the dielectric texels' diffuse lobe from the probe where no VPL term lights it
#define SURFACE_METAL
#include "surface_probe.glsl"
#endif

void main()
{
    surface s = surface_inputs();
    vec3 v = normalize(u_camera - v_world);
    float nov = clamp(dot(s.n, v), 0.0, 1.0);
    vec3 R = reflect(-v, s.n);
    vec3 F = metal_fresnel(nov);
    metal_env_result p = metal_env(s, v_world, v, R, nov, F);
#if defined(BN_HAS_VPL)
    vpl_result vr = surface_vpl(s, v, u_distance, u_probe_position, u_probe_far);
#endif
#if defined(DEBUG_VIEW_NONE)
    vec3 c = surface_direct(s, v) + p.env * s.occlusion + s.emissive;
#if defined(BN_HAS_VPL)
    c += vr.radiance * s.occlusion;
#endif
#if defined(BN_HAS_PROBE_DIFFUSE)
    c += s.base * (1.0 - s.metallic) * (1.0 / SHADING_PI) * surface_probe_irradiance(s.n) * s.occlusion;
#endif
    o_color = vec4(c, s.alpha);
#elif defined(DEBUG_VIEW_FRESNEL)
    o_color = vec4(F, 1.0);
#elif defined(DEBUG_VIEW_REFLECTION)
    o_color = vec4(p.radiance, 1.0);
#elif defined(DEBUG_VIEW_ITERATIONS)
    o_color = vec4(metal__ramp(float(p.reads) / max(u_debug_max_reads, 1.0)), 1.0);
#elif defined(DEBUG_VIEW_HIT_DISTANCE)
    // log scale: 0 at x, 1 at the probe's far distance; magenta: no hit
    o_color = p.d >= 0.0 ? vec4(metal__ramp(log2(1.0 + p.d) / log2(1.0 + u_probe_far)), 1.0)
                         : vec4(metal__linear(vec3(1.0, 0.0, 1.0)), 1.0);
#elif defined(DEBUG_VIEW_PATH)
    // the draw's glossy path: mirror blue, prefiltered green, clusters orange,
    // VPL magenta; no probe term (method none) grey
    vec3 col = vec3(0.5);
#if defined(REFLECT_METHOD_NONE)
#elif defined(GLOSSY_PATH_MIRROR)
    col = vec3(0.15, 0.35, 1.0);
#elif defined(GLOSSY_PATH_PREFILTERED)
    col = vec3(0.15, 0.85, 0.2);
#elif defined(GLOSSY_PATH_CLUSTERS)
    col = vec3(1.0, 0.45, 0.05);
#else
    col = vec3(0.95, 0.15, 0.85);
#endif
    o_color = vec4(col * (0.35 + 0.65 * nov), 1.0);
#elif defined(DEBUG_VIEW_VPL)
    // the share of the active VPLs whose visibility was tested; grey without VPLs
#if defined(BN_HAS_VPL)
    o_color = vec4(vr.contributing > 0 ? metal__ramp(float(vr.tested) / float(vr.contributing)) : vec3(0.1), 1.0);
#else
    o_color = vec4(vec3(0.1 * (0.35 + 0.65 * nov)), 1.0);
#endif
#else
#error "surface_metal.frag: no DEBUG_VIEW_* defined"
#endif
}
