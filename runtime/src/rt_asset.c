/* rt_asset.c: a glTF 2.0 asset (bn_gltf) -> the runtime's asset: the load
 * in its stages (rt_asset_load.h: the scene graph and animations in
 * rt_asset_scene.c, meshes in rt_asset_mesh.c, materials, their textures and
 * E_F tables in rt_asset_material.c, the BURNISH_metals root, probes and the
 * VPL set in rt_asset_probe.c), the loader's shared helpers (warnings, the
 * extension's parse context, accessors), freeing, and the asset's queries.
 *
 * Normative: spec/BURNISH_metals/README.md (#probe-images, #distance,
 * #shading-a-metal, #glossy-reflections, #dynamic-nodes-and-probe-assignment,
 * #virtualLights, #fallback-rules);
 * glTF 2.0 (Appendix C for the animation splines).
 *
 * The library never prints: every fallback is one call of desc->warn. The
 * document is freed once the GPU holds what the renderer needs.
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "bn/bn_ext.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_gltf.h"
#include "bn/bn_json.h"
#include "bn/bn_validate.h"
#include "rt_asset.h"
#include "rt_asset_load.h"

/* ---- names ---- */

const char *bn_rt_warning_name(bn_rt_warning w)
{
    switch (w) {
    case BN_RT_WARN_NONE: return "none";
    case BN_RT_WARN_NO_EXTENSION: return "no-extension";
    case BN_RT_WARN_EXTENSION_VERSION: return "extension-version";
    case BN_RT_WARN_EXTENSION_INVALID: return "extension-invalid";
    case BN_RT_WARN_MATERIAL: return "material";
    case BN_RT_WARN_PROBE: return "probe";
    case BN_RT_WARN_NO_PROBE: return "no-probe";
    case BN_RT_WARN_UNSUPPORTED: return "unsupported";
    case BN_RT_WARN_GLTF: return "gltf";
    case BN_RT_WARN_VPL: return "vpl";
    default: return "?";
    }
}

/* ---- >>loader ---- */

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
void rt_load_warn(rt_loader *L, bn_rt_warning code, const char *fmt, ...)
{
    if (!L->desc->warn)
        return;
    char msg[BN_ERROR_MSG_MAX + 256];
    int n = snprintf(msg, sizeof msg, "%s: ", L->file);
    va_list ap;
    va_start(ap, fmt);
    if (n > 0 && (size_t)n < sizeof msg)
        vsnprintf(msg + n, sizeof msg - (size_t)n, fmt, ap);
    va_end(ap);
    L->desc->warn(L->desc->warn_user, code, msg);
}

static void gltf_warn(void *user, const char *message)
{
    rt_loader *L = user;
    rt_load_warn(L, BN_RT_WARN_GLTF, "%s", message);
}

char *rt_dup_str(const char *s)
{
    size_t n = s ? strlen(s) : 0;
    char *d = malloc(n + 1);
    if (d) {
        if (n)
            memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

static void keep_first(char **slot, const bn_diag *d)
{
    if (*slot)
        return;
    char line[BN_ERROR_MSG_MAX];
    snprintf(line, sizeof line, "%s (%s at %s)", d->message, bn_diag_code(d->id), d->pointer[0] ? d->pointer : "/");
    *slot = rt_dup_str(line);
}

/* Each error diagnostic goes to the object its pointer names. */
static void on_diag(void *user, const bn_diag *d)
{
    rt_loader *L = user;
    if (bn_diag_severity(d->id) != BN_SEV_ERROR)
        return;
    size_t i = 0;
    int used = 0;
    if (sscanf(d->pointer, "/materials/%zu/%n", &i, &used) == 1 && used > 0 && i < L->v->material_count)
        keep_first(&L->diag_material[i], d);
    else if ((used = 0, sscanf(d->pointer, "/nodes/%zu/%n", &i, &used) == 1) && used > 0 && i < L->v->node_count)
        keep_first(&L->diag_node[i], d);
    else
        keep_first(&L->diag_root, d);
}

bn_result rt_load_ext(rt_loader *L, bn_error *err)
{
    L->diag_material = calloc(L->v->material_count ? L->v->material_count : 1, sizeof *L->diag_material);
    L->diag_node = calloc(L->v->node_count ? L->v->node_count : 1, sizeof *L->diag_node);
    if (!L->diag_material || !L->diag_node)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    bn_ext_parse_ctx pc;
    memset(&pc, 0, sizeof pc);
    pc.emit = on_diag;
    pc.user = L;
    return bn_ext_read(L->v, &pc, &L->ext, err);
}

void rt_load_ext_free(rt_loader *L)
{
    for (size_t i = 0; L->diag_material && i < L->v->material_count; i++)
        free(L->diag_material[i]);
    for (size_t i = 0; L->diag_node && i < L->v->node_count; i++)
        free(L->diag_node[i]);
    free(L->diag_material);
    free(L->diag_node);
    free(L->diag_root);
    bn_ext_doc_free(L->ext);
}

/* ---- >>accessors ---- */

/* count * comps floats of an accessor, checked for its type. */
bn_result rt_load_floats(rt_loader *L, int acc, int comps, float **out, size_t *count, bn_error *err)
{
    *out = NULL;
    *count = 0;
    if (acc < 0 || (size_t)acc >= L->v->accessor_count)
        return bn_error_set(err, BN_ERR_INVALID, "%s: accessor %d does not exist", L->file, acc);
    const bn_gltf_accessor *ac = &L->v->accessors[acc];
    if (ac->components != comps)
        return bn_error_set(err, BN_ERR_INVALID, "%s: accessor %d has %d components, %d expected", L->file, acc,
                            ac->components, comps);
    size_t n;
    if (!bn_size_mul(ac->count, (size_t)comps, &n) || n > ((size_t)1 << 31))
        return bn_error_set(err, BN_ERR_INVALID, "%s: accessor %d is too large", L->file, acc);
    float *f = malloc((n ? n : 1) * sizeof *f);
    if (!f)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    bn_result r = bn_gltf_accessor_read_float(L->doc, acc, f, n, err);
    if (r != BN_OK) {
        free(f);
        return r;
    }
    for (size_t i = 0; i < n; i++)
        if (!isfinite(f[i])) {
            free(f);
            return bn_error_set(err, BN_ERR_INVALID, "%s: accessor %d holds a non-finite value", L->file, acc);
        }
    *out = f;
    *count = ac->count;
    return BN_OK;
}

/* One line for each extensionsUsed entry the runtime does not honour in
 * full: how it approximates it (bn_gltf_extension_note), or that it is not
 * known. */
static void known_extensions(rt_loader *L)
{
    const bn_gltf_view *v = L->v;
    for (size_t i = 0; i < v->extensions_used_count; i++) {
        const char *name = v->extensions_used[i];
        if (strcmp(name, BN_EXT_NAME) == 0)
            continue;
        bn_gltf_ext_support s = bn_gltf_extension_support(name);
        const char *note = bn_gltf_extension_note(name);
        if (s == BN_GLTF_EXT_APPROXIMATED || s == BN_GLTF_EXT_FALLBACK_ONLY)
            rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "extension %s is approximated: %s", name,
                         note && note[0] ? note : "the core glTF fallback is drawn");
        else if (s == BN_GLTF_EXT_UNKNOWN)
            rt_load_warn(L, BN_RT_WARN_UNSUPPORTED, "extension %s is not known: ignored", name);
    }
}

/* ---- >>public ---- */

bn_result bn_rt_asset_load(bn_rt_context *ctx, const bn_rt_asset_desc *desc, bn_rt_asset **out, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_asset_load: out is NULL");
    *out = NULL;
    if (!desc || !desc->path || !desc->path[0])
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_rt_asset_load: no path");
    bn_rt_asset *a = calloc(1, sizeof *a);
    if (!a)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    static unsigned long serials; /* assets are loaded on the context's thread */
    a->serial = ++serials;
    a->ctx = ctx;
    a->gl = ctx ? bn_rt_gl(ctx) : NULL;
    a->path = rt_dup_str(desc->path);
    rt_loader L;
    memset(&L, 0, sizeof L);
    L.a = a;
    L.desc = desc;
    L.file = desc->path;
    bn_result r = a->path ? BN_OK : bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    if (r == BN_OK) {
        bn_gltf_load_options opt;
        memset(&opt, 0, sizeof opt);
        opt.allow_outside_uris = desc->allow_outside_uris;
        opt.max_memory = desc->max_memory;
        opt.warn = gltf_warn;
        opt.warn_user = &L;
        /* only a file that `burnish validate` passes is loaded (docs/conventions.md §4) */
        bn_validate_options vo = {.allow_outside_uris = desc->allow_outside_uris, .core_only = desc->fallback,
                                  .max_memory = desc->max_memory};
        r = bn_validate_gate(desc->path, &vo, err);
        if (r == BN_OK)
            r = bn_gltf_load(desc->path, &opt, &L.doc, err);
    }
    if (r == BN_OK) {
        L.v = bn_gltf_get_view(L.doc);
        L.image_tex = calloc(2 * (L.v->image_count ? L.v->image_count : 1), sizeof *L.image_tex);
        L.tex_warned = calloc(L.v->texture_count ? L.v->texture_count : 1, 1);
        L.skinned_mesh = calloc(L.v->mesh_count ? L.v->mesh_count : 1, 1);
        if (!L.image_tex || !L.tex_warned || !L.skinned_mesh)
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    if (r == BN_OK) {
        known_extensions(&L);
        r = rt_load_root(&L, err);
    }
    if (r == BN_OK)
        r = rt_load_samplers(&L, err);
    if (r == BN_OK)
        r = rt_load_materials(&L, err);
    if (r == BN_OK)
        r = rt_load_nodes(&L, err);
    if (r == BN_OK)
        r = rt_load_meshes(&L, err);
    if (r == BN_OK)
        r = rt_load_lights_cameras(&L, err);
    if (r == BN_OK)
        r = rt_load_vpls(&L, err);
    if (r == BN_OK)
        r = rt_load_draws(&L, err);
    if (r == BN_OK)
        r = rt_load_dfg(&L, err);
    if (r == BN_OK && !a->info.has_extension)
        rt_load_warn(&L, BN_RT_WARN_NO_EXTENSION, "no BURNISH_metals: every mesh renders with core glTF PBR");
    if (r == BN_OK) {
        double mn[3], mx[3];
        if (rt_asset_scene_bounds(a, 0.0, mn, mx)) {
            for (int c = 0; c < 3; c++) {
                a->info.bounds_min[c] = mn[c];
                a->info.bounds_max[c] = mx[c];
            }
        }
    }
    free(L.image_tex);
    free(L.tex_warned);
    free(L.skinned_mesh);
    rt_load_ext_free(&L);
    /* posed draws read the document every frame (bn_gltf_pose_primitive) */
    if (r == BN_OK && a->posed_draws > 0)
        a->doc = L.doc;
    else
        bn_gltf_free(L.doc);
    if (r != BN_OK) {
        bn_rt_asset_free(a);
        return r;
    }
    *out = a;
    return BN_OK;
}

void bn_rt_asset_free(bn_rt_asset *a)
{
    if (!a)
        return;
    const bn_gl *gl = a->gl;
    if (gl) {
        for (int i = 0; i < a->prim_count; i++) {
            gl->DeleteVertexArrays(1, &a->prims[i].vao);
            gl->DeleteBuffers(1, &a->prims[i].vbo);
            gl->DeleteBuffers(1, &a->prims[i].ebo);
        }
        if (a->texture_count)
            gl->DeleteTextures(a->texture_count, a->textures);
        if (a->sampler_count)
            gl->DeleteSamplers(a->sampler_count, a->samplers);
        for (int i = 0; i < a->material_count; i++) {
            gl->DeleteTextures(1, &a->materials[i].lut_tex);
            gl->DeleteTextures(3, a->materials[i].dfg_tex);
        }
        gl->DeleteTextures(3, a->default_material.dfg_tex);
        for (int i = 0; i < a->probe_count; i++) {
            rt_probe *p = &a->probes[i];
            GLuint t[6] = {p->radiance_layers, p->distance_layers, p->radiance, p->distance, p->specular,
                           p->specular_roughness};
            gl->DeleteTextures(6, t);
        }
        GLuint vb[3] = {a->vpls.position, a->vpls.normal, a->vpls.flux};
        gl->DeleteBuffers(3, vb);
    }
    for (int i = 0; a->prims && i < a->prim_count; i++)
        free(a->prims[i].src);
    for (int i = 0; a->nodes && i < a->node_count; i++) {
        free(a->nodes[i].name);
        free(a->nodes[i].inst);
        free(a->nodes[i].inst_probe);
        free(a->nodes[i].weights);
    }
    for (int i = 0; i < a->wchannel_count; i++) {
        free(a->wchannels[i].times);
        free(a->wchannels[i].values);
    }
    free(a->wchannels);
    bn_gltf_free(a->doc);
    for (int i = 0; i < a->material_count; i++) {
        free(a->materials[i].name);
        free(a->materials[i].lut_values);
    }
    free(a->default_material.name);
    for (int i = 0; a->probes && i < a->probe_count; i++)
        free(a->probes[i].name);
    for (int i = 0; i < a->channel_count; i++) {
        free(a->channels[i].times);
        free(a->channels[i].values);
    }
    free(a->nodes);
    free(a->order);
    free(a->meshes);
    free(a->prims);
    free(a->materials);
    free(a->probes);
    free(a->lights);
    free(a->cameras);
    free(a->channels);
    free(a->node_chan);
    free(a->node_wchan);
    free(a->draws);
    free(a->textures);
    free(a->samplers);
    free(a->path);
    free(a);
}

void bn_rt_asset_get_info(const bn_rt_asset *a, bn_rt_asset_info *info)
{
    if (!info)
        return;
    if (!a) {
        memset(info, 0, sizeof *info);
        return;
    }
    *info = a->info;
}

int bn_rt_asset_find_node(const bn_rt_asset *a, const char *name)
{
    for (int i = 0; a && name && i < a->node_count; i++)
        if (strcmp(a->nodes[i].name, name) == 0)
            return i;
    return -1;
}

const char *bn_rt_asset_node_name(const bn_rt_asset *a, int node)
{
    return a && node >= 0 && node < a->node_count ? a->nodes[node].name : NULL;
}

const char *bn_rt_asset_material_name(const bn_rt_asset *a, int material)
{
    if (!a)
        return NULL;
    return material >= 0 && material < a->material_count ? a->materials[material].name : a->default_material.name;
}

int bn_rt_asset_first_metal_node(const bn_rt_asset *a)
{
    int best = -1;
    for (int k = 0; a && k < a->draw_count; k++)
        if (a->draws[k].kind == BN_RT_DRAW_METAL && (best < 0 || a->draws[k].node < best))
            best = a->draws[k].node;
    return best;
}

const char *bn_rt_asset_material_fresnel(const bn_rt_asset *a, int material)
{
    if (!a || material < 0 || material >= a->material_count || !a->materials[material].metal)
        return NULL;
    return bn_fresnel_kind_name(a->materials[material].kind);
}
