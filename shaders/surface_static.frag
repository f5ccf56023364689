#version 450 core
// surface_static.frag: core glTF 2.0 PBR (Appendix B) for the static scene
// and for every fallback (a metal without a usable probe, an asset without
// BURNISH_metals): KHR_lights_punctual lights, emission, and with
// BN_HAS_VPL the indirect light of the asset's VPLs (Thesis IV,
// surface_vpl.glsl: the whole BRDF, shadow rays in the distance impostor of
// the probe the renderer picks for the draw), times occlusion (which glTF
// applies to indirect light only). The metal lobe's Fresnel is Schlick from
// the base colour (core glTF). Permutation defines: BN_HAS_* and
// BN_ALPHA_MASK (surface_material.glsl), DEBUG_VIEW_*, BN_HAS_VPL and
// BN_VPL_* (runtime/src/rt_render_program.c); BN_HAS_PROBE_DIFFUSE: a dynamic
// non-metal with a probe adds the probe's diffuse irradiance
// (surface_probe.glsl) and has no VPL term.

#include "surface_material.glsl"
#include "surface_lights.glsl"
#if defined(BN_HAS_PROBE_DIFFUSE)
#include "surface_probe.glsl"
#endif
#if defined(BN_HAS_VPL)
#include "surface_vpl.glsl"
layout(binding = BN_UNIT_DISTANCE) uniform samplerCube u_distance; // the visibility probe's distance impostor
uniform vec3 u_probe_position;
uniform float u_probe_far;
#endif

uniform float u_debug_grey; // static surfaces in the debug views: this grey x n.v

layout(location = 0) out vec4 o_color;

vec3 g_f0;

vec3 surface_fresnel_metal(float mu)
{
    return vec3(fresnel_schlick(g_f0.r, mu), fresnel_schlick(g_f0.g, mu), fresnel_schlick(g_f0.b, mu));
}

// Blue -> cyan -> green -> yellow -> red over t in [0, 1], sRGB-decoded so
// that the present pass shows the ramp's colours.
vec3 static__ramp(float t)
{
    t = clamp(t, 0.0, 1.0) * 4.0;
    vec3 c = t < 1.0 ? mix(vec3(0.0, 0.0, 1.0), vec3(0.0, 1.0, 1.0), t)
           : t < 2.0 ? mix(vec3(0.0, 1.0, 1.0), vec3(0.0, 1.0, 0.0), t - 1.0)
           : t < 3.0 ? mix(vec3(0.0, 1.0, 0.0), vec3(1.0, 1.0, 0.0), t - 2.0)
                     : mix(vec3(1.0, 1.0, 0.0), vec3(1.0, 0.0, 0.0), t - 3.0);
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}

void main()
{
    surface s = surface_inputs();
    g_f0 = s.base;
    vec3 v = normalize(u_camera - v_world);
#if defined(BN_HAS_VPL)
    vpl_result vr = surface_vpl(s, v, u_distance, u_probe_position, u_probe_far);
#endif
#if defined(DEBUG_VIEW_NONE)
    vec3 c = surface_direct(s, v) + s.emissive;
#if defined(BN_HAS_PROBE_DIFFUSE)
    c += s.base * (1.0 - s.metallic) * (1.0 / SHADING_PI) * surface_probe_irradiance(s.n) * s.occlusion;
#endif
#if defined(BN_HAS_VPL)
    c += vr.radiance * s.occlusion;
#endif
    o_color = vec4(c, s.alpha);
#elif defined(DEBUG_VIEW_VPL) && defined(BN_HAS_VPL)
    // the share of the active VPLs whose visibility was tested
    o_color = vec4(vr.contributing > 0 ? static__ramp(float(vr.tested) / float(vr.contributing))
                                       : vec3(u_debug_grey * clamp(dot(s.n, v), 0.0, 1.0)), 1.0);
#elif defined(DEBUG_VIEW_PATH) && defined(BN_HAS_VPL)
    // a VPL-lit static surface: a dim violet grey
    o_color = vec4(vec3(0.8, 0.6, 1.0) * (u_debug_grey * clamp(dot(s.n, v), 0.0, 1.0)), 1.0);
#else
    o_color = vec4(vec3(u_debug_grey * clamp(dot(s.n, v), 0.0, 1.0)), 1.0);
#endif
}
