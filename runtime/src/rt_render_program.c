/* rt_render_program.c: the renderer's programs: the short names of the
 * frame settings, the defines a permutation is compiled with (the C twins'
 * constants and the texture units first, then the draw's own), the program
 * cache, and each draw's plan under the frame's settings.
 *
 * Permutations: a program is the vertex shader surface.vert with
 * surface_static.frag or surface_metal.frag and the defines of its draw
 * (material features, Fresnel model, reflection method, glossy path, VPL
 * mode and lobes, debug view), built on first use and kept for the
 * renderer's life. A draw's plan (its glossy path by the spec's rule or the
 * frame's choice, its cluster level, its VPL mode) is made when the frame's
 * settings change (rt_render.c prepare). Counts and thresholds are uniforms
 * (frame desc, probe data); constants that the C twins define are injected
 * as defines with the C values (BN_RATIONAL_DIP_EXP, BN_REFLECT_*,
 * BN_GLOSSY_*, BN_VPL_*), and so are the texture units and storage buffer
 * bindings (BN_UNIT_*, BN_BINDING_*: rt_render.h's rt_unit). docs/runtime.md
 * lists the defines and uniforms.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_fresnel.h"
#include "bn/bn_glossy.h"
#include "bn/bn_reflect.h"
#include "bn/bn_vpl.h"
#include "rt_asset.h"
#include "rt_render.h"
#include "rt_shader.h"

static const char *const u_names[U_COUNT] = {
    "u_model", "u_normal_matrix", "u_view_proj", "u_camera", "u_base_color", "u_metallic", "u_roughness",
    "u_emissive", "u_normal_scale", "u_occlusion_strength", "u_alpha_cutoff", "u_uv_base", "u_uv_mr",
    "u_uv_normal", "u_uv_occlusion", "u_uv_emissive", "u_light_count", "u_debug_grey", "u_f0", "u_fa",
    "u_falpha", "u_ftint", "u_ft", "u_ior", "u_extinction", "u_lut_size", "u_probe_position", "u_probe_far",
    "u_probe_size", "u_probe_levels", "u_box_min", "u_box_max", "u_linear_min", "u_linear_max",
    "u_secant_steps", "u_search_options", "u_specular_levels", "u_debug_max_reads", "u_exposure", "u_origin",
    "u_scale", "u_length", "u_cluster_lod", "u_cluster_mode", "u_dfg_size", "u_vpl_count", "u_vpl_clamp",
    "u_vpl_tau", "u_vpl_fresnel", "u_vpl_f0", "u_vpl_fa", "u_vpl_fb", "u_draw_index", "u_uv_xform[0]",
    "u_probe_lod",
};

/* ---- names ---- */

static const char *const method_names[BN_RT_METHOD_COUNT] = {"localized", "none", "classical", "box", "localized",
                                                             "reference"};
static const char *const fresnel_names[BN_RT_FRESNEL_COUNT] = {"fitted", "fitted", "exact", "schlick"};
static const char *const debug_names[BN_RT_DEBUG_COUNT] = {"none",       "fresnel",  "reflection", "iterations",
                                                            "distance",   "path",     "vpl"};
static const char *const glossy_names[BN_RT_GLOSSY_COUNT] = {"auto", "auto", "mirror", "prefiltered", "clusters",
                                                             "vpl"};
static const char *const path_names[BN_RT_PATH_COUNT] = {"none", "mirror", "prefiltered", "clusters", "vpl"};

const char *bn_rt_method_name(bn_rt_method m) { return (int)m >= 0 && m < BN_RT_METHOD_COUNT ? method_names[m] : "?"; }
const char *bn_rt_fresnel_name(bn_rt_fresnel f) { return (int)f >= 0 && f < BN_RT_FRESNEL_COUNT ? fresnel_names[f] : "?"; }
const char *bn_rt_debug_name(bn_rt_debug d) { return (int)d >= 0 && d < BN_RT_DEBUG_COUNT ? debug_names[d] : "?"; }
const char *bn_rt_glossy_name(bn_rt_glossy g) { return (int)g >= 0 && g < BN_RT_GLOSSY_COUNT ? glossy_names[g] : "?"; }
const char *bn_rt_path_name(bn_rt_path p) { return (int)p >= 0 && p < BN_RT_PATH_COUNT ? path_names[p] : "?"; }

static int from_name(const char *const *names, int count, const char *s)
{
    for (int i = 1; s && i < count; i++)
        if (strcmp(names[i], s) == 0)
            return i;
    return -1;
}
int bn_rt_method_from_name(const char *s) { return from_name(method_names, BN_RT_METHOD_COUNT, s); }
int bn_rt_fresnel_from_name(const char *s) { return from_name(fresnel_names, BN_RT_FRESNEL_COUNT, s); }
int bn_rt_debug_from_name(const char *s)
{
    if (s && strcmp(s, "none") == 0)
        return BN_RT_DEBUG_NONE;
    return from_name(debug_names, BN_RT_DEBUG_COUNT, s);
}
int bn_rt_glossy_from_name(const char *s) { return from_name(glossy_names, BN_RT_GLOSSY_COUNT, s); }

/* ---- >>programs ---- */

static void def_addv(rt_defines *d, const char *fmt, va_list ap) __attribute__((format(printf, 2, 0)));
static void def_addv(rt_defines *d, const char *fmt, va_list ap)
{
    if (d->n < RT_MAX_DEFINES) {
        vsnprintf(d->buf[d->n], sizeof d->buf[d->n], fmt, ap);
        d->ptr[d->n] = d->buf[d->n];
        d->n++;
    }
}

static void def_addf(rt_defines *d, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void def_addf(rt_defines *d, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    def_addv(d, fmt, ap);
    va_end(ap);
}

static void def_add(rt_defines *d, const char *s) { def_addf(d, "%s", s); }

/* The constants of the C twins, with their C values, and the texture units
 * and storage buffer bindings (rt_render.h). */
void rt_defines_init(rt_defines *d)
{
    static const struct { const char *name; int value; } units[] = {
        {"BN_UNIT_BASE_COLOR", T_BASE},
        {"BN_UNIT_METALLIC_ROUGHNESS", T_MR},
        {"BN_UNIT_NORMAL", T_NORMAL},
        {"BN_UNIT_OCCLUSION", T_OCCLUSION},
        {"BN_UNIT_EMISSIVE", T_EMISSIVE},
        {"BN_UNIT_LUT", T_LUT},
        {"BN_UNIT_RADIANCE", T_RADIANCE},
        {"BN_UNIT_DISTANCE", T_DISTANCE},
        {"BN_UNIT_SPECULAR", T_SPECULAR},
        {"BN_UNIT_SPECULAR_ROUGHNESS", T_SPECULAR_ROUGHNESS},
        {"BN_UNIT_RADIANCE_LAYERS", T_RADIANCE_LAYERS},
        {"BN_UNIT_DISTANCE_LAYERS", T_DISTANCE_LAYERS},
        {"BN_UNIT_DFG", T_DFG},
        {"BN_UNIT_KARIS", T_KARIS},
        {"BN_UNIT_HDR", T_HDR},
        {"BN_UNIT_FONT", T_FONT},
        {"BN_UNIT_TEXT", T_TEXT},
        {"BN_BINDING_LIGHTS", B_LIGHTS},
        {"BN_VPL_POSITION_BINDING", B_VPL_POSITION},
        {"BN_VPL_NORMAL_BINDING", B_VPL_NORMAL},
        {"BN_VPL_FLUX_BINDING", B_VPL_FLUX},
        {"BN_BINDING_VPL_STATS", B_VPL_STATS},
    };
    d->n = d->nconst = 0;
    def_addf(d, "BN_RATIONAL_DIP_EXP=%d", BN_RATIONAL_DIP_EXP);
    def_addf(d, "BN_REFLECT_T0=%.9g", (double)BN_REFLECT_T0);
    def_addf(d, "BN_REFLECT_MAX_LIN=%d", BN_REFLECT_MAX_LIN);
    def_addf(d, "BN_REFLECT_MAX_SECANT=%d", BN_REFLECT_MAX_SECANT);
    def_addf(d, "BN_REFLECT_ORIGIN_EPS=%.9g", (double)BN_REFLECT_ORIGIN_EPS);
    def_addf(d, "BN_REFLECT_SECANT_EPS=%.9g", (double)BN_REFLECT_SECANT_EPS);
    def_addf(d, "BN_GLOSSY_DISC_K=%.9g", (double)BN_GLOSSY_DISC_K);
    def_addf(d, "BN_GLOSSY_MIN_NOV=%.9g", (double)BN_GLOSSY_MIN_NOV);
    def_addf(d, "BN_GLOSSY_SURFACE_EPS=%.9g", (double)BN_GLOSSY_SURFACE_EPS);
    def_addf(d, "BN_GLOSSY_LEVEL_C=%.9g", (double)BN_GLOSSY_LEVEL_C);
    def_addf(d, "BN_VPL_WARD_BINS=%d", BN_VPL_WARD_BINS);
    def_addf(d, "BN_VPL_WARD_SHIFT=%d", BN_VPL_WARD_SHIFT);
    def_addf(d, "BN_VPL_VIS_EPS=%.9g", (double)BN_VPL_VIS_EPS);
    def_addf(d, "BN_VPL_MIN_CLAMP=%.9g", (double)BN_VPL_MIN_CLAMP);
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
        def_addf(d, "%s=%d", units[i].name, units[i].value);
    d->nconst = d->n;
}

bn_result rt_frames_get_program(bn_rt_frames *r, const char *vert, const char *frag, const rt_defines *d, int *out,
                             bn_error *err)
{
    char key[4096];
    size_t n = (size_t)snprintf(key, sizeof key, "%s|%s", vert, frag);
    for (int i = 0; i < d->n && n < sizeof key; i++)
        n += (size_t)snprintf(key + n, sizeof key - n, "|%s", d->ptr[i]);
    for (int i = 0; i < r->prog_count; i++)
        if (strcmp(r->progs[i].key, key) == 0) {
            *out = i;
            return BN_OK;
        }
    if (r->prog_count == r->prog_cap) {
        int cap = r->prog_cap ? 2 * r->prog_cap : 16;
        rt_program *p = realloc(r->progs, (size_t)cap * sizeof *p);
        if (!p)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        r->progs = p;
        r->prog_cap = cap;
    }
    char log[8192] = "";
    rt_program_desc pd;
    memset(&pd, 0, sizeof pd);
    pd.vert = vert;
    pd.frag = frag;
    pd.defines = d->ptr;
    pd.define_count = d->n;
    pd.log = log;
    pd.log_cap = sizeof log;
    /* the name: the fragment shader and the permutation's own defines */
    char name[1024];
    size_t m = (size_t)snprintf(name, sizeof name, "%.*s", (int)strcspn(frag, "."), frag);
    for (int i = d->nconst; i < d->n && m < sizeof name; i++)
        m += (size_t)snprintf(name + m, sizeof name - m, " %s", d->ptr[i]);
    pd.label = name;
    GLuint prog = 0;
    bn_result res = rt_program_create(r->ctx, &pd, &prog, err);
    if (res != BN_OK)
        return res;
    if (log[0] && r->log) {
        char line[BN_ERROR_MSG_MAX + 64];
        snprintf(line, sizeof line, "%s: %.*s", name, (int)(sizeof line / 2), log);
        r->log(r->log_user, 1, line);
    }
    rt_program *p = &r->progs[r->prog_count];
    memset(p, 0, sizeof *p);
    p->prog = prog;
    p->key = malloc(strlen(key) + 1);
    p->name = malloc(strlen(name) + 1);
    if (!p->key || !p->name) {
        free(p->key);
        free(p->name);
        r->gl->DeleteProgram(prog);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    memcpy(p->key, key, strlen(key) + 1);
    memcpy(p->name, name, strlen(name) + 1);
    for (int u = 0; u < U_COUNT; u++)
        p->loc[u] = r->gl->GetUniformLocation(prog, u_names[u]);
    *out = r->prog_count++;
    r->built++;
    return BN_OK;
}

const char *bn_rt_frames_program_name(const bn_rt_frames *r, int program)
{
    return r && program >= 0 && program < r->prog_count ? r->progs[program].name : "?";
}

static const char *fresnel_define(bn_fresnel_kind k)
{
    switch (k) {
    case BN_FRESNEL_SCHLICK: return "FRESNEL_MODEL_SCHLICK";
    case BN_FRESNEL_F82_TINT: return "FRESNEL_MODEL_F82TINT";
    case BN_FRESNEL_LAZANYI: return "FRESNEL_MODEL_LAZANYI";
    case BN_FRESNEL_RATIONAL: return "FRESNEL_MODEL_RATIONAL";
    case BN_FRESNEL_LUT: return "FRESNEL_MODEL_LUT";
    default: return "FRESNEL_MODEL_CONDUCTOR";
    }
}

static const char *debug_define(bn_rt_debug d)
{
    switch (d) {
    case BN_RT_DEBUG_FRESNEL: return "DEBUG_VIEW_FRESNEL";
    case BN_RT_DEBUG_REFLECTION: return "DEBUG_VIEW_REFLECTION";
    case BN_RT_DEBUG_ITERATIONS: return "DEBUG_VIEW_ITERATIONS";
    case BN_RT_DEBUG_HIT_DISTANCE: return "DEBUG_VIEW_HIT_DISTANCE";
    case BN_RT_DEBUG_PATH: return "DEBUG_VIEW_PATH";
    case BN_RT_DEBUG_VPL: return "DEBUG_VIEW_VPL";
    default: return "DEBUG_VIEW_NONE";
    }
}

/* The Fresnel model a metal draw evaluates under the frame's mode: the
 * material's (fitted), the exact conductor of its n, k (when it has valid
 * ones; else the fitted model), or Schlick from the model's F0. */
bn_fresnel_kind rt_draw_fresnel(const rt_material *m, bn_rt_fresnel mode)
{
    if (mode == BN_RT_FRESNEL_SCHLICK)
        return BN_FRESNEL_SCHLICK;
    if (mode == BN_RT_FRESNEL_EXACT && m->nk_valid)
        return BN_FRESNEL_CONDUCTOR;
    return m->kind;
}

/* The probe method a metal draw uses: box projection needs the probe's
 * influence box (classical without one); the reference is the localized
 * search with other counts. */
bn_rt_method rt_draw_method(const rt_probe *p, bn_rt_method m)
{
    if (m == BN_RT_METHOD_BOX && !p->has_box)
        return BN_RT_METHOD_CLASSICAL;
    if (m == BN_RT_METHOD_REFERENCE)
        return BN_RT_METHOD_LOCALIZED;
    return m;
}

/* The VPL modes that trace shadow rays need a probe's distance impostor. */
int rt_vpl_tests(bn_vpl_mode v) { return v == BN_VPL_FULL || v == BN_VPL_WARD || v == BN_VPL_ROULETTE; }

static int any_probe(const bn_rt_asset *a)
{
    for (int i = 0; i < a->probe_count; i++)
        if (a->probes[i].loaded)
            return 1;
    return 0;
}

/* The draw's plan under the frame's settings (spec #glossy-reflections):
 *   - a metal's path: the frame's glossy choice, or by the rule from the
 *     material's roughness (the factor times the texture's mean roughness) (bn_glossy_choose_path; the prefiltered
 *     path needs the probe's GGX chain); method none: no probe term;
 *   - the clusters' level: the rule's face (or the frame's), the chain's
 *     level of that face (a probe smaller than it: its level 0);
 *   - the VPL term: every lobe for the static scene and for fallbacks, the
 *     diffuse lobe of a metal that can be dielectric somewhere (none for one
 *     that is metallic everywhere), every lobe on the VPL path; a mode that
 *     tests visibility runs unshadowed where the asset has no probe. */
void rt_draw_plan(const bn_rt_asset *a, const rt_draw *dr, const frame *f, rt_plan *pl)
{
    memset(pl, 0, sizeof *pl);
    pl->vpl = BN_VPL_OFF;
    const rt_material *m = rt_asset_material(a, dr->material);
    /* dynamic objects (a probe may serve them) take the frame's vpl, the
     * static scene vpl_static */
    bn_vpl_mode mode = dr->kind == BN_RT_DRAW_METAL || a->nodes[dr->node].dynamic ? f->vpl : f->vpl_static;
    int has_vpl = a->vpls.count > 0 && mode != BN_VPL_OFF;
    int may_dielectric = m->metallic_min < 1.0f;
    int vpl_lobes_all = 1;
    if (dr->kind == BN_RT_DRAW_METAL) {
        const rt_probe *p = &a->probes[dr->probe];
        bn_rt_glossy g = f->glossy;
        if (g == BN_RT_GLOSSY_AUTO) {
            bn_glossy_path gp = bn_glossy_choose_path(m->path_roughness, p->specular != 0);
            g = gp == BN_GLOSSY_PATH_CLUSTERS      ? BN_RT_GLOSSY_CLUSTERS
                : gp == BN_GLOSSY_PATH_PREFILTERED ? BN_RT_GLOSSY_PREFILTERED
                                                   : BN_RT_GLOSSY_MIRROR;
        }
        if (g == BN_RT_GLOSSY_PREFILTERED && !p->specular)
            g = BN_RT_GLOSSY_MIRROR;
        pl->define_path = g == BN_RT_GLOSSY_VPL           ? BN_RT_PATH_VPL
                          : g == BN_RT_GLOSSY_CLUSTERS    ? BN_RT_PATH_CLUSTERS
                          : g == BN_RT_GLOSSY_PREFILTERED ? BN_RT_PATH_PREFILTERED
                                                          : BN_RT_PATH_MIRROR;
        pl->path = (bn_rt_path)pl->define_path;
        if (pl->path != BN_RT_PATH_VPL && rt_draw_method(p, f->method) == BN_RT_METHOD_NONE)
            pl->path = BN_RT_PATH_NONE;
        if (pl->path == BN_RT_PATH_VPL && !has_vpl)
            pl->path = BN_RT_PATH_NONE;
        if (pl->define_path == BN_RT_PATH_CLUSTERS) {
            int face = f->cluster_face > 0 ? f->cluster_face : bn_glossy_cluster_facef(m->path_roughness);
            pl->lod = bn_glossy_cluster_lod(p->size, p->levels, face);
            pl->face = (p->size >> pl->lod) > 0 ? (p->size >> pl->lod) : 1;
        }
        pl->dielectric = may_dielectric;
        vpl_lobes_all = pl->define_path == BN_RT_PATH_VPL;
        if (has_vpl && (vpl_lobes_all || may_dielectric)) {
            pl->vpl = mode;
            pl->diffuse_only = !vpl_lobes_all;
        } else if (may_dielectric && pl->path != BN_RT_PATH_NONE) {
            /* the dielectric texels' diffuse lobe, which no VPL term lights
             * here: the probe's irradiance, as for a dynamic non-metal */
            pl->probe_diffuse = 1;
            pl->diffuse_lod = bn_glossy_cluster_lod(p->size, p->levels, RT_PROBE_DIFFUSE_FACE);
        }
    } else if (dr->probe >= 0) {
        /* a dynamic non-metal with a probe: the probe's diffuse irradiance
         * holds the static scene's light (its indirect light as well), so
         * no VPL term on top (shaders/README.md) */
        const rt_probe *p = &a->probes[dr->probe];
        pl->probe_diffuse = 1;
        pl->diffuse_lod = bn_glossy_cluster_lod(p->size, p->levels, RT_PROBE_DIFFUSE_FACE);
        pl->lod = pl->diffuse_lod;
        pl->face = (p->size >> pl->lod) > 0 ? (p->size >> pl->lod) : 1;
    } else if (has_vpl) {
        pl->vpl = mode;
    }
    if (rt_vpl_tests(pl->vpl) && dr->kind != BN_RT_DRAW_METAL && !any_probe(a))
        pl->vpl = BN_VPL_UNSHADOWED;
}

bn_result rt_draw_program(bn_rt_frames *r, const bn_rt_asset *a, const rt_draw *dr, const rt_plan *pl,
                              const frame *f, int *out, bn_error *err)
{
    const rt_prim *P = &a->prims[dr->prim];
    const rt_material *m = rt_asset_material(a, dr->material);
    int metal = dr->kind == BN_RT_DRAW_METAL;
    rt_defines d;
    rt_defines_init(&d);
    if (metal) {
        const rt_probe *p = &a->probes[dr->probe];
        bn_rt_method meth = rt_draw_method(p, f->method);
        def_add(&d, fresnel_define(rt_draw_fresnel(m, f->fresnel)));
        def_add(&d, meth == BN_RT_METHOD_NONE        ? "REFLECT_METHOD_NONE"
                    : meth == BN_RT_METHOD_CLASSICAL ? "REFLECT_METHOD_CLASSICAL"
                    : meth == BN_RT_METHOD_BOX       ? "REFLECT_METHOD_BOX"
                                                     : "REFLECT_METHOD_LOCALIZED");
        def_add(&d, pl->define_path == BN_RT_PATH_VPL           ? "GLOSSY_PATH_VPL"
                    : pl->define_path == BN_RT_PATH_CLUSTERS    ? "GLOSSY_PATH_CLUSTERS"
                    : pl->define_path == BN_RT_PATH_PREFILTERED ? "GLOSSY_PATH_PREFILTERED"
                                                                : "GLOSSY_PATH_MIRROR");
        if (pl->define_path == BN_RT_PATH_MIRROR && p->specular &&
            (meth == BN_RT_METHOD_CLASSICAL || meth == BN_RT_METHOD_BOX))
            def_add(&d, "BN_HAS_SPECULAR_CHAIN");
        if (pl->dielectric && (pl->define_path == BN_RT_PATH_PREFILTERED || pl->define_path == BN_RT_PATH_CLUSTERS))
            def_add(&d, "BN_METAL_DIELECTRIC");
    }
    if (pl->vpl != BN_VPL_OFF) {
        def_add(&d, "BN_HAS_VPL");
        int mode = rt_vpl_tests(pl->vpl) ? (int)pl->vpl : BN_VPL_UNSHADOWED;
        def_addf(&d, "BN_VPL_MODE=%d", mode);
        def_addf(&d, "BN_VPL_LOBES=%d", pl->diffuse_only ? BN_VPL_LOBES_DIFFUSE : BN_VPL_LOBES_ALL);
        if (f->count_vpl) {
            def_add(&d, "BN_VPL_STATS");
            def_addf(&d, "BN_VPL_STAT_WORDS=%d", RT_VPL_STAT_WORDS);
        }
    }
    if (pl->probe_diffuse)
        def_add(&d, "BN_HAS_PROBE_DIFFUSE");
    def_add(&d, debug_define(f->debug));
    if (m->base_tex.tex)
        def_add(&d, "BN_HAS_BASE_COLOR_TEXTURE");
    if (m->mr_tex.tex)
        def_add(&d, "BN_HAS_METALLIC_ROUGHNESS_TEXTURE");
    if (m->normal_tex.tex) {
        def_add(&d, "BN_HAS_NORMAL_TEXTURE");
        if (P->has_tangents && !dr->posed) /* posed: tangents are not posed, the frame is derived */
            def_add(&d, "BN_HAS_TANGENTS");
    }
    /* glTF applies occlusion to indirect light only: the probe term of a
     * metal, the VPL term */
    if ((metal || pl->vpl != BN_VPL_OFF || pl->probe_diffuse) && m->occlusion_tex.tex)
        def_add(&d, "BN_HAS_OCCLUSION_TEXTURE");
    if (m->emissive_tex.tex)
        def_add(&d, "BN_HAS_EMISSIVE_TEXTURE");
    if (P->has_color)
        def_add(&d, "BN_HAS_VERTEX_COLOR");
    if (m->alpha_mode == BN_ALPHA_MASK)
        def_add(&d, "BN_ALPHA_MASK");
    return rt_frames_get_program(r, "surface.vert", metal ? "surface_metal.frag" : "surface_static.frag", &d, out, err);
}
