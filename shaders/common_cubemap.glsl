// common_cubemap.glsl: cube-map addressing that follows OpenGL exactly, the
// GLSL twin of core/include/bn/bn_cubemap.h (bn_cube_X[f] <-> cube_X).
// Normative: spec/BURNISH_metals/README.md#cube-faces-and-texel-addressing.
// Parity: tests/parity/test_parity.c; that texture() on a samplerCube reads the
// texel this addressing names: tests/parity/test_cube_convention.c.
//
// Faces are numbered as GL's targets: 0 = +X, 1 = -X, 2 = +Y, 3 = -Y, 4 = +Z,
// 5 = -Z (GL_TEXTURE_CUBE_MAP_POSITIVE_X + face). OpenGL 4.5 core, section
// 8.13, Table 8.19 ("Selection of cube map images"):
//
//   major axis | face | sc  | tc  | ma
//   +rx        | +X   | -rz | -ry | rx
//   -rx        | -X   | +rz | -ry | rx
//   +ry        | +Y   | +rx | +rz | ry
//   -ry        | -Y   | +rx | -rz | ry
//   +rz        | +Z   | +rx | -ry | rz
//   -rz        | -Z   | -rx | -ry | rz
//
//   s = (sc / |ma| + 1) / 2,  t = (tc / |ma| + 1) / 2
//
// Texel (i, j) of an n x n face covers s in [i/n, (i+1)/n], t in [j/n, (j+1)/n];
// row j = 0 is the first row passed to glTexImage2D (t = 0), which is also
// row j of face f in a probe level in memory and in the EXR file
// (bn_exr.h: texel (f, j, i) at (f s + j) s + i). Ties between equal-magnitude
// components (face edges and corners only) go to x, then y, then z; GL
// leaves ties to the implementation, so texture() may pick the other face
// there.

#ifndef COMMON_CUBEMAP_GLSL
#define COMMON_CUBEMAP_GLSL

const int CUBE_POS_X = 0;
const int CUBE_NEG_X = 1;
const int CUBE_POS_Y = 2;
const int CUBE_NEG_Y = 3;
const int CUBE_POS_Z = 4;
const int CUBE_NEG_Z = 5;

// Direction (need not be unit) -> face and s, t in [0, 1]. A zero direction
// gives the centre of +X (C also maps NaN there; GLSL promises nothing for NaN).
int cube_face_st_from_dir(vec3 dir, out float s, out float t)
{
    float ax = abs(dir.x), ay = abs(dir.y), az = abs(dir.z);
    float sc, tc, ma;
    int f;
    if (ax >= ay && ax >= az) {
        ma = ax;
        if (dir.x >= 0.0) { f = CUBE_POS_X; sc = -dir.z; tc = -dir.y; }
        else              { f = CUBE_NEG_X; sc = dir.z;  tc = -dir.y; }
    } else if (ay >= az) {
        ma = ay;
        if (dir.y >= 0.0) { f = CUBE_POS_Y; sc = dir.x; tc = dir.z; }
        else              { f = CUBE_NEG_Y; sc = dir.x; tc = -dir.z; }
    } else {
        ma = az;
        if (dir.z >= 0.0) { f = CUBE_POS_Z; sc = dir.x;  tc = -dir.y; }
        else              { f = CUBE_NEG_Z; sc = -dir.x; tc = -dir.y; }
    }
    if (!(ma > 0.0)) {
        s = 0.5;
        t = 0.5;
        return CUBE_POS_X;
    }
    s = (sc / ma + 1.0) * 0.5;
    t = (tc / ma + 1.0) * 0.5;
    return f;
}

// Face and s, t in [0, 1] -> direction on the unit-distance cube (not
// normalized): the inverse of the table, sc = 2s - 1, tc = 2t - 1, |ma| = 1.
vec3 cube_dir_from_face_st(int face, float s, float t)
{
    float sc = 2.0 * s - 1.0, tc = 2.0 * t - 1.0;
    switch (face) {
    case CUBE_POS_X: return vec3(1.0, -tc, -sc);
    case CUBE_NEG_X: return vec3(-1.0, -tc, sc);
    case CUBE_POS_Y: return vec3(sc, 1.0, tc);
    case CUBE_NEG_Y: return vec3(sc, -1.0, -tc);
    case CUBE_POS_Z: return vec3(sc, -tc, 1.0);
    case CUBE_NEG_Z: return vec3(-sc, -tc, -1.0);
    default: return vec3(1.0, 0.0, 0.0);
    }
}

// Centre of texel (i, j) of an n x n face -> unit direction.
// (C: bn_cube_dir_from_texel, computed in double.)
vec3 cube_dir_from_texel(int face, int i, int j, int n)
{
    float s = (float(i) + 0.5) / float(n);
    float t = (float(j) + 0.5) / float(n);
    vec3 d = cube_dir_from_face_st(face, s, t);
    float l = sqrt(dot(d, d));
    return l > 0.0 ? d * (1.0 / l) : d;
}

// Direction -> texel (i, j) of an n x n face that contains it; returns the
// face. (C: bn_cube_texel_from_dir, in double: the two can differ for a
// direction within float rounding of a texel edge.)
int cube_texel_from_dir(vec3 dir, int n, out int i, out int j)
{
    float s, t;
    int f = cube_face_st_from_dir(dir, s, t);
    i = clamp(int(floor(s * float(n))), 0, n - 1);
    j = clamp(int(floor(t * float(n))), 0, n - 1);
    return f;
}

#endif
