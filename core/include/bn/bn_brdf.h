/* bn_brdf.h: the GGX (Trowbridge-Reitz) microfacet core shared by the baker
 * (prefiltering, reference integrators) and, as C twins, by the runtime's
 * future shaders/common_brdf.glsl. Every function is branch-light and named as
 * its GLSL twin will be (bn_ggx_d <-> ggx_d, ...). Double is the reference;
 * the float forms (suffix f) are what the GPU computes.
 *
 * Conventions: all directions in the local shading frame, z = the normal n;
 * mu = n.v (or n.l, n.h) is a cosine; v and l point away from the surface.
 * alpha is GGX's width parameter; roughness is the glTF / perceptual one:
 *
 *   alpha = roughness^2                      (Burley 2012; glTF 2.0 core)
 *   alpha >= BN_GGX_MIN_ALPHA                 (see below)
 *
 * Formulas and their sources:
 *
 *   D(h)  = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2)
 *           Walter, Marschner, Li, Torrance 2007, "Microfacet Models for
 *           Refraction through Rough Surfaces", EGSR, eq. 33 (Trowbridge &
 *           Reitz 1975). Normalized in the projected sense:
 *           integral of D(h) (n.h) dw_h over the hemisphere = 1.
 *
 *   Lambda(mu) = (-1 + sqrt(1 + alpha^2 (1 - mu^2) / mu^2)) / 2
 *   G1(v)      = 1 / (1 + Lambda(n.v))
 *   G2(v, l)   = 1 / (1 + Lambda(n.v) + Lambda(n.l))   (height-correlated)
 *           Heitz 2014, "Understanding the Masking-Shadowing Function in
 *           Microfacet-Based BRDFs", JCGT 3(2), eq. 72 (Lambda for GGX) and
 *           eq. 99 (the height-correlated form).
 *
 *   V(v, l) = G2 / (4 (n.v)(n.l))
 *           = 0.5 / ((n.l) sqrt((n.v)^2 (1 - a2) + a2) + (n.v) sqrt((n.l)^2 (1 - a2) + a2))
 *           the same G2 rearranged without tan (a2 = alpha^2; as in Filament's
 *           V_SmithGGXCorrelated, Lagarde & de Rousiers 2014).
 *
 *   NDF sampling: h with pdf D(h)(n.h):  cos^2 theta_h = (1 - u1) / (1 + (alpha^2 - 1) u1),
 *           phi = 2 pi u2 (Walter et al. 2007, eqs. 35-36); l = reflect(-v, h)
 *           has pdf D(h)(n.h) / (4 (v.h)). With n = v (the split-sum
 *           assumption, Karis 2013) the weight of a sample in the normalized
 *           estimator of  int L D max(0, n.l) dw / int D max(0, n.l) dw  is
 *           max(0, n.l) (Karis 2013, "Real Shading in Unreal Engine 4",
 *           SIGGRAPH course notes, "Image Based Lighting").
 *
 *   VNDF sampling: Heitz 2018, "Sampling the GGX Distribution of Visible
 *           Normals", JCGT 7(4), listing 1 (the isotropic case here): h with
 *           pdf D_v(h) = G1(v) max(0, v.h) D(h) / (n.v); l = reflect(-v, h)
 *           has pdf D_v(h) / (4 (v.h)) = G1(v) D(h) / (4 (n.v)).
 *
 *   Split-sum DFG (Karis 2013): for Schlick's F = F0 + (1 - F0)(1 - v.h)^5,
 *           int f (n.l) dw = F0 scale + bias with
 *           scale = int (1 - Fc) f1 (n.l) dw, bias = int Fc f1 (n.l) dw,
 *           Fc = (1 - v.h)^5, f1 the BRDF with F = 1; E(mu) = scale + bias is
 *           the single-scattering directional albedo (F = 1), <= 1.
 *           Computed here by VNDF sampling, whose estimator is G2/G1(v) per
 *           sample, on a Hammersley point set (deterministic quasi-Monte-Carlo).
 */
#ifndef BN_BRDF_H
#define BN_BRDF_H

#include "bn/bn_math.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The smallest alpha the functions accept (alpha = 0.002, roughness 0.0447,
 * Filament's MIN_ROUGHNESS): D's peak 1 / (pi alpha^2) = 8e4 stays far from
 * float overflow even squared in a shader, and the lobe (about alpha radians
 * wide) is below a texel of any probe the baker writes (>= 0.006 rad).
 * Roughness 0 (a mirror) is handled by callers as a special case. */
#define BN_GGX_MIN_ALPHA 0.002

/* alpha = max(roughness^2, BN_GGX_MIN_ALPHA), roughness clamped to [0, 1]. */
double bn_ggx_alpha(double roughness);
float bn_ggx_alphaf(float roughness);
/* The inverse: sqrt(alpha) (alpha clamped to [BN_GGX_MIN_ALPHA, 1]). */
double bn_ggx_roughness(double alpha);

/* D(n.h): the NDF; noh = n.h (values <= 0 give 0). */
double bn_ggx_d(double noh, double alpha);
float bn_ggx_df(float noh, float alpha);
/* D from the cosine and the squared sine of the angle between n and h:
 *   D = alpha^2 / (pi (alpha^2 (n.h)^2 + sin2)^2),  sin2 = |n x h|^2,
 * the same function as bn_ggx_d where (n.h)^2 + sin2 = 1, written without
 * the cancellation of (n.h)^2 (alpha^2 - 1) + 1: near the peak of a mirror-
 * like lobe 1 - (n.h)^2 ~ alpha^2 (6e-6 at the minimum alpha) is below the
 * float spacing of (n.h)^2 near 1 (6e-8, i.e. 1 % of it), while a sine from
 * the cross product keeps its relative precision. Both terms are >= 0: a few
 * ulp relative in float. Used where n and h are at hand (the lights, the
 * VPLs); noh <= 0 gives 0. */
double bn_ggx_d_cs(double noh, double sin2, double alpha);
float bn_ggx_d_csf(float noh, float sin2, float alpha);
/* |n x h|^2, the sin2 of bn_ggx_d_csf for unit n and h. */
float bn_ggx_sin2f(bn_vec3f n, bn_vec3f h);

/* Smith Lambda(mu) for GGX; mu = n.v in (0, 1] (mu <= 0 gives a huge value). */
double bn_ggx_lambda(double mu, double alpha);
float bn_ggx_lambdaf(float mu, float alpha);
/* G1 = 1 / (1 + Lambda). */
double bn_ggx_g1(double mu, double alpha);
float bn_ggx_g1f(float mu, float alpha);
/* Height-correlated G2(v, l); nov, nol > 0 (else 0). */
double bn_ggx_g2(double nov, double nol, double alpha);
float bn_ggx_g2f(float nov, float nol, float alpha);
/* V = G2 / (4 nov nol) without the division (0 where nov or nol <= 0). */
double bn_ggx_v(double nov, double nol, double alpha);
float bn_ggx_vf(float nov, float nol, float alpha);

/* NDF sampling: a microfacet normal h (local frame) from u1, u2 in [0, 1),
 * with pdf D(h)(n.h) over solid angle of h. */
bn_vec3d bn_ggx_sample_ndf(double u1, double u2, double alpha);
bn_vec3f bn_ggx_sample_ndff(float u1, float u2, float alpha);
/* pdf over solid angle of l = reflect(-v, h) when h is NDF-sampled:
 * D(n.h)(n.h) / (4 (v.h)). */
double bn_ggx_pdf_ndf_l(double noh, double voh, double alpha);

/* VNDF sampling (Heitz 2018): v in the local frame (unit, v.z > 0); returns
 * a unit microfacet normal h with v.h >= 0. */
bn_vec3d bn_ggx_sample_vndf(bn_vec3d v, double alpha, double u1, double u2);
bn_vec3f bn_ggx_sample_vndff(bn_vec3f v, float alpha, float u1, float u2);
/* pdf over solid angle of h for VNDF sampling: G1(v) max(0, v.h) D(h) / v.z. */
double bn_ggx_pdf_vndf(bn_vec3d v, bn_vec3d h, double alpha);
/* pdf over solid angle of l = reflect(-v, h): G1(v) D(h) / (4 v.z). */
double bn_ggx_pdf_vndf_l(bn_vec3d v, bn_vec3d h, double alpha);

/* Directional albedo and split-sum DFG at one point (mu = n.v in (0, 1],
 * roughness in [0, 1]) by `samples` VNDF samples on a Hammersley set
 * (samples >= 1). Any output may be NULL. e = scale + bias.
 * Accuracy, the largest |error| of scale or bias over the 32 x 32 grid of
 * bn_ggx_dfg_table against 2^18 samples: 2.8e-3 at 256 samples, 8.2e-4 at
 * 1024 (BN_GGX_DFG_SAMPLES), 3.1e-4 at 4096, 1.7e-4 at 8192; the worst
 * points are grazing (mu < 0.11) and smooth (roughness < 0.21), where the
 * horizon cuts the lobe. tests/unit/unit_brdf.c checks <= 1e-3 on an 8 x 8 grid. */
#define BN_GGX_DFG_SAMPLES 1024
void bn_ggx_dfg(double mu, double roughness, int samples, double *e, double *scale, double *bias);

/* A table of the above on a grid: entry (r, m) at out[(r * n + m) * 2 + {0, 1}]
 * = {scale, bias} at mu = (m + 0.5) / n and roughness = (r + 0.5) / n (texel
 * centres, as a GPU LUT is addressed). n >= 1; out holds 2 n^2 floats. */
void bn_ggx_dfg_table(int n, int samples, float *out);
/* Bilinear lookup in such a table (clamped to the edge texels), the way
 * texture(lut, vec2(mu, roughness)) reads it. */
void bn_ggx_dfg_lookup(const float *table, int n, double mu, double roughness, double *scale, double *bias);

/* Radical inverse of i in base 2 (van der Corput), in [0, 1). */
static inline double bn_radical_inverse2(unsigned i)
{
    i = (i << 16u) | (i >> 16u);
    i = ((i & 0x55555555u) << 1u) | ((i & 0xAAAAAAAAu) >> 1u);
    i = ((i & 0x33333333u) << 2u) | ((i & 0xCCCCCCCCu) >> 2u);
    i = ((i & 0x0F0F0F0Fu) << 4u) | ((i & 0xF0F0F0F0u) >> 4u);
    i = ((i & 0x00FF00FFu) << 8u) | ((i & 0xFF00FF00u) >> 8u);
    return (double)i * (1.0 / 4294967296.0);
}

#ifdef __cplusplus
}
#endif
#endif
