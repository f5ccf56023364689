/* unit_metals.c: the measured-data CSV reader and the 16 metals. */
#include <stdlib.h>
#include <unistd.h>

#include "bn/bn_csv.h"
#include "bn/bn_metals.h"
#include "bn_test.h"

/* Parse `text` as a metal table; expect result `want` and, for errors, the
 * location "name:line:col" (or "name:line" when col is 0) in the message. */
static void expect(const char *text, bn_result want, int line, int col)
{
    bn_csv_table t;
    bn_error err = {0};
    bn_result r = bn_csv_parse(text, strlen(text), "t.csv", "wavelength_nm,n,k", &t, &err);
    if (r == BN_OK && want != BN_OK) {
        CHECK_MSG(0, "accepted bad table \"%s\"", text);
        bn_csv_free(&t);
        return;
    }
    CHECK_MSG(r == want, "\"%s\": result %s, expected %s (%s)", text, bn_result_string(r), bn_result_string(want), err.msg);
    if (want != BN_OK && line > 0) {
        char loc[64];
        if (col > 0)
            snprintf(loc, sizeof loc, "t.csv:%d:%d:", line, col);
        else
            snprintf(loc, sizeof loc, "t.csv:%d", line);
        CHECK_MSG(strstr(err.msg, loc) != NULL, "\"%s\": message \"%s\" lacks \"%s\"", text, err.msg, loc);
    }
    if (r == BN_OK)
        bn_csv_free(&t);
}

static void check_csv(void)
{
    expect("wavelength_nm,n,k\n400,1.5,3\n500,1.4,3.1\n", BN_OK, 0, 0);
    expect("wavelength_nm,n,k\r\n400,1.5,3\r\n\r\n# comment\n500,1.4,3.1", BN_OK, 0, 0);
    expect("wavelength_nm,n,k\n400, 1.5 , 3.987E-01\n", BN_OK, 0, 0);
    expect("", BN_ERR_PARSE, 1, 1);
    expect("wavelength,n,k\n400,1,1\n", BN_ERR_PARSE, 1, 1);
    expect("wavelength_nm,n,k\n400,1.5,3\n500,abc,3\n", BN_ERR_PARSE, 3, 5);
    expect("wavelength_nm,n,k\n400,1.5\n", BN_ERR_PARSE, 2, 8);
    expect("wavelength_nm,n,k\n400,1.5,3,4\n", BN_ERR_PARSE, 2, 10);
    expect("wavelength_nm,n,k\n400,1.5,nan\n", BN_ERR_PARSE, 2, 9);
    expect("wavelength_nm,n,k\n400,1.5,1e999\n", BN_ERR_PARSE, 2, 9);
    expect("wavelength_nm,n,k\n400,1.5,3e\n", BN_ERR_PARSE, 2, 9);
    expect("wavelength_nm,n,k\n400,,3\n", BN_ERR_PARSE, 2, 5);
}

static void check_metal_rules(void)
{
    /* Semantic rules of a metal table, through a temp file. */
    struct { const char *text; int line; } bad[] = {
        {"wavelength_nm,n,k\n400,1.5,3\n400,1.4,3\n", 3},
        {"wavelength_nm,n,k\n400,1.5,3\n390,1.4,3\n", 3},
        {"wavelength_nm,n,k\n400,0,3\n500,1.4,3\n", 2},
        {"wavelength_nm,n,k\n400,1.5,-1\n500,1.4,3\n", 2},
        {"wavelength_nm,n,k\n400,1.5,3\n", 0},
    };
    char path[] = "/tmp/bn-unit-metal-XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0)
        return;
    close(fd);
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        FILE *f = fopen(path, "w");
        fputs(bad[i].text, f);
        fclose(f);
        bn_metal m;
        bn_error err = {0};
        bn_result r = bn_metal_load(path, &m, &err);
        CHECK_MSG(r == BN_ERR_INVALID, "case %zu: %s (%s)", i, bn_result_string(r), err.msg);
        if (bad[i].line) {
            char loc[256];
            snprintf(loc, sizeof loc, "%s:%d", path, bad[i].line);
            CHECK_MSG(strstr(err.msg, loc) != NULL, "case %zu: \"%s\" lacks \"%s\"", i, err.msg, loc);
        }
        if (r == BN_OK)
            bn_metal_free(&m);
    }
    remove(path);
}

static void check_all_metals(void)
{
    bn_metal m[BN_METAL_COUNT];
    bn_error err;
    bn_result r = bn_metals_load_all(BN_TEST_DATA_DIR, m, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r != BN_OK)
        return;
    for (int i = 0; i < BN_METAL_COUNT; i++) {
        double n, k;
        /* every table covers the colorimetry's 360-830 nm */
        CHECK_MSG(bn_metal_nk(&m[i], 360.0, &n, &k) == BN_OK, "%s at 360 nm", m[i].info->symbol);
        CHECK_MSG(bn_metal_nk(&m[i], 830.0, &n, &k) == BN_OK, "%s at 830 nm", m[i].info->symbol);
    }
    /* Interpolation reproduces data/metals/rgb.csv (derived by linear
     * interpolation, printed to 6 significant digits). */
    struct { const char *sym; double wl, n, k; } rgb[] = {
        {"Ag", 630, 0.0569087, 4.25432}, {"Al", 532, 0.938777, 6.41954}, {"Au", 465, 1.33185, 1.86929},
        {"Cu", 630, 0.275269, 3.37255},  {"Pt", 532, 1.87672, 4.36952}, {"Zn", 465, 0.712789, 4.15982},
    };
    for (size_t i = 0; i < sizeof rgb / sizeof rgb[0]; i++) {
        double n, k;
        bn_metal_nk(&m[bn_metal_find(rgb[i].sym)], rgb[i].wl, &n, &k);
        CHECK_NEAR(n, rgb[i].n, 5e-6 * rgb[i].n + 1e-7);
        CHECK_NEAR(k, rgb[i].k, 5e-6 * rgb[i].k + 1e-7);
    }
    double n, k;
    CHECK(bn_metal_nk(&m[0], 1.0, &n, &k) == BN_ERR_INVALID);
    CHECK(bn_metal_find("Au") == 2 && bn_metal_find("Xx") == -1);
    bn_metals_free_all(m);

    CHECK(bn_metals_load_all("/nonexistent", m, &err) == BN_ERR_IO);
    CHECK(strstr(err.msg, "/nonexistent/metals/Ag.csv") != NULL);
}

int main(void)
{
    check_csv();
    check_metal_rules();
    check_all_metals();
    return bn_test_report("unit_metals");
}
