/* harness.c: what the studies share (messages, options, cameras, assets,
 * timing, metrics, tables, plots, processes) and what the rendering commands
 * use of it. Prints only into the streams of a bn_bench_io. */
#include "harness.h"

#include <dirent.h>
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bn/bn_atomic.h"
#include "bn/bn_gltf.h"
#include "bn/bn_math.h"
#include "bn/bn_timer.h"

/* ---- messages and exit codes ---- */

void bn_bench_verror(const bn_bench_io *io, const char *cmd, const char *fmt, va_list ap)
{
    fprintf(io->err, "%s%s%s: ", io->prog, cmd ? " " : "", cmd ? cmd : "");
    vfprintf(io->err, fmt, ap);
    fputc('\n', io->err);
}

void bn_bench_error(const bn_bench_io *io, const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    bn_bench_verror(io, cmd, fmt, ap);
    va_end(ap);
}

int bn_bench_exit_code(bn_result r)
{
    switch (r) {
    case BN_OK: return BN_BENCH_EXIT_OK;
    case BN_ERR_INVALID_ARG: return BN_BENCH_EXIT_USAGE;
    case BN_ERR_IO:
    case BN_ERR_PARSE: return BN_BENCH_EXIT_INPUT;
    case BN_ERR_INVALID:
    case BN_ERR_OVERFLOW:
    case BN_ERR_UNSUPPORTED: return BN_BENCH_EXIT_INVALID;
    default: return BN_BENCH_EXIT_INTERNAL;
    }
}

int bn_bench_asset_exit_code(bn_result r)
{
    switch (r) {
    case BN_ERR_IO:
    case BN_ERR_PARSE: return BN_BENCH_EXIT_INPUT;
    case BN_ERR_INVALID:
    case BN_ERR_OVERFLOW:
    case BN_ERR_UNSUPPORTED: return BN_BENCH_EXIT_INVALID; /* e.g. an extensionsRequired burnish cannot honour */
    case BN_ERR_INVALID_ARG: return BN_BENCH_EXIT_USAGE;
    default: return BN_BENCH_EXIT_INTERNAL;
    }
}

/* ---- options ---- */

int bn_bench_help(const bn_bench_io *io, const char *help, int asked)
{
    fputs(help, asked ? io->out : io->err);
    return asked ? BN_BENCH_EXIT_OK : BN_BENCH_EXIT_USAGE;
}

int bn_bench_no_operands(const bn_bench_io *io, const char *cmd, int argc, char **argv, int first)
{
    if (first < argc) {
        bn_bench_error(io, cmd, "unexpected argument \"%s\"", argv[first]);
        return 0;
    }
    return 1;
}

int bn_bench_other_opt(const bn_bench_io *io, const char *cmd, const char *help, int c, const char *arg,
                       bn_bench_opts *o)
{
    int v = bn_bench_parse_opt(io, cmd, c, arg, o);
    if (v < 0)
        return BN_BENCH_EXIT_USAGE;
    if (v == 0)
        return bn_bench_help(io, help, 0);
    return -1;
}

int bn_bench_required(const bn_bench_io *io, const char *cmd, int argc, char **argv, int first, int have,
                      const char *missing)
{
    if (first != argc) {
        bn_bench_error(io, cmd, "unexpected argument \"%s\"", argv[first]);
        return 0;
    }
    if (!have) {
        bn_bench_error(io, cmd, "%s", missing);
        return 0;
    }
    return 1;
}

int bn_bench_parse_double(const bn_bench_io *io, const char *cmd, const char *opt, const char *s, double lo, double hi,
                          double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !(v >= lo && v <= hi)) {
        bn_bench_error(io, cmd, "%s: expected a number in [%g, %g], got \"%s\"", opt, lo, hi, s);
        return 0;
    }
    *out = v;
    return 1;
}

int bn_bench_parse_int(const bn_bench_io *io, const char *cmd, const char *opt, const char *s, long lo, long hi,
                       int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi) {
        bn_bench_error(io, cmd, "%s: expected an integer in [%ld, %ld], got \"%s\"", opt, lo, hi, s);
        return 0;
    }
    *out = (int)v;
    return 1;
}

/* One decimal dimension of WxH: digits only (no sign, no space), at most
 * 16384; *end after it. strtol with errno: no wrap-around. */
static int parse_dim(const char *s, const char **end, int *out)
{
    if (!isdigit((unsigned char)*s))
        return 0;
    char *e;
    errno = 0;
    long v = strtol(s, &e, 10);
    if (errno || v < 1 || v > 16384)
        return 0;
    *out = (int)v;
    *end = e;
    return 1;
}

int bn_bench_parse_size(const bn_bench_io *io, const char *cmd, const char *s, int *w, int *h)
{
    int a = 0, b = 0;
    const char *p = s, *q = s;
    if (!parse_dim(s, &p, &a) || *p != 'x' || !parse_dim(p + 1, &q, &b) || *q != '\0') {
        bn_bench_error(io, cmd, "--size: expected WxH with 1 <= W, H <= 16384, got \"%s\"", s);
        return 0;
    }
    *w = a;
    *h = b;
    return 1;
}

int bn_bench_parse_look_at(const bn_bench_io *io, const char *cmd, const char *s, bn_bench_camera_opts *o)
{
    double v[9];
    int n = 0, used = 0;
    const char *p = s;
    while (n < 9) {
        if (sscanf(p, "%lf%n", &v[n], &used) != 1 || !isfinite(v[n]))
            break;
        n++;
        p += used;
        if (*p != ',')
            break;
        p++;
    }
    if ((n != 6 && n != 9) || *p != '\0') {
        bn_bench_error(io, cmd, "--look-at: expected ex,ey,ez,tx,ty,tz[,ux,uy,uz], got \"%s\"", s);
        return 0;
    }
    for (int k = 0; k < n; k++)
        if (!(fabs(v[k]) <= BN_GLTF_MAX_COORD)) { /* the world-space limit: docs/conventions.md §4.2 */
            bn_bench_error(io, cmd, "--look-at: %g is outside the world-space limit of +-%g", v[k], BN_GLTF_MAX_COORD);
            return 0;
        }
    memcpy(o->eye, v, sizeof o->eye);
    memcpy(o->target, v + 3, sizeof o->target);
    o->have_up = n == 9;
    if (o->have_up)
        memcpy(o->up, v + 6, sizeof o->up);
    if (v[0] == v[3] && v[1] == v[4] && v[2] == v[5]) {
        bn_bench_error(io, cmd, "--look-at: the eye and the target are the same point");
        return 0;
    }
    o->look_at = 1;
    return 1;
}

int bn_bench_parse_opt(const bn_bench_io *io, const char *cmd, int c, const char *arg, bn_bench_opts *o)
{
    switch (c) {
    case BN_BENCH_O_SIZE: return bn_bench_parse_int(io, cmd, "--size", arg, 16, 2048, &o->size) ? 1 : -1;
    case BN_BENCH_O_FRAMES: return bn_bench_parse_int(io, cmd, "--frames", arg, 3, 1000, &o->frames) ? 1 : -1;
    case BN_BENCH_O_THREADS: return bn_bench_parse_int(io, cmd, "--threads", arg, 1, 256, &o->threads) ? 1 : -1;
    case BN_BENCH_O_WORK: o->work = arg; return 1;
    case BN_BENCH_O_CSV: o->csv = arg; return 1;
    case BN_BENCH_O_MD: o->md = arg; return 1;
    case BN_BENCH_O_DATA: o->data = arg; return 1;
    case 'q': o->quiet = 1; return 1;
    case BN_BENCH_O_PSIZE:
        if (!bn_bench_parse_int(io, cmd, "--probe-size", arg, 16, 1024, &o->probe_size))
            return -1;
        if (o->probe_size & (o->probe_size - 1)) {
            bn_bench_error(io, cmd, "--probe-size: a power of two, got %d", o->probe_size);
            return -1;
        }
        return 1;
    case BN_BENCH_O_PSPP: return bn_bench_parse_int(io, cmd, "--probe-spp", arg, 1, 4096, &o->probe_spp) ? 1 : -1;
    case BN_BENCH_O_SPP: return bn_bench_parse_int(io, cmd, "--spp", arg, 1, 1 << 20, &o->spp) ? 1 : -1;
    default: return 0;
    }
}

int bn_bench_parse_camera_opt(const bn_bench_io *io, const char *cmd, int c, const char *arg, bn_bench_camera_opts *o)
{
    switch (c) {
    case BN_BENCH_O_CAMERA: return bn_bench_parse_int(io, cmd, "--camera", arg, 0, 1 << 20, &o->camera) ? 1 : -1;
    case BN_BENCH_O_LOOK_AT: return bn_bench_parse_look_at(io, cmd, arg, o) ? 1 : -1;
    case BN_BENCH_O_YFOV: return bn_bench_parse_double(io, cmd, "--yfov", arg, 1.0, 170.0, &o->yfov_deg) ? 1 : -1;
    default: return 0;
    }
}

/* ---- cameras ---- */

bn_result bn_bench_camera(const bn_rt_asset *a, const bn_bench_camera_opts *o, double t, double aspect,
                          bn_rt_camera *cam, bn_error *err)
{
    bn_rt_asset_info info;
    bn_rt_asset_get_info(a, &info);
    double yfov = o->yfov_deg > 0.0 ? o->yfov_deg * BN_PI / 180.0 : 0.0;
    if (o->look_at) {
        bn_rt_camera_look_at(cam, o->eye, o->target, o->have_up ? o->up : NULL, yfov);
    } else if (o->camera >= 0 || info.cameras > 0) {
        bn_result r = bn_rt_camera_from_asset(a, o->camera >= 0 ? o->camera : 0, t, cam, err);
        if (r != BN_OK)
            return r;
        if (yfov > 0.0)
            cam->yfov = yfov;
    } else {
        /* no camera: the scene from its front (-Z view), a little above */
        double c[3], eye[3];
        for (int k = 0; k < 3; k++)
            c[k] = 0.5 * (info.bounds_min[k] + info.bounds_max[k]);
        eye[0] = c[0];
        eye[1] = c[1] + 0.3;
        eye[2] = c[2] + 1.0;
        bn_rt_camera_look_at(cam, eye, c, NULL, yfov);
        bn_rt_camera_frame_bounds(cam, info.bounds_min, info.bounds_max, 0.9, aspect);
    }
    if (o->frame_metal) {
        int node = bn_rt_asset_first_metal_node(a);
        double mn[3], mx[3];
        if (node < 0 || !bn_rt_asset_node_bounds(a, node, t, mn, mx))
            return bn_error_set(err, BN_ERR_INVALID, "--frame-metal: the asset has no dynamic metal with a probe");
        bn_rt_camera_frame_bounds(cam, mn, mx, 0.8, aspect);
    }
    return BN_OK;
}

void bn_bench_ref_cam_ray(void *user, int w, int h, double px, double py, double o[3], double d[3])
{
    const bn_bench_ref_view *c = user;
    bn_rt_camera_ray(c->cam, w, h, px, py, o, d);
}

int bn_bench_ref_node_world(void *user, int node, double m[16])
{
    const bn_bench_ref_view *c = user;
    return bn_rt_asset_node_world(c->asset, node, c->t, m, NULL) == BN_OK;
}

int bn_bench_ref_metal_mask(const bn_ref_image *r, unsigned char *mask)
{
    int w = r->width, h = r->height, n = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int ok = x > 0 && y > 0 && x < w - 1 && y < h - 1 && r->metal[y * w + x] && r->metal[y * w + x - 1] &&
                     r->metal[y * w + x + 1] && r->metal[(y - 1) * w + x] && r->metal[(y + 1) * w + x];
            mask[y * w + x] = (unsigned char)ok;
            n += ok;
        }
    return n;
}

/* ---- assets ---- */

void bn_bench_print_warning(void *user, bn_rt_warning code, const char *message)
{
    bn_bench_warn_ctx *w = user;
    w->count++;
    if (!w->quiet)
        fprintf(w->io->err, "%s %s: warning (%s): %s\n", w->io->prog, w->cmd, bn_rt_warning_name(code), message);
}

int bn_bench_load_asset(const bn_bench_io *io, const char *cmd, bn_rt_context *ctx, const char *file,
                        int allow_outside_uris, bn_bench_warn_ctx *wc, bn_rt_asset **asset)
{
    bn_rt_asset_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.path = file;
    ad.allow_outside_uris = allow_outside_uris;
    ad.max_memory = io->max_memory;
    ad.fallback = io->fallback;
    wc->io = io;
    ad.warn = bn_bench_print_warning;
    ad.warn_user = wc;
    bn_error err = {0};
    bn_result r = bn_rt_asset_load(ctx, &ad, asset, &err);
    if (r != BN_OK) {
        bn_bench_error(io, cmd, "%s", err.msg);
        return bn_bench_asset_exit_code(r);
    }
    return BN_BENCH_EXIT_OK;
}

bn_result bn_bench_open_level(bn_rt_context *ctx, const char *baked, const char *data_dir, int threads,
                              bn_rt_asset **a, int *node, bn_ref_scene **rs, bn_error *err)
{
    bn_rt_asset_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.path = baked;
    bn_result r = bn_rt_asset_load(ctx, &ad, a, err);
    if (r != BN_OK)
        return r;
    *node = bn_rt_asset_first_metal_node(*a);
    if (*node < 0)
        return bn_error_set(err, BN_ERR_INVALID, "%s: no dynamic metal with a probe", baked);
    bn_ref_scene_desc sd;
    bn_ref_scene_desc_defaults(&sd);
    sd.input = baked;
    sd.data_dir = data_dir;
    sd.threads = threads;
    return bn_ref_scene_open(&sd, rs, err);
}

const char bn_bench_vpl_cut_why[] = "llvmpipe stops every loop of a shader invocation once their iterations together "
                                    "reach 65535 (a guard of its own; a GPU has none)";

/* ---- timing ---- */

bn_result bn_bench_frame_timed(bn_rt_context *ctx, bn_rt_frames *fr, const bn_rt_asset *a, const bn_rt_frame_desc *fd,
                               double *ms, bn_error *err)
{
    double t0 = bn_time_now();
    bn_result r = bn_rt_render_frame(fr, a, fd, NULL, err);
    if (r == BN_OK)
        r = bn_rt_swap(ctx, err); /* OSMesa: glFinish */
    if (ms)
        *ms = (bn_time_now() - t0) * 1e3;
    return r;
}

/* ---- error metrics ---- */

double bn_bench_rel_rmse(const float *x, const float *ref, const unsigned char *mask, int n)
{
    double num = 0, den = 0;
    for (int p = 0; p < n; p++)
        for (int k = 0; (!mask || mask[p]) && k < 3; k++) {
            double d = (double)x[4 * p + k] - ref[4 * p + k];
            num += isfinite(d) ? d * d : 1e60;
            den += (double)ref[4 * p + k] * ref[4 * p + k];
        }
    return den > 0 ? sqrt(num / den) : NAN;
}

void bn_bench_rel_rmse_max(const float *x, const float *ref, const unsigned char *mask, int n, double *rel,
                           double *maxabs)
{
    double num = 0, den = 0, mx = 0;
    for (int p = 0; p < n; p++) {
        if (!mask[p])
            continue;
        for (int k = 0; k < 3; k++) {
            double d = (double)x[4 * p + k] - ref[4 * p + k];
            if (!isfinite(d))
                d = 1e30; /* a non-finite pixel is an error, never hidden */
            num += d * d;
            den += (double)ref[4 * p + k] * ref[4 * p + k];
            mx = fmax(mx, fabs(d));
        }
    }
    *rel = den > 0 ? sqrt(num / den) : NAN;
    *maxabs = mx;
}

double bn_bench_rel_rmse_ldr(const float *x, const float *ref, const unsigned char *mask, int n)
{
    double num = 0, den = 0;
    for (int p = 0; p < n; p++) {
        if (!mask[p])
            continue;
        for (int k = 0; k < 3; k++) {
            double a = x[4 * p + k], r = ref[4 * p + k];
            a = isfinite(a) ? fmin(fmax(a, 0.0), 1.0) : 1e30;
            r = fmin(fmax(r, 0.0), 1.0);
            num += (a - r) * (a - r);
            den += r * r;
        }
    }
    return den > 0 ? sqrt(num / den) : NAN;
}

unsigned char bn_bench_srgb8(double x)
{
    x = x > 0 ? (x < 1 ? x : 1) : 0;
    double c = x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
    return (unsigned char)(c * 255.0 + 0.5);
}

/* ---- tables and plots ---- */

int bn_bench_write_table(const bn_bench_io *io, const char *cmd, const char *path, bn_bench_table_fn write,
                         const void *user, int csv)
{
    bn_error err = {0};
    bn_atomic_file af;
    if (bn_atomic_open(&af, path, &err) != BN_OK) {
        bn_bench_error(io, cmd, "%s", err.msg);
        return -1;
    }
    write(user, af.f, csv);
    if (bn_atomic_commit(&af, &err) != BN_OK) {
        bn_bench_error(io, cmd, "%s", err.msg);
        return -1;
    }
    return 0;
}

int bn_bench_gnuplot(const char *script_path, bn_error *err)
{
    char *argv[] = {(char *)"gnuplot", (char *)script_path, NULL};
    int rc = bn_bench_run_process(argv, NULL, err);
    if (rc != 0) {
        bn_error_set(err, BN_ERR_IO, "gnuplot failed on %s (is gnuplot installed? scripts/setup-deps.sh installs it)",
                     script_path);
        return -1;
    }
    return 0;
}

int bn_bench_gnuplot_png(const char *script_path, const char *png, int w, int h, const char *body, bn_error *err)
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
    if (bn_bench_gnuplot(script_path, err) != 0) {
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

void bn_bench_machine(char *out, size_t cap)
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

/* ---- processes and folders ---- */

int bn_bench_run_process(char *const argv[], const char *log_path, bn_error *err)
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

int bn_bench_work_dir(const bn_bench_io *io, const char *cmd, const char *work, char *out, size_t cap)
{
    if (work) {
        snprintf(out, cap, "%s", work);
        if (mkdir(out, 0755) != 0 && errno != EEXIST) {
            bn_bench_error(io, cmd, "%s: %s", out, strerror(errno));
            return BN_BENCH_EXIT_OUTPUT;
        }
    } else if (bn_bench_tempdir(out, cap) != 0) {
        bn_bench_error(io, cmd, "cannot make a temporary folder");
        return BN_BENCH_EXIT_INTERNAL;
    }
    return BN_BENCH_EXIT_OK;
}

int bn_bench_tempdir(char *out, size_t cap)
{
    const char *t = getenv("TMPDIR");
    snprintf(out, cap, "%s/burnish-XXXXXX", t && *t ? t : "/tmp");
    return mkdtemp(out) ? 0 : -1;
}

void bn_bench_rmtree(const char *dir)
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

/* ---- the reference ---- */

double bn_bench_ref_mean(const float *a, const float *b, const unsigned char *mask, int n, float *mean)
{
    double nn = 0, den = 0;
    for (int p = 0; p < n; p++)
        for (int k = 0; k < 4; k++) {
            mean[4 * p + k] = 0.5f * (a[4 * p + k] + b[4 * p + k]);
            if (mask[p] && k < 3) {
                double d = (double)a[4 * p + k] - b[4 * p + k];
                nn += d * d / 4.0; /* the mean of two: variance (a - b)^2 / 4 */
                den += (double)mean[4 * p + k] * mean[4 * p + k];
            }
        }
    return den > 0 ? sqrt(nn / den) : NAN;
}

int bn_bench_check_levels(const bn_bench_io *io, const char *cmd, const char *const *levels, int n)
{
    for (int i = 0; i < n; i++)
        if (access(levels[i], R_OK) != 0) {
            bn_bench_error(io, cmd, "%s: cannot be read", levels[i]);
            return BN_BENCH_EXIT_INPUT;
        }
    return BN_BENCH_EXIT_OK;
}

int bn_bench_data_dir(const bn_bench_io *io, const char *cmd, const char *data, const char **out)
{
    *out = io->data_dir(data);
    if (!*out) {
        bn_bench_error(io, cmd, "the data directory (measured metals) was not found; --data-dir DIR");
        return BN_BENCH_EXIT_INPUT;
    }
    return BN_BENCH_EXIT_OK;
}

int bn_bench_open_gl(const bn_bench_io *io, const char *cmd, int w, int h, bn_rt_context **ctx, bn_rt_frames **fr,
                     char *renderer, size_t cap)
{
    bn_error err = {0};
    bn_rt_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.width = w;
    cd.height = h;
    if (bn_rt_context_create(&cd, ctx, &err) != BN_OK) {
        bn_bench_error(io, cmd, "no OpenGL 4.5 context: %s", err.msg);
        return BN_BENCH_EXIT_INTERNAL;
    }
    if (renderer)
        snprintf(renderer, cap, "%s; %s", bn_rt_renderer(*ctx), bn_rt_version(*ctx));
    if (fr && bn_rt_frames_create(*ctx, NULL, fr, &err) != BN_OK) {
        bn_bench_error(io, cmd, "%s", err.msg);
        return BN_BENCH_EXIT_INTERNAL;
    }
    return BN_BENCH_EXIT_OK;
}

int bn_bench_level_exit(bn_result r)
{
    return r == BN_ERR_IO || r == BN_ERR_PARSE ? BN_BENCH_EXIT_INPUT
           : (r == BN_ERR_INVALID ? BN_BENCH_EXIT_INVALID : BN_BENCH_EXIT_INTERNAL);
}

bn_result bn_bench_ref_pair(bn_ref_scene *rs, const bn_rt_asset *a, const bn_rt_camera *cam, double t, int size,
                            int spp, unsigned char *mask, float *ref, int *pixels, double *noise, double *seconds,
                            bn_error *err)
{
    bn_bench_ref_view cu = {cam, a, t};
    bn_ref_frame_desc fd;
    bn_ref_frame_desc_defaults(&fd);
    fd.width = fd.height = size;
    fd.spp = spp;
    fd.metal_only = 1;
    fd.ray = bn_bench_ref_cam_ray;
    fd.ray_user = &cu;
    fd.node_world = bn_bench_ref_node_world;
    fd.node_user = &cu;
    fd.time = t;
    fd.znear = cam->znear;
    fd.forward = cam->forward;
    bn_ref_image ra, rb;
    bn_ref_stats sa, sb;
    fd.seed = 1;
    bn_result r = bn_ref_render(rs, &fd, &ra, &sa, err);
    if (r != BN_OK)
        return r;
    fd.seed = 2;
    if ((r = bn_ref_render(rs, &fd, &rb, &sb, err)) != BN_OK) {
        bn_ref_image_free(&ra);
        return r;
    }
    if (seconds)
        *seconds = sa.seconds + sb.seconds;
    *pixels = bn_bench_ref_metal_mask(&ra, mask);
    *noise = bn_bench_ref_mean(ra.rgba, rb.rgba, mask, size * size, ref);
    bn_ref_image_free(&ra);
    bn_ref_image_free(&rb);
    return BN_OK;
}

bn_result bn_bench_bake_level(const bn_bench_io *io, const char *level, const char *baked, const char *data_dir,
                              const char *metal, int probe_size, int probe_spp, bn_bake_specular specular, int threads,
                              void (*log)(void *user, int verbose, const char *line), double *seconds, bn_error *err)
{
    bn_bake_desc bd;
    bn_bake_desc_defaults(&bd);
    bd.input = level;
    bd.output = baked;
    bd.data_dir = data_dir;
    const char *metals[1] = {metal};
    bd.metal = metals;
    bd.metal_count = 1;
    bd.probe_size = probe_size;
    bd.probe_spp = probe_spp;
    bd.specular = specular;
    bd.threads = threads;
    bd.log = log;
    bd.user = (void *)io;
    double t0 = bn_time_now();
    bn_result r = bn_bake(&bd, NULL, err);
    *seconds = bn_time_now() - t0;
    return r;
}
