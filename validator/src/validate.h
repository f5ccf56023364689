/* validate.h: the validator's internal header: the context every rule
 * reads, the diagnostics sink, the JSON and file helpers (bn_validate.c), and
 * the two checklists: core glTF (validate_core.c) and BURNISH_metals
 * (validate_ext.c). */
#ifndef BN_VALIDATE_INTERNAL_H
#define BN_VALIDATE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_diag.h"
#include "bn/bn_ext.h"
#include "bn/bn_json.h"
#include "bn/bn_validate.h"

typedef struct vbuf {
    uint8_t *data;   /* owned, or pointing into the GLB */
    size_t size;
    int owned;
    int ok;          /* loaded and at least byteLength long */
    size_t byte_length;
} vbuf;

typedef struct vctx {
    const bn_validate_options *opt;
    bn_validate_report *rep;
    const bn_json *doc;
    const char *name;
    const char *base_dir;
    const uint8_t *glb_bin;
    size_t glb_bin_size;
    int has_glb_bin;
    vbuf *buffers;
    size_t buffer_count;
    /* sizes of the core arrays */
    size_t n_accessors, n_views, n_buffers, n_meshes, n_materials, n_nodes, n_scenes, n_textures, n_images,
        n_samplers, n_cameras, n_skins, n_animations, n_lights;
    bn_ext_root root;
    bn_ext_material *materials;
    bn_ext_node *nodes;
    int *probe_used;
    uint64_t declared; /* the memory budget's sum so far (bn_budget.h) */
    int over_budget;   /* MEMORY_BUDGET reported (once) */
} vctx;

const bn_json *vld_ext_of(const bn_json *obj);
int vld_index_member(const bn_json *obj, const char *key);
int vld_is_index(const bn_json *j);
__attribute__((format(printf, 4, 5))) void vld_issue(vctx *v, bn_diag_id id, const bn_json *at, const char *fmt, ...);
const bn_json *vld_item(const bn_json *doc, const char *key, size_t i);
int vld_load_uri(vctx *v, const char *uri, const bn_json *at, bn_diag_id fail_id, uint8_t **data, size_t *size);
double vld_num_or(const bn_json *obj, const char *key, double def);
int vld_ref(vctx *v, const bn_json *obj, const char *key, size_t count, const char *array);
int vld_ref_item(vctx *v, const bn_json *j, size_t count, const char *array);
int vld_size_member(const bn_json *obj, const char *key, size_t def, size_t *out);
void vld_check_accessors(vctx *v);
void vld_check_arrays(vctx *v);
/* Add bytes that `at` declares (what: for the message) to the memory budget;
 * reports MEMORY_BUDGET once when the sum passes it. */
void vld_budget_take(vctx *v, const bn_json *at, uint64_t bytes, const char *what);
void vld_check_placed_meshes(vctx *v);
void vld_check_animations_skins(vctx *v);
void vld_check_asset(vctx *v);
void vld_check_buffer_views(vctx *v);
void vld_check_buffers(vctx *v);
void vld_check_materials_core(vctx *v);
void vld_check_meshes(vctx *v);
void vld_check_nodes_core(vctx *v, int *parent);
const uint8_t *vld_vec3f_data(vctx *v, int acc, const bn_json *at, size_t *count, size_t *stride);
void vld_check_extension(vctx *v);

/* validate_values.c: typed members. Return 0 absent, 1 valid (out set), -1
 * reported (TYPE_MISMATCH, NON_FINITE_NUMBER, ARRAY_LENGTH, VALUE_OUT_OF_RANGE). */
enum { VLD_LO_OPEN = 1, VLD_HI_OPEN = 2 };
int vld_number(vctx *v, const bn_json *obj, const char *key, double lo, double hi, int flags, double *out);
/* n = 0: any length (out unused). */
int vld_numbers(vctx *v, const bn_json *obj, const char *key, size_t n, double lo, double hi, int flags, double *out);
/* The index of the string in the NULL-ended list; -1 absent or reported. */
int vld_enum(vctx *v, const bn_json *obj, const char *key, const char *const *allowed);
const bn_json *vld_object(vctx *v, const bn_json *obj, const char *key);
void vld_check_material_values(vctx *v);
void vld_check_mesh_values(vctx *v);
void vld_check_node_values(vctx *v);
void vld_check_lights(vctx *v);
void vld_check_accessor_values(vctx *v);
void vld_check_samplers_modes(vctx *v);

/* validate_khr.c: the extension objects burnish reads (Draco, meshopt,
 * instancing, image-format texture sources). */
void vld_check_compression(vctx *v);
void vld_check_instancing(vctx *v);
void vld_check_texture_sources(vctx *v);
/* Rule 5 for every extension name other than BURNISH_metals. */
void vld_check_undeclared(vctx *v);
/* The instance count of node i's EXT_mesh_gpu_instancing (its first
 * attribute accessor's count); 0 when it has none or it is unreadable. */
size_t vld_instance_count(vctx *v, size_t node);
/* 1 when the buffer is an EXT_meshopt_compression fallback buffer (no data needed). */
int vld_is_meshopt_fallback(const bn_json *buffer);

/* validate_load.c: extensionsRequired/extensionsUsed against what burnish
 * honours (bn_gltf_extension_support), and compressed payloads that do not
 * decode (bn_gltf_load). */
void vld_check_extension_support(vctx *v);
void vld_check_load(vctx *v, const void *data, size_t size);

/* validate_stripped.c: signs that a tool removed BURNISH_metals. */
void vld_check_stripped(vctx *v);
/* The bn_diag_fn of the parsers: every diagnostic into the report (user: the vctx). */
void vld_sink(void *user, const bn_diag *d);

#endif
