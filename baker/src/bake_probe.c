/* bake_probe.c: stage 5, the probes (Thesis II's distance impostor, Thesis
 * III's downsampled environment, the split-sum chain as their baseline).
 *
 * bake_probe_render: level 0 of a probe's cube seen from o. Per texel:
 *   - radiance: `spp` rays stratified in the texel's (s, t) square (rows of
 *     equal height, each row split into equal cells, one jittered ray per
 *     cell), each weighted by its cell's area times the solid-angle density
 *     dw / (ds dt) ~ (1 + sc^2 + tc^2)^(-3/2) and normalized: the texel holds
 *     the solid-angle mean of the radiance over it;
 *   - distance: one ray through the texel's centre (spec: "the ray from o
 *     through T's centre direction"), the Euclidean distance to the first hit.
 *   A ray that hits nothing before far_distance sees the sky
 *   (scn_sky_radiance; 0 without one) and its distance is far_distance.
 *   Tasks are (face, row); each task seeds its generator with (seed, face,
 *   row) only, so the cube is identical at any thread count.
 *
 * bake_probe_downsample: the box chain of the spec's "The radiance chain":
 *   L(T) = sum w_k L(C_k) / sum w_k over the four children with their exact
 *   solid angles; d(T) the same mean over the children nearer than far, or
 *   far when all four are at far.
 *
 * bake_probes: every dynamic object with need_probe, in order:
 *   - level 0 at probe_position, face probe_size, desc->probe_spp rays per
 *     texel, shaded by scn_radiance_eval (the static radiance leaving the
 *     hit point toward o);
 *   - far = the smallest power of two >= 2 x max(scene diagonal, distance
 *     from o to the farthest corner of the static bounds), at least 1: larger
 *     than any distance in the level wherever the probe sits, and exactly
 *     representable in HALF and FLOAT (spec "Probe images");
 *   - influence box = the static scene's bounds, grown to contain o. The
 *     baker has no notion of rooms; the whole level is the one box that is
 *     valid for every position of the object. For box projection an indoor
 *     level's bounds are its outer walls (right for a single room, coarse
 *     for several).
 *   - with need_specular, the GGX chain (bake_prefilter.c) of the same face
 *     size with PROBE_SPECULAR_LEVELS levels of perceptual roughness
 *         r_i = 1 - sqrt(1 - i / (L - 1)),  L = min(5, log2(size) + 1)
 *     (0, 0.134, 0.293, 0.5, 1 for L = 5): Filament's lodToPerceptualRoughness
 *     (a quadratic fit of log2(roughness) over 5 levels of a 256 cube). It
 *     puts levels where the split-sum lobe changes fastest (alpha = r^2:
 *     0, 0.018, 0.086, 0.25, 1, about x4 per level as the faces halve), ends
 *     at roughness 1 so a runtime interpolates every roughness between two
 *     stored levels, and makes our chain comparable level by level with
 *     cmgen's (tests/bench/bench_prefilter.c);
 *   - stats: stage[BN_STAGE_PROBE].rays = the probe's own rays + every ray
 *     scn_radiance_eval reported for their hits; its shadow-ray counts are
 *     added to shadow_rays_traced / _skipped.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "bake.h"
#include "bn/bn_checked.h"
#include "bn/bn_cubemap.h"

/* ---- level 0 ---- */

typedef struct probe_job {
    const scn_scene *s;
    float o[3];
    int size, spp, rows;
    float far_f, tmin;
    bake_shade_fn shade;
    void *user;
    uint64_t seed;
    bn_cube_level *lv;
} probe_job;

/* A distinct PCG stream per (stage, face, row): the stage in the high bits
 * keeps the probe's streams apart from other stages seeded the same way. */
static uint64_t probe_stream(int face, int row)
{
    return ((uint64_t)BN_STAGE_PROBE << 48) | ((uint64_t)face << 32) | (uint64_t)(uint32_t)row;
}

static void trace_one(const probe_job *jb, const float dir[3], scn_rng *rng, float rgb[3], float *dist)
{
    scn_hit hit;
    scn_trace_closest(jb->s, jb->o, dir, jb->tmin, jb->far_f, &hit);
    if (hit.hit && hit.t < jb->far_f) {
        if (dist)
            *dist = hit.t;
        if (rgb) {
            scn_surface y;
            scn_surface_at(jb->s, &hit, dir, &y);
            float wo[3] = {-dir[0], -dir[1], -dir[2]};
            jb->shade(jb->user, &y, wo, rng, rgb);
        }
        return;
    }
    if (dist)
        *dist = jb->far_f;
    if (rgb)
        scn_sky_radiance(jb->s, dir, rgb);
}

static void render_row(void *user, size_t task, int thread)
{
    (void)thread;
    const probe_job *jb = user;
    int n = jb->size, face = (int)(task / (size_t)n), j = (int)(task % (size_t)n);
    scn_rng rng;
    scn_rng_seed(&rng, jb->seed, probe_stream(face, j));
    for (int i = 0; i < n; i++) {
        size_t idx = ((size_t)face * n + j) * n + i;
        /* distance: the texel-centre ray */
        bn_vec3d c = bn_cube_dir_from_texel((bn_cube_face)face, i, j, n);
        float dc[3] = {(float)c.x, (float)c.y, (float)c.z};
        trace_one(jb, dc, &rng, NULL, &jb->lv->distance[idx]);
        /* radiance: stratified rows x cells, jittered */
        double acc[3] = {0, 0, 0}, wsum = 0.0;
        for (int row = 0, k = 0; row < jb->rows; row++) {
            int cells = jb->spp / jb->rows + (row < jb->spp % jb->rows);
            for (int cell = 0; cell < cells; cell++, k++) {
                double s = (i + (cell + scn_rng_double(&rng)) / cells) / n;
                double t = (j + (row + scn_rng_double(&rng)) / jb->rows) / n;
                double sc = 2.0 * s - 1.0, tc = 2.0 * t - 1.0, q = 1.0 + sc * sc + tc * tc;
                double w = 1.0 / ((double)cells * q * sqrt(q));
                bn_vec3d d = bn_norm3d(bn_cube_dir_from_face_st((bn_cube_face)face, s, t));
                float df[3] = {(float)d.x, (float)d.y, (float)d.z}, rgb[3];
                trace_one(jb, df, &rng, rgb, NULL);
                for (int ch = 0; ch < 3; ch++)
                    acc[ch] += w * rgb[ch];
                wsum += w;
            }
        }
        for (int ch = 0; ch < 3; ch++)
            jb->lv->rgb[idx * 3 + ch] = (float)(acc[ch] / wsum);
    }
}

bn_result bake_probe_render(const scn_scene *s, const double o[3], int size, int spp, double far_distance,
                            bake_shade_fn shade, void *user, uint64_t seed, int threads, bn_cube_chain *out,
                            double *rays, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bake_probe_render: no output chain");
    memset(out, 0, sizeof *out);
    if (!s || !o || !shade || !isfinite(o[0]) || !isfinite(o[1]) || !isfinite(o[2]))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bake_probe_render: missing scene, position or shading");
    if (size < 1 || size > BN_EXR_MAX_FACE || (size & (size - 1)))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "probe face size %d is not a power of two in 1..%d", size,
                            (int)BN_EXR_MAX_FACE);
    if (spp < 1 || spp > 65536)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "probe rays per texel %d is outside 1..65536", spp);
    if (!(far_distance > 0.0) || !((float)far_distance < INFINITY))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "probe far distance %g is not a positive float", far_distance);
    int levels = bn_cube_mip_levels(size);
    bn_result r = bn_cube_chain_alloc(out, size, levels, 1, err);
    if (r != BN_OK)
        return r;
    int rows = (int)floor(sqrt((double)spp) + 0.5);
    probe_job jb = {s, {(float)o[0], (float)o[1], (float)o[2]}, size, spp, rows < 1 ? 1 : rows,
                    (float)far_distance, (float)far_distance * 1e-7f, shade, user, seed, &out->level[0]};
    if (scn_parallel_for(threads, (size_t)6 * size, render_row, &jb) != BN_OK) {
        bn_cube_chain_free(out);
        return bn_error_set(err, BN_ERR_INTERRUPTED, "interrupted");
    }
    if (rays)
        *rays += (double)6 * size * size * (spp + 1);
    bake_probe_downsample(out, far_distance);
    return BN_OK;
}

/* ---- the box chain ---- */

void bake_probe_downsample(bn_cube_chain *c, double far_distance)
{
    if (!c)
        return;
    float far_f = (float)far_distance;
    for (int l = 0; l + 1 < c->levels; l++) {
        const bn_cube_level *src = &c->level[l];
        bn_cube_level *dst = &c->level[l + 1];
        int n = src->size, m = dst->size;
        if (n < 2 || m * 2 != n) { /* no children (a 1 x 1 level repeated): copy */
            if (n == m) {
                memcpy(dst->rgb, src->rgb, (size_t)6 * n * n * 3 * sizeof(float));
                if (src->distance && dst->distance)
                    memcpy(dst->distance, src->distance, (size_t)6 * n * n * sizeof(float));
            }
            continue;
        }
        /* the children's solid angles from the corner table of the child grid:
         * omega(i, j) = A(i+1, j+1) - A(i, j+1) - A(i+1, j) + A(i, j) with
         * A(u, v) = atan2(u v, sqrt(u^2 + v^2 + 1)) (bn_cube_texel_solid_angle's
         * formula; (n + 1)^2 atan2 instead of 16 per parent) */
        double *corner = malloc((size_t)(n + 1) * (n + 1) * sizeof(double));
        if (corner)
            for (int v = 0; v <= n; v++)
                for (int u = 0; u <= n; u++) {
                    double x = -1.0 + 2.0 * u / n, y = -1.0 + 2.0 * v / n;
                    corner[(size_t)v * (n + 1) + u] = atan2(x * y, sqrt(x * x + y * y + 1.0));
                }
        for (int j = 0; j < m; j++)
            for (int i = 0; i < m; i++) {
                /* the four children's solid angles (the same on every face) */
                double w[4];
                for (int k = 0; k < 4; k++) {
                    int ci = 2 * i + (k & 1), cj = 2 * j + (k >> 1);
                    const double *a = corner ? corner + (size_t)cj * (n + 1) + ci : NULL;
                    w[k] = a ? a[n + 2] - a[n + 1] - a[1] + a[0] : bn_cube_texel_solid_angle(ci, cj, n);
                }
                for (int f = 0; f < 6; f++) {
                    double acc[3] = {0, 0, 0}, wsum = 0, dacc = 0, dw = 0;
                    for (int k = 0; k < 4; k++) {
                        size_t ci = ((size_t)f * n + 2 * j + (k >> 1)) * n + 2 * i + (k & 1);
                        for (int ch = 0; ch < 3; ch++)
                            acc[ch] += w[k] * src->rgb[ci * 3 + ch];
                        wsum += w[k];
                        if (src->distance && src->distance[ci] < far_f) {
                            dacc += w[k] * src->distance[ci];
                            dw += w[k];
                        }
                    }
                    size_t ti = ((size_t)f * m + j) * m + i;
                    for (int ch = 0; ch < 3; ch++)
                        dst->rgb[ti * 3 + ch] = (float)(acc[ch] / wsum);
                    if (src->distance && dst->distance) {
                        float d = dw > 0 ? (float)(dacc / dw) : far_f;
                        /* a mean of values < far stays < far; guard the rounding */
                        dst->distance[ti] = (dw > 0 && !(d < far_f)) ? nextafterf(far_f, 0.0f) : d;
                    }
                }
            }
        free(corner);
    }
}

/* ---- the stage ---- */

typedef struct rad_shade {
    const scn_radiance *rad;
    atomic_uint_fast64_t traced, skipped, rays;
} rad_shade;

static void shade_radiance(void *user, const scn_surface *y, const float wo[3], scn_rng *rng, float out[3])
{
    rad_shade *rs = user;
    if (!rs->rad) { /* no radiance stage: emission only */
        out[0] = y->emission[0], out[1] = y->emission[1], out[2] = y->emission[2];
        return;
    }
    scn_radiance_stats st = {0, 0, 0};
    scn_radiance_eval(rs->rad, y, wo, rng, out, &st);
    /* integer counts: the sums are the same in any order */
    atomic_fetch_add_explicit(&rs->traced, (uint_fast64_t)llround(st.shadow_traced), memory_order_relaxed);
    atomic_fetch_add_explicit(&rs->skipped, (uint_fast64_t)llround(st.shadow_skipped), memory_order_relaxed);
    atomic_fetch_add_explicit(&rs->rays, (uint_fast64_t)llround(st.rays), memory_order_relaxed);
}

static double probe_far(const scn_scene *s, const double o[3])
{
    double m = isfinite(s->diagonal) ? s->diagonal : 0.0;
    for (int k = 0; k < 8; k++) {
        double d2 = 0.0;
        for (int a = 0; a < 3; a++) {
            double c = (k >> a) & 1 ? s->bounds_max[a] : s->bounds_min[a];
            d2 += (c - o[a]) * (c - o[a]);
        }
        if (isfinite(d2))
            m = fmax(m, sqrt(d2));
    }
    double f = 2.0 * m;
    return f > 1.0 ? exp2(ceil(log2(f))) : 1.0;
}

/* The probe's seed: the bake's seed and the object's index, mixed (splitmix64). */
static uint64_t probe_seed(uint64_t seed, size_t index)
{
    uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (uint64_t)(index + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

enum { PROBE_SPECULAR_LEVELS = 5 };

bn_result bake_probes(bake_ctx *c, const scn_radiance *rad, bn_error *err)
{
    size_t need = 0;
    for (size_t k = 0; k < c->dynamic_count; k++)
        need += c->dynamic[k].need_probe ? 1 : 0;
    if (need == 0)
        return BN_OK;
    c->probes = bn_calloc_array(need, sizeof *c->probes);
    if (!c->probes)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %zu probes", need);
    c->probe_count = 0;
    const scn_scene *s = &c->level.scene;
    int valid_bounds = s->tri_count > 0;
    for (int a = 0; a < 3; a++)
        valid_bounds &= isfinite(s->bounds_min[a]) && isfinite(s->bounds_max[a]) && s->bounds_min[a] <= s->bounds_max[a];
    double rays = 0.0;
    bn_result r = BN_OK;
    for (size_t k = 0; k < c->dynamic_count && r == BN_OK; k++) {
        const bake_dynamic *d = &c->dynamic[k];
        if (!d->need_probe)
            continue;
        bake_probe_result *p = &c->probes[c->probe_count];
        memset(p, 0, sizeof *p);
        p->dynamic = (int)k;
        p->far_distance = probe_far(s, d->probe_position);
        rad_shade rs;
        rs.rad = rad;
        atomic_init(&rs.traced, 0);
        atomic_init(&rs.skipped, 0);
        atomic_init(&rs.rays, 0);
        int spp = c->desc && c->desc->probe_spp > 0 ? c->desc->probe_spp : 4;
        uint64_t seed = probe_seed(c->desc ? (uint64_t)c->desc->seed : 1, k);
        r = bake_probe_render(s, d->probe_position, d->probe_size, spp, p->far_distance, shade_radiance, &rs, seed,
                              c->threads, &p->radiance, &rays, err);
        if (r != BN_OK)
            break;
        rays += (double)atomic_load(&rs.rays);
        if (c->stats) {
            c->stats->shadow_rays_traced += (double)atomic_load(&rs.traced);
            c->stats->shadow_rays_skipped += (double)atomic_load(&rs.skipped);
        }
        for (int a = 0; a < 3; a++) {
            double o = d->probe_position[a], h = 0.5 * p->far_distance;
            p->influence_min[a] = valid_bounds ? fmin(s->bounds_min[a], o) : o - h;
            p->influence_max[a] = valid_bounds ? fmax(s->bounds_max[a], o) : o + h;
        }
        if (d->need_specular) {
            int levels = p->radiance.levels < PROBE_SPECULAR_LEVELS ? p->radiance.levels : PROBE_SPECULAR_LEVELS;
            p->specular_roughness = bn_calloc_array((size_t)levels, sizeof(double));
            if (!p->specular_roughness) {
                bn_cube_chain_free(&p->radiance);
                r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for a roughness list");
                break;
            }
            for (int i = 0; i < levels; i++)
                p->specular_roughness[i] = levels > 1 ? 1.0 - sqrt(1.0 - (double)i / (levels - 1)) : 0.0;
            r = bake_prefilter_ggx(&p->radiance, d->probe_size, p->specular_roughness, levels, 0, c->threads,
                                   &p->specular, err);
            if (r != BN_OK) {
                bn_cube_chain_free(&p->radiance);
                free(p->specular_roughness);
                p->specular_roughness = NULL;
                break;
            }
        }
        c->probe_count++;
        if (c->desc && c->desc->progress) /* from the baking thread, between probes */
            c->desc->progress(c->desc->user, BN_STAGE_PROBE, (double)c->probe_count, (double)need);
    }
    if (c->stats)
        c->stats->stage[BN_STAGE_PROBE].rays += rays;
    return r;
}
