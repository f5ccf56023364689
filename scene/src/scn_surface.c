/* scn_surface.c: resolving a ray hit into shading data; texture and sky
 * lookups. */
#include <math.h>
#include <string.h>

#include "scn/scn.h"
#include "bn/bn_math.h"

static float wrap_coord(float x, int size, int mode, int *i0, int *i1, float *t)
{
    /* texel centres at (i + 0.5) / size */
    float p = x * (float)size - 0.5f;
    float fl = floorf(p);
    *t = p - fl;
    int a = (int)fl, b = a + 1;
    if (mode == 33071) { /* CLAMP_TO_EDGE */
        a = a < 0 ? 0 : (a >= size ? size - 1 : a);
        b = b < 0 ? 0 : (b >= size ? size - 1 : b);
    } else if (mode == 33648) { /* MIRRORED_REPEAT: period 2 size, mirrored half */
        int period = 2 * size;
        a = ((a % period) + period) % period;
        b = ((b % period) + period) % period;
        a = a >= size ? period - 1 - a : a;
        b = b >= size ? period - 1 - b : b;
    } else { /* REPEAT */
        a = ((a % size) + size) % size;
        b = ((b % size) + size) % size;
    }
    *i0 = a;
    *i1 = b;
    return p;
}

/* sRGB transfer function (IEC 61966-2-1) inverse, for the 256 byte values. */
static float srgb_lut[256];
static int srgb_ready;

static void srgb_init(void)
{
    for (int i = 0; i < 256; i++) {
        double c = i / 255.0;
        srgb_lut[i] = (float)(c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4));
    }
    srgb_ready = 1;
}

static void texel(const scn_texture *t, int x, int y, float out[4])
{
    const uint8_t *p = t->rgba8 + 4 * ((size_t)y * t->width + x);
    for (int c = 0; c < 3; c++)
        out[c] = t->srgb ? srgb_lut[p[c]] : p[c] * (1.0f / 255.0f);
    out[3] = p[3] * (1.0f / 255.0f);
}

void scn_texture_sample(const scn_texture *tex, float u, float v, float out[4])
{
    if (!tex || !tex->rgba8 || tex->width <= 0 || tex->height <= 0 || !isfinite(u) || !isfinite(v)) {
        out[0] = out[1] = out[2] = out[3] = 1.0f;
        return;
    }
    if (!srgb_ready)
        srgb_init(); /* idempotent: every thread writes the same values */
    int x0, x1, y0, y1;
    float tx, ty;
    wrap_coord(u, tex->width, tex->wrap_s, &x0, &x1, &tx);
    wrap_coord(v, tex->height, tex->wrap_t, &y0, &y1, &ty);
    float p00[4], p10[4], p01[4], p11[4];
    texel(tex, x0, y0, p00);
    texel(tex, x1, y0, p10);
    texel(tex, x0, y1, p01);
    texel(tex, x1, y1, p11);
    for (int c = 0; c < 4; c++) {
        float a = p00[c] + (p10[c] - p00[c]) * tx;
        float b = p01[c] + (p11[c] - p01[c]) * tx;
        out[c] = a + (b - a) * ty;
    }
}

/* Make the lookup table before threads start (called by the loader). */
void scn_texture_init(void)
{
    if (!srgb_ready)
        srgb_init();
}

void scn_uv_apply(const scn_uv_xf *xf, const float uv[2], float out[2])
{
    if (!xf || !xf->on) {
        out[0] = uv[0], out[1] = uv[1];
        return;
    }
    float u = uv[0], v = uv[1];
    out[0] = xf->x[0] * u + xf->x[1] * v + xf->x[2];
    out[1] = xf->x[3] * u + xf->x[4] * v + xf->x[5];
}

const float *scn_tri_uv(const scn_scene *s, int set)
{
    if (set > 0 && set < BN_GLTF_MAX_TEXCOORD && s->uvn[set])
        return s->uvn[set];
    return s->uv0;
}

/* The texture coordinate of set `set` at barycentrics (w, u, v) of triangle t. */
static void tri_uv_at(const float *const uv[BN_GLTF_MAX_TEXCOORD], int set, size_t t, float w, float u, float v,
                      float out[2])
{
    const float *a = set > 0 && set < BN_GLTF_MAX_TEXCOORD && uv[set] ? uv[set] : uv[0];
    if (!a) {
        out[0] = out[1] = 0.0f;
        return;
    }
    a += 6 * t;
    out[0] = w * a[0] + u * a[2] + v * a[4];
    out[1] = w * a[1] + u * a[3] + v * a[5];
}

/* A material slot's texel at the point: its TEXCOORD set, its transform. */
static void slot_sample(const scn_scene *s, const float *const uv[BN_GLTF_MAX_TEXCOORD], int tex, int set,
                        const scn_uv_xf *xf, size_t t, float w, float u, float v, float out[4])
{
    float c[2], tc[2];
    tri_uv_at(uv, set, t, w, u, v, c);
    scn_uv_apply(xf, c, tc);
    scn_texture_sample(&s->textures[tex], tc[0], tc[1], out);
}

void scn_shade_material(const scn_scene *s, int mi, const float *const uv[BN_GLTF_MAX_TEXCOORD], size_t t, float w,
                        float u, float v, int front, scn_surface *o)
{
    o->material = mi;
    const scn_material *m = &s->materials[mi];
    tri_uv_at(uv, 0, t, w, u, v, o->uv);
    float tex[4] = {1, 1, 1, 1};
    if (m->base_tex >= 0)
        slot_sample(s, uv, m->base_tex, m->base_uv, &m->base_xf, t, w, u, v, tex);
    /* per texel: metallic = factor x B, roughness = factor x G (glTF 2.0 metallicRoughnessTexture) */
    float metallic = m->metallic, roughness = m->roughness;
    if (m->mr_tex >= 0) {
        float mr[4];
        slot_sample(s, uv, m->mr_tex, m->mr_uv, &m->mr_xf, t, w, u, v, mr);
        metallic *= mr[2];
        roughness *= mr[1];
    }
    o->metallic = metallic;
    o->roughness = roughness;
    for (int c = 0; c < 3; c++) {
        o->base[c] = m->base_color[c] * tex[c];
        o->albedo[c] = o->base[c] * (1.0f - metallic);
        o->emission[c] = 0.0f;
    }
    /* emission is one-sided (the side the geometric normal faces) unless double-sided */
    if (front || m->double_sided) {
        float et[4] = {1, 1, 1, 1};
        if (m->emissive_tex >= 0)
            slot_sample(s, uv, m->emissive_tex, m->emissive_uv, &m->emissive_xf, t, w, u, v, et);
        for (int c = 0; c < 3; c++)
            o->emission[c] = m->emission[c] * et[c];
    }
}

void scn_surface_at(const scn_scene *s, const scn_hit *h, const float dir[3], scn_surface *o)
{
    memset(o, 0, sizeof *o);
    size_t t = h->tri;
    const float *p = s->position + 9 * t, *n = s->normal + 9 * t;
    float w = 1.0f - h->u - h->v;
    for (int k = 0; k < 3; k++)
        o->p[k] = w * p[k] + h->u * p[3 + k] + h->v * p[6 + k];
    bn_vec3f e1 = bn_v3f(p[3] - p[0], p[4] - p[1], p[5] - p[2]);
    bn_vec3f e2 = bn_v3f(p[6] - p[0], p[7] - p[1], p[8] - p[2]);
    bn_vec3f ng = bn_norm3f(bn_cross3f(e1, e2));
    bn_vec3f d = bn_v3f(dir[0], dir[1], dir[2]);
    if (bn_dot3f(ng, d) > 0.0f)
        ng = bn_neg3f(ng);
    bn_vec3f ns = bn_norm3f(bn_v3f(w * n[0] + h->u * n[3] + h->v * n[6], w * n[1] + h->u * n[4] + h->v * n[7],
                                   w * n[2] + h->u * n[5] + h->v * n[8]));
    if (!(bn_dot3f(ns, ns) > 0.5f))
        ns = ng;
    if (bn_dot3f(ns, ng) < 0.0f)
        ns = bn_neg3f(ns);
    o->ng[0] = ng.x, o->ng[1] = ng.y, o->ng[2] = ng.z;
    o->ns[0] = ns.x, o->ns[1] = ns.y, o->ns[2] = ns.z;
    const float *uv[BN_GLTF_MAX_TEXCOORD];
    uv[0] = s->uv0;
    for (int k = 1; k < BN_GLTF_MAX_TEXCOORD; k++)
        uv[k] = s->uvn[k];
    int front = bn_dot3f(bn_norm3f(bn_cross3f(e1, e2)), d) < 0.0f;
    scn_shade_material(s, s->material[t], uv, t, w, h->u, h->v, front, o);
}

/* The sky follows OpenEXR's latitude-longitude convention (ImfEnvmap
 * LatLongMap, +Y up): latitude = asin(y), longitude = atan2(x, z); pixel
 * x = (longitude / (-2 pi) + 0.5) (w - 1), y = (latitude / -pi + 0.5) (h - 1). */
void scn_sky_radiance(const scn_scene *s, const float dir[3], float out[3])
{
    out[0] = out[1] = out[2] = 0.0f;
    if (!s->has_sky || !s->sky.rgb)
        return;
    float len = sqrtf(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!(len > 0.0f))
        return;
    float y = dir[1] / len;
    y = y < -1.0f ? -1.0f : (y > 1.0f ? 1.0f : y);
    float lat = asinf(y);
    float lon = (dir[0] == 0.0f && dir[2] == 0.0f) ? 0.0f : atan2f(dir[0], dir[2]);
    int w = s->sky.width, h = s->sky.height;
    float px = (lon / (-2.0f * BN_PIf) + 0.5f) * (float)(w - 1);
    float py = (lat / -BN_PIf + 0.5f) * (float)(h - 1);
    int x0 = (int)floorf(px), y0 = (int)floorf(py);
    float tx = px - (float)x0, ty = py - (float)y0;
    int x1 = x0 + 1, y1 = y0 + 1;
    x0 = ((x0 % w) + w) % w;
    x1 = ((x1 % w) + w) % w;
    y0 = y0 < 0 ? 0 : (y0 >= h ? h - 1 : y0);
    y1 = y1 < 0 ? 0 : (y1 >= h ? h - 1 : y1);
    const float *a = s->sky.rgb + 3 * ((size_t)y0 * w + x0), *b = s->sky.rgb + 3 * ((size_t)y0 * w + x1);
    const float *c = s->sky.rgb + 3 * ((size_t)y1 * w + x0), *e = s->sky.rgb + 3 * ((size_t)y1 * w + x1);
    for (int k = 0; k < 3; k++) {
        float top = a[k] + (b[k] - a[k]) * tx, bot = c[k] + (e[k] - c[k]) * tx;
        out[k] = (top + (bot - top) * ty) * s->sky_scale;
    }
}
