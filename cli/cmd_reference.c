/* cmd_reference.c: `burnish reference FILE -o OUT.exr|OUT.png [options]`: the
 * reference renderer (bn_reference.h) for the frame `burnish render` draws:
 * the same camera (the runtime's camera code, bn_rt_camera_*, on the asset
 * loaded without GL) and the same animation sampling (bn_rt_asset_node_world
 * at --time). Progress bar on stderr; outputs written atomically. */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "bn/bn_atomic.h"
#include "bn/bn_reference.h"
#include "bn/bn_runtime.h"
#include "cli.h"
#include "cli_render.h"

static const char help[] =
    "usage: burnish reference FILE.gltf|.glb -o OUT.exr|OUT.png [options]\n"
    "\n"
    "Path-traces (Embree) the frame `burnish render` draws of a baked level: the\n"
    "same camera and animation time; dynamic metals with GGX and the exact conductor\n"
    "Fresnel (the spectral truth of the measured metal, else the material's n, k),\n"
    "importance-sampled with multiple importance sampling against the lights; the\n"
    "static scene's radiance from the baker's own code (the bake's VPLs rebuilt from\n"
    "the file's bake settings), so a runtime image minus the reference is the\n"
    "runtime's approximation alone. --full path-traces the static scene as well\n"
    "(true global illumination: minus the default, the bake's own error).\n"
    "\n"
    "  -o, --output FILE     .exr: linear radiance (FLOAT RGB); .png: 8-bit sRGB (exposure, clamp)\n"
    "  --spp N               samples per pixel (default 64)\n"
    "  --size WxH            frame size (default 512x512)\n"
    "  --camera N            the asset's camera N (default 0; without cameras the scene is framed)\n"
    "  --look-at EX,EY,EZ,TX,TY,TZ[,UX,UY,UZ]\n"
    "                        a camera at E looking at T (up U, default +Y)\n"
    "  --yfov DEG            vertical field of view (default: the camera's, or 45)\n"
    "  --frame-metal         keep the camera's direction, frame the first dynamic metal\n"
    "  --time T              animation time in seconds (default 0)\n"
    "  --seed S              random seed (default 1; the image is a function of the seed)\n"
    "  --full                path-trace the static scene too (default: L_s from the bake's code)\n"
    "  --max-depth N         metal vertices per path (default 8; --full: 16 diffuse bounces)\n"
    "  --metal-only          trace only the pixels that see a dynamic metal (the rest black)\n"
    "  --jitter              sample uniformly within each pixel (default: the pixel centre,\n"
    "                        the sample the rasterizer takes)\n"
    "  --sky FILE.exr        the lat-long sky the bake used (the baked file names it only)\n"
    "  --sky-scale S         its scale (default: the bake's)\n"
    "  --background B        sky (default) or black: pixels whose primary rays all leave the\n"
    "                        level are black, as `burnish render` draws them (it draws no sky)\n"
    "  --exposure E          multiply the radiance before the PNG encoding (default 1)\n"
    "  --threads N           worker threads (default: all cores)\n"
    "  --data-dir DIR        measured metals and CIE tables (spectral Fresnel truth)\n"
    "  --allow-outside-uris  allow URIs that resolve outside the asset's folder\n"
    "                        (absolute, ../, symlinks); still only regular files\n"
    BN_CLI_MAX_MEMORY_HELP
    "  -q, --quiet           no progress bar, no summary\n"
    "  -h, --help\n"
    "\n"
    "exit codes: 0 done, 1 usage, 2 the asset cannot be read, 3 the asset is invalid,\n"
    "4 the output cannot be written, 5 internal error or interrupted.\n";

enum {
    O_SPP = 256, O_SEED, O_FULL, O_DEPTH, O_METAL_ONLY,
    O_JITTER, O_SKY, O_SKY_SCALE, O_BACKGROUND, O_EXPOSURE, O_THREADS, O_DATA, O_OUTSIDE, O_MAXMEM
};

typedef struct ui {
    int quiet, tty, last_pct;
} ui;

static void on_progress(void *user, int done, int total)
{
    ui *u = user;
    if (u->quiet || !u->tty)
        return;
    int pct = total > 0 ? (int)(100.0 * done / total) : 100;
    if (pct == u->last_pct)
        return;
    u->last_pct = pct;
    bn_cli_progress_bar("reference", pct, done >= total);
}

static void on_log(void *user, const char *line)
{
    ui *u = user;
    if (!u->quiet)
        fprintf(stderr, "%s reference: %s\n", bn_cli_prog, line);
}

static void on_signal(int sig)
{
    (void)sig;
    bn_ref_cancel();
}

int bn_cmd_reference(int argc, char **argv)
{
    static const struct option opts[] = {
        {"output", required_argument, 0, 'o'}, BN_CLI_VIEW_OPTIONS, {"spp", required_argument, 0, O_SPP},
        {"seed", required_argument, 0, O_SEED},    {"full", no_argument, 0, O_FULL},
        {"max-depth", required_argument, 0, O_DEPTH}, {"metal-only", no_argument, 0, O_METAL_ONLY},
        {"jitter", no_argument, 0, O_JITTER},      {"sky", required_argument, 0, O_SKY},
        {"sky-scale", required_argument, 0, O_SKY_SCALE}, {"exposure", required_argument, 0, O_EXPOSURE},
        {"background", required_argument, 0, O_BACKGROUND},
        {"threads", required_argument, 0, O_THREADS}, {"data-dir", required_argument, 0, O_DATA},
        {"allow-outside-uris", no_argument, 0, O_OUTSIDE},
        {"max-memory", required_argument, 0, O_MAXMEM}, {"quiet", no_argument, 0, 'q'},
        {"help", no_argument, 0, 'h'},             {0, 0, 0, 0},
    };
    const char *cmd = "reference", *out = NULL, *data = NULL;
    int w = 512, h = 512, black_background = 0;
    double t = 0.0, exposure = 1.0, seed_d = 1.0;
    bn_bench_camera_opts cam_opts;
    memset(&cam_opts, 0, sizeof cam_opts);
    cam_opts.camera = -1;
    bn_ref_scene_desc sd;
    bn_ref_scene_desc_defaults(&sd);
    bn_ref_frame_desc fd;
    bn_ref_frame_desc_defaults(&fd);
    ui u = {0, isatty(2), -1};
    int c, v;
    optind = 0; /* glibc: 0 also drops a previous parse's state (bn_cli_parse_only) */
    while ((c = getopt_long(argc, argv, "o:qh", opts, NULL)) != -1) {
        switch (c) {
        case 'o': out = optarg; break;
        case O_SPP: if (!bn_cli_parse_int(cmd, "--spp", optarg, 1, 1 << 20, &fd.spp)) return BN_EXIT_USAGE; break;
        case O_SEED: if (!bn_cli_parse_double(cmd, "--seed", optarg, 0, 9007199254740992.0, &seed_d) || seed_d != floor(seed_d)) {
                if (seed_d != floor(seed_d))
                    bn_cli_error(cmd, "--seed: expected a non-negative integer, got \"%s\"", optarg);
                return BN_EXIT_USAGE;
            }
            break;
        case O_FULL: fd.full = 1; break;
        case O_DEPTH: if (!bn_cli_parse_int(cmd, "--max-depth", optarg, 1, 1024, &fd.max_depth)) return BN_EXIT_USAGE; break;
        case O_METAL_ONLY: fd.metal_only = 1; break;
        case O_JITTER: fd.jitter = 1; break;
        case O_SKY: sd.sky = optarg; break;
        case O_SKY_SCALE: if (!bn_cli_parse_double(cmd, "--sky-scale", optarg, 1e-12, 1e12, &sd.sky_scale)) return BN_EXIT_USAGE; break;
        case O_BACKGROUND:
            if (strcmp(optarg, "sky") != 0 && strcmp(optarg, "black") != 0) {
                bn_cli_error(cmd, "--background: expected sky or black, got \"%s\"", optarg);
                return BN_EXIT_USAGE;
            }
            black_background = strcmp(optarg, "black") == 0;
            break;
        case O_EXPOSURE: if (!bn_cli_parse_double(cmd, "--exposure", optarg, 1e-9, 1e9, &exposure)) return BN_EXIT_USAGE; break;
        case O_THREADS: if (!bn_cli_parse_int(cmd, "--threads", optarg, 1, 256, &sd.threads)) return BN_EXIT_USAGE; break;
        case O_DATA: data = optarg; break;
        case O_OUTSIDE: sd.allow_outside_uris = 1; break;
        case O_MAXMEM: if (!bn_cli_parse_memory(cmd, optarg, &sd.max_memory)) return BN_EXIT_USAGE; break;
        case 'q': u.quiet = 1; break;
        case 'h': fputs(help, stdout); return BN_EXIT_OK;
        default:
            v = bn_cli_parse_view_opt(cmd, c, optarg, &w, &h, &cam_opts, &t);
            if (v > 0)
                break;
            if (v == 0)
                fputs(help, stderr);
            return BN_EXIT_USAGE;
        }
    }
    int exr = 0;
    const char *file = bn_cli_render_operands(cmd, argc, argv, optind, out, 1, &cam_opts, &exr);
    if (!file)
        return BN_EXIT_USAGE;
    if (bn_cli_parse_only)
        return BN_EXIT_OK;
    if (sd.sky && access(sd.sky, R_OK) != 0) {
        bn_cli_error(cmd, "--sky %s: cannot be read", sd.sky);
        return BN_EXIT_INPUT;
    }
    fd.seed = seed_d ? (uint64_t)seed_d : BN_REF_SEED_ZERO;

    int rc = BN_EXIT_INTERNAL;
    bn_error err = {0};
    bn_rt_asset *asset = NULL;
    bn_ref_scene *scene = NULL;
    bn_ref_image im;
    memset(&im, 0, sizeof im);
    unsigned char *ldr = NULL;
    /* the runtime's view of the asset without GL: cameras, animations */
    bn_bench_warn_ctx wc = {cmd, 1, 0, NULL};
    if ((rc = bn_cli_load_asset(cmd, NULL, file, sd.allow_outside_uris, &wc, &asset)) != BN_EXIT_OK)
        goto done;
    rc = BN_EXIT_INTERNAL;
    bn_result r;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sd.input = file;
    sd.data_dir = bn_cli_data_dir(data);
    sd.log = on_log;
    sd.user = &u;
    r = bn_ref_scene_open(&sd, &scene, &err);
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s", err.msg);
        rc = r == BN_ERR_INTERRUPTED ? BN_EXIT_INTERNAL : bn_cli_exit_code(r);
        goto done;
    }
    /* the camera: --frame-metal frames the first dynamic metal the reference sees
     * (the runtime asset without GL has no probes to tell its metals) */
    int frame_metal = cam_opts.frame_metal;
    cam_opts.frame_metal = 0;
    bn_rt_camera cam;
    r = bn_bench_camera(asset, &cam_opts, t, (double)w / (double)h, &cam, &err);
    if (r == BN_OK && frame_metal) {
        int node = bn_ref_scene_first_metal_node(scene);
        double mn[3], mx[3];
        if (node < 0 || !bn_rt_asset_node_bounds(asset, node, t, mn, mx))
            r = bn_error_set(&err, BN_ERR_INVALID, "--frame-metal: the asset has no dynamic metal");
        else
            bn_rt_camera_frame_bounds(&cam, mn, mx, 0.8, (double)w / (double)h);
    }
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s: %s", file, err.msg);
        rc = r == BN_ERR_INVALID_ARG ? BN_EXIT_USAGE : BN_EXIT_INVALID;
        goto done;
    }
    bn_bench_ref_view cu = {&cam, asset, t};
    fd.width = w;
    fd.height = h;
    fd.ray = bn_bench_ref_cam_ray;
    fd.ray_user = &cu;
    fd.node_world = bn_bench_ref_node_world;
    fd.node_user = &cu;
    fd.time = t; /* the morph weights of posed meshes, at the time of the node matrices */
    fd.znear = cam.znear > 0 ? cam.znear : 0.0;
    fd.forward = cam.forward;
    fd.progress = on_progress;
    fd.progress_user = &u;
    bn_ref_stats st;
    r = bn_ref_render(scene, &fd, &im, &st, &err);
    if (r != BN_OK) {
        if (u.tty && !u.quiet)
            fputc('\n', stderr);
        bn_cli_error(cmd, "%s", err.msg);
        rc = r == BN_ERR_INVALID_ARG ? BN_EXIT_USAGE : BN_EXIT_INTERNAL;
        goto done;
    }
    if (black_background) /* alpha 0: every primary ray of the pixel escaped */
        for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
            if (im.rgba[4 * i + 3] <= 0.0f)
                im.rgba[4 * i] = im.rgba[4 * i + 1] = im.rgba[4 * i + 2] = 0.0f;
    if (exr) {
        r = bn_rt_write_exr_rgba32f(out, w, h, im.rgba, &err);
    } else {
        size_t n = (size_t)w * (size_t)h;
        ldr = malloc(n * 4);
        if (!ldr) {
            bn_cli_error(cmd, "out of memory");
            goto done;
        }
        for (size_t i = 0; i < n; i++) {
            for (int k = 0; k < 3; k++)
                ldr[4 * i + k] = bn_bench_srgb8(exposure * im.rgba[4 * i + k]);
            ldr[4 * i + 3] = 255;
        }
        r = bn_rt_write_png_rgba8(out, w, h, ldr, &err);
    }
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s", err.msg);
        rc = BN_EXIT_OUTPUT;
        goto done;
    }
    if (!u.quiet) {
        bn_ref_scene_info info;
        bn_ref_scene_get_info(scene, &info);
        printf("wrote %s (%dx%d, %s, %d spp, seed %llu, %s): %.2f s, %.3g rays, %.3g L_s evaluations, "
               "%zu metal pixels; %zu static + %zu dynamic triangles, %d metal material%s (%d spectral), "
               "%zu VPLs (bake seed %lu%s)\n",
               out, w, h, exr ? "linear EXR" : "sRGB PNG", fd.spp, (unsigned long long)fd.seed,
               fd.full ? "full path tracing" : "L_s from the bake's code", st.seconds, st.rays, st.radiance_evals,
               st.metal_pixels, info.static_triangles, info.dynamic_triangles, info.metal_materials,
               info.metal_materials == 1 ? "" : "s", info.spectral_metals, info.vpls, info.seed,
               info.bake_settings ? ", the file's bake settings" : ", no bake settings in the file: defaults");
        if (st.bad_samples > 0)
            printf("warning: %.0f non-finite samples were dropped\n", st.bad_samples);
    }
    rc = BN_EXIT_OK;
done:
    free(ldr);
    bn_ref_image_free(&im);
    bn_ref_scene_close(scene);
    bn_rt_asset_free(asset);
    return rc;
}
