/* bn_ext.c: BURNISH_metals parse (schema rules as diagnostics) and build.
 * The rules are spec/BURNISH_metals/README.md's "Validation rules"; each
 * check below names its diagnostic id. */
#include "bn/bn_ext.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "bn/bn_cubemap.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_metals.h"

typedef struct pctx {
    const bn_ext_parse_ctx *c;
    int errors;
} pctx;

__attribute__((format(printf, 4, 5))) static void emit(pctx *p, bn_diag_id id, const bn_json *at, const char *fmt,
                                                       ...)
{
    if (bn_diag_severity(id) == BN_SEV_ERROR)
        p->errors++;
    if (!p->c->emit)
        return;
    bn_diag d;
    memset(&d, 0, sizeof d);
    d.id = id;
    char ptr[256];
    bn_json_pointer(at, ptr, sizeof ptr);
    snprintf(d.pointer, sizeof d.pointer, "%s%s", p->c->prefix ? p->c->prefix : "", ptr);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d.message, sizeof d.message, fmt, ap);
    va_end(ap);
    p->c->emit(p->c->user, &d);
}

/* Pointer of a missing member: the object's pointer (the message names the key). */

static int is_int_value(const bn_json *v)
{
    return v && v->type == BN_JSON_NUMBER && !v->non_finite && v->number == floor(v->number) &&
           fabs(v->number) <= 9007199254740992.0;
}

/* Members allowed in every object (glTFProperty) plus a list. (Duplicate
 * member names are the validator's, over the whole document: validate_core.c.) */
static void check_members(pctx *p, const bn_json *obj, const char *const *allowed)
{
    for (size_t i = 0; i < obj->count; i++) {
        const char *k = obj->keys[i];
        if (strcmp(k, "extensions") == 0 || strcmp(k, "extras") == 0)
            continue;
        int ok = 0;
        for (const char *const *a = allowed; *a; a++)
            if (strcmp(*a, k) == 0)
                ok = 1;
        if (!ok)
            emit(p, BN_DIAG_UNEXPECTED_PROPERTY, obj->items[i], "\"%s\" is not a property of this object", k);
    }
}

static const bn_json *member(pctx *p, const bn_json *obj, const char *key, int required)
{
    const bn_json *v = bn_json_get(obj, key);
    if (!v && required)
        emit(p, BN_DIAG_REQUIRED_MISSING, obj, "\"%s\" is required", key);
    return v;
}

static int want_object(pctx *p, const bn_json *v, const char *what)
{
    if (!v)
        return 0;
    if (v->type != BN_JSON_OBJECT) {
        emit(p, BN_DIAG_TYPE_MISMATCH, v, "%s must be an object", what);
        return 0;
    }
    return 1;
}

/* A number in [lo, hi] (exclusive bounds when lo_open / hi_open). */
static int get_number(pctx *p, const bn_json *obj, const char *key, int required, double lo, int lo_open, double hi,
                      double *out)
{
    const bn_json *v = member(p, obj, key, required);
    if (!v)
        return 0;
    if (v->type != BN_JSON_NUMBER) {
        emit(p, BN_DIAG_TYPE_MISMATCH, v, "\"%s\" must be a number", key);
        return 0;
    }
    if (v->non_finite) {
        emit(p, BN_DIAG_NON_FINITE_NUMBER, v, "\"%s\" overflows to infinity", key);
        return 0;
    }
    double x = v->number;
    if ((lo_open ? !(x > lo) : !(x >= lo)) || !(x <= hi)) {
        emit(p, BN_DIAG_VALUE_OUT_OF_RANGE, v, "\"%s\" = %g is outside %s%g, %g]", key, x, lo_open ? "(" : "[", lo, hi);
        return 0;
    }
    *out = x;
    return 1;
}

static int get_integer(pctx *p, const bn_json *obj, const char *key, int required, double lo, double hi, double *out)
{
    const bn_json *v = member(p, obj, key, required);
    if (!v)
        return 0;
    if (v->type != BN_JSON_NUMBER || (!v->non_finite && !is_int_value(v))) {
        emit(p, BN_DIAG_TYPE_MISMATCH, v, "\"%s\" must be an integer", key);
        return 0;
    }
    if (v->non_finite) {
        emit(p, BN_DIAG_NON_FINITE_NUMBER, v, "\"%s\" overflows to infinity", key);
        return 0;
    }
    if (!(v->number >= lo && v->number <= hi)) {
        emit(p, BN_DIAG_VALUE_OUT_OF_RANGE, v, "\"%s\" = %.0f is outside [%.0f, %.0f]", key, v->number, lo, hi);
        return 0;
    }
    *out = v->number;
    return 1;
}

/* A glTFid into an array of `count` entries; -1 when absent or invalid. */
static int get_index(pctx *p, const bn_json *obj, const char *key, int required, size_t count, const char *array)
{
    const bn_json *v = member(p, obj, key, required);
    if (!v)
        return -1;
    if (v->type != BN_JSON_NUMBER || !is_int_value(v)) {
        emit(p, v->type == BN_JSON_NUMBER && v->non_finite ? BN_DIAG_NON_FINITE_NUMBER : BN_DIAG_TYPE_MISMATCH, v,
             "\"%s\" must be an index (an integer >= 0)", key);
        return -1;
    }
    if (v->number < 0) {
        emit(p, BN_DIAG_VALUE_OUT_OF_RANGE, v, "\"%s\" = %.0f: an index must be >= 0", key, v->number);
        return -1;
    }
    if (v->number >= (double)count) {
        emit(p, BN_DIAG_INDEX_OUT_OF_RANGE, v, "\"%s\" = %.0f, but %s has %zu entries", key, v->number, array, count);
        return -1;
    }
    return (int)v->number;
}

/* A number array of exactly n items, each in [lo, hi] (lo exclusive when
 * lo_open). range_id is the diagnostic for out-of-range items. */
static int get_vec(pctx *p, const bn_json *obj, const char *key, int required, size_t n, double lo, int lo_open,
                   double hi, bn_diag_id range_id, double *out)
{
    const bn_json *v = member(p, obj, key, required);
    if (!v)
        return 0;
    if (v->type != BN_JSON_ARRAY) {
        emit(p, BN_DIAG_TYPE_MISMATCH, v, "\"%s\" must be an array of %zu numbers", key, n);
        return 0;
    }
    if (v->count != n) {
        emit(p, BN_DIAG_ARRAY_LENGTH, v, "\"%s\" has %zu items, needs %zu", key, v->count, n);
        return 0;
    }
    int ok = 1;
    for (size_t i = 0; i < n; i++) {
        const bn_json *e = v->items[i];
        if (e->type != BN_JSON_NUMBER) {
            emit(p, BN_DIAG_TYPE_MISMATCH, e, "\"%s\"[%zu] must be a number", key, i);
            ok = 0;
        } else if (e->non_finite) {
            emit(p, BN_DIAG_NON_FINITE_NUMBER, e, "\"%s\"[%zu] overflows to infinity", key, i);
            ok = 0;
        } else if ((lo_open ? !(e->number > lo) : !(e->number >= lo)) || !(e->number <= hi)) {
            emit(p, range_id, e, "\"%s\"[%zu] = %g is outside %s%g, %g]", key, i, e->number, lo_open ? "(" : "[", lo, hi);
            ok = 0;
        } else {
            out[i] = e->number;
        }
    }
    return ok;
}

static char *dup_string(const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s);
    char *d = malloc(n + 1);
    if (d)
        memcpy(d, s, n + 1);
    return d;
}

static const char *get_string(pctx *p, const bn_json *obj, const char *key, int required)
{
    const bn_json *v = member(p, obj, key, required);
    if (!v)
        return NULL;
    if (v->type != BN_JSON_STRING) {
        emit(p, BN_DIAG_TYPE_MISMATCH, v, "\"%s\" must be a string", key);
        return NULL;
    }
    return v->string;
}

static int is_pow2(double x) { return x >= 1 && x <= 1e9 && ((unsigned long)x & ((unsigned long)x - 1)) == 0; }

static const char *const root_members[] = {"version", "generator", "resources", "probes", "virtualLights", "bake", NULL};
static const char *const resource_members[] = {"uri", "bufferView", "mimeType", "name", NULL};
static const char *const probe_members[] = {"position", "size", "radiance", "far", "specular", "influence", "name", NULL};
static const char *const specular_members[] = {"resource", "size", "roughness", NULL};
static const char *const influence_members[] = {"min", "max", NULL};
static const char *const vpl_members[] = {"position", "normal", "flux", "clamp", "paths", "bakeCount", NULL};
static const char *const material_members[] = {"ior", "extinction", "metal", "fresnel", NULL};
static const char *const fresnel_members[] = {"model", "f0", "tint", "a", "alpha", "t", "lut", "maxError", NULL};
static const char *const node_members[] = {"dynamic", "probe", "instanceProbes", NULL};

static void parse_resources(pctx *p, const bn_json *arr, bn_ext_root *out)
{
    if (arr->type != BN_JSON_ARRAY) {
        emit(p, BN_DIAG_TYPE_MISMATCH, arr, "\"resources\" must be an array");
        return;
    }
    if (arr->count == 0) {
        emit(p, BN_DIAG_ARRAY_LENGTH, arr, "\"resources\" must not be empty (omit it instead)");
        return;
    }
    out->resources = bn_calloc_array(arr->count, sizeof *out->resources);
    if (!out->resources)
        return;
    out->resource_count = arr->count;
    for (size_t i = 0; i < arr->count; i++) {
        const bn_json *r = arr->items[i];
        bn_ext_resource *res = &out->resources[i];
        res->buffer_view = -1;
        if (!want_object(p, r, "a resource"))
            continue;
        check_members(p, r, resource_members);
        const bn_json *uri = bn_json_get(r, "uri"), *bv = bn_json_get(r, "bufferView");
        if ((uri != NULL) == (bv != NULL))
            emit(p, BN_DIAG_ONE_OF, r, "a resource needs exactly one of \"uri\" and \"bufferView\"");
        if (uri)
            res->uri = dup_string(get_string(p, r, "uri", 0));
        if (bv)
            res->buffer_view = get_index(p, r, "bufferView", 0, p->c->counts.buffer_views, "bufferViews");
        const char *mime = get_string(p, r, "mimeType", 1);
        if (mime && strcmp(mime, "image/x-exr") != 0)
            emit(p, BN_DIAG_ENUM_VALUE, bn_json_get(r, "mimeType"), "mimeType \"%s\" is not \"image/x-exr\"", mime);
        res->name = dup_string(get_string(p, r, "name", 0));
    }
}

static void parse_probe(pctx *p, const bn_json *pr, size_t resource_count, bn_ext_probe *o)
{
    o->radiance = -1;
    o->specular.resource = -1;
    if (!want_object(p, pr, "a probe"))
        return;
    check_members(p, pr, probe_members);
    o->name = dup_string(get_string(p, pr, "name", 0));
    get_vec(p, pr, "position", 1, 3, -INFINITY, 0, INFINITY, BN_DIAG_VALUE_OUT_OF_RANGE, o->position);
    double size = 0;
    if (get_integer(p, pr, "size", 1, 1, BN_EXT_MAX_FACE, &size)) {
        if (!is_pow2(size))
            emit(p, BN_DIAG_PROBE_SIZE_NOT_POW2, bn_json_get(pr, "size"), "size %.0f is not a power of two", size);
        else {
            o->size = (int)size;
            o->levels = bn_cube_mip_levels(o->size);
        }
    }
    o->radiance = get_index(p, pr, "radiance", 1, resource_count, "resources");
    get_number(p, pr, "far", 1, 0.0, 1, INFINITY, &o->far_distance);
    const bn_json *sp = bn_json_get(pr, "specular");
    if (sp && want_object(p, sp, "\"specular\"")) {
        check_members(p, sp, specular_members);
        o->has_specular = 1;
        o->specular.resource = get_index(p, sp, "resource", 1, resource_count, "resources");
        double ss = 0;
        if (get_integer(p, sp, "size", 1, 1, BN_EXT_MAX_FACE, &ss)) {
            if (!is_pow2(ss))
                emit(p, BN_DIAG_PROBE_SIZE_NOT_POW2, bn_json_get(sp, "size"), "specular size %.0f is not a power of two", ss);
            else
                o->specular.size = (int)ss;
        }
        const bn_json *ro = member(p, sp, "roughness", 1);
        if (ro && ro->type != BN_JSON_ARRAY) {
            emit(p, BN_DIAG_TYPE_MISMATCH, ro, "\"roughness\" must be an array of numbers");
        } else if (ro && ro->count == 0) {
            emit(p, BN_DIAG_ARRAY_LENGTH, ro, "\"roughness\" needs at least one level");
        } else if (ro) {
            o->specular.roughness = bn_calloc_array(ro->count, sizeof(double));
            int ok = o->specular.roughness != NULL;
            for (size_t i = 0; ok && i < ro->count; i++) {
                const bn_json *e = ro->items[i];
                if (e->type != BN_JSON_NUMBER) {
                    emit(p, BN_DIAG_TYPE_MISMATCH, e, "roughness[%zu] must be a number", i);
                    ok = 0;
                } else if (e->non_finite) {
                    emit(p, BN_DIAG_NON_FINITE_NUMBER, e, "roughness[%zu] overflows to infinity", i);
                    ok = 0;
                } else if (!(e->number >= 0.0 && e->number <= 1.0) ||
                           (i > 0 && !(e->number > ro->items[i - 1]->number))) {
                    emit(p, BN_DIAG_SPECULAR_ROUGHNESS_ORDER, e,
                         "roughness[%zu] = %g: levels must increase strictly within [0, 1]", i, e->number);
                    ok = 0;
                } else {
                    o->specular.roughness[i] = e->number;
                }
            }
            if (ok) {
                o->specular.levels = (int)ro->count;
                if (o->specular.size && o->specular.levels > bn_cube_mip_levels(o->specular.size))
                    emit(p, BN_DIAG_PROBE_IMAGE_SIZE, ro, "%d specular levels need a face size of at least %d, not %d",
                         o->specular.levels, 1 << (o->specular.levels - 1), o->specular.size);
            }
        }
    }
    const bn_json *inf = bn_json_get(pr, "influence");
    if (inf && want_object(p, inf, "\"influence\"")) {
        check_members(p, inf, influence_members);
        int a = get_vec(p, inf, "min", 1, 3, -INFINITY, 0, INFINITY, BN_DIAG_VALUE_OUT_OF_RANGE, o->influence_min);
        int b = get_vec(p, inf, "max", 1, 3, -INFINITY, 0, INFINITY, BN_DIAG_VALUE_OUT_OF_RANGE, o->influence_max);
        if (a && b) {
            o->has_influence = 1;
            for (int k = 0; k < 3; k++)
                if (o->influence_min[k] > o->influence_max[k]) {
                    emit(p, BN_DIAG_PROBE_INFLUENCE_EMPTY, inf, "influence min[%d] = %g > max[%d] = %g", k,
                         o->influence_min[k], k, o->influence_max[k]);
                    o->has_influence = 0;
                }
        }
    }
}

int bn_ext_parse_root(const bn_ext_parse_ctx *ctx, const bn_json *v, bn_ext_root *out)
{
    pctx p = {ctx, 0};
    memset(out, 0, sizeof *out);
    out->vpls.position = out->vpls.normal = out->vpls.flux = -1;
    if (!v)
        return 0;
    if (!want_object(&p, v, "the root BURNISH_metals value"))
        return p.errors;
    out->present = 1;
    check_members(&p, v, root_members);
    const char *ver = get_string(&p, v, "version", 1);
    out->version = dup_string(ver);
    if (ver) {
        int maj = -1, min = -1, used = 0;
        if (sscanf(ver, "%d.%d%n", &maj, &min, &used) != 2 || ver[used] != '\0' || maj < 0 || min < 0)
            emit(&p, BN_DIAG_VALUE_OUT_OF_RANGE, bn_json_get(v, "version"), "version \"%s\" is not MAJOR.MINOR", ver);
        else if (maj != 1)
            emit(&p, BN_DIAG_UNSUPPORTED_VERSION, bn_json_get(v, "version"), "version %s: this is BURNISH_metals 1.x", ver);
        else {
            out->version_major = maj;
            out->version_minor = min;
        }
    }
    out->generator = dup_string(get_string(&p, v, "generator", 0));
    const bn_json *res = bn_json_get(v, "resources");
    if (res)
        parse_resources(&p, res, out);
    const bn_json *pr = bn_json_get(v, "probes");
    if (pr && pr->type != BN_JSON_ARRAY) {
        emit(&p, BN_DIAG_TYPE_MISMATCH, pr, "\"probes\" must be an array");
    } else if (pr && pr->count == 0) {
        emit(&p, BN_DIAG_ARRAY_LENGTH, pr, "\"probes\" must not be empty (omit it instead)");
    } else if (pr) {
        out->probes = bn_calloc_array(pr->count, sizeof *out->probes);
        if (out->probes) {
            out->probe_count = pr->count;
            for (size_t i = 0; i < pr->count; i++)
                parse_probe(&p, pr->items[i], out->resource_count, &out->probes[i]);
        }
    }
    const bn_json *vl = bn_json_get(v, "virtualLights");
    if (vl && want_object(&p, vl, "\"virtualLights\"")) {
        check_members(&p, vl, vpl_members);
        bn_ext_vpls *o = &out->vpls;
        o->present = 1;
        o->position = get_index(&p, vl, "position", 1, ctx->counts.accessors, "accessors");
        o->normal = get_index(&p, vl, "normal", 1, ctx->counts.accessors, "accessors");
        o->flux = get_index(&p, vl, "flux", 1, ctx->counts.accessors, "accessors");
        get_number(&p, vl, "clamp", 1, 0.0, 1, INFINITY, &o->clamp_distance);
        get_integer(&p, vl, "paths", 1, 1, 9007199254740992.0, &o->paths);
        get_integer(&p, vl, "bakeCount", 0, 1, 9007199254740992.0, &o->bake_count);
    }
    const bn_json *bake = bn_json_get(v, "bake");
    if (bake && want_object(&p, bake, "\"bake\""))
        out->bake = bn_json_clone(bake);
    return p.errors;
}

void bn_ext_root_free(bn_ext_root *r)
{
    if (!r)
        return;
    for (size_t i = 0; i < r->resource_count; i++) {
        free(r->resources[i].uri);
        free(r->resources[i].name);
    }
    free(r->resources);
    for (size_t i = 0; i < r->probe_count; i++) {
        free(r->probes[i].name);
        free(r->probes[i].specular.roughness);
    }
    free(r->probes);
    free(r->generator);
    bn_json_free(r->bake);
    free(r->version);
    memset(r, 0, sizeof *r);
}

int bn_ext_parse_material(const bn_ext_parse_ctx *ctx, const bn_json *v, bn_ext_material *out)
{
    pctx p = {ctx, 0};
    memset(out, 0, sizeof *out);
    out->lut_accessor = -1;
    out->max_error = -1.0;
    if (!v)
        return 0;
    if (!want_object(&p, v, "the material BURNISH_metals value"))
        return p.errors;
    out->present = 1;
    check_members(&p, v, material_members);
    out->nk_valid = get_vec(&p, v, "ior", 1, 3, 0.0, 1, INFINITY, BN_DIAG_NONPHYSICAL_IOR, out->ior);
    out->nk_valid &= get_vec(&p, v, "extinction", 1, 3, 0.0, 0, INFINITY, BN_DIAG_NONPHYSICAL_IOR, out->extinction);
    const char *metal = get_string(&p, v, "metal", 0);
    if (metal) {
        if (bn_metal_find(metal) < 0)
            emit(&p, BN_DIAG_UNKNOWN_METAL, bn_json_get(v, "metal"), "\"%s\" is not one of the 16 measured metals", metal);
        snprintf(out->metal, sizeof out->metal, "%s", metal);
    }
    const bn_json *f = member(&p, v, "fresnel", 1);
    if (!f || !want_object(&p, f, "\"fresnel\""))
        return p.errors;
    check_members(&p, f, fresnel_members);
    const char *model = get_string(&p, f, "model", 1);
    if (!model)
        return p.errors;
    bn_fresnel_kind kind = bn_fresnel_kind_from_name(model);
    if (kind == BN_FRESNEL_INVALID) {
        emit(&p, BN_DIAG_ENUM_VALUE, bn_json_get(f, "model"),
             "model \"%s\" is not one of schlick, f82tint, lazanyi, rational, lut, conductor", model);
        return p.errors;
    }
    bn_fresnel_model *m = &out->fresnel;
    m->kind = kind;
    int before = p.errors;
    /* which parameters the model needs (rule 39) */
    struct { const char *key; double *dst; double lo; int lo_open; int needed; } par[] = {
        {"f0", m->f0, 0.0, 0, kind != BN_FRESNEL_CONDUCTOR},
        {"tint", m->tint, 0.0, 0, kind == BN_FRESNEL_F82_TINT},
        {"a", m->a, -INFINITY, 0, kind == BN_FRESNEL_LAZANYI || kind == BN_FRESNEL_RATIONAL},
        {"alpha", m->alpha, 0.0, 1, kind == BN_FRESNEL_LAZANYI},
        {"t", m->t, 0.0, 0, kind == BN_FRESNEL_RATIONAL},
    };
    for (size_t i = 0; i < sizeof par / sizeof par[0]; i++) {
        if (par[i].needed && !bn_json_get(f, par[i].key))
            emit(&p, BN_DIAG_FRESNEL_PARAMS_MISSING, f, "model \"%s\" needs \"%s\"", model, par[i].key);
        else if (bn_json_get(f, par[i].key))
            get_vec(&p, f, par[i].key, 0, 3, par[i].lo, par[i].lo_open, INFINITY, BN_DIAG_VALUE_OUT_OF_RANGE, par[i].dst);
    }
    if (kind == BN_FRESNEL_LUT) {
        if (!bn_json_get(f, "lut"))
            emit(&p, BN_DIAG_FRESNEL_PARAMS_MISSING, f, "model \"lut\" needs \"lut\"");
        else
            out->lut_accessor = get_index(&p, f, "lut", 0, ctx->counts.accessors, "accessors");
    }
    if (kind == BN_FRESNEL_CONDUCTOR && !out->nk_valid)
        m->kind = BN_FRESNEL_INVALID;
    if (kind == BN_FRESNEL_CONDUCTOR)
        for (int c = 0; c < 3; c++) {
            m->n[c] = out->ior[c];
            m->k[c] = out->extinction[c];
        }
    get_number(&p, f, "maxError", 0, 0.0, 0, INFINITY, &out->max_error);
    if (p.errors != before)
        m->kind = BN_FRESNEL_INVALID; /* unusable: the runtime falls back */
    return p.errors;
}

int bn_ext_parse_node(const bn_ext_parse_ctx *ctx, const bn_json *v, size_t probe_count, bn_ext_node *out)
{
    pctx p = {ctx, 0};
    memset(out, 0, sizeof *out);
    out->probe = -1;
    if (!v)
        return 0;
    if (!want_object(&p, v, "the node BURNISH_metals value"))
        return p.errors;
    out->present = 1;
    check_members(&p, v, node_members);
    const bn_json *d = bn_json_get(v, "dynamic");
    if (d && d->type != BN_JSON_BOOL)
        emit(&p, BN_DIAG_TYPE_MISMATCH, d, "\"dynamic\" must be a boolean");
    else if (d)
        out->dynamic = d->boolean;
    if (bn_json_get(v, "probe"))
        out->probe = get_index(&p, v, "probe", 0, probe_count, "the probes of the root BURNISH_metals");
    const bn_json *ip = bn_json_get(v, "instanceProbes");
    if (ip && ip->type != BN_JSON_ARRAY) {
        emit(&p, BN_DIAG_TYPE_MISMATCH, ip, "\"instanceProbes\" must be an array of probe indices");
    } else if (ip && ip->count == 0) {
        emit(&p, BN_DIAG_ARRAY_LENGTH, ip, "\"instanceProbes\" must not be empty (omit it instead)");
    } else if (ip) {
        for (size_t i = 0; i < ip->count; i++) {
            const bn_json *e = ip->items[i];
            if (e->type != BN_JSON_NUMBER || !is_int_value(e) || e->number < 0)
                emit(&p, e->type == BN_JSON_NUMBER && e->non_finite ? BN_DIAG_NON_FINITE_NUMBER : BN_DIAG_TYPE_MISMATCH, e,
                     "instanceProbes[%zu] must be a probe index (an integer >= 0)", i);
            else if (e->number >= (double)probe_count)
                emit(&p, BN_DIAG_INDEX_OUT_OF_RANGE, e, "instanceProbes[%zu] = %.0f, but the root BURNISH_metals has %zu probes",
                     i, e->number, probe_count);
        }
    }
    return p.errors;
}

void bn_ext_material_f0(const bn_ext_material *m, double f0[3])
{
    for (int c = 0; c < 3; c++)
        f0[c] = m->fresnel.kind == BN_FRESNEL_CONDUCTOR ? bn_fresnel_f0_d(m->ior[c], m->extinction[c]) : m->fresnel.f0[c];
}

/* ---- build ---- */

#define SETN(obj, key, x) ok &= bn_json_set(obj, key, bn_json_new_number(x))
#define SETV(obj, key, v, n) ok &= bn_json_set(obj, key, bn_json_new_numbers(v, n))

bn_json *bn_ext_build_root(const bn_ext_root *r)
{
    bn_json *o = bn_json_new(BN_JSON_OBJECT);
    int ok = o != NULL;
    char ver[32];
    snprintf(ver, sizeof ver, "%d.%d", r->version_major ? r->version_major : 1, r->version_minor);
    ok &= bn_json_set(o, "version", bn_json_new_string(ver));
    if (r->generator)
        ok &= bn_json_set(o, "generator", bn_json_new_string(r->generator));
    if (r->resource_count) {
        bn_json *arr = bn_json_new(BN_JSON_ARRAY);
        for (size_t i = 0; ok && i < r->resource_count; i++) {
            const bn_ext_resource *s = &r->resources[i];
            bn_json *e = bn_json_new(BN_JSON_OBJECT);
            if (s->uri)
                ok &= bn_json_set(e, "uri", bn_json_new_string(s->uri));
            else
                SETN(e, "bufferView", s->buffer_view);
            ok &= bn_json_set(e, "mimeType", bn_json_new_string("image/x-exr"));
            if (s->name)
                ok &= bn_json_set(e, "name", bn_json_new_string(s->name));
            ok &= bn_json_push(arr, e);
        }
        ok &= bn_json_set(o, "resources", arr);
    }
    if (r->probe_count) {
        bn_json *arr = bn_json_new(BN_JSON_ARRAY);
        for (size_t i = 0; ok && i < r->probe_count; i++) {
            const bn_ext_probe *s = &r->probes[i];
            bn_json *e = bn_json_new(BN_JSON_OBJECT);
            if (s->name)
                ok &= bn_json_set(e, "name", bn_json_new_string(s->name));
            SETV(e, "position", s->position, 3);
            SETN(e, "size", s->size);
            SETN(e, "radiance", s->radiance);
            SETN(e, "far", s->far_distance);
            if (s->has_specular) {
                bn_json *sp = bn_json_new(BN_JSON_OBJECT);
                SETN(sp, "resource", s->specular.resource);
                SETN(sp, "size", s->specular.size);
                SETV(sp, "roughness", s->specular.roughness, (size_t)s->specular.levels);
                ok &= bn_json_set(e, "specular", sp);
            }
            if (s->has_influence) {
                bn_json *in = bn_json_new(BN_JSON_OBJECT);
                SETV(in, "min", s->influence_min, 3);
                SETV(in, "max", s->influence_max, 3);
                ok &= bn_json_set(e, "influence", in);
            }
            ok &= bn_json_push(arr, e);
        }
        ok &= bn_json_set(o, "probes", arr);
    }
    if (r->vpls.present) {
        bn_json *v = bn_json_new(BN_JSON_OBJECT);
        SETN(v, "position", r->vpls.position);
        SETN(v, "normal", r->vpls.normal);
        SETN(v, "flux", r->vpls.flux);
        SETN(v, "clamp", r->vpls.clamp_distance);
        SETN(v, "paths", r->vpls.paths);
        if (r->vpls.bake_count > 0)
            SETN(v, "bakeCount", r->vpls.bake_count);
        ok &= bn_json_set(o, "virtualLights", v);
    }
    if (r->bake)
        ok &= bn_json_set(o, "bake", bn_json_clone(r->bake));
    if (!ok) {
        bn_json_free(o);
        return NULL;
    }
    return o;
}

bn_json *bn_ext_build_material(const bn_ext_material *m)
{
    bn_json *o = bn_json_new(BN_JSON_OBJECT);
    int ok = o != NULL;
    if (m->metal[0])
        ok &= bn_json_set(o, "metal", bn_json_new_string(m->metal));
    SETV(o, "ior", m->ior, 3);
    SETV(o, "extinction", m->extinction, 3);
    bn_json *f = bn_json_new(BN_JSON_OBJECT);
    const bn_fresnel_model *fm = &m->fresnel;
    ok &= bn_json_set(f, "model", bn_json_new_string(bn_fresnel_kind_name(fm->kind)));
    if (fm->kind != BN_FRESNEL_CONDUCTOR)
        SETV(f, "f0", fm->f0, 3);
    if (fm->kind == BN_FRESNEL_F82_TINT)
        SETV(f, "tint", fm->tint, 3);
    if (fm->kind == BN_FRESNEL_LAZANYI || fm->kind == BN_FRESNEL_RATIONAL)
        SETV(f, "a", fm->a, 3);
    if (fm->kind == BN_FRESNEL_LAZANYI)
        SETV(f, "alpha", fm->alpha, 3);
    if (fm->kind == BN_FRESNEL_RATIONAL)
        SETV(f, "t", fm->t, 3);
    if (fm->kind == BN_FRESNEL_LUT)
        SETN(f, "lut", m->lut_accessor);
    if (m->max_error >= 0)
        SETN(f, "maxError", m->max_error);
    ok &= bn_json_set(o, "fresnel", f);
    if (!ok) {
        bn_json_free(o);
        return NULL;
    }
    return o;
}

bn_json *bn_ext_build_node(const bn_ext_node *n)
{
    bn_json *o = bn_json_new(BN_JSON_OBJECT);
    int ok = o != NULL;
    if (n->dynamic)
        ok &= bn_json_set(o, "dynamic", bn_json_new_bool(1));
    if (n->probe >= 0)
        SETN(o, "probe", n->probe);
    if (!ok) {
        bn_json_free(o);
        return NULL;
    }
    return o;
}

/* ---- a whole document ---- */

/* One raw "extensions" text as JSON (NULL when absent; counted in *bad when
 * it does not parse). */
static bn_json *parse_raw(const char *text, const char *what, int *bad)
{
    bn_json *j = NULL;
    bn_error e;
    memset(&e, 0, sizeof e);
    if (text && bn_json_parse(text, strlen(text), what, &j, &e) != BN_OK) {
        *bad += 1;
        return NULL;
    }
    return j;
}

bn_result bn_ext_read(const bn_gltf_view *view, const bn_ext_parse_ctx *diag, bn_ext_doc **out, bn_error *err)
{
    *out = NULL;
    bn_ext_doc *d = calloc(1, sizeof *d);
    if (!d)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    size_t nm = view ? view->material_count : 0, nn = view ? view->node_count : 0;
    d->materials = bn_calloc_array(nm ? nm : 1, sizeof *d->materials);
    d->material_errors = bn_calloc_array(nm ? nm : 1, sizeof *d->material_errors);
    d->nodes = bn_calloc_array(nn ? nn : 1, sizeof *d->nodes);
    if (!d->materials || !d->material_errors || !d->nodes) {
        bn_ext_doc_free(d);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    d->material_count = nm;
    d->node_count = nn;
    bn_ext_parse_ctx pc;
    memset(&pc, 0, sizeof pc);
    if (diag) {
        pc.emit = diag->emit;
        pc.user = diag->user;
    }
    if (view) {
        pc.counts.accessors = view->accessor_count;
        pc.counts.buffer_views = view->buffer_view_count;
        pc.counts.nodes = view->node_count;
        pc.counts.materials = view->material_count;
    }
    char prefix[64];
    pc.prefix = "/extensions";
    bn_json *j = parse_raw(view ? view->extensions_json : NULL, "extensions", &d->errors);
    d->root_errors = bn_ext_parse_root(&pc, bn_json_get(j, BN_EXT_NAME), &d->root);
    d->errors += d->root_errors;
    bn_json_free(j);
    for (size_t i = 0; i < nm; i++) {
        snprintf(prefix, sizeof prefix, "/materials/%zu/extensions", i);
        pc.prefix = prefix;
        j = parse_raw(view->materials[i].extensions_json, "material", &d->errors);
        d->material_errors[i] = bn_ext_parse_material(&pc, bn_json_get(j, BN_EXT_NAME), &d->materials[i]);
        d->errors += d->material_errors[i];
        bn_json_free(j);
    }
    for (size_t i = 0; i < nn; i++) {
        snprintf(prefix, sizeof prefix, "/nodes/%zu/extensions", i);
        pc.prefix = prefix;
        j = parse_raw(view->nodes[i].extensions_json, "node", &d->errors);
        d->errors += bn_ext_parse_node(&pc, bn_json_get(j, BN_EXT_NAME), d->root.probe_count, &d->nodes[i]);
        bn_json_free(j);
    }
    *out = d;
    return BN_OK;
}

void bn_ext_doc_free(bn_ext_doc *d)
{
    if (!d)
        return;
    bn_ext_root_free(&d->root);
    free(d->materials);
    free(d->material_errors);
    free(d->nodes);
    free(d);
}
