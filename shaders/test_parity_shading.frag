#version 450 core
// test_parity_shading.frag: evaluates one common_shading.glsl function per
// pixel for the CPU/GPU parity test tests/parity/test_parity_shading.c. The test
// injects one BN_PARITY_SHADING_<FUNCTION> define; each pixel reads its input
// tuple (up to 16 floats) from four RGBA32F textures with texelFetch (the
// same float bits as the C twin) and writes up to 3 results.

#include "common_shading.glsl"

layout(binding = 0) uniform sampler2D u_in0;
layout(binding = 1) uniform sampler2D u_in1;
layout(binding = 2) uniform sampler2D u_in2;
layout(binding = 4) uniform sampler2D u_in3;
layout(binding = 3) uniform sampler1D u_roughness; // BN_PARITY_SHADING_SPECULAR_LOD only
uniform int u_roughness_count;

layout(location = 0) out vec4 o_value;

void main()
{
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 a = texelFetch(u_in0, p, 0);
    vec4 b = texelFetch(u_in1, p, 0);
    vec4 c = texelFetch(u_in2, p, 0);
    vec4 d = texelFetch(u_in3, p, 0);
    vec4 r = vec4(0.0);
#if defined(BN_PARITY_SHADING_RANGE_ATTENUATION)
    r.x = shading_range_attenuation(a.x, a.y);
#elif defined(BN_PARITY_SHADING_SPOT_ATTENUATION)
    r.x = shading_spot_attenuation(a.x, a.y, a.z);
#elif defined(BN_PARITY_SHADING_BRDF)
    // base a.xyz, metallic a.w, f_metal b.xyz, alpha b.w, nov, nol, noh, sin2_nh c.xyzw, voh d.x
    r.xyz = shading_brdf(a.xyz, a.w, b.xyz, b.w, c.x, c.y, c.z, c.w, d.x);
#elif defined(BN_PARITY_SHADING_ENV)
    // metallic a.x, f_metal a.yzw, nov b.x, radiance b.yzw
    r.xyz = shading_env(a.x, a.yzw, b.x, b.yzw);
#elif defined(BN_PARITY_SHADING_PROBE_LOD)
    r.x = shading_probe_lod(a.x, int(a.y), int(a.z));
#elif defined(BN_PARITY_SHADING_SPECULAR_LOD)
    r.x = shading_specular_lod(u_roughness, u_roughness_count, a.x);
#else
#error "test_parity_shading.frag: no BN_PARITY_SHADING_* case defined"
#endif
    o_value = r;
}
