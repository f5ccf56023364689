/* bake_load.c: stage 1. The level through the scene layer (scn_level_load:
 * the static/dynamic split, the flattened static scene, materials, lights,
 * emitters, sky), then what the analysis needs of each dynamic object (its
 * root node, world bounds, metal materials and their roughness range), and
 * the Embree BVH. */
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

bn_result bake_load(bake_ctx *c, bn_error *err)
{
    const bn_bake_desc *bd = c->desc;
    scn_load_desc ld;
    memset(&ld, 0, sizeof ld);
    ld.input = bd->input;
    ld.allow_outside_uris = bd->allow_outside_uris;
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
    /* dynamic roots: dynamic nodes in the scene whose parent is static */
    for (size_t i = 0; i < nn; i++) {
        if (!lv->in_scene[i] || !lv->node_is_dynamic[i] || (lv->parent[i] >= 0 && lv->node_is_dynamic[lv->parent[i]]))
            continue;
        bake_dynamic *nd = bn_realloc_array(c->dynamic, c->dynamic_count + 1, sizeof *nd);
        if (!nd)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        c->dynamic = nd;
        bake_dynamic *d = &c->dynamic[c->dynamic_count++];
        memset(d, 0, sizeof *d);
        d->node = (int)i;
        d->probe_index = -1;
        snprintf(d->name, sizeof d->name, "%s", v->nodes[i].name[0] ? v->nodes[i].name : "(unnamed)");
        for (int k = 0; k < 3; k++) {
            d->bounds_min[k] = INFINITY;
            d->bounds_max[k] = -INFINITY;
        }
        d->min_roughness = 1.0f;
        d->max_roughness = 0.0f;
    }
    /* bounds and metals of each dynamic object: walk its subtree's meshes */
    for (size_t di = 0; di < c->dynamic_count && r == BN_OK; di++) {
        bake_dynamic *d = &c->dynamic[di];
        for (size_t i = 0; i < nn; i++) {
            int root = (int)i;
            while (root >= 0 && root != d->node)
                root = lv->parent[root];
            if (root != d->node || v->nodes[i].mesh < 0 || (size_t)v->nodes[i].mesh >= v->mesh_count)
                continue;
            const bn_gltf_mesh *mesh = &v->meshes[v->nodes[i].mesh];
            for (size_t p = 0; p < mesh->primitive_count; p++) {
                const bn_gltf_primitive *pr = &mesh->primitives[p];
                if (pr->position < 0)
                    continue;
                size_t cnt;
                float *pos = scn_read_floats(lv, pr->position, 3, &cnt, err);
                if (!pos) {
                    r = err ? err->code : BN_ERR_INVALID;
                    break;
                }
                for (size_t q = 0; q < cnt; q++) {
                    bn_vec3d wp = bn_mat4_pointd(lv->world[i], bn_v3d(pos[3 * q], pos[3 * q + 1], pos[3 * q + 2]));
                    double xyz[3] = {wp.x, wp.y, wp.z};
                    for (int k = 0; k < 3; k++) {
                        d->bounds_min[k] = fmin(d->bounds_min[k], xyz[k]);
                        d->bounds_max[k] = fmax(d->bounds_max[k], xyz[k]);
                    }
                }
                free(pos);
                int mat = pr->material;
                const scn_material *bm = &lv->scene.materials[(mat >= 0 && (size_t)mat < v->material_count) ? mat : (int)v->material_count];
                if (bm->metallic >= 1.0f) {
                    d->metal_materials++;
                    d->min_roughness = fminf(d->min_roughness, bm->roughness);
                    d->max_roughness = fmaxf(d->max_roughness, bm->roughness);
                }
            }
        }
    }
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
