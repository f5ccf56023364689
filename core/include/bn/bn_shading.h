/* bn_shading.h: how the runtime shades a surface, in float: the BRDF mix of
 * core glTF with the BURNISH_metals Fresnel, the probe term under the
 * split-sum assumption, KHR_lights_punctual attenuation, and the mip level a
 * roughness reads from a probe. The C twins of shaders/common_shading.glsl
 * (bn_shading_Xf <-> shading_X: same parameters in the same order, same
 * constants, same branches); parity: tests/parity/test_parity_shading.c (table in
 * shaders/README.md).
 *
 * Normative: spec/BURNISH_metals/README.md#shading-a-metal:
 *   material = mix(dielectric_brdf, F_B(mu) specular_brdf(alpha), m),  mu = v.h
 * with core glTF's (glTF 2.0 Appendix B)
 *   dielectric_brdf = fresnel_mix(ior 1.5, diffuse_brdf(base), specular_brdf(alpha))
 *                   = (1 - F_d) base / pi + F_d D V,   F_d = Schlick(0.04, v.h)
 *   specular_brdf   = D V   (D = GGX, V = height-correlated Smith / (4 n.v n.l))
 * and, for probe lookups under the split-sum assumption, mu = n.v.
 *
 * Header-only: every function is static inline (as bn_fresnel.h's float
 * forms), so that the runtime's CPU twin render and the tests inline them.
 */
#ifndef BN_SHADING_H
#define BN_SHADING_H

#include <math.h>

#include "bn/bn_brdf.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_math.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The dielectric F0 of core glTF: ior 1.5, ((1.5 - 1) / (1.5 + 1))^2. */
#define BN_SHADING_DIELECTRIC_F0 0.04f
/* Floor of d^2 in the inverse-square law (a light at the shaded point
 * gives 1e8 x its intensity, not infinity). */
#define BN_SHADING_MIN_D2 1e-8f
/* KHR_lights_punctual's floor on cos(inner) - cos(outer). */
#define BN_SHADING_MIN_CONE 0.001f

/* KHR_lights_punctual range attenuation (README, "Range Property"):
 *   range > 0:  clamp(1 - (d / range)^4, 0, 1) / d^2
 *   range <= 0: 1 / d^2 (no range: the inverse-square law alone)
 * with d^2 floored at BN_SHADING_MIN_D2. */
static inline float bn_shading_range_attenuationf(float d, float range)
{
    float d2 = d * d;
    d2 = d2 > BN_SHADING_MIN_D2 ? d2 : BN_SHADING_MIN_D2;
    float w = 1.0f;
    if (range > 0.0f) {
        float x = d / range, x2 = x * x;
        w = 1.0f - x2 * x2;
        w = w > 0.0f ? w : 0.0f;
        w = w < 1.0f ? w : 1.0f;
    }
    return w / d2;
}

/* KHR_lights_punctual spot cone (README, "Inner and Outer Cone Angles"):
 *   scale = 1 / max(0.001, cos_inner - cos_outer),  offset = -cos_outer scale
 *   a = clamp(cos_angle scale + offset, 0, 1),      return a^2
 * cos_angle: the cosine between the spot's axis and the direction from the
 * light to the shaded point. */
static inline float bn_shading_spot_attenuationf(float cos_angle, float cos_outer, float cos_inner)
{
    float den = cos_inner - cos_outer;
    den = den > BN_SHADING_MIN_CONE ? den : BN_SHADING_MIN_CONE;
    float scale = 1.0f / den, offset = -cos_outer * scale;
    float a = cos_angle * scale + offset;
    a = a > 0.0f ? a : 0.0f;
    a = a < 1.0f ? a : 1.0f;
    return a * a;
}

/* The BRDF of one light direction (not yet times n.l): core glTF's mix of
 * the dielectric and the metal lobes by `metallic`, where the metal lobe's
 * Fresnel is f_metal = F(v.h) per channel: Schlick(baseColor) for core
 * materials, the fitted model F_B for BURNISH_metals ones.
 *   dv    = D(n.h, alpha) V(n.v, n.l, alpha), D from n.h and sin2_nh = |n x h|^2
 *           (bn_ggx_d_csf: no cancellation at a mirror-like peak)
 *   F_d   = Schlick(0.04, v.h)
 *   out_c = (1 - m) ((1 - F_d) base_c / pi + F_d dv) + m f_metal_c dv
 * alpha = bn_ggx_alphaf(roughness). */
static inline bn_vec3f bn_shading_brdff(bn_vec3f base_color, float metallic, bn_vec3f f_metal, float alpha, float nov,
                                        float nol, float noh, float sin2_nh, float voh)
{
    float dv = bn_ggx_d_csf(noh, sin2_nh, alpha) * bn_ggx_vf(nov, nol, alpha);
    float fd = bn_fresnel_schlick_f(BN_SHADING_DIELECTRIC_F0, voh);
    float kd = (1.0f - fd) * (1.0f / BN_PIf), m = metallic, im = 1.0f - metallic;
    bn_vec3f o;
    o.x = im * (kd * base_color.x + fd * dv) + m * (f_metal.x * dv);
    o.y = im * (kd * base_color.y + fd * dv) + m * (f_metal.y * dv);
    o.z = im * (kd * base_color.z + fd * dv) + m * (f_metal.z * dv);
    return o;
}

/* The probe term: radiance L seen in the reflection direction, weighted by
 * the same mix at mu = n.v (split sum; spec #shading-a-metal):
 *   out_c = ((1 - m) Schlick(0.04, n.v) + m f_metal_c) L_c
 * f_metal = F(n.v) per channel. The dielectric part's diffuse light from the
 * probe (Thesis III) is not part of this term. */
static inline bn_vec3f bn_shading_envf(float metallic, bn_vec3f f_metal, float nov, bn_vec3f radiance)
{
    float fd = bn_fresnel_schlick_f(BN_SHADING_DIELECTRIC_F0, nov);
    float m = metallic, im = 1.0f - metallic;
    bn_vec3f o;
    o.x = (im * fd + m * f_metal.x) * radiance.x;
    o.y = (im * fd + m * f_metal.y) * radiance.y;
    o.z = (im * fd + m * f_metal.z) * radiance.z;
    return o;
}

/* The level of a probe's radiance chain (level 0 of `size` texels, `levels`
 * levels) that one lookup of a GGX lobe of `alpha` reads: the level whose
 * texel solid angle matches the lobe's (Krivanek & Colbert 2008, filtered
 * importance sampling: lod = 0.5 log2(Omega_s / Omega_p), with one sample
 * for the whole lobe):
 *   Omega_p = 4 pi / (6 size^2)           (mean texel of level 0)
 *   Omega_s = 4 pi alpha^2                (1 / the reflected direction's pdf
 *                                          at the lobe's centre, D(1) / 4)
 *   lod     = clamp(0.5 log2(6 alpha^2 size^2), 0, levels - 1)
 * 0 where 6 alpha^2 size^2 <= 1 (a mirror: level 0), and for size or
 * levels < 1. */
static inline float bn_shading_probe_lodf(float alpha, int size, int levels)
{
    float s = (float)size;
    float x = 6.0f * alpha * alpha * s * s;
    if (!(x > 1.0f) || size < 1 || levels < 1)
        return 0.0f;
    float lod = 0.5f * log2f(x), hi = (float)(levels - 1);
    return lod < hi ? lod : hi;
}

/* The level of a GGX-prefiltered chain (spec #the-specular-chain) for
 * perceptual roughness r: the chain's levels hold roughness[0 .. count-1],
 * strictly increasing; r between two of them interpolates linearly:
 *   r <= roughness[0]         -> 0
 *   r >= roughness[count - 1] -> count - 1
 *   else i + (r - roughness[i]) / (roughness[i+1] - roughness[i]),
 *        roughness[i] <= r < roughness[i+1]
 * count < 2 or no table gives 0. (GLSL: the roughness values are a sampler1D read
 * with texelFetch, as fresnel_lut's table.) */
static inline float bn_shading_specular_lodf(const float *roughness, int count, float r)
{
    if (count < 2 || !roughness)
        return 0.0f;
    if (!(r > roughness[0]))
        return 0.0f;
    if (r >= roughness[count - 1])
        return (float)(count - 1);
    int i = 0;
    while (i < count - 2 && r >= roughness[i + 1])
        i++;
    float lo = roughness[i], hi = roughness[i + 1];
    float w = hi > lo ? (r - lo) / (hi - lo) : 0.0f;
    return (float)i + w;
}

#ifdef __cplusplus
}
#endif
#endif
