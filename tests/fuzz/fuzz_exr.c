/* fuzz_exr.c: libFuzzer target for the probe cube chain reader
 * (bn_exr_read_cube_chain_mem): any input must give BN_OK or an error with a
 * message, without crashing, leaking or allocating without bound. */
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
    return 0;
}
