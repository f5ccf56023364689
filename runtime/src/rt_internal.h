/* rt_internal.h: the context record and the backend interface, shared by
 * rt_context.c (backend-independent) and rt_backend_*.c (one per window
 * system). A backend file includes neither GL headers nor rt_gl.h, so that
 * <GL/gl.h> (pulled in by osmesa.h) never meets <GL/glcorearb.h>. */
#ifndef RT_INTERNAL_H
#define RT_INTERNAL_H

#include "bn/bn_rt_context.h"
#include "bn/bn_rt_input.h"

/* A generic function pointer (the same type as rt_gl_proc in rt_gl.h). */
typedef void (*rt_proc)(void);

/* One window system. `state` is the backend's own record. */
typedef struct rt_backend {
    const char *name;
    /* Create a context of desc->width x desc->height (defaults applied) and
     * make it current. */
    bn_result (*create)(const bn_rt_context_desc *desc, void **state, bn_error *err);
    void (*destroy)(void *state);
    bn_result (*make_current)(void *state, bn_error *err);
    /* glFinish is passed in for backends without a swap (OSMesa). */
    bn_result (*swap)(void *state, void (*finish)(void), bn_error *err);
    /* get-proc-address; the context must be current. */
    rt_proc (*get_proc)(void *state, const char *name);
    /* Window events and input state (bn_rt_poll); NULL: no window (the
     * caller fills a still input). */
    bn_result (*poll)(void *state, bn_rt_input *in, bn_error *err);
    void (*set_title)(void *state, const char *title);
} rt_backend;

extern const rt_backend rt_backend_osmesa;
extern const rt_backend rt_backend_glfw;

#endif
