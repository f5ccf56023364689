/* unit_gltf_save.c: the glTF shim (bn_gltf.h) saving: round trips of edited
 * scenes, refused edits, overwriting the input and unwritable outputs, URI
 * escapes, EXR images. Skips (77) when ../shared/data is absent. */
#include "gltf_test.h"

static int edit_count_burnish(const bn_gltf_view *v) { return count_str(v->extensions_used, v->extensions_used_count, "BURNISH_metals"); }

/* The compression roundtrip() asks for (KEEP, the default, would keep a Draco
 * input compressed: unit_gltf_save_compress covers that). */
static bn_gltf_compression g_compression = BN_GLTF_COMPRESS_KEEP;

static void roundtrip(const char *src, const char *out_name, int material, int node)
{
    bn_gltf_doc *doc = load_noimg(src);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    const size_t nacc = v->accessor_count;
    const char *root = "{\"version\":\"1.0\",\"big\":3000000000,\"x\":0.25,\"nested\":{\"k\":[1,2,3],\"s\":\"\\u00e9t\\u00e9\"}}";
    const char **mats = calloc(v->material_count, sizeof *mats);
    const char **nodes = calloc(v->node_count, sizeof *nodes);
    double (*bc)[4] = calloc(v->material_count, sizeof *bc);
    int *bcs = calloc(v->material_count, sizeof *bcs);
    mats[material] = "{\"ior\":[0.2,0.9,1.1],\"k\":[3.9,2.4,2.2]}";
    nodes[node] = "{\"probe\":0}";
    bc[material][0] = 0.9;
    bc[material][1] = 0.7;
    bc[material][2] = 0.2;
    bc[material][3] = 1;
    bcs[material] = 1;
    float a0[15], a1[3] = {1.5f, -2.0f, 1e-3f};
    for (int i = 0; i < 15; i++)
        a0[i] = (float)i * 0.5f - 1.0f;
    bn_gltf_new_accessor na[2] = {{a0, 5, 3, "vpl_position"}, {a1, 3, 1, NULL}};
    bn_gltf_edit ed = {0};
    ed.root_extension_json = root;
    ed.material_extension_json = mats;
    ed.node_extension_json = nodes;
    ed.base_color = (const double(*)[4])bc;
    ed.base_color_set = bcs;
    ed.new_accessors = na;
    ed.new_accessor_count = 2;
    ed.generator = "burnish unit_gltf";
    ed.compression = g_compression;
    char out[1024];
    snprintf(out, sizeof out, "%s/%s", fresh_dir(out_name), out_name);
    bn_error e = {0};
    CHECK_MSG(bn_gltf_save(doc, &ed, out, &e) == BN_OK, "save %s: %s", out, e.msg);
    bn_gltf_doc *d2 = load_noimg(out);
    if (d2) {
        const bn_gltf_view *w = bn_gltf_get_view(d2);
        CHECK(w->accessor_count == nacc + 2 && w->mesh_count == v->mesh_count && w->node_count == v->node_count);
        CHECK(w->material_count == v->material_count && w->camera_count == v->camera_count);
        CHECK(!strcmp(w->generator, "burnish unit_gltf"));
        CHECK_MSG(w->extensions_json && !strcmp(w->extensions_json,
                                                "{\"BURNISH_metals\":{\"big\":3000000000.0,\"nested\":{\"k\":[1,2,3],"
                                                "\"s\":\"\xc3\xa9t\xc3\xa9\"},\"version\":\"1.0\",\"x\":0.25}}"),
                  "root %s", w->extensions_json ? w->extensions_json : "(null)");
        CHECK_MSG(w->materials[material].extensions_json &&
                      strstr(w->materials[material].extensions_json,
                             "\"BURNISH_metals\":{\"ior\":[0.2,0.9,1.1],\"k\":[3.9,2.4,2.2]}"),
                  "material %s", w->materials[material].extensions_json ? w->materials[material].extensions_json : "");
        CHECK(w->materials[material].emissive_strength == v->materials[material].emissive_strength);
        CHECK(w->nodes[node].extensions_json && strstr(w->nodes[node].extensions_json, "\"BURNISH_metals\":{\"probe\":0}"));
        CHECK(w->materials[material].base_color[0] == 0.9 && w->materials[material].base_color[2] == 0.2);
        CHECK(edit_count_burnish(w) == 1);
        CHECK(count_str(w->extensions_required, w->extensions_required_count, "BURNISH_metals") == 0);
        for (size_t i = 0; i < v->extensions_used_count; i++) /* Draco input is written uncompressed (NONE) */
            CHECK(count_str(w->extensions_used, w->extensions_used_count, v->extensions_used[i]) ==
                  (strcmp(v->extensions_used[i], "KHR_draco_mesh_compression") != 0));
        const bn_gltf_accessor *x0 = &w->accessors[nacc], *x1 = &w->accessors[nacc + 1];
        CHECK(x0->count == 5 && x0->components == 3 && x0->component_type == BN_GLTF_FLOAT && !strcmp(x0->name, "vpl_position"));
        CHECK(x0->has_min_max && x0->min[0] == -1.0 && x0->max[2] == 6.0 && x0->min[2] == 0.0);
        CHECK(x1->count == 3 && x1->components == 1 && x1->has_min_max && x1->min[0] == -2.0 && x1->max[0] == 1.5);
        size_t n;
        float *r0 = read_f(d2, (int)nacc, &n);
        CHECK(r0 && n == 15 && !memcmp(r0, a0, sizeof a0));
        free(r0);
        float *r1 = read_f(d2, (int)nacc + 1, &n);
        CHECK(r1 && n == 3 && !memcmp(r1, a1, sizeof a1));
        free(r1);
        CHECK(w->buffer_count == 1);
        CHECK(w->is_binary == (strstr(out_name, ".glb") != NULL));
        if (w->is_binary)
            CHECK(w->buffers[0].uri[0] == '\0');
        else
            CHECK(strstr(w->buffers[0].uri, ".bin") != NULL);
        for (size_t m = 0; m < v->mesh_count; m++)
            for (size_t p = 0; p < v->meshes[m].primitive_count; p++) {
                mesh_data A = get_mesh(doc, m, p), B = get_mesh(d2, m, p);
                CHECK(A.nv == B.nv && A.ni == B.ni && !memcmp(A.pos, B.pos, A.nv * 3 * sizeof(float)));
                CHECK(!memcmp(A.idx, B.idx, A.ni * sizeof(uint32_t)));
                free_mesh(&A);
                free_mesh(&B);
            }
        /* a second generation without edit is identical */
        char out2[1100];
        snprintf(out2, sizeof out2, "%s.2%s", out, strstr(out_name, ".glb") ? ".glb" : ".gltf");
        CHECK_MSG(bn_gltf_save(d2, NULL, out2, &e) == BN_OK, "%s", e.msg);
        bn_gltf_doc *d3 = load_noimg(out2);
        if (d3) {
            const bn_gltf_view *z = bn_gltf_get_view(d3);
            CHECK(z->extensions_json && !strcmp(z->extensions_json, w->extensions_json));
            CHECK(z->materials[material].extensions_json &&
                  !strcmp(z->materials[material].extensions_json, w->materials[material].extensions_json));
            CHECK(z->accessor_count == w->accessor_count && edit_count_burnish(z) == 1);
            bn_gltf_free(d3);
        }
        bn_gltf_free(d2);
    }
    free(mats);
    free(nodes);
    free(bc);
    free(bcs);
    bn_gltf_free(doc);
}

static void test_roundtrips(void)
{
    char box[1024], cornell[1024], bottle[1024];
    snprintf(box, sizeof box, "%s/Box/glTF/Box.gltf", SCENES);
    snprintf(cornell, sizeof cornell, "%s/CornellBox/glTF/CornellBox.gltf", SCENES);
    snprintf(bottle, sizeof bottle, "%s/WaterBottle/glTF-Draco/WaterBottle.gltf", SCENES);
    roundtrip(box, "box.gltf", 0, 1);
    roundtrip(box, "box.glb", 0, 0);
    /* CornellBox material 3 is the light: its KHR_materials_emissive_strength stays */
    bn_gltf_doc *c = load(cornell);
    int light = 0;
    if (c) {
        for (size_t i = 0; i < bn_gltf_get_view(c)->material_count; i++)
            if (bn_gltf_get_view(c)->materials[i].emissive_strength == 17.0)
                light = (int)i;
        bn_gltf_free(c);
    }
    roundtrip(cornell, "cornell.gltf", light, 3);
    roundtrip(cornell, "cornell.glb", light, 16);
    /* Draco-decoded input saved uncompressed (NONE), with its images (copied / embedded) */
    g_compression = BN_GLTF_COMPRESS_NONE;
    roundtrip(bottle, "bottle.gltf", 0, 0);
    roundtrip(bottle, "bottle.glb", 0, 0);
    g_compression = BN_GLTF_COMPRESS_KEEP;
    char p[1100];
    snprintf(p, sizeof p, "%s/bottle.gltf/WaterBottle_normal.png", TMP);
    CHECK(exists(p));
    snprintf(p, sizeof p, "%s/bottle.glb/bottle.glb", TMP);
    bn_gltf_doc *g = load(p);
    if (g) {
        const bn_gltf_view *v = bn_gltf_get_view(g);
        CHECK(v->image_count == 4 && v->meshes[0].primitives[0].was_draco == 0);
        CHECK(count_str(v->extensions_used, v->extensions_used_count, "KHR_draco_mesh_compression") == 0);
        CHECK(v->extensions_required_count == 0);
        for (size_t i = 0; i < v->image_count; i++)
            CHECK(v->images[i].buffer_view >= 0 && v->images[i].uri[0] == '\0' &&
                  !strcmp(v->images[i].mime_type, "image/png") && v->images[i].width == 2048);
        bn_gltf_free(g);
    }
}

static void test_bad_edits(void)
{
    char src[1024], out[1024];
    snprintf(src, sizeof src, "%s/Box/glTF/Box.gltf", SCENES);
    bn_gltf_doc *doc = load(src);
    if (!doc)
        return;
    const char *dir = fresh_dir("bad");
    snprintf(out, sizeof out, "%s/out.gltf", dir);
    const char *bad[] = {"{\"a\":NaN}", "{\"a\":Infinity}", "{\"a\":-Infinity}", "{\"a\":1e400}", "{\"a\":-1e999}",
                         "{\"a\":[]}", "{\"a\":{}}", "{\"a\":null}", "{\"a\":1", "[1]", "\"text\"", "",
                         "{\"a\":9007199254740993}", "{\"a\":[1,{\"b\":[]}]}"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        bn_gltf_edit ed = {0};
        ed.root_extension_json = bad[i];
        bn_error e = {0};
        CHECK_MSG(bn_gltf_save(doc, &ed, out, &e) == BN_ERR_INVALID, "edit %s accepted", bad[i]);
        const char *mats[1] = {bad[i]};
        bn_gltf_edit em = {0};
        em.material_extension_json = mats;
        CHECK(bn_gltf_save(doc, &em, out, &e) == BN_ERR_INVALID);
    }
    float nanf_[3] = {0, NAN, 0}, inff_[3] = {INFINITY, 0, 0};
    bn_gltf_new_accessor na = {nanf_, 1, 3, NULL};
    bn_gltf_edit ed = {0};
    ed.new_accessors = &na;
    ed.new_accessor_count = 1;
    bn_error e = {0};
    CHECK(bn_gltf_save(doc, &ed, out, &e) == BN_ERR_INVALID);
    na.data = inff_;
    CHECK(bn_gltf_save(doc, &ed, out, &e) == BN_ERR_INVALID);
    double bc[1][4] = {{NAN, 0, 0, 1}};
    bn_gltf_edit eb = {0};
    eb.base_color = (const double(*)[4])bc;
    CHECK(bn_gltf_save(doc, &eb, out, &e) == BN_ERR_INVALID);
    bc[0][0] = 1.5;
    CHECK(bn_gltf_save(doc, &eb, out, &e) == BN_ERR_INVALID);
    CHECK_MSG(dir_entries(dir) == 0, "%d files left after refused edits", dir_entries(dir));
    /* an empty top-level object is fine (tinygltf writes it as {}) */
    bn_gltf_edit eo = {0};
    eo.root_extension_json = "{}";
    CHECK(bn_gltf_save(doc, &eo, out, &e) == BN_OK);
    bn_gltf_doc *d2 = load(out);
    if (d2) {
        CHECK(bn_gltf_get_view(d2)->extensions_json &&
              !strcmp(bn_gltf_get_view(d2)->extensions_json, "{\"BURNISH_metals\":{}}"));
        bn_gltf_free(d2);
    }
    bn_gltf_free(doc);
}

static void test_overwrite_and_io(void)
{
    const char *dir = fresh_dir("ow");
    char a[1024], b[1024], p[1200];
    snprintf(a, sizeof a, "%s/Box/glTF/Box.gltf", SCENES);
    snprintf(b, sizeof b, "%s/Box.gltf", dir);
    CHECK(copy_file(a, b));
    snprintf(a, sizeof a, "%s/Box/glTF/Box0.bin", SCENES);
    snprintf(p, sizeof p, "%s/Box0.bin", dir);
    CHECK(copy_file(a, p));
    size_t n0, n1;
    unsigned char *before = bn_test_read_file(b, &n0);
    bn_gltf_doc *doc = load(b);
    if (!doc) {
        free(before);
        return;
    }
    bn_error e = {0};
    CHECK(bn_gltf_save(doc, NULL, b, &e) == BN_ERR_INVALID);
    snprintf(p, sizeof p, "%s/./Box.gltf", dir);
    CHECK(bn_gltf_save(doc, NULL, p, &e) == BN_ERR_INVALID);
    snprintf(p, sizeof p, "%s/link.gltf", dir);
    CHECK(symlink("Box.gltf", p) == 0);
    CHECK(bn_gltf_save(doc, NULL, p, &e) == BN_ERR_INVALID);
    snprintf(p, sizeof p, "%s/Box0.gltf", dir); /* its .bin would be the input's Box0.bin */
    CHECK(bn_gltf_save(doc, NULL, p, &e) == BN_ERR_INVALID);
    CHECK(!exists(p));
    unsigned char *after = bn_test_read_file(b, &n1);
    CHECK(after && n0 == n1 && !memcmp(before, after, n0));
    free(before);
    free(after);
    CHECK(dir_entries(dir) == 3);
    /* saving next to the input under another name is fine */
    snprintf(p, sizeof p, "%s/copy.gltf", dir);
    CHECK(bn_gltf_save(doc, NULL, p, &e) == BN_OK);

    /* unwritable outputs: BN_ERR_IO and nothing left */
    const char *io = fresh_dir("io");
    snprintf(p, sizeof p, "%s/missing/out.gltf", io);
    CHECK(bn_gltf_save(doc, NULL, p, &e) == BN_ERR_IO);
    snprintf(p, sizeof p, "%s/file", io);
    CHECK(write_text(p, "x"));
    snprintf(p, sizeof p, "%s/file/out.glb", io);
    CHECK(bn_gltf_save(doc, NULL, p, &e) == BN_ERR_IO);
    CHECK(dir_entries(io) == 1);
    if (geteuid() != 0) { /* permissions do not stop root */
        snprintf(p, sizeof p, "%s/ro", io);
        mkdir(p, 0555);
        snprintf(p, sizeof p, "%s/ro/out.gltf", io);
        CHECK(bn_gltf_save(doc, NULL, p, &e) == BN_ERR_IO);
        snprintf(p, sizeof p, "%s/ro", io);
        CHECK(dir_entries(p) == 0);
        chmod(p, 0755);
    }
    bn_gltf_free(doc);
    /* a GLB input cannot be overwritten either */
    const char *gd = fresh_dir("ow-glb");
    snprintf(a, sizeof a, "%s/Box/glTF-Binary/Box.glb", SCENES);
    snprintf(b, sizeof b, "%s/Box.glb", gd);
    CHECK(copy_file(a, b));
    doc = load(b);
    if (doc) {
        CHECK(bn_gltf_save(doc, NULL, b, &e) == BN_ERR_INVALID);
        bn_gltf_free(doc);
    }
}

static void test_uris(void)
{
    const char *dir = fresh_dir("uri");
    char p[1200], sub[1100], uri[1200], msg[BN_ERROR_MSG_MAX];
    unsigned char tri[44];
    tri_bytes(tri);
    snprintf(p, sizeof p, "%s/x.bin", dir);
    CHECK(write_all(p, tri, 44));
    snprintf(sub, sizeof sub, "%s/sub", dir);
    mkdir_p(sub);
    snprintf(p, sizeof p, "%s/x.bin", sub);
    CHECK(write_all(p, tri, 44));
    bn_gltf_load_options allow = {0};
    allow.allow_outside_uris = 1;

    snprintf(p, sizeof p, "%s/ok.gltf", sub);
    write_tri_gltf(p, "x%2Ebin", NULL, NULL, NULL, NULL);
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_OK);

    snprintf(p, sizeof p, "%s/esc.gltf", sub);
    write_tri_gltf(p, "../x.bin", NULL, NULL, NULL, NULL);
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    CHECK_MSG(strstr(msg, "escapes") != NULL, "%s", msg);
    CHECK(load_code(p, &allow, msg, sizeof msg) == BN_OK);

    snprintf(p, sizeof p, "%s/esc2.gltf", sub);
    write_tri_gltf(p, "a/../../x.bin", NULL, NULL, NULL, NULL);
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);

    snprintf(p, sizeof p, "%s/abs.gltf", sub);
    snprintf(uri, sizeof uri, "%s/x.bin", dir);
    CHECK(uri[0] == '/');
    write_tri_gltf(p, uri, NULL, NULL, NULL, NULL);
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    CHECK(load_code(p, &allow, msg, sizeof msg) == BN_OK);

    snprintf(p, sizeof p, "%s/file.gltf", sub);
    write_tri_gltf(p, "file:x.bin", NULL, NULL, NULL, NULL);
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);
    CHECK(load_code(p, &allow, msg, sizeof msg) == BN_ERR_INVALID);

    snprintf(p, sizeof p, "%s/http.gltf", sub);
    write_tri_gltf(p, "https://example.com/x.bin", NULL, NULL, NULL, NULL);
    CHECK(load_code(p, &allow, msg, sizeof msg) == BN_ERR_INVALID);

    snprintf(p, sizeof p, "%s/img.gltf", sub);
    write_tri_gltf(p, "x.bin", NULL, NULL, NULL, "\"images\":[{\"uri\":\"../img.png\"}],");
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_INVALID);

    snprintf(p, sizeof p, "%s/missing.gltf", sub);
    write_tri_gltf(p, "nothere.bin", NULL, NULL, NULL, NULL);
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_ERR_IO);

    /* from memory without a base folder: no external URI at all */
    size_t n;
    snprintf(p, sizeof p, "%s/ok.gltf", sub);
    unsigned char *text = bn_test_read_file(p, &n);
    bn_gltf_doc *doc = NULL;
    bn_error e = {0};
    CHECK(bn_gltf_load_memory(text, n, "", NULL, &doc, &e) == BN_ERR_INVALID && doc == NULL);
    CHECK(bn_gltf_load_memory(text, n, sub, NULL, &doc, &e) == BN_OK && doc != NULL);
    bn_gltf_free(doc);
    free(text);

    /* data: URIs are bounded */
    char data_uri[256];
    tri_data_uri(data_uri);
    snprintf(p, sizeof p, "%s/data.gltf", dir);
    write_tri_gltf(p, data_uri, NULL, NULL, NULL, NULL);
    CHECK(load_code(p, NULL, msg, sizeof msg) == BN_OK);
    bn_gltf_load_options small = {0};
    small.max_data_uri_bytes = 16;
    CHECK(load_code(p, &small, msg, sizeof msg) == BN_ERR_INVALID);
    CHECK_MSG(strstr(msg, "data: URI") != NULL, "%s", msg);
    small.max_data_uri_bytes = 0;
    small.max_file_bytes = 100; /* the file itself is larger */
    CHECK(load_code(p, &small, msg, sizeof msg) == BN_ERR_INVALID);
    snprintf(p, sizeof p, "%s/Box/glTF-Embedded/Box.gltf", SCENES);
    small.max_file_bytes = 0;
    small.max_data_uri_bytes = 100;
    CHECK(load_code(p, &small, msg, sizeof msg) == BN_ERR_INVALID);
}

static void test_images(void)
{
    const char *dir = fresh_dir("img");
    char p[1200], q[1200];
    snprintf(p, sizeof p, "%s/env/OrientationLatLong.exr", BN_SHARED_DATA_DIR);
    snprintf(q, sizeof q, "%s/env.exr", dir);
    CHECK(copy_file(p, q));
    snprintf(p, sizeof p, "%s/Box/screenshot/screenshot.png", SCENES);
    snprintf(q, sizeof q, "%s/ok.png", dir);
    CHECK(copy_file(p, q));
    snprintf(q, sizeof q, "%s/broken.png", dir);
    CHECK(write_all(q, "\x89PNG\r\n\x1a\nnot really a png", 25));
    char uri[256];
    tri_data_uri(uri);
    snprintf(p, sizeof p, "%s/img.gltf", dir);
    write_tri_gltf(p, uri, NULL, NULL, NULL,
                   "\"images\":[{\"uri\":\"env.exr\"},{\"uri\":\"broken.png\"},{\"uri\":\"ok.png\"},"
                   "{\"uri\":\"missing.png\"}],\"textures\":[{\"source\":2}],");
    g_warns = 0;
    bn_gltf_doc *doc = load(p);
    if (!doc)
        return;
    CHECK_MSG(g_warns >= 3, "%d warnings", g_warns);
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    CHECK(v->image_count == 4 && v->texture_count == 1);
    CHECK(v->images[0].rgba8 == NULL && v->images[0].width == 0 && !strcmp(v->images[0].uri, "env.exr"));
    CHECK(v->images[1].rgba8 == NULL && !strcmp(v->images[1].uri, "broken.png"));
    CHECK(v->images[2].rgba8 != NULL && v->images[2].width > 0 && v->images[2].height > 0);
    CHECK(v->images[3].rgba8 == NULL && !strcmp(v->images[3].uri, "missing.png"));
    /* .gltf: the readable images are copied next to the output */
    const char *od = fresh_dir("img-out");
    snprintf(q, sizeof q, "%s/out.gltf", od);
    bn_error e = {0};
    CHECK_MSG(bn_gltf_save(doc, NULL, q, &e) == BN_OK, "%s", e.msg);
    snprintf(q, sizeof q, "%s/env.exr", od);
    CHECK(exists(q));
    snprintf(q, sizeof q, "%s/ok.png", od);
    CHECK(exists(q));
    snprintf(q, sizeof q, "%s/missing.png", od);
    CHECK(!exists(q));
    /* .glb cannot embed the missing one */
    snprintf(q, sizeof q, "%s/out.glb", od);
    CHECK(bn_gltf_save(doc, NULL, q, &e) == BN_ERR_IO);
    bn_gltf_free(doc);
    /* without it, the EXR is embedded as a bufferView with its media type */
    write_tri_gltf(p, uri, NULL, NULL, NULL, "\"images\":[{\"uri\":\"env.exr\"},{\"uri\":\"ok.png\"}],");
    doc = load(p);
    if (!doc)
        return;
    CHECK(bn_gltf_save(doc, NULL, q, &e) == BN_OK);
    bn_gltf_doc *d2 = load(q);
    if (d2) {
        const bn_gltf_view *w = bn_gltf_get_view(d2);
        CHECK(w->images[0].buffer_view >= 0 && !strcmp(w->images[0].mime_type, "image/x-exr") && !w->images[0].rgba8);
        CHECK(w->images[1].buffer_view >= 0 && !strcmp(w->images[1].mime_type, "image/png") && w->images[1].rgba8);
        CHECK(w->buffer_views[w->images[0].buffer_view].length == 947180);
        bn_gltf_free(d2);
    }
    bn_gltf_free(doc);
}


int main(void)
{
    if (gltf_test_begin("unit_gltf_save"))
        return 77;
    test_roundtrips();
    test_bad_edits();
    test_overwrite_and_io();
    test_uris();
    test_images();
    return bn_test_report("unit_gltf_save");
}
