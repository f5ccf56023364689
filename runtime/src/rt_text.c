/* rt_text.c: on-screen text: an 8 x 8 bitmap font (rt_font.c) drawn into
 * the default framebuffer by text.frag, one line per draw (scissored), the
 * line's character codes in a texture row.
 */
#include <string.h>

#include "rt_font.h"
#include "rt_render.h"

enum { RT_TEXT_MAX = 256 };

/* ---- >>text ---- */

static bn_result text_textures(bn_rt_frames *r, bn_error *err)
{
    const bn_gl *gl = r->gl;
    if (!r->font_tex) {
        /* texel (row, code): width 8 (rows), height 128 (codes; < 32 blank) */
        unsigned char data[128 * 8];
        memset(data, 0, sizeof data);
        for (int c = 0; c < RT_FONT_COUNT; c++)
            memcpy(data + (size_t)(RT_FONT_FIRST + c) * 8, rt_font_glyphs[c], 8);
        gl->CreateTextures(GL_TEXTURE_2D, 1, &r->font_tex);
        gl->TextureStorage2D(r->font_tex, 1, GL_R8UI, 8, 128);
        gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        gl->TextureSubImage2D(r->font_tex, 0, 0, 0, 8, 128, GL_RED_INTEGER, GL_UNSIGNED_BYTE, data);
        gl->TextureParameteri(r->font_tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl->TextureParameteri(r->font_tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        gl->CreateTextures(GL_TEXTURE_2D, 1, &r->text_tex);
        gl->TextureStorage2D(r->text_tex, 1, GL_R8UI, RT_TEXT_MAX, 1);
        gl->TextureParameteri(r->text_tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl->TextureParameteri(r->text_tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    return rt_gl_check(gl, "text textures", err);
}

bn_result bn_rt_draw_text(bn_rt_frames *r, int x, int y, int scale, const char *text, bn_error *err)
{
    if (!r || !text)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_draw_text: no renderer or text");
    const bn_gl *gl = r->gl;
    bn_result res = text_textures(r, err);
    rt_defines d;
    rt_defines_init(&d);
    int pi;
    if (res == BN_OK)
        res = rt_frames_get_program(r, "fullscreen.vert", "text.frag", &d, &pi, err);
    if (res != BN_OK)
        return res;
    int W = r->w, H = r->h;
    if (W <= 0 || H <= 0)
        bn_rt_size(r->ctx, &W, &H);
    scale = scale < 1 ? 1 : (scale > 16 ? 16 : scale);
    const rt_program *p = &r->progs[pi];
    gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl->Viewport(0, 0, W, H);
    gl->Disable(GL_DEPTH_TEST);
    gl->Disable(GL_CULL_FACE);
    gl->Enable(GL_BLEND);
    gl->BlendEquation(GL_FUNC_ADD);
    gl->BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl->Enable(GL_SCISSOR_TEST);
    gl->UseProgram(p->prog);
    gl->BindTextureUnit(T_FONT, r->font_tex);
    gl->BindSampler(T_FONT, 0);
    gl->BindTextureUnit(T_TEXT, r->text_tex);
    gl->BindSampler(T_TEXT, 0);
    gl->BindVertexArray(r->vao_empty);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    int line = 0, g = 8 * scale, pad = scale;
    const char *s = text;
    while (*s) {
        size_t n = strcspn(s, "\n");
        unsigned char codes[RT_TEXT_MAX];
        int len = (int)(n < RT_TEXT_MAX ? n : RT_TEXT_MAX);
        for (int i = 0; i < len; i++) {
            int c = (unsigned char)s[i];
            if (c >= 'a' && c <= 'z')
                c -= 'a' - 'A';
            codes[i] = (unsigned char)(c >= 32 && c < 127 ? c : '?');
        }
        if (len > 0) {
            int oy = H - y - (line + 1) * (g + 2 * pad) + pad;
            gl->TextureSubImage2D(r->text_tex, 0, 0, 0, len, 1, GL_RED_INTEGER, GL_UNSIGNED_BYTE, codes);
            if (p->loc[U_ORIGIN] >= 0)
                gl->Uniform2i(p->loc[U_ORIGIN], x, oy);
            set1i(gl, p->loc[U_SCALE], scale);
            set1i(gl, p->loc[U_LENGTH], len);
            gl->Scissor(x - pad, oy - pad, len * g + 2 * pad, g + 2 * pad);
            gl->DrawArrays(GL_TRIANGLES, 0, 3);
        }
        line++;
        s += n;
        if (*s == '\n')
            s++;
    }
    gl->BindVertexArray(0);
    gl->UseProgram(0);
    gl->Disable(GL_SCISSOR_TEST);
    gl->Disable(GL_BLEND);
    return rt_gl_check(gl, "text", err);
}
