/* cli_render.h: what `burnish render`, `burnish view` and `burnish reference`
 * share: frame size and camera options, the glossy and VPL options, draw
 * statistics, operands, asset loading. The camera, the warning printer and
 * the reference<->runtime adapters are the bench harness's (bn_bench.h). */
#ifndef BN_CLI_RENDER_H
#define BN_CLI_RENDER_H

#include "bn/bn_bench.h"
#include "bn/bn_reference.h"
#include "bn/bn_runtime.h"

/* Camera options (--camera N, --look-at, --yfov, --frame-metal) and the
 * camera they ask for are the bench harness's bn_bench_camera_opts and
 * bn_bench_camera: bench render and bench vpl use them too. */

/* "WxH" with 1 <= W, H <= 16384; prints an error and returns 0 on failure. */
int bn_cli_parse_size(const char *cmd, const char *s, int *w, int *h);
/* "ex,ey,ez,tx,ty,tz[,ux,uy,uz]"; prints an error and returns 0 on failure. */
int bn_cli_parse_look_at(const char *cmd, const char *s, bn_bench_camera_opts *o);

/* The options of the view that render, view and reference share:
 *   --size WxH, the camera options (BN_BENCH_CAMERA_OPTIONS), --frame-metal,
 *   --time T (into *time);
 * and those of the runtime frame that render and view share:
 *   --method, --fresnel, --debug (into the frame desc).
 * Each parser takes one getopt_long code c: 1 parsed, 0 not one of them, -1 a
 * bad value (the error printed). */
enum { BN_CLI_O_SIZE = 950, BN_CLI_O_FRAME_METAL, BN_CLI_O_TIME, BN_CLI_O_METHOD, BN_CLI_O_FRESNEL, BN_CLI_O_DEBUG };
/* The option-table entries of those view options, for render, view and reference. */
#define BN_CLI_VIEW_OPTIONS                                                                                        \
    {"size", required_argument, 0, BN_CLI_O_SIZE}, BN_BENCH_CAMERA_OPTIONS,                                        \
        {"frame-metal", no_argument, 0, BN_CLI_O_FRAME_METAL}, {"time", required_argument, 0, BN_CLI_O_TIME}
int bn_cli_parse_view_opt(const char *cmd, int c, const char *arg, int *w, int *h, bn_bench_camera_opts *cam,
                          double *time);
int bn_cli_parse_frame_opt(const char *cmd, int c, const char *arg, bn_rt_frame_desc *fd);

/* The glossy and VPL options of render, view and bench render:
 *   --glossy auto|mirror|prefiltered|clusters|vpl, --cluster-face N,
 *   --cluster-mode auto|far|disc|unlocalized, --vpl MODE, --vpl-static MODE
 *   (off, unshadowed, full, ward, roulette), --vpl-threshold TAU, --vpl-count N.
 * BN_CLI_SHADING_OPTIONS lists them for getopt_long; bn_cli_parse_shading
 * takes one (its code c) into the frame desc: 1 parsed, 0 not one of them,
 * -1 a bad value (the error printed). */
enum {
    BN_CLI_O_GLOSSY = 900, BN_CLI_O_CLUSTER_FACE, BN_CLI_O_CLUSTER_MODE, BN_CLI_O_VPL, BN_CLI_O_VPL_STATIC,
    BN_CLI_O_VPL_THRESHOLD, BN_CLI_O_VPL_COUNT
};
#define BN_CLI_SHADING_OPTIONS                                                                                       \
    {"glossy", required_argument, 0, BN_CLI_O_GLOSSY}, {"cluster-face", required_argument, 0, BN_CLI_O_CLUSTER_FACE}, \
        {"cluster-mode", required_argument, 0, BN_CLI_O_CLUSTER_MODE}, {"vpl", required_argument, 0, BN_CLI_O_VPL},   \
        {"vpl-static", required_argument, 0, BN_CLI_O_VPL_STATIC},                                                   \
        {"vpl-threshold", required_argument, 0, BN_CLI_O_VPL_THRESHOLD},                                             \
        {"vpl-count", required_argument, 0, BN_CLI_O_VPL_COUNT}
/* The help lines of those options. */
extern const char bn_cli_shading_help[];
int bn_cli_parse_shading(const char *cmd, int c, const char *arg, bn_rt_frame_desc *fd);

/* Per draw: node, material, kind, glossy path (and cluster level), VPL term
 * (and, with count_vpl, the share of visibility tests skipped), then the
 * totals; to stdout. */
void bn_cli_print_draw_stats(const bn_rt_asset *a, const bn_rt_frame_stats *st);
/* Exit code of a failed bn_rt_asset_load. */
int bn_cli_asset_exit_code(bn_result r);

/* The operands of render, view and reference: exactly one asset (returned),
 * an output -o ending in .png or .exr where `out_required` (*exr tells
 * which), --camera and --look-at not both. NULL after printing the error:
 * the caller exits BN_EXIT_USAGE. */
const char *bn_cli_render_operands(const char *cmd, int argc, char **argv, int first, const char *out, int out_required,
                                   const bn_bench_camera_opts *cam, int *exr);
/* Load an asset for the apps (ctx NULL: without GL), warnings printed to
 * stderr through wc (which must outlive the asset; bn_bench_load_asset). Returns BN_EXIT_OK, or the exit code
 * after printing the error. */
int bn_cli_load_asset(const char *cmd, bn_rt_context *ctx, const char *file, int allow_outside_uris,
                      bn_bench_warn_ctx *wc, bn_rt_asset **asset);
/* bn_cli_load_asset, then the camera the options ask for at time t
 * (bn_bench_camera). Returns BN_EXIT_OK, or the exit code after printing the
 * error (a bad camera option: usage; else the asset is invalid). */
int bn_cli_load_view(const char *cmd, bn_rt_context *ctx, const char *file, int allow_outside_uris,
                     bn_bench_warn_ctx *wc, bn_rt_asset **asset, const bn_bench_camera_opts *cam_opts, double t,
                     double aspect, bn_rt_camera *cam);

#endif
