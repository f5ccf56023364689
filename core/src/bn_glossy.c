/* bn_glossy.c: Thesis III, clusters and the prefiltered split sum with the
 * project's own DFG. The method, its formulas and every guard are documented
 * in bn_glossy.h; shaders/common_glossy.glsl follows this file expression by
 * expression (same order of operations and of the sums, so that the two
 * agree to rounding).
 */
#include "bn/bn_glossy.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

#include "bn/bn_brdf.h"
#include "bn/bn_cubemap.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_reflect.h"
#include "bn/bn_shading.h"

#define TWO_PIf (2.0f * BN_PIf)

/* >>helpers */

static float area_elementf(float u, float v) { return atan2f(u * v, sqrtf(u * u + v * v + 1.0f)); }

float bn_glossy_texel_solid_anglef(int i, int j, int n)
{
    float inv = 2.0f / (float)n;
    float u0 = -1.0f + inv * (float)i, u1 = u0 + inv;
    float v0 = -1.0f + inv * (float)j, v1 = v0 + inv;
    return area_elementf(u1, v1) - area_elementf(u0, v1) - area_elementf(u1, v0) + area_elementf(u0, v0);
}

bn_vec3f bn_glossy_texel_dirf(int face, int i, int j, int n)
{
    float s = ((float)i + 0.5f) / (float)n, t = ((float)j + 0.5f) / (float)n;
    return bn_norm3f(bn_cube_dir_from_face_stf((bn_cube_face)face, s, t));
}

float bn_glossy_solid_anglef(float dw, float d, float rs, float cos_o, int mode, int *disc)
{
    if (disc)
        *disc = 0;
    if (mode == BN_GLOSSY_UNLOCALIZED)
        return dw;
    float q = d / rs, q2 = q * q;
    /* r* -> 0 (x at the texel's point; the cluster sum skips that texel, but
     * this function takes any r* > 0): q^2 overflows, and inf * 0 or
     * inf / inf would be NaN; FLT_MAX keeps every form at its limit */
    q2 = q2 < FLT_MAX ? q2 : FLT_MAX;
    if (mode == BN_GLOSSY_FAR_FIELD) {
        float w = dw * q2;
        return w < TWO_PIf ? w : TWO_PIf;
    }
    float c = cos_o > 0.0f ? cos_o : 0.0f;
    c = c < 1.0f ? c : 1.0f;
    /* T = tan^2(phi), 2 pi (1 - cos phi) = dw: (2 pi / (2 pi - dw))^2 - 1 without cancellation */
    float e = TWO_PIf - dw;
    float T = dw * (2.0f * TWO_PIf - dw) / (e * e);
    float y = T * q2 * c;
    y = y < 1e30f ? y : 1e30f; /* beyond, the disc's 2 pi y / (s (s + 1)) is 2 pi in float */
    const float k2 = (float)(BN_GLOSSY_DISC_K * BN_GLOSSY_DISC_K);
    if (mode == BN_GLOSSY_DISC || y * k2 > 1.0f) {
        if (disc)
            *disc = 1;
        float s = sqrtf(1.0f + y);
        return TWO_PIf * (y / (s * (s + 1.0f)));
    }
    return dw * q2 * c;
}

bn_vec3f bn_glossy_fresnelf(const bn_fresnel_model *m, float mu)
{
    return bn_v3f(bn_fresnel_model_eval_f(m, 0, mu), bn_fresnel_model_eval_f(m, 1, mu),
                  bn_fresnel_model_eval_f(m, 2, mu));
}

/* >>clusters */

/* The level from the roughness: the coarsest face size M (2 ... 16) whose
 * texel angle at a face centre, pi / (2 M), is at most half the half-width at
 * half maximum of the GGX lobe in the reflected direction (about 1.29 alpha:
 * D = D(0) / 2 at tan^2 theta_h = alpha^2 (sqrt 2 - 1), theta_l = 2 theta_h):
 *     M >= pi / (1.29 alpha) = BN_GLOSSY_LEVEL_C / alpha.
 * So 16^2 for roughness < 0.55, 8^2 up to 0.78, 4^2 above; 2^2 is never
 * chosen. Measured (tests/unit/unit_glossy.c, per-level table, x at 0 to 50 % of
 * the half size from o, gold): the chosen level's mean error is within 1.3x
 * of the best level's or below 1.5 % (roughness 0.7 on 8^2: 0.2 % at o, 3.5 %
 * at 50 %; roughness 1 on 4^2: 0.9 %, 2.9 %; 16^2 gives 0.05 %, 3.6 % and
 * 0.04 %, 2.9 % for 4x and 16x the texels), where the localization's own
 * error takes over. At roughness 0.2 every level is poor (16^2, 22-27 %, is
 * the least bad): point-sampled texels cannot carry a lobe that narrow
 * (docs/methods.md §3.3: only "moderately glossy" lobes); use the prefiltered path. */
int bn_glossy_cluster_facef(float roughness)
{
    float x = (float)BN_GLOSSY_LEVEL_C / bn_ggx_alphaf(roughness);
    int M = BN_GLOSSY_MIN_FACE;
    while ((float)M < x && M < BN_GLOSSY_MAX_FACE)
        M *= 2;
    return M;
}

bn_glossy_path bn_glossy_choose_path(float roughness, int has_chain)
{
    float r = roughness > 0.0f ? roughness : 0.0f;
    r = r < 1.0f ? r : 1.0f;
    if ((float)BN_GLOSSY_LEVEL_C / bn_ggx_alphaf(r) <= (float)BN_GLOSSY_MAX_FACE)
        return BN_GLOSSY_PATH_CLUSTERS;
    if (has_chain && r >= (float)BN_GLOSSY_PREFILTERED_MIN_ROUGHNESS)
        return BN_GLOSSY_PATH_PREFILTERED;
    return BN_GLOSSY_PATH_MIRROR;
}

int bn_glossy_cluster_lod(int size, int levels, int face)
{
    int lod = 0;
    while ((size >> (lod + 1)) >= face && face > 0)
        lod++;
    int hi = levels - 1;
    lod = lod < hi ? lod : hi;
    return lod > 0 ? lod : 0;
}

static int finite3f(bn_vec3f a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }

bn_glossy_resultf bn_glossy_clustersf(const bn_cube_level *level, float far, bn_vec3f o, bn_vec3f x, bn_vec3f n,
                                      bn_vec3f v, float roughness, const bn_fresnel_model *fresnel, int mode)
{
    bn_glossy_resultf r = {{0.0f, 0.0f, 0.0f}, 0, 0, 0, 0, 0};
    float ln = bn_len3f(n), lv = bn_len3f(v);
    if (!level || level->size < 1 || !level->rgb || !fresnel || !finite3f(o) || !finite3f(x) ||
        !(ln > 0.0f && ln <= FLT_MAX) || !(lv > 0.0f && lv <= FLT_MAX) || !(far > 0.0f && far <= FLT_MAX) ||
        !(roughness == roughness)) {
        r.flags = BN_GLOSSY_BAD_INPUT;
        return r;
    }
    n = bn_scale3f(n, 1.0f / ln);
    v = bn_scale3f(v, 1.0f / lv);
    float rough = bn_clampf(roughness, 0.0f, 1.0f);
    if (!(rough * rough > (float)BN_GGX_MIN_ALPHA)) {
        r.flags = BN_GLOSSY_MIRROR;
        return r;
    }
    float alpha = bn_ggx_alphaf(rough);
    float nov = bn_clampf(bn_dot3f(n, v), (float)BN_GLOSSY_MIN_NOV, 1.0f);
    int M = level->size;
    float ar = 0.0f, ag = 0.0f, ab = 0.0f;
    for (int j = 0; j < M; j++)
        for (int i = 0; i < M; i++) {
            float dw = bn_glossy_texel_solid_anglef(i, j, M);
            for (int f = 0; f < 6; f++) {
                size_t idx = ((size_t)f * (size_t)M + (size_t)j) * (size_t)M + (size_t)i;
                bn_vec3f L = bn_v3f(level->rgb[3 * idx], level->rgb[3 * idx + 1], level->rgb[3 * idx + 2]);
                float d = level->distance ? level->distance[idx] : 0.0f;
                if (!finite3f(L)) {
                    r.skipped++;
                    continue;
                }
                bn_vec3f u = bn_glossy_texel_dirf(f, i, j, M);
                int distant = mode == BN_GLOSSY_UNLOCALIZED || !(d > 0.0f && d < far);
                int disc = 0;
                bn_vec3f w = u;
                float dws = dw;
                if (!distant) {
                    bn_vec3f e = bn_sub3f(bn_madd3f(o, u, d), x);
                    float rs = bn_len3f(e);
                    if (!(rs > (float)BN_GLOSSY_SURFACE_EPS * d) || !(rs <= FLT_MAX)) {
                        r.skipped++;
                        continue;
                    }
                    w = bn_scale3f(e, 1.0f / rs);
                    dws = bn_glossy_solid_anglef(dw, d, rs, bn_dot3f(u, w), mode, &disc);
                }
                float nol = bn_dot3f(n, w);
                if (!(nol > 0.0f))
                    continue;
                bn_vec3f h = bn_norm3f(bn_add3f(v, w));
                float noh = bn_dot3f(n, h), voh = bn_dot3f(v, h);
                float k = bn_ggx_df(noh, alpha) * bn_ggx_vf(nov, nol, alpha) * nol * dws;
                bn_vec3f F = bn_glossy_fresnelf(fresnel, voh);
                ar += L.x * F.x * k;
                ag += L.y * F.y * k;
                ab += L.z * F.z * k;
                r.lit++;
                r.disc += disc;
                r.distant += distant;
            }
        }
    r.radiance = bn_v3f(ar, ag, ab);
    if (r.skipped > 0)
        r.flags |= BN_GLOSSY_GUARDED;
    return r;
}

/* >>prefiltered */

bn_vec3f bn_glossy_prefilteredf(const bn_cube_chain *specular, const float *roughness, int count, bn_vec3f dir,
                                float r, bn_vec3f dfg)
{
    bn_vec3f zero = {0.0f, 0.0f, 0.0f};
    float ld = bn_len3f(dir);
    if (!specular || specular->levels < 1 || !finite3f(dir) || !(ld > 0.0f && ld <= FLT_MAX))
        return zero;
    count = count < specular->levels ? count : specular->levels;
    float lod = bn_shading_specular_lodf(roughness, count, r);
    int i0 = (int)floorf(lod);
    int i1 = i0 + 1 < count ? i0 + 1 : (count > 0 ? count - 1 : 0);
    float w = lod - (float)i0;
    bn_reflect_sampler s0 = {&specular->level[i0], BN_REFLECT_BILINEAR};
    bn_reflect_sampler s1 = {&specular->level[i1], BN_REFLECT_BILINEAR};
    bn_vec3f a = bn_reflect_sample_rgbf(&s0, dir), b = bn_reflect_sample_rgbf(&s1, dir);
    bn_vec3f L = bn_madd3f(a, bn_sub3f(b, a), w);
    return bn_mul3f(L, dfg);
}

/* >>dfg */

/* The VNDF estimator of bn_ggx_dfg (bn_brdf.c) with the material's F in place
 * of Schlick's split: the same points, the same weight G2 / G1(v). */
void bn_glossy_dfg_point(const bn_fresnel_model *m, double mu, double roughness, int samples, double out[3])
{
    double alpha = bn_ggx_alpha(roughness);
    double mc = bn_clampd(mu, 1e-6, 1.0);
    bn_vec3d v = bn_v3d(sqrt(fmax(1.0 - mc * mc, 0.0)), 0.0, mc);
    int n = samples > 0 ? samples : 1;
    double g1v = bn_ggx_g1(mc, alpha);
    double s[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i < n; i++) {
        double u1 = ((double)i + 0.5) / (double)n, u2 = bn_radical_inverse2((unsigned)i);
        bn_vec3d h = bn_ggx_sample_vndf(v, alpha, u1, u2);
        double voh = bn_dot3d(v, h);
        double nol = 2.0 * voh * h.z - v.z; /* l = 2 (v.h) h - v */
        if (!(nol > 0.0))
            continue;
        double w = bn_ggx_g2(mc, nol, alpha) / g1v;
        for (int c = 0; c < 3; c++)
            s[c] += bn_fresnel_model_eval_d(m, c, voh) * w;
    }
    for (int c = 0; c < 3; c++)
        out[c] = s[c] / (double)n;
}

void bn_glossy_dfg_table(const bn_fresnel_model *m, int n, int samples, float *out)
{
    for (int r = 0; r < n; r++)
        for (int k = 0; k < n; k++) {
            double e[3];
            bn_glossy_dfg_point(m, ((double)k + 0.5) / n, ((double)r + 0.5) / n, samples, e);
            for (int c = 0; c < 3; c++)
                out[((size_t)r * (size_t)n + (size_t)k) * 3 + (size_t)c] = (float)e[c];
        }
}

/* Bilinear in float, channels ch of each entry (GL's texel-centre addressing,
 * clamped to the edge texels). */
static void table_lookupf(const float *table, int n, int ch, float mu, float rough, float *out)
{
    mu = mu > 0.0f ? mu : 0.0f;
    mu = mu < 1.0f ? mu : 1.0f;
    rough = rough > 0.0f ? rough : 0.0f;
    rough = rough < 1.0f ? rough : 1.0f;
    float hi = (float)(n - 1);
    float x = bn_clampf(mu * (float)n - 0.5f, 0.0f, hi), y = bn_clampf(rough * (float)n - 0.5f, 0.0f, hi);
    int x0 = (int)floorf(x), y0 = (int)floorf(y);
    int x1 = x0 + 1 < n ? x0 + 1 : n - 1, y1 = y0 + 1 < n ? y0 + 1 : n - 1;
    float tx = x - (float)x0, ty = y - (float)y0;
    for (int c = 0; c < ch; c++) {
        float a = table[((size_t)y0 * (size_t)n + (size_t)x0) * (size_t)ch + (size_t)c];
        float b = table[((size_t)y0 * (size_t)n + (size_t)x1) * (size_t)ch + (size_t)c];
        float d = table[((size_t)y1 * (size_t)n + (size_t)x0) * (size_t)ch + (size_t)c];
        float e = table[((size_t)y1 * (size_t)n + (size_t)x1) * (size_t)ch + (size_t)c];
        float top = a + (b - a) * tx, bot = d + (e - d) * tx;
        out[c] = top + (bot - top) * ty;
    }
}

bn_vec3f bn_glossy_dfgf(const float *table, int n, float nov, float roughness)
{
    float e[3] = {0.0f, 0.0f, 0.0f};
    if (table && n >= 1)
        table_lookupf(table, n, 3, nov, roughness, e);
    return bn_v3f(e[0], e[1], e[2]);
}

bn_vec3f bn_glossy_dfg_schlickf(const float *table, int n, float nov, float roughness, bn_vec3f f0)
{
    float sb[2] = {0.0f, 0.0f};
    if (table && n >= 1)
        table_lookupf(table, n, 2, nov, roughness, sb);
    return bn_v3f(f0.x * sb[0] + sb[1], f0.y * sb[0] + sb[1], f0.z * sb[0] + sb[1]);
}
