/* make_exr_seeds.c: write a few small valid cube chain files and RGB
 * images in the codecs the C++ path decodes (the fuzz corpus seeds) into
 * the directory given on the command line. */
#include <stdio.h>

#include "bn/bn_exr.h"
#include "exr_fixture.h"

/* A small RGB image in compression comp (OpenEXR's C++ writer). */
static int rgb_seed(const char *dir, int comp, int half)
{
    char path[4096], msg[256];
    snprintf(path, sizeof path, "%s/rgb_%s_%s.exr", dir, exr_fixture_codec_name(comp), half ? "half" : "float");
    enum { W = 11, H = 9 };
    float px[W * H * 3];
    for (int i = 0; i < W * H * 3; i++)
        px[i] = 0.1f + 0.03f * (float)(i % 37);
    if (exr_fixture_write(path, comp, half, 0, 0, 0, W, H, px, msg, sizeof msg) != 0) {
        fprintf(stderr, "%s: %s\n", path, msg);
        return 1;
    }
    printf("%s\n", path);
    return 0;
}

static int seed(const char *dir, const char *name, int size, int levels, int with_distance, bn_exr_pixel rgb,
                bn_exr_pixel dist, const char *chain)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    bn_cube_chain c;
    bn_error err = {BN_OK, ""};
    if (bn_cube_chain_alloc(&c, size, levels, with_distance, &err) != BN_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    for (int l = 0; l < c.levels; l++) {
        size_t n = (size_t)6 * (size_t)c.level[l].size * (size_t)c.level[l].size;
        for (size_t t = 0; t < n * 3; t++)
            c.level[l].rgb[t] = 0.25f * (float)(t % 97) + (float)l;
        for (size_t t = 0; c.level[l].distance && t < n; t++)
            c.level[l].distance[t] = 1.0f + 0.5f * (float)t;
    }
    bn_exr_write_options opt = {rgb, dist, chain};
    bn_result r = bn_exr_write_cube_chain(path, &c, &opt, &err);
    bn_cube_chain_free(&c);
    if (r != BN_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    printf("%s\n", path);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_exr_seeds DIR\n");
        return 2;
    }
    int bad = 0;
    bad |= seed(argv[1], "radiance_4x3_half.exr", 4, 3, 1, BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_FLOAT, "radiance");
    bad |= seed(argv[1], "specular_2x2_float.exr", 2, 2, 0, BN_EXR_PIXEL_FLOAT, BN_EXR_PIXEL_DEFAULT, "specular");
    bad |= seed(argv[1], "radiance_1x1_half.exr", 1, 1, 1, BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_HALF, "radiance");
    bad |= rgb_seed(argv[1], EXR_FIXTURE_DWAA, 1);
    bad |= rgb_seed(argv[1], EXR_FIXTURE_DWAB, 0);
    bad |= rgb_seed(argv[1], EXR_FIXTURE_B44, 0);
    bad |= rgb_seed(argv[1], EXR_FIXTURE_PIZ, 1);
    return bad;
}
