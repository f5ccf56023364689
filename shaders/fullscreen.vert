#version 450 core
// fullscreen.vert: one triangle that covers the whole viewport, for
// full-screen passes and the GPU tests. Draw 3 vertices with an empty vertex
// array object bound (no attributes):
//   gl_VertexID 0, 1, 2 -> clip (-1, -1), (3, -1), (-1, 3)
// Every pixel centre is covered exactly once (no diagonal seam).

void main()
{
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}
