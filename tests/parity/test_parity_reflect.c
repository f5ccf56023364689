/* test_parity_reflect_gpu.c: CPU <-> GPU parity of shaders/common_reflect.glsl
 * and bn_reflect (docs/conventions.md §1), under OSMesa.
 *
 * The distance impostor of unit_reflect.c (the probe at o in the room
 * [-1, 1]^3; a second scene adds an inner block and a skylight) is uploaded
 * exactly as the baker lays a level out (bn_exr.h): face f as-is to
 * GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, the distance as GL_R32F (GL_NEAREST
 * when the C side reads nearest, GL_LINEAR otherwise), the radiance RGB as
 * GL_RGBA32F with GL_LINEAR, GL_TEXTURE_CUBE_MAP_SEAMLESS on. A fragment
 * shader (written by this test next to links to shaders/common_reflect.glsl
 * and shaders/fullscreen.vert, so the real loader resolves the #include)
 * evaluates one lookup per pixel: x and R from RGBA32F textures (texelFetch:
 * the same float bits as C), o, far, the counts and the options from
 * uniforms; it writes the hit, d, radiance, flags, lookup direction, fetch
 * and step counts to four RGBA32F targets. The C twin evaluates the same
 * inputs.
 *
 * Agreement: the same flags, fetches and steps (the discrete trace), and
 *   |hit_gpu - hit_c| <= 1e-4 max(|hit_c|, 1),  |rgb_gpu - rgb_c| <= 1e-4 max(|rgb_c|, 1)
 *   |d_gpu - d_c| <= 1e-4 max(|d_c|, 1)
 * (positions and radiance are O(1) here; 1e-4 relative is the project's
 * default where the computation is the same).
 *
 * Flips. The search takes discrete decisions on float values: the texel a
 * NEAREST read picks (floor(s N), with s from GL's own face projection),
 * q < 1 at each sample, the step count int((1 - s.R)/2 lin_max). Where a
 * value lies within float rounding of its threshold, the two implementations
 * may decide differently, and the results then differ by up to a step of the
 * search (a texel, a secant step). Such a case is a flip when the C twin on
 * the inputs perturbed by a few ulp (x and R by up to 4e-6 relative, 32
 * tries) reproduces the GPU result within the tolerance above. Flips are
 * counted and bounded (BN_FLIP_MAX per draw, BN_FLIP_TOTAL_MAX in all); a
 * mismatch no perturbation explains fails. (The secant's convergence test
 * |q - 1| <= BN_REFLECT_SECANT_EPS is why flips are rare: 2007's exact q == 1
 * decided differently on the two sides for about a quarter of the converged
 * rays of an 8-step secant, and the fetch counts then differed.) Non-finite inputs (GLSL leaves NaN undefined) are
 * evaluated and reported, not failed.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bn/bn_cubemap.h"
#include "bn/bn_exr.h"
#include "bn/bn_reflect.h"
#include "gpu_test.h"

#define STR2(x) #x
#define STR(x) STR2(x)

enum { FACE = 64, NCLASS = 6, NPER = 192, NSPECIAL = 64, GRID_W = 64 };
enum { NCASE = NCLASS * NPER + NSPECIAL, GRID_H = (NCASE + GRID_W - 1) / GRID_W };
#define FAR ((float)REFLECT_FAR)
#define REL 1e-4
/* Flips allowed per draw (of 1204 defined cases) and in all 32 draws. Measured
 * on llvmpipe (Mesa 22.3.6): 0 with nearest distances, at most 1 per draw
 * with bilinear ones, 3 in all; the bounds leave room for other rounding
 * (an FMA, another reciprocal) while still failing a systematic difference. */
#define BN_FLIP_MAX 6
#define BN_FLIP_TOTAL_MAX 24

static const char *const FRAG =
    "#version 450 core\n"
    "// test_reflect.frag: written by tests/parity/test_parity_reflect.c; one lookup per pixel.\n"
    "#include \"common_reflect.glsl\"\n"
    "layout(binding = 0) uniform sampler2D u_in0; // x\n"
    "layout(binding = 1) uniform sampler2D u_in1; // R\n"
    "layout(binding = 2) uniform samplerCube u_dist;\n"
    "layout(binding = 3) uniform samplerCube u_rad;\n"
    "uniform vec3 u_o;\n"
    "uniform float u_far;\n"
    "uniform int u_lin_min, u_lin_max, u_secant, u_options, u_mode;\n"
    "uniform vec3 u_bmin, u_bmax;\n"
    "layout(location = 0) out vec4 o_hit;\n"
    "layout(location = 1) out vec4 o_rad;\n"
    "layout(location = 2) out vec4 o_dir;\n"
    "layout(location = 3) out vec4 o_steps;\n"
    "void main()\n"
    "{\n"
    "    ivec2 p = ivec2(gl_FragCoord.xy);\n"
    "    vec3 x = texelFetch(u_in0, p, 0).xyz, R = texelFetch(u_in1, p, 0).xyz;\n"
    "    reflect_hit h;\n"
    "    if (u_mode == 0)\n"
    "        h = reflect_impostor(u_dist, u_rad, x, R, u_o, u_far, u_lin_min, u_lin_max, u_secant, u_options);\n"
    "    else if (u_mode == 1)\n"
    "        h = reflect_box(u_rad, x, R, u_o, u_bmin, u_bmax);\n"
    "    else\n"
    "        h = reflect_hit(vec3(0.0), R, reflect_classical(u_rad, R), -1.0, REFLECT_FALLBACK, 1, 0);\n"
    "    o_hit = vec4(h.hit, h.d);\n"
    "    o_rad = vec4(h.radiance, float(h.flags));\n"
    "    o_dir = vec4(h.dir, float(h.fetches));\n"
    "    o_steps = vec4(float(h.steps), 0.0, 0.0, 0.0);\n"
    "}\n";

#include "reflect_scene.h"


/* Cases: 6 displacement classes (at o, 1e-3, 10/25/50 %, 0.05 from a wall),
 * then the special ones: x = o with random R, R along x - o (fewest steps),
 * R through o (most), and 16 non-finite or zero inputs. */
static const double class_r[NCLASS] = {0.0, 1e-3, 0.1, 0.25, 0.5, -1.0};

static void make_cases(const scene *sc, bn_vec3d o, float *x, float *R)
{
    bn_test_rng rng = {0x7a11ull + (unsigned long long)(sc->block * 2 + sc->skylight)};
    for (int c = 0; c < NCLASS; c++)
        for (int k = 0; k < NPER; k++) {
            bn_vec3d xv, Rv;
            do {
                if (class_r[c] >= 0) {
                    xv = bn_madd3d(o, rand_dir(&rng), class_r[c]);
                } else {
                    int ax = (int)(bn_test_uniform(&rng) * 6.0);
                    double v[3];
                    for (int i = 0; i < 3; i++)
                        v[i] = 1.6 * bn_test_uniform(&rng) - 0.8;
                    v[ax % 3] = ax >= 3 ? -0.95 : 0.95;
                    xv = bn_v3d(v[0], v[1], v[2]);
                }
                Rv = rand_dir(&rng);
            } while (sc->block && in_block(xv));
            float *px = x + 4 * (c * NPER + k), *pr = R + 4 * (c * NPER + k);
            px[0] = (float)xv.x, px[1] = (float)xv.y, px[2] = (float)xv.z;
            pr[0] = (float)Rv.x, pr[1] = (float)Rv.y, pr[2] = (float)Rv.z;
        }
    const float nan = NAN, inf = INFINITY;
    const float bad[16][6] = {
        {nan, 0, 0, 0, 0, 1},      {0, 0, 0, 0, nan, 1},       {inf, 0, 0, 0, 0, 1},  {0, 0, 0, 0, 0, -inf},
        {0.3f, 0, 0, 0, 0, 0},     {0.3f, 0, 0, 3e38f, 3e38f, 0}, {-inf, 0, 0, 1, 0, 0}, {0, nan, 0, 1, 0, 0},
        {0.3f, 0.1f, 0, 0, 0, 0},  {0, 0, nan, 0, 1, 0},       {0, 0, 0, nan, nan, nan}, {inf, inf, inf, 0, 1, 0},
        {0.2f, 0, 0, 0, inf, 0},   {0, 0, 0.1f, 0, 0, 0},      {nan, nan, nan, 0, 0, 1}, {0.1f, 0.2f, 0.3f, inf, 0, 0},
    };
    for (int k = 0; k < NSPECIAL; k++) {
        float *px = x + 4 * (NCLASS * NPER + k), *pr = R + 4 * (NCLASS * NPER + k);
        bn_vec3d u = rand_dir(&rng), xv = bn_madd3d(o, u, 0.05 + 0.4 * bn_test_uniform(&rng)), Rv = rand_dir(&rng);
        if (k < 16) { /* x = o exactly */
            xv = o;
        } else if (k < 32) { /* R along x - o, in float */
            px[0] = (float)xv.x, px[1] = (float)xv.y, px[2] = (float)xv.z;
            bn_vec3f l = bn_sub3f(bn_v3f(px[0], px[1], px[2]), bn_v3d_to_f(o));
            Rv = bn_v3f_to_d(bn_norm3f(l));
        } else if (k < 48) { /* R through o */
            px[0] = (float)xv.x, px[1] = (float)xv.y, px[2] = (float)xv.z;
            bn_vec3f l = bn_sub3f(bn_v3f(px[0], px[1], px[2]), bn_v3d_to_f(o));
            Rv = bn_v3f_to_d(bn_neg3f(bn_norm3f(l)));
        }
        px[0] = (float)xv.x, px[1] = (float)xv.y, px[2] = (float)xv.z;
        pr[0] = (float)Rv.x, pr[1] = (float)Rv.y, pr[2] = (float)Rv.z;
        if (k >= 48) {
            const float *b = bad[k - 48];
            px[0] = b[0], px[1] = b[1], px[2] = b[2], pr[0] = b[3], pr[1] = b[4], pr[2] = b[5];
        }
    }
}

/* ---- GL ---- */

static GLuint upload_cube(const bn_gl *gl, const bn_cube_level *L, int distance, GLenum filter)
{
    GLuint tex = 0;
    int s = L->size;
    gl->GenTextures(1, &tex);
    gl->BindTexture(GL_TEXTURE_CUBE_MAP, tex);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (int f = 0; f < 6; f++) {
        if (distance)
            gl->TexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + (GLenum)f, 0, GL_R32F, s, s, 0, GL_RED, GL_FLOAT,
                           L->distance + (size_t)f * s * s);
        else
            gl->TexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + (GLenum)f, 0, GL_RGBA32F, s, s, 0, GL_RGB, GL_FLOAT,
                           L->rgb + (size_t)f * s * s * 3);
    }
    gpu_test_cube_state(gl, 0, filter, filter);
    return tex;
}

static int make_shader_dir(char *dir, size_t cap)
{
    static const char *const links[] = {"common_reflect.glsl", "fullscreen.vert"};
    return gpu_test_shader_dir(dir, cap, "reflect_shaders", links, (int)(sizeof links / sizeof links[0]), "test_reflect.frag", FRAG);
}

typedef struct draw {
    int mode; /* 0 impostor, 1 box, 2 classical */
    int filter, options, lin_min, lin_max, secant;
} draw;

typedef struct gpu_out {
    float hit[4 * GRID_W * GRID_H], rad[4 * GRID_W * GRID_H], dir[4 * GRID_W * GRID_H], steps[4 * GRID_W * GRID_H];
} gpu_out;

static void run_draw(bn_rt_context *ctx, GLuint prog, GLuint fbo, const draw *dw, bn_vec3f o, gpu_out *out)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    gl->UseProgram(prog);
    gl->Uniform3f(gl->GetUniformLocation(prog, "u_o"), o.x, o.y, o.z);
    gl->Uniform1f(gl->GetUniformLocation(prog, "u_far"), FAR);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_lin_min"), dw->lin_min);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_lin_max"), dw->lin_max);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_secant"), dw->secant);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_options"), dw->options);
    gl->Uniform1i(gl->GetUniformLocation(prog, "u_mode"), dw->mode);
    gl->Uniform3f(gl->GetUniformLocation(prog, "u_bmin"), -1.0f, -1.0f, -1.0f);
    gl->Uniform3f(gl->GetUniformLocation(prog, "u_bmax"), 1.0f, 1.0f, 1.0f);
    gl->UseProgram(0);
    float *dst[4] = {out->hit, out->rad, out->dir, out->steps};
    gpu_test_draw_read_n(ctx, prog, fbo, GRID_W, GRID_H, 4, dst);
}

/* ---- comparing ---- */

static bn_reflect_hitf c_eval(const draw *dw, const bn_reflect_sampler *dist, const bn_reflect_sampler *rad,
                              bn_vec3f x, bn_vec3f R, bn_vec3f o)
{
    if (dw->mode == 1)
        return bn_reflect_boxf(rad, x, R, o, bn_v3f(-1, -1, -1), bn_v3f(1, 1, 1));
    if (dw->mode == 2) {
        bn_reflect_hitf h = {{0, 0, 0}, R, bn_reflect_classicalf(rad, R), -1.0f, BN_REFLECT_FALLBACK, 1, 0};
        return h;
    }
    return bn_reflect_impostorf(dist, rad, x, R, o, FAR, dw->lin_min, dw->lin_max, dw->secant, dw->options);
}

static double vdiff(bn_vec3f a, const float *b) { return bn_len3d(bn_sub3d(bn_v3f_to_d(a), bn_v3d(b[0], b[1], b[2]))); }

typedef struct cmp {
    int agree; /* trace and values within tolerance */
    double dhit, drad, dd;
} cmp;

static cmp compare(const bn_reflect_hitf *c, const gpu_out *g, int p)
{
    cmp r;
    const float *gh = g->hit + 4 * p, *gr = g->rad + 4 * p, *gd = g->dir + 4 * p, *gs = g->steps + 4 * p;
    r.dhit = vdiff(c->hit, gh);
    r.drad = vdiff(c->radiance, gr);
    r.dd = fabs((double)c->d - gh[3]);
    int trace = (float)c->flags == gr[3] && (float)c->fetches == gd[3] && (float)c->steps == gs[0];
    r.agree = trace && r.dhit <= REL * fmax(bn_len3d(bn_v3f_to_d(c->hit)), 1.0) &&
              r.drad <= REL * fmax(bn_len3d(bn_v3f_to_d(c->radiance)), 1.0) && r.dd <= REL * fmax(fabs(c->d), 1.0);
    return r;
}

/* Inputs whose GPU result GL leaves undefined: non-finite values; and, for
 * the classical lookup, which reads R itself as a direction, a zero R (C:
 * the centre of +X) and an R whose two largest components tie in magnitude
 * (a face edge: C picks x, then y, llvmpipe z, then y; shaders/README.md). */
static int defined_in(const draw *dw, const float *x, const float *R)
{
    for (int i = 0; i < 3; i++)
        if (!isfinite(x[i]) || !isfinite(R[i]))
            return 0;
    if (dw->mode != 2)
        return 1;
    float a = fabsf(R[0]), b = fabsf(R[1]), c = fabsf(R[2]), m = fmaxf(a, fmaxf(b, c));
    return m > 0 && (a == m) + (b == m) + (c == m) == 1;
}

typedef struct result {
    long compared, agree, flips, failures, nonfinite, nonfinite_agree, fetches;
    double dhit, drad, dd; /* worst over the agreeing cases */
} result;

static result check_draw(const draw *dw, const bn_reflect_sampler *dist, const bn_reflect_sampler *rad, const float *x,
                         const float *R, bn_vec3f o, const gpu_out *g, const char *label)
{
    result res = {0};
    bn_test_rng rng = {0xf11bull};
    for (int p = 0; p < NCASE; p++) {
        bn_vec3f xv = bn_v3f(x[4 * p], x[4 * p + 1], x[4 * p + 2]), Rv = bn_v3f(R[4 * p], R[4 * p + 1], R[4 * p + 2]);
        bn_reflect_hitf c = c_eval(dw, dist, rad, xv, Rv, o);
        cmp m = compare(&c, g, p);
        if (!defined_in(dw, x + 4 * p, R + 4 * p)) {
            res.nonfinite++;
            res.nonfinite_agree += m.agree;
            continue;
        }
        res.compared++;
        res.fetches += c.fetches;
        if (m.agree) {
            res.agree++;
            res.dhit = fmax(res.dhit, m.dhit), res.drad = fmax(res.drad, m.drad), res.dd = fmax(res.dd, m.dd);
            continue;
        }
        /* a flip: the C twin on inputs within a few ulp gives what the GPU gave */
        int explained = 0;
        for (int k = 0; k < 32 && !explained; k++) {
            double eps = k < 16 ? 1e-6 : 4e-6;
            bn_vec3f xp = xv, Rp = Rv;
            float *px = &xp.x, *pr = &Rp.x;
            for (int i = 0; i < 3; i++) {
                px[i] += (float)(eps * (2.0 * bn_test_uniform(&rng) - 1.0) * fmax(fabs(px[i]), 1e-3));
                pr[i] += (float)(eps * (2.0 * bn_test_uniform(&rng) - 1.0));
            }
            bn_reflect_hitf cp = c_eval(dw, dist, rad, xp, Rp, o);
            explained = compare(&cp, g, p).agree;
        }
        if (explained) {
            res.flips++;
            continue;
        }
        if (res.failures++ < 6)
            fprintf(stderr,
                    "  %s: case %d x (%.9g, %.9g, %.9g) R (%.9g, %.9g, %.9g): C flags %d fetches %d steps %d hit "
                    "(%.7g, %.7g, %.7g) d %.7g; GPU flags %g fetches %g steps %g hit (%.7g, %.7g, %.7g) d %.7g\n",
                    label, p, xv.x, xv.y, xv.z, Rv.x, Rv.y, Rv.z, c.flags, c.fetches, c.steps, c.hit.x, c.hit.y,
                    c.hit.z, c.d, g->rad[4 * p + 3], g->dir[4 * p + 3], g->steps[4 * p], g->hit[4 * p],
                    g->hit[4 * p + 1], g->hit[4 * p + 2], g->hit[4 * p + 3]);
    }
    return res;
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    char dir[1024];
    if (!make_shader_dir(dir, sizeof dir)) {
        fprintf(stderr, "test_parity_reflect_gpu: cannot write the shader directory %s\n", dir);
        return 1;
    }
    bn_rt_context *ctx = gpu_test_context_in(BN_RT_BACKEND_OSMESA, "test_parity_reflect_gpu", dir);
    const bn_gl *gl = bn_rt_gl(ctx);
    gl->Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);

    const char *defs[] = {"BN_REFLECT_T0=" STR(BN_REFLECT_T0), "BN_REFLECT_MAX_LIN=" STR(BN_REFLECT_MAX_LIN),
                          "BN_REFLECT_MAX_SECANT=" STR(BN_REFLECT_MAX_SECANT),
                          "BN_REFLECT_ORIGIN_EPS=" STR(BN_REFLECT_ORIGIN_EPS),
                          "BN_REFLECT_SECANT_EPS=" STR(BN_REFLECT_SECANT_EPS)};
    GLuint prog = gpu_test_program(ctx, "test_reflect.frag", defs, 5);
    GLuint targets[4] = {0};
    GLuint fbo = gpu_test_target(gl, GRID_W, GRID_H, 4, targets);

    static const draw draws[] = {
        {2, 1, 0, 0, 0, 0},   {1, 1, 0, 0, 0, 0},
        {0, 0, 0, 10, 30, 1}, {0, 0, 0, 10, 30, 2}, {0, 0, 0, 10, 30, 0}, {0, 0, 0, 5, 15, 4}, {0, 0, 0, 20, 60, 8},
        {0, 0, BN_REFLECT_OPT_2007, 10, 30, 1},     {0, 0, BN_REFLECT_OPT_2007, 20, 60, 4},
        {0, 1, 0, 10, 30, 1}, {0, 1, 0, 10, 30, 2}, {0, 1, 0, 10, 30, 0}, {0, 1, 0, 5, 15, 4}, {0, 1, 0, 20, 60, 8},
        {0, 1, BN_REFLECT_OPT_2007, 10, 30, 1},     {0, 1, BN_REFLECT_OPT_2007, 20, 60, 4},
    };
    enum { NDRAW = sizeof draws / sizeof draws[0] };
    scene scenes[2] = {{0, 0}, {1, 1}};
    const char *scene_name[2] = {"room", "block+sky"};
    bn_vec3d o = PROBE;
    bn_vec3f of = bn_v3d_to_f(o);
    size_t npix = (size_t)GRID_W * GRID_H;
    float *x = calloc(npix * 4, sizeof(float)), *R = calloc(npix * 4, sizeof(float));
    gpu_out *g = malloc(sizeof *g);
    long total_flips = 0, total_cases = 0;
    for (int si = 0; si < 2 && prog; si++) {
        bn_cube_chain chain = {0};
        build_level(&chain, &scenes[si], o, FACE);
        make_cases(&scenes[si], o, x, R);
        GLuint in[2] = {gpu_test_texture_rgba32f(gl, GRID_W, GRID_H, x),
                        gpu_test_texture_rgba32f(gl, GRID_W, GRID_H, R)};
        GLuint dnear = upload_cube(gl, &chain.level[0], 1, GL_NEAREST);
        GLuint dlin = upload_cube(gl, &chain.level[0], 1, GL_LINEAR);
        GLuint rlin = upload_cube(gl, &chain.level[0], 0, GL_LINEAR);
        gl->BindTextureUnit(0, in[0]);
        gl->BindTextureUnit(1, in[1]);
        gl->BindTextureUnit(3, rlin);
        bn_reflect_sampler rad = {&chain.level[0], BN_REFLECT_BILINEAR};
        for (int k = 0; k < NDRAW; k++) {
            const draw *dw = &draws[k];
            bn_reflect_sampler dist = {&chain.level[0], (bn_reflect_filter)dw->filter};
            gl->BindTextureUnit(2, dw->filter ? dlin : dnear);
            run_draw(ctx, prog, fbo, dw, of, g);
            char label[96];
            if (dw->mode == 0)
                snprintf(label, sizeof label, "%s impostor %s %s lin %d-%d sec %d", scene_name[si],
                         dw->filter ? "bilin" : "near ", dw->options ? "2007" : "end ", dw->lin_min, dw->lin_max,
                         dw->secant);
            else
                snprintf(label, sizeof label, "%s %s", scene_name[si], dw->mode == 1 ? "box projection" : "classical");
            result r = check_draw(dw, &dist, &rad, x, R, of, g, label);
            printf("%-42s %4ld cases: agree %4ld, flips %2ld, fail %ld; worst |d hit| %.2g |d rgb| %.2g |d d| %.2g; "
                   "fetches %.1f; undefined inputs %ld (%ld as C)\n",
                   label, r.compared, r.agree, r.flips, r.failures, r.dhit, r.drad, r.dd,
                   (double)r.fetches / (double)r.compared, r.nonfinite, r.nonfinite_agree);
            CHECK_MSG(r.failures == 0, "%s: %ld cases differ beyond rounding", label, r.failures);
            CHECK_MSG(r.flips <= BN_FLIP_MAX, "%s: %ld flips > %d", label, r.flips, BN_FLIP_MAX);
            CHECK(r.compared >= NCASE - 16);
            total_flips += r.flips, total_cases += r.compared;
            bn_error ge = {0};
            CHECK_MSG(rt_gl_check(gl, label, &ge) == BN_OK, "%s", ge.msg);
        }
        GLuint texs[5] = {in[0], in[1], dnear, dlin, rlin};
        gl->DeleteTextures(5, texs);
        bn_cube_chain_free(&chain);
    }
    printf("test_parity_reflect_gpu: %ld flips in %ld comparisons\n", total_flips, total_cases);
    CHECK_MSG(total_flips <= BN_FLIP_TOTAL_MAX, "%ld flips in all > %d", total_flips, BN_FLIP_TOTAL_MAX);
    free(x);
    free(R);
    free(g);
    gl->DeleteFramebuffers(1, &fbo);
    gl->DeleteTextures(4, targets);
    if (prog)
        gl->DeleteProgram(prog);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_parity_reflect_gpu");
}
