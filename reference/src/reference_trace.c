/* reference_trace.c: the reference renderer's path tracer (bn_reference.h).
 *
 * A path from the camera, vertex by vertex (the camera ray passes through
 * the back faces of single-sided materials, which the rasterizer culls:
 * trace_primary):
 *   - nothing hit: the sky (scn_sky_radiance), MIS-weighted against the sky
 *     sampler when the ray was a BSDF sample;
 *   - the static scene, default mode: L_s(y) from scn_radiance_eval (the
 *     baker's code) with y's emission taken out, plus the emission
 *     MIS-weighted against the emitter sampler; the path ends;
 *   - a dynamic metal: next-event estimation (every punctual light with a
 *     shadow ray; one emissive-triangle sample by power; one sky sample),
 *     then a GGX VNDF sample continues the path with the weight
 *     F(v.h) G2 / G1(v) (Heitz 2018);
 *   - a Lambertian surface, full mode (static or dynamic): emission (MIS),
 *     next-event estimation as above with f = rho / pi, a cosine sample
 *     continues with the weight rho, Russian roulette after 3 diffuse
 *     vertices (q = min(1, max(beta)), weight / q);
 *   - a dynamic non-metal, default mode: scn_radiance_eval at the point.
 * MIS: the power heuristic (Veach 1997, beta = 2) between the BSDF sample and
 * each light sampler (emitters, sky), whose directions are disjoint sets.
 *
 * Ray offsets: the baker's, 32 float ulps of the coordinates' size along the
 * geometric normal on the side the ray leaves (scn_radiance.c), and shadow
 * rays stop that short of their target.
 */
#include <float.h>
#include <math.h>
#include <stdatomic.h>
#include <string.h>

#include "bn/bn_brdf.h"
#include "bn/bn_math.h"
#include "reference.h"

enum { REF_RR_START = 3 };

typedef struct hitrec {
    int hit;
    int dynamic;              /* 1: geometry 1 */
    uint32_t tri;
    float t, u, v;
} hitrec;

typedef struct surf {
    double p[3], ng[3], ns[3];
    int material;             /* bake material */
    int node;
    int dynamic;
    uint32_t tri;
    double albedo[3], emission[3];
    double base[3];           /* base colour x texture (the dielectric lobe of a mixed point) */
    double metallic;          /* at the point (factor x texture B) */
    double alpha;             /* metals */
    scn_surface bs;          /* the baker's view of the point */
} surf;

typedef struct tctx {
    const ref_job *j;
    const bn_ref_scene *s;
    scn_rng *rng;
    double rays, evals;
} tctx;

static void trace(tctx *c, const double o[3], const double d[3], double tmin, double tmax, hitrec *h)
{
    float of[3] = {(float)o[0], (float)o[1], (float)o[2]}, df[3] = {(float)d[0], (float)d[1], (float)d[2]};
    scn_hit sh;
    unsigned geom = 0;
    scn_rtc_closest(c->j->fr.rtc_scene, of, df, (float)tmin, tmax < FLT_MAX ? (float)tmax : INFINITY, &sh, &geom);
    c->rays += 1;
    h->hit = sh.hit;
    if (!h->hit)
        return;
    h->dynamic = geom == 1;
    h->tri = sh.tri;
    h->t = sh.t;
    h->u = sh.u;
    h->v = sh.v;
}

/* A camera ray as the rasterizer sees it: glTF culls the back faces of
 * single-sided materials (doubleSided false, the default), so a primary ray
 * goes on through them. Later path vertices see both sides, as the baker's
 * probes do. A bounded number of crossings: a ray through more single-sided
 * back faces than that stops at the last one. */
enum { REF_CULL_CROSSINGS = 64 };
static void trace_primary(tctx *c, const double o[3], const double d[3], double tmin, hitrec *h)
{
    const bn_ref_scene *s = c->s;
    const scn_scene *sc = &s->level.scene;
    for (int crossing = 0;; crossing++) {
        trace(c, o, d, tmin, INFINITY, h);
        if (!h->hit || crossing == REF_CULL_CROSSINGS)
            return;
        const float *P = h->dynamic ? c->j->fr.position + 9 * (size_t)h->tri : sc->position + 9 * (size_t)h->tri;
        int32_t mat = h->dynamic ? s->dyn.material[h->tri] : sc->material[h->tri];
        if (mat < 0 || (size_t)mat >= sc->material_count || sc->materials[mat].double_sided)
            return;
        double e1[3], e2[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = (double)P[3 + k] - P[k];
            e2[k] = (double)P[6 + k] - P[k];
        }
        double ng[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        if (!(ng[0] * d[0] + ng[1] * d[1] + ng[2] * d[2] > 0)) /* a front face (or degenerate): seen */
            return;
        double p[3] = {o[0] + h->t * d[0], o[1] + h->t * d[1], o[2] + h->t * d[2]};
        double m = fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
        tmin = h->t + c->j->fr.eps_scene + 32.0 * FLT_EPSILON * m;
    }
}

/* 1 if nothing blocks (tmin, tmax). */
static int unoccluded(tctx *c, const double o[3], const double d[3], double tmax)
{
    if (!(tmax > 0))
        return 1;
    float of[3] = {(float)o[0], (float)o[1], (float)o[2]}, df[3] = {(float)d[0], (float)d[1], (float)d[2]};
    int blocked = scn_rtc_occluded(c->j->fr.rtc_scene, of, df, 0.0f, tmax < FLT_MAX ? (float)tmax : INFINITY);
    c->rays += 1;
    return !blocked;
}

static double eps_at(const tctx *c, const double p[3])
{
    double m = fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
    return c->j->fr.eps_scene + 32.0 * FLT_EPSILON * m;
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static int finite3(const double a[3]) { return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]); }

static int unit(double v[3])
{
    double l = sqrt(dot3(v, v));
    if (!(l > 0) || !isfinite(l))
        return 0;
    v[0] /= l, v[1] /= l, v[2] /= l;
    return 1;
}

/* Resolve a hit of direction d into a surface. */
static void resolve(tctx *c, const hitrec *h, const double d[3], surf *o)
{
    const bn_ref_scene *s = c->s;
    const scn_scene *sc = &s->level.scene;
    memset(o, 0, sizeof *o);
    o->dynamic = h->dynamic;
    o->tri = h->tri;
    float df[3] = {(float)d[0], (float)d[1], (float)d[2]};
    if (!h->dynamic) {
        scn_hit bh = {1, h->t, h->tri, h->u, h->v};
        scn_surface_at(sc, &bh, df, &o->bs);
        for (int k = 0; k < 3; k++) {
            o->p[k] = o->bs.p[k];
            o->ng[k] = o->bs.ng[k];
            o->ns[k] = o->bs.ns[k];
            o->albedo[k] = o->bs.albedo[k];
            o->base[k] = o->bs.base[k];
            o->emission[k] = o->bs.emission[k] > 0 && isfinite(o->bs.emission[k]) ? o->bs.emission[k] : 0.0;
        }
        o->metallic = o->bs.metallic;
        o->material = o->bs.material;
        o->node = sc->node[h->tri];
        return;
    }
    const float *P = c->j->fr.position + 9 * (size_t)h->tri, *N = c->j->fr.normal + 9 * (size_t)h->tri;
    double w = 1.0 - h->u - h->v;
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) {
        o->p[k] = w * P[k] + h->u * P[3 + k] + h->v * P[6 + k];
        e1[k] = P[3 + k] - P[k];
        e2[k] = P[6 + k] - P[k];
    }
    double ng[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    if (!unit(ng))
        ng[0] = -d[0], ng[1] = -d[1], ng[2] = -d[2];
    int front = dot3(ng, d) < 0;
    if (!front)
        ng[0] = -ng[0], ng[1] = -ng[1], ng[2] = -ng[2];
    double ns[3];
    for (int k = 0; k < 3; k++)
        ns[k] = w * N[k] + h->u * N[3 + k] + h->v * N[6 + k];
    if (!unit(ns))
        memcpy(ns, ng, sizeof ns);
    if (dot3(ns, ng) < 0)
        ns[0] = -ns[0], ns[1] = -ns[1], ns[2] = -ns[2];
    memcpy(o->ng, ng, sizeof ng);
    memcpy(o->ns, ns, sizeof ns);
    o->material = s->dyn.material[h->tri];
    o->node = s->dyn.node[h->tri];
    /* the material at the point: every texture through its TEXCOORD set and transform */
    scn_shade_material(sc, o->material, (const float *const *)s->dyn.uv, h->tri, (float)w, h->u, h->v, front, &o->bs);
    for (int k = 0; k < 3; k++) {
        o->albedo[k] = o->bs.albedo[k];
        o->base[k] = o->bs.base[k];
        o->emission[k] = o->bs.emission[k] > 0 && isfinite(o->bs.emission[k]) ? o->bs.emission[k] : 0.0;
    }
    o->metallic = o->bs.metallic;
    o->alpha = bn_ggx_alpha(o->bs.roughness);
    /* the baker's view, for scn_radiance_eval at dynamic non-metals */
    for (int k = 0; k < 3; k++) {
        o->bs.p[k] = (float)o->p[k];
        o->bs.ng[k] = (float)ng[k];
        o->bs.ns[k] = (float)ns[k];
        o->bs.albedo[k] = (float)o->albedo[k];
        o->bs.emission[k] = (float)o->emission[k];
    }
    o->bs.material = o->material;
}

/* The image's metal mask: a dynamic point whose metallic is at least 0.5. */
static int is_metal(const bn_ref_scene *s, const surf *y)
{
    return y->dynamic && s->mat[y->material].kind == REF_METAL && y->metallic >= 0.5;
}

/* The lobe of mix(dielectric, metal, m) a path takes at y: the metal with
 * probability m (no random number when m is 0 or 1); the dielectric lobe
 * then has the weight (1 - m) / (1 - m) = 1 on the base colour. */
static int take_metal(tctx *c, surf *y)
{
    if (!y->dynamic || c->s->mat[y->material].kind != REF_METAL || !(y->metallic > 0))
        return 0;
    if (y->metallic >= 1 || scn_rng_double(c->rng) < y->metallic)
        return 1;
    for (int k = 0; k < 3; k++) {
        y->albedo[k] = y->base[k];
        y->bs.albedo[k] = (float)y->base[k];
    }
    return 0;
}

/* ---- the metal BRDF ---- */

static void fresnel(const ref_material *m, double mu, double F[3])
{
    mu = mu > 0 ? (mu < 1 ? mu : 1) : 0;
    if (m->fresnel == REF_F_ONE) {
        F[0] = F[1] = F[2] = 1.0;
        return;
    }
    if (m->fresnel == REF_F_SCHLICK) {
        double x = 1.0 - mu, x5 = x * x * x * x * x;
        for (int c = 0; c < 3; c++)
            F[c] = m->f0[c] + (1.0 - m->f0[c]) * x5;
        return;
    }
    double u = mu * (m->samples - 1);
    int i = (int)u;
    i = i < m->samples - 2 ? i : m->samples - 2;
    double t = u - i;
    for (int c = 0; c < 3; c++)
        F[c] = m->F[c][i] + (m->F[c][i + 1] - m->F[c][i]) * t;
}

typedef struct frame3 {
    double t[3], b[3], n[3];
} frame3;

static void make_frame(const double n[3], frame3 *f)
{
    bn_vec3d t, b;
    bn_basis3d(bn_v3d(n[0], n[1], n[2]), &t, &b);
    f->t[0] = t.x, f->t[1] = t.y, f->t[2] = t.z;
    f->b[0] = b.x, f->b[1] = b.y, f->b[2] = b.z;
    memcpy(f->n, n, sizeof f->n);
}

static void to_local(const frame3 *f, const double w[3], double l[3])
{
    l[0] = dot3(w, f->t), l[1] = dot3(w, f->b), l[2] = dot3(w, f->n);
}

static void to_world(const frame3 *f, const double l[3], double w[3])
{
    for (int k = 0; k < 3; k++)
        w[k] = l[0] * f->t[k] + l[1] * f->b[k] + l[2] * f->n[k];
}

/* f(v, l) (n.l) and the pdf of l under VNDF sampling; v, l local, unit. */
static void metal_eval(const ref_material *m, double alpha, const double v[3], const double l[3], double fcos[3],
                       double *pdf)
{
    fcos[0] = fcos[1] = fcos[2] = 0.0;
    *pdf = 0.0;
    if (!(v[2] > 0) || !(l[2] > 0))
        return;
    double h[3] = {v[0] + l[0], v[1] + l[1], v[2] + l[2]};
    if (!unit(h))
        return;
    double voh = dot3(v, h);
    if (!(voh > 0))
        return;
    double D = bn_ggx_d(h[2], alpha), G2 = bn_ggx_g2(v[2], l[2], alpha), G1 = bn_ggx_g1(v[2], alpha);
    double F[3];
    fresnel(m, voh, F);
    double base = D * G2 / (4.0 * v[2]); /* f (n.l) = D G2 F / (4 n.v) */
    for (int c = 0; c < 3; c++)
        fcos[c] = base * F[c];
    *pdf = G1 * D / (4.0 * v[2]);
}

static double mis(double a, double b)
{
    double a2 = a * a, b2 = b * b;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0;
}

/* ---- lights ---- */

static double spot_falloff(double cos_outer, double cos_inner, double ct)
{
    double t = (ct - cos_outer) / fmax(0.001, cos_inner - cos_outer);
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    return t * t;
}

typedef void (*bsdf_fn)(const void *user, const double wi[3], double fcos[3], double *pdf);

/* Next-event estimation at x (lifted origin o): punctual lights, one emitter
 * sample, one sky sample; bsdf gives f (n.l) and the BSDF pdf of a world
 * direction. Adds to L. */
static void nee(tctx *c, const surf *x, const double o[3], double eps, bsdf_fn bsdf, const void *bu, double L[3])
{
    const bn_ref_scene *s = c->s;
    const scn_scene *sc = &s->level.scene;
    /* punctual lights (KHR_lights_punctual, as scn_radiance.c) */
    for (size_t i = 0; i < sc->light_count; i++) {
        const scn_light *l = &sc->lights[i];
        double I[3];
        for (int k = 0; k < 3; k++)
            I[k] = l->intensity[k] > 0 && isfinite(l->intensity[k]) ? l->intensity[k] : 0.0;
        if (!(bn_luminance_d(I) > 0))
            continue;
        double ld[3] = {l->direction[0], l->direction[1], l->direction[2]};
        if (!unit(ld))
            ld[0] = 0, ld[1] = 0, ld[2] = -1;
        double w[3], g, tmax;
        if (l->type == SCN_LIGHT_DIRECTIONAL) {
            w[0] = -ld[0], w[1] = -ld[1], w[2] = -ld[2];
            g = 1.0;
            tmax = INFINITY;
        } else {
            double dd[3] = {l->position[0] - x->p[0], l->position[1] - x->p[1], l->position[2] - x->p[2]};
            double d2 = dot3(dd, dd);
            if (!(d2 > 0) || !isfinite(d2))
                continue;
            double dist = sqrt(d2);
            for (int k = 0; k < 3; k++)
                w[k] = dd[k] / dist;
            g = 1.0 / d2;
            if (l->range > 0 && isfinite(l->range)) {
                double q = dist / l->range, win = 1.0 - q * q * q * q;
                g *= win < 0 ? 0 : (win > 1 ? 1 : win);
            }
            if (l->type == SCN_LIGHT_SPOT) {
                double co = bn_clampd(l->cos_outer, -1.0, 1.0), ci = bn_clampd(l->cos_inner, co, 1.0);
                g *= spot_falloff(co, ci, -dot3(w, ld));
            }
            tmax = dist - eps - 32.0 * FLT_EPSILON * dist;
        }
        if (!(g > 0) || !(dot3(w, x->ng) > 0))
            continue;
        double fc[3], pdf;
        bsdf(bu, w, fc, &pdf);
        if (!(bn_luminance_d(fc) > 0))
            continue;
        if (!unoccluded(c, o, w, tmax))
            continue;
        for (int k = 0; k < 3; k++)
            L[k] += fc[k] * I[k] * g;
    }
    /* one emissive triangle sample by power */
    if (sc->emissive_count > 0) {
        double u0 = scn_rng_double(c->rng), u1 = scn_rng_double(c->rng), u2 = scn_rng_double(c->rng);
        size_t lo = 0, hi = sc->emissive_count - 1;
        while (lo < hi) {
            size_t mid = lo + (hi - lo) / 2;
            if (sc->emissive_cdf[mid] > u0)
                hi = mid;
            else
                lo = mid + 1;
        }
        uint32_t t = sc->emissive_tri[lo];
        double p_t = t < sc->tri_count ? s->emit_pdf[t] : 0.0;
        if (p_t > 0) {
            const float *v = sc->position + 9 * (size_t)t;
            double e1[3] = {v[3] - v[0], v[4] - v[1], v[5] - v[2]}, e2[3] = {v[6] - v[0], v[7] - v[1], v[8] - v[2]};
            double cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            double a2 = sqrt(dot3(cr, cr));
            if (a2 > 0 && isfinite(a2)) {
                double n[3] = {cr[0] / a2, cr[1] / a2, cr[2] / a2};
                double su = sqrt(u1), ba = su * (1.0 - u2), bb = su * u2, p[3];
                for (int k = 0; k < 3; k++)
                    p[k] = v[k] + ba * e1[k] + bb * e2[k];
                double dd[3] = {p[0] - x->p[0], p[1] - x->p[1], p[2] - x->p[2]};
                double d2 = dot3(dd, dd);
                if (d2 > 0 && isfinite(d2)) {
                    double dist = sqrt(d2), w[3] = {dd[0] / dist, dd[1] / dist, dd[2] / dist};
                    double cl = -dot3(n, w);
                    if (cl < 0 && sc->materials[sc->material[t]].double_sided)
                        cl = -cl, n[0] = -n[0], n[1] = -n[1], n[2] = -n[2];
                    if (cl > 0 && dot3(w, x->ng) > 0) {
                        scn_hit bh = {1, (float)dist, t, (float)ba, (float)bb};
                        float wf[3] = {(float)w[0], (float)w[1], (float)w[2]};
                        scn_surface ys;
                        scn_surface_at(sc, &bh, wf, &ys);
                        double le[3];
                        for (int k = 0; k < 3; k++)
                            le[k] = ys.emission[k] > 0 && isfinite(ys.emission[k]) ? ys.emission[k] : 0.0;
                        double fc[3], pb;
                        bsdf(bu, w, fc, &pb);
                        double pl = p_t / (0.5 * a2) * d2 / cl; /* solid-angle pdf */
                        if (bn_luminance_d(le) > 0 && bn_luminance_d(fc) > 0 && pl > 0 && isfinite(pl)) {
                            double el = eps_at(c, p);
                            double tmax = dist - eps - el - 32.0 * FLT_EPSILON * dist;
                            if (unoccluded(c, o, w, tmax)) {
                                double wl = mis(pl, pb);
                                for (int k = 0; k < 3; k++)
                                    L[k] += fc[k] * le[k] * wl / pl;
                            }
                        }
                    }
                }
            }
        }
    }
    /* one sky sample */
    if (sc->has_sky) {
        double u0 = scn_rng_double(c->rng), u1 = scn_rng_double(c->rng), u2 = scn_rng_double(c->rng);
        double w[3], pl;
        ref_sky_sample(s, u0, u1, u2, w, &pl);
        if (dot3(w, x->ng) > 0 && pl > 0) {
            double fc[3], pb;
            bsdf(bu, w, fc, &pb);
            if (bn_luminance_d(fc) > 0) {
                float wf[3] = {(float)w[0], (float)w[1], (float)w[2]}, Ls[3];
                scn_sky_radiance(sc, wf, Ls);
                double le[3] = {Ls[0], Ls[1], Ls[2]};
                if (bn_luminance_d(le) > 0 && unoccluded(c, o, w, INFINITY)) {
                    double wl = mis(pl, pb);
                    for (int k = 0; k < 3; k++)
                        L[k] += fc[k] * (le[k] > 0 && isfinite(le[k]) ? le[k] : 0.0) * wl / pl;
                }
            }
        }
    }
}

/* BSDFs as callbacks for nee(). */
typedef struct metal_ctx {
    const ref_material *m;
    double alpha;
    frame3 f;
    double v[3];              /* local */
} metal_ctx;

static void metal_bsdf(const void *user, const double wi[3], double fcos[3], double *pdf)
{
    const metal_ctx *mc = user;
    double l[3];
    to_local(&mc->f, wi, l);
    metal_eval(mc->m, mc->alpha, mc->v, l, fcos, pdf);
}

typedef struct diffuse_ctx {
    double rho[3];
    double n[3];
} diffuse_ctx;

static void diffuse_bsdf(const void *user, const double wi[3], double fcos[3], double *pdf)
{
    const diffuse_ctx *dc = user;
    double cs = dot3(wi, dc->n);
    if (!(cs > 0)) {
        fcos[0] = fcos[1] = fcos[2] = 0;
        *pdf = 0;
        return;
    }
    for (int k = 0; k < 3; k++)
        fcos[k] = dc->rho[k] / BN_PI * cs;
    *pdf = cs / BN_PI;
}

/* The light pdf (emitter sampler) of a BSDF ray of length dist that hit static triangle tri with cosine cl. */
static double emitter_pdf(const bn_ref_scene *s, uint32_t tri, double dist, double cl)
{
    const scn_scene *sc = &s->level.scene;
    if (tri >= sc->tri_count || !(s->emit_pdf[tri] > 0) || !(cl > 0))
        return 0.0;
    const float *v = sc->position + 9 * (size_t)tri;
    double e1[3] = {v[3] - v[0], v[4] - v[1], v[5] - v[2]}, e2[3] = {v[6] - v[0], v[7] - v[1], v[8] - v[2]};
    double cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    double area = 0.5 * sqrt(dot3(cr, cr));
    if (!(area > 0))
        return 0.0;
    return s->emit_pdf[tri] / area * dist * dist / cl;
}

/* Static radiance by the baker's code: scn_radiance_eval without emission. */
static void static_reflected(tctx *c, const surf *y, const double wo[3], double out[3])
{
    scn_surface b = y->bs;
    b.emission[0] = b.emission[1] = b.emission[2] = 0.0f;
    float wf[3] = {(float)wo[0], (float)wo[1], (float)wo[2]}, L[3];
    scn_radiance_eval(c->s->rad, &b, wf, c->rng, L, NULL);
    c->evals += 1;
    for (int k = 0; k < 3; k++)
        out[k] = L[k];
}

/* One path from the camera. */
static void path(tctx *c, const double org[3], const double dir[3], double tmin0, double L[3])
{
    const bn_ref_scene *s = c->s;
    const bn_ref_frame_desc *d = c->j->d;
    int full = d->full;
    int max_metal = d->max_depth > 0 ? d->max_depth : 8;
    int max_len = d->max_depth > 0 ? d->max_depth : 16;
    double beta[3] = {1, 1, 1}, o[3], w[3];
    memcpy(o, org, sizeof o);
    memcpy(w, dir, sizeof w);
    L[0] = L[1] = L[2] = 0;
    double prev_pdf = 0; /* 0: the camera (no MIS) */
    double tmin = tmin0;
    int metal_vertices = 0, diffuse_vertices = 0;
    for (int len = 0; len < 1 + max_len + max_metal; len++) {
        hitrec h;
        if (len == 0)
            trace_primary(c, o, w, tmin, &h);
        else
            trace(c, o, w, tmin, INFINITY, &h);
        tmin = 0;
        if (!h.hit) {
            const scn_scene *sc = &s->level.scene;
            if (sc->has_sky) {
                float wf[3] = {(float)w[0], (float)w[1], (float)w[2]}, Ls[3];
                scn_sky_radiance(sc, wf, Ls);
                double wm = prev_pdf > 0 ? mis(prev_pdf, ref_sky_pdf(s, w)) : 1.0;
                for (int k = 0; k < 3; k++)
                    L[k] += beta[k] * (Ls[k] > 0 && isfinite(Ls[k]) ? Ls[k] : 0.0) * wm;
            }
            return;
        }
        surf y;
        resolve(c, &h, w, &y);
        double wo[3] = {-w[0], -w[1], -w[2]};
        /* emission: MIS against the emitter sampler for static emitters */
        if (bn_luminance_d(y.emission) > 0) {
            double wm = 1.0;
            if (prev_pdf > 0 && !y.dynamic)
                wm = mis(prev_pdf, emitter_pdf(s, y.tri, h.t, dot3(y.ng, wo)));
            for (int k = 0; k < 3; k++)
                L[k] += beta[k] * y.emission[k] * wm;
        }
        int metal = take_metal(c, &y);
        if (!metal && !full) {
            double Lr[3];
            static_reflected(c, &y, wo, Lr);
            for (int k = 0; k < 3; k++)
                L[k] += beta[k] * Lr[k];
            return;
        }
        double eps = eps_at(c, y.p);
        double ob[3] = {y.p[0] + y.ng[0] * eps, y.p[1] + y.ng[1] * eps, y.p[2] + y.ng[2] * eps};
        double Ld[3] = {0, 0, 0};
        if (metal) {
            if (metal_vertices++ >= max_metal)
                return;
            metal_ctx mc;
            mc.m = &s->mat[y.material];
            mc.alpha = y.alpha;
            double n[3];
            memcpy(n, y.ns, sizeof n);
            if (!(dot3(n, wo) > 1e-6))
                memcpy(n, y.ng, sizeof n); /* an interpolated normal facing away: the geometric one */
            make_frame(n, &mc.f);
            to_local(&mc.f, wo, mc.v);
            nee(c, &y, ob, eps, metal_bsdf, &mc, Ld);
            for (int k = 0; k < 3; k++)
                L[k] += beta[k] * Ld[k];
            if (!(mc.v[2] > 0))
                return;
            double u1 = scn_rng_double(c->rng), u2 = scn_rng_double(c->rng);
            bn_vec3d hl = bn_ggx_sample_vndf(bn_v3d(mc.v[0], mc.v[1], mc.v[2]), mc.alpha, u1, u2);
            double hh[3] = {hl.x, hl.y, hl.z};
            double voh = dot3(mc.v, hh);
            double l[3] = {2 * voh * hh[0] - mc.v[0], 2 * voh * hh[1] - mc.v[1], 2 * voh * hh[2] - mc.v[2]};
            if (!(l[2] > 0) || !(voh > 0))
                return;
            double F[3];
            fresnel(mc.m, voh, F);
            double wgt = bn_ggx_g2(mc.v[2], l[2], mc.alpha) / bn_ggx_g1(mc.v[2], mc.alpha);
            for (int k = 0; k < 3; k++)
                beta[k] *= F[k] * wgt;
            prev_pdf = bn_ggx_g1(mc.v[2], mc.alpha) * bn_ggx_d(hh[2], mc.alpha) / (4.0 * mc.v[2]);
            to_world(&mc.f, l, w);
            if (!unit(w))
                return;
        } else {
            /* Lambertian, full mode */
            if (diffuse_vertices++ >= max_len)
                return;
            diffuse_ctx dc;
            double rho_max = 0;
            for (int k = 0; k < 3; k++) {
                dc.rho[k] = y.albedo[k] > 0 && isfinite(y.albedo[k]) ? (y.albedo[k] < 1 ? y.albedo[k] : 1.0) : 0.0;
                rho_max = fmax(rho_max, dc.rho[k]);
            }
            memcpy(dc.n, y.ns, sizeof dc.n);
            if (!(rho_max > 0))
                return;
            nee(c, &y, ob, eps, diffuse_bsdf, &dc, Ld);
            for (int k = 0; k < 3; k++)
                L[k] += beta[k] * Ld[k];
            double u1 = scn_rng_double(c->rng), u2 = scn_rng_double(c->rng);
            double ct = sqrt(1.0 - u1), st = sqrt(u1), phi = 2.0 * BN_PI * u2;
            frame3 f;
            make_frame(dc.n, &f);
            double l[3] = {st * cos(phi), st * sin(phi), ct};
            to_world(&f, l, w);
            if (!unit(w) || !(dot3(w, y.ng) > 0))
                return;
            for (int k = 0; k < 3; k++)
                beta[k] *= dc.rho[k];
            prev_pdf = ct / BN_PI;
            if (diffuse_vertices >= REF_RR_START) {
                double q = fmin(1.0, fmax(beta[0], fmax(beta[1], beta[2])));
                if (!(scn_rng_double(c->rng) < q))
                    return;
                for (int k = 0; k < 3; k++)
                    beta[k] /= q;
            }
        }
        memcpy(o, ob, sizeof o);
        if (!finite3(beta) || !(bn_luminance_d(beta) > 0))
            return;
    }
}

void ref_trace_row(void *user, size_t row, int thread)
{
    ref_job *j = user;
    const bn_ref_scene *s = j->s;
    const bn_ref_frame_desc *d = j->d;
    int w = d->width, py = (int)row;
    tctx c = {j, s, NULL, 0, 0};
    double bad = 0;
    for (int px = 0; px < w; px++) {
        size_t idx = (size_t)py * w + px;
        scn_rng rng;
        /* state and stream from (seed, pixel), hashed; the key keeps them apart from the baker's */
        uint64_t key = scn_splitmix64(scn_splitmix64(d->seed ^ 0x5245464552454E43ULL) ^ (uint64_t)idx);
        scn_rng_seed(&rng, key, scn_splitmix64(key));
        c.rng = &rng;
        double o[3], dir[3];
        /* the primary hit of the centre ray: object, metal mask */
        d->ray(d->ray_user, d->width, d->height, px, py, o, dir);
        double tmin = 0;
        if (d->znear > 0) {
            double cf = d->forward ? dot3(dir, d->forward) : 1.0;
            tmin = cf > 1e-6 ? d->znear / cf : 0.0;
        }
        hitrec h;
        trace_primary(&c, o, dir, tmin, &h);
        int obj = -1, metal = 0;
        if (h.hit) {
            surf y;
            resolve(&c, &h, dir, &y);
            obj = y.node;
            metal = is_metal(s, &y);
        }
        j->object[idx] = obj;
        j->metal[idx] = (uint8_t)metal;
        float *out = j->rgba + 4 * idx;
        if (d->metal_only && !metal) {
            out[0] = out[1] = out[2] = 0.0f;
            out[3] = h.hit ? 1.0f : 0.0f;
            continue;
        }
        double acc[3] = {0, 0, 0};
        for (int k = 0; k < d->spp; k++) {
            double jx = 0, jy = 0;
            if (d->jitter) {
                jx = scn_rng_double(&rng) - 0.5;
                jy = scn_rng_double(&rng) - 0.5;
            }
            d->ray(d->ray_user, d->width, d->height, px + jx, py + jy, o, dir);
            double t0 = 0;
            if (d->znear > 0) {
                double cf = d->forward ? dot3(dir, d->forward) : 1.0;
                t0 = cf > 1e-6 ? d->znear / cf : 0.0;
            }
            double L[3];
            path(&c, o, dir, t0, L);
            if (!finite3(L) || L[0] < 0 || L[1] < 0 || L[2] < 0) {
                bad += 1;
                continue;
            }
            for (int q = 0; q < 3; q++)
                acc[q] += L[q];
        }
        for (int q = 0; q < 3; q++) {
            double v = acc[q] / d->spp;
            out[q] = (float)(v < FLT_MAX ? v : FLT_MAX);
        }
        out[3] = h.hit ? 1.0f : 0.0f;
    }
    j->rays[thread] += c.rays;
    j->evals[thread] += c.evals;
    j->bad[thread] += bad;
    int done = atomic_fetch_add(&j->rows_done, 1) + 1;
    if (thread == 0 && d->progress)
        d->progress(d->progress_user, done, d->height);
}
