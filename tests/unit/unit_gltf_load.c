/* unit_gltf_load.c: the glTF shim (bn_gltf.h) loading the shared scenes and
 * small files written here: counts, Draco decode against the plain twins,
 * every accessor of every scene, the size limits, the raw extension JSON, the
 * documents it refuses, accessor reads. Skips (77) when ../shared/data is
 * absent. */
#include "gltf_test.h"

/* ------------------------------------------------------------------ tests */

static void test_box_variants(void)
{
    const char *variants[4] = {"glTF/Box.gltf", "glTF-Binary/Box.glb", "glTF-Embedded/Box.gltf", "glTF-Draco/Box.gltf"};
    mesh_data ref = {0};
    for (int k = 0; k < 4; k++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/Box/%s", SCENES, variants[k]);
        bn_gltf_doc *doc = load(path);
        if (!doc)
            continue;
        const bn_gltf_view *v = bn_gltf_get_view(doc);
        CHECK(v->mesh_count == 1 && v->meshes[0].primitive_count == 1);
        CHECK(v->node_count == 2 && v->material_count == 1 && v->scene_count == 1 && v->default_scene == 0);
        CHECK(!strcmp(v->materials[0].name, "Red"));
        CHECK_NEAR(v->materials[0].base_color[0], 0.800000011920929, 1e-12);
        CHECK_NEAR(v->materials[0].metallic, 0.0, 0);
        CHECK(v->is_binary == (k == 1));
        CHECK(v->nodes[0].has_matrix && v->nodes[0].matrix[6] == -1.0 && v->nodes[0].child_count == 1);
        CHECK(v->nodes[1].mesh == 0 && v->nodes[1].extensions_json == NULL && v->extensions_json == NULL);
        const bn_gltf_primitive *p = &v->meshes[0].primitives[0];
        CHECK(p->mode == BN_GLTF_MODE_TRIANGLES && p->material == 0 && p->tangent == -1 && p->texcoord0 == -1);
        CHECK(p->was_draco == (k == 3));
        CHECK(v->accessors[p->indices].count == 36 && v->accessors[p->position].count == 24);
        CHECK(v->accessors[p->position].components == 3 && v->accessors[p->position].has_min_max);
        /* bufferView targets: tinygltf swaps them on Draco decode; the shim repairs them */
        CHECK(v->buffer_views[v->accessors[p->indices].buffer_view].target == 34963);
        CHECK(v->buffer_views[v->accessors[p->position].buffer_view].target == 34962);
        if (k == 3)
            CHECK(count_str(v->extensions_required, v->extensions_required_count, "KHR_draco_mesh_compression") == 1);
        mesh_data m = get_mesh(doc, 0, 0);
        CHECK(m.nv == 24 && m.ni == 36);
        for (size_t i = 0; i < m.ni; i++)
            CHECK(m.idx[i] < 24);
        if (k == 0) {
            ref = m;
            CHECK_NEAR(m.pos[0], -0.5, 0);
        } else if (k < 3) {
            CHECK(!memcmp(ref.pos, m.pos, 72 * sizeof(float)) && !memcmp(ref.nrm, m.nrm, 72 * sizeof(float)));
            CHECK(!memcmp(ref.idx, m.idx, 36 * sizeof(uint32_t)));
            free_mesh(&m);
        } else {
            const double r = pos_range(ref.pos, ref.nv);
            compare_twins("Box-Draco vs Box", &ref, &m, r / (1 << TWIN_POS_BITS), TWIN_NORMAL_TOL, 1);
            free_mesh(&m);
        }
        bn_gltf_free(doc);
    }
    free_mesh(&ref);
}

static void test_waterbottle(void)
{
    char plain[1024], draco[1024];
    snprintf(plain, sizeof plain, "%s/WaterBottle/glTF/WaterBottle.gltf", SCENES);
    snprintf(draco, sizeof draco, "%s/WaterBottle/glTF-Draco/WaterBottle.gltf", SCENES);
    bn_gltf_doc *a = load(plain);
    bn_gltf_doc *b = load_noimg(draco);
    if (!a || !b) {
        bn_gltf_free(a);
        bn_gltf_free(b);
        return;
    }
    const bn_gltf_view *va = bn_gltf_get_view(a), *vb = bn_gltf_get_view(b);
    CHECK(va->image_count == 4 && va->texture_count == 4 && va->material_count == 1);
    for (size_t i = 0; i < va->image_count; i++) {
        CHECK(va->images[i].width == 2048 && va->images[i].height == 2048 && va->images[i].rgba8 != NULL);
        CHECK(vb->images[i].width == 0 && vb->images[i].rgba8 == NULL && strstr(vb->images[i].uri, ".png"));
    }
    CHECK(va->materials[0].base_color_texture.texture >= 0 && va->materials[0].normal_texture.texture >= 0);
    CHECK(vb->meshes[0].primitives[0].was_draco == 1 && va->meshes[0].primitives[0].was_draco == 0);
    CHECK(vb->meshes[0].primitives[0].tangent >= 0);
    mesh_data A = get_mesh(a, 0, 0), B = get_mesh(b, 0, 0);
    CHECK(A.nv == 2549 && A.ni == 13530);
    const double r = pos_range(A.pos, A.nv);
    compare_twins("WaterBottle-Draco vs WaterBottle", &A, &B, r / (1 << TWIN_POS_BITS), TWIN_NORMAL_TOL,
                  uv_range(A.uv, A.nv) / (1 << TWIN_UV_BITS));
    free_mesh(&A);
    free_mesh(&B);
    bn_gltf_free(a);
    bn_gltf_free(b);
}

static void test_other_scenes(void)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/MetalRoughSpheresNoTextures/glTF/MetalRoughSpheresNoTextures.gltf", SCENES);
    bn_gltf_doc *doc = load(path);
    if (doc) {
        const bn_gltf_view *v = bn_gltf_get_view(doc);
        CHECK(v->mesh_count == 102 && v->material_count == 98 && v->node_count == 119 && v->accessor_count == 78);
        size_t prims = 0;
        for (size_t m = 0; m < v->mesh_count; m++) {
            for (size_t p = 0; p < v->meshes[m].primitive_count; p++, prims++) {
                mesh_data d = get_mesh(doc, m, p);
                for (size_t i = 0; i < d.ni; i++)
                    if (d.idx[i] >= d.nv) {
                        CHECK_MSG(0, "mesh %zu prim %zu: index out of range", m, p);
                        break;
                    }
                free_mesh(&d);
            }
        }
        CHECK(prims == 123);
        bn_gltf_free(doc);
    }
    snprintf(path, sizeof path, "%s/CornellBox/glTF/CornellBox.gltf", SCENES);
    doc = load(path);
    if (doc) {
        const bn_gltf_view *v = bn_gltf_get_view(doc);
        CHECK(v->mesh_count == 16 && v->material_count == 4 && v->node_count == 17 && v->camera_count == 1);
        CHECK(v->cameras[0].perspective && fabs(v->cameras[0].yfov - 0.6860478808414068) < 1e-15);
        CHECK(v->cameras[0].aspect == 1.0 && v->cameras[0].znear == 0.1 && v->cameras[0].zfar == 100.0);
        CHECK(count_str(v->extensions_used, v->extensions_used_count, "KHR_materials_emissive_strength") == 1);
        int lights = 0;
        for (size_t i = 0; i < v->material_count; i++)
            if (v->materials[i].emissive_strength == 17.0) {
                lights++;
                CHECK(v->materials[i].extensions_json &&
                      strstr(v->materials[i].extensions_json, "KHR_materials_emissive_strength"));
            }
        CHECK(lights == 1);
        bn_gltf_free(doc);
    }
    snprintf(path, sizeof path, "%s/Zdm2/glTF-Binary/zdm2.glb", SCENES);
    doc = load(path);
    if (doc) {
        const bn_gltf_view *v = bn_gltf_get_view(doc);
        CHECK(v->is_binary && v->mesh_count == 1 && v->meshes[0].primitive_count == 1 && v->material_count == 0);
        CHECK(v->buffer_count == 1 && v->buffers[0].uri[0] == '\0');
        CHECK(v->node_count == 1 && fabs(v->nodes[0].rotation[0] - 0.7071068286895752) < 1e-15);
        const bn_gltf_primitive *p = &v->meshes[0].primitives[0];
        CHECK(p->material == -1 && p->normal >= 0 && p->texcoord0 >= 0);
        CHECK(v->accessors[p->indices].component_type == BN_GLTF_UNSIGNED_INT);
        mesh_data d = get_mesh(doc, 0, 0);
        CHECK_MSG(d.ni / 3 == 58772, "Zdm2: %zu triangles", d.ni / 3);
        CHECK(d.nv == 87822);
        uint32_t mx = 0;
        for (size_t i = 0; i < d.ni; i++)
            mx = d.idx[i] > mx ? d.idx[i] : mx;
        CHECK(mx < d.nv);
        const bn_gltf_accessor *pa = &v->accessors[p->position];
        for (int c = 0; c < 3; c++) {
            float lo = FLT_MAX, hi = -FLT_MAX;
            for (size_t i = 0; i < d.nv; i++) {
                lo = fminf(lo, d.pos[3 * i + c]);
                hi = fmaxf(hi, d.pos[3 * i + c]);
            }
            CHECK(lo == (float)pa->min[c] && hi == (float)pa->max[c]);
        }
        free_mesh(&d);
        bn_gltf_free(doc);
    }
}

/* Every .gltf/.glb under the shared scenes loads, and every accessor reads. */
static int g_scene_files;
static void load_all_under(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char p[2048];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        struct stat st;
        if (stat(p, &st) != 0)
            continue;
        if (S_ISDIR(st.st_mode)) {
            load_all_under(p);
            continue;
        }
        const size_t n = strlen(p);
        if (!(n > 5 && !strcmp(p + n - 5, ".gltf")) && !(n > 4 && !strcmp(p + n - 4, ".glb")))
            continue;
        g_scene_files++;
        bn_gltf_doc *doc = load_noimg(p);
        if (!doc)
            continue;
        const bn_gltf_view *v = bn_gltf_get_view(doc);
        for (size_t i = 0; i < v->accessor_count; i++) {
            size_t cnt;
            free(read_f(doc, (int)i, &cnt));
        }
        for (size_t m = 0; m < v->mesh_count; m++)
            for (size_t k = 0; k < v->meshes[m].primitive_count; k++)
                if (v->meshes[m].primitives[k].indices >= 0) {
                    size_t cnt;
                    free(read_i(doc, v->meshes[m].primitives[k].indices, &cnt));
                }
        bn_gltf_free(doc);
    }
    closedir(d);
}

static void test_all_scenes(void)
{
    g_scene_files = 0;
    load_all_under(SCENES);
    printf("all scenes: %d glTF files loaded\n", g_scene_files);
    CHECK(g_scene_files >= 9);
}

/* Files of 2 GiB and more are refused before reading (tinygltf lengths are
 * 32-bit); a sparse file costs no disk space. */
static void test_size_limits(void)
{
    const char *dir = fresh_dir("huge");
    char p[1200];
    snprintf(p, sizeof p, "%s/huge.glb", dir);
    FILE *f = fopen(p, "wb");
    CHECK(f != NULL);
    if (!f)
        return;
    fwrite("glTF", 1, 4, f);
    fclose(f);
    if (truncate(p, (off_t)1 << 31) != 0) {
        printf("size limit test skipped: cannot make a sparse 2 GiB file\n");
        return;
    }
    char msg[BN_ERROR_MSG_MAX];
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_UNSUPPORTED);
    bn_gltf_load_options o = {0};
    o.max_file_bytes = (size_t)1 << 40; /* clamped to 2 GiB - 1 */
    CHECK(load_code(p, &o, msg, sizeof msg) == BN_ERR_UNSUPPORTED);
    unlink(p);
}

/* The raw "extensions" text (nlohmann's compact form: members sorted by
 * name) keeps what tinygltf's Value loses: 64-bit integers, empty objects
 * and arrays, nulls. These strings are written in that canonical form, so
 * they must come back byte for byte. */
#define RAW_ROOT "{\"BURNISH_metals\":{\"big\":3000000000,\"e\":{},\"l\":[],\"n\":null,\"nested\":{\"a\":{\"b\":[1,2.5,{\"c\":-4000000000}]}}}}"
#define RAW_MAT "{\"BURNISH_metals\":{\"lut\":[0.5,0.25],\"x\":{\"y\":{\"z\":{}}}},\"KHR_materials_unlit\":{}}"
#define RAW_NODE "{\"BURNISH_metals\":{\"probe\":3000000000}}"

static void check_raw(const bn_gltf_doc *doc, const char *label)
{
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    CHECK_MSG(v->extensions_json && !strcmp(v->extensions_json, RAW_ROOT), "%s: root %s", label,
              v->extensions_json ? v->extensions_json : "(null)");
    CHECK_MSG(v->materials[0].extensions_json && !strcmp(v->materials[0].extensions_json, RAW_MAT), "%s: mat %s",
              label, v->materials[0].extensions_json ? v->materials[0].extensions_json : "(null)");
    CHECK_MSG(v->nodes[0].extensions_json && !strcmp(v->nodes[0].extensions_json, RAW_NODE), "%s: node %s", label,
              v->nodes[0].extensions_json ? v->nodes[0].extensions_json : "(null)");
    CHECK(v->nodes[1].extensions_json == NULL);
}

static void test_raw_extensions(void)
{
    const char *dir = fresh_dir("raw");
    char path[1024], uri[256], out[1024];
    tri_data_uri(uri);
    snprintf(path, sizeof path, "%s/raw.gltf", dir);
    write_tri_gltf(path, uri,
                   "\"extensionsUsed\":[\"BURNISH_metals\",\"KHR_materials_unlit\"],"
                   "\"extensionsRequired\":[\"BURNISH_metals\"],\"extensions\":" RAW_ROOT ",",
                   RAW_MAT, RAW_NODE, NULL);
    bn_gltf_doc *doc = load(path);
    if (!doc)
        return;
    check_raw(doc, "loaded");
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    CHECK(count_str(v->extensions_required, v->extensions_required_count, "BURNISH_metals") == 1);
    CHECK(!strncmp(v->buffers[0].uri, "data:", 5));
    /* saved without an edit: the raw text is written back as it was */
    const char *outs[2] = {"out.gltf", "out.glb"};
    for (int k = 0; k < 2; k++) {
        snprintf(out, sizeof out, "%s/%s", dir, outs[k]);
        bn_error e = {0};
        CHECK_MSG(bn_gltf_save(doc, NULL, out, &e) == BN_OK, "save %s: %s", out, e.msg);
        bn_gltf_doc *d2 = load(out);
        if (!d2)
            continue;
        check_raw(d2, outs[k]);
        const bn_gltf_view *v2 = bn_gltf_get_view(d2);
        CHECK(count_str(v2->extensions_used, v2->extensions_used_count, "BURNISH_metals") == 1);
        CHECK(count_str(v2->extensions_used, v2->extensions_used_count, "KHR_materials_unlit") == 1);
        CHECK(count_str(v2->extensions_required, v2->extensions_required_count, "BURNISH_metals") == 0);
        bn_gltf_free(d2);
    }
    /* an edit of the node only: root and material stay byte for byte */
    const char *node_json[2] = {"{\"probe\":1}", NULL};
    bn_gltf_edit ed = {0};
    ed.node_extension_json = node_json;
    snprintf(out, sizeof out, "%s/edit.gltf", dir);
    bn_error e = {0};
    CHECK_MSG(bn_gltf_save(doc, &ed, out, &e) == BN_OK, "save %s: %s", out, e.msg);
    bn_gltf_doc *d3 = load(out);
    if (d3) {
        const bn_gltf_view *v3 = bn_gltf_get_view(d3);
        CHECK(v3->extensions_json && !strcmp(v3->extensions_json, RAW_ROOT));
        CHECK(v3->materials[0].extensions_json && !strcmp(v3->materials[0].extensions_json, RAW_MAT));
        CHECK_MSG(v3->nodes[0].extensions_json && !strcmp(v3->nodes[0].extensions_json, "{\"BURNISH_metals\":{\"probe\":1}}"),
                  "node: %s", v3->nodes[0].extensions_json ? v3->nodes[0].extensions_json : "(null)");
        bn_gltf_free(d3);
    }
    bn_gltf_free(doc);

    /* tinygltf writes an empty scene as null; the shim writes {} */
    snprintf(path, sizeof path, "%s/scene.gltf", dir);
    CHECK(write_text(path, "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{}]}"));
    doc = load(path);
    if (doc) {
        snprintf(out, sizeof out, "%s/scene-out.gltf", dir);
        CHECK(bn_gltf_save(doc, NULL, out, &e) == BN_OK);
        size_t n;
        char *t = (char *)bn_test_read_file(out, &n);
        CHECK(t && !strstr(t, "null"));
        free(t);
        bn_gltf_doc *d4 = load(out);
        CHECK(d4 && bn_gltf_get_view(d4)->scene_count == 1 && bn_gltf_get_view(d4)->buffer_count == 0);
        bn_gltf_free(d4);
        bn_gltf_free(doc);
    }
}

/* Documents tinygltf would accept (or crash on) that the shim refuses. */
static void test_invalid_documents(void)
{
    const char *dir = fresh_dir("invalid");
    char uri[256], p[1200], msg[BN_ERROR_MSG_MAX];
    tri_data_uri(uri);
    /* a cycle: 0 -> 1 -> 0 */
    snprintf(p, sizeof p, "%s/cycle.gltf", dir);
    CHECK(write_text(p, "{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"children\":[1]},{\"children\":[0]}]}"));
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    CHECK_MSG(strstr(msg, "cycle") != NULL, "%s", msg);
    snprintf(p, sizeof p, "%s/parents.gltf", dir);
    CHECK(write_text(p, "{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"children\":[2]},{\"children\":[2]},{}]}"));
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    snprintf(p, sizeof p, "%s/self.gltf", dir);
    CHECK(write_text(p, "{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"children\":[0]}]}"));
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    /* references out of range */
    snprintf(p, sizeof p, "%s/mesh.gltf", dir);
    CHECK(write_text(p, "{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"mesh\":5}]}"));
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    CHECK_MSG(strstr(msg, "/nodes/0/mesh") != NULL, "%s", msg);
    /* an index beyond int: tinygltf would cast 4294967296 to 0 */
    snprintf(p, sizeof p, "%s/bigindex.gltf", dir);
    write_tri_gltf(p, uri, NULL, NULL, NULL, "\"textures\":[{\"source\":4294967296}],");
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    /* bufferView past its buffer (tinygltf reads image bytes from it unchecked) */
    snprintf(p, sizeof p, "%s/view.gltf", dir);
    write_tri_gltf(p, uri, NULL, NULL, NULL,
                   "\"images\":[{\"bufferView\":2,\"mimeType\":\"image/png\"}],\"extras\":{\"x\":1},");
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    /* deep nesting in extras (tinygltf converts it recursively) */
    char deep[2048] = "\"extras\":";
    for (int i = 0; i < 300; i++)
        strcat(deep, "[");
    for (int i = 0; i < 300; i++)
        strcat(deep, "]");
    strcat(deep, ",");
    snprintf(p, sizeof p, "%s/deep.gltf", dir);
    write_tri_gltf(p, uri, deep, NULL, NULL, NULL);
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    /* not JSON, not glTF */
    snprintf(p, sizeof p, "%s/garbage.gltf", dir);
    CHECK(write_text(p, "{\"asset\":"));
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_PARSE);
    snprintf(p, sizeof p, "%s/noversion.gltf", dir);
    CHECK(write_text(p, "{\"nodes\":[]}"));
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_PARSE);
    snprintf(p, sizeof p, "%s/v1.glb", dir);
    CHECK(write_all(p, "glTF\x01\0\0\0\x18\0\0\0\x04\0\0\0JSON{}  ", 24));
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_UNSUPPORTED);
    snprintf(p, sizeof p, "%s/nothere.gltf", dir);
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_IO);
}

static void test_accessor_reads(void)
{
    const char *dir = fresh_dir("acc");
    unsigned char buf[80] = {0};
    /* bv0 @0: u8 normalized VEC2 x2 */
    buf[0] = 0;
    buf[1] = 255;
    buf[2] = 128;
    buf[3] = 64;
    /* bv1 @4: i16 normalized SCALAR x3 */
    const int16_t s16[3] = {-32768, 32767, 0};
    memcpy(buf + 4, s16, 6);
    /* bv2 @12: float VEC3 x2, stride 16 */
    const float v3[8] = {1, 2, 3, 99, 4, 5, 6, 99};
    memcpy(buf + 12, v3, 28);
    /* bv3 @40: float SCALAR x4; bv4 @56: sparse indices u8 {1,3}, values {20,40} at +4 */
    const float base[4] = {1, 2, 3, 4}, sv[2] = {20, 40};
    memcpy(buf + 40, base, 16);
    buf[56] = 1;
    buf[57] = 3;
    memcpy(buf + 60, sv, 8);
    /* bv5 @68: u8 indices */
    buf[68] = 0;
    buf[69] = 1;
    buf[70] = 2;
    /* bv6 @72: MAT2 of u8, columns padded to 4 bytes */
    buf[72] = 1;
    buf[73] = 2;
    buf[76] = 3;
    buf[77] = 4;
    char uri[256];
    strcpy(uri, "data:application/octet-stream;base64,");
    b64(buf, 80, uri + strlen(uri));
    /* the valid accessors (0..6), and four that lie about their storage: each of those makes
     * the load refuse the file (every accessor is read at load: docs/conventions.md §4.1) */
    static const char *const good[] = {
        "{\"bufferView\":0,\"componentType\":5121,\"normalized\":true,\"count\":2,\"type\":\"VEC2\"}",
        "{\"bufferView\":1,\"componentType\":5122,\"normalized\":true,\"count\":3,\"type\":\"SCALAR\"}",
        "{\"bufferView\":2,\"componentType\":5126,\"count\":2,\"type\":\"VEC3\"}",
        "{\"bufferView\":3,\"componentType\":5126,\"count\":4,\"type\":\"SCALAR\",\"sparse\":{\"count\":2,"
        "\"indices\":{\"bufferView\":4,\"componentType\":5121},\"values\":{\"bufferView\":4,\"byteOffset\":4}}}",
        "{\"bufferView\":5,\"componentType\":5121,\"count\":3,\"type\":\"SCALAR\"}",
        "{\"componentType\":5126,\"count\":3,\"type\":\"SCALAR\"}",
        "{\"bufferView\":6,\"componentType\":5121,\"count\":1,\"type\":\"MAT2\"}",
    };
    static const struct { const char *acc, *why; } bad[] = {
        {"{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}", "past its bufferView"},
        {"{\"bufferView\":0,\"componentType\":5126,\"count\":4611686018427387904,\"type\":\"VEC4\"}",
         "count * 16 overflows"},
        {"{\"bufferView\":3,\"componentType\":5126,\"count\":1,\"type\":\"SCALAR\",\"sparse\":{\"count\":2,"
         "\"indices\":{\"bufferView\":4,\"componentType\":5121},\"values\":{\"bufferView\":4,\"byteOffset\":4}}}",
         "sparse.count > count"},
        {"{\"bufferView\":1,\"byteOffset\":2,\"componentType\":5126,\"count\":2,\"type\":\"SCALAR\"}",
         "offset 2 + 8 > 6"},
    };
    char accs[4096] = "";
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
        strcat(accs, i ? "," : "");
        strcat(accs, good[i]);
    }
    static const char views[] =
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":4},{\"buffer\":0,\"byteOffset\":4,\"byteLength\":6},"
        "{\"buffer\":0,\"byteOffset\":12,\"byteLength\":28,\"byteStride\":16},"
        "{\"buffer\":0,\"byteOffset\":40,\"byteLength\":16},{\"buffer\":0,\"byteOffset\":56,\"byteLength\":12},"
        "{\"buffer\":0,\"byteOffset\":68,\"byteLength\":3},{\"buffer\":0,\"byteOffset\":72,\"byteLength\":8}]";
    char json[8192], path[1024], msg[BN_ERROR_MSG_MAX];
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        snprintf(json, sizeof json,
                 "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":80,\"uri\":\"%s\"}],%s,"
                 "\"accessors\":[%s,%s]}",
                 uri, views, accs, bad[k].acc);
        snprintf(path, sizeof path, "%s/bad%zu.gltf", dir, k);
        CHECK(write_text(path, json));
        const bn_result r = load_code(path, NULL, msg, sizeof msg);
        CHECK_MSG((r == BN_ERR_INVALID || r == BN_ERR_OVERFLOW) && strstr(msg, "/accessors/7"), "%s (%s): %s", path,
                  bad[k].why, msg);
    }
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":80,\"uri\":\"%s\"}],%s,"
             "\"accessors\":[%s]}",
             uri, views, accs);
    snprintf(path, sizeof path, "%s/acc.gltf", dir);
    CHECK(write_text(path, json));
    bn_gltf_doc *doc = load(path);
    if (!doc)
        return;
    float f[16];
    uint32_t u[8];
    bn_error e = {0};
    CHECK(bn_gltf_accessor_read_float(doc, 0, f, 16, &e) == BN_OK);
    CHECK(f[0] == 0.0f && f[1] == 1.0f && fabsf(f[2] - 128.0f / 255.0f) < 1e-7f && fabsf(f[3] - 64.0f / 255.0f) < 1e-7f);
    CHECK(bn_gltf_accessor_read_float(doc, 1, f, 16, &e) == BN_OK);
    CHECK(f[0] == -1.0f && f[1] == 1.0f && f[2] == 0.0f);
    CHECK(bn_gltf_accessor_read_float(doc, 2, f, 16, &e) == BN_OK);
    CHECK(f[0] == 1 && f[2] == 3 && f[3] == 4 && f[5] == 6);
    CHECK(bn_gltf_accessor_read_float(doc, 3, f, 16, &e) == BN_OK);
    CHECK(f[0] == 1 && f[1] == 20 && f[2] == 3 && f[3] == 40);
    CHECK(bn_gltf_get_view(doc)->accessors[3].sparse == 1);
    CHECK(bn_gltf_accessor_read_index(doc, 4, u, 8, &e) == BN_OK && u[0] == 0 && u[1] == 1 && u[2] == 2);
    CHECK(bn_gltf_accessor_read_float(doc, 4, f, 16, &e) == BN_OK && f[2] == 2.0f);
    CHECK(bn_gltf_accessor_read_float(doc, 5, f, 16, &e) == BN_OK && f[0] == 0 && f[2] == 0);
    CHECK(bn_gltf_accessor_read_float(doc, 6, f, 16, &e) == BN_OK);
    CHECK(f[0] == 1 && f[1] == 2 && f[2] == 3 && f[3] == 4);
    CHECK(bn_gltf_accessor_read_index(doc, 2, u, 8, &e) == BN_ERR_INVALID);   /* float is not an index type */
    CHECK(bn_gltf_accessor_read_float(doc, 2, f, 5, &e) == BN_ERR_INVALID_ARG);
    CHECK(bn_gltf_accessor_read_float(doc, -1, f, 16, &e) == BN_ERR_INVALID_ARG);
    CHECK(bn_gltf_accessor_read_float(doc, 7, f, 16, &e) == BN_ERR_INVALID_ARG);
    CHECK(bn_gltf_get_view(doc)->accessor_count == 7);
    /* a sparse accessor is written dense */
    char out[1024];
    snprintf(out, sizeof out, "%s/dense.glb", dir);
    CHECK_MSG(bn_gltf_save(doc, NULL, out, &e) == BN_OK, "%s", e.msg);
    bn_gltf_doc *d2 = load(out);
    if (d2) {
        CHECK(bn_gltf_get_view(d2)->accessors[3].sparse == 0);
        CHECK(bn_gltf_accessor_read_float(d2, 3, f, 16, &e) == BN_OK && f[1] == 20 && f[3] == 40 && f[2] == 3);
        CHECK(bn_gltf_accessor_read_float(d2, 0, f, 16, &e) == BN_OK && f[1] == 1.0f);
        CHECK(bn_gltf_accessor_read_float(d2, 6, f, 16, &e) == BN_OK && f[3] == 4);
        bn_gltf_free(d2);
    }
    bn_gltf_free(doc);
}


int main(void)
{
    if (gltf_test_begin("unit_gltf_load"))
        return 77;
    test_box_variants();
    test_waterbottle();
    test_other_scenes();
    test_all_scenes();
    test_size_limits();
    test_raw_extensions();
    test_invalid_documents();
    test_accessor_reads();
    return bn_test_report("unit_gltf_load");
}
