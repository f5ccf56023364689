/* test_reference.c: the reference renderer (bn_reference.h).
 *
 *   furnace      a uniform sky, a conductor with F = 1 at roughness 0.2, 0.5,
 *                0.8, 1 seen at n.v = 1, 0.6, 0.25 (a flat quad, orthographic
 *                rays): the mean pixel equals the sky times the GGX
 *                directional albedo E(n.v) the project tabulates
 *                (bn_ggx_dfg) within 1 %; at roughness 1 and grazing view
 *                E < 0.9 (single scattering loses energy: not the sky);
 *   convergence  the metal pixels of a baked room: the RMSE against a
 *                2048-spp render falls like spp^-1/2 (slope of log RMSE over
 *                log spp at 4, 16, 64, 256 spp, two renders each);
 *   determinism  the same seed gives the same bytes at 1 and 2 threads;
 *                another seed gives another image;
 *   enclosure    a closed box whose walls emit Le = 1 with albedo 0.5: full
 *                mode gives Le / (1 - rho) = 2 within 1 %, the default mode
 *                (the bake's L_s) within 3 % (its clamp loses a little);
 *   guards       bad descs are refused.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bn/bn_bake.h"
#include "bn/bn_brdf.h"
#include "bn/bn_exr.h"
#include "bn/bn_reference.h"
#include "bn_test.h"
#include "ref_scene.h"

static char tmp_dir[1024];

/* ---- cameras of the tests ---- */

typedef struct ortho {
    double x0, x1, y0, y1, z;   /* the ray grid: origins (x, y, z), direction -Z */
} ortho;

static void ortho_ray(void *user, int w, int h, double px, double py, double o[3], double d[3])
{
    const ortho *c = user;
    o[0] = c->x0 + (c->x1 - c->x0) * (px + 0.5) / w;
    o[1] = c->y0 + (c->y1 - c->y0) * (py + 0.5) / h;
    o[2] = c->z;
    d[0] = 0, d[1] = 0, d[2] = -1;
}

typedef struct pinhole {
    double eye[3], f[3], r[3], u[3], tan_half;
} pinhole;

static void pinhole_look(pinhole *c, const double eye[3], const double at[3], double fov_deg)
{
    double up[3] = {0, 1, 0};
    for (int k = 0; k < 3; k++)
        c->eye[k] = eye[k], c->f[k] = at[k] - eye[k];
    double l = sqrt(c->f[0] * c->f[0] + c->f[1] * c->f[1] + c->f[2] * c->f[2]);
    for (int k = 0; k < 3; k++)
        c->f[k] /= l;
    c->r[0] = c->f[1] * up[2] - c->f[2] * up[1], c->r[1] = c->f[2] * up[0] - c->f[0] * up[2],
    c->r[2] = c->f[0] * up[1] - c->f[1] * up[0];
    l = sqrt(c->r[0] * c->r[0] + c->r[1] * c->r[1] + c->r[2] * c->r[2]);
    for (int k = 0; k < 3; k++)
        c->r[k] /= l;
    c->u[0] = c->r[1] * c->f[2] - c->r[2] * c->f[1], c->u[1] = c->r[2] * c->f[0] - c->r[0] * c->f[2],
    c->u[2] = c->r[0] * c->f[1] - c->r[1] * c->f[0];
    c->tan_half = tan(0.5 * fov_deg * RS_PI / 180.0);
}

static void pinhole_ray(void *user, int w, int h, double px, double py, double o[3], double d[3])
{
    const pinhole *c = user;
    double nx = (2.0 * (px + 0.5) / w - 1.0) * c->tan_half * w / h, ny = (2.0 * (py + 0.5) / h - 1.0) * c->tan_half;
    double l = 0;
    for (int k = 0; k < 3; k++) {
        o[k] = c->eye[k];
        d[k] = c->f[k] + nx * c->r[k] + ny * c->u[k];
        l += d[k] * d[k];
    }
    l = sqrt(l);
    for (int k = 0; k < 3; k++)
        d[k] /= l;
}

/* The quad's tilt: a rotation about +X by theta (node_world). */
typedef struct tilt {
    double theta;
} tilt;

static int tilt_world(void *user, int node, double m[16])
{
    (void)node;
    const tilt *t = user;
    double c = cos(t->theta), s = sin(t->theta);
    memset(m, 0, 16 * sizeof *m);
    m[0] = 1;
    m[5] = c, m[6] = s;   /* column 1: the image of +Y */
    m[9] = -s, m[10] = c; /* column 2: the image of +Z */
    m[15] = 1;
    return 1;
}

/* ---- scenes ---- */

static int write_sky(const char *path, float value, int w, int h)
{
    bn_image_rgbf img = {w, h, malloc((size_t)w * h * 3 * sizeof(float))};
    if (!img.rgb)
        return 0;
    for (int i = 0; i < w * h * 3; i++)
        img.rgb[i] = value;
    bn_error err = {0};
    int ok = bn_exr_write_rgb(path, &img, BN_EXR_PIXEL_FLOAT, &err) == BN_OK;
    free(img.rgb);
    return ok;
}

/* One dynamic metal quad [-1, 1]^2 in z = 0 facing +Z. */
static int write_quad_level(const char *path, double roughness)
{
    rs_builder b;
    rs_init(&b);
    int m = rs_material(&b, 1, 1, 1, 1, roughness);
    float a[3] = {-1, -1, 0}, bb[3] = {1, -1, 0}, c[3] = {1, 1, 0}, d[3] = {-1, 1, 0};
    rs_node_add(&b, "quad", rs_quad(&b, a, bb, c, d, m), 0, 0, 0, 1);
    int ok = rs_write(&b, path);
    rs_free(&b);
    return ok;
}

static void test_furnace(void)
{
    char sky[1200], level[1200];
    snprintf(sky, sizeof sky, "%s/furnace_sky.exr", tmp_dir);
    const float S = 0.75f;
    CHECK(write_sky(sky, S, 64, 32));
    static const double rough[4] = {0.2, 0.5, 0.8, 1.0}, mus[3] = {1.0, 0.6, 0.25};
    for (int ri = 0; ri < 4; ri++) {
        snprintf(level, sizeof level, "%s/furnace_quad_%d.gltf", tmp_dir, ri);
        CHECK(write_quad_level(level, rough[ri]));
        bn_ref_scene_desc sd;
        bn_ref_scene_desc_defaults(&sd);
        sd.input = level;
        sd.sky = sky;
        sd.fresnel_one = 1;
        sd.threads = 2;
        bn_ref_scene *s = NULL;
        bn_error err = {0};
        bn_result r = bn_ref_scene_open(&sd, &s, &err);
        CHECK_MSG(r == BN_OK, "%s", err.msg);
        if (r != BN_OK)
            continue;
        for (int mi = 0; mi < 3; mi++) {
            tilt t = {acos(mus[mi])};
            /* the quad seen along -Z: x in [-1, 1], y in [-cos, cos]; keep inside by 10 % */
            ortho cam = {-0.9, 0.9, -0.9 * mus[mi], 0.9 * mus[mi], 5.0};
            bn_ref_frame_desc fd;
            bn_ref_frame_desc_defaults(&fd);
            fd.width = 32;
            fd.height = 32;
            fd.spp = 128;
            fd.seed = 1 + 3 * (uint64_t)ri + (uint64_t)mi; /* independent errors per case */
            fd.ray = ortho_ray;
            fd.ray_user = &cam;
            fd.node_world = tilt_world;
            fd.node_user = &t;
            bn_ref_image im;
            bn_ref_stats st;
            r = bn_ref_render(s, &fd, &im, &st, &err);
            CHECK_MSG(r == BN_OK, "%s", err.msg);
            if (r != BN_OK)
                continue;
            int n = im.width * im.height;
            double sum = 0, sum2 = 0;
            int metal = 0;
            for (int p = 0; p < n; p++) {
                double v = (im.rgba[4 * p] + im.rgba[4 * p + 1] + im.rgba[4 * p + 2]) / 3.0;
                sum += v;
                sum2 += v * v;
                metal += im.metal[p];
            }
            double mean = sum / n, sd_px = sqrt(fmax(0.0, sum2 / n - mean * mean)), se = sd_px / sqrt((double)n);
            double e;
            /* the project's tabulated GGX directional albedo: 8192 VNDF samples,
             * |error| <= 1.7e-4 (bn_brdf.h) */
            bn_ggx_dfg(mus[mi], rough[ri], 8192, &e, NULL, NULL);
            double rel = mean / (S * e) - 1.0;
            printf("furnace: roughness %.1f n.v %.2f: mean %.5f, sky x E = %.5f x %.5f = %.5f, rel %+.4f, "
                   "std. error %.4f\n",
                   rough[ri], mus[mi], mean, S, e, S * e, rel, se / (S * e));
            CHECK(metal == n);          /* every pixel sees the metal */
            CHECK(st.bad_samples == 0);
            /* the stated 1 %; the Monte Carlo standard error must be well below it
             * (<= 0.3 %: 1 % is then > 3 standard errors) for the comparison to mean anything */
            CHECK_MSG(fabs(rel) <= 0.01, "roughness %.1f n.v %.2f: %+.4f", rough[ri], mus[mi], rel);
            CHECK_MSG(se / (S * e) <= 0.003, "standard error %.4f", se / (S * e));
            if (ri == 3 && mi == 2)
                CHECK_MSG(mean / S < 0.9, "roughness 1 at n.v 0.25 keeps %.3f of the sky: single scattering loses energy",
                          mean / S);
            bn_ref_image_free(&im);
        }
        bn_ref_scene_close(s);
    }
}

/* A closed cube whose inner walls all emit Le = 1 with albedo rho = 0.5: the
 * radiance everywhere inside is Le / (1 - rho) = 2 (the enclosure's
 * furnace); the full mode path-traces it. */
static void test_full_furnace(void)
{
    char level[1200];
    snprintf(level, sizeof level, "%s/furnace_box.gltf", tmp_dir);
    rs_builder b;
    rs_init(&b);
    int m = rs_emissive(&b, 1, 1, 1, 1.0);
    b.mats[m].base[0] = b.mats[m].base[1] = b.mats[m].base[2] = 0.5;
    float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    rs_node_add(&b, "box", rs_box(&b, lo, hi, 1, 0, m), 0, 0, 0, 0);
    CHECK(rs_write(&b, level));
    rs_free(&b);
    bn_ref_scene_desc sd;
    bn_ref_scene_desc_defaults(&sd);
    sd.input = level;
    sd.threads = 2;
    bn_ref_scene *s = NULL;
    bn_error err = {0};
    bn_result r = bn_ref_scene_open(&sd, &s, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r != BN_OK)
        return;
    pinhole cam;
    double eye[3] = {0.2, -0.1, -0.5}, at[3] = {-0.3, 0.2, 1.0};
    pinhole_look(&cam, eye, at, 90.0);
    for (int full = 1; full >= 0; full--) {
        bn_ref_frame_desc fd;
        bn_ref_frame_desc_defaults(&fd);
        fd.width = 16;
        fd.height = 16;
        fd.spp = 128;
        fd.full = full;
        fd.max_depth = 32; /* truncation: rho^33 = 1e-10 of the radiance */
        fd.seed = 3 + (uint64_t)full;
        fd.ray = pinhole_ray;
        fd.ray_user = &cam;
        bn_ref_image im;
        r = bn_ref_render(s, &fd, &im, NULL, &err);
        CHECK_MSG(r == BN_OK, "%s", err.msg);
        if (r != BN_OK)
            continue;
        double sum = 0, sum2 = 0;
        int n = im.width * im.height;
        for (int p = 0; p < n; p++) {
            double v = (im.rgba[4 * p] + im.rgba[4 * p + 1] + im.rgba[4 * p + 2]) / 3.0;
            sum += v;
            sum2 += v * v;
        }
        double mean = sum / n, se = sqrt(fmax(0.0, sum2 / n - mean * mean) / n);
        printf("enclosure furnace, %s: mean %.5f (Le / (1 - rho) = 2), std. error %.5f\n",
               full ? "full path tracing" : "L_s of the bake's code (default VPL settings)", mean, se);
        if (full) {
            /* 1 %, with the standard error required below a third of it */
            CHECK_NEAR(mean, 2.0, 0.02);
            CHECK(se < 0.02 / 3);
        } else {
            /* the bake's VPLs lose what the geometry-term clamp (1 % of the
             * diagonal) cuts in the corners: measured 1.3 % low; 3 % */
            CHECK_NEAR(mean, 2.0, 0.06);
            CHECK(mean < 2.0 + 3 * se);
        }
        bn_ref_image_free(&im);
    }
    bn_ref_scene_close(s);
}

/* ---- the baked room ---- */

static int bake_room(const char *level, const char *baked)
{
    rs_builder b;
    rs_init(&b);
    double c[3] = {0.25, 0.15, 0.2};
    rs_cornell(&b, 1.0, c, 0.45, 0.3, -1, NULL);
    int ok = rs_write(&b, level);
    rs_free(&b);
    if (!ok)
        return 0;
    bn_bake_desc d;
    bn_bake_desc_defaults(&d);
    d.input = level;
    d.output = baked;
    d.data_dir = BN_TEST_DATA_DIR;
    const char *metal[1] = {"4=Ag"}; /* the sphere's material (rs_cornell: white, red, green, light, metal) */
    d.metal = metal;
    d.metal_count = 1;
    d.probe_size = 16;
    d.probe_spp = 1;
    d.vpl_paths = 2000;
    d.vpl_bake = 256;
    d.threads = 2;
    bn_error err = {0};
    bn_result r = bn_bake(&d, NULL, &err);
    if (r != BN_OK)
        fprintf(stderr, "bake: %s\n", err.msg);
    return r == BN_OK;
}

static bn_result render_room(bn_ref_scene *s, pinhole *cam, int w, int spp, uint64_t seed, int metal_only, int full,
                             bn_ref_image *im)
{
    bn_ref_frame_desc fd;
    bn_ref_frame_desc_defaults(&fd);
    fd.width = w;
    fd.height = w;
    fd.spp = spp;
    fd.seed = seed;
    fd.metal_only = metal_only;
    fd.full = full;
    fd.ray = pinhole_ray;
    fd.ray_user = cam;
    bn_error err = {0};
    bn_result r = bn_ref_render(s, &fd, im, NULL, &err);
    if (r != BN_OK)
        fprintf(stderr, "render: %s\n", err.msg);
    return r;
}

static double rmse_metal(const bn_ref_image *a, const bn_ref_image *truth)
{
    double acc = 0;
    int n = 0;
    for (int p = 0; p < a->width * a->height; p++) {
        if (!truth->metal[p])
            continue;
        for (int k = 0; k < 3; k++) {
            double d = a->rgba[4 * p + k] - truth->rgba[4 * p + k];
            acc += d * d;
        }
        n += 3;
    }
    return n ? sqrt(acc / n) : NAN;
}

static void test_room(void)
{
    char level[1200], baked[1200];
    snprintf(level, sizeof level, "%s/ref_room.gltf", tmp_dir);
    snprintf(baked, sizeof baked, "%s/ref_room_baked/room.gltf", tmp_dir);
    CHECK(bake_room(level, baked));
    bn_ref_scene_desc sd;
    bn_ref_scene_desc_defaults(&sd);
    sd.input = baked;
    sd.data_dir = BN_TEST_DATA_DIR;
    sd.threads = 2;
    bn_ref_scene *s = NULL, *s1 = NULL;
    bn_error err = {0};
    bn_result r = bn_ref_scene_open(&sd, &s, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r != BN_OK)
        return;
    bn_ref_scene_info info;
    bn_ref_scene_get_info(s, &info);
    CHECK(info.bake_settings == 1);
    CHECK(info.metal_materials == 1 && info.spectral_metals == 1);
    CHECK(info.vpls > 0 && info.vpls <= 256);
    CHECK(bn_ref_scene_first_metal_node(s) >= 0);

    pinhole cam;
    double eye[3] = {0.25, 0.35, -0.7}, at[3] = {0.25, 0.15, 0.2};
    pinhole_look(&cam, eye, at, 50.0);

    /* convergence: RMSE over the metal pixels against 512 spp */
    const int W = 20, T = 2048;
    bn_ref_image truth, im;
    CHECK(render_room(s, &cam, W, T, 1000, 1, 0, &truth) == BN_OK);
    int np = 0;
    for (int p = 0; p < W * W; p++)
        np += truth.metal[p];
    printf("convergence: %d metal pixels of %d\n", np, W * W);
    CHECK(np >= 100);
    static const int spps[4] = {4, 16, 64, 256};
    double lx[4], ly[4];
    for (int i = 0; i < 4; i++) {
        /* the MSE of two independent renders per count */
        double mse = 0;
        for (int rep = 0; rep < 2; rep++) {
            CHECK(render_room(s, &cam, W, spps[i], 7 + (uint64_t)(2 * i + rep), 1, 0, &im) == BN_OK);
            double e = rmse_metal(&im, &truth);
            mse += 0.5 * e * e;
            bn_ref_image_free(&im);
        }
        /* the truth's own noise adds sigma^2 / T to every MSE: take it out
         * (MSE(N) = sigma^2 (1/N + 1/T) for an unbiased estimator) */
        double e = sqrt(mse), ec = e * sqrt((double)T / (T + spps[i]));
        lx[i] = log((double)spps[i]);
        ly[i] = log(ec);
        printf("convergence: %3d spp: RMSE %.5f (truth noise removed: %.5f)\n", spps[i], e, ec);
    }
    double mx = 0, my = 0, sxy = 0, sxx = 0;
    for (int i = 0; i < 4; i++)
        mx += lx[i] / 4, my += ly[i] / 4;
    for (int i = 0; i < 4; i++) {
        sxy += (lx[i] - mx) * (ly[i] - my);
        sxx += (lx[i] - mx) * (lx[i] - mx);
    }
    double slope = sxy / sxx;
    printf("convergence: slope of log RMSE over log spp %.3f (1/sqrt(spp): -0.5)\n", slope);
    /* tolerance 0.1: the RMSE of a few hundred pixels is itself a noisy
     * estimate (the L_s evaluations have heavy tails); eight other seed sets
     * gave slopes from -0.519 to -0.461 (mean -0.49), so 0.1 is > 3 times
     * the spread while a wrong rate (a bias, 1/spp, correlated samples) fails */
    CHECK_MSG(fabs(slope + 0.5) <= 0.1, "slope %.3f", slope);

    /* determinism: the same seed, 1 and 2 threads: the same bytes; another seed differs */
    sd.threads = 1;
    r = bn_ref_scene_open(&sd, &s1, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    bn_ref_image a, b2, c;
    memset(&a, 0, sizeof a), memset(&b2, 0, sizeof b2), memset(&c, 0, sizeof c);
    if (r == BN_OK) {
        CHECK(render_room(s, &cam, 12, 4, 5, 0, 0, &a) == BN_OK);
        CHECK(render_room(s1, &cam, 12, 4, 5, 0, 0, &b2) == BN_OK);
        CHECK(render_room(s, &cam, 12, 4, 6, 0, 0, &c) == BN_OK);
        if (a.rgba && b2.rgba && c.rgba) {
            CHECK(memcmp(a.rgba, b2.rgba, 12 * 12 * 4 * sizeof(float)) == 0);
            CHECK(memcmp(a.object, b2.object, 12 * 12 * sizeof(int32_t)) == 0);
            CHECK(memcmp(a.rgba, c.rgba, 12 * 12 * 4 * sizeof(float)) != 0);
        }
    }

    /* full mode in the room: finite, and darker where the dynamic sphere
     * shadows the static scene (the bake does not know it) is allowed */
    bn_ref_image fa, fb;
    pinhole wide;
    double weye[3] = {0.0, 0.2, -0.95}, wat[3] = {0.0, -0.1, 0.5};
    pinhole_look(&wide, weye, wat, 80.0);
    CHECK(render_room(s, &wide, 12, 16, 9, 0, 0, &fa) == BN_OK);
    CHECK(render_room(s, &wide, 12, 16, 9, 0, 1, &fb) == BN_OK);
    if (fa.rgba && fb.rgba) {
        int bad = 0, lit = 0;
        for (int p = 0; p < 144; p++)
            for (int k = 0; k < 3; k++) {
                bad += !isfinite(fb.rgba[4 * p + k]) || !isfinite(fa.rgba[4 * p + k]) || fb.rgba[4 * p + k] < 0;
                lit += fb.rgba[4 * p + k] > 0;
            }
        CHECK(bad == 0);
        CHECK(lit > 3 * 100);
    }
    bn_ref_image_free(&fa);
    bn_ref_image_free(&fb);
    bn_ref_image_free(&a);
    bn_ref_image_free(&b2);
    bn_ref_image_free(&c);
    bn_ref_image_free(&truth);

    /* guards */
    bn_ref_frame_desc fd;
    bn_ref_frame_desc_defaults(&fd);
    fd.width = 4;
    fd.height = 4;
    CHECK(bn_ref_render(s, &fd, &im, NULL, &err) == BN_ERR_INVALID_ARG); /* no ray */
    fd.ray = pinhole_ray;
    fd.ray_user = &cam;
    fd.spp = -1;
    CHECK(bn_ref_render(s, &fd, &im, NULL, &err) == BN_ERR_INVALID_ARG);
    fd.spp = 1;
    fd.width = 0;
    CHECK(bn_ref_render(s, &fd, &im, NULL, &err) == BN_ERR_INVALID_ARG);
    fd.width = 4;
    fd.znear = NAN;
    CHECK(bn_ref_render(s, &fd, &im, NULL, &err) == BN_ERR_INVALID_ARG);
    bn_ref_scene_close(s1);
    bn_ref_scene_close(s);

    sd.input = "/nonexistent/level.gltf";
    CHECK(bn_ref_scene_open(&sd, &s, &err) == BN_ERR_IO && s == NULL);
    CHECK(bn_ref_scene_open(NULL, &s, &err) == BN_ERR_INVALID_ARG);
}

int main(void)
{
    snprintf(tmp_dir, sizeof tmp_dir, "%s", BN_TEST_TMP_DIR);
    mkdir(tmp_dir, 0755);
    test_furnace();
    test_full_furnace();
    test_room();
    return bn_test_report("test_reference");
}
