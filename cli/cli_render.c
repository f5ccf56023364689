/* cli_render.c: options and printing shared by the rendering commands. */
#include "cli_render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
