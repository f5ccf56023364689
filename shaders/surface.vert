#version 450 core
// surface.vert: every mesh of the runtime (static and metal). World-space
// position and normal for the fragment shaders; attributes as
// runtime/src/rt_asset_mesh.c lays them out (a disabled attribute reads GL's
// default (0, 0, 0, 1)). Texture coordinates: four slots, each holding the
// TEXCOORD_n set the primitive's material uses (the renderer passes each
// texture's slot: surface_material.glsl). A posed (skinned or morphed)
// primitive holds world-space positions and normals: its u_model is the
// identity.

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_tangent;
layout(location = 3) in vec2 a_uv0;
layout(location = 4) in vec2 a_uv1;
layout(location = 5) in vec4 a_color;
layout(location = 6) in vec2 a_uv2;
layout(location = 7) in vec2 a_uv3;

uniform mat4 u_model;
uniform mat3 u_normal_matrix; // inverse transpose of u_model's upper 3 x 3
uniform mat4 u_view_proj;

out vec3 v_world;
out vec3 v_normal;
out vec4 v_tangent;
out vec2 v_uv0;
out vec2 v_uv1;
out vec2 v_uv2;
out vec2 v_uv3;
out vec4 v_color;

void main()
{
    vec4 w = u_model * vec4(a_position, 1.0);
    v_world = w.xyz;
    v_normal = u_normal_matrix * a_normal;
    v_tangent = vec4(mat3(u_model) * a_tangent.xyz, a_tangent.w);
    v_uv0 = a_uv0;
    v_uv1 = a_uv1;
    v_uv2 = a_uv2;
    v_uv3 = a_uv3;
    v_color = a_color;
    gl_Position = u_view_proj * w;
}
