#version 450 core
// surface_metal.frag: a dynamic metal (a BURNISH_metals material with a
// probe), shaded as spec/BURNISH_metals/README.md#shading-a-metal says:
// core glTF's BRDF with the metal lobe's Fresnel replaced by the material's
// fitted model (Thesis I), for the punctual lights; plus the probe term
// under the split-sum assumption, F(n.v) times the radiance the reflection
// ray sees, from the method of the permutation (Thesis II and its
// baselines, common_reflect.glsl).
//
// Permutation defines (runtime/src/rt_render.c compiles only what a draw
// needs):
//   FRESNEL_MODEL_{SCHLICK,F82TINT,LAZANYI,RATIONAL,LUT,CONDUCTOR}  the model evaluated
//   REFLECT_METHOD_{NONE,CLASSICAL,BOX,LOCALIZED}                    the probe term
//   DEBUG_VIEW_{NONE,FRESNEL,REFLECTION,ITERATIONS,HIT_DISTANCE}     the output
//   BN_HAS_SPECULAR_CHAIN  classical / box read the probe's GGX chain by roughness
//   BN_HAS_* , BN_ALPHA_MASK  material features (surface_material.glsl)
// Counts and thresholds are uniforms from the frame and the probe's data:
// u_linear_min, u_linear_max, u_secant_steps, u_search_options, u_probe_*.

#include "surface_material.glsl"
#include "surface_lights.glsl"
#include "common_fresnel.glsl"
#include "common_brdf.glsl"
#include "common_cubemap.glsl"
#include "common_reflect.glsl"
#include "common_shading.glsl"

// The fitted model's parameters per channel (unused ones are not set).
uniform vec3 u_f0, u_fa, u_falpha, u_ftint, u_ft, u_ior, u_extinction;
layout(binding = 5) uniform sampler1D u_lut; // FRESNEL_MODEL_LUT: one RGB texel per node
uniform int u_lut_size;

// The probe (spec #probe-images): radiance (trilinear, seamless) and
// distance (nearest) cube maps with every level, the optional GGX chain.
layout(binding = 6) uniform samplerCube u_radiance;
layout(binding = 7) uniform samplerCube u_distance;
layout(binding = 8) uniform samplerCube u_specular;
layout(binding = 9) uniform sampler1D u_specular_roughness;
uniform int u_specular_levels;
uniform vec3 u_probe_position;
uniform float u_probe_far;
uniform int u_probe_size, u_probe_levels;
uniform vec3 u_box_min, u_box_max;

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

// ---- Thesis II and its baselines: what the reflection ray sees ----

struct metal_probe_result {
    vec3 radiance;
    float d;   // distance from x to the hit along R; -1: none (classical, fallback)
    int reads; // texture reads of the lookup
};

// The lookup of the permutation's method. x world position, R unit
// reflection direction; the radiance is re-read at the roughness's level
// when that is not 0 (the lookup functions read level 0).
metal_probe_result metal_probe(vec3 x, vec3 R, float alpha, float roughness)
{
    metal_probe_result p;
    p.radiance = vec3(0.0);
    p.d = -1.0;
    p.reads = 0;
    float lod = shading_probe_lod(alpha, u_probe_size, u_probe_levels);
    vec3 dir = R;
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
    dir = h.dir;
#elif defined(REFLECT_METHOD_LOCALIZED)
    // ---- the call site of the distance-impostor search ----
    reflect_hit h = reflect_impostor(u_distance, u_radiance, x, R, u_probe_position, u_probe_far, u_linear_min,
                                     u_linear_max, u_secant_steps, u_search_options);
    p.radiance = h.radiance;
    p.d = (h.flags & REFLECT_FALLBACK) != 0 ? -1.0 : h.d;
    p.reads = h.fetches;
    dir = h.dir;
#else
#error "surface_metal.frag: no REFLECT_METHOD_* defined"
#endif
#if defined(BN_HAS_SPECULAR_CHAIN)
    p.radiance = textureLod(u_specular, dir, shading_specular_lod(u_specular_roughness, u_specular_levels, roughness)).rgb;
    p.reads++;
#else
    if (lod > 0.0) {
        p.radiance = textureLod(u_radiance, dir, lod).rgb;
        p.reads++;
    }
#endif
    return p;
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

void main()
{
    surface s = surface_inputs();
    vec3 v = normalize(u_camera - v_world);
    float nov = clamp(dot(s.n, v), 0.0, 1.0);
    vec3 R = reflect(-v, s.n);
    vec3 F = metal_fresnel(nov);
    metal_probe_result p = metal_probe(v_world, R, ggx_alpha(s.roughness), s.roughness);
#if defined(DEBUG_VIEW_NONE)
    vec3 c = surface_direct(s, v) + shading_env(s.metallic, F, nov, p.radiance) * s.occlusion + s.emissive;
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
#else
#error "surface_metal.frag: no DEBUG_VIEW_* defined"
#endif
}
