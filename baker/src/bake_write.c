/* bake_write.c: stage 6. Probe EXRs next to the output (or, embedded, as
 * bufferViews of its binary buffer: a .glb is then one file), then the glTF:
 * the original scene, the metal fallbacks (core baseColorFactor = F0), the
 * extension blocks on root, materials and nodes (an instanced dynamic node's
 * instanceProbes), and the VPL accessors.
 * The files are content-addressed and staged; bake_output.c switches them
 * in with one rename (docs/conventions.md "Output files"). */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bake.h"
#include "bn/bn_atomic.h"
#include "bn/bn_checked.h"
#include "bn/bn_fs.h"
#include "bn/bn_json.h"
#include "bn/bn_uri.h"

/* "dir/name.gltf" -> dir "dir", stem "name". */
void bake_split_output(const char *out, char *dir, size_t dcap, char *stem, size_t scap)
{
    bn_path_dirname(out, dir, dcap);
    const char *base = strrchr(out, '/');
    base = base ? base + 1 : out;
    snprintf(stem, scap, "%s", base);
    char *dot = strrchr(stem, '.');
    if (dot && dot != stem)
        *dot = '\0';
}

static float chain_max(const bn_cube_chain *c)
{
    float m = 0;
    for (int l = 0; l < c->levels; l++) {
        size_t n = (size_t)6 * c->level[l].size * c->level[l].size * 3;
        for (size_t i = 0; i < n; i++)
            m = fmaxf(m, c->level[l].rgb[i]);
    }
    return m;
}

int bake_embeds(const bn_bake_desc *d)
{
    if (d->embed)
        return d->embed > 0;
    const char *o = d->output ? d->output : "";
    size_t n = strlen(o);
    return n >= 4 && o[n - 4] == '.' && tolower((unsigned char)o[n - 3]) == 'g' &&
           tolower((unsigned char)o[n - 2]) == 'l' && tolower((unsigned char)o[n - 1]) == 'b';
}

/* The whole file at path into *out (malloc'd), at most max bytes. */
static bn_result read_back(const char *path, size_t max, uint8_t **out, size_t *size, bn_error *err)
{
    *out = NULL;
    *size = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return bn_error_set(err, BN_ERR_IO, "%s: cannot read back the probe image", path);
    bn_result r = BN_OK;
    long n = -1;
    if (fseek(f, 0, SEEK_END) == 0)
        n = ftell(f);
    if (n <= 0 || (unsigned long)n > max || fseek(f, 0, SEEK_SET) != 0) {
        r = bn_error_set(err, n > 0 ? BN_ERR_UNSUPPORTED : BN_ERR_IO,
                         "%s: probe image of %ld bytes cannot be embedded (at most %zu)", path, n, max);
    } else if (!(*out = malloc((size_t)n))) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    } else if (fread(*out, 1, (size_t)n, f) != (size_t)n) {
        r = bn_error_set(err, BN_ERR_IO, "%s: short read of the probe image", path);
        free(*out);
        *out = NULL;
    } else {
        *size = (size_t)n;
    }
    fclose(f);
    return r;
}

/* 64-bit FNV-1a of a file's bytes as 16 hex digits (the same hash as the
 * .bin's, docs/conventions.md "Output files"). */
static bn_result file_hash16(const char *path, char out[17], bn_error *err)
{
    uint8_t *d;
    size_t n;
    bn_result r = bn_input_slurp(path, NULL, 1, 0, &d, &n, NULL, err);
    if (r != BN_OK)
        return r;
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++) {
        h ^= d[i];
        h *= 0x100000001b3ull;
    }
    free(d);
    snprintf(out, 17, "%016llx", (unsigned long long)h);
    return BN_OK;
}

/* One probe chain as an EXR: a file next to the output (file: "stem.probeN."
 * and ext: "radiance.exr"; the hash of its bytes between them when the
 * plain name holds other bytes), staged for the switch
 * (bake_output.c), or, when blob is not NULL, its bytes: written to a
 * temporary file in the output's folder (bn_exr writes files; the temp is
 * registered with bn_atomic so an interrupt removes it), read back, removed.
 * *name receives the file name. */
static bn_result write_chain(bake_ctx *c, const char *dir, const char *file, const char *ext,
                             const bn_cube_chain *chain, const char *kind, bn_gltf_new_blob *blob, char *name,
                             size_t name_cap, bn_error *err)
{
    (void)c;
    char path[4200];
    bn_exr_write_options o = {BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_FLOAT, kind};
    if (chain_max(chain) > 65504.0f)
        o.rgb_type = BN_EXR_PIXEL_FLOAT; /* HALF would overflow: keep the exact values */
    /* a temp name the next bake removes if this process dies (".tmp-<pid>-") */
    snprintf(path, sizeof path, "%s/%s%s%s.tmp-%ld-x", dir, blob ? "." : "", file, kind, (long)getpid());
    const int slot = bn_atomic_register(path);
    bn_atomic_stage_pause(1);
    bn_result r = bn_exr_write_cube_chain(path, chain, &o, err);
    bn_atomic_stage_pause(0);
    if (!blob) {
        /* the plain name, unless a file there holds other bytes (the
         * previous output's, say): then the content-addressed name */
        char final[4400];
        snprintf(name, name_cap, "%s%s", file, ext);
        snprintf(final, sizeof final, "%s/%s", dir, name);
        char h[17];
        if (r == BN_OK && access(final, F_OK) == 0 && !bn_atomic_same_bytes(path, final)) {
            r = file_hash16(path, h, err);
            snprintf(name, name_cap, "%s%s.%s", file, h, ext);
            snprintf(final, sizeof final, "%s/%s", dir, name);
        }
        if (r == BN_OK)
            r = bn_atomic_stage_add(path, final, err); /* registers the temp itself */
        else
            unlink(path);
        if (slot >= 0)
            bn_atomic_unregister(slot);
        return r;
    }
    snprintf(name, name_cap, "%s%s", file, ext);
    uint8_t *bytes = NULL;
    size_t size = 0;
    if (r == BN_OK)
        r = read_back(path, (size_t)0x7fffffff, &bytes, &size, err);
    unlink(path);
    if (slot >= 0)
        bn_atomic_unregister(slot);
    blob->data = bytes;
    blob->size = size;
    return r;
}

/* Resource ri: the file name next to the output, or the bufferView the save
 * gives blob ri (the blob's name is the file name it would have had). */
static void set_resource(bn_ext_resource *res, const bn_gltf_doc *doc, const bn_gltf_edit *e, bn_gltf_new_blob *blobs,
                         char *name, int embed, size_t ri)
{
    res->name = NULL;
    if (!embed) {
        res->uri = name;
        res->buffer_view = -1;
        return;
    }
    blobs[ri].name = name;
    res->uri = NULL;
    res->buffer_view = bn_gltf_blob_view_index(doc, e, ri);
}

static char *json_text(bn_json *v, bn_error *err)
{
    char *t = NULL;
    if (!v) {
        bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        return NULL;
    }
    if (bn_json_write(v, 0, &t, NULL, err) != BN_OK)
        t = NULL;
    bn_json_free(v);
    return t;
}

bn_result bake_write(bake_ctx *c, bn_error *err)
{
    const bn_gltf_view *v = c->level.view;
    char dir[4096], stem[1024];
    bake_split_output(c->desc->output, dir, sizeof dir, stem, sizeof stem);
    bn_result r = BN_OK;
    bn_ext_root root;
    memset(&root, 0, sizeof root);
    root.version_major = 1;
    root.version_minor = 0;
    char gen[64];
    snprintf(gen, sizeof gen, "burnish %s", BN_VERSION_STRING);
    root.generator = gen;
    size_t nres = 0;
    for (size_t p = 0; p < c->probe_count; p++)
        nres += c->probes[p].specular.levels ? 2 : 1;
    root.resources = bn_calloc_array(nres ? nres : 1, sizeof *root.resources);
    root.probes = bn_calloc_array(c->probe_count ? c->probe_count : 1, sizeof *root.probes);
    char (*names)[1100] = bn_calloc_array(nres ? nres : 1, sizeof *names);
    const int embed = bake_embeds(c->desc);
    bn_gltf_new_blob *blobs = bn_calloc_array(nres ? nres : 1, sizeof *blobs);
    bn_gltf_edit e;
    memset(&e, 0, sizeof e);
    e.new_blobs = blobs;
    e.new_blob_count = embed ? nres : 0;
    char **material_json = bn_calloc_array(v->material_count ? v->material_count : 1, sizeof(char *));
    char **node_json = bn_calloc_array(v->node_count ? v->node_count : 1, sizeof(char *));
    double (*base)[4] = bn_calloc_array(v->material_count ? v->material_count : 1, sizeof *base);
    int *base_set = bn_calloc_array(v->material_count ? v->material_count : 1, sizeof(int));
    char *root_json = NULL;
    if (!root.resources || !root.probes || !names || !blobs || !material_json || !node_json || !base || !base_set) {
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        goto done;
    }
    /* the output as one step: staged from here (bake_output.c) */
    if ((r = bake_output_begin(c, err)) != BN_OK)
        goto done;
    /* probe images */
    size_t ri = 0;
    for (size_t p = 0; p < c->probe_count && r == BN_OK; p++) {
        const bake_probe_result *pr = &c->probes[p];
        const bake_dynamic *d = &c->dynamic[pr->dynamic];
        bn_ext_probe *ep = &root.probes[p];
        char file[1100];
        snprintf(file, sizeof file, "%s.probe%zu.", stem, p);
        if ((r = write_chain(c, dir, file, "radiance.exr", &pr->radiance, "radiance", embed ? &blobs[ri] : NULL,
                             names[ri], sizeof names[ri], err)) != BN_OK)
            break;
        set_resource(&root.resources[ri], c->level.doc, &e, blobs, names[ri], embed, ri);
        ep->radiance = (int)ri++;
        ep->name = (char *)d->name;
        memcpy(ep->position, d->probe_position, sizeof ep->position);
        ep->size = pr->radiance.level[0].size;
        ep->levels = pr->radiance.levels;
        ep->far_distance = pr->far_distance;
        ep->has_influence = 1;
        memcpy(ep->influence_min, pr->influence_min, sizeof ep->influence_min);
        memcpy(ep->influence_max, pr->influence_max, sizeof ep->influence_max);
        if (pr->specular.levels) {
            if ((r = write_chain(c, dir, file, "specular.exr", &pr->specular, "specular", embed ? &blobs[ri] : NULL,
                                 names[ri], sizeof names[ri], err)) != BN_OK)
                break;
            set_resource(&root.resources[ri], c->level.doc, &e, blobs, names[ri], embed, ri);
            ep->has_specular = 1;
            ep->specular.resource = (int)ri++;
            ep->specular.size = pr->specular.level[0].size;
            ep->specular.levels = pr->specular.levels;
            ep->specular.roughness = pr->specular_roughness;
        }
        c->dynamic[pr->dynamic].probe_index = (int)p;
    }
    if (r != BN_OK)
        goto done;
    root.resource_count = ri;
    root.probe_count = c->probe_count;
    /* VPL accessors */
    bn_gltf_new_accessor acc[3];
    size_t nacc = 0;
    if (c->stats && !c->need_vpl_output)
        c->stats->vpls_written = 0; /* the clustered set stays out of the output */
    if (c->need_vpl_output && c->vpls_out.count > 0) {
        const char *an[3] = {"BURNISH_metals VPL position", "BURNISH_metals VPL normal", "BURNISH_metals VPL flux"};
        const float *data[3] = {c->vpls_out.position, c->vpls_out.normal, c->vpls_out.flux};
        for (int k = 0; k < 3; k++) {
            acc[k].data = data[k];
            acc[k].count = c->vpls_out.count;
            acc[k].components = 3;
            acc[k].name = an[k];
        }
        nacc = 3;
        root.vpls.present = 1;
        root.vpls.position = (int)v->accessor_count;
        root.vpls.normal = (int)v->accessor_count + 1;
        root.vpls.flux = (int)v->accessor_count + 2;
        root.vpls.clamp_distance = c->vpl_clamp;
        root.vpls.paths = (double)c->desc->vpl_paths;
        root.vpls.bake_count = (double)(c->vpls_all.count > c->vpls_out.count ? c->vpls_all.count : c->vpls_out.count);
    }
    root.bake = bake_report_json(c, 0);
    root_json = json_text(bn_ext_build_root(&root), err);
    bn_json_free(root.bake);
    root.bake = NULL;
    if (!root_json) {
        r = err->code ? err->code : BN_ERR_INTERNAL;
        goto done;
    }
    /* materials */
    for (size_t m = 0; m < c->metal_count; m++) {
        const bake_metal *bm = &c->metals[m];
        material_json[bm->gltf_index] = json_text(bn_ext_build_material(&bm->ext), err);
        if (!material_json[bm->gltf_index]) {
            r = err->code ? err->code : BN_ERR_INTERNAL;
            goto done;
        }
        const bn_gltf_material *g = &v->materials[bm->gltf_index];
        for (int ch = 0; ch < 3; ch++)
            base[bm->gltf_index][ch] = bm->fallback_f0[ch];
        base[bm->gltf_index][3] = g->base_color[3];
        /* with a base colour texture the factor multiplies it: keep the author's */
        base_set[bm->gltf_index] = g->base_color_texture.texture < 0;
    }
    /* nodes: each dynamic root says dynamic, and its probe; an instanced one
     * the probe of each instance (instanceProbes) */
    for (size_t i = 0; i < c->dynamic_count && r == BN_OK; i++) {
        int node = c->dynamic[i].node;
        if (node_json[node])
            continue; /* the node's objects are written together */
        bn_ext_node n = {1, 1, -1};
        size_t inst = 0, probed = 0;
        for (size_t k = i; k < c->dynamic_count && c->dynamic[k].node == node; k++) {
            if (c->dynamic[k].instance < 0)
                n.probe = c->dynamic[k].probe_index;
            else
                inst++, probed += c->dynamic[k].probe_index >= 0;
        }
        bn_json *nj = bn_ext_build_node(&n);
        if (nj && inst && probed == inst) {
            bn_json *ip = bn_json_new(BN_JSON_ARRAY);
            int ok = ip != NULL;
            for (size_t k = i; k < c->dynamic_count && c->dynamic[k].node == node; k++)
                if (c->dynamic[k].instance >= 0)
                    ok &= bn_json_push(ip, bn_json_new_number(c->dynamic[k].probe_index));
            if (!ok)
                bn_json_free(ip);
            if (!ok || !bn_json_set(nj, "instanceProbes", ip)) {
                bn_json_free(nj);
                nj = NULL;
            }
        }
        node_json[node] = json_text(nj, err);
        if (!node_json[node]) {
            r = err->code ? err->code : BN_ERR_INTERNAL;
            goto done;
        }
    }
    e.root_extension_json = root_json;
    e.material_extension_json = (const char *const *)material_json;
    e.base_color = (const double(*)[4])base;
    e.base_color_set = base_set;
    e.node_extension_json = (const char *const *)node_json;
    e.new_accessors = acc;
    e.new_accessor_count = nacc;
    e.draco = c->desc->draco;
    e.draco_fallback = c->desc->draco_fallback;
    e.compression = (bn_gltf_compression)c->desc->compression;
    e.generator = NULL;
    e.content_names = 1;
    r = bn_gltf_save(c->level.doc, &e, c->desc->output, err);
    if (r == BN_OK)
        r = bake_output_finish(c, err);
    if (c->switched) {
        size_t total = 0;
        for (size_t i = 0; i < c->output_count; i++) {
            struct stat st;
            if (stat(c->outputs[i], &st) == 0)
                total += (size_t)st.st_size;
        }
        c->stats->output_bytes = total;
        c->stats->files_written = (int)c->output_count;
        c->stats->probes = c->probe_count;
    }
done:
    if (r != BN_OK && !c->switched)
        bake_output_abort(c);
    free(root.resources);
    free(root.probes);
    free(names);
    if (blobs)
        for (size_t i = 0; i < nres; i++)
            free((void *)blobs[i].data);
    free(blobs);
    free(root_json);
    if (material_json)
        for (size_t m = 0; m < v->material_count; m++)
            free(material_json[m]);
    free(material_json);
    if (node_json)
        for (size_t n = 0; n < v->node_count; n++)
            free(node_json[n]);
    free(node_json);
    free(base);
    free(base_set);
    return r;
}
