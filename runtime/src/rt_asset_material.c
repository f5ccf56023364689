/* rt_asset_material.c: the asset's materials: core PBR factors and
 * textures (base colour and emissive as sRGB, the others linear; glTF
 * samplers as GL sampler objects), the BURNISH_metals material blocks
 * (bn_ext_parse_material; a lut model's table as a 1D texture), the Fresnel
 * model a material evaluates under a frame's Fresnel mode, and the E_F
 * tables of the prefiltered path (bn_glossy).
 *
 * Normative: spec/BURNISH_metals/README.md#shading-a-metal,
 * #glossy-reflections, #fallback-rules.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_brdf.h"
#include "bn/bn_cubemap.h"
#include "bn/bn_ext.h"
#include "bn/bn_glossy.h"
#include "bn/bn_gltf.h"
#include "bn/bn_json.h"
#include "bn/bn_math.h"
#include "rt_asset.h"
#include "rt_asset_load.h"

enum { RT_TEX_MAX = 16384 };

const rt_material *rt_asset_material(const bn_rt_asset *a, int material)
{
    return material >= 0 && material < a->material_count ? &a->materials[material] : &a->default_material;
}

/* ---- >>textures ---- */

static bn_result push_texture(rt_loader *L, GLuint tex, bn_error *err)
{
    bn_rt_asset *a = L->a;
    if (a->texture_count == a->texture_cap) {
        int cap = a->texture_cap ? 2 * a->texture_cap : 16;
        GLuint *t = realloc(a->textures, (size_t)cap * sizeof *t);
        if (!t)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
        a->textures = t;
        a->texture_cap = cap;
    }
    a->textures[a->texture_count++] = tex;
    return BN_OK;
}

static int mip_levels(int w, int h) { return bn_cube_mip_levels(w > h ? w : h); }

/* The GL texture of glTF texture `ti` (its image) in sRGB or linear form;
 * 0 (with a warning) when it cannot be used. */
static GLuint image_texture(rt_loader *L, int ti, int srgb, const char *role, int material, bn_error *err,
                            bn_result *r)
{
    const bn_gltf_view *v = L->v;
    *r = BN_OK;
    if (ti < 0 || (size_t)ti >= v->texture_count)
        return 0;
    const bn_gltf_texture *tx = &v->textures[ti];
    int img = tx->source;
    /* each unusable texture is reported once (the first material that uses it) */
    int first = L->tex_warned && !L->tex_warned[ti];
    if (img < 0 || (size_t)img >= v->image_count) {
        if (first && tx->image_extension && tx->image_extension[0])
            rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "texture %d: %s image without a fallback: the material's factor is used",
                         ti, tx->image_extension);
        else if (first)
            rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "texture %d has no image: the material's factor is used (material %d, %s)",
                         ti, material, role);
        if (L->tex_warned)
            L->tex_warned[ti] = 1;
        return 0;
    }
    const bn_gltf_image *im = &v->images[img];
    if (!im->rgba8 || im->width < 1 || im->height < 1 || im->width > RT_TEX_MAX || im->height > RT_TEX_MAX) {
        if (first)
            rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "texture %d: image %d (%s) is not decoded: the material's factor is used (material %d, %s)",
                         ti, img, im->uri && im->uri[0] ? im->uri : "embedded", material, role);
        if (L->tex_warned)
            L->tex_warned[ti] = 1;
        return 0;
    }
    GLuint *slot = &L->image_tex[2 * (size_t)img + (srgb ? 1 : 0)];
    if (*slot)
        return *slot;
    if (!L->a->gl)
        return *slot = 1; /* CPU only: a marker, never a GL name */
    const bn_gl *gl = L->a->gl;
    GLuint tex = 0;
    gl->CreateTextures(GL_TEXTURE_2D, 1, &tex);
    gl->TextureStorage2D(tex, mip_levels(im->width, im->height), srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, im->width,
                         im->height);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl->TextureSubImage2D(tex, 0, 0, 0, im->width, im->height, GL_RGBA, GL_UNSIGNED_BYTE, im->rgba8);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl->GenerateTextureMipmap(tex);
    *r = push_texture(L, tex, err);
    if (*r == BN_OK)
        *r = rt_gl_check(gl, "texture upload", err);
    *slot = tex;
    return tex;
}

static GLuint sampler_of(rt_loader *L, int ti)
{
    const bn_gltf_view *v = L->v;
    if (!L->a->gl || ti < 0 || (size_t)ti >= v->texture_count)
        return 0;
    int s = v->textures[ti].sampler;
    /* samplers[0 .. count-1] are the document's, samplers[count] the default */
    if (s < 0 || (size_t)s >= v->sampler_count)
        s = (int)v->sampler_count;
    return L->a->samplers ? L->a->samplers[s] : 0;
}

static GLint gl_filter(int f, int fallback)
{
    switch (f) {
    case GL_NEAREST: case GL_LINEAR: case GL_NEAREST_MIPMAP_NEAREST: case GL_LINEAR_MIPMAP_NEAREST:
    case GL_NEAREST_MIPMAP_LINEAR: case GL_LINEAR_MIPMAP_LINEAR: return f;
    default: return fallback;
    }
}

static GLint gl_wrap(int w)
{
    return w == GL_CLAMP_TO_EDGE || w == GL_MIRRORED_REPEAT ? w : GL_REPEAT;
}

bn_result rt_load_samplers(rt_loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    if (!a->gl)
        return BN_OK;
    const bn_gl *gl = a->gl;
    size_t n = L->v->sampler_count + 1;
    a->samplers = calloc(n, sizeof *a->samplers);
    if (!a->samplers)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    gl->CreateSamplers((GLsizei)n, a->samplers);
    a->sampler_count = (int)n;
    for (size_t i = 0; i < n; i++) {
        bn_gltf_sampler s = {0, 0, GL_REPEAT, GL_REPEAT};
        if (i < L->v->sampler_count)
            s = L->v->samplers[i];
        GLuint g = a->samplers[i];
        gl->SamplerParameteri(g, GL_TEXTURE_MAG_FILTER, s.mag_filter == GL_NEAREST ? GL_NEAREST : GL_LINEAR);
        gl->SamplerParameteri(g, GL_TEXTURE_MIN_FILTER, gl_filter(s.min_filter, GL_LINEAR_MIPMAP_LINEAR));
        gl->SamplerParameteri(g, GL_TEXTURE_WRAP_S, gl_wrap(s.wrap_s));
        gl->SamplerParameteri(g, GL_TEXTURE_WRAP_T, gl_wrap(s.wrap_t));
    }
    return rt_gl_check(gl, "samplers", err);
}

/* ---- >>materials ---- */

static void material_defaults(rt_material *m)
{
    memset(m, 0, sizeof *m);
    for (int i = 0; i < 4; i++)
        m->base_color[i] = 1.0f;
    m->metallic = 1.0f;
    m->roughness = 1.0f;
    m->alpha_cutoff = 0.5f;
    m->normal_tex.scale = 1.0f;
    m->occlusion_tex.scale = 1.0f;
    m->path_roughness = 1.0f;
    m->metallic_min = 1.0f;
}

static bn_result texref(rt_loader *L, const bn_gltf_texture_ref *t, int srgb, const char *role, int mi, rt_texref *out,
                        bn_error *err)
{
    memset(out, 0, sizeof *out);
    out->scale = (float)t->scale;
    out->xform[0] = out->xform[4] = 1.0f; /* identity */
    if (t->texture < 0)
        return BN_OK;
    if (t->texcoord < 0 || t->texcoord >= BN_GLTF_MAX_TEXCOORD) {
        rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "material %d: %s texture uses TEXCOORD_%d (0 to %d): ignored", mi, role,
                     t->texcoord, BN_GLTF_MAX_TEXCOORD - 1);
        return BN_OK;
    }
    if (t->has_transform) {
        int finite = 1;
        for (int k = 0; k < 6; k++)
            finite &= isfinite(t->uv_transform[k]);
        if (finite)
            for (int k = 0; k < 6; k++)
                out->xform[k] = (float)t->uv_transform[k];
        else
            rt_load_warn(L, BN_RT_WARN_GLTF, "material %d: %s texture: KHR_texture_transform is not finite: identity used",
                         mi, role);
    }
    bn_result r;
    out->tex = image_texture(L, t->texture, srgb, role, mi, err, &r);
    out->sampler = sampler_of(L, t->texture);
    out->uv = t->texcoord;
    return r;
}

/* The metallicRoughness texture's mean roughness (G) and least metallic
 * (B), times the factors: what a draw's plan needs of the per-texel values. */
static void texel_ranges(rt_loader *L, int ti, rt_material *m)
{
    const bn_gltf_image *im = &L->v->images[L->v->textures[ti].source];
    size_t n = (size_t)im->width * (size_t)im->height;
    double sum = 0.0;
    int bmin = 255;
    for (size_t i = 0; i < n; i++) {
        sum += im->rgba8[4 * i + 1];
        bmin = im->rgba8[4 * i + 2] < bmin ? im->rgba8[4 * i + 2] : bmin;
    }
    if (n > 0) {
        m->path_roughness = (float)(m->roughness * sum / (255.0 * (double)n));
        m->metallic_min = m->metallic * (float)bmin / 255.0f;
    }
}

static bn_result load_lut(rt_loader *L, int mi, int acc, rt_material *m, bn_error *err)
{
    float *f = NULL;
    size_t n = 0;
    bn_error e2 = {0};
    if (rt_load_floats(L, acc, 3, &f, &n, &e2) != BN_OK || n < BN_EXT_LUT_MIN || n > BN_EXT_LUT_MAX) {
        rt_load_warn(L, BN_RT_WARN_MATERIAL, "material %d (%s): the lut accessor %d is not 2 to 256 finite VEC3 values%s%s: core PBR",
              mi, m->name, acc, e2.msg[0] ? ": " : "", e2.msg);
        free(f);
        m->metal = 0;
        return BN_OK;
    }
    m->lut_size = (int)n;
    m->lut_values = f; /* kept for the E_F table (the material frees it) */
    if (L->a->gl) {
        const bn_gl *gl = L->a->gl;
        gl->CreateTextures(GL_TEXTURE_1D, 1, &m->lut_tex);
        gl->TextureStorage1D(m->lut_tex, 1, GL_RGB32F, (GLsizei)n);
        gl->TextureSubImage1D(m->lut_tex, 0, 0, (GLsizei)n, GL_RGB, GL_FLOAT, f);
        gl->TextureParameteri(m->lut_tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl->TextureParameteri(m->lut_tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    return L->a->gl ? rt_gl_check(L->a->gl, "lut upload", err) : BN_OK;
}

bn_result rt_load_materials(rt_loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    const bn_gltf_view *v = L->v;
    material_defaults(&a->default_material);
    a->default_material.name = rt_dup_str("(default)");
    /* glTF's default material is a rough white metal (base colour 1,
     * metallic 1, roughness 1): core glTF's metal Fresnel is Schlick from the
     * base colour, F0 = 1. A primitive without a material on a dynamic node
     * with a probe is drawn as that metal (rt_asset_scene.c), as the baker
     * and the reference treat it; it never has a BURNISH_metals block to
     * carry it. */
    a->default_material.kind = BN_FRESNEL_SCHLICK;
    for (int c = 0; c < 3; c++)
        a->default_material.f0[c] = 1.0f;
    a->materials = calloc(v->material_count ? v->material_count : 1, sizeof *a->materials);
    if (!a->materials || !a->default_material.name)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    a->material_count = (int)v->material_count;
    for (size_t i = 0; i < v->material_count; i++) {
        const bn_gltf_material *g = &v->materials[i];
        rt_material *m = &a->materials[i];
        material_defaults(m);
        m->name = rt_dup_str(g->name);
        if (!m->name)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
        for (int k = 0; k < 4; k++)
            m->base_color[k] = (float)g->base_color[k];
        m->metallic = (float)bn_clampd(g->metallic, 0.0, 1.0);
        m->roughness = (float)bn_clampd(g->roughness, 0.0, 1.0);
        for (int k = 0; k < 3; k++)
            m->emissive[k] = (float)(g->emissive[k] * g->emissive_strength);
        m->alpha_mode = (int)g->alpha_mode;
        m->alpha_cutoff = (float)g->alpha_cutoff;
        m->double_sided = g->double_sided;
        int mi = (int)i;
        bn_result r = texref(L, &g->base_color_texture, 1, "baseColor", mi, &m->base_tex, err);
        if (r == BN_OK)
            r = texref(L, &g->metallic_roughness_texture, 0, "metallicRoughness", mi, &m->mr_tex, err);
        m->path_roughness = m->roughness;
        m->metallic_min = m->metallic;
        if (r == BN_OK && m->mr_tex.tex)
            texel_ranges(L, g->metallic_roughness_texture.texture, m);
        if (r == BN_OK)
            r = texref(L, &g->normal_texture, 0, "normal", mi, &m->normal_tex, err);
        if (r == BN_OK)
            r = texref(L, &g->occlusion_texture, 0, "occlusion", mi, &m->occlusion_tex, err);
        if (r == BN_OK)
            r = texref(L, &g->emissive_texture, 1, "emissive", mi, &m->emissive_tex, err);
        if (r != BN_OK)
            return r;
        /* BURNISH_metals */
        const bn_ext_material *em = &L->ext->materials[i];
        int errors = L->ext->material_errors[i];
        int has = em->present || errors > 0; /* a member that is not an object is an error */
        if (has)
            a->info.has_extension = 1;
        if (has && L->ext_ok) {
            if (errors > 0 || em->fresnel.kind == BN_FRESNEL_INVALID) {
                rt_load_warn(L, BN_RT_WARN_MATERIAL, "material %zu (%s): BURNISH_metals is invalid: %s: core PBR", i, m->name,
                      L->diag_material[i] ? L->diag_material[i] : "the Fresnel model is unusable");
            } else {
                m->metal = 1;
                m->kind = em->fresnel.kind;
                double f0[3];
                bn_ext_material_f0(em, f0);
                for (int c = 0; c < 3; c++) {
                    m->f0[c] = (float)f0[c];
                    m->a[c] = (float)em->fresnel.a[c];
                    m->alpha[c] = (float)em->fresnel.alpha[c];
                    m->tint[c] = (float)em->fresnel.tint[c];
                    m->t[c] = (float)em->fresnel.t[c];
                    m->ior[c] = (float)em->ior[c];
                    m->extinction[c] = (float)em->extinction[c];
                }
                m->nk_valid = em->nk_valid;
                if (m->kind == BN_FRESNEL_LUT)
                    r = load_lut(L, mi, em->lut_accessor, m, err);
            }
        }
        if (r != BN_OK)
            return r;
        if (m->metal)
            a->info.metal_materials++;
    }
    a->info.materials = a->material_count;
    return BN_OK;
}

/* ---- >>E_F tables ---- */

void rt_material_fresnel_model(const rt_material *m, int fresnel_mode, bn_fresnel_model *out)
{
    memset(out, 0, sizeof *out);
    out->kind = m->kind;
    if (fresnel_mode == BN_RT_FRESNEL_SCHLICK)
        out->kind = BN_FRESNEL_SCHLICK;
    else if (fresnel_mode == BN_RT_FRESNEL_EXACT && m->nk_valid)
        out->kind = BN_FRESNEL_CONDUCTOR;
    for (int c = 0; c < 3; c++) {
        out->f0[c] = m->f0[c];
        out->a[c] = m->a[c];
        out->alpha[c] = m->alpha[c];
        out->tint[c] = m->tint[c];
        out->t[c] = m->t[c];
        out->n[c] = m->ior[c];
        out->k[c] = m->extinction[c];
    }
    if (out->kind == BN_FRESNEL_LUT) {
        int n = m->lut_size < BN_FRESNEL_LUT_SIZE ? m->lut_size : BN_FRESNEL_LUT_SIZE;
        out->lut_size = m->lut_values ? n : 0;
        for (int i = 0; i < out->lut_size; i++)
            for (int c = 0; c < 3; c++)
                out->lut[c][i] = m->lut_values[3 * i + c];
    }
}

bn_result rt_asset_material_dfg(const bn_rt_asset *ca, int material, int fresnel_mode, GLuint *tex, bn_error *err)
{
    bn_rt_asset *a = (bn_rt_asset *)(uintptr_t)ca; /* the tables are a cache of the asset */
    *tex = 0;
    if (!a->gl)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "E_F table: the asset has no GL context");
    rt_material *m = material >= 0 && material < a->material_count ? &a->materials[material] : &a->default_material;
    int slot = fresnel_mode >= BN_RT_FRESNEL_FITTED && fresnel_mode <= BN_RT_FRESNEL_SCHLICK
                   ? fresnel_mode - BN_RT_FRESNEL_FITTED
                   : 0;
    if (!m->dfg_tex[slot]) {
        bn_fresnel_model fm;
        rt_material_fresnel_model(m, slot + BN_RT_FRESNEL_FITTED, &fm);
        enum { N = BN_GLOSSY_DFG_SIZE };
        float *t = malloc(sizeof(float) * 3 * N * N);
        if (!t)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        bn_glossy_dfg_table(&fm, N, BN_GGX_DFG_SAMPLES, t);
        const bn_gl *gl = a->gl;
        gl->CreateTextures(GL_TEXTURE_2D, 1, &m->dfg_tex[slot]);
        gl->TextureStorage2D(m->dfg_tex[slot], 1, GL_RGB32F, N, N);
        gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        gl->TextureSubImage2D(m->dfg_tex[slot], 0, 0, 0, N, N, GL_RGB, GL_FLOAT, t);
        gl->TextureParameteri(m->dfg_tex[slot], GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl->TextureParameteri(m->dfg_tex[slot], GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        free(t);
        bn_result r = rt_gl_check(gl, "E_F table", err);
        if (r != BN_OK)
            return r;
    }
    *tex = m->dfg_tex[slot];
    return BN_OK;
}

/* The E_F tables of the materials whose draws take the prefiltered path by
 * the spec's rule (the fitted model): computed at load, so that the first
 * frame does not pay for them (about 0.1 s each, Release). Other modes and
 * forced paths compute theirs on first use. */
bn_result rt_load_dfg(rt_loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    if (!a->gl)
        return BN_OK;
    for (int k = 0; k < a->draw_count; k++) {
        const rt_draw *d = &a->draws[k];
        if (d->kind != BN_RT_DRAW_METAL)
            continue;
        const rt_material *m = rt_asset_material(a, d->material);
        if (bn_glossy_choose_path(m->path_roughness, a->probes[d->probe].specular != 0) != BN_GLOSSY_PATH_PREFILTERED)
            continue;
        GLuint t;
        bn_result r = rt_asset_material_dfg(a, d->material, BN_RT_FRESNEL_FITTED, &t, err);
        if (r != BN_OK)
            return r;
    }
    return BN_OK;
}
