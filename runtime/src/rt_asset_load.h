/* rt_asset_load.h: the loader of bn_rt_asset_load, shared by its stages:
 *   rt_asset.c           the load itself (the order of the stages below),
 *                        the helpers, freeing, the asset's queries;
 *   rt_asset_probe.c     the BURNISH_metals root and its probes, the VPL set;
 *   rt_asset_material.c  glTF samplers, materials and their textures, E_F tables;
 *   rt_asset_scene.c     nodes and animations, lights and cameras, the draws;
 *   rt_asset_mesh.c      meshes.
 * Every stage fills its part of L->a and returns BN_OK, or an error that
 * fails the load; what the runtime skips is one rt_load_warn.
 */
#ifndef RT_ASSET_LOAD_H
#define RT_ASSET_LOAD_H

#include <stddef.h>

#include "bn/bn_ext.h"
#include "bn/bn_gltf.h"
#include "bn/bn_json.h"
#include "rt_asset.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rt_loader {
    bn_rt_asset *a;
    const bn_rt_asset_desc *desc;
    bn_gltf_doc *doc;
    const bn_gltf_view *v;
    const char *file;           /* the asset path, for messages */
    bn_ext_doc *ext;            /* the document's BURNISH_metals, parsed once (bn_ext_read) */
    const bn_ext_root *root;    /* &ext->root, or an empty root when the extension is ignored */
    int ext_ok;                 /* the extension is read (version 1.x) */
    GLuint *image_tex;          /* image_count * 2: linear, sRGB */
    int unsupported_skin, unsupported_weights, unsupported_mode;
    char *tex_warned;           /* texture_count: its unusable image was reported */
    char *skinned_mesh;         /* mesh_count: a node with a skin draws the mesh */
    char *diag_root;            /* first error diagnostic of the root value (NULL: none) */
    char **diag_material;       /* material_count: the first error diagnostic of each */
    char **diag_node;           /* node_count: the same per node */
    struct rt_chain_cache *chains; /* probe images decoded in this load, by file identity (rt_asset_probe.c) */
    size_t chain_count;
    uint64_t chain_bytes;       /* their decoded floats, against the memory budget */
} rt_loader;

/* One warning through desc->warn: "<file>: " and the formatted message. */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
void rt_load_warn(rt_loader *L, bn_rt_warning code, const char *fmt, ...);
/* A malloc'd copy of s ("" for NULL); NULL when out of memory. */
char *rt_dup_str(const char *s);
/* Parse the document's BURNISH_metals once (L->ext), each object's first
 * error diagnostic kept for its warning (L->diag_*). */
bn_result rt_load_ext(rt_loader *L, bn_error *err);
/* Free what rt_load_ext made. */
void rt_load_ext_free(rt_loader *L);
/* count * comps floats of an accessor, checked for its type and finite. */
bn_result rt_load_floats(rt_loader *L, int acc, int comps, float **out, size_t *count, bn_error *err);

/* The stages, in the order bn_rt_asset_load runs them. */
bn_result rt_load_root(rt_loader *L, bn_error *err);            /* the extension root, its probes */
bn_result rt_load_samplers(rt_loader *L, bn_error *err);
bn_result rt_load_materials(rt_loader *L, bn_error *err);
bn_result rt_load_nodes(rt_loader *L, bn_error *err);           /* with animations and the scene */
bn_result rt_load_meshes(rt_loader *L, bn_error *err);
bn_result rt_load_lights_cameras(rt_loader *L, bn_error *err);
bn_result rt_load_vpls(rt_loader *L, bn_error *err);
bn_result rt_load_draws(rt_loader *L, bn_error *err);
bn_result rt_load_dfg(rt_loader *L, bn_error *err);             /* E_F tables of the rule's draws */

#ifdef __cplusplus
}
#endif
#endif
