/* make_example_probes.c DIR: write the probe images of the spec's examples
 * (spec/BURNISH_metals/examples/README.md, "The EXR files the examples need")
 * with bn_exr. A developer tool: the files are committed. After writing,
 * embedded.gltf's buffers[1].byteLength and bufferViews[1].byteLength must
 * equal the size of embedded.probe0.radiance.exr (printed here). */
#include <stdio.h>
#include <sys/stat.h>

#include "bn/bn_exr.h"

static int write_chain(const char *dir, const char *name, int size, int levels, int radiance, bn_exr_pixel rgb,
                       bn_exr_pixel dist, float far_value)
{
    bn_cube_chain c;
    bn_error err;
    if (bn_cube_chain_alloc(&c, size, levels, radiance, &err) != BN_OK)
        return fprintf(stderr, "%s\n", err.msg), 1;
    for (int l = 0; l < levels; l++) {
        int s = c.level[l].size;
        float scale = radiance ? 1.0f : 1.0f - 0.125f * (float)l;
        for (int f = 0; f < 6; f++)
            for (int t = 0; t < s * s; t++) {
                size_t i = (size_t)f * s * s + t;
                c.level[l].rgb[3 * i + 0] = (0.5f + 0.1f * f) * scale;
                c.level[l].rgb[3 * i + 1] = 0.5f * scale;
                c.level[l].rgb[3 * i + 2] = (0.5f - 0.05f * f) * scale;
                if (radiance)
                    c.level[l].distance[i] = f == 2 ? far_value : 2.0f + 0.25f * (float)f;
            }
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    bn_exr_write_options o = {rgb, dist, radiance ? "radiance" : "specular"};
    bn_result r = bn_exr_write_cube_chain(path, &c, &o, &err);
    bn_cube_chain_free(&c);
    if (r != BN_OK)
        return fprintf(stderr, "%s\n", err.msg), 1;
    struct stat st;
    if (stat(path, &st) == 0)
        printf("%s: %lld bytes\n", name, (long long)st.st_size);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_example_probes DIR\n");
        return 1;
    }
    int bad = 0;
    bad |= write_chain(argv[1], "room.probe0.radiance.exr", 8, 4, 1, BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_FLOAT, 100.0f);
    bad |= write_chain(argv[1], "room.probe0.specular.exr", 8, 4, 0, BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_FLOAT, 0.0f);
    bad |= write_chain(argv[1], "room.probe1.radiance.exr", 4, 3, 1, BN_EXR_PIXEL_FLOAT, BN_EXR_PIXEL_HALF, 100.0f);
    bad |= write_chain(argv[1], "embedded.probe0.radiance.exr", 4, 3, 1, BN_EXR_PIXEL_HALF, BN_EXR_PIXEL_FLOAT, 50.0f);
    return bad;
}
