/* rt_gl.c: fill the GL function table from a get-proc-address callback and
 * check the context it came from (OpenGL >= 4.5 core). */
#include "rt_gl.h"

#include <stdio.h>
#include <string.h>

static const char *const entry_names[] = {
#define RT_GL_NAME(type, name) "gl" #name,
    RT_GL_FUNCS(RT_GL_NAME)
#undef RT_GL_NAME
};

int rt_gl_entry_count(void) { return (int)(sizeof entry_names / sizeof entry_names[0]); }

const char *rt_gl_entry_name(int i) { return i >= 0 && i < rt_gl_entry_count() ? entry_names[i] : "?"; }

static void copy_gl_string(char *dst, size_t cap, const GLubyte *s)
{
    snprintf(dst, cap, "%s", s ? (const char *)s : "?");
}

bn_result rt_gl_load(bn_gl *gl, rt_gl_get_proc_fn get_proc, void *user, const char *what, bn_error *err)
{
    memset(gl, 0, sizeof *gl);
    /* One loop over the X-list: each member is assigned from its name; the
     * first NULL stops the load (a table with holes would crash later, far
     * from the cause). Converting between function pointer types is defined
     * (C11 6.3.2.3p8); the call goes through the right type. */
#define RT_GL_LOAD(type, name)                                                                  \
    {                                                                                           \
        rt_gl_proc p = get_proc(user, "gl" #name);                                              \
        if (!p) {                                                                               \
            memset(gl, 0, sizeof *gl);                                                          \
            return bn_error_set(err, BN_ERR_UNSUPPORTED, "%s: GL entry point gl" #name " is missing", what); \
        }                                                                                       \
        gl->name = (type)p;                                                                     \
    }
    RT_GL_FUNCS(RT_GL_LOAD)
#undef RT_GL_LOAD

    while (gl->GetError() != GL_NO_ERROR) {
    }
    GLint major = 0, minor = 0, mask = 0;
    gl->GetIntegerv(GL_MAJOR_VERSION, &major);
    gl->GetIntegerv(GL_MINOR_VERSION, &minor);
    gl->GetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
    gl->major = major;
    gl->minor = minor;
    gl->core = (mask & GL_CONTEXT_CORE_PROFILE_BIT) != 0;
    copy_gl_string(gl->renderer, sizeof gl->renderer, gl->GetString(GL_RENDERER));
    copy_gl_string(gl->version, sizeof gl->version, gl->GetString(GL_VERSION));
    while (gl->GetError() != GL_NO_ERROR) {
    }
    if (major < 4 || (major == 4 && minor < 5) || !gl->core) {
        bn_result r = bn_error_set(err, BN_ERR_UNSUPPORTED, "%s: OpenGL 4.5 core needed, the context is %d.%d %s (%s)",
                                   what, major, minor, gl->core ? "core" : "compatibility", gl->version);
        memset(gl, 0, sizeof *gl);
        return r;
    }
    return BN_OK;
}

const char *rt_gl_enum_name(GLenum e)
{
    switch (e) {
    case GL_NO_ERROR: return "GL_NO_ERROR";
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    case GL_FRAMEBUFFER_COMPLETE: return "GL_FRAMEBUFFER_COMPLETE";
    case GL_FRAMEBUFFER_UNDEFINED: return "GL_FRAMEBUFFER_UNDEFINED";
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT: return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT: return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER: return "GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER";
    case GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER: return "GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER";
    case GL_FRAMEBUFFER_UNSUPPORTED: return "GL_FRAMEBUFFER_UNSUPPORTED";
    case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE: return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
    case GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS: return "GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS";
    default: return "GL_(unknown enum)";
    }
}

bn_result rt_gl_check(const bn_gl *gl, const char *what, bn_error *err)
{
    GLenum first = gl->GetError();
    if (first == GL_NO_ERROR)
        return BN_OK;
    int more = 0;
    while (gl->GetError() != GL_NO_ERROR && more < 64)
        more++;
    return bn_error_set(err, BN_ERR_INTERNAL, "%s: %s (0x%04x)%s", what, rt_gl_enum_name(first), (unsigned)first,
                        more ? " and more GL errors" : "");
}
