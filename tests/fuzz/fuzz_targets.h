/* fuzz_targets.h: the bodies of the libFuzzer targets fuzz_load and
 * fuzz_options, callable without libFuzzer: the fuzzers' entry points call
 * them, and tests/unit/unit_fuzz_regressions.c calls them on the inputs of
 * tests/fuzz/regressions/<target>/ in `make test`. */
#ifndef BN_FUZZ_TARGETS_H
#define BN_FUZZ_TARGETS_H

#include <stddef.h>
#include <stdint.h>

/* fuzz_load.c: the whole load path on one input (aborts on a broken oracle):
 * 1 when the document loaded, 0 when the load refused it. */
int bn_fuzz_load_one(const uint8_t *data, size_t size);
/* fuzz_load.c: set a GLB's total length and clip its chunk lengths to the
 * bytes there are (a no-op for anything but a GLB); returns size. */
size_t bn_fuzz_glb_repair(uint8_t *data, size_t size);

/* fuzz_options.c: the input split at NUL bytes into arguments, parsed (parse
 * only, bn_cli_parse_only) by every command; returns the number of commands
 * whose parse accepted it. */
int bn_fuzz_options_one(const uint8_t *data, size_t size);

#endif
