/* glossy.c: `burnish bench glossy`: Thesis III's run time against
 * error. A copper sphere in the Cornell box (both blocks static) at roughness
 * 0.2, 0.4, 0.7 and 1.0 (samples/cornell/make_cornell_reflection.mjs
 * --glossy), baked with its probe (radiance chain + GGX chain) at its rest
 * position and moved by the animation to 0, 10, 25 and 50 % of the room's
 * half size. Per roughness and displacement the runtime renders the same view
 * (bench reflection's: from the front and below) with
 *   - the Thesis III clusters (glossy CLUSTERS) of 6 x 2^2, 4^2, 8^2, 16^2
 *     texels, with the far-field and with the disc solid angle;
 *   - the prefiltered GGX chain x E_F (glossy PREFILTERED) along R
 *     (unlocalized: method classical) and along the localized direction
 *     (method localized, 16 linear + 1 secant);
 *   - the runtime's own per-material choice (glossy AUTO, default method);
 * and the reference renderer (two seeds). Error: relative RMSE over the
 * sphere's pixels (eroded by a pixel); time: median over --frames round-robin
 * rounds of bn_rt_render_frame + glFinish, the VPL terms off (they light the
 * static scene, not these metals' pixels). Target: in every cell
 * the AUTO choice is within 10 % of the better of the best cluster setting
 * and localized prefiltering. */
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
#include "bn/bn_reference.h"
#include "bn/bn_runtime.h"
#include "bn/bn_timer.h"
#include "harness.h"

#define CMD "bench glossy"

static const char help[] =
    "usage: burnish bench glossy --level R=LEVEL ... [options]\n"
    "\n"
    "Thesis III, run time against error: a copper sphere of roughness R (the levels of\n"
    "samples/cornell/make_cornell_reflection.mjs --glossy, unbaked) at 0, 10, 25, 50 % of the\n"
    "room's half size from its probe: clusters 6 x {2,4,8,16}^2 (far field, disc), the\n"
    "prefiltered chain unlocalized and localized, the runtime's own choice (auto), against the\n"
    "reference renderer; relative RMSE, median frame time, the target PASS/FAIL.\n"
    "\n"
    "  --level R=LEVEL     a level and its roughness (repeat, up to 8)\n"
    "  --probe-size N      probe face size (default 128)\n"
    "  --probe-spp N       rays per probe texel (default 16)\n"
    "  --size N            frame size N x N (default 96: the 6 x 16^2 clusters take ~1 s per frame on llvmpipe)\n"
    "  --spp N             reference samples per pixel per seed (default 64; two seeds)\n"
    "  --frames N          timed rounds (default 5)\n"
    "  --threads N, --work DIR, --csv FILE, --markdown FILE\n"
    "  --plot-pareto FILE.png, --plot-displacement FILE.png\n"
    "  --data-dir DIR, -q, -h\n"
    "\n"
    "exit codes: 0 done (the target is reported, not enforced), 1 usage, 2 a level cannot be\n"
    "read, 3 invalid, 4 an output cannot be written, 5 internal error.\n";

enum { NLEV_MAX = 8, NCASE = 4, NVAR = 11 };
static const double case_time[NCASE] = {0, 1, 2, 3};
static const double case_disp[NCASE] = {0, 10, 25, 50};
static const int faces[4] = {2, 4, 8, 16};

typedef struct gvar {
    char name[40];
    bn_rt_glossy glossy;
    bn_rt_method method;
    int face, mode;          /* clusters */
} gvar;

typedef struct gres {
    double rel, ms;
} gres;

typedef struct glev {
    double roughness;
    const char *level;
    char baked[PATH_MAX + 64];
    double bake_s;
    gres res[NCASE][NVAR];
    double noise[NCASE];
    int pixels;
    char auto_path[32];      /* the path AUTO took (bn_rt_draw_stats.path) */
} glev;

typedef struct gbench {
    int size, spp, frames, probe_size, probe_spp, threads, quiet;
    const char *data_dir;
    char work[PATH_MAX];
    gvar var[NVAR];
    glev lev[NLEV_MAX];
    int nlev;
    char machine[300], renderer[300];
    const bn_bench_io *io;
} gbench;

static void make_variants(gbench *b)
{
    int k = 0;
    for (int m = 1; m <= 2; m++)
        for (int i = 0; i < 4; i++, k++) {
            snprintf(b->var[k].name, sizeof b->var[k].name, "clusters 6x%d^2 %s", faces[i], m == 1 ? "far" : "disc");
            b->var[k].glossy = BN_RT_GLOSSY_CLUSTERS, b->var[k].method = BN_RT_METHOD_LOCALIZED;
            b->var[k].face = faces[i], b->var[k].mode = m;
        }
    snprintf(b->var[k].name, sizeof b->var[k].name, "prefiltered unlocalized");
    b->var[k].glossy = BN_RT_GLOSSY_PREFILTERED, b->var[k].method = BN_RT_METHOD_CLASSICAL, k++;
    snprintf(b->var[k].name, sizeof b->var[k].name, "prefiltered localized");
    b->var[k].glossy = BN_RT_GLOSSY_PREFILTERED, b->var[k].method = BN_RT_METHOD_LOCALIZED, k++;
    snprintf(b->var[k].name, sizeof b->var[k].name, "auto (the runtime's choice)");
    b->var[k].glossy = BN_RT_GLOSSY_AUTO, b->var[k].method = BN_RT_METHOD_LOCALIZED, k++;
}

static void set_var(bn_rt_frame_desc *fd, const gvar *v)
{
    fd->glossy = v->glossy;
    fd->method = v->method;
    fd->cluster_face = v->glossy == BN_RT_GLOSSY_CLUSTERS ? v->face : 0;
    fd->cluster_mode = v->glossy == BN_RT_GLOSSY_CLUSTERS ? v->mode : 0;
    fd->linear_steps = 0;
    fd->secant_steps = 0;
    /* the VPL terms light the static scene and diffuse lobes, not a metallic-1
     * metal's pixels: off, so that the frame time is the probe term's */
    fd->vpl = BN_VPL_OFF;
    fd->vpl_static = BN_VPL_OFF;
}

static bn_result run_level(gbench *b, glev *L, int li, bn_rt_context *ctx, bn_rt_frames *fr, bn_error *err)
{
    const bn_bench_io *io = b->io;
    char dir[PATH_MAX + 32];
    snprintf(dir, sizeof dir, "%s/r%d", b->work, li);
    snprintf(L->baked, sizeof L->baked, "%s/level.gltf", dir);
    if (!b->quiet)
        fprintf(io->err, "%s %s: baking %s (roughness %g)\n", io->prog, CMD, L->level, L->roughness);
    bn_result r = bn_bench_bake_level(io, L->level, L->baked, b->data_dir, "copper=Cu", b->probe_size, b->probe_spp,
                                BN_BAKE_SPECULAR_ALWAYS, b->threads, NULL, &L->bake_s, err);
    if (r != BN_OK)
        return r;
    int n = b->size * b->size;
    float *imgs = malloc((size_t)NVAR * n * 4 * sizeof(float)), *ref = malloc((size_t)n * 4 * sizeof(float));
    unsigned char *mask = malloc((size_t)n);
    double *tt = malloc((size_t)NVAR * b->frames * sizeof(double));
    bn_rt_asset *a = NULL;
    bn_ref_scene *rs = NULL;
    if (!imgs || !ref || !mask || !tt) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        goto done;
    }
    int node = -1;
    if ((r = bn_bench_open_level(ctx, L->baked, b->data_dir, b->threads, &a, &node, &rs, err)) != BN_OK)
        goto done;
    for (int ci = 0; ci < NCASE && r == BN_OK; ci++) {
        double t = case_time[ci], mn[3], mx[3];
        if (!bn_rt_asset_node_bounds(a, node, t, mn, mx)) {
            r = bn_error_set(err, BN_ERR_INVALID, "no bounds");
            break;
        }
        /* bench reflection's view: from the front and below */
        double c[3], eye[3], u[3] = {-0.3, -0.6, -0.75}, ul = sqrt(0.09 + 0.36 + 0.5625);
        for (int k = 0; k < 3; k++) {
            c[k] = 0.5 * (mn[k] + mx[k]);
            eye[k] = c[k] + 3.0 * u[k] / ul;
        }
        bn_rt_camera cam;
        bn_rt_camera_look_at(&cam, eye, c, NULL, 45.0 * 3.14159265358979323846 / 180.0);
        bn_rt_camera_frame_bounds(&cam, mn, mx, 1.2, 1.0);
        if (!b->quiet)
            fprintf(io->err, "%s %s: roughness %g, %g %%: reference (2 x %d spp)\n", io->prog, CMD, L->roughness,
                    case_disp[ci], b->spp);
        if ((r = bn_bench_ref_pair(rs, a, &cam, t, b->size, b->spp, mask, ref, &L->pixels, &L->noise[ci], NULL, err)) !=
            BN_OK)
            break;
        bn_rt_frame_desc rd;
        memset(&rd, 0, sizeof rd);
        rd.camera = &cam;
        rd.width = rd.height = b->size;
        rd.time = t;
        rd.output = BN_RT_OUTPUT_HDR;
        for (int v = 0; v < NVAR && r == BN_OK; v++) {
            set_var(&rd, &b->var[v]);
            bn_rt_frame_stats st;
            r = bn_rt_frames_prepare(fr, a, &rd, err);
            if (r == BN_OK)
                r = bn_rt_render_frame(fr, a, &rd, &st, err);
            if (r == BN_OK)
                r = bn_rt_frame_read_rgba32f(fr, imgs + (size_t)v * n * 4, NULL, NULL, err);
            if (r == BN_OK && b->var[v].glossy == BN_RT_GLOSSY_AUTO && ci == 0) {
                static const char *pn[BN_RT_PATH_COUNT] = {"none", "mirror", "prefiltered", "clusters", "vpl"};
                for (int k = 0; k < st.draws; k++)
                    if (st.draw[k].kind == BN_RT_DRAW_METAL && st.draw[k].path >= 0 && st.draw[k].path < BN_RT_PATH_COUNT)
                        snprintf(L->auto_path, sizeof L->auto_path, "%s", pn[st.draw[k].path]);
            }
        }
        for (int v = 0; v < NVAR && r == BN_OK; v++)
            L->res[ci][v].rel = bn_bench_rel_rmse(imgs + (size_t)v * n * 4, ref, mask, n);
        for (int v = 0; v < NVAR && r == BN_OK; v++) {
            set_var(&rd, &b->var[v]);
            r = bn_bench_frame_timed(ctx, fr, a, &rd, NULL, err);
        }
        for (int k = 0; k < b->frames && r == BN_OK; k++)
            for (int v = 0; v < NVAR && r == BN_OK; v++) {
                set_var(&rd, &b->var[v]);
                r = bn_bench_frame_timed(ctx, fr, a, &rd, &tt[(size_t)v * b->frames + k], err);
            }
        for (int v = 0; v < NVAR && r == BN_OK; v++)
            L->res[ci][v].ms = bn_median(tt + (size_t)v * b->frames, b->frames);
    }
done:
    free(imgs);
    free(ref);
    free(mask);
    free(tt);
    bn_ref_scene_close(rs);
    bn_rt_asset_free(a);
    return r;
}

/* The best cluster variant of a cell (index), and the localized prefiltered. */
static int best_cluster(const glev *L, int ci)
{
    int best = 0;
    for (int v = 1; v < 8; v++)
        if (L->res[ci][v].rel < L->res[ci][best].rel)
            best = v;
    return best;
}

static void report(const gbench *b, FILE *f, int md)
{
    if (md) {
        fprintf(f, "Machine: %s; renderer %s. Frames %dx%d; probe %d^2 x 6 (%d rays per texel) with its GGX chain; "
                   "reference %d spp x 2 seeds; median of %d round-robin frames.\n\n",
                b->machine, b->renderer, b->size, b->size, b->probe_size, b->probe_spp, b->spp, b->frames);
        fprintf(f, "Command: `burnish bench glossy --level 0.2=cornell_glossy_r20.gltf --level 0.4=... --level 0.7=... "
                   "--level 1=... --probe-size %d --probe-spp %d --size %d --spp %d --frames %d` (`make bench` "
                   "makes the levels with `make_cornell_reflection.mjs --glossy` and adds the outputs).\n\n",
                b->probe_size, b->probe_spp, b->size, b->spp, b->frames);
    } else {
        fprintf(f, "machine: %s\nrenderer: %s\n", b->machine, b->renderer);
    }
    for (int li = 0; li < b->nlev; li++) {
        const glev *L = &b->lev[li];
        if (md)
            fprintf(f, "**copper, roughness %g** (bake %.1f s; auto takes the %s path). Relative RMSE over the sphere's "
                       "%d pixels per displacement; median frame time at 50 %%.\n\n"
                       "| variant | 0 %% | 10 %% | 25 %% | 50 %% | ms 50 %% |\n|---|---:|---:|---:|---:|---:|\n",
                    L->roughness, L->bake_s, L->auto_path, L->pixels);
        else
            fprintf(f, "\ncopper, roughness %g (bake %.1f s; auto: %s)\n%-28s %8s %8s %8s %8s %8s\n", L->roughness,
                    L->bake_s, L->auto_path, "variant", "0%", "10%", "25%", "50%", "ms 50%");
        for (int v = 0; v < NVAR; v++)
            fprintf(f, md ? "| %s | %.4f | %.4f | %.4f | %.4f | %.2f |\n" : "%-28s %8.4f %8.4f %8.4f %8.4f %8.2f\n",
                    b->var[v].name, L->res[0][v].rel, L->res[1][v].rel, L->res[2][v].rel, L->res[3][v].rel,
                    L->res[3][v].ms);
        if (md)
            fprintf(f, "| *reference noise* | %.4f | %.4f | %.4f | %.4f | |\n\n", L->noise[0], L->noise[1], L->noise[2],
                    L->noise[3]);
        else
            fprintf(f, "%-28s %8.4f %8.4f %8.4f %8.4f\n", "reference noise", L->noise[0], L->noise[1], L->noise[2],
                    L->noise[3]);
    }
    /* the target */
    int pass = 1, cells = 0, ok = 0;
    double worst = 0;
    for (int li = 0; li < b->nlev; li++)
        for (int ci = 0; ci < NCASE; ci++) {
            const glev *L = &b->lev[li];
            double better = fmin(L->res[ci][best_cluster(L, ci)].rel, L->res[ci][9].rel), a = L->res[ci][10].rel;
            double ratio = a / better;
            int good = ratio <= 1.10;
            pass &= good;
            ok += good;
            cells++;
            worst = fmax(worst, ratio);
        }
    if (md)
        fprintf(f, "Target: | %s | auto within 10 %% of the better of the best clusters and localized "
                   "prefiltering in every cell | %d of %d cells; worst auto / better = %.2f |\n",
                pass ? "PASS" : "FAIL", ok, cells, worst);
    else
        fprintf(f, "\ntarget:\n  %s  auto within 10 %% of the better of the best clusters and localized prefiltering in "
                   "every cell: %d of %d cells; worst auto / better = %.2f\n",
                pass ? "PASS" : "FAIL", ok, cells, worst);
}

static void write_tables(const void *user, FILE *f, int csv)
{
    const gbench *b = user;
    if (csv) {
        fprintf(f, "roughness,displacement_pct,variant,rel_rmse,median_ms,ref_noise\n");
        for (int li = 0; li < b->nlev; li++)
            for (int ci = 0; ci < NCASE; ci++)
                for (int v = 0; v < NVAR; v++)
                    fprintf(f, "%g,%g,%s,%.6g,%.4f,%.6g\n", b->lev[li].roughness, case_disp[ci], b->var[v].name,
                            b->lev[li].res[ci][v].rel, b->lev[li].res[ci][v].ms, b->lev[li].noise[ci]);
    } else {
        report(b, f, 1);
    }
}

static int gnuplot_run(const gbench *b, const char *png, const char *body, bn_error *err)
{
    char gp[PATH_MAX + 32];
    snprintf(gp, sizeof gp, "%s/glossy.gp", b->work);
    return bn_bench_gnuplot_png(gp, png, 1100, 700, body, err);
}

static int plots(const gbench *b, const char *pareto, const char *disp, bn_error *err)
{
    char dat[PATH_MAX + 32];
    snprintf(dat, sizeof dat, "%s/glossy.dat", b->work);
    FILE *f = fopen(dat, "w");
    if (!f) {
        bn_error_set(err, BN_ERR_IO, "%s: %s", dat, strerror(errno));
        return -1;
    }
    /* block li: per variant at 50 %: ms rel name; block nlev + li: per displacement: disp, best clusters, pref unloc, pref loc, auto, noise */
    for (int li = 0; li < b->nlev; li++) {
        for (int v = 0; v < NVAR; v++)
            fprintf(f, "%.4f %.6g \"%s\"\n", b->lev[li].res[3][v].ms, fmax(b->lev[li].res[3][v].rel, 1e-5),
                    b->var[v].name);
        fprintf(f, "\n\n");
    }
    for (int li = 0; li < b->nlev; li++) {
        for (int ci = 0; ci < NCASE; ci++) {
            const glev *L = &b->lev[li];
            fprintf(f, "%g %.6g %.6g %.6g %.6g %.6g\n", case_disp[ci], L->res[ci][best_cluster(L, ci)].rel,
                    L->res[ci][8].rel, L->res[ci][9].rel, L->res[ci][10].rel, L->noise[ci]);
        }
        fprintf(f, "\n\n");
    }
    fclose(f);
    char body[8192];
    int rc = 0;
    if (pareto) {
        int o = snprintf(body, sizeof body,
                         "set title 'Thesis III at 50 %% displacement: error against frame time (llvmpipe, %dx%d)'\n"
                         "set logscale xy\nset grid\nset xlabel 'median frame time (ms)'\n"
                         "set ylabel 'relative RMSE vs the reference'\nset key outside right\nplot ",
                         b->size, b->size);
        for (int li = 0; li < b->nlev && o < (int)sizeof body - 200; li++)
            o += snprintf(body + o, sizeof body - (size_t)o, "%s'%s' index %d using 1:2 with points pt %d ps 1.3 title 'roughness %g'",
                          li ? ", " : "", dat, li, 5 + 2 * li, b->lev[li].roughness);
        snprintf(body + o, sizeof body - (size_t)o, "\n");
        rc |= gnuplot_run(b, pareto, body, err);
    }
    if (disp && rc == 0) {
        snprintf(body, sizeof body,
                 "set multiplot layout 2,2 title 'Thesis III: error against the displacement from the probe centre'\n"
                 "set logscale y\nset grid\nset xlabel 'displacement (%% of the room half size)'\n"
                 "set ylabel 'relative RMSE'\nset key top left font ',8'\n"
                 "do for [i=0:%d] {\n"
                 "  set title sprintf('copper, roughness %%s', word('%g %g %g %g', i + 1))\n"
                 "  plot '%s' index %d + i using 1:2 with linespoints lw 2 title 'best clusters', "
                 "'' index %d + i using 1:3 with linespoints title 'prefiltered unlocalized', "
                 "'' index %d + i using 1:4 with linespoints lw 2 title 'prefiltered localized', "
                 "'' index %d + i using 1:5 with linespoints dt 2 lw 2 title 'auto', "
                 "'' index %d + i using 1:6 with lines dt 3 lc rgb '#606060' title 'reference noise'\n"
                 "}\nunset multiplot\n",
                 b->nlev - 1, b->nlev > 0 ? b->lev[0].roughness : 0, b->nlev > 1 ? b->lev[1].roughness : 0,
                 b->nlev > 2 ? b->lev[2].roughness : 0, b->nlev > 3 ? b->lev[3].roughness : 0, dat, b->nlev, b->nlev,
                 b->nlev, b->nlev, b->nlev);
        rc |= gnuplot_run(b, disp, body, err);
    }
    return rc;
}

int bn_bench_glossy(const bn_bench_io *io, int argc, char **argv)
{
    enum { O_LEVEL = 256, O_PARETO, O_DISP };
    static const struct option opts[] = {
        {"level", required_argument, 0, O_LEVEL},        BN_BENCH_RUN_OPTIONS, BN_BENCH_REF_OPTIONS,
        {"plot-pareto", required_argument, 0, O_PARETO}, {"plot-displacement", required_argument, 0, O_DISP},
        {"help", no_argument, 0, 'h'},                   {0, 0, 0, 0},
    };
    static gbench b;
    memset(&b, 0, sizeof b);
    b.io = io;
    bn_bench_opts o = {.size = 96, .spp = 64, .frames = 5, .probe_size = 128, .probe_spp = 16};
    const char *pareto = NULL, *disp = NULL;
    int c, v;
    optind = 1;
    while ((c = getopt_long(argc, argv, "qh", opts, NULL)) != -1) {
        switch (c) {
        case O_LEVEL: {
            char *eq = strchr(optarg, '=');
            double r;
            if (!eq || b.nlev >= NLEV_MAX || sscanf(optarg, "%lf", &r) != 1 || !(r >= 0 && r <= 1)) {
                bn_bench_error(io, CMD, "--level: expected R=LEVEL with 0 <= R <= 1 (at most %d), got \"%s\"", NLEV_MAX, optarg);
                return BN_BENCH_EXIT_USAGE;
            }
            b.lev[b.nlev].roughness = r;
            b.lev[b.nlev++].level = eq + 1;
            break;
        }
        case O_PARETO: pareto = optarg; break;
        case O_DISP: disp = optarg; break;
        case 'h': return bn_bench_help(io, help, 1);
        default:
            if ((v = bn_bench_other_opt(io, CMD, help, c, optarg, &o)) >= 0)
                return v;
        }
    }
    b.size = o.size, b.frames = o.frames, b.threads = o.threads, b.quiet = o.quiet;
    b.spp = o.spp, b.probe_size = o.probe_size, b.probe_spp = o.probe_spp;
    const char *csv = o.csv, *md = o.md, *work = o.work, *data = o.data;
    if (!bn_bench_required(io, CMD, argc, argv, optind, b.nlev > 0, "at least one --level R=LEVEL (see --help)"))
        return BN_BENCH_EXIT_USAGE;
    const char *levels[NLEV_MAX];
    for (int li = 0; li < b.nlev; li++)
        levels[li] = b.lev[li].level;
    int irc = bn_bench_check_levels(io, CMD, levels, b.nlev);
    if (irc == BN_BENCH_EXIT_OK)
        irc = bn_bench_data_dir(io, CMD, data, &b.data_dir);
    if (irc != BN_BENCH_EXIT_OK)
        return irc;
    int temp = !work;
    int wrc = bn_bench_work_dir(io, CMD, work, b.work, sizeof b.work);
    if (wrc != BN_BENCH_EXIT_OK)
        return wrc;
    make_variants(&b);
    bn_bench_machine(b.machine, sizeof b.machine);
    int rc = BN_BENCH_EXIT_INTERNAL;
    bn_error err = {0};
    bn_rt_context *ctx = NULL;
    bn_rt_frames *fr = NULL;
    bn_result r;
    if (bn_bench_open_gl(io, CMD, b.size, b.size, &ctx, &fr, b.renderer, sizeof b.renderer) != BN_BENCH_EXIT_OK)
        goto done;
    for (int li = 0; li < b.nlev; li++)
        if ((r = run_level(&b, &b.lev[li], li, ctx, fr, &err)) != BN_OK) {
            bn_bench_error(io, CMD, "%s: %s", b.lev[li].level, err.msg);
            rc = bn_bench_level_exit(r);
            goto done;
        }
    report(&b, io->out, 0);
    rc = BN_BENCH_EXIT_OK;
    if ((csv && bn_bench_write_table(io, CMD, csv, write_tables, &b, 1) != 0) ||
        (md && bn_bench_write_table(io, CMD, md, write_tables, &b, 0) != 0))
        rc = BN_BENCH_EXIT_OUTPUT;
    if ((pareto || disp) && plots(&b, pareto, disp, &err) != 0) {
        bn_bench_error(io, CMD, "%s", err.msg);
        rc = BN_BENCH_EXIT_OUTPUT;
    }
done:
    bn_rt_frames_destroy(fr);
    bn_rt_context_destroy(ctx);
    if (temp) {
        for (int li = 0; li < b.nlev; li++) {
            char p[PATH_MAX + 32];
            snprintf(p, sizeof p, "%s/r%d", b.work, li);
            bn_bench_rmtree(p);
        }
        bn_bench_rmtree(b.work);
    }
    return rc;
}
