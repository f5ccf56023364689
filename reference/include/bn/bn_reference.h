/* bn_reference.h: the reference renderer (`burnish reference`): an Embree
 * path tracer of the frame the runtime renders, so that the difference
 * between a runtime image and the reference measures the runtime's
 * approximations alone.
 *
 *   bn_ref_scene_desc sd; bn_ref_scene_desc_defaults(&sd);
 *   sd.input = "baked/level.gltf"; sd.data_dir = "data";
 *   bn_ref_scene *s; bn_ref_scene_open(&sd, &s, &err);
 *   bn_ref_frame_desc fd; bn_ref_frame_desc_defaults(&fd);
 *   fd.width = 256; fd.height = 256; fd.spp = 64;
 *   fd.ray = my_camera_ray; fd.node_world = my_animation;  // e.g. the runtime's
 *   bn_ref_image im; bn_ref_render(s, &fd, &im, &stats, &err);
 *   ... im.rgba (linear radiance, rows bottom to top, as the runtime reads back)
 *   bn_ref_image_free(&im); bn_ref_scene_close(s);
 *
 * What is traced (the "default" mode):
 *   - the static scene is the baker's (bake_load: the same flattening, the
 *     same dynamic/static split); its radiance L_s is evaluated by the very
 *     code the baker fills the probes with (scn_radiance_eval, with the VPL
 *     set the baker's stages rebuild from the file's "bake" settings and
 *     seed), so the static radiance a metal reflects is the bake's own;
 *   - dynamic meshes are placed by node_world (the frame's animation) and
 *     traced with the static scene (Embree, one scene per frame); every
 *     instance of an EXT_mesh_gpu_instancing node is its own object at
 *     world(node) x TRS_i; a skinned or morphed mesh is posed per frame
 *     (bn_gltf_pose_primitive: the joints' node_world matrices, the morph
 *     weights animated at fd.time);
 *   - materials are read per texel: every texture through its TEXCOORD set and
 *     KHR_texture_transform; metallic m = metallicFactor x texture B and
 *     roughness = roughnessFactor x texture G; a point with metallic m is the
 *     spec's mix(dielectric, metal, m), sampled as the metal with probability
 *     m and as the Lambertian dielectric (base colour) otherwise (m = 1: the
 *     metal, m = 0: the dielectric, no random number drawn);
 *   - a dynamic metal (metallic 1 at the point) is GGX (bn_brdf.h: D, height-
 *     correlated Smith G2, VNDF sampling) with the exact conductor Fresnel at
 *     v.h: the spectral RGB truth of its measured metal (bn_fresnel_fit.h,
 *     from the BURNISH_metals block's "metal" and the data directory), else
 *     the exact Fresnel of the block's per-channel ior/extinction, else
 *     Schlick from the base colour (core glTF, no block). Light reaches it by
 *     multiple importance sampling (Veach 1997, power heuristic, one BSDF and
 *     one light sample per vertex): the emissive triangles by power, the sky
 *     by a luminance table (mixed with 10 % uniform), the punctual lights
 *     (KHR_lights_punctual) with a shadow ray each. A BSDF ray that hits the
 *     static scene takes L_s there (its emission MIS-weighted, the reflected
 *     part in full); one that hits a metal continues (up to max_depth metal
 *     vertices);
 *   - dynamic non-metals are Lambertian (base colour) with L_s evaluated at
 *     their points by the baker's code (they do not appear in the bake, so
 *     their light is the static scene's).
 * The metal mask of the image (bn_ref_image.metal) marks primary hits with
 * metallic >= 0.5 at the point.
 * `full`: the static scene is path traced too (true global illumination with
 * the dynamic objects in it, Lambertian surfaces as the baker models them,
 * next-event estimation with MIS at every diffuse vertex, Russian roulette
 * after 3 bounces): the difference to the default mode is the bake's own
 * error (VPLs, clamping, the priority scheme).
 *
 * Pixels: the ray of fd.ray through pixel (px + 0.5, py + 0.5), the sample
 * the rasterizer takes (fd.jitter = 1: uniformly within the pixel).
 * Deterministic: sample s of pixel p draws from a PCG32 stream of (seed, p);
 * the image does not depend on the thread count.
 * Never non-finite: every sample is checked; a NaN or Inf sample counts in
 * stats.bad_samples and contributes 0.
 *
 * The library never prints; progress goes to the callback.
 */
#ifndef BN_REFERENCE_H
#define BN_REFERENCE_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The world-space ray through pixel (px, py) (pixel centres at + 0.5, rows
 * counted from the bottom, GL window coordinates) of a w x h frame; dir unit.
 * bn_rt_camera_ray has this signature apart from the user pointer. */
typedef void (*bn_ref_ray_fn)(void *user, int w, int h, double px, double py, double origin[3], double dir[3]);
/* The world matrix (column-major, m[col * 4 + row]) of glTF node `node` in
 * the frame; return 0 when unknown (the rest pose is used). */
typedef int (*bn_ref_node_world_fn)(void *user, int node, double m[16]);

/* Scene description: zero is every field's default ({0} plus an input).
 *   input        the level (a baked glTF: its "bake" settings rebuild the bake's
 *                VPLs and radiance; any other level: the baker's defaults)
 *   data_dir     measured metals and CIE tables (data/); NULL: no spectral truth
 *   sky          lat-long EXR the bake used (the file records only its name);
 *                NULL: none
 *   sky_scale    0: the bake's setting (1 when absent)
 *   threads      0: all cores
 *   fresnel_one  1: F = 1 on every metal (the white-furnace test)
 *   allow_outside_uris  as the baker's
 *   log          one line per call (what was rebuilt, warnings) */
typedef struct bn_ref_scene_desc {
    const char *input;
    const char *data_dir;
    const char *sky;
    double sky_scale;
    int threads;
    int fresnel_one;
    int allow_outside_uris;
    uint64_t max_memory; /* the memory budget (bn_budget.h; 0: the default) */
    void (*log)(void *user, const char *line);
    void *user;
} bn_ref_scene_desc;

void bn_ref_scene_desc_defaults(bn_ref_scene_desc *d);

typedef struct bn_ref_scene bn_ref_scene;

/* Load the level, rebuild the bake's static radiance (stages load and vpl,
 * the radiance evaluator), read the dynamic meshes and metals.
 * Errors: BN_ERR_IO / BN_ERR_PARSE (the file), BN_ERR_INVALID,
 * BN_ERR_INVALID_ARG (the desc), BN_ERR_OUT_OF_MEMORY, BN_ERR_INTERNAL. */
bn_result bn_ref_scene_open(const bn_ref_scene_desc *d, bn_ref_scene **out, bn_error *err);
void bn_ref_scene_close(bn_ref_scene *s);

typedef struct bn_ref_scene_info {
    size_t static_triangles, dynamic_triangles;
    int dynamic_meshes, metal_materials, spectral_metals;
    size_t vpls;                 /* the bounce VPLs L_s evaluates */
    int has_sky;
    int bake_settings;           /* 1: the file's "bake" settings were used */
    unsigned long seed;          /* the bake seed used for the VPLs */
} bn_ref_scene_info;
void bn_ref_scene_get_info(const bn_ref_scene *s, bn_ref_scene_info *info);
/* The first glTF node (index order) whose own mesh has a dynamic metal
 * triangle; -1 when none. */
int bn_ref_scene_first_metal_node(const bn_ref_scene *s);

/* Frame description: zero is every field's default, so {0} plus a size and a
 * ray is valid (bn_ref_frame_desc_defaults writes the defaults out).
 *   width, height   the frame (1 .. 16384)
 *   spp             samples per pixel (0: 64)
 *   seed            0: 1; BN_REF_SEED_ZERO: the seed 0
 *   full            0: L_s from the bake's code (default); 1: path-trace the static scene
 *   max_depth       metal vertices per path (default 8); full: diffuse bounces too (default 16)
 *   metal_only      1: pixels whose primary hit is not a dynamic metal are not
 *                   traced (0); for comparisons over metal pixels
 *   jitter          1: sample positions uniform in the pixel; 0 (default): the centre
 *   znear           rays start this far along the view axis (forward, unit); 0: at the origin
 *   forward         the camera's unit forward axis (for znear); NULL: along each ray
 *   ray, ray_user   required
 *   node_world, node_user   NULL: every node at its rest pose
 *   time            seconds: the animated morph weights of skinned/morphed
 *                   dynamic meshes are sampled at it (the node matrices come
 *                   from node_world, which should be sampled at the same time)
 *   progress        called with rows done (from the calling thread) */
typedef struct bn_ref_frame_desc {
    int width, height;
    int spp;
    uint64_t seed;
    int full;
    int max_depth;
    int metal_only;
    int jitter;
    double znear;
    const double *forward;
    bn_ref_ray_fn ray;
    void *ray_user;
    bn_ref_node_world_fn node_world;
    void *node_user;
    double time;
    void (*progress)(void *user, int rows_done, int rows);
    void *progress_user;
} bn_ref_frame_desc;

#define BN_REF_SEED_ZERO UINT64_MAX
void bn_ref_frame_desc_defaults(bn_ref_frame_desc *d);

/* The image: rgba = w * h * 4 floats (alpha 1 where a ray hit geometry, 0
 * where it escaped), rows bottom to top; object = w * h: the primary hit's
 * glTF node (-1: none), metal = w * h: 1 where the primary hit is a dynamic
 * metal. */
typedef struct bn_ref_image {
    int width, height;
    float *rgba;
    int32_t *object;
    uint8_t *metal;
} bn_ref_image;

void bn_ref_image_free(bn_ref_image *im);

typedef struct bn_ref_stats {
    double seconds;
    double rays;                 /* rays traced by the reference itself */
    double radiance_evals;       /* L_s evaluations (default mode) */
    double bad_samples;          /* non-finite samples dropped (0 unless a bug) */
    size_t metal_pixels;
} bn_ref_stats;

/* Render one frame. Thread-safe per scene only for one call at a time.
 * BN_ERR_INVALID_ARG (bad desc), BN_ERR_OUT_OF_MEMORY, BN_ERR_INTERNAL (Embree),
 * BN_ERR_INTERRUPTED (bn_ref_cancel). */
bn_result bn_ref_render(bn_ref_scene *s, const bn_ref_frame_desc *d, bn_ref_image *out, bn_ref_stats *stats,
                        bn_error *err);

/* Ask a running render to stop (async-signal-safe). */
void bn_ref_cancel(void);

#ifdef __cplusplus
}
#endif
#endif
