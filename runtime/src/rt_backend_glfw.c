/* rt_backend_glfw.c: window contexts through GLFW 3.3 (OpenGL 4.5 core,
 * forward-compatible), shown or hidden. GLFW is initialised by the first
 * context and terminated with the last one; GLFW's error text is read with
 * glfwGetError, so no callback is installed and nothing is printed. */
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <stdlib.h>

#include "rt_internal.h"

typedef struct glfw_state {
    GLFWwindow *window;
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

const rt_backend rt_backend_glfw = {
    "glfw", glfw_create, glfw_destroy, glfw_make_current, glfw_swap, glfw_get_proc,
};
