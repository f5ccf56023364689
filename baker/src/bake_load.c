/* bake_load.c: stage 1. The level through the scene layer (scn_level_load:
 * the static/dynamic split, the flattened static scene, materials, lights,
 * emitters, sky), what the metallicRoughness texels of every primitive say
 * and which materials are conductors (bake_material.c), then what the
 * analysis needs of each dynamic object (its root node, world bounds, the
 * conductor texels it covers and their roughness range, its diffuse
 * surfaces), and the Embree BVH. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bake.h"
#include "bn/bn_checked.h"
#include "bn/bn_math.h"

static void load_log(void *user, int verbose, const char *line)
{
    const bake_ctx *c = user;
    if (c->desc->log)
        c->desc->log(c->desc->user, verbose, line);
}

/* below[i] = 1 when a descendant of node i (not i itself) has a mesh: one
 * pass over the scene's nodes children first (lv->order reversed; linear:
 * docs/conventions.md, "Linear in the node graph"). */
static void mesh_below(const scn_level *lv, char *below)
{
    const bn_gltf_view *v = lv->view;
    for (size_t k = lv->order_count; k > 0; k--) {
        int i = lv->order[k - 1], p = lv->parent[i];
        if (p >= 0 && (below[i] || v->nodes[i].mesh >= 0))
            below[p] = 1;
    }
}

/* A new dynamic object rooted at node (instance -1: the whole subtree). */
static bake_dynamic *add_dynamic(bake_ctx *c, int node, int instance)
{
    const bn_gltf_view *v = c->level.view;
    bake_dynamic *nd = bn_realloc_array(c->dynamic, c->dynamic_count + 1, sizeof *nd);
    if (!nd)
        return NULL;
    c->dynamic = nd;
    bake_dynamic *d = &c->dynamic[c->dynamic_count++];
    memset(d, 0, sizeof *d);
    d->node = node;
    d->instance = instance;
    d->probe_index = -1;
    d->skeleton_root = -1;
    const char *name = v->nodes[node].name[0] ? v->nodes[node].name : "(unnamed)";
    if (instance >= 0)
        snprintf(d->name, sizeof d->name, "%.48s[%d]", name, instance);
    else
        snprintf(d->name, sizeof d->name, "%s", name);
    for (int k = 0; k < 3; k++) {
        d->bounds_min[k] = INFINITY;
        d->bounds_max[k] = -INFINITY;
    }
    d->min_roughness = 1.0f;
    d->max_roughness = 0.0f;
    return d;
}

/* The texels every primitive of the scene's meshes covers, and which
 * materials are conductors: metallicFactor 1 (or --metal), and, with a
 * readable metallicRoughness texture, metal texels (m >= 0.5) over at least
 * one primitive of the scene that uses it (over the whole image when none
 * does). The default material is a conductor when its metallic is 1. */
static bn_result material_texels(bake_ctx *c, bn_error *err)
{
    const scn_level *lv = &c->level;
    const bn_gltf_view *v = lv->view;
    size_t total = 0;
    c->prim_first = bn_calloc_array(v->mesh_count + 1, sizeof *c->prim_first);
    c->prim_done = bn_calloc_array(v->mesh_count + 1, 1);
    c->material_metal = bn_calloc_array(v->material_count + 1, 1);
    c->material_texels = bn_calloc_array(v->material_count + 1, sizeof *c->material_texels);
    c->material_mark = bn_calloc_array(v->material_count + 1, sizeof *c->material_mark);
    if (!c->prim_first || !c->prim_done || !c->material_metal || !c->material_texels || !c->material_mark)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    for (size_t m = 0; m < v->mesh_count; m++) {
        c->prim_first[m] = total;
        if (!bn_size_add(total, v->meshes[m].primitive_count, &total))
            return bn_error_set(err, BN_ERR_OVERFLOW, "%s: too many primitives", lv->input);
    }
    c->prim_first[v->mesh_count] = total;
    c->prim_texels = bn_calloc_array(total ? total : 1, sizeof *c->prim_texels);
    if (!c->prim_texels)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    char *used = bn_calloc_array(v->material_count + 1, 1);
    if (!used)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    for (size_t m = 0; m <= v->material_count; m++)
        bake_texels_init(&c->material_texels[m]);
    bn_result r = BN_OK;
    for (size_t i = 0; i < v->node_count && r == BN_OK; i++) {
        int mi = v->nodes[i].mesh;
        if (!lv->in_scene[i] || mi < 0 || (size_t)mi >= v->mesh_count || c->prim_done[mi])
            continue;
        c->prim_done[mi] = 1;
        const bn_gltf_mesh *mesh = &v->meshes[mi];
        for (size_t p = 0; p < mesh->primitive_count && r == BN_OK; p++) {
            const bn_gltf_primitive *pr = &mesh->primitives[p];
            int mat = (pr->material >= 0 && (size_t)pr->material < v->material_count) ? pr->material : (int)v->material_count;
            int force = mat < (int)v->material_count && bake_assigned_metal(c, mat) != NULL;
            bake_texels *t = &c->prim_texels[c->prim_first[mi] + p];
            if ((r = bake_primitive_texels(lv, pr, force, t, err)) != BN_OK)
                break;
            bake_texels_merge(&c->material_texels[mat], t);
            used[mat] = 1;
        }
    }
    for (size_t m = 0; m < v->material_count && r == BN_OK; m++) {
        const bn_gltf_material *g = &v->materials[m];
        int ws, wt;
        int textured = bake_mr_image(v, g, &ws, &wt) != NULL;
        if (bake_assigned_metal(c, (int)m)) {
            c->material_metal[m] = 1;
            continue;
        }
        if (g->metallic != 1.0)
            continue;
        if (textured && !used[m])
            bake_image_texels(lv, (int)m, &c->material_texels[m]);
        c->material_metal[m] = !textured || c->material_texels[m].metal;
    }
    c->material_metal[v->material_count] = lv->scene.materials[v->material_count].metallic >= 1.0f;
    free(used);
    return r;
}

/* What each --dynamic selector matched (the default scene's nodes), reported
 * through desc->dynamic_match; a selector that matches nothing is an error
 * unless the asset marks dynamic nodes itself (BURNISH_metals "dynamic"),
 * then a warning. */
static bn_result selectors(bake_ctx *c, bn_error *err)
{
    const scn_level *lv = &c->level;
    const bn_gltf_view *v = lv->view;
    const bn_bake_desc *bd = c->desc;
    if (!bd->dynamic_count)
        return BN_OK;
    c->selectors = bn_calloc_array(bd->dynamic_count, sizeof *c->selectors);
    if (!c->selectors)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    c->selector_count = bd->dynamic_count;
    int marked = 0;
    for (size_t i = 0; i < v->node_count; i++)
        marked |= lv->ext && lv->ext->nodes[i].dynamic;
    for (size_t k = 0; k < bd->dynamic_count; k++) {
        bake_selector *s = &c->selectors[k];
        s->text = bd->dynamic[k];
        s->nodes = bn_calloc_array(v->node_count ? v->node_count : 1, sizeof *s->nodes);
        if (!s->nodes)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        for (size_t i = 0; i < v->node_count; i++) {
            int m = scn_selector_match(v, s->text, (int)i, err);
            if (m < 0)
                return err ? err->code : BN_ERR_INVALID_ARG;
            if (m && lv->in_scene[i]) {
                s->nodes[s->count++] = (int)i;
                if (bd->dynamic_match)
                    bd->dynamic_match(bd->user, s->text, (int)i, v->nodes[i].name);
            }
        }
        if (s->count == 0) {
            if (!marked)
                return bn_error_set(err, BN_ERR_INVALID_ARG, "--dynamic '%s' matches no node of %s", s->text, lv->input);
            bake_log(c, 0, "warning: --dynamic '%s' matches no node (the nodes %s marks dynamic stay dynamic)", s->text,
                     lv->input);
        }
    }
    return BN_OK;
}

static int cmp_int(const void *x, const void *y)
{
    int a = *(const int *)x, b = *(const int *)y;
    return (a > b) - (a < b);
}

/* The skeleton root of a skin: skin.skeleton, else the first joint whose
 * parent is not a joint of the skin; -1 when none. "A joint of the skin"
 * by binary search in a sorted copy of the joints (J log J, not J^2). */
static int skeleton_root(const scn_level *lv, int skin)
{
    const bn_gltf_view *v = lv->view;
    if (skin < 0 || (size_t)skin >= v->skin_count)
        return -1;
    const bn_gltf_skin *sk = &v->skins[skin];
    if (sk->skeleton >= 0 && (size_t)sk->skeleton < v->node_count)
        return sk->skeleton;
    int *sorted = bn_calloc_array(sk->joint_count ? sk->joint_count : 1, sizeof *sorted);
    int root = -1;
    if (sorted && sk->joint_count)
        memcpy(sorted, sk->joints, sk->joint_count * sizeof *sorted);
    if (sorted)
        qsort(sorted, sk->joint_count, sizeof *sorted, cmp_int);
    for (size_t j = 0; j < sk->joint_count && root < 0; j++) {
        int n = sk->joints[j];
        if (n < 0 || (size_t)n >= v->node_count)
            continue;
        int p = lv->parent[n], inside = 0;
        if (p >= 0 && sorted)
            inside = bsearch(&p, sorted, sk->joint_count, sizeof *sorted, cmp_int) != NULL;
        else if (p >= 0) /* out of memory: the quadratic scan */
            for (size_t q = 0; q < sk->joint_count && !inside; q++)
                inside = sk->joints[q] == p;
        if (!inside)
            root = n;
    }
    free(sorted);
    return root;
}

/* What primitive p of mesh mi adds to object d's metals and surfaces. */
static void add_primitive_surface(bake_ctx *c, bake_dynamic *d, int mi, size_t p)
{
    const bn_gltf_view *v = c->level.view;
    const bn_gltf_primitive *pr = &v->meshes[mi].primitives[p];
    const bake_texels *t = &c->prim_texels[c->prim_first[mi] + p];
    int mat = (pr->material >= 0 && (size_t)pr->material < v->material_count) ? pr->material : (int)v->material_count;
    int conductor = c->material_metal[mat] && t->metal;
    if (conductor) {
        /* a material counts once per object: mark[mat] holds the last object that counted it, + 1 */
        int id = (int)(d - c->dynamic) + 1;
        if (c->material_mark[mat] != id) {
            c->material_mark[mat] = id;
            d->metal_materials++;
        }
        d->min_roughness = fminf(d->min_roughness, t->min_roughness);
        d->max_roughness = fmaxf(d->max_roughness, t->max_roughness);
    }
    const scn_material *sm = &c->level.scene.materials[mat];
    int emissive = sm->emission[0] > 0 || sm->emission[1] > 0 || sm->emission[2] > 0;
    if ((!conductor || t->dielectric) && !emissive)
        d->diffuse_surfaces++;
}

static void grow_bounds(bake_dynamic *d, const double xyz[3])
{
    for (int k = 0; k < 3; k++) {
        d->bounds_min[k] = fmin(d->bounds_min[k], xyz[k]);
        d->bounds_max[k] = fmax(d->bounds_max[k], xyz[k]);
    }
}

/* Add the mesh of node i (inside object d) to d: world bounds, the conductor
 * texels (roughness range), the diffuse surfaces. The mesh of an instanced
 * node counts with the instance's matrix (d->instance; for the object of
 * the whole subtree, every instance); a skinned or morphed primitive with
 * its rest pose (bn_gltf_pose_primitive). */
static bn_result add_mesh_node(bake_ctx *c, bake_dynamic *d, int i, bn_error *err)
{
    scn_level *lv = &c->level;
    const bn_gltf_view *v = lv->view;
    const bn_gltf_node *n = &v->nodes[i];
    const bn_gltf_mesh *mesh = &v->meshes[n->mesh];
    size_t q0 = 0, q1 = lv->instance_count[i];
    if (d->instance >= 0 && i == d->node)
        q0 = (size_t)d->instance, q1 = q0 + 1;
    if (n->skin >= 0 && !d->skinned) {
        d->skinned = 1;
        d->skeleton_root = skeleton_root(lv, n->skin);
    }
    for (size_t p = 0; p < mesh->primitive_count; p++) {
        const bn_gltf_primitive *pr = &mesh->primitives[p];
        if (pr->position < 0)
            continue;
        size_t cnt;
        float *pos = scn_read_floats(lv, pr->position, 3, &cnt, err);
        if (!pos)
            return err ? err->code : BN_ERR_INVALID;
        int posed = n->skin >= 0 || (pr->targets && pr->target_count > 0);
        if (posed) {
            size_t cap;
            bn_result r = BN_OK;
            if (!c->pose && !(c->pose = scn_level_pose(lv)))
                r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
            else if (!bn_size_mul(cnt, 3, &cap))
                r = bn_error_set(err, BN_ERR_OVERFLOW, "%s: node %d: too many vertices", lv->input, i);
            else
                r = bn_gltf_pose_primitive(lv->doc, i, (int)p, c->pose, NULL, 0, pos, NULL, cap, err);
            if (r != BN_OK) {
                free(pos);
                return r;
            }
        }
        for (size_t q = 0; q < cnt; q++) {
            bn_vec3d lp = bn_v3d(pos[3 * q], pos[3 * q + 1], pos[3 * q + 2]);
            if (posed) { /* world space already; instances are not applied to posed meshes */
                double xyz[3] = {lp.x, lp.y, lp.z};
                grow_bounds(d, xyz);
                continue;
            }
            for (size_t k = q0; k < q1; k++) {
                bn_vec3d wp = bn_mat4_pointd(lv->instance_world[lv->instance_first[i] + k], lp);
                double xyz[3] = {wp.x, wp.y, wp.z};
                grow_bounds(d, xyz);
            }
        }
        free(pos);
        add_primitive_surface(c, d, n->mesh, p);
    }
    return BN_OK;
}

bn_result bake_load(bake_ctx *c, bn_error *err)
{
    const bn_bake_desc *bd = c->desc;
    scn_load_desc ld;
    memset(&ld, 0, sizeof ld);
    ld.input = bd->input;
    ld.allow_outside_uris = bd->allow_outside_uris;
    ld.max_memory = bd->max_memory;
    ld.dynamic = bd->dynamic;
    ld.dynamic_count = bd->dynamic_count;
    ld.default_material = bd->default_material;
    memcpy(ld.default_base_color, bd->default_base_color, sizeof ld.default_base_color);
    ld.default_metallic = bd->default_metallic;
    ld.default_roughness = bd->default_roughness;
    ld.sky = bd->sky;
    ld.sky_scale = bd->sky_scale;
    ld.log = load_log;
    ld.user = c;
    scn_level *lv = &c->level;
    bn_result r = scn_level_load(&ld, lv, err);
    if (r != BN_OK)
        return r;
    const bn_gltf_view *v = lv->view;
    size_t nn = v->node_count;
    if ((r = selectors(c, err)) != BN_OK || (r = material_texels(c, err)) != BN_OK)
        return r;
    char *below = bn_calloc_array(nn ? nn : 1, 1);
    if (!below)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    mesh_below(lv, below);
    /* dynamic roots: dynamic nodes in the scene whose parent is static */
    for (size_t i = 0; i < nn; i++) {
        if (!lv->in_scene[i] || !lv->node_is_dynamic[i] || (lv->parent[i] >= 0 && lv->node_is_dynamic[lv->parent[i]]))
            continue;
        /* an instanced root (EXT_mesh_gpu_instancing): one object per
         * instance of its mesh, and one for its children's meshes if any */
        size_t ni = v->nodes[i].instance_count;
        for (size_t q = 0; q < ni; q++)
            if (!add_dynamic(c, (int)i, (int)q)) {
                free(below);
                return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
            }
        if (ni && !below[i])
            continue;
        bake_dynamic *d = add_dynamic(c, (int)i, -1);
        if (!d) {
            free(below);
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        }
        if (ni) {
            d->children_only = 1;
            snprintf(d->name, sizeof d->name, "%.48s/children", v->nodes[i].name[0] ? v->nodes[i].name : "(unnamed)");
        }
    }
    free(below);
    /* bounds, metals and surfaces of each dynamic object: its subtree's
     * meshes. Under a dynamic root every node is dynamic (scn_level_load
     * spreads it to descendants), so no root lies below another and each
     * mesh node has one root, its nearest: root_of[] in one pass parents
     * first, then the mesh nodes grouped by root (in node order, as each
     * object takes them). Linear in the nodes (docs/conventions.md). */
    int *root_of = bn_calloc_array(nn ? nn : 1, sizeof *root_of);
    size_t *gfirst = bn_calloc_array(nn + 1, sizeof *gfirst);
    int *gnode = bn_calloc_array(nn ? nn : 1, sizeof *gnode);
    if (!root_of || !gfirst || !gnode)
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    for (size_t i = 0; r == BN_OK && i < nn; i++)
        root_of[i] = -1;
    for (size_t di = 0; r == BN_OK && di < c->dynamic_count; di++)
        root_of[c->dynamic[di].node] = c->dynamic[di].node;
    for (size_t k = 0; r == BN_OK && k < lv->order_count; k++) {
        int i = lv->order[k], p = lv->parent[i];
        if (root_of[i] < 0 && p >= 0)
            root_of[i] = root_of[p];
    }
    for (size_t i = 0; r == BN_OK && i < nn; i++)
        if (root_of[i] >= 0 && v->nodes[i].mesh >= 0 && (size_t)v->nodes[i].mesh < v->mesh_count)
            gfirst[root_of[i] + 1]++;
    for (size_t i = 0; r == BN_OK && i < nn; i++)
        gfirst[i + 1] += gfirst[i];
    for (size_t i = 0; r == BN_OK && i < nn; i++)
        if (root_of[i] >= 0 && v->nodes[i].mesh >= 0 && (size_t)v->nodes[i].mesh < v->mesh_count)
            gnode[gfirst[root_of[i]]++] = (int)i;
    for (size_t i = nn; r == BN_OK && i > 0; i--) /* back to the start of each row */
        gfirst[i] = gfirst[i - 1];
    if (r == BN_OK)
        gfirst[0] = 0;
    for (size_t di = 0; di < c->dynamic_count && r == BN_OK; di++) {
        bake_dynamic *d = &c->dynamic[di];
        for (size_t q = gfirst[d->node]; q < gfirst[d->node + 1] && r == BN_OK; q++) {
            int i = gnode[q];
            if ((d->instance >= 0 && i != d->node) || (d->children_only && i == d->node))
                continue; /* an instance is its node's mesh alone; the children object is the rest */
            r = add_mesh_node(c, d, i, err);
        }
    }
    free(root_of);
    free(gfirst);
    free(gnode);
    if (r != BN_OK)
        return r;
    c->stats->static_triangles = lv->scene.tri_count;
    c->stats->dynamic_objects = c->dynamic_count;
    r = scn_trace_build(&lv->scene, c->threads, err);
    if (r == BN_OK)
        bake_log(c, 1, "load: %zu static triangles, %zu materials, %zu textures, %zu punctual lights, %zu emissive triangles%s, %zu dynamic objects",
                 lv->scene.tri_count, v->material_count, lv->scene.texture_count, lv->scene.light_count,
                 lv->scene.emissive_count, lv->scene.has_sky ? ", a sky" : "", c->dynamic_count);
    return r;
}
