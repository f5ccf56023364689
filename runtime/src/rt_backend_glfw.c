/* rt_backend_glfw.c: window contexts through GLFW 3.3 (OpenGL 4.5 core,
 * forward-compatible), shown or hidden. GLFW is initialised by the first
 * context and terminated with the last one; GLFW's error text is read with
 * glfwGetError, so no error callback is installed and nothing is printed;
 * bn_rt_poll installs the scroll callback on its first call. */
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <stdlib.h>

#include "rt_internal.h"

typedef struct glfw_state {
    GLFWwindow *window;
    double scroll; /* lines since the last poll (the scroll callback) */
} glfw_state;

/* Contexts alive; GLFW is initialised while > 0. Contexts are created and
 * destroyed on one thread (GLFW requires the main thread anyway). */
static int glfw_users;

static const char *glfw_error_text(void)
{
    const char *d = NULL;
    int code = glfwGetError(&d);
    return code != GLFW_NO_ERROR && d ? d : "no GLFW error text";
}

static void glfw_release(void)
{
    if (glfw_users > 0 && --glfw_users == 0)
        glfwTerminate();
}

static bn_result glfw_make_current(void *state, bn_error *err)
{
    glfw_state *s = state;
    glfwMakeContextCurrent(s->window);
    if (glfwGetCurrentContext() != s->window)
        return bn_error_set(err, BN_ERR_INTERNAL, "glfw: glfwMakeContextCurrent failed: %s", glfw_error_text());
    return BN_OK;
}

static void glfw_destroy(void *state)
{
    glfw_state *s = state;
    if (!s)
        return;
    if (s->window) {
        if (glfwGetCurrentContext() == s->window)
            glfwMakeContextCurrent(NULL);
        glfwDestroyWindow(s->window);
        glfw_release();
    }
    free(s);
}

static bn_result glfw_create(const bn_rt_context_desc *desc, void **out, bn_error *err)
{
    *out = NULL;
    glfw_state *s = calloc(1, sizeof *s);
    if (!s)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "glfw: out of memory");
    if (glfw_users == 0 && !glfwInit()) {
        bn_result r = bn_error_set(err, BN_ERR_UNSUPPORTED, "glfw: glfwInit failed (no display?): %s", glfw_error_text());
        free(s);
        return r;
    }
    glfw_users++;
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, desc->debug ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_VISIBLE, desc->visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_DEPTH_BITS, 24);
    glfwWindowHint(GLFW_STENCIL_BITS, 8);
    s->window = glfwCreateWindow(desc->width, desc->height, desc->title, NULL, NULL);
    if (!s->window) {
        bn_result r = bn_error_set(err, BN_ERR_UNSUPPORTED, "glfw: no OpenGL 4.5 core window (%d x %d): %s",
                                   desc->width, desc->height, glfw_error_text());
        glfw_release();
        free(s);
        return r;
    }
    bn_result r = glfw_make_current(s, err);
    if (r != BN_OK) {
        glfw_destroy(s);
        return r;
    }
    *out = s;
    return BN_OK;
}

static bn_result glfw_swap(void *state, void (*finish)(void), bn_error *err)
{
    glfw_state *s = state;
    (void)finish;
    glfwSwapBuffers(s->window);
    const char *d = NULL;
    if (glfwGetError(&d) != GLFW_NO_ERROR)
        return bn_error_set(err, BN_ERR_INTERNAL, "glfw: glfwSwapBuffers: %s", d ? d : "?");
    return BN_OK;
}

static rt_proc glfw_get_proc(void *state, const char *name)
{
    (void)state;
    return (rt_proc)glfwGetProcAddress(name);
}

/* ---- input (bn_rt_poll) ----
 * Keys are polled with glfwGetKey under GLFW_STICKY_KEYS, so that a press
 * and release between two polls still reads as pressed once; the one
 * callback is the scroll wheel's (GLFW reports scrolling only that way). */

static void glfw_on_scroll(GLFWwindow *w, double dx, double dy)
{
    (void)dx;
    glfw_state *s = glfwGetWindowUserPointer(w);
    if (s)
        s->scroll += dy;
}

static const int glfw_keys[BN_RT_KEY_COUNT] = {
    GLFW_KEY_ESCAPE, GLFW_KEY_SPACE, GLFW_KEY_TAB, GLFW_KEY_W, GLFW_KEY_A, GLFW_KEY_S, GLFW_KEY_D, GLFW_KEY_Q,
    GLFW_KEY_E, GLFW_KEY_M, GLFW_KEY_F, GLFW_KEY_V, GLFW_KEY_C, GLFW_KEY_R, GLFW_KEY_H, GLFW_KEY_P, GLFW_KEY_L, GLFW_KEY_0,
    GLFW_KEY_1, GLFW_KEY_2, GLFW_KEY_3, GLFW_KEY_4, GLFW_KEY_5, GLFW_KEY_6, GLFW_KEY_7, GLFW_KEY_8, GLFW_KEY_9,
    GLFW_KEY_MINUS, GLFW_KEY_EQUAL, GLFW_KEY_LEFT_BRACKET, GLFW_KEY_RIGHT_BRACKET, GLFW_KEY_COMMA, GLFW_KEY_PERIOD,
    GLFW_KEY_LEFT_SHIFT,
};

static bn_result glfw_poll(void *state, bn_rt_input *in, bn_error *err)
{
    glfw_state *s = state;
    (void)err;
    if (glfwGetWindowUserPointer(s->window) != s) {
        glfwSetWindowUserPointer(s->window, s);
        glfwSetScrollCallback(s->window, glfw_on_scroll);
        glfwSetInputMode(s->window, GLFW_STICKY_KEYS, GLFW_TRUE);
        glfwSetInputMode(s->window, GLFW_STICKY_MOUSE_BUTTONS, GLFW_TRUE);
    }
    glfwPollEvents();
    in->should_close = glfwWindowShouldClose(s->window);
    glfwGetFramebufferSize(s->window, &in->width, &in->height);
    glfwGetCursorPos(s->window, &in->mouse_x, &in->mouse_y);
    in->buttons = (glfwGetMouseButton(s->window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS ? 1 : 0) |
                  (glfwGetMouseButton(s->window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ? 2 : 0) |
                  (glfwGetMouseButton(s->window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS ? 4 : 0);
    in->scroll = s->scroll;
    s->scroll = 0.0;
    for (int k = 0; k < BN_RT_KEY_COUNT; k++) {
        int down = glfwGetKey(s->window, glfw_keys[k]) == GLFW_PRESS;
        in->pressed[k] = (unsigned char)(down && !in->down[k]);
        in->down[k] = (unsigned char)down;
    }
    return BN_OK;
}

static void glfw_set_title(void *state, const char *title)
{
    glfw_state *s = state;
    glfwSetWindowTitle(s->window, title ? title : "burnish");
}

const rt_backend rt_backend_glfw = {
    "glfw", glfw_create, glfw_destroy, glfw_make_current, glfw_swap, glfw_get_proc, glfw_poll, glfw_set_title,
};
