// common_brdf.glsl: the GGX (Trowbridge-Reitz) microfacet core, the GLSL
// twins of the float forms in core/include/bn/bn_brdf.h (bn_ggx_Xf <-> ggx_X,
// bn_radical_inverse2 <-> radical_inverse2): same parameters in the same
// order, same constants, same branches. Formulas and their sources are in
// bn_brdf.h; each function here cites its equation. Spec:
// spec/BURNISH_metals/README.md#shading-a-metal (core's GGX BRDF, alpha =
// roughness^2) and #the-specular-chain (GGX prefiltering).
// Parity: tests/parity/test_parity.c (table in shaders/README.md).
//
// Conventions: directions in the local shading frame, z = the normal; mu a
// cosine; v and l point away from the surface; alpha = roughness^2 >=
// GGX_MIN_ALPHA (ggx_alpha applies both).

#ifndef COMMON_BRDF_GLSL
#define COMMON_BRDF_GLSL

const float BRDF_PI = 3.14159265358979323846;
// bn_brdf.h BN_GGX_MIN_ALPHA (Filament's MIN_ROUGHNESS squared).
const float GGX_MIN_ALPHA = 0.002;

// alpha = max(roughness^2, GGX_MIN_ALPHA), roughness clamped to [0, 1]
// (Burley 2012; glTF 2.0 core).
float ggx_alpha(float roughness)
{
    float r = clamp(roughness, 0.0, 1.0);
    return max(r * r, GGX_MIN_ALPHA);
}

// D(n.h) = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2); 0 for n.h <= 0
// (Walter et al. 2007, eq. 33).
float ggx_d(float noh, float alpha)
{
    float a2 = alpha * alpha;
    float f = noh * noh * (a2 - 1.0) + 1.0;
    return noh > 0.0 ? a2 / (BRDF_PI * f * f) : 0.0;
}

// D from the cosine and sin2 = |n x h|^2: alpha^2 / (pi (alpha^2 (n.h)^2 +
// sin2)^2), ggx_d without its cancellation near the peak (bn_brdf.h
// bn_ggx_d_csf); 0 for n.h <= 0.
float ggx_d_cs(float noh, float sin2, float alpha)
{
    float a2 = alpha * alpha;
    float f = a2 * (noh * noh) + sin2;
    return noh > 0.0 ? a2 / (BRDF_PI * f * f) : 0.0;
}

// |n x h|^2 (bn_ggx_sin2f).
float ggx_sin2(vec3 n, vec3 h)
{
    vec3 c = cross(n, h);
    return dot(c, c);
}

// Smith Lambda(mu) = (-1 + sqrt(1 + alpha^2 (1 - mu^2) / mu^2)) / 2
// (Heitz 2014, eq. 72); mu^2 is kept >= 1e-8 so that grazing gives a large
// finite Lambda.
float ggx_lambda(float mu, float alpha)
{
    float m2 = max(mu * mu, 1e-8);
    return 0.5 * (-1.0 + sqrt(1.0 + alpha * alpha * (1.0 - m2) / m2));
}

// G1 = 1 / (1 + Lambda); 0 for mu <= 0.
float ggx_g1(float mu, float alpha)
{
    return mu > 0.0 ? 1.0 / (1.0 + ggx_lambda(mu, alpha)) : 0.0;
}

// Height-correlated G2 = 1 / (1 + Lambda(n.v) + Lambda(n.l)) (Heitz 2014,
// eq. 99); 0 unless nov, nol > 0.
float ggx_g2(float nov, float nol, float alpha)
{
    float g = 1.0 / (1.0 + ggx_lambda(nov, alpha) + ggx_lambda(nol, alpha));
    return (nov > 0.0 && nol > 0.0) ? g : 0.0;
}

// V = G2 / (4 nov nol)
//   = 0.5 / (nol sqrt(nov^2 (1 - a2) + a2) + nov sqrt(nol^2 (1 - a2) + a2))
// (Lagarde & de Rousiers 2014); 0 unless nov, nol > 0.
float ggx_v(float nov, float nol, float alpha)
{
    float a2 = alpha * alpha;
    float gv = nol * sqrt(nov * nov * (1.0 - a2) + a2);
    float gl = nov * sqrt(nol * nol * (1.0 - a2) + a2);
    return (nov > 0.0 && nol > 0.0) ? 0.5 / (gv + gl) : 0.0;
}

// NDF sampling (Walter et al. 2007, eqs. 35-36): h with pdf D(h)(n.h) from
// u1, u2 in [0, 1): cos^2 theta = (1 - u1) / (1 + (alpha^2 - 1) u1), phi = 2 pi u2.
vec3 ggx_sample_ndf(float u1, float u2, float alpha)
{
    float a2 = alpha * alpha;
    float c2 = (1.0 - u1) / (1.0 + (a2 - 1.0) * u1);
    float c = sqrt(clamp(c2, 0.0, 1.0)), s = sqrt(clamp(1.0 - c2, 0.0, 1.0));
    float phi = 2.0 * BRDF_PI * u2;
    return vec3(s * cos(phi), s * sin(phi), c);
}

// The unit vector of a (zero stays zero), as bn_norm3f.
vec3 brdf__norm3(vec3 a)
{
    float l = sqrt(dot(a, a));
    return l > 0.0 ? a * (1.0 / l) : a;
}

// VNDF sampling (Heitz 2018, "Sampling the GGX Distribution of Visible
// Normals", JCGT 7(4), listing 1, isotropic): v unit with v.z > 0; returns a
// unit microfacet normal h with v.h >= 0, pdf G1(v) max(0, v.h) D(h) / v.z.
vec3 ggx_sample_vndf(vec3 v, float alpha, float u1, float u2)
{
    // 1. stretch v into the hemisphere configuration (alpha = 1)
    vec3 vh = brdf__norm3(vec3(alpha * v.x, alpha * v.y, v.z));
    // 2. an orthonormal basis (T1, T2, Vh)
    float lensq = vh.x * vh.x + vh.y * vh.y;
    float inv = lensq > 0.0 ? 1.0 / sqrt(lensq) : 0.0;
    vec3 t1v = lensq > 0.0 ? vec3(-vh.y * inv, vh.x * inv, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 t2v = cross(vh, t1v);
    // 3. a uniform point on the disk, warped onto the visible half
    float r = sqrt(u1), phi = 2.0 * BRDF_PI * u2;
    float t1 = r * cos(phi), t2 = r * sin(phi);
    float s = 0.5 * (1.0 + vh.z);
    t2 = (1.0 - s) * sqrt(1.0 - t1 * t1) + s * t2;
    // 4. lift onto the hemisphere
    float tz2 = 1.0 - t1 * t1 - t2 * t2;
    float tz = sqrt(tz2 > 0.0 ? tz2 : 0.0);
    vec3 nh = t1 * t1v + t2 * t2v + tz * vh;
    // 5. unstretch
    return brdf__norm3(vec3(alpha * nh.x, alpha * nh.y, nh.z > 0.0 ? nh.z : 0.0));
}

// Radical inverse of i in base 2 (van der Corput), in [0, 1): the bits of i
// mirrored, times 2^-32. C returns the exact double; this is its float rounding.
float radical_inverse2(uint i)
{
    return float(bitfieldReverse(i)) * 2.3283064365386963e-10;
}

#endif
