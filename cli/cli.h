/* cli.h: the burnish command's shared pieces: exit codes, data directory,
 * small option helpers, plots. Only the CLI prints. */
#ifndef BN_CLI_H
#define BN_CLI_H

#include <stdio.h>

#include "bn/bn_error.h"

/* Exit codes (the same for every subcommand; documented in `burnish --help`). */
enum {
    BN_EXIT_OK = 0,
    BN_EXIT_USAGE = 1,    /* bad command line */
    BN_EXIT_INPUT = 2,    /* an input cannot be read or parsed */
    BN_EXIT_INVALID = 3,  /* an input is readable but invalid (validate: has errors) */
    BN_EXIT_OUTPUT = 4,   /* an output cannot be written */
    BN_EXIT_INTERNAL = 5, /* out of memory or an internal error */
};

extern const char *bn_cli_prog; /* "burnish" */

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

/* Run argv[0] (PATH lookup) with argv, its stdout and stderr to log_path
 * (NULL: inherited); returns its exit status, or -1 (err set) when it could
 * not be started or was killed. */
int bn_cli_run(char *const argv[], const char *log_path, bn_error *err);
/* Run gnuplot on a script file; returns 0 on success. */
int bn_cli_gnuplot(const char *script_path, bn_error *err);
/* Write script_path with a pngcairo terminal of w x h pixels, its output a
 * temporary next to png, then body; run gnuplot on it and rename the image
 * to png (no partial image at png on failure). Returns 0 on success. */
int bn_cli_gnuplot_png(const char *script_path, const char *png, int w, int h, const char *body, bn_error *err);
/* "model name, N cores" from /proc/cpuinfo and sysconf (Linux), for the
 * benchmarks' machine line. */
void bn_cli_machine(char *out, size_t cap);

/* Make a private temporary directory (mkdtemp); returns 0 on success. */
int bn_cli_tempdir(char *out, size_t cap);
/* Remove a directory made by bn_cli_tempdir and the plain files in it. */
void bn_cli_rmtree(const char *dir);

/* Subcommands. */
int bn_cmd_metals(int argc, char **argv);
int bn_cmd_bench(int argc, char **argv);
int bn_bench_fresnel(int argc, char **argv);
int bn_bench_bake(int argc, char **argv);
int bn_cmd_validate(int argc, char **argv);
int bn_cmd_bake(int argc, char **argv);
int bn_cmd_render(int argc, char **argv);
int bn_cmd_view(int argc, char **argv);
int bn_bench_render(int argc, char **argv);
int bn_cmd_reference(int argc, char **argv);
int bn_bench_reflection(int argc, char **argv);
int bn_bench_vpl(int argc, char **argv);
int bn_bench_glossy(int argc, char **argv);

#endif
