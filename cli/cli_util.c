/* cli_util.c: what the commands share: exit codes, messages, the data
 * directory lookup, option parsing (through the bench harness's parsers). */
#include "cli.h"

#include "bn/bn_budget.h"

#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char *bn_cli_prog = "burnish";
int bn_cli_parse_only = 0;

int bn_cli_exit_code(bn_result r)
{
    return bn_bench_exit_code(r);
}

static uint64_t cli_max_memory;
int bn_cli_fallback = 0;

const bn_bench_io *bn_cli_io(void)
{
    static bn_bench_io io;
    io.max_memory = cli_max_memory;
    io.fallback = bn_cli_fallback;
    io.out = stdout;
    io.err = stderr;
    io.prog = bn_cli_prog;
    io.data_dir = bn_cli_data_dir;
    return &io;
}

void bn_cli_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    bn_bench_verror(bn_cli_io(), cmd, fmt, ap);
    va_end(ap);
}

static int has_metals(const char *dir)
{
    char p[PATH_MAX];
    struct stat st;
    snprintf(p, sizeof p, "%s/metals/Ag.csv", dir);
    return stat(p, &st) == 0;
}

const char *bn_cli_data_dir(const char *explicit_dir)
{
    static char buf[PATH_MAX];
    if (explicit_dir)
        return has_metals(explicit_dir) ? explicit_dir : NULL;
    const char *env = getenv("BURNISH_DATA_DIR");
    if (env && *env)
        return has_metals(env) ? env : NULL;
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        exe[n] = '\0';
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = '\0';
            snprintf(buf, sizeof buf, "%s/../share/burnish", exe);
            if (has_metals(buf))
                return buf;
        }
    }
#ifdef BN_SOURCE_DATA_DIR
    if (has_metals(BN_SOURCE_DATA_DIR))
        return BN_SOURCE_DATA_DIR;
#endif
    return NULL;
}

int bn_cli_parse_double(const char *cmd, const char *opt, const char *s, double lo, double hi, double *out)
{
    return bn_bench_parse_double(bn_cli_io(), cmd, opt, s, lo, hi, out);
}

int bn_cli_parse_int(const char *cmd, const char *opt, const char *s, long lo, long hi, int *out)
{
    return bn_bench_parse_int(bn_cli_io(), cmd, opt, s, lo, hi, out);
}

int bn_cli_parse_memory(const char *cmd, const char *s, uint64_t *out)
{
    uint64_t v = 0;
    if (!bn_budget_parse(s, &v) || v < BN_MAX_MEMORY_FLOOR || v > BN_MAX_MEMORY_CEILING) {
        bn_cli_error(cmd, "--max-memory: expected a size in [1M, 1T] (bytes, or with K, M, G, T), got \"%s\"", s);
        return 0;
    }
    *out = v;
    cli_max_memory = v;
    return 1;
}

void bn_cli_progress_bar(const char *label, int pct, int finished)
{
    char bar[31];
    int n = pct * 30 / 100;
    for (int i = 0; i < 30; i++)
        bar[i] = i < n ? '#' : ' ';
    bar[30] = '\0';
    fprintf(stderr, "\r%-9s [%s] %3d%%", label, bar, pct);
    if (finished)
        fputc('\n', stderr);
    fflush(stderr);
}
