/* validate_load.c: rules 53, 56 and 57: a file without errors so far is
 * loaded as bake and render load it (bn_gltf_load_memory, images skipped,
 * required extensions allowed: rule 46 reports those), so that a file the
 * loaders refuse is never valid (docs/conventions.md §4): a Draco or meshopt
 * payload that does not decode (53), any other refusal of the loader or of
 * the extension model (56), a world-space coordinate out of range (57), each
 * at the JSON pointer the loader names. */
#include <stdio.h>
#include <string.h>

#include "bn/bn_gltf.h"
#include "bn/bn_json.h"
#include "validate.h"

/* The first JSON pointer in a loader message (" /meshes/0/..."), or NULL. */
static const char *pointer_in(const char *msg, char *buf, size_t cap)
{
    for (const char *p = msg; p && *p; p++) {
        if (*p == '/' && (p == msg || p[-1] == ' ' || p[-1] == '(' || p[-1] == '"') && p[1] >= 'a' && p[1] <= 'z') {
            size_t n = 0;
            while (p[n] && p[n] != ' ' && p[n] != ':' && p[n] != ',' && p[n] != ')' && p[n] != '"' && n + 1 < cap)
                n++;
            memcpy(buf, p, n);
            buf[n] = '\0';
            return buf;
        }
    }
    return NULL;
}

/* The first compressed object: a Draco primitive or a meshopt bufferView. */
static const bn_json *first_compressed(vctx *v)
{
    for (size_t i = 0; i < v->n_meshes; i++) {
        const bn_json *prims = bn_json_get(vld_item(v->doc, "meshes", i), "primitives");
        for (size_t p = 0; p < bn_json_count(prims); p++) {
            const bn_json *d = bn_json_get(bn_json_get(prims->items[p], "extensions"), "KHR_draco_mesh_compression");
            if (d)
                return d;
        }
    }
    for (size_t i = 0; i < v->n_views; i++) {
        const bn_json *e = bn_json_get(vld_item(v->doc, "bufferViews", i), "extensions");
        const bn_json *m = bn_json_get(e, "EXT_meshopt_compression");
        if (!m)
            m = bn_json_get(e, "KHR_meshopt_compression");
        if (m)
            return m;
    }
    return NULL;
}

/* Whether a loader message is about compressed data (Draco or meshopt). */
static int about_compression(const char *msg)
{
    static const char *const words[] = {"draco", "meshopt"};
    for (const char *p = msg; p && *p; p++)
        for (int w = 0; w < 2; w++) {
            size_t k = 0;
            while (words[w][k] && p[k] && (p[k] | 0x20) == words[w][k])
                k++;
            if (!words[w][k])
                return 1;
        }
    return 0;
}

static void load_issue(vctx *v, bn_diag_id id, const char *pointer, const char *lead, const char *msg)
{
    bn_diag d;
    memset(&d, 0, sizeof d);
    d.id = id;
    snprintf(d.pointer, sizeof d.pointer, "%s", pointer ? pointer : "");
    snprintf(d.message, sizeof d.message, "%s%s", lead, msg);
    vld_sink(v, &d);
}

/* The loader's message without the leading "<file>: " (the report names the file). */
static const char *without_name(const char *msg, const char *name)
{
    size_t n = name ? strlen(name) : 0;
    if (n && strncmp(msg, name, n) == 0 && msg[n] == ':' && msg[n + 1] == ' ')
        return msg + n + 2;
    return msg;
}

void vld_check_load(vctx *v, const void *data, size_t size)
{
    /* Only a file without errors so far is loaded: otherwise the loader's
     * refusal repeats an issue already reported (the verdict is already
     * "invalid"), and would be misread as a decode failure. */
    if (v->rep->num[BN_SEV_ERROR] > 0)
        return;
    bn_gltf_load_options lo;
    memset(&lo, 0, sizeof lo);
    lo.allow_outside_uris = v->opt->allow_outside_uris;
    lo.skip_images = 1;
    lo.max_file_bytes = v->opt->max_file_bytes;
    lo.max_memory = v->opt->max_memory; /* the budget the caller raised (--max-memory) */
    lo.allow_unsupported_required = 1; /* UNSUPPORTED_EXTENSION reports it */
    lo.skip_bounds_check = 1;          /* COORDINATE_RANGE reports it, below */
    bn_gltf_doc *doc = NULL;
    bn_error err;
    memset(&err, 0, sizeof err);
    bn_result r = bn_gltf_load_memory(data, size, v->base_dir ? v->base_dir : "", &lo, &doc, &err);
    char ptr[256];
    if (r != BN_OK) {
        const char *p = pointer_in(err.msg, ptr, sizeof ptr);
        const char *m = without_name(err.msg, "<memory>");
        if (r != BN_ERR_OUT_OF_MEMORY && (about_compression(err.msg) || (p && about_compression(p)))) {
            const bn_json *first = first_compressed(v);
            if (!p && first)
                bn_json_pointer(first, ptr, sizeof ptr);
            load_issue(v, BN_DIAG_COMPRESSED_DATA_INVALID, p || first ? ptr : "",
                       "the loader cannot decode the compressed data: ", m);
        } else {
            load_issue(v, BN_DIAG_LOAD_REFUSED, p, "bake and render refuse the asset: ", m);
        }
        bn_gltf_free(doc);
        return;
    }
    /* the extension model as the baker, the reference and the runtime read it */
    bn_ext_doc *ext = NULL;
    if (bn_ext_read(bn_gltf_get_view(doc), NULL, &ext, &err) != BN_OK) {
        const char *p = pointer_in(err.msg, ptr, sizeof ptr);
        load_issue(v, BN_DIAG_LOAD_REFUSED, p, "bake and render refuse the extension: ", without_name(err.msg, "<memory>"));
    }
    bn_ext_doc_free(ext);
    if (bn_gltf_check_bounds(doc, &err) != BN_OK) {
        const char *p = pointer_in(err.msg, ptr, sizeof ptr);
        load_issue(v, BN_DIAG_COORDINATE_RANGE, p, "", without_name(err.msg, "<memory>"));
    }
    bn_gltf_free(doc);
}
