/* unit_gltf_quant.c: the accessor types KHR_mesh_quantization allows, read
 * by bn_gltf_accessor_read_float from hand-built buffers with the glTF
 * alignment rules' padding (vertex elements on 4-byte strides, matrix
 * columns on 4-byte boundaries); morph deltas of those types through
 * bn_gltf_pose_primitive; asset.version / minVersion; extensionsRequired.
 * Needs no shared data. */
#include "gltf_test.h"

/* One accessor of 2 elements: raw component values and the floats expected
 * (worked out by hand: signed normalized c / (2^(n-1) - 1), at least -1;
 * unsigned normalized c / (2^n - 1); not normalized: the integer). */
typedef struct qcase {
    const char *what;
    int ct, normalized;
    const char *type;
    int ncomp;     /* values per element */
    int stride;    /* bufferView byteStride (0: none, tightly packed) */
    int elem;      /* bytes an element occupies (padding included, matrices) */
    long raw[18];
    double expect[18];
} qcase;

static const qcase k_cases[] = {
    {"POSITION BYTE", 5120, 0, "VEC3", 3, 4, 3, {-128, 0, 127, 1, -1, 5}, {-128, 0, 127, 1, -1, 5}},
    {"POSITION BYTE normalized", 5120, 1, "VEC3", 3, 4, 3, {-128, -127, 127, 0, 64, -64},
     {-1, -1, 1, 0, 0.503937007874, -0.503937007874}},
    {"POSITION UNSIGNED_BYTE", 5121, 0, "VEC3", 3, 4, 3, {0, 200, 255, 1, 2, 3}, {0, 200, 255, 1, 2, 3}},
    {"POSITION UNSIGNED_BYTE normalized", 5121, 1, "VEC3", 3, 4, 3, {0, 51, 255, 255, 0, 102},
     {0, 0.2, 1, 1, 0, 0.4}},
    {"POSITION SHORT", 5122, 0, "VEC3", 3, 8, 6, {-32768, 1000, 32767, 0, -1, 2}, {-32768, 1000, 32767, 0, -1, 2}},
    {"POSITION SHORT normalized", 5122, 1, "VEC3", 3, 8, 6, {-32768, -32767, 32767, 0, 16384, -16384},
     {-1, -1, 1, 0, 0.500015259255, -0.500015259255}},
    {"POSITION UNSIGNED_SHORT", 5123, 0, "VEC3", 3, 8, 6, {0, 40000, 65535, 7, 8, 9}, {0, 40000, 65535, 7, 8, 9}},
    {"POSITION UNSIGNED_SHORT normalized", 5123, 1, "VEC3", 3, 8, 6, {0, 13107, 65535, 65535, 0, 26214},
     {0, 0.2, 1, 1, 0, 0.4}},
    {"NORMAL BYTE normalized", 5120, 1, "VEC3", 3, 4, 3, {0, 0, 127, -127, 0, 0}, {0, 0, 1, -1, 0, 0}},
    {"NORMAL SHORT normalized", 5122, 1, "VEC3", 3, 8, 6, {0, 32767, 0, 0, 0, -32767}, {0, 1, 0, 0, 0, -1}},
    {"TANGENT BYTE normalized", 5120, 1, "VEC4", 4, 4, 4, {127, 0, 0, 127, 0, -127, 0, -127},
     {1, 0, 0, 1, 0, -1, 0, -1}},
    {"TANGENT SHORT normalized", 5122, 1, "VEC4", 4, 8, 8, {32767, 0, 0, -32767, 0, 0, 32767, 32767},
     {1, 0, 0, -1, 0, 0, 1, 1}},
    {"TEXCOORD BYTE", 5120, 0, "VEC2", 2, 4, 2, {-3, 4, 100, -100}, {-3, 4, 100, -100}},
    {"TEXCOORD BYTE normalized", 5120, 1, "VEC2", 2, 4, 2, {127, -128, 0, 64}, {1, -1, 0, 0.503937007874}},
    {"TEXCOORD UNSIGNED_BYTE", 5121, 0, "VEC2", 2, 4, 2, {0, 255, 17, 3}, {0, 255, 17, 3}},
    {"TEXCOORD UNSIGNED_BYTE normalized", 5121, 1, "VEC2", 2, 4, 2, {255, 0, 51, 204}, {1, 0, 0.2, 0.8}},
    {"TEXCOORD SHORT", 5122, 0, "VEC2", 2, 4, 4, {-2, 3, 30000, -30000}, {-2, 3, 30000, -30000}},
    {"TEXCOORD SHORT normalized", 5122, 1, "VEC2", 2, 4, 4, {32767, -32768, 0, -32767}, {1, -1, 0, -1}},
    {"TEXCOORD UNSIGNED_SHORT", 5123, 0, "VEC2", 2, 4, 4, {65535, 0, 12, 34}, {65535, 0, 12, 34}},
    {"TEXCOORD UNSIGNED_SHORT normalized", 5123, 1, "VEC2", 2, 4, 4, {65535, 0, 13107, 52428},
     {1, 0, 0.2, 0.8}},
    /* a wider stride than the element: padding between elements */
    {"TEXCOORD UNSIGNED_SHORT normalized, stride 12", 5123, 1, "VEC2", 2, 12, 4, {65535, 0, 0, 65535},
     {1, 0, 0, 1}},
    /* matrices: each column starts on a 4-byte boundary (MAT2 of bytes: 2 + 2
     * padding per column; MAT3 of shorts: 6 + 2 per column) */
    {"MAT2 BYTE (column padding)", 5120, 0, "MAT2", 4, 0, 8, {1, 2, 3, 4, -1, -2, -3, -4}, {1, 2, 3, 4, -1, -2, -3, -4}},
    {"MAT3 SHORT normalized (column padding)", 5122, 1, "MAT3", 9, 0, 24,
     {32767, 0, 0, 0, 32767, 0, 0, 0, 32767, -32767, 0, 0, 0, -32767, 0, 0, 0, -32767},
     {1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1}},
};
enum { NCASES = sizeof k_cases / sizeof k_cases[0] };

static int csize(int ct) { return ct == 5120 || ct == 5121 ? 1 : ct == 5122 || ct == 5123 ? 2 : 4; }

/* Byte offset of component c of an element (matrix columns padded to 4). */
static size_t comp_offset(const qcase *q, int c)
{
    const int cs = csize(q->ct);
    if (!strncmp(q->type, "MAT", 3)) {
        const int rows = q->type[3] - '0';
        const int col_bytes = (rows * cs + 3) & ~3;
        return (size_t)(c / rows) * (size_t)col_bytes + (size_t)(c % rows) * (size_t)cs;
    }
    return (size_t)c * (size_t)cs;
}

static void put_le(unsigned char *p, long v, int n)
{
    const unsigned long u = (unsigned long)v;
    for (int k = 0; k < n; k++)
        p[k] = (unsigned char)((u >> (8 * k)) & 0xFF);
}

static void test_component_types(void)
{
    /* each case in its own bufferView, 16-byte aligned; the padding bytes
     * are filled with 0xEE so that reading one of them shows */
    static unsigned char buf[4096];
    memset(buf, 0xEE, sizeof buf);
    size_t off[NCASES], len[NCASES], total = 0;
    for (int i = 0; i < NCASES; i++) {
        const qcase *q = &k_cases[i];
        const size_t step = q->stride ? (size_t)q->stride : (size_t)q->elem;
        off[i] = total;
        len[i] = step + (size_t)q->elem;
        for (int e = 0; e < 2; e++)
            for (int c = 0; c < q->ncomp; c++)
                put_le(buf + off[i] + (size_t)e * step + comp_offset(q, c), q->raw[e * q->ncomp + c], csize(q->ct));
        total = (off[i] + len[i] + 15) & ~(size_t)15;
    }
    static char uri[8192], json[32768];
    strcpy(uri, "data:application/octet-stream;base64,");
    b64(buf, total, uri + strlen(uri));
    size_t o = 0;
    o += (size_t)snprintf(json + o, sizeof json - o,
                          "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_mesh_quantization\"],"
                          "\"extensionsRequired\":[\"KHR_mesh_quantization\"],\"accessors\":[");
    for (int i = 0; i < NCASES; i++)
        o += (size_t)snprintf(json + o, sizeof json - o,
                              "%s{\"bufferView\":%d,\"componentType\":%d,\"normalized\":%s,\"count\":2,\"type\":\"%s\"}",
                              i ? "," : "", i, k_cases[i].ct, k_cases[i].normalized ? "true" : "false",
                              k_cases[i].type);
    o += (size_t)snprintf(json + o, sizeof json - o, "],\"bufferViews\":[");
    for (int i = 0; i < NCASES; i++) {
        char st[32] = "";
        if (k_cases[i].stride)
            snprintf(st, sizeof st, ",\"byteStride\":%d", k_cases[i].stride);
        o += (size_t)snprintf(json + o, sizeof json - o, "%s{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu%s}",
                              i ? "," : "", off[i], len[i], st);
    }
    snprintf(json + o, sizeof json - o, "],\"buffers\":[{\"byteLength\":%zu,\"uri\":\"%s\"}]}", total, uri);
    char path[1024];
    snprintf(path, sizeof path, "%s/quant_types.gltf", TMP);
    CHECK(write_text(path, json));
    bn_gltf_doc *doc = load(path);
    if (!doc)
        return;
    for (int i = 0; i < NCASES; i++) {
        const qcase *q = &k_cases[i];
        float f[18];
        bn_error e = {0};
        bn_result r = bn_gltf_accessor_read_float(doc, i, f, 18, &e);
        CHECK_MSG(r == BN_OK, "%s: %s", q->what, e.msg);
        /* tolerance: the float rounding of the quotient, 1e-7 relative */
        for (int k = 0; r == BN_OK && k < 2 * q->ncomp; k++)
            CHECK_MSG(fabs(f[k] - q->expect[k]) <= 1e-7 * fmax(1, fabs(q->expect[k])), "%s: value %d = %.9g, expected %.9g",
                      q->what, k, f[k], q->expect[k]);
    }
    bn_gltf_free(doc);
}

/* Morph deltas in quantized types: base POSITION (UNSIGNED_SHORT, not
 * normalized) (10, 20, 30), (0, 0, 0); target 0 POSITION delta SHORT
 * normalized (32767, -32767, 16384), (0, 0, 0) -> (1, -1, 0.500015259),
 * target 1 POSITION delta BYTE not normalized (1, 2, 3), (-4, -5, -6);
 * NORMAL BYTE normalized (0, 0, 127) twice, target 0 NORMAL delta BYTE
 * normalized (127, 0, 0) twice. Weights (2, 0.5), world identity:
 *   v0 = (10, 20, 30) + 2 (1, -1, 0.500015259) + 0.5 (1, 2, 3) = (12.5, 19, 32.5000305)
 *   v1 = 0.5 (-4, -5, -6) = (-2, -2.5, -3)
 *   n  = (0, 0, 1) + 2 (1, 0, 0) = (2, 0, 1) / sqrt 5 */
static void test_quantized_morph(void)
{
    unsigned char b[64];
    memset(b, 0, sizeof b);
    const long base[6] = {10, 20, 30, 0, 0, 0}, d0[6] = {32767, -32767, 16384, 0, 0, 0}, d1[6] = {1, 2, 3, -4, -5, -6};
    for (int e = 0; e < 2; e++)
        for (int c = 0; c < 3; c++) {
            put_le(b + 0 + 8 * e + 2 * c, base[3 * e + c], 2);  /* view 0: stride 8 */
            put_le(b + 16 + 8 * e + 2 * c, d0[3 * e + c], 2);   /* view 1: stride 8 */
            put_le(b + 32 + 4 * e + c, d1[3 * e + c], 1);       /* view 2: stride 4 */
            put_le(b + 40 + 4 * e + c, c == 2 ? 127 : 0, 1);    /* view 3: normals */
            put_le(b + 48 + 4 * e + c, c == 0 ? 127 : 0, 1);    /* view 4: normal deltas */
        }
    static char uri[512], json[4096];
    strcpy(uri, "data:application/octet-stream;base64,");
    b64(b, sizeof b, uri + strlen(uri));
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"extensionsRequired\":[\"KHR_mesh_quantization\"],"
             "\"extensionsUsed\":[\"KHR_mesh_quantization\"],\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"weights\":[2,0.5],\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":3},"
             "\"targets\":[{\"POSITION\":1,\"NORMAL\":4},{\"POSITION\":2}]}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5123,\"count\":2,\"type\":\"VEC3\",\"min\":[0,0,0],"
             "\"max\":[10,20,30]},{\"bufferView\":1,\"componentType\":5122,\"normalized\":true,\"count\":2,\"type\":\"VEC3\"},"
             "{\"bufferView\":2,\"componentType\":5120,\"count\":2,\"type\":\"VEC3\"},"
             "{\"bufferView\":3,\"componentType\":5120,\"normalized\":true,\"count\":2,\"type\":\"VEC3\"},"
             "{\"bufferView\":4,\"componentType\":5120,\"normalized\":true,\"count\":2,\"type\":\"VEC3\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":16,\"byteStride\":8},"
             "{\"buffer\":0,\"byteOffset\":16,\"byteLength\":16,\"byteStride\":8},"
             "{\"buffer\":0,\"byteOffset\":32,\"byteLength\":8,\"byteStride\":4},"
             "{\"buffer\":0,\"byteOffset\":40,\"byteLength\":8,\"byteStride\":4},"
             "{\"buffer\":0,\"byteOffset\":48,\"byteLength\":8,\"byteStride\":4}],"
             "\"buffers\":[{\"byteLength\":64,\"uri\":\"%s\"}]}",
             uri);
    char path[1024];
    snprintf(path, sizeof path, "%s/quant_morph.gltf", TMP);
    CHECK(write_text(path, json));
    bn_gltf_doc *doc = load(path);
    if (!doc)
        return;
    double world[16];
    for (int k = 0; k < 16; k++)
        world[k] = k % 5 == 0;
    float p[6], n[6];
    bn_error e = {0};
    CHECK_MSG(bn_gltf_pose_primitive(doc, 0, 0, world, NULL, 0, p, n, 6, &e) == BN_OK, "%s", e.msg);
    const double ep[6] = {12.5, 19, 32.5000305185, -2, -2.5, -3};
    for (int k = 0; k < 6; k++)
        CHECK_NEAR(p[k], ep[k], 1e-5); /* float rounding at |x| <= 33: 4e-6 */
    for (int i = 0; i < 2; i++) {
        CHECK_NEAR(n[3 * i], 2 / sqrt(5.0), 1e-6);
        CHECK_NEAR(n[3 * i + 1], 0, 1e-6);
        CHECK_NEAR(n[3 * i + 2], 1 / sqrt(5.0), 1e-6);
    }
    bn_gltf_free(doc);
}

/* ---------------------------------------------------- version, required */

static bn_result load_tri(const char *name, const char *version_json, const char *top, const char *images,
                          int allow, char *msg, size_t cap)
{
    char uri[256], path[1024];
    tri_data_uri(uri);
    snprintf(path, sizeof path, "%s/%s", TMP, name);
    write_tri_gltf(path, uri, top, NULL, NULL, images);
    if (version_json) {
        size_t n;
        char *t = (char *)bn_test_read_file(path, &n);
        CHECK(t != NULL);
        if (!t)
            return BN_ERR_IO;
        const char *key = "\"asset\":{\"version\":\"2.0\"}";
        char *at = strstr(t, key);
        char out[20000];
        snprintf(out, sizeof out, "%.*s\"asset\":%s%s", (int)(at - t), t, version_json, at + strlen(key));
        CHECK(write_text(path, out));
        free(t);
    }
    bn_gltf_load_options o = {0};
    o.skip_images = 1;
    o.allow_unsupported_required = allow;
    o.warn = on_warn;
    return load_code(path, &o, msg, cap);
}

static void test_versions(void)
{
    char msg[512];
    bn_result r = load_tri("v1.gltf", "{\"version\":\"1.0\"}", NULL, NULL, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_INVALID && strstr(msg, "asset.version 1.0: burnish reads glTF 2.x (/asset/version)"), "%s: %s",
              bn_result_string(r), msg);
    r = load_tri("v3.gltf", "{\"version\":\"3.0\"}", NULL, NULL, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_INVALID && strstr(msg, "asset.version 3.0: burnish reads glTF 2.x (/asset/version)"), "%s: %s",
              bn_result_string(r), msg);
    r = load_tri("vmin3.gltf", "{\"version\":\"2.0\",\"minVersion\":\"3.0\"}", NULL, NULL, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_INVALID && strstr(msg, "asset.minVersion 3.0: burnish reads glTF 2.x (/asset/minVersion)"),
              "%s: %s", bn_result_string(r), msg);
    r = load_tri("vbad.gltf", "{\"version\":\"two\"}", NULL, NULL, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_INVALID && strstr(msg, "(/asset/version)"), "%s: %s", bn_result_string(r), msg);
    r = load_tri("v21.gltf", "{\"version\":\"2.1\",\"minVersion\":\"2.0\"}", NULL, NULL, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_OK, "2.1: %s: %s", bn_result_string(r), msg);
}

static void test_required(void)
{
    char msg[512];
    bn_result r = load_tri("req_cc.gltf", NULL,
                           "\"extensionsUsed\":[\"KHR_mesh_quantization\",\"KHR_materials_clearcoat\"],"
                           "\"extensionsRequired\":[\"KHR_mesh_quantization\",\"KHR_materials_clearcoat\"],",
                           NULL, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_UNSUPPORTED && strstr(msg, "extension KHR_materials_clearcoat is required by the asset and "
                                                     "burnish cannot honour it (/extensionsRequired/1)"),
              "%s: %s", bn_result_string(r), msg);
    r = load_tri("req_cc.gltf", NULL,
                 "\"extensionsUsed\":[\"KHR_materials_clearcoat\"],\"extensionsRequired\":[\"KHR_materials_clearcoat\"],",
                 NULL, 1, msg, sizeof msg);
    CHECK_MSG(r == BN_OK, "allowed: %s: %s", bn_result_string(r), msg);
    r = load_tri("req_unknown.gltf", NULL, "\"extensionsUsed\":[\"VENDOR_x\"],\"extensionsRequired\":[\"VENDOR_x\"],",
                 NULL, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_UNSUPPORTED && strstr(msg, "extension VENDOR_x is required") &&
                  strstr(msg, "(/extensionsRequired/0)"),
              "%s: %s", bn_result_string(r), msg);
    r = load_tri("req_ok.gltf", NULL,
                 "\"extensionsUsed\":[\"KHR_mesh_quantization\",\"KHR_texture_transform\",\"BURNISH_metals\"],"
                 "\"extensionsRequired\":[\"KHR_mesh_quantization\",\"KHR_texture_transform\",\"BURNISH_metals\"],",
                 NULL, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_OK, "decoded ones: %s: %s", bn_result_string(r), msg);
    /* FALLBACK_ONLY: fine while every texture using it has a core source */
    const char *with_core = "\"images\":[{\"uri\":\"a.png\"},{\"uri\":\"a.ktx2\"}],"
                            "\"textures\":[{\"source\":0,\"extensions\":{\"KHR_texture_basisu\":{\"source\":1}}}],";
    const char *without = "\"images\":[{\"uri\":\"a.png\"},{\"uri\":\"a.ktx2\"}],"
                          "\"textures\":[{\"source\":0,\"extensions\":{\"KHR_texture_basisu\":{\"source\":1}}},"
                          "{\"extensions\":{\"KHR_texture_basisu\":{\"source\":1}}}],";
    const char *top = "\"extensionsUsed\":[\"KHR_texture_basisu\"],\"extensionsRequired\":[\"KHR_texture_basisu\"],";
    r = load_tri("req_basisu.gltf", NULL, top, with_core, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_OK, "basisu with fallback: %s: %s", bn_result_string(r), msg);
    r = load_tri("req_basisu.gltf", NULL, top, without, 0, msg, sizeof msg);
    CHECK_MSG(r == BN_ERR_UNSUPPORTED && strstr(msg, "extension KHR_texture_basisu is required"), "%s: %s",
              bn_result_string(r), msg);
}

int main(void)
{
    mkdir_p(TMP);
    test_component_types();
    test_quantized_morph();
    test_versions();
    test_required();
    return bn_test_report("unit_gltf_quant");
}
