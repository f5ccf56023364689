/* test_validator.c: one minimal failing fixture per diagnostic id
 * (tests/validator/, made by make_fixtures.py): the validator reports exactly
 * the listed (code, pointer) pairs for each file, never asserting message
 * text; good files (the good_* fixtures, the project's shared scenes, the
 * spec's examples) have zero diagnostics. Every id of bn_diag.h has a fixture. */
#include <dirent.h>
#include <stdlib.h>

#include "bn/bn_validate.h"
#include "bn_test.h"

#define FIXTURES BN_TEST_SOURCE_DIR "/validator"

typedef struct expect {
    char file[128], code[64], pointer[256];
} expect;

static expect rows[256];
static int nrows;

static void load_expected(const char *dir)
{
    nrows = 0;
    char path[512];
    snprintf(path, sizeof path, "%s/expected.txt", dir);
    FILE *f = fopen(path, "r");
    CHECK(f != NULL);
    if (!f)
        return;
    char line[600];
    while (fgets(line, sizeof line, f) && nrows < 256) {
        if (line[0] == '#' || line[0] == '\n')
            continue;
        expect *e = &rows[nrows];
        if (sscanf(line, "%127s %63s %255s", e->file, e->code, e->pointer) == 3) {
            if (strcmp(e->pointer, "-") == 0)
                e->pointer[0] = '\0';
            nrows++;
        }
    }
    fclose(f);
}

static void check_fixture(const char *dir, const char *file)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    bn_validate_report r;
    CHECK(bn_validate_file(path, NULL, &r) == BN_OK);
    /* every expected pair is reported ... */
    int want = 0;
    for (int i = 0; i < nrows; i++) {
        if (strcmp(rows[i].file, file) != 0)
            continue;
        want++;
        int found = 0;
        for (size_t k = 0; k < r.count; k++)
            if (strcmp(bn_diag_code(r.issues[k].id), rows[i].code) == 0 && strcmp(r.issues[k].pointer, rows[i].pointer) == 0)
                found = 1;
        CHECK_MSG(found, "%s: expected %s at \"%s\"", file, rows[i].code, rows[i].pointer);
    }
    /* ... and nothing else */
    for (size_t k = 0; k < r.count; k++) {
        int listed = 0;
        for (int i = 0; i < nrows; i++)
            if (strcmp(rows[i].file, file) == 0 && strcmp(bn_diag_code(r.issues[k].id), rows[i].code) == 0 &&
                strcmp(r.issues[k].pointer, rows[i].pointer) == 0)
                listed = 1;
        CHECK_MSG(listed, "%s: unexpected %s at \"%s\": %s", file, bn_diag_code(r.issues[k].id), r.issues[k].pointer,
                  r.issues[k].message);
    }
    CHECK(r.total == r.count);
    if (want == 0)
        CHECK_MSG(r.count == 0, "%s: a good file with %zu diagnostics", file, r.count);
    bn_validate_report_free(&r);
}

static void check_every_id_has_a_fixture(void)
{
    for (int id = 1; id < BN_DIAG_COUNT; id++) {
        int found = 0;
        for (int i = 0; i < nrows; i++)
            if (strcmp(rows[i].code, bn_diag_code((bn_diag_id)id)) == 0)
                found = 1;
        CHECK_MSG(found, "no fixture for %s", bn_diag_code((bn_diag_id)id));
    }
}

/* Good corpora: every .gltf/.glb under dir (one level of subfolders). */
static int check_good_dir(const char *dir, int depth)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        size_t l = strlen(e->d_name);
        int is_asset = (l > 5 && strcmp(e->d_name + l - 5, ".gltf") == 0) || (l > 4 && strcmp(e->d_name + l - 4, ".glb") == 0);
        if (is_asset) {
            bn_validate_report r;
            bn_validate_file(path, NULL, &r);
            CHECK_MSG(r.count == 0, "%s: %zu diagnostics, first %s %s %s", path, r.count,
                      r.count ? bn_diag_code(r.issues[0].id) : "", r.count ? r.issues[0].pointer : "",
                      r.count ? r.issues[0].message : "");
            bn_validate_report_free(&r);
            n++;
        } else if (depth > 0) {
            n += check_good_dir(path, depth - 1);
        }
    }
    closedir(d);
    return n;
}

static void check_max_issues_and_json(void)
{
    bn_validate_options opt = {1, 0, 0, 0};
    bn_validate_report r;
    bn_validate_file(FIXTURES "/NODE_PROBE_NO_MESH.gltf", &opt, &r);
    CHECK(r.count == 1 && r.total == 1 && !r.truncated);
    bn_validate_report_free(&r);
    /* two planted issues, one kept */
    bn_validate_file(FIXTURES "/FRESNEL_INCONSISTENT.gltf", &opt, &r);
    CHECK(r.count <= 1);
    char *json;
    bn_error err;
    CHECK(bn_validate_report_json(&r, "x.gltf", &json, &err) == BN_OK);
    CHECK(strstr(json, "\"numErrors\"") && strstr(json, "\"messages\"") && strstr(json, "\"truncated\""));
    free(json);
    bn_validate_report_free(&r);
}

/* Every prefix of a valid GLB is rejected with an error, never a crash
 * (this runs under ASan + UBSan in make test); every prefix of the JSON
 * form that is not the whole document (up to trailing white space) too. */
static void check_truncation(void)
{
    const char *files[2] = {FIXTURES "/good_base.glb", FIXTURES "/good_base.gltf"};
    for (int f = 0; f < 2; f++) {
        FILE *fp = fopen(files[f], "rb");
        CHECK(fp != NULL);
        if (!fp)
            continue;
        static unsigned char buf[1 << 16];
        size_t n = fread(buf, 1, sizeof buf, fp);
        fclose(fp);
        size_t end = n;
        while (f == 1 && end > 0 && (buf[end - 1] == '\n' || buf[end - 1] == ' '))
            end--;
        int missed = 0;
        for (size_t len = 0; len < end; len++) {
            unsigned char *copy = malloc(len ? len : 1); /* exact size, so ASan sees every overread */
            memcpy(copy, buf, len);
            bn_validate_report r;
            bn_validate_memory(copy, len, "prefix", FIXTURES, NULL, &r);
            if (r.num[BN_SEV_ERROR] == 0 && missed++ < 5)
                fprintf(stderr, "%s: prefix of %zu bytes accepted\n", files[f], len);
            bn_validate_report_free(&r);
            free(copy);
        }
        CHECK_MSG(missed == 0, "%s: %d prefixes accepted", files[f], missed);
    }
}

/* Every asset in dir reports exactly what dir/expected.txt lists. */
static int check_listed_dir(const char *dir)
{
    load_expected(dir);
    DIR *d = opendir(dir);
    int files = 0;
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL) {
        size_t l = strlen(e->d_name);
        if ((l > 5 && strcmp(e->d_name + l - 5, ".gltf") == 0) || (l > 4 && strcmp(e->d_name + l - 4, ".glb") == 0)) {
            check_fixture(dir, e->d_name);
            files++;
        }
    }
    if (d)
        closedir(d);
    return files;
}

/* Inputs the fuzzer found crashing (tests/fuzz/regressions/validate/): each
 * must now validate without a crash or sanitizer report (any outcome). */
static int check_regressions(void)
{
    const char *dir = BN_TEST_SOURCE_DIR "/fuzz/regressions/validate";
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        bn_validate_report r;
        CHECK(bn_validate_file(path, NULL, &r) == BN_OK);
        bn_validate_report_free(&r);
        n++;
    }
    if (d)
        closedir(d);
    return n;
}

int main(void)
{
    printf("fuzz regressions: %d\n", check_regressions());
    int files = check_listed_dir(FIXTURES);
    CHECK(nrows > 40);
    check_every_id_has_a_fixture();
    printf("validator fixtures: %d files\n", files);
    check_max_issues_and_json();
    check_truncation();
    int shared = check_good_dir(BN_SHARED_DATA_DIR "/scenes", 2);
    printf("shared scenes validated: %d\n", shared);
    int examples = check_listed_dir(BN_TEST_SOURCE_DIR "/../spec/BURNISH_metals/examples");
    CHECK(examples >= 4);
    printf("spec examples validated: %d\n", examples);
    return bn_test_report("test_validator");
}
