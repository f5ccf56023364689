/* validate_stripped.c: rule 54, EXTENSION_STRIPPED. A tool that does not
 * know BURNISH_metals (gltf-transform copy/optimize without the extension
 * registered) drops it from extensionsUsed and drops the root, material and
 * node objects, but keeps the accessors it does not prune. What is left: the
 * baker's VPL accessors (named "BURNISH_metals VPL position/normal/flux" by
 * baker/src/bake_write.c), referenced by nothing, a generator naming burnish,
 * and materials whose core fallback is the baker's metal fallback
 * (metallicFactor 1, spec "Fallback rules"). A file showing these with no
 * BURNISH_metals anywhere gets a warning naming what was probably lost
 * (the evidence and its order: docs/conventions.md §4). */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "bn/bn_json.h"
#include "validate.h"

static void mark(vctx *v, unsigned char *used, const bn_json *j)
{
    if (vld_is_index(j) && (size_t)j->number < v->n_accessors)
        used[(size_t)j->number] = 1;
}

/* Every accessor some core or extension object refers to. */
static void mark_used(vctx *v, unsigned char *used)
{
    for (size_t i = 0; i < v->n_meshes; i++) {
        const bn_json *prims = bn_json_get(vld_item(v->doc, "meshes", i), "primitives");
        for (size_t p = 0; p < bn_json_count(prims); p++) {
            const bn_json *pr = prims->items[p], *attrs = bn_json_get(pr, "attributes"), *t = bn_json_get(pr, "targets");
            for (size_t k = 0; k < bn_json_count(attrs); k++)
                mark(v, used, attrs->items[k]);
            mark(v, used, bn_json_get(pr, "indices"));
            for (size_t k = 0; k < bn_json_count(t); k++)
                for (size_t a = 0; a < bn_json_count(t->items[k]); a++)
                    mark(v, used, t->items[k]->items[a]);
        }
    }
    for (size_t i = 0; i < v->n_skins; i++)
        mark(v, used, bn_json_get(vld_item(v->doc, "skins", i), "inverseBindMatrices"));
    for (size_t i = 0; i < v->n_animations; i++) {
        const bn_json *s = bn_json_get(vld_item(v->doc, "animations", i), "samplers");
        for (size_t k = 0; k < bn_json_count(s); k++) {
            mark(v, used, bn_json_get(s->items[k], "input"));
            mark(v, used, bn_json_get(s->items[k], "output"));
        }
    }
    for (size_t i = 0; i < v->n_nodes; i++) {
        const bn_json *inst = bn_json_get(bn_json_get(vld_item(v->doc, "nodes", i), "extensions"), "EXT_mesh_gpu_instancing");
        const bn_json *attrs = bn_json_get(inst, "attributes");
        for (size_t k = 0; k < bn_json_count(attrs); k++)
            mark(v, used, attrs->items[k]);
    }
}

static int names_burnish(const char *s)
{
    static const char word[] = "burnish";
    for (; s && *s; s++) {
        size_t k = 0;
        while (word[k] && s[k] && tolower((unsigned char)s[k]) == word[k])
            k++;
        if (!word[k])
            return 1;
    }
    return 0;
}

static int is_vec3_float(const bn_json *a)
{
    const char *t = bn_json_string(bn_json_get(a, "type"));
    return t && strcmp(t, "VEC3") == 0 && vld_num_or(a, "componentType", 0) == 5126;
}

/* A material renders as core metal: metallicFactor (default 1) is 1. */
static int core_metal(const bn_json *m)
{
    return vld_num_or(bn_json_get(m, "pbrMetallicRoughness"), "metallicFactor", 1.0) == 1.0;
}

void vld_check_stripped(vctx *v)
{
    if (v->rep->info.extension_used || vld_ext_of(v->doc))
        return;
    unsigned char *used = bn_calloc_array(v->n_accessors ? v->n_accessors : 1, 1);
    if (!used)
        return;
    mark_used(v, used);
    long named = -1, shaped = -1;
    size_t named_count = 0;
    for (size_t i = 0; i < v->n_accessors; i++) {
        const bn_json *a = vld_item(v->doc, "accessors", i);
        const char *name = bn_json_string(bn_json_get(a, "name"));
        if (!used[i] && name && strncmp(name, "BURNISH_metals", 14) == 0) {
            if (named < 0)
                named = (long)i;
            named_count++;
        }
        /* three unreferenced VEC3 FLOAT accessors of one count in a row: the VPL layout */
        if (shaped < 0 && i + 2 < v->n_accessors && !used[i] && !used[i + 1] && !used[i + 2]) {
            const bn_json *b = vld_item(v->doc, "accessors", i + 1), *c = vld_item(v->doc, "accessors", i + 2);
            double n = vld_num_or(a, "count", -1);
            if (is_vec3_float(a) && is_vec3_float(b) && is_vec3_float(c) && n >= 1 && vld_num_or(b, "count", -2) == n &&
                vld_num_or(c, "count", -3) == n)
                shaped = (long)i;
        }
    }
    free(used);
    const bn_json *gen = bn_json_get(bn_json_get(v->doc, "asset"), "generator");
    int by_generator = names_burnish(bn_json_string(gen));
    size_t metals = 0;
    for (size_t i = 0; i < v->n_materials; i++) {
        const bn_json *m = vld_item(v->doc, "materials", i);
        metals += m && core_metal(m);
    }
    if (named < 0 && !by_generator && !(shaped >= 0 && metals > 0))
        return;
    char why[256];
    const bn_json *at;
    if (named >= 0) {
        snprintf(why, sizeof why, "%zu unreferenced accessor%s named like the baker's VPLs, from %ld",
                 named_count, named_count == 1 ? "" : "s", named);
        at = vld_item(v->doc, "accessors", (size_t)named);
    } else if (by_generator) {
        snprintf(why, sizeof why, "asset.generator names burnish");
        at = gen;
    } else {
        snprintf(why, sizeof why, "unreferenced accessors %ld-%ld laid out like the baker's VPLs", shaped, shaped + 2);
        at = vld_item(v->doc, "accessors", (size_t)shaped);
    }
    vld_issue(v, BN_DIAG_EXTENSION_STRIPPED, at,
              "BURNISH_metals was probably stripped by a tool that does not know it (%s): probes, virtual lights and "
              "metal Fresnel lost; re-bake, or transform with the extension registered",
              why);
    for (size_t i = 0; i < v->n_materials; i++) {
        const bn_json *m = vld_item(v->doc, "materials", i);
        if (m && core_metal(m))
            vld_issue(v, BN_DIAG_EXTENSION_STRIPPED, m,
                      "material %zu (metallicFactor 1) has no BURNISH_metals block: its ior, extinction and Fresnel model were "
                      "probably lost; it renders as a core metal of its baseColorFactor",
                      i);
    }
}
