/* reflect_scene.h: the analytic scene of the Thesis II tests (unit_reflect.c,
 * test_parity_reflect.c): the box room [-1, 1]^3 with an optional inner
 * block and skylight, its exact distances, and the distance impostor built
 * from them. Include after bn_test.h. */
#ifndef BN_TEST_REFLECT_SCENE_H
#define BN_TEST_REFLECT_SCENE_H

#include <math.h>
#include <string.h>

#include "bn/bn_cubemap.h"
#include "bn/bn_exr.h"
#include "bn/bn_math.h"

#define REFLECT_FAR 100.0


typedef struct scene {
    int block, skylight;
} scene;

static const double BLOCK_MIN[3] = {0.25, -1.0, -0.75}, BLOCK_MAX[3] = {0.75, -0.35, -0.2};
static const double HOLE[2][2] = {{-0.5, 0.3}, {-0.2, 0.6}}; /* skylight: x and z ranges at y = 1 */
static const float SKY[3] = {2.0f, 3.0f, 4.0f};
static const bn_vec3d PROBE = {0.1, -0.05, 0.12};

static double comp(bn_vec3d v, int i) { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }

/* Distance along unit u from P (inside the room, outside the block) to the
 * first surface; INFINITY through the skylight. */
static double exact_dist(const scene *sc, bn_vec3d P, bn_vec3d u)
{
    double t = INFINITY;
    int axis = -1;
    for (int i = 0; i < 3; i++) {
        double ui = comp(u, i), pi = comp(P, i);
        if (ui == 0.0)
            continue;
        double ti = ((ui > 0 ? 1.0 : -1.0) - pi) / ui;
        if (ti < t)
            t = ti, axis = i;
    }
    if (sc->skylight && axis == 1 && u.y > 0) {
        double hx = P.x + u.x * t, hz = P.z + u.z * t;
        if (hx > HOLE[0][0] && hx < HOLE[0][1] && hz > HOLE[1][0] && hz < HOLE[1][1])
            t = INFINITY;
    }
    if (sc->block) {
        double tn = -INFINITY, tf = INFINITY;
        for (int i = 0; i < 3; i++) {
            double ui = comp(u, i), pi = comp(P, i);
            if (ui == 0.0) {
                if (pi < BLOCK_MIN[i] || pi > BLOCK_MAX[i])
                    tn = INFINITY;
                continue;
            }
            double a = (BLOCK_MIN[i] - pi) / ui, b = (BLOCK_MAX[i] - pi) / ui;
            if (a > b) {
                double s = a;
                a = b, b = s;
            }
            tn = a > tn ? a : tn;
            tf = b < tf ? b : tf;
        }
        if (tn <= tf && tn > 0 && tn < t)
            t = tn;
    }
    return t;
}

static int in_block(bn_vec3d p)
{
    return p.x >= BLOCK_MIN[0] && p.x <= BLOCK_MAX[0] && p.y >= BLOCK_MIN[1] && p.y <= BLOCK_MAX[1] &&
           p.z >= BLOCK_MIN[2] && p.z <= BLOCK_MAX[2];
}

/* The impostor of the scene seen from o: one level of n x n faces. */
static void build_level(bn_cube_chain *c, const scene *sc, bn_vec3d o, int n)
{
    bn_error e = {0};
    CHECK(bn_cube_chain_alloc(c, n, 1, 1, &e) == BN_OK);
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
                bn_vec3d h = bn_madd3d(o, u, D);
                L->distance[k] = (float)D;
                L->rgb[3 * k + 0] = (float)((h.x + 1.0) * 0.5);
                L->rgb[3 * k + 1] = (float)((h.y + 1.0) * 0.5);
                L->rgb[3 * k + 2] = (float)((h.z + 1.0) * 0.5);
            }
}


/* A uniform random unit direction. */
static bn_vec3d rand_dir(bn_test_rng *rng)
{
    double z = 2.0 * bn_test_uniform(rng) - 1.0, ph = 2.0 * BN_PI * bn_test_uniform(rng);
    double r = sqrt(fmax(0.0, 1.0 - z * z));
    return bn_v3d(r * cos(ph), r * sin(ph), z);
}

#endif
