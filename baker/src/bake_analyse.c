/* bake_analyse.c: stage 2. What each dynamic object and material needs, and
 * what is skipped (docs/design.md §1). Every decision is noted for the report.
 *
 * Metals: a material is a conductor when its metallicFactor is 1 (or --metal
 * names it) and, where it has a metallicRoughness texture, the texels its
 * primitives cover include metal ones (m = metallicFactor x texel.b >= 0.5;
 * bake_material.c, docs/methods.md §3.3.1). Its n, k
 * come, in this order, from --metal 'MATERIAL=Au' (a measured metal:
 * spectral truth), from an input BURNISH_metals block (its ior/extinction:
 * per-channel truth), or from its baseColor through Gulbrandsen's mapping with
 * the edge tint BN_GULBRANDSEN_DEFAULT_EDGE_TINT. The Fresnel written is the
 * cheapest model within --fresnel-error (bn_fresnel_fit_budget).
 *
 * Probes: a dynamic object gets a probe at its bounds' centre (or
 * --probe-at) when it covers conductor texels or has a non-emissive
 * dielectric surface (the runtime shades dynamic dielectrics with the
 * probe's diffuse irradiance). Face size (unless --probe-size): with metal,
 * the texel's angular size (pi/2)/N should not exceed the GGX lobe of its
 * smoothest metal texel, whose width is about alpha = roughness^2 radians:
 * N = next power of two of (pi/2) / max(alpha, 0.006), clamped to [16, 256]
 * (0.006 rad: 256 texels per face for mirrors). Without metal, the diffuse
 * lobe only: BAKE_DIFFUSE_PROBE_SIZE. The GGX chain is written when the
 * runtime's rule (bn_glossy_choose_path with a chain) gives its roughest metal
 * texel a path other than the mirror lookup (roughness >=
 * BN_GLOSSY_PREFILTERED_MIN_ROUGHNESS), or --specular 1. The VPL set is
 * written when a dynamic metal is rough (roughness >= BAKE_VPL_MIN_ROUGHNESS:
 * its VPL shading is visible) or --static-gi asks for static indirect light.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bake.h"
#include "bn/bn_checked.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_fresnel_fit.h"
#include "bn/bn_glossy.h"
#include "bn/bn_math.h"
#include "bn/bn_metals.h"
#include "bn/bn_spectrum.h"

/* The roughness from which a dynamic metal's VPL shading is visible, so that
 * the bake writes the VPL set (a baker choice: no runtime rule depends on it). */
#define BAKE_VPL_MIN_ROUGHNESS 0.3f

/* Level 0 of a probe whose object has no metal: the runtime reads the
 * diffuse irradiance from a level whose texels are no wider than half the
 * cosine lobe's half-width at half maximum (pi/3): (pi/2)/M <= pi/6, M >= 3,
 * so M = 4 (the clusters' level rule of docs/methods.md applied to the
 * cosine lobe). Level 0 is one level finer, so that the level read is a box
 * average of 2 x 2 rendered texels rather than the point-sampled one. */
#define BAKE_DIFFUSE_PROBE_SIZE 8

__attribute__((format(printf, 2, 3))) static void note(bake_ctx *c, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    char **n = bn_realloc_array(c->skipped, c->skipped_count + 1, sizeof *n);
    if (!n)
        return;
    c->skipped = n;
    size_t l = strlen(buf);
    c->skipped[c->skipped_count] = malloc(l + 1);
    if (c->skipped[c->skipped_count]) {
        memcpy(c->skipped[c->skipped_count], buf, l + 1);
        c->skipped_count++;
    }
    bake_log(c, 1, "analyse: %s", buf);
}

/* A warning: a log line (shown without -v) and the report's "warnings" and "notes". */
__attribute__((format(printf, 2, 3))) static void warn(bake_ctx *c, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    char **n = bn_realloc_array(c->warnings, c->warning_count + 1, sizeof *n);
    if (n) {
        c->warnings = n;
        size_t l = strlen(buf);
        if ((c->warnings[c->warning_count] = malloc(l + 1))) {
            memcpy(c->warnings[c->warning_count], buf, l + 1);
            c->warning_count++;
        }
    }
    bake_log(c, 0, "warning: %s", buf);
    note(c, "warning: %s", buf);
}

/* Textures whose image is in a format burnish does not decode (an image
 * extension: KHR_texture_basisu, EXT_texture_webp, ...) and that have no
 * core fallback image: the baker reads the factor instead, per material. */
static void image_fallbacks(bake_ctx *c)
{
    const bn_gltf_view *v = c->level.view;
    for (size_t mi = 0; mi < v->material_count; mi++) {
        const bn_gltf_material *g = &v->materials[mi];
        const struct {
            const bn_gltf_texture_ref *ref;
            const char *slot, *factor;
        } slots[3] = {{&g->base_color_texture, "baseColorTexture", "baseColorFactor"},
                      {&g->metallic_roughness_texture, "metallicRoughnessTexture", "metallicFactor and roughnessFactor"},
                      {&g->emissive_texture, "emissiveTexture", "emissiveFactor"}};
        for (int k = 0; k < 3; k++) {
            int ti = slots[k].ref->texture;
            if (ti < 0 || (size_t)ti >= v->texture_count)
                continue;
            const bn_gltf_texture *t = &v->textures[ti];
            if (t->source >= 0 || !t->image_extension || !t->image_extension[0])
                continue;
            warn(c, "material %zu \"%s\": its %s (texture %d) is %s with no fallback image: the bake uses the %s",
                 mi, g->name, slots[k].slot, ti, t->image_extension, slots[k].factor);
        }
    }
}

/* --metal 'MATERIAL=Au': MATERIAL is a material name or index. */
const char *bake_assigned_metal(const bake_ctx *c, int mi)
{
    const char *name = c->level.view->materials[mi].name;
    for (size_t i = 0; i < c->desc->metal_count; i++) {
        const char *a = c->desc->metal[i], *eq = strrchr(a, '=');
        if (!eq)
            continue;
        size_t kl = (size_t)(eq - a);
        char idx[16];
        snprintf(idx, sizeof idx, "%d", mi);
        if ((strlen(name) == kl && strncmp(a, name, kl) == 0) || (strlen(idx) == kl && strncmp(a, idx, kl) == 0))
            return eq + 1;
    }
    return NULL;
}

/* The ior/extinction of the input's BURNISH_metals block of material mi,
 * when it is valid. A "lut" model's values live in an accessor the baker
 * does not read: such a block's n, k are not taken (the base colour is). */
static int input_nk(const bake_ctx *c, size_t mi, double n[3], double k[3])
{
    const bn_ext_doc *x = c->level.ext;
    if (!x || mi >= x->material_count)
        return 0;
    const bn_ext_material *m = &x->materials[mi];
    if (!m->present || !m->nk_valid || x->material_errors[mi] || m->fresnel.kind == BN_FRESNEL_LUT)
        return 0;
    memcpy(n, m->ior, sizeof m->ior);
    memcpy(k, m->extinction, sizeof m->extinction);
    return 1;
}

static bn_result analyse_metals(bake_ctx *c, bn_error *err)
{
    const bn_gltf_view *v = c->level.view;
    bn_spectral_rgb rgb;
    bn_metal metals[BN_METAL_COUNT];
    int have_data = 0;
    for (size_t mi = 0; mi < v->material_count; mi++) {
        const bn_gltf_material *g = &v->materials[mi];
        const char *sym = bake_assigned_metal(c, (int)mi);
        const bake_texels *tx = &c->material_texels[mi];
        if (!c->material_metal[mi]) {
            if (g->metallic == 1.0 && tx->textured)
                note(c, "material %zu \"%s\": not a conductor: metallicFactor 1, but every metallicRoughnessTexture texel %s has m < %.1f (largest %.2f)",
                     mi, g->name, tx->samples ? "its primitives cover" : "of its image", BAKE_METAL_MIN_METALLIC,
                     tx->max_metallic);
            continue;
        }
        bake_metal *nm = bn_realloc_array(c->metals, c->metal_count + 1, sizeof *nm);
        if (!nm)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        c->metals = nm;
        bake_metal *m = &c->metals[c->metal_count];
        memset(m, 0, sizeof *m);
        m->gltf_index = (int)mi;
        bn_fresnel_truth truth;
        bn_result r;
        double n[3], k[3];
        if (sym) {
            int idx = bn_metal_find(sym);
            if (idx < 0)
                return bn_error_set(err, BN_ERR_INVALID_ARG, "--metal: \"%s\" is not one of the 16 measured metals (burnish metals lists them)", sym);
            if (!have_data) {
                if (!c->desc->data_dir)
                    return bn_error_set(err, BN_ERR_INVALID_ARG, "--metal needs the data directory");
                if ((r = bn_spectral_rgb_load_dir(c->desc->data_dir, &rgb, err)) != BN_OK)
                    return r;
                if ((r = bn_metals_load_all(c->desc->data_dir, metals, err)) != BN_OK) {
                    bn_spectral_rgb_free(&rgb);
                    return r;
                }
                have_data = 1;
            }
            if ((r = bn_fresnel_truth_spectral(&metals[idx], &rgb, BN_FRESNEL_DEFAULT_SAMPLES, &truth, err)) != BN_OK)
                goto fail;
            snprintf(m->metal, sizeof m->metal, "%s", sym);
            m->source = 0;
        } else {
            if (input_nk(c, mi, n, k)) {
                m->source = 1;
            } else {
                double bc[3] = {g->base_color[0], g->base_color[1], g->base_color[2]};
                bn_fresnel_nk_from_base_color(bc, BN_GULBRANDSEN_DEFAULT_EDGE_TINT, n, k);
                m->source = 2;
            }
            if ((r = bn_fresnel_truth_nk(n, k, BN_FRESNEL_DEFAULT_SAMPLES, &truth, err)) != BN_OK)
                goto fail;
        }
        bn_fresnel_error fe;
        int met;
        bn_fresnel_fit_budget(&truth, c->desc->fresnel_error, &m->ext.fresnel, &fe, &met);
        bn_fresnel_model eff;
        if (m->source == 0) {
            bn_fresnel_fit(&truth, BN_FIT_CONDUCTOR, &eff);
            memcpy(m->ext.ior, eff.n, sizeof eff.n);
            memcpy(m->ext.extinction, eff.k, sizeof eff.k);
        } else {
            memcpy(m->ext.ior, n, sizeof n);
            memcpy(m->ext.extinction, k, sizeof k);
        }
        m->ext.present = 1;
        m->ext.nk_valid = 1;
        m->ext.max_error = fe.max_all;
        m->ext.lut_accessor = -1;
        snprintf(m->ext.metal, sizeof m->ext.metal, "%s", m->metal);
        for (int ch = 0; ch < 3; ch++)
            m->fallback_f0[ch] = truth.f0[ch] < 0 ? 0 : (truth.f0[ch] > 1 ? 1 : truth.f0[ch]);
        static const char *src[3] = {"--metal", "its BURNISH_metals ior/extinction", "its baseColor (Gulbrandsen, edge tint 0.8)"};
        char texels[160] = "";
        if (tx->textured && !sym && tx->samples)
            snprintf(texels, sizeof texels, "; metal in %.0f%% of the metallicRoughnessTexture samples its primitives cover, roughness %.2f..%.2f",
                     100.0 * (double)tx->metal_samples / (double)tx->samples, tx->min_roughness, tx->max_roughness);
        note(c, "material %zu \"%s\": conductor from %s%s%s; Fresnel %s, max error %.4f%s%s", mi, g->name, src[m->source],
             sym ? " " : "", sym ? sym : "", bn_fresnel_kind_name(m->ext.fresnel.kind), fe.max_all,
             met ? "" : " (over the --fresnel-error budget: the most accurate model is kept)", texels);
        bn_fresnel_truth_free(&truth);
        c->metal_count++;
        continue;
    fail:
        if (have_data) {
            bn_metals_free_all(metals);
            bn_spectral_rgb_free(&rgb);
        }
        return r;
    }
    if (have_data) {
        bn_metals_free_all(metals);
        bn_spectral_rgb_free(&rgb);
    }
    c->stats->metal_materials = c->metal_count;
    return BN_OK;
}

static int next_pow2(double x)
{
    int n = 1;
    while (n < x && n < (1 << 20))
        n <<= 1;
    return n;
}

/* --probe-at 'NODE=x,y,z' for a dynamic object (by node name or index). */
static int probe_at(const bake_ctx *c, const bake_dynamic *d, double p[3])
{
    for (size_t i = 0; i < c->desc->probe_at_count; i++) {
        const char *a = c->desc->probe_at[i], *eq = strchr(a, '=');
        if (!eq)
            continue;
        size_t kl = (size_t)(eq - a);
        char idx[16];
        snprintf(idx, sizeof idx, "%d", d->node);
        const char *name = c->level.view->nodes[d->node].name;
        if (!((strlen(name) == kl && strncmp(a, name, kl) == 0) || (strlen(idx) == kl && strncmp(a, idx, kl) == 0)))
            continue;
        double x, y, z;
        char tail;
        if (sscanf(eq + 1, "%lf,%lf,%lf%c", &x, &y, &z, &tail) == 3 && isfinite(x) && isfinite(y) && isfinite(z)) {
            p[0] = x, p[1] = y, p[2] = z;
            return 1;
        }
    }
    return 0;
}

bn_result bake_analyse(bake_ctx *c, bn_error *err)
{
    image_fallbacks(c);
    bn_result r = analyse_metals(c, err);
    if (r != BN_OK)
        return r;
    if (c->dynamic_count == 0)
        note(c, "no dynamic objects: no probes are baked (mark nodes with {\"dynamic\": true}, animate them, or use --dynamic)");
    int rough_receivers = 0;
    for (size_t i = 0; i < c->dynamic_count; i++) {
        bake_dynamic *d = &c->dynamic[i];
        if (!isfinite(d->bounds_min[0]) || !isfinite(d->bounds_max[0])) {
            snprintf(d->reason, sizeof d->reason, "no geometry: no probe");
            note(c, "dynamic object \"%s\" (node %d): %s", d->name, d->node, d->reason);
            continue;
        }
        if (d->metal_materials == 0 && d->diffuse_surfaces == 0) {
            d->need_probe = 0;
            snprintf(d->reason, sizeof d->reason, "no metal and no non-emissive surface: no probe");
            note(c, "dynamic object \"%s\" (node %d): %s", d->name, d->node, d->reason);
            continue;
        }
        d->need_probe = 1;
        if (!probe_at(c, d, d->probe_position))
            for (int k = 0; k < 3; k++)
                d->probe_position[k] = 0.5 * (d->bounds_min[k] + d->bounds_max[k]);
        int size;
        if (d->metal_materials > 0) {
            double alpha = (double)d->min_roughness * d->min_roughness;
            size = next_pow2((BN_PI / 2.0) / fmax(alpha, 0.006));
            size = size < 16 ? 16 : (size > 256 ? 256 : size);
        } else {
            size = BAKE_DIFFUSE_PROBE_SIZE;
        }
        if (c->desc->probe_size > 0)
            size = c->desc->probe_size;
        d->probe_size = size;
        if (d->metal_materials == 0) {
            d->need_specular = c->desc->specular == BN_BAKE_SPECULAR_ALWAYS;
            snprintf(d->reason, sizeof d->reason, "probe 6x%d^2 at (%.4g, %.4g, %.4g)%s; no metal: diffuse irradiance only%s",
                     size, d->probe_position[0], d->probe_position[1], d->probe_position[2],
                     c->desc->probe_size > 0 ? " (--probe-size)" : "", d->need_specular ? ", GGX chain (--specular 1)" : "");
            note(c, "dynamic object \"%s\" (node %d): %s", d->name, d->node, d->reason);
            continue;
        }
        d->need_specular = c->desc->specular == BN_BAKE_SPECULAR_ALWAYS ||
                           (c->desc->specular == BN_BAKE_SPECULAR_AUTO &&
                            bn_glossy_choose_path(d->max_roughness, 1) != BN_GLOSSY_PATH_MIRROR);
        if (d->max_roughness >= BAKE_VPL_MIN_ROUGHNESS)
            rough_receivers = 1;
        snprintf(d->reason, sizeof d->reason, "probe 6x%d^2 at (%.4g, %.4g, %.4g)%s; roughness %.2f..%.2f%s%s", size,
                 d->probe_position[0], d->probe_position[1], d->probe_position[2],
                 c->desc->probe_size > 0 ? " (--probe-size)" : "", d->min_roughness, d->max_roughness,
                 d->need_specular ? ", GGX chain" : ", no GGX chain (mirror-like metals only)",
                 c->desc->specular == BN_BAKE_SPECULAR_NEVER ? " (--specular 0)" : "");
        note(c, "dynamic object \"%s\" (node %d): %s", d->name, d->node, d->reason);
    }
    /* The runtime draws the static scene with core PBR: punctual lights and
     * emission directly, and every other light (emissive triangles, the sky)
     * only through the VPL set. A static scene lit by those alone would be
     * black without it. */
    const scn_scene *ss = &c->level.scene;
    int static_needs = c->desc->static_gi == BN_BAKE_STATIC_GI_AUTO && ss->tri_count > 0 &&
                       (ss->emissive_count > 0 || ss->has_sky);
    int static_on = c->desc->static_gi == BN_BAKE_STATIC_GI_ON;
    c->need_vpl_output = static_on || rough_receivers || static_needs;
    if (!c->need_vpl_output)
        note(c, "no rough dynamic metal, no emitter or sky lighting the static scene, no --static-gi: the VPL set is "
                "used for the bake only, not written");
    else if (static_needs && !rough_receivers)
        note(c, "the static scene is lit by %s, which the runtime draws through the VPL set: it is written",
             ss->emissive_count > 0 ? (ss->has_sky ? "emissive triangles and a sky" : "emissive triangles") : "a sky");
    c->vpl_clamp = c->desc->vpl_clamp > 0 ? c->desc->vpl_clamp : 0.01 * (c->level.scene.diagonal > 0 ? c->level.scene.diagonal : 1.0);
    return BN_OK;
}
