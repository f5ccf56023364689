/* bn_exr_internal.h: what bn_exr.c (the shared source and sink, decoding,
 * lat-long RGB images) gives bn_exr_chain.c (cube chains). Internal to the
 * core library. */
#ifndef BN_EXR_INTERNAL_H
#define BN_EXR_INTERNAL_H

#include <openexr.h>
#include <stddef.h>
#include <stdint.h>

#include "bn/bn_atomic.h"
#include "bn/bn_exr.h"

/* OpenEXR error messages: the callback runs on the calling thread (the core
 * library has no threads of its own); it keeps the last message here. */
extern _Thread_local char bn_exr_tl_msg[256];

/* Clear the recorded message, then make the call. */
#define EXR(call) (bn_exr_tl_msg[0] = '\0', (call))

/* The recorded message, else OpenEXR's default one for rv. */
const char *bn_exr_exr_msg(exr_result_t rv);

/* ---- input: memory or a file read with pread ---- */

typedef struct src {
    const unsigned char *data; /* memory source, or NULL */
    int fd;                    /* file source, or -1 */
    size_t size;
    int io_errno; /* set when a file read failed */
    uint64_t max_bytes; /* the memory budget of the decode (0: BN_MAX_MEMORY_DEFAULT; bn_budget.h) */
} src;

/* A read context's initializer over s, its sizes capped. */
exr_context_initializer_t bn_exr_read_init(src *s, int max_w, int max_h, int max_tile, int strict);
/* The bn_result of a failed read: out of memory, I/O, unsupported or parse. */
bn_result bn_exr_read_code(exr_result_t rv, const src *s);
/* "name: what: reason" with the class of bn_exr_read_code. */
bn_result bn_exr_read_fail(bn_error *err, const src *s, exr_result_t rv, const char *name, const char *what);
/* Open `path` as a pread source (a regular file, inside folder unless it is
 * NULL or allow_outside: bn_fs.h); bn_exr_src_close closes it. */
bn_result bn_exr_src_open_file(src *s, const char *path, const char *folder, int allow_outside, bn_error *err);
void bn_exr_src_close(src *s);
/* Start reading s with init into *ctx: BN_OK, else "name: not a readable
 * OpenEXR file: reason" (*ctx NULL). */
bn_result bn_exr_read_start(src *s, const char *name, const exr_context_initializer_t *init, exr_context_t *ctx,
                            bn_error *err);
/* Open path as a source, run read(s, path, out, info, err), close it. */
typedef bn_result (*bn_exr_reader)(src *s, const char *name, void *out, void *info, bn_error *err);
bn_result bn_exr_read_file(const char *path, const char *folder, int allow_outside, bn_exr_reader read, void *out,
                           void *info, bn_error *err, uint64_t max_bytes);
/* exr_finish a context when there is one; *ctx is NULL after. */
void bn_exr_finish(exr_context_t *ctx);

/* ---- output: pwrite into a bn_atomic temp file ---- */

typedef struct sink {
    int fd;
    int io_errno;
    int writes; /* write calls so far (the fault hook counts the first as the file's write step) */
} sink;

exr_pixel_type_t bn_exr_exr_type(bn_exr_pixel p);

/* One plane of float data to encode or decode: component `comp` of elements
 * of `ncomp` floats, in an image `width` floats per row. */
typedef struct plane {
    const char *channel;
    float *base;
    int ncomp, comp;
} plane;

/* Encode every scanline chunk of `part` (an image `width` x `height`) from
 * the planes. */
exr_result_t bn_exr_encode_part(exr_context_t ctx, int part, int width, int height, const plane *pl, int npl);

/* A file being written: the atomic temp file, its sink, the context and what
 * the writer is doing (the failure message's middle). */
typedef struct bn_exr_writer {
    bn_atomic_file af;
    sink k;
    exr_context_t ctx;
    const char *what;
} bn_exr_writer;
/* Open path atomically and start writing it: a failure to open is returned
 * (err set, nothing to end); else BN_OK with exr_start_write's result in *rv,
 * and bn_exr_write_end must follow. */
bn_result bn_exr_write_begin(bn_exr_writer *w, const char *path, exr_result_t *rv, bn_error *err);
/* Write the header (rv the result so far); returns the new result. */
exr_result_t bn_exr_write_header(bn_exr_writer *w, exr_result_t rv);
/* Finish the file when rv is a success and commit it; else the error
 * "path: what: reason" and the temp file removed. */
bn_result bn_exr_write_end(bn_exr_writer *w, exr_result_t rv, const char *path, bn_error *err);

/* ---- decoding ---- */

/* Decode every scanline chunk of a part whose data window is `width` x
 * `height` from (0, min_y) into the planes; errors name `name` and `where`. */
bn_result bn_exr_decode_scanlines(exr_const_context_t ctx, int part, const plane *pl, int npl, int min_y, int width,
                                  int height, const src *s, const char *name, const char *where, bn_error *err);
/* The chunk offset table (8 bytes a chunk) must fit in the data. */
bn_result bn_exr_check_chunk_table(exr_const_context_t ctx, int part, const src *s, const char *name,
                                   const char *where, bn_error *err);
/* Decoded bytes may not exceed what the stored bytes can expand to. */
bn_result bn_exr_check_ratio(size_t decoded, const src *s, const char *name, bn_error *err);
/* Every scanline chunk of the part stores its bytes inside the file (offset
 * and declared size), before a decoder allocates them. */
bn_result bn_exr_check_chunks_fit(exr_const_context_t ctx, int part, const src *s, const char *name, const char *where,
                                  bn_error *err);
/* The same with a codec's ratio; messages read "name: where: ..." (where may be ""). */
bn_result bn_exr_check_ratio_of(size_t decoded, size_t ratio, const src *s, const char *name, const char *where,
                                bn_error *err);
/* "ZIP", "DWAB", ... for an exr_compression_t; "unknown" out of range. */
const char *bn_exr_compression_name(int comp);
/* Sum of the bytes per pixel of every channel of a part (overflow-checked). */
int bn_exr_channel_bytes(const exr_attr_chlist_t *cl, size_t *out);
const char *bn_exr_pixel_name(exr_pixel_type_t t);
int bn_exr_attr_string_is(const char *str, int32_t len, const char *want);

/* ---- values ---- */

/* Check `n` values of `ncomp` components for finiteness (and the HALF range
 * when half != 0). The values are texels of a face strip of face size s
 * (s > 0) or rows of an image `width` wide (s == 0). */
bn_result bn_exr_check_values(const float *v, size_t n, int ncomp, const char *const *names, int half, int s,
                              int width, const char *path, const char *where, bn_result code, bn_error *err);
extern const char *const bn_exr_rgb_names[3];

#endif
