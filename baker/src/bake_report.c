/* bake_report.c: the settings and statistics of a bake as JSON: the
 * extension's "bake" object (deterministic: settings, counts and rays, no wall
 * time, so the same input and seed give a byte-identical file) and the -r
 * report file (also wall time, memory, what was baked or skipped and why). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bake.h"
#include "bn/bn_atomic.h"
#include "bn/bn_fresnel_fit.h"
#include "bn/bn_json.h"


#define NUM(o, k, x) ok &= bn_json_set(o, k, bn_json_new_number((double)(x)))
#define STR(o, k, s) ok &= bn_json_set(o, k, bn_json_new_string(s))

bn_json *bake_report_json(const bake_ctx *c, int full)
{
    const bn_bake_desc *d = c->desc;
    const bn_bake_stats *st = c->stats;
    bn_json *o = bn_json_new(BN_JSON_OBJECT);
    int ok = o != NULL;
    bn_json *set = bn_json_new(BN_JSON_OBJECT);
    NUM(set, "seed", d->seed);
    NUM(set, "fresnelError", d->fresnel_error);
    NUM(set, "vplPaths", d->vpl_paths);
    NUM(set, "vplDepth", d->vpl_depth);
    NUM(set, "vplOut", d->vpl_out);
    NUM(set, "vplBake", d->vpl_bake);
    NUM(set, "vplClamp", c->vpl_clamp);
    NUM(set, "vplThreshold", d->vpl_threshold);
    STR(set, "visibility", bn_vpl_mode_name(d->visibility));
    NUM(set, "probeSize", d->probe_size);
    NUM(set, "probeSpp", d->probe_spp);
    NUM(set, "specular", d->specular == BN_BAKE_SPECULAR_AUTO ? -1 : d->specular == BN_BAKE_SPECULAR_ALWAYS ? 1 : 0);
    ok &= bn_json_set(set, "staticGI", bn_json_new_bool(d->static_gi == BN_BAKE_STATIC_GI_ON));
    ok &= bn_json_set(set, "staticGIMode", bn_json_new_string(d->static_gi == BN_BAKE_STATIC_GI_ON    ? "on"
                                                             : d->static_gi == BN_BAKE_STATIC_GI_OFF ? "off"
                                                                                                     : "auto"));
    ok &= bn_json_set(set, "draco", bn_json_new_bool(d->draco || d->compression == BN_GLTF_COMPRESS_DRACO));
    {
        static const char *const comp[] = {"keep", "none", "draco", "meshopt"};
        const int ci = d->draco && d->compression == BN_GLTF_COMPRESS_KEEP ? BN_GLTF_COMPRESS_DRACO : d->compression;
        STR(set, "compression", ci >= 0 && ci <= BN_GLTF_COMPRESS_MESHOPT ? comp[ci] : "keep");
        ok &= bn_json_set(set, "embed", bn_json_new_bool(bake_embeds(d)));
    }
    if (d->sky) {
        const char *base = strrchr(d->sky, '/');
        STR(set, "sky", base ? base + 1 : d->sky);
        NUM(set, "skyScale", d->sky_scale);
    }
    if (d->default_material) {
        double bc[3] = {d->default_base_color[0], d->default_base_color[1], d->default_base_color[2]};
        bn_json *dm = bn_json_new(BN_JSON_OBJECT);
        ok &= bn_json_set(dm, "baseColor", bn_json_new_numbers(bc, 3));
        NUM(dm, "metallic", d->default_metallic);
        NUM(dm, "roughness", d->default_roughness);
        ok &= bn_json_set(set, "defaultMaterial", dm);
    }
    ok &= bn_json_set(o, "settings", set);
    bn_json *stages = bn_json_new(BN_JSON_ARRAY);
    for (int s = 0; s < BN_STAGE_COUNT; s++) {
        if (!full && s == BN_STAGE_WRITE)
            continue; /* still running while the extension is written */
        bn_json *e = bn_json_new(BN_JSON_OBJECT);
        STR(e, "name", bn_bake_stage_name((bn_bake_stage)s));
        /* wall time only in the report: the baked file stays byte-identical across runs */
        if (full)
            NUM(e, "seconds", st->stage[s].seconds);
        NUM(e, "rays", st->stage[s].rays);
        ok &= bn_json_push(stages, e);
    }
    ok &= bn_json_set(o, "stages", stages);
    bn_json *cnt = bn_json_new(BN_JSON_OBJECT);
    NUM(cnt, "staticTriangles", st->static_triangles);
    NUM(cnt, "dynamicObjects", st->dynamic_objects);
    NUM(cnt, "probes", c->probe_count);
    NUM(cnt, "metalMaterials", st->metal_materials);
    NUM(cnt, "vplsBaked", st->vpls_baked);
    NUM(cnt, "vplsWritten", c->need_vpl_output ? st->vpls_written : 0);
    NUM(cnt, "shadowRaysTraced", st->shadow_rays_traced);
    NUM(cnt, "shadowRaysSkipped", st->shadow_rays_skipped);
    ok &= bn_json_set(o, "counts", cnt);
    if (full) {
        STR(o, "generator", "burnish " BN_VERSION_STRING);
        STR(o, "input", d->input);
        STR(o, "output", d->output);
        NUM(o, "threads", c->threads);
        NUM(o, "peakRssMB", st->peak_rss_mb);
        bn_json *dyn = bn_json_new(BN_JSON_ARRAY);
        for (size_t i = 0; i < c->dynamic_count; i++) {
            const bake_dynamic *dd = &c->dynamic[i];
            bn_json *e = bn_json_new(BN_JSON_OBJECT);
            STR(e, "name", dd->name);
            NUM(e, "node", dd->node);
            if (dd->instance >= 0)
                NUM(e, "instance", dd->instance);
            ok &= bn_json_set(e, "probe", bn_json_new_bool(dd->need_probe));
            if (dd->need_probe) {
                NUM(e, "probeSize", dd->probe_size);
                ok &= bn_json_set(e, "specular", bn_json_new_bool(dd->need_specular));
            }
            ok &= bn_json_set(e, "metal", bn_json_new_bool(dd->metal_materials > 0));
            if (dd->metal_materials > 0) {
                double rr[2] = {dd->min_roughness, dd->max_roughness};
                ok &= bn_json_set(e, "roughness", bn_json_new_numbers(rr, 2));
            }
            if (dd->skinned)
                NUM(e, "skeletonRoot", dd->skeleton_root);
            STR(e, "reason", dd->reason);
            ok &= bn_json_push(dyn, e);
        }
        ok &= bn_json_set(o, "dynamicObjects", dyn);
        bn_json *sels = bn_json_new(BN_JSON_ARRAY);
        for (size_t i = 0; i < c->selector_count; i++) {
            const bake_selector *bs = &c->selectors[i];
            bn_json *e = bn_json_new(BN_JSON_OBJECT), *nodes = bn_json_new(BN_JSON_ARRAY);
            STR(e, "selector", bs->text);
            for (size_t k = 0; k < bs->count; k++) {
                bn_json *n = bn_json_new(BN_JSON_OBJECT);
                NUM(n, "node", bs->nodes[k]);
                STR(n, "name", c->level.view->nodes[bs->nodes[k]].name);
                ok &= bn_json_push(nodes, n);
            }
            ok &= bn_json_set(e, "nodes", nodes);
            ok &= bn_json_push(sels, e);
        }
        ok &= bn_json_set(o, "selectors", sels);
        bn_json *mats = bn_json_new(BN_JSON_ARRAY);
        for (size_t i = 0; i < c->metal_count; i++) {
            const bake_metal *m = &c->metals[i];
            static const char *src[3] = {"--metal", "input", "baseColor"};
            bn_json *e = bn_json_new(BN_JSON_OBJECT);
            NUM(e, "material", m->gltf_index);
            if (m->metal[0])
                STR(e, "metal", m->metal);
            STR(e, "source", src[m->source]);
            STR(e, "model", bn_fresnel_kind_name(m->ext.fresnel.kind));
            NUM(e, "maxError", m->ext.max_error);
            ok &= bn_json_push(mats, e);
        }
        ok &= bn_json_set(o, "metals", mats);
        bn_json *notes = bn_json_new(BN_JSON_ARRAY);
        for (size_t i = 0; i < c->skipped_count; i++)
            ok &= bn_json_push(notes, bn_json_new_string(c->skipped[i]));
        ok &= bn_json_set(o, "notes", notes);
        bn_json *warns = bn_json_new(BN_JSON_ARRAY);
        for (size_t i = 0; i < c->warning_count; i++)
            ok &= bn_json_push(warns, bn_json_new_string(c->warnings[i]));
        ok &= bn_json_set(o, "warnings", warns);
        bn_json *outs = bn_json_new(BN_JSON_ARRAY);
        for (size_t i = 0; i < c->output_count; i++) {
            bn_json *e = bn_json_new(BN_JSON_OBJECT);
            struct stat sb;
            STR(e, "path", c->outputs[i]);
            NUM(e, "bytes", stat(c->outputs[i], &sb) == 0 ? (double)sb.st_size : 0.0);
            ok &= bn_json_push(outs, e);
        }
        ok &= bn_json_set(o, "outputs", outs);
    }
    if (!ok) {
        bn_json_free(o);
        return NULL;
    }
    return o;
}

bn_result bake_report_write(const bake_ctx *c, bn_error *err)
{
    bn_json *j = bake_report_json(c, 1);
    if (!j)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    char *text;
    size_t len;
    bn_result r = bn_json_write(j, 2, &text, &len, err);
    bn_json_free(j);
    if (r != BN_OK)
        return r;
    r = bn_atomic_write(c->desc->report, text, len, err);
    free(text);
    return r;
}
