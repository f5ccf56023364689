// surface_material.glsl: a fragment's core glTF material inputs (glTF 2.0
// 3.9): base colour (factor x texture x vertex colour), metallic and
// roughness (factor x texture .b / .g), the shading normal (normal texture in
// the tangent frame of the mesh, or one derived per pixel), occlusion,
// emission (factor x strength x texture), alpha mask. Included by
// surface_static.frag and surface_metal.frag; feature gates BN_HAS_* and
// BN_ALPHA_MASK are set per permutation by runtime/src/rt_render_program.c.
// Texture units: the BN_UNIT_* defines the runtime injects into every program
// (runtime/src/rt_render.h rt_unit), as in every shader the runtime builds.
// Texture coordinates: each texture reads the vertex shader's slot u_uv_* (the
// slot that holds its TEXCOORD_n; -1: the primitive lacks the set, (0, 0)),
// then KHR_texture_transform's 2x3 matrix, two rows per texture in
// u_uv_xform (identity when the texture has none; docs/conventions.md §6).

#ifndef SURFACE_MATERIAL_GLSL
#define SURFACE_MATERIAL_GLSL

in vec3 v_world;
in vec3 v_normal;
in vec4 v_tangent;
in vec2 v_uv0;
in vec2 v_uv1;
in vec2 v_uv2;
in vec2 v_uv3;
in vec4 v_color;

uniform vec4 u_base_color;
uniform float u_metallic;
uniform float u_roughness;
uniform vec3 u_emissive;          // emissiveFactor x KHR_materials_emissive_strength
uniform float u_normal_scale;
uniform float u_occlusion_strength;
uniform float u_alpha_cutoff;
uniform int u_uv_base, u_uv_mr, u_uv_normal, u_uv_occlusion, u_uv_emissive; // the slot of each texture's set
// KHR_texture_transform: rows 2k and 2k + 1 are texture k's (u', v') = row . (u, v, 1);
// k = SURFACE_UV_BASE .. SURFACE_UV_EMISSIVE
uniform vec3 u_uv_xform[10];
const int SURFACE_UV_BASE = 0, SURFACE_UV_MR = 1, SURFACE_UV_NORMAL = 2, SURFACE_UV_OCCLUSION = 3,
          SURFACE_UV_EMISSIVE = 4;

layout(binding = BN_UNIT_BASE_COLOR) uniform sampler2D u_base_tex;      // sRGB: GL decodes to linear
layout(binding = BN_UNIT_METALLIC_ROUGHNESS) uniform sampler2D u_mr_tex;
layout(binding = BN_UNIT_NORMAL) uniform sampler2D u_normal_tex;
layout(binding = BN_UNIT_OCCLUSION) uniform sampler2D u_occlusion_tex;
layout(binding = BN_UNIT_EMISSIVE) uniform sampler2D u_emissive_tex;  // sRGB

struct surface {
    vec3 base;
    float alpha;
    float metallic;
    float roughness;   // perceptual
    vec3 n;            // unit shading normal, facing the viewer's side
    float occlusion;
    vec3 emissive;
};

// The texture coordinate of texture k (SURFACE_UV_*) read from its slot.
vec2 surface__uv(int slot, int k)
{
    vec2 uv = slot == 0 ? v_uv0 : slot == 1 ? v_uv1 : slot == 2 ? v_uv2 : slot == 3 ? v_uv3 : vec2(0.0);
    vec3 h = vec3(uv, 1.0);
    return vec2(dot(u_uv_xform[2 * k], h), dot(u_uv_xform[2 * k + 1], h));
}

// The shading normal. A back face of a double-sided material shades with the
// flipped normal (glTF 2.0 3.9.5); single-sided back faces are culled.
vec3 surface__normal()
{
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing)
        n = -n;
#if defined(BN_HAS_NORMAL_TEXTURE)
    vec2 uv = surface__uv(u_uv_normal, SURFACE_UV_NORMAL);
    vec3 t, b;
#if defined(BN_HAS_TANGENTS)
    t = normalize(v_tangent.xyz - n * dot(n, v_tangent.xyz));
    b = cross(n, t) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
    if (!gl_FrontFacing) {
        t = -t;
        b = -b;
    }
#else
    // The tangent frame from screen-space derivatives of position and uv
    // (Schueler 2013, "Normal Mapping Without Precomputed Tangents",
    // ShaderX5 2.6 / his 2013 blog post): the cotangent frame, scale-invariant.
    vec3 dp1 = dFdx(v_world), dp2 = dFdy(v_world);
    vec2 duv1 = dFdx(uv), duv2 = dFdy(uv);
    vec3 dp2perp = cross(dp2, n), dp1perp = cross(n, dp1);
    vec3 T = dp2perp * duv1.x + dp1perp * duv2.x;
    vec3 B = dp2perp * duv1.y + dp1perp * duv2.y;
    float m = max(dot(T, T), dot(B, B));
    if (!(m > 0.0))
        return n; // no uv variation here: keep the geometric normal
    float inv = inversesqrt(m);
    t = T * inv;
    b = B * inv;
#endif
    vec3 tn = texture(u_normal_tex, uv).xyz * 2.0 - 1.0;
    tn.xy *= u_normal_scale;
    vec3 p = t * tn.x + b * tn.y + n * tn.z;
    float l = length(p);
    n = l > 0.0 ? p / l : n;
#endif
    return n;
}

surface surface_inputs()
{
    surface s;
    vec4 bc = u_base_color;
#if defined(BN_HAS_VERTEX_COLOR)
    bc *= v_color;
#endif
#if defined(BN_HAS_BASE_COLOR_TEXTURE)
    bc *= texture(u_base_tex, surface__uv(u_uv_base, SURFACE_UV_BASE));
#endif
#if defined(BN_ALPHA_MASK)
    if (bc.a < u_alpha_cutoff)
        discard;
#endif
    s.base = bc.rgb;
    s.alpha = bc.a;
    s.metallic = u_metallic;
    s.roughness = u_roughness;
#if defined(BN_HAS_METALLIC_ROUGHNESS_TEXTURE)
    vec4 mr = texture(u_mr_tex, surface__uv(u_uv_mr, SURFACE_UV_MR));
    s.roughness *= mr.g;
    s.metallic *= mr.b;
#endif
    s.n = surface__normal();
    s.occlusion = 1.0;
#if defined(BN_HAS_OCCLUSION_TEXTURE)
    s.occlusion = 1.0 + u_occlusion_strength * (texture(u_occlusion_tex, surface__uv(u_uv_occlusion, SURFACE_UV_OCCLUSION)).r - 1.0);
#endif
    s.emissive = u_emissive;
#if defined(BN_HAS_EMISSIVE_TEXTURE)
    s.emissive *= texture(u_emissive_tex, surface__uv(u_uv_emissive, SURFACE_UV_EMISSIVE)).rgb;
#endif
    return s;
}

#endif
