// surface_lights.glsl: direct light of KHR_lights_punctual lights (the
// renderer's storage buffer, count in u_light_count) on a surface, with the
// BRDF of common_shading.glsl. The entry file supplies the metal lobe's
// Fresnel, surface_fresnel_metal(mu): Schlick from the base colour for core
// PBR, the fitted model for BURNISH_metals. Units: point and spot
// intensity in candela, directional in lux (KHR_lights_punctual).

#ifndef SURFACE_LIGHTS_GLSL
#define SURFACE_LIGHTS_GLSL

#include "common_shading.glsl"
#include "surface_material.glsl"

// rt_render.c's light record, std430 (four vec4).
struct surface_light {
    vec4 position_range;  // world position (point, spot); range (0: infinite)
    vec4 direction_type;  // world direction the light points to (spot, directional); type 0 point, 1 spot, 2 directional
    vec4 color;           // colour x intensity
    vec4 cone;            // cos(outer), cos(inner) (spot)
};
layout(std430, binding = BN_BINDING_LIGHTS) readonly buffer surface_lights_block { surface_light u_lights[]; };
uniform int u_light_count;
uniform vec3 u_camera;

const int SURFACE_LIGHT_POINT = 0;
const int SURFACE_LIGHT_SPOT = 1;
const int SURFACE_LIGHT_DIRECTIONAL = 2;

vec3 surface_fresnel_metal(float mu);

// Sum over the lights of BRDF x (colour x intensity x attenuation) x n.l;
// v the unit direction to the viewer.
vec3 surface_direct(surface s, vec3 v)
{
    vec3 sum = vec3(0.0);
    float alpha = ggx_alpha(s.roughness);
    float nov = clamp(dot(s.n, v), 0.0, 1.0);
    for (int i = 0; i < u_light_count; i++) {
        surface_light L = u_lights[i];
        int type = int(L.direction_type.w);
        vec3 l;
        float att = 1.0;
        if (type == SURFACE_LIGHT_DIRECTIONAL) {
            l = -L.direction_type.xyz;
        } else {
            vec3 d = L.position_range.xyz - v_world;
            float dist = length(d);
            l = dist > 0.0 ? d / dist : s.n;
            att = shading_range_attenuation(dist, L.position_range.w);
            if (type == SURFACE_LIGHT_SPOT)
                att *= shading_spot_attenuation(dot(L.direction_type.xyz, -l), L.cone.x, L.cone.y);
        }
        float nol = dot(s.n, l);
        if (!(nol > 0.0) || !(att > 0.0))
            continue;
        vec3 h = normalize(l + v);
        float noh = clamp(dot(s.n, h), 0.0, 1.0), voh = clamp(dot(v, h), 0.0, 1.0);
        vec3 f = shading_brdf(s.base, s.metallic, surface_fresnel_metal(voh), alpha, nov, nol, noh, ggx_sin2(s.n, h),
                              voh);
        sum += f * L.color.rgb * (att * nol);
    }
    return sum;
}

#endif
