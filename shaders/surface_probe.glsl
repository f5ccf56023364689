// surface_probe.glsl: the diffuse irradiance a dynamic non-metal receives
// from its probe (Thesis III's downsampled environment, used as the
// diffuse reflection of a Lambertian surface): every texel of one low level
// of the probe's radiance chain (u_probe_lod, the level whose faces are
// RT_PROBE_DIFFUSE_FACE texels: runtime/src/rt_render.h) is a direction
// omega_t of solid angle dw_t and radiance L_t, and
//     E(n) = sum_t L_t max(0, n . omega_t) dw_t,
// the cosine-weighted sum; the surface reflects c_diff / pi E(n), c_diff =
// base (1 - metallic) (glTF's diffuse colour), times occlusion. The texels
// are seen from the probe's position (far field: the distance channel is not
// read), which for a low-frequency sum over the whole sphere is the usual
// irradiance-probe approximation. Why no VPL term is added on top:
// shaders/README.md. Included with BN_HAS_PROBE_DIFFUSE by surface_static.frag
// (a dynamic non-metal) and by surface_metal.frag (a metal's dielectric
// texels, where no VPL term lights their diffuse lobe).

#ifndef SURFACE_PROBE_GLSL
#define SURFACE_PROBE_GLSL

#include "common_glossy.glsl"

#if !defined(SURFACE_METAL)
layout(binding = BN_UNIT_RADIANCE_LAYERS) uniform sampler2DArray u_radiance_layers; // surface_metal.frag has it
#endif
uniform int u_probe_lod;

vec3 surface_probe_irradiance(vec3 n)
{
    int m = textureSize(u_radiance_layers, u_probe_lod).x;
    vec3 e = vec3(0.0);
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < m; j++)
            for (int i = 0; i < m; i++) {
                float c = dot(n, glossy_texel_dir(f, i, j, m));
                if (c > 0.0)
                    e += texelFetch(u_radiance_layers, ivec3(i, j, f), u_probe_lod).rgb *
                         (c * glossy_texel_solid_angle(i, j, m));
            }
    return e;
}

#endif
