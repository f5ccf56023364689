/* bake_vpl.c: stage 3, virtual point lights (Thesis IV; Keller 1997,
 * "Instant Radiosity"): light paths from the static scene's lights, a VPL at
 * the start of every path on an emissive triangle and at every diffuse
 * scattering vertex (spec, "Virtual point lights"), then clustering down to
 * desc->vpl_out for the written set.
 *
 * Estimator. One light-selection distribution over the sources, by their
 * emitted luminous power (estimates, below): each punctual light, the
 * emissive triangles as one group (then a triangle by scene.emissive_cdf),
 * and the sky. Path i (of N) picks source s with probability P_s and carries
 *
 *     Phi_i = Phi_s(sample) / (N P_s),
 *
 * where Phi_s(sample) is the flux of a one-sample estimate of the source's
 * emitted flux (its radiance or intensity over the sampling pdf). Every
 * source with P_s > 0 is reached and every sample is divided by its own pdf,
 * so the estimator is unbiased whatever the power estimates are; they only
 * decide the variance:
 *   point        4 pi Y(I)                           (uniform sphere)
 *   spot         2 pi Y(I) ((1 - cos_i) + (cos_i - cos_o) / 3)  (the integral
 *                of KHR's t^2 falloff over the cone; directions uniform in
 *                the outer cone)
 *   directional  pi R^2 Y(E)                          (a disc of the bounding
 *                sphere's radius R, perpendicular to the light)
 *   emissive     scene.emissive_power                 (pi Y(Le) A per side)
 *   sky          pi R^2 scene.sky_power               (flux through the disc)
 * Emissive samples: a triangle by the CDF, a uniform point, a cosine
 * direction (a double-sided emitter picks a side, x2); the start is a VPL of
 * depth 0 with flux pi Le A / (p_t N P_s). Sky samples: a direction by the
 * sky's CDF mixed with 10% uniform (sky_pdf), a start on the disc outside
 * the bounds. Punctual lights and the sky are not in the set (spec).
 * The range window of KHR_lights_punctual, max(min(1 - (d/range)^4, 1), 0),
 * multiplies the flux of a punctual light's path where it first lands (the
 * 1/d^2 part is the density of the paths themselves).
 *
 * At a diffuse hit with albedo rho (scn_surface_at) the VPL stores the
 * arriving flux times rho (it re-emits as a Lambertian emitter); the path
 * continues with a cosine-distributed direction (f cos / pdf = rho) and
 * Russian roulette with q = max(rho): flux *= rho / q, so no component ever
 * grows. Expected VPL flux of depth k in a closed room of albedo rho:
 * Phi_e rho^k (unit_bake_radiance checks it).
 *
 * Random numbers: path i uses the randomized Halton point scn_halton(i, d,
 * scramble(seed)) for d < VPL_HALTON_DIMS (light choice, position, direction,
 * the first two bounces) and a PCG32 stream seeded (seed, i) after that.
 * Paths are grouped into fixed tasks of VPL_TASK_PATHS; their outputs are
 * merged in task order, so the set does not depend on the thread count. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "scn/scn.h"
#include "bn/bn_checked.h"
#include "bn/bn_math.h"

enum { VPL_TASK_PATHS = 64, VPL_HALTON_DIMS = 11, VPL_MAX_DEPTH = 64 };
#define VPL_STAGE_KEY 0x56504c5f53544733ULL /* "VPL_STG3" */

/* ---- small helpers ---- */


static int finite3f(const float v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

/* KHR_lights_punctual's spot falloff (its reference code): t = saturate((cos -
 * cos_outer) / max(0.001, cos_inner - cos_outer)), attenuation t^2 (steep
 * just inside the outer cone, level toward the inner one). */
static double spot_falloff(double cos_outer, double cos_inner, double ct)
{
    double t = (ct - cos_outer) / fmax(0.001, cos_inner - cos_outer);
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    return t * t;
}

/* A direction around unit n: cos theta and phi given. */
static bn_vec3d around(bn_vec3d n, double cos_t, double phi)
{
    bn_vec3d t, b;
    bn_basis3d(n, &t, &b);
    double s = sqrt(fmax(0.0, 1.0 - cos_t * cos_t));
    bn_vec3d d = bn_add3d(bn_add3d(bn_scale3d(t, s * cos(phi)), bn_scale3d(b, s * sin(phi))), bn_scale3d(n, cos_t));
    return bn_norm3d(d);
}

/* Cosine-distributed direction about n (pdf cos / pi; Malley's method). */
static bn_vec3d cosine_dir(bn_vec3d n, double u1, double u2) { return around(n, sqrt(1.0 - u1), 2.0 * BN_PI * u2); }

/* Self-intersection offset at p after a ray of length t: 32 float ulps of
 * the scene's diagonal (the size of vertex coordinates), of |p| and of t (the
 * rounding of a hit point grows with both). Every term is proportional to the
 * scene's scale: the same relative offset at 1e-3 m and at 1e3 m. */
static double ray_eps(const scn_scene *s, const float p[3], double t)
{
    double m = fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
    double diag = s->diagonal > 0 && isfinite(s->diagonal) ? s->diagonal : 0.0;
    return 32.0 * FLT_EPSILON * (diag + m + (isfinite(t) ? t : 0.0));
}

/* ---- the sky as an importance-sampled distribution ---- */

/* Directions by the sky's lat-long CDF (row-major, row 0 = +Y, equal-angle
 * cells: latitude pi (1/2 - (y + [0, 1]) / h), longitude pi (1 - 2 (x + [0, 1]) / w),
 * the layout of scn_sky_radiance), mixed with a uniform sphere with weight
 * VPL_SKY_UNIFORM (defensive sampling, Hesterberg 1995): a cell whose pixel
 * is black but whose bilinear neighbourhood is lit still has pdf > 0. */
#define VPL_SKY_UNIFORM 0.1

typedef struct sky_sampler {
    const double *cdf; /* NULL: uniform */
    int w, h;
} sky_sampler;

static void sky_sampler_init(const scn_scene *s, sky_sampler *ss)
{
    ss->cdf = NULL;
    ss->w = s->sky.width;
    ss->h = s->sky.height;
    size_t n = (size_t)(ss->w > 0 ? ss->w : 0) * (size_t)(ss->h > 0 ? ss->h : 0);
    if (!s->sky_cdf || n == 0)
        return;
    double prev = 0;
    for (size_t i = 0; i < n; i++) {
        double v = s->sky_cdf[i];
        if (!(v >= prev) || !isfinite(v))
            return;
        prev = v;
    }
    if (fabs(prev - 1.0) > 1e-6)
        return;
    ss->cdf = s->sky_cdf;
}

/* pdf (per steradian) of direction d under the mixture. */
static double sky_pdf(const sky_sampler *ss, bn_vec3d d)
{
    double pu = 1.0 / (4.0 * BN_PI);
    if (!ss->cdf)
        return pu;
    double lat = asin(bn_clampd(d.y, -1.0, 1.0));
    double lon = (d.x == 0 && d.z == 0) ? 0.0 : atan2(d.x, d.z);
    int y = (int)floor((0.5 - lat / BN_PI) * ss->h), x = (int)floor((1.0 - lon / BN_PI) * 0.5 * ss->w);
    y = y < 0 ? 0 : (y >= ss->h ? ss->h - 1 : y);
    x = x < 0 ? 0 : (x >= ss->w ? ss->w - 1 : x);
    size_t k = (size_t)y * ss->w + x;
    double pk = ss->cdf[k] - (k ? ss->cdf[k - 1] : 0.0);
    double lat0 = BN_PI * (0.5 - (double)(y + 1) / ss->h), lat1 = BN_PI * (0.5 - (double)y / ss->h);
    double cell = (2.0 * BN_PI / ss->w) * (sin(lat1) - sin(lat0)); /* the cell's solid angle */
    double pc = cell > 0 ? pk / cell : 0.0;
    return VPL_SKY_UNIFORM * pu + (1.0 - VPL_SKY_UNIFORM) * pc;
}

/* A direction toward the sky from (u0, u1, u2); u0 picks the component. */
static bn_vec3d sky_sample(const sky_sampler *ss, double u0, double u1, double u2)
{
    if (!ss->cdf || u0 < VPL_SKY_UNIFORM) {
        double z = 1.0 - 2.0 * u1, r = sqrt(fmax(0.0, 1.0 - z * z)), phi = 2.0 * BN_PI * u2;
        return bn_v3d(r * cos(phi), z, r * sin(phi));
    }
    double p, rest;
    size_t k = scn_cdf_pick(ss->cdf, (size_t)ss->w * ss->h, u1, &p, &rest);
    int y = (int)(k / (size_t)ss->w), x = (int)(k % (size_t)ss->w);
    /* uniform in solid angle inside the cell: sin(lat) uniform, longitude uniform */
    double lat0 = BN_PI * (0.5 - (double)(y + 1) / ss->h), lat1 = BN_PI * (0.5 - (double)y / ss->h);
    double sl = sin(lat0) + rest * (sin(lat1) - sin(lat0));
    double lon = BN_PI * (1.0 - 2.0 * (x + u2) / ss->w);
    double cl = sqrt(fmax(0.0, 1.0 - sl * sl));
    return bn_v3d(cl * sin(lon), sl, cl * cos(lon));
}

/* ---- light sources ---- */

enum { SRC_PUNCTUAL = 0, SRC_EMISSIVE, SRC_SKY };

typedef struct vpl_source {
    int kind, index;
    double power;
} vpl_source;

typedef struct vpl_job {
    const scn_scene *s;
    size_t paths;
    int depth;
    uint32_t scramble;
    uint64_t rng_seed;
    vpl_source *src;
    double *src_cdf;
    size_t src_count;
    sky_sampler sky;
    double center[3], radius;
    /* per task output */
    size_t tasks;
    struct vpl_task_out *out;
} vpl_job;

typedef struct vpl_rec {
    float p[3], n[3], f[3];
    int32_t depth;
} vpl_rec;

typedef struct vpl_task_out {
    vpl_rec *rec;
    size_t count;
    double rays;
    int oom;
} vpl_task_out;

static double light_power(const scn_light *l)
{
    double I[3] = {l->intensity[0], l->intensity[1], l->intensity[2]};
    double y = bn_luminance_d(I);
    if (!(y > 0) || !isfinite(y))
        return 0.0;
    switch (l->type) {
    case SCN_LIGHT_POINT: return 4.0 * BN_PI * y;
    case SCN_LIGHT_SPOT: {
        double co = bn_clampd(l->cos_outer, -1.0, 1.0), ci = bn_clampd(l->cos_inner, co, 1.0);
        return 2.0 * BN_PI * y * ((1.0 - ci) + (ci - co) / 3.0);
    }
    default: return 0.0; /* directional: needs the radius, set by the caller */
    }
}

/* The luminance integral of the sky over the sphere when the loader did not
 * give one: a coarse midpoint rule (it only sets the selection probability). */
static double sky_power_estimate(const scn_scene *s)
{
    if (s->sky_power > 0 && isfinite(s->sky_power))
        return s->sky_power;
    double acc = 0;
    const int nu = 64, nv = 32;
    for (int j = 0; j < nv; j++) {
        double lat = BN_PI * (0.5 - (j + 0.5) / nv);
        for (int i = 0; i < nu; i++) {
            double lon = 2.0 * BN_PI * (i + 0.5) / nu;
            float d[3] = {(float)(cos(lat) * sin(lon)), (float)sin(lat), (float)(cos(lat) * cos(lon))}, L[3];
            scn_sky_radiance(s, d, L);
            double y = bn_luminance_f(L);
            acc += (y > 0 && isfinite(y) ? y : 0.0) * cos(lat);
        }
    }
    return acc * (2.0 * BN_PI / nu) * (BN_PI / nv);
}

/* ---- one path ---- */

static void store(vpl_task_out *o, size_t cap, const float p[3], const float n[3], const double f[3], int depth)
{
    double y = bn_luminance_d(f);
    if (!(y > 0) || !isfinite(y) || !finite3f(p) || !finite3f(n) || o->count >= cap)
        return;
    vpl_rec *r = &o->rec[o->count++];
    for (int k = 0; k < 3; k++) {
        r->p[k] = p[k];
        r->n[k] = n[k];
        float v = (float)f[k];
        r->f[k] = v > 0 && isfinite(v) ? v : 0.0f;
    }
    r->depth = depth;
}

static void trace_path(const vpl_job *j, uint64_t i, vpl_task_out *o, size_t cap)
{
    const scn_scene *s = j->s;
    double h[VPL_HALTON_DIMS];
    for (int d = 0; d < VPL_HALTON_DIMS; d++)
        h[d] = scn_halton(i, d, j->scramble);
    scn_rng rng;
    scn_rng_seed(&rng, j->rng_seed, i);

    double p_src, u_rest;
    size_t si = scn_cdf_pick(j->src_cdf, j->src_count, h[0], &p_src, &u_rest);
    if (!(p_src > 0))
        return;
    const vpl_source *src = &j->src[si];
    double scale = 1.0 / ((double)j->paths * p_src);
    bn_vec3d org, dir;
    double flux[3];
    double range = 0; /* > 0: a punctual light's range window at the first hit */

    if (src->kind == SRC_EMISSIVE) {
        double p_t, u_side;
        size_t k = scn_cdf_pick(s->emissive_cdf, s->emissive_count, u_rest, &p_t, &u_side);
        uint32_t t = s->emissive_tri[k];
        if (!(p_t > 0) || t >= s->tri_count)
            return;
        const float *v = s->position + 9 * (size_t)t;
        bn_vec3d a = bn_v3d(v[0], v[1], v[2]);
        bn_vec3d e1 = bn_v3d(v[3] - v[0], v[4] - v[1], v[5] - v[2]), e2 = bn_v3d(v[6] - v[0], v[7] - v[1], v[8] - v[2]);
        bn_vec3d cr = bn_cross3d(e1, e2);
        double area = 0.5 * bn_len3d(cr);
        if (!(area > 0) || !isfinite(area))
            return; /* zero-area emitter: no flux */
        bn_vec3d n = bn_scale3d(cr, 0.5 / area);
        const scn_material *m = &s->materials[s->material[t]];
        double sides = 1.0;
        if (m->double_sided) {
            sides = 2.0;
            if (u_side >= 0.5)
                n = bn_neg3d(n);
        }
        /* uniform point: (1 - sqrt u1) a + sqrt u1 (1 - u2) b + sqrt u1 u2 c */
        double su = sqrt(h[1]);
        scn_hit hit = {1, 0.0f, t, (float)(su * (1.0 - h[2])), (float)(su * h[2])};
        float nd[3] = {(float)-n.x, (float)-n.y, (float)-n.z};
        scn_surface sf;
        scn_surface_at(s, &hit, nd, &sf);
        double le[3];
        for (int c = 0; c < 3; c++)
            le[c] = sf.emission[c] > 0 && isfinite(sf.emission[c]) ? sf.emission[c] : 0.0;
        /* emitted flux of the sample: pi Le A sides / p_t (a Lambertian emitter) */
        double w = BN_PI * area * sides / p_t * scale;
        for (int c = 0; c < 3; c++)
            flux[c] = le[c] * w;
        bn_vec3d p = bn_add3d(a, bn_add3d(bn_scale3d(e1, hit.u), bn_scale3d(e2, hit.v)));
        float pf[3] = {(float)p.x, (float)p.y, (float)p.z}, nf[3] = {(float)n.x, (float)n.y, (float)n.z};
        store(o, cap, pf, nf, flux, 0);
        if (!(bn_luminance_d(flux) > 0))
            return;
        dir = cosine_dir(n, h[3], h[4]);
        org = bn_add3d(p, bn_scale3d(n, ray_eps(s, pf, 0.0)));
    } else if (src->kind == SRC_SKY) {
        bn_vec3d ws = sky_sample(&j->sky, u_rest, h[3], h[4]); /* toward the sky */
        double pdf = sky_pdf(&j->sky, ws);
        float wf[3] = {(float)ws.x, (float)ws.y, (float)ws.z}, L[3];
        scn_sky_radiance(s, wf, L);
        double R = j->radius;
        if (!(pdf > 0) || !(R > 0))
            return;
        double w = BN_PI * R * R / pdf * scale;
        for (int c = 0; c < 3; c++)
            flux[c] = (L[c] > 0 && isfinite(L[c]) ? L[c] : 0.0) * w;
        if (!(bn_luminance_d(flux) > 0))
            return;
        dir = bn_neg3d(ws);
        bn_vec3d t, b;
        bn_basis3d(ws, &t, &b);
        double r = R * sqrt(h[1]), phi = 2.0 * BN_PI * h[2];
        org = bn_v3d(j->center[0], j->center[1], j->center[2]);
        org = bn_add3d(org, bn_scale3d(ws, 1.5 * R));
        org = bn_add3d(org, bn_add3d(bn_scale3d(t, r * cos(phi)), bn_scale3d(b, r * sin(phi))));
    } else {
        const scn_light *l = &s->lights[src->index];
        double I[3];
        for (int c = 0; c < 3; c++)
            I[c] = l->intensity[c] > 0 && isfinite(l->intensity[c]) ? l->intensity[c] : 0.0;
        bn_vec3d ld = bn_norm3d(bn_v3d(l->direction[0], l->direction[1], l->direction[2]));
        if (!bn_finite3d(ld) || bn_dot3d(ld, ld) < 0.5)
            ld = bn_v3d(0, 0, -1);
        if (l->type == SCN_LIGHT_DIRECTIONAL) {
            double R = j->radius;
            if (!(R > 0))
                return;
            double w = BN_PI * R * R * scale; /* E (lux) through the disc */
            for (int c = 0; c < 3; c++)
                flux[c] = I[c] * w;
            dir = ld;
            bn_vec3d t, b;
            bn_basis3d(ld, &t, &b);
            double r = R * sqrt(h[1]), phi = 2.0 * BN_PI * h[2];
            org = bn_v3d(j->center[0], j->center[1], j->center[2]);
            org = bn_add3d(org, bn_scale3d(ld, -1.5 * R));
            org = bn_add3d(org, bn_add3d(bn_scale3d(t, r * cos(phi)), bn_scale3d(b, r * sin(phi))));
        } else {
            org = bn_v3d(l->position[0], l->position[1], l->position[2]);
            if (!bn_finite3d(org))
                return;
            double w;
            if (l->type == SCN_LIGHT_SPOT) {
                double co = bn_clampd(l->cos_outer, -1.0, 1.0), ci = bn_clampd(l->cos_inner, co, 1.0);
                double ct = 1.0 - h[3] * (1.0 - co); /* uniform in the outer cone */
                dir = around(ld, ct, 2.0 * BN_PI * h[4]);
                w = spot_falloff(co, ci, ct) * 2.0 * BN_PI * (1.0 - co);
            } else {
                double z = 1.0 - 2.0 * h[3], r = sqrt(fmax(0.0, 1.0 - z * z)), phi = 2.0 * BN_PI * h[4];
                dir = bn_v3d(r * cos(phi), z, r * sin(phi));
                w = 4.0 * BN_PI;
            }
            for (int c = 0; c < 3; c++)
                flux[c] = I[c] * w * scale;
            range = l->range > 0 && isfinite(l->range) ? l->range : 0.0;
        }
        if (!(bn_luminance_d(flux) > 0))
            return;
    }

    /* the walk */
    for (int depth = 1; depth <= j->depth; depth++) {
        float of[3] = {(float)org.x, (float)org.y, (float)org.z}, df[3] = {(float)dir.x, (float)dir.y, (float)dir.z};
        if (!finite3f(of) || !finite3f(df))
            return;
        scn_hit hit;
        scn_trace_closest(s, of, df, 0.0f, INFINITY, &hit);
        o->rays += 1;
        if (!hit.hit)
            return;
        if (range > 0) {
            double q = hit.t / range, win = 1.0 - q * q * q * q;
            win = win < 0 ? 0 : (win > 1 ? 1 : win);
            for (int c = 0; c < 3; c++)
                flux[c] *= win;
            range = 0;
        }
        scn_surface sf;
        scn_surface_at(s, &hit, df, &sf);
        if (!finite3f(sf.p) || !(sf.ng[0] * sf.ng[0] + sf.ng[1] * sf.ng[1] + sf.ng[2] * sf.ng[2] > 0.5f))
            return;
        double rho[3], f[3];
        for (int c = 0; c < 3; c++) {
            float a = sf.albedo[c];
            rho[c] = a > 0 && isfinite(a) ? (a < 1 ? a : 1.0) : 0.0;
            f[c] = flux[c] * rho[c];
        }
        store(o, cap, sf.p, sf.ns, f, depth);
        if (depth == j->depth)
            return;
        double q = fmax(rho[0], fmax(rho[1], rho[2]));
        int b = depth - 1; /* bounce dims 5..10 for the first two bounces */
        double u_rr = 5 + 3 * b + 2 < VPL_HALTON_DIMS ? h[5 + 3 * b + 2] : scn_rng_double(&rng);
        if (!(q > 0) || u_rr >= q)
            return;
        double u1 = 5 + 3 * b < VPL_HALTON_DIMS ? h[5 + 3 * b] : scn_rng_double(&rng);
        double u2 = 5 + 3 * b + 1 < VPL_HALTON_DIMS ? h[5 + 3 * b + 1] : scn_rng_double(&rng);
        for (int c = 0; c < 3; c++)
            flux[c] = f[c] / q;
        bn_vec3d ns = bn_v3d(sf.ns[0], sf.ns[1], sf.ns[2]), ng = bn_v3d(sf.ng[0], sf.ng[1], sf.ng[2]);
        dir = cosine_dir(ns, u1, u2);
        if (!(bn_dot3d(dir, ng) > 0))
            return; /* below the geometric surface (shading normals): absorbed */
        double eps = ray_eps(s, sf.p, hit.t);
        org = bn_add3d(bn_v3d(sf.p[0], sf.p[1], sf.p[2]), bn_scale3d(ng, eps));
    }
}

static void vpl_task(void *user, size_t task, int thread)
{
    (void)thread;
    vpl_job *j = user;
    vpl_task_out *o = &j->out[task];
    size_t first = task * VPL_TASK_PATHS, last = first + VPL_TASK_PATHS;
    if (last > j->paths)
        last = j->paths;
    size_t cap = (last - first) * (size_t)(j->depth + 1);
    o->rec = bn_calloc_array(cap ? cap : 1, sizeof(vpl_rec));
    if (!o->rec) {
        o->oom = 1;
        return;
    }
    for (size_t i = first; i < last; i++)
        trace_path(j, i, o, cap);
    if (o->count < cap && o->count > 0) {
        vpl_rec *r = realloc(o->rec, o->count * sizeof(vpl_rec));
        if (r)
            o->rec = r;
    }
}

/* ---- sets: allocation, sorting ---- */

void scn_vpls_free(scn_vpls *v)
{
    free(v->position);
    free(v->normal);
    free(v->flux);
    free(v->depth);
    memset(v, 0, sizeof *v);
}

int scn_vpls_alloc(scn_vpls *v, size_t n)
{
    memset(v, 0, sizeof *v);
    v->position = bn_calloc_array(n ? 3 * n : 1, sizeof(float));
    v->normal = bn_calloc_array(n ? 3 * n : 1, sizeof(float));
    v->flux = bn_calloc_array(n ? 3 * n : 1, sizeof(float));
    v->depth = bn_calloc_array(n ? n : 1, sizeof(int32_t));
    if (!v->position || !v->normal || !v->flux || !v->depth) {
        scn_vpls_free(v);
        return 0;
    }
    v->count = n;
    return 1;
}

typedef struct sort_key {
    double key;
    uint32_t index;
} sort_key;

/* decreasing key, then increasing index: a total order, so qsort is deterministic */
static int cmp_desc(const void *a, const void *b)
{
    const sort_key *x = a, *y = b;
    if (x->key != y->key)
        return x->key > y->key ? -1 : 1;
    return (x->index > y->index) - (x->index < y->index);
}

/* Reorder v by decreasing flux luminance (ties: the current order). */
static int vpls_sort(scn_vpls *v)
{
    size_t n = v->count;
    if (n < 2)
        return 1;
    sort_key *k = bn_calloc_array(n, sizeof *k);
    scn_vpls t;
    if (!k || !scn_vpls_alloc(&t, n)) {
        free(k);
        return 0;
    }
    for (size_t i = 0; i < n; i++) {
        k[i].key = bn_luminance_f(v->flux + 3 * i);
        k[i].index = (uint32_t)i;
    }
    qsort(k, n, sizeof *k, cmp_desc);
    for (size_t i = 0; i < n; i++) {
        size_t s = k[i].index;
        memcpy(t.position + 3 * i, v->position + 3 * s, 3 * sizeof(float));
        memcpy(t.normal + 3 * i, v->normal + 3 * s, 3 * sizeof(float));
        memcpy(t.flux + 3 * i, v->flux + 3 * s, 3 * sizeof(float));
        t.depth[i] = v->depth[s];
    }
    free(k);
    scn_vpls_free(v);
    *v = t;
    return 1;
}

/* ---- clustering ----
 * A deterministic median split in (position / D, W_N x normal) space (D =
 * the scene's diagonal): a set that must become k clusters is split along
 * its widest axis (ties: the lowest axis) where its flux luminance reaches
 * k1 / k of the set's (k1 = k / 2; each side keeps at least as many members
 * as clusters), and the halves become k1 and k - k1 clusters. The flux
 * median gives bright regions (the emitters' VPLs) more clusters: the
 * output VPLs carry similar flux, as instant radiosity wants. W_N = 0.25: a
 * set holding opposite normals (extent 2 -> 0.5) splits by orientation once
 * it is smaller than about half the level. Every member belongs to exactly
 * one cluster, and each cluster's flux is the sum of its members'
 * (accumulated in double): the total is conserved up to float rounding.
 * (unit_bake_radiance measured W_N 0.5 / 0.25 / 0 and count vs flux
 * medians on the Cornell room: 0.25 with flux medians was among the best.)
 *
 * Robust to rounding: the same level at another scale (or moved, or with
 * its floats rounded otherwise) gives features that differ by ~1e-7, and
 * the split is a discrete choice, so a comparison of raw features would
 * decide ties (VPLs on one wall share a coordinate; a cube room has three
 * equal extents) by rounding noise, and one flipped split changes every
 * cluster below it (measured: 1.0e-2 and 1.5e-2 relative RMSE of the
 * probe at 1e-3 and 1e3 of the level's size). So every comparison is of
 * features quantized to VPL_CLUSTER_BIN (1/1024 of the diagonal, of the
 * normal's range of 2 W_N likewise), ordered lexicographically: the split
 * axis first, then decreasing flux luminance (relative to the set's, 2048
 * log bins per octave), then the other features, then the index; the widest
 * axis wins only by more than 1 % and one bin (else the lowest of the
 * near-widest). Flux second: a tie on the split axis (a wall across it)
 * splits the wall's VPLs into a brighter and a dimmer half, which
 * suits the flux median (unit_bake_radiance, L_s's VPL part vs every VPL:
 * 0.071 relative RMSE, against 0.078 for the raw features at b3122b6). The flux cut has a slack of 1e-4 of a mean
 * member's flux, for the same reason: equal fluxes reach k1 / k exactly. A feature
 * then changes the result only when rounding moves it across a bin edge,
 * about 2 x 1e-7 / 1e-3 of the time per VPL, and then by one member.
 * test_stability_scene measures the bake at 1e-3 and 1e3 with clustering. */
#define VPL_CLUSTER_WN 0.25
#define VPL_CLUSTER_BIN (1.0 / 1024.0)
#define VPL_CLUSTER_NKEY 7 /* six features + the flux luminance */

/* one VPL's quantized features in the order of comparison (q[0] the split
 * axis), and its index */
typedef struct cluster_key {
    int64_t q[VPL_CLUSTER_NKEY];
    uint32_t index;
} cluster_key;

typedef struct cluster_job {
    const scn_vpls *in;
    double inv_d;
    int64_t *quant;    /* n x VPL_CLUSTER_NKEY, by VPL index */
    uint32_t *idx;
    cluster_key *keys; /* scratch */
    scn_vpls *out;
    size_t made;
} cluster_job;

static double feature(const cluster_job *cj, uint32_t i, int axis)
{
    return axis < 3 ? cj->in->position[3 * i + axis] * cj->inv_d : VPL_CLUSTER_WN * cj->in->normal[3 * i + axis - 3];
}

/* floor(x / bin + 1/2), clamped far inside int64 (features are finite:
 * positions over the diagonal and normals). The half-bin shift puts the
 * common exact values, 0 (a floor at the origin, a normal's zero
 * components) and +-W_N (axis-aligned normals), mid-bin, where rounding
 * noise cannot move them across an edge. */
static int64_t quantize(double x)
{
    double b = floor(x / VPL_CLUSTER_BIN + 0.5);
    return b < -4e18 ? (int64_t)-4e18 : (b > 4e18 ? (int64_t)4e18 : (int64_t)b);
}

/* a relative flux luminance on a log scale of 2048 bins per octave
 * (3.4e-4 relative), shifted half a bin so that exact powers of two (equal
 * fluxes, 2^-k of the set's) sit mid-bin */
static int64_t quantize_flux(double l)
{
    if (!(l > 0.0))
        return INT64_MIN;
    return (int64_t)floor(log2(l) * 2048.0 + 0.5);
}

static int cmp_cluster_key(const void *a, const void *b)
{
    const cluster_key *x = a, *y = b;
    for (int k = 0; k < VPL_CLUSTER_NKEY; k++)
        if (x->q[k] != y->q[k])
            return x->q[k] < y->q[k] ? -1 : 1;
    return (x->index > y->index) - (x->index < y->index);
}

static void cluster_emit(cluster_job *cj, const uint32_t *m, size_t n)
{
    const scn_vpls *in = cj->in;
    double f[3] = {0, 0, 0}, p[3] = {0, 0, 0}, pu[3] = {0, 0, 0}, nn[3] = {0, 0, 0}, wsum = 0, best = -1;
    int32_t depth = INT32_MAX;
    uint32_t largest = m[0];
    for (size_t a = 0; a < n; a++) {
        uint32_t i = m[a];
        const float *fi = in->flux + 3 * i;
        double w = bn_luminance_f(fi);
        for (int c = 0; c < 3; c++) {
            f[c] += fi[c];
            p[c] += w * in->position[3 * i + c];
            pu[c] += in->position[3 * i + c];
            nn[c] += w * in->normal[3 * i + c];
        }
        wsum += w;
        if (w > best) {
            best = w;
            largest = i;
        }
        if (in->depth[i] < depth)
            depth = in->depth[i];
    }
    size_t o = cj->made++;
    double nl = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    /* a mean normal shorter than 1/4 of the weight: the members face apart */
    int degenerate = !(wsum > 0) || !(nl > 0.25 * wsum);
    for (int c = 0; c < 3; c++) {
        cj->out->flux[3 * o + c] = (float)f[c];
        cj->out->position[3 * o + c] = (float)(wsum > 0 ? p[c] / wsum : pu[c] / (double)n);
        cj->out->normal[3 * o + c] = degenerate ? in->normal[3 * largest + c] : (float)(nn[c] / nl);
    }
    cj->out->depth[o] = depth;
}

static void cluster_split(cluster_job *cj, uint32_t *m, size_t n, size_t k)
{
    if (k <= 1 || n <= 1) {
        cluster_emit(cj, m, n);
        return;
    }
    int64_t lo[6], hi[6];
    for (int a = 0; a < 6; a++)
        lo[a] = INT64_MAX, hi[a] = INT64_MIN;
    for (size_t q = 0; q < n; q++)
        for (int a = 0; a < 6; a++) {
            int64_t v = cj->quant[(size_t)m[q] * VPL_CLUSTER_NKEY + (size_t)a];
            lo[a] = v < lo[a] ? v : lo[a];
            hi[a] = v > hi[a] ? v : hi[a];
        }
    /* the widest axis, unless within 1 % and one bin of a lower one */
    int axis = 0;
    for (int a = 1; a < 6; a++) {
        double ea = (double)(hi[a] - lo[a]), eb = (double)(hi[axis] - lo[axis]);
        if (ea > eb * 1.01 + 1.0)
            axis = a;
    }
    for (size_t q = 0; q < n; q++) {
        const int64_t *f = cj->quant + (size_t)m[q] * VPL_CLUSTER_NKEY;
        cluster_key *ck = &cj->keys[q];
        ck->q[0] = f[axis];
        ck->q[1] = -f[6]; /* then decreasing flux */
        for (int a = 0, o = 2; a < 6; a++)
            if (a != axis)
                ck->q[o++] = f[a];
        ck->index = m[q];
    }
    qsort(cj->keys, n, sizeof *cj->keys, cmp_cluster_key);
    for (size_t q = 0; q < n; q++)
        m[q] = cj->keys[q].index;
    size_t k1 = k / 2, k2 = k - k1;
    /* the split where the flux luminance reaches k1 / k of the set's */
    double tot = 0, acc = 0;
    for (size_t q = 0; q < n; q++)
        tot += bn_luminance_f(cj->in->flux + 3 * (size_t)m[q]);
    /* with a slack of 1e-4 of the mean member's flux: equal fluxes (an
     * emitter's VPLs) reach k1 / k exactly, and their float rounding (~1e-7
     * relative, differently at another scale) must not decide that tie */
    size_t n1 = 0;
    double target = tot * (double)k1 / (double)k + 1e-4 * tot / (double)n;
    while (n1 < n && acc + bn_luminance_f(cj->in->flux + 3 * (size_t)m[n1]) <= target)
        acc += bn_luminance_f(cj->in->flux + 3 * (size_t)m[n1++]);
    n1 = n1 < k1 ? k1 : (n1 > n - k2 ? n - k2 : n1);
    cluster_split(cj, m, n1, k1);
    cluster_split(cj, m + n1, n - n1, k2);
}

bn_result scn_vpl_cluster(const scn_scene *s, const scn_vpls *in, size_t k, scn_vpls *out, bn_error *err)
{
    size_t n = in->count;
    cluster_job cj;
    memset(&cj, 0, sizeof cj);
    cj.in = in;
    cj.inv_d = s->diagonal > 0 && isfinite(s->diagonal) ? 1.0 / s->diagonal : 1.0;
    cj.idx = bn_calloc_array(n, sizeof(uint32_t));
    cj.keys = bn_calloc_array(n, sizeof(cluster_key));
    cj.quant = bn_calloc_array(n, VPL_CLUSTER_NKEY * sizeof(int64_t));
    if (!cj.idx || !cj.keys || !cj.quant || !scn_vpls_alloc(out, k)) {
        free(cj.idx);
        free(cj.keys);
        free(cj.quant);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory clustering %zu VPLs", n);
    }
    cj.out = out;
    /* the flux relative to the set's (flux scales with the level's size^2) */
    double ltot = 0.0;
    for (size_t i = 0; i < n; i++)
        ltot += bn_luminance_f(in->flux + 3 * i);
    double inv_l = ltot > 0.0 && isfinite(ltot) ? 1.0 / ltot : 1.0;
    for (size_t i = 0; i < n; i++) {
        cj.idx[i] = (uint32_t)i;
        int64_t *f = cj.quant + i * VPL_CLUSTER_NKEY;
        for (int a = 0; a < 6; a++)
            f[a] = quantize(feature(&cj, (uint32_t)i, a));
        f[6] = quantize_flux(bn_luminance_f(in->flux + 3 * i) * inv_l);
    }
    cluster_split(&cj, cj.idx, n, k);
    free(cj.idx);
    free(cj.keys);
    free(cj.quant);
    out->count = cj.made;
    if (!vpls_sort(out))
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory sorting VPLs");
    return BN_OK;
}

/* ---- light paths ---- */

bn_result scn_vpl_trace(const scn_scene *s, long paths, int depth, unsigned long seed, int threads, scn_vpls *out,
                        double *rays_out, bn_error *err)
{
    memset(out, 0, sizeof *out);
    if (rays_out)
        *rays_out = 0;
    depth = depth < 0 ? 0 : (depth > VPL_MAX_DEPTH ? VPL_MAX_DEPTH : depth);
    if (paths > 0 && (uint64_t)paths * (uint64_t)(depth + 1) > UINT32_MAX)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "too many VPL paths (%ld)", paths);
    /* the sources and their power estimates */
    vpl_job j;
    memset(&j, 0, sizeof j);
    j.s = s;
    j.depth = depth;
    for (int k = 0; k < 3; k++)
        j.center[k] = 0.5 * (s->bounds_min[k] + s->bounds_max[k]);
    j.radius = 0.5 * (s->diagonal > 0 && isfinite(s->diagonal) ? s->diagonal : 0.0);
    size_t max_src = s->light_count + 2;
    j.src = bn_calloc_array(max_src, sizeof *j.src);
    j.src_cdf = bn_calloc_array(max_src, sizeof *j.src_cdf);
    if (!j.src || !j.src_cdf) {
        free(j.src);
        free(j.src_cdf);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    double total = 0;
    for (size_t i = 0; i < s->light_count; i++) {
        const scn_light *l = &s->lights[i];
        double pw = light_power(l);
        if (l->type == SCN_LIGHT_DIRECTIONAL) {
            double e[3] = {l->intensity[0], l->intensity[1], l->intensity[2]};
            double y = bn_luminance_d(e);
            pw = y > 0 && isfinite(y) ? BN_PI * j.radius * j.radius * y : 0.0;
        }
        if (pw > 0 && isfinite(pw))
            j.src[j.src_count++] = (vpl_source){SRC_PUNCTUAL, (int)i, pw};
    }
    if (s->emissive_count > 0 && s->emissive_tri && s->emissive_cdf && s->emissive_power > 0 &&
        isfinite(s->emissive_power) && fabs(s->emissive_cdf[s->emissive_count - 1] - 1.0) < 1e-6)
        j.src[j.src_count++] = (vpl_source){SRC_EMISSIVE, 0, s->emissive_power};
    if (s->has_sky && s->sky.rgb && s->sky.width > 0 && s->sky.height > 0 && j.radius > 0) {
        double pw = BN_PI * j.radius * j.radius * sky_power_estimate(s);
        if (pw > 0 && isfinite(pw))
            j.src[j.src_count++] = (vpl_source){SRC_SKY, 0, pw};
        sky_sampler_init(s, &j.sky);
    }
    for (size_t i = 0; i < j.src_count; i++) {
        total += j.src[i].power;
        j.src_cdf[i] = total;
    }
    for (size_t i = 0; i < j.src_count; i++)
        j.src_cdf[i] /= total;

    bn_result r = BN_OK;
    double rays = 0;
    scn_vpls all;
    memset(&all, 0, sizeof all);
    if (j.src_count > 0 && paths > 0 && total > 0 && isfinite(total) && s->rtc_scene) {
        j.paths = (size_t)paths;
        uint64_t sk = scn_splitmix64((uint64_t)seed ^ VPL_STAGE_KEY);
        j.scramble = (uint32_t)(sk >> 32);
        j.rng_seed = scn_splitmix64(sk);
        j.tasks = (j.paths + VPL_TASK_PATHS - 1) / VPL_TASK_PATHS;
        j.out = bn_calloc_array(j.tasks, sizeof *j.out);
        if (!j.out)
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %zu VPL tasks", j.tasks);
        if (r == BN_OK) {
            r = scn_parallel_for(threads > 0 ? threads : 1, j.tasks, vpl_task, &j);
            if (r != BN_OK)
                bn_error_set(err, r, "interrupted");
        }
        size_t n = 0;
        int oom = 0;
        for (size_t t = 0; j.out && t < j.tasks; t++) {
            n += j.out[t].count;
            rays += j.out[t].rays;
            oom |= j.out[t].oom;
        }
        if (r == BN_OK && oom)
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory tracing VPL paths");
        if (r == BN_OK && !scn_vpls_alloc(&all, n))
            r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %zu VPLs", n);
        if (r == BN_OK) {
            size_t q = 0;
            for (size_t t = 0; t < j.tasks; t++)
                for (size_t i = 0; i < j.out[t].count; i++, q++) {
                    const vpl_rec *rec = &j.out[t].rec[i];
                    memcpy(all.position + 3 * q, rec->p, sizeof rec->p);
                    memcpy(all.normal + 3 * q, rec->n, sizeof rec->n);
                    memcpy(all.flux + 3 * q, rec->f, sizeof rec->f);
                    all.depth[q] = rec->depth;
                }
        }
        for (size_t t = 0; j.out && t < j.tasks; t++)
            free(j.out[t].rec);
        free(j.out);
    }
    free(j.src);
    free(j.src_cdf);
    if (r == BN_OK && !vpls_sort(&all))
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory sorting VPLs");
    if (r != BN_OK) {
        scn_vpls_free(&all);
        return r;
    }
    *out = all;
    if (rays_out)
        *rays_out = rays;
    return BN_OK;
}

/* ---- the set the radiance evaluates ---- */

bn_result scn_vpl_radiance_set(const scn_scene *s, int bake_max, scn_vpls *all, bn_error *err)
{
    size_t nb = 0;
    for (size_t i = 0; i < all->count; i++)
        nb += all->depth[i] >= 1;
    if (bake_max > 0 && nb > (size_t)bake_max) {
        scn_vpls bounce;
        memset(&bounce, 0, sizeof bounce);
        if (!scn_vpls_alloc(&bounce, nb)) {
            scn_vpls_free(all);
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %zu VPLs", nb);
        }
        size_t k = 0;
        for (size_t i = 0; i < all->count; i++) {
            if (all->depth[i] < 1)
                continue;
            memcpy(bounce.position + 3 * k, all->position + 3 * i, 3 * sizeof(float));
            memcpy(bounce.normal + 3 * k, all->normal + 3 * i, 3 * sizeof(float));
            memcpy(bounce.flux + 3 * k, all->flux + 3 * i, 3 * sizeof(float));
            bounce.depth[k++] = all->depth[i];
        }
        scn_vpls_free(all);
        bn_result r = scn_vpl_cluster(s, &bounce, (size_t)bake_max, all, err);
        scn_vpls_free(&bounce);
        if (r != BN_OK) {
            scn_vpls_free(all);
            return r;
        }
    }
    return BN_OK;
}
