/* test_cube_convention.c: the texel the baker writes is the texel texture()
 * reads (docs/conventions.md §2). A cube chain is made exactly as the baker writes one
 * (bn_exr.h: level i, texel (face f, row j, column i) at (f s + j) s + i;
 * faces in GL target order) with a distinct value per texel, uploaded face
 * by face with glTexImage2D as-is, and sampled with textureLod on the GPU:
 *
 *   1. GL_NEAREST, every texel of every face of levels 8, 4, 2, 1 at the
 *      texel-centre direction bn_cube_dir_from_texel gives, and at points a
 *      thousandth of a texel inside each texel corner (face edges and
 *      corners included): exactly the texel C addressing names;
 *      the GLSL twin cube_texel_from_dir names the same texel;
 *   2. directions exactly on face edges and corners (ties, which GL leaves
 *      to the implementation): one of the tied faces' edge texels; which one
 *      llvmpipe picks is reported;
 *   3. GL_LINEAR with GL_TEXTURE_CUBE_MAP_SEAMLESS at the last texel column
 *      of a face, a quarter texel and half a texel (the edge) from its
 *      centre: the mix 3:1 / 1:1 of the texel and its neighbour across the
 *      seam, the neighbour being the texel C addressing gives for the
 *      virtual texel centre beyond the edge; at corners a mix of the three
 *      faces (reported).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_cubemap.h"
#include "bn/bn_exr.h"
#include "gpu_test.h"

enum { CHAIN_SIZE = 8, CHAIN_LEVELS = 4 };

/* Upload a chain level by level, face by face, exactly as laid out. */
static GLuint upload_chain(const bn_gl *gl, const bn_cube_chain *c, GLenum filter, GLenum mip_filter)
{
    GLuint tex = 0;
    gl->GenTextures(1, &tex);
    gl->BindTexture(GL_TEXTURE_CUBE_MAP, tex);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4); /* rows of 12 s bytes */
    for (int l = 0; l < c->levels; l++) {
        int s = c->level[l].size;
        for (int f = 0; f < 6; f++)
            gl->TexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + (GLenum)f, l, GL_RGB32F, s, s, 0, GL_RGB, GL_FLOAT,
                           c->level[l].rgb + (size_t)f * s * s * 3);
    }
    gpu_test_cube_state(gl, c->levels - 1, mip_filter, filter);
    return tex;
}

/* Evaluate `define` of test_parity.frag at n points (in: n * 4 floats) with
 * the cube bound to unit 3; out: n * 4 floats. Points go into rows of 64. */
static void run_points(bn_rt_context *ctx, const char *define, GLuint cube, const float *in, int n, float *out)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    int w = 64, h = (n + w - 1) / w;
    float *in0 = calloc((size_t)w * h * 4, sizeof(float)), *zero = calloc((size_t)w * h * 4, sizeof(float));
    float *res = calloc((size_t)w * h * 4, sizeof(float));
    memcpy(in0, in, (size_t)n * 4 * sizeof(float));
    GLuint tex[2] = {gpu_test_texture_rgba32f(gl, w, h, in0), gpu_test_texture_rgba32f(gl, w, h, zero)}, target = 0;
    gl->BindTextureUnit(0, tex[0]);
    gl->BindTextureUnit(1, tex[1]);
    gl->BindTextureUnit(3, cube);
    GLuint fbo = gpu_test_target(gl, w, h, 1, &target);
    GLuint prog = gpu_test_program(ctx, "test_parity.frag", &define, 1);
    if (prog && gpu_test_draw_read(ctx, prog, fbo, w, h, 0, res))
        memcpy(out, res, (size_t)n * 4 * sizeof(float));
    bn_error e = {0};
    CHECK_MSG(rt_gl_check(gl, define, &e) == BN_OK, "%s", e.msg);
    gl->DeleteProgram(prog);
    gl->DeleteFramebuffers(1, &fbo);
    gl->DeleteTextures(1, &target);
    gl->DeleteTextures(2, tex);
    free(in0);
    free(zero);
    free(res);
}

static void put_dir(float *p, bn_vec3d d, double lod)
{
    p[0] = (float)d.x, p[1] = (float)d.y, p[2] = (float)d.z, p[3] = (float)lod;
}

/* ---- 1. nearest: texel centres and points just inside texel corners ---- */

static void check_nearest(bn_rt_context *ctx)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    bn_cube_chain c = {0};
    bn_error e = {0};
    CHECK(bn_cube_chain_alloc(&c, CHAIN_SIZE, CHAIN_LEVELS, 0, &e) == BN_OK);
    /* texel (level l, face f, row j, column i) holds (f + 8 l, j, i) */
    for (int l = 0; l < c.levels; l++) {
        int s = c.level[l].size;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < s; j++)
                for (int i = 0; i < s; i++) {
                    float *t = c.level[l].rgb + (((size_t)f * s + j) * s + i) * 3;
                    t[0] = (float)(f + 8 * l), t[1] = (float)j, t[2] = (float)i;
                }
    }
    GLuint cube = upload_chain(gl, &c, GL_NEAREST, GL_NEAREST_MIPMAP_NEAREST);

    /* per texel: its centre and 4 points 1e-3 texel inside its corners */
    int total = 0;
    for (int l = 0; l < c.levels; l++)
        total += 6 * c.level[l].size * c.level[l].size * 5;
    float *in = malloc((size_t)total * 4 * sizeof(float)), *hw = malloc((size_t)total * 4 * sizeof(float));
    float *twin = malloc((size_t)total * 4 * sizeof(float));
    int *want = malloc((size_t)total * 4 * sizeof(int));
    int k = 0;
    static const double corner[5][2] = {{0.5, 0.5}, {1e-3, 1e-3}, {1 - 1e-3, 1e-3}, {1e-3, 1 - 1e-3}, {1 - 1e-3, 1 - 1e-3}};
    for (int l = 0; l < c.levels; l++) {
        int s = c.level[l].size;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < s; j++)
                for (int i = 0; i < s; i++)
                    for (int q = 0; q < 5; q++, k++) {
                        bn_vec3d d = q == 0 ? bn_cube_dir_from_texel((bn_cube_face)f, i, j, s)
                                            : bn_norm3d(bn_cube_dir_from_face_st((bn_cube_face)f, (i + corner[q][0]) / s,
                                                                                 (j + corner[q][1]) / s));
                        put_dir(in + 4 * k, d, l);
                        /* what C addressing says for the float direction the GPU gets */
                        int ci, cj;
                        bn_vec3d df = bn_v3d(in[4 * k], in[4 * k + 1], in[4 * k + 2]);
                        int cf = (int)bn_cube_texel_from_dir(df, s, &ci, &cj);
                        CHECK_MSG(cf == f && ci == i && cj == j, "C addressing: level %d face %d (%d, %d) point %d -> %d (%d, %d)",
                                  l, f, i, j, q, cf, ci, cj);
                        want[4 * k] = f, want[4 * k + 1] = j, want[4 * k + 2] = i, want[4 * k + 3] = l;
                    }
    }
    run_points(ctx, "BN_PARITY_CUBE_FETCH", cube, in, total, hw);
    /* the GLSL twin on the same directions, per level size */
    float *in_n = malloc((size_t)total * 4 * sizeof(float));
    memcpy(in_n, in, (size_t)total * 4 * sizeof(float));
    for (int p = 0; p < total; p++)
        in_n[4 * p + 3] = (float)c.level[(int)in[4 * p + 3]].size;
    run_points(ctx, "BN_PARITY_CUBE_TEXEL_FROM_DIR", cube, in_n, total, twin);
    int bad_hw = 0, bad_twin = 0;
    for (int p = 0; p < total; p++) {
        const int *w = want + 4 * p;
        const float *v = hw + 4 * p, *t = twin + 4 * p;
        if (!(v[0] == (float)(w[0] + 8 * w[3]) && v[1] == (float)w[1] && v[2] == (float)w[2])) {
            if (bad_hw++ < 10)
                fprintf(stderr, "  texture(): level %d face %d row %d col %d (point %d): got (%g, %g, %g)\n", w[3],
                        w[0], w[1], w[2], p % 5, v[0], v[1], v[2]);
        }
        if (!(t[0] == (float)w[0] && t[1] == (float)w[2] && t[2] == (float)w[1])) {
            if (bad_twin++ < 10)
                fprintf(stderr, "  cube_texel_from_dir: level %d face %d row %d col %d: got face %g (%g, %g)\n",
                        w[3], w[0], w[1], w[2], t[0], t[1], t[2]);
        }
    }
    printf("nearest: %d directions (centres and corners of every texel of levels 8, 4, 2, 1): "
           "texture() off %d, GLSL cube_texel_from_dir off %d\n",
           total, bad_hw, bad_twin);
    CHECK(bad_hw == 0);
    CHECK(bad_twin == 0);
    free(in);
    free(in_n);
    free(hw);
    free(twin);
    free(want);
    gl->DeleteTextures(1, &cube);
    bn_cube_chain_free(&c);
}

/* ---- 2. exact ties on edges and corners ---- */

static void check_ties(bn_rt_context *ctx)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    const int s = 4;
    bn_cube_chain c = {0};
    bn_error e = {0};
    CHECK(bn_cube_chain_alloc(&c, s, 1, 0, &e) == BN_OK);
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < s; j++)
            for (int i = 0; i < s; i++) {
                float *t = c.level[0].rgb + (((size_t)f * s + j) * s + i) * 3;
                t[0] = (float)f, t[1] = (float)j, t[2] = (float)i;
            }
    GLuint cube = upload_chain(gl, &c, GL_NEAREST, GL_NEAREST);
    /* 12 edges at each texel-centre row, 8 corners */
    float in[(12 * 4 + 8) * 4];
    int n = 0;
    for (int a = 0; a < 3; a++)       /* the axis along the edge */
        for (int sg = 0; sg < 4; sg++) /* signs of the two other axes */
            for (int r = 0; r < s; r++) {
                double d[3], along = -1.0 + (2.0 * r + 1.0) / s;
                d[a] = along;
                d[(a + 1) % 3] = sg & 1 ? -1.0 : 1.0;
                d[(a + 2) % 3] = sg & 2 ? -1.0 : 1.0;
                put_dir(in + 4 * n++, bn_v3d(d[0], d[1], d[2]), 0.0);
            }
    for (int k = 0; k < 8; k++)
        put_dir(in + 4 * n++, bn_v3d(k & 1 ? -1 : 1, k & 2 ? -1 : 1, k & 4 ? -1 : 1), 0.0);
    float out[(12 * 4 + 8) * 4];
    run_points(ctx, "BN_PARITY_CUBE_FETCH", cube, in, n, out);
    int bad = 0, as_c = 0, first_axis[3] = {0, 0, 0};
    for (int p = 0; p < n; p++) {
        const float *d = in + 4 * p, *v = out + 4 * p;
        double ax[3] = {fabs(d[0]), fabs(d[1]), fabs(d[2])}, m = fmax(ax[0], fmax(ax[1], ax[2]));
        /* candidates: each tied axis made the major one by a nudge */
        int ok = 0, ci, cj;
        for (int a = 0; a < 3; a++) {
            if (ax[a] != m)
                continue;
            double q[3] = {d[0], d[1], d[2]};
            q[a] *= 1.0 + 1e-9;
            int f = (int)bn_cube_texel_from_dir(bn_v3d(q[0], q[1], q[2]), s, &ci, &cj);
            if (v[0] == (float)f && v[1] == (float)cj && v[2] == (float)ci) {
                ok = 1;
                first_axis[a]++;
            }
        }
        int cf = (int)bn_cube_texel_from_dir(bn_v3d(d[0], d[1], d[2]), s, &ci, &cj);
        as_c += v[0] == (float)cf && v[1] == (float)cj && v[2] == (float)ci;
        if (!ok && bad++ < 10)
            fprintf(stderr, "  tie (%g, %g, %g): got (%g, %g, %g), not a tied face's texel\n", d[0], d[1], d[2], v[0],
                    v[1], v[2]);
    }
    printf("ties: %d directions on edges and corners: %d on a tied face's edge texel, %d as C's x-then-y-then-z "
           "rule; faces chosen by axis x/y/z: %d/%d/%d\n",
           n, n - bad, as_c, first_axis[0], first_axis[1], first_axis[2]);
    CHECK(bad == 0);
    gl->DeleteTextures(1, &cube);
    bn_cube_chain_free(&c);
}

/* ---- 3. seamless linear filtering across edges ---- */

static double texel_id(int f, int j, int i, int s) { return 1.0 + ((double)f * s + j) * s + i; }

static void check_seamless(bn_rt_context *ctx, int s)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    bn_cube_chain c = {0};
    bn_error e = {0};
    CHECK(bn_cube_chain_alloc(&c, s, 1, 0, &e) == BN_OK);
    /* R: a distinct id per texel; G: 1 on the X faces, B: 1 on the Z faces */
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < s; j++)
            for (int i = 0; i < s; i++) {
                float *t = c.level[0].rgb + (((size_t)f * s + j) * s + i) * 3;
                t[0] = (float)texel_id(f, j, i, s);
                t[1] = f < 2 ? 1.0f : 0.0f;
                t[2] = f >= 4 ? 1.0f : 0.0f;
            }
    GLuint cube = upload_chain(gl, &c, GL_LINEAR, GL_LINEAR);
    /* every face, its 4 edges, every row along the edge, delta 1/4 and 1/2 */
    int n = 6 * 4 * s * 2, k = 0;
    float *in = malloc((size_t)(n + 8) * 4 * sizeof(float)), *out = malloc((size_t)(n + 8) * 4 * sizeof(float));
    double *expect = malloc((size_t)n * sizeof(double)), *wdiff = malloc((size_t)n * sizeof(double));
    for (int f = 0; f < 6; f++)
        for (int edge = 0; edge < 4; edge++) /* s = 1, s = 0, t = 1, t = 0 */
            for (int r = 0; r < s; r++)
                for (int q = 0; q < 2; q++, k++) {
                    double delta = q ? 0.5 : 0.25, ctr = (r + 0.5) / s;
                    double in_face = (s - 0.5 + delta) / s, beyond = (s + 0.5) / s; /* toward the edge */
                    double ss, tt, vs, vt;
                    int i0, j0;
                    if (edge < 2) {
                        ss = edge == 0 ? in_face : 1.0 - in_face;
                        vs = edge == 0 ? beyond : 1.0 - beyond;
                        tt = vt = ctr;
                        i0 = edge == 0 ? s - 1 : 0, j0 = r;
                    } else {
                        tt = edge == 2 ? in_face : 1.0 - in_face;
                        vt = edge == 2 ? beyond : 1.0 - beyond;
                        ss = vs = ctr;
                        i0 = r, j0 = edge == 2 ? s - 1 : 0;
                    }
                    put_dir(in + 4 * k, bn_norm3d(bn_cube_dir_from_face_st((bn_cube_face)f, ss, tt)), 0.0);
                    int bi, bj;
                    int bf = (int)bn_cube_texel_from_dir(bn_cube_dir_from_face_st((bn_cube_face)f, vs, vt), s, &bi, &bj);
                    CHECK(bf != f);
                    double va = texel_id(f, j0, i0, s), vb = texel_id(bf, bj, bi, s);
                    expect[k] = (1.0 - delta) * va + delta * vb;
                    wdiff[k] = fabs(va - vb);
                }
    for (int q = 0; q < 8; q++) /* the cube's corners */
        put_dir(in + 4 * (n + q), bn_v3d(q & 1 ? -1 : 1, q & 2 ? -1 : 1, q & 4 ? -1 : 1), 0.0);
    gl->Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
    run_points(ctx, "BN_PARITY_CUBE_FETCH", cube, in, n + 8, out);
    int bad = 0;
    double worst = 0.0;
    for (int p = 0; p < n; p++) {
        /* filter weights: allow 1/256 of the step (8-bit weights on many GPUs) */
        double d = fabs(out[4 * p] - expect[p]), tol = wdiff[p] / 256.0 + 1e-4;
        worst = fmax(worst, d / fmax(wdiff[p], 1.0));
        if (!(d <= tol) && bad++ < 10)
            fprintf(stderr, "  seamless %dx%d point %d (%g, %g, %g): R %.6g, expected %.6g (%s)\n", s, s, p,
                    in[4 * p], in[4 * p + 1], in[4 * p + 2], out[4 * p], expect[p], p % 2 ? "on the edge" : "1/4 texel");
    }
    double corner_min = 1.0, corner_max = 0.0;
    for (int q = 0; q < 8; q++) {
        /* G = the X faces' weight, B = the Z faces', 1 - G - B the Y face's */
        const float *v = out + 4 * (n + q);
        double wx = v[1], wz = v[2], wy = 1.0 - wx - wz;
        corner_min = fmin(corner_min, fmin(wx, fmin(wy, wz)));
        corner_max = fmax(corner_max, fmax(wx, fmax(wy, wz)));
    }
    printf("seamless %dx%d: %d points a quarter and half a texel from the edge: %d off the expected mix "
           "(worst error %.3g of a step); corners: face weights in [%.3f, %.3f] (GL: 1/3 each)\n",
           s, s, n, bad, worst, corner_min, corner_max);
    CHECK(bad == 0);
    CHECK_MSG(corner_min > 0.0, "a corner sample ignores one of its three faces");

    /* the same edge points without seamless filtering: the face alone (reported) */
    gl->Disable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
    run_points(ctx, "BN_PARITY_CUBE_FETCH", cube, in, n, out);
    int mixed = 0;
    for (int p = 1; p < n; p += 2)
        mixed += fabs(out[4 * p + 1] - roundf(out[4 * p + 1])) > 1e-3 || fabs(out[4 * p + 2] - roundf(out[4 * p + 2])) > 1e-3;
    printf("seamless off %dx%d: %d of %d on-edge points still mix faces\n", s, s, mixed, n / 2);
    free(in);
    free(out);
    free(expect);
    free(wdiff);
    gl->DeleteTextures(1, &cube);
    bn_cube_chain_free(&c);
}

int main(void)
{
    bn_rt_context *ctx = gpu_test_context(BN_RT_BACKEND_OSMESA, "test_cube_convention");
    check_nearest(ctx);
    check_ties(ctx);
    check_seamless(ctx, 4);
    check_seamless(ctx, 8);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_cube_convention");
}
