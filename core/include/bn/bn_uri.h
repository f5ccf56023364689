/* bn_uri.h: resolving glTF URIs safely.
 *
 * A relative URI is resolved against the asset's folder after percent-decoding.
 * It may not escape that folder ("../" past the top, an absolute path, a
 * "file:" or any other scheme) unless the caller allows it. data: URIs are
 * decoded with a size bound. Every size computation is overflow-checked.
 */
#ifndef BN_URI_H
#define BN_URI_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Default bound for data: URIs (decoded bytes). */
#define BN_DATA_URI_MAX ((size_t)256 << 20)

/* 1 if uri starts with "data:" (case-insensitive scheme). */
int bn_uri_is_data(const char *uri);

/* Resolve a relative URI against base_dir ("" or NULL = current directory)
 * into out (cap bytes). allow_outside = 1 also accepts absolute paths and
 * "../" escapes (file: URIs are still refused: use a plain path).
 * Errors: BN_ERR_INVALID (escapes, scheme, bad percent escape, NUL),
 * BN_ERR_OVERFLOW (does not fit in out). */
bn_result bn_uri_resolve(const char *base_dir, const char *uri, int allow_outside, char *out, size_t cap,
                         bn_error *err);

/* Decode a data: URI ("data:[<mime>][;base64],<data>"). *data is malloc'd
 * (caller frees); mime (may be NULL) receives the media type (cap bytes).
 * Refuses more than max_bytes of decoded data (BN_ERR_INVALID). */
bn_result bn_data_uri_decode(const char *uri, size_t max_bytes, char *mime, size_t mime_cap, uint8_t **data,
                             size_t *len, bn_error *err);

/* The folder part of a path ("a/b/c.gltf" -> "a/b", "c.gltf" -> "."), into out. */
void bn_path_dirname(const char *path, char *out, size_t cap);

#ifdef __cplusplus
}
#endif
#endif
