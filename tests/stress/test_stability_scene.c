/* test_stability_scene.c: numerical stability at the scene level (the hazards of
 * docs/methods.md §7), seeded and small.
 *
 *   scale        the same Cornell-like level at 1e-3 and 1e3 of its size (its
 *                point light's intensity x scale^2, so radiance is unchanged;
 *                emission is radiance already): the baked probe radiance, the
 *                probe distances / scale, the runtime's HDR frames (every
 *                method; its metal pixels) and the reference renderer's frames
 *                equal the unscaled ones within 1e-3 relative (RMSE over the
 *                texels or pixels); at 2^-10 and 2^10, where every float scales
 *                exactly, the probes and the runtime's frames are the same bits
 *                (with and without a point light);
 *   adversarial  the dynamic metal touching a wall; its probe placed on its own
 *                surface (shaded points at the probe centre); a probe in a
 *                closed box with no light; a probe that sees only the sky;
 *                degenerate triangles (static and dynamic); zero-area lights
 *                (a degenerate emissive triangle, a point light on a wall);
 *                each baked, rendered by the runtime with every method and by
 *                the reference: no NaN or Inf in any probe texel (every level,
 *                radiance and distance) or pixel;
 *   VPL on the shaded surface  the baker's L_s evaluated at every VPL's own
 *                position and normal: finite, >= 0.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bake.h"
#include "bn/bn_bake.h"
#include "bn/bn_exr.h"
#include "bn/bn_reference.h"
#include "bn/bn_runtime.h"
#include "bn_test.h"
#include "ref_scene.h"

enum { W = 32 };
static char tmp_dir[1024];
static bn_rt_context *ctx;
static bn_rt_frames *frames;

typedef struct level_opts {
    double scale;
    double sphere[3], radius;
    int closed_dark;      /* a closed box, no emitter, no light */
    int sky_only;         /* no static geometry; a sky */
    int degenerate;       /* degenerate static and dynamic triangles, a zero-area emitter */
    int light_on_wall;    /* a point light exactly on the floor */
    int point_light;      /* a point light (intensity x scale^2) */
    const char *probe_at; /* "sphere=x,y,z" or NULL */
} level_opts;

static int write_level(const char *path, const level_opts *o)
{
    rs_builder b;
    rs_init(&b);
    double s = o->scale;
    int metal = rs_material(&b, 0.9894, 0.984, 0.9778, 1.0, 0.05);
    int sphere;
    if (o->sky_only || o->closed_dark) {
        if (o->closed_dark) {
            int white = rs_material(&b, 0.725, 0.71, 0.68, 0, 1);
            float lo[3] = {(float)-s, (float)-s, (float)-s}, hi[3] = {(float)s, (float)s, (float)s};
            rs_node_add(&b, "box", rs_box(&b, lo, hi, 1, 0, white), 0, 0, 0, 0);
        }
        sphere = rs_node_add(&b, "sphere", rs_sphere(&b, o->radius * s, 32, 16, metal), o->sphere[0] * s,
                             o->sphere[1] * s, o->sphere[2] * s, 1);
    } else {
        sphere = rs_cornell(&b, s, o->sphere, o->radius, 0.05, metal, NULL);
    }
    if (o->point_light)
        rs_point_light(&b, 0.5 * s, 0.8 * s, -0.5 * s, 1.0, 0.95, 0.9, 0.5 * s * s);
    if (o->light_on_wall)
        rs_point_light(&b, 0.3 * s, -s, 0.1 * s, 1.0, 1.0, 1.0, 0.5 * s * s);
    if (o->degenerate) {
        int white = rs_material(&b, 0.5, 0.5, 0.5, 0, 1), glow = rs_emissive(&b, 1, 1, 1, 5.0);
        float p[5 * 3] = {0.1f, -0.5f, 0.2f, 0.1f, -0.5f, 0.2f, 0.3f, -0.5f, 0.2f, 0.5f, -0.5f, 0.2f, 0.7f, -0.5f, 0.2f};
        for (int k = 0; k < 15; k++)
            p[k] *= (float)s;
        uint32_t idx[9] = {0, 1, 2,  /* two equal vertices */
                           2, 3, 4,  /* collinear */
                           1, 1, 1}; /* one point */
        rs_node_add(&b, "degenerate", rs_mesh_add(&b, p, NULL, 5, idx, 9, white), 0, 0, 0, 0);
        rs_node_add(&b, "zero-area light", rs_mesh_add(&b, p, NULL, 5, idx, 9, glow), 0, 0, 0, 0);
        /* inside the dynamic metal's node: degenerate metal triangles */
        float q[3 * 3] = {0, 0, 0, 0, 0, 0, (float)(0.1 * s), 0, 0};
        uint32_t qi[3] = {0, 1, 2};
        int child = rs_node_add(&b, "degenerate metal", rs_mesh_add(&b, q, NULL, 3, qi, 3, metal), 0, 0, 0, 0);
        rs_parent(&b, sphere, child);
    }
    int ok = rs_write(&b, path);
    rs_free(&b);
    return ok;
}

static int write_sky(const char *path)
{
    int w = 32, h = 16;
    bn_image_rgbf img = {w, h, malloc((size_t)w * h * 3 * sizeof(float))};
    if (!img.rgb)
        return 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int k = 0; k < 3; k++)
                img.rgb[3 * (y * w + x) + k] = (float)(0.2 + 2.0 * (h - y) / h * (k == 2 ? 1.0 : 0.6)); /* brighter up */
    bn_error err = {0};
    int ok = bn_exr_write_rgb(path, &img, BN_EXR_PIXEL_FLOAT, &err) == BN_OK;
    free(img.rgb);
    return ok;
}

static bn_result bake(const char *level, const char *out, const char *sky, const char *probe_at, int all_vpls)
{
    bn_bake_desc d;
    bn_bake_desc_defaults(&d);
    d.input = level;
    d.output = out;
    d.data_dir = BN_TEST_DATA_DIR;
    const char *metal[1] = {"0=Ag"};
    d.metal = metal;
    d.metal_count = 1;
    const char *pat[1] = {probe_at};
    if (probe_at) {
        d.probe_at = pat;
        d.probe_at_count = 1;
    }
    d.sky = sky;
    d.probe_size = 16;
    d.probe_spp = 1;
    d.vpl_paths = 1000;
    d.vpl_bake = 128;
    d.vpl_out = 128;
    d.static_gi = BN_BAKE_STATIC_GI_ON;
    if (all_vpls)
        d.vpl_bake = d.vpl_out = BN_BAKE_ALL; /* every VPL: no clustering */
    d.threads = 2;
    bn_error err = {0};
    bn_result r = bn_bake(&d, NULL, &err);
    if (r != BN_OK)
        fprintf(stderr, "bake %s: %s\n", level, err.msg);
    return r;
}

/* The probe chain next to a baked level (stem.probe0.radiance.exr). */
static bn_result read_probe(const char *baked, bn_cube_chain *c)
{
    char p[1200];
    snprintf(p, sizeof p, "%s", baked);
    char *dot = strrchr(p, '.');
    if (dot)
        *dot = '\0';
    strncat(p, ".probe0.radiance.exr", sizeof p - strlen(p) - 1);
    bn_exr_read_info info;
    bn_error err = {0};
    bn_result r = bn_exr_read_cube_chain(p, c, &info, &err);
    if (r != BN_OK)
        fprintf(stderr, "%s: %s\n", p, err.msg);
    return r;
}

static long nonfinite_chain(const bn_cube_chain *c)
{
    long bad = 0;
    for (int l = 0; l < c->levels; l++) {
        size_t n = (size_t)6 * c->level[l].size * c->level[l].size;
        for (size_t i = 0; i < 3 * n; i++)
            bad += !isfinite(c->level[l].rgb[i]) || c->level[l].rgb[i] < 0;
        for (size_t i = 0; c->level[l].distance && i < n; i++)
            bad += !isfinite(c->level[l].distance[i]) || !(c->level[l].distance[i] > 0);
    }
    return bad;
}

/* ---- renders ---- */

static const bn_rt_method methods[4] = {BN_RT_METHOD_CLASSICAL, BN_RT_METHOD_BOX, BN_RT_METHOD_LOCALIZED,
                                        BN_RT_METHOD_REFERENCE};

/* The runtime's HDR frames for the four methods (4 x W x W x 4 floats). */
static bn_result runtime_frames(const char *baked, const bn_rt_camera *cam, float *out)
{
    bn_rt_asset_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.path = baked;
    bn_rt_asset *a = NULL;
    bn_error err = {0};
    bn_result r = bn_rt_asset_load(ctx, &ad, &a, &err);
    for (int m = 0; m < 4 && r == BN_OK; m++) {
        bn_rt_frame_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.camera = cam;
        fd.width = fd.height = W;
        fd.method = methods[m];
        fd.output = BN_RT_OUTPUT_HDR;
        r = bn_rt_render_frame(frames, a, &fd, NULL, &err);
        if (r == BN_OK)
            r = bn_rt_frame_read_rgba32f(frames, out + (size_t)m * W * W * 4, NULL, NULL, &err);
    }
    if (r != BN_OK)
        fprintf(stderr, "runtime %s: %s\n", baked, err.msg);
    bn_rt_asset_free(a);
    return r;
}

typedef struct cam_user {
    const bn_rt_camera *cam;
} cam_user;

static void cam_ray(void *user, int w, int h, double px, double py, double o[3], double d[3])
{
    bn_rt_camera_ray(((const cam_user *)user)->cam, w, h, px, py, o, d);
}

static bn_result reference_frame(const char *baked, const char *sky, const bn_rt_camera *cam, float *out)
{
    bn_ref_scene_desc sd;
    bn_ref_scene_desc_defaults(&sd);
    sd.input = baked;
    sd.data_dir = BN_TEST_DATA_DIR;
    sd.sky = sky;
    sd.threads = 2;
    bn_ref_scene *s = NULL;
    bn_error err = {0};
    bn_result r = bn_ref_scene_open(&sd, &s, &err);
    if (r == BN_OK) {
        cam_user cu = {cam};
        bn_ref_frame_desc fd;
        bn_ref_frame_desc_defaults(&fd);
        fd.width = fd.height = W;
        fd.spp = 4;
        fd.ray = cam_ray;
        fd.ray_user = &cu;
        fd.znear = cam->znear;
        fd.forward = cam->forward;
        bn_ref_image im;
        bn_ref_stats st;
        r = bn_ref_render(s, &fd, &im, &st, &err);
        if (r == BN_OK) {
            memcpy(out, im.rgba, (size_t)W * W * 4 * sizeof(float));
            CHECK(st.bad_samples == 0);
            bn_ref_image_free(&im);
        }
    }
    if (r != BN_OK)
        fprintf(stderr, "reference %s: %s\n", baked, err.msg);
    bn_ref_scene_close(s);
    return r;
}

static long nonfinite(const float *v, size_t n)
{
    long bad = 0;
    for (size_t i = 0; i < n; i++)
        bad += !isfinite(v[i]);
    return bad;
}

/* sqrt(sum (a - b)^2 / sum b^2) */
static double rel_rmse(const float *a, const float *b, size_t n, size_t stride, size_t comps)
{
    double num = 0, den = 0;
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; k < comps; k++) {
            double x = a[i * stride + k], y = b[i * stride + k];
            num += (x - y) * (x - y);
            den += y * y;
        }
    return den > 0 ? sqrt(num / den) : (num > 0 ? INFINITY : 0.0);
}

static void camera_for(bn_rt_camera *cam, double s, const double eye[3], const double at[3])
{
    double e[3] = {eye[0] * s, eye[1] * s, eye[2] * s}, t[3] = {at[0] * s, at[1] * s, at[2] * s};
    bn_rt_camera_look_at(cam, e, t, NULL, 50.0 * 3.14159265358979 / 180.0);
    cam->znear = 0.01 * s; /* the look-at default (0.05) is a world length: scale it with the level */
}

/* ---- scale ---- */

/* The reference's metal mask of a frame (1: the primary hit is a dynamic metal). */
static bn_result metal_mask(const char *baked, const bn_rt_camera *cam, unsigned char *mask)
{
    bn_ref_scene_desc sd;
    bn_ref_scene_desc_defaults(&sd);
    sd.input = baked;
    sd.threads = 2;
    bn_ref_scene *s = NULL;
    bn_error err = {0};
    bn_result r = bn_ref_scene_open(&sd, &s, &err);
    if (r == BN_OK) {
        cam_user cu = {cam};
        bn_ref_frame_desc fd;
        bn_ref_frame_desc_defaults(&fd);
        fd.width = fd.height = W;
        fd.spp = 1;
        fd.metal_only = 1;
        fd.ray = cam_ray;
        fd.ray_user = &cu;
        bn_ref_image im;
        if ((r = bn_ref_render(s, &fd, &im, NULL, &err)) == BN_OK) {
            memcpy(mask, im.metal, (size_t)W * W);
            bn_ref_image_free(&im);
        }
    }
    bn_ref_scene_close(s);
    return r;
}

static double rel_rmse_masked(const float *a, const float *b, const unsigned char *mask)
{
    double num = 0, den = 0;
    for (int p = 0; p < W * W; p++)
        for (int k = 0; mask[p] && k < 3; k++) {
            double x = a[4 * p + k], y = b[4 * p + k];
            num += (x - y) * (x - y);
            den += y * y;
        }
    return den > 0 ? sqrt(num / den) : (num > 0 ? INFINITY : 0.0);
}

/* Scale: 1e-3 and 1e3, and the powers of two 2^-10, 2^10 (every float then
 * scales exactly: the whole pipeline must give the same bits), for the level
 * with and without its point light. The bake clusters its VPLs (here to 128
 * for the bake and 128 written): a discrete choice that compared raw features
 * once, so that the rounding of 1e-3-scaled coordinates flipped it (measured
 * 1.0e-2 and 1.5e-2 relative RMSE of the probe at 1e-3 and 1e3, 5e-6 with
 * every VPL kept); it compares quantized features now, with a slack at the
 * flux cut (bake_vpl.c, "clustering"): measured 5.3e-7 to 4.0e-5.
 * With the point light, the light's highlight on the mirror-like sphere
 * (roughness 0.05, alpha 0.0025) is GGX D near its peak: with the scalar
 * form's (n.h)^2 (alpha^2 - 1) + 1 (1 - (n.h)^2 ~ alpha^2 = 6e-6 against a
 * float spacing of 6e-8 of (n.h)^2) the frames at 1e-3 and 1e3 differed by
 * 3.6e-3; D from n.h and |n x h|^2 (bn_ggx_d_csf / ggx_d_cs, no
 * cancellation) measured 1.1e-4 and 1.2e-4, against 2e-6 to 4e-6 without the
 * light and 2e-5 for the reference (double). */
static void scale_level(int light)
{
    static const double scales[5] = {1.0, 1e-3, 1e3, 1.0 / 1024.0, 1024.0};
    const double eye[3] = {0.2, 0.3, -0.9}, at[3] = {0.25, 0.1, 0.2};
    bn_cube_chain base;
    memset(&base, 0, sizeof base);
    float *rt[5], *ref[5];
    unsigned char *mask = calloc((size_t)W * W, 1);
    for (int i = 0; i < 5; i++) {
        rt[i] = calloc((size_t)4 * W * W * 4, sizeof(float));
        ref[i] = calloc((size_t)W * W * 4, sizeof(float));
    }
    const char *tag = light ? "with its point light" : "emitter only";
    for (int i = 0; i < 5; i++) {
        double s = scales[i];
        int exact = i >= 3;
        level_opts o;
        memset(&o, 0, sizeof o);
        o.scale = s;
        o.sphere[0] = 0.25, o.sphere[1] = 0.15, o.sphere[2] = 0.2;
        o.radius = 0.45;
        o.point_light = light;
        char level[1200], baked[1200];
        snprintf(level, sizeof level, "%s/stab_scale_%d_%d.gltf", tmp_dir, light, i);
        snprintf(baked, sizeof baked, "%s/stab_scale_%d_%d_baked/level.gltf", tmp_dir, light, i);
        CHECK(write_level(level, &o));
        if (bake(level, baked, NULL, NULL, 0) != BN_OK) {
            CHECK(0);
            continue;
        }
        bn_cube_chain c;
        if (read_probe(baked, &c) != BN_OK) {
            CHECK(0);
            continue;
        }
        CHECK(nonfinite_chain(&c) == 0);
        bn_rt_camera cam;
        camera_for(&cam, s, eye, at);
        if (i == 0) {
            base = c;
            CHECK(metal_mask(baked, &cam, mask) == BN_OK);
        } else if (base.levels == c.levels) {
            size_t n = (size_t)6 * c.level[0].size * c.level[0].size;
            double er = rel_rmse(c.level[0].rgb, base.level[0].rgb, n, 3, 3);
            float *d = malloc(n * sizeof(float));
            for (size_t k = 0; d && k < n; k++)
                d[k] = (float)(c.level[0].distance[k] / s);
            double ed = d ? rel_rmse(d, base.level[0].distance, n, 1, 1) : 1.0;
            printf("%s, scale %g: probe radiance rel. RMSE %.2e, distance / scale rel. RMSE %.2e\n", tag, s, er, ed);
            /* the stated bound, 1e-3 relative; at powers of two the same values */
            CHECK_MSG(er <= (exact ? 0.0 : 1e-3), "scale %g: probe radiance %.3g", s, er);
            CHECK_MSG(ed <= (exact ? 0.0 : 1e-3), "scale %g: probe distance %.3g", s, ed);
            free(d);
            bn_cube_chain_free(&c);
        } else {
            CHECK(0);
            bn_cube_chain_free(&c);
        }
        CHECK(runtime_frames(baked, &cam, rt[i]) == BN_OK);
        CHECK(reference_frame(baked, NULL, &cam, ref[i]) == BN_OK);
        CHECK(nonfinite(rt[i], (size_t)4 * W * W * 4) == 0);
        CHECK(nonfinite(ref[i], (size_t)W * W * 4) == 0);
        if (i > 0) {
            for (int m = 0; m < 4; m++) {
                const float *a = rt[i] + (size_t)m * W * W * 4, *b = rt[0] + (size_t)m * W * W * 4;
                double em = rel_rmse_masked(a, b, mask), ea = rel_rmse(a, b, (size_t)W * W, 4, 3);
                printf("%s, scale %g: runtime %-9s rel. RMSE: metal pixels %.2e, whole frame %.2e\n", tag, s,
                       bn_rt_method_name(methods[m]), em, ea);
                if (exact) {
                    CHECK_MSG(ea == 0.0, "scale %g: runtime %s frame %.3g", s, bn_rt_method_name(methods[m]), ea);
                } else {
                    CHECK_MSG(em <= 1e-3, "scale %g: runtime %s metal %.3g", s, bn_rt_method_name(methods[m]), em);
                    CHECK_MSG(ea <= 1e-3, "scale %g: runtime %s frame %.3g", s, bn_rt_method_name(methods[m]), ea);
                }
            }
            double e = rel_rmse(ref[i], ref[0], (size_t)W * W, 4, 3);
            printf("%s, scale %g: reference frame rel. RMSE %.2e\n", tag, s, e);
            /* the reference's own rays in float (Embree): the same 1e-3 */
            CHECK_MSG(e <= 1e-3, "scale %g: reference %.3g", s, e);
        }
    }
    bn_cube_chain_free(&base);
    free(mask);
    for (int i = 0; i < 5; i++) {
        free(rt[i]);
        free(ref[i]);
    }
}

static void test_scale(void)
{
    scale_level(0);
    scale_level(1);
}

/* ---- adversarial placements ---- */

static void adversarial(const char *name, const level_opts *o, const char *sky, const double eye[3],
                        const double at[3])
{
    char level[1200], baked[1200];
    snprintf(level, sizeof level, "%s/stab_%s.gltf", tmp_dir, name);
    snprintf(baked, sizeof baked, "%s/stab_%s_baked/level.gltf", tmp_dir, name);
    CHECK(write_level(level, o));
    if (bake(level, baked, sky, o->probe_at, 0) != BN_OK) {
        CHECK_MSG(0, "%s: the bake failed", name);
        return;
    }
    long texels = -1, px_rt = -1, px_ref = -1;
    bn_cube_chain c;
    if (read_probe(baked, &c) == BN_OK) {
        texels = nonfinite_chain(&c);
        bn_cube_chain_free(&c);
    }
    bn_rt_camera cam;
    camera_for(&cam, o->scale, eye, at);
    float *rt = calloc((size_t)4 * W * W * 4, sizeof(float)), *ref = calloc((size_t)W * W * 4, sizeof(float));
    if (rt && runtime_frames(baked, &cam, rt) == BN_OK)
        px_rt = nonfinite(rt, (size_t)4 * W * W * 4);
    if (ref && reference_frame(baked, sky, &cam, ref) == BN_OK)
        px_ref = nonfinite(ref, (size_t)W * W * 4);
    printf("%-28s non-finite: probe texels %ld, runtime pixel values %ld (4 methods), reference %ld\n", name, texels,
           px_rt, px_ref);
    CHECK_MSG(texels == 0, "%s: %ld probe texels", name, texels);
    CHECK_MSG(px_rt == 0, "%s: %ld runtime values", name, px_rt);
    CHECK_MSG(px_ref == 0, "%s: %ld reference values", name, px_ref);
    free(rt);
    free(ref);
}

static void test_adversarial(void)
{
    char sky[1200];
    snprintf(sky, sizeof sky, "%s/stab_sky.exr", tmp_dir);
    CHECK(write_sky(sky));
    const double eye[3] = {0.2, 0.3, -0.9}, at[3] = {0.25, 0.1, 0.2};
    level_opts o;
    memset(&o, 0, sizeof o);
    o.scale = 1.0;
    o.radius = 0.45;
    o.point_light = 1;
    /* touching the +X wall */
    o.sphere[0] = 1.0 - 0.45, o.sphere[1] = 0.0, o.sphere[2] = 0.2;
    const double at_wall[3] = {0.55, 0.0, 0.2};
    adversarial("touching a wall", &o, NULL, eye, at_wall);
    /* the probe on the sphere's top pole: shaded points at the probe centre */
    o.sphere[0] = 0.25, o.sphere[1] = 0.15, o.sphere[2] = 0.2;
    char pat[128];
    snprintf(pat, sizeof pat, "sphere=%.9g,%.9g,%.9g", 0.25, 0.15 + 0.45, 0.2);
    o.probe_at = pat;
    const double eye_top[3] = {0.25, 1.2 * 0.8, -0.2}, at_top[3] = {0.25, 0.6, 0.2};
    adversarial("probe on the shaded surface", &o, NULL, eye_top, at_top);
    o.probe_at = NULL;
    /* a closed box without light */
    memset(&o, 0, sizeof o);
    o.scale = 1.0, o.radius = 0.3, o.closed_dark = 1;
    adversarial("closed box, no light", &o, NULL, eye, at);
    /* only the sky */
    memset(&o, 0, sizeof o);
    o.scale = 1.0, o.radius = 0.3, o.sky_only = 1;
    adversarial("only the sky", &o, sky, eye, at);
    /* degenerate triangles and a zero-area emitter, a point light on the floor */
    memset(&o, 0, sizeof o);
    o.scale = 1.0, o.radius = 0.45, o.degenerate = 1, o.light_on_wall = 1;
    o.sphere[0] = 0.25, o.sphere[1] = 0.15, o.sphere[2] = 0.2;
    adversarial("degenerate, zero-area lights", &o, NULL, eye, at);
}

/* ---- a VPL on the shaded surface ---- */

static void test_vpl_on_surface(void)
{
    char level[1200];
    snprintf(level, sizeof level, "%s/stab_scale_1_0.gltf", tmp_dir); /* written by test_scale */
    bn_bake_desc d;
    bn_bake_desc_defaults(&d);
    d.input = level;
    d.vpl_paths = 1000;
    d.vpl_bake = 0; /* every VPL */
    d.threads = 2;
    bn_bake_stats st;
    memset(&st, 0, sizeof st);
    bake_ctx c;
    memset(&c, 0, sizeof c);
    c.desc = &d;
    c.stats = &st;
    c.threads = 2;
    bn_error err = {0};
    scn_radiance *rad = NULL;
    bn_result r = bake_load(&c, &err);
    if (r == BN_OK) {
        c.vpl_clamp = 0.01 * c.level.scene.diagonal;
        r = bake_vpl(&c, &err);
    }
    if (r == BN_OK)
        r = scn_radiance_prepare(&c.level.scene, &c.vpls_all, c.vpl_clamp, BN_VPL_ROULETTE, 0.02, &rad, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    long bad = 0, n = 0;
    scn_rng rng;
    scn_rng_seed(&rng, 1, 2);
    for (size_t j = 0; r == BN_OK && j < c.vpls_all.count; j++) {
        scn_surface y;
        memset(&y, 0, sizeof y);
        for (int k = 0; k < 3; k++) {
            y.p[k] = c.vpls_all.position[3 * j + k];
            y.ng[k] = y.ns[k] = c.vpls_all.normal[3 * j + k];
            y.albedo[k] = 0.5f;
        }
        float wo[3] = {y.ns[0], y.ns[1], y.ns[2]}, L[3];
        scn_radiance_eval(rad, &y, wo, &rng, L, NULL);
        for (int k = 0; k < 3; k++)
            bad += !isfinite(L[k]) || L[k] < 0;
        n++;
    }
    printf("VPL on the shaded surface: L_s at %ld VPL positions, %ld non-finite or negative values\n", n, bad);
    CHECK(n > 100);
    CHECK(bad == 0);
    scn_radiance_free(rad);
    bake_ctx_free(&c);
}

int main(void)
{
    snprintf(tmp_dir, sizeof tmp_dir, "%s", BN_TEST_TMP_DIR);
    mkdir(tmp_dir, 0755);
    bn_rt_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.width = W;
    cd.height = W;
    bn_error err = {0};
    if (bn_rt_context_create(&cd, &ctx, &err) != BN_OK) {
        fprintf(stderr, "test_stability_scene: no OpenGL 4.5 context (%s): skipped\n", err.msg);
        return 77;
    }
    if (bn_rt_frames_create(ctx, NULL, &frames, &err) != BN_OK) {
        fprintf(stderr, "frames: %s\n", err.msg);
        bn_rt_context_destroy(ctx);
        return 1;
    }
    test_scale();
    test_adversarial();
    test_vpl_on_surface();
    bn_rt_frames_destroy(frames);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_stability_scene");
}
