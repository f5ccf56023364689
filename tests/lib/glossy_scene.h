/* glossy_scene.h: the analytic environment of the Thesis III tests
 * (unit_glossy.c, test_parity_glossy.c): the room of reflect_scene.h
 * ([-1, 1]^3, optionally with the inner block and the skylight) seen from the
 * probe position, as a complete radiance chain: level 0 holds the exact
 * distance and the radiance (hit + 1) / 2 of the point seen along each texel
 * centre (sky texels: `far` and SKY), and every further level is the spec's
 * box rule (#the-radiance-chain: solid-angle-weighted means, distances over
 * the children below far). Include after bn_test.h. */
#ifndef BN_TEST_GLOSSY_SCENE_H
#define BN_TEST_GLOSSY_SCENE_H

#include "reflect_scene.h"

/* The radiance the room emits at a point y of its walls (or of the block). */
static inline bn_vec3d room_radiance(bn_vec3d y)
{
    return bn_v3d((y.x + 1.0) * 0.5, (y.y + 1.0) * 0.5, (y.z + 1.0) * 0.5);
}

/* Level l + 1 from level l by the spec's rule. */
static void glossy_downsample(bn_cube_chain *c, double far)
{
    for (int l = 0; l + 1 < c->levels; l++) {
        const bn_cube_level *A = &c->level[l];
        bn_cube_level *B = &c->level[l + 1];
        int na = A->size, nb = B->size;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < nb; j++)
                for (int i = 0; i < nb; i++) {
                    double rgb[3] = {0, 0, 0}, ws = 0, ds = 0, dw = 0;
                    for (int b = 0; b < 2; b++)
                        for (int a = 0; a < 2; a++) {
                            int ci = 2 * i + a, cj = 2 * j + b;
                            double w = bn_cube_texel_solid_angle(ci, cj, na);
                            size_t k = ((size_t)f * na + cj) * na + ci;
                            for (int ch = 0; ch < 3; ch++)
                                rgb[ch] += w * A->rgb[3 * k + ch];
                            ws += w;
                            if (A->distance[k] < far) {
                                ds += w * A->distance[k];
                                dw += w;
                            }
                        }
                    size_t k = ((size_t)f * nb + j) * nb + i;
                    for (int ch = 0; ch < 3; ch++)
                        B->rgb[3 * k + ch] = (float)(rgb[ch] / ws);
                    B->distance[k] = dw > 0 ? (float)(ds / dw) : (float)far;
                }
    }
}

/* The complete chain of the scene seen from o, level 0 of n texels. */
static void glossy_build_chain(bn_cube_chain *c, const scene *sc, bn_vec3d o, int n)
{
    int levels = 1;
    while ((n >> (levels - 1)) > 1)
        levels++;
    bn_error e = {0};
    CHECK(bn_cube_chain_alloc(c, n, levels, 1, &e) == BN_OK);
    bn_cube_level *L = &c->level[0];
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                size_t k = ((size_t)f * n + j) * n + i;
                bn_vec3d u = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
                double D = exact_dist(sc, o, u);
                if (isinf(D)) {
                    L->distance[k] = (float)REFLECT_FAR;
                    memcpy(L->rgb + 3 * k, SKY, sizeof SKY);
                    continue;
                }
                bn_vec3d rad = room_radiance(bn_madd3d(o, u, D));
                L->distance[k] = (float)D;
                L->rgb[3 * k + 0] = (float)rad.x;
                L->rgb[3 * k + 1] = (float)rad.y;
                L->rgb[3 * k + 2] = (float)rad.z;
            }
    glossy_downsample(c, REFLECT_FAR);
}

#endif
