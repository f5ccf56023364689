/* vpl.c: `burnish bench vpl`: Thesis IV's run time against error in the
 * runtime. The level (default: the Cornell sample) is baked with 4096 VPLs
 * written for the static scene (--static-gi); the runtime renders camera 0's
 * view with the static scene's VPL term (bn_rt_frame_desc.vpl_static) for the
 * first 256, 1024, 2048 and 4096 VPLs of the set (and the dynamic non-metals' VPL
 * term, bn_rt_frame_desc.vpl, in the same mode), visibility in the probe's
 * distance impostor:
 *   full        every active VPL tested (the reference: all VPLs with visibility)
 *   unshadowed  no test (visibility 1)
 *   Ward        tests in decreasing contribution until the untested rest is
 *               below tau x the tested sum (Ward 1991), tau = 0.02, 0.05, 0.1, 0.2
 *   roulette    a test with p = min(1, c / (tau C)), weight 1 / p,
 *               tau = 0.01, 0.02, 0.05, 0.1
 * Error: relative RMSE of the frame against full visibility at the same VPL
 * count, sqrt(sum (x - r)^2 / sum r^2) over every pixel's RGB. Tests per
 * pixel: the visibility tests the runtime counted (bn_rt_draw_stats.vpl_tested,
 * a counting permutation rendered apart from the timed frames) over the frame's
 * pixels. Time: median over --frames rounds of every variant in turn (round
 * robin) of bn_rt_render_frame + glFinish, wall clock.
 * Cut sums: llvmpipe ends every loop of a shader invocation once their
 * iterations together reach 65535 (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS),
 * and 4096 VPLs with impostor searches exceed that: the runtime counts the
 * fragments whose VPL loop ended early (bn_rt_draw_stats.vpl_cut). A row
 * with cut fragments, or a count whose reference (full) has them, is marked
 * (a dagger in the tables, `cut` in the CSV) and kept out of the plot and the
 * headline: its numbers measure llvmpipe's guard, not the scheme. */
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
#include "bn/bn_runtime.h"
#include "bn/bn_timer.h"
#include "harness.h"

#define CMD "bench vpl"

static const char help[] =
    "usage: burnish bench vpl --level LEVEL [options]\n"
    "\n"
    "Thesis IV, run time against error: the level is baked with 4096 VPLs for the static\n"
    "scene; the runtime renders camera 0 with the first 256, 1024, 2048, 4096 VPLs and visibility\n"
    "tests in the probe's distance impostor: full (every VPL: the reference), unshadowed,\n"
    "Ward (tau 0.02 .. 0.2) and Russian roulette (tau 0.01 .. 0.1); tests per pixel,\n"
    "relative RMSE against full visibility at the same count, median frame time.\n"
    "\n"
    "  --level LEVEL       an unbaked level with a dynamic metal (samples/cornell/cornell_sphere.gltf)\n"
    "  --metal MAT=SYM     the bake's --metal (default silver=Ag)\n"
    "  --size N            frame size N x N (default 64: llvmpipe takes seconds per frame at 4096 VPLs)\n"
    "  --frames N          timed rounds (default 5)\n"
    "  --threads N         bake threads (default: all cores)\n"
    "  --work DIR          bake folder (default: a temporary folder, removed)\n"
    "  --csv FILE, --markdown FILE, --plot FILE.png\n"
    "  --data-dir DIR      measured metals\n"
    "  -q, --quiet\n"
    "  -h, --help\n"
    "\n"
    "exit codes: 0 done, 1 usage, 2 the level cannot be read, 3 invalid, 4 an output cannot be\n"
    "written, 5 internal error.\n";

enum { NCOUNT = 4, NVAR_MAX = 12 };
static const int counts[NCOUNT] = {256, 1024, 2048, 4096};

typedef struct vvar {
    char name[32];
    bn_vpl_mode mode;
    double tau;
} vvar;

typedef struct vres {
    double rel, tests_px, ms;
    double cut_px; /* fragments per pixel whose VPL loop llvmpipe's limit ended early */
} vres;

typedef struct vbench {
    int size, frames, threads, quiet;
    const char *level, *metal, *data_dir;
    char work[PATH_MAX], baked[PATH_MAX + 32];
    vvar var[NVAR_MAX];
    int nvar;
    vres res[NCOUNT][NVAR_MAX];
    int vpls;
    double bake_s;
    char machine[300], renderer[300];
    const bn_bench_io *io;
} vbench;

static void add_var(vbench *b, const char *name, bn_vpl_mode mode, double tau)
{
    vvar *v = &b->var[b->nvar++];
    snprintf(v->name, sizeof v->name, "%s", name);
    v->mode = mode;
    v->tau = tau;
}

static void make_variants(vbench *b)
{
    add_var(b, "full", BN_VPL_FULL, 0);
    add_var(b, "unshadowed", BN_VPL_UNSHADOWED, 0);
    static const double wt[4] = {0.02, 0.05, 0.1, 0.2}, rt[4] = {0.01, 0.02, 0.05, 0.1};
    char nm[32];
    for (int i = 0; i < 4; i++) {
        snprintf(nm, sizeof nm, "Ward tau %g", wt[i]);
        add_var(b, nm, BN_VPL_WARD, wt[i]);
    }
    for (int i = 0; i < 4; i++) {
        snprintf(nm, sizeof nm, "roulette tau %g", rt[i]);
        add_var(b, nm, BN_VPL_ROULETTE, rt[i]);
    }
}

static void set_var(bn_rt_frame_desc *fd, const vvar *v, int count)
{
    fd->vpl = v->mode; /* the dynamic non-metals near the probe alike */
    fd->vpl_static = v->mode;
    fd->vpl_threshold = v->tau;
    fd->vpl_count = count;
}

static bn_result run(vbench *b, bn_error *err)
{
    const bn_bench_io *io = b->io;
    bn_bake_desc bd;
    bn_bake_desc_defaults(&bd);
    bd.input = b->level;
    bd.output = b->baked;
    bd.data_dir = b->data_dir;
    const char *metal[1] = {b->metal};
    bd.metal = metal;
    bd.metal_count = 1;
    bd.vpl_out = counts[NCOUNT - 1];
    bd.static_gi = BN_BAKE_STATIC_GI_ON;
    bd.threads = b->threads;
    if (!b->quiet)
        fprintf(io->err, "%s %s: baking %s (%d VPLs written)\n", io->prog, CMD, b->level, bd.vpl_out);
    double t0 = bn_time_now();
    bn_result r = bn_bake(&bd, NULL, err);
    b->bake_s = bn_time_now() - t0;
    if (r != BN_OK)
        return r;
    bn_rt_context *ctx = NULL;
    bn_rt_frames *fr = NULL;
    bn_rt_asset *a = NULL;
    int n = b->size * b->size;
    float *imgs = malloc((size_t)b->nvar * n * 4 * sizeof(float));
    double *tt = malloc((size_t)b->nvar * b->frames * sizeof(double));
    if (!imgs || !tt) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        goto done;
    }
    bn_rt_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.width = cd.height = b->size;
    if ((r = bn_rt_context_create(&cd, &ctx, err)) != BN_OK)
        goto done;
    snprintf(b->renderer, sizeof b->renderer, "%s; %s", bn_rt_renderer(ctx), bn_rt_version(ctx));
    if ((r = bn_rt_frames_create(ctx, NULL, &fr, err)) != BN_OK)
        goto done;
    bn_rt_asset_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.path = b->baked;
    if ((r = bn_rt_asset_load(ctx, &ad, &a, err)) != BN_OK)
        goto done;
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    b->vpls = info.vpls;
    if (info.vpls < counts[NCOUNT - 1]) {
        r = bn_error_set(err, BN_ERR_INVALID, "%s: %d VPLs on the GPU, %d needed", b->baked, info.vpls,
                         counts[NCOUNT - 1]);
        goto done;
    }
    bn_bench_camera_opts co;
    memset(&co, 0, sizeof co);
    co.camera = -1;
    bn_rt_camera cam;
    if ((r = bn_bench_camera(a, &co, 0.0, 1.0, &cam, err)) != BN_OK)
        goto done;
    for (int ci = 0; ci < NCOUNT && r == BN_OK; ci++) {
        if (!b->quiet)
            fprintf(io->err, "%s %s: %d VPLs\n", io->prog, CMD, counts[ci]);
        bn_rt_frame_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.camera = &cam;
        fd.width = fd.height = b->size;
        fd.output = BN_RT_OUTPUT_HDR;
        /* images and counts */
        for (int v = 0; v < b->nvar && r == BN_OK; v++) {
            set_var(&fd, &b->var[v], counts[ci]);
            fd.count_vpl = 1;
            bn_rt_frame_stats st;
            r = bn_rt_render_frame(fr, a, &fd, &st, err);
            long long tested = 0, cut = 0;
            for (int k = 0; r == BN_OK && k < st.draws; k++) {
                if (st.draw[k].vpl_tested > 0)
                    tested += st.draw[k].vpl_tested;
                if (st.draw[k].vpl_cut > 0)
                    cut += st.draw[k].vpl_cut;
            }
            b->res[ci][v].tests_px = (double)tested / n;
            b->res[ci][v].cut_px = (double)cut / n;
            fd.count_vpl = 0;
            if (r == BN_OK)
                r = bn_rt_frames_prepare(fr, a, &fd, err);
            if (r == BN_OK)
                r = bn_rt_render_frame(fr, a, &fd, NULL, err);
            if (r == BN_OK)
                r = bn_rt_frame_read_rgba32f(fr, imgs + (size_t)v * n * 4, NULL, NULL, err);
        }
        for (int v = 0; v < b->nvar && r == BN_OK; v++)
            b->res[ci][v].rel = bn_bench_rel_rmse(imgs + (size_t)v * n * 4, imgs, NULL, n);
        /* timing, round robin */
        for (int v = 0; v < b->nvar && r == BN_OK; v++) {
            set_var(&fd, &b->var[v], counts[ci]);
            r = bn_bench_frame_timed(ctx, fr, a, &fd, NULL, err);
        }
        for (int k = 0; k < b->frames && r == BN_OK; k++)
            for (int v = 0; v < b->nvar && r == BN_OK; v++) {
                set_var(&fd, &b->var[v], counts[ci]);
                r = bn_bench_frame_timed(ctx, fr, a, &fd, &tt[(size_t)v * b->frames + k], err);
            }
        for (int v = 0; v < b->nvar && r == BN_OK; v++)
            b->res[ci][v].ms = bn_median(tt + (size_t)v * b->frames, b->frames);
    }
done:
    free(imgs);
    free(tt);
    bn_rt_asset_free(a);
    bn_rt_frames_destroy(fr);
    bn_rt_context_destroy(ctx);
    return r;
}

/* a row's numbers at count ci measure the scheme only where neither it nor
 * the reference (full, row 0) was cut */
static int row_cut(const vbench *b, int ci, int v) { return b->res[ci][v].cut_px > 0 || b->res[ci][0].cut_px > 0; }

static void report(const vbench *b, FILE *f, int md)
{
    if (md) {
        fprintf(f, "Machine: %s; renderer %s. Level `%s` baked with %d VPLs for the static scene (%.1f s); camera 0 "
                   "at %dx%d; median of %d round-robin frames.\n\n",
                b->machine, b->renderer, strrchr(b->level, '/') ? strrchr(b->level, '/') + 1 : b->level, b->vpls,
                b->bake_s, b->size, b->size, b->frames);
        fprintf(f, "Command: `burnish bench vpl --level samples/cornell/cornell_sphere.gltf --size %d --frames %d` "
                   "(`make bench` adds the outputs).\n\n", b->size, b->frames);
        fprintf(f, "| visibility |");
        for (int ci = 0; ci < NCOUNT; ci++)
            fprintf(f, " %d: tests/px | rel. RMSE | ms |", counts[ci]);
        fprintf(f, "\n|---|");
        for (int ci = 0; ci < NCOUNT; ci++)
            fprintf(f, "---:|---:|---:|");
        fprintf(f, "\n");
    } else {
        fprintf(f, "machine: %s\nrenderer: %s\n%-18s", b->machine, b->renderer, "visibility");
        for (int ci = 0; ci < NCOUNT; ci++)
            fprintf(f, " | %4d: tests/px  rel.RMSE      ms", counts[ci]);
        fprintf(f, "\n");
    }
    const char *dag = md ? "†" : "+";
    int any_cut = 0;
    for (int v = 0; v < b->nvar; v++) {
        fprintf(f, md ? "| %s |" : "%-18s", b->var[v].name);
        for (int ci = 0; ci < NCOUNT; ci++) {
            const vres *r = &b->res[ci][v];
            const char *m = row_cut(b, ci, v) ? dag : "";
            any_cut |= m[0] != 0;
            if (md)
                fprintf(f, " %.1f%s | %.4f%s | %.2f |", r->tests_px, m, r->rel, m, r->ms);
            else
                fprintf(f, " | %13.1f%1s %8.4f%1s %7.2f", r->tests_px, m, r->rel, m, r->ms);
        }
        fprintf(f, "\n");
    }
    const char *sep = md ? "\n" : "";
    if (any_cut) {
        fprintf(f, "%s%s%s cut: the VPL loop of some fragments ended early (%s), in this row or in the reference "
                   "(full): these numbers measure that limit, not the scheme. Cut fragments per pixel:",
                sep, md ? "- " : "", dag, bn_bench_vpl_cut_why);
        for (int ci = 0; ci < NCOUNT; ci++) {
            double worst = 0;
            for (int v = 0; v < b->nvar; v++)
                worst = fmax(worst, b->res[ci][v].cut_px);
            fprintf(f, "%s %d VPLs: full %.2f, worst row %.2f", ci ? ";" : "", counts[ci], b->res[ci][0].cut_px, worst);
        }
        fprintf(f, "\n");
    }
    /* the headline: Ward's classic 10 % and roulette at 0.02 against full, where nothing was cut */
    fprintf(f, "%s", sep);
    for (int ci = 0; ci < NCOUNT; ci++) {
        const vres *full = &b->res[ci][0];
        for (int v = 2; v < b->nvar; v++) {
            if (!((b->var[v].mode == BN_VPL_WARD && b->var[v].tau == 0.1) ||
                  (b->var[v].mode == BN_VPL_ROULETTE && b->var[v].tau == 0.02)))
                continue;
            const vres *r = &b->res[ci][v];
            if (row_cut(b, ci, v)) {
                fprintf(f, "%s%d VPLs, %s: not measured (cut by llvmpipe's loop limit)\n", md ? "- " : "  ",
                        counts[ci], b->var[v].name);
                continue;
            }
            fprintf(f, "%s%d VPLs, %s: %.1fx fewer tests than full (%.1f vs %.1f per pixel) at %.2f %% rel. RMSE, "
                       "%.2fx the frame time\n",
                    md ? "- " : "  ", counts[ci], b->var[v].name, r->tests_px > 0 ? full->tests_px / r->tests_px : INFINITY,
                    r->tests_px, full->tests_px, 100 * r->rel, full->ms > 0 ? r->ms / full->ms : NAN);
        }
    }
}

static void write_tables(const void *user, FILE *f, int csv)
{
    const vbench *b = user;
    if (csv) {
        fprintf(f, "vpls,visibility,tau,tests_per_pixel,rel_rmse_vs_full,median_ms,cut_per_pixel,cut\n");
        for (int ci = 0; ci < NCOUNT; ci++)
            for (int v = 0; v < b->nvar; v++)
                fprintf(f, "%d,%s,%g,%.4f,%.6g,%.4f,%.4f,%d\n", counts[ci], bn_vpl_mode_name(b->var[v].mode),
                        b->var[v].tau, b->res[ci][v].tests_px, b->res[ci][v].rel, b->res[ci][v].ms,
                        b->res[ci][v].cut_px, row_cut(b, ci, v));
    } else {
        report(b, f, 1);
    }
}

static int plot(const vbench *b, const char *png, bn_error *err)
{
    char dat[PATH_MAX + 32], gp[PATH_MAX + 32];
    snprintf(dat, sizeof dat, "%s/vpl.dat", b->work);
    snprintf(gp, sizeof gp, "%s/vpl.gp", b->work);
    FILE *f = fopen(dat, "w");
    if (!f) {
        bn_error_set(err, BN_ERR_IO, "%s: %s", dat, strerror(errno));
        return -1;
    }
    /* blocks: count x {Ward, roulette} */
    for (int ci = 0; ci < NCOUNT; ci++)
        for (int m = 0; m < 2; m++) {
            fprintf(f, "# %d %s\n", counts[ci], m ? "roulette" : "Ward");
            for (int v = 0; v < b->nvar; v++)
                if (b->var[v].mode == (m ? BN_VPL_ROULETTE : BN_VPL_WARD) && !row_cut(b, ci, v))
                    fprintf(f, "%.4f %.6g %g\n", fmax(b->res[ci][v].tests_px, 1e-3), fmax(100 * b->res[ci][v].rel, 1e-4),
                            b->var[v].tau);
            fprintf(f, "\n\n");
        }
    fclose(f);
    char *body = NULL;
    size_t blen = 0;
    f = open_memstream(&body, &blen);
    if (!f) {
        bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        return -1;
    }
    fprintf(f, "set title 'Thesis IV in the runtime: VPL visibility tests per pixel against error (vs every VPL tested)'\n"
               "set logscale xy\nset grid\nset xlabel 'visibility tests per pixel'\n"
               "set ylabel 'relative RMSE vs full visibility (%%)'\nset key top right\n");
    fprintf(f, "plot ");
    int first = 1;
    for (int ci = 0; ci < NCOUNT; ci++) {
        int uncut = 0; /* a count whose reference was cut has no points (its block is empty) */
        for (int v = 0; v < b->nvar; v++)
            uncut += !row_cut(b, ci, v);
        if (!uncut)
            continue;
        fprintf(f, "%s'%s' index %d using 1:2 with linespoints lw 2 lc %d pt 7 title '%d VPLs, Ward', "
                   "'' index %d using 1:2:(sprintf('%%g',$3)) with labels offset 1.5,0.6 font ',7' notitle, "
                   "'' index %d using 1:2 with linespoints lw 2 lc %d pt 5 dt 2 title '%d VPLs, roulette', "
                   "'' index %d using 1:2:(sprintf('%%g',$3)) with labels offset 1.5,-0.6 font ',7' notitle",
                first ? "" : ", ", dat, 2 * ci, ci + 1, counts[ci], 2 * ci, 2 * ci + 1, ci + 1, counts[ci], 2 * ci + 1);
        first = 0;
    }
    fprintf(f, "\n");
    fclose(f);
    int rc = bn_bench_gnuplot_png(gp, png, 1000, 620, body, err);
    free(body);
    return rc;
}

int bn_bench_vpl(const bn_bench_io *io, int argc, char **argv)
{
    enum { O_LEVEL = 256, O_METAL, O_PLOT };
    static const struct option opts[] = {
        {"level", required_argument, 0, O_LEVEL}, {"metal", required_argument, 0, O_METAL},
        BN_BENCH_RUN_OPTIONS,                     {"plot", required_argument, 0, O_PLOT},
        {"help", no_argument, 0, 'h'},            {0, 0, 0, 0},
    };
    static vbench b;
    memset(&b, 0, sizeof b);
    b.io = io;
    bn_bench_opts o = {.size = 64, .frames = 5};
    b.metal = "silver=Ag";
    const char *png = NULL;
    int c, v;
    optind = 1;
    while ((c = getopt_long(argc, argv, "qh", opts, NULL)) != -1) {
        switch (c) {
        case O_LEVEL: b.level = optarg; break;
        case O_METAL: b.metal = optarg; break;
        case O_PLOT: png = optarg; break;
        case 'h': return bn_bench_help(io, help, 1);
        default:
            if ((v = bn_bench_other_opt(io, CMD, help, c, optarg, &o)) >= 0)
                return v;
        }
    }
    b.size = o.size, b.frames = o.frames, b.threads = o.threads, b.quiet = o.quiet;
    const char *csv = o.csv, *md = o.md, *work = o.work, *data = o.data;
    if (!bn_bench_required(io, CMD, argc, argv, optind, b.level != NULL, "--level is required (see --help)"))
        return BN_BENCH_EXIT_USAGE;
    int irc = bn_bench_check_levels(io, CMD, &b.level, 1);
    if (irc != BN_BENCH_EXIT_OK)
        return irc;
    b.data_dir = io->data_dir(data);
    int temp = !work;
    int wrc = bn_bench_work_dir(io, CMD, work, b.work, sizeof b.work);
    if (wrc != BN_BENCH_EXIT_OK)
        return wrc;
    snprintf(b.baked, sizeof b.baked, "%s/level.gltf", b.work);
    make_variants(&b);
    bn_bench_machine(b.machine, sizeof b.machine);
    bn_error err = {0};
    int rc = BN_BENCH_EXIT_OK;
    bn_result r = run(&b, &err);
    if (r != BN_OK) {
        bn_bench_error(io, CMD, "%s", err.msg);
        rc = r == BN_ERR_IO || r == BN_ERR_PARSE ? BN_BENCH_EXIT_INPUT : (r == BN_ERR_INVALID ? BN_BENCH_EXIT_INVALID : BN_BENCH_EXIT_INTERNAL);
    } else {
        report(&b, io->out, 0);
        if ((csv && bn_bench_write_table(io, CMD, csv, write_tables, &b, 1) != 0) ||
            (md && bn_bench_write_table(io, CMD, md, write_tables, &b, 0) != 0))
            rc = BN_BENCH_EXIT_OUTPUT;
        if (png && plot(&b, png, &err) != 0) {
            bn_bench_error(io, CMD, "%s: %s", png, err.msg);
            rc = BN_BENCH_EXIT_OUTPUT;
        }
    }
    if (temp)
        bn_bench_rmtree(b.work);
    return rc;
}
