/* bake_prefilter.c: the GGX-prefiltered ("split-sum") specular chain of a probe
 * (spec/BURNISH_metals/README.md, "The specular chain"):
 *
 *   L_i(R) = int L(w) D(h) max(0, R.w) dw / int D(h) max(0, R.w) dw,   n = v = R
 *
 * with L the level-0 radiance read bilinearly. The integral is linear in L,
 * so L is split in two (L = S + B) and each part gets the method that suits
 * it:
 *
 * 1. S = min(L, tau) per channel, the environment with its hot spots clipped,
 *    by filtered importance sampling (Krivanek & Colbert 2008, "Real-time
 *    Shading with Filtered Importance Sampling", EGSR; GPU Gems 3 ch. 20):
 *    - h is sampled from D(h)(n.h) (Walter et al. 2007) restricted to the
 *      microfacets whose mirror direction l = 2 (n.h) h - n is above the
 *      horizon (n.l > 0 <=> u1 < 1 / (1 + alpha^2)): no sample is wasted;
 *      l's pdf over that region is D(h) / (4 u_max) (n = v: v.h = n.h);
 *    - a sample's weight in the normalized estimator is n.l (Karis 2013);
 *    - each sample is read from S's box mip chain at the level whose texel
 *      solid angle matches the sample's share of the sphere,
 *      Omega_s = 1 / (N pdf):
 *          lod = 0.5 log2(Omega_s / omega_0(w)) + PREFILTER_LOD_BIAS,
 *      omega_0(w) = (2 / N0)^2 / (1 + sc^2 + tc^2)^(3/2) the solid angle of a
 *      level-0 texel in direction w (sc, tc its face-plane coordinates);
 *      trilinear between the two nearest levels, bilinear within a face with
 *      a one-texel border copied from the neighbouring faces (seamless);
 *    - the sample set (direction in the frame of R, weight, base lod) depends
 *      only on the level's alpha and N: it is built once per level, as
 *      Filament's cmgen does with its cache; every texel rotates it into its
 *      frame (bn_basis3f, Duff et al. 2017). The points are a Hammersley set,
 *      the same for every texel: the result has no noise, only a smooth bias,
 *      and is identical at any thread count.
 * 2. B = L - S, the hot spots (a sun, lamps: at most PREFILTER_BRIGHT_MAX
 *    level-0 texels, the brightest, above PREFILTER_BRIGHT_CONTRAST x the mean),
 *    exactly: the sum over B's texels of B D(h) max(0, R.w) times the texel's
 *    solid angle, divided by the integral of D(h) max(0, R.w) (computed once
 *    per level by quadrature). Where the lobe is sharp (alpha < 4 texels) and
 *    within 6 alpha + 2 texels of R, each hot texel's bilinear footprint (its
 *    tent over 2 x 2 texels) is integrated on m x m cells per texel. FIS alone
 *    smears a source of 1e3 x the mean radiance by a few percent of the result
 *    at any affordable sample count (on the Kerner sun: 1-4% relative RMSE at
 *    1024 samples, the same as cmgen's); summing it costs a few hundred kernel
 *    evaluations per texel, written so that the compiler vectorizes them.
 *
 * Roughness 0 is the radiance itself resampled to the level's face size: a
 * copy of the radiance level of that size (the box mips are exact
 * solid-angle means), a solid-angle-weighted block mean of a finer level, or
 * a bilinear lookup of level 0 when the output is finer than the input.
 *
 * Samples: `samples` FIS samples per texel (<= 0: PREFILTER_DEFAULT_SAMPLES)
 * at every level of face >= half the radiance's, twice as many for each
 * further halving (a level of a quarter of the texels: half the cost; cmgen
 * doubles per level too). The count depends only on the two face sizes, so a
 * level computed alone equals the same level of a whole chain.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bake.h"
#include "bn/bn_brdf.h"
#include "bn/bn_checked.h"
#include "bn/bn_cubemap.h"

/* The default FIS sample count, from the error it gives (make bench:
 * tests/bench/bench_prefilter.c, against a brute-force convolution of the
 * Kerner parking lot with its sun, 256^2, cmgen's 5 roughness levels, 256
 * random texels per level): relative RMSE 0.34-0.67% per level, worst texel
 * 7.9% (level 1; a dark ground texel beside the bright horizon, where box
 * footprints leak light), 1.1-4.5% at the rougher levels. 32 samples double
 * the RMSE (0.7-1.4%); 128 cost 1.5-1.9x the time for 1.6x less (0.2-0.43%,
 * worst 3.3%). cmgen (1024 samples and up) measures 5.4-9.6% and 16-36%. */
#define PREFILTER_DEFAULT_SAMPLES 64
/* The lod bias. Krivanek & Colbert add +1 (log4 K, K = 4: footprints
 * overlap, against the noise of random points); with the same fixed points
 * for every texel there is no noise to hide, and the bilinear tent already
 * spreads a box texel over twice its width, so half a level finer than the
 * footprint is best: on the Kerner sun at 256^2 (bench_prefilter), bias +1
 * gives 3-4x the relative RMSE of bias -0.5 at 64 samples, bias 0 is within
 * 30% of it, and -0.5 has the smallest worst texel at every level. */
#define PREFILTER_LOD_BIAS (-0.5f)
/* Hot texels: a channel above this multiple of the mean radiance (the largest
 * of the three channels' solid-angle means), at most PREFILTER_BRIGHT_MAX of
 * them (the brightest). */
#define PREFILTER_BRIGHT_CONTRAST 16.0
#define PREFILTER_BRIGHT_MAX 512

/* ---- the FIS source: a radiance chain with a one-texel seam border ---- */

typedef struct pf_level {
    int n;          /* face size */
    size_t face;    /* floats per padded face: (n + 2)^2 * 3 */
    float *texel;   /* 6 padded faces, RGB per texel */
} pf_level;

typedef struct pf_source {
    int levels;
    pf_level lv[BN_EXR_MAX_LEVELS];
    float n0;       /* level-0 face size */
} pf_source;

static void source_free(pf_source *p)
{
    for (int k = 0; k < p->levels; k++)
        free(p->lv[k].texel);
    memset(p, 0, sizeof *p);
}

static inline float *padded_texel(const pf_level *l, int f, int i, int j)
{
    return l->texel + f * l->face + ((size_t)(j + 1) * (l->n + 2) + (i + 1)) * 3;
}

/* The chain as padded faces, its level 0 clipped at tau (INFINITY: as is).
 * With a finite tau the levels below 0 are rebuilt from the clipped level 0
 * by the spec's box rule (exact solid-angle weights); otherwise copied. */
static bn_result source_build(const bn_cube_chain *c, float tau, pf_source *p, bn_error *err)
{
    memset(p, 0, sizeof *p);
    p->levels = c->levels < BN_EXR_MAX_LEVELS ? c->levels : BN_EXR_MAX_LEVELS;
    p->n0 = (float)c->level[0].size;
    double *corner = NULL;
    for (int k = 0; k < p->levels; k++) {
        const bn_cube_level *src = &c->level[k];
        int n = src->size, m = n + 2;
        pf_level *l = &p->lv[k];
        l->n = n;
        l->face = (size_t)m * m * 3;
        l->texel = malloc(6 * l->face * sizeof(float));
        if (!l->texel) {
            free(corner);
            source_free(p);
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for the prefilter's source (face %d)", n);
        }
        if (k > 0 && tau < INFINITY && p->lv[k - 1].n == n) { /* a repeated 1 x 1 level */
            memcpy(l->texel, p->lv[k - 1].texel, 6 * l->face * sizeof(float));
        } else if (k == 0 || !(tau < INFINITY) || p->lv[k - 1].n != 2 * n) {
            for (int f = 0; f < 6; f++)
                for (int j = 0; j < n; j++)
                    for (int i = 0; i < n; i++) {
                        const float *s = src->rgb + (((size_t)f * n + j) * n + i) * 3;
                        float *d = padded_texel(l, f, i, j);
                        d[0] = fminf(s[0], tau), d[1] = fminf(s[1], tau), d[2] = fminf(s[2], tau);
                    }
        } else {
            /* children's solid angles from the corner table of the finer grid */
            const pf_level *fine = &p->lv[k - 1];
            int nf = fine->n;
            free(corner);
            corner = malloc((size_t)(nf + 1) * (nf + 1) * sizeof(double));
            if (!corner) {
                source_free(p);
                return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for the prefilter's source");
            }
            for (int v = 0; v <= nf; v++)
                for (int u = 0; u <= nf; u++) {
                    double x = -1.0 + 2.0 * u / nf, y = -1.0 + 2.0 * v / nf;
                    corner[(size_t)v * (nf + 1) + u] = atan2(x * y, sqrt(x * x + y * y + 1.0));
                }
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    double w[4], ws = 0;
                    for (int q = 0; q < 4; q++) {
                        const double *a = corner + (size_t)(2 * j + (q >> 1)) * (nf + 1) + 2 * i + (q & 1);
                        w[q] = a[nf + 2] - a[nf + 1] - a[1] + a[0];
                        ws += w[q];
                    }
                    for (int f = 0; f < 6; f++) {
                        double acc[3] = {0, 0, 0};
                        for (int q = 0; q < 4; q++) {
                            const float *s = padded_texel(fine, f, 2 * i + (q & 1), 2 * j + (q >> 1));
                            acc[0] += w[q] * s[0], acc[1] += w[q] * s[1], acc[2] += w[q] * s[2];
                        }
                        float *d = padded_texel(l, f, i, j);
                        d[0] = (float)(acc[0] / ws), d[1] = (float)(acc[1] / ws), d[2] = (float)(acc[2] / ws);
                    }
                }
        }
        /* the border: a border texel's centre on the face's extended plane lies
         * on a neighbouring face; take that face's texel */
        for (int f = 0; f < 6; f++)
            for (int j = -1; j <= n; j++)
                for (int i = -1; i <= n; i += (j < 0 || j >= n) ? 1 : n + 1) {
                    int si, sj;
                    bn_vec3d d = bn_cube_dir_from_face_st((bn_cube_face)f, (i + 0.5) / n, (j + 0.5) / n);
                    int sf = (int)bn_cube_texel_from_dir(d, n, &si, &sj);
                    memcpy(padded_texel(l, f, i, j), padded_texel(l, sf, si, sj), 3 * sizeof(float));
                }
    }
    free(corner);
    return BN_OK;
}

/* Bilinear lookup at face coordinates (s, t) in [0, 1] of a padded level. */
static inline void fetch_bilinear(const pf_level *l, int face, float s, float t, float out[3])
{
    int n = l->n, m = n + 2;
    float x = s * (float)n + 0.5f, y = t * (float)n + 0.5f; /* (s n - 0.5) + 1 for the border */
    int x0 = (int)x, y0 = (int)y;                           /* x, y >= 0.5: truncation is floor */
    x0 = x0 > n ? n : x0;
    y0 = y0 > n ? n : y0;
    float fx = x - (float)x0, fy = y - (float)y0;
    const float *p = l->texel + face * l->face + ((size_t)y0 * m + x0) * 3, *q = p + (size_t)m * 3;
    for (int c = 0; c < 3; c++) {
        float a = p[c] + (p[3 + c] - p[c]) * fx;
        float b = q[c] + (q[3 + c] - q[c]) * fx;
        out[c] = a + (b - a) * fy;
    }
}

/* log2(x) for x in [1, 4): exponent + a quadratic in the mantissa (error < 5e-3,
 * i.e. under 0.004 of a mip level in the lod term below) */
static inline float approx_log2(float x)
{
    union { float f; uint32_t u; } v = {x};
    float e = (float)((int)(v.u >> 23) - 127);
    v.u = (v.u & 0x007FFFFFu) | 0x3F800000u;
    float m = v.f;
    return e + (-0.34484843f * m + 2.02466578f) * m - 1.67487759f;
}

/* ---- the per-level sample set ---- */

typedef struct pf_sample {
    float x, y, z; /* l in the frame (t, b, R) */
    float w;       /* n.l */
    float lod;     /* 0.5 log2(Omega_s N0^2 / 4) + bias (the direction term is added per lookup) */
} pf_sample;

static pf_sample *sample_set(double alpha, int n, float n0, double *wsum)
{
    pf_sample *s = bn_calloc_array((size_t)n, sizeof *s);
    if (!s)
        return NULL;
    double umax = 1.0 / (1.0 + alpha * alpha), sum = 0.0;
    for (int k = 0; k < n; k++) {
        double u1 = ((double)k + 0.5) / n * umax, u2 = bn_radical_inverse2((unsigned)k);
        bn_vec3d h = bn_ggx_sample_ndf(u1, u2, alpha);
        bn_vec3d l = bn_v3d(2.0 * h.z * h.x, 2.0 * h.z * h.y, 2.0 * h.z * h.z - 1.0);
        double nol = l.z > 0.0 ? l.z : 0.0;
        double pdf = bn_ggx_d(h.z, alpha) / (4.0 * umax); /* of l, over the truncated region */
        double omega_s = 1.0 / ((double)n * pdf);
        s[k].x = (float)l.x, s[k].y = (float)l.y, s[k].z = (float)l.z;
        s[k].w = (float)nol;
        s[k].lod = (float)(0.5 * log2(omega_s * (double)n0 * (double)n0 / 4.0)) + PREFILTER_LOD_BIAS;
        sum += (double)s[k].w;
    }
    *wsum = sum;
    return s;
}

/* The normalization int D(h) max(0, n.l) dw_l at n = v (dw_l = 4 (n.h) dw_h,
 * n.l = 2 (n.h)^2 - 1 > 0 for theta_h < pi/4), by the midpoint rule on
 * theta_h = (pi/4) s^2 (dense at the pole where small alphas peak). */
static double lobe_integral(double alpha)
{
    const int n = 20000;
    double sum = 0.0;
    for (int k = 0; k < n; k++) {
        double s = (k + 0.5) / n, th = 0.25 * BN_PI * s * s, dth = 0.5 * BN_PI * s / n;
        double c = cos(th);
        sum += bn_ggx_d(c, alpha) * (2.0 * c * c - 1.0) * 4.0 * c * sin(th) * dth;
    }
    return 2.0 * BN_PI * sum;
}

/* ---- the hot texels ---- */

enum { PF_LANES = 8 };

typedef struct pf_bright {
    size_t count, padded;       /* padded to a multiple of PF_LANES (zero energy) */
    float *dx, *dy, *dz;        /* texel-centre directions */
    float *er, *eg, *eb;        /* B x the texel's solid angle */
    float *lr, *lg, *lb;        /* B */
    float *plane;               /* 9 per texel: its centre on the face plane (major axis 1)
                                   and the steps of one texel in i and in j */
} pf_bright;

static void bright_free(pf_bright *b)
{
    free(b->dx), free(b->dy), free(b->dz), free(b->er), free(b->eg), free(b->eb);
    free(b->lr), free(b->lg), free(b->lb), free(b->plane);
    memset(b, 0, sizeof *b);
}

/* The k-th largest of v[0..n) (0-based; k < n) by quickselect with a
 * three-way partition (Dijkstra); v is reordered. */
static float kth_largest(float *v, size_t n, size_t k)
{
    size_t lo = 0, hi = n - 1;
    while (hi > lo) {
        float a = v[lo], b = v[lo + (hi - lo) / 2], c = v[hi];
        float pivot = a < b ? (b < c ? b : (a < c ? c : a)) : (a < c ? a : (b < c ? c : b));
        /* [lo, lt) > pivot, [lt, i) == pivot, (gt, hi] < pivot; the pivot's own
         * element stays in [lt, gt], so gt never passes below lo */
        size_t lt = lo, i = lo, gt = hi;
        while (i <= gt) {
            float x = v[i];
            if (x > pivot) {
                v[i++] = v[lt], v[lt++] = x;
            } else if (x < pivot) {
                v[i] = v[gt], v[gt] = x;
                gt--;
            } else {
                i++;
            }
        }
        if (k < lt)
            hi = lt - 1;
        else if (k > gt)
            lo = gt + 1;
        else
            return pivot;
    }
    return v[k];
}

/* Split level 0 of c: returns tau (INFINITY when nothing is hot) and fills b. */
static bn_result bright_split(const bn_cube_chain *c, pf_bright *b, float *tau, bn_error *err)
{
    memset(b, 0, sizeof *b);
    *tau = INFINITY;
    const bn_cube_level *l0 = &c->level[0];
    int n = l0->size;
    size_t count = (size_t)6 * n * n;
    float *mx = bn_calloc_array(count, sizeof(float));
    if (!mx)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for the prefilter");
    for (size_t t = 0; t < count; t++) {
        const float *p = l0->rgb + t * 3;
        mx[t] = fmaxf(p[0], fmaxf(p[1], p[2]));
    }
    /* the mean: the chain's last level holds solid-angle means (of each channel) */
    const bn_cube_level *ll = &c->level[c->levels - 1];
    double mc[3] = {0, 0, 0};
    for (int j = 0; j < ll->size; j++)
        for (int i = 0; i < ll->size; i++) {
            double om = bn_cube_texel_solid_angle(i, j, ll->size);
            for (int f = 0; f < 6; f++)
                for (int k = 0; k < 3; k++)
                    mc[k] += om * ll->rgb[(((size_t)f * ll->size + j) * ll->size + i) * 3 + k];
        }
    double mean = fmax(mc[0], fmax(mc[1], mc[2])) / (4.0 * BN_PI);
    float t_min = (float)(PREFILTER_BRIGHT_CONTRAST * mean);
    float t_rank = count > PREFILTER_BRIGHT_MAX ? kth_largest(mx, count, PREFILTER_BRIGHT_MAX) : 0.0f;
    free(mx);
    float th = fmaxf(t_min, t_rank);
    if (!(th > 0.0f))
        return BN_OK;
    size_t hot = 0;
    for (size_t t = 0; t < count; t++) {
        const float *p = l0->rgb + t * 3;
        hot += (p[0] > th || p[1] > th || p[2] > th);
    }
    if (hot == 0)
        return BN_OK;
    size_t padded = (hot + PF_LANES - 1) / PF_LANES * PF_LANES;
    float **fa[9] = {&b->dx, &b->dy, &b->dz, &b->er, &b->eg, &b->eb, &b->lr, &b->lg, &b->lb};
    int ok = 1;
    for (int k = 0; k < 9; k++)
        ok &= (*fa[k] = bn_calloc_array(padded, sizeof(float))) != NULL;
    b->plane = bn_calloc_array(padded, 9 * sizeof(float));
    if (!ok || !b->plane) {
        bright_free(b);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for the prefilter");
    }
    size_t k = 0;
    for (size_t t = 0; t < count; t++) {
        const float *p = l0->rgb + t * 3;
        if (!(p[0] > th || p[1] > th || p[2] > th))
            continue;
        int f = (int)(t / ((size_t)n * n)), i = (int)(t % n), j = (int)(t / n % n);
        bn_vec3d d = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
        float om = (float)bn_cube_texel_solid_angle(i, j, n);
        b->dx[k] = (float)d.x, b->dy[k] = (float)d.y, b->dz[k] = (float)d.z;
        b->lr[k] = fmaxf(p[0] - th, 0.0f), b->lg[k] = fmaxf(p[1] - th, 0.0f), b->lb[k] = fmaxf(p[2] - th, 0.0f);
        b->er[k] = b->lr[k] * om, b->eg[k] = b->lg[k] * om, b->eb[k] = b->lb[k] * om;
        bn_vec3d c0 = bn_cube_dir_from_face_st((bn_cube_face)f, (i + 0.5) / n, (j + 0.5) / n);
        bn_vec3d ci = bn_cube_dir_from_face_st((bn_cube_face)f, (i + 1.5) / n, (j + 0.5) / n);
        bn_vec3d cj = bn_cube_dir_from_face_st((bn_cube_face)f, (i + 0.5) / n, (j + 1.5) / n);
        float *pl = b->plane + 9 * k;
        pl[0] = (float)c0.x, pl[1] = (float)c0.y, pl[2] = (float)c0.z;
        pl[3] = (float)(ci.x - c0.x), pl[4] = (float)(ci.y - c0.y), pl[5] = (float)(ci.z - c0.z);
        pl[6] = (float)(cj.x - c0.x), pl[7] = (float)(cj.y - c0.y), pl[8] = (float)(cj.z - c0.z);
        k++;
    }
    for (; k < padded; k++)
        b->dz[k] = 1.0f; /* padding: a unit direction with no energy */
    b->count = hot;
    b->padded = padded;
    *tau = th;
    return BN_OK;
}

/* ---- the per-texel loop ---- */

typedef struct pf_job {
    const pf_source *src;
    const pf_sample *smp;
    int count;
    float inv_wsum;
    const pf_bright *br;
    float a2, inv_piz;    /* alpha^2; 1 / (pi int D max(0, n.l)) */
    float cos_near;       /* hot texels nearer than this to R are integrated on cells */
    int cells;            /* m: cells per texel edge there (1: never) */
    float n0;
    bn_cube_level *dst;
} pf_job;

/* The hot texels' share at R: pi D(h) max(0, R.w) = a2 / (((1 + c) / 2)(a2 - 1) + 1)^2 max(0, c),
 * c = R.w, over PF_LANES lanes of fixed order (vectorizable, deterministic). */
static void bright_eval(const pf_job *jb, bn_vec3f r, float out[3])
{
    const pf_bright *b = jb->br;
    float a2 = jb->a2, am1 = 0.5f * (a2 - 1.0f), near = jb->cells > 1 ? jb->cos_near : 2.0f;
    float ar[PF_LANES] = {0}, ag[PF_LANES] = {0}, ab[PF_LANES] = {0}, cmax[PF_LANES];
    for (int q = 0; q < PF_LANES; q++)
        cmax[q] = -2.0f;
    const float *restrict dx = b->dx, *restrict dy = b->dy, *restrict dz = b->dz;
    const float *restrict er = b->er, *restrict eg = b->eg, *restrict eb = b->eb;
    for (size_t k = 0; k < b->padded; k += PF_LANES)
        for (int q = 0; q < PF_LANES; q++) {
            size_t i = k + (size_t)q;
            float c = r.x * dx[i] + r.y * dy[i] + r.z * dz[i];
            float cp = c > 0.0f ? c : 0.0f;
            cp = c <= near ? cp : 0.0f;
            float den = (1.0f + c) * am1 + 1.0f; /* in [alpha^2, 1] */
            float w = a2 * cp / (den * den);
            ar[q] += w * er[i], ag[q] += w * eg[i], ab[q] += w * eb[i];
            cmax[q] = c > cmax[q] ? c : cmax[q];
        }
    double sr = 0, sg = 0, sb = 0;
    float cm = -2.0f;
    for (int q = 0; q < PF_LANES; q++)
        sr += ar[q], sg += ag[q], sb += ab[q], cm = cmax[q] > cm ? cmax[q] : cm;
    if (cm > near) {
        /* near R the lobe is sharp: integrate each hot texel's bilinear
         * footprint (its tent over +-1 texel) on cells of 1/m texel, the
         * directions on the texel's face plane (extended past its edges) */
        int m = jb->cells;
        float cell = 2.0f / (jb->n0 * (float)m);
        for (size_t i = 0; i < b->count; i++) {
            if (!(r.x * dx[i] + r.y * dy[i] + r.z * dz[i] > near))
                continue;
            const float *pl = b->plane + 9 * i;
            double acc = 0.0;
            for (int bv = 0; bv < 2 * m; bv++) {
                float v = -1.0f + ((float)bv + 0.5f) / (float)m, tv = 1.0f - fabsf(v);
                for (int bu = 0; bu < 2 * m; bu++) {
                    float u = -1.0f + ((float)bu + 0.5f) / (float)m, tent = (1.0f - fabsf(u)) * tv;
                    float ex = pl[0] + u * pl[3] + v * pl[6], ey = pl[1] + u * pl[4] + v * pl[7],
                          ez = pl[2] + u * pl[5] + v * pl[8];
                    float q2 = ex * ex + ey * ey + ez * ez, inv = 1.0f / sqrtf(q2);
                    float c = (r.x * ex + r.y * ey + r.z * ez) * inv;
                    float den = (1.0f + c) * am1 + 1.0f;
                    float w = c > 0.0f ? a2 * c / (den * den) * tent * inv * inv * inv : 0.0f;
                    acc += w;
                }
            }
            acc *= (double)cell * cell;
            sr += acc * b->lr[i], sg += acc * b->lg[i], sb += acc * b->lb[i];
        }
    }
    out[0] = (float)(sr * jb->inv_piz), out[1] = (float)(sg * jb->inv_piz), out[2] = (float)(sb * jb->inv_piz);
}

static void prefilter_row(void *user, size_t task, int thread)
{
    (void)thread;
    const pf_job *jb = user;
    const pf_source *src = jb->src;
    int n = jb->dst->size, face = (int)(task / (size_t)n), j = (int)(task % (size_t)n);
    float maxlod = (float)(src->levels - 1);
    for (int i = 0; i < n; i++) {
        bn_vec3f r = bn_v3d_to_f(bn_cube_dir_from_texel((bn_cube_face)face, i, j, n)), tb, bb;
        bn_basis3f(r, &tb, &bb);
        float acc[3] = {0, 0, 0};
        for (int k = 0; k < jb->count; k++) {
            const pf_sample *p = &jb->smp[k];
            float dx = p->x * tb.x + p->y * bb.x + p->z * r.x, dy = p->x * tb.y + p->y * bb.y + p->z * r.y,
                  dz = p->x * tb.z + p->y * bb.z + p->z * r.z;
            /* face and (s, t): OpenGL Table 8.19, as bn_cube_face_st_from_dirf */
            float ax = fabsf(dx), ay = fabsf(dy), az = fabsf(dz), sc, tc, ma;
            int f;
            if (ax >= ay && ax >= az) {
                ma = ax, f = dx >= 0.0f ? 0 : 1, sc = dx >= 0.0f ? -dz : dz, tc = -dy;
            } else if (ay >= az) {
                ma = ay, f = dy >= 0.0f ? 2 : 3, sc = dx, tc = dy >= 0.0f ? dz : -dz;
            } else {
                ma = az, f = dz >= 0.0f ? 4 : 5, sc = dz >= 0.0f ? dx : -dx, tc = -dy;
            }
            float inv = 1.0f / ma;
            sc *= inv, tc *= inv;
            float lod = p->lod + 0.75f * approx_log2(1.0f + sc * sc + tc * tc);
            lod = lod < 0.0f ? 0.0f : (lod > maxlod ? maxlod : lod);
            int l0 = (int)lod;
            float fl = lod - (float)l0, s = 0.5f * (sc + 1.0f), t = 0.5f * (tc + 1.0f), c0[3];
            fetch_bilinear(&src->lv[l0], f, s, t, c0);
            if (fl > 0.0f) {
                float c1[3];
                fetch_bilinear(&src->lv[l0 + 1], f, s, t, c1);
                for (int c = 0; c < 3; c++)
                    c0[c] += (c1[c] - c0[c]) * fl;
            }
            for (int c = 0; c < 3; c++)
                acc[c] += p->w * c0[c];
        }
        float *o = jb->dst->rgb + (((size_t)face * n + j) * n + i) * 3;
        for (int c = 0; c < 3; c++)
            o[c] = acc[c] * jb->inv_wsum;
        if (jb->br && jb->br->count) {
            float hot[3];
            bright_eval(jb, r, hot);
            for (int c = 0; c < 3; c++)
                o[c] += hot[c];
        }
    }
}

/* ---- roughness 0: the radiance resampled to the level's size ---- */

static bn_result resample_level(const bn_cube_chain *c, bn_cube_level *dst, bn_error *err)
{
    int n = dst->size;
    for (int k = 0; k < c->levels; k++) {
        const bn_cube_level *l = &c->level[k];
        if (l->size == n) { /* the box mip of that size: exact */
            memcpy(dst->rgb, l->rgb, (size_t)6 * n * n * 3 * sizeof(float));
            return BN_OK;
        }
    }
    const bn_cube_level *l0 = &c->level[0];
    if (l0->size > n) { /* a finer level: solid-angle-weighted means of blocks of b x b texels */
        int m = l0->size, b = m / n;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    double acc[3] = {0, 0, 0}, w = 0;
                    for (int y = j * b; y < (j + 1) * b; y++)
                        for (int x = i * b; x < (i + 1) * b; x++) {
                            double om = bn_cube_texel_solid_angle(x, y, m);
                            const float *p = l0->rgb + (((size_t)f * m + y) * m + x) * 3;
                            for (int q = 0; q < 3; q++)
                                acc[q] += om * p[q];
                            w += om;
                        }
                    float *o = dst->rgb + (((size_t)f * n + j) * n + i) * 3;
                    for (int q = 0; q < 3; q++)
                        o[q] = (float)(acc[q] / w);
                }
        return BN_OK;
    }
    pf_source src; /* a coarser input: bilinear lookups of level 0 */
    bn_result r = source_build(c, INFINITY, &src, err);
    if (r != BN_OK)
        return r;
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++)
                fetch_bilinear(&src.lv[0], f, (i + 0.5f) / n, (j + 0.5f) / n,
                               dst->rgb + (((size_t)f * n + j) * n + i) * 3);
    source_free(&src);
    return BN_OK;
}

bn_result bake_prefilter_ggx(const bn_cube_chain *radiance, int size, const double *roughness, int levels,
                             int samples, int threads, bn_cube_chain *out, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bake_prefilter_ggx: no output chain");
    memset(out, 0, sizeof *out);
    if (!radiance || radiance->levels < 1 || !radiance->level || !radiance->level[0].rgb)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bake_prefilter_ggx: empty radiance chain");
    for (int k = 0; k < radiance->levels; k++) {
        int want = radiance->level[0].size >> k;
        if (radiance->level[k].size != (want > 1 ? want : 1) || !radiance->level[k].rgb)
            return bn_error_set(err, BN_ERR_INVALID_ARG, "bake_prefilter_ggx: level %d of the radiance chain has face %d",
                                k, radiance->level[k].size);
    }
    if (size < 1 || size > BN_EXR_MAX_FACE || (size & (size - 1)))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bake_prefilter_ggx: face size %d is not a power of two in 1..%d",
                            size, (int)BN_EXR_MAX_FACE);
    if (levels < 1 || levels > BN_EXR_MAX_LEVELS || !roughness)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bake_prefilter_ggx: %d levels (1..%d)", levels,
                            (int)BN_EXR_MAX_LEVELS);
    int any_rough = 0;
    for (int i = 0; i < levels; i++) {
        if (!(roughness[i] >= 0.0 && roughness[i] <= 1.0))
            return bn_error_set(err, BN_ERR_INVALID_ARG, "bake_prefilter_ggx: roughness[%d] = %g is outside [0, 1]", i,
                                roughness[i]);
        any_rough |= roughness[i] > 0.0;
    }
    if (samples <= 0)
        samples = PREFILTER_DEFAULT_SAMPLES;
    if (samples > (1 << 20))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bake_prefilter_ggx: %d samples (at most 2^20)", samples);
    bn_result r = bn_cube_chain_alloc(out, size, levels, 0, err);
    if (r != BN_OK)
        return r;
    /* the split: hot texels B; the clipped rest S (and its mips) for FIS */
    pf_bright br;
    memset(&br, 0, sizeof br);
    float tau = INFINITY;
    pf_source fis;
    memset(&fis, 0, sizeof fis);
    if (any_rough && (r = bright_split(radiance, &br, &tau, err)) == BN_OK)
        r = source_build(radiance, tau, &fis, err);
    for (int i = 0; i < levels && r == BN_OK; i++) {
        bn_cube_level *dst = &out->level[i];
        if (roughness[i] <= 0.0) {
            r = resample_level(radiance, dst, err);
            continue;
        }
        /* samples per texel: `samples` down to half the radiance's face size,
         * twice as many per further halving (a quarter of the texels) */
        long count = samples;
        for (int sz = dst->size; 2 * sz < (int)fis.n0 && count < (1L << 20); sz *= 2)
            count *= 2;
        count = count > (1L << 20) ? (1L << 20) : count;
        double alpha = bn_ggx_alpha(roughness[i]), wsum = 0.0;
        pf_sample *smp = sample_set(alpha, (int)count, fis.n0, &wsum);
        if (!smp) {
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %ld prefilter samples", count);
            break;
        }
        /* hot texels within 6 alpha + 2 texels of R, where the lobe is sharper
         * than 4 texels, are integrated on m x m cells per texel */
        double texel = 2.0 / fis.n0;
        int cells = (int)ceil(4.0 * texel / alpha);
        cells = cells <= 1 ? 1 : (cells > 8 ? 8 : cells + (cells & 1)); /* even: cells align with texel edges */
        pf_job jb = {&fis, smp, (int)count, (float)(1.0 / wsum), &br, (float)(alpha * alpha),
                     (float)(1.0 / (BN_PI * lobe_integral(alpha))), (float)cos(fmin(6.0 * alpha + 2.0 * texel, BN_PI)),
                     cells, fis.n0, dst};
        if (scn_parallel_for(threads, (size_t)6 * dst->size, prefilter_row, &jb) != BN_OK)
            r = bn_error_set(err, BN_ERR_INTERRUPTED, "interrupted");
        free(smp);
    }
    source_free(&fis);
    bright_free(&br);
    if (r != BN_OK)
        bn_cube_chain_free(out);
    return r;
}
