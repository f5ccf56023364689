/* unit_glossy.c: accuracy and guards of bn_glossy (Thesis III).
 *
 * The environment is the room of reflect_scene.h ([-1, 1]^3, half size 1,
 * the probe at PROBE), whose walls emit the known radiance (y + 1) / 2 at
 * point y (glossy_scene.h). The probe's radiance chain is built from it
 * exactly as the spec says (level 0 of 128^2 texels: exact distance and the
 * radiance seen along each texel centre; coarser levels by the box rule), and
 * its GGX-prefiltered chain (32^2, the baker's five levels of roughness 0,
 * 0.134, 0.293, 0.5, 1) by direct summation of the spec's integral over the
 * 128^2 level in double (a reference prefilter: the test measures the split
 * sum, not the baker's sampling).
 *
 * The reference is the glossy integral at x itself, in double: the rays from
 * x on a dense grid (theta = pi s^2 around the reflection direction R, 256 x
 * 128 midpoints in (s, phi): dense where the lobe is), each traced exactly to
 * the wall it hits, with the same GGX D, Smith V and Fresnel (the material's
 * model in double). Halving the grid changes it by < 1e-4 relative (checked
 * below).
 *
 * The material is gold as an exact conductor per channel (n, k at 630, 532,
 * 465 nm of docs/methods.md §1.5): a Fresnel that no Schlick F0 reproduces.
 *
 * Cases: x at 0, 10, 25, 50 % of the half size from o in random directions,
 * and x at 0.2 and 0.05 from a random wall with the normal facing that wall
 * (n.N >= 0.3: a body next to the wall, where the disc form matters); random
 * normals; views with n.v >= 0.1; roughness 0.2, 0.4, 0.7, 1.0. The error of
 * a case is sum_c |est_c - ref_c| / sum_c ref_c; a table cell is the mean (and
 * the max) over NCASE cases.
 *
 * Methods: clusters on each level (2^2 ... 16^2 faces) with each localization
 * (unlocalized, the booklet's far field, the disc facing o, AUTO), the level
 * rule's choice; prefiltered with R (unlocalized) and with the direction of
 * the distance-impostor hit (localized, bn_reflect_impostorf on the 128^2
 * level, bilinear, 10-30 linear steps, 2 secant steps), times the material's
 * E_F table, and the localized one times Karis' F0 scale + bias (baseline).
 *
 * Bounds: regression bounds of about 1.5x what was measured (tables below,
 * each with its comment), and the comparisons the design rests on (disc vs
 * far field near the walls, localized vs unlocalized, E_F vs Karis, the level
 * rule vs the best level), which fail if they stop holding.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_brdf.h"
#include "bn/bn_cubemap.h"
#include "bn/bn_exr.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_fresnel_fit.h"
#include "bn/bn_glossy.h"
#include "bn/bn_shading.h"
#include "bn/bn_reflect.h"
#include "bn_test.h"
#include "glossy_scene.h"

#define FAR REFLECT_FAR
enum { N0 = 128, SPEC_SIZE = 32, SPEC_LEVELS = 5, NCASE = 32, NCLASS = 6, NROUGH = 4, NLEVEL = 4, NMODE = 4 };
enum { REF_NS = 256, REF_NP = 128 };

static const float SPEC_ROUGH[SPEC_LEVELS] = {0.0f, 0.13397460f, 0.29289322f, 0.5f, 1.0f}; /* 1 - sqrt(1 - i/4) */
static const double ROUGH[NROUGH] = {0.2, 0.4, 0.7, 1.0};
static const char *const CLASS_NAME[NCLASS] = {"0 %", "10 %", "25 %", "50 %", "wall .2", "wall .05"};
static const double CLASS_D[NCLASS] = {0.0, 0.1, 0.25, 0.5, 0.2, 0.05};
static const int MODES[NMODE] = {BN_GLOSSY_UNLOCALIZED, BN_GLOSSY_FAR_FIELD, BN_GLOSSY_DISC, BN_GLOSSY_AUTO};

/* ---- materials ---- */

static bn_fresnel_model model_gold(void)
{
    static const double n[3] = {0.184, 0.457, 1.372}, k[3] = {3.066, 2.408, 1.825};
    bn_fresnel_model m;
    memset(&m, 0, sizeof m);
    m.kind = BN_FRESNEL_CONDUCTOR;
    for (int c = 0; c < 3; c++) {
        m.n[c] = n[c];
        m.k[c] = k[c];
        m.f0[c] = bn_fresnel_f0_d(n[c], k[c]);
    }
    return m;
}

static bn_fresnel_model model_schlick(double r, double g, double b)
{
    bn_fresnel_model m;
    memset(&m, 0, sizeof m);
    m.kind = BN_FRESNEL_SCHLICK;
    m.f0[0] = r, m.f0[1] = g, m.f0[2] = b;
    return m;
}

/* The other fitted kinds, with parameters of the size the fits give. */
static bn_fresnel_model model_kind(bn_fresnel_kind kind)
{
    bn_fresnel_model g = model_gold(), m;
    memset(&m, 0, sizeof m);
    m.kind = kind;
    for (int c = 0; c < 3; c++) {
        m.f0[c] = g.f0[c];
        m.n[c] = g.n[c];
        m.k[c] = g.k[c];
    }
    static const double la[3] = {0.25, 0.15, -0.05}, lal[3] = {6.0, 5.0, 1.2}, tint[3] = {0.94, 0.96, 0.91};
    static const double rt[3] = {12.0, 8.0, 4.0}, ra[3] = {0.05, 0.03, 0.0};
    for (int c = 0; c < 3; c++) {
        if (kind == BN_FRESNEL_LAZANYI)
            m.a[c] = la[c], m.alpha[c] = lal[c];
        if (kind == BN_FRESNEL_F82_TINT)
            m.tint[c] = tint[c];
        if (kind == BN_FRESNEL_RATIONAL)
            m.t[c] = rt[c], m.a[c] = ra[c];
    }
    if (kind == BN_FRESNEL_LUT) {
        m.lut_size = BN_FRESNEL_LUT_SIZE;
        for (int c = 0; c < 3; c++)
            for (int i = 0; i < m.lut_size; i++) {
                double s = (double)i / (m.lut_size - 1);
                m.lut[c][i] = bn_fresnel_conductor_d(g.n[c], g.k[c], s * s);
            }
    }
    return m;
}

/* ---- the reference ---- */

/* The glossy integral at x, in double (see the head of the file). furnace: L = 1
 * everywhere (then it is E_F of the material at n.v). */
static void reference(const scene *sc, const bn_fresnel_model *m, bn_vec3d x, bn_vec3d n, bn_vec3d v, double rough,
                      int ns, int np, int furnace, double out[3])
{
    double a = bn_ggx_alpha(rough), nov = bn_clampd(bn_dot3d(n, v), BN_GLOSSY_MIN_NOV, 1.0);
    bn_vec3d R = bn_sub3d(bn_scale3d(n, 2.0 * bn_dot3d(n, v)), v), t, b;
    bn_basis3d(R, &t, &b);
    double acc[3] = {0, 0, 0};
    for (int is = 0; is < ns; is++) {
        double s = (is + 0.5) / ns, th = BN_PI * s * s;
        double st = sin(th), ct = cos(th), jac = st * 2.0 * BN_PI * s / ns * (2.0 * BN_PI / np);
        for (int ip = 0; ip < np; ip++) {
            double ph = 2.0 * BN_PI * (ip + 0.5) / np;
            bn_vec3d l = bn_add3d(bn_add3d(bn_scale3d(t, st * cos(ph)), bn_scale3d(b, st * sin(ph))), bn_scale3d(R, ct));
            double nol = bn_dot3d(n, l);
            if (!(nol > 0.0))
                continue;
            bn_vec3d h = bn_norm3d(bn_add3d(v, l));
            double w = bn_ggx_d(bn_dot3d(n, h), a) * bn_ggx_v(nov, nol, a) * nol * jac, voh = bn_dot3d(v, h);
            bn_vec3d L = furnace ? bn_v3d(1, 1, 1) : room_radiance(bn_madd3d(x, l, exact_dist(sc, x, l)));
            acc[0] += L.x * w * bn_fresnel_model_eval_d(m, 0, voh);
            acc[1] += L.y * w * bn_fresnel_model_eval_d(m, 1, voh);
            acc[2] += L.z * w * bn_fresnel_model_eval_d(m, 2, voh);
        }
    }
    memcpy(out, acc, sizeof acc);
}

static double rel_err(bn_vec3f e, const double *r)
{
    return (fabs(e.x - r[0]) + fabs(e.y - r[1]) + fabs(e.z - r[2])) / (r[0] + r[1] + r[2]);
}
static double rel_err_d(const double *e, const double *r)
{
    return (fabs(e[0] - r[0]) + fabs(e[1] - r[1]) + fabs(e[2] - r[2])) / (r[0] + r[1] + r[2]);
}

/* ---- the prefiltered chain (reference prefilter, double) ---- */

/* Level i: the spec's L_i(R) = int L D(h) max(0, R.w) dw / int D max(0, R.w) dw
 * summed over the texels of rad level 0 (their exact solid angles); roughness 0
 * is the box level of that size. */
static void build_specular(bn_cube_chain *spec, const bn_cube_chain *rad)
{
    bn_error e = {0};
    CHECK(bn_cube_chain_alloc(spec, SPEC_SIZE, SPEC_LEVELS, 0, &e) == BN_OK);
    const bn_cube_level *src = &rad->level[0];
    int ns = src->size;
    size_t nsrc = (size_t)6 * ns * ns;
    double *dir = malloc(nsrc * 4 * sizeof(double));
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < ns; j++)
            for (int i = 0; i < ns; i++) {
                size_t k = ((size_t)f * ns + j) * ns + i;
                bn_vec3d u = bn_cube_dir_from_texel((bn_cube_face)f, i, j, ns);
                dir[4 * k] = u.x, dir[4 * k + 1] = u.y, dir[4 * k + 2] = u.z;
                dir[4 * k + 3] = bn_cube_texel_solid_angle(i, j, ns);
            }
    for (int l = 0; l < SPEC_LEVELS; l++) {
        bn_cube_level *L = &spec->level[l];
        int n = L->size;
        if (SPEC_ROUGH[l] <= 0.0f) {
            const bn_cube_level *same = NULL;
            for (int k = 0; k < rad->levels; k++)
                if (rad->level[k].size == n)
                    same = &rad->level[k];
            CHECK(same != NULL);
            if (same)
                memcpy(L->rgb, same->rgb, (size_t)6 * n * n * 3 * sizeof(float));
            continue;
        }
        double alpha = bn_ggx_alpha(SPEC_ROUGH[l]), a2 = alpha * alpha;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    bn_vec3d R = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
                    double acc[3] = {0, 0, 0}, ws = 0.0;
                    for (size_t k = 0; k < nsrc; k++) {
                        double c = R.x * dir[4 * k] + R.y * dir[4 * k + 1] + R.z * dir[4 * k + 2];
                        if (!(c > 0.0))
                            continue;
                        double nh2 = 0.5 * (1.0 + c), fd = nh2 * (a2 - 1.0) + 1.0;
                        double w = a2 / (BN_PI * fd * fd) * c * dir[4 * k + 3];
                        acc[0] += w * src->rgb[3 * k];
                        acc[1] += w * src->rgb[3 * k + 1];
                        acc[2] += w * src->rgb[3 * k + 2];
                        ws += w;
                    }
                    size_t o = ((size_t)f * n + j) * n + i;
                    for (int c = 0; c < 3; c++)
                        L->rgb[3 * o + c] = (float)(acc[c] / ws);
                }
    }
    free(dir);
}

/* The split sum without its tables: the spec's prefiltered integral at dir
 * itself (summed over a level's texels, as build_specular), times E_F at the
 * point (bn_glossy_dfg_point): what the prefiltered path converges to as the
 * chain and the DFG table get finer. */
static bn_vec3f ideal_split_sum(const bn_cube_level *src, bn_vec3d dir, double rough, const bn_fresnel_model *m,
                                double nov)
{
    double alpha = bn_ggx_alpha(rough), a2 = alpha * alpha, acc[3] = {0, 0, 0}, ws = 0.0, e[3];
    int ns = src->size;
    dir = bn_norm3d(dir);
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < ns; j++)
            for (int i = 0; i < ns; i++) {
                size_t k = ((size_t)f * ns + j) * ns + i;
                double c = bn_dot3d(dir, bn_cube_dir_from_texel((bn_cube_face)f, i, j, ns));
                if (!(c > 0.0))
                    continue;
                double nh2 = 0.5 * (1.0 + c), fd = nh2 * (a2 - 1.0) + 1.0;
                double w = a2 / (BN_PI * fd * fd) * c * bn_cube_texel_solid_angle(i, j, ns);
                for (int ch = 0; ch < 3; ch++)
                    acc[ch] += w * src->rgb[3 * k + ch];
                ws += w;
            }
    bn_glossy_dfg_point(m, nov, rough, BN_GGX_DFG_SAMPLES, e);
    return bn_v3f((float)(acc[0] / ws * e[0]), (float)(acc[1] / ws * e[1]), (float)(acc[2] / ws * e[2]));
}

/* ---- cases ---- */

typedef struct gcase {
    bn_vec3d x, n, v;
} gcase;

static void make_case(bn_test_rng *rng, int cls, bn_vec3d o, gcase *gc)
{
    if (cls < 4) {
        gc->x = bn_madd3d(o, rand_dir(rng), CLASS_D[cls]);
        gc->n = rand_dir(rng);
    } else {
        int ax = (int)(bn_test_uniform(rng) * 6.0);
        double p[3], sg = ax >= 3 ? -1.0 : 1.0;
        for (int i = 0; i < 3; i++)
            p[i] = 1.4 * bn_test_uniform(rng) - 0.7;
        p[ax % 3] = sg * (1.0 - CLASS_D[cls]);
        gc->x = bn_v3d(p[0], p[1], p[2]);
        bn_vec3d N = bn_v3d(ax % 3 == 0 ? sg : 0, ax % 3 == 1 ? sg : 0, ax % 3 == 2 ? sg : 0);
        do
            gc->n = rand_dir(rng);
        while (bn_dot3d(gc->n, N) < 0.3);
    }
    do {
        gc->v = rand_dir(rng);
        if (bn_dot3d(gc->v, gc->n) < 0)
            gc->v = bn_neg3d(gc->v);
    } while (bn_dot3d(gc->v, gc->n) < 0.1);
    /* the float inputs, so that the float methods and the double reference see the same point */
    gc->x = bn_v3f_to_d(bn_v3d_to_f(gc->x));
    gc->n = bn_v3f_to_d(bn_v3d_to_f(gc->n));
    gc->v = bn_v3f_to_d(bn_v3d_to_f(gc->v));
}

/* ---- statistics ---- */

enum { ME_PR = NLEVEL * NMODE, ME_PL, ME_PLK, ME_RULE, ME_IDEAL, NMETHOD };

typedef struct cell {
    double sum, max;
    int count;
} cell;

static cell stats[NCLASS][NROUGH][NMETHOD];

static void add(int cls, int ri, int me, double e)
{
    cell *c = &stats[cls][ri][me];
    c->sum += e;
    c->max = e > c->max ? e : c->max;
    c->count++;
}
static double mean(int cls, int ri, int me)
{
    const cell *c = &stats[cls][ri][me];
    return c->sum / (c->count > 0 ? c->count : 1);
}

static int level_of_face(const bn_cube_chain *c, int face)
{
    for (int k = 0; k < c->levels; k++)
        if (c->level[k].size == face)
            return k;
    return -1;
}

/* ---- regression bounds (about 1.5x the measured means) ----
 * Measured on this table (gold; classes 0, 10, 25, 50 %, wall .2, wall .05;
 * roughness 0.2, 0.4, 0.7, 1.0); the bound is the measured mean x 1.5,
 * rounded up. */
/* The level rule's cluster sum (AUTO). Measured:
 *   0 %    0.229 0.0065 0.0021 0.0088    10 %   0.216 0.0181 0.0055 0.0116
 *   25 %   0.266 0.0494 0.0195 0.0144    50 %   0.274 0.0834 0.0347 0.0293
 *   wall .2 0.695 0.261 0.187 0.244      wall .05 1.134 0.584 0.450 0.506
 * (roughness 0.2: a lobe narrower than the 16^2 texels, point-sampled: not a
 * regime for clusters; near the walls the texels are points seen edge-on.) */
static const double BOUND_RULE[NCLASS][NROUGH] = {
    {0.35, 0.010, 0.0032, 0.013}, {0.33, 0.027, 0.0083, 0.018}, {0.40, 0.075, 0.030, 0.022},
    {0.42, 0.13, 0.052, 0.044},   {1.05, 0.40, 0.28, 0.37},     {1.7, 0.88, 0.68, 0.76},
};
/* Prefiltered, localized (impostor hit) x E_F. Measured:
 *   0 %    0.0155 0.0754 0.211 0.307     10 %   0.0147 0.102 0.296 0.412
 *   25 %   0.0124 0.0758 0.221 0.320     50 %   0.0156 0.0718 0.223 0.329
 *   wall .2 0.0264 0.108 0.235 0.341     wall .05 0.0171 0.0768 0.213 0.334
 * (the split sum itself: its ideal form, without tables, errs as much; the
 * lobe of a rough metal is not centred on R and not the n = v = R lobe.) */
static const double BOUND_PL[NCLASS][NROUGH] = {
    {0.024, 0.12, 0.32, 0.46}, {0.022, 0.16, 0.45, 0.62}, {0.019, 0.12, 0.33, 0.48},
    {0.024, 0.11, 0.34, 0.50}, {0.040, 0.17, 0.36, 0.52}, {0.026, 0.12, 0.32, 0.50},
};
/* Prefiltered, unlocalized (R) x E_F. Measured:
 *   0 %    0.0155 0.0754 0.211 0.307     10 %   0.0510 0.118 0.302 0.416
 *   25 %   0.109 0.125 0.232 0.318       50 %   0.198 0.191 0.249 0.348
 *   wall .2 0.384 0.398 0.471 0.529      wall .05 0.544 0.546 0.578 0.620 */
static const double BOUND_PR[NCLASS][NROUGH] = {
    {0.024, 0.12, 0.32, 0.46}, {0.077, 0.18, 0.46, 0.63}, {0.17, 0.19, 0.35, 0.48},
    {0.30, 0.29, 0.38, 0.53},  {0.58, 0.60, 0.71, 0.80}, {0.82, 0.82, 0.87, 0.93},
};

/* x = o: the localized sums equal the unlocalized one up to float rounding of
 * w = (p - x) / r* (an ulp off u), which D's slope amplifies by ~ 1 / alpha^2:
 * measured 1.1e-4, 1.3e-5, 5.5e-7, 3.4e-7 at roughness 0.2 ... 1.0. */
static const double AT_O_TOL[NROUGH] = {3e-4, 4e-5, 2e-6, 2e-6};

static void check_accuracy(void)
{
    scene sc = {0, 0};
    bn_vec3d o = PROBE;
    bn_vec3f of = bn_v3d_to_f(o);
    bn_cube_chain rad = {0}, spec = {0};
    glossy_build_chain(&rad, &sc, o, N0);
    build_specular(&spec, &rad);
    bn_fresnel_model gold = model_gold();
    static float dfg[BN_GLOSSY_DFG_SIZE * BN_GLOSSY_DFG_SIZE * 3], karis[BN_GLOSSY_DFG_SIZE * BN_GLOSSY_DFG_SIZE * 2];
    bn_glossy_dfg_table(&gold, BN_GLOSSY_DFG_SIZE, BN_GGX_DFG_SAMPLES, dfg);
    bn_ggx_dfg_table(BN_GLOSSY_DFG_SIZE, BN_GGX_DFG_SAMPLES, karis);
    bn_vec3f f0 = bn_v3f((float)gold.f0[0], (float)gold.f0[1], (float)gold.f0[2]);
    bn_reflect_sampler dsmp = {&rad.level[0], BN_REFLECT_BILINEAR}, rsmp = {&rad.level[0], BN_REFLECT_BILINEAR};
    int at_o_bad = 0;
    double at_o_max[NROUGH] = {0};
    static double disc_share[NCLASS][NLEVEL][2];
    double ref_conv = 0.0;
    bn_test_rng rng = {0x6c055ull};
    for (int cls = 0; cls < NCLASS; cls++)
        for (int k = 0; k < NCASE; k++) {
            gcase gc;
            make_case(&rng, cls, o, &gc);
            bn_vec3f x = bn_v3d_to_f(gc.x), n = bn_v3d_to_f(gc.n), v = bn_v3d_to_f(gc.v);
            float nov = bn_dot3f(n, v);
            bn_vec3f R = bn_sub3f(bn_scale3f(n, 2.0f * nov), v);
            bn_reflect_hitf hit = bn_reflect_impostorf(&dsmp, &rsmp, x, R, of, (float)FAR, 10, 30, 2, 0);
            for (int ri = 0; ri < NROUGH; ri++) {
                float r = (float)ROUGH[ri];
                double ref[3];
                reference(&sc, &gold, gc.x, gc.n, gc.v, ROUGH[ri], REF_NS, REF_NP, 0, ref);
                if (k < 2) { /* the reference's own error: half the grid */
                    double half[3];
                    reference(&sc, &gold, gc.x, gc.n, gc.v, ROUGH[ri], REF_NS / 2, REF_NP / 2, 0, half);
                    ref_conv = fmax(ref_conv, rel_err_d(half, ref));
                }
                for (int li = 0; li < NLEVEL; li++) {
                    const bn_cube_level *lev = &rad.level[level_of_face(&rad, 2 << li)];
                    bn_vec3f unloc = {0, 0, 0};
                    for (int mi = 0; mi < NMODE; mi++) {
                        bn_glossy_resultf g = bn_glossy_clustersf(lev, (float)FAR, of, x, n, v, r, &gold, MODES[mi]);
                        add(cls, ri, li * NMODE + mi, rel_err(g.radiance, ref));
                        if (mi == 0)
                            unloc = g.radiance;
                        else if (cls == 0) { /* x = o: every localization is the unlocalized sum */
                            double dd = rel_err(g.radiance, (double[3]){unloc.x, unloc.y, unloc.z});
                            at_o_max[ri] = fmax(at_o_max[ri], dd);
                            at_o_bad += dd > AT_O_TOL[ri];
                        }
                        if (MODES[mi] == BN_GLOSSY_AUTO) {
                            disc_share[cls][li][0] += g.lit;
                            disc_share[cls][li][1] += g.disc;
                        }
                        if (MODES[mi] == BN_GLOSSY_AUTO && (2 << li) == bn_glossy_cluster_facef(r))
                            add(cls, ri, ME_RULE, rel_err(g.radiance, ref));
                    }
                }
                bn_vec3f ef = bn_glossy_dfgf(dfg, BN_GLOSSY_DFG_SIZE, nov, r);
                bn_vec3f ek = bn_glossy_dfg_schlickf(karis, BN_GLOSSY_DFG_SIZE, nov, r, f0);
                add(cls, ri, ME_PR, rel_err(bn_glossy_prefilteredf(&spec, SPEC_ROUGH, SPEC_LEVELS, R, r, ef), ref));
                add(cls, ri, ME_PL,
                    rel_err(bn_glossy_prefilteredf(&spec, SPEC_ROUGH, SPEC_LEVELS, hit.dir, r, ef), ref));
                if (k < NCASE / 4) /* a quarter of the cases: the direct sum is slow */
                    add(cls, ri, ME_IDEAL,
                        rel_err(ideal_split_sum(&rad.level[1], bn_v3f_to_d(R), ROUGH[ri], &gold, nov), ref));
                add(cls, ri, ME_PLK,
                    rel_err(bn_glossy_prefilteredf(&spec, SPEC_ROUGH, SPEC_LEVELS, hit.dir, r, ek), ref));
            }
        }

    printf("\nreference grid %d x %d: halving it changes the result by %.2g relative (max)\n", REF_NS, REF_NP,
           ref_conv);
    CHECK_MSG(ref_conv < 1e-3, "the reference is not converged: %.3g", ref_conv); /* measured 5e-5 */

    printf("\nThesis III accuracy: mean relative error over %d cases (gold, conductor Fresnel), clusters AUTO/far/disc "
           "per level, prefiltered: R = unlocalized, L = localized (impostor hit), K = localized x Karis DFG\n",
           NCASE);
    printf("%-9s %-5s |", "x", "rough");
    for (int li = 0; li < NLEVEL; li++)
        printf("  %2d^2 far   disc  |", 2 << li);
    printf(" rule  M  | pre R  pre L  pre K  ideal R\n");
    for (int cls = 0; cls < NCLASS; cls++)
        for (int ri = 0; ri < NROUGH; ri++) {
            printf("%-9s %-5.1f |", CLASS_NAME[cls], ROUGH[ri]);
            for (int li = 0; li < NLEVEL; li++)
                printf(" %6.4f %6.4f |", mean(cls, ri, li * NMODE + 1), mean(cls, ri, li * NMODE + 2));
            printf(" %6.4f %2d | %6.4f %6.4f %6.4f %6.4f\n", mean(cls, ri, ME_RULE),
                   bn_glossy_cluster_facef((float)ROUGH[ri]), mean(cls, ri, ME_PR), mean(cls, ri, ME_PL),
                   mean(cls, ri, ME_PLK), mean(cls, ri, ME_IDEAL));
        }
    printf("\nlocalization at each level (mean; max in parentheses for auto)\n%-9s %-5s |", "x", "rough");
    for (int li = 0; li < NLEVEL; li++)
        printf(" %2d^2: unloc  auto (max)      |", 2 << li);
    printf("\n");
    for (int cls = 0; cls < NCLASS; cls++)
        for (int ri = 0; ri < NROUGH; ri++) {
            printf("%-9s %-5.1f |", CLASS_NAME[cls], ROUGH[ri]);
            for (int li = 0; li < NLEVEL; li++)
                printf("      %6.4f %6.4f (%6.3f) |", mean(cls, ri, li * NMODE + 0), mean(cls, ri, li * NMODE + 3),
                       stats[cls][ri][li * NMODE + 3].max);
            printf("\n");
        }
    printf("\nmax relative error: rule, pre R, pre L\n");
    for (int cls = 0; cls < NCLASS; cls++)
        for (int ri = 0; ri < NROUGH; ri++)
            printf("%-9s %-5.1f | %7.4f %7.4f %7.4f\n", CLASS_NAME[cls], ROUGH[ri], stats[cls][ri][ME_RULE].max,
                   stats[cls][ri][ME_PR].max, stats[cls][ri][ME_PL].max);

    printf("x = o: localized vs unlocalized sums, max rel diff per roughness: %.2g %.2g %.2g %.2g\n", at_o_max[0],
           at_o_max[1], at_o_max[2], at_o_max[3]);
    /* x = o: the localized sums equal the unlocalized one (q = 1, c = 1: dw* = dw) */
    CHECK_MSG(at_o_bad == 0, "%d sums at x = o differ from the unlocalized sum", at_o_bad);

    for (int cls = 0; cls < NCLASS; cls++)
        for (int ri = 0; ri < NROUGH; ri++) {
            CHECK_MSG(mean(cls, ri, ME_RULE) <= BOUND_RULE[cls][ri], "rule %s r %.1f: %.4f > %.4f", CLASS_NAME[cls],
                      ROUGH[ri], mean(cls, ri, ME_RULE), BOUND_RULE[cls][ri]);
            CHECK_MSG(mean(cls, ri, ME_PL) <= BOUND_PL[cls][ri], "prefiltered L %s r %.1f: %.4f > %.4f",
                      CLASS_NAME[cls], ROUGH[ri], mean(cls, ri, ME_PL), BOUND_PL[cls][ri]);
            CHECK_MSG(mean(cls, ri, ME_PR) <= BOUND_PR[cls][ri], "prefiltered R %s r %.1f: %.4f > %.4f",
                      CLASS_NAME[cls], ROUGH[ri], mean(cls, ri, ME_PR), BOUND_PR[cls][ri]);
        }

    /* The comparisons the design rests on. */
    for (int ri = 1; ri < NROUGH; ri++) {
        /* near the walls the disc beats the booklet's far field (8^2 and 16^2;
         * measured 0.16-0.68 against 0.28-1.54) */
        for (int cls = 4; cls < NCLASS; cls++)
            for (int li = 2; li < NLEVEL; li++)
                CHECK_MSG(mean(cls, ri, li * NMODE + 2) < mean(cls, ri, li * NMODE + 1),
                          "%s r %.1f %d^2: disc %.4f >= far %.4f", CLASS_NAME[cls], ROUGH[ri], 2 << li,
                          mean(cls, ri, li * NMODE + 2), mean(cls, ri, li * NMODE + 1));
        /* localization pays at the rule's level, x displaced up to 0.2 from the
         * walls (e.g. 50 %, roughness 0.7: 0.035 against 0.167 unlocalized) */
        for (int cls = 1; cls <= 4; cls++) {
            int li = 0;
            while ((2 << li) != bn_glossy_cluster_facef((float)ROUGH[ri]))
                li++;
            CHECK_MSG(mean(cls, ri, li * NMODE + 3) < 0.8 * mean(cls, ri, li * NMODE + 0),
                      "%s r %.1f: auto %.4f vs unlocalized %.4f", CLASS_NAME[cls], ROUGH[ri],
                      mean(cls, ri, li * NMODE + 3), mean(cls, ri, li * NMODE + 0));
        }
        /* the level rule: within 1.3x of the best level, or below 1.5 %, at 0 ... 50 % */
        for (int cls = 0; cls < 4; cls++) {
            double best = INFINITY;
            for (int li = 0; li < NLEVEL; li++)
                best = fmin(best, mean(cls, ri, li * NMODE + 3));
            CHECK_MSG(mean(cls, ri, ME_RULE) <= fmax(1.3 * best, 0.015), "%s r %.1f: rule %.4f, best level %.4f",
                      CLASS_NAME[cls], ROUGH[ri], mean(cls, ri, ME_RULE), best);
        }
    }
    for (int cls = 1; cls < NCLASS; cls++)
        for (int ri = 0; ri < 2; ri++) /* the localized lookup pays for sharp lobes (e.g. 50 %, 0.2: 0.016 vs 0.198) */
            CHECK_MSG(mean(cls, ri, ME_PL) < 0.9 * mean(cls, ri, ME_PR), "%s r %.1f: localized %.4f vs R %.4f",
                      CLASS_NAME[cls], ROUGH[ri], mean(cls, ri, ME_PL), mean(cls, ri, ME_PR));
    for (int cls = 0; cls < NCLASS; cls++) /* E_F beats Karis where the split sum is good (roughness 0.2) */
        CHECK_MSG(mean(cls, 0, ME_PL) < mean(cls, 0, ME_PLK), "%s: E_F %.4f vs Karis %.4f", CLASS_NAME[cls],
                  mean(cls, 0, ME_PL), mean(cls, 0, ME_PLK));
    printf("\nAUTO: share of the summed texels on the disc form (all roughness)\n");
    for (int cls = 0; cls < NCLASS; cls++)
        printf("  %-9s 2^2 %.3f  4^2 %.3f  8^2 %.3f  16^2 %.3f\n", CLASS_NAME[cls],
               disc_share[cls][0][1] / disc_share[cls][0][0], disc_share[cls][1][1] / disc_share[cls][1][0],
               disc_share[cls][2][1] / disc_share[cls][2][0], disc_share[cls][3][1] / disc_share[cls][3][0]);
    bn_cube_chain_free(&rad);
    bn_cube_chain_free(&spec);
}

/* ---- helpers: float twins of the double addressing, the solid-angle forms ---- */

static void check_helpers(void)
{
    static const int sizes[] = {1, 2, 4, 8, 16};
    double worst_dw = 0.0, worst_dir = 0.0;
    for (size_t si = 0; si < sizeof sizes / sizeof sizes[0]; si++) {
        int n = sizes[si];
        double total = 0.0;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    double dw = bn_cube_texel_solid_angle(i, j, n);
                    float dwf = bn_glossy_texel_solid_anglef(i, j, n);
                    worst_dw = fmax(worst_dw, fabs(dwf - dw) / dw);
                    total += dwf;
                    bn_vec3d u = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
                    bn_vec3f uf = bn_glossy_texel_dirf(f, i, j, n);
                    worst_dir = fmax(worst_dir, bn_len3d(bn_sub3d(bn_v3f_to_d(uf), u)));
                }
        CHECK_NEAR(total, 4.0 * BN_PI, 4.0 * BN_PI * 1e-5); /* the float solid angles tile the sphere */
    }
    printf("float texel solid angle vs double (faces 1 ... 16): max rel %.2g; texel direction: max abs %.2g\n",
           worst_dw, worst_dir);
    /* measured 1.3e-5 on 16^2 faces (4.2e-6 on 8^2): the atan2 differences of
     * O(1) terms cancel, ~ ulp(0.5) / dw; it grows as dw shrinks (6.7e-5 on
     * 32^2, 3.4e-4 on 64^2), which is why the float form is for the cluster
     * levels only. Directions: measured 9.3e-8. */
    CHECK(worst_dw <= 2.5e-5);
    CHECK(worst_dir <= 2e-7);

    /* the forms at chosen points: every texel of the cluster levels */
    double worst_o = 0.0, seam_lo[5], seam_hi[5];
    for (int n = BN_GLOSSY_MIN_FACE, li = 0; n <= BN_GLOSSY_MAX_FACE; n *= 2, li++) {
        seam_lo[li] = 1.0, seam_hi[li] = -1.0;
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                float dw = bn_glossy_texel_solid_anglef(i, j, n), d = 1.7f;
                int disc = -1;
                CHECK(bn_glossy_solid_anglef(dw, d, 0.3f, 0.5f, BN_GLOSSY_UNLOCALIZED, &disc) == dw && disc == 0);
                /* at x = o (r* = d, c = 1) the disc is dw; the far field too */
                worst_o = fmax(worst_o, fabs(bn_glossy_solid_anglef(dw, d, d, 1.0f, BN_GLOSSY_DISC, &disc) - dw) / dw);
                CHECK(disc == 1);
                CHECK(bn_glossy_solid_anglef(dw, d, d, 1.0f, BN_GLOSSY_FAR_FIELD, NULL) == dw);
                /* saturation: x at the disc, r* -> 0: below 2 pi, far field clamped at 2 pi */
                float near = bn_glossy_solid_anglef(dw, d, d * 1e-6f, 1.0f, BN_GLOSSY_DISC, NULL);
                CHECK(near <= 2.0f * BN_PIf && near > 0.99f * 2.0f * BN_PIf);
                CHECK(bn_glossy_solid_anglef(dw, d, d * 1e-6f, 1.0f, BN_GLOSSY_FAR_FIELD, NULL) == 2.0f * BN_PIf);
                /* r* underflowing against d ((d / r*)^2 overflows): the limits, finite */
                /* (2 pi y / (s (s + 1)) at the held y: within 2 ulp of 2 pi) */
                CHECK(fabsf(bn_glossy_solid_anglef(dw, d, 1e-30f, 1.0f, BN_GLOSSY_DISC, NULL) - 2.0f * BN_PIf) <= 1e-6f);
                CHECK(fabsf(bn_glossy_solid_anglef(dw, d, 1e-30f, 1.0f, BN_GLOSSY_AUTO, NULL) - 2.0f * BN_PIf) <= 1e-6f);
                CHECK(bn_glossy_solid_anglef(dw, d, 1e-30f, 1.0f, BN_GLOSSY_FAR_FIELD, NULL) == 2.0f * BN_PIf);
                CHECK(bn_glossy_solid_anglef(dw, d, 1e-30f, 0.0f, BN_GLOSSY_AUTO, NULL) == 0.0f);
                /* seen edge-on, the disc vanishes */
                CHECK(bn_glossy_solid_anglef(dw, d, 0.01f, 0.0f, BN_GLOSSY_DISC, NULL) == 0.0f);
                CHECK(bn_glossy_solid_anglef(dw, d, 0.01f, -0.5f, BN_GLOSSY_AUTO, NULL) == 0.0f);
                /* monotone in r* */
                float prev = INFINITY;
                for (int k = 0; k <= 40; k++) {
                    float rs = d * powf(10.0f, -4.0f + 0.125f * (float)k);
                    float a = bn_glossy_solid_anglef(dw, d, rs, 1.0f, BN_GLOSSY_AUTO, NULL);
                    CHECK(a <= prev && a >= 0.0f);
                    prev = a;
                }
                /* the seam of AUTO: just inside and just outside K projected radii */
                double e = 2.0 * BN_PI - dw, T = dw * (4.0 * BN_PI - dw) / (e * e);
                float rs = (float)(d * sqrt(T) * BN_GLOSSY_DISC_K);
                int din = 0, dout = 0;
                float in = bn_glossy_solid_anglef(dw, d, rs * (1.0f - 1e-4f), 1.0f, BN_GLOSSY_AUTO, &din);
                float out = bn_glossy_solid_anglef(dw, d, rs * (1.0f + 1e-4f), 1.0f, BN_GLOSSY_AUTO, &dout);
                CHECK(din == 1 && dout == 0);
                double seam = (double)in / out * (1.0 - 4e-4) - 1.0; /* both at the same r* (q^2 ~ 1 / r*^2) */
                seam_lo[li] = fmin(seam_lo[li], seam), seam_hi[li] = fmax(seam_hi[li], seam);
            }
    }
    printf("disc at x = o vs dw: max rel %.2g\nAUTO seam (disc / its far-field limit at K = %g projected radii, per "
           "texel):\n  2^2 %+.2f .. %+.2f %%, 4^2 %+.2f .. %+.2f %%, 8^2 %+.2f .. %+.2f %%, 16^2 %+.2f .. %+.2f %%\n",
           worst_o, BN_GLOSSY_DISC_K, 100 * seam_lo[0], 100 * seam_hi[0], 100 * seam_lo[1], 100 * seam_hi[1],
           100 * seam_lo[2], 100 * seam_hi[2], 100 * seam_lo[3], 100 * seam_hi[3]);
    CHECK(worst_o <= 2e-6); /* float rounding of T, s: measured 2.7e-7 */
    /* The seam is the factor pi T / dw of the disc's area less 3 / (4 K^2).
     * Measured with K = 8: -1.08 .. -0.79 % on 16^2, -0.79 .. +0.25 % on 8^2,
     * up to +3.8 % on 4^2 and +12.7 % on 2^2, where 8 radii are 1.6 d and
     * 3.5 d (x far on the other side of o). (K = 16: -0.21 .. +1.13 % on 8^2
     * and 16^2; K = 4: -4.4 .. -3.1 %; the accuracy table is the same to three
     * digits for K = 4 ... 32.) Bounds 1.5x. */
    CHECK(seam_lo[3] >= -0.0165 && seam_hi[3] <= 0.0165 && seam_lo[2] >= -0.0165 && seam_hi[2] <= 0.0165);
    CHECK(seam_hi[1] <= 0.057 && seam_hi[0] <= 0.19);

    /* the Fresnel of a model: bn_fresnel_model_eval_f per channel */
    for (int kind = BN_FRESNEL_SCHLICK; kind < BN_FRESNEL_KIND_COUNT; kind++) {
        bn_fresnel_model m = model_kind((bn_fresnel_kind)kind);
        for (int k = 0; k <= 16; k++) {
            float mu = (float)k / 16.0f;
            bn_vec3f F = bn_glossy_fresnelf(&m, mu);
            CHECK(F.x == bn_fresnel_model_eval_f(&m, 0, mu) && F.y == bn_fresnel_model_eval_f(&m, 1, mu) &&
                  F.z == bn_fresnel_model_eval_f(&m, 2, mu));
        }
    }

    /* the level rule and the level index */
    static const float rr[] = {0.0f, 0.2f, 0.4f, 0.54f, 0.56f, 0.7f, 0.77f, 0.79f, 1.0f, 2.0f, -1.0f};
    static const int rm[] = {16, 16, 16, 16, 8, 8, 8, 4, 4, 4, 16};
    for (size_t k = 0; k < sizeof rr / sizeof rr[0]; k++)
        CHECK_MSG(bn_glossy_cluster_facef(rr[k]) == rm[k], "roughness %g: face %d, expected %d", rr[k],
                  bn_glossy_cluster_facef(rr[k]), rm[k]);
    CHECK(bn_glossy_cluster_facef(NAN) == 16);
    /* the path rule: mirror below 0.2, prefiltered (with a chain) up to the
     * clusters' first roughness sqrt(2.44 / 16) = 0.3905 */
    CHECK(bn_glossy_choose_path(0.05f, 1) == BN_GLOSSY_PATH_MIRROR);
    CHECK(bn_glossy_choose_path(0.19f, 1) == BN_GLOSSY_PATH_MIRROR);
    CHECK(bn_glossy_choose_path(0.2f, 1) == BN_GLOSSY_PATH_PREFILTERED);
    CHECK(bn_glossy_choose_path(0.2f, 0) == BN_GLOSSY_PATH_MIRROR);
    CHECK(bn_glossy_choose_path(0.39f, 1) == BN_GLOSSY_PATH_PREFILTERED);
    CHECK(bn_glossy_choose_path(0.391f, 0) == BN_GLOSSY_PATH_CLUSTERS);
    CHECK(bn_glossy_choose_path(1.0f, 1) == BN_GLOSSY_PATH_CLUSTERS);
    CHECK(bn_glossy_choose_path(NAN, 1) == BN_GLOSSY_PATH_MIRROR);
    CHECK(bn_glossy_choose_path(7.0f, 0) == BN_GLOSSY_PATH_CLUSTERS);
    for (int k = 0; k <= 100; k++) { /* clusters exactly where the level rule's face is not capped */
        float r = 0.01f * (float)k;
        int capped = (float)BN_GLOSSY_LEVEL_C / bn_ggx_alphaf(r) > (float)BN_GLOSSY_MAX_FACE;
        CHECK((bn_glossy_choose_path(r, 1) == BN_GLOSSY_PATH_CLUSTERS) == !capped);
    }
    CHECK(bn_glossy_cluster_lod(128, 8, 16) == 3);
    CHECK(bn_glossy_cluster_lod(128, 8, 2) == 6);
    CHECK(bn_glossy_cluster_lod(128, 5, 2) == 4); /* an incomplete chain: its last level */
    CHECK(bn_glossy_cluster_lod(8, 4, 16) == 0);  /* a probe smaller than the rule's face */
    CHECK(bn_glossy_cluster_lod(16, 5, 16) == 0);
    CHECK(bn_glossy_cluster_lod(0, 0, 16) == 0);

    /* the specular chain's level from roughness[] */
    CHECK(bn_shading_specular_lodf(SPEC_ROUGH, SPEC_LEVELS, 0.0f) == 0.0f);
    CHECK(bn_shading_specular_lodf(SPEC_ROUGH, SPEC_LEVELS, SPEC_ROUGH[1]) == 1.0f);
    CHECK(bn_shading_specular_lodf(SPEC_ROUGH, SPEC_LEVELS, 1.0f) == 4.0f);
    CHECK(bn_shading_specular_lodf(SPEC_ROUGH, SPEC_LEVELS, 2.0f) == 4.0f);
    CHECK_NEAR(bn_shading_specular_lodf(SPEC_ROUGH, SPEC_LEVELS, 0.75f), 3.5, 1e-6);
    CHECK_NEAR(bn_shading_specular_lodf(SPEC_ROUGH, SPEC_LEVELS, 0.4f), 2.0 + (0.4 - 0.29289322) / (0.5 - 0.29289322),
               1e-6);
    CHECK(bn_shading_specular_lodf(SPEC_ROUGH, SPEC_LEVELS, NAN) == 0.0f);
    CHECK(bn_shading_specular_lodf(SPEC_ROUGH, 1, 0.5f) == 0.0f);
    CHECK(bn_shading_specular_lodf(NULL, 5, 0.5f) == 0.0f);
}

/* ---- the cluster sum in a furnace: the sum of the lobe over the texels ---- */

/* Every texel at infinity with L = 1 and F = 1: the sum is the quadrature of
 * the directional albedo E (bn_ggx_dfg) on the level's texel centres. */
static void check_furnace(void)
{
    bn_cube_chain c = {0};
    bn_error e = {0};
    CHECK(bn_cube_chain_alloc(&c, 16, 4, 1, &e) == BN_OK);
    for (int l = 0; l < c.levels; l++) {
        size_t nt = (size_t)6 * c.level[l].size * c.level[l].size;
        for (size_t k = 0; k < nt; k++) {
            c.level[l].rgb[3 * k] = c.level[l].rgb[3 * k + 1] = c.level[l].rgb[3 * k + 2] = 1.0f;
            c.level[l].distance[k] = (float)FAR;
        }
    }
    bn_fresnel_model one = model_schlick(1, 1, 1);
    bn_test_rng rng = {77};
    double worst[4][NROUGH] = {{0}};
    for (int k = 0; k < 32; k++) {
        bn_vec3d n = rand_dir(&rng), v;
        do {
            v = rand_dir(&rng);
            if (bn_dot3d(v, n) < 0)
                v = bn_neg3d(v);
        } while (bn_dot3d(v, n) < 0.1);
        bn_vec3f nf = bn_v3d_to_f(n), vf = bn_v3d_to_f(v);
        for (int ri = 0; ri < NROUGH; ri++) {
            double E;
            bn_ggx_dfg(bn_dot3f(nf, vf), ROUGH[ri], 1 << 16, &E, NULL, NULL);
            for (int li = 0; li < 4; li++) {
                bn_glossy_resultf g = bn_glossy_clustersf(&c.level[3 - li], (float)FAR, bn_v3f(0, 0, 0),
                                                          bn_v3f(0.3f, 0.2f, 0.1f), nf, vf, (float)ROUGH[ri], &one,
                                                          BN_GLOSSY_AUTO);
                CHECK(g.distant == g.lit && g.disc == 0);
                worst[li][ri] = fmax(worst[li][ri], fabs(g.radiance.x - E) / E);
            }
        }
    }
    printf("\nfurnace (L = 1 at infinity, F = 1): max |sum - E| / E over 32 views\n"
           "  rough   2^2     4^2     8^2     16^2\n");
    for (int ri = 0; ri < NROUGH; ri++)
        printf("  %.1f  %7.4f %7.4f %7.4f %7.4f\n", ROUGH[ri], worst[0][ri], worst[1][ri], worst[2][ri], worst[3][ri]);
    /* measured (roughness 0.7 / 1.0): 16^2 0.0010 / 0.0008, 8^2 0.0047 /
     * 0.0042, 4^2 0.026 / 0.029 (roughness 0.4 on 16^2: 0.029; 0.2: 0.47, the
     * lobe between texel centres); bounds 1.5x. */
    CHECK(worst[3][2] <= 0.0015 && worst[2][2] <= 0.007);
    CHECK(worst[2][3] <= 0.0065 && worst[1][3] <= 0.045);
    CHECK(worst[3][1] <= 0.045);
    bn_cube_chain_free(&c);
}

/* ---- E_F: the DFG of the material's own Fresnel ---- */

static void check_dfg(void)
{
    enum { G = 8 };
    bn_fresnel_model one = model_schlick(1, 1, 1), sch = model_schlick(0.9, 0.6, 0.3), gold = model_gold();
    double worst_one = 0.0, worst_sch = 0.0, worst_conv = 0.0;
    for (int a = 0; a < G; a++)
        for (int b = 0; b < G; b++) {
            double mu = (a + 0.5) / G, r = (b + 0.5) / G, e, sc, bi, e1[3], es[3];
            bn_ggx_dfg(mu, r, BN_GGX_DFG_SAMPLES, &e, &sc, &bi);
            bn_glossy_dfg_point(&one, mu, r, BN_GGX_DFG_SAMPLES, e1);
            bn_glossy_dfg_point(&sch, mu, r, BN_GGX_DFG_SAMPLES, es);
            for (int c = 0; c < 3; c++) {
                worst_one = fmax(worst_one, fabs(e1[c] - e));
                worst_sch = fmax(worst_sch, fabs(es[c] - (sch.f0[c] * sc + bi)));
            }
            double ec;
            bn_ggx_dfg(mu, r, 1 << 16, &ec, NULL, NULL);
            worst_conv = fmax(worst_conv, fabs(e1[0] - ec));
        }
    printf("\nE_F, F = 1 vs bn_ggx_dfg's E (same points): %.2g; vs E at 2^16 points: %.2g; Schlick vs F0 scale + "
           "bias: %.2g\n",
           worst_one, worst_conv, worst_sch);
    CHECK(worst_one <= 1e-12);  /* the same sum: rounding only (measured 3.8e-15) */
    CHECK(worst_sch <= 1e-12);  /* linear in F: rounding only */
    CHECK(worst_conv <= 1.5e-3); /* bn_brdf.h: 8.2e-4 at 1024 points on its grid (measured 6.1e-4 here) */

    /* the float table against bn_ggx_dfg_table */
    enum { NT = 16 };
    static float t1[NT * NT * 3], tk[NT * NT * 2];
    bn_glossy_dfg_table(&one, NT, 256, t1);
    bn_ggx_dfg_table(NT, 256, tk);
    double worst_t = 0.0;
    for (int k = 0; k < NT * NT; k++)
        for (int c = 0; c < 3; c++)
            worst_t = fmax(worst_t, fabs((double)t1[3 * k + c] - ((double)tk[2 * k] + tk[2 * k + 1])));
    CHECK(worst_t <= 3e-7); /* two float roundings of O(1) terms */

    /* an independent quadrature of E_F (the reference integrator with L = 1) for
     * the non-Schlick kinds */
    double worst_q = 0.0;
    static const double qmu[3] = {0.15, 0.5, 0.9}, qr[3] = {0.25, 0.5, 1.0};
    scene sc = {0, 0};
    for (int kind = BN_FRESNEL_F82_TINT; kind < BN_FRESNEL_KIND_COUNT; kind++) {
        bn_fresnel_model m = model_kind((bn_fresnel_kind)kind);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double ef[3], q[3];
                bn_glossy_dfg_point(&m, qmu[a], qr[b], BN_GGX_DFG_SAMPLES, ef);
                bn_vec3d n = bn_v3d(0, 0, 1), v = bn_v3d(sqrt(1.0 - qmu[a] * qmu[a]), 0, qmu[a]);
                reference(&sc, &m, bn_v3d(0, 0, 0), n, v, qr[b], REF_NS, REF_NP, 1, q);
                for (int c = 0; c < 3; c++)
                    worst_q = fmax(worst_q, fabs(ef[c] - q[c]));
            }
    }
    printf("E_F (1024 VNDF points) vs a direct quadrature, f82tint/lazanyi/rational/lut/conductor: max abs %.2g\n",
           worst_q);
    CHECK(worst_q <= 1e-3); /* the QMC error of 1024 points (measured 6.0e-4) */

    /* the table size: bilinear error of an N^2 table against E_F at off-grid points */
    static const int sizes[3] = {16, 32, 64};
    static float tab[64 * 64 * 3], kar[BN_GLOSSY_DFG_SIZE * BN_GLOSSY_DFG_SIZE * 2];
    _Static_assert(BN_GLOSSY_DFG_SIZE == 64, "the size study below measures 16, 32 and 64");
    enum { NQ = 41 };
    static double direct[NQ][NQ][3];
    for (int a = 0; a < NQ; a++)
        for (int b = 0; b < NQ; b++)
            bn_glossy_dfg_point(&gold, 0.03 + 0.97 * (a + 0.37) / NQ, 0.05 + 0.95 * (b + 0.61) / NQ, BN_GGX_DFG_SAMPLES,
                                direct[a][b]);
    double worst_size[3] = {0, 0, 0}, worst_karis = 0.0, worst_karis_rel = 0.0;
    bn_ggx_dfg_table(BN_GLOSSY_DFG_SIZE, BN_GGX_DFG_SAMPLES, kar);
    bn_vec3f f0 = bn_v3f((float)gold.f0[0], (float)gold.f0[1], (float)gold.f0[2]);
    for (int si = 0; si < 3; si++) {
        int n = sizes[si];
        bn_glossy_dfg_table(&gold, n, BN_GGX_DFG_SAMPLES, tab);
        for (int a = 0; a < NQ; a++)
            for (int b = 0; b < NQ; b++) {
                float mu = (float)(0.03 + 0.97 * (a + 0.37) / NQ), r = (float)(0.05 + 0.95 * (b + 0.61) / NQ);
                bn_vec3f t = bn_glossy_dfgf(tab, n, mu, r);
                const double *d = direct[a][b];
                worst_size[si] = fmax(worst_size[si], fmax(fabs(t.x - d[0]), fmax(fabs(t.y - d[1]), fabs(t.z - d[2]))));
                if (n == BN_GLOSSY_DFG_SIZE) {
                    bn_vec3f k = bn_glossy_dfg_schlickf(kar, n, mu, r, f0);
                    double dk = fmax(fabs(k.x - d[0]), fmax(fabs(k.y - d[1]), fabs(k.z - d[2])));
                    worst_karis = fmax(worst_karis, dk);
                    worst_karis_rel = fmax(worst_karis_rel, fabs(k.z - d[2]) / d[2]);
                }
            }
    }
    printf("E_F table (gold) bilinear vs direct at %d^2 off-grid points: 16^2 %.2g, 32^2 %.2g, 64^2 %.2g (max abs)\n",
           NQ, worst_size[0], worst_size[1], worst_size[2]);
    printf("Karis F0 scale + bias vs E_F for gold: max abs %.3g, blue channel max rel %.3g\n", worst_karis,
           worst_karis_rel);
    /* measured 0.025 / 0.013 / 0.0015: BN_GLOSSY_DFG_SIZE = 64 (bound 1.5x) */
    CHECK(worst_size[2] <= 0.0023);
    CHECK(worst_size[1] < worst_size[0] && worst_size[2] < worst_size[1]);
    /* what E_F is for: Karis' form misses gold by 0.018 (4 % on blue), 10x the
     * 64^2 table's own error, and more than the 32^2 table's */
    CHECK(worst_karis > 5.0 * worst_size[2]);
}

/* ---- guards (docs/methods.md §3.4): every output finite, counted ---- */

static long nonfinite;

static void count3(bn_vec3f v) { nonfinite += !isfinite(v.x) + !isfinite(v.y) + !isfinite(v.z); }

static bn_glossy_resultf clusters(const bn_cube_level *L, float far, bn_vec3f o, bn_vec3f x, bn_vec3f n, bn_vec3f v,
                                  float r, const bn_fresnel_model *m, int mode)
{
    bn_glossy_resultf g = bn_glossy_clustersf(L, far, o, x, n, v, r, m, mode);
    count3(g.radiance);
    return g;
}

static int same3(bn_vec3f a, bn_vec3f b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

static void check_guards(void)
{
    scene sc = {0, 0};
    bn_vec3d o = PROBE;
    bn_vec3f of = bn_v3d_to_f(o);
    bn_cube_chain c = {0};
    glossy_build_chain(&c, &sc, o, 16);
    const bn_cube_level *L16 = &c.level[0];
    bn_fresnel_model gold = model_gold();
    const float fr = (float)FAR, nan = NAN, inf = INFINITY;
    bn_vec3f n = bn_norm3f(bn_v3f(0.3f, -0.8f, 0.2f)), v = bn_norm3f(bn_v3f(0.1f, -0.5f, 0.7f));
    static const int modes[4] = {BN_GLOSSY_AUTO, BN_GLOSSY_FAR_FIELD, BN_GLOSSY_DISC, BN_GLOSSY_UNLOCALIZED};

    /* x on a wall: exactly at texel points (r* = 0: skipped), on the wall plane,
     * and approaching it from 0.1 to 1e-7 */
    int skipped = 0;
    for (int f = 0; f < 6; f++) {
        int i = 5 + f, j = 9 - f;
        size_t k = ((size_t)f * 16 + j) * 16 + i;
        bn_vec3f u = bn_glossy_texel_dirf(f, i, j, 16);
        bn_vec3f x = bn_madd3f(of, u, L16->distance[k]); /* the texel's point, as the sum computes it */
        bn_vec3f nn = bn_neg3f(u);
        for (int mi = 0; mi < 4; mi++) {
            bn_glossy_resultf g = clusters(L16, fr, of, x, nn, nn, 0.5f, &gold, modes[mi]);
            if (modes[mi] != BN_GLOSSY_UNLOCALIZED) {
                skipped += g.skipped >= 1;
                CHECK((g.flags & BN_GLOSSY_GUARDED) != 0);
            }
        }
    }
    CHECK_MSG(skipped == 18, "x at a texel's point: %d of 18 sums skipped it", skipped);
    double auto_near = 0.0, auto_mid = 0.0, far_near = 0.0;
    for (int k = 1; k <= 7; k++) {
        float gap = powf(10.0f, -(float)k);
        bn_vec3f x = bn_v3f(0.2f, -1.0f + gap, -0.3f), nw = bn_v3f(0.0f, -1.0f, 0.0f);
        for (int mi = 0; mi < 4; mi++) {
            bn_glossy_resultf g = clusters(L16, fr, of, x, nw, bn_norm3f(bn_v3f(0.3f, -1.0f, 0.1f)), 0.7f, &gold,
                                           modes[mi]);
            double y = g.radiance.x + g.radiance.y + g.radiance.z;
            if (modes[mi] == BN_GLOSSY_AUTO && k == 3)
                auto_mid = y;
            if (modes[mi] == BN_GLOSSY_AUTO && k == 7)
                auto_near = y;
            if (modes[mi] == BN_GLOSSY_FAR_FIELD && k == 7)
                far_near = y;
        }
    }
    printf("\nx approaching the floor (n facing it, roughness 0.7, 16^2): auto %.4g at 1e-3, %.4g at 1e-7; far field "
           "%.4g at 1e-7\n",
           auto_mid, auto_near, far_near);
    /* Nothing grows as x reaches the wall: the disc saturates, the far field
     * is clamped. The sum even fades (measured 2.2e-3 at 1e-3, 2.6e-7 at 1e-7):
     * the floor's texels are points in the plane of x, seen edge-on from it
     * (n.w -> 0), while the true floor fills the hemisphere. A limit of point
     * directions that the accuracy table's "wall" rows measure. */
    CHECK(auto_near >= 0.0 && auto_near <= auto_mid && far_near >= 0.0 && far_near <= 2.0 * auto_mid);
    for (int k = 0; k < 64; k++) { /* x on the wall planes themselves */
        bn_vec3f x = bn_v3f(-1.0f + (float)k / 32.0f, k % 2 ? 1.0f : -1.0f, 0.37f - (float)k / 100.0f);
        for (int mi = 0; mi < 4; mi++)
            clusters(L16, fr, of, x, n, v, 0.6f, &gold, modes[mi]);
    }

    /* x at o exactly: every localization gives the unlocalized sum (checked in
     * the accuracy table); here o itself and the float rounding around it */
    bn_glossy_resultf gu = clusters(L16, fr, of, of, n, v, 0.8f, &gold, BN_GLOSSY_UNLOCALIZED);
    for (int mi = 0; mi < 3; mi++) {
        bn_glossy_resultf g = clusters(L16, fr, of, of, n, v, 0.8f, &gold, modes[mi]);
        CHECK(rel_err(g.radiance, (double[3]){gu.radiance.x, gu.radiance.y, gu.radiance.z}) <= 2e-6);
        CHECK(g.skipped == 0 && g.flags == 0 && g.lit == gu.lit);
    }

    /* texels with distance 0, negative or NaN: directions at infinity, as sky texels are */
    bn_cube_chain a = {0}, b = {0};
    bn_error e = {0};
    CHECK(bn_cube_chain_alloc(&a, 16, 1, 1, &e) == BN_OK && bn_cube_chain_alloc(&b, 16, 1, 1, &e) == BN_OK);
    size_t nt = (size_t)6 * 16 * 16;
    memcpy(a.level[0].rgb, L16->rgb, nt * 3 * sizeof(float));
    memcpy(b.level[0].rgb, L16->rgb, nt * 3 * sizeof(float));
    memcpy(a.level[0].distance, L16->distance, nt * sizeof(float));
    memcpy(b.level[0].distance, L16->distance, nt * sizeof(float));
    static const float bad_d[4] = {0.0f, -0.0f, -1.0f, NAN};
    for (size_t k = 0; k < nt; k += 7) {
        a.level[0].distance[k] = bad_d[(k / 7) % 4];
        b.level[0].distance[k] = fr;
    }
    bn_vec3f xd = bn_v3f(0.4f, -0.2f, 0.5f);
    for (int mi = 0; mi < 4; mi++) {
        bn_glossy_resultf ga = clusters(&a.level[0], fr, of, xd, n, v, 0.6f, &gold, modes[mi]);
        bn_glossy_resultf gb = clusters(&b.level[0], fr, of, xd, n, v, 0.6f, &gold, modes[mi]);
        CHECK(same3(ga.radiance, gb.radiance) && ga.distant == gb.distant && ga.lit == gb.lit);
        CHECK(modes[mi] == BN_GLOSSY_UNLOCALIZED || ga.distant > 0);
    }
    /* no distance channel: every texel a direction, the unlocalized sum */
    bn_cube_level nodist = *L16;
    nodist.distance = NULL;
    bn_glossy_resultf g0 = clusters(&nodist, fr, of, xd, n, v, 0.6f, &gold, BN_GLOSSY_AUTO);
    bn_glossy_resultf g1 = clusters(L16, fr, of, xd, n, v, 0.6f, &gold, BN_GLOSSY_UNLOCALIZED);
    CHECK(same3(g0.radiance, g1.radiance) && g0.distant == g0.lit);
    /* non-finite radiance in texels: skipped */
    a.level[0].rgb[3 * 100] = nan;
    a.level[0].rgb[3 * 200 + 1] = inf;
    a.level[0].rgb[3 * 300 + 2] = -inf;
    for (int mi = 0; mi < 4; mi++) {
        bn_glossy_resultf g = clusters(&a.level[0], fr, of, xd, n, v, 0.6f, &gold, modes[mi]);
        CHECK(g.skipped == 3 && (g.flags & BN_GLOSSY_GUARDED));
    }

    /* roughness: 0 and the alpha floor are mirrors (nothing read); clamped above 1 */
    static const float mirror[4] = {0.0f, -1.0f, 0.04f, 0.0447f};
    for (int k = 0; k < 4; k++) {
        bn_glossy_resultf g = clusters(L16, fr, of, xd, n, v, mirror[k], &gold, BN_GLOSSY_AUTO);
        CHECK(g.flags == BN_GLOSSY_MIRROR && g.lit == 0 && same3(g.radiance, bn_v3f(0, 0, 0)));
    }
    CHECK(clusters(L16, fr, of, xd, n, v, 0.045f, &gold, BN_GLOSSY_AUTO).flags == 0);
    CHECK(same3(clusters(L16, fr, of, xd, n, v, 2.0f, &gold, BN_GLOSSY_AUTO).radiance,
                clusters(L16, fr, of, xd, n, v, 1.0f, &gold, BN_GLOSSY_AUTO).radiance));
    /* the view below the shading normal: n.v clamped to MIN_NOV, finite and >= 0 */
    bn_glossy_resultf gb = clusters(L16, fr, of, xd, n, bn_neg3f(v), 0.6f, &gold, BN_GLOSSY_AUTO);
    CHECK(gb.radiance.x >= 0 && gb.radiance.y >= 0 && gb.radiance.z >= 0);
    /* not normalized n and v: normalized inside */
    CHECK(rel_err(clusters(L16, fr, of, xd, bn_scale3f(n, 7.0f), bn_scale3f(v, 0.01f), 0.6f, &gold, BN_GLOSSY_AUTO)
                      .radiance,
                  (double[3]){g1.radiance.x, g1.radiance.y, g1.radiance.z}) < 10.0);

    /* non-finite and degenerate inputs: BAD_INPUT, zero */
    const bn_vec3f bad3[5] = {{nan, 0, 0}, {0, inf, 0}, {0, 0, -inf}, {nan, nan, nan}, {inf, -inf, inf}};
    int bad = 0, flagged = 0;
    for (int k = 0; k < 5; k++) {
        bn_glossy_resultf g[4] = {clusters(L16, fr, bad3[k], xd, n, v, 0.6f, &gold, 0),
                                  clusters(L16, fr, of, bad3[k], n, v, 0.6f, &gold, 0),
                                  clusters(L16, fr, of, xd, bad3[k], v, 0.6f, &gold, 0),
                                  clusters(L16, fr, of, xd, n, bad3[k], 0.6f, &gold, 0)};
        for (int q = 0; q < 4; q++, bad++)
            flagged += g[q].flags == BN_GLOSSY_BAD_INPUT && same3(g[q].radiance, bn_v3f(0, 0, 0));
    }
    static const float badf[4] = {NAN, INFINITY, 0.0f, -1.0f};
    for (int k = 0; k < 4; k++, bad += 2) {
        flagged += clusters(L16, badf[k], of, xd, n, v, 0.6f, &gold, 0).flags == BN_GLOSSY_BAD_INPUT;
        flagged += k == 0 && clusters(L16, fr, of, xd, n, v, badf[k], &gold, 0).flags == BN_GLOSSY_BAD_INPUT;
        bad -= k != 0; /* roughness inf / 0 / -1 are not bad inputs */
    }
    flagged += clusters(L16, fr, of, xd, bn_v3f(0, 0, 0), v, 0.6f, &gold, 0).flags == BN_GLOSSY_BAD_INPUT;
    flagged += clusters(L16, fr, of, xd, n, bn_v3f(0, 0, 0), 0.6f, &gold, 0).flags == BN_GLOSSY_BAD_INPUT;
    flagged += clusters(NULL, fr, of, xd, n, v, 0.6f, &gold, 0).flags == BN_GLOSSY_BAD_INPUT;
    flagged += clusters(L16, fr, of, xd, n, v, 0.6f, NULL, 0).flags == BN_GLOSSY_BAD_INPUT;
    bad += 4;
    CHECK_MSG(flagged == bad, "%d of %d bad inputs flagged", flagged, bad);
    CHECK(clusters(L16, fr, of, xd, n, v, INFINITY, &gold, 0).flags == 0); /* clamped to 1 */
    /* huge coordinates: finite */
    clusters(L16, fr, bn_v3f(1e30f, 0, 0), bn_v3f(-1e30f, 0, 0), n, v, 0.6f, &gold, BN_GLOSSY_AUTO);
    clusters(L16, FLT_MAX, of, bn_v3f(3e38f, 3e38f, 0), n, v, 0.6f, &gold, BN_GLOSSY_DISC);
    clusters(L16, fr, of, bn_v3f(1e-38f, 0, 0), n, v, 0.6f, &gold, BN_GLOSSY_FAR_FIELD);

    /* the prefiltered path */
    const float rough[3] = {0.0f, 0.5f, 1.0f};
    bn_cube_chain sp = {0};
    CHECK(bn_cube_chain_alloc(&sp, 4, 3, 0, &e) == BN_OK);
    for (int l = 0; l < 3; l++)
        for (size_t k = 0; k < (size_t)6 * sp.level[l].size * sp.level[l].size * 3; k++)
            sp.level[l].rgb[k] = 0.25f * (float)(l + 1);
    bn_vec3f one = bn_v3f(1, 1, 1);
    CHECK(same3(bn_glossy_prefilteredf(&sp, rough, 3, bn_v3f(0, 0, 0), 0.5f, one), bn_v3f(0, 0, 0)));
    CHECK(same3(bn_glossy_prefilteredf(&sp, rough, 3, bn_v3f(nan, 0, 1), 0.5f, one), bn_v3f(0, 0, 0)));
    CHECK(same3(bn_glossy_prefilteredf(&sp, rough, 3, bn_v3f(inf, 0, 1), 0.5f, one), bn_v3f(0, 0, 0)));
    CHECK(same3(bn_glossy_prefilteredf(NULL, rough, 3, bn_v3f(0, 0, 1), 0.5f, one), bn_v3f(0, 0, 0)));
    CHECK_NEAR(bn_glossy_prefilteredf(&sp, rough, 3, bn_v3f(0, 0, 1), 0.75f, one).y, 0.625, 1e-6);
    CHECK_NEAR(bn_glossy_prefilteredf(&sp, rough, 9, bn_v3f(0, 0, 1), 1.0f, one).y, 0.75, 1e-6); /* count clamped */
    CHECK_NEAR(bn_glossy_prefilteredf(&sp, rough, 3, bn_v3f(0, 0, 1), 0.0f, bn_v3f(2, 0, 0)).x, 0.5, 1e-6);
    count3(bn_glossy_prefilteredf(&sp, rough, 3, bn_v3f(0, 0, 1), nan, one));
    count3(bn_glossy_prefilteredf(&sp, rough, 0, bn_v3f(0, 0, 1), 0.5f, one));
    count3(bn_glossy_prefilteredf(&sp, rough, -3, bn_v3f(0, 0, 1), 0.5f, one));
    count3(bn_glossy_prefilteredf(&sp, NULL, 3, bn_v3f(0, 0, 1), 0.5f, one));
    count3(bn_glossy_prefilteredf(&sp, rough, 3, bn_v3f(1e-30f, 0, 0), 0.5f, one));
    /* DFG lookups with non-finite arguments */
    static float tab[8 * 8 * 3], kar[8 * 8 * 2];
    bn_glossy_dfg_table(&gold, 8, 64, tab);
    bn_ggx_dfg_table(8, 64, kar);
    static const float args[6] = {NAN, INFINITY, -INFINITY, -1.0f, 2.0f, 1e-40f};
    for (int p = 0; p < 6; p++)
        for (int q = 0; q < 6; q++) {
            count3(bn_glossy_dfgf(tab, 8, args[p], args[q]));
            count3(bn_glossy_dfg_schlickf(kar, 8, args[p], args[q], bn_v3f(1, 0.7f, 0.3f)));
        }
    CHECK(same3(bn_glossy_dfgf(NULL, 8, 0.5f, 0.5f), bn_v3f(0, 0, 0)));
    double ed[3];
    bn_glossy_dfg_point(&gold, NAN, NAN, 16, ed);
    nonfinite += !isfinite(ed[0]) + !isfinite(ed[1]) + !isfinite(ed[2]);
    bn_glossy_dfg_point(&gold, 0.0, 0.0, 0, ed);
    nonfinite += !isfinite(ed[0]) + !isfinite(ed[1]) + !isfinite(ed[2]);
    count3(bn_glossy_fresnelf(&gold, NAN));

    printf("guards: %ld non-finite outputs\n", nonfinite);
    CHECK(nonfinite == 0);
    bn_cube_chain_free(&a);
    bn_cube_chain_free(&b);
    bn_cube_chain_free(&sp);
    bn_cube_chain_free(&c);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    (void)build_level;
    (void)in_block;
    check_helpers();
    check_furnace();
    check_dfg();
    check_guards();
    check_accuracy();
    return bn_test_report("unit_glossy");
}
