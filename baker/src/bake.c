/* bake.c: bn_bake(): the pipeline of bake.h, in order, with timing, progress,
 * cancellation and cleanup. */
#define _XOPEN_SOURCE 700 /* realpath() is X/Open */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bake.h"
#include "bn/bn_atomic.h"
#include "bn/bn_timer.h"

static const char *stage_names[BN_STAGE_COUNT] = {"load", "analyse", "vpl", "radiance", "probe", "write"};

const char *bn_bake_stage_name(bn_bake_stage s)
{
    return (s >= 0 && s < BN_STAGE_COUNT) ? stage_names[s] : "?";
}

/* A field's value: 0 -> def, BN_BAKE_ZERO -> 0, else itself. */
static double pick(double v, double def) { return v == 0 ? def : (v == BN_BAKE_ZERO ? 0 : v); }

/* The public desc (zero: the default, sentinels) as the values the stages
 * read (vpl_out, vpl_bake: 0 = every VPL). Idempotent: the defaults are
 * values that resolve to themselves. */
static void resolve_desc(const bn_bake_desc *in, bn_bake_desc *d)
{
    *d = *in;
    d->sky_scale = pick(in->sky_scale, 1.0);
    if (in->default_base_color[0] == 0 && in->default_base_color[1] == 0 && in->default_base_color[2] == 0)
        d->default_base_color[0] = d->default_base_color[1] = d->default_base_color[2] = 0.5;
    else
        for (int k = 0; k < 3; k++)
            d->default_base_color[k] = pick(in->default_base_color[k], 0.0);
    d->default_metallic = pick(in->default_metallic, 0.0);
    d->default_roughness = pick(in->default_roughness, 1.0);
    d->fresnel_error = pick(in->fresnel_error, 0.005);
    d->vpl_paths = (long)pick((double)in->vpl_paths, 20000);
    d->vpl_depth = (int)pick(in->vpl_depth, 4);
    d->vpl_out = in->vpl_out == 0 ? 1024 : (in->vpl_out == BN_BAKE_ALL ? 0 : in->vpl_out);
    d->vpl_bake = in->vpl_bake == 0 ? 4096 : (in->vpl_bake == BN_BAKE_ALL ? 0 : in->vpl_bake);
    d->vpl_threshold = pick(in->vpl_threshold, BN_VPL_TAU_BAKE);
    d->visibility = in->visibility == BN_VPL_DEFAULT ? BN_VPL_ROULETTE : in->visibility;
    d->probe_spp = in->probe_spp == 0 ? 4 : in->probe_spp;
    d->seed = in->seed == 0 ? 1 : (in->seed == (unsigned long)BN_BAKE_ZERO ? 0 : in->seed);
}

void bn_bake_desc_defaults(bn_bake_desc *d)
{
    bn_bake_desc zero;
    memset(&zero, 0, sizeof zero);
    resolve_desc(&zero, d);
}

void bn_bake_cancel(void) { scn_cancel(); }

static int same_file(const char *a, const char *b)
{
    char ra[PATH_MAX], rb[PATH_MAX];
    if (!realpath(a, ra) || !realpath(b, rb))
        return 0;
    return strcmp(ra, rb) == 0;
}

static bn_result check_desc(const bn_bake_desc *d, bn_error *err)
{
    if (!d->input || !d->output)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "an input and an output are required");
    if (same_file(d->input, d->output) || strcmp(d->input, d->output) == 0)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: refusing to overwrite the input", d->output);
    bn_result clash = bake_output_check_clash(d->input, d->output, err);
    if (clash != BN_OK)
        return clash;
    if (d->report && same_file(d->input, d->report))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: refusing to overwrite the input", d->report);
    if (!(d->fresnel_error >= 0) || d->vpl_paths < 0 || d->vpl_depth < 0 || d->vpl_out < 0 || d->vpl_bake < 0 || !(d->vpl_threshold >= 0) ||
        d->probe_size < 0 || d->probe_size > BN_EXR_MAX_FACE || (d->probe_size & (d->probe_size - 1)) ||
        d->probe_spp < 1 || !(d->vpl_clamp >= 0) || !(d->sky_scale >= 0) ||
        (d->visibility != BN_VPL_FULL && d->visibility != BN_VPL_WARD && d->visibility != BN_VPL_ROULETTE) ||
        (int)d->specular < 0 || d->specular > BN_BAKE_SPECULAR_ALWAYS)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "an option is out of range");
    return BN_OK;
}

/* Create the output's folder (and its parents) when missing. */
static bn_result make_output_dir(const char *out, bn_error *err)
{
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s", out);
    char *slash = strrchr(dir, '/');
    if (!slash || slash == dir)
        return BN_OK;
    *slash = '\0';
    for (char *p = dir + 1; ; p++) {
        if (*p == '/' || *p == '\0') {
            char saved = *p;
            *p = '\0';
            if (mkdir(dir, 0755) != 0 && errno != EEXIST)
                return bn_error_set(err, BN_ERR_IO, "%s: cannot create the folder: %s", dir, strerror(errno));
            *p = saved;
            if (!saved)
                break;
        }
    }
    return BN_OK;
}

static double peak_rss_mb(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return 0;
    return (double)ru.ru_maxrss / 1024.0; /* Linux: kilobytes */
}

bn_result bn_bake(const bn_bake_desc *d, bn_bake_stats *stats, bn_error *err)
{
    bn_bake_stats local;
    if (!stats)
        stats = &local;
    memset(stats, 0, sizeof *stats);
    stats->failed_stage = BN_STAGE_COUNT;
    bn_bake_desc rd;
    resolve_desc(d, &rd);
    d = &rd;
    bn_result r = check_desc(d, err);
    if (r != BN_OK)
        return r;
    bake_ctx c;
    memset(&c, 0, sizeof c);
    c.desc = d;
    c.stats = stats;
    c.threads = scn_thread_count(d->threads);
    double t0 = bn_time_now();
    scn_radiance *rad = NULL;
    for (int s = 0; s < BN_STAGE_COUNT && r == BN_OK; s++) {
        double ts = bn_time_now();
        bake_progress(&c, (bn_bake_stage)s, 0, 1);
        bn_fault_stage(stage_names[s]);
        switch (s) {
        case BN_STAGE_LOAD: r = bake_load(&c, err); break;
        case BN_STAGE_ANALYSE: r = bake_analyse(&c, err); break;
        case BN_STAGE_VPL: r = bake_vpl(&c, err); break;
        case BN_STAGE_RADIANCE:
            r = scn_radiance_prepare(&c.level.scene, &c.vpls_all, c.vpl_clamp, d->visibility, d->vpl_threshold, &rad, err);
            break;
        case BN_STAGE_PROBE: r = bake_probes(&c, rad, err); break;
        case BN_STAGE_WRITE:
            r = make_output_dir(d->output, err);
            if (r == BN_OK && d->report)
                r = make_output_dir(d->report, err);
            if (r == BN_OK)
                r = bake_write(&c, err);
            break;
        }
        if (r == BN_OK && scn_cancelled())
            r = bn_error_set(err, BN_ERR_INTERRUPTED, "interrupted");
        if (r != BN_OK)
            stats->failed_stage = s;
        if (r != BN_OK && c.switched)
            break; /* the new output is in place: say so below */
        stats->stage[s].seconds = bn_time_now() - ts;
        bake_progress(&c, (bn_bake_stage)s, 1, 1);
        if (r == BN_OK)
            bake_log(&c, 1, "%s: %.3f s%s", stage_names[s], stats->stage[s].seconds, "");
    }
    /* what the output is now (docs/conventions.md "Output files") */
    const char *state = c.switched ? "the new output is complete"
                        : c.had_previous || access(d->output, F_OK) == 0 ? "the previous output is intact"
                                                                          : "no output was written";
    if (r == BN_ERR_INTERRUPTED) {
        bn_atomic_abort_all();
        bn_error_set(err, BN_ERR_INTERRUPTED, "interrupted%s: %s", c.switched ? " after the switch" : "", state);
    } else if (r != BN_OK && stats->failed_stage == BN_STAGE_WRITE) {
        char msg[sizeof err->msg];
        snprintf(msg, sizeof msg, "%s", err->msg);
        bn_error_set(err, r, "%s; %s", msg, state);
    }
    stats->peak_rss_mb = peak_rss_mb();
    if (r == BN_OK && d->report)
        r = bake_report_write(&c, err);
    (void)t0;
    scn_radiance_free(rad);
    bake_ctx_free(&c);
    return r;
}
