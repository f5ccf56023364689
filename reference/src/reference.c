/* reference.c: the reference renderer's scene (bn_reference.h): the level
 * through the scene layer the baker runs on (scn_level_load, scn_vpl_trace,
 * the radiance set and evaluator) with the file's bake settings, the dynamic meshes, the metals'
 * Fresnel truth, the light-sampling tables; per frame, the Embree scene of
 * the static and the placed dynamic triangles; the frame loop.
 *
 * The bake settings: a level written by `burnish bake` carries them in the
 * root BURNISH_metals object ("bake": {"settings": {...}}): seed, vplPaths,
 * vplDepth, vplOut, vplBake, vplClamp, vplThreshold, visibility, skyScale,
 * defaultMaterial. Read before the level is loaded (the default material and
 * the sky scale act there), they make scn_vpl_trace rebuild the very VPL set the bake
 * evaluated (the stage is deterministic for its seed and input; the baked
 * file keeps the input's static scene and marks the same nodes dynamic), so
 * L_s here is the bake's L_s. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <embree3/rtcore.h>

#include "bn/bn_checked.h"
#include "bn/bn_csv.h"
#include "bn/bn_ext.h"
#include "bn/bn_json.h"
#include "bn/bn_math.h"
#include "bn/bn_metals.h"
#include "bn/bn_spectrum.h"
#include "bn/bn_timer.h"
#include "reference.h"

enum { REF_SKY_W = 256, REF_SKY_H = 128, REF_TRUTH_SAMPLES = 2049 };
#define REF_MAX_FILE ((size_t)1 << 31) /* the level's JSON text: refuse larger files */

void bn_ref_scene_desc_defaults(bn_ref_scene_desc *d)
{
    memset(d, 0, sizeof *d);
}

void bn_ref_frame_desc_defaults(bn_ref_frame_desc *d)
{
    memset(d, 0, sizeof *d);
    d->spp = 64;
    d->seed = 1;
}

void bn_ref_cancel(void) { scn_cancel(); }

/* The scene layer's lines: its warnings go to the reference's log. */
static void scene_log(void *user, int verbose, const char *line)
{
    const bn_ref_scene_desc *d = user;
    if (!verbose && d->log)
        d->log(d->user, line);
}

static void ref_log(const bn_ref_scene_desc *d, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void ref_log(const bn_ref_scene_desc *d, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    scn_vlog(scene_log, (void *)d, 0, fmt, ap);
    va_end(ap);
}

/* ---- the bake settings of a baked level ---- */

static bn_result read_settings(const char *path, ref_settings *bd, int *found, char *sky_name, size_t sky_cap,
                               bn_error *err)
{
    sky_name[0] = '\0';
    *found = 0;
    char *data = NULL;
    size_t len = 0;
    bn_result r = bn_read_file(path, REF_MAX_FILE, &data, &len, err);
    if (r != BN_OK)
        return r;
    const char *json = data;
    size_t jlen = len;
    if (len >= 20 && memcmp(data, "glTF", 4) == 0) {
        uint32_t cl;
        memcpy(&cl, data + 12, 4);
        if (memcmp(data + 16, "JSON", 4) != 0 || (size_t)cl > len - 20) {
            free(data);
            return bn_error_set(err, BN_ERR_PARSE, "%s: not a valid GLB (first chunk)", path);
        }
        json = data + 20;
        jlen = cl;
    }
    bn_json *j = NULL;
    r = bn_json_parse(json, jlen, path, &j, err);
    free(data);
    if (r != BN_OK)
        return r;
    const bn_json *set = bn_json_get(bn_json_get(bn_json_get(bn_json_get(j, "extensions"), BN_EXT_NAME), "bake"),
                                     "settings");
    if (bn_json_is(set, BN_JSON_OBJECT)) {
        *found = 1;
        double v;
        if ((v = bn_json_number_or(bn_json_get(set, "seed"), -1)) >= 0)
            bd->seed = (unsigned long)v;
        if ((v = bn_json_number_or(bn_json_get(set, "vplPaths"), -1)) >= 0)
            bd->vpl_paths = (long)v;
        if ((v = bn_json_number_or(bn_json_get(set, "vplDepth"), -1)) >= 0)
            bd->vpl_depth = (int)v;
        if ((v = bn_json_number_or(bn_json_get(set, "vplBake"), -1)) >= 0)
            bd->vpl_bake = (int)v;
        if ((v = bn_json_number_or(bn_json_get(set, "vplClamp"), -1)) >= 0)
            bd->vpl_clamp = v;
        if ((v = bn_json_number_or(bn_json_get(set, "vplThreshold"), -1)) >= 0)
            bd->vpl_threshold = v;
        if ((v = bn_json_number_or(bn_json_get(set, "skyScale"), -1)) >= 0)
            bd->sky_scale = v;
        const char *sky = bn_json_string(bn_json_get(set, "sky"));
        if (sky)
            snprintf(sky_name, sky_cap, "%s", sky);
        const char *vis = bn_json_string(bn_json_get(set, "visibility"));
        if (vis)
            bd->visibility = strcmp(vis, "full") == 0 ? BN_VPL_FULL
                             : strcmp(vis, "ward") == 0 ? BN_VPL_WARD : BN_VPL_ROULETTE;
        const bn_json *dm = bn_json_get(set, "defaultMaterial");
        if (bn_json_is(dm, BN_JSON_OBJECT)) {
            bd->default_material = 1;
            const bn_json *bc = bn_json_get(dm, "baseColor");
            for (int k = 0; k < 3 && bn_json_count(bc) == 3; k++)
                bd->default_base_color[k] = bn_json_number_or(bn_json_at(bc, (size_t)k), 0.5);
            bd->default_metallic = bn_json_number_or(bn_json_get(dm, "metallic"), 0.0);
            bd->default_roughness = bn_json_number_or(bn_json_get(dm, "roughness"), 1.0);
        }
    }
    bn_json_free(j);
    return BN_OK;
}

/* ---- dynamic meshes ---- */

static int dyn_reserve(ref_dynamic *d, size_t *cap, size_t more)
{
    void **arrays[7 + BN_GLTF_MAX_TEXCOORD];
    size_t size[7 + BN_GLTF_MAX_TEXCOORD];
    int n = 0;
    arrays[n] = (void **)&d->position, size[n++] = 9 * sizeof(float);
    arrays[n] = (void **)&d->normal, size[n++] = 9 * sizeof(float);
    arrays[n] = (void **)&d->material, size[n++] = sizeof(int32_t);
    arrays[n] = (void **)&d->node, size[n++] = sizeof(int32_t);
    arrays[n] = (void **)&d->instance, size[n++] = sizeof(int32_t);
    arrays[n] = (void **)&d->posed, size[n++] = sizeof(int32_t);
    arrays[n] = (void **)&d->flat, size[n++] = 1;
    for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++)
        if (k == 0 || (d->uv_mask & (1u << k)))
            arrays[n] = (void **)&d->uv[k], size[n++] = 6 * sizeof(float);
    return scn_grow_arrays(d->tri_count, more, cap, 256, arrays, size, n);
}

/* One primitive of instance `inst` of dynamic node `node`: its triangles
 * (local positions and normals; a skinned or morphed one is posed per frame
 * and keeps its vertex indices). */
static bn_result add_dynamic_primitive(bn_ref_scene *s, size_t *cap, int node, int prim, size_t inst, bn_error *err)
{
    const bn_gltf_view *v = s->level.view;
    const bn_gltf_node *gn = &v->nodes[node];
    const bn_gltf_primitive *pr = &v->meshes[gn->mesh].primitives[prim];
    if (pr->position < 0 || !scn_mode_has_area(pr->mode))
        return BN_OK;
    int posed = gn->skin >= 0 || (pr->targets && pr->target_count > 0);
    size_t nv = 0, nn = 0, nt[BN_GLTF_MAX_TEXCOORD] = {0};
    float *tc[BN_GLTF_MAX_TEXCOORD] = {0};
    float *pos = scn_read_floats(&s->level, pr->position, 3, &nv, err);
    if (!pos)
        return err ? err->code : BN_ERR_INVALID;
    float *nrm = pr->normal >= 0 ? scn_read_floats(&s->level, pr->normal, 3, &nn, err) : NULL;
    uint32_t *idx = NULL;
    size_t ni = nv;
    bn_result r = BN_OK;
    ref_posed *P0 = NULL;
    if (pr->normal >= 0 && !nrm) {
        r = err ? err->code : BN_ERR_INVALID;
        goto done;
    }
    for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++) {
        int acc = scn_prim_texcoord(pr, k);
        if ((k == 0 || (s->dyn.uv_mask & (1u << k))) && acc >= 0 &&
            !(tc[k] = scn_read_floats(&s->level, acc, 2, &nt[k], err))) {
            r = err ? err->code : BN_ERR_INVALID;
            goto done;
        }
    }
    if (pr->indices >= 0) {
        ni = v->accessors[pr->indices].count;
        idx = bn_calloc_array(ni ? ni : 1, sizeof(uint32_t));
        if (!idx) {
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
            goto done;
        }
        if ((r = bn_gltf_accessor_read_index(s->level.doc, pr->indices, idx, ni, err)) != BN_OK)
            goto done;
    }
    size_t ntri = pr->mode == BN_GLTF_MODE_TRIANGLES ? ni / 3 : (ni >= 3 ? ni - 2 : 0);
    if (!dyn_reserve(&s->dyn, cap, ntri)) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %zu dynamic triangles", ntri);
        goto done;
    }
    if (posed) {
        ref_posed *pl = bn_realloc_array(s->dyn.posed_list, s->dyn.posed_count + 1, sizeof *pl);
        if (!pl) {
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
            goto done;
        }
        s->dyn.posed_list = pl;
        P0 = &pl[s->dyn.posed_count];
        memset(P0, 0, sizeof *P0);
        P0->node = node, P0->prim = prim, P0->instance = inst;
        P0->first = s->dyn.tri_count;
        P0->vertices = nv;
        P0->normals = nrm && nn == nv;
        P0->corner = bn_calloc_array(ntri ? ntri * 3 : 1, sizeof(uint32_t));
        if (!P0->corner) {
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
            goto done;
        }
        s->dyn.posed_count++;
    }
    int mat = pr->material >= 0 && (size_t)pr->material < v->material_count ? pr->material : (int)v->material_count;
    for (size_t t = 0; t < ntri; t++) {
        size_t k[3];
        scn_tri_corners(pr->mode, t, k);
        uint32_t vi[3];
        for (int j = 0; j < 3; j++) {
            vi[j] = idx ? idx[k[j]] : (uint32_t)k[j];
            if (vi[j] >= nv) {
                r = bn_error_set(err, BN_ERR_INVALID, "%s: node %d: an index points past the %zu vertices",
                                 s->level.input, node, nv);
                goto done;
            }
        }
        size_t o = s->dyn.tri_count;
        float *P = s->dyn.position + 9 * o, *N = s->dyn.normal + 9 * o;
        int finite = 1;
        for (int j = 0; j < 3; j++) {
            for (int q = 0; q < 3; q++) {
                P[3 * j + q] = pos[3 * (size_t)vi[j] + q];
                N[3 * j + q] = nrm && vi[j] < nn ? nrm[3 * (size_t)vi[j] + q] : 0.0f;
                finite &= isfinite(P[3 * j + q]) && isfinite(N[3 * j + q]);
            }
            for (int set = 0; set < BN_GLTF_MAX_TEXCOORD; set++) {
                if (set > 0 && !(s->dyn.uv_mask & (1u << set)))
                    continue;
                float *U = s->dyn.uv[set] + 6 * o;
                for (int q = 0; q < 2; q++)
                    U[2 * j + q] = tc[set] && vi[j] < nt[set] ? tc[set][2 * (size_t)vi[j] + q] : 0.0f;
            }
            if (P0)
                P0->corner[3 * P0->count + (size_t)j] = vi[j];
        }
        if (!finite) {
            r = bn_error_set(err, BN_ERR_INVALID, "%s: node %d: a vertex position or normal is not finite",
                             s->level.input, node);
            goto done;
        }
        s->dyn.flat[o] = P0 ? !P0->normals : nrm == NULL;
        s->dyn.material[o] = mat;
        s->dyn.node[o] = node;
        s->dyn.instance[o] = (int32_t)inst;
        s->dyn.posed[o] = P0 ? (int32_t)(s->dyn.posed_count - 1) : -1;
        s->dyn.tri_count++;
        if (P0)
            P0->count++;
    }
done:
    free(pos);
    free(nrm);
    for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++)
        free(tc[k]);
    free(idx);
    return r;
}

/* ---- morph weights at a time (animation channels of path "weights") ---- */

/* The weights of node `node` at time t: 1 with out[0 .. n-1] set when an
 * animation targets them, else 0 (the node's or mesh's defaults apply).
 * Sampling as the runtime samples TRS (rt_anim_sample): clamped to the first
 * and last keys, LINEAR / STEP / CUBICSPLINE (glTF 2.0 Appendix C). */
static int sample_weights(const bn_gltf_doc *doc, const bn_gltf_view *v, int node, double t, double *out, size_t n,
                          bn_error *err)
{
    int found = 0;
    for (size_t ai = 0; ai < v->animation_count; ai++) {
        const bn_gltf_animation *an = &v->animations[ai];
        for (size_t ci = 0; ci < an->channel_count; ci++) {
            const bn_gltf_anim_channel *ch = &an->channels[ci];
            if (ch->node != node || ch->path != BN_ANIM_WEIGHTS || ch->sampler < 0 ||
                (size_t)ch->sampler >= an->sampler_count)
                continue;
            const bn_gltf_anim_sampler *sm = &an->samplers[ch->sampler];
            if (sm->input < 0 || (size_t)sm->input >= v->accessor_count || sm->output < 0 ||
                (size_t)sm->output >= v->accessor_count)
                continue;
            size_t keys = v->accessors[sm->input].count, outs = v->accessors[sm->output].count;
            int cubic = sm->interpolation == BN_INTERP_CUBICSPLINE;
            size_t per = cubic ? 3 * n : n, need;
            if (!keys || !n || v->accessors[sm->input].components != 1 || v->accessors[sm->output].components != 1 ||
                !bn_size_mul(keys, per, &need) || outs < need)
                continue;
            float *times = bn_calloc_array(keys, sizeof(float)), *vals = bn_calloc_array(outs, sizeof(float));
            if (!times || !vals || bn_gltf_accessor_read_float(doc, sm->input, times, keys, err) != BN_OK ||
                bn_gltf_accessor_read_float(doc, sm->output, vals, outs, err) != BN_OK) {
                free(times);
                free(vals);
                bn_error_clear(err);
                continue;
            }
            size_t voff = cubic ? n : 0;
            if (!(t > times[0]) || keys == 1) {
                for (size_t i = 0; i < n; i++)
                    out[i] = vals[voff + i];
            } else if (t >= times[keys - 1]) {
                for (size_t i = 0; i < n; i++)
                    out[i] = vals[(keys - 1) * per + voff + i];
            } else {
                size_t lo = 0, hi = keys - 1;
                while (hi - lo > 1) {
                    size_t mid = lo + (hi - lo) / 2;
                    if (times[mid] <= t)
                        lo = mid;
                    else
                        hi = mid;
                }
                double t0 = times[lo], td = (double)times[lo + 1] - t0, u = td > 0 ? (t - t0) / td : 0.0;
                const float *k0 = vals + lo * per, *k1 = k0 + per;
                for (size_t i = 0; i < n; i++) {
                    if (sm->interpolation == BN_INTERP_STEP) {
                        out[i] = k0[i];
                    } else if (!cubic) {
                        out[i] = (1.0 - u) * k0[i] + u * k1[i];
                    } else {
                        double u2 = u * u, u3 = u2 * u;
                        double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
                        out[i] = h00 * k0[n + i] + h10 * td * k0[2 * n + i] + h01 * k1[n + i] + h11 * td * k1[i];
                    }
                }
            }
            free(times);
            free(vals);
            found = 1;
        }
    }
    return found;
}

/* ---- metals ---- */

static bn_result build_materials(bn_ref_scene *s, const bn_ref_scene_desc *d, bn_error *err)
{
    const bn_gltf_view *v = s->level.view;
    s->mat_count = s->level.scene.material_count;
    s->mat = bn_calloc_array(s->mat_count ? s->mat_count : 1, sizeof *s->mat);
    if (!s->mat)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    bn_spectral_rgb rgb;
    bn_metal metals[BN_METAL_COUNT];
    int have_data = 0, tried = 0;
    bn_result r = BN_OK;
    for (size_t mi = 0; mi < s->mat_count && r == BN_OK; mi++) {
        const scn_material *bm = &s->level.scene.materials[mi];
        ref_material *m = &s->mat[mi];
        if (!(bm->metallic > 0.0f))
            continue; /* a dielectric everywhere: no texel of it is a metal */
        m->kind = REF_METAL;
        s->metal_materials++;
        if (d->fresnel_one) {
            m->fresnel = REF_F_ONE;
            continue;
        }
        bn_ext_material ext;
        memset(&ext, 0, sizeof ext);
        if (mi < v->material_count && mi < s->level.ext->material_count)
            ext = s->level.ext->materials[mi];
        bn_fresnel_truth truth;
        memset(&truth, 0, sizeof truth);
        int have_truth = 0;
        int idx = ext.present && ext.metal[0] ? bn_metal_find(ext.metal) : -1;
        if (idx >= 0 && d->data_dir) {
            if (!tried) {
                tried = 1;
                if (bn_spectral_rgb_load_dir(d->data_dir, &rgb, err) == BN_OK) {
                    if (bn_metals_load_all(d->data_dir, metals, err) == BN_OK)
                        have_data = 1;
                    else
                        bn_spectral_rgb_free(&rgb);
                }
                if (!have_data)
                    ref_log(d, "warning: the data directory %s cannot be read (%s): per-channel n, k truth instead",
                            d->data_dir, err ? err->msg : "?");
                bn_error_clear(err);
            }
            if (have_data && bn_fresnel_truth_spectral(&metals[idx], &rgb, REF_TRUTH_SAMPLES, &truth, err) == BN_OK) {
                have_truth = 1;
                m->spectral = 1;
                s->spectral_metals++;
            }
            bn_error_clear(err);
        }
        if (!have_truth && ext.present && ext.nk_valid) {
            if ((r = bn_fresnel_truth_nk(ext.ior, ext.extinction, REF_TRUTH_SAMPLES, &truth, err)) != BN_OK)
                break;
            have_truth = 1;
        }
        if (have_truth) {
            m->fresnel = REF_F_TABLE;
            m->samples = truth.samples;
            for (int c = 0; c < 3 && r == BN_OK; c++) {
                m->F[c] = bn_calloc_array((size_t)truth.samples, sizeof(double));
                if (!m->F[c])
                    r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
                else
                    memcpy(m->F[c], truth.F[c], (size_t)truth.samples * sizeof(double));
            }
            bn_fresnel_truth_free(&truth);
        } else {
            /* core glTF's metal: Schlick from the base colour */
            m->fresnel = REF_F_SCHLICK;
            for (int c = 0; c < 3; c++)
                m->f0[c] = bn_clampd(bm->base_color[c], 0.0, 1.0);
        }
    }
    if (have_data) {
        bn_spectral_rgb_free(&rgb);
        bn_metals_free_all(metals);
    }
    return r;
}

/* ---- light tables ---- */


static bn_result build_emitters(bn_ref_scene *s, bn_error *err)
{
    const scn_scene *sc = &s->level.scene;
    s->emit_pdf = bn_calloc_array(sc->tri_count ? sc->tri_count : 1, sizeof(double));
    if (!s->emit_pdf)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    for (size_t k = 0; k < sc->emissive_count; k++) {
        uint32_t t = sc->emissive_tri[k];
        double p = sc->emissive_cdf[k] - (k ? sc->emissive_cdf[k - 1] : 0.0);
        if (t < sc->tri_count)
            s->emit_pdf[t] += p;
    }
    return BN_OK;
}

/* Equal-area cells: phi in [0, 2 pi) over sky_w columns, y (= cos of the
 * angle from +Y) in [-1, 1] over sky_h rows; each cell is 4 pi / (w h) sr. */
static void sky_cell_dir(double phi, double y, double w[3])
{
    double r = sqrt(fmax(0.0, 1.0 - y * y));
    w[0] = r * sin(phi);
    w[1] = y;
    w[2] = r * cos(phi);
}

static bn_result build_sky(bn_ref_scene *s, bn_error *err)
{
    const scn_scene *sc = &s->level.scene;
    if (!sc->has_sky)
        return BN_OK;
    s->sky_w = REF_SKY_W;
    s->sky_h = REF_SKY_H;
    size_t n = (size_t)s->sky_w * s->sky_h;
    s->sky_cdf = bn_calloc_array(n, sizeof(double));
    s->sky_p = bn_calloc_array(n, sizeof(double));
    if (!s->sky_cdf || !s->sky_p)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for the sky table");
    double acc = 0;
    for (int j = 0; j < s->sky_h; j++)
        for (int i = 0; i < s->sky_w; i++) {
            /* the largest of the cell's centre and corners: the bilinear sky can peak anywhere in it */
            double m = 0;
            for (int q = 0; q < 5; q++) {
                double fi = q == 0 ? 0.5 : (q & 1 ? 0.0 : 1.0), fj = q == 0 ? 0.5 : (q & 2 ? 1.0 : 0.0);
                double w[3];
                sky_cell_dir(2.0 * BN_PI * (i + fi) / s->sky_w, -1.0 + 2.0 * (j + fj) / s->sky_h, w);
                float wf[3] = {(float)w[0], (float)w[1], (float)w[2]}, L[3];
                scn_sky_radiance(sc, wf, L);
                double l = bn_luminance_f(L);
                m = fmax(m, l > 0 && isfinite(l) ? l : 0.0);
            }
            s->sky_p[(size_t)j * s->sky_w + i] = m;
            acc += m;
            s->sky_cdf[(size_t)j * s->sky_w + i] = acc;
        }
    s->sky_table = acc > 0 && isfinite(acc);
    for (size_t k = 0; k < n; k++) {
        s->sky_cdf[k] = s->sky_table ? s->sky_cdf[k] / acc : (double)(k + 1) / (double)n;
        s->sky_p[k] = s->sky_table ? s->sky_p[k] / acc : 1.0 / (double)n;
    }
    return BN_OK;
}

/* Mixture: 90 % the table, 10 % uniform (so that every direction the
 * bilinear sky lights has a positive pdf). */
#define REF_SKY_UNIFORM 0.1

double ref_sky_pdf(const bn_ref_scene *s, const double w[3])
{
    double uni = 1.0 / (4.0 * BN_PI);
    if (!s->sky_table)
        return uni;
    double phi = atan2(w[0], w[2]);
    if (phi < 0)
        phi += 2.0 * BN_PI;
    int i = (int)(phi / (2.0 * BN_PI) * s->sky_w), j = (int)((w[1] + 1.0) * 0.5 * s->sky_h);
    i = i < 0 ? 0 : (i >= s->sky_w ? s->sky_w - 1 : i);
    j = j < 0 ? 0 : (j >= s->sky_h ? s->sky_h - 1 : j);
    double cell = s->sky_p[(size_t)j * s->sky_w + i] * (double)s->sky_w * s->sky_h * uni;
    return (1.0 - REF_SKY_UNIFORM) * cell + REF_SKY_UNIFORM * uni;
}

void ref_sky_sample(const bn_ref_scene *s, double u0, double u1, double u2, double w[3], double *pdf)
{
    if (!s->sky_table || u0 < REF_SKY_UNIFORM) {
        double y = 1.0 - 2.0 * u1, phi = 2.0 * BN_PI * u2;
        sky_cell_dir(phi, y, w);
    } else {
        double u = (u0 - REF_SKY_UNIFORM) / (1.0 - REF_SKY_UNIFORM);
        double p;
        size_t lo = scn_cdf_pick(s->sky_cdf, (size_t)s->sky_w * s->sky_h, u, &p, NULL);
        int i = (int)(lo % (size_t)s->sky_w), j = (int)(lo / (size_t)s->sky_w);
        sky_cell_dir(2.0 * BN_PI * (i + u2) / s->sky_w, -1.0 + 2.0 * (j + u1) / s->sky_h, w);
    }
    *pdf = ref_sky_pdf(s, w);
}

/* ---- open / close ---- */

void bn_ref_scene_close(bn_ref_scene *s)
{
    if (!s)
        return;
    scn_radiance_free(s->rad);
    scn_vpls_free(&s->vpls);
    scn_level_free(&s->level);
    free(s->dyn.position);
    free(s->dyn.normal);
    for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++)
        free(s->dyn.uv[k]);
    free(s->dyn.material);
    free(s->dyn.node);
    free(s->dyn.instance);
    free(s->dyn.posed);
    free(s->dyn.flat);
    for (size_t i = 0; i < s->dyn.posed_count; i++)
        free(s->dyn.posed_list[i].corner);
    free(s->dyn.posed_list);
    free(s->inst_local);
    for (size_t i = 0; s->mat && i < s->mat_count; i++)
        for (int c = 0; c < 3; c++)
            free(s->mat[i].F[c]);
    free(s->mat);
    free(s->world_rest);
    free(s->emit_pdf);
    free(s->sky_cdf);
    free(s->sky_p);
    free(s);
}

bn_result bn_ref_scene_open(const bn_ref_scene_desc *d, bn_ref_scene **out, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_ref_scene_open: no output");
    *out = NULL;
    if (!d || !d->input)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_ref_scene_open: no input");
    if (!(d->sky_scale >= 0) || !isfinite(d->sky_scale) || d->threads < 0)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_ref_scene_open: an option is out of range");
    bn_ref_scene *s = calloc(1, sizeof *s);
    if (!s)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    ref_settings *bd = &s->set;
    bd->seed = SCN_DEFAULT_SEED;
    bd->vpl_paths = SCN_DEFAULT_VPL_PATHS;
    bd->vpl_depth = SCN_DEFAULT_VPL_DEPTH;
    bd->vpl_bake = SCN_DEFAULT_VPL_BAKE;
    bd->vpl_threshold = SCN_DEFAULT_VPL_THRESHOLD;
    bd->visibility = BN_VPL_ROULETTE;
    bd->sky_scale = SCN_DEFAULT_SKY_SCALE;
    for (int k = 0; k < 3; k++)
        bd->default_base_color[k] = SCN_DEFAULT_BASE_COLOR;
    bd->default_metallic = SCN_DEFAULT_METALLIC;
    bd->default_roughness = SCN_DEFAULT_ROUGHNESS;
    char bake_sky[256];
    bn_result r = read_settings(d->input, bd, &s->bake_settings, bake_sky, sizeof bake_sky, err);
    if (r != BN_OK) {
        free(s);
        return r;
    }
    scn_load_desc ld;
    memset(&ld, 0, sizeof ld);
    ld.input = d->input;
    ld.allow_outside_uris = d->allow_outside_uris;
    ld.max_memory = d->max_memory;
    ld.default_material = bd->default_material;
    memcpy(ld.default_base_color, bd->default_base_color, sizeof ld.default_base_color);
    ld.default_metallic = bd->default_metallic;
    ld.default_roughness = bd->default_roughness;
    if (d->sky) {
        snprintf(s->sky_path, sizeof s->sky_path, "%s", d->sky);
        ld.sky = s->sky_path;
    }
    if (d->sky_scale > 0)
        bd->sky_scale = d->sky_scale;
    ld.sky_scale = bd->sky_scale;
    ld.log = scene_log;
    ld.user = (void *)d;
    s->threads = scn_thread_count(d->threads);
    if ((r = scn_level_load(&ld, &s->level, err)) != BN_OK || (r = scn_trace_build(&s->level.scene, s->threads, err)) != BN_OK)
        goto fail;
    const scn_scene *sc = &s->level.scene;
    bd->vpl_clamp = bd->vpl_clamp > 0 ? bd->vpl_clamp : 0.01 * (sc->diagonal > 0 ? sc->diagonal : 1.0);
    if ((r = scn_vpl_trace(sc, bd->vpl_paths, bd->vpl_depth, bd->seed, s->threads, &s->vpls, NULL, err)) != BN_OK ||
        (r = scn_vpl_radiance_set(sc, bd->vpl_bake, &s->vpls, err)) != BN_OK ||
        (r = scn_radiance_prepare(sc, &s->vpls, bd->vpl_clamp, bd->visibility, bd->vpl_threshold, &s->rad, err)) != BN_OK)
        goto fail;
    /* rest pose (the level's world matrices) and the dynamic meshes */
    const bn_gltf_view *v = s->level.view;
    size_t nn = v->node_count;
    s->world_rest = bn_calloc_array(nn ? nn * 16 : 1, sizeof(double));
    if (!s->world_rest) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        goto fail;
    }
    for (size_t i = 0; i < nn; i++)
        for (int c = 0; s->level.in_scene[i] && c < 4; c++)
            for (int q = 0; q < 4; q++)
                s->world_rest[i * 16 + (size_t)c * 4 + q] = s->level.world[i].m[c][q];
    /* the instances' own matrices TRS_i (identity for a plain node) */
    size_t ninst = nn ? s->level.instance_first[nn - 1] + s->level.instance_count[nn - 1] : 0;
    s->inst_local = bn_calloc_array(ninst ? ninst : 1, sizeof *s->inst_local);
    if (!s->inst_local) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        goto fail;
    }
    for (size_t i = 0; i < nn && r == BN_OK; i++)
        for (size_t q = 0; q < s->level.instance_count[i] && r == BN_OK; q++) {
            bn_mat4d *M = &s->inst_local[s->level.instance_first[i] + q];
            *M = bn_mat4_identityd();
            double m[16];
            if (v->nodes[i].instance_count && (r = bn_gltf_instance_matrix(s->level.doc, (int)i, q, m, err)) == BN_OK)
                for (int c = 0; c < 4; c++)
                    for (int rr = 0; rr < 4; rr++)
                        M->m[c][rr] = m[c * 4 + rr];
        }
    if (r != BN_OK)
        goto fail;
    /* the TEXCOORD sets the materials read */
    for (size_t m = 0; m < s->level.scene.material_count; m++) {
        const scn_material *sm = &s->level.scene.materials[m];
        s->dyn.uv_mask |= (sm->base_tex >= 0 ? 1u << sm->base_uv : 0u) | (sm->mr_tex >= 0 ? 1u << sm->mr_uv : 0u) |
                          (sm->emissive_tex >= 0 ? 1u << sm->emissive_uv : 0u);
    }
    s->dyn.uv_mask &= ~1u;
    size_t cap = 0;
    for (size_t i = 0; i < nn && r == BN_OK; i++) {
        if (!s->level.in_scene[i] || !s->level.node_is_dynamic[i])
            continue;
        const bn_gltf_node *n = &v->nodes[i];
        if (n->mesh < 0 || (size_t)n->mesh >= v->mesh_count)
            continue;
        const bn_gltf_mesh *mesh = &v->meshes[n->mesh];
        for (size_t q = 0; q < s->level.instance_count[i] && r == BN_OK; q++)
            for (size_t p = 0; p < mesh->primitive_count && r == BN_OK; p++)
                r = add_dynamic_primitive(s, &cap, (int)i, (int)p, q, err);
    }
    if (r != BN_OK)
        goto fail;
    if ((r = build_materials(s, d, err)) != BN_OK || (r = build_emitters(s, err)) != BN_OK ||
        (r = build_sky(s, err)) != BN_OK)
        goto fail;
    if (!d->sky && bake_sky[0])
        ref_log(d, "warning: the bake used the sky %s but none was given: rays that leave the level see black",
                bake_sky);
    /* metal materials: those the dynamic triangles use */
    s->metal_materials = s->spectral_metals = 0;
    for (size_t mi = 0; mi < s->mat_count; mi++) {
        int used = 0;
        for (size_t t = 0; t < s->dyn.tri_count && !used; t++)
            used = s->dyn.material[t] == (int32_t)mi;
        s->metal_materials += used && s->mat[mi].kind == REF_METAL;
        s->spectral_metals += used && s->mat[mi].spectral;
    }
    *out = s;
    return BN_OK;
fail:
    bn_ref_scene_close(s);
    return r;
}

void bn_ref_scene_get_info(const bn_ref_scene *s, bn_ref_scene_info *info)
{
    memset(info, 0, sizeof *info);
    if (!s)
        return;
    info->static_triangles = s->level.scene.tri_count;
    info->dynamic_triangles = s->dyn.tri_count;
    int meshes = 0;
    for (size_t i = 0; i < s->level.view->node_count; i++)
        meshes += s->level.in_scene[i] && s->level.node_is_dynamic[i] && s->level.view->nodes[i].mesh >= 0;
    info->dynamic_meshes = meshes;
    info->metal_materials = s->metal_materials;
    info->spectral_metals = s->spectral_metals;
    info->vpls = s->vpls.count;
    info->has_sky = s->level.scene.has_sky;
    info->bake_settings = s->bake_settings;
    info->seed = s->set.seed;
}

int bn_ref_scene_first_metal_node(const bn_ref_scene *s)
{
    int best = -1;
    for (size_t t = 0; s && t < s->dyn.tri_count; t++)
        if (s->mat[s->dyn.material[t]].kind == REF_METAL && (best < 0 || s->dyn.node[t] < best))
            best = s->dyn.node[t];
    return best;
}

/* ---- a frame ---- */

static void frame_free(ref_frame *f)
{
    if (f->rtc_scene)
        rtcReleaseScene((RTCScene)f->rtc_scene);
    free(f->position);
    free(f->normal);
    memset(f, 0, sizeof *f);
}

/* World matrix of node `node` in the frame (node_world, else the rest pose). */
static void frame_node_world(const bn_ref_scene *s, const bn_ref_frame_desc *d, int node, double m[16])
{
    int ok = d->node_world && d->node_world(d->node_user, node, m);
    for (int k = 0; k < 16 && ok; k++)
        ok = isfinite(m[k]);
    if (!ok)
        memcpy(m, s->world_rest + (size_t)node * 16, 16 * sizeof(double));
}

static bn_mat4d mat_from(const double *m)
{
    bn_mat4d M;
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++)
            M.m[c][r] = m[c * 4 + r];
    return M;
}

/* Pose the skinned and morphed primitives of the frame: every node's frame
 * matrix, the animated morph weights at d->time, bn_gltf_pose_primitive per
 * (primitive, instance). Fills their triangles of f->position / f->normal. */
static bn_result frame_pose(const bn_ref_scene *s, const bn_ref_frame_desc *d, ref_frame *f, bn_error *err)
{
    const bn_gltf_view *v = s->level.view;
    size_t nn = v->node_count, maxv = 0, maxw = 1;
    for (size_t i = 0; i < s->dyn.posed_count; i++)
        maxv = s->dyn.posed_list[i].vertices > maxv ? s->dyn.posed_list[i].vertices : maxv;
    for (size_t i = 0; i < s->dyn.posed_count; i++) {
        const bn_gltf_primitive *pr = &v->meshes[v->nodes[s->dyn.posed_list[i].node].mesh].primitives[s->dyn.posed_list[i].prim];
        maxw = pr->target_count > maxw ? pr->target_count : maxw;
    }
    size_t n3;
    if (!bn_size_mul(maxv ? maxv : 1, 3, &n3))
        return bn_error_set(err, BN_ERR_OVERFLOW, "a posed primitive is too large");
    double *world = bn_calloc_array(nn ? nn * 16 : 1, sizeof(double));
    double *wts = bn_calloc_array(maxw, sizeof(double));
    float *pos = bn_calloc_array(n3, sizeof(float)), *nrm = bn_calloc_array(n3, sizeof(float));
    bn_result r = BN_OK;
    if (!world || !wts || !pos || !nrm) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        goto done;
    }
    for (size_t i = 0; i < nn; i++)
        frame_node_world(s, d, (int)i, world + i * 16);
    double t = isfinite(d->time) ? d->time : 0.0;
    for (size_t i = 0; i < s->dyn.posed_count && r == BN_OK; i++) {
        const ref_posed *P = &s->dyn.posed_list[i];
        const bn_gltf_primitive *pr = &v->meshes[v->nodes[P->node].mesh].primitives[P->prim];
        size_t nw = pr->target_count;
        int animated = nw && sample_weights(s->level.doc, v, P->node, t, wts, nw, err);
        /* the instance's matrix world(node) x TRS_i stands in for the node's */
        double saved[16], *wn = world + (size_t)P->node * 16;
        memcpy(saved, wn, sizeof saved);
        bn_mat4d W = bn_mat4_muld(mat_from(saved), s->inst_local[s->level.instance_first[P->node] + P->instance]);
        for (int c = 0; c < 4; c++)
            for (int q = 0; q < 4; q++)
                wn[c * 4 + q] = W.m[c][q];
        r = bn_gltf_pose_primitive(s->level.doc, P->node, P->prim, world, animated ? wts : NULL, animated ? nw : 0, pos,
                                   P->normals ? nrm : NULL, n3, err);
        memcpy(wn, saved, sizeof saved);
        for (size_t k = 0; k < P->count && r == BN_OK; k++) {
            float *WP = f->position + 9 * (P->first + k), *WN = f->normal + 9 * (P->first + k);
            for (int j = 0; j < 3; j++) {
                size_t vi = P->corner[3 * k + (size_t)j];
                double nv[3] = {0, 0, 0};
                if (P->normals) {
                    nv[0] = nrm[3 * vi], nv[1] = nrm[3 * vi + 1], nv[2] = nrm[3 * vi + 2];
                    double l = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
                    for (int q = 0; q < 3; q++)
                        nv[q] = l > 0 && isfinite(l) ? nv[q] / l : 0.0;
                }
                for (int q = 0; q < 3; q++) {
                    WP[3 * j + q] = pos[3 * vi + (size_t)q];
                    WN[3 * j + q] = (float)nv[q];
                }
            }
        }
    }
done:
    free(world);
    free(wts);
    free(pos);
    free(nrm);
    return r;
}

/* Place the dynamic triangles and build the Embree scene (geometry 0: the
 * static triangles, 1: the dynamic ones). A rigid triangle of instance i of
 * node n is placed by world(n) x TRS_i; a posed one by frame_pose. */
static bn_result frame_build(const bn_ref_scene *s, const bn_ref_frame_desc *d, ref_frame *f, bn_error *err)
{
    memset(f, 0, sizeof *f);
    const scn_scene *sc = &s->level.scene;
    size_t nt = s->dyn.tri_count, nn = s->level.view->node_count;
    f->position = bn_calloc_array(nt ? nt * 9 : 1, sizeof(float));
    f->normal = bn_calloc_array(nt ? nt * 9 : 1, sizeof(float));
    double *world = bn_calloc_array(nn ? nn * 16 : 1, sizeof(double));
    char *have = bn_calloc_array(nn ? nn : 1, 1);
    if (!f->position || !f->normal || !world || !have) {
        free(world);
        free(have);
        frame_free(f);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    double extent = sc->diagonal > 0 && isfinite(sc->diagonal) ? sc->diagonal : 0.0, maxc = 0.0;
    for (size_t t = 0; t < nt; t++) {
        if (s->dyn.posed[t] >= 0)
            continue;
        int node = s->dyn.node[t];
        double *m = world + (size_t)node * 16;
        if (!have[node]) {
            have[node] = 1;
            frame_node_world(s, d, node, m);
        }
        bn_mat4d M = mat_from(m), IM;
        if (s->level.view->nodes[node].instance_count)
            M = bn_mat4_muld(M, s->inst_local[s->level.instance_first[node] + (size_t)s->dyn.instance[t]]);
        if (!bn_mat4_inverse_d(M, &IM))
            IM = bn_mat4_identityd();
        const float *P = s->dyn.position + 9 * t, *N = s->dyn.normal + 9 * t;
        float *WP = f->position + 9 * t, *WN = f->normal + 9 * t;
        for (int j = 0; j < 3; j++) {
            bn_vec3d w = bn_mat4_pointd(M, bn_v3d(P[3 * j], P[3 * j + 1], P[3 * j + 2]));
            WP[3 * j] = (float)w.x, WP[3 * j + 1] = (float)w.y, WP[3 * j + 2] = (float)w.z;
            maxc = fmax(maxc, fmax(fabs(w.x), fmax(fabs(w.y), fabs(w.z))));
            const float *q = N + 3 * j;
            /* (M^-1)^T n */
            bn_vec3d nv = bn_v3d(IM.m[0][0] * q[0] + IM.m[0][1] * q[1] + IM.m[0][2] * q[2],
                                 IM.m[1][0] * q[0] + IM.m[1][1] * q[1] + IM.m[1][2] * q[2],
                                 IM.m[2][0] * q[0] + IM.m[2][1] * q[1] + IM.m[2][2] * q[2]);
            double l = bn_len3d(nv);
            if (!(l > 0) || !isfinite(l) || s->dyn.flat[t])
                nv = bn_v3d(0, 0, 0);
            else
                nv = bn_scale3d(nv, 1.0 / l);
            WN[3 * j] = (float)nv.x, WN[3 * j + 1] = (float)nv.y, WN[3 * j + 2] = (float)nv.z;
        }
    }
    free(world);
    free(have);
    if (s->dyn.posed_count) {
        bn_result r = frame_pose(s, d, f, err);
        if (r != BN_OK) {
            frame_free(f);
            return r;
        }
    }
    for (size_t t = 0; t < nt; t++)
        for (int q = 0; q < 9 && s->dyn.posed[t] >= 0; q++)
            maxc = fmax(maxc, fabs(f->position[9 * t + (size_t)q]));
    for (size_t q = 0; q < nt * 9; q++)
        if (!isfinite(f->position[q])) {
            frame_free(f);
            return bn_error_set(err, BN_ERR_INVALID, "a dynamic node's transform makes a vertex non-finite");
        }
    for (int k = 0; k < 3; k++)
        maxc = fmax(maxc, fmax(fabs(sc->bounds_min[k]), fabs(sc->bounds_max[k])));
    /* the baker's offset: 32 float ulps of the coordinates' size (scn_radiance.c) */
    f->eps_scene = 32.0 * FLT_EPSILON * (extent + maxc);
    RTCDevice dev = (RTCDevice)sc->rtc_device;
    RTCScene scene = rtcNewScene(dev);
    if (!scene) {
        frame_free(f);
        return bn_error_set(err, BN_ERR_INTERNAL, "Embree: cannot create a scene");
    }
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    const float *srcs[2] = {sc->position, f->position};
    size_t counts[2] = {sc->tri_count, nt};
    for (int g = 0; g < 2; g++) {
        RTCGeometry geo = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        size_t cnt = counts[g] ? counts[g] : 0;
        float *vb = rtcSetNewGeometryBuffer(geo, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                            cnt * 3 + 1);
        unsigned *ib = rtcSetNewGeometryBuffer(geo, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                               cnt ? cnt : 1);
        if (!vb || !ib) {
            rtcReleaseGeometry(geo);
            rtcReleaseScene(scene);
            frame_free(f);
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "Embree: out of memory");
        }
        if (cnt) {
            memcpy(vb, srcs[g], cnt * 9 * sizeof(float));
            for (size_t i = 0; i < cnt * 3; i++)
                ib[i] = (unsigned)i;
        } else {
            /* an empty geometry: one degenerate triangle Embree never reports */
            memset(vb, 0, 3 * sizeof(float));
            ib[0] = ib[1] = ib[2] = 0;
        }
        rtcCommitGeometry(geo);
        unsigned id = rtcAttachGeometry(scene, geo);
        rtcReleaseGeometry(geo);
        if (id != (unsigned)g) {
            rtcReleaseScene(scene);
            frame_free(f);
            return bn_error_set(err, BN_ERR_INTERNAL, "Embree: unexpected geometry id %u", id);
        }
    }
    rtcCommitScene(scene);
    f->rtc_scene = scene;
    return BN_OK;
}

void bn_ref_image_free(bn_ref_image *im)
{
    if (!im)
        return;
    free(im->rgba);
    free(im->object);
    free(im->metal);
    memset(im, 0, sizeof *im);
}

bn_result bn_ref_render(bn_ref_scene *s, const bn_ref_frame_desc *d, bn_ref_image *out, bn_ref_stats *st,
                        bn_error *err)
{
    bn_ref_stats local;
    if (!st)
        st = &local;
    memset(st, 0, sizeof *st);
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_ref_render: no output");
    memset(out, 0, sizeof *out);
    if (!s || !d || !d->ray)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_ref_render: a scene, a desc and a ray function are required");
    /* zero is every field's default (bn_reference.h) */
    bn_ref_frame_desc rd = *d;
    rd.spp = d->spp ? d->spp : 64;
    rd.seed = d->seed == 0 ? 1 : (d->seed == BN_REF_SEED_ZERO ? 0 : d->seed);
    d = &rd;
    if (d->width < 1 || d->height < 1 || d->width > 16384 || d->height > 16384 || d->spp < 1 || d->spp > (1 << 24) ||
        d->max_depth < 0 || d->max_depth > 1024 || !(d->znear >= 0) || !isfinite(d->znear))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_ref_render: an option is out of range");
    size_t npx;
    if (!bn_size_mul((size_t)d->width, (size_t)d->height, &npx))
        return bn_error_set(err, BN_ERR_OVERFLOW, "bn_ref_render: the frame is too large");
    double t0 = bn_time_now();
    ref_job j;
    memset(&j, 0, sizeof j);
    j.s = s;
    j.d = d;
    bn_result r = frame_build(s, d, &j.fr, err);
    if (r != BN_OK)
        return r;
    out->width = d->width;
    out->height = d->height;
    out->rgba = bn_calloc_array(npx, 4 * sizeof(float));
    out->object = bn_calloc_array(npx, sizeof(int32_t));
    out->metal = bn_calloc_array(npx, 1);
    int nth = s->threads > 0 ? s->threads : 1;
    j.rays = bn_calloc_array((size_t)nth, sizeof(double));
    j.evals = bn_calloc_array((size_t)nth, sizeof(double));
    j.bad = bn_calloc_array((size_t)nth, sizeof(double));
    if (!out->rgba || !out->object || !out->metal || !j.rays || !j.evals || !j.bad) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for a %dx%d frame", d->width, d->height);
        goto done;
    }
    j.rgba = out->rgba;
    j.object = out->object;
    j.metal = out->metal;
    atomic_init(&j.rows_done, 0);
    r = scn_parallel_for(nth, (size_t)d->height, ref_trace_row, &j);
    if (r != BN_OK) {
        bn_error_set(err, r, "interrupted");
        goto done;
    }
    for (int t = 0; t < nth; t++) {
        st->rays += j.rays[t];
        st->radiance_evals += j.evals[t];
        st->bad_samples += j.bad[t];
    }
    for (size_t p = 0; p < npx; p++)
        st->metal_pixels += out->metal[p];
    if (d->progress)
        d->progress(d->progress_user, d->height, d->height);
done:
    free(j.rays);
    free(j.evals);
    free(j.bad);
    frame_free(&j.fr);
    if (r != BN_OK)
        bn_ref_image_free(out);
    st->seconds = bn_time_now() - t0;
    return r;
}
