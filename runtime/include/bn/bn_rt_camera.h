/* bn_rt_camera.h: cameras in world space: from an asset's glTF cameras,
 * look-at, framing bounds, orbit and fly moves, their matrices and rays.
 * Part of bn/bn_runtime.h.
 */
#ifndef BN_RT_CAMERA_H
#define BN_RT_CAMERA_H

#include "bn/bn_error.h"
#include "bn/bn_rt_asset.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A camera in world space. forward and up are unit and orthogonal.
 * yfov in radians; aspect 0: the frame's width / height; zfar 0: infinite. */
typedef struct bn_rt_camera {
    double position[3];
    double forward[3];
    double up[3];
    double yfov;
    double aspect;
    double znear, zfar;
    int orthographic;       /* 1: xmag/ymag half-extents instead of yfov */
    double xmag, ymag;
} bn_rt_camera;

/* glTF camera `index` (in the order of the document's cameras) as placed by
 * the first node that references it, at time t. BN_ERR_INVALID_ARG when the
 * asset has no such camera or no node places it. */
bn_result bn_rt_camera_from_asset(const bn_rt_asset *a, int index, double t, bn_rt_camera *cam, bn_error *err);
/* A camera at eye looking at target, up hint (NULL: +Y; a hint parallel to
 * the view picks +Z), yfov radians (0: 45 degrees), znear 0.05, zfar 0. */
void bn_rt_camera_look_at(bn_rt_camera *cam, const double eye[3], const double target[3], const double up[3],
                          double yfov);
/* Keep the camera's orientation and field of view and move it back along
 * its forward axis so that the sphere around [mn, mx] spans `fill` of the
 * smaller field of view, looking at the sphere's centre: fill in (0, 1]
 * shows all of it; up to 2 crops it (the sphere around a box is larger than
 * what is in the box). Out of range: 0.8. */
void bn_rt_camera_frame_bounds(bn_rt_camera *cam, const double mn[3], const double mx[3], double fill, double aspect);
/* Orbit about pivot: yaw about world +Y, pitch about the camera's right axis
 * (radians; pitch is kept within 89 degrees of the poles); zoom multiplies the
 * distance to the pivot (1: unchanged). */
void bn_rt_camera_orbit(bn_rt_camera *cam, const double pivot[3], double yaw, double pitch, double zoom);
/* Fly: move by (right, up, forward) in camera axes (world units), then turn
 * by yaw (about +Y) and pitch (about the right axis). */
void bn_rt_camera_fly(bn_rt_camera *cam, const double move[3], double yaw, double pitch);
/* The matrices of the camera for a frame of the given aspect (used when
 * cam->aspect is 0): world -> view, and view -> clip (GL conventions,
 * clip z in [-w, w]). Column-major. */
void bn_rt_camera_view_matrix(const bn_rt_camera *cam, double m[16]);
void bn_rt_camera_proj_matrix(const bn_rt_camera *cam, double aspect, double m[16]);
/* The world-space ray through pixel centre (px + 0.5, py + 0.5) of a w x h
 * frame, py counted from the bottom row (GL window coordinates). dir is unit. */
void bn_rt_camera_ray(const bn_rt_camera *cam, int w, int h, double px, double py, double origin[3], double dir[3]);

#ifdef __cplusplus
}
#endif
#endif
