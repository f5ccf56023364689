/* unit_bake_probe.c: the probe stage (bake_probe.c) and the GGX prefilter
 * (bake_prefilter.c) on the synthetic rooms of bake_fixture.h, shaded by this
 * test's own callbacks (never by scn_radiance_eval):
 *   - every texel's distance is the analytic distance to the wall along the
 *     texel-centre ray (relative 1e-5: Embree's float intersection);
 *   - a constant-colour room renders that constant (1e-6 relative);
 *   - the box chain keeps the solid-angle-weighted mean of every level
 *     (1e-6 relative: float storage) and follows the spec's rule per texel;
 *   - distance means skip the far texels (open-top room, no sky);
 *   - a marker per wall shows up at the texel bn_cube_texel_from_dir gives,
 *     on all six faces, and every texel-centre ray that hits a marker is
 *     written at that texel (orientation);
 *   - threads 1 and 2 give bit-identical chains (render and prefilter);
 *   - the prefilter: a uniform environment stays uniform at every level and
 *     direction (1e-5 relative, the white furnace), roughness 0 reproduces the
 *     input bit for bit, and a linear environment 1 + 0.5 g.w prefilters to
 *     1 + 0.5 k(alpha) g.R, k the lobe's mean cosine (1e-2 absolute; measured
 *     4e-3 at roughness 0.2: the box mips average unit vectors, which
 *     shortens them);
 *   - a hot spot (a 2-degree sun at 5000 x the sky) keeps the chain's mean
 *     (1e-3 relative) and matches a brute-force texel sum (relative RMSE 4e-3,
 *     worst texel 1.5e-2; measured 6e-5, 1.9e-3, 6.1e-3 at 1024 samples);
 *   - bake_probes: far, influence, the roughness list, the chains' shapes and
 *     the ray count. */
#include <stdlib.h>

#include "bake.h"
#include "bake_fixture.h"
#include "bn/bn_brdf.h"
#include "bn/bn_cubemap.h"
#include "bn_test.h"

/* bake_probes refers to scn_radiance_eval (scn_radiance.c); this test runs
 * bake_probes with rad = NULL only, which never calls it. A weak definition
 * lets the test link whether or not that stage is in the library. */
__attribute__((weak)) void scn_radiance_eval(const scn_radiance *r, const scn_surface *y, const float wo[3],
                                              scn_rng *rng, float out[3], scn_radiance_stats *st)
{
    (void)r, (void)wo, (void)rng, (void)st;
    out[0] = y->emission[0], out[1] = y->emission[1], out[2] = y->emission[2];
}

/* ---- shade callbacks ---- */

static void shade_albedo(void *user, const scn_surface *y, const float wo[3], scn_rng *rng, float out[3])
{
    (void)user, (void)wo, (void)rng;
    for (int c = 0; c < 3; c++)
        out[c] = y->albedo[c] + y->emission[c];
}

/* varies over the walls, so that the mip means are not trivial */
static void shade_pattern(void *user, const scn_surface *y, const float wo[3], scn_rng *rng, float out[3])
{
    (void)user, (void)wo, (void)rng;
    float g = 1.0f + 0.5f * sinf(3.0f * y->p[0]) * cosf(2.0f * y->p[2]) + 0.25f * y->p[1];
    for (int c = 0; c < 3; c++)
        out[c] = (y->albedo[c] + y->emission[c]) * g;
}

/* consumes random numbers: determinism must survive any thread count */
static void shade_noisy(void *user, const scn_surface *y, const float wo[3], scn_rng *rng, float out[3])
{
    (void)user, (void)wo;
    for (int c = 0; c < 3; c++)
        out[c] = y->albedo[c] * (0.5f + scn_rng_float(rng));
}

/* ---- helpers ---- */

static int room(scn_scene *s, double size, int open_top, int cornell)
{
    bake_fixture_desc d;
    memset(&d, 0, sizeof d);
    d.size = size;
    d.wall_albedo[0] = 0.25f, d.wall_albedo[1] = 0.5f, d.wall_albedo[2] = 0.75f;
    d.open_top = open_top;
    d.left_red_right_green = cornell;
    if (!bake_fixture_room(s, &d))
        return 0;
    bn_error err = {0};
    return scn_trace_build(s, 2, &err) == BN_OK;
}

/* distance from o along unit d to the inside of the box [-h, h]^3; sets *axis
 * (0..2) and *sign of the wall it reaches */
static double box_distance(const double o[3], bn_vec3d d, double h, int *axis, int *sign)
{
    double dd[3] = {d.x, d.y, d.z}, best = INFINITY;
    for (int a = 0; a < 3; a++) {
        if (dd[a] == 0.0)
            continue;
        double t = ((dd[a] > 0 ? h : -h) - o[a]) / dd[a];
        if (t < best) {
            best = t;
            if (axis)
                *axis = a;
            if (sign)
                *sign = dd[a] > 0 ? 1 : -1;
        }
    }
    return best;
}

static size_t texel_index(int f, int i, int j, int n) { return ((size_t)f * n + j) * n + i; }

static void check_distance_and_constant(void)
{
    scn_scene s;
    CHECK(room(&s, 4.0, 0, 0));
    const double o[3] = {0.3, -0.2, 0.1};
    const int n = 32;
    bn_cube_chain ch;
    bn_error err = {0};
    double rays = 0;
    CHECK(bake_probe_render(&s, o, n, 4, 16.0, shade_albedo, NULL, 7, 2, &ch, &rays, &err) == BN_OK);
    CHECK(ch.levels == 6 && ch.level[0].size == n && ch.level[5].size == 1);
    CHECK(rays == 6.0 * n * n * 5);
    double worst = 0, worst_rgb = 0;
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                double t = box_distance(o, bn_cube_dir_from_texel((bn_cube_face)f, i, j, n), 2.0, NULL, NULL);
                size_t k = texel_index(f, i, j, n);
                worst = fmax(worst, fabs(ch.level[0].distance[k] - t) / t);
                for (int c = 0; c < 3; c++)
                    worst_rgb = fmax(worst_rgb, fabs(ch.level[0].rgb[k * 3 + c] - s.materials[0].base_color[c]) /
                                                    s.materials[0].base_color[c]);
            }
    CHECK_MSG(worst <= 1e-5, "distance vs analytic: worst relative error %.3g", worst);
    CHECK_MSG(worst_rgb <= 1e-6, "constant room: worst relative error %.3g", worst_rgb);
    /* every level of a constant room is the constant */
    double worst_mip = 0;
    for (int l = 1; l < ch.levels; l++) {
        int m = ch.level[l].size;
        for (size_t k = 0; k < (size_t)6 * m * m; k++)
            for (int c = 0; c < 3; c++)
                worst_mip = fmax(worst_mip, fabs(ch.level[l].rgb[k * 3 + c] - s.materials[0].base_color[c]));
    }
    CHECK_MSG(worst_mip <= 1e-6, "constant room mips: worst error %.3g", worst_mip);
    /* refusals */
    bn_cube_chain bad;
    CHECK(bake_probe_render(&s, o, 24, 4, 16.0, shade_albedo, NULL, 7, 1, &bad, NULL, &err) == BN_ERR_INVALID_ARG);
    CHECK(bake_probe_render(&s, o, 16, 0, 16.0, shade_albedo, NULL, 7, 1, &bad, NULL, &err) == BN_ERR_INVALID_ARG);
    CHECK(bake_probe_render(&s, o, 16, 4, 0.0, shade_albedo, NULL, 7, 1, &bad, NULL, &err) == BN_ERR_INVALID_ARG);
    CHECK(bake_probe_render(&s, o, 16, 4, 16.0, NULL, NULL, 7, 1, &bad, NULL, &err) == BN_ERR_INVALID_ARG);
    bn_cube_chain_free(&ch);
    scn_scene_free(&s);
}

/* the chain's rule, recomputed here, and the weighted mean of every level */
static void check_chain_rule(const bn_cube_chain *ch, double far, int *mixed)
{
    double total0[3] = {0, 0, 0};
    int n0 = ch->level[0].size;
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < n0; j++)
            for (int i = 0; i < n0; i++)
                for (int c = 0; c < 3; c++)
                    total0[c] += bn_cube_texel_solid_angle(i, j, n0) * ch->level[0].rgb[texel_index(f, i, j, n0) * 3 + c];
    double worst_mean = 0, worst_rule = 0, worst_dist = 0;
    int bad_far = 0;
    for (int l = 1; l < ch->levels; l++) {
        const bn_cube_level *src = &ch->level[l - 1], *dst = &ch->level[l];
        int n = src->size, m = dst->size;
        double total[3] = {0, 0, 0};
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < m; j++)
                for (int i = 0; i < m; i++) {
                    size_t t = texel_index(f, i, j, m);
                    double acc[3] = {0, 0, 0}, w = 0, da = 0, dw = 0;
                    int nfar = 0;
                    for (int k = 0; k < 4; k++) {
                        int ci = 2 * i + (k & 1), cj = 2 * j + (k >> 1);
                        double om = bn_cube_texel_solid_angle(ci, cj, n);
                        size_t cidx = texel_index(f, ci, cj, n);
                        for (int c = 0; c < 3; c++)
                            acc[c] += om * src->rgb[cidx * 3 + c];
                        w += om;
                        if (src->distance[cidx] < (float)far) {
                            da += om * src->distance[cidx];
                            dw += om;
                        } else {
                            nfar++;
                        }
                    }
                    for (int c = 0; c < 3; c++) {
                        double v = dst->rgb[t * 3 + c];
                        total[c] += bn_cube_texel_solid_angle(i, j, m) * v;
                        worst_rule = fmax(worst_rule, fabs(v - acc[c] / w) / fmax(fabs(acc[c] / w), 1e-6));
                    }
                    if (nfar == 4)
                        bad_far += dst->distance[t] != (float)far;
                    else
                        worst_dist = fmax(worst_dist, fabs(dst->distance[t] - da / dw) / (da / dw));
                    if (nfar > 0 && nfar < 4)
                        (*mixed)++;
                    bad_far += nfar < 4 && !(dst->distance[t] < (float)far);
                }
        for (int c = 0; c < 3; c++)
            worst_mean = fmax(worst_mean, fabs(total[c] - total0[c]) / fmax(fabs(total0[c]), 1e-12));
    }
    CHECK_MSG(worst_mean <= 1e-6, "weighted mean not kept: worst relative drift %.3g", worst_mean);
    CHECK_MSG(worst_rule <= 1e-6, "radiance mip rule: worst relative error %.3g", worst_rule);
    CHECK_MSG(worst_dist <= 1e-6, "distance mip rule: worst relative error %.3g", worst_dist);
    CHECK_MSG(bad_far == 0, "%d texels break the far rule", bad_far);
}

static void check_mips(void)
{
    scn_scene s;
    CHECK(room(&s, 4.0, 0, 1));
    const double o[3] = {-0.4, 0.25, 0.6};
    bn_cube_chain ch;
    bn_error err = {0};
    CHECK(bake_probe_render(&s, o, 64, 4, 16.0, shade_pattern, NULL, 3, 2, &ch, NULL, &err) == BN_OK);
    int mixed = 0;
    check_chain_rule(&ch, 16.0, &mixed);
    bn_cube_chain_free(&ch);
    scn_scene_free(&s);

    /* open top, no sky: escaping rays are black at far; distance means skip them */
    CHECK(room(&s, 4.0, 1, 0));
    const double o2[3] = {0.2, -1.0, -0.3};
    const int n = 32;
    CHECK(bake_probe_render(&s, o2, n, 4, 16.0, shade_albedo, NULL, 3, 2, &ch, NULL, &err) == BN_OK);
    int wrong = 0, escaped = 0;
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                int axis = -1, sign = 0;
                bn_vec3d dir = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
                double t = box_distance(o2, dir, 2.0, &axis, &sign);
                size_t k = texel_index(f, i, j, n);
                /* rays that meet the box near an edge of the opening are a tie: skip them */
                double p[3] = {o2[0] + t * dir.x, o2[1] + t * dir.y, o2[2] + t * dir.z};
                int edges = 0;
                for (int a = 0; a < 3; a++)
                    edges += fabs(p[a]) > 2.0 - 1e-4;
                if (edges > 1)
                    continue;
                int esc = axis == 1 && sign > 0;
                escaped += esc;
                /* radiance: black where the whole texel (its 4 corners) sees the sky */
                int dark = esc;
                for (int q = 0; q < 4 && dark; q++) {
                    int ax = -1, sg = 0;
                    bn_vec3d cd = bn_norm3d(bn_cube_dir_from_face_st((bn_cube_face)f, (double)(i + (q & 1)) / n,
                                                                     (double)(j + (q >> 1)) / n));
                    box_distance(o2, cd, 2.0, &ax, &sg);
                    dark = ax == 1 && sg > 0;
                }
                int bad = esc ? ch.level[0].distance[k] != 16.0f : !(fabs(ch.level[0].distance[k] - t) <= 1e-5 * t);
                bad |= dark && ch.level[0].rgb[k * 3] != 0.0f;
                if (bad && wrong < 5)
                    fprintf(stderr, "open top: face %d texel (%d, %d): escaped %d, distance %g (analytic %g), red %g\n",
                            f, i, j, esc, ch.level[0].distance[k], t, ch.level[0].rgb[k * 3]);
                wrong += bad;
            }
    CHECK_MSG(escaped > 100 && wrong == 0, "open top: %d escaped texels, %d wrong", escaped, wrong);
    mixed = 0;
    check_chain_rule(&ch, 16.0, &mixed);
    CHECK_MSG(mixed > 10, "only %d texels mix far and near children: the test does not test", mixed);
    /* the 1 x 1 +Y texel sees the sky through most of its children, yet keeps
     * a wall distance (< far) */
    CHECK(ch.level[ch.levels - 1].distance[BN_CUBE_POS_Y] < 16.0f);
    bn_cube_chain_free(&ch);
    scn_scene_free(&s);
}

/* a small emissive marker on each wall, off-centre in both directions */
static int add_markers(scn_scene *s, double h, double centre[6][3])
{
    size_t t = s->tri_count, cap = t + 12;
    s->position = realloc(s->position, cap * 9 * sizeof(float));
    s->normal = realloc(s->normal, cap * 9 * sizeof(float));
    s->uv0 = realloc(s->uv0, cap * 6 * sizeof(float));
    s->material = realloc(s->material, cap * sizeof(int32_t));
    s->node = realloc(s->node, cap * sizeof(int32_t));
    s->materials = realloc(s->materials, 11 * sizeof(scn_material));
    if (!s->position || !s->normal || !s->uv0 || !s->material || !s->node || !s->materials)
        return 0;
    memset(s->uv0 + t * 6, 0, 12 * 6 * sizeof(float));
    for (int f = 0; f < 6; f++) {
        scn_material *m = &s->materials[5 + f];
        memset(m, 0, sizeof *m);
        m->gltf_index = 5 + f;
        m->base_tex = m->mr_tex = m->emissive_tex = -1;
        m->base_color[3] = 1.0f;
        m->double_sided = 1;
        m->emission[0] = 10.0f * (float)(f + 1), m->emission[1] = 1.0f, m->emission[2] = 0.0f;
    }
    s->material_count = 11;
    /* in-plane offsets (a, b) per face, in units of h: distinct signs catch flips and swaps */
    static const double off[6][2] = {{0.45, -0.3}, {-0.35, 0.2}, {0.3, 0.5}, {-0.4, -0.25}, {0.25, -0.45}, {-0.3, 0.4}};
    const double q = 0.12 * h, wall = 0.97 * h;
    for (int f = 0; f < 6; f++) {
        int axis = f / 2, ua = (axis + 1) % 3, va = (axis + 2) % 3;
        double sign = f % 2 ? -1.0 : 1.0;
        double c[3];
        c[axis] = sign * wall, c[ua] = off[f][0] * h, c[va] = off[f][1] * h;
        float p[4][3];
        for (int k = 0; k < 4; k++) {
            double du = (k == 1 || k == 2) ? q : -q, dv = k >= 2 ? q : -q;
            p[k][axis] = (float)c[axis], p[k][ua] = (float)(c[ua] + du), p[k][va] = (float)(c[va] + dv);
        }
        bake_fixture__quad(s, &t, p[0], p[1], p[2], p[3], 5 + f);
        for (int a = 0; a < 3; a++)
            centre[f][a] = c[a];
    }
    s->tri_count = t;
    return 1;
}

static void check_orientation(void)
{
    bake_fixture_desc d;
    memset(&d, 0, sizeof d);
    d.size = 4.0;
    d.wall_albedo[0] = d.wall_albedo[1] = d.wall_albedo[2] = 0.5f;
    scn_scene s;
    double centre[6][3];
    CHECK(bake_fixture_room(&s, &d) && add_markers(&s, 2.0, centre));
    bn_error err = {0};
    CHECK(scn_trace_build(&s, 2, &err) == BN_OK);
    const double o[3] = {0.1, -0.15, 0.05};
    const int n = 64;
    bn_cube_chain ch;
    CHECK(bake_probe_render(&s, o, n, 4, 16.0, shade_albedo, NULL, 11, 2, &ch, NULL, &err) == BN_OK);
    /* 1. the texel of each marker's centre direction holds that marker */
    for (int f = 0; f < 6; f++) {
        bn_vec3d dir = bn_v3d(centre[f][0] - o[0], centre[f][1] - o[1], centre[f][2] - o[2]);
        int i, j;
        bn_cube_face face = bn_cube_texel_from_dir(dir, n, &i, &j);
        const float *rgb = ch.level[0].rgb + texel_index((int)face, i, j, n) * 3;
        CHECK_MSG((int)face == f && fabsf(rgb[0] - 10.0f * (f + 1)) < 1e-4f && rgb[1] == 1.0f,
                  "marker %d: its direction is texel (%d, %d) of face %d, which holds (%g, %g, %g)", f, i, j,
                  (int)face, rgb[0], rgb[1], rgb[2]);
    }
    /* 2. every texel whose centre ray hits a marker (analytically) has the
     *    marker's distance, and is written where bn_cube_dir_from_texel points */
    int hits[6] = {0}, wrong = 0;
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                bn_vec3d dir = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
                double dd[3] = {dir.x, dir.y, dir.z};
                size_t k = texel_index(f, i, j, n);
                for (int m = 0; m < 6; m++) {
                    int axis = m / 2, ua = (axis + 1) % 3, va = (axis + 2) % 3;
                    double t = (centre[m][axis] - o[axis]) / dd[axis];
                    if (!(t > 0))
                        continue;
                    double pu = o[ua] + t * dd[ua] - centre[m][ua], pv = o[va] + t * dd[va] - centre[m][va];
                    double q = 0.12 * 2.0;
                    if (fabs(pu) < q * 0.98 && fabs(pv) < q * 0.98) { /* clearly inside */
                        hits[m]++;
                        wrong += !(fabs(ch.level[0].distance[k] - t) < 1e-5 * t) || f != m;
                    }
                }
            }
    for (int m = 0; m < 6; m++)
        CHECK_MSG(hits[m] > 20, "marker %d: only %d texel-centre hits", m, hits[m]);
    CHECK_MSG(wrong == 0, "%d marker texels at the wrong distance or face", wrong);
    bn_cube_chain_free(&ch);
    scn_scene_free(&s);
}

static int chains_equal(const bn_cube_chain *a, const bn_cube_chain *b)
{
    if (a->levels != b->levels)
        return 0;
    for (int l = 0; l < a->levels; l++) {
        size_t t = (size_t)6 * a->level[l].size * a->level[l].size;
        if (a->level[l].size != b->level[l].size || memcmp(a->level[l].rgb, b->level[l].rgb, t * 3 * sizeof(float)))
            return 0;
        if ((a->level[l].distance != NULL) != (b->level[l].distance != NULL))
            return 0;
        if (a->level[l].distance && memcmp(a->level[l].distance, b->level[l].distance, t * sizeof(float)))
            return 0;
    }
    return 1;
}

static void check_determinism(void)
{
    scn_scene s;
    CHECK(room(&s, 3.0, 0, 1));
    const double o[3] = {0.2, 0.1, -0.3};
    bn_cube_chain a, b, c;
    bn_error err = {0};
    CHECK(bake_probe_render(&s, o, 32, 5, 16.0, shade_noisy, NULL, 99, 1, &a, NULL, &err) == BN_OK);
    CHECK(bake_probe_render(&s, o, 32, 5, 16.0, shade_noisy, NULL, 99, 2, &b, NULL, &err) == BN_OK);
    CHECK(bake_probe_render(&s, o, 32, 5, 16.0, shade_noisy, NULL, 100, 2, &c, NULL, &err) == BN_OK);
    CHECK_MSG(chains_equal(&a, &b), "render: threads 1 and 2 differ");
    CHECK_MSG(!chains_equal(&a, &c), "render: seeds 99 and 100 give the same cube");
    const double rough[4] = {0.0, 0.2, 0.5, 1.0};
    bn_cube_chain pa, pb;
    CHECK(bake_prefilter_ggx(&a, 32, rough, 4, 64, 1, &pa, &err) == BN_OK);
    CHECK(bake_prefilter_ggx(&a, 32, rough, 4, 64, 3, &pb, &err) == BN_OK);
    CHECK_MSG(chains_equal(&pa, &pb), "prefilter: threads 1 and 3 differ");
    bn_cube_chain_free(&a);
    bn_cube_chain_free(&b);
    bn_cube_chain_free(&c);
    bn_cube_chain_free(&pa);
    bn_cube_chain_free(&pb);
    scn_scene_free(&s);
}

/* an environment chain from a function of the direction (solid-angle means
 * over 4 x 4 sub-texels at level 0, then the box chain) */
static void env_chain(bn_cube_chain *ch, int n, double (*fn)(bn_vec3d d, int c))
{
    int levels = 1;
    while ((n >> (levels - 1)) > 1)
        levels++;
    bn_error err = {0};
    CHECK(bn_cube_chain_alloc(ch, n, levels, 1, &err) == BN_OK);
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                double acc[3] = {0, 0, 0}, w = 0;
                for (int b = 0; b < 4; b++)
                    for (int a = 0; a < 4; a++) {
                        double s = (i + (a + 0.5) / 4) / n, t = (j + (b + 0.5) / 4) / n;
                        double sc = 2 * s - 1, tc = 2 * t - 1, q = 1 + sc * sc + tc * tc, om = 1 / (q * sqrt(q));
                        bn_vec3d d = bn_norm3d(bn_cube_dir_from_face_st((bn_cube_face)f, s, t));
                        for (int c = 0; c < 3; c++)
                            acc[c] += om * fn(d, c);
                        w += om;
                    }
                size_t k = texel_index(f, i, j, n);
                for (int c = 0; c < 3; c++)
                    ch->level[0].rgb[k * 3 + c] = (float)(acc[c] / w);
                ch->level[0].distance[k] = 1.0f;
            }
    bake_probe_downsample(ch, 2.0);
}

static double env_constant(bn_vec3d d, int c)
{
    (void)d;
    static const double v[3] = {0.7, 1.3, 2.1};
    return v[c];
}

static const double lin_g[3] = {0.48, -0.6, 0.64}; /* unit */
static double env_linear(bn_vec3d d, int c)
{
    (void)c;
    return 1.0 + 0.5 * (lin_g[0] * d.x + lin_g[1] * d.y + lin_g[2] * d.z);
}

/* mean of R.l under the split-sum lobe D(h) max(0, R.l), over l (dw_l = 4 (n.h) dw_h) */
static double lobe_mean_cos(double alpha)
{
    double num = 0, den = 0;
    const int N = 200000;
    for (int k = 0; k < N; k++) {
        double s = (k + 0.5) / N, th = 0.25 * BN_PI * s * s, dth = 0.5 * BN_PI * s / N; /* theta_h in [0, pi/4] */
        double w = bn_ggx_d(cos(th), alpha) * 4.0 * cos(th) * sin(th) * dth * cos(2 * th);
        num += w * cos(2 * th);
        den += w;
    }
    return num / den;
}

static void check_prefilter(void)
{
    bn_error err = {0};
    const double rough[6] = {0.0, 0.1, 0.25, 0.5, 0.75, 1.0};
    /* white furnace */
    bn_cube_chain env, out;
    env_chain(&env, 32, env_constant);
    CHECK(bake_prefilter_ggx(&env, 32, rough, 6, 0, 2, &out, &err) == BN_OK);
    double worst = 0;
    for (int l = 0; l < out.levels; l++) {
        int m = out.level[l].size;
        CHECK(m == (32 >> l > 1 ? 32 >> l : 1) && out.level[l].distance == NULL);
        for (size_t k = 0; k < (size_t)6 * m * m; k++)
            for (int c = 0; c < 3; c++)
                worst = fmax(worst, fabs(out.level[l].rgb[k * 3 + c] - env_constant(bn_v3d(0, 0, 1), c)) /
                                        env_constant(bn_v3d(0, 0, 1), c));
    }
    CHECK_MSG(worst <= 1e-5, "white furnace: worst relative error %.3g", worst);
    bn_cube_chain_free(&out);
    bn_cube_chain_free(&env);

    /* roughness 0 reproduces the input (at level 0 and at a smaller level) */
    scn_scene s;
    CHECK(room(&s, 4.0, 0, 1));
    const double o[3] = {0.3, -0.2, 0.1};
    CHECK(bake_probe_render(&s, o, 32, 4, 16.0, shade_pattern, NULL, 5, 2, &env, NULL, &err) == BN_OK);
    const double zero[3] = {0.0, 0.0, 0.0};
    CHECK(bake_prefilter_ggx(&env, 32, zero, 3, 0, 2, &out, &err) == BN_OK);
    for (int l = 0; l < 3; l++)
        CHECK_MSG(memcmp(out.level[l].rgb, env.level[l].rgb, (size_t)6 * out.level[l].size * out.level[l].size * 3 *
                                                                 sizeof(float)) == 0,
                  "roughness 0 at level %d is not the radiance level", l);
    bn_cube_chain_free(&out);
    /* a specular chain finer than the radiance: bilinear lookups of level 0,
     * so every value lies within level 0's range */
    CHECK(bake_prefilter_ggx(&env, 64, zero, 1, 0, 2, &out, &err) == BN_OK);
    CHECK(out.level[0].size == 64);
    float lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < (size_t)6 * 32 * 32 * 3; k++)
        lo = fminf(lo, env.level[0].rgb[k]), hi = fmaxf(hi, env.level[0].rgb[k]);
    int outside = 0;
    for (size_t k = 0; k < (size_t)6 * 64 * 64 * 3; k++)
        outside += out.level[0].rgb[k] < lo || out.level[0].rgb[k] > hi;
    CHECK(outside == 0);
    bn_cube_chain_free(&out);
    /* refusals */
    const double badr[2] = {0.0, 1.5};
    CHECK(bake_prefilter_ggx(&env, 32, badr, 2, 0, 1, &out, &err) == BN_ERR_INVALID_ARG);
    CHECK(bake_prefilter_ggx(&env, 48, zero, 1, 0, 1, &out, &err) == BN_ERR_INVALID_ARG);
    CHECK(bake_prefilter_ggx(&env, 32, zero, 0, 0, 1, &out, &err) == BN_ERR_INVALID_ARG);
    bn_cube_chain_free(&env);
    scn_scene_free(&s);

    /* a linear environment: the lobe is centred on R (orientation of the frames) */
    env_chain(&env, 64, env_linear);
    const double lr[4] = {0.2, 0.4, 0.7, 1.0};
    CHECK(bake_prefilter_ggx(&env, 32, lr, 4, 0, 2, &out, &err) == BN_OK);
    for (int l = 0; l < 4; l++) {
        double k = lobe_mean_cos(bn_ggx_alpha(lr[l])), w = 0;
        int m = out.level[l].size;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < m; j++)
                for (int i = 0; i < m; i++) {
                    bn_vec3d r = bn_cube_dir_from_texel((bn_cube_face)f, i, j, m);
                    double want = 1.0 + 0.5 * k * (lin_g[0] * r.x + lin_g[1] * r.y + lin_g[2] * r.z);
                    w = fmax(w, fabs(out.level[l].rgb[texel_index(f, i, j, m) * 3] - want));
                }
        CHECK_MSG(w <= 1e-2, "linear environment, roughness %.2f (mean cosine %.4f): worst error %.4f", lr[l], k, w);
    }
    bn_cube_chain_free(&out);
    bn_cube_chain_free(&env);
}

/* a sun: 1 everywhere, 5000 more within 2 degrees of sun_dir */
static const double sun_dir[3] = {0.3, 0.8, 0.52};
static double env_sun(bn_vec3d d, int c)
{
    (void)c;
    double l = sqrt(sun_dir[0] * sun_dir[0] + sun_dir[1] * sun_dir[1] + sun_dir[2] * sun_dir[2]);
    double cs = (d.x * sun_dir[0] + d.y * sun_dir[1] + d.z * sun_dir[2]) / l;
    return 1.0 + (cs > cos(2.0 * BN_PI / 180.0) ? 5000.0 : 0.0);
}

/* a hot spot (the split's exact path) keeps the chain's energy and matches a
 * brute-force sum over the texels (alpha >= 0.36: no cell subdivision, so the
 * sum's centre rule is exactly the prefilter's definition) */
static void check_hot_spot(void)
{
    bn_error err = {0};
    bn_cube_chain env, out;
    env_chain(&env, 32, env_sun);
    const double rough[3] = {0.6, 0.8, 1.0};
    /* 1024 samples: FIS's own error on the clipped rest (still 16 x the mean
     * at the sun) stays below the tolerances, which test the exact part */
    CHECK(bake_prefilter_ggx(&env, 32, rough, 3, 1024, 2, &out, &err) == BN_OK);
    double mean_in = 0;
    for (int f = 0; f < 6; f++)
        for (int j = 0; j < 32; j++)
            for (int i = 0; i < 32; i++)
                mean_in += bn_cube_texel_solid_angle(i, j, 32) * env.level[0].rgb[texel_index(f, i, j, 32) * 3];
    for (int l = 0; l < 3; l++) {
        int m = out.level[l].size;
        double alpha = bn_ggx_alpha(rough[l]), mean_out = 0, se = 0, sr = 0, worst = 0;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < m; j++)
                for (int i = 0; i < m; i++) {
                    double v = out.level[l].rgb[texel_index(f, i, j, m) * 3];
                    mean_out += bn_cube_texel_solid_angle(i, j, m) * v;
                    bn_vec3d r = bn_cube_dir_from_texel((bn_cube_face)f, i, j, m);
                    double num = 0, den = 0;
                    for (int g = 0; g < 6; g++)
                        for (int y = 0; y < 32; y++)
                            for (int x = 0; x < 32; x++) {
                                bn_vec3d w = bn_cube_dir_from_texel((bn_cube_face)g, x, y, 32);
                                double c = bn_dot3d(r, w);
                                if (c <= 0)
                                    continue;
                                double k = bn_ggx_d(sqrt(0.5 * (1 + c)), alpha) * c * bn_cube_texel_solid_angle(x, y, 32);
                                num += k * env.level[0].rgb[texel_index(g, x, y, 32) * 3];
                                den += k;
                            }
                    double ref = num / den;
                    se += (v - ref) * (v - ref), sr += ref * ref;
                    worst = fmax(worst, fabs(v - ref) / ref);
                }
        CHECK_MSG(fabs(mean_out - mean_in) / mean_in < 1e-3, "hot spot, roughness %.1f: mean %.5f, input mean %.5f",
                  rough[l], mean_out / (4 * BN_PI), mean_in / (4 * BN_PI));
        CHECK_MSG(sqrt(se / sr) < 4e-3 && worst < 1.5e-2,
                  "hot spot, roughness %.1f: relative RMSE %.2e, worst texel %.2e vs the texel sum", rough[l],
                  sqrt(se / sr), worst);
    }
    bn_cube_chain_free(&out);
    bn_cube_chain_free(&env);
}

static void check_bake_probes(void)
{
    bake_ctx c;
    memset(&c, 0, sizeof c);
    bn_bake_desc desc;
    memset(&desc, 0, sizeof desc);
    desc.probe_spp = 2;
    desc.seed = 1;
    bn_bake_stats stats;
    memset(&stats, 0, sizeof stats);
    c.desc = &desc;
    c.stats = &stats;
    c.threads = 2;
    CHECK(room(&c.level.scene, 4.0, 0, 0));
    bake_dynamic dyn[3];
    memset(dyn, 0, sizeof dyn);
    dyn[0].need_probe = 1, dyn[0].probe_size = 16, dyn[0].need_specular = 1;
    dyn[0].probe_position[0] = 0.3, dyn[0].probe_position[1] = -0.2, dyn[0].probe_position[2] = 0.1;
    dyn[1].need_probe = 0;
    dyn[2].need_probe = 1, dyn[2].probe_size = 8, dyn[2].need_specular = 0;
    c.dynamic = dyn;
    c.dynamic_count = 3;
    bn_error err = {0};
    CHECK(bake_probes(&c, NULL, &err) == BN_OK);
    CHECK(c.probe_count == 2);
    if (c.probe_count == 2) {
        const bake_probe_result *p = &c.probes[0], *q = &c.probes[1];
        CHECK(p->dynamic == 0 && q->dynamic == 2);
        /* diagonal 6.93 -> 2 x 6.93 = 13.9 -> 16 */
        CHECK(p->far_distance == 16.0 && q->far_distance == 16.0);
        CHECK(p->radiance.levels == 5 && p->radiance.level[0].size == 16 && q->radiance.levels == 4);
        CHECK(p->specular.levels == 5 && q->specular.levels == 0 && q->specular_roughness == NULL);
        const double want[5] = {0.0, 1.0 - sqrt(0.75), 1.0 - sqrt(0.5), 0.5, 1.0};
        for (int i = 0; i < 5 && p->specular_roughness; i++) {
            CHECK_NEAR(p->specular_roughness[i], want[i], 1e-15);
            CHECK(p->specular.level[i].size == 16 >> i);
        }
        for (int a = 0; a < 3; a++)
            CHECK(p->influence_min[a] == -2.0 && p->influence_max[a] == 2.0);
        int below = 1;
        for (size_t k = 0; k < (size_t)6 * 16 * 16; k++)
            below &= p->radiance.level[0].distance[k] > 0 && p->radiance.level[0].distance[k] < 16.0f;
        CHECK(below);
        CHECK(stats.stage[BN_STAGE_PROBE].rays == 6.0 * 16 * 16 * 3 + 6.0 * 8 * 8 * 3);
    }
    for (size_t i = 0; i < c.probe_count; i++) {
        bn_cube_chain_free(&c.probes[i].radiance);
        bn_cube_chain_free(&c.probes[i].specular);
        free(c.probes[i].specular_roughness);
    }
    free(c.probes);
    scn_scene_free(&c.level.scene);
}

int main(void)
{
    check_distance_and_constant();
    check_mips();
    check_orientation();
    check_determinism();
    check_prefilter();
    check_hot_spot();
    check_bake_probes();
    return bn_test_report("unit_bake_probe");
}
