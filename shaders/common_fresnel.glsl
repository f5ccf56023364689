// common_fresnel.glsl: Fresnel reflectance of metals, the GLSL twins of the
// float forms in core/include/bn/bn_fresnel.h (bn_fresnel_X_f <-> fresnel_X:
// same parameters in the same order, same constants, same clamps).
// Normative formulas: spec/BURNISH_metals/README.md#fresnel-models.
// Parity: tests/parity/test_parity.c (table in shaders/README.md).
//
// mu = cos(theta) between the incident direction and the normal (the half
// vector in microfacet use); n + i k the complex index of the metal.
//
// Ranges, as in C:
//   - mu is clamped to [0, 1];
//   - the exact forms clamp n to [1e-6, 1e8] (NaN -> 1) and k to [0, 1e8];
//   - schlick, lazanyi, rational clamp their result to [0, max(1, F0)],
//     f82tint to [0, 1]; the lut is not clamped.
//
// NaN: the C code maps a NaN mu to 0 (grazing, F = 1) with comparisons.
// GLSL leaves NaN undefined (GLSL 4.50 section 4.7.1: operations on NaN need
// not return NaN; min/max/clamp with a NaN operand return either operand),
// so these functions use clamp(), which is equal to the C for every finite
// input, and promise nothing for NaN. What llvmpipe does with NaN and with
// denormals (flushed to zero) is measured by tests/parity/test_parity.c and
// recorded in shaders/README.md. Explicit isnan/isinf tests stand where C
// gives NaN a meaning other than a clamp bound (n -> 1, a lazanyi weight);
// a driver that assumes no NaN may compile them away.

#ifndef COMMON_FRESNEL_GLSL
#define COMMON_FRESNEL_GLSL

// The rational model's dip exponent, a constant of the C build
// (bn_fresnel.h BN_RATIONAL_DIP_EXP). The runtime injects the C value as a
// define; the default here is C's default.
#ifndef BN_RATIONAL_DIP_EXP
#define BN_RATIONAL_DIP_EXP 3
#endif

float fresnel__clamp_mu(float mu) { return clamp(mu, 0.0, 1.0); }

// [0, max(1, f0)]: F0 may exceed 1 (gold's red, out of the sRGB gamut).
float fresnel__clamp_out(float F, float f0) { return clamp(F, 0.0, max(1.0, f0)); }

float fresnel__sane_n(float n) { return isnan(n) ? 1.0 : clamp(n, 1e-6, 1e8); }
float fresnel__sane_k(float k) { return clamp(k, 0.0, 1e8); }

float fresnel__dip_pow(float x, float x2)
{
#if BN_RATIONAL_DIP_EXP == 1
    return x;
#elif BN_RATIONAL_DIP_EXP == 2
    return x2;
#elif BN_RATIONAL_DIP_EXP == 3
    return x2 * x;
#elif BN_RATIONAL_DIP_EXP == 4
    return x2 * x2;
#elif BN_RATIONAL_DIP_EXP == 5
    return x2 * x2 * x;
#else
    return x2 * x2 * x2;
#endif
}

// Exact unpolarized conductor Fresnel in real arithmetic (docs/methods.md §1.1;
// Lagarde, "Memo on Fresnel equations"). With s^2 = 1 - mu^2:
//   t0 = n^2 - k^2 - s^2,  A = sqrt(t0^2 + 4 n^2 k^2),  a = sqrt((A + t0) / 2)
//   Rs = (A + mu^2 - 2 a mu) / (A + mu^2 + 2 a mu)
//   Rp = Rs (mu^2 A + s^4 - 2 a mu s^2) / (mu^2 A + s^4 + 2 a mu s^2)
//   F  = (Rs + Rp) / 2
// Where t0 < 0, a = sqrt(2) n k / sqrt(A - t0) avoids the cancellation in A + t0.
float fresnel_conductor(float n, float k, float mu)
{
    n = fresnel__sane_n(n);
    k = fresnel__sane_k(k);
    mu = fresnel__clamp_mu(mu);
    float mu2 = mu * mu, s2 = 1.0 - mu2;
    float t0 = n * n - k * k - s2;
    float A = sqrt(t0 * t0 + 4.0 * n * n * k * k);
    float a = t0 >= 0.0 ? sqrt((A + t0) * 0.5) : (n * k * 1.41421356237309504880) / sqrt(A - t0);
    float rs_num = A + mu2 - 2.0 * a * mu, rs_den = A + mu2 + 2.0 * a * mu;
    if (!(rs_den > 0.0))
        return 1.0; // n = 1, k = 0 at grazing: the limit is total reflection
    float Rs = rs_num / rs_den;
    float p_num = mu2 * A + s2 * s2 - 2.0 * a * mu * s2;
    float p_den = mu2 * A + s2 * s2 + 2.0 * a * mu * s2;
    float Rp = p_den > 0.0 ? Rs * (p_num / p_den) : Rs;
    float F = (Rs + Rp) * 0.5;
    return clamp(F, 0.0, 1.0);
}

// Normal-incidence reflectance F0 = ((n-1)^2 + k^2) / ((n+1)^2 + k^2).
float fresnel_f0(float n, float k)
{
    n = fresnel__sane_n(n);
    k = fresnel__sane_k(k);
    float k2 = k * k;
    return ((n - 1.0) * (n - 1.0) + k2) / ((n + 1.0) * (n + 1.0) + k2);
}

// Schlick 1994: F0 + (1 - F0)(1 - mu)^5.
float fresnel_schlick(float f0, float mu)
{
    float x = 1.0 - fresnel__clamp_mu(mu), x2 = x * x;
    return fresnel__clamp_out(f0 + (1.0 - f0) * (x2 * x2 * x), f0);
}

// Lazanyi & Szirmay-Kalos 2005: Schlick - a mu (1 - mu)^alpha. The correction
// is 0 unless alpha > 0 and a is finite (C tests a - a == 0, which a GLSL
// compiler may fold to true; isnan/isinf say the same for finite a).
float fresnel_lazanyi(float f0, float a, float alpha, float mu)
{
    mu = fresnel__clamp_mu(mu);
    float x = 1.0 - mu, x2 = x * x;
    // 0^alpha is 0 for alpha > 0 (the C twin masks mu = 1 the same way; its
    // power is exp2(alpha log2 x) from bn_fastmath.h); GLSL's pow is also
    // exp2(alpha log2 x) on most hardware, so x = 0 is taken out explicitly.
    float corr = (alpha > 0.0 && !isnan(a) && !isinf(a)) ? a * mu * (x > 0.0 ? pow(x, alpha) : 0.0) : 0.0;
    return fresnel__clamp_out(f0 + (1.0 - f0) * (x2 * x2 * x) - corr, f0);
}

// OpenPBR's F82-tint (Hoffman 2019): Lazanyi with alpha = 6 and
// b = F_S(1/7)(1 - tint) / ((1/7)(6/7)^6) = F_S(1/7)(1 - tint) 7^7 / 6^6;
// clamped to [0, 1] as OpenPBR specifies.
float fresnel_f82tint(float f0, float tint, float mu)
{
    mu = fresnel__clamp_mu(mu);
    const float xb5 = 0.46266436;           // (6/7)^5
    const float inv_g = 17.651384602194787;  // 7^7 / 6^6 (bn_fresnel.h BN_F82_INV_G)
    float s_bar = f0 + (1.0 - f0) * xb5;
    float b = s_bar * (1.0 - tint) * inv_g;
    float x = 1.0 - mu, x2 = x * x, x5 = x2 * x2 * x;
    return fresnel__clamp_out(f0 + (1.0 - f0) * x5 - b * mu * x5 * x, 1.0);
}

// burnish's rational model: with A1 = 1 + t mu^2, A2 = t + mu^2,
// n = (1 + t)(1 - f0) / (2 (1 + f0)), B = 2 n mu:
//   F = (A1 A2 - B^2) / ((A1 + B)(A2 + B)) - a mu (1 - mu)^BN_RATIONAL_DIP_EXP
float fresnel_rational(float f0, float t, float a, float mu)
{
    mu = fresnel__clamp_mu(mu);
    t = max(t, 0.0);
    a = isnan(a) ? 0.0 : a;
    float n = (1.0 + t) * (1.0 - f0) / (2.0 * (1.0 + f0));
    float m2 = mu * mu, a1 = 1.0 + t * m2, a2 = t + m2, b = 2.0 * n * mu;
    float den = (a1 + b) * (a2 + b);
    if (!(den > 0.0))
        return fresnel__clamp_out(1.0, f0);
    float x = 1.0 - mu, x2 = x * x;
    return fresnel__clamp_out((a1 * a2 - b * b) / den - a * mu * fresnel__dip_pow(x, x2), f0);
}

// The lut model: node i of `size` holds F at mu_i = (i / (size - 1))^2,
// interpolated linearly in sqrt(mu):
//   u = sqrt(mu)(size - 1),  i = min(floor(u), size - 2),  F = lut[i] + (lut[i+1] - lut[i])(u - i)
// The table is a 1D texture of `size` texels holding (F_R, F_G, F_B), one
// texel per node, read with texelFetch (no filtering, no sampler state):
// hardware linear filtering would round its weights (8 bits on many GPUs)
// and miss the C by up to 1/512 of a step. The C twin bn_fresnel_lut_f takes
// one channel's array; this returns the three channels at once.
vec3 fresnel_lut(sampler1D lut, int size, float mu)
{
    if (size < 2)
        return size == 1 ? texelFetch(lut, 0, 0).rgb : vec3(1.0);
    float u = sqrt(fresnel__clamp_mu(mu)) * float(size - 1);
    int i = min(int(u), size - 2);
    float t = u - float(i);
    vec3 a = texelFetch(lut, i, 0).rgb, b = texelFetch(lut, i + 1, 0).rgb;
    return a + (b - a) * t;
}

#endif
