/* unit_fuzz_regressions.c: the bodies of the fuzz targets fuzz_load and
 * fuzz_options (tests/fuzz/) in `make test`, under the sanitizers:
 *  - every input of tests/fuzz/regressions/load/ and regressions/options/
 *    (inputs the fuzzers once failed on) runs through its target's body
 *    without a crash, a sanitizer report or a broken oracle (abort);
 *  - hand-made inputs with known outcomes, so that the bodies are seen to do
 *    what they say (a document that loads is loaded and read; a command
 *    line that parses is accepted by exactly the commands that take it;
 *    a parse does not depend on the one before it);
 *  - the GLB repair of the fuzz_load mutator on a GLB with wrong lengths. */
#include <dirent.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bn_test.h"
#include "bn_test_io.h"
#include "cli.h"
#include "fuzz_targets.h"

typedef int (*body_fn)(const uint8_t *data, size_t size);

/* Each file of regressions/<target>/ through body, from an allocation of
 * exactly its size (a read past the input is caught). Returns the count. */
static void run_one(void *user, const char *name, const unsigned char *bytes, size_t len)
{
    (void)name;
    (*(body_fn *)user)(bytes, len);
}

static int run_folder(const char *target, body_fn body)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/fuzz/regressions/%s", BN_TEST_SOURCE_DIR, target);
    int unreadable = 0;
    int files = bn_test_for_each_file(dir, run_one, &body, &unreadable);
    if (files < 0) {
        printf("%s: no regression folder %s\n", target, dir);
        return 0;
    }
    CHECK_MSG(unreadable == 0, "%s: %d regression inputs cannot be read", dir, unreadable);
    printf("%s: %d regression inputs\n", target, files);
    return files;
}

/* One triangle, indexed, its buffer a data: URI (36 bytes of positions, 6 of
 * indices, 2 of padding); a skinned and an instanced node on it. */
static const char triangle[] =
    "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"EXT_mesh_gpu_instancing\"],"
    "\"buffers\":[{\"byteLength\":44,\"uri\":\"data:application/octet-stream;base64,"
    "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA=\"}],"
    "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6}],"
    "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
    "\"min\":[0,0,0],\"max\":[1,1,0]},{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"},"
    "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
    "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
    "\"nodes\":[{\"mesh\":0,\"children\":[1]},{\"mesh\":0,\"translation\":[1,2,3],"
    "\"extensions\":{\"EXT_mesh_gpu_instancing\":{\"attributes\":{\"TRANSLATION\":2}}}}],"
    "\"scenes\":[{\"nodes\":[0]}],\"scene\":0}";

static void check_load_body(void)
{
    size_t n = strlen(triangle);
    uint8_t *b = malloc(n);
    memcpy(b, triangle, n);
    CHECK_MSG(bn_fuzz_load_one(b, n) == 1, "the triangle document must load");
    /* truncated: refused with a message (the body aborts on a message-less failure) */
    CHECK(bn_fuzz_load_one(b, n / 2) == 0);
    free(b);
    static const uint8_t junk[] = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 0xff, 0xff, 0xff, 0xff};
    CHECK(bn_fuzz_load_one(junk, sizeof junk) == 0);
    CHECK(bn_fuzz_load_one(junk, 0) == 0);
}

static uint32_t rd32(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }

static void check_glb_repair(void)
{
    /* header (12) + JSON chunk header (8) + 8 bytes + BIN chunk header (8) + 4 bytes = 40 */
    uint8_t g[40];
    memset(g, ' ', sizeof g);
    memcpy(g, "glTF\x02\x00\x00\x00\x00\x10\x00\x00", 12);         /* total 4096: wrong */
    memcpy(g + 12, "\x08\x00\x00\x00JSON{\"a\":1}  ", 16);           /* JSON chunk, 8 bytes */
    memcpy(g + 28, "\xff\x00\x00\x00" "BIN\x00" "abcd", 12);          /* BIN chunk of 255: too long */
    CHECK(bn_fuzz_glb_repair(g, sizeof g) == sizeof g);
    CHECK(rd32(g + 8) == sizeof g);
    CHECK(rd32(g + 12) == 8);
    CHECK(rd32(g + 28) == 4); /* clipped to the 4 bytes there are */
    uint8_t t[] = "{\"asset\":1}";
    CHECK(bn_fuzz_glb_repair(t, sizeof t - 1) == sizeof t - 1);
    CHECK(memcmp(t, "{\"asset\":1}", sizeof t) == 0); /* not a GLB: untouched */
    CHECK(bn_fuzz_load_one(g, sizeof g) == 0);       /* a repaired container, still no glTF in it */
}

/* The commands print their help and errors: to /dev/null while parsing. */
static int quiet_begin(int saved[2])
{
    fflush(stdout);
    fflush(stderr);
    int null = open("/dev/null", O_WRONLY);
    saved[0] = dup(1);
    saved[1] = dup(2);
    if (null < 0 || saved[0] < 0 || saved[1] < 0)
        return 0;
    dup2(null, 1);
    dup2(null, 2);
    close(null);
    return 1;
}

static void quiet_end(const int saved[2])
{
    fflush(stdout);
    fflush(stderr);
    if (saved[0] >= 0) {
        dup2(saved[0], 1);
        close(saved[0]);
    }
    if (saved[1] >= 0) {
        dup2(saved[1], 2);
        close(saved[1]);
    }
}

static int options_body(const uint8_t *data, size_t n)
{
    int saved[2];
    quiet_begin(saved);
    int r = bn_fuzz_options_one(data, n);
    quiet_end(saved);
    return r;
}

static int options(const char *args, size_t n) { return options_body((const uint8_t *)args, n); }

static void check_options_body(void)
{
    /* bake, render and reference take one asset and -o; view takes no -o,
     * validate no -o, metals no operand, bench no study "a.gltf" */
    static const char op[] = "a.gltf\0-o\0b.png";
    CHECK_MSG(options(op, sizeof op - 1) == 3, "%d", options(op, sizeof op - 1));
    /* every command and bench take --help */
    CHECK(options("--help", 6) == 7);
    CHECK(options(op, sizeof op - 1) == 3);
    /* "render -hq" returns at -h inside a cluster of short options; the parse
     * after it must start afresh: glibc keeps its place in the old argv (the
     * "q") when optind is reset to 1 rather than 0, and `metals` would then
     * see an unknown -q */
    char a0[] = "render", a1[] = "-hq", b0[] = "metals";
    char *av[] = {a0, a1, NULL}, *bv[] = {b0, NULL};
    int saved[2];
    quiet_begin(saved);
    bn_cli_parse_only = 1;
    int rc_render = bn_cmd_render(2, av);
    int rc_metals = bn_cmd_metals(1, bv);
    quiet_end(saved);
    CHECK(rc_render == BN_EXIT_OK);
    CHECK_MSG(rc_metals == BN_EXIT_OK, "metals after render -hq: exit %d", rc_metals);
    static const char big[] = "a.gltf\0-o\0b.png\0--size\00016385x16";
    CHECK(options(big, sizeof big - 1) == 0); /* bake has no --size; render and reference refuse 16385 */
    static const char sz2[] = "a.gltf\0-o\0b.png\0--size\00064x32";
    CHECK(options(sz2, sizeof sz2 - 1) == 2); /* render and reference */
    CHECK(options("", 0) == 2); /* an empty argument: validate and view take it as a file name */
}

int main(void)
{
    run_folder("load", bn_fuzz_load_one);
    run_folder("options", options_body);
    check_load_body();
    check_glb_repair();
    check_options_body();
    return bn_test_report("unit_fuzz_regressions");
}
