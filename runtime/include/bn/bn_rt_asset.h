/* bn_rt_asset.h: a baked glTF asset on the GPU (or on the CPU only): its
 * load with the fallbacks and warnings, its summary, its nodes and
 * materials. Part of bn/bn_runtime.h.
 */
#ifndef BN_RT_ASSET_H
#define BN_RT_ASSET_H

#include <stdint.h>

#include "bn/bn_error.h"
#include "bn/bn_rt_context.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * bn_rt_asset_load: a glTF 2.0 file (.gltf / .glb) -> GPU buffers, vertex
 * arrays, textures, materials, probes; with the scene graph, animations,
 * lights and cameras kept on the CPU.
 *
 * FEATURES
 *  - meshes of TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN primitives
 *    (KHR_draco_mesh_compression decoded by bn_gltf); missing normals become
 *    flat normals; missing tangents are derived per pixel in the shader;
 *  - core PBR materials: factors and textures (base colour and emissive as
 *    sRGB, the others linear; TEXCOORD_0/1), alpha modes, double-sided,
 *    KHR_materials_emissive_strength;
 *  - BURNISH_metals: the material block (bn_ext_parse_material; a lut model's
 *    table becomes a 1D texture), probes (radiance chain a cube texture with
 *    every level, RGB16F for HALF data and RGBA32F for FLOAT; distance a
 *    separate R32F cube with its levels; the optional GGX chain), nodes
 *    (dynamic, probe; a mesh takes the probe of its nearest ancestor);
 *  - KHR_lights_punctual, cameras, the default scene's node hierarchy and
 *    animations (translation, rotation, scale; LINEAR, STEP, CUBICSPLINE).
 * FALLBACKS (each reported once through desc.warn, the load succeeds)
 *  - no BURNISH_metals at all, or a root version of another major: core PBR
 *    for every mesh (BN_RT_WARN_NO_EXTENSION, BN_RT_WARN_EXTENSION_VERSION);
 *  - a material whose block is invalid: core PBR (BN_RT_WARN_MATERIAL);
 *  - a probe whose image is missing, unreadable or breaks the probe-image
 *    rules: its objects render core PBR (BN_RT_WARN_PROBE);
 *  - a metal mesh without a probe: core PBR (BN_RT_WARN_NO_PROBE);
 *  - what is not supported (skins, morph targets, points and lines,
 *    textures that did not decode): skipped (BN_RT_WARN_UNSUPPORTED).
 * Errors (the load fails): the file cannot be read or parsed, an accessor
 * is out of bounds, GL errors, out of memory.
 */

typedef enum bn_rt_warning {
    BN_RT_WARN_NONE = 0,
    BN_RT_WARN_NO_EXTENSION,      /* no BURNISH_metals: core PBR only */
    BN_RT_WARN_EXTENSION_VERSION, /* root version major != 1: the extension is ignored */
    BN_RT_WARN_EXTENSION_INVALID, /* the root object has errors (the parts that parse are used) */
    BN_RT_WARN_MATERIAL,          /* a material's block is invalid: core PBR for it */
    BN_RT_WARN_PROBE,             /* a probe is missing, unreadable or invalid: core PBR for its objects */
    BN_RT_WARN_NO_PROBE,          /* a metal mesh has no probe: core PBR for it */
    BN_RT_WARN_UNSUPPORTED,       /* a feature the runtime skips */
    BN_RT_WARN_GLTF,              /* a warning of the glTF loader (an image that did not decode, ...) */
    BN_RT_WARN_VPL,               /* the VPL set is unusable: no VPL term */
    BN_RT_WARN_COUNT
} bn_rt_warning;

/* Short stable name of a warning code ("probe", "no-extension", ...). */
const char *bn_rt_warning_name(bn_rt_warning w);

/* One warning: a code and one line naming the file and object. */
typedef void (*bn_rt_warn_fn)(void *user, bn_rt_warning code, const char *message);

/* Asset description; {0} plus a path is valid.
 *   path                .gltf or .glb
 *   allow_outside_uris  0: URIs may not leave the asset's folder
 *   fallback            0: a file `burnish validate` finds an error in is refused (BN_ERR_INVALID),
 *                       as bake and validate refuse it; 1: errors inside BURNISH_metals objects
 *                       are not refused: the objects they concern fall back to core glTF PBR with
 *                       a warning (the spec's Fallback rules); core glTF errors are still refused
 *   warn, warn_user     NULL: warnings dropped */
typedef struct bn_rt_asset_desc {
    const char *path;
    int allow_outside_uris;
    int fallback;
    bn_rt_warn_fn warn;
    void *warn_user;
    /* The memory budget (bn_budget.h; 0 = BN_MAX_MEMORY_DEFAULT): the glTF's
     * declared sizes and each probe image's decoded size. */
    uint64_t max_memory;
} bn_rt_asset_desc;

typedef struct bn_rt_asset bn_rt_asset;

/* Load an asset. ctx NULL: CPU only (scene graph, animations, materials,
 * cameras, lights; no GL objects, probe images not read), for tools and
 * tests; such an asset cannot be rendered. Otherwise ctx must be current.
 * Errors: BN_ERR_IO / BN_ERR_PARSE (the glTF), BN_ERR_INVALID (bad data the
 * renderer cannot skip), BN_ERR_INTERNAL (GL), BN_ERR_OUT_OF_MEMORY. */
bn_result bn_rt_asset_load(bn_rt_context *ctx, const bn_rt_asset_desc *desc, bn_rt_asset **out, bn_error *err);
/* Free (NULL is fine). The asset's context must be current. */
void bn_rt_asset_free(bn_rt_asset *a);

typedef struct bn_rt_asset_info {
    int has_extension;        /* BURNISH_metals root, material or node blocks are used */
    int nodes, meshes, primitives, triangles;
    int materials, metal_materials; /* metal: a usable BURNISH_metals block */
    int probes, probes_loaded;      /* probes of the root; those whose images loaded */
    int lights, cameras, animations;
    int draws_static, draws_metal, draws_fallback; /* draw items of the default scene */
    int vpls;                 /* VPLs of the set on the GPU (0: none, or unusable) */
    double duration;          /* longest animation, seconds (0: none) */
    double bounds_min[3], bounds_max[3]; /* world bounds of the default scene at t = 0 */
} bn_rt_asset_info;

void bn_rt_asset_get_info(const bn_rt_asset *a, bn_rt_asset_info *info);

/* World matrix (column-major, m[col * 4 + row]) of node `node` at time t
 * (seconds, clamped to each animation's key range; animations are not
 * looped: a viewer wraps t itself). BN_ERR_INVALID_ARG for a bad node. */
bn_result bn_rt_asset_node_world(const bn_rt_asset *a, int node, double t, double m[16], bn_error *err);
/* Node index by name (-1 when none). */
int bn_rt_asset_find_node(const bn_rt_asset *a, const char *name);
/* A node's name ("" when it has none; NULL for a bad index), a material's
 * name (-1: the default material's "(default)"; NULL for no asset). */
const char *bn_rt_asset_node_name(const bn_rt_asset *a, int node);
const char *bn_rt_asset_material_name(const bn_rt_asset *a, int material);
/* World-space bounds of node `node`'s subtree at time t (its meshes'
 * accessor min/max, transformed); 0 when the subtree has no mesh. */
int bn_rt_asset_node_bounds(const bn_rt_asset *a, int node, double t, double mn[3], double mx[3]);
/* The Fresnel model of a material's BURNISH_metals block ("lazanyi", ...;
 * bn_fresnel_kind_name), or NULL when the material is not a usable metal. */
const char *bn_rt_asset_material_fresnel(const bn_rt_asset *a, int material);
/* The first node (in index order) that renders as a dynamic metal: its own
 * mesh has a usable metal material and a loaded probe; -1 when none. */
int bn_rt_asset_first_metal_node(const bn_rt_asset *a);

#ifdef __cplusplus
}
#endif
#endif
