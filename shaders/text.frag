#version 450 core
// text.frag: one line of text from the runtime's 8 x 8 bitmap font
// (runtime/src/rt_font.c), drawn with fullscreen.vert inside a scissor box.
// u_font: R8UI, texel (row, glyph) = the glyph's row bits, bit 7 leftmost;
// u_text: R8UI, texel (i, 0) = character i of the line.

layout(binding = BN_UNIT_FONT) uniform usampler2D u_font;
layout(binding = BN_UNIT_TEXT) uniform usampler2D u_text;
uniform ivec2 u_origin; // the line's bottom-left pixel (window coordinates)
uniform int u_scale, u_length;

layout(location = 0) out vec4 o_color;

void main()
{
    ivec2 p = (ivec2(gl_FragCoord.xy) - u_origin) / max(u_scale, 1);
    int ci = p.x / 8;
    bool on = false;
    if (ci >= 0 && ci < u_length && p.y >= 0 && p.y < 8) {
        int ch = int(texelFetch(u_text, ivec2(ci, 0), 0).r);
        uint bits = texelFetch(u_font, ivec2(7 - p.y, ch), 0).r;
        on = ((bits >> uint(7 - (p.x - 8 * ci))) & 1u) != 0u;
    }
    o_color = on ? vec4(1.0, 1.0, 0.85, 1.0) : vec4(0.0, 0.0, 0.0, 0.6);
}
