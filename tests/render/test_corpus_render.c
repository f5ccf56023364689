/* test_corpus_render.c: the runtime on third-party assets of the corpus
 * (../shared/data/corpus; exit 77 when it is absent), each check able to
 * fail when the feature is ignored:
 *
 *  - TextureTransformTest: a fixed camera; in each of the three offset quads
 *    (read back inside its projected rectangle) the colour of the offset
 *    quadrant (green U, blue V, cyan UV) and no yellow "not applied"
 *    quadrant; the same frame with every transform set to the identity (on
 *    the loaded asset) shows yellow there instead, and differs on the
 *    rotation, scale and "all" quads.
 *  - SimpleInstancing: one draw per instance (the frame's draw count is the
 *    sum of instance counts x primitives), and several instances cover
 *    pixels (occlusion queries).
 *  - SimpleSkin, AnimatedMorphCube, RiggedFigure: two --time values give
 *    different frames (the skinned mesh node itself is not animated: only the
 *    pose moves it); at time 0 SimpleSkin's and AnimatedMorphCube's frame
 *    equals the default pose (the node drawn as static).
 *  - the per-frame cost is printed: the frame (render + glFinish) and the
 *    pose alone (CPU posing and the vertex buffer update), medians of 9.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bn/bn_math.h"
#include "bn/bn_timer.h"
#include "gpu_test.h"
#include "rt_asset.h"

#define CORPUS BN_SHARED_DATA_DIR "/corpus"

enum { W = 256, H = 256 };

typedef struct warns {
    int count[BN_RT_WARN_COUNT];
} warns;

static void on_warn(void *user, bn_rt_warning code, const char *msg)
{
    warns *w = user;
    if ((int)code >= 0 && code < BN_RT_WARN_COUNT)
        w->count[code]++;
    printf("  warning: %s\n", msg);
}

static bn_rt_asset *load(bn_rt_context *ctx, const char *rel, warns *w)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", CORPUS, rel);
    memset(w, 0, sizeof *w);
    bn_rt_asset_desc d;
    memset(&d, 0, sizeof d);
    d.path = path;
    d.warn = on_warn;
    d.warn_user = w;
    bn_rt_asset *a = NULL;
    bn_error e = {0};
    bn_result r = bn_rt_asset_load(ctx, &d, &a, &e);
    CHECK_MSG(r == BN_OK, "%s: %s", path, e.msg);
    return r == BN_OK ? a : NULL;
}

/* A camera at eye looking at target, yfov radians, or framing the asset
 * (eye NULL: from +Z, 0.9 of the frame). */
static void camera(const bn_rt_asset *a, const double *eye, const double *target, double yfov, bn_rt_camera *cam)
{
    if (eye) {
        bn_rt_camera_look_at(cam, eye, target, NULL, yfov);
        return;
    }
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    double c[3], e[3];
    for (int k = 0; k < 3; k++)
        c[k] = 0.5 * (info.bounds_min[k] + info.bounds_max[k]);
    memcpy(e, c, sizeof e);
    e[1] += 0.3;
    e[2] += 1.0;
    bn_rt_camera_look_at(cam, e, c, NULL, 0.0);
    bn_rt_camera_frame_bounds(cam, info.bounds_min, info.bounds_max, 0.9, 1.0);
}

/* One HDR frame (W x H RGBA32F, rows bottom up) at time t; NULL on failure. */
static float *frame(bn_rt_frames *fr, const bn_rt_asset *a, const bn_rt_camera *cam, double t, int count_samples,
                    bn_rt_frame_stats *st)
{
    bn_rt_frame_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.camera = cam;
    fd.width = W;
    fd.height = H;
    fd.headlight = 3.0;
    fd.time = t;
    fd.count_samples = count_samples;
    fd.output = BN_RT_OUTPUT_HDR;
    bn_rt_frame_stats s0;
    bn_error e = {0};
    bn_result r = bn_rt_render_frame(fr, a, &fd, st ? st : &s0, &e);
    CHECK_MSG(r == BN_OK, "render: %s", e.msg);
    if (r != BN_OK)
        return NULL;
    float *px = malloc((size_t)W * H * 4 * sizeof *px);
    if (!px || bn_rt_frame_read_rgba32f(fr, px, NULL, NULL, &e) != BN_OK) {
        CHECK_MSG(0, "read: %s", e.msg);
        free(px);
        return NULL;
    }
    return px;
}

/* Largest absolute difference of two frames' rgb, and how many pixels
 * differ by more than tol. */
static double frame_diff(const float *a, const float *b, double tol, int *count)
{
    double m = 0.0;
    *count = 0;
    for (size_t i = 0; i < (size_t)W * H; i++) {
        double d = 0.0;
        for (int c = 0; c < 3; c++)
            d = fmax(d, fabs((double)a[4 * i + (size_t)c] - (double)b[4 * i + (size_t)c]));
        m = fmax(m, d);
        *count += d > tol;
    }
    return m;
}

/* ---- TextureTransformTest ---- */

enum { C_YELLOW, C_GREEN, C_BLUE, C_CYAN, C_COUNT };
static const char *const colour_names[C_COUNT] = {"yellow", "green", "blue", "cyan"};

/* UV.png's quadrant colours (linear, lit): one channel pair bright and the
 * rest below a quarter of it. */
static int classify(const float *p)
{
    double r = p[0], g = p[1], b = p[2];
    if (r > 0.05 && g > 0.05 && b < 0.25 * fmin(r, g) && fabs(r - g) < 0.35 * fmax(r, g))
        return C_YELLOW;
    if (g > 0.05 && b > 0.05 && r < 0.25 * fmin(g, b))
        return C_CYAN;
    if (g > 0.05 && r < 0.25 * g && b < 0.25 * g)
        return C_GREEN;
    if (b > 0.05 && r < 0.25 * b && g < 0.25 * b)
        return C_BLUE;
    return -1;
}

/* The pixel rectangle (inset by 15 % of its size) of node `node`'s first
 * primitive's bounds, projected with the camera (the quads face +Z). */
static void node_rect(const bn_rt_asset *a, int node, const bn_rt_camera *cam, int rect[4])
{
    double w[16], vp[16], view[16], proj[16];
    bn_rt_asset_node_world(a, node, 0.0, w, NULL);
    bn_rt_camera_view_matrix(cam, view);
    bn_rt_camera_proj_matrix(cam, 1.0, proj);
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += proj[k * 4 + r] * view[c * 4 + k];
            vp[c * 4 + r] = s;
        }
    const rt_prim *P = &a->prims[a->meshes[a->nodes[node].mesh].first];
    double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
    for (int c = 0; c < 4; c++) {
        double o[3] = {c & 1 ? P->bmax[0] : P->bmin[0], c & 2 ? P->bmax[1] : P->bmin[1], P->bmin[2]}, q[3], h[4];
        for (int k = 0; k < 3; k++)
            q[k] = w[k] * o[0] + w[4 + k] * o[1] + w[8 + k] * o[2] + w[12 + k];
        for (int k = 0; k < 4; k++)
            h[k] = vp[k] * q[0] + vp[4 + k] * q[1] + vp[8 + k] * q[2] + vp[12 + k];
        double px = 0.5 * W * (1.0 + h[0] / h[3]), py = 0.5 * H * (1.0 + h[1] / h[3]);
        x0 = fmin(x0, px), x1 = fmax(x1, px), y0 = fmin(y0, py), y1 = fmax(y1, py);
    }
    double ix = 0.15 * (x1 - x0), iy = 0.15 * (y1 - y0);
    rect[0] = (int)(x0 + ix), rect[1] = (int)(y0 + iy), rect[2] = (int)(x1 - ix), rect[3] = (int)(y1 - iy);
    for (int k = 0; k < 4; k++)
        rect[k] = rect[k] < 0 ? 0 : (rect[k] >= W ? W - 1 : rect[k]);
}

static void count_colours(const float *px, const int rect[4], int counts[C_COUNT], int *total)
{
    memset(counts, 0, C_COUNT * sizeof *counts);
    *total = 0;
    for (int y = rect[1]; y <= rect[3]; y++)
        for (int x = rect[0]; x <= rect[2]; x++) {
            int c = classify(px + 4 * ((size_t)y * W + (size_t)x));
            if (c >= 0)
                counts[c]++;
            (*total)++;
        }
}

static int rect_diff(const float *a, const float *b, const int rect[4])
{
    int n = 0;
    for (int y = rect[1]; y <= rect[3]; y++)
        for (int x = rect[0]; x <= rect[2]; x++) {
            size_t i = 4 * ((size_t)y * W + (size_t)x);
            double d = 0.0;
            for (int c = 0; c < 3; c++)
                d = fmax(d, fabs((double)a[i + (size_t)c] - (double)b[i + (size_t)c]));
            n += d > 0.05;
        }
    return n;
}

static void check_texture_transform(bn_rt_context *ctx, bn_rt_frames *fr)
{
    warns w;
    bn_rt_asset *a = load(ctx, "TextureTransformTest/glTF/TextureTransformTest.gltf", &w);
    if (!a)
        return;
    (void)ctx;
    const double eye[3] = {0.0, 0.0, 4.0}, target[3] = {0.0, 0.0, 0.0};
    bn_rt_camera cam;
    camera(a, eye, target, 45.0 * BN_PI / 180.0, &cam);
    float *with = frame(fr, a, &cam, 0.0, 0, NULL);
    /* the same asset with every transform the identity */
    int transformed = 0;
    for (int i = 0; i < a->material_count; i++) {
        rt_texref *t[5] = {&a->materials[i].base_tex, &a->materials[i].mr_tex, &a->materials[i].normal_tex,
                           &a->materials[i].occlusion_tex, &a->materials[i].emissive_tex};
        for (int k = 0; k < 5; k++) {
            static const float id[6] = {1, 0, 0, 0, 1, 0};
            transformed += memcmp(t[k]->xform, id, sizeof id) != 0;
            memcpy(t[k]->xform, id, sizeof id);
        }
    }
    CHECK_MSG(transformed == 6, "TextureTransformTest: %d textures carry a transform (6 expected)", transformed);
    float *without = frame(fr, a, &cam, 0.0, 0, NULL);
    /* the offset quads: nodes "Offset U", "Offset V", "Offset UV" and the quadrant each must show */
    static const char *const offs[3] = {"Offset U", "Offset V", "Offset UV"};
    static const int want[3] = {C_GREEN, C_BLUE, C_CYAN};
    for (int q = 0; q < 3 && with && without; q++) {
        int node = bn_rt_asset_find_node(a, offs[q]);
        CHECK_MSG(node >= 0, "TextureTransformTest: no node %s", offs[q]);
        if (node < 0)
            continue;
        int rect[4], cw[C_COUNT], co[C_COUNT], n;
        node_rect(a, node, &cam, rect);
        count_colours(with, rect, cw, &n);
        count_colours(without, rect, co, &n);
        printf("TextureTransformTest %-9s: %d px; with transforms %s %d, yellow %d; without: %s %d, yellow %d\n",
               offs[q], n, colour_names[want[q]], cw[want[q]], cw[C_YELLOW], colour_names[want[q]], co[want[q]],
               co[C_YELLOW]);
        /* the quadrant's colour fills most of the quad around its white check mark (about 70 %
         * of UV.png's quadrant is background): at least 40 % of the inset rectangle */
        CHECK_MSG(n > 100 && cw[want[q]] >= 0.4 * n && cw[C_YELLOW] <= 0.02 * n,
                  "%s with transforms: %s %d, yellow %d of %d", offs[q], colour_names[want[q]], cw[want[q]],
                  cw[C_YELLOW], n);
        CHECK_MSG(co[C_YELLOW] >= 0.4 * n && co[want[q]] <= 0.02 * n, "%s without transforms: yellow %d, %s %d of %d",
                  offs[q], co[C_YELLOW], colour_names[want[q]], co[want[q]], n);
    }
    static const char *const rot[3] = {"Rotation", "Scale", "All"};
    for (int q = 0; q < 3 && with && without; q++) {
        int node = bn_rt_asset_find_node(a, rot[q]);
        CHECK_MSG(node >= 0, "TextureTransformTest: no node %s", rot[q]);
        if (node < 0)
            continue;
        int rect[4];
        node_rect(a, node, &cam, rect);
        int n = (rect[2] - rect[0] + 1) * (rect[3] - rect[1] + 1), d = rect_diff(with, without, rect);
        printf("TextureTransformTest %-9s: %d of %d px differ without transforms\n", rot[q], d, n);
        /* the arrow (about a tenth of the texture) moves: at least 3 % of the quad changes */
        CHECK_MSG(d >= 0.03 * n, "%s: only %d of %d pixels change without the transform", rot[q], d, n);
    }
    free(with);
    free(without);
    bn_rt_asset_free(a);
}

/* ---- SimpleInstancing ---- */

static void check_instancing(bn_rt_context *ctx, bn_rt_frames *fr)
{
    warns w;
    bn_rt_asset *a = load(ctx, "SimpleInstancing/glTF-Binary/SimpleInstancing.glb", &w);
    if (!a)
        return;
    int want = 0, nodes = 0;
    for (int i = 0; i < a->node_count; i++)
        if (a->nodes[i].mesh >= 0 && a->nodes[i].in_scene) {
            int n = a->nodes[i].inst_count > 0 ? a->nodes[i].inst_count : 1;
            nodes += a->nodes[i].inst_count > 0;
            want += n * a->meshes[a->nodes[i].mesh].count;
        }
    CHECK_MSG(nodes > 0, "SimpleInstancing: no node with EXT_mesh_gpu_instancing");
    bn_rt_camera cam;
    camera(a, NULL, NULL, 0.0, &cam);
    bn_rt_frame_stats st;
    float *px = frame(fr, a, &cam, 0.0, 1, &st);
    if (px) {
        int visible = 0;
        for (int k = 0; k < st.draws; k++)
            visible += st.draw[k].samples > 0;
        long covered = 0;
        for (size_t i = 0; i < (size_t)W * H; i++)
            covered += px[4 * i] + px[4 * i + 1] + px[4 * i + 2] > 0.0f;
        printf("SimpleInstancing: %d draws (%d expected: instances x primitives), %d cover pixels, %ld px covered\n",
               st.draws, want, visible, covered);
        CHECK_MSG(st.draws == want, "SimpleInstancing: %d draws, %d instances x primitives", st.draws, want);
        /* a grid of instances seen from the front: far more than one shows */
        CHECK_MSG(visible >= want / 4 && visible >= 2, "SimpleInstancing: only %d of %d draws cover pixels", visible,
                  st.draws);
    }
    free(px);
    bn_rt_asset_free(a);
}

/* ---- skins and morph targets ---- */

static double median(double *v, int n)
{
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && v[j] < v[j - 1]; j--) {
            double t = v[j];
            v[j] = v[j - 1];
            v[j - 1] = t;
        }
    return n ? v[n / 2] : 0.0;
}

static void check_posed(bn_rt_context *ctx, bn_rt_frames *fr, const char *rel, const char *name, int rest_at_0)
{
    warns w;
    bn_rt_asset *a = load(ctx, rel, &w);
    if (!a)
        return;
    int posed = -1;
    for (int k = 0; k < a->draw_count; k++)
        if (a->draws[k].posed) {
            posed = a->draws[k].node;
            break;
        }
    CHECK_MSG(posed >= 0 && a->nodes[posed].dynamic, "%s: no dynamic posed draw (node %d)", name, posed);
    if (posed < 0) {
        bn_rt_asset_free(a);
        return;
    }
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    bn_rt_camera cam;
    camera(a, NULL, NULL, 0.0, &cam);
    double t1 = 0.25 * info.duration; /* SimpleSkin: 45 degrees between its keys at 1 and 1.5 s */
    float *f0 = frame(fr, a, &cam, 0.0, 0, NULL), *f1 = frame(fr, a, &cam, t1, 0, NULL);
    /* the default pose: the node drawn as static (no animation, default weights) */
    a->nodes[posed].dynamic = 0;
    float *fr0 = frame(fr, a, &cam, 0.0, 0, NULL);
    a->nodes[posed].dynamic = 1;
    if (f0 && f1 && fr0) {
        int n01, nrest;
        double d01 = frame_diff(f0, f1, 0.02, &n01), drest = frame_diff(f0, fr0, 1e-4, &nrest);
        printf("%s: time 0 vs %.3g s: max %.3g, %d px differ by > 0.02; time 0 vs the default pose: max %.3g, %d px > 1e-4\n",
               name, t1, d01, n01, drest, nrest);
        /* the pose moves a visible part of the mesh: at least 0.5 % of the frame */
        CHECK_MSG(n01 >= W * H / 200, "%s: times 0 and %.3g give the same frame (%d px differ)", name, t1, n01);
        /* at time 0 the animation's first keys are the default pose; float rounding of the
         * sampled keys against the node's own TRS stays far below 1e-4 of a radiance ~1 */
        if (rest_at_0)
            CHECK_MSG(nrest == 0, "%s: time 0 differs from the default pose (%d px, max %.3g)", name, nrest, drest);
    }
    /* per-frame cost: CPU time of bn_rt_render_frame with the pose, median of 9 */
    double ms[9];
    bn_error e = {0};
    for (int k = 0; k < 9; k++) {
        bn_rt_frame_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.camera = &cam;
        fd.width = W;
        fd.height = H;
        fd.headlight = 3.0;
        fd.time = t1 * k / 8.0;
        bn_rt_frame_stats st;
        double t0 = bn_time_now();
        e.msg[0] = '\0';
        CHECK_MSG(bn_rt_render_frame(fr, a, &fd, &st, &e) == BN_OK, "%s: %s", name, e.msg);
        bn_rt_swap(ctx, &e); /* OSMesa: glFinish */
        ms[k] = (bn_time_now() - t0) * 1e3;
    }
    /* the pose alone (bn_gltf_pose_primitive and the vertex buffer update), median of 9 */
    double pms[9], *world = malloc((size_t)a->node_count * 16 * sizeof *world), *wt = malloc(1024 * sizeof *wt);
    for (int k = 0; k < 9 && world && wt; k++) {
        rt_asset_world(a, t1 * k / 8.0, world);
        double t0 = bn_time_now(), mn[3], mx[3];
        for (int d = 0; d < a->draw_count; d++) {
            if (!a->draws[d].posed)
                continue;
            int nd = a->draws[d].node;
            if (a->nodes[nd].weight_count > 0 && a->nodes[nd].weight_count <= 1024)
                rt_node_weights(a, nd, t1 * k / 8.0, 1, wt);
            CHECK_MSG(rt_pose_draw(a, &a->draws[d], world, a->nodes[nd].weight_count > 0 ? wt : NULL, mn, mx, &e) == BN_OK,
                      "%s: pose: %s", name, e.msg);
        }
        pms[k] = (bn_time_now() - t0) * 1e3;
    }
    free(world);
    free(wt);
    printf("%s: %d triangles, %d posed draws; frame %dx%d median %.2f ms (9 frames, render + finish), of which the "
           "pose (CPU + upload) median %.3f ms\n",
           name, info.triangles, a->posed_draws, W, H, median(ms, 9), median(pms, 9));
    free(f0);
    free(f1);
    free(fr0);
    bn_rt_asset_free(a);
}

int main(void)
{
    struct stat sb;
    if (stat(CORPUS, &sb) != 0) {
        printf("test_corpus_render: %s not present: skipped\n", CORPUS);
        return 77;
    }
    bn_rt_context *ctx = gpu_test_context(BN_RT_BACKEND_OSMESA, "test_corpus_render");
    bn_rt_frames *fr = NULL;
    bn_error e = {0};
    CHECK(bn_rt_frames_create(ctx, NULL, &fr, &e) == BN_OK);
    if (fr) {
        check_texture_transform(ctx, fr);
        check_instancing(ctx, fr);
        check_posed(ctx, fr, "SimpleSkin/glTF/SimpleSkin.gltf", "SimpleSkin", 1);
        check_posed(ctx, fr, "AnimatedMorphCube/glTF-Quantized/AnimatedMorphCube.gltf", "AnimatedMorphCube", 1);
        /* RiggedFigure's first keys are not its default pose: no rest check */
        check_posed(ctx, fr, "RiggedFigure/glTF-Draco/RiggedFigure.gltf", "RiggedFigure", 0);
    }
    bn_rt_frames_destroy(fr);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_corpus_render");
}
