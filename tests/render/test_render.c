/* test_render_gpu.c: the runtime's assets and frames.
 *
 *  - Animation sampling (no GL): rt_anim_sample on hand-built channels
 *    (LINEAR, STEP, CUBICSPLINE, slerp along the shorter arc, clamping), and
 *    a glTF written here with a two-node hierarchy and three animated
 *    channels, loaded CPU-only: bn_rt_asset_node_world at several times
 *    against transforms computed by hand.
 *  - Cameras (no GL): look-at, the view and projection matrices against the
 *    ray through a pixel centre.
 *  - Every shared scene (../shared/data/scenes: WaterBottle glTF and Draco,
 *    Box in four forms, MetalRoughSpheresNoTextures, CornellBox, Zdm2 glb)
 *    and the spec's examples: load, render 64 x 64 with each reflection
 *    method, no GL error (KHR_debug and glGetError), no non-finite pixel;
 *    an asset without BURNISH_metals warns (no-extension).
 *  - Fallbacks on copies in a temp dir: a probe EXR missing, corrupt
 *    (overwritten bytes, truncated), or breaking the probe rules (a distance
 *    beyond far): a probe warning, the probe's objects drawn with core PBR,
 *    the other probe still used; a missing specular chain drops only the
 *    chain; a root version 2.0 ignores the extension.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bn/bn_exr.h"
#include "bn/bn_math.h"
#include "gpu_test.h"
#include "rt_asset.h"

#define EXAMPLES BN_TEST_SOURCE_DIR "/../spec/BURNISH_metals/examples"

static char tmp_dir[1024];

/* ---- warnings ---- */

typedef struct warns {
    int count[BN_RT_WARN_COUNT];
    char last[BN_RT_WARN_COUNT][600];
} warns;

static void on_warn(void *user, bn_rt_warning code, const char *msg)
{
    warns *w = user;
    if ((int)code >= 0 && code < BN_RT_WARN_COUNT) {
        w->count[code]++;
        snprintf(w->last[code], sizeof w->last[code], "%s", msg);
    }
}

static bn_rt_asset *load(bn_rt_context *ctx, const char *path, warns *w)
{
    memset(w, 0, sizeof *w);
    bn_rt_asset_desc d;
    memset(&d, 0, sizeof d);
    d.path = path;
    d.warn = on_warn;
    d.warn_user = w;
    d.fallback = 1; /* these tests exercise the spec's Fallback rules */
    bn_rt_asset *a = NULL;
    bn_error e = {0};
    bn_result r = bn_rt_asset_load(ctx, &d, &a, &e);
    CHECK_MSG(r == BN_OK, "%s: %s", path, e.msg);
    return a;
}

/* ---- animation sampling ---- */

static int near3(const double *a, double x, double y, double z, double tol)
{
    return fabs(a[0] - x) <= tol && fabs(a[1] - y) <= tol && fabs(a[2] - z) <= tol;
}

static void check_anim_sampler(void)
{
    double v[4];
    /* LINEAR translation, clamped at both ends */
    float t3[3] = {0.0f, 1.0f, 2.0f}, tr[9] = {0, 0, 0, 1, 2, 3, 1, 0, -1};
    rt_anim_channel c = {0, RT_PATH_TRANSLATION, RT_INTERP_LINEAR, 3, 3, t3, tr};
    rt_anim_sample(&c, -1.0, v);
    CHECK(near3(v, 0, 0, 0, 1e-12));
    rt_anim_sample(&c, 0.5, v);
    CHECK(near3(v, 0.5, 1.0, 1.5, 1e-7));
    rt_anim_sample(&c, 1.5, v);
    CHECK(near3(v, 1.0, 1.0, 1.0, 1e-7));
    rt_anim_sample(&c, 2.0, v);
    CHECK(near3(v, 1.0, 0.0, -1.0, 1e-12));
    rt_anim_sample(&c, 7.0, v);
    CHECK(near3(v, 1.0, 0.0, -1.0, 1e-12));
    /* STEP scale: the last key at or before t */
    float t2[2] = {0.0f, 1.0f}, sc[6] = {1, 1, 1, 2, 2, 2};
    rt_anim_channel s = {0, RT_PATH_SCALE, RT_INTERP_STEP, 3, 2, t2, sc};
    rt_anim_sample(&s, 0.999, v);
    CHECK(near3(v, 1, 1, 1, 0));
    rt_anim_sample(&s, 1.0, v);
    CHECK(near3(v, 2, 2, 2, 0));
    /* LINEAR rotation: slerp from identity to 90 degrees about +Y, halfway =
     * 45 degrees; the key stored as -q (the same rotation) gives the same */
    float h = (float)sqrt(0.5);
    float q[8] = {0, 0, 0, 1, 0, h, 0, h}, qn[8] = {0, 0, 0, 1, 0, -h, 0, -h};
    rt_anim_channel r = {0, RT_PATH_ROTATION, RT_INTERP_LINEAR, 4, 2, t2, q};
    double s45 = sin(BN_PI / 8.0), c45 = cos(BN_PI / 8.0);
    rt_anim_sample(&r, 0.5, v);
    CHECK_MSG(fabs(v[0]) < 1e-7 && fabs(v[1] - s45) < 1e-6 && fabs(v[2]) < 1e-7 && fabs(v[3] - c45) < 1e-6,
              "slerp (%g %g %g %g)", v[0], v[1], v[2], v[3]);
    r.values = qn;
    rt_anim_sample(&r, 0.5, v);
    CHECK_MSG(fabs(v[1] - s45) < 1e-6 && fabs(v[3] - c45) < 1e-6, "shorter arc (%g %g %g %g)", v[0], v[1], v[2], v[3]);
    /* slerp at a quarter: 22.5 degrees */
    r.values = q;
    rt_anim_sample(&r, 0.25, v);
    CHECK(fabs(v[1] - sin(BN_PI / 16.0)) < 1e-6 && fabs(v[3] - cos(BN_PI / 16.0)) < 1e-6);
    /* CUBICSPLINE: keys (in-tangent, value, out-tangent); t 0 and 2:
     *   v0 = 0, b0 = (1, 0, 4), a1 = (0, 0, -2), v1 = (1, 0, 1); at t = 1
     *   (u = 1/2, td = 2): h00 = 1/2, h10 = 1/8, h01 = 1/2, h11 = -1/8:
     *   x = 1/8 * 2 * 1 + 1/2 * 1 = 0.75
     *   z = 1/8 * 2 * 4 + 1/2 * 1 + (-1/8) * 2 * (-2) = 1 + 0.5 + 0.5 = 2 */
    float tc[2] = {0.0f, 2.0f};
    float cs[18] = {9, 9, 9, 0, 0, 0, 1, 0, 4, /* key 0: a0 (unused), v0, b0 */
                    0, 0, -2, 1, 0, 1, 9, 9, 9}; /* key 1: a1, v1, b1 (unused) */
    rt_anim_channel cu = {0, RT_PATH_TRANSLATION, RT_INTERP_CUBICSPLINE, 3, 2, tc, cs};
    rt_anim_sample(&cu, 1.0, v);
    CHECK_MSG(near3(v, 0.75, 0.0, 2.0, 1e-6), "cubic (%g %g %g)", v[0], v[1], v[2]);
    rt_anim_sample(&cu, 0.0, v);
    CHECK(near3(v, 0, 0, 0, 0));
    rt_anim_sample(&cu, 2.0, v);
    CHECK(near3(v, 1, 0, 1, 0));
}

/* A glTF with an animated hierarchy, its buffer a data: URI:
 *   node 0 "parent": translation LINEAR (0,0,0) at t=0 -> (2,0,0) at t=2,
 *                    rotation STEP: identity until t=1, then 90 deg about +Z
 *   node 1 "child":  static translation (0,1,0), scale CUBICSPLINE 1 -> 3
 *                    over [0, 2] with zero tangents (smoothstep)
 * Hand-computed world position of the child's origin and of its point
 * (1, 0, 0) (scaled): see check_anim_gltf. */
static const char b64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
static void base64(const unsigned char *in, size_t n, char *out)
{
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)in[i] << 16 | (i + 1 < n ? (unsigned)in[i + 1] << 8 : 0) | (i + 2 < n ? in[i + 2] : 0);
        out[o++] = b64[(v >> 18) & 63];
        out[o++] = b64[(v >> 12) & 63];
        out[o++] = i + 1 < n ? b64[(v >> 6) & 63] : '=';
        out[o++] = i + 2 < n ? b64[v & 63] : '=';
    }
    out[o] = '\0';
}

static void check_anim_gltf(void)
{
    float h = (float)sqrt(0.5);
    float data[] = {
        0.0f, 2.0f,                          /* 0: times LINEAR (2) */
        0, 0, 0, 2, 0, 0,                    /* 8: translations (2 x 3) */
        0.0f, 1.0f,                          /* 32: times STEP (2) */
        0, 0, 0, 1, 0, 0, h, h,              /* 40: rotations (2 x 4) */
        0, 0, 0, 1, 1, 1, 0, 0, 0,           /* 72: cubic key 0: a, v, b (scale) */
        0, 0, 0, 3, 3, 3, 0, 0, 0,           /* 108: cubic key 1 */
        0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, /* 144: a triangle for node 1's mesh */
    };
    size_t bytes = sizeof data;
    char *enc = malloc(bytes * 2 + 8);
    base64((const unsigned char *)data, bytes, enc);
    char path[1200];
    snprintf(path, sizeof path, "%s/anim.gltf", tmp_dir);
    FILE *f = fopen(path, "w");
    CHECK_MSG(f != NULL, "cannot write %s", path);
    if (!f) {
        free(enc);
        return;
    }
    fprintf(f,
            "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
            "\"nodes\":[{\"name\":\"parent\",\"children\":[1]},{\"name\":\"child\",\"translation\":[0,1,0],\"mesh\":0}],"
            "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":6}}]}],"
            "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
            "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":%zu}],"
            "\"accessors\":["
            "{\"bufferView\":0,\"byteOffset\":0,\"componentType\":5126,\"count\":2,\"type\":\"SCALAR\",\"min\":[0],\"max\":[2]},"
            "{\"bufferView\":0,\"byteOffset\":8,\"componentType\":5126,\"count\":2,\"type\":\"VEC3\"},"
            "{\"bufferView\":0,\"byteOffset\":32,\"componentType\":5126,\"count\":2,\"type\":\"SCALAR\",\"min\":[0],\"max\":[1]},"
            "{\"bufferView\":0,\"byteOffset\":40,\"componentType\":5126,\"count\":2,\"type\":\"VEC4\"},"
            "{\"bufferView\":0,\"byteOffset\":0,\"componentType\":5126,\"count\":2,\"type\":\"SCALAR\",\"min\":[0],\"max\":[2]},"
            "{\"bufferView\":0,\"byteOffset\":72,\"componentType\":5126,\"count\":6,\"type\":\"VEC3\"},"
            "{\"bufferView\":0,\"byteOffset\":144,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
            "\"animations\":[{\"channels\":["
            "{\"sampler\":0,\"target\":{\"node\":0,\"path\":\"translation\"}},"
            "{\"sampler\":1,\"target\":{\"node\":0,\"path\":\"rotation\"}},"
            "{\"sampler\":2,\"target\":{\"node\":1,\"path\":\"scale\"}}],"
            "\"samplers\":[{\"input\":0,\"output\":1},{\"input\":2,\"output\":3,\"interpolation\":\"STEP\"},"
            "{\"input\":4,\"output\":5,\"interpolation\":\"CUBICSPLINE\"}]}]}\n",
            bytes, enc, bytes);
    fclose(f);
    free(enc);
    warns w;
    bn_rt_asset *a = load(NULL, path, &w);
    if (!a)
        return;
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    CHECK(info.animations == 1 && fabs(info.duration - 2.0) < 1e-12 && info.nodes == 2);
    CHECK(w.count[BN_RT_WARN_NO_EXTENSION] == 1);
    int child = bn_rt_asset_find_node(a, "child");
    CHECK(child == 1);
    /* t, expected child origin, expected image of the child's local (1,0,0) */
    static const struct { double t, o[3], p[3]; } ex[] = {
        /* t = 0: parent at 0, no rotation; child scale 1 */
        {0.0, {0, 1, 0}, {1, 1, 0}},
        /* t = 0.5: parent at (0.5,0,0), no rotation (STEP); scale smoothstep(1/4) = 1 + 2 * (3/16 - 2/64) */
        {0.5, {0.5, 1, 0}, {0.5 + 1.3125, 1, 0}},
        /* t = 1: parent at (1,0,0), rotated 90 deg about Z (x -> y, y -> -x); scale 2 */
        {1.0, {1 - 1, 0, 0}, {1 - 1, 2, 0}},
        /* t = 1.5: parent at (1.5,0,0), rotated; scale 1 + 2 * (3 * 0.5625 - 2 * 0.421875) = 2.6875 */
        {1.5, {1.5 - 1, 0, 0}, {1.5 - 1, 2.6875, 0}},
        /* t = 5: clamped to t = 2: parent at (2,0,0), rotated; scale 3 */
        {5.0, {2 - 1, 0, 0}, {2 - 1, 3, 0}},
    };
    for (size_t i = 0; i < sizeof ex / sizeof ex[0]; i++) {
        double m[16];
        bn_error e = {0};
        CHECK(bn_rt_asset_node_world(a, child, ex[i].t, m, &e) == BN_OK);
        double o[3] = {m[12], m[13], m[14]}, p[3] = {m[0] + m[12], m[1] + m[13], m[2] + m[14]};
        CHECK_MSG(near3(o, ex[i].o[0], ex[i].o[1], ex[i].o[2], 1e-6), "t %g: child origin (%g %g %g)", ex[i].t, o[0],
                  o[1], o[2]);
        CHECK_MSG(near3(p, ex[i].p[0], ex[i].p[1], ex[i].p[2], 1e-6), "t %g: child x axis end (%g %g %g)", ex[i].t,
                  p[0], p[1], p[2]);
    }
    /* bounds follow the animation: the triangle's (1, 1, 0) corner at t = 0 */
    double mn[3], mx[3];
    CHECK(bn_rt_asset_node_bounds(a, 0, 0.0, mn, mx) && near3(mx, 1, 2, 0, 1e-6));
    /* a CPU-only asset cannot be drawn */
    bn_rt_asset_free(a);
}

/* ---- cameras ---- */

static void check_cameras(void)
{
    bn_rt_camera c;
    double eye[3] = {1, 2, 3}, target[3] = {1, 2, -7};
    bn_rt_camera_look_at(&c, eye, target, NULL, 0.0);
    CHECK(fabs(c.forward[2] + 1.0) < 1e-12 && fabs(c.up[1] - 1.0) < 1e-12 && fabs(c.yfov - BN_PI / 4) < 1e-12);
    double v[16], p[16];
    bn_rt_camera_view_matrix(&c, v);
    /* the eye goes to the origin, the target down -Z */
    double tz = v[2] * target[0] + v[6] * target[1] + v[10] * target[2] + v[14];
    double ex = v[0] * eye[0] + v[4] * eye[1] + v[8] * eye[2] + v[12];
    CHECK(fabs(tz + 10.0) < 1e-9 && fabs(ex) < 1e-12);
    /* the ray through a pixel centre projects back into that pixel */
    int W = 40, H = 30;
    bn_rt_camera_proj_matrix(&c, (double)W / H, p);
    for (int px = 0; px < W; px += 7)
        for (int py = 0; py < H; py += 5) {
            double o[3], d[3];
            bn_rt_camera_ray(&c, W, H, px, py, o, d);
            double q[3] = {o[0] + 5 * d[0], o[1] + 5 * d[1], o[2] + 5 * d[2]}, vq[4], cq[4];
            for (int r = 0; r < 4; r++)
                vq[r] = v[r] * q[0] + v[4 + r] * q[1] + v[8 + r] * q[2] + v[12 + r];
            for (int r = 0; r < 4; r++)
                cq[r] = p[r] * vq[0] + p[4 + r] * vq[1] + p[8 + r] * vq[2] + p[12 + r] * vq[3];
            double sx = (cq[0] / cq[3] * 0.5 + 0.5) * W, sy = (cq[1] / cq[3] * 0.5 + 0.5) * H;
            CHECK_MSG(fabs(sx - (px + 0.5)) < 1e-6 && fabs(sy - (py + 0.5)) < 1e-6, "pixel (%d, %d) -> (%g, %g)", px,
                      py, sx, sy);
        }
    /* orbit keeps the distance to the pivot, zoom scales it */
    double pivot[3] = {1, 2, -2};
    bn_rt_camera_orbit(&c, pivot, 0.7, 0.3, 1.0);
    double dd = sqrt(pow(c.position[0] - 1, 2) + pow(c.position[1] - 2, 2) + pow(c.position[2] + 2, 2));
    CHECK(fabs(dd - 5.0) < 1e-9);
    bn_rt_camera_orbit(&c, pivot, 0.0, 0.0, 0.5);
    dd = sqrt(pow(c.position[0] - 1, 2) + pow(c.position[1] - 2, 2) + pow(c.position[2] + 2, 2));
    CHECK(fabs(dd - 2.5) < 1e-9);
    double mv[3] = {0, 0, 1};
    double before[3] = {c.position[0], c.position[1], c.position[2]}, f[3] = {c.forward[0], c.forward[1], c.forward[2]};
    bn_rt_camera_fly(&c, mv, 0.0, 0.0);
    CHECK(fabs(c.position[0] - before[0] - f[0]) < 1e-9 && fabs(c.position[2] - before[2] - f[2]) < 1e-9);
}

/* ---- scenes ---- */

typedef struct frame_check {
    int frames, nonfinite, gl_errors;
    double max_value;
} frame_check;

static void render_check(bn_rt_context *ctx, bn_rt_frames *fr, bn_rt_asset *a, const char *name, bn_rt_method m,
                         bn_rt_debug dbg, frame_check *fc)
{
    bn_rt_camera cam;
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    bn_error e = {0};
    if (info.cameras == 0 || bn_rt_camera_from_asset(a, 0, 0.0, &cam, &e) != BN_OK) {
        double c[3], eye[3];
        for (int k = 0; k < 3; k++)
            c[k] = 0.5 * (info.bounds_min[k] + info.bounds_max[k]);
        memcpy(eye, c, sizeof eye);
        eye[1] += 0.3;
        eye[2] += 1.0;
        bn_rt_camera_look_at(&cam, eye, c, NULL, 0.0);
        bn_rt_camera_frame_bounds(&cam, info.bounds_min, info.bounds_max, 0.9, 1.0);
    }
    bn_rt_frame_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.camera = &cam;
    fd.method = m;
    fd.debug = dbg;
    fd.headlight = 3.0;
    fd.time = 0.5 * info.duration;
    bn_rt_frame_stats st;
    bn_result r = bn_rt_render_frame(fr, a, &fd, &st, &e);
    CHECK_MSG(r == BN_OK, "%s (%s): %s", name, bn_rt_method_name(m), e.msg);
    if (r != BN_OK)
        return;
    CHECK_MSG(st.draws == info.draws_static + info.draws_metal + info.draws_fallback, "%s: %d draws", name, st.draws);
    int w, h;
    bn_rt_frame_read_rgba32f(fr, NULL, &w, &h, &e);
    float *px = malloc((size_t)w * (size_t)h * 4 * sizeof *px);
    r = bn_rt_frame_read_rgba32f(fr, px, NULL, NULL, &e);
    CHECK_MSG(r == BN_OK, "%s: read: %s", name, e.msg);
    for (size_t i = 0; r == BN_OK && i < (size_t)w * (size_t)h * 4; i++) {
        if (!isfinite(px[i]))
            fc->nonfinite++;
        else if (px[i] > fc->max_value)
            fc->max_value = px[i];
    }
    free(px);
    bn_error ge = {0};
    if (bn_rt_get_error(ctx, &ge) != BN_OK) {
        fc->gl_errors++;
        printf("  %s: GL debug error: %s\n", name, ge.msg);
    }
    fc->frames++;
}

static void check_scene(bn_rt_context *ctx, bn_rt_frames *fr, const char *path, int expect_extension)
{
    warns w;
    bn_rt_asset *a = load(ctx, path, &w);
    if (!a)
        return;
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    frame_check fc = {0, 0, 0, 0.0};
    static const bn_rt_method methods[] = {BN_RT_METHOD_LOCALIZED, BN_RT_METHOD_CLASSICAL, BN_RT_METHOD_BOX,
                                           BN_RT_METHOD_NONE};
    for (size_t k = 0; k < sizeof methods / sizeof methods[0]; k++)
        render_check(ctx, fr, a, path, methods[k], BN_RT_DEBUG_NONE, &fc);
    render_check(ctx, fr, a, path, BN_RT_METHOD_LOCALIZED, BN_RT_DEBUG_ITERATIONS, &fc);
    printf("%s: %d draws (%d metal, %d fallback), %d triangles, %d probes loaded of %d; %d frames, max %.3g, "
           "%d non-finite, warnings: no-extension %d, probe %d, material %d, unsupported %d\n",
           path, info.draws_static + info.draws_metal + info.draws_fallback, info.draws_metal, info.draws_fallback,
           info.triangles, info.probes_loaded, info.probes, fc.frames, fc.max_value, fc.nonfinite,
           w.count[BN_RT_WARN_NO_EXTENSION], w.count[BN_RT_WARN_PROBE], w.count[BN_RT_WARN_MATERIAL],
           w.count[BN_RT_WARN_UNSUPPORTED]);
    CHECK_MSG(fc.nonfinite == 0, "%s: %d non-finite values", path, fc.nonfinite);
    CHECK_MSG(fc.gl_errors == 0, "%s: GL errors", path);
    CHECK_MSG(fc.max_value > 0.0, "%s: the frame is black", path);
    CHECK_MSG(info.triangles > 0, "%s: nothing to draw", path);
    if (expect_extension)
        CHECK_MSG(w.count[BN_RT_WARN_NO_EXTENSION] == 0 && info.has_extension, "%s: %s", path,
                  w.last[BN_RT_WARN_NO_EXTENSION]);
    else
        CHECK_MSG(w.count[BN_RT_WARN_NO_EXTENSION] == 1 && !info.has_extension && info.draws_metal == 0,
                  "%s: no no-extension warning", path);
    bn_rt_asset_free(a);
}

/* ---- fallbacks ---- */

static int copy_file(const char *from, const char *to, size_t limit)
{
    FILE *a = fopen(from, "rb"), *b = a ? fopen(to, "wb") : NULL;
    if (!a || !b) {
        if (a)
            fclose(a);
        return 0;
    }
    char buf[65536];
    size_t n, total = 0;
    while ((n = fread(buf, 1, sizeof buf, a)) > 0 && total < limit) {
        if (total + n > limit)
            n = limit - total;
        fwrite(buf, 1, n, b);
        total += n;
    }
    fclose(a);
    fclose(b);
    return 1;
}

static const char *const room_files[] = {"room.gltf", "room.probe0.radiance.exr", "room.probe0.specular.exr",
                                         "room.probe1.radiance.exr"};

static void room_copy(const char *dir)
{
    mkdir(dir, 0755);
    for (int i = 0; i < 4; i++) {
        char a[1400], b[1400];
        snprintf(a, sizeof a, "%s/%s", EXAMPLES, room_files[i]);
        snprintf(b, sizeof b, "%s/%s", dir, room_files[i]);
        CHECK_MSG(copy_file(a, b, (size_t)-1), "copy %s", a);
    }
}

/* Load dir/room.gltf and render it: the probe warnings, how many probes
 * loaded, and draws of each kind. */
static void room_case(bn_rt_context *ctx, bn_rt_frames *fr, const char *dir, const char *what, int want_probe_warn,
                      int want_loaded, int want_fallback, int want_specular)
{
    char path[1400];
    snprintf(path, sizeof path, "%s/room.gltf", dir);
    warns w;
    bn_rt_asset *a = load(ctx, path, &w);
    if (!a)
        return;
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    frame_check fc = {0, 0, 0, 0.0};
    render_check(ctx, fr, a, path, BN_RT_METHOD_LOCALIZED, BN_RT_DEBUG_NONE, &fc);
    render_check(ctx, fr, a, path, BN_RT_METHOD_CLASSICAL, BN_RT_DEBUG_NONE, &fc);
    int spec = a->probe_count > 0 && a->probes[0].specular != 0;
    printf("fallback %s: probe warnings %d (%s), probes loaded %d, metal draws %d, fallback draws %d, GGX chain %s\n",
           what, w.count[BN_RT_WARN_PROBE], w.last[BN_RT_WARN_PROBE], info.probes_loaded, info.draws_metal,
           info.draws_fallback, spec ? "used" : "not used");
    CHECK_MSG(w.count[BN_RT_WARN_PROBE] == want_probe_warn, "%s: %d probe warnings", what, w.count[BN_RT_WARN_PROBE]);
    CHECK_MSG(info.probes_loaded == want_loaded, "%s: %d probes loaded", what, info.probes_loaded);
    CHECK_MSG(info.draws_fallback == want_fallback, "%s: %d fallback draws", what, info.draws_fallback);
    CHECK_MSG(spec == want_specular, "%s: GGX chain %d", what, spec);
    CHECK(fc.nonfinite == 0 && fc.gl_errors == 0);
    bn_rt_asset_free(a);
}

static void check_fallbacks(bn_rt_context *ctx, bn_rt_frames *fr)
{
    char dir[1200], p[1400], q[1400];
    /* intact: both probes, the GGX chain */
    snprintf(dir, sizeof dir, "%s/room_ok", tmp_dir);
    room_copy(dir);
    room_case(ctx, fr, dir, "intact", 0, 2, 0, 1);
    /* probe 0's radiance missing: the gold object falls back, copper keeps probe 1 */
    snprintf(dir, sizeof dir, "%s/room_missing", tmp_dir);
    room_copy(dir);
    snprintf(p, sizeof p, "%s/room.probe0.radiance.exr", dir);
    remove(p);
    room_case(ctx, fr, dir, "missing EXR", 1, 1, 1, 0);
    {
        /* without fallback (what burnish render does by default) the file is refused, as
         * validate and bake refuse it (docs/conventions.md §4.1) */
        bn_rt_asset_desc sd;
        memset(&sd, 0, sizeof sd);
        snprintf(q, sizeof q, "%s/room.gltf", dir);
        sd.path = q;
        bn_rt_asset *sa = NULL;
        bn_error se = {0};
        bn_result sr = bn_rt_asset_load(ctx, &sd, &sa, &se);
        CHECK_MSG(sr == BN_ERR_INVALID && !sa && strstr(se.msg, "RESOURCE_UNREADABLE"),
                  "strict load of a file with a missing probe EXR: %d %s", (int)sr, se.msg);
        bn_rt_asset_free(sa);
    }
    /* corrupt: bytes overwritten in the middle of the file */
    snprintf(dir, sizeof dir, "%s/room_corrupt", tmp_dir);
    room_copy(dir);
    snprintf(p, sizeof p, "%s/room.probe0.radiance.exr", dir);
    FILE *f = fopen(p, "r+b");
    if (f) {
        fseek(f, 0, SEEK_END);
        long n = ftell(f);
        fseek(f, n / 3, SEEK_SET);
        for (long i = 0; i < n / 3; i++)
            fputc(0x5a, f);
        fclose(f);
    }
    room_case(ctx, fr, dir, "corrupt EXR", 1, 1, 1, 0);
    /* truncated */
    snprintf(dir, sizeof dir, "%s/room_truncated", tmp_dir);
    room_copy(dir);
    snprintf(p, sizeof p, "%s/room.probe0.radiance.exr", dir);
    snprintf(q, sizeof q, "%s/%s", EXAMPLES, "room.probe0.radiance.exr");
    struct stat sb;
    if (stat(q, &sb) == 0)
        copy_file(q, p, (size_t)sb.st_size / 2);
    room_case(ctx, fr, dir, "truncated EXR", 1, 1, 1, 0);
    /* a readable EXR that breaks the probe rules: a distance beyond far */
    snprintf(dir, sizeof dir, "%s/room_far", tmp_dir);
    room_copy(dir);
    snprintf(p, sizeof p, "%s/room.probe0.radiance.exr", dir);
    bn_cube_chain c = {0};
    bn_error e = {0};
    if (bn_exr_read_cube_chain(p, &c, NULL, &e) == BN_OK) {
        c.level[0].distance[5] = 1000.0f; /* far is 100 */
        CHECK(bn_exr_write_cube_chain(p, &c, NULL, &e) == BN_OK);
    }
    bn_cube_chain_free(&c);
    room_case(ctx, fr, dir, "distance > far", 1, 1, 1, 0);
    /* the GGX chain missing: only the chain is dropped */
    snprintf(dir, sizeof dir, "%s/room_nospec", tmp_dir);
    room_copy(dir);
    snprintf(p, sizeof p, "%s/room.probe0.specular.exr", dir);
    remove(p);
    room_case(ctx, fr, dir, "missing GGX chain", 1, 2, 0, 0);
    /* a root version 2.0: the extension is ignored, core PBR everywhere */
    snprintf(dir, sizeof dir, "%s/room_v2", tmp_dir);
    room_copy(dir);
    snprintf(p, sizeof p, "%s/room.gltf", dir);
    f = fopen(p, "rb");
    char *text = NULL;
    long n = 0;
    if (f) {
        fseek(f, 0, SEEK_END);
        n = ftell(f);
        fseek(f, 0, SEEK_SET);
        text = calloc((size_t)n + 16, 1);
        if (fread(text, 1, (size_t)n, f) != (size_t)n)
            n = 0;
        fclose(f);
    }
    char *ver = text ? strstr(text, "\"version\": \"1.0\"") : NULL;
    CHECK_MSG(ver != NULL, "room.gltf has no \"version\": \"1.0\"");
    if (ver) {
        ver[strlen("\"version\": \"")] = '2';
        f = fopen(p, "wb");
        fwrite(text, 1, (size_t)n, f);
        fclose(f);
        warns w;
        bn_rt_asset *a = load(ctx, p, &w);
        if (a) {
            bn_rt_asset_info info;
            bn_rt_asset_get_info(a, &info);
            CHECK_MSG(w.count[BN_RT_WARN_EXTENSION_VERSION] == 1 && info.draws_metal == 0 && info.probes == 0,
                      "version 2.0: %d warnings, %d metal draws", w.count[BN_RT_WARN_EXTENSION_VERSION], info.draws_metal);
            printf("fallback version 2.0: %s\n", w.last[BN_RT_WARN_EXTENSION_VERSION]);
            bn_rt_asset_free(a);
        }
    }
    free(text);
    /* invalid material blocks (the spec's invalid example): core PBR for those */
    warns w;
    bn_rt_asset *a = load(ctx, EXAMPLES "/invalid_room.gltf", &w);
    if (a) {
        CHECK_MSG(w.count[BN_RT_WARN_MATERIAL] == 2, "invalid_room: %d material warnings", w.count[BN_RT_WARN_MATERIAL]);
        bn_rt_asset_free(a);
    }
}

int main(void)
{
    snprintf(tmp_dir, sizeof tmp_dir, "%s/test_render_gpu", BN_TEST_TMP_DIR);
    mkdir(BN_TEST_TMP_DIR, 0755);
    mkdir(tmp_dir, 0755);
    check_anim_sampler();
    check_anim_gltf();
    check_cameras();

    setvbuf(stdout, NULL, _IOLBF, 0);
    bn_rt_context_desc d = {0};
    d.width = 64;
    d.height = 64;
    d.debug = 1;
    d.shader_dir = GPU_TEST_SHADER_DIR;
    bn_rt_context *ctx = NULL;
    bn_error e = {0};
    if (bn_rt_context_create(&d, &ctx, &e) != BN_OK) {
        fprintf(stderr, "test_render_gpu: no OSMesa context: %s\n", e.msg);
        return 1;
    }
    printf("test_render_gpu: osmesa context: %s, %s\n", bn_rt_renderer(ctx), bn_rt_version(ctx));
    bn_rt_frames *fr = NULL;
    CHECK(bn_rt_frames_create(ctx, NULL, &fr, &e) == BN_OK);

    static const char *const scenes[] = {
        "WaterBottle/glTF/WaterBottle.gltf", "WaterBottle/glTF-Draco/WaterBottle.gltf", "Box/glTF/Box.gltf",
        "Box/glTF-Binary/Box.glb", "Box/glTF-Embedded/Box.gltf", "Box/glTF-Draco/Box.gltf",
        "MetalRoughSpheresNoTextures/glTF/MetalRoughSpheresNoTextures.gltf", "CornellBox/glTF/CornellBox.gltf",
        "Zdm2/glTF-Binary/zdm2.glb",
    };
    struct stat sb;
    if (stat(BN_SHARED_DATA_DIR "/scenes", &sb) == 0) {
        for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
            char p[1200];
            snprintf(p, sizeof p, "%s/scenes/%s", BN_SHARED_DATA_DIR, scenes[i]);
            check_scene(ctx, fr, p, 0);
        }
    } else {
        printf("test_render_gpu: %s/scenes not present: the shared scenes are skipped\n", BN_SHARED_DATA_DIR);
    }
    static const char *const examples[] = {"room.gltf", "embedded.gltf", "fresnel_models.gltf", "invalid_room.gltf"};
    for (size_t i = 0; i < sizeof examples / sizeof examples[0]; i++) {
        char p[1200];
        snprintf(p, sizeof p, "%s/%s", EXAMPLES, examples[i]);
        check_scene(ctx, fr, p, 1);
    }
    check_fallbacks(ctx, fr);
    bn_rt_frames_destroy(fr);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_render_gpu");
}
