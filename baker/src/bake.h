/* bake.h: the baker's internal header: the data of every stage and the stage
 * functions in pipeline order (bn_bake() in bake.c calls them in sequence).
 * The level, the static scene, ray queries, sampling, the VPL light paths
 * and the static radiance are the scene layer's (scn/scn.h), shared with the
 * reference renderer.
 *
 *   1 load      bake_load.c      the level (scn_level_load), dynamic objects
 *                                and their bounds, the Embree BVH
 *   2 analyse   bake_analyse.c   what each dynamic object needs; what is skipped
 *   3 vpl       bake_vpl.c       light paths (scn_vpl_trace); the written set
 *                                clustered; the radiance set
 *   4 radiance  scn_radiance.c   static radiance L_s(y, w): emission + direct +
 *                                VPL indirect with the priority scheme
 *   5 probe     bake_probe.c     per dynamic object: radiance + distance cube,
 *               bake_prefilter.c box mip chain, GGX-prefiltered chain
 *   6 write     bake_write.c     extension blocks, VPL accessors, EXRs, glTF
 *               bake_report.c    report JSON, per-stage lines
 *   bake_log.c  the context's log, progress and cleanup, shared by the stages
 *
 * Conventions: those of scn/scn.h (world space, float geometry, double
 * accumulations, outputs independent of the thread count).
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
#include "scn/scn.h"

/* A texel is metal where m = metallicFactor x metallicRoughnessTexture.b
 * reaches this (the spec's mix weight m: at least half conductor). */
#define BAKE_METAL_MIN_METALLIC 0.5f

/* What the metallicRoughness texels a primitive covers say (bake_material.c). */
typedef struct bake_texels {
    int metal;               /* some covered texel has m >= BAKE_METAL_MIN_METALLIC */
    int dielectric;          /* some covered texel has m below it */
    float min_roughness, max_roughness; /* roughnessFactor x texel.g over the metal texels (1, 0: none) */
    float max_metallic;      /* the largest m seen */
    size_t samples, metal_samples;
    int textured;            /* 1: texels were read; 0: the factors alone */
} bake_texels;

typedef struct bake_dynamic {
    int node;                /* root node of the dynamic subtree */
    int instance;            /* EXT_mesh_gpu_instancing: the instance of `node` this object is, -1 */
    int children_only;       /* of an instanced node: its children's meshes (its own are the instances) */
    char name[64];
    double bounds_min[3], bounds_max[3]; /* world bounds at time 0 (skins posed at rest) */
    int metal_materials;     /* distinct conductor materials whose metal texels it covers */
    float min_roughness, max_roughness;  /* over those metal texels */
    int diffuse_surfaces;    /* primitives with dielectric texels and no emission */
    int skinned;             /* a skinned mesh in the subtree */
    int skeleton_root;       /* of the first skinned mesh: the node its probe follows, -1 */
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

typedef struct bake_probe_result {
    int dynamic;             /* index into the dynamic objects */
    bn_cube_chain radiance;  /* with distance */
    bn_cube_chain specular;  /* levels 0 when not needed */
    double *specular_roughness;
    double far_distance;
    double influence_min[3], influence_max[3];
} bake_probe_result;

/* What one --dynamic selector matched: nodes of the default scene. */
typedef struct bake_selector {
    const char *text;        /* the desc's string */
    int *nodes;
    size_t count;
} bake_selector;

/* Everything the pipeline carries between stages. */
typedef struct bake_ctx {
    const bn_bake_desc *desc;
    bn_bake_stats *stats;
    int threads;
    scn_level level;         /* the document, its static scene, the dynamic nodes */
    bake_dynamic *dynamic;
    size_t dynamic_count;
    bake_selector *selectors; /* desc->dynamic_count */
    size_t selector_count;
    double *pose;            /* the rest pose (scn_level_pose), for skinned and morphed bounds; NULL */
    bake_metal *metals;
    size_t metal_count;
    /* per mesh primitive of the document (prim_first[mesh] + primitive): what
     * its metallicRoughness texels say; valid where prim_done[mesh] */
    bake_texels *prim_texels;
    size_t *prim_first;
    char *prim_done;
    char *material_metal;    /* material_count + 1 (the default last): a conductor */
    bake_texels *material_texels; /* material_count + 1: merged over the scene's primitives */
    int *material_mark;      /* material_count + 1: scratch of the load stage */
    int need_vpl_output;
    scn_vpls vpls_all;       /* used by the radiance stage */
    scn_vpls vpls_out;       /* clustered, written */
    bake_probe_result *probes;
    size_t probe_count;
    double vpl_clamp;        /* resolved clamp distance */
    char **skipped;          /* analysis notes for the report */
    size_t skipped_count;
    char **warnings;         /* warnings (also notes): textures the baker could not read, ... */
    size_t warning_count;
    char **outputs;          /* files written (for the summary and cleanup) */
    size_t output_count;
    /* bake_output.c: the output as one step */
    char **old_refs;         /* files the previous output named (inside its folder) */
    size_t old_ref_count;
    int had_previous;        /* the output path existed when the write stage began */
    int switched;            /* the new output replaced the previous one */
} bake_ctx;


/* ---- the stages ---- */

/* bake_output.c (docs/conventions.md "Output files"): before the write
 * stage writes anything, removes stale temps of dead processes, protects the
 * input's files, remembers what the previous output named and starts
 * staging; after it, switches with one rename and removes what only the
 * previous output used. bake_output_abort removes every staged temp. */
bn_result bake_output_begin(bake_ctx *c, bn_error *err);
bn_result bake_output_finish(bake_ctx *c, bn_error *err);
void bake_output_abort(bake_ctx *c);
/* A clash of the output with a file the input names (by name or by
 * device+inode), known before any work: BN_ERR_INVALID_ARG. */
bn_result bake_output_check_clash(const char *input, const char *output, bn_error *err);
/* The files a glTF/GLB names (buffers, images, BURNISH_metals resources),
 * resolved against its folder, only those inside it; *n entries malloc'd. */
char **bake_output_refs(const char *gltf, size_t *n);
void bake_output_free_list(char **l, size_t n);

bn_result bake_load(bake_ctx *c, bn_error *err);             /* bake_load.c */
bn_result bake_analyse(bake_ctx *c, bn_error *err);          /* bake_analyse.c */

/* bake_material.c: the metallicRoughness texels a primitive's triangles cover
 * (force_metal: every texel counts as metal); a material's whole image. */
void bake_texels_init(bake_texels *t);
void bake_texels_merge(bake_texels *into, const bake_texels *t);
bn_result bake_primitive_texels(const scn_level *lv, const bn_gltf_primitive *pr, int force_metal, bake_texels *out,
                                bn_error *err);
void bake_image_texels(const scn_level *lv, int material, bake_texels *out);
const bn_gltf_image *bake_mr_image(const bn_gltf_view *v, const bn_gltf_material *g, int *wrap_s, int *wrap_t);
/* --metal 'MATERIAL=Au' for material mi (name or index): the symbol, or NULL. */
const char *bake_assigned_metal(const bake_ctx *c, int mi);
bn_result bake_vpl(bake_ctx *c, bn_error *err);              /* bake_vpl.c */

/* Render the level-0 cube of a probe at o (bake_probe.c): per texel, `spp`
 * jittered rays for radiance (stratified in the texel, seeded by (seed, face,
 * texel row)) and the texel-centre ray for the distance; shade(user, y, wo,
 * rng, out) gives the radiance leaving surface y toward wo; rays that escape
 * get the sky and distance far_distance. Then the solid-angle-weighted box
 * mip chain (radiance; distance over the children below far). */
typedef void (*bake_shade_fn)(void *user, const scn_surface *y, const float wo[3], scn_rng *rng, float out[3]);
bn_result bake_probe_render(const scn_scene *s, const double o[3], int size, int spp, double far_distance,
                            bake_shade_fn shade, void *user, uint64_t seed, int threads, bn_cube_chain *out,
                            double *rays, bn_error *err);
/* The box-filtered chain below level 0 (exact texel solid angles). */
void bake_probe_downsample(bn_cube_chain *c, double far_distance);

bn_result bake_probes(bake_ctx *c, const scn_radiance *rad, bn_error *err); /* bake_probe.c */
/* GGX-prefiltered chain from a radiance chain (bake_prefilter.c). */
bn_result bake_prefilter_ggx(const bn_cube_chain *radiance, int size, const double *roughness, int levels,
                             int samples, int threads, bn_cube_chain *out, bn_error *err);
bn_result bake_write(bake_ctx *c, bn_error *err);            /* bake_write.c */
/* Do the probe EXRs go inside the output (bufferViews)? desc.embed, else a .glb output. */
int bake_embeds(const bn_bake_desc *d);
bn_result bake_report_write(const bake_ctx *c, bn_error *err); /* bake_report.c */
/* The settings and per-stage statistics as JSON: the extension's "bake"
 * object (full = 0) or the whole -r report (full = 1: also what was baked or
 * skipped and why, per object and material, and the outputs). */
bn_json *bake_report_json(const bake_ctx *c, int full);


/* ---- shared by the stages (bake_log.c) ---- */

void bake_ctx_free(bake_ctx *c);
/* Log a line through the desc's callback (printf-style). */
void bake_log(const bake_ctx *c, int verbose, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
void bake_progress(const bake_ctx *c, bn_bake_stage stage, double done, double total);

/* bake_write.c: "dir/name.gltf" -> dir "dir", stem "name" (the output's folder and stem). */
void bake_split_output(const char *out, char *dir, size_t dcap, char *stem, size_t scap);

#endif
