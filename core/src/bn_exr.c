/* bn_exr.c: probe cube chains and RGB images in OpenEXR, with the OpenEXR 3.1
 * C core API (openexr.h). See bn_exr.h for the normative chain layout.
 *
 * Safety rules for input files (they may come from untrusted glTF assets):
 *  - the library reads through our own read/size callbacks (memory or pread),
 *    so every read is bounded by the real data size;
 *  - image and tile sizes are capped in the context initializer, every size
 *    we compute goes through bn_checked.h, and before allocating any pixel
 *    memory we require the data to be plausible for the number of bytes
 *    actually present (the chunk offset table must fit, and the decoded size
 *    may not exceed the stored size times the largest ratio of the codecs
 *    we accept);
 *  - each chunk's position and size are checked against the expected layout
 *    before it is decoded into our buffers, so a corrupt chunk header can
 *    never make the decoder write outside them.
 * OpenEXR reports errors through a callback; ours only records the message
 * (the library never prints).
 */
#include "bn/bn_exr.h"
#include "bn/bn_fs.h"
#include "bn_exr_imf.h"
#include "bn_exr_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <openexr.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bn/bn_atomic.h"
#include "bn/bn_budget.h"
#include "bn/bn_checked.h"

/* Largest finite HALF value. */
#define HALF_MAX 65504.0f

/* Caps for bn_exr_read_rgb (lat-long skies, frames): 32768 per side and
 * 2^28 pixels (3 GiB of float RGB). Tiles up to 8192 per side. */
enum { RGB_MAX_DIM = 32768, RGB_MAX_TILE = 8192 };
#define RGB_MAX_PIXELS ((size_t)1 << 28)

/* Largest plausible decoded/stored byte ratio of the lossless codecs:
 * deflate (ZIP, ZIPS) is bounded by 1032:1 (zlib's documented limit), EXR
 * RLE by 64:1 (two bytes expand to at most 128), PXR24 is deflate over 3
 * of 4 bytes (1376:1), and PIZ by our estimate stays below 512:1 (a Huffman
 * run of 255 repeats of a 16-bit symbol costs a symbol code, a run code and
 * 8 bits). 2048 leaves headroom; a constant slack covers tiny images. */
#define MAX_RATIO ((size_t)2048)
#define RATIO_SLACK ((size_t)1 << 16)
/* DWAA/DWAB: an 8 x 8 block of a flat channel costs at least its DC value
 * and one end-of-block AC code (2 bytes each) before deflate, which
 * shrinks at most 1032:1; the block holds 64 pixels of 2 (HALF) or 4
 * (FLOAT, quantised to half first) bytes: 256 * 1032 / 4 = 66048:1.
 * 2^17 leaves headroom (docs/ecosystem.md §6). */
#define DWA_MAX_RATIO ((size_t)1 << 17)

/* ------------------------------------------------------------------------ */
/* OpenEXR error messages: the callback runs on the calling thread (the core
 * library has no threads of its own); it keeps the last message. */

_Thread_local char bn_exr_tl_msg[256];

static void on_exr_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt;
    (void)code;
    snprintf(bn_exr_tl_msg, sizeof bn_exr_tl_msg, "%s", msg ? msg : "");
}

const char *bn_exr_exr_msg(exr_result_t rv)
{
    return bn_exr_tl_msg[0] ? bn_exr_tl_msg : exr_get_default_error_message(rv);
}

/* ------------------------------------------------------------------------ */
/* Input: memory or a file read with pread. */

static int64_t src_read(exr_const_context_t ctxt, void *userdata, void *buffer, uint64_t sz, uint64_t offset,
                        exr_stream_error_func_ptr_t error_cb)
{
    (void)ctxt;
    (void)error_cb;
    src *s = userdata;
    if (offset >= s->size)
        return 0;
    uint64_t n = s->size - offset;
    if (n > sz)
        n = sz;
    if (n > (uint64_t)INT64_MAX / 2)
        n = (uint64_t)INT64_MAX / 2;
    if (s->data) {
        memcpy(buffer, s->data + offset, (size_t)n);
        return (int64_t)n;
    }
    uint64_t done = 0;
    while (done < n) {
        ssize_t r = pread(s->fd, (unsigned char *)buffer + done, (size_t)(n - done), (off_t)(offset + done));
        if (r < 0) {
            if (errno == EINTR)
                continue;
            s->io_errno = errno;
            return -1;
        }
        if (r == 0)
            break;
        done += (uint64_t)r;
    }
    return (int64_t)done;
}

static int64_t src_size(exr_const_context_t ctxt, void *userdata)
{
    (void)ctxt;
    const src *s = userdata;
    return (int64_t)s->size;
}

exr_context_initializer_t bn_exr_read_init(src *s, int max_w, int max_h, int max_tile, int strict)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_exr_error;
    init.user_data = s;
    init.read_fn = src_read;
    init.size_fn = src_size;
    init.max_image_width = max_w;
    init.max_image_height = max_h;
    init.max_tile_width = max_tile;
    init.max_tile_height = max_tile;
    init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION | (strict ? EXR_CONTEXT_FLAG_STRICT_HEADER : 0);
    return init;
}

bn_result bn_exr_read_code(exr_result_t rv, const src *s)
{
    if (rv == EXR_ERR_OUT_OF_MEMORY)
        return BN_ERR_OUT_OF_MEMORY;
    if (s->io_errno)
        return BN_ERR_IO;
    if (rv == EXR_ERR_FEATURE_NOT_IMPLEMENTED)
        return BN_ERR_UNSUPPORTED;
    return BN_ERR_PARSE;
}

bn_result bn_exr_read_fail(bn_error *err, const src *s, exr_result_t rv, const char *name, const char *what)
{
    if (s->io_errno)
        return bn_error_set(err, BN_ERR_IO, "%s: %s: read error: %s", name, what, strerror(s->io_errno));
    return bn_error_set(err, bn_exr_read_code(rv, s), "%s: %s: %s", name, what, bn_exr_exr_msg(rv));
}

/* Open `path` as a pread source: a regular file (never blocking on a FIFO
 * or a device, bn_fs.h), inside `folder` unless it is NULL or allow_outside. */
bn_result bn_exr_src_open_file(src *s, const char *path, const char *folder, int allow_outside, bn_error *err)
{
    memset(s, 0, sizeof *s);
    s->fd = -1;
    bn_input_file f;
    bn_result r = bn_input_open(path, folder, allow_outside, (uint64_t)SIZE_MAX, &f, err);
    if (r != BN_OK)
        return r;
    s->fd = f.fd;
    s->size = (size_t)f.size;
    return BN_OK;
}

void bn_exr_src_close(src *s)
{
    if (s->fd >= 0)
        close(s->fd);
    s->fd = -1;
}

bn_result bn_exr_read_start(src *s, const char *name, const exr_context_initializer_t *init, exr_context_t *ctx,
                            bn_error *err)
{
    *ctx = NULL;
    exr_result_t rv = EXR(exr_start_read(ctx, name, init));
    if (rv != EXR_ERR_SUCCESS) {
        bn_result code = bn_exr_read_fail(err, s, rv, name, "not a readable OpenEXR file");
        bn_exr_finish(ctx);
        return code;
    }
    return BN_OK;
}

bn_result bn_exr_read_file(const char *path, const char *folder, int allow_outside, bn_exr_reader read, void *out,
                           void *info, bn_error *err, uint64_t max_bytes)
{
    src s;
    bn_result r = bn_exr_src_open_file(&s, path, folder, allow_outside, err);
    if (r != BN_OK)
        return r;
    s.max_bytes = max_bytes;
    r = read(&s, path, out, info, err);
    bn_exr_src_close(&s);
    return r;
}

void bn_exr_finish(exr_context_t *ctx)
{
    if (*ctx)
        exr_finish(ctx);
    *ctx = NULL;
}

/* ------------------------------------------------------------------------ */
/* Output: pwrite into a bn_atomic temp file. */

static int64_t sink_write(exr_const_context_t ctxt, void *userdata, const void *buffer, uint64_t sz, uint64_t offset,
                          exr_stream_error_func_ptr_t error_cb)
{
    (void)ctxt;
    (void)error_cb;
    sink *k = userdata;
    uint64_t done = 0;
    /* one fault step per file (bn_atomic.h): OpenEXR writes its header an
     * attribute at a time, and every later call leaves the same state (a
     * partial temp file) */
    int fault = k->writes++ == 0 ? bn_fault_step("write") : 0;
    if (fault) {
        k->io_errno = fault;
        return -1;
    }
    while (done < sz) {
        ssize_t w = pwrite(k->fd, (const unsigned char *)buffer + done, (size_t)(sz - done), (off_t)(offset + done));
        if (w < 0) {
            if (errno == EINTR)
                continue;
            k->io_errno = errno;
            return -1;
        }
        if (w == 0) {
            k->io_errno = EIO;
            return -1;
        }
        done += (uint64_t)w;
    }
    return (int64_t)done;
}

static bn_result bn_exr_write_fail(bn_error *err, const sink *k, exr_result_t rv, const char *path, const char *what)
{
    if (k->io_errno)
        return bn_error_set(err, BN_ERR_IO, "%s: %s: write failed: %s", path, what, strerror(k->io_errno));
    if (rv == EXR_ERR_OUT_OF_MEMORY)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: %s: out of memory", path, what);
    return bn_error_set(err, BN_ERR_INTERNAL, "%s: %s: %s", path, what, bn_exr_exr_msg(rv));
}

exr_pixel_type_t bn_exr_exr_type(bn_exr_pixel p) { return p == BN_EXR_PIXEL_FLOAT ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF; }

/* OpenEXR 3.1.5's ZIP (and RLE) compressors keep their output when it is
 * exactly as large as the raw chunk; a reader then takes the chunk for
 * uncompressed data (packed size == unpacked size) and decodes garbage. The
 * hook stores such chunks raw, as the library itself does when the output
 * is larger. It uses only the pipeline's public, overridable members. */
typedef struct compress_hook {
    exr_result_t (*inner)(exr_encode_pipeline_t *enc);
} compress_hook;

static exr_result_t compress_no_ties(exr_encode_pipeline_t *enc)
{
    const compress_hook *h = enc->encoding_user_data;
    exr_result_t rv = h->inner(enc);
    if (rv == EXR_ERR_SUCCESS && enc->compressed_buffer && enc->packed_buffer &&
        enc->compressed_buffer != enc->packed_buffer && enc->compressed_bytes >= enc->packed_bytes) {
        memcpy(enc->compressed_buffer, enc->packed_buffer, (size_t)enc->packed_bytes);
        enc->compressed_bytes = (size_t)enc->packed_bytes;
    }
    return rv;
}

/* Encode every scanline chunk of `part` (an image `width` x `height`) from
 * the planes. */
exr_result_t bn_exr_encode_part(exr_context_t ctx, int part, int width, int height, const plane *pl, int npl)
{
    int32_t lines = 0;
    exr_result_t rv = EXR(exr_get_scanlines_per_chunk(ctx, part, &lines));
    if (rv != EXR_ERR_SUCCESS)
        return rv;
    if (lines < 1)
        return EXR_ERR_INVALID_ARGUMENT;
    for (int y = 0; y < height; y += lines) {
        exr_chunk_info_t ci;
        rv = EXR(exr_write_scanline_chunk_info(ctx, part, y, &ci));
        if (rv != EXR_ERR_SUCCESS)
            return rv;
        exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
        rv = EXR(exr_encoding_initialize(ctx, part, &ci, &enc));
        if (rv == EXR_ERR_SUCCESS) {
            for (int c = 0; c < enc.channel_count; c++) {
                exr_coding_channel_info_t *ch = &enc.channels[c];
                const plane *p = NULL;
                for (int k = 0; k < npl; k++)
                    if (strcmp(ch->channel_name, pl[k].channel) == 0)
                        p = &pl[k];
                if (!p) {
                    rv = EXR_ERR_INVALID_ARGUMENT;
                    break;
                }
                size_t first = ((size_t)y * (size_t)width) * (size_t)p->ncomp + (size_t)p->comp;
                ch->encode_from_ptr = (const uint8_t *)(p->base + first);
                ch->user_pixel_stride = (int32_t)(sizeof(float) * (size_t)p->ncomp);
                ch->user_line_stride = (int32_t)(sizeof(float) * (size_t)p->ncomp * (size_t)width);
                ch->user_bytes_per_element = (int16_t)sizeof(float);
                ch->user_data_type = EXR_PIXEL_FLOAT;
            }
        }
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_encoding_choose_default_routines(ctx, part, &enc));
        compress_hook hook = {enc.compress_fn};
        if (rv == EXR_ERR_SUCCESS && enc.compress_fn) {
            enc.encoding_user_data = &hook;
            enc.compress_fn = compress_no_ties;
        }
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_encoding_run(ctx, part, &enc));
        exr_encoding_destroy(ctx, &enc);
        if (rv != EXR_ERR_SUCCESS)
            return rv;
    }
    return EXR_ERR_SUCCESS;
}

static exr_context_initializer_t bn_exr_write_init(sink *k)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_exr_error;
    init.user_data = k;
    init.write_fn = sink_write;
    return init;
}

bn_result bn_exr_write_begin(bn_exr_writer *w, const char *path, exr_result_t *rv, bn_error *err)
{
    bn_result r = bn_atomic_open(&w->af, path, err);
    if (r != BN_OK)
        return r;
    w->k.fd = fileno(w->af.f);
    w->k.io_errno = 0;
    w->k.writes = 0;
    exr_context_initializer_t init = bn_exr_write_init(&w->k);
    w->ctx = NULL;
    w->what = "cannot start writing";
    *rv = EXR(exr_start_write(&w->ctx, path, EXR_WRITE_FILE_DIRECTLY, &init));
    return BN_OK;
}

exr_result_t bn_exr_write_header(bn_exr_writer *w, exr_result_t rv)
{
    if (rv != EXR_ERR_SUCCESS)
        return rv;
    w->what = "cannot write the header";
    return EXR(exr_write_header(w->ctx));
}

bn_result bn_exr_write_end(bn_exr_writer *w, exr_result_t rv, const char *path, bn_error *err)
{
    if (rv == EXR_ERR_SUCCESS) {
        w->what = "cannot finish the file";
        rv = EXR(exr_finish(&w->ctx));
        w->ctx = NULL;
    }
    if (rv != EXR_ERR_SUCCESS) {
        bn_result code = bn_exr_write_fail(err, &w->k, rv, path, w->what);
        bn_exr_finish(&w->ctx);
        bn_atomic_abort(&w->af);
        return code;
    }
    return bn_atomic_commit(&w->af, err);
}

/* ------------------------------------------------------------------------ */
/* Decoding. */

/* Decode one chunk whose pixels go to (x0, y0) of an image `width` wide;
 * the chunk must be cw x ch pixels. */
static exr_result_t decode_chunk(exr_const_context_t ctx, int part, const exr_chunk_info_t *ci, const plane *pl,
                                 int npl, int width, int x0, int y0, int cw, int chh)
{
    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    exr_result_t rv = EXR(exr_decoding_initialize(ctx, part, ci, &dec));
    if (rv == EXR_ERR_SUCCESS) {
        for (int c = 0; c < dec.channel_count; c++) {
            exr_coding_channel_info_t *ch = &dec.channels[c];
            ch->decode_to_ptr = NULL;
            const plane *p = NULL;
            for (int k = 0; k < npl; k++)
                if (ch->channel_name && strcmp(ch->channel_name, pl[k].channel) == 0)
                    p = &pl[k];
            if (!p)
                continue;
            /* The decoder writes height rows of width elements: they must be
             * the chunk we expect, or our buffer would overflow. */
            if (ch->width != cw || ch->height != chh || ch->x_samples != 1 || ch->y_samples != 1) {
                snprintf(bn_exr_tl_msg, sizeof bn_exr_tl_msg, "chunk of channel %s has an unexpected size", p->channel);
                rv = EXR_ERR_CORRUPT_CHUNK;
                break;
            }
            size_t first = ((size_t)y0 * (size_t)width + (size_t)x0) * (size_t)p->ncomp + (size_t)p->comp;
            ch->decode_to_ptr = (uint8_t *)(p->base + first);
            ch->user_pixel_stride = (int32_t)(sizeof(float) * (size_t)p->ncomp);
            ch->user_line_stride = (int32_t)(sizeof(float) * (size_t)p->ncomp * (size_t)width);
            ch->user_bytes_per_element = (int16_t)sizeof(float);
            ch->user_data_type = EXR_PIXEL_FLOAT;
        }
    }
    if (rv == EXR_ERR_SUCCESS)
        rv = EXR(exr_decoding_choose_default_routines(ctx, part, &dec));
    if (rv == EXR_ERR_SUCCESS)
        rv = EXR(exr_decoding_run(ctx, part, &dec));
    exr_decoding_destroy(ctx, &dec);
    return rv;
}

/* Decode every scanline chunk of a part whose data window is `width` x
 * `height` from (min_x, min_y). */
bn_result bn_exr_decode_scanlines(exr_const_context_t ctx, int part, const plane *pl, int npl, int min_y, int width,
                                  int height, const src *s, const char *name, const char *where, bn_error *err)
{
    int32_t lines = 0;
    exr_result_t rv = EXR(exr_get_scanlines_per_chunk(ctx, part, &lines));
    if (rv != EXR_ERR_SUCCESS)
        return bn_exr_read_fail(err, s, rv, name, where);
    if (lines < 1)
        return bn_error_set(err, BN_ERR_PARSE, "%s: %s: bad scanlines per chunk", name, where);
    for (int64_t row = 0; row < height; row += lines) {
        int64_t y = (int64_t)min_y + row;
        int h = (int)(height - row < lines ? height - row : lines);
        exr_chunk_info_t ci;
        rv = EXR(exr_read_scanline_chunk_info(ctx, part, (int)y, &ci));
        if (rv != EXR_ERR_SUCCESS) {
            char what[96];
            snprintf(what, sizeof what, "%s: scanline chunk at row %lld", where, (long long)row);
            return bn_exr_read_fail(err, s, rv, name, what);
        }
        if (ci.start_y != y || ci.height != h || ci.width != width)
            return bn_error_set(err, BN_ERR_PARSE, "%s: %s: scanline chunk at row %lld has an unexpected size", name,
                                where, (long long)row);
        rv = decode_chunk(ctx, part, &ci, pl, npl, width, 0, (int)row, width, h);
        if (rv != EXR_ERR_SUCCESS) {
            char what[96];
            snprintf(what, sizeof what, "%s: scanline chunk at row %lld", where, (long long)row);
            return bn_exr_read_fail(err, s, rv, name, what);
        }
    }
    return BN_OK;
}

/* The part's chunk count, its offset table (8 bytes a chunk) fitting in the data. */
static bn_result chunk_count(exr_const_context_t ctx, int part, const src *s, const char *name, const char *where,
                             int32_t *chunks, bn_error *err)
{
    *chunks = 0;
    exr_result_t rv = EXR(exr_get_chunk_count(ctx, part, chunks));
    if (rv != EXR_ERR_SUCCESS)
        return bn_exr_read_fail(err, s, rv, name, where);
    if (*chunks < 1 || (size_t)*chunks > s->size / 8)
        return bn_error_set(err, BN_ERR_PARSE, "%s: %s: %d chunks cannot fit in %zu bytes", name, where, (int)*chunks,
                            s->size);
    return BN_OK;
}

bn_result bn_exr_check_chunk_table(exr_const_context_t ctx, int part, const src *s, const char *name, const char *where,
                                   bn_error *err)
{
    int32_t chunks;
    return chunk_count(ctx, part, s, name, where, &chunks, err);
}

bn_result bn_exr_check_chunks_fit(exr_const_context_t ctx, int part, const src *s, const char *name, const char *where,
                                  bn_error *err)
{
    int32_t chunks;
    bn_result br = chunk_count(ctx, part, s, name, where, &chunks, err);
    if (br != BN_OK)
        return br;
    exr_result_t rv;
    /* Every scanline chunk's stored bytes inside the file, before a decoder
     * allocates them: OpenEXR's C++ API (the DWA and B44-FLOAT path) allocates
     * a chunk's declared size before reading it, so a 772-byte file declaring
     * 2 GB chunks drove it to 2 GB (found by fuzz_exr). */
    exr_storage_t st;
    if (EXR(exr_get_storage(ctx, part, &st)) != EXR_ERR_SUCCESS || st != EXR_STORAGE_SCANLINE)
        return BN_OK;
    int32_t lines = 0;
    exr_attr_box2i_t dw;
    if (EXR(exr_get_scanlines_per_chunk(ctx, part, &lines)) != EXR_ERR_SUCCESS || lines < 1 ||
        EXR(exr_get_data_window(ctx, part, &dw)) != EXR_ERR_SUCCESS)
        return bn_error_set(err, BN_ERR_PARSE, "%s: %s: no scanline layout", name, where);
    for (int32_t k = 0; k < chunks; k++) {
        const int64_t y = (int64_t)dw.min.y + (int64_t)k * lines;
        if (y > dw.max.y)
            break;
        exr_chunk_info_t ci;
        rv = EXR(exr_read_scanline_chunk_info(ctx, part, (int)y, &ci));
        if (rv != EXR_ERR_SUCCESS)
            return bn_exr_read_fail(err, s, rv, name, where);
        if (ci.data_offset > s->size || ci.packed_size > s->size - ci.data_offset)
            return bn_error_set(err, BN_ERR_PARSE,
                                "%s: %s: chunk %d declares %llu bytes at offset %llu, past the end of the %zu-byte file",
                                name, where, (int)k, (unsigned long long)ci.packed_size,
                                (unsigned long long)ci.data_offset, s->size);
    }
    return BN_OK;
}

/* Decoded bytes may not exceed what the stored bytes can expand to. */
bn_result bn_exr_check_ratio_of(size_t decoded, size_t ratio, const src *s, const char *name, const char *where,
                                bn_error *err)
{
    size_t cap;
    if (!bn_size_mul_add(s->size, ratio, RATIO_SLACK, &cap))
        cap = SIZE_MAX;
    if (decoded > cap)
        return bn_error_set(err, BN_ERR_PARSE,
                            "%s: %s%sthe image sizes claim %zu bytes of pixel data, more than %zu bytes of file can "
                            "hold",
                            name, where, where[0] ? ": " : "", decoded, s->size);
    return BN_OK;
}

bn_result bn_exr_check_ratio(size_t decoded, const src *s, const char *name, bn_error *err)
{
    return bn_exr_check_ratio_of(decoded, MAX_RATIO, s, name, "", err);
}

/* Sum of the bytes per pixel of every channel of a part (overflow-checked). */
int bn_exr_channel_bytes(const exr_attr_chlist_t *cl, size_t *out)
{
    size_t sum = 0;
    for (int c = 0; c < cl->num_channels; c++)
        if (!bn_size_add(sum, cl->entries[c].pixel_type == EXR_PIXEL_HALF ? 2 : 4, &sum))
            return 0;
    *out = sum;
    return 1;
}

const char *bn_exr_pixel_name(exr_pixel_type_t t)
{
    switch (t) {
    case EXR_PIXEL_UINT: return "UINT";
    case EXR_PIXEL_HALF: return "HALF";
    case EXR_PIXEL_FLOAT: return "FLOAT";
    default: return "unknown";
    }
}

int bn_exr_attr_string_is(const char *str, int32_t len, const char *want)
{
    size_t n = strlen(want);
    return str && len >= 0 && (size_t)len == n && memcmp(str, want, n) == 0;
}

void bn_image_rgbf_free(bn_image_rgbf *img)
{
    if (!img)
        return;
    free(img->rgb);
    memset(img, 0, sizeof *img);
}

/* Check `n` values of `ncomp` components for finiteness (and the HALF range
 * when half != 0). The values are texels of a face strip of face size s
 * (s > 0) or rows of an image `width` wide (s == 0). */
bn_result bn_exr_check_values(const float *v, size_t n, int ncomp, const char *const *names, int half, int s, int width,
                              const char *path, const char *where, bn_result code, bn_error *err)
{
    for (size_t t = 0; t < n; t++) {
        for (int c = 0; c < ncomp; c++) {
            float x = v[t * (size_t)ncomp + (size_t)c];
            int bad_finite = !isfinite(x);
            if (!bad_finite && !(half && fabsf(x) > HALF_MAX))
                continue;
            char pos[96];
            if (s > 0) {
                size_t per_face = (size_t)s * (size_t)s;
                snprintf(pos, sizeof pos, "face %zu, row %zu, column %zu", t / per_face, (t % per_face) / (size_t)s,
                         t % (size_t)s);
            } else {
                snprintf(pos, sizeof pos, "row %zu, column %zu", t / (size_t)width, t % (size_t)width);
            }
            if (bad_finite)
                return bn_error_set(err, code, "%s: %s%s%s, channel %s: value %g is not finite", path, where,
                                    where[0] ? ", " : "", pos, names[c], (double)x);
            return bn_error_set(err, code,
                                "%s: %s%s%s, channel %s: value %g exceeds the HALF range (%g); write FLOAT instead",
                                path, where, where[0] ? ", " : "", pos, names[c], (double)x, (double)HALF_MAX);
        }
    }
    return BN_OK;
}

const char *const bn_exr_rgb_names[3] = {"R", "G", "B"};

/* ------------------------------------------------------------------------ */
/* RGB images. */

static bn_result decode_tiles(exr_const_context_t ctx, const plane *pl, int width, int height, const src *s,
                              const char *name, const char *where, bn_error *err)
{
    int32_t tw = 0, th = 0, lw = 0, lh = 0;
    exr_result_t rv = EXR(exr_get_tile_sizes(ctx, 0, 0, 0, &tw, &th));
    if (rv == EXR_ERR_SUCCESS)
        rv = EXR(exr_get_level_sizes(ctx, 0, 0, 0, &lw, &lh));
    if (rv != EXR_ERR_SUCCESS)
        return bn_exr_read_fail(err, s, rv, name, where);
    if (tw < 1 || th < 1 || lw != width || lh != height)
        return bn_error_set(err, BN_ERR_PARSE,
                            "%s: %s: tile level 0 (%d x %d, tiles %d x %d) does not match the data window", name, where,
                            (int)lw, (int)lh, (int)tw, (int)th);
    int ntx = (int)(((int64_t)width + tw - 1) / tw), nty = (int)(((int64_t)height + th - 1) / th);
    for (int ty = 0; ty < nty; ty++) {
        for (int tx = 0; tx < ntx; tx++) {
            int64_t x0 = (int64_t)tx * tw, y0 = (int64_t)ty * th;
            int cw = (int)(width - x0 < tw ? width - x0 : tw), chh = (int)(height - y0 < th ? height - y0 : th);
            exr_chunk_info_t ci;
            char what[96];
            snprintf(what, sizeof what, "%s: tile (%d, %d)", where, tx, ty);
            rv = EXR(exr_read_tile_chunk_info(ctx, 0, tx, ty, 0, 0, &ci));
            if (rv != EXR_ERR_SUCCESS)
                return bn_exr_read_fail(err, s, rv, name, what);
            if (ci.width != cw || ci.height != chh || ci.level_x != 0 || ci.level_y != 0)
                return bn_error_set(err, BN_ERR_PARSE, "%s: %s has an unexpected size", name, what);
            rv = decode_chunk(ctx, 0, &ci, pl, 3, width, (int)x0, (int)y0, cw, chh);
            if (rv != EXR_ERR_SUCCESS)
                return bn_exr_read_fail(err, s, rv, name, what);
        }
    }
    return BN_OK;
}

const char *bn_exr_compression_name(int comp)
{
    static const char *const names[] = {"NONE", "RLE", "ZIPS", "ZIP", "PIZ", "PXR24", "B44", "B44A", "DWAA", "DWAB"};
    return comp >= 0 && comp < (int)(sizeof names / sizeof names[0]) ? names[comp] : "unknown";
}

/* What the OpenEXR 3.1.5 C core decodes right (docs/ecosystem.md,
 * "OpenEXR"): every codec but DWAA and DWAB (the C core of 3.1.5 has no DWA
 * decoder; those files are read, completely, through the C++ API), and B44/B44A
 * only when every channel is HALF (it scrambles FLOAT and UINT channels,
 * which B44 stores raw). The rest goes to OpenEXR's C++ API. */
static int c_core_decodes(exr_compression_t comp, int all_half)
{
    if (comp == EXR_COMPRESSION_DWAA || comp == EXR_COMPRESSION_DWAB)
        return 0;
    if (comp == EXR_COMPRESSION_B44 || comp == EXR_COMPRESSION_B44A)
        return all_half;
    return 1;
}

/* The largest decoded/stored byte ratio a codec can reach (the budget of
 * bn_exr_check_ratio_of; docs/ecosystem.md §6 gives the reasoning).
 * The lossless codecs and PXR24: MAX_RATIO. B44/B44A store a 4x4 block of
 * HALF (32 bytes) in 14 or, when flat, 3 bytes and FLOAT/UINT data raw:
 * below 11:1, inside MAX_RATIO. DWAA/DWAB: DWA_MAX_RATIO. */
static size_t codec_max_ratio(exr_compression_t comp)
{
    return comp == EXR_COMPRESSION_DWAA || comp == EXR_COMPRESSION_DWAB ? DWA_MAX_RATIO : MAX_RATIO;
}

/* Decode part 0 of s into out->rgb (sized out->width x out->height, the data
 * window from (min_x, min_y)) with OpenEXR's C++ API. */
static bn_result decode_imf(const src *s, const char *name, const char *where, int min_x, int min_y,
                            bn_image_rgbf *out, bn_error *err)
{
    int io = 0;
    char msg[256] = "";
    if (bn_exr_imf_read_rgb(s->data, s->fd, s->size, name, min_x, min_y, out->width, out->height, out->rgb, &io,
                            msg, sizeof msg) == 0)
        return BN_OK;
    if (io)
        return bn_error_set(err, BN_ERR_IO, "%s: %s: read error: %s", name, where, strerror(io));
    return bn_error_set(err, BN_ERR_PARSE, "%s: %s: %s", name, where, msg);
}

static bn_result read_rgb(src *s, const char *name, void *out_, void *info, bn_error *err)
{
    bn_image_rgbf *out = out_;
    (void)info;
    exr_context_initializer_t init = bn_exr_read_init(s, RGB_MAX_DIM, RGB_MAX_DIM, RGB_MAX_TILE, 0);
    exr_context_t ctx;
    bn_result r = bn_exr_read_start(s, name, &init, &ctx, err);
    if (r != BN_OK)
        return r;
    exr_result_t rv;
    exr_storage_t st = EXR_STORAGE_LAST_TYPE;
    exr_attr_box2i_t dw;
    exr_compression_t comp = EXR_COMPRESSION_LAST_TYPE;
    const exr_attr_chlist_t *cl = NULL;
    rv = EXR(exr_get_storage(ctx, 0, &st));
    if (rv == EXR_ERR_SUCCESS)
        rv = EXR(exr_get_data_window(ctx, 0, &dw));
    if (rv == EXR_ERR_SUCCESS)
        rv = EXR(exr_get_compression(ctx, 0, &comp));
    if (rv == EXR_ERR_SUCCESS)
        rv = EXR(exr_get_channels(ctx, 0, &cl));
    if (rv != EXR_ERR_SUCCESS || !cl)
        r = bn_exr_read_fail(err, s, rv, name, "header");
    else if (st != EXR_STORAGE_SCANLINE && st != EXR_STORAGE_TILED)
        r = bn_error_set(err, BN_ERR_UNSUPPORTED, "%s: deep images are not supported", name);
    /* Every message from here on names the codec: "sky.exr: DWAB compression: ...". */
    char where[48];
    snprintf(where, sizeof where, "%s compression", bn_exr_compression_name((int)comp));
    int64_t w = 0, h = 0;
    if (r == BN_OK) {
        w = (int64_t)dw.max.x - dw.min.x + 1;
        h = (int64_t)dw.max.y - dw.min.y + 1;
        if (w < 1 || h < 1 || w > RGB_MAX_DIM || h > RGB_MAX_DIM || (size_t)w * (size_t)h > RGB_MAX_PIXELS)
            r = bn_error_set(err, BN_ERR_INVALID,
                             "%s: image size %lld x %lld is outside the limits (%d per side, %zu pixels)", name,
                             (long long)w, (long long)h, (int)RGB_MAX_DIM, RGB_MAX_PIXELS);
    }
    int found[3] = {0, 0, 0}, all_half = 1;
    size_t pixel_bytes = 0;
    for (int c = 0; r == BN_OK && c < cl->num_channels; c++) {
        const exr_attr_chlist_entry_t *e = &cl->entries[c];
        const char *cn = e->name.str ? e->name.str : "";
        all_half &= e->pixel_type == EXR_PIXEL_HALF;
        for (int k = 0; k < 3; k++) {
            if (strcmp(cn, bn_exr_rgb_names[k]) != 0)
                continue;
            if (e->x_sampling != 1 || e->y_sampling != 1)
                r = bn_error_set(err, BN_ERR_UNSUPPORTED, "%s: channel %s is subsampled", name, cn);
            else if (e->pixel_type != EXR_PIXEL_HALF && e->pixel_type != EXR_PIXEL_FLOAT &&
                     e->pixel_type != EXR_PIXEL_UINT)
                r = bn_error_set(err, BN_ERR_PARSE, "%s: channel %s has an unknown pixel type", name, cn);
            found[k] = 1;
        }
    }
    for (int k = 0; r == BN_OK && k < 3; k++)
        if (!found[k])
            r = bn_error_set(err, BN_ERR_INVALID, "%s: no channel %s (an RGB image needs R, G and B)", name,
                             bn_exr_rgb_names[k]);
    if (r == BN_OK && !bn_exr_channel_bytes(cl, &pixel_bytes))
        r = bn_error_set(err, BN_ERR_OVERFLOW, "%s: too many channels", name);
    if (r == BN_OK)
        r = bn_exr_check_chunk_table(ctx, 0, s, name, where, err);
    if (r == BN_OK && comp >= EXR_COMPRESSION_LAST_TYPE)
        r = bn_error_set(err, BN_ERR_UNSUPPORTED, "%s: compression %d is not an OpenEXR 3.1 codec", name, (int)comp);
    if (r == BN_OK) {
        /* The declared pixel bytes against what the stored bytes can expand
         * to under this codec, before any pixel memory is allocated. */
        size_t bytes;
        if (!bn_size_mul((size_t)w * (size_t)h, pixel_bytes, &bytes))
            r = bn_error_set(err, BN_ERR_OVERFLOW, "%s: image size overflows", name);
        else
            r = bn_exr_check_ratio_of(bytes, codec_max_ratio(comp), s, name, where, err);
    }
    if (r == BN_OK)
        r = bn_exr_check_chunks_fit(ctx, 0, s, name, where, err);
    if (r == BN_OK) {
        /* the RGB floats it decodes into, against the budget */
        const uint64_t need = bn_budget_image_bytes((uint64_t)w, (uint64_t)h, 3, sizeof(float)),
                       limit = bn_budget_limit(s->max_bytes);
        if (need > limit) {
            char what[96], msg[768];
            snprintf(what, sizeof what, "a %lld x %lld RGB image decoded as floats", (long long)w, (long long)h);
            bn_budget_message(msg, sizeof msg, name, what, need, need, limit);
            r = bn_error_set(err, BN_ERR_INVALID, "%s", msg);
        }
    }
    if (r == BN_OK) {
        out->rgb = bn_calloc_array((size_t)w * (size_t)h, 3 * sizeof(float));
        if (!out->rgb)
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory for %lld x %lld pixels", name,
                             (long long)w, (long long)h);
    }
    if (r == BN_OK) {
        out->width = (int)w;
        out->height = (int)h;
        plane pl[3] = {{"R", out->rgb, 3, 0}, {"G", out->rgb, 3, 1}, {"B", out->rgb, 3, 2}};
        int c_core = c_core_decodes(comp, all_half);
        if (!c_core)
            r = decode_imf(s, name, where, dw.min.x, dw.min.y, out, err);
        else if (st == EXR_STORAGE_TILED)
            r = decode_tiles(ctx, pl, (int)w, (int)h, s, name, where, err);
        else
            r = bn_exr_decode_scanlines(ctx, 0, pl, 3, dw.min.y, (int)w, (int)h, s, name, where, err);
        if (r == BN_ERR_UNSUPPORTED && c_core) {
            /* The C core refused a feature (not a corrupt chunk): the C++
             * API reads the same file from scratch. */
            memset(out->rgb, 0, (size_t)w * (size_t)h * 3 * sizeof(float));
            r = decode_imf(s, name, where, dw.min.x, dw.min.y, out, err);
        }
    }
    if (r == BN_OK)
        r = bn_exr_check_values(out->rgb, (size_t)w * (size_t)h, 3, bn_exr_rgb_names, 0, 0, (int)w, name, where,
                                BN_ERR_INVALID, err);
    bn_exr_finish(&ctx);
    if (r != BN_OK)
        bn_image_rgbf_free(out);
    return r;
}

bn_result bn_exr_read_rgb(const char *path, bn_image_rgbf *out, bn_error *err)
{
    return bn_exr_read_rgb_limit(path, 0, out, err);
}

bn_result bn_exr_read_rgb_limit(const char *path, uint64_t max_bytes, bn_image_rgbf *out, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_read_rgb: no output image");
    memset(out, 0, sizeof *out);
    if (!path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_read_rgb: no path");
    return bn_exr_read_file(path, NULL, 0, read_rgb, out, NULL, err, max_bytes);
}

bn_result bn_exr_read_rgb_mem(const void *data, size_t size, const char *name, bn_image_rgbf *out, bn_error *err)
{
    if (!name)
        name = "<memory>";
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: no output image", name);
    memset(out, 0, sizeof *out);
    if (!data && size)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: no data", name);
    static const unsigned char empty[1] = {0};
    src s = {data ? data : empty, -1, size, 0, 0};
    return read_rgb(&s, name, out, NULL, err);
}

bn_result bn_exr_write_rgb(const char *path, const bn_image_rgbf *img, bn_exr_pixel type, bn_error *err)
{
    if (!path || !*path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_write_rgb: no path");
    if (!img || !img->rgb || img->width < 1 || img->height < 1 || img->width > RGB_MAX_DIM ||
        img->height > RGB_MAX_DIM)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: image must be 1..%d pixels per side with data", path,
                            (int)RGB_MAX_DIM);
    if (type == BN_EXR_PIXEL_DEFAULT)
        type = BN_EXR_PIXEL_FLOAT;
    if (type != BN_EXR_PIXEL_HALF && type != BN_EXR_PIXEL_FLOAT)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: unknown pixel type", path);
    bn_result r = bn_exr_check_values(img->rgb, (size_t)img->width * (size_t)img->height, 3, bn_exr_rgb_names,
                                      type == BN_EXR_PIXEL_HALF, 0, img->width, path, "", BN_ERR_INVALID, err);
    if (r != BN_OK)
        return r;
    bn_exr_writer w;
    exr_result_t rv;
    if ((r = bn_exr_write_begin(&w, path, &rv, err)) != BN_OK)
        return r;
    int part = 0;
    if (rv == EXR_ERR_SUCCESS) {
        w.what = "cannot set up the header";
        rv = EXR(exr_add_part(w.ctx, "rgb", EXR_STORAGE_SCANLINE, &part));
    }
    if (rv == EXR_ERR_SUCCESS)
        rv = EXR(exr_initialize_required_attr_simple(w.ctx, part, img->width, img->height, EXR_COMPRESSION_ZIP));
    for (int c = 0; rv == EXR_ERR_SUCCESS && c < 3; c++)
        rv = EXR(exr_add_channel(w.ctx, part, bn_exr_rgb_names[c], bn_exr_exr_type(type), EXR_PERCEPTUALLY_LOGARITHMIC,
                                 1, 1));
    rv = bn_exr_write_header(&w, rv);
    if (rv == EXR_ERR_SUCCESS) {
        plane pl[3] = {{"R", img->rgb, 3, 0}, {"G", img->rgb, 3, 1}, {"B", img->rgb, 3, 2}};
        w.what = "cannot write the pixels";
        rv = bn_exr_encode_part(w.ctx, part, img->width, img->height, pl, 3);
    }
    return bn_exr_write_end(&w, rv, path, err);
}