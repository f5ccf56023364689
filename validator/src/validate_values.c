/* validate_values.c: the core glTF value rules the Khronos glTF-Validator's
 * schema checks catch, for the parts burnish reads: number ranges and array
 * lengths of materials (factors, texture infos, KHR_texture_transform,
 * KHR_materials_emissive_strength), nodes (matrix, TRS, weights), meshes
 * (morph target counts), KHR_lights_punctual lights, and the TEXCOORD_n a
 * material's textures read, accessor bounds and sparse storage, sampler and
 * primitive enums (spec/BURNISH_metals/README.md, rules 8 to 12, 16 to 18,
 * 48 to 50). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "bn/bn_json.h"
#include "validate.h"

/* ---- helpers ---- */

static int in_range(double x, double lo, double hi, int flags)
{
    int lo_ok = (flags & VLD_LO_OPEN) ? x > lo : x >= lo;
    int hi_ok = (flags & VLD_HI_OPEN) ? x < hi : x <= hi;
    return lo_ok && hi_ok;
}

static void range_text(char *buf, size_t cap, double lo, double hi, int flags)
{
    if (isinf(hi))
        snprintf(buf, cap, "%s %g", (flags & VLD_LO_OPEN) ? ">" : ">=", lo);
    else
        snprintf(buf, cap, "in %s%g, %g%s", (flags & VLD_LO_OPEN) ? "(" : "[", lo, hi, (flags & VLD_HI_OPEN) ? ")" : "]");
}

/* One number value (a member or an array item, named `what`). */
static int check_number_value(vctx *v, const bn_json *j, const char *what, double lo, double hi, int flags, double *out)
{
    if (j->type != BN_JSON_NUMBER) {
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, j, "%s must be a number", what);
        return -1;
    }
    if (j->non_finite) {
        vld_issue(v, BN_DIAG_NON_FINITE_NUMBER, j, "%s overflows to infinity", what);
        return -1;
    }
    if (!in_range(j->number, lo, hi, flags)) {
        char r[64];
        range_text(r, sizeof r, lo, hi, flags);
        vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, j, "%s = %g must be %s", what, j->number, r);
        return -1;
    }
    if (out)
        *out = j->number;
    return 1;
}

int vld_number(vctx *v, const bn_json *obj, const char *key, double lo, double hi, int flags, double *out)
{
    const bn_json *j = bn_json_get(obj, key);
    if (!j)
        return 0;
    char what[80];
    snprintf(what, sizeof what, "\"%s\"", key);
    return check_number_value(v, j, what, lo, hi, flags, out);
}

int vld_numbers(vctx *v, const bn_json *obj, const char *key, size_t n, double lo, double hi, int flags, double *out)
{
    const bn_json *j = bn_json_get(obj, key);
    if (!j)
        return 0;
    if (j->type != BN_JSON_ARRAY) {
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, j, "\"%s\" must be an array of numbers", key);
        return -1;
    }
    if (n && j->count != n) {
        vld_issue(v, BN_DIAG_ARRAY_LENGTH, j, "\"%s\" has %zu items, needs %zu", key, j->count, n);
        return -1;
    }
    int ok = 1;
    for (size_t i = 0; i < j->count; i++) {
        char what[96];
        snprintf(what, sizeof what, "\"%s\"[%zu]", key, i);
        if (check_number_value(v, j->items[i], what, lo, hi, flags, (out && n) ? &out[i] : NULL) < 0)
            ok = 0;
    }
    return ok ? 1 : -1;
}

int vld_enum(vctx *v, const bn_json *obj, const char *key, const char *const *allowed)
{
    const bn_json *j = bn_json_get(obj, key);
    if (!j)
        return -1;
    if (j->type != BN_JSON_STRING) {
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, j, "\"%s\" must be a string", key);
        return -1;
    }
    for (int i = 0; allowed[i]; i++)
        if (strcmp(j->string, allowed[i]) == 0)
            return i;
    vld_issue(v, BN_DIAG_ENUM_VALUE, j, "\"%s\" = \"%.60s\" is not an allowed value", key, j->string);
    return -1;
}

/* An optional object member: NULL when absent; TYPE_MISMATCH when not an object. */
const bn_json *vld_object(vctx *v, const bn_json *obj, const char *key)
{
    const bn_json *j = bn_json_get(obj, key);
    if (!j)
        return NULL;
    if (j->type != BN_JSON_OBJECT) {
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, j, "\"%s\" must be an object", key);
        return NULL;
    }
    return j;
}

/* An optional index-valued member whose range is checked elsewhere (texCoord):
 * TYPE_MISMATCH unless an integer >= 0; returns the value or `def`. */
static int index_value(vctx *v, const bn_json *obj, const char *key, int def)
{
    const bn_json *j = bn_json_get(obj, key);
    if (!j)
        return def;
    if (!vld_is_index(j)) {
        vld_issue(v, j->type == BN_JSON_NUMBER && j->non_finite ? BN_DIAG_NON_FINITE_NUMBER : BN_DIAG_TYPE_MISMATCH, j,
                  "\"%s\" must be an integer >= 0", key);
        return -1;
    }
    return (int)j->number;
}

/* ---- materials ---- */

/* The five texture infos of a core material, in this order. */
static const char *const tex_names[5] = {"baseColorTexture", "metallicRoughnessTexture", "normalTexture",
                                         "occlusionTexture", "emissiveTexture"};

static const bn_json *texture_info(const bn_json *m, int k)
{
    const bn_json *owner = k < 2 ? bn_json_get(m, "pbrMetallicRoughness") : m;
    const bn_json *t = bn_json_get(owner, tex_names[k]);
    return (t && t->type == BN_JSON_OBJECT) ? t : NULL;
}

/* The TEXCOORD set a texture info reads: KHR_texture_transform's texCoord
 * overrides the info's (docs/conventions.md §4); -1 when
 * unreadable (reported by check_texture_info). */
static int texture_texcoord(const bn_json *ti)
{
    const bn_json *tt = bn_json_get(bn_json_get(ti, "extensions"), "KHR_texture_transform");
    const bn_json *j = bn_json_get(tt, "texCoord");
    if (!j)
        j = bn_json_get(ti, "texCoord");
    if (!j)
        return 0;
    return vld_is_index(j) ? (int)j->number : -1;
}

static void check_texture_info(vctx *v, const bn_json *owner, const char *key)
{
    const bn_json *ti = vld_object(v, owner, key);
    if (!ti)
        return;
    if (!bn_json_get(ti, "index"))
        vld_issue(v, BN_DIAG_REQUIRED_MISSING, ti, "\"index\" is required");
    index_value(v, ti, "texCoord", 0);
    if (strcmp(key, "occlusionTexture") == 0)
        vld_number(v, ti, "strength", 0, 1, 0, NULL);
    if (strcmp(key, "normalTexture") == 0)
        vld_number(v, ti, "scale", -INFINITY, INFINITY, 0, NULL);
    const bn_json *tt = vld_object(v, vld_object(v, ti, "extensions"), "KHR_texture_transform");
    if (tt) {
        vld_numbers(v, tt, "offset", 2, -INFINITY, INFINITY, 0, NULL);
        vld_number(v, tt, "rotation", -INFINITY, INFINITY, 0, NULL);
        vld_numbers(v, tt, "scale", 2, -INFINITY, INFINITY, 0, NULL);
        index_value(v, tt, "texCoord", 0);
    }
}

void vld_check_material_values(vctx *v)
{
    static const char *const alpha_modes[] = {"OPAQUE", "MASK", "BLEND", NULL};
    for (size_t i = 0; i < v->n_materials; i++) {
        const bn_json *m = vld_item(v->doc, "materials", i);
        if (!m)
            continue;
        const bn_json *pbr = vld_object(v, m, "pbrMetallicRoughness");
        vld_numbers(v, pbr, "baseColorFactor", 4, 0, 1, 0, NULL);
        vld_number(v, pbr, "metallicFactor", 0, 1, 0, NULL);
        vld_number(v, pbr, "roughnessFactor", 0, 1, 0, NULL);
        check_texture_info(v, pbr, "baseColorTexture");
        check_texture_info(v, pbr, "metallicRoughnessTexture");
        check_texture_info(v, m, "normalTexture");
        check_texture_info(v, m, "occlusionTexture");
        check_texture_info(v, m, "emissiveTexture");
        vld_numbers(v, m, "emissiveFactor", 3, 0, 1, 0, NULL);
        vld_enum(v, m, "alphaMode", alpha_modes);
        vld_number(v, m, "alphaCutoff", 0, INFINITY, 0, NULL);
        const bn_json *ds = bn_json_get(m, "doubleSided");
        if (ds && ds->type != BN_JSON_BOOL)
            vld_issue(v, BN_DIAG_TYPE_MISMATCH, ds, "\"doubleSided\" must be a boolean");
        const bn_json *es = vld_object(v, vld_object(v, m, "extensions"), "KHR_materials_emissive_strength");
        vld_number(v, es, "emissiveStrength", 0, INFINITY, 0, NULL);
    }
}

/* ---- meshes: morph targets, TEXCOORD sets ---- */

/* The morph target count of mesh `mi` (its first primitive's); -1 unknown. */
static long mesh_targets(vctx *v, int mi)
{
    const bn_json *prims = bn_json_get(vld_item(v->doc, "meshes", (size_t)mi), "primitives");
    const bn_json *p0 = bn_json_at(prims, 0);
    if (!p0 || p0->type != BN_JSON_OBJECT)
        return -1;
    const bn_json *t = bn_json_get(p0, "targets");
    return t ? (t->type == BN_JSON_ARRAY ? (long)t->count : -1) : 0;
}

static int has_attribute(const bn_json *prim, const char *name)
{
    return bn_json_get(bn_json_get(prim, "attributes"), name) != NULL;
}

/* Whether an attribute accessor's format is one glTF 2.0 allows for its
 * semantic (the spec's "Meshes" table), or KHR_mesh_quantization adds when
 * `quant`. Semantics glTF does not define (custom "_NAME") take any format. */
static int attribute_format_ok(const char *sem, const char *type, int ct, int norm, int quant)
{
    int f = ct == 5126 && !norm;
    int un8_16 = norm && (ct == 5121 || ct == 5123);
    int any_int = ct == 5120 || ct == 5121 || ct == 5122 || ct == 5123;
    int sn8_16 = norm && (ct == 5120 || ct == 5122);
    if (strcmp(sem, "POSITION") == 0)
        return strcmp(type, "VEC3") == 0 && (f || (quant && any_int));
    if (strcmp(sem, "NORMAL") == 0)
        return strcmp(type, "VEC3") == 0 && (f || (quant && sn8_16));
    if (strcmp(sem, "TANGENT") == 0)
        return strcmp(type, "VEC4") == 0 && (f || (quant && sn8_16));
    if (strncmp(sem, "TEXCOORD_", 9) == 0)
        return strcmp(type, "VEC2") == 0 && (f || un8_16 || (quant && any_int));
    if (strncmp(sem, "COLOR_", 6) == 0)
        return (strcmp(type, "VEC3") == 0 || strcmp(type, "VEC4") == 0) && (f || un8_16);
    if (strncmp(sem, "JOINTS_", 7) == 0)
        return strcmp(type, "VEC4") == 0 && !norm && (ct == 5121 || ct == 5123);
    if (strncmp(sem, "WEIGHTS_", 8) == 0)
        return strcmp(type, "VEC4") == 0 && (f || un8_16);
    return 1;
}

/* The format of accessor `acc` ("VEC3", componentType, normalized); 0 when
 * unreadable (reported by the accessor checks). */
static int accessor_format(vctx *v, int acc, const char **type, int *ct, int *norm)
{
    const bn_json *a = vld_item(v->doc, "accessors", (size_t)acc);
    *type = bn_json_string(bn_json_get(a, "type"));
    const bn_json *c = bn_json_get(a, "componentType"), *n = bn_json_get(a, "normalized");
    if (!*type || !vld_is_index(c))
        return 0;
    *ct = (int)c->number;
    *norm = n && n->type == BN_JSON_BOOL && n->boolean;
    return 1;
}

static void check_primitive_formats(vctx *v, const bn_json *pr, int quant)
{
    const bn_json *attrs = bn_json_get(pr, "attributes");
    for (size_t k = 0; attrs && attrs->type == BN_JSON_OBJECT && k < attrs->count; k++) {
        const bn_json *j = attrs->items[k];
        const char *type;
        int ct, norm;
        if (!vld_is_index(j) || (size_t)j->number >= v->n_accessors || !accessor_format(v, (int)j->number, &type, &ct, &norm))
            continue;
        const bn_json *a = vld_item(v->doc, "accessors", (size_t)j->number);
        if (strcmp(attrs->keys[k], "POSITION") == 0 && (!bn_json_get(a, "min") || !bn_json_get(a, "max")))
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, j, "POSITION: accessor %.0f needs \"min\" and \"max\" (glTF 2.0)", j->number);
        if (!attribute_format_ok(attrs->keys[k], type, ct, norm, quant))
            vld_issue(v, BN_DIAG_ACCESSOR_TYPE, j, "%.40s: accessor %.0f is %s of componentType %d%s, which glTF%s does not allow",
                      attrs->keys[k], j->number, type, ct, norm ? " (normalized)" : "",
                      quant ? " with KHR_mesh_quantization" : "");
    }
    const bn_json *ix = bn_json_get(pr, "indices");
    const char *type;
    int ct, norm;
    if (vld_is_index(ix) && (size_t)ix->number < v->n_accessors && accessor_format(v, (int)ix->number, &type, &ct, &norm) &&
        (strcmp(type, "SCALAR") != 0 || norm || !(ct == 5121 || ct == 5123 || ct == 5125)))
        vld_issue(v, BN_DIAG_ACCESSOR_TYPE, ix, "indices: accessor %.0f must be SCALAR UNSIGNED_BYTE/SHORT/INT, not normalized",
                  ix->number);
}

static int uses_quantization(vctx *v)
{
    const bn_json *used = bn_json_get(v->doc, "extensionsUsed");
    for (size_t i = 0; i < bn_json_count(used); i++)
        if (bn_json_string(used->items[i]) && strcmp(used->items[i]->string, "KHR_mesh_quantization") == 0)
            return 1;
    return 0;
}

void vld_check_mesh_values(vctx *v)
{
    int quant = uses_quantization(v);
    for (size_t i = 0; i < v->n_meshes; i++) {
        const bn_json *me = vld_item(v->doc, "meshes", i);
        const bn_json *prims = bn_json_get(me, "primitives");
        if (!bn_json_is(prims, BN_JSON_ARRAY) || prims->count == 0)
            continue;
        long t0 = mesh_targets(v, (int)i);
        for (size_t p = 0; p < prims->count; p++) {
            const bn_json *pr = prims->items[p];
            if (pr->type != BN_JSON_OBJECT)
                continue;
            check_primitive_formats(v, pr, quant);
            const bn_json *t = bn_json_get(pr, "targets");
            if (t && t->type != BN_JSON_ARRAY)
                vld_issue(v, BN_DIAG_TYPE_MISMATCH, t, "\"targets\" must be an array");
            long tn = t ? (t->type == BN_JSON_ARRAY ? (long)t->count : -1) : 0;
            if (p > 0 && t0 >= 0 && tn >= 0 && tn != t0)
                vld_issue(v, BN_DIAG_MORPH_WEIGHTS, t ? t : pr, "primitive %zu has %ld morph targets, primitive 0 has %ld", p, tn,
                          t0);
            /* the TEXCOORD_n each texture of its material reads */
            int mi = vld_index_member(pr, "material");
            const bn_json *m = (mi >= 0 && (size_t)mi < v->n_materials) ? vld_item(v->doc, "materials", (size_t)mi) : NULL;
            for (int k = 0; m && k < 5; k++) {
                const bn_json *ti = texture_info(m, k);
                int tc = ti ? texture_texcoord(ti) : -1;
                char name[32];
                snprintf(name, sizeof name, "TEXCOORD_%d", tc);
                if (tc >= 0 && !has_attribute(pr, name))
                    vld_issue(v, BN_DIAG_INDEX_OUT_OF_RANGE, bn_json_get(pr, "material"),
                              "material %d's %s reads %s, which the primitive does not have", mi, tex_names[k], name);
            }
        }
        const bn_json *w = bn_json_get(me, "weights");
        if (vld_numbers(v, me, "weights", 0, -INFINITY, INFINITY, 0, NULL) > 0 && t0 >= 0 && (long)w->count != t0)
            vld_issue(v, BN_DIAG_MORPH_WEIGHTS, w, "%zu weights for %ld morph targets", w->count, t0);
    }
}

/* ---- nodes ---- */

/* |q| - 1 beyond this is not a unit quaternion: the Khronos glTF-Validator's
 * unit-length threshold (docs/conventions.md §4). */
#define VLD_UNIT_TOLERANCE 0.00674

void vld_check_node_values(vctx *v)
{
    for (size_t i = 0; i < v->n_nodes; i++) {
        const bn_json *n = vld_item(v->doc, "nodes", i);
        if (!n)
            continue;
        double q[4];
        vld_numbers(v, n, "matrix", 16, -INFINITY, INFINITY, 0, NULL);
        vld_numbers(v, n, "translation", 3, -INFINITY, INFINITY, 0, NULL);
        vld_numbers(v, n, "scale", 3, -INFINITY, INFINITY, 0, NULL);
        if (vld_numbers(v, n, "rotation", 4, -1, 1, 0, q) > 0) {
            double len = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
            if (fabs(len - 1.0) > VLD_UNIT_TOLERANCE)
                vld_issue(v, BN_DIAG_NODE_TRANSFORM, bn_json_get(n, "rotation"), "rotation is not a unit quaternion (|q| = %g)",
                          len);
        }
        const bn_json *mx = bn_json_get(n, "matrix");
        if (mx && (bn_json_get(n, "translation") || bn_json_get(n, "rotation") || bn_json_get(n, "scale")))
            vld_issue(v, BN_DIAG_NODE_TRANSFORM, mx, "a node has either \"matrix\" or translation/rotation/scale, not both");
        const bn_json *w = bn_json_get(n, "weights");
        if (vld_numbers(v, n, "weights", 0, -INFINITY, INFINITY, 0, NULL) > 0) {
            int mi = vld_index_member(n, "mesh");
            long t = (mi >= 0 && (size_t)mi < v->n_meshes) ? mesh_targets(v, mi) : -1;
            if (!bn_json_get(n, "mesh"))
                vld_issue(v, BN_DIAG_MORPH_WEIGHTS, w, "a node without a mesh has weights");
            else if (t >= 0 && (long)w->count != t)
                vld_issue(v, BN_DIAG_MORPH_WEIGHTS, w, "%zu weights for mesh %d's %ld morph targets", w->count, mi, t);
        }
    }
}

/* ---- KHR_lights_punctual ---- */

void vld_check_lights(vctx *v)
{
    static const char *const types[] = {"directional", "point", "spot", NULL};
    const double half_pi = 1.5707963267948966;
    const bn_json *lights = bn_json_get(bn_json_get(bn_json_get(v->doc, "extensions"), "KHR_lights_punctual"), "lights");
    if (lights && lights->type != BN_JSON_ARRAY) {
        vld_issue(v, BN_DIAG_TYPE_MISMATCH, lights, "\"lights\" must be an array");
        return;
    }
    for (size_t i = 0; i < bn_json_count(lights); i++) {
        const bn_json *l = lights->items[i];
        if (l->type != BN_JSON_OBJECT) {
            vld_issue(v, BN_DIAG_TYPE_MISMATCH, l, "a light must be an object");
            continue;
        }
        if (!bn_json_get(l, "type"))
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, l, "\"type\" is required");
        int type = vld_enum(v, l, "type", types);
        vld_numbers(v, l, "color", 3, 0, 1, 0, NULL);
        vld_number(v, l, "intensity", 0, INFINITY, 0, NULL);
        vld_number(v, l, "range", 0, INFINITY, VLD_LO_OPEN, NULL);
        const bn_json *spot = vld_object(v, l, "spot");
        if (type == 2 && !spot && !bn_json_get(l, "spot"))
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, l, "a spot light needs \"spot\"");
        if (!spot)
            continue;
        double inner = 0, outer = half_pi / 2;
        int ok_i = vld_number(v, spot, "innerConeAngle", 0, half_pi, VLD_HI_OPEN, &inner);
        int ok_o = vld_number(v, spot, "outerConeAngle", 0, half_pi, VLD_LO_OPEN, &outer);
        /* at outerConeAngle, as the Khronos validator points; the cone's object when both are defaults */
        const bn_json *at = bn_json_get(spot, "outerConeAngle");
        if (!at)
            at = bn_json_get(spot, "innerConeAngle");
        if (ok_i >= 0 && ok_o >= 0 && !(inner < outer))
            vld_issue(v, BN_DIAG_LIGHT_SPOT_ANGLES, at ? at : spot, "innerConeAngle %g is not below outerConeAngle %g", inner,
                      outer);
    }
}

/* ---- accessors: min/max, sparse storage; samplers; primitive modes ---- */

static int type_components(const char *t)
{
    static const struct { const char *n; int c; } types[] = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                                              {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
    for (size_t i = 0; t && i < sizeof types / sizeof types[0]; i++)
        if (strcmp(t, types[i].n) == 0)
            return types[i].c;
    return 0;
}

/* sparse.indices or sparse.values: a bufferView and the byte range it must hold. */
static void check_sparse_part(vctx *v, const bn_json *sparse, const bn_json *part, const char *what, size_t count,
                              size_t elem)
{
    if (!part) {
        if (!bn_json_get(sparse, what)) /* (a non-object was reported by vld_object) */
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, sparse, "sparse \"%s\" is required", what);
        return;
    }
    if (!bn_json_get(part, "bufferView"))
        vld_issue(v, BN_DIAG_REQUIRED_MISSING, part, "\"bufferView\" is required");
    int bvi = vld_ref(v, part, "bufferView", v->n_views, "bufferViews");
    size_t off = 0, need = 0;
    const bn_json *oj = bn_json_get(part, "byteOffset");
    if (vld_size_member(part, "byteOffset", 0, &off) != 0) {
        vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, oj, "\"byteOffset\" must be an integer >= 0");
        return;
    }
    if (bvi < 0 || elem == 0)
        return;
    double vlen = vld_num_or(vld_item(v->doc, "bufferViews", (size_t)bvi), "byteLength", 0);
    if (!bn_size_mul_add(count, elem, off, &need) || (double)need > vlen)
        vld_issue(v, BN_DIAG_ACCESSOR_OUT_OF_BOUNDS, part, "sparse %s need %zu x %zu bytes from offset %zu of bufferView %d (%.0f bytes)",
                  what, count, elem, off, bvi, vlen);
}

static size_t component_bytes(double ct)
{
    return (ct == 5120 || ct == 5121) ? 1 : (ct == 5122 || ct == 5123) ? 2 : (ct == 5125 || ct == 5126) ? 4 : 0;
}

void vld_check_accessor_values(vctx *v)
{
    for (size_t i = 0; i < v->n_accessors; i++) {
        const bn_json *a = vld_item(v->doc, "accessors", i);
        int comps = type_components(bn_json_string(bn_json_get(a, "type")));
        if (!a || !comps)
            continue; /* reported by vld_check_accessors */
        vld_numbers(v, a, "min", (size_t)comps, -INFINITY, INFINITY, 0, NULL);
        vld_numbers(v, a, "max", (size_t)comps, -INFINITY, INFINITY, 0, NULL);
        const bn_json *nj = bn_json_get(a, "normalized");
        if (nj && nj->type != BN_JSON_BOOL)
            vld_issue(v, BN_DIAG_TYPE_MISMATCH, nj, "\"normalized\" must be a boolean");
        else if (nj && nj->boolean && (vld_num_or(a, "componentType", 0) == 5126 || vld_num_or(a, "componentType", 0) == 5125))
            vld_issue(v, BN_DIAG_VALUE_OUT_OF_RANGE, nj, "a FLOAT or UNSIGNED_INT accessor cannot be normalized");
        const bn_json *sp = vld_object(v, a, "sparse");
        if (!sp)
            continue;
        double n = vld_num_or(a, "count", 0);
        double sc = 0;
        if (!bn_json_get(sp, "count"))
            vld_issue(v, BN_DIAG_REQUIRED_MISSING, sp, "\"count\" is required");
        if (vld_number(v, sp, "count", 1, n > 1 ? n : 1, 0, &sc) <= 0 || sc != floor(sc))
            continue;
        const bn_json *ix = vld_object(v, sp, "indices"), *vals = vld_object(v, sp, "values");
        size_t ics = 0;
        if (ix) {
            const bn_json *ct = bn_json_get(ix, "componentType");
            double c = vld_num_or(ix, "componentType", 0);
            if (!ct)
                vld_issue(v, BN_DIAG_REQUIRED_MISSING, ix, "\"componentType\" is required");
            else if (c != 5121 && c != 5123 && c != 5125)
                vld_issue(v, BN_DIAG_ENUM_VALUE, ct, "sparse indices are UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
            else
                ics = component_bytes(c);
        }
        check_sparse_part(v, sp, ix, "indices", (size_t)sc, ics);
        size_t elem = component_bytes(vld_num_or(a, "componentType", 0)) * (size_t)comps;
        check_sparse_part(v, sp, vals, "values", (size_t)sc, elem);
    }
}

void vld_check_samplers_modes(vctx *v)
{
    for (size_t i = 0; i < v->n_samplers; i++) {
        const bn_json *s = vld_item(v->doc, "samplers", i);
        static const struct { const char *key; int vals[6]; } enums[] = {
            {"magFilter", {9728, 9729}}, {"minFilter", {9728, 9729, 9984, 9985, 9986, 9987}},
            {"wrapS", {33071, 33648, 10497}}, {"wrapT", {33071, 33648, 10497}}};
        for (int k = 0; k < 4; k++) {
            const bn_json *j = bn_json_get(s, enums[k].key);
            if (!j)
                continue;
            int ok = 0;
            for (int e = 0; e < 6 && enums[k].vals[e]; e++)
                ok |= j->type == BN_JSON_NUMBER && j->number == enums[k].vals[e];
            if (!ok)
                vld_issue(v, j->type == BN_JSON_NUMBER ? BN_DIAG_ENUM_VALUE : BN_DIAG_TYPE_MISMATCH, j,
                          "\"%s\" is not one of glTF's values", enums[k].key);
        }
    }
    for (size_t i = 0; i < v->n_meshes; i++) {
        const bn_json *prims = bn_json_get(vld_item(v->doc, "meshes", i), "primitives");
        for (size_t p = 0; p < bn_json_count(prims); p++) {
            const bn_json *m = bn_json_get(prims->items[p], "mode");
            if (m && !(vld_is_index(m) && m->number <= 6))
                vld_issue(v, m->type == BN_JSON_NUMBER ? BN_DIAG_ENUM_VALUE : BN_DIAG_TYPE_MISMATCH, m,
                          "\"mode\" must be 0 to 6 (POINTS .. TRIANGLE_FAN)");
        }
    }
}
