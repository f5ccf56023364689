/* test_glossy_render_gpu.c: the runtime's glossy paths (Thesis III) and VPL
 * term (Thesis IV) on variants of the sample level, baked by the ctest
 * fixtures bake_{glossy,wall,ato}_sample (tests/lib/cornell_variant.cmake):
 *   rough.gltf  the silver sphere with roughness 0.5 (clusters by the rule;
 *               a GGX chain and a VPL set are baked for it);
 *   wall.gltf   the same sphere moved 1.9 m into the back wall: its front
 *               half is in the room, and the ring where it cuts the wall
 *               holds shaded points on the wall (docs/methods.md §3.4: the far
 *               field diverges there, the disc saturates, the texel of the
 *               wall is x itself);
 *   ato.gltf    the probe's reference point on the sphere's front pole
 *               (--probe-at): shaded points at o (the impostor search's
 *               AT_ORIGIN fallback, q = 1 in the clusters), and a copy of
 *               it with VPLs moved onto the sphere's pole and onto the tall
 *               box's front face (x = y: the contribution's guard, the
 *               clamp; a shadow ray of length 0).
 *
 *  1. Paths and permutations: the rule gives clusters at the rule's level
 *     (6 x 16^2 for roughness 0.5), the forced paths give theirs, and each
 *     program holds its path's define only; a metal that is metallic
 *     everywhere gets no VPL term (its probe has the light: spec
 *     #glossy-reflections), the static scene the unshadowed term, the
 *     dynamic tall box Ward with the probe's impostor; --vpl off and an
 *     asset without VPLs compile no VPL code.
 *  2. The counters of the VPL term: FULL tests every active VPL, WARD and
 *     ROULETTE fewer; visibility only removes light: the frame's mean
 *     radiance with FULL is at most the unshadowed one.
 *  3. The adversarial placements: every glossy path (cluster modes and
 *     levels, methods), every VPL mode, and the debug views, rendered into
 *     the RGBA32F target from cameras framing each spot: 0 non-finite
 *     pixels.
 */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bn/bn_json.h"
#include "bn/bn_math.h"
#include "bn_test_io.h"
#include "gpu_test.h"

enum { W = 64, H = 64 };

static bn_rt_asset *load(bn_rt_context *ctx, const char *path)
{
    bn_rt_asset_desc d;
    memset(&d, 0, sizeof d);
    d.path = path;
    bn_rt_asset *a = NULL;
    bn_error e = {0};
    bn_result r = bn_rt_asset_load(ctx, &d, &a, &e);
    CHECK_MSG(r == BN_OK, "%s: %s (the fixtures bake_*_sample bake it)", path, e.msg);
    return a;
}

static const bn_rt_draw_stats *metal_draw(const bn_rt_frame_stats *st)
{
    for (int k = 0; k < st->draws; k++)
        if (st->draw[k].kind == BN_RT_DRAW_METAL)
            return &st->draw[k];
    return NULL;
}

static int render(bn_rt_frames *fr, const bn_rt_asset *a, bn_rt_frame_desc *fd, bn_rt_frame_stats *st,
                  const char *what)
{
    bn_error e = {0};
    bn_result r = bn_rt_render_frame(fr, a, fd, st, &e);
    CHECK_MSG(r == BN_OK, "%s: %s", what, e.msg);
    return r == BN_OK;
}

/* Non-finite values in the last frame's HDR target; *mean: its mean radiance (R + G + B). */
static long nonfinite(bn_rt_frames *fr, double *mean)
{
    static float px[W * H * 4];
    bn_error e = {0};
    CHECK_MSG(bn_rt_frame_read_rgba32f(fr, px, NULL, NULL, &e) == BN_OK, "read: %s", e.msg);
    long bad = 0;
    double s = 0.0;
    for (int i = 0; i < W * H; i++) {
        int ok = 1;
        for (int c = 0; c < 4; c++)
            ok &= isfinite(px[4 * i + c]) != 0;
        bad += !ok;
        if (ok)
            s += px[4 * i] + px[4 * i + 1] + px[4 * i + 2];
    }
    if (mean)
        *mean = s / (W * H);
    return bad;
}

static int has_define(const bn_rt_frames *fr, int program, const char *def)
{
    const char *n = bn_rt_frames_program_name(fr, program);
    size_t l = strlen(def);
    for (const char *p = strstr(n, def); p; p = strstr(p + 1, def))
        if ((p == n || p[-1] == ' ') && (p[l] == ' ' || p[l] == '=' || p[l] == '\0'))
            return 1;
    return 0;
}

/* ---- 1. paths and permutations ---- */

static void check_paths(bn_rt_frames *fr, const bn_rt_asset *rough, const bn_rt_asset *plain, const bn_rt_camera *cam)
{
    bn_rt_frame_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.camera = cam;
    bn_rt_frame_stats st;
    static const struct {
        bn_rt_glossy g;
        bn_rt_path want;
        const char *def;
    } cases[] = {
        {BN_RT_GLOSSY_AUTO, BN_RT_PATH_CLUSTERS, "GLOSSY_PATH_CLUSTERS"},
        {BN_RT_GLOSSY_MIRROR, BN_RT_PATH_MIRROR, "GLOSSY_PATH_MIRROR"},
        {BN_RT_GLOSSY_PREFILTERED, BN_RT_PATH_PREFILTERED, "GLOSSY_PATH_PREFILTERED"},
        {BN_RT_GLOSSY_CLUSTERS, BN_RT_PATH_CLUSTERS, "GLOSSY_PATH_CLUSTERS"},
        {BN_RT_GLOSSY_VPL, BN_RT_PATH_VPL, "GLOSSY_PATH_VPL"},
    };
    static const char *const paths[] = {"GLOSSY_PATH_MIRROR", "GLOSSY_PATH_PREFILTERED", "GLOSSY_PATH_CLUSTERS",
                                        "GLOSSY_PATH_VPL"};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        fd.glossy = cases[k].g;
        if (!render(fr, rough, &fd, &st, bn_rt_glossy_name(cases[k].g)))
            continue;
        const bn_rt_draw_stats *m = metal_draw(&st);
        CHECK(m != NULL);
        if (!m)
            continue;
        CHECK_MSG(m->path == cases[k].want, "glossy %s: path %s", bn_rt_glossy_name(cases[k].g),
                  bn_rt_path_name(m->path));
        for (size_t p = 0; p < 4; p++)
            CHECK_MSG(has_define(fr, m->program, paths[p]) == (strcmp(paths[p], cases[k].def) == 0),
                      "glossy %s: program %s", bn_rt_glossy_name(cases[k].g), bn_rt_frames_program_name(fr, m->program));
        /* roughness 0.5: alpha 0.25, 2.44 / 0.25 = 9.8 -> 16^2, level 1 of the 32^2 probe */
        CHECK(m->cluster_face == (m->path == BN_RT_PATH_CLUSTERS ? 16 : 0));
        /* the sphere is metallic everywhere: its VPL term only on the VPL path (every lobe) */
        CHECK_MSG((m->vpl != BN_VPL_OFF) == (m->path == BN_RT_PATH_VPL), "glossy %s: metal vpl %s",
                  bn_rt_glossy_name(cases[k].g), bn_vpl_mode_name(m->vpl));
        CHECK(has_define(fr, m->program, "BN_HAS_VPL") == (m->path == BN_RT_PATH_VPL));
        if (m->path == BN_RT_PATH_VPL)
            CHECK(m->vpl == BN_VPL_WARD && !m->vpl_diffuse_only && m->vpl_probe >= 0);
        /* the prefiltered path: E_F; the mirror path without the GGX chain's define under localized */
        CHECK(has_define(fr, m->program, "BN_HAS_SPECULAR_CHAIN") == 0);
    }
    /* a forced face size and every other draw's term */
    fd.glossy = BN_RT_GLOSSY_CLUSTERS;
    fd.cluster_face = 4;
    if (render(fr, rough, &fd, &st, "clusters 4^2")) {
        const bn_rt_draw_stats *m = metal_draw(&st);
        CHECK(m && m->cluster_face == 4);
        int stat_unsh = 0, dyn_probe = 0;
        for (int k = 0; k < st.draws; k++) {
            const bn_rt_draw_stats *d = &st.draw[k];
            if (d->kind != BN_RT_DRAW_STATIC)
                continue;
            const char *name = bn_rt_asset_node_name(rough, d->node);
            /* the sample's dynamic object without a metal: the baker gives it a
             * probe, whose diffuse irradiance replaces the VPL term (it holds that
             * light already: shaders/README.md) */
            int dynamic = strncmp(name, "tall_box", 8) == 0;
            if (dynamic) {
                dyn_probe += d->vpl == BN_VPL_OFF && has_define(fr, d->program, "BN_HAS_PROBE_DIFFUSE") &&
                             !has_define(fr, d->program, "BN_HAS_VPL");
            } else {
                stat_unsh += d->vpl == BN_VPL_UNSHADOWED && d->vpl_probe < 0;
                CHECK(has_define(fr, d->program, "BN_VPL_MODE") && has_define(fr, d->program, "BN_HAS_VPL"));
            }
        }
        CHECK_MSG(stat_unsh == 11 && dyn_probe == 5, "static unshadowed %d of 11, tall box by its probe %d of 5",
                  stat_unsh, dyn_probe);
    }
    fd.cluster_face = 0;
    fd.glossy = BN_RT_GLOSSY_AUTO;
    /* --vpl off (both) and an asset without VPLs: no VPL code anywhere */
    fd.vpl = fd.vpl_static = BN_VPL_OFF;
    if (render(fr, rough, &fd, &st, "vpl off"))
        for (int k = 0; k < st.draws; k++)
            CHECK(st.draw[k].vpl == BN_VPL_OFF && !has_define(fr, st.draw[k].program, "BN_HAS_VPL"));
    memset(&fd, 0, sizeof fd);
    fd.camera = cam;
    if (render(fr, plain, &fd, &st, "golden sample")) {
        for (int k = 0; k < st.draws; k++)
            CHECK(st.draw[k].vpl == BN_VPL_OFF && !has_define(fr, st.draw[k].program, "BN_HAS_VPL"));
        const bn_rt_draw_stats *m = metal_draw(&st);
        /* roughness 0.05: the mirror path, no cluster loop, no chain read */
        CHECK(m && m->path == BN_RT_PATH_MIRROR && !has_define(fr, m->program, "GLOSSY_PATH_CLUSTERS"));
    }
    printf("paths and permutations: checked\n");
}

/* ---- 2. counters ---- */

static void check_counters(bn_rt_frames *fr, const bn_rt_asset *a, const bn_rt_camera *cam)
{
    bn_rt_frame_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.camera = cam;
    fd.count_vpl = 1;
    fd.glossy = BN_RT_GLOSSY_VPL; /* the metal too: every lobe, priority visibility */
    static const bn_vpl_mode modes[4] = {BN_VPL_UNSHADOWED, BN_VPL_FULL, BN_VPL_WARD, BN_VPL_ROULETTE};
    double mean[4] = {0};
    long long act[4] = {0}, tst[4] = {0};
    for (int k = 0; k < 4; k++) {
        fd.vpl = fd.vpl_static = modes[k];
        bn_rt_frame_stats st;
        if (!render(fr, a, &fd, &st, bn_vpl_mode_name(modes[k])))
            continue;
        CHECK(nonfinite(fr, &mean[k]) == 0);
        for (int i = 0; i < st.draws; i++) {
            const bn_rt_draw_stats *d = &st.draw[i];
            /* a dynamic non-metal with a probe has no VPL term (see above) */
            int by_probe = d->kind == BN_RT_DRAW_STATIC && has_define(fr, d->program, "BN_HAS_PROBE_DIFFUSE");
            CHECK(d->vpl == (by_probe ? BN_VPL_OFF : modes[k]));
            if (by_probe)
                continue; /* no VPL term: nothing counted */
            CHECK(d->vpl_active >= 0 && d->vpl_tested >= 0 && d->vpl_tested <= d->vpl_active);
            act[k] += d->vpl_active;
            tst[k] += d->vpl_tested;
        }
        printf("vpl %-10s: %lld active VPL contributions, %lld tested (%.1f %% skipped), mean radiance %.5g\n",
               bn_vpl_mode_name(modes[k]), act[k], tst[k], act[k] ? 100.0 * (1.0 - (double)tst[k] / act[k]) : 0.0,
               mean[k]);
    }
    CHECK(act[0] > 0 && tst[0] == 0);
    CHECK_MSG(tst[1] == act[1] && act[1] == act[0], "full: %lld of %lld tested", tst[1], act[1]);
    CHECK(tst[2] > 0 && tst[2] < act[2]);
    CHECK(tst[3] > 0 && tst[3] < act[3]);
    /* visibility removes light: 1e-6 relative for the float sums' order */
    CHECK_MSG(mean[1] <= mean[0] * (1.0 + 1e-6), "full %g > unshadowed %g", mean[1], mean[0]);
}

/* ---- 3. the adversarial placements ---- */

static long sweep(bn_rt_frames *fr, const bn_rt_asset *a, const bn_rt_camera *cam, const char *scene, long *frames)
{
    typedef struct cfg {
        bn_rt_glossy g;
        int face, mode;
        bn_rt_method method;
        bn_vpl_mode vpl, vpl_static;
        bn_rt_debug debug;
    } cfg;
    static const cfg cfgs[] = {
        {BN_RT_GLOSSY_AUTO, 0, 0, 0, BN_VPL_WARD, BN_VPL_FULL, 0},
        {BN_RT_GLOSSY_CLUSTERS, 0, 1, 0, BN_VPL_FULL, BN_VPL_WARD, 0},
        {BN_RT_GLOSSY_CLUSTERS, 0, 2, 0, BN_VPL_ROULETTE, BN_VPL_ROULETTE, 0},
        {BN_RT_GLOSSY_CLUSTERS, 0, 3, 0, BN_VPL_UNSHADOWED, BN_VPL_UNSHADOWED, 0},
        {BN_RT_GLOSSY_CLUSTERS, 4, 1, 0, BN_VPL_WARD, BN_VPL_OFF, 0},
        {BN_RT_GLOSSY_CLUSTERS, 2, 0, 0, BN_VPL_WARD, BN_VPL_OFF, 0},
        {BN_RT_GLOSSY_PREFILTERED, 0, 0, BN_RT_METHOD_LOCALIZED, BN_VPL_WARD, BN_VPL_OFF, 0},
        {BN_RT_GLOSSY_PREFILTERED, 0, 0, BN_RT_METHOD_CLASSICAL, BN_VPL_WARD, BN_VPL_OFF, 0},
        {BN_RT_GLOSSY_PREFILTERED, 0, 0, BN_RT_METHOD_BOX, BN_VPL_WARD, BN_VPL_OFF, 0},
        {BN_RT_GLOSSY_MIRROR, 0, 0, BN_RT_METHOD_LOCALIZED, BN_VPL_WARD, BN_VPL_OFF, 0},
        {BN_RT_GLOSSY_MIRROR, 0, 0, BN_RT_METHOD_REFERENCE, BN_VPL_WARD, BN_VPL_OFF, 0},
        {BN_RT_GLOSSY_VPL, 0, 0, 0, BN_VPL_FULL, BN_VPL_OFF, 0},
        {BN_RT_GLOSSY_VPL, 0, 0, 0, BN_VPL_ROULETTE, BN_VPL_OFF, 0},
        {BN_RT_GLOSSY_AUTO, 0, 0, 0, BN_VPL_WARD, BN_VPL_UNSHADOWED, BN_RT_DEBUG_PATH},
        {BN_RT_GLOSSY_VPL, 0, 0, 0, BN_VPL_WARD, BN_VPL_OFF, BN_RT_DEBUG_VPL},
        {BN_RT_GLOSSY_CLUSTERS, 0, 0, 0, BN_VPL_OFF, BN_VPL_OFF, BN_RT_DEBUG_REFLECTION},
        {BN_RT_GLOSSY_PREFILTERED, 0, 0, 0, BN_VPL_OFF, BN_VPL_OFF, BN_RT_DEBUG_ITERATIONS},
        {BN_RT_GLOSSY_PREFILTERED, 0, 0, 0, BN_VPL_OFF, BN_VPL_OFF, BN_RT_DEBUG_HIT_DISTANCE},
    };
    long bad = 0;
    for (size_t k = 0; k < sizeof cfgs / sizeof cfgs[0]; k++) {
        const cfg *c = &cfgs[k];
        bn_rt_frame_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.camera = cam;
        fd.glossy = c->g;
        fd.cluster_face = c->face;
        fd.cluster_mode = c->mode;
        fd.method = c->method;
        fd.vpl = c->vpl;
        fd.vpl_static = c->vpl_static;
        fd.debug = c->debug;
        bn_rt_frame_stats st;
        char what[160];
        snprintf(what, sizeof what, "%s: glossy %s face %d mode %d method %s vpl %s/%s debug %s", scene,
                 bn_rt_glossy_name(c->g), c->face, c->mode, bn_rt_method_name(c->method), bn_vpl_mode_name(c->vpl),
                 bn_vpl_mode_name(c->vpl_static), bn_rt_debug_name(c->debug));
        if (!render(fr, a, &fd, &st, what))
            continue;
        long b = nonfinite(fr, NULL);
        CHECK_MSG(b == 0, "%s: %ld non-finite pixels", what, b);
        bad += b;
        (*frames)++;
    }
    return bad;
}

/* ---- the VPLs moved onto surfaces: a patched copy of a bake ---- */

static int copy_file(const char *from, const char *to)
{
    FILE *a = fopen(from, "rb"), *b = a ? fopen(to, "wb") : NULL;
    int ok = a && b;
    char buf[65536];
    size_t n;
    while (ok && (n = fread(buf, 1, sizeof buf, a)) > 0)
        ok = fwrite(buf, 1, n, b) == n;
    if (a)
        fclose(a);
    if (b)
        ok = fclose(b) == 0 && ok;
    return ok;
}

/* The byte offset of accessor `acc`'s data in buffer 0 (the bake's .bin). */
static long accessor_offset(const bn_json *doc, int acc)
{
    const bn_json *a = bn_json_at(bn_json_get(doc, "accessors"), (size_t)acc);
    int bv = (int)bn_json_number_or(bn_json_get(a, "bufferView"), -1);
    const bn_json *v = bn_json_at(bn_json_get(doc, "bufferViews"), (size_t)(bv < 0 ? 0 : bv));
    if (!a || bv < 0 || !v || bn_json_number_or(bn_json_get(v, "buffer"), -1) != 0)
        return -1;
    return (long)(bn_json_number_or(bn_json_get(a, "byteOffset"), 0) + bn_json_number_or(bn_json_get(v, "byteOffset"), 0));
}

/* Copy the bake `stem` (stem.gltf, stem.bin, stem.probe*.exr) from dir into
 * out, and move VPL j to pos[j] with normal nrm[j] (j < n) in the copy. */
static int vpls_onto_surfaces(const char *dir, const char *stem, const char *out, const float (*pos)[3],
                              const float (*nrm)[3], int n)
{
    (void)mkdir(out, 0755);
    DIR *d = opendir(dir);
    size_t sl = strlen(stem);
    struct dirent *e;
    int ok = d != NULL;
    while (ok && (e = readdir(d)) != NULL)
        if (strncmp(e->d_name, stem, sl) == 0 && e->d_name[sl] == '.') {
            char a[1024], b[1024];
            snprintf(a, sizeof a, "%s/%s", dir, e->d_name);
            snprintf(b, sizeof b, "%s/%s", out, e->d_name);
            ok = copy_file(a, b);
        }
    if (d)
        closedir(d);
    char gl[1024], bin[1024];
    snprintf(gl, sizeof gl, "%s/%s.gltf", out, stem);
    snprintf(bin, sizeof bin, "%s/%s.bin", out, stem);
    size_t len = 0;
    char *text = ok ? bn_test_read_file(gl, &len) : NULL;
    bn_json *doc = NULL;
    bn_error err = {0};
    ok = text && bn_json_parse(text, len, gl, &doc, &err) == BN_OK;
    const bn_json *vl = bn_json_get(bn_json_get(bn_json_get(doc, "extensions"), "BURNISH_metals"), "virtualLights");
    long po = vl ? accessor_offset(doc, (int)bn_json_number_or(bn_json_get(vl, "position"), -1)) : -1;
    long no = vl ? accessor_offset(doc, (int)bn_json_number_or(bn_json_get(vl, "normal"), -1)) : -1;
    FILE *f = ok && po >= 0 && no >= 0 ? fopen(bin, "r+b") : NULL;
    ok = f != NULL;
    for (int j = 0; ok && j < n; j++) {
        ok = fseek(f, po + 12L * j, SEEK_SET) == 0 && fwrite(pos[j], sizeof(float), 3, f) == 3;
        ok = ok && fseek(f, no + 12L * j, SEEK_SET) == 0 && fwrite(nrm[j], sizeof(float), 3, f) == 3;
    }
    if (f)
        ok = fclose(f) == 0 && ok;
    bn_json_free(doc);
    free(text);
    return ok;
}

int main(void)
{
    bn_rt_context *ctx = gpu_test_context(BN_RT_BACKEND_OSMESA, "test_glossy_render_gpu");
    bn_rt_frames *fr = NULL;
    bn_error e = {0};
    CHECK_MSG(bn_rt_frames_create(ctx, NULL, &fr, &e) == BN_OK, "%s", e.msg);
    const char *dir = BN_GLOSSY_SAMPLE_DIR;
    char path[1024];
    snprintf(path, sizeof path, "%s/rough.gltf", dir);
    bn_rt_asset *rough = load(ctx, path);
    bn_rt_asset *plain = load(ctx, BN_GOLDEN_SAMPLE);
    snprintf(path, sizeof path, "%s/wall.gltf", dir);
    bn_rt_asset *wall = load(ctx, path);
    snprintf(path, sizeof path, "%s/ato.gltf", dir);
    bn_rt_asset *ato = load(ctx, path);
    /* VPL 0 on the sphere's front pole (= the probe position of ato), 1 on
     * the tall box's front face where camera 0's centre ray meets it, 2 on
     * the floor under the sphere */
    static const float pos[3][3] = {{1.5f, 2.4f, 3.0f}, {2.78f, 2.73f, 2.47f}, {1.5f, 0.0f, 3.6f}};
    static const float nrm[3][3] = {{0.0f, 0.0f, -1.0f}, {0.0f, 0.0f, -1.0f}, {0.0f, 1.0f, 0.0f}};
    char out[1024];
    snprintf(out, sizeof out, "%s/glossy_vpl_surface", BN_TEST_TMP_DIR);
    (void)mkdir(BN_TEST_TMP_DIR, 0755);
    CHECK_MSG(vpls_onto_surfaces(dir, "ato", out, pos, nrm, 3), "patching the VPLs of %s/ato.gltf into %s", dir, out);
    snprintf(path, sizeof path, "%s/ato.gltf", out);
    bn_rt_asset *vsurf = load(ctx, path);
    if (!rough || !plain || !wall || !ato || !vsurf || !fr)
        return bn_test_report("test_glossy_render_gpu");
    bn_rt_asset_info info;
    bn_rt_asset_get_info(rough, &info);
    CHECK_MSG(info.vpls > 0 && info.draws_metal == 1, "rough.gltf: %d VPLs, %d metal draws", info.vpls, info.draws_metal);

    /* the sphere close up (the goldens' camera) */
    bn_rt_camera close;
    double eye[3] = {2.5, 3.0, 1.0}, target[3] = {1.5, 2.4, 3.6};
    bn_rt_camera_look_at(&close, eye, target, NULL, 40.0 * BN_PI / 180.0);

    check_paths(fr, rough, plain, &close);
    check_counters(fr, rough, &close);

    /* the spots: the ring where the sphere cuts the back wall (centre
     * (1.5, 2.4, 5.5), radius 0.6, wall z = 5.592: the ring's radius 0.593);
     * the sphere's front pole (1.5, 2.4, 3.0) = o of ato, seen from 2 m,
     * and with VPL 0 on it from 0.4 m; the tall box's front face with VPL 1
     * on it */
    bn_rt_camera ring, pole_near, pole_far, box;
    double ring_eye[3] = {1.5, 2.4, 4.2}, ring_at[3] = {1.5 + 0.593, 2.4, 5.592};
    double pn_eye[3] = {1.7, 2.5, 2.6}, pf_eye[3] = {2.2, 3.0, 1.2}, pole[3] = {1.5, 2.4, 3.0};
    double box_eye[3] = {2.9, 2.8, 1.6}, box_at[3] = {2.78, 2.73, 2.47};
    bn_rt_camera_look_at(&ring, ring_eye, ring_at, NULL, 50.0 * BN_PI / 180.0);
    bn_rt_camera_look_at(&pole_near, pn_eye, pole, NULL, 50.0 * BN_PI / 180.0);
    bn_rt_camera_look_at(&pole_far, pf_eye, pole, NULL, 40.0 * BN_PI / 180.0);
    bn_rt_camera_look_at(&box, box_eye, box_at, NULL, 50.0 * BN_PI / 180.0);
    long frames = 0, bad = 0;
    bad += sweep(fr, wall, &ring, "wall, the ring", &frames);
    bad += sweep(fr, ato, &pole_far, "ato, the pole", &frames);
    bad += sweep(fr, vsurf, &pole_near, "VPL on the pole", &frames);
    bad += sweep(fr, vsurf, &box, "VPL on the tall box", &frames);
    printf("adversarial placements: %ld frames of %d x %d (every glossy path, VPL mode, debug views): %ld non-finite "
           "pixels\n",
           frames, W, H, bad);
    CHECK(bad == 0);
    bn_error ge = {0};
    CHECK_MSG(bn_rt_get_error(ctx, &ge) == BN_OK, "GL error: %s", ge.msg);

    bn_rt_asset_free(vsurf);
    bn_rt_asset_free(ato);
    bn_rt_asset_free(wall);
    bn_rt_asset_free(plain);
    bn_rt_asset_free(rough);
    bn_rt_frames_destroy(fr);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_glossy_render_gpu");
}
