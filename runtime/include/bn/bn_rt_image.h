/* bn_rt_image.h: pixels of a context read back, and image files written
 * (PNG, EXR). Part of bn/bn_runtime.h.
 */
#ifndef BN_RT_IMAGE_H
#define BN_RT_IMAGE_H

#include "bn/bn_error.h"
#include "bn/bn_rt_context.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Read a w x h rectangle at (x, y) of the read framebuffer bound now
 * (GL_READ_FRAMEBUFFER: 0 = the default one; the colour attachment named by
 * glReadBuffer). out holds w * h * 4 values; rows bottom to top as GL
 * numbers them (row 0 = y), tightly packed. Checks the framebuffer and GL
 * errors. rgba8 reads GL_UNSIGNED_BYTE (normalized, clamped by GL). */
bn_result bn_rt_read_pixels_rgba32f(bn_rt_context *ctx, int x, int y, int w, int h, float *out, bn_error *err);
bn_result bn_rt_read_pixels_rgba8(bn_rt_context *ctx, int x, int y, int w, int h, unsigned char *out,
                                  bn_error *err);

/* Image output, atomic (a temp file next to the target, then rename). The
 * pixels are as read back (rows bottom to top); the files are top to bottom.
 * PNG: 8-bit RGBA (stb_image_write). EXR: FLOAT RGB (bn_exr_write_rgb),
 * alpha dropped. */
bn_result bn_rt_write_png_rgba8(const char *path, int w, int h, const unsigned char *rgba, bn_error *err);
bn_result bn_rt_write_exr_rgba32f(const char *path, int w, int h, const float *rgba, bn_error *err);

#ifdef __cplusplus
}
#endif
#endif
