#version 450 core
// present.frag: the HDR target (linear radiance) -> the display: times the
// exposure, clamped to [0, 1], sRGB-encoded (IEC 61966-2-1). Drawn with
// fullscreen.vert into the default framebuffer (not an sRGB one).

layout(binding = BN_UNIT_HDR) uniform sampler2D u_hdr;
uniform float u_exposure;

layout(location = 0) out vec4 o_color;

float present__oetf(float c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055; }

void main()
{
    vec3 c = clamp(texelFetch(u_hdr, ivec2(gl_FragCoord.xy), 0).rgb * u_exposure, 0.0, 1.0);
    o_color = vec4(present__oetf(c.r), present__oetf(c.g), present__oetf(c.b), 1.0);
}
