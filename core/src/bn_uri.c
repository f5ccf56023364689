/* bn_uri.c: safe resolution of glTF URIs and data: URI decoding. */
#include "bn/bn_uri.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"

static int lower(int c) { return (c >= 'A' && c <= 'Z') ? c + 32 : c; }

static int prefix_nocase(const char *s, const char *p)
{
    for (; *p; s++, p++)
        if (lower((unsigned char)*s) != *p)
            return 0;
    return 1;
}

int bn_uri_is_data(const char *uri) { return uri && prefix_nocase(uri, "data:"); }

static int hexval(int c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    c = lower(c);
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

/* A URI scheme is ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":" (RFC 3986).
 * One letter followed by ':' is treated as a scheme too (it would be a
 * Windows drive letter, which is absolute). */
static int has_scheme(const char *u)
{
    if (!((u[0] >= 'a' && u[0] <= 'z') || (u[0] >= 'A' && u[0] <= 'Z')))
        return 0;
    for (const char *p = u + 1; *p; p++) {
        if (*p == ':')
            return 1;
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') || *p == '+' ||
              *p == '-' || *p == '.'))
            return 0;
    }
    return 0;
}

bn_result bn_uri_resolve(const char *base_dir, const char *uri, int allow_outside, char *out, size_t cap,
                         bn_error *err)
{
    if (!uri || !*uri)
        return bn_error_set(err, BN_ERR_INVALID, "empty URI");
    if (has_scheme(uri))
        return bn_error_set(err, BN_ERR_INVALID, "URI \"%.200s\" has a scheme; only relative paths and data: URIs are allowed",
                            uri);
    /* percent-decode */
    size_t ul = strlen(uri);
    char *dec = malloc(ul + 1);
    if (!dec)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    size_t n = 0;
    for (size_t i = 0; i < ul; i++) {
        if (uri[i] == '%') {
            int h = i + 2 < ul ? hexval((unsigned char)uri[i + 1]) : -1;
            int l = i + 2 < ul ? hexval((unsigned char)uri[i + 2]) : -1;
            if (h < 0 || l < 0) {
                free(dec);
                return bn_error_set(err, BN_ERR_INVALID, "URI \"%.200s\": bad percent escape", uri);
            }
            int c = h * 16 + l;
            if (c == 0) {
                free(dec);
                return bn_error_set(err, BN_ERR_INVALID, "URI \"%.200s\": encodes a NUL byte", uri);
            }
            dec[n++] = (char)c;
            i += 2;
        } else if (uri[i] == '\\') {
            dec[n++] = '/'; /* a backslash is a separator on some systems: treat it as one */
        } else {
            dec[n++] = uri[i];
        }
    }
    dec[n] = '\0';
    int absolute = dec[0] == '/';
    if (absolute && !allow_outside) {
        free(dec);
        return bn_error_set(err, BN_ERR_INVALID, "URI \"%.200s\" is an absolute path (not allowed)", uri);
    }
    /* Walk the segments: "." is dropped, ".." pops; popping past the top escapes. */
    int depth = 0;
    for (char *seg = dec; *seg;) {
        char *slash = strchr(seg, '/');
        size_t sl = slash ? (size_t)(slash - seg) : strlen(seg);
        if (sl == 2 && seg[0] == '.' && seg[1] == '.')
            depth--;
        else if (!(sl == 1 && seg[0] == '.') && sl > 0)
            depth++;
        if (depth < 0 && !allow_outside) {
            free(dec);
            return bn_error_set(err, BN_ERR_INVALID, "URI \"%.200s\" escapes the asset's folder", uri);
        }
        seg += sl;
        if (*seg == '/')
            seg++;
    }
    if (!absolute) {
        /* remove the dot segments ("a/../b" -> "b", "./b" -> "b", RFC 3986
         * 5.2.4) so that no folder named on the way needs to exist */
        size_t o = 0;
        for (char *seg = dec; *seg;) {
            char *slash = strchr(seg, '/');
            size_t sl = slash ? (size_t)(slash - seg) : strlen(seg);
            if (sl == 2 && seg[0] == '.' && seg[1] == '.' && o > 0 && !(o >= 2 && dec[o - 1] == '.' && dec[o - 2] == '.' && (o == 2 || dec[o - 3] == '/'))) {
                while (o > 0 && dec[o - 1] != '/')
                    o--;
                if (o > 0)
                    o--;
            } else if (sl == 0 || (sl == 1 && seg[0] == '.')) {
                /* dropped */
            } else {
                if (o > 0)
                    dec[o++] = '/';
                memmove(dec + o, seg, sl);
                o += sl;
            }
            seg += sl;
            if (*seg == '/')
                seg++;
        }
        dec[o] = '\0';
    }
    int w;
    if (absolute || !base_dir || !*base_dir)
        w = snprintf(out, cap, "%s", dec);
    else
        w = snprintf(out, cap, "%s/%s", base_dir, dec);
    free(dec);
    if (w < 0 || (size_t)w >= cap)
        return bn_error_set(err, BN_ERR_OVERFLOW, "URI \"%.200s\": resolved path too long", uri);
    return BN_OK;
}

static int b64val(int c)
{
    if (c >= 'A' && c <= 'Z')
        return c - 'A';
    if (c >= 'a' && c <= 'z')
        return c - 'a' + 26;
    if (c >= '0' && c <= '9')
        return c - '0' + 52;
    if (c == '+' || c == '-')
        return 62;
    if (c == '/' || c == '_')
        return 63;
    return -1;
}

bn_result bn_data_uri_decode(const char *uri, size_t max_bytes, char *mime, size_t mime_cap, uint8_t **data,
                             size_t *len, bn_error *err)
{
    *data = NULL;
    *len = 0;
    if (!bn_uri_is_data(uri))
        return bn_error_set(err, BN_ERR_INVALID, "not a data: URI");
    const char *p = uri + 5;
    const char *comma = strchr(p, ',');
    if (!comma)
        return bn_error_set(err, BN_ERR_INVALID, "data: URI without ','");
    size_t hl = (size_t)(comma - p);
    int base64 = hl >= 7 && prefix_nocase(comma - 7, ";base64");
    if (mime && mime_cap) {
        size_t ml = 0;
        while (ml < hl && p[ml] != ';' && ml + 1 < mime_cap) {
            mime[ml] = p[ml];
            ml++;
        }
        mime[ml] = '\0';
    }
    const char *s = comma + 1;
    size_t sl = strlen(s);
    if (!base64) {
        if (sl > max_bytes)
            return bn_error_set(err, BN_ERR_INVALID, "data: URI holds more than %zu bytes", max_bytes);
        *data = malloc(sl ? sl : 1);
        if (!*data)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        memcpy(*data, s, sl);
        *len = sl;
        return BN_OK;
    }
    size_t cap;
    if (!bn_size_mul(sl / 4 + 1, 3, &cap))
        return bn_error_set(err, BN_ERR_OVERFLOW, "data: URI too large");
    if (cap > max_bytes + 3)
        return bn_error_set(err, BN_ERR_INVALID, "data: URI holds more than %zu bytes", max_bytes);
    uint8_t *o = malloc(cap ? cap : 1);
    if (!o)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    size_t n = 0;
    unsigned acc = 0;
    int bits = 0, pad = 0;
    for (size_t i = 0; i < sl; i++) {
        int c = (unsigned char)s[i];
        if (c == '=') {
            pad++;
            continue;
        }
        if (c == '\n' || c == '\r' || c == ' ')
            continue;
        int v = b64val(c);
        if (v < 0 || pad) {
            free(o);
            return bn_error_set(err, BN_ERR_INVALID, "data: URI: invalid base64 at offset %zu", i);
        }
        acc = (acc << 6) | (unsigned)v;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            o[n++] = (uint8_t)(acc >> bits);
            acc &= (1u << bits) - 1u;
        }
    }
    if (n > max_bytes) {
        free(o);
        return bn_error_set(err, BN_ERR_INVALID, "data: URI holds more than %zu bytes", max_bytes);
    }
    *data = o;
    *len = n;
    return BN_OK;
}

void bn_path_dirname(const char *path, char *out, size_t cap)
{
    const char *slash = strrchr(path, '/');
    if (!slash) {
        snprintf(out, cap, ".");
        return;
    }
    size_t n = (size_t)(slash - path);
    if (n == 0) {
        snprintf(out, cap, "/");
        return;
    }
    if (n >= cap)
        n = cap - 1;
    memcpy(out, path, n);
    out[n] = '\0';
}
