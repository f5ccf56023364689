/* fuzz_exr.c: libFuzzer target for the EXR readers from memory: the probe
 * cube chain reader (bn_exr_read_cube_chain_mem) and the RGB image reader
 * (bn_exr_read_rgb_mem), whose DWAA/DWAB and B44-with-FLOAT files go
 * through OpenEXR's C++ API (bn_exr_imf.cpp). Any input must give BN_OK or
 * an error with a message, without crashing, leaking or allocating without
 * bound. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "bn/bn_exr.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bn_cube_chain c;
    bn_exr_read_info info;
    bn_error err = {BN_OK, ""};
    bn_result r = bn_exr_read_cube_chain_mem(data, size, "fuzz", &c, &info, &err);
    if (r != BN_OK && err.msg[0] == '\0')
        abort(); /* every error carries a message */
    if (r == BN_OK && (c.levels < 1 || !c.level || !c.level[0].rgb))
        abort();
    bn_cube_chain_free(&c);

    bn_image_rgbf img;
    bn_error err2 = {BN_OK, ""};
    r = bn_exr_read_rgb_mem(data, size, "fuzz", &img, &err2);
    if (r != BN_OK && (err2.msg[0] == '\0' || img.rgb))
        abort();
    if (r == BN_OK && (img.width < 1 || img.height < 1 || !img.rgb))
        abort();
    bn_image_rgbf_free(&img);
    return 0;
}
