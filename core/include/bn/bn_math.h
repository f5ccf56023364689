/* bn_math.h: small vector/matrix math for C, float and double.
 *
 * Types are plain structs passed by value; every function is static inline.
 * Float (bn_vec3f, bn_mat4f ...) is what the runtime and GPU use; double
 * (bn_vec3d ...) is what references and integrators use.
 * Matrices are column-major, as in glTF and GLSL: m[col][row].
 */
#ifndef BN_MATH_H
#define BN_MATH_H

#include <math.h>
#include <stdbool.h>

#define BN_PI 3.14159265358979323846
#define BN_PIf 3.14159265358979323846f

typedef struct { float x, y; } bn_vec2f;
typedef struct { float x, y, z; } bn_vec3f;
typedef struct { float x, y, z, w; } bn_vec4f;
typedef struct { double x, y; } bn_vec2d;
typedef struct { double x, y, z; } bn_vec3d;
typedef struct { double x, y, z, w; } bn_vec4d;
typedef struct { float m[3][3]; } bn_mat3f;
typedef struct { float m[4][4]; } bn_mat4f;
typedef struct { double m[3][3]; } bn_mat3d;
typedef struct { double m[4][4]; } bn_mat4d;

/* The same set of vec3 operations for both precisions. */
#define BN__VEC3_OPS(T, S, sfx, SQRT)                                                    \
    static inline T bn_v3##sfx(S x, S y, S z) { T r = {x, y, z}; return r; }              \
    static inline T bn_add3##sfx(T a, T b) { return bn_v3##sfx(a.x + b.x, a.y + b.y, a.z + b.z); } \
    static inline T bn_sub3##sfx(T a, T b) { return bn_v3##sfx(a.x - b.x, a.y - b.y, a.z - b.z); } \
    static inline T bn_mul3##sfx(T a, T b) { return bn_v3##sfx(a.x * b.x, a.y * b.y, a.z * b.z); } \
    static inline T bn_scale3##sfx(T a, S s) { return bn_v3##sfx(a.x * s, a.y * s, a.z * s); }     \
    static inline T bn_madd3##sfx(T a, T b, S s) { return bn_v3##sfx(a.x + b.x * s, a.y + b.y * s, a.z + b.z * s); } \
    static inline T bn_neg3##sfx(T a) { return bn_v3##sfx(-a.x, -a.y, -a.z); }           \
    static inline S bn_dot3##sfx(T a, T b) { return a.x * b.x + a.y * b.y + a.z * b.z; }   \
    static inline T bn_cross3##sfx(T a, T b)                                              \
    {                                                                                     \
        return bn_v3##sfx(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); \
    }                                                                                     \
    static inline S bn_len3##sfx(T a) { return SQRT(bn_dot3##sfx(a, a)); }                 \
    /* Unit vector; the zero vector stays zero (no NaN). */                                \
    static inline T bn_norm3##sfx(T a)                                                    \
    {                                                                                     \
        S l = bn_len3##sfx(a);                                                            \
        return l > (S)0 ? bn_scale3##sfx(a, (S)1 / l) : a;                                \
    }                                                                                     \
    static inline T bn_min3##sfx(T a, T b)                                                \
    {                                                                                     \
        return bn_v3##sfx(a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z); \
    }                                                                                     \
    static inline T bn_max3##sfx(T a, T b)                                                \
    {                                                                                     \
        return bn_v3##sfx(a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z); \
    }                                                                                     \
    /* Mirror reflection of incident direction i about unit normal n (GLSL reflect). */   \
    static inline T bn_reflect3##sfx(T i, T n) { return bn_madd3##sfx(i, n, (S)-2 * bn_dot3##sfx(n, i)); } \
    static inline S bn_maxc3##sfx(T a) { S m = a.x > a.y ? a.x : a.y; return m > a.z ? m : a.z; } \
    static inline bool bn_finite3##sfx(T a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }

BN__VEC3_OPS(bn_vec3f, float, f, sqrtf)
BN__VEC3_OPS(bn_vec3d, double, d, sqrt)
#undef BN__VEC3_OPS

static inline bn_vec3d bn_v3f_to_d(bn_vec3f a) { return bn_v3d(a.x, a.y, a.z); }
static inline bn_vec3f bn_v3d_to_f(bn_vec3d a) { return bn_v3f((float)a.x, (float)a.y, (float)a.z); }

/* Luminance of linear Rec. 709 RGB (the Y row of the sRGB to XYZ matrix,
 * IEC 61966-2-1; spec #virtual-point-lights): Y = 0.2126 R + 0.7152 G +
 * 0.0722 B, evaluated in double. The float form bn_luminancef is the twin of
 * GLSL's luminance() (shaders/common_shading.glsl). */
#define BN_LUMA_R 0.2126
#define BN_LUMA_G 0.7152
#define BN_LUMA_B 0.0722
static inline double bn_luminance_d(const double c[3]) { return BN_LUMA_R * c[0] + BN_LUMA_G * c[1] + BN_LUMA_B * c[2]; }
static inline double bn_luminance_f(const float c[3]) { return BN_LUMA_R * c[0] + BN_LUMA_G * c[1] + BN_LUMA_B * c[2]; }
static inline double bn_luminance3d(bn_vec3d c) { return BN_LUMA_R * c.x + BN_LUMA_G * c.y + BN_LUMA_B * c.z; }
static inline float bn_luminancef(bn_vec3f c)
{
    return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

static inline float bn_clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
static inline double bn_clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }
static inline float bn_lerpf(float a, float b, float t) { return a + (b - a) * t; }
static inline double bn_lerpd(double a, double b, double t) { return a + (b - a) * t; }

/* Orthonormal basis around unit n (Duff et al. 2017, "Building an Orthonormal
 * Basis, Revisited", JCGT 6(1)): t, b, n right-handed. */
static inline void bn_basis3d(bn_vec3d n, bn_vec3d *t, bn_vec3d *b)
{
    double s = n.z >= 0.0 ? 1.0 : -1.0;
    double a = -1.0 / (s + n.z);
    double c = n.x * n.y * a;
    *t = bn_v3d(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
    *b = bn_v3d(c, s + n.y * n.y * a, -n.y);
}
static inline void bn_basis3f(bn_vec3f n, bn_vec3f *t, bn_vec3f *b)
{
    float s = n.z >= 0.0f ? 1.0f : -1.0f;
    float a = -1.0f / (s + n.z);
    float c = n.x * n.y * a;
    *t = bn_v3f(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
    *b = bn_v3f(c, s + n.y * n.y * a, -n.y);
}

/* ---- 4x4 matrices (column-major) ---- */
#define BN__MAT4_OPS(M, V3, S, sfx)                                                       \
    static inline M bn_mat4_identity##sfx(void)                                           \
    {                                                                                     \
        M r = {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};                  \
        return r;                                                                         \
    }                                                                                     \
    static inline M bn_mat4_mul##sfx(M a, M b)                                            \
    {                                                                                     \
        M r;                                                                              \
        for (int c = 0; c < 4; c++)                                                       \
            for (int row = 0; row < 4; row++) {                                           \
                S s = 0;                                                                  \
                for (int k = 0; k < 4; k++)                                               \
                    s += a.m[k][row] * b.m[c][k];                                         \
                r.m[c][row] = s;                                                          \
            }                                                                             \
        return r;                                                                         \
    }                                                                                     \
    static inline V3 bn_mat4_point##sfx(M a, V3 p)                                        \
    {                                                                                     \
        S x = a.m[0][0] * p.x + a.m[1][0] * p.y + a.m[2][0] * p.z + a.m[3][0];            \
        S y = a.m[0][1] * p.x + a.m[1][1] * p.y + a.m[2][1] * p.z + a.m[3][1];            \
        S z = a.m[0][2] * p.x + a.m[1][2] * p.y + a.m[2][2] * p.z + a.m[3][2];            \
        S w = a.m[0][3] * p.x + a.m[1][3] * p.y + a.m[2][3] * p.z + a.m[3][3];            \
        if (w != (S)1 && w != (S)0) { x /= w; y /= w; z /= w; }                           \
        V3 r = {x, y, z};                                                                 \
        return r;                                                                         \
    }                                                                                     \
    static inline V3 bn_mat4_dir##sfx(M a, V3 d)                                          \
    {                                                                                     \
        V3 r = {a.m[0][0] * d.x + a.m[1][0] * d.y + a.m[2][0] * d.z,                       \
                a.m[0][1] * d.x + a.m[1][1] * d.y + a.m[2][1] * d.z,                       \
                a.m[0][2] * d.x + a.m[1][2] * d.y + a.m[2][2] * d.z};                      \
        return r;                                                                         \
    }                                                                                     \
    /* T * R * S from glTF translation, rotation quaternion (x,y,z,w), scale. */          \
    static inline M bn_mat4_trs##sfx(const S t[3], const S q[4], const S s[3])            \
    {                                                                                     \
        S x = q[0], y = q[1], z = q[2], w = q[3];                                         \
        M r;                                                                              \
        r.m[0][0] = (1 - 2 * (y * y + z * z)) * s[0];                                     \
        r.m[0][1] = (2 * (x * y + z * w)) * s[0];                                         \
        r.m[0][2] = (2 * (x * z - y * w)) * s[0];                                         \
        r.m[0][3] = 0;                                                                    \
        r.m[1][0] = (2 * (x * y - z * w)) * s[1];                                         \
        r.m[1][1] = (1 - 2 * (x * x + z * z)) * s[1];                                     \
        r.m[1][2] = (2 * (y * z + x * w)) * s[1];                                         \
        r.m[1][3] = 0;                                                                    \
        r.m[2][0] = (2 * (x * z + y * w)) * s[2];                                         \
        r.m[2][1] = (2 * (y * z - x * w)) * s[2];                                         \
        r.m[2][2] = (1 - 2 * (x * x + y * y)) * s[2];                                     \
        r.m[2][3] = 0;                                                                    \
        r.m[3][0] = t[0];                                                                 \
        r.m[3][1] = t[1];                                                                 \
        r.m[3][2] = t[2];                                                                 \
        r.m[3][3] = 1;                                                                    \
        return r;                                                                         \
    }

BN__MAT4_OPS(bn_mat4f, bn_vec3f, float, f)
BN__MAT4_OPS(bn_mat4d, bn_vec3d, double, d)
#undef BN__MAT4_OPS

/* General 4x4 inverse (cofactors); false when singular (|det| <= tiny). */
bool bn_mat4_inverse_d(bn_mat4d a, bn_mat4d *out);

#endif
