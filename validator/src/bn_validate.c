/* bn_validate.c: the BURNISH_metals validation rules as checklists, one
 * function per object kind, plus the core glTF checks a runtime relies on.
 * Rule numbers and ids: bn_diag.h; their text: spec/BURNISH_metals/README.md.
 */
#include "bn/bn_validate.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "bn/bn_csv.h"
#include "bn/bn_exr.h"
#include "bn/bn_math.h"
#include "bn/bn_probe_check.h"
#include "bn/bn_ext.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_json.h"
#include "bn/bn_uri.h"

/* ---- collection ---- */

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
} vctx;

static void add_issue(bn_validate_report *r, const bn_validate_options *opt, const bn_diag *d)
{
    r->total++;
    r->num[bn_diag_severity(d->id)]++;
    if (opt->max_issues > 0 && r->count >= (size_t)opt->max_issues) {
        r->truncated = 1;
        return;
    }
    if (r->count == r->cap) {
        size_t nc = r->cap ? r->cap * 2 : 32;
        bn_diag *ni = bn_realloc_array(r->issues, nc, sizeof *ni);
        if (!ni) {
            r->truncated = 1;
            return;
        }
        r->issues = ni;
        r->cap = nc;
    }
    r->issues[r->count++] = *d;
}

static void sink(void *user, const bn_diag *d)
{
    vctx *v = user;
    add_issue(v->rep, v->opt, d);
}

__attribute__((format(printf, 4, 5))) static void issue(vctx *v, bn_diag_id id, const bn_json *at, const char *fmt, ...)
{
    bn_diag d;
    memset(&d, 0, sizeof d);
    d.id = id;
    if (at)
        bn_json_pointer(at, d.pointer, sizeof d.pointer);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d.message, sizeof d.message, fmt, ap);
    va_end(ap);
    add_issue(v->rep, v->opt, &d);
}

__attribute__((format(printf, 4, 5))) static void issue_ptr(vctx *v, bn_diag_id id, const char *pointer, const char *fmt,
                                                            ...)
{
    bn_diag d;
    memset(&d, 0, sizeof d);
    d.id = id;
    snprintf(d.pointer, sizeof d.pointer, "%s", pointer);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d.message, sizeof d.message, fmt, ap);
    va_end(ap);
    add_issue(v->rep, v->opt, &d);
}

/* ---- JSON helpers ---- */

static int is_index(const bn_json *j)
{
    return j && j->type == BN_JSON_NUMBER && !j->non_finite && j->number >= 0 && j->number == floor(j->number) &&
           j->number < 2147483648.0;
}

/* An optional index member: TYPE_MISMATCH / INDEX_OUT_OF_RANGE; returns the
 * index or -1. */
static int ref(vctx *v, const bn_json *obj, const char *key, size_t count, const char *array)
{
    const bn_json *j = bn_json_get(obj, key);
    if (!j)
        return -1;
    if (!is_index(j)) {
        issue(v, BN_DIAG_TYPE_MISMATCH, j, "\"%s\" must be an index (an integer >= 0)", key);
        return -1;
    }
    if ((size_t)j->number >= count) {
        issue(v, BN_DIAG_INDEX_OUT_OF_RANGE, j, "\"%s\" = %.0f, but %s has %zu entries", key, j->number, array, count);
        return -1;
    }
    return (int)j->number;
}

static int ref_item(vctx *v, const bn_json *j, size_t count, const char *array)
{
    if (!is_index(j)) {
        issue(v, BN_DIAG_TYPE_MISMATCH, j, "must be an index (an integer >= 0)");
        return -1;
    }
    if ((size_t)j->number >= count) {
        issue(v, BN_DIAG_INDEX_OUT_OF_RANGE, j, "%.0f, but %s has %zu entries", j->number, array, count);
        return -1;
    }
    return (int)j->number;
}

/* The array `key` of the document (objects expected); its size or 0. */
static size_t doc_array(vctx *v, const char *key)
{
    const bn_json *a = bn_json_get(v->doc, key);
    if (!a)
        return 0;
    if (a->type != BN_JSON_ARRAY) {
        issue(v, BN_DIAG_TYPE_MISMATCH, a, "\"%s\" must be an array", key);
        return 0;
    }
    for (size_t i = 0; i < a->count; i++)
        if (a->items[i]->type != BN_JSON_OBJECT)
            issue(v, BN_DIAG_TYPE_MISMATCH, a->items[i], "must be an object");
    return a->count;
}

static const bn_json *item(const bn_json *doc, const char *key, size_t i)
{
    const bn_json *e = bn_json_at(bn_json_get(doc, key), i);
    return (e && e->type == BN_JSON_OBJECT) ? e : NULL;
}

static double num_or(const bn_json *obj, const char *key, double def)
{
    const bn_json *j = bn_json_get(obj, key);
    return (j && j->type == BN_JSON_NUMBER && !j->non_finite) ? j->number : def;
}

/* An optional non-negative integer member (below 2^53) as a size; def when
 * absent; -1 when present but not such an integer. Never converts a value
 * that does not fit (untrusted input). */
static int size_member(const bn_json *obj, const char *key, size_t def, size_t *out)
{
    const bn_json *j = bn_json_get(obj, key);
    if (!j) {
        *out = def;
        return 0;
    }
    if (j->type != BN_JSON_NUMBER || j->non_finite || !(j->number >= 0) || j->number != floor(j->number) ||
        j->number > 9007199254740992.0)
        return -1;
    *out = (size_t)j->number;
    return 0;
}

static int index_member(const bn_json *obj, const char *key)
{
    const bn_json *j = bn_json_get(obj, key);
    return is_index(j) ? (int)j->number : -1;
}

static const bn_json *ext_of(const bn_json *obj)
{
    return bn_json_get(bn_json_get(obj, "extensions"), BN_EXT_NAME);
}

/* ---- files ---- */

static size_t max_bytes(const vctx *v) { return v->opt->max_file_bytes ? v->opt->max_file_bytes : ((size_t)1 << 30); }

/* Load the bytes behind a URI (file or data:). 0 on success; on failure an
 * issue of id `fail_id` (or URI_ESCAPES) is reported at `at`. */
static int load_uri(vctx *v, const char *uri, const bn_json *at, bn_diag_id fail_id, uint8_t **data, size_t *size)
{
    bn_error err = {0};
    if (bn_uri_is_data(uri)) {
        if (bn_data_uri_decode(uri, max_bytes(v), NULL, 0, data, size, &err) != BN_OK) {
            issue(v, fail_id, at, "%s", err.msg);
            return -1;
        }
        return 0;
    }
    if (!v->base_dir) {
        issue(v, fail_id, at, "external URI \"%.120s\" cannot be read from memory", uri);
        return -1;
    }
    char path[4096];
    bn_result r = bn_uri_resolve(v->base_dir, uri, v->opt->allow_outside_uris, path, sizeof path, &err);
    if (r != BN_OK) {
        issue(v, r == BN_ERR_INVALID ? BN_DIAG_URI_ESCAPES : fail_id, at, "%s", err.msg);
        return -1;
    }
    char *buf;
    if (bn_read_file(path, max_bytes(v), &buf, size, &err) != BN_OK) {
        issue(v, fail_id, at, "%s", err.msg);
        return -1;
    }
    *data = (uint8_t *)buf;
    return 0;
}

/* ---- core glTF ---- */

static void check_asset(vctx *v)
{
    const bn_json *asset = bn_json_get(v->doc, "asset");
    const char *ver = bn_json_string(bn_json_get(asset, "version"));
    if (!ver || ver[0] != '2' || ver[1] != '.')
        issue(v, BN_DIAG_ASSET_VERSION, asset ? asset : v->doc, "asset.version must be \"2.x\"%s%s%s",
              ver ? " (is \"" : "", ver ? ver : "", ver ? "\")" : "");
    const char *gen = bn_json_string(bn_json_get(asset, "generator"));
    if (gen)
        snprintf(v->rep->info.generator, sizeof v->rep->info.generator, "%s", gen);
}

static void check_buffers(vctx *v)
{
    v->buffers = bn_calloc_array(v->n_buffers ? v->n_buffers : 1, sizeof *v->buffers);
    if (!v->buffers)
        return;
    v->buffer_count = v->n_buffers;
    for (size_t i = 0; i < v->n_buffers; i++) {
        const bn_json *b = item(v->doc, "buffers", i);
        if (!b)
            continue;
        const bn_json *bl = bn_json_get(b, "byteLength");
        if (!bl) {
            issue(v, BN_DIAG_REQUIRED_MISSING, b, "\"byteLength\" is required");
            continue;
        }
        if (!is_index(bl) || bl->number < 1) {
            issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bl, "byteLength must be an integer >= 1");
            continue;
        }
        vbuf *vb = &v->buffers[i];
        vb->byte_length = (size_t)bl->number;
        const bn_json *uri = bn_json_get(b, "uri");
        if (uri && uri->type != BN_JSON_STRING) {
            issue(v, BN_DIAG_TYPE_MISMATCH, uri, "\"uri\" must be a string");
            continue;
        }
        if (!uri) {
            if (i == 0 && v->has_glb_bin) {
                vb->data = (uint8_t *)v->glb_bin;
                vb->size = v->glb_bin_size;
            } else {
                issue(v, BN_DIAG_BUFFER_UNREADABLE, b, "buffer %zu has no uri and is not the GLB BIN chunk", i);
                continue;
            }
        } else if (load_uri(v, uri->string, uri, BN_DIAG_BUFFER_UNREADABLE, &vb->data, &vb->size) == 0) {
            vb->owned = 1;
        } else {
            continue;
        }
        if (vb->size < vb->byte_length) {
            issue(v, BN_DIAG_BUFFER_UNREADABLE, b, "buffer %zu holds %zu bytes, byteLength says %zu", i, vb->size,
                  vb->byte_length);
            continue;
        }
        vb->ok = 1;
    }
}

static size_t component_size(int ct)
{
    switch (ct) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: return 0;
    }
}

static int type_components(const char *t)
{
    static const struct { const char *n; int c; } types[] = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                                              {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
    for (size_t i = 0; t && i < sizeof types / sizeof types[0]; i++)
        if (strcmp(t, types[i].n) == 0)
            return types[i].c;
    return 0;
}

static void check_buffer_views(vctx *v)
{
    for (size_t i = 0; i < v->n_views; i++) {
        const bn_json *bv = item(v->doc, "bufferViews", i);
        if (!bv)
            continue;
        if (!bn_json_get(bv, "buffer"))
            issue(v, BN_DIAG_REQUIRED_MISSING, bv, "\"buffer\" is required");
        int b = ref(v, bv, "buffer", v->n_buffers, "buffers");
        double off = num_or(bv, "byteOffset", 0), len = num_or(bv, "byteLength", -1);
        if (len < 1 || off < 0 || off != floor(off) || len != floor(len)) {
            issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bv, "byteOffset/byteLength must be integers (byteLength >= 1)");
            continue;
        }
        double stride = num_or(bv, "byteStride", 0);
        if (bn_json_get(bv, "byteStride") && !(stride >= 4 && stride <= 252 && fmod(stride, 4) == 0))
            issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bn_json_get(bv, "byteStride"), "byteStride must be a multiple of 4 in [4, 252]");
        if (b >= 0 && v->buffers && v->buffers[b].byte_length && off + len > (double)v->buffers[b].byte_length)
            issue(v, BN_DIAG_ACCESSOR_OUT_OF_BOUNDS, bv, "bytes [%.0f, %.0f) lie beyond buffer %d (%zu bytes)", off,
                  off + len, b, v->buffers[b].byte_length);
    }
}

/* Byte range of accessor data within its bufferView is checked with
 * overflow-checked size arithmetic: offset + stride * (count - 1) + elem <= length. */
static void check_accessors(vctx *v)
{
    for (size_t i = 0; i < v->n_accessors; i++) {
        const bn_json *a = item(v->doc, "accessors", i);
        if (!a)
            continue;
        const bn_json *ctj = bn_json_get(a, "componentType"), *tj = bn_json_get(a, "type"), *cj = bn_json_get(a, "count");
        if (!ctj || !tj || !cj) {
            issue(v, BN_DIAG_REQUIRED_MISSING, a, "componentType, type and count are required");
            continue;
        }
        size_t cs = is_index(ctj) ? component_size((int)ctj->number) : 0;
        if (!cs || ctj->number == 5124) {
            issue(v, BN_DIAG_ENUM_VALUE, ctj, "componentType is not a glTF component type");
            continue;
        }
        int comps = type_components(bn_json_string(tj));
        if (!comps) {
            issue(v, BN_DIAG_ENUM_VALUE, tj, "type is not SCALAR, VEC2..4 or MAT2..4");
            continue;
        }
        if (!is_index(cj) || cj->number < 1) {
            issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, cj, "count must be an integer >= 1");
            continue;
        }
        int bvi = ref(v, a, "bufferView", v->n_views, "bufferViews");
        if (bvi < 0)
            continue;
        const bn_json *bv = item(v->doc, "bufferViews", (size_t)bvi);
        double bo = num_or(a, "byteOffset", 0);
        if (bo < 0 || bo != floor(bo) || bo > 4294967295.0) {
            issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bn_json_get(a, "byteOffset"), "byteOffset must be an integer >= 0");
            continue;
        }
        size_t elem = cs * (size_t)comps;
        size_t stride;
        if (size_member(bv, "byteStride", 0, &stride) != 0)
            continue; /* reported by check_buffer_views */
        if (stride == 0)
            stride = elem;
        size_t count = (size_t)cj->number, end = 0;
        double vlen = num_or(bv, "byteLength", 0);
        int overflow = !bn_size_mul_add(stride, count - 1, elem, &end) || !bn_size_add(end, (size_t)bo, &end);
        if (overflow)
            issue(v, BN_DIAG_ACCESSOR_OUT_OF_BOUNDS, a, "accessor %zu: its byte range overflows", i);
        else if ((double)end > vlen)
            issue(v, BN_DIAG_ACCESSOR_OUT_OF_BOUNDS, a, "accessor %zu needs %zu bytes of bufferView %d, which has %.0f", i,
                  end, bvi, vlen);
    }
}

/* Pointer to accessor data as VEC3 FLOAT; NULL (and an issue) when it is not
 * readable as such. */
static const uint8_t *vec3f_data(vctx *v, int acc, const bn_json *at, size_t *count, size_t *stride)
{
    const bn_json *a = item(v->doc, "accessors", (size_t)acc);
    if (!a)
        return NULL;
    if (num_or(a, "componentType", 0) != 5126 || !bn_json_string(bn_json_get(a, "type")) ||
        strcmp(bn_json_string(bn_json_get(a, "type")), "VEC3") != 0) {
        issue(v, BN_DIAG_ACCESSOR_TYPE, at, "accessor %d must be VEC3 FLOAT", acc);
        return NULL;
    }
    if (bn_json_get(a, "sparse")) {
        issue(v, BN_DIAG_ACCESSOR_TYPE, at, "accessor %d must not be sparse", acc);
        return NULL;
    }
    int bvi = index_member(a, "bufferView");
    const bn_json *bv = bvi >= 0 ? item(v->doc, "bufferViews", (size_t)bvi) : NULL;
    if (!bv)
        return NULL;
    int b = index_member(bv, "buffer");
    if (b < 0 || (size_t)b >= v->buffer_count || !v->buffers[b].ok)
        return NULL;
    size_t n, st, off_v, off_a, off, end;
    if (size_member(a, "count", 0, &n) || size_member(bv, "byteStride", 12, &st) ||
        size_member(bv, "byteOffset", 0, &off_v) || size_member(a, "byteOffset", 0, &off_a))
        return NULL; /* reported by the core checks */
    if (st < 12)
        st = 12;
    if (n == 0 || !bn_size_add(off_v, off_a, &off) || !bn_size_mul_add(st, n - 1, 12, &end) ||
        !bn_size_add(end, off, &end) || end > v->buffers[b].size)
        return NULL; /* ACCESSOR_OUT_OF_BOUNDS was reported */
    *count = n;
    *stride = st;
    return v->buffers[b].data + off;
}

static void check_meshes(vctx *v)
{
    for (size_t i = 0; i < v->n_meshes; i++) {
        const bn_json *m = item(v->doc, "meshes", i);
        const bn_json *prims = bn_json_get(m, "primitives");
        if (!m)
            continue;
        if (!bn_json_is(prims, BN_JSON_ARRAY) || prims->count == 0) {
            issue(v, prims ? BN_DIAG_TYPE_MISMATCH : BN_DIAG_REQUIRED_MISSING, prims ? prims : m,
                  "\"primitives\" must be a non-empty array");
            continue;
        }
        for (size_t p = 0; p < prims->count; p++) {
            const bn_json *pr = prims->items[p];
            const bn_json *attrs = bn_json_get(pr, "attributes");
            for (size_t k = 0; k < bn_json_count(attrs); k++)
                ref_item(v, attrs->items[k], v->n_accessors, "accessors");
            ref(v, pr, "indices", v->n_accessors, "accessors");
            ref(v, pr, "material", v->n_materials, "materials");
            const bn_json *targets = bn_json_get(pr, "targets");
            for (size_t t = 0; t < bn_json_count(targets); t++)
                for (size_t k = 0; k < bn_json_count(targets->items[t]); k++)
                    ref_item(v, targets->items[t]->items[k], v->n_accessors, "accessors");
        }
    }
}

static void check_texture_ref(vctx *v, const bn_json *ti)
{
    if (ti)
        ref(v, ti, "index", v->n_textures, "textures");
}

static void check_materials_core(vctx *v)
{
    for (size_t i = 0; i < v->n_materials; i++) {
        const bn_json *m = item(v->doc, "materials", i);
        const bn_json *pbr = bn_json_get(m, "pbrMetallicRoughness");
        check_texture_ref(v, bn_json_get(pbr, "baseColorTexture"));
        check_texture_ref(v, bn_json_get(pbr, "metallicRoughnessTexture"));
        check_texture_ref(v, bn_json_get(m, "normalTexture"));
        check_texture_ref(v, bn_json_get(m, "occlusionTexture"));
        check_texture_ref(v, bn_json_get(m, "emissiveTexture"));
    }
    for (size_t i = 0; i < v->n_textures; i++) {
        const bn_json *t = item(v->doc, "textures", i);
        ref(v, t, "source", v->n_images, "images");
        ref(v, t, "sampler", v->n_samplers, "samplers");
    }
    for (size_t i = 0; i < v->n_images; i++) {
        const bn_json *im = item(v->doc, "images", i);
        ref(v, im, "bufferView", v->n_views, "bufferViews");
        const char *uri = bn_json_string(bn_json_get(im, "uri"));
        if (uri && !bn_uri_is_data(uri)) {
            char path[4096];
            bn_error err;
            if (bn_uri_resolve(v->base_dir ? v->base_dir : ".", uri, v->opt->allow_outside_uris, path, sizeof path, &err) ==
                BN_ERR_INVALID)
                issue(v, BN_DIAG_URI_ESCAPES, bn_json_get(im, "uri"), "%s", err.msg);
        }
    }
}

static void check_nodes_core(vctx *v, int *parent)
{
    for (size_t i = 0; i < v->n_nodes; i++)
        parent[i] = -1;
    for (size_t i = 0; i < v->n_nodes; i++) {
        const bn_json *n = item(v->doc, "nodes", i);
        if (!n)
            continue;
        ref(v, n, "mesh", v->n_meshes, "meshes");
        ref(v, n, "camera", v->n_cameras, "cameras");
        ref(v, n, "skin", v->n_skins, "skins");
        const bn_json *lp = bn_json_get(bn_json_get(n, "extensions"), "KHR_lights_punctual");
        if (lp)
            ref(v, lp, "light", v->n_lights, "KHR_lights_punctual.lights");
        const bn_json *ch = bn_json_get(n, "children");
        for (size_t k = 0; k < bn_json_count(ch); k++) {
            int c = ref_item(v, ch->items[k], v->n_nodes, "nodes");
            if (c < 0)
                continue;
            if ((size_t)c == i)
                issue(v, BN_DIAG_NODE_HIERARCHY, ch->items[k], "node %zu is its own child", i);
            else if (parent[c] >= 0)
                issue(v, BN_DIAG_NODE_HIERARCHY, ch->items[k], "node %d has two parents (%d and %zu)", c, parent[c], i);
            else
                parent[c] = (int)i;
        }
    }
    /* cycles: walk up from every node; more than n steps means a loop */
    for (size_t i = 0; i < v->n_nodes; i++) {
        size_t steps = 0;
        for (int p = parent[i]; p >= 0 && steps <= v->n_nodes; p = parent[p])
            steps++;
        if (steps > v->n_nodes) {
            issue(v, BN_DIAG_NODE_HIERARCHY, item(v->doc, "nodes", i), "node %zu is part of a cycle", i);
            break;
        }
    }
    for (size_t s = 0; s < v->n_scenes; s++) {
        const bn_json *nodes = bn_json_get(item(v->doc, "scenes", s), "nodes");
        for (size_t k = 0; k < bn_json_count(nodes); k++)
            ref_item(v, nodes->items[k], v->n_nodes, "nodes");
    }
    ref(v, v->doc, "scene", v->n_scenes, "scenes");
}

static void check_animations_skins(vctx *v)
{
    for (size_t i = 0; i < v->n_animations; i++) {
        const bn_json *a = item(v->doc, "animations", i);
        const bn_json *samplers = bn_json_get(a, "samplers"), *channels = bn_json_get(a, "channels");
        for (size_t k = 0; k < bn_json_count(samplers); k++) {
            ref(v, samplers->items[k], "input", v->n_accessors, "accessors");
            ref(v, samplers->items[k], "output", v->n_accessors, "accessors");
        }
        for (size_t k = 0; k < bn_json_count(channels); k++) {
            ref(v, channels->items[k], "sampler", bn_json_count(samplers), "the animation's samplers");
            ref(v, bn_json_get(channels->items[k], "target"), "node", v->n_nodes, "nodes");
        }
    }
    for (size_t i = 0; i < v->n_skins; i++) {
        const bn_json *s = item(v->doc, "skins", i);
        ref(v, s, "inverseBindMatrices", v->n_accessors, "accessors");
        ref(v, s, "skeleton", v->n_nodes, "nodes");
        const bn_json *j = bn_json_get(s, "joints");
        for (size_t k = 0; k < bn_json_count(j); k++)
            ref_item(v, j->items[k], v->n_nodes, "nodes");
    }
}

/* ---- the extension ---- */

static int list_has(const bn_json *list, const char *name, const bn_json **at)
{
    for (size_t i = 0; i < bn_json_count(list); i++)
        if (bn_json_string(list->items[i]) && strcmp(list->items[i]->string, name) == 0) {
            if (at)
                *at = list->items[i];
            return 1;
        }
    return 0;
}

static void check_declaration(vctx *v, int used_anywhere)
{
    const bn_json *used = bn_json_get(v->doc, "extensionsUsed"), *req = bn_json_get(v->doc, "extensionsRequired");
    v->rep->info.extension_used = list_has(used, BN_EXT_NAME, NULL);
    if (used_anywhere && !v->rep->info.extension_used)
        issue(v, BN_DIAG_UNDECLARED_EXTENSION, used ? used : v->doc, "BURNISH_metals is used but not in extensionsUsed");
    const bn_json *at;
    if (list_has(req, BN_EXT_NAME, &at))
        issue(v, BN_DIAG_EXTENSION_REQUIRED, at, "BURNISH_metals must not be required: core glTF renders without it");
}

static void check_vpls(vctx *v)
{
    const bn_ext_vpls *vp = &v->root.vpls;
    if (!vp->present)
        return;
    const bn_json *vl = bn_json_get(ext_of(v->doc), "virtualLights");
    size_t n[3] = {0, 0, 0}, st[3] = {12, 12, 12};
    const uint8_t *d[3] = {NULL, NULL, NULL};
    int idx[3] = {vp->position, vp->normal, vp->flux};
    static const char *keys[3] = {"position", "normal", "flux"};
    for (int k = 0; k < 3; k++)
        if (idx[k] >= 0)
            d[k] = vec3f_data(v, idx[k], bn_json_get(vl, keys[k]), &n[k], &st[k]);
    if (!d[0] || !d[1] || !d[2])
        return;
    if (n[0] != n[1] || n[0] != n[2]) {
        issue(v, BN_DIAG_VPL_COUNT_MISMATCH, vl, "position/normal/flux counts %zu/%zu/%zu differ", n[0], n[1], n[2]);
        return;
    }
    v->rep->info.virtual_lights = n[0];
    if (vp->bake_count > 0 && vp->bake_count < (double)n[0])
        issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bn_json_get(vl, "bakeCount"), "bakeCount %.0f < %zu virtual lights",
              vp->bake_count, n[0]);
    int bad_finite = 0, bad_flux = 0, bad_norm = 0, unsorted = 0;
    double prev_y = INFINITY;
    for (size_t i = 0; i < n[0]; i++) {
        float p[3], nn[3], f[3];
        memcpy(p, d[0] + i * st[0], 12);
        memcpy(nn, d[1] + i * st[1], 12);
        memcpy(f, d[2] + i * st[2], 12);
        int finite = 1;
        for (int c = 0; c < 3; c++)
            finite &= isfinite(p[c]) && isfinite(nn[c]) && isfinite(f[c]);
        if (!finite) {
            if (!bad_finite++)
                issue(v, BN_DIAG_VPL_NOT_FINITE, vl, "virtual light %zu has a NaN or infinity", i);
            continue;
        }
        if ((f[0] < 0 || f[1] < 0 || f[2] < 0) && !bad_flux++)
            issue(v, BN_DIAG_VPL_NEGATIVE_FLUX, vl, "virtual light %zu has flux (%g, %g, %g)", i, f[0], f[1], f[2]);
        double len = sqrt((double)nn[0] * nn[0] + (double)nn[1] * nn[1] + (double)nn[2] * nn[2]);
        if (fabs(len - 1.0) > 1e-3 && !bad_norm++)
            issue(v, BN_DIAG_VPL_NORMAL_NOT_UNIT, vl, "virtual light %zu: |normal| = %g", i, len);
        double y = bn_luminance_f(f);
        if (y > prev_y * (1.0 + 1e-6) && !unsorted++)
            issue(v, BN_DIAG_VPL_NOT_SORTED, vl, "virtual light %zu is brighter (Y %g) than the one before (Y %g)", i, y, prev_y);
        prev_y = y;
    }
}

/* Read a resource's chain; NULL-safe. 0 on success. */
static int read_resource(vctx *v, size_t r, bn_cube_chain *chain, bn_exr_read_info *info)
{
    const bn_json *res = bn_json_at(bn_json_get(ext_of(v->doc), "resources"), r);
    const bn_ext_resource *er = &v->root.resources[r];
    uint8_t *data = NULL;
    size_t size = 0;
    int owned = 0;
    if (er->uri) {
        if (load_uri(v, er->uri, bn_json_get(res, "uri"), BN_DIAG_RESOURCE_UNREADABLE, &data, &size) != 0)
            return -1;
        owned = 1;
    } else if (er->buffer_view >= 0) {
        const bn_json *bv = item(v->doc, "bufferViews", (size_t)er->buffer_view);
        int b = index_member(bv, "buffer");
        size_t off, len, end;
        if (b < 0 || (size_t)b >= v->buffer_count || !v->buffers[b].ok || size_member(bv, "byteOffset", 0, &off) ||
            size_member(bv, "byteLength", 0, &len) || !bn_size_add(off, len, &end) || end > v->buffers[b].size) {
            issue(v, BN_DIAG_RESOURCE_UNREADABLE, res, "resource %zu: its bufferView cannot be read", r);
            return -1;
        }
        data = v->buffers[b].data + off;
        size = len;
    } else {
        return -1;
    }
    bn_error err = {0};
    char name[64];
    snprintf(name, sizeof name, "resource %zu", r);
    bn_result rr = bn_exr_read_cube_chain_mem(data, size, name, chain, info, &err);
    if (owned)
        free(data);
    if (rr != BN_OK) {
        issue(v, strstr(err.msg, "not finite") ? BN_DIAG_PROBE_IMAGE_NOT_FINITE : BN_DIAG_RESOURCE_NOT_EXR, res, "%s",
              err.msg);
        return -1;
    }
    return 0;
}

typedef struct probe_fault_ctx {
    vctx *v;
    const bn_json *at;
    int resource;
} probe_fault_ctx;

static void probe_fault(void *user, bn_diag_id id, const char *msg)
{
    const probe_fault_ctx *f = user;
    issue(f->v, id, f->at, "resource %d: %s", f->resource, msg);
}

/* Rules 30, 32, 33 (bn_probe_check.h, shared with the runtime loader). */
static void check_probe_images(vctx *v)
{
    const bn_json *probes = bn_json_get(ext_of(v->doc), "probes");
    for (size_t p = 0; p < v->root.probe_count; p++) {
        const bn_ext_probe *pr = &v->root.probes[p];
        const bn_json *pj = bn_json_at(probes, p);
        for (int which = 0; which < 2; which++) {
            int r = which == 0 ? pr->radiance : (pr->has_specular ? pr->specular.resource : -1);
            int want_size = which == 0 ? pr->size : pr->specular.size;
            int want_levels = which == 0 ? pr->levels : pr->specular.levels;
            if (r < 0 || (size_t)r >= v->root.resource_count || !want_size || !want_levels)
                continue;
            bn_cube_chain c;
            if (read_resource(v, (size_t)r, &c, NULL) != 0)
                continue;
            const bn_json *at = which == 0 ? bn_json_get(pj, "radiance") : bn_json_get(bn_json_get(pj, "specular"), "resource");
            bn_probe_chain_want want = {want_size, want_levels, which == 0, pr->far_distance};
            probe_fault_ctx fc = {v, at, r};
            bn_probe_chain_check(&c, &want, 0, probe_fault, &fc);
            bn_cube_chain_free(&c);
        }
    }
    /* resources are parsed once each above; unreferenced ones are still read */
    for (size_t r = 0; r < v->root.resource_count; r++) {
        int used = 0;
        for (size_t p = 0; p < v->root.probe_count; p++)
            used |= v->root.probes[p].radiance == (int)r || (v->root.probes[p].has_specular && v->root.probes[p].specular.resource == (int)r);
        if (!used) {
            bn_cube_chain c;
            if (read_resource(v, r, &c, NULL) == 0)
                bn_cube_chain_free(&c);
        }
    }
}

static int subtree_has_mesh(vctx *v, size_t n, int depth)
{
    const bn_json *node = item(v->doc, "nodes", n);
    if (!node || depth > 256)
        return 0;
    if (bn_json_get(node, "mesh"))
        return 1;
    const bn_json *ch = bn_json_get(node, "children");
    for (size_t k = 0; k < bn_json_count(ch); k++)
        if (is_index(ch->items[k]) && (size_t)ch->items[k]->number < v->n_nodes &&
            subtree_has_mesh(v, (size_t)ch->items[k]->number, depth + 1))
            return 1;
    return 0;
}

/* Rule 40: per channel, max over mu_m = m / 2048 of |model - exact(ior, extinction)|
 * <= 0.05 + maxError (maxError 0 when absent). A LUT is read whole (up to 256
 * entries) and evaluated from its own table. */
static void check_fresnel_consistency(vctx *v, size_t i, const bn_json *mj, bn_ext_material *m)
{
    if (m->fresnel.kind == BN_FRESNEL_INVALID || m->fresnel.kind == BN_FRESNEL_CONDUCTOR || !m->nk_valid)
        return;
    const bn_json *fj = bn_json_get(mj, "fresnel");
    double lut[3][BN_EXT_LUT_MAX];
    int lut_n = 0;
    if (m->fresnel.kind == BN_FRESNEL_LUT) {
        if (m->lut_accessor < 0)
            return;
        const bn_json *lj = bn_json_get(fj, "lut");
        size_t n, st;
        const uint8_t *d = vec3f_data(v, m->lut_accessor, lj, &n, &st);
        if (!d)
            return;
        if (n < BN_EXT_LUT_MIN || n > BN_EXT_LUT_MAX) {
            issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, lj, "a Fresnel LUT has %d..%d entries, accessor %d has %zu", BN_EXT_LUT_MIN,
                  BN_EXT_LUT_MAX, m->lut_accessor, n);
            return;
        }
        for (size_t e = 0; e < n; e++) {
            float f[3];
            memcpy(f, d + e * st, 12);
            for (int c = 0; c < 3; c++) {
                double hi = m->fresnel.f0[c] > 1.0 ? m->fresnel.f0[c] : 1.0;
                if (!(f[c] >= 0.0f && f[c] <= hi)) {
                    issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, lj, "LUT entry %zu channel %d = %g is outside [0, max(1, F0)]", e, c,
                          f[c]);
                    return;
                }
                lut[c][e] = f[c];
            }
        }
        lut_n = (int)n;
    }
    double tol = BN_EXT_FRESNEL_CONSISTENCY + (m->max_error > 0 ? m->max_error : 0.0);
    for (int c = 0; c < 3; c++) {
        double worst = 0, at = 0;
        for (int s = 0; s <= 2048; s++) {
            double mu = s / 2048.0;
            double F = lut_n ? bn_fresnel_lut_d(lut[c], lut_n, mu) : bn_fresnel_model_eval_d(&m->fresnel, c, mu);
            double d = fabs(F - bn_fresnel_conductor_d(m->ior[c], m->extinction[c], mu));
            if (!(d <= worst)) {
                worst = isnan(d) ? INFINITY : d;
                at = mu;
            }
        }
        if (worst > tol) {
            issue(v, BN_DIAG_FRESNEL_INCONSISTENT, fj,
                  "material %zu channel %d: the %s model differs from the exact Fresnel of ior %g, extinction %g by %.4f at mu = %.4f (> %.4f)",
                  i, c, bn_fresnel_kind_name(m->fresnel.kind), m->ior[c], m->extinction[c], worst, at, tol);
            break;
        }
    }
}

/* Rules 44 and 45. Dynamic: a node marked dynamic, a node an animation
 * targets, and their subtrees. A dynamic node with a mesh that no probe covers
 * (a probe on the node itself or an ancestor) renders with core PBR. */
static void check_dynamic_coverage(vctx *v)
{
    size_t n = v->n_nodes;
    int *parent = bn_calloc_array(n ? n : 1, sizeof(int));
    char *animated = bn_calloc_array(n ? n : 1, 1);
    if (!parent || !animated) {
        free(parent);
        free(animated);
        return;
    }
    for (size_t i = 0; i < n; i++)
        parent[i] = -1;
    for (size_t i = 0; i < n; i++) {
        const bn_json *ch = bn_json_get(item(v->doc, "nodes", i), "children");
        for (size_t k = 0; k < bn_json_count(ch); k++)
            if (is_index(ch->items[k]) && (size_t)ch->items[k]->number < n && parent[(size_t)ch->items[k]->number] < 0 &&
                (size_t)ch->items[k]->number != i)
                parent[(size_t)ch->items[k]->number] = (int)i;
    }
    for (size_t a = 0; a < v->n_animations; a++) {
        const bn_json *channels = bn_json_get(item(v->doc, "animations", a), "channels");
        for (size_t k = 0; k < bn_json_count(channels); k++) {
            const bn_json *node = bn_json_get(bn_json_get(channels->items[k], "target"), "node");
            if (is_index(node) && (size_t)node->number < n)
                animated[(size_t)node->number] = 1;
        }
    }
    for (size_t i = 0; i < n; i++) {
        const bn_json *node = item(v->doc, "nodes", i), *e = ext_of(node);
        if (v->nodes[i].probe >= 0 && !subtree_has_mesh(v, i, 0))
            issue(v, BN_DIAG_NODE_PROBE_NO_MESH, bn_json_get(e, "probe"), "node %zu has a probe but no mesh in its subtree", i);
        const bn_json *mj = bn_json_get(node, "mesh");
        if (!is_index(mj) || (size_t)mj->number >= v->n_meshes)
            continue;
        /* only meshes that use a material with the extension need a probe */
        int metal = 0;
        const bn_json *prims = bn_json_get(item(v->doc, "meshes", (size_t)mj->number), "primitives");
        for (size_t p = 0; p < bn_json_count(prims); p++) {
            const bn_json *mat = bn_json_get(prims->items[p], "material");
            metal |= is_index(mat) && (size_t)mat->number < v->n_materials && v->materials[(size_t)mat->number].present;
        }
        if (!metal)
            continue;
        int dynamic = 0, covered = 0;
        size_t steps = 0;
        for (int p = (int)i; p >= 0 && steps++ <= n; p = parent[p]) {
            dynamic |= v->nodes[p].dynamic || animated[p];
            covered |= v->nodes[p].probe >= 0;
        }
        if (dynamic && !covered)
            issue(v, BN_DIAG_DYNAMIC_WITHOUT_PROBE, e ? e : node, "dynamic node %zu has a mesh but no probe covers it: it renders with core PBR", i);
    }
    free(parent);
    free(animated);
}

static void check_extension(vctx *v)
{
    const bn_json *root_ext = ext_of(v->doc);
    int used_anywhere = root_ext != NULL;
    bn_ext_parse_ctx pc = {sink, v, "", {v->n_accessors, v->n_views, v->n_nodes, v->n_materials}};
    bn_ext_parse_root(&pc, root_ext, &v->root);
    v->rep->info.probes = v->root.probe_count;
    v->rep->info.resources = v->root.resource_count;
    if (v->root.present)
        snprintf(v->rep->info.version, sizeof v->rep->info.version, "%d.%d", v->root.version_major, v->root.version_minor);
    v->materials = bn_calloc_array(v->n_materials ? v->n_materials : 1, sizeof *v->materials);
    v->nodes = bn_calloc_array(v->n_nodes ? v->n_nodes : 1, sizeof *v->nodes);
    v->probe_used = bn_calloc_array(v->root.probe_count ? v->root.probe_count : 1, sizeof(int));
    if (!v->materials || !v->nodes || !v->probe_used)
        return;
    for (size_t i = 0; i < v->n_materials; i++) {
        const bn_json *mat = item(v->doc, "materials", i), *e = ext_of(mat);
        bn_ext_parse_material(&pc, e, &v->materials[i]);
        if (!e)
            continue;
        used_anywhere = 1;
        v->rep->info.metal_materials++;
        bn_ext_material *m = &v->materials[i];
        check_fresnel_consistency(v, i, e, m);
        const bn_json *pbr = bn_json_get(mat, "pbrMetallicRoughness");
        double metallic = num_or(pbr, "metallicFactor", 1.0);
        if (metallic != 1.0)
            issue(v, BN_DIAG_METALLIC_NOT_ONE, pbr ? pbr : mat, "material %zu has the extension but metallicFactor %g", i, metallic);
        if (m->fresnel.kind != BN_FRESNEL_INVALID && !bn_json_get(pbr, "baseColorTexture")) {
            double f0[3], bc[4] = {1, 1, 1, 1};
            bn_ext_material_f0(m, f0);
            const bn_json *bcf = bn_json_get(pbr, "baseColorFactor");
            for (size_t c = 0; c < 4 && c < bn_json_count(bcf); c++)
                bc[c] = bn_json_number_or(bcf->items[c], 1.0);
            for (int c = 0; c < 3; c++) {
                double want = f0[c] < 0 ? 0 : (f0[c] > 1 ? 1 : f0[c]);
                if (fabs(bc[c] - want) > 0.01) {
                    issue(v, BN_DIAG_BASE_COLOR_FALLBACK, bcf ? bcf : (pbr ? pbr : mat),
                          "material %zu: baseColorFactor[%d] = %g, the fallback should be F0 %.4f", i, c, bc[c], want);
                    break;
                }
            }
        }
    }
    for (size_t i = 0; i < v->n_nodes; i++) {
        const bn_json *e = ext_of(item(v->doc, "nodes", i));
        bn_ext_parse_node(&pc, e, v->root.probe_count, &v->nodes[i]);
        if (e)
            used_anywhere = 1;
        if (v->nodes[i].probe >= 0)
            v->probe_used[v->nodes[i].probe] = 1;
    }
    check_declaration(v, used_anywhere);
    check_dynamic_coverage(v);
    const bn_json *probes = bn_json_get(root_ext, "probes");
    for (size_t p = 0; p < v->root.probe_count; p++)
        if (!v->probe_used[p])
            issue(v, BN_DIAG_PROBE_UNUSED, bn_json_at(probes, p), "no node refers to probe %zu", p);
    check_vpls(v);
    check_probe_images(v);
}

/* ---- entry points ---- */

static uint32_t rd32(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }

static void validate_bytes(vctx *v, const uint8_t *data, size_t size)
{
    const char *json = (const char *)data;
    size_t json_len = size;
    if (size >= 4 && memcmp(data, "glTF", 4) == 0) {
        v->rep->info.is_glb = 1;
        if (size < 20) {
            issue_ptr(v, BN_DIAG_GLB_CONTAINER, "", "GLB shorter than its 12-byte header and first chunk header");
            v->rep->unreadable = 1;
            return;
        }
        uint32_t version = rd32(data + 4), length = rd32(data + 8);
        uint32_t clen = rd32(data + 12), ctype = rd32(data + 16);
        if (version != 2 || length != size || ctype != 0x4E4F534Au || (size_t)clen > size - 20 || clen % 4 != 0) {
            issue_ptr(v, BN_DIAG_GLB_CONTAINER, "",
                      "GLB header: version %u (2), length %u (file %zu), first chunk type 0x%08x (JSON), length %u", version,
                      length, size, ctype, clen);
            v->rep->unreadable = 1;
            return;
        }
        json = (const char *)data + 20;
        json_len = clen;
        size_t rest = size - 20 - clen;
        if (rest > 0) {
            const uint8_t *c2 = data + 20 + clen;
            uint32_t l2 = rest >= 8 ? rd32(c2) : 0, t2 = rest >= 8 ? rd32(c2 + 4) : 0;
            if (rest < 8 || t2 != 0x004E4942u || (size_t)l2 > rest - 8) {
                issue_ptr(v, BN_DIAG_GLB_CONTAINER, "", "GLB: the second chunk is not a well-formed BIN chunk");
                v->rep->unreadable = 1;
                return;
            }
            v->glb_bin = c2 + 8;
            v->glb_bin_size = l2;
            v->has_glb_bin = 1;
        }
        /* trailing spaces pad the JSON chunk */
        while (json_len > 0 && (json[json_len - 1] == ' ' || json[json_len - 1] == '\0'))
            json_len--;
    }
    bn_json *doc = NULL;
    bn_error err = {0};
    if (bn_json_parse(json, json_len, v->name, &doc, &err) != BN_OK) {
        issue_ptr(v, BN_DIAG_JSON_SYNTAX, "", "%s", err.msg);
        v->rep->unreadable = 1;
        return;
    }
    if (doc->type != BN_JSON_OBJECT) {
        issue_ptr(v, BN_DIAG_TYPE_MISMATCH, "", "a glTF document is a JSON object");
        bn_json_free(doc);
        return;
    }
    v->doc = doc;
    check_asset(v);
    v->n_accessors = doc_array(v, "accessors");
    v->n_views = doc_array(v, "bufferViews");
    v->n_buffers = doc_array(v, "buffers");
    v->n_meshes = doc_array(v, "meshes");
    v->n_materials = doc_array(v, "materials");
    v->n_nodes = doc_array(v, "nodes");
    v->n_scenes = doc_array(v, "scenes");
    v->n_textures = doc_array(v, "textures");
    v->n_images = doc_array(v, "images");
    v->n_samplers = doc_array(v, "samplers");
    v->n_cameras = doc_array(v, "cameras");
    v->n_skins = doc_array(v, "skins");
    v->n_animations = doc_array(v, "animations");
    v->n_lights = bn_json_count(bn_json_get(bn_json_get(bn_json_get(doc, "extensions"), "KHR_lights_punctual"), "lights"));
    v->rep->info.nodes = v->n_nodes;
    v->rep->info.meshes = v->n_meshes;
    v->rep->info.materials = v->n_materials;
    v->rep->info.buffers = v->n_buffers;
    check_buffers(v);
    check_buffer_views(v);
    check_accessors(v);
    check_meshes(v);
    check_materials_core(v);
    int *parent = bn_calloc_array(v->n_nodes ? v->n_nodes : 1, sizeof(int));
    if (parent) {
        check_nodes_core(v, parent);
        free(parent);
    }
    check_animations_skins(v);
    check_extension(v);
}

static void cleanup(vctx *v)
{
    for (size_t i = 0; i < v->buffer_count; i++)
        if (v->buffers[i].owned)
            free(v->buffers[i].data);
    free(v->buffers);
    free(v->materials);
    free(v->nodes);
    free(v->probe_used);
    bn_ext_root_free(&v->root);
    bn_json_free((bn_json *)v->doc);
}

bn_result bn_validate_memory(const void *data, size_t size, const char *name, const char *base_dir,
                             const bn_validate_options *opt, bn_validate_report *out)
{
    static const bn_validate_options defaults = {0, 0, 0};
    memset(out, 0, sizeof *out);
    vctx v;
    memset(&v, 0, sizeof v);
    v.opt = opt ? opt : &defaults;
    v.rep = out;
    v.name = name ? name : "asset";
    v.base_dir = base_dir;
    validate_bytes(&v, data, size);
    cleanup(&v);
    return BN_OK;
}

bn_result bn_validate_file(const char *path, const bn_validate_options *opt, bn_validate_report *out)
{
    static const bn_validate_options defaults = {0, 0, 0};
    const bn_validate_options *o = opt ? opt : &defaults;
    char *data;
    size_t size;
    bn_error err = {0};
    bn_result r = bn_read_file(path, o->max_file_bytes ? o->max_file_bytes : ((size_t)1 << 30), &data, &size, &err);
    if (r != BN_OK) {
        memset(out, 0, sizeof *out);
        vctx v;
        memset(&v, 0, sizeof v);
        v.opt = o;
        v.rep = out;
        issue_ptr(&v, BN_DIAG_IO_ERROR, "", "%s", err.msg);
        out->unreadable = 1;
        return r == BN_ERR_OUT_OF_MEMORY ? r : BN_OK;
    }
    char dir[4096];
    bn_path_dirname(path, dir, sizeof dir);
    r = bn_validate_memory(data, size, path, dir, o, out);
    free(data);
    return r;
}

void bn_validate_report_free(bn_validate_report *r)
{
    if (r) {
        free(r->issues);
        memset(r, 0, sizeof *r);
    }
}

bn_result bn_validate_report_json(const bn_validate_report *r, const char *uri, char **out, bn_error *err)
{
    bn_json *o = bn_json_new(BN_JSON_OBJECT);
    int ok = o != NULL;
    ok &= bn_json_set(o, "uri", bn_json_new_string(uri ? uri : ""));
    ok &= bn_json_set(o, "validatorVersion", bn_json_new_string("burnish " BN_VERSION_STRING));
    bn_json *is = bn_json_new(BN_JSON_OBJECT);
    ok &= bn_json_set(is, "numErrors", bn_json_new_number((double)r->num[BN_SEV_ERROR]));
    ok &= bn_json_set(is, "numWarnings", bn_json_new_number((double)r->num[BN_SEV_WARNING]));
    ok &= bn_json_set(is, "numInfos", bn_json_new_number((double)r->num[BN_SEV_INFO]));
    ok &= bn_json_set(is, "numHints", bn_json_new_number((double)r->num[BN_SEV_HINT]));
    bn_json *msgs = bn_json_new(BN_JSON_ARRAY);
    for (size_t i = 0; ok && i < r->count; i++) {
        const bn_diag *d = &r->issues[i];
        bn_json *m = bn_json_new(BN_JSON_OBJECT);
        ok &= bn_json_set(m, "code", bn_json_new_string(bn_diag_code(d->id)));
        ok &= bn_json_set(m, "message", bn_json_new_string(d->message));
        ok &= bn_json_set(m, "severity", bn_json_new_number(bn_diag_severity(d->id)));
        /* RFC 6901: "" is the whole document; issues about the file itself have none */
        if (d->id > BN_DIAG_GLB_CONTAINER)
            ok &= bn_json_set(m, "pointer", bn_json_new_string(d->pointer));
        ok &= bn_json_push(msgs, m);
    }
    ok &= bn_json_set(is, "messages", msgs);
    ok &= bn_json_set(is, "truncated", bn_json_new_bool(r->truncated));
    ok &= bn_json_set(o, "issues", is);
    bn_json *info = bn_json_new(BN_JSON_OBJECT);
    const bn_validate_info *in = &r->info;
    ok &= bn_json_set(info, "generator", bn_json_new_string(in->generator));
    ok &= bn_json_set(info, "format", bn_json_new_string(in->is_glb ? "glb" : "gltf"));
    ok &= bn_json_set(info, "extensionUsed", bn_json_new_bool(in->extension_used));
    if (in->version[0])
        ok &= bn_json_set(info, "extensionVersion", bn_json_new_string(in->version));
    ok &= bn_json_set(info, "nodeCount", bn_json_new_number((double)in->nodes));
    ok &= bn_json_set(info, "meshCount", bn_json_new_number((double)in->meshes));
    ok &= bn_json_set(info, "materialCount", bn_json_new_number((double)in->materials));
    ok &= bn_json_set(info, "metalMaterialCount", bn_json_new_number((double)in->metal_materials));
    ok &= bn_json_set(info, "probeCount", bn_json_new_number((double)in->probes));
    ok &= bn_json_set(info, "resourceCount", bn_json_new_number((double)in->resources));
    ok &= bn_json_set(info, "virtualLightCount", bn_json_new_number((double)in->virtual_lights));
    ok &= bn_json_set(o, "info", info);
    if (!ok) {
        bn_json_free(o);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    bn_result res = bn_json_write(o, 2, out, NULL, err);
    bn_json_free(o);
    return res;
}
