/* fuzz_validate.c: libFuzzer target for the JSON -> BURNISH_metals model ->
 * validator path (bn_validate_memory on .gltf JSON or .glb bytes). External
 * files are not reachable (no base folder): data: URIs and GLB BIN chunks are.
 * Seeds: the .gltf and .glb files of tests/validator and the spec examples; dictionary:
 * tests/fuzz/gltf.dict. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "bn/bn_validate.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bn_validate_options opt = {64, 0, (size_t)1 << 24, 0};
    bn_validate_report r;
    bn_validate_memory(data, size, "fuzz", NULL, &opt, &r);
    char *json = NULL;
    bn_error err;
    if (bn_validate_report_json(&r, "fuzz", &json, &err) == BN_OK)
        free(json);
    bn_validate_report_free(&r);
    return 0;
}
