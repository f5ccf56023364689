/* unit_gltf_save_compress.c: the glTF shim's save (bn_gltf.h) keeping what
 * the input had: Draco primitives written with their own bytes (KEEP, DRACO
 * with fallback), EXT_meshopt_compression written and decoded here again with
 * libmeshoptimizer to the input's accessor values, the edit's blobs as the
 * output's first bufferViews (bn_gltf_blob_view_index), and the corpus files
 * saved untouched: counts and the JSON of every object the save does not
 * renumber compared with the input's. Skips (77) when ../shared/data is
 * absent. */
#include <meshoptimizer.h>

#include "gltf_test.h"

#define CORPUS BN_SHARED_DATA_DIR "/corpus"

/* ------------------------------------------------------------ JSON helpers */

/* The JSON of a .gltf, or of a .glb's JSON chunk; *bin gets the .glb's BIN
 * chunk, or the bytes of the .gltf's buffer 0 (uri next to it), or NULL. */
static bn_json *parse_file(const char *path, unsigned char **bin, size_t *bin_n)
{
    size_t n = 0;
    unsigned char *b = bn_test_read_file(path, &n);
    bn_json *j = NULL;
    bn_error e = {0};
    *bin = NULL;
    *bin_n = 0;
    if (!b)
        return NULL;
    if (n >= 20 && !memcmp(b, "glTF", 4)) {
        uint32_t jl, bl = 0;
        memcpy(&jl, b + 12, 4);
        if (bn_json_parse((const char *)b + 20, jl, path, &j, &e) != BN_OK)
            j = NULL;
        const size_t bo = 20 + (size_t)jl;
        if (bo + 8 <= n) {
            memcpy(&bl, b + bo, 4);
            *bin = malloc(bl ? bl : 1);
            memcpy(*bin, b + bo + 8, bl);
            *bin_n = bl;
        }
    } else {
        if (bn_json_parse((const char *)b, n, path, &j, &e) != BN_OK)
            j = NULL;
        const char *uri = bn_json_string(bn_json_get(bn_json_at(bn_json_get(j, "buffers"), 0), "uri"));
        if (uri && strncmp(uri, "data:", 5)) {
            char p[2048];
            snprintf(p, sizeof p, "%s", path);
            char *s = strrchr(p, '/');
            snprintf(s ? s + 1 : p, sizeof p - (size_t)(s ? s + 1 - p : 0), "%s", uri);
            *bin = bn_test_read_file(p, bin_n);
        }
    }
    CHECK_MSG(j != NULL, "parse %s: %s", path, e.msg);
    free(b);
    return j;
}

static int json_equal(const bn_json *a, const bn_json *b)
{
    if (!a || !b)
        return a == b;
    if (a->type != b->type)
        return 0;
    switch (a->type) {
    case BN_JSON_NUMBER: return a->number == b->number;
    case BN_JSON_BOOL: return a->boolean == b->boolean;
    case BN_JSON_STRING: return a->string_len == b->string_len && !memcmp(a->string, b->string, a->string_len);
    case BN_JSON_ARRAY:
        if (a->count != b->count)
            return 0;
        for (size_t i = 0; i < a->count; i++)
            if (!json_equal(a->items[i], b->items[i]))
                return 0;
        return 1;
    case BN_JSON_OBJECT:
        if (a->count != b->count)
            return 0;
        for (size_t i = 0; i < a->count; i++)
            if (!json_equal(a->items[i], bn_json_get(b, a->keys[i])))
                return 0;
        return 1;
    default: return 1;
    }
}

/* Is the string s in the JSON array of strings arr? */
static int list_has(const bn_json *arr, const char *s)
{
    for (size_t i = 0; i < bn_json_count(arr); i++)
        if (bn_json_string(bn_json_at(arr, i)) && !strcmp(bn_json_string(bn_json_at(arr, i)), s))
            return 1;
    return 0;
}

static int same_set(const bn_json *a, const bn_json *b)
{
    if (bn_json_count(a) != bn_json_count(b))
        return 0;
    for (size_t i = 0; i < bn_json_count(a); i++)
        if (!list_has(b, bn_json_string(bn_json_at(a, i))))
            return 0;
    return 1;
}

static long long num_or(const bn_json *o, const char *k, long long def)
{
    return (long long)bn_json_number_or(bn_json_get(o, k), (double)def);
}

static long long fsize(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long long)st.st_size : -1;
}

/* The input accessor's elements, tightly packed (its view's stride undone). */
static unsigned char *input_elements(const bn_gltf_doc *doc, int ai, size_t *elem)
{
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    const bn_gltf_accessor *a = &v->accessors[ai];
    const int cs = a->component_type == BN_GLTF_BYTE || a->component_type == BN_GLTF_UNSIGNED_BYTE ? 1
                   : a->component_type == BN_GLTF_SHORT || a->component_type == BN_GLTF_UNSIGNED_SHORT ? 2
                                                                                                        : 4;
    *elem = (size_t)cs * (size_t)a->components;
    if (a->buffer_view < 0 || a->sparse)
        return NULL;
    const bn_gltf_buffer_view *bv = &v->buffer_views[a->buffer_view];
    const size_t stride = bv->stride ? bv->stride : *elem;
    unsigned char *out = malloc(a->count * *elem + 1);
    for (size_t i = 0; i < a->count; i++)
        memcpy(out + i * *elem, v->buffers[bv->buffer].data + bv->offset + a->offset + i * stride, *elem);
    return out;
}

/* Every accessor of the primitives of doc decodes (bn_gltf_accessor_read_*)
 * to exactly the values of the same accessor in d2. */
static void same_mesh_values(const char *label, const bn_gltf_doc *doc, const bn_gltf_doc *d2)
{
    const bn_gltf_view *v = bn_gltf_get_view(doc), *w = bn_gltf_get_view(d2);
    CHECK_MSG(v->mesh_count == w->mesh_count, "%s: %zu vs %zu meshes", label, v->mesh_count, w->mesh_count);
    size_t compared = 0, differ = 0;
    for (size_t m = 0; m < v->mesh_count && m < w->mesh_count; m++)
        for (size_t p = 0; p < v->meshes[m].primitive_count; p++) {
            const bn_gltf_primitive *a = &v->meshes[m].primitives[p], *b = &w->meshes[m].primitives[p];
            const int ia[5] = {a->position, a->normal, a->texcoord0, a->joints0, a->weights0};
            const int ib[5] = {b->position, b->normal, b->texcoord0, b->joints0, b->weights0};
            for (int k = 0; k < 5; k++) {
                CHECK((ia[k] < 0) == (ib[k] < 0));
                if (ia[k] < 0 || ib[k] < 0)
                    continue;
                size_t na = 0, nb = 0;
                float *fa = read_f(doc, ia[k], &na), *fb = read_f(d2, ib[k], &nb);
                compared++;
                differ += !(fa && fb && na == nb && !memcmp(fa, fb, na * sizeof *fa));
                free(fa);
                free(fb);
            }
            if (a->indices >= 0 && b->indices >= 0) {
                size_t na = 0, nb = 0;
                uint32_t *xa = read_i(doc, a->indices, &na), *xb = read_i(d2, b->indices, &nb);
                compared++;
                differ += !(xa && xb && na == nb && !memcmp(xa, xb, na * sizeof *xa));
                free(xa);
                free(xb);
            }
        }
    printf("%s: %zu accessors of the meshes compared, %zu differ\n", label, compared, differ);
    CHECK_MSG(differ == 0 && compared > 0, "%s: %zu of %zu accessors differ", label, differ, compared);
}

/* ------------------------------------------------------------------ Draco */

static bn_result save_with(const bn_gltf_doc *doc, bn_gltf_compression c, int fallback, const char *out)
{
    bn_gltf_edit ed = {0};
    ed.compression = c;
    ed.draco_fallback = fallback;
    ed.root_extension_json = "{\"version\":\"1.0\"}";
    bn_error e = {0};
    bn_result r = bn_gltf_save(doc, &ed, out, &e);
    CHECK_MSG(r == BN_OK, "save %s: %s", out, e.msg);
    return r;
}

/* Draco in: KEEP and DRACO write the input's Draco bytes again (the .bin no
 * larger than the input's buffers, up to the 4-byte alignment of each view),
 * with the fallback the decoded data beside them; NONE writes plain data. */
static void test_draco_keep(const char *model)
{
    char src[1024], out[1300];
    snprintf(src, sizeof src, "%s/%s/glTF-Draco/%s.gltf", CORPUS, model, model);
    if (!exists(src)) {
        printf("%s: not in the corpus, skipped\n", src);
        return;
    }
    bn_gltf_doc *doc = load_noimg(src);
    if (!doc)
        return;
    /* the input's buffers as files (tinygltf adds the decoded data as buffers of the document) */
    long long in_bin = 0;
    bn_json *jin;
    unsigned char *bin0;
    size_t bin0_n;
    if ((jin = parse_file(src, &bin0, &bin0_n))) {
        const bn_json *bufs = bn_json_get(jin, "buffers");
        for (size_t b = 0; b < bn_json_count(bufs); b++)
            in_bin += num_or(bn_json_at(bufs, b), "byteLength", 0);
    }
    free(bin0);
    bn_json_free(jin);
    const struct {
        bn_gltf_compression c;
        int fallback, glb;
        const char *name;
    } cases[] = {{BN_GLTF_COMPRESS_KEEP, 0, 0, "keep"},   {BN_GLTF_COMPRESS_KEEP, 0, 1, "keep-glb"},
                 {BN_GLTF_COMPRESS_DRACO, 1, 0, "draco-fallback"}, {BN_GLTF_COMPRESS_NONE, 0, 0, "none"}};
    long long keep_bin = -1, none_bin = -1;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char dir[256];
        snprintf(dir, sizeof dir, "draco-keep-%s-%s", model, cases[k].name);
        snprintf(out, sizeof out, "%s/%s.%s", fresh_dir(dir), model, cases[k].glb ? "glb" : "gltf");
        if (save_with(doc, cases[k].c, cases[k].fallback, out) != BN_OK)
            continue;
        unsigned char *bin;
        size_t bin_n;
        bn_json *j = parse_file(out, &bin, &bin_n);
        const int draco = cases[k].c != BN_GLTF_COMPRESS_NONE;
        CHECK_MSG(list_has(bn_json_get(j, "extensionsUsed"), "KHR_draco_mesh_compression") == draco, "%s %s", model,
                  cases[k].name);
        CHECK_MSG(list_has(bn_json_get(j, "extensionsRequired"), "KHR_draco_mesh_compression") ==
                      (draco && !cases[k].fallback),
                  "%s %s", model, cases[k].name);
        size_t prims = 0, with_ext = 0, pos_with_view = 0;
        const bn_json *meshes = bn_json_get(j, "meshes");
        for (size_t m = 0; m < bn_json_count(meshes); m++) {
            const bn_json *ps = bn_json_get(bn_json_at(meshes, m), "primitives");
            for (size_t p = 0; p < bn_json_count(ps); p++) {
                const bn_json *pr = bn_json_at(ps, p);
                prims++;
                with_ext += bn_json_get(bn_json_get(pr, "extensions"), "KHR_draco_mesh_compression") != NULL;
                const bn_json *pa = bn_json_at(bn_json_get(j, "accessors"),
                                               (size_t)num_or(bn_json_get(pr, "attributes"), "POSITION", 0));
                pos_with_view += bn_json_get(pa, "bufferView") != NULL;
            }
        }
        CHECK_MSG(with_ext == (draco ? prims : 0), "%s %s: %zu of %zu primitives Draco", model, cases[k].name,
                  with_ext, prims);
        CHECK_MSG(pos_with_view == (draco && !cases[k].fallback ? 0 : prims), "%s %s: %zu POSITION with a bufferView",
                  model, cases[k].name, pos_with_view);
        printf("%s Draco input, save %s: binary buffer %zu bytes (input .bin %lld bytes, ratio %.3f)%s\n", model,
               cases[k].name, bin_n, in_bin, (double)bin_n / (double)in_bin,
               cases[k].glb ? " (the .glb holds the images too)" : "");
        if (cases[k].c == BN_GLTF_COMPRESS_KEEP && !cases[k].glb)
            keep_bin = (long long)bin_n;
        if (cases[k].c == BN_GLTF_COMPRESS_NONE)
            none_bin = (long long)bin_n;
        if (cases[k].c == BN_GLTF_COMPRESS_KEEP && !cases[k].glb) /* each view padded to 4 bytes at most */
            CHECK_MSG(bin_n <= (size_t)in_bin + 3 * (size_t)bn_json_count(bn_json_get(j, "bufferViews")),
                      "%s keep: %zu > %lld bytes", model, bin_n, in_bin);
        free(bin);
        bn_json_free(j);
        bn_gltf_doc *d2 = load_noimg(out);
        if (d2) {
            char label[300];
            snprintf(label, sizeof label, "%s Draco input saved %s", model, cases[k].name);
            same_mesh_values(label, doc, d2);
            bn_gltf_free(d2);
        }
    }
    CHECK_MSG(keep_bin > 0 && none_bin > keep_bin, "%s: keep %lld bytes, none %lld bytes", model, keep_bin, none_bin);
    bn_gltf_free(doc);
}

/* ---------------------------------------------------------------- meshopt */

/* Does triangle (a0 a1 a2) equal (b0 b1 b2) up to a rotation (same winding)? */
static int same_triangle(const uint32_t *a, const uint32_t *b)
{
    for (int r = 0; r < 3; r++)
        if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3])
            return 1;
    return 0;
}

static uint32_t index_at(const unsigned char *p, size_t size)
{
    if (size == 1)
        return p[0];
    if (size == 2)
        return (uint32_t)p[0] | (uint32_t)p[1] << 8;
    uint32_t u;
    memcpy(&u, p, 4);
    return u;
}

/* Save with EXT_meshopt_compression and decode every compressed view with
 * libmeshoptimizer: each accessor's elements equal the input's bytes
 * (indices of mode TRIANGLES up to the rotation of a triangle, which the
 * codec may apply: the winding is kept); with the fallback the uncompressed
 * bytes equal the input's exactly, without it buffer 1 is the placeholder. */
static void test_meshopt(const char *src, const char *label)
{
    if (!exists(src)) {
        printf("%s: not found, skipped\n", src);
        return;
    }
    bn_gltf_doc *doc = load_noimg(src);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    for (int fb = 0; fb < 2; fb++)
        for (int glb = 0; glb < 2; glb++) {
            char dir[256], out[1300];
            snprintf(dir, sizeof dir, "meshopt-%s-%s", label, fb ? "fallback" : "required");
            snprintf(out, sizeof out, "%s/%s.%s", fresh_dir(dir), label, glb ? "glb" : "gltf");
            if (save_with(doc, BN_GLTF_COMPRESS_MESHOPT, fb, out) != BN_OK)
                continue;
            unsigned char *bin;
            size_t bin_n;
            bn_json *j = parse_file(out, &bin, &bin_n);
            if (!j || !bin) {
                CHECK(!"output without JSON or binary buffer");
                free(bin);
                bn_json_free(j);
                continue;
            }
            CHECK(list_has(bn_json_get(j, "extensionsUsed"), "EXT_meshopt_compression"));
            CHECK(list_has(bn_json_get(j, "extensionsRequired"), "EXT_meshopt_compression") == !fb);
            CHECK(!list_has(bn_json_get(j, "extensionsUsed"), "KHR_draco_mesh_compression"));
            const bn_json *buffers = bn_json_get(j, "buffers");
            const bn_json *placeholder = bn_json_at(buffers, 1);
            CHECK_MSG(bn_json_count(buffers) == (fb ? 1u : 2u), "%s: %zu buffers", label, bn_json_count(buffers));
            if (!fb)
                CHECK(placeholder && !bn_json_get(placeholder, "uri") &&
                      bn_json_is(bn_json_get(bn_json_get(bn_json_get(placeholder, "extensions"), "EXT_meshopt_compression"),
                                             "fallback"),
                                 BN_JSON_BOOL));
            const bn_json *views = bn_json_get(j, "bufferViews"), *accs = bn_json_get(j, "accessors");
            size_t encoded_views = 0, encoded_bytes = 0, plain_bytes = 0, checked = 0, rotated = 0, bad = 0;
            for (size_t i = 0; i < bn_json_count(views); i++) {
                const bn_json *ext = bn_json_get(bn_json_get(bn_json_at(views, i), "extensions"), "EXT_meshopt_compression");
                if (!ext)
                    continue;
                encoded_views++;
                const bn_json *bv = bn_json_at(views, i);
                CHECK(num_or(ext, "buffer", -1) == 0);
                CHECK(num_or(bv, "buffer", -1) == (fb ? 0 : 1));
                const size_t stride = (size_t)num_or(ext, "byteStride", 0), count = (size_t)num_or(ext, "count", 0);
                const size_t off = (size_t)num_or(ext, "byteOffset", 0), len = (size_t)num_or(ext, "byteLength", 0);
                CHECK(stride * count == (size_t)num_or(bv, "byteLength", -1));
                if (bn_json_get(bv, "byteStride"))
                    CHECK(num_or(bv, "byteStride", 0) == (long long)stride);
                if (!fb)
                    CHECK(num_or(bv, "byteOffset", 0) + num_or(bv, "byteLength", 0) <=
                          num_or(placeholder, "byteLength", 0));
                CHECK_MSG(off + len <= bin_n, "%s: view %zu's compressed bytes beyond the buffer", label, i);
                if (off + len > bin_n)
                    continue;
                encoded_bytes += len;
                plain_bytes += stride * count;
                unsigned char *dec = malloc(stride * count + 1);
                const char *mode = bn_json_string(bn_json_get(ext, "mode"));
                int rc = -1;
                if (mode && !strcmp(mode, "ATTRIBUTES"))
                    rc = meshopt_decodeVertexBuffer(dec, count, stride, bin + off, len);
                else if (mode && !strcmp(mode, "TRIANGLES"))
                    rc = meshopt_decodeIndexBuffer(dec, count, stride, bin + off, len);
                else if (mode && !strcmp(mode, "INDICES"))
                    rc = meshopt_decodeIndexSequence(dec, count, stride, bin + off, len);
                CHECK_MSG(rc == 0, "%s: view %zu (%s) does not decode (%d)", label, i, mode ? mode : "?", rc);
                if (fb && rc == 0 && mode && strcmp(mode, "TRIANGLES")) {
                    const size_t bo = (size_t)num_or(bv, "byteOffset", 0);
                    CHECK(bo + stride * count <= bin_n && !memcmp(dec, bin + bo, stride * count));
                }
                /* the accessors of this view against the input's */
                for (size_t ai = 0; rc == 0 && ai < bn_json_count(accs) && ai < v->accessor_count; ai++) {
                    const bn_json *a = bn_json_at(accs, ai);
                    if (num_or(a, "bufferView", -1) != (long long)i)
                        continue;
                    size_t elem;
                    unsigned char *want = input_elements(doc, (int)ai, &elem);
                    if (!want)
                        continue;
                    const size_t ao = (size_t)num_or(a, "byteOffset", 0), n = v->accessors[ai].count;
                    CHECK(ao + (n ? (n - 1) * stride + elem : 0) <= stride * count);
                    checked++;
                    if (!strcmp(mode, "TRIANGLES")) {
                        for (size_t t = 0; t + 3 <= n; t += 3) {
                            uint32_t x[3], y[3];
                            for (int c = 0; c < 3; c++) {
                                x[c] = index_at(want + (t + (size_t)c) * elem, elem);
                                y[c] = index_at(dec + ao + (t + (size_t)c) * stride, stride);
                            }
                            if (!same_triangle(x, y))
                                bad++;
                            else if (x[0] != y[0])
                                rotated++;
                        }
                    } else {
                        for (size_t e = 0; e < n; e++)
                            bad += memcmp(want + e * elem, dec + ao + e * stride, elem) != 0;
                    }
                    free(want);
                }
                free(dec);
            }
            printf("%s meshopt %s %s: %zu views, %zu -> %zu bytes; %zu accessors decoded, %zu elements differ, "
                   "%zu triangles rotated; file %lld bytes\n",
                   label, fb ? "with fallback" : "required", glb ? "glb" : "gltf", encoded_views, plain_bytes,
                   encoded_bytes, checked, bad, rotated, fsize(out));
            CHECK_MSG(encoded_views > 0 && checked > 0 && bad == 0, "%s: %zu views, %zu accessors, %zu differ", label,
                      encoded_views, checked, bad);
            free(bin);
            bn_json_free(j);
        }
    bn_gltf_free(doc);
}

/* A meshopt input: KEEP writes meshopt again (required, as the input had it),
 * NONE plain data; both load back (the loader decodes) to the input's values. */
static void test_meshopt_keep(const char *src, const char *label)
{
    if (!exists(src)) {
        printf("%s: not found, skipped\n", src);
        return;
    }
    bn_gltf_doc *doc = load_noimg(src);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    int was = 0;
    for (size_t m = 0; m < v->mesh_count; m++)
        for (size_t p = 0; p < v->meshes[m].primitive_count; p++)
            was |= v->meshes[m].primitives[p].was_meshopt;
    CHECK_MSG(was, "%s: no primitive was_meshopt", label);
    for (int none = 0; none < 2; none++) {
        char dir[256], out[1300];
        snprintf(dir, sizeof dir, "meshopt-keep-%s-%s", label, none ? "none" : "keep");
        snprintf(out, sizeof out, "%s/%s.glb", fresh_dir(dir), label);
        if (save_with(doc, none ? BN_GLTF_COMPRESS_NONE : BN_GLTF_COMPRESS_KEEP, 0, out) != BN_OK)
            continue;
        unsigned char *bin;
        size_t bin_n;
        bn_json *j = parse_file(out, &bin, &bin_n);
        CHECK_MSG(list_has(bn_json_get(j, "extensionsUsed"), "EXT_meshopt_compression") == !none, "%s %s", label,
                  none ? "none" : "keep");
        CHECK(list_has(bn_json_get(j, "extensionsRequired"), "EXT_meshopt_compression") == !none);
        size_t with_ext = 0;
        const bn_json *views = bn_json_get(j, "bufferViews");
        for (size_t i = 0; i < bn_json_count(views); i++)
            with_ext += bn_json_get(bn_json_get(bn_json_at(views, i), "extensions"), "EXT_meshopt_compression") != NULL;
        CHECK_MSG((with_ext > 0) == !none, "%s: %zu meshopt views", label, with_ext);
        printf("%s (meshopt input, %lld bytes) saved %s: %lld bytes, %zu meshopt views\n", label, fsize(src),
               none ? "none" : "keep", fsize(out), with_ext);
        free(bin);
        bn_json_free(j);
        bn_gltf_doc *d2 = load_noimg(out);
        if (d2) {
            char what[300];
            snprintf(what, sizeof what, "%s meshopt input saved %s", label, none ? "none" : "keep");
            same_mesh_values(what, doc, d2);
            bn_gltf_free(d2);
        }
    }
    bn_gltf_free(doc);
}

/* ------------------------------------------------------------------ blobs */

static void test_blobs(void)
{
    char src[1024], out[1300];
    snprintf(src, sizeof src, "%s/Box/glTF/Box.gltf", SCENES);
    bn_gltf_doc *doc = load_noimg(src);
    if (!doc)
        return;
    unsigned char b0[1001], b1[13];
    for (size_t i = 0; i < sizeof b0; i++)
        b0[i] = (unsigned char)(i * 7 + 3);
    for (size_t i = 0; i < sizeof b1; i++)
        b1[i] = (unsigned char)(0xF0 ^ i);
    bn_gltf_new_blob blobs[2] = {{b0, sizeof b0, "first"}, {b1, sizeof b1, NULL}};
    bn_gltf_edit ed = {0};
    ed.new_blobs = blobs;
    ed.new_blob_count = 2;
    CHECK(bn_gltf_blob_view_index(doc, &ed, 0) == 0 && bn_gltf_blob_view_index(doc, &ed, 1) == 1);
    CHECK(bn_gltf_blob_view_index(doc, &ed, 2) == -1 && bn_gltf_blob_view_index(doc, NULL, 0) == -1);
    char root[256];
    snprintf(root, sizeof root,
             "{\"version\":\"1.0\",\"resources\":[{\"bufferView\":%d,\"mimeType\":\"image/x-exr\"},"
             "{\"bufferView\":%d,\"mimeType\":\"image/x-exr\"}]}",
             bn_gltf_blob_view_index(doc, &ed, 0), bn_gltf_blob_view_index(doc, &ed, 1));
    ed.root_extension_json = root;
    for (int glb = 0; glb < 2; glb++) {
        snprintf(out, sizeof out, "%s/box.%s", fresh_dir(glb ? "blobs-glb" : "blobs-gltf"), glb ? "glb" : "gltf");
        bn_error e = {0};
        CHECK_MSG(bn_gltf_save(doc, &ed, out, &e) == BN_OK, "save %s: %s", out, e.msg);
        CHECK(dir_entries(g_dir) == (glb ? 1 : 2));
        unsigned char *bin;
        size_t bin_n;
        bn_json *j = parse_file(out, &bin, &bin_n);
        const bn_json *views = bn_json_get(j, "bufferViews");
        for (size_t b = 0; b < 2; b++) {
            const int vi = bn_gltf_blob_view_index(doc, &ed, b);
            const bn_json *bv = bn_json_at(views, (size_t)vi);
            const size_t off = (size_t)num_or(bv, "byteOffset", 0), len = (size_t)num_or(bv, "byteLength", 0);
            CHECK_MSG(bin && len == blobs[b].size && off + len <= bin_n && !memcmp(bin + off, blobs[b].data, len),
                      "%s: blob %zu is not bufferView %d", out, b, vi);
            CHECK(num_or(bv, "buffer", -1) == 0 && off % 4 == 0);
            const bn_json *res = bn_json_at(
                bn_json_get(bn_json_get(bn_json_get(j, "extensions"), "BURNISH_metals"), "resources"), b);
            CHECK(num_or(res, "bufferView", -1) == vi);
        }
        CHECK(!strcmp(bn_json_string(bn_json_get(bn_json_at(views, 0), "name")) ? bn_json_string(bn_json_get(bn_json_at(views, 0), "name")) : "", "first"));
        free(bin);
        bn_json_free(j);
        bn_gltf_doc *d2 = load_noimg(out);
        if (d2) {
            same_mesh_values(glb ? "Box with 2 blobs, glb" : "Box with 2 blobs, gltf", doc, d2);
            CHECK(bn_gltf_get_view(d2)->buffer_view_count >= 2);
            bn_gltf_free(d2);
        }
    }
    /* a blob with a Draco input kept compressed: the Draco bufferView moves by the blobs */
    bn_gltf_free(doc);
    snprintf(src, sizeof src, "%s/RiggedFigure/glTF-Draco/RiggedFigure.gltf", CORPUS);
    if (exists(src) && (doc = load_noimg(src))) {
        ed.root_extension_json = root;
        snprintf(out, sizeof out, "%s/rigged.glb", fresh_dir("blobs-draco"));
        bn_error e = {0};
        CHECK_MSG(bn_gltf_save(doc, &ed, out, &e) == BN_OK, "save %s: %s", out, e.msg);
        bn_gltf_doc *d2 = load_noimg(out);
        if (d2) {
            same_mesh_values("RiggedFigure Draco kept, with 2 blobs", doc, d2);
            bn_gltf_free(d2);
        }
        bn_gltf_free(doc);
    }
    /* an unknown extension naming a bufferView: every view is kept and its
     * reference follows the shift by the blobs */
    const char *dir = fresh_dir("blobs-extref");
    char in[1300], bin_path[1300];
    unsigned char tri[44];
    tri_bytes(tri);
    snprintf(bin_path, sizeof bin_path, "%s/tri.bin", dir);
    CHECK(write_all(bin_path, tri, sizeof tri));
    snprintf(in, sizeof in, "%s/tri.gltf", dir);
    write_tri_gltf(in, "tri.bin", "\"extensionsUsed\":[\"EXT_unknown_views\"],"
                                  "\"extensions\":{\"EXT_unknown_views\":{\"bufferView\":1}},",
                   NULL, NULL, NULL);
    if ((doc = load_noimg(in))) {
        ed.root_extension_json = root;
        snprintf(out, sizeof out, "%s/out.gltf", dir);
        bn_error e = {0};
        CHECK_MSG(bn_gltf_save(doc, &ed, out, &e) == BN_OK, "save %s: %s", out, e.msg);
        unsigned char *bin;
        size_t bin_n;
        bn_json *j = parse_file(out, &bin, &bin_n);
        const long long ref = num_or(bn_json_get(bn_json_get(j, "extensions"), "EXT_unknown_views"), "bufferView", -1);
        CHECK_MSG(ref == 3, "EXT_unknown_views.bufferView %lld, expected 1 + 2 blobs", ref);
        const bn_json *bv = bn_json_at(bn_json_get(j, "bufferViews"), (size_t)(ref < 0 ? 0 : ref));
        const size_t off = (size_t)num_or(bv, "byteOffset", 0);
        CHECK(bin && num_or(bv, "byteLength", 0) == 6 && off + 6 <= bin_n && !memcmp(bin + off, tri + 36, 6));
        const bn_json *res = bn_json_at(
            bn_json_get(bn_json_get(bn_json_get(j, "extensions"), "BURNISH_metals"), "resources"), 1);
        CHECK(num_or(res, "bufferView", -1) == 1);
        free(bin);
        bn_json_free(j);
        bn_gltf_free(doc);
    }
    /* refused blobs */
    if ((doc = load_noimg(in))) {
        bn_gltf_new_blob empty = {b0, 0, NULL};
        bn_gltf_edit bad = {0};
        bad.new_blobs = &empty;
        bad.new_blob_count = 1;
        bn_error e = {0};
        snprintf(out, sizeof out, "%s/bad.glb", dir);
        CHECK(bn_gltf_save(doc, &bad, out, &e) == BN_ERR_INVALID_ARG && !exists(out));
        bad.new_blobs = NULL;
        CHECK(bn_gltf_save(doc, &bad, out, &e) == BN_ERR_INVALID_ARG && !exists(out));
        bn_gltf_free(doc);
    }
}

/* ------------------------------------------------------------ carried over */

/* glTF 2.0's schema defaults filled in where a member is absent, on both
 * sides of a comparison: tinygltf writes some defaults out ("mode": 4,
 * "wrapS": 10497, "interpolation": "LINEAR") and leaves others out
 * ("doubleSided": false, "texCoord": 0), which is the same asset. */
static void put_default(bn_json *o, const char *key, bn_json *def)
{
    if (bn_json_is(o, BN_JSON_OBJECT) && !bn_json_get(o, key))
        bn_json_set(o, key, def);
    else
        bn_json_free(def);
}

static bn_json *numbers(double a, double b, double c, double d, size_t n)
{
    const double x[4] = {a, b, c, d};
    return bn_json_new_numbers(x, n);
}

static void fill_defaults(bn_json *root)
{
    bn_json *meshes = (bn_json *)bn_json_get(root, "meshes");
    for (size_t m = 0; m < bn_json_count(meshes); m++) {
        bn_json *ps = (bn_json *)bn_json_get(bn_json_at(meshes, m), "primitives");
        for (size_t p = 0; p < bn_json_count(ps); p++)
            put_default((bn_json *)bn_json_at(ps, p), "mode", bn_json_new_number(4));
    }
    bn_json *mats = (bn_json *)bn_json_get(root, "materials");
    for (size_t i = 0; i < bn_json_count(mats); i++) {
        bn_json *mt = (bn_json *)bn_json_at(mats, i);
        put_default(mt, "alphaMode", bn_json_new_string("OPAQUE"));
        put_default(mt, "alphaCutoff", bn_json_new_number(0.5));
        put_default(mt, "doubleSided", bn_json_new_bool(0));
        put_default(mt, "emissiveFactor", numbers(0, 0, 0, 0, 3));
        put_default(mt, "pbrMetallicRoughness", bn_json_new(BN_JSON_OBJECT));
        bn_json *pbr = (bn_json *)bn_json_get(mt, "pbrMetallicRoughness");
        put_default(pbr, "baseColorFactor", numbers(1, 1, 1, 1, 4));
        put_default(pbr, "metallicFactor", bn_json_new_number(1));
        put_default(pbr, "roughnessFactor", bn_json_new_number(1));
        bn_json *tex[5] = {(bn_json *)bn_json_get(pbr, "baseColorTexture"),
                           (bn_json *)bn_json_get(pbr, "metallicRoughnessTexture"),
                           (bn_json *)bn_json_get(mt, "normalTexture"), (bn_json *)bn_json_get(mt, "occlusionTexture"),
                           (bn_json *)bn_json_get(mt, "emissiveTexture")};
        for (int t = 0; t < 5; t++)
            put_default(tex[t], "texCoord", bn_json_new_number(0));
        put_default(tex[2], "scale", bn_json_new_number(1));
        put_default(tex[3], "strength", bn_json_new_number(1));
    }
    bn_json *samplers = (bn_json *)bn_json_get(root, "samplers");
    for (size_t i = 0; i < bn_json_count(samplers); i++) {
        put_default((bn_json *)bn_json_at(samplers, i), "wrapS", bn_json_new_number(10497));
        put_default((bn_json *)bn_json_at(samplers, i), "wrapT", bn_json_new_number(10497));
    }
    bn_json *anims = (bn_json *)bn_json_get(root, "animations");
    for (size_t a = 0; a < bn_json_count(anims); a++) {
        bn_json *ss = (bn_json *)bn_json_get(bn_json_at(anims, a), "samplers");
        for (size_t i = 0; i < bn_json_count(ss); i++)
            put_default((bn_json *)bn_json_at(ss, i), "interpolation", bn_json_new_string("LINEAR"));
    }
    bn_json *accs = (bn_json *)bn_json_get(root, "accessors");
    for (size_t i = 0; i < bn_json_count(accs); i++)
        put_default((bn_json *)bn_json_at(accs, i), "normalized", bn_json_new_bool(0));
}

/* Every top-level array whose objects the save writes as they came (indices
 * into accessors, which keep theirs, included). */
static const char *const kUntouched[] = {"nodes", "meshes", "materials", "textures", "samplers", "animations",
                                         "skins", "cameras", "scenes", NULL};

static void test_carry_over(const char *rel)
{
    char src[1024], out[1300];
    snprintf(src, sizeof src, "%s/%s", CORPUS, rel);
    if (!exists(src)) {
        printf("%s: not in the corpus, skipped\n", rel);
        return;
    }
    bn_gltf_load_options o = {0};
    o.skip_images = 1;
    o.allow_unsupported_required = 1; /* kept untouched whether burnish honours it or not */
    o.warn = on_warn;
    bn_gltf_doc *doc = NULL;
    bn_error e = {0};
    bn_result r = bn_gltf_load(src, &o, &doc, &e);
    if (r != BN_OK) {
        /* files the loader does not read yet (its slice): said, not compared */
        printf("carry-over %s: not loaded (%s: %s), not compared\n", rel, bn_result_string(r), e.msg);
        return;
    }
    char dir[256];
    snprintf(dir, sizeof dir, "carry-%s", rel);
    for (char *p = dir; *p; p++)
        if (*p == '/')
            *p = '_';
    snprintf(out, sizeof out, "%s/out.gltf", fresh_dir(dir));
    bn_gltf_edit ed = {0};
    r = bn_gltf_save(doc, &ed, out, &e);
    CHECK_MSG(r == BN_OK, "save %s: %s", out, e.msg);
    bn_gltf_free(doc);
    if (r != BN_OK)
        return;
    unsigned char *b1, *b2;
    size_t n1, n2;
    bn_json *A = parse_file(src, &b1, &n1), *B = parse_file(out, &b2, &n2);
    free(b1);
    free(b2);
    fill_defaults(A);
    fill_defaults(B);
    int diffs = 0;
    char first[256] = "";
    for (int k = 0; kUntouched[k]; k++) {
        const bn_json *a = bn_json_get(A, kUntouched[k]), *b = bn_json_get(B, kUntouched[k]);
        if (bn_json_count(a) != bn_json_count(b)) {
            diffs++;
            snprintf(first, sizeof first, "%s: %zu vs %zu", kUntouched[k], bn_json_count(a), bn_json_count(b));
            continue;
        }
        for (size_t i = 0; i < bn_json_count(a); i++)
            if (!json_equal(bn_json_at(a, i), bn_json_at(b, i))) {
                if (!diffs++)
                    snprintf(first, sizeof first, "/%s/%zu", kUntouched[k], i);
            }
    }
    /* the root's own members */
    const char *const root_keys[] = {"scene", "extensions", "extras", "asset", NULL};
    for (int k = 0; root_keys[k]; k++)
        if (!json_equal(bn_json_get(A, root_keys[k]), bn_json_get(B, root_keys[k])) && !diffs++)
            snprintf(first, sizeof first, "/%s", root_keys[k]);
    if (!same_set(bn_json_get(A, "extensionsUsed"), bn_json_get(B, "extensionsUsed")) && !diffs++)
        snprintf(first, sizeof first, "/extensionsUsed");
    if (!same_set(bn_json_get(A, "extensionsRequired"), bn_json_get(B, "extensionsRequired")) && !diffs++)
        snprintf(first, sizeof first, "/extensionsRequired");
    /* accessors: all but where their bytes are (bufferView, byteOffset, sparse storage) */
    const bn_json *aa = bn_json_get(A, "accessors"), *ab = bn_json_get(B, "accessors");
    if (bn_json_count(aa) != bn_json_count(ab) && !diffs++)
        snprintf(first, sizeof first, "accessors: %zu vs %zu", bn_json_count(aa), bn_json_count(ab));
    const char *const acc_keys[] = {"componentType", "normalized", "count", "type", "name", "extensions", "extras",
                                    "min", "max", NULL};
    for (size_t i = 0; i < bn_json_count(aa) && i < bn_json_count(ab); i++)
        for (int k = 0; acc_keys[k]; k++) {
            const bn_json *x = bn_json_get(bn_json_at(aa, i), acc_keys[k]), *y = bn_json_get(bn_json_at(ab, i), acc_keys[k]);
            if ((!strcmp(acc_keys[k], "min") || !strcmp(acc_keys[k], "max")) && bn_json_get(bn_json_at(aa, i), "sparse"))
                continue; /* written dense: min/max stay the file's statement */
            if (!json_equal(x, y) && !diffs++)
                snprintf(first, sizeof first, "/accessors/%zu/%s", i, acc_keys[k]);
        }
    /* images: what they are, not where their bytes are */
    const bn_json *ia = bn_json_get(A, "images"), *ib = bn_json_get(B, "images");
    if (bn_json_count(ia) != bn_json_count(ib) && !diffs++)
        snprintf(first, sizeof first, "images: %zu vs %zu", bn_json_count(ia), bn_json_count(ib));
    for (size_t i = 0; i < bn_json_count(ia) && i < bn_json_count(ib); i++) {
        const char *const im_keys[] = {"name", "extensions", "extras", NULL};
        for (int k = 0; im_keys[k]; k++)
            if (!json_equal(bn_json_get(bn_json_at(ia, i), im_keys[k]), bn_json_get(bn_json_at(ib, i), im_keys[k])) &&
                !diffs++)
                snprintf(first, sizeof first, "/images/%zu/%s", i, im_keys[k]);
    }
    size_t total = 0;
    for (int k = 0; kUntouched[k]; k++)
        total += bn_json_count(bn_json_get(A, kUntouched[k]));
    printf("carry-over %s: %zu objects in %d arrays, %zu accessors, %zu images compared; %d differ%s%s\n", rel, total,
           9, bn_json_count(aa), bn_json_count(ia), diffs, diffs ? ", first " : "", first);
    CHECK_MSG(diffs == 0, "carry-over %s: %d differences, first %s", rel, diffs, first);
    bn_json_free(A);
    bn_json_free(B);
}

int main(void)
{
    if (gltf_test_begin("unit_gltf_save_compress"))
        return 77;
    char corpus_probe[1024];
    snprintf(corpus_probe, sizeof corpus_probe, "%s/SOURCES.md", CORPUS);
    if (!exists(corpus_probe)) {
        printf("unit_gltf_save_compress: %s not found, skipped\n", CORPUS);
        return 77;
    }
    test_draco_keep("MorphPrimitivesTest");
    test_draco_keep("RiggedFigure");
    char p[1024];
    snprintf(p, sizeof p, "%s/Box/glTF/Box.gltf", SCENES);
    test_meshopt(p, "box");
    snprintf(p, sizeof p, "%s/../samples/cornell/cornell_refl_sphere.gltf", BN_TEST_SOURCE_DIR);
    test_meshopt(p, "cornell_refl_sphere");
    snprintf(p, sizeof p, "%s/MorphPrimitivesTest/glTF-Draco/MorphPrimitivesTest.gltf", CORPUS);
    test_meshopt(p, "morph_from_draco");
    snprintf(p, sizeof p, "%s/SimpleSkin/glTF/SimpleSkin.gltf", CORPUS);
    test_meshopt(p, "simple_skin");
    snprintf(p, sizeof p, "%s/MeshPrimitiveModes/glTF/MeshPrimitiveModes.gltf", CORPUS);
    test_meshopt(p, "primitive_modes");
    snprintf(p, sizeof p, "%s/SimpleSkin/glTF-Meshopt/SimpleSkin.glb", CORPUS);
    test_meshopt(p, "simple_skin_meshopt");
    test_meshopt_keep(p, "simple_skin_meshopt");
    snprintf(p, sizeof p, "%s/DamagedHelmet/glTF-Meshopt/DamagedHelmet.glb", CORPUS);
    test_meshopt(p, "helmet_meshopt");
    test_meshopt_keep(p, "helmet_meshopt");
    test_blobs();
    /* every corpus file: what is not renumbered is written as it came */
    const char *const corpus[] = {
        "AnimatedMorphCube/glTF-Quantized/AnimatedMorphCube.gltf",
        "AnisotropyBarnLamp/glTF-KTX2-Basisu/AnisotropyBarnLamp.gltf",
        "Avocado/glTF-Quantized/Avocado.gltf",
        "ClearCoatCarPaint/glTF-Binary/ClearCoatCarPaint.glb",
        "DamagedHelmet/glTF-Binary/DamagedHelmet.glb",
        "DamagedHelmet/glTF-Meshopt/DamagedHelmet.glb",
        "DamagedHelmet/glTF-Quantized/DamagedHelmet.glb",
        "MeshPrimitiveModes/glTF/MeshPrimitiveModes.gltf",
        "MorphPrimitivesTest/glTF-Draco/MorphPrimitivesTest.gltf",
        "MultiUVTest/glTF-Binary/MultiUVTest.glb",
        "MultiUVTest/glTF-Embedded/MultiUVTest.gltf",
        "MultipleScenes/glTF/MultipleScenes.gltf",
        "RiggedFigure/glTF-Draco/RiggedFigure.gltf",
        "SimpleInstancing/glTF-Binary/SimpleInstancing.glb",
        "SimpleSkin/glTF/SimpleSkin.gltf",
        "SimpleSkin/glTF-Meshopt/SimpleSkin.glb",
        "SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf",
        "TextureTransformTest/glTF/TextureTransformTest.gltf",
        "ToyCar/glTF/ToyCar.gltf",
        "TriangleWithoutIndices/glTF/TriangleWithoutIndices.gltf",
        NULL,
    };
    for (int i = 0; corpus[i]; i++)
        test_carry_over(corpus[i]);
    return bn_test_report("unit_gltf_save_compress");
}
