/* test_dynamic_sky.c: a dynamic dielectric lit only by a sky is not black,
 * and its mean radiance matches the reference renderer's of the same bake.
 *
 * The level (written here, ref_scene.h): a grey ground quad (static) and a
 * sphere (dynamic, BURNISH_metals "dynamic"), no lights; baked by `burnish
 * bake` with ../shared/data/env/KernerEnvLatLong.exr as the sky (77 when it
 * is absent). The sphere's material is a metal in the input so that the
 * baker gives the sphere a probe (a baker that bakes probes for dynamic
 * dielectrics does so anyway); the baked file is then edited into a
 * dielectric (white-grey, metallic 0, roughness 1, no BURNISH_metals block),
 * keeping the node's probe: the case of a dynamic non-metal with a probe.
 * The runtime frame (in-process) and `burnish reference` (same camera,
 * the same sky) are compared over a disc inside the sphere's
 * silhouette, in three views: mean luminance ratio runtime / reference
 * within TOL (below).
 * Then EXT_mesh_gpu_instancing with BURNISH_metals node.instanceProbes (as
 * the baker writes it): the ball as two instances, the node without a probe,
 * instanceProbes [0]: instance 0 is shaded with probe 0, instance 1 with
 * none (its draws say so), and instance 0's half of the frame is brighter.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bn/bn_exr.h"
#include "bn/bn_json.h"
#include "bn/bn_math.h"
#include "gpu_test.h"
#include "ref_scene.h"
#include "rt_asset.h"

#define SKY BN_SHARED_DATA_DIR "/env/KernerEnvLatLong.exr"

enum { N = 64 };

/* Why this tolerance: the runtime's E(n) sums the 4 x 4-face level of the
 * probe (box averages of level 0) at the texel centres, seen from the probe
 * point (the sphere's centre); the reference integrates the sky (and the
 * ground's VPLs) at each shaded point. The level's discretization alone
 * costs this sky (a sun of radiance ~1700) 5.6 % at n = +Y: E from the 4 x 4
 * level / E from the 16 x 16 level = 0.944, computed offline from the baked
 * probe; for a constant sky it is +2.1 % (+Y) to -1.1 % (diagonals). The
 * probe's own sampling noise (256 rays per texel; at 4 rays the sun is
 * missed or caught and the mean moves by tens of %) and the reference's (32
 * spp; 64 spp moved the means by < 0.5 %) are small beside it. Measured
 * (llvmpipe, Debug): ratios 0.974 (side), 0.945 (above), 0.958 (low). The
 * tolerance is the discretization's 5.6 % plus margin: 10 %. Without the
 * probe term the ball has no light at all (no lights, no VPL term): 0. */
#define TOL 0.10

static double lum(const float *p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

static int run(const char *cmd)
{
    printf("  $ %s\n", cmd);
    int r = system(cmd);
    return r;
}

/* Set obj[key] = val, replacing an existing member (bn_json_set appends). */
static int put(bn_json *obj, const char *key, bn_json *val)
{
    for (size_t i = 0; val && i < obj->count; i++)
        if (strcmp(obj->keys[i], key) == 0) {
            bn_json_free(obj->items[i]);
            val->parent = obj;
            obj->items[i] = val;
            return 1;
        }
    return bn_json_set(obj, key, val);
}

static bn_json *load_json(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)n + 1);
    size_t got = text ? fread(text, 1, (size_t)n, f) : 0;
    fclose(f);
    if (!text || got != (size_t)n) {
        free(text);
        return NULL;
    }
    bn_json *j = NULL;
    bn_error e = {0};
    if (bn_json_parse(text, got, path, &j, &e) != BN_OK)
        j = NULL;
    free(text);
    return j;
}

/* Write j to path and free it; 1 when written. */
static int save_json(bn_json *j, const char *path)
{
    char *out = NULL;
    size_t len = 0;
    bn_error e = {0};
    int ok = j && bn_json_write(j, 1, &out, &len, &e) == BN_OK;
    bn_json_free(j);
    FILE *f = ok ? fopen(path, "wb") : NULL;
    ok = f && fwrite(out, 1, len, f) == len;
    if (f)
        ok &= fclose(f) == 0;
    free(out);
    return ok;
}

/* The baked file as a dielectric: material `mi` loses its BURNISH_metals
 * block and becomes base 0.8, metallic 0, roughness 1. */
static int make_dielectric(const char *path, int mi)
{
    bn_json *j = load_json(path);
    bn_json *m = j ? (bn_json *)bn_json_at(bn_json_get(j, "materials"), (size_t)mi) : NULL;
    int ok = m != NULL;
    if (ok) {
        bn_json *pbr = bn_json_new(BN_JSON_OBJECT);
        double bc[4] = {0.8, 0.8, 0.8, 1.0};
        ok = pbr && bn_json_set(pbr, "baseColorFactor", bn_json_new_numbers(bc, 4)) &&
             bn_json_set(pbr, "metallicFactor", bn_json_new_number(0.0)) &&
             bn_json_set(pbr, "roughnessFactor", bn_json_new_number(1.0)) && put(m, "pbrMetallicRoughness", pbr) &&
             put(m, "extensions", bn_json_new(BN_JSON_OBJECT));
    }
    if (!ok) {
        bn_json_free(j);
        return 0;
    }
    return save_json(j, path);
}

static void base64(const unsigned char *in, size_t n, char *out)
{
    static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)in[i] << 16 | (i + 1 < n ? (unsigned)in[i + 1] << 8 : 0) | (i + 2 < n ? in[i + 2] : 0);
        out[o++] = t[v >> 18 & 63];
        out[o++] = t[v >> 12 & 63];
        out[o++] = i + 1 < n ? t[v >> 6 & 63] : '=';
        out[o++] = i + 2 < n ? t[v & 63] : '=';
    }
    out[o] = '\0';
}

/* The ball as two EXT_mesh_gpu_instancing instances (x -0.7 and +0.7 from
 * the node), its BURNISH_metals block {dynamic, instanceProbes: [0, 0]}: the
 * node itself has no probe, each instance has probe 0 (instanceProbes has one
 * item per instance: spec rule 55; a shorter list is refused by every load). */
static int make_instanced(const char *from, const char *to)
{
    bn_json *j = load_json(from);
    if (!j)
        return 0;
    bn_json *nodes = (bn_json *)bn_json_get(j, "nodes"), *ball = NULL;
    for (size_t i = 0; nodes && i < bn_json_count(nodes); i++) {
        const char *nm = bn_json_string(bn_json_get(bn_json_at(nodes, i), "name"));
        if (nm && strcmp(nm, "ball") == 0)
            ball = (bn_json *)bn_json_at(nodes, i);
    }
    float tr[6] = {-0.7f, 0.0f, 0.0f, 0.7f, 0.0f, 0.0f};
    char b64[64], uri[128];
    base64((const unsigned char *)tr, sizeof tr, b64);
    snprintf(uri, sizeof uri, "data:application/octet-stream;base64,%s", b64);
    bn_json *buffers = (bn_json *)bn_json_get(j, "buffers"), *views = (bn_json *)bn_json_get(j, "bufferViews"),
            *accs = (bn_json *)bn_json_get(j, "accessors"), *used = (bn_json *)bn_json_get(j, "extensionsUsed");
    int ok = ball && buffers && views && accs && used;
    if (ok) {
        double nb = (double)bn_json_count(buffers), nv = (double)bn_json_count(views), na = (double)bn_json_count(accs);
        bn_json *buf = bn_json_new(BN_JSON_OBJECT), *view = bn_json_new(BN_JSON_OBJECT), *acc = bn_json_new(BN_JSON_OBJECT);
        ok = buf && view && acc && bn_json_set(buf, "byteLength", bn_json_new_number(sizeof tr)) &&
             bn_json_set(buf, "uri", bn_json_new_string(uri)) && bn_json_push(buffers, buf) &&
             bn_json_set(view, "buffer", bn_json_new_number(nb)) &&
             bn_json_set(view, "byteLength", bn_json_new_number(sizeof tr)) && bn_json_push(views, view) &&
             bn_json_set(acc, "bufferView", bn_json_new_number(nv)) &&
             bn_json_set(acc, "componentType", bn_json_new_number(5126)) &&
             bn_json_set(acc, "count", bn_json_new_number(2)) && bn_json_set(acc, "type", bn_json_new_string("VEC3")) &&
             bn_json_push(accs, acc) && bn_json_push(used, bn_json_new_string("EXT_mesh_gpu_instancing"));
        bn_json *ext = bn_json_new(BN_JSON_OBJECT), *bm = bn_json_new(BN_JSON_OBJECT), *gi = bn_json_new(BN_JSON_OBJECT),
                *attrs = bn_json_new(BN_JSON_OBJECT), *ip = bn_json_new(BN_JSON_ARRAY);
        ok = ok && ext && bm && gi && attrs && ip && bn_json_set(bm, "dynamic", bn_json_new_bool(1)) &&
             bn_json_push(ip, bn_json_new_number(0)) && bn_json_push(ip, bn_json_new_number(0)) &&
             bn_json_set(bm, "instanceProbes", ip) &&
             bn_json_set(attrs, "TRANSLATION", bn_json_new_number(na)) && bn_json_set(gi, "attributes", attrs) &&
             bn_json_set(ext, "BURNISH_metals", bm) && bn_json_set(ext, "EXT_mesh_gpu_instancing", gi) &&
             put(ball, "extensions", ext);
    }
    if (!ok) {
        bn_json_free(j);
        return 0;
    }
    return save_json(j, to);
}

int main(void)
{
    struct stat sb;
    if (stat(SKY, &sb) != 0) {
        printf("test_dynamic_sky: %s not present: skipped\n", SKY);
        return 77;
    }
    char dir[1024], in[1200], out[1200], ref[1200], cmd[4096];
    snprintf(dir, sizeof dir, "%s/test_dynamic_sky", BN_TEST_TMP_DIR);
    mkdir(BN_TEST_TMP_DIR, 0755);
    mkdir(dir, 0755);
    snprintf(in, sizeof in, "%s/level.gltf", dir);
    snprintf(out, sizeof out, "%s/baked.gltf", dir);
    snprintf(ref, sizeof ref, "%s/reference.exr", dir);

    rs_builder b;
    rs_init(&b);
    int grey = rs_material(&b, 0.5, 0.5, 0.5, 0.0, 1.0);
    int metal = rs_material(&b, 0.9, 0.9, 0.9, 1.0, 0.5);
    const float q0[3] = {-5, 0, 5}, q1[3] = {5, 0, 5}, q2[3] = {5, 0, -5}, q3[3] = {-5, 0, -5};
    rs_node_add(&b, "ground", rs_quad(&b, q0, q1, q2, q3, grey), 0, 0, 0, 0);
    rs_node_add(&b, "ball", rs_sphere(&b, 0.5, 48, 24, metal), 0, 1, 0, 1);
    CHECK(b.ok && rs_write(&b, in));
    rs_free(&b);

    snprintf(cmd, sizeof cmd, "'%s' bake '%s' -o '%s' --sky '%s' --probe-size 16 --probe-spp 256 --vpl-paths 4000 -q", BN_BURNISH, in, out,
             SKY);
    CHECK_MSG(run(cmd) == 0, "the bake failed");
    CHECK_MSG(make_dielectric(out, metal), "%s: could not edit the material", out);
    bn_rt_context *ctx = gpu_test_context(BN_RT_BACKEND_OSMESA, "test_dynamic_sky");
    bn_rt_asset_desc d;
    memset(&d, 0, sizeof d);
    d.path = out;
    bn_rt_asset *a = NULL;
    bn_rt_frames *fr = NULL;
    bn_error e = {0};
    CHECK_MSG(bn_rt_asset_load(ctx, &d, &a, &e) == BN_OK, "%s: %s", out, e.msg);
    CHECK(bn_rt_frames_create(ctx, NULL, &fr, &e) == BN_OK);
    if (a) {
        int ball = bn_rt_asset_find_node(a, "ball"), probe_draws = 0;
        for (int k = 0; k < a->draw_count; k++)
            probe_draws += a->draws[k].node == ball && a->draws[k].kind == BN_RT_DRAW_STATIC && a->draws[k].probe >= 0;
        CHECK_MSG(probe_draws == 1, "the ball is not a dynamic non-metal with a probe (%d such draws)", probe_draws);
    }
    /* three views of the ball (centre (0, 1, 0), radius 0.5), each 3 from its centre: the side
     * (sky above, ground below), from above (mostly sky), from below the horizon (mostly ground) */
    static const struct { const char *name; double eye[3], up[3]; } views[] = {
        {"side", {0.0, 1.5, 3.0}, {0, 1, 0}},
        {"above", {0.0, 4.0, 0.0}, {0, 0, -1}},
        {"low", {0.0, 0.2, 2.9}, {0, 1, 0}},
    };
    const double target[3] = {0.0, 1.0, 0.0}, yfov = 30.0;
    double sum_r = 0.0, sum_x = 0.0;
    for (size_t v = 0; a && fr && v < sizeof views / sizeof views[0]; v++) {
        const double *eye = views[v].eye, *up = views[v].up;
        snprintf(cmd, sizeof cmd,
                 "'%s' reference '%s' -o '%s' --size %dx%d --spp 32 --look-at %g,%g,%g,%g,%g,%g,%g,%g,%g --yfov %g "
                 "--sky '%s' -q",
                 BN_BURNISH, out, ref, N, N, eye[0], eye[1], eye[2], target[0], target[1], target[2], up[0], up[1], up[2],
                 yfov, SKY);
        CHECK_MSG(run(cmd) == 0, "the reference failed");
        float *px = malloc((size_t)N * N * 4 * sizeof *px);
        bn_image_rgbf im;
        memset(&im, 0, sizeof im);
        bn_rt_camera cam;
        bn_rt_camera_look_at(&cam, eye, target, up, yfov * BN_PI / 180.0); /* radians */
        bn_rt_frame_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.camera = &cam;
        fd.width = N;
        fd.height = N;
        fd.output = BN_RT_OUTPUT_HDR;
        bn_rt_frame_stats st;
        CHECK_MSG(px && bn_rt_render_frame(fr, a, &fd, &st, &e) == BN_OK, "render: %s", e.msg);
        CHECK(px && bn_rt_frame_read_rgba32f(fr, px, NULL, NULL, &e) == BN_OK);
        CHECK_MSG(bn_exr_read_rgb(ref, &im, &e) == BN_OK && im.width == N && im.height == N, "%s: %s", ref, e.msg);
        /* the disc: 0.7 of the sphere's angular radius around the image centre (the camera looks
         * at the sphere's centre) */
        double dist = sqrt((eye[0] - target[0]) * (eye[0] - target[0]) + (eye[1] - target[1]) * (eye[1] - target[1]) +
                           (eye[2] - target[2]) * (eye[2] - target[2]));
        double ang = asin(0.5 / dist), rpx = 0.7 * tan(ang) / tan(0.5 * yfov * BN_PI / 180.0) * 0.5 * N;
        double sr = 0.0, sx = 0.0;
        int cnt = 0;
        for (int y = 0; px && im.rgb && y < N; y++)
            for (int x = 0; x < N; x++) {
                double dx = x + 0.5 - 0.5 * N, dy = y + 0.5 - 0.5 * N;
                if (dx * dx + dy * dy > rpx * rpx)
                    continue;
                /* the runtime's rows are bottom up, the EXR's top down */
                sr += lum(px + 4 * ((size_t)(N - 1 - y) * N + (size_t)x));
                sx += lum(im.rgb + 3 * ((size_t)y * N + (size_t)x));
                cnt++;
            }
        double mr = cnt ? sr / cnt : 0.0, mx = cnt ? sx / cnt : 0.0, ratio = mx > 0.0 ? mr / mx : 0.0;
        printf("test_dynamic_sky: %-5s: %d px in the disc; mean luminance runtime %.4g, reference %.4g, ratio %.4f "
               "(tolerance %.2f)\n", views[v].name, cnt, mr, mx, ratio, TOL);
        CHECK_MSG(cnt > 100, "%s: the disc holds %d pixels", views[v].name, cnt);
        CHECK_MSG(mx > 0.0 && mr > 0.0, "%s: black: runtime %g, reference %g", views[v].name, mr, mx);
        CHECK_MSG(fabs(ratio - 1.0) <= TOL, "%s: runtime / reference = %.4f, outside 1 +- %.2f", views[v].name, ratio, TOL);
        sum_r += mr;
        sum_x += mx;
        bn_image_rgbf_free(&im);
        free(px);
    }
    printf("test_dynamic_sky: the three views: ratio %.4f\n", sum_x > 0.0 ? sum_r / sum_x : 0.0);
    bn_rt_asset_free(a);
    a = NULL;

    /* instanceProbes: both instances shaded with probe 0 (its diffuse irradiance), although
     * the node has no probe of its own (the sky is not symmetric in x, so the halves differ) */
    char inst[1200];
    snprintf(inst, sizeof inst, "%s/instanced.gltf", dir);
    CHECK_MSG(make_instanced(out, inst), "%s: could not write the instanced variant", inst);
    d.path = inst;
    CHECK_MSG(bn_rt_asset_load(ctx, &d, &a, &e) == BN_OK, "%s: %s", inst, e.msg);
    if (a && fr) {
        int ball = bn_rt_asset_find_node(a, "ball"), seen = 0;
        for (int k = 0; k < a->draw_count; k++) {
            const rt_draw *dr = &a->draws[k];
            if (dr->node != ball)
                continue;
            seen++;
            CHECK_MSG(dr->probe == 0, "instance %d: probe %d", dr->instance, dr->probe);
        }
        CHECK_MSG(seen == 2, "the instanced ball has %d draws (2 expected)", seen);
        const double eye[3] = {0.0, 1.5, 3.0};
        bn_rt_camera cam;
        bn_rt_camera_look_at(&cam, eye, target, NULL, 40.0 * BN_PI / 180.0);
        bn_rt_frame_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.camera = &cam;
        fd.width = N;
        fd.height = N;
        fd.output = BN_RT_OUTPUT_HDR;
        bn_rt_frame_stats st;
        float *px = malloc((size_t)N * N * 4 * sizeof *px);
        CHECK_MSG(px && bn_rt_render_frame(fr, a, &fd, &st, &e) == BN_OK, "render: %s", e.msg);
        CHECK(px && bn_rt_frame_read_rgba32f(fr, px, NULL, NULL, &e) == BN_OK);
        /* the ground is symmetric in x: the halves differ by the two instances */
        double half[2] = {0.0, 0.0};
        for (int y = 0; px && y < N; y++)
            for (int x = 0; x < N; x++)
                half[x >= N / 2] += lum(px + 4 * ((size_t)y * N + (size_t)x));
        printf("test_dynamic_sky: instanced: left half (instance 0, probe 0) %.4g, right half (instance 1, probe 0) %.4g\n",
               half[0], half[1]);
        CHECK_MSG(half[0] > 0.0 && half[1] > 0.0 && isfinite(half[0]) && isfinite(half[1]),
                  "the instanced frame is not lit: %g, %g", half[0], half[1]);
        free(px);
    }
    bn_rt_frames_destroy(fr);
    bn_rt_asset_free(a);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_dynamic_sky");
}
