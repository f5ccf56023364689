/* validate_load.c: rule 53, a Draco or meshopt payload that does not
 * decode: the asset is loaded with
 * bn_gltf_load_memory (images skipped, required extensions allowed) and a
 * decode failure becomes an issue at the JSON pointer the loader names. */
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

void vld_check_decode(vctx *v, const void *data, size_t size)
{
    const bn_json *first = first_compressed(v);
    /* Only a structurally valid file is loaded: otherwise the loader's refusal
     * repeats an issue already reported, and would be misread as a decode failure. */
    if (!first || v->rep->num[BN_SEV_ERROR] > 0)
        return;
    bn_gltf_load_options lo;
    memset(&lo, 0, sizeof lo);
    lo.allow_outside_uris = v->opt->allow_outside_uris;
    lo.skip_images = 1;
    lo.max_file_bytes = v->opt->max_file_bytes;
    lo.allow_unsupported_required = 1;
    bn_gltf_doc *doc = NULL;
    bn_error err;
    memset(&err, 0, sizeof err);
    bn_result r = bn_gltf_load_memory(data, size, v->base_dir ? v->base_dir : "", &lo, &doc, &err);
    if (r == BN_OK) {
        bn_gltf_free(doc);
        return;
    }
    char ptr[256];
    const char *p = pointer_in(err.msg, ptr, sizeof ptr);
    /* a refusal for another reason is the bake's to report (exit 2/3 there) */
    if (r == BN_ERR_OUT_OF_MEMORY || !(about_compression(err.msg) || (p && about_compression(p))))
        return;
    bn_diag d;
    memset(&d, 0, sizeof d);
    d.id = BN_DIAG_COMPRESSED_DATA_INVALID;
    if (p)
        snprintf(d.pointer, sizeof d.pointer, "%s", p);
    else
        bn_json_pointer(first, d.pointer, sizeof d.pointer);
    snprintf(d.message, sizeof d.message, "the loader cannot decode the compressed data: %s", err.msg);
    vld_sink(v, &d);
}
