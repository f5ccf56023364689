/* gltf_test.h: what the unit_gltf_* tests share: the Draco tolerances, the
 * warning counter, file and directory helpers, loads, accessor reads, mesh
 * comparison of Draco twins, and the one-triangle files written here. */
#ifndef GLTF_TEST_H
#define GLTF_TEST_H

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
#include "bn_test_io.h"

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
static inline void on_warn(void *user, const char *msg)
{
    (void)user;
    g_warns++;
    snprintf(g_last_warn, sizeof g_last_warn, "%s", msg);
}

/* ---------------------------------------------------------------- helpers */

static inline void mkdir_p(const char *path)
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

static inline void rm_rf(const char *path)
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

static inline int dir_entries(const char *path)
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

static inline int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static inline int write_all(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    int ok = fwrite(data, 1, len, f) == len;
    return fclose(f) == 0 && ok;
}

static inline int write_text(const char *path, const char *text) { return write_all(path, text, strlen(text)); }

static inline int copy_file(const char *from, const char *to)
{
    size_t n;
    unsigned char *b = bn_test_read_file(from, &n);
    if (!b)
        return 0;
    int ok = write_all(to, b, n);
    free(b);
    return ok;
}

static inline void b64(const unsigned char *d, size_t n, char *out)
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

static inline bn_gltf_doc *load_opt(const char *path, const bn_gltf_load_options *opt)
{
    bn_gltf_doc *doc = NULL;
    bn_error e = {0};
    bn_result r = bn_gltf_load(path, opt, &doc, &e);
    CHECK_MSG(r == BN_OK && doc, "load %s: %s (%s)", path, e.msg, bn_result_string(r));
    return r == BN_OK ? doc : NULL;
}

static inline bn_gltf_doc *load(const char *path)
{
    bn_gltf_load_options o = {0};
    o.warn = on_warn;
    return load_opt(path, &o);
}

static inline bn_gltf_doc *load_noimg(const char *path)
{
    bn_gltf_load_options o = {0};
    o.skip_images = 1;
    o.warn = on_warn;
    return load_opt(path, &o);
}

static inline bn_result load_code(const char *path, const bn_gltf_load_options *opt, char *msg, size_t cap)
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

static inline float *read_f(const bn_gltf_doc *doc, int acc, size_t *n)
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

static inline uint32_t *read_i(const bn_gltf_doc *doc, int acc, size_t *n)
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

static inline int count_str(const char *const *list, size_t n, const char *s)
{
    int c = 0;
    for (size_t i = 0; i < n; i++)
        c += strcmp(list[i], s) == 0;
    return c;
}

static inline double pos_range(const float *p, size_t nv)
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

static inline double uv_range(const float *t, size_t nv)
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

static inline mesh_data get_mesh(const bn_gltf_doc *doc, size_t mesh, size_t prim)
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

static inline void free_mesh(mesh_data *m)
{
    free(m->pos);
    free(m->nrm);
    free(m->uv);
    free(m->idx);
}

static inline int cmp_tri(const void *a, const void *b)
{
    const uint32_t *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x[k] != y[k])
            return x[k] < y[k] ? -1 : 1;
    return 0;
}

/* Rotate (a, b, c) so the smallest comes first; the winding is kept. */
static inline void rot_min(uint32_t t[3])
{
    while (!(t[0] <= t[1] && t[0] <= t[2])) {
        uint32_t s = t[0];
        t[0] = t[1];
        t[1] = t[2];
        t[2] = s;
    }
}

static const float *g_sort_pos;
static inline int cmp_by_x(const void *a, const void *b)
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
static inline void compare_twins(const char *label, const mesh_data *A, const mesh_data *B, double tol_pos, double tol_nrm,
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
static inline const char *fresh_dir(const char *name)
{
    snprintf(g_dir, sizeof g_dir, "%s/%s", TMP, name);
    rm_rf(g_dir);
    mkdir_p(g_dir);
    return g_dir;
}

/* A one-triangle glTF: 3 float positions + 3 u16 indices (44 bytes). */
static inline void tri_bytes(unsigned char out[44])
{
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint16_t i[4] = {0, 1, 2, 0};
    memcpy(out, p, 36);
    memcpy(out + 36, i, 8);
}

static inline void write_tri_gltf(const char *path, const char *buffer_uri, const char *extra_top, const char *mat_ext,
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

static inline void tri_data_uri(char *out)
{
    unsigned char b[44];
    tri_bytes(b);
    strcpy(out, "data:application/octet-stream;base64,");
    b64(b, 44, out + strlen(out));
}

/* The start of each unit_gltf_* main: 0 when the shared scenes are there
 * (the temp folder made), else the skip code 77 with the reason printed. */
static inline int gltf_test_begin(const char *name)
{
    char probe[1024];
    snprintf(probe, sizeof probe, "%s/Box/glTF/Box.gltf", SCENES);
    if (!exists(probe)) {
        printf("%s: %s not found, skipped\n", name, SCENES);
        return 77;
    }
    mkdir_p(TMP);
    return 0;
}

#endif
