/* unit_exr.c: OpenEXR I/O (bn_exr.h): cube chain round trips in HALF and
 * FLOAT, the on-disk layout read back with the raw OpenEXR API, refusals at
 * write time (sizes, HALF range, NaN, unwritable targets) with nothing left
 * behind, rejection of malformed files (NaN, missing channel, wrong part
 * name, wrong size), a truncation sweep and random corruptions through the
 * memory reader, the fuzz regression inputs, and RGB images (the shared
 * lat-long skies, UINT and offset data windows, write/read round trips).
 *
 * Tolerances:
 *  - FLOAT round trips are exact (float in, float out, lossless ZIP).
 *  - HALF round trips: OpenEXR rounds float to half to nearest, so the error
 *    of a normal half is at most half an ulp, |v| * 2^-11 (10 stored mantissa
 *    bits), and below 2^-14 (subnormals) at most half the subnormal step,
 *    2^-25; HALF_TOL(v) is the sum of both bounds.
 */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <openexr.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bn/bn_exr.h"
#include "bn_test.h"
#include "bn_test_io.h"

#define HALF_TOL(v) (fabs((double)(v)) * 0x1p-11 + 0x1p-25)

static char tmp_dir[1024];

static void path_in_tmp(char *out, size_t cap, const char *name) { snprintf(out, cap, "%s/%s", tmp_dir, name); }

static int file_exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

/* Number of entries of dir whose name contains "tmp-" (bn_atomic temp files). */
static int count_temp_files(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL)
        if (strstr(e->d_name, ".tmp-"))
            n++;
    closedir(d);
    return n;
}

/* Distinct values per texel and level. idx is the texel's element index
 * (f * s + j) * s + i. Values of neighbouring texels differ by >= 0.5, far
 * more than twice the HALF tolerance, so a misplaced texel cannot pass. */
static float val_rgb(int level, size_t idx, int c)
{
    switch (c) {
    case 0: return (float)idx + 400.0f * (float)level + 1.3f;
    case 1: return -0.5f * (float)(idx + 1) - 0.1f * (float)level;
    default: return 100.0f + 3.0f * (float)idx + 0.7f + (float)level;
    }
}
static float val_dist(int level, size_t idx) { return 0.5f + 2.5f * (float)idx + 0.01f * (float)level; }

static void fill_chain(bn_cube_chain *c)
{
    for (int l = 0; l < c->levels; l++) {
        bn_cube_level *lv = &c->level[l];
        size_t n = (size_t)6 * (size_t)lv->size * (size_t)lv->size;
        for (size_t t = 0; t < n; t++) {
            for (int k = 0; k < 3; k++)
                lv->rgb[t * 3 + (size_t)k] = val_rgb(l, t, k);
            if (lv->distance)
                lv->distance[t] = val_dist(l, t);
        }
    }
}

/* Compare a read chain with fill_chain's values; half_rgb/half_dist select
 * the tolerance. Returns the number of mismatches (reported, first few). */
static int compare_chain(const bn_cube_chain *c, int half_rgb, int half_dist)
{
    int bad = 0;
    for (int l = 0; l < c->levels; l++) {
        const bn_cube_level *lv = &c->level[l];
        int s = lv->size;
        for (int f = 0; f < 6; f++)
            for (int j = 0; j < s; j++)
                for (int i = 0; i < s; i++) {
                    size_t t = ((size_t)f * (size_t)s + (size_t)j) * (size_t)s + (size_t)i;
                    for (int k = 0; k < 4; k++) {
                        if (k == 3 && !lv->distance)
                            continue;
                        double want = k < 3 ? val_rgb(l, t, k) : val_dist(l, t);
                        double got = k < 3 ? lv->rgb[t * 3 + (size_t)k] : lv->distance[t];
                        int half = k < 3 ? half_rgb : half_dist;
                        double tol = half ? HALF_TOL(want) : 0.0;
                        if (!(fabs(got - want) <= tol)) {
                            if (bad++ < 5)
                                fprintf(stderr, "level %d face %d row %d col %d comp %d: got %.9g want %.9g\n", l, f,
                                        j, i, k, got, want);
                        }
                    }
                }
    }
    return bad;
}

/* ------------------------------------------------------------------------ */
/* Raw OpenEXR access for layout checks and for writing malformed files. */

static void quiet(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt;
    (void)code;
    (void)msg;
}

static exr_context_initializer_t quiet_init(void)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = quiet;
    return init;
}

static int attr_str_eq(exr_const_context_t ctx, int part, const char *name, const char *want)
{
    int32_t len = 0;
    const char *s = NULL;
    if (exr_attr_get_string(ctx, part, name, &len, &s) != EXR_ERR_SUCCESS || !s)
        return 0;
    return (size_t)len == strlen(want) && memcmp(s, want, (size_t)len) == 0;
}

/* The file holds what bn_exr.h specifies. */
static void check_layout(const char *path, int size0, int levels, int with_distance, exr_pixel_type_t rgb_t,
                         exr_pixel_type_t dist_t, const char *chain)
{
    exr_context_initializer_t init = quiet_init();
    exr_context_t ctx = NULL;
    CHECK(exr_start_read(&ctx, path, &init) == EXR_ERR_SUCCESS);
    if (!ctx)
        return;
    int n = 0;
    CHECK(exr_get_count(ctx, &n) == EXR_ERR_SUCCESS);
    CHECK_MSG(n == levels, "%d parts, expected %d", n, levels);
    for (int p = 0; p < n && p < levels; p++) {
        char want[16];
        snprintf(want, sizeof want, "level%d", p);
        const char *name = NULL;
        CHECK(exr_get_name(ctx, p, &name) == EXR_ERR_SUCCESS);
        CHECK_MSG(name && strcmp(name, want) == 0, "part %d named %s", p, name ? name : "(null)");
        exr_storage_t st;
        CHECK(exr_get_storage(ctx, p, &st) == EXR_ERR_SUCCESS && st == EXR_STORAGE_SCANLINE);
        exr_compression_t comp;
        CHECK(exr_get_compression(ctx, p, &comp) == EXR_ERR_SUCCESS && comp == EXR_COMPRESSION_ZIP);
        exr_attr_box2i_t dw;
        CHECK(exr_get_data_window(ctx, p, &dw) == EXR_ERR_SUCCESS);
        int s = size0 >> p;
        if (s < 1)
            s = 1;
        CHECK(dw.min.x == 0 && dw.min.y == 0 && dw.max.x == s - 1 && dw.max.y == 6 * s - 1);
        /* displayWindow is shared by all parts of a multi-part file: level 0's */
        exr_attr_box2i_t disp;
        CHECK(exr_get_display_window(ctx, p, &disp) == EXR_ERR_SUCCESS);
        CHECK(disp.min.x == 0 && disp.min.y == 0 && disp.max.x == size0 - 1 && disp.max.y == 6 * size0 - 1);
        const exr_attr_chlist_t *cl = NULL;
        CHECK(exr_get_channels(ctx, p, &cl) == EXR_ERR_SUCCESS && cl);
        if (cl) {
            /* Channels come back sorted by name: B, G, R, distance. */
            static const char *const names[4] = {"B", "G", "R", "distance"};
            CHECK_MSG(cl->num_channels == 3 + with_distance, "%d channels", cl->num_channels);
            for (int c = 0; c < cl->num_channels && c < 4; c++) {
                CHECK_MSG(strcmp(cl->entries[c].name.str, names[c]) == 0, "channel %d is %s", c,
                          cl->entries[c].name.str);
                CHECK(cl->entries[c].pixel_type == (c < 3 ? rgb_t : dist_t));
                CHECK(cl->entries[c].x_sampling == 1 && cl->entries[c].y_sampling == 1);
            }
        }
        CHECK(attr_str_eq(ctx, p, "burnishLayout", "gl-cube-strip"));
        CHECK(attr_str_eq(ctx, p, "burnishChain", chain));
        int32_t lv = -1;
        CHECK(exr_attr_get_int(ctx, p, "burnishLevel", &lv) == EXR_ERR_SUCCESS && lv == p);
        const exr_attribute_t *a = NULL;
        CHECK(exr_get_attribute_by_name(ctx, p, "envmap", &a) == EXR_ERR_NO_ATTR_BY_NAME);
    }
    exr_finish(&ctx);
}

/* A chain-like file written with the raw API, to make malformed variants. */
typedef struct raw_chain {
    int size0, levels;
    int with_distance;
    exr_pixel_type_t rgb_type;
    const char *bad_name_part;  /* if non-NULL, part 1 gets this name */
    int drop_g_part;            /* part index without a G channel, or -1 */
    int wrong_size_part;        /* part index one texel wider, or -1 */
    int nan_part, nan_face, nan_row, nan_col; /* NaN at this texel of R, or nan_part -1 */
    int uint_g;                 /* G as UINT in every part */
    exr_compression_t compression;
    int smooth;                 /* values (t / 7) % 5, which compress well */
} raw_chain;

static raw_chain raw_default(void)
{
    raw_chain r = {8, 4, 1, EXR_PIXEL_FLOAT, NULL, -1, -1, -1, 0, 0, 0, 0, EXR_COMPRESSION_ZIP, 0};
    return r;
}

static int write_raw_chain(const char *path, const raw_chain *rc)
{
    exr_context_initializer_t init = quiet_init();
    exr_context_t ctx = NULL;
    if (exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init) != EXR_ERR_SUCCESS)
        return 0;
    int ok = 1;
    int w[16], h[16];
    for (int p = 0; p < rc->levels; p++) {
        int s = rc->size0 >> p;
        if (s < 1)
            s = 1;
        w[p] = s + (p == rc->wrong_size_part ? 1 : 0);
        h[p] = 6 * s;
        char name[32];
        snprintf(name, sizeof name, "level%d", p);
        int idx = 0;
        ok &= exr_add_part(ctx, (p == 1 && rc->bad_name_part) ? rc->bad_name_part : name, EXR_STORAGE_SCANLINE,
                           &idx) == EXR_ERR_SUCCESS;
        ok &= exr_initialize_required_attr_simple(ctx, idx, w[p], h[p], rc->compression) == EXR_ERR_SUCCESS;
        ok &= exr_add_channel(ctx, idx, "R", rc->rgb_type, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == EXR_ERR_SUCCESS;
        if (p != rc->drop_g_part)
            ok &= exr_add_channel(ctx, idx, "G", rc->uint_g ? EXR_PIXEL_UINT : rc->rgb_type,
                                  EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == EXR_ERR_SUCCESS;
        ok &= exr_add_channel(ctx, idx, "B", rc->rgb_type, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == EXR_ERR_SUCCESS;
        if (rc->with_distance)
            ok &= exr_add_channel(ctx, idx, "distance", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1) ==
                  EXR_ERR_SUCCESS;
        ok &= exr_attr_set_string(ctx, idx, "burnishLayout", "gl-cube-strip") == EXR_ERR_SUCCESS;
        ok &= exr_attr_set_int(ctx, idx, "burnishLevel", p) == EXR_ERR_SUCCESS;
        ok &= exr_attr_set_string(ctx, idx, "burnishChain", "radiance") == EXR_ERR_SUCCESS;
    }
    ok &= exr_write_header(ctx) == EXR_ERR_SUCCESS;
    for (int p = 0; ok && p < rc->levels; p++) {
        /* planar float data: value = element index, NaN where asked */
        size_t n = (size_t)w[p] * (size_t)h[p];
        float *px = malloc(n * 4 * sizeof(float));
        uint32_t *pu = malloc(n * sizeof(uint32_t));
        if (!px || !pu) {
            free(px);
            free(pu);
            ok = 0;
            break;
        }
        for (size_t t = 0; t < n; t++) {
            for (int k = 0; k < 4; k++)
                px[t * 4 + (size_t)k] = rc->smooth ? (float)((t / 7) % 5) : (float)t + 0.25f * (float)k;
            pu[t] = (uint32_t)t;
        }
        if (p == rc->nan_part)
            px[(((size_t)rc->nan_face * (size_t)w[p] + (size_t)rc->nan_row) * (size_t)w[p] + (size_t)rc->nan_col) *
               4] = NAN;
        int32_t lines = 1;
        ok &= exr_get_scanlines_per_chunk(ctx, p, &lines) == EXR_ERR_SUCCESS;
        for (int y = 0; ok && y < h[p]; y += lines) {
            exr_chunk_info_t ci;
            exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
            ok &= exr_write_scanline_chunk_info(ctx, p, y, &ci) == EXR_ERR_SUCCESS;
            ok &= ok && exr_encoding_initialize(ctx, p, &ci, &enc) == EXR_ERR_SUCCESS;
            for (int c = 0; ok && c < enc.channel_count; c++) {
                exr_coding_channel_info_t *ch = &enc.channels[c];
                const char *cn = ch->channel_name;
                int k = strcmp(cn, "R") == 0 ? 0 : strcmp(cn, "G") == 0 ? 1 : strcmp(cn, "B") == 0 ? 2 : 3;
                if (k == 1 && rc->uint_g) {
                    ch->encode_from_ptr = (const uint8_t *)(pu + (size_t)y * (size_t)w[p]);
                    ch->user_pixel_stride = 4;
                    ch->user_line_stride = 4 * w[p];
                    ch->user_bytes_per_element = 4;
                    ch->user_data_type = EXR_PIXEL_UINT;
                } else {
                    ch->encode_from_ptr = (const uint8_t *)(px + (size_t)y * (size_t)w[p] * 4 + (size_t)k);
                    ch->user_pixel_stride = 16;
                    ch->user_line_stride = 16 * w[p];
                    ch->user_bytes_per_element = 4;
                    ch->user_data_type = EXR_PIXEL_FLOAT;
                }
            }
            ok &= ok && exr_encoding_choose_default_routines(ctx, p, &enc) == EXR_ERR_SUCCESS;
            ok &= ok && exr_encoding_run(ctx, p, &enc) == EXR_ERR_SUCCESS;
            exr_encoding_destroy(ctx, &enc);
        }
        free(px);
        free(pu);
    }
    ok &= exr_finish(&ctx) == EXR_ERR_SUCCESS;
    return ok;
}

/* An RGB scanline file with the raw API: channels of `type` (UINT values
 * are x + 10 y + c), data window from (ox, oy), optionally an A channel. */
static int write_raw_rgb(const char *path, int width, int height, int ox, int oy, exr_pixel_type_t type, int alpha)
{
    exr_context_initializer_t init = quiet_init();
    exr_context_t ctx = NULL;
    if (exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init) != EXR_ERR_SUCCESS)
        return 0;
    int ok = 1, part = 0;
    exr_attr_box2i_t win;
    win.min.x = ox;
    win.min.y = oy;
    win.max.x = ox + width - 1;
    win.max.y = oy + height - 1;
    exr_attr_v2f_t swc;
    swc.x = 0.0f;
    swc.y = 0.0f;
    ok &= exr_add_part(ctx, "image", EXR_STORAGE_SCANLINE, &part) == EXR_ERR_SUCCESS;
    ok &= exr_initialize_required_attr(ctx, part, &win, &win, 1.0f, &swc, 1.0f, EXR_LINEORDER_INCREASING_Y,
                                       EXR_COMPRESSION_ZIPS) == EXR_ERR_SUCCESS;
    static const char *const names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 3 + alpha; c++)
        ok &= exr_add_channel(ctx, part, names[c], type, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == EXR_ERR_SUCCESS;
    ok &= exr_write_header(ctx) == EXR_ERR_SUCCESS;
    size_t n = (size_t)width * (size_t)height;
    uint32_t *pu = malloc(n * 4 * sizeof(uint32_t));
    float *pf = malloc(n * 4 * sizeof(float));
    if (!pu || !pf)
        ok = 0;
    for (size_t t = 0; ok && t < n; t++)
        for (int c = 0; c < 4; c++) {
            uint32_t v = (uint32_t)(t % (size_t)width) + 10u * (uint32_t)(t / (size_t)width) + (uint32_t)c;
            pu[t * 4 + (size_t)c] = c == 3 ? 7u : v;
            pf[t * 4 + (size_t)c] = c == 3 ? NAN : (float)v; /* a NaN alpha must be ignored */
        }
    int32_t lines = 1;
    ok &= exr_get_scanlines_per_chunk(ctx, part, &lines) == EXR_ERR_SUCCESS;
    for (int y = 0; ok && y < height; y += lines) {
        exr_chunk_info_t ci;
        exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
        ok &= exr_write_scanline_chunk_info(ctx, part, oy + y, &ci) == EXR_ERR_SUCCESS;
        ok &= ok && exr_encoding_initialize(ctx, part, &ci, &enc) == EXR_ERR_SUCCESS;
        for (int c = 0; ok && c < enc.channel_count; c++) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            int k = 0;
            while (k < 4 && strcmp(ch->channel_name, names[k]) != 0)
                k++;
            size_t first = (size_t)y * (size_t)width * 4 + (size_t)k;
            ch->encode_from_ptr = type == EXR_PIXEL_UINT ? (const uint8_t *)(pu + first) : (const uint8_t *)(pf + first);
            ch->user_pixel_stride = 16;
            ch->user_line_stride = 16 * width;
            ch->user_bytes_per_element = 4;
            ch->user_data_type = type == EXR_PIXEL_UINT ? EXR_PIXEL_UINT : EXR_PIXEL_FLOAT;
        }
        ok &= ok && exr_encoding_choose_default_routines(ctx, part, &enc) == EXR_ERR_SUCCESS;
        ok &= ok && exr_encoding_run(ctx, part, &enc) == EXR_ERR_SUCCESS;
        exr_encoding_destroy(ctx, &enc);
    }
    free(pu);
    free(pf);
    ok &= exr_finish(&ctx) == EXR_ERR_SUCCESS;
    return ok;
}

/* ------------------------------------------------------------------------ */

static void check_round_trip(int size, int levels, int with_distance, bn_exr_pixel rgb_t, bn_exr_pixel dist_t,
                             const char *chain, const char *file)
{
    char path[1200];
    path_in_tmp(path, sizeof path, file);
    bn_cube_chain c;
    bn_error err = {0, ""};
    CHECK(bn_cube_chain_alloc(&c, size, levels, with_distance, &err) == BN_OK);
    fill_chain(&c);
    bn_exr_write_options opt = {rgb_t, dist_t, chain};
    bn_result r = bn_exr_write_cube_chain(path, &c, &opt, &err);
    CHECK_MSG(r == BN_OK, "%s: %s", file, err.msg);
    bn_cube_chain_free(&c);
    CHECK(c.level == NULL && c.levels == 0);

    int half_rgb = rgb_t != BN_EXR_PIXEL_FLOAT, half_dist = dist_t == BN_EXR_PIXEL_HALF;
    check_layout(path, size, levels, with_distance, half_rgb ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT,
                 half_dist ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT, chain ? chain : "radiance");

    bn_cube_chain in;
    bn_exr_read_info info;
    r = bn_exr_read_cube_chain(path, &in, &info, &err);
    CHECK_MSG(r == BN_OK, "%s: %s", file, err.msg);
    if (r == BN_OK) {
        CHECK(in.levels == levels);
        for (int l = 0; l < in.levels; l++) {
            int s = size >> l;
            CHECK(in.level[l].size == (s < 1 ? 1 : s));
            CHECK((in.level[l].distance != NULL) == (with_distance != 0));
        }
        CHECK(strcmp(info.chain, chain ? chain : "radiance") == 0);
        CHECK(info.has_distance == with_distance);
        CHECK(info.rgb_type == (half_rgb ? BN_EXR_PIXEL_HALF : BN_EXR_PIXEL_FLOAT));
        if (with_distance)
            CHECK(info.distance_type == (half_dist ? BN_EXR_PIXEL_HALF : BN_EXR_PIXEL_FLOAT));
        CHECK_MSG(compare_chain(&in, half_rgb, half_dist) == 0, "%s: values differ", file);
    }
    bn_cube_chain_free(&in);

    /* The memory reader gives the same result. */
    size_t n = 0;
    unsigned char *buf = bn_test_read_file(path, &n);
    CHECK(buf != NULL);
    if (buf) {
        r = bn_exr_read_cube_chain_mem(buf, n, file, &in, NULL, &err);
        CHECK_MSG(r == BN_OK, "%s (memory): %s", file, err.msg);
        if (r == BN_OK)
            CHECK(compare_chain(&in, half_rgb, half_dist) == 0);
        bn_cube_chain_free(&in);
    }
    free(buf);
}

static void check_round_trips(void)
{
    /* radiance chain (with distance) and specular chain (without), HALF and FLOAT */
    check_round_trip(8, 4, 1, BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_FLOAT, "radiance", "unit_exr_rad_half.exr");
    check_round_trip(8, 4, 1, BN_EXR_PIXEL_FLOAT, BN_EXR_PIXEL_FLOAT, "radiance", "unit_exr_rad_float.exr");
    check_round_trip(8, 4, 1, BN_EXR_PIXEL_FLOAT, BN_EXR_PIXEL_HALF, "radiance", "unit_exr_rad_dhalf.exr");
    /* (level 2 of this one, 2 x 12 texels, compresses to exactly its raw
     * size, which OpenEXR 3.1.5 alone would store wrongly: see bn_exr.c) */
    check_round_trip(8, 4, 0, BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_DEFAULT, "specular", "unit_exr_spec_half.exr");
    check_round_trip(8, 4, 0, BN_EXR_PIXEL_FLOAT, BN_EXR_PIXEL_DEFAULT, "specular", "unit_exr_spec_float.exr");
    /* defaults (NULL chain name = radiance), a non-power-of-two chain past 1x1, one level */
    check_round_trip(6, 5, 1, BN_EXR_PIXEL_DEFAULT, BN_EXR_PIXEL_DEFAULT, NULL, "unit_exr_npot.exr");
    check_round_trip(1, 1, 0, BN_EXR_PIXEL_FLOAT, BN_EXR_PIXEL_DEFAULT, "specular", "unit_exr_one.exr");
    /* more than 16 rows per level, so several ZIP chunks per part */
    check_round_trip(16, 5, 1, BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_FLOAT, "radiance", "unit_exr_rad16.exr");

    /* a chain written with defaults (NULL options) */
    char path[1200];
    path_in_tmp(path, sizeof path, "unit_exr_nullopt.exr");
    bn_cube_chain c;
    bn_error err = {0, ""};
    CHECK(bn_cube_chain_alloc(&c, 4, 3, 1, &err) == BN_OK);
    fill_chain(&c);
    CHECK_MSG(bn_exr_write_cube_chain(path, &c, NULL, &err) == BN_OK, "%s", err.msg);
    bn_cube_chain_free(&c);
    check_layout(path, 4, 3, 1, EXR_PIXEL_HALF, EXR_PIXEL_FLOAT, "radiance");
}

static void check_alloc(void)
{
    bn_cube_chain c;
    bn_error err = {0, ""};
    CHECK(bn_cube_chain_alloc(&c, 0, 1, 0, &err) == BN_ERR_INVALID_ARG);
    CHECK(bn_cube_chain_alloc(&c, BN_EXR_MAX_FACE + 1, 1, 0, &err) == BN_ERR_INVALID_ARG);
    CHECK(bn_cube_chain_alloc(&c, 8, 0, 0, &err) == BN_ERR_INVALID_ARG);
    CHECK(bn_cube_chain_alloc(&c, 8, BN_EXR_MAX_LEVELS + 1, 0, &err) == BN_ERR_INVALID_ARG);
    CHECK(bn_cube_chain_alloc(&c, 5, 4, 1, &err) == BN_OK);
    CHECK(c.levels == 4 && c.level[0].size == 5 && c.level[1].size == 2 && c.level[2].size == 1 &&
          c.level[3].size == 1);
    CHECK(c.level[1].rgb[6 * 2 * 2 * 3 - 1] == 0.0f && c.level[3].distance[5] == 0.0f);
    bn_cube_chain_free(&c);
    bn_cube_chain_free(&c); /* twice is harmless */
    bn_image_rgbf img = {0, 0, NULL};
    bn_image_rgbf_free(&img);
}

/* Each refused write: the right code, a message naming the place, no file. */
static void check_write_refusals(void)
{
    char path[1200];
    path_in_tmp(path, sizeof path, "unit_exr_refused.exr");
    remove(path);
    bn_error err = {0, ""};
    bn_cube_chain c;
    CHECK(bn_cube_chain_alloc(&c, 8, 4, 1, &err) == BN_OK);
    fill_chain(&c);

    /* wrong level size */
    c.level[2].size = 3;
    CHECK(bn_exr_write_cube_chain(path, &c, NULL, &err) == BN_ERR_INVALID);
    CHECK_MSG(strstr(err.msg, "level 2") != NULL, "%s", err.msg);
    CHECK(!file_exists(path));
    c.level[2].size = 2;

    /* HALF above 65504 at level 1, face 3, row 2, column 1 */
    size_t t = ((size_t)3 * 4 + 2) * 4 + 1;
    c.level[1].rgb[t * 3 + 1] = 65536.0f;
    bn_exr_write_options half = {BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_DEFAULT, "radiance"};
    CHECK(bn_exr_write_cube_chain(path, &c, &half, &err) == BN_ERR_INVALID);
    CHECK_MSG(strstr(err.msg, "level 1") && strstr(err.msg, "face 3") && strstr(err.msg, "row 2") &&
                  strstr(err.msg, "column 1") && strstr(err.msg, "channel G"),
              "%s", err.msg);
    CHECK(!file_exists(path));
    /* the same value is fine as FLOAT, and 65504 itself is fine as HALF */
    bn_exr_write_options flt = {BN_EXR_PIXEL_FLOAT, BN_EXR_PIXEL_DEFAULT, "radiance"};
    CHECK_MSG(bn_exr_write_cube_chain(path, &c, &flt, &err) == BN_OK, "%s", err.msg);
    CHECK(remove(path) == 0);
    c.level[1].rgb[t * 3 + 1] = 65504.0f;
    CHECK_MSG(bn_exr_write_cube_chain(path, &c, &half, &err) == BN_OK, "%s", err.msg);
    CHECK(remove(path) == 0);
    /* a HALF distance is range-checked too */
    c.level[0].distance[7] = 1e5f;
    bn_exr_write_options dhalf = {BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_HALF, "radiance"};
    CHECK(bn_exr_write_cube_chain(path, &c, &dhalf, &err) == BN_ERR_INVALID);
    CHECK_MSG(strstr(err.msg, "distance") != NULL, "%s", err.msg);
    CHECK(!file_exists(path));
    c.level[0].distance[7] = 1.0f;

    /* NaN and infinity, in FLOAT too */
    c.level[3].rgb[5 * 3 + 2] = NAN;
    CHECK(bn_exr_write_cube_chain(path, &c, &flt, &err) == BN_ERR_INVALID);
    CHECK_MSG(strstr(err.msg, "level 3") && strstr(err.msg, "face 5") && strstr(err.msg, "not finite"), "%s",
              err.msg);
    CHECK(!file_exists(path));
    c.level[3].rgb[5 * 3 + 2] = INFINITY;
    CHECK(bn_exr_write_cube_chain(path, &c, &flt, &err) == BN_ERR_INVALID);
    CHECK(!file_exists(path));
    c.level[3].rgb[5 * 3 + 2] = 0.0f;
    c.level[0].distance[0] = NAN;
    CHECK(bn_exr_write_cube_chain(path, &c, &flt, &err) == BN_ERR_INVALID);
    CHECK(!file_exists(path));
    c.level[0].distance[0] = 1.0f;

    /* bad arguments: unknown chain name, mixed distance presence */
    bn_exr_write_options badname = {BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_DEFAULT, "irradiance"};
    CHECK(bn_exr_write_cube_chain(path, &c, &badname, &err) == BN_ERR_INVALID_ARG);
    float *d = c.level[2].distance;
    c.level[2].distance = NULL;
    CHECK(bn_exr_write_cube_chain(path, &c, NULL, &err) == BN_ERR_INVALID_ARG);
    c.level[2].distance = d;
    CHECK(!file_exists(path));

    /* a failed write leaves an existing target untouched */
    CHECK(bn_exr_write_cube_chain(path, &c, NULL, &err) == BN_OK);
    size_t n0 = 0, n1 = 0;
    unsigned char *before = bn_test_read_file(path, &n0);
    c.level[0].rgb[0] = NAN;
    CHECK(bn_exr_write_cube_chain(path, &c, NULL, &err) == BN_ERR_INVALID);
    unsigned char *after = bn_test_read_file(path, &n1);
    CHECK(before && after && n0 == n1 && memcmp(before, after, n0) == 0);
    free(before);
    free(after);
    c.level[0].rgb[0] = 1.0f;
    CHECK(remove(path) == 0);

    /* unwritable targets: a missing directory, a regular file as directory */
    char bad[1300];
    snprintf(bad, sizeof bad, "%s/unit_exr_no_such_dir/x.exr", tmp_dir);
    CHECK(bn_exr_write_cube_chain(bad, &c, NULL, &err) == BN_ERR_IO);
    CHECK_MSG(strstr(err.msg, "unit_exr_no_such_dir") != NULL, "%s", err.msg);
    char notdir[1200];
    path_in_tmp(notdir, sizeof notdir, "unit_exr_notdir");
    FILE *f = fopen(notdir, "wb");
    CHECK(f != NULL);
    if (f)
        fclose(f);
    snprintf(bad, sizeof bad, "%s/x.exr", notdir);
    CHECK(bn_exr_write_cube_chain(bad, &c, NULL, &err) == BN_ERR_IO);
    bn_image_rgbf img = {c.level[0].size, 6 * c.level[0].size, c.level[0].rgb};
    CHECK(bn_exr_write_rgb(bad, &img, BN_EXR_PIXEL_FLOAT, &err) == BN_ERR_IO);
    CHECK(!file_exists(bad));
    remove(notdir);
    /* a directory we may not write to (only meaningful when not root) */
    if (geteuid() != 0) {
        char ro[1200];
        path_in_tmp(ro, sizeof ro, "unit_exr_readonly");
        mkdir(ro, 0700);
        chmod(ro, 0500);
        snprintf(bad, sizeof bad, "%s/x.exr", ro);
        CHECK(bn_exr_write_cube_chain(bad, &c, NULL, &err) == BN_ERR_IO);
        CHECK(!file_exists(bad) && count_temp_files(ro) == 0);
        chmod(ro, 0700);
        rmdir(ro);
    }
    CHECK_MSG(count_temp_files(tmp_dir) == 0, "temporary files left in %s", tmp_dir);
    bn_cube_chain_free(&c);
}

static void expect_read_error(const char *file, bn_result want, const char *needle)
{
    char path[1200];
    path_in_tmp(path, sizeof path, file);
    bn_cube_chain c;
    bn_error err = {0, ""};
    bn_result r = bn_exr_read_cube_chain(path, &c, NULL, &err);
    CHECK_MSG(r == want, "%s: got %s (%s), expected %s", file, bn_result_string(r), err.msg, bn_result_string(want));
    if (needle)
        CHECK_MSG(strstr(err.msg, needle) != NULL, "%s: message \"%s\" lacks \"%s\"", file, err.msg, needle);
    CHECK(c.level == NULL && c.levels == 0);
    bn_cube_chain_free(&c);
}

static void check_read_rejections(void)
{
    char path[1200];
    /* the raw writer itself makes a valid chain */
    raw_chain rc = raw_default();
    path_in_tmp(path, sizeof path, "unit_exr_raw_ok.exr");
    CHECK(write_raw_chain(path, &rc));
    bn_cube_chain c;
    bn_error err = {0, ""};
    CHECK_MSG(bn_exr_read_cube_chain(path, &c, NULL, &err) == BN_OK, "%s", err.msg);
    if (c.levels == 4) /* element t of R in level 2 holds t, and so on */
        CHECK(c.level[2].rgb[10 * 3] == 10.0f && c.level[2].rgb[10 * 3 + 1] == 10.25f &&
              c.level[2].distance[10] == 10.75f);
    bn_cube_chain_free(&c);

    /* NaN written as FLOAT: level 1, face 4, row 3, column 2 */
    rc = raw_default();
    rc.nan_part = 1;
    rc.nan_face = 4;
    rc.nan_row = 3;
    rc.nan_col = 2;
    path_in_tmp(path, sizeof path, "unit_exr_raw_nan.exr");
    CHECK(write_raw_chain(path, &rc));
    expect_read_error("unit_exr_raw_nan.exr", BN_ERR_INVALID, "level 1, face 4, row 3, column 2, channel R");

    rc = raw_default();
    rc.drop_g_part = 2;
    path_in_tmp(path, sizeof path, "unit_exr_raw_nog.exr");
    CHECK(write_raw_chain(path, &rc));
    expect_read_error("unit_exr_raw_nog.exr", BN_ERR_INVALID, "no channel G");

    rc = raw_default();
    rc.bad_name_part = "mip1";
    path_in_tmp(path, sizeof path, "unit_exr_raw_name.exr");
    CHECK(write_raw_chain(path, &rc));
    expect_read_error("unit_exr_raw_name.exr", BN_ERR_INVALID, "mip1");

    rc = raw_default();
    rc.wrong_size_part = 2;
    path_in_tmp(path, sizeof path, "unit_exr_raw_size.exr");
    CHECK(write_raw_chain(path, &rc));
    expect_read_error("unit_exr_raw_size.exr", BN_ERR_INVALID, "level2");

    rc = raw_default();
    rc.wrong_size_part = 0; /* level 0 of 9 x 48: not 6 square faces */
    path_in_tmp(path, sizeof path, "unit_exr_raw_size0.exr");
    CHECK(write_raw_chain(path, &rc));
    expect_read_error("unit_exr_raw_size0.exr", BN_ERR_INVALID, "level0");

    rc = raw_default();
    rc.uint_g = 1;
    path_in_tmp(path, sizeof path, "unit_exr_raw_uint.exr");
    CHECK(write_raw_chain(path, &rc));
    expect_read_error("unit_exr_raw_uint.exr", BN_ERR_INVALID, "UINT");

    rc = raw_default();
    rc.rgb_type = EXR_PIXEL_HALF;
    rc.with_distance = 0;
    rc.levels = BN_EXR_MAX_LEVELS + 1;
    path_in_tmp(path, sizeof path, "unit_exr_raw_many.exr");
    CHECK(write_raw_chain(path, &rc));
    expect_read_error("unit_exr_raw_many.exr", BN_ERR_INVALID, "parts");

    /* an RGB image is not a chain; missing files and garbage */
    path_in_tmp(path, sizeof path, "unit_exr_rgb_single.exr");
    CHECK(write_raw_rgb(path, 8, 48, 0, 0, EXR_PIXEL_FLOAT, 0));
    expect_read_error("unit_exr_rgb_single.exr", BN_ERR_INVALID, "part 0");
    expect_read_error("unit_exr_missing.exr", BN_ERR_IO, "unit_exr_missing.exr");
    CHECK(bn_exr_read_cube_chain(tmp_dir, &c, NULL, &err) == BN_ERR_INVALID); /* a directory (bn_fs.h) */
    CHECK_MSG(strstr(err.msg, "only regular files") != NULL, "%s", err.msg);
    static const char junk[] = "this is not an OpenEXR file at all";
    CHECK(bn_exr_read_cube_chain_mem(junk, sizeof junk, "junk", &c, NULL, &err) == BN_ERR_PARSE);
    CHECK_MSG(strncmp(err.msg, "junk: ", 6) == 0, "%s", err.msg);
    CHECK(bn_exr_read_cube_chain_mem(NULL, 0, NULL, &c, NULL, &err) == BN_ERR_PARSE);
}

/* Every proper prefix of a valid file is an error, through the memory reader
 * (each prefix in its own exact-size allocation so ASan sees overreads). */
static void check_truncations(void)
{
    char path[1200];
    path_in_tmp(path, sizeof path, "unit_exr_trunc.exr");
    bn_cube_chain c;
    bn_error err = {0, ""};
    CHECK(bn_cube_chain_alloc(&c, 4, 3, 1, &err) == BN_OK);
    fill_chain(&c);
    CHECK(bn_exr_write_cube_chain(path, &c, NULL, &err) == BN_OK);
    bn_cube_chain_free(&c);
    size_t n = 0;
    unsigned char *buf = bn_test_read_file(path, &n);
    CHECK(buf && n > 100);
    if (!buf)
        return;
    int accepted = 0;
    for (size_t len = 0; len < n; len++) {
        unsigned char *p = malloc(len ? len : 1);
        memcpy(p, buf, len);
        bn_result r = bn_exr_read_cube_chain_mem(p, len, "prefix", &c, NULL, &err);
        if (r == BN_OK) {
            if (accepted++ < 5)
                fprintf(stderr, "prefix of %zu of %zu bytes accepted\n", len, n);
        } else if (err.msg[0] == '\0') {
            accepted++;
        }
        bn_cube_chain_free(&c);
        free(p);
    }
    CHECK_MSG(accepted == 0, "%d truncated files accepted (or without a message)", accepted);
    CHECK(bn_exr_read_cube_chain_mem(buf, n, "whole", &c, NULL, &err) == BN_OK);
    bn_cube_chain_free(&c);

    /* Random single-byte corruptions: OK or an error, never a crash. */
    bn_test_rng rng = {0x5eedf00dULL};
    int ok = 0, bad = 0;
    unsigned char *p = malloc(n);
    for (int k = 0; k < 400; k++) {
        memcpy(p, buf, n);
        size_t at = (size_t)(bn_test_next(&rng) % n);
        unsigned char v = (unsigned char)(bn_test_next(&rng) & 0xff);
        if (v == p[at])
            v ^= 0x5a;
        p[at] = v;
        bn_result r = bn_exr_read_cube_chain_mem(p, n, "corrupt", &c, NULL, &err);
        if (r == BN_OK) {
            ok++;
            CHECK(c.levels >= 1 && c.level && c.level[0].rgb);
        } else {
            bad++;
            CHECK(c.levels == 0 && c.level == NULL);
        }
        bn_cube_chain_free(&c);
    }
    printf("corruptions: %d read fine, %d rejected\n", ok, bad);
    CHECK(bad > 0);
    free(p);
    free(buf);
}

/* Chains in every codec the reader accepts, with 1 to 4 random bytes changed
 * in their second half (mostly pixel data): OK or an error, never a crash. */
static void check_codec_corruptions(void)
{
    static const exr_compression_t codecs[] = {EXR_COMPRESSION_NONE, EXR_COMPRESSION_RLE, EXR_COMPRESSION_ZIPS,
                                               EXR_COMPRESSION_ZIP, EXR_COMPRESSION_PIZ};
    bn_test_rng rng = {0xc0dec5ULL};
    for (size_t k = 0; k < sizeof codecs / sizeof codecs[0]; k++) {
        char path[1200];
        path_in_tmp(path, sizeof path, "unit_exr_codec.exr");
        raw_chain rc = raw_default();
        rc.size0 = 16;
        rc.levels = 5;
        rc.rgb_type = EXR_PIXEL_HALF;
        rc.compression = codecs[k];
        rc.smooth = 1;
        CHECK(write_raw_chain(path, &rc));
        size_t n = 0;
        unsigned char *buf = bn_test_read_file(path, &n);
        CHECK(buf != NULL && n > 64);
        if (!buf)
            continue;
        bn_cube_chain c;
        bn_error err = {0, ""};
        bn_result r = bn_exr_read_cube_chain_mem(buf, n, "codec", &c, NULL, &err);
        CHECK_MSG(r == BN_OK, "codec %d: %s", (int)codecs[k], err.msg);
        bn_cube_chain_free(&c);
        unsigned char *p = malloc(n);
        int ok = 0, bad = 0;
        for (int it = 0; p && it < 200; it++) {
            memcpy(p, buf, n);
            int nb = 1 + (int)(bn_test_next(&rng) % 4);
            for (int b = 0; b < nb; b++)
                p[n / 2 + (size_t)(bn_test_next(&rng) % (n - n / 2))] ^= (unsigned char)(1 + bn_test_next(&rng) % 255);
            r = bn_exr_read_cube_chain_mem(p, n, "codec", &c, NULL, &err);
            if (r == BN_OK)
                ok++;
            else
                bad++;
            CHECK(r == BN_OK || err.msg[0] != '\0');
            bn_cube_chain_free(&c);
        }
        printf("codec %d: %d corrupted files read fine, %d rejected\n", (int)codecs[k], ok, bad);
        free(p);
        free(buf);
    }
}

/* Set the max corner of the k-th "dataWindow" box2i attribute (one per part,
 * in part order); returns 0 if there is no such attribute. */
static int patch_data_window(unsigned char *buf, size_t n, int k, int32_t max_x, int32_t max_y)
{
    static const char key[] = "dataWindow\0box2i"; /* name, NUL, type, NUL */
    size_t kl = sizeof key;                         /* includes the type's NUL */
    for (size_t at = 0; at + kl + 4 + 16 <= n; at++) {
        if (memcmp(buf + at, key, kl) != 0 || k-- > 0)
            continue;
        unsigned char *box = buf + at + kl + 4; /* after the int32 attribute size */
        for (int b = 0; b < 4; b++) {
            box[8 + b] = (unsigned char)((uint32_t)max_x >> (8 * b));
            box[12 + b] = (unsigned char)((uint32_t)max_y >> (8 * b));
        }
        return 1;
    }
    return 0;
}

/* A small file that claims huge levels is refused before any pixel memory
 * is allocated (by the chunk table and size plausibility checks). */
static void check_huge_claims(void)
{
    char path[1200];
    path_in_tmp(path, sizeof path, "unit_exr_huge.exr");
    bn_cube_chain c;
    bn_error err = {0, ""};
    CHECK(bn_cube_chain_alloc(&c, 2, 2, 1, &err) == BN_OK);
    fill_chain(&c);
    CHECK(bn_exr_write_cube_chain(path, &c, NULL, &err) == BN_OK);
    bn_cube_chain_free(&c);
    size_t n = 0;
    unsigned char *buf = bn_test_read_file(path, &n);
    CHECK(buf != NULL);
    if (!buf)
        return;
    /* level 0: 8192 x 49152, level 1: 4096 x 24576, a consistent chain */
    CHECK(patch_data_window(buf, n, 0, BN_EXR_MAX_FACE - 1, 6 * BN_EXR_MAX_FACE - 1));
    CHECK(patch_data_window(buf, n, 1, BN_EXR_MAX_FACE / 2 - 1, 3 * BN_EXR_MAX_FACE - 1));
    bn_result r = bn_exr_read_cube_chain_mem(buf, n, "huge", &c, NULL, &err);
    CHECK_MSG(r == BN_ERR_PARSE, "%s: %s", bn_result_string(r), err.msg);
    bn_cube_chain_free(&c);
    /* level 0: 1024 x 6144 in a file padded to 8 KiB: the chunk table
     * (384 entries) fits, but 60 MiB of HALF RGB + FLOAT distance cannot come
     * from 8 KiB (more than the 2048:1 bound of bn_exr.c) */
    unsigned char *big = calloc(8192, 1);
    CHECK(big != NULL && n < 8192);
    if (big && n < 8192) {
        bn_cube_chain one;
        CHECK(bn_cube_chain_alloc(&one, 2, 1, 1, &err) == BN_OK);
        fill_chain(&one);
        char p1[1200];
        path_in_tmp(p1, sizeof p1, "unit_exr_huge1.exr");
        CHECK(bn_exr_write_cube_chain(p1, &one, NULL, &err) == BN_OK);
        bn_cube_chain_free(&one);
        size_t n1 = 0;
        unsigned char *b1 = bn_test_read_file(p1, &n1);
        if (b1 && n1 < 8192) {
            memcpy(big, b1, n1);
            CHECK(patch_data_window(big, 8192, 0, 1023, 6143));
            r = bn_exr_read_cube_chain_mem(big, 8192, "padded", &c, NULL, &err);
            CHECK_MSG(r == BN_ERR_PARSE && strstr(err.msg, "claim"), "%s: %s", bn_result_string(r), err.msg);
            bn_cube_chain_free(&c);
        }
        free(b1);
    }
    free(big);
    /* beyond the face size limit */
    CHECK(patch_data_window(buf, n, 0, 2 * BN_EXR_MAX_FACE - 1, 12 * BN_EXR_MAX_FACE - 1));
    r = bn_exr_read_cube_chain_mem(buf, n, "huger", &c, NULL, &err);
    CHECK_MSG(r == BN_ERR_PARSE || r == BN_ERR_INVALID, "%s: %s", bn_result_string(r), err.msg);
    bn_cube_chain_free(&c);
    free(buf);
}

/* Inputs that once crashed or misbehaved under the fuzzer: no crash, no leak. */
static void read_regression(void *user, const char *name, const unsigned char *bytes, size_t len)
{
    (void)user;
    bn_cube_chain c;
    bn_error err = {0, ""};
    bn_result r = bn_exr_read_cube_chain_mem(bytes, len, name, &c, NULL, &err);
    CHECK(r == BN_OK || err.msg[0] != '\0');
    bn_cube_chain_free(&c);
}

static void check_fuzz_regressions(void)
{
    const char *dir = BN_TEST_SOURCE_DIR "/fuzz/regressions/exr";
    int files = bn_test_for_each_file(dir, read_regression, NULL, NULL);
    if (files < 0)
        printf("no fuzz regression folder %s\n", dir);
    else
        printf("fuzz regressions: %d inputs\n", files);
}

static void check_rgb_round_trip(void)
{
    char path[1200];
    path_in_tmp(path, sizeof path, "unit_exr_rgb.exr");
    enum { W = 7, H = 5 };
    float px[W * H * 3];
    for (int i = 0; i < W * H * 3; i++)
        px[i] = 0.37f * (float)i - 3.0f + (i % 3 == 2 ? 1e-6f : 0.0f);
    bn_image_rgbf img = {W, H, px};
    bn_error err = {0, ""};
    for (int pass = 0; pass < 2; pass++) {
        bn_exr_pixel t = pass ? BN_EXR_PIXEL_HALF : BN_EXR_PIXEL_DEFAULT; /* default = FLOAT */
        CHECK_MSG(bn_exr_write_rgb(path, &img, t, &err) == BN_OK, "%s", err.msg);
        bn_image_rgbf in;
        bn_result r = bn_exr_read_rgb(path, &in, &err);
        CHECK_MSG(r == BN_OK, "%s", err.msg);
        if (r != BN_OK)
            continue;
        CHECK(in.width == W && in.height == H);
        int bad = 0;
        for (int i = 0; i < W * H * 3; i++)
            if (!(fabs((double)in.rgb[i] - (double)px[i]) <= (pass ? HALF_TOL(px[i]) : 0.0)))
                bad++;
        CHECK_MSG(bad == 0, "pass %d: %d values differ", pass, bad);
        bn_image_rgbf_free(&in);
        CHECK(in.rgb == NULL && in.width == 0);
    }
    /* refusals */
    px[3 * W + 1] = NAN; /* row 1, column 0, channel G */
    CHECK(bn_exr_write_rgb(path, &img, BN_EXR_PIXEL_FLOAT, &err) == BN_ERR_INVALID);
    CHECK_MSG(strstr(err.msg, "row 1, column 0, channel G") != NULL, "%s", err.msg);
    px[3 * W + 1] = 7e4f;
    CHECK(bn_exr_write_rgb(path, &img, BN_EXR_PIXEL_HALF, &err) == BN_ERR_INVALID);
    CHECK(bn_exr_write_rgb(path, &img, BN_EXR_PIXEL_FLOAT, &err) == BN_OK);
    CHECK(count_temp_files(tmp_dir) == 0);

    /* UINT channels, an A channel (NaN in the FLOAT case, ignored) and a data
     * window that does not start at (0, 0): row 0 is the window's top */
    for (int pass = 0; pass < 2; pass++) {
        path_in_tmp(path, sizeof path, pass ? "unit_exr_rgb_float_a.exr" : "unit_exr_rgb_uint.exr");
        CHECK(write_raw_rgb(path, 9, 21, -3, 5, pass ? EXR_PIXEL_FLOAT : EXR_PIXEL_UINT, 1));
        bn_image_rgbf in;
        bn_result r = bn_exr_read_rgb(path, &in, &err);
        CHECK_MSG(r == BN_OK, "%s", err.msg);
        if (r == BN_OK) {
            CHECK(in.width == 9 && in.height == 21);
            int bad = 0;
            for (int y = 0; y < 21; y++)
                for (int x = 0; x < 9; x++)
                    for (int c = 0; c < 3; c++)
                        if (in.rgb[((size_t)y * 9 + (size_t)x) * 3 + (size_t)c] != (float)(x + 10 * y + c))
                            bad++;
            CHECK_MSG(bad == 0, "pass %d: %d values differ", pass, bad);
        }
        bn_image_rgbf_free(&in);
    }
    /* an RGB read of a chain file gives level 0 as an s x 6s image */
    path_in_tmp(path, sizeof path, "unit_exr_rad_float.exr");
    bn_image_rgbf in;
    CHECK_MSG(bn_exr_read_rgb(path, &in, &err) == BN_OK, "%s", err.msg);
    CHECK(in.width == 8 && in.height == 48);
    if (in.rgb)
        CHECK(in.rgb[(5 * 8 + 3) * 3] == val_rgb(0, 5 * 8 + 3, 0));
    bn_image_rgbf_free(&in);
    path_in_tmp(path, sizeof path, "unit_exr_missing.exr");
    CHECK(bn_exr_read_rgb(path, &in, &err) == BN_ERR_IO);
}

/* The shared lat-long skies: tiled, mip-mapped, ZIP, HALF, with or without
 * A. Returns 0 if the folder is missing. */
static int check_env_maps(void)
{
    const char *dir = BN_SHARED_DATA_DIR "/env";
    DIR *d = opendir(dir);
    if (!d) {
        printf("skipping the lat-long maps: %s is missing\n", dir);
        return 0;
    }
    int files = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".exr") != 0)
            continue;
        char path[2048];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        bn_image_rgbf img;
        bn_error err = {0, ""};
        bn_result r = bn_exr_read_rgb(path, &img, &err);
        CHECK_MSG(r == BN_OK, "%s", err.msg);
        if (r == BN_OK) {
            if (strcmp(e->d_name, "KernerEnvLatLong.exr") == 0)
                CHECK(img.width == 1024 && img.height == 512);
            if (strcmp(e->d_name, "StageEnvLatLong.exr") == 0)
                CHECK(img.width == 1000 && img.height == 500);
            double sum = 0.0;
            int finite = 1;
            size_t n = (size_t)img.width * (size_t)img.height * 3;
            for (size_t i = 0; i < n; i++) {
                finite &= isfinite(img.rgb[i]) != 0;
                sum += img.rgb[i];
            }
            CHECK(finite);
            CHECK_MSG(sum > 0.0, "%s: mean %g", e->d_name, sum / (double)n);
            printf("%s: %d x %d, mean %.4g\n", e->d_name, img.width, img.height, sum / (double)n);
        }
        bn_image_rgbf_free(&img);
        files++;
    }
    closedir(d);
    CHECK(files >= 2);
    return files > 0;
}

int main(void)
{
    snprintf(tmp_dir, sizeof tmp_dir, "%s", BN_TEST_TMP_DIR);
    mkdir(tmp_dir, 0755);
    if (!file_exists(tmp_dir)) {
        fprintf(stderr, "cannot create %s: %s\n", tmp_dir, strerror(errno));
        return 1;
    }
    check_alloc();
    check_round_trips();
    check_write_refusals();
    check_read_rejections();
    check_truncations();
    check_huge_claims();
    check_codec_corruptions();
    check_fuzz_regressions();
    check_rgb_round_trip();
    int have_env = check_env_maps();
    int rc = bn_test_report("unit_exr");
    if (rc == 0 && !have_env)
        return 77;
    return rc;
}
