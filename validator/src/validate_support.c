/* validate_support.c: extensionsRequired and extensionsUsed against what
 * burnish honours (bn_gltf_extension_support, bn_gltf_extension_note): each
 * required extension burnish cannot honour is an error (rule 46,
 * UNSUPPORTED_EXTENSION; the loader refuses the file too), each used one it
 * does not fully interpret an info line saying how it is treated (rule 47). */
#include <stdio.h>
#include <string.h>

#include "bn/bn_gltf.h"
#include "bn/bn_json.h"
#include "validate.h"

static int in_list(const bn_json *list, const char *name)
{
    for (size_t i = 0; i < bn_json_count(list); i++)
        if (bn_json_string(list->items[i]) && strcmp(list->items[i]->string, name) == 0)
            return 1;
    return 0;
}

/* The textures that use image extension `name` without a core `source`
 * fallback. A FALLBACK_ONLY extension is honoured when there are none (the
 * loader's rule, bn_gltf.h). */
static size_t textures_without_fallback(vctx *v, const char *name)
{
    size_t n = 0;
    for (size_t i = 0; i < v->n_textures; i++) {
        const bn_json *t = vld_item(v->doc, "textures", i);
        if (bn_json_get(bn_json_get(t, "extensions"), name) && !vld_is_index(bn_json_get(t, "source")))
            n++;
    }
    return n;
}

static const bn_json *string_list(vctx *v, const char *key)
{
    const bn_json *l = bn_json_get(v->doc, key);
    if (!l)
        return NULL;
    if (l->type != BN_JSON_ARRAY) {
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, l, "\"%s\" must be an array of strings", key);
        return NULL;
    }
    for (size_t i = 0; i < l->count; i++)
        if (l->items[i]->type != BN_JSON_STRING)
            vld_issue(v, BN_DIAG_TYPE_MISMATCH, l->items[i], "an extension name must be a string");
    return l;
}

void vld_check_extension_support(vctx *v)
{
    const bn_json *req = string_list(v, "extensionsRequired"), *used = string_list(v, "extensionsUsed");
    for (size_t i = 0; i < bn_json_count(req); i++) {
        const char *name = bn_json_string(req->items[i]);
        if (!name || strcmp(name, "BURNISH_metals") == 0) /* rule 6 */
            continue;
        bn_gltf_ext_support s = bn_gltf_extension_support(name);
        if (s == BN_GLTF_EXT_DECODED || (s == BN_GLTF_EXT_FALLBACK_ONLY && textures_without_fallback(v, name) == 0))
            continue;
        const char *note = bn_gltf_extension_note(name);
        vld_issue(v, BN_DIAG_UNSUPPORTED_EXTENSION, req->items[i],
                  "%.80s is required, and burnish cannot honour it (%.160s): bake and render refuse this file", name,
                  note && note[0] ? note : (s == BN_GLTF_EXT_UNKNOWN ? "unknown to burnish" : "not interpreted"));
    }
    for (size_t i = 0; i < bn_json_count(used); i++) {
        const char *name = bn_json_string(used->items[i]);
        if (!name || strcmp(name, "BURNISH_metals") == 0 || in_list(req, name))
            continue;
        bn_gltf_ext_support s = bn_gltf_extension_support(name);
        if (s == BN_GLTF_EXT_DECODED)
            continue;
        const char *note = bn_gltf_extension_note(name);
        size_t bare = s == BN_GLTF_EXT_FALLBACK_ONLY ? textures_without_fallback(v, name) : 0;
        char extra[96] = "";
        if (bare)
            snprintf(extra, sizeof extra, "; %zu texture%s no core source: the material factors are used", bare,
                     bare == 1 ? " has" : "s have");
        vld_issue(v, BN_DIAG_EXTENSION_NOT_INTERPRETED, used->items[i], "%.80s: %.160s%s; kept untouched in baked output", name,
                  note && note[0] ? note
                                  : (s == BN_GLTF_EXT_UNKNOWN ? "unknown to burnish, ignored" : "approximated by core glTF"),
                  extra);
    }
}


