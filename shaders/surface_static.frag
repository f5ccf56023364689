#version 450 core
// surface_static.frag: core glTF 2.0 PBR (Appendix B) for the static scene
// and for every fallback (a metal without a usable probe, an asset without
// BURNISH_metals): KHR_lights_punctual lights and emission. The metal lobe's
// Fresnel is Schlick from the base colour (core glTF). There is no indirect
// term yet: the VPL gather of Thesis IV comes with part 2 of the runtime, and
// occlusion (which glTF applies to indirect light only) has nothing to
// scale. Permutation defines: BN_HAS_* and BN_ALPHA_MASK
// (surface_material.glsl), DEBUG_VIEW_* (runtime/src/rt_render.c).

#include "surface_material.glsl"
#include "surface_lights.glsl"

uniform float u_debug_grey; // static surfaces in the debug views: this grey x n.v

layout(location = 0) out vec4 o_color;

vec3 g_f0;

vec3 surface_fresnel_metal(float mu)
{
    return vec3(fresnel_schlick(g_f0.r, mu), fresnel_schlick(g_f0.g, mu), fresnel_schlick(g_f0.b, mu));
}

void main()
{
    surface s = surface_inputs();
    g_f0 = s.base;
    vec3 v = normalize(u_camera - v_world);
#if defined(DEBUG_VIEW_NONE)
    o_color = vec4(surface_direct(s, v) + s.emissive, s.alpha);
#else
    o_color = vec4(vec3(u_debug_grey * clamp(dot(s.n, v), 0.0, 1.0)), 1.0);
#endif
}
