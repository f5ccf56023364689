/* validate_arrays.c: the glTF 2.0 schema's array and object sizes that the
 * other checklists do not state (rule 11, ARRAY_LENGTH; docs/conventions.md
 * §4): a top-level array, when present, has at least one item; so have
 * scene.nodes, node.children, node.weights, mesh.weights, primitive.targets,
 * skin.joints, animation.channels and .samplers, extensionsUsed and
 * extensionsRequired; primitive.attributes and each morph target have at
 * least one member; scene.nodes, node.children and skin.joints hold no index
 * twice, extensionsUsed and extensionsRequired no name twice. The loaders
 * would read such files (tinygltf accepts them), with a meaning the spec
 * does not give; so every command refuses them. */
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "validate.h"

static const char *const k_root_arrays[] = {"accessors", "animations", "buffers",  "bufferViews", "cameras",
                                            "images",    "materials",  "meshes",   "nodes",       "samplers",
                                            "scenes",    "skins",      "textures", "extensionsUsed",
                                            "extensionsRequired", NULL};

static void non_empty(vctx *v, const bn_json *a, const char *what)
{
    if (a && a->type == BN_JSON_ARRAY && a->count == 0)
        vld_issue(v, BN_DIAG_ARRAY_LENGTH, a, "%s must have at least one item when present", what);
}

static void has_members(vctx *v, const bn_json *o, const char *what)
{
    if (o && o->type == BN_JSON_OBJECT && o->count == 0)
        vld_issue(v, BN_DIAG_ARRAY_LENGTH, o, "%s must have at least one member", what);
}

/* Indices below n appear once: stamp[] (n entries, reset by the caller's
 * stamp value) marks those seen in this list. */
static void unique_indices(vctx *v, const bn_json *a, size_t n, unsigned *stamp, unsigned mark, const char *what)
{
    if (!stamp)
        return;
    for (size_t k = 0; k < bn_json_count(a); k++) {
        const bn_json *j = a->items[k];
        if (!vld_is_index(j) || j->number >= (double)n)
            continue; /* INDEX_OUT_OF_RANGE reports it */
        size_t i = (size_t)j->number;
        if (stamp[i] == mark)
            vld_issue(v, BN_DIAG_ARRAY_LENGTH, j, "%s holds %zu twice (its items must be unique)", what, i);
        stamp[i] = mark;
    }
}

static void unique_strings(vctx *v, const bn_json *a, const char *what)
{
    /* extension lists are short; a long one is still n^2 in a bounded n */
    size_t n = bn_json_count(a);
    if (n > 4096)
        n = 4096;
    for (size_t k = 1; k < n; k++)
        for (size_t j = 0; j < k; j++) {
            const char *x = bn_json_string(a->items[k]), *y = bn_json_string(a->items[j]);
            if (x && y && strcmp(x, y) == 0) {
                vld_issue(v, BN_DIAG_ARRAY_LENGTH, a->items[k], "%s lists \"%s\" twice", what, x);
                break;
            }
        }
}

void vld_check_arrays(vctx *v)
{
    for (const char *const *k = k_root_arrays; *k; k++)
        non_empty(v, bn_json_get(v->doc, *k), *k);
    unique_strings(v, bn_json_get(v->doc, "extensionsUsed"), "extensionsUsed");
    unique_strings(v, bn_json_get(v->doc, "extensionsRequired"), "extensionsRequired");
    unsigned *stamp = bn_calloc_array(v->n_nodes ? v->n_nodes : 1, sizeof *stamp);
    unsigned mark = 0;
    for (size_t s = 0; s < v->n_scenes; s++) {
        const bn_json *nodes = bn_json_get(vld_item(v->doc, "scenes", s), "nodes");
        non_empty(v, nodes, "scene.nodes");
        unique_indices(v, nodes, v->n_nodes, stamp, ++mark, "scene.nodes");
    }
    for (size_t i = 0; i < v->n_nodes; i++) {
        const bn_json *n = vld_item(v->doc, "nodes", i);
        const bn_json *ch = bn_json_get(n, "children");
        non_empty(v, ch, "node.children");
        unique_indices(v, ch, v->n_nodes, stamp, ++mark, "node.children");
        non_empty(v, bn_json_get(n, "weights"), "node.weights");
    }
    for (size_t s = 0; s < v->n_skins; s++) {
        const bn_json *j = bn_json_get(vld_item(v->doc, "skins", s), "joints");
        non_empty(v, j, "skin.joints");
        unique_indices(v, j, v->n_nodes, stamp, ++mark, "skin.joints");
    }
    free(stamp);
    for (size_t m = 0; m < v->n_meshes; m++) {
        const bn_json *mesh = vld_item(v->doc, "meshes", m);
        non_empty(v, bn_json_get(mesh, "weights"), "mesh.weights");
        const bn_json *prims = bn_json_get(mesh, "primitives");
        for (size_t p = 0; p < bn_json_count(prims); p++) {
            const bn_json *pr = prims->items[p];
            has_members(v, bn_json_get(pr, "attributes"), "primitive.attributes");
            const bn_json *t = bn_json_get(pr, "targets");
            non_empty(v, t, "primitive.targets");
            for (size_t k = 0; k < bn_json_count(t); k++)
                has_members(v, t->items[k], "a morph target");
        }
    }
    for (size_t a = 0; a < v->n_animations; a++) {
        const bn_json *an = vld_item(v->doc, "animations", a);
        non_empty(v, bn_json_get(an, "channels"), "animation.channels");
        non_empty(v, bn_json_get(an, "samplers"), "animation.samplers");
    }
}
