/* test_runtime_gpu.c: the runtime's GL foundation on OSMesa: context
 * creation and its desc checks, the GL table (complete, 4.5 core; a missing
 * entry point is named), the shader directory order (desc, then
 * $BURNISH_SHADER_DIR, then the compiled-in source tree), the shader loader
 * (#include once, cycles, #line mapping of compiler errors to file and line,
 * #define injection and its checks), KHR_debug errors, readback of the
 * default framebuffer, PNG and EXR output. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bn/bn_exr.h"
#include "gpu_test.h"

static char tmp_dir[1024];

static void write_text(const char *name, const char *text)
{
    char path[1400];
    snprintf(path, sizeof path, "%s/%s", tmp_dir, name);
    FILE *f = fopen(path, "wb");
    CHECK_MSG(f != NULL, "cannot write %s", path);
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* ---- the GL table ---- */

static rt_gl_proc fake_get_proc(void *user, const char *name)
{
    const char *missing = user;
    /* Never called: the load stops at the missing entry before any call. */
    return strcmp(name, missing) == 0 ? NULL : (rt_gl_proc)fake_get_proc;
}

static void check_gl_table(bn_rt_context *ctx)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    CHECK(gl != NULL);
    CHECK(gl->major > 4 || (gl->major == 4 && gl->minor >= 5));
    CHECK(gl->core);
    CHECK(rt_gl_entry_count() > 100);
    CHECK(strcmp(rt_gl_entry_name(0), "glGetError") == 0);
    /* a missing entry point is named, and the table is left empty */
    bn_gl t;
    bn_error e = {0};
    bn_result r = rt_gl_load(&t, fake_get_proc, (void *)"glTextureStorage2D", "fake", &e);
    CHECK(r == BN_ERR_UNSUPPORTED);
    CHECK_MSG(strstr(e.msg, "glTextureStorage2D") != NULL && strstr(e.msg, "fake") != NULL, "%s", e.msg);
    CHECK(t.GetError == NULL);
}

/* ---- desc checks, shader directory order ---- */

static void check_desc(void)
{
    bn_rt_context *ctx = (bn_rt_context *)1;
    bn_error e = {0};
    bn_rt_context_desc d = {0};
    d.width = -3;
    CHECK(bn_rt_context_create(&d, &ctx, &e) == BN_ERR_INVALID_ARG && ctx == NULL);
    d.width = 16;
    d.backend = (bn_rt_backend)42;
    CHECK(bn_rt_context_create(&d, &ctx, &e) == BN_ERR_INVALID_ARG && ctx == NULL);
    CHECK(bn_rt_context_create(NULL, NULL, &e) == BN_ERR_INVALID_ARG);
    bn_rt_context_destroy(NULL);

    /* {0}: OSMesa, 256 x 256, and the shader directory order */
    setenv("BURNISH_SHADER_DIR", "/env/shaders/", 1);
    CHECK(bn_rt_context_create(NULL, &ctx, &e) == BN_OK);
    int w = 0, h = 0;
    bn_rt_size(ctx, &w, &h);
    CHECK(w == 256 && h == 256);
    CHECK(bn_rt_context_backend(ctx) == BN_RT_BACKEND_OSMESA);
    CHECK_MSG(strcmp(bn_rt_shader_dir(ctx), "/env/shaders") == 0, "%s", bn_rt_shader_dir(ctx));
    bn_rt_context_destroy(ctx);
    d = (bn_rt_context_desc){0};
    d.shader_dir = "given";
    CHECK(bn_rt_context_create(&d, &ctx, &e) == BN_OK);
    CHECK(strcmp(bn_rt_shader_dir(ctx), "given") == 0);
    bn_rt_context_destroy(ctx);
    unsetenv("BURNISH_SHADER_DIR");
    CHECK(bn_rt_context_create(NULL, &ctx, &e) == BN_OK);
    const char *dir = bn_rt_shader_dir(ctx);
    size_t n = strlen(dir);
    CHECK_MSG(n >= 8 && strcmp(dir + n - 8, "/shaders") == 0, "compiled-in shader directory %s", dir);
    bn_rt_context_destroy(ctx);
}

/* ---- the shader loader ---- */

static void check_loader(bn_rt_context *ctx)
{
    const bn_gl *gl = bn_rt_gl(ctx);
    bn_error e = {0};
    rt_shader_source src;
    GLuint sh = 0;

    write_text("inc_ok.glsl", "// line 1\nfloat inc_ok(float x) { return x * 2.0; }\n");
    write_text("inc_bad.glsl", "// line 1\n// line 2\nfloat inc_bad(float x) { return x * undefined_thing; }\n");
    write_text("inc_cycle_a.glsl", "#include \"inc_cycle_b.glsl\"\n");
    write_text("inc_cycle_b.glsl", "\n#include \"inc_cycle_a.glsl\"\n");
    write_text("inc_version.glsl", "#version 450 core\n");
    write_text("inc_missing.glsl", "// 1\n#include \"nowhere.glsl\"\n");
    write_text("inc_comment.glsl", "/*\n#include \"nowhere.glsl\"\n*/\nfloat inc_comment(void) { return 1.0; }\n");

    /* an error inside an included file maps to that file and line */
    write_text("t_bad_inc.frag", "#version 450 core\n#include \"inc_ok.glsl\"\n#include \"inc_bad.glsl\"\n"
                                 "out vec4 o;\nvoid main() { o = vec4(inc_bad(1.0)); }\n");
    CHECK(rt_shader_load(tmp_dir, "t_bad_inc.frag", NULL, 0, &src, &e) == BN_OK);
    CHECK(src.file_count == 3);
    CHECK(rt_shader_compile(gl, GL_FRAGMENT_SHADER, &src, &sh, NULL, 0, &e) == BN_ERR_PARSE && sh == 0);
    CHECK_MSG(strstr(e.msg, "inc_bad.glsl:3") != NULL, "message: %s", e.msg);
    CHECK_MSG(strstr(e.msg, "t_bad_inc.frag") != NULL, "message: %s", e.msg);
    rt_shader_source_free(&src);

    /* after an include, the entry file's lines are its own again; the same
     * file included twice is included once */
    write_text("t_bad_main.frag", "#version 450 core\n#include \"inc_ok.glsl\"\n#include \"inc_ok.glsl\"\n"
                                  "#include \"inc_comment.glsl\"\nout vec4 o;\n"
                                  "void main() { o = vec4(inc_ok(1.0) + inc_comment() + oops); }\n");
    CHECK(rt_shader_load(tmp_dir, "t_bad_main.frag", NULL, 0, &src, &e) == BN_OK);
    char log[4096];
    CHECK(rt_shader_compile(gl, GL_FRAGMENT_SHADER, &src, &sh, log, sizeof log, &e) == BN_ERR_PARSE);
    CHECK_MSG(strstr(e.msg, "t_bad_main.frag:6") != NULL, "message: %s", e.msg);
    CHECK_MSG(strstr(log, "inc_ok") == NULL || strstr(log, "redefin") == NULL, "double include: %s", log);
    rt_shader_source_free(&src);

    /* cycles, #version in an include, missing files, bad names */
    write_text("t_cycle.frag", "#version 450 core\n#include \"inc_cycle_a.glsl\"\nvoid main() {}\n");
    CHECK(rt_shader_load(tmp_dir, "t_cycle.frag", NULL, 0, &src, &e) == BN_ERR_INVALID);
    CHECK_MSG(strstr(e.msg, "cycle") && strstr(e.msg, "inc_cycle_b.glsl:2"), "message: %s", e.msg);
    CHECK(src.text == NULL && src.file_count == 0);
    write_text("t_version.frag", "#version 450 core\n#include \"inc_version.glsl\"\nvoid main() {}\n");
    CHECK(rt_shader_load(tmp_dir, "t_version.frag", NULL, 0, &src, &e) == BN_ERR_INVALID);
    CHECK_MSG(strstr(e.msg, "inc_version.glsl:1"), "message: %s", e.msg);
    write_text("t_missing.frag", "#version 450 core\n#include \"inc_missing.glsl\"\nvoid main() {}\n");
    CHECK(rt_shader_load(tmp_dir, "t_missing.frag", NULL, 0, &src, &e) == BN_ERR_IO);
    CHECK_MSG(strstr(e.msg, "inc_missing.glsl:2") && strstr(e.msg, "nowhere.glsl"), "message: %s", e.msg);
    write_text("t_path.frag", "#version 450 core\n#include \"../t_path.frag\"\nvoid main() {}\n");
    CHECK(rt_shader_load(tmp_dir, "t_path.frag", NULL, 0, &src, &e) == BN_ERR_INVALID);
    CHECK_MSG(strstr(e.msg, "t_path.frag:2"), "message: %s", e.msg);
    write_text("t_noversion.frag", "// a comment\nvoid main() {}\n");
    CHECK(rt_shader_load(tmp_dir, "t_noversion.frag", NULL, 0, &src, &e) == BN_ERR_INVALID);
    CHECK(rt_shader_load(tmp_dir, "no_such.frag", NULL, 0, &src, &e) == BN_ERR_IO);
    CHECK(rt_shader_load(tmp_dir, "../x.frag", NULL, 0, &src, &e) == BN_ERR_INVALID_ARG);

    /* defines land after #version, in order, and before the first line */
    write_text("t_defines.frag", "// a leading comment\n#version 450 core\n"
                                 "#if !defined(BN_HAS_A) || BN_B != 7\n#error defines missing\n#endif\n"
                                 "out vec4 o;\nvoid main() { o = vec4(BN_B); }\n");
    const char *defs[] = {"BN_HAS_A", "BN_B=7"};
    CHECK(rt_shader_load(tmp_dir, "t_defines.frag", defs, 2, &src, &e) == BN_OK);
    CHECK(src.text && strstr(src.text, "#version 450 core\n#define BN_HAS_A\n#define BN_B 7\n#line 3 0\n"));
    CHECK_MSG(rt_shader_compile(gl, GL_FRAGMENT_SHADER, &src, &sh, NULL, 0, &e) == BN_OK && sh, "%s", e.msg);
    gl->DeleteShader(sh);
    rt_shader_source_free(&src);
    CHECK(rt_shader_load(tmp_dir, "t_defines.frag", defs, 1, &src, &e) == BN_OK);
    CHECK(rt_shader_compile(gl, GL_FRAGMENT_SHADER, &src, &sh, NULL, 0, &e) == BN_ERR_PARSE);
    CHECK_MSG(strstr(e.msg, "t_defines.frag:4"), "message: %s", e.msg);
    rt_shader_source_free(&src);
    const char *bad_defs[][1] = {{"GL_FOO"}, {"A__B"}, {"1A"}, {"A B"}, {"A=1\nB"}, {""}, {"=3"}};
    for (size_t i = 0; i < sizeof bad_defs / sizeof bad_defs[0]; i++) {
        CHECK_MSG(rt_shader_load(tmp_dir, "t_defines.frag", bad_defs[i], 1, &src, &e) == BN_ERR_INVALID_ARG,
                  "define \"%s\" accepted", bad_defs[i][0]);
        CHECK(src.text == NULL);
    }

    /* log mapping: Mesa, NVIDIA and AMD shapes; numbers out of range stay */
    rt_shader_source fake = {0};
    fake.file_count = 2;
    fake.files[0] = (char *)"a.frag";
    fake.files[1] = (char *)"common_x.glsl";
    char out[512];
    size_t need = rt_shader_map_log(&fake,
                                    "0:1000012(5): error: x\n0(3) : error C1: y\nERROR: 1:1000004: z\n7:1(1): w\n"
                                    "1:9(2): v\n0:2000001(1): u\nplain",
                                    out, sizeof out);
    CHECK(need == strlen(out));
    CHECK_MSG(strcmp(out, "common_x.glsl:12(5): error: x\na.frag(3) : error C1: y\nERROR: common_x.glsl:4: z\n"
                          "7:1(1): w\ncommon_x.glsl:9(2): v\n0:2000001(1): u\nplain") == 0, "%s", out);
    CHECK(rt_shader_map_log(&fake, "1:2(3): e", out, 4) == strlen("common_x.glsl:2(3): e") && strlen(out) == 3);
    CHECK(rt_shader_map_log(&fake, "", out, sizeof out) == 0 && out[0] == '\0');

    /* programs: the shipped shaders build; a link error is reported */
    const char *parity[] = {"BN_PARITY_IDENTITY"};
    GLuint prog = gpu_test_program(ctx, "test_parity.frag", parity, 1);
    CHECK(prog != 0);
    gl->DeleteProgram(prog);
    rt_program_desc pd = {0};
    pd.vert = "fullscreen.vert";
    pd.frag = "test_parity.frag";
    CHECK(rt_program_create(ctx, &pd, &prog, &e) == BN_ERR_PARSE && prog == 0);
    CHECK_MSG(strstr(e.msg, "test_parity.frag") && strstr(e.msg, "no BN_PARITY_"), "message: %s", e.msg);
}

/* ---- debug output ---- */

static int log_calls, log_errors;
static void count_log(void *user, int level, const char *msg)
{
    (void)user;
    (void)msg;
    log_calls++;
    log_errors += level == 2;
}

static void check_debug(void)
{
    bn_rt_context_desc d = {0};
    d.debug = 1;
    d.width = d.height = 8;
    d.log = count_log;
    bn_rt_context *ctx = NULL;
    bn_error e = {0};
    CHECK(bn_rt_context_create(&d, &ctx, &e) == BN_OK);
    if (!ctx)
        return;
    const bn_gl *gl = bn_rt_gl(ctx);
    CHECK(bn_rt_get_error(ctx, &e) == BN_OK);
    gl->Enable(0x7fff); /* GL_INVALID_ENUM */
    gl->BindTexture(GL_TEXTURE_2D, 123456789u); /* GL_INVALID_OPERATION in core */
    CHECK(bn_rt_get_error(ctx, &e) == BN_ERR_INTERNAL);
    CHECK_MSG(strstr(e.msg, "GL error") != NULL, "%s", e.msg);
    printf("debug output: %s\n", e.msg);
    CHECK(bn_rt_get_error(ctx, &e) == BN_OK); /* read and clear */
    CHECK(log_errors >= 1 && log_calls >= log_errors);
    while (gl->GetError() != GL_NO_ERROR) {
    }
    bn_rt_context_destroy(ctx);
}

/* ---- readback and images ---- */

static void check_readback(void)
{
    for (int fmt = BN_RT_COLOR_RGBA8; fmt <= BN_RT_COLOR_RGBA32F; fmt++) {
        bn_rt_context_desc d = {0};
        d.width = 5;
        d.height = 3;
        d.color = (bn_rt_color)fmt;
        bn_rt_context *ctx = NULL;
        bn_error e = {0};
        CHECK_MSG(bn_rt_context_create(&d, &ctx, &e) == BN_OK, "%s", e.msg);
        if (!ctx)
            continue;
        const bn_gl *gl = bn_rt_gl(ctx);
        /* bottom row red, the rest blue: readback row 0 is the bottom */
        gl->ClearColor(0.0f, 0.0f, 1.0f, 1.0f);
        gl->Clear(GL_COLOR_BUFFER_BIT);
        gl->Enable(GL_SCISSOR_TEST);
        gl->Scissor(0, 0, 5, 1);
        gl->ClearColor(1.0f, 0.0f, 0.0f, 1.0f);
        gl->Clear(GL_COLOR_BUFFER_BIT);
        gl->Disable(GL_SCISSOR_TEST);
        CHECK(bn_rt_swap(ctx, &e) == BN_OK);
        unsigned char px8[5 * 3 * 4];
        float pxf[5 * 3 * 4];
        CHECK_MSG(bn_rt_read_pixels_rgba8(ctx, 0, 0, 5, 3, px8, &e) == BN_OK, "%s", e.msg);
        CHECK_MSG(bn_rt_read_pixels_rgba32f(ctx, 0, 0, 5, 3, pxf, &e) == BN_OK, "%s", e.msg);
        CHECK(px8[0] == 255 && px8[2] == 0 && px8[4 * 10 + 2] == 255 && px8[4 * 10 + 0] == 0);
        CHECK(pxf[0] == 1.0f && pxf[4 * 14 + 2] == 1.0f);
        CHECK(bn_rt_read_pixels_rgba8(ctx, 0, 0, 0, 3, px8, &e) == BN_ERR_INVALID_ARG);

        char png[1400], exr[1400];
        snprintf(png, sizeof png, "%s/readback%d.png", tmp_dir, fmt);
        snprintf(exr, sizeof exr, "%s/readback%d.exr", tmp_dir, fmt);
        CHECK_MSG(bn_rt_write_png_rgba8(png, 5, 3, px8, &e) == BN_OK, "%s", e.msg);
        CHECK_MSG(bn_rt_write_exr_rgba32f(exr, 5, 3, pxf, &e) == BN_OK, "%s", e.msg);
        FILE *f = fopen(png, "rb");
        unsigned char sig[8] = {0};
        CHECK(f && fread(sig, 1, 8, f) == 8 && memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0);
        if (f)
            fclose(f);
        bn_image_rgbf img = {0};
        CHECK_MSG(bn_exr_read_rgb(exr, &img, &e) == BN_OK, "%s", e.msg);
        /* files run top to bottom: the red row is the last one */
        CHECK(img.width == 5 && img.height == 3 && img.rgb && img.rgb[0] == 0.0f && img.rgb[2] == 1.0f &&
              img.rgb[(2 * 5) * 3 + 0] == 1.0f && img.rgb[(2 * 5) * 3 + 2] == 0.0f);
        bn_image_rgbf_free(&img);
        CHECK(bn_rt_write_png_rgba8(png, 0, 3, px8, &e) == BN_ERR_INVALID_ARG);
        bn_rt_context_destroy(ctx);
    }
}

int main(void)
{
    snprintf(tmp_dir, sizeof tmp_dir, "%s/test_runtime_gpu", BN_TEST_TMP_DIR);
    mkdir(BN_TEST_TMP_DIR, 0777);
    mkdir(tmp_dir, 0777);

    check_desc();
    bn_rt_context *ctx = gpu_test_context(BN_RT_BACKEND_OSMESA, "test_runtime_gpu");
    check_gl_table(ctx);
    check_loader(ctx);
    bn_rt_context_destroy(ctx);
    check_debug();
    check_readback();
    return bn_test_report("test_runtime_gpu");
}
