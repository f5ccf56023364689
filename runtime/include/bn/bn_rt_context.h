/* bn_rt_context.h: a runtime context: OpenGL 4.5 core on OSMesa (headless,
 * llvmpipe) or in a GLFW window, its GL function table (bn_gl: the
 * definition is internal, runtime/src/rt_gl.h), presenting, GL errors.
 * Part of bn/bn_runtime.h (the rules of the runtime are written there).
 */
#ifndef BN_RT_CONTEXT_H
#define BN_RT_CONTEXT_H

#include <stddef.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum bn_rt_backend {
    BN_RT_BACKEND_DEFAULT = 0, /* = OSMESA */
    BN_RT_BACKEND_OSMESA,      /* headless: OSMesa (llvmpipe), OpenGL 4.5 core */
    BN_RT_BACKEND_GLFW,        /* a GLFW window (X11; Xvfb in tests), OpenGL 4.5 core */
    BN_RT_BACKEND_COUNT
} bn_rt_backend;

/* OSMesa's default framebuffer (the buffer OSMesa renders into). */
typedef enum bn_rt_color {
    BN_RT_COLOR_DEFAULT = 0, /* = RGBA8 */
    BN_RT_COLOR_RGBA8,
    BN_RT_COLOR_RGBA32F,
    BN_RT_COLOR_COUNT
} bn_rt_color;

/* Optional message sink: GL debug output (when debug is set). level: 0 info,
 * 1 warning (performance, portability, deprecated), 2 error. */
typedef void (*bn_rt_log_fn)(void *user, int level, const char *msg);

/* Context description; {0} is valid. Defaults:
 *   backend     BN_RT_BACKEND_OSMESA
 *   width       256, height 256 (the default framebuffer / window)
 *   visible     0: GLFW window hidden (ignored by OSMesa)
 *   debug       0: when 1, a debug context (GLFW) and synchronous
 *               KHR_debug output: messages go to log; the first GL error
 *               message is kept for bn_rt_get_error
 *   color       BN_RT_COLOR_RGBA8 (OSMesa only)
 *   shader_dir  NULL: $BURNISH_SHADER_DIR when set and not empty, else the
 *               source tree's shaders/ compiled in (BN_SHADER_DIR)
 *   title       "burnish" (GLFW window title)
 *   log, log_user   NULL: messages dropped */
typedef struct bn_rt_context_desc {
    bn_rt_backend backend;
    int width, height;
    int visible;
    int debug;
    bn_rt_color color;
    const char *shader_dir;
    const char *title;
    bn_rt_log_fn log;
    void *log_user;
} bn_rt_context_desc;

typedef struct bn_rt_context bn_rt_context;
/* The GL function table (definition: runtime/src/rt_gl.h). */
typedef struct bn_gl bn_gl;

/* Short stable name of a backend: "osmesa", "glfw". */
const char *bn_rt_backend_name(bn_rt_backend b);

/* Create a context and make it current. On failure *out is NULL; errors:
 * BN_ERR_INVALID_ARG (bad desc), BN_ERR_UNSUPPORTED (no display, no 4.5
 * core, a missing GL entry point), BN_ERR_OUT_OF_MEMORY. */
bn_result bn_rt_context_create(const bn_rt_context_desc *desc, bn_rt_context **out, bn_error *err);
/* Destroy (NULL is fine). The context need not be current. */
void bn_rt_context_destroy(bn_rt_context *ctx);

bn_result bn_rt_make_current(bn_rt_context *ctx, bn_error *err);
/* Present: glfwSwapBuffers for GLFW; glFinish for OSMesa. */
bn_result bn_rt_swap(bn_rt_context *ctx, bn_error *err);

const bn_gl *bn_rt_gl(const bn_rt_context *ctx);
bn_rt_backend bn_rt_context_backend(const bn_rt_context *ctx);
/* Default framebuffer size in pixels. */
void bn_rt_size(const bn_rt_context *ctx, int *width, int *height);
/* The directory shaders are loaded from (see the desc defaults). */
const char *bn_rt_shader_dir(const bn_rt_context *ctx);
/* GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)". */
const char *bn_rt_renderer(const bn_rt_context *ctx);
const char *bn_rt_version(const bn_rt_context *ctx);

/* First GL error reported by debug output since the last call (read and
 * clear): BN_OK when none. Only with desc.debug. */
bn_result bn_rt_get_error(bn_rt_context *ctx, bn_error *err);

#ifdef __cplusplus
}
#endif
#endif
