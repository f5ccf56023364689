/* bn_vpl.h: shading with virtual point lights and priority visibility
 * (Thesis IV), in C: the contribution of one VPL, the sum over a set, and
 * shadow tests only where a VPL matters, with visibility traced in a probe's
 * distance impostor (Thesis II). The float functions are the C twins of
 * shaders/common_vpl.glsl (bn_vpl_X[f] <-> vpl_X, bn_vpl_resultf <->
 * vpl_result; same parameters in the same order, same constants, clamps and
 * branches); double forms are the references. Parity:
 * tests/parity/test_parity_vpl.c; accuracy and guards: tests/unit/unit_vpl.c.
 *
 * Normative: spec/BURNISH_metals/README.md#virtual-point-lights (the
 * contribution, the clamp, "V however the runtime computes it"),
 * #shading-a-metal (the BRDF), #distance (the impostor), #virtualLights (the
 * accessors: three tightly packed VEC3 float arrays).
 *
 * Based on:
 *   Keller 1997, "Instant Radiosity", SIGGRAPH (VPLs);
 *   Kollig & Keller 2004, "Illumination in the Presence of Weak
 *     Singularities" (the clamp of the geometry term);
 *   Lazanyi & Szirmay-Kalos 2004, "Speeding up the virtual light sources
 *     algorithm", SCCG (unshadowed contributions first, shadow rays only where
 *     a VPL matters: Thesis IV);
 *   Ward 1991, "Adaptive Shadow Testing for Ray Tracing", EG Rendering
 *     Workshop (the priority rule);
 *   Jarzynski & Olano 2020, "Hash Functions for GPU Rendering", JCGT 9(3)
 *     (the PCG hash of bn_vpl_hash);
 *   Szirmay-Kalos et al. 2005 and Umenhoffer et al. 2007 through bn_reflect.h
 *     (the impostor search).
 * (docs/methods.md §4, §4.3 the priority scheme; §2 the impostor.)
 *
 * ---- One VPL ---------------------------------------------------------------
 *
 * VPL j at y (unit normal n_j, flux Phi), a shaded point x (unit normal n,
 * unit view direction v), w = (x - y) / |x - y|, l = -w (towards the VPL):
 *
 *   c_j = f_r(x; l, v) Phi / pi max(0, n_j.w) max(0, -n.w) / max(|x - y|^2, clamp^2)
 *
 * (RGB; 0 where x = y). V is not part of c_j. f_r is core glTF's BRDF with
 * the BURNISH_metals Fresnel (spec #shading-a-metal), per channel:
 *
 *   alpha = bn_ggx_alphaf(roughness),  h = (v + l) / |v + l|
 *   dv    = D(n.h) V(n.v, n.l)                        (bn_brdf.h)
 *   F_d   = Schlick(0.04, v.h)
 *   f_r   = (1 - m) ((1 - F_d) base / pi + F_d dv) + m F_B(v.h) dv
 *
 * (the float form calls bn_shading_brdff of bn_shading.h, GLSL shading_brdf:
 * one definition of the mix; base and m are clamped to [0, 1] first).
 * F_B by bn_vpl_material.fresnel: CORE Schlick(base colour) (core glTF's
 * metal), SCHLICK/LAZANYI/F82TINT/RATIONAL/CONDUCTOR the models of
 * bn_fresnel.h with the parameters f0, fa, fb (see the struct). The LUT model
 * is not offered here (its table is a texture on the GPU). The luminance of
 * an RGB value is 0.2126 R + 0.7152 G + 0.0722 B (spec #virtual-point-lights);
 * c_j below means the luminance of the contribution.
 *
 * ---- The sum and its visibility (bn_vpl_shadef) ------------------------------
 *
 * C = sum of c_j over the set. A VPL is active where c_j >= FLT_MIN (smaller
 * values are flushed to zero by GPUs and contribute nothing). Modes:
 *   UNSHADOWED  V = 1 for all: the sum itself (no test; all active skipped).
 *   FULL        every active VPL tested (the reference of the benchmarks).
 *   WARD        Ward 1991: the active VPLs in decreasing c_j are tested until
 *               the untested rest U = C - T is below tau T (T the tested sum);
 *               the rest is added times the tested visible fraction
 *               sum(V c) / sum(c) (capped at 1). Biased, |error| <= U.
 *   ROULETTE    a test with probability p_j = min(1, c_j / (tau C)), weight
 *               1 / p_j = tau C / c_j; an untested VPL adds 0. Unbiased; at
 *               most #{c_j >= tau C} + 1 / tau tests are expected.
 * tau: NaN or <= 0 gives 0 (WARD and ROULETTE then test every active VPL);
 * +inf is kept as FLT_MAX.
 *
 * Ward without a sort. A per-pixel sort of hundreds of c_j is too expensive
 * on a GPU; as the baker (baker/src/bake_radiance.c) the first pass builds a
 * histogram of the c_j in logarithmic bins instead, and the second pass tests
 * in set order:
 *   key(c) = (float bits of c) >> BN_VPL_WARD_SHIFT  (monotone in c > 0;
 *            shift 23: one bin per octave, 22: two, 21: four)
 *   bin(c) = min(top - key(c), BN_VPL_WARD_BINS - 1), top = key(max c_j):
 *            bin 0 holds the largest c_j, the last bin everything below
 *            BN_VPL_WARD_BINS - 1 bins under the top (a catch-all).
 * The baker's 1024 bins cover every float; a GPU keeps BN_VPL_WARD_BINS
 * floats per pixel, so the bins are relative to the running maximum: when a
 * VPL raises the top key by s, the histogram slides down s bins and the
 * bins that fall off its end join the catch-all (the result is the one
 * binning by the final top would give). Then, from bin 0 down, k* is the
 * first non-empty bin b with C - (T_b + H_b) < tau (T_b + H_b) (T_b: the sum
 * of the bins above b; k* = the last bin if rounding never lets it hold). In
 * the second pass a VPL in a bin above k* is tested, one below is skipped
 * (added to the rest), and one in k* is tested while C - T < tau T fails (T:
 * the bins above k* plus the k* members tested so far, in set order).
 * What that changes against the exact sort: only the order inside bin k*
 * (set order instead of decreasing c_j; its members are within a factor
 * of 2 of each other for SHIFT 23, 1.5 for 22, 1.25 for 21) and, if k* is
 * the catch-all, the order of everything in it. The stopping
 * rule, and so the bound U < tau T, is Ward's; the test count grows by at
 * most the members of bin k* the exact order would not test (the bins and
 * the shift: see BN_VPL_WARD_BINS below).
 *
 * Roulette numbers: u_j = bn_vpl_uniformf(seed, j), a hash of the integers
 * (seed, j) that C and GLSL compute bit for bit; the test is u_j < p_j.
 *
 * ---- Visibility in the distance impostor (bn_vpl_visiblef) ------------------
 *
 * V(x, y) traces the segment x -> y in the probe's distance map: the ray
 * x + t e, e = (y - x) / L, L = |y - x|, through bn_reflect_impostorf
 * (linear search + secant steps, end bracket on, counts from the probe). The
 * first crossing it finds, at distance d along e, is the nearest static
 * surface that the map shows on the ray. The VPL is shadowed when
 *
 *   eps L < d < (1 - eps) L,      eps = BN_VPL_VIS_EPS (relative).
 *
 * - (1 - eps) L: the VPL lies on a static surface (a wall) that the map also
 *   holds; the crossing found there is the VPL's own wall, off by the search
 *   and filter error (texels), and must not shadow it.
 * - eps L: x on a static surface (a wall, the block) starts the ray on the
 *   map's surface; a crossing within eps L of x is that surface, not an
 *   occluder (no self-shadowing).
 * - x at the reference point o (bn_reflect's AT_ORIGIN fallback): the
 *   classical distance D_R in direction e is exact there; d = D_R.
 * - no crossing (no bracket; the ray escapes to the sky; bad input): visible.
 * The single-layer map holds only what o sees: an occluder hidden from o
 * (behind another surface seen from o), or a segment running through a
 * region o does not see, is misjudged; the search then finds the surface in
 * front of the hidden region and may shadow falsely, or find nothing
 * and light it. Where o sees the whole segment two cases remain: false
 * shadows of VPLs by a room's concave edges (the bracket's far sample lies
 * behind the adjacent wall and the crossing comes out short) and false
 * lights of segments that clip an edge of an occluder between two samples
 * of the search. So impostor visibility serves the points a probe is for,
 * dynamic objects near o, not the static walls far from o (they keep their
 * baked radiance). tests/unit/unit_vpl.c (its table iii) counts the wrong decisions
 * against exact ray-box visibility, by cause; the figures:
 * docs/BENCHMARKS.md#design-vpl-visibility.
 *
 * Every function returns finite values for any input (non-finite or
 * out-of-range inputs give zeros; outputs are clamped to [0, FLT_MAX]).
 *
 * DOES NOT: generate or cluster VPLs (the baker does), compensate the
 * clamp's energy loss, trace several impostor layers, or shade the VPLs'
 * own surfaces (c_j uses the receiver's BRDF only; the VPL is Lambertian).
 */
#ifndef BN_VPL_H
#define BN_VPL_H

#include <stdint.h>

#include "bn/bn_math.h"
#include "bn/bn_reflect.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Constants shared with shaders/common_vpl.glsl (same names without BN_; the
 * shader takes the C values as defines).
 *
 * BN_VPL_WARD_BINS, BN_VPL_WARD_SHIFT: 32 bins of half an octave reach 16
 * octaves under the largest c_j. A member of the catch-all is below 2^-15
 * of the largest c_j (30 keys, 15 octaves, lie between the lower bounds of
 * their keys), so the catch-all sums to less than N 2^-15 of the tested sum
 * once the bins above it are tested: where N 2^-15 < tau (N up to 327 at
 * tau = 0.01) Ward's rule stops above the catch-all; for larger sets the
 * catch-all keeps the rule and its bound, in set order. Half octaves keep
 * the members of bin k* within a factor 1.5 of each other (the order the
 * exact sort would change). Fewer bins are too shallow at small tau, one
 * octave per bin (shift 23, 16 bins) is the choice where a pixel's
 * registers are scarce, quarter octaves need 64 bins for the same depth.
 * Chosen by measurement: docs/BENCHMARKS.md#design-vpl-ward-bins.
 *
 * BN_VPL_VIS_EPS: the window of the test, relative to L. Below it the
 * crossing's error at the VPL's own wall (search and filter error) shadows
 * lit VPLs; above it occluders within eps L of either end are missed. 0.05
 * gives the fewest wrong decisions weighted by c_j. Chosen by measurement:
 * docs/BENCHMARKS.md#design-vpl-vis-eps. */
#define BN_VPL_WARD_BINS 32   /* histogram bins per pixel, the last a catch-all */
#define BN_VPL_WARD_SHIFT 22  /* key = float bits >> 22: two bins per octave */
#define BN_VPL_VIS_EPS 0.05   /* relative window of the visibility test */
#define BN_VPL_MIN_CLAMP 1e-6 /* a clamp below this (or NaN) is taken as this (metres) */
#define BN_VPL_MAX_BINS 256   /* cap of bn_vpl_options.ward_bins */

/* VPL visibility: the one concept of the baker's static radiance, the
 * reference renderer and the runtime (spec #virtual-point-lights, "V however
 * the runtime computes it"). 0 is the consumer's default:
 *   the bake (bn_bake_desc.visibility)       ROULETTE, tau BN_VPL_TAU_BAKE
 *   the runtime, dynamic objects (vpl)       WARD,     tau BN_VPL_TAU_RUNTIME
 *   the runtime, the static scene (vpl_static) UNSHADOWED
 * OFF exists only in the runtime (no VPL term); the baker refuses OFF and
 * UNSHADOWED. bn_vpl_shadef takes DEFAULT, OFF or an unknown value as
 * UNSHADOWED. The numbers are the GLSL constants VPL_* of
 * shaders/common_vpl.glsl (the parity test passes C's values). */
typedef enum bn_vpl_mode {
    BN_VPL_DEFAULT = 0,    /* the consumer's default (above) */
    BN_VPL_OFF = 1,        /* no VPL term */
    BN_VPL_UNSHADOWED = 2, /* V = 1, no test */
    BN_VPL_FULL = 3,       /* every active VPL tested (the reference) */
    BN_VPL_WARD = 4,       /* Ward 1991: tests in decreasing contribution until the untested rest is below
                              tau times the tested sum, the rest scaled by the visible share (biased, bounded) */
    BN_VPL_ROULETTE = 5,   /* Russian roulette: a test with p = min(1, c / (tau C)), weight 1 / p (unbiased) */
    BN_VPL_MODE_COUNT
} bn_vpl_mode;

/* The default tau of each consumer, two on purpose: tau means a different
 * thing in each scheme and the two consumers pay differently for a test.
 * The bake is offline and its default scheme is roulette, whose expected
 * test count grows as 1 / tau: it takes the small tau whose error stays well
 * under 1 % (burnish bench bake, docs/BENCHMARKS.md "bake"). The runtime pays
 * per pixel and frame and its default scheme is Ward's, whose tau bounds the
 * untested rest relative to the tested sum: Ward's classic 10 % (Ward 1991;
 * docs/methods.md §4.3). */
#define BN_VPL_TAU_BAKE 0.02
#define BN_VPL_TAU_RUNTIME 0.1

/* Names, one spelling for every command line and report: "default", "off",
 * "unshadowed", "full", "ward", "roulette" ("?" for an unknown value). */
const char *bn_vpl_mode_name(bn_vpl_mode m);
/* The mode of a name other than "default"; -1 when unknown. */
int bn_vpl_mode_from_name(const char *s);

/* The metal lobe's Fresnel F_B (spec #fresnel-models). */
typedef enum bn_vpl_fresnel {
    BN_VPL_FRESNEL_CORE = 0,     /* Schlick with F0 = base_color (core glTF's metal) */
    BN_VPL_FRESNEL_SCHLICK = 1,  /* Schlick(f0) */
    BN_VPL_FRESNEL_LAZANYI = 2,  /* lazanyi(f0, a = fa, alpha = fb) */
    BN_VPL_FRESNEL_F82TINT = 3,  /* f82tint(f0, tint = fa) */
    BN_VPL_FRESNEL_RATIONAL = 4, /* rational(f0, t = fa, a = fb) */
    BN_VPL_FRESNEL_CONDUCTOR = 5 /* conductor(n = f0, k = fa): the exact form */
} bn_vpl_fresnel;

/* Which lobes of f_r the VPLs light (bn_vpl_material.lobes). */
typedef enum bn_vpl_lobes {
    BN_VPL_LOBES_ALL = 0,    /* the whole f_r above */
    BN_VPL_LOBES_DIFFUSE = 1 /* only (1 - m) (1 - F_d) base / pi: a surface whose specular lobes see the
                                same light through a probe (a dynamic metal: Thesis II / III), so that the
                                VPLs do not count it twice */
} bn_vpl_lobes;

/* A material at the shaded point (GLSL: struct vpl_material). Zero is a
 * black dielectric with every lobe; an unknown fresnel value is CORE, an
 * unknown lobes value ALL. */
typedef struct bn_vpl_material {
    bn_vec3f base_color; /* linear baseColor */
    float metallic;      /* m, clamped to [0, 1] */
    float roughness;     /* perceptual; alpha = bn_ggx_alphaf(roughness) */
    int fresnel;         /* BN_VPL_FRESNEL_* */
    bn_vec3f f0;         /* F0 per channel (CONDUCTOR: n) */
    bn_vec3f fa;         /* LAZANYI a, F82TINT tint, RATIONAL t, CONDUCTOR k */
    bn_vec3f fb;         /* LAZANYI alpha, RATIONAL a */
    int lobes;           /* BN_VPL_LOBES_* */
} bn_vpl_material;

/* The VPL set: the three accessors of spec #virtualLights as stored (3
 * floats per VPL, tightly packed), not owned. GLSL: struct vpl_set {count,
 * clamp_dist} plus three std430 float SSBOs. count < 0 or a NULL array reads
 * as 0 VPLs. */
typedef struct bn_vpl_set {
    const float *position, *normal, *flux;
    int count;
    float clamp_dist; /* the geometry-term clamp (spec: clamp > 0, metres) */
} bn_vpl_set;

/* The probe whose distance impostor gives visibility (GLSL: struct
 * vpl_probe; the sampler is a separate parameter on both sides). Counts:
 * 10, 30, 4 with bilinear distances; GPU Gems 3's single secant step
 * (10, 30, 1) lands short near concave edges, and nearest distances are
 * worse at every count. Chosen by measurement (wrong decisions against
 * fetches): docs/BENCHMARKS.md#design-vpl-probe-counts. */
typedef struct bn_vpl_probe {
    bn_vec3f o;       /* reference point (probe position) */
    float far;        /* the probe's far value */
    int lin_min, lin_max, secant_steps; /* bn_reflect_impostorf counts (see above) */
} bn_vpl_probe;

/* What a shaded point got (GLSL: struct vpl_result). */
typedef struct bn_vpl_resultf {
    bn_vec3f radiance;   /* the estimate of sum_j c_j V_j */
    bn_vec3f unshadowed; /* sum_j c_j (RGB) */
    float total;         /* C = sum_j c_j (luminance) */
    int contributing;    /* VPLs with c_j >= FLT_MIN (the active ones) */
    int tested;          /* visibility tests made */
    int skipped;         /* active VPLs not tested */
    int visible;         /* tests that found the VPL visible */
    int fetches;         /* texture reads of the tests */
    int cut;             /* 1 where a loop ended early: never here; GLSL's vpl_shade sets it where
                            llvmpipe's loop limit (65535 iterations per invocation) ends its loop */
} bn_vpl_resultf;

/* ---- hash (GLSL: uint vpl_hash(uint, uint), float vpl_uniform(uint, uint)) ---- */

/* PCG hash (Jarzynski & Olano 2020, "pcg": O'Neill's PCG-RXS-M-XS step). */
static inline uint32_t bn_vpl_pcg(uint32_t v)
{
    uint32_t state = v * 747796405u + 2891336453u;
    uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}
/* The hash of (seed, j): pcg(j + pcg(seed)) (nested, Jarzynski & Olano 2020 section 3). */
static inline uint32_t bn_vpl_hash(uint32_t seed, uint32_t j) { return bn_vpl_pcg(j + bn_vpl_pcg(seed)); }
/* A uniform number in [0, 1): the top 24 bits of the hash times 2^-24 (exact in float). */
static inline float bn_vpl_uniformf(uint32_t seed, uint32_t j)
{
    return (float)(bn_vpl_hash(seed, j) >> 8) * (1.0f / 16777216.0f);
}

/* Luminance: bn_luminancef (bn_math.h), GLSL shading_luminance. */

/* ---- one VPL ---- */

/* f_r(x; l, v) of the material (see the head; with BN_VPL_LOBES_DIFFUSE its
 * diffuse lobe only), not times n.l; n, v, l unit. */
bn_vec3f bn_vpl_brdff(const bn_vpl_material *m, bn_vec3f n, bn_vec3f v, bn_vec3f l);
bn_vec3d bn_vpl_brdf(const bn_vpl_material *m, bn_vec3d n, bn_vec3d v, bn_vec3d l);

/* c_j of the VPL (y, ny, phi) at x (unit n, unit v), RGB, without V. clamp_dist
 * is sanitized (NaN or < BN_VPL_MIN_CLAMP -> BN_VPL_MIN_CLAMP); flux < 0 -> 0;
 * non-finite input -> 0; x = y -> 0. */
bn_vec3f bn_vpl_contribf(const bn_vpl_material *m, float clamp_dist, bn_vec3f x, bn_vec3f n, bn_vec3f v, bn_vec3f y,
                         bn_vec3f ny, bn_vec3f phi);
bn_vec3d bn_vpl_contrib(const bn_vpl_material *m, double clamp_dist, bn_vec3d x, bn_vec3d n, bn_vec3d v, bn_vec3d y,
                        bn_vec3d ny, bn_vec3d phi);

/* ---- visibility ---- */

/* 1 when the impostor shows no static surface strictly between x and y (see
 * the head), 0 when it does. *fetches (may be NULL) += the search's texture
 * reads. A NULL probe gives 1. */
int bn_vpl_visiblef(const bn_reflect_sampler *dist, const bn_vpl_probe *probe, bn_vec3f x, bn_vec3f y, int *fetches);

/* ---- the sum ---- */

/* Shade x (normal n, view v: need not be unit, zero or non-finite gives a
 * zero result) with every VPL of the set, mode BN_VPL_*, threshold tau, seed
 * the per-pixel roulette seed; visibility from the impostor `dist` of
 * `probe`. */
bn_vpl_resultf bn_vpl_shadef(const bn_vpl_set *set, const bn_reflect_sampler *dist, const bn_vpl_probe *probe,
                             const bn_vpl_material *m, bn_vec3f x, bn_vec3f n, bn_vec3f v, int mode, float tau,
                             uint32_t seed);

/* ---- C only: the same sum with another visibility, and other bins ---- */

/* A visibility function: 1 visible, 0 shadowed, for VPL j at y seen from x;
 * it adds its texture reads (if any) to *fetches. */
typedef int (*bn_vpl_visibility_fn)(void *user, int j, bn_vec3f x, bn_vec3f y, int *fetches);

/* Histogram options of WARD (0: the defaults BN_VPL_WARD_BINS, BN_VPL_WARD_SHIFT).
 * ward_bins is clamped to [2, BN_VPL_MAX_BINS], ward_shift to [0, 30]. */
typedef struct bn_vpl_options {
    int ward_bins, ward_shift;
} bn_vpl_options;

/* bn_vpl_shadef with visibility `vis` (NULL: always visible) and options
 * `opt` (NULL: defaults). bn_vpl_shadef is this with the impostor's
 * bn_vpl_visiblef and the defaults. */
bn_vpl_resultf bn_vpl_shade_customf(const bn_vpl_set *set, bn_vpl_visibility_fn vis, void *user,
                                    const bn_vpl_options *opt, const bn_vpl_material *m, bn_vec3f x, bn_vec3f n,
                                    bn_vec3f v, int mode, float tau, uint32_t seed);

#ifdef __cplusplus
}
#endif
#endif
