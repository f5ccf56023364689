/* bn_rt_input.h: window input (keys, mouse, scroll, the close button) and
 * the window title. Part of bn/bn_runtime.h.
 */
#ifndef BN_RT_INPUT_H
#define BN_RT_INPUT_H

#include "bn/bn_error.h"
#include "bn/bn_rt_context.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * The library installs no GLFW callbacks of its own except the scroll
 * callback it needs for bn_rt_poll; polling keys uses GLFW's sticky keys, so
 * a key pressed and released between two polls still counts once. */

typedef enum bn_rt_key {
    BN_RT_KEY_ESCAPE = 0, BN_RT_KEY_SPACE, BN_RT_KEY_TAB,
    BN_RT_KEY_W, BN_RT_KEY_A, BN_RT_KEY_S, BN_RT_KEY_D, BN_RT_KEY_Q, BN_RT_KEY_E,
    BN_RT_KEY_M, BN_RT_KEY_F, BN_RT_KEY_V, BN_RT_KEY_C, BN_RT_KEY_R, BN_RT_KEY_H, BN_RT_KEY_P, BN_RT_KEY_L,
    BN_RT_KEY_0, BN_RT_KEY_1, BN_RT_KEY_2, BN_RT_KEY_3, BN_RT_KEY_4, BN_RT_KEY_5, BN_RT_KEY_6,
    BN_RT_KEY_7, BN_RT_KEY_8, BN_RT_KEY_9,
    BN_RT_KEY_MINUS, BN_RT_KEY_EQUAL, BN_RT_KEY_LEFT_BRACKET, BN_RT_KEY_RIGHT_BRACKET,
    BN_RT_KEY_COMMA, BN_RT_KEY_PERIOD, BN_RT_KEY_LEFT_SHIFT,
    BN_RT_KEY_COUNT
} bn_rt_key;

/* What bn_rt_poll saw. `down` is the state now; `pressed` counts the
 * presses since the previous poll. Mouse position in window pixels, origin
 * at the top left; buttons bit 0 left, 1 right, 2 middle; scroll in lines
 * since the previous poll. */
typedef struct bn_rt_input {
    int should_close;          /* the window's close button, or the OSMesa backend: never */
    int width, height;         /* framebuffer size in pixels now */
    double mouse_x, mouse_y;
    int buttons;
    double scroll;
    unsigned char down[BN_RT_KEY_COUNT];
    unsigned char pressed[BN_RT_KEY_COUNT];
} bn_rt_input;

/* Process window events and fill *in (GLFW); OSMesa fills a still input of
 * the context's size. in must be kept between calls (pressed is computed
 * from it). */
bn_result bn_rt_poll(bn_rt_context *ctx, bn_rt_input *in, bn_error *err);
/* Set the window title (GLFW; ignored by OSMesa). */
void bn_rt_set_title(bn_rt_context *ctx, const char *title);

#ifdef __cplusplus
}
#endif
#endif
