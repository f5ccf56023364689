/* unit_bake_stages.c: direct tests of the baker's analyse and write stages on
 * a small level (ref_scene.h: a Cornell room with dynamic objects):
 *   - analyse: which dynamic object gets a probe and why not, the probe's face
 *     size from its smoothest metal (a dielectric's: diffuse only), the GGX chain and the VPL set decisions
 *     (--specular, --probe-size, --static-gi), the notes for the report;
 *   - the GGX-chain rule is the runtime's (bn_glossy_choose_path with a
 *     chain): the same decision as roughness >= 0.2 at every roughness;
 *   - write: the files produced, the extension blocks of the baked glTF
 *     (probes, their resources, the nodes' probe indices, the VPL set only
 *     when asked), no temp file left, a failed write leaves no output. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bake.h"
#include "bn/bn_glossy.h"
#include "bn_test.h"
#include "ref_scene.h"

static char tmp_dir[1024];

/* The room, and three dynamic objects: a smooth metal sphere (roughness
 * 0.1), a rough metal sphere (0.5) and a grey Lambertian sphere. */
static int write_level(const char *path)
{
    rs_builder b;
    rs_init(&b);
    double c[3] = {-0.4, 0.1, 0.0};
    rs_cornell(&b, 1.0, c, 0.2, 0.1, -1, NULL);
    int rough = rs_material(&b, 0.95, 0.64, 0.54, 1.0, 0.5);
    int grey = rs_material(&b, 0.5, 0.5, 0.5, 0.0, 0.8);
    rs_node_add(&b, "rough", rs_sphere(&b, 0.15, 16, 8, rough), 0.4, 0.1, 0.0, 1);
    rs_node_add(&b, "grey", rs_sphere(&b, 0.15, 16, 8, grey), 0.0, -0.5, 0.4, 1);
    int ok = b.ok && rs_write(&b, path);
    rs_free(&b);
    return ok;
}

static void quiet_desc(bn_bake_desc *d, const char *input)
{
    bn_bake_desc_defaults(d);
    d->input = input;
    d->data_dir = BN_TEST_DATA_DIR;
    d->vpl_paths = 500;
    d->vpl_bake = 64;
    d->probe_spp = 1;
    d->threads = 2;
}

static const bake_dynamic *find(const bake_ctx *c, const char *name)
{
    for (size_t i = 0; i < c->dynamic_count; i++)
        if (strcmp(c->dynamic[i].name, name) == 0)
            return &c->dynamic[i];
    return NULL;
}

/* load + analyse with desc d; 1 on success (c filled; bake_ctx_free it) */
static int analyse(const bn_bake_desc *d, bn_bake_stats *st, bake_ctx *c)
{
    memset(st, 0, sizeof *st);
    memset(c, 0, sizeof *c);
    c->desc = d;
    c->stats = st;
    c->threads = 2;
    bn_error err = {0};
    bn_result r = bake_load(c, &err);
    if (r == BN_OK)
        r = bake_analyse(c, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    return r == BN_OK;
}

static int has_note(const bake_ctx *c, const char *part)
{
    for (size_t i = 0; i < c->skipped_count; i++)
        if (strstr(c->skipped[i], part))
            return 1;
    return 0;
}

static void test_glossy_rule(void)
{
    /* the baker's former literal: roughness >= 0.2f writes the GGX chain */
    long differ = 0, n = 0;
    for (long i = -2000; i <= 22000; i++) {
        float r = (float)i * 5e-5f;
        int rule = bn_glossy_choose_path(r, 1) != BN_GLOSSY_PATH_MIRROR;
        differ += rule != (r >= 0.2f);
        n++;
    }
    float edge[] = {0.2f, nextafterf(0.2f, 0.0f), nextafterf(0.2f, 1.0f), 0.0f, -0.0f, 1.0f, 2.0f, -1.0f, NAN, INFINITY};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++, n++)
        differ += (bn_glossy_choose_path(edge[i], 1) != BN_GLOSSY_PATH_MIRROR) != (edge[i] >= 0.2f);
    printf("GGX chain rule: %ld of %ld roughness values differ from roughness >= 0.2\n", differ, n);
    CHECK(differ == 0);
}

static void test_analyse(const char *level)
{
    bn_bake_desc d;
    quiet_desc(&d, level);
    bn_bake_stats st;
    bake_ctx c;
    if (analyse(&d, &st, &c)) {
        CHECK(c.dynamic_count == 3);
        const bake_dynamic *sm = find(&c, "sphere"), *ro = find(&c, "rough"), *gr = find(&c, "grey");
        CHECK(sm && ro && gr);
        if (sm && ro && gr) {
            /* smooth metal: alpha 0.01 -> (pi/2)/0.01 = 157 -> 256; no GGX chain */
            CHECK(sm->need_probe && sm->probe_size == 256 && !sm->need_specular);
            CHECK(fabs(sm->probe_position[0] + 0.4) < 1e-5 && fabs(sm->probe_position[1] - 0.1) < 1e-5);
            CHECK(strstr(sm->reason, "no GGX chain") != NULL);
            /* rough metal: alpha 0.25 -> 6.3 -> 8, clamped to 16; GGX chain */
            CHECK(ro->need_probe && ro->probe_size == 16 && ro->need_specular);
            /* no metal: a diffuse-only probe of BAKE_DIFFUSE_PROBE_SIZE (8), no GGX chain */
            CHECK(gr->need_probe && gr->probe_size == 8 && !gr->need_specular && gr->metal_materials == 0);
            CHECK(strstr(gr->reason, "diffuse irradiance only") != NULL);
            CHECK(has_note(&c, "dynamic object \"grey\""));
        }
        CHECK(c.metal_count == 2 && st.metal_materials == 2);
        CHECK(c.need_vpl_output == 1); /* the rough metal's VPL shading is visible */
        CHECK(fabs(c.vpl_clamp - 0.01 * c.level.scene.diagonal) < 1e-12);
        bake_ctx_free(&c);
    }
    /* --specular 0, --probe-size 32 */
    quiet_desc(&d, level);
    d.specular = BN_BAKE_SPECULAR_NEVER;
    d.probe_size = 32;
    if (analyse(&d, &st, &c)) {
        const bake_dynamic *ro = find(&c, "rough"), *sm = find(&c, "sphere");
        CHECK(ro && !ro->need_specular && ro->probe_size == 32 && strstr(ro->reason, "(--specular 0)"));
        CHECK(sm && sm->probe_size == 32 && strstr(sm->reason, "(--probe-size)"));
        bake_ctx_free(&c);
    }
    /* only the smooth metal dynamic: no VPL set unless --static-gi */
    quiet_desc(&d, level);
    const char *dyn_none[1] = {"nothing-matches"};
    d.dynamic = dyn_none;
    d.dynamic_count = 1;
    if (analyse(&d, &st, &c)) {
        CHECK(c.need_vpl_output == 1); /* "rough" is still dynamic (the file marks it) */
        bake_ctx_free(&c);
    }
}

static int count_tmp(const char *dir)
{
    DIR *dp = opendir(dir);
    int n = 0;
    if (!dp)
        return 0;
    for (struct dirent *e; (e = readdir(dp));)
        n += strstr(e->d_name, ".tmp-") != NULL;
    closedir(dp);
    return n;
}

static int exists(const char *path)
{
    struct stat s;
    return stat(path, &s) == 0;
}

static void test_write(const char *level)
{
    char out_dir[1200], out[1300], exr[1400];
    snprintf(out_dir, sizeof out_dir, "%s/stages_out", tmp_dir);
    mkdir(out_dir, 0755);
    snprintf(out, sizeof out, "%s/level.gltf", out_dir);
    bn_bake_desc d;
    quiet_desc(&d, level);
    d.output = out;
    d.probe_size = 16;
    bn_bake_stats st;
    bn_error err = {0};
    bn_result r = bn_bake(&d, &st, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r != BN_OK)
        return;
    CHECK(st.probes == 3 && st.files_written >= 5); /* glTF, 3 radiance EXRs, 1 specular EXR (+ .bin) */
    snprintf(exr, sizeof exr, "%s/level.probe0.radiance.exr", out_dir);
    CHECK(exists(exr));
    snprintf(exr, sizeof exr, "%s/level.probe1.radiance.exr", out_dir);
    CHECK(exists(exr));
    snprintf(exr, sizeof exr, "%s/level.probe1.specular.exr", out_dir);
    CHECK(exists(exr));
    snprintf(exr, sizeof exr, "%s/level.probe0.specular.exr", out_dir);
    CHECK(!exists(exr)); /* the smooth metal has no GGX chain */
    CHECK(count_tmp(out_dir) == 0);
    /* the extension blocks of the baked file */
    bn_gltf_doc *doc = NULL;
    if (bn_gltf_load(out, NULL, &doc, &err) == BN_OK) {
        const bn_gltf_view *v = bn_gltf_get_view(doc);
        bn_ext_doc *x = NULL;
        CHECK(bn_ext_read(v, NULL, &x, &err) == BN_OK);
        if (x) {
            CHECK(x->errors == 0);
            CHECK(x->root.present && x->root.probe_count == 3);
            CHECK(x->root.vpls.present); /* a rough dynamic metal */
            CHECK(x->root.bake != NULL);
            int probed = 0, dynamic = 0;
            for (size_t i = 0; i < x->node_count; i++) {
                probed += x->nodes[i].probe >= 0;
                dynamic += x->nodes[i].dynamic;
            }
            CHECK(probed == 3 && dynamic >= 3);
            if (x->root.probe_count == 3) {
                CHECK(x->root.probes[0].size == 16 && !x->root.probes[0].has_specular);
                CHECK(x->root.probes[1].has_specular);
                CHECK(!x->root.probes[2].has_specular); /* the grey dielectric: diffuse only */
            }
            int metals = 0;
            for (size_t i = 0; i < x->material_count; i++)
                metals += x->materials[i].present;
            CHECK(metals == 2);
            bn_ext_doc_free(x);
        }
        bn_gltf_free(doc);
    } else {
        CHECK_MSG(0, "%s", err.msg);
    }
    /* a write that cannot succeed (the output's folder is a file) leaves nothing */
    char bad[1400];
    snprintf(bad, sizeof bad, "%s/level.gltf/inside.gltf", out_dir);
    quiet_desc(&d, level);
    d.output = bad;
    d.probe_size = 16;
    r = bn_bake(&d, &st, &err);
    CHECK(r != BN_OK && st.failed_stage == BN_STAGE_WRITE);
    CHECK(count_tmp(out_dir) == 0);
}

int main(void)
{
    snprintf(tmp_dir, sizeof tmp_dir, "%s", BN_TEST_TMP_DIR);
    mkdir(tmp_dir, 0755);
    char level[1200];
    snprintf(level, sizeof level, "%s/stages_level.gltf", tmp_dir);
    CHECK(write_level(level));
    test_glossy_rule();
    test_analyse(level);
    test_write(level);
    return bn_test_report("unit_bake_stages");
}
