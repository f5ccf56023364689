/* cli_render.c: options and printing shared by the rendering commands (the
 * camera and asset loading are the bench harness's, with the CLI's streams). */
#include "cli_render.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "cli.h"

int bn_cli_parse_size(const char *cmd, const char *s, int *w, int *h)
{
    return bn_bench_parse_size(bn_cli_io(), cmd, s, w, h);
}

int bn_cli_parse_look_at(const char *cmd, const char *s, bn_bench_camera_opts *o)
{
    return bn_bench_parse_look_at(bn_cli_io(), cmd, s, o);
}

int bn_cli_asset_exit_code(bn_result r)
{
    return bn_bench_asset_exit_code(r);
}

int bn_cli_parse_view_opt(const char *cmd, int c, const char *arg, int *w, int *h, bn_bench_camera_opts *cam,
                          double *time)
{
    switch (c) {
    case BN_CLI_O_SIZE: return bn_cli_parse_size(cmd, arg, w, h) ? 1 : -1;
    case BN_BENCH_O_CAMERA:
    case BN_BENCH_O_LOOK_AT:
    case BN_BENCH_O_YFOV: return bn_bench_parse_camera_opt(bn_cli_io(), cmd, c, arg, cam) < 0 ? -1 : 1;
    case BN_CLI_O_FRAME_METAL: cam->frame_metal = 1; return 1;
    case BN_CLI_O_TIME: return bn_cli_parse_double(cmd, "--time", arg, -1e9, 1e9, time) ? 1 : -1;
    default: return 0;
    }
}

int bn_cli_parse_frame_opt(const char *cmd, int c, const char *arg, bn_rt_frame_desc *fd)
{
    int v;
    switch (c) {
    case BN_CLI_O_METHOD:
        if ((v = bn_rt_method_from_name(arg)) < 0) {
            bn_cli_error(cmd, "--method: expected none, classical, box, localized or reference, got \"%s\"", arg);
            return -1;
        }
        fd->method = (bn_rt_method)v;
        return 1;
    case BN_CLI_O_FRESNEL:
        if ((v = bn_rt_fresnel_from_name(arg)) < 0) {
            bn_cli_error(cmd, "--fresnel: expected fitted, exact or schlick, got \"%s\"", arg);
            return -1;
        }
        fd->fresnel = (bn_rt_fresnel)v;
        return 1;
    case BN_CLI_O_DEBUG:
        if ((v = bn_rt_debug_from_name(arg)) < 0) {
            bn_cli_error(cmd,
                         "--debug: expected none, fresnel, reflection, iterations, distance, path or vpl, got \"%s\"",
                         arg);
            return -1;
        }
        fd->debug = (bn_rt_debug)v;
        return 1;
    default: return 0;
    }
}

const char bn_cli_shading_help[] =
    "  --glossy G            the metals' probe term: auto (default: by roughness, spec\n"
    "                        #glossy-reflections), mirror, prefiltered, clusters, vpl\n"
    "  --cluster-face N      clusters: the level with N x N faces (2, 4, 8, 16; default: by roughness)\n"
    "  --cluster-mode M      clusters: auto (default), far, disc, unlocalized\n"
    "  --vpl MODE            VPL term of dynamic objects: off, unshadowed, full, ward (default),\n"
    "                        roulette (priority visibility in the probe's distance impostor)\n"
    "  --vpl-static MODE     VPL term of the static scene (default unshadowed)\n"
    "  --vpl-threshold TAU   priority threshold of ward and roulette (default 0.1)\n"
    "  --vpl-count N         the first N VPLs of the set (sorted by flux; default all)\n";

int bn_cli_parse_shading(const char *cmd, int c, const char *arg, bn_rt_frame_desc *fd)
{
    int v;
    static const char *const modes[4] = {"auto", "far", "disc", "unlocalized"};
    switch (c) {
    case BN_CLI_O_GLOSSY:
        if ((v = bn_rt_glossy_from_name(arg)) < 0) {
            bn_cli_error(cmd, "--glossy: expected auto, mirror, prefiltered, clusters or vpl, got \"%s\"", arg);
            return -1;
        }
        fd->glossy = (bn_rt_glossy)v;
        return 1;
    case BN_CLI_O_CLUSTER_FACE:
        if (!bn_cli_parse_int(cmd, "--cluster-face", arg, 2, 16, &v))
            return -1;
        if (v & (v - 1)) {
            bn_cli_error(cmd, "--cluster-face: expected 2, 4, 8 or 16, got \"%s\"", arg);
            return -1;
        }
        fd->cluster_face = v;
        return 1;
    case BN_CLI_O_CLUSTER_MODE:
        for (v = 0; v < 4; v++)
            if (strcmp(arg, modes[v]) == 0) {
                fd->cluster_mode = v;
                return 1;
            }
        bn_cli_error(cmd, "--cluster-mode: expected auto, far, disc or unlocalized, got \"%s\"", arg);
        return -1;
    case BN_CLI_O_VPL:
    case BN_CLI_O_VPL_STATIC:
        if ((v = bn_vpl_mode_from_name(arg)) < 0) {
            bn_cli_error(cmd, "--%s: expected off, unshadowed, full, ward or roulette, got \"%s\"",
                         c == BN_CLI_O_VPL ? "vpl" : "vpl-static", arg);
            return -1;
        }
        if (c == BN_CLI_O_VPL)
            fd->vpl = (bn_vpl_mode)v;
        else
            fd->vpl_static = (bn_vpl_mode)v;
        return 1;
    case BN_CLI_O_VPL_THRESHOLD:
        return bn_cli_parse_double(cmd, "--vpl-threshold", arg, 1e-6, 1e6, &fd->vpl_threshold) ? 1 : -1;
    case BN_CLI_O_VPL_COUNT: return bn_cli_parse_int(cmd, "--vpl-count", arg, 1, 1 << 24, &fd->vpl_count) ? 1 : -1;
    default: return 0;
    }
}

void bn_cli_print_draw_stats(const bn_rt_asset *a, const bn_rt_frame_stats *st)
{
    static const char *const kinds[3] = {"core", "metal", "fallback"};
    long long active = 0, tested = 0, cut = 0;
    int counted = 0;
    printf("%-4s %-24s %-18s %-8s %-12s %-8s %-22s %s\n", "draw", "node", "material", "kind", "path", "level",
           "vpl", "tests skipped");
    for (int k = 0; k < st->draws; k++) {
        const bn_rt_draw_stats *d = &st->draw[k];
        char node[64], mat[64], level[16], vpl[64], skip[48];
        if (d->vpl_cut > 0)
            cut += d->vpl_cut;
        const char *nn = bn_rt_asset_node_name(a, d->node), *mn = bn_rt_asset_material_name(a, d->material);
        snprintf(node, sizeof node, "%d %.20s", d->node, nn ? nn : "");
        snprintf(mat, sizeof mat, "%d %.14s", d->material, mn ? mn : "");
        snprintf(level, sizeof level, d->cluster_face > 0 ? "6x%d^2" : "-", d->cluster_face);
        if (d->vpl == BN_VPL_OFF)
            snprintf(vpl, sizeof vpl, "-");
        else
            snprintf(vpl, sizeof vpl, "%s%s%s", bn_vpl_mode_name(d->vpl), d->vpl_diffuse_only ? " diffuse" : "",
                     d->vpl_probe >= 0 ? " (probe)" : "");
        int tests = d->vpl == BN_VPL_FULL || d->vpl == BN_VPL_WARD || d->vpl == BN_VPL_ROULETTE;
        if (d->vpl != BN_VPL_OFF && !tests) {
            snprintf(skip, sizeof skip, "(no tests)");
        } else if (d->vpl_active > 0) {
            snprintf(skip, sizeof skip, "%.1f %% of %lld", 100.0 * (1.0 - (double)d->vpl_tested / (double)d->vpl_active),
                     d->vpl_active);
            active += d->vpl_active;
            tested += d->vpl_tested;
            counted++;
        } else {
            snprintf(skip, sizeof skip, "-");
        }
        printf("%-4d %-24s %-18s %-8s %-12s %-8s %-22s %s\n", k, node, mat,
               (int)d->kind >= 0 && d->kind < 3 ? kinds[d->kind] : "?",
               d->kind == BN_RT_DRAW_METAL ? bn_rt_path_name(d->path) : "-", level, vpl, skip);
    }
    if (counted > 0)
        printf("VPL visibility tests of the draws with priority visibility: %lld of %lld active VPL "
               "contributions tested over %d draws: %.1f %% skipped\n",
               tested, active, counted, 100.0 * (1.0 - (double)tested / (double)active));
    if (cut > 0)
        printf("warning: in %lld fragments the VPL sum ended early: %s, so those sums are short and the image is "
               "darker there than the scheme makes it; fewer VPLs (--vpl-count) or fewer tests (roulette) stay "
               "under it\n",
               cut, bn_bench_vpl_cut_why);
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcasecmp(s + n - m, suffix) == 0;
}

const char *bn_cli_render_operands(const char *cmd, int argc, char **argv, int first, const char *out, int out_required,
                                   const bn_bench_camera_opts *cam, int *exr)
{
    if (first + 1 != argc) {
        if (first >= argc)
            bn_cli_error(cmd, "no asset given (see burnish %s --help)", cmd);
        else
            bn_cli_error(cmd, "one asset at a time");
        return NULL;
    }
    if (out_required) {
        if (!out) {
            bn_cli_error(cmd, "-o OUT.png|OUT.exr is required");
            return NULL;
        }
        *exr = ends_with(out, ".exr");
        if (!*exr && !ends_with(out, ".png")) {
            bn_cli_error(cmd, "%s: the output must end in .png or .exr", out);
            return NULL;
        }
    }
    if (cam->look_at && cam->camera >= 0) {
        bn_cli_error(cmd, "--camera and --look-at exclude each other");
        return NULL;
    }
    return argv[first];
}

int bn_cli_load_asset(const char *cmd, bn_rt_context *ctx, const char *file, int allow_outside_uris,
                      bn_bench_warn_ctx *wc, bn_rt_asset **asset)
{
    return bn_bench_load_asset(bn_cli_io(), cmd, ctx, file, allow_outside_uris, wc, asset);
}

int bn_cli_load_view(const char *cmd, bn_rt_context *ctx, const char *file, int allow_outside_uris,
                     bn_bench_warn_ctx *wc, bn_rt_asset **asset, const bn_bench_camera_opts *cam_opts, double t,
                     double aspect, bn_rt_camera *cam)
{
    int rc = bn_cli_load_asset(cmd, ctx, file, allow_outside_uris, wc, asset);
    if (rc != BN_EXIT_OK)
        return rc;
    bn_error err = {0};
    bn_result r = bn_bench_camera(*asset, cam_opts, t, aspect, cam, &err);
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s: %s", file, err.msg);
        return r == BN_ERR_INVALID_ARG ? BN_EXIT_USAGE : BN_EXIT_INVALID;
    }
    return BN_EXIT_OK;
}
