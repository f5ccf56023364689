/* bn_ext.h: the BURNISH_metals extension in memory: parse from JSON (defaults
 * first, every index range-checked once, schema rules reported as
 * diagnostics) and build back to JSON.
 *
 * The parse functions take the extension's own object (the value of
 * "BURNISH_metals") and report problems through a bn_diag_fn with JSON
 * pointers; `prefix` is prepended to pointers computed within the value's
 * document (pass "" when the value lives in the whole glTF document's tree,
 * or e.g. "/materials/2/extensions" when it was parsed from that object's raw
 * "extensions" text, whose root is the extensions object).
 * Each returns the number of error-severity diagnostics it emitted; the
 * struct is filled as far as possible either way (missing values keep their
 * defaults, bad indices become -1).
 */
#ifndef BN_EXT_H
#define BN_EXT_H

#include <stddef.h>

#include "bn/bn_diag.h"
#include "bn/bn_fresnel_fit.h"
#include "bn/bn_gltf.h"
#include "bn/bn_json.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BN_EXT_NAME "BURNISH_metals"
#define BN_EXT_VERSION "1.0"
/* Consistency tolerance of a fitted Fresnel model against the exact Fresnel
 * of the material's ior/extinction (spec rule 40): 0.05 absolute. */
#define BN_EXT_FRESNEL_CONSISTENCY 0.05
enum { BN_EXT_MAX_FACE = 8192, BN_EXT_LUT_MIN = 2, BN_EXT_LUT_MAX = 256 };

typedef struct bn_ext_resource {
    char *uri;         /* NULL when stored in a bufferView */
    int buffer_view;   /* -1 when external */
    char *name;
} bn_ext_resource;

typedef struct bn_ext_specular {
    int resource;      /* -1 when absent */
    int size;
    int levels;        /* = roughness count */
    double *roughness;
} bn_ext_specular;

typedef struct bn_ext_probe {
    char *name;
    double position[3];
    int size;          /* face edge of radiance level 0 */
    int levels;        /* log2(size) + 1 */
    int radiance;      /* resource index */
    double far_distance;
    int has_specular;
    bn_ext_specular specular;
    int has_influence;
    double influence_min[3], influence_max[3];
} bn_ext_probe;

typedef struct bn_ext_vpls {
    int present;
    int position, normal, flux; /* accessor indices */
    double clamp_distance;
    double paths;               /* light paths traced */
    double bake_count;          /* 0 when absent */
} bn_ext_vpls;

typedef struct bn_ext_root {
    int present;
    int version_major, version_minor;
    char *version;              /* the "version" string as written, NULL when absent */
    char *generator;
    bn_ext_resource *resources;
    size_t resource_count;
    bn_ext_probe *probes;
    size_t probe_count;
    bn_ext_vpls vpls;
    bn_json *bake;              /* deep copy of the free-form "bake" object, or NULL */
} bn_ext_root;

typedef struct bn_ext_material {
    int present;
    char metal[8];              /* "" when absent */
    double ior[3], extinction[3];
    int nk_valid;               /* ior and extinction were read and are physical */
    bn_fresnel_model fresnel;   /* kind BN_FRESNEL_INVALID when unusable */
    int lut_accessor;           /* lut model: the accessor (values loaded by the caller) */
    double max_error;           /* -1 when absent */
} bn_ext_material;

typedef struct bn_ext_node {
    int present;
    int dynamic;
    int probe;                  /* -1 when absent */
} bn_ext_node;

/* Sizes of the document's arrays that extension indices point into. */
typedef struct bn_ext_counts {
    size_t accessors, buffer_views, nodes, materials;
} bn_ext_counts;

typedef struct bn_ext_parse_ctx {
    bn_diag_fn emit;   /* may be NULL */
    void *user;
    const char *prefix;
    bn_ext_counts counts;
} bn_ext_parse_ctx;

int bn_ext_parse_root(const bn_ext_parse_ctx *ctx, const bn_json *v, bn_ext_root *out);
int bn_ext_parse_material(const bn_ext_parse_ctx *ctx, const bn_json *v, bn_ext_material *out);
/* probe_count: the root's probe count (node.probe is checked against it). */
int bn_ext_parse_node(const bn_ext_parse_ctx *ctx, const bn_json *v, size_t probe_count, bn_ext_node *out);

void bn_ext_root_free(bn_ext_root *r);

/* A document's BURNISH_metals, parsed once: the root value and every
 * material's and node's, from the view's raw "extensions" texts, with the
 * view's array sizes as the index ranges. An absent value reads as the parse
 * functions' defaults (present 0). */
typedef struct bn_ext_doc {
    bn_ext_root root;
    int root_errors;             /* error diagnostics of the root value */
    size_t material_count;       /* = view->material_count */
    bn_ext_material *materials;
    int *material_errors;
    size_t node_count;           /* = view->node_count */
    bn_ext_node *nodes;
    int errors;                  /* all error diagnostics, unparsable "extensions" texts included */
} bn_ext_doc;

/* Parse the view's extension values into a new bn_ext_doc (*out; free with
 * bn_ext_doc_free). diag (may be NULL) receives the diagnostics with JSON
 * pointers into the whole document ("/materials/2/extensions/..."); its
 * prefix and counts are ignored. BN_ERR_OUT_OF_MEMORY is the only failure:
 * invalid values are diagnostics, not errors. */
bn_result bn_ext_read(const bn_gltf_view *view, const bn_ext_parse_ctx *diag, bn_ext_doc **out, bn_error *err);
void bn_ext_doc_free(bn_ext_doc *d);

/* Build the JSON value of "BURNISH_metals" (NULL on out of memory). Absent
 * optional members are omitted; a non-finite number makes bn_json_write fail. */
bn_json *bn_ext_build_root(const bn_ext_root *r);
bn_json *bn_ext_build_material(const bn_ext_material *m);
bn_json *bn_ext_build_node(const bn_ext_node *n);

/* The F0 a fitted Fresnel model gives (conductor: F0 of ior/extinction). */
void bn_ext_material_f0(const bn_ext_material *m, double f0[3]);

#ifdef __cplusplus
}
#endif
#endif
