/* rt_shader.h: GLSL sources from the shader directory, with
 *   - #include "common_x.glsl" resolved recursively (a file is included once
 *     per shader; an include cycle is an error naming the chain),
 *   - #line directives around every included file, so that compiler messages
 *     map to the right file and line (rt_shader_map_log),
 *   - #define permutations injected right after the #version line,
 * and compile/link helpers whose errors name the file and line.
 *
 * Source layout after loading (GLSL 4.50 #line semantics: "#line L S" makes
 * the next line number L of source string S; S indexes rt_shader_source.files):
 *
 *   <lines before #version>        (comments, blank lines)
 *   #version 450 core
 *   #define NAME VALUE             (one per define, in the given order)
 *   #line <v+1> 0                  (v = the #version line of the entry file)
 *   ... entry file ...
 *   #line 1000001 1                (an #include line of the entry file)
 *   ... common_x.glsl ...
 *   #line <k+1> 0                  (back after the #include at line k)
 *
 * Line L of included file S is numbered S * RT_SHADER_LINE_STRIDE + L, as
 * well as being source string S: Mesa (22.3, llvmpipe) reports source string
 * 0 for many errors inside included files while it counts their lines
 * right, so the file is recovered from the line number; other compilers'
 * source numbers agree with it. rt_shader_map_log undoes both.
 *
 * Included files: names of letters, digits, '_', '-', '.', no path
 * separators (so no include leaves the shader directory), no #version line.
 * Directives inside block comments are left alone.
 */
#ifndef RT_SHADER_H
#define RT_SHADER_H

#include <stddef.h>

#include "bn/bn_rt_context.h"
#include "rt_gl.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    RT_SHADER_MAX_FILES = 64,
    RT_SHADER_MAX_DEPTH = 16,
    RT_SHADER_MAX_FILE_BYTES = 1 << 20,
    RT_SHADER_LINE_STRIDE = 1000000 /* > the lines of any file accepted */
};

typedef struct rt_shader_source {
    char *text;     /* NUL-terminated GLSL */
    size_t length;
    int file_count; /* files[i]: the file of source-string number i */
    char *files[RT_SHADER_MAX_FILES];
} rt_shader_source;

/* Load `name` from `dir`. defines: "NAME" or "NAME=VALUE" strings (NAME an
 * identifier that does not start with GL_ and has no "__"; VALUE one line).
 * On failure *out is empty. Errors: BN_ERR_IO (cannot read a file),
 * BN_ERR_INVALID (no #version, bad or cyclic #include, too deep),
 * BN_ERR_INVALID_ARG (a bad define), BN_ERR_OUT_OF_MEMORY. */
bn_result rt_shader_load(const char *dir, const char *name, const char *const *defines, int define_count,
                         rt_shader_source *out, bn_error *err);
void rt_shader_source_free(rt_shader_source *src);

/* Rewrite a compiler log so that locations read as file and line:
 * Mesa "0:2000012(5): error: ..." -> "common_fresnel.glsl:12(5): error: ..."
 * (file 2), "0:7(1): ..." -> "<entry file>:7(1): ...", NVIDIA
 * "1(1000012) : error ..." and AMD "ERROR: 1:1000012: ..." likewise. Writes at most
 * cap bytes (NUL included) and returns the full length wanted (snprintf's rule). */
size_t rt_shader_map_log(const rt_shader_source *src, const char *log, char *out, size_t cap);

/* Compile one stage. On failure the error holds the first error line of the
 * mapped log, e.g. "test_parity.frag: compile: common_brdf.glsl:40(9): error: ...";
 * log/log_cap (optional) receive the whole mapped log (also on success:
 * warnings). Errors: BN_ERR_PARSE (the compiler refused the source). */
bn_result rt_shader_compile(const bn_gl *gl, GLenum stage, const rt_shader_source *src, GLuint *shader,
                            char *log, size_t log_cap, bn_error *err);

typedef struct rt_program_desc {
    const char *vert;            /* file names in the context's shader directory */
    const char *frag;
    const char *const *defines;  /* injected into both stages */
    int define_count;
    const char *label;           /* optional glObjectLabel */
    char *log;                   /* optional: the mapped logs of the failing step */
    size_t log_cap;
} rt_program_desc;

/* Load, compile and link a vertex + fragment program from the context's
 * shader directory (bn_rt_shader_dir). *program is 0 on failure. Errors: those
 * of rt_shader_load and rt_shader_compile; link failures BN_ERR_INVALID. */
bn_result rt_program_create(bn_rt_context *ctx, const rt_program_desc *desc, GLuint *program, bn_error *err);

#ifdef __cplusplus
}
#endif
#endif
