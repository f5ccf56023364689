/* bn_reflect.h: localized reflections from a probe (Thesis II): approximate
 * ray tracing in a distance cube map (a "distance impostor"), and the two
 * baselines it is measured against, classical environment mapping and box
 * projection. The float functions are the C twins of shaders/common_reflect.glsl
 * (bn_reflect_X[f] <-> reflect_X, bn_reflect_hitf <-> reflect_hit); parity:
 * tests/parity/test_parity_reflect.c, accuracy: tests/unit/unit_reflect.c.
 *
 * Normative data: spec/BURNISH_metals/README.md#probe-images (layout),
 * #distance (distance = Euclidean distance from the probe position o along the
 * texel-centre direction; exactly `far` where the ray escapes or sees the sky),
 * #influence-box (the proxy of box projection).
 *
 * Based on:
 *   Szirmay-Kalos, Aszodi, Lazanyi, Premecz, "Approximate Ray-Tracing on the
 *     GPU with Distance Impostors", Computer Graphics Forum 24(3), 2005;
 *   Umenhoffer, Patow, Szirmay-Kalos, "Robust Multiple Specular Reflections
 *     and Refractions", GPU Gems 3, ch. 17, 2007 (linear + secant search);
 *   Lagarde & Zanuttini, "Local Image-based Lighting With Parallax-corrected
 *     Cubemap", SIGGRAPH 2012 (box projection).
 * (docs/methods.md §2 the distance impostor, §5 box projection.)
 *
 * ---- The sampler ------------------------------------------------------------
 *
 * bn_reflect_sampler reads one level of a bn_cube_chain (bn_exr.h layout:
 * texel (face f, row j, column i) at (f s + j) s + i; faces in GL target
 * order) the way GL samples a samplerCube with textureLod(map, dir, 0) whose
 * faces were uploaded as-is with glTexImage2D:
 *   - face and (s, t): bn_cube_face_st_from_dirf (GL 4.5 Table 8.19; a zero
 *     or NaN direction reads the centre of +X);
 *   - BN_REFLECT_NEAREST (GL_NEAREST): texel (floor(s N), floor(t N)),
 *     clamped to the face;
 *   - BN_REFLECT_BILINEAR (GL_LINEAR with GL_TEXTURE_CUBE_MAP_SEAMLESS):
 *     u = s N - 1/2, v = t N - 1/2, i0 = floor(u), j0 = floor(v),
 *     a = u - i0, b = v - j0; the four texels (i0 + {0,1}, j0 + {0,1}) with
 *     weights (1-a)(1-b), a(1-b), (1-a)b, ab. A texel beyond one edge of the
 *     face is the texel of the adjacent face that contains the direction of
 *     its virtual centre (bn_cube_dir_from_face_st at s = (i + 1/2)/N beyond
 *     [0, 1], then bn_cube_texel_from_dir); a texel beyond two edges (the
 *     cube's corner) is the mean of the three texels that meet at that corner
 *     (the method GL 4.5 section 8.13.1 recommends and leaves free; llvmpipe
 *     averages the three, tests/parity/test_cube_convention.c). Weights are
 *     float, as llvmpipe computes them for float textures; GPUs with 8-bit
 *     filter weights differ by up to 1/512 of a texel step.
 * Both read the radiance (R, G, B) and the distance channel; a level without
 * distance reads distance 0 (empty). No mip selection: the level is chosen by
 * the caller (GL: bind that level as the base level, or upload one level).
 *
 * ---- Conventions of the reflection functions ---------------------------------
 *
 * World space throughout: x the shaded point, R the reflection direction
 * (normalized inside; zero or non-finite R is a bad input), o the probe
 * position. Cube-map space is world space translated by -o (the cube's axes
 * are the world axes). Every function returns finite values for any input.
 *
 * (a) Classical environment mapping: radiance(R), exact only at x = o.
 *
 * (b) Box projection (Lagarde & Zanuttini 2012) against the proxy box
 *     [bmin, bmax] (the probe's influence box):
 *         t_i = ((R_i > 0 ? bmax_i : bmin_i) - x_i) / R_i   for R_i != 0
 *         d   = min_i t_i,   H = x + d R,   lookup direction H - o.
 *     Guards: an axis with R_i == 0 is skipped (the ray never leaves through
 *     its planes; this removes the 0/0 of x on such a plane); x outside the
 *     box (or non-finite) falls back to direction R (flag OUTSIDE); H == o
 *     (o on the box's surface) falls back to R.
 *
 * (c) The distance-impostor search. With l = x - o (cube-map space), R unit,
 *     the ray p(d) = l + R d and dist(p) the distance read in direction p,
 *         q(d) = |p(d)| / dist(p(d))      < 1: p is in front of the surface
 *                                          (undershoot), >= 1: behind (overshoot).
 *     A hit is a root of q(d) = 1.
 *
 *     1. Linear search (2007): a = |l|, s = l / a,
 *            n  = clamp(int((1 - s.R) / 2 * lin_max), max(lin_min, 1), BN_REFLECT_MAX_LIN)
 *            t_k = T0 + k (1 - T0) / n,  k = 0 .. n-1   (T0 = BN_REFLECT_T0)
 *            d_k = a t_k / (1 - t_k)
 *        The map t in [0, 1) -> d in [0, inf) makes the steps about equal in
 *        the angle seen from o; rays heading away from o (s.R -> 1, grazing
 *        the view from o) get the fewest steps, rays through o the most.
 *        The bracket is the first pair of consecutive valid samples
 *        k-1, k with q_{k-1} < 1 <= q_k. A sample whose texel is empty
 *        (distance <= 0 or NaN) restarts the bracket (2007). A sample on a sky
 *        texel (distance >= far) with |p| >= far has escaped: the search stops
 *        (flag SKY). (2007 keeps the last undershoot and last overshoot seen,
 *        so an overshoot before any undershoot could pair with a later
 *        undershoot; requiring consecutive samples removes that.)
 *     2. Secant refinement (2005/2007) on the bracket [d_l, d_p]:
 *            d_new = d_l + (d_p - d_l) (1 - q_l) / (q_p - q_l)
 *        and the sample at d_new replaces the end of its sign; |q - 1| <=
 *        BN_REFLECT_SECANT_EPS stops (converged: a relative depth error of
 *        1e-5, far below a texel, and no exact float test: 2007's q == 1 on
 *        half floats was fragile, and between two float implementations it
 *        decides differently for most converged rays, so the fetch counts
 *        would differ).
 *        secant_steps estimates; each but the last reads the map once to
 *        refine the bracket, the last is the result (as 2007, whose final
 *        read was never used). secant_steps = 0 returns d_p (as 2007).
 *        Guards: q_p - q_l > 0 (true for a valid bracket, kept against
 *        rounding), the fraction clamped to [0, 1] (the estimate stays in the
 *        bracket), an empty texel at d_new stops with d_new (flag GUARDED).
 *     3. End bracket (the default; BN_REFLECT_OPT_2007 turns it off): when
 *        the linear search ends on an undershoot, the hit lies beyond the
 *        last sample, d_{n-1} = a (n / (1 - T0) - 1): short of the walls for x
 *        near o (a = 0.1 with n = 10 reaches 0.91). 2007 then has no hit. Here
 *        the bracket is closed at t = 1 with the classical distance
 *        D_R = dist(R) (one read): h(t) = (1 - t)(q - 1) is finite up to
 *        t = 1, where h(1) = a / D_R > 0, and secant steps in t,
 *            t_new = t_l - h_l (1 - t_l) / (h_p - h_l),   h_p = h(1),
 *        are exact for a planar surface, as the steps in d are (on a plane
 *        n.y = c, q = n.p / c is affine in d, so h is affine in t). Once a
 *        new sample overshoots, the bracket is finite and the steps go on in
 *        d. Guards as in 2 (h_p - h_l > 0; t_new < 1). With no secant step the
 *        result is the end itself: the classical lookup (FALLBACK | END).
 *        Its one extra read, D_R, is the read 2007's fallback makes anyway,
 *        and it turns 2007's fallbacks (the hit beyond the last sample, most
 *        often for x near o) into hits; this, the classical estimate used as
 *        the search's last guess, is the default. tests/unit/unit_reflect.c
 *        checks that it is never worse on average than 2007 in any setting
 *        of its table. Chosen by measurement:
 *        docs/BENCHMARKS.md#design-reflect-end-bracket.
 *     4. Result (flag FOUND, with END, GUARDED): hit = x + R d, lookup
 *        direction hit - o, radiance read there.
 *     Fallback to classical (flag FALLBACK, with AT_ORIGIN, NO_BRACKET, SKY
 *     or END saying why; radiance(R), hit = o + R D_R with D_R = dist(R)
 *     clamped to [0, far], d = -1): x at o (a <= BN_REFLECT_ORIGIN_EPS
 *     (|x| + |o|): the direction of l is rounding noise, and the classical
 *     lookup is exact at o); no bracket; sky (the ray escaping: a sky at
 *     infinity is seen in direction R from any x, so classical is right).
 *     Bad input (non-finite x, o, R or far, zero or overflowing R, far <= 0):
 *     flags BAD_INPUT | FALLBACK, everything zero, no read.
 *
 *     Fetches: one per linear sample read, one per secant read, one for D_R
 *     (fallback or end bracket), one radiance read; steps = linear samples
 *     read. Counts are clamped: lin_min to [1, MAX_LIN], lin_max to
 *     [0, MAX_LIN], secant_steps to [0, MAX_SECANT].
 *
 * DOES NOT: choose mip levels or roughness, blend probes, fade at the box,
 * trace several layers (the reflector's own faces), refract.
 */
#ifndef BN_REFLECT_H
#define BN_REFLECT_H

#include "bn/bn_exr.h"
#include "bn/bn_math.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Constants shared with shaders/common_reflect.glsl (same names without BN_;
 * the shader takes the C values as defines). */
#define BN_REFLECT_T0 0.01          /* first linear sample, t (2007) */
#define BN_REFLECT_MAX_LIN 1024     /* cap of the linear step count */
#define BN_REFLECT_MAX_SECANT 64    /* cap of the secant steps */
#define BN_REFLECT_ORIGIN_EPS 1e-6  /* |x - o| <= eps (|x| + |o|): x is at o */
#define BN_REFLECT_SECANT_EPS 1e-5  /* |q - 1| <= eps: the secant has converged */

typedef enum bn_reflect_filter {
    BN_REFLECT_NEAREST = 0, /* GL_NEAREST */
    BN_REFLECT_BILINEAR = 1 /* GL_LINEAR + GL_TEXTURE_CUBE_MAP_SEAMLESS */
} bn_reflect_filter;

/* A view of one cube level (not owned) and its filter: GL's texture + sampler state. */
typedef struct bn_reflect_sampler {
    const bn_cube_level *level;
    bn_reflect_filter filter;
} bn_reflect_sampler;

/* Result flags. */
enum {
    BN_REFLECT_FOUND = 1,       /* a bracket was found: hit lies on the map's surface */
    BN_REFLECT_FALLBACK = 2,    /* classical lookup in direction R */
    BN_REFLECT_AT_ORIGIN = 4,   /* x at o */
    BN_REFLECT_NO_BRACKET = 8,  /* the linear search found no bracket */
    BN_REFLECT_SKY = 16,        /* the ray escaped (a sky texel at |p| >= far) */
    BN_REFLECT_BAD_INPUT = 32,  /* non-finite x, R, o or far; zero R; far <= 0 */
    BN_REFLECT_END = 64,        /* the bracket was closed at t = 1 (step 3) */
    BN_REFLECT_GUARDED = 128,   /* a secant guard stopped the refinement */
    BN_REFLECT_OUTSIDE = 256    /* box projection: x outside the box */
};

/* Options of bn_reflect_impostorf (0: the default, the end bracket of step 3). */
enum {
    BN_REFLECT_OPT_2007 = 1 /* no end bracket (step 3 off): the GPU Gems 3 search */
};

/* What a lookup found (GLSL: struct reflect_hit). */
typedef struct bn_reflect_hitf {
    bn_vec3f hit;      /* world-space hit point (fallback: o + R D_R) */
    bn_vec3f dir;      /* cube-map lookup direction: hit - o, or R */
    bn_vec3f radiance; /* radiance read in dir */
    float d;           /* ray parameter of hit along unit R, or -1 (fallback) */
    int flags;         /* BN_REFLECT_* */
    int fetches;       /* texture reads (distance and radiance) */
    int steps;         /* linear-search samples read */
} bn_reflect_hitf;

/* ---- the sampler (GLSL: textureLod(map, dir, 0.0)) ---- */

/* Distance in direction dir (0 when the level has no distance channel or is NULL). */
float bn_reflect_sample_distf(const bn_reflect_sampler *smp, bn_vec3f dir);
/* Radiance in direction dir (0 when NULL). */
bn_vec3f bn_reflect_sample_rgbf(const bn_reflect_sampler *smp, bn_vec3f dir);

/* ---- (a) classical environment mapping ---- */

/* radiance(R): the lookup by direction alone (a zero or NaN R reads the
 * centre of +X in C; GL leaves it undefined). */
bn_vec3f bn_reflect_classicalf(const bn_reflect_sampler *radiance, bn_vec3f R);

/* ---- (b) box projection ---- */

/* The lookup direction H - o of box projection; *flags (may be NULL) gets
 * BN_REFLECT_OUTSIDE | BN_REFLECT_FALLBACK when it returned R instead (also
 * BAD_INPUT for non-finite or zero R). *d (may be NULL) gets the ray
 * parameter of H along unit R, or -1. */
bn_vec3f bn_reflect_box_dirf(bn_vec3f x, bn_vec3f R, bn_vec3f o, bn_vec3f bmin, bn_vec3f bmax, int *flags, float *d);
bn_vec3d bn_reflect_box_dir(bn_vec3d x, bn_vec3d R, bn_vec3d o, bn_vec3d bmin, bn_vec3d bmax, int *flags, double *d);
/* Box projection and the radiance read there (one fetch). hit = H; a
 * fallback's hit is x; a bad R (BAD_INPUT) reads nothing: radiance 0. */
bn_reflect_hitf bn_reflect_boxf(const bn_reflect_sampler *radiance, bn_vec3f x, bn_vec3f R, bn_vec3f o, bn_vec3f bmin,
                                bn_vec3f bmax);

/* ---- (c) the distance-impostor search ---- */

/* Linear search + secant refinement in the distance map `dist` (its distance
 * channel), radiance read from `radiance` (may be the same level with another
 * filter). far: the probe's far value. lin_min, lin_max: linear step counts
 * (2007 defaults 10, 30); secant_steps: secant estimates (2007 default 1);
 * options: BN_REFLECT_OPT_*. See the head of this file. */
bn_reflect_hitf bn_reflect_impostorf(const bn_reflect_sampler *dist, const bn_reflect_sampler *radiance, bn_vec3f x,
                                     bn_vec3f R, bn_vec3f o, float far, int lin_min, int lin_max, int secant_steps,
                                     int options);

#ifdef __cplusplus
}
#endif
#endif
