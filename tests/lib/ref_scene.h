/* ref_scene.h: a tiny glTF 2.0 writer for the reference renderer's and the
 * scene-level stability tests: meshes (positions, normals, indices) in one
 * base64 data-URI buffer, core PBR materials (emission with
 * KHR_materials_emissive_strength), nodes (translation, rotation, scale, the
 * BURNISH_metals "dynamic" flag, STEP translation animations), point lights
 * (KHR_lights_punctual). Header-only; every scene
 * is small, so fixed capacities are used and checked. */
#ifndef REF_SCENE_H
#define REF_SCENE_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test_box.h"

enum { RS_MAX = 64, RS_BUF = 1 << 21 };
#define RS_PI 3.14159265358979323846

typedef struct rs_mat {
    double base[3], metallic, roughness, emissive[3], strength;
    int double_sided;
} rs_mat;

typedef struct rs_mesh {
    int pos, nrm, idx, material; /* accessor indices (nrm -1: none) */
} rs_mesh;

typedef struct rs_node {
    char name[32];
    int mesh, light;
    double t[3], r[4], s[3];
    int dynamic;
    int children[RS_MAX], child_count, is_child;
    int anim;                    /* -1, else the animation's index */
} rs_node;

typedef struct rs_view {
    size_t offset, length;
    int target;
} rs_view;

typedef struct rs_acc {
    int view, type_comps, component, count;
    double mn[3], mx[3];
    int has_minmax;
} rs_acc;

typedef struct rs_anim {
    int node, input, output;     /* accessors */
} rs_anim;

typedef struct rs_builder {
    unsigned char *buf;
    size_t len;
    rs_view views[RS_MAX * 4];
    int view_count;
    rs_acc accs[RS_MAX * 4];
    int acc_count;
    rs_mat mats[RS_MAX];
    int mat_count;
    rs_mesh meshes[RS_MAX];
    int mesh_count;
    rs_node nodes[RS_MAX];
    int node_count;
    double lights[RS_MAX][4];    /* color rgb, intensity */
    int light_count;
    rs_anim anims[RS_MAX];
    int anim_count;
    int ok;
} rs_builder;

static inline void rs_init(rs_builder *b)
{
    memset(b, 0, sizeof *b);
    b->buf = calloc(RS_BUF, 1);
    b->ok = b->buf != NULL;
}

static inline void rs_free(rs_builder *b)
{
    free(b->buf);
    b->buf = NULL;
}

static inline int rs_view_add(rs_builder *b, const void *data, size_t n, int target)
{
    size_t off = (b->len + 3) & ~(size_t)3;
    if (!b->ok || off + n > RS_BUF || b->view_count >= RS_MAX * 4) {
        b->ok = 0;
        return -1;
    }
    memcpy(b->buf + off, data, n);
    b->len = off + n;
    b->views[b->view_count] = (rs_view){off, n, target};
    return b->view_count++;
}

static inline int rs_acc_add(rs_builder *b, int view, int comps, int component, int count, const float *minmax_src)
{
    if (!b->ok || view < 0 || b->acc_count >= RS_MAX * 4) {
        b->ok = 0;
        return -1;
    }
    rs_acc *a = &b->accs[b->acc_count];
    memset(a, 0, sizeof *a);
    a->view = view, a->type_comps = comps, a->component = component, a->count = count;
    if (minmax_src && comps == 3) {
        a->has_minmax = 1;
        for (int k = 0; k < 3; k++)
            a->mn[k] = INFINITY, a->mx[k] = -INFINITY;
        for (int i = 0; i < count; i++)
            for (int k = 0; k < 3; k++) {
                a->mn[k] = fmin(a->mn[k], minmax_src[3 * i + k]);
                a->mx[k] = fmax(a->mx[k], minmax_src[3 * i + k]);
            }
    }
    return b->acc_count++;
}

static inline int rs_material(rs_builder *b, double r, double g, double bl, double metallic, double roughness)
{
    if (b->mat_count >= RS_MAX) {
        b->ok = 0;
        return -1;
    }
    rs_mat *m = &b->mats[b->mat_count];
    memset(m, 0, sizeof *m);
    m->base[0] = r, m->base[1] = g, m->base[2] = bl;
    m->metallic = metallic, m->roughness = roughness, m->strength = 1.0;
    return b->mat_count++;
}

static inline int rs_emissive(rs_builder *b, double r, double g, double bl, double strength)
{
    int m = rs_material(b, 0, 0, 0, 0, 1);
    if (m >= 0) {
        b->mats[m].emissive[0] = r, b->mats[m].emissive[1] = g, b->mats[m].emissive[2] = bl;
        b->mats[m].strength = strength;
    }
    return m;
}

/* A mesh of nv vertices (nrm may be NULL) and ni uint32 indices. */
static inline int rs_mesh_add(rs_builder *b, const float *pos, const float *nrm, int nv, const uint32_t *idx, int ni,
                              int material)
{
    if (b->mesh_count >= RS_MAX) {
        b->ok = 0;
        return -1;
    }
    rs_mesh *m = &b->meshes[b->mesh_count];
    m->pos = rs_acc_add(b, rs_view_add(b, pos, (size_t)nv * 12, 34962), 3, 5126, nv, pos);
    m->nrm = nrm ? rs_acc_add(b, rs_view_add(b, nrm, (size_t)nv * 12, 34962), 3, 5126, nv, NULL) : -1;
    m->idx = rs_acc_add(b, rs_view_add(b, idx, (size_t)ni * 4, 34963), 1, 5125, ni, NULL);
    m->material = material;
    return b->mesh_count++;
}

/* A quad a b c d (counter-clockwise seen from the side it faces), flat normal. */
static inline int rs_quad(rs_builder *b, const float a[3], const float bb[3], const float c[3], const float d[3],
                          int material)
{
    float p[12], n[12];
    const float *v[4] = {a, bb, c, d};
    float e1[3], e2[3], nn[3];
    for (int k = 0; k < 3; k++)
        e1[k] = bb[k] - a[k], e2[k] = c[k] - a[k];
    nn[0] = e1[1] * e2[2] - e1[2] * e2[1], nn[1] = e1[2] * e2[0] - e1[0] * e2[2], nn[2] = e1[0] * e2[1] - e1[1] * e2[0];
    float l = sqrtf(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 3; k++) {
            p[3 * i + k] = v[i][k];
            n[3 * i + k] = l > 0 ? nn[k] / l : 0.0f;
        }
    uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    return rs_mesh_add(b, p, n, 4, idx, 6, material);
}

/* An axis-aligned box [lo, hi] with faces toward the inside (inward) or the
 * outside; skip: a bit mask of faces left out (1 -X, 2 +X, 4 -Y, 8 +Y, 16 -Z, 32 +Z).
 * One mesh of up to 12 triangles, flat normals. */
static inline int rs_box(rs_builder *b, const float lo[3], const float hi[3], int inward, int skip, int material)
{
    float v[8][3];
    test_box_corners(lo, hi, v);
    const int (*f)[4] = test_box_face;
    static const float fn[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    float p[24 * 3], n[24 * 3];
    uint32_t idx[36];
    int nv = 0, ni = 0;
    for (int k = 0; k < 6; k++) {
        if (skip & (1 << k))
            continue;
        for (int q = 0; q < 4; q++) {
            int src = inward ? f[k][3 - q] : f[k][q];
            for (int c = 0; c < 3; c++) {
                p[3 * (nv + q) + c] = v[src][c];
                n[3 * (nv + q) + c] = inward ? -fn[k][c] : fn[k][c];
            }
        }
        uint32_t t[6] = {0, 1, 2, 0, 2, 3};
        for (int q = 0; q < 6; q++)
            idx[ni++] = (uint32_t)nv + t[q];
        nv += 4;
    }
    return rs_mesh_add(b, p, n, nv, idx, ni, material);
}

/* A UV sphere (outward, smooth normals) of radius r at the origin of its node. */
static inline int rs_sphere(rs_builder *b, double r, int nu, int nv, int material)
{
    int n = (nu + 1) * (nv + 1);
    float *p = malloc((size_t)n * 12), *nn = malloc((size_t)n * 12);
    uint32_t *idx = malloc((size_t)nu * nv * 6 * 4);
    int ni = 0, m = -1;
    if (p && nn && idx) {
        for (int j = 0; j <= nv; j++)
            for (int i = 0; i <= nu; i++) {
                double th = RS_PI * j / nv, ph = 2 * RS_PI * i / nu;
                double d[3] = {sin(th) * cos(ph), cos(th), sin(th) * sin(ph)};
                for (int k = 0; k < 3; k++) {
                    nn[3 * (j * (nu + 1) + i) + k] = (float)d[k];
                    p[3 * (j * (nu + 1) + i) + k] = (float)(r * d[k]);
                }
            }
        for (int j = 0; j < nv; j++)
            for (int i = 0; i < nu; i++) {
                uint32_t a = (uint32_t)(j * (nu + 1) + i), c = a + (uint32_t)nu + 1;
                if (j > 0)
                    idx[ni++] = a, idx[ni++] = a + 1, idx[ni++] = c;
                if (j < nv - 1)
                    idx[ni++] = a + 1, idx[ni++] = c + 1, idx[ni++] = c;
            }
        m = rs_mesh_add(b, p, nn, n, idx, ni, material);
    } else {
        b->ok = 0;
    }
    free(p);
    free(nn);
    free(idx);
    return m;
}

static inline int rs_node_add(rs_builder *b, const char *name, int mesh, double tx, double ty, double tz, int dynamic)
{
    if (b->node_count >= RS_MAX) {
        b->ok = 0;
        return -1;
    }
    rs_node *n = &b->nodes[b->node_count];
    memset(n, 0, sizeof *n);
    snprintf(n->name, sizeof n->name, "%s", name);
    n->mesh = mesh, n->light = -1, n->anim = -1;
    n->t[0] = tx, n->t[1] = ty, n->t[2] = tz;
    n->r[3] = 1.0;
    n->s[0] = n->s[1] = n->s[2] = 1.0;
    n->dynamic = dynamic;
    return b->node_count++;
}

/* Make `child` a child of `parent`. */
static inline void rs_parent(rs_builder *b, int parent, int child)
{
    if (parent < 0 || child < 0 || b->nodes[parent].child_count >= RS_MAX) {
        b->ok = 0;
        return;
    }
    b->nodes[parent].children[b->nodes[parent].child_count++] = child;
    b->nodes[child].is_child = 1;
}

static inline int rs_point_light(rs_builder *b, double x, double y, double z, double r, double g, double bl,
                                 double intensity)
{
    if (b->light_count >= RS_MAX) {
        b->ok = 0;
        return -1;
    }
    b->lights[b->light_count][0] = r, b->lights[b->light_count][1] = g, b->lights[b->light_count][2] = bl;
    b->lights[b->light_count][3] = intensity;
    int n = rs_node_add(b, "light", -1, x, y, z, 0);
    if (n >= 0)
        b->nodes[n].light = b->light_count;
    b->light_count++;
    return n;
}

/* A STEP translation animation of node: keys at times 0, 1, ..., n - 1. */
static inline void rs_step_animation(rs_builder *b, int node, const float *translations, int n)
{
    float *times = malloc((size_t)n * 4);
    if (!times || node < 0 || b->anim_count >= RS_MAX) {
        free(times);
        b->ok = 0;
        return;
    }
    for (int i = 0; i < n; i++)
        times[i] = (float)i;
    rs_anim *a = &b->anims[b->anim_count];
    a->node = node;
    a->input = rs_acc_add(b, rs_view_add(b, times, (size_t)n * 4, 0), 1, 5126, n, NULL);
    a->output = rs_acc_add(b, rs_view_add(b, translations, (size_t)n * 12, 0), 3, 5126, n, NULL);
    if (a->input >= 0) {
        b->accs[a->input].has_minmax = 2; /* scalar min/max (required for animation inputs) */
        b->accs[a->input].mn[0] = 0;
        b->accs[a->input].mx[0] = n - 1;
    }
    b->nodes[node].anim = b->anim_count++;
    free(times);
}

/* A closed Cornell-like room [-s, s]^3 (inward walls: white floor, ceiling,
 * back and front, red -X, green +X), an emissive quad just under the ceiling
 * (edge s / 2, radiance (1, 0.9, 0.8) x 8), a static block on the floor, and
 * a dynamic UV sphere (radius r s at c s) of material `sphere_mat` (-1: a
 * silver-like metal of roughness `roughness`, base colour = silver's F0).
 * Returns the sphere's node; *metal receives its material. */
static inline int rs_cornell(rs_builder *b, double s, const double c[3], double r, double roughness, int sphere_mat,
                             int *metal)
{
    int white = rs_material(b, 0.725, 0.71, 0.68, 0, 1), red = rs_material(b, 0.63, 0.065, 0.05, 0, 1);
    int green = rs_material(b, 0.14, 0.45, 0.091, 0, 1), light = rs_emissive(b, 1.0, 0.9, 0.8, 8.0);
    int m = sphere_mat >= 0 ? sphere_mat : rs_material(b, 0.9894, 0.984, 0.9778, 1.0, roughness);
    float S = (float)s;
    float v[8][3];
    for (int i = 0; i < 8; i++)
        v[i][0] = (i & 1) ? S : -S, v[i][1] = (i & 2) ? S : -S, v[i][2] = (i & 4) ? S : -S;
    /* faces seen from inside: counter-clockwise */
    int walls[6] = {rs_quad(b, v[0], v[2], v[6], v[4], red),   /* -X */
                    rs_quad(b, v[1], v[5], v[7], v[3], green), /* +X */
                    rs_quad(b, v[0], v[4], v[5], v[1], white), /* -Y floor */
                    rs_quad(b, v[2], v[3], v[7], v[6], white), /* +Y ceiling */
                    rs_quad(b, v[0], v[1], v[3], v[2], white), /* -Z */
                    rs_quad(b, v[4], v[6], v[7], v[5], white)};/* +Z */
    int room = rs_node_add(b, "room", -1, 0, 0, 0, 0);
    for (int k = 0; k < 6; k++)
        rs_parent(b, room, rs_node_add(b, "wall", walls[k], 0, 0, 0, 0));
    float h = 0.25f * S, y = 0.998f * S;
    float l0[3] = {-h, y, -h}, l1[3] = {h, y, -h}, l2[3] = {h, y, h}, l3[3] = {-h, y, h};
    rs_parent(b, room, rs_node_add(b, "light", rs_quad(b, l0, l1, l2, l3, light), 0, 0, 0, 0));
    float lo[3] = {-0.7f * S, -S, -0.2f * S}, hi[3] = {-0.2f * S, -0.2f * S, 0.4f * S};
    rs_parent(b, room, rs_node_add(b, "block", rs_box(b, lo, hi, 0, 0, white), 0, 0, 0, 0));
    int sphere = rs_node_add(b, "sphere", rs_sphere(b, r * s, 32, 16, m), c[0] * s, c[1] * s, c[2] * s, 1);
    if (metal)
        *metal = m;
    return sphere;
}

static inline void rs__b64(FILE *f, const unsigned char *d, size_t n)
{
    static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)d[i] << 16 | (i + 1 < n ? (uint32_t)d[i + 1] << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
        fputc(t[(v >> 18) & 63], f);
        fputc(t[(v >> 12) & 63], f);
        fputc(i + 1 < n ? t[(v >> 6) & 63] : '=', f);
        fputc(i + 2 < n ? t[v & 63] : '=', f);
    }
}

static inline const char *rs__type(int comps) { return comps == 1 ? "SCALAR" : (comps == 2 ? "VEC2" : "VEC3"); }

/* Write the scene (every root node in scene 0); returns 1 on success. */
static inline int rs_write(const rs_builder *b, const char *path)
{
    if (!b->ok)
        return 0;
    FILE *f = fopen(path, "w");
    if (!f)
        return 0;
    fprintf(f, "{\"asset\":{\"version\":\"2.0\",\"generator\":\"tests/lib/ref_scene.h\"},\n");
    fprintf(f, "\"extensionsUsed\":[\"BURNISH_metals\",\"KHR_materials_emissive_strength\"%s],\n",
            b->light_count ? ",\"KHR_lights_punctual\"" : "");
    fprintf(f, "\"scene\":0,\"scenes\":[{\"nodes\":[");
    int first = 1;
    for (int i = 0; i < b->node_count; i++)
        if (!b->nodes[i].is_child) {
            fprintf(f, "%s%d", first ? "" : ",", i);
            first = 0;
        }
    fprintf(f, "]}],\n\"nodes\":[");
    for (int i = 0; i < b->node_count; i++) {
        const rs_node *n = &b->nodes[i];
        fprintf(f, "%s{\"name\":\"%s\",\"translation\":[%.9g,%.9g,%.9g],\"rotation\":[%.9g,%.9g,%.9g,%.9g],"
                   "\"scale\":[%.9g,%.9g,%.9g]",
                i ? "," : "", n->name, n->t[0], n->t[1], n->t[2], n->r[0], n->r[1], n->r[2], n->r[3], n->s[0], n->s[1],
                n->s[2]);
        if (n->mesh >= 0)
            fprintf(f, ",\"mesh\":%d", n->mesh);
        if (n->child_count) {
            fprintf(f, ",\"children\":[");
            for (int k = 0; k < n->child_count; k++)
                fprintf(f, "%s%d", k ? "," : "", n->children[k]);
            fprintf(f, "]");
        }
        int ext = n->dynamic || n->light >= 0;
        if (ext) {
            fprintf(f, ",\"extensions\":{");
            if (n->dynamic)
                fprintf(f, "\"BURNISH_metals\":{\"dynamic\":true}%s", n->light >= 0 ? "," : "");
            if (n->light >= 0)
                fprintf(f, "\"KHR_lights_punctual\":{\"light\":%d}", n->light);
            fprintf(f, "}");
        }
        fprintf(f, "}");
    }
    fprintf(f, "],\n\"meshes\":[");
    for (int i = 0; i < b->mesh_count; i++) {
        const rs_mesh *m = &b->meshes[i];
        fprintf(f, "%s{\"primitives\":[{\"attributes\":{\"POSITION\":%d", i ? "," : "", m->pos);
        if (m->nrm >= 0)
            fprintf(f, ",\"NORMAL\":%d", m->nrm);
        fprintf(f, "},\"indices\":%d", m->idx);
        if (m->material >= 0)
            fprintf(f, ",\"material\":%d", m->material);
        fprintf(f, "}]}");
    }
    fprintf(f, "],\n\"materials\":[");
    for (int i = 0; i < b->mat_count; i++) {
        const rs_mat *m = &b->mats[i];
        fprintf(f, "%s{\"pbrMetallicRoughness\":{\"baseColorFactor\":[%.9g,%.9g,%.9g,1],\"metallicFactor\":%.9g,"
                   "\"roughnessFactor\":%.9g}",
                i ? "," : "", m->base[0], m->base[1], m->base[2], m->metallic, m->roughness);
        if (m->emissive[0] > 0 || m->emissive[1] > 0 || m->emissive[2] > 0)
            fprintf(f, ",\"emissiveFactor\":[%.9g,%.9g,%.9g],\"extensions\":{\"KHR_materials_emissive_strength\":"
                       "{\"emissiveStrength\":%.9g}}",
                    m->emissive[0], m->emissive[1], m->emissive[2], m->strength);
        if (m->double_sided)
            fprintf(f, ",\"doubleSided\":true");
        fprintf(f, "}");
    }
    fprintf(f, "],\n\"accessors\":[");
    for (int i = 0; i < b->acc_count; i++) {
        const rs_acc *a = &b->accs[i];
        fprintf(f, "%s{\"bufferView\":%d,\"componentType\":%d,\"count\":%d,\"type\":\"%s\"", i ? "," : "", a->view,
                a->component, a->count, rs__type(a->type_comps));
        if (a->has_minmax == 1)
            fprintf(f, ",\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]", a->mn[0], a->mn[1], a->mn[2], a->mx[0],
                    a->mx[1], a->mx[2]);
        else if (a->has_minmax == 2)
            fprintf(f, ",\"min\":[%.9g],\"max\":[%.9g]", a->mn[0], a->mx[0]);
        fprintf(f, "}");
    }
    fprintf(f, "],\n\"bufferViews\":[");
    for (int i = 0; i < b->view_count; i++) {
        fprintf(f, "%s{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu", i ? "," : "", b->views[i].offset,
                b->views[i].length);
        if (b->views[i].target)
            fprintf(f, ",\"target\":%d", b->views[i].target);
        fprintf(f, "}");
    }
    fprintf(f, "],\n\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,", b->len);
    rs__b64(f, b->buf, b->len);
    fprintf(f, "\"}]");
    if (b->anim_count) {
        fprintf(f, ",\n\"animations\":[");
        for (int i = 0; i < b->anim_count; i++)
            fprintf(f, "%s{\"channels\":[{\"sampler\":0,\"target\":{\"node\":%d,\"path\":\"translation\"}}],"
                       "\"samplers\":[{\"input\":%d,\"output\":%d,\"interpolation\":\"STEP\"}]}",
                    i ? "," : "", b->anims[i].node, b->anims[i].input, b->anims[i].output);
        fprintf(f, "]");
    }
    if (b->light_count) {
        fprintf(f, ",\n\"extensions\":{\"KHR_lights_punctual\":{\"lights\":[");
        for (int i = 0; i < b->light_count; i++)
            fprintf(f, "%s{\"type\":\"point\",\"color\":[%.9g,%.9g,%.9g],\"intensity\":%.9g}", i ? "," : "",
                    b->lights[i][0], b->lights[i][1], b->lights[i][2], b->lights[i][3]);
        fprintf(f, "]}}");
    }
    fprintf(f, "}\n");
    return fclose(f) == 0;
}

#endif
