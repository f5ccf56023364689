/* fuzz_options.c: libFuzzer target for the CLI's option parsers: the input,
 * split at NUL bytes into at most FUZZ_MAX_ARGS arguments (each its own
 * allocation, so a read past one is caught), is given to every command
 * (metals, bake, validate, render, view, reference, bench) with
 * bn_cli_parse_only set: each parses its options and operands, prints what a
 * bad command line prints, returns its exit code, and runs nothing.
 * Oracles besides the sanitizers: the exit code is 0 (parsed) or 1 (usage);
 * the same arguments parsed twice give the same code (no state kept between
 * parses: getopt's included).
 *
 * bn_fuzz_options_one is also called by tests/unit/unit_fuzz_regressions.c on
 * tests/fuzz/regressions/options/ (the fuzzer's entry point is compiled only
 * with BN_FUZZ_ENTRY). The bench studies' own options (bench/) are not
 * parsed: `bench STUDY` stops at the study's name. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fuzz_targets.h"

enum { FUZZ_MAX_ARGS = 64 };

typedef int (*cmd_fn)(int argc, char **argv);

static int parse_all(int argc, char **args, int *codes)
{
    static const struct {
        const char *name;
        cmd_fn fn;
    } cmds[] = {
        {"metals", bn_cmd_metals}, {"bake", bn_cmd_bake}, {"validate", bn_cmd_validate}, {"render", bn_cmd_render},
        {"view", bn_cmd_view},     {"reference", bn_cmd_reference}, {"bench", bn_cmd_bench},
    };
    int accepted = 0;
    char *argv[FUZZ_MAX_ARGS + 2];
    for (size_t k = 0; k < sizeof cmds / sizeof cmds[0]; k++) {
        /* getopt_long permutes argv: a fresh array per command */
        argv[0] = (char *)cmds[k].name;
        for (int i = 0; i < argc; i++)
            argv[i + 1] = args[i];
        argv[argc + 1] = NULL;
        int rc = cmds[k].fn(argc + 1, argv);
        if (rc != BN_EXIT_OK && rc != BN_EXIT_USAGE)
            abort(); /* parsing alone can only accept or refuse */
        codes[k] = rc;
        accepted += rc == BN_EXIT_OK;
    }
    return accepted;
}

int bn_fuzz_options_one(const uint8_t *data, size_t size)
{
    bn_cli_parse_only = 1;
    char *args[FUZZ_MAX_ARGS];
    int argc = 0;
    size_t start = 0;
    for (size_t i = 0; i <= size && argc < FUZZ_MAX_ARGS; i++) {
        if (i < size && data[i] != 0)
            continue;
        if (i == size && start == size && argc > 0)
            break; /* a trailing NUL ends the last argument */
        size_t n = i - start;
        char *a = malloc(n + 1);
        if (!a)
            break;
        memcpy(a, data + start, n);
        a[n] = '\0';
        args[argc++] = a;
        start = i + 1;
    }
    int first[8], again[8];
    int accepted = parse_all(argc, args, first);
    parse_all(argc, args, again);
    if (memcmp(first, again, 7 * sizeof first[0]) != 0)
        abort(); /* a parse depends on the one before */
    for (int i = 0; i < argc; i++)
        free(args[i]);
    return accepted;
}

#ifdef BN_FUZZ_ENTRY
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bn_fuzz_options_one(data, size);
    return 0;
}
#endif
