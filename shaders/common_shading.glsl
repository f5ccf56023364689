// common_shading.glsl: how the runtime shades a surface: the BRDF mix of
// core glTF with the BURNISH_metals Fresnel, the probe term under the
// split-sum assumption, KHR_lights_punctual attenuation, the mip level a
// roughness reads from a probe, and the luminance of a colour. The GLSL twins of core/include/bn/bn_shading.h
// (bn_shading_Xf <-> shading_X: same parameters in the same order, same
// constants, same branches); formulas and sources are in bn_shading.h.
// Normative: spec/BURNISH_metals/README.md#shading-a-metal.
// Parity: tests/parity/test_parity_shading.c (table in shaders/README.md).

#ifndef COMMON_SHADING_GLSL
#define COMMON_SHADING_GLSL

#include "common_brdf.glsl"
#include "common_fresnel.glsl"

// bn_shading.h BN_SHADING_DIELECTRIC_F0, BN_SHADING_MIN_D2, BN_SHADING_MIN_CONE
const float SHADING_DIELECTRIC_F0 = 0.04;
const float SHADING_MIN_D2 = 1e-8;
const float SHADING_MIN_CONE = 0.001;
const float SHADING_PI = 3.14159265358979323846;

// KHR_lights_punctual range attenuation: clamp(1 - (d/range)^4, 0, 1) / d^2
// (1 / d^2 without a range), d^2 floored at SHADING_MIN_D2.
float shading_range_attenuation(float d, float range)
{
    float d2 = max(d * d, SHADING_MIN_D2);
    float w = 1.0;
    if (range > 0.0) {
        float x = d / range, x2 = x * x;
        w = clamp(1.0 - x2 * x2, 0.0, 1.0);
    }
    return w / d2;
}

// KHR_lights_punctual spot cone: clamp(cos_angle scale + offset, 0, 1)^2,
// scale = 1 / max(0.001, cos_inner - cos_outer), offset = -cos_outer scale.
float shading_spot_attenuation(float cos_angle, float cos_outer, float cos_inner)
{
    float scale = 1.0 / max(cos_inner - cos_outer, SHADING_MIN_CONE), offset = -cos_outer * scale;
    float a = clamp(cos_angle * scale + offset, 0.0, 1.0);
    return a * a;
}

// The BRDF of one light direction (not yet times n.l), glTF 2.0 Appendix B
// with the metal lobe's Fresnel f_metal = F(v.h):
//   (1 - m) ((1 - F_d) base / pi + F_d D V) + m f_metal D V,  F_d = Schlick(0.04, v.h)
vec3 shading_brdf(vec3 base_color, float metallic, vec3 f_metal, float alpha, float nov, float nol, float noh,
                  float sin2_nh, float voh)
{
    float dv = ggx_d_cs(noh, sin2_nh, alpha) * ggx_v(nov, nol, alpha);
    float fd = fresnel_schlick(SHADING_DIELECTRIC_F0, voh);
    float kd = (1.0 - fd) * (1.0 / SHADING_PI), m = metallic, im = 1.0 - metallic;
    return im * (kd * base_color + fd * dv) + m * (f_metal * dv);
}

// The probe term: ((1 - m) Schlick(0.04, n.v) + m f_metal) L, f_metal = F(n.v).
vec3 shading_env(float metallic, vec3 f_metal, float nov, vec3 radiance)
{
    float fd = fresnel_schlick(SHADING_DIELECTRIC_F0, nov);
    float m = metallic, im = 1.0 - metallic;
    return (im * fd + m * f_metal) * radiance;
}

// The radiance-chain level of one lookup of a GGX lobe:
// clamp(0.5 log2(6 alpha^2 size^2), 0, levels - 1), 0 for a mirror.
float shading_probe_lod(float alpha, int size, int levels)
{
    float s = float(size);
    float x = 6.0 * alpha * alpha * s * s;
    if (!(x > 1.0) || size < 1 || levels < 1)
        return 0.0;
    return min(0.5 * log2(x), float(levels - 1));
}

// The level of a GGX-prefiltered chain for perceptual roughness r; the
// chain's roughness values are texel i of `roughness` (R32F, texelFetch).
// The one GLSL copy of the rule, twin of the one C copy
// bn_shading_specular_lodf (core/include/bn/bn_shading.h); common_glossy.glsl's
// glossy_prefiltered reads its levels here. Parity: test_parity_shading and
// test_parity_glossy's helpers, both against bn_shading_specular_lodf.
float shading_specular_lod(sampler1D roughness, int count, float r)
{
    if (count < 2)
        return 0.0;
    if (!(r > texelFetch(roughness, 0, 0).r))
        return 0.0;
    if (r >= texelFetch(roughness, count - 1, 0).r)
        return float(count - 1);
    int i = 0;
    while (i < count - 2 && r >= texelFetch(roughness, i + 1, 0).r)
        i++;
    float lo = texelFetch(roughness, i, 0).r, hi = texelFetch(roughness, i + 1, 0).r;
    float w = hi > lo ? (r - lo) / (hi - lo) : 0.0;
    return float(i) + w;
}

// Luminance of linear sRGB (Rec. 709 Y): 0.2126 R + 0.7152 G + 0.0722 B, the
// GLSL twin of core's bn_luminancef (bn_math.h; the same products summed
// left to right). The one GLSL copy: common_vpl.glsl's priority schemes weigh
// the VPLs by it.
float shading_luminance(vec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

#endif
