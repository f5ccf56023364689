/* test_parity_vpl_gpu.c: CPU <-> GPU parity of shaders/common_vpl.glsl and
 * bn_vpl (docs/conventions.md §1), under OSMesa.
 *
 * The scene of unit_vpl.c (reflect_scene.h: the room [-1, 1]^3 with the
 * inner block, no skylight), its distance impostor seen from o = PROBE
 * uploaded as the baker lays a level out (face f as-is to
 * GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, GL_R32F, GL_LINEAR or GL_NEAREST,
 * GL_TEXTURE_CUBE_MAP_SEAMLESS on), and 256 VPLs on the walls and the block,
 * uploaded as their three accessors are (tightly packed VEC3 floats) into
 * three std430 SSBOs at common_vpl.glsl's default bindings. A fragment
 * shader (written by this test next to links to the shaders/ files it
 * includes, so the real loader resolves the #includes) evaluates one shaded
 * point per pixel: x, n, v and the material index from RGBA32F textures
 * (texelFetch: the same float bits as C), the set, probe, mode and tau from
 * uniforms, the roulette seed = the pixel index; it writes the result to
 * three RGBA32F targets. The C twin evaluates the same inputs.
 *
 * Operations (u_op): 0 vpl_shade (every mode), 1 vpl_contrib of VPL
 * (pixel mod count), 2 vpl_visible towards that VPL, 3 the hash; u_lobes
 * sets every material's lobes (BN_VPL_LOBES_ALL, or DIFFUSE in two draws).
 *
 * Agreement:
 *   - hash: bit for bit (the 32 bits in two exact 16-bit halves, and
 *     vpl_uniform);
 *   - vpl_contrib: |gpu - c| <= REL_CONTRIB max_c |c| per channel: float
 *     arithmetic in another order; GGX D loses precision near n.h = 1 at the
 *     smaller alphas (shaders/README.md, "Float conditioning"), where unit_vpl
 *     measures the C float 1.4e-4 off the double reference;
 *   - vpl_visible: the same decision and the same fetch count;
 *   - vpl_shade: the same decisions (contributing, tested, skipped and
 *     visible counts), |gpu - c| <= REL_SUM max(max_c unshadowed_c, max_c |c|)
 *     for radiance, unshadowed and total, and the same fetch count but for
 *     FETCH_SLACK: the secant's convergence test |q - 1| <= 1e-5
 *     (bn_reflect.h) ends a search one step earlier on one side when q lies
 *     within rounding of it, which saves up to secant_steps - 1 reads and
 *     changes no decision. Such pixels are counted (fetch flips) and bounded
 *     (FETCH_FLIP_FRAC of a draw's cases).
 * Flips. The shading takes discrete decisions on float values: the impostor
 * search's (bn_reflect.h), the visibility window eps L < d < (1 - eps) L,
 * Ward's bins (float bits of c_j) and k*, the roulette's u_j < p_j. Where a
 * value lies within rounding of its threshold, the two sides may decide
 * differently. Such a case is a flip when the C twin on the inputs perturbed
 * by a few ulp (x, n, v by up to 4e-6 relative, 32 tries) reproduces the GPU
 * result within the tolerance; flips are counted and bounded (FLIP_MAX per
 * draw, FLIP_TOTAL_MAX in all); a mismatch no perturbation explains fails.
 * Non-finite inputs (GLSL leaves NaN undefined) are evaluated and reported,
 * not failed.
 * Cut sums (check_cut): the set repeated to 4096 VPLs, every one tested,
 * exceeds llvmpipe's loop limit; vpl_shade's flag must match the count.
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

#include "bn/bn_cubemap.h"
#include "bn/bn_exr.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_reflect.h"
#include "bn/bn_vpl.h"
#include "gpu_test.h"
#include "parity_inputs.h"

/* The C constants the shader takes as defines must be numbers here: an
 * undefined one would be injected as its own name, and GLSL's #if then reads
 * it as 0 (that happened: BN_RATIONAL_DIP_EXP fell through to exponent 6). */
#if !defined(BN_RATIONAL_DIP_EXP) || !defined(BN_REFLECT_T0) || !defined(BN_VPL_WARD_BINS)
#error "the shader's defines need bn_fresnel.h, bn_reflect.h and bn_vpl.h"
#endif

#define STR2(x) #x
#define STR(x) STR2(x)

#define GRID_W 32 /* a macro: the shader's text uses it too */
#define GRID_H 32
enum { FACE = 64, NVPL = 256, NPIX = GRID_W * GRID_H, NSPECIAL = 64, NMAT = 7 };
#define FAR ((float)REFLECT_FAR)
#define CLAMP_DIST 0.1f
/* Tolerances (see the head), measured on llvmpipe (Mesa 22.3.6, LLVM 15):
 * single contributions 3.0e-5 relative: 1e-4, the project's default where the
 * computation is the same (test_parity_reflect_gpu); sums of about 100 of them
 * 8.4e-5: 1.3e-4 (1.5 x). */
#define REL_CONTRIB 1e-4
#define REL_SUM 1.3e-4
/* Fetches a pixel may differ by when every decision agrees (measured at most
 * 2), and the share of a draw's cases that may (measured 9.8 %, the
 * full-visibility draw: 109 searches per pixel). */
#define FETCH_SLACK 3
#define FETCH_FLIP_FRAC 0.15
/* Decision flips allowed per draw (of 1004 defined cases) and in all draws:
 * measured at most 2 per draw and 10 in all (9 of them the pixel whose view
 * lies in the tangent plane, n.v = 0 within rounding, where the specular
 * lobe's V switches on or off; 1 a Ward bin). */
#define FLIP_MAX 3
#define FLIP_TOTAL_MAX 15

static const char *const FRAG =
    "#version 450 core\n"
    "// test_vpl.frag: written by tests/parity/test_parity_vpl.c; one shaded point per pixel.\n"
    "#include \"common_vpl.glsl\"\n"
    "layout(binding = 0) uniform sampler2D u_in0; // x\n"
    "layout(binding = 1) uniform sampler2D u_in1; // n, material index\n"
    "layout(binding = 2) uniform sampler2D u_in2; // v\n"
    "layout(binding = 3) uniform samplerCube u_dist;\n"
    "uniform vpl_material u_mat[7];\n"
    "uniform int u_count;\n"
    "uniform float u_clamp;\n"
    "uniform vec3 u_o;\n"
    "uniform float u_far;\n"
    "uniform int u_lin_min, u_lin_max, u_secant, u_op, u_mode;\n"
    "uniform float u_tau;\n"
    "uniform int u_lobes;\n"
    "layout(location = 0) out vec4 o_0;\n"
    "layout(location = 1) out vec4 o_1;\n"
    "layout(location = 2) out vec4 o_2;\n"
    "void main()\n"
    "{\n"
    "    ivec2 p = ivec2(gl_FragCoord.xy);\n"
    "    int idx = p.y * " STR(GRID_W) " + p.x;\n"
    "    vec4 a = texelFetch(u_in0, p, 0), b = texelFetch(u_in1, p, 0), c = texelFetch(u_in2, p, 0);\n"
    "    vpl_material m = u_mat[clamp(int(b.w), 0, 6)];\n"
    "    m.lobes = u_lobes;\n"
    "    vpl_probe probe = vpl_probe(u_o, u_far, u_lin_min, u_lin_max, u_secant);\n"
    "    o_0 = vec4(0.0); o_1 = vec4(0.0); o_2 = vec4(0.0);\n"
    "    if (u_op == 0) {\n"
    "        vpl_result r = vpl_shade(vpl_set(u_count, u_clamp), u_dist, probe, m, a.xyz, b.xyz, c.xyz, u_mode, u_tau,\n"
    "                                 uint(idx));\n"
    "        o_0 = vec4(r.radiance, r.total);\n"
    "        o_1 = vec4(r.unshadowed, r.cut != 0 ? -float(r.contributing) : float(r.contributing));\n"
    "        o_2 = vec4(float(r.tested), float(r.skipped), float(r.visible), float(r.fetches));\n"
    "    } else if (u_op == 1 || u_op == 2) {\n"
    "        int j = idx % u_count, q = 3 * j;\n"
    "        vec3 y = vec3(vpl_position[q], vpl_position[q + 1], vpl_position[q + 2]);\n"
    "        vec3 ny = vec3(vpl_normal[q], vpl_normal[q + 1], vpl_normal[q + 2]);\n"
    "        vec3 phi = vec3(vpl_flux[q], vpl_flux[q + 1], vpl_flux[q + 2]);\n"
    "        if (u_op == 1) {\n"
    "            vec3 cc = vpl_contrib(m, u_clamp, a.xyz, b.xyz, c.xyz, y, ny, phi);\n"
    "            o_0 = vec4(cc, shading_luminance(cc));\n"
    "        } else {\n"
    "            int f = 0;\n"
    "            bool vis = vpl_visible(u_dist, probe, a.xyz, y, f);\n"
    "            o_0 = vec4(vis ? 1.0 : 0.0, float(f), 0.0, 0.0);\n"
    "        }\n"
    "    } else {\n"
    "        uint s = uint(idx), j = uint(idx) * 7u + 3u;\n"
    "        uint h = vpl_hash(s, j), g = vpl_pcg(s);\n"
    "        o_0 = vec4(float(h >> 16u), float(h & 0xFFFFu), vpl_uniform(s, j), 0.0);\n"
    "        o_1 = vec4(float(g >> 16u), float(g & 0xFFFFu), 0.0, 0.0);\n"
    "    }\n"
    "}\n";

#include "reflect_scene.h"
#include "vpl_materials.h"

/* ---- materials (as unit_vpl.c) ---- */

static bn_vpl_material MATS[NMAT];

static void init_materials(void) { vpl_materials_init(MATS); }

/* ---- scene: VPLs on the walls and the block, shaded points ---- */

static const scene SC = {1, 0};

/* A uniform point of one of the room's walls or the block's five free faces, and its normal. */
static void surface_point(bn_test_rng *rng, bn_vec3d *p, bn_vec3d *n)
{
    for (;;) {
        int f = (int)(bn_test_uniform(rng) * 11.0);
        double c[3], nn[3] = {0, 0, 0};
        for (int i = 0; i < 3; i++)
            c[i] = 2.0 * bn_test_uniform(rng) - 1.0;
        int ax = f / 2;
        if (f < 6) { /* a wall, normal into the room */
            c[ax] = f % 2 ? 1.0 : -1.0;
            nn[ax] = f % 2 ? -1.0 : 1.0;
        } else {
            /* the block: faces +x -x +y +z -z (its bottom rests on the floor) */
            static const int bax[5] = {0, 0, 1, 2, 2};
            static const double bsg[5] = {1, -1, 1, 1, -1};
            int k = f - 6;
            ax = bax[k];
            for (int i = 0; i < 3; i++)
                c[i] = BLOCK_MIN[i] + (BLOCK_MAX[i] - BLOCK_MIN[i]) * bn_test_uniform(rng);
            c[ax] = bsg[k] > 0 ? BLOCK_MAX[ax] : BLOCK_MIN[ax];
            nn[ax] = bsg[k];
        }
        *p = bn_v3d(c[0], c[1], c[2]);
        *n = bn_v3d(nn[0], nn[1], nn[2]);
        int under = c[0] > BLOCK_MIN[0] && c[0] < BLOCK_MAX[0] && c[1] >= BLOCK_MIN[1] && c[1] < BLOCK_MAX[1] &&
                    c[2] > BLOCK_MIN[2] && c[2] < BLOCK_MAX[2];
        if (!under)
            return;
    }
}

static float vpos[3 * NVPL], vnrm[3 * NVPL], vflux[3 * NVPL];

static void make_vpls(void)
{
    bn_test_rng rng = {0x9a91ull};
    for (int j = 0; j < NVPL; j++) {
        bn_vec3d p, n;
        surface_point(&rng, &p, &n);
        double mag = pow(10.0, -3.0 * bn_test_uniform(&rng));
        vpos[3 * j] = (float)p.x, vpos[3 * j + 1] = (float)p.y, vpos[3 * j + 2] = (float)p.z;
        vnrm[3 * j] = (float)n.x, vnrm[3 * j + 1] = (float)n.y, vnrm[3 * j + 2] = (float)n.z;
        for (int c = 0; c < 3; c++)
            vflux[3 * j + c] = (float)(mag * (0.6 + 0.4 * bn_test_uniform(&rng)));
    }
}

static void put3(float *dst, bn_vec3f v, float w) { dst[0] = v.x, dst[1] = v.y, dst[2] = v.z, dst[3] = w; }

/* Pixel inputs: x, n (unit), v (unit), material index. Regular points in free
 * space near o (the dynamic objects a probe serves) and on the surfaces, then
 * the special ones. */
static void make_points(float *in0, float *in1, float *in2)
{
    bn_test_rng rng = {0x9a9ebull};
    int nreg = NPIX - NSPECIAL;
    for (int i = 0; i < nreg; i++) {
        bn_vec3d x, n;
        if (i % 4 != 3) {
            do {
                x = bn_madd3d(PROBE, rand_dir(&rng), 0.05 + 0.55 * bn_test_uniform(&rng));
            } while (in_block(x) || fabs(x.x) > 0.98 || fabs(x.y) > 0.98 || fabs(x.z) > 0.98);
            n = rand_dir(&rng);
        } else {
            surface_point(&rng, &x, &n);
        }
        bn_vec3d v = rand_dir(&rng);
        if (bn_dot3d(v, n) < 0)
            v = bn_neg3d(v);
        put3(in0 + 4 * i, bn_v3d_to_f(x), 0);
        put3(in1 + 4 * i, bn_norm3f(bn_v3d_to_f(n)), (float)(i % NMAT));
        put3(in2 + 4 * i, bn_norm3f(bn_v3d_to_f(v)), 0);
    }
    for (int k = 0; k < NSPECIAL; k++) {
        int i = nreg + k;
        bn_vec3f x = bn_v3d_to_f(PROBE), n = bn_norm3f(bn_v3d_to_f(rand_dir(&rng))), v = bn_v3f(0, 0, 1);
        v = bn_dot3f(v, n) < 0 ? bn_neg3f(v) : v;
        int j = (k * 37) % NVPL;
        if (k < 8) { /* x at o exactly */
        } else if (k < 16) { /* x at a VPL, on its surface */
            x = bn_v3f(vpos[3 * j], vpos[3 * j + 1], vpos[3 * j + 2]);
            n = bn_v3f(vnrm[3 * j], vnrm[3 * j + 1], vnrm[3 * j + 2]);
            v = bn_norm3f(bn_add3f(n, bn_v3f(0.3f, 0.2f, 0.1f)));
        } else if (k < 24) { /* within rounding of o */
            x = bn_v3f(x.x + 1e-7f, x.y, x.z - 1e-7f);
        } else if (k < 32) { /* grazing view: v in the tangent plane */
            bn_vec3f t, b;
            bn_basis3f(n, &t, &b);
            v = t;
        } else if (k < 40) { /* on the floor, looking up */
            x = bn_v3f(-0.6f + 0.1f * (float)(k - 32), -1.0f, 0.4f);
            n = bn_v3f(0, 1, 0);
            v = bn_norm3f(bn_v3f(0.2f, 1.0f, -0.1f));
        } else { /* non-finite and zero inputs: reported, not compared */
            int w = k - 40;
            parity_bad_input(w, &x, &n, &v);
        }
        put3(in0 + 4 * i, x, 0);
        put3(in1 + 4 * i, n, (float)(k % NMAT));
        put3(in2 + 4 * i, v, 0);
    }
}

static int defined_in(const float *a, const float *b, const float *c)
{
    for (int i = 0; i < 3; i++)
        if (!isfinite(a[i]) || !isfinite(b[i]) || !isfinite(c[i]))
            return 0;
    /* zero normals and views: C gives zeros; GLSL computes 0 * inf of 1 / length */
    return (b[0] != 0 || b[1] != 0 || b[2] != 0) && (c[0] != 0 || c[1] != 0 || c[2] != 0) &&
           fabsf(b[0]) < 1e19f && fabsf(b[1]) < 1e19f;
}

/* ---- GL ---- */

static GLuint upload_cube(const bn_gl *gl, const bn_cube_level *L, GLenum filter)
{
    GLuint tex = 0;
    int s = L->size;
    gl->GenTextures(1, &tex);
    gl->BindTexture(GL_TEXTURE_CUBE_MAP, tex);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (int f = 0; f < 6; f++)
        gl->TexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + (GLenum)f, 0, GL_R32F, s, s, 0, GL_RED, GL_FLOAT,
                       L->distance + (size_t)f * s * s);
    gpu_test_cube_state(gl, 0, filter, filter);
    return tex;
}

static GLuint upload_ssbo(const bn_gl *gl, const float *data, size_t count, GLuint binding)
{
    GLuint buf = 0;
    gl->CreateBuffers(1, &buf);
    gl->NamedBufferStorage(buf, (GLsizeiptr)(count * sizeof(float)), data, 0);
    gl->BindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, buf);
    return buf;
}

static int make_shader_dir(char *dir, size_t cap)
{
    static const char *const links[] = {"common_vpl.glsl",   "common_reflect.glsl", "common_brdf.glsl",
                                  "common_fresnel.glsl", "common_shading.glsl", "fullscreen.vert"};
    return gpu_test_shader_dir(dir, cap, "vpl_shaders", links, (int)(sizeof links / sizeof links[0]), "test_vpl.frag", FRAG);
}

static void set_material(const bn_gl *gl, GLuint prog, int i, const bn_vpl_material *m)
{
    char name[64];
#define LOC(field) (snprintf(name, sizeof name, "u_mat[%d]." field, i), gl->GetUniformLocation(prog, name))
    gl->Uniform3f(LOC("base_color"), m->base_color.x, m->base_color.y, m->base_color.z);
    gl->Uniform1f(LOC("metallic"), m->metallic);
    gl->Uniform1f(LOC("roughness"), m->roughness);
    gl->Uniform1i(LOC("fresnel"), m->fresnel);
    gl->Uniform3f(LOC("f0"), m->f0.x, m->f0.y, m->f0.z);
    gl->Uniform3f(LOC("fa"), m->fa.x, m->fa.y, m->fa.z);
    gl->Uniform3f(LOC("fb"), m->fb.x, m->fb.y, m->fb.z);
#undef LOC
}

typedef struct draw {
    int op, mode, filter, lin_min, lin_max, secant, count;
    float tau;
    const char *label;
    int lobes; /* BN_VPL_LOBES_* of every material */
} draw;

typedef struct gpu_out {
    float o0[4 * NPIX], o1[4 * NPIX], o2[4 * NPIX];
} gpu_out;

static void run_draw(bn_rt_context *ctx, GLuint prog, GLuint fbo, const draw *dw, gpu_out *out)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    gl->UseProgram(prog);
    for (int i = 0; i < NMAT; i++)
        set_material(gl, prog, i, &MATS[i]);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_count"), dw->count);
    gl->Uniform1f(gl->GetUniformLocation(prog, "u_clamp"), CLAMP_DIST);
    bn_vec3f o = bn_v3d_to_f(PROBE);
    gl->Uniform3f(gl->GetUniformLocation(prog, "u_o"), o.x, o.y, o.z);
    gl->Uniform1f(gl->GetUniformLocation(prog, "u_far"), FAR);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_lin_min"), dw->lin_min);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_lin_max"), dw->lin_max);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_secant"), dw->secant);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_op"), dw->op);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_mode"), dw->mode);
    gl->Uniform1f(gl->GetUniformLocation(prog, "u_tau"), dw->tau);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_lobes"), dw->lobes);
    gl->UseProgram(0);
    float *dst[3] = {out->o0, out->o1, out->o2};
    gpu_test_draw_read_n(ctx, prog, fbo, GRID_W, GRID_H, 3, dst);
}

/* ---- the C twin of one pixel ---- */

typedef struct c_out {
    float o0[4], o1[4], o2[4];
} c_out;

static c_out c_eval(const draw *dw, const bn_reflect_sampler *dist, int idx, bn_vec3f x, bn_vec3f n, bn_vec3f v,
                    int mi)
{
    c_out r;
    memset(&r, 0, sizeof r);
    bn_vpl_probe probe = {bn_v3d_to_f(PROBE), FAR, dw->lin_min, dw->lin_max, dw->secant};
    bn_vpl_material mat_lobes = MATS[mi < 0 ? 0 : (mi > NMAT - 1 ? NMAT - 1 : mi)];
    mat_lobes.lobes = dw->lobes;
    const bn_vpl_material *m = &mat_lobes;
    if (dw->op == 0) {
        bn_vpl_set set = {vpos, vnrm, vflux, dw->count < NVPL ? dw->count : NVPL, CLAMP_DIST};
        bn_vpl_resultf s = bn_vpl_shadef(&set, dist, &probe, m, x, n, v, dw->mode, dw->tau, (uint32_t)idx);
        put3(r.o0, s.radiance, s.total);
        put3(r.o1, s.unshadowed, (float)s.contributing);
        r.o2[0] = (float)s.tested, r.o2[1] = (float)s.skipped, r.o2[2] = (float)s.visible, r.o2[3] = (float)s.fetches;
    } else if (dw->op == 1 || dw->op == 2) {
        int j = idx % dw->count;
        bn_vec3f y = bn_v3f(vpos[3 * j], vpos[3 * j + 1], vpos[3 * j + 2]);
        bn_vec3f ny = bn_v3f(vnrm[3 * j], vnrm[3 * j + 1], vnrm[3 * j + 2]);
        bn_vec3f phi = bn_v3f(vflux[3 * j], vflux[3 * j + 1], vflux[3 * j + 2]);
        if (dw->op == 1) {
            bn_vec3f c = bn_vpl_contribf(m, CLAMP_DIST, x, n, v, y, ny, phi);
            put3(r.o0, c, bn_luminancef(c));
        } else {
            int f = 0;
            int vis = bn_vpl_visiblef(dist, &probe, x, y, &f);
            r.o0[0] = vis ? 1.0f : 0.0f, r.o0[1] = (float)f;
        }
    } else {
        uint32_t s = (uint32_t)idx, j = (uint32_t)idx * 7u + 3u;
        uint32_t h = bn_vpl_hash(s, j), g = bn_vpl_pcg(s);
        r.o0[0] = (float)(h >> 16), r.o0[1] = (float)(h & 0xFFFFu), r.o0[2] = bn_vpl_uniformf(s, j);
        r.o1[0] = (float)(g >> 16), r.o1[1] = (float)(g & 0xFFFFu);
    }
    return r;
}

typedef struct cmp {
    int agree;      /* everything, fetch counts included */
    int decisions;  /* decisions and values; fetches within FETCH_SLACK */
    double err;     /* relative error of the values */
    double dfetch;  /* |fetches_gpu - fetches_c| */
} cmp;

static double maxabs3(const float *a) { return fmax(fabs(a[0]), fmax(fabs(a[1]), fabs(a[2]))); }

static cmp compare(const draw *dw, const c_out *c, const gpu_out *g, int p)
{
    cmp r = {1, 1, 0, 0};
    const float *g0 = g->o0 + 4 * p, *g1 = g->o1 + 4 * p, *g2 = g->o2 + 4 * p;
    if (dw->op == 3) {
        for (int i = 0; i < 3; i++)
            r.agree &= c->o0[i] == g0[i];
        for (int i = 0; i < 2; i++)
            r.agree &= c->o1[i] == g1[i];
        r.decisions = r.agree;
        return r;
    }
    if (dw->op == 2) {
        r.agree = r.decisions = c->o0[0] == g0[0] && c->o0[1] == g0[1];
        return r;
    }
    if (dw->op == 1) {
        double sc = maxabs3(c->o0);
        for (int i = 0; i < 4; i++)
            r.err = fmax(r.err, sc > 0 ? fabs((double)g0[i] - c->o0[i]) / sc : fabs((double)g0[i]));
        r.agree = r.decisions = sc > 0 ? r.err <= REL_CONTRIB : r.err == 0;
        return r;
    }
    for (int i = 0; i < 3; i++)
        r.decisions &= c->o2[i] == g2[i];
    r.decisions &= c->o1[3] == g1[3];
    r.dfetch = fabs((double)c->o2[3] - g2[3]);
    double sc = fmax(maxabs3(c->o1), maxabs3(c->o0));
    for (int i = 0; i < 3; i++) {
        r.err = fmax(r.err, sc > 0 ? fabs((double)g0[i] - c->o0[i]) / sc : fabs((double)g0[i]));
        r.err = fmax(r.err, sc > 0 ? fabs((double)g1[i] - c->o1[i]) / sc : fabs((double)g1[i]));
    }
    double st = fabs(c->o0[3]);
    r.err = fmax(r.err, st > 0 ? fabs((double)g0[3] - c->o0[3]) / st : fabs((double)g0[3]));
    r.decisions &= sc > 0 ? r.err <= REL_SUM : r.err == 0;
    r.agree = r.decisions && r.dfetch == 0;
    r.decisions &= r.dfetch <= FETCH_SLACK;
    return r;
}

typedef struct result {
    long compared, agree, flips, fetch_flips, failures, nonfinite, nonfinite_agree;
    double err, tested, contributing, dfetch;
} result;

static result check_draw(const draw *dw, const bn_reflect_sampler *dist, const float *in0, const float *in1,
                         const float *in2, const gpu_out *g)
{
    result res = {0};
    bn_test_rng rng = {0xf11bull};
    for (int p = 0; p < NPIX; p++) {
        bn_vec3f x = bn_v3f(in0[4 * p], in0[4 * p + 1], in0[4 * p + 2]);
        bn_vec3f n = bn_v3f(in1[4 * p], in1[4 * p + 1], in1[4 * p + 2]);
        bn_vec3f v = bn_v3f(in2[4 * p], in2[4 * p + 1], in2[4 * p + 2]);
        int mi = (int)in1[4 * p + 3];
        c_out c = c_eval(dw, dist, p, x, n, v, mi);
        cmp m = compare(dw, &c, g, p);
        if (dw->op != 3 && !defined_in(in0 + 4 * p, in1 + 4 * p, in2 + 4 * p)) {
            res.nonfinite++;
            res.nonfinite_agree += m.agree;
            continue;
        }
        res.compared++;
        if (dw->op == 0)
            res.tested += c.o2[0], res.contributing += c.o1[3];
        if (m.agree) {
            res.agree++;
            res.err = fmax(res.err, m.err);
            continue;
        }
        if (m.decisions) { /* only the fetch count, by a secant convergence test (see the head) */
            res.fetch_flips++;
            res.err = fmax(res.err, m.err);
            res.dfetch = fmax(res.dfetch, m.dfetch);
            continue;
        }
        int explained = 0;
        for (int k = 0; k < 32 && !explained && dw->op != 3; k++) {
            double eps = k < 16 ? 1e-6 : 4e-6;
            bn_vec3f xp = x, np = n, vp = v;
            float *px = &xp.x, *pn = &np.x, *pv = &vp.x;
            for (int i = 0; i < 3; i++) {
                px[i] += (float)(eps * (2.0 * bn_test_uniform(&rng) - 1.0) * fmax(fabs(px[i]), 1e-3));
                pn[i] += (float)(eps * (2.0 * bn_test_uniform(&rng) - 1.0));
                pv[i] += (float)(eps * (2.0 * bn_test_uniform(&rng) - 1.0));
            }
            c_out cp = c_eval(dw, dist, p, xp, np, vp, mi);
            explained = compare(dw, &cp, g, p).decisions;
        }
        if (explained) {
            res.flips++;
            continue;
        }
        if (res.failures++ < 6) {
            const float *g0 = g->o0 + 4 * p, *g1 = g->o1 + 4 * p, *g2 = g->o2 + 4 * p;
            fprintf(stderr,
                    "  %s: pixel %d x (%.9g, %.9g, %.9g) n (%.9g, %.9g, %.9g) v (%.9g, %.9g, %.9g) mat %d:\n"
                    "    C   %.7g %.7g %.7g %.7g | %.7g %.7g %.7g %.7g | %g %g %g %g\n"
                    "    GPU %.7g %.7g %.7g %.7g | %.7g %.7g %.7g %.7g | %g %g %g %g (rel err %.3g)\n",
                    dw->label, p, x.x, x.y, x.z, n.x, n.y, n.z, v.x, v.y, v.z, mi, c.o0[0], c.o0[1], c.o0[2],
                    c.o0[3], c.o1[0], c.o1[1], c.o1[2], c.o1[3], c.o2[0], c.o2[1], c.o2[2], c.o2[3], g0[0], g0[1],
                    g0[2], g0[3], g1[0], g1[1], g1[2], g1[3], g2[0], g2[1], g2[2], g2[3], m.err);
        }
    }
    return res;
}

/* llvmpipe's loop limit (docs/runtime.md): every loop of an invocation ends
 * once their iterations together reach 65535, and vpl_shade flags a sum that
 * ended early (vpl_result.cut, written here as a negative contributing
 * count). The set repeated CUT_REPEAT times (4096 VPLs) with every VPL
 * tested exceeds the limit. Checked on the regular points: an unflagged pixel counted every active
 * VPL (C's count, which needs no visibility), a flagged one fewer; on
 * llvmpipe some pixel is flagged (the premise of the flag). */
enum { CUT_REPEAT = 16 };
static void check_cut(bn_rt_context *ctx, GLuint prog, GLuint fbo, GLuint dist_tex, const float *in0,
                      const float *in1, const float *in2, gpu_out *g)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    enum { BIG = CUT_REPEAT * NVPL };
    float *bp = malloc(sizeof(float) * 3 * BIG), *bn = malloc(sizeof(float) * 3 * BIG),
          *bf = malloc(sizeof(float) * 3 * BIG);
    for (int r = 0; r < CUT_REPEAT; r++) {
        memcpy(bp + (size_t)r * 3 * NVPL, vpos, sizeof vpos);
        memcpy(bn + (size_t)r * 3 * NVPL, vnrm, sizeof vnrm);
        memcpy(bf + (size_t)r * 3 * NVPL, vflux, sizeof vflux);
    }
    GLuint big[3] = {upload_ssbo(gl, bp, 3 * BIG, 8), upload_ssbo(gl, bn, 3 * BIG, 9), upload_ssbo(gl, bf, 3 * BIG, 10)};
    gl->BindTextureUnit(3, dist_tex);
    static const draw dw = {0, BN_VPL_FULL, 1, 10, 30, 4, BIG, 0.0f, "cut: full, 4096 VPLs", BN_VPL_LOBES_ALL};
    run_draw(ctx, prog, fbo, &dw, g);
    long cut = 0, whole = 0, bad = 0;
    bn_vpl_set set = {bp, bn, bf, BIG, CLAMP_DIST};
    for (int p = 0; p < NPIX - NSPECIAL; p++) { /* the regular points (the special ones test guards) */
        const float *a = in0 + 4 * p, *b = in1 + 4 * p, *c = in2 + 4 * p;
        int mi = (int)b[3];
        const bn_vpl_material *m = &MATS[mi < 0 ? 0 : (mi > NMAT - 1 ? NMAT - 1 : mi)];
        bn_vpl_resultf u = bn_vpl_shadef(&set, NULL, NULL, m, bn_v3f(a[0], a[1], a[2]), bn_v3f(b[0], b[1], b[2]),
                                         bn_v3f(c[0], c[1], c[2]), BN_VPL_UNSHADOWED, 0.0f, 0);
        float gc = g->o1[4 * p + 3];
        int ok = gc < 0 ? -gc < (float)u.contributing : gc == (float)u.contributing;
        cut += gc < 0, whole += gc >= 0;
        if (!ok && bad++ < 4)
            printf("  pixel %d: GPU count %g (negative: cut), C %d\n", p, (double)gc, u.contributing);
    }
    const char *rn = bn_rt_renderer(ctx);
    int llvmpipe = rn && strstr(rn, "llvmpipe") != NULL;
    printf("%-34s pixels flagged cut %ld, whole %ld, count inconsistent with the flag %ld (%s)\n", dw.label, cut, whole,
           bad, rn ? rn : "?");
    CHECK_MSG(bad == 0, "%s: %ld pixels whose count disagrees with their cut flag", dw.label, bad);
    if (llvmpipe)
        CHECK_MSG(cut > 0, "%s: llvmpipe cut no sum (its loop limit changed?)", dw.label);
    gl->DeleteBuffers(3, big);
    free(bp);
    free(bn);
    free(bf);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    char dir[1024];
    if (!make_shader_dir(dir, sizeof dir)) {
        fprintf(stderr, "test_parity_vpl_gpu: cannot write the shader directory %s\n", dir);
        return 1;
    }
    bn_rt_context *ctx = gpu_test_context_in(BN_RT_BACKEND_OSMESA, "test_parity_vpl_gpu", dir);
    const bn_gl *gl = bn_rt_gl(ctx);
    gl->Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);

    const char *defs[] = {"BN_REFLECT_T0=" STR(BN_REFLECT_T0),
                          "BN_REFLECT_MAX_LIN=" STR(BN_REFLECT_MAX_LIN),
                          "BN_REFLECT_MAX_SECANT=" STR(BN_REFLECT_MAX_SECANT),
                          "BN_REFLECT_ORIGIN_EPS=" STR(BN_REFLECT_ORIGIN_EPS),
                          "BN_REFLECT_SECANT_EPS=" STR(BN_REFLECT_SECANT_EPS),
                          "BN_RATIONAL_DIP_EXP=" STR(BN_RATIONAL_DIP_EXP),
                          "BN_VPL_WARD_BINS=" STR(BN_VPL_WARD_BINS),
                          "BN_VPL_WARD_SHIFT=" STR(BN_VPL_WARD_SHIFT),
                          "BN_VPL_VIS_EPS=" STR(BN_VPL_VIS_EPS),
                          "BN_VPL_MIN_CLAMP=" STR(BN_VPL_MIN_CLAMP)};
    GLuint prog = gpu_test_program(ctx, "test_vpl.frag", defs, (int)(sizeof defs / sizeof defs[0]));
    GLuint targets[3] = {0};
    GLuint fbo = gpu_test_target(gl, GRID_W, GRID_H, 3, targets);

    init_materials();
    make_vpls();
    bn_cube_chain chain = {0};
    build_level(&chain, &SC, PROBE, FACE);
    float *in0 = calloc(4 * NPIX, sizeof(float)), *in1 = calloc(4 * NPIX, sizeof(float)),
          *in2 = calloc(4 * NPIX, sizeof(float));
    make_points(in0, in1, in2);
    GLuint in[3] = {gpu_test_texture_rgba32f(gl, GRID_W, GRID_H, in0), gpu_test_texture_rgba32f(gl, GRID_W, GRID_H, in1),
                    gpu_test_texture_rgba32f(gl, GRID_W, GRID_H, in2)};
    GLuint dnear = upload_cube(gl, &chain.level[0], GL_NEAREST), dlin = upload_cube(gl, &chain.level[0], GL_LINEAR);
    GLuint ssbo[3] = {upload_ssbo(gl, vpos, 3 * NVPL, 8), upload_ssbo(gl, vnrm, 3 * NVPL, 9),
                      upload_ssbo(gl, vflux, 3 * NVPL, 10)};
    for (int i = 0; i < 3; i++)
        gl->BindTextureUnit((GLuint)i, in[i]);

    static const draw draws[] = {
        {3, 0, 1, 10, 30, 4, NVPL, 0.0f, "hash", BN_VPL_LOBES_ALL},
        {1, 0, 1, 10, 30, 4, NVPL, 0.0f, "contrib", BN_VPL_LOBES_ALL},
        {2, 0, 1, 10, 30, 4, NVPL, 0.0f, "visible bilinear 10-30/4", BN_VPL_LOBES_ALL},
        {2, 0, 0, 10, 30, 1, NVPL, 0.0f, "visible nearest 10-30/1", BN_VPL_LOBES_ALL},
        {0, BN_VPL_UNSHADOWED, 1, 10, 30, 4, NVPL, 0.0f, "shade unshadowed", BN_VPL_LOBES_ALL},
        {0, BN_VPL_FULL, 1, 10, 30, 4, NVPL, 0.0f, "shade full", BN_VPL_LOBES_ALL},
        {0, BN_VPL_WARD, 1, 10, 30, 4, NVPL, 0.01f, "shade ward 0.01", BN_VPL_LOBES_ALL},
        {0, BN_VPL_WARD, 1, 10, 30, 4, NVPL, 0.1f, "shade ward 0.1", BN_VPL_LOBES_ALL},
        {0, BN_VPL_ROULETTE, 1, 10, 30, 4, NVPL, 0.01f, "shade roulette 0.01", BN_VPL_LOBES_ALL},
        {0, BN_VPL_ROULETTE, 1, 10, 30, 4, NVPL, 0.1f, "shade roulette 0.1", BN_VPL_LOBES_ALL},
        {0, BN_VPL_FULL, 0, 10, 30, 1, NVPL, 0.0f, "shade full nearest 10-30/1", BN_VPL_LOBES_ALL},
        {0, BN_VPL_WARD, 1, 10, 30, 4, 200, 0.05f, "shade ward 0.05, count 200", BN_VPL_LOBES_ALL},
        {0, BN_VPL_WARD, 1, 10, 30, 4, 100000, 0.05f, "shade ward 0.05, count > buffer", BN_VPL_LOBES_ALL},
        {1, 0, 1, 10, 30, 4, NVPL, 0.0f, "contrib, diffuse lobe", BN_VPL_LOBES_DIFFUSE},
        {0, BN_VPL_WARD, 1, 10, 30, 4, NVPL, 0.1f, "shade ward 0.1, diffuse lobe", BN_VPL_LOBES_DIFFUSE},
    };
    enum { NDRAW = sizeof draws / sizeof draws[0] };
    gpu_out *g = malloc(sizeof *g);
    long total_flips = 0, total_cases = 0;
    for (int k = 0; k < NDRAW && prog; k++) {
        const draw *dw = &draws[k];
        bn_reflect_sampler dist = {&chain.level[0], dw->filter ? BN_REFLECT_BILINEAR : BN_REFLECT_NEAREST};
        gl->BindTextureUnit(3, dw->filter ? dlin : dnear);
        run_draw(ctx, prog, fbo, dw, g);
        result r = check_draw(dw, &dist, in0, in1, in2, g);
        printf("%-34s %4ld cases: agree %4ld, flips %ld, fail %ld; worst rel err %.2g", dw->label, r.compared, r.agree,
               r.flips, r.failures, r.err);
        if (dw->op == 0)
            printf("; fetch flips %ld (at most %.0f); tested %.1f of %.1f active per point", r.fetch_flips, r.dfetch,
                   r.tested / r.compared, r.contributing / r.compared);
        printf("; undefined inputs %ld (%ld as C)\n", r.nonfinite, r.nonfinite_agree);
        CHECK_MSG(r.failures == 0, "%s: %ld cases differ beyond rounding", dw->label, r.failures);
        CHECK_MSG(r.flips <= FLIP_MAX, "%s: %ld flips > %d", dw->label, r.flips, FLIP_MAX);
        CHECK_MSG(r.fetch_flips <= FETCH_FLIP_FRAC * (double)r.compared, "%s: %ld fetch flips", dw->label,
                  r.fetch_flips);
        CHECK(r.compared >= NPIX - NSPECIAL);
        total_flips += r.flips, total_cases += r.compared;
        bn_error ge = {0};
        CHECK_MSG(rt_gl_check(gl, dw->label, &ge) == BN_OK, "%s", ge.msg);
    }
    printf("test_parity_vpl_gpu: %ld flips in %ld comparisons\n", total_flips, total_cases);
    if (prog)
        check_cut(ctx, prog, fbo, dlin, in0, in1, in2, g);
    CHECK_MSG(total_flips <= FLIP_TOTAL_MAX, "%ld flips in all > %d", total_flips, FLIP_TOTAL_MAX);
    free(g);
    free(in0);
    free(in1);
    free(in2);
    gl->DeleteBuffers(3, ssbo);
    GLuint texs[5] = {in[0], in[1], in[2], dnear, dlin};
    gl->DeleteTextures(5, texs);
    gl->DeleteFramebuffers(1, &fbo);
    gl->DeleteTextures(3, targets);
    if (prog)
        gl->DeleteProgram(prog);
    bn_cube_chain_free(&chain);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_parity_vpl_gpu");
}
