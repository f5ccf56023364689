/* test_twin_render.c: the C twins render the mirror sphere of the sample level
 * on the CPU, and the GL frame matches them pixel by pixel.
 *
 * The sample level (baked by the fixture bake_golden_sample) has one dynamic
 * metal, the silver sphere (lazanyi Fresnel, roughness 0.05, metallic 1), its
 * probe at the sphere's centre, and no punctual light: a sphere pixel is
 *   F(n.v) x L(R)        (spec #shading-a-metal, split sum, mu = n.v)
 * with F the material's fitted model (bn_fresnel_lazanyi_f per channel) and
 * L the probe term of the method (bn_reflect_classicalf, bn_reflect_boxf,
 * bn_reflect_impostorf; radiance and distance read bilinear and seamless
 * from level 0, as the runtime binds them), weighted by bn_shading_envf.
 *
 * The CPU side finds the surface with its own camera and sphere
 * intersection: the ray through each pixel centre (bn_rt_camera_ray) against
 * the analytic sphere of the mesh's bounds for coverage, then against the
 * sphere's own triangles (Moller & Trumbore 1997) for the point GL
 * rasterizes: the hit's barycentric coordinates interpolate the world
 * positions and normals exactly as perspective-correct interpolation does at
 * the pixel centre. Silhouette pixels (a 4-neighbour misses the sphere) are
 * left out: GL's coverage rule and the CPU's hit test may disagree there.
 *
 * Agreement per pixel, per channel, in three grades:
 *   1. |gl - cpu| <= 1e-4 max(|cpu|, 1e-2): float rounding of the same
 *      expressions (radiance is O(0.1) here);
 *   2. within 1e-4 plus twice the spread of the C result over its inputs
 *      moved by RT_INPUT_EPS (x relative, n absolute, each axis both ways):
 *      GL interpolates x and n in float with its own rounding, and next to
 *      a sharp edge of the probe image (the emitter, the open front) the
 *      bilinear lookup turns that into a visible difference ("conditioned");
 *   3. a flip: the search takes discrete decisions on float values
 *      (test_parity_reflect_gpu counts flips on its own inputs), so the C
 *      result at inputs jittered by up to RT_INPUT_EPS (32 tries) reproduces
 *      the GL value to 1e-4.
 * Grades 2 and 3 are counted and bounded together (RT_FLIPS_MAX of the
 * pixels); any other mismatch fails.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_exr.h"
#include "bn/bn_fresnel.h"
#include "bn/bn_gltf.h"
#include "bn/bn_math.h"
#include "bn/bn_reflect.h"
#include "bn/bn_shading.h"
#include "gpu_test.h"
#include "rt_asset.h"

enum { W = 96, H = 96 };
#define REL 1e-4
#define REL_FLOOR 1e-2
/* The rasterizer's float interpolation of the world position (relative)
 * and of the normal (absolute): a few ulp of O(1) values. */
#define RT_INPUT_EPS 4e-6
/* At most this share of the compared pixels may need their conditioning or
 * be flips (see the head). */
#define RT_FLIPS_MAX 0.02

typedef struct mesh {
    int n;          /* triangles */
    float *p, *nrm; /* 3 floats per corner, world space (float, as the vertex shader makes them) */
} mesh;

/* The sphere's triangles in world space: the vertex shader's float
 * u_model * position and u_normal_matrix * normal, done here in float. */
static int load_mesh(const char *path, const bn_rt_asset *a, int node, mesh *out)
{
    bn_gltf_doc *doc = NULL;
    bn_error e = {0};
    if (bn_gltf_load(path, NULL, &doc, &e) != BN_OK) {
        printf("%s: %s\n", path, e.msg);
        return 0;
    }
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    int mi = a->nodes[node].mesh;
    const bn_gltf_primitive *pr = &v->meshes[mi].primitives[0];
    size_t nv = v->accessors[pr->position].count, ni = v->accessors[pr->indices].count;
    float *pos = malloc(nv * 3 * sizeof *pos), *nrm = malloc(nv * 3 * sizeof *nrm);
    uint32_t *idx = malloc(ni * sizeof *idx);
    int ok = bn_gltf_accessor_read_float(doc, pr->position, pos, nv * 3, &e) == BN_OK &&
             bn_gltf_accessor_read_float(doc, pr->normal, nrm, nv * 3, &e) == BN_OK &&
             bn_gltf_accessor_read_index(doc, pr->indices, idx, ni, &e) == BN_OK;
    double m[16];
    ok = ok && bn_rt_asset_node_world(a, node, 0.0, m, &e) == BN_OK;
    if (ok) {
        float mf[16];
        for (int k = 0; k < 16; k++)
            mf[k] = (float)m[k];
        out->n = (int)(ni / 3);
        out->p = malloc(ni * 3 * sizeof(float));
        out->nrm = malloc(ni * 3 * sizeof(float));
        for (size_t k = 0; k < ni; k++) {
            const float *q = pos + 3 * (size_t)idx[k], *nn = nrm + 3 * (size_t)idx[k];
            for (int r = 0; r < 3; r++) {
                out->p[3 * k + (size_t)r] = mf[r] * q[0] + mf[4 + r] * q[1] + mf[8 + r] * q[2] + mf[12 + r];
                /* the sample's node has no rotation or scale: the normal matrix is the identity */
                out->nrm[3 * k + (size_t)r] = mf[r] * nn[0] + mf[4 + r] * nn[1] + mf[8 + r] * nn[2];
            }
        }
    }
    free(pos);
    free(nrm);
    free(idx);
    bn_gltf_free(doc);
    return ok;
}

/* Nearest front-facing hit of the ray with the mesh (Moller & Trumbore
 * 1997); 0 when none. pos, nrm: interpolated at the hit. */
static int trace(const mesh *m, const double o[3], const double d[3], double pos[3], double nrm[3])
{
    double best = DBL_MAX;
    int hit = 0;
    for (int t = 0; t < m->n; t++) {
        const float *a = m->p + 9 * (size_t)t, *b = a + 3, *c = a + 6;
        double e1[3], e2[3], pv[3], tv[3], qv[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = (double)b[k] - a[k];
            e2[k] = (double)c[k] - a[k];
        }
        pv[0] = d[1] * e2[2] - d[2] * e2[1];
        pv[1] = d[2] * e2[0] - d[0] * e2[2];
        pv[2] = d[0] * e2[1] - d[1] * e2[0];
        double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
        if (det <= 1e-20) /* back face or parallel: culled as GL culls it */
            continue;
        double inv = 1.0 / det;
        for (int k = 0; k < 3; k++)
            tv[k] = o[k] - a[k];
        double u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) * inv;
        if (u < 0.0 || u > 1.0)
            continue;
        qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
        qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
        qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
        double w = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) * inv;
        if (w < 0.0 || u + w > 1.0)
            continue;
        double dist = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) * inv;
        if (dist <= 0.0 || dist >= best)
            continue;
        best = dist;
        hit = 1;
        const float *na = m->nrm + 9 * (size_t)t, *nb = na + 3, *nc = na + 6;
        for (int k = 0; k < 3; k++) {
            pos[k] = (1.0 - u - w) * a[k] + u * b[k] + w * c[k];
            nrm[k] = (1.0 - u - w) * na[k] + u * nb[k] + w * nc[k];
        }
    }
    return hit;
}

typedef struct twin {
    const rt_material *mat;
    const rt_probe *probe;
    bn_reflect_sampler dist, rad;
    bn_rt_method method;
    int lin, lin_min, secant, options;
} twin;

/* One sphere pixel as surface_metal.frag computes it, in the C twins. */
static bn_vec3f shade(const twin *tw, bn_vec3f x, bn_vec3f n, bn_vec3f cam)
{
    bn_vec3f v = bn_norm3f(bn_sub3f(cam, x));
    n = bn_norm3f(n);
    float nov = bn_clampf(bn_dot3f(n, v), 0.0f, 1.0f);
    bn_vec3f R = bn_reflect3f(bn_neg3f(v), n);
    const rt_material *m = tw->mat;
    bn_vec3f F = bn_v3f(bn_fresnel_lazanyi_f(m->f0[0], m->a[0], m->alpha[0], nov),
                        bn_fresnel_lazanyi_f(m->f0[1], m->a[1], m->alpha[1], nov),
                        bn_fresnel_lazanyi_f(m->f0[2], m->a[2], m->alpha[2], nov));
    const rt_probe *p = tw->probe;
    bn_vec3f o = bn_v3f(p->position[0], p->position[1], p->position[2]);
    bn_vec3f L;
    if (tw->method == BN_RT_METHOD_CLASSICAL) {
        L = bn_reflect_classicalf(&tw->rad, R);
    } else if (tw->method == BN_RT_METHOD_BOX) {
        L = bn_reflect_boxf(&tw->rad, x, R, o, bn_v3f(p->box_min[0], p->box_min[1], p->box_min[2]),
                            bn_v3f(p->box_max[0], p->box_max[1], p->box_max[2]))
                .radiance;
    } else {
        L = bn_reflect_impostorf(&tw->dist, &tw->rad, x, R, o, p->far_distance, tw->lin_min, tw->lin, tw->secant,
                                 tw->options)
                .radiance;
    }
    return bn_shading_envf(m->metallic, F, nov, L);
}

static int agree(const float *gl, bn_vec3f c, double extra)
{
    float cv[3] = {c.x, c.y, c.z};
    for (int k = 0; k < 3; k++)
        if (!(fabs(gl[k] - cv[k]) <= REL * fmax(fabs(cv[k]), REL_FLOOR) + extra))
            return 0;
    return 1;
}

static void run(bn_rt_frames *fr, const bn_rt_asset *ga, const mesh *me, twin *tw,
                const bn_rt_camera *cam, const char *name)
{
    bn_rt_frame_desc fd;
    memset(&fd, 0, sizeof fd);
    fd.camera = cam;
    fd.method = tw->method;
    fd.linear_steps = tw->lin;
    fd.linear_min = tw->lin_min;
    fd.secant_steps = tw->secant == 0 ? BN_RT_SECANT_NONE : tw->secant;
    bn_error e = {0};
    bn_result r = bn_rt_render_frame(fr, ga, &fd, NULL, &e);
    float *gl = malloc((size_t)W * H * 4 * sizeof *gl), *cpu = calloc((size_t)W * H * 4, sizeof *cpu);
    if (r == BN_OK)
        r = bn_rt_frame_read_rgba32f(fr, gl, NULL, NULL, &e);
    CHECK_MSG(r == BN_OK, "%s: %s", name, e.msg);
    if (r != BN_OK) {
        free(gl);
        free(cpu);
        return;
    }
    /* coverage: which pixels hit the sphere (for the silhouette test) */
    unsigned char *cov = calloc((size_t)W * H, 1);
    double (*pos)[3] = calloc((size_t)W * H, sizeof *pos), (*nrm)[3] = calloc((size_t)W * H, sizeof *nrm);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            double o[3], d[3];
            bn_rt_camera_ray(cam, W, H, x, y, o, d);
            cov[y * W + x] = (unsigned char)trace(me, o, d, pos[y * W + x], nrm[y * W + x]);
        }
    int compared = 0, flips = 0, fails = 0, conditioned = 0;
    double worst = 0.0;
    bn_vec3f cp = bn_v3f((float)cam->position[0], (float)cam->position[1], (float)cam->position[2]);
    for (int y = 1; y < H - 1; y++)
        for (int x = 1; x < W - 1; x++) {
            int i = y * W + x;
            if (!cov[i] || !cov[i - 1] || !cov[i + 1] || !cov[i - W] || !cov[i + W])
                continue;
            bn_vec3f X = bn_v3f((float)pos[i][0], (float)pos[i][1], (float)pos[i][2]);
            bn_vec3f N = bn_v3f((float)nrm[i][0], (float)nrm[i][1], (float)nrm[i][2]);
            bn_vec3f c = shade(tw, X, N, cp);
            cpu[4 * i] = c.x;
            cpu[4 * i + 1] = c.y;
            cpu[4 * i + 2] = c.z;
            cpu[4 * i + 3] = 1.0f;
            const float *g = gl + 4 * (size_t)i;
            compared++;
            float cv[3] = {c.x, c.y, c.z};
            for (int k = 0; k < 3; k++)
                worst = fmax(worst, fabs(g[k] - cv[k]) / fmax(fabs(cv[k]), REL_FLOOR));
            if (agree(g, c, 0.0))
                continue;
            /* conditioning: the spread of the twin over inputs moved by
             * RT_INPUT_EPS along each axis (x relative, n absolute) */
            double spread = 0.0;
            for (int k = 0; k < 12; k++) {
                float sg = k & 1 ? -1.0f : 1.0f, ex = (float)RT_INPUT_EPS * sg;
                bn_vec3f Xj = X, Nj = N;
                float *xp = k / 2 == 0 ? &Xj.x : k / 2 == 1 ? &Xj.y : k / 2 == 2 ? &Xj.z : NULL;
                float *np = k / 2 == 3 ? &Nj.x : k / 2 == 4 ? &Nj.y : k / 2 == 5 ? &Nj.z : NULL;
                if (xp)
                    *xp *= 1.0f + ex;
                if (np)
                    *np += ex;
                bn_vec3f cj = shade(tw, Xj, Nj, cp);
                spread = fmax(spread, fmax(fabs(cj.x - c.x), fmax(fabs(cj.y - c.y), fabs(cj.z - c.z))));
            }
            if (agree(g, c, 2.0 * spread)) {
                conditioned++;
                continue;
            }
            /* a flip: the twin at inputs a few ulp away reproduces GL */
            int flip = 0;
            unsigned s = 12345u + (unsigned)i;
            for (int tr = 0; tr < 32 && !flip; tr++) {
                float jit[6];
                for (int k = 0; k < 6; k++) {
                    s = s * 1664525u + 1013904223u;
                    jit[k] = (float)RT_INPUT_EPS * ((float)(s >> 8) / 8388608.0f - 1.0f);
                }
                bn_vec3f Xj = bn_v3f(X.x * (1.0f + jit[0]), X.y * (1.0f + jit[1]), X.z * (1.0f + jit[2]));
                bn_vec3f Nj = bn_v3f(N.x + jit[3], N.y + jit[4], N.z + jit[5]);
                flip = agree(g, shade(tw, Xj, Nj, cp), 0.0);
            }
            if (flip) {
                flips++;
            } else if (fails++ < 5) {
                printf("  %s: pixel (%d, %d): gl (%.6g %.6g %.6g) cpu (%.6g %.6g %.6g)\n", name, x, y, g[0], g[1], g[2],
                       c.x, c.y, c.z);
            }
        }
    printf("%-18s %d sphere pixels: %d within 1e-4, %d within their conditioning, %d flips, %d mismatches; "
           "worst relative difference %.3g\n",
           name, compared, compared - conditioned - flips - fails, conditioned, flips, fails, worst);
    CHECK_MSG(compared > W * H / 4, "%s: only %d sphere pixels", name, compared);
    CHECK_MSG(fails == 0, "%s: %d pixels differ", name, fails);
    CHECK_MSG(conditioned + flips <= RT_FLIPS_MAX * compared, "%s: %d conditioned and %d flips of %d pixels", name,
              conditioned, flips, compared);
    char path[1400];
    snprintf(path, sizeof path, "%s/twin_%s_gl.exr", BN_TEST_TMP_DIR, name);
    bn_rt_write_exr_rgba32f(path, W, H, gl, &e);
    snprintf(path, sizeof path, "%s/twin_%s_cpu.exr", BN_TEST_TMP_DIR, name);
    bn_rt_write_exr_rgba32f(path, W, H, cpu, &e);
    free(cov);
    free(pos);
    free(nrm);
    free(gl);
    free(cpu);
}

int main(int argc, char **argv)
{
    const char *asset = argc > 1 ? argv[1] : BN_GOLDEN_SAMPLE;
    setvbuf(stdout, NULL, _IOLBF, 0);
    bn_rt_context_desc d = {0};
    d.width = W;
    d.height = H;
    d.shader_dir = GPU_TEST_SHADER_DIR;
    bn_rt_context *ctx = NULL;
    bn_error e = {0};
    if (bn_rt_context_create(&d, &ctx, &e) != BN_OK) {
        fprintf(stderr, "test_twin_render: no OSMesa context: %s\n", e.msg);
        return 1;
    }
    printf("test_twin_render: %s, %s; %s\n", bn_rt_renderer(ctx), bn_rt_version(ctx), asset);
    bn_rt_asset_desc ad = {0};
    ad.path = asset;
    bn_rt_asset *ga = NULL;
    bn_rt_frames *fr = NULL;
    if (bn_rt_asset_load(ctx, &ad, &ga, &e) != BN_OK || bn_rt_frames_create(ctx, NULL, &fr, &e) != BN_OK) {
        fprintf(stderr, "test_twin_render: %s: %s (the fixture bake_golden_sample bakes it)\n", asset, e.msg);
        return 1;
    }
    int node = bn_rt_asset_first_metal_node(ga);
    CHECK_MSG(node >= 0, "%s: no dynamic metal", asset);
    const rt_draw *dr = NULL;
    for (int k = 0; k < ga->draw_count; k++)
        if (ga->draws[k].node == node && ga->draws[k].kind == BN_RT_DRAW_METAL)
            dr = &ga->draws[k];
    mesh me = {0};
    if (node < 0 || !dr || !load_mesh(asset, ga, node, &me))
        return bn_test_report("test_twin_render");
    const rt_material *mat = rt_asset_material(ga, dr->material);
    const rt_probe *pr = &ga->probes[dr->probe];
    CHECK_MSG(mat->kind == BN_FRESNEL_LAZANYI && mat->metallic == 1.0f, "the sphere's material: model %s, metallic %g",
              bn_fresnel_kind_name(mat->kind), mat->metallic);
    /* the runtime reads level 0 for this roughness (a mirror: lod 0) */
    CHECK(bn_shading_probe_lodf(bn_ggx_alphaf(mat->roughness), pr->size, pr->levels) == 0.0f);
    /* the probe's chain, as the runtime uploaded it (level 0) */
    char exr[1400];
    snprintf(exr, sizeof exr, "%.*s.probe0.radiance.exr", (int)(strlen(asset) - strlen(".gltf")), asset);
    bn_cube_chain chain = {0};
    CHECK_MSG(bn_exr_read_cube_chain(exr, &chain, NULL, &e) == BN_OK, "%s: %s", exr, e.msg);
    twin tw;
    memset(&tw, 0, sizeof tw);
    tw.mat = mat;
    tw.probe = pr;
    tw.dist.level = &chain.level[0];
    tw.dist.filter = BN_REFLECT_BILINEAR;
    tw.rad.level = &chain.level[0];
    tw.rad.filter = BN_REFLECT_BILINEAR;
    /* the sphere filling most of the frame */
    bn_rt_camera cam;
    double eye[3] = {2.0, 2.6, 2.2}, target[3] = {1.5, 2.4, 3.6};
    bn_rt_camera_look_at(&cam, eye, target, NULL, 40.0 * BN_PI / 180.0);
    static const struct { const char *name; bn_rt_method m; int lin, lin_min, secant, options; } cfg[] = {
        {"classical", BN_RT_METHOD_CLASSICAL, 0, 0, 0, 0},
        {"box", BN_RT_METHOD_BOX, 0, 0, 0, 0},
        {"localized_16x1", BN_RT_METHOD_LOCALIZED, 16, 16, 1, 0},
        {"localized_8x0", BN_RT_METHOD_LOCALIZED, 8, 8, 0, 0},
        {"localized_32x4", BN_RT_METHOD_LOCALIZED, 32, 32, 4, 0},
        {"localized_30_10x1", BN_RT_METHOD_LOCALIZED, 30, 10, 1, 0},
    };
    for (size_t i = 0; chain.levels > 0 && i < sizeof cfg / sizeof cfg[0]; i++) {
        tw.method = cfg[i].m;
        tw.lin = cfg[i].lin;
        tw.lin_min = cfg[i].lin_min;
        tw.secant = cfg[i].secant;
        tw.options = cfg[i].options;
        run(fr, ga, &me, &tw, &cam, cfg[i].name);
    }
    bn_cube_chain_free(&chain);
    free(me.p);
    free(me.nrm);
    bn_rt_frames_destroy(fr);
    bn_rt_asset_free(ga);
    bn_rt_context_destroy(ctx);
    return bn_test_report("test_twin_render");
}
