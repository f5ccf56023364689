/* validate_core.c: the core glTF checks a runtime relies on (asset,
 * buffers, views, accessors, meshes, materials, nodes, animations, skins),
 * as checklists, one function per object kind. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_budget.h"
#include "bn/bn_checked.h"
#include "bn/bn_csv.h"
#include "bn/bn_exr.h"
#include "bn/bn_ext.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_json.h"
#include "bn/bn_math.h"
#include "bn/bn_probe_check.h"
#include "bn/bn_fs.h"
#include "bn/bn_uri.h"
#include "validate.h"

/* ---- core glTF ---- */

/* "MAJOR.MINOR" (digits only, as glTF's asset.version pattern); 1 when it is. */
static int parse_version(const char *s, long *major, long *minor)
{
    char *end;
    if (!s || s[0] < '0' || s[0] > '9')
        return 0;
    *major = strtol(s, &end, 10);
    if (*end != '.' || end[1] < '0' || end[1] > '9')
        return 0;
    *minor = strtol(end + 1, &end, 10);
    return *end == '\0';
}

void vld_check_asset(vctx *v)
{
    const bn_json *asset = bn_json_get(v->doc, "asset");
    const bn_json *vj = bn_json_get(asset, "version");
    const char *ver = bn_json_string(vj);
    long major = 0, minor = 0;
    int ok = parse_version(ver, &major, &minor);
    if (!ok || major != 2)
        vld_issue(v, BN_DIAG_ASSET_VERSION, vj ? vj : (asset ? asset : v->doc), "asset.version must be \"2.x\"%s%.40s%s",
                  ver ? " (is \"" : "", ver ? ver : "", ver ? "\"): a glTF 2.0 loader refuses other major versions" : "");
    const bn_json *mj = bn_json_get(asset, "minVersion");
    if (mj) {
        const char *mv = bn_json_string(mj);
        long mmaj = 0, mmin = 0;
        if (!parse_version(mv, &mmaj, &mmin))
            vld_issue(v, BN_DIAG_ASSET_VERSION, mj, "asset.minVersion must be \"MAJOR.MINOR\"");
        else if (mmaj != 2)
            vld_issue(v, BN_DIAG_ASSET_VERSION, mj, "asset.minVersion \"%.40s\" has major version %ld: not glTF 2", mv, mmaj);
        else if (ok && major == 2 && mmin > minor)
            vld_issue(v, BN_DIAG_ASSET_VERSION, mj, "asset.minVersion \"%.40s\" is greater than asset.version \"%.40s\"", mv, ver);
    }
    const char *gen = bn_json_string(bn_json_get(asset, "generator"));
    if (gen)
        snprintf(v->rep->info.generator, sizeof v->rep->info.generator, "%s", gen);
}

void vld_check_buffers(vctx *v)
{
    v->buffers = bn_calloc_array(v->n_buffers ? v->n_buffers : 1, sizeof *v->buffers);
    if (!v->buffers)
        return;
    v->buffer_count = v->n_buffers;
    for (size_t i = 0; i < v->n_buffers; i++) {
        const bn_json *b = vld_item(v->doc, "buffers", i);
        if (!b)
            continue;
        const bn_json *bl = bn_json_get(b, "byteLength");
        if (!bl) {
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, b, "\"byteLength\" is required");
            continue;
        }
        if (!vld_is_index(bl) || bl->number < 1) {
            vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bl, "byteLength must be an integer >= 1");
            continue;
        }
        vbuf *vb = &v->buffers[i];
        vb->byte_length = (size_t)bl->number;
        const bn_json *uri = bn_json_get(b, "uri");
        if (uri && uri->type != BN_JSON_STRING) {
            vld_issue(v, BN_DIAG_TYPE_MISMATCH, uri, "\"uri\" must be a string");
            continue;
        }
        if (!uri && vld_is_meshopt_fallback(b))
            continue; /* EXT_meshopt_compression's fallback buffer: its views are decoded, never read */
        if (!uri) {
            if (i == 0 && v->has_glb_bin) {
                vb->data = (uint8_t *)v->glb_bin;
                vb->size = v->glb_bin_size;
            } else {
                vld_issue(v, BN_DIAG_BUFFER_UNREADABLE, b, "buffer %zu has no uri and is not the GLB BIN chunk", i);
                continue;
            }
        } else if (vld_load_uri(v, uri->string, uri, BN_DIAG_BUFFER_UNREADABLE, &vb->data, &vb->size) == 0) {
            vb->owned = 1;
        } else {
            continue;
        }
        if (vb->size < vb->byte_length) {
            vld_issue(v, BN_DIAG_BUFFER_UNREADABLE, b, "buffer %zu holds %zu bytes, byteLength says %zu", i, vb->size,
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

void vld_check_buffer_views(vctx *v)
{
    for (size_t i = 0; i < v->n_views; i++) {
        const bn_json *bv = vld_item(v->doc, "bufferViews", i);
        if (!bv)
            continue;
        if (!bn_json_get(bv, "buffer"))
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, bv, "\"buffer\" is required");
        int b = vld_ref(v, bv, "buffer", v->n_buffers, "buffers");
        double off = vld_num_or(bv, "byteOffset", 0), len = vld_num_or(bv, "byteLength", -1);
        if (len < 1 || off < 0 || off != floor(off) || len != floor(len)) {
            vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bv, "byteOffset/byteLength must be integers (byteLength >= 1)");
            continue;
        }
        double stride = vld_num_or(bv, "byteStride", 0);
        if (bn_json_get(bv, "byteStride") && !(stride >= 4 && stride <= 252 && fmod(stride, 4) == 0))
            vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bn_json_get(bv, "byteStride"), "byteStride must be a multiple of 4 in [4, 252]");
        if (b >= 0 && v->buffers && v->buffers[b].byte_length && off + len > (double)v->buffers[b].byte_length)
            vld_issue(v, BN_DIAG_ACCESSOR_OUT_OF_BOUNDS, bv, "bytes [%.0f, %.0f) lie beyond buffer %d (%zu bytes)", off,
                  off + len, b, v->buffers[b].byte_length);
    }
}

/* Byte range of accessor data within its bufferView is checked with
 * overflow-checked size arithmetic: offset + stride * (count - 1) + elem <= length. */
void vld_check_accessors(vctx *v)
{
    for (size_t i = 0; i < v->n_accessors; i++) {
        const bn_json *a = vld_item(v->doc, "accessors", i);
        if (!a)
            continue;
        const bn_json *ctj = bn_json_get(a, "componentType"), *tj = bn_json_get(a, "type"), *cj = bn_json_get(a, "count");
        if (!ctj || !tj || !cj) {
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, a, "componentType, type and count are required");
            continue;
        }
        size_t cs = vld_is_index(ctj) ? component_size((int)ctj->number) : 0;
        if (!cs || ctj->number == 5124) {
            vld_issue(v, BN_DIAG_ENUM_VALUE, ctj, "componentType is not a glTF component type");
            continue;
        }
        int comps = type_components(bn_json_string(tj));
        if (!comps) {
            vld_issue(v, BN_DIAG_ENUM_VALUE, tj, "type is not SCALAR, VEC2..4 or MAT2..4");
            continue;
        }
        if (!bn_json_is(cj, BN_JSON_NUMBER) || cj->number < 1 || cj->number != floor(cj->number) ||
            cj->number > 9007199254740992.0) {
            vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, cj, "count must be an integer in [1, 2^53]");
            continue;
        }
        vld_budget_take(v, cj, bn_budget_accessor_bytes((uint64_t)cj->number, (unsigned)comps),
                        bn_json_get(a, "bufferView") ? "accessor data read as floats"
                                                     : "accessor data without a bufferView, read as floats");
        int bvi = vld_ref(v, a, "bufferView", v->n_views, "bufferViews");
        if (bvi < 0)
            continue;
        const bn_json *bv = vld_item(v->doc, "bufferViews", (size_t)bvi);
        double bo = vld_num_or(a, "byteOffset", 0);
        if (bo < 0 || bo != floor(bo) || bo > 4294967295.0) {
            vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bn_json_get(a, "byteOffset"), "byteOffset must be an integer >= 0");
            continue;
        }
        size_t elem = cs * (size_t)comps;
        size_t stride;
        if (vld_size_member(bv, "byteStride", 0, &stride) != 0)
            continue; /* reported by check_buffer_views */
        if (stride == 0)
            stride = elem;
        size_t count = (size_t)cj->number, end = 0;
        double vlen = vld_num_or(bv, "byteLength", 0);
        int overflow = !bn_size_mul_add(stride, count - 1, elem, &end) || !bn_size_add(end, (size_t)bo, &end);
        if (overflow)
            vld_issue(v, BN_DIAG_ACCESSOR_OUT_OF_BOUNDS, a, "accessor %zu: its byte range overflows", i);
        else if ((double)end > vlen)
            vld_issue(v, BN_DIAG_ACCESSOR_OUT_OF_BOUNDS, a, "accessor %zu needs %zu bytes of bufferView %d, which has %.0f", i,
                  end, bvi, vlen);
    }
}

/* Pointer to accessor data as VEC3 FLOAT; NULL (and an issue) when it is not
 * readable as such. */
const uint8_t *vld_vec3f_data(vctx *v, int acc, const bn_json *at, size_t *count, size_t *stride)
{
    const bn_json *a = vld_item(v->doc, "accessors", (size_t)acc);
    if (!a)
        return NULL;
    if (vld_num_or(a, "componentType", 0) != 5126 || !bn_json_string(bn_json_get(a, "type")) ||
        strcmp(bn_json_string(bn_json_get(a, "type")), "VEC3") != 0) {
        vld_issue(v, BN_DIAG_ACCESSOR_TYPE, at, "accessor %d must be VEC3 FLOAT", acc);
        return NULL;
    }
    if (bn_json_get(a, "sparse")) {
        vld_issue(v, BN_DIAG_ACCESSOR_TYPE, at, "accessor %d must not be sparse", acc);
        return NULL;
    }
    int bvi = vld_index_member(a, "bufferView");
    const bn_json *bv = bvi >= 0 ? vld_item(v->doc, "bufferViews", (size_t)bvi) : NULL;
    if (!bv)
        return NULL;
    int b = vld_index_member(bv, "buffer");
    if (b < 0 || (size_t)b >= v->buffer_count || !v->buffers[b].ok)
        return NULL;
    size_t n, st, off_v, off_a, off, end;
    if (vld_size_member(a, "count", 0, &n) || vld_size_member(bv, "byteStride", 12, &st) ||
        vld_size_member(bv, "byteOffset", 0, &off_v) || vld_size_member(a, "byteOffset", 0, &off_a))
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

void vld_check_meshes(vctx *v)
{
    for (size_t i = 0; i < v->n_meshes; i++) {
        const bn_json *m = vld_item(v->doc, "meshes", i);
        const bn_json *prims = bn_json_get(m, "primitives");
        if (!m)
            continue;
        if (!bn_json_is(prims, BN_JSON_ARRAY) || prims->count == 0) {
            vld_issue(v, prims ? BN_DIAG_TYPE_MISMATCH : BN_DIAG_REQUIRED_MISSING, prims ? prims : m,
                  "\"primitives\" must be a non-empty array");
            continue;
        }
        for (size_t p = 0; p < prims->count; p++) {
            const bn_json *pr = prims->items[p];
            const bn_json *attrs = bn_json_get(pr, "attributes");
            for (size_t k = 0; k < bn_json_count(attrs); k++)
                vld_ref_item(v, attrs->items[k], v->n_accessors, "accessors");
            vld_ref(v, pr, "indices", v->n_accessors, "accessors");
            vld_ref(v, pr, "material", v->n_materials, "materials");
            const bn_json *targets = bn_json_get(pr, "targets");
            for (size_t t = 0; t < bn_json_count(targets); t++)
                for (size_t k = 0; k < bn_json_count(targets->items[t]); k++)
                    vld_ref_item(v, targets->items[t]->items[k], v->n_accessors, "accessors");
        }
    }
}

static void check_texture_ref(vctx *v, const bn_json *ti)
{
    if (ti)
        vld_ref(v, ti, "index", v->n_textures, "textures");
}

void vld_check_materials_core(vctx *v)
{
    for (size_t i = 0; i < v->n_materials; i++) {
        const bn_json *m = vld_item(v->doc, "materials", i);
        const bn_json *pbr = bn_json_get(m, "pbrMetallicRoughness");
        check_texture_ref(v, bn_json_get(pbr, "baseColorTexture"));
        check_texture_ref(v, bn_json_get(pbr, "metallicRoughnessTexture"));
        check_texture_ref(v, bn_json_get(m, "normalTexture"));
        check_texture_ref(v, bn_json_get(m, "occlusionTexture"));
        check_texture_ref(v, bn_json_get(m, "emissiveTexture"));
    }
    for (size_t i = 0; i < v->n_textures; i++) {
        const bn_json *t = vld_item(v->doc, "textures", i);
        vld_ref(v, t, "source", v->n_images, "images");
        vld_ref(v, t, "sampler", v->n_samplers, "samplers");
    }
    for (size_t i = 0; i < v->n_images; i++) {
        const bn_json *im = vld_item(v->doc, "images", i);
        vld_ref(v, im, "bufferView", v->n_views, "bufferViews");
        const char *uri = bn_json_string(bn_json_get(im, "uri"));
        if (uri && !bn_uri_is_data(uri)) {
            char path[4096];
            bn_error err;
            bn_result rr = bn_uri_resolve(v->base_dir ? v->base_dir : ".", uri, v->opt->allow_outside_uris, path,
                                          sizeof path, &err);
            if (rr == BN_ERR_INVALID) {
                vld_issue(v, BN_DIAG_URI_ESCAPES, bn_json_get(im, "uri"), "%s", err.msg);
            } else if (rr == BN_OK && v->base_dir) {
                /* the loaders open it as bn_fs.h says (a missing image is
                 * their warning): a FIFO, a device, a directory or a file
                 * outside the folder is refused here too */
                bn_input_file f;
                bn_result fr = bn_input_open(path, v->base_dir, v->opt->allow_outside_uris, 0, &f, &err);
                if (fr == BN_OK)
                    bn_input_close(&f);
                else if (fr == BN_ERR_INVALID)
                    vld_issue(v, strstr(err.msg, "outside the asset's folder") ? BN_DIAG_URI_ESCAPES : BN_DIAG_IO_ERROR,
                              bn_json_get(im, "uri"), "%s", err.msg);
            }
        }
    }
}

void vld_check_nodes_core(vctx *v, int *parent)
{
    for (size_t i = 0; i < v->n_nodes; i++)
        parent[i] = -1;
    for (size_t i = 0; i < v->n_nodes; i++) {
        const bn_json *n = vld_item(v->doc, "nodes", i);
        if (!n)
            continue;
        vld_ref(v, n, "mesh", v->n_meshes, "meshes");
        vld_ref(v, n, "camera", v->n_cameras, "cameras");
        vld_ref(v, n, "skin", v->n_skins, "skins");
        const bn_json *lp = bn_json_get(bn_json_get(n, "extensions"), "KHR_lights_punctual");
        if (lp)
            vld_ref(v, lp, "light", v->n_lights, "KHR_lights_punctual.lights");
        const bn_json *ch = bn_json_get(n, "children");
        for (size_t k = 0; k < bn_json_count(ch); k++) {
            int c = vld_ref_item(v, ch->items[k], v->n_nodes, "nodes");
            if (c < 0)
                continue;
            if ((size_t)c == i)
                vld_issue(v, BN_DIAG_NODE_HIERARCHY, ch->items[k], "node %zu is its own child", i);
            else if (parent[c] >= 0)
                vld_issue(v, BN_DIAG_NODE_HIERARCHY, ch->items[k], "node %d has two parents (%d and %zu)", c, parent[c], i);
            else
                parent[c] = (int)i;
        }
    }
    /* cycles: with one parent each, walk up from every node marking the path
     * until a root or a node already known to be fine; coming back to the
     * path is a cycle. Every node is walked once (linear time). */
    unsigned char *state = calloc(v->n_nodes ? v->n_nodes : 1, 1); /* 0 unseen, 1 on the path, 2 fine */
    if (state) {
        for (size_t i = 0; i < v->n_nodes; i++) {
            int p = (int)i;
            while (p >= 0 && state[p] == 0) {
                state[p] = 1;
                p = parent[p];
            }
            int cyc = p >= 0 && state[p] == 1;
            for (int q = (int)i; q >= 0 && state[q] == 1; q = parent[q])
                state[q] = 2;
            if (cyc) {
                vld_issue(v, BN_DIAG_NODE_HIERARCHY, vld_item(v->doc, "nodes", (size_t)p), "node %d is part of a cycle",
                          p);
                break;
            }
        }
        free(state);
    }
    for (size_t s = 0; s < v->n_scenes; s++) {
        const bn_json *nodes = bn_json_get(vld_item(v->doc, "scenes", s), "nodes");
        for (size_t k = 0; k < bn_json_count(nodes); k++)
            vld_ref_item(v, nodes->items[k], v->n_nodes, "nodes");
    }
    vld_ref(v, v->doc, "scene", v->n_scenes, "scenes");
}

void vld_check_animations_skins(vctx *v)
{
    for (size_t i = 0; i < v->n_animations; i++) {
        const bn_json *a = vld_item(v->doc, "animations", i);
        const bn_json *samplers = bn_json_get(a, "samplers"), *channels = bn_json_get(a, "channels");
        for (size_t k = 0; k < bn_json_count(samplers); k++) {
            vld_ref(v, samplers->items[k], "input", v->n_accessors, "accessors");
            vld_ref(v, samplers->items[k], "output", v->n_accessors, "accessors");
        }
        for (size_t k = 0; k < bn_json_count(channels); k++) {
            vld_ref(v, channels->items[k], "sampler", bn_json_count(samplers), "the animation's samplers");
            vld_ref(v, bn_json_get(channels->items[k], "target"), "node", v->n_nodes, "nodes");
        }
    }
    for (size_t i = 0; i < v->n_skins; i++) {
        const bn_json *s = vld_item(v->doc, "skins", i);
        vld_ref(v, s, "inverseBindMatrices", v->n_accessors, "accessors");
        vld_ref(v, s, "skeleton", v->n_nodes, "nodes");
        const bn_json *j = bn_json_get(s, "joints");
        for (size_t k = 0; k < bn_json_count(j); k++)
            vld_ref_item(v, j->items[k], v->n_nodes, "nodes");
    }
}


void vld_budget_take(vctx *v, const bn_json *at, uint64_t bytes, const char *what)
{
    const uint64_t limit = bn_budget_limit(v->opt->max_memory);
    if (bn_budget_add(&v->declared, bytes, limit) || v->over_budget)
        return;
    v->over_budget = 1;
    char msg[768];
    bn_budget_message(msg, sizeof msg, v->name ? v->name : "asset", what, bytes, v->declared, limit);
    vld_issue(v, BN_DIAG_MEMORY_BUDGET, at, "%s", msg);
}

/* The accessor bytes an accessor index declares (0 when it is not a valid one). */
static uint64_t accessor_bytes(vctx *v, const bn_json *ij)
{
    if (!vld_is_index(ij) || (size_t)ij->number >= v->n_accessors)
        return 0;
    const bn_json *a = vld_item(v->doc, "accessors", (size_t)ij->number);
    const bn_json *cj = bn_json_get(a, "count");
    int comps = type_components(bn_json_string(bn_json_get(a, "type")));
    if (!bn_json_is(cj, BN_JSON_NUMBER) || !(cj->number >= 1) || !comps)
        return 0;
    return bn_budget_accessor_bytes(cj->number > 9007199254740992.0 ? UINT64_MAX / 64 : (uint64_t)cj->number,
                                    (unsigned)comps);
}

/* The world-space copies the loaders make (gltf_load_check.cpp,
 * check_placed_meshes): every node with a mesh declares the mesh's accessor
 * bytes again, times its EXT_mesh_gpu_instancing count. */
void vld_check_placed_meshes(vctx *v)
{
    uint64_t *mesh_bytes = calloc(v->n_meshes ? v->n_meshes : 1, sizeof *mesh_bytes);
    if (!mesh_bytes)
        return;
    for (size_t mi = 0; mi < v->n_meshes; mi++) {
        const bn_json *prims = bn_json_get(vld_item(v->doc, "meshes", mi), "primitives");
        uint64_t b = 0;
        for (size_t p = 0; p < bn_json_count(prims); p++) {
            const bn_json *pr = prims->items[p];
            bn_budget_add(&b, accessor_bytes(v, bn_json_get(pr, "indices")), UINT64_MAX);
            const bn_json *attrs = bn_json_get(pr, "attributes");
            for (size_t k = 0; k < bn_json_count(attrs); k++)
                bn_budget_add(&b, accessor_bytes(v, attrs->items[k]), UINT64_MAX);
            const bn_json *targets = bn_json_get(pr, "targets");
            for (size_t t = 0; t < bn_json_count(targets); t++)
                for (size_t k = 0; k < bn_json_count(targets->items[t]); k++)
                    bn_budget_add(&b, accessor_bytes(v, targets->items[t]->items[k]), UINT64_MAX);
        }
        mesh_bytes[mi] = b;
    }
    for (size_t i = 0; i < v->n_nodes && !v->over_budget; i++) {
        const bn_json *n = vld_item(v->doc, "nodes", i);
        const bn_json *mj = bn_json_get(n, "mesh");
        if (!vld_is_index(mj) || (size_t)mj->number >= v->n_meshes)
            continue;
        uint64_t b = mesh_bytes[(size_t)mj->number], copies = 1;
        const bn_json *inst = bn_json_get(bn_json_get(bn_json_get(n, "extensions"), "EXT_mesh_gpu_instancing"),
                                          "attributes");
        if (bn_json_count(inst) > 0) {
            const bn_json *ij = inst->items[0];
            if (vld_is_index(ij) && (size_t)ij->number < v->n_accessors) {
                const bn_json *cj = bn_json_get(vld_item(v->doc, "accessors", (size_t)ij->number), "count");
                if (bn_json_is(cj, BN_JSON_NUMBER) && cj->number >= 1 && cj->number <= 9007199254740992.0)
                    copies = (uint64_t)cj->number;
            }
        }
        if (__builtin_mul_overflow(b, copies, &b))
            b = UINT64_MAX;
        vld_budget_take(v, mj, b, copies > 1 ? "the world-space copies of its mesh, one per instance"
                                             : "the world-space copy of its mesh");
    }
    free(mesh_bytes);
}
