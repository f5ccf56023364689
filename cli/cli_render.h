/* cli_render.h: what `burnish render`, `burnish view` and `burnish bench
 * render` share: frame size and camera options, warnings printed from the
 * runtime's callback. */
#ifndef BN_CLI_RENDER_H
#define BN_CLI_RENDER_H

#include "bn/bn_reference.h"
#include "bn/bn_runtime.h"

/* Camera options: --camera N, --look-at, --yfov, --frame-metal. */
typedef struct bn_cli_camera_opts {
    int camera;          /* -1: not given */
    int look_at;         /* --look-at given */
    double eye[3], target[3], up[3];
    int have_up;
    double yfov_deg;     /* 0: the camera's, or 45 */
    int frame_metal;     /* keep the direction, frame the first dynamic metal */
} bn_cli_camera_opts;

/* "WxH" with 1 <= W, H <= 16384; prints an error and returns 0 on failure. */
int bn_cli_parse_size(const char *cmd, const char *s, int *w, int *h);
/* "ex,ey,ez,tx,ty,tz[,ux,uy,uz]"; prints an error and returns 0 on failure. */
int bn_cli_parse_look_at(const char *cmd, const char *s, bn_cli_camera_opts *o);

/* The camera the options ask for at time t: --look-at, else --camera N
 * (default 0 when the asset has cameras), else the scene framed from the
 * front (-Z view, a little from above); then --yfov and --frame-metal. */
bn_result bn_cli_camera(const bn_rt_asset *a, const bn_cli_camera_opts *o, double t, double aspect, bn_rt_camera *cam,
                        bn_error *err);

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
/* Why a VPL sum can be cut short on llvmpipe (bn_rt_draw_stats.vpl_cut): one
 * sentence for render --stats, bench render and bench vpl. */
extern const char bn_cli_vpl_cut_why[];

/* Warning printer for bn_rt_asset_desc.warn: user is a bn_cli_warn_ctx. */
typedef struct bn_cli_warn_ctx {
    const char *cmd;
    int quiet;
    int count;
} bn_cli_warn_ctx;
void bn_cli_print_warning(void *user, bn_rt_warning code, const char *message);

/* Exit code of a failed bn_rt_asset_load. */
int bn_cli_asset_exit_code(bn_result r);

/* The operands of render, view and reference: exactly one asset (returned),
 * an output -o ending in .png or .exr where `out_required` (*exr tells
 * which), --camera and --look-at not both. NULL after printing the error:
 * the caller exits BN_EXIT_USAGE. */
const char *bn_cli_render_operands(const char *cmd, int argc, char **argv, int optind, const char *out, int out_required,
                                   const bn_cli_camera_opts *cam, int *exr);
/* Load an asset for the apps (ctx NULL: without GL), warnings printed through
 * wc (which must outlive the asset). Returns BN_EXIT_OK, or the exit code
 * after printing the error. */
int bn_cli_load_asset(const char *cmd, bn_rt_context *ctx, const char *file, int allow_outside_uris,
                      bn_cli_warn_ctx *wc, bn_rt_asset **asset);

/* The reference renderer's view of the runtime's frame (burnish reference and
 * the studies): a bn_ref frame desc's `ray` and `node_world` callbacks with
 * user = a bn_cli_ref_view, so both renderers see the same camera and the
 * same animated nodes at time t. */
typedef struct bn_cli_ref_view {
    const bn_rt_camera *cam;
    const bn_rt_asset *asset;
    double t;
} bn_cli_ref_view;
void bn_cli_ref_cam_ray(void *user, int w, int h, double px, double py, double o[3], double d[3]);
int bn_cli_ref_node_world(void *user, int node, double m[16]);
/* The metal pixels of a reference image whose four neighbours are metal too
 * (no silhouette pixels); returns their count. */
int bn_cli_ref_metal_mask(const bn_ref_image *r, unsigned char *mask);

#endif
