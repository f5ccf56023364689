/* cli.h: the burnish command's shared pieces: exit codes, data directory,
 * small option helpers, plots. Only the CLI prints. */
#ifndef BN_CLI_H
#define BN_CLI_H

#include <stdint.h>
#include <stdio.h>

#include "bn/bn_bench.h"
#include "bn/bn_error.h"

/* Exit codes (the same for every subcommand; documented in `burnish --help`):
 * the studies' codes, which bn_bench.h defines. */
enum {
    BN_EXIT_OK = BN_BENCH_EXIT_OK,
    BN_EXIT_USAGE = BN_BENCH_EXIT_USAGE,       /* bad command line */
    BN_EXIT_INPUT = BN_BENCH_EXIT_INPUT,       /* an input cannot be read or parsed */
    BN_EXIT_INVALID = BN_BENCH_EXIT_INVALID,   /* an input is readable but invalid (validate: has errors) */
    BN_EXIT_OUTPUT = BN_BENCH_EXIT_OUTPUT,     /* an output cannot be written */
    BN_EXIT_INTERNAL = BN_BENCH_EXIT_INTERNAL, /* out of memory or an internal error */
};

extern const char *bn_cli_prog; /* "burnish" */

/* 1: each bn_cmd_* parses its options and operands (printing what a bad
 * command line prints, returning its exit code) and returns BN_EXIT_OK
 * there instead of running the command: no file is opened, nothing is
 * written. For tests/fuzz/fuzz_options.c; 0 (the default) in burnish. */
extern int bn_cli_parse_only;

/* Map a library result to the exit code of its class. */
int bn_cli_exit_code(bn_result r);

/* Print "burnish <cmd>: <message>" to stderr. */
void bn_cli_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Resolve the data directory: explicit (--data-dir), $BURNISH_DATA_DIR, the
 * installed <prefix>/share/burnish next to the executable, the build's
 * source tree. Returns NULL if none holds metals/Ag.csv. */
const char *bn_cli_data_dir(const char *explicit_dir);

/* Parse a number option strictly; prints an error and returns 0 on failure. */
int bn_cli_parse_double(const char *cmd, const char *opt, const char *s, double lo, double hi, double *out);
int bn_cli_parse_int(const char *cmd, const char *opt, const char *s, long lo, long hi, int *out);

/* --max-memory SIZE (bn_budget.h syntax: 512M, 4G, ...) within
 * [BN_MAX_MEMORY_FLOOR, BN_MAX_MEMORY_CEILING]; prints an error naming the
 * flag, the value and the range and returns 0 otherwise. On success the
 * budget is also set for the loads made through bn_cli_io(). */
int bn_cli_parse_memory(const char *cmd, const char *s, uint64_t *out);
/* --fallback (render, view): the loads made through bn_cli_io() keep an
 * asset whose BURNISH_metals objects have errors, those objects drawn with
 * core PBR (the spec's Fallback rules); without it such an asset is refused
 * as validate and bake refuse it. */
extern int bn_cli_fallback;
#define BN_CLI_FALLBACK_HELP                                                                                   \
    "  --fallback            draw an asset whose BURNISH_metals data has errors: each object whose\n"          \
    "                        probe or material fails falls back to core glTF PBR with a warning\n"            \
    "                        (the spec's Fallback rules); without it such an asset exits 3, as in\n"          \
    "                        validate and bake. Core glTF errors exit 3 either way\n"
/* The --help line of --max-memory (the same for every command). */
#define BN_CLI_MAX_MEMORY_HELP                                                                                 \
    "  --max-memory SIZE     memory budget for what the input declares (accessors, images,\n"                  \
    "                        EXR faces, meshes placed by nodes), e.g. 512M, 4G; default 1G,\n"                 \
    "                        range 1M..1T; an input over it exits 3 naming the JSON pointer\n"

/* A progress bar on stderr, "\r<label, 9 wide> [#### ] NN%", ended by a
 * newline when finished. */
void bn_cli_progress_bar(const char *label, int pct, int finished);

/* The streams and data lookup the studies (bn_bench) print through:
 * stdout, stderr, "burnish", bn_cli_data_dir. */
const bn_bench_io *bn_cli_io(void);

/* Subcommands. */
int bn_cmd_metals(int argc, char **argv);
int bn_cmd_bench(int argc, char **argv);
int bn_cmd_validate(int argc, char **argv);
int bn_cmd_bake(int argc, char **argv);
int bn_cmd_render(int argc, char **argv);
int bn_cmd_view(int argc, char **argv);
int bn_cmd_reference(int argc, char **argv);

#endif
