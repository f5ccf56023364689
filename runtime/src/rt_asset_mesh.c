/* rt_asset_mesh.c: the asset's meshes: each primitive's attributes read
 * from its accessors (checked), TRIANGLE_STRIP and TRIANGLE_FAN turned into
 * triangle lists, flat normals where NORMAL is missing (glTF 2.0 3.7.2.1),
 * object-space bounds, and one vertex array per primitive on the GPU.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_gltf.h"
#include "bn/bn_math.h"
#include "rt_asset.h"
#include "rt_asset_load.h"

/* ---- >>meshes ---- */

typedef struct vtx_arrays {
    size_t n;
    float *pos, *nrm, *tan, *col;  /* 3, 3, 4, 4 floats per vertex */
    float *uv[RT_UV_SLOTS];        /* 2 floats per vertex, NULL: the slot is empty */
    uint32_t *src;                 /* unwelded: the source vertex of each, else NULL */
} vtx_arrays;

static void vtx_free(vtx_arrays *v)
{
    free(v->pos);
    free(v->nrm);
    free(v->tan);
    free(v->col);
    for (int k = 0; k < RT_UV_SLOTS; k++)
        free(v->uv[k]);
    free(v->src);
    memset(v, 0, sizeof *v);
}

int rt_prim_uv_slot(const rt_prim *P, int set)
{
    for (int k = 0; set >= 0 && k < RT_UV_SLOTS; k++)
        if (P->uv_set[k] == set)
            return k;
    return -1;
}

/* Triangle list indices from a TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN
 * index sequence (glTF 2.0 3.7.2.1: strips alternate their winding so that
 * every triangle keeps the first one's orientation). */
static uint32_t *triangulate(int mode, const uint32_t *idx, size_t n, size_t *tri_count)
{
    size_t t = 0;
    if (mode == BN_GLTF_MODE_TRIANGLES)
        t = n / 3;
    else if (n >= 3)
        t = n - 2;
    uint32_t *o = malloc((t ? t : 1) * 3 * sizeof *o);
    if (!o)
        return NULL;
    for (size_t k = 0; k < t; k++) {
        uint32_t *d = o + 3 * k;
        if (mode == BN_GLTF_MODE_TRIANGLES) {
            d[0] = idx[3 * k];
            d[1] = idx[3 * k + 1];
            d[2] = idx[3 * k + 2];
        } else if (mode == BN_GLTF_MODE_TRIANGLE_STRIP) {
            int odd = (int)(k & 1);
            d[0] = idx[k + (size_t)odd];
            d[1] = idx[k + 1 - (size_t)odd];
            d[2] = idx[k + 2];
        } else {
            d[0] = idx[0];
            d[1] = idx[k + 1];
            d[2] = idx[k + 2];
        }
    }
    *tri_count = t;
    return o;
}

/* Without NORMAL, glTF asks for flat normals (3.7.2.1): every triangle gets
 * its own three vertices and its face normal; tangents are dropped (the
 * shader derives them from the texture coordinates per pixel). */
static int unweld_flat(vtx_arrays *v, uint32_t **tris, size_t t)
{
    vtx_arrays o = {0};
    o.n = 3 * t;
    size_t n = o.n ? o.n : 1;
    o.pos = malloc(n * 3 * sizeof(float));
    o.nrm = malloc(n * 3 * sizeof(float));
    int fail = 0;
    for (int k = 0; k < RT_UV_SLOTS; k++)
        if (v->uv[k]) {
            o.uv[k] = malloc(n * 2 * sizeof(float));
            fail |= !o.uv[k];
        }
    if (v->col)
        o.col = malloc(n * 4 * sizeof(float));
    o.src = malloc(n * sizeof *o.src);
    uint32_t *ni = malloc(n * sizeof *ni);
    if (fail || !o.pos || !o.nrm || (v->col && !o.col) || !o.src || !ni) {
        vtx_free(&o);
        free(ni);
        return 0;
    }
    const uint32_t *ti = *tris;
    for (size_t k = 0; k < t; k++) {
        const float *p[3];
        for (int c = 0; c < 3; c++)
            p[c] = v->pos + 3 * (size_t)ti[3 * k + (size_t)c];
        bn_vec3d e1 = bn_v3d(p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]);
        bn_vec3d e2 = bn_v3d(p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]);
        bn_vec3d fn = bn_norm3d(bn_cross3d(e1, e2));
        if (bn_dot3d(fn, fn) == 0.0)
            fn = bn_v3d(0.0, 1.0, 0.0); /* degenerate: any unit normal (it covers no pixel) */
        for (int c = 0; c < 3; c++) {
            size_t src = ti[3 * k + (size_t)c], dst = 3 * k + (size_t)c;
            memcpy(o.pos + 3 * dst, v->pos + 3 * src, 3 * sizeof(float));
            o.nrm[3 * dst] = (float)fn.x;
            o.nrm[3 * dst + 1] = (float)fn.y;
            o.nrm[3 * dst + 2] = (float)fn.z;
            for (int u = 0; u < RT_UV_SLOTS; u++)
                if (o.uv[u])
                    memcpy(o.uv[u] + 2 * dst, v->uv[u] + 2 * src, 2 * sizeof(float));
            o.src[dst] = (uint32_t)src;
            if (o.col)
                memcpy(o.col + 4 * dst, v->col + 4 * src, 4 * sizeof(float));
            ni[dst] = (uint32_t)dst;
        }
    }
    vtx_free(v);
    *v = o;
    free(*tris);
    *tris = ni;
    return 1;
}

/* Attribute locations (surface.vert): position, normal, tangent, uv slots 0
 * and 1, colour, uv slots 2 and 3. Positions then normals lead the buffer
 * (rt_pose_draw rewrites them). */
enum { N_ATTR = 8 };
static bn_result upload_prim(rt_loader *L, rt_prim *P, const vtx_arrays *v, const uint32_t *tris, size_t t,
                             bn_error *err)
{
    const bn_gl *gl = L->a->gl;
    size_t n = v->n;
    struct { const float *data; int comps; } attr[N_ATTR] = {
        {v->pos, 3}, {v->nrm, 3}, {v->tan, 4}, {v->uv[0], 2}, {v->uv[1], 2}, {v->col, 4}, {v->uv[2], 2}, {v->uv[3], 2},
    };
    size_t bytes = 0, off[N_ATTR];
    for (int i = 0; i < N_ATTR; i++) {
        off[i] = bytes;
        if (attr[i].data)
            bytes += n * (size_t)attr[i].comps * sizeof(float);
    }
    unsigned char *buf = malloc(bytes ? bytes : 1);
    if (!buf)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    for (int i = 0; i < N_ATTR; i++)
        if (attr[i].data)
            memcpy(buf + off[i], attr[i].data, n * (size_t)attr[i].comps * sizeof(float));
    gl->CreateBuffers(1, &P->vbo);
    gl->NamedBufferStorage(P->vbo, (GLsizeiptr)(bytes ? bytes : 4), buf, P->poseable ? GL_DYNAMIC_STORAGE_BIT : 0);
    free(buf);
    gl->CreateBuffers(1, &P->ebo);
    gl->NamedBufferStorage(P->ebo, (GLsizeiptr)(t ? 3 * t * sizeof(uint32_t) : 4), tris, 0);
    gl->CreateVertexArrays(1, &P->vao);
    gl->BindVertexArray(P->vao);
    gl->BindBuffer(GL_ARRAY_BUFFER, P->vbo);
    for (int i = 0; i < N_ATTR; i++)
        if (attr[i].data) {
            gl->EnableVertexAttribArray((GLuint)i);
            gl->VertexAttribPointer((GLuint)i, attr[i].comps, GL_FLOAT, GL_FALSE, 0, (const void *)(uintptr_t)off[i]);
        }
    gl->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, P->ebo);
    gl->BindVertexArray(0);
    gl->BindBuffer(GL_ARRAY_BUFFER, 0);
    return rt_gl_check(gl, "mesh upload", err);
}

static bn_result load_prim(rt_loader *L, int mesh, int pi, rt_prim *P, bn_error *err)
{
    const bn_gltf_primitive *p = &L->v->meshes[mesh].primitives[pi];
    memset(P, 0, sizeof *P);
    P->mesh = mesh;
    P->index = pi;
    P->material = p->material >= 0 && (size_t)p->material < L->v->material_count ? p->material : -1;
    if (p->mode != BN_GLTF_MODE_TRIANGLES && p->mode != BN_GLTF_MODE_TRIANGLE_STRIP &&
        p->mode != BN_GLTF_MODE_TRIANGLE_FAN) {
        static const char *const modes[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
        L->unsupported_mode++;
        rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "mesh %d (%s) primitive %d: mode %s is not drawn (the runtime draws triangles only)",
                     mesh, L->v->meshes[mesh].name, pi, p->mode >= 0 && p->mode <= 3 ? modes[p->mode] : "unknown");
        return BN_OK;
    }
    if (p->position < 0) {
        rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "mesh %d primitive %d has no POSITION: not drawn", mesh, pi);
        return BN_OK;
    }
    vtx_arrays v = {0};
    size_t cnt = 0, c2;
    bn_result r = rt_load_floats(L, p->position, 3, &v.pos, &v.n, err);
    if (r == BN_OK && p->normal >= 0) {
        r = rt_load_floats(L, p->normal, 3, &v.nrm, &c2, err);
        if (r == BN_OK && c2 != v.n)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: NORMAL count differs", L->file, mesh, pi);
    }
    if (r == BN_OK && p->tangent >= 0) {
        r = rt_load_floats(L, p->tangent, 4, &v.tan, &c2, err);
        if (r == BN_OK && c2 != v.n)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: TANGENT count differs", L->file, mesh, pi);
    }
    /* the TEXCOORD sets the material's textures use, one slot each */
    for (int k = 0; k < RT_UV_SLOTS; k++)
        P->uv_set[k] = -1;
    const rt_material *mat = rt_asset_material(L->a, P->material);
    const rt_texref *refs[5] = {&mat->base_tex, &mat->mr_tex, &mat->normal_tex, &mat->occlusion_tex,
                                &mat->emissive_tex};
    int slots = 0;
    for (int k = 0; r == BN_OK && k < 5; k++) {
        int set = refs[k]->uv;
        if (!refs[k]->tex || rt_prim_uv_slot(P, set) >= 0)
            continue;
        /* texcoord0/1 are always filled; texcoord[n] for the others */
        int acc = set == 0 ? p->texcoord0 : set == 1 ? p->texcoord1 : set < BN_GLTF_MAX_TEXCOORD ? p->texcoord[set] : -1;
        if (acc < 0) {
            rt_load_warn(L, BN_RT_WARN_GLTF, "mesh %d primitive %d: material %d samples TEXCOORD_%d, which it lacks: (0, 0) used",
                         mesh, pi, P->material, set);
            continue;
        }
        if (slots == RT_UV_SLOTS) {
            rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "mesh %d primitive %d: more than %d TEXCOORD sets in one material: TEXCOORD_%d read as (0, 0)",
                         mesh, pi, RT_UV_SLOTS, set);
            continue;
        }
        r = rt_load_floats(L, acc, 2, &v.uv[slots], &c2, err);
        if (r == BN_OK && c2 != v.n)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: TEXCOORD_%d count differs", L->file, mesh, pi, set);
        P->uv_set[slots++] = set;
    }
    if (r == BN_OK && p->color0 >= 0 && (size_t)p->color0 < L->v->accessor_count) {
        int cc = L->v->accessors[p->color0].components;
        float *c = NULL;
        r = rt_load_floats(L, p->color0, cc == 3 ? 3 : 4, &c, &c2, err);
        if (r == BN_OK && c2 != v.n)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: COLOR_0 count differs", L->file, mesh, pi);
        if (r == BN_OK) {
            v.col = malloc((v.n ? v.n : 1) * 4 * sizeof(float));
            if (!v.col)
                r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
            for (size_t i = 0; r == BN_OK && i < v.n; i++)
                for (int k = 0; k < 4; k++)
                    v.col[4 * i + (size_t)k] = k < cc ? c[(size_t)cc * i + (size_t)k] : 1.0f;
        }
        free(c);
    }
    uint32_t *idx = NULL, *tris = NULL;
    size_t t = 0;
    if (r == BN_OK) {
        if (p->indices >= 0) {
            if ((size_t)p->indices >= L->v->accessor_count) {
                r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: indices accessor %d does not exist",
                                 L->file, mesh, pi, p->indices);
            } else {
                cnt = L->v->accessors[p->indices].count;
                idx = malloc((cnt ? cnt : 1) * sizeof *idx);
                if (!idx)
                    r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
                else
                    r = bn_gltf_accessor_read_index(L->doc, p->indices, idx, cnt, err);
            }
        } else {
            cnt = v.n;
            idx = malloc((cnt ? cnt : 1) * sizeof *idx);
            if (!idx)
                r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
            for (size_t i = 0; idx && i < cnt; i++)
                idx[i] = (uint32_t)i;
        }
    }
    for (size_t i = 0; r == BN_OK && i < cnt; i++)
        if (idx[i] >= v.n)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: index %u of %zu vertices", L->file, mesh,
                             pi, idx[i], v.n);
    if (r == BN_OK) {
        tris = triangulate(p->mode, idx, cnt, &t);
        if (!tris)
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    }
    free(idx);
    if (r == BN_OK && !v.nrm && !unweld_flat(&v, &tris, t))
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    if (r == BN_OK) {
        for (int k = 0; k < 3; k++) {
            P->bmin[k] = v.n ? DBL_MAX : 0.0;
            P->bmax[k] = v.n ? -DBL_MAX : 0.0;
        }
        for (size_t i = 0; i < v.n; i++)
            for (int k = 0; k < 3; k++) {
                double x = v.pos[3 * i + (size_t)k];
                P->bmin[k] = x < P->bmin[k] ? x : P->bmin[k];
                P->bmax[k] = x > P->bmax[k] ? x : P->bmax[k];
            }
        P->vertex_count = (int)v.n;
        P->index_count = (int)(3 * t);
        P->triangles = (int)t;
        P->has_tangents = v.tan != NULL;
        P->has_color = v.col != NULL;
        P->morphs = (int)p->target_count;
        P->pose_count = (int)L->v->accessors[p->position].count;
        P->poseable = P->morphs > 0 || L->skinned_mesh[mesh];
        P->flat = v.src != NULL;
        if (P->poseable && v.src) {
            P->src = v.src; /* kept for the pose updates */
            v.src = NULL;
        }
        if (L->a->gl && t > 0)
            r = upload_prim(L, P, &v, tris, t, err);
    }
    free(tris);
    vtx_free(&v);
    return r;
}

bn_result rt_load_meshes(rt_loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    const bn_gltf_view *v = L->v;
    size_t total = 0;
    for (size_t m = 0; m < v->mesh_count; m++)
        total += v->meshes[m].primitive_count;
    a->meshes = calloc(v->mesh_count ? v->mesh_count : 1, sizeof *a->meshes);
    a->prims = calloc(total ? total : 1, sizeof *a->prims);
    if (!a->meshes || !a->prims)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    a->mesh_count = (int)v->mesh_count;
    for (size_t m = 0; m < v->mesh_count; m++) {
        a->meshes[m].first = a->prim_count;
        for (size_t pi = 0; pi < v->meshes[m].primitive_count; pi++) {
            rt_prim *P = &a->prims[a->prim_count];
            bn_result r = load_prim(L, (int)m, (int)pi, P, err);
            if (r != BN_OK)
                return r;
            a->prim_count++;
            if (P->triangles > 0) {
                a->info.primitives++;
                a->info.triangles += P->triangles;
            }
        }
        a->meshes[m].count = a->prim_count - a->meshes[m].first;
    }
    return BN_OK;
}

/* ---- >>posing ---- */

bn_result rt_pose_draw(const bn_rt_asset *a, const rt_draw *d, const double *world, const double *weights,
                       double mn[3], double mx[3], bn_error *err)
{
    const rt_prim *P = &a->prims[d->prim];
    if (!a->doc || !P->poseable || P->pose_count <= 0)
        return bn_error_set(err, BN_ERR_INTERNAL, "pose: draw of node %d is not poseable", d->node);
    const rt_node *nd = &a->nodes[d->node];
    size_t np = (size_t)P->pose_count, nv = (size_t)P->vertex_count;
    float *pos = malloc(np * 3 * sizeof *pos), *nrm = malloc(np * 3 * sizeof *nrm);
    float *gp = P->src ? malloc(nv * 3 * sizeof *gp) : pos, *gn = P->src ? malloc(nv * 3 * sizeof *gn) : nrm;
    bn_result r = BN_OK;
    if (!pos || !nrm || !gp || !gn)
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    if (r == BN_OK)
        r = bn_gltf_pose_primitive(a->doc, d->node, P->index, world, weights, weights ? (size_t)nd->weight_count : 0, pos,
                                   P->flat ? NULL : nrm, np * 3, err);
    if (r == BN_OK && P->src) {
        for (size_t i = 0; i < nv; i++)
            memcpy(gp + 3 * i, pos + 3 * (size_t)P->src[i], 3 * sizeof *gp);
        if (!P->flat)
            for (size_t i = 0; i < nv; i++)
                memcpy(gn + 3 * i, nrm + 3 * (size_t)P->src[i], 3 * sizeof *gn);
    }
    if (r == BN_OK && P->flat) /* unwelded triangles 3k .. 3k + 2: their posed face normal */
        for (size_t k = 0; k + 2 < nv; k += 3) {
            const float *p0 = gp + 3 * k, *p1 = p0 + 3, *p2 = p0 + 6;
            bn_vec3d e1 = bn_v3d(p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]);
            bn_vec3d e2 = bn_v3d(p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]);
            bn_vec3d fn = bn_norm3d(bn_cross3d(e1, e2));
            if (bn_dot3d(fn, fn) == 0.0)
                fn = bn_v3d(0.0, 1.0, 0.0);
            for (size_t c = 0; c < 3; c++) {
                gn[3 * (k + c)] = (float)fn.x;
                gn[3 * (k + c) + 1] = (float)fn.y;
                gn[3 * (k + c) + 2] = (float)fn.z;
            }
        }
    if (r == BN_OK) {
        for (int k = 0; k < 3; k++) {
            mn[k] = nv ? DBL_MAX : 0.0;
            mx[k] = nv ? -DBL_MAX : 0.0;
        }
        for (size_t i = 0; i < nv; i++)
            for (int k = 0; k < 3; k++) {
                double x = gp[3 * i + (size_t)k];
                if (!isfinite(x)) {
                    r = bn_error_set(err, BN_ERR_INVALID, "%s: node %d: the posed mesh is not finite", a->path, d->node);
                    break;
                }
                mn[k] = x < mn[k] ? x : mn[k];
                mx[k] = x > mx[k] ? x : mx[k];
            }
    }
    if (r == BN_OK && a->gl) {
        /* upload_prim's layout: positions at 0, normals after them */
        a->gl->NamedBufferSubData(P->vbo, 0, (GLsizeiptr)(nv * 3 * sizeof(float)), gp);
        a->gl->NamedBufferSubData(P->vbo, (GLintptr)(nv * 3 * sizeof(float)), (GLsizeiptr)(nv * 3 * sizeof(float)), gn);
    }
    if (P->src) {
        free(gp);
        free(gn);
    }
    free(pos);
    free(nrm);
    return r;
}
