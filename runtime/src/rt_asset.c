/* rt_asset.c: a glTF 2.0 asset (bn_gltf) -> the runtime's asset: the scene
 * graph and its animations, meshes as vertex arrays, core PBR materials and
 * their textures, the BURNISH_metals material blocks (bn_ext_parse_material;
 * a lut model's table as a 1D texture), probes as cube textures with every
 * mip level (radiance, distance, the optional GGX chain; the first two also
 * as 2D-array views for the clusters), the VPL set as storage buffers, the
 * E_F tables of the prefiltered path (bn_glossy), KHR_lights_punctual
 * lights, cameras, and the draw list with each draw's shading kind.
 *
 * Normative: spec/BURNISH_metals/README.md (#probe-images, #distance,
 * #shading-a-metal, #glossy-reflections, #dynamic-nodes-and-probe-assignment,
 * #virtualLights, #fallback-rules);
 * glTF 2.0 (Appendix C for the animation splines).
 *
 * The library never prints: every fallback is one call of desc->warn. The
 * document is freed once the GPU holds what the renderer needs.
 */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_brdf.h"
#include "bn/bn_checked.h"
#include "bn/bn_ext.h"
#include "bn/bn_exr.h"
#include "bn/bn_glossy.h"
#include "bn/bn_gltf.h"
#include "bn/bn_json.h"
#include "bn/bn_math.h"
#include "bn/bn_uri.h"
#include "rt_asset.h"

enum { RT_MAX_NODES = 1 << 20, RT_PATH_CAP = 4096, RT_TEX_MAX = 16384 };

/* ---- names ---- */

const char *bn_rt_warning_name(bn_rt_warning w)
{
    switch (w) {
    case BN_RT_WARN_NONE: return "none";
    case BN_RT_WARN_NO_EXTENSION: return "no-extension";
    case BN_RT_WARN_EXTENSION_VERSION: return "extension-version";
    case BN_RT_WARN_EXTENSION_INVALID: return "extension-invalid";
    case BN_RT_WARN_MATERIAL: return "material";
    case BN_RT_WARN_PROBE: return "probe";
    case BN_RT_WARN_NO_PROBE: return "no-probe";
    case BN_RT_WARN_UNSUPPORTED: return "unsupported";
    case BN_RT_WARN_GLTF: return "gltf";
    case BN_RT_WARN_VPL: return "vpl";
    default: return "?";
    }
}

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

/* ---- >>scene ---- */

static void mat4_from_array(const double *a, bn_mat4d *m)
{
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++)
            m->m[c][r] = a[c * 4 + r];
}

/* Local matrix of node i at time t: its TRS with the animated parts
 * replaced (a node with a matrix is never animated: glTF 2.0 3.7.3.2). */
static bn_mat4d node_local(const bn_rt_asset *a, int i, double t)
{
    const rt_node *n = &a->nodes[i];
    bn_mat4d m;
    if (n->has_matrix) {
        mat4_from_array(n->matrix, &m);
        return m;
    }
    double tr[3] = {n->t[0], n->t[1], n->t[2]}, r[4] = {n->r[0], n->r[1], n->r[2], n->r[3]},
           s[3] = {n->s[0], n->s[1], n->s[2]};
    if (n->animated)
        for (int k = 0; k < a->channel_count; k++) {
            const rt_anim_channel *c = &a->channels[k];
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

void rt_asset_world(const bn_rt_asset *a, double t, double *world)
{
    /* order lists the scene's nodes parents first; nodes outside the scene
     * are computed after, by walking up (rare: only for queries). */
    char *done = calloc((size_t)a->node_count + 1, 1);
    for (int k = 0; k < a->order_count; k++) {
        int i = a->order[k];
        bn_mat4d l = node_local(a, i, t), w;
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
    for (int i = 0; i < a->node_count; i++) {
        if (done && done[i])
            continue;
        /* chain up to a root (depth bounded by the node count: no cycles
         * survive the load) */
        bn_mat4d w = node_local(a, i, t);
        int p = a->nodes[i].parent, guard = 0;
        while (p >= 0 && guard++ < a->node_count) {
            w = bn_mat4_muld(node_local(a, p, t), w);
            p = a->nodes[p].parent;
        }
        for (int c = 0; c < 4; c++)
            for (int r = 0; r < 4; r++)
                world[(size_t)i * 16 + (size_t)(c * 4 + r)] = w.m[c][r];
    }
    free(done);
}

const rt_material *rt_asset_material(const bn_rt_asset *a, int material)
{
    return material >= 0 && material < a->material_count ? &a->materials[material] : &a->default_material;
}

/* ---- >>loader ---- */

typedef struct loader {
    bn_rt_asset *a;
    const bn_rt_asset_desc *desc;
    bn_gltf_doc *doc;
    const bn_gltf_view *v;
    const char *file;           /* the asset path, for messages */
    bn_ext_root root;
    int ext_ok;                 /* the extension is read (version 1.x) */
    GLuint *image_tex;          /* image_count * 2: linear, sRGB */
    int unsupported_skin, unsupported_weights, unsupported_mode;
    char diag[BN_ERROR_MSG_MAX]; /* first error diagnostic of the last parse */
    int diag_errors;
} loader;

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void warnf(loader *L, bn_rt_warning code, const char *fmt, ...)
{
    if (!L->desc->warn)
        return;
    char msg[BN_ERROR_MSG_MAX + 256];
    int n = snprintf(msg, sizeof msg, "%s: ", L->file);
    va_list ap;
    va_start(ap, fmt);
    if (n > 0 && (size_t)n < sizeof msg)
        vsnprintf(msg + n, sizeof msg - (size_t)n, fmt, ap);
    va_end(ap);
    L->desc->warn(L->desc->warn_user, code, msg);
}

static void gltf_warn(void *user, const char *message)
{
    loader *L = user;
    warnf(L, BN_RT_WARN_GLTF, "%s", message);
}

static char *dup_str(const char *s)
{
    size_t n = s ? strlen(s) : 0;
    char *d = malloc(n + 1);
    if (d) {
        if (n)
            memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

static void on_diag(void *user, const bn_diag *d)
{
    loader *L = user;
    if (bn_diag_severity(d->id) != BN_SEV_ERROR)
        return;
    if (L->diag_errors++ == 0)
        snprintf(L->diag, sizeof L->diag, "%s (%s at %s)", d->message, bn_diag_code(d->id),
                 d->pointer[0] ? d->pointer : "/");
}

static bn_ext_parse_ctx parse_ctx(loader *L, const char *prefix)
{
    bn_ext_parse_ctx pc;
    memset(&pc, 0, sizeof pc);
    pc.emit = on_diag;
    pc.user = L;
    pc.prefix = prefix;
    pc.counts.accessors = L->v->accessor_count;
    pc.counts.buffer_views = L->v->buffer_view_count;
    pc.counts.nodes = L->v->node_count;
    pc.counts.materials = L->v->material_count;
    L->diag[0] = '\0';
    L->diag_errors = 0;
    return pc;
}

/* The BURNISH_metals member of an object's raw "extensions" text (NULL when
 * absent); *doc receives the parsed text, freed by the caller. */
static const bn_json *ext_member(const char *json, const char *name, bn_json **doc)
{
    *doc = NULL;
    if (!json)
        return NULL;
    bn_error e;
    if (bn_json_parse(json, strlen(json), name, doc, &e) != BN_OK)
        return NULL;
    return bn_json_get(*doc, BN_EXT_NAME);
}

/* ---- >>accessors ---- */

/* count * comps floats of an accessor, checked for its type. */
static bn_result read_floats(loader *L, int acc, int comps, float **out, size_t *count, bn_error *err)
{
    *out = NULL;
    *count = 0;
    if (acc < 0 || (size_t)acc >= L->v->accessor_count)
        return bn_error_set(err, BN_ERR_INVALID, "%s: accessor %d does not exist", L->file, acc);
    const bn_gltf_accessor *ac = &L->v->accessors[acc];
    if (ac->components != comps)
        return bn_error_set(err, BN_ERR_INVALID, "%s: accessor %d has %d components, %d expected", L->file, acc,
                            ac->components, comps);
    size_t n;
    if (!bn_size_mul(ac->count, (size_t)comps, &n) || n > ((size_t)1 << 31))
        return bn_error_set(err, BN_ERR_INVALID, "%s: accessor %d is too large", L->file, acc);
    float *f = malloc((n ? n : 1) * sizeof *f);
    if (!f)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    bn_result r = bn_gltf_accessor_read_float(L->doc, acc, f, n, err);
    if (r != BN_OK) {
        free(f);
        return r;
    }
    for (size_t i = 0; i < n; i++)
        if (!isfinite(f[i])) {
            free(f);
            return bn_error_set(err, BN_ERR_INVALID, "%s: accessor %d holds a non-finite value", L->file, acc);
        }
    *out = f;
    *count = ac->count;
    return BN_OK;
}

/* ---- >>meshes ---- */

typedef struct vtx_arrays {
    size_t n;
    float *pos, *nrm, *tan, *uv0, *uv1, *col; /* 3, 3, 4, 2, 2, 4 floats per vertex */
} vtx_arrays;

static void vtx_free(vtx_arrays *v)
{
    free(v->pos);
    free(v->nrm);
    free(v->tan);
    free(v->uv0);
    free(v->uv1);
    free(v->col);
    memset(v, 0, sizeof *v);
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
    if (v->uv0)
        o.uv0 = malloc(n * 2 * sizeof(float));
    if (v->uv1)
        o.uv1 = malloc(n * 2 * sizeof(float));
    if (v->col)
        o.col = malloc(n * 4 * sizeof(float));
    uint32_t *ni = malloc(n * sizeof *ni);
    if (!o.pos || !o.nrm || (v->uv0 && !o.uv0) || (v->uv1 && !o.uv1) || (v->col && !o.col) || !ni) {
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
            if (o.uv0)
                memcpy(o.uv0 + 2 * dst, v->uv0 + 2 * src, 2 * sizeof(float));
            if (o.uv1)
                memcpy(o.uv1 + 2 * dst, v->uv1 + 2 * src, 2 * sizeof(float));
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

static bn_result upload_prim(loader *L, rt_prim *P, const vtx_arrays *v, const uint32_t *tris, size_t t,
                             bn_error *err)
{
    const bn_gl *gl = L->a->gl;
    size_t n = v->n;
    struct { const float *data; int comps; } attr[6] = {
        {v->pos, 3}, {v->nrm, 3}, {v->tan, 4}, {v->uv0, 2}, {v->uv1, 2}, {v->col, 4},
    };
    size_t bytes = 0, off[6];
    for (int i = 0; i < 6; i++) {
        off[i] = bytes;
        if (attr[i].data)
            bytes += n * (size_t)attr[i].comps * sizeof(float);
    }
    unsigned char *buf = malloc(bytes ? bytes : 1);
    if (!buf)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    for (int i = 0; i < 6; i++)
        if (attr[i].data)
            memcpy(buf + off[i], attr[i].data, n * (size_t)attr[i].comps * sizeof(float));
    gl->CreateBuffers(1, &P->vbo);
    gl->NamedBufferStorage(P->vbo, (GLsizeiptr)(bytes ? bytes : 4), buf, 0);
    free(buf);
    gl->CreateBuffers(1, &P->ebo);
    gl->NamedBufferStorage(P->ebo, (GLsizeiptr)(t ? 3 * t * sizeof(uint32_t) : 4), tris, 0);
    gl->CreateVertexArrays(1, &P->vao);
    gl->BindVertexArray(P->vao);
    gl->BindBuffer(GL_ARRAY_BUFFER, P->vbo);
    for (int i = 0; i < 6; i++)
        if (attr[i].data) {
            gl->EnableVertexAttribArray((GLuint)i);
            gl->VertexAttribPointer((GLuint)i, attr[i].comps, GL_FLOAT, GL_FALSE, 0, (const void *)(uintptr_t)off[i]);
        }
    gl->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, P->ebo);
    gl->BindVertexArray(0);
    gl->BindBuffer(GL_ARRAY_BUFFER, 0);
    return rt_gl_check(gl, "mesh upload", err);
}

static bn_result load_prim(loader *L, int mesh, int pi, rt_prim *P, bn_error *err)
{
    const bn_gltf_primitive *p = &L->v->meshes[mesh].primitives[pi];
    memset(P, 0, sizeof *P);
    P->mesh = mesh;
    P->index = pi;
    P->material = p->material >= 0 && (size_t)p->material < L->v->material_count ? p->material : -1;
    if (p->mode != BN_GLTF_MODE_TRIANGLES && p->mode != BN_GLTF_MODE_TRIANGLE_STRIP &&
        p->mode != BN_GLTF_MODE_TRIANGLE_FAN) {
        if (!L->unsupported_mode++)
            warnf(L, BN_RT_WARN_UNSUPPORTED, "mesh %d primitive %d: mode %d (points, lines) is not drawn", mesh, pi,
                  p->mode);
        return BN_OK;
    }
    if (p->position < 0) {
        warnf(L, BN_RT_WARN_UNSUPPORTED, "mesh %d primitive %d has no POSITION: not drawn", mesh, pi);
        return BN_OK;
    }
    vtx_arrays v = {0};
    size_t cnt = 0, c2;
    bn_result r = read_floats(L, p->position, 3, &v.pos, &v.n, err);
    if (r == BN_OK && p->normal >= 0) {
        r = read_floats(L, p->normal, 3, &v.nrm, &c2, err);
        if (r == BN_OK && c2 != v.n)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: NORMAL count differs", L->file, mesh, pi);
    }
    if (r == BN_OK && p->tangent >= 0) {
        r = read_floats(L, p->tangent, 4, &v.tan, &c2, err);
        if (r == BN_OK && c2 != v.n)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: TANGENT count differs", L->file, mesh, pi);
    }
    if (r == BN_OK && p->texcoord0 >= 0) {
        r = read_floats(L, p->texcoord0, 2, &v.uv0, &c2, err);
        if (r == BN_OK && c2 != v.n)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: TEXCOORD_0 count differs", L->file, mesh, pi);
    }
    if (r == BN_OK && p->texcoord1 >= 0) {
        r = read_floats(L, p->texcoord1, 2, &v.uv1, &c2, err);
        if (r == BN_OK && c2 != v.n)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: mesh %d primitive %d: TEXCOORD_1 count differs", L->file, mesh, pi);
    }
    if (r == BN_OK && p->color0 >= 0 && (size_t)p->color0 < L->v->accessor_count) {
        int cc = L->v->accessors[p->color0].components;
        float *c = NULL;
        r = read_floats(L, p->color0, cc == 3 ? 3 : 4, &c, &c2, err);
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
        P->has_uv0 = v.uv0 != NULL;
        P->has_uv1 = v.uv1 != NULL;
        if (L->a->gl && t > 0)
            r = upload_prim(L, P, &v, tris, t, err);
    }
    free(tris);
    vtx_free(&v);
    return r;
}

static bn_result load_meshes(loader *L, bn_error *err)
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

/* ---- >>textures ---- */

static bn_result push_texture(loader *L, GLuint tex, bn_error *err)
{
    bn_rt_asset *a = L->a;
    if (a->texture_count == a->texture_cap) {
        int cap = a->texture_cap ? 2 * a->texture_cap : 16;
        GLuint *t = realloc(a->textures, (size_t)cap * sizeof *t);
        if (!t)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
        a->textures = t;
        a->texture_cap = cap;
    }
    a->textures[a->texture_count++] = tex;
    return BN_OK;
}

static int mip_levels(int w, int h)
{
    int m = w > h ? w : h, l = 1;
    while (m > 1) {
        m >>= 1;
        l++;
    }
    return l;
}

/* The GL texture of glTF texture `ti` (its image) in sRGB or linear form;
 * 0 (with a warning) when it cannot be used. */
static GLuint image_texture(loader *L, int ti, int srgb, const char *role, int material, bn_error *err,
                            bn_result *r)
{
    const bn_gltf_view *v = L->v;
    *r = BN_OK;
    if (ti < 0 || (size_t)ti >= v->texture_count)
        return 0;
    int img = v->textures[ti].source;
    if (img < 0 || (size_t)img >= v->image_count) {
        warnf(L, BN_RT_WARN_UNSUPPORTED, "material %d: %s texture %d has no image (an extension's source?): ignored",
              material, role, ti);
        return 0;
    }
    const bn_gltf_image *im = &v->images[img];
    if (!im->rgba8 || im->width < 1 || im->height < 1 || im->width > RT_TEX_MAX || im->height > RT_TEX_MAX) {
        warnf(L, BN_RT_WARN_UNSUPPORTED, "material %d: %s texture %d: image %d (%s) is not decoded: ignored",
              material, role, ti, img, im->uri && im->uri[0] ? im->uri : "embedded");
        return 0;
    }
    GLuint *slot = &L->image_tex[2 * (size_t)img + (srgb ? 1 : 0)];
    if (*slot)
        return *slot;
    if (!L->a->gl)
        return *slot = 1; /* CPU only: a marker, never a GL name */
    const bn_gl *gl = L->a->gl;
    GLuint tex = 0;
    gl->CreateTextures(GL_TEXTURE_2D, 1, &tex);
    gl->TextureStorage2D(tex, mip_levels(im->width, im->height), srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, im->width,
                         im->height);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl->TextureSubImage2D(tex, 0, 0, 0, im->width, im->height, GL_RGBA, GL_UNSIGNED_BYTE, im->rgba8);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl->GenerateTextureMipmap(tex);
    *r = push_texture(L, tex, err);
    if (*r == BN_OK)
        *r = rt_gl_check(gl, "texture upload", err);
    *slot = tex;
    return tex;
}

static GLuint sampler_of(loader *L, int ti)
{
    const bn_gltf_view *v = L->v;
    if (!L->a->gl || ti < 0 || (size_t)ti >= v->texture_count)
        return 0;
    int s = v->textures[ti].sampler;
    /* samplers[0 .. count-1] are the document's, samplers[count] the default */
    if (s < 0 || (size_t)s >= v->sampler_count)
        s = (int)v->sampler_count;
    return L->a->samplers ? L->a->samplers[s] : 0;
}

static GLint gl_filter(int f, int fallback)
{
    switch (f) {
    case GL_NEAREST: case GL_LINEAR: case GL_NEAREST_MIPMAP_NEAREST: case GL_LINEAR_MIPMAP_NEAREST:
    case GL_NEAREST_MIPMAP_LINEAR: case GL_LINEAR_MIPMAP_LINEAR: return f;
    default: return fallback;
    }
}

static GLint gl_wrap(int w)
{
    return w == GL_CLAMP_TO_EDGE || w == GL_MIRRORED_REPEAT ? w : GL_REPEAT;
}

static bn_result load_samplers(loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    if (!a->gl)
        return BN_OK;
    const bn_gl *gl = a->gl;
    size_t n = L->v->sampler_count + 1;
    a->samplers = calloc(n, sizeof *a->samplers);
    if (!a->samplers)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    gl->CreateSamplers((GLsizei)n, a->samplers);
    a->sampler_count = (int)n;
    for (size_t i = 0; i < n; i++) {
        bn_gltf_sampler s = {0, 0, GL_REPEAT, GL_REPEAT};
        if (i < L->v->sampler_count)
            s = L->v->samplers[i];
        GLuint g = a->samplers[i];
        gl->SamplerParameteri(g, GL_TEXTURE_MAG_FILTER, s.mag_filter == GL_NEAREST ? GL_NEAREST : GL_LINEAR);
        gl->SamplerParameteri(g, GL_TEXTURE_MIN_FILTER, gl_filter(s.min_filter, GL_LINEAR_MIPMAP_LINEAR));
        gl->SamplerParameteri(g, GL_TEXTURE_WRAP_S, gl_wrap(s.wrap_s));
        gl->SamplerParameteri(g, GL_TEXTURE_WRAP_T, gl_wrap(s.wrap_t));
    }
    return rt_gl_check(gl, "samplers", err);
}

/* ---- >>materials ---- */

static void material_defaults(rt_material *m)
{
    memset(m, 0, sizeof *m);
    for (int i = 0; i < 4; i++)
        m->base_color[i] = 1.0f;
    m->metallic = 1.0f;
    m->roughness = 1.0f;
    m->alpha_cutoff = 0.5f;
    m->normal_tex.scale = 1.0f;
    m->occlusion_tex.scale = 1.0f;
}

static bn_result texref(loader *L, const bn_gltf_texture_ref *t, int srgb, const char *role, int mi, rt_texref *out,
                        bn_error *err)
{
    memset(out, 0, sizeof *out);
    out->scale = (float)t->scale;
    if (t->texture < 0)
        return BN_OK;
    if (t->texcoord > 1) {
        warnf(L, BN_RT_WARN_UNSUPPORTED, "material %d: %s texture uses TEXCOORD_%d (only 0 and 1): ignored", mi, role,
              t->texcoord);
        return BN_OK;
    }
    bn_result r;
    out->tex = image_texture(L, t->texture, srgb, role, mi, err, &r);
    out->sampler = sampler_of(L, t->texture);
    out->uv = t->texcoord;
    return r;
}

static bn_result load_lut(loader *L, int mi, int acc, rt_material *m, bn_error *err)
{
    float *f = NULL;
    size_t n = 0;
    bn_error e2 = {0};
    if (read_floats(L, acc, 3, &f, &n, &e2) != BN_OK || n < BN_EXT_LUT_MIN || n > BN_EXT_LUT_MAX) {
        warnf(L, BN_RT_WARN_MATERIAL, "material %d (%s): the lut accessor %d is not 2 to 256 finite VEC3 values%s%s: core PBR",
              mi, m->name, acc, e2.msg[0] ? ": " : "", e2.msg);
        free(f);
        m->metal = 0;
        return BN_OK;
    }
    m->lut_size = (int)n;
    m->lut_values = f; /* kept for the E_F table (the material frees it) */
    if (L->a->gl) {
        const bn_gl *gl = L->a->gl;
        gl->CreateTextures(GL_TEXTURE_1D, 1, &m->lut_tex);
        gl->TextureStorage1D(m->lut_tex, 1, GL_RGB32F, (GLsizei)n);
        gl->TextureSubImage1D(m->lut_tex, 0, 0, (GLsizei)n, GL_RGB, GL_FLOAT, f);
        gl->TextureParameteri(m->lut_tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl->TextureParameteri(m->lut_tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    return L->a->gl ? rt_gl_check(L->a->gl, "lut upload", err) : BN_OK;
}

static bn_result load_materials(loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    const bn_gltf_view *v = L->v;
    material_defaults(&a->default_material);
    a->default_material.name = dup_str("(default)");
    a->materials = calloc(v->material_count ? v->material_count : 1, sizeof *a->materials);
    if (!a->materials || !a->default_material.name)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    a->material_count = (int)v->material_count;
    for (size_t i = 0; i < v->material_count; i++) {
        const bn_gltf_material *g = &v->materials[i];
        rt_material *m = &a->materials[i];
        material_defaults(m);
        m->name = dup_str(g->name);
        if (!m->name)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
        for (int k = 0; k < 4; k++)
            m->base_color[k] = (float)g->base_color[k];
        m->metallic = (float)bn_clampd(g->metallic, 0.0, 1.0);
        m->roughness = (float)bn_clampd(g->roughness, 0.0, 1.0);
        for (int k = 0; k < 3; k++)
            m->emissive[k] = (float)(g->emissive[k] * g->emissive_strength);
        m->alpha_mode = (int)g->alpha_mode;
        m->alpha_cutoff = (float)g->alpha_cutoff;
        m->double_sided = g->double_sided;
        int mi = (int)i;
        bn_result r = texref(L, &g->base_color_texture, 1, "baseColor", mi, &m->base_tex, err);
        if (r == BN_OK)
            r = texref(L, &g->metallic_roughness_texture, 0, "metallicRoughness", mi, &m->mr_tex, err);
        if (r == BN_OK)
            r = texref(L, &g->normal_texture, 0, "normal", mi, &m->normal_tex, err);
        if (r == BN_OK)
            r = texref(L, &g->occlusion_texture, 0, "occlusion", mi, &m->occlusion_tex, err);
        if (r == BN_OK)
            r = texref(L, &g->emissive_texture, 1, "emissive", mi, &m->emissive_tex, err);
        if (r != BN_OK)
            return r;
        /* BURNISH_metals */
        bn_json *doc = NULL;
        const bn_json *ext = ext_member(g->extensions_json, "material extensions", &doc);
        if (ext)
            a->info.has_extension = 1;
        if (ext && L->ext_ok) {
            char prefix[64];
            snprintf(prefix, sizeof prefix, "/materials/%zu/extensions", i);
            bn_ext_parse_ctx pc = parse_ctx(L, prefix);
            bn_ext_material em;
            int errors = bn_ext_parse_material(&pc, ext, &em);
            if (errors > 0 || em.fresnel.kind == BN_FRESNEL_INVALID) {
                warnf(L, BN_RT_WARN_MATERIAL, "material %zu (%s): BURNISH_metals is invalid: %s: core PBR", i, m->name,
                      L->diag[0] ? L->diag : "the Fresnel model is unusable");
            } else {
                m->metal = 1;
                m->kind = em.fresnel.kind;
                double f0[3];
                bn_ext_material_f0(&em, f0);
                for (int c = 0; c < 3; c++) {
                    m->f0[c] = (float)f0[c];
                    m->a[c] = (float)em.fresnel.a[c];
                    m->alpha[c] = (float)em.fresnel.alpha[c];
                    m->tint[c] = (float)em.fresnel.tint[c];
                    m->t[c] = (float)em.fresnel.t[c];
                    m->ior[c] = (float)em.ior[c];
                    m->extinction[c] = (float)em.extinction[c];
                }
                m->nk_valid = em.nk_valid;
                if (m->kind == BN_FRESNEL_LUT)
                    r = load_lut(L, mi, em.lut_accessor, m, err);
            }
        }
        bn_json_free(doc);
        if (r != BN_OK)
            return r;
        if (m->metal)
            a->info.metal_materials++;
    }
    a->info.materials = a->material_count;
    return BN_OK;
}

/* ---- >>probes ---- */

/* The bytes of resource `ri` (an external file, a data: URI or a buffer
 * view): *data is either malloc'd (*owned = 1) or points into a buffer. When
 * the resource is a plain file, *path receives it and *data stays NULL. */
static bn_result resource_bytes(loader *L, int ri, char *path, size_t cap, uint8_t **data, size_t *size, int *owned,
                                bn_error *err)
{
    *data = NULL;
    *size = 0;
    *owned = 0;
    path[0] = '\0';
    if (ri < 0 || (size_t)ri >= L->root.resource_count)
        return bn_error_set(err, BN_ERR_INVALID, "resource %d does not exist", ri);
    const bn_ext_resource *res = &L->root.resources[ri];
    if (res->uri) {
        if (bn_uri_is_data(res->uri)) {
            bn_result r = bn_data_uri_decode(res->uri, BN_DATA_URI_MAX, NULL, 0, data, size, err);
            *owned = r == BN_OK;
            return r;
        }
        return bn_uri_resolve(L->v->base_dir, res->uri, L->desc->allow_outside_uris, path, cap, err);
    }
    int bv = res->buffer_view;
    if (bv < 0 || (size_t)bv >= L->v->buffer_view_count)
        return bn_error_set(err, BN_ERR_INVALID, "resource %d: bufferView %d does not exist", ri, bv);
    const bn_gltf_buffer_view *b = &L->v->buffer_views[bv];
    size_t end;
    if (b->buffer < 0 || (size_t)b->buffer >= L->v->buffer_count || !bn_size_add(b->offset, b->length, &end) ||
        end > L->v->buffers[b->buffer].size || !L->v->buffers[b->buffer].data)
        return bn_error_set(err, BN_ERR_INVALID, "resource %d: bufferView %d lies outside its buffer", ri, bv);
    *data = (uint8_t *)(uintptr_t)(L->v->buffers[b->buffer].data + b->offset);
    *size = b->length;
    return BN_OK;
}

static bn_result read_chain(loader *L, int ri, const char *what, bn_cube_chain *c, bn_exr_read_info *info,
                            char *label, size_t label_cap, bn_error *err)
{
    char path[RT_PATH_CAP];
    uint8_t *data;
    size_t size;
    int owned;
    bn_result r = resource_bytes(L, ri, path, sizeof path, &data, &size, &owned, err);
    const bn_ext_resource *res = ri >= 0 && (size_t)ri < L->root.resource_count ? &L->root.resources[ri] : NULL;
    snprintf(label, label_cap, "%s", res && res->uri && !bn_uri_is_data(res->uri) ? res->uri : what);
    if (r != BN_OK)
        return r;
    if (path[0])
        r = bn_exr_read_cube_chain(path, c, info, err);
    else
        r = bn_exr_read_cube_chain_mem(data, size, label, c, info, err);
    if (owned)
        free(data);
    return r;
}

/* The probe-image rules a runtime relies on (spec #probe-images, rules 30
 * to 33): level count and sizes, the distance channel of a radiance chain,
 * radiance >= 0, 0 < distance <= far. (Finiteness: bn_exr_read_*.) */
static int check_chain(const bn_cube_chain *c, int size, int levels, int distance, double far_d, char *why,
                       size_t cap)
{
    if (c->levels != levels) {
        snprintf(why, cap, "%d levels, the probe needs %d", c->levels, levels);
        return 0;
    }
    for (int l = 0; l < c->levels; l++) {
        int s = size >> l;
        s = s > 0 ? s : 1;
        const bn_cube_level *L = &c->level[l];
        if (L->size != s) {
            snprintf(why, cap, "level %d has faces of %d texels, the probe needs %d", l, L->size, s);
            return 0;
        }
        size_t n = 6 * (size_t)s * (size_t)s;
        if (distance && !L->distance) {
            snprintf(why, cap, "a radiance chain needs the \"distance\" channel");
            return 0;
        }
        for (size_t i = 0; i < 3 * n; i++)
            if (!(L->rgb[i] >= 0.0f)) {
                snprintf(why, cap, "level %d holds a negative radiance", l);
                return 0;
            }
        for (size_t i = 0; distance && i < n; i++)
            if (!(L->distance[i] > 0.0f && L->distance[i] <= (float)far_d)) {
                snprintf(why, cap, "level %d holds distance %g outside (0, far = %g]", l, (double)L->distance[i], far_d);
                return 0;
            }
    }
    return 1;
}

static GLuint upload_cube(const bn_gl *gl, const bn_cube_chain *c, int levels, GLenum fmt, int distance)
{
    GLuint tex = 0;
    gl->CreateTextures(GL_TEXTURE_CUBE_MAP, 1, &tex);
    gl->BindTexture(GL_TEXTURE_CUBE_MAP, tex);
    gl->TexStorage2D(GL_TEXTURE_CUBE_MAP, levels, fmt, c->level[0].size, c->level[0].size);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (int l = 0; l < levels; l++) {
        int s = c->level[l].size;
        size_t face = (size_t)s * (size_t)s;
        for (int f = 0; f < 6; f++) {
            /* bn_exr.h: face f's rows j = 0 .. s-1 are contiguous and upload
             * to GL_TEXTURE_CUBE_MAP_POSITIVE_X + f as-is */
            if (distance)
                gl->TexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + (GLenum)f, l, 0, 0, s, s, GL_RED, GL_FLOAT,
                                  c->level[l].distance + (size_t)f * face);
            else
                gl->TexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + (GLenum)f, l, 0, 0, s, s, GL_RGB, GL_FLOAT,
                                  c->level[l].rgb + (size_t)f * face * 3);
        }
    }
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_BASE_LEVEL, 0);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_LEVEL, levels - 1);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    /* Seamless bilinear at level 0 (GL_TEXTURE_CUBE_MAP_SEAMLESS is enabled
     * by the renderer: bn_reflect.h's BN_REFLECT_BILINEAR is its C twin).
     * Radiance: trilinear for the lookups that read a roughness's level.
     * Distance: bilinear within level 0 (the search reads level 0 only):
     * on planar walls the interpolated distance makes q(d) continuous, so
     * the secant steps converge on the plane (tests/unit_reflect.c measures
     * bilinear distances); Umenhoffer et al. 2007 point-sample instead,
     * which avoids inventing a surface across a depth edge (one texel wide)
     * but leaves texel-sized steps on every wall. */
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, distance ? GL_LINEAR_MIPMAP_NEAREST : GL_LINEAR_MIPMAP_LINEAR);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl->BindTexture(GL_TEXTURE_CUBE_MAP, 0);
    return tex;
}

static GLuint array_view(const bn_gl *gl, GLuint cube, GLenum fmt, int levels)
{
    GLuint v = 0;
    gl->GenTextures(1, &v); /* a view needs a name never bound */
    gl->TextureView(v, GL_TEXTURE_2D_ARRAY, cube, fmt, 0, (GLuint)levels, 0, 6);
    gl->TextureParameteri(v, GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
    gl->TextureParameteri(v, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return v;
}

static bn_result load_probe(loader *L, int pi, rt_probe *P, bn_error *err)
{
    const bn_ext_probe *ep = &L->root.probes[pi];
    P->name = dup_str(ep->name ? ep->name : "");
    if (!P->name)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    for (int k = 0; k < 3; k++) {
        P->position[k] = (float)ep->position[k];
        P->box_min[k] = (float)ep->influence_min[k];
        P->box_max[k] = (float)ep->influence_max[k];
    }
    P->far_distance = (float)ep->far_distance;
    P->size = ep->size;
    P->levels = ep->levels;
    P->has_box = ep->has_influence;
    if (!L->a->gl)
        return BN_OK; /* CPU only: the images are not read */
    char label[RT_PATH_CAP], why[256], named[160];
    snprintf(named, sizeof named, "probe %d%s%s%s", pi, P->name[0] ? " (" : "", P->name, P->name[0] ? ")" : "");
    int expect_levels = 1, s = ep->size;
    while (s > 1) {
        s >>= 1;
        expect_levels++;
    }
    if (ep->size < 1 || (ep->size & (ep->size - 1)) || ep->size > BN_EXR_MAX_FACE || ep->levels != expect_levels ||
        !(ep->far_distance > 0.0) || ep->radiance < 0) {
        warnf(L, BN_RT_WARN_PROBE, "%s: size %d, levels %d, far %g, radiance %d are not a usable probe: its objects render core PBR",
              named, ep->size, ep->levels, ep->far_distance, ep->radiance);
        return BN_OK;
    }
    bn_cube_chain c = {0};
    bn_exr_read_info info;
    bn_error e = {0};
    if (read_chain(L, ep->radiance, "radiance", &c, &info, label, sizeof label, &e) != BN_OK) {
        warnf(L, BN_RT_WARN_PROBE, "%s: radiance %s: %s: its objects render core PBR", named, label, e.msg);
        bn_cube_chain_free(&c);
        return BN_OK;
    }
    if (!check_chain(&c, ep->size, ep->levels, 1, ep->far_distance, why, sizeof why)) {
        warnf(L, BN_RT_WARN_PROBE, "%s: radiance %s: %s: its objects render core PBR", named, label, why);
        bn_cube_chain_free(&c);
        return BN_OK;
    }
    const bn_gl *gl = L->a->gl;
    P->radiance_format = info.rgb_type == BN_EXR_PIXEL_HALF ? GL_RGB16F : GL_RGBA32F;
    P->radiance = upload_cube(gl, &c, c.levels, P->radiance_format, 0);
    P->distance = upload_cube(gl, &c, c.levels, GL_R32F, 1);
    /* the clusters read the chain texel by texel: the same storage seen as
     * 2D arrays of the six faces (layer f = GL_TEXTURE_CUBE_MAP_POSITIVE_X + f) */
    P->radiance_layers = array_view(gl, P->radiance, P->radiance_format, c.levels);
    P->distance_layers = array_view(gl, P->distance, GL_R32F, c.levels);
    bn_cube_chain_free(&c);
    bn_result r = rt_gl_check(gl, "probe upload", err);
    if (r != BN_OK)
        return r;
    P->loaded = 1;
    if (!ep->has_specular)
        return BN_OK;
    /* The optional GGX chain: a problem with it only drops it. */
    const bn_ext_specular *sp = &ep->specular;
    bn_cube_chain sc = {0};
    int full = 1;
    s = sp->size;
    while (s > 1) {
        s >>= 1;
        full++;
    }
    if (sp->levels < 1 || sp->levels > full || sp->size < 1 || (sp->size & (sp->size - 1))) {
        warnf(L, BN_RT_WARN_PROBE, "%s: the specular chain (%d levels of %d texels) does not fit a GL mip chain: not used",
              named, sp->levels, sp->size);
        return BN_OK;
    }
    if (read_chain(L, sp->resource, "specular", &sc, &info, label, sizeof label, &e) != BN_OK ||
        !check_chain(&sc, sp->size, sp->levels, 0, ep->far_distance, why, sizeof why)) {
        warnf(L, BN_RT_WARN_PROBE, "%s: specular %s: %s: the GGX chain is not used", named, label,
              e.msg[0] ? e.msg : why);
        bn_cube_chain_free(&sc);
        return BN_OK;
    }
    P->specular = upload_cube(gl, &sc, sc.levels, info.rgb_type == BN_EXR_PIXEL_HALF ? GL_RGB16F : GL_RGBA32F, 0);
    P->specular_levels = sc.levels;
    bn_cube_chain_free(&sc);
    float rough[BN_EXR_MAX_LEVELS];
    for (int l = 0; l < sp->levels && l < BN_EXR_MAX_LEVELS; l++)
        rough[l] = (float)sp->roughness[l];
    gl->CreateTextures(GL_TEXTURE_1D, 1, &P->specular_roughness);
    gl->TextureStorage1D(P->specular_roughness, 1, GL_R32F, sp->levels);
    gl->TextureSubImage1D(P->specular_roughness, 0, 0, sp->levels, GL_RED, GL_FLOAT, rough);
    gl->TextureParameteri(P->specular_roughness, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl->TextureParameteri(P->specular_roughness, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return rt_gl_check(gl, "specular upload", err);
}

static bn_result load_root(loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    bn_json *doc = NULL;
    const bn_json *ext = ext_member(L->v->extensions_json, "root extensions", &doc);
    L->ext_ok = 1;
    if (ext) {
        a->info.has_extension = 1;
        bn_ext_parse_ctx pc = parse_ctx(L, "/extensions");
        int errors = bn_ext_parse_root(&pc, ext, &L->root);
        /* spec #fallback-rules: every 1.x is read; another major (or a
         * version that is not MAJOR.MINOR) ignores the whole extension */
        const char *ver = bn_json_string(bn_json_get(ext, "version"));
        int maj = 1, min = 0, used = 0;
        if (ver && (sscanf(ver, "%d.%d%n", &maj, &min, &used) != 2 || ver[used] != '\0'))
            maj = -1;
        if (maj != 1) {
            warnf(L, BN_RT_WARN_EXTENSION_VERSION, "BURNISH_metals version \"%s\": only 1.x is read; the extension "
                  "is ignored: core PBR", ver ? ver : "?");
            L->ext_ok = 0;
            bn_ext_root_free(&L->root);
            memset(&L->root, 0, sizeof L->root);
        } else if (errors > 0) {
            warnf(L, BN_RT_WARN_EXTENSION_INVALID, "the root BURNISH_metals has %d error%s, first: %s; what parses is used",
                  errors, errors == 1 ? "" : "s", L->diag);
        }
    }
    bn_json_free(doc);
    if (!L->ext_ok)
        return BN_OK;
    a->probes = calloc(L->root.probe_count ? L->root.probe_count : 1, sizeof *a->probes);
    if (!a->probes)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    a->probe_count = (int)L->root.probe_count;
    for (int i = 0; i < a->probe_count; i++) {
        bn_result r = load_probe(L, i, &a->probes[i], err);
        if (r != BN_OK)
            return r;
        a->info.probes_loaded += a->probes[i].loaded;
    }
    a->info.probes = a->probe_count;
    return BN_OK;
}

/* ---- >>VPLs ---- */

/* The VPL set (spec #virtualLights): three VEC3 float accessors of one count
 * N >= 1, unit normals, fluxes >= 0, clamp > 0. A set that breaks these is
 * dropped with a warning (no VPL term); the load goes on. */
static bn_result load_vpls(loader *L, bn_error *err)
{
    const bn_ext_vpls *ev = &L->root.vpls;
    if (!L->ext_ok || !ev->present)
        return BN_OK;
    float *arr[3] = {NULL, NULL, NULL};
    size_t n[3] = {0, 0, 0};
    int acc[3] = {ev->position, ev->normal, ev->flux};
    static const char *const what[3] = {"position", "normal", "flux"};
    char why[BN_ERROR_MSG_MAX + 64] = "";
    for (int k = 0; k < 3 && !why[0]; k++) {
        bn_error e2 = {0};
        if (read_floats(L, acc[k], 3, &arr[k], &n[k], &e2) != BN_OK)
            snprintf(why, sizeof why, "the %s accessor: %s", what[k], e2.msg);
    }
    if (!why[0] && (n[0] < 1 || n[1] != n[0] || n[2] != n[0] || n[0] > (size_t)INT32_MAX / 3))
        snprintf(why, sizeof why, "the accessors hold %zu, %zu and %zu VPLs (one count >= 1 expected)", n[0], n[1],
                 n[2]);
    if (!why[0] && !(ev->clamp_distance > 0.0 && isfinite(ev->clamp_distance)))
        snprintf(why, sizeof why, "clamp %g is not > 0", ev->clamp_distance);
    for (size_t j = 0; !why[0] && j < n[0]; j++) {
        const float *nn = arr[1] + 3 * j, *f = arr[2] + 3 * j;
        double len = sqrt((double)nn[0] * nn[0] + (double)nn[1] * nn[1] + (double)nn[2] * nn[2]);
        if (fabs(len - 1.0) > 1e-3) /* spec rule 26's unit-normal tolerance */
            snprintf(why, sizeof why, "VPL %zu: the normal has length %g", j, len);
        else if (!(f[0] >= 0.0f && f[1] >= 0.0f && f[2] >= 0.0f))
            snprintf(why, sizeof why, "VPL %zu: a negative flux", j);
    }
    bn_result r = BN_OK;
    if (why[0]) {
        warnf(L, BN_RT_WARN_VPL, "virtualLights: %s: no VPL term", why);
    } else {
        rt_vpls *V = &L->a->vpls;
        V->count = (int)n[0];
        V->clamp_dist = (float)ev->clamp_distance;
        L->a->info.vpls = V->count;
        const bn_gl *gl = L->a->gl;
        if (gl) {
            GLuint *bufs[3] = {&V->position, &V->normal, &V->flux};
            for (int k = 0; k < 3; k++) {
                gl->CreateBuffers(1, bufs[k]);
                gl->NamedBufferStorage(*bufs[k], (GLsizeiptr)(n[0] * 3 * sizeof(float)), arr[k], 0);
            }
            r = rt_gl_check(gl, "VPL upload", err);
        }
    }
    for (int k = 0; k < 3; k++)
        free(arr[k]);
    return r;
}

/* ---- >>nodes, animations ---- */

static bn_result load_nodes(loader *L, bn_error *err)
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
        d->name = dup_str(g->name);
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
        if (g->skin >= 0 && !L->unsupported_skin++)
            warnf(L, BN_RT_WARN_UNSUPPORTED, "node %d (%s): skins are not supported: drawn unskinned", i, d->name);
        bn_json *doc = NULL;
        const bn_json *ext = ext_member(g->extensions_json, "node extensions", &doc);
        if (ext) {
            a->info.has_extension = 1;
            if (L->ext_ok) {
                char prefix[64];
                snprintf(prefix, sizeof prefix, "/nodes/%d/extensions", i);
                bn_ext_parse_ctx pc = parse_ctx(L, prefix);
                bn_ext_node en;
                if (bn_ext_parse_node(&pc, ext, L->root.probe_count, &en) > 0)
                    warnf(L, BN_RT_WARN_EXTENSION_INVALID, "node %d (%s): BURNISH_metals: %s", i, d->name, L->diag);
                d->dynamic = en.dynamic;
                d->probe_own = en.probe;
            }
        }
        bn_json_free(doc);
    }
    /* parents: the first parent wins; a second parent or a cycle is cut */
    for (int i = 0; i < n; i++)
        for (size_t k = 0; k < v->nodes[i].child_count; k++) {
            int c = v->nodes[i].children[k];
            if (c < 0 || c >= n || c == i || a->nodes[c].parent >= 0)
                continue;
            int p = i, guard = 0, cycle = 0;
            while (p >= 0 && guard++ <= n) {
                if (p == c) {
                    cycle = 1;
                    break;
                }
                p = a->nodes[p].parent;
            }
            if (!cycle)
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
                if (!L->unsupported_weights++)
                    warnf(L, BN_RT_WARN_UNSUPPORTED, "animation %zu: morph target weights are not supported: ignored", k);
                continue;
            }
            if (ch->node < 0 || ch->node >= n || ch->sampler < 0 || (size_t)ch->sampler >= an->sampler_count)
                continue;
            if (a->nodes[ch->node].has_matrix) {
                warnf(L, BN_RT_WARN_UNSUPPORTED, "animation %zu targets node %d, which has a matrix: ignored", k, ch->node);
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
            bn_result r = read_floats(L, sm->input, 1, &c->times, &nt, err);
            if (r == BN_OK)
                r = read_floats(L, sm->output, c->comps, &c->values, &nv, err);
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
                warnf(L, BN_RT_WARN_UNSUPPORTED, "animation %zu channel %zu: %zu keys, %zu values%s: ignored", k, ci, nt,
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
    /* dynamic (spec #dynamic-nodes-and-probe-assignment): flagged, animated,
     * or under a dynamic node; the probe of the nearest node on the path to
     * the root that has one. Every node, in or out of the scene. */
    for (int i = 0; i < n; i++) {
        int p = i, guard = 0, dyn = 0, probe = -1;
        while (p >= 0 && guard++ <= n) {
            dyn |= a->nodes[p].dynamic || a->nodes[p].animated;
            if (probe < 0 && a->nodes[p].probe_own >= 0)
                probe = a->nodes[p].probe_own;
            p = a->nodes[p].parent;
        }
        a->nodes[i].dynamic = dyn;
        a->nodes[i].probe = probe;
    }
    a->info.nodes = n;
    a->info.meshes = (int)v->mesh_count;
    a->info.animations = a->animation_count;
    return BN_OK;
}

static bn_result load_lights_cameras(loader *L, bn_error *err)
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

static bn_result build_draws(loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    size_t total = 0;
    for (int k = 0; k < a->order_count; k++) {
        const rt_node *nd = &a->nodes[a->order[k]];
        if (nd->mesh >= 0)
            total += (size_t)a->meshes[nd->mesh].count;
    }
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
                d->material = P->material;
                d->blend = blend;
                d->probe = -1;
                d->kind = BN_RT_DRAW_STATIC;
                if (m->metal) {
                    int pr = nd->probe;
                    if (pr >= 0 && pr < a->probe_count && a->probes[pr].loaded) {
                        d->kind = BN_RT_DRAW_METAL;
                        d->probe = pr;
                    } else {
                        d->kind = BN_RT_DRAW_FALLBACK;
                        if (pr < 0 && !nd->metal_probe_warned) {
                            nd->metal_probe_warned = 1;
                            warnf(L, BN_RT_WARN_NO_PROBE, "node %d (%s): material %d (%s) is a metal without a probe: core PBR",
                                  ni, nd->name, P->material, m->name);
                        }
                    }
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

/* ---- >>E_F tables ---- */

void rt_material_fresnel_model(const rt_material *m, int fresnel_mode, bn_fresnel_model *out)
{
    memset(out, 0, sizeof *out);
    out->kind = m->kind;
    if (fresnel_mode == BN_RT_FRESNEL_SCHLICK)
        out->kind = BN_FRESNEL_SCHLICK;
    else if (fresnel_mode == BN_RT_FRESNEL_EXACT && m->nk_valid)
        out->kind = BN_FRESNEL_CONDUCTOR;
    for (int c = 0; c < 3; c++) {
        out->f0[c] = m->f0[c];
        out->a[c] = m->a[c];
        out->alpha[c] = m->alpha[c];
        out->tint[c] = m->tint[c];
        out->t[c] = m->t[c];
        out->n[c] = m->ior[c];
        out->k[c] = m->extinction[c];
    }
    if (out->kind == BN_FRESNEL_LUT) {
        int n = m->lut_size < BN_FRESNEL_LUT_SIZE ? m->lut_size : BN_FRESNEL_LUT_SIZE;
        out->lut_size = m->lut_values ? n : 0;
        for (int i = 0; i < out->lut_size; i++)
            for (int c = 0; c < 3; c++)
                out->lut[c][i] = m->lut_values[3 * i + c];
    }
}

bn_result rt_asset_material_dfg(const bn_rt_asset *ca, int material, int fresnel_mode, GLuint *tex, bn_error *err)
{
    bn_rt_asset *a = (bn_rt_asset *)(uintptr_t)ca; /* the tables are a cache of the asset */
    *tex = 0;
    if (!a->gl)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "E_F table: the asset has no GL context");
    rt_material *m = material >= 0 && material < a->material_count ? &a->materials[material] : &a->default_material;
    int slot = fresnel_mode >= BN_RT_FRESNEL_FITTED && fresnel_mode <= BN_RT_FRESNEL_SCHLICK
                   ? fresnel_mode - BN_RT_FRESNEL_FITTED
                   : 0;
    if (!m->dfg_tex[slot]) {
        bn_fresnel_model fm;
        rt_material_fresnel_model(m, slot + BN_RT_FRESNEL_FITTED, &fm);
        enum { N = BN_GLOSSY_DFG_SIZE };
        float *t = malloc(sizeof(float) * 3 * N * N);
        if (!t)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        bn_glossy_dfg_table(&fm, N, BN_GGX_DFG_SAMPLES, t);
        const bn_gl *gl = a->gl;
        gl->CreateTextures(GL_TEXTURE_2D, 1, &m->dfg_tex[slot]);
        gl->TextureStorage2D(m->dfg_tex[slot], 1, GL_RGB32F, N, N);
        gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        gl->TextureSubImage2D(m->dfg_tex[slot], 0, 0, 0, N, N, GL_RGB, GL_FLOAT, t);
        gl->TextureParameteri(m->dfg_tex[slot], GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl->TextureParameteri(m->dfg_tex[slot], GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        free(t);
        bn_result r = rt_gl_check(gl, "E_F table", err);
        if (r != BN_OK)
            return r;
    }
    *tex = m->dfg_tex[slot];
    return BN_OK;
}

/* The E_F tables of the materials whose draws take the prefiltered path by
 * the spec's rule (the fitted model): computed at load, so that the first
 * frame does not pay for them (about 0.1 s each, Release). Other modes and
 * forced paths compute theirs on first use. */
static bn_result prepare_dfg(loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    if (!a->gl)
        return BN_OK;
    for (int k = 0; k < a->draw_count; k++) {
        const rt_draw *d = &a->draws[k];
        if (d->kind != BN_RT_DRAW_METAL)
            continue;
        const rt_material *m = rt_asset_material(a, d->material);
        if (bn_glossy_choose_path(m->roughness, a->probes[d->probe].specular != 0) != BN_GLOSSY_PATH_PREFILTERED)
            continue;
        GLuint t;
        bn_result r = rt_asset_material_dfg(a, d->material, BN_RT_FRESNEL_FITTED, &t, err);
        if (r != BN_OK)
            return r;
    }
    return BN_OK;
}

static void known_extensions(loader *L)
{
    static const char *const known[] = {"KHR_draco_mesh_compression", "KHR_lights_punctual",
                                        "KHR_materials_emissive_strength", BN_EXT_NAME};
    const bn_gltf_view *v = L->v;
    for (size_t i = 0; i < v->extensions_used_count; i++) {
        int ok = 0;
        for (size_t k = 0; k < sizeof known / sizeof known[0]; k++)
            ok |= strcmp(v->extensions_used[i], known[k]) == 0;
        if (!ok)
            warnf(L, BN_RT_WARN_UNSUPPORTED, "extension %s is not supported: ignored", v->extensions_used[i]);
    }
}

/* ---- >>public ---- */

bn_result bn_rt_asset_load(bn_rt_context *ctx, const bn_rt_asset_desc *desc, bn_rt_asset **out, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_asset_load: out is NULL");
    *out = NULL;
    if (!desc || !desc->path || !desc->path[0])
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_asset_load: no path");
    bn_rt_asset *a = calloc(1, sizeof *a);
    if (!a)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    static unsigned long serials; /* assets are loaded on the context's thread */
    a->serial = ++serials;
    a->ctx = ctx;
    a->gl = ctx ? bn_rt_gl(ctx) : NULL;
    a->path = dup_str(desc->path);
    loader L;
    memset(&L, 0, sizeof L);
    L.a = a;
    L.desc = desc;
    L.file = desc->path;
    bn_result r = a->path ? BN_OK : bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    if (r == BN_OK) {
        bn_gltf_load_options opt;
        memset(&opt, 0, sizeof opt);
        opt.allow_outside_uris = desc->allow_outside_uris;
        opt.warn = gltf_warn;
        opt.warn_user = &L;
        r = bn_gltf_load(desc->path, &opt, &L.doc, err);
    }
    if (r == BN_OK) {
        L.v = bn_gltf_get_view(L.doc);
        L.image_tex = calloc(2 * (L.v->image_count ? L.v->image_count : 1), sizeof *L.image_tex);
        if (!L.image_tex)
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    if (r == BN_OK) {
        known_extensions(&L);
        r = load_root(&L, err);
    }
    if (r == BN_OK)
        r = load_samplers(&L, err);
    if (r == BN_OK)
        r = load_materials(&L, err);
    if (r == BN_OK)
        r = load_nodes(&L, err);
    if (r == BN_OK)
        r = load_meshes(&L, err);
    if (r == BN_OK)
        r = load_lights_cameras(&L, err);
    if (r == BN_OK)
        r = load_vpls(&L, err);
    if (r == BN_OK)
        r = build_draws(&L, err);
    if (r == BN_OK)
        r = prepare_dfg(&L, err);
    if (r == BN_OK && !a->info.has_extension)
        warnf(&L, BN_RT_WARN_NO_EXTENSION, "no BURNISH_metals: every mesh renders with core glTF PBR");
    if (r == BN_OK) {
        double mn[3], mx[3];
        int any = 0;
        for (int k = 0; k < a->order_count; k++) {
            if (a->order[k] < 0 || a->nodes[a->order[k]].parent >= 0)
                continue;
            if (bn_rt_asset_node_bounds(a, a->order[k], 0.0, mn, mx)) {
                for (int c = 0; c < 3; c++) {
                    a->info.bounds_min[c] = any ? fmin(a->info.bounds_min[c], mn[c]) : mn[c];
                    a->info.bounds_max[c] = any ? fmax(a->info.bounds_max[c], mx[c]) : mx[c];
                }
                any = 1;
            }
        }
    }
    free(L.image_tex);
    bn_ext_root_free(&L.root);
    bn_gltf_free(L.doc);
    if (r != BN_OK) {
        bn_rt_asset_free(a);
        return r;
    }
    *out = a;
    return BN_OK;
}

void bn_rt_asset_free(bn_rt_asset *a)
{
    if (!a)
        return;
    const bn_gl *gl = a->gl;
    if (gl) {
        for (int i = 0; i < a->prim_count; i++) {
            gl->DeleteVertexArrays(1, &a->prims[i].vao);
            gl->DeleteBuffers(1, &a->prims[i].vbo);
            gl->DeleteBuffers(1, &a->prims[i].ebo);
        }
        if (a->texture_count)
            gl->DeleteTextures(a->texture_count, a->textures);
        if (a->sampler_count)
            gl->DeleteSamplers(a->sampler_count, a->samplers);
        for (int i = 0; i < a->material_count; i++) {
            gl->DeleteTextures(1, &a->materials[i].lut_tex);
            gl->DeleteTextures(3, a->materials[i].dfg_tex);
        }
        gl->DeleteTextures(3, a->default_material.dfg_tex);
        for (int i = 0; i < a->probe_count; i++) {
            rt_probe *p = &a->probes[i];
            GLuint t[6] = {p->radiance_layers, p->distance_layers, p->radiance, p->distance, p->specular,
                           p->specular_roughness};
            gl->DeleteTextures(6, t);
        }
        GLuint vb[3] = {a->vpls.position, a->vpls.normal, a->vpls.flux};
        gl->DeleteBuffers(3, vb);
    }
    for (int i = 0; i < a->node_count; i++)
        free(a->nodes[i].name);
    for (int i = 0; i < a->material_count; i++) {
        free(a->materials[i].name);
        free(a->materials[i].lut_values);
    }
    free(a->default_material.name);
    for (int i = 0; a->probes && i < a->probe_count; i++)
        free(a->probes[i].name);
    for (int i = 0; i < a->channel_count; i++) {
        free(a->channels[i].times);
        free(a->channels[i].values);
    }
    free(a->nodes);
    free(a->order);
    free(a->meshes);
    free(a->prims);
    free(a->materials);
    free(a->probes);
    free(a->lights);
    free(a->cameras);
    free(a->channels);
    free(a->draws);
    free(a->textures);
    free(a->samplers);
    free(a->path);
    free(a);
}

void bn_rt_asset_get_info(const bn_rt_asset *a, bn_rt_asset_info *info)
{
    if (!info)
        return;
    if (!a) {
        memset(info, 0, sizeof *info);
        return;
    }
    *info = a->info;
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

int bn_rt_asset_find_node(const bn_rt_asset *a, const char *name)
{
    for (int i = 0; a && name && i < a->node_count; i++)
        if (strcmp(a->nodes[i].name, name) == 0)
            return i;
    return -1;
}

const char *bn_rt_asset_node_name(const bn_rt_asset *a, int node)
{
    return a && node >= 0 && node < a->node_count ? a->nodes[node].name : NULL;
}

const char *bn_rt_asset_material_name(const bn_rt_asset *a, int material)
{
    if (!a)
        return NULL;
    return material >= 0 && material < a->material_count ? a->materials[material].name : a->default_material.name;
}

static int is_ancestor(const bn_rt_asset *a, int anc, int n)
{
    int guard = 0;
    while (n >= 0 && guard++ <= a->node_count) {
        if (n == anc)
            return 1;
        n = a->nodes[n].parent;
    }
    return 0;
}

int bn_rt_asset_node_bounds(const bn_rt_asset *a, int node, double t, double mn[3], double mx[3])
{
    if (!a || node < 0 || node >= a->node_count)
        return 0;
    double *w = malloc((size_t)a->node_count * 16 * sizeof *w);
    if (!w)
        return 0;
    rt_asset_world(a, t, w);
    int any = 0;
    for (int i = 0; i < a->node_count; i++) {
        if (a->nodes[i].mesh < 0 || !is_ancestor(a, node, i))
            continue;
        const rt_mesh *me = &a->meshes[a->nodes[i].mesh];
        bn_mat4d m;
        mat4_from_array(w + (size_t)i * 16, &m);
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
    free(w);
    return any;
}

int bn_rt_asset_first_metal_node(const bn_rt_asset *a)
{
    int best = -1;
    for (int k = 0; a && k < a->draw_count; k++)
        if (a->draws[k].kind == BN_RT_DRAW_METAL && (best < 0 || a->draws[k].node < best))
            best = a->draws[k].node;
    return best;
}

const char *bn_rt_asset_material_fresnel(const bn_rt_asset *a, int material)
{
    if (!a || material < 0 || material >= a->material_count || !a->materials[material].metal)
        return NULL;
    return bn_fresnel_kind_name(a->materials[material].kind);
}
