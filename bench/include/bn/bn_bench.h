/* bn_bench.h: the studies behind `burnish bench <study>` and what they share
 * with the rendering commands.
 *
 * A study takes its command line (argv[0] is the study's name), writes its
 * tables into io->out and its progress, notes and errors into io->err, and
 * returns one of the exit codes below. It never prints anywhere else and
 * never exits. Each study parses its own options (they are its parameters and
 * its --help documents them next to their defaults) with the harness's
 * parsers; the caller dispatches and hands over the streams. */
#ifndef BN_BENCH_H
#define BN_BENCH_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "bn/bn_error.h"
#include "bn/bn_fresnel_fit.h"
#include "bn/bn_metals.h"
#include "bn/bn_reference.h"
#include "bn/bn_runtime.h"
#include "bn/bn_spectrum.h"

/* What a study returns: the exit codes of the burnish command. */
enum {
    BN_BENCH_EXIT_OK = 0,
    BN_BENCH_EXIT_USAGE = 1,    /* bad command line */
    BN_BENCH_EXIT_INPUT = 2,    /* an input cannot be read or parsed */
    BN_BENCH_EXIT_INVALID = 3,  /* an input is readable but invalid */
    BN_BENCH_EXIT_OUTPUT = 4,   /* an output cannot be written */
    BN_BENCH_EXIT_INTERNAL = 5, /* out of memory or an internal error */
};

/* Where a study writes, and how it finds the measured data. */
typedef struct bn_bench_io {
    FILE *out;        /* the report: tables, targets, the help of -h */
    FILE *err;        /* errors, warnings, progress, the help after a bad option */
    const char *prog; /* prefix of every message ("burnish") */
    /* The data directory for --data-dir DIR (NULL: not given); NULL when none
     * holds the measured metals. */
    const char *(*data_dir)(const char *explicit_dir);
    /* The memory budget of the loads (bn_budget.h; 0: BN_MAX_MEMORY_DEFAULT):
     * what --max-memory gave. */
    uint64_t max_memory;
    /* 1: --fallback: errors inside BURNISH_metals objects are not refused; the
     * objects fall back to core PBR with a warning (bn_rt_asset_desc.fallback). */
    int fallback;
} bn_bench_io;

/* The studies. */
int bn_bench_fresnel(const bn_bench_io *io, int argc, char **argv);
int bn_bench_bake(const bn_bench_io *io, int argc, char **argv);
int bn_bench_render(const bn_bench_io *io, int argc, char **argv);
int bn_bench_reflection(const bn_bench_io *io, int argc, char **argv);
int bn_bench_vpl(const bn_bench_io *io, int argc, char **argv);
int bn_bench_glossy(const bn_bench_io *io, int argc, char **argv);

/* ---- messages and exit codes ---- */

/* "<prog> <cmd>: <message>\n" to io->err (cmd NULL: "<prog>: "). */
void bn_bench_error(const bn_bench_io *io, const char *cmd, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
void bn_bench_verror(const bn_bench_io *io, const char *cmd, const char *fmt, va_list ap)
    __attribute__((format(printf, 3, 0)));
/* The exit code of a library result's class. */
int bn_bench_exit_code(bn_result r);
/* The exit code of a failed bn_rt_asset_load. */
int bn_bench_asset_exit_code(bn_result r);

/* ---- options ---- */

/* Strict number options; print an error and return 0 on failure. */
int bn_bench_parse_double(const bn_bench_io *io, const char *cmd, const char *opt, const char *s, double lo, double hi,
                          double *out);
int bn_bench_parse_int(const bn_bench_io *io, const char *cmd, const char *opt, const char *s, long lo, long hi,
                       int *out);

/* Camera options: --camera N, --look-at, --yfov, --frame-metal. */
typedef struct bn_bench_camera_opts {
    int camera;          /* -1: not given */
    int look_at;         /* --look-at given */
    double eye[3], target[3], up[3];
    int have_up;
    double yfov_deg;     /* 0: the camera's, or 45 */
    int frame_metal;     /* keep the direction, frame the first dynamic metal */
} bn_bench_camera_opts;

/* The camera options of the rendering commands and bench render, for
 * getopt_long: --camera N, --look-at EX,EY,EZ,TX,TY,TZ[,UX,UY,UZ], --yfov DEG
 * (--frame-metal is the commands' own). bn_bench_parse_camera_opt takes one
 * (its code c): 1 parsed, 0 not one of them, -1 a bad value (the error
 * printed). */
enum { BN_BENCH_O_CAMERA = 1100, BN_BENCH_O_LOOK_AT, BN_BENCH_O_YFOV };
#define BN_BENCH_CAMERA_OPTIONS                                                                                      \
    {"camera", required_argument, 0, BN_BENCH_O_CAMERA}, {"look-at", required_argument, 0, BN_BENCH_O_LOOK_AT},     \
        {"yfov", required_argument, 0, BN_BENCH_O_YFOV}
int bn_bench_parse_camera_opt(const bn_bench_io *io, const char *cmd, int c, const char *arg, bn_bench_camera_opts *o);

/* "WxH" with 1 <= W, H <= 16384; prints an error and returns 0 on failure. */
int bn_bench_parse_size(const bn_bench_io *io, const char *cmd, const char *s, int *w, int *h);
/* "ex,ey,ez,tx,ty,tz[,ux,uy,uz]"; prints an error and returns 0 on failure. */
int bn_bench_parse_look_at(const bn_bench_io *io, const char *cmd, const char *s, bn_bench_camera_opts *o);

/* The camera the options ask for at time t: --look-at, else --camera N
 * (default 0 when the asset has cameras), else the scene framed from the
 * front (-Z view, a little from above); then --yfov and --frame-metal. */
bn_result bn_bench_camera(const bn_rt_asset *a, const bn_bench_camera_opts *o, double t, double aspect,
                          bn_rt_camera *cam, bn_error *err);

/* ---- GL ---- */

/* A headless GL 4.5 context of w x h, and a frame renderer when fr is not
 * NULL; renderer (may be NULL) gets "RENDERER; VERSION". BN_BENCH_EXIT_OK,
 * else BN_BENCH_EXIT_INTERNAL with the reason printed (what was made is in
 * *ctx / *fr for the caller to destroy). */
int bn_bench_open_gl(const bn_bench_io *io, const char *cmd, int w, int h, bn_rt_context **ctx, bn_rt_frames **fr,
                     char *renderer, size_t cap);

/* ---- assets ---- */

/* Warning printer for bn_rt_asset_desc.warn: user is a bn_bench_warn_ctx;
 * to io->err (stderr's place of the caller) unless quiet. */
typedef struct bn_bench_warn_ctx {
    const char *cmd;
    int quiet;
    int count;
    const bn_bench_io *io; /* set by bn_bench_load_asset */
} bn_bench_warn_ctx;
void bn_bench_print_warning(void *user, bn_rt_warning code, const char *message);

/* Load an asset (ctx NULL: without GL), warnings printed through wc (which
 * must outlive the asset). Returns BN_BENCH_EXIT_OK, or the exit code after
 * printing the error. */
int bn_bench_load_asset(const bn_bench_io *io, const char *cmd, bn_rt_context *ctx, const char *file,
                        int allow_outside_uris, bn_bench_warn_ctx *wc, bn_rt_asset **asset);

/* Why a VPL sum can be cut short on llvmpipe (bn_rt_draw_stats.vpl_cut): one
 * sentence for render --stats, bench render and bench vpl. */
extern const char bn_bench_vpl_cut_why[];

/* A linear value in [0, 1] (clamped; NaN: 0) to an 8-bit sRGB code: the
 * reference's PNGs and the studies' images. */
unsigned char bn_bench_srgb8(double x);

/* ---- the reference renderer's view of the runtime's frame ---- */

/* A bn_ref frame desc's `ray` and `node_world` callbacks with user = a
 * bn_bench_ref_view, so both renderers see the same camera and the same
 * animated nodes at time t. */
typedef struct bn_bench_ref_view {
    const bn_rt_camera *cam;
    const bn_rt_asset *asset;
    double t;
} bn_bench_ref_view;
void bn_bench_ref_cam_ray(void *user, int w, int h, double px, double py, double o[3], double d[3]);
int bn_bench_ref_node_world(void *user, int node, double m[16]);
/* The metal pixels of a reference image whose four neighbours are metal too
 * (no silhouette pixels); returns their count. */
int bn_bench_ref_metal_mask(const bn_ref_image *r, unsigned char *mask);

/* ---- processes and folders ---- */

/* Run argv[0] (PATH lookup) with argv, its stdout and stderr to log_path
 * (NULL: inherited); returns its exit status, or -1 (err set) when it could
 * not be started or was killed. */
int bn_bench_run_process(char *const argv[], const char *log_path, bn_error *err);
/* Make a private temporary directory (mkdtemp); returns 0 on success. */
int bn_bench_tempdir(char *out, size_t cap);
/* Remove a directory made by bn_bench_tempdir and the plain files in it. */
void bn_bench_rmtree(const char *dir);

/* ---- every Fresnel model fitted to every measured metal (bench fresnel,
 * burnish metals) ---- */

typedef struct bn_metal_study {
    bn_fresnel_truth truth;
    bn_fresnel_model model[BN_FIT_METHOD_COUNT];
    bn_fresnel_error error[BN_FIT_METHOD_COUNT];
    bn_fresnel_model budget;     /* bn_fresnel_fit_budget's pick */
    bn_fresnel_error budget_error;
    int budget_met;
    double edge_tint[3];         /* Gulbrandsen g of the effective n, k */
} bn_metal_study;

typedef struct bn_fresnel_study {
    bn_spectral_rgb rgb;
    bn_metal metals[BN_METAL_COUNT];
    bn_metal_study s[BN_METAL_COUNT];
    int samples;
    double budget;
} bn_fresnel_study;

/* Load data from data_dir and fit everything. */
bn_result bn_fresnel_study_run(bn_fresnel_study *st, const char *data_dir, int samples, double budget,
                               bn_error *err);
void bn_fresnel_study_free(bn_fresnel_study *st);

/* Print a model's parameters compactly ("t=(..) a=(..)") into buf. */
void bn_fresnel_model_params_str(const bn_fresnel_model *m, char *buf, size_t cap);

#endif
