/* unit_gltf.c: the glTF load/save shim (bn_gltf.h) on the shared scenes and on
 * small files written here: counts, accessor reads, Draco decode and encode,
 * raw extension JSON, save round trips, refusals (bad edits, overwriting the
 * input, unwritable outputs, URI escapes, oversized data: URIs), EXR images
 * and locale independence. Skips (77) when ../shared/data is absent.
 */
#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "bn/bn_gltf.h"
#include "bn/bn_json.h"
#include "bn_test.h"

#define SCENES BN_SHARED_DATA_DIR "/scenes"
#define TMP BN_TEST_TMP_DIR "/gltf"

/* Tolerances of the shipped Draco twins (glTF-Draco folders; made by the
 * Khronos sample pipeline, not by us). Measured maxima of |decoded - plain|
 * are printed by compare_twins(); the bounds below are one quantization step
 * of the bits those files were encoded with (gltf-pipeline defaults:
 * position 11, normal 8, texcoord 10 bits; read off the decoded grids:
 * Box's positions lie on a 1/2047 grid): position range / 2^11, texcoord
 * range / 2^10, normals (octahedral, 8 bits) 0.02 per component. */
#define TWIN_POS_BITS 11
#define TWIN_UV_BITS 10
#define TWIN_NORMAL_TOL 0.02

/* Our own encoder (bn_draco_enc.cpp): POSITION 14 bits, so a decoded position
 * is within range / (2 * (2^14 - 1)) of its input; we check range / 2^14.
 * TEXCOORD_0 12 bits: range / 2^12. NORMAL 10 bits octahedral: 0.005 per
 * component (half a step of 2/1023 in the octahedral square, which bounds
 * the component error). TANGENT is stored unquantized (exact). */
#define ENC_POS_BITS 14
#define ENC_UV_BITS 12
#define ENC_NORMAL_TOL 0.005

static int g_warns;
static char g_last_warn[512];
static void on_warn(void *user, const char *msg)
{
    (void)user;
    g_warns++;
    snprintf(g_last_warn, sizeof g_last_warn, "%s", msg);
}

/* ---------------------------------------------------------------- helpers */

static void mkdir_p(const char *path)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1; *p; p++) {
        if (*p == '/') {
            *p = '\0';
            mkdir(buf, 0777);
            *p = '/';
        }
    }
    mkdir(buf, 0777);
}

static void rm_rf(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0)
        return;
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path);
        if (d) {
            struct dirent *e;
            while ((e = readdir(d))) {
                if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                    continue;
                char sub[2048];
                snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
                rm_rf(sub);
            }
            closedir(d);
        }
        rmdir(path);
    } else {
        unlink(path);
    }
}

static int dir_entries(const char *path)
{
    DIR *d = opendir(path);
    if (!d)
        return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            n++;
    closedir(d);
    return n;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static unsigned char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    fclose(f);
    if (b) {
        b[n] = 0;
        *len = (size_t)n;
    }
    return b;
}

static int write_all(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    int ok = fwrite(data, 1, len, f) == len;
    return fclose(f) == 0 && ok;
}

static int write_text(const char *path, const char *text) { return write_all(path, text, strlen(text)); }

static int copy_file(const char *from, const char *to)
{
    size_t n;
    unsigned char *b = read_all(from, &n);
    if (!b)
        return 0;
    int ok = write_all(to, b, n);
    free(b);
    return ok;
}

static void b64(const unsigned char *d, size_t n, char *out)
{
    static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)d[i] << 16 | (i + 1 < n ? (unsigned)d[i + 1] << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
        out[o++] = t[(v >> 18) & 63];
        out[o++] = t[(v >> 12) & 63];
        out[o++] = i + 1 < n ? t[(v >> 6) & 63] : '=';
        out[o++] = i + 2 < n ? t[v & 63] : '=';
    }
    out[o] = '\0';
}

static bn_gltf_doc *load_opt(const char *path, const bn_gltf_load_options *opt)
{
    bn_gltf_doc *doc = NULL;
    bn_error e = {0};
    bn_result r = bn_gltf_load(path, opt, &doc, &e);
    CHECK_MSG(r == BN_OK && doc, "load %s: %s (%s)", path, e.msg, bn_result_string(r));
    return r == BN_OK ? doc : NULL;
}

static bn_gltf_doc *load(const char *path)
{
    bn_gltf_load_options o = {0};
    o.warn = on_warn;
    return load_opt(path, &o);
}

static bn_gltf_doc *load_noimg(const char *path)
{
    bn_gltf_load_options o = {0};
    o.skip_images = 1;
    o.warn = on_warn;
    return load_opt(path, &o);
}

static bn_result load_code(const char *path, const bn_gltf_load_options *opt, char *msg, size_t cap)
{
    bn_gltf_doc *doc = NULL;
    bn_error e = {0};
    bn_result r = bn_gltf_load(path, opt, &doc, &e);
    if (msg)
        snprintf(msg, cap, "%s", e.msg);
    CHECK(r == BN_OK || doc == NULL);
    bn_gltf_free(doc);
    return r;
}

static float *read_f(const bn_gltf_doc *doc, int acc, size_t *n)
{
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    if (acc < 0 || (size_t)acc >= v->accessor_count)
        return NULL;
    *n = v->accessors[acc].count * (size_t)v->accessors[acc].components;
    float *f = malloc((*n ? *n : 1) * sizeof *f);
    bn_error e = {0};
    bn_result r = bn_gltf_accessor_read_float(doc, acc, f, *n, &e);
    CHECK_MSG(r == BN_OK, "read accessor %d: %s", acc, e.msg);
    return f;
}

static uint32_t *read_i(const bn_gltf_doc *doc, int acc, size_t *n)
{
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    if (acc < 0 || (size_t)acc >= v->accessor_count)
        return NULL;
    *n = v->accessors[acc].count;
    uint32_t *f = malloc((*n ? *n : 1) * sizeof *f);
    bn_error e = {0};
    bn_result r = bn_gltf_accessor_read_index(doc, acc, f, *n, &e);
    CHECK_MSG(r == BN_OK, "read index accessor %d: %s", acc, e.msg);
    return f;
}

static int count_str(const char *const *list, size_t n, const char *s)
{
    int c = 0;
    for (size_t i = 0; i < n; i++)
        c += strcmp(list[i], s) == 0;
    return c;
}

static double pos_range(const float *p, size_t nv)
{
    double lo[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, hi[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX}, r = 0;
    for (size_t i = 0; i < nv; i++)
        for (int c = 0; c < 3; c++) {
            lo[c] = fmin(lo[c], p[3 * i + c]);
            hi[c] = fmax(hi[c], p[3 * i + c]);
        }
    for (int c = 0; c < 3; c++)
        r = fmax(r, hi[c] - lo[c]);
    return r;
}

static double uv_range(const float *t, size_t nv)
{
    double lo[2] = {DBL_MAX, DBL_MAX}, hi[2] = {-DBL_MAX, -DBL_MAX};
    for (size_t i = 0; i < nv; i++)
        for (int c = 0; c < 2; c++) {
            lo[c] = fmin(lo[c], t[2 * i + c]);
            hi[c] = fmax(hi[c], t[2 * i + c]);
        }
    return fmax(hi[0] - lo[0], hi[1] - lo[1]);
}

/* One triangle primitive's vertex data. */
typedef struct mesh_data {
    size_t nv, ni;
    float *pos, *nrm, *uv;
    uint32_t *idx;
} mesh_data;

static mesh_data get_mesh(const bn_gltf_doc *doc, size_t mesh, size_t prim)
{
    mesh_data m = {0};
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    const bn_gltf_primitive *p = &v->meshes[mesh].primitives[prim];
    size_t n = 0;
    m.pos = read_f(doc, p->position, &n);
    m.nv = n / 3;
    m.nrm = p->normal >= 0 ? read_f(doc, p->normal, &n) : NULL;
    m.uv = p->texcoord0 >= 0 ? read_f(doc, p->texcoord0, &n) : NULL;
    m.idx = read_i(doc, p->indices, &m.ni);
    return m;
}

static void free_mesh(mesh_data *m)
{
    free(m->pos);
    free(m->nrm);
    free(m->uv);
    free(m->idx);
}

static int cmp_tri(const void *a, const void *b)
{
    const uint32_t *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x[k] != y[k])
            return x[k] < y[k] ? -1 : 1;
    return 0;
}

/* Rotate (a, b, c) so the smallest comes first; the winding is kept. */
static void rot_min(uint32_t t[3])
{
    while (!(t[0] <= t[1] && t[0] <= t[2])) {
        uint32_t s = t[0];
        t[0] = t[1];
        t[1] = t[2];
        t[2] = s;
    }
}

static const float *g_sort_pos;
static int cmp_by_x(const void *a, const void *b)
{
    const float xa = g_sort_pos[3 * *(const uint32_t *)a], xb = g_sort_pos[3 * *(const uint32_t *)b];
    return xa < xb ? -1 : xa > xb;
}

static int g_quiet;

enum { MAX_CAND = 4 };

/* A (reference) and B (Draco-decoded) describe the same triangles: every B
 * vertex lies within the tolerances of an A vertex (position, normal and uv
 * per component), and every B triangle is an A triangle (same winding) whose
 * vertices are within the tolerances of its own, one to one. A vertex may
 * have several A candidates (seams: distinct vertices closer than the
 * quantization step), so triangles are matched over the candidates. */
static void compare_twins(const char *label, const mesh_data *A, const mesh_data *B, double tol_pos, double tol_nrm,
                          double tol_uv)
{
    CHECK_MSG(A->ni == B->ni, "%s: %zu vs %zu indices", label, A->ni, B->ni);
    /* A vertices sorted by x, for a window search */
    uint32_t *ord = malloc((A->nv ? A->nv : 1) * sizeof *ord);
    for (size_t i = 0; i < A->nv; i++)
        ord[i] = (uint32_t)i;
    g_sort_pos = A->pos;
    qsort(ord, A->nv, sizeof *ord, cmp_by_x);
    uint32_t *cand = malloc((B->nv ? B->nv : 1) * MAX_CAND * sizeof *cand);
    int *ncand = calloc(B->nv ? B->nv : 1, sizeof *ncand);
    double ep = 0, en = 0, eu = 0;
    size_t unmatched = 0;
    for (size_t i = 0; i < B->nv; i++) {
        const float x = B->pos[3 * i];
        size_t lo = 0, hi = A->nv;
        while (lo < hi) { /* first A vertex with x >= x - tol */
            size_t mid = (lo + hi) / 2;
            if (A->pos[3 * ord[mid]] < x - tol_pos)
                lo = mid + 1;
            else
                hi = mid;
        }
        double best = DBL_MAX;
        size_t bj = 0;
        for (size_t k = lo; k < A->nv && A->pos[3 * ord[k]] <= x + tol_pos; k++) {
            const size_t j = ord[k];
            double d = 0;
            for (int c = 0; c < 3; c++)
                d = fmax(d, fabs(B->pos[3 * i + c] - A->pos[3 * j + c]) / tol_pos);
            if (A->nrm && B->nrm)
                for (int c = 0; c < 3; c++)
                    d = fmax(d, fabs(B->nrm[3 * i + c] - A->nrm[3 * j + c]) / tol_nrm);
            if (A->uv && B->uv)
                for (int c = 0; c < 2; c++)
                    d = fmax(d, fabs(B->uv[2 * i + c] - A->uv[2 * j + c]) / tol_uv);
            if (d <= 1.0 && ncand[i] < MAX_CAND)
                cand[i * MAX_CAND + (size_t)ncand[i]++] = (uint32_t)j;
            if (d < best) {
                best = d;
                bj = j;
            }
        }
        if (best == DBL_MAX) {
            unmatched++;
            continue;
        }
        for (int c = 0; c < 3; c++) {
            ep = fmax(ep, fabs(B->pos[3 * i + c] - A->pos[3 * bj + c]));
            if (A->nrm && B->nrm)
                en = fmax(en, fabs(B->nrm[3 * i + c] - A->nrm[3 * bj + c]));
        }
        if (A->uv && B->uv)
            for (int c = 0; c < 2; c++)
                eu = fmax(eu, fabs(B->uv[2 * i + c] - A->uv[2 * bj + c]));
    }
    if (!g_quiet)
        printf("%s: %zu/%zu vertices, max |error| position %.3g (tol %.3g), normal %.3g (tol %.3g), uv %.3g (tol %.3g)\n",
               label, B->nv, A->nv, ep, tol_pos, en, tol_nrm, eu, tol_uv);
    CHECK_MSG(unmatched == 0, "%s: %zu vertices with no A vertex within the position tolerance", label, unmatched);
    CHECK_MSG(ep <= tol_pos, "%s: position error %.3g > %.3g", label, ep, tol_pos);
    CHECK_MSG(en <= tol_nrm, "%s: normal error %.3g > %.3g", label, en, tol_nrm);
    CHECK_MSG(eu <= tol_uv, "%s: texcoord error %.3g > %.3g", label, eu, tol_uv);
    for (size_t i = 0; i < B->ni; i++)
        CHECK(B->idx[i] < B->nv);
    if (A->ni == B->ni && unmatched == 0) {
        const size_t nt = A->ni / 3;
        uint32_t *ta = malloc((nt ? nt : 1) * 3 * sizeof *ta);
        for (size_t f = 0; f < nt; f++) {
            memcpy(ta + 3 * f, A->idx + 3 * f, 3 * sizeof *ta);
            rot_min(ta + 3 * f);
        }
        qsort(ta, nt, 3 * sizeof *ta, cmp_tri);
        char *used = calloc(nt ? nt : 1, 1);
        size_t missing = 0;
        for (size_t f = 0; f < nt; f++) {
            const uint32_t *b = B->idx + 3 * f;
            int found = 0;
            for (int c0 = 0; c0 < ncand[b[0]] && !found; c0++)
                for (int c1 = 0; c1 < ncand[b[1]] && !found; c1++)
                    for (int c2 = 0; c2 < ncand[b[2]] && !found; c2++) {
                        uint32_t t[3] = {cand[b[0] * MAX_CAND + (size_t)c0], cand[b[1] * MAX_CAND + (size_t)c1],
                                         cand[b[2] * MAX_CAND + (size_t)c2]};
                        rot_min(t);
                        size_t lo = 0, hi = nt;
                        while (lo < hi) {
                            size_t mid = (lo + hi) / 2;
                            if (cmp_tri(ta + 3 * mid, t) < 0)
                                lo = mid + 1;
                            else
                                hi = mid;
                        }
                        for (size_t k = lo; k < nt && !cmp_tri(ta + 3 * k, t) && !found; k++)
                            if (!used[k])
                                used[k] = found = 1;
                    }
            missing += !found;
        }
        CHECK_MSG(missing == 0, "%s: %zu of %zu triangles have no twin", label, missing, nt);
        free(ta);
        free(used);
    }
    free(ord);
    free(cand);
    free(ncand);
}

static char g_dir[2048];
static const char *fresh_dir(const char *name)
{
    snprintf(g_dir, sizeof g_dir, "%s/%s", TMP, name);
    rm_rf(g_dir);
    mkdir_p(g_dir);
    return g_dir;
}

/* A one-triangle glTF: 3 float positions + 3 u16 indices (44 bytes). */
static void tri_bytes(unsigned char out[44])
{
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint16_t i[4] = {0, 1, 2, 0};
    memcpy(out, p, 36);
    memcpy(out + 36, i, 8);
}

static void write_tri_gltf(const char *path, const char *buffer_uri, const char *extra_top, const char *mat_ext,
                           const char *node_ext, const char *images)
{
    char json[16384];
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},%s\"scene\":0,\"scenes\":[{\"nodes\":[0,1]}],"
             "\"nodes\":[{\"mesh\":0%s%s},{\"name\":\"plain\"}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":0}]}],"
             "\"materials\":[{\"name\":\"m\"%s%s}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             "\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36,\"target\":34962},"
             "{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6,\"target\":34963}],"
             "%s"
             "\"buffers\":[{\"byteLength\":44,\"uri\":\"%s\"}]}",
             extra_top ? extra_top : "", node_ext ? ",\"extensions\":" : "", node_ext ? node_ext : "",
             mat_ext ? ",\"extensions\":" : "", mat_ext ? mat_ext : "", images ? images : "", buffer_uri);
    CHECK(write_text(path, json));
}

static void tri_data_uri(char *out)
{
    unsigned char b[44];
    tri_bytes(b);
    strcpy(out, "data:application/octet-stream;base64,");
    b64(b, 44, out + strlen(out));
}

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
        char *t = (char *)read_all(out, &n);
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
    char json[8192];
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":80,\"uri\":\"%s\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":4},{\"buffer\":0,\"byteOffset\":4,\"byteLength\":6},"
             "{\"buffer\":0,\"byteOffset\":12,\"byteLength\":28,\"byteStride\":16},"
             "{\"buffer\":0,\"byteOffset\":40,\"byteLength\":16},{\"buffer\":0,\"byteOffset\":56,\"byteLength\":12},"
             "{\"buffer\":0,\"byteOffset\":68,\"byteLength\":3},{\"buffer\":0,\"byteOffset\":72,\"byteLength\":8}],"
             "\"accessors\":["
             "{\"bufferView\":0,\"componentType\":5121,\"normalized\":true,\"count\":2,\"type\":\"VEC2\"},"
             "{\"bufferView\":1,\"componentType\":5122,\"normalized\":true,\"count\":3,\"type\":\"SCALAR\"},"
             "{\"bufferView\":2,\"componentType\":5126,\"count\":2,\"type\":\"VEC3\"},"
             "{\"bufferView\":3,\"componentType\":5126,\"count\":4,\"type\":\"SCALAR\",\"sparse\":{\"count\":2,"
             "\"indices\":{\"bufferView\":4,\"componentType\":5121},\"values\":{\"bufferView\":4,\"byteOffset\":4}}},"
             "{\"bufferView\":5,\"componentType\":5121,\"count\":3,\"type\":\"SCALAR\"},"
             "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"componentType\":5126,\"count\":3,\"type\":\"SCALAR\"},"
             "{\"bufferView\":6,\"componentType\":5121,\"count\":1,\"type\":\"MAT2\"},"
             "{\"bufferView\":0,\"componentType\":5126,\"count\":4611686018427387904,\"type\":\"VEC4\"},"
             "{\"bufferView\":3,\"componentType\":5126,\"count\":1,\"type\":\"SCALAR\",\"sparse\":{\"count\":2,"
             "\"indices\":{\"bufferView\":4,\"componentType\":5121},\"values\":{\"bufferView\":4,\"byteOffset\":4}}},"
             "{\"bufferView\":1,\"byteOffset\":2,\"componentType\":5126,\"count\":2,\"type\":\"SCALAR\"}"
             "]}",
             uri);
    /* the same without the invalid accessors 8..10 (json + cut) */
    char valid[8192];
    snprintf(valid, sizeof valid, "%s", json);
    char *cut = strstr(valid, "{\"bufferView\":0,\"componentType\":5126,\"count\":4611686018427387904");
    if (cut) {
        cut[-1] = ']';
        cut[0] = '}';
        cut[1] = '\0';
    }
    char path[1024];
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
    CHECK(bn_gltf_accessor_read_float(doc, 5, f, 16, &e) == BN_ERR_INVALID); /* past its bufferView */
    CHECK(bn_gltf_accessor_read_float(doc, 6, f, 16, &e) == BN_OK && f[0] == 0 && f[2] == 0);
    CHECK(bn_gltf_accessor_read_float(doc, 7, f, 16, &e) == BN_OK);
    CHECK(f[0] == 1 && f[1] == 2 && f[2] == 3 && f[3] == 4);
    CHECK(bn_gltf_accessor_read_float(doc, 8, f, 16, &e) != BN_OK); /* count * 4 overflows */
    CHECK(bn_gltf_accessor_read_float(doc, 9, f, 16, &e) == BN_ERR_INVALID); /* sparse.count > count */
    CHECK(bn_gltf_accessor_read_float(doc, 10, f, 16, &e) == BN_ERR_INVALID); /* offset 2 + 8 > 6 */
    CHECK(bn_gltf_accessor_read_index(doc, 2, u, 8, &e) == BN_ERR_INVALID);   /* float is not an index type */
    CHECK(bn_gltf_accessor_read_float(doc, 2, f, 5, &e) == BN_ERR_INVALID_ARG);
    CHECK(bn_gltf_accessor_read_float(doc, -1, f, 16, &e) == BN_ERR_INVALID_ARG);
    CHECK(bn_gltf_accessor_read_float(doc, 11, f, 16, &e) == BN_ERR_INVALID_ARG);
    /* an invalid accessor fails the save; without them, a sparse accessor
     * is written dense */
    char out[1024];
    snprintf(out, sizeof out, "%s/dense.glb", dir);
    CHECK(bn_gltf_save(doc, NULL, out, &e) == BN_ERR_INVALID && !exists(out));
    bn_gltf_free(doc);
    snprintf(path, sizeof path, "%s/valid.gltf", dir);
    CHECK(write_text(path, valid));
    doc = load(path);
    if (!doc)
        return;
    CHECK(bn_gltf_get_view(doc)->accessor_count == 8);
    CHECK_MSG(bn_gltf_save(doc, NULL, out, &e) == BN_OK, "%s", e.msg);
    bn_gltf_doc *d2 = load(out);
    if (d2) {
        CHECK(bn_gltf_get_view(d2)->accessors[3].sparse == 0);
        CHECK(bn_gltf_accessor_read_float(d2, 3, f, 16, &e) == BN_OK && f[1] == 20 && f[3] == 40 && f[2] == 3);
        CHECK(bn_gltf_accessor_read_float(d2, 0, f, 16, &e) == BN_OK && f[1] == 1.0f);
        CHECK(bn_gltf_accessor_read_float(d2, 7, f, 16, &e) == BN_OK && f[3] == 4);
        bn_gltf_free(d2);
    }
    bn_gltf_free(doc);
}

static int edit_count_burnish(const bn_gltf_view *v) { return count_str(v->extensions_used, v->extensions_used_count, "BURNISH_metals"); }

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
        for (size_t i = 0; i < v->extensions_used_count; i++) /* Draco input is written uncompressed */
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
    /* Draco-decoded input saved uncompressed, with its images (copied / embedded) */
    roundtrip(bottle, "bottle.gltf", 0, 0);
    roundtrip(bottle, "bottle.glb", 0, 0);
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
    unsigned char *before = read_all(b, &n0);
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
    unsigned char *after = read_all(b, &n1);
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
    unsigned char *text = read_all(p, &n);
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

static void test_draco_errors(void)
{
    const char *dir = fresh_dir("draco-bad");
    char a[1024], b[1200], msg[BN_ERROR_MSG_MAX];
    snprintf(a, sizeof a, "%s/Box/glTF-Draco/Box.gltf", SCENES);
    snprintf(b, sizeof b, "%s/Box.gltf", dir);
    CHECK(copy_file(a, b));
    snprintf(a, sizeof a, "%s/Box/glTF-Draco/Box.bin", SCENES);
    size_t n;
    unsigned char *bin = read_all(a, &n);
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
    unsigned char *text = read_all(a, &n);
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
    unsigned char *t = read_all(path, &n);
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
                        size_t na, nb, hit = 0;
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
        char *t = (char *)read_all(out, &n);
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
    char probe[1024];
    snprintf(probe, sizeof probe, "%s/Box/glTF/Box.gltf", SCENES);
    if (!exists(probe)) {
        printf("unit_gltf: %s not found, skipped\n", SCENES);
        return 77;
    }
    mkdir_p(TMP);
    test_box_variants();
    test_waterbottle();
    test_other_scenes();
    test_all_scenes();
    test_size_limits();
    test_raw_extensions();
    test_invalid_documents();
    test_accessor_reads();
    test_roundtrips();
    test_bad_edits();
    test_overwrite_and_io();
    test_uris();
    test_images();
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
    return bn_test_report("unit_gltf");
}
