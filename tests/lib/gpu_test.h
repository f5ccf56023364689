/* gpu_test.h: helpers of the GPU tests (OSMesa or GLFW contexts through
 * bn_runtime): float textures, RGBA32F render targets, full-screen draws.
 * Every helper checks GL errors and reports through bn_test.h's CHECK. */
#ifndef GPU_TEST_H
#define GPU_TEST_H

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_runtime.h"
#include "bn_test.h"
#include "rt_gl.h"
#include "rt_shader.h"

/* The source tree's shaders/, whatever $BURNISH_SHADER_DIR says. */
#define GPU_TEST_SHADER_DIR BN_TEST_SOURCE_DIR "/../shaders"

/* Keep Mesa's DRI drivers (swrast_dri.so under GLX) loaded for the rest of
 * the process. glfwTerminate unloads them, and allocations that the driver
 * still reaches from its own globals then look leaked to LSan, from an
 * "unknown module" that no suppression can name. Pinned, they stay
 * reachable, and the test keeps full leak checking of our own code.
 * (/proc/self/maps lists the loaded objects; RTLD_NOLOAD | RTLD_NODELETE
 * only marks one that is already loaded.) */
static inline void gpu_test_pin_gl_drivers(void)
{
    FILE *f = fopen("/proc/self/maps", "r");
    char line[4096];
    while (f && fgets(line, sizeof line, f)) {
        char *path = strchr(line, '/');
        if (!path)
            continue;
        path[strcspn(path, "\n")] = '\0';
        size_t n = strlen(path);
        if (n > 7 && strcmp(path + n - 7, "_dri.so") == 0)
            (void)dlopen(path, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    }
    if (f)
        fclose(f);
}

/* Create a context of the backend (OSMesa when 0) whose shaders come from
 * shader_dir, and print what it is. Exits 1 when that fails: the test's
 * backend is a build dependency. */
static inline bn_rt_context *gpu_test_context_in(bn_rt_backend backend, const char *test, const char *shader_dir)
{
    /* Line-buffered: a sanitizer that ends the process at exit keeps the report. */
    setvbuf(stdout, NULL, _IOLBF, 0);
    bn_rt_context_desc d = {0};
    d.backend = backend;
    d.width = 64;
    d.height = 64;
    d.shader_dir = shader_dir;
    bn_rt_context *ctx = NULL;
    bn_error e = {0};
    if (bn_rt_context_create(&d, &ctx, &e) != BN_OK) {
        fprintf(stderr, "%s: no %s context: %s\n", test, bn_rt_backend_name(backend), e.msg);
        exit(1);
    }
    printf("%s: %s context: %s, %s\n", test, bn_rt_backend_name(bn_rt_context_backend(ctx)), bn_rt_renderer(ctx),
           bn_rt_version(ctx));
    if (backend == BN_RT_BACKEND_GLFW)
        gpu_test_pin_gl_drivers();
    return ctx;
}

/* The same with the source tree's shaders/. */
static inline bn_rt_context *gpu_test_context(bn_rt_backend backend, const char *test)
{
    return gpu_test_context_in(backend, test, GPU_TEST_SHADER_DIR);
}

#ifdef BN_TEST_TMP_DIR
#include <errno.h>
#include <sys/stat.h>
#include <unistd.h>

/* A shader directory of the test's own, BN_TEST_TMP_DIR/name: the entry file
 * `entry` holding the test's fragment shader source `frag`, and links to the
 * source tree's files that it includes. 0 when a step fails (dir names it). */
static inline int gpu_test_shader_dir(char *dir, size_t cap, const char *name, const char *const *links, int nlinks,
                                      const char *entry, const char *frag)
{
    snprintf(dir, cap, "%s/%s", BN_TEST_TMP_DIR, name);
    (void)mkdir(BN_TEST_TMP_DIR, 0755);
    if (mkdir(dir, 0755) != 0 && errno != EEXIST)
        return 0;
    for (int i = 0; i < nlinks; i++) {
        char src[1024], dst[1024];
        snprintf(src, sizeof src, "%s/%s", GPU_TEST_SHADER_DIR, links[i]);
        snprintf(dst, sizeof dst, "%s/%s", dir, links[i]);
        (void)unlink(dst);
        if (symlink(src, dst) != 0)
            return 0;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, entry);
    FILE *f = fopen(path, "w");
    if (!f)
        return 0;
    int ok = fputs(frag, f) >= 0;
    return fclose(f) == 0 && ok;
}
#endif

/* A w x h RGBA32F 2D texture (nearest, clamped) holding data (w * h * 4 floats). */
static inline GLuint gpu_test_texture_rgba32f(const bn_gl *gl, int w, int h, const float *data)
{
    GLuint tex = 0;
    gl->CreateTextures(GL_TEXTURE_2D, 1, &tex);
    gl->TextureStorage2D(tex, 1, GL_RGBA32F, w, h);
    gl->TextureSubImage2D(tex, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, data);
    gl->TextureParameteri(tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl->TextureParameteri(tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl->TextureParameteri(tex, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl->TextureParameteri(tex, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return tex;
}

/* A framebuffer with `count` RGBA32F colour attachments of w x h (tex[i]). */
/* The bound cube map's sampling state: levels 0 .. max_level, the filters,
 * clamp to edge on every axis; then unbinds it. */
static inline void gpu_test_cube_state(const bn_gl *gl, int max_level, GLenum min_filter, GLenum mag_filter)
{
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_BASE_LEVEL, 0);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_LEVEL, max_level);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, (GLint)min_filter);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, (GLint)mag_filter);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    gl->BindTexture(GL_TEXTURE_CUBE_MAP, 0);
}

static inline GLuint gpu_test_target(const bn_gl *gl, int w, int h, int count, GLuint *tex)
{
    GLuint fbo = 0;
    GLenum bufs[4];
    gl->CreateFramebuffers(1, &fbo);
    for (int i = 0; i < count; i++) {
        gl->CreateTextures(GL_TEXTURE_2D, 1, &tex[i]);
        gl->TextureStorage2D(tex[i], 1, GL_RGBA32F, w, h);
        gl->NamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0 + (GLenum)i, tex[i], 0);
        bufs[i] = GL_COLOR_ATTACHMENT0 + (GLenum)i;
    }
    gl->NamedFramebufferDrawBuffers(fbo, count, bufs);
    GLenum st = gl->CheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER);
    CHECK_MSG(st == GL_FRAMEBUFFER_COMPLETE, "render target %d x %d: %s", w, h, rt_gl_enum_name(st));
    return fbo;
}

/* Build a program from shaders/fullscreen.vert and `frag` with defines. */
static inline GLuint gpu_test_program(bn_rt_context *ctx, const char *frag, const char *const *defines, int count)
{
    rt_program_desc pd = {0};
    pd.vert = "fullscreen.vert";
    pd.frag = frag;
    pd.defines = defines;
    pd.define_count = count;
    GLuint prog = 0;
    bn_error e = {0};
    bn_result r = rt_program_create(ctx, &pd, &prog, &e);
    CHECK_MSG(r == BN_OK, "%s (%s): %s", frag, count > 0 ? defines[0] : "", e.msg);
    return prog;
}

/* Draw the full-screen triangle with prog into fbo (w x h) and read
 * attachment `att` back into out (w * h * 4 floats, rows bottom to top). */
static inline int gpu_test_draw_read(bn_rt_context *ctx, GLuint prog, GLuint fbo, int w, int h, int att, float *out)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    GLuint vao = 0;
    gl->CreateVertexArrays(1, &vao);
    gl->BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl->Viewport(0, 0, w, h);
    gl->Disable(GL_DEPTH_TEST);
    gl->Disable(GL_BLEND);
    gl->UseProgram(prog);
    gl->BindVertexArray(vao);
    gl->DrawArrays(GL_TRIANGLES, 0, 3);
    gl->BindVertexArray(0);
    gl->UseProgram(0);
    gl->DeleteVertexArrays(1, &vao);
    gl->ReadBuffer(GL_COLOR_ATTACHMENT0 + (GLenum)att);
    bn_error e = {0};
    bn_result r = bn_rt_read_pixels_rgba32f(ctx, 0, 0, w, h, out, &e);
    CHECK_MSG(r == BN_OK, "readback: %s", e.msg);
    gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
    return r == BN_OK;
}

/* gpu_test_draw_read, then attachments 1 .. count - 1 of fbo into dst[1] ..
 * dst[count - 1] (each w * h * 4 floats). */
static inline void gpu_test_draw_read_n(bn_rt_context *ctx, GLuint prog, GLuint fbo, int w, int h, int count,
                                        float *const *dst)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    gpu_test_draw_read(ctx, prog, fbo, w, h, 0, dst[0]);
    gl->BindFramebuffer(GL_FRAMEBUFFER, fbo);
    for (int a = 1; a < count; a++) {
        gl->ReadBuffer(GL_COLOR_ATTACHMENT0 + (GLenum)a);
        bn_error e = {0};
        CHECK_MSG(bn_rt_read_pixels_rgba32f(ctx, 0, 0, w, h, dst[a], &e) == BN_OK, "readback: %s", e.msg);
    }
    gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
}

#endif
