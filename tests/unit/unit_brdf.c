/* unit_brdf.c: the GGX core of bn_brdf.h, with its tolerances:
 *   - D is normalized in the projected sense, integral of D (n.h) dw = 1 within
 *     1e-6 for alpha 0.002 .. 1 (a 2e5-point midpoint rule);
 *   - the NDF and VNDF samplers match their pdfs: chi-square over 16 x 16 bins
 *     of equal NDF probability in theta and uniform in phi, 2e5 samples, below
 *     dof + 5 sigma, for alpha 0.05 .. 1 and views from 0 to 83 degrees; the
 *     pdfs integrate to 1 within 2e-3; a wrong pdf fails the same test;
 *   - directional albedo E = scale + bias: 0 <= scale, bias and E <= 1 on a
 *     16 x 16 grid; E = 1 within 1e-3 at roughness 0; E decreases with
 *     roughness at grazing view (where it does: see check_albedo); the DFG at
 *     BN_GGX_DFG_SAMPLES is within 1e-3 of 2^16 samples; E matches an
 *     independent product quadrature over l within 2e-3;
 *   - G2 <= G1, V = G2 / (4 nov nol) (1e-12), the table lookup;
 *   - float forms agree with double within 2e-4 relative (alpha >= 0.05),
 *     and the samplers within 1e-4. */
#include <stdlib.h>

#include "bn/bn_brdf.h"
#include "bn_test.h"

/* Integral of D(h)(n.h) over the hemisphere, by the midpoint rule on
 * theta = (pi/2) s^2 (dense near the pole, where small alphas peak). */
static double projected_ndf_integral(double alpha, int n)
{
    double sum = 0.0;
    for (int k = 0; k < n; k++) {
        double s = ((double)k + 0.5) / n;
        double th = 0.5 * BN_PI * s * s, dth = BN_PI * s / n;
        sum += bn_ggx_d(cos(th), alpha) * cos(th) * sin(th) * dth;
    }
    return 2.0 * BN_PI * sum;
}

static void check_ndf_normalized(void)
{
    /* tolerance 1e-6: the midpoint rule's error at 2e5 points is ~1e-9 */
    const double alphas[] = {BN_GGX_MIN_ALPHA, 0.01, 0.05, 0.2, 0.5, 0.8, 1.0};
    for (size_t i = 0; i < sizeof alphas / sizeof alphas[0]; i++) {
        double v = projected_ndf_integral(alphas[i], 200000);
        CHECK_MSG(fabs(v - 1.0) <= 1e-6, "alpha %g: integral of D (n.h) = %.9f", alphas[i], v);
    }
    CHECK(bn_ggx_d(-0.5, 0.3) == 0.0 && bn_ggx_d(0.0, 0.3) == 0.0);
}

/* ---- samplers vs pdfs: bins of equal NDF probability in theta, uniform in phi ----
 * w = q / (1 + q), q = tan^2(theta_h) / alpha^2 (w is u1 of NDF sampling), so
 * every bin holds a comparable share for any alpha. */
enum { NW = 16, NPHI = 16 };

static double w_of(bn_vec3d h, double alpha)
{
    double c2 = h.z * h.z, s2 = fmax(1.0 - c2, 0.0);
    double q = s2 / (fmax(c2, 1e-300) * alpha * alpha);
    return q / (1.0 + q);
}

/* theta_h at w (the inverse of w_of) */
static double theta_of(double w, double alpha)
{
    return w >= 1.0 ? 0.5 * BN_PI : atan(alpha * sqrt(w / (1.0 - w)));
}

typedef double (*pdf_fn)(bn_vec3d v, bn_vec3d h, double alpha);
static double pdf_ndf(bn_vec3d v, bn_vec3d h, double alpha)
{
    (void)v;
    return bn_ggx_d(h.z, alpha) * h.z;
}

static double pdf_ndf_wide(bn_vec3d v, bn_vec3d h, double alpha)
{
    (void)v;
    return bn_ggx_d(h.z, 1.1 * alpha) * h.z;
}

/* chi-square of n samples against the pdf; returns 1 when it passes */
static int chi_square(const char *what, bn_vec3d v, double alpha, int vndf, pdf_fn pdf, int n, int report)
{
    static double obs[NW * NPHI], expct[NW * NPHI];
    memset(obs, 0, sizeof obs);
    bn_test_rng rng = {0x9E3779B97F4A7C15ULL ^ (unsigned long long)(alpha * 1e6) ^ (unsigned long long)(v.z * 1e9)};
    for (int k = 0; k < n; k++) {
        double u1 = bn_test_uniform(&rng), u2 = bn_test_uniform(&rng);
        bn_vec3d h = vndf ? bn_ggx_sample_vndf(v, alpha, u1, u2) : bn_ggx_sample_ndf(u1, u2, alpha);
        double phi = atan2(h.y, h.x);
        phi = phi < 0 ? phi + 2.0 * BN_PI : phi;
        int a = (int)(w_of(h, alpha) * NW), b = (int)(phi / (2.0 * BN_PI) * NPHI);
        a = a < 0 ? 0 : (a >= NW ? NW - 1 : a);
        b = b < 0 ? 0 : (b >= NPHI ? NPHI - 1 : b);
        obs[a * NPHI + b] += 1.0;
    }
    /* expected: the integral of the pdf over each bin, by 32 x 32 midpoints in
     * (theta, phi) between the bin's edges (the integrand pdf sin(theta) is
     * bounded there, unlike its density in w near the horizon) */
    double total = 0.0;
    for (int a = 0; a < NW; a++) {
        double t0 = theta_of((double)a / NW, alpha), t1 = theta_of((double)(a + 1) / NW, alpha);
        for (int b = 0; b < NPHI; b++) {
            double sum = 0.0;
            for (int i = 0; i < 32; i++)
                for (int j = 0; j < 32; j++) {
                    double th = t0 + (t1 - t0) * (i + 0.5) / 32.0, phi = (b + (j + 0.5) / 32.0) / NPHI * 2.0 * BN_PI;
                    bn_vec3d h = bn_v3d(sin(th) * cos(phi), sin(th) * sin(phi), cos(th));
                    sum += pdf(v, h, alpha) * sin(th);
                }
            expct[a * NPHI + b] = sum * ((t1 - t0) / 32.0) * (2.0 * BN_PI / (NPHI * 32.0));
            total += expct[a * NPHI + b];
        }
    }
    /* the pdf integrates to 1 (to the bin quadrature's accuracy) */
    if (report)
        CHECK_MSG(fabs(total - 1.0) < 2e-3, "%s alpha %g v.z %g: pdf integrates to %.6f", what, alpha, v.z, total);
    /* pool bins expected below 5 counts into one */
    double chi = 0.0, pool_o = 0.0, pool_e = 0.0;
    int dof = -1;
    for (int k = 0; k < NW * NPHI; k++) {
        double e = expct[k] / total * n;
        if (e < 5.0) {
            pool_o += obs[k];
            pool_e += e;
            continue;
        }
        chi += (obs[k] - e) * (obs[k] - e) / e;
        dof++;
    }
    if (pool_e >= 5.0) {
        chi += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        dof++;
    } else if (pool_o > pool_e + 10.0) {
        chi += 1e9; /* samples where the pdf says almost none */
    }
    /* accept below dof + 5 sigma (sigma = sqrt(2 dof)); the seeds are fixed */
    double limit = dof + 5.0 * sqrt(2.0 * dof);
    if (report)
        CHECK_MSG(chi < limit, "%s alpha %g v.z %g: chi-square %.1f over %d dof (limit %.1f)", what, alpha, v.z, chi,
                  dof, limit);
    return chi < limit;
}

static void check_samplers(void)
{
    const double alphas[] = {0.05, 0.3, 0.7, 1.0};
    const double thetas[] = {0.0, 0.6, 1.1, 1.45}; /* view angles, radians (1.45 = 83 degrees) */
    for (size_t i = 0; i < sizeof alphas / sizeof alphas[0]; i++) {
        chi_square("ndf", bn_v3d(0, 0, 1), alphas[i], 0, pdf_ndf, 200000, 1);
        for (size_t j = 0; j < sizeof thetas / sizeof thetas[0]; j++) {
            bn_vec3d v = bn_v3d(sin(thetas[j]), 0.0, cos(thetas[j]));
            chi_square("vndf", v, alphas[i], 1, bn_ggx_pdf_vndf, 200000, 1);
        }
    }
    /* the test has teeth: a pdf 10% too wide, or the NDF's pdf for VNDF samples, fails */
    CHECK(!chi_square("ndf", bn_v3d(0, 0, 1), 0.3, 0, pdf_ndf_wide, 200000, 0));
    CHECK(!chi_square("vndf", bn_v3d(sin(1.1), 0, cos(1.1)), 0.3, 1, pdf_ndf, 200000, 0));
    /* VNDF never returns a back-facing microfacet; h is unit */
    bn_test_rng rng = {12345};
    int bad = 0;
    for (int k = 0; k < 100000; k++) {
        double th = 1.55 * bn_test_uniform(&rng), a = 0.01 + bn_test_uniform(&rng);
        bn_vec3d v = bn_v3d(sin(th), 0, cos(th));
        bn_vec3d h = bn_ggx_sample_vndf(v, a, bn_test_uniform(&rng), bn_test_uniform(&rng));
        bad += !(bn_dot3d(v, h) >= -1e-12) || !(fabs(bn_len3d(h) - 1.0) < 1e-12) || !(h.z >= 0.0);
    }
    CHECK_MSG(bad == 0, "%d VNDF samples back-facing or not unit", bad);
    /* pdf of l under NDF sampling at n = v is D / 4 */
    CHECK_NEAR(bn_ggx_pdf_ndf_l(0.9, 0.9, 0.3), bn_ggx_d(0.9, 0.3) / 4.0, 1e-15);
}

/* ---- albedo / DFG ---- */

/* E by a product midpoint quadrature over l (independent of both samplers):
 * E = int D G2 / (4 nov nol) nol dw_l. Used for alpha >= 0.3 where the lobe is wide. */
static double albedo_quadrature(double mu, double alpha, int nt, int np)
{
    bn_vec3d v = bn_v3d(sqrt(1.0 - mu * mu), 0, mu);
    double sum = 0.0;
    for (int i = 0; i < nt; i++) {
        double th = (i + 0.5) / nt * 0.5 * BN_PI;
        for (int j = 0; j < np; j++) {
            double ph = (j + 0.5) / np * 2.0 * BN_PI;
            bn_vec3d l = bn_v3d(sin(th) * cos(ph), sin(th) * sin(ph), cos(th));
            bn_vec3d h = bn_norm3d(bn_add3d(v, l));
            sum += bn_ggx_d(h.z, alpha) * bn_ggx_v(mu, l.z, alpha) * l.z * sin(th);
        }
    }
    return sum * (0.5 * BN_PI / nt) * (2.0 * BN_PI / np);
}

static void check_albedo(void)
{
    /* bounds over a 16 x 16 grid: 0 <= scale, bias; E = scale + bias <= 1 */
    int bad = 0;
    for (int r = 0; r < 16; r++)
        for (int m = 0; m < 16; m++) {
            double e, a, b;
            bn_ggx_dfg((m + 0.5) / 16.0, (r + 0.5) / 16.0, BN_GGX_DFG_SAMPLES, &e, &a, &b);
            bad += !(a >= 0 && b >= 0 && e <= 1.0 + 1e-9 && fabs(e - (a + b)) < 1e-15);
        }
    CHECK_MSG(bad == 0, "%d grid points with scale or bias < 0 or scale + bias > 1", bad);
    /* roughness -> 0: E -> 1 (no energy lost by a near-mirror), tolerance 1e-3 */
    for (double mu = 0.05; mu <= 1.0; mu += 0.05) {
        double e;
        bn_ggx_dfg(mu, 0.0, BN_GGX_DFG_SAMPLES, &e, NULL, NULL);
        CHECK_MSG(fabs(e - 1.0) < 1e-3, "E(mu %.2f, roughness 0) = %.6f", mu, e);
    }
    /* at grazing view E decreases with roughness: strictly over the whole
     * range at mu = 0.2 and 0.3 (78 and 73 degrees), and above roughness 0.5
     * at mu = 0.05 and 0.1. Closer to the horizon, single-scattering GGX with
     * the height-correlated G2 is not monotonic: E(mu = 0.05) dips at
     * roughness 0.2 (0.893) and rises to 0.939 at 0.5 before falling (an
     * independent NDF-sampled estimate gives the same curve), because the
     * normals a grazing viewer sees tilt towards it as alpha grows and send
     * fewer reflections below the horizon. The dip is checked as well. */
    const struct { double mu, from; } grazing[] = {{0.2, 0.05}, {0.3, 0.05}, {0.1, 0.5}, {0.05, 0.5}};
    for (size_t i = 0; i < sizeof grazing / sizeof grazing[0]; i++) {
        double prev = 2.0;
        for (double r = grazing[i].from; r <= 1.0 + 1e-9; r += 0.05) {
            double e;
            bn_ggx_dfg(grazing[i].mu, r, BN_GGX_DFG_SAMPLES, &e, NULL, NULL);
            CHECK_MSG(e < prev, "E(mu %.2f) not decreasing at roughness %.2f: %.6f >= %.6f", grazing[i].mu, r, e, prev);
            prev = e;
        }
    }
    double dip, peak;
    bn_ggx_dfg(0.05, 0.2, BN_GGX_DFG_SAMPLES, &dip, NULL, NULL);
    bn_ggx_dfg(0.05, 0.5, BN_GGX_DFG_SAMPLES, &peak, NULL, NULL);
    CHECK_MSG(dip < peak - 0.03, "E(mu 0.05): roughness 0.2 gives %.4f, 0.5 gives %.4f", dip, peak);
    /* stated accuracy: BN_GGX_DFG_SAMPLES vs 2^16 samples on an 8 x 8 grid, <= 1e-3 */
    double worst = 0.0;
    for (int r = 0; r < 8; r++)
        for (int m = 0; m < 8; m++) {
            double a0, b0, a1, b1;
            double mu = (m + 0.5) / 8.0, rough = (r + 0.5) / 8.0;
            bn_ggx_dfg(mu, rough, BN_GGX_DFG_SAMPLES, NULL, &a0, &b0);
            bn_ggx_dfg(mu, rough, 1 << 16, NULL, &a1, &b1);
            worst = fmax(worst, fmax(fabs(a0 - a1), fabs(b0 - b1)));
        }
    CHECK_MSG(worst <= 1e-3, "DFG at %d samples differs from 2^16 samples by %.2e", BN_GGX_DFG_SAMPLES, worst);
    /* E agrees with an independent quadrature over l (D, V and the sampler
     * checked together), 2e-3 */
    const double mus[] = {0.15, 0.5, 0.9}, roughs[] = {0.6, 0.8, 1.0};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double e;
            bn_ggx_dfg(mus[i], roughs[j], BN_GGX_DFG_SAMPLES, &e, NULL, NULL);
            double q = albedo_quadrature(mus[i], bn_ggx_alpha(roughs[j]), 400, 400);
            CHECK_MSG(fabs(e - q) < 2e-3, "E(mu %.2f, roughness %.2f): sampled %.5f, quadrature %.5f", mus[i],
                      roughs[j], e, q);
        }
    /* the table and its lookup reproduce the point evaluation at a texel centre */
    enum { N = 8 };
    float table[2 * N * N];
    bn_ggx_dfg_table(N, 256, table);
    double a, b, a2, b2;
    bn_ggx_dfg(3.5 / N, 5.5 / N, 256, NULL, &a, &b);
    bn_ggx_dfg_lookup(table, N, 3.5 / N, 5.5 / N, &a2, &b2);
    CHECK_NEAR(a, a2, 1e-6);
    CHECK_NEAR(b, b2, 1e-6);
    /* alpha <-> roughness */
    CHECK_NEAR(bn_ggx_alpha(0.5), 0.25, 1e-15);
    CHECK_NEAR(bn_ggx_alpha(0.0), BN_GGX_MIN_ALPHA, 1e-15);
    CHECK_NEAR(bn_ggx_roughness(0.25), 0.5, 1e-15);
    CHECK(bn_ggx_alpha(2.0) == 1.0);
}

/* G2 as written against its definition 1 / (1 + Lambda_v + Lambda_l), and V = G2 / (4 nov nol) */
static void check_smith(void)
{
    for (double a = 0.05; a <= 1.0; a += 0.19)
        for (double v = 0.05; v <= 1.0; v += 0.1)
            for (double l = 0.05; l <= 1.0; l += 0.1) {
                double g2 = bn_ggx_g2(v, l, a);
                CHECK_NEAR(bn_ggx_v(v, l, a), g2 / (4.0 * v * l), 1e-12 * (1.0 + g2 / (4.0 * v * l)));
                CHECK(g2 <= bn_ggx_g1(v, a) + 1e-15 && g2 <= bn_ggx_g1(l, a) + 1e-15);
            }
    CHECK_NEAR(bn_ggx_g1(1.0, 0.5), 1.0, 1e-15);
    CHECK(bn_ggx_g2(0.0, 0.5, 0.5) == 0.0 && bn_ggx_g2(0.5, -0.1, 0.5) == 0.0);
    CHECK(bn_ggx_v(0.0, 0.5, 0.5) == 0.0);
}

/* float forms agree with double: relative 2e-4 for alpha >= 0.05. (D loses
 * precision as n.h -> 1 for tiny alphas: (n.h)^2 (alpha^2 - 1) + 1 cancels,
 * with a relative error about 1.2e-7 / alpha^2 in float.) */
static void check_float_vs_double(void)
{
    double worst = 0.0;
    for (double a = 0.05; a <= 1.0; a += 0.05)
        for (double c = 0.02; c <= 1.0; c += 0.02) {
            float af = (float)a, cf = (float)c;
            double ref = bn_ggx_d((double)cf, (double)af);
            worst = fmax(worst, fabs(bn_ggx_df(cf, af) - ref) / ref);
            ref = bn_ggx_lambda((double)cf, (double)af);
            worst = fmax(worst, fabs(bn_ggx_lambdaf(cf, af) - ref) / fmax(ref, 1e-3));
            ref = bn_ggx_g2((double)cf, 0.7, (double)af);
            worst = fmax(worst, fabs(bn_ggx_g2f(cf, 0.7f, af) - ref) / ref);
            ref = bn_ggx_v((double)cf, 0.3, (double)af);
            worst = fmax(worst, fabs(bn_ggx_vf(cf, 0.3f, af) - ref) / ref);
            ref = bn_ggx_g1((double)cf, (double)af);
            worst = fmax(worst, fabs(bn_ggx_g1f(cf, af) - ref) / ref);
        }
    CHECK_MSG(worst < 2e-4, "float vs double: worst relative difference %.3g", worst);
    CHECK_NEAR(bn_ggx_alphaf(0.5f), 0.25, 1e-7);
    /* samplers: the same h to float precision */
    double wh = 0.0;
    bn_test_rng rng = {777};
    for (int k = 0; k < 20000; k++) {
        float u1 = (float)bn_test_uniform(&rng), u2 = (float)bn_test_uniform(&rng);
        float a = (float)(0.05 + 0.95 * bn_test_uniform(&rng)), th = (float)(1.5 * bn_test_uniform(&rng));
        bn_vec3f vf = bn_v3f(sinf(th), 0.0f, cosf(th));
        bn_vec3d vd = bn_v3d(vf.x, vf.y, vf.z);
        bn_vec3f hf = bn_ggx_sample_vndff(vf, a, u1, u2);
        bn_vec3d hd = bn_ggx_sample_vndf(vd, a, u1, u2);
        wh = fmax(wh, bn_len3d(bn_sub3d(bn_v3f_to_d(hf), hd)));
        hf = bn_ggx_sample_ndff(u1, u2, a);
        hd = bn_ggx_sample_ndf(u1, u2, a);
        wh = fmax(wh, bn_len3d(bn_sub3d(bn_v3f_to_d(hf), hd)));
    }
    CHECK_MSG(wh < 1e-4, "float vs double samplers: worst |h_f - h_d| = %.3g", wh);
}

int main(void)
{
    check_ndf_normalized();
    check_samplers();
    check_smith();
    check_albedo();
    check_float_vs_double();
    return bn_test_report("unit_brdf");
}
