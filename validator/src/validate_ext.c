/* validate_ext.c: the BURNISH_metals rules (spec/BURNISH_metals/README.md
 * #validation-rules): the declaration, the root, virtual lights, probe
 * images (bn_probe_check.h), materials and their Fresnel consistency, dynamic
 * coverage. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "bn/bn_csv.h"
#include "bn/bn_exr.h"
#include "bn/bn_ext.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_json.h"
#include "bn/bn_math.h"
#include "bn/bn_probe_check.h"
#include "bn/bn_uri.h"
#include "validate.h"

/* ---- the extension ---- */

static int list_has(const bn_json *list, const char *name, const bn_json **at)
{
    for (size_t i = 0; i < bn_json_count(list); i++)
        if (bn_json_string(list->items[i]) && strcmp(list->items[i]->string, name) == 0) {
            if (at)
                *at = list->items[i];
            return 1;
        }
    return 0;
}

static void check_declaration(vctx *v, int used_anywhere)
{
    const bn_json *used = bn_json_get(v->doc, "extensionsUsed"), *req = bn_json_get(v->doc, "extensionsRequired");
    v->rep->info.extension_used = list_has(used, BN_EXT_NAME, NULL);
    if (used_anywhere && !v->rep->info.extension_used)
        vld_issue(v, BN_DIAG_UNDECLARED_EXTENSION, used ? used : v->doc, "BURNISH_metals is used but not in extensionsUsed");
    const bn_json *at;
    if (list_has(req, BN_EXT_NAME, &at))
        vld_issue(v, BN_DIAG_EXTENSION_REQUIRED, at, "BURNISH_metals must not be required: core glTF renders without it");
}

static void check_vpls(vctx *v)
{
    const bn_ext_vpls *vp = &v->root.vpls;
    if (!vp->present)
        return;
    const bn_json *vl = bn_json_get(vld_ext_of(v->doc), "virtualLights");
    size_t n[3] = {0, 0, 0}, st[3] = {12, 12, 12};
    const uint8_t *d[3] = {NULL, NULL, NULL};
    int idx[3] = {vp->position, vp->normal, vp->flux};
    static const char *keys[3] = {"position", "normal", "flux"};
    for (int k = 0; k < 3; k++)
        if (idx[k] >= 0)
            d[k] = vld_vec3f_data(v, idx[k], bn_json_get(vl, keys[k]), &n[k], &st[k]);
    if (!d[0] || !d[1] || !d[2])
        return;
    if (n[0] != n[1] || n[0] != n[2]) {
        vld_issue(v, BN_DIAG_VPL_COUNT_MISMATCH, vl, "position/normal/flux counts %zu/%zu/%zu differ", n[0], n[1], n[2]);
        return;
    }
    v->rep->info.virtual_lights = n[0];
    if (vp->bake_count > 0 && vp->bake_count < (double)n[0])
        vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, bn_json_get(vl, "bakeCount"), "bakeCount %.0f < %zu virtual lights",
              vp->bake_count, n[0]);
    int bad_finite = 0, bad_flux = 0, bad_norm = 0, unsorted = 0;
    double prev_y = INFINITY;
    for (size_t i = 0; i < n[0]; i++) {
        float p[3], nn[3], f[3];
        memcpy(p, d[0] + i * st[0], 12);
        memcpy(nn, d[1] + i * st[1], 12);
        memcpy(f, d[2] + i * st[2], 12);
        int finite = 1;
        for (int c = 0; c < 3; c++)
            finite &= isfinite(p[c]) && isfinite(nn[c]) && isfinite(f[c]);
        if (!finite) {
            if (!bad_finite++)
                vld_issue(v, BN_DIAG_VPL_NOT_FINITE, vl, "virtual light %zu has a NaN or infinity", i);
            continue;
        }
        if ((f[0] < 0 || f[1] < 0 || f[2] < 0) && !bad_flux++)
            vld_issue(v, BN_DIAG_VPL_NEGATIVE_FLUX, vl, "virtual light %zu has flux (%g, %g, %g)", i, f[0], f[1], f[2]);
        double len = sqrt((double)nn[0] * nn[0] + (double)nn[1] * nn[1] + (double)nn[2] * nn[2]);
        if (fabs(len - 1.0) > 1e-3 && !bad_norm++)
            vld_issue(v, BN_DIAG_VPL_NORMAL_NOT_UNIT, vl, "virtual light %zu: |normal| = %g", i, len);
        double y = bn_luminance_f(f);
        if (y > prev_y * (1.0 + 1e-6) && !unsorted++)
            vld_issue(v, BN_DIAG_VPL_NOT_SORTED, vl, "virtual light %zu is brighter (Y %g) than the one before (Y %g)", i, y, prev_y);
        prev_y = y;
    }
}

/* Rule 55: instanceProbes has one probe per EXT_mesh_gpu_instancing instance
 * (types and index ranges: bn_ext_parse_node). Marks the probes used. */
static void check_instance_probes(vctx *v, size_t node, const bn_json *e)
{
    const bn_json *ip = bn_json_get(e, "instanceProbes");
    if (!ip || ip->type != BN_JSON_ARRAY || ip->count == 0)
        return;
    for (size_t k = 0; k < ip->count; k++)
        if (vld_is_index(ip->items[k]) && (size_t)ip->items[k]->number < v->root.probe_count)
            v->probe_used[(size_t)ip->items[k]->number] = 1;
    const bn_json *inst = bn_json_get(bn_json_get(vld_item(v->doc, "nodes", node), "extensions"), "EXT_mesh_gpu_instancing");
    if (!inst) {
        vld_issue(v, BN_DIAG_INSTANCE_PROBES, ip, "node %zu has instanceProbes but no EXT_mesh_gpu_instancing", node);
        return;
    }
    size_t n = vld_instance_count(v, node);
    if (n > 0 && ip->count != n)
        vld_issue(v, BN_DIAG_INSTANCE_PROBES, ip, "instanceProbes has %zu items, but node %zu has %zu instances", ip->count, node,
                  n);
}

/* Read a resource's chain; NULL-safe. 0 on success. */
static int read_resource(vctx *v, size_t r, bn_cube_chain *chain, bn_exr_read_info *info)
{
    const bn_json *res = bn_json_at(bn_json_get(vld_ext_of(v->doc), "resources"), r);
    const bn_ext_resource *er = &v->root.resources[r];
    uint8_t *data = NULL;
    size_t size = 0;
    int owned = 0;
    if (er->uri) {
        if (vld_load_uri(v, er->uri, bn_json_get(res, "uri"), BN_DIAG_RESOURCE_UNREADABLE, &data, &size) != 0)
            return -1;
        owned = 1;
    } else if (er->buffer_view >= 0) {
        const bn_json *bv = vld_item(v->doc, "bufferViews", (size_t)er->buffer_view);
        int b = vld_index_member(bv, "buffer");
        size_t off, len, end;
        if (b < 0 || (size_t)b >= v->buffer_count || !v->buffers[b].ok || vld_size_member(bv, "byteOffset", 0, &off) ||
            vld_size_member(bv, "byteLength", 0, &len) || !bn_size_add(off, len, &end) || end > v->buffers[b].size) {
            vld_issue(v, BN_DIAG_RESOURCE_UNREADABLE, res, "resource %zu: its bufferView cannot be read", r);
            return -1;
        }
        data = v->buffers[b].data + off;
        size = len;
    } else {
        return -1;
    }
    bn_error err = {0};
    char name[64];
    snprintf(name, sizeof name, "resource %zu", r);
    bn_result rr = bn_exr_read_cube_chain_mem(data, size, name, chain, info, &err);
    if (owned)
        free(data);
    if (rr != BN_OK) {
        vld_issue(v, strstr(err.msg, "not finite") ? BN_DIAG_PROBE_IMAGE_NOT_FINITE : BN_DIAG_RESOURCE_NOT_EXR, res, "%s",
              err.msg);
        return -1;
    }
    return 0;
}

typedef struct probe_fault_ctx {
    vctx *v;
    const bn_json *at;
    int resource;
} probe_fault_ctx;

static void probe_fault(void *user, bn_diag_id id, const char *msg)
{
    const probe_fault_ctx *f = user;
    /* the report's wording: "resource 2 has 3 levels ...", "resource 2 level 0 texel 5: ...",
     * "resource 2: a radiance chain needs ..." */
    const char *sep = id == BN_DIAG_PROBE_IMAGE_SIZE ? " has " : id == BN_DIAG_RESOURCE_NOT_EXR ? ": " : " ";
    vld_issue(f->v, id, f->at, "resource %d%s%s", f->resource, sep, msg);
}

/* Rules 30, 32, 33 (bn_probe_check.h, shared with the runtime loader). Each
 * resource is decoded once, however many probes name it, and checked
 * against each of them (linear in probes + resources; an unreferenced
 * resource is still read). */
static void check_probe_images(vctx *v)
{
    const bn_json *probes = bn_json_get(vld_ext_of(v->doc), "probes");
    const size_t nr = v->root.resource_count, np = v->root.probe_count;
    /* the (probe, chain) pairs of every resource, as a list per resource */
    size_t *head = bn_calloc_array(nr ? nr : 1, sizeof *head), *next = bn_calloc_array(2 * np + 1, sizeof *next);
    if (!head || !next) {
        free(head);
        free(next);
        return;
    }
    for (size_t r = 0; r < nr; r++)
        head[r] = SIZE_MAX;
    for (size_t k = 2 * np; k-- > 0;) {
        const bn_ext_probe *pr = &v->root.probes[k / 2];
        int r = k % 2 == 0 ? pr->radiance : (pr->has_specular ? pr->specular.resource : -1);
        if (r < 0 || (size_t)r >= nr)
            continue;
        next[k] = head[r];
        head[r] = k;
    }
    for (size_t r = 0; r < nr; r++) {
        bn_cube_chain c;
        if (read_resource(v, r, &c, NULL) != 0)
            continue;
        for (size_t k = head[r]; k != SIZE_MAX; k = next[k]) {
            const bn_ext_probe *pr = &v->root.probes[k / 2];
            const int which = (int)(k % 2);
            int want_size = which == 0 ? pr->size : pr->specular.size;
            int want_levels = which == 0 ? pr->levels : pr->specular.levels;
            if (!want_size || !want_levels)
                continue;
            const bn_json *pj = bn_json_at(probes, k / 2);
            const bn_json *at = which == 0 ? bn_json_get(pj, "radiance") : bn_json_get(bn_json_get(pj, "specular"), "resource");
            bn_probe_chain_want want = {want_size, want_levels, which == 0, pr->far_distance};
            probe_fault_ctx fc = {v, at, (int)r};
            bn_probe_chain_check(&c, &want, 0, probe_fault, &fc);
        }
        bn_cube_chain_free(&c);
    }
    free(head);
    free(next);
}

static int subtree_has_mesh(vctx *v, size_t n, int depth)
{
    const bn_json *node = vld_item(v->doc, "nodes", n);
    if (!node || depth > 256)
        return 0;
    if (bn_json_get(node, "mesh"))
        return 1;
    const bn_json *ch = bn_json_get(node, "children");
    for (size_t k = 0; k < bn_json_count(ch); k++)
        if (vld_is_index(ch->items[k]) && (size_t)ch->items[k]->number < v->n_nodes &&
            subtree_has_mesh(v, (size_t)ch->items[k]->number, depth + 1))
            return 1;
    return 0;
}

/* Rule 40: per channel, max over mu_m = m / 2048 of |model - exact(ior, extinction)|
 * <= 0.05 + maxError (maxError 0 when absent). A LUT is read whole (up to 256
 * entries) and evaluated from its own table. */
static void check_fresnel_consistency(vctx *v, size_t i, const bn_json *mj, bn_ext_material *m)
{
    if (m->fresnel.kind == BN_FRESNEL_INVALID || m->fresnel.kind == BN_FRESNEL_CONDUCTOR || !m->nk_valid)
        return;
    const bn_json *fj = bn_json_get(mj, "fresnel");
    double lut[3][BN_EXT_LUT_MAX];
    int lut_n = 0;
    if (m->fresnel.kind == BN_FRESNEL_LUT) {
        if (m->lut_accessor < 0)
            return;
        const bn_json *lj = bn_json_get(fj, "lut");
        size_t n, st;
        const uint8_t *d = vld_vec3f_data(v, m->lut_accessor, lj, &n, &st);
        if (!d)
            return;
        if (n < BN_EXT_LUT_MIN || n > BN_EXT_LUT_MAX) {
            vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, lj, "a Fresnel LUT has %d..%d entries, accessor %d has %zu", BN_EXT_LUT_MIN,
                  BN_EXT_LUT_MAX, m->lut_accessor, n);
            return;
        }
        for (size_t e = 0; e < n; e++) {
            float f[3];
            memcpy(f, d + e * st, 12);
            for (int c = 0; c < 3; c++) {
                double hi = m->fresnel.f0[c] > 1.0 ? m->fresnel.f0[c] : 1.0;
                if (!(f[c] >= 0.0f && f[c] <= hi)) {
                    vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, lj, "LUT entry %zu channel %d = %g is outside [0, max(1, F0)]", e, c,
                          f[c]);
                    return;
                }
                lut[c][e] = f[c];
            }
        }
        lut_n = (int)n;
    }
    double tol = BN_EXT_FRESNEL_CONSISTENCY + (m->max_error > 0 ? m->max_error : 0.0);
    for (int c = 0; c < 3; c++) {
        double worst = 0, at = 0;
        for (int s = 0; s <= 2048; s++) {
            double mu = s / 2048.0;
            double F = lut_n ? bn_fresnel_lut_d(lut[c], lut_n, mu) : bn_fresnel_model_eval_d(&m->fresnel, c, mu);
            double d = fabs(F - bn_fresnel_conductor_d(m->ior[c], m->extinction[c], mu));
            if (!(d <= worst)) {
                worst = isnan(d) ? INFINITY : d;
                at = mu;
            }
        }
        if (worst > tol) {
            vld_issue(v, BN_DIAG_FRESNEL_INCONSISTENT, fj,
                  "material %zu channel %d: the %s model differs from the exact Fresnel of ior %g, extinction %g by %.4f at mu = %.4f (> %.4f)",
                  i, c, bn_fresnel_kind_name(m->fresnel.kind), m->ior[c], m->extinction[c], worst, at, tol);
            break;
        }
    }
}

/* Rules 44 and 45. Dynamic: a node marked dynamic, a node an animation
 * targets, and their subtrees. A dynamic node with a mesh that no probe covers
 * (a probe on the node itself or an ancestor) renders with core PBR. */
static void check_dynamic_coverage(vctx *v)
{
    size_t n = v->n_nodes;
    int *parent = bn_calloc_array(n ? n : 1, sizeof(int));
    char *animated = bn_calloc_array(n ? n : 1, 1);
    if (!parent || !animated) {
        free(parent);
        free(animated);
        return;
    }
    for (size_t i = 0; i < n; i++)
        parent[i] = -1;
    for (size_t i = 0; i < n; i++) {
        const bn_json *ch = bn_json_get(vld_item(v->doc, "nodes", i), "children");
        for (size_t k = 0; k < bn_json_count(ch); k++)
            if (vld_is_index(ch->items[k]) && (size_t)ch->items[k]->number < n && parent[(size_t)ch->items[k]->number] < 0 &&
                (size_t)ch->items[k]->number != i)
                parent[(size_t)ch->items[k]->number] = (int)i;
    }
    for (size_t a = 0; a < v->n_animations; a++) {
        const bn_json *channels = bn_json_get(vld_item(v->doc, "animations", a), "channels");
        for (size_t k = 0; k < bn_json_count(channels); k++) {
            const bn_json *node = bn_json_get(bn_json_get(channels->items[k], "target"), "node");
            if (vld_is_index(node) && (size_t)node->number < n)
                animated[(size_t)node->number] = 1;
        }
    }
    for (size_t i = 0; i < n; i++) {
        const bn_json *node = vld_item(v->doc, "nodes", i), *e = vld_ext_of(node);
        if (v->nodes[i].probe >= 0 && !subtree_has_mesh(v, i, 0))
            vld_issue(v, BN_DIAG_NODE_PROBE_NO_MESH, bn_json_get(e, "probe"), "node %zu has a probe but no mesh in its subtree", i);
        const bn_json *mj = bn_json_get(node, "mesh");
        if (!vld_is_index(mj) || (size_t)mj->number >= v->n_meshes)
            continue;
        /* only meshes that use a material with the extension need a probe */
        int metal = 0;
        const bn_json *prims = bn_json_get(vld_item(v->doc, "meshes", (size_t)mj->number), "primitives");
        for (size_t p = 0; p < bn_json_count(prims); p++) {
            const bn_json *mat = bn_json_get(prims->items[p], "material");
            metal |= vld_is_index(mat) && (size_t)mat->number < v->n_materials && v->materials[(size_t)mat->number].present;
        }
        if (!metal)
            continue;
        int dynamic = 0, covered = 0;
        size_t steps = 0;
        for (int p = (int)i; p >= 0 && steps++ <= n; p = parent[p]) {
            dynamic |= v->nodes[p].dynamic || animated[p];
            covered |= v->nodes[p].probe >= 0;
        }
        if (dynamic && !covered)
            vld_issue(v, BN_DIAG_DYNAMIC_WITHOUT_PROBE, e ? e : node, "dynamic node %zu has a mesh but no probe covers it: it renders with core PBR", i);
    }
    free(parent);
    free(animated);
}

void vld_check_extension(vctx *v)
{
    const bn_json *root_ext = vld_ext_of(v->doc);
    int used_anywhere = root_ext != NULL;
    bn_ext_parse_ctx pc = {vld_sink, v, "", {v->n_accessors, v->n_views, v->n_nodes, v->n_materials}};
    bn_ext_parse_root(&pc, root_ext, &v->root);
    v->rep->info.probes = v->root.probe_count;
    v->rep->info.resources = v->root.resource_count;
    if (v->root.present)
        snprintf(v->rep->info.version, sizeof v->rep->info.version, "%d.%d", v->root.version_major, v->root.version_minor);
    v->materials = bn_calloc_array(v->n_materials ? v->n_materials : 1, sizeof *v->materials);
    v->nodes = bn_calloc_array(v->n_nodes ? v->n_nodes : 1, sizeof *v->nodes);
    v->probe_used = bn_calloc_array(v->root.probe_count ? v->root.probe_count : 1, sizeof(int));
    if (!v->materials || !v->nodes || !v->probe_used)
        return;
    for (size_t i = 0; i < v->n_materials; i++) {
        const bn_json *mat = vld_item(v->doc, "materials", i), *e = vld_ext_of(mat);
        bn_ext_parse_material(&pc, e, &v->materials[i]);
        if (!e)
            continue;
        used_anywhere = 1;
        v->rep->info.metal_materials++;
        bn_ext_material *m = &v->materials[i];
        check_fresnel_consistency(v, i, e, m);
        const bn_json *pbr = bn_json_get(mat, "pbrMetallicRoughness");
        double metallic = vld_num_or(pbr, "metallicFactor", 1.0);
        if (metallic != 1.0)
            vld_issue(v, BN_DIAG_METALLIC_NOT_ONE, pbr ? pbr : mat, "material %zu has the extension but metallicFactor %g", i, metallic);
        if (m->fresnel.kind != BN_FRESNEL_INVALID && !bn_json_get(pbr, "baseColorTexture")) {
            double f0[3], bc[4] = {1, 1, 1, 1};
            bn_ext_material_f0(m, f0);
            const bn_json *bcf = bn_json_get(pbr, "baseColorFactor");
            for (size_t c = 0; c < 4 && c < bn_json_count(bcf); c++)
                bc[c] = bn_json_number_or(bcf->items[c], 1.0);
            for (int c = 0; c < 3; c++) {
                double want = f0[c] < 0 ? 0 : (f0[c] > 1 ? 1 : f0[c]);
                if (fabs(bc[c] - want) > 0.01) {
                    vld_issue(v, BN_DIAG_BASE_COLOR_FALLBACK, bcf ? bcf : (pbr ? pbr : mat),
                          "material %zu: baseColorFactor[%d] = %g, the fallback should be F0 %.4f", i, c, bc[c], want);
                    break;
                }
            }
        }
    }
    for (size_t i = 0; i < v->n_nodes; i++) {
        const bn_json *e = vld_ext_of(vld_item(v->doc, "nodes", i));
        bn_ext_parse_node(&pc, e, v->root.probe_count, &v->nodes[i]);
        if (e)
            used_anywhere = 1;
        if (v->nodes[i].probe >= 0)
            v->probe_used[v->nodes[i].probe] = 1;
        check_instance_probes(v, i, e);
    }
    check_declaration(v, used_anywhere);
    check_dynamic_coverage(v);
    const bn_json *probes = bn_json_get(root_ext, "probes");
    for (size_t p = 0; p < v->root.probe_count; p++)
        if (!v->probe_used[p])
            vld_issue(v, BN_DIAG_PROBE_UNUSED, bn_json_at(probes, p), "no node refers to probe %zu", p);
    check_vpls(v);
    check_probe_images(v);
}

