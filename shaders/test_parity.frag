#version 450 core
// test_parity.frag: evaluates one common_* function per pixel for the
// CPU/GPU parity test (tests/parity/test_parity.c). The test injects exactly one
// BN_PARITY_<FUNCTION> define; each pixel reads its input tuple (up to 8
// floats) from two RGBA32F textures with texelFetch, so the GPU sees the same
// float bits as the C twin, and writes up to 4 results to an RGBA32F target.
// Adding a GLSL function: its C twin, a row in shaders/README.md, a case here
// and one in the test's table.

#include "common_fresnel.glsl"
#include "common_brdf.glsl"
#include "common_cubemap.glsl"

layout(binding = 0) uniform sampler2D u_in0;
layout(binding = 1) uniform sampler2D u_in1;
layout(binding = 2) uniform sampler1D u_lut; // BN_PARITY_FRESNEL_LUT only
uniform int u_lut_size;
layout(binding = 3) uniform samplerCube u_cube; // BN_PARITY_CUBE_FETCH only

layout(location = 0) out vec4 o_value;

void main()
{
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 a = texelFetch(u_in0, p, 0);
    vec4 b = texelFetch(u_in1, p, 0);
    vec4 r = vec4(0.0);
#if defined(BN_PARITY_IDENTITY)
    r = a;
#elif defined(BN_PARITY_PROBE_A)
    // What the implementation does with NaN and denormals (a.x), b.x = 1.
    r = vec4(a.x * b.x, a.x > 0.0 ? 1.0 : 0.0, isnan(a.x) ? 1.0 : 0.0, clamp(a.x, 0.0, 1.0));
#elif defined(BN_PARITY_PROBE_B)
    r = vec4(max(a.x, 0.0), a.x > 0.0 ? a.x : 0.0, min(a.x, 1.0), a.x == a.x ? 1.0 : 0.0);
#elif defined(BN_PARITY_PROBE_C)
    // Built-in accuracy: sin, cos at a.x; sqrt, pow at (a.y, a.z).
    r = vec4(sin(a.x), cos(a.x), sqrt(a.y), pow(a.y, a.z));
#elif defined(BN_PARITY_FRESNEL_CONDUCTOR)
    r.x = fresnel_conductor(a.x, a.y, a.z);
#elif defined(BN_PARITY_FRESNEL_F0)
    r.x = fresnel_f0(a.x, a.y);
#elif defined(BN_PARITY_FRESNEL_SCHLICK)
    r.x = fresnel_schlick(a.x, a.y);
#elif defined(BN_PARITY_FRESNEL_LAZANYI)
    r.x = fresnel_lazanyi(a.x, a.y, a.z, a.w);
#elif defined(BN_PARITY_FRESNEL_F82TINT)
    r.x = fresnel_f82tint(a.x, a.y, a.z);
#elif defined(BN_PARITY_FRESNEL_RATIONAL)
    r.x = fresnel_rational(a.x, a.y, a.z, a.w);
#elif defined(BN_PARITY_FRESNEL_LUT)
    r.xyz = fresnel_lut(u_lut, u_lut_size, a.x);
#elif defined(BN_PARITY_GGX_ALPHA)
    r.x = ggx_alpha(a.x);
#elif defined(BN_PARITY_GGX_D)
    r.x = ggx_d(a.x, a.y);
#elif defined(BN_PARITY_GGX_D_CS)
    r.x = ggx_d_cs(a.x, a.y, a.z);
#elif defined(BN_PARITY_GGX_LAMBDA)
    r.x = ggx_lambda(a.x, a.y);
#elif defined(BN_PARITY_GGX_G1)
    r.x = ggx_g1(a.x, a.y);
#elif defined(BN_PARITY_GGX_G2)
    r.x = ggx_g2(a.x, a.y, a.z);
#elif defined(BN_PARITY_GGX_V)
    r.x = ggx_v(a.x, a.y, a.z);
#elif defined(BN_PARITY_GGX_SAMPLE_NDF)
    r.xyz = ggx_sample_ndf(a.x, a.y, a.z);
#elif defined(BN_PARITY_GGX_SAMPLE_VNDF)
    r.xyz = ggx_sample_vndf(a.xyz, a.w, b.x, b.y);
#elif defined(BN_PARITY_RADICAL_INVERSE2)
    r.x = radical_inverse2(uint(a.x) | (uint(a.y) << 16)); // two 16-bit halves, exact in float
#elif defined(BN_PARITY_CUBE_FACE_ST_FROM_DIR)
    float s, t;
    r.x = float(cube_face_st_from_dir(a.xyz, s, t));
    r.yz = vec2(s, t);
#elif defined(BN_PARITY_CUBE_DIR_FROM_FACE_ST)
    r.xyz = cube_dir_from_face_st(int(a.x), a.y, a.z);
#elif defined(BN_PARITY_CUBE_DIR_FROM_TEXEL)
    r.xyz = cube_dir_from_texel(int(a.x), int(a.y), int(a.z), int(a.w));
#elif defined(BN_PARITY_CUBE_TEXEL_FROM_DIR)
    int i, j;
    r.x = float(cube_texel_from_dir(a.xyz, int(a.w), i, j));
    r.yz = vec2(float(i), float(j));
#elif defined(BN_PARITY_CUBE_FETCH)
    // The hardware's cube addressing (tests/parity/test_cube_convention.c): a.xyz
    // the direction, a.w the level of detail.
    r = textureLod(u_cube, a.xyz, a.w);
#else
#error "test_parity.frag: no BN_PARITY_* case defined"
#endif
    o_value = r;
}
