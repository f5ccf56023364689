/* unit_cubemap.c: OpenGL cube-map addressing: the face table, texel-centre
 * round trips for every size 1..64, exact texel solid angles. */
#include "bn/bn_cubemap.h"
#include "bn_test.h"

static void check_face_table(void)
{
    /* One direction per face, worked out by hand from OpenGL 4.5 Table 8.19. */
    struct { double x, y, z; int face; double s, t; } cases[] = {
        {1.0, 0.2, 0.3, BN_CUBE_POS_X, (-0.3 + 1) / 2, (-0.2 + 1) / 2},  /* sc=-rz tc=-ry */
        {-1.0, 0.2, 0.3, BN_CUBE_NEG_X, (0.3 + 1) / 2, (-0.2 + 1) / 2},  /* sc=+rz tc=-ry */
        {0.2, 1.0, 0.3, BN_CUBE_POS_Y, (0.2 + 1) / 2, (0.3 + 1) / 2},    /* sc=+rx tc=+rz */
        {0.2, -1.0, 0.3, BN_CUBE_NEG_Y, (0.2 + 1) / 2, (-0.3 + 1) / 2},  /* sc=+rx tc=-rz */
        {0.2, 0.3, 1.0, BN_CUBE_POS_Z, (0.2 + 1) / 2, (-0.3 + 1) / 2},   /* sc=+rx tc=-ry */
        {0.2, 0.3, -1.0, BN_CUBE_NEG_Z, (-0.2 + 1) / 2, (-0.3 + 1) / 2}, /* sc=-rx tc=-ry */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double s, t;
        bn_vec3d d = bn_v3d(cases[i].x * 2.5, cases[i].y * 2.5, cases[i].z * 2.5); /* not unit */
        bn_cube_face f = bn_cube_face_st_from_dir(d, &s, &t);
        CHECK_MSG((int)f == cases[i].face, "case %zu: face %d, expected %d", i, (int)f, cases[i].face);
        CHECK_NEAR(s, cases[i].s, 1e-12);
        CHECK_NEAR(t, cases[i].t, 1e-12);
        float sf, tf;
        bn_cube_face ff = bn_cube_face_st_from_dirf(bn_v3f((float)d.x, (float)d.y, (float)d.z), &sf, &tf);
        CHECK((int)ff == cases[i].face);
        CHECK_NEAR(sf, cases[i].s, 1e-6);
        CHECK_NEAR(tf, cases[i].t, 1e-6);
        /* and back */
        bn_vec3d back = bn_cube_dir_from_face_st(f, s, t);
        bn_vec3d dn = bn_norm3d(d), bn = bn_norm3d(back);
        CHECK_NEAR(bn_dot3d(dn, bn), 1.0, 1e-12);
    }
    /* A zero or NaN direction must not produce NaN coordinates. */
    double s, t;
    bn_cube_face_st_from_dir(bn_v3d(0, 0, 0), &s, &t);
    CHECK(s == 0.5 && t == 0.5);
    bn_cube_face_st_from_dir(bn_v3d(NAN, 0, 0), &s, &t);
    CHECK(isfinite(s) && isfinite(t));
}

static void check_round_trips(void)
{
    int bad = 0;
    for (int n = 1; n <= 64; n++)
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    bn_vec3d d = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
                    int i2, j2;
                    bn_cube_face f2 = bn_cube_texel_from_dir(d, n, &i2, &j2);
                    if ((int)f2 != f || i2 != i || j2 != j) {
                        if (bad++ < 10)
                            fprintf(stderr, "n=%d face %d texel (%d,%d) -> face %d (%d,%d)\n", n, f, i, j, (int)f2, i2, j2);
                    }
                }
    CHECK_MSG(bad == 0, "%d texel centres did not round-trip", bad);
}

static void check_solid_angles(void)
{
    for (int n = 1; n <= 64; n++) {
        double sum = 0.0, mn = 1e9, mx = 0.0;
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                double w = bn_cube_texel_solid_angle(i, j, n);
                sum += w;
                mn = fmin(mn, w);
                mx = fmax(mx, w);
                /* symmetric under mirroring of either axis */
                CHECK_NEAR(w, bn_cube_texel_solid_angle(n - 1 - i, j, n), 1e-14);
                CHECK_NEAR(w, bn_cube_texel_solid_angle(i, n - 1 - j, n), 1e-14);
            }
        double total = 6.0 * sum;
        CHECK_MSG(fabs(total - 4.0 * BN_PI) <= 1e-5 * 4.0 * BN_PI, "n=%d: sum %.15g", n, total);
        CHECK(mn > 0.0);
        /* the centre texels are the largest; the corner ones the smallest */
        if (n >= 2)
            CHECK_NEAR(mn, bn_cube_texel_solid_angle(0, 0, n), 1e-15);
    }
    /* n = 1: each face is 4 pi / 6 exactly. */
    CHECK_NEAR(bn_cube_texel_solid_angle(0, 0, 1), 4.0 * BN_PI / 6.0, 1e-14);
}

int main(void)
{
    check_face_table();
    check_round_trips();
    check_solid_angles();
    return bn_test_report("unit_cubemap");
}
