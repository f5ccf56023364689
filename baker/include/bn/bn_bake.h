/* bn_bake.h: the BURNISH_metals baker as a library: a glTF 2.0 level in, the
 * same level plus probes, radiance mips and virtual point lights out.
 *
 *   bn_bake_desc d = {0};
 *   d.input = "level.gltf"; d.output = "baked/level.gltf";
 *   bn_bake_stats stats;
 *   bn_result r = bn_bake(&d, &stats, &err);
 *
 * The library never prints: progress and log lines go to the callbacks.
 * Deterministic: the same input, options and seed give byte-identical output
 * at any thread count. Never modifies the input; refuses to overwrite it;
 * every output is written atomically (temp + rename), and a failed or
 * interrupted bake (bn_bake_cancel from a signal handler) leaves none.
 */
#ifndef BN_BAKE_H
#define BN_BAKE_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_vpl.h"
#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Zero is every field's default: a zero-initialized desc with input and
 * output set bakes as `burnish bake IN -o OUT` does, and
 * bn_bake_desc_defaults() writes the same defaults out as values. Where zero
 * is also a value one may ask for, BN_BAKE_ZERO asks for it (integer and
 * floating-point fields alike); vpl_out and vpl_bake take BN_BAKE_ALL for
 * every VPL. */
#define BN_BAKE_ZERO (-1)
#define BN_BAKE_ALL (-1)

/* Whether the GGX-prefiltered chain is written. */
typedef enum bn_bake_specular {
    BN_BAKE_SPECULAR_AUTO = 0, /* for metals rough enough that the runtime's glossy rule leaves the mirror path */
    BN_BAKE_SPECULAR_NEVER,
    BN_BAKE_SPECULAR_ALWAYS
} bn_bake_specular;

typedef enum bn_bake_stage {
    BN_STAGE_LOAD = 0, BN_STAGE_ANALYSE, BN_STAGE_VPL, BN_STAGE_RADIANCE, BN_STAGE_PROBE, BN_STAGE_WRITE,
    BN_STAGE_COUNT
} bn_bake_stage;

/* Names: "load", "analyse", "vpl", "radiance", "probe", "write". */
const char *bn_bake_stage_name(bn_bake_stage s);

enum { BN_BAKE_STATIC_GI_AUTO = 0, BN_BAKE_STATIC_GI_ON = 1, BN_BAKE_STATIC_GI_OFF = 2 };

typedef struct bn_bake_desc {
    const char *input;                 /* .gltf or .glb */
    const char *data_dir;              /* measured metals and CIE tables (data/) */
    const char *output;                /* .gltf or .glb; probe EXRs go inside a .glb, next to a .gltf (embed) */
    const char *report;                /* -r report.json, or NULL */
    const char *sky;                   /* --sky lat-long EXR for rays that leave the level, or NULL */
    double sky_scale;                  /* multiplies the sky's values (0: 1) */
    /* --dynamic selectors (scn_load_desc's syntax): a node-name glob ("*" also
     * matches unnamed nodes), "#N" (node index), "mesh:GLOB" (mesh name),
     * "/nodes/N" (JSON pointer). One that matches no node of the default
     * scene is an error (BN_ERR_INVALID_ARG) unless the asset marks dynamic
     * nodes itself (BURNISH_metals "dynamic"): then a warning. */
    const char *const *dynamic;
    size_t dynamic_count;
    const char *const *metal;          /* --metal 'MATERIAL=Au' (material name or index, metal symbol) */
    size_t metal_count;
    const char *const *probe_at;       /* --probe-at 'NODE=x,y,z' */
    size_t probe_at_count;
    int default_material;              /* 1: primitives without a material get default_base_color, ... */
    double default_base_color[3];      /* (all 0: 0.5 grey; a component BN_BAKE_ZERO: 0) */
    double default_metallic, default_roughness; /* (0: 0 and 1) */
    double fresnel_error;              /* budget of the fitted Fresnel (0: 0.005) */
    long vpl_paths;                    /* light paths traced (0: 20000) */
    int vpl_depth;                     /* maximum diffuse bounces of a path (0: 4) */
    int vpl_out;                       /* VPLs written after clustering (0: 1024; BN_BAKE_ALL: all) */
    int vpl_bake;                      /* bounce VPLs the radiance stage evaluates, clustered (0: 4096; BN_BAKE_ALL: all) */
    double vpl_clamp;                  /* geometry-term clamp distance in scene units (0: 1% of the level's diagonal) */
    double vpl_threshold;              /* tau of the priority scheme (0: BN_VPL_TAU_BAKE, bn_vpl.h says why) */
    bn_vpl_mode visibility;            /* DEFAULT: ROULETTE; FULL, WARD or ROULETTE (OFF, UNSHADOWED: refused) */
    int probe_size;                    /* face size of level 0 (0: from the needs analysis) */
    int probe_spp;                     /* rays per level-0 texel (0: 4) */
    bn_bake_specular specular;         /* AUTO (default), NEVER, ALWAYS write the GGX chain */
    /* The VPL set for the static scene's light. AUTO (0): written when the
     * static scene is lit by emissive triangles or a sky, which the runtime
     * shows only through it (and for rough dynamic metals anyway); ON (1):
     * always; OFF: only for rough dynamic metals. */
    int static_gi;                     /* BN_BAKE_STATIC_GI_* */
    int draco, draco_fallback;         /* Draco-encode output meshes (with an uncompressed fallback) */
    int compression;                   /* bn_gltf_compression (bn_gltf.h): 0 KEEP the input's (Draco, meshopt,
                                          quantized), NONE, DRACO (= draco), MESHOPT; draco_fallback applies */
    int embed;                         /* probe EXRs: 0 by the output's name (.glb: inside it as bufferViews,
                                          .gltf: files next to it), 1 inside, BN_BAKE_ZERO next to it */
    unsigned long seed;                /* 0: 1; (unsigned long)BN_BAKE_ZERO: 0 */
    int threads;                       /* 0 = all cores */
    int allow_outside_uris;
    /* The memory budget (bn_budget.h; 0 = BN_MAX_MEMORY_DEFAULT): what the
     * level declares (glTF sizes, the sky) is checked against it at load. */
    uint64_t max_memory;
    /* progress: called from the baking thread with done <= total per stage */
    void (*progress)(void *user, bn_bake_stage stage, double done, double total);
    /* dynamic_match: called in the load stage once per node a --dynamic
     * selector matched (name "" when unnamed); may be NULL */
    void (*dynamic_match)(void *user, const char *selector, int node, const char *name);
    /* log: one line per call (the -v stage lines, warnings) */
    void (*log)(void *user, int verbose, const char *line);
    void *user;
} bn_bake_desc;

/* Fill d with the defaults as values (what a zero desc means). */
void bn_bake_desc_defaults(bn_bake_desc *d);

typedef struct bn_bake_stage_stats {
    double seconds;
    double rays;                       /* rays traced in the stage */
} bn_bake_stage_stats;

typedef struct bn_bake_stats {
    bn_bake_stage_stats stage[BN_STAGE_COUNT];
    size_t static_triangles, dynamic_objects, probes, metal_materials;
    size_t vpls_baked, vpls_written;
    double shadow_rays_traced, shadow_rays_skipped; /* VPL visibility in the radiance stage */
    double peak_rss_mb;
    size_t output_bytes;               /* every file written */
    int files_written;
    int failed_stage;                  /* the stage that failed (BN_STAGE_COUNT: none) */
} bn_bake_stats;

/* Run the whole pipeline. */
bn_result bn_bake(const bn_bake_desc *d, bn_bake_stats *stats, bn_error *err);

/* Ask a running bake to stop (async-signal-safe); it then returns
 * BN_ERR_INTERRUPTED after removing its temp files. */
void bn_bake_cancel(void);

#ifdef __cplusplus
}
#endif
#endif
