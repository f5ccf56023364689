/* scene_gltf.h: hand-built glTF fixtures for the scene-layer tests
 * (unit_scene): one binary buffer as a base64 data URI, accessors appended
 * from C arrays, PNG images (stored-deflate encoder, no compression) as
 * bufferViews, and the document's JSON written by the test around them.
 * Header-only; fixed capacities, checked. */
#ifndef SCENE_GLTF_H
#define SCENE_GLTF_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { SG_BUF = 1 << 20, SG_JSON = 1 << 16 };

typedef struct sg_doc {
    unsigned char buf[SG_BUF];
    size_t len;
    char views[SG_JSON], accs[SG_JSON];
    int view_count, acc_count;
    int ok;
} sg_doc;

static inline void sg_init(sg_doc *d)
{
    memset(d, 0, sizeof *d);
    d->ok = 1;
}

/* A bufferView of n bytes (4-byte aligned); returns its index. */
static inline int sg_view(sg_doc *d, const void *data, size_t n, const char *extra)
{
    while (d->len % 4)
        d->buf[d->len++] = 0;
    if (d->len + n > SG_BUF) {
        d->ok = 0;
        return -1;
    }
    memcpy(d->buf + d->len, data, n);
    size_t used = strlen(d->views);
    snprintf(d->views + used, SG_JSON - used, "%s{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu%s%s}",
             d->view_count ? "," : "", d->len, n, extra ? "," : "", extra ? extra : "");
    d->len += n;
    return d->view_count++;
}

static inline const char *sg_type(int comps)
{
    return comps == 1 ? "SCALAR" : comps == 2 ? "VEC2" : comps == 3 ? "VEC3" : comps == 4 ? "VEC4" : "MAT4";
}

static inline size_t sg_csize(int ct) { return ct == 5126 || ct == 5125 ? 4 : (ct == 5123 || ct == 5122 ? 2 : 1); }

/* An accessor of `count` elements of `comps` components of type ct. */
static inline int sg_acc(sg_doc *d, const void *data, int count, int comps, int ct, int normalized)
{
    int v = sg_view(d, data, (size_t)count * (size_t)comps * sg_csize(ct), NULL);
    if (v < 0)
        return -1;
    char mm[512] = "";
    if (ct == 5126 && comps == 3) { /* POSITION needs min/max */
        const float *f = data;
        float lo[3] = {f[0], f[1], f[2]}, hi[3] = {f[0], f[1], f[2]};
        for (int i = 0; i < count; i++)
            for (int k = 0; k < 3; k++) {
                lo[k] = f[3 * i + k] < lo[k] ? f[3 * i + k] : lo[k];
                hi[k] = f[3 * i + k] > hi[k] ? f[3 * i + k] : hi[k];
            }
        snprintf(mm, sizeof mm, ",\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]", lo[0], lo[1], lo[2], hi[0], hi[1],
                 hi[2]);
    }
    size_t used = strlen(d->accs);
    snprintf(d->accs + used, SG_JSON - used, "%s{\"bufferView\":%d,\"componentType\":%d,\"count\":%d,\"type\":\"%s\"%s%s}",
             d->acc_count ? "," : "", v, ct, count, sg_type(comps), normalized ? ",\"normalized\":true" : "", mm);
    return d->acc_count++;
}

static inline int sg_floats(sg_doc *d, const float *f, int count, int comps) { return sg_acc(d, f, count, comps, 5126, 0); }

/* ---- PNG (RGBA8, stored deflate blocks) ---- */

static inline uint32_t sg_crc(uint32_t c, const unsigned char *p, size_t n)
{
    c = ~c;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return ~c;
}

static inline void sg_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16), p[2] = (unsigned char)(v >> 8), p[3] = (unsigned char)v;
}

static inline size_t sg_chunk(unsigned char *out, const char *type, const unsigned char *data, size_t n)
{
    sg_be32(out, (uint32_t)n);
    memcpy(out + 4, type, 4);
    if (n)
        memcpy(out + 8, data, n);
    sg_be32(out + 8 + n, sg_crc(0, out + 4, n + 4));
    return n + 12;
}

/* Encode w x h RGBA8 (w, h small: one stored block per row) as PNG into out (returns the size). */
static inline size_t sg_png(const unsigned char *rgba, int w, int h, unsigned char *out, size_t cap)
{
    size_t row = 1 + 4 * (size_t)w, raw_n = row * (size_t)h;
    size_t z_n = 2 + (size_t)h * (5 + row) + 4;
    if (row > 65535 || 8 + 25 + 12 + z_n + 12 > cap)
        return 0;
    unsigned char *z = malloc(z_n);
    if (!z)
        return 0;
    size_t o = 0;
    z[o++] = 0x78, z[o++] = 0x01;
    uint32_t a = 1, b = 0;
    for (int y = 0; y < h; y++) {
        z[o++] = (unsigned char)(y == h - 1);
        z[o++] = (unsigned char)(row & 255), z[o++] = (unsigned char)(row >> 8);
        z[o++] = (unsigned char)(~row & 255), z[o++] = (unsigned char)((~row >> 8) & 255);
        z[o++] = 0; /* filter: none */
        memcpy(z + o, rgba + (size_t)y * 4 * (size_t)w, 4 * (size_t)w);
        o += 4 * (size_t)w;
    }
    for (int y = 0; y < h; y++)
        for (size_t i = 0; i < row; i++) {
            unsigned v = i == 0 ? 0u : rgba[(size_t)y * 4 * (size_t)w + i - 1];
            a = (a + v) % 65521u;
            b = (b + a) % 65521u;
        }
    (void)raw_n;
    sg_be32(z + o, (b << 16) | a);
    o += 4;
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
    size_t n = 0;
    memcpy(out, sig, 8);
    n = 8;
    unsigned char ihdr[13];
    sg_be32(ihdr, (uint32_t)w);
    sg_be32(ihdr + 4, (uint32_t)h);
    ihdr[8] = 8, ihdr[9] = 6, ihdr[10] = 0, ihdr[11] = 0, ihdr[12] = 0;
    n += sg_chunk(out + n, "IHDR", ihdr, 13);
    n += sg_chunk(out + n, "IDAT", z, o);
    n += sg_chunk(out + n, "IEND", NULL, 0);
    free(z);
    return n;
}

/* A PNG image as a bufferView; returns the view index. */
static inline int sg_png_view(sg_doc *d, const unsigned char *rgba, int w, int h)
{
    static unsigned char png[1 << 16];
    size_t n = sg_png(rgba, w, h, png, sizeof png);
    if (!n) {
        d->ok = 0;
        return -1;
    }
    return sg_view(d, png, n, NULL);
}

static inline void sg_b64(FILE *f, const unsigned char *p, size_t n)
{
    static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)p[i] << 16 | (i + 1 < n ? (uint32_t)p[i + 1] << 8 : 0) | (i + 2 < n ? p[i + 2] : 0);
        fputc(t[v >> 18 & 63], f);
        fputc(t[v >> 12 & 63], f);
        fputc(i + 1 < n ? t[v >> 6 & 63] : '=', f);
        fputc(i + 2 < n ? t[v & 63] : '=', f);
    }
}

/* Write the document: `body` is the JSON members after "asset" (scenes,
 * nodes, meshes, ...) without the buffers, bufferViews and accessors. */
static inline int sg_write(const sg_doc *d, const char *path, const char *body)
{
    if (!d->ok)
        return 0;
    FILE *f = fopen(path, "w");
    if (!f)
        return 0;
    fprintf(f, "{\"asset\":{\"version\":\"2.0\",\"generator\":\"tests/lib/scene_gltf.h\"},\n%s,\n", body);
    fprintf(f, "\"bufferViews\":[%s],\n\"accessors\":[%s],\n", d->views, d->accs);
    fprintf(f, "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,", d->len);
    sg_b64(f, d->buf, d->len);
    fprintf(f, "\"}]}\n");
    return fclose(f) == 0;
}

#endif
