/* bn_glossy.h: glossy reflection of a probe's environment (Thesis III), two
 * ways: (1) the texels of one downsampled level of the radiance chain as area
 * lights at their stored distance ("clusters", the thesis method), and (2) the
 * GGX-prefiltered specular chain under the split-sum assumption, times a DFG
 * term that the project integrates for the material's own fitted Fresnel. The
 * float functions are the C twins of shaders/common_glossy.glsl
 * (bn_glossy_Xf <-> glossy_X, bn_glossy_resultf <-> glossy_result); parity:
 * tests/parity/test_parity_glossy.c, accuracy and guards: tests/unit/unit_glossy.c.
 *
 * Normative data: spec/BURNISH_metals/README.md#probe-images (layout),
 * #cube-faces-and-texel-addressing (texel directions, exact solid angles),
 * #distance (distance from o; exactly `far` where the ray sees the sky),
 * #the-radiance-chain (box-filtered levels), #the-specular-chain
 * (roughness[]), #fresnel-models, #shading-a-metal (GGX, alpha = roughness^2).
 *
 * Based on:
 *   Szirmay-Kalos & Lazanyi, "Indirect Diffuse and Glossy Illumination on the
 *     GPU", SCCG 2005 (the downsampled, localized environment map;
 *     docs/methods.md §3 for the repaired formulas);
 *   Karis, "Real Shading in Unreal Engine 4", SIGGRAPH 2013 course notes
 *     (split sum, F0 scale + bias);
 *   Heitz 2018, "Sampling the GGX Distribution of Visible Normals", JCGT 7(4)
 *     (the VNDF sampler of bn_brdf.h, reused for the DFG integral).
 *
 * ---- (1) Clusters -------------------------------------------------------------
 *
 * World space; o the probe position, x the shaded point, n its unit normal, v
 * the unit direction to the viewer (both normalized inside). One level of the
 * radiance chain with faces of M texels (M = 2, 4, 8, 16 in use: 24 ... 1536
 * texels). Texel T: centre direction u (bn_cubemap: the spec's table), exact
 * solid angle dw seen from o, radiance L, distance d. Its point is p = o + d u,
 * and from x: r* = |p - x|, w = (p - x) / r*. Then
 *
 *   L_r(x, v) = sum_T  L(T) F(v.h) D(n.h) V(n.v, n.w) (n.w) dw*(x, T),   h = normalize(v + w)
 *
 * over the texels with n.w > 0 (texels behind the surface are dropped,
 * docs/methods.md §3.4), with D and V the GGX NDF and height-correlated
 * Smith term of bn_brdf.h (f_r = F D V), alpha = bn_ggx_alphaf(roughness), and F the
 * material's fitted Fresnel model per channel (bn_fresnel.h float forms,
 * through bn_fresnel_model_eval_f), evaluated at v.h. n.v is clamped to
 * [BN_GLOSSY_MIN_NOV, 1] (a normal-mapped pixel seen from behind its shading
 * normal keeps a finite, small lobe instead of V's 0).
 *
 * The localized solid angle dw* (bn_glossy_solid_anglef), with q = d / r* and
 * c = max(0, u.w), the cosine at p between the direction back to o and the
 * direction to x:
 *   - far field (the booklet's form; docs/methods.md §3.2): dw* = dw q^2,
 *     clamped to 2 pi. It assumes the texel's surface is seen from x as
 *     from o, and it diverges as x reaches the wall (the clamp only keeps it finite).
 *   - disc (area-to-point): the texel is a disc at p facing o, whose half
 *     angle phi seen from o gives exactly dw = 2 pi (1 - cos phi) (the
 *     booklet's near-field construction, docs/methods.md §3.2): radius
 *     d tan phi, area pi d^2 tan^2 phi = dw d^2 (1 + 3 dw / (4 pi) + ...).
 *     Its solid angle from x is the on-axis disc formula with the disc's area projected
 *     toward x (times c):
 *         dw* = 2 pi (1 - 1 / sqrt(1 + y)),   y = T q^2 c,
 *         T = tan^2 phi = dw (4 pi - dw) / (2 pi - dw)^2
 *     written as 2 pi y / (s (s + 1)), s = sqrt(1 + y) (no cancellation for
 *     small y). At x = o (q = 1, c = 1) it is dw; far from the disc it tends
 *     to dw q^2 c (1 + O(dw)), the point-to-patch form of a patch of area
 *     dw d^2 facing o; as x reaches p it saturates at 2 pi; a disc seen
 *     edge-on (c -> 0) vanishes, as a wall seen at grazing does.
 *   - BN_GLOSSY_AUTO (the default): the disc where x is within
 *     BN_GLOSSY_DISC_K projected disc radii of p (y > 1 / K^2), and beyond
 *     that its far-field limit dw q^2 c (one square root and one division
 *     less per texel). See BN_GLOSSY_DISC_K for K.
 *   - BN_GLOSSY_UNLOCALIZED: dw* = dw, w = u for every texel (the classical,
 *     x = o estimate: the baseline that shows what localization buys).
 * The disc form has what the far field lacks: the texel's orientation
 * toward o (c, which matters where x is far from o) and the saturation (near
 * the walls). The forms compared in the room of tests/unit/unit_glossy.c:
 * docs/BENCHMARKS.md#design-glossy-localization.
 * Texels at infinity (the spec's "Distance": d >= far is the sky or an
 * escaping ray) are directions, not points: w = u, dw* = dw. So is a texel
 * without a usable distance (d <= 0 or NaN: not valid data per the spec, but
 * an empty, cleared texel in GPU Gems 3's convention; a level without a
 * distance channel): it is read as the classical map reads it.
 *
 * Guards (flags BN_GLOSSY_*; the sum is finite for any input):
 *   - x on a wall: r* <= BN_GLOSSY_SURFACE_EPS d (the texel's point is x
 *     itself, within float rounding of the position): w is undefined, and the
 *     texel is the surface x lies on; it is skipped (counted in `skipped`). A
 *     r* that overflows (absurd coordinates) is skipped too.
 *   - x at o: nothing special (p - x = d u; the disc form gives dw).
 *   - a texel whose radiance is not finite is skipped.
 *   - roughness 0 (a mirror): alpha at its floor, roughness^2 <=
 *     BN_GGX_MIN_ALPHA (bn_brdf.h: the lobe is below any probe texel, and the
 *     point-sampled sum would be noise): flag BN_GLOSSY_MIRROR, radiance 0,
 *     nothing read. The caller shades the mirror with Thesis II
 *     (bn_reflect_impostorf on level 0, times F(n.v)), or with the
 *     prefiltered path below, whose level 0 is the radiance itself.
 *   - non-finite x, o, n, v, roughness or far, zero n or v, far <= 0, no
 *     level, no Fresnel model: flag BN_GLOSSY_BAD_INPUT, radiance 0.
 *
 * The level from the roughness (bn_glossy_cluster_facef): the coarsest face
 * M with M >= BN_GLOSSY_LEVEL_C / alpha (core/src/bn_glossy.c derives the
 * rule from the width of the GGX lobe). The level is also a plain
 * parameter: pass any level of the chain (a benchmark forces 6 x 2^2 ... 6 x 16^2).
 *
 * ---- (2) Prefiltered (split sum) ------------------------------------------------
 *
 *   L_r ~= L_spec(dir, lod(roughness)) * DFG(n.v, roughness)
 *
 * L_spec: the specular chain (spec #the-specular-chain, level i prefiltered
 * for roughness[i]) read with GL's seamless bilinear filter in each of the two
 * levels around lod and mixed linearly (bn_shading_specular_lodf: the
 * roughness[] interpolation). dir is R (unlocalized), or the localized
 * direction from o to the hit of the distance-impostor search
 * (bn_reflect_impostorf's `dir`): the caller passes it.
 *
 * DFG. Karis' F0 scale + bias is exact only for Schlick's F. The materials'
 * fitted models (lazanyi, f82tint, rational, lut, conductor) are not Schlick,
 * so the project integrates, per material and channel,
 *
 *   E_F(mu, rho) = int F(v.h) f1(v, l) (n.l) dl,   mu = n.v, alpha = bn_ggx_alpha(rho)
 *
 * with f1 = D V (the GGX BRDF with F = 1), by the VNDF estimator of
 * bn_ggx_dfg (h VNDF-sampled, l = reflect(-v, h), weight F(v.h) G2 / G1(v)) on
 * the same Hammersley points, F in double (bn_fresnel_model_eval_d). F = 1
 * gives bn_ggx_dfg's directional albedo E; Schlick's F gives F0 scale + bias;
 * tests/unit/unit_glossy.c checks both. The table is BN_GLOSSY_DFG_SIZE^2 entries
 * of RGB (the addressing of bn_ggx_dfg_table: mu = (m + 0.5) / N,
 * rho = (r + 0.5) / N, texel centres), read bilinearly, clamped to the edge
 * texels (bn_glossy_dfgf; GLSL texelFetch and the same lerps). The Karis
 * baseline reads a bn_ggx_dfg_table: F0 scale + bias (bn_glossy_dfg_schlickf).
 *
 * DOES NOT: diffuse (Lambert) receivers, visibility between x and a texel
 * (light leaks through occluders that o does not see, docs/methods.md
 * §3.4), several probes, the impostor search itself (bn_reflect.h).
 */
#ifndef BN_GLOSSY_H
#define BN_GLOSSY_H

#include "bn/bn_exr.h"
#include "bn/bn_fresnel_fit.h"
#include "bn/bn_math.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Constants shared with shaders/common_glossy.glsl (same names without BN_;
 * the shader takes the C values as defines). */

/* AUTO uses the disc within K projected disc radii (y > 1 / K^2) and its
 * far-field limit dw q^2 c beyond. At the switch the two differ by the factor
 * (pi T / dw)(1 - 3 y / 4 + ...) = (1 + 3 dw / (4 pi) + ...)(1 - 3 / (4 K^2)):
 * the seam. A larger K shrinks the seam's 3 / (4 K^2) and puts more texels on
 * the disc; the far branch saves one square root and one division per
 * texel. On the 8^2 and 16^2 levels (small dw) the seam is of the order of
 * 3 / (4 K^2); on 4^2 and 2^2 faces the switch lies K sqrt(T) d = 1.6 d and
 * 3.5 d from the texel's point, beyond o, where x rarely is. Chosen by
 * measurement: docs/BENCHMARKS.md#design-glossy-disc-k. */
#define BN_GLOSSY_DISC_K 8.0
/* n.v is clamped to [MIN_NOV, 1] (Filament clamps NoV to 1e-4 likewise). */
#define BN_GLOSSY_MIN_NOV 1e-4
/* A texel whose point lies within SURFACE_EPS * d of x is the surface x is on. */
#define BN_GLOSSY_SURFACE_EPS 1e-6
/* The cluster levels in use: faces of 2 ... 16 texels. */
#define BN_GLOSSY_MIN_FACE 2
#define BN_GLOSSY_MAX_FACE 16
/* The level rule's constant: M >= C / alpha (bn_glossy_cluster_facef);
 * C = pi / 1.29 rounded, 1.29 alpha the half-width at half maximum of the
 * reflected GGX lobe (derived in core/src/bn_glossy.c). */
#define BN_GLOSSY_LEVEL_C 2.44
/* The E_F table: N x N entries, read bilinearly. The bilinear error falls
 * as N grows; it must stay well below the error of Karis' F0 scale + bias,
 * which E_F is there to remove: at 32^2 (bn_ggx_dfg_table's usual size) the
 * two are of the same order, at 64^2 the table's is far below. 48 KB per
 * material (64^2 RGB floats); the table takes 64^2 x BN_GGX_DFG_SAMPLES =
 * 4M VNDF samples, computed at load. Chosen by measurement:
 * docs/BENCHMARKS.md#design-glossy-dfg-size. */
#define BN_GLOSSY_DFG_SIZE 64

/* The runtime's choice per material (spec/BURNISH_metals/README.md
 * #glossy-reflections, bn_glossy_choose_path): the prefiltered path from this
 * roughness on (the baker writes a GGX chain from there: baker/src/
 * bake_analyse.c); the clusters from the roughness where the level rule's
 * face M = BN_GLOSSY_LEVEL_C / alpha is within BN_GLOSSY_MAX_FACE
 * (alpha = r^2 >= 2.44 / 16: r >= 0.39; computed there, no constant). The
 * paths compared: docs/BENCHMARKS.md#design-glossy-path. */
#define BN_GLOSSY_PREFILTERED_MIN_ROUGHNESS 0.2

/* How a dynamic metal's environment term is computed. */
typedef enum bn_glossy_path {
    BN_GLOSSY_PATH_MIRROR = 0,      /* Thesis II: the reflection ray's lookup (the lobe narrower than the clusters) */
    BN_GLOSSY_PATH_PREFILTERED = 1, /* the split sum: the GGX chain x E_F along the lookup's direction */
    BN_GLOSSY_PATH_CLUSTERS = 2     /* Thesis III: the cluster sum at the rule's level */
} bn_glossy_path;

/* How a texel's solid angle is localized (bn_glossy_solid_anglef). */
typedef enum bn_glossy_mode {
    BN_GLOSSY_AUTO = 0,        /* disc within BN_GLOSSY_DISC_K radii, dw q^2 c beyond (default) */
    BN_GLOSSY_FAR_FIELD = 1,   /* the booklet's dw (d / r*)^2, clamped to 2 pi */
    BN_GLOSSY_DISC = 2,        /* the disc facing o everywhere */
    BN_GLOSSY_UNLOCALIZED = 3  /* dw and w = u: the map seen from o (baseline) */
} bn_glossy_mode;

/* Result flags. */
enum {
    BN_GLOSSY_MIRROR = 1,    /* roughness at the mirror floor: nothing computed (see above) */
    BN_GLOSSY_BAD_INPUT = 2, /* non-finite or zero inputs: radiance 0 */
    BN_GLOSSY_GUARDED = 4    /* some texels were skipped by a guard (`skipped`) */
};

/* What a cluster sum found (GLSL: struct glossy_result). */
typedef struct bn_glossy_resultf {
    bn_vec3f radiance; /* reflected radiance toward v */
    int flags;         /* BN_GLOSSY_* */
    int lit;           /* texels summed (in front of the surface) */
    int disc;          /* of those, localized with the disc form */
    int distant;       /* of those, directions at infinity (sky, no distance) */
    int skipped;       /* texels dropped by a guard (x on the texel, non-finite radiance) */
} bn_glossy_resultf;

/* ---- helpers (each has a GLSL twin) ---- */

/* Exact solid angle of texel (i, j) of an n x n face in float: the spec's
 * A(u1, v1) - A(u0, v1) - A(u1, v0) + A(u0, v0), A = atan2(u v, sqrt(u^2 + v^2 + 1))
 * (bn_cube_texel_solid_angle is the double form). */
float bn_glossy_texel_solid_anglef(int i, int j, int n);
/* Centre direction of texel (i, j) of face f, normalized, in float (GLSL
 * cube_dir_from_texel; bn_cube_dir_from_texel is the double form). */
bn_vec3f bn_glossy_texel_dirf(int face, int i, int j, int n);
/* The localized solid angle of a texel of solid angle dw at distance d from o,
 * r* from x, with cos_o = u.w (d, rs > 0; mode BN_GLOSSY_AUTO, FAR_FIELD or
 * DISC; UNLOCALIZED gives dw). *disc (may be NULL) gets 1 where the disc form
 * was used. Finite for any r* > 0: as r* -> 0, (d / r*)^2 is held at FLT_MAX
 * (the far field then gives 2 pi, the disc 2 pi, or 0 seen edge-on). */
float bn_glossy_solid_anglef(float dw, float d, float rs, float cos_o, int mode, int *disc);
/* The material's Fresnel per channel at mu (bn_fresnel_model_eval_f; an
 * invalid model gives 1). GLSL: glossy_fresnel(glossy_fresnel_model, sampler1D lut, mu). */
bn_vec3f bn_glossy_fresnelf(const bn_fresnel_model *m, float mu);

/* ---- the path ---- */

/* The path for perceptual roughness r (clamped to [0, 1]; NaN -> 0):
 *   CLUSTERS     where BN_GLOSSY_LEVEL_C / alpha <= BN_GLOSSY_MAX_FACE (r >= 0.39:
 *                the level rule finds a level whose texels resolve the lobe);
 *   PREFILTERED  else where r >= BN_GLOSSY_PREFILTERED_MIN_ROUGHNESS and the probe
 *                has a specular chain (has_chain);
 *   MIRROR       else.
 * The rule serves what a probe is for, dynamic objects near o: there the
 * clusters are the better path where the rule picks them and the
 * prefiltered path below; next to a wall the clusters' texels are points
 * seen edge-on and the prefiltered path is often the better one. Chosen by
 * measurement: docs/BENCHMARKS.md#design-glossy-path. The runtime's
 * permutations compile only the chosen path. */
bn_glossy_path bn_glossy_choose_path(float roughness, int has_chain);

/* ---- (1) clusters ---- */

/* The face size M of the cluster level for a roughness (see the .c file's
 * comment for the rule and its measurement); 2 ... 16. */
int bn_glossy_cluster_facef(float roughness);
/* The level of a radiance chain of level-0 face `size` and `levels` levels
 * that has faces of `face` texels: log2(size / face), clamped to
 * [0, levels - 1] (a probe smaller than `face` gives its level 0). */
int bn_glossy_cluster_lod(int size, int levels, int face);

/* The cluster sum at x over one level of the radiance chain (R, G, B and the
 * distance channel; see the head of this file). far: the probe's far value;
 * mode: bn_glossy_mode. GLSL: glossy_clusters(sampler2DArray radiance,
 * sampler2DArray distance, int lod, ...): the level is layer f = face of the
 * lod's image, texel (i, j) at texelFetch(ivec3(i, j, f), lod). */
bn_glossy_resultf bn_glossy_clustersf(const bn_cube_level *level, float far, bn_vec3f o, bn_vec3f x, bn_vec3f n,
                                      bn_vec3f v, float roughness, const bn_fresnel_model *fresnel, int mode);

/* ---- (2) prefiltered ---- */

/* L_spec(dir, lod) * dfg: the specular chain read in direction dir (world;
 * need not be unit) at bn_shading_specular_lodf(roughness, count, r), each of
 * the two levels bilinearly (GL seamless), mixed linearly. count is clamped
 * to the chain's levels. A zero or non-finite dir, or no chain, gives 0. */
bn_vec3f bn_glossy_prefilteredf(const bn_cube_chain *specular, const float *roughness, int count, bn_vec3f dir,
                                float r, bn_vec3f dfg);

/* E_F(mu, roughness) per channel (out[3]) for the material's Fresnel model, by
 * `samples` VNDF samples (>= 1; BN_GGX_DFG_SAMPLES) on bn_ggx_dfg's Hammersley
 * points, in double. */
void bn_glossy_dfg_point(const bn_fresnel_model *m, double mu, double roughness, int samples, double out[3]);
/* The table: entry (r, m) at out[((r * n + m) * 3) + c] = E_F at
 * mu = (m + 0.5) / n, roughness = (r + 0.5) / n. n >= 1; out holds 3 n^2
 * floats. Size: BN_GLOSSY_DFG_SIZE; samples: BN_GGX_DFG_SAMPLES. */
void bn_glossy_dfg_table(const bn_fresnel_model *m, int n, int samples, float *out);
/* Bilinear lookup of such a table in float (clamped to the edge texels; mu
 * and roughness clamped to [0, 1], NaN to 0). GLSL: glossy_dfg(sampler2D, n, ...). */
bn_vec3f bn_glossy_dfgf(const float *table, int n, float nov, float roughness);
/* Karis' baseline: F0 scale + bias from a bn_ggx_dfg_table of size n (2
 * floats per entry), read as bn_glossy_dfgf reads. */
bn_vec3f bn_glossy_dfg_schlickf(const float *table, int n, float nov, float roughness, bn_vec3f f0);

#ifdef __cplusplus
}
#endif
#endif
