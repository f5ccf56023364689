/* rt_render.c: frames of an asset: the HDR pass (the static scene with core
 * glTF PBR and the VPL term, the dynamic metals with the fitted Fresnel and
 * the probe term of their glossy path, in the permutation each draw needs:
 * rt_render_program.c), the present pass (exposure, sRGB), debug views and
 * per-draw statistics. On-screen text: rt_text.c.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_brdf.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_glossy.h"
#include "bn/bn_math.h"
#include "bn/bn_reflect.h"
#include "bn/bn_vpl.h"
#include "bn/bn_timer.h"
#include "rt_asset.h"
#include "rt_render.h"

/* A light as surface_lights.glsl reads it (std430: four vec4). */
typedef struct rt_gpu_light {
    float position_range[4];
    float direction_type[4];
    float color[4];
    float cone[4];
} rt_gpu_light;

/* ---- >>renderer ---- */

bn_result bn_rt_frames_create(bn_rt_context *ctx, const bn_rt_frames_desc *desc, bn_rt_frames **out,
                                bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_frames_create: out is NULL");
    *out = NULL;
    if (!ctx)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_frames_create: no context");
    bn_rt_frames *r = calloc(1, sizeof *r);
    if (!r)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    r->ctx = ctx;
    r->gl = bn_rt_gl(ctx);
    if (desc) {
        r->log = desc->log;
        r->log_user = desc->log_user;
    }
    const bn_gl *gl = r->gl;
    /* Seamless cube filtering: the probe layout is GL's, and linear
     * filtering near a face edge reads the neighbouring face
     * (tests/parity/test_cube_convention.c measures llvmpipe). */
    gl->Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
    gl->CreateVertexArrays(1, &r->vao_empty);
    bn_result res = rt_gl_check(gl, "renderer setup", err);
    if (res != BN_OK) {
        bn_rt_frames_destroy(r);
        return res;
    }
    *out = r;
    return BN_OK;
}

static void release_target(bn_rt_frames *r)
{
    const bn_gl *gl = r->gl;
    gl->DeleteFramebuffers(1, &r->fbo);
    gl->DeleteTextures(1, &r->color);
    gl->DeleteRenderbuffers(1, &r->depth);
    r->fbo = r->color = r->depth = 0;
    r->w = r->h = 0;
}

void bn_rt_frames_destroy(bn_rt_frames *r)
{
    if (!r)
        return;
    const bn_gl *gl = r->gl;
    for (int i = 0; i < r->prog_count; i++) {
        gl->DeleteProgram(r->progs[i].prog);
        free(r->progs[i].key);
        free(r->progs[i].name);
    }
    free(r->progs);
    release_target(r);
    gl->DeleteVertexArrays(1, &r->vao_empty);
    gl->DeleteBuffers(1, &r->lights_buf);
    gl->DeleteTextures(1, &r->font_tex);
    gl->DeleteTextures(1, &r->text_tex);
    if (r->queries && r->stats_cap)
        gl->DeleteQueries(r->stats_cap, r->queries);
    free(r->queries);
    free(r->stats);
    free(r->world);
    free(r->world_rest);
    free(r->weights);
    free(r->blend);
    free(r->draw_prog);
    free(r->plan);
    gl->DeleteTextures(1, &r->karis_tex);
    gl->DeleteBuffers(1, &r->vpl_stats_buf);
    free(r);
}

static bn_result ensure_target(bn_rt_frames *r, int w, int h, bn_error *err)
{
    if (r->fbo && r->w == w && r->h == h)
        return BN_OK;
    const bn_gl *gl = r->gl;
    release_target(r);
    gl->CreateTextures(GL_TEXTURE_2D, 1, &r->color);
    gl->TextureStorage2D(r->color, 1, GL_RGBA32F, w, h);
    gl->TextureParameteri(r->color, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl->TextureParameteri(r->color, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl->CreateRenderbuffers(1, &r->depth);
    gl->NamedRenderbufferStorage(r->depth, GL_DEPTH_COMPONENT24, w, h);
    gl->CreateFramebuffers(1, &r->fbo);
    gl->NamedFramebufferTexture(r->fbo, GL_COLOR_ATTACHMENT0, r->color, 0);
    gl->NamedFramebufferRenderbuffer(r->fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->depth);
    GLenum st = gl->CheckNamedFramebufferStatus(r->fbo, GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE) {
        release_target(r);
        return bn_error_set(err, BN_ERR_INTERNAL, "HDR target %d x %d: %s", w, h, rt_gl_enum_name(st));
    }
    r->w = w;
    r->h = h;
    return rt_gl_check(gl, "HDR target", err);
}

/* ---- >>frame ---- */

static bn_result resolve_frame(bn_rt_frames *r, const bn_rt_asset *a, const bn_rt_frame_desc *d, frame *f,
                               bn_error *err)
{
    if (!a || !a->gl)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "render: %s", a ? "the asset was loaded without a context" : "no asset");
    if (a->ctx != r->ctx)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "render: the asset belongs to another context");
    if (!d || !d->camera)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "render: no camera");
    memset(f, 0, sizeof *f);
    f->d = d;
    bn_rt_size(r->ctx, &f->w, &f->h);
    if (d->width > 0)
        f->w = d->width;
    if (d->height > 0)
        f->h = d->height;
    if (f->w > 16384 || f->h > 16384 || d->width < 0 || d->height < 0 || !(d->headlight >= 0.0))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "render: frame size %d x %d", d->width, d->height);
    if ((int)d->method < 0 || d->method >= BN_RT_METHOD_COUNT || (int)d->fresnel < 0 ||
        d->fresnel >= BN_RT_FRESNEL_COUNT || (int)d->debug < 0 || d->debug >= BN_RT_DEBUG_COUNT)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "render: method %d, fresnel %d, debug %d", (int)d->method,
                            (int)d->fresnel, (int)d->debug);
    if ((int)d->glossy < 0 || d->glossy >= BN_RT_GLOSSY_COUNT || (int)d->vpl < 0 || d->vpl >= BN_VPL_MODE_COUNT ||
        (int)d->vpl_static < 0 || d->vpl_static >= BN_VPL_MODE_COUNT ||
        !(d->cluster_face == 0 || d->cluster_face == 2 || d->cluster_face == 4 || d->cluster_face == 8 ||
          d->cluster_face == 16) ||
        d->cluster_mode < 0 || d->cluster_mode > BN_GLOSSY_UNLOCALIZED || d->vpl_count < 0 ||
        (int)d->search < 0 || d->search >= BN_RT_SEARCH_COUNT || (int)d->output < 0 || d->output >= BN_RT_OUTPUT_COUNT ||
        !(d->vpl_threshold >= 0.0 && d->vpl_threshold <= 1e30))
        return bn_error_set(err, BN_ERR_INVALID_ARG,
                            "render: glossy %d, cluster face %d (0, 2, 4, 8, 16), cluster mode %d, vpl %d, "
                            "vpl threshold %g, vpl count %d, search %d, output %d",
                            (int)d->glossy, d->cluster_face, d->cluster_mode, (int)d->vpl, d->vpl_threshold,
                            d->vpl_count, (int)d->search, (int)d->output);
    if (d->linear_steps < 0 || d->linear_steps > BN_REFLECT_MAX_LIN || d->linear_min < 0 ||
        d->linear_min > BN_REFLECT_MAX_LIN || d->secant_steps < BN_RT_SECANT_NONE ||
        d->secant_steps > BN_REFLECT_MAX_SECANT)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "render: linear %d (min %d), secant %d outside 0..%d, 0..%d",
                            d->linear_steps, d->linear_min, d->secant_steps, BN_REFLECT_MAX_LIN, BN_REFLECT_MAX_SECANT);
    f->method = d->method == BN_RT_METHOD_DEFAULT ? BN_RT_METHOD_LOCALIZED : d->method;
    f->fresnel = d->fresnel == BN_RT_FRESNEL_DEFAULT ? BN_RT_FRESNEL_FITTED : d->fresnel;
    f->debug = d->debug;
    f->linear = d->linear_steps > 0 ? d->linear_steps : BN_RT_DEFAULT_LINEAR;
    f->linear_min = d->linear_min > 0 ? (d->linear_min < f->linear ? d->linear_min : f->linear) : f->linear;
    f->secant = d->secant_steps == 0 ? BN_RT_DEFAULT_SECANT : (d->secant_steps < 0 ? 0 : d->secant_steps);
    f->options = d->search == BN_RT_SEARCH_2007 ? BN_REFLECT_OPT_2007 : 0;
    f->exposure = d->exposure > 0.0 ? d->exposure : 1.0;
    f->glossy = d->glossy == BN_RT_GLOSSY_DEFAULT ? BN_RT_GLOSSY_AUTO : d->glossy;
    f->cluster_face = d->cluster_face;
    f->cluster_mode = d->cluster_mode;
    f->vpl = d->vpl == BN_VPL_DEFAULT ? BN_RT_VPL_DYNAMIC_DEFAULT : d->vpl;
    f->vpl_static = d->vpl_static == BN_VPL_DEFAULT ? BN_RT_VPL_STATIC_DEFAULT : d->vpl_static;
    f->vpl_tau = (float)(d->vpl_threshold > 0.0 ? d->vpl_threshold : BN_VPL_TAU_RUNTIME);
    f->vpl_count = d->vpl_count;
    f->count_vpl = d->count_vpl != 0;
    double proj[16];
    bn_rt_camera_view_matrix(d->camera, f->view);
    bn_rt_camera_proj_matrix(d->camera, (double)f->w / (double)f->h, proj);
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += proj[k * 4 + row] * f->view[c * 4 + k];
            f->view_proj[c * 4 + row] = (float)s;
        }
    for (int k = 0; k < 3; k++)
        f->camera[k] = (float)d->camera->position[k];
    return BN_OK;
}

static bn_result upload_lights(bn_rt_frames *r, const bn_rt_asset *a, const frame *f, int *count, bn_error *err)
{
    const bn_gl *gl = r->gl;
    size_t n = 0;
    for (int k = 0; k < a->order_count; k++) {
        const rt_node *nd = &a->nodes[a->order[k]];
        n += nd->light >= 0 && nd->light < a->light_count;
    }
    int head = f->d->headlight > 0.0;
    n += (size_t)head;
    rt_gpu_light *L = calloc(n ? n : 1, sizeof *L);
    if (!L)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    size_t i = 0;
    for (int k = 0; k < a->order_count; k++) {
        int ni = a->order[k];
        const rt_node *nd = &a->nodes[ni];
        if (nd->light < 0 || nd->light >= a->light_count)
            continue;
        const rt_light *l = &a->lights[nd->light];
        const double *w = r->world + (size_t)ni * 16;
        /* KHR_lights_punctual: at the node's origin, pointing down its -Z */
        bn_vec3d dir = bn_norm3d(bn_v3d(-w[8], -w[9], -w[10]));
        rt_gpu_light *g = &L[i++];
        g->position_range[0] = (float)w[12];
        g->position_range[1] = (float)w[13];
        g->position_range[2] = (float)w[14];
        g->position_range[3] = l->range;
        g->direction_type[0] = (float)dir.x;
        g->direction_type[1] = (float)dir.y;
        g->direction_type[2] = (float)dir.z;
        g->direction_type[3] = l->type == BN_LIGHT_SPOT ? 1.0f : (l->type == BN_LIGHT_DIRECTIONAL ? 2.0f : 0.0f);
        for (int c = 0; c < 3; c++)
            g->color[c] = l->color[c] * l->intensity;
        g->cone[0] = cosf(l->outer);
        g->cone[1] = cosf(l->inner);
    }
    if (head) { /* along the view: lights whatever the camera sees */
        rt_gpu_light *g = &L[i++];
        bn_vec3d dir = bn_norm3d(bn_v3d(f->d->camera->forward[0], f->d->camera->forward[1], f->d->camera->forward[2]));
        g->direction_type[0] = (float)dir.x;
        g->direction_type[1] = (float)dir.y;
        g->direction_type[2] = (float)dir.z;
        g->direction_type[3] = 2.0f;
        for (int c = 0; c < 3; c++)
            g->color[c] = (float)f->d->headlight;
    }
    size_t want = n ? n : 1;
    if (!r->lights_buf || r->lights_cap < want) {
        gl->DeleteBuffers(1, &r->lights_buf);
        gl->CreateBuffers(1, &r->lights_buf);
        gl->NamedBufferStorage(r->lights_buf, (GLsizeiptr)(want * sizeof *L), NULL, GL_DYNAMIC_STORAGE_BIT);
        r->lights_cap = want;
    }
    gl->NamedBufferSubData(r->lights_buf, 0, (GLsizeiptr)(want * sizeof *L), L);
    free(L);
    gl->BindBufferBase(GL_SHADER_STORAGE_BUFFER, B_LIGHTS, r->lights_buf);
    *count = (int)n;
    return BN_OK;
}

static void bind_tex(const bn_gl *gl, GLuint unit, const rt_texref *t)
{
    if (!t->tex)
        return;
    gl->BindTextureUnit(unit, t->tex);
    gl->BindSampler(unit, t->sampler);
}

/* The slot of a texture's set in the primitive (-1: the primitive lacks it). */
static int uv_slot(const rt_prim *P, const rt_texref *t) { return t->tex ? rt_prim_uv_slot(P, t->uv) : -1; }

static void set_material(const bn_gl *gl, const rt_program *p, const rt_material *m, const rt_prim *P)
{
    if (p->loc[U_BASE_COLOR] >= 0)
        gl->Uniform4f(p->loc[U_BASE_COLOR], m->base_color[0], m->base_color[1], m->base_color[2], m->base_color[3]);
    set1f(gl, p->loc[U_METALLIC], m->metallic);
    set1f(gl, p->loc[U_ROUGHNESS], m->roughness);
    set3(gl, p->loc[U_EMISSIVE], m->emissive);
    set1f(gl, p->loc[U_NORMAL_SCALE], m->normal_tex.scale);
    set1f(gl, p->loc[U_OCCLUSION_STRENGTH], m->occlusion_tex.scale);
    set1f(gl, p->loc[U_ALPHA_CUTOFF], m->alpha_cutoff);
    set1i(gl, p->loc[U_UV_BASE], uv_slot(P, &m->base_tex));
    set1i(gl, p->loc[U_UV_MR], uv_slot(P, &m->mr_tex));
    set1i(gl, p->loc[U_UV_NORMAL], uv_slot(P, &m->normal_tex));
    set1i(gl, p->loc[U_UV_OCCLUSION], uv_slot(P, &m->occlusion_tex));
    set1i(gl, p->loc[U_UV_EMISSIVE], uv_slot(P, &m->emissive_tex));
    if (p->loc[U_UV_XFORM] >= 0) { /* surface_material.glsl's order: base, mr, normal, occlusion, emissive */
        const rt_texref *t[5] = {&m->base_tex, &m->mr_tex, &m->normal_tex, &m->occlusion_tex, &m->emissive_tex};
        float x[30];
        for (int k = 0; k < 5; k++)
            memcpy(x + 6 * k, t[k]->xform, 6 * sizeof(float));
        gl->Uniform3fv(p->loc[U_UV_XFORM], 10, x);
    }
    bind_tex(gl, T_BASE, &m->base_tex);
    bind_tex(gl, T_MR, &m->mr_tex);
    bind_tex(gl, T_NORMAL, &m->normal_tex);
    bind_tex(gl, T_OCCLUSION, &m->occlusion_tex);
    bind_tex(gl, T_EMISSIVE, &m->emissive_tex);
}

static void set_metal(const bn_gl *gl, const rt_program *p, const rt_material *m, const rt_probe *pr, const frame *f,
                      const rt_plan *pl, GLuint karis)
{
    set3(gl, p->loc[U_F0], m->f0);
    set3(gl, p->loc[U_FA], m->a);
    set3(gl, p->loc[U_FALPHA], m->alpha);
    set3(gl, p->loc[U_FTINT], m->tint);
    set3(gl, p->loc[U_FT], m->t);
    set3(gl, p->loc[U_IOR], m->ior);
    set3(gl, p->loc[U_EXTINCTION], m->extinction);
    set1i(gl, p->loc[U_LUT_SIZE], m->lut_size);
    if (m->lut_tex)
        gl->BindTextureUnit(T_LUT, m->lut_tex);
    set3(gl, p->loc[U_PROBE_POSITION], pr->position);
    set1f(gl, p->loc[U_PROBE_FAR], pr->far_distance);
    set1i(gl, p->loc[U_PROBE_SIZE], pr->size);
    set1i(gl, p->loc[U_PROBE_LEVELS], pr->levels);
    set3(gl, p->loc[U_BOX_MIN], pr->box_min);
    set3(gl, p->loc[U_BOX_MAX], pr->box_max);
    set1i(gl, p->loc[U_SPECULAR_LEVELS], pr->specular_levels);
    gl->BindTextureUnit(T_RADIANCE, pr->radiance);
    gl->BindSampler(T_RADIANCE, 0);
    gl->BindTextureUnit(T_DISTANCE, pr->distance);
    gl->BindSampler(T_DISTANCE, 0);
    if (pr->specular) {
        gl->BindTextureUnit(T_SPECULAR, pr->specular);
        gl->BindSampler(T_SPECULAR, 0);
        gl->BindTextureUnit(T_SPECULAR_ROUGHNESS, pr->specular_roughness);
        gl->BindSampler(T_SPECULAR_ROUGHNESS, 0);
    }
    int lin = f->linear, lin_min = f->linear_min, sec = f->secant;
    if (f->method == BN_RT_METHOD_REFERENCE) {
        lin = RT_REFERENCE_PER_TEXEL * pr->size;
        lin = lin < BN_REFLECT_MAX_LIN ? lin : BN_REFLECT_MAX_LIN;
        lin_min = lin;
        sec = RT_REFERENCE_SECANT;
    }
    set1i(gl, p->loc[U_LINEAR_MIN], lin_min);
    set1i(gl, p->loc[U_LINEAR_MAX], lin);
    set1i(gl, p->loc[U_SECANT_STEPS], sec);
    set1i(gl, p->loc[U_SEARCH_OPTIONS], f->options);
    /* the most reads a lookup makes: linear samples, secant reads, the
     * classical distance, the radiance, the roughness re-read (the
     * prefiltered path: two chain levels instead of the re-read); the
     * clusters: radiance and distance of every texel of the level */
    bn_rt_method meth = rt_draw_method(pr, f->method);
    float reads = meth == BN_RT_METHOD_LOCALIZED ? (float)(lin + sec + 3) : 2.0f;
    if (pl->define_path == BN_RT_PATH_PREFILTERED)
        reads += 1.0f;
    if (pl->define_path == BN_RT_PATH_CLUSTERS)
        reads = (float)(12 * pl->face * pl->face);
    set1f(gl, p->loc[U_DEBUG_MAX_READS], reads);
    if (pl->define_path == BN_RT_PATH_CLUSTERS) {
        set1i(gl, p->loc[U_CLUSTER_LOD], pl->lod);
        set1i(gl, p->loc[U_CLUSTER_MODE], f->cluster_mode);
        gl->BindTextureUnit(T_RADIANCE_LAYERS, pr->radiance_layers);
        gl->BindSampler(T_RADIANCE_LAYERS, 0);
        gl->BindTextureUnit(T_DISTANCE_LAYERS, pr->distance_layers);
        gl->BindSampler(T_DISTANCE_LAYERS, 0);
    }
    if (pl->define_path == BN_RT_PATH_PREFILTERED) {
        set1i(gl, p->loc[U_DFG_SIZE], BN_GLOSSY_DFG_SIZE);
        gl->BindTextureUnit(T_DFG, pl->dfg);
        gl->BindSampler(T_DFG, 0);
        if (karis) {
            gl->BindTextureUnit(T_KARIS, karis);
            gl->BindSampler(T_KARIS, 0);
        }
    }
}

/* The VPL material's metal-lobe Fresnel (bn_vpl_material.fresnel, f0, fa,
 * fb) of a draw: core Schlick from the base colour for the static scene;
 * for a metal lit on every lobe, its model under the frame's Fresnel mode
 * (a LUT, which bn_vpl does not take: the exact conductor when the material
 * has n, k, else Schlick from F0). A diffuse-only term needs none. */
static void set_vpl(const bn_gl *gl, const rt_program *p, const bn_rt_asset *a, const rt_draw *dr, const rt_plan *pl,
                    const frame *f)
{
    const rt_material *m = rt_asset_material(a, dr->material);
    int count = f->vpl_count > 0 && f->vpl_count < a->vpls.count ? f->vpl_count : a->vpls.count;
    set1i(gl, p->loc[U_VPL_COUNT], count);
    set1f(gl, p->loc[U_VPL_CLAMP], a->vpls.clamp_dist);
    set1f(gl, p->loc[U_VPL_TAU], f->vpl_tau);
    int fr = BN_VPL_FRESNEL_CORE;
    float zero[3] = {0, 0, 0};
    const float *f0 = zero, *fa = zero, *fb = zero;
    if (dr->kind == BN_RT_DRAW_METAL && !pl->diffuse_only) {
        bn_fresnel_kind k = rt_draw_fresnel(m, f->fresnel);
        if (k == BN_FRESNEL_LUT)
            k = m->nk_valid ? BN_FRESNEL_CONDUCTOR : BN_FRESNEL_SCHLICK;
        f0 = m->f0;
        switch (k) {
        case BN_FRESNEL_SCHLICK: fr = BN_VPL_FRESNEL_SCHLICK; break;
        case BN_FRESNEL_LAZANYI: fr = BN_VPL_FRESNEL_LAZANYI, fa = m->a, fb = m->alpha; break;
        case BN_FRESNEL_F82_TINT: fr = BN_VPL_FRESNEL_F82TINT, fa = m->tint; break;
        case BN_FRESNEL_RATIONAL: fr = BN_VPL_FRESNEL_RATIONAL, fa = m->t, fb = m->a; break;
        default: fr = BN_VPL_FRESNEL_CONDUCTOR, f0 = m->ior, fa = m->extinction; break;
        }
    }
    set1i(gl, p->loc[U_VPL_FRESNEL], fr);
    set3(gl, p->loc[U_VPL_F0], f0);
    set3(gl, p->loc[U_VPL_FA], fa);
    set3(gl, p->loc[U_VPL_FB], fb);
}

/* The probe whose impostor gives a non-metal draw's VPL visibility: the one
 * whose influence box holds the draw's world bounds centre, else the one
 * whose reference point is nearest to it; -1 when no probe loaded. */
static int visibility_probe(const bn_rt_asset *a, const double x[3])
{
    int best = -1, inside = 0;
    double bd = INFINITY;
    for (int i = 0; i < a->probe_count; i++) {
        const rt_probe *p = &a->probes[i];
        if (!p->loaded)
            continue;
        int in = p->has_box;
        for (int k = 0; k < 3 && in; k++)
            in = x[k] >= p->box_min[k] && x[k] <= p->box_max[k];
        double d = 0.0;
        for (int k = 0; k < 3; k++)
            d += (x[k] - p->position[k]) * (x[k] - p->position[k]);
        if ((in && !inside) || (in == inside && d < bd)) {
            best = i;
            bd = d;
            inside = in;
        }
    }
    return best;
}

/* 3 x 3 inverse transpose of the model matrix's upper left (for normals);
 * *neg = the determinant is negative (the winding flips). */
static void normal_matrix(const double *w, float out[9], int *neg)
{
    double a = w[0], b = w[4], c = w[8], d = w[1], e = w[5], f = w[9], g = w[2], h = w[6], i = w[10];
    double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
    double det = a * A + b * B + c * C;
    *neg = det < 0.0;
    double s = fabs(det) > 1e-300 ? 1.0 / det : 0.0;
    /* inverse transpose = the cofactor matrix C / det (M = [a b c; d e f;
     * g h i] by rows); stored column-major: out[col * 3 + row] = C[row][col] */
    out[0] = (float)(A * s);                  /* C00 */
    out[1] = (float)(-(b * i - c * h) * s);   /* C10 */
    out[2] = (float)((b * f - c * e) * s);    /* C20 */
    out[3] = (float)(B * s);                  /* C01 */
    out[4] = (float)((a * i - c * g) * s);    /* C11 */
    out[5] = (float)(-(a * f - c * d) * s);   /* C21 */
    out[6] = (float)(C * s);                  /* C02 */
    out[7] = (float)(-(a * h - b * g) * s);   /* C12 */
    out[8] = (float)((a * e - b * d) * s);    /* C22 */
}

static bn_result ensure_arrays(bn_rt_frames *r, const bn_rt_asset *a, bn_error *err)
{
    if (r->world_cap < a->node_count) {
        double *w = realloc(r->world, (size_t)(a->node_count ? a->node_count : 1) * 16 * sizeof *w);
        if (!w)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        r->world = w;
        double *wr = realloc(r->world_rest, (size_t)(a->node_count ? a->node_count : 1) * 16 * sizeof *wr);
        if (!wr)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        r->world_rest = wr;
        r->world_cap = a->node_count;
    }
    int nw = 1;
    for (int i = 0; i < a->node_count; i++)
        nw = a->nodes[i].weight_count > nw ? a->nodes[i].weight_count : nw;
    if (r->weights_cap < nw) {
        double *wt = realloc(r->weights, (size_t)nw * sizeof *wt);
        if (!wt)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        r->weights = wt;
        r->weights_cap = nw;
    }
    if (r->stats_cap < a->draw_count || !r->stats) {
        int cap = a->draw_count ? a->draw_count : 1;
        bn_rt_draw_stats *s = realloc(r->stats, (size_t)cap * sizeof *s);
        if (!s)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        r->stats = s;
        GLuint *q = calloc((size_t)cap, sizeof *q);
        if (!q)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        if (r->queries && r->stats_cap)
            r->gl->DeleteQueries(r->stats_cap, r->queries);
        free(r->queries);
        r->queries = q;
        r->gl->GenQueries(cap, r->queries);
        rt_blend_key *b = realloc(r->blend, (size_t)cap * sizeof *b);
        if (!b)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        r->blend = b;
        r->stats_cap = cap;
    }
    return BN_OK;
}

/* Blended draws far to near: the view z of their bounds' centres (negative
 * in front), computed once per frame into the keys; equal depths keep the
 * draw order (the index breaks ties), so the order does not depend on the
 * C library's sort. */
static double view_depth(const bn_rt_asset *a, const double *world, const double *v, int di)
{
    const rt_draw *d = &a->draws[di];
    const rt_prim *P = &a->prims[d->prim];
    double w[16];
    rt_draw_world(a, d, world, w);
    if (d->posed) { /* bind-pose bounds, at the node (or the skeleton root) */
        int n = a->nodes[d->node].skeleton_root >= 0 ? a->nodes[d->node].skeleton_root : d->node;
        memcpy(w, world + (size_t)n * 16, sizeof w);
    }
    double c[3] = {0.5 * (P->bmin[0] + P->bmax[0]), 0.5 * (P->bmin[1] + P->bmax[1]), 0.5 * (P->bmin[2] + P->bmax[2])};
    double p[3];
    for (int k = 0; k < 3; k++)
        p[k] = w[k] * c[0] + w[4 + k] * c[1] + w[8 + k] * c[2] + w[12 + k];
    return v[2] * p[0] + v[6] * p[1] + v[10] * p[2] + v[14];
}
static int cmp_far_first(const void *x, const void *y)
{
    const rt_blend_key *a = x, *b = y;
    if (a->depth < b->depth)
        return -1;
    if (a->depth > b->depth)
        return 1;
    return (a->draw > b->draw) - (a->draw < b->draw);
}

static bn_result draw_one(bn_rt_frames *r, const bn_rt_asset *a, int di, const frame *f, int *cur_prog,
                          bn_rt_draw_stats *st, bn_error *err)
{
    const bn_gl *gl = r->gl;
    const rt_draw *dr = &a->draws[di];
    const rt_prim *P = &a->prims[dr->prim];
    const rt_material *m = rt_asset_material(a, dr->material);
    int pi = r->draw_prog[di]; /* prepare() built it */
    const rt_program *p = &r->progs[pi];
    if (*cur_prog != pi) {
        gl->UseProgram(p->prog);
        *cur_prog = pi;
    }
    /* a skinned or morphed draw: posed now (a dynamic node at the frame's
     * time, a static one at the default pose), world-space vertices */
    double pmn[3] = {0, 0, 0}, pmx[3] = {0, 0, 0};
    if (dr->posed) {
        const rt_node *nd = &a->nodes[dr->node];
        const double *wp = nd->dynamic ? r->world : r->world_rest, *wt = NULL;
        if (nd->dynamic && nd->weight_count > 0) {
            rt_node_weights(a, dr->node, f->d->time, 1, r->weights);
            wt = r->weights;
        }
        bn_result pr = rt_pose_draw(a, dr, wp, wt, pmn, pmx, err);
        if (pr != BN_OK)
            return pr;
    }
    double w[16];
    rt_draw_world(a, dr, r->world, w);
    float model[16], nm[9];
    int neg;
    for (int k = 0; k < 16; k++)
        model[k] = (float)w[k];
    normal_matrix(w, nm, &neg);
    if (dr->posed && a->nodes[dr->node].skin < 0) { /* morphed only: posed with the node's matrix, whose mirroring flips the winding */
        float unused[9];
        normal_matrix(r->world + (size_t)dr->node * 16, unused, &neg);
    }
    if (p->loc[U_MODEL] >= 0)
        gl->UniformMatrix4fv(p->loc[U_MODEL], 1, GL_FALSE, model);
    if (p->loc[U_NORMAL_MATRIX] >= 0)
        gl->UniformMatrix3fv(p->loc[U_NORMAL_MATRIX], 1, GL_FALSE, nm);
    if (p->loc[U_VIEW_PROJ] >= 0)
        gl->UniformMatrix4fv(p->loc[U_VIEW_PROJ], 1, GL_FALSE, f->view_proj);
    set3(gl, p->loc[U_CAMERA], f->camera);
    set1f(gl, p->loc[U_DEBUG_GREY], RT_DEBUG_STATIC_GREY);
    set_material(gl, p, m, P);
    const rt_plan *pl = &r->plan[di];
    if (pl->probe_diffuse) {
        const rt_probe *pd = &a->probes[dr->probe];
        set1i(gl, p->loc[U_PROBE_LOD], pl->diffuse_lod);
        gl->BindTextureUnit(T_RADIANCE_LAYERS, pd->radiance_layers);
        gl->BindSampler(T_RADIANCE_LAYERS, 0);
    }
    if (dr->kind == BN_RT_DRAW_METAL)
        set_metal(gl, p, m, &a->probes[dr->probe], f, pl, r->karis_tex);
    int vprobe = -1;
    if (pl->vpl != BN_VPL_OFF) {
        set_vpl(gl, p, a, dr, pl, f);
        set1i(gl, p->loc[U_DRAW_INDEX], (int)(st - r->stats));
        if (dr->kind == BN_RT_DRAW_METAL) {
            vprobe = rt_vpl_tests(pl->vpl) ? dr->probe : -1;
        } else if (rt_vpl_tests(pl->vpl)) {
            /* the probe nearest to the draw now (dynamic draws move) */
            double x[3];
            if (dr->posed) {
                for (int k = 0; k < 3; k++)
                    x[k] = 0.5 * (pmn[k] + pmx[k]);
            } else {
                double c[3] = {0.5 * (P->bmin[0] + P->bmax[0]), 0.5 * (P->bmin[1] + P->bmax[1]),
                               0.5 * (P->bmin[2] + P->bmax[2])};
                for (int k = 0; k < 3; k++)
                    x[k] = w[k] * c[0] + w[4 + k] * c[1] + w[8 + k] * c[2] + w[12 + k];
            }
            vprobe = visibility_probe(a, x);
            const rt_probe *vp = &a->probes[vprobe];
            set3(gl, p->loc[U_PROBE_POSITION], vp->position);
            set1f(gl, p->loc[U_PROBE_FAR], vp->far_distance);
            gl->BindTextureUnit(T_DISTANCE, vp->distance);
            gl->BindSampler(T_DISTANCE, 0);
        }
    }
    if (m->double_sided)
        gl->Disable(GL_CULL_FACE);
    else
        gl->Enable(GL_CULL_FACE);
    gl->FrontFace(neg ? GL_CW : GL_CCW);
    int q = f->d->count_samples;
    if (q)
        gl->BeginQuery(GL_SAMPLES_PASSED, r->queries[st - r->stats]);
    gl->BindVertexArray(P->vao);
    gl->DrawElements(GL_TRIANGLES, P->index_count, GL_UNSIGNED_INT, NULL);
    if (q)
        gl->EndQuery(GL_SAMPLES_PASSED);
    st->node = dr->node;
    st->mesh = P->mesh;
    st->primitive = P->index;
    st->material = dr->material;
    st->kind = dr->kind;
    st->triangles = P->triangles;
    st->program = pi;
    st->samples = -1;
    st->path = pl->path;
    st->cluster_face = pl->path == BN_RT_PATH_CLUSTERS ? pl->face : 0;
    st->vpl = pl->vpl;
    st->vpl_diffuse_only = pl->diffuse_only;
    st->vpl_probe = vprobe;
    st->vpl_active = st->vpl_tested = st->vpl_cut = -1;
    return BN_OK;
}

static bn_result light_count_uniforms(bn_rt_frames *r, int n)
{
    /* u_light_count is set per program before its first draw of the frame */
    const bn_gl *gl = r->gl;
    for (int i = 0; i < r->prog_count; i++)
        if (r->progs[i].loc[U_LIGHT_COUNT] >= 0) {
            gl->UseProgram(r->progs[i].prog);
            gl->Uniform1i(r->progs[i].loc[U_LIGHT_COUNT], n);
        }
    return BN_OK;
}

static bn_result present(bn_rt_frames *r, const frame *f, bn_error *err)
{
    const bn_gl *gl = r->gl;
    rt_defines d;
    rt_defines_init(&d);
    int pi;
    bn_result res = rt_frames_get_program(r, "fullscreen.vert", "present.frag", &d, &pi, err);
    if (res != BN_OK)
        return res;
    const rt_program *p = &r->progs[pi];
    gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl->Viewport(0, 0, f->w, f->h);
    gl->Disable(GL_DEPTH_TEST);
    gl->Disable(GL_CULL_FACE);
    gl->Disable(GL_BLEND);
    gl->UseProgram(p->prog);
    /* debug quantities (reflectance, heat maps) are shown as they are;
     * radiance (the frame, the reflection view) gets the exposure */
    int radiance = f->debug == BN_RT_DEBUG_NONE || f->debug == BN_RT_DEBUG_REFLECTION;
    set1f(gl, p->loc[U_EXPOSURE], radiance ? (float)f->exposure : 1.0f);
    gl->BindTextureUnit(T_HDR, r->color);
    gl->BindSampler(T_HDR, 0);
    gl->BindVertexArray(r->vao_empty);
    gl->DrawArrays(GL_TRIANGLES, 0, 3);
    gl->BindVertexArray(0);
    gl->UseProgram(0);
    return rt_gl_check(gl, "present", err);
}

/* Karis' F0 scale and bias (bn_ggx_dfg_table) for the dielectric lobe of
 * prefiltered metals, made on first use. */
static bn_result karis_table(bn_rt_frames *r, bn_error *err)
{
    if (r->karis_tex)
        return BN_OK;
    enum { N = BN_GLOSSY_DFG_SIZE };
    float *t = malloc(sizeof(float) * 2 * N * N);
    if (!t)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    bn_ggx_dfg_table(N, BN_GGX_DFG_SAMPLES, t);
    const bn_gl *gl = r->gl;
    gl->CreateTextures(GL_TEXTURE_2D, 1, &r->karis_tex);
    gl->TextureStorage2D(r->karis_tex, 1, GL_RG32F, N, N);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl->TextureSubImage2D(r->karis_tex, 0, 0, 0, N, N, GL_RG, GL_FLOAT, t);
    gl->TextureParameteri(r->karis_tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl->TextureParameteri(r->karis_tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    free(t);
    return rt_gl_check(gl, "Karis table", err);
}

static bn_result prepare(bn_rt_frames *r, const bn_rt_asset *a, const frame *f, bn_error *err)
{
    int key[8] = {(int)f->method, (int)f->fresnel, (int)f->debug, (int)f->glossy, f->cluster_face, (int)f->vpl,
                  (int)f->vpl_static, f->count_vpl};
    if (r->cache_valid && r->cache_asset == a->serial && memcmp(key, r->cache_key, sizeof key) == 0)
        return BN_OK;
    r->cache_valid = 0;
    size_t n = (size_t)(a->draw_count ? a->draw_count : 1);
    int *dp = realloc(r->draw_prog, n * sizeof *dp);
    if (!dp)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    r->draw_prog = dp;
    rt_plan *pl = realloc(r->plan, n * sizeof *pl);
    if (!pl)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    r->plan = pl;
    for (int k = 0; k < a->draw_count; k++) {
        const rt_draw *dr = &a->draws[k];
        rt_draw_plan(a, dr, f, &r->plan[k]);
        bn_result res = BN_OK;
        if (r->plan[k].define_path == BN_RT_PATH_PREFILTERED && dr->kind == BN_RT_DRAW_METAL) {
            res = rt_asset_material_dfg(a, dr->material, (int)f->fresnel, &r->plan[k].dfg, err);
            if (res == BN_OK && r->plan[k].dielectric)
                res = karis_table(r, err);
        }
        if (res == BN_OK)
            res = rt_draw_program(r, a, dr, &r->plan[k], f, &r->draw_prog[k], err);
        if (res != BN_OK)
            return res;
    }
    r->cache_asset = a->serial;
    memcpy(r->cache_key, key, sizeof key);
    r->cache_valid = 1;
    return BN_OK;
}

bn_result bn_rt_frames_prepare(bn_rt_frames *r, const bn_rt_asset *a, const bn_rt_frame_desc *desc, bn_error *err)
{
    if (!r)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_frames_prepare: no renderer");
    frame f;
    bn_result res = resolve_frame(r, a, desc, &f, err);
    return res == BN_OK ? prepare(r, a, &f, err) : res;
}

bn_result bn_rt_render_frame(bn_rt_frames *r, const bn_rt_asset *a, const bn_rt_frame_desc *desc,
                             bn_rt_frame_stats *stats, bn_error *err)
{
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (!r)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_render_frame: no renderer");
    double t0 = bn_time_now();
    frame f;
    bn_result res = resolve_frame(r, a, desc, &f, err);
    if (res == BN_OK)
        res = ensure_target(r, f.w, f.h, err);
    if (res == BN_OK)
        res = ensure_arrays(r, a, err);
    if (res != BN_OK)
        return res;
    const bn_gl *gl = r->gl;
    res = rt_gl_check(gl, "render: a GL error was pending", err);
    if (res != BN_OK)
        return res;
    r->built = 0;
    rt_asset_world(a, desc->time, r->world);
    if (a->posed_draws > 0)
        rt_asset_world_rest(a, r->world_rest);
    /* every program the frame needs exists before the first draw, so that
     * the light count reaches each of them */
    res = prepare(r, a, &f, err);
    int nlights = 0;
    if (res == BN_OK)
        res = upload_lights(r, a, &f, &nlights, err);
    if (res != BN_OK)
        return res;
    light_count_uniforms(r, nlights);
    if (a->vpls.count > 0) {
        gl->BindBufferBase(GL_SHADER_STORAGE_BUFFER, B_VPL_POSITION, a->vpls.position);
        gl->BindBufferBase(GL_SHADER_STORAGE_BUFFER, B_VPL_NORMAL, a->vpls.normal);
        gl->BindBufferBase(GL_SHADER_STORAGE_BUFFER, B_VPL_FLUX, a->vpls.flux);
    }
    if (f.count_vpl) {
        int want = a->draw_count ? a->draw_count : 1;
        if (r->vpl_stats_cap < want) {
            gl->DeleteBuffers(1, &r->vpl_stats_buf);
            gl->CreateBuffers(1, &r->vpl_stats_buf);
            gl->NamedBufferStorage(r->vpl_stats_buf, (GLsizeiptr)((size_t)want * RT_VPL_STAT_WORDS * sizeof(GLuint)), NULL,
                                   GL_DYNAMIC_STORAGE_BIT);
            r->vpl_stats_cap = want;
        }
        GLuint zero = 0;
        gl->ClearNamedBufferData(r->vpl_stats_buf, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
        gl->BindBufferBase(GL_SHADER_STORAGE_BUFFER, B_VPL_STATS, r->vpl_stats_buf);
    }

    gl->BindFramebuffer(GL_FRAMEBUFFER, r->fbo);
    gl->Viewport(0, 0, f.w, f.h);
    gl->ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl->DepthMask(GL_TRUE);
    float clear[4] = {(float)desc->clear[0], (float)desc->clear[1], (float)desc->clear[2], 1.0f};
    gl->ClearBufferfv(GL_COLOR, 0, clear);
    gl->ClearDepth(1.0);
    gl->Clear(GL_DEPTH_BUFFER_BIT);
    gl->Enable(GL_DEPTH_TEST);
    gl->DepthFunc(GL_LESS);
    gl->Disable(GL_BLEND);
    gl->Disable(GL_SCISSOR_TEST);
    gl->CullFace(GL_BACK);
    int cur = -1, nblend = 0, nstat = 0;
    for (int k = 0; k < a->draw_count; k++) {
        if (a->draws[k].blend) {
            r->blend[nblend].draw = k;
            r->blend[nblend++].depth = view_depth(a, r->world, f.view, k);
            continue;
        }
        res = draw_one(r, a, k, &f, &cur, &r->stats[nstat++], err);
        if (res != BN_OK)
            break;
    }
    if (res != BN_OK) {
        gl->BindVertexArray(0);
        gl->UseProgram(0);
        return res;
    }
    if (nblend > 0) {
        qsort(r->blend, (size_t)nblend, sizeof *r->blend, cmp_far_first);
        gl->Enable(GL_BLEND);
        gl->BlendEquation(GL_FUNC_ADD);
        gl->BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        gl->DepthMask(GL_FALSE);
        for (int k = 0; k < nblend && res == BN_OK; k++)
            res = draw_one(r, a, r->blend[k].draw, &f, &cur, &r->stats[nstat++], err);
        gl->DepthMask(GL_TRUE);
        gl->Disable(GL_BLEND);
    }
    gl->BindVertexArray(0);
    gl->UseProgram(0);
    gl->FrontFace(GL_CCW);
    if (res == BN_OK)
        res = rt_gl_check(gl, "render", err);
    if (res == BN_OK && desc->count_samples)
        for (int k = 0; k < nstat; k++) {
            GLuint64 v = 0;
            gl->GetQueryObjectui64v(r->queries[k], GL_QUERY_RESULT, &v);
            r->stats[k].samples = (long long)v;
        }
    if (res == BN_OK && f.count_vpl && nstat > 0) {
        GLuint *c = malloc((size_t)nstat * RT_VPL_STAT_WORDS * sizeof *c);
        if (!c)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        gl->MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
        gl->GetNamedBufferSubData(r->vpl_stats_buf, 0, (GLsizeiptr)((size_t)nstat * RT_VPL_STAT_WORDS * sizeof *c),
                                  c);
        for (int k = 0; k < nstat; k++)
            if (r->stats[k].vpl != BN_VPL_OFF) {
                const GLuint *w = c + (size_t)RT_VPL_STAT_WORDS * (size_t)k;
                r->stats[k].vpl_active = (long long)w[0] + ((long long)w[1] << 32);
                r->stats[k].vpl_tested = (long long)w[2] + ((long long)w[3] << 32);
                r->stats[k].vpl_cut = (long long)w[4] + ((long long)w[5] << 32);
            }
        free(c);
        res = rt_gl_check(gl, "VPL counters", err);
    }
    if (res == BN_OK && desc->output != BN_RT_OUTPUT_HDR)
        res = present(r, &f, err);
    if (res != BN_OK)
        return res;
    if (stats) {
        stats->draws = nstat;
        for (int k = 0; k < nstat; k++) {
            stats->triangles += r->stats[k].triangles;
            stats->draws_static += r->stats[k].kind == BN_RT_DRAW_STATIC;
            stats->draws_metal += r->stats[k].kind == BN_RT_DRAW_METAL;
            stats->draws_fallback += r->stats[k].kind == BN_RT_DRAW_FALLBACK;
        }
        stats->programs_built = r->built;
        stats->draw = r->stats;
        stats->cpu_ms = (bn_time_now() - t0) * 1e3;
    }
    return BN_OK;
}

bn_result bn_rt_frame_read_rgba32f(bn_rt_frames *r, float *out, int *w, int *h, bn_error *err)
{
    if (!r || !r->fbo)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "read frame: no frame rendered yet");
    if (w)
        *w = r->w;
    if (h)
        *h = r->h;
    if (!out)
        return BN_OK;
    const bn_gl *gl = r->gl;
    GLint prev = 0;
    gl->GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &prev);
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo);
    gl->ReadBuffer(GL_COLOR_ATTACHMENT0);
    bn_result res = bn_rt_read_pixels_rgba32f(r->ctx, 0, 0, r->w, r->h, out, err);
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, (GLuint)prev);
    return res;
}
