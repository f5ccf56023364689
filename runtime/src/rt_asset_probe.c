/* rt_asset_probe.c: the BURNISH_metals root of an asset (its version rule),
 * its probes as cube textures with every mip level (radiance, distance, the
 * optional GGX chain; the first two also as 2D-array views for the
 * clusters), and the VPL set as storage buffers.
 *
 * Normative: spec/BURNISH_metals/README.md (#probe-images, #distance,
 * #virtualLights, #fallback-rules).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include "bn/bn_budget.h"
#include "bn/bn_checked.h"
#include "bn/bn_cubemap.h"
#include "bn/bn_ext.h"
#include "bn/bn_exr.h"
#include "bn/bn_probe_check.h"
#include "bn/bn_gltf.h"
#include "bn/bn_json.h"
#include "bn/bn_uri.h"
#include "rt_asset.h"
#include "rt_asset_load.h"

enum { RT_PATH_CAP = 4096 };

/* ---- >>probes ---- */

/* The bytes of resource `ri` (an external file, a data: URI or a buffer
 * view): *data is either malloc'd (*owned = 1) or points into a buffer. When
 * the resource is a plain file, *path receives it and *data stays NULL. */
static bn_result resource_bytes(rt_loader *L, int ri, char *path, size_t cap, uint8_t **data, size_t *size, int *owned,
                                bn_error *err)
{
    *data = NULL;
    *size = 0;
    *owned = 0;
    path[0] = '\0';
    if (ri < 0 || (size_t)ri >= L->root->resource_count)
        return bn_error_set(err, BN_ERR_INVALID, "resource %d does not exist", ri);
    const bn_ext_resource *res = &L->root->resources[ri];
    if (res->uri) {
        if (bn_uri_is_data(res->uri)) {
            bn_result r = bn_data_uri_decode(res->uri, BN_DATA_URI_MAX, NULL, 0, data, size, err);
            *owned = r == BN_OK;
            return r;
        }
        return bn_uri_resolve(L->v->base_dir, res->uri, L->desc->allow_outside_uris, path, cap, err);
    }
    int bv = res->buffer_view;
    if (bv < 0 || (size_t)bv >= L->v->buffer_view_count)
        return bn_error_set(err, BN_ERR_INVALID, "resource %d: bufferView %d does not exist", ri, bv);
    const bn_gltf_buffer_view *b = &L->v->buffer_views[bv];
    size_t end;
    if (b->buffer < 0 || (size_t)b->buffer >= L->v->buffer_count || !bn_size_add(b->offset, b->length, &end) ||
        end > L->v->buffers[b->buffer].size || !L->v->buffers[b->buffer].data)
        return bn_error_set(err, BN_ERR_INVALID, "resource %d: bufferView %d lies outside its buffer", ri, bv);
    *data = (uint8_t *)(uintptr_t)(L->v->buffers[b->buffer].data + b->offset);
    *size = b->length;
    return BN_OK;
}

/* A decoded probe image, kept for the rest of the probe load: probes that
 * name the same file (the same device and inode after resolving), the same
 * bufferView bytes or the same resource decode it once. */
typedef struct rt_chain_cache {
    int kind;            /* 1 file, 2 buffer bytes, 3 resource (data: URI) */
    uint64_t k0, k1, k2; /* dev, ino / buffer, offset, length / resource */
    bn_cube_chain chain;
    bn_exr_read_info info;
    bn_result r;
    char msg[BN_ERROR_MSG_MAX];
} rt_chain_cache;

static void chain_cache_free(rt_loader *L)
{
    for (size_t i = 0; i < L->chain_count; i++)
        bn_cube_chain_free(&L->chains[i].chain);
    free(L->chains);
    L->chains = NULL;
    L->chain_count = 0;
}

static uint64_t chain_floats_bytes(const bn_cube_chain *c)
{
    uint64_t b = 0;
    for (int l = 0; l < c->levels; l++)
        bn_budget_add(&b, bn_budget_image_bytes(6u * (uint64_t)c->level[l].size, (uint64_t)c->level[l].size,
                                                c->level[l].distance ? 4u : 3u, sizeof(float)),
                      UINT64_MAX);
    return b;
}

/* The chain of resource ri (owned by the cache: not to be freed). A chain
 * over the memory budget (what the probes decoded before it and its own
 * size) is an error of the load (*over_budget = 1), not a warning. */
static bn_result read_chain(rt_loader *L, int ri, const char *what, const bn_cube_chain **c, bn_exr_read_info *info,
                            char *label, size_t label_cap, int *over_budget, bn_error *err)
{
    char path[RT_PATH_CAP];
    uint8_t *data;
    size_t size;
    int owned;
    *c = NULL;
    *over_budget = 0;
    bn_result r = resource_bytes(L, ri, path, sizeof path, &data, &size, &owned, err);
    const bn_ext_resource *res = ri >= 0 && (size_t)ri < L->root->resource_count ? &L->root->resources[ri] : NULL;
    snprintf(label, label_cap, "%s", res && res->uri && !bn_uri_is_data(res->uri) ? res->uri : what);
    if (r != BN_OK)
        return r;
    rt_chain_cache key;
    memset(&key, 0, sizeof key);
    struct stat st;
    if (path[0] && stat(path, &st) == 0) {
        key.kind = 1;
        key.k0 = (uint64_t)st.st_dev;
        key.k1 = (uint64_t)st.st_ino;
    } else if (!path[0] && !owned && res) {
        const bn_gltf_buffer_view *b = &L->v->buffer_views[res->buffer_view];
        key.kind = 2;
        key.k0 = (uint64_t)b->buffer;
        key.k1 = b->offset;
        key.k2 = b->length;
    } else if (!path[0]) {
        key.kind = 3;
        key.k0 = (uint64_t)ri;
    }
    for (size_t i = 0; key.kind && i < L->chain_count; i++) {
        const rt_chain_cache *e = &L->chains[i];
        if (e->kind == key.kind && e->k0 == key.k0 && e->k1 == key.k1 && e->k2 == key.k2) {
            if (owned)
                free(data);
            if (e->r != BN_OK)
                return bn_error_set(err, e->r, "%s", e->msg);
            *c = &e->chain;
            *info = e->info;
            return BN_OK;
        }
    }
    const uint64_t limit = bn_budget_limit(L->desc->max_memory);
    const uint64_t left = L->chain_bytes < limit ? limit - L->chain_bytes : 1;
    bn_error e = {0};
    if (path[0])
        key.r = bn_exr_read_cube_chain_in(path, L->v->base_dir, L->desc->allow_outside_uris, left, &key.chain,
                                          &key.info, &e);
    else
        key.r = bn_exr_read_cube_chain_mem_limit(data, size, label, left, &key.chain, &key.info, &e);
    if (owned)
        free(data);
    if (key.r != BN_OK && strstr(e.msg, "over the memory budget"))
        *over_budget = 1;
    snprintf(key.msg, sizeof key.msg, "%s", e.msg);
    if (key.r == BN_OK)
        L->chain_bytes += chain_floats_bytes(&key.chain);
    rt_chain_cache *grown = key.kind ? realloc(L->chains, (L->chain_count + 1) * sizeof *L->chains) : NULL;
    if (!grown) {
        if (key.r == BN_OK) {
            /* not cached: the caller's only copy (kept until the end of the probe load) */
            bn_cube_chain_free(&key.chain);
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        }
        return bn_error_set(err, key.r, "%s", key.msg);
    }
    L->chains = grown;
    L->chains[L->chain_count] = key;
    rt_chain_cache *slot = &L->chains[L->chain_count++];
    if (slot->r != BN_OK)
        return bn_error_set(err, slot->r, "%s", slot->msg);
    *c = &slot->chain;
    *info = slot->info;
    return BN_OK;
}

/* The probe-image rules a runtime relies on (spec #probe-images, rules 30,
 * 32, 33 and the distance channel), the validator's own checker
 * (bn_probe_check.h); the first fault is the reason a chain is not used.
 * (Finiteness: bn_exr_read_*.) */
typedef struct chain_why {
    char *why;
    size_t cap;
} chain_why;

static void chain_fault(void *user, bn_diag_id id, const char *msg)
{
    (void)id;
    const chain_why *w = user;
    snprintf(w->why, w->cap, "%s", msg);
}

static int check_chain(const bn_cube_chain *c, int size, int levels, int distance, double far_d, char *why,
                       size_t cap)
{
    bn_probe_chain_want want = {size, levels, distance, far_d};
    chain_why w = {why, cap};
    return bn_probe_chain_check(c, &want, 1, chain_fault, &w) == 0;
}

GLuint rt_probe_upload_cube(const bn_gl *gl, const bn_cube_chain *c, int levels, GLenum fmt, int distance)
{
    GLuint tex = 0;
    gl->CreateTextures(GL_TEXTURE_CUBE_MAP, 1, &tex);
    gl->BindTexture(GL_TEXTURE_CUBE_MAP, tex);
    gl->TexStorage2D(GL_TEXTURE_CUBE_MAP, levels, fmt, c->level[0].size, c->level[0].size);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (int l = 0; l < levels; l++) {
        int s = c->level[l].size;
        size_t face = (size_t)s * (size_t)s;
        for (int f = 0; f < 6; f++) {
            /* bn_exr.h: face f's rows j = 0 .. s-1 are contiguous and upload
             * to GL_TEXTURE_CUBE_MAP_POSITIVE_X + f as-is */
            if (distance)
                gl->TexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + (GLenum)f, l, 0, 0, s, s, GL_RED, GL_FLOAT,
                                  c->level[l].distance + (size_t)f * face);
            else
                gl->TexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + (GLenum)f, l, 0, 0, s, s, GL_RGB, GL_FLOAT,
                                  c->level[l].rgb + (size_t)f * face * 3);
        }
    }
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_BASE_LEVEL, 0);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_LEVEL, levels - 1);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    /* Seamless bilinear at level 0 (GL_TEXTURE_CUBE_MAP_SEAMLESS is enabled
     * by the renderer: bn_reflect.h's BN_REFLECT_BILINEAR is its C twin).
     * Radiance: trilinear for the lookups that read a roughness's level.
     * Distance: bilinear within level 0 (the search reads level 0 only):
     * on planar walls the interpolated distance makes q(d) continuous, so
     * the secant steps converge on the plane (tests/unit/unit_reflect.c measures
     * bilinear distances); Umenhoffer et al. 2007 point-sample instead,
     * which avoids inventing a surface across a depth edge (one texel wide)
     * but leaves texel-sized steps on every wall. */
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, distance ? GL_LINEAR_MIPMAP_NEAREST : GL_LINEAR_MIPMAP_LINEAR);
    gl->TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl->BindTexture(GL_TEXTURE_CUBE_MAP, 0);
    return tex;
}

GLuint rt_probe_array_view(const bn_gl *gl, GLuint cube, GLenum fmt, int levels)
{
    GLuint v = 0;
    gl->GenTextures(1, &v); /* a view needs a name never bound */
    gl->TextureView(v, GL_TEXTURE_2D_ARRAY, cube, fmt, 0, (GLuint)levels, 0, 6);
    gl->TextureParameteri(v, GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
    gl->TextureParameteri(v, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return v;
}

static bn_result load_probe(rt_loader *L, int pi, rt_probe *P, bn_error *err)
{
    const bn_ext_probe *ep = &L->root->probes[pi];
    P->name = rt_dup_str(ep->name ? ep->name : "");
    if (!P->name)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    for (int k = 0; k < 3; k++) {
        P->position[k] = (float)ep->position[k];
        P->box_min[k] = (float)ep->influence_min[k];
        P->box_max[k] = (float)ep->influence_max[k];
    }
    P->far_distance = (float)ep->far_distance;
    P->size = ep->size;
    P->levels = ep->levels;
    P->has_box = ep->has_influence;
    if (!L->a->gl)
        return BN_OK; /* CPU only: the images are not read */
    char label[RT_PATH_CAP], why[256], named[160];
    snprintf(named, sizeof named, "probe %d%s%s%s", pi, P->name[0] ? " (" : "", P->name, P->name[0] ? ")" : "");
    int expect_levels = bn_cube_mip_levels(ep->size);
    if (ep->size < 1 || (ep->size & (ep->size - 1)) || ep->size > BN_EXR_MAX_FACE || ep->levels != expect_levels ||
        !(ep->far_distance > 0.0) || ep->radiance < 0) {
        rt_load_warn(L, BN_RT_WARN_PROBE, "%s: size %d, levels %d, far %g, radiance %d are not a usable probe: its objects render core PBR",
              named, ep->size, ep->levels, ep->far_distance, ep->radiance);
        return BN_OK;
    }
    const bn_cube_chain *cp = NULL;
    bn_exr_read_info info;
    bn_error e = {0};
    int over = 0;
    if (read_chain(L, ep->radiance, "radiance", &cp, &info, label, sizeof label, &over, &e) != BN_OK) {
        if (over)
            return bn_error_set(err, BN_ERR_INVALID, "%s: /extensions/BURNISH_metals/probes/%d/radiance: %s", L->file,
                                pi, e.msg);
        rt_load_warn(L, BN_RT_WARN_PROBE, "%s: radiance %s: %s: its objects render core PBR", named, label, e.msg);
        return BN_OK;
    }
    if (!check_chain(cp, ep->size, ep->levels, 1, ep->far_distance, why, sizeof why)) {
        rt_load_warn(L, BN_RT_WARN_PROBE, "%s: radiance %s: %s: its objects render core PBR", named, label, why);
        return BN_OK;
    }
    const bn_gl *gl = L->a->gl;
    P->radiance_format = info.rgb_type == BN_EXR_PIXEL_HALF ? GL_RGB16F : GL_RGBA32F;
    P->radiance = rt_probe_upload_cube(gl, cp, cp->levels, P->radiance_format, 0);
    P->distance = rt_probe_upload_cube(gl, cp, cp->levels, GL_R32F, 1);
    /* the clusters read the chain texel by texel: the same storage seen as
     * 2D arrays of the six faces (layer f = GL_TEXTURE_CUBE_MAP_POSITIVE_X + f) */
    P->radiance_layers = rt_probe_array_view(gl, P->radiance, P->radiance_format, cp->levels);
    P->distance_layers = rt_probe_array_view(gl, P->distance, GL_R32F, cp->levels);
    bn_result r = rt_gl_check(gl, "probe upload", err);
    if (r != BN_OK)
        return r;
    P->loaded = 1;
    if (!ep->has_specular)
        return BN_OK;
    /* The optional GGX chain: a problem with it only drops it. */
    const bn_ext_specular *sp = &ep->specular;
    const bn_cube_chain *scp = NULL;
    int full = bn_cube_mip_levels(sp->size);
    if (sp->levels < 1 || sp->levels > full || sp->size < 1 || (sp->size & (sp->size - 1))) {
        rt_load_warn(L, BN_RT_WARN_PROBE, "%s: the specular chain (%d levels of %d texels) does not fit a GL mip chain: not used",
              named, sp->levels, sp->size);
        return BN_OK;
    }
    if (read_chain(L, sp->resource, "specular", &scp, &info, label, sizeof label, &over, &e) != BN_OK ||
        !check_chain(scp, sp->size, sp->levels, 0, ep->far_distance, why, sizeof why)) {
        if (over)
            return bn_error_set(err, BN_ERR_INVALID, "%s: /extensions/BURNISH_metals/probes/%d/specular/resource: %s",
                                L->file, pi, e.msg);
        rt_load_warn(L, BN_RT_WARN_PROBE, "%s: specular %s: %s: the GGX chain is not used", named, label,
              e.msg[0] ? e.msg : why);
        return BN_OK;
    }
    P->specular = rt_probe_upload_cube(gl, scp, scp->levels, info.rgb_type == BN_EXR_PIXEL_HALF ? GL_RGB16F : GL_RGBA32F, 0);
    P->specular_levels = scp->levels;
    float rough[BN_EXR_MAX_LEVELS];
    for (int l = 0; l < sp->levels && l < BN_EXR_MAX_LEVELS; l++)
        rough[l] = (float)sp->roughness[l];
    gl->CreateTextures(GL_TEXTURE_1D, 1, &P->specular_roughness);
    gl->TextureStorage1D(P->specular_roughness, 1, GL_R32F, sp->levels);
    gl->TextureSubImage1D(P->specular_roughness, 0, 0, sp->levels, GL_RED, GL_FLOAT, rough);
    gl->TextureParameteri(P->specular_roughness, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl->TextureParameteri(P->specular_roughness, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return rt_gl_check(gl, "specular upload", err);
}

bn_result rt_load_root(rt_loader *L, bn_error *err)
{
    bn_rt_asset *a = L->a;
    static const bn_ext_root no_root;
    bn_result r = rt_load_ext(L, err);
    if (r != BN_OK)
        return r;
    const bn_ext_root *root = &L->ext->root;
    int errors = L->ext->root_errors;
    L->root = root;
    L->ext_ok = 1;
    if (root->present || errors > 0) { /* a member that is not an object is an error */
        a->info.has_extension = 1;
        /* spec #fallback-rules: every 1.x is read; another major (or a
         * version that is not MAJOR.MINOR) ignores the whole extension */
        const char *ver = root->version;
        int maj = 1, min = 0, used = 0;
        if (ver && (sscanf(ver, "%d.%d%n", &maj, &min, &used) != 2 || ver[used] != '\0'))
            maj = -1;
        if (maj != 1) {
            rt_load_warn(L, BN_RT_WARN_EXTENSION_VERSION, "BURNISH_metals version \"%s\": only 1.x is read; the extension "
                  "is ignored: core PBR", ver ? ver : "?");
            L->ext_ok = 0;
            L->root = &no_root;
        } else if (errors > 0) {
            rt_load_warn(L, BN_RT_WARN_EXTENSION_INVALID, "the root BURNISH_metals has %d error%s, first: %s; what parses is used",
                  errors, errors == 1 ? "" : "s", L->diag_root ? L->diag_root : "");
        }
    }
    if (!L->ext_ok)
        return BN_OK;
    a->probes = calloc(L->root->probe_count ? L->root->probe_count : 1, sizeof *a->probes);
    if (!a->probes)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", L->file);
    a->probe_count = (int)L->root->probe_count;
    for (int i = 0; i < a->probe_count; i++) {
        r = load_probe(L, i, &a->probes[i], err);
        if (r != BN_OK) {
            chain_cache_free(L);
            return r;
        }
        a->info.probes_loaded += a->probes[i].loaded;
    }
    chain_cache_free(L);
    a->info.probes = a->probe_count;
    return BN_OK;
}

/* ---- >>VPLs ---- */

/* The VPL set (spec #virtualLights): three VEC3 float accessors of one count
 * N >= 1, unit normals, fluxes >= 0, clamp > 0. A set that breaks these is
 * dropped with a warning (no VPL term); the load goes on. */
bn_result rt_load_vpls(rt_loader *L, bn_error *err)
{
    const bn_ext_vpls *ev = &L->root->vpls;
    if (!L->ext_ok || !ev->present)
        return BN_OK;
    float *arr[3] = {NULL, NULL, NULL};
    size_t n[3] = {0, 0, 0};
    int acc[3] = {ev->position, ev->normal, ev->flux};
    static const char *const what[3] = {"position", "normal", "flux"};
    char why[BN_ERROR_MSG_MAX + 64] = "";
    for (int k = 0; k < 3 && !why[0]; k++) {
        bn_error e2 = {0};
        if (rt_load_floats(L, acc[k], 3, &arr[k], &n[k], &e2) != BN_OK)
            snprintf(why, sizeof why, "the %s accessor: %s", what[k], e2.msg);
    }
    if (!why[0] && (n[0] < 1 || n[1] != n[0] || n[2] != n[0] || n[0] > (size_t)INT32_MAX / 3))
        snprintf(why, sizeof why, "the accessors hold %zu, %zu and %zu VPLs (one count >= 1 expected)", n[0], n[1],
                 n[2]);
    if (!why[0] && !(ev->clamp_distance > 0.0 && isfinite(ev->clamp_distance)))
        snprintf(why, sizeof why, "clamp %g is not > 0", ev->clamp_distance);
    for (size_t j = 0; !why[0] && j < n[0]; j++) {
        const float *nn = arr[1] + 3 * j, *f = arr[2] + 3 * j;
        double len = sqrt((double)nn[0] * nn[0] + (double)nn[1] * nn[1] + (double)nn[2] * nn[2]);
        if (fabs(len - 1.0) > 1e-3) /* spec rule 26's unit-normal tolerance */
            snprintf(why, sizeof why, "VPL %zu: the normal has length %g", j, len);
        else if (!(f[0] >= 0.0f && f[1] >= 0.0f && f[2] >= 0.0f))
            snprintf(why, sizeof why, "VPL %zu: a negative flux", j);
    }
    bn_result r = BN_OK;
    if (why[0]) {
        rt_load_warn(L, BN_RT_WARN_VPL, "virtualLights: %s: no VPL term", why);
    } else {
        rt_vpls *V = &L->a->vpls;
        V->count = (int)n[0];
        V->clamp_dist = (float)ev->clamp_distance;
        L->a->info.vpls = V->count;
        const bn_gl *gl = L->a->gl;
        if (gl) {
            GLuint *bufs[3] = {&V->position, &V->normal, &V->flux};
            for (int k = 0; k < 3; k++) {
                gl->CreateBuffers(1, bufs[k]);
                gl->NamedBufferStorage(*bufs[k], (GLsizeiptr)(n[0] * 3 * sizeof(float)), arr[k], 0);
            }
            r = rt_gl_check(gl, "VPL upload", err);
        }
    }
    for (int k = 0; k < 3; k++)
        free(arr[k]);
    return r;
}
