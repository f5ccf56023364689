/* unit_gltf_views.c: the loader's views of what real assets carry (texcoord
 * sets, skins, morph targets, instancing, KHR_texture_transform, image-format
 * extensions), the extension table, and posing (bn_gltf_pose_primitive,
 * bn_gltf_instance_matrix): hand-built files whose expected numbers are
 * worked out by hand below, then the corpus files
 * (../shared/data/corpus; those checks are skipped, exit 77, without it). */
#include "gltf_test.h"

#define CORPUS BN_SHARED_DATA_DIR "/corpus"

/* Float tolerance of posed values: the results are products of a few
 * doubles rounded once to float; 1e-5 absolute is ~100 float ulps at the
 * magnitudes used (|x| <= 10). */
#define POSE_TOL 1e-5

/* --------------------------------------------------------------- matrices */

static void mat_identity(double m[16])
{
    for (int k = 0; k < 16; k++)
        m[k] = k % 5 == 0;
}

static void mat_mul4(const double *a, const double *b, double *o)
{
    double t[16];
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a[k * 4 + r] * b[c * 4 + k];
            t[c * 4 + r] = s;
        }
    memcpy(o, t, sizeof t);
}

/* A node's local matrix: its matrix, else T * R * S (the rotation through
 * the rotated basis vectors, v' = v + 2w (q x v) + 2 q x (q x v), a
 * different formula from the library's). */
static void cross3(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static void quat_rotate(const double q[4], const double v[3], double o[3])
{
    double c1[3], c2[3];
    cross3(q, v, c1);
    cross3(q, c1, c2);
    for (int k = 0; k < 3; k++)
        o[k] = v[k] + 2 * q[3] * c1[k] + 2 * c2[k];
}

static void trs(const double t[3], const double q[4], const double s[3], double m[16])
{
    mat_identity(m);
    for (int c = 0; c < 3; c++) {
        double e[3] = {0, 0, 0}, r[3];
        e[c] = 1;
        quat_rotate(q, e, r);
        for (int k = 0; k < 3; k++)
            m[c * 4 + k] = r[k] * s[c];
    }
    for (int k = 0; k < 3; k++)
        m[12 + k] = t[k];
}

static void local_matrix(const bn_gltf_node *n, double m[16])
{
    if (n->has_matrix)
        memcpy(m, n->matrix, sizeof n->matrix);
    else
        trs(n->translation, n->rotation, n->scale, m);
}

/* World matrices of every node at rest (parents first, by recursion). */
static void world_of(const bn_gltf_view *v, int node, const double *parent, double *world)
{
    double l[16];
    local_matrix(&v->nodes[node], l);
    mat_mul4(parent, l, world + 16 * node);
    for (size_t c = 0; c < v->nodes[node].child_count; c++)
        world_of(v, v->nodes[node].children[c], world + 16 * node, world);
}

static double *rest_world(const bn_gltf_view *v)
{
    double *w = calloc(v->node_count * 16 + 1, sizeof *w);
    char *has_parent = calloc(v->node_count + 1, 1);
    for (size_t i = 0; i < v->node_count; i++)
        for (size_t c = 0; c < v->nodes[i].child_count; c++)
            has_parent[v->nodes[i].children[c]] = 1;
    double id[16];
    mat_identity(id);
    for (size_t i = 0; i < v->node_count; i++)
        if (!has_parent[i])
            world_of(v, (int)i, id, w);
    free(has_parent);
    return w;
}

/* ------------------------------------------------------------ hand-built */

static void put_f(unsigned char *b, size_t off, const float *f, size_t n) { memcpy(b + off, f, n * sizeof *f); }

static bn_gltf_doc *load_json(const char *name, const char *json)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", TMP, name);
    CHECK(write_text(path, json));
    return load(path);
}

/* A two-joint skin. Vertices v0 (0,0,0), v1 (1,0,0), v2 (0,2,0); normals
 * n0 (1,0,0), n1 (1,1,0)/sqrt2, n2 (0,0,1). Joints: v0 -> joint 0, v1 ->
 * joint 1, v2 -> weights 0.25/0.25 on joints 0/1 (sum 0.5, normalized to
 * 0.5/0.5). Inverse binds: joint 0 identity, joint 1 T(0,-1,0). The caller's
 * world matrices: joint 0 (node 1) Rz(90 deg), joint 1 (node 2)
 * T(5,0,0) diag(2,1,1); the mesh node (node 0) T(100,0,0), which skinning
 * ignores.
 *   M0 = Rz90:                  p -> (-y, x, z)
 *   M1 = T(5,0,0) D T(0,-1,0):  p -> (2x + 5, y - 1, z)
 *   v0 -> M0 (0,0,0) = (0,0,0);          n0 -> Rz90 (1,0,0) = (0,1,0)
 *   v1 -> M1 (1,0,0) = (7,-1,0);         n1 -> D^-T (1,1,0) = (0.5,1,0) -> /|.| = (0.4472136, 0.8944272, 0)
 *   v2 -> 0.5 M0 v2 + 0.5 M1 v2 = 0.5 (-2,0,0) + 0.5 (5,1,0) = (1.5, 0.5, 0)
 *   n2: the blended 3x3 leaves z alone: (0,0,1). */
static void write_skin_file(const char *name, int bad_joint)
{
    unsigned char b[260];
    memset(b, 0, sizeof b);
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 2, 0};
    const float r2 = (float)(1.0 / sqrt(2.0));
    const float nrm[9] = {1, 0, 0, r2, r2, 0, 0, 0, 1};
    const unsigned char joints[12] = {0, 0, 0, 0, (unsigned char)(bad_joint ? 2 : 1), 0, 0, 0, 0, 1, 0, 0};
    const float wts[12] = {1, 0, 0, 0, 1, 0, 0, 0, 0.25f, 0.25f, 0, 0};
    const float ibm[32] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,
                           1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1};
    put_f(b, 0, pos, 9);
    put_f(b, 36, nrm, 9);
    memcpy(b + 72, joints, 12);
    put_f(b, 84, wts, 12);
    put_f(b, 132, ibm, 32);
    static char uri[512], json[4096];
    strcpy(uri, "data:application/octet-stream;base64,");
    b64(b, sizeof b, uri + strlen(uri));
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0,1]}],"
             "\"nodes\":[{\"mesh\":0,\"skin\":0,\"translation\":[100,0,0]},{\"children\":[2]},{\"translation\":[0,1,0]}],"
             "\"skins\":[{\"joints\":[1,2],\"inverseBindMatrices\":4,\"skeleton\":1}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"JOINTS_0\":2,"
             "\"WEIGHTS_0\":3}}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             "\"min\":[0,0,0],\"max\":[1,2,0]},"
             "{\"bufferView\":0,\"byteOffset\":36,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5121,\"count\":3,\"type\":\"VEC4\"},"
             "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC4\"},"
             "{\"bufferView\":3,\"componentType\":5126,\"count\":2,\"type\":\"MAT4\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":72},{\"buffer\":0,\"byteOffset\":72,\"byteLength\":12},"
             "{\"buffer\":0,\"byteOffset\":84,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":132,\"byteLength\":128}],"
             "\"buffers\":[{\"byteLength\":260,\"uri\":\"%s\"}]}",
             uri);
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", TMP, name);
    CHECK(write_text(path, json));
}

static void test_pose_skin(void)
{
    char path[1024];
    write_skin_file("skin2.gltf", 0);
    snprintf(path, sizeof path, "%s/skin2.gltf", TMP);
    bn_gltf_doc *doc = load(path);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    CHECK(v->skin_count == 1 && v->skins[0].joint_count == 2 && v->skins[0].joints[0] == 1 &&
          v->skins[0].joints[1] == 2 && v->skins[0].inverse_bind_matrices == 4 && v->skins[0].skeleton == 1);
    CHECK(v->meshes[0].primitives[0].joints0 == 2 && v->meshes[0].primitives[0].weights0 == 3);
    double world[48];
    mat_identity(world);
    world[12] = 100; /* node 0: ignored by skinning */
    const double rz[16] = {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const double w1[16] = {2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1};
    memcpy(world + 16, rz, sizeof rz);
    memcpy(world + 32, w1, sizeof w1);
    float p[9], n[9];
    bn_error e = {0};
    bn_result r = bn_gltf_pose_primitive(doc, 0, 0, world, NULL, 0, p, n, 9, &e);
    CHECK_MSG(r == BN_OK, "%s", e.msg);
    const double ep[9] = {0, 0, 0, 7, -1, 0, 1.5, 0.5, 0};
    const double en[9] = {0, 1, 0, 0.4472135955, 0.894427191, 0, 0, 0, 1};
    for (int k = 0; k < 9; k++) {
        CHECK_NEAR(p[k], ep[k], POSE_TOL);
        CHECK_NEAR(n[k], en[k], POSE_TOL);
    }
    /* too small an output, a node without a mesh */
    CHECK(bn_gltf_pose_primitive(doc, 0, 0, world, NULL, 0, p, n, 8, &e) == BN_ERR_INVALID_ARG);
    CHECK(bn_gltf_pose_primitive(doc, 1, 0, world, NULL, 0, p, n, 9, &e) == BN_ERR_INVALID_ARG);
    CHECK(bn_gltf_pose_primitive(doc, 0, 1, world, NULL, 0, p, n, 9, &e) == BN_ERR_INVALID_ARG);
    bn_gltf_free(doc);

    /* a joint index past the skin's joints */
    write_skin_file("skin2_bad.gltf", 1);
    snprintf(path, sizeof path, "%s/skin2_bad.gltf", TMP);
    /* the load poses the rest pose (bn_gltf_check_bounds), so the bad joint is refused there */
    doc = NULL;
    r = bn_gltf_load(path, NULL, &doc, &e);
    CHECK_MSG(r == BN_ERR_INVALID && !doc && strstr(e.msg, "JOINTS_0") && strstr(e.msg, "names joint 2"), "%s: %s",
              bn_result_string(r), e.msg);
    bn_gltf_free(doc);
    /* with the bound check left to the caller (as the validator does), the pose refuses it */
    bn_gltf_load_options lo = {0};
    lo.skip_bounds_check = 1;
    doc = load_opt(path, &lo);
    if (!doc)
        return;
    r = bn_gltf_pose_primitive(doc, 0, 0, world, NULL, 0, p, NULL, 9, &e);
    CHECK_MSG(r == BN_ERR_INVALID && strstr(e.msg, "JOINTS_0") && strstr(e.msg, "names joint 2"), "%s: %s",
              bn_result_string(r), e.msg);
    bn_gltf_free(doc);
}

/* Morph: base positions (0,0,0), (1,0,0), (0,1,0), normals (0,0,1);
 * target 0 POSITION +(0,0,1) everywhere, NORMAL +(1,0,0) everywhere;
 * target 1 POSITION (1,0,0), (0,0,0), (0,2,0). mesh.weights (0.5, 0.25);
 * node 0 world T(0,0,10) (given by the test), node 1 weights (1, 1),
 * world identity.
 *   node 0, mesh weights: v0 = 0.5 (0,0,1) + 0.25 (1,0,0) = (0.25, 0, 0.5) + T = (0.25, 0, 10.5)
 *                         v1 = (1, 0, 0.5) + T = (1, 0, 10.5)
 *                         v2 = (0,1,0) + (0,0,0.5) + (0,0.5,0) = (0, 1.5, 10.5)
 *                         n  = (0.5, 0, 1) / |.| = (0.4472136, 0, 0.8944272)
 *   node 1, node weights: v0 = (1, 0, 1), v1 = (1, 0, 1), v2 = (0, 3, 1)
 *   node 0, weights (2) given: target 1 weight 0: v = base + (0,0,2) + T; n = (2,0,1)/sqrt5 */
static void test_pose_morph(void)
{
    unsigned char b[180];
    const float base[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const float t0[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    const float t1[9] = {1, 0, 0, 0, 0, 0, 0, 2, 0};
    const float nb[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    const float nt[9] = {1, 0, 0, 1, 0, 0, 1, 0, 0};
    put_f(b, 0, base, 9);
    put_f(b, 36, t0, 9);
    put_f(b, 72, t1, 9);
    put_f(b, 108, nb, 9);
    put_f(b, 144, nt, 9);
    static char uri[512], json[4096];
    strcpy(uri, "data:application/octet-stream;base64,");
    b64(b, sizeof b, uri + strlen(uri));
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0,1]}],"
             "\"nodes\":[{\"mesh\":0},{\"mesh\":0,\"weights\":[1,1]}],"
             "\"meshes\":[{\"weights\":[0.5,0.25],\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":3},"
             "\"targets\":[{\"POSITION\":1,\"NORMAL\":4},{\"POSITION\":2}]}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             "\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":0,\"byteOffset\":36,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":0,\"byteOffset\":72,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":0,\"byteOffset\":108,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":0,\"byteOffset\":144,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":180}],"
             "\"buffers\":[{\"byteLength\":180,\"uri\":\"%s\"}]}",
             uri);
    bn_gltf_doc *doc = load_json("morph2.gltf", json);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    const bn_gltf_primitive *pr = &v->meshes[0].primitives[0];
    CHECK(pr->target_count == 2 && pr->targets[0].position == 1 && pr->targets[0].normal == 4 &&
          pr->targets[0].tangent == -1 && pr->targets[1].position == 2 && pr->targets[1].normal == -1);
    CHECK(v->meshes[0].weight_count == 2 && v->meshes[0].weights[0] == 0.5 && v->meshes[0].weights[1] == 0.25);
    CHECK(v->nodes[0].weights == NULL && v->nodes[1].weight_count == 2 && v->nodes[1].weights[1] == 1);
    double world[32];
    mat_identity(world);
    mat_identity(world + 16);
    world[14] = 10;
    float p[9], n[9];
    bn_error e = {0};
    CHECK_MSG(bn_gltf_pose_primitive(doc, 0, 0, world, NULL, 0, p, n, 9, &e) == BN_OK, "%s", e.msg);
    const double e0[9] = {0.25, 0, 10.5, 1, 0, 10.5, 0, 1.5, 10.5};
    for (int k = 0; k < 9; k++)
        CHECK_NEAR(p[k], e0[k], POSE_TOL);
    for (int i = 0; i < 3; i++) {
        CHECK_NEAR(n[3 * i], 0.4472135955, POSE_TOL);
        CHECK_NEAR(n[3 * i + 1], 0, POSE_TOL);
        CHECK_NEAR(n[3 * i + 2], 0.894427191, POSE_TOL);
    }
    CHECK_MSG(bn_gltf_pose_primitive(doc, 1, 0, world, NULL, 0, p, NULL, 9, &e) == BN_OK, "%s", e.msg);
    const double e1[9] = {1, 0, 1, 1, 0, 1, 0, 3, 1};
    for (int k = 0; k < 9; k++)
        CHECK_NEAR(p[k], e1[k], POSE_TOL);
    const double wa[1] = {2};
    CHECK_MSG(bn_gltf_pose_primitive(doc, 0, 0, world, wa, 1, p, n, 9, &e) == BN_OK, "%s", e.msg);
    for (int i = 0; i < 3; i++) {
        CHECK_NEAR(p[3 * i], base[3 * i], POSE_TOL);
        CHECK_NEAR(p[3 * i + 1], base[3 * i + 1], POSE_TOL);
        CHECK_NEAR(p[3 * i + 2], 12, POSE_TOL);
        CHECK_NEAR(n[3 * i], 2 / sqrt(5.0), POSE_TOL);
        CHECK_NEAR(n[3 * i + 2], 1 / sqrt(5.0), POSE_TOL);
    }
    bn_gltf_free(doc);
}

/* KHR_texture_transform, the extension's own example: offset (0,1),
 * rotation pi/2, scale 0.5 "utilizes only the lower left quadrant of the
 * source image" (origin top left, v down): the corners of [0,1]^2 must map
 * onto the corners of [0,0.5] x [0.5,1]. Its texCoord override is checked
 * on the occlusion texture; the normal texture has none. */
static void test_texture_transform_example(void)
{
    char uri[256], json[4096];
    tri_data_uri(uri);
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_texture_transform\"],"
             "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":0}]}],"
             "\"materials\":[{\"emissiveTexture\":{\"index\":0,\"extensions\":{\"KHR_texture_transform\":"
             "{\"offset\":[0,1],\"rotation\":1.57079632679,\"scale\":[0.5,0.5]}}},"
             "\"occlusionTexture\":{\"index\":0,\"texCoord\":0,\"strength\":0.5,\"extensions\":"
             "{\"KHR_texture_transform\":{\"texCoord\":1}}},\"normalTexture\":{\"index\":0,\"texCoord\":1}}],"
             "\"textures\":[{}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             "\"min\":[0,0,0],\"max\":[1,1,0]},{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6}],"
             "\"buffers\":[{\"byteLength\":44,\"uri\":\"%s\"}]}",
             uri);
    bn_gltf_doc *doc = load_json("ktt_example.gltf", json);
    if (!doc)
        return;
    const bn_gltf_material *m = &bn_gltf_get_view(doc)->materials[0];
    const bn_gltf_texture_ref *t = &m->emissive_texture;
    CHECK(t->has_transform == 1 && t->texcoord == 0);
    const double corners[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
    double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
    for (int c = 0; c < 4; c++) {
        const double u = corners[c][0], w = corners[c][1];
        const double uu = t->uv_transform[0] * u + t->uv_transform[1] * w + t->uv_transform[2];
        const double vv = t->uv_transform[3] * u + t->uv_transform[4] * w + t->uv_transform[5];
        lo[0] = fmin(lo[0], uu), lo[1] = fmin(lo[1], vv), hi[0] = fmax(hi[0], uu), hi[1] = fmax(hi[1], vv);
    }
    /* tolerance: cos(1.57079632679) = 5e-12, not 0 */
    CHECK_NEAR(lo[0], 0, 1e-9);
    CHECK_NEAR(hi[0], 0.5, 1e-9);
    CHECK_NEAR(lo[1], 0.5, 1e-9);
    CHECK_NEAR(hi[1], 1, 1e-9);
    CHECK(m->occlusion_texture.texcoord == 1 && m->occlusion_texture.has_transform == 1 &&
          m->occlusion_texture.scale == 0.5);
    for (int k = 0; k < 6; k++)
        CHECK(m->occlusion_texture.uv_transform[k] == (k == 0 || k == 4 ? 1.0 : 0.0));
    CHECK(m->normal_texture.has_transform == 0 && m->normal_texture.texcoord == 1 &&
          m->normal_texture.uv_transform[0] == 1 && m->normal_texture.uv_transform[4] == 1);
    bn_gltf_free(doc);

    /* a malformed transform names its JSON pointer */
    char bad[4096], path[1024], msg[512];
    const char *key = "\"offset\":[0,1]";
    const char *o = strstr(json, key);
    snprintf(bad, sizeof bad, "%.*s\"offset\":[0,\"x\"]%s", (int)(o - json), json, o + strlen(key));
    snprintf(path, sizeof path, "%s/ktt_bad.gltf", TMP);
    CHECK(write_text(path, bad));
    bn_gltf_load_options opt = {0};
    opt.warn = on_warn;
    const bn_result r = load_code(path, &opt, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_INVALID && strstr(msg, "/materials/0/emissiveTexture/extensions/KHR_texture_transform/offset"),
              "%s: %s", bn_result_string(r), msg);
}

static void test_extension_table(void)
{
    const char *decoded[] = {"KHR_mesh_quantization", "KHR_draco_mesh_compression", "EXT_meshopt_compression",
                             "KHR_texture_transform", "EXT_mesh_gpu_instancing", "KHR_lights_punctual",
                             "KHR_materials_emissive_strength", "BURNISH_metals"};
    const char *approx[] = {"KHR_materials_clearcoat", "KHR_materials_sheen", "KHR_materials_transmission",
                            "KHR_materials_volume", "KHR_materials_specular", "KHR_materials_ior",
                            "KHR_materials_iridescence", "KHR_materials_anisotropy", "KHR_materials_dispersion",
                            "KHR_materials_unlit", "KHR_materials_variants", "KHR_animation_pointer",
                            "KHR_xmp_json_ld", "EXT_lights_image_based"};
    const char *fallback[] = {"KHR_texture_basisu", "EXT_texture_webp", "EXT_texture_avif", "MSFT_texture_dds"};
    for (size_t i = 0; i < sizeof decoded / sizeof *decoded; i++)
        CHECK_MSG(bn_gltf_extension_support(decoded[i]) == BN_GLTF_EXT_DECODED, "%s", decoded[i]);
    for (size_t i = 0; i < sizeof approx / sizeof *approx; i++) {
        CHECK_MSG(bn_gltf_extension_support(approx[i]) == BN_GLTF_EXT_APPROXIMATED, "%s", approx[i]);
        CHECK_MSG(strstr(bn_gltf_extension_note(approx[i]), "core") || strstr(bn_gltf_extension_note(approx[i]), "kept") ||
                      strstr(bn_gltf_extension_note(approx[i]), "ignored"),
                  "%s: %s", approx[i], bn_gltf_extension_note(approx[i]));
    }
    for (size_t i = 0; i < sizeof fallback / sizeof *fallback; i++)
        CHECK_MSG(bn_gltf_extension_support(fallback[i]) == BN_GLTF_EXT_FALLBACK_ONLY, "%s", fallback[i]);
    CHECK(bn_gltf_extension_support("VENDOR_made_up") == BN_GLTF_EXT_UNKNOWN);
    CHECK(bn_gltf_extension_support(NULL) == BN_GLTF_EXT_UNKNOWN);
    CHECK(bn_gltf_extension_support("khr_texture_transform") == BN_GLTF_EXT_UNKNOWN); /* names are case-sensitive */
    CHECK(strlen(bn_gltf_extension_note("VENDOR_made_up")) > 0);
    CHECK(strstr(bn_gltf_extension_note("KHR_materials_clearcoat"), "clearcoat"));
}

/* ---------------------------------------------------------------- corpus */

static int have(const char *rel, char *path, size_t cap)
{
    snprintf(path, cap, "%s/%s", CORPUS, rel);
    if (!exists(path)) {
        printf("%s: not found, skipped\n", path);
        return 0;
    }
    return 1;
}

/* SimpleSkin: skin 0 joints (1, 2), inverseBindMatrices accessor 4; the
 * primitive's JOINTS_0 = 2, WEIGHTS_0 = 3. At rest each joint's world
 * matrix times its inverse bind is the identity (the file's binds are the
 * rest pose), so the posed positions equal the stored ones. */
static void test_simple_skin(void)
{
    char path[1024];
    if (!have("SimpleSkin/glTF/SimpleSkin.gltf", path, sizeof path))
        return;
    bn_gltf_doc *doc = load(path);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    CHECK(v->skin_count == 1 && v->skins[0].joint_count == 2 && v->skins[0].joints[0] == 1 &&
          v->skins[0].joints[1] == 2 && v->skins[0].inverse_bind_matrices == 4 && v->skins[0].skeleton == -1);
    CHECK(v->nodes[0].skin == 0);
    const bn_gltf_primitive *p = &v->meshes[0].primitives[0];
    CHECK(p->joints0 == 2 && p->weights0 == 3 && p->target_count == 0 && p->targets == NULL);
    double *world = rest_world(v);
    size_t n;
    float *raw = read_f(doc, p->position, &n);
    float *posed = malloc(n * sizeof *posed);
    bn_error e = {0};
    CHECK_MSG(bn_gltf_pose_primitive(doc, 0, 0, world, NULL, 0, posed, NULL, n, &e) == BN_OK, "%s", e.msg);
    double err = 0;
    for (size_t k = 0; k < n; k++)
        err = fmax(err, fabs(posed[k] - raw[k]));
    printf("SimpleSkin: rest pose max |posed - stored| = %.3g (tol %.1g)\n", err, POSE_TOL);
    CHECK(err <= POSE_TOL);
    /* bend joint 2 (node 2) by 90 deg about z at its rest position (0,1,0):
     * a vertex bound only to joint 2 at (x, y) goes to (1 - y, x) + (0,1,0)... checked through the blend:
     * every posed vertex equals sum_k w_k M_k p computed here. */
    double bend[16] = {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1};
    memcpy(world + 32, bend, sizeof bend);
    CHECK_MSG(bn_gltf_pose_primitive(doc, 0, 0, world, NULL, 0, posed, NULL, n, &e) == BN_OK, "%s", e.msg);
    size_t nj, nw;
    float *jt = read_f(doc, p->joints0, &nj), *wt = read_f(doc, p->weights0, &nw);
    /* M_0 = identity (joint 1 at rest, its inverse bind identity); M_1 = bend * T(0,-1,0): p -> Rz90 (p - (0,1,0)) + (0,1,0) */
    err = 0;
    for (size_t i = 0; i < n / 3; i++) {
        const double x = raw[3 * i], y = raw[3 * i + 1], z = raw[3 * i + 2];
        const double m1[3] = {-(y - 1), x + 1, z};
        double s = 0, o[3] = {0, 0, 0};
        for (int c = 0; c < 4; c++)
            s += wt[4 * i + c];
        for (int c = 0; c < 4; c++) {
            const double w = wt[4 * i + c] / s;
            const int j = (int)jt[4 * i + c];
            for (int k = 0; k < 3; k++)
                o[k] += w * (j == 0 ? raw[3 * i + k] : m1[k]);
        }
        for (int k = 0; k < 3; k++)
            err = fmax(err, fabs(o[k] - posed[3 * i + k]));
    }
    printf("SimpleSkin: bent joint max |posed - expected| = %.3g (tol %.1g)\n", err, POSE_TOL);
    CHECK(err <= POSE_TOL);
    free(jt);
    free(wt);
    free(raw);
    free(posed);
    free(world);
    bn_gltf_free(doc);
}

/* AnimatedMorphCube (quantized): 2 targets (NORMAL 2, POSITION 3 and
 * NORMAL 4, POSITION 5), mesh.weights (0, 0); positions USHORT, deltas
 * SHORT, normals normalized BYTE. Posed with weights (1, 0.5) =
 * world * (base + delta0 + 0.5 delta1), from the accessors read here. */
static void test_morph_cube(void)
{
    char path[1024];
    if (!have("AnimatedMorphCube/glTF-Quantized/AnimatedMorphCube.gltf", path, sizeof path))
        return;
    bn_gltf_doc *doc = load(path);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    const bn_gltf_primitive *p = &v->meshes[0].primitives[0];
    CHECK(p->target_count == 2 && p->targets[0].normal == 2 && p->targets[0].position == 3 &&
          p->targets[1].normal == 4 && p->targets[1].position == 5);
    CHECK(v->meshes[0].weight_count == 2 && v->meshes[0].weights[0] == 0 && v->meshes[0].weights[1] == 0);
    CHECK(v->accessors[p->position].component_type == BN_GLTF_UNSIGNED_SHORT &&
          v->accessors[3].component_type == BN_GLTF_SHORT && v->accessors[0].normalized == 1);
    double *world = rest_world(v);
    size_t n, n0, n1;
    float *base = read_f(doc, p->position, &n), *d0 = read_f(doc, 3, &n0), *d1 = read_f(doc, 5, &n1);
    CHECK(n == n0 && n == n1);
    float *posed = malloc(n * sizeof *posed);
    const double w[2] = {1, 0.5};
    bn_error e = {0};
    CHECK_MSG(bn_gltf_pose_primitive(doc, 0, 0, world, w, 2, posed, NULL, n, &e) == BN_OK, "%s", e.msg);
    const double *W = world; /* node 0 */
    double err = 0, scale = 0;
    for (size_t i = 0; i < n / 3; i++) {
        double q[3];
        for (int k = 0; k < 3; k++)
            q[k] = (double)base[3 * i + k] + d0[3 * i + k] + 0.5 * d1[3 * i + k];
        for (int r = 0; r < 3; r++) {
            const double o = W[r] * q[0] + W[4 + r] * q[1] + W[8 + r] * q[2] + W[12 + r];
            err = fmax(err, fabs(o - posed[3 * i + r]));
            scale = fmax(scale, fabs(o));
        }
    }
    /* relative: the positions are quantized integers scaled by 3.6e-6 * 100 */
    printf("AnimatedMorphCube: max |posed - expected| = %.3g of max |x| %.3g\n", err, scale);
    CHECK(err <= 1e-6 * fmax(scale, 1));
    /* mesh.weights (0, 0) when none given: the base shape */
    CHECK_MSG(bn_gltf_pose_primitive(doc, 0, 0, world, NULL, 0, posed, NULL, n, &e) == BN_OK, "%s", e.msg);
    err = 0;
    for (size_t i = 0; i < n / 3; i++)
        for (int r = 0; r < 3; r++) {
            const double o = W[r] * base[3 * i] + W[4 + r] * base[3 * i + 1] + W[8 + r] * base[3 * i + 2] + W[12 + r];
            err = fmax(err, fabs(o - posed[3 * i + r]));
        }
    CHECK(err <= 1e-6 * fmax(scale, 1));
    free(base);
    free(d0);
    free(d1);
    free(posed);
    free(world);
    bn_gltf_free(doc);
}

/* SimpleInstancing: node 0 has EXT_mesh_gpu_instancing with TRANSLATION 3,
 * ROTATION 4, SCALE 5, 125 instances each; instance i's matrix is
 * T(t_i) R(q_i) S(s_i) of those accessors' elements. */
static void test_instancing(void)
{
    char path[1024];
    if (!have("SimpleInstancing/glTF-Binary/SimpleInstancing.glb", path, sizeof path))
        return;
    bn_gltf_doc *doc = load(path);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    const bn_gltf_node *nd = &v->nodes[0];
    CHECK(nd->instance_count == 125 && nd->instance_translation == 3 && nd->instance_rotation == 4 &&
          nd->instance_scale == 5);
    size_t nt, nr, ns;
    float *t = read_f(doc, 3, &nt), *q = read_f(doc, 4, &nr), *s = read_f(doc, 5, &ns);
    double err = 0;
    bn_error e = {0};
    for (size_t i = 0; i < nd->instance_count; i++) {
        double m[16], ref[16];
        CHECK_MSG(bn_gltf_instance_matrix(doc, 0, i, m, &e) == BN_OK, "%s", e.msg);
        double tt[3] = {t[3 * i], t[3 * i + 1], t[3 * i + 2]}, ss[3] = {s[3 * i], s[3 * i + 1], s[3 * i + 2]};
        double qq[4] = {q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]};
        const double len = sqrt(qq[0] * qq[0] + qq[1] * qq[1] + qq[2] * qq[2] + qq[3] * qq[3]);
        for (int k = 0; k < 4; k++)
            qq[k] /= len;
        trs(tt, qq, ss, ref);
        for (int k = 0; k < 16; k++)
            err = fmax(err, fabs(m[k] - ref[k]));
    }
    printf("SimpleInstancing: 125 instance matrices, max |lib - reference| = %.3g\n", err);
    CHECK(err <= 1e-12);
    double m[16];
    CHECK(bn_gltf_instance_matrix(doc, 0, 125, m, &e) == BN_ERR_INVALID_ARG);
    CHECK(bn_gltf_instance_matrix(doc, 1, 0, m, &e) == BN_ERR_INVALID_ARG);
    free(t);
    free(q);
    free(s);
    bn_gltf_free(doc);
}

/* TextureTransformTest: the JSON values (materials 0..5) give the matrix
 * [c sx, s sy, ox; -s sx, c sy, oy] (docs/ecosystem.md §7.2); materials 6..8
 * have none. */
static void test_texture_transform_corpus(void)
{
    char path[1024];
    if (!have("TextureTransformTest/glTF/TextureTransformTest.gltf", path, sizeof path))
        return;
    bn_gltf_doc *doc = load_noimg(path);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    CHECK(v->material_count == 9);
    const struct {
        double ox, oy, rot, sx, sy;
    } x[6] = {{0.5, 0, 0, 1, 1},   {0, 0.5, 0, 1, 1},   {0.5, 0.5, 0, 1, 1},
              {0, 0, 0.39269908169872414, 1, 1}, {0, 0, 0, 1.5, 1.5}, {-0.2, -0.1, 0.3, 1.5, 1.5}};
    for (int i = 0; i < 6 && (size_t)i < v->material_count; i++) {
        const bn_gltf_texture_ref *t = &v->materials[i].base_color_texture;
        const double c = cos(x[i].rot), s = sin(x[i].rot);
        const double ex[6] = {c * x[i].sx, s * x[i].sy, x[i].ox, -s * x[i].sx, c * x[i].sy, x[i].oy};
        CHECK_MSG(t->has_transform == 1, "material %d", i);
        for (int k = 0; k < 6; k++)
            CHECK_NEAR(t->uv_transform[k], ex[k], 1e-15);
    }
    for (size_t i = 6; i < v->material_count; i++) {
        const bn_gltf_texture_ref *t = &v->materials[i].base_color_texture;
        CHECK(t->has_transform == 0 && t->uv_transform[0] == 1 && t->uv_transform[1] == 0 &&
              t->uv_transform[2] == 0 && t->uv_transform[4] == 1);
    }
    bn_gltf_free(doc);
}

/* MultiUVTest: the emissive texture uses TEXCOORD_1; both variants. */
static void test_multi_uv(void)
{
    const char *files[2] = {"MultiUVTest/glTF-Binary/MultiUVTest.glb", "MultiUVTest/glTF-Embedded/MultiUVTest.gltf"};
    for (int f = 0; f < 2; f++) {
        char path[1024];
        if (!have(files[f], path, sizeof path))
            continue;
        bn_gltf_doc *doc = load_noimg(path);
        if (!doc)
            continue;
        const bn_gltf_view *v = bn_gltf_get_view(doc);
        const bn_gltf_primitive *p = &v->meshes[0].primitives[0];
        CHECK(p->texcoord[0] >= 0 && p->texcoord[1] >= 0 && p->texcoord[0] == p->texcoord0 &&
              p->texcoord[1] == p->texcoord1 && p->texcoord[2] == -1 && p->texcoord[7] == -1);
        CHECK(v->materials[0].emissive_texture.texcoord == 1 && v->materials[0].base_color_texture.texcoord == 0);
        CHECK(v->accessors[p->texcoord[1]].components == 2);
        bn_gltf_free(doc);
    }
}

/* AnisotropyBarnLamp (KTX2): its textures name the .ktx2 images as their
 * core source (no PNG/JPEG fallback): each texture reports
 * KHR_texture_basisu with that image and source -1. */
static void test_basisu(void)
{
    char path[1024];
    if (!have("AnisotropyBarnLamp/glTF-KTX2-Basisu/AnisotropyBarnLamp.gltf", path, sizeof path))
        return;
    g_warns = 0;
    bn_gltf_doc *doc = load_noimg(path);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    CHECK(v->texture_count == 4);
    for (size_t i = 0; i < v->texture_count; i++) {
        CHECK_MSG(strcmp(v->textures[i].image_extension, "KHR_texture_basisu") == 0 && v->textures[i].source == -1 &&
                      v->textures[i].image_extension_source == (int)i,
                  "texture %zu: \"%s\" source %d ext source %d", i, v->textures[i].image_extension,
                  v->textures[i].source, v->textures[i].image_extension_source);
    }
    CHECK(g_warns >= 4);
    bn_gltf_free(doc);
}

/* The extension form with a core fallback: KHR_texture_basisu on texture 0
 * with source 1 (KTX2), core source 0 (PNG); EXT_texture_webp on texture 1
 * with no core source. */
static void test_image_extension_forms(void)
{
    char uri[256], json[4096];
    tri_data_uri(uri);
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_texture_basisu\",\"EXT_texture_webp\"],"
             "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
             "\"images\":[{\"uri\":\"missing.png\"},{\"uri\":\"missing.ktx2\"},{\"uri\":\"missing.webp\"}],"
             "\"textures\":[{\"source\":0,\"extensions\":{\"KHR_texture_basisu\":{\"source\":1}}},"
             "{\"extensions\":{\"EXT_texture_webp\":{\"source\":2}}},{\"source\":0}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             "\"min\":[0,0,0],\"max\":[1,1,0]},{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6}],"
             "\"buffers\":[{\"byteLength\":44,\"uri\":\"%s\"}]}",
             uri);
    char path[1024];
    snprintf(path, sizeof path, "%s/imgext.gltf", TMP);
    CHECK(write_text(path, json));
    bn_gltf_doc *doc = load_noimg(path);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    CHECK(!strcmp(v->textures[0].image_extension, "KHR_texture_basisu") && v->textures[0].source == 0 &&
          v->textures[0].image_extension_source == 1);
    CHECK(!strcmp(v->textures[1].image_extension, "EXT_texture_webp") && v->textures[1].source == -1 &&
          v->textures[1].image_extension_source == 2);
    CHECK(!strcmp(v->textures[2].image_extension, "") && v->textures[2].source == 0 &&
          v->textures[2].image_extension_source == -1);
    bn_gltf_free(doc);
    /* an extension source out of range */
    char *s = strstr(json, "{\"source\":2}");
    s[10] = '7';
    CHECK(write_text(path, json));
    char msg[512];
    bn_gltf_load_options o = {0};
    o.skip_images = 1;
    const bn_result r = load_code(path, &o, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_INVALID && strstr(msg, "/textures/1/extensions/EXT_texture_webp/source"), "%s: %s",
              bn_result_string(r), msg);
}

int main(void)
{
    mkdir_p(TMP);
    test_extension_table();
    test_pose_skin();
    test_pose_morph();
    test_texture_transform_example();
    test_image_extension_forms();
    if (!exists(CORPUS)) {
        printf("unit_gltf_views: %s not found, corpus checks skipped\n", CORPUS);
        return bn_test_failures ? bn_test_report("unit_gltf_views") : 77;
    }
    test_simple_skin();
    test_morph_cube();
    test_instancing();
    test_texture_transform_corpus();
    test_multi_uv();
    test_basisu();
    return bn_test_report("unit_gltf_views");
}
