/* bake.c: `burnish bench bake`: the baker's cost and the accuracy of its
 * priority scheme for VPL shadow rays.
 *
 * Every bake runs as a child process (this executable, `bake ... -r report
 * -q`) so that its peak memory is its own; the numbers come from the reports.
 *
 *  1. Scenes at default settings (Cornell + silver sphere, WaterBottle in the
 *     Cornell box, Zdm2 + sky + three metals): wall time per stage (median of
 *     --runs bakes), probe rays per second (the probe stage's rays, which
 *     include the shadow rays of the radiance evaluated at its hits, over its
 *     median time), peak RSS, counts.
 *  2. Priority scheme (docs/methods.md §4.3), on the Cornell level with a smaller
 *     probe (--study-size): full visibility is the reference; Russian roulette
 *     and Ward at each tau are compared with it at the same seed. Since the
 *     roulette has its own random stream (bake_radiance.c), every mode traces
 *     the same probe rays and light samples, and the difference measures the
 *     visibility decision alone. The error is the relative RMSE of level 0 of
 *     every probe's radiance over all texels and channels,
 *         e = sqrt(sum (L - L_full)^2) / sqrt(sum L_full^2),
 *     and, for scale, the same between full-visibility bakes at two seeds
 *     (the Monte Carlo noise of the bake itself).
 */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bn/bn_atomic.h"
#include "bn/bn_bake.h"
#include "bn/bn_csv.h"
#include "bn/bn_exr.h"
#include "bn/bn_json.h"
#include "bn/bn_timer.h"
#include "harness.h"

static const char help[] =
    "usage: burnish bench bake [options]\n"
    "\n"
    "Bakes the benchmark levels at default settings (wall time per stage, median of\n"
    "runs; probe rays per second; peak memory) and measures the priority scheme of VPL\n"
    "shadow rays: shadow rays traced and the relative RMSE of the probes' radiance\n"
    "against full visibility, for Russian roulette and Ward at each tau.\n"
    "Each bake is a child process `burnish bake ... -r REPORT`.\n"
    "\n"
    "  --cornell FILE      the Cornell level with the dynamic silver sphere\n"
    "                      (samples/cornell/cornell_sphere.gltf); also the priority study's\n"
    "  --waterbottle FILE  WaterBottle in the Cornell box (samples/cornell/make_cornell_waterbottle.mjs)\n"
    "  --zdm2 FILE         Zdm2 with three metal spheres (samples/zdm2/make_zdm2_metals.mjs)\n"
    "  --sky FILE.exr      the sky of the Zdm2 bake (required with --zdm2)\n"
    "  --runs N            bakes per level; medians are reported (default 3)\n"
    "  --taus LIST         thresholds of the priority study (default 0.01,0.05,0.1,0.2)\n"
    "  --study-size N      probe face size of the priority study (default 32)\n"
    "  --no-priority       skip the priority study\n"
    "  --threads N         passed to every bake (default: all cores)\n"
    "  --work DIR          keep the bakes in DIR (default: a temporary folder, removed)\n"
    "  --csv FILE          every number as CSV\n"
    "  --markdown FILE     the tables as Markdown (docs/baking.md embeds them)\n"
    "  --plot FILE.png     shadow rays against error, per mode (gnuplot)\n"
    "  -h, --help\n"
    "\n"
    "Levels not given are skipped. Targets: >= 4 M probe rays/s; >= 5x fewer VPL shadow\n"
    "rays than full visibility at <= 1% relative RMSE.\n";

#define CMD "bench bake"
enum { MAX_RUNS = 15, MAX_TAUS = 8, MAX_EXTRA = 16 };

/* ---- one bake in a child process ---- */

typedef struct bake_result {
    double seconds[BN_STAGE_COUNT], rays[BN_STAGE_COUNT], total;
    double triangles, probes, vpls_baked, vpls_written, traced, skipped, peak_mb;
    int probe_size[8], nprobes;
} bake_result;

typedef struct bench_ctx {
    char self[PATH_MAX];
    char work[PATH_MAX];
    const char *threads;
    const bn_bench_io *io;
    FILE *out; /* io->out */
} bench_ctx;

static int read_report(const char *path, bake_result *res, bn_error *err)
{
    char *text = NULL;
    size_t len = 0;
    if (bn_read_file(path, 1u << 24, &text, &len, err) != BN_OK)
        return -1;
    bn_json *j = NULL;
    bn_result r = bn_json_parse(text, len, path, &j, err);
    free(text);
    if (r != BN_OK)
        return -1;
    memset(res, 0, sizeof *res);
    const bn_json *stages = bn_json_get(j, "stages");
    for (size_t i = 0; i < bn_json_count(stages) && i < BN_STAGE_COUNT; i++) {
        const bn_json *s = bn_json_at(stages, i);
        res->seconds[i] = bn_json_number_or(bn_json_get(s, "seconds"), 0);
        res->rays[i] = bn_json_number_or(bn_json_get(s, "rays"), 0);
        res->total += res->seconds[i];
    }
    const bn_json *c = bn_json_get(j, "counts");
    res->triangles = bn_json_number_or(bn_json_get(c, "staticTriangles"), 0);
    res->probes = bn_json_number_or(bn_json_get(c, "probes"), 0);
    res->vpls_baked = bn_json_number_or(bn_json_get(c, "vplsBaked"), 0);
    res->vpls_written = bn_json_number_or(bn_json_get(c, "vplsWritten"), 0);
    res->traced = bn_json_number_or(bn_json_get(c, "shadowRaysTraced"), 0);
    res->skipped = bn_json_number_or(bn_json_get(c, "shadowRaysSkipped"), 0);
    res->peak_mb = bn_json_number_or(bn_json_get(j, "peakRssMB"), 0);
    const bn_json *dyn = bn_json_get(j, "dynamicObjects");
    for (size_t i = 0; i < bn_json_count(dyn); i++) {
        const bn_json *d = bn_json_at(dyn, i);
        double s = bn_json_number_or(bn_json_get(d, "probeSize"), 0);
        if (s > 0 && res->nprobes < 8)
            res->probe_size[res->nprobes++] = (int)s;
    }
    int ok = bn_json_count(stages) == BN_STAGE_COUNT && c;
    bn_json_free(j);
    if (!ok) {
        bn_error_set(err, BN_ERR_PARSE, "%s: not a bake report (stages, counts)", path);
        return -1;
    }
    return 0;
}

/* Bake `input` into work/<tag>.gltf with the extra options; 0 on success. */
static int run_bake(const bench_ctx *b, const char *tag, const char *input, const char *const *extra, int nextra,
                    bake_result *res)
{
    const bn_bench_io *io = b->io;
    char out[PATH_MAX + 64], rep[PATH_MAX + 64], log[PATH_MAX + 64];
    snprintf(out, sizeof out, "%s/%s.gltf", b->work, tag);
    snprintf(rep, sizeof rep, "%s/%s.report.json", b->work, tag);
    snprintf(log, sizeof log, "%s/%s.log", b->work, tag);
    char *argv[16 + MAX_EXTRA];
    int n = 0;
    argv[n++] = (char *)b->self;
    argv[n++] = (char *)"bake";
    argv[n++] = (char *)input;
    argv[n++] = (char *)"-o";
    argv[n++] = out;
    argv[n++] = (char *)"-r";
    argv[n++] = rep;
    argv[n++] = (char *)"-q";
    if (b->threads) {
        argv[n++] = (char *)"--threads";
        argv[n++] = (char *)b->threads;
    }
    for (int i = 0; i < nextra && i < MAX_EXTRA; i++)
        argv[n++] = (char *)extra[i];
    argv[n] = NULL;
    bn_error err;
    bn_error_clear(&err);
    int rc = bn_bench_run_process(argv, log, &err);
    if (rc != 0) {
        if (rc < 0)
            bn_bench_error(io, CMD, "%s: %s", tag, err.msg);
        else
            bn_bench_error(io, CMD, "%s: the bake of %s failed (exit %d); its output is in %s", tag, input, rc, log);
        return -1;
    }
    if (read_report(rep, res, &err) != 0) {
        bn_bench_error(io, CMD, "%s", err.msg);
        return -1;
    }
    return 0;
}

/* ---- 1. the levels ---- */

typedef struct scene_row {
    const char *name;
    bake_result first;             /* counts (deterministic) */
    double seconds[BN_STAGE_COUNT]; /* medians */
    double total, peak_mb, probe_mrays_s;
    int runs;
} scene_row;

static int bench_scene(const bench_ctx *b, scene_row *row, const char *name, const char *input,
                       const char *const *extra, int nextra, int runs)
{
    double sec[BN_STAGE_COUNT][MAX_RUNS], tot[MAX_RUNS], peak[MAX_RUNS];
    row->name = name;
    for (int r = 0; r < runs; r++) {
        char tag[64];
        snprintf(tag, sizeof tag, "%s-run%d", name, r);
        bake_result res;
        fprintf(b->out, "  %s: bake %d/%d ...", name, r + 1, runs);
        fflush(b->out);
        if (run_bake(b, tag, input, extra, nextra, &res) != 0) {
            fputc('\n', b->out);
            return -1;
        }
        fprintf(b->out, " %.2f s\n", res.total);
        if (r == 0)
            row->first = res;
        for (int s = 0; s < BN_STAGE_COUNT; s++)
            sec[s][r] = res.seconds[s];
        tot[r] = res.total;
        peak[r] = res.peak_mb;
    }
    for (int s = 0; s < BN_STAGE_COUNT; s++)
        row->seconds[s] = bn_median(sec[s], runs);
    row->total = bn_median(tot, runs);
    row->peak_mb = bn_median(peak, runs);
    double ps = row->seconds[BN_STAGE_PROBE];
    row->probe_mrays_s = ps > 0 ? row->first.rays[BN_STAGE_PROBE] / ps * 1e-6 : 0;
    row->runs = runs;
    return 0;
}

/* ---- 2. the priority study ---- */

typedef struct prio_row {
    const char *mode; /* "full", "roulette", "ward" (bn_vpl_mode_name) */
    double tau;
    int seed;
    double traced, skipped, probe_seconds, rmse, reduction;
} prio_row;

/* Relative RMSE between the level-0 radiance of every probe of two bakes. */
static int compare_probes(const bench_ctx *b, const char *tag, const char *ref_tag, int nprobes, double *rmse)
{
    const bn_bench_io *io = b->io;
    double num = 0, den = 0;
    for (int p = 0; p < nprobes; p++) {
        char pa[PATH_MAX + 96], pb[PATH_MAX + 96];
        snprintf(pa, sizeof pa, "%s/%s.probe%d.radiance.exr", b->work, tag, p);
        snprintf(pb, sizeof pb, "%s/%s.probe%d.radiance.exr", b->work, ref_tag, p);
        bn_cube_chain ca, cb;
        bn_exr_read_info ia, ib;
        bn_error err;
        bn_error_clear(&err);
        memset(&ca, 0, sizeof ca);
        memset(&cb, 0, sizeof cb);
        if (bn_exr_read_cube_chain(pa, &ca, &ia, &err) != BN_OK ||
            bn_exr_read_cube_chain(pb, &cb, &ib, &err) != BN_OK) {
            bn_bench_error(io, CMD, "%s", err.msg);
            bn_cube_chain_free(&ca);
            bn_cube_chain_free(&cb);
            return -1;
        }
        int s = ca.level[0].size;
        if (s != cb.level[0].size) {
            bn_bench_error(io, CMD, "%s and %s: probe sizes differ", pa, pb);
            bn_cube_chain_free(&ca);
            bn_cube_chain_free(&cb);
            return -1;
        }
        size_t n = (size_t)6 * (size_t)s * (size_t)s * 3;
        for (size_t i = 0; i < n; i++) {
            double d = (double)ca.level[0].rgb[i] - cb.level[0].rgb[i];
            num += d * d;
            den += (double)cb.level[0].rgb[i] * cb.level[0].rgb[i];
        }
        bn_cube_chain_free(&ca);
        bn_cube_chain_free(&cb);
    }
    *rmse = den > 0 ? sqrt(num / den) : 0;
    return 0;
}

static int bench_priority(const bench_ctx *b, const char *cornell, const double *taus, int ntaus, int size,
                          prio_row *rows, int *nrows)
{
    const bn_bench_io *io = b->io;
    char sz[16];
    snprintf(sz, sizeof sz, "%d", size);
    int n = 0;
    struct {
        const char *mode;
        double tau;
        int seed;
    } plan[2 + 2 * MAX_TAUS];
    plan[n].mode = "full", plan[n].tau = 0, plan[n].seed = 1, n++;
    plan[n].mode = "full", plan[n].tau = 0, plan[n].seed = 2, n++;
    for (int m = 0; m < 2; m++)
        for (int t = 0; t < ntaus; t++)
            plan[n].mode = m ? "ward" : "roulette", plan[n].tau = taus[t], plan[n].seed = 1, n++;
    int nprobes = 0;
    for (int i = 0; i < n; i++) {
        char tag[64], tau[32], seed[16];
        snprintf(tag, sizeof tag, "prio-%s-%g-s%d", plan[i].mode, plan[i].tau, plan[i].seed);
        snprintf(tau, sizeof tau, "%g", plan[i].tau);
        snprintf(seed, sizeof seed, "%d", plan[i].seed);
        const char *extra[] = {"--metal", "silver=Ag", "--probe-size", sz, "--visibility", plan[i].mode,
                               "--vpl-threshold", tau, "--seed", seed};
        bake_result res;
        fprintf(b->out, "  priority: %-4s tau %-5g seed %d ...", plan[i].mode, plan[i].tau, plan[i].seed);
        fflush(b->out);
        if (run_bake(b, tag, cornell, extra, (int)(sizeof extra / sizeof extra[0]), &res) != 0) {
            fputc('\n', b->out);
            return -1;
        }
        if (i == 0) {
            nprobes = (int)res.probes;
            if (nprobes < 1) {
                bn_bench_error(io, CMD, "%s: the bake made no probe (no dynamic metal object?)", cornell);
                return -1;
            }
        }
        prio_row *r = &rows[i];
        r->mode = plan[i].mode;
        r->tau = plan[i].tau;
        r->seed = plan[i].seed;
        r->traced = res.traced;
        r->skipped = res.skipped;
        r->probe_seconds = res.seconds[BN_STAGE_PROBE];
        r->reduction = r->traced > 0 ? rows[0].traced / r->traced : INFINITY;
        char ref[64];
        snprintf(ref, sizeof ref, "prio-full-0-s1");
        if (compare_probes(b, tag, ref, nprobes, &r->rmse) != 0) {
            fputc('\n', b->out);
            return -1;
        }
        fprintf(b->out, " %.3g shadow rays, %.2f s, rel. RMSE %.3f%%\n", r->traced, r->probe_seconds, 100 * r->rmse);
    }
    *nrows = n;
    return 0;
}

/* ---- output ---- */

static const char *const pass_fail[2] = {"FAIL", "PASS"};

static void probe_sizes(const bake_result *r, char *out, size_t cap)
{
    size_t o = 0;
    out[0] = 0;
    for (int i = 0; i < r->nprobes && o + 16 < cap; i++)
        o += (size_t)snprintf(out + o, cap - o, "%s%d²", i ? ", " : "", r->probe_size[i]);
    if (r->nprobes == 0)
        snprintf(out, cap, "none");
}

static void print_scenes(FILE *f, const scene_row *rows, int n, int md)
{
    if (n == 0)
        return;
    if (md) {
        fprintf(f, "Default settings, median of %d bakes per level (seconds per stage):\n\n", rows[0].runs);
        fprintf(f, "| level | triangles | probes | load | analyse | vpl | radiance | probe | write | total | probe Mrays/s "
                   "| peak MiB |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    } else {
        fprintf(f, "\n%-12s %9s %-16s", "level", "triangles", "probes");
        for (int s = 0; s < BN_STAGE_COUNT; s++)
            fprintf(f, " %8s", bn_bake_stage_name((bn_bake_stage)s));
        fprintf(f, " %8s %8s %8s\n", "total", "Mrays/s", "peak MiB");
    }
    for (int i = 0; i < n; i++) {
        const scene_row *r = &rows[i];
        char ps[96];
        probe_sizes(&r->first, ps, sizeof ps);
        if (md) {
            fprintf(f, "| %s | %.0f | %s |", r->name, r->first.triangles, ps);
            for (int s = 0; s < BN_STAGE_COUNT; s++)
                fprintf(f, " %.3f |", r->seconds[s]);
            fprintf(f, " %.2f | %.2f | %.0f |\n", r->total, r->probe_mrays_s, r->peak_mb);
        } else {
            fprintf(f, "%-12s %9.0f %-16s", r->name, r->first.triangles, ps);
            for (int s = 0; s < BN_STAGE_COUNT; s++)
                fprintf(f, " %8.3f", r->seconds[s]);
            fprintf(f, " %8.2f %8.2f %8.0f\n", r->total, r->probe_mrays_s, r->peak_mb);
        }
    }
    if (md) {
        fprintf(f, "\n| level | probe-stage rays | VPLs baked / written | VPL shadow rays traced / skipped |\n"
                   "|---|---|---|---|\n");
        for (int i = 0; i < n; i++)
            fprintf(f, "| %s | %.4g | %.0f / %.0f | %.4g / %.4g |\n", rows[i].name, rows[i].first.rays[BN_STAGE_PROBE],
                    rows[i].first.vpls_baked, rows[i].first.vpls_written, rows[i].first.traced,
                    rows[i].first.skipped);
    }
}

/* The best row of a mode that meets the error target (most reduction). */
static const prio_row *best_within(const prio_row *rows, int n, const char *mode, double max_rmse)
{
    const prio_row *best = NULL;
    for (int i = 0; i < n; i++)
        if (strcmp(rows[i].mode, mode) == 0 && rows[i].rmse <= max_rmse &&
            (!best || rows[i].reduction > best->reduction))
            best = &rows[i];
    return best;
}

static void print_priority(FILE *f, const prio_row *rows, int n, int size, int md)
{
    if (n == 0)
        return;
    if (md)
        fprintf(f, "\nPriority scheme, Cornell level, probe %d², full visibility (seed 1) as the reference:\n\n"
                   "| mode | tau | seed | VPL shadow rays traced | skipped | fewer than full | probe stage s | rel. RMSE |\n"
                   "|---|---|---|---|---|---|---|---|\n",
                size);
    else
        fprintf(f, "\npriority scheme (Cornell, probe %d², reference: full visibility, seed 1)\n"
                   "%-5s %6s %4s %14s %14s %8s %9s %10s\n",
                size, "mode", "tau", "seed", "traced", "skipped", "fewer", "probe s", "rel.RMSE");
    for (int i = 0; i < n; i++) {
        const prio_row *r = &rows[i];
        const char *note = i == 1 ? " (noise of the bake: another seed)" : "";
        if (md)
            fprintf(f, "| %s | %g | %d | %.4g | %.4g | %.1f× | %.2f | %.3f%%%s |\n", r->mode, r->tau, r->seed, r->traced,
                    r->skipped, r->reduction, r->probe_seconds, 100 * r->rmse, note);
        else
            fprintf(f, "%-5s %6g %4d %14.4g %14.4g %7.1fx %9.2f %9.3f%%%s\n", r->mode, r->tau, r->seed, r->traced,
                    r->skipped, r->reduction, r->probe_seconds, 100 * r->rmse, note);
    }
}

static void print_targets(FILE *f, const scene_row *sc, int ns, const prio_row *pr, int np, int md)
{
    if (md)
        fprintf(f, "\nTargets:\n\n| | target | measured |\n|---|---|---|\n");
    else
        fprintf(f, "\ntargets\n");
    for (int i = 0; i < ns; i++) {
        if (sc[i].first.nprobes == 0)
            continue;
        char v[96];
        snprintf(v, sizeof v, "%.2f M rays/s", sc[i].probe_mrays_s);
        int pass = sc[i].probe_mrays_s >= 4.0;
        char t[96];
        snprintf(t, sizeof t, "%s: >= 4 M probe rays/s", sc[i].name);
        if (md)
            fprintf(f, "| %s | %s | %s |\n", pass_fail[pass], t, v);
        else
            fprintf(f, "  %s  %-40s %s\n", pass_fail[pass], t, v);
    }
    if (np > 0) {
        const char *modes[2] = {"roulette", "ward"};
        for (int m = 0; m < 2; m++) {
            const prio_row *b = best_within(pr, np, modes[m], 0.01);
            char t[96], v[128];
            snprintf(t, sizeof t, "%s: >= 5x fewer VPL shadow rays at <= 1%% rel. RMSE", modes[m]);
            int pass = b && b->reduction >= 5.0;
            if (b)
                snprintf(v, sizeof v, "%.1fx fewer at tau %g (%.3f%%)", b->reduction, b->tau, 100 * b->rmse);
            else
                snprintf(v, sizeof v, "no tau within 1%%");
            if (md)
                fprintf(f, "| %s | %s | %s |\n", pass_fail[pass], t, v);
            else
                fprintf(f, "  %s  %-40s %s\n", pass_fail[pass], t, v);
        }
    }
}

static int write_plot(const bench_ctx *b, const char *png, const prio_row *rows, int n, bn_error *err)
{
    char dat[PATH_MAX + 32], gp[PATH_MAX + 32];
    snprintf(dat, sizeof dat, "%s/priority.dat", b->work);
    snprintf(gp, sizeof gp, "%s/priority.gp", b->work);
    FILE *f = fopen(dat, "w");
    if (!f) {
        bn_error_set(err, BN_ERR_IO, "%s: %s", dat, strerror(errno));
        return -1;
    }
    const char *modes[2] = {"roulette", "ward"};
    for (int m = 0; m < 2; m++) {
        fprintf(f, "# %s\n", modes[m]);
        for (int i = 0; i < n; i++)
            if (strcmp(rows[i].mode, modes[m]) == 0)
                fprintf(f, "%.6g %.6g %g\n", rows[i].traced, fmax(100 * rows[i].rmse, 1e-4), rows[i].tau);
        fprintf(f, "\n\n");
    }
    fclose(f);
    char *body = NULL;
    size_t len = 0;
    f = open_memstream(&body, &len);
    if (!f) {
        bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        return -1;
    }
    fprintf(f, "set title 'VPL shadow rays against error (Cornell probe; full visibility: %.3g rays)'\n", rows[0].traced);
    fprintf(f, "set logscale xy\nset grid\nset xlabel 'VPL shadow rays traced'\n"
               "set ylabel 'relative RMSE vs full visibility (%%)'\n");
    fprintf(f, "set arrow from graph 0, first 1 to graph 1, first 1 nohead dt 2 lc rgb 'red'\n");
    fprintf(f, "set arrow from first %.6g, graph 0 to first %.6g, graph 1 nohead dt 2 lc rgb 'red'\n",
            rows[0].traced / 5, rows[0].traced / 5);
    fprintf(f, "set label 'target: left of and below the dashed lines' at graph 0.02, graph 0.95\n");
    fprintf(f, "plot '%s' index 0 using 1:2 with linespoints lw 2 title 'Russian roulette', "
               "'' index 0 using 1:2:(sprintf('%%g',$3)) with labels offset 1.5,0.7 notitle, "
               "'' index 1 using 1:2 with linespoints lw 2 title 'Ward', "
               "'' index 1 using 1:2:(sprintf('%%g',$3)) with labels offset 1.5,-0.7 notitle, "
               "%.6g with lines dt 3 lw 2 lc rgb '#606060' title 'noise of the bake (seed 2 vs 1)'\n",
            dat, fmax(100 * rows[1].rmse, 1e-4));
    fclose(f);
    int rc = bn_bench_gnuplot_png(gp, png, 900, 600, body, err);
    free(body);
    return rc;
}

/* The tables of a run, for bn_bench_write_table. */
typedef struct tables {
    const scene_row *sc;
    int ns;
    const prio_row *pr;
    int np, size;
} tables;

static void write_tables(const void *user, FILE *f, int csv)
{
    const tables *t = user;
    const scene_row *sc = t->sc;
    const prio_row *pr = t->pr;
    if (csv) {
        fprintf(f, "section,level,stage_or_mode,tau,seed,value,unit\n");
        for (int i = 0; i < t->ns; i++) {
            for (int s = 0; s < BN_STAGE_COUNT; s++)
                fprintf(f, "scene,%s,%s,,,%.6g,s\n", sc[i].name, bn_bake_stage_name((bn_bake_stage)s),
                        sc[i].seconds[s]);
            fprintf(f, "scene,%s,total,,,%.6g,s\n", sc[i].name, sc[i].total);
            fprintf(f, "scene,%s,probe_rays_per_s,,,%.6g,Mrays/s\n", sc[i].name, sc[i].probe_mrays_s);
            fprintf(f, "scene,%s,peak_rss,,,%.6g,MiB\n", sc[i].name, sc[i].peak_mb);
        }
        for (int i = 0; i < t->np; i++) {
            fprintf(f, "priority,cornell,%s,%g,%d,%.9g,shadow_rays_traced\n", pr[i].mode, pr[i].tau, pr[i].seed,
                    pr[i].traced);
            fprintf(f, "priority,cornell,%s,%g,%d,%.9g,rel_rmse\n", pr[i].mode, pr[i].tau, pr[i].seed, pr[i].rmse);
        }
    } else {
        print_scenes(f, sc, t->ns, 1);
        print_priority(f, pr, t->np, t->size, 1);
        print_targets(f, sc, t->ns, pr, t->np, 1);
    }
}

static int parse_taus(const bn_bench_io *io, const char *s, double *taus, int *n)
{
    *n = 0;
    const char *p = s;
    while (*p) {
        char *end;
        errno = 0;
        double v = strtod(p, &end);
        if (errno || end == p || !(v > 0 && v < 1) || *n >= MAX_TAUS) {
            bn_bench_error(io, CMD, "--taus: expected up to %d numbers in (0, 1) separated by commas, got \"%s\"", MAX_TAUS,
                         s);
            return 0;
        }
        taus[(*n)++] = v;
        p = end;
        if (*p == ',')
            p++;
        else if (*p) {
            bn_bench_error(io, CMD, "--taus: unexpected \"%s\"", p);
            return 0;
        }
    }
    return *n > 0;
}

int bn_bench_bake(const bn_bench_io *io, int argc, char **argv)
{
    static const struct option opts[] = {
        {"cornell", required_argument, 0, 'c'},  {"waterbottle", required_argument, 0, 'w'},
        {"zdm2", required_argument, 0, 'z'},     {"sky", required_argument, 0, 's'},
        {"runs", required_argument, 0, 'n'},     {"taus", required_argument, 0, 't'},
        {"study-size", required_argument, 0, 'S'}, {"no-priority", no_argument, 0, 'P'},
        {"threads", required_argument, 0, 'j'},  {"work", required_argument, 0, 'W'},
        {"csv", required_argument, 0, 'C'},      {"markdown", required_argument, 0, 'm'},
        {"plot", required_argument, 0, 'p'},     {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    const char *cornell = NULL, *wb = NULL, *zdm2 = NULL, *sky = NULL, *csv = NULL, *md = NULL, *png = NULL,
               *work = NULL;
    int runs = 3, size = 32, priority = 1, ntaus = 4, tmp_threads = 0;
    double taus[MAX_TAUS] = {0.01, 0.05, 0.1, 0.2};
    bench_ctx b;
    memset(&b, 0, sizeof b);
    b.io = io;
    b.out = io->out;
    optind = 1;
    int ch;
    while ((ch = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (ch) {
        case 'c': cornell = optarg; break;
        case 'w': wb = optarg; break;
        case 'z': zdm2 = optarg; break;
        case 's': sky = optarg; break;
        case 'n':
            if (!bn_bench_parse_int(io, CMD, "--runs", optarg, 1, MAX_RUNS, &runs))
                return BN_BENCH_EXIT_USAGE;
            break;
        case 't':
            if (!parse_taus(io, optarg, taus, &ntaus))
                return BN_BENCH_EXIT_USAGE;
            break;
        case 'S':
            if (!bn_bench_parse_int(io, CMD, "--study-size", optarg, 4, 256, &size) || (size & (size - 1))) {
                bn_bench_error(io, CMD, "--study-size: expected a power of two in [4, 256]");
                return BN_BENCH_EXIT_USAGE;
            }
            break;
        case 'P': priority = 0; break;
        case 'j':
            if (!bn_bench_parse_int(io, CMD, "--threads", optarg, 1, 1024, &tmp_threads))
                return BN_BENCH_EXIT_USAGE;
            b.threads = optarg;
            break;
        case 'W': work = optarg; break;
        case 'C': csv = optarg; break;
        case 'm': md = optarg; break;
        case 'p': png = optarg; break;
        case 'h': return bn_bench_help(io, help, 1);
        default: return bn_bench_help(io, help, 0);
        }
    }
    if (!bn_bench_no_operands(io, CMD, argc, argv, optind))
        return BN_BENCH_EXIT_USAGE;
    if (!cornell && !wb && !zdm2) {
        bn_bench_error(io, CMD, "no level given (--cornell, --waterbottle, --zdm2)");
        return BN_BENCH_EXIT_USAGE;
    }
    if (zdm2 && !sky) {
        bn_bench_error(io, CMD, "--zdm2 needs --sky FILE.exr");
        return BN_BENCH_EXIT_USAGE;
    }
    const char *inputs[3] = {cornell, wb, zdm2};
    for (int i = 0; i < 3; i++) {
        if (inputs[i] && access(inputs[i], R_OK) != 0) {
            bn_bench_error(io, CMD, "%s: %s", inputs[i], strerror(errno));
            return BN_BENCH_EXIT_INPUT;
        }
    }
    ssize_t sl = readlink("/proc/self/exe", b.self, sizeof b.self - 1);
    if (sl <= 0) {
        bn_bench_error(io, CMD, "cannot find this executable (/proc/self/exe)");
        return BN_BENCH_EXIT_INTERNAL;
    }
    b.self[sl] = 0;
    int own_work = !work;
    if (work) {
        if (mkdir(work, 0755) != 0 && errno != EEXIST) {
            bn_bench_error(io, CMD, "%s: %s", work, strerror(errno));
            return BN_BENCH_EXIT_OUTPUT;
        }
        snprintf(b.work, sizeof b.work, "%s", work);
    } else if (bn_bench_tempdir(b.work, sizeof b.work) != 0) {
        bn_bench_error(io, CMD, "cannot make a temporary folder");
        return BN_BENCH_EXIT_OUTPUT;
    }

    int rc = BN_BENCH_EXIT_OK;
    scene_row scenes[3];
    int ns = 0;
    static prio_row prio[2 + 2 * MAX_TAUS];
    int np = 0;
    struct {
        const char *name, *input;
        const char *extra[12];
        int nextra;
    } plan[3] = {
        {"cornell", cornell, {"--metal", "silver=Ag"}, 2},
        {"waterbottle", wb, {0}, 0},
        {"zdm2", zdm2,
         {"--default-material", "grey", "--sky", sky, "--metal", "gold=Au", "--metal", "copper=Cu", "--metal",
          "aluminium=Al"},
         10},
    };
    fprintf(b.out, "bench bake: bakes in %s\n", b.work);
    for (int i = 0; i < 3 && rc == BN_BENCH_EXIT_OK; i++) {
        if (!plan[i].input)
            continue;
        if (bench_scene(&b, &scenes[ns], plan[i].name, plan[i].input, plan[i].extra, plan[i].nextra, runs) != 0)
            rc = BN_BENCH_EXIT_INTERNAL;
        else
            ns++;
    }
    if (rc == BN_BENCH_EXIT_OK && priority && cornell &&
        bench_priority(&b, cornell, taus, ntaus, size, prio, &np) != 0)
        rc = BN_BENCH_EXIT_INTERNAL;
    if (rc == BN_BENCH_EXIT_OK) {
        print_scenes(b.out, scenes, ns, 0);
        print_priority(b.out, prio, np, size, 0);
        print_targets(b.out, scenes, ns, prio, np, 0);
        tables t = {scenes, ns, prio, np, size};
        if (csv && bn_bench_write_table(io, CMD, csv, write_tables, &t, 1) != 0)
            rc = BN_BENCH_EXIT_OUTPUT;
        if (md && bn_bench_write_table(io, CMD, md, write_tables, &t, 0) != 0)
            rc = BN_BENCH_EXIT_OUTPUT;
        if (png && np > 0) {
            bn_error err;
            bn_error_clear(&err);
            if (write_plot(&b, png, prio, np, &err) != 0) {
                bn_bench_error(io, CMD, "%s", err.msg);
                rc = BN_BENCH_EXIT_OUTPUT;
            } else {
                fprintf(b.out, "plot: %s\n", png);
            }
        }
    }
    if (own_work && rc == BN_BENCH_EXIT_OK)
        bn_bench_rmtree(b.work);
    else if (own_work)
        fprintf(io->err, "burnish " CMD ": the bakes are kept in %s\n", b.work);
    return rc;
}
