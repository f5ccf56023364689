/* make_probe_fixtures.c DIR: write the probe images the validator fixtures
 * (tests/validator/) reference:
 *   probe.radiance.exr  radiance chain, faces 4x4, 3 levels; radiance
 *                       0.5 + 0.1 face in R, G, B, distance 2 (far is 100)
 *   probe.negative.exr  the same with texel 0 of level 0 at R = -0.25
 *   probe.nan.exr       one level, faces 1x1, FLOAT, R of face 0 NaN (written
 *                       with the raw OpenEXR API: bn_exr refuses NaN)
 * A developer tool: the files are committed. */
#include <math.h>
#include <openexr.h>
#include <stdio.h>
#include <string.h>

#include "bn/bn_exr.h"

static int chain(const char *path, int negative)
{
    bn_cube_chain c;
    bn_error err;
    if (bn_cube_chain_alloc(&c, 4, 3, 1, &err) != BN_OK)
        return fprintf(stderr, "%s\n", err.msg), 1;
    for (int l = 0; l < c.levels; l++) {
        int s = c.level[l].size;
        for (int f = 0; f < 6; f++)
            for (int t = 0; t < s * s; t++) {
                size_t i = (size_t)f * s * s + t;
                for (int k = 0; k < 3; k++)
                    c.level[l].rgb[3 * i + k] = 0.5f + 0.1f * (float)f;
                c.level[l].distance[i] = 2.0f;
            }
    }
    if (negative)
        c.level[0].rgb[0] = -0.25f;
    bn_result r = bn_exr_write_cube_chain(path, &c, NULL, &err);
    bn_cube_chain_free(&c);
    if (r != BN_OK)
        return fprintf(stderr, "%s\n", err.msg), 1;
    return 0;
}

static int nan_chain(const char *path)
{
    exr_context_t ctx;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    if (exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init) != EXR_ERR_SUCCESS)
        return 1;
    int part;
    exr_add_part(ctx, "level0", EXR_STORAGE_SCANLINE, &part);
    exr_initialize_required_attr_simple(ctx, part, 1, 6, EXR_COMPRESSION_NONE);
    static const char *names[4] = {"B", "G", "R", "distance"}; /* sorted, as OpenEXR orders them */
    for (int c = 0; c < 4; c++)
        exr_add_channel(ctx, part, names[c], EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    exr_attr_set_string(ctx, part, "burnishLayout", "gl-cube-strip");
    exr_attr_set_int(ctx, part, "burnishLevel", 0);
    exr_attr_set_string(ctx, part, "burnishChain", "radiance");
    if (exr_write_header(ctx) != EXR_ERR_SUCCESS)
        return 1;
    float v[4][6];
    for (int y = 0; y < 6; y++) {
        v[0][y] = v[1][y] = v[2][y] = 0.5f;
        v[3][y] = 2.0f;
    }
    v[2][0] = NAN;
    for (int y = 0; y < 6; y++) {
        exr_chunk_info_t ci;
        exr_encode_pipeline_t enc;
        if (exr_write_scanline_chunk_info(ctx, part, y, &ci) != EXR_ERR_SUCCESS ||
            exr_encoding_initialize(ctx, part, &ci, &enc) != EXR_ERR_SUCCESS)
            return 1;
        for (int c = 0; c < enc.channel_count; c++) {
            int k = 0;
            while (k < 4 && strcmp(enc.channels[c].channel_name, names[k]) != 0)
                k++;
            enc.channels[c].encode_from_ptr = (const uint8_t *)&v[k][y];
            enc.channels[c].user_pixel_stride = 4;
            enc.channels[c].user_line_stride = 4;
            enc.channels[c].user_bytes_per_element = 4;
            enc.channels[c].user_data_type = EXR_PIXEL_FLOAT;
        }
        if (exr_encoding_choose_default_routines(ctx, part, &enc) != EXR_ERR_SUCCESS ||
            exr_encoding_run(ctx, part, &enc) != EXR_ERR_SUCCESS)
            return 1;
        exr_encoding_destroy(ctx, &enc);
    }
    return exr_finish(&ctx) == EXR_ERR_SUCCESS ? 0 : 1;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_probe_fixtures DIR\n");
        return 1;
    }
    char p[4096];
    int bad = 0;
    snprintf(p, sizeof p, "%s/probe.radiance.exr", argv[1]);
    bad |= chain(p, 0);
    snprintf(p, sizeof p, "%s/probe.negative.exr", argv[1]);
    bad |= chain(p, 1);
    snprintf(p, sizeof p, "%s/probe.nan.exr", argv[1]);
    bad |= nan_chain(p);
    return bad;
}
