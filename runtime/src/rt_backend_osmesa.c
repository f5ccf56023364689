/* rt_backend_osmesa.c: headless contexts on OSMesa (Mesa's off-screen
 * interface; llvmpipe): OpenGL 4.5 core through OSMesaCreateContextAttribs,
 * rendering into a client buffer of RGBA8 or RGBA32F. */
#include <GL/osmesa.h>
#include <stdlib.h>

#include "rt_internal.h"

typedef struct osmesa_state {
    OSMesaContext ctx;
    void *buffer;
    GLenum type; /* GL_UNSIGNED_BYTE or GL_FLOAT */
    int width, height;
} osmesa_state;

static bn_result osmesa_make_current(void *state, bn_error *err)
{
    osmesa_state *s = state;
    if (!OSMesaMakeCurrent(s->ctx, s->buffer, s->type, s->width, s->height))
        return bn_error_set(err, BN_ERR_INTERNAL, "osmesa: OSMesaMakeCurrent failed (%d x %d)", s->width, s->height);
    return BN_OK;
}

static void osmesa_destroy(void *state)
{
    osmesa_state *s = state;
    if (!s)
        return;
    if (s->ctx) {
        if (OSMesaGetCurrentContext() == s->ctx)
            OSMesaMakeCurrent(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
        OSMesaDestroyContext(s->ctx);
    }
    free(s->buffer);
    free(s);
}

static bn_result osmesa_create(const bn_rt_context_desc *desc, void **out, bn_error *err)
{
    *out = NULL;
    GLint max_w = 0, max_h = 0;
    osmesa_state *s = calloc(1, sizeof *s);
    if (!s)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "osmesa: out of memory");
    s->width = desc->width;
    s->height = desc->height;
    s->type = desc->color == BN_RT_COLOR_RGBA32F ? GL_FLOAT : GL_UNSIGNED_BYTE;
    const int attribs[] = {
        OSMESA_FORMAT, OSMESA_RGBA,
        OSMESA_DEPTH_BITS, 24,
        OSMESA_STENCIL_BITS, 8,
        OSMESA_PROFILE, OSMESA_CORE_PROFILE,
        OSMESA_CONTEXT_MAJOR_VERSION, 4,
        OSMESA_CONTEXT_MINOR_VERSION, 5,
        0,
    };
    s->ctx = OSMesaCreateContextAttribs(attribs, NULL);
    if (!s->ctx) {
        osmesa_destroy(s);
        return bn_error_set(err, BN_ERR_UNSUPPORTED, "osmesa: OSMesaCreateContextAttribs (OpenGL 4.5 core) failed");
    }
    size_t texel = s->type == GL_FLOAT ? 4 * sizeof(float) : 4;
    s->buffer = calloc((size_t)s->width * (size_t)s->height, texel);
    if (!s->buffer) {
        osmesa_destroy(s);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "osmesa: out of memory for a %d x %d buffer", desc->width,
                            desc->height);
    }
    bn_result r = osmesa_make_current(s, err);
    if (r != BN_OK) {
        osmesa_destroy(s);
        return r;
    }
    OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_w);
    OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_h);
    if ((max_w > 0 && s->width > max_w) || (max_h > 0 && s->height > max_h)) {
        osmesa_destroy(s);
        return bn_error_set(err, BN_ERR_UNSUPPORTED, "osmesa: %d x %d exceeds the maximum %d x %d", desc->width,
                            desc->height, (int)max_w, (int)max_h);
    }
    /* Row 0 of the buffer is the bottom row, as glReadPixels numbers rows. */
    OSMesaPixelStore(OSMESA_Y_UP, 1);
    *out = s;
    return BN_OK;
}

static bn_result osmesa_swap(void *state, void (*finish)(void), bn_error *err)
{
    (void)state;
    (void)err;
    if (finish)
        finish();
    return BN_OK;
}

static rt_proc osmesa_get_proc(void *state, const char *name)
{
    (void)state;
    return (rt_proc)OSMesaGetProcAddress(name);
}

const rt_backend rt_backend_osmesa = {
    "osmesa", osmesa_create, osmesa_destroy, osmesa_make_current, osmesa_swap, osmesa_get_proc, NULL, NULL,
};
