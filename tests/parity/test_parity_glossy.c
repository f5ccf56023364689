/* test_parity_glossy_gpu.c: CPU <-> GPU parity of shaders/common_glossy.glsl
 * and bn_glossy (docs/conventions.md §1), under OSMesa.
 *
 * The environment of unit_glossy.c (glossy_scene.h: the room [-1, 1]^3 with
 * the inner block and the skylight seen from o = PROBE), as a complete
 * radiance chain of 32^2 faces, uploaded by the runtime's probe upload
 * (rt_asset.h rt_probe_upload_cube, rt_probe_array_view): an immutable cube
 * texture per channel (radiance RGBA32F, distance R32F) with every level,
 * face f as-is to
 * GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, read by the clusters through texture
 * views of the cubes as 2D arrays (layer f = face f). The same chain stands
 * in for a specular chain (trilinear, seamless) with made-up roughness
 * values: the parity of the prefiltered read does not depend on what the
 * levels hold. A fragment shader (written by this test next to links to the
 * shaders/ files it includes, so the real loader resolves the #includes)
 * evaluates one case per pixel from RGBA32F input textures (texelFetch: the
 * same float bits as C) and writes the results to three RGBA32F targets; the
 * C twin evaluates the same inputs.
 *
 * Operations (u_op):
 *   0 glossy_clusters at level u_lod with mode u_mode (x, n, v, roughness,
 *     the material of the pixel; six Fresnel models, one of each kind);
 *   1 glossy_texel_dir, glossy_texel_solid_angle, glossy_cluster_face,
 *     glossy_cluster_lod, shading_specular_lod (integer arguments from the
 *     pixel index);
 *   2 glossy_solid_angle in the four modes (dw, d, r*, cos_o from the inputs);
 *   3 glossy_fresnel, glossy_dfg (the material's E_F table), glossy_dfg_schlick
 *     (a bn_ggx_dfg_table) for the draw's material u_mat;
 *   4 glossy_prefiltered (u_count levels; the direction, roughness and a
 *     dfg from the inputs).
 *
 * Agreement:
 *   - integers (texel counts, flags, faces, levels): equal;
 *   - every float result: |gpu - c| <= REL max(|c|, ABS) per component,
 *     REL = 1e-4 (the project's default where the computation is the same;
 *     test_parity_reflect_gpu), plus a stated bound where the float formula
 *     is ill-conditioned:
 *       * the cluster sum: COND_D / alpha^2 relative: GGX D at the lobe's
 *         peak has d ln D / d(n.h) ~ 4 / alpha^2, so the ulp by which w and h
 *         differ (another sqrt, reciprocal or FMA) moves the sum by
 *         ~ 4 ulp(1) 4 / alpha^2 = 1.9e-6 / alpha^2 (COND_D = 4e-6 for 2x);
 *       * the texel solid angle: four atan2 terms of O(1) cancel to O(1 / n^2);
 *         GLSL's atan (Mesa: a polynomial) against libm's atan2f: ABS_SA =
 *         4 ulp(1) times the four terms, 2e-6.
 *   - the sums take discrete decisions on float values (the texel in front,
 *     n.w > 0; the disc or far-field branch, y K^2 > 1; the surface guard):
 *     where one lies within rounding of its threshold the two sides may
 *     decide differently, which changes a count and the sum by one texel's
 *     share. Such a case is a flip when the C twin on the inputs perturbed
 *     by a few ulp (x, n, v by up to 4e-6 relative, 32 tries) reproduces the
 *     GPU result, or, for the AUTO switch y K^2 > 1, perturbed by up to 1e-4
 *     (32 more tries): y carries the texel's solid angle, whose four GLSL
 *     atan terms differ from libm's atan2f by their rounding (the helpers
 *     draw: up to 3.5e-4 relative on 32^2 texels, 1e-4 on 16^2), so the
 *     branch can differ where y K^2 lies within 1e-4 of 1 (measured: 1.4e-5
 *     and 1.2e-5 in the two cases of the 4^2 level that needed it); flips are
 *     counted and bounded (FLIP_MAX per draw, FLIP_TOTAL_MAX in all); a
 *     mismatch no perturbation explains fails.
 * Non-finite inputs (GLSL leaves NaN undefined) are evaluated and reported,
 * not failed.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bn/bn_brdf.h"
#include "bn/bn_cubemap.h"
#include "bn/bn_exr.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_fresnel_fit.h"
#include "bn/bn_glossy.h"
#include "bn/bn_shading.h"
#include "gpu_test.h"
#include "parity_inputs.h"
#include "glossy_scene.h"
#include "rt_asset.h"

#if !defined(BN_RATIONAL_DIP_EXP) || !defined(BN_GLOSSY_DISC_K) || !defined(BN_GLOSSY_LEVEL_C)
#error "the shader's defines need bn_fresnel.h and bn_glossy.h"
#endif

#define STR2(x) #x
#define STR(x) STR2(x)

#define GRID_W 32
#define GRID_H 32
enum { FACE = 32, LEVELS = 6, NPIX = GRID_W * GRID_H, NSPECIAL = 64, NMAT = 6, DFG_N = 16, DFG_SAMPLES = 64 };
#define FAR ((float)REFLECT_FAR)
/* Tolerances: see the head. */
#define REL 1e-4
#define COND_D 4e-6
#define ABS_SA 2e-6
/* Decision flips allowed per draw (of about 1000 defined cases) and in all
 * draws (measured: see the printout; the bounds leave room for another code
 * generator while still failing a systematic difference). */
#define FLIP_MAX 8
#define FLIP_TOTAL_MAX 40

static const char *const FRAG =
    "#version 450 core\n"
    "// test_glossy.frag: written by tests/parity/test_parity_glossy.c; one case per pixel.\n"
    "#include \"common_glossy.glsl\"\n"
    "layout(binding = 0) uniform sampler2D u_in0; // x, roughness\n"
    "layout(binding = 1) uniform sampler2D u_in1; // n, material index\n"
    "layout(binding = 2) uniform sampler2D u_in2; // v\n"
    "layout(binding = 3) uniform sampler2D u_in3; // dw, d, r*, cos_o (mu)\n"
    "layout(binding = 4) uniform sampler2DArray u_rad;\n"
    "layout(binding = 5) uniform sampler2DArray u_dist;\n"
    "layout(binding = 6) uniform samplerCube u_spec;\n"
    "layout(binding = 7) uniform sampler1D u_rough;\n"
    "layout(binding = 8) uniform sampler1D u_lut;\n"
    "layout(binding = 9) uniform sampler2D u_dfg;\n"
    "layout(binding = 10) uniform sampler2D u_karis;\n"
    "uniform glossy_fresnel_model u_fm[6];\n"
    "uniform vec3 u_o;\n"
    "uniform float u_far;\n"
    "uniform int u_op, u_mode, u_lod, u_mat, u_count, u_dfg_n;\n"
    "layout(location = 0) out vec4 o_0;\n"
    "layout(location = 1) out vec4 o_1;\n"
    "layout(location = 2) out vec4 o_2;\n"
    "void main()\n"
    "{\n"
    "    ivec2 p = ivec2(gl_FragCoord.xy);\n"
    "    int idx = p.y * " STR(GRID_W) " + p.x;\n"
    "    vec4 a = texelFetch(u_in0, p, 0), b = texelFetch(u_in1, p, 0), c = texelFetch(u_in2, p, 0);\n"
    "    vec4 e = texelFetch(u_in3, p, 0);\n"
    "    o_0 = vec4(0.0); o_1 = vec4(0.0); o_2 = vec4(0.0);\n"
    "    if (u_op == 0) {\n"
    "        glossy_result r = glossy_clusters(u_rad, u_dist, u_lod, u_far, u_o, a.xyz, b.xyz, c.xyz, a.w,\n"
    "                                          u_fm[clamp(int(b.w), 0, 5)], u_lut, u_mode);\n"
    "        o_0 = vec4(r.radiance, float(r.flags));\n"
    "        o_1 = vec4(float(r.lit), float(r.disc), float(r.distant), float(r.skipped));\n"
    "    } else if (u_op == 1) {\n"
    "        int n = 1 << (1 + idx % 5), f = (idx / 5) % 6, i = (idx / 30) % n, j = (idx / 7) % n;\n"
    "        o_0 = vec4(glossy_texel_dir(f, i, j, n), glossy_texel_solid_angle(i, j, n));\n"
    "        int size = 1 << (idx % 9), levels = 1 + (idx / 9) % 10, face = 1 << ((idx / 90) % 6);\n"
    "        o_1 = vec4(float(glossy_cluster_face(a.w)), float(glossy_cluster_lod(size, levels, face)),\n"
    "                   shading_specular_lod(u_rough, 1 + idx % 8, a.w), 0.0);\n"
    "    } else if (u_op == 2) {\n"
    "        int d0, d1, d2, d3;\n"
    "        o_0 = vec4(glossy_solid_angle(e.x, e.y, e.z, e.w, GLOSSY_AUTO, d0),\n"
    "                   glossy_solid_angle(e.x, e.y, e.z, e.w, GLOSSY_FAR_FIELD, d1),\n"
    "                   glossy_solid_angle(e.x, e.y, e.z, e.w, GLOSSY_DISC, d2),\n"
    "                   glossy_solid_angle(e.x, e.y, e.z, e.w, GLOSSY_UNLOCALIZED, d3));\n"
    "        o_1 = vec4(float(d0), float(d1), float(d2), float(d3));\n"
    "    } else if (u_op == 3) {\n"
    "        glossy_fresnel_model m = u_fm[clamp(u_mat, 0, 5)];\n"
    "        o_0 = vec4(glossy_fresnel(m, u_lut, e.w), 0.0);\n"
    "        o_1 = vec4(glossy_dfg(u_dfg, u_dfg_n, e.w, a.w), 0.0);\n"
    "        o_2 = vec4(glossy_dfg_schlick(u_karis, u_dfg_n, e.w, a.w, m.f0), 0.0);\n"
    "    } else {\n"
    "        o_0 = vec4(glossy_prefiltered(u_spec, u_rough, u_count, c.xyz, a.w, e.xyz), 0.0);\n"
    "    }\n"
    "}\n";

/* ---- materials: one of each kind (parameters of the size the fits give, as unit_glossy.c) ---- */

static bn_fresnel_model MODELS[NMAT];
static const double GOLD_N[3] = {0.184, 0.457, 1.372}, GOLD_K[3] = {3.066, 2.408, 1.825};

static void init_models(void)
{
    static const bn_fresnel_kind kinds[NMAT] = {BN_FRESNEL_SCHLICK,  BN_FRESNEL_F82_TINT, BN_FRESNEL_LAZANYI,
                                                BN_FRESNEL_RATIONAL, BN_FRESNEL_LUT,      BN_FRESNEL_CONDUCTOR};
    static const double la[3] = {0.25, 0.15, -0.05}, lal[3] = {6.0, 5.0, 1.2}, tint[3] = {0.94, 0.96, 0.91};
    static const double rt[3] = {12.0, 8.0, 4.0}, ra[3] = {0.05, 0.03, 0.0};
    for (int i = 0; i < NMAT; i++) {
        bn_fresnel_model *m = &MODELS[i];
        memset(m, 0, sizeof *m);
        m->kind = kinds[i];
        for (int c = 0; c < 3; c++) {
            m->n[c] = GOLD_N[c];
            m->k[c] = GOLD_K[c];
            m->f0[c] = bn_fresnel_f0_d(GOLD_N[c], GOLD_K[c]);
            m->a[c] = kinds[i] == BN_FRESNEL_LAZANYI ? la[c] : (kinds[i] == BN_FRESNEL_RATIONAL ? ra[c] : 0.0);
            m->alpha[c] = lal[c];
            m->tint[c] = tint[c];
            m->t[c] = rt[c];
        }
        if (m->kind == BN_FRESNEL_LUT) {
            m->lut_size = 33;
            for (int c = 0; c < 3; c++)
                for (int k = 0; k < m->lut_size; k++) {
                    double s = (double)k / (m->lut_size - 1);
                    m->lut[c][k] = bn_fresnel_conductor_d(GOLD_N[c], GOLD_K[c], s * s);
                }
        }
    }
}

/* The chain's stand-in roughness values (strictly increasing, as the spec's). */
static const float ROUGH[LEVELS] = {0.0f, 0.1f, 0.25f, 0.45f, 0.7f, 1.0f};
static const scene SC = {1, 1};

/* ---- inputs ---- */

static void put4(float *dst, float a, float b, float c, float d) { dst[0] = a, dst[1] = b, dst[2] = c, dst[3] = d; }

/* A point on a wall of the room or on a face of the block, with the normal
 * facing into the room (or out of the block). */
static void wall_point(bn_test_rng *rng, bn_vec3d *p, bn_vec3d *n)
{
    for (;;) {
        int w = (int)(bn_test_uniform(rng) * 6.0);
        double c[3], nn[3] = {0, 0, 0};
        for (int i = 0; i < 3; i++)
            c[i] = 1.8 * bn_test_uniform(rng) - 0.9;
        int ax = w / 2;
        c[ax] = w % 2 ? 1.0 : -1.0;
        nn[ax] = w % 2 ? -1.0 : 1.0;
        *p = bn_v3d(c[0], c[1], c[2]);
        *n = bn_v3d(nn[0], nn[1], nn[2]);
        if (!in_block(*p))
            return;
    }
}

/* in0: x, roughness; in1: n, material; in2: v; in3: solid-angle inputs (dw,
 * d, r*, cos_o), cos_o also the mu of the Fresnel and DFG reads. */
static void make_inputs(const bn_cube_chain *rad, float *in0, float *in1, float *in2, float *in3)
{
    bn_test_rng rng = {0x61055ull};
    int nreg = NPIX - NSPECIAL;
    for (int i = 0; i < nreg; i++) {
        bn_vec3d x, n;
        int kind = i % 8;
        if (kind < 5) { /* free space near o: the dynamic objects a probe serves */
            do {
                x = bn_madd3d(PROBE, rand_dir(&rng), 0.7 * bn_test_uniform(&rng));
            } while (in_block(x) || fabs(x.x) > 0.97 || fabs(x.y) > 0.97 || fabs(x.z) > 0.97);
            n = rand_dir(&rng);
        } else if (kind < 7) { /* near a wall, the normal facing it (the disc regime) */
            bn_vec3d wp, wn;
            wall_point(&rng, &wp, &wn);
            x = bn_madd3d(wp, wn, 0.02 + 0.2 * bn_test_uniform(&rng));
            do
                n = rand_dir(&rng);
            while (bn_dot3d(n, wn) > -0.3);
            if (in_block(x))
                x = PROBE;
        } else { /* on a wall */
            wall_point(&rng, &x, &n);
        }
        bn_vec3d v = rand_dir(&rng);
        if (bn_dot3d(v, n) < 0 && i % 16 != 3) /* a few views behind the normal (normal maps) */
            v = bn_neg3d(v);
        float rough = (float)(0.2 + 0.8 * bn_test_uniform(&rng));
        bn_vec3f nf = bn_norm3f(bn_v3d_to_f(n)), vf = bn_norm3f(bn_v3d_to_f(v));
        put4(in0 + 4 * i, (float)x.x, (float)x.y, (float)x.z, rough);
        put4(in1 + 4 * i, nf.x, nf.y, nf.z, (float)(i % NMAT));
        put4(in2 + 4 * i, vf.x, vf.y, vf.z, 0);
        /* solid-angle inputs across the branches: texels of 2^2 ... 32^2 faces,
         * q = d / r* from 0.01 to 100, cos_o from -1 to 1 */
        int lv = i % 5, fn = 2 << lv;
        float dw = bn_glossy_texel_solid_anglef((int)(bn_test_uniform(&rng) * fn), (int)(bn_test_uniform(&rng) * fn), fn);
        float d = (float)(0.1 + 3.0 * bn_test_uniform(&rng));
        float rs = d * (float)pow(10.0, 4.0 * bn_test_uniform(&rng) - 2.0);
        float co = (float)(2.2 * bn_test_uniform(&rng) - 1.1);
        put4(in3 + 4 * i, dw, d, rs, co);
    }
    const float nan = NAN;
    const bn_cube_level *L16 = &rad->level[1];
    for (int k = 0; k < NSPECIAL; k++) {
        int i = nreg + k;
        bn_vec3f o = bn_v3d_to_f(PROBE);
        bn_vec3f x = o, n = bn_norm3f(bn_v3f(0.3f, 0.9f, -0.2f)), v = bn_norm3f(bn_v3f(-0.2f, 0.8f, 0.5f));
        float rough = 0.6f;
        float s3[4] = {0.05f, 1.0f, 0.5f, 0.5f};
        if (k < 8) { /* x at o: every localization is the unlocalized sum */
            rough = 0.3f + 0.1f * (float)k;
        } else if (k < 16) { /* x on the point of a 16^2 texel: the surface guard */
            int f = k % 6, ti = (k * 5) % 16, tj = (k * 3) % 16;
            size_t idx = ((size_t)f * 16 + (size_t)tj) * 16 + (size_t)ti;
            bn_vec3f u = bn_glossy_texel_dirf(f, ti, tj, 16);
            float d = L16->distance[idx];
            if (d < FAR)
                x = bn_madd3f(o, u, d);
            n = bn_neg3f(u);
            v = bn_norm3f(bn_add3f(n, bn_v3f(0.2f, 0.1f, -0.1f)));
        } else if (k < 24) { /* the mirror floor and around it */
            static const float r[8] = {0.0f, 0.02f, 0.04f, 0.0447f, 0.0448f, 0.05f, -0.5f, 1.5f};
            rough = r[k - 16];
        } else if (k < 32) { /* grazing and back-facing views */
            bn_vec3f t, b;
            bn_basis3f(n, &t, &b);
            v = (k & 1) ? t : bn_neg3f(n);
            x = bn_madd3f(o, bn_v3f(0.1f, 0.2f, 0.05f), (float)(k - 24) * 0.3f);
        } else if (k < 40) { /* solid-angle corners: r* = 0 (q infinite), d = r*, cos_o = 0, 1 */
            static const float c[8][4] = {{0.02f, 1.0f, 1e-30f, 1.0f}, {0.02f, 1.0f, 1.0f, 1.0f},
                                          {0.02f, 1.0f, 1.0f, 0.0f},   {6.0f, 1.0f, 0.5f, 1.0f},
                                          {0.3f, 2.0f, 1e-3f, 0.9f},   {1e-5f, 1.0f, 1e5f, 0.2f},
                                          {0.02f, 1.0f, 3.0f, -0.5f},  {0.1f, 1.0f, 0.125f, 1.0f}};
            memcpy(s3, c[k - 32], sizeof s3);
        } else { /* non-finite and zero inputs: reported, not compared */
            int w = k - 40;
            parity_bad_input(w, &x, &n, &v);
            if (w == 7)
                rough = nan;
            s3[3] = w < 2 ? parity_bad_vec(w).x : s3[3];
        }
        put4(in0 + 4 * i, x.x, x.y, x.z, rough);
        put4(in1 + 4 * i, n.x, n.y, n.z, (float)(k % NMAT));
        put4(in2 + 4 * i, v.x, v.y, v.z, 0);
        put4(in3 + 4 * i, s3[0], s3[1], s3[2], s3[3]);
    }
}

static int finite4(const float *a) { return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]) && isfinite(a[3]); }

/* The inputs an operation reads are finite and not degenerate. */
static int defined_in(int op, const float *a, const float *b, const float *c, const float *e)
{
    if (op == 1)
        return isfinite(a[3]);
    if (op == 2 || op == 3)
        return finite4(e) && isfinite(a[3]);
    if (op == 4)
        return isfinite(a[3]) && finite4(e) && isfinite(c[0]) && isfinite(c[1]) && isfinite(c[2]) &&
               (c[0] != 0 || c[1] != 0 || c[2] != 0);
    if (!finite4(a) || !finite4(b) || !finite4(c))
        return 0;
    /* zero or huge normals and views: C gives zeros; GLSL computes 0 * inf of 1 / length */
    return (b[0] != 0 || b[1] != 0 || b[2] != 0) && (c[0] != 0 || c[1] != 0 || c[2] != 0) &&
           fabsf(a[0]) < 1e19f && fabsf(a[1]) < 1e19f;
}

/* ---- GL ---- */

static GLuint texture_1d(const bn_gl *gl, GLenum fmt, GLenum ext, int n, const float *data)
{
    GLuint tex = 0;
    gl->CreateTextures(GL_TEXTURE_1D, 1, &tex);
    gl->TextureStorage1D(tex, 1, fmt, n);
    gl->TextureSubImage1D(tex, 0, 0, n, ext, GL_FLOAT, data);
    gl->TextureParameteri(tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl->TextureParameteri(tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return tex;
}

static GLuint texture_2d(const bn_gl *gl, GLenum fmt, GLenum ext, int n, const float *data)
{
    GLuint tex = 0;
    gl->CreateTextures(GL_TEXTURE_2D, 1, &tex);
    gl->TextureStorage2D(tex, 1, fmt, n, n);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl->TextureSubImage2D(tex, 0, 0, 0, n, n, ext, GL_FLOAT, data);
    gl->TextureParameteri(tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl->TextureParameteri(tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return tex;
}

static int make_shader_dir(char *dir, size_t cap)
{
    static const char *const links[] = {"common_glossy.glsl", "common_brdf.glsl", "common_cubemap.glsl",
                                  "common_fresnel.glsl", "common_shading.glsl", "fullscreen.vert"};
    return gpu_test_shader_dir(dir, cap, "glossy_shaders", links, (int)(sizeof links / sizeof links[0]), "test_glossy.frag", FRAG);
}

static void set_models(const bn_gl *gl, GLuint prog)
{
    char name[64];
#define LOC(field) (snprintf(name, sizeof name, "u_fm[%d]." field, i), gl->GetUniformLocation(prog, name))
#define V3(a) (float)(a)[0], (float)(a)[1], (float)(a)[2]
    for (int i = 0; i < NMAT; i++) {
        const bn_fresnel_model *m = &MODELS[i];
        gl->Uniform1i(LOC("kind"), (int)m->kind);
        gl->Uniform3f(LOC("f0"), V3(m->f0));
        gl->Uniform3f(LOC("a"), V3(m->a));
        gl->Uniform3f(LOC("alpha"), V3(m->alpha));
        gl->Uniform3f(LOC("tint"), V3(m->tint));
        gl->Uniform3f(LOC("t"), V3(m->t));
        gl->Uniform3f(LOC("n"), V3(m->n));
        gl->Uniform3f(LOC("k"), V3(m->k));
        gl->Uniform1i(LOC("lut_size"), m->lut_size);
    }
#undef V3
#undef LOC
}

typedef struct draw {
    int op, mode, lod, mat, count;
    const char *label;
} draw;

typedef struct gpu_out {
    float o0[4 * NPIX], o1[4 * NPIX], o2[4 * NPIX];
} gpu_out;

static void run_draw(bn_rt_context *ctx, GLuint prog, GLuint fbo, const draw *dw, gpu_out *out)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    gl->UseProgram(prog);
    set_models(gl, prog);
    bn_vec3f o = bn_v3d_to_f(PROBE);
    gl->Uniform3f(gl->GetUniformLocation(prog, "u_o"), o.x, o.y, o.z);
    gl->Uniform1f(gl->GetUniformLocation(prog, "u_far"), FAR);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_op"), dw->op);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_mode"), dw->mode);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_lod"), dw->lod);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_mat"), dw->mat);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_count"), dw->count);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_dfg_n"), DFG_N);
    gl->UseProgram(0);
    float *dst[3] = {out->o0, out->o1, out->o2};
    gpu_test_draw_read_n(ctx, prog, fbo, GRID_W, GRID_H, 3, dst);
}

/* ---- the C twin of one pixel ---- */

typedef struct c_out {
    float o0[4], o1[4], o2[4];
} c_out;

typedef struct tables {
    const bn_cube_chain *rad;
    float *dfg[NMAT];
    float *karis;
} tables;

static c_out c_eval(const draw *dw, const tables *T, int idx, const float *a, const float *b, const float *c,
                    const float *e)
{
    c_out r;
    memset(&r, 0, sizeof r);
    bn_vec3f x = bn_v3f(a[0], a[1], a[2]), n = bn_v3f(b[0], b[1], b[2]), v = bn_v3f(c[0], c[1], c[2]);
    float rough = a[3];
    if (dw->op == 0) {
        int mi = (int)b[3];
        mi = mi < 0 ? 0 : (mi > NMAT - 1 ? NMAT - 1 : mi);
        bn_glossy_resultf g = bn_glossy_clustersf(&T->rad->level[dw->lod], FAR, bn_v3d_to_f(PROBE), x, n, v, rough,
                                                  &MODELS[mi], dw->mode);
        put4(r.o0, g.radiance.x, g.radiance.y, g.radiance.z, (float)g.flags);
        put4(r.o1, (float)g.lit, (float)g.disc, (float)g.distant, (float)g.skipped);
    } else if (dw->op == 1) {
        int nn = 1 << (1 + idx % 5), f = (idx / 5) % 6, i = (idx / 30) % nn, j = (idx / 7) % nn;
        bn_vec3f d = bn_glossy_texel_dirf(f, i, j, nn);
        put4(r.o0, d.x, d.y, d.z, bn_glossy_texel_solid_anglef(i, j, nn));
        int size = 1 << (idx % 9), levels = 1 + (idx / 9) % 10, face = 1 << ((idx / 90) % 6);
        put4(r.o1, (float)bn_glossy_cluster_facef(rough), (float)bn_glossy_cluster_lod(size, levels, face),
             bn_shading_specular_lodf(ROUGH, 1 + idx % 8 < LEVELS ? 1 + idx % 8 : LEVELS, rough), 0);
    } else if (dw->op == 2) {
        int d[4];
        for (int m = 0; m < 4; m++)
            r.o0[m] = bn_glossy_solid_anglef(e[0], e[1], e[2], e[3], m, &d[m]);
        put4(r.o1, (float)d[0], (float)d[1], (float)d[2], (float)d[3]);
    } else if (dw->op == 3) {
        const bn_fresnel_model *m = &MODELS[dw->mat];
        bn_vec3f F = bn_glossy_fresnelf(m, e[3]);
        put4(r.o0, F.x, F.y, F.z, 0);
        bn_vec3f D = bn_glossy_dfgf(T->dfg[dw->mat], DFG_N, e[3], rough);
        put4(r.o1, D.x, D.y, D.z, 0);
        bn_vec3f K = bn_glossy_dfg_schlickf(T->karis, DFG_N, e[3], rough,
                                            bn_v3f((float)m->f0[0], (float)m->f0[1], (float)m->f0[2]));
        put4(r.o2, K.x, K.y, K.z, 0);
    } else {
        bn_vec3f L = bn_glossy_prefilteredf(T->rad, ROUGH, dw->count, v, rough, bn_v3f(e[0], e[1], e[2]));
        put4(r.o0, L.x, L.y, L.z, 0);
    }
    return r;
}

/* The shader's specular_lod reads the table's first `count` texels; C's array
 * has LEVELS entries: a count beyond it reads past the texture in GLSL
 * (texelFetch out of range gives 0), so op 1 keeps count <= LEVELS on the C
 * side and the comparison skips counts above it. */
static int op1_count_ok(int idx) { return 1 + idx % 8 <= LEVELS; }

typedef struct cmp {
    int decisions; /* integers equal and values within tolerance */
    double err;    /* worst |gpu - c| / tolerance scale */
} cmp;

static int within(double g, double c, double tol_rel, double abs_floor, double *err)
{
    double scale = fmax(fabs(c), abs_floor);
    double e = fabs(g - c) / scale;
    *err = fmax(*err, e);
    return fabs(g - c) <= tol_rel * scale || g == c;
}

static cmp compare(const draw *dw, const c_out *c, const gpu_out *g, int p, float rough)
{
    cmp r = {1, 0.0};
    const float *g0 = g->o0 + 4 * p, *g1 = g->o1 + 4 * p, *g2 = g->o2 + 4 * p;
    if (dw->op == 0) {
        r.decisions = c->o0[3] == g0[3];
        for (int i = 0; i < 4; i++)
            r.decisions &= c->o1[i] == g1[i];
        double alpha = bn_ggx_alphaf(rough);
        double tol = REL + COND_D / (alpha * alpha);
        double sc = fmax(fabs(c->o0[0]), fmax(fabs(c->o0[1]), fabs(c->o0[2])));
        for (int i = 0; i < 3; i++)
            r.decisions &= within(g0[i], c->o0[i], tol, sc > 0 ? sc : 1e-30, &r.err);
        return r;
    }
    if (dw->op == 1) {
        for (int i = 0; i < 3; i++)
            r.decisions &= within(g0[i], c->o0[i], REL, 1.0, &r.err);
        r.decisions &= within(g0[3], c->o0[3], REL + ABS_SA / fmax(fabs(c->o0[3]), 1e-30), fabs(c->o0[3]), &r.err);
        r.decisions &= c->o1[0] == g1[0] && c->o1[1] == g1[1];
        if (op1_count_ok(p))
            r.decisions &= within(g1[2], c->o1[2], REL, 1.0, &r.err);
        return r;
    }
    if (dw->op == 2) {
        for (int i = 0; i < 4; i++) {
            r.decisions &= within(g0[i], c->o0[i], REL, 1e-30, &r.err);
            r.decisions &= c->o1[i] == g1[i];
        }
        return r;
    }
    /* Fresnel, tables, the prefiltered read: relative to the largest
     * channel (a bilinear read's rounding scales with its texels, not with a
     * small channel of the result) */
    const float *cs[3] = {c->o0, c->o1, c->o2}, *gs[3] = {g0, g1, g2};
    for (int k = 0; k < (dw->op == 3 ? 3 : 1); k++) {
        double sc = fmax(fabs(cs[k][0]), fmax(fabs(cs[k][1]), fabs(cs[k][2])));
        for (int i = 0; i < 3; i++)
            r.decisions &= within(gs[k][i], cs[k][i], REL, fmax(sc, 1e-6), &r.err);
    }
    return r;
}

typedef struct result {
    long compared, agree, flips, failures, nonfinite, nonfinite_agree;
    double err, lit, disc, skipped;
} result;

static result check_draw(const draw *dw, const tables *T, const float *in0, const float *in1, const float *in2,
                         const float *in3, const gpu_out *g)
{
    result res = {0};
    bn_test_rng rng = {0xf11bull};
    for (int p = 0; p < NPIX; p++) {
        const float *a = in0 + 4 * p, *b = in1 + 4 * p, *c = in2 + 4 * p, *e = in3 + 4 * p;
        c_out co = c_eval(dw, T, p, a, b, c, e);
        cmp m = compare(dw, &co, g, p, a[3]);
        if (!defined_in(dw->op, a, b, c, e)) {
            res.nonfinite++;
            res.nonfinite_agree += m.decisions;
            continue;
        }
        res.compared++;
        if (dw->op == 0)
            res.lit += co.o1[0], res.disc += co.o1[1], res.skipped += co.o1[3];
        if (m.decisions) {
            res.agree++;
            res.err = fmax(res.err, m.err);
            continue;
        }
        int explained = 0;
        for (int k = 0; k < 64 && !explained && dw->op == 0; k++) {
            double eps = k < 16 ? 1e-6 : (k < 32 ? 4e-6 : (k < 48 ? 3e-5 : 1e-4));
            float ap[4], bp[4], cp[4];
            memcpy(ap, a, sizeof ap), memcpy(bp, b, sizeof bp), memcpy(cp, c, sizeof cp);
            for (int i = 0; i < 3; i++) {
                ap[i] += (float)(eps * (2.0 * bn_test_uniform(&rng) - 1.0) * fmax(fabs(ap[i]), 1e-3));
                bp[i] += (float)(eps * (2.0 * bn_test_uniform(&rng) - 1.0));
                cp[i] += (float)(eps * (2.0 * bn_test_uniform(&rng) - 1.0));
            }
            c_out cq = c_eval(dw, T, p, ap, bp, cp, e);
            explained = compare(dw, &cq, g, p, a[3]).decisions;
        }
        if (explained) {
            res.flips++;
            continue;
        }
        if (res.failures++ < 6) {
            const float *g0 = g->o0 + 4 * p, *g1 = g->o1 + 4 * p, *g2 = g->o2 + 4 * p;
            fprintf(stderr,
                    "  %s: pixel %d x (%.9g, %.9g, %.9g) rough %.9g n (%.9g, %.9g, %.9g) v (%.9g, %.9g, %.9g) "
                    "in3 (%.9g, %.9g, %.9g, %.9g):\n"
                    "    C   %.8g %.8g %.8g %.8g | %.8g %.8g %.8g %.8g | %.8g %.8g %.8g\n"
                    "    GPU %.8g %.8g %.8g %.8g | %.8g %.8g %.8g %.8g | %.8g %.8g %.8g (err %.3g)\n",
                    dw->label, p, a[0], a[1], a[2], a[3], b[0], b[1], b[2], c[0], c[1], c[2], e[0], e[1], e[2], e[3],
                    co.o0[0], co.o0[1], co.o0[2], co.o0[3], co.o1[0], co.o1[1], co.o1[2], co.o1[3], co.o2[0],
                    co.o2[1], co.o2[2], g0[0], g0[1], g0[2], g0[3], g1[0], g1[1], g1[2], g1[3], g2[0], g2[1], g2[2],
                    m.err);
        }
    }
    return res;
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    char dir[1024];
    if (!make_shader_dir(dir, sizeof dir)) {
        fprintf(stderr, "test_parity_glossy_gpu: cannot write the shader directory %s\n", dir);
        return 1;
    }
    bn_rt_context *ctx = gpu_test_context_in(BN_RT_BACKEND_OSMESA, "test_parity_glossy_gpu", dir);
    const bn_gl *gl = bn_rt_gl(ctx);
    gl->Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);

    const char *defs[] = {"BN_RATIONAL_DIP_EXP=" STR(BN_RATIONAL_DIP_EXP), "BN_GLOSSY_DISC_K=" STR(BN_GLOSSY_DISC_K),
                          "BN_GLOSSY_MIN_NOV=" STR(BN_GLOSSY_MIN_NOV),
                          "BN_GLOSSY_SURFACE_EPS=" STR(BN_GLOSSY_SURFACE_EPS),
                          "BN_GLOSSY_LEVEL_C=" STR(BN_GLOSSY_LEVEL_C)};
    GLuint prog = gpu_test_program(ctx, "test_glossy.frag", defs, (int)(sizeof defs / sizeof defs[0]));
    GLuint targets[3] = {0};
    GLuint fbo = gpu_test_target(gl, GRID_W, GRID_H, 3, targets);

    (void)build_level; /* reflect_scene.h's one-level impostor: not needed here */
    init_models();
    bn_cube_chain rad = {0};
    glossy_build_chain(&rad, &SC, PROBE, FACE);
    CHECK(rad.levels == LEVELS);
    tables T;
    memset(&T, 0, sizeof T);
    T.rad = &rad;
    for (int i = 0; i < NMAT; i++) {
        T.dfg[i] = malloc(sizeof(float) * 3 * DFG_N * DFG_N);
        bn_glossy_dfg_table(&MODELS[i], DFG_N, DFG_SAMPLES, T.dfg[i]);
    }
    T.karis = malloc(sizeof(float) * 2 * DFG_N * DFG_N);
    bn_ggx_dfg_table(DFG_N, DFG_SAMPLES, T.karis);

    float *in[4];
    for (int i = 0; i < 4; i++)
        in[i] = calloc(4 * NPIX, sizeof(float));
    make_inputs(&rad, in[0], in[1], in[2], in[3]);
    GLuint intex[4];
    for (int i = 0; i < 4; i++) {
        intex[i] = gpu_test_texture_rgba32f(gl, GRID_W, GRID_H, in[i]);
        gl->BindTextureUnit((GLuint)i, intex[i]);
    }
    /* the runtime's probe upload (rt_asset.h) */
    GLuint crad = rt_probe_upload_cube(gl, &rad, rad.levels, GL_RGBA32F, 0);
    GLuint cdist = rt_probe_upload_cube(gl, &rad, rad.levels, GL_R32F, 1);
    GLuint vrad = rt_probe_array_view(gl, crad, GL_RGBA32F, LEVELS), vdist = rt_probe_array_view(gl, cdist, GL_R32F, LEVELS);
    float lutf[3 * 33];
    for (int k = 0; k < 33; k++)
        for (int c = 0; c < 3; c++)
            lutf[3 * k + c] = (float)MODELS[4].lut[c][k];
    GLuint trough = texture_1d(gl, GL_R32F, GL_RED, LEVELS, ROUGH);
    GLuint tlut = texture_1d(gl, GL_RGB32F, GL_RGB, 33, lutf);
    GLuint tkaris = texture_2d(gl, GL_RG32F, GL_RG, DFG_N, T.karis);
    GLuint tdfg[NMAT];
    for (int i = 0; i < NMAT; i++)
        tdfg[i] = texture_2d(gl, GL_RGB32F, GL_RGB, DFG_N, T.dfg[i]);
    gl->BindTextureUnit(4, vrad);
    gl->BindTextureUnit(5, vdist);
    gl->BindTextureUnit(6, crad);
    gl->BindTextureUnit(7, trough);
    gl->BindTextureUnit(8, tlut);
    gl->BindTextureUnit(10, tkaris);
    bn_error ge = {0};
    CHECK_MSG(rt_gl_check(gl, "setup", &ge) == BN_OK, "%s", ge.msg);

    draw draws[64];
    int nd = 0;
    static const char *const mode_names[4] = {"auto", "far", "disc", "unlocalized"};
    static char labels[64][64];
    draws[nd++] = (draw){1, 0, 0, 0, 0, "helpers"};
    draws[nd++] = (draw){2, 0, 0, 0, 0, "solid angle"};
    for (int m = 0; m < NMAT; m++) {
        snprintf(labels[nd], sizeof labels[nd], "fresnel, E_F, Karis: model %d", (int)MODELS[m].kind);
        draws[nd] = (draw){3, 0, 0, m, 0, labels[nd]};
        nd++;
    }
    static const int counts[4] = {1, 3, LEVELS, LEVELS + 4};
    for (int k = 0; k < 4; k++) {
        snprintf(labels[nd], sizeof labels[nd], "prefiltered, count %d", counts[k]);
        draws[nd] = (draw){4, 0, 0, 0, counts[k], labels[nd]};
        nd++;
    }
    for (int lod = 1; lod <= 4; lod++)
        for (int m = 0; m < 4; m++) {
            snprintf(labels[nd], sizeof labels[nd], "clusters %d^2 %s", rad.level[lod].size, mode_names[m]);
            draws[nd] = (draw){0, m, lod, 0, 0, labels[nd]};
            nd++;
        }

    gpu_out *g = malloc(sizeof *g);
    long total_flips = 0, total_cases = 0;
    for (int k = 0; k < nd && prog; k++) {
        const draw *dw = &draws[k];
        gl->BindTextureUnit(9, tdfg[dw->op == 3 ? dw->mat : 0]);
        run_draw(ctx, prog, fbo, dw, g);
        result r = check_draw(dw, &T, in[0], in[1], in[2], in[3], g);
        printf("%-36s %4ld cases: agree %4ld, flips %ld, fail %ld; worst rel err %.2g", dw->label, r.compared,
               r.agree, r.flips, r.failures, r.err);
        if (dw->op == 0)
            printf("; texels lit %.0f (disc %.0f), skipped %.0f per point", r.lit / r.compared, r.disc / r.compared,
                   r.skipped);
        printf("; undefined inputs %ld (%ld as C)\n", r.nonfinite, r.nonfinite_agree);
        CHECK_MSG(r.failures == 0, "%s: %ld cases differ beyond rounding", dw->label, r.failures);
        CHECK_MSG(r.flips <= FLIP_MAX, "%s: %ld flips > %d", dw->label, r.flips, FLIP_MAX);
        CHECK(r.compared >= NPIX - NSPECIAL);
        total_flips += r.flips, total_cases += r.compared;
        CHECK_MSG(rt_gl_check(gl, dw->label, &ge) == BN_OK, "%s", ge.msg);
    }
    printf("test_parity_glossy_gpu: %ld flips in %ld comparisons\n", total_flips, total_cases);
    CHECK_MSG(total_flips <= FLIP_TOTAL_MAX, "%ld flips in all > %d", total_flips, FLIP_TOTAL_MAX);

    free(g);
    for (int i = 0; i < 4; i++)
        free(in[i]);
    for (int i = 0; i < NMAT; i++)
        free(T.dfg[i]);
    free(T.karis);
    GLuint texs[10] = {intex[0], intex[1], intex[2], intex[3], crad, cdist, vrad, vdist, trough, tlut};
    gl->DeleteTextures(10, texs);
    gl->DeleteTextures(1, &tkaris);
    gl->DeleteTextures(NMAT, tdfg);
    gl->DeleteFramebuffers(1, &fbo);
    gl->DeleteTextures(3, targets);
    if (prog)
        gl->DeleteProgram(prog);
    bn_cube_chain_free(&rad);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_parity_glossy_gpu");
}
