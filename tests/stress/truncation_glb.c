/* truncation_glb.c: robustness of the GLB loader (meshoptimizer's
 * "MemorySafe" idea): every prefix of Box.glb and of a GLB saved by the shim
 * itself (BURNISH_metals extension, new accessors, Draco) must fail to load
 * with an error; random single-byte corruptions of their JSON chunks (and of
 * the Draco bitstream) must load or fail cleanly. Each attempt gets its own
 * exactly sized heap copy so that AddressSanitizer sees any overread. Skips
 * (77) when ../shared/data is absent.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bn/bn_gltf.h"
#include "bn_test.h"
#include "bn_test_io.h"

#define SCENES BN_SHARED_DATA_DIR "/scenes"

static uint32_t rd32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Load from an exactly sized copy; on success read every accessor (the
 * reader's bounds checks see the corrupted document too). */
static bn_result try_load(const unsigned char *data, size_t len)
{
    unsigned char *copy = malloc(len ? len : 1);
    if (len)
        memcpy(copy, data, len);
    bn_gltf_doc *doc = NULL;
    bn_error e = {0};
    bn_result r = bn_gltf_load_memory(copy, len, "", NULL, &doc, &e);
    CHECK((r == BN_OK) == (doc != NULL));
    if (r != BN_OK)
        CHECK(e.msg[0] != '\0');
    if (doc) {
        const bn_gltf_view *v = bn_gltf_get_view(doc);
        for (size_t i = 0; i < v->accessor_count; i++) {
            size_t n = v->accessors[i].count * (size_t)v->accessors[i].components;
            if (n > (1u << 20))
                continue;
            float *f = malloc((n ? n : 1) * sizeof *f);
            (void)bn_gltf_accessor_read_float(doc, (int)i, f, n, NULL);
            free(f);
        }
        bn_gltf_free(doc);
    }
    free(copy);
    return r;
}

static void prefixes(const char *label, const unsigned char *glb, size_t n)
{
    int ok_full = try_load(glb, n) == BN_OK;
    CHECK_MSG(ok_full, "%s: the whole file does not load", label);
    size_t bad = 0;
    for (size_t len = 0; len < n; len++)
        if (try_load(glb, len) == BN_OK) {
            if (!bad)
                fprintf(stderr, "%s: prefix of %zu bytes loaded\n", label, len);
            bad++;
        }
    CHECK_MSG(bad == 0, "%s: %zu prefixes loaded", label, bad);
    printf("%s: %zu prefixes refused\n", label, n);
}

static void corrupt(const char *label, const unsigned char *glb, size_t n, size_t from, size_t to, int rounds,
                    unsigned long long seed)
{
    bn_test_rng rng = {seed};
    unsigned char *m = malloc(n);
    int ok = 0;
    for (int k = 0; k < rounds; k++) {
        memcpy(m, glb, n);
        size_t at = from + (size_t)(bn_test_next(&rng) % (to - from));
        m[at] = (unsigned char)(bn_test_next(&rng) & 0xFF);
        ok += try_load(m, n) == BN_OK;
    }
    free(m);
    printf("%s: %d single-byte corruptions, %d loaded, %d refused\n", label, rounds, ok, rounds - ok);
}

int main(void)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/Box/glTF-Binary/Box.glb", SCENES);
    size_t n = 0;
    unsigned char *box = bn_test_read_file(path, &n);
    if (!box) {
        printf("truncation_glb: %s not found, skipped\n", path);
        return 77;
    }
    prefixes("Box.glb", box, n);
    const uint32_t jlen = rd32(box + 12);
    corrupt("Box.glb JSON", box, n, 20, 20 + jlen, 400, 0x9E3779B97F4A7C15ull);
    free(box);

    /* a GLB of our own: extension, accessors, Draco without fallback */
    snprintf(path, sizeof path, "%s/Box/glTF/Box.gltf", SCENES);
    bn_gltf_doc *doc = NULL;
    bn_error e = {0};
    CHECK_MSG(bn_gltf_load(path, NULL, &doc, &e) == BN_OK, "%s", e.msg);
    if (!doc)
        return bn_test_report("truncation_glb");
    float data[6] = {1, 2, 3, 4, 5, 6};
    bn_gltf_new_accessor na = {data, 2, 3, "extra"};
    const char *mats[1] = {"{\"ior\":[0.2,0.9,1.1]}"};
    bn_gltf_edit ed = {0};
    ed.root_extension_json = "{\"version\":\"1.0\",\"vpl\":{\"accessor\":3}}";
    ed.material_extension_json = mats;
    ed.new_accessors = &na;
    ed.new_accessor_count = 1;
    ed.draco = 1;
    char out[1100];
    mkdir(BN_TEST_TMP_DIR, 0777);
    snprintf(out, sizeof out, "%s/truncation_own.glb", BN_TEST_TMP_DIR);
    CHECK_MSG(bn_gltf_save(doc, &ed, out, &e) == BN_OK, "%s", e.msg);
    bn_gltf_free(doc);
    unsigned char *own = bn_test_read_file(out, &n);
    CHECK(own != NULL);
    if (own) {
        prefixes("own.glb", own, n);
        const uint32_t jl = rd32(own + 12);
        corrupt("own.glb JSON", own, n, 20, 20 + jl, 400, 0xD1B54A32D192ED03ull);
        /* the BIN chunk holds the Draco bitstream (and the new accessor) */
        if (20 + jl + 8 < n)
            corrupt("own.glb BIN", own, n, 20 + jl + 8, n, 200, 0x8CB92BA72F3D8DD7ull);
        free(own);
    }
    return bn_test_report("truncation_glb");
}
