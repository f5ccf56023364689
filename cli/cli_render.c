/* cli_render.c: options and printing shared by the rendering commands. */
#include "cli_render.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "bn/bn_math.h"
#include "cli.h"

int bn_cli_parse_size(const char *cmd, const char *s, int *w, int *h)
{
    int a = 0, b = 0, n = 0;
    if (sscanf(s, "%dx%d%n", &a, &b, &n) != 2 || s[n] != '\0' || a < 1 || b < 1 || a > 16384 || b > 16384) {
        bn_cli_error(cmd, "--size: expected WxH with 1 <= W, H <= 16384, got \"%s\"", s);
        return 0;
    }
    *w = a;
    *h = b;
    return 1;
}

int bn_cli_parse_look_at(const char *cmd, const char *s, bn_cli_camera_opts *o)
{
    double v[9];
    int n = 0, used = 0;
    const char *p = s;
    while (n < 9) {
        if (sscanf(p, "%lf%n", &v[n], &used) != 1 || !isfinite(v[n]))
            break;
        n++;
        p += used;
        if (*p != ',')
            break;
        p++;
    }
    if ((n != 6 && n != 9) || *p != '\0') {
        bn_cli_error(cmd, "--look-at: expected ex,ey,ez,tx,ty,tz[,ux,uy,uz], got \"%s\"", s);
        return 0;
    }
    memcpy(o->eye, v, sizeof o->eye);
    memcpy(o->target, v + 3, sizeof o->target);
    o->have_up = n == 9;
    if (o->have_up)
        memcpy(o->up, v + 6, sizeof o->up);
    if (v[0] == v[3] && v[1] == v[4] && v[2] == v[5]) {
        bn_cli_error(cmd, "--look-at: the eye and the target are the same point");
        return 0;
    }
    o->look_at = 1;
    return 1;
}

bn_result bn_cli_camera(const bn_rt_asset *a, const bn_cli_camera_opts *o, double t, double aspect, bn_rt_camera *cam,
                        bn_error *err)
{
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    double yfov = o->yfov_deg > 0.0 ? o->yfov_deg * BN_PI / 180.0 : 0.0;
    if (o->look_at) {
        bn_rt_camera_look_at(cam, o->eye, o->target, o->have_up ? o->up : NULL, yfov);
    } else if (o->camera >= 0 || info.cameras > 0) {
        bn_result r = bn_rt_camera_from_asset(a, o->camera >= 0 ? o->camera : 0, t, cam, err);
        if (r != BN_OK)
            return r;
        if (yfov > 0.0)
            cam->yfov = yfov;
    } else {
        /* no camera: the scene from its front (-Z view), a little above */
        double c[3], eye[3];
        for (int k = 0; k < 3; k++)
            c[k] = 0.5 * (info.bounds_min[k] + info.bounds_max[k]);
        eye[0] = c[0];
        eye[1] = c[1] + 0.3;
        eye[2] = c[2] + 1.0;
        bn_rt_camera_look_at(cam, eye, c, NULL, yfov);
        bn_rt_camera_frame_bounds(cam, info.bounds_min, info.bounds_max, 0.9, aspect);
    }
    if (o->frame_metal) {
        int node = bn_rt_asset_first_metal_node(a);
        double mn[3], mx[3];
        if (node < 0 || !bn_rt_asset_node_bounds(a, node, t, mn, mx))
            return bn_error_set(err, BN_ERR_INVALID, "--frame-metal: the asset has no dynamic metal with a probe");
        bn_rt_camera_frame_bounds(cam, mn, mx, 0.8, aspect);
    }
    return BN_OK;
}

void bn_cli_print_warning(void *user, bn_rt_warning code, const char *message)
{
    bn_cli_warn_ctx *w = user;
    w->count++;
    if (!w->quiet)
        fprintf(stderr, "%s %s: warning (%s): %s\n", bn_cli_prog, w->cmd, bn_rt_warning_name(code), message);
}

int bn_cli_asset_exit_code(bn_result r)
{
    switch (r) {
    case BN_ERR_IO:
    case BN_ERR_PARSE: return BN_EXIT_INPUT;
    case BN_ERR_INVALID:
    case BN_ERR_OVERFLOW: return BN_EXIT_INVALID;
    case BN_ERR_INVALID_ARG: return BN_EXIT_USAGE;
    default: return BN_EXIT_INTERNAL;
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
        if ((v = bn_rt_vpl_from_name(arg)) < 0) {
            bn_cli_error(cmd, "--%s: expected off, unshadowed, full, ward or roulette, got \"%s\"",
                         c == BN_CLI_O_VPL ? "vpl" : "vpl-static", arg);
            return -1;
        }
        if (c == BN_CLI_O_VPL)
            fd->vpl = (bn_rt_vpl)v;
        else
            fd->vpl_static = (bn_rt_vpl)v;
        return 1;
    case BN_CLI_O_VPL_THRESHOLD:
        return bn_cli_parse_double(cmd, "--vpl-threshold", arg, 1e-6, 1e6, &fd->vpl_threshold) ? 1 : -1;
    case BN_CLI_O_VPL_COUNT: return bn_cli_parse_int(cmd, "--vpl-count", arg, 1, 1 << 24, &fd->vpl_count) ? 1 : -1;
    default: return 0;
    }
}

const char bn_cli_vpl_cut_why[] = "llvmpipe stops every loop of a shader invocation once their iterations together "
                                  "reach 65535 (a guard of its own; a GPU has none)";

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
        if (d->vpl == BN_RT_VPL_OFF)
            snprintf(vpl, sizeof vpl, "-");
        else
            snprintf(vpl, sizeof vpl, "%s%s%s", bn_rt_vpl_name(d->vpl), d->vpl_diffuse_only ? " diffuse" : "",
                     d->vpl_probe >= 0 ? " (probe)" : "");
        int tests = d->vpl == BN_RT_VPL_FULL || d->vpl == BN_RT_VPL_WARD || d->vpl == BN_RT_VPL_ROULETTE;
        if (d->vpl != BN_RT_VPL_OFF && !tests) {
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
               cut, bn_cli_vpl_cut_why);
}

void bn_cli_ref_cam_ray(void *user, int w, int h, double px, double py, double o[3], double d[3])
{
    const bn_cli_ref_view *c = user;
    bn_rt_camera_ray(c->cam, w, h, px, py, o, d);
}

int bn_cli_ref_node_world(void *user, int node, double m[16])
{
    const bn_cli_ref_view *c = user;
    return bn_rt_asset_node_world(c->asset, node, c->t, m, NULL) == BN_OK;
}

int bn_cli_ref_metal_mask(const bn_ref_image *r, unsigned char *mask)
{
    int w = r->width, h = r->height, n = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int ok = x > 0 && y > 0 && x < w - 1 && y < h - 1 && r->metal[y * w + x] && r->metal[y * w + x - 1] &&
                     r->metal[y * w + x + 1] && r->metal[(y - 1) * w + x] && r->metal[(y + 1) * w + x];
            mask[y * w + x] = (unsigned char)ok;
            n += ok;
        }
    return n;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcasecmp(s + n - m, suffix) == 0;
}

const char *bn_cli_render_operands(const char *cmd, int argc, char **argv, int optind, const char *out, int out_required,
                                   const bn_cli_camera_opts *cam, int *exr)
{
    if (optind + 1 != argc) {
        if (optind >= argc)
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
    return argv[optind];
}

int bn_cli_load_asset(const char *cmd, bn_rt_context *ctx, const char *file, int allow_outside_uris,
                      bn_cli_warn_ctx *wc, bn_rt_asset **asset)
{
    bn_rt_asset_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.path = file;
    ad.allow_outside_uris = allow_outside_uris;
    ad.warn = bn_cli_print_warning;
    ad.warn_user = wc;
    bn_error err = {0};
    bn_result r = bn_rt_asset_load(ctx, &ad, asset, &err);
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s", err.msg);
        return bn_cli_asset_exit_code(r);
    }
    return BN_EXIT_OK;
}
