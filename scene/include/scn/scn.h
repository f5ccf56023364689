/* scn.h: the scene layer under the baker and the reference renderer (not a
 * public API: bn/bn_bake.h and bn/bn_reference.h are). Both read a level the
 * same way and evaluate the same static radiance, so what they share lives
 * here, prefix scn_:
 *
 *   scn_util.c      PCG32, randomized Halton, SplitMix64, CDF lookup, the
 *                   deterministic parallel-for and its cancel flag, logging
 *   scn_load.c      glTF -> flattened world-space static scene: triangles,
 *                   materials, textures, punctual lights, emitters, sky; the
 *                   static/dynamic split of the nodes
 *   scn_trace.c     Embree BVH over the static scene; ray queries
 *   scn_surface.c   a hit resolved into shading data; texture and sky lookups
 *   scn_vpl.c       light paths -> VPLs (Thesis IV); the deterministic
 *                   clustering; the bounce set the radiance evaluates
 *   scn_radiance.c  static radiance L_s(y, w): emission + direct + VPL
 *                   indirect with the priority scheme
 *
 * Conventions: world space of the default scene (node transforms applied),
 * float for geometry and radiance, double for accumulations. Every stage that
 * runs in parallel splits its work into fixed tasks whose random numbers
 * depend only on (seed, stage, task), so the output does not depend on the
 * thread count. The layer never prints: lines go to a scn_log_fn.
 */
#ifndef SCN_H
#define SCN_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include "bn/bn_vpl.h"
#include "bn/bn_error.h"
#include "bn/bn_exr.h"
#include "bn/bn_ext.h"
#include "bn/bn_gltf.h"
#include "bn/bn_math.h"

/* ---- utilities (scn_util.c) ---- */

/* PCG32 (O'Neill 2014): a small, fast, seedable generator. */
typedef struct scn_rng {
    uint64_t state, inc;
} scn_rng;
void scn_rng_seed(scn_rng *r, uint64_t seed, uint64_t stream);
uint32_t scn_rng_u32(scn_rng *r);
float scn_rng_float(scn_rng *r);   /* [0, 1) */
double scn_rng_double(scn_rng *r); /* [0, 1) */

/* SplitMix64 (Steele, Lea, Flood 2014): a 64-bit hash for seeds and keys. */
uint64_t scn_splitmix64(uint64_t x);

/* Radical inverse of i in a prime base with a digit scramble seeded by
 * `scramble` (randomized Halton, Owen-style per-digit permutation by hash). */
double scn_halton(uint64_t i, int dim, uint32_t scramble);

/* First k with cdf[k] > u (cdf non-decreasing over n > 0 entries, last = 1):
 * *p = the probability of k; u_rest (may be NULL) = u remapped into [0, 1)
 * inside k's interval. */
size_t scn_cdf_pick(const double *cdf, size_t n, double u, double *p, double *u_rest);

/* Run fn(user, task, thread) for task = 0..tasks-1 on `threads` threads
 * (tasks are handed out in order; the result of a task must not depend on
 * which thread runs it). Stops early (returns BN_ERR_INTERRUPTED) when
 * scn_cancelled() becomes true. */
bn_result scn_parallel_for(int threads, size_t tasks, void (*fn)(void *user, size_t task, int thread), void *user);
void scn_cancel(void);                /* async-signal-safe */
int scn_cancelled(void);
int scn_thread_count(int requested);  /* 0 -> online cores */

/* One log line: verbose 1 for the -v stage lines, 0 for warnings. */
typedef void (*scn_log_fn)(void *user, int verbose, const char *line);
void scn_log(scn_log_fn fn, void *user, int verbose, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
void scn_vlog(scn_log_fn fn, void *user, int verbose, const char *fmt, va_list ap) __attribute__((format(printf, 4, 0)));

/* Grow `n` parallel arrays (arrays[i] points at the array pointer, of
 * elements of size[i] bytes) so that count + more elements fit; *cap doubles
 * from first_cap. Returns 0 on overflow or out of memory (arrays that were
 * reallocated stay valid, *cap unchanged). */
int scn_grow_arrays(size_t count, size_t more, size_t *cap, size_t first_cap, void **const arrays[],
                    const size_t size[], int n);

/* ---- the static scene (scn_load.c) ---- */

typedef struct scn_texture {
    int width, height;
    const uint8_t *rgba8; /* 8-bit RGBA (owned by the glTF document), row 0 = v 0 */
    int srgb;             /* 1: colour data, decoded from sRGB to linear at lookup */
    int wrap_s, wrap_t;   /* GL enums: 10497 REPEAT, 33071 CLAMP_TO_EDGE, 33648 MIRRORED_REPEAT */
    float mean[4];        /* linear mean over the texture (emissive power estimates) */
} scn_texture;

/* KHR_texture_transform of one texture slot: uv' = (x[0] u + x[1] v + x[2],
 * x[3] u + x[4] v + x[5]) (bn_gltf_texture_ref.uv_transform); on = 0: identity
 * (so a zeroed material has none). docs/conventions.md "Texture coordinates". */
typedef struct scn_uv_xf {
    int on;
    float x[6];
} scn_uv_xf;

typedef struct scn_material {
    int gltf_index;       /* the glTF material, -1 for the default material */
    float base_color[4];  /* linear baseColorFactor */
    int base_tex, base_uv;/* scn_texture index (-1) and TEXCOORD set (0 .. BN_GLTF_MAX_TEXCOORD - 1) */
    float metallic, roughness;
    int mr_tex, mr_uv;    /* metallicRoughnessTexture: G roughness, B metallic */
    float emission[3];    /* emissiveFactor x KHR_materials_emissive_strength */
    int emissive_tex, emissive_uv;
    int double_sided;
    scn_uv_xf base_xf, mr_xf, emissive_xf; /* KHR_texture_transform per slot */
} scn_material;

typedef enum scn_light_type { SCN_LIGHT_POINT = 1, SCN_LIGHT_SPOT, SCN_LIGHT_DIRECTIONAL } scn_light_type;

typedef struct scn_light {  /* KHR_lights_punctual, world space */
    scn_light_type type;
    float position[3];
    float direction[3];      /* unit, where the light points (the node's -Z) */
    float intensity[3];      /* color x intensity: cd (point, spot) or lux (directional) */
    float range;             /* 0 = infinite */
    float cos_inner, cos_outer;
} scn_light;

typedef struct scn_scene {
    /* static triangles, world space */
    size_t tri_count;
    float *position;         /* tri_count x 9 */
    float *normal;           /* tri_count x 9, unit vertex normals (geometric when absent) */
    float *uv0;              /* tri_count x 6: TEXCOORD_0 (0 when absent) */
    /* TEXCOORD_n for n >= 1, tri_count x 6 each, stored only for the sets a
     * material's texture reads (NULL otherwise: such a lookup reads TEXCOORD_0);
     * uvn[0] is unused (NULL). scn_tri_uv picks the array of a set. */
    float *uvn[BN_GLTF_MAX_TEXCOORD];
    int32_t *material;       /* tri_count: index into materials */
    int32_t *node;           /* tri_count: the glTF node the triangle came from */
    scn_material *materials;
    size_t material_count;
    scn_texture *textures;
    size_t texture_count;
    scn_light *lights;
    size_t light_count;
    /* emissive triangles, sampled by emitted power */
    size_t emissive_count;
    uint32_t *emissive_tri;  /* triangle indices */
    double *emissive_cdf;    /* emissive_count, normalized, last = 1 */
    double emissive_power;   /* total emitted flux (sum of pi * luminance-weighted Le * area) */
    /* optional sky (lat-long, +Y up, see scn_sky_radiance) */
    int has_sky;
    bn_image_rgbf sky;
    float sky_scale;
    double *sky_cdf;         /* width * height, by radiance x sin(theta) */
    double sky_power;        /* integral of luminance over the sphere */
    /* bounds of the static scene */
    double bounds_min[3], bounds_max[3], diagonal;
    /* Embree (scn_trace.c) */
    void *rtc_device, *rtc_scene;
} scn_scene;

/* The bake's settings when nothing else is said: the baker's defaults for a
 * zero field of bn_bake_desc, the reference's for a level without the
 * bake's "settings". */
#define SCN_DEFAULT_SKY_SCALE 1.0
#define SCN_DEFAULT_BASE_COLOR 0.5      /* the default material's grey */
#define SCN_DEFAULT_METALLIC 0.0
#define SCN_DEFAULT_ROUGHNESS 1.0
#define SCN_DEFAULT_VPL_THRESHOLD 0.02  /* tau of the priority scheme (Ward's classic value is 0.1) */
enum { SCN_DEFAULT_VPL_PATHS = 20000, SCN_DEFAULT_VPL_DEPTH = 4, SCN_DEFAULT_VPL_OUT = 1024,
       SCN_DEFAULT_VPL_BAKE = 4096, SCN_DEFAULT_SEED = 1 };

/* What scn_level_load reads and how. */
typedef struct scn_load_desc {
    const char *input;                 /* .gltf or .glb */
    int allow_outside_uris;
    uint64_t max_memory;               /* the memory budget (bn_budget.h; 0: the default) */
    /* Selectors that make nodes dynamic (docs/conventions.md "Dynamic selectors"):
     *   GLOB        fnmatch glob on the node's name; "*" matches every node,
     *               named or not (other globs match named nodes only)
     *   #N          the node of index N
     *   mesh:GLOB   the nodes whose mesh's name matches GLOB
     *   /nodes/N    a JSON pointer to a node
     * A malformed or out-of-range "#N" or "/nodes/N" is an error naming it.
     * How many nodes each one matched: scn_level.selector_matches. */
    const char *const *dynamic;
    size_t dynamic_count;
    int default_material;              /* 1: primitives without a material get the values below */
    double default_base_color[3], default_metallic, default_roughness;
    const char *sky;                   /* lat-long EXR, or NULL */
    double sky_scale;                  /* <= 0: 1 */
    scn_log_fn log;                    /* may be NULL */
    void *user;
} scn_load_desc;

/* A loaded level: the document and its static scene.
 * Dynamic: a node whose BURNISH_metals object says {"dynamic": true}, a node
 * an animation targets, a node a `dynamic` selector names, all their
 * descendants, and a skinned node one of whose joints is dynamic (its mesh
 * moves with the skeleton). Transforms are the nodes' own (the rest pose);
 * skinned and morphed static meshes are posed there (bn_gltf_pose_primitive,
 * default weights). docs/conventions.md §5. */
typedef struct scn_level {
    const char *input;       /* the desc's (for messages) */
    bn_gltf_doc *doc;
    const bn_gltf_view *view;
    bn_ext_doc *ext;         /* the document's BURNISH_metals, parsed once */
    scn_scene scene;
    char *node_is_dynamic;   /* node_count flags */
    char *in_scene;          /* node_count: reached from the default scene */
    int *parent;             /* node_count: the parent node, -1 (every node, in the scene or not) */
    int *order;              /* the in_scene nodes, parents before children */
    size_t order_count;
    bn_mat4d *world;         /* node_count: world matrices of the rest pose (in_scene nodes) */
    /* Per node: its instances (EXT_mesh_gpu_instancing; a node without it has
     * one) and their world matrices world(node) x TRS_i of the rest pose:
     * instance i of node n is instance_world[instance_first[n] + i]. Instances
     * apply to the node's own mesh only, not to its children. A dynamic
     * instanced node is one dynamic object per instance. */
    size_t *instance_count;  /* node_count (1 unless instanced) */
    size_t *instance_first;  /* node_count */
    bn_mat4d *instance_world;
    /* selector_matches[i]: how many nodes scn_load_desc.dynamic[i] matched
     * (nodes of the default scene or not; 0: it matched nothing). */
    size_t *selector_matches;
    size_t selector_count;
    /* Primitives the static scene skipped because they carry no area:
     * POINTS (mode 0) and LINES / LINE_LOOP / LINE_STRIP (modes 1-3). */
    size_t skipped_points, skipped_lines;
} scn_level;

/* Load the glTF, classify the nodes, flatten the static scene, gather the
 * materials, textures, lights, emitters and the sky. The Embree BVH is not
 * built (scn_trace_build). On failure *lv keeps what was read; free it with
 * scn_level_free either way. */
bn_result scn_level_load(const scn_load_desc *d, scn_level *lv, bn_error *err);
void scn_level_free(scn_level *lv);
/* Free the arrays of a scene (and its BVH) and zero it. */
void scn_scene_free(scn_scene *s);

/* A node's local matrix (matrix, else TRS). */
bn_mat4d scn_node_local(const bn_gltf_node *n);
/* An accessor read as floats with `comps` components (malloc'd, *count
 * elements; NULL with err set). */
float *scn_read_floats(const scn_level *lv, int acc, int comps, size_t *count, bn_error *err);
/* The TEXCOORD_n accessor of a primitive (-1 when absent), n < BN_GLTF_MAX_TEXCOORD. */
int scn_prim_texcoord(const bn_gltf_primitive *pr, int n);
/* Index k[0..2] of triangle t of a primitive of `mode` (triangles, strip, fan). */
void scn_tri_corners(int mode, size_t t, size_t k[3]);
/* 1 if the primitive mode has triangles (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN). */
int scn_mode_has_area(int mode);
/* Does selector `sel` (scn_load_desc.dynamic syntax) name node `node`?
 * 1 yes, 0 no, -1 the selector is malformed (err names it). */
int scn_selector_match(const bn_gltf_view *v, const char *sel, int node, bn_error *err);
/* The default pose of every node (node_count x 16 doubles, column-major, the
 * layout bn_gltf_pose_primitive takes) from lv->world. malloc'd; NULL on out of memory. */
double *scn_level_pose(const scn_level *lv);
/* A texture coordinate through a slot's transform (KHR_texture_transform). */
void scn_uv_apply(const scn_uv_xf *xf, const float uv[2], float out[2]);
/* The TEXCOORD_n array of a scene (TEXCOORD_0 when set n is not stored). */
const float *scn_tri_uv(const scn_scene *s, int set);

/* ---- ray queries (scn_trace.c) ---- */

typedef struct scn_hit {
    int hit;
    float t;
    uint32_t tri;
    float u, v;              /* barycentrics of vertices 1 and 2 */
} scn_hit;

bn_result scn_trace_build(scn_scene *s, int threads, bn_error *err);
void scn_trace_free(scn_scene *s);
/* Closest hit on (tmin, tmax); dir need not be unit (t is in its units). */
void scn_trace_closest(const scn_scene *s, const float org[3], const float dir[3], float tmin, float tmax,
                       scn_hit *hit);
/* 1 if anything blocks the segment (tmin, tmax). */
int scn_trace_occluded(const scn_scene *s, const float org[3], const float dir[3], float tmin, float tmax);
/* The same on any Embree scene (an RTCScene): *geom (may be NULL) gets the
 * hit's geometry id. */
void scn_rtc_closest(void *rtc_scene, const float org[3], const float dir[3], float tmin, float tmax, scn_hit *hit,
                     unsigned *geom);
int scn_rtc_occluded(void *rtc_scene, const float org[3], const float dir[3], float tmin, float tmax);
/* Rays refused before Embree since the process started (non-finite or beyond
 * Embree's range; scn_trace.c): 0 unless something upstream is wrong. */
unsigned long scn_trace_invalid_rays(void);

/* ---- surfaces (scn_surface.c) ---- */

/* A surface point: where a ray hit, shading data resolved. */
typedef struct scn_surface {
    float p[3];
    float ng[3];             /* unit geometric normal, facing the incoming ray */
    float ns[3];             /* unit shading normal, same hemisphere as ng */
    float uv[2];
    int material;
    float base[3];           /* baseColorFactor x baseColorTexture (linear) */
    float metallic, roughness; /* factor x metallicRoughnessTexture .b / .g at the point */
    float albedo[3];         /* Lambertian reflectance: base x (1 - metallic) */
    float emission[3];       /* emitted radiance (one-sided unless double-sided) */
} scn_surface;

/* The material part of a surface at barycentrics (w, u, v) of triangle t:
 * uv, base, metallic, roughness, albedo, emission (front: the side the
 * geometric normal faces; a one-sided material emits there only). uv[k]:
 * TEXCOORD_k per triangle (6 floats each; NULL: TEXCOORD_0; uv[0] NULL: 0).
 * Every texture lookup goes through its slot's TEXCOORD set and transform. */
void scn_shade_material(const scn_scene *s, int material, const float *const uv[BN_GLTF_MAX_TEXCOORD], size_t t,
                        float w, float u, float v, int front, scn_surface *o);
/* Resolve a hit of a ray with direction dir into a surface. */
void scn_surface_at(const scn_scene *s, const scn_hit *h, const float dir[3], scn_surface *out);
/* Bilinear texture lookup with the texture's wrap modes (linear RGBA). */
void scn_texture_sample(const scn_texture *t, float u, float v, float out[4]);
void scn_texture_init(void); /* build the sRGB table before threads start */
/* Sky radiance in a world direction (0 without a sky). */
void scn_sky_radiance(const scn_scene *s, const float dir[3], float out[3]);

/* ---- virtual point lights (scn_vpl.c) ---- */

typedef struct scn_vpls {
    size_t count;
    float *position, *normal, *flux; /* count x 3 each */
    int32_t *depth;          /* 0: on an emitter (direct light), >= 1: a diffuse bounce */
} scn_vpls;

/* Allocate n zeroed VPLs (0 on out of memory, v zeroed); free. */
int scn_vpls_alloc(scn_vpls *v, size_t n);
void scn_vpls_free(scn_vpls *v);

/* Trace `paths` light paths of at most `depth` diffuse bounces (clamped to
 * 0..64) from the scene's lights (the stage key and `seed` pick the random
 * numbers): *all = every VPL, sorted by decreasing flux luminance. *rays
 * (may be NULL) gets the rays traced. */
bn_result scn_vpl_trace(const scn_scene *s, long paths, int depth, unsigned long seed, int threads, scn_vpls *all,
                        double *rays, bn_error *err);
/* The deterministic median-split clustering of `in` down to k VPLs (flux
 * conserved), sorted by decreasing flux luminance. */
bn_result scn_vpl_cluster(const scn_scene *s, const scn_vpls *in, size_t k, scn_vpls *out, bn_error *err);
/* The set the static radiance evaluates: the bounce VPLs of *all (depth >=
 * 1), clustered to at most bake_max (0: all) when there are more; replaces
 * *all (which is left whole when no clustering is needed). */
bn_result scn_vpl_radiance_set(const scn_scene *s, int bake_max, scn_vpls *all, bn_error *err);

/* ---- static radiance (scn_radiance.c) ----
 * Prepared once (sorting, clamp), then evaluated at any surface point toward
 * wo (unit, from the point to the viewer). Thread-safe; rng is the caller's
 * per-task generator. */
typedef struct scn_radiance_stats {
    double shadow_traced, shadow_skipped, rays;
} scn_radiance_stats;
typedef struct scn_radiance scn_radiance; /* opaque */
/* vpls: the bounce set (scn_vpl_radiance_set); clamp: the geometry-term
 * clamp distance (<= 0: 1 % of the scene's diagonal). */
bn_result scn_radiance_prepare(const scn_scene *s, const scn_vpls *vpls, double clamp, bn_vpl_mode vis,
                               double tau, scn_radiance **out, bn_error *err);
void scn_radiance_eval(const scn_radiance *r, const scn_surface *y, const float wo[3], scn_rng *rng, float out[3],
                       scn_radiance_stats *st);
void scn_radiance_free(scn_radiance *r);

#endif
