/* rt_context.c: the backend-independent context: desc defaults and checks,
 * the GL table, the shader directory, KHR_debug output, readback. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_rt_image.h"
#include "rt_gl.h"
#include "rt_internal.h"

#ifndef BN_SHADER_DIR
#define BN_SHADER_DIR "shaders"
#endif

enum { RT_MAX_SIZE = 16384, RT_PATH_MAX = 4096 };

struct bn_rt_context {
    const rt_backend *backend;
    void *state;
    bn_rt_backend kind;
    int width, height;
    int debug;
    bn_gl gl;
    char shader_dir[RT_PATH_MAX];
    bn_rt_log_fn log;
    void *log_user;
    bn_error first_error; /* code BN_OK: none */
};

const char *bn_rt_backend_name(bn_rt_backend b)
{
    switch (b) {
    case BN_RT_BACKEND_DEFAULT:
    case BN_RT_BACKEND_OSMESA: return "osmesa";
    case BN_RT_BACKEND_GLFW: return "glfw";
    default: return "?";
    }
}

/* ---- debug output ---- */

static const char *debug_type_name(GLenum type)
{
    switch (type) {
    case GL_DEBUG_TYPE_ERROR: return "error";
    case GL_DEBUG_TYPE_DEPRECATED_BEHAVIOR: return "deprecated";
    case GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR: return "undefined behaviour";
    case GL_DEBUG_TYPE_PORTABILITY: return "portability";
    case GL_DEBUG_TYPE_PERFORMANCE: return "performance";
    default: return "other";
    }
}

static void APIENTRY debug_callback(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei length,
                                    const GLchar *message, const void *user)
{
    bn_rt_context *ctx = (bn_rt_context *)user;
    (void)source;
    (void)length;
    int level = 0;
    if (type == GL_DEBUG_TYPE_ERROR || type == GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR)
        level = 2;
    else if (type == GL_DEBUG_TYPE_DEPRECATED_BEHAVIOR || type == GL_DEBUG_TYPE_PORTABILITY ||
             type == GL_DEBUG_TYPE_PERFORMANCE || severity == GL_DEBUG_SEVERITY_HIGH)
        level = 1;
    char line[BN_ERROR_MSG_MAX];
    snprintf(line, sizeof line, "GL %s (id %u): %s", debug_type_name(type), (unsigned)id, message ? message : "");
    if (level == 2 && ctx->first_error.code == BN_OK)
        bn_error_set(&ctx->first_error, BN_ERR_INTERNAL, "%s", line);
    if (ctx->log)
        ctx->log(ctx->log_user, level, line);
}

static void enable_debug_output(bn_rt_context *ctx)
{
    const bn_gl *gl = &ctx->gl;
    gl->Enable(GL_DEBUG_OUTPUT);
    gl->Enable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    gl->DebugMessageCallback(debug_callback, ctx);
    gl->DebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, NULL, GL_TRUE);
    gl->DebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DEBUG_SEVERITY_NOTIFICATION, 0, NULL, GL_FALSE);
}

/* ---- create / destroy ---- */

static rt_gl_proc context_get_proc(void *user, const char *name)
{
    bn_rt_context *ctx = user;
    return (rt_gl_proc)ctx->backend->get_proc(ctx->state, name);
}

static bn_result resolve_shader_dir(bn_rt_context *ctx, const char *explicit_dir, bn_error *err)
{
    const char *dir = explicit_dir;
    if (!dir || !*dir) {
        const char *env = getenv("BURNISH_SHADER_DIR");
        dir = env && *env ? env : BN_SHADER_DIR;
    }
    size_t n = strlen(dir);
    while (n > 1 && dir[n - 1] == '/')
        n--;
    if (n >= sizeof ctx->shader_dir)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "shader directory path too long (%zu bytes)", n);
    memcpy(ctx->shader_dir, dir, n);
    ctx->shader_dir[n] = '\0';
    return BN_OK;
}

bn_result bn_rt_context_create(const bn_rt_context_desc *desc_in, bn_rt_context **out, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_context_create: out is NULL");
    *out = NULL;
    bn_rt_context_desc d = {0};
    if (desc_in)
        d = *desc_in;
    if (d.backend == BN_RT_BACKEND_DEFAULT)
        d.backend = BN_RT_BACKEND_OSMESA;
    if (d.width == 0)
        d.width = 256;
    if (d.height == 0)
        d.height = 256;
    if (d.color == BN_RT_COLOR_DEFAULT)
        d.color = BN_RT_COLOR_RGBA8;
    if (!d.title)
        d.title = "burnish";
    if ((int)d.backend < 0 || d.backend >= BN_RT_BACKEND_COUNT)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "unknown backend %d", (int)d.backend);
    if ((int)d.color < 0 || d.color >= BN_RT_COLOR_COUNT)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "unknown colour format %d", (int)d.color);
    if (d.width < 1 || d.height < 1 || d.width > RT_MAX_SIZE || d.height > RT_MAX_SIZE)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "context size %d x %d outside 1..%d", d.width, d.height,
                            RT_MAX_SIZE);

    bn_rt_context *ctx = calloc(1, sizeof *ctx);
    if (!ctx)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    ctx->kind = d.backend;
    ctx->backend = d.backend == BN_RT_BACKEND_GLFW ? &rt_backend_glfw : &rt_backend_osmesa;
    ctx->width = d.width;
    ctx->height = d.height;
    ctx->debug = d.debug != 0;
    ctx->log = d.log;
    ctx->log_user = d.log_user;
    bn_result r = resolve_shader_dir(ctx, d.shader_dir, err);
    if (r == BN_OK)
        r = ctx->backend->create(&d, &ctx->state, err);
    if (r == BN_OK)
        r = rt_gl_load(&ctx->gl, context_get_proc, ctx, ctx->backend->name, err);
    if (r != BN_OK) {
        bn_rt_context_destroy(ctx);
        return r;
    }
    if (ctx->debug)
        enable_debug_output(ctx);
    *out = ctx;
    return BN_OK;
}

void bn_rt_context_destroy(bn_rt_context *ctx)
{
    if (!ctx)
        return;
    /* The debug callback's user pointer dies with the GL context it is
     * registered in, so there is nothing to unregister (and no need to
     * disturb whichever context is current). */
    if (ctx->state)
        ctx->backend->destroy(ctx->state);
    free(ctx);
}

bn_result bn_rt_make_current(bn_rt_context *ctx, bn_error *err)
{
    if (!ctx)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_make_current: NULL context");
    return ctx->backend->make_current(ctx->state, err);
}

bn_result bn_rt_swap(bn_rt_context *ctx, bn_error *err)
{
    if (!ctx)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_swap: NULL context");
    return ctx->backend->swap(ctx->state, (void (*)(void))ctx->gl.Finish, err);
}

const bn_gl *bn_rt_gl(const bn_rt_context *ctx) { return ctx ? &ctx->gl : NULL; }
bn_rt_backend bn_rt_context_backend(const bn_rt_context *ctx) { return ctx ? ctx->kind : BN_RT_BACKEND_DEFAULT; }
const char *bn_rt_shader_dir(const bn_rt_context *ctx) { return ctx ? ctx->shader_dir : BN_SHADER_DIR; }
const char *bn_rt_renderer(const bn_rt_context *ctx) { return ctx ? ctx->gl.renderer : "?"; }
const char *bn_rt_version(const bn_rt_context *ctx) { return ctx ? ctx->gl.version : "?"; }

void bn_rt_size(const bn_rt_context *ctx, int *width, int *height)
{
    if (width)
        *width = ctx ? ctx->width : 0;
    if (height)
        *height = ctx ? ctx->height : 0;
}

bn_result bn_rt_get_error(bn_rt_context *ctx, bn_error *err)
{
    if (!ctx)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_get_error: NULL context");
    bn_result r = ctx->first_error.code;
    if (r != BN_OK && err)
        *err = ctx->first_error;
    bn_error_clear(&ctx->first_error);
    ctx->first_error.code = BN_OK;
    return r;
}

/* ---- readback ---- */

static bn_result read_pixels(bn_rt_context *ctx, int x, int y, int w, int h, GLenum type, void *out, bn_error *err)
{
    if (!ctx || !out || w < 1 || h < 1 || x < 0 || y < 0 || w > RT_MAX_SIZE || h > RT_MAX_SIZE)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "read pixels: bad arguments (%d, %d, %d x %d)", x, y, w, h);
    const bn_gl *gl = &ctx->gl;
    bn_result r = rt_gl_check(gl, "read pixels: a GL error was pending", err);
    if (r != BN_OK)
        return r;
    GLenum status = gl->CheckFramebufferStatus(GL_READ_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        return bn_error_set(err, BN_ERR_INTERNAL, "read pixels: read framebuffer incomplete: %s",
                            rt_gl_enum_name(status));
    /* Tightly packed into client memory, whatever the caller's pack state. */
    GLint align = 4, row = 0, skip_px = 0, skip_rows = 0, pbo = 0;
    gl->GetIntegerv(GL_PACK_ALIGNMENT, &align);
    gl->GetIntegerv(GL_PACK_ROW_LENGTH, &row);
    gl->GetIntegerv(GL_PACK_SKIP_PIXELS, &skip_px);
    gl->GetIntegerv(GL_PACK_SKIP_ROWS, &skip_rows);
    gl->GetIntegerv(GL_PIXEL_PACK_BUFFER_BINDING, &pbo);
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl->PixelStorei(GL_PACK_ROW_LENGTH, 0);
    gl->PixelStorei(GL_PACK_SKIP_PIXELS, 0);
    gl->PixelStorei(GL_PACK_SKIP_ROWS, 0);
    gl->ReadPixels(x, y, w, h, GL_RGBA, type, out);
    gl->PixelStorei(GL_PACK_ALIGNMENT, align);
    gl->PixelStorei(GL_PACK_ROW_LENGTH, row);
    gl->PixelStorei(GL_PACK_SKIP_PIXELS, skip_px);
    gl->PixelStorei(GL_PACK_SKIP_ROWS, skip_rows);
    gl->BindBuffer(GL_PIXEL_PACK_BUFFER, (GLuint)pbo);
    return rt_gl_check(gl, "read pixels: glReadPixels", err);
}

bn_result bn_rt_read_pixels_rgba32f(bn_rt_context *ctx, int x, int y, int w, int h, float *out, bn_error *err)
{
    return read_pixels(ctx, x, y, w, h, GL_FLOAT, out, err);
}

bn_result bn_rt_read_pixels_rgba8(bn_rt_context *ctx, int x, int y, int w, int h, unsigned char *out, bn_error *err)
{
    return read_pixels(ctx, x, y, w, h, GL_UNSIGNED_BYTE, out, err);
}

/* ---- input ---- */

bn_result bn_rt_poll(bn_rt_context *ctx, bn_rt_input *in, bn_error *err)
{
    if (!ctx || !in)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_poll: NULL argument");
    if (ctx->backend->poll)
        return ctx->backend->poll(ctx->state, in, err);
    in->should_close = 0;
    in->width = ctx->width;
    in->height = ctx->height;
    in->buttons = 0;
    in->scroll = 0.0;
    memset(in->pressed, 0, sizeof in->pressed);
    memset(in->down, 0, sizeof in->down);
    return BN_OK;
}

void bn_rt_set_title(bn_rt_context *ctx, const char *title)
{
    if (ctx && ctx->backend->set_title)
        ctx->backend->set_title(ctx->state, title);
}
