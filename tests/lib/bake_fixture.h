/* bake_fixture.h: synthetic static scenes for the baker's unit tests, built
 * straight into a scn_scene (no glTF): an axis-aligned room with inward
 * walls, optional emissive ceiling quad and an inner block. Header-only. */
#ifndef BAKE_FIXTURE_H
#define BAKE_FIXTURE_H

#include <stdlib.h>
#include <math.h>
#include <string.h>

#include "bake.h"
#include "test_box.h"

typedef struct bake_fixture_desc {
    double size;            /* edge of the cubic room, centred at the origin */
    float wall_albedo[3];   /* the walls' Lambertian albedo (base colour, metallic 0) */
    int left_red_right_green; /* Cornell colours on -X (red 0.63,0.065,0.05) / +X (green 0.14,0.45,0.091) */
    float light_radiance[3];/* emissive quad under the ceiling (0 = none) */
    double light_size;      /* edge of the light quad */
    int block;              /* 1: a box of half the room's height on the floor at (-0.2, -0.2) size */
    int open_top;           /* 1: no ceiling (rays escape to the sky) */
} bake_fixture_desc;

/* material 0 walls, 1 red, 2 green, 3 light, 4 block */
static inline void bake_fixture__quad(scn_scene *s, size_t *t, const float a[3], const float b[3], const float c[3],
                                      const float d[3], int mat)
{
    /* two triangles a b c, a c d; normals from the winding (a, b, c counter-clockwise seen from the front) */
    const float *tri[2][3] = {{a, b, c}, {a, c, d}};
    for (int k = 0; k < 2; k++) {
        float *p = s->position + 9 * *t, *n = s->normal + 9 * *t;
        float e1[3], e2[3], nn[3];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                p[3 * i + j] = tri[k][i][j];
        for (int j = 0; j < 3; j++) {
            e1[j] = p[3 + j] - p[j];
            e2[j] = p[6 + j] - p[j];
        }
        nn[0] = e1[1] * e2[2] - e1[2] * e2[1];
        nn[1] = e1[2] * e2[0] - e1[0] * e2[2];
        nn[2] = e1[0] * e2[1] - e1[1] * e2[0];
        float l = sqrtf(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                n[3 * i + j] = nn[j] / l;
        s->material[*t] = mat;
        s->node[*t] = 0;
        (*t)++;
    }
}

/* An inward-facing axis-aligned box [lo, hi] (faces point inside) or outward (sign -1). */
static inline void bake_fixture__box(scn_scene *s, size_t *t, const float lo[3], const float hi[3], int inward,
                                     const int mat[6], int skip_top)
{
    float v[8][3];
    test_box_corners(lo, hi, v);
    const int (*f)[4] = test_box_face;
    for (int k = 0; k < 6; k++) {
        if (skip_top && k == 3)
            continue;
        if (inward)
            bake_fixture__quad(s, t, v[f[k][3]], v[f[k][2]], v[f[k][1]], v[f[k][0]], mat[k]);
        else
            bake_fixture__quad(s, t, v[f[k][0]], v[f[k][1]], v[f[k][2]], v[f[k][3]], mat[k]);
    }
}

/* Fill s (zeroed first) with the room; returns 0 on out of memory. The
 * Embree scene is NOT built: call scn_trace_build(s, threads, err). Free it
 * with scn_scene_free. */
static inline int bake_fixture_room(scn_scene *s, const bake_fixture_desc *d)
{
    memset(s, 0, sizeof *s);
    size_t cap = 12 + 2 + 12;
    s->position = calloc(cap * 9, sizeof(float));
    s->normal = calloc(cap * 9, sizeof(float));
    s->uv0 = calloc(cap * 6, sizeof(float));
    s->material = calloc(cap, sizeof(int32_t));
    s->node = calloc(cap, sizeof(int32_t));
    s->materials = calloc(5, sizeof(scn_material));
    if (!s->position || !s->normal || !s->uv0 || !s->material || !s->node || !s->materials)
        return 0;
    s->material_count = 5;
    for (int m = 0; m < 5; m++) {
        scn_material *mm = &s->materials[m];
        mm->gltf_index = m;
        mm->base_tex = mm->mr_tex = mm->emissive_tex = -1;
        mm->base_color[3] = 1.0f;
        mm->roughness = 1.0f;
        for (int c = 0; c < 3; c++)
            mm->base_color[c] = d->wall_albedo[c];
    }
    static const float red[3] = {0.63f, 0.065f, 0.05f}, green[3] = {0.14f, 0.45f, 0.091f};
    if (d->left_red_right_green)
        for (int c = 0; c < 3; c++) {
            s->materials[1].base_color[c] = red[c];
            s->materials[2].base_color[c] = green[c];
        }
    for (int c = 0; c < 3; c++) {
        s->materials[3].base_color[c] = 0.0f;
        s->materials[3].emission[c] = d->light_radiance[c];
    }
    float h = (float)(d->size / 2);
    float lo[3] = {-h, -h, -h}, hi[3] = {h, h, h};
    int wm[6] = {d->left_red_right_green ? 1 : 0, d->left_red_right_green ? 2 : 0, 0, 0, 0, 0};
    size_t t = 0;
    bake_fixture__box(s, &t, lo, hi, 1, wm, d->open_top);
    if (d->light_radiance[0] > 0 || d->light_radiance[1] > 0 || d->light_radiance[2] > 0) {
        float l = (float)(d->light_size / 2), y = h * 0.99f;
        float a[3] = {-l, y, -l}, b[3] = {l, y, -l}, c[3] = {l, y, l}, e[3] = {-l, y, l};
        bake_fixture__quad(s, &t, a, b, c, e, 3); /* faces down (-Y) */
    }
    if (d->block) {
        float blo[3] = {-0.35f * h, -h, -0.35f * h}, bhi[3] = {0.05f * h, 0.0f, 0.05f * h};
        int bm[6] = {4, 4, 4, 4, 4, 4};
        bake_fixture__box(s, &t, blo, bhi, 0, bm, 0);
    }
    s->tri_count = t;
    for (int k = 0; k < 3; k++) {
        s->bounds_min[k] = -h;
        s->bounds_max[k] = h;
    }
    s->diagonal = d->size * 1.7320508075688772;
    return 1;
}

#endif
