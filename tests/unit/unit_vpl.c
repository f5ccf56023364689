/* unit_vpl.c: accuracy and guards of bn_vpl (Thesis IV).
 *
 * The analytic scene of the Thesis II tests (reflect_scene.h): the box room
 * [-1, 1]^3 with the inner block, no skylight, the probe at o = PROBE. VPLs
 * lie on the room's walls and the block's five free faces (normals into the
 * room), uniformly by area, with fluxes log-uniform over three decades and a
 * colour tint, sorted by decreasing flux luminance (spec #virtualLights). The
 * room is convex, so exact visibility is "the open segment misses the block's
 * interior" (a slab test): V is exact.
 *
 * Shaded points: 192 in free space around o (0.05 to 0.6 from it, random
 * normal and view: a dynamic object), 160 on the static surfaces (x on a wall
 * or on the block), 32 at o exactly (the impostor's AT_ORIGIN case); seven
 * materials in turn (gold rational, copper f82tint, aluminium lazanyi, silver
 * conductor, a core metal, a dielectric, a half-metallic Schlick).
 *
 * Measured and printed (one table per part), each bound a regression bound
 * about 1.5 x the value measured here (the comment at each CHECK says what
 * was measured):
 *   (i)   the unshadowed sum (float) against a double reference written
 *         from the spec formula with its own GGX (Heitz's Lambda form);
 *   (ii)  WARD and ROULETTE at tau 0.01, 0.05, 0.1, 0.2, with exact
 *         visibility, against all VPLs with exact visibility: relative RMSE
 *         over points, tests per point, fraction skipped; Ward with an exact
 *         sort (double) beside the histogram, and the histogram's bins swept
 *         (BN_VPL_WARD_SHIFT, BN_VPL_WARD_BINS); Ward's error bound
 *         |error| < tau C per point (a theorem, no margin); roulette's
 *         expected test bound; the same modes end to end with impostor
 *         visibility;
 *   (iii) impostor visibility against exact visibility: wrong decisions,
 *         plain and weighted by c_j, false shadows and false lights, by
 *         cause (x, y or a part of the segment hidden from o, or a segment o
 *         sees whole), for nearest and bilinear distances, and the relative
 *         window BN_VPL_VIS_EPS swept;
 *   unbiasedness: roulette's mean over 1024 seeds against the full-visibility
 *         sum within 5 standard errors, and the same statistic shown to
 *         detect the bias of roulette without its 1/p weight.
 * Guards: a VPL at x, on x's plane, x at o, zero flux, NaN and infinite
 * inputs everywhere, clamp 0, negative, NaN, infinite, huge flux and
 * coordinates, zero normals, bad counts and NULL arrays, bad modes: every
 * output finite (counted: 0 non-finite).
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_brdf.h"
#include "bn/bn_cubemap.h"
#include "bn/bn_exr.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_reflect.h"
#include "bn/bn_vpl.h"
#include "bn_test.h"

#include "reflect_scene.h"
#include "vpl_materials.h"

enum { FACE = 64, NVPL = 512, NVPL_BIG = 2048, NFREE = 192, NWALL = 160, NORIGIN = 32 };
enum { NPTS = NFREE + NWALL + NORIGIN, NMAT = 7, NTAU = 4, NSEED = 1024, SELF_WALL_MAX = 312 };
#define CLAMP_DIST 0.1f
static const float TAUS[NTAU] = {0.01f, 0.05f, 0.1f, 0.2f};

/* ---- materials ---- */

static bn_vpl_material MATS[NMAT];
static const char *MAT_NAME[NMAT] = {"Au rational", "Cu f82tint", "Al lazanyi", "Ag conductor",
                                     "core metal",  "dielectric", "half metal"};

/* F0 and fitted parameters from docs/fresnel.md and spec/BURNISH_metals/examples/fresnel_models.gltf;
 * silver's n, k near 630/532/465 nm (pbrt-v4's Ag). */
static void init_materials(void) { vpl_materials_init(MATS); }

/* ---- an independent double reference of c_j (spec formula, Heitz's G2) ---- */

static double ref_lambda(double mu, double a)
{
    double t2 = (1.0 - mu * mu) / (mu * mu);
    return 0.5 * (-1.0 + sqrt(1.0 + a * a * t2));
}

static double ref_fresnel(const bn_vpl_material *m, int c, double mu)
{
    const float *f0 = &m->f0.x, *fa = &m->fa.x, *fb = &m->fb.x, *base = &m->base_color.x;
    switch (m->fresnel) {
    case BN_VPL_FRESNEL_SCHLICK: return bn_fresnel_schlick_d(f0[c], mu);
    case BN_VPL_FRESNEL_LAZANYI: return bn_fresnel_lazanyi_d(f0[c], fa[c], fb[c], mu);
    case BN_VPL_FRESNEL_F82TINT: return bn_fresnel_f82tint_d(f0[c], fa[c], mu);
    case BN_VPL_FRESNEL_RATIONAL: return bn_fresnel_rational_d(f0[c], fa[c], fb[c], mu);
    case BN_VPL_FRESNEL_CONDUCTOR: return bn_fresnel_conductor_d(f0[c], fa[c], mu);
    default: return bn_fresnel_schlick_d(base[c], mu);
    }
}

/* c_j in double: f_r Phi / pi cos_y cos_x / max(d^2, clamp^2), with
 * D = a^2 / (pi (nh^2 (a^2 - 1) + 1)^2) and G2 = 1 / (1 + Lambda_v + Lambda_l). */
static bn_vec3d ref_contrib(const bn_vpl_material *m, double clamp, bn_vec3d x, bn_vec3d n, bn_vec3d v, bn_vec3d y,
                            bn_vec3d ny, bn_vec3d phi)
{
    bn_vec3d s = bn_sub3d(x, y), out = {0, 0, 0};
    double d2 = bn_dot3d(s, s);
    if (!(d2 > 0))
        return out;
    bn_vec3d w = bn_scale3d(s, 1.0 / sqrt(d2)), l = bn_neg3d(w);
    double cy = bn_dot3d(ny, w), cx = bn_dot3d(n, l);
    if (!(cy > 0 && cx > 0))
        return out;
    double G = cy * cx / fmax(d2, clamp * clamp);
    double r = fmin(fmax(m->roughness, 0.0), 1.0), a = fmax(r * r, BN_GGX_MIN_ALPHA);
    bn_vec3d h = bn_norm3d(bn_add3d(v, l));
    double nov = bn_dot3d(n, v), nol = cx, noh = bn_dot3d(n, h), voh = bn_dot3d(v, h);
    double D = 0, Vis = 0;
    if (noh > 0) {
        double t = noh * noh * (a * a - 1.0) + 1.0;
        D = a * a / (BN_PI * t * t);
    }
    if (nov > 0 && nol > 0)
        Vis = 1.0 / (1.0 + ref_lambda(nov, a) + ref_lambda(nol, a)) / (4.0 * nov * nol);
    double Fd = 0.04 + 0.96 * pow(1.0 - voh, 5.0);
    double mm = m->metallic;
    const float *base = &m->base_color.x;
    double o[3];
    const double *ph = &phi.x;
    for (int c = 0; c < 3; c++) {
        double f = (1 - mm) * ((1 - Fd) * base[c] / BN_PI + Fd * D * Vis) + mm * ref_fresnel(m, c, voh) * D * Vis;
        o[c] = f * ph[c] / BN_PI * G;
    }
    return bn_v3d(o[0], o[1], o[2]);
}

static double lumd(bn_vec3d c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }
static double lumf(bn_vec3f c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

/* ---- scene sampling ---- */

static const scene SC = {1, 0};

/* Surfaces that VPLs and wall points lie on: the six walls, the block's five free faces. */
typedef struct surf {
    int axis;      /* normal axis */
    double pos;    /* plane coordinate */
    double sign;   /* normal direction along axis */
    double lo[3], hi[3];
} surf;

static int make_surfs(surf *s)
{
    int k = 0;
    for (int a = 0; a < 3; a++)
        for (int sg = 0; sg < 2; sg++) {
            surf w = {a, sg ? 1.0 : -1.0, sg ? -1.0 : 1.0, {-1, -1, -1}, {1, 1, 1}};
            s[k++] = w;
        }
    for (int a = 0; a < 3; a++)
        for (int sg = 0; sg < 2; sg++) {
            if (a == 1 && sg == 0)
                continue; /* the bottom face rests on the floor */
            surf b = {a, sg ? BLOCK_MAX[a] : BLOCK_MIN[a], sg ? 1.0 : -1.0, {0, 0, 0}, {0, 0, 0}};
            for (int i = 0; i < 3; i++)
                b.lo[i] = BLOCK_MIN[i], b.hi[i] = BLOCK_MAX[i];
            s[k++] = b;
        }
    return k;
}

static double surf_area(const surf *s)
{
    double a = 1;
    for (int i = 0; i < 3; i++)
        if (i != s->axis)
            a *= s->hi[i] - s->lo[i];
    return a;
}

/* A uniform point of the static surfaces (floor points under the block rejected). */
static void sample_surface(bn_test_rng *rng, const surf *S, int ns, bn_vec3d *p, bn_vec3d *nrm)
{
    double tot = 0;
    for (int i = 0; i < ns; i++)
        tot += surf_area(&S[i]);
    for (;;) {
        double u = bn_test_uniform(rng) * tot;
        int k = 0;
        while (k < ns - 1 && u >= surf_area(&S[k]))
            u -= surf_area(&S[k]), k++;
        double c[3], nn[3] = {0, 0, 0};
        for (int i = 0; i < 3; i++)
            c[i] = S[k].lo[i] + (S[k].hi[i] - S[k].lo[i]) * bn_test_uniform(rng);
        c[S[k].axis] = S[k].pos;
        nn[S[k].axis] = S[k].sign;
        *p = bn_v3d(c[0], c[1], c[2]);
        *nrm = bn_v3d(nn[0], nn[1], nn[2]);
        /* a room point inside the block's footprint or behind its faces is not a free surface */
        int inside = c[0] > BLOCK_MIN[0] && c[0] < BLOCK_MAX[0] && c[1] >= BLOCK_MIN[1] && c[1] < BLOCK_MAX[1] &&
                     c[2] > BLOCK_MIN[2] && c[2] < BLOCK_MAX[2];
        if (!inside)
            return;
    }
}

typedef struct vplset {
    int n;
    float *pos, *nrm, *flux;
    bn_vpl_set set;
} vplset;

static int cmp_desc(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? 1 : (x > y ? -1 : 0);
}

static void make_vpls(vplset *V, int n, unsigned long long seed)
{
    surf S[12];
    int ns = make_surfs(S);
    bn_test_rng rng = {seed};
    V->n = n;
    V->pos = malloc(sizeof(float) * 3 * (size_t)n);
    V->nrm = malloc(sizeof(float) * 3 * (size_t)n);
    V->flux = malloc(sizeof(float) * 3 * (size_t)n);
    double *rec = malloc(sizeof(double) * 10 * (size_t)n); /* lum, p, n, flux */
    for (int j = 0; j < n; j++) {
        bn_vec3d p, nn;
        sample_surface(&rng, S, ns, &p, &nn);
        double mag = pow(10.0, -3.0 * bn_test_uniform(&rng)); /* 1e-3 .. 1 */
        double t[3];
        for (int c = 0; c < 3; c++)
            t[c] = mag * (0.6 + 0.4 * bn_test_uniform(&rng));
        double *r = rec + 10 * j;
        r[0] = 0.2126 * (float)t[0] + 0.7152 * (float)t[1] + 0.0722 * (float)t[2];
        r[1] = p.x, r[2] = p.y, r[3] = p.z, r[4] = nn.x, r[5] = nn.y, r[6] = nn.z, r[7] = t[0], r[8] = t[1], r[9] = t[2];
    }
    qsort(rec, (size_t)n, sizeof(double) * 10, cmp_desc); /* decreasing flux luminance (spec) */
    for (int j = 0; j < n; j++)
        for (int c = 0; c < 3; c++) {
            V->pos[3 * j + c] = (float)rec[10 * j + 1 + c];
            V->nrm[3 * j + c] = (float)rec[10 * j + 4 + c];
            V->flux[3 * j + c] = (float)rec[10 * j + 7 + c];
        }
    free(rec);
    V->set.position = V->pos, V->set.normal = V->nrm, V->set.flux = V->flux;
    V->set.count = n;
    V->set.clamp_dist = CLAMP_DIST;
}

static void free_vpls(vplset *V)
{
    free(V->pos);
    free(V->nrm);
    free(V->flux);
}

static bn_vec3f vpl_y(const vplset *V, int j) { return bn_v3f(V->pos[3 * j], V->pos[3 * j + 1], V->pos[3 * j + 2]); }
static bn_vec3f vpl_n(const vplset *V, int j) { return bn_v3f(V->nrm[3 * j], V->nrm[3 * j + 1], V->nrm[3 * j + 2]); }
static bn_vec3f vpl_phi(const vplset *V, int j) { return bn_v3f(V->flux[3 * j], V->flux[3 * j + 1], V->flux[3 * j + 2]); }

typedef struct point {
    bn_vec3f x, n, v;
    int mat, cls; /* cls 0 free, 1 wall, 2 at o */
} point;

static bn_vec3d hemi_dir(bn_test_rng *rng, bn_vec3d n)
{
    bn_vec3d d = rand_dir(rng);
    return bn_dot3d(d, n) < 0 ? bn_neg3d(d) : d;
}

static void make_points(point *P)
{
    surf S[12];
    int ns = make_surfs(S);
    bn_test_rng rng = {0x5eedf00dull};
    for (int i = 0; i < NPTS; i++) {
        bn_vec3d x, n;
        int cls = i < NFREE ? 0 : (i < NFREE + NWALL ? 1 : 2);
        if (cls == 0) {
            do {
                x = bn_madd3d(PROBE, rand_dir(&rng), 0.05 + 0.55 * bn_test_uniform(&rng));
            } while (in_block(x) || fabs(x.x) > 0.98 || fabs(x.y) > 0.98 || fabs(x.z) > 0.98);
            n = rand_dir(&rng);
        } else if (cls == 1) {
            sample_surface(&rng, S, ns, &x, &n);
        } else {
            x = PROBE;
            n = rand_dir(&rng);
        }
        bn_vec3d v = hemi_dir(&rng, n);
        P[i].x = bn_v3d_to_f(x), P[i].n = bn_v3d_to_f(n), P[i].v = bn_v3d_to_f(v);
        P[i].mat = i % NMAT;
        P[i].cls = cls;
    }
}

/* ---- exact visibility ---- */

/* Does the open segment a -> b cross the block's interior? (slab test) */
static int seg_hits_block(bn_vec3d a, bn_vec3d b)
{
    bn_vec3d d = bn_sub3d(b, a);
    double lo = 0, hi = 1;
    const double *pa = &a.x, *pd = &d.x;
    for (int i = 0; i < 3; i++) {
        if (fabs(pd[i]) < 1e-300) {
            if (!(pa[i] > BLOCK_MIN[i] && pa[i] < BLOCK_MAX[i]))
                return 0;
            continue;
        }
        double t0 = (BLOCK_MIN[i] - pa[i]) / pd[i], t1 = (BLOCK_MAX[i] - pa[i]) / pd[i];
        if (t0 > t1) {
            double s = t0;
            t0 = t1, t1 = s;
        }
        lo = fmax(lo, t0);
        hi = fmin(hi, t1);
    }
    return lo < hi - 1e-9;
}

static int exact_visible(bn_vec3f x, bn_vec3f y) { return !seg_hits_block(bn_v3f_to_d(x), bn_v3f_to_d(y)); }

/* Is the point p hidden from o (something between)? */
static int hidden_from_o(bn_vec3d p) { return seg_hits_block(PROBE, p); }

/* Does some part of the segment x -> y lie hidden from o? (64 samples) */
static int seg_partly_hidden(bn_vec3d x, bn_vec3d y)
{
    for (int k = 1; k < 64; k++)
        if (hidden_from_o(bn_madd3d(x, bn_sub3d(y, x), k / 64.0)))
            return 1;
    return 0;
}

/* ---- per point data ---- */

typedef struct pdata {
    double *c;   /* [NPTS * n] luminance of the double reference c_j */
    bn_vec3d *crgb;
    unsigned char *V; /* exact visibility */
    double *ref_full, *ref_unsh, *C; /* luminance per point */
} pdata;

static void compute_refs(const vplset *V, const point *P, pdata *D)
{
    size_t n = (size_t)V->n;
    D->c = calloc(NPTS * n, sizeof(double));
    D->crgb = calloc(NPTS * n, sizeof(bn_vec3d));
    D->V = calloc(NPTS * n, 1);
    D->ref_full = calloc(NPTS, sizeof(double));
    D->ref_unsh = calloc(NPTS, sizeof(double));
    D->C = calloc(NPTS, sizeof(double));
    for (int p = 0; p < NPTS; p++) {
        bn_vec3d x = bn_v3f_to_d(P[p].x), nn = bn_norm3d(bn_v3f_to_d(P[p].n)), v = bn_norm3d(bn_v3f_to_d(P[p].v));
        for (size_t j = 0; j < n; j++) {
            bn_vec3d c = ref_contrib(&MATS[P[p].mat], CLAMP_DIST, x, nn, v, bn_v3f_to_d(vpl_y(V, (int)j)),
                                     bn_v3f_to_d(vpl_n(V, (int)j)), bn_v3f_to_d(vpl_phi(V, (int)j)));
            size_t k = (size_t)p * n + j;
            D->crgb[k] = c;
            D->c[k] = lumd(c);
            D->V[k] = (unsigned char)exact_visible(P[p].x, vpl_y(V, (int)j));
            D->ref_unsh[p] += D->c[k];
            D->ref_full[p] += D->V[k] ? D->c[k] : 0.0;
        }
        D->C[p] = D->ref_unsh[p];
    }
}

static void free_refs(pdata *D)
{
    free(D->c);
    free(D->crgb);
    free(D->V);
    free(D->ref_full);
    free(D->ref_unsh);
    free(D->C);
}

/* The visibility callback of the exact table; it also sums the tested c_j V
 * without weight (the biased "roulette without 1/p" of the power check). */
typedef struct table_vis {
    const unsigned char *V;
    const double *c;
    double unweighted;
} table_vis;

static int table_visible(void *user, int j, bn_vec3f x, bn_vec3f y, int *fetches)
{
    (void)x, (void)y, (void)fetches;
    table_vis *t = user;
    if (t->V[j])
        t->unweighted += t->c[j];
    return t->V[j];
}

static double rel_rmse(const double *est, const double *ref, int n)
{
    double num = 0, den = 0;
    for (int i = 0; i < n; i++)
        num += (est[i] - ref[i]) * (est[i] - ref[i]), den += ref[i] * ref[i];
    return den > 0 ? sqrt(num / den) : 0;
}

/* ---- (0) analytic anchors, hash ---- */

static void check_anchor(void)
{
    /* A VPL at height h straight above x, facing down; v = n: h = n, mu = 1,
     * D(1) = 1 / (pi a^2), V(1, 1) = 1/4, F_B(1) = F0:
     * c = f Phi / pi / max(h^2, clamp^2),
     * f = (1 - m)(0.96 base / pi + 0.04 / (4 pi a^2)) + m F0 / (4 pi a^2). */
    int worst_f = 0;
    double err_d = 0, err_f = 0;
    for (int mi = 0; mi < NMAT; mi++)
        for (int hi = 0; hi < 2; hi++) {
            const bn_vpl_material *m = &MATS[mi];
            double h = hi ? 0.05 : 0.7, a = fmax((double)m->roughness * m->roughness, BN_GGX_MIN_ALPHA);
            bn_vec3d x = {0.1, -0.2, 0.3}, n = {0, 1, 0}, y = {0.1, -0.2 + h, 0.3}, ny = {0, -1, 0}, phi = {0.5, 0.7, 0.9};
            double g = 1.0 / fmax(h * h, (double)CLAMP_DIST * CLAMP_DIST);
            bn_vec3d cd = bn_vpl_contrib(m, CLAMP_DIST, x, n, n, y, ny, phi);
            bn_vec3f cf = bn_vpl_contribf(m, CLAMP_DIST, bn_v3d_to_f(x), bn_v3d_to_f(n), bn_v3d_to_f(n), bn_v3d_to_f(y),
                                          bn_v3d_to_f(ny), bn_v3d_to_f(phi));
            const float *f0 = &m->f0.x, *fa = &m->fa.x, *base = &m->base_color.x;
            const double *ph = &phi.x, *pd = &cd.x;
            const float *pf = &cf.x;
            for (int c = 0; c < 3; c++) {
                double F0 = m->fresnel == BN_VPL_FRESNEL_CORE ? base[c]
                            : m->fresnel == BN_VPL_FRESNEL_CONDUCTOR ? bn_fresnel_f0_d(f0[c], fa[c])
                                                                      : f0[c];
                double spec = 1.0 / (4.0 * BN_PI * a * a);
                double f = (1 - m->metallic) * (0.96 * base[c] / BN_PI + 0.04 * spec) + m->metallic * F0 * spec;
                double want = f * ph[c] / BN_PI * g;
                double ed = fabs(pd[c] - want) / want, ef = fabs(pf[c] - want) / want;
                err_d = fmax(err_d, ed);
                if (ef > err_f)
                    err_f = ef, worst_f = mi;
            }
        }
    printf("anchor (VPL above x, v = n): double rel err %.2g, float %.2g (worst %s)\n", err_d, err_f,
           MAT_NAME[worst_f]);
    CHECK_MSG(err_d < 1e-12, "double contribution off the closed form: %.3g", err_d);
    /* measured 1.07e-6 (float rounding of the Fresnel and GGX products); 1.6e-6 */
    CHECK_MSG(err_f < 1.6e-6, "float contribution off the closed form: %.3g", err_f);

    /* BN_VPL_LOBES_DIFFUSE: the diffuse lobe alone, (1 - m)(1 - F_d(v.h)) base / pi
     * (same anchor, v.h = 1: 0.96); with every lobe the sum is larger by the
     * specular lobes (> 0) */
    double err_ld = 0, err_lf = 0;
    for (int mi = 0; mi < NMAT; mi++) {
        bn_vpl_material m = MATS[mi];
        m.lobes = BN_VPL_LOBES_DIFFUSE;
        double h = 0.7, g = 1.0 / (h * h);
        bn_vec3d x = {0.1, -0.2, 0.3}, n = {0, 1, 0}, y = {0.1, -0.2 + h, 0.3}, ny = {0, -1, 0}, phi = {0.5, 0.7, 0.9};
        bn_vec3d cd = bn_vpl_contrib(&m, CLAMP_DIST, x, n, n, y, ny, phi);
        bn_vec3f cf = bn_vpl_contribf(&m, CLAMP_DIST, bn_v3d_to_f(x), bn_v3d_to_f(n), bn_v3d_to_f(n), bn_v3d_to_f(y),
                                      bn_v3d_to_f(ny), bn_v3d_to_f(phi));
        bn_vec3f ca = bn_vpl_contribf(&MATS[mi], CLAMP_DIST, bn_v3d_to_f(x), bn_v3d_to_f(n), bn_v3d_to_f(n),
                                      bn_v3d_to_f(y), bn_v3d_to_f(ny), bn_v3d_to_f(phi));
        const float *base = &m.base_color.x, *pf = &cf.x, *pa = &ca.x;
        const double *ph = &phi.x, *pd = &cd.x;
        for (int c = 0; c < 3; c++) {
            double want = (1 - m.metallic) * 0.96 * base[c] / BN_PI * ph[c] / BN_PI * g;
            if (want == 0.0) { /* a metal (m = 1): no diffuse lobe at all */
                CHECK(pd[c] == 0.0 && pf[c] == 0.0f);
            } else {
                err_ld = fmax(err_ld, fabs(pd[c] - want) / want);
                err_lf = fmax(err_lf, fabs(pf[c] - want) / want);
            }
            CHECK(pa[c] > pf[c]);
        }
    }
    printf("diffuse lobe only: double rel err %.2g, float %.2g\n", err_ld, err_lf);
    CHECK_MSG(err_ld < 1e-12, "double diffuse lobe off the closed form: %.3g", err_ld);
    CHECK_MSG(err_lf < 1.6e-6, "float diffuse lobe off the closed form: %.3g", err_lf); /* as above */

    /* below the clamp distance the geometry term is flat: c(h = 0.05) = c(h = 0.02) */
    bn_vec3f x = {0, 0, 0}, n = {0, 1, 0}, ny = {0, -1, 0}, phi = {1, 1, 1};
    bn_vec3f c1 = bn_vpl_contribf(&MATS[5], CLAMP_DIST, x, n, n, bn_v3f(0, 0.05f, 0), ny, phi);
    bn_vec3f c2 = bn_vpl_contribf(&MATS[5], CLAMP_DIST, x, n, n, bn_v3f(0, 0.02f, 0), ny, phi);
    CHECK_NEAR(c1.y, c2.y, 1e-6 * c1.y);
    /* the spec's orientation: a VPL facing away, or behind x, gives 0 */
    CHECK(lumf(bn_vpl_contribf(&MATS[5], CLAMP_DIST, x, n, n, bn_v3f(0, 0.5f, 0), n, phi)) == 0);
    CHECK(lumf(bn_vpl_contribf(&MATS[5], CLAMP_DIST, x, n, n, bn_v3f(0, -0.5f, 0), n, phi)) == 0);
}

static void check_hash(void)
{
    /* uniformity: chi-square over 64 bins, along j for one seed and along seeds for one j */
    enum { NB = 64, NS = 65536 };
    double chi[2] = {0, 0};
    for (int mode = 0; mode < 2; mode++) {
        long h[NB] = {0};
        for (uint32_t i = 0; i < NS; i++) {
            float u = mode ? bn_vpl_uniformf(i, 17u) : bn_vpl_uniformf(12345u, i);
            CHECK(u >= 0.0f && u < 1.0f);
            h[(int)(u * NB)]++;
        }
        for (int b = 0; b < NB; b++) {
            double e = (double)NS / NB;
            chi[mode] += (h[b] - e) * (h[b] - e) / e;
        }
    }
    /* neighbouring seeds (adjacent pixels) and neighbouring j: correlation */
    double sxy = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
    for (uint32_t i = 0; i < NS; i++) {
        double a = bn_vpl_uniformf(i, i & 255u), b = bn_vpl_uniformf(i + 1u, i & 255u);
        sx += a, sy += b, sxy += a * b, sxx += a * a, syy += b * b;
    }
    double cov = sxy / NS - sx / NS * sy / NS, corr = cov / sqrt((sxx / NS - sx / NS * sx / NS) * (syy / NS - sy / NS * sy / NS));
    printf("hash: chi2(63 dof) along j %.1f, along seeds %.1f; corr(seed, seed + 1) %.4f\n", chi[0], chi[1], corr);
    /* chi2 with 63 dof: p = 1e-4 at 110.6 */
    CHECK_MSG(chi[0] < 110.6 && chi[1] < 110.6, "hash not uniform: %.1f %.1f", chi[0], chi[1]);
    /* |corr| of 65536 independent pairs: sd 0.0039; 5 sd */
    CHECK_MSG(fabs(corr) < 0.02, "neighbouring seeds correlated: %.4f", corr);
    /* the top 24 bits times 2^-24, exactly */
    CHECK(bn_vpl_uniformf(7u, 9u) == (float)(bn_vpl_hash(7u, 9u) >> 8) / 16777216.0f);
}

/* ---- (i) unshadowed ---- */

static void check_unshadowed(const vplset *V, const point *P, const pdata *D)
{
    double worst = 0, mean = 0, worst_c = 0;
    int worst_p = 0, nc = 0;
    for (int p = 0; p < NPTS; p++) {
        bn_vpl_resultf r = bn_vpl_shade_customf(&V->set, NULL, NULL, NULL, &MATS[P[p].mat], P[p].x, P[p].n, P[p].v,
                                                BN_VPL_UNSHADOWED, 0.1f, 0);
        bn_vec3d ref = {0, 0, 0};
        for (int j = 0; j < V->n; j++)
            ref = bn_add3d(ref, D->crgb[(size_t)p * V->n + j]);
        double scale = fmax(ref.x, fmax(ref.y, ref.z));
        double e = fmax(fabs(r.radiance.x - ref.x), fmax(fabs(r.radiance.y - ref.y), fabs(r.radiance.z - ref.z))) / scale;
        CHECK(r.tested == 0 && r.skipped == r.contributing);
        mean += e / NPTS;
        if (e > worst)
            worst = e, worst_p = p;
        /* single contributions that matter (>= 1e-4 of C) */
        for (int j = 0; j < V->n; j++) {
            double cr = D->c[(size_t)p * V->n + j];
            if (!(cr >= 1e-4 * D->C[p]))
                continue;
            bn_vec3f cf = bn_vpl_contribf(&MATS[P[p].mat], CLAMP_DIST, P[p].x, bn_norm3f(P[p].n), bn_norm3f(P[p].v),
                                          vpl_y(V, j), vpl_n(V, j), vpl_phi(V, j));
            bn_vec3d crd = D->crgb[(size_t)p * V->n + j];
            double sc = fmax(crd.x, fmax(crd.y, crd.z));
            double ec = fmax(fabs(cf.x - crd.x), fmax(fabs(cf.y - crd.y), fabs(cf.z - crd.z))) / sc;
            worst_c = fmax(worst_c, ec);
            nc++;
        }
    }
    printf("(i) unshadowed sum, float vs double reference, %d points x %d VPLs: rel error mean %.2g, max %.2g "
           "(point %d, %s); single c_j >= 1e-4 C (%d): max %.2g\n",
           NPTS, V->n, mean, worst, worst_p, MAT_NAME[P[worst_p].mat], nc, worst_c);
    /* measured: mean 3.1e-6, max 1.07e-4, and single contributions 1.4e-4, all at the aluminium points
     * (roughness 0.25, alpha 0.0625): GGX D's float conditioning near n.h = 1, where
     * n.h^2 (alpha^2 - 1) + 1 cancels down to alpha^2 (shaders/README.md, "Float conditioning");
     * bounds 1.6e-4 and 2.1e-4 */
    CHECK_MSG(worst < 1.6e-4, "unshadowed sum off the double reference: %.3g", worst);
    CHECK_MSG(worst_c < 2.1e-4, "a single contribution off the double reference: %.3g", worst_c);
}

/* ---- (ii) priority schemes ---- */

/* Ward with an exact sort (double): tests in decreasing c_j while C - T >= tau T. */
static double ward_sorted(const pdata *D, int n, int p, double tau, int *tests)
{
    double *cs = malloc(sizeof(double) * 2 * (size_t)n);
    int m = 0;
    for (int j = 0; j < n; j++) {
        double c = D->c[(size_t)p * n + j];
        if (c >= FLT_MIN)
            cs[2 * m] = c, cs[2 * m + 1] = D->V[(size_t)p * n + j], m++;
    }
    qsort(cs, (size_t)m, sizeof(double) * 2, cmp_desc);
    double C = 0, T = 0, pass = 0, rest = 0;
    for (int k = 0; k < m; k++)
        C += cs[2 * k];
    int t = 0;
    for (int k = 0; k < m; k++) {
        if (tau > 0 && C - T < tau * T) {
            rest += cs[2 * k];
            continue;
        }
        T += cs[2 * k];
        pass += cs[2 * k + 1] * cs[2 * k];
        t++;
    }
    free(cs);
    *tests = t;
    return pass + (T > 0 ? fmin(pass / T, 1.0) : 0) * rest;
}

typedef struct scheme_stats {
    double rmse, tests, skipped_frac, mean_rel;
    double rmse_cls[3]; /* free space, walls, at o */
} scheme_stats;

static scheme_stats run_scheme(const vplset *V, const point *P, const pdata *D, int mode, float tau,
                               const bn_vpl_options *opt, int impostor, const bn_reflect_sampler *dist,
                               const bn_vpl_probe *probe, double *bound_viol)
{
    double *est = malloc(sizeof(double) * NPTS), *ec = malloc(sizeof(double) * NPTS), *rc = malloc(sizeof(double) * NPTS);
    long tests = 0, skipped = 0, active = 0;
    double mrel = 0;
    for (int p = 0; p < NPTS; p++) {
        bn_vpl_resultf r;
        if (impostor) {
            r = bn_vpl_shadef(&V->set, dist, probe, &MATS[P[p].mat], P[p].x, P[p].n, P[p].v, mode, tau, (uint32_t)p);
        } else {
            table_vis tv = {D->V + (size_t)p * V->n, D->c + (size_t)p * V->n, 0};
            r = bn_vpl_shade_customf(&V->set, table_visible, &tv, opt, &MATS[P[p].mat], P[p].x, P[p].n, P[p].v, mode,
                                     tau, (uint32_t)p);
        }
        est[p] = lumf(r.radiance);
        tests += r.tested, skipped += r.skipped, active += r.contributing;
        if (D->ref_full[p] > 0)
            mrel += fabs(est[p] - D->ref_full[p]) / D->ref_full[p] / NPTS;
        if (bound_viol && mode == BN_VPL_WARD) {
            /* Ward's bound: |error| <= untested rest < tau T <= tau C (plus float rounding) */
            double viol = fabs(est[p] - D->ref_full[p]) / (tau * D->C[p] + 1e-4 * D->C[p] + 1e-30);
            *bound_viol = fmax(*bound_viol, viol);
        }
    }
    scheme_stats s;
    s.rmse = rel_rmse(est, D->ref_full, NPTS);
    for (int c = 0; c < 3; c++) {
        int m = 0;
        for (int p = 0; p < NPTS; p++)
            if (P[p].cls == c)
                ec[m] = est[p], rc[m] = D->ref_full[p], m++;
        s.rmse_cls[c] = rel_rmse(ec, rc, m);
    }
    s.tests = (double)tests / NPTS;
    s.skipped_frac = active > 0 ? (double)skipped / (double)active : 0;
    s.mean_rel = mrel;
    free(est);
    free(ec);
    free(rc);
    return s;
}

static double sorted_tests_mean(const vplset *V, const pdata *D, float tau, double *rmse)
{
    double *es = malloc(sizeof(double) * NPTS), t_mean = 0;
    for (int p = 0; p < NPTS; p++) {
        int t;
        es[p] = ward_sorted(D, V->n, p, tau, &t);
        t_mean += (double)t / NPTS;
    }
    if (rmse)
        *rmse = rel_rmse(es, D->ref_full, NPTS);
    free(es);
    return t_mean;
}

static void print_row(const char *name, double tau, scheme_stats s, const scheme_stats *imp)
{
    if (tau >= 0)
        printf("  %-18s %5.2f | %8.4f %8.4f %8.1f %6.1f%% |", name, tau, s.rmse, s.mean_rel, s.tests,
               100 * s.skipped_frac);
    else
        printf("  %-18s %5s | %8.4f %8.4f %8.1f %6.1f%% |", name, "-", s.rmse, s.mean_rel, s.tests,
               100 * s.skipped_frac);
    if (imp)
        printf(" %8.4f %8.4f %8.4f %8.1f", imp->rmse_cls[0], imp->rmse_cls[1], imp->rmse_cls[2], imp->tests);
    printf("\n");
}

static void check_schemes(const vplset *V, const point *P, const pdata *D, const bn_reflect_sampler *dist,
                          const bn_vpl_probe *probe, int big)
{
    /* regression bounds (512 VPLs), 1.5 x the measured values (in the comment at their CHECKs) */
    static const double ward_rmse_max[NTAU] = {0.0011, 0.0044, 0.0086, 0.015};
    static const double rr_rmse_max[NTAU] = {0.044, 0.155, 0.25, 0.39};
    static const double ward_tests_max[NTAU] = {220, 130, 94, 63};
    static const double rr_tests_max[NTAU] = {71, 22, 12.3, 6.8};
    double active = 0;
    scheme_stats unsh = run_scheme(V, P, D, BN_VPL_UNSHADOWED, 0, NULL, 0, NULL, NULL, NULL);
    for (int p = 0; p < NPTS; p++)
        for (int j = 0; j < V->n; j++)
            active += D->c[(size_t)p * V->n + j] >= FLT_MIN;
    active /= NPTS;
    printf("\n(ii) priority visibility, %d VPLs (clamp %.2g m), %d points: %.1f active VPLs per point\n", V->n,
           (double)CLAMP_DIST, NPTS, active);
    printf("  relRMSE = sqrt(sum (est - ref)^2 / sum ref^2) of the luminance over the points; ref = all VPLs, exact V\n");
    printf("  %-18s %5s | %8s %8s %8s %7s |", "mode", "tau", "relRMSE", "mean rel", "tests/pt", "skipped");
    if (!big)
        printf(" impostor V (bilinear 64^2, %d-%d/%d, eps %.2g): relRMSE free / walls / at o, tests/pt",
               probe->lin_min, probe->lin_max, probe->secant_steps, BN_VPL_VIS_EPS);
    printf("\n");
    scheme_stats unshi = unsh;
    print_row("unshadowed", -1, unsh, big ? NULL : &unshi);
    scheme_stats full = run_scheme(V, P, D, BN_VPL_FULL, 0, NULL, 0, NULL, NULL, NULL);
    scheme_stats fulli = big ? full : run_scheme(V, P, D, BN_VPL_FULL, 0, NULL, 1, dist, probe, NULL);
    print_row("full", -1, full, big ? NULL : &fulli);
    /* measured 3.1e-5 (512 VPLs) and 2.0e-5 (2048): the float sums against the double reference, as in (i) */
    CHECK_MSG(full.rmse < 5e-5, "full visibility off the reference: %.3g", full.rmse);
    for (int k = 0; k < NTAU; k++) {
        float tau = TAUS[k];
        double viol = 0, sorted_rmse = 0;
        scheme_stats w = run_scheme(V, P, D, BN_VPL_WARD, tau, NULL, 0, NULL, NULL, &viol);
        scheme_stats r = run_scheme(V, P, D, BN_VPL_ROULETTE, tau, NULL, 0, NULL, NULL, NULL);
        scheme_stats wi = big ? w : run_scheme(V, P, D, BN_VPL_WARD, tau, NULL, 1, dist, probe, NULL);
        scheme_stats ri = big ? r : run_scheme(V, P, D, BN_VPL_ROULETTE, tau, NULL, 1, dist, probe, NULL);
        double tests_sorted = sorted_tests_mean(V, D, tau, &sorted_rmse);
        print_row("ward (histogram)", tau, w, big ? NULL : &wi);
        printf("  %-18s %5.2f | %8.4f %8s %8.1f %7s |\n", "ward (exact sort)", (double)tau, sorted_rmse, "",
               tests_sorted, "");
        print_row("russian roulette", tau, r, big ? NULL : &ri);
        /* Ward's bound is a theorem: no margin beyond float rounding (1e-4 C, as (i)) */
        CHECK_MSG(viol <= 1.0, "tau %.2f: Ward's error above tau C at some point (x %.3g)", (double)tau, viol);
        /* the histogram tests at least what the exact order tests (its rule is Ward's, the order coarser);
         * measured at most 1.007 x the sorted order (512 and 2048 VPLs); bound 1.05 x */
        CHECK_MSG(w.tests >= tests_sorted - 1e-9 && w.tests < 1.05 * tests_sorted,
                  "tau %.2f: histogram Ward %.2f tests vs sorted %.2f", (double)tau, w.tests, tests_sorted);
        if (!big) {
            /* measured (512 VPLs): Ward rel RMSE 0.0007 / 0.0029 / 0.0057 / 0.0100, tests 147.2 / 86.3 / 62.5 /
             * 41.9; roulette 0.029 / 0.103 / 0.165 / 0.26, tests 47.4 / 14.9 / 8.2 / 4.5 (of 307.8 active) */
            CHECK_MSG(w.rmse < ward_rmse_max[k], "tau %.2f: Ward rel RMSE %.4f", (double)tau, w.rmse);
            CHECK_MSG(r.rmse < rr_rmse_max[k], "tau %.2f: roulette rel RMSE %.4f", (double)tau, r.rmse);
            CHECK_MSG(w.tests < ward_tests_max[k], "tau %.2f: Ward tests %.1f", (double)tau, w.tests);
            CHECK_MSG(r.tests < rr_tests_max[k], "tau %.2f: roulette tests %.1f", (double)tau, r.tests);
        }
    }
    if (!big) {
        /* impostor visibility near the probe (free space: the dynamic objects it serves) and at o, full
         * visibility: measured rel RMSE 0.0046 and 0.0012, against 0.078 and 0.019 unshadowed; the walls
         * (0.27 against 0.28) are left unbounded: they are not what a probe shades (see (iii)) */
        CHECK_MSG(fulli.rmse_cls[0] < 0.0069 && fulli.rmse_cls[2] < 0.0018,
                  "impostor visibility near o: rel RMSE %.4f, at o %.4f", fulli.rmse_cls[0], fulli.rmse_cls[2]);
        CHECK_MSG(fulli.rmse_cls[0] < 0.1 * unsh.rmse_cls[0], "impostor visibility no better than none near o");
    }

    /* the histogram's bins: tests per point (ratio to the sorted order) and rel RMSE */
    printf("\n  Ward histogram bins (%d VPLs, exact visibility): tests/pt (x the sorted order's), rel RMSE\n", V->n);
    static const int sweep[9][2] = {{23, 16}, {23, 32}, {23, 64}, {22, 16}, {22, 32}, {22, 64}, {21, 16}, {21, 32}, {21, 64}};
    static const int sweep_big[4][2] = {{23, 16}, {22, 16}, {22, 32}, {21, 64}};
    int ns = big ? 4 : 9;
    printf("  %-22s", "shift (bins/oct), bins");
    for (int k = 0; k < NTAU; k++)
        printf(" | tau %-17.2f", (double)TAUS[k]);
    printf("\n");
    double st[NTAU];
    for (int k = 0; k < NTAU; k++)
        st[k] = sorted_tests_mean(V, D, TAUS[k], NULL);
    for (int si = 0; si < ns; si++) {
        const int *cfg = big ? sweep_big[si] : sweep[si];
        bn_vpl_options o = {cfg[1], cfg[0]};
        printf("  %2d (%d), %-14d", cfg[0], 1 << (23 - cfg[0]), cfg[1]);
        for (int k = 0; k < NTAU; k++) {
            scheme_stats w = run_scheme(V, P, D, BN_VPL_WARD, TAUS[k], &o, 0, NULL, NULL, NULL);
            printf(" | %6.1f (%4.2fx) %6.4f", w.tests, w.tests / st[k], w.rmse);
        }
        printf("%s\n", cfg[0] == BN_VPL_WARD_SHIFT && cfg[1] == BN_VPL_WARD_BINS ? "  <- default" : "");
    }
}

/* ---- unbiasedness of the roulette ---- */

static void check_unbiased(const vplset *V, const point *P, const pdata *D)
{
    /* the 6 points with the largest shadowed fraction of C */
    int pick[6];
    for (int i = 0; i < 6; i++) {
        double best = -1;
        pick[i] = 0;
        for (int p = 0; p < NPTS; p++) {
            double f = D->C[p] > 0 ? 1.0 - D->ref_full[p] / D->C[p] : 0;
            f = f * (1.0 - f); /* partly shadowed: both the visible and the shadowed VPLs matter */
            int taken = 0;
            for (int q = 0; q < i; q++)
                taken |= pick[q] == p;
            if (!taken && f > best)
                best = f, pick[i] = p;
        }
    }
    printf("\nunbiasedness: roulette mean over %d seeds vs full visibility (z = |mean - ref| / standard error)\n",
           NSEED);
    double zmax = 0, zbias_min = 1e300, tests_z_max = -1e300;
    for (int k = 0; k < NTAU; k++) {
        float tau = TAUS[k];
        for (int i = 0; i < 6; i++) {
            int p = pick[i];
            double s = 0, s2 = 0, b = 0, b2 = 0, tests = 0, tests2 = 0;
            for (int sd = 0; sd < NSEED; sd++) {
                table_vis tv = {D->V + (size_t)p * V->n, D->c + (size_t)p * V->n, 0};
                bn_vpl_resultf r = bn_vpl_shade_customf(&V->set, table_visible, &tv, NULL, &MATS[P[p].mat], P[p].x,
                                                        P[p].n, P[p].v, BN_VPL_ROULETTE, tau,
                                                        (uint32_t)(sd * 65537 + p));
                double e = lumf(r.radiance);
                s += e, s2 += e * e, b += tv.unweighted, b2 += tv.unweighted * tv.unweighted, tests += r.tested;
                tests2 += (double)r.tested * r.tested;
            }
            double mean = s / NSEED, var = fmax(s2 / NSEED - mean * mean, 0) * NSEED / (NSEED - 1);
            double se = sqrt(var / NSEED) + 1e-6 * D->ref_full[p]; /* + the float rounding of the estimator */
            double z = fabs(mean - D->ref_full[p]) / se;
            double bm = b / NSEED, bvar = fmax(b2 / NSEED - bm * bm, 0) * NSEED / (NSEED - 1);
            double zb = fabs(bm - D->ref_full[p]) / (sqrt(bvar / NSEED) + 1e-6 * D->ref_full[p]);
            zmax = fmax(zmax, z);
            zbias_min = fmin(zbias_min, zb);
            /* expected tests <= #{c_j >= tau C} + 1 / tau */
            double big = 0;
            for (int j = 0; j < V->n; j++)
                big += D->c[(size_t)p * V->n + j] >= tau * D->C[p];
            double tm = tests / NSEED, tse = sqrt(fmax(tests2 / NSEED - tm * tm, 0) / (NSEED - 1));
            tests_z_max = fmax(tests_z_max, (tm - (big + 1.0 / tau)) / (tse > 0 ? tse : 1e-300));
            if (i < 2)
                printf("  tau %.2f point %3d (%s, %.0f%% shadowed): mean/ref - 1 = %+.2e, z %.2f; without 1/p z %.0f; "
                       "tests %.1f (bound %.1f)\n",
                       (double)tau, p, MAT_NAME[P[p].mat], 100 * (1 - D->ref_full[p] / D->C[p]),
                       mean / D->ref_full[p] - 1, z, zb, tests / NSEED, big + 1.0 / tau);
        }
    }
    printf("  over 4 tau x 6 points: max z %.2f; min z of the unweighted (biased) variant %.0f; tests above their "
           "bound by at most %+.3f standard errors\n",
           zmax, zbias_min, tests_z_max);
    /* 5 standard errors: a false failure has probability < 1.4e-5 over the 24 cases (measured max z 3.1) */
    CHECK_MSG(zmax < 5.0, "roulette biased? z = %.2f", zmax);
    /* the statistic has power: roulette without its 1/p weight is rejected everywhere */
    CHECK_MSG(zbias_min > 5.0, "the unbiasedness test cannot see a dropped 1/p weight (z %.2f)", zbias_min);
    /* docs/methods.md §4.3: expected tests <= #{c >= tau C} + 1 / tau; the mean over 1024 seeds within 5 standard errors */
    CHECK_MSG(tests_z_max < 5.0, "roulette tests above their bound by %.2f standard errors", tests_z_max);
}

/* ---- (iii) impostor visibility ---- */

typedef struct vis_rec {
    float dcross; /* crossing distance per bn_vpl_visiblef's rule, -1 none */
    float L;
    int fetches;
} vis_rec;

static vis_rec search_pair(const bn_reflect_sampler *dist, const bn_vpl_probe *pr, bn_vec3f x, bn_vec3f y)
{
    vis_rec r = {-1.0f, 0.0f, 0};
    bn_vec3f s = bn_sub3f(y, x);
    r.L = bn_len3f(s);
    if (!(r.L > 0))
        return r;
    bn_reflect_hitf h = bn_reflect_impostorf(dist, NULL, x, bn_scale3f(s, 1.0f / r.L), pr->o, pr->far, pr->lin_min,
                                             pr->lin_max, pr->secant_steps, 0);
    r.fetches = h.fetches;
    if (h.flags & BN_REFLECT_FOUND)
        r.dcross = h.d;
    else if (h.flags & BN_REFLECT_AT_ORIGIN)
        r.dcross = bn_len3f(bn_sub3f(h.hit, x));
    return r;
}

static int decide(vis_rec r, float eps)
{
    if (!(r.dcross >= 0))
        return 1;
    return !(r.dcross > eps * r.L && r.dcross < (1.0f - eps) * r.L);
}

static void check_visibility(const vplset *V, const point *P, const pdata *D, const bn_cube_level *L, bn_vec3f o)
{
    static const float EPS[6] = {0.005f, 0.01f, 0.02f, 0.05f, 0.1f, 0.2f};
    enum { NEPS = 6, EI = 3 }; /* EPS[EI] == BN_VPL_VIS_EPS */
    static const int CFG[3][3] = {{10, 30, 1}, {10, 30, 4}, {20, 60, 4}}; /* lin_min, lin_max, secant steps */
    CHECK(EPS[EI] == (float)BN_VPL_VIS_EPS);
    printf("\n(iii) impostor visibility vs exact (64^2 faces, o = PROBE, %d VPLs, active pairs only)\n", V->n);
    for (int fi = 0; fi < 2; fi++) {
        for (int cfg = 0; cfg < 3; cfg++) {
            bn_reflect_sampler dist = {L, fi ? BN_REFLECT_BILINEAR : BN_REFLECT_NEAREST};
            bn_vpl_probe pr = {o, (float)REFLECT_FAR, CFG[cfg][0], CFG[cfg][1], CFG[cfg][2]};
            int main_cfg = fi == 1 && cfg == 1; /* the setting the runtime should use, and the bounds' */
            long pairs = 0, wrong[NEPS] = {0}, fs[NEPS] = {0}, fl[NEPS] = {0}, cause[2][4] = {{0}}, fetch = 0;
            long mismatch = 0, self_wall = 0, wall_pairs = 0;
            double cw[NEPS] = {0}, ctot = 0;
            /* crossing error at the VPL's wall, for exactly visible pairs the whole segment of which o sees */
            enum { NQ = 4096 };
            static double relerr[NQ * 64];
            long nrel = 0;
            double near_min = 1e30;
            for (int p = 0; p < NPTS; p++)
                for (int j = 0; j < V->n; j++) {
                    size_t k = (size_t)p * V->n + j;
                    double c = D->c[k];
                    if (!(c >= FLT_MIN))
                        continue;
                    bn_vec3f y = vpl_y(V, j);
                    vis_rec r = search_pair(&dist, &pr, P[p].x, y);
                    pairs++;
                    fetch += r.fetches;
                    ctot += c;
                    int ve = D->V[k];
                    if (main_cfg) {
                        int fetches = 0;
                        int vlib = bn_vpl_visiblef(&dist, &pr, P[p].x, y, &fetches);
                        mismatch += vlib != decide(r, (float)BN_VPL_VIS_EPS) || fetches != r.fetches;
                    }
                    int part = -1;
                    if (ve && r.dcross >= 0 && (size_t)nrel < sizeof relerr / sizeof relerr[0]) {
                        bn_vec3d xd = bn_v3f_to_d(P[p].x), yd = bn_v3f_to_d(y);
                        part = seg_partly_hidden(xd, yd) || hidden_from_o(xd) || hidden_from_o(yd);
                        if (!part) {
                            double rel = r.dcross / r.L;
                            if (rel > 0.5)
                                relerr[nrel++] = fabs(rel - 1.0);
                            else
                                near_min = fmin(near_min, rel);
                        }
                    }
                    for (int e = 0; e < NEPS; e++) {
                        int vi = decide(r, EPS[e]);
                        if (vi == ve)
                            continue;
                        wrong[e]++;
                        cw[e] += c;
                        if (vi)
                            fl[e]++;
                        else
                            fs[e]++;
                        if (e == EI) {
                            bn_vec3d xd = bn_v3f_to_d(P[p].x), yd = bn_v3f_to_d(y);
                            int cz = hidden_from_o(xd) ? 0 : (hidden_from_o(yd) ? 1 : (seg_partly_hidden(xd, yd) ? 2 : 3));
                            cause[vi][cz]++;
                        }
                    }
                    if (P[p].cls == 1 && ve) {
                        bn_vec3d xd = bn_v3f_to_d(P[p].x), yd = bn_v3f_to_d(y);
                        if (!seg_partly_hidden(xd, yd) && !hidden_from_o(xd) && !hidden_from_o(yd)) {
                            wall_pairs++;
                            self_wall += !decide(r, EPS[EI]);
                        }
                    }
                }
            /* quantiles of the crossing error */
            qsort(relerr, (size_t)nrel, sizeof(double), cmp_desc);
            double q50 = nrel ? relerr[nrel / 2] : 0, q99 = nrel ? relerr[nrel / 100] : 0,
                   q999 = nrel ? relerr[nrel / 1000] : 0, qmax = nrel ? relerr[0] : 0;
            printf("  %s distances, search %d-%d/%d: %ld pairs, %.1f fetches per test\n", fi ? "bilinear" : "nearest ",
                   pr.lin_min, pr.lin_max, pr.secant_steps, pairs, (double)fetch / (double)pairs);
            printf("    crossing at the VPL's wall (segment seen whole from o): |d/L - 1| median %.2g, 1%% %.2g, "
                   "0.1%% %.2g, max %.2g; nearest crossing short of L/2: %.3g L\n",
                   q50, q99, q999, qmax, near_min < 1e29 ? near_min : -1.0);
            printf("    eps     ");
            for (int e = 0; e < NEPS; e++)
                printf(" | %7.3f", (double)EPS[e]);
            printf("\n    wrong %% ");
            for (int e = 0; e < NEPS; e++)
                printf(" | %7.3f", 100.0 * wrong[e] / pairs);
            printf("\n    c-wtd %% ");
            for (int e = 0; e < NEPS; e++)
                printf(" | %7.3f", 100.0 * cw[e] / ctot);
            printf("\n    false sh");
            for (int e = 0; e < NEPS; e++)
                printf(" | %7ld", fs[e]);
            printf("\n    false lt");
            for (int e = 0; e < NEPS; e++)
                printf(" | %7ld", fl[e]);
            printf("\n    at eps %.3g, by cause (x hidden from o / y hidden / part of the segment hidden / seen whole): "
                   "false shadows %ld / %ld / %ld / %ld, false lights %ld / %ld / %ld / %ld; x on a wall, segment "
                   "seen whole: %ld of %ld shadowed\n",
                   BN_VPL_VIS_EPS, cause[0][0], cause[0][1], cause[0][2], cause[0][3], cause[1][0], cause[1][1],
                   cause[1][2], cause[1][3], self_wall, wall_pairs);
            if (main_cfg) {
                CHECK_MSG(mismatch == 0, "bn_vpl_visiblef differs from the test's rule in %ld pairs", mismatch);
                /* regression bounds, bilinear 10-30/4, eps 0.05, measured: wrong 4.09 % of the pairs, 2.37 %
                 * weighted by c_j; 211 false shadows on segments o sees whole (VPLs by the room's concave
                 * edges); bounds 1.5 x */
                CHECK_MSG(100.0 * wrong[EI] / pairs < 6.1, "wrong decisions %.3f %%", 100.0 * wrong[EI] / pairs);
                CHECK_MSG(100.0 * cw[EI] / ctot < 3.6, "c-weighted wrong decisions %.3f %%", 100.0 * cw[EI] / ctot);
                CHECK_MSG(cause[0][3] < 320, "%ld false shadows on segments o sees whole", cause[0][3]);
                /* x on a wall (no self-shadowing: no crossing within eps L of x was ever found, the nearest
                 * at 0.36 L), VPLs on the other walls, segments o sees whole: measured 208 of 54020 shadowed,
                 * all at the room's edges as above */
                CHECK_MSG(self_wall < SELF_WALL_MAX, "x on a wall self-shadowed in %ld pairs", self_wall);
                CHECK_MSG(near_min > 2.0 * BN_VPL_VIS_EPS, "a crossing at %.3g L next to x", near_min);
                /* where the map sees everything the crossing found is the VPL's wall: the 1 % quantile of its
                 * error, measured 0.029 (0.0001 median); bound 0.044, inside the window */
                CHECK_MSG(q99 < 0.044, "crossing error %.3g (1 %% quantile)", q99);
            }
        }
    }
}

/* ---- guards ---- */

static long nonfinite_result(bn_vpl_resultf r)
{
    const float v[7] = {r.radiance.x, r.radiance.y, r.radiance.z, r.unshadowed.x, r.unshadowed.y, r.unshadowed.z,
                        r.total};
    long n = 0;
    for (int i = 0; i < 7; i++)
        n += !isfinite(v[i]) || v[i] < 0;
    n += r.tested < 0 || r.skipped < 0 || r.visible < 0 || r.contributing < 0 || r.fetches < 0 ||
         r.tested + r.skipped != r.contributing;
    return n;
}

static long nonfinite3(bn_vec3f c) { return !isfinite(c.x) || !isfinite(c.y) || !isfinite(c.z) || c.x < 0 || c.y < 0 || c.z < 0; }

static void check_guards(const vplset *V, const bn_reflect_sampler *dist, const bn_vpl_probe *probe)
{
    const float nan = NAN, inf = INFINITY;
    long bad = 0, cases = 0;
    bn_vec3f x = {0.3f, -0.4f, 0.2f}, n = {0, 1, 0}, v = {0, 0.8f, 0.6f};
    /* a VPL at x exactly: 0 (spec), and no NaN in the sum */
    bn_vec3f c0 = bn_vpl_contribf(&MATS[0], CLAMP_DIST, x, n, v, x, bn_v3f(0, -1, 0), bn_v3f(1, 1, 1));
    CHECK(c0.x == 0 && c0.y == 0 && c0.z == 0);
    bn_vec3d c0d = bn_vpl_contrib(&MATS[0], CLAMP_DIST, bn_v3f_to_d(x), bn_v3f_to_d(n), bn_v3f_to_d(v),
                                  bn_v3f_to_d(x), bn_v3d(0, -1, 0), bn_v3d(1, 1, 1));
    CHECK(c0d.x == 0 && c0d.y == 0 && c0d.z == 0);
    /* a VPL on the shaded surface (same plane): 0 */
    bn_vec3f c1 = bn_vpl_contribf(&MATS[5], CLAMP_DIST, bn_v3f(0.3f, -1, 0.2f), n, v, bn_v3f(0.5f, -1, 0.1f), n,
                                  bn_v3f(1, 1, 1));
    CHECK(c1.x == 0 && c1.y == 0 && c1.z == 0);
    /* zero flux: 0 and not active */
    bn_vec3f c2 = bn_vpl_contribf(&MATS[5], CLAMP_DIST, x, n, v, bn_v3f(0.3f, 0.4f, 0.2f), bn_v3f(0, -1, 0),
                                  bn_v3f(0, 0, 0));
    CHECK(c2.x == 0 && c2.y == 0 && c2.z == 0);
    /* V at x = y: visible, no fetch */
    int f = 0;
    CHECK(bn_vpl_visiblef(dist, probe, x, x, &f) == 1 && f == 0);
    /* x at the reference point: the classical distance decides */
    bn_vec3f below = bn_v3f(probe->o.x, -1.0f, probe->o.z), behind = bn_v3f(0.6f, -0.9f, -1.0f);
    CHECK(exact_visible(probe->o, below) && !exact_visible(probe->o, behind));
    CHECK(bn_vpl_visiblef(dist, probe, probe->o, below, NULL) == 1);
    CHECK(bn_vpl_visiblef(dist, probe, probe->o, behind, NULL) == 0); /* the back wall behind the block */

    /* the sum on a small set with hostile members */
    enum { NG = 12 };
    float gp[3 * NG], gn[3 * NG], gf[3 * NG];
    const float mem[NG][9] = {
        {0.3f, -0.4f, 0.2f, 0, -1, 0, 1, 1, 1},         /* at x */
        {0.5f, -0.4f, 0.2f, 0, 1, 0, 1, 1, 1},          /* on x's plane */
        {0.3f, 0.6f, 0.2f, 0, -1, 0, 0, 0, 0},          /* zero flux */
        {nan, 0, 0, 0, -1, 0, 1, 1, 1},                 /* NaN position */
        {0.3f, 0.6f, 0.2f, nan, -1, 0, 1, 1, 1},        /* NaN normal */
        {0.3f, 0.6f, 0.2f, 0, -1, 0, inf, 1, 1},        /* infinite flux */
        {0.3f, 0.6f, 0.2f, 0, -1, 0, 3e38f, 3e38f, 3e38f}, /* huge flux */
        {0.3f, 0.6f, 0.2f, 0, 0, 0, 1, 1, 1},           /* zero normal */
        {1e30f, 1e30f, 1e30f, 0, -1, 0, 1, 1, 1},       /* huge coordinates */
        {0.3f, 0.6f, 0.2f, 0, -1, 0, -1, -2, -3},       /* negative flux */
        {0.3f, -0.4f + 1e-7f, 0.2f, 0, -1, 0, 1, 1, 1}, /* within an ulp of x */
        {0.3f, 0.6f, 0.2f, 0, -1, 0, 1, nan, 1},        /* NaN flux */
    };
    for (int i = 0; i < NG; i++)
        for (int c = 0; c < 3; c++)
            gp[3 * i + c] = mem[i][c], gn[3 * i + c] = mem[i][3 + c], gf[3 * i + c] = mem[i][6 + c];
    const float clamps[6] = {CLAMP_DIST, 0.0f, -1.0f, nan, inf, 1e-30f};
    const bn_vec3f xs[6] = {x, {nan, 0, 0}, {inf, 0, 0}, {1e30f, 0, 0}, {0.1f, -0.05f, 0.12f}, {-1, -1, -1}};
    const bn_vec3f ns[4] = {n, {0, 0, 0}, {nan, 1, 0}, {1e30f, 1e30f, 0}};
    const bn_vec3f vs[3] = {v, {0, 0, 0}, {0, inf, 0}};
    const float taus[5] = {0.1f, 0.0f, -1.0f, nan, inf};
    const int modes[6] = {0, 1, 2, 3, -1, 99};
    long zero_ok = 0;
    for (int ci = 0; ci < 6; ci++) {
        bn_vpl_set gs = {gp, gn, gf, NG, clamps[ci]};
        for (int xi = 0; xi < 6; xi++)
            for (int ni = 0; ni < 4; ni++)
                for (int vi = 0; vi < 3; vi++)
                    for (int ti = 0; ti < 5; ti++)
                        for (int mi = 0; mi < 6; mi++) {
                            bn_vpl_resultf r = bn_vpl_shadef(&gs, dist, probe, &MATS[(xi + ni + mi) % NMAT], xs[xi],
                                                             ns[ni], vs[vi], modes[mi], taus[ti], 77u);
                            bad += nonfinite_result(r);
                            cases++;
                            /* non-finite x, n, v: a zero result */
                            if (xi == 1 || xi == 2 || ni >= 1 || vi >= 1)
                                zero_ok += r.contributing == 0 && r.radiance.x == 0 && r.tested == 0;
                        }
        for (int j = 0; j < NG; j++) {
            bad += nonfinite3(bn_vpl_contribf(&MATS[j % NMAT], clamps[ci], x, n, v, bn_v3f(gp[3 * j], gp[3 * j + 1], gp[3 * j + 2]),
                                              bn_v3f(gn[3 * j], gn[3 * j + 1], gn[3 * j + 2]),
                                              bn_v3f(gf[3 * j], gf[3 * j + 1], gf[3 * j + 2])));
            cases++;
        }
    }
    long expect_zero = 6L * 5 * 6 * (6 * 4 * 3 - 4 * 1 * 1);
    CHECK_MSG(zero_ok == expect_zero, "non-finite x, n or v: %ld of %ld results zero", zero_ok, expect_zero);
    /* bad sets: NULL arrays, negative counts, NULL material */
    bn_vpl_set nul = {NULL, V->nrm, V->flux, V->n, CLAMP_DIST}, neg = {V->pos, V->nrm, V->flux, -5, CLAMP_DIST};
    bn_vpl_resultf r0 = bn_vpl_shadef(&nul, dist, probe, &MATS[0], x, n, v, BN_VPL_FULL, 0.1f, 0);
    bn_vpl_resultf r1 = bn_vpl_shadef(&neg, dist, probe, &MATS[0], x, n, v, BN_VPL_FULL, 0.1f, 0);
    bn_vpl_resultf r2 = bn_vpl_shadef(&V->set, dist, probe, NULL, x, n, v, BN_VPL_FULL, 0.1f, 0);
    bn_vpl_resultf r3 = bn_vpl_shadef(NULL, dist, probe, &MATS[0], x, n, v, BN_VPL_FULL, 0.1f, 0);
    bn_vpl_resultf r4 = bn_vpl_shadef(&V->set, NULL, probe, &MATS[0], x, n, v, BN_VPL_FULL, 0.1f, 0); /* no map */
    bn_vpl_resultf r5 = bn_vpl_shadef(&V->set, dist, NULL, &MATS[0], x, n, v, BN_VPL_WARD, 0.1f, 0); /* no probe */
    bad += nonfinite_result(r0) + nonfinite_result(r1) + nonfinite_result(r2) + nonfinite_result(r3) +
           nonfinite_result(r4) + nonfinite_result(r5);
    cases += 6;
    CHECK(r0.contributing == 0 && r1.contributing == 0 && r2.contributing == 0 && r3.contributing == 0);
    CHECK(r4.contributing > 0 && r5.contributing > 0 && r5.visible == r5.tested);
    /* a probe with a bad far, and a shaded point on the wall under a VPL: finite */
    bn_vpl_probe bp = *probe;
    bp.far = nan;
    bn_vpl_resultf r6 = bn_vpl_shadef(&V->set, dist, &bp, &MATS[1], bn_v3f(0.2f, -1.0f, 0.5f), n, v, BN_VPL_FULL, 0, 0);
    bad += nonfinite_result(r6);
    cases++;
    /* huge flux everywhere: clamped to FLT_MAX, never inf */
    bn_vpl_set hs = {gp + 18, gn + 18, gf + 18, 1, 1e-30f};
    bn_vpl_resultf r7 = bn_vpl_shadef(&hs, dist, probe, &MATS[5], x, n, v, BN_VPL_UNSHADOWED, 0, 0);
    bad += nonfinite_result(r7);
    cases++;
    /* a clamp of 0 or NaN behaves as BN_VPL_MIN_CLAMP */
    bn_vec3f cy = bn_v3f(0.3f, -0.4f + 1e-7f, 0.2f), cm = bn_v3f(0, -1, 0), cf = bn_v3f(1, 1, 1);
    bn_vec3f ca = bn_vpl_contribf(&MATS[5], 0.0f, x, n, v, cy, cm, cf);
    bn_vec3f cb = bn_vpl_contribf(&MATS[5], nan, x, n, v, cy, cm, cf);
    bn_vec3f cc = bn_vpl_contribf(&MATS[5], (float)BN_VPL_MIN_CLAMP, x, n, v, cy, cm, cf);
    CHECK(ca.x == cc.x && cb.x == cc.x && ca.x > 0);
    printf("\nguards: %ld cases (VPL at x, on x's plane, zero/NaN/inf/huge flux, NaN/zero normals, x at o, "
           "clamp 0/-1/NaN/inf, NaN/inf tau, bad modes, NULL and negative sets): %ld non-finite or negative outputs\n",
           cases, bad);
    CHECK_MSG(bad == 0, "%ld non-finite outputs", bad);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    init_materials();
    check_anchor();
    check_hash();

    bn_cube_chain chain = {0};
    build_level(&chain, &SC, PROBE, FACE);
    bn_reflect_sampler dist = {&chain.level[0], BN_REFLECT_BILINEAR};
    /* 4 secant steps: measured in (iii), the crossing near the room's edges needs them */
    bn_vpl_probe probe = {bn_v3d_to_f(PROBE), (float)REFLECT_FAR, 10, 30, 4};

    point *P = malloc(sizeof(point) * NPTS);
    make_points(P);
    vplset V;
    make_vpls(&V, NVPL, 0x7e1a11ull);
    pdata D;
    compute_refs(&V, P, &D);

    check_unshadowed(&V, P, &D);
    check_schemes(&V, P, &D, &dist, &probe, 0);
    check_unbiased(&V, P, &D);
    check_visibility(&V, P, &D, &chain.level[0], bn_v3d_to_f(PROBE));
    check_guards(&V, &dist, &probe);
    free_refs(&D);
    free_vpls(&V);

    /* the same schemes on 2048 VPLs (exact visibility): how the tests scale */
    vplset VB;
    make_vpls(&VB, NVPL_BIG, 0xb16b16ull);
    pdata DB;
    compute_refs(&VB, P, &DB);
    check_schemes(&VB, P, &DB, &dist, &probe, 1);
    free_refs(&DB);
    free_vpls(&VB);

    free(P);
    bn_cube_chain_free(&chain);
    return bn_test_report("unit_vpl");
}
