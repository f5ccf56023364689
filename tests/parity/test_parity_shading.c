/* test_parity_shading.c: CPU <-> GPU parity of shaders/common_shading.glsl and
 * core/include/bn/bn_shading.h (docs/conventions.md §1), under OSMesa. For each
 * function, shaders/test_parity_shading.frag evaluates the GLSL twin on a grid
 * of input tuples (one per pixel, texelFetch from RGBA32F textures, so both
 * sides see the same float bits) into an RGBA32F target, and the C twin
 * evaluates the same tuples. Agreement:
 *
 *   |gpu - c| <= max(1e-4 |c|, floor)
 *
 * where 1e-4 is the project's default relative tolerance and `floor` a
 * per-point bound of the rounding that the formula's own cancellation
 * carries, stated with each case:
 *   - range attenuation: 1 - (d/range)^4 cancels near d = range: a few ulp(1)
 *     of w, divided by d^2;
 *   - spot attenuation: a = cos_angle scale + offset cancels (scale up to
 *     1 / 0.001): 4 ulp of the O(scale) terms, times 2a for the square;
 *   - brdf: none beyond 1e-7 absolute for results near 0: D comes from n.h and
 *     sin2 = |n x h|^2 (ggx_d_cs), a sum of two terms >= 0, so the
 *     cancellation of the scalar form's (n.h)^2 (alpha^2 - 1) + 1 near n.h = 1
 *     (ggx_d's *cond* corner, shaders/README.md) is gone; the tuples include
 *     half-vector angles of 0 to 10 alpha around the peak;
 *   - env: products of O(1) terms: 4 ulp of the result's terms;
 *   - the lods: log2 of the GPU (llvmpipe: 1e-7 relative) and a division:
 *     2e-6 absolute.
 * Inputs are finite (NaN and infinities are outside these functions'
 * contract; the C side's comparisons define them, GLSL does not).
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_shading.h"
#include "gpu_test.h"

enum { NIN = 16, NTEX = NIN / 4, W = 64 };
#define ULP1 1.1920929e-7 /* 2^-23 */
#define REL 1e-4

typedef struct tuple {
    float in[NIN];
} tuple;

typedef struct gridv {
    tuple *t;
    int n, cap;
} gridv;

static void push(gridv *g, const float *in, int k)
{
    if (g->n == g->cap) {
        g->cap = g->cap ? 2 * g->cap : 1024;
        g->t = realloc(g->t, (size_t)g->cap * sizeof *g->t);
    }
    memset(&g->t[g->n], 0, sizeof g->t[g->n]);
    memcpy(g->t[g->n].in, in, (size_t)k * sizeof(float));
    g->n++;
}

/* Cosines and unit values: uniform, and the edges. */
static int unit_axis(float *v)
{
    static const float sp[] = {0.0f, 1e-6f, 1e-3f, 0.01f, 0.1f, 0.5f, 0.9f, 0.99f, 0.999f, 0.9999f, 1.0f};
    int n = 0;
    for (size_t i = 0; i < sizeof sp / sizeof sp[0]; i++)
        v[n++] = sp[i];
    for (int i = 1; i < 16; i++)
        v[n++] = (float)i / 16.0f;
    return n;
}

typedef void (*c_fn)(const float *in, float *out);
typedef double (*tol_fn)(const float *in, const float *c, int k);

typedef struct pcase {
    const char *name, *define;
    int outs;
    void (*gen)(gridv *g);
    c_fn c;
    tol_fn floor;
    const char *why;
    int (*cond)(const float *in); /* the ill-conditioned corner (reported apart), or NULL */
} pcase;

/* ---- shading_range_attenuation(d, range) ---- */
static void gen_range(gridv *g)
{
    static const float d[] = {0.0f, 1e-6f, 1e-4f, 1e-3f, 0.01f, 0.1f, 0.5f, 0.99f, 1.0f, 1.01f, 2.0f, 5.0f,
                              9.99f, 10.0f, 10.01f, 50.0f, 99.9f, 100.0f, 101.0f, 1e3f, 1e6f};
    static const float range[] = {0.0f, -1.0f, 0.5f, 1.0f, 10.0f, 100.0f, 1e4f};
    for (size_t i = 0; i < sizeof d / sizeof d[0]; i++)
        for (size_t j = 0; j < sizeof range / sizeof range[0]; j++) {
            float in[2] = {d[i], range[j]};
            push(g, in, 2);
        }
}
static void c_range(const float *in, float *out) { out[0] = bn_shading_range_attenuationf(in[0], in[1]); }
static double floor_range(const float *in, const float *c, int k)
{
    (void)c;
    (void)k;
    double d2 = fmax((double)in[0] * in[0], 1e-8);
    return 8.0 * ULP1 / d2; /* w = 1 - x^4 to a few ulp(1), over d^2 */
}

/* ---- shading_spot_attenuation(cos_angle, cos_outer, cos_inner) ---- */
static void gen_spot(gridv *g)
{
    static const float cone[][2] = {{0.5f, 0.3f}, {0.785398f, 0.0f}, {1.0f, 0.999f}, {0.4f, 0.4f},
                                    {0.1f, 0.2f}, {1.5707963f, 0.7853982f}, {0.01f, 0.0f}};
    for (size_t k = 0; k < sizeof cone / sizeof cone[0]; k++)
        for (int i = 0; i <= 64; i++) {
            float in[3] = {-1.0f + 2.0f * (float)i / 64.0f, cosf(cone[k][0]), cosf(cone[k][1])};
            push(g, in, 3);
            /* and points near the cone's edges */
            float e[3] = {in[1] + (float)(i - 32) * 1e-4f, in[1], in[2]};
            push(g, e, 3);
        }
}
static void c_spot(const float *in, float *out) { out[0] = bn_shading_spot_attenuationf(in[0], in[1], in[2]); }
static double floor_spot(const float *in, const float *c, int k)
{
    (void)k;
    double den = fmax((double)in[2] - in[1], BN_SHADING_MIN_CONE), scale = 1.0 / den;
    double a = sqrt(fmax(c[0], 0.0f));
    return 2.0 * a * 4.0 * ULP1 * scale * (fabs(in[0]) + fabs(in[1]) + 1.0) + 1e-7;
}

/* ---- shading_brdf(base, metallic, f_metal, alpha, nov, nol, noh, sin2_nh, voh) ---- */
/* (cos, sin^2) of a half-vector angle: k < nu from the cosine axis (sin^2
 * from it in double), then angles of 0 to 10 alpha (the lobe's peak). */
static void brdf_nh(const float *u, int nu, int k, float alpha, float *noh, float *sin2)
{
    static const double peak[] = {0.0, 0.1, 0.3, 0.577, 1.0, 2.0, 4.0, 10.0};
    double c, s2;
    if (k < nu) {
        c = u[k];
        s2 = 1.0 - c * c;
    } else {
        double th = peak[(k - nu) % 8] * alpha;
        c = cos(th);
        s2 = sin(th) * sin(th);
    }
    *noh = (float)c;
    *sin2 = (float)s2;
}
static void gen_brdf(gridv *g)
{
    static const float base[][3] = {{0.8f, 0.1f, 0.05f}, {1.0f, 1.0f, 1.0f}, {0.0f, 0.0f, 0.0f}};
    static const float fm[][3] = {{0.98f, 0.97f, 0.96f}, {1.0376f, 0.73f, 0.36f}, {0.04f, 0.04f, 0.04f}};
    static const float metal[] = {0.0f, 0.5f, 1.0f};
    static const float alpha[] = {0.002f, 0.01f, 0.1f, 0.5f, 1.0f};
    float u[64];
    int nu = unit_axis(u);
    for (size_t b = 0; b < 3; b++)
        for (size_t m = 0; m < 3; m++)
            for (size_t a = 0; a < sizeof alpha / sizeof alpha[0]; a++)
                for (int i = 0; i < nu + 8; i++)
                    for (int j = 0; j < 4; j++) {
                        int ii = i % nu;
                        float noh, sin2;
                        brdf_nh(u, nu, i, alpha[a], &noh, &sin2);
                        float in[13] = {base[b][0], base[b][1], base[b][2], metal[m],
                                        fm[(b + m) % 3][0], fm[(b + m) % 3][1], fm[(b + m) % 3][2], alpha[a],
                                        u[(ii + 3 * j) % nu], u[(ii * 7 + j) % nu], noh, sin2,
                                        u[(nu - 1 - ii + j) % nu]};
                        push(g, in, 13);
                    }
}
static void c_brdf(const float *in, float *out)
{
    bn_vec3f r = bn_shading_brdff(bn_v3f(in[0], in[1], in[2]), in[3], bn_v3f(in[4], in[5], in[6]), in[7], in[8],
                                  in[9], in[10], in[11], in[12]);
    out[0] = r.x;
    out[1] = r.y;
    out[2] = r.z;
}
static double floor_brdf(const float *in, const float *c, int k)
{
    (void)in;
    (void)c;
    (void)k;
    return 1e-7;
}

/* ---- shading_env(metallic, f_metal, nov, radiance) ---- */
static void gen_env(gridv *g)
{
    static const float metal[] = {0.0f, 0.25f, 1.0f};
    static const float L[][3] = {{1.0f, 0.5f, 0.25f}, {1e3f, 0.0f, 17.0f}, {0.0f, 0.0f, 0.0f}};
    float u[64];
    int nu = unit_axis(u);
    for (size_t m = 0; m < 3; m++)
        for (size_t l = 0; l < 3; l++)
            for (int i = 0; i < nu; i++) {
                float in[8] = {metal[m], 0.98f, 0.73f, 1.0376f, u[i], L[l][0], L[l][1], L[l][2]};
                push(g, in, 8);
            }
}
static void c_env(const float *in, float *out)
{
    bn_vec3f r = bn_shading_envf(in[0], bn_v3f(in[1], in[2], in[3]), in[4], bn_v3f(in[5], in[6], in[7]));
    out[0] = r.x;
    out[1] = r.y;
    out[2] = r.z;
}
static double floor_env(const float *in, const float *c, int k)
{
    (void)c;
    return 4.0 * ULP1 * fabs(in[5 + k]) * 2.0 + 1e-9;
}

/* ---- shading_probe_lod(alpha, size, levels) ---- */
static void gen_probe_lod(gridv *g)
{
    static const int sl[][2] = {{1, 1}, {8, 4}, {64, 7}, {512, 10}, {0, 0}, {64, 1}, {8192, 14}};
    float u[64];
    int nu = unit_axis(u);
    for (size_t k = 0; k < sizeof sl / sizeof sl[0]; k++)
        for (int i = 0; i < nu; i++) {
            float in[3] = {u[i], (float)sl[k][0], (float)sl[k][1]};
            push(g, in, 3);
        }
}
static void c_probe_lod(const float *in, float *out)
{
    out[0] = bn_shading_probe_lodf(in[0], (int)in[1], (int)in[2]);
}
static double floor_lod(const float *in, const float *c, int k)
{
    (void)in;
    (void)c;
    (void)k;
    return 2e-6;
}

/* ---- shading_specular_lod(roughness[], count, r) ---- */
static const float spec_tables[4][14] = {
    {0.0f, 0.25f, 0.5f, 1.0f},
    {0.1f, 0.9f},
    {0.0f},
    {0.0f, 0.05f, 0.1f, 0.15f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 0.7f, 0.8f, 0.9f, 0.95f, 1.0f},
};
static const int spec_counts[4] = {4, 2, 1, 14};
static int spec_table;
static void gen_spec_lod(gridv *g)
{
    for (int i = -8; i <= 72; i++) {
        float in[1] = {(float)i / 64.0f};
        push(g, in, 1);
    }
    float ex[1];
    for (int k = 0; k < spec_counts[spec_table]; k++) { /* the nodes themselves */
        ex[0] = spec_tables[spec_table][k];
        push(g, ex, 1);
    }
}
static void c_spec_lod(const float *in, float *out)
{
    out[0] = bn_shading_specular_lodf(spec_tables[spec_table], spec_counts[spec_table], in[0]);
}

static const pcase cases[] = {
    {"shading_range_attenuation", "BN_PARITY_SHADING_RANGE_ATTENUATION", 1, gen_range, c_range, floor_range,
     "8 ulp(1) / d^2 (1 - (d/range)^4 cancels at d = range)", NULL},
    {"shading_spot_attenuation", "BN_PARITY_SHADING_SPOT_ATTENUATION", 1, gen_spot, c_spot, floor_spot,
     "2a x 4 ulp x scale (cos scale + offset cancels)", NULL},
    {"shading_brdf", "BN_PARITY_SHADING_BRDF", 3, gen_brdf, c_brdf, floor_brdf,
     "1e-7 absolute near 0 (D from n.h and |n x h|^2: no cancellation)", NULL},
    {"shading_env", "BN_PARITY_SHADING_ENV", 3, gen_env, c_env, floor_env, "8 ulp of the radiance", NULL},
    {"shading_probe_lod", "BN_PARITY_SHADING_PROBE_LOD", 1, gen_probe_lod, c_probe_lod, floor_lod,
     "2e-6 (log2 on the GPU)", NULL},
    {"shading_specular_lod", "BN_PARITY_SHADING_SPECULAR_LOD", 1, gen_spec_lod, c_spec_lod, floor_lod,
     "2e-6 (a division)", NULL},
};
enum { NCASES = sizeof cases / sizeof cases[0] };

static int run(bn_rt_context *ctx, const pcase *pc, const char *label)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    gridv g = {0};
    pc->gen(&g);
    int h = (g.n + W - 1) / W;
    float *in[NTEX];
    for (int t = 0; t < NTEX; t++)
        in[t] = calloc((size_t)W * (size_t)h * 4, sizeof(float));
    for (int i = 0; i < g.n; i++)
        for (int k = 0; k < NIN; k++)
            in[k / 4][(size_t)i * 4 + (size_t)(k % 4)] = g.t[i].in[k];
    GLuint tex[NTEX], target = 0, rough = 0;
    for (int t = 0; t < NTEX; t++) { /* units 0, 1, 2 and 4 (3 is u_roughness) */
        tex[t] = gpu_test_texture_rgba32f(gl, W, h, in[t]);
        gl->BindTextureUnit((GLuint)(t < 3 ? t : t + 1), tex[t]);
    }
    if (pc->c == c_spec_lod) {
        gl->CreateTextures(GL_TEXTURE_1D, 1, &rough);
        gl->TextureStorage1D(rough, 1, GL_R32F, spec_counts[spec_table]);
        gl->TextureSubImage1D(rough, 0, 0, spec_counts[spec_table], GL_RED, GL_FLOAT, spec_tables[spec_table]);
        gl->BindTextureUnit(3, rough);
    }
    GLuint fbo = gpu_test_target(gl, W, h, 1, &target);
    const char *def = pc->define;
    GLuint prog = gpu_test_program(ctx, "test_parity_shading.frag", &def, 1);
    float *out = calloc((size_t)W * (size_t)h * 4, sizeof(float));
    int fails = 0, nc = 0;
    double worst_abs = 0.0, worst_rel = 0.0, cond_abs = 0.0, cond_rel = 0.0;
    if (prog) {
        gl->UseProgram(prog);
        GLint loc = gl->GetUniformLocation(prog, "u_roughness_count");
        if (loc >= 0)
            gl->Uniform1i(loc, spec_counts[spec_table]);
        gl->UseProgram(0);
        if (gpu_test_draw_read(ctx, prog, fbo, W, h, 0, out))
            for (int i = 0; i < g.n; i++) {
                float c[4] = {0};
                pc->c(g.t[i].in, c);
                int cond = pc->cond && pc->cond(g.t[i].in);
                nc += cond;
                for (int k = 0; k < pc->outs; k++) {
                    double gv = out[(size_t)i * 4 + (size_t)k], e = fabs(gv - c[k]);
                    double tol = fmax(REL * fabs(c[k]), pc->floor(g.t[i].in, c, k));
                    double *wa = cond ? &cond_abs : &worst_abs, *wr = cond ? &cond_rel : &worst_rel;
                    *wa = fmax(*wa, e);
                    if (fabs(c[k]) > 1e-30)
                        *wr = fmax(*wr, e / fabs(c[k]));
                    if (!(e <= tol) && fails++ < 5)
                        printf("  %s: tuple %d (%g, %g, %g, %g, ...) out %d: gpu %.9g c %.9g (|d| %.3g > %.3g)\n",
                               pc->name, i, g.t[i].in[0], g.t[i].in[1], g.t[i].in[2], g.t[i].in[3], k, gv,
                               (double)c[k], e, tol);
                }
            }
    }
    printf("%s%s: %d tuples, worst abs %.3g, rel %.3g; conditioned %d: abs %.3g, rel %.3g; %d over tolerance "
           "(floor: %s)\n", pc->name, label, g.n, worst_abs, worst_rel, nc, cond_abs, cond_rel, fails, pc->why);
    CHECK_MSG(fails == 0, "%s%s: %d values over tolerance", pc->name, label, fails);
    gl->DeleteProgram(prog);
    gl->DeleteFramebuffers(1, &fbo);
    gl->DeleteTextures(1, &target);
    gl->DeleteTextures(NTEX, tex);
    gl->DeleteTextures(1, &rough);
    for (int t = 0; t < NTEX; t++)
        free(in[t]);
    free(out);
    free(g.t);
    return fails;
}

/* C-only checks of the documented values (the GPU side is held to C above). */
static void check_values(void)
{
    /* KHR_lights_punctual: 1/d^2 without range, 0 at and beyond the range */
    CHECK(fabsf(bn_shading_range_attenuationf(2.0f, 0.0f) - 0.25f) < 1e-7f);
    CHECK(bn_shading_range_attenuationf(10.0f, 10.0f) == 0.0f);
    CHECK(bn_shading_range_attenuationf(20.0f, 10.0f) == 0.0f);
    CHECK(fabsf(bn_shading_range_attenuationf(5.0f, 10.0f) - (1.0f - 0.0625f) / 25.0f) < 1e-7f);
    CHECK(bn_shading_range_attenuationf(0.0f, 0.0f) == 1.0f / BN_SHADING_MIN_D2);
    /* spot: 1 inside the inner cone, 0 outside the outer, smooth between */
    CHECK(bn_shading_spot_attenuationf(1.0f, cosf(0.5f), cosf(0.3f)) == 1.0f);
    CHECK(bn_shading_spot_attenuationf(cosf(0.6f), cosf(0.5f), cosf(0.3f)) == 0.0f);
    float mid = bn_shading_spot_attenuationf(cosf(0.4f), cosf(0.5f), cosf(0.3f));
    CHECK(mid > 0.0f && mid < 1.0f);
    /* brdf: metallic 0 with F_d at v.h = 1 is 0.96 base / pi + 0.04 D V */
    float a = 0.5f, dv = bn_ggx_df(1.0f, a) * bn_ggx_vf(1.0f, 1.0f, a);
    bn_vec3f f = bn_shading_brdff(bn_v3f(0.5f, 0.5f, 0.5f), 0.0f, bn_v3f(1.0f, 1.0f, 1.0f), a, 1.0f, 1.0f, 1.0f, 0.0f, 1.0f);
    CHECK(fabsf(f.x - (0.96f * 0.5f / BN_PIf + 0.04f * dv)) < 1e-6f);
    /* metallic 1: f_metal D V, the base colour unused */
    f = bn_shading_brdff(bn_v3f(0.5f, 0.5f, 0.5f), 1.0f, bn_v3f(0.9f, 0.8f, 0.7f), a, 1.0f, 1.0f, 1.0f, 0.0f, 1.0f);
    CHECK(fabsf(f.y - 0.8f * dv) < 1e-6f);
    /* env: a metal's F times L */
    bn_vec3f e = bn_shading_envf(1.0f, bn_v3f(0.9f, 0.8f, 0.7f), 0.3f, bn_v3f(2.0f, 2.0f, 2.0f));
    CHECK(fabsf(e.z - 1.4f) < 1e-6f);
    /* probe lod: a mirror reads level 0; alpha 1 on 64^2 faces the last level */
    CHECK(bn_shading_probe_lodf(0.0025f, 64, 7) == 0.0f);
    CHECK(bn_shading_probe_lodf(1.0f, 64, 7) == 6.0f);
    CHECK(fabsf(bn_shading_probe_lodf(0.1f, 64, 7) - 0.5f * log2f(6.0f * 0.01f * 4096.0f)) < 1e-6f);
    /* specular lod: interpolated between the stored roughness values */
    static const float r4[4] = {0.0f, 0.25f, 0.5f, 1.0f};
    CHECK(bn_shading_specular_lodf(r4, 4, 0.375f) == 1.5f);
    CHECK(bn_shading_specular_lodf(r4, 4, 2.0f) == 3.0f);
    CHECK(bn_shading_specular_lodf(r4, 4, -1.0f) == 0.0f);
}

int main(void)
{
    check_values();
    bn_rt_context *ctx = gpu_test_context(BN_RT_BACKEND_OSMESA, "test_parity_shading");
    for (int i = 0; i < NCASES; i++) {
        if (cases[i].c == c_spec_lod) {
            for (spec_table = 0; spec_table < 4; spec_table++) {
                char label[32];
                snprintf(label, sizeof label, " (%d levels)", spec_counts[spec_table]);
                run(ctx, &cases[i], label);
            }
        } else {
            run(ctx, &cases[i], "");
        }
    }
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_parity_shading");
}
