/* fresnel.c: `burnish bench fresnel`: error of every Fresnel model against
 * the spectral truth, and its CPU cost per RGB evaluation.
 *
 * Errors: absolute, over `samples` values of mu uniform in [0, 1], float path.
 * Cost: each model's float kernel (bn_fresnel.h, inlined here as in any C
 * caller) over 4096 random mu in cache, repeated until --evals evaluations,
 * median of --runs runs; each model's cost also as a ratio to Schlick measured
 * in the same run. The parameters are those fitted to chromium (a typical
 * low-F0 metal); the cost of these forms does not depend on the values.
 * Every kernel is the same loop: per mu, three per-channel calls whose
 * results are stored (the loop bodies are noinline, the stores are kept by an
 * asm barrier). "Where the time goes" times parts and variants in the same
 * runs: the loop alone, Schlick without its clamps, powf alone, the fast pow
 * alone, Lazanyi with powf (the form before bn_fastmath.h) and the RGB form.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_atomic.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_math.h"
#include "bn/bn_timer.h"
#include "harness.h"

static const char help[] =
    "usage: burnish bench fresnel [options]\n"
    "\n"
    "Error of every Fresnel model (max and mean absolute error over mu in [0, 1]\n"
    "against the spectral truth, per metal and channel), the same at 630/532/465 nm,\n"
    "the CPU cost of each model in ns per RGB evaluation (median of runs), and the\n"
    "targets of the project, each marked PASS or FAIL.\n"
    "\n"
    "  --csv FILE        write every number as CSV\n"
    "  --markdown FILE   write the tables as Markdown (docs/fresnel.md embeds them)\n"
    "  --plot FILE.png   error vs angle for Al, Au, Cr, Cu, Ag and error vs cost (gnuplot)\n"
    "  --samples N       samples of mu for the errors (>= 1000, default 2049)\n"
    "  --evals N         RGB evaluations per timing run (default 10000000)\n"
    "  --runs N          timing runs; the median is reported (default 7)\n"
    "  --fresnel-error E budget for the model-choice target (default 0.005)\n"
    "  --data-dir DIR    where metals/ and cie/ are\n"
    "  -h, --help\n";

/* ---- cost kernels ---- */
enum { NMU = 4096 };

typedef struct cost_params {
    float f0[3], a[3], alpha[3], tint[3], t[3], ra[3], n[3], k[3];
    float lut[3][BN_FRESNEL_LUT_SIZE];
} cost_params;

typedef void (*kernel_fn)(const cost_params *p, const float *mu, float *out);

#define KERNEL(name, EXPR)                                                     \
    __attribute__((noinline)) static void name(const cost_params *p, const float *mu, float *out) \
    {                                                                          \
        for (int i = 0; i < NMU; i++) {                                        \
            float m = mu[i];                                                   \
            for (int c = 0; c < 3; c++)                                        \
                out[3 * i + c] = (EXPR);                                       \
        }                                                                      \
    }

KERNEL(k_schlick, bn_fresnel_schlick_f(p->f0[c], m))
KERNEL(k_f82tint, bn_fresnel_f82tint_f(p->f0[c], p->tint[c], m))
KERNEL(k_lazanyi, bn_fresnel_lazanyi_f(p->f0[c], p->a[c], p->alpha[c], m))
KERNEL(k_rational, bn_fresnel_rational_f(p->f0[c], p->t[c], p->ra[c], m))
KERNEL(k_lut, bn_fresnel_lut_f(p->lut[c], BN_FRESNEL_LUT_SIZE, m))
KERNEL(k_conductor, bn_fresnel_conductor_f(p->n[c], p->k[c], m))

/* ---- where the time goes: parts and variants, timed in the same loop ---- */

/* The Lazanyi float form as it was before bn_fastmath.h: glibc powf per
 * channel, the same guards and clamps. */
static inline float lazanyi_powf_f(float f0, float a, float alpha, float mu)
{
    mu = bn__clamp_mu_f(mu);
    float x = 1.0f - mu, x2 = x * x;
    float corr = (alpha > 0.0f && a - a == 0.0f) ? a * mu * powf(x, alpha) : 0.0f;
    return bn__clamp_out_f(f0 + (1.0f - f0) * (x2 * x2 * x) - corr, f0);
}
/* Schlick's arithmetic alone: no clamp of mu, no clamp of the result. */
static inline float schlick_raw_f(float f0, float mu)
{
    float x = 1.0f - mu, x2 = x * x;
    return f0 + (1.0f - f0) * (x2 * x2 * x);
}

KERNEL(k_loop, ((void)p, m))
KERNEL(k_schlick_raw, schlick_raw_f(p->f0[c], m))
KERNEL(k_powf, powf(1.0f - m, p->alpha[c]))
KERNEL(k_pow_fast, bn__exp2x64_f(p->alpha[c] * bn__log2x64_f(1.0f - m)))
KERNEL(k_lazanyi_powf, lazanyi_powf_f(p->f0[c], p->a[c], p->alpha[c], m))

/* The RGB form: one call per mu instead of three (the only kernel here that
 * is not a per-channel call). */
__attribute__((noinline)) static void k_lazanyi_rgb(const cost_params *p, const float *mu, float *out)
{
    for (int i = 0; i < NMU; i++)
        bn_fresnel_lazanyi_rgb_f(p->f0, p->a, p->alpha, mu[i], out + 3 * i);
}

typedef struct cost_row {
    const char *name;
    const char *what;
    kernel_fn fn;
    double ns;      /* median ns per RGB evaluation */
    double ratio;   /* to schlick, median of per-run ratios */
    double worst;   /* worst max error over the 16 metals of the matching fit */
    int fit;        /* index into the study's fits */
} cost_row;

static void measure_costs(cost_row *rows, int nrows, const cost_params *p, long evals, int runs)
{
    static float mu[NMU], out[3 * NMU];
    unsigned s = 12345u;
    for (int i = 0; i < NMU; i++) {
        s = s * 1664525u + 1013904223u;
        mu[i] = (float)(s >> 8) / 16777216.0f;
    }
    long reps = (evals + NMU - 1) / NMU;
    double t[64][16], ratio[64][16];
    if (runs > 64)
        runs = 64;
    for (int r = 0; r < runs; r++) {
        /* one run times every model back to back, so the ratios compare models
         * measured under the same machine load */
        for (int m = 0; m < nrows; m++) {
            double t0 = bn_time_now();
            for (long k = 0; k < reps; k++) {
                rows[m].fn(p, mu, out);
                __asm__ volatile("" : : "r"(out) : "memory");
            }
            t[r][m] = (bn_time_now() - t0) / ((double)reps * NMU) * 1e9;
        }
        for (int m = 0; m < nrows; m++)
            ratio[r][m] = t[r][m] / t[r][0];
    }
    for (int m = 0; m < nrows; m++) {
        double v[64], q[64];
        for (int r = 0; r < runs; r++) {
            v[r] = t[r][m];
            q[r] = ratio[r][m];
        }
        rows[m].ns = bn_median(v, runs);
        rows[m].ratio = bn_median(q, runs);
    }
}

/* ---- monochromatic comparison (docs/methods.md §1.5) ---- */
static const double mono_wl[3] = {630.0, 532.0, 465.0};

static const char *const target_pass[2] = {"FAIL", "PASS"};

typedef struct target {
    char text[200];
    char value[120];
    int pass;
    int stretch;
} target;

static int write_plot(const char *png, const bn_fresnel_study *st, const cost_row *rows, int nrows, bn_error *err)
{
    char dir[512];
    if (bn_bench_tempdir(dir, sizeof dir) != 0) {
        bn_error_set(err, BN_ERR_IO, "cannot make a temporary directory");
        return -1;
    }
    static const char *plot_metals[5] = {"Al", "Au", "Cr", "Cu", "Ag"};
    static const bn_fresnel_fit_method plot_fits[] = {BN_FIT_SCHLICK, BN_FIT_F82_TINT, BN_FIT_LAZANYI_MINIMAX,
                                                      BN_FIT_RATIONAL, BN_FIT_LUT, BN_FIT_CONDUCTOR};
    enum { NPF = (int)(sizeof plot_fits / sizeof plot_fits[0]) };
    int rc = -1;
    char path[640];
    for (int pm = 0; pm < 5; pm++) {
        int mi = bn_metal_find(plot_metals[pm]);
        const bn_metal_study *m = &st->s[mi];
        snprintf(path, sizeof path, "%s/angle-%s.dat", dir, plot_metals[pm]);
        FILE *f = fopen(path, "w");
        if (!f)
            goto out;
        for (int i = 0; i <= 900; i++) {
            double th = 0.1 * i, mu = cos(th * BN_PI / 180.0), T[3];
            bn_fresnel_truth_eval(&m->truth, mu, T);
            fprintf(f, "%.2f", th);
            for (int k = 0; k < NPF; k++) {
                double e = 0.0;
                for (int c = 0; c < 3; c++)
                    e = fmax(e, fabs(bn_fresnel_model_eval_f(&m->model[plot_fits[k]], c, (float)mu) - T[c]));
                fprintf(f, " %.6g", fmax(e, 1e-6));
            }
            fputc('\n', f);
        }
        fclose(f);
    }
    snprintf(path, sizeof path, "%s/cost.dat", dir);
    FILE *f = fopen(path, "w");
    if (!f)
        goto out;
    for (int k = 0; k < nrows; k++)
        fprintf(f, "%s %.6g %.6g\n", rows[k].name, rows[k].ns, fmax(rows[k].worst, 1e-6));
    fclose(f);
    char *body = NULL;
    size_t len = 0;
    f = open_memstream(&body, &len);
    if (!f)
        goto out;
    fprintf(f, "set multiplot layout 2,3 title 'Fresnel models vs the spectral truth (max abs error over R,G,B; linear sRGB)'\n");
    fprintf(f, "set logscale y\nset format y '10^{%%L}'\nset yrange [1e-6:1]\nset xrange [0:90]\nset grid\n"
               "set xlabel 'angle of incidence (degrees)'\nset ylabel 'abs error'\nset key top left font ',8'\n");
    static const char *labels[NPF] = {"Schlick", "F82-tint", "Lazanyi minimax", "rational (ours)", "LUT 64", "effective n,k"};
    for (int pm = 0; pm < 5; pm++) {
        fprintf(f, "set title '%s'\nplot ", plot_metals[pm]);
        for (int k = 0; k < NPF; k++)
            fprintf(f, "%s'%s/angle-%s.dat' using 1:%d with lines lw 2 title '%s'", k ? ", " : "", dir,
                    plot_metals[pm], k + 2, labels[k]);
        fputc('\n', f);
    }
    fprintf(f, "set title 'error vs cost (worst of 16 metals)'\nset logscale x\nset xrange [*:*]\n"
               "set xlabel 'ns per RGB evaluation (CPU, median)'\nset ylabel 'worst max abs error'\n"
               "plot '%s/cost.dat' using 2:3 with points pt 7 ps 1.5 notitle, "
               "'' using 2:3:1 with labels offset 0,1 notitle\n",
               dir);
    fprintf(f, "unset multiplot\n");
    fclose(f);
    snprintf(path, sizeof path, "%s/plot.gp", dir);
    rc = bn_bench_gnuplot_png(path, png, 1500, 900, body, err);
    free(body);
out:
    if (rc != 0 && err->msg[0] == '\0')
        bn_error_set(err, BN_ERR_IO, "cannot write plot data in %s", dir);
    bn_bench_rmtree(dir);
    return rc;
}

/* The columns of the error tables. */
static const bn_fresnel_fit_method cols[] = {BN_FIT_SCHLICK, BN_FIT_F82_TINT, BN_FIT_LAZANYI_ALPHA6,
                                             BN_FIT_LAZANYI_MINIMAX, BN_FIT_RATIONAL, BN_FIT_LUT,
                                             BN_FIT_CONDUCTOR};
enum { NC = (int)(sizeof cols / sizeof cols[0]) };
static const char *short_names[NC] = {"schlick", "f82tint", "lazanyi6", "lazanyi", "rational", "lut64", "eff-nk"};
static const char ch_name[3] = {'R', 'G', 'B'};

/* What the CSV and Markdown files show, for bn_bench_write_table. */
typedef struct tables {
    const bn_fresnel_study *st;
    const cost_row *rows;
    int nr, nall;
    const target *tg;
    int nt;
    const double *worst;
    int samples, runs;
    long evals;
    double budget;
} tables;

static void write_tables(const void *user, FILE *f, int csv)
{
    const tables *t = user;
    const bn_fresnel_study *stp = t->st;
    const bn_metal_info *cat = bn_metal_catalog();
    const cost_row *rows = t->rows;
    const target *tg = t->tg;
    const double *worst = t->worst;
    const int NR = t->nr, NALL = t->nall, nt = t->nt, samples = t->samples, runs = t->runs;
    const long evals = t->evals;
    const double budget = t->budget;
    if (csv) {
        fprintf(f, "section,metal,model,channel,max_abs_error,mean_abs_error,argmax_mu,ns_per_rgb,ratio_to_schlick\n");
        for (int i = 0; i < BN_METAL_COUNT; i++)
            for (int fi = 0; fi < BN_FIT_METHOD_COUNT; fi++)
                for (int ch = 0; ch < 3; ch++) {
                    const bn_fresnel_error *e = &stp->s[i].error[fi];
                    fprintf(f, "error,%s,%s,%c,%.9g,%.9g,%.9g,,\n", cat[i].symbol,
                            bn_fresnel_fit_method_name((bn_fresnel_fit_method)fi), ch_name[ch], e->max[ch],
                            e->mean[ch], e->argmax_mu[ch]);
                }
        for (int k = 0; k < NR; k++)
            fprintf(f, "cost,,%s,,%.9g,,,%.6g,%.6g\n", rows[k].name, rows[k].worst, rows[k].ns, rows[k].ratio);
        for (int k = NR; k < NALL; k++)
            fprintf(f, "cost_part,,%s,,,,,%.6g,%.6g\n", rows[k].name, rows[k].ns, rows[k].ratio);
        return;
    }
    fprintf(f, "Max / mean absolute error against the spectral truth (%d samples of mu in [0, 1]):\n\n", samples);
    fprintf(f, "| metal | ch |");
    for (int k = 0; k < NC; k++)
        fprintf(f, " %s |", short_names[k]);
    fprintf(f, "\n|---|---|");
    for (int k = 0; k < NC; k++)
        fprintf(f, "---|");
    fputc('\n', f);
    for (int i = 0; i < BN_METAL_COUNT; i++)
        for (int ch = 0; ch < 3; ch++) {
            fprintf(f, "| %s | %c |", cat[i].symbol, ch_name[ch]);
            for (int k = 0; k < NC; k++)
                fprintf(f, " %.4f / %.4f |", stp->s[i].error[cols[k]].max[ch], stp->s[i].error[cols[k]].mean[ch]);
            fputc('\n', f);
        }
    fprintf(f, "| **worst** | |");
    for (int k = 0; k < NC; k++)
        fprintf(f, " **%.4f** |", worst[k]);
    fprintf(f, "\n\nCPU cost per RGB evaluation (float, %ld evaluations per run, median of %d runs):\n\n", evals, runs);
    fprintf(f, "| model | ns / RGB | × Schlick | worst error | form |\n|---|---|---|---|---|\n");
    for (int k = 0; k < NR; k++)
        fprintf(f, "| %s | %.3f | %.2f | %.5f | %s |\n", rows[k].name, rows[k].ns, rows[k].ratio, rows[k].worst,
                rows[k].what);
    fprintf(f, "\nWhere the time goes (the same loop, inputs and runs; ratios to the same schlick):\n\n");
    fprintf(f, "| part | ns / RGB | × Schlick | what |\n|---|---|---|---|\n");
    for (int k = NR; k < NALL; k++)
        fprintf(f, "| %s | %.3f | %.2f | %s |\n", rows[k].name, rows[k].ns, rows[k].ratio, rows[k].what);
    fprintf(f, "\nTargets:\n\n| | target | measured |\n|---|---|---|\n");
    for (int i = 0; i < nt; i++)
        fprintf(f, "| %s | %s | %s |\n", target_pass[tg[i].pass], tg[i].text, tg[i].value);
    fprintf(f, "\nFitted models (the pick of the error budget %.3g, and the rational fit):\n\n", budget);
    fprintf(f, "| metal | F0 (r, g, b) | pick | max error | rational t | rational a |\n|---|---|---|---|---|---|\n");
    for (int i = 0; i < BN_METAL_COUNT; i++) {
        const bn_metal_study *m = &stp->s[i];
        const bn_fresnel_model *ra = &m->model[BN_FIT_RATIONAL];
        fprintf(f, "| %s | %.4f, %.4f, %.4f | %s | %.4f | %.4g, %.4g, %.4g | %.4f, %.4f, %.4f |\n",
                cat[i].symbol, m->truth.f0[0], m->truth.f0[1], m->truth.f0[2],
                bn_fresnel_kind_name(m->budget.kind), m->budget_error.max_all, ra->t[0], ra->t[1], ra->t[2],
                ra->a[0], ra->a[1], ra->a[2]);
    }
}

int bn_bench_fresnel(const bn_bench_io *io, int argc, char **argv)
{
    static const struct option opts[] = {
        {"csv", required_argument, 0, 'c'},      {"markdown", required_argument, 0, 'm'},
        {"plot", required_argument, 0, 'p'},     {"samples", required_argument, 0, 's'},
        {"evals", required_argument, 0, 'e'},    {"runs", required_argument, 0, 'r'},
        {"fresnel-error", required_argument, 0, 'b'}, {"data-dir", required_argument, 0, 'd'},
        {"help", no_argument, 0, 'h'},           {0, 0, 0, 0},
    };
    const char *csv = NULL, *md = NULL, *png = NULL, *data = NULL;
    int samples = BN_FRESNEL_DEFAULT_SAMPLES, runs = 7, evals_m = 0;
    long evals = 10000000;
    double budget = 0.005;
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (c) {
        case 'c': csv = optarg; break;
        case 'm': md = optarg; break;
        case 'p': png = optarg; break;
        case 's':
            if (!bn_bench_parse_int(io, "bench fresnel", "--samples", optarg, 1000, 1000000, &samples))
                return BN_BENCH_EXIT_USAGE;
            break;
        case 'e':
            if (!bn_bench_parse_int(io, "bench fresnel", "--evals", optarg, 4096, 2000000000, &evals_m))
                return BN_BENCH_EXIT_USAGE;
            evals = evals_m;
            break;
        case 'r':
            if (!bn_bench_parse_int(io, "bench fresnel", "--runs", optarg, 1, 64, &runs))
                return BN_BENCH_EXIT_USAGE;
            break;
        case 'b':
            if (!bn_bench_parse_double(io, "bench fresnel", "--fresnel-error", optarg, 0.0, 1.0, &budget))
                return BN_BENCH_EXIT_USAGE;
            break;
        case 'd': data = optarg; break;
        case 'h': return bn_bench_help(io, help, 1);
        default: return bn_bench_help(io, help, 0);
        }
    }
    if (!bn_bench_no_operands(io, "bench fresnel", argc, argv, optind))
        return BN_BENCH_EXIT_USAGE;
    const char *dir = io->data_dir(data);
    if (!dir) {
        bn_bench_error(io, "bench fresnel", "no data directory with metals/ found");
        return BN_BENCH_EXIT_INPUT;
    }
    static bn_fresnel_study st;
    bn_error err = {0};
    bn_result r = bn_fresnel_study_run(&st, dir, samples, budget, &err);
    if (r != BN_OK) {
        bn_bench_error(io, "bench fresnel", "%s", err.msg);
        return bn_bench_exit_code(r);
    }
    const bn_metal_info *cat = bn_metal_catalog();
    FILE *out = io->out;

    fprintf(out, "burnish bench fresnel: %d metals; truth = exact Fresnel of the measured n,k at every 1 nm\n"
                 "of %d-%d nm x CIE 1931 2deg x D65 -> linear sRGB; errors over %d values of mu in [0,1]\n\n",
            BN_METAL_COUNT, st.rgb.lambda0, st.rgb.lambda0 + st.rgb.count - 1, samples);
    fprintf(out, "Absolute error against the spectral truth, max / mean over mu:\n");
    fprintf(out, "%-6s", "metal");
    for (int k = 0; k < NC; k++)
        fprintf(out, " %17s", short_names[k]);
    fputc('\n', out);
    double worst[NC] = {0};
    for (int i = 0; i < BN_METAL_COUNT; i++) {
        const bn_metal_study *m = &st.s[i];
        for (int ch = 0; ch < 3; ch++) {
            fprintf(out, "%-3s %c ", cat[i].symbol, ch_name[ch]);
            for (int k = 0; k < NC; k++) {
                const bn_fresnel_error *e = &m->error[cols[k]];
                fprintf(out, "   %.5f/%.5f", e->max[ch], e->mean[ch]);
                worst[k] = fmax(worst[k], e->max[ch]);
            }
            fputc('\n', out);
        }
    }
    fprintf(out, "%-6s", "worst");
    for (int k = 0; k < NC; k++)
        fprintf(out, "   %.5f        ", worst[k]);
    fprintf(out, "\n\n");

    /* Monochromatic comparison. */
    fprintf(out, "Monochromatic curves at 630/532/465 nm (n,k interpolated; compare docs/methods.md §1.5,\n"
                 "whose Ag/Al/Au/Cu n,k come from pbrt-v4 and differ from these tables): max error\n");
    fprintf(out, "%-8s %-18s %-16s %-9s %-9s %-9s %s\n", "metal", "n, k", "schlick max/mean", "lazanyi6", "rational",
            "lazanyi", "lazanyi (alpha, a)");
    for (int i = 0; i < BN_METAL_COUNT; i++) {
        for (int w = 0; w < 3; w++) {
            double n3[3], k3[3];
            bn_metal_nk(&st.metals[i], mono_wl[w], &n3[0], &k3[0]);
            n3[1] = n3[2] = n3[0];
            k3[1] = k3[2] = k3[0];
            bn_fresnel_truth t;
            if (bn_fresnel_truth_nk(n3, k3, samples, &t, &err) != BN_OK)
                continue;
            bn_fresnel_model ms, m6, mr, mm;
            bn_fresnel_error es, e6, er, em;
            bn_fresnel_fit(&t, BN_FIT_SCHLICK, &ms);
            bn_fresnel_fit(&t, BN_FIT_LAZANYI_ALPHA6, &m6);
            bn_fresnel_fit(&t, BN_FIT_RATIONAL, &mr);
            bn_fresnel_fit(&t, BN_FIT_LAZANYI_MINIMAX, &mm);
            bn_fresnel_model_error(&ms, &t, &es);
            bn_fresnel_model_error(&m6, &t, &e6);
            bn_fresnel_model_error(&mr, &t, &er);
            bn_fresnel_model_error(&mm, &t, &em);
            fprintf(out, "%-3s %3.0f  %6.3f, %6.3f      %.4f/%.4f    %.4f    %.4f    %.4f    %.2f, %+.3f\n",
                    cat[i].symbol, mono_wl[w], n3[0], k3[0], es.max[0], es.mean[0], e6.max[0], er.max[0],
                    em.max[0], mm.alpha[0], mm.a[0]);
            bn_fresnel_truth_free(&t);
        }
    }
    fputc('\n', out);

    /* Cost. */
    int cr = bn_metal_find("Cr");
    const bn_metal_study *crs = &st.s[cr];
    cost_params p;
    memset(&p, 0, sizeof p);
    for (int ch = 0; ch < 3; ch++) {
        p.f0[ch] = (float)crs->truth.f0[ch];
        p.a[ch] = (float)crs->model[BN_FIT_LAZANYI_MINIMAX].a[ch];
        p.alpha[ch] = (float)crs->model[BN_FIT_LAZANYI_MINIMAX].alpha[ch];
        p.tint[ch] = (float)crs->model[BN_FIT_F82_TINT].tint[ch];
        p.t[ch] = (float)crs->model[BN_FIT_RATIONAL].t[ch];
        p.ra[ch] = (float)crs->model[BN_FIT_RATIONAL].a[ch];
        p.n[ch] = (float)crs->model[BN_FIT_CONDUCTOR].n[ch];
        p.k[ch] = (float)crs->model[BN_FIT_CONDUCTOR].k[ch];
        for (int i = 0; i < BN_FRESNEL_LUT_SIZE; i++)
            p.lut[ch][i] = (float)crs->model[BN_FIT_LUT].lut[ch][i];
    }
    /* rows[0 .. NR-1]: the models (the table, the targets, the plot);
     * rows[NR ..]: parts and variants, timed in the same runs (ratios to the
     * same Schlick). */
    cost_row rows[] = {
        {"schlick", "F0 + (1-F0)(1-mu)^5", k_schlick, 0, 0, 0, BN_FIT_SCHLICK},
        {"f82tint", "OpenPBR F82-tint (= lazanyi, alpha 6, x^6 by products)", k_f82tint, 0, 0, 0, BN_FIT_F82_TINT},
        {"lazanyi", "schlick - a mu (1-mu)^alpha, log2 once per mu + exp2 per channel", k_lazanyi, 0, 0, 0,
         BN_FIT_LAZANYI_MINIMAX},
        {"rational", "ours: rational + dip, 1 division", k_rational, 0, 0, 0, BN_FIT_RATIONAL},
        {"lut64", "64 entries in sqrt(mu), 1 sqrt", k_lut, 0, 0, 0, BN_FIT_LUT},
        {"exact", "exact conductor Fresnel, 2 sqrt + 3 div (k > n)", k_conductor, 0, 0, 0, BN_FIT_CONDUCTOR},
        {"loop", "the loop alone: out = mu (one load, three stores)", k_loop, 0, 0, 0, BN_FIT_SCHLICK},
        {"schlick-raw", "schlick without the clamps of mu and of the result", k_schlick_raw, 0, 0, 0, BN_FIT_SCHLICK},
        {"powf", "powf(1-mu, alpha) alone (glibc)", k_powf, 0, 0, 0, BN_FIT_LAZANYI_MINIMAX},
        {"pow-fast", "exp2(alpha log2(1-mu)) alone (bn_fastmath.h)", k_pow_fast, 0, 0, 0, BN_FIT_LAZANYI_MINIMAX},
        {"lazanyi-powf", "lazanyi with glibc powf per channel (the form before bn_fastmath.h)", k_lazanyi_powf, 0, 0,
         0, BN_FIT_LAZANYI_MINIMAX},
        {"lazanyi-rgb", "bn_fresnel_lazanyi_rgb_f: one call per mu for the three channels", k_lazanyi_rgb, 0, 0, 0,
         BN_FIT_LAZANYI_MINIMAX},
    };
    enum { NR = 6, NALL = (int)(sizeof rows / sizeof rows[0]) };
    for (int k = 0; k < NR; k++)
        for (int i = 0; i < BN_METAL_COUNT; i++)
            rows[k].worst = fmax(rows[k].worst, st.s[i].error[rows[k].fit].max_all);
    if (evals < 10000000)
        fprintf(io->err, "burnish bench fresnel: note: --evals %ld is below the 1e7 the published figures use\n",
                evals);
    measure_costs(rows, NALL, &p, evals, runs);
    fprintf(out, "CPU cost per RGB evaluation (float, %ld evaluations per run, median of %d runs):\n", evals, runs);
    fprintf(out, "%-9s %10s %10s %12s  %s\n", "model", "ns/RGB", "x schlick", "worst error", "form");
    for (int k = 0; k < NR; k++)
        fprintf(out, "%-9s %10.3f %10.2f %12.5f  %s\n", rows[k].name, rows[k].ns, rows[k].ratio, rows[k].worst,
                rows[k].what);
    fprintf(out, "\nWhere the time goes (the same loop, inputs and runs; ratios to the same schlick):\n");
    fprintf(out, "%-13s %10s %10s  %s\n", "part", "ns/RGB", "x schlick", "what");
    for (int k = NR; k < NALL; k++)
        fprintf(out, "%-13s %10.3f %10.2f  %s\n", rows[k].name, rows[k].ns, rows[k].ratio, rows[k].what);
    fputc('\n', out);

    /* Targets. */
    target tg[8];
    int nt = 0;
    {
        double w = 0;
        const char *wm = "";
        for (int i = 0; i < BN_METAL_COUNT; i++)
            if (st.s[i].error[BN_FIT_LAZANYI_MINIMAX].max_all > w) {
                w = st.s[i].error[BN_FIT_LAZANYI_MINIMAX].max_all;
                wm = cat[i].symbol;
            }
        snprintf(tg[nt].text, sizeof tg[nt].text, "Lazanyi minimax max error <= 0.019 for all 16 metals");
        snprintf(tg[nt].value, sizeof tg[nt].value, "worst %.4f (%s)", w, wm);
        tg[nt].pass = w <= 0.019;
        tg[nt++].stretch = 0;
    }
    {
        static const char *six[6] = {"Ag", "Al", "Cu", "Ni", "Pd", "Zn"};
        double w = 0;
        const char *wm = "";
        for (int j = 0; j < 6; j++) {
            const bn_metal_study *m = &st.s[bn_metal_find(six[j])];
            if (m->error[BN_FIT_LAZANYI_MINIMAX].max_all > w) {
                w = m->error[BN_FIT_LAZANYI_MINIMAX].max_all;
                wm = six[j];
            }
        }
        snprintf(tg[nt].text, sizeof tg[nt].text, "Lazanyi minimax max error <= 0.010 for Ag, Al, Cu, Ni, Pd, Zn");
        snprintf(tg[nt].value, sizeof tg[nt].value, "worst %.4f (%s)", w, wm);
        tg[nt].pass = w <= 0.010;
        tg[nt++].stretch = 0;
    }
    snprintf(tg[nt].text, sizeof tg[nt].text, "Lazanyi (fitted alpha) costs <= 1.5x Schlick");
    snprintf(tg[nt].value, sizeof tg[nt].value, "%.2fx", rows[2].ratio);
    tg[nt].pass = rows[2].ratio <= 1.5;
    tg[nt++].stretch = 0;
    snprintf(tg[nt].text, sizeof tg[nt].text, "exact costs >= 3x Lazanyi");
    snprintf(tg[nt].value, sizeof tg[nt].value, "%.2fx", rows[5].ratio / rows[2].ratio);
    tg[nt].pass = rows[5].ratio / rows[2].ratio >= 3.0;
    tg[nt++].stretch = 0;
    {
        double w = 0;
        int all_met = 1;
        for (int i = 0; i < BN_METAL_COUNT; i++) {
            w = fmax(w, st.s[i].budget_error.max_all);
            all_met &= st.s[i].budget_met;
        }
        snprintf(tg[nt].text, sizeof tg[nt].text, "error-budget API delivers <= %.3g for every metal", budget);
        snprintf(tg[nt].value, sizeof tg[nt].value, "worst %.4f", w);
        tg[nt].pass = all_met && w <= budget;
        tg[nt++].stretch = 0;
    }
    snprintf(tg[nt].text, sizeof tg[nt].text, "LUT max error <= 0.001 for every metal");
    snprintf(tg[nt].value, sizeof tg[nt].value, "worst %.5f", rows[4].worst);
    tg[nt].pass = rows[4].worst <= 0.001;
    tg[nt++].stretch = 0;
    snprintf(tg[nt].text, sizeof tg[nt].text, "stretch: own model (rational) <= 2x Lazanyi cost, <= 0.008 worst");
    snprintf(tg[nt].value, sizeof tg[nt].value, "%.2fx Lazanyi, worst %.4f", rows[3].ratio / rows[2].ratio,
             rows[3].worst);
    tg[nt].pass = rows[3].ratio / rows[2].ratio <= 2.0 && rows[3].worst <= 0.008;
    tg[nt++].stretch = 1;

    fprintf(out, "Targets:\n");
    for (int i = 0; i < nt; i++)
        fprintf(out, "  %s  %-66s %s\n", target_pass[tg[i].pass], tg[i].text, tg[i].value);
    fprintf(out, "\nThe truth leaves the sRGB gamut where F0 > 1 (gold R %.4f); it is not clipped.\n"
                 "Approximations keep F0 and clamp to [0, max(1, F0)]; f82tint clamps to [0, 1] as OpenPBR does;\n"
                 "effective n,k (a physical conductor) cannot exceed 1.\n",
            st.s[bn_metal_find("Au")].truth.f0[0]);

    int rc = BN_BENCH_EXIT_OK;
    tables t = {&st, rows, NR, NALL, tg, nt, worst, samples, runs, evals, budget};
    if (csv && bn_bench_write_table(io, "bench fresnel", csv, write_tables, &t, 1) != 0)
        rc = BN_BENCH_EXIT_OUTPUT;
    if (md && bn_bench_write_table(io, "bench fresnel", md, write_tables, &t, 0) != 0)
        rc = BN_BENCH_EXIT_OUTPUT;
    if (png) {
        bn_error_clear(&err);
        if (write_plot(png, &st, rows, NR, &err) != 0) {
            bn_bench_error(io, "bench fresnel", "%s", err.msg);
            rc = BN_BENCH_EXIT_OUTPUT;
        } else {
            fprintf(out, "plot: %s\n", png);
        }
    }
    bn_fresnel_study_free(&st);
    return rc;
}
