/* bn_rt_text.h: on-screen text over a frame. Part of bn/bn_runtime.h.
 */
#ifndef BN_RT_TEXT_H
#define BN_RT_TEXT_H

#include "bn/bn_error.h"
#include "bn/bn_rt_frame.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Text drawn into the default framebuffer (after present) at pixel (x, y)
 * from the top left, with an 8 x 8 built-in bitmap font scaled by `scale`:
 * ASCII 32..126 (lower case drawn as upper case). */
bn_result bn_rt_draw_text(bn_rt_frames *r, int x, int y, int scale, const char *text, bn_error *err);

#ifdef __cplusplus
}
#endif
#endif
