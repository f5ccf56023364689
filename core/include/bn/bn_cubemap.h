/* bn_cubemap.h: cube-map addressing that follows OpenGL exactly.
 *
 * Faces are numbered as GL's targets: 0 = +X, 1 = -X, 2 = +Y, 3 = -Y, 4 = +Z,
 * 5 = -Z (GL_TEXTURE_CUBE_MAP_POSITIVE_X + face). Face selection and the (s, t)
 * face coordinates follow the OpenGL 4.5 core specification, section 8.13,
 * Table 8.19 ("Selection of cube map images"):
 *
 *   major axis | face | sc  | tc  | ma
 *   +rx        | +X   | -rz | -ry | rx
 *   -rx        | -X   | +rz | -ry | rx
 *   +ry        | +Y   | +rx | +rz | ry
 *   -ry        | -Y   | +rx | -rz | ry
 *   +rz        | +Z   | +rx | -ry | rz
 *   -rz        | -Z   | -rx | -ry | rz
 *
 *   s = (sc / |ma| + 1) / 2,  t = (tc / |ma| + 1) / 2
 *
 * Texel (i, j) of an N x N face covers s in [i/N, (i+1)/N], t in [j/N, (j+1)/N];
 * row j = 0 is the first row passed to glTexImage2D (t = 0). Ties between
 * equal-magnitude components (only on face edges and corners) go to x, then y,
 * then z.
 */
#ifndef BN_CUBEMAP_H
#define BN_CUBEMAP_H

#include "bn/bn_math.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum bn_cube_face {
    BN_CUBE_POS_X = 0,
    BN_CUBE_NEG_X = 1,
    BN_CUBE_POS_Y = 2,
    BN_CUBE_NEG_Y = 3,
    BN_CUBE_POS_Z = 4,
    BN_CUBE_NEG_Z = 5,
    BN_CUBE_FACE_COUNT = 6
} bn_cube_face;

/* Direction (need not be unit; must not be zero) -> face and s, t in [0, 1]. */
bn_cube_face bn_cube_face_st_from_dir(bn_vec3d dir, double *s, double *t);

/* Face and s, t in [0, 1] -> direction on the unit-distance cube (not normalized). */
bn_vec3d bn_cube_dir_from_face_st(bn_cube_face face, double s, double t);

/* Centre of texel (i, j) of an n x n face -> unit direction. */
bn_vec3d bn_cube_dir_from_texel(bn_cube_face face, int i, int j, int n);

/* Direction -> texel (i, j) of an n x n face that contains it; returns the face. */
bn_cube_face bn_cube_texel_from_dir(bn_vec3d dir, int n, int *i, int *j);

/* Exact solid angle of texel (i, j) of an n x n face, in steradians. */
double bn_cube_texel_solid_angle(int i, int j, int n);

/* Float variants used by the GL-facing code (same conventions). */
bn_cube_face bn_cube_face_st_from_dirf(bn_vec3f dir, float *s, float *t);
bn_vec3f bn_cube_dir_from_face_stf(bn_cube_face face, float s, float t);

/* Levels of a full mip chain from faces of `size` texels down to 1 (sizes
 * max(1, size >> i)): floor(log2(size)) + 1; 1 for size <= 1. */
int bn_cube_mip_levels(int size);

#ifdef __cplusplus
}
#endif
#endif
