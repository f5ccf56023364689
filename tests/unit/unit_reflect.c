/* unit_reflect.c: accuracy and guards of bn_reflect (Thesis II).
 *
 * A synthetic distance impostor is built analytically: the probe at o inside
 * the box room [-1, 1]^3, optionally with an inner axis-aligned block (and,
 * for the sky guard, a skylight: a hole in the ceiling). Each texel of a
 * 64 x 64 face level holds the exact distance from o along its centre
 * direction, and a radiance that encodes the point seen: (hit + 1) / 2; sky
 * texels hold `far` and a sky colour outside [0, 1].
 *
 * For shaded points x at o, near o (1e-3), at 10/25/50 % of the half size
 * from o, and 0.05 from a wall, and random directions R, the hit of each
 * method is compared with the exact ray-scene intersection of x + R d:
 *   - world: |hit - exact|, in scene units (the room is 2 wide);
 *   - texels: the distance between the two lookup directions (hit - o and
 *     exact - o) projected on the exact direction's face, in texels of the
 *     level: what decides which radiance is read;
 *   - radiance: the point the radiance read encodes, |2 rgb - 1 - exact|.
 * Baselines in the same table: classical (hit o + R D_R), box projection
 * (proxy = the room). The search runs per filter (nearest, bilinear
 * distances; radiance bilinear), option (2007, END_BRACKET), linear counts
 * and secant steps.
 *
 * Bounds (measured on this table, see the CHECKs in check_accuracy):
 *   - x = o: texel error 0 (the lookup direction is R exactly);
 *   - box projection exact for the empty room (float rounding), wrong with
 *     the block;
 *   - more secant steps never worse on average (empty room, where the
 *     single-layer map is exact up to texels);
 *   - per setting regressions bounds on the mean and max texel error.
 * Guards: x = o exactly, x within rounding of o, grazing rays heading away
 * from o (fewest steps), rays through o (most), sky, distance 0 texels, no
 * distance channel, an empty texel at a secant sample, non-finite and zero
 * inputs, box projection outside the box and on its planes.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_cubemap.h"
#include "bn/bn_exr.h"
#include "bn/bn_reflect.h"
#include "bn_test.h"

enum { FACE = 64, NCASE = 256, NCLASS = 6 };
#define FAR REFLECT_FAR

#include "reflect_scene.h"

/* ---- error metrics ---- */

/* (s, t) of direction v on face f (its plane), or 0 when v points away from it. */
static int st_on_face(int f, bn_vec3d v, double *s, double *t)
{
    double sc, tc, ma;
    switch (f) {
    case BN_CUBE_POS_X: ma = v.x, sc = -v.z, tc = -v.y; break;
    case BN_CUBE_NEG_X: ma = -v.x, sc = v.z, tc = -v.y; break;
    case BN_CUBE_POS_Y: ma = v.y, sc = v.x, tc = v.z; break;
    case BN_CUBE_NEG_Y: ma = -v.y, sc = v.x, tc = -v.z; break;
    case BN_CUBE_POS_Z: ma = v.z, sc = v.x, tc = -v.y; break;
    default: ma = -v.z, sc = -v.x, tc = -v.y; break;
    }
    if (!(ma > 0))
        return 0;
    *s = (sc / ma + 1) * 0.5;
    *t = (tc / ma + 1) * 0.5;
    return 1;
}

/* Texels between the lookup directions of est and exact (both world points):
 * on the exact direction's face plane; beyond 0.25 rad, the angle in texels
 * at a face centre (2 / n rad per texel), where the projection stretches. */
static double texel_err(bn_vec3d o, bn_vec3d est, bn_vec3d exact, int n)
{
    double s0, t0, s1, t1;
    bn_vec3d u = bn_sub3d(exact, o), v = bn_sub3d(est, o);
    double lu = bn_len3d(u), lv = bn_len3d(v);
    double c = lu > 0 && lv > 0 ? bn_dot3d(u, v) / (lu * lv) : -1.0;
    double ang = acos(fmax(-1.0, fmin(1.0, c)));
    int f = (int)bn_cube_face_st_from_dir(u, &s0, &t0);
    if (ang > 0.25 || !st_on_face(f, v, &s1, &t1))
        return ang * (double)n * 0.5;
    return (double)n * hypot(s1 - s0, t1 - t0);
}

static bn_vec3d v3f_d(bn_vec3f v) { return bn_v3f_to_d(v); }
static bn_vec3f v3d_f(bn_vec3d v) { return bn_v3d_to_f(v); }

/* ---- cases ---- */

typedef struct rcase {
    bn_vec3d x, R, exact; /* exact: the hit point of x + R d */
} rcase;

static const char *class_name[NCLASS] = {"at o", "1e-3", "10%", "25%", "50%", "wall"};
static const double class_r[NCLASS] = {0.0, 1e-3, 0.1, 0.25, 0.5, -1.0};

/* NCASE cases per class; x outside the block and in the room. The x, R are
 * rounded to float first, so that the float search and the exact reference
 * see the same ray. */
static void make_cases(const scene *sc, bn_vec3d o, rcase *cs, unsigned long long seed)
{
    bn_test_rng rng = {seed};
    for (int c = 0; c < NCLASS; c++)
        for (int k = 0; k < NCASE; k++) {
            rcase *rc = &cs[c * NCASE + k];
            for (;;) {
                bn_vec3d x;
                if (class_r[c] >= 0) {
                    x = bn_madd3d(o, rand_dir(&rng), class_r[c]);
                } else { /* 0.05 from a wall: a random face of the room */
                    int ax = (int)(bn_test_uniform(&rng) * 6.0);
                    double v[3];
                    for (int i = 0; i < 3; i++)
                        v[i] = 1.6 * bn_test_uniform(&rng) - 0.8;
                    v[ax % 3] = ax >= 3 ? -0.95 : 0.95;
                    x = bn_v3d(v[0], v[1], v[2]);
                }
                bn_vec3d R = rand_dir(&rng);
                x = v3f_d(v3d_f(x));
                R = v3f_d(v3d_f(R));
                R = bn_norm3d(R);
                if (sc->block && in_block(x))
                    continue;
                double t = exact_dist(sc, x, R);
                if (!isfinite(t))
                    continue;
                rc->x = x, rc->R = R, rc->exact = bn_madd3d(x, R, t);
                break;
            }
        }
}

/* ---- statistics ---- */

typedef struct stats {
    long n, fallback, gross, fetches;
    double tex_sum, tex_max, world_sum, world_max, rad_sum;
} stats;

static void add(stats *s, const rcase *rc, bn_vec3d o, bn_vec3d hit, bn_vec3f rad, int flags, int fetches, int n)
{
    double te = texel_err(o, hit, rc->exact, n), we = bn_len3d(bn_sub3d(hit, rc->exact));
    bn_vec3d rp = bn_v3d(2.0 * rad.x - 1.0, 2.0 * rad.y - 1.0, 2.0 * rad.z - 1.0);
    s->n++;
    s->fallback += (flags & BN_REFLECT_FALLBACK) != 0;
    s->gross += te > 2.0;
    s->fetches += fetches;
    s->tex_sum += te;
    s->tex_max = fmax(s->tex_max, te);
    s->world_sum += we;
    s->world_max = fmax(s->world_max, we);
    s->rad_sum += bn_len3d(bn_sub3d(rp, rc->exact));
}

static double mean_tex(const stats *s) { return s->n ? s->tex_sum / (double)s->n : 0.0; }
static double mean_world(const stats *s) { return s->n ? s->world_sum / (double)s->n : 0.0; }

/* ---- accuracy ---- */

typedef struct setting {
    int lin_min, lin_max, secant;
} setting;

static const setting settings[] = {
    {5, 15, 0},  {5, 15, 1},  {5, 15, 2},  {5, 15, 4},  {5, 15, 8},  {10, 30, 0}, {10, 30, 1},
    {10, 30, 2}, {10, 30, 4}, {10, 30, 8}, {20, 60, 0}, {20, 60, 1}, {20, 60, 2}, {20, 60, 4}, {20, 60, 8},
};
enum { NSET = sizeof settings / sizeof settings[0] };

/* stats of one run over all cases */
static void run_impostor(const bn_reflect_sampler *dist, const bn_reflect_sampler *rad, const rcase *cs, bn_vec3d o,
                         setting s, int opt, stats *st)
{
    memset(st, 0, sizeof(stats) * NCLASS);
    for (int c = 0; c < NCLASS; c++)
        for (int k = 0; k < NCASE; k++) {
            const rcase *rc = &cs[c * NCASE + k];
            bn_reflect_hitf h = bn_reflect_impostorf(dist, rad, v3d_f(rc->x), v3d_f(rc->R), v3d_f(o), (float)FAR,
                                                     s.lin_min, s.lin_max, s.secant, opt);
            add(&st[c], rc, o, v3f_d(h.hit), h.radiance, h.flags, h.fetches, dist->level->size);
            if (c == 0) /* x = o exactly */
                CHECK_MSG(h.flags == (BN_REFLECT_AT_ORIGIN | BN_REFLECT_FALLBACK), "x = o: flags %d", h.flags);
        }
}

/* Regression bounds per class (at o, 1e-3, 10 %, 25 %, 50 %, wall) of a
 * setting: 1.5x what this table measured, plus 0.005 texel and 0.001 scene
 * units (the room is 2 wide); a search that regresses exceeds them. Filters:
 * 0 nearest, 1 bilinear; opt: BN_REFLECT_OPT_*. */
typedef struct bound {
    int block, filter, opt, lin_min, lin_max, secant;
    double tex_mean[NCLASS], tex_max[NCLASS], world_mean[NCLASS], world_max[NCLASS];
} bound;

static const bound bounds[] = {
    /* the default: bilinear distances, end bracket, the 2007 counts 10-30, 1 secant step (and 2, 4) */
    {0, 1, 0, 10, 30, 1,
     {0.005, 0.005, 0.008, 0.011, 0.025, 0.124}, {0.005, 0.005, 0.23, 0.44, 1.57, 4.19},
     {0.0013, 0.0013, 0.0028, 0.0021, 0.0024, 0.0055}, {0.0136, 0.0079, 0.114, 0.074, 0.0955, 0.148}},
    {0, 1, 0, 10, 30, 2,
     {0.005, 0.005, 0.005, 0.007, 0.011, 0.04}, {0.005, 0.005, 0.035, 0.035, 0.575, 2.435},
     {0.0013, 0.0013, 0.0013, 0.0013, 0.0015, 0.0024}, {0.0136, 0.0079, 0.0142, 0.0072, 0.0366, 0.0898}},
    {0, 1, 0, 10, 30, 4,
     {0.005, 0.005, 0.005, 0.007, 0.01, 0.023}, {0.005, 0.005, 0.02, 0.035, 0.155, 1.76},
     {0.0013, 0.0013, 0.0013, 0.0013, 0.0013, 0.0016}, {0.0136, 0.0079, 0.0069, 0.0072, 0.0093, 0.0652}},
    /* the GPU Gems 3 search: nearest distances, no end bracket, 10-30, 1 secant step */
    {0, 0, BN_REFLECT_OPT_2007, 10, 30, 1,
     {0.005, 0.049, 1.714, 0.04, 0.082, 0.395}, {0.005, 0.08, 8.0, 0.455, 1.91, 4.25},
     {0.007, 0.0076, 0.057, 0.0069, 0.0073, 0.015}, {0.024, 0.0304, 0.224, 0.0756, 0.116, 0.169}},
    /* the room with a block, default counts and 2 secant steps: hidden geometry gives the large maxima */
    {1, 1, 0, 10, 30, 2,
     {0.005, 0.005, 0.007, 0.032, 0.04, 1.265}, {0.005, 0.02, 0.065, 5.84, 4.31, 137.0},
     {0.0015, 0.0019, 0.0016, 0.0042, 0.003, 0.0433}, {0.0145, 0.171, 0.0207, 0.662, 0.244, 3.42}},
};
enum { NBOUND = sizeof bounds / sizeof bounds[0] };

typedef struct row {
    char label[48];
    stats st[NCLASS];
} row;

static void print_table(const char *title, const row *rows, int nrows, int world)
{
    printf("%s\n  %-30s", title, "method");
    for (int c = 0; c < NCLASS; c++)
        printf(" | %-15s", class_name[c]);
    printf(world ? " | fetches | fallback\n" : "\n");
    for (int r = 0; r < nrows; r++) {
        const stats *st = rows[r].st;
        printf("  %-30s", rows[r].label);
        long fb = 0, fe = 0, n = 0;
        for (int c = 0; c < NCLASS; c++) {
            if (world)
                printf(" | %7.4f %7.4f", mean_world(&st[c]), st[c].world_max);
            else
                printf(" | %7.3f %7.2f", mean_tex(&st[c]), st[c].tex_max);
            if (c > 0)
                fb += st[c].fallback, fe += st[c].fetches, n += st[c].n;
        }
        if (world)
            printf(" | %7.1f | %5.1f%%", (double)fe / (double)n, 100.0 * (double)fb / (double)n);
        printf("\n");
    }
}

static void check_accuracy(void)
{
    scene scenes[2] = {{0, 0}, {1, 0}};
    const char *scene_name[2] = {"empty room", "room with a block"};
    bn_vec3d o = PROBE;
    rcase *cs = malloc(sizeof(rcase) * NCLASS * NCASE);
    enum { NROWS = 3 + 4 * NSET };
    row *rows = calloc(NROWS, sizeof(row));
    int nbound = 0;
    for (int si = 0; si < 2; si++) {
        const scene *sc = &scenes[si];
        bn_cube_chain chain = {0};
        build_level(&chain, sc, o, FACE);
        make_cases(sc, o, cs, 0x5eed0000ull + (unsigned long long)si);
        bn_reflect_sampler rad = {&chain.level[0], BN_REFLECT_BILINEAR};
        int nr = 0;
        memset(rows, 0, NROWS * sizeof(row));

        /* baselines: classical (hit o + R D_R) and box projection (proxy = the room) */
        for (int filt = 0; filt < 2; filt++) {
            bn_reflect_sampler dist = {&chain.level[0], (bn_reflect_filter)filt};
            row *rw = &rows[nr++];
            snprintf(rw->label, sizeof rw->label, "classical (D_R %s)", filt ? "bilinear" : "nearest");
            for (int c = 0; c < NCLASS; c++)
                for (int k = 0; k < NCASE; k++) {
                    const rcase *rc = &cs[c * NCASE + k];
                    bn_vec3f R = v3d_f(rc->R);
                    float D = bn_reflect_sample_distf(&dist, R);
                    add(&rw->st[c], rc, o, bn_madd3d(o, rc->R, D), bn_reflect_classicalf(&rad, R),
                        BN_REFLECT_FALLBACK, 2, FACE);
                }
        }
        row *box = &rows[nr++];
        snprintf(box->label, sizeof box->label, "box projection (room box)");
        double box_max = 0.0;
        for (int c = 0; c < NCLASS; c++)
            for (int k = 0; k < NCASE; k++) {
                const rcase *rc = &cs[c * NCASE + k];
                bn_reflect_hitf h = bn_reflect_boxf(&rad, v3d_f(rc->x), v3d_f(rc->R), v3d_f(o), bn_v3f(-1, -1, -1),
                                                    bn_v3f(1, 1, 1));
                add(&box->st[c], rc, o, v3f_d(h.hit), h.radiance, h.flags, h.fetches, FACE);
                int fl = 0;
                double d = -1;
                bn_vec3d dir = bn_reflect_box_dir(rc->x, rc->R, o, bn_v3d(-1, -1, -1), bn_v3d(1, 1, 1), &fl, &d);
                box_max = fmax(box_max, bn_len3d(bn_sub3d(bn_add3d(o, dir), rc->exact)));
                CHECK(fl == 0 && (h.flags & BN_REFLECT_FALLBACK) == 0);
            }
        double box_world = 0;
        for (int c = 0; c < NCLASS; c++)
            box_world = fmax(box_world, box->st[c].world_max);

        for (int filt = 0; filt < 2; filt++)
            for (int opt = 0; opt < 2; opt++) {
                bn_reflect_sampler dist = {&chain.level[0], (bn_reflect_filter)filt};
                int o_flag = opt ? BN_REFLECT_OPT_2007 : 0;
                double prev_mean = -1.0;
                for (int s = 0; s < NSET; s++) {
                    row *rw = &rows[nr++];
                    run_impostor(&dist, &rad, cs, o, settings[s], o_flag, rw->st);
                    snprintf(rw->label, sizeof rw->label, "%s %s lin %d-%d sec %d", filt ? "bilin" : "near ",
                             opt ? "2007" : "end ", settings[s].lin_min, settings[s].lin_max, settings[s].secant);
                    CHECK_MSG(rw->st[0].tex_max < 1e-3, "%s: x = o must read direction R: %.3g texels", rw->label,
                              rw->st[0].tex_max);
                    /* more secant steps never worse on average (same linear counts; the empty room, where the
                     * map is exact but for its texels). Nearest distances are a staircase: once the bracket is
                     * within a texel the secant only moves within it, so 5 % of noise is allowed there. */
                    double m = 0;
                    for (int c = 1; c < NCLASS; c++)
                        m += mean_world(&rw->st[c]);
                    double slack = filt ? 1.02 : 1.05;
                    if (!sc->block && settings[s].secant > 0 && prev_mean >= 0)
                        CHECK_MSG(m <= prev_mean * slack + 1e-6,
                                  "%s: mean world error %.4g > %.4g with fewer secant steps", rw->label, m, prev_mean);
                    prev_mean = m;
                    for (int b = 0; b < NBOUND; b++) {
                        const bound *bd = &bounds[b];
                        if (bd->block != sc->block || bd->filter != filt || bd->opt != o_flag ||
                            bd->lin_min != settings[s].lin_min || bd->lin_max != settings[s].lin_max ||
                            bd->secant != settings[s].secant)
                            continue;
                        for (int c = 0; c < NCLASS; c++) {
                            const stats *q = &rw->st[c];
                            CHECK_MSG(mean_tex(q) <= bd->tex_mean[c], "%s, %s, %s: mean %.4g texels > %.4g",
                                      scene_name[si], rw->label, class_name[c], mean_tex(q), bd->tex_mean[c]);
                            CHECK_MSG(q->tex_max <= bd->tex_max[c], "%s, %s, %s: max %.4g texels > %.4g",
                                      scene_name[si], rw->label, class_name[c], q->tex_max, bd->tex_max[c]);
                            CHECK_MSG(mean_world(q) <= bd->world_mean[c], "%s, %s, %s: mean world error %.4g > %.4g",
                                      scene_name[si], rw->label, class_name[c], mean_world(q), bd->world_mean[c]);
                            CHECK_MSG(q->world_max <= bd->world_max[c], "%s, %s, %s: max world error %.4g > %.4g",
                                      scene_name[si], rw->label, class_name[c], q->world_max, bd->world_max[c]);
                            nbound++;
                        }
                    }
                }
            }
        char title[160];
        snprintf(title, sizeof title, "%s, %d x %d faces, %d cases per class; texel error mean max:", scene_name[si],
                 FACE, FACE, NCASE);
        print_table(title, rows, nr, 0);
        snprintf(title, sizeof title, "%s; world error (room half size 1) mean max, fetches per lookup (x displaced):",
                 scene_name[si]);
        print_table(title, rows, nr, 1);
        printf("box projection: max world error %.3g (float), %.3g (double)\n", box_world, box_max);
        if (!sc->block) {
            CHECK_MSG(box_world < 2e-6, "box projection must be exact in the empty room: %.3g", box_world);
            CHECK_MSG(box_max < 1e-12, "box projection (double) must be exact in the empty room: %.3g", box_max);
        } else {
            CHECK_MSG(box_world > 0.1, "box projection cannot see the block: max error %.3g", box_world);
        }
        /* the end bracket against the 2007 search: never worse on average, in every setting (nearest: within
         * the 5 % staircase noise, as above) */
        for (int filt = 0; filt < 2; filt++)
            for (int s = 0; s < NSET; s++) {
                const row *e = &rows[3 + (filt * 2 + 0) * NSET + s], *g = &rows[3 + (filt * 2 + 1) * NSET + s];
                for (int c = 0; c < NCLASS; c++)
                    CHECK_MSG(mean_world(&e->st[c]) <= mean_world(&g->st[c]) * (filt ? 1.001 : 1.05) + 1e-6,
                              "%s, %s: end bracket worse than 2007 (%.4g > %.4g)", scene_name[si], e->label,
                              mean_world(&e->st[c]), mean_world(&g->st[c]));
            }
        bn_cube_chain_free(&chain);
    }
    CHECK_MSG(nbound == NBOUND * NCLASS, "%d of %d bounds applied", nbound, NBOUND * NCLASS);
    free(rows);
    free(cs);
}

/* ---- the sampler ---- */

static int hit_finite(const bn_reflect_hitf *h)
{
    return bn_finite3f(h->hit) && bn_finite3f(h->dir) && bn_finite3f(h->radiance) && isfinite(h->d);
}

/* The distance 2 + dir . (1, 0.5, -0.25) at texel centres: smooth across every
 * seam, so bilinear filtering must be continuous across edges and corners. */
static void check_sampler(void)
{
    for (int ni = 0; ni < 3; ni++) {
        int n = ni == 0 ? 1 : (ni == 1 ? 8 : FACE);
        bn_cube_chain c = {0};
        bn_error e = {0};
        CHECK(bn_cube_chain_alloc(&c, n, 1, 1, &e) == BN_OK);
        bn_cube_level *L = &c.level[0];
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    size_t k = ((size_t)f * n + j) * n + i;
                    bn_vec3d u = bn_cube_dir_from_texel((bn_cube_face)f, i, j, n);
                    L->distance[k] = (float)(2.0 + u.x + 0.5 * u.y - 0.25 * u.z);
                    L->rgb[3 * k] = (float)f, L->rgb[3 * k + 1] = (float)j, L->rgb[3 * k + 2] = (float)i;
                }
        bn_reflect_sampler nea = {L, BN_REFLECT_NEAREST}, bil = {L, BN_REFLECT_BILINEAR};
        /* texel centres: both filters read the texel */
        int bad_near = 0, bad_bil = 0, bad_margin = 0;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < n; j++)
                for (int i = 0; i < n; i++) {
                    size_t k = ((size_t)f * n + j) * n + i;
                    bn_vec3f u = v3d_f(bn_cube_dir_from_texel((bn_cube_face)f, i, j, n));
                    bn_vec3f r = bn_reflect_sample_rgbf(&nea, u);
                    bad_near += !(r.x == (float)f && r.y == (float)j && r.z == (float)i);
                    bad_bil += !(fabsf(bn_reflect_sample_distf(&bil, u) - L->distance[k]) <= 1e-5f);
                    /* the virtual centres beyond this texel's edges land well inside a neighbour's texel */
                    for (int q = 0; q < 4; q++) {
                        int vi = i + (q == 0) - (q == 1), vj = j + (q == 2) - (q == 3);
                        if (vi >= 0 && vi < n && vj >= 0 && vj < n)
                            continue;
                        double ss, tt;
                        bn_vec3d vd = bn_cube_dir_from_face_st((bn_cube_face)f, (vi + 0.5) / n, (vj + 0.5) / n);
                        int nf = (int)bn_cube_face_st_from_dir(vd, &ss, &tt);
                        double fs = ss * n - floor(ss * n), ft = tt * n - floor(tt * n);
                        double m = fmin(fmin(fs, 1 - fs), fmin(ft, 1 - ft));
                        bad_margin += nf == f || !(m > 1.0 / (2.0 * (n + 1)) - 1e-9);
                    }
                }
        CHECK_MSG(bad_near == 0 && bad_bil == 0, "n %d: texel centres: nearest off %d, bilinear off %d", n, bad_near,
                  bad_bil);
        CHECK_MSG(bad_margin == 0, "n %d: %d virtual texel centres land within 1/(2(n+1)) of a texel edge", n,
                  bad_margin);
        /* seams: a point on an edge read from either face gives the same value */
        bn_test_rng rng = {0xedeull + (unsigned long long)n};
        double worst = 0.0, worst_corner = 0.0;
        for (int k = 0; k < 2000; k++) {
            double v[3];
            int a0 = (int)(bn_test_uniform(&rng) * 3.0), a1 = (a0 + 1) % 3;
            for (int i = 0; i < 3; i++)
                v[i] = 2.0 * bn_test_uniform(&rng) - 1.0;
            v[a0] = bn_test_uniform(&rng) < 0.5 ? -1.0 : 1.0;
            v[a1] = bn_test_uniform(&rng) < 0.5 ? -1.0 : 1.0;
            if (k % 10 == 0) /* a cube corner */
                v[(a0 + 2) % 3] = bn_test_uniform(&rng) < 0.5 ? -1.0 : 1.0;
            double va = 0, vb = 0;
            for (int side = 0; side < 2; side++) {
                double w[3] = {v[0], v[1], v[2]};
                w[side ? a1 : a0] *= 1.0 + 1e-6; /* nudge onto one face */
                float d = bn_reflect_sample_distf(&bil, bn_v3f((float)w[0], (float)w[1], (float)w[2]));
                if (side)
                    vb = d;
                else
                    va = d;
            }
            if (k % 10 == 0)
                worst_corner = fmax(worst_corner, fabs(va - vb));
            else
                worst = fmax(worst, fabs(va - vb));
        }
        printf("sampler %dx%d: seams read from both faces differ by %.3g (edges), %.3g (corners)\n", n, n, worst,
               worst_corner);
        CHECK_MSG(worst < 1e-4 && worst_corner < 1e-4, "n %d: bilinear is not seamless: %.3g, %.3g", n, worst,
                  worst_corner);
        /* NULL and empty samplers read zeros */
        bn_reflect_sampler none = {NULL, BN_REFLECT_BILINEAR};
        CHECK(bn_reflect_sample_distf(&none, bn_v3f(1, 0, 0)) == 0.0f);
        CHECK(bn_reflect_sample_distf(NULL, bn_v3f(1, 0, 0)) == 0.0f);
        bn_vec3f z = bn_reflect_sample_rgbf(NULL, bn_v3f(1, 0, 0));
        CHECK(z.x == 0 && z.y == 0 && z.z == 0);
        bn_vec3f nn = bn_reflect_sample_rgbf(&bil, bn_v3f(NAN, 0, 0));
        CHECK(bn_finite3f(nn));
        bn_cube_chain_free(&c);
    }
}

/* ---- the guards ---- */

static void check_guards(void)
{
    bn_vec3d o = PROBE;
    bn_vec3f of = v3d_f(o);
    scene room = {0, 0}, sky = {0, 1};
    bn_cube_chain rc = {0}, sc = {0};
    build_level(&rc, &room, o, FACE);
    build_level(&sc, &sky, o, FACE);
    bn_reflect_sampler dist = {&rc.level[0], BN_REFLECT_BILINEAR}, rad = {&rc.level[0], BN_REFLECT_BILINEAR};
    const float far = (float)FAR;
    bn_test_rng rng = {0x9a4dull};

    /* x = o exactly, and within rounding of o: direction R, exact there */
    for (int k = 0; k < 64; k++) {
        bn_vec3f R = v3d_f(rand_dir(&rng));
        bn_vec3f R3 = bn_scale3f(R, 3.0f); /* R need not be unit */
        for (int q = 0; q < 2; q++) {
            bn_vec3f x = q ? bn_add3f(of, bn_v3f(1e-8f, -1e-8f, 0)) : of;
            bn_reflect_hitf h = bn_reflect_impostorf(&dist, &rad, x, R3, of, far, 10, 30, 1, 0);
            bn_vec3f e = bn_scale3f(R3, 1.0f / bn_len3f(R3));
            float D = bn_reflect_sample_distf(&dist, e);
            bn_vec3f c = bn_reflect_classicalf(&rad, e);
            CHECK_MSG(h.flags == (BN_REFLECT_AT_ORIGIN | BN_REFLECT_FALLBACK), "x at o (%d): flags %d", q, h.flags);
            CHECK(h.dir.x == e.x && h.dir.y == e.y && h.dir.z == e.z);
            CHECK(h.radiance.x == c.x && h.radiance.y == c.y && h.radiance.z == c.z);
            bn_vec3f want = bn_madd3f(of, e, D);
            CHECK(h.hit.x == want.x && h.hit.y == want.y && h.hit.z == want.z);
            CHECK(h.fetches == 2 && h.steps == 0 && h.d == -1.0f);
        }
    }
    /* just above the threshold the search runs */
    {
        bn_reflect_hitf h = bn_reflect_impostorf(&dist, &rad, bn_add3f(of, bn_v3f(1e-4f, 0, 0)), bn_v3f(0, 0, 1), of,
                                                 far, 10, 30, 1, 0);
        CHECK_MSG(h.flags == (BN_REFLECT_FOUND | BN_REFLECT_END), "x 1e-4 from o: flags %d", h.flags);
    }

    /* grazing from o: R along x - o gets lin_min steps; through o gets lin_max */
    int graze_bad = 0, through_bad = 0;
    double graze_err = 0.0;
    for (int k = 0; k < 64; k++) {
        bn_vec3d u = rand_dir(&rng);
        for (int q = 0; q < 2; q++) { /* a = 0.3 (the search reaches the wall), 0.05 (2007 falls back) */
            double r = q ? 0.05 : 0.3;
            bn_vec3f x = v3d_f(bn_madd3d(o, u, r)), uf = bn_norm3f(bn_sub3f(x, of));
            for (int opt = 0; opt < 2; opt++) {
                bn_reflect_hitf h = bn_reflect_impostorf(&dist, &rad, x, uf, of, far, 10, 30, 2,
                                                         opt ? BN_REFLECT_OPT_2007 : 0);
                graze_bad += h.steps > 10;
                double t = exact_dist(&room, v3f_d(x), v3f_d(uf));
                bn_vec3d ex = bn_madd3d(v3f_d(x), v3f_d(uf), t);
                graze_err = fmax(graze_err, texel_err(o, v3f_d(h.hit), ex, FACE));
                if (q == 1 && opt)
                    graze_bad += h.flags != (BN_REFLECT_NO_BRACKET | BN_REFLECT_FALLBACK);
                else
                    graze_bad += !(h.flags & BN_REFLECT_FOUND);
            }
            bn_reflect_hitf h = bn_reflect_impostorf(&dist, &rad, x, bn_neg3f(uf), of, far, 10, 30, 2, 0);
            through_bad += !(h.flags & BN_REFLECT_FOUND);
        }
    }
    printf("guards: grazing (R along x - o): worst texel error %.3g, %d off; through o: %d off\n", graze_err,
           graze_bad, through_bad);
    CHECK(graze_bad == 0 && through_bad == 0);
    CHECK_MSG(graze_err < 0.01, "a ray along x - o stays on one lookup direction: %.3g texels", graze_err);

    /* sky: rays out of the skylight read the sky in direction R */
    {
        bn_reflect_sampler sd = {&sc.level[0], BN_REFLECT_BILINEAR}, sr = {&sc.level[0], BN_REFLECT_BILINEAR};
        int bad = 0, n = 0;
        for (int k = 0; k < 256; k++) {
            bn_vec3d x = bn_madd3d(o, rand_dir(&rng), 0.25 * bn_test_uniform(&rng));
            bn_vec3d target = bn_v3d(HOLE[0][0] + (HOLE[0][1] - HOLE[0][0]) * (0.3 + 0.4 * bn_test_uniform(&rng)), 1.0,
                                     HOLE[1][0] + (HOLE[1][1] - HOLE[1][0]) * (0.3 + 0.4 * bn_test_uniform(&rng)));
            bn_vec3d R = bn_norm3d(bn_sub3d(target, x));
            if (isfinite(exact_dist(&sky, x, R)))
                continue;
            n++;
            for (int opt = 0; opt < 2; opt++) {
                bn_reflect_hitf h = bn_reflect_impostorf(&sd, &sr, v3d_f(x), v3d_f(R), of, far, 10, 30, 2,
                                                         opt ? BN_REFLECT_OPT_2007 : 0);
                int want = opt ? (BN_REFLECT_NO_BRACKET | BN_REFLECT_FALLBACK)
                               : (BN_REFLECT_NO_BRACKET | BN_REFLECT_SKY | BN_REFLECT_FALLBACK);
                int sky_rgb = fabsf(h.radiance.x - SKY[0]) < 1e-5f && fabsf(h.radiance.y - SKY[1]) < 1e-5f &&
                              fabsf(h.radiance.z - SKY[2]) < 1e-5f;
                if ((h.flags != want || !sky_rgb || !hit_finite(&h)) && bad++ < 5)
                    fprintf(stderr, "  sky (opt %d): flags %d, radiance %g %g %g\n", opt, h.flags, h.radiance.x,
                            h.radiance.y, h.radiance.z);
            }
            /* far = 5 (the sky texels hold 100 >= far): samples beyond 5 behind a sky texel have escaped */
            bn_vec3d xf = bn_madd3d(o, R, -0.4);
            bn_reflect_hitf h = bn_reflect_impostorf(&sd, &sr, v3d_f(xf), v3d_f(R), of, 5.0f, 10, 60, 2,
                                                     BN_REFLECT_OPT_2007);
            if (!(h.flags & BN_REFLECT_SKY) && isinf(exact_dist(&sky, xf, R)) && bad++ < 5)
                fprintf(stderr, "  sky (far 5): flags %d\n", h.flags);
        }
        printf("guards: %d rays through the skylight\n", n);
        CHECK(n > 100);
        CHECK(bad == 0);
    }

    /* distance 0 everywhere, no distance channel: nothing is visible; a zero face: finite, consistent */
    {
        bn_cube_chain zc = {0};
        build_level(&zc, &room, o, FACE);
        size_t nt = (size_t)6 * FACE * FACE;
        memset(zc.level[0].distance, 0, nt * sizeof(float));
        bn_cube_level nodist = rc.level[0];
        nodist.distance = NULL;
        int bad = 0;
        for (int k = 0; k < 256; k++) {
            bn_vec3f x = v3d_f(bn_madd3d(o, rand_dir(&rng), 0.25)), R = v3d_f(rand_dir(&rng));
            for (int q = 0; q < 2; q++) {
                bn_reflect_sampler zd = {q ? &nodist : &zc.level[0], BN_REFLECT_NEAREST};
                bn_reflect_hitf h = bn_reflect_impostorf(&zd, &rad, x, R, of, far, 10, 30, 2, 0);
                bad += h.flags != (BN_REFLECT_NO_BRACKET | BN_REFLECT_FALLBACK) || !hit_finite(&h) ||
                       h.fetches != h.steps + 2 || !(h.hit.x == of.x && h.hit.y == of.y && h.hit.z == of.z);
            }
        }
        CHECK_MSG(bad == 0, "all-empty maps: %d off", bad);
        /* with nothing visible every sample is read: the step count n = max(int((1 - s.R)/2 lin_max), lin_min):
         * heading away from o 10 (lin_min), across 15, through o 30 (lin_max) */
        {
            bn_reflect_sampler zd = {&zc.level[0], BN_REFLECT_NEAREST};
            bn_vec3f x = bn_add3f(of, bn_v3f(0.25f, 0, 0));
            int away = bn_reflect_impostorf(&zd, &rad, x, bn_v3f(1, 0, 0), of, far, 10, 30, 1, 0).steps;
            int across = bn_reflect_impostorf(&zd, &rad, x, bn_v3f(0, 1, 0), of, far, 10, 30, 1, 0).steps;
            int through = bn_reflect_impostorf(&zd, &rad, x, bn_v3f(-1, 0, 0), of, far, 10, 30, 1, 0).steps;
            printf("guards: linear steps of 10-30: heading away from o %d, across %d, through o %d\n", away, across,
                   through);
            CHECK(away == 10 && across == 15 && through == 30);
        }
        /* +Z and -Y empty, the rest exact */
        memcpy(zc.level[0].distance, rc.level[0].distance, nt * sizeof(float));
        memset(zc.level[0].distance + (size_t)BN_CUBE_POS_Z * FACE * FACE, 0, (size_t)FACE * FACE * sizeof(float));
        memset(zc.level[0].distance + (size_t)BN_CUBE_NEG_Y * FACE * FACE, 0, (size_t)FACE * FACE * sizeof(float));
        int found = 0, fb = 0;
        for (int k = 0; k < 1024; k++) {
            bn_vec3f x = v3d_f(bn_madd3d(o, rand_dir(&rng), 0.5 * bn_test_uniform(&rng))), R = v3d_f(rand_dir(&rng));
            for (int filt = 0; filt < 2; filt++) {
                bn_reflect_sampler zd = {&zc.level[0], (bn_reflect_filter)filt};
                bn_reflect_hitf h = bn_reflect_impostorf(&zd, &rad, x, R, of, far, 10, 30, 4, 0);
                int one = ((h.flags & BN_REFLECT_FOUND) != 0) + ((h.flags & BN_REFLECT_FALLBACK) != 0);
                bad += one != 1 || !hit_finite(&h);
                found += (h.flags & BN_REFLECT_FOUND) != 0;
                fb += (h.flags & BN_REFLECT_FALLBACK) != 0;
            }
        }
        printf("guards: two empty faces: %d found, %d fallback\n", found, fb);
        CHECK_MSG(bad == 0, "empty faces: %d results not finite or with inconsistent flags", bad);

        /* an empty texel at a secant sample stops the refinement there (GUARDED) */
        int guarded = 0;
        for (int k = 0; k < 256 && !guarded; k++) {
            bn_vec3f x = v3d_f(bn_madd3d(o, rand_dir(&rng), 0.4)), R = v3d_f(rand_dir(&rng));
            bn_reflect_sampler rd = {&rc.level[0], BN_REFLECT_NEAREST};
            bn_reflect_hitf h1 = bn_reflect_impostorf(&rd, &rad, x, R, of, far, 10, 30, 1, BN_REFLECT_OPT_2007);
            if (!(h1.flags & BN_REFLECT_FOUND))
                continue;
            memcpy(zc.level[0].distance, rc.level[0].distance, nt * sizeof(float));
            int ti, tj;
            int tf = (int)bn_cube_texel_from_dir(v3f_d(h1.dir), FACE, &ti, &tj);
            zc.level[0].distance[((size_t)tf * FACE + tj) * FACE + ti] = 0.0f;
            bn_reflect_sampler zd = {&zc.level[0], BN_REFLECT_NEAREST};
            bn_reflect_hitf h0 = bn_reflect_impostorf(&zd, &rad, x, R, of, far, 10, 30, 1, BN_REFLECT_OPT_2007);
            bn_reflect_hitf h2 = bn_reflect_impostorf(&zd, &rad, x, R, of, far, 10, 30, 2, BN_REFLECT_OPT_2007);
            if (h0.steps != h1.steps || !(h0.flags & BN_REFLECT_FOUND) || h0.d != h1.d)
                continue; /* the linear search read that texel too */
            CHECK_MSG(h2.flags == (BN_REFLECT_FOUND | BN_REFLECT_GUARDED), "empty secant texel: flags %d", h2.flags);
            CHECK(h2.d == h1.d && hit_finite(&h2));
            guarded = 1;
        }
        CHECK_MSG(guarded, "no case for the empty secant texel");
        bn_cube_chain_free(&zc);
    }

    /* non-finite and zero inputs: zeros, flags BAD_INPUT | FALLBACK, no fetch */
    {
        const float nan = NAN, inf = INFINITY;
        struct { bn_vec3f x, R, o; float far; } bad_in[] = {
            {{nan, 0, 0}, {0, 0, 1}, {0, 0, 0}, 100},  {{0, 0, 0}, {0, nan, 1}, {0, 0, 0}, 100},
            {{0, 0, 0.5f}, {0, 0, 1}, {nan, 0, 0}, 100}, {{0, 0, 0.5f}, {0, 0, 1}, {0, 0, 0}, nan},
            {{inf, 0, 0}, {0, 0, 1}, {0, 0, 0}, 100},  {{0, 0, 0.5f}, {0, 0, -inf}, {0, 0, 0}, 100},
            {{0, 0, 0.5f}, {0, 0, 1}, {0, 0, 0}, inf},  {{0, 0, 0.5f}, {0, 0, 1}, {0, 0, 0}, 0},
            {{0, 0, 0.5f}, {0, 0, 1}, {0, 0, 0}, -1},   {{0, 0, 0.5f}, {0, 0, 0}, {0, 0, 0}, 100},
            {{0, 0, 0.5f}, {3e38f, 3e38f, 0}, {0, 0, 0}, 100}, {{3e38f, 0, 0}, {0, 0, 1}, {-3e38f, 0, 0}, 100},
        };
        for (size_t k = 0; k < sizeof bad_in / sizeof bad_in[0]; k++) {
            bn_reflect_hitf h = bn_reflect_impostorf(&dist, &rad, bad_in[k].x, bad_in[k].R, bad_in[k].o,
                                                     bad_in[k].far, 10, 30, 1, 0);
            CHECK_MSG(h.flags == (BN_REFLECT_BAD_INPUT | BN_REFLECT_FALLBACK) && h.fetches == 0 && hit_finite(&h) &&
                          h.hit.x == 0 && h.radiance.x == 0,
                      "bad input %zu: flags %d fetches %d", k, h.flags, h.fetches);
        }
        /* counts out of range are clamped */
        bn_vec3f x = bn_add3f(of, bn_v3f(0.2f, 0.1f, 0)), R = bn_norm3f(bn_v3f(-0.3f, 0.2f, 1));
        bn_reflect_hitf h = bn_reflect_impostorf(&dist, &rad, x, R, of, far, -5, -5, -1, 0);
        CHECK(h.steps == 1 && hit_finite(&h));
        h = bn_reflect_impostorf(&dist, &rad, x, bn_neg3f(bn_norm3f(bn_sub3f(x, of))), of, far, 1 << 30, 1 << 30,
                                 1 << 30, 0);
        CHECK_MSG(h.steps <= BN_REFLECT_MAX_LIN && h.fetches <= BN_REFLECT_MAX_LIN + BN_REFLECT_MAX_SECANT + 2 &&
                      hit_finite(&h),
                  "huge counts: %d steps %d fetches", h.steps, h.fetches);
        /* the sampler may be NULL: zeros, no hit */
        h = bn_reflect_impostorf(NULL, NULL, x, R, of, far, 10, 30, 1, 0);
        CHECK(h.flags == (BN_REFLECT_NO_BRACKET | BN_REFLECT_FALLBACK) && hit_finite(&h));
    }

    /* box projection: outside, on its planes with R_i = 0, zero R, degenerate and NaN */
    {
        bn_vec3f bmin = bn_v3f(-1, -1, -1), bmax = bn_v3f(1, 1, 1);
        int fl;
        float d;
        bn_vec3f dir = bn_reflect_box_dirf(bn_v3f(1.5f, 0, 0), bn_v3f(0, 0, 2), of, bmin, bmax, &fl, &d);
        CHECK(fl == (BN_REFLECT_OUTSIDE | BN_REFLECT_FALLBACK) && dir.z == 1.0f && d == -1.0f);
        /* x on the +X plane, R along +Y: the 0/0 of that axis is skipped */
        dir = bn_reflect_box_dirf(bn_v3f(1, 0.2f, 0.3f), bn_v3f(0, 1, 0), of, bmin, bmax, &fl, &d);
        CHECK(fl == 0 && bn_finite3f(dir) && fabsf(d - 0.8f) < 1e-6f);
        CHECK(fabsf(dir.x - (1 - of.x)) < 1e-6f && fabsf(dir.y - (1 - of.y)) < 1e-6f);
        /* x on a corner heading out: H = x */
        dir = bn_reflect_box_dirf(bn_v3f(1, 1, 1), bn_v3f(1, 0, 0), of, bmin, bmax, &fl, &d);
        CHECK(fl == 0 && d == 0.0f && fabsf(dir.x - (1 - of.x)) < 1e-6f);
        /* degenerate box: x in the plane y = 0.25 */
        dir = bn_reflect_box_dirf(bn_v3f(0, 0.25f, 0), bn_v3f(0, 0, 1), of, bn_v3f(-1, 0.25f, -1),
                                  bn_v3f(1, 0.25f, 1), &fl, &d);
        CHECK(fl == 0 && d == 1.0f && bn_finite3f(dir));
        dir = bn_reflect_box_dirf(bn_v3f(0, 0, 0), bn_v3f(0, 0, 0), of, bmin, bmax, &fl, &d);
        CHECK(fl == (BN_REFLECT_BAD_INPUT | BN_REFLECT_FALLBACK) && bn_finite3f(dir));
        dir = bn_reflect_box_dirf(bn_v3f(NAN, 0, 0), bn_v3f(0, 0, 1), of, bmin, bmax, &fl, &d);
        CHECK(fl == (BN_REFLECT_OUTSIDE | BN_REFLECT_FALLBACK) && bn_finite3f(dir));
        /* H at o: o on the box's surface */
        dir = bn_reflect_box_dirf(bn_v3f(0, 0, 0.5f), bn_v3f(0, 0, 1), bn_v3f(0, 0, 1), bmin, bmax, &fl, &d);
        CHECK(fl == BN_REFLECT_FALLBACK && dir.z == 1.0f);
        bn_reflect_hitf h = bn_reflect_boxf(&rad, bn_v3f(NAN, 0, 0), bn_v3f(0, 0, 1), of, bmin, bmax);
        CHECK(hit_finite(&h) && (h.flags & BN_REFLECT_FALLBACK) && h.fetches == 1);
        int fd;
        double dd;
        bn_vec3d dv = bn_reflect_box_dir(bn_v3d(1, 0.2, 0.3), bn_v3d(0, 1, 0), o, bn_v3d(-1, -1, -1),
                                         bn_v3d(1, 1, 1), &fd, &dd);
        CHECK(fd == 0 && fabs(dd - 0.8) < 1e-15 && fabs(dv.y - (1 - o.y)) < 1e-15);
    }
    bn_cube_chain_free(&rc);
    bn_cube_chain_free(&sc);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    check_sampler();
    check_guards();
    check_accuracy();
    return bn_test_report("unit_reflect");
}
