/* bn_exr.h: probe cube maps and lat-long skies in OpenEXR (C core API, OpenEXR 3.1;
 * DWAA/DWAB images through the C++ API).
 *
 * Probe cube chain layout (normative: spec/BURNISH_metals/README.md, "Probe images"):
 *  - one EXR file per chain (the radiance chain of a probe, or its GGX-prefiltered
 *    specular chain); one part per mip level, part i named "level<i>", scanline,
 *    ZIP compression, ONE_LEVEL;
 *  - level i has faces of s_i = size >> i texels; its image is s_i wide and 6 s_i
 *    tall: rows [f s_i, (f + 1) s_i) hold cube face f in OpenGL target order
 *    (+X, -X, +Y, -Y, +Z, -Z); row f s_i + j holds the face's texel row j
 *    (OpenGL t = (j + 0.5) / s_i) and column i holds s = (i + 0.5) / s_i (the
 *    addressing of bn_cubemap.h). A face uploads to glTexImage2D as-is.
 *  - channels: "R", "G", "B" (linear radiance, HALF or FLOAT) and, in radiance
 *    chains, "distance" (Euclidean distance from the probe position in scene
 *    units, FLOAT or HALF);
 *  - attributes of every part: "burnishLayout" (string "gl-cube-strip"),
 *    "burnishLevel" (int i), "burnishChain" (string "radiance" or "specular").
 *    The OpenEXR "envmap" attribute is not written: OpenEXR's own cube layout
 *    orients faces differently.
 * The in-memory layout of a level matches the file: texel (face f, row j,
 * column i) is element (f * s + j) * s + i.
 *
 * Writes are atomic (temp file next to the target, then rename) and the temp
 * file is registered with bn_atomic so a signal handler can remove it. Reads
 * check part count and names, sizes (a complete chain of halving sizes),
 * channels and pixel types, and finiteness of every value; sizes are bounded
 * and every size computation is overflow-checked.
 */
#ifndef BN_EXR_H
#define BN_EXR_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { BN_EXR_MAX_FACE = 8192, BN_EXR_MAX_LEVELS = 14 };

typedef enum bn_exr_pixel {
    BN_EXR_PIXEL_DEFAULT = 0, /* HALF for radiance, FLOAT for distance */
    BN_EXR_PIXEL_HALF,
    BN_EXR_PIXEL_FLOAT
} bn_exr_pixel;

typedef struct bn_cube_level {
    int size;        /* face edge s_i in texels */
    float *rgb;      /* 6 * s * s * 3 floats: ((f * s + j) * s + i) * 3 + c */
    float *distance; /* 6 * s * s floats, or NULL (specular chains) */
} bn_cube_level;

typedef struct bn_cube_chain {
    int levels;            /* number of levels, level 0 finest */
    bn_cube_level *level;  /* levels entries */
} bn_cube_chain;

/* Allocate a chain of `levels` levels from face size `size` (sizes halve, at
 * least 1), zero-filled, with distance channels when with_distance. */
bn_result bn_cube_chain_alloc(bn_cube_chain *c, int size, int levels, int with_distance, bn_error *err);
void bn_cube_chain_free(bn_cube_chain *c);

typedef struct bn_exr_write_options {
    bn_exr_pixel rgb_type;       /* default HALF */
    bn_exr_pixel distance_type;  /* default FLOAT */
    const char *chain;           /* "radiance" (default) or "specular" */
} bn_exr_write_options;

/* Write a chain (NULL options = defaults). HALF radiance above 65504 is
 * refused (BN_ERR_INVALID): choose FLOAT for such data. */
bn_result bn_exr_write_cube_chain(const char *path, const bn_cube_chain *c, const bn_exr_write_options *opt,
                                  bn_error *err);

typedef struct bn_exr_read_info {
    char chain[16];              /* "radiance" or "specular" */
    bn_exr_pixel rgb_type, distance_type;
    int has_distance;
} bn_exr_read_info;

/* Read a chain written in the layout above; info may be NULL. */
bn_result bn_exr_read_cube_chain(const char *path, bn_cube_chain *out, bn_exr_read_info *info, bn_error *err);
/* The same for a file an asset names: a regular file (bn_fs.h: never blocks
 * on a FIFO or device) whose real path lies inside `folder` unless
 * allow_outside. Every reader of a path opens it this way. */
bn_result bn_exr_read_cube_chain_in(const char *path, const char *folder, int allow_outside, uint64_t max_bytes,
                                    bn_cube_chain *out, bn_exr_read_info *info, bn_error *err);
/* The same from memory (bufferView resources, fuzzing). `name` is for messages. */
bn_result bn_exr_read_cube_chain_mem(const void *data, size_t size, const char *name, bn_cube_chain *out,
                                     bn_exr_read_info *info, bn_error *err);

/* The readers with a memory budget (bn_budget.h; max_bytes 0: the default,
 * which the readers above use): the floats the header declares (6 faces x
 * s^2 x 3 or 4 channels per level; w x h x 3 for RGB) are checked against
 * it before any pixel is allocated; over it: BN_ERR_INVALID naming the
 * size, the budget and --max-memory. */
bn_result bn_exr_read_cube_chain_limit(const char *path, uint64_t max_bytes, bn_cube_chain *out,
                                       bn_exr_read_info *info, bn_error *err);
bn_result bn_exr_read_cube_chain_mem_limit(const void *data, size_t size, const char *name, uint64_t max_bytes,
                                           bn_cube_chain *out, bn_exr_read_info *info, bn_error *err);

/* An RGB float image (lat-long skies, rendered frames). */
typedef struct bn_image_rgbf {
    int width, height;
    float *rgb; /* width * height * 3, row 0 at the top */
} bn_image_rgbf;

/* Read level 0 of part 0 of any RGB EXR (scanline or tiled, mip-mapped or
 * not; HALF, FLOAT or UINT channels R, G, B; an A channel is ignored) in any
 * OpenEXR 3.1 compression: NONE, RLE, ZIPS, ZIP, PIZ, PXR24, B44, B44A
 * through the C core; DWAA, DWAB and B44/B44A with FLOAT or UINT channels
 * through OpenEXR's C++ API (the C core has no DWA decoder and misreads
 * those B44 files; docs/ecosystem.md §6). Errors after the header name the codec:
 * "sky.exr: DWAB compression: ...". */
bn_result bn_exr_read_rgb(const char *path, bn_image_rgbf *out, bn_error *err);
/* The same from memory (fuzzing, embedded images). `name` is for messages. */
bn_result bn_exr_read_rgb_limit(const char *path, uint64_t max_bytes, bn_image_rgbf *out, bn_error *err);
bn_result bn_exr_read_rgb_mem(const void *data, size_t size, const char *name, bn_image_rgbf *out, bn_error *err);
/* Write an RGB image as a scanline FLOAT (or HALF) EXR, atomically. */
bn_result bn_exr_write_rgb(const char *path, const bn_image_rgbf *img, bn_exr_pixel type, bn_error *err);
void bn_image_rgbf_free(bn_image_rgbf *img);

#ifdef __cplusplus
}
#endif
#endif
