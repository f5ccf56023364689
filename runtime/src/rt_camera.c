/* rt_camera.c: cameras in world space: glTF cameras placed by their nodes,
 * look-at, framing bounds, orbit and fly, the GL matrices, and the ray
 * through a pixel centre (the CPU side of what the rasterizer does, for the
 * twin render test).
 *
 * Conventions (glTF 2.0 3.10): a camera looks down its local -Z with +Y up;
 * the projection matrices are glTF's (Appendix: "Projection Matrices"),
 * which are GL's, clip z in [-w, w]; the infinite form when zfar is 0. */
#include <math.h>
#include <string.h>

#include "bn/bn_math.h"
#include "rt_asset.h"

static bn_vec3d v3(const double a[3]) { return bn_v3d(a[0], a[1], a[2]); }
static void put3(double o[3], bn_vec3d v)
{
    o[0] = v.x;
    o[1] = v.y;
    o[2] = v.z;
}

/* forward unit, up made orthogonal to it (a hint parallel to forward picks
 * +Z, then +X). */
static void orthonormalize(bn_rt_camera *c)
{
    bn_vec3d f = bn_norm3d(v3(c->forward));
    if (bn_dot3d(f, f) == 0.0)
        f = bn_v3d(0.0, 0.0, -1.0);
    bn_vec3d u = v3(c->up);
    bn_vec3d r = bn_cross3d(f, u);
    if (bn_len3d(r) < 1e-9 * (bn_len3d(u) + 1e-300)) {
        r = bn_cross3d(f, bn_v3d(0.0, 0.0, 1.0));
        if (bn_len3d(r) < 1e-9)
            r = bn_cross3d(f, bn_v3d(1.0, 0.0, 0.0));
    }
    r = bn_norm3d(r);
    u = bn_cross3d(r, f);
    put3(c->forward, f);
    put3(c->up, bn_norm3d(u));
}

static void camera_defaults(bn_rt_camera *c)
{
    memset(c, 0, sizeof *c);
    c->forward[2] = -1.0;
    c->up[1] = 1.0;
    c->yfov = BN_PI / 4.0;
    c->znear = 0.05;
}

bn_result bn_rt_camera_from_asset(const bn_rt_asset *a, int index, double t, bn_rt_camera *cam, bn_error *err)
{
    if (!a || !cam || index < 0 || index >= a->camera_count)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "camera %d: the asset has %d camera%s", index,
                            a ? a->camera_count : 0, a && a->camera_count == 1 ? "" : "s");
    int node = -1;
    for (int k = 0; k < a->order_count && node < 0; k++)
        if (a->nodes[a->order[k]].camera == index)
            node = a->order[k];
    for (int i = 0; i < a->node_count && node < 0; i++)
        if (a->nodes[i].camera == index)
            node = i;
    if (node < 0)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "camera %d: no node places it", index);
    double m[16];
    bn_result r = bn_rt_asset_node_world(a, node, t, m, err);
    if (r != BN_OK)
        return r;
    const rt_camdef *d = &a->cameras[index];
    camera_defaults(cam);
    cam->position[0] = m[12];
    cam->position[1] = m[13];
    cam->position[2] = m[14];
    /* -Z and +Y of the node's frame (its scale drops out on normalizing) */
    cam->forward[0] = -m[8];
    cam->forward[1] = -m[9];
    cam->forward[2] = -m[10];
    cam->up[0] = m[4];
    cam->up[1] = m[5];
    cam->up[2] = m[6];
    orthonormalize(cam);
    cam->orthographic = !d->perspective;
    cam->yfov = d->yfov;
    /* glTF: aspectRatio is the author's; the viewport's is used (aspect 0)
     * so that the picture is never stretched. */
    cam->aspect = 0.0;
    cam->znear = d->znear;
    cam->zfar = d->zfar;
    cam->xmag = d->xmag;
    cam->ymag = d->ymag;
    if (cam->orthographic && !(cam->zfar > cam->znear))
        cam->zfar = cam->znear + 1000.0;
    return BN_OK;
}

void bn_rt_camera_look_at(bn_rt_camera *cam, const double eye[3], const double target[3], const double up[3],
                          double yfov)
{
    camera_defaults(cam);
    memcpy(cam->position, eye, sizeof cam->position);
    put3(cam->forward, bn_sub3d(v3(target), v3(eye)));
    if (up)
        memcpy(cam->up, up, sizeof cam->up);
    if (yfov > 0.0 && yfov < BN_PI)
        cam->yfov = yfov;
    orthonormalize(cam);
}

void bn_rt_camera_frame_bounds(bn_rt_camera *cam, const double mn[3], const double mx[3], double fill, double aspect)
{
    bn_vec3d c = bn_scale3d(bn_add3d(v3(mn), v3(mx)), 0.5);
    double radius = 0.5 * bn_len3d(bn_sub3d(v3(mx), v3(mn)));
    if (!(radius > 0.0))
        radius = 1.0;
    if (!(fill > 0.0 && fill <= 2.0))
        fill = 0.8;
    double asp = cam->aspect > 0.0 ? cam->aspect : (aspect > 0.0 ? aspect : 1.0);
    double hy = 0.5 * cam->yfov, hx = atan(tan(hy) * asp), h = hx < hy ? hx : hy;
    double ang = fill * h < 0.5 * BN_PI - 1e-3 ? fill * h : 0.5 * BN_PI - 1e-3;
    double dist = radius / sin(ang);
    bn_vec3d f = v3(cam->forward);
    put3(cam->position, bn_madd3d(c, f, -dist));
    if (cam->orthographic) {
        cam->ymag = radius / fill;
        cam->xmag = cam->ymag * asp;
    }
    if (cam->znear > 0.5 * (dist - radius) && dist > radius)
        cam->znear = 0.5 * (dist - radius);
}

void bn_rt_camera_orbit(bn_rt_camera *cam, const double pivot[3], double yaw, double pitch, double zoom)
{
    bn_vec3d p = v3(pivot), off = bn_sub3d(v3(cam->position), p);
    double r = bn_len3d(off);
    if (!(r > 0.0)) {
        off = bn_scale3d(v3(cam->forward), -1.0);
        r = 1.0;
    }
    double az = atan2(off.x, off.z), el = asin(bn_clampd(off.y / r, -1.0, 1.0));
    double lim = 89.0 * BN_PI / 180.0;
    az += yaw;
    el = bn_clampd(el + pitch, -lim, lim);
    if (zoom > 0.0)
        r *= zoom;
    off = bn_v3d(r * cos(el) * sin(az), r * sin(el), r * cos(el) * cos(az));
    put3(cam->position, bn_add3d(p, off));
    put3(cam->forward, bn_scale3d(off, -1.0 / r));
    cam->up[0] = 0.0;
    cam->up[1] = 1.0;
    cam->up[2] = 0.0;
    orthonormalize(cam);
}

void bn_rt_camera_fly(bn_rt_camera *cam, const double move[3], double yaw, double pitch)
{
    bn_vec3d f = v3(cam->forward), u = v3(cam->up), r = bn_norm3d(bn_cross3d(f, u));
    bn_vec3d p = v3(cam->position);
    p = bn_madd3d(p, r, move[0]);
    p = bn_madd3d(p, u, move[1]);
    p = bn_madd3d(p, f, move[2]);
    put3(cam->position, p);
    double az = atan2(f.x, f.z), el = asin(bn_clampd(f.y, -1.0, 1.0));
    double lim = 89.0 * BN_PI / 180.0;
    az += yaw;
    el = bn_clampd(el + pitch, -lim, lim);
    put3(cam->forward, bn_v3d(cos(el) * sin(az), sin(el), cos(el) * cos(az)));
    cam->up[0] = 0.0;
    cam->up[1] = 1.0;
    cam->up[2] = 0.0;
    orthonormalize(cam);
}

void bn_rt_camera_view_matrix(const bn_rt_camera *cam, double m[16])
{
    bn_vec3d f = bn_norm3d(v3(cam->forward)), u = bn_norm3d(v3(cam->up));
    bn_vec3d r = bn_norm3d(bn_cross3d(f, u));
    u = bn_cross3d(r, f);
    bn_vec3d p = v3(cam->position);
    /* rows: right, up, -forward; column-major storage */
    m[0] = r.x; m[4] = r.y; m[8] = r.z;   m[12] = -bn_dot3d(r, p);
    m[1] = u.x; m[5] = u.y; m[9] = u.z;   m[13] = -bn_dot3d(u, p);
    m[2] = -f.x; m[6] = -f.y; m[10] = -f.z; m[14] = bn_dot3d(f, p);
    m[3] = 0.0; m[7] = 0.0; m[11] = 0.0;  m[15] = 1.0;
}

void bn_rt_camera_proj_matrix(const bn_rt_camera *cam, double aspect, double m[16])
{
    double a = cam->aspect > 0.0 ? cam->aspect : (aspect > 0.0 ? aspect : 1.0);
    double n = cam->znear > 0.0 ? cam->znear : 0.05, far_z = cam->zfar;
    memset(m, 0, 16 * sizeof *m);
    if (cam->orthographic) {
        double ym = cam->ymag > 0.0 ? cam->ymag : 1.0, xm = cam->xmag > 0.0 ? cam->xmag : ym * a;
        if (!(far_z > n))
            far_z = n + 1000.0;
        m[0] = 1.0 / xm;
        m[5] = 1.0 / ym;
        m[10] = 2.0 / (n - far_z);
        m[14] = (far_z + n) / (n - far_z);
        m[15] = 1.0;
        return;
    }
    double f = 1.0 / tan(0.5 * cam->yfov);
    m[0] = f / a;
    m[5] = f;
    m[11] = -1.0;
    if (far_z > n) {
        m[10] = (far_z + n) / (n - far_z);
        m[14] = 2.0 * far_z * n / (n - far_z);
    } else { /* infinite */
        m[10] = -1.0;
        m[14] = -2.0 * n;
    }
}

void bn_rt_camera_ray(const bn_rt_camera *cam, int w, int h, double px, double py, double origin[3], double dir[3])
{
    double a = cam->aspect > 0.0 ? cam->aspect : (h > 0 ? (double)w / (double)h : 1.0);
    double nx = 2.0 * (px + 0.5) / (double)(w > 0 ? w : 1) - 1.0, ny = 2.0 * (py + 0.5) / (double)(h > 0 ? h : 1) - 1.0;
    bn_vec3d f = bn_norm3d(v3(cam->forward)), u = bn_norm3d(v3(cam->up));
    bn_vec3d r = bn_norm3d(bn_cross3d(f, u));
    u = bn_cross3d(r, f);
    if (cam->orthographic) {
        double ym = cam->ymag > 0.0 ? cam->ymag : 1.0, xm = cam->xmag > 0.0 ? cam->xmag : ym * a;
        bn_vec3d o = bn_madd3d(bn_madd3d(v3(cam->position), r, nx * xm), u, ny * ym);
        put3(origin, o);
        put3(dir, f);
        return;
    }
    double ty = tan(0.5 * cam->yfov), tx = ty * a;
    put3(origin, v3(cam->position));
    put3(dir, bn_norm3d(bn_madd3d(bn_madd3d(f, r, nx * tx), u, ny * ty)));
}
