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
    scn_level level;         /* the document, its static scene, the dynamic nodes */
    bake_dynamic *dynamic;
    size_t dynamic_count;
    bake_metal *metals;
    size_t metal_count;
    int need_vpl_output;
    scn_vpls vpls_all;       /* used by the radiance stage */
    scn_vpls vpls_out;       /* clustered, written */
    bake_probe_result *probes;
    size_t probe_count;
    double vpl_clamp;        /* resolved clamp distance */
    char **skipped;          /* analysis notes for the report */
    size_t skipped_count;
    char **outputs;          /* files written (for the summary and cleanup) */
    size_t output_count;
} bake_ctx;


/* ---- the stages ---- */

bn_result bake_load(bake_ctx *c, bn_error *err);             /* bake_load.c */
bn_result bake_analyse(bake_ctx *c, bn_error *err);          /* bake_analyse.c */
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

#endif
