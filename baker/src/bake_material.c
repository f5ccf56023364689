/* bake_material.c: what the metallicRoughness texels a primitive's triangles
 * cover say (docs/methods.md §3.3.1), for the load and
 * analyse stages: whether the primitive is a conductor somewhere (a texel
 * with m = metallicFactor x texel.b >= BAKE_METAL_MIN_METALLIC), dielectric
 * somewhere, and the roughness range (roughnessFactor x texel.g) over its
 * metal texels.
 *
 * Sampling: each triangle's texture coordinates (the texture's TEXCOORD set,
 * KHR_texture_transform applied) are visited on the barycentric lattice
 * (i/n, j/n), i + j <= n, plus the centroid, with n = the longest UV edge in
 * texels rounded up, clamped to [1, BAKE_TEXEL_MAX_SUBDIV]: at most one
 * texel between neighbouring samples for triangles up to that size, so every
 * texel such a triangle covers is seen; larger triangles are sampled at
 * (n + 1)(n + 2)/2 + 1 points. Each sample reads the nearest texel (the one
 * the point falls in) with the sampler's wrap modes: exact texel values, no
 * filtering. Points and lines are sampled at their vertices. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bake.h"
#include "bn/bn_checked.h"

enum { BAKE_TEXEL_MAX_SUBDIV = 16 };

void bake_texels_init(bake_texels *t)
{
    memset(t, 0, sizeof *t);
    t->min_roughness = 1.0f;
    t->max_roughness = 0.0f;
}

void bake_texels_merge(bake_texels *into, const bake_texels *t)
{
    into->metal |= t->metal;
    into->dielectric |= t->dielectric;
    if (t->metal_samples) {
        into->min_roughness = fminf(into->min_roughness, t->min_roughness);
        into->max_roughness = fmaxf(into->max_roughness, t->max_roughness);
    }
    into->max_metallic = fmaxf(into->max_metallic, t->max_metallic);
    into->samples += t->samples;
    into->metal_samples += t->metal_samples;
    into->textured |= t->textured;
}

/* The decoded image of a material's metallicRoughness texture, or NULL (no
 * texture, no core image, or no pixels). */
const bn_gltf_image *bake_mr_image(const bn_gltf_view *v, const bn_gltf_material *g, int *wrap_s, int *wrap_t)
{
    int ti = g->metallic_roughness_texture.texture;
    *wrap_s = *wrap_t = 10497;
    if (ti < 0 || (size_t)ti >= v->texture_count)
        return NULL;
    const bn_gltf_texture *t = &v->textures[ti];
    if (t->source < 0 || (size_t)t->source >= v->image_count)
        return NULL;
    const bn_gltf_image *img = &v->images[t->source];
    if (!img->rgba8 || img->width <= 0 || img->height <= 0)
        return NULL;
    if (t->sampler >= 0 && (size_t)t->sampler < v->sampler_count) {
        if (v->samplers[t->sampler].wrap_s)
            *wrap_s = v->samplers[t->sampler].wrap_s;
        if (v->samplers[t->sampler].wrap_t)
            *wrap_t = v->samplers[t->sampler].wrap_t;
    }
    return img;
}

/* The texel index of coordinate x on an axis of `size` texels (nearest: the
 * texel x * size falls in), with the GL wrap mode; -1 when not finite. */
static int texel_index(double x, int size, int mode)
{
    double p = floor(x * size);
    if (!isfinite(p))
        return -1;
    if (mode == 33071) /* CLAMP_TO_EDGE */
        return p < 0 ? 0 : (p >= size ? size - 1 : (int)p);
    if (mode == 33648) { /* MIRRORED_REPEAT: period 2 size */
        double q = fmod(p, 2.0 * size);
        if (q < 0)
            q += 2.0 * size;
        int i = (int)q;
        return i >= size ? 2 * size - 1 - i : i;
    }
    double q = fmod(p, (double)size); /* REPEAT */
    if (q < 0)
        q += size;
    int i = (int)q;
    return i >= size ? size - 1 : i;
}

typedef struct sampler {
    const bn_gltf_image *img;
    int wrap_s, wrap_t;
    int has_xf;
    double xf[6];
    float metallic, roughness; /* the factors */
    int force_metal;
    bake_texels *out;
} sampler;

static void sample_at(sampler *s, double u, double v)
{
    if (s->has_xf) {
        double uu = s->xf[0] * u + s->xf[1] * v + s->xf[2];
        double vv = s->xf[3] * u + s->xf[4] * v + s->xf[5];
        u = uu, v = vv;
    }
    int x = texel_index(u, s->img->width, s->wrap_s), y = texel_index(v, s->img->height, s->wrap_t);
    if (x < 0 || y < 0)
        return;
    const uint8_t *p = s->img->rgba8 + 4 * ((size_t)y * (size_t)s->img->width + (size_t)x);
    float m = s->metallic * (p[2] * (1.0f / 255.0f)), r = s->roughness * (p[1] * (1.0f / 255.0f));
    bake_texels *o = s->out;
    o->samples++;
    o->max_metallic = fmaxf(o->max_metallic, m);
    if (m >= BAKE_METAL_MIN_METALLIC || s->force_metal) {
        o->metal = 1;
        o->metal_samples++;
        o->min_roughness = fminf(o->min_roughness, r);
        o->max_roughness = fmaxf(o->max_roughness, r);
    } else {
        o->dielectric = 1;
    }
}

/* The TEXCOORD_n accessor of a primitive (-1 when absent). */
static int prim_texcoord(const bn_gltf_primitive *pr, int n)
{
    if (n == 0)
        return pr->texcoord0;
    if (n == 1)
        return pr->texcoord1;
    return n > 0 && n < BN_GLTF_MAX_TEXCOORD ? pr->texcoord[n] : -1;
}

bn_result bake_primitive_texels(const scn_level *lv, const bn_gltf_primitive *pr, int force_metal, bake_texels *out,
                                bn_error *err)
{
    const bn_gltf_view *v = lv->view;
    bake_texels_init(out);
    const scn_material *sm = &lv->scene.materials[(pr->material >= 0 && (size_t)pr->material < v->material_count)
                                                      ? (size_t)pr->material
                                                      : v->material_count];
    const bn_gltf_material *g = (pr->material >= 0 && (size_t)pr->material < v->material_count) ? &v->materials[pr->material] : NULL;
    sampler s;
    memset(&s, 0, sizeof s);
    s.metallic = sm->metallic;
    s.roughness = sm->roughness;
    s.force_metal = force_metal;
    s.out = out;
    if (g)
        s.img = bake_mr_image(v, g, &s.wrap_s, &s.wrap_t);
    if (!s.img) {
        /* the factors alone: one "texel" */
        out->samples = 1;
        out->max_metallic = s.metallic;
        if (s.metallic >= BAKE_METAL_MIN_METALLIC || force_metal) {
            out->metal = 1;
            out->metal_samples = 1;
            out->min_roughness = out->max_roughness = s.roughness;
        } else {
            out->dielectric = 1;
        }
        return BN_OK;
    }
    out->textured = 1;
    const bn_gltf_texture_ref *ref = &g->metallic_roughness_texture;
    s.has_xf = ref->has_transform;
    if (s.has_xf)
        memcpy(s.xf, ref->uv_transform, sizeof s.xf);
    int acc = prim_texcoord(pr, ref->texcoord);
    if (acc < 0 || (size_t)acc >= v->accessor_count || pr->position < 0) {
        sample_at(&s, 0.0, 0.0); /* no coordinates: every vertex reads uv (0, 0) */
        return BN_OK;
    }
    size_t nuv = 0;
    float *uv = scn_read_floats(lv, acc, 2, &nuv, err);
    if (!uv)
        return err ? err->code : BN_ERR_INVALID;
    bn_result r = BN_OK;
    uint32_t *idx = NULL;
    size_t ni = v->accessors[pr->position].count;
    if (pr->indices >= 0) {
        ni = v->accessors[pr->indices].count;
        if (!(idx = bn_calloc_array(ni ? ni : 1, sizeof *idx))) {
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
            goto done;
        }
        if ((r = bn_gltf_accessor_read_index(lv->doc, pr->indices, idx, ni, err)) != BN_OK)
            goto done;
    }
    int tris = pr->mode == BN_GLTF_MODE_TRIANGLES || pr->mode == BN_GLTF_MODE_TRIANGLE_STRIP ||
               pr->mode == BN_GLTF_MODE_TRIANGLE_FAN;
    if (!tris) {
        for (size_t k = 0; k < ni; k++) {
            size_t vi = idx ? idx[k] : k;
            if (vi < nuv)
                sample_at(&s, uv[2 * vi], uv[2 * vi + 1]);
        }
        goto done;
    }
    size_t ntri = pr->mode == BN_GLTF_MODE_TRIANGLES ? ni / 3 : (ni >= 3 ? ni - 2 : 0);
    double w = s.img->width, h = s.img->height;
    for (size_t t = 0; t < ntri; t++) {
        size_t k[3];
        scn_tri_corners(pr->mode, t, k);
        double a[3][2];
        int ok = 1;
        for (int j = 0; j < 3; j++) {
            size_t vi = idx ? idx[k[j]] : k[j];
            if (vi >= nuv) {
                ok = 0;
                break;
            }
            double u0 = uv[2 * vi], v0 = uv[2 * vi + 1];
            /* the lattice is laid in texture space: transform the corners */
            a[j][0] = s.has_xf ? s.xf[0] * u0 + s.xf[1] * v0 + s.xf[2] : u0;
            a[j][1] = s.has_xf ? s.xf[3] * u0 + s.xf[4] * v0 + s.xf[5] : v0;
        }
        if (!ok)
            continue; /* an index past the coordinates: the load stage reports it */
        double len = 0;
        for (int j = 0; j < 3; j++) {
            double du = (a[(j + 1) % 3][0] - a[j][0]) * w, dv = (a[(j + 1) % 3][1] - a[j][1]) * h;
            len = fmax(len, sqrt(du * du + dv * dv));
        }
        int n = isfinite(len) ? (int)fmin(ceil(len), (double)BAKE_TEXEL_MAX_SUBDIV) : 1;
        n = n < 1 ? 1 : n;
        int saved = s.has_xf;
        s.has_xf = 0; /* the corners are already in texture space */
        for (int i = 0; i <= n; i++)
            for (int j = 0; i + j <= n; j++) {
                double b1 = (double)i / n, b2 = (double)j / n, b0 = 1.0 - b1 - b2;
                sample_at(&s, b0 * a[0][0] + b1 * a[1][0] + b2 * a[2][0], b0 * a[0][1] + b1 * a[1][1] + b2 * a[2][1]);
            }
        sample_at(&s, (a[0][0] + a[1][0] + a[2][0]) / 3.0, (a[0][1] + a[1][1] + a[2][1]) / 3.0);
        s.has_xf = saved;
    }
done:
    free(uv);
    free(idx);
    return r;
}

/* Every texel of a material's metallicRoughness image (a material no
 * primitive of the scene uses: its texels over the whole image). */
void bake_image_texels(const scn_level *lv, int material, bake_texels *out)
{
    const bn_gltf_view *v = lv->view;
    bake_texels_init(out);
    const bn_gltf_material *g = &v->materials[material];
    sampler s;
    memset(&s, 0, sizeof s);
    s.img = bake_mr_image(v, g, &s.wrap_s, &s.wrap_t);
    s.metallic = (float)g->metallic;
    s.roughness = (float)g->roughness;
    s.out = out;
    if (!s.img)
        return;
    out->textured = 1;
    for (int y = 0; y < s.img->height; y++)
        for (int x = 0; x < s.img->width; x++)
            sample_at(&s, (x + 0.5) / s.img->width, (y + 0.5) / s.img->height);
}
