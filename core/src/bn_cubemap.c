/* bn_cubemap.c: OpenGL cube-map face selection, texel centres, solid angles.
 * Conventions and the face table are in bn_cubemap.h.
 */
#include "bn/bn_cubemap.h"

#include <math.h>

#define BN__CUBE_FACE_ST(T, S, FABS)                                        \
    {                                                                       \
        S ax = FABS(dir.x), ay = FABS(dir.y), az = FABS(dir.z);             \
        S sc, tc, ma;                                                       \
        bn_cube_face f;                                                     \
        if (ax >= ay && ax >= az) {                                         \
            ma = ax;                                                        \
            if (dir.x >= 0) { f = BN_CUBE_POS_X; sc = -dir.z; tc = -dir.y; } \
            else            { f = BN_CUBE_NEG_X; sc = dir.z;  tc = -dir.y; } \
        } else if (ay >= az) {                                              \
            ma = ay;                                                        \
            if (dir.y >= 0) { f = BN_CUBE_POS_Y; sc = dir.x; tc = dir.z; }  \
            else            { f = BN_CUBE_NEG_Y; sc = dir.x; tc = -dir.z; } \
        } else {                                                            \
            ma = az;                                                        \
            if (dir.z >= 0) { f = BN_CUBE_POS_Z; sc = dir.x;  tc = -dir.y; } \
            else            { f = BN_CUBE_NEG_Z; sc = -dir.x; tc = -dir.y; } \
        }                                                                   \
        if (!(ma > 0)) { /* zero or NaN direction: centre of +X */          \
            *s = (S)0.5; *t = (S)0.5;                                       \
            return BN_CUBE_POS_X;                                           \
        }                                                                   \
        *s = (sc / ma + 1) * (S)0.5;                                        \
        *t = (tc / ma + 1) * (S)0.5;                                        \
        return f;                                                           \
    }

bn_cube_face bn_cube_face_st_from_dir(bn_vec3d dir, double *s, double *t)
BN__CUBE_FACE_ST(bn_vec3d, double, fabs)

bn_cube_face bn_cube_face_st_from_dirf(bn_vec3f dir, float *s, float *t)
BN__CUBE_FACE_ST(bn_vec3f, float, fabsf)

#undef BN__CUBE_FACE_ST

/* Inverse of the table: sc = 2s - 1, tc = 2t - 1, |ma| = 1. */
#define BN__CUBE_DIR(V3, S, MK)                                 \
    {                                                           \
        S sc = 2 * s - 1, tc = 2 * t - 1;                       \
        switch (face) {                                         \
        case BN_CUBE_POS_X: return MK(1, -tc, -sc);             \
        case BN_CUBE_NEG_X: return MK(-1, -tc, sc);             \
        case BN_CUBE_POS_Y: return MK(sc, 1, tc);               \
        case BN_CUBE_NEG_Y: return MK(sc, -1, -tc);             \
        case BN_CUBE_POS_Z: return MK(sc, -tc, 1);              \
        case BN_CUBE_NEG_Z: return MK(-sc, -tc, -1);            \
        default: break;                                         \
        }                                                       \
        return MK(1, 0, 0);                                     \
    }

bn_vec3d bn_cube_dir_from_face_st(bn_cube_face face, double s, double t)
BN__CUBE_DIR(bn_vec3d, double, bn_v3d)

bn_vec3f bn_cube_dir_from_face_stf(bn_cube_face face, float s, float t)
BN__CUBE_DIR(bn_vec3f, float, bn_v3f)

#undef BN__CUBE_DIR

bn_vec3d bn_cube_dir_from_texel(bn_cube_face face, int i, int j, int n)
{
    double s = ((double)i + 0.5) / (double)n;
    double t = ((double)j + 0.5) / (double)n;
    return bn_norm3d(bn_cube_dir_from_face_st(face, s, t));
}

static int texel_index(double st, int n)
{
    int i = (int)floor(st * (double)n);
    return i < 0 ? 0 : (i >= n ? n - 1 : i);
}

bn_cube_face bn_cube_texel_from_dir(bn_vec3d dir, int n, int *i, int *j)
{
    double s, t;
    bn_cube_face f = bn_cube_face_st_from_dir(dir, &s, &t);
    *i = texel_index(s, n);
    *j = texel_index(t, n);
    return f;
}

/* Solid angle of the face region [-1, u] x [-1, v] measured from a corner:
 * A(u, v) = atan2(u v, sqrt(u^2 + v^2 + 1)) (the standard closed form for the
 * projected area of a rectangle on a unit-distance plane). */
static double area_element(double u, double v)
{
    return atan2(u * v, sqrt(u * u + v * v + 1.0));
}

double bn_cube_texel_solid_angle(int i, int j, int n)
{
    double inv = 2.0 / (double)n;
    double u0 = -1.0 + inv * i, u1 = u0 + inv;
    double v0 = -1.0 + inv * j, v1 = v0 + inv;
    return area_element(u1, v1) - area_element(u0, v1) - area_element(u1, v0) + area_element(u0, v0);
}

int bn_cube_mip_levels(int size)
{
    int levels = 1;
    while (size > 1) {
        size >>= 1;
        levels++;
    }
    return levels;
}
