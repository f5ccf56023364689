/* cli_util.c: exit codes, data directory lookup, option parsing, gnuplot. */
#include "cli.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

const char *bn_cli_prog = "burnish";

int bn_cli_exit_code(bn_result r)
{
    switch (r) {
    case BN_OK: return BN_EXIT_OK;
    case BN_ERR_INVALID_ARG: return BN_EXIT_USAGE;
    case BN_ERR_IO:
    case BN_ERR_PARSE: return BN_EXIT_INPUT;
    case BN_ERR_INVALID:
    case BN_ERR_OVERFLOW:
    case BN_ERR_UNSUPPORTED: return BN_EXIT_INVALID;
    default: return BN_EXIT_INTERNAL;
    }
}

void bn_cli_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s%s%s: ", bn_cli_prog, cmd ? " " : "", cmd ? cmd : "");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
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
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !(v >= lo && v <= hi)) {
        bn_cli_error(cmd, "%s: expected a number in [%g, %g], got \"%s\"", opt, lo, hi, s);
        return 0;
    }
    *out = v;
    return 1;
}

int bn_cli_parse_int(const char *cmd, const char *opt, const char *s, long lo, long hi, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi) {
        bn_cli_error(cmd, "%s: expected an integer in [%ld, %ld], got \"%s\"", opt, lo, hi, s);
        return 0;
    }
    *out = (int)v;
    return 1;
}

int bn_cli_run(char *const argv[], const char *log_path, bn_error *err)
{
    pid_t pid = fork();
    if (pid < 0) {
        bn_error_set(err, BN_ERR_IO, "cannot start %s: %s", argv[0], strerror(errno));
        return -1;
    }
    if (pid == 0) {
        if (log_path) {
            int fd = open(log_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (fd < 0 || dup2(fd, 1) < 0 || dup2(fd, 2) < 0)
                _exit(127);
            close(fd);
        }
        execvp(argv[0], argv);
        _exit(127);
    }
    int st;
    pid_t w;
    while ((w = waitpid(pid, &st, 0)) < 0 && errno == EINTR)
        ;
    if (w < 0) {
        bn_error_set(err, BN_ERR_IO, "waiting for %s: %s", argv[0], strerror(errno));
        return -1;
    }
    if (WIFEXITED(st) && WEXITSTATUS(st) == 127) {
        bn_error_set(err, BN_ERR_IO, "cannot run %s", argv[0]);
        return -1;
    }
    if (!WIFEXITED(st)) {
        bn_error_set(err, BN_ERR_IO, "%s was killed by signal %d", argv[0], WIFSIGNALED(st) ? WTERMSIG(st) : 0);
        return -1;
    }
    return WEXITSTATUS(st);
}

int bn_cli_gnuplot(const char *script_path, bn_error *err)
{
    char *argv[] = {(char *)"gnuplot", (char *)script_path, NULL};
    int rc = bn_cli_run(argv, NULL, err);
    if (rc != 0) {
        bn_error_set(err, BN_ERR_IO, "gnuplot failed on %s (is gnuplot installed? scripts/setup-deps.sh installs it)",
                     script_path);
        return -1;
    }
    return 0;
}

int bn_cli_gnuplot_png(const char *script_path, const char *png, int w, int h, const char *body, bn_error *err)
{
    char tmp[PATH_MAX + 32];
    snprintf(tmp, sizeof tmp, "%s.tmp.png", png);
    FILE *f = fopen(script_path, "w");
    if (!f) {
        bn_error_set(err, BN_ERR_IO, "%s: %s", script_path, strerror(errno));
        return -1;
    }
    fprintf(f, "set terminal pngcairo size %d,%d font 'sans,10'\nset output '%s'\n%s", w, h, tmp, body);
    if (fclose(f) != 0) {
        bn_error_set(err, BN_ERR_IO, "%s: %s", script_path, strerror(errno));
        return -1;
    }
    if (bn_cli_gnuplot(script_path, err) != 0) {
        unlink(tmp);
        return -1;
    }
    if (rename(tmp, png) != 0) {
        bn_error_set(err, BN_ERR_IO, "%s: %s", png, strerror(errno));
        unlink(tmp);
        return -1;
    }
    return 0;
}

void bn_cli_machine(char *out, size_t cap)
{
    char model[256] = "unknown CPU", line[512];
    FILE *f = fopen("/proc/cpuinfo", "r");
    while (f && fgets(line, sizeof line, f)) {
        char *c = strchr(line, ':');
        if (strncmp(line, "model name", 10) == 0 && c) {
            c++;
            while (*c == ' ' || *c == '\t')
                c++;
            c[strcspn(c, "\n")] = '\0';
            snprintf(model, sizeof model, "%s", c);
            break;
        }
    }
    if (f)
        fclose(f);
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    snprintf(out, cap, "%s, %ld core%s", model, n, n == 1 ? "" : "s");
}

int bn_cli_tempdir(char *out, size_t cap)
{
    const char *t = getenv("TMPDIR");
    snprintf(out, cap, "%s/burnish-XXXXXX", t && *t ? t : "/tmp");
    return mkdtemp(out) ? 0 : -1;
}

void bn_cli_rmtree(const char *dir)
{
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d)) != NULL) {
            if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
                continue;
            char p[PATH_MAX];
            snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
            unlink(p);
        }
        closedir(d);
    }
    rmdir(dir);
}
