/* rt_asset_scene.c: the asset's scene: the animation sampler (glTF 2.0
 * Appendix C), node transforms and world matrices, the loader's stages for
 * nodes (hierarchy, BURNISH_metals node blocks, animations, the default
 * scene, dynamic flags and probe assignment), lights and cameras, the draw
 * list with each draw's shading kind, and the node queries (world matrix,
 * subtree bounds).
 *
 * Normative: spec/BURNISH_metals/README.md#dynamic-nodes-and-probe-assignment,
 * #fallback-rules; glTF 2.0 (Appendix C for the animation splines).
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_ext.h"
#include "bn/bn_gltf.h"
#include "bn/bn_json.h"
#include "bn/bn_math.h"
#include "rt_asset.h"
#include "rt_asset_load.h"

enum { RT_MAX_NODES = 1 << 20 };

/* ---- >>animation ---- */

void rt_quat_slerp(const double a[4], const double b[4], double u, double out[4])
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    double s = 1.0;
    if (d < 0.0) { /* q and -q are one rotation: take the shorter arc */
        d = -d;
        s = -1.0;
    }
    double wa, wb;
    if (d > 0.9995) { /* nearly parallel: lerp (then normalize) avoids 0/0 */
        wa = 1.0 - u;
        wb = u;
    } else {
        double th = acos(d), sn = sin(th);
        wa = sin((1.0 - u) * th) / sn;
        wb = sin(u * th) / sn;
    }
    double l = 0.0;
    for (int i = 0; i < 4; i++) {
        out[i] = wa * a[i] + wb * s * b[i];
        l += out[i] * out[i];
    }
    l = sqrt(l);
    for (int i = 0; i < 4; i++)
        out[i] = l > 0.0 ? out[i] / l : (i == 3 ? 1.0 : 0.0);
}

static void normalize4(double q[4])
{
    double l = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int i = 0; i < 4; i++)
        q[i] = l > 0.0 ? q[i] / l : (i == 3 ? 1.0 : 0.0);
}

void rt_anim_sample(const rt_anim_channel *c, double t, double out[4])
{
    int n = c->count, m = c->comps;
    int cubic = c->interp == RT_INTERP_CUBICSPLINE;
    int stride = cubic ? 3 * m : m, voff = cubic ? m : 0; /* the value within a key */
    for (int i = 0; i < 4; i++)
        out[i] = i == 3 ? 1.0 : 0.0;
    if (n <= 0)
        return;
    if (!(t > c->times[0]) || n == 1) { /* before the first key (or NaN t) */
        for (int i = 0; i < m; i++)
            out[i] = c->values[voff + i];
        if (c->path == RT_PATH_ROTATION)
            normalize4(out);
        return;
    }
    if (t >= c->times[n - 1]) {
        for (int i = 0; i < m; i++)
            out[i] = c->values[(size_t)(n - 1) * (size_t)stride + (size_t)voff + (size_t)i];
        if (c->path == RT_PATH_ROTATION)
            normalize4(out);
        return;
    }
    /* the last key k with times[k] <= t (binary search; times increase) */
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (c->times[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    int k = lo;
    double t0 = c->times[k], t1 = c->times[k + 1], td = t1 - t0;
    double u = td > 0.0 ? (t - t0) / td : 0.0;
    const float *k0 = c->values + (size_t)k * (size_t)stride, *k1 = k0 + stride;
    if (c->interp == RT_INTERP_STEP) {
        for (int i = 0; i < m; i++)
            out[i] = k0[i];
    } else if (!cubic) {
        if (c->path == RT_PATH_ROTATION) {
            double a[4] = {k0[0], k0[1], k0[2], k0[3]}, b[4] = {k1[0], k1[1], k1[2], k1[3]};
            rt_quat_slerp(a, b, u, out);
            return;
        }
        for (int i = 0; i < m; i++)
            out[i] = (1.0 - u) * k0[i] + u * k1[i];
    } else {
        double u2 = u * u, u3 = u2 * u;
        double h00 = 2.0 * u3 - 3.0 * u2 + 1.0, h10 = u3 - 2.0 * u2 + u;
        double h01 = -2.0 * u3 + 3.0 * u2, h11 = u3 - u2;
        for (int i = 0; i < m; i++) {
            double v0 = k0[m + i], b0 = k0[2 * m + i]; /* value, out-tangent of key k */
            double a1 = k1[i], v1 = k1[m + i];        /* in-tangent, value of key k + 1 */
            out[i] = h00 * v0 + h10 * td * b0 + h01 * v1 + h11 * td * a1;
        }
    }
    if (c->path == RT_PATH_ROTATION)
        normalize4(out);
}

void rt_anim_sample_weights(const rt_weight_channel *c, double t, double *out)
{
    int n = c->count, m = c->comps;
    int cubic = c->interp == RT_INTERP_CUBICSPLINE;
    size_t stride = (size_t)(cubic ? 3 * m : m), voff = (size_t)(cubic ? m : 0);
    for (int i = 0; i < m; i++)
        out[i] = 0.0;
    if (n <= 0)
        return;
    if (!(t > c->times[0]) || n == 1) {
        for (int i = 0; i < m; i++)
            out[i] = c->values[voff + (size_t)i];
        return;
    }
    if (t >= c->times[n - 1]) {
        for (int i = 0; i < m; i++)
            out[i] = c->values[(size_t)(n - 1) * stride + voff + (size_t)i];
        return;
    }
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (c->times[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    double t0 = c->times[lo], t1 = c->times[lo + 1], td = t1 - t0;
    double u = td > 0.0 ? (t - t0) / td : 0.0;
    const float *k0 = c->values + (size_t)lo * stride, *k1 = k0 + stride;
    for (int i = 0; i < m; i++) {
        if (c->interp == RT_INTERP_STEP) {
            out[i] = k0[i];
        } else if (!cubic) {
            out[i] = (1.0 - u) * k0[i] + u * k1[i];
        } else {
            double u2 = u * u, u3 = u2 * u;
            out[i] = (2.0 * u3 - 3.0 * u2 + 1.0) * k0[m + i] + (u3 - 2.0 * u2 + u) * td * k0[2 * m + i] +
                     (-2.0 * u3 + 3.0 * u2) * k1[m + i] + (u3 - u2) * td * k1[i];
        }
    }
}

void rt_node_weights(const bn_rt_asset *a, int node, double t, int animate, double *out)
{
    const rt_node *nd = &a->nodes[node];
    for (int i = 0; i < nd->weight_count; i++)
        out[i] = nd->weights[i];
    if (!animate || !nd->weights_animated)
        return;
    for (int q = 0; q < nd->wchan_count; q++) {
        const rt_weight_channel *c = &a->wchannels[a->node_wchan[nd->wchan_first + q]];
        if (c->node != node || c->comps != nd->weight_count)
            continue;
        rt_anim_sample_weights(c, t, out);
    }
}

/* ---- >>scene ---- */

static void mat4_from_array(const double *a, bn_mat4d *m)
{
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++)
            m->m[c][r] = a[c * 4 + r];
}

/* Local matrix of node i at time t: its TRS with the animated parts
 * replaced (a node with a matrix is never animated: glTF 2.0 3.7.3.2). */
static bn_mat4d node_local_at(const bn_rt_asset *a, int i, double t, int animate)
{
    const rt_node *n = &a->nodes[i];
    bn_mat4d m;
    if (n->has_matrix) {
        mat4_from_array(n->matrix, &m);
        return m;
    }
    double tr[3] = {n->t[0], n->t[1], n->t[2]}, r[4] = {n->r[0], n->r[1], n->r[2], n->r[3]},
           s[3] = {n->s[0], n->s[1], n->s[2]};
    if (n->animated && animate)
        for (int q = 0; q < n->chan_count; q++) { /* its own channels only: linear per frame */
            const rt_anim_channel *c = &a->channels[a->node_chan[n->chan_first + q]];
            if (c->node != i)
                continue;
            double v[4];
            rt_anim_sample(c, t, v);
            if (c->path == RT_PATH_TRANSLATION)
                memcpy(tr, v, sizeof tr);
            else if (c->path == RT_PATH_ROTATION)
                memcpy(r, v, sizeof r);
            else
                memcpy(s, v, sizeof s);
        }
    normalize4(r);
    return bn_mat4_trsd(tr, r, s);
}

static void world_at(const bn_rt_asset *a, double t, int animate, double *world);

void rt_asset_world(const bn_rt_asset *a, double t, double *world) { world_at(a, t, 1, world); }
void rt_asset_world_rest(const bn_rt_asset *a, double *world) { world_at(a, 0.0, 0, world); }

void rt_draw_world(const bn_rt_asset *a, const rt_draw *d, const double *world, double out[16])
{
    const double *w = world + (size_t)d->node * 16;
    const rt_node *nd = &a->nodes[d->node];
    if (d->posed) { /* posed vertices are in world space already */
        for (int k = 0; k < 16; k++)
            out[k] = k % 5 == 0 ? 1.0 : 0.0;
        return;
    }
    if (d->instance < 0 || d->instance >= nd->inst_count) {
        memcpy(out, w, 16 * sizeof *out);
        return;
    }
    const double *l = nd->inst + (size_t)d->instance * 16;
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += w[k * 4 + r] * l[c * 4 + k];
            out[c * 4 + r] = s;
        }
}

/* world[i] = world[parent] * local(i) when the parent is done (else the
 * local matrix: a root); marks i done. */
static void world_of_node(const bn_rt_asset *a, double t, int animate, int i, char *done, double *world)
{
    bn_mat4d l = node_local_at(a, i, t, animate), w;
    int p = a->nodes[i].parent;
    if (p >= 0 && done && done[p]) {
        bn_mat4d pm;
        mat4_from_array(world + (size_t)p * 16, &pm);
        w = bn_mat4_muld(pm, l);
    } else {
        w = l;
    }
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++)
            world[(size_t)i * 16 + (size_t)(c * 4 + r)] = w.m[c][r];
    if (done)
        done[i] = 1;
}

static void world_at(const bn_rt_asset *a, double t, int animate, double *world)
{
    /* order lists the scene's nodes parents first; nodes outside the scene
     * are computed after, by walking up (rare: only for queries). */
    char *done = calloc((size_t)a->node_count + 1, 1);
    for (int k = 0; k < a->order_count; k++) {
        world_of_node(a, t, animate, a->order[k], done, world);
    }
    /* the rest: walk up from each to a node already done (or a root),
     * keeping the path, then compute it downwards: each node once */
    int *path = done ? malloc((size_t)(a->node_count > 0 ? a->node_count : 1) * sizeof *path) : NULL;
    for (int i = 0; i < a->node_count; i++) {
        if (done && done[i])
            continue;
        if (!path) { /* out of memory: each node on its own, walking up */
            bn_mat4d w = node_local_at(a, i, t, animate);
            int p = a->nodes[i].parent, guard = 0;
            while (p >= 0 && guard++ < a->node_count) {
                w = bn_mat4_muld(node_local_at(a, p, t, animate), w);
                p = a->nodes[p].parent;
            }
            for (int c = 0; c < 4; c++)
                for (int r = 0; r < 4; r++)
                    world[(size_t)i * 16 + (size_t)(c * 4 + r)] = w.m[c][r];
            continue;
        }
        int np = 0;
        for (int n = i; n >= 0 && !done[n] && np < a->node_count; n = a->nodes[n].parent)
            path[np++] = n;
        while (np > 0)
            world_of_node(a, t, animate, path[--np], done, world);
    }
    free(path);
    free(done);
}

/* ---- >>nodes, animations ---- */

enum { RT_MAX_INSTANCES = 1 << 20, RT_MAX_WEIGHTS = 1 << 10 };

/* EXT_mesh_gpu_instancing: each instance's local matrix, and the probe of
 * each from BURNISH_metals node.instanceProbes (written by the baker; an
 * entry that is not a probe index is -1: the node's probe). */
static bn_result load_instances(rt_loader *L, int i, rt_node *d, bn_error *err)
{
    const bn_gltf_node *g = &L->v->nodes[i];
    if (g->instance_count == 0 || d->mesh < 0)
        return BN_OK;
    if (g->instance_count > RT_MAX_INSTANCES)
        return bn_error_set(err, BN_ERR_INVALID, "%s: /nodes/%d/extensions/EXT_mesh_gpu_instancing: %zu instances (at most %d)",
                            L->file, i, g->instance_count, RT_MAX_INSTANCES);
    size_t n = g->instance_count;
    d->inst = malloc(n * 16 * sizeof *d->inst);
    d->inst_probe = malloc(n * sizeof *d->inst_probe);
    if (!d->inst || !d->inst_probe)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    for (size_t k = 0; k < n; k++) {
        bn_result r = bn_gltf_instance_matrix(L->doc, i, k, d->inst + k * 16, err);
        if (r != BN_OK)
            return r;
        for (int c = 0; c < 16; c++)
            if (!isfinite(d->inst[k * 16 + (size_t)c]))
                return bn_error_set(err, BN_ERR_INVALID, "%s: /nodes/%d/extensions/EXT_mesh_gpu_instancing: instance %zu is not finite",
                                    L->file, i, k);
        d->inst_probe[k] = -1;
    }
    d->inst_count = (int)n;
    if (!g->extensions_json)
        return BN_OK;
    bn_json *j = NULL;
    bn_error e2 = {0};
    if (bn_json_parse(g->extensions_json, strlen(g->extensions_json), L->file, &j, &e2) != BN_OK)
        return BN_OK; /* the validator reports malformed extension JSON */
    const bn_json *ip = bn_json_get(bn_json_get(j, BN_EXT_NAME), "instanceProbes");
    if (ip && bn_json_is(ip, BN_JSON_ARRAY)) {
        size_t m = bn_json_count(ip);
        if (m != n)
            rt_load_warn(L, BN_RT_WARN_EXTENSION_INVALID,
                         "node %d (%s): BURNISH_metals instanceProbes has %zu entries for %zu instances: the node's probe for the rest",
                         i, d->name, m, n);
        for (size_t k = 0; k < m && k < n; k++) {
            double x = bn_json_number_or(bn_json_at(ip, k), -1.0);
            d->inst_probe[k] = x >= 0.0 && x < (double)L->a->probe_count && x == floor(x) ? (int)x : -1;
        }
    }
    bn_json_free(j);
    return BN_OK;
}

/* The node's morph weights: node.weights, else mesh.weights, else zeros,
 * as many as the mesh's primitives have targets. */
static bn_result load_node_weights(rt_loader *L, int i, rt_node *d, bn_error *err)
{
    const bn_gltf_view *v = L->v;
    if (d->mesh < 0)
        return BN_OK;
    const bn_gltf_mesh *me = &v->meshes[d->mesh];
    size_t nt = 0;
    for (size_t k = 0; k < me->primitive_count; k++)
        nt = me->primitives[k].target_count > nt ? me->primitives[k].target_count : nt;
    if (nt == 0)
        return BN_OK;
    if (nt > RT_MAX_WEIGHTS)
        return bn_error_set(err, BN_ERR_INVALID, "%s: /meshes/%d: %zu morph targets (at most %d)", L->file, d->mesh, nt,
                            RT_MAX_WEIGHTS);
    d->weights = calloc(nt, sizeof *d->weights);
    if (!d->weights)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    d->weight_count = (int)nt;
    const double *src = v->nodes[i].weights ? v->nodes[i].weights : me->weights;
    size_t ns = v->nodes[i].weights ? v->nodes[i].weight_count : me->weight_count;
    for (size_t k = 0; src && k < ns && k < nt; k++)
        d->weights[k] = isfinite(src[k]) ? src[k] : 0.0;
    return BN_OK;
}

/* A "weights" channel of animation k: the target node's weight count values per key. */
static bn_result load_weight_channel(rt_loader *L, size_t k, size_t ci, bn_error *err)
{
    bn_rt_asset *a = L->a;
    const bn_gltf_animation *an = &L->v->animations[k];
    const bn_gltf_anim_channel *ch = &an->channels[ci];
    if (ch->node < 0 || ch->node >= a->node_count || ch->sampler < 0 || (size_t)ch->sampler >= an->sampler_count)
        return BN_OK;
    rt_node *nd = &a->nodes[ch->node];
    if (nd->weight_count == 0) {
        rt_load_warn(L, BN_RT_WARN_GLTF, "animation %zu channel %zu: weights of node %d, whose mesh has no morph targets: ignored",
                     k, ci, ch->node);
        return BN_OK;
    }
    const bn_gltf_anim_sampler *sm = &an->samplers[ch->sampler];
    rt_weight_channel c;
    memset(&c, 0, sizeof c);
    c.node = ch->node;
    c.comps = nd->weight_count;
    c.interp = sm->interpolation == BN_INTERP_STEP          ? RT_INTERP_STEP
               : sm->interpolation == BN_INTERP_CUBICSPLINE ? RT_INTERP_CUBICSPLINE
                                                            : RT_INTERP_LINEAR;
    size_t nt = 0, nv = 0;
    bn_result r = rt_load_floats(L, sm->input, 1, &c.times, &nt, err);
    if (r == BN_OK)
        r = rt_load_floats(L, sm->output, 1, &c.values, &nv, err);
    if (r != BN_OK) {
        free(c.times);
        free(c.values);
        return r;
    }
    size_t want = (c.interp == RT_INTERP_CUBICSPLINE ? 3 : 1) * nt * (size_t)c.comps;
    int sorted = 1;
    for (size_t t = 1; t < nt; t++)
        sorted &= c.times[t] > c.times[t - 1];
    if (nt < 1 || nv != want || !sorted || nt > INT32_MAX) {
        rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "animation %zu channel %zu: %zu keys, %zu weights for %d targets%s: ignored", k,
                     ci, nt, nv, c.comps, sorted ? "" : ", times not increasing");
        free(c.times);
        free(c.values);
        return BN_OK;
    }
    rt_weight_channel *w = realloc(a->wchannels, (size_t)(a->wchannel_count + 1) * sizeof *w);
    if (!w) {
        free(c.times);
        free(c.values);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    }
    a->wchannels = w;
    c.count = (int)nt;
    a->wchannels[a->wchannel_count++] = c;
    nd->weights_animated = 1;
    nd->animated = 1; /* a channel targets it: dynamic (spec #dynamic-nodes-and-probe-assignment) */
    if (c.times[nt - 1] > a->info.duration)
        a->info.duration = c.times[nt - 1];
    return BN_OK;
}

/* The root joint of a skin: skin.skeleton, else the first joint whose
 * parent is not a joint of the skin; -1 when none. mark: node_count bytes,
 * all 0, left so (the joints are marked and unmarked: linear in them). */
static int skin_root(const bn_rt_asset *a, const bn_gltf_skin *sk, char *mark)
{
    if (sk->skeleton >= 0 && sk->skeleton < a->node_count)
        return sk->skeleton;
    for (size_t j = 0; j < sk->joint_count; j++)
        if (sk->joints[j] >= 0 && sk->joints[j] < a->node_count)
            mark[sk->joints[j]] = 1;
    int root = -1;
    for (size_t j = 0; j < sk->joint_count && root < 0; j++) {
        int jn = sk->joints[j];
        if (jn < 0 || jn >= a->node_count)
            continue;
        int p = a->nodes[jn].parent;
        if (p < 0 || !mark[p])
            root = jn;
    }
    for (size_t j = 0; j < sk->joint_count; j++)
        if (sk->joints[j] >= 0 && sk->joints[j] < a->node_count)
            mark[sk->joints[j]] = 0;
    return root;
}

/* The indices 0..count-1 grouped by node_of[k] (a counting sort: each
 * node's in their order): idx[first[i] .. first[i] + cnt[i]] for node i; a
 * node_of outside 0..n-1 is left out. Returns idx (malloc), NULL when out of
 * memory. */
static int *group_by_node(int n, int count, const int *node_of, int *first, int *cnt)
{
    int *idx = malloc((size_t)(count ? count : 1) * sizeof *idx);
    if (!idx)
        return NULL;
    memset(cnt, 0, (size_t)n * sizeof *cnt);
    for (int k = 0; k < count; k++)
        if (node_of[k] >= 0 && node_of[k] < n)
            cnt[node_of[k]]++;
    for (int i = 0, run = 0; i < n; i++) {
        first[i] = run;
        run += cnt[i];
        cnt[i] = 0;
    }
    for (int k = 0; k < count; k++)
        if (node_of[k] >= 0 && node_of[k] < n)
            idx[first[node_of[k]] + cnt[node_of[k]]++] = k;
    return idx;
}

/* a->node_chan and a->node_wchan, and each node's rows of them. */
static bn_result index_channels(rt_loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    int n = a->node_count, m = a->channel_count > a->wchannel_count ? a->channel_count : a->wchannel_count;
    int *first = malloc((size_t)(n ? n : 1) * sizeof *first), *cnt = malloc((size_t)(n ? n : 1) * sizeof *cnt);
    int *node_of = malloc((size_t)(m ? m : 1) * sizeof *node_of);
    bn_result r = BN_OK;
    if (first && cnt && node_of) {
        for (int k = 0; k < a->channel_count; k++)
            node_of[k] = a->channels[k].node;
        a->node_chan = group_by_node(n, a->channel_count, node_of, first, cnt);
        for (int i = 0; i < n; i++) {
            a->nodes[i].chan_first = first[i];
            a->nodes[i].chan_count = cnt[i];
        }
        for (int k = 0; k < a->wchannel_count; k++)
            node_of[k] = a->wchannels[k].node;
        a->node_wchan = group_by_node(n, a->wchannel_count, node_of, first, cnt);
        for (int i = 0; i < n; i++) {
            a->nodes[i].wchan_first = first[i];
            a->nodes[i].wchan_count = cnt[i];
        }
    }
    if (!first || !cnt || !node_of || !a->node_chan || !a->node_wchan)
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    free(first);
    free(cnt);
    free(node_of);
    return r;
}

bn_result rt_load_nodes(rt_loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    const bn_gltf_view *v = L->v;
    if (v->node_count > RT_MAX_NODES)
        return bn_error_set(err, BN_ERR_INVALID, "%s: %zu nodes (at most %d)", L->file, v->node_count, RT_MAX_NODES);
    int n = (int)v->node_count;
    a->nodes = calloc((size_t)(n ? n : 1), sizeof *a->nodes);
    a->order = calloc((size_t)(n ? n : 1), sizeof *a->order);
    if (!a->nodes || !a->order)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    a->node_count = n;
    for (int i = 0; i < n; i++) {
        const bn_gltf_node *g = &v->nodes[i];
        rt_node *d = &a->nodes[i];
        d->name = rt_dup_str(g->name);
        if (!d->name)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
        d->parent = -1;
        d->mesh = g->mesh >= 0 && (size_t)g->mesh < v->mesh_count ? g->mesh : -1;
        d->camera = g->camera >= 0 && (size_t)g->camera < v->camera_count ? g->camera : -1;
        d->light = g->light >= 0 && (size_t)g->light < v->light_count ? g->light : -1;
        d->has_matrix = g->has_matrix;
        memcpy(d->matrix, g->matrix, sizeof d->matrix);
        memcpy(d->t, g->translation, sizeof d->t);
        memcpy(d->r, g->rotation, sizeof d->r);
        memcpy(d->s, g->scale, sizeof d->s);
        d->probe_own = -1;
        d->probe = -1;
        d->skin = g->skin >= 0 && (size_t)g->skin < v->skin_count && d->mesh >= 0 ? g->skin : -1;
        d->skeleton_root = -1;
        if (d->skin >= 0)
            L->skinned_mesh[d->mesh] = 1;
        bn_result ri = load_instances(L, i, d, err);
        if (ri == BN_OK)
            ri = load_node_weights(L, i, d, err);
        if (ri != BN_OK)
            return ri;
        const bn_ext_node *en = &L->ext->nodes[i];
        if (en->present || L->diag_node[i]) { /* a member that is not an object is an error */
            a->info.has_extension = 1;
            if (L->ext_ok) {
                if (L->diag_node[i])
                    rt_load_warn(L, BN_RT_WARN_EXTENSION_INVALID, "node %d (%s): BURNISH_metals: %s", i, d->name,
                                 L->diag_node[i]);
                d->dynamic = en->dynamic;
                d->probe_own = en->probe;
            }
        }
    }
    /* parents: the loader refused a second parent and any cycle
     * (gltf_load_check.cpp, check_references, in linear time), so each
     * child's one parent is taken as it is (no walk up per child) */
    for (int i = 0; i < n; i++)
        for (size_t k = 0; k < v->nodes[i].child_count; k++) {
            int c = v->nodes[i].children[k];
            if (c < 0 || c >= n || c == i || a->nodes[c].parent >= 0)
                continue;
            a->nodes[c].parent = i;
        }
    /* animations: channels with their sampler data */
    size_t nch = 0;
    for (size_t k = 0; k < v->animation_count; k++)
        nch += v->animations[k].channel_count;
    a->channels = calloc(nch ? nch : 1, sizeof *a->channels);
    if (!a->channels)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    a->animation_count = (int)v->animation_count;
    for (size_t k = 0; k < v->animation_count; k++) {
        const bn_gltf_animation *an = &v->animations[k];
        for (size_t ci = 0; ci < an->channel_count; ci++) {
            const bn_gltf_anim_channel *ch = &an->channels[ci];
            if (ch->path == BN_ANIM_WEIGHTS) {
                bn_result rw = load_weight_channel(L, k, ci, err);
                if (rw != BN_OK)
                    return rw;
                continue;
            }
            if (ch->node < 0 || ch->node >= n || ch->sampler < 0 || (size_t)ch->sampler >= an->sampler_count)
                continue;
            if (a->nodes[ch->node].has_matrix) {
                rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "animation %zu targets node %d, which has a matrix: ignored", k, ch->node);
                continue;
            }
            const bn_gltf_anim_sampler *sm = &an->samplers[ch->sampler];
            rt_anim_channel *c = &a->channels[a->channel_count];
            memset(c, 0, sizeof *c);
            c->node = ch->node;
            c->path = ch->path == BN_ANIM_TRANSLATION ? RT_PATH_TRANSLATION
                      : ch->path == BN_ANIM_ROTATION  ? RT_PATH_ROTATION
                                                      : RT_PATH_SCALE;
            c->interp = sm->interpolation == BN_INTERP_STEP          ? RT_INTERP_STEP
                        : sm->interpolation == BN_INTERP_CUBICSPLINE ? RT_INTERP_CUBICSPLINE
                                                                     : RT_INTERP_LINEAR;
            c->comps = c->path == RT_PATH_ROTATION ? 4 : 3;
            size_t nt = 0, nv = 0;
            bn_result r = rt_load_floats(L, sm->input, 1, &c->times, &nt, err);
            if (r == BN_OK)
                r = rt_load_floats(L, sm->output, c->comps, &c->values, &nv, err);
            if (r != BN_OK) {
                free(c->times);
                free(c->values);
                return r;
            }
            size_t want = c->interp == RT_INTERP_CUBICSPLINE ? 3 * nt : nt;
            int sorted = 1;
            for (size_t t = 1; t < nt; t++)
                sorted &= c->times[t] > c->times[t - 1];
            if (nt < 1 || nv != want || !sorted || nt > INT32_MAX) {
                rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "animation %zu channel %zu: %zu keys, %zu values%s: ignored", k, ci, nt,
                      nv, sorted ? "" : ", times not increasing");
                free(c->times);
                free(c->values);
                continue;
            }
            c->count = (int)nt;
            a->nodes[ch->node].animated = 1;
            if (c->times[nt - 1] > a->info.duration)
                a->info.duration = c->times[nt - 1];
            a->channel_count++;
        }
    }
    /* the default scene, parents before children (breadth first) */
    int scene = v->default_scene >= 0 ? v->default_scene : 0;
    int head = 0;
    if ((size_t)scene < v->scene_count) {
        const bn_gltf_scene *sc = &v->scenes[scene];
        for (size_t k = 0; k < sc->node_count; k++) {
            int r = sc->nodes[k];
            if (r >= 0 && r < n && a->nodes[r].parent < 0 && !a->nodes[r].in_scene) {
                a->nodes[r].in_scene = 1;
                a->order[a->order_count++] = r;
            }
        }
    } else { /* no scenes: every root */
        for (int i = 0; i < n; i++)
            if (a->nodes[i].parent < 0) {
                a->nodes[i].in_scene = 1;
                a->order[a->order_count++] = i;
            }
    }
    while (head < a->order_count) {
        int p = a->order[head++];
        for (size_t k = 0; k < v->nodes[p].child_count; k++) {
            int c = v->nodes[p].children[k];
            if (c >= 0 && c < n && a->nodes[c].parent == p && !a->nodes[c].in_scene) {
                a->nodes[c].in_scene = 1;
                a->order[a->order_count++] = c;
            }
        }
    }
    bn_result ri = index_channels(L, err);
    if (ri != BN_OK)
        return ri;
    /* dynamic (spec #dynamic-nodes-and-probe-assignment): flagged, animated,
     * or under a dynamic node; the probe of the nearest node on the path to
     * the root that has one. Every node, in or out of the scene, in one pass
     * parents first (docs/conventions.md, "Linear in the node graph"): from
     * every root down, breadth first; the loader refused cycles, and a node
     * no root reaches would be taken as a root of its own. */
    int *all = malloc((size_t)(n ? n : 1) * sizeof *all);
    char *mark = calloc((size_t)(n ? n : 1), 1);
    if (!all || !mark) {
        free(all);
        free(mark);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    }
    int na = 0, next = 0;
    for (int i = 0; i < n; i++)
        if (a->nodes[i].parent < 0) {
            all[na++] = i;
            mark[i] = 1;
        }
    for (int h = 0; h < na || na < n; h++) {
        if (h == na) { /* unreached (not possible past the loader's checks): the lowest such as a root */
            while (mark[next])
                next++;
            all[na++] = next;
            mark[next] = 1;
        }
        int p = all[h];
        for (size_t k = 0; k < v->nodes[p].child_count; k++) {
            int c = v->nodes[p].children[k];
            if (c >= 0 && c < n && a->nodes[c].parent == p && !mark[c]) {
                all[na++] = c;
                mark[c] = 1;
            }
        }
    }
    memset(mark, 0, (size_t)n);
    for (int k = 0; k < n; k++) {
        rt_node *d = &a->nodes[all[k]];
        int dyn = d->dynamic || d->animated, probe = d->probe_own;
        if (d->parent >= 0 && mark[d->parent]) {
            dyn |= a->nodes[d->parent].dynamic;
            if (probe < 0)
                probe = a->nodes[d->parent].probe;
        }
        d->dynamic = dyn;
        d->probe = probe;
        mark[all[k]] = 1;
    }
    memset(mark, 0, (size_t)n);
    free(all);
    /* a skinned mesh moves with its skeleton: dynamic when a joint is, and
     * shaded with the probe on the skeleton root's path when its own path
     * has none (docs/conventions.md §6, skins). Each skin's root and whether
     * a joint is dynamic are found once (the joints' values from the pass
     * above), however many nodes share it. */
    int *sroot = malloc((v->skin_count ? v->skin_count : 1) * sizeof *sroot);
    char *sdyn = calloc(v->skin_count ? v->skin_count : 1, 1);
    if (!sroot || !sdyn) {
        free(sroot);
        free(sdyn);
        free(mark);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    }
    for (size_t s = 0; s < v->skin_count; s++) {
        const bn_gltf_skin *sk = &v->skins[s];
        sroot[s] = skin_root(a, sk, mark);
        for (size_t j = 0; j < sk->joint_count; j++)
            if (sk->joints[j] >= 0 && sk->joints[j] < n)
                sdyn[s] |= (char)(a->nodes[sk->joints[j]].dynamic != 0);
    }
    for (int i = 0; i < n; i++) {
        rt_node *d = &a->nodes[i];
        if (d->skin < 0)
            continue;
        d->skeleton_root = sroot[d->skin];
        d->dynamic |= sdyn[d->skin];
        if (d->probe < 0 && d->skeleton_root >= 0)
            d->probe = a->nodes[d->skeleton_root].probe;
    }
    free(sroot);
    free(sdyn);
    free(mark);
    a->info.nodes = n;
    a->info.meshes = (int)v->mesh_count;
    a->info.animations = a->animation_count;
    return BN_OK;
}

bn_result rt_load_lights_cameras(rt_loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    const bn_gltf_view *v = L->v;
    a->lights = calloc(v->light_count ? v->light_count : 1, sizeof *a->lights);
    a->cameras = calloc(v->camera_count ? v->camera_count : 1, sizeof *a->cameras);
    if (!a->lights || !a->cameras)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    a->light_count = (int)v->light_count;
    for (int i = 0; i < a->light_count; i++) {
        const bn_gltf_light *g = &v->lights[i];
        rt_light *l = &a->lights[i];
        l->type = g->type;
        for (int k = 0; k < 3; k++)
            l->color[k] = (float)g->color[k];
        l->intensity = (float)g->intensity;
        l->range = g->range > 0.0 ? (float)g->range : 0.0f;
        l->inner = (float)g->inner_cone;
        l->outer = (float)g->outer_cone;
    }
    a->camera_count = (int)v->camera_count;
    for (int i = 0; i < a->camera_count; i++) {
        const bn_gltf_camera *g = &v->cameras[i];
        rt_camdef *c = &a->cameras[i];
        c->perspective = g->perspective;
        c->yfov = g->yfov > 0.0 && g->yfov < BN_PI ? g->yfov : BN_PI / 4.0;
        c->aspect = g->aspect;
        c->znear = g->znear > 0.0 ? g->znear : 0.05;
        c->zfar = g->zfar > c->znear ? g->zfar : 0.0;
        c->xmag = g->xmag;
        c->ymag = g->ymag;
    }
    a->info.lights = a->light_count;
    a->info.cameras = a->camera_count;
    return BN_OK;
}

/* ---- >>draws ---- */

/* The probe of instance k of a node (-1: the node itself): its
 * instanceProbes entry when the node is dynamic and has one, else the
 * node's; a static instanced node's instances are all static. */
static int instance_probe(const rt_node *nd, int k)
{
    if (k >= 0 && nd->dynamic && nd->inst_probe && nd->inst_probe[k] >= 0)
        return nd->inst_probe[k];
    return nd->probe;
}

bn_result rt_load_draws(rt_loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    size_t total = 0;
    for (int k = 0; k < a->order_count; k++) {
        const rt_node *nd = &a->nodes[a->order[k]];
        if (nd->mesh >= 0)
            total += (size_t)a->meshes[nd->mesh].count * (size_t)(nd->inst_count > 0 ? nd->inst_count : 1);
    }
    if (total > (size_t)INT32_MAX / 2)
        return bn_error_set(err, BN_ERR_INVALID, "%s: %zu draws", L->file, total);
    a->draws = calloc(total ? total : 1, sizeof *a->draws);
    if (!a->draws)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    /* opaque first, then the blended ones (sorted per frame by the renderer) */
    for (int pass = 0; pass < 2; pass++)
        for (int k = 0; k < a->order_count; k++) {
            int ni = a->order[k];
            rt_node *nd = &a->nodes[ni];
            if (nd->mesh < 0)
                continue;
            const rt_mesh *me = &a->meshes[nd->mesh];
            int ninst = nd->inst_count > 0 ? nd->inst_count : 1;
            for (int ii = 0; ii < ninst; ii++)
            for (int pi = me->first; pi < me->first + me->count; pi++) {
                const rt_prim *P = &a->prims[pi];
                if (P->triangles <= 0)
                    continue;
                const rt_material *m = rt_asset_material(a, P->material);
                int blend = m->alpha_mode == BN_ALPHA_BLEND;
                if (blend != pass)
                    continue;
                rt_draw *d = &a->draws[a->draw_count++];
                d->node = ni;
                d->prim = pi;
                d->instance = nd->inst_count > 0 ? ii : -1;
                /* skinned or morphed (or sharing the vertex buffer of a
                 * skinned mesh): posed per frame, every draw of the primitive
                 * writing its own pose before it draws. Instances of a posed
                 * mesh are drawn once, at the node. */
                d->posed = P->poseable;
                if (d->posed) {
                    d->instance = -1;
                    if (ii > 0) {
                        a->draw_count--;
                        if (ii == 1 && pi == me->first)
                            rt_load_warn(L, BN_RT_WARN_UNSUPPORTED,
                                         "node %d (%s): %d instances of a skinned or morphed mesh: drawn once, at the node",
                                         ni, nd->name, ninst);
                        continue;
                    }
                    a->posed_draws++;
                }
                d->material = P->material;
                d->blend = blend;
                d->probe = -1;
                d->kind = BN_RT_DRAW_STATIC;
                int pr = instance_probe(nd, d->instance);
                int loaded = pr >= 0 && pr < a->probe_count && a->probes[pr].loaded;
                /* a primitive without a material: glTF's default metal,
                 * shaded with the probe where its node has one */
                int default_metal = P->material < 0 && nd->dynamic && loaded && L->ext_ok;
                if (m->metal || default_metal) {
                    if (loaded) {
                        d->kind = BN_RT_DRAW_METAL;
                        d->probe = pr;
                    } else {
                        d->kind = BN_RT_DRAW_FALLBACK;
                        if (pr < 0 && !nd->metal_probe_warned) {
                            nd->metal_probe_warned = 1;
                            rt_load_warn(L, BN_RT_WARN_NO_PROBE, "node %d (%s): material %d (%s) is a metal without a probe: core PBR",
                                  ni, nd->name, P->material, m->name);
                        }
                    }
                } else if (nd->dynamic && loaded) {
                    /* a dynamic non-metal: the probe's diffuse irradiance (shaders/README.md) */
                    d->probe = pr;
                }
                if (d->kind == BN_RT_DRAW_STATIC)
                    a->info.draws_static++;
                else if (d->kind == BN_RT_DRAW_METAL)
                    a->info.draws_metal++;
                else
                    a->info.draws_fallback++;
            }
        }
    return BN_OK;
}

bn_result bn_rt_asset_node_world(const bn_rt_asset *a, int node, double t, double m[16], bn_error *err)
{
    if (!a || !m || node < 0 || node >= a->node_count)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_asset_node_world: node %d of %d", node, a ? a->node_count : 0);
    double *w = malloc((size_t)a->node_count * 16 * sizeof *w);
    if (!w)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    rt_asset_world(a, t, w);
    memcpy(m, w + (size_t)node * 16, 16 * sizeof *m);
    free(w);
    return BN_OK;
}

/* mark[i] = 1 for the nodes under one of the tops (top[k] = 1): each node's
 * chain of parents is walked once, up to a node already decided (linear
 * time, no recursion; the parents form a forest, checked at load). */
static void mark_under(const bn_rt_asset *a, const char *top, char *mark)
{
    enum { UNSEEN = 0, YES = 1, NO = 2, ON_PATH = 3 };
    for (int i = 0; i < a->node_count; i++) {
        int n = i;
        while (n >= 0 && mark[n] == UNSEEN && !top[n]) {
            mark[n] = ON_PATH;
            n = a->nodes[n].parent;
        }
        const char v = n >= 0 && (top[n] || mark[n] == YES) ? YES : NO;
        if (n >= 0 && top[n])
            mark[n] = YES;
        for (int q = i; q >= 0 && mark[q] == ON_PATH; q = a->nodes[q].parent)
            mark[q] = v;
    }
    for (int i = 0; i < a->node_count; i++)
        mark[i] = mark[i] == YES;
}

/* The world-space box of the meshes of the marked nodes (one world
 * computation for all of them). */
static int marked_bounds(const bn_rt_asset *a, const char *mark, double t, double mn[3], double mx[3])
{
    double *w = malloc((size_t)a->node_count * 16 * sizeof *w);
    if (!w)
        return 0;
    rt_asset_world(a, t, w);
    int any = 0;
    for (int i = 0; i < a->node_count; i++) {
        if (a->nodes[i].mesh < 0 || !mark[i])
            continue;
        const rt_mesh *me = &a->meshes[a->nodes[i].mesh];
        int ninst = a->nodes[i].inst_count > 0 ? a->nodes[i].inst_count : 1;
        for (int ii = 0; ii < ninst; ii++) {
            rt_draw dd;
            memset(&dd, 0, sizeof dd);
            dd.node = i;
            dd.instance = a->nodes[i].inst_count > 0 ? ii : -1;
            double wi[16];
            rt_draw_world(a, &dd, w, wi);
            bn_mat4d m;
            mat4_from_array(wi, &m);
            for (int pi = me->first; pi < me->first + me->count; pi++) {
                const rt_prim *P = &a->prims[pi];
                if (P->vertex_count <= 0)
                    continue;
                for (int c = 0; c < 8; c++) {
                    bn_vec3d p = bn_v3d(c & 1 ? P->bmax[0] : P->bmin[0], c & 2 ? P->bmax[1] : P->bmin[1],
                                        c & 4 ? P->bmax[2] : P->bmin[2]);
                    p = bn_mat4_pointd(m, p);
                    double q[3] = {p.x, p.y, p.z};
                    for (int k = 0; k < 3; k++) {
                        mn[k] = any ? fmin(mn[k], q[k]) : q[k];
                        mx[k] = any ? fmax(mx[k], q[k]) : q[k];
                    }
                    any = 1;
                }
            }
        }
    }
    free(w);
    return any;
}

/* tops: nodes whose subtrees count; NULL: the roots of the scene order. */
static int bounds_under(const bn_rt_asset *a, int node, double t, double mn[3], double mx[3])
{
    char *top = calloc((size_t)a->node_count, 1), *mark = calloc((size_t)a->node_count, 1);
    int any = 0;
    if (top && mark) {
        if (node >= 0) {
            top[node] = 1;
        } else {
            for (int k = 0; k < a->order_count; k++)
                if (a->order[k] >= 0 && a->nodes[a->order[k]].parent < 0)
                    top[a->order[k]] = 1;
        }
        mark_under(a, top, mark);
        any = marked_bounds(a, mark, t, mn, mx);
    }
    free(top);
    free(mark);
    return any;
}

int bn_rt_asset_node_bounds(const bn_rt_asset *a, int node, double t, double mn[3], double mx[3])
{
    if (!a || node < 0 || node >= a->node_count)
        return 0;
    return bounds_under(a, node, t, mn, mx);
}

int rt_asset_scene_bounds(const bn_rt_asset *a, double t, double mn[3], double mx[3])
{
    if (!a || a->node_count <= 0)
        return 0;
    return bounds_under(a, -1, t, mn, mx);
}
