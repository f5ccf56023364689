/* harness.h: what the studies repeat: the ends of their option loops,
 * timing, error metrics, tables, plots, the machine line. Internal to the
 * bench library. */
#ifndef BN_BENCH_HARNESS_H
#define BN_BENCH_HARNESS_H

#include <stddef.h>
#include <stdio.h>

#include "bn/bn_bake.h"
#include "bn/bn_bench.h"
#include "bn/bn_runtime.h"

/* ---- options ---- */

/* -h: the help to io->out, BN_BENCH_EXIT_OK; an unknown option: the help to
 * io->err, BN_BENCH_EXIT_USAGE. */
int bn_bench_help(const bn_bench_io *io, const char *help, int asked);
/* An operand left after the options: prints "unexpected argument" and returns
 * 0; 1 when there is none. */
int bn_bench_no_operands(const bn_bench_io *io, const char *cmd, int argc, char **argv, int first);

/* The options of the studies that bake a level and measure its frames
 * (glossy, reflection, vpl), parsed the same way everywhere:
 *   BN_BENCH_RUN_OPTIONS: --size N (16..2048), --frames N (3..1000),
 *     --threads N (1..256), --work DIR, --csv FILE, --markdown FILE,
 *     --data-dir DIR, -q/--quiet;
 *   BN_BENCH_REF_OPTIONS (bake + reference): --probe-size N (a power of two
 *     in 16..1024), --probe-spp N (1..4096), --spp N (1..2^20).
 * The study sets the defaults in a bn_bench_opts and passes every getopt_long
 * code to bn_bench_parse_opt: 1 parsed, 0 not one of them, -1 a bad value
 * (the error printed). */
typedef struct bn_bench_opts {
    int size, frames, threads, quiet;
    int probe_size, probe_spp, spp;
    const char *work, *csv, *md, *data;
} bn_bench_opts;
enum {
    BN_BENCH_O_SIZE = 1000, BN_BENCH_O_FRAMES, BN_BENCH_O_THREADS, BN_BENCH_O_WORK, BN_BENCH_O_CSV, BN_BENCH_O_MD,
    BN_BENCH_O_DATA, BN_BENCH_O_PSIZE, BN_BENCH_O_PSPP, BN_BENCH_O_SPP
};
#define BN_BENCH_RUN_OPTIONS                                                                                         \
    {"size", required_argument, 0, BN_BENCH_O_SIZE}, {"frames", required_argument, 0, BN_BENCH_O_FRAMES},            \
        {"threads", required_argument, 0, BN_BENCH_O_THREADS}, {"work", required_argument, 0, BN_BENCH_O_WORK},      \
        {"csv", required_argument, 0, BN_BENCH_O_CSV}, {"markdown", required_argument, 0, BN_BENCH_O_MD},            \
        {"data-dir", required_argument, 0, BN_BENCH_O_DATA}, {"quiet", no_argument, 0, 'q'}
#define BN_BENCH_REF_OPTIONS                                                                                         \
    {"probe-size", required_argument, 0, BN_BENCH_O_PSIZE}, {"probe-spp", required_argument, 0, BN_BENCH_O_PSPP},    \
        {"spp", required_argument, 0, BN_BENCH_O_SPP}
int bn_bench_parse_opt(const bn_bench_io *io, const char *cmd, int c, const char *arg, bn_bench_opts *o);
/* The default branch of a study's option loop: bn_bench_parse_opt, then a bad
 * value is BN_BENCH_EXIT_USAGE and an unknown option the help to io->err
 * (bn_bench_help). Returns -1 when c was parsed (go on), else the exit code. */
int bn_bench_other_opt(const bn_bench_io *io, const char *cmd, const char *help, int c, const char *arg,
                       bn_bench_opts *o);
/* After the options: no operand left and the required ones given (have);
 * else "unexpected argument" or `missing` printed and 0. */
int bn_bench_required(const bn_bench_io *io, const char *cmd, int argc, char **argv, int first, int have,
                      const char *missing);

/* The study's work folder into out: --work DIR (made when missing; its
 * failure BN_BENCH_EXIT_OUTPUT) or a new temporary folder (failure
 * BN_BENCH_EXIT_INTERNAL); prints the error. BN_BENCH_EXIT_OK on success. */
int bn_bench_work_dir(const bn_bench_io *io, const char *cmd, const char *work, char *out, size_t cap);
/* A study's level baked in process: `level` -> `baked` with the one metal
 * assignment `metal` ("MATERIAL=SYMBOL"), the study's probe face and rays per
 * texel, the GGX chain as `specular` says, `threads`; log (may be NULL) gets
 * the bake's lines (user: the io). The wall time goes to *seconds. */
bn_result bn_bench_bake_level(const bn_bench_io *io, const char *level, const char *baked, const char *data_dir,
                              const char *metal, int probe_size, int probe_spp, bn_bake_specular specular, int threads,
                              void (*log)(void *user, int verbose, const char *line), double *seconds, bn_error *err);
/* A study's exit code for a level that failed with r: 2 unreadable or
 * unparsable, 3 invalid, else 5 (internal). */
int bn_bench_level_exit(bn_result r);
/* Each of the n levels readable: BN_BENCH_EXIT_OK, else BN_BENCH_EXIT_INPUT
 * with "LEVEL: cannot be read" printed. */
int bn_bench_check_levels(const bn_bench_io *io, const char *cmd, const char *const *levels, int n);
/* The measured data's folder (--data-dir or the CLI's lookup) into *out:
 * BN_BENCH_EXIT_OK, else BN_BENCH_EXIT_INPUT with the reason printed. */
int bn_bench_data_dir(const bn_bench_io *io, const char *cmd, const char *data, const char **out);

/* A baked level for a study: the runtime's asset (ctx), its first dynamic
 * metal node, and the reference renderer's scene (data_dir, threads). On
 * failure err is set; what was opened is in *a and *rs for the caller to
 * free. */
bn_result bn_bench_open_level(bn_rt_context *ctx, const char *baked, const char *data_dir, int threads,
                              bn_rt_asset **a, int *node, bn_ref_scene **rs, bn_error *err);

/* The reference of a study's view: two renders of rs (seeds 1 and 2, spp,
 * metal only, size x size) through the runtime camera cam at time t (the
 * animated nodes of a); the metal mask into mask (its count in *pixels),
 * their mean into ref (RGBA), the mean's noise into *noise and the two
 * renders' time into *seconds (NULL: not wanted). */
bn_result bn_bench_ref_pair(bn_ref_scene *rs, const bn_rt_asset *a, const bn_rt_camera *cam, double t, int size,
                            int spp, unsigned char *mask, float *ref, int *pixels, double *noise, double *seconds,
                            bn_error *err);

/* ---- timing ---- */

/* Render fd and swap (OSMesa: glFinish); *ms (when not NULL) the wall time
 * of both in milliseconds. */
bn_result bn_bench_frame_timed(bn_rt_context *ctx, bn_rt_frames *fr, const bn_rt_asset *a, const bn_rt_frame_desc *fd,
                               double *ms, bn_error *err);

/* ---- error metrics over RGBA float images (the 4th channel is ignored) ---- */

/* Relative RMSE of x against ref over the pixels of mask (NULL: every pixel),
 * sqrt(sum (x - ref)^2 / sum ref^2); a non-finite difference adds 1e60 (an
 * error, never hidden). NAN when ref is black there. */
double bn_bench_rel_rmse(const float *x, const float *ref, const unsigned char *mask, int n);
/* The same over mask with the largest absolute difference in *maxabs; a
 * non-finite difference counts as 1e30 in both. */
void bn_bench_rel_rmse_max(const float *x, const float *ref, const unsigned char *mask, int n, double *rel,
                           double *maxabs);
/* The relative RMSE of min(L, 1) over mask: the error of what the present
 * pass shows at exposure 1 (a bright emitter's reflection no longer
 * dominates); a non-finite pixel of x counts as 1e30. */
double bn_bench_rel_rmse_ldr(const float *x, const float *ref, const unsigned char *mask, int n);

/* The reference as the mean of two renders at different seeds a and b
 * (RGBA, n pixels) into mean; returns the mean's relative noise over mask,
 * sqrt(sum (a - b)^2 / 4 / sum mean^2) (NAN when black there). */
double bn_bench_ref_mean(const float *a, const float *b, const unsigned char *mask, int n, float *mean);

/* ---- tables and plots ---- */

/* Write path atomically with write(user, f, csv); on failure prints the
 * error and returns -1. */
typedef void (*bn_bench_table_fn)(const void *user, FILE *f, int csv);
int bn_bench_write_table(const bn_bench_io *io, const char *cmd, const char *path, bn_bench_table_fn write,
                         const void *user, int csv);

/* Run gnuplot on a script file; returns 0 on success. */
int bn_bench_gnuplot(const char *script_path, bn_error *err);
/* Write script_path with a pngcairo terminal of w x h pixels, its output a
 * temporary next to png, then body; run gnuplot on it and rename the image
 * to png (no partial image at png on failure). Returns 0 on success. */
int bn_bench_gnuplot_png(const char *script_path, const char *png, int w, int h, const char *body, bn_error *err);

/* "model name, N cores" from /proc/cpuinfo and sysconf (Linux): the machine
 * line of the reports. */
void bn_bench_machine(char *out, size_t cap);

#endif
