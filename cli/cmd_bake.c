/* cmd_bake.c: `burnish bake LEVEL -o OUT [options]`: argument parsing,
 * progress, signals and the closing summary around bn_bake(). */
#define _XOPEN_SOURCE 700 /* sigaction */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bn/bn_atomic.h"
#include "bn/bn_bake.h"
#include "bn/bn_gltf.h"
#include "cli.h"

static const char help[] =
    "usage: burnish bake LEVEL.gltf|.glb -o OUT.gltf|.glb [options]\n"
    "\n"
    "Bakes, for a glTF 2.0 level's static scene, a probe per dynamic object (radiance\n"
    "+ distance cube map, its box mip chain, optionally a GGX chain; one per instance\n"
    "of an instanced node; a small diffuse-only one for an object without metal),\n"
    "the virtual point lights of its light, and fitted Fresnel for every metal,\n"
    "into the glTF under the BURNISH_metals extension. The input is never modified.\n"
    "\n"
    "  -o, --output FILE        the baked .gltf or .glb (a .glb holds its probe EXRs: one file;\n"
    "                           a .gltf writes them next to it)\n"
    "  --embed, --no-embed      probe EXRs inside the output (bufferViews) or next to it, either format\n"
    "  -r, --report FILE        a JSON report: settings, per-stage timing, what was baked or skipped\n"
    "  --dynamic SELECTOR       make nodes dynamic (repeatable); SELECTOR is one of\n"
    "                             GLOB        node names matching the glob ('*': every node, named or not)\n"
    "                             #N          the node of index N\n"
    "                             mesh:GLOB   the nodes whose mesh's name matches the glob\n"
    "                             /nodes/N    a JSON pointer to a node\n"
    "                           a node's subtree moves with it. A selector that matches no node of the\n"
    "                           default scene is an error (exit 1) unless the level marks dynamic nodes\n"
    "                           itself; nodes with BURNISH_metals {\"dynamic\": true} and animated nodes\n"
    "                           are dynamic anyway. The summary and -r report list what each matched\n"
    "  --metal MATERIAL=SYMBOL  use a measured metal (Ag Al Au Co Cr Cu Fe Mo Ni Pb Pd Pt Ti V W Zn)\n"
    "                           for a material (name or index; repeatable)\n"
    "  --default-material SPEC  material of primitives without one: \"grey\" or r,g,b[,metallic[,roughness]]\n"
    "                           (default: glTF's default, a rough white metal)\n"
    "  --sky FILE.exr           lat-long HDR sky for rays that leave the level (OpenEXR convention, +Y up)\n"
    "  --sky-scale S            multiply the sky (default 1)\n"
    "  --fresnel-error E        error budget of the fitted Fresnel (default 0.005)\n"
    "  --probe-size N           face size of the probes' level 0 (power of two in 1..2048; default from\n"
    "                           the needs)\n"
    "  --probe-spp N            rays per level-0 texel (default 4)\n"
    "  --probe-at NODE=x,y,z    reference point of a dynamic object's probe (default: its bounds' centre)\n"
    "  --specular auto|0|1      write the GGX-prefiltered chain (default auto: for rough metals)\n"
    "  --vpl-paths N            light paths traced (default 20000)\n"
    "  --vpl-depth D            maximum diffuse bounces per path (default 4)\n"
    "  --vpl-out N              VPLs written after clustering (default 1024; 0 = all)\n"
    "  --vpl-bake N             bounce VPLs the bake itself evaluates, clustered (default 4096; 0 = all)\n"
    "  --vpl-clamp D            minimum distance of the geometry term (default 1% of the level's diagonal)\n"
    "  --vpl-threshold T        priority threshold tau of VPL shadow rays (default 0.02)\n"
    "  --visibility MODE        roulette (default: unbiased Russian roulette, p = min(1, c/(tau C))),\n"
    "                           ward (Ward 1991: trace until the rest is below tau; classic tau 0.1) or full\n"
    "  --static-gi              also write the VPL set for the static scene's indirect light (it is\n"
    "                           written anyway for rough dynamic metals and for a static scene lit\n"
    "                           by emissive triangles or a sky; --no-static-gi: only for the metals)\n"
    "  --compression MODE       output meshes: keep (default: the input's Draco, meshopt or quantization),\n"
    "                           none, draco (KHR_draco_mesh_compression) or meshopt (EXT_meshopt_compression)\n"
    "  --draco                  = --compression draco (--draco-fallback keeps uncompressed data too,\n"
    "                           also for meshopt)\n"
    "  --seed N                 random seed (default 1); the output is the same at any --threads\n"
    "  --threads N              worker threads (default: all cores)\n"
    "  --allow-outside-uris     allow URIs that resolve outside the level's folder\n"
    "                           (absolute, ../, symlinks); still only regular files\n"
    BN_CLI_MAX_MEMORY_HELP
    "  --data-dir DIR           measured metals and CIE tables\n"
    "  -q, --quiet              print nothing but errors\n"
    "  -v, --verbose            a line per stage and decision\n"
    "  -h, --help\n"
    "\n"
    "exit codes: 0 done, 1 usage, 2 the level cannot be read, 3 the level is invalid,\n"
    "4 an output cannot be written, 5 internal error or interrupted.\n";

/* What the --dynamic selectors matched: one line per selector, for the summary. */
typedef struct match_lines {
    char **text;             /* per selector */
    size_t *nodes;           /* nodes listed in text */
    size_t *count;           /* nodes matched */
    const char *const *sel;
    size_t n;
} match_lines;

typedef struct ui {
    int quiet, verbose, tty;
    int last_stage;
    int last_pct;
    match_lines m;
} ui;

enum { MATCH_LIST_MAX = 8 }; /* nodes named per selector in the summary; the report lists all */

static void on_match(void *user, const char *selector, int node, const char *name)
{
    match_lines *m = &((ui *)user)->m;
    for (size_t k = 0; k < m->n; k++) {
        if (m->sel[k] != selector)
            continue;
        m->count[k]++;
        if (m->nodes[k] >= MATCH_LIST_MAX)
            return;
        char item[128];
        snprintf(item, sizeof item, "%s#%d%s%.64s%s", m->nodes[k] ? ", " : "", node, name[0] ? " \"" : " (unnamed)",
                 name, name[0] ? "\"" : "");
        size_t old = m->text[k] ? strlen(m->text[k]) : 0, add = strlen(item);
        char *t = realloc(m->text[k], old + add + 1);
        if (!t)
            return;
        memcpy(t + old, item, add + 1);
        m->text[k] = t;
        m->nodes[k]++;
        return;
    }
}

static void on_progress(void *user, bn_bake_stage stage, double done, double total)
{
    ui *u = user;
    if (u->quiet)
        return;
    int pct = total > 0 ? (int)floor(100.0 * done / total) : 100;
    if (!u->tty) {
        if (done <= 0)
            fprintf(stderr, "bake: %s ...\n", bn_bake_stage_name(stage));
        return;
    }
    if ((int)stage == u->last_stage && pct == u->last_pct)
        return;
    u->last_stage = (int)stage;
    u->last_pct = pct;
    bn_cli_progress_bar(bn_bake_stage_name(stage), pct, done >= total);
}

static void on_log(void *user, int verbose, const char *line)
{
    ui *u = user;
    if (u->quiet || (verbose && !u->verbose))
        return;
    if (u->tty && u->last_pct >= 0 && u->last_pct < 100)
        fputc('\n', stderr);
    fprintf(stderr, "%s\n", line);
}

static void on_signal(int sig)
{
    (void)sig;
    bn_bake_cancel();
}

static int parse_default_material(const char *s, bn_bake_desc *d)
{
    if (strcmp(s, "grey") == 0 || strcmp(s, "gray") == 0) {
        d->default_base_color[0] = d->default_base_color[1] = d->default_base_color[2] = 0.5;
        d->default_metallic = 0.0;
        d->default_roughness = 1.0;
        d->default_material = 1;
        return 1;
    }
    double v[5] = {0.5, 0.5, 0.5, 0.0, 1.0};
    int n = 0;
    const char *p = s;
    while (n < 5) { /* r,g,b[,metallic[,roughness]]: numbers only, nothing after them */
        char *end;
        errno = 0;
        v[n] = strtod(p, &end);
        if (end == p || errno)
            return 0;
        n++;
        p = end;
        if (*p != ',')
            break;
        p++;
    }
    if (n < 3 || *p != '\0')
        return 0;
    for (int i = 0; i < 5; i++)
        if (!(v[i] >= 0 && v[i] <= 1))
            return 0;
    for (int i = 0; i < 3; i++) /* bn_bake.h: 0 is the default, BN_BAKE_ZERO is 0 */
        d->default_base_color[i] = v[i] ? v[i] : BN_BAKE_ZERO;
    d->default_metallic = v[3];
    d->default_roughness = v[4] ? v[4] : BN_BAKE_ZERO;
    d->default_material = 1;
    return 1;
}

/* NODE=x,y,z: three finite numbers within the world-space limit (BN_GLTF_MAX_COORD,
 * docs/conventions.md §4.2), nothing after them. */
static int probe_at_ok(const char *s)
{
    const char *p = strchr(s, '=');
    if (!p || p == s)
        return 0;
    p++;
    for (int k = 0; k < 3; k++) {
        char *end;
        errno = 0;
        double v = strtod(p, &end);
        if (end == p || errno || !(fabs(v) <= BN_GLTF_MAX_COORD))
            return 0;
        p = end;
        if (k < 2 && *p++ != ',')
            return 0;
    }
    return *p == '\0';
}

static int push(const char ***list, size_t *n, const char *s)
{
    const char **l = realloc((void *)*list, (*n + 1) * sizeof *l);
    if (!l)
        return 0;
    l[(*n)++] = s;
    *list = l;
    return 1;
}

enum {
    O_SKY = 256, O_SKY_SCALE, O_DYNAMIC, O_METAL, O_DEFMAT, O_FERR, O_PSIZE, O_PSPP, O_PAT, O_SPEC, O_VPATHS,
    O_VDEPTH, O_VOUT, O_VBAKE, O_VCLAMP, O_VTHR, O_VIS, O_SGI, O_NO_SGI, O_DRACO, O_DRACOFB, O_SEED, O_THREADS, O_OUTSIDE, O_MAXMEM, O_DATA,
    O_COMPRESSION, O_EMBED, O_NOEMBED
};

int bn_cmd_bake(int argc, char **argv)
{
    static const struct option opts[] = {
        {"output", required_argument, 0, 'o'}, {"report", required_argument, 0, 'r'},
        {"sky", required_argument, 0, O_SKY}, {"sky-scale", required_argument, 0, O_SKY_SCALE},
        {"dynamic", required_argument, 0, O_DYNAMIC}, {"metal", required_argument, 0, O_METAL},
        {"default-material", required_argument, 0, O_DEFMAT}, {"fresnel-error", required_argument, 0, O_FERR},
        {"probe-size", required_argument, 0, O_PSIZE}, {"probe-spp", required_argument, 0, O_PSPP},
        {"probe-at", required_argument, 0, O_PAT}, {"specular", required_argument, 0, O_SPEC},
        {"vpl-paths", required_argument, 0, O_VPATHS}, {"vpl-depth", required_argument, 0, O_VDEPTH},
        {"vpl-out", required_argument, 0, O_VOUT}, {"vpl-bake", required_argument, 0, O_VBAKE},
        {"vpl-clamp", required_argument, 0, O_VCLAMP},
        {"vpl-threshold", required_argument, 0, O_VTHR}, {"visibility", required_argument, 0, O_VIS},
        {"static-gi", no_argument, 0, O_SGI}, {"no-static-gi", no_argument, 0, O_NO_SGI},
        {"draco", no_argument, 0, O_DRACO},
        {"draco-fallback", no_argument, 0, O_DRACOFB}, {"seed", required_argument, 0, O_SEED},
        {"compression", required_argument, 0, O_COMPRESSION}, {"embed", no_argument, 0, O_EMBED},
        {"no-embed", no_argument, 0, O_NOEMBED},
        {"threads", required_argument, 0, O_THREADS}, {"allow-outside-uris", no_argument, 0, O_OUTSIDE},
        {"max-memory", required_argument, 0, O_MAXMEM},
        {"data-dir", required_argument, 0, O_DATA}, {"quiet", no_argument, 0, 'q'},
        {"verbose", no_argument, 0, 'v'}, {"help", no_argument, 0, 'h'}, {0, 0, 0, 0},
    };
    bn_bake_desc d;
    bn_bake_desc_defaults(&d);
    const char **dyn = NULL, **met = NULL, **pat = NULL;
    const char *data = NULL;
    ui u = {0, 0, isatty(2), -1, -1, {0}};
    int c, ival, rc = BN_EXIT_USAGE;
    double dval;
    optind = 0; /* glibc: 0 also drops a previous parse's state (bn_cli_parse_only) */
    while ((c = getopt_long(argc, argv, "o:r:qvh", opts, NULL)) != -1) {
        switch (c) {
        case 'o': d.output = optarg; break;
        case 'r': d.report = optarg; break;
        case O_SKY: d.sky = optarg; break;
        case O_SKY_SCALE:
            if (!bn_cli_parse_double("bake", "--sky-scale", optarg, 0, 1e12, &d.sky_scale)) goto out;
            d.sky_scale = d.sky_scale == 0 ? BN_BAKE_ZERO : d.sky_scale;
            break;
        case O_DYNAMIC: if (!push(&dyn, &d.dynamic_count, optarg)) goto oom; break;
        case O_METAL:
            if (!strchr(optarg, '=')) {
                bn_cli_error("bake", "--metal: expected MATERIAL=SYMBOL, got \"%s\"", optarg);
                goto out;
            }
            if (!push(&met, &d.metal_count, optarg)) goto oom;
            break;
        case O_PAT:
            if (!probe_at_ok(optarg)) {
                bn_cli_error("bake", "--probe-at: expected NODE=x,y,z with |x|, |y|, |z| <= %g (the world-space limit), "
                                     "got \"%s\"",
                             BN_GLTF_MAX_COORD, optarg);
                goto out;
            }
            if (!push(&pat, &d.probe_at_count, optarg)) goto oom;
            break;
        case O_DEFMAT:
            if (!parse_default_material(optarg, &d)) {
                bn_cli_error("bake", "--default-material: expected \"grey\" or r,g,b[,metallic[,roughness]] in [0, 1], got \"%s\"", optarg);
                goto out;
            }
            break;
        case O_FERR:
            if (!bn_cli_parse_double("bake", "--fresnel-error", optarg, 0, 1, &d.fresnel_error)) goto out;
            d.fresnel_error = d.fresnel_error == 0 ? BN_BAKE_ZERO : d.fresnel_error;
            break;
        case O_PSIZE:
            /* 2048: its chain (6 faces x 2048^2 x 4 floats, 4/3 for the mips) is 0.5 GiB, half the
             * default memory budget (docs/conventions.md "Memory budget") */
            if (!bn_cli_parse_int("bake", "--probe-size", optarg, 1, 2048, &ival)) goto out;
            if (ival & (ival - 1)) {
                bn_cli_error("bake", "--probe-size: %d is not a power of two", ival);
                goto out;
            }
            d.probe_size = ival;
            break;
        case O_PSPP: if (!bn_cli_parse_int("bake", "--probe-spp", optarg, 1, 4096, &d.probe_spp)) goto out; break;
        case O_SPEC:
            if (strcmp(optarg, "auto") == 0) d.specular = BN_BAKE_SPECULAR_AUTO;
            else if (strcmp(optarg, "0") == 0) d.specular = BN_BAKE_SPECULAR_NEVER;
            else if (strcmp(optarg, "1") == 0) d.specular = BN_BAKE_SPECULAR_ALWAYS;
            else {
                bn_cli_error("bake", "--specular: expected auto, 0 or 1, got \"%s\"", optarg);
                goto out;
            }
            break;
        case O_VPATHS:
            if (!bn_cli_parse_int("bake", "--vpl-paths", optarg, 0, 1000000000, &ival)) goto out;
            d.vpl_paths = ival ? ival : BN_BAKE_ZERO;
            break;
        case O_VDEPTH:
            if (!bn_cli_parse_int("bake", "--vpl-depth", optarg, 0, 64, &d.vpl_depth)) goto out;
            d.vpl_depth = d.vpl_depth ? d.vpl_depth : BN_BAKE_ZERO;
            break;
        case O_VOUT:
            if (!bn_cli_parse_int("bake", "--vpl-out", optarg, 0, 1 << 24, &d.vpl_out)) goto out;
            d.vpl_out = d.vpl_out ? d.vpl_out : BN_BAKE_ALL;
            break;
        case O_VBAKE:
            if (!bn_cli_parse_int("bake", "--vpl-bake", optarg, 0, 1 << 24, &d.vpl_bake)) goto out;
            d.vpl_bake = d.vpl_bake ? d.vpl_bake : BN_BAKE_ALL;
            break;
        case O_VCLAMP: if (!bn_cli_parse_double("bake", "--vpl-clamp", optarg, 0, 1e12, &d.vpl_clamp)) goto out; break;
        case O_VTHR:
            if (!bn_cli_parse_double("bake", "--vpl-threshold", optarg, 0, 1, &d.vpl_threshold)) goto out;
            d.vpl_threshold = d.vpl_threshold == 0 ? BN_BAKE_ZERO : d.vpl_threshold;
            break;
        case O_VIS:
            ival = bn_vpl_mode_from_name(optarg);
            if (ival != BN_VPL_ROULETTE && ival != BN_VPL_WARD && ival != BN_VPL_FULL) {
                bn_cli_error("bake", "--visibility: expected roulette, ward or full, got \"%s\"", optarg);
                goto out;
            }
            d.visibility = (bn_vpl_mode)ival;
            break;
        case O_SGI: d.static_gi = BN_BAKE_STATIC_GI_ON; break;
        case O_NO_SGI: d.static_gi = BN_BAKE_STATIC_GI_OFF; break;
        case O_DRACO: d.draco = 1; break;
        case O_DRACOFB: d.draco = d.compression == BN_GLTF_COMPRESS_KEEP; d.draco_fallback = 1; break;
        case O_COMPRESSION:
            if (!strcmp(optarg, "keep")) d.compression = BN_GLTF_COMPRESS_KEEP;
            else if (!strcmp(optarg, "none")) d.compression = BN_GLTF_COMPRESS_NONE;
            else if (!strcmp(optarg, "draco")) d.compression = BN_GLTF_COMPRESS_DRACO;
            else if (!strcmp(optarg, "meshopt")) d.compression = BN_GLTF_COMPRESS_MESHOPT;
            else {
                bn_cli_error("bake", "--compression: expected keep, none, draco or meshopt, got \"%s\"", optarg);
                goto out;
            }
            d.draco = d.compression == BN_GLTF_COMPRESS_DRACO;
            break;
        case O_EMBED: d.embed = 1; break;
        case O_NOEMBED: d.embed = BN_BAKE_ZERO; break;
        case O_SEED:
            if (!bn_cli_parse_double("bake", "--seed", optarg, 0, 4294967295.0, &dval)) goto out;
            d.seed = dval ? (unsigned long)dval : (unsigned long)BN_BAKE_ZERO;
            break;
        case O_THREADS: if (!bn_cli_parse_int("bake", "--threads", optarg, 0, 256, &d.threads)) goto out; break;
        case O_OUTSIDE: d.allow_outside_uris = 1; break;
        case O_MAXMEM: if (!bn_cli_parse_memory("bake", optarg, &d.max_memory)) goto out; break;
        case O_DATA: data = optarg; break;
        case 'q': u.quiet = 1; break;
        case 'v': u.verbose = 1; break;
        case 'h': fputs(help, stdout); rc = BN_EXIT_OK; goto out;
        default: fputs(help, stderr); goto out;
        }
    }
    if (optind + 1 != argc) {
        bn_cli_error("bake", optind >= argc ? "no level given (see burnish bake --help)" : "one level at a time");
        goto out;
    }
    d.input = argv[optind];
    if (!d.output) {
        bn_cli_error("bake", "-o OUT.gltf|.glb is required");
        goto out;
    }
    if (bn_cli_parse_only) {
        rc = BN_EXIT_OK;
        goto out;
    }
    d.dynamic = dyn;
    u.m.sel = dyn;
    u.m.n = d.dynamic_count;
    u.m.text = calloc(d.dynamic_count ? d.dynamic_count : 1, sizeof *u.m.text);
    u.m.nodes = calloc(d.dynamic_count ? d.dynamic_count : 1, sizeof *u.m.nodes);
    u.m.count = calloc(d.dynamic_count ? d.dynamic_count : 1, sizeof *u.m.count);
    if (!u.m.text || !u.m.nodes || !u.m.count)
        goto oom;
    d.dynamic_match = on_match;
    d.metal = met;
    d.probe_at = pat;
    d.data_dir = bn_cli_data_dir(data);
    d.progress = on_progress;
    d.log = on_log;
    d.user = &u;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    bn_bake_stats st;
    bn_error err = {0};
    bn_result r = bn_bake(&d, &st, &err);
    if (r != BN_OK) {
        bn_cli_error("bake", "%s", err.msg);
        if (r == BN_ERR_INVALID_ARG)
            rc = BN_EXIT_USAGE;
        else if (r == BN_ERR_INTERRUPTED)
            rc = BN_EXIT_INTERNAL;
        else if (st.failed_stage == BN_STAGE_WRITE && (r == BN_ERR_IO || r == BN_ERR_INVALID))
            rc = BN_EXIT_OUTPUT;
        else
            rc = bn_cli_exit_code(r);
        goto out;
    }
    if (!u.quiet) {
        double total = 0, rays = 0;
        for (int s = 0; s < BN_STAGE_COUNT; s++) {
            total += st.stage[s].seconds;
            rays += st.stage[s].rays;
        }
        printf("baked %s -> %s in %.2f s: %zu static triangles, %zu dynamic objects, %zu probes, %zu metal materials\n",
               d.input, d.output, total, st.static_triangles, st.dynamic_objects, st.probes, st.metal_materials);
        for (size_t k = 0; k < u.m.n; k++)
            printf("  --dynamic '%s': %zu node%s%s%s%s\n", u.m.sel[k], u.m.count[k], u.m.count[k] == 1 ? "" : "s",
                   u.m.count[k] ? ": " : " (the level marks its own dynamic nodes)", u.m.text[k] ? u.m.text[k] : "",
                   u.m.count[k] > u.m.nodes[k] ? ", ..." : "");
        printf("  VPLs: %zu baked, %zu written; VPL shadow rays %.0f traced, %.0f skipped by the priority scheme\n",
               st.vpls_baked, st.vpls_written, st.shadow_rays_traced, st.shadow_rays_skipped);
        for (int s = 0; s < BN_STAGE_COUNT; s++) {
            printf("  %-9s %8.3f s", bn_bake_stage_name((bn_bake_stage)s), st.stage[s].seconds);
            if (st.stage[s].rays > 0)
                printf("  %.2f Mrays, %.2f Mrays/s", st.stage[s].rays / 1e6,
                       st.stage[s].seconds > 0 ? st.stage[s].rays / 1e6 / st.stage[s].seconds : 0.0);
            putchar('\n');
        }
        (void)rays;
        printf("  outputs: %d files, %.1f KiB; peak memory %.0f MiB%s%s\n", st.files_written, st.output_bytes / 1024.0,
               st.peak_rss_mb, d.report ? "; report " : "", d.report ? d.report : "");
    }
    rc = BN_EXIT_OK;
    goto out;
oom:
    bn_cli_error("bake", "out of memory");
    rc = BN_EXIT_INTERNAL;
out:
    for (size_t k = 0; k < u.m.n && u.m.text; k++)
        free(u.m.text[k]);
    free(u.m.text);
    free(u.m.nodes);
    free(u.m.count);
    free((void *)dyn);
    free((void *)met);
    free((void *)pat);
    return rc;
}
