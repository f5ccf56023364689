/* bn_gltf.h: glTF 2.0 load and save for C, through tinygltf 2.7.0 compiled in
 * the project's own C++ translation unit (TINYGLTF_IMPLEMENTATION +
 * TINYGLTF_ENABLE_DRACO; core/gltf/), behind this plain C API.
 *
 * FEATURES
 *  - .gltf and .glb (chosen by the file's magic, not its name), from a file or memory;
 *  - KHR_draco_mesh_compression decoded; a decode failure is an error naming
 *    the primitive (tinygltf 2.7.0 ignores it silently; the shim checks);
 *  - images: an EXR or undecodable image never aborts a load (a warning; the
 *    image keeps its uri/bufferView); load_images = 0 skips pixel decoding;
 *  - URIs resolved with bn_uri (no escape from the asset's folder unless
 *    allowed, data: URIs bounded);
 *  - KHR_lights_punctual, KHR_materials_emissive_strength, cameras, animations;
 *  - every object's "extensions" member is kept as its raw JSON text, so the
 *    caller parses the extensions it knows (bn_json) with nothing lost
 *    (tinygltf's own Value drops empty objects and truncates integers).
 * SAVING
 *  - bn_gltf_save writes the loaded document plus a bn_gltf_edit (extension
 *    JSON for root, materials and nodes; base colour overrides; new float
 *    accessors appended in a new buffer); .gltf (+ .bin, images copied next to
 *    the output) or .glb (one BIN chunk, images embedded but for a texture source in a format
 *    core glTF does not allow, not PNG or JPEG: copied next to it), by the output's
 *    extension;
 *  - "BURNISH_metals" is added to extensionsUsed by the writer whenever an
 *    extension JSON is given, and never to extensionsRequired;
 *  - numbers are written locale-independently; a NaN or infinity anywhere in
 *    an edit is refused (BN_ERR_INVALID) instead of being written as null;
 *  - mesh compression (bn_gltf_compression): by default the input's is kept
 *    (Draco primitives written again with their own Draco bytes, a meshopt
 *    input meshopt-encoded again with libmeshoptimizer, quantized accessors
 *    with their types); NONE writes Draco-decoded primitives plain; DRACO
 *    encodes the other triangle meshes too; MESHOPT encodes every mesh,
 *    animation and skin accessor the codecs take (EXT_meshopt_compression,
 *    lossless); each with or without an uncompressed fallback
 *    (docs/conventions.md §3);
 *  - blobs (bn_gltf_new_blob, e.g. probe EXRs) as the first bufferViews;
 *  - the write is atomic (temp file + rename); the input is never the output.
 * RESTRICTIONS
 *  - sparse accessors are read (bn_gltf_accessor_read_*) but written dense;
 *  - morph targets and skins: read (bn_gltf_pose_primitive poses them).
 */
#ifndef BN_GLTF_H
#define BN_GLTF_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* glTF enums used below (the glTF/GL numeric values). */
enum {
    BN_GLTF_BYTE = 5120, BN_GLTF_UNSIGNED_BYTE = 5121, BN_GLTF_SHORT = 5122, BN_GLTF_UNSIGNED_SHORT = 5123,
    BN_GLTF_UNSIGNED_INT = 5125, BN_GLTF_FLOAT = 5126,
    BN_GLTF_MODE_POINTS = 0, BN_GLTF_MODE_LINES = 1, BN_GLTF_MODE_TRIANGLES = 4,
    BN_GLTF_MODE_TRIANGLE_STRIP = 5, BN_GLTF_MODE_TRIANGLE_FAN = 6,
};

typedef enum bn_gltf_alpha_mode { BN_ALPHA_OPAQUE = 0, BN_ALPHA_MASK, BN_ALPHA_BLEND } bn_gltf_alpha_mode;
typedef enum bn_gltf_light_type { BN_LIGHT_POINT = 1, BN_LIGHT_SPOT, BN_LIGHT_DIRECTIONAL } bn_gltf_light_type;
typedef enum bn_gltf_anim_path {
    BN_ANIM_TRANSLATION = 1, BN_ANIM_ROTATION, BN_ANIM_SCALE, BN_ANIM_WEIGHTS
} bn_gltf_anim_path;
typedef enum bn_gltf_interp { BN_INTERP_LINEAR = 0, BN_INTERP_STEP, BN_INTERP_CUBICSPLINE } bn_gltf_interp;

/* Every index below is -1 when absent. Strings are never NULL ("" if absent)
 * except the *_json members, which are NULL when the object has no
 * "extensions" member. */

typedef struct bn_gltf_buffer {
    const uint8_t *data;
    size_t size;
    const char *uri;
} bn_gltf_buffer;

typedef struct bn_gltf_buffer_view {
    int buffer;
    size_t offset, length, stride; /* stride 0 = tightly packed */
    int target;                    /* 0, 34962 (ARRAY_BUFFER) or 34963 (ELEMENT_ARRAY_BUFFER) */
} bn_gltf_buffer_view;

typedef struct bn_gltf_accessor {
    int buffer_view;  /* -1: all zeros (or sparse only) */
    size_t offset;
    size_t count;
    int component_type;  /* BN_GLTF_FLOAT ... */
    int components;      /* 1 (SCALAR) .. 16 (MAT4) */
    int normalized;
    int has_min_max;
    double min[16], max[16];
    int sparse;          /* 1 if the accessor has sparse storage */
    const char *name;
} bn_gltf_accessor;

enum { BN_GLTF_MAX_TEXCOORD = 8 };

/* One morph target of a primitive: accessor indices (-1 when absent). */
typedef struct bn_gltf_morph_target {
    int position, normal, tangent;
} bn_gltf_morph_target;

typedef struct bn_gltf_primitive {
    int mode;
    int indices;
    int position, normal, tangent, texcoord0, texcoord1, color0;
    int texcoord[BN_GLTF_MAX_TEXCOORD]; /* TEXCOORD_n accessors (texcoord[0] = texcoord0, ...) */
    int joints0, weights0;              /* JOINTS_0 / WEIGHTS_0 (skinning), -1 when absent */
    const bn_gltf_morph_target *targets; /* morph targets (NULL when none) */
    size_t target_count;
    int material;
    int was_draco;        /* 1 if decoded from KHR_draco_mesh_compression */
    int was_meshopt;      /* 1 if any of its bufferViews came from EXT_meshopt_compression */
} bn_gltf_primitive;

typedef struct bn_gltf_mesh {
    const char *name;
    const bn_gltf_primitive *primitives;
    size_t primitive_count;
    const double *weights;  /* default morph weights (mesh.weights), NULL when absent */
    size_t weight_count;
} bn_gltf_mesh;

typedef struct bn_gltf_texture_ref {
    int texture;   /* index into textures, -1 when absent */
    int texcoord;  /* TEXCOORD_n: KHR_texture_transform's texCoord override already applied */
    double scale;  /* normalTexture.scale or occlusionTexture.strength (1 default) */
    /* KHR_texture_transform as a 2x3 affine map of the texture coordinate,
     * row-major: u' = m[0] u + m[1] v + m[2], v' = m[3] u + m[4] v + m[5]
     * (= T(offset) R(rotation) S(scale) of the extension; identity when absent). */
    int has_transform;
    double uv_transform[6];
} bn_gltf_texture_ref;

typedef struct bn_gltf_material {
    const char *name;
    double base_color[4];        /* baseColorFactor, default 1 */
    double metallic, roughness;  /* factors, default 1 */
    bn_gltf_texture_ref base_color_texture, metallic_roughness_texture, normal_texture, occlusion_texture,
        emissive_texture;
    double emissive[3];          /* emissiveFactor */
    double emissive_strength;    /* KHR_materials_emissive_strength, 1 default */
    bn_gltf_alpha_mode alpha_mode;
    double alpha_cutoff;
    int double_sided;
    const char *extensions_json; /* the raw "extensions" object, or NULL */
} bn_gltf_material;

typedef struct bn_gltf_node {
    const char *name;
    int mesh, camera, light, skin; /* light: KHR_lights_punctual */
    const int *children;
    size_t child_count;
    int has_matrix;
    double matrix[16];             /* column-major, when has_matrix */
    double translation[3], rotation[4], scale[3]; /* TRS (defaults 0; 0,0,0,1; 1) */
    double local[16];              /* the local matrix, column-major: `matrix`, or T * R * S */
    const double *weights;         /* node.weights (overrides the mesh's), NULL when absent */
    size_t weight_count;
    /* EXT_mesh_gpu_instancing: instance_count > 0 when the node has it; the
     * TRANSLATION/ROTATION/SCALE accessors (-1 when absent). Instance i's
     * world matrix is world(node) * TRS_i (bn_gltf_instance_matrix). */
    size_t instance_count;
    int instance_translation, instance_rotation, instance_scale;
    const char *extensions_json;
} bn_gltf_node;

typedef struct bn_gltf_skin {
    const char *name;
    const int *joints;             /* node indices */
    size_t joint_count;
    int inverse_bind_matrices;     /* MAT4 accessor, -1: identities */
    int skeleton;                  /* node, -1 when absent */
} bn_gltf_skin;

typedef struct bn_gltf_scene {
    const char *name;
    const int *nodes;
    size_t node_count;
} bn_gltf_scene;

typedef struct bn_gltf_light {
    const char *name;
    bn_gltf_light_type type;
    double color[3], intensity;
    double range;                  /* 0 = infinite */
    double inner_cone, outer_cone; /* radians (spot) */
} bn_gltf_light;

typedef struct bn_gltf_camera {
    const char *name;
    int perspective;               /* 1 perspective, 0 orthographic */
    double yfov, aspect, znear, zfar; /* perspective; aspect/zfar 0 when absent */
    double xmag, ymag;             /* orthographic */
} bn_gltf_camera;

typedef struct bn_gltf_image {
    const char *name, *uri, *mime_type;
    int buffer_view;
    int width, height;             /* 0 when not decoded */
    const uint8_t *rgba8;          /* width * height * 4 when decoded, else NULL */
} bn_gltf_image;

typedef struct bn_gltf_sampler {
    int mag_filter, min_filter;    /* GL enums, 0 when absent */
    int wrap_s, wrap_t;            /* GL enums, default 10497 (REPEAT) */
} bn_gltf_sampler;

typedef struct bn_gltf_texture {
    int source, sampler;           /* source: the core image, -1 when the texture has none */
    /* An image extension (KHR_texture_basisu, EXT_texture_webp, MSFT_texture_dds,
     * ...) on the texture: its name and its image (-1 when none). burnish decodes
     * none of them: `source` is the fallback core image when the asset has one. */
    const char *image_extension;   /* "" when none */
    int image_extension_source;
} bn_gltf_texture;

typedef struct bn_gltf_anim_channel {
    int sampler;                   /* index into the animation's samplers */
    int node;
    bn_gltf_anim_path path;
} bn_gltf_anim_channel;

typedef struct bn_gltf_anim_sampler {
    int input, output;             /* accessors */
    bn_gltf_interp interpolation;
} bn_gltf_anim_sampler;

typedef struct bn_gltf_animation {
    const char *name;
    const bn_gltf_anim_channel *channels;
    size_t channel_count;
    const bn_gltf_anim_sampler *samplers;
    size_t sampler_count;
} bn_gltf_animation;

/* The whole document, as plain arrays. Owned by the bn_gltf_doc. */
typedef struct bn_gltf_view {
    const bn_gltf_buffer *buffers; size_t buffer_count;
    const bn_gltf_buffer_view *buffer_views; size_t buffer_view_count;
    const bn_gltf_accessor *accessors; size_t accessor_count;
    const bn_gltf_mesh *meshes; size_t mesh_count;
    const bn_gltf_material *materials; size_t material_count;
    const bn_gltf_node *nodes; size_t node_count;
    const bn_gltf_scene *scenes; size_t scene_count;
    const bn_gltf_light *lights; size_t light_count;
    const bn_gltf_camera *cameras; size_t camera_count;
    const bn_gltf_image *images; size_t image_count;
    const bn_gltf_sampler *samplers; size_t sampler_count;
    const bn_gltf_texture *textures; size_t texture_count;
    const bn_gltf_animation *animations; size_t animation_count;
    const bn_gltf_skin *skins; size_t skin_count;
    int default_scene;                         /* "scene", or -1 */
    const char *const *extensions_used; size_t extensions_used_count;
    const char *const *extensions_required; size_t extensions_required_count;
    const char *generator;
    const char *extensions_json;               /* root "extensions", or NULL */
    const char *base_dir;                      /* folder the URIs were resolved against */
    int is_binary;                             /* loaded from .glb */
} bn_gltf_view;

typedef struct bn_gltf_doc bn_gltf_doc;

typedef struct bn_gltf_load_options {
    int allow_outside_uris;   /* 0: URIs may not leave the asset's folder */
    int skip_images;          /* 1: do not decode image pixels */
    size_t max_file_bytes;    /* 0 = 2 GiB */
    size_t max_data_uri_bytes;/* 0 = BN_DATA_URI_MAX */
    /* 1: load even when extensionsRequired names an extension burnish cannot
     * honour (the validator reports it instead). 0: such a file is refused
     * with BN_ERR_UNSUPPORTED naming it and its JSON pointer. */
    int allow_unsupported_required;
    /* Warnings (images that did not decode, ...) are passed here, one line each. */
    void (*warn)(void *user, const char *message);
    void *warn_user;
    /* 1: do not apply bn_gltf_check_bounds (the validator calls it itself, to
     * report it under its own rule). 0: a file it refuses is not loaded. */
    int skip_bounds_check;
    /* The memory budget (bn_budget.h; 0 = BN_MAX_MEMORY_DEFAULT): the sum of
     * what the document declares (accessor data read as floats, decoded
     * images, meshopt views, meshes times the nodes that place them) is
     * checked against it before any of it is allocated; over it, the load is
     * refused with BN_ERR_INVALID naming the JSON pointer. */
    uint64_t max_memory;
} bn_gltf_load_options;

/* The world-space limit of the rest pose (docs/conventions.md §4, spec
 * "Limits"): every node's world origin, every vertex (posed: morph weights,
 * skins, instances) and every animated translation or scale keyframe lies
 * within +-BN_GLTF_MAX_COORD on each axis, and every world matrix is finite.
 * Why 1e7: float positions are spaced 1 unit apart there, coarser than any
 * detail a probe or a lightmap resolves, and squared distances across the
 * level stay below 1e15, far from binary32 overflow and from Embree's
 * +-1.8e18 bound on ray origins. */
#define BN_GLTF_MAX_COORD 1.0e7
bn_result bn_gltf_check_bounds(const bn_gltf_doc *doc, bn_error *err);

/* What burnish does with a glTF extension, by name. */
typedef enum bn_gltf_ext_support {
    BN_GLTF_EXT_UNKNOWN = 0,   /* not known: kept in the output untouched; refused when required */
    BN_GLTF_EXT_DECODED,       /* read and honoured (quantization, Draco, meshopt, texture transform,
                                  instancing, lights, emissive strength, BURNISH_metals) */
    BN_GLTF_EXT_APPROXIMATED,  /* known, not fully interpreted; kept untouched; the runtime and
                                  baker use the core fallback (clearcoat, sheen, ...) */
    BN_GLTF_EXT_FALLBACK_ONLY, /* image formats burnish cannot decode (KHR_texture_basisu, ...): the
                                  texture's core `source` is used when present */
} bn_gltf_ext_support;
bn_gltf_ext_support bn_gltf_extension_support(const char *name);
/* One line on how burnish treats the extension (for the runtime's and the
 * baker's messages), e.g. "clearcoat layer not drawn: core metal/roughness". */
const char *bn_gltf_extension_note(const char *name);

/* Load a .gltf or .glb file (NULL options = defaults).
 * Refused with BN_ERR_PARSE: malformed JSON or GLB, a member name repeated in
 * an object (every command reads duplicates as an error). Refused with
 * BN_ERR_INVALID: an asset.version (or minVersion) whose major
 * version is not 2; an index out of range, a node with two parents or a
 * cycle; a primitive whose attributes' counts differ or whose indices reach
 * past its vertices; a NaN or infinity in any FLOAT accessor; a rest pose
 * outside BN_GLTF_MAX_COORD (bn_gltf_check_bounds). Refused with BN_ERR_UNSUPPORTED: an extensionsRequired
 * entry that is not BN_GLTF_EXT_DECODED (or FALLBACK_ONLY with every texture
 * having a fallback), unless allow_unsupported_required. */
bn_result bn_gltf_load(const char *path, const bn_gltf_load_options *opt, bn_gltf_doc **out, bn_error *err);
/* Load from memory; base_dir resolves external URIs ("" = none allowed). */
bn_result bn_gltf_load_memory(const void *data, size_t size, const char *base_dir, const bn_gltf_load_options *opt,
                              bn_gltf_doc **out, bn_error *err);
void bn_gltf_free(bn_gltf_doc *doc);

const bn_gltf_view *bn_gltf_get_view(const bn_gltf_doc *doc);

/* Read an accessor as floats: out receives count * components values
 * (normalized integers are mapped to [0,1] / [-1,1], other integers
 * converted; sparse applied). out_capacity is in floats. Bounds of the
 * accessor within its buffer view and buffer are checked (overflow-checked
 * arithmetic): BN_ERR_INVALID if out of range. */
bn_result bn_gltf_accessor_read_float(const bn_gltf_doc *doc, int accessor, float *out, size_t out_capacity,
                                      bn_error *err);
/* Read an index accessor (UNSIGNED_BYTE/SHORT/INT) as uint32. */
bn_result bn_gltf_accessor_read_index(const bn_gltf_doc *doc, int accessor, uint32_t *out, size_t out_capacity,
                                      bn_error *err);

/* Local transform of instance i of an EXT_mesh_gpu_instancing node
 * (column-major TRS; identity parts for absent accessors). */
bn_result bn_gltf_instance_matrix(const bn_gltf_doc *doc, int node, size_t instance, double out[16], bn_error *err);

/* The vertex positions (and normals when nrm_out is not NULL) of one
 * primitive of a node's mesh in WORLD space, posed: morph targets with the
 * weights (weights NULL: node.weights, else mesh.weights, else 0), then for
 * a node with a skin linear blend skinning with the joints' world matrices
 * (glTF: the mesh node's own transform is then ignored), else the node's
 * world matrix. world: 16 doubles (column-major) per node of the document,
 * the caller's pose (rest pose or animated). Instances are not applied.
 * pos_out/nrm_out receive count * 3 floats (count = the POSITION accessor's). */
bn_result bn_gltf_pose_primitive(const bn_gltf_doc *doc, int node, int mesh_primitive, const double *world,
                                 const double *weights, size_t weight_count, float *pos_out, float *nrm_out,
                                 size_t out_capacity, bn_error *err);

/* A new float accessor for bn_gltf_save: count * components floats. */
typedef struct bn_gltf_new_accessor {
    const float *data;
    size_t count;
    int components;           /* 1, 2, 3 or 4 */
    const char *name;         /* may be NULL */
} bn_gltf_new_accessor;

/* Mesh compression of the output. KEEP: what the input used (Draco in, Draco
 * out; EXT_meshopt_compression in, meshopt out; quantized accessors stay
 * quantized); NONE: plain accessors (quantized ones stay quantized). */
typedef enum bn_gltf_compression {
    BN_GLTF_COMPRESS_KEEP = 0, BN_GLTF_COMPRESS_NONE, BN_GLTF_COMPRESS_DRACO, BN_GLTF_COMPRESS_MESHOPT
} bn_gltf_compression;

/* Bytes the save stores as a bufferView of the output's binary buffer (a
 * probe EXR embedded in a .glb). The edit's JSON refers to blob i by the
 * bufferView index bn_gltf_blob_view_index(doc, edit, i). */
typedef struct bn_gltf_new_blob {
    const void *data;
    size_t size;
    const char *name;         /* may be NULL */
} bn_gltf_new_blob;

typedef struct bn_gltf_edit {
    const char *root_extension_json;        /* BURNISH_metals root object (JSON text) or NULL */
    const char *const *material_extension_json; /* material_count entries (each may be NULL), or NULL */
    const double (*base_color)[4];          /* material_count overrides, or NULL */
    const int *base_color_set;              /* material_count flags for base_color */
    const char *const *node_extension_json; /* node_count entries, or NULL */
    const bn_gltf_new_accessor *new_accessors; /* appended in order: their indices are
                                               bn_gltf_get_view(doc)->accessor_count + i */
    size_t new_accessor_count;
    int draco;                              /* 1: Draco-encode every triangle mesh (= compression DRACO) */
    int draco_fallback;                     /* with Draco or meshopt: keep an uncompressed fallback */
    bn_gltf_compression compression;        /* KEEP (0) by default */
    const bn_gltf_new_blob *new_blobs;      /* appended as bufferViews, in order */
    size_t new_blob_count;
    const char *generator;                  /* asset.generator, or NULL to keep */
    int content_names;                      /* 1: when "<stem>.bin" holds other bytes, the .bin is
                                               "<stem>.<16 hex digits of its bytes' hash>.bin"
                                               (docs/conventions.md "Output files") */
} bn_gltf_edit;

/* The bufferView index new blob i will have in the output of bn_gltf_save(doc, edit, ...).
 * The rule: the blobs are the output's first bufferViews, blob i is bufferView i
 * (each 4-byte aligned in buffer 0, the GLB BIN chunk or the .bin); the
 * document's own bufferViews follow, renumbered (references the save knows are
 * renumbered with them; "bufferView" numbers inside extensions the save does
 * not know are shifted by new_blob_count, the edit's root extension object is
 * written as given). -1 when blob >= edit->new_blob_count or doc/edit is NULL.
 * docs/conventions.md §3 says why the blobs come first. */
int bn_gltf_blob_view_index(const bn_gltf_doc *doc, const bn_gltf_edit *edit, size_t blob);

/* Write the document with the edit to path (.gltf or .glb by extension).
 * Refuses to overwrite the file the document was loaded from. */
bn_result bn_gltf_save(const bn_gltf_doc *doc, const bn_gltf_edit *edit, const char *path, bn_error *err);

#ifdef __cplusplus
}
#endif
#endif
