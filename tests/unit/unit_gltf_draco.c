/* unit_gltf_draco.c: the glTF shim (bn_gltf.h) with Draco: refused Draco
 * inputs, our encoder on the shared scenes (decoded against the input, with
 * and without fallback), and numbers written with '.' in any locale. Skips
 * (77) when ../shared/data is absent. */
#include "gltf_test.h"

static void test_draco_errors(void)
{
    const char *dir = fresh_dir("draco-bad");
    char a[1024], b[1200], msg[BN_ERROR_MSG_MAX];
    snprintf(a, sizeof a, "%s/Box/glTF-Draco/Box.gltf", SCENES);
    snprintf(b, sizeof b, "%s/Box.gltf", dir);
    CHECK(copy_file(a, b));
    snprintf(a, sizeof a, "%s/Box/glTF-Draco/Box.bin", SCENES);
    size_t n;
    unsigned char *bin = bn_test_read_file(a, &n);
    if (!bin)
        return;
    memset(bin + 20, 0xA5, 60); /* garble the Draco bitstream */
    snprintf(b, sizeof b, "%s/Box.bin", dir);
    CHECK(write_all(b, bin, n));
    free(bin);
    snprintf(b, sizeof b, "%s/Box.gltf", dir);
    bn_result r = load_code(b, NULL, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_PARSE && strstr(msg, "/meshes/0/primitives/0"), "%s: %s", bn_result_string(r), msg);

    /* a Draco attribute id the bitstream does not have */
    snprintf(a, sizeof a, "%s/Box/glTF-Draco/Box.bin", SCENES);
    snprintf(b, sizeof b, "%s/Box.bin", dir);
    CHECK(copy_file(a, b));
    snprintf(a, sizeof a, "%s/Box/glTF-Draco/Box.gltf", SCENES);
    unsigned char *text = bn_test_read_file(a, &n);
    bn_json *j = NULL;
    bn_error e = {0};
    CHECK(bn_json_parse((const char *)text, n, "Box.gltf", &j, &e) == BN_OK);
    free(text);
    bn_json *pos = (bn_json *)bn_json_get(
        bn_json_get(bn_json_get(bn_json_get(bn_json_at(bn_json_get(bn_json_at(bn_json_get(j, "meshes"), 0), "primitives"), 0),
                                            "extensions"),
                                "KHR_draco_mesh_compression"),
                    "attributes"),
        "POSITION");
    CHECK(pos != NULL);
    if (pos) {
        pos->number = 7;
        char *out = NULL;
        size_t len = 0;
        CHECK(bn_json_write(j, 0, &out, &len, &e) == BN_OK);
        snprintf(b, sizeof b, "%s/Box.gltf", dir);
        CHECK(write_all(b, out, len));
        free(out);
        r = load_code(b, NULL, msg, sizeof msg);
        CHECK_MSG(r == BN_ERR_PARSE && strstr(msg, "/meshes/0/primitives/0"), "%s: %s", bn_result_string(r), msg);
    }
    bn_json_free(j);
}

static const bn_json *saved_json(const char *path, bn_json **root)
{
    size_t n;
    unsigned char *t = bn_test_read_file(path, &n);
    bn_error e = {0};
    *root = NULL;
    if (t && bn_json_parse((const char *)t, n, path, root, &e) != BN_OK)
        *root = NULL;
    free(t);
    return *root;
}

static int json_list_has(const bn_json *arr, const char *s)
{
    for (size_t i = 0; i < bn_json_count(arr); i++)
        if (bn_json_string(bn_json_at(arr, i)) && !strcmp(bn_json_string(bn_json_at(arr, i)), s))
            return 1;
    return 0;
}

static long long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long long)st.st_size : -1;
}

/* Draco-encode every triangle primitive of src (with and without fallback,
 * .gltf and .glb), reload with our loader and compare each primitive with
 * the input: positions within range / 2^14, see ENC_* at the top. */
static void test_draco_encode(const char *src, const char *label, int quiet, int smaller)
{
    bn_gltf_doc *doc = load_noimg(src);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    for (int fb = 1; fb >= 0; fb--) {
        for (int glb = 0; glb < 2; glb++) {
            char name[256], out[1200], what[300];
            snprintf(name, sizeof name, "enc-%s-%s", label, fb ? "fallback" : "required");
            snprintf(out, sizeof out, "%s/%s.%s", fresh_dir(name), label, glb ? "glb" : "gltf");
            bn_gltf_edit ed = {0};
            ed.draco = 1;
            ed.draco_fallback = fb;
            ed.root_extension_json = "{\"version\":\"1.0\"}";
            bn_error e = {0};
            CHECK_MSG(bn_gltf_save(doc, &ed, out, &e) == BN_OK, "save %s: %s", out, e.msg);
            bn_gltf_doc *d2 = load_noimg(out);
            if (!d2)
                continue;
            const bn_gltf_view *w = bn_gltf_get_view(d2);
            CHECK(count_str(w->extensions_used, w->extensions_used_count, "KHR_draco_mesh_compression") == 1);
            CHECK(count_str(w->extensions_required, w->extensions_required_count, "KHR_draco_mesh_compression") ==
                  (fb ? 0 : 1));
            CHECK(count_str(w->extensions_used, w->extensions_used_count, "BURNISH_metals") == 1);
            CHECK(w->accessor_count >= v->accessor_count && w->mesh_count == v->mesh_count);
            g_quiet = quiet;
            int seen[256][4], nseen = 0; /* primitives that share accessors are compared once */
            for (size_t m = 0; m < v->mesh_count; m++) {
                for (size_t p = 0; p < v->meshes[m].primitive_count; p++) {
                    const bn_gltf_primitive *pa = &v->meshes[m].primitives[p], *pb = &w->meshes[m].primitives[p];
                    CHECK(pb->was_draco == 1 && pb->material == pa->material);
                    const int key[4] = {pa->position, pa->indices, pb->position, pb->indices};
                    int dup = 0;
                    for (int k = 0; k < nseen && !dup; k++)
                        dup = !memcmp(seen[k], key, sizeof key);
                    if (dup)
                        continue;
                    if (nseen < 256)
                        memcpy(seen[nseen++], key, sizeof key);
                    mesh_data A = get_mesh(doc, m, p), B = get_mesh(d2, m, p);
                    const double tol_pos = pos_range(A.pos, A.nv) / (1 << ENC_POS_BITS);
                    const double tol_uv = A.uv ? uv_range(A.uv, A.nv) / (1 << ENC_UV_BITS) : 1;
                    snprintf(what, sizeof what, "%s mesh %zu Draco %s %s", label, m, fb ? "with fallback" : "required",
                             glb ? "glb" : "gltf");
                    compare_twins(what, &A, &B, tol_pos, ENC_NORMAL_TOL, tol_uv);
                    if (pa->tangent >= 0) {
                        /* tangents are not quantized: each decoded one equals an input one */
                        size_t na = 0, nb = 0, hit = 0;
                        float *ta = read_f(doc, pa->tangent, &na);
                        float *tb = read_f(d2, pb->tangent, &nb);
                        for (size_t i = 0; ta && tb && i < nb / 4; i++)
                            for (size_t k = 0; k < na / 4; k++)
                                if (!memcmp(tb + 4 * i, ta + 4 * k, 16)) {
                                    hit++;
                                    break;
                                }
                        CHECK_MSG(hit == nb / 4, "%s: %zu of %zu tangents exact", what, hit, nb / 4);
                        free(ta);
                        free(tb);
                    }
                    free_mesh(&A);
                    free_mesh(&B);
                }
            }
            g_quiet = 0;
            bn_gltf_free(d2);
            if (glb)
                continue;
            bn_json *root;
            const bn_json *j = saved_json(out, &root);
            CHECK(j != NULL);
            const bn_json *prim = bn_json_at(bn_json_get(bn_json_at(bn_json_get(j, "meshes"), 0), "primitives"), 0);
            const bn_json *accs = bn_json_get(j, "accessors");
            const bn_json *pa =
                bn_json_at(accs, (size_t)bn_json_number_or(bn_json_get(bn_json_get(prim, "attributes"), "POSITION"), -1));
            const bn_json *ia = bn_json_at(accs, (size_t)bn_json_number_or(bn_json_get(prim, "indices"), -1));
            CHECK(pa && ia);
            CHECK((bn_json_get(pa, "bufferView") != NULL) == fb && (bn_json_get(ia, "bufferView") != NULL) == fb);
            CHECK(bn_json_get(pa, "min") && bn_json_get(pa, "max"));
            CHECK(json_list_has(bn_json_get(j, "extensionsRequired"), "KHR_draco_mesh_compression") == !fb);
            CHECK(!json_list_has(bn_json_get(j, "extensionsRequired"), "BURNISH_metals"));
            bn_json_free(root);
            char bin[1300];
            snprintf(bin, sizeof bin, "%s/%s.bin", g_dir, label);
            size_t inb = 0;
            for (size_t b = 0; b < v->buffer_count; b++)
                inb += v->buffers[b].size;
            printf("%s Draco %s: .bin %lld bytes (input buffers %zu bytes)\n", label, fb ? "with fallback" : "required",
                   file_size(bin), inb);
            if (!fb && smaller) /* without a fallback the uncompressed data is not carried along */
                CHECK(file_size(bin) > 0 && (size_t)file_size(bin) < inb);
        }
    }
    bn_gltf_free(doc);
}

/* Numbers are written with '.' in any locale. The C library only has C/POSIX
 * here, so a comma-decimal locale is compiled into the temp folder when
 * localedef and the locale sources are available; otherwise this is skipped. */
static void test_locale(void)
{
    const char *names[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", NULL};
    const char *got = NULL;
    for (int i = 0; names[i] && !got; i++)
        got = setlocale(LC_ALL, names[i]) ? names[i] : NULL;
    if (!got) {
        char cmd[1200], locdir[1100];
        snprintf(locdir, sizeof locdir, "%s/locale", TMP);
        mkdir_p(locdir);
        snprintf(cmd, sizeof cmd, "localedef -i de_DE -f UTF-8 %s/de_DE.UTF-8 >/dev/null 2>&1", locdir);
        if (system(cmd) == 0) {
            setenv("LOCPATH", locdir, 1);
            got = setlocale(LC_ALL, "de_DE.UTF-8") ? "de_DE.UTF-8 (built)" : NULL;
        }
    }
    if (!got || strcmp(localeconv()->decimal_point, ",") != 0) {
        printf("locale test skipped: no comma-decimal locale available\n");
        setlocale(LC_ALL, "C");
        return;
    }
    printf("locale test under %s\n", got);
    char src[1024], out[1200];
    snprintf(src, sizeof src, "%s/CornellBox/glTF/CornellBox.gltf", SCENES);
    bn_gltf_doc *doc = load(src);
    if (doc) {
        snprintf(out, sizeof out, "%s/locale.gltf", fresh_dir("locale-out"));
        float data[3] = {0.25f, 1.5f, -2.75f};
        bn_gltf_new_accessor na = {data, 1, 3, NULL};
        bn_gltf_edit ed = {0};
        ed.root_extension_json = "{\"x\":0.125,\"y\":[1.5,2.25]}";
        ed.new_accessors = &na;
        ed.new_accessor_count = 1;
        bn_error e = {0};
        CHECK(bn_gltf_save(doc, &ed, out, &e) == BN_OK);
        size_t n;
        char *t = (char *)bn_test_read_file(out, &n);
        CHECK(t && strstr(t, "0.125") && strstr(t, "2.25") && !strstr(t, "0,125") && strstr(t, "-2.75"));
        CHECK(t && strstr(t, "0.6860478808414068"));
        free(t);
        bn_gltf_doc *d2 = load(out);
        if (d2) {
            const bn_gltf_view *w = bn_gltf_get_view(d2);
            CHECK(fabs(w->cameras[0].yfov - 0.6860478808414068) < 1e-15);
            CHECK(w->extensions_json && strstr(w->extensions_json, "\"x\":0.125"));
            bn_gltf_free(d2);
        }
        bn_gltf_free(doc);
    }
    setlocale(LC_ALL, "C");
}

int main(void)
{
    if (gltf_test_begin("unit_gltf_draco"))
        return 77;
    test_draco_errors();
    char p[1024];
    snprintf(p, sizeof p, "%s/Box/glTF/Box.gltf", SCENES);
    test_draco_encode(p, "box", 0, 1);
    snprintf(p, sizeof p, "%s/WaterBottle/glTF/WaterBottle.gltf", SCENES);
    test_draco_encode(p, "bottle", 0, 1);
    snprintf(p, sizeof p, "%s/MetalRoughSpheresNoTextures/glTF/MetalRoughSpheresNoTextures.gltf", SCENES);
    test_draco_encode(p, "spheres", 1, 1);
    snprintf(p, sizeof p, "%s/CornellBox/glTF/CornellBox.gltf", SCENES);
    test_draco_encode(p, "cornell", 1, 0); /* 16 quads: Draco headers outweigh the data */
    test_locale();
    return bn_test_report("unit_gltf_draco");
}
