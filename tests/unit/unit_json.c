/* unit_json.c: the JSON reader/writer (strictness, positions, pointers,
 * locale-free numbers) and the BURNISH_metals model (parse -> build -> parse
 * keeps every field; defaults; schema diagnostics by id and pointer). */
#include <locale.h>
#include <stdlib.h>

#include "bn/bn_ext.h"
#include "bn/bn_json.h"
#include "bn_test.h"

static bn_json *parse(const char *s)
{
    bn_json *v = NULL;
    bn_error err;
    if (bn_json_parse(s, strlen(s), "t", &v, &err) != BN_OK)
        return NULL;
    return v;
}

static void check_reader(void)
{
    const char *good[] = {"{}", "[]", "0", "-0.5e-3", "\"a\\u00e9\\ud83d\\ude00\"", "{\"a\":[1,2,{\"b\":null}],\"c\":true}",
                          " \n\t[1]\r\n", "1e400"};
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
        bn_json *v = parse(good[i]);
        CHECK_MSG(v != NULL, "rejected %s", good[i]);
        bn_json_free(v);
    }
    const char *bad[] = {"", "{", "[1,]", "{\"a\":1,}", "01", "1.", ".5", "+1", "tru", "nul", "\"\\x\"", "\"a",
                         "[1] [2]", "{\"a\" 1}", "{1:2}", "\"\\ud800\"", "\"\x01\"", "\xEF\xBB\xBF{}", "\"\xC3\"", "NaN",
                         "Infinity", "[-]"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        bn_json *v = parse(bad[i]);
        CHECK_MSG(v == NULL, "accepted bad JSON #%zu", i);
        bn_json_free(v);
    }
    /* deep nesting is bounded */
    char deep[600];
    memset(deep, '[', 300);
    memset(deep + 300, ']', 300);
    bn_json *v = NULL;
    bn_error err;
    CHECK(bn_json_parse(deep, 600, "t", &v, &err) == BN_ERR_PARSE);
    /* positions */
    const char *doc = "{\n  \"a\": [1,\n   2]\n}";
    v = parse(doc);
    const bn_json *two = bn_json_at(bn_json_get(v, "a"), 1);
    CHECK(two && two->line == 3 && two->col == 4);
    char ptr[64];
    bn_json_pointer(two, ptr, sizeof ptr);
    CHECK(strcmp(ptr, "/a/1") == 0);
    bn_json_free(v);
    v = parse("{\"a/b\":{\"~c\":5}}");
    bn_json_pointer(bn_json_get(bn_json_get(v, "a/b"), "~c"), ptr, sizeof ptr);
    CHECK_MSG(strcmp(ptr, "/a~1b/~0c") == 0, "%s", ptr);
    bn_json_free(v);
    /* overflow is flagged, integers are recognized */
    v = parse("[1e400, 3000000000, 2.5]");
    CHECK(v->items[0]->non_finite && !v->items[1]->non_finite && v->items[1]->is_integer && !v->items[2]->is_integer);
    CHECK(v->items[1]->number == 3000000000.0);
    bn_json_free(v);
    /* error message has line and column */
    CHECK(bn_json_parse("{\n \"a\": x}", 10, "f.gltf", &v, &err) == BN_ERR_PARSE);
    CHECK_MSG(strstr(err.msg, "f.gltf:2:7") != NULL, "%s", err.msg);
}

static void check_writer(void)
{
    bn_json *o = bn_json_new(BN_JSON_OBJECT);
    bn_json_set(o, "x", bn_json_new_number(0.1));
    bn_json_set(o, "n", bn_json_new_number(3000000000.0));
    bn_json_set(o, "s", bn_json_new_string("q\"\\\n"));
    double v3[3] = {1, -2.5, 1e-20};
    bn_json_set(o, "v", bn_json_new_numbers(v3, 3));
    char *text;
    size_t len;
    bn_error err;
    /* numbers do not depend on the locale */
    const char *loc = setlocale(LC_NUMERIC, "de_DE.UTF-8");
    CHECK(bn_json_write(o, 0, &text, &len, &err) == BN_OK);
    CHECK_MSG(strcmp(text, "{\"x\":0.1,\"n\":3000000000,\"s\":\"q\\\"\\\\\\u000a\",\"v\":[1,-2.5,1e-20]}") == 0, "%s (locale %s)",
              text, loc ? loc : "C only");
    bn_json *back = parse(text);
    CHECK(back && bn_json_number_or(bn_json_get(back, "x"), 0) == 0.1);
    CHECK(back && strcmp(bn_json_string(bn_json_get(back, "s")), "q\"\\\n") == 0);
    setlocale(LC_NUMERIC, "C");
    free(text);
    bn_json_free(back);
    /* non-finite numbers are refused */
    bn_json_set(o, "bad", bn_json_new_number(NAN));
    CHECK(bn_json_write(o, 2, &text, &len, &err) == BN_ERR_INVALID);
    CHECK(strstr(err.msg, "/bad") != NULL);
    bn_json_free(o);
}

/* ---- extension model ---- */

typedef struct sink {
    int n;
    bn_diag d[64];
} sink;

static void collect(void *u, const bn_diag *d)
{
    sink *s = u;
    if (s->n < 64)
        s->d[s->n++] = *d;
}

static int has(const sink *s, bn_diag_id id, const char *pointer)
{
    for (int i = 0; i < s->n; i++)
        if (s->d[i].id == id && (!pointer || strcmp(s->d[i].pointer, pointer) == 0))
            return 1;
    return 0;
}

static const char root_json[] =
    "{\"version\":\"1.0\",\"generator\":\"t\",\"resources\":[{\"uri\":\"p.exr\",\"mimeType\":\"image/x-exr\",\"name\":\"r0\"},"
    "{\"bufferView\":1,\"mimeType\":\"image/x-exr\"}],"
    "\"probes\":[{\"name\":\"p\",\"position\":[1,2,3],\"size\":8,\"radiance\":0,\"far\":100,"
    "\"specular\":{\"resource\":1,\"size\":4,\"roughness\":[0,0.5,1]},\"influence\":{\"min\":[-1,-1,-1],\"max\":[1,1,1]}}],"
    "\"virtualLights\":{\"position\":0,\"normal\":1,\"flux\":2,\"clamp\":0.1,\"paths\":1000,\"bakeCount\":4000},"
    "\"bake\":{\"seed\":7,\"stages\":[{\"name\":\"vpl\",\"seconds\":0.5}]}}";

static void check_ext_round_trip(void)
{
    bn_ext_parse_ctx ctx = {collect, NULL, "", {4, 2, 3, 2}};
    sink s = {0};
    ctx.user = &s;
    bn_json *v = parse(root_json);
    bn_ext_root r;
    CHECK(bn_ext_parse_root(&ctx, v, &r) == 0);
    CHECK_MSG(s.n == 0, "%d diagnostics, first %s %s", s.n, s.n ? bn_diag_code(s.d[0].id) : "", s.n ? s.d[0].message : "");
    CHECK(r.resource_count == 2 && r.probe_count == 1 && r.vpls.present && r.probes[0].levels == 4);
    CHECK(r.probes[0].has_specular && r.probes[0].specular.levels == 3 && r.probes[0].has_influence);
    bn_json *built = bn_ext_build_root(&r);
    char *text;
    size_t len;
    bn_error err;
    CHECK(bn_json_write(built, 0, &text, &len, &err) == BN_OK);
    bn_json *v2 = parse(text);
    bn_ext_root r2;
    CHECK(bn_ext_parse_root(&ctx, v2, &r2) == 0);
    CHECK(r2.resource_count == 2 && strcmp(r2.resources[0].uri, "p.exr") == 0 && r2.resources[1].buffer_view == 1);
    CHECK(strcmp(r2.resources[0].name, "r0") == 0 && strcmp(r2.generator, "t") == 0);
    CHECK(r2.probes[0].position[2] == 3 && r2.probes[0].size == 8 && r2.probes[0].far_distance == 100);
    CHECK(r2.probes[0].specular.roughness[1] == 0.5 && r2.probes[0].influence_max[0] == 1);
    CHECK(r2.vpls.clamp_distance == 0.1 && r2.vpls.paths == 1000 && r2.vpls.bake_count == 4000 && r2.vpls.flux == 2);
    CHECK(bn_json_number_or(bn_json_get(r2.bake, "seed"), 0) == 7);
    free(text);
    bn_json_free(built);
    bn_json_free(v2);
    bn_ext_root_free(&r2);

    /* a material per model */
    const char *mats[] = {
        "{\"metal\":\"Au\",\"ior\":[0.2,0.5,1.4],\"extinction\":[3.4,2.2,1.8],\"fresnel\":{\"model\":\"rational\",\"f0\":[1.03,0.72,0.36],\"t\":[3.6,4.4,5.4],\"a\":[0.25,0.17,0.03],\"maxError\":0.0018}}",
        "{\"ior\":[1,1,1],\"extinction\":[3,3,3],\"fresnel\":{\"model\":\"lazanyi\",\"f0\":[0.5,0.5,0.5],\"a\":[1,1,1],\"alpha\":[6,6,6]}}",
        "{\"ior\":[1,1,1],\"extinction\":[3,3,3],\"fresnel\":{\"model\":\"f82tint\",\"f0\":[0.5,0.5,0.5],\"tint\":[0.9,0.9,0.9]}}",
        "{\"ior\":[1,1,1],\"extinction\":[3,3,3],\"fresnel\":{\"model\":\"schlick\",\"f0\":[0.5,0.5,0.5]}}",
        "{\"ior\":[1,1,1],\"extinction\":[3,3,3],\"fresnel\":{\"model\":\"lut\",\"f0\":[0.5,0.5,0.5],\"lut\":3}}",
        "{\"ior\":[1,1,1],\"extinction\":[3,3,3],\"fresnel\":{\"model\":\"conductor\"}}",
    };
    for (size_t i = 0; i < sizeof mats / sizeof mats[0]; i++) {
        s.n = 0;
        bn_json *mv = parse(mats[i]);
        bn_ext_material m, m2;
        CHECK_MSG(bn_ext_parse_material(&ctx, mv, &m) == 0 && s.n == 0, "material %zu: %s", i, s.n ? s.d[0].message : "");
        bn_json *b = bn_ext_build_material(&m);
        CHECK(bn_json_write(b, 0, &text, &len, &err) == BN_OK);
        bn_json *mv2 = parse(text);
        CHECK(bn_ext_parse_material(&ctx, mv2, &m2) == 0);
        CHECK(m2.fresnel.kind == m.fresnel.kind && memcmp(m2.ior, m.ior, sizeof m.ior) == 0);
        CHECK(memcmp(m2.fresnel.f0, m.fresnel.f0, sizeof m.fresnel.f0) == 0 && m2.lut_accessor == m.lut_accessor);
        CHECK(memcmp(m2.fresnel.a, m.fresnel.a, sizeof m.fresnel.a) == 0 && m2.max_error == m.max_error);
        CHECK(memcmp(m2.fresnel.t, m.fresnel.t, sizeof m.fresnel.t) == 0 && strcmp(m2.metal, m.metal) == 0);
        free(text);
        bn_json_free(b);
        bn_json_free(mv);
        bn_json_free(mv2);
    }
    /* node */
    s.n = 0;
    bn_json *nv = parse("{\"dynamic\":true,\"probe\":0}");
    bn_ext_node n;
    CHECK(bn_ext_parse_node(&ctx, nv, 1, &n) == 0 && n.dynamic && n.probe == 0);
    bn_json_free(nv);
    bn_json_free(v);
    bn_ext_root_free(&r);
}

static void check_ext_diagnostics(void)
{
    struct { const char *json; int kind; bn_diag_id id; const char *pointer; } cases[] = {
        /* kind 0 root, 1 material, 2 node */
        {"{}", 0, BN_DIAG_REQUIRED_MISSING, ""},
        {"{\"version\":\"2.0\"}", 0, BN_DIAG_UNSUPPORTED_VERSION, "/version"},
        {"{\"version\":\"one\"}", 0, BN_DIAG_VALUE_OUT_OF_RANGE, "/version"},
        {"{\"version\":1}", 0, BN_DIAG_TYPE_MISMATCH, "/version"},
        {"{\"version\":\"1.0\",\"colour\":1}", 0, BN_DIAG_UNEXPECTED_PROPERTY, "/colour"},
        {"{\"version\":\"1.0\",\"resources\":[]}", 0, BN_DIAG_ARRAY_LENGTH, "/resources"},
        {"{\"version\":\"1.0\",\"resources\":[{\"mimeType\":\"image/x-exr\"}]}", 0, BN_DIAG_ONE_OF, "/resources/0"},
        {"{\"version\":\"1.0\",\"resources\":[{\"uri\":\"a\",\"mimeType\":\"image/png\"}]}", 0, BN_DIAG_ENUM_VALUE, "/resources/0/mimeType"},
        {"{\"version\":\"1.0\",\"resources\":[{\"bufferView\":9,\"mimeType\":\"image/x-exr\"}]}", 0, BN_DIAG_INDEX_OUT_OF_RANGE, "/resources/0/bufferView"},
        {"{\"version\":\"1.0\",\"probes\":[{\"position\":[0,0],\"size\":4,\"radiance\":0,\"far\":1}]}", 0, BN_DIAG_ARRAY_LENGTH, "/probes/0/position"},
        {"{\"version\":\"1.0\",\"probes\":[{\"position\":[0,0,1e999],\"size\":4,\"radiance\":0,\"far\":1}]}", 0, BN_DIAG_NON_FINITE_NUMBER, "/probes/0/position/2"},
        {"{\"version\":\"1.0\",\"probes\":[{\"position\":[0,0,0],\"size\":6,\"radiance\":0,\"far\":1}]}", 0, BN_DIAG_PROBE_SIZE_NOT_POW2, "/probes/0/size"},
        {"{\"version\":\"1.0\",\"probes\":[{\"position\":[0,0,0],\"size\":4,\"radiance\":0,\"far\":0}]}", 0, BN_DIAG_VALUE_OUT_OF_RANGE, "/probes/0/far"},
        {"{\"version\":\"1.0\",\"probes\":[{\"position\":[0,0,0],\"size\":4,\"radiance\":0,\"far\":1}]}", 0, BN_DIAG_INDEX_OUT_OF_RANGE, "/probes/0/radiance"},
        {"{\"version\":\"1.0\",\"probes\":[{\"position\":[0,0,0],\"size\":4.5,\"far\":1}]}", 0, BN_DIAG_TYPE_MISMATCH, "/probes/0/size"},
        {"{\"version\":\"1.0\",\"probes\":[{\"position\":[0,0,0],\"size\":4,\"far\":1,\"influence\":{\"min\":[1,0,0],\"max\":[0,1,1]}}]}", 0, BN_DIAG_PROBE_INFLUENCE_EMPTY, "/probes/0/influence"},
        {"{\"version\":\"1.0\",\"probes\":[{\"position\":[0,0,0],\"size\":4,\"far\":1,\"specular\":{\"size\":4,\"roughness\":[0.5,0.2]}}]}", 0, BN_DIAG_SPECULAR_ROUGHNESS_ORDER, "/probes/0/specular/roughness/1"},
        {"{\"version\":\"1.0\",\"probes\":[{\"position\":[0,0,0],\"size\":4,\"far\":1,\"specular\":{\"size\":2,\"roughness\":[0,0.2,0.4]}}]}", 0, BN_DIAG_PROBE_IMAGE_SIZE, "/probes/0/specular/roughness"},
        {"{\"version\":\"1.0\",\"virtualLights\":{\"position\":0,\"normal\":1,\"flux\":2,\"clamp\":-1,\"paths\":1}}", 0, BN_DIAG_VALUE_OUT_OF_RANGE, "/virtualLights/clamp"},
        {"{\"version\":\"1.0\",\"virtualLights\":{\"position\":0,\"normal\":1,\"flux\":7,\"clamp\":1,\"paths\":1}}", 0, BN_DIAG_INDEX_OUT_OF_RANGE, "/virtualLights/flux"},
        {"{\"version\":\"1.0\",\"bake\":[]}", 0, BN_DIAG_TYPE_MISMATCH, "/bake"},
        {"{\"ior\":[0,1,1],\"extinction\":[1,1,1],\"fresnel\":{\"model\":\"schlick\",\"f0\":[0.5,0.5,0.5]}}", 1, BN_DIAG_NONPHYSICAL_IOR, "/ior/0"},
        {"{\"ior\":[1,1,1],\"extinction\":[1,-1,1],\"fresnel\":{\"model\":\"schlick\",\"f0\":[0.5,0.5,0.5]}}", 1, BN_DIAG_NONPHYSICAL_IOR, "/extinction/1"},
        {"{\"ior\":[1,1,1],\"extinction\":[1,1,1],\"fresnel\":{\"model\":\"fancy\"}}", 1, BN_DIAG_ENUM_VALUE, "/fresnel/model"},
        {"{\"ior\":[1,1,1],\"extinction\":[1,1,1],\"fresnel\":{\"model\":\"lazanyi\",\"f0\":[0.5,0.5,0.5],\"a\":[1,1,1]}}", 1, BN_DIAG_FRESNEL_PARAMS_MISSING, "/fresnel"},
        {"{\"ior\":[1,1,1],\"extinction\":[1,1,1],\"fresnel\":{\"model\":\"lut\",\"f0\":[0.5,0.5,0.5]}}", 1, BN_DIAG_FRESNEL_PARAMS_MISSING, "/fresnel"},
        {"{\"ior\":[1,1,1],\"extinction\":[1,1,1]}", 1, BN_DIAG_REQUIRED_MISSING, ""},
        {"{\"metal\":\"Xx\",\"ior\":[1,1,1],\"extinction\":[1,1,1],\"fresnel\":{\"model\":\"conductor\"}}", 1, BN_DIAG_UNKNOWN_METAL, "/metal"},
        {"{\"dynamic\":1}", 2, BN_DIAG_TYPE_MISMATCH, "/dynamic"},
        {"{\"probe\":3}", 2, BN_DIAG_INDEX_OUT_OF_RANGE, "/probe"},
        {"{\"probe\":-1}", 2, BN_DIAG_VALUE_OUT_OF_RANGE, "/probe"},
        {"[]", 2, BN_DIAG_TYPE_MISMATCH, ""},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sink s = {0};
        bn_ext_parse_ctx ctx = {collect, &s, "", {4, 2, 3, 2}};
        bn_json *v = parse(cases[i].json);
        CHECK_MSG(v != NULL, "case %zu does not parse", i);
        if (!v)
            continue;
        if (cases[i].kind == 0) {
            bn_ext_root r;
            bn_ext_parse_root(&ctx, v, &r);
            bn_ext_root_free(&r);
        } else if (cases[i].kind == 1) {
            bn_ext_material m;
            bn_ext_parse_material(&ctx, v, &m);
        } else {
            bn_ext_node n;
            bn_ext_parse_node(&ctx, v, 1, &n);
        }
        CHECK_MSG(has(&s, cases[i].id, cases[i].pointer), "case %zu (%s): no %s at \"%s\" (got %d: %s %s)", i,
                  cases[i].json, bn_diag_code(cases[i].id), cases[i].pointer, s.n, s.n ? bn_diag_code(s.d[0].id) : "",
                  s.n ? s.d[0].pointer : "");
        bn_json_free(v);
    }
    /* prefix is prepended */
    sink s = {0};
    bn_ext_parse_ctx ctx = {collect, &s, "/nodes/4/extensions/BURNISH_metals", {0, 0, 0, 0}};
    bn_json *v = parse("{\"dynamic\":\"yes\"}");
    bn_ext_node n;
    bn_ext_parse_node(&ctx, v, 0, &n);
    CHECK(has(&s, BN_DIAG_TYPE_MISMATCH, "/nodes/4/extensions/BURNISH_metals/dynamic"));
    bn_json_free(v);
    /* the table: codes round-trip, severities as specified */
    for (int id = 1; id < BN_DIAG_COUNT; id++)
        CHECK((int)bn_diag_from_code(bn_diag_code((bn_diag_id)id)) == id);
    CHECK(bn_diag_severity(BN_DIAG_PROBE_UNUSED) == BN_SEV_WARNING && bn_diag_severity(BN_DIAG_DYNAMIC_WITHOUT_PROBE) == BN_SEV_INFO);
}

int main(void)
{
    check_reader();
    check_writer();
    check_ext_round_trip();
    check_ext_diagnostics();
    return bn_test_report("unit_json");
}
