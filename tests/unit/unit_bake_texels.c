/* unit_bake_texels.c: the baker's decisions on what real assets carry, on a
 * hand-built level (a 2 x 2 metallicRoughness PNG, quads mapped onto its
 * halves, an EXT_mesh_gpu_instancing node):
 *   - metal per texel: the texture's left column is metal (b = 255) with
 *     roughness 0.2 and 0.8 (g = 51, 204), the right column dielectric
 *     (b = 0): a quad mapped onto the left half covers metal, one on the
 *     right half does not; a material used only on the right half is not a
 *     conductor although its metallicFactor is 1 (an Avocado-like asset);
 *   - the roughness range of a dynamic metal comes from the texels (0.2..0.8,
 *     not the factor's 1..1), and with it the probe size and the GGX chain;
 *   - KHR_texture_transform is applied: offset -0.5 moves right-half UVs onto
 *     the metal half;
 *   - a dynamic dielectric gets a small diffuse-only probe;
 *   - an instanced dynamic node is one object per instance, each with its own
 *     probe, written as the node's instanceProbes;
 *   - the --dynamic selectors (#N, mesh:GLOB, /nodes/N, names): what each
 *     matched, in the report; one that matches nothing is an error unless
 *     the level marks dynamic nodes itself. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <stb_image_write.h>

#include "bake.h"
#include "bn/bn_json.h"
#include "bn_test.h"
#include "bn_test_io.h"

static char tmp_dir[1024];

static void b64(FILE *f, const unsigned char *d, size_t n)
{
    static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)d[i] << 16 | (i + 1 < n ? (unsigned)d[i + 1] << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
        fputc(t[(v >> 18) & 63], f);
        fputc(t[(v >> 12) & 63], f);
        fputc(i + 1 < n ? t[(v >> 6) & 63] : '=', f);
        fputc(i + 2 < n ? t[v & 63] : '=', f);
    }
}

/* The level. marked: node 0 carries BURNISH_metals {"dynamic": true}. */
static int write_level(const char *dir, const char *name, int marked, char *path, size_t cap)
{
    /* the texture: row 0 = v 0; left column metal, right dielectric */
    unsigned char px[16] = {0, 51, 255, 255, 0, 128, 0, 255, 0, 204, 255, 255, 0, 128, 0, 255};
    char png[1200];
    snprintf(png, sizeof png, "%s/mr.png", dir);
    if (!stbi_write_png(png, 2, 2, 4, px, 8))
        return 0;
    /* buffer: quad positions (4 VEC3), UV left (4 VEC2), UV right (4 VEC2),
     * instance translations (3 VEC3), indices (6 u16) */
    float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    float uvl[8] = {0.1f, 0.1f, 0.4f, 0.1f, 0.4f, 0.9f, 0.1f, 0.9f};
    float uvr[8] = {0.6f, 0.1f, 0.9f, 0.1f, 0.9f, 0.9f, 0.6f, 0.9f};
    float inst[9] = {0, 0, 0, 0, 0, 2, 0, 0, 4};
    uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    unsigned char buf[48 + 32 + 32 + 36 + 12];
    size_t o = 0;
    memcpy(buf + o, pos, 48), o += 48;
    memcpy(buf + o, uvl, 32), o += 32;
    memcpy(buf + o, uvr, 32), o += 32;
    memcpy(buf + o, inst, 36), o += 36;
    memcpy(buf + o, idx, 12), o += 12;
    snprintf(path, cap, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f)
        return 0;
    fprintf(f, "{\"asset\":{\"version\":\"2.0\"},"
               "\"extensionsUsed\":[\"KHR_texture_transform\",\"EXT_mesh_gpu_instancing\",\"KHR_lights_punctual\"%s],"
               "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,",
            marked ? ",\"BURNISH_metals\"" : "", o);
    b64(f, buf, o);
    fprintf(f, "\"}],"
               "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":148},"
               "{\"buffer\":0,\"byteOffset\":148,\"byteLength\":12}],"
               "\"accessors\":["
               "{\"bufferView\":0,\"byteOffset\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
               "{\"bufferView\":0,\"byteOffset\":48,\"componentType\":5126,\"count\":4,\"type\":\"VEC2\"},"
               "{\"bufferView\":0,\"byteOffset\":80,\"componentType\":5126,\"count\":4,\"type\":\"VEC2\"},"
               "{\"bufferView\":0,\"byteOffset\":112,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
               "{\"bufferView\":1,\"byteOffset\":0,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"}],"
               "\"images\":[{\"uri\":\"mr.png\"}],\"textures\":[{\"source\":0}],"
               "\"materials\":["
               "{\"name\":\"textured\",\"pbrMetallicRoughness\":{\"metallicRoughnessTexture\":{\"index\":0}}},"
               "{\"name\":\"shifted\",\"pbrMetallicRoughness\":{\"metallicRoughnessTexture\":{\"index\":0,"
               "\"extensions\":{\"KHR_texture_transform\":{\"offset\":[-0.5,0]}}}}},"
               "{\"name\":\"avocado\",\"pbrMetallicRoughness\":{\"metallicRoughnessTexture\":{\"index\":0}}},"
               "{\"name\":\"floor\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.5,0.5,0.5,1],\"metallicFactor\":0}}],"
               "\"meshes\":["
               "{\"name\":\"left_quad\",\"primitives\":[{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1},\"indices\":4,\"material\":0}]},"
               "{\"name\":\"right_quad\",\"primitives\":[{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":2},\"indices\":4,\"material\":0}]},"
               "{\"name\":\"xf_quad\",\"primitives\":[{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":2},\"indices\":4,\"material\":1}]},"
               "{\"name\":\"floor\",\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":4,\"material\":3}]},"
               "{\"name\":\"avocado_quad\",\"primitives\":[{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":2},\"indices\":4,\"material\":2}]}],"
               "\"extensions\":{\"KHR_lights_punctual\":{\"lights\":[{\"type\":\"point\",\"intensity\":20}]}},"
               "\"nodes\":["
               "{\"name\":\"metalhalf\",\"mesh\":0,\"translation\":[0,1,0.5]%s},"
               "{\"name\":\"dielhalf\",\"mesh\":1,\"translation\":[2,1,0.5]},"
               "{\"name\":\"xfhalf\",\"mesh\":2,\"translation\":[4,1,0.5]},"
               "{\"name\":\"floor\",\"mesh\":3,\"scale\":[10,10,1],\"translation\":[-5,-5,0]},"
               "{\"mesh\":1,\"translation\":[6,1,0.5],\"extensions\":{\"EXT_mesh_gpu_instancing\":{\"attributes\":{\"TRANSLATION\":3}}}},"
               "{\"name\":\"avocado\",\"mesh\":4,\"translation\":[8,1,0.5]},"
               "{\"name\":\"lamp\",\"translation\":[0,0,5],\"extensions\":{\"KHR_lights_punctual\":{\"light\":0}}}],"
               "\"scenes\":[{\"nodes\":[0,1,2,3,4,5,6]}],\"scene\":0}\n",
            marked ? ",\"extensions\":{\"BURNISH_metals\":{\"dynamic\":true}}" : "");
    return fclose(f) == 0;
}

static void quiet_desc(bn_bake_desc *d, const char *input)
{
    bn_bake_desc_defaults(d);
    d->input = input;
    d->data_dir = BN_TEST_DATA_DIR;
    d->vpl_paths = 200;
    d->vpl_bake = 32;
    d->probe_spp = 1;
    d->threads = 2;
}

static const bake_dynamic *find(const bake_ctx *c, int node, int instance)
{
    for (size_t i = 0; i < c->dynamic_count; i++)
        if (c->dynamic[i].node == node && c->dynamic[i].instance == instance)
            return &c->dynamic[i];
    return NULL;
}

static bn_result analyse(const bn_bake_desc *d, bn_bake_stats *st, bake_ctx *c, bn_error *err)
{
    memset(st, 0, sizeof *st);
    memset(c, 0, sizeof *c);
    c->desc = d;
    c->stats = st;
    c->threads = 2;
    bn_result r = bake_load(c, err);
    if (r == BN_OK)
        r = bake_analyse(c, err);
    return r;
}

static int has_note(const bake_ctx *c, const char *part)
{
    for (size_t i = 0; i < c->skipped_count; i++)
        if (strstr(c->skipped[i], part))
            return 1;
    return 0;
}

static const char *const all_selectors[] = {"metalhalf", "#1", "mesh:xf_quad", "/nodes/4", "avocado"};

static void test_decisions(const char *level)
{
    bn_bake_desc d;
    quiet_desc(&d, level);
    d.dynamic = all_selectors;
    d.dynamic_count = 5;
    bn_bake_stats st;
    bake_ctx c;
    bn_error err = {0};
    bn_result r = analyse(&d, &st, &c, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r == BN_OK) {
        /* materials: "textured" covers metal (left half), "shifted" too (the
         * transform moves the right half onto it), "avocado" only dielectric */
        CHECK(c.material_metal[0] == 1 && c.material_metal[1] == 1 && c.material_metal[2] == 0 && c.material_metal[3] == 0);
        CHECK(c.metal_count == 2);
        CHECK(has_note(&c, "material 2 \"avocado\": not a conductor"));
        /* selectors: each one node */
        CHECK(c.selector_count == 5);
        static const int want[5] = {0, 1, 2, 4, 5};
        for (size_t k = 0; k < c.selector_count && k < 5; k++)
            CHECK_MSG(c.selectors[k].count == 1 && c.selectors[k].nodes[0] == want[k], "selector %s: %zu nodes",
                      c.selectors[k].text, c.selectors[k].count);
        /* 1 metal + 1 dielectric + 1 transformed + 3 instances + 1 avocado */
        CHECK_MSG(c.dynamic_count == 7, "%zu dynamic objects", c.dynamic_count);
        const bake_dynamic *m = find(&c, 0, -1), *di = find(&c, 1, -1), *xf = find(&c, 2, -1), *av = find(&c, 5, -1);
        CHECK(m && di && xf && av);
        if (m) {
            /* roughness from the texels: g = 51 and 204 -> 0.2 and 0.8 (factor 1; 51/255 and 204/255 exactly) */
            CHECK(m->metal_materials == 1);
            CHECK_NEAR(m->min_roughness, 0.2, 1e-6);
            CHECK_NEAR(m->max_roughness, 0.8, 1e-6);
            /* alpha 0.04: (pi/2)/0.04 = 39.3 -> 64; the GGX chain for 0.8 */
            CHECK(m->need_probe && m->probe_size == 64 && m->need_specular);
            CHECK_MSG(strstr(m->reason, "roughness 0.20..0.80") != NULL, "%s", m->reason);
        }
        if (di) {
            CHECK(di->metal_materials == 0 && di->diffuse_surfaces == 1);
            CHECK(di->need_probe && di->probe_size == 8 && !di->need_specular);
            CHECK_MSG(strstr(di->reason, "diffuse irradiance only") != NULL, "%s", di->reason);
        }
        if (xf)
            CHECK_MSG(xf->metal_materials == 1 && xf->need_probe && xf->probe_size == 64, "transformed: %d metals",
                      xf->metal_materials);
        if (av)
            CHECK(av->metal_materials == 0 && av->need_probe && av->probe_size == 8);
        /* instances: node translation (6, 1, 0.5) + (0, 0, 0 | 2 | 4), the quad 1 x 1 in x, y */
        for (int q = 0; q < 3; q++) {
            const bake_dynamic *in = find(&c, 4, q);
            CHECK_MSG(in != NULL, "instance %d", q);
            if (in) {
                CHECK_NEAR(in->probe_position[0], 6.5, 1e-9);
                CHECK_NEAR(in->probe_position[2], 0.5 + 2.0 * q, 1e-9);
                CHECK(in->need_probe && in->probe_size == 8);
            }
        }
        CHECK(find(&c, 4, -1) == NULL); /* no children: no object for the rest of the subtree */
        bake_ctx_free(&c);
    }
    /* a selector that matches nothing: an error naming it */
    static const char *const none[] = {"metalhalf", "nothing*"};
    quiet_desc(&d, level);
    d.dynamic = none;
    d.dynamic_count = 2;
    r = analyse(&d, &st, &c, &err);
    CHECK(r == BN_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.msg, "--dynamic 'nothing*' matches no node") != NULL, "%s", err.msg);
    bake_ctx_free(&c);
    /* a malformed index selector: an error too */
    static const char *const bad[] = {"#99"};
    d.dynamic = bad;
    d.dynamic_count = 1;
    r = analyse(&d, &st, &c, &err);
    CHECK_MSG(r == BN_ERR_INVALID_ARG, "%s", err.msg);
    bake_ctx_free(&c);
}

static void test_marked(const char *level)
{
    /* the level marks node 0 dynamic: a selector matching nothing is a warning */
    static const char *const none[] = {"nothing*"};
    bn_bake_desc d;
    quiet_desc(&d, level);
    d.dynamic = none;
    d.dynamic_count = 1;
    bn_bake_stats st;
    bake_ctx c;
    bn_error err = {0};
    bn_result r = analyse(&d, &st, &c, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r == BN_OK)
        CHECK(c.dynamic_count == 1 && c.selector_count == 1 && c.selectors[0].count == 0);
    bake_ctx_free(&c);
}

static void test_bake(const char *level)
{
    char out[1300], report[1300];
    snprintf(out, sizeof out, "%s/texels_out/level.gltf", tmp_dir);
    snprintf(report, sizeof report, "%s/texels_out/report.json", tmp_dir);
    bn_bake_desc d;
    quiet_desc(&d, level);
    d.dynamic = all_selectors;
    d.dynamic_count = 5;
    d.output = out;
    d.report = report;
    d.probe_size = 8;
    bn_bake_stats st;
    bn_error err = {0};
    bn_result r = bn_bake(&d, &st, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r != BN_OK)
        return;
    CHECK_MSG(st.probes == 7, "%zu probes", st.probes);
    bn_gltf_doc *doc = NULL;
    if (bn_gltf_load(out, NULL, &doc, &err) == BN_OK) {
        const bn_gltf_view *v = bn_gltf_get_view(doc);
        CHECK(v->node_count == 7);
        const char *ej = v->node_count == 7 ? v->nodes[4].extensions_json : NULL;
        bn_json *j = NULL;
        CHECK(ej && bn_json_parse(ej, strlen(ej), "node 4", &j, &err) == BN_OK);
        const bn_json *ip = j ? bn_json_get(bn_json_get(j, "BURNISH_metals"), "instanceProbes") : NULL;
        CHECK_MSG(ip && ip->type == BN_JSON_ARRAY && ip->count == 3, "instanceProbes of node 4: %s", ej ? ej : "none");
        if (ip && ip->type == BN_JSON_ARRAY && ip->count == 3) {
            double a = ip->items[0]->number, b = ip->items[1]->number, cc = ip->items[2]->number;
            CHECK(a != b && b != cc && a != cc && a >= 0 && b >= 0 && cc >= 0 && a < 7 && b < 7 && cc < 7);
        }
        bn_json_free(j);
        bn_gltf_free(doc);
    } else {
        CHECK_MSG(0, "%s", err.msg);
    }
    /* the report: what each selector matched, each object's metal decision */
    size_t len = 0;
    char *text = bn_test_read_file(report, &len);
    bn_json *rj = NULL;
    CHECK(text && bn_json_parse(text, len, report, &rj, &err) == BN_OK);
    const bn_json *sels = rj ? bn_json_get(rj, "selectors") : NULL;
    CHECK(sels && sels->type == BN_JSON_ARRAY && sels->count == 5);
    if (sels && sels->count == 5) {
        const bn_json *n = bn_json_get(sels->items[2], "nodes");
        CHECK(n && n->count == 1 && bn_json_number_or(bn_json_get(n->items[0], "node"), -1) == 2);
        CHECK(strcmp(bn_json_string(bn_json_get(n->items[0], "name")), "xfhalf") == 0);
    }
    bn_json_free(rj);
    free(text);
}

int main(void)
{
    snprintf(tmp_dir, sizeof tmp_dir, "%s/bake_texels", BN_TEST_TMP_DIR);
    mkdir(BN_TEST_TMP_DIR, 0755);
    mkdir(tmp_dir, 0755);
    char level[1200], marked[1200];
    CHECK(write_level(tmp_dir, "level.gltf", 0, level, sizeof level));
    CHECK(write_level(tmp_dir, "marked.gltf", 1, marked, sizeof marked));
    test_decisions(level);
    test_marked(marked);
    test_bake(level);
    return bn_test_report("unit_bake_texels");
}
