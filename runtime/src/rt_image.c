/* rt_image.c: write read-back pixels as PNG (stb_image_write, libstb) or EXR
 * (bn_exr_write_rgb), atomically. Input rows run bottom to top (as
 * glReadPixels returns them); files run top to bottom. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <stb_image_write.h>

#include "bn/bn_atomic.h"
#include "bn/bn_exr.h"
#include "bn/bn_runtime.h"

enum { RT_IMAGE_MAX = 16384 };

typedef struct png_sink {
    unsigned char *data;
    size_t size, cap;
    int failed;
} png_sink;

static void png_write(void *user, void *data, int size)
{
    png_sink *s = user;
    if (s->failed || size <= 0)
        return;
    if (s->size + (size_t)size > s->cap) {
        size_t cap = s->cap ? s->cap : 65536;
        while (cap < s->size + (size_t)size)
            cap *= 2;
        unsigned char *p = realloc(s->data, cap);
        if (!p) {
            s->failed = 1;
            return;
        }
        s->data = p;
        s->cap = cap;
    }
    memcpy(s->data + s->size, data, (size_t)size);
    s->size += (size_t)size;
}

static int bad_size(int w, int h) { return w < 1 || h < 1 || w > RT_IMAGE_MAX || h > RT_IMAGE_MAX; }

bn_result bn_rt_write_png_rgba8(const char *path, int w, int h, const unsigned char *rgba, bn_error *err)
{
    if (!path || !rgba || bad_size(w, h))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: bad PNG arguments (%d x %d)", path ? path : "(null)", w, h);
    size_t stride = (size_t)w * 4;
    /* A flipped copy (stb's flip switch is process-wide state). */
    unsigned char *top = malloc(stride * (size_t)h);
    if (!top)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", path);
    for (int y = 0; y < h; y++)
        memcpy(top + stride * (size_t)y, rgba + stride * (size_t)(h - 1 - y), stride);
    png_sink sink = {0};
    int ok = stbi_write_png_to_func(png_write, &sink, w, h, 4, top, (int)stride);
    free(top);
    bn_result r;
    if (!ok || sink.failed)
        r = bn_error_set(err, sink.failed ? BN_ERR_OUT_OF_MEMORY : BN_ERR_INTERNAL, "%s: PNG encoding failed", path);
    else
        r = bn_atomic_write(path, sink.data, sink.size, err);
    free(sink.data);
    return r;
}

bn_result bn_rt_write_exr_rgba32f(const char *path, int w, int h, const float *rgba, bn_error *err)
{
    if (!path || !rgba || bad_size(w, h))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: bad EXR arguments (%d x %d)", path ? path : "(null)", w, h);
    bn_image_rgbf img = {w, h, malloc((size_t)w * (size_t)h * 3 * sizeof(float))};
    if (!img.rgb)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", path);
    for (int y = 0; y < h; y++) {
        const float *src = rgba + (size_t)(h - 1 - y) * (size_t)w * 4;
        float *dst = img.rgb + (size_t)y * (size_t)w * 3;
        for (int x = 0; x < w; x++) {
            dst[3 * x + 0] = src[4 * x + 0];
            dst[3 * x + 1] = src[4 * x + 1];
            dst[3 * x + 2] = src[4 * x + 2];
        }
    }
    bn_result r = bn_exr_write_rgb(path, &img, BN_EXR_PIXEL_FLOAT, err);
    free(img.rgb);
    return r;
}
