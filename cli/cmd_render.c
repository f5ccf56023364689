/* cmd_render.c: `burnish render FILE -o OUT.png|OUT.exr [options]`: one frame
 * of a (baked) glTF, headless through OSMesa (llvmpipe), written atomically;
 * --frames N also times N more frames. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "bn/bn_runtime.h"
#include "bn/bn_timer.h"
#include "cli.h"
#include "cli_render.h"

static const char help[] =
    "usage: burnish render FILE.gltf|.glb -o OUT.png|OUT.exr [options]\n"
    "\n"
    "Renders one frame of a glTF 2.0 asset headless (OSMesa, OpenGL 4.5 core on\n"
    "llvmpipe): the static scene with core glTF PBR (punctual lights, emission) and\n"
    "the VPL indirect light, the dynamic metals (BURNISH_metals materials with a\n"
    "probe) with their fitted Fresnel and the probe term of their glossy path, the\n"
    "dynamic non-metals with a probe with its diffuse irradiance; skins and morph\n"
    "targets posed at --time, every EXT_mesh_gpu_instancing instance, texture\n"
    "transforms. Assets without the extension render with core PBR.\n"
    "\n"
    "  -o, --output FILE     .png: 8-bit sRGB (exposure, clamp); .exr: linear radiance (FLOAT RGB)\n"
    "  --size WxH            frame size (default 512x512)\n"
    "  --camera N            the asset's camera N (default 0; without cameras the scene is framed)\n"
    "  --look-at EX,EY,EZ,TX,TY,TZ[,UX,UY,UZ]\n"
    "                        a camera at E looking at T (up U, default +Y)\n"
    "  --yfov DEG            vertical field of view (default: the camera's, or 45)\n"
    "  --frame-metal         keep the camera's direction, frame the first dynamic metal\n"
    "  --time T              animation time in seconds (default 0)\n"
    "  --method M            probe term of the metals: none, classical, box, localized (default),\n"
    "                        reference (the converged search)\n"
    "  --fresnel F           fitted (default: the material's model), exact (n, k), schlick (F0)\n"
    "  --debug V             none (default), fresnel, reflection, iterations, distance, path (the\n"
    "                        metals' glossy paths), vpl (the share of VPLs tested)\n"
    "  --linear N            linear-search samples of the localized method (default 16)\n"
    "  --linear-min N        fewer for rays heading away from the probe, down to N (default: = --linear)\n"
    "  --secant N            secant steps (default 1; 0: none)\n"
    "  --no-end-bracket      the 2007 search: no bracket closed with the classical distance\n"
    "  --exposure E          multiply the radiance before the PNG encoding (default 1)\n"
    "  --headlight LUX       add a white directional light along the view (default 0: the asset's\n"
    "                        lights only; for assets without lights)\n"
    ;
static const char help2[] =
    "  --stats               print, per draw, the glossy path and the VPL term it used, and the\n"
    "                        share of VPL visibility tests skipped (counted in the first frame)\n"
    "  --frames N            then render N more frames and print their median frame time\n"
    "                        (wall clock of bn_rt_render_frame + glFinish, per frame)\n"
    "  --allow-outside-uris  allow URIs that resolve outside the asset's folder\n"
    "                        (absolute, ../, symlinks); still only regular files\n"
    BN_CLI_MAX_MEMORY_HELP
    BN_CLI_FALLBACK_HELP
    "  -q, --quiet           no warnings, no summary\n"
    "  -h, --help\n"
    "\n"
    "exit codes: 0 done, 1 usage, 2 the asset cannot be read, 3 the asset is invalid,\n"
    "4 the output cannot be written, 5 internal error (no OpenGL 4.5 context, a shader).\n";

static void print_help(FILE *f)
{
    fputs(help, f);
    fputs(bn_cli_shading_help, f);
    fputs(help2, f);
}

enum {
    O_LINEAR = 256, O_LINEAR_MIN, O_SECANT, O_NO_END, O_EXPOSURE, O_FRAMES, O_OUTSIDE, O_MAXMEM, O_FALLBACK, O_HEADLIGHT, O_STATS
};

int bn_cmd_render(int argc, char **argv)
{
    static const struct option opts[] = {
        {"output", required_argument, 0, 'o'}, BN_CLI_VIEW_OPTIONS, {"method", required_argument, 0, BN_CLI_O_METHOD},
        {"fresnel", required_argument, 0, BN_CLI_O_FRESNEL}, {"debug", required_argument, 0, BN_CLI_O_DEBUG},
        {"linear", required_argument, 0, O_LINEAR}, {"linear-min", required_argument, 0, O_LINEAR_MIN},
        {"secant", required_argument, 0, O_SECANT}, {"no-end-bracket", no_argument, 0, O_NO_END},
        {"exposure", required_argument, 0, O_EXPOSURE}, {"frames", required_argument, 0, O_FRAMES},
        {"headlight", required_argument, 0, O_HEADLIGHT}, {"stats", no_argument, 0, O_STATS},
        BN_CLI_SHADING_OPTIONS,
        {"allow-outside-uris", no_argument, 0, O_OUTSIDE},
        {"max-memory", required_argument, 0, O_MAXMEM}, {"fallback", no_argument, 0, O_FALLBACK}, {"quiet", no_argument, 0, 'q'},
        {"help", no_argument, 0, 'h'},            {0, 0, 0, 0},
    };
    const char *cmd = "render", *out = NULL;
    int w = 512, h = 512, frames = 0, quiet = 0, outside = 0, stats = 0, v;
    uint64_t max_memory = 0; /* also set for bn_cli_io()'s loads by bn_cli_parse_memory */
    bn_cli_fallback = 0;
    bn_bench_camera_opts cam_opts;
    memset(&cam_opts, 0, sizeof cam_opts);
    cam_opts.camera = -1;
    bn_rt_frame_desc fd;
    memset(&fd, 0, sizeof fd);
    int c;
    optind = 0; /* glibc: 0 also drops a previous parse's state (bn_cli_parse_only) */
    while ((c = getopt_long(argc, argv, "o:qh", opts, NULL)) != -1) {
        switch (c) {
        case 'o': out = optarg; break;
        case O_LINEAR: if (!bn_cli_parse_int(cmd, "--linear", optarg, 1, 1024, &fd.linear_steps)) return BN_EXIT_USAGE; break;
        case O_LINEAR_MIN: if (!bn_cli_parse_int(cmd, "--linear-min", optarg, 1, 1024, &fd.linear_min)) return BN_EXIT_USAGE; break;
        case O_SECANT:
            if (!bn_cli_parse_int(cmd, "--secant", optarg, 0, 64, &v))
                return BN_EXIT_USAGE;
            fd.secant_steps = v == 0 ? BN_RT_SECANT_NONE : v;
            break;
        case O_NO_END: fd.search = BN_RT_SEARCH_2007; break;
        case O_EXPOSURE: if (!bn_cli_parse_double(cmd, "--exposure", optarg, 1e-9, 1e9, &fd.exposure)) return BN_EXIT_USAGE; break;
        case O_HEADLIGHT: if (!bn_cli_parse_double(cmd, "--headlight", optarg, 0.0, 1e9, &fd.headlight)) return BN_EXIT_USAGE; break;
        case O_FRAMES: if (!bn_cli_parse_int(cmd, "--frames", optarg, 1, 1024, &frames)) return BN_EXIT_USAGE; break;
        case O_OUTSIDE: outside = 1; break;
        case O_MAXMEM: if (!bn_cli_parse_memory(cmd, optarg, &max_memory)) return BN_EXIT_USAGE; break;
        case O_FALLBACK: bn_cli_fallback = 1; break;
        case 'q': quiet = 1; break;
        case O_STATS: stats = 1; break;
        case 'h': print_help(stdout); return BN_EXIT_OK;
        default:
            v = bn_cli_parse_view_opt(cmd, c, optarg, &w, &h, &cam_opts, &fd.time);
            if (v == 0)
                v = bn_cli_parse_frame_opt(cmd, c, optarg, &fd);
            if (v == 0)
                v = bn_cli_parse_shading(cmd, c, optarg, &fd);
            if (v > 0)
                break;
            if (v == 0)
                print_help(stderr);
            return BN_EXIT_USAGE;
        }
    }
    int exr = 0;
    const char *file = bn_cli_render_operands(cmd, argc, argv, optind, out, 1, &cam_opts, &exr);
    if (!file)
        return BN_EXIT_USAGE;
    if (bn_cli_parse_only)
        return BN_EXIT_OK;

    int rc = BN_EXIT_INTERNAL;
    bn_error err = {0};
    bn_rt_context *ctx = NULL;
    bn_rt_asset *asset = NULL;
    bn_rt_frames *fr = NULL;
    float *hdr = NULL;
    unsigned char *ldr = NULL;
    double *times = NULL;
    bn_result r;
    if ((rc = bn_bench_open_gl(bn_cli_io(), cmd, w, h, &ctx, NULL, NULL, 0)) != BN_EXIT_OK)
        goto done;
    bn_bench_warn_ctx wc = {cmd, quiet, 0, NULL};
    bn_rt_camera cam;
    if ((rc = bn_cli_load_view(cmd, ctx, file, outside, &wc, &asset, &cam_opts, fd.time, (double)w / (double)h,
                               &cam)) != BN_EXIT_OK)
        goto done;
    rc = BN_EXIT_INTERNAL;
    r = bn_rt_frames_create(ctx, NULL, &fr, &err);
    bn_rt_frame_stats st;
    if (r == BN_OK) {
        fd.camera = &cam;
        fd.width = w;
        fd.height = h;
        fd.count_vpl = stats; /* the counters' permutation: the same image */
        r = bn_rt_render_frame(fr, asset, &fd, &st, &err);
        fd.count_vpl = 0;
    }
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s: %s", file, err.msg);
        goto done;
    }
    /* the image of the first frame; later frames are the same picture */
    if (exr) {
        hdr = malloc((size_t)w * (size_t)h * 4 * sizeof *hdr);
        if (!hdr || (r = bn_rt_frame_read_rgba32f(fr, hdr, NULL, NULL, &err)) != BN_OK) {
            bn_cli_error(cmd, "%s", hdr ? err.msg : "out of memory");
            goto done;
        }
    } else {
        ldr = malloc((size_t)w * (size_t)h * 4);
        if (!ldr || (r = bn_rt_read_pixels_rgba8(ctx, 0, 0, w, h, ldr, &err)) != BN_OK) {
            bn_cli_error(cmd, "%s", ldr ? err.msg : "out of memory");
            goto done;
        }
    }
    if (stats)
        bn_cli_print_draw_stats(asset, &st);
    if (frames > 0) {
        times = malloc((size_t)frames * sizeof *times);
        if (!times) {
            bn_cli_error(cmd, "out of memory");
            goto done;
        }
        for (int i = 0; i < frames && r == BN_OK; i++) {
            double t0 = bn_time_now();
            r = bn_rt_render_frame(fr, asset, &fd, NULL, &err);
            if (r == BN_OK)
                r = bn_rt_swap(ctx, &err); /* OSMesa: glFinish */
            times[i] = (bn_time_now() - t0) * 1e3;
        }
        if (r != BN_OK) {
            bn_cli_error(cmd, "%s: %s", file, err.msg);
            goto done;
        }
    }
    r = exr ? bn_rt_write_exr_rgba32f(out, w, h, hdr, &err) : bn_rt_write_png_rgba8(out, w, h, ldr, &err);
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s", err.msg);
        rc = BN_EXIT_OUTPUT;
        goto done;
    }
    if (frames > 0) {
        double mn = times[0], mx = times[0];
        for (int i = 1; i < frames; i++) {
            mn = fmin(mn, times[i]);
            mx = fmax(mx, times[i]);
        }
        printf("%s: %d frames of %dx%d on %s: median %.3f ms (min %.3f, max %.3f; per frame: "
               "bn_rt_render_frame + glFinish, wall clock)\n",
               file, frames, w, h, bn_rt_renderer(ctx), bn_median(times, frames), mn, mx);
    }
    if (!quiet)
        printf("wrote %s (%dx%d, %s, method %s, fresnel %s, glossy %s, vpl %s / static %s, debug %s)\n", out, w, h,
               exr ? "linear EXR" : "sRGB PNG", bn_rt_method_name(fd.method), bn_rt_fresnel_name(fd.fresnel),
               bn_rt_glossy_name(fd.glossy), bn_vpl_mode_name(fd.vpl ? fd.vpl : BN_RT_VPL_DYNAMIC_DEFAULT),
               bn_vpl_mode_name(fd.vpl_static ? fd.vpl_static : BN_RT_VPL_STATIC_DEFAULT),
               bn_rt_debug_name(fd.debug));
    rc = BN_EXIT_OK;
done:
    free(times);
    free(hdr);
    free(ldr);
    bn_rt_frames_destroy(fr);
    bn_rt_asset_free(asset);
    bn_rt_context_destroy(ctx);
    return rc;
}
