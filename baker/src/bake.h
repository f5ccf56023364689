/* bake.h: the baker's internal header: the data of every stage and the stage
 * functions in pipeline order (bn_bake() in bake.c calls them in sequence).
 *
 *   1 load      bake_load.c      glTF -> flattened static scene (world space),
 *                                dynamic objects, materials, textures, lights
 *               bake_trace.c     Embree BVH over the static scene; ray queries
 *   2 analyse   bake_analyse.c   what each dynamic object needs; what is skipped
 *   3 vpl       bake_vpl.c       light paths -> VPLs (Thesis IV); clustering
 *   4 radiance  bake_radiance.c  static radiance L_s(y, w): emission + direct +
 *                                VPL indirect with the priority scheme
 *   5 probe     bake_probe.c     per dynamic object: radiance + distance cube,
 *               bake_prefilter.c box mip chain, GGX-prefiltered chain
 *   6 write     bake_write.c     extension blocks, VPL accessors, EXRs, glTF
 *               bake_report.c    report JSON, per-stage lines
 *
 * Conventions: world space of the default scene (node transforms applied),
 * float for geometry and radiance, double for accumulations. Every stage that
 * runs in parallel splits its work into fixed tasks whose random numbers
 * depend only on (seed, stage, task), so the output does not depend on the
 * thread count.
 */
#ifndef BAKE_H
#define BAKE_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_bake.h"
#include "bn/bn_error.h"
#include "bn/bn_exr.h"
#include "bn/bn_ext.h"
#include "bn/bn_gltf.h"
#include "bn/bn_math.h"

/* ---- shared utilities (bake_util.c) ---- */

/* PCG32 (O'Neill 2014): a small, fast, seedable generator. */
typedef struct bake_rng {
    uint64_t state, inc;
} bake_rng;
void bake_rng_seed(bake_rng *r, uint64_t seed, uint64_t stream);
uint32_t bake_rng_u32(bake_rng *r);
float bake_rng_float(bake_rng *r);   /* [0, 1) */
double bake_rng_double(bake_rng *r); /* [0, 1) */

/* Radical inverse of i in a prime base with a digit scramble seeded by
 * `scramble` (randomized Halton, Owen-style per-digit permutation by hash). */
double bake_halton(uint64_t i, int dim, uint32_t scramble);

/* Run fn(user, task, thread) for task = 0..tasks-1 on `threads` threads
 * (tasks are handed out in order; the result of a task must not depend on
 * which thread runs it). Stops early (returns BN_ERR_INTERRUPTED) when
 * bake_cancelled() becomes true. */
bn_result bake_parallel_for(int threads, size_t tasks, void (*fn)(void *user, size_t task, int thread), void *user);
int bake_cancelled(void);
int bake_thread_count(int requested); /* 0 -> online cores */

/* ---- stage 1: the static scene ---- */

typedef struct bake_texture {
    int width, height;
    const uint8_t *rgba8; /* 8-bit RGBA (owned by the glTF document), row 0 = v 0 */
    int srgb;             /* 1: colour data, decoded from sRGB to linear at lookup */
    int wrap_s, wrap_t;   /* GL enums: 10497 REPEAT, 33071 CLAMP_TO_EDGE, 33648 MIRRORED_REPEAT */
    float mean[4];        /* linear mean over the texture (emissive power estimates) */
} bake_texture;

typedef struct bake_material {
    int gltf_index;       /* the glTF material, -1 for the default material */
    float base_color[4];  /* linear baseColorFactor */
    int base_tex, base_uv;/* bake_texture index (-1) and TEXCOORD set */
    float metallic, roughness;
    int mr_tex, mr_uv;    /* metallicRoughnessTexture: G roughness, B metallic */
    float emission[3];    /* emissiveFactor x KHR_materials_emissive_strength */
    int emissive_tex, emissive_uv;
    int double_sided;
} bake_material;

typedef enum bake_light_type { BAKE_LIGHT_POINT = 1, BAKE_LIGHT_SPOT, BAKE_LIGHT_DIRECTIONAL } bake_light_type;

typedef struct bake_light {  /* KHR_lights_punctual, world space */
    bake_light_type type;
    float position[3];
    float direction[3];      /* unit, where the light points (the node's -Z) */
    float intensity[3];      /* color x intensity: cd (point, spot) or lux (directional) */
    float range;             /* 0 = infinite */
    float cos_inner, cos_outer;
} bake_light;

typedef struct bake_scene {
    /* static triangles, world space */
    size_t tri_count;
    float *position;         /* tri_count x 9 */
    float *normal;           /* tri_count x 9, unit vertex normals (geometric when absent) */
    float *uv0, *uv1;        /* tri_count x 6 each (0 when absent) */
    int32_t *material;       /* tri_count: index into materials */
    int32_t *node;           /* tri_count: the glTF node the triangle came from */
    bake_material *materials;
    size_t material_count;
    bake_texture *textures;
    size_t texture_count;
    bake_light *lights;
    size_t light_count;
    /* emissive triangles, sampled by emitted power */
    size_t emissive_count;
    uint32_t *emissive_tri;  /* triangle indices */
    double *emissive_cdf;    /* emissive_count, normalized, last = 1 */
    double emissive_power;   /* total emitted flux (sum of pi * luminance-weighted Le * area) */
    /* optional sky (lat-long, +Y up, u = 0 at -Z? see bake_sky_dir) */
    int has_sky;
    bn_image_rgbf sky;
    float sky_scale;
    double *sky_cdf;         /* width * height, by radiance x sin(theta) */
    double sky_power;        /* integral of luminance over the sphere */
    /* bounds of the static scene */
    double bounds_min[3], bounds_max[3], diagonal;
    /* Embree (bake_trace.c) */
    void *rtc_device, *rtc_scene;
} bake_scene;

typedef struct bake_dynamic {
    int node;                /* root node of the dynamic subtree */
    char name[64];
    double bounds_min[3], bounds_max[3]; /* world bounds at time 0 */
    int metal_materials;     /* distinct metal materials in the subtree */
    float min_roughness, max_roughness;  /* over its metal materials */
    /* filled by the analysis */
    int need_probe;
    double probe_position[3];
    int probe_size;
    int need_specular;
    int probe_index;         /* index in the extension's probes, -1 */
    char reason[200];        /* what is baked or skipped, and why */
} bake_dynamic;

/* A metal material of the document and what the baker writes for it. */
typedef struct bake_metal {
    int gltf_index;
    char metal[8];           /* measured metal symbol, "" */
    int source;              /* 0 --metal, 1 input block, 2 base colour (Gulbrandsen) */
    bn_ext_material ext;     /* ior, extinction, fitted fresnel, max error */
    double fallback_f0[3];   /* clamp(F0 of the truth, 0, 1) for the core baseColorFactor */
} bake_metal;

typedef struct bake_vpls {
    size_t count;
    float *position, *normal, *flux; /* count x 3 each */
    int32_t *depth;          /* 0: on an emitter (direct light), >= 1: a diffuse bounce */
} bake_vpls;

typedef struct bake_probe_result {
    int dynamic;             /* index into the dynamic objects */
    bn_cube_chain radiance;  /* with distance */
    bn_cube_chain specular;  /* levels 0 when not needed */
    double *specular_roughness;
    double far_distance;
    double influence_min[3], influence_max[3];
} bake_probe_result;

/* Everything the pipeline carries between stages. */
typedef struct bake_ctx {
    const bn_bake_desc *desc;
    bn_bake_stats *stats;
    int threads;
    bn_gltf_doc *doc;
    const bn_gltf_view *view;
    bake_scene scene;
    bake_dynamic *dynamic;
    size_t dynamic_count;
    char *node_is_dynamic;   /* node_count flags */
    bake_metal *metals;
    size_t metal_count;
    int need_vpl_output;
    bake_vpls vpls_all;      /* used by the radiance stage */
    bake_vpls vpls_out;      /* clustered, written */
    bake_probe_result *probes;
    size_t probe_count;
    double vpl_clamp;        /* resolved clamp distance */
    char **skipped;          /* analysis notes for the report */
    size_t skipped_count;
    char **outputs;          /* files written (for the summary and cleanup) */
    size_t output_count;
} bake_ctx;

/* ---- ray queries (bake_trace.c) ---- */

typedef struct bake_hit {
    int hit;
    float t;
    uint32_t tri;
    float u, v;              /* barycentrics of vertices 1 and 2 */
} bake_hit;

bn_result bake_trace_build(bake_scene *s, int threads, bn_error *err);
void bake_trace_free(bake_scene *s);
/* Closest hit on (tmin, tmax); dir need not be unit (t is in its units). */
void bake_trace_closest(const bake_scene *s, const float org[3], const float dir[3], float tmin, float tmax,
                        bake_hit *hit);
/* 1 if anything blocks the segment (tmin, tmax). */
int bake_trace_occluded(const bake_scene *s, const float org[3], const float dir[3], float tmin, float tmax);

/* A surface point: where a ray hit, shading data resolved. */
typedef struct bake_surface {
    float p[3];
    float ng[3];             /* unit geometric normal, facing the incoming ray */
    float ns[3];             /* unit shading normal, same hemisphere as ng */
    float uv[2];
    int material;
    float albedo[3];         /* Lambertian reflectance: baseColor x texture x (1 - metallic) */
    float emission[3];       /* emitted radiance (one-sided unless double-sided) */
} bake_surface;

/* Resolve a hit of a ray with direction dir into a surface. */
void bake_surface_at(const bake_scene *s, const bake_hit *h, const float dir[3], bake_surface *out);
/* Bilinear texture lookup with the texture's wrap modes (linear RGBA). */
void bake_texture_sample(const bake_texture *t, float u, float v, float out[4]);
void bake_texture_init(void); /* build the sRGB table before threads start */
/* Sky radiance in a world direction (0 without a sky). */
void bake_sky_radiance(const bake_scene *s, const float dir[3], float out[3]);

/* ---- the stages ---- */

bn_result bake_load(bake_ctx *c, bn_error *err);             /* bake_load.c */
/* bake_load.c's glTF helpers, shared with the reference renderer: a node's
 * local matrix (matrix, else TRS), and an accessor read as floats with
 * `comps` components (malloc'd, *count elements; NULL with err set). */
bn_mat4d bake_node_local(const bn_gltf_node *n);
float *bake_read_floats(const bake_ctx *c, int acc, int comps, size_t *count, bn_error *err);
bn_result bake_analyse(bake_ctx *c, bn_error *err);          /* bake_analyse.c */
bn_result bake_vpl(bake_ctx *c, bn_error *err);              /* bake_vpl.c */

/* Static radiance (bake_radiance.c). Prepared once (sorting, clamp), then
 * evaluated at any surface point toward wo (unit, from the point to the
 * viewer). Thread-safe; rng is the caller's per-task generator. */
typedef struct bake_radiance_stats {
    double shadow_traced, shadow_skipped, rays;
} bake_radiance_stats;
typedef struct bake_radiance bake_radiance; /* opaque */
bn_result bake_radiance_prepare(const bake_ctx *c, bn_bake_visibility vis, double tau, bake_radiance **out,
                                bn_error *err);
void bake_radiance_eval(const bake_radiance *r, const bake_surface *y, const float wo[3], bake_rng *rng, float out[3],
                        bake_radiance_stats *st);
void bake_radiance_free(bake_radiance *r);

/* Render the level-0 cube of a probe at o (bake_probe.c): per texel, `spp`
 * jittered rays for radiance (stratified in the texel, seeded by (seed, face,
 * texel row)) and the texel-centre ray for the distance; shade(user, y, wo,
 * rng, out) gives the radiance leaving surface y toward wo; rays that escape
 * get the sky and distance far_distance. Then the solid-angle-weighted box
 * mip chain (radiance; distance over the children below far). */
typedef void (*bake_shade_fn)(void *user, const bake_surface *y, const float wo[3], bake_rng *rng, float out[3]);
bn_result bake_probe_render(const bake_scene *s, const double o[3], int size, int spp, double far_distance,
                            bake_shade_fn shade, void *user, uint64_t seed, int threads, bn_cube_chain *out,
                            double *rays, bn_error *err);
/* The box-filtered chain below level 0 (exact texel solid angles). */
void bake_probe_downsample(bn_cube_chain *c, double far_distance);

bn_result bake_probes(bake_ctx *c, const bake_radiance *rad, bn_error *err); /* bake_probe.c */
/* GGX-prefiltered chain from a radiance chain (bake_prefilter.c). */
bn_result bake_prefilter_ggx(const bn_cube_chain *radiance, int size, const double *roughness, int levels,
                             int samples, int threads, bn_cube_chain *out, bn_error *err);
bn_result bake_write(bake_ctx *c, bn_error *err);            /* bake_write.c */
bn_result bake_report_write(const bake_ctx *c, bn_error *err); /* bake_report.c */
/* The settings and per-stage statistics as JSON: the extension's "bake"
 * object (full = 0) or the whole -r report (full = 1: also what was baked or
 * skipped and why, per object and material, and the outputs). */
bn_json *bake_report_json(const bake_ctx *c, int full);

void bake_ctx_free(bake_ctx *c);

/* Log a line through the desc's callback (printf-style). */
void bake_log(const bake_ctx *c, int verbose, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
void bake_progress(const bake_ctx *c, bn_bake_stage stage, double done, double total);

#endif
