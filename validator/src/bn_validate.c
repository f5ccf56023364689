/* bn_validate.c: the BURNISH_metals validator's entry points: the file or
 * GLB read, the diagnostics collected into the report, the JSON and file
 * helpers every rule uses, the report as JSON. The rules are checklists, one
 * function per object kind: core glTF in validate_core.c, the extension in
 * validate_ext.c. Rule numbers and ids: bn_diag.h; their text:
 * spec/BURNISH_metals/README.md.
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
#include "bn/bn_ext.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_json.h"
#include "bn/bn_math.h"
#include "bn/bn_probe_check.h"
#include "bn/bn_fs.h"
#include "bn/bn_uri.h"
#include "validate.h"

/* ---- collection ---- */



static void add_issue(bn_validate_report *r, const bn_validate_options *opt, const bn_diag *d)
{
    if (opt->core_only && (strstr(d->pointer, "/extensions/BURNISH_metals") || d->id == BN_DIAG_UNDECLARED_EXTENSION ||
                           d->id == BN_DIAG_EXTENSION_REQUIRED || d->id == BN_DIAG_UNSUPPORTED_VERSION))
        return;
    r->total++;
    r->num[bn_diag_severity(d->id)]++;
    if (opt->errors_only && bn_diag_severity(d->id) != BN_SEV_ERROR)
        return;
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

void vld_sink(void *user, const bn_diag *d)
{
    vctx *v = user;
    add_issue(v->rep, v->opt, d);
}

__attribute__((format(printf, 4, 5))) void vld_issue(vctx *v, bn_diag_id id, const bn_json *at, const char *fmt, ...)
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

int vld_is_index(const bn_json *j)
{
    return j && j->type == BN_JSON_NUMBER && !j->non_finite && j->number >= 0 && j->number == floor(j->number) &&
           j->number < 2147483648.0;
}

/* An optional index member: TYPE_MISMATCH / INDEX_OUT_OF_RANGE; returns the
 * index or -1. */
int vld_ref(vctx *v, const bn_json *obj, const char *key, size_t count, const char *array)
{
    const bn_json *j = bn_json_get(obj, key);
    if (!j)
        return -1;
    if (!vld_is_index(j)) {
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, j, "\"%s\" must be an index (an integer >= 0)", key);
        return -1;
    }
    if ((size_t)j->number >= count) {
        vld_issue(v, BN_DIAG_INDEX_OUT_OF_RANGE, j, "\"%s\" = %.0f, but %s has %zu entries", key, j->number, array, count);
        return -1;
    }
    return (int)j->number;
}

int vld_ref_item(vctx *v, const bn_json *j, size_t count, const char *array)
{
    if (!vld_is_index(j)) {
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, j, "must be an index (an integer >= 0)");
        return -1;
    }
    if ((size_t)j->number >= count) {
        vld_issue(v, BN_DIAG_INDEX_OUT_OF_RANGE, j, "%.0f, but %s has %zu entries", j->number, array, count);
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
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, a, "\"%s\" must be an array", key);
        return 0;
    }
    for (size_t i = 0; i < a->count; i++)
        if (a->items[i]->type != BN_JSON_OBJECT)
            vld_issue(v, BN_DIAG_TYPE_MISMATCH, a->items[i], "must be an object");
    return a->count;
}

const bn_json *vld_item(const bn_json *doc, const char *key, size_t i)
{
    const bn_json *e = bn_json_at(bn_json_get(doc, key), i);
    return (e && e->type == BN_JSON_OBJECT) ? e : NULL;
}

double vld_num_or(const bn_json *obj, const char *key, double def)
{
    const bn_json *j = bn_json_get(obj, key);
    return (j && j->type == BN_JSON_NUMBER && !j->non_finite) ? j->number : def;
}

/* An optional non-negative integer member (below 2^53) as a size; def when
 * absent; -1 when present but not such an integer. Never converts a value
 * that does not fit (untrusted input). */
int vld_size_member(const bn_json *obj, const char *key, size_t def, size_t *out)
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

int vld_index_member(const bn_json *obj, const char *key)
{
    const bn_json *j = bn_json_get(obj, key);
    return vld_is_index(j) ? (int)j->number : -1;
}

const bn_json *vld_ext_of(const bn_json *obj)
{
    return bn_json_get(bn_json_get(obj, "extensions"), BN_EXT_NAME);
}

/* ---- files ---- */

static size_t max_bytes(const vctx *v) { return v->opt->max_file_bytes ? v->opt->max_file_bytes : ((size_t)1 << 30); }

/* Load the bytes behind a URI (file or data:). 0 on success; on failure an
 * issue of id `fail_id` (or URI_ESCAPES) is reported at `at`. */
int vld_load_uri(vctx *v, const char *uri, const bn_json *at, bn_diag_id fail_id, uint8_t **data, size_t *size)
{
    bn_error err = {0};
    if (bn_uri_is_data(uri)) {
        if (bn_data_uri_decode(uri, max_bytes(v), NULL, 0, data, size, &err) != BN_OK) {
            vld_issue(v, fail_id, at, "%s", err.msg);
            return -1;
        }
        return 0;
    }
    if (!v->base_dir) {
        vld_issue(v, fail_id, at, "external URI \"%.120s\" cannot be read from memory", uri);
        return -1;
    }
    char path[4096];
    bn_result r = bn_uri_resolve(v->base_dir, uri, v->opt->allow_outside_uris, path, sizeof path, &err);
    if (r != BN_OK) {
        vld_issue(v, r == BN_ERR_INVALID ? BN_DIAG_URI_ESCAPES : fail_id, at, "%s", err.msg);
        return -1;
    }
    /* a regular file inside the asset's folder (symlinks resolved), bn_fs.h */
    r = bn_input_slurp(path, v->base_dir, v->opt->allow_outside_uris, max_bytes(v), data, size, NULL, &err);
    if (r != BN_OK) {
        vld_issue(v, r == BN_ERR_INVALID && strstr(err.msg, "outside the asset's folder") ? BN_DIAG_URI_ESCAPES : fail_id,
                  at, "%s", err.msg);
        return -1;
    }
    return 0;
}

/* ---- entry points ---- */

static uint32_t rd32(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }

/* Rule 14: every member whose name an earlier member of its object has, in
 * the whole document (bn_json flags them; the nesting is bounded by
 * BN_JSON_MAX_DEPTH, so the recursion is too). */
static void check_duplicates(vctx *v, const bn_json *j)
{
    for (size_t i = 0; i < j->count; i++) {
        const bn_json *c = j->items[i];
        if (c->duplicate)
            vld_issue(v, BN_DIAG_DUPLICATE_KEY, c, "member \"%s\" appears more than once (every command refuses it)",
                      j->keys[i]);
        if (c->type == BN_JSON_OBJECT || c->type == BN_JSON_ARRAY)
            check_duplicates(v, c);
    }
}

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
            /* later chunks: well-formed, 4-byte aligned, and neither a second
             * JSON nor a second BIN (glTF 2.0 "Binary glTF Layout"; unknown
             * types are ignored, as the spec asks) */
            size_t at = 20 + clen + 8 + (size_t)l2;
            while (at < size) {
                const size_t left = size - at;
                const uint32_t ln = left >= 8 ? rd32(data + at) : 0, ty = left >= 8 ? rd32(data + at + 4) : 0;
                if (left < 8 || (size_t)ln > left - 8 || ln % 4 != 0 || at % 4 != 0) {
                    issue_ptr(v, BN_DIAG_GLB_CONTAINER, "", "GLB: the chunk at byte %zu is malformed or overruns the file",
                              at);
                    v->rep->unreadable = 1;
                    return;
                }
                if (ty == 0x4E4F534Au || ty == 0x004E4942u) {
                    issue_ptr(v, BN_DIAG_GLB_CONTAINER, "", "GLB: a second %s chunk at byte %zu",
                              ty == 0x004E4942u ? "BIN" : "JSON", at);
                    v->rep->unreadable = 1;
                    return;
                }
                at += 8 + (size_t)ln;
            }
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
    check_duplicates(v, doc);
    vld_check_asset(v);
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
    vld_check_arrays(v);
    vld_check_buffers(v);
    vld_check_buffer_views(v);
    vld_check_accessors(v);
    vld_check_meshes(v);
    vld_check_materials_core(v);
    int *parent = bn_calloc_array(v->n_nodes ? v->n_nodes : 1, sizeof(int));
    if (parent) {
        vld_check_nodes_core(v, parent);
        free(parent);
    }
    vld_check_placed_meshes(v);
    vld_check_animations_skins(v);
    vld_check_material_values(v);
    vld_check_mesh_values(v);
    vld_check_node_values(v);
    vld_check_lights(v);
    vld_check_accessor_values(v);
    vld_check_samplers_modes(v);
    vld_check_compression(v);
    vld_check_instancing(v);
    vld_check_texture_sources(v);
    vld_check_undeclared(v);
    vld_check_extension_support(v);
    vld_check_extension(v);
    vld_check_stripped(v);
    vld_check_load(v, data, size);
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
    static const bn_validate_options defaults = {0};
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
    static const bn_validate_options defaults = {0};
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

bn_result bn_validate_gate(const char *path, const bn_validate_options *opt, bn_error *err)
{
    bn_validate_options o = opt ? *opt : (bn_validate_options){0};
    o.max_issues = 1; /* the first error is kept; the rest are only counted */
    o.errors_only = 1;
    bn_validate_report rep;
    bn_result r = bn_validate_file(path, &o, &rep);
    if (r != BN_OK) {
        bn_validate_report_free(&rep);
        return bn_error_set(err, r, "%s: out of memory while validating", path);
    }
    const bn_diag *first = NULL;
    for (size_t i = 0; i < rep.count && !first; i++)
        if (bn_diag_severity(rep.issues[i].id) == BN_SEV_ERROR)
            first = &rep.issues[i];
    if (!rep.num[BN_SEV_ERROR]) {
        bn_validate_report_free(&rep);
        return BN_OK;
    }
    bn_result code = rep.unreadable ? BN_ERR_PARSE : BN_ERR_INVALID;
    if (first)
        bn_error_set(err, code, "%s: %s (%s%s%s; `burnish validate %s` lists every issue)", path, first->message,
                     first->pointer, first->pointer[0] ? ", " : "", bn_diag_code(first->id), path);
    else
        bn_error_set(err, code, "%s: %zu errors (`burnish validate %s` lists them)", path, rep.num[BN_SEV_ERROR], path);
    bn_validate_report_free(&rep);
    return code;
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
