/* bn_rt_frame.h: the frame renderer (bn_rt_frames) of an asset: the frame
 * desc (probe method, Fresnel mode, glossy path, VPL term, debug views),
 * per-draw and per-frame statistics, the HDR target read back, the short
 * names of the settings for the CLI. Part of bn/bn_runtime.h.
 */
#ifndef BN_RT_FRAME_H
#define BN_RT_FRAME_H

#include "bn/bn_error.h"
#include "bn/bn_rt_asset.h"
#include "bn/bn_rt_camera.h"
#include "bn/bn_rt_context.h"
#include "bn/bn_vpl.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The probe term of dynamic metals. */
typedef enum bn_rt_method {
    BN_RT_METHOD_DEFAULT = 0,   /* = LOCALIZED */
    BN_RT_METHOD_NONE,          /* no probe term: metals lit by the punctual lights only */
    BN_RT_METHOD_CLASSICAL,     /* environment mapping: radiance(R), exact only at the probe position */
    BN_RT_METHOD_BOX,           /* box projection on the probe's influence box (classical without one) */
    BN_RT_METHOD_LOCALIZED,     /* Thesis II: the distance-impostor search (linear + secant) */
    BN_RT_METHOD_REFERENCE,     /* the same search converged: 4 x probe size linear samples, 8 secant
                                   steps: the impostor's exact answer, for comparisons */
    BN_RT_METHOD_COUNT
} bn_rt_method;

/* The Fresnel term of dynamic metals. */
typedef enum bn_rt_fresnel {
    BN_RT_FRESNEL_DEFAULT = 0,  /* = FITTED */
    BN_RT_FRESNEL_FITTED,       /* the material's fitted model, as written (Thesis I) */
    BN_RT_FRESNEL_EXACT,        /* debug: exact conductor Fresnel of the material's ior, extinction */
    BN_RT_FRESNEL_SCHLICK,      /* baseline: Schlick from the model's F0 */
    BN_RT_FRESNEL_COUNT
} bn_rt_fresnel;

/* Debug views. Metals show the quantity; static surfaces a dim grey. */
typedef enum bn_rt_debug {
    BN_RT_DEBUG_NONE = 0,
    BN_RT_DEBUG_FRESNEL,        /* F(n.v) per channel */
    BN_RT_DEBUG_REFLECTION,     /* the probe radiance alone (before Fresnel) */
    BN_RT_DEBUG_ITERATIONS,     /* heat map of the texture reads of the lookup (blue 0 .. red the maximum) */
    BN_RT_DEBUG_HIT_DISTANCE,   /* distance from x to the hit along R, log-scaled to [0, far]; magenta: fallback */
    BN_RT_DEBUG_PATH,           /* each metal's glossy path: mirror blue, prefiltered green, clusters orange,
                                   VPL magenta; VPL-lit static surfaces violet grey */
    BN_RT_DEBUG_VPL,            /* heat map of the share of active VPLs whose visibility was tested */
    BN_RT_DEBUG_COUNT
} bn_rt_debug;

/* The probe term of dynamic metals per material (spec #glossy-reflections). */
typedef enum bn_rt_glossy {
    BN_RT_GLOSSY_DEFAULT = 0,   /* = AUTO */
    BN_RT_GLOSSY_AUTO,          /* the spec's rule from the roughness: mirror < 0.2 <= prefiltered (with a
                                   GGX chain) < 0.39 <= clusters (bn_glossy_choose_path) */
    BN_RT_GLOSSY_MIRROR,        /* every metal: the reflection ray's lookup of the method */
    BN_RT_GLOSSY_PREFILTERED,   /* every metal with a GGX chain: the chain x E_F along the method's direction */
    BN_RT_GLOSSY_CLUSTERS,      /* every metal: the Thesis III cluster sum (no reflection ray) */
    BN_RT_GLOSSY_VPL,           /* every metal: no probe term, the VPLs light every lobe (an asset without
                                   VPLs: no environment term) */
    BN_RT_GLOSSY_COUNT
} bn_rt_glossy;

/* The VPL term (Thesis IV) of the static scene and of dynamic objects: a
 * bn_vpl_mode (bn/bn_vpl.h, the one enum of the baker, the reference and the
 * runtime). DEFAULT resolves to these: */
#define BN_RT_VPL_DYNAMIC_DEFAULT BN_VPL_WARD      /* dynamic objects (near a probe) */
#define BN_RT_VPL_STATIC_DEFAULT BN_VPL_UNSHADOWED /* the static scene */

/* The variant of the localized search (bn_rt_frame_desc.search). */
typedef enum bn_rt_search {
    BN_RT_SEARCH_DEFAULT = 0,   /* = END_BRACKET */
    BN_RT_SEARCH_END_BRACKET,   /* a final undershoot is closed with the classical distance (bn_reflect.h
                                   without BN_REFLECT_OPT_2007) */
    BN_RT_SEARCH_2007,          /* as Umenhoffer et al. 2007: no end bracket (bn_reflect.h BN_REFLECT_OPT_2007) */
    BN_RT_SEARCH_COUNT
} bn_rt_search;

/* What a frame writes (bn_rt_frame_desc.output). */
typedef enum bn_rt_output {
    BN_RT_OUTPUT_DEFAULT = 0,   /* = PRESENT */
    BN_RT_OUTPUT_PRESENT,       /* the HDR pass, then the present pass: exposure, clamp, sRGB into the
                                   default framebuffer */
    BN_RT_OUTPUT_HDR,           /* the HDR target only (bn_rt_frame_read_rgba32f) */
    BN_RT_OUTPUT_COUNT
} bn_rt_output;

/* Frame description; {0} plus a camera is valid. Defaults:
 *   camera          required
 *   width, height   0: the context's size
 *   time            0 s (animations)
 *   method          LOCALIZED;  fresnel FITTED;  debug NONE
 *   linear_steps    0: 16: linear-search samples of rays through the probe position
 *   linear_min      0: = linear_steps (a fixed count); less: rays heading away from the
 *                   probe position take fewer, down to this (2007: 10 of 30)
 *   secant_steps    0: 1; BN_RT_SECANT_NONE for none
 *   search          END_BRACKET (bn_rt_search)
 *   exposure        0: 1 (the present pass multiplies by it before the sRGB encoding)
 *   clear           background radiance (linear RGB), default black
 *   headlight       0: none; else the illuminance (lux) of a white directional light
 *                   shining along the camera's view, added to the asset's lights (for
 *                   looking at assets without lights; not part of any asset)
 *   output          PRESENT: the present pass after the HDR pass; HDR: the HDR target only
 *   count_samples   1: an occlusion query per draw (bn_rt_draw_stats.samples; stalls)
 *   glossy          AUTO (bn_rt_glossy)
 *   cluster_face    0: the level rule's face size (bn_glossy_cluster_facef); 2, 4, 8 or 16:
 *                   the clusters read the level with faces of that size (6 x face^2 lights)
 *   cluster_mode    0: AUTO (disc within 8 projected radii, far field beyond); 1 far field,
 *                   2 disc, 3 unlocalized (bn_glossy_mode)
 *   vpl             WARD (bn_vpl_mode): the VPL term of dynamic objects (those near a probe);
 *                   ignored for an asset without VPLs
 *   vpl_static      UNSHADOWED: the VPL term of the static scene (bn_vpl.h measured what
 *                   impostor visibility buys on walls far from the probe: rel RMSE 0.27
 *                   against 0.28 without it, for about 18 fetches per test)
 *   vpl_threshold   0: BN_VPL_TAU_RUNTIME; the priority threshold tau (a uniform)
 *   vpl_count       0: every VPL of the set; else the first vpl_count (the set is sorted by
 *                   flux: the strongest)
 *   count_vpl       1: count, per draw, the active VPLs and the visibility tests of its
 *                   fragments (bn_rt_draw_stats.vpl_*; atomics in a permutation of their own) */
enum { BN_RT_SECANT_NONE = -1, BN_RT_DEFAULT_LINEAR = 16, BN_RT_DEFAULT_SECANT = 1 };
/* Ward's classic 10 % (Ward 1991; docs/methods.md §4.3). */
#define BN_VPL_TAU_RUNTIME 0.1
typedef struct bn_rt_frame_desc {
    const bn_rt_camera *camera;
    int width, height;
    double time;
    bn_rt_method method;
    bn_rt_fresnel fresnel;
    bn_rt_debug debug;
    int linear_steps, linear_min, secant_steps;
    bn_rt_search search;
    double exposure;
    double clear[3];
    double headlight;
    bn_rt_output output;
    int count_samples;
    bn_rt_glossy glossy;
    int cluster_face, cluster_mode;
    bn_vpl_mode vpl, vpl_static;
    double vpl_threshold;
    int vpl_count;
    int count_vpl;
} bn_rt_frame_desc;

typedef enum bn_rt_draw_kind {
    BN_RT_DRAW_STATIC = 0,      /* core PBR */
    BN_RT_DRAW_METAL,           /* fitted Fresnel + probe */
    BN_RT_DRAW_FALLBACK         /* a metal without a usable probe: core PBR */
} bn_rt_draw_kind;

/* The probe term a metal draw used (bn_rt_draw_stats.path). */
typedef enum bn_rt_path {
    BN_RT_PATH_NONE = 0,        /* not a metal, or no probe term (method none) */
    BN_RT_PATH_MIRROR,          /* the reflection ray's lookup (Thesis II or a baseline) */
    BN_RT_PATH_PREFILTERED,     /* the GGX chain x E_F */
    BN_RT_PATH_CLUSTERS,        /* the Thesis III cluster sum */
    BN_RT_PATH_VPL,             /* the VPLs, every lobe */
    BN_RT_PATH_COUNT
} bn_rt_path;

typedef struct bn_rt_draw_stats {
    int node, mesh, primitive, material;
    bn_rt_draw_kind kind;
    int triangles;
    int program;                /* index into the renderer's programs (bn_rt_frames_program_name) */
    long long samples;          /* samples passed (count_samples), else -1 */
    bn_rt_path path;            /* METAL: the probe term */
    int cluster_face;           /* CLUSTERS: the level's face size (6 x face^2 lights), else 0 */
    bn_vpl_mode vpl;              /* the VPL term of the draw: OFF, or the mode it ran (UNSHADOWED where
                                   no probe gives visibility) */
    int vpl_diffuse_only;       /* the VPLs lit the diffuse lobe only (a dynamic metal) */
    int vpl_probe;              /* the probe whose impostor gave visibility, -1: none */
    long long vpl_active, vpl_tested; /* count_vpl: active VPLs and tests summed over the draw's
                                         fragments; else -1 */
    long long vpl_cut;                /* count_vpl: fragments whose VPL sum llvmpipe's loop limit
                                         (65535 loop iterations per shader invocation, all loops
                                         together) ended early: a short sum, not the scheme's
                                         result; 0 on a GPU; else -1 */
} bn_rt_draw_stats;

typedef struct bn_rt_frame_stats {
    int draws, triangles;
    int draws_static, draws_metal, draws_fallback;
    int programs_built;         /* permutations compiled during this frame */
    double cpu_ms;              /* CPU time of the call (not the GPU's) */
    const bn_rt_draw_stats *draw; /* draws entries, owned by the renderer, valid until the next frame */
} bn_rt_frame_stats;

typedef struct bn_rt_frames bn_rt_frames;

/* Renderer description; {0} is valid (nothing to set yet but the log).
 *   log, log_user   shader compiler warnings (level 1); NULL: dropped */
typedef struct bn_rt_frames_desc {
    bn_rt_log_fn log;
    void *log_user;
} bn_rt_frames_desc;

/* The frame renderer (bn_rt_frames): shader permutations (compiled on first use, cached), the
 * HDR target, the present pass. One per context; the context must be current. */
bn_result bn_rt_frames_create(bn_rt_context *ctx, const bn_rt_frames_desc *desc, bn_rt_frames **out,
                                bn_error *err);
void bn_rt_frames_destroy(bn_rt_frames *r);

/* Render one frame of the asset (see bn_rt_frame_desc): the HDR pass into the
 * renderer's RGBA32F target, then (unless desc.output is HDR) the present pass into
 * the default framebuffer. stats may be NULL. Compile and link errors name
 * the shader file and line (BN_ERR_PARSE / BN_ERR_INVALID); GL errors are
 * BN_ERR_INTERNAL. */
bn_result bn_rt_render_frame(bn_rt_frames *r, const bn_rt_asset *a, const bn_rt_frame_desc *desc,
                             bn_rt_frame_stats *stats, bn_error *err);
/* Compile every permutation the asset needs for the frame desc's method,
 * Fresnel mode and debug view now (so that the first frame is not slower). */
bn_result bn_rt_frames_prepare(bn_rt_frames *r, const bn_rt_asset *a, const bn_rt_frame_desc *desc,
                                 bn_error *err);
/* The last frame's linear radiance (HDR target): w * h * 4 floats, rows
 * bottom to top; w, h receive the size (may be NULL). out NULL: only the size. */
bn_result bn_rt_frame_read_rgba32f(bn_rt_frames *r, float *out, int *w, int *h, bn_error *err);
/* Name of a compiled permutation ("surface_metal FRESNEL_MODEL_LAZANYI REFLECT_METHOD_LOCALIZED ..."). */
const char *bn_rt_frames_program_name(const bn_rt_frames *r, int program);

/* Short names for the CLI: "none", "classical", "box", "localized", "reference";
 * "fitted", "exact", "schlick"; "none", "fresnel", "reflection", "iterations",
 * "distance", "path", "vpl"; "auto", "mirror", "prefiltered", "clusters", "vpl";
 * "off", "unshadowed", "full", "ward", "roulette"; paths "none", "mirror",
 * "prefiltered", "clusters", "vpl". *_from_name returns -1 for an unknown name. */
const char *bn_rt_method_name(bn_rt_method m);
const char *bn_rt_fresnel_name(bn_rt_fresnel f);
const char *bn_rt_debug_name(bn_rt_debug d);
const char *bn_rt_glossy_name(bn_rt_glossy g);
const char *bn_rt_path_name(bn_rt_path p);
int bn_rt_method_from_name(const char *s);
int bn_rt_fresnel_from_name(const char *s);
int bn_rt_debug_from_name(const char *s);
int bn_rt_glossy_from_name(const char *s);

#ifdef __cplusplus
}
#endif
#endif
