/* exr_fixture.h: test fixtures written with OpenEXR's C++ API
 * (tests/lib/exr_fixture.cpp), in every compression OpenEXR 3.1 writes; the
 * project's own writer (bn_exr.h) writes ZIP only. Plain C interface. */
#ifndef EXR_FIXTURE_H
#define EXR_FIXTURE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* OpenEXR's compression numbering (the file's "compression" attribute). */
enum {
    EXR_FIXTURE_NONE, EXR_FIXTURE_RLE, EXR_FIXTURE_ZIPS, EXR_FIXTURE_ZIP, EXR_FIXTURE_PIZ, EXR_FIXTURE_PXR24,
    EXR_FIXTURE_B44, EXR_FIXTURE_B44A, EXR_FIXTURE_DWAA, EXR_FIXTURE_DWAB, EXR_FIXTURE_CODECS
};

/* "NONE", "RLE", ... for a compression above; NULL out of range. */
const char *exr_fixture_codec_name(int comp);
/* The compression named `name` (case as above), or -1. */
int exr_fixture_codec_by_name(const char *name);

/* Write rgb (width * height * 3 floats, row 0 at the top) as channels R, G,
 * B of HALF (half != 0) or FLOAT type with compression comp, scanline or
 * (tiled != 0) one-level 32 x 32 tiles, the data window's origin at (ox, oy).
 * Returns 0; else -1 and a reason in msg. */
int exr_fixture_write(const char *path, int comp, int half, int tiled, int ox, int oy, int width, int height,
                      const float *rgb, char *msg, size_t msg_cap);

/* Read R, G, B of level 0 of part 0 as floats (malloc'd *rgb, free() it).
 * Returns 0; else -1 and a reason in msg. */
int exr_fixture_read(const char *path, int *width, int *height, float **rgb, char *msg, size_t msg_cap);

/* v rounded to HALF the way the library stores a FLOAT slice in a HALF
 * channel (Imath::half, round to nearest even). */
float exr_fixture_to_half(float v);
/* The 16 bits of exr_fixture_to_half(v). */
unsigned exr_fixture_half_bits(float v);

#ifdef __cplusplus
}
#endif
#endif
