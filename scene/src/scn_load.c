/* scn_load.c: load a level (bn_gltf: tinygltf + Draco), classify nodes
 * static or dynamic, flatten the static scene to world space, gather
 * materials, textures, lights, the emitter table and the sky.
 *
 * Dynamic: a node whose BURNISH_metals object says {"dynamic": true}, a node
 * an animation targets, a node a `dynamic` selector names, all their
 * descendants, and a skinned node one of whose joints is dynamic.
 * Transforms are the nodes' own (the rest pose); skinned and morphed static
 * meshes are posed there with their default weights.
 */
#include <fnmatch.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scn/scn.h"
#include "bn/bn_checked.h"
#include "bn/bn_math.h"
#include "bn/bn_validate.h"

/* What the loader's helpers share. */
typedef struct loader {
    const scn_load_desc *d;
    scn_level *lv;
} loader;

static void gltf_warn(void *user, const char *msg)
{
    const scn_load_desc *d = user;
    scn_log(d->log, d->user, 0, "warning: %s", msg);
}

bn_mat4d scn_node_local(const bn_gltf_node *n)
{
    bn_mat4d m;
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++)
            m.m[c][r] = n->local[c * 4 + r];
    return m;
}

/* The default scene's nodes, parents first, into lv->in_scene and
 * lv->world: each root in turn, its subtree breadth first through an
 * explicit queue (a chain 10^6 deep needs no stack), each node once (a root
 * already reached from an earlier root is not walked again); the queue is
 * lv->order, which keeps that order. lv->parent
 * holds every node's parent already. Linear in the nodes and their children
 * (docs/conventions.md, "Linear in the node graph"). */
static void walk_scene(scn_level *lv, int scene)
{
    const bn_gltf_view *v = lv->view;
    size_t nn = v->node_count, tail = 0;
    int *queue = lv->order;
    for (size_t k = 0; k < v->scenes[scene].node_count; k++) {
        int r = v->scenes[scene].nodes[k];
        if (r < 0 || (size_t)r >= nn || lv->in_scene[r])
            continue;
        lv->in_scene[r] = 1;
        lv->world[r] = scn_node_local(&v->nodes[r]);
        size_t head = tail;
        queue[tail++] = r;
        while (head < tail) {
            int p = queue[head++];
            for (size_t c = 0; c < v->nodes[p].child_count; c++) {
                int ch = v->nodes[p].children[c];
                if (ch < 0 || (size_t)ch >= nn || lv->in_scene[ch] || lv->parent[ch] != p)
                    continue;
                lv->in_scene[ch] = 1;
                lv->world[ch] = bn_mat4_muld(lv->world[p], scn_node_local(&v->nodes[ch]));
                queue[tail++] = ch;
            }
        }
    }
    lv->order_count = tail;
}

/* Dynamic spreads from the marked nodes to their descendants and from a
 * dynamic joint to every node whose skin has it (and on from there): the
 * nodes reached from the marks along the edges parent -> child and joint ->
 * skin -> skinned node, found by one breadth-first pass over those edges
 * (each node and each skin entered once: linear in nodes + joints). */
static bn_result propagate_dynamic(scn_level *lv, int *queue, bn_error *err)
{
    const bn_gltf_view *v = lv->view;
    size_t nn = v->node_count, ns = v->skin_count, nj = 0;
    for (size_t s = 0; s < ns; s++)
        nj += v->skins[s].joint_count;
    /* joint -> its skins, skin -> its nodes (compressed rows) */
    size_t *jfirst = bn_calloc_array(nn + 1, sizeof *jfirst), *ufirst = bn_calloc_array(ns + 1, sizeof *ufirst);
    int *jskin = bn_calloc_array(nj ? nj : 1, sizeof *jskin), *unode = bn_calloc_array(nn ? nn : 1, sizeof *unode);
    char *skin_done = bn_calloc_array(ns ? ns : 1, 1);
    bn_result r = BN_OK;
    if (!jfirst || !ufirst || !jskin || !unode || !skin_done) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        goto done;
    }
    for (size_t s = 0; s < ns; s++)
        for (size_t j = 0; j < v->skins[s].joint_count; j++) {
            int jn = v->skins[s].joints[j];
            if (jn >= 0 && (size_t)jn < nn)
                jfirst[jn + 1]++;
        }
    for (size_t i = 0; i < nn; i++)
        jfirst[i + 1] += jfirst[i];
    for (size_t s = 0; s < ns; s++)
        for (size_t j = 0; j < v->skins[s].joint_count; j++) {
            int jn = v->skins[s].joints[j];
            if (jn >= 0 && (size_t)jn < nn)
                jskin[jfirst[jn]++] = (int)s;
        }
    for (size_t i = nn; i > 0; i--) /* back to the start of each row */
        jfirst[i] = jfirst[i - 1];
    jfirst[0] = 0;
    for (size_t i = 0; i < nn; i++) {
        int sk = v->nodes[i].skin;
        if (sk >= 0 && (size_t)sk < ns)
            ufirst[sk + 1]++;
    }
    for (size_t s = 0; s < ns; s++)
        ufirst[s + 1] += ufirst[s];
    for (size_t i = 0; i < nn; i++) {
        int sk = v->nodes[i].skin;
        if (sk >= 0 && (size_t)sk < ns)
            unode[ufirst[sk]++] = (int)i;
    }
    for (size_t s = ns; s > 0; s--)
        ufirst[s] = ufirst[s - 1];
    ufirst[0] = 0;
    size_t head = 0, tail = 0;
    for (size_t i = 0; i < nn; i++)
        if (lv->node_is_dynamic[i])
            queue[tail++] = (int)i;
    while (head < tail) {
        int p = queue[head++];
        for (size_t c = 0; c < v->nodes[p].child_count; c++) {
            int ch = v->nodes[p].children[c];
            if (ch >= 0 && (size_t)ch < nn && lv->parent[ch] == p && !lv->node_is_dynamic[ch]) {
                lv->node_is_dynamic[ch] = 1;
                queue[tail++] = ch;
            }
        }
        for (size_t q = jfirst[p]; q < jfirst[p + 1]; q++) {
            int s = jskin[q];
            if (skin_done[s])
                continue;
            skin_done[s] = 1;
            for (size_t u = ufirst[s]; u < ufirst[s + 1]; u++)
                if (!lv->node_is_dynamic[unode[u]]) {
                    lv->node_is_dynamic[unode[u]] = 1;
                    queue[tail++] = unode[u];
                }
        }
    }
done:
    free(jfirst);
    free(ufirst);
    free(jskin);
    free(unode);
    free(skin_done);
    return r;
}

/* A selector's node index after "#" or "/nodes/": decimal digits only, in range. */
static int parse_node_index(const bn_gltf_view *v, const char *sel, const char *digits, bn_error *err)
{
    long n = 0;
    int ok = digits[0] != '\0';
    for (const char *p = digits; *p && ok; p++) {
        ok = *p >= '0' && *p <= '9';
        if (ok)
            n = n * 10 + (*p - '0');
        ok = ok && n <= 0x7fffffffL;
    }
    if (!ok) {
        bn_error_set(err, BN_ERR_INVALID_ARG, "dynamic selector '%s': expected a node index (decimal digits)", sel);
        return -1;
    }
    if ((size_t)n >= v->node_count) {
        bn_error_set(err, BN_ERR_INVALID_ARG, "dynamic selector '%s': node %ld is out of range (the file has %zu nodes)",
                     sel, n, v->node_count);
        return -1;
    }
    return (int)n;
}

int scn_selector_match(const bn_gltf_view *v, const char *sel, int node, bn_error *err)
{
    if (!sel || !sel[0]) {
        bn_error_set(err, BN_ERR_INVALID_ARG, "an empty dynamic selector");
        return -1;
    }
    int in_range = node >= 0 && (size_t)node < v->node_count;
    if (sel[0] == '#') {
        int k = parse_node_index(v, sel, sel + 1, err);
        return k < 0 ? -1 : k == node;
    }
    if (sel[0] == '/') {
        static const char prefix[] = "/nodes/";
        if (strncmp(sel, prefix, sizeof prefix - 1) != 0) {
            bn_error_set(err, BN_ERR_INVALID_ARG, "dynamic selector '%s': a JSON pointer must name a node (/nodes/N)", sel);
            return -1;
        }
        int k = parse_node_index(v, sel, sel + sizeof prefix - 1, err);
        return k < 0 ? -1 : k == node;
    }
    if (strncmp(sel, "mesh:", 5) == 0) {
        const char *g = sel + 5;
        if (!g[0]) {
            bn_error_set(err, BN_ERR_INVALID_ARG, "dynamic selector '%s': no mesh name glob after 'mesh:'", sel);
            return -1;
        }
        if (!in_range || v->nodes[node].mesh < 0 || (size_t)v->nodes[node].mesh >= v->mesh_count)
            return 0;
        const char *mn = v->meshes[v->nodes[node].mesh].name;
        if (strcmp(g, "*") == 0)
            return 1;
        return mn && mn[0] && fnmatch(g, mn, 0) == 0;
    }
    if (!in_range)
        return 0;
    if (strcmp(sel, "*") == 0)
        return 1; /* every node, named or not */
    const char *name = v->nodes[node].name;
    return name && name[0] && fnmatch(sel, name, 0) == 0;
}

/* Mark the nodes the selectors name; count the default scene's nodes each matched. */
static bn_result apply_selectors(const scn_load_desc *d, scn_level *lv, bn_error *err)
{
    const bn_gltf_view *v = lv->view;
    lv->selector_count = d->dynamic_count;
    if (!d->dynamic_count)
        return BN_OK;
    lv->selector_matches = bn_calloc_array(d->dynamic_count, sizeof(size_t));
    if (!lv->selector_matches)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    for (size_t k = 0; k < d->dynamic_count; k++) {
        /* a malformed selector is an error even on a file without nodes */
        if (scn_selector_match(v, d->dynamic[k], -1, err) < 0)
            return err ? err->code : BN_ERR_INVALID_ARG;
        for (size_t i = 0; i < v->node_count; i++) {
            int m = scn_selector_match(v, d->dynamic[k], (int)i, err);
            if (m < 0)
                return err ? err->code : BN_ERR_INVALID_ARG;
            if (m) {
                lv->node_is_dynamic[i] = 1;
                lv->selector_matches[k] += lv->in_scene[i] != 0;
            }
        }
    }
    return BN_OK;
}

/* ---- materials and textures ---- */

/* The texture of a material's slot (`slot`, `factor`: names for the message
 * when an image extension has no core fallback). */
static int add_texture(const loader *c, int material, const char *slot, const char *factor,
                       const bn_gltf_texture_ref *ref, int srgb)
{
    const bn_gltf_view *v = c->lv->view;
    if (ref->texture < 0 || (size_t)ref->texture >= v->texture_count)
        return -1;
    const bn_gltf_texture *t = &v->textures[ref->texture];
    if (t->source < 0 || (size_t)t->source >= v->image_count) {
        if (t->image_extension && t->image_extension[0])
            scn_log(c->d->log, c->d->user, 0,
                    "material %d \"%s\": %s is %s with no fallback image: %s used", material,
                    v->materials[material].name, slot, t->image_extension, factor);
        return -1;
    }
    const bn_gltf_image *img = &v->images[t->source];
    if (!img->rgba8 || img->width <= 0 || img->height <= 0) {
        scn_log(c->d->log, c->d->user, 0, "warning: image %d (%s) has no decoded pixels: the texture is ignored (factor only)", t->source,
                 img->uri[0] ? img->uri : img->name);
        return -1;
    }
    scn_scene *s = &c->lv->scene;
    for (size_t i = 0; i < s->texture_count; i++)
        if (s->textures[i].rgba8 == img->rgba8 && s->textures[i].srgb == srgb)
            return (int)i;
    scn_texture *nt = bn_realloc_array(s->textures, s->texture_count + 1, sizeof *nt);
    if (!nt)
        return -1;
    s->textures = nt;
    scn_texture *bt = &s->textures[s->texture_count];
    memset(bt, 0, sizeof *bt);
    bt->width = img->width;
    bt->height = img->height;
    bt->rgba8 = img->rgba8;
    bt->srgb = srgb;
    bt->wrap_s = bt->wrap_t = 10497;
    if (t->sampler >= 0 && (size_t)t->sampler < v->sampler_count) {
        bt->wrap_s = v->samplers[t->sampler].wrap_s ? v->samplers[t->sampler].wrap_s : 10497;
        bt->wrap_t = v->samplers[t->sampler].wrap_t ? v->samplers[t->sampler].wrap_t : 10497;
    }
    /* mean, for emissive power estimates */
    double acc[4] = {0, 0, 0, 0};
    size_t n = (size_t)img->width * img->height;
    for (size_t p = 0; p < n; p += 1 + n / 65536) {
        float px[4];
        scn_texture_sample(bt, ((float)(p % img->width) + 0.5f) / img->width,
                            ((float)(p / img->width) + 0.5f) / img->height, px);
        for (int k = 0; k < 4; k++)
            acc[k] += px[k];
    }
    size_t cnt = (n + n / 65536) / (1 + n / 65536);
    for (int k = 0; k < 4; k++)
        bt->mean[k] = (float)(acc[k] / (double)(cnt ? cnt : 1));
    return (int)s->texture_count++;
}

/* A slot's TEXCOORD set (KHR_texture_transform's texCoord override applied
 * by the loader); one outside 0 .. BN_GLTF_MAX_TEXCOORD - 1 reads set 0. */
static int uv_set(const loader *c, int material, const bn_gltf_texture_ref *ref)
{
    if (ref->texture < 0)
        return 0;
    if (ref->texcoord < 0 || ref->texcoord >= BN_GLTF_MAX_TEXCOORD) {
        scn_log(c->d->log, c->d->user, 0, "warning: material %d: TEXCOORD_%d is beyond the %d sets read: TEXCOORD_0 used",
                material, ref->texcoord, BN_GLTF_MAX_TEXCOORD);
        return 0;
    }
    return ref->texcoord;
}

static void set_xf(scn_uv_xf *xf, const bn_gltf_texture_ref *ref)
{
    memset(xf, 0, sizeof *xf);
    if (ref->texture < 0 || !ref->has_transform)
        return;
    int finite = 1;
    for (int k = 0; k < 6; k++)
        finite &= isfinite(ref->uv_transform[k]);
    if (!finite)
        return;
    xf->on = 1;
    for (int k = 0; k < 6; k++)
        xf->x[k] = (float)ref->uv_transform[k];
}

static void material_from_gltf(const loader *c, int index, scn_material *m)
{
    memset(m, 0, sizeof *m);
    m->gltf_index = index;
    m->base_tex = m->mr_tex = m->emissive_tex = -1;
    if (index < 0) {
        /* no material: the glTF default (white, metallic 1, roughness 1), or --default-material */
        const scn_load_desc *d = c->d;
        for (int k = 0; k < 3; k++)
            m->base_color[k] = d->default_material ? (float)d->default_base_color[k] : 1.0f;
        m->base_color[3] = 1.0f;
        m->metallic = d->default_material ? (float)d->default_metallic : 1.0f;
        m->roughness = d->default_material ? (float)d->default_roughness : 1.0f;
        return;
    }
    const bn_gltf_material *g = &c->lv->view->materials[index];
    for (int k = 0; k < 4; k++)
        m->base_color[k] = (float)g->base_color[k];
    m->metallic = (float)g->metallic;
    m->roughness = (float)g->roughness;
    m->base_tex = add_texture(c, index, "baseColorTexture", "baseColorFactor", &g->base_color_texture, 1);
    m->base_uv = uv_set(c, index, &g->base_color_texture);
    set_xf(&m->base_xf, &g->base_color_texture);
    m->mr_tex = add_texture(c, index, "metallicRoughnessTexture", "metallicFactor and roughnessFactor",
                            &g->metallic_roughness_texture, 0);
    m->mr_uv = uv_set(c, index, &g->metallic_roughness_texture);
    set_xf(&m->mr_xf, &g->metallic_roughness_texture);
    for (int k = 0; k < 3; k++)
        m->emission[k] = (float)(g->emissive[k] * g->emissive_strength);
    if (m->emission[0] > 0 || m->emission[1] > 0 || m->emission[2] > 0)
        m->emissive_tex = add_texture(c, index, "emissiveTexture", "emissiveFactor", &g->emissive_texture, 1);
    m->emissive_uv = uv_set(c, index, &g->emissive_texture);
    set_xf(&m->emissive_xf, &g->emissive_texture);
    m->double_sided = g->double_sided;
}

/* ---- triangles ---- */

typedef struct tri_buf {
    size_t count, cap;
    float *pos, *nrm;
    float *uv[BN_GLTF_MAX_TEXCOORD]; /* uv[0] always; uv[n] when bit n of uv_mask */
    unsigned uv_mask;
    int32_t *mat, *node;
} tri_buf;

static int tri_reserve(tri_buf *b, size_t more)
{
    void **arrays[4 + BN_GLTF_MAX_TEXCOORD];
    size_t size[4 + BN_GLTF_MAX_TEXCOORD];
    int n = 0;
    arrays[n] = (void **)&b->pos, size[n++] = 9 * sizeof(float);
    arrays[n] = (void **)&b->nrm, size[n++] = 9 * sizeof(float);
    arrays[n] = (void **)&b->mat, size[n++] = sizeof(int32_t);
    arrays[n] = (void **)&b->node, size[n++] = sizeof(int32_t);
    for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++)
        if (k == 0 || (b->uv_mask & (1u << k)))
            arrays[n] = (void **)&b->uv[k], size[n++] = 6 * sizeof(float);
    return scn_grow_arrays(b->count, more, &b->cap, 1024, (void **const *)arrays, size, n);
}

static void tri_buf_free(tri_buf *b)
{
    free(b->pos), free(b->nrm), free(b->mat), free(b->node);
    for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++)
        free(b->uv[k]);
    memset(b, 0, sizeof *b);
}

int scn_mode_has_area(int mode)
{
    return mode == BN_GLTF_MODE_TRIANGLES || mode == BN_GLTF_MODE_TRIANGLE_STRIP || mode == BN_GLTF_MODE_TRIANGLE_FAN;
}

void scn_tri_corners(int mode, size_t t, size_t k[3])
{
    if (mode == BN_GLTF_MODE_TRIANGLES) {
        k[0] = 3 * t, k[1] = 3 * t + 1, k[2] = 3 * t + 2;
    } else if (mode == BN_GLTF_MODE_TRIANGLE_STRIP) {
        k[0] = t, k[1] = (t & 1) ? t + 2 : t + 1, k[2] = (t & 1) ? t + 1 : t + 2;
    } else {
        k[0] = 0, k[1] = t + 1, k[2] = t + 2;
    }
}

/* Read an accessor of `comps` floats per element; NULL (+ error) on failure. */
float *scn_read_floats(const scn_level *lv, int acc, int comps, size_t *count, bn_error *err)
{
    const bn_gltf_accessor *a = &lv->view->accessors[acc];
    if (a->components != comps) {
        bn_error_set(err, BN_ERR_INVALID, "%s: accessor %d has %d components, expected %d", lv->input, acc,
                     a->components, comps);
        return NULL;
    }
    size_t n;
    if (!bn_size_mul(a->count, (size_t)comps, &n)) {
        bn_error_set(err, BN_ERR_OVERFLOW, "%s: accessor %d is too large", lv->input, acc);
        return NULL;
    }
    float *out = bn_calloc_array(n ? n : 1, sizeof(float));
    if (!out) {
        bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory reading accessor %d", acc);
        return NULL;
    }
    if (bn_gltf_accessor_read_float(lv->doc, acc, out, n, err) != BN_OK) {
        free(out);
        return NULL;
    }
    *count = a->count;
    return out;
}

int scn_prim_texcoord(const bn_gltf_primitive *pr, int n)
{
    int a = pr->texcoord[n];
    if (a < 0 && n == 0)
        a = pr->texcoord0;
    if (a < 0 && n == 1)
        a = pr->texcoord1;
    return a;
}

/* 1 if the primitive is posed through bn_gltf_pose_primitive (a skin or morph targets). */
static int prim_posed(const bn_gltf_node *n, const bn_gltf_primitive *pr)
{
    return n->skin >= 0 || (pr->targets && pr->target_count > 0);
}

/* Append a primitive's triangles in world space: `world` for a plain one;
 * a skinned or morphed one (prim_posed) through bn_gltf_pose_primitive with
 * the node matrices `pose` (node_count x 16) and the default weights. */
static bn_result add_primitive(const loader *c, tri_buf *b, int node, int prim, bn_mat4d world, const double *pose,
                               int material, bn_error *err)
{
    const bn_gltf_view *v = c->lv->view;
    const bn_gltf_primitive *pr = &v->meshes[v->nodes[node].mesh].primitives[prim];
    if (pr->position < 0 || !scn_mode_has_area(pr->mode))
        return BN_OK;
    size_t nv = 0, nn = 0, nt[BN_GLTF_MAX_TEXCOORD] = {0};
    float *t[BN_GLTF_MAX_TEXCOORD] = {0};
    float *pos = scn_read_floats(c->lv, pr->position, 3, &nv, err);
    if (!pos)
        return err ? err->code : BN_ERR_INVALID;
    float *nrm = pr->normal >= 0 ? scn_read_floats(c->lv, pr->normal, 3, &nn, err) : NULL;
    uint32_t *idx = NULL;
    size_t ni = nv;
    bn_result r = BN_OK;
    if (pr->normal >= 0 && !nrm) {
        r = err ? err->code : BN_ERR_INVALID;
        goto done;
    }
    for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++) {
        int acc = scn_prim_texcoord(pr, k);
        if ((k == 0 || (b->uv_mask & (1u << k))) && acc >= 0 && !(t[k] = scn_read_floats(c->lv, acc, 2, &nt[k], err))) {
            r = err ? err->code : BN_ERR_INVALID;
            goto done;
        }
    }
    if (prim_posed(&v->nodes[node], pr)) {
        /* world-space posed positions (and normals) replace the accessor's */
        size_t cap3;
        if (!bn_size_mul(nv, 3, &cap3)) {
            r = bn_error_set(err, BN_ERR_OVERFLOW, "%s: node %d: too many vertices", c->lv->input, node);
            goto done;
        }
        if (nrm && nn != nv) { /* normals that do not match the positions: flat ones */
            free(nrm);
            nrm = NULL;
        }
        if ((r = bn_gltf_pose_primitive(c->lv->doc, node, prim, pose, NULL, 0, pos, nrm, cap3, err)) != BN_OK)
            goto done;
        world = bn_mat4_identityd();
    }
    if (pr->indices >= 0) {
        ni = v->accessors[pr->indices].count;
        idx = bn_calloc_array(ni ? ni : 1, sizeof(uint32_t));
        if (!idx) {
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
            goto done;
        }
        if ((r = bn_gltf_accessor_read_index(c->lv->doc, pr->indices, idx, ni, err)) != BN_OK)
            goto done;
    }
    size_t ntri = pr->mode == BN_GLTF_MODE_TRIANGLES ? ni / 3 : (ni >= 3 ? ni - 2 : 0);
    if (!tri_reserve(b, ntri)) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %zu triangles", b->count + ntri);
        goto done;
    }
    bn_mat4d nm; /* normals: inverse transpose of the upper 3x3 */
    if (!bn_mat4_inverse_d(world, &nm))
        nm = bn_mat4_identityd();
    for (size_t tr = 0; tr < ntri; tr++) {
        size_t k[3];
        scn_tri_corners(pr->mode, tr, k);
        uint32_t vi[3];
        int bad = 0;
        for (int j = 0; j < 3; j++) {
            vi[j] = idx ? idx[k[j]] : (uint32_t)k[j];
            bad |= vi[j] >= nv;
        }
        if (bad) {
            r = bn_error_set(err, BN_ERR_INVALID, "%s: node %d: an index points past the %zu vertices", c->lv->input, node, nv);
            goto done;
        }
        size_t o = b->count;
        float *P = b->pos + 9 * o, *N = b->nrm + 9 * o;
        for (int j = 0; j < 3; j++) {
            const float *p = pos + 3 * (size_t)vi[j];
            bn_vec3d w = bn_mat4_pointd(world, bn_v3d(p[0], p[1], p[2]));
            P[3 * j] = (float)w.x, P[3 * j + 1] = (float)w.y, P[3 * j + 2] = (float)w.z;
            if (nrm && vi[j] < nn) {
                const float *q = nrm + 3 * (size_t)vi[j];
                /* (M^-1)^T n: transpose applied by swapping the index order */
                bn_vec3d v3 = bn_v3d(nm.m[0][0] * q[0] + nm.m[0][1] * q[1] + nm.m[0][2] * q[2],
                                     nm.m[1][0] * q[0] + nm.m[1][1] * q[1] + nm.m[1][2] * q[2],
                                     nm.m[2][0] * q[0] + nm.m[2][1] * q[1] + nm.m[2][2] * q[2]);
                v3 = bn_norm3d(v3);
                N[3 * j] = (float)v3.x, N[3 * j + 1] = (float)v3.y, N[3 * j + 2] = (float)v3.z;
            } else {
                N[3 * j] = N[3 * j + 1] = N[3 * j + 2] = 0.0f; /* filled below */
            }
            for (int set = 0; set < BN_GLTF_MAX_TEXCOORD; set++) {
                if (!b->uv[set] || (set > 0 && !(b->uv_mask & (1u << set))))
                    continue;
                float *U = b->uv[set] + 6 * o;
                for (int q = 0; q < 2; q++)
                    U[2 * j + q] = t[set] && vi[j] < nt[set] ? t[set][2 * (size_t)vi[j] + q] : 0.0f;
            }
        }
        if (!nrm) {
            bn_vec3f e1 = bn_v3f(P[3] - P[0], P[4] - P[1], P[5] - P[2]), e2 = bn_v3f(P[6] - P[0], P[7] - P[1], P[8] - P[2]);
            bn_vec3f g = bn_norm3f(bn_cross3f(e1, e2));
            for (int j = 0; j < 3; j++)
                N[3 * j] = g.x, N[3 * j + 1] = g.y, N[3 * j + 2] = g.z;
        }
        int finite = 1;
        for (int q = 0; q < 9; q++)
            finite &= isfinite(P[q]) && isfinite(N[q]);
        if (!finite) {
            r = bn_error_set(err, BN_ERR_INVALID, "%s: node %d: a vertex position or normal is not finite", c->lv->input, node);
            goto done;
        }
        b->mat[o] = material;
        b->node[o] = node;
        b->count++;
    }
done:
    free(pos);
    free(nrm);
    for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++)
        free(t[k]);
    free(idx);
    return r;
}

/* ---- lights ---- */

static void add_light(scn_level *lv, int node, const bn_mat4d *world)
{
    const bn_gltf_view *v = lv->view;
    int li = v->nodes[node].light;
    if (li < 0 || (size_t)li >= v->light_count)
        return;
    const bn_gltf_light *g = &v->lights[li];
    scn_scene *s = &lv->scene;
    scn_light *nl = bn_realloc_array(s->lights, s->light_count + 1, sizeof *nl);
    if (!nl)
        return;
    s->lights = nl;
    scn_light *l = &s->lights[s->light_count++];
    memset(l, 0, sizeof *l);
    l->type = g->type == BN_LIGHT_DIRECTIONAL ? SCN_LIGHT_DIRECTIONAL : (g->type == BN_LIGHT_SPOT ? SCN_LIGHT_SPOT : SCN_LIGHT_POINT);
    bn_vec3d p = bn_mat4_pointd(*world, bn_v3d(0, 0, 0));
    bn_vec3d d = bn_norm3d(bn_mat4_dird(*world, bn_v3d(0, 0, -1)));
    l->position[0] = (float)p.x, l->position[1] = (float)p.y, l->position[2] = (float)p.z;
    l->direction[0] = (float)d.x, l->direction[1] = (float)d.y, l->direction[2] = (float)d.z;
    for (int k = 0; k < 3; k++)
        l->intensity[k] = (float)(g->color[k] * g->intensity);
    l->range = (float)g->range;
    l->cos_inner = (float)cos(g->inner_cone);
    l->cos_outer = (float)cos(g->outer_cone > 0 ? g->outer_cone : BN_PI / 4);
}


static bn_result build_emitters(scn_scene *s, bn_error *err)
{
    size_t n = 0;
    for (size_t t = 0; t < s->tri_count; t++) {
        const scn_material *m = &s->materials[s->material[t]];
        if (m->emission[0] > 0 || m->emission[1] > 0 || m->emission[2] > 0)
            n++;
    }
    if (!n)
        return BN_OK;
    s->emissive_tri = bn_calloc_array(n, sizeof(uint32_t));
    s->emissive_cdf = bn_calloc_array(n, sizeof(double));
    if (!s->emissive_tri || !s->emissive_cdf)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    double acc = 0;
    size_t k = 0;
    for (size_t t = 0; t < s->tri_count; t++) {
        const scn_material *m = &s->materials[s->material[t]];
        if (!(m->emission[0] > 0 || m->emission[1] > 0 || m->emission[2] > 0))
            continue;
        const float *p = s->position + 9 * t;
        bn_vec3d e1 = bn_v3d(p[3] - p[0], p[4] - p[1], p[5] - p[2]), e2 = bn_v3d(p[6] - p[0], p[7] - p[1], p[8] - p[2]);
        double area = 0.5 * bn_len3d(bn_cross3d(e1, e2));
        float le[3];
        for (int q = 0; q < 3; q++)
            le[q] = m->emission[q] * (m->emissive_tex >= 0 ? s->textures[m->emissive_tex].mean[q] : 1.0f);
        /* emitted flux of a Lambertian emitter: pi L A per emitting side */
        double power = BN_PI * bn_luminance_f(le) * area * (m->double_sided ? 2.0 : 1.0);
        if (!(power > 0) || !isfinite(power))
            continue; /* zero-area or black: never sampled */
        acc += power;
        s->emissive_tri[k] = (uint32_t)t;
        s->emissive_cdf[k++] = acc;
    }
    s->emissive_count = k;
    s->emissive_power = acc;
    for (size_t i = 0; i < k; i++)
        s->emissive_cdf[i] /= acc > 0 ? acc : 1;
    return BN_OK;
}

static bn_result load_sky(const scn_load_desc *d, scn_scene *s, bn_error *err)
{
    s->sky_scale = (float)(d->sky_scale > 0 ? d->sky_scale : 1.0);
    if (!d->sky)
        return BN_OK;
    bn_result r = bn_exr_read_rgb(d->sky, &s->sky, err);
    if (r != BN_OK)
        return r;
    s->has_sky = 1;
    size_t n = (size_t)s->sky.width * s->sky.height;
    s->sky_cdf = bn_calloc_array(n ? n : 1, sizeof(double));
    if (!s->sky_cdf)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for the sky");
    double acc = 0;
    for (int y = 0; y < s->sky.height; y++) {
        /* a pixel row's solid angle is proportional to cos(latitude) */
        double lat = BN_PI * (0.5 - (y + 0.5) / s->sky.height);
        double w = cos(lat);
        for (int x = 0; x < s->sky.width; x++) {
            const float *p = s->sky.rgb + 3 * ((size_t)y * s->sky.width + x);
            double l = bn_luminance_f(p);
            acc += (l > 0 && isfinite(l) ? l : 0) * w;
            s->sky_cdf[(size_t)y * s->sky.width + x] = acc;
        }
    }
    s->sky_power = acc * s->sky_scale * (4.0 * BN_PI * BN_PI / 2.0) / (double)n; /* integral of luminance over the sphere */
    for (size_t i = 0; i < n; i++)
        s->sky_cdf[i] /= acc > 0 ? acc : 1;
    return BN_OK;
}

/* The instances of every node and their rest-pose world matrices. */
static bn_result build_instances(scn_level *lv, bn_error *err)
{
    const bn_gltf_view *v = lv->view;
    size_t nn = v->node_count, total = 0;
    lv->instance_count = bn_calloc_array(nn ? nn : 1, sizeof(size_t));
    lv->instance_first = bn_calloc_array(nn ? nn : 1, sizeof(size_t));
    if (!lv->instance_count || !lv->instance_first)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    for (size_t i = 0; i < nn; i++) {
        size_t k = v->nodes[i].instance_count ? v->nodes[i].instance_count : 1;
        lv->instance_count[i] = k;
        lv->instance_first[i] = total;
        if (!bn_size_add(total, k, &total))
            return bn_error_set(err, BN_ERR_OVERFLOW, "%s: too many instances", lv->input);
    }
    lv->instance_world = bn_calloc_array(total ? total : 1, sizeof(bn_mat4d));
    if (!lv->instance_world)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %zu instances", total);
    for (size_t i = 0; i < nn; i++) {
        bn_mat4d *w = lv->instance_world + lv->instance_first[i];
        if (!v->nodes[i].instance_count) {
            w[0] = lv->world[i];
            continue;
        }
        for (size_t q = 0; q < lv->instance_count[i]; q++) {
            double m[16];
            bn_result r = bn_gltf_instance_matrix(lv->doc, (int)i, q, m, err);
            if (r != BN_OK)
                return r;
            bn_mat4d M;
            for (int c = 0; c < 4; c++)
                for (int rr = 0; rr < 4; rr++)
                    M.m[c][rr] = m[c * 4 + rr];
            w[q] = bn_mat4_muld(lv->world[i], M);
        }
    }
    return BN_OK;
}

double *scn_level_pose(const scn_level *lv)
{
    size_t nn = lv->view->node_count;
    double *p = bn_calloc_array(nn ? nn * 16 : 1, sizeof(double));
    if (!p)
        return NULL;
    for (size_t i = 0; i < nn; i++) {
        /* a node outside the default scene: its own local matrix */
        bn_mat4d m = lv->in_scene[i] ? lv->world[i] : scn_node_local(&lv->view->nodes[i]);
        for (int c = 0; c < 4; c++)
            for (int r = 0; r < 4; r++)
                p[i * 16 + (size_t)c * 4 + r] = m.m[c][r];
    }
    return p;
}

bn_result scn_level_load(const scn_load_desc *d, scn_level *lv, bn_error *err)
{
    memset(lv, 0, sizeof *lv);
    lv->input = d->input;
    bn_gltf_load_options lo;
    memset(&lo, 0, sizeof lo);
    lo.allow_outside_uris = d->allow_outside_uris;
    lo.max_memory = d->max_memory;
    lo.warn = gltf_warn;
    lo.warn_user = (void *)d;
    /* only a file that `burnish validate` passes is loaded (docs/conventions.md §4) */
    bn_validate_options vo = {.allow_outside_uris = d->allow_outside_uris, .max_memory = d->max_memory};
    bn_result r = bn_validate_gate(d->input, &vo, err);
    if (r != BN_OK)
        return r;
    r = bn_gltf_load(d->input, &lo, &lv->doc, err);
    if (r != BN_OK)
        return r;
    lv->view = bn_gltf_get_view(lv->doc);
    const bn_gltf_view *v = lv->view;
    if ((r = bn_ext_read(v, NULL, &lv->ext, err)) != BN_OK)
        return r;
    scn_texture_init();
    size_t nn = v->node_count;
    lv->world = bn_calloc_array(nn ? nn : 1, sizeof *lv->world);
    lv->parent = bn_calloc_array(nn ? nn : 1, sizeof(int));
    lv->in_scene = bn_calloc_array(nn ? nn : 1, 1);
    lv->node_is_dynamic = bn_calloc_array(nn ? nn : 1, 1);
    if (!lv->world || !lv->parent || !lv->in_scene || !lv->node_is_dynamic)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    int *queue = bn_calloc_array(nn ? nn : 1, sizeof *queue);
    lv->order = bn_calloc_array(nn ? nn : 1, sizeof *lv->order);
    if (!queue || !lv->order) {
        free(queue);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    /* every node's parent: the loader refused a second parent and any cycle
     * (gltf_load_check.cpp, check_references), so the first is the one */
    for (size_t i = 0; i < nn; i++)
        lv->parent[i] = -1;
    for (size_t i = 0; i < nn; i++)
        for (size_t k = 0; k < v->nodes[i].child_count; k++) {
            int ch = v->nodes[i].children[k];
            if (ch >= 0 && (size_t)ch < nn && (size_t)ch != i && lv->parent[ch] < 0)
                lv->parent[ch] = (int)i;
        }
    int scene = v->default_scene >= 0 ? v->default_scene : (v->scene_count ? 0 : -1);
    if (scene >= 0)
        walk_scene(lv, scene);
    /* dynamic marks: extension flag, animation targets, the selectors */
    for (size_t i = 0; i < nn; i++)
        if (lv->ext->nodes[i].dynamic)
            lv->node_is_dynamic[i] = 1;
    if ((r = apply_selectors(d, lv, err)) != BN_OK) {
        free(queue);
        return r;
    }
    for (size_t a = 0; a < v->animation_count; a++)
        for (size_t k = 0; k < v->animations[a].channel_count; k++) {
            int tn = v->animations[a].channels[k].node;
            if (tn >= 0 && (size_t)tn < nn)
                lv->node_is_dynamic[tn] = 1;
        }
    /* to descendants, and to a skinned node from its skin's joints: a mesh
     * a dynamic joint deforms moves with it */
    r = propagate_dynamic(lv, queue, err);
    free(queue);
    if (r != BN_OK)
        return r;
    /* materials: one scene material per glTF material, plus the default (last) */
    loader c = {d, lv};
    scn_scene *s = &lv->scene;
    s->materials = bn_calloc_array(v->material_count + 1, sizeof *s->materials);
    if (!s->materials)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    s->material_count = v->material_count + 1;
    for (size_t m = 0; m < v->material_count; m++)
        material_from_gltf(&c, (int)m, &s->materials[m]);
    material_from_gltf(&c, -1, &s->materials[v->material_count]);
    if ((r = build_instances(lv, err)) != BN_OK)
        return r;
    /* flatten the static scene: every instance of every static mesh node */
    tri_buf b;
    memset(&b, 0, sizeof b);
    for (size_t m = 0; m < s->material_count; m++) {
        const scn_material *sm = &s->materials[m];
        b.uv_mask |= (sm->base_tex >= 0 ? 1u << sm->base_uv : 0u) | (sm->mr_tex >= 0 ? 1u << sm->mr_uv : 0u) |
                     (sm->emissive_tex >= 0 ? 1u << sm->emissive_uv : 0u);
    }
    b.uv_mask &= ~1u;
    double *pose = NULL;
    for (size_t i = 0; i < nn && r == BN_OK; i++) {
        if (!lv->in_scene[i])
            continue;
        const bn_gltf_node *n = &v->nodes[i];
        if (!lv->node_is_dynamic[i])
            add_light(lv, (int)i, &lv->world[i]);
        if (n->mesh < 0 || (size_t)n->mesh >= v->mesh_count)
            continue;
        if (lv->node_is_dynamic[i] && n->light >= 0)
            add_light(lv, (int)i, &lv->world[i]); /* as before: a dynamic mesh node's light stays in the scene */
        const bn_gltf_mesh *mesh = &v->meshes[n->mesh];
        for (size_t p = 0; p < mesh->primitive_count; p++) {
            int mode = mesh->primitives[p].mode;
            lv->skipped_points += mode == BN_GLTF_MODE_POINTS;
            lv->skipped_lines += mode >= 1 && mode <= 3;
        }
        if (lv->node_is_dynamic[i])
            continue;
        for (size_t q = 0; q < lv->instance_count[i] && r == BN_OK; q++) {
            const bn_mat4d *iw = &lv->instance_world[lv->instance_first[i] + q];
            for (size_t p = 0; p < mesh->primitive_count && r == BN_OK; p++) {
                int mat = mesh->primitives[p].material;
                int bm = (mat >= 0 && (size_t)mat < v->material_count) ? mat : (int)v->material_count;
                if (prim_posed(n, &mesh->primitives[p]) && !pose && !(pose = scn_level_pose(lv))) {
                    r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
                    break;
                }
                double saved[16];
                if (pose) { /* the instance's matrix stands in for the node's */
                    memcpy(saved, pose + 16 * i, sizeof saved);
                    for (int cc = 0; cc < 4; cc++)
                        for (int rr = 0; rr < 4; rr++)
                            pose[16 * i + (size_t)cc * 4 + rr] = iw->m[cc][rr];
                }
                r = add_primitive(&c, &b, (int)i, (int)p, *iw, pose, bm, err);
                if (pose)
                    memcpy(pose + 16 * i, saved, sizeof saved);
            }
        }
    }
    free(pose);
    if (r != BN_OK) {
        tri_buf_free(&b);
        return r;
    }
    if (lv->skipped_points)
        scn_log(d->log, d->user, 0, "note: %zu POINTS primitive%s carry no area: not in the static scene", lv->skipped_points,
                lv->skipped_points == 1 ? "" : "s");
    if (lv->skipped_lines)
        scn_log(d->log, d->user, 0, "note: %zu LINES/LINE_LOOP/LINE_STRIP primitive%s carry no area: not in the static scene",
                lv->skipped_lines, lv->skipped_lines == 1 ? "" : "s");
    s->tri_count = b.count;
    s->position = b.pos;
    s->normal = b.nrm;
    s->uv0 = b.uv[0];
    for (int k = 1; k < BN_GLTF_MAX_TEXCOORD; k++)
        s->uvn[k] = b.uv[k];
    s->material = b.mat;
    s->node = b.node;
    for (int k = 0; k < 3; k++) {
        s->bounds_min[k] = INFINITY;
        s->bounds_max[k] = -INFINITY;
    }
    for (size_t q = 0; q < s->tri_count * 3; q++)
        for (int k = 0; k < 3; k++) {
            double x = s->position[3 * q + k];
            s->bounds_min[k] = fmin(s->bounds_min[k], x);
            s->bounds_max[k] = fmax(s->bounds_max[k], x);
        }
    if (!s->tri_count)
        for (int k = 0; k < 3; k++)
            s->bounds_min[k] = s->bounds_max[k] = 0.0;
    s->diagonal = bn_len3d(bn_v3d(s->bounds_max[0] - s->bounds_min[0], s->bounds_max[1] - s->bounds_min[1],
                                  s->bounds_max[2] - s->bounds_min[2]));
    if ((r = build_emitters(s, err)) != BN_OK || (r = load_sky(d, s, err)) != BN_OK)
        return r;
    return BN_OK;
}

void scn_scene_free(scn_scene *s)
{
    scn_trace_free(s);
    free(s->position);
    free(s->normal);
    free(s->uv0);
    for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++)
        free(s->uvn[k]);
    free(s->material);
    free(s->node);
    free(s->materials);
    free(s->textures);
    free(s->lights);
    free(s->emissive_tri);
    free(s->emissive_cdf);
    bn_image_rgbf_free(&s->sky);
    free(s->sky_cdf);
    memset(s, 0, sizeof *s);
}

void scn_level_free(scn_level *lv)
{
    scn_scene_free(&lv->scene);
    free(lv->node_is_dynamic);
    free(lv->in_scene);
    free(lv->parent);
    free(lv->order);
    free(lv->world);
    free(lv->instance_count);
    free(lv->instance_first);
    free(lv->instance_world);
    free(lv->selector_matches);
    bn_ext_doc_free(lv->ext);
    bn_gltf_free(lv->doc);
    memset(lv, 0, sizeof *lv);
}
