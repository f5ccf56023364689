/* exr_recompress.c: exr_recompress IN OUT CODEC half|float [SIZExSIZE]:
 * rewrite the R, G, B of IN (read with OpenEXR's C++ API) as a scanline
 * OUT in compression CODEC (NONE, RLE, ZIPS, ZIP, PIZ, PXR24, B44, B44A,
 * DWAA, DWAB) with HALF or FLOAT channels; with a size, box-filtered down
 * to it first (the size must divide IN's). For the CLI tests' skies. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "exr_fixture.h"

int main(int argc, char **argv)
{
    if (argc != 5 && argc != 6) {
        fprintf(stderr, "usage: exr_recompress IN OUT CODEC half|float [WxH]\n");
        return 1;
    }
    int comp = exr_fixture_codec_by_name(argv[3]);
    int half = strcmp(argv[4], "half") == 0;
    if (comp < 0 || (!half && strcmp(argv[4], "float") != 0)) {
        fprintf(stderr, "exr_recompress: unknown codec or type\n");
        return 1;
    }
    char msg[256];
    int w = 0, h = 0;
    float *px = NULL;
    if (exr_fixture_read(argv[1], &w, &h, &px, msg, sizeof msg) != 0) {
        fprintf(stderr, "exr_recompress: %s: %s\n", argv[1], msg);
        return 1;
    }
    int ow = w, oh = h;
    if (argc == 6 && (sscanf(argv[5], "%dx%d", &ow, &oh) != 2 || ow < 1 || oh < 1 || w % ow || h % oh)) {
        fprintf(stderr, "exr_recompress: size %s does not divide %d x %d\n", argv[5], w, h);
        free(px);
        return 1;
    }
    int fx = w / ow, fy = h / oh;
    float *out = malloc((size_t)ow * (size_t)oh * 3 * sizeof(float));
    for (int y = 0; out && y < oh; y++)
        for (int x = 0; x < ow; x++)
            for (int c = 0; c < 3; c++) {
                double s = 0.0;
                for (int j = 0; j < fy; j++)
                    for (int i = 0; i < fx; i++)
                        s += px[(((size_t)y * fy + (size_t)j) * (size_t)w + (size_t)x * fx + (size_t)i) * 3 +
                                (size_t)c];
                out[((size_t)y * (size_t)ow + (size_t)x) * 3 + (size_t)c] = (float)(s / (fx * fy));
            }
    int rc = out && exr_fixture_write(argv[2], comp, half, 0, 0, 0, ow, oh, out, msg, sizeof msg) == 0 ? 0 : 1;
    if (rc)
        fprintf(stderr, "exr_recompress: %s: %s\n", argv[2], out ? msg : "out of memory");
    free(out);
    free(px);
    return rc;
}
