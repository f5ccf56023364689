/* unit_probe_check.c: the probe-image rules shared by the validator and the
 * runtime loader (core/include/bn/bn_probe_check.h): level count and sizes,
 * the distance channel, negative radiance, 0 < distance <= far with far
 * rounded to binary32, one report per kind of fault, first_only. */
#include <float.h>
#include <math.h>

#include "bn/bn_cubemap.h"
#include "bn/bn_probe_check.h"
#include "bn_test.h"

typedef struct seen {
    int count;
    bn_diag_id id[8];
} seen;

static void record(void *user, bn_diag_id id, const char *msg)
{
    seen *s = user;
    CHECK(msg && msg[0]);
    if (s->count < 8)
        s->id[s->count] = id;
    s->count++;
}

/* A radiance chain of faces 4, 2, 1, every radiance 0.5, every distance d. */
static void make_chain(bn_cube_chain *c, int with_distance, float d)
{
    bn_error err = {0};
    CHECK(bn_cube_chain_alloc(c, 4, 3, with_distance, &err) == BN_OK);
    for (int l = 0; l < c->levels; l++) {
        size_t n = (size_t)6 * c->level[l].size * c->level[l].size;
        for (size_t t = 0; t < 3 * n; t++)
            c->level[l].rgb[t] = 0.5f;
        for (size_t t = 0; with_distance && t < n; t++)
            c->level[l].distance[t] = d;
    }
}

static int check(const bn_cube_chain *c, bn_probe_chain_want w, int first_only, seen *s)
{
    s->count = 0;
    return bn_probe_chain_check(c, &w, first_only, record, s);
}

int main(void)
{
    bn_cube_chain c;
    seen s;
    const double far_d = 0.1; /* not representable in binary32: (float)0.1 > 0.1 */
    CHECK((double)(float)far_d > far_d);

    /* valid, the sky texels at exactly (float)far */
    make_chain(&c, 1, (float)far_d);
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 1, far_d}, 0, &s) == 0 && s.count == 0);
    /* the next float above (float)far is a fault, reported once */
    c.level[1].distance[5] = nextafterf((float)far_d, INFINITY);
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 1, far_d}, 0, &s) == 1 && s.id[0] == BN_DIAG_PROBE_DISTANCE_INVALID);
    c.level[2].distance[0] = -1.0f; /* a second bad distance: still one report */
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 1, far_d}, 0, &s) == 1);
    /* far unknown (<= 0): the range is not checked */
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 1, 0.0}, 0, &s) == 0);
    c.level[1].distance[5] = 0.0f; /* 0 is outside (0, far] */
    c.level[2].distance[0] = 0.05f;
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 1, far_d}, 0, &s) == 1 && s.id[0] == BN_DIAG_PROBE_DISTANCE_INVALID);
    c.level[1].distance[5] = 0.05f;

    /* negative radiance, then both faults, then first_only */
    c.level[2].rgb[4] = -FLT_MIN;
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 1, far_d}, 0, &s) == 1 && s.id[0] == BN_DIAG_PROBE_RADIANCE_NEGATIVE);
    c.level[0].distance[7] = 1.0f;
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 1, far_d}, 0, &s) == 2);
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 1, far_d}, 1, &s) == 1 && s.count == 1);

    /* sizes: wrong level count, wrong level-0 size; texels still scanned */
    CHECK(check(&c, (bn_probe_chain_want){4, 2, 1, far_d}, 0, &s) == 3 && s.id[0] == BN_DIAG_PROBE_IMAGE_SIZE);
    CHECK(check(&c, (bn_probe_chain_want){8, 3, 1, far_d}, 1, &s) == 1 && s.id[0] == BN_DIAG_PROBE_IMAGE_SIZE);
    bn_cube_chain_free(&c);

    /* a radiance chain without distances; a specular chain needs none */
    make_chain(&c, 0, 0.0f);
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 1, far_d}, 0, &s) == 1 && s.id[0] == BN_DIAG_RESOURCE_NOT_EXR);
    CHECK(check(&c, (bn_probe_chain_want){4, 3, 0, 0.0}, 0, &s) == 0);
    /* a NULL sink only counts */
    bn_probe_chain_want w = {4, 3, 1, far_d};
    CHECK(bn_probe_chain_check(&c, &w, 0, NULL, NULL) == 1);
    bn_cube_chain_free(&c);

    /* the full mip chain's level count */
    CHECK(bn_cube_mip_levels(1) == 1 && bn_cube_mip_levels(2) == 2 && bn_cube_mip_levels(128) == 8);
    CHECK(bn_cube_mip_levels(0) == 1 && bn_cube_mip_levels(-4) == 1 && bn_cube_mip_levels(6) == 3);
    CHECK(bn_cube_mip_levels(8192) == 14);
    return bn_test_report("unit_probe_check");
}
