/* unit_scene.c: the scene layer's flattening of real-asset features
 * (scn_load.c, scn_surface.c) and the reference renderer's dynamic meshes,
 * on hand-built glTF fixtures (tests/lib/scene_gltf.h) with hand-computed
 * expectations, then on the corpus (../shared/data/corpus; skipped parts
 * when absent):
 *   - EXT_mesh_gpu_instancing: one object per instance at world(node) x TRS_i,
 *     children not instanced;
 *   - dynamic selectors: name glob, '*' on unnamed nodes, #N, mesh:GLOB,
 *     /nodes/N, their match counts, malformed ones refused naming them;
 *   - skins and morph targets posed at the default pose / weights;
 *   - POINTS and LINES skipped and counted, one note per kind;
 *   - KHR_texture_transform with a texCoord override, metallic and roughness
 *     per texel, an image extension without fallback (factor used, said once);
 *   - the reference: instances, a skin posed by node_world, morph weights
 *     animated at fd.time, the per-texel metal mask;
 *   - corpus: SimpleInstancing, SimpleSkin, RiggedFigure, TextureTransformTest.
 * Tolerances: positions 1e-5 (float storage of values of size <= 20: a few
 * float ulps); texels 1e-4 (bilinear lookups at texel centres of transformed
 * coordinates computed in float: the neighbour weight is a rounding error
 * of order 1e-6). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bn/bn_reference.h"
#include "bn_test.h"
#include "scene_gltf.h"
#include "scn/scn.h"

#define TMP BN_TEST_TMP_DIR "/unit_scene"
#define CORPUS BN_SHARED_DATA_DIR "/corpus"
#define POS_TOL 1e-5
#define TEX_TOL 1e-4

static char g_log[64][512];
static int g_log_n;

static void on_log(void *user, int verbose, const char *line)
{
    (void)user;
    (void)verbose;
    if (g_log_n < 64)
        snprintf(g_log[g_log_n++], sizeof g_log[0], "%s", line);
}

static int log_count(const char *needle)
{
    int n = 0;
    for (int i = 0; i < g_log_n; i++)
        n += strstr(g_log[i], needle) != NULL;
    return n;
}

static bn_result load(const char *path, const char *const *sel, size_t nsel, scn_level *lv, bn_error *err)
{
    scn_load_desc d;
    memset(&d, 0, sizeof d);
    d.input = path;
    d.dynamic = sel;
    d.dynamic_count = nsel;
    d.log = on_log;
    g_log_n = 0;
    bn_error_clear(err);
    return scn_level_load(&d, lv, err);
}

/* Triangle t's vertex j equals (x, y, z) within POS_TOL. */
static void check_vertex(const scn_scene *s, size_t t, int j, double x, double y, double z, const char *what)
{
    CHECK_MSG(t < s->tri_count, "%s: triangle %zu of %zu", what, t, s->tri_count);
    if (t >= s->tri_count)
        return;
    const float *p = s->position + 9 * t + 3 * j;
    CHECK_MSG(fabs(p[0] - x) <= POS_TOL && fabs(p[1] - y) <= POS_TOL && fabs(p[2] - z) <= POS_TOL,
              "%s: triangle %zu vertex %d = (%g, %g, %g), expected (%g, %g, %g)", what, t, j, p[0], p[1], p[2], x, y, z);
}

/* ---- fixture 1: instancing, selectors ---- */

static int write_instancing(const char *path)
{
    sg_doc *d = malloc(sizeof *d);
    if (!d)
        return 0;
    sg_init(d);
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const float T[9] = {0, 0, 0, 0, 0, 5, 0, 2, 0};
    const float h = (float)sqrt(0.5);
    const float R[12] = {0, 0, 0, 1, 0, 0, h, h, 0, 0, 0, 1}; /* identity, 90 degrees about +Z, identity */
    const float S[9] = {1, 1, 1, 1, 1, 1, 2, 2, 2};
    int ap = sg_floats(d, pos, 3, 3), at = sg_floats(d, T, 3, 3), ar = sg_floats(d, R, 3, 4), as = sg_floats(d, S, 3, 3);
    char body[4096];
    snprintf(body, sizeof body,
             "\"extensionsUsed\":[\"EXT_mesh_gpu_instancing\"],\"scene\":0,\"scenes\":[{\"nodes\":[0,2]}],\n"
             "\"nodes\":[{\"mesh\":0,\"translation\":[10,0,0],\"children\":[1],\"extensions\":{\"EXT_mesh_gpu_instancing\":"
             "{\"attributes\":{\"TRANSLATION\":%d,\"ROTATION\":%d,\"SCALE\":%d}}}},\n"
             "{\"mesh\":0,\"translation\":[0,0,-3]},{\"name\":\"prop\",\"mesh\":0,\"translation\":[0,-7,0]},"
             "{\"name\":\"orphan\",\"mesh\":0}],\n"
             "\"meshes\":[{\"name\":\"tri\",\"primitives\":[{\"attributes\":{\"POSITION\":%d}}]}]",
             at, ar, as, ap);
    int ok = sg_write(d, path, body);
    free(d);
    return ok;
}

static void test_instancing(const char *path)
{
    scn_level lv;
    bn_error err = {0};
    bn_result r = load(path, NULL, 0, &lv, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r == BN_OK) {
        const scn_scene *s = &lv.scene;
        /* 3 instances of node 0, its child (not instanced), the prop; the orphan is outside the scene */
        CHECK_MSG(s->tri_count == 5, "%zu static triangles", s->tri_count);
        CHECK(lv.instance_count[0] == 3 && lv.instance_count[1] == 1 && lv.instance_count[2] == 1);
        /* instance 0: T(10,0,0) */
        check_vertex(s, 0, 0, 10, 0, 0, "instance 0");
        check_vertex(s, 0, 1, 11, 0, 0, "instance 0");
        check_vertex(s, 0, 2, 10, 1, 0, "instance 0");
        /* instance 1: T(10,0,0) T(0,0,5) Rz(90): (x, y) -> (-y, x) */
        check_vertex(s, 1, 0, 10, 0, 5, "instance 1");
        check_vertex(s, 1, 1, 10, 1, 5, "instance 1");
        check_vertex(s, 1, 2, 9, 0, 5, "instance 1");
        /* instance 2: T(10,0,0) T(0,2,0) S(2) */
        check_vertex(s, 2, 0, 10, 2, 0, "instance 2");
        check_vertex(s, 2, 1, 12, 2, 0, "instance 2");
        check_vertex(s, 2, 2, 10, 4, 0, "instance 2");
        /* the child: world(node 0) T(0,0,-3), no instance transform */
        check_vertex(s, 3, 1, 11, 0, -3, "child");
        check_vertex(s, 4, 2, 0, -6, 0, "prop");
        /* the instance matrices the baker reads */
        bn_vec3d q = bn_mat4_pointd(lv.instance_world[lv.instance_first[0] + 1], bn_v3d(1, 0, 0));
        CHECK_NEAR(q.x, 10, POS_TOL);
        CHECK_NEAR(q.y, 1, POS_TOL);
        CHECK_NEAR(q.z, 5, POS_TOL);
        CHECK(s->node[0] == 0 && s->node[2] == 0 && s->node[3] == 1 && s->node[4] == 2);
    }
    scn_level_free(&lv);
}

static void test_selectors(const char *path)
{
    static const struct {
        const char *sel;
        size_t matches, static_tris;
    } good[] = {
        {"*", 3, 0},          /* every node of the scene, named or not (nodes 0 and 1 have no name) */
        {"#0", 1, 1},         /* node 0 and its child: the prop stays */
        {"#1", 1, 4},
        {"/nodes/2", 1, 4},
        {"mesh:tri", 3, 0},
        {"mesh:t?i", 3, 0},
        {"mesh:none*", 0, 5},
        {"prop", 1, 4},
        {"?*", 1, 4},         /* a name glob other than '*' matches named nodes only */
        {"orphan", 0, 5},     /* outside the default scene: not counted */
        {"nomatch*", 0, 5},
    };
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
        scn_level lv;
        bn_error err = {0};
        const char *sel[1] = {good[i].sel};
        bn_result r = load(path, sel, 1, &lv, &err);
        CHECK_MSG(r == BN_OK, "selector %s: %s", good[i].sel, err.msg);
        if (r == BN_OK) {
            CHECK_MSG(lv.selector_count == 1 && lv.selector_matches[0] == good[i].matches,
                      "selector %s matched %zu, expected %zu", good[i].sel, lv.selector_matches[0], good[i].matches);
            CHECK_MSG(lv.scene.tri_count == good[i].static_tris, "selector %s: %zu static triangles, expected %zu",
                      good[i].sel, lv.scene.tri_count, good[i].static_tris);
        }
        if (r == BN_OK && strcmp(good[i].sel, "*") == 0)
            CHECK(lv.node_is_dynamic[0] && lv.node_is_dynamic[1] && lv.node_is_dynamic[2]);
        scn_level_free(&lv);
    }
    /* two selectors: counts per selector */
    {
        scn_level lv;
        bn_error err = {0};
        const char *sel[2] = {"#2", "nothing"};
        bn_result r = load(path, sel, 2, &lv, &err);
        CHECK(r == BN_OK && lv.selector_count == 2 && lv.selector_matches[0] == 1 && lv.selector_matches[1] == 0);
        scn_level_free(&lv);
    }
    static const char *bad[] = {"#x", "#", "#99", "#-1", "/nodes/99", "/nodes/x", "/meshes/0", "mesh:", ""};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        scn_level lv;
        bn_error err = {0};
        const char *sel[1] = {bad[i]};
        bn_result r = load(path, sel, 1, &lv, &err);
        CHECK_MSG(r == BN_ERR_INVALID_ARG && (bad[i][0] == '\0' || strstr(err.msg, bad[i]) != NULL),
                  "bad selector '%s': result %d, message '%s'", bad[i], (int)r, err.msg);
        scn_level_free(&lv);
    }
}

/* ---- fixture 2: a skin, morph targets, primitive modes ---- */

static int write_posed(const char *path)
{
    sg_doc *d = malloc(sizeof *d);
    if (!d)
        return 0;
    sg_init(d);
    const float pos[9] = {0, 0, 0, 0, 1, 0, 1, 0, 0};
    const unsigned char joints[12] = {0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0};
    const float weights[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0.5f, 0.5f, 0, 0};
    const float ibm[32] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,    /* joint A: identity */
                           1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -2, 0, 1}; /* joint B: T(0,-2,0) */
    const float mpos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const float t0[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1}, t1[9] = {1, 0, 0, 1, 0, 0, 1, 0, 0};
    const float pts[6] = {0, 0, 0, 1, 1, 1};
    const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    int ap = sg_floats(d, pos, 3, 3), aj = sg_acc(d, joints, 3, 4, 5121, 0), aw = sg_floats(d, weights, 3, 4);
    int ai = sg_acc(d, ibm, 2, 16, 5126, 0);
    int am = sg_floats(d, mpos, 3, 3), a0 = sg_floats(d, t0, 3, 3), a1 = sg_floats(d, t1, 3, 3);
    int apt = sg_floats(d, pts, 2, 3), atr = sg_floats(d, tri, 3, 3);
    char body[4096];
    snprintf(body, sizeof body,
             "\"scene\":0,\"scenes\":[{\"nodes\":[0,1,2,3,4,5]}],\n"
             "\"nodes\":[{\"name\":\"body\",\"mesh\":0,\"skin\":0,\"translation\":[100,0,0]},\n"
             "{\"name\":\"jA\",\"translation\":[1,0,0]},\n"
             "{\"name\":\"jB\",\"translation\":[0,2,0],\"rotation\":[0,0,%.17g,%.17g]},\n"
             "{\"name\":\"m_mesh\",\"mesh\":1,\"translation\":[0,0,-10]},\n"
             "{\"name\":\"m_node\",\"mesh\":1,\"translation\":[0,0,-20],\"weights\":[0.25,1.0]},\n"
             "{\"name\":\"modes\",\"mesh\":2,\"translation\":[0,0,-30]}],\n"
             "\"skins\":[{\"joints\":[1,2],\"inverseBindMatrices\":%d}],\n"
             "\"meshes\":[{\"name\":\"skinned\",\"primitives\":[{\"attributes\":{\"POSITION\":%d,\"JOINTS_0\":%d,"
             "\"WEIGHTS_0\":%d}}]},\n"
             "{\"name\":\"morphed\",\"weights\":[0.5,0.0],\"primitives\":[{\"attributes\":{\"POSITION\":%d},"
             "\"targets\":[{\"POSITION\":%d},{\"POSITION\":%d}]}]},\n"
             "{\"name\":\"modes\",\"primitives\":[{\"attributes\":{\"POSITION\":%d},\"mode\":0},"
             "{\"attributes\":{\"POSITION\":%d},\"mode\":1},{\"attributes\":{\"POSITION\":%d},\"mode\":3},"
             "{\"attributes\":{\"POSITION\":%d},\"mode\":4}]}]",
             sqrt(0.5), sqrt(0.5), ai, ap, aj, aw, am, a0, a1, apt, apt, atr, atr);
    int ok = sg_write(d, path, body);
    free(d);
    return ok;
}

static void test_posed(const char *path)
{
    scn_level lv;
    bn_error err = {0};
    bn_result r = load(path, NULL, 0, &lv, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r == BN_OK) {
        const scn_scene *s = &lv.scene;
        CHECK_MSG(s->tri_count == 4, "%zu static triangles", s->tri_count);
        /* skin at rest: joint A world T(1,0,0), IBM I; joint B world T(0,2,0) Rz(90), IBM T(0,-2,0);
         * the mesh node's own T(100,0,0) is ignored (glTF 2.0 3.7.3.3) */
        check_vertex(s, 0, 0, 1, 0, 0, "skin v0 (A)");         /* (0,0,0) + (1,0,0) */
        check_vertex(s, 0, 1, 1, 2, 0, "skin v1 (B)");         /* Rz90((0,1,0) - (0,2,0)) + (0,2,0) */
        check_vertex(s, 0, 2, 2, 1.5, 0, "skin v2 (A/2+B/2)"); /* ((2,0,0) + (2,3,0)) / 2 */
        /* morph: mesh.weights (0.5, 0): +0.5 z */
        check_vertex(s, 1, 0, 0, 0, -9.5, "morph, mesh weights");
        check_vertex(s, 1, 1, 1, 0, -9.5, "morph, mesh weights");
        /* node.weights (0.25, 1) override: +0.25 z + 1 x */
        check_vertex(s, 2, 0, 1, 0, -19.75, "morph, node weights");
        check_vertex(s, 2, 2, 1, 1, -19.75, "morph, node weights");
        /* the triangle of the mode mesh; its POINTS, LINES and LINE_STRIP are skipped and counted */
        check_vertex(s, 3, 1, 1, 0, -30, "mode 4");
        CHECK(lv.skipped_points == 1 && lv.skipped_lines == 2);
        CHECK(log_count("POINTS") == 1 && log_count("LINES") == 1);
        for (size_t q = 0; q < 3; q++)
            CHECK(isfinite(s->bounds_min[q]) && isfinite(s->bounds_max[q]));
    }
    scn_level_free(&lv);
    /* a dynamic joint makes the mesh it deforms dynamic */
    const char *sel[1] = {"jB"};
    r = load(path, sel, 1, &lv, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r == BN_OK)
        CHECK_MSG(lv.node_is_dynamic[0] && lv.scene.tri_count == 3, "body dynamic %d, %zu static triangles",
                  lv.node_is_dynamic[0], lv.scene.tri_count);
    scn_level_free(&lv);
}

/* ---- fixture 3: texture transform, texture coordinates, per-texel metallic ---- */

#define XF_OX 0.1
#define XF_OY 0.2
#define XF_ROT 0.5
#define XF_SX 2.0
#define XF_SY 0.5

static double srgb_decode(double c) { return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4); }

/* The base texture: texel (x, y) = (R (x & 1), G y / 3, B (x >> 1)) as 0/255, 85 y. */
static void base_texel(int x, int y, double rgb[3])
{
    rgb[0] = (x & 1) ? 1.0 : 0.0;
    rgb[1] = srgb_decode(85.0 * y / 255.0);
    rgb[2] = (x >> 1) ? 1.0 : 0.0;
}

/* The coordinate (u, v) that KHR_texture_transform maps onto (tu, tv):
 * uv' = offset + R(rotation) S(scale) uv with, as the TextureTransformTest
 * asset's markers confirm (checked on the corpus below),
 * u' = cos a su + sin a sv, v' = -sin a su + cos a sv. */
static void untransform(double tu, double tv, double *u, double *v)
{
    double c = cos(XF_ROT), s = sin(XF_ROT), du = tu - XF_OX, dv = tv - XF_OY;
    *u = (c * du - s * dv) / XF_SX;
    *v = (s * du + c * dv) / XF_SY;
}

static int write_textured(const char *path, double raw_uv[2])
{
    sg_doc *d = malloc(sizeof *d);
    if (!d)
        return 0;
    sg_init(d);
    unsigned char base[4 * 4 * 4], mr[2 * 4] = {0, 255, 0, 255, 0, 128, 255, 255};
    for (int y = 0; y < 4; y++)
        for (int x = 0; x < 4; x++) {
            unsigned char *p = base + 4 * (y * 4 + x);
            p[0] = (x & 1) ? 255 : 0, p[1] = (unsigned char)(85 * y), p[2] = (x >> 1) ? 255 : 0, p[3] = 255;
        }
    /* the target texel (2, 1): centre (0.625, 0.375) after the transform */
    untransform(0.625, 0.375, &raw_uv[0], &raw_uv[1]);
    const float dd[6] = {0.01f, 0.0f, -0.005f, 0.01f, -0.005f, -0.01f}; /* sum 0: the centroid is raw_uv */
    float uv1[6], uv0[6] = {0.25f, 0.5f, 0.75f, 0.5f, 0.25f, 0.5f};
    for (int j = 0; j < 3; j++)
        uv1[2 * j] = (float)raw_uv[0] + dd[2 * j], uv1[2 * j + 1] = (float)raw_uv[1] + dd[2 * j + 1];
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, pos2[9] = {0, 0, 1, 1, 0, 1, 0, 1, 1};
    const unsigned char junk[16] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, 0x0D, 0x0A, 0x1A, 0x0A, 1, 2, 3, 4};
    int ap = sg_floats(d, pos, 3, 3), ap2 = sg_floats(d, pos2, 3, 3);
    int a0 = sg_floats(d, uv0, 3, 2), a1 = sg_floats(d, uv1, 3, 2);
    int v0 = sg_png_view(d, base, 4, 4), v1 = sg_png_view(d, mr, 2, 1), v2 = sg_view(d, junk, sizeof junk, NULL);
    char body[8192];
    snprintf(body, sizeof body,
             "\"extensionsUsed\":[\"KHR_texture_transform\",\"KHR_texture_basisu\"],\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\n"
             "\"nodes\":[{\"mesh\":0}],\n"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":%d,\"TEXCOORD_0\":%d,\"TEXCOORD_1\":%d},\"material\":0},"
             "{\"attributes\":{\"POSITION\":%d,\"TEXCOORD_0\":%d},\"material\":1}]}],\n"
             "\"materials\":[{\"name\":\"xf\",\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0,\"texCoord\":0,"
             "\"extensions\":{\"KHR_texture_transform\":{\"offset\":[%.17g,%.17g],\"rotation\":%.17g,\"scale\":[%.17g,%.17g],"
             "\"texCoord\":1}}},\"metallicRoughnessTexture\":{\"index\":1},\"metallicFactor\":1,\"roughnessFactor\":0.5}},\n"
             "{\"name\":\"basis\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.2,0.4,0.6,1],\"baseColorTexture\":{\"index\":2},"
             "\"metallicFactor\":0}}],\n"
             "\"samplers\":[{\"magFilter\":9729,\"minFilter\":9729,\"wrapS\":33071,\"wrapT\":33071}],\n"
             "\"textures\":[{\"source\":0,\"sampler\":0},{\"source\":1,\"sampler\":0},"
             "{\"extensions\":{\"KHR_texture_basisu\":{\"source\":2}}}],\n"
             "\"images\":[{\"bufferView\":%d,\"mimeType\":\"image/png\"},{\"bufferView\":%d,\"mimeType\":\"image/png\"},"
             "{\"bufferView\":%d,\"mimeType\":\"image/ktx2\"}]",
             ap, a0, a1, ap2, a0, XF_OX, XF_OY, XF_ROT, XF_SX, XF_SY, v0, v1, v2);
    int ok = sg_write(d, path, body);
    free(d);
    return ok;
}

/* The surface at barycentrics (u, v) of triangle t, seen from +Z. */
static void surface_at(const scn_scene *s, size_t t, float u, float v, scn_surface *o)
{
    scn_hit h = {1, 1.0f, (uint32_t)t, u, v};
    const float dir[3] = {0, 0, -1};
    scn_surface_at(s, &h, dir, o);
}

static void test_textured(const char *path)
{
    double raw[2];
    CHECK(write_textured(path, raw));
    /* the fixture can fail: the untransformed TEXCOORD_1 (and TEXCOORD_0) fall on other texels */
    int rx = (int)floor(raw[0] * 4), ry = (int)floor(raw[1] * 4);
    CHECK_MSG(rx != 2 || ry != 1, "the raw coordinate (%g, %g) is on the target texel", raw[0], raw[1]);
    scn_level lv;
    bn_error err = {0};
    bn_result r = load(path, NULL, 0, &lv, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r == BN_OK) {
        const scn_scene *s = &lv.scene;
        CHECK(s->tri_count == 2);
        const scn_material *m = &s->materials[s->material[0]];
        CHECK(m->base_tex >= 0 && m->base_uv == 1 && m->base_xf.on && m->mr_tex >= 0 && m->mr_uv == 0);
        scn_surface o;
        surface_at(s, 0, 1.0f / 3, 1.0f / 3, &o);
        double want[3];
        base_texel(2, 1, want);
        for (int k = 0; k < 3; k++)
            CHECK_MSG(fabs(o.base[k] - want[k]) <= TEX_TOL, "base[%d] = %g, texel (2,1) has %g", k, o.base[k], want[k]);
        /* metallic per texel (B) and roughness x G: vertex 0 on texel 0 (m 0, G 1), vertex 1 on texel 1 (m 1, G 128/255) */
        surface_at(s, 0, 0.0f, 0.0f, &o);
        CHECK_NEAR(o.metallic, 0.0, TEX_TOL);
        CHECK_NEAR(o.roughness, 0.5, TEX_TOL);
        for (int k = 0; k < 3; k++)
            CHECK_NEAR(o.albedo[k], o.base[k], TEX_TOL);
        surface_at(s, 0, 1.0f, 0.0f, &o);
        CHECK_NEAR(o.metallic, 1.0, TEX_TOL);
        CHECK_NEAR(o.roughness, 0.5 * 128.0 / 255.0, TEX_TOL);
        CHECK(o.albedo[0] <= TEX_TOL && o.albedo[1] <= TEX_TOL && o.albedo[2] <= TEX_TOL);
        /* KHR_texture_basisu without a core image: the factor, said once for the material */
        surface_at(s, 1, 1.0f / 3, 1.0f / 3, &o);
        CHECK_NEAR(o.base[0], 0.2, 1e-6);
        CHECK_NEAR(o.base[1], 0.4, 1e-6);
        CHECK_NEAR(o.base[2], 0.6, 1e-6);
        CHECK_MSG(log_count("material 1 \"basis\": baseColorTexture is KHR_texture_basisu with no fallback image: "
                            "baseColorFactor used") == 1,
                  "the fallback note: %d lines, first '%s'", g_log_n, g_log_n ? g_log[0] : "");
    }
    scn_level_free(&lv);
}

/* ---- fixture 4: the reference renderer's dynamic meshes ---- */

/* Dynamic: node 0 (unnamed, instanced twice: x + 0 and x + 3) a unit quad whose
 * metallicRoughnessTexture is 2x1 (left m 0, right m 1, clamped); node 1 a
 * skinned quad (local y 3..4) bound to joint node 2 at T(5,0,0); node 3 a
 * morphed quad at x 10..11 whose weight an animation takes from 0 (t 0) to 1
 * (t 1): the target moves it up by 3. Static: a floor at z = -5 (node 4). */
static int write_dynamic(const char *path)
{
    sg_doc *d = malloc(sizeof *d);
    if (!d)
        return 0;
    sg_init(d);
    const float quad[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    const unsigned short idx[6] = {0, 1, 2, 0, 2, 3};
    const float squad[12] = {0, 3, 0, 1, 3, 0, 1, 4, 0, 0, 4, 0};
    const unsigned char joints[16] = {0};
    const float weights[16] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    const float mquad[12] = {10, 0, 0, 11, 0, 0, 11, 1, 0, 10, 1, 0}, up[12] = {0, 3, 0, 0, 3, 0, 0, 3, 0, 0, 3, 0};
    const float floor_[12] = {-100, -100, -5, 100, -100, -5, 100, 100, -5, -100, 100, -5};
    const float T[6] = {0, 0, 0, 3, 0, 0}, times[2] = {0, 1}, wv[2] = {0, 1};
    unsigned char mr[8] = {0, 255, 0, 255, 0, 255, 255, 255};
    int aq = sg_floats(d, quad, 4, 3), au = sg_floats(d, uv, 4, 2), ai = sg_acc(d, idx, 6, 1, 5123, 0);
    int as = sg_floats(d, squad, 4, 3), aj = sg_acc(d, joints, 4, 4, 5121, 0), aw = sg_floats(d, weights, 4, 4);
    int am = sg_floats(d, mquad, 4, 3), aup = sg_floats(d, up, 4, 3), af = sg_floats(d, floor_, 4, 3);
    int at = sg_floats(d, T, 2, 3), ati = sg_floats(d, times, 2, 1), awv = sg_floats(d, wv, 2, 1);
    int vmr = sg_png_view(d, mr, 2, 1);
    char body[8192];
    snprintf(body, sizeof body,
             "\"extensionsUsed\":[\"EXT_mesh_gpu_instancing\",\"BURNISH_metals\"],\"scene\":0,"
             "\"scenes\":[{\"nodes\":[0,1,2,3,4]}],\n"
             "\"nodes\":[{\"mesh\":0,\"extensions\":{\"BURNISH_metals\":{\"dynamic\":true},"
             "\"EXT_mesh_gpu_instancing\":{\"attributes\":{\"TRANSLATION\":%d}}}},\n"
             "{\"name\":\"skinned\",\"mesh\":1,\"skin\":0,\"translation\":[-50,0,0],"
             "\"extensions\":{\"BURNISH_metals\":{\"dynamic\":true}}},\n"
             "{\"name\":\"bone\",\"translation\":[5,0,0]},\n"
             "{\"name\":\"morph\",\"mesh\":2},{\"name\":\"floor\",\"mesh\":3}],\n"
             "\"skins\":[{\"joints\":[2]}],\n"
             "\"animations\":[{\"channels\":[{\"sampler\":0,\"target\":{\"node\":3,\"path\":\"weights\"}}],"
             "\"samplers\":[{\"input\":%d,\"output\":%d}]}],\n"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":%d,\"TEXCOORD_0\":%d},\"indices\":%d,\"material\":0}]},\n"
             "{\"primitives\":[{\"attributes\":{\"POSITION\":%d,\"JOINTS_0\":%d,\"WEIGHTS_0\":%d},\"indices\":%d,\"material\":1}]},\n"
             "{\"weights\":[0],\"primitives\":[{\"attributes\":{\"POSITION\":%d},\"indices\":%d,\"material\":1,"
             "\"targets\":[{\"POSITION\":%d}]}]},\n"
             "{\"primitives\":[{\"attributes\":{\"POSITION\":%d},\"indices\":%d,\"material\":1}]}],\n"
             "\"materials\":[{\"pbrMetallicRoughness\":{\"metallicFactor\":1,\"roughnessFactor\":0.3,"
             "\"metallicRoughnessTexture\":{\"index\":0}}},{\"pbrMetallicRoughness\":{\"metallicFactor\":0}}],\n"
             "\"samplers\":[{\"magFilter\":9729,\"minFilter\":9729,\"wrapS\":33071,\"wrapT\":33071}],\n"
             "\"textures\":[{\"source\":0,\"sampler\":0}],\"images\":[{\"bufferView\":%d,\"mimeType\":\"image/png\"}]",
             at, ati, awv, aq, au, ai, as, aj, aw, ai, am, ai, aup, af, ai, vmr);
    int ok = sg_write(d, path, body);
    free(d);
    return ok;
}

enum { RW = 60, RH = 25 };
#define R_X0 (-0.5)
#define R_Y0 (-0.5)
#define R_STEP 0.2

static void ortho_ray(void *user, int w, int h, double px, double py, double o[3], double dir[3])
{
    (void)user, (void)w, (void)h;
    o[0] = R_X0 + px * R_STEP, o[1] = R_Y0 + py * R_STEP, o[2] = 5.0;
    dir[0] = 0, dir[1] = 0, dir[2] = -1;
}

/* The pixel whose centre is nearest (x, y). */
static size_t pixel_at(double x, double y)
{
    int px = (int)lround((x - R_X0) / R_STEP), py = (int)lround((y - R_Y0) / R_STEP);
    return (size_t)py * RW + (size_t)px;
}

static int bone_moved(void *user, int node, double m[16])
{
    (void)user;
    if (node != 2)
        return 0;
    memset(m, 0, 16 * sizeof *m);
    m[0] = m[5] = m[10] = m[15] = 1;
    m[12] = 7; /* the bone at T(7,0,0) */
    return 1;
}

static void test_reference(const char *path)
{
    bn_ref_scene_desc sd;
    bn_ref_scene_desc_defaults(&sd);
    sd.input = path;
    sd.threads = 2;
    bn_ref_scene *rs = NULL;
    bn_error err = {0};
    bn_result r = bn_ref_scene_open(&sd, &rs, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r != BN_OK)
        return;
    bn_ref_scene_info info;
    bn_ref_scene_get_info(rs, &info);
    /* 2 instances x 2 + skinned 2 + morphed 2 */
    CHECK_MSG(info.dynamic_triangles == 8 && info.static_triangles == 2, "%zu dynamic, %zu static triangles",
              info.dynamic_triangles, info.static_triangles);
    for (int pass = 0; pass < 2; pass++) {
        bn_ref_frame_desc fd;
        bn_ref_frame_desc_defaults(&fd);
        fd.width = RW, fd.height = RH, fd.spp = 1;
        fd.ray = ortho_ray;
        fd.node_world = pass ? bone_moved : NULL;
        fd.time = pass ? 1.0 : 0.0;
        bn_ref_image im;
        r = bn_ref_render(rs, &fd, &im, NULL, &err);
        CHECK_MSG(r == BN_OK, "%s", err.msg);
        if (r != BN_OK)
            break;
        /* both instances, their left (m 0) and right (m 1) texels */
        for (int inst = 0; inst < 2; inst++) {
            double x0 = 3.0 * inst;
            size_t l = pixel_at(x0 + 0.1, 0.5), rr = pixel_at(x0 + 0.9, 0.5);
            CHECK_MSG(im.object[l] == 0 && im.object[rr] == 0, "instance %d: objects %d %d", inst, im.object[l], im.object[rr]);
            CHECK_MSG(!im.metal[l] && im.metal[rr], "instance %d: metal mask %d %d", inst, im.metal[l], im.metal[rr]);
        }
        CHECK(im.object[pixel_at(2.0, 0.5)] == 4); /* between the instances: the floor */
        /* the skin: posed by the bone (rest T(5,0,0), then T(7,0,0)); the node's own T(-50,0,0) ignored */
        double bx = pass ? 7.0 : 5.0;
        CHECK_MSG(im.object[pixel_at(bx + 0.5, 3.5)] == 1, "pass %d: skinned quad at x %g: object %d", pass, bx + 0.5,
                  im.object[pixel_at(bx + 0.5, 3.5)]);
        CHECK(im.object[pixel_at(pass ? 5.5 : 7.5, 3.5)] == 4);
        CHECK(im.object[pixel_at(0.5, 3.5)] == 4); /* the unposed quad's place */
        /* the morph: weight 0 at t 0 (y 0..1), 1 at t 1 (y 3..4) */
        double my = pass ? 3.5 : 0.5, other = pass ? 0.5 : 3.5;
        CHECK_MSG(im.object[pixel_at(10.5, my)] == 3, "pass %d: morph at y %g: object %d", pass, my,
                  im.object[pixel_at(10.5, my)]);
        CHECK(im.object[pixel_at(10.5, other)] == 4);
        bn_ref_image_free(&im);
    }
    bn_ref_scene_close(rs);
}

/* ---- the corpus ---- */

static int exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

/* Triangles of a mesh's area primitives. */
static size_t mesh_triangles(const bn_gltf_view *v, int mesh)
{
    size_t n = 0;
    for (size_t p = 0; p < v->meshes[mesh].primitive_count; p++) {
        const bn_gltf_primitive *pr = &v->meshes[mesh].primitives[p];
        if (pr->position < 0 || !scn_mode_has_area(pr->mode))
            continue;
        size_t ni = pr->indices >= 0 ? v->accessors[pr->indices].count : v->accessors[pr->position].count;
        n += pr->mode == BN_GLTF_MODE_TRIANGLES ? ni / 3 : (ni >= 3 ? ni - 2 : 0);
    }
    return n;
}

/* The albedo of node `node`'s triangles at texture coordinate (u, v) (TEXCOORD_0), seen from +Z; 0 if none covers it. */
static int albedo_at_uv(const scn_scene *s, int node, double u, double v, float out[3])
{
    for (size_t t = 0; t < s->tri_count; t++) {
        if (s->node[t] != node)
            continue;
        const float *a = s->uv0 + 6 * t;
        double e1u = a[2] - a[0], e1v = a[3] - a[1], e2u = a[4] - a[0], e2v = a[5] - a[1];
        double det = e1u * e2v - e2u * e1v;
        if (fabs(det) < 1e-12)
            continue;
        double du = u - a[0], dv = v - a[1];
        double b1 = (du * e2v - e2u * dv) / det, b2 = (e1u * dv - du * e1v) / det;
        if (b1 < -1e-6 || b2 < -1e-6 || b1 + b2 > 1 + 1e-6)
            continue;
        scn_surface o;
        surface_at(s, t, (float)b1, (float)b2, &o);
        memcpy(out, o.albedo, sizeof o.albedo);
        return 1;
    }
    return 0;
}

static int node_named(const bn_gltf_view *v, const char *name)
{
    for (size_t i = 0; i < v->node_count; i++)
        if (strcmp(v->nodes[i].name, name) == 0)
            return (int)i;
    return -1;
}

static void test_corpus(int *skipped)
{
    const char *inst = CORPUS "/SimpleInstancing/glTF-Binary/SimpleInstancing.glb";
    const char *skins[] = {CORPUS "/SimpleSkin/glTF/SimpleSkin.gltf", CORPUS "/RiggedFigure/glTF-Draco/RiggedFigure.gltf"};
    const char *tt = CORPUS "/TextureTransformTest/glTF/TextureTransformTest.gltf";
    if (!exists(inst) || !exists(skins[0]) || !exists(skins[1]) || !exists(tt)) {
        printf("unit_scene: the corpus is absent (%s): its checks are skipped\n", CORPUS);
        *skipped = 1;
        return;
    }
    scn_level lv;
    bn_error err = {0};
    bn_result r = load(inst, NULL, 0, &lv, &err);
    CHECK_MSG(r == BN_OK, "%s: %s", inst, err.msg);
    if (r == BN_OK) {
        size_t want = 0, instanced = 0;
        for (size_t i = 0; i < lv.view->node_count; i++)
            if (lv.in_scene[i] && lv.view->nodes[i].mesh >= 0) {
                want += lv.instance_count[i] * mesh_triangles(lv.view, lv.view->nodes[i].mesh);
                instanced += lv.view->nodes[i].instance_count;
            }
        /* the asset's README: 125 instances of one cube */
        CHECK_MSG(instanced == 125, "%zu instances", instanced);
        CHECK_MSG(lv.scene.tri_count == want && want > 0, "%zu triangles, expected %zu", lv.scene.tri_count, want);
        printf("unit_scene: SimpleInstancing: %zu instances, %zu static triangles\n", instanced, lv.scene.tri_count);
    }
    scn_level_free(&lv);
    /* skins: the load succeeds with finite bounds; a skinned mesh whose joints
     * are animated is dynamic; every skinned primitive poses at the rest pose
     * (the flattening's pose) to finite positions */
    for (int k = 0; k < 2; k++) {
        r = load(skins[k], NULL, 0, &lv, &err);
        CHECK_MSG(r == BN_OK, "%s: %s", skins[k], err.msg);
        if (r == BN_OK) {
            const bn_gltf_view *v = lv.view;
            int finite = 1;
            for (int q = 0; q < 3; q++)
                finite &= isfinite(lv.scene.bounds_min[q]) && isfinite(lv.scene.bounds_max[q]);
            CHECK_MSG(finite, "%s: bounds not finite", skins[k]);
            double *pose = scn_level_pose(&lv);
            CHECK(pose != NULL);
            size_t skinned = 0, verts = 0;
            double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
            for (size_t i = 0; pose && i < v->node_count; i++) {
                const bn_gltf_node *n = &v->nodes[i];
                if (!lv.in_scene[i] || n->skin < 0 || n->mesh < 0)
                    continue;
                skinned++;
                int joint_dyn = 0;
                for (size_t j = 0; j < v->skins[n->skin].joint_count; j++)
                    joint_dyn |= lv.node_is_dynamic[v->skins[n->skin].joints[j]] != 0;
                CHECK_MSG(!joint_dyn || lv.node_is_dynamic[i], "%s: node %zu: a dynamic joint, a static mesh", skins[k], i);
                for (size_t p = 0; p < v->meshes[n->mesh].primitive_count; p++) {
                    const bn_gltf_primitive *pr = &v->meshes[n->mesh].primitives[p];
                    size_t nv = v->accessors[pr->position].count;
                    float *pp = malloc((nv ? nv : 1) * 3 * sizeof(float));
                    bn_result pr_r = pp ? bn_gltf_pose_primitive(lv.doc, (int)i, (int)p, pose, NULL, 0, pp, NULL, nv * 3, &err)
                                        : BN_ERR_OUT_OF_MEMORY;
                    CHECK_MSG(pr_r == BN_OK, "%s: node %zu primitive %zu: %s", skins[k], i, p, err.msg);
                    for (size_t q = 0; pr_r == BN_OK && q < nv * 3; q++) {
                        finite &= isfinite(pp[q]) != 0;
                        lo[q % 3] = fmin(lo[q % 3], pp[q]);
                        hi[q % 3] = fmax(hi[q % 3], pp[q]);
                    }
                    verts += nv;
                    free(pp);
                }
            }
            free(pose);
            CHECK_MSG(skinned > 0 && verts > 0 && finite, "%s: %zu skinned nodes, %zu vertices, finite %d", skins[k], skinned,
                      verts, finite);
            printf("unit_scene: %s: %zu static triangles; %zu skinned nodes at rest, %zu vertices in (%g %g %g)..(%g %g %g)\n",
                   skins[k], lv.scene.tri_count, skinned, verts, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
        }
        scn_level_free(&lv);
    }
    /* TextureTransformTest: the asset's own markers decide. Offsets: the quads
     * cover UV 0..0.5 of UV.png, whose quadrant [0, 0.5)^2 is yellow (192,192,0)
     * and whose other quadrants have no red: with the offset applied, red is 0
 * at quad UVs (0.1, 0.1) and (0.25, 0.05) (points clear of the image's
 * white grid lines and labels, read off UV.png).
     * Rotation: the arrow of Arrow.png lies on the diagonal from the UV origin;
     * rotated, it must point at the "Correct" marker: 0.4 of the way from the
     * origin to the marker (in the quad's UV) is on the black shaft, and the
     * same along the "Not Supported" (no rotation) and "Error" (the opposite
     * rotation) markers is off the shaft (the white background or, past the
 * image's edge under the clamping sampler, its grey border: luminance > 0.5). */
    r = load(tt, NULL, 0, &lv, &err);
    CHECK_MSG(r == BN_OK, "%s: %s", tt, err.msg);
    if (r == BN_OK) {
        const char *offs[3] = {"Offset U", "Offset V", "Offset UV"};
        for (int k = 0; k < 3; k++) {
            int n = node_named(lv.view, offs[k]);
            float a[3] = {-1, -1, -1}, b[3] = {-1, -1, -1};
            int ok = n >= 0 && albedo_at_uv(&lv.scene, n, 0.1, 0.1, a) && albedo_at_uv(&lv.scene, n, 0.25, 0.05, b);
            CHECK_MSG(ok && a[0] < 0.05f && b[0] < 0.05f && a[1] + a[2] > 0.3f,
                      "%s: albedo (%g %g %g), (%g %g %g): yellow means the offset was not applied", offs[k], a[0], a[1],
                      a[2], b[0], b[1], b[2]);
        }
        int rot = node_named(lv.view, "Rotation");
        const char *markers[3] = {"Rotation - Correct", "Rotation - Not Supported", "Rotation - Error"};
        for (int k = 0; k < 3 && rot >= 0; k++) {
            int mk = node_named(lv.view, markers[k]);
            if (mk < 0) {
                CHECK_MSG(0, "no node %s", markers[k]);
                continue;
            }
            /* the marker's place on the quad (local x, y in -0.5..0.5) in the quad's UV: u = x + 0.5, v = 0.5 - y */
            double u = lv.view->nodes[mk].translation[0] + 0.5, v = 0.5 - lv.view->nodes[mk].translation[1];
            float a[3] = {-1, -1, -1};
            int ok = albedo_at_uv(&lv.scene, rot, 0.4 * u, 0.4 * v, a);
            float lum = (a[0] + a[1] + a[2]) / 3;
            CHECK_MSG(ok && (k == 0 ? lum < 0.1f : lum > 0.5f), "%s: albedo (%g %g %g) 0.4 of the way to it", markers[k],
                      a[0], a[1], a[2]);
        }
    }
    scn_level_free(&lv);
}

int main(void)
{
    mkdir(BN_TEST_TMP_DIR, 0777);
    mkdir(TMP, 0777);
    const char *p1 = TMP "/instancing.gltf", *p2 = TMP "/posed.gltf", *p3 = TMP "/textured.gltf", *p4 = TMP "/dynamic.gltf";
    CHECK(write_instancing(p1));
    test_instancing(p1);
    test_selectors(p1);
    CHECK(write_posed(p2));
    test_posed(p2);
    test_textured(p3);
    CHECK(write_dynamic(p4));
    test_reference(p4);
    int skipped = 0;
    test_corpus(&skipped);
    return bn_test_report("unit_scene");
}
