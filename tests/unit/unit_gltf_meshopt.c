/* unit_gltf_meshopt.c: EXT_meshopt_compression decoding at load. Hand-built
 * files (encoded here with libmeshoptimizer) in both fallback forms, the
 * checks of declared sizes and the decode failure; then the corpus's
 * gltfpack outputs against their uncompressed twins
 * (../shared/data/corpus; skipped, exit 77, without it). */
#include <meshoptimizer.h>

#include "gltf_test.h"

#define CORPUS BN_SHARED_DATA_DIR "/corpus"

/* 4 vertices of 12 float bytes + a 4-byte pad (stride 16), 6 u16 indices. */
static const float k_pos[16] = {0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 1, 0.5f, 0};
static const uint16_t k_idx[6] = {0, 1, 2, 2, 1, 3};

/* Writes a .gltf whose buffer 0 holds the compressed streams and buffer 1 is
 * the fallback: no data (fallback_data 0: no uri, "fallback": true when
 * flag), or zeros of the right size (fallback_data 1: a real fallback whose
 * bytes differ from the decoded ones, so the test sees which is used).
 * vstride/icount/corrupt alter the declared stride, index count and the
 * compressed bytes. */
static void write_meshopt(const char *path, int fallback_data, int flag, int vstride, int icount, int corrupt,
                          const char *ifilter)
{
    unsigned char comp[1024];
    size_t vn = meshopt_encodeVertexBuffer(comp, sizeof comp, k_pos, 4, 16);
    const size_t voff = 0, vlen = vn;
    const size_t ioff = (vn + 3) & ~(size_t)3;
    size_t in = meshopt_encodeIndexBuffer(comp + ioff, sizeof comp - ioff, (const unsigned int[]){0, 1, 2, 2, 1, 3}, 6);
    CHECK(vn > 0 && in > 0);
    if (corrupt)
        comp[1] ^= 0xFF, comp[2] ^= 0x5A, comp[ioff] = 0x00; /* bad header bytes and streams */
    const size_t total = ioff + in;
    static char uri0[4096], uri1[512], json[8192];
    strcpy(uri0, "data:application/octet-stream;base64,");
    b64(comp, total, uri0 + strlen(uri0));
    char buf1[1024];
    const size_t flen = 64 + 12; /* 4 * 16 + 6 * 2 */
    if (fallback_data) {
        unsigned char z[76] = {0};
        strcpy(uri1, "data:application/octet-stream;base64,");
        b64(z, sizeof z, uri1 + strlen(uri1));
        snprintf(buf1, sizeof buf1, "{\"byteLength\":%zu,\"uri\":\"%s\"}", flen, uri1);
    } else {
        snprintf(buf1, sizeof buf1, "{\"byteLength\":%zu%s}", flen,
                 flag ? ",\"extensions\":{\"EXT_meshopt_compression\":{\"fallback\":true}}" : "");
    }
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"EXT_meshopt_compression\"],"
             "\"extensionsRequired\":[\"EXT_meshopt_compression\"],"
             "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\","
             "\"min\":[0,0,0],\"max\":[1,1,0.5]},{\"bufferView\":1,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":["
             "{\"buffer\":1,\"byteLength\":64,\"byteStride\":16,\"extensions\":{\"EXT_meshopt_compression\":"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"byteStride\":%d,\"count\":4,\"mode\":\"ATTRIBUTES\"}}},"
             "{\"buffer\":1,\"byteOffset\":64,\"byteLength\":12,\"extensions\":{\"EXT_meshopt_compression\":"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"byteStride\":2,\"count\":%d,\"mode\":\"TRIANGLES\"%s%s%s}}}],"
             "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"%s\"},%s]}",
             voff, vlen, vstride, ioff, in, icount, ifilter ? ",\"filter\":\"" : "", ifilter ? ifilter : "",
             ifilter ? "\"" : "", total, uri0, buf1);
    CHECK(write_text(path, json));
}

static void check_decoded(const char *path, const char *label)
{
    bn_gltf_doc *doc = load(path);
    if (!doc)
        return;
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    CHECK_MSG(v->meshes[0].primitives[0].was_meshopt == 1, "%s", label);
    float p[12];
    uint32_t ix[6];
    bn_error e = {0};
    CHECK(bn_gltf_accessor_read_float(doc, 0, p, 12, &e) == BN_OK);
    CHECK(bn_gltf_accessor_read_index(doc, 1, ix, 6, &e) == BN_OK);
    for (int i = 0; i < 4; i++)
        for (int c = 0; c < 3; c++)
            CHECK_MSG(p[3 * i + c] == k_pos[4 * i + c], "%s: vertex %d component %d: %g", label, i, c, p[3 * i + c]);
    for (int i = 0; i < 6; i++)
        CHECK_MSG(ix[i] == k_idx[i], "%s: index %d: %u", label, i, ix[i]);
    bn_gltf_free(doc);
}

static void expect_fail(const char *path, bn_result code, const char *needle, const char *label)
{
    char msg[512];
    bn_gltf_load_options o = {0};
    o.warn = on_warn;
    const bn_result r = load_code(path, &o, msg, sizeof msg);
    CHECK_MSG(r == code && strstr(msg, needle), "%s: %s: %s (wanted %s with \"%s\")", label, bn_result_string(r), msg,
              bn_result_string(code), needle);
}

static void test_hand_built(void)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/meshopt_nodata.gltf", TMP);
    write_meshopt(path, 0, 1, 16, 6, 0, NULL);
    check_decoded(path, "fallback without data, \"fallback\": true");
    write_meshopt(path, 0, 0, 16, 6, 0, NULL);
    check_decoded(path, "fallback without data, byteLength only");
    write_meshopt(path, 1, 0, 16, 6, 0, NULL);
    check_decoded(path, "fallback with data (zeros; the decoded bytes preferred)");

    write_meshopt(path, 0, 1, 6, 6, 0, NULL);
    expect_fail(path, BN_ERR_INVALID, "/bufferViews/0/extensions/EXT_meshopt_compression/byteStride", "stride 6");
    write_meshopt(path, 0, 1, 260, 6, 0, NULL);
    expect_fail(path, BN_ERR_INVALID, "/bufferViews/0/extensions/EXT_meshopt_compression/byteStride", "stride 260");
    write_meshopt(path, 0, 1, 32, 6, 0, NULL); /* 4 * 32 > the view's 64 bytes */
    expect_fail(path, BN_ERR_INVALID, "/bufferViews/0/extensions/EXT_meshopt_compression: count * byteStride",
                "stride 32");
    write_meshopt(path, 0, 1, 16, 5, 0, NULL);
    expect_fail(path, BN_ERR_INVALID, "/bufferViews/1/extensions/EXT_meshopt_compression/count", "5 triangle indices");
    write_meshopt(path, 0, 1, 16, 6, 0, "OCTAHEDRAL");
    expect_fail(path, BN_ERR_INVALID, "/bufferViews/1/extensions/EXT_meshopt_compression/filter", "filter on indices");
    write_meshopt(path, 0, 1, 16, 6, 1, NULL);
    expect_fail(path, BN_ERR_PARSE, "/bufferViews/0/extensions/EXT_meshopt_compression: ATTRIBUTES decode failed",
                "corrupt data");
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

/* DamagedHelmet glTF-Meshopt (gltfpack -cc) against glTF-Quantized (the
 * same gltfpack run without compression): the same accessors with the same
 * quantization, but gltfpack orders the vertices differently when it
 * compresses, so the twins are matched vertex to vertex and triangle to
 * triangle (compare_twins). POSITION (USHORT, integer-valued) and TEXCOORD_0
 * (normalized USHORT) must match exactly: tolerances of half a grid step
 * (0.5 and 0.5 / 65535) admit only equal values. NORMAL went through the
 * OCTAHEDRAL filter (8-bit octahedral, decoded to 8-bit normalized xyz):
 * within HELMET_NORMAL_TOL per component of the unfiltered 8-bit normals:
 * two 8-bit quantizations of the same unit vector, the octahedral one within
 * half a step of 2/255 per coordinate, amplified at most 2x by the map to
 * xyz, plus half a step 1/254 of the final 8-bit xyz: 2 * (1/255) + 1/254 +
 * 1/254 (the plain one) ~ 0.0157; we check 0.02. */
#define HELMET_NORMAL_TOL 0.02

static void test_helmet(void)
{
    char pm[1024], pq[1024];
    if (!have("DamagedHelmet/glTF-Meshopt/DamagedHelmet.glb", pm, sizeof pm) ||
        !have("DamagedHelmet/glTF-Quantized/DamagedHelmet.glb", pq, sizeof pq))
        return;
    bn_gltf_doc *dm = load_noimg(pm), *dq = load_noimg(pq);
    if (dm && dq) {
        const bn_gltf_view *vm = bn_gltf_get_view(dm), *vq = bn_gltf_get_view(dq);
        const bn_gltf_primitive *a = &vm->meshes[0].primitives[0], *b = &vq->meshes[0].primitives[0];
        CHECK(a->was_meshopt == 1 && b->was_meshopt == 0);
        CHECK(vm->accessors[a->position].component_type == BN_GLTF_UNSIGNED_SHORT &&
              vq->accessors[b->position].component_type == BN_GLTF_UNSIGNED_SHORT);
        CHECK(vm->accessors[a->texcoord0].component_type == vq->accessors[b->texcoord0].component_type &&
              vm->accessors[a->normal].component_type == vq->accessors[b->normal].component_type);
        mesh_data mm = get_mesh(dm, 0, 0), mq = get_mesh(dq, 0, 0);
        CHECK(mm.nv == mq.nv && mm.ni == mq.ni && mm.ni == 46356);
        compare_twins("DamagedHelmet meshopt vs quantized", &mq, &mm, 0.5, HELMET_NORMAL_TOL, 0.5 / 65535.0);
        free_mesh(&mm);
        free_mesh(&mq);
    }
    bn_gltf_free(dm);
    bn_gltf_free(dq);
}

static void rest_world_simple(const bn_gltf_view *v, double *w);

/* SimpleSkin glTF-Meshopt (gltfpack -c) against glTF: gltfpack reorders
 * the vertices, quantizes positions to 14 bits and moves the dequantization
 * into the skin's inverse binds, so the twins are compared posed at rest
 * (world space) with compare_twins: each decoded vertex within one 14-bit
 * step (position range / (2^14 - 1)) of a plain one, and the same
 * triangles. */
static void test_simple_skin(void)
{
    char pm[1024], pp[1024];
    if (!have("SimpleSkin/glTF-Meshopt/SimpleSkin.glb", pm, sizeof pm) ||
        !have("SimpleSkin/glTF/SimpleSkin.gltf", pp, sizeof pp))
        return;
    bn_gltf_doc *d[2] = {load_noimg(pm), load_noimg(pp)};
    mesh_data md[2];
    memset(md, 0, sizeof md);
    int ok = d[0] && d[1];
    for (int k = 0; k < 2 && ok; k++) {
        const bn_gltf_view *v = bn_gltf_get_view(d[k]);
        CHECK(v->meshes[0].primitives[0].was_meshopt == (k == 0));
        int node = -1;
        for (size_t i = 0; i < v->node_count; i++)
            if (v->nodes[i].mesh == 0)
                node = (int)i;
        double *w = calloc(v->node_count * 16, sizeof *w);
        rest_world_simple(v, w);
        md[k] = get_mesh(d[k], 0, 0);
        bn_error e = {0};
        CHECK_MSG(bn_gltf_pose_primitive(d[k], node, 0, w, NULL, 0, md[k].pos, NULL, md[k].nv * 3, &e) == BN_OK, "%s",
                  e.msg);
        free(w);
    }
    if (ok) {
        const double tol = pos_range(md[1].pos, md[1].nv) / 16383.0;
        compare_twins("SimpleSkin meshopt vs plain (posed at rest)", &md[1], &md[0], tol, 1, 1);
    }
    for (int k = 0; k < 2; k++) {
        free_mesh(&md[k]);
        bn_gltf_free(d[k]);
    }
}

/* World matrices at rest from the nodes' TRS (these files have no matrix
 * members; checked), parents before children by repeated passes. */
static void rest_world_simple(const bn_gltf_view *v, double *w)
{
    int *parent = malloc(v->node_count * sizeof *parent);
    for (size_t i = 0; i < v->node_count; i++)
        parent[i] = -1;
    for (size_t i = 0; i < v->node_count; i++)
        for (size_t c = 0; c < v->nodes[i].child_count; c++)
            parent[v->nodes[i].children[c]] = (int)i;
    for (size_t i = 0; i < v->node_count; i++) {
        CHECK(!v->nodes[i].has_matrix);
        /* local = T R S, R from the quaternion (x, y, z, w) */
        const bn_gltf_node *n = &v->nodes[i];
        const double x = n->rotation[0], y = n->rotation[1], z = n->rotation[2], q = n->rotation[3];
        const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * q), 2 * (x * z - y * q),
                             2 * (x * y - z * q), 1 - 2 * (x * x + z * z), 2 * (y * z + x * q),
                             2 * (x * z + y * q), 2 * (y * z - x * q), 1 - 2 * (x * x + y * y)};
        double *m = w + 16 * i;
        memset(m, 0, 16 * sizeof *m);
        for (int c = 0; c < 3; c++)
            for (int k = 0; k < 3; k++)
                m[c * 4 + k] = r[c * 3 + k] * n->scale[c];
        for (int k = 0; k < 3; k++)
            m[12 + k] = n->translation[k];
        m[15] = 1;
    }
    /* compose with the parents: depth at most node_count passes */
    double *local = malloc(v->node_count * 16 * sizeof *local);
    memcpy(local, w, v->node_count * 16 * sizeof *local);
    for (size_t i = 0; i < v->node_count; i++) {
        double acc[16];
        memcpy(acc, local + 16 * i, sizeof acc);
        for (int p = parent[i]; p >= 0; p = parent[p]) {
            double t[16];
            for (int c = 0; c < 4; c++)
                for (int r = 0; r < 4; r++) {
                    double s = 0;
                    for (int k = 0; k < 4; k++)
                        s += local[16 * p + k * 4 + r] * acc[c * 4 + k];
                    t[c * 4 + r] = s;
                }
            memcpy(acc, t, sizeof acc);
        }
        memcpy(w + 16 * i, acc, sizeof acc);
    }
    free(local);
    free(parent);
}

int main(void)
{
    mkdir_p(TMP);
    test_hand_built();
    if (!exists(CORPUS)) {
        printf("unit_gltf_meshopt: %s not found, corpus checks skipped\n", CORPUS);
        return bn_test_failures ? bn_test_report("unit_gltf_meshopt") : 77;
    }
    test_helmet();
    test_simple_skin();
    return bn_test_report("unit_gltf_meshopt");
}
