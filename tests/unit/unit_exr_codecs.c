/* unit_exr_codecs.c: bn_exr_read_rgb in every compression OpenEXR 3.1 writes
 * (NONE, RLE, ZIPS, ZIP, PIZ, PXR24, B44 and B44A with HALF channels
 * through the C core; DWAA, DWAB, and B44/B44A with FLOAT channels through
 * the C++ API, bn_exr_imf.cpp), HALF and FLOAT, scanline and tiled, at the
 * origin and at offset data windows. The fixtures are written at test time
 * with OpenEXR's C++ API (tests/lib/exr_fixture.cpp) into the test folder.
 * Also: errors name the file and the codec; truncated and corrupted DWA
 * files fail cleanly (file and memory readers); the pixel budget refuses a
 * DWA header that claims more than its bytes can hold, and a maximally
 * compressible (constant) DWA image still passes it; a NaN or infinity is
 * refused after the C++ decoder (B44 FLOAT) as after the C core; a baker probe chain
 * reads back bit for bit, and a chain in a lossy codec is refused as before.
 *
 * Tolerances (docs/ecosystem.md §6.1):
 *  - NONE, RLE, ZIPS, ZIP, PIZ: lossless: exact (HALF: the expected value is
 *    the input rounded to half by Imath, as the fixture writer stores it).
 *  - PXR24: HALF exact; FLOAT rounded to 24 bits (15 of 23 mantissa bits,
 *    to nearest): |error| <= |v| * 2^-16.
 *  - B44, B44A: FLOAT channels are stored raw: exact. HALF: per 4 x 4 block
 *    and channel, the largest value is kept and the others are stored as
 *    their distance to it in the ordered 16-bit half code, rounded to a
 *    multiple of 2^shift; shift is the smallest that makes the running
 *    differences fit in 6 bits, which holds at the latest once the block's
 *    code range R <= 30 * 2^shift. Each code is off by at most 2^(shift-1)
 *    for that shift (b44_tol).
 *  - DWAA, DWAB (level 45, the default): values go to a perceptual space
 *    y(x) = x^(1/2.2) (x <= 1), 1 + ln(x) / 2.2 (x > 1), then Y'CbCr (709),
 *    an 8 x 8 DCT whose coefficient k is quantised to within
 *    45e-5 * Q[k] / min Q (the JPEG luminance and chrominance tables). A
 *    pixel of an orthonormal DCT gets at most a quarter of each
 *    coefficient's error: Y' within sum(Q_L) / 10 * 45e-5 / 4 = 0.0415,
 *    Cb, Cr within sum(Q_C) / 17 * 45e-5 / 4 = 0.0364; B' = Y' + 1.8556 Cb
 *    is the worst channel: 0.109. DCT_ROUND (0.01) covers the half
 *    precision of the stored coefficients and of the output. Tolerance:
 *    |y(read) - y(written)| <= 0.119 (measured: 0.0104). That bound is loose
 *    enough to hide a one-pixel shift, a flip or swapped channels, so the read
 *    image must also be at least 3 times closer (RMS in y) to the written one
 *    than to each of those misplacements of it.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bn/bn_exr.h"
#include "bn_test.h"
#include "bn_test_io.h"
#include "exr_fixture.h"

enum { W = 100, H = 50 };

#define DWA_QUANT_BOUND 0.109
#define DCT_ROUND 0.01
#define DWA_TOL_Y (DWA_QUANT_BOUND + DCT_ROUND)

static char tmp_dir[1024];

/* A small sky: a vertical gradient with a per-channel tint, a texture of
 * periods 7 and 5 pixels (so that misplaced pixels show) and a sun of peak
 * 40 (HDR, inside HALF). */
static float sky_value(int x, int y, int c)
{
    double u = (x + 0.5) / W, v = (y + 0.5) / H;
    static const double tint[3] = {1.0, 0.7, 0.45};
    double base = (0.08 + 1.4 * (1.0 - v) * (1.0 - v)) * tint[c];
    const double two_pi = 6.283185307179586;
    double tex = 1.0 + 0.35 * sin(two_pi * x / 7.0) * sin(two_pi * y / 5.0 + c);
    double du = (u - 0.3) * W, dv = (v - 0.25) * H;
    double sun = 40.0 * exp(-(du * du + dv * dv) / (2.0 * 2.5 * 2.5)) * (c == 2 ? 0.8 : 1.0);
    return (float)(base * tex + sun);
}

static void fill_sky(float *px)
{
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            for (int c = 0; c < 3; c++)
                px[((size_t)y * W + (size_t)x) * 3 + (size_t)c] = sky_value(x, y, c);
}

/* The ordered 16-bit code B44 works in: a half's bits with the sign bit
 * flipped for positive values and all bits flipped for negative ones. */
static int half_code(float v)
{
    unsigned b = exr_fixture_half_bits(v);
    return (int)((b & 0x8000u) ? (~b & 0xffffu) : (b | 0x8000u));
}

/* B44's error bound in codes for channel c of the block holding (x, y)
 * (see the top); blocks at the right and bottom edges repeat the last
 * column and row. */
static int b44_tol(const float *px, int x, int y, int c)
{
    int bx = x / 4 * 4, by = y / 4 * 4, lo = 1 << 30, hi = -1;
    for (int j = by; j < by + 4; j++)
        for (int i = bx; i < bx + 4; i++) {
            int ii = i < W ? i : W - 1, jj = j < H ? j : H - 1;
            int t = half_code(px[((size_t)jj * W + (size_t)ii) * 3 + (size_t)c]);
            lo = t < lo ? t : lo;
            hi = t > hi ? t : hi;
        }
    int shift = 0;
    while (hi - lo > 30 * (1 << shift))
        shift++;
    return shift ? 1 << (shift - 1) : 0;
}

static double dwa_y(double x) { return x <= 1.0 ? pow(x, 1.0 / 2.2) : 1.0 + log(x) / 2.2; }

typedef struct codec_case {
    int comp, half, tiled, ox, oy;
} codec_case;

/* The written value of pixel (x, y), channel c, of the misplacement m of
 * the image: 0 none, 1..4 shifted by one pixel (left, right, up, down), 5
 * rows flipped, 6 channels rotated. */
static float placed(const float *px, int m, int x, int y, int c)
{
    static const int dx[5] = {0, -1, 1, 0, 0}, dy[5] = {0, 0, 0, -1, 1};
    if (m >= 1 && m <= 4) {
        x += dx[m];
        y += dy[m];
        x = x < 0 ? 0 : x >= W ? W - 1 : x;
        y = y < 0 ? 0 : y >= H ? H - 1 : y;
    } else if (m == 5) {
        y = H - 1 - y;
    } else if (m == 6) {
        c = (c + 1) % 3;
    }
    return px[((size_t)y * W + (size_t)x) * 3 + (size_t)c];
}

/* Write one case, read it back with bn_exr_read_rgb and compare. */
static void check_case(const codec_case *k, const float *px)
{
    const char *cname = exr_fixture_codec_name(k->comp);
    char path[1200], msg[256];
    snprintf(path, sizeof path, "%s/codec_%s_%s%s%s.exr", tmp_dir, cname, k->half ? "half" : "float",
             k->tiled ? "_tiled" : "", k->ox || k->oy ? "_offset" : "");
    if (exr_fixture_write(path, k->comp, k->half, k->tiled, k->ox, k->oy, W, H, px, msg, sizeof msg) != 0) {
        CHECK_MSG(0, "%s: cannot write the fixture: %s", path, msg);
        return;
    }
    bn_image_rgbf in;
    bn_error err = {0, ""};
    bn_result r = bn_exr_read_rgb(path, &in, &err);
    CHECK_MSG(r == BN_OK, "%s", err.msg);
    if (r != BN_OK)
        return;
    CHECK_MSG(in.width == W && in.height == H, "%s: %d x %d", path, in.width, in.height);
    if (in.width != W || in.height != H) {
        bn_image_rgbf_free(&in);
        return;
    }
    int lossy_dwa = k->comp == EXR_FIXTURE_DWAA || k->comp == EXR_FIXTURE_DWAB;
    int bad = 0;
    double max_abs = 0.0, max_rel = 0.0, max_dy = 0.0, max_codes = 0.0;
    double sq[7] = {0, 0, 0, 0, 0, 0, 0};
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            for (int c = 0; c < 3; c++) {
                size_t i = ((size_t)y * W + (size_t)x) * 3 + (size_t)c;
                float v = px[i], got = in.rgb[i];
                float want = k->half ? exr_fixture_to_half(v) : v;
                double d = fabs((double)got - (double)want);
                max_abs = d > max_abs ? d : max_abs;
                double rel = d / fabs((double)v);
                max_rel = rel > max_rel ? rel : max_rel;
                int ok;
                if (lossy_dwa) {
                    double dy = fabs(dwa_y(got) - dwa_y(v));
                    max_dy = dy > max_dy ? dy : max_dy;
                    ok = dy <= DWA_TOL_Y;
                    for (int m = 0; m < 7; m++) {
                        double e = dwa_y(got) - dwa_y(placed(px, m, x, y, c));
                        sq[m] += e * e;
                    }
                } else if ((k->comp == EXR_FIXTURE_B44 || k->comp == EXR_FIXTURE_B44A) && k->half) {
                    double dc = fabs((double)half_code(got) - (double)half_code(v));
                    max_codes = dc > max_codes ? dc : max_codes;
                    ok = dc <= b44_tol(px, x, y, c);
                } else if (k->comp == EXR_FIXTURE_PXR24 && !k->half) {
                    ok = d <= fabs((double)v) * 0x1p-16;
                } else {
                    ok = got == want;
                }
                bad += !ok;
            }
    CHECK_MSG(bad == 0, "%s: %d values outside the tolerance (max abs %g, rel %g, dy %g, codes %g)", path, bad,
              max_abs, max_rel, max_dy, max_codes);
    printf("%-5s %-5s %-6s %-6s: max abs error %.3g, max rel error %.3g", cname, k->half ? "HALF" : "FLOAT",
           k->tiled ? "tiled" : "scan", k->ox || k->oy ? "offset" : "origin", max_abs, max_rel);
    if (lossy_dwa) {
        double rms = sqrt(sq[0] / (3.0 * W * H));
        printf(", max |dy| %.4f (tolerance %.3f), rms dy %.4g", max_dy, DWA_TOL_Y, rms);
        for (int m = 1; m < 7; m++) {
            double alt = sqrt(sq[m] / (3.0 * W * H));
            CHECK_MSG(alt >= 3.0 * rms, "%s: the read image is as close to misplacement %d (rms %g) as to the "
                      "written one (rms %g)", path, m, alt, rms);
        }
    }
    if (max_codes > 0)
        printf(", max B44 code error %.0f", max_codes);
    printf("\n");
    bn_image_rgbf_free(&in);
}

static void check_codecs(const float *px)
{
    for (int comp = 0; comp < EXR_FIXTURE_CODECS; comp++)
        for (int half = 1; half >= 0; half--) {
            codec_case k = {comp, half, 0, 0, 0};
            check_case(&k, px);
        }
    /* tiled files through both decoders, and windows off the origin */
    static const codec_case extra[] = {
        {EXR_FIXTURE_ZIP, 0, 1, 0, 0},  {EXR_FIXTURE_B44, 1, 1, 0, 0},   {EXR_FIXTURE_DWAB, 1, 1, 0, 0},
        {EXR_FIXTURE_DWAA, 0, 1, 0, 0}, {EXR_FIXTURE_PIZ, 1, 0, -3, 5}, {EXR_FIXTURE_DWAA, 1, 0, -3, 5},
        {EXR_FIXTURE_DWAB, 0, 1, 7, -2},
    };
    for (size_t i = 0; i < sizeof extra / sizeof extra[0]; i++)
        check_case(&extra[i], px);
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = len > 0 ? malloc((size_t)len) : NULL;
    if (buf && fread(buf, 1, (size_t)len, f) != (size_t)len) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    *n = buf ? (size_t)len : 0;
    return buf;
}

static int write_bytes(const char *path, const unsigned char *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    int ok = fwrite(p, 1, n, f) == n;
    return fclose(f) == 0 && ok;
}

/* Offset of the dataWindow attribute's value (4 int32) in a header, or 0. */
static size_t find_data_window(const unsigned char *buf, size_t n)
{
    static const char key[] = "dataWindow\0box2i\0\x10\0\0\0";
    for (size_t i = 0; i + sizeof key - 1 + 16 <= n; i++)
        if (memcmp(buf + i, key, sizeof key - 1) == 0)
            return i + sizeof key - 1;
    return 0;
}

/* Truncated, corrupted and over-claiming DWA files: errors name the file
 * and the codec; never a crash (ASan, UBSan in this build). */
static void check_dwa_failures(void)
{
    char path[1200], msg[256];
    bn_error err = {0, ""};
    bn_image_rgbf in;
    for (int comp = EXR_FIXTURE_DWAA; comp <= EXR_FIXTURE_DWAB; comp++) {
        const char *cname = exr_fixture_codec_name(comp);
        snprintf(path, sizeof path, "%s/codec_%s_half.exr", tmp_dir, cname);
        size_t n = 0;
        unsigned char *buf = slurp(path, &n);
        CHECK_MSG(buf != NULL, "%s: cannot read", path);
        if (!buf)
            continue;
        /* a truncated file on disk: the message names the file and the codec */
        char cut[1200], want[64];
        snprintf(cut, sizeof cut, "%s/codec_%s_truncated.exr", tmp_dir, cname);
        CHECK(write_bytes(cut, buf, n - n / 4));
        CHECK(bn_exr_read_rgb(cut, &in, &err) == BN_ERR_PARSE);
        snprintf(want, sizeof want, "%s compression: ", cname);
        CHECK_MSG(strstr(err.msg, cut) == err.msg && strstr(err.msg, want) != NULL, "%s", err.msg);
        CHECK(in.rgb == NULL && in.width == 0);
        printf("truncated %s: %s\n", cname, err.msg);
        /* every truncation length in steps, through the memory reader */
        int ok = 0, failed = 0;
        for (size_t len = 0; len < n; len += len < 400 ? 7 : 61) {
            bn_result r = bn_exr_read_rgb_mem(buf, len, "cut", &in, &err);
            if (r == BN_OK) {
                ok++;
                bn_image_rgbf_free(&in);
            } else {
                failed++;
                CHECK_MSG(strncmp(err.msg, "cut: ", 5) == 0, "%s", err.msg);
                CHECK(in.rgb == NULL);
            }
        }
        CHECK_MSG(ok == 0, "%s: %d truncated files read as complete", cname, ok);
        /* corruptions: bytes of the pixel data flipped, seeded */
        size_t data0 = find_data_window(buf, n) + 16;
        unsigned char *bad = malloc(n);
        uint32_t seed = 12345u + (uint32_t)comp;
        int decoded = 0, refused = 0;
        for (int trial = 0; bad && trial < 150; trial++) {
            memcpy(bad, buf, n);
            for (int f = 0; f < 1 + trial % 4; f++) {
                seed = seed * 1664525u + 1013904223u;
                size_t at = data0 + (seed >> 8) % (n - data0);
                bad[at] ^= (unsigned char)(1u + (seed & 0xfe));
            }
            bn_result r = bn_exr_read_rgb_mem(bad, n, "corrupt", &in, &err);
            if (r == BN_OK) {
                decoded++;
                bn_image_rgbf_free(&in);
            } else {
                refused++;
                CHECK_MSG(strncmp(err.msg, "corrupt: ", 9) == 0, "%s", err.msg);
            }
        }
        printf("%s corruptions: %d decoded, %d refused\n", cname, decoded, refused);
        /* a header that claims 16384 x 16384 pixels (1.5 GiB of HALF RGB) in
         * a few KiB: refused before any pixel memory is allocated */
        size_t dwo = find_data_window(buf, n);
        CHECK(dwo > 0 && n < 12 * 1024);
        if (bad && dwo) {
            memcpy(bad, buf, n);
            int32_t box[4] = {0, 0, 16383, 16383};
            memcpy(bad + dwo, box, sizeof box);
            CHECK(bn_exr_read_rgb_mem(bad, n, "huge", &in, &err) == BN_ERR_PARSE);
            CHECK_MSG(strstr(err.msg, want) != NULL, "%s", err.msg);
            printf("huge %s: %s\n", cname, err.msg);
        }
        free(bad);
        free(buf);
    }
    /* a constant image, the most a DWA file can compress, is not refused by
     * that budget (FLOAT declares 12 bytes a pixel) */
    enum { CW = 1024, CH = 512 };
    float *flat = malloc((size_t)CW * CH * 3 * sizeof(float));
    for (size_t i = 0; flat && i < (size_t)CW * CH * 3; i++)
        flat[i] = 0.75f;
    for (int comp = EXR_FIXTURE_DWAA; flat && comp <= EXR_FIXTURE_DWAB; comp++) {
        const char *cname = exr_fixture_codec_name(comp);
        snprintf(path, sizeof path, "%s/codec_%s_flat.exr", tmp_dir, cname);
        CHECK(exr_fixture_write(path, comp, 0, 0, 0, 0, CW, CH, flat, msg, sizeof msg) == 0);
        struct stat st;
        CHECK(stat(path, &st) == 0);
        bn_result r = bn_exr_read_rgb(path, &in, &err);
        CHECK_MSG(r == BN_OK, "%s", err.msg);
        if (r == BN_OK)
            CHECK(in.rgb[12345] == 0.75f);
        printf("%s constant %d x %d FLOAT: %lld bytes, ratio %.0f:1\n", cname, CW, CH, (long long)st.st_size,
               (double)CW * CH * 12 / (double)st.st_size);
        bn_image_rgbf_free(&in);
    }
    free(flat);
}

/* Non-finite values are refused after the C++ decoder as after the C core:
 * B44 stores FLOAT raw, so a NaN and an infinity survive it (DWA maps them
 * to 0). */
static void check_non_finite(const float *px)
{
    float *v = malloc((size_t)W * H * 3 * sizeof(float));
    if (!v)
        return;
    char path[1200], msg[256];
    static const int comps[2] = {EXR_FIXTURE_B44, EXR_FIXTURE_ZIP};
    for (int k = 0; k < 2; k++) {
        for (int bad = 0; bad < 2; bad++) {
            memcpy(v, px, (size_t)W * H * 3 * sizeof(float));
            v[((size_t)7 * W + 12) * 3 + 1] = bad ? INFINITY : NAN; /* row 7, column 12, channel G */
            const char *cname = exr_fixture_codec_name(comps[k]);
            snprintf(path, sizeof path, "%s/codec_%s_%s.exr", tmp_dir, cname, bad ? "inf" : "nan");
            CHECK(exr_fixture_write(path, comps[k], 0, 0, 0, 0, W, H, v, msg, sizeof msg) == 0);
            bn_image_rgbf in;
            bn_error err = {0, ""};
            CHECK(bn_exr_read_rgb(path, &in, &err) == BN_ERR_INVALID);
            char want[96];
            snprintf(want, sizeof want, "%s compression, row 7, column 12, channel G: value", cname);
            CHECK_MSG(strstr(err.msg, want) != NULL && strstr(err.msg, "is not finite") != NULL, "%s", err.msg);
            CHECK(in.rgb == NULL);
        }
    }
    free(v);
}

/* A probe chain written by the baker keeps the C core path: the same values
 * as before (the writer's ZIP), and a chain in a lossy codec is refused as
 * before (chains are lossless). */
static void check_chain_unchanged(const float *px)
{
    bn_cube_chain c;
    bn_error err = {0, ""};
    CHECK(bn_cube_chain_alloc(&c, 8, 4, 1, &err) == BN_OK);
    for (int l = 0; l < c.levels; l++) {
        size_t n = 6 * (size_t)c.level[l].size * (size_t)c.level[l].size;
        for (size_t i = 0; i < n; i++) {
            for (int k = 0; k < 3; k++)
                c.level[l].rgb[i * 3 + (size_t)k] = px[(i * 3 + (size_t)k) % ((size_t)W * H * 3)];
            c.level[l].distance[i] = 1.0f + (float)i;
        }
    }
    char path[1200];
    snprintf(path, sizeof path, "%s/codec_chain.exr", tmp_dir);
    bn_exr_write_options o = {BN_EXR_PIXEL_FLOAT, BN_EXR_PIXEL_FLOAT, "radiance"};
    CHECK_MSG(bn_exr_write_cube_chain(path, &c, &o, &err) == BN_OK, "%s", err.msg);
    bn_cube_chain in;
    bn_exr_read_info info;
    CHECK_MSG(bn_exr_read_cube_chain(path, &in, &info, &err) == BN_OK, "%s", err.msg);
    int same = in.levels == c.levels;
    for (int l = 0; same && l < c.levels; l++) {
        size_t n = 6 * (size_t)c.level[l].size * (size_t)c.level[l].size;
        same = memcmp(in.level[l].rgb, c.level[l].rgb, n * 3 * sizeof(float)) == 0 &&
               memcmp(in.level[l].distance, c.level[l].distance, n * sizeof(float)) == 0;
    }
    CHECK_MSG(same, "the chain does not read back bit for bit");
    bn_cube_chain_free(&in);
    /* the same chain with level0's compression attribute set to DWAB: still
     * refused by the chain reader (chains are lossless), naming the codec */
    size_t n = 0;
    unsigned char *buf = slurp(path, &n);
    static const char key[] = "compression\0compression\0\x01\0\0\0";
    int patched = 0;
    for (size_t i = 0; buf && !patched && i + sizeof key <= n; i++)
        if (memcmp(buf + i, key, sizeof key - 1) == 0 && buf[i + sizeof key - 1] == 3) {
            buf[i + sizeof key - 1] = 9;
            patched = 1;
        }
    CHECK(patched);
    CHECK(bn_exr_read_cube_chain_mem(buf, n, "chain", &in, NULL, &err) == BN_ERR_INVALID);
    CHECK_MSG(strstr(err.msg, "chain: level0: DWAB compression; a cube chain is lossless") != NULL, "%s", err.msg);
    free(buf);
    bn_cube_chain_free(&c);
}

int main(void)
{
    snprintf(tmp_dir, sizeof tmp_dir, "%s/exr_codecs", BN_TEST_TMP_DIR);
    mkdir(BN_TEST_TMP_DIR, 0755);
    mkdir(tmp_dir, 0755);
    float *px = malloc((size_t)W * H * 3 * sizeof(float));
    if (!px)
        return 1;
    fill_sky(px);
    check_codecs(px);
    check_dwa_failures();
    check_non_finite(px);
    check_chain_unchanged(px);
    free(px);
    return bn_test_report("unit_exr_codecs");
}
