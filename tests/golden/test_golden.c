/* test_golden.c: golden images of the sample level (samples/cornell, baked
 * with the fixture bake_golden_sample's small settings and committed in
 * tests/golden/input by tests/golden/rebake.sh) per reflection method, Fresnel mode and debug view, at 128 x 128
 * through OSMesa, compared with tests/golden/cornell_<name>.png; and of its
 * rough variant (the sphere at roughness 0.5 with a GGX chain and 128 VPLs,
 * fixture bake_glossy_sample's settings, committed alike) per glossy path (clusters at each level and
 * localization, prefiltered, mirror, VPL) and VPL mode, with the debug views
 * path and vpl, compared with tests/golden/glossy_<name>.png.
 *
 *   test_golden [BAKED.gltf [ROUGH.gltf]]
 *                                     compare (the ctest; default: tests/golden/input)
 *   BURNISH_UPDATE_GOLDEN=1 test_golden [BAKED.gltf [ROUGH.gltf]]
 *                                     rewrite the PNGs in tests/golden/ from this build
 *
 * Comparison: the PNGs are 8-bit sRGB (the present pass's output, read from
 * the default framebuffer). A pixel differs when one of its channels differs
 * by more than `level` 8-bit steps; an image passes when at most `pixels`
 * pixels differ and no channel differs by more than `max`. Each image's
 * thresholds carry their reason (see the table). On a failure the rendered
 * image and a difference image are written next to the test
 * (build/.../tests/tmp/golden/) for a look.
 *
 * The thresholds (EXACT, SEARCH below) come from measurements: llvmpipe
 * against itself is deterministic. The bake is deterministic too
 * (byte-identical at any --threads and build type) on one machine, not
 * across machines, hence the committed inputs; a change of the baker's
 * output on purpose: tests/golden/rebake.sh, and review the new images
 * (docs/runtime.md).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <stb_image.h>

#include "bn/bn_glossy.h"
#include "bn/bn_math.h"
#include "gpu_test.h"

#define GOLDEN_DIR BN_TEST_SOURCE_DIR "/golden"
enum { W = 128, H = 128 };

typedef struct golden {
    const char *name;
    bn_rt_method method;
    bn_rt_fresnel fresnel;
    bn_rt_debug debug;
    double headlight;
    int level, pixels, max; /* thresholds, see above */
    const char *why;
} golden;

/* Thresholds. Measured (Mesa 22.3.6, LLVM 15, this project's Debian 12
 * stack): every image below renders byte-identical run after run, with
 * LP_NUM_THREADS 0, 1 or the default, with LP_NATIVE_VECTOR_WIDTH=128 (the
 * SSE path of a CPU without AVX2) as with 256, and from the bake of a
 * Release build (the bake itself is byte-identical). So:
 *   EXACT  (level 1, pixels 0, max 1): no search decision in the image; one
 *          8-bit step of slack for a different code generator's rounding of
 *          the sRGB encoding; measured 0.
 *   SEARCH (level 1, pixels 8, max M): a distance-impostor search takes
 *          discrete decisions (bracket, secant, texel) on float values; a
 *          code generator that rounds differently may flip one on a pixel
 *          (bn_reflect.h, test_parity_reflect_gpu counts such flips), which
 *          moves that pixel by a step of the result: up to 8 pixels (0.05 %
 *          of the image) by up to M levels; measured 0. */
#define EXACT 1, 0, 1
#define SEARCH(m) 1, 8, (m)
static const golden goldens[] = {
    {"none", BN_RT_METHOD_NONE, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_NONE, 0.0, EXACT,
     "EXACT: no probe term (the static scene has no lights: black but the emitter)"},
    {"classical", BN_RT_METHOD_CLASSICAL, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_NONE, 0.0, EXACT, "EXACT: one lookup"},
    {"box", BN_RT_METHOD_BOX, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_NONE, 0.0, EXACT, "EXACT: one ray-box + lookup"},
    {"localized", BN_RT_METHOD_LOCALIZED, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_NONE, 0.0, SEARCH(64),
     "SEARCH: 16 x 1 search"},
    {"reference", BN_RT_METHOD_REFERENCE, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_NONE, 0.0, SEARCH(64),
     "SEARCH: the converged search"},
    {"exact", BN_RT_METHOD_LOCALIZED, BN_RT_FRESNEL_EXACT, BN_RT_DEBUG_NONE, 0.0, SEARCH(64),
     "SEARCH: exact conductor Fresnel"},
    {"schlick", BN_RT_METHOD_LOCALIZED, BN_RT_FRESNEL_SCHLICK, BN_RT_DEBUG_NONE, 0.0, SEARCH(64),
     "SEARCH: Schlick from F0"},
    {"headlight", BN_RT_METHOD_LOCALIZED, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_NONE, 1.5, SEARCH(64),
     "SEARCH: + the static scene's core PBR under a directional light"},
    {"debug_fresnel", BN_RT_METHOD_LOCALIZED, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_FRESNEL, 0.0, EXACT,
     "EXACT: F(n.v) has no search"},
    {"debug_reflection", BN_RT_METHOD_LOCALIZED, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_REFLECTION, 0.0, SEARCH(64),
     "SEARCH: the probe radiance"},
    {"debug_iterations", BN_RT_METHOD_LOCALIZED, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_ITERATIONS, 0.0, SEARCH(255),
     "SEARCH: a flip changes the read count, a ramp step"},
    {"debug_distance", BN_RT_METHOD_LOCALIZED, BN_RT_FRESNEL_FITTED, BN_RT_DEBUG_HIT_DISTANCE, 0.0, SEARCH(255),
     "SEARCH: a flipped bracket turns a hit magenta (fallback)"},
};
enum { NGOLDEN = sizeof goldens / sizeof goldens[0] };

/* The rough variant: the glossy paths and the VPL term (the frame's
 * defaults where 0: the rule's path, the rule's level, AUTO localization,
 * Ward for the dynamic tall box, the static scene unshadowed).
 * Thresholds, measured as above (llvmpipe deterministic):
 *   EXACT   the clusters, the prefiltered split sum, the unshadowed VPLs:
 *           sums and lookups without a search decision (the clusters' branch
 *           decisions are on values that do not move run to run); the tall
 *           box's Ward term (impostor visibility) is part of most images, so
 *           those are SEARCH;
 *   SEARCH  as above: a shadow ray's or the lookup's search decision may flip
 *           on another code generator, which moves a pixel by the share of
 *           one VPL (Ward) or a step of the lookup. */
typedef struct glossy_golden {
    golden g;
    bn_rt_glossy glossy;
    int face, mode;
    bn_vpl_mode vpl, vpl_static;
} glossy_golden;
static const glossy_golden glossy_goldens[] = {
    {{"clusters", 0, 0, 0, 0.0, SEARCH(64), "SEARCH: the rule's clusters (6 x 16^2, AUTO), VPLs: the tall box's Ward"},
     0, 0, 0, 0, 0},
    {{"clusters_16_far", 0, 0, 0, 0.0, SEARCH(64), "SEARCH: 6 x 16^2, the booklet's far field"},
     BN_RT_GLOSSY_CLUSTERS, 16, BN_GLOSSY_FAR_FIELD, 0, 0},
    {{"clusters_8_disc", 0, 0, 0, 0.0, SEARCH(64), "SEARCH: 6 x 8^2, the disc everywhere"},
     BN_RT_GLOSSY_CLUSTERS, 8, BN_GLOSSY_DISC, 0, 0},
    {{"clusters_4_unlocalized", 0, 0, 0, 0.0, EXACT, "EXACT: 6 x 4^2 seen from o; no VPL visibility (off)"},
     BN_RT_GLOSSY_CLUSTERS, 4, BN_GLOSSY_UNLOCALIZED, BN_VPL_OFF, BN_VPL_OFF},
    {{"prefiltered", 0, 0, 0, 0.0, SEARCH(64), "SEARCH: the GGX chain x E_F along the impostor's hit"},
     BN_RT_GLOSSY_PREFILTERED, 0, 0, 0, 0},
    {{"prefiltered_classical", BN_RT_METHOD_CLASSICAL, 0, 0, 0.0, EXACT,
      "EXACT: the GGX chain x E_F along R; unshadowed VPLs"},
     BN_RT_GLOSSY_PREFILTERED, 0, 0, BN_VPL_UNSHADOWED, 0},
    {{"mirror", 0, 0, 0, 0.0, SEARCH(64), "SEARCH: the mirror lookup on a rough metal (the radiance chain at the lobe's level)"},
     BN_RT_GLOSSY_MIRROR, 0, 0, 0, 0},
    {{"vpl_ward", 0, 0, 0, 0.0, SEARCH(64), "SEARCH: the metal lit by the VPLs, Ward 10 %"},
     BN_RT_GLOSSY_VPL, 0, 0, BN_VPL_WARD, 0},
    {{"vpl_roulette", 0, 0, 0, 0.0, SEARCH(64), "SEARCH: Russian roulette (the pixel's hash as seed: deterministic)"},
     BN_RT_GLOSSY_VPL, 0, 0, BN_VPL_ROULETTE, BN_VPL_ROULETTE},
    {{"vpl_full", 0, 0, 0, 0.0, SEARCH(64), "SEARCH: every VPL tested, the static scene too"},
     BN_RT_GLOSSY_VPL, 0, 0, BN_VPL_FULL, BN_VPL_FULL},
    {{"vpl_off", 0, 0, 0, 0.0, EXACT, "EXACT: no VPL term (black walls), the clusters"},
     0, 0, 0, BN_VPL_OFF, BN_VPL_OFF},
    {{"debug_path", 0, 0, BN_RT_DEBUG_PATH, 0.0, EXACT, "EXACT: the path view (clusters orange, VPL-lit static violet)"},
     0, 0, 0, 0, 0},
    {{"debug_vpl", 0, 0, BN_RT_DEBUG_VPL, 0.0, SEARCH(255), "SEARCH: the share of VPLs tested (Ward) as a heat map"},
     BN_RT_GLOSSY_VPL, 0, 0, BN_VPL_WARD, BN_VPL_WARD},
};
enum { NGLOSSY = sizeof glossy_goldens / sizeof glossy_goldens[0] };

static int write_diff(const char *path, const unsigned char *a, const unsigned char *b)
{
    unsigned char *d = malloc((size_t)W * H * 4);
    for (size_t i = 0; i < (size_t)W * H; i++) {
        int m = 0;
        for (int c = 0; c < 3; c++) {
            int e = abs((int)a[4 * i + (size_t)c] - (int)b[4 * i + (size_t)c]);
            m = e > m ? e : m;
        }
        d[4 * i] = (unsigned char)(m ? 255 : 0);
        d[4 * i + 1] = (unsigned char)(m > 255 / 8 ? 255 : m * 8);
        d[4 * i + 2] = 0;
        d[4 * i + 3] = 255;
    }
    bn_error e = {0};
    int ok = bn_rt_write_png_rgba8(path, W, H, d, &e) == BN_OK;
    free(d);
    return ok;
}

/* Render one golden (fd holds its settings) and compare it with
 * tests/golden/<prefix>_<name>.png (or rewrite that in update mode). */
static void check_image(bn_rt_context *ctx, bn_rt_frames *fr, const bn_rt_asset *a, const bn_rt_frame_desc *fd,
                        const golden *g, const char *prefix, int update, const char *tmp, unsigned char *px)
{
    bn_error e = {0};
    bn_result r = bn_rt_render_frame(fr, a, fd, NULL, &e);
    if (r == BN_OK)
        r = bn_rt_read_pixels_rgba8(ctx, 0, 0, W, H, px, &e);
    CHECK_MSG(r == BN_OK, "%s: %s", g->name, e.msg);
    bn_error ge = {0};
    CHECK_MSG(bn_rt_get_error(ctx, &ge) == BN_OK, "%s: GL error: %s", g->name, ge.msg);
    if (r != BN_OK)
        return;
    char path[1400], out[1400];
    snprintf(path, sizeof path, "%s/%s_%s.png", GOLDEN_DIR, prefix, g->name);
    if (update) {
        r = bn_rt_write_png_rgba8(path, W, H, px, &e);
        CHECK_MSG(r == BN_OK, "%s: %s", path, e.msg);
        printf("updated %s\n", path);
        return;
    }
    int gw = 0, gh = 0, gc = 0;
    unsigned char *gold = stbi_load(path, &gw, &gh, &gc, 4);
    CHECK_MSG(gold != NULL && gw == W && gh == H, "%s: missing or not %d x %d (run with BURNISH_UPDATE_GOLDEN=1)",
              path, W, H);
    if (!gold || gw != W || gh != H) {
        stbi_image_free(gold);
        return;
    }
    /* the golden is top to bottom; px is bottom to top */
    int differ = 0, maxd = 0;
    unsigned char *flip = malloc((size_t)W * H * 4);
    for (int y = 0; y < H; y++)
        memcpy(flip + (size_t)y * W * 4, gold + (size_t)(H - 1 - y) * W * 4, (size_t)W * 4);
    for (size_t k = 0; k < (size_t)W * H; k++) {
        int m = 0;
        for (int c = 0; c < 3; c++) {
            int dd = abs((int)px[4 * k + (size_t)c] - (int)flip[4 * k + (size_t)c]);
            m = dd > m ? dd : m;
        }
        differ += m > g->level;
        maxd = m > maxd ? m : maxd;
    }
    int pass = differ <= g->pixels && maxd <= g->max;
    printf("%-7s %-22s %s: %d pixels differ by > %d levels (allowed %d), max %d (allowed %d): %s\n", prefix, g->name,
           pass ? "ok" : "FAIL", differ, g->level, g->pixels, maxd, g->max, g->why);
    CHECK_MSG(pass, "%s_%s.png differs", prefix, g->name);
    if (!pass) {
        snprintf(out, sizeof out, "%s/%s_%s.actual.png", tmp, prefix, g->name);
        bn_rt_write_png_rgba8(out, W, H, px, &e);
        snprintf(out, sizeof out, "%s/%s_%s.diff.png", tmp, prefix, g->name);
        write_diff(out, px, flip);
        printf("  wrote %s/%s_%s.{actual,diff}.png\n", tmp, prefix, g->name);
    }
    free(flip);
    stbi_image_free(gold);
}

int main(int argc, char **argv)
{
    const char *asset = argc > 1 ? argv[1] : BN_GOLDEN_SAMPLE;
    const char *rough = argc > 2 ? argv[2] : BN_GLOSSY_SAMPLE;
    const char *env = getenv("BURNISH_UPDATE_GOLDEN");
    int update = env && strcmp(env, "1") == 0;
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s/golden", BN_TEST_TMP_DIR);
    mkdir(BN_TEST_TMP_DIR, 0755);
    mkdir(tmp, 0755);
    bn_rt_context_desc d = {0};
    d.width = W;
    d.height = H;
    d.debug = 1;
    d.shader_dir = GPU_TEST_SHADER_DIR;
    setvbuf(stdout, NULL, _IOLBF, 0);
    bn_rt_context *ctx = NULL;
    bn_error e = {0};
    if (bn_rt_context_create(&d, &ctx, &e) != BN_OK) {
        fprintf(stderr, "test_golden: no OSMesa context: %s\n", e.msg);
        return 1;
    }
    printf("test_golden: %s, %s; %s\n", bn_rt_renderer(ctx), bn_rt_version(ctx), update ? "UPDATE mode" : "compare");
    bn_rt_asset_desc ad = {0};
    ad.path = asset;
    bn_rt_asset *a = NULL, *ra = NULL;
    bn_rt_frames *fr = NULL;
    if (bn_rt_asset_load(ctx, &ad, &a, &e) != BN_OK || bn_rt_frames_create(ctx, NULL, &fr, &e) != BN_OK) {
        fprintf(stderr, "test_golden: %s: %s (the fixture bake_golden_sample bakes it)\n", asset, e.msg);
        return 1;
    }
    ad.path = rough;
    if (bn_rt_asset_load(ctx, &ad, &ra, &e) != BN_OK) {
        fprintf(stderr, "test_golden: %s: %s (the fixture bake_glossy_sample bakes it)\n", rough, e.msg);
        return 1;
    }
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    CHECK_MSG(info.draws_metal == 1 && info.probes_loaded == 1, "%s: %d metal draws, %d probes", asset,
              info.draws_metal, info.probes_loaded);
    bn_rt_asset_get_info(ra, &info);
    CHECK_MSG(info.draws_metal == 1 && info.probes_loaded == 1 && info.vpls > 0, "%s: %d metal draws, %d probes, %d VPLs",
              rough, info.draws_metal, info.probes_loaded, info.vpls);
    /* the sphere and the room behind it (camera 0 sees the sphere small) */
    bn_rt_camera cam;
    double eye[3] = {2.5, 3.0, 1.0}, target[3] = {1.5, 2.4, 3.6};
    bn_rt_camera_look_at(&cam, eye, target, NULL, 40.0 * BN_PI / 180.0);
    unsigned char *px = malloc((size_t)W * H * 4);
    for (int i = 0; i < NGOLDEN; i++) {
        const golden *g = &goldens[i];
        bn_rt_frame_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.camera = &cam;
        fd.method = g->method;
        fd.fresnel = g->fresnel;
        fd.debug = g->debug;
        fd.headlight = g->headlight;
        check_image(ctx, fr, a, &fd, g, "cornell", update, tmp, px);
    }
    for (int i = 0; i < NGLOSSY; i++) {
        const glossy_golden *x = &glossy_goldens[i];
        bn_rt_frame_desc fd;
        memset(&fd, 0, sizeof fd);
        fd.camera = &cam;
        fd.method = x->g.method;
        fd.fresnel = x->g.fresnel;
        fd.debug = x->g.debug;
        fd.headlight = x->g.headlight;
        fd.glossy = x->glossy;
        fd.cluster_face = x->face;
        fd.cluster_mode = x->mode;
        fd.vpl = x->vpl;
        fd.vpl_static = x->vpl_static;
        check_image(ctx, fr, ra, &fd, &x->g, "glossy", update, tmp, px);
    }
    free(px);
    bn_rt_frames_destroy(fr);
    bn_rt_asset_free(ra);
    bn_rt_asset_free(a);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_golden");
}
