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

/* ------------------------------------------------------------------------ */
/* OpenEXR error messages: the callback runs on the calling thread (the core
 * library has no threads of its own); it keeps the last message. */

static _Thread_local char tl_msg[256];

static void on_exr_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt;
    (void)code;
    snprintf(tl_msg, sizeof tl_msg, "%s", msg ? msg : "");
}

/* Clear the recorded message, then make the call. */
#define EXR(call) (tl_msg[0] = '\0', (call))

static const char *exr_msg(exr_result_t rv)
{
    return tl_msg[0] ? tl_msg : exr_get_default_error_message(rv);
}

/* ------------------------------------------------------------------------ */
/* Input: memory or a file read with pread. */

typedef struct src {
    const unsigned char *data; /* memory source, or NULL */
    int fd;                    /* file source, or -1 */
    size_t size;
    int io_errno; /* set when a file read failed */
} src;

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

static exr_context_initializer_t read_init(src *s, int max_w, int max_h, int max_tile, int strict)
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

static bn_result read_code(exr_result_t rv, const src *s)
{
    if (rv == EXR_ERR_OUT_OF_MEMORY)
        return BN_ERR_OUT_OF_MEMORY;
    if (s->io_errno)
        return BN_ERR_IO;
    if (rv == EXR_ERR_FEATURE_NOT_IMPLEMENTED)
        return BN_ERR_UNSUPPORTED;
    return BN_ERR_PARSE;
}

static bn_result read_fail(bn_error *err, const src *s, exr_result_t rv, const char *name, const char *what)
{
    if (s->io_errno)
        return bn_error_set(err, BN_ERR_IO, "%s: %s: read error: %s", name, what, strerror(s->io_errno));
    return bn_error_set(err, read_code(rv, s), "%s: %s: %s", name, what, exr_msg(rv));
}

/* Open `path` as a pread source. */
static bn_result src_open_file(src *s, const char *path, bn_error *err)
{
    memset(s, 0, sizeof *s);
    s->fd = open(path, O_RDONLY);
    if (s->fd < 0)
        return bn_error_set(err, BN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat st;
    int e = fstat(s->fd, &st) != 0 ? errno : 0;
    if (e || !S_ISREG(st.st_mode)) {
        close(s->fd);
        s->fd = -1;
        if (e)
            return bn_error_set(err, BN_ERR_IO, "%s: cannot stat: %s", path, strerror(e));
        return bn_error_set(err, BN_ERR_IO, "%s: not a regular file", path);
    }
    s->size = (size_t)st.st_size;
    return BN_OK;
}

static void src_close(src *s)
{
    if (s->fd >= 0)
        close(s->fd);
    s->fd = -1;
}

static void finish(exr_context_t *ctx)
{
    if (*ctx)
        exr_finish(ctx);
    *ctx = NULL;
}

/* ------------------------------------------------------------------------ */
/* Output: pwrite into a bn_atomic temp file. */

typedef struct sink {
    int fd;
    int io_errno;
} sink;

static int64_t sink_write(exr_const_context_t ctxt, void *userdata, const void *buffer, uint64_t sz, uint64_t offset,
                          exr_stream_error_func_ptr_t error_cb)
{
    (void)ctxt;
    (void)error_cb;
    sink *k = userdata;
    uint64_t done = 0;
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

static bn_result write_fail(bn_error *err, const sink *k, exr_result_t rv, const char *path, const char *what)
{
    if (k->io_errno)
        return bn_error_set(err, BN_ERR_IO, "%s: %s: write failed: %s", path, what, strerror(k->io_errno));
    if (rv == EXR_ERR_OUT_OF_MEMORY)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: %s: out of memory", path, what);
    return bn_error_set(err, BN_ERR_INTERNAL, "%s: %s: %s", path, what, exr_msg(rv));
}

static exr_pixel_type_t exr_type(bn_exr_pixel p) { return p == BN_EXR_PIXEL_FLOAT ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF; }

/* One plane of float data to encode or decode: component `comp` of elements
 * of `ncomp` floats, in an image `width` floats per row. */
typedef struct plane {
    const char *channel;
    float *base;
    int ncomp, comp;
} plane;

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
static exr_result_t encode_part(exr_context_t ctx, int part, int width, int height, const plane *pl, int npl)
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

static exr_context_initializer_t write_init(sink *k)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_exr_error;
    init.user_data = k;
    init.write_fn = sink_write;
    return init;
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
                snprintf(tl_msg, sizeof tl_msg, "chunk of channel %s has an unexpected size", p->channel);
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
static bn_result decode_scanlines(exr_const_context_t ctx, int part, const plane *pl, int npl, int min_y, int width,
                                  int height, const src *s, const char *name, const char *where, bn_error *err)
{
    int32_t lines = 0;
    exr_result_t rv = EXR(exr_get_scanlines_per_chunk(ctx, part, &lines));
    if (rv != EXR_ERR_SUCCESS)
        return read_fail(err, s, rv, name, where);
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
            return read_fail(err, s, rv, name, what);
        }
        if (ci.start_y != y || ci.height != h || ci.width != width)
            return bn_error_set(err, BN_ERR_PARSE, "%s: %s: scanline chunk at row %lld has an unexpected size", name,
                                where, (long long)row);
        rv = decode_chunk(ctx, part, &ci, pl, npl, width, 0, (int)row, width, h);
        if (rv != EXR_ERR_SUCCESS) {
            char what[96];
            snprintf(what, sizeof what, "%s: scanline chunk at row %lld", where, (long long)row);
            return read_fail(err, s, rv, name, what);
        }
    }
    return BN_OK;
}

/* The chunk offset table (8 bytes a chunk) must fit in the data. */
static bn_result check_chunk_table(exr_const_context_t ctx, int part, const src *s, const char *name,
                                   const char *where, bn_error *err)
{
    int32_t chunks = 0;
    exr_result_t rv = EXR(exr_get_chunk_count(ctx, part, &chunks));
    if (rv != EXR_ERR_SUCCESS)
        return read_fail(err, s, rv, name, where);
    if (chunks < 1 || (size_t)chunks > s->size / 8)
        return bn_error_set(err, BN_ERR_PARSE, "%s: %s: %d chunks cannot fit in %zu bytes", name, where, (int)chunks,
                            s->size);
    return BN_OK;
}

/* Decoded bytes may not exceed what the stored bytes can expand to. */
static bn_result check_ratio(size_t decoded, const src *s, const char *name, bn_error *err)
{
    size_t cap;
    if (!bn_size_mul_add(s->size, MAX_RATIO, RATIO_SLACK, &cap))
        cap = SIZE_MAX;
    if (decoded > cap)
        return bn_error_set(err, BN_ERR_PARSE,
                            "%s: the image sizes claim %zu bytes of pixel data, more than %zu bytes of file can hold",
                            name, decoded, s->size);
    return BN_OK;
}

/* Sum of the bytes per pixel of every channel of a part (overflow-checked). */
static int channel_bytes(const exr_attr_chlist_t *cl, size_t *out)
{
    size_t sum = 0;
    for (int c = 0; c < cl->num_channels; c++)
        if (!bn_size_add(sum, cl->entries[c].pixel_type == EXR_PIXEL_HALF ? 2 : 4, &sum))
            return 0;
    *out = sum;
    return 1;
}

static const char *pixel_name(exr_pixel_type_t t)
{
    switch (t) {
    case EXR_PIXEL_UINT: return "UINT";
    case EXR_PIXEL_HALF: return "HALF";
    case EXR_PIXEL_FLOAT: return "FLOAT";
    default: return "unknown";
    }
}

static int attr_string_is(const char *str, int32_t len, const char *want)
{
    size_t n = strlen(want);
    return str && len >= 0 && (size_t)len == n && memcmp(str, want, n) == 0;
}

/* ------------------------------------------------------------------------ */
/* Chains. */

static int level_size(int size0, int i)
{
    int s = size0 >> i;
    return s < 1 ? 1 : s;
}

bn_result bn_cube_chain_alloc(bn_cube_chain *c, int size, int levels, int with_distance, bn_error *err)
{
    if (!c)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_cube_chain_alloc: NULL chain");
    memset(c, 0, sizeof *c);
    if (size < 1 || size > BN_EXR_MAX_FACE)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "cube face size %d is outside 1..%d", size, (int)BN_EXR_MAX_FACE);
    if (levels < 1 || levels > BN_EXR_MAX_LEVELS)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "cube chain of %d levels is outside 1..%d", levels,
                            (int)BN_EXR_MAX_LEVELS);
    c->level = bn_calloc_array((size_t)levels, sizeof *c->level);
    if (!c->level)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for a cube chain");
    c->levels = levels;
    for (int i = 0; i < levels; i++) {
        bn_cube_level *l = &c->level[i];
        l->size = level_size(size, i);
        size_t texels;
        if (!bn_size_mul((size_t)l->size * (size_t)l->size, 6, &texels)) {
            bn_cube_chain_free(c);
            return bn_error_set(err, BN_ERR_OVERFLOW, "cube chain size overflows");
        }
        l->rgb = bn_calloc_array(texels, 3 * sizeof(float));
        if (with_distance)
            l->distance = bn_calloc_array(texels, sizeof(float));
        if (!l->rgb || (with_distance && !l->distance)) {
            bn_cube_chain_free(c);
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for a cube chain of face size %d", size);
        }
    }
    return BN_OK;
}

void bn_cube_chain_free(bn_cube_chain *c)
{
    if (!c)
        return;
    if (c->level) {
        for (int i = 0; i < c->levels; i++) {
            free(c->level[i].rgb);
            free(c->level[i].distance);
        }
        free(c->level);
    }
    memset(c, 0, sizeof *c);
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
static bn_result check_values(const float *v, size_t n, int ncomp, const char *const *names, int half, int s,
                              int width, const char *path, const char *where, bn_result code, bn_error *err)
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

static const char *const rgb_names[3] = {"R", "G", "B"};
static const char *const dist_names[1] = {"distance"};

static int valid_chain_name(const char *s) { return strcmp(s, "radiance") == 0 || strcmp(s, "specular") == 0; }

bn_result bn_exr_write_cube_chain(const char *path, const bn_cube_chain *c, const bn_exr_write_options *opt,
                                  bn_error *err)
{
    if (!path || !*path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_write_cube_chain: no path");
    if (!c || !c->level || c->levels < 1 || c->levels > BN_EXR_MAX_LEVELS)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: a cube chain needs 1..%d levels", path,
                            (int)BN_EXR_MAX_LEVELS);
    bn_exr_pixel rgb_type = opt && opt->rgb_type != BN_EXR_PIXEL_DEFAULT ? opt->rgb_type : BN_EXR_PIXEL_HALF;
    bn_exr_pixel dist_type =
        opt && opt->distance_type != BN_EXR_PIXEL_DEFAULT ? opt->distance_type : BN_EXR_PIXEL_FLOAT;
    const char *chain = opt && opt->chain ? opt->chain : "radiance";
    if ((rgb_type != BN_EXR_PIXEL_HALF && rgb_type != BN_EXR_PIXEL_FLOAT) ||
        (dist_type != BN_EXR_PIXEL_HALF && dist_type != BN_EXR_PIXEL_FLOAT))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: unknown pixel type", path);
    if (!valid_chain_name(chain))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: chain \"%.40s\" is neither \"radiance\" nor \"specular\"",
                            path, chain);
    int size0 = c->level[0].size;
    if (size0 < 1 || size0 > BN_EXR_MAX_FACE)
        return bn_error_set(err, BN_ERR_INVALID, "%s: level 0 face size %d is outside 1..%d", path, size0,
                            (int)BN_EXR_MAX_FACE);
    int with_distance = c->level[0].distance != NULL;
    for (int i = 0; i < c->levels; i++) {
        const bn_cube_level *l = &c->level[i];
        if (l->size != level_size(size0, i))
            return bn_error_set(err, BN_ERR_INVALID, "%s: level %d has face size %d, expected %d (= max(1, %d >> %d))",
                                path, i, l->size, level_size(size0, i), size0, i);
        if (!l->rgb)
            return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: level %d has no RGB data", path, i);
        if ((l->distance != NULL) != with_distance)
            return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: level %d %s a distance channel but level 0 %s", path, i,
                                l->distance ? "has" : "lacks", with_distance ? "has one" : "does not");
    }
    /* Every value before anything is created. */
    for (int i = 0; i < c->levels; i++) {
        const bn_cube_level *l = &c->level[i];
        size_t texels = (size_t)6 * (size_t)l->size * (size_t)l->size;
        char where[32];
        snprintf(where, sizeof where, "level %d", i);
        bn_result r = check_values(l->rgb, texels, 3, rgb_names, rgb_type == BN_EXR_PIXEL_HALF, l->size, 0, path,
                                   where, BN_ERR_INVALID, err);
        if (r == BN_OK && l->distance)
            r = check_values(l->distance, texels, 1, dist_names, dist_type == BN_EXR_PIXEL_HALF, l->size, 0, path,
                             where, BN_ERR_INVALID, err);
        if (r != BN_OK)
            return r;
    }

    bn_atomic_file af;
    bn_result r = bn_atomic_open(&af, path, err);
    if (r != BN_OK)
        return r;
    sink k = {fileno(af.f), 0};
    exr_context_initializer_t init = write_init(&k);
    exr_context_t ctx = NULL;
    const char *what = "cannot start writing";
    exr_result_t rv = EXR(exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init));
    int part[BN_EXR_MAX_LEVELS];
    for (int i = 0; rv == EXR_ERR_SUCCESS && i < c->levels; i++) {
        int s = c->level[i].size;
        char pname[16];
        snprintf(pname, sizeof pname, "level%d", i);
        what = "cannot set up the header";
        rv = EXR(exr_add_part(ctx, pname, EXR_STORAGE_SCANLINE, &part[i]));
        /* Multi-part files must share displayWindow across parts (the C++
         * library refuses them otherwise): level 0's for all, while each
         * data window is the level's own. */
        exr_attr_box2i_t data, disp;
        data.min.x = data.min.y = disp.min.x = disp.min.y = 0;
        data.max.x = s - 1;
        data.max.y = 6 * s - 1;
        disp.max.x = size0 - 1;
        disp.max.y = 6 * size0 - 1;
        exr_attr_v2f_t swc;
        swc.x = swc.y = 0.0f;
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_initialize_required_attr(ctx, part[i], &disp, &data, 1.0f, &swc, 1.0f,
                                                  EXR_LINEORDER_INCREASING_Y, EXR_COMPRESSION_ZIP));
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_add_channel(ctx, part[i], "R", exr_type(rgb_type), EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1));
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_add_channel(ctx, part[i], "G", exr_type(rgb_type), EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1));
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_add_channel(ctx, part[i], "B", exr_type(rgb_type), EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1));
        if (rv == EXR_ERR_SUCCESS && with_distance)
            rv = EXR(exr_add_channel(ctx, part[i], "distance", exr_type(dist_type), EXR_PERCEPTUALLY_LINEAR, 1, 1));
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_attr_set_string(ctx, part[i], "burnishLayout", "gl-cube-strip"));
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_attr_set_int(ctx, part[i], "burnishLevel", i));
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_attr_set_string(ctx, part[i], "burnishChain", chain));
    }
    if (rv == EXR_ERR_SUCCESS) {
        what = "cannot write the header";
        rv = EXR(exr_write_header(ctx));
    }
    for (int i = 0; rv == EXR_ERR_SUCCESS && i < c->levels; i++) {
        const bn_cube_level *l = &c->level[i];
        plane pl[4] = {{"R", l->rgb, 3, 0}, {"G", l->rgb, 3, 1}, {"B", l->rgb, 3, 2}, {"distance", l->distance, 1, 0}};
        what = "cannot write the pixels";
        rv = encode_part(ctx, part[i], l->size, 6 * l->size, pl, with_distance ? 4 : 3);
    }
    if (rv == EXR_ERR_SUCCESS) {
        what = "cannot finish the file";
        rv = EXR(exr_finish(&ctx));
        ctx = NULL;
    }
    if (rv != EXR_ERR_SUCCESS) {
        bn_result code = write_fail(err, &k, rv, path, what);
        finish(&ctx);
        bn_atomic_abort(&af);
        return code;
    }
    return bn_atomic_commit(&af, err);
}

typedef struct part_meta {
    int size;
    exr_pixel_type_t rgb_type, dist_type;
    int has_distance;
    size_t pixel_bytes;
} part_meta;

static const exr_compression_t chain_codecs[] = {EXR_COMPRESSION_NONE, EXR_COMPRESSION_RLE, EXR_COMPRESSION_ZIPS,
                                                 EXR_COMPRESSION_ZIP, EXR_COMPRESSION_PIZ};

/* Check the header of part i against the chain layout. */
static bn_result check_chain_part(exr_const_context_t ctx, int i, int size0, part_meta *m, const src *s,
                                  const char *name, bn_exr_read_info *info, bn_error *err)
{
    char want[16];
    snprintf(want, sizeof want, "level%d", i);
    const char *pname = NULL;
    exr_result_t rv = EXR(exr_get_name(ctx, i, &pname));
    if (rv != EXR_ERR_SUCCESS)
        return read_fail(err, s, rv, name, "part name");
    if (!pname || strcmp(pname, want) != 0)
        return bn_error_set(err, BN_ERR_INVALID, "%s: part %d is named \"%.40s\", expected \"%s\"", name, i,
                            pname ? pname : "", want);
    exr_storage_t st;
    rv = EXR(exr_get_storage(ctx, i, &st));
    if (rv != EXR_ERR_SUCCESS)
        return read_fail(err, s, rv, name, want);
    if (st != EXR_STORAGE_SCANLINE)
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s is not a scanline part", name, want);
    exr_compression_t comp;
    rv = EXR(exr_get_compression(ctx, i, &comp));
    if (rv != EXR_ERR_SUCCESS)
        return read_fail(err, s, rv, name, want);
    int codec_ok = 0;
    for (size_t k = 0; k < sizeof chain_codecs / sizeof chain_codecs[0]; k++)
        codec_ok |= comp == chain_codecs[k];
    if (!codec_ok)
        return bn_error_set(err, BN_ERR_INVALID,
                            "%s: %s uses compression %d; a cube chain is lossless (NONE, RLE, ZIPS, ZIP or PIZ)", name,
                            want, (int)comp);
    exr_attr_box2i_t dw;
    rv = EXR(exr_get_data_window(ctx, i, &dw));
    if (rv != EXR_ERR_SUCCESS)
        return read_fail(err, s, rv, name, want);
    int64_t w = (int64_t)dw.max.x - dw.min.x + 1, h = (int64_t)dw.max.y - dw.min.y + 1;
    if (dw.min.x != 0 || dw.min.y != 0 || w < 1 || h < 1)
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: data window (%d, %d)-(%d, %d) does not start at (0, 0)",
                            name, want, dw.min.x, dw.min.y, dw.max.x, dw.max.y);
    if (i == 0 && w > BN_EXR_MAX_FACE)
        return bn_error_set(err, BN_ERR_INVALID, "%s: level0: face size %lld is outside 1..%d", name, (long long)w,
                            (int)BN_EXR_MAX_FACE);
    int expect = i == 0 ? (int)w : level_size(size0, i);
    if (w != expect || h != 6 * (int64_t)expect)
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s is %lld x %lld, expected %d x %d (faces of %d texels)", name,
                            want, (long long)w, (long long)h, expect, 6 * expect, expect);
    m->size = expect;

    const exr_attr_chlist_t *cl = NULL;
    rv = EXR(exr_get_channels(ctx, i, &cl));
    if (rv != EXR_ERR_SUCCESS || !cl)
        return read_fail(err, s, rv, name, want);
    int found[4] = {0, 0, 0, 0};
    exr_pixel_type_t type[4] = {EXR_PIXEL_HALF, EXR_PIXEL_HALF, EXR_PIXEL_HALF, EXR_PIXEL_HALF};
    static const char *const want_ch[4] = {"R", "G", "B", "distance"};
    for (int c = 0; c < cl->num_channels; c++) {
        const exr_attr_chlist_entry_t *e = &cl->entries[c];
        const char *cn = e->name.str ? e->name.str : "";
        if (e->x_sampling != 1 || e->y_sampling != 1)
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: channel \"%.40s\" is subsampled (%d, %d)", name, want,
                                cn, e->x_sampling, e->y_sampling);
        for (int k = 0; k < 4; k++) {
            if (strcmp(cn, want_ch[k]) != 0)
                continue;
            if (e->pixel_type != EXR_PIXEL_HALF && e->pixel_type != EXR_PIXEL_FLOAT)
                return bn_error_set(err, BN_ERR_INVALID, "%s: %s: channel %s is %s; HALF or FLOAT expected", name,
                                    want, cn, pixel_name(e->pixel_type));
            found[k] = 1;
            type[k] = e->pixel_type;
        }
    }
    for (int k = 0; k < 3; k++)
        if (!found[k])
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s has no channel %s", name, want, want_ch[k]);
    if (type[0] != type[1] || type[0] != type[2])
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: channels R, G, B have different pixel types", name, want);
    m->rgb_type = type[0];
    m->has_distance = found[3];
    m->dist_type = type[3];
    if (!channel_bytes(cl, &m->pixel_bytes))
        return bn_error_set(err, BN_ERR_OVERFLOW, "%s: %s: too many channels", name, want);

    /* Attributes: optional on read, but when present they must agree. */
    int32_t len = 0;
    const char *str = NULL;
    rv = EXR(exr_attr_get_string(ctx, i, "burnishLayout", &len, &str));
    if (rv == EXR_ERR_SUCCESS) {
        if (!attr_string_is(str, len, "gl-cube-strip"))
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishLayout is not \"gl-cube-strip\"", name, want);
    } else if (rv != EXR_ERR_NO_ATTR_BY_NAME) {
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishLayout is not a string", name, want);
    }
    int32_t lv = 0;
    rv = EXR(exr_attr_get_int(ctx, i, "burnishLevel", &lv));
    if (rv == EXR_ERR_SUCCESS) {
        if (lv != i)
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishLevel is %d", name, want, (int)lv);
    } else if (rv != EXR_ERR_NO_ATTR_BY_NAME) {
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishLevel is not an int", name, want);
    }
    rv = EXR(exr_attr_get_string(ctx, i, "burnishChain", &len, &str));
    if (rv == EXR_ERR_SUCCESS) {
        char v[16] = "";
        if (str && len > 0 && (size_t)len < sizeof v)
            memcpy(v, str, (size_t)len);
        if (!valid_chain_name(v) || !attr_string_is(str, len, v))
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishChain is neither \"radiance\" nor \"specular\"",
                                name, want);
        if (info->chain[0] && strcmp(info->chain, v) != 0)
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishChain \"%s\" differs from an earlier level's",
                                name, want, v);
        snprintf(info->chain, sizeof info->chain, "%s", v);
    } else if (rv != EXR_ERR_NO_ATTR_BY_NAME) {
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishChain is not a string", name, want);
    }
    return check_chunk_table(ctx, i, s, name, want, err);
}

static bn_result read_chain(src *s, const char *name, bn_cube_chain *out, bn_exr_read_info *info_out, bn_error *err)
{
    bn_exr_read_info info;
    memset(&info, 0, sizeof info);
    exr_context_initializer_t init = read_init(s, BN_EXR_MAX_FACE, 6 * BN_EXR_MAX_FACE, 0, 1);
    exr_context_t ctx = NULL;
    exr_result_t rv = EXR(exr_start_read(&ctx, name, &init));
    if (rv != EXR_ERR_SUCCESS) {
        bn_result code = read_fail(err, s, rv, name, "not a readable OpenEXR file");
        finish(&ctx);
        return code;
    }
    bn_result r = BN_OK;
    int n = 0;
    rv = EXR(exr_get_count(ctx, &n));
    if (rv != EXR_ERR_SUCCESS)
        r = read_fail(err, s, rv, name, "part count");
    else if (n < 1 || n > BN_EXR_MAX_LEVELS)
        r = bn_error_set(err, BN_ERR_INVALID, "%s: %d parts; a cube chain has 1..%d levels", name, n,
                         (int)BN_EXR_MAX_LEVELS);
    part_meta meta[BN_EXR_MAX_LEVELS];
    size_t decoded = 0;
    for (int i = 0; r == BN_OK && i < n; i++) {
        r = check_chain_part(ctx, i, i ? meta[0].size : 0, &meta[i], s, name, &info, err);
        if (r != BN_OK)
            break;
        if (i > 0 && meta[i].rgb_type != meta[0].rgb_type)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: level%d: RGB pixel type differs from level0's", name, i);
        else if (i > 0 && meta[i].has_distance != meta[0].has_distance)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: level%d %s a distance channel but level0 %s", name, i,
                             meta[i].has_distance ? "has" : "lacks", meta[0].has_distance ? "has one" : "does not");
        else if (i > 0 && meta[i].has_distance && meta[i].dist_type != meta[0].dist_type)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: level%d: distance pixel type differs from level0's", name, i);
        size_t bytes;
        if (r == BN_OK && (!bn_size_mul((size_t)meta[i].size * (size_t)meta[i].size * 6, meta[i].pixel_bytes, &bytes) ||
                           !bn_size_add(decoded, bytes, &decoded)))
            r = bn_error_set(err, BN_ERR_OVERFLOW, "%s: chain size overflows", name);
    }
    if (r == BN_OK)
        r = check_ratio(decoded, s, name, err);
    if (r == BN_OK)
        r = bn_cube_chain_alloc(out, meta[0].size, n, meta[0].has_distance, err);
    for (int i = 0; r == BN_OK && i < n; i++) {
        bn_cube_level *l = &out->level[i];
        char where[16];
        snprintf(where, sizeof where, "level%d", i);
        plane pl[4] = {{"R", l->rgb, 3, 0}, {"G", l->rgb, 3, 1}, {"B", l->rgb, 3, 2}, {"distance", l->distance, 1, 0}};
        r = decode_scanlines(ctx, i, pl, l->distance ? 4 : 3, 0, l->size, 6 * l->size, s, name, where, err);
        size_t texels = (size_t)6 * (size_t)l->size * (size_t)l->size;
        snprintf(where, sizeof where, "level %d", i);
        if (r == BN_OK)
            r = check_values(l->rgb, texels, 3, rgb_names, 0, l->size, 0, name, where, BN_ERR_INVALID, err);
        if (r == BN_OK && l->distance)
            r = check_values(l->distance, texels, 1, dist_names, 0, l->size, 0, name, where, BN_ERR_INVALID, err);
    }
    finish(&ctx);
    if (r != BN_OK) {
        bn_cube_chain_free(out);
        return r;
    }
    info.has_distance = meta[0].has_distance;
    info.rgb_type = meta[0].rgb_type == EXR_PIXEL_FLOAT ? BN_EXR_PIXEL_FLOAT : BN_EXR_PIXEL_HALF;
    info.distance_type = !info.has_distance                     ? BN_EXR_PIXEL_DEFAULT
                         : meta[0].dist_type == EXR_PIXEL_FLOAT ? BN_EXR_PIXEL_FLOAT
                                                                : BN_EXR_PIXEL_HALF;
    if (info_out)
        *info_out = info;
    return BN_OK;
}

bn_result bn_exr_read_cube_chain_mem(const void *data, size_t size, const char *name, bn_cube_chain *out,
                                     bn_exr_read_info *info, bn_error *err)
{
    if (!name)
        name = "<memory>";
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: no output chain", name);
    memset(out, 0, sizeof *out);
    if (!data && size)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: no data", name);
    static const unsigned char empty[1] = {0};
    src s = {data ? data : empty, -1, size, 0};
    return read_chain(&s, name, out, info, err);
}

bn_result bn_exr_read_cube_chain(const char *path, bn_cube_chain *out, bn_exr_read_info *info, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_read_cube_chain: no output chain");
    memset(out, 0, sizeof *out);
    if (!path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_read_cube_chain: no path");
    src s;
    bn_result r = src_open_file(&s, path, err);
    if (r != BN_OK)
        return r;
    r = read_chain(&s, path, out, info, err);
    src_close(&s);
    return r;
}

/* ------------------------------------------------------------------------ */
/* RGB images. */

static bn_result decode_tiles(exr_const_context_t ctx, const plane *pl, int width, int height, const src *s,
                              const char *name, bn_error *err)
{
    int32_t tw = 0, th = 0, lw = 0, lh = 0;
    exr_result_t rv = EXR(exr_get_tile_sizes(ctx, 0, 0, 0, &tw, &th));
    if (rv == EXR_ERR_SUCCESS)
        rv = EXR(exr_get_level_sizes(ctx, 0, 0, 0, &lw, &lh));
    if (rv != EXR_ERR_SUCCESS)
        return read_fail(err, s, rv, name, "tile description");
    if (tw < 1 || th < 1 || lw != width || lh != height)
        return bn_error_set(err, BN_ERR_PARSE, "%s: tile level 0 (%d x %d, tiles %d x %d) does not match the data window",
                            name, (int)lw, (int)lh, (int)tw, (int)th);
    int ntx = (int)(((int64_t)width + tw - 1) / tw), nty = (int)(((int64_t)height + th - 1) / th);
    for (int ty = 0; ty < nty; ty++) {
        for (int tx = 0; tx < ntx; tx++) {
            int64_t x0 = (int64_t)tx * tw, y0 = (int64_t)ty * th;
            int cw = (int)(width - x0 < tw ? width - x0 : tw), chh = (int)(height - y0 < th ? height - y0 : th);
            exr_chunk_info_t ci;
            char what[64];
            snprintf(what, sizeof what, "tile (%d, %d)", tx, ty);
            rv = EXR(exr_read_tile_chunk_info(ctx, 0, tx, ty, 0, 0, &ci));
            if (rv != EXR_ERR_SUCCESS)
                return read_fail(err, s, rv, name, what);
            if (ci.width != cw || ci.height != chh || ci.level_x != 0 || ci.level_y != 0)
                return bn_error_set(err, BN_ERR_PARSE, "%s: %s has an unexpected size", name, what);
            rv = decode_chunk(ctx, 0, &ci, pl, 3, width, (int)x0, (int)y0, cw, chh);
            if (rv != EXR_ERR_SUCCESS)
                return read_fail(err, s, rv, name, what);
        }
    }
    return BN_OK;
}

static bn_result read_rgb(src *s, const char *name, bn_image_rgbf *out, bn_error *err)
{
    exr_context_initializer_t init = read_init(s, RGB_MAX_DIM, RGB_MAX_DIM, RGB_MAX_TILE, 0);
    exr_context_t ctx = NULL;
    exr_result_t rv = EXR(exr_start_read(&ctx, name, &init));
    if (rv != EXR_ERR_SUCCESS) {
        bn_result code = read_fail(err, s, rv, name, "not a readable OpenEXR file");
        finish(&ctx);
        return code;
    }
    bn_result r = BN_OK;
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
        r = read_fail(err, s, rv, name, "header");
    else if (st != EXR_STORAGE_SCANLINE && st != EXR_STORAGE_TILED)
        r = bn_error_set(err, BN_ERR_UNSUPPORTED, "%s: deep images are not supported", name);
    int64_t w = 0, h = 0;
    if (r == BN_OK) {
        w = (int64_t)dw.max.x - dw.min.x + 1;
        h = (int64_t)dw.max.y - dw.min.y + 1;
        if (w < 1 || h < 1 || w > RGB_MAX_DIM || h > RGB_MAX_DIM || (size_t)w * (size_t)h > RGB_MAX_PIXELS)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: image size %lld x %lld is outside the limits (%d per side, %zu pixels)",
                             name, (long long)w, (long long)h, (int)RGB_MAX_DIM, RGB_MAX_PIXELS);
    }
    int found[3] = {0, 0, 0};
    size_t pixel_bytes = 0;
    for (int c = 0; r == BN_OK && c < cl->num_channels; c++) {
        const exr_attr_chlist_entry_t *e = &cl->entries[c];
        const char *cn = e->name.str ? e->name.str : "";
        for (int k = 0; k < 3; k++) {
            if (strcmp(cn, rgb_names[k]) != 0)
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
                             rgb_names[k]);
    if (r == BN_OK && !channel_bytes(cl, &pixel_bytes))
        r = bn_error_set(err, BN_ERR_OVERFLOW, "%s: too many channels", name);
    if (r == BN_OK)
        r = check_chunk_table(ctx, 0, s, name, "part 0", err);
    if (r == BN_OK && comp <= EXR_COMPRESSION_PXR24) {
        /* The lossless codecs (and PXR24) have a known expansion bound;
         * B44 and DWA images are bounded by the size caps alone. */
        size_t bytes;
        if (!bn_size_mul((size_t)w * (size_t)h, pixel_bytes, &bytes))
            r = bn_error_set(err, BN_ERR_OVERFLOW, "%s: image size overflows", name);
        else
            r = check_ratio(bytes, s, name, err);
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
        if (st == EXR_STORAGE_TILED)
            r = decode_tiles(ctx, pl, (int)w, (int)h, s, name, err);
        else
            r = decode_scanlines(ctx, 0, pl, 3, dw.min.y, (int)w, (int)h, s, name, "part 0", err);
    }
    if (r == BN_OK)
        r = check_values(out->rgb, (size_t)w * (size_t)h, 3, rgb_names, 0, 0, (int)w, name, "", BN_ERR_INVALID, err);
    finish(&ctx);
    if (r != BN_OK)
        bn_image_rgbf_free(out);
    return r;
}

bn_result bn_exr_read_rgb(const char *path, bn_image_rgbf *out, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_read_rgb: no output image");
    memset(out, 0, sizeof *out);
    if (!path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_read_rgb: no path");
    src s;
    bn_result r = src_open_file(&s, path, err);
    if (r != BN_OK)
        return r;
    r = read_rgb(&s, path, out, err);
    src_close(&s);
    return r;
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
    bn_result r = check_values(img->rgb, (size_t)img->width * (size_t)img->height, 3, rgb_names,
                               type == BN_EXR_PIXEL_HALF, 0, img->width, path, "", BN_ERR_INVALID, err);
    if (r != BN_OK)
        return r;
    bn_atomic_file af;
    r = bn_atomic_open(&af, path, err);
    if (r != BN_OK)
        return r;
    sink k = {fileno(af.f), 0};
    exr_context_initializer_t init = write_init(&k);
    exr_context_t ctx = NULL;
    int part = 0;
    const char *what = "cannot start writing";
    exr_result_t rv = EXR(exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init));
    if (rv == EXR_ERR_SUCCESS) {
        what = "cannot set up the header";
        rv = EXR(exr_add_part(ctx, "rgb", EXR_STORAGE_SCANLINE, &part));
    }
    if (rv == EXR_ERR_SUCCESS)
        rv = EXR(exr_initialize_required_attr_simple(ctx, part, img->width, img->height, EXR_COMPRESSION_ZIP));
    for (int c = 0; rv == EXR_ERR_SUCCESS && c < 3; c++)
        rv = EXR(exr_add_channel(ctx, part, rgb_names[c], exr_type(type), EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1));
    if (rv == EXR_ERR_SUCCESS) {
        what = "cannot write the header";
        rv = EXR(exr_write_header(ctx));
    }
    if (rv == EXR_ERR_SUCCESS) {
        plane pl[3] = {{"R", img->rgb, 3, 0}, {"G", img->rgb, 3, 1}, {"B", img->rgb, 3, 2}};
        what = "cannot write the pixels";
        rv = encode_part(ctx, part, img->width, img->height, pl, 3);
    }
    if (rv == EXR_ERR_SUCCESS) {
        what = "cannot finish the file";
        rv = EXR(exr_finish(&ctx));
        ctx = NULL;
    }
    if (rv != EXR_ERR_SUCCESS) {
        bn_result code = write_fail(err, &k, rv, path, what);
        finish(&ctx);
        bn_atomic_abort(&af);
        return code;
    }
    return bn_atomic_commit(&af, err);
}
