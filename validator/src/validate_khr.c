/* validate_khr.c: the indices and parameters inside the glTF extension
 * objects burnish reads: KHR_draco_mesh_compression (primitives),
 * EXT_meshopt_compression (buffer views; KHR_meshopt_compression alike),
 * EXT_mesh_gpu_instancing (nodes), and the image sources of
 * KHR_texture_basisu / EXT_texture_webp / EXT_texture_avif / MSFT_texture_dds
 * (spec/BURNISH_metals/README.md, rules 17, 18, 51, 52); and rule 5 for
 * every extension: an extension object, or an extensionsRequired entry, whose
 * name extensionsUsed does not list. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bn/bn_json.h"
#include "validate.h"

static const bn_json *ext_member(const bn_json *obj, const char *name)
{
    const bn_json *e = bn_json_get(bn_json_get(obj, "extensions"), name);
    return (e && e->type == BN_JSON_OBJECT) ? e : NULL;
}

static const bn_json *meshopt_of(const bn_json *obj)
{
    const bn_json *e = ext_member(obj, "EXT_meshopt_compression");
    return e ? e : ext_member(obj, "KHR_meshopt_compression");
}

int vld_is_meshopt_fallback(const bn_json *buffer)
{
    const bn_json *f = bn_json_get(meshopt_of(buffer), "fallback");
    return f && f->type == BN_JSON_BOOL && f->boolean;
}

/* ---- KHR_draco_mesh_compression ---- */

static void check_draco(vctx *v, const bn_json *prim, const bn_json *d)
{
    if (!bn_json_get(d, "bufferView"))
        vld_issue(v, BN_DIAG_REQUIRED_MISSING, d, "\"bufferView\" is required");
    vld_ref(v, d, "bufferView", v->n_views, "bufferViews");
    const bn_json *attrs = bn_json_get(d, "attributes");
    if (!attrs) {
        vld_issue(v, BN_DIAG_REQUIRED_MISSING, d, "\"attributes\" is required");
    } else if (attrs->type != BN_JSON_OBJECT) {
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, attrs, "\"attributes\" must be an object");
    } else {
        for (size_t k = 0; k < attrs->count; k++) {
            const bn_json *id = attrs->items[k];
            const char *name = attrs->keys[k];
            if (!vld_is_index(id)) {
                vld_issue(v, BN_DIAG_TYPE_MISMATCH, id, "the Draco attribute id of %.60s must be an integer >= 0", name);
                continue;
            }
            if (!bn_json_get(bn_json_get(prim, "attributes"), name))
                vld_issue(v, BN_DIAG_COMPRESSION_PARAMS, id, "%.60s is not one of the primitive's attributes", name);
            /* pairs compared only for a plausible attribute count (bounded work on hostile input) */
            for (size_t e = 0; e < k && attrs->count <= 256; e++)
                if (vld_is_index(attrs->items[e]) && attrs->items[e]->number == id->number) {
                    vld_issue(v, BN_DIAG_COMPRESSION_PARAMS, id, "%.60s and %.60s name the same Draco attribute %.0f", attrs->keys[e],
                              name, id->number);
                    break;
                }
        }
    }
    double mode = vld_num_or(prim, "mode", 4);
    if (mode != 4 && mode != 5)
        vld_issue(v, BN_DIAG_COMPRESSION_PARAMS, bn_json_get(prim, "mode"),
                  "KHR_draco_mesh_compression holds triangles or triangle strips only (mode 4 or 5), not mode %g", mode);
}

/* ---- EXT_meshopt_compression ---- */

static void check_meshopt(vctx *v, size_t view, const bn_json *bv, const bn_json *mo)
{
    static const char *const modes[] = {"ATTRIBUTES", "TRIANGLES", "INDICES", NULL};
    static const char *const filters[] = {"NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL", NULL};
    static const char *const req[] = {"buffer", "byteLength", "byteStride", "count", "mode"};
    for (int k = 0; k < 5; k++)
        if (!bn_json_get(mo, req[k]))
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, mo, "\"%s\" is required", req[k]);
    int b = vld_ref(v, mo, "buffer", v->n_buffers, "buffers");
    double off = 0, len = 0, stride = 0, count = 0;
    int ok = vld_number(v, mo, "byteOffset", 0, 4294967295.0 * 65536, 0, &off) >= 0;
    ok &= vld_number(v, mo, "byteLength", 1, 4294967295.0 * 65536, 0, &len) > 0;
    ok &= vld_number(v, mo, "byteStride", 1, 256, 0, &stride) > 0;
    ok &= vld_number(v, mo, "count", 1, 4294967295.0 * 65536, 0, &count) > 0;
    int mode = vld_enum(v, mo, "mode", modes);
    int filter = bn_json_get(mo, "filter") ? vld_enum(v, mo, "filter", filters) : 0;
    static const char *const ints[] = {"byteOffset", "byteLength", "byteStride", "count"};
    for (int k = 0; k < 4; k++) {
        const bn_json *j = bn_json_get(mo, ints[k]);
        if (j && j->type == BN_JSON_NUMBER && !j->non_finite && j->number != floor(j->number)) {
            vld_issue(v, BN_DIAG_TYPE_MISMATCH, j, "\"%s\" must be an integer", ints[k]);
            ok = 0;
        }
    }
    if (ok && b >= 0 && v->buffers && v->buffers[b].byte_length && off + len > (double)v->buffers[b].byte_length)
        vld_issue(v, BN_DIAG_ACCESSOR_OUT_OF_BOUNDS, mo, "compressed bytes [%.0f, %.0f) lie beyond buffer %d (%zu bytes)", off,
                  off + len, b, v->buffers[b].byte_length);
    if (!ok || mode < 0 || filter < 0)
        return;
    const char *bad = NULL;
    if (mode == 0 && fmod(stride, 4) != 0)
        bad = "ATTRIBUTES needs a byteStride that is a multiple of 4";
    else if (mode == 1 && fmod(count, 3) != 0)
        bad = "TRIANGLES needs a count that is a multiple of 3";
    else if (mode != 0 && stride != 2 && stride != 4)
        bad = "TRIANGLES and INDICES need a byteStride of 2 or 4";
    else if (filter > 0 && mode != 0)
        bad = "a filter applies to ATTRIBUTES only";
    else if (filter == 1 && stride != 4 && stride != 8)
        bad = "OCTAHEDRAL needs a byteStride of 4 or 8";
    else if (filter == 2 && stride != 8)
        bad = "QUATERNION needs a byteStride of 8";
    else if (filter == 3 && fmod(stride, 4) != 0)
        bad = "EXPONENTIAL needs a byteStride that is a multiple of 4";
    if (bad) {
        vld_issue(v, BN_DIAG_COMPRESSION_PARAMS, mo, "bufferView %zu: %s", view, bad);
        return;
    }
    double vlen = vld_num_or(bv, "byteLength", -1);
    if (vlen >= 1 && stride * count != vlen)
        vld_issue(v, BN_DIAG_COMPRESSION_PARAMS, mo,
                  "bufferView %zu: count %.0f x byteStride %.0f = %.0f decoded bytes, but the bufferView's byteLength is %.0f", view,
                  count, stride, stride * count, vlen);
}

void vld_check_compression(vctx *v)
{
    for (size_t i = 0; i < v->n_meshes; i++) {
        const bn_json *prims = bn_json_get(vld_item(v->doc, "meshes", i), "primitives");
        for (size_t p = 0; p < bn_json_count(prims); p++) {
            const bn_json *d = bn_json_get(bn_json_get(prims->items[p], "extensions"), "KHR_draco_mesh_compression");
            if (d && d->type != BN_JSON_OBJECT)
                vld_issue(v, BN_DIAG_TYPE_MISMATCH, d, "KHR_draco_mesh_compression must be an object");
            else if (d)
                check_draco(v, prims->items[p], d);
        }
    }
    for (size_t i = 0; i < v->n_views; i++) {
        const bn_json *bv = vld_item(v->doc, "bufferViews", i);
        const bn_json *mo = meshopt_of(bv);
        if (mo)
            check_meshopt(v, i, bv, mo);
    }
}

/* ---- EXT_mesh_gpu_instancing ---- */

static int accessor_is(vctx *v, int acc, const char *type, int quantized_ok, int normalized_only)
{
    const bn_json *a = vld_item(v->doc, "accessors", (size_t)acc);
    const char *t = bn_json_string(bn_json_get(a, "type"));
    double ct = vld_num_or(a, "componentType", 0);
    const bn_json *nj = bn_json_get(a, "normalized");
    int normalized = nj && nj->type == BN_JSON_BOOL && nj->boolean;
    if (!t || strcmp(t, type) != 0)
        return 0;
    if (ct == 5126)
        return !normalized;
    if (ct == 5120 || ct == 5122)
        return normalized_only ? normalized : quantized_ok;
    return 0;
}

static size_t accessor_count(vctx *v, int acc)
{
    size_t n = 0;
    const bn_json *a = vld_item(v->doc, "accessors", (size_t)acc);
    if (!a || vld_size_member(a, "count", 0, &n) != 0)
        return 0;
    return n;
}

size_t vld_instance_count(vctx *v, size_t node)
{
    const bn_json *attrs = bn_json_get(ext_member(vld_item(v->doc, "nodes", node), "EXT_mesh_gpu_instancing"), "attributes");
    for (size_t k = 0; k < bn_json_count(attrs); k++)
        if (vld_is_index(attrs->items[k]) && (size_t)attrs->items[k]->number < v->n_accessors)
            return accessor_count(v, (int)attrs->items[k]->number);
    return 0;
}

static int list_has_name(const bn_json *list, const char *name)
{
    for (size_t i = 0; i < bn_json_count(list); i++)
        if (bn_json_string(list->items[i]) && strcmp(list->items[i]->string, name) == 0)
            return 1;
    return 0;
}

void vld_check_instancing(vctx *v)
{
    int quantized = list_has_name(bn_json_get(v->doc, "extensionsUsed"), "KHR_mesh_quantization");
    for (size_t i = 0; i < v->n_nodes; i++) {
        const bn_json *n = vld_item(v->doc, "nodes", i);
        const bn_json *raw = bn_json_get(bn_json_get(n, "extensions"), "EXT_mesh_gpu_instancing");
        if (!raw)
            continue;
        if (raw->type != BN_JSON_OBJECT) {
            vld_issue(v, BN_DIAG_TYPE_MISMATCH, raw, "EXT_mesh_gpu_instancing must be an object");
            continue;
        }
        if (!bn_json_get(n, "mesh"))
            vld_issue(v, BN_DIAG_INSTANCING_INVALID, raw, "EXT_mesh_gpu_instancing on a node without a mesh");
        const bn_json *attrs = bn_json_get(raw, "attributes");
        if (!attrs) {
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, raw, "\"attributes\" is required");
            continue;
        }
        if (attrs->type != BN_JSON_OBJECT) {
            vld_issue(v, BN_DIAG_TYPE_MISMATCH, attrs, "\"attributes\" must be an object");
            continue;
        }
        size_t first = 0;
        int have_first = 0;
        for (size_t k = 0; k < attrs->count; k++) {
            int acc = vld_ref_item(v, attrs->items[k], v->n_accessors, "accessors");
            if (acc < 0)
                continue;
            const char *name = attrs->keys[k];
            int ok = 1;
            if (strcmp(name, "TRANSLATION") == 0 || strcmp(name, "SCALE") == 0)
                ok = accessor_is(v, acc, "VEC3", quantized, 0);
            else if (strcmp(name, "ROTATION") == 0)
                ok = accessor_is(v, acc, "VEC4", 1, 1);
            if (!ok)
                vld_issue(v, BN_DIAG_INSTANCING_INVALID, attrs->items[k],
                          "%s: accessor %d must be %s FLOAT%s", name, acc, strcmp(name, "ROTATION") == 0 ? "VEC4" : "VEC3",
                          strcmp(name, "ROTATION") == 0 ? " or normalized BYTE/SHORT"
                                                        : (quantized ? " or BYTE/SHORT (KHR_mesh_quantization)" : ""));
            size_t c = accessor_count(v, acc);
            if (!have_first) {
                first = c;
                have_first = 1;
            } else if (c != first) {
                vld_issue(v, BN_DIAG_INSTANCING_INVALID, attrs->items[k], "%s has %zu instances, %s has %zu", name, c,
                          attrs->keys[0], first);
            }
        }
    }
}

/* ---- image-format texture sources ---- */

void vld_check_texture_sources(vctx *v)
{
    static const char *const exts[] = {"KHR_texture_basisu", "EXT_texture_webp", "EXT_texture_avif", "MSFT_texture_dds"};
    for (size_t i = 0; i < v->n_textures; i++) {
        const bn_json *t = vld_item(v->doc, "textures", i);
        for (int k = 0; k < 4; k++) {
            const bn_json *e = bn_json_get(bn_json_get(t, "extensions"), exts[k]);
            if (e && e->type != BN_JSON_OBJECT)
                vld_issue(v, BN_DIAG_TYPE_MISMATCH, e, "%s must be an object", exts[k]);
            else if (e)
                vld_ref(v, e, "source", v->n_images, "images");
        }
    }
}

/* Rule 5 beyond BURNISH_metals: each undeclared name once, at its first object
 * (document order). The parser bounds the depth (BN_JSON_MAX_DEPTH). */
static void walk_undeclared(vctx *v, const bn_json *j, const bn_json *used, const char **seen, size_t *nseen, size_t cap)
{
    if (j->type == BN_JSON_OBJECT) {
        const bn_json *ex = bn_json_get(j, "extensions");
        for (size_t k = 0; ex && ex->type == BN_JSON_OBJECT && k < ex->count; k++) {
            const char *name = ex->keys[k];
            if (strcmp(name, "BURNISH_metals") == 0 || list_has_name(used, name))
                continue;
            int dup = 0;
            for (size_t s = 0; s < *nseen && !dup; s++)
                dup = strcmp(seen[s], name) == 0;
            if (dup)
                continue;
            if (*nseen < cap)
                seen[(*nseen)++] = name;
            vld_issue(v, BN_DIAG_UNDECLARED_EXTENSION, ex->items[k], "%.80s is used but not listed in extensionsUsed", name);
        }
    }
    if (j->type == BN_JSON_OBJECT || j->type == BN_JSON_ARRAY)
        for (size_t k = 0; k < j->count; k++)
            walk_undeclared(v, j->items[k], used, seen, nseen, cap);
}

void vld_check_undeclared(vctx *v)
{
    const bn_json *used = bn_json_get(v->doc, "extensionsUsed"), *req = bn_json_get(v->doc, "extensionsRequired");
    const char *seen[64];
    size_t nseen = 0;
    walk_undeclared(v, v->doc, used, seen, &nseen, sizeof seen / sizeof seen[0]);
    for (size_t i = 0; i < bn_json_count(req); i++) {
        const char *name = bn_json_string(req->items[i]);
        if (name && !list_has_name(used, name))
            vld_issue(v, BN_DIAG_UNDECLARED_EXTENSION, req->items[i], "%.80s is required but not listed in extensionsUsed", name);
    }
}
