/* bn_exr_imf.h: the C side of bn_exr_imf.cpp, a thin shim over OpenEXR's C++
 * API (Imf::InputFile) for what the OpenEXR 3.1.5 C core cannot decode
 * (DWAA, DWAB, B44 with FLOAT channels: docs/ecosystem.md §6). Internal to the core
 * library; plain C types only, so both languages include it. */
#ifndef BN_EXR_IMF_H
#define BN_EXR_IMF_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Decode the R, G and B channels of level 0 of part 0 into rgb (width *
 * height * 3 floats, row 0 the data window's top row), reading the file
 * through `data` (memory, when not NULL) or `fd` (pread), `size` bytes in
 * all. The header is read again by the C++ library: its data window must be
 * (min_x, min_y) + (width, height), the one the caller checked and sized rgb
 * for, else nothing is decoded. Returns 0 on success; else -1 with a reason
 * in msg (no exception leaves the shim, nothing is printed) and *io_errno
 * set when a file read failed. */
int bn_exr_imf_read_rgb(const unsigned char *data, int fd, size_t size, const char *name, int min_x, int min_y,
                        int width, int height, float *rgb, int *io_errno, char *msg, size_t msg_cap);

#ifdef __cplusplus
}
#endif
#endif
