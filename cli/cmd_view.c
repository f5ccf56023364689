/* cmd_view.c: `burnish view FILE`: a window (GLFW) on a (baked) glTF: orbit
 * and fly cameras, animations played and paused, keys that switch the
 * reflection method, the Fresnel mode and the debug views, and the frame
 * time drawn on screen with the runtime's bitmap font. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_math.h"
#include "bn/bn_runtime.h"
#include "bn/bn_timer.h"
#include "cli.h"
#include "cli_render.h"

static const char help[] =
    "usage: burnish view FILE.gltf|.glb [options]\n"
    "\n"
    "Opens a window (GLFW, OpenGL 4.5 core) on a glTF 2.0 asset, rendered as\n"
    "burnish render does, with the frame time on screen.\n"
    "\n"
    "  --size WxH            window size (default 1280x720)\n"
    "  --camera N, --look-at EX,EY,EZ,TX,TY,TZ[,UX,UY,UZ], --yfov DEG, --frame-metal\n"
    "                        the start camera, as for burnish render\n"
    "  --time T              start time of the animations (default 0)\n"
    "  --method M, --fresnel F, --debug V, --linear N, --secant N, --exposure E\n"
    "                        start settings, as for burnish render\n"
    "  --glossy G, --cluster-face N, --cluster-mode M, --vpl MODE, --vpl-static MODE,\n"
    "  --vpl-threshold TAU, --vpl-count N\n"
    "                        the metals' probe term and the VPL term, as for burnish render\n"
    "  --paused              start with the animations paused\n"
    "  --headlight LUX       a white directional light along the view (default: 2 when the asset\n"
    "                        has no lights, else 0; L toggles it)\n"
    "  --frames N            quit after N frames and print their median frame time (tests)\n"
    "  --keys KEYS           press one key per frame from KEYS (tests): letters and digits as\n"
    "                        below, '_' space, '<' '>' for [ ], '(' ')' for , .\n"
    "  --allow-outside-uris  allow URIs that resolve outside the asset's folder\n"
    "                        (absolute, ../, symlinks); still only regular files\n"
    BN_CLI_MAX_MEMORY_HELP
    BN_CLI_FALLBACK_HELP
    "  -q, --quiet           no warnings\n"
    "  -h, --help\n"
    "\n"
    "keys and mouse:\n"
    "  left drag             orbit about the first dynamic metal (else the scene's centre)\n"
    "  scroll                move towards / away from the orbit's centre\n"
    "  right drag + W A S D  fly: look with the mouse, move (Q down, E up, Shift faster)\n"
    "  space                 play / pause the animations\n"
    "  1 2 3 4 5             method: none, classical, box, localized, reference\n"
    "  M  F  D               next method, next Fresnel mode (fitted, exact, schlick),\n"
    "                        next debug view (none, fresnel, reflection, iterations, distance,\n"
    "                        path, vpl)\n"
    "  [ ]   , .             linear samples -/+, secant steps -/+\n"
    "  - =                   exposure down / up\n"
    "  C  R  H  L            next camera of the asset, reset the camera, hide the overlay,\n"
    "                        headlight on / off\n"
    "  Esc                   quit\n"
    "\n"
    "exit codes: 0 done, 1 usage, 2 the asset cannot be read, 3 the asset is invalid,\n"
    "5 internal error (no display, no OpenGL 4.5 context, a shader).\n";

enum {
    O_LINEAR = 256, O_SECANT, O_EXPOSURE, O_FRAMES, O_KEYS, O_PAUSED, O_OUTSIDE, O_MAXMEM, O_FALLBACK, O_HEADLIGHT
};

/* The key a --keys character stands for, or -1. */
static int script_key(char ch)
{
    if (ch >= '0' && ch <= '9')
        return BN_RT_KEY_0 + (ch - '0');
    switch (ch) {
    case 'm': case 'M': return BN_RT_KEY_M;
    case 'f': case 'F': return BN_RT_KEY_F;
    case 'd': case 'D': return BN_RT_KEY_D;
    case 'c': case 'C': return BN_RT_KEY_C;
    case 'r': case 'R': return BN_RT_KEY_R;
    case 'h': case 'H': return BN_RT_KEY_H;
    case 'l': case 'L': return BN_RT_KEY_L;
    case '_': return BN_RT_KEY_SPACE;
    case '<': return BN_RT_KEY_LEFT_BRACKET;
    case '>': return BN_RT_KEY_RIGHT_BRACKET;
    case '(': return BN_RT_KEY_COMMA;
    case ')': return BN_RT_KEY_PERIOD;
    case '-': return BN_RT_KEY_MINUS;
    case '=': return BN_RT_KEY_EQUAL;
    default: return -1;
    }
}

typedef struct view_state {
    bn_rt_frame_desc fd;
    int linear, secant;   /* secant: 0 .. 64 as shown */
    double exposure;
    int playing, overlay, camera_index;
    double headlight, headlight_on; /* the value L toggles to, and what is used now */
    double pivot[3], speed;
} view_state;

static void apply_keys(view_state *s, const unsigned char *pressed, int fly, int cameras, int *reset, int *next_cam)
{
    for (int k = 1; k <= 5; k++)
        if (pressed[BN_RT_KEY_0 + k])
            s->fd.method = (bn_rt_method)k; /* 1 none, 2 classical, 3 box, 4 localized, 5 reference */
    if (pressed[BN_RT_KEY_M]) {
        int m = s->fd.method == BN_RT_METHOD_DEFAULT ? BN_RT_METHOD_LOCALIZED : (int)s->fd.method;
        s->fd.method = (bn_rt_method)(m % (BN_RT_METHOD_COUNT - 1) + 1);
    }
    if (pressed[BN_RT_KEY_F]) {
        int f = s->fd.fresnel == BN_RT_FRESNEL_DEFAULT ? BN_RT_FRESNEL_FITTED : (int)s->fd.fresnel;
        s->fd.fresnel = (bn_rt_fresnel)(f % (BN_RT_FRESNEL_COUNT - 1) + 1);
    }
    if (pressed[BN_RT_KEY_D] && !fly)
        s->fd.debug = (bn_rt_debug)(((int)s->fd.debug + 1) % BN_RT_DEBUG_COUNT);
    if (pressed[BN_RT_KEY_SPACE])
        s->playing = !s->playing;
    if (pressed[BN_RT_KEY_LEFT_BRACKET] && s->linear > 1)
        s->linear = s->linear > 2 ? s->linear / 2 : 1;
    if (pressed[BN_RT_KEY_RIGHT_BRACKET] && s->linear < 1024)
        s->linear = s->linear * 2 < 1024 ? s->linear * 2 : 1024;
    if (pressed[BN_RT_KEY_COMMA] && s->secant > 0)
        s->secant--;
    if (pressed[BN_RT_KEY_PERIOD] && s->secant < 64)
        s->secant++;
    if (pressed[BN_RT_KEY_MINUS])
        s->exposure /= sqrt(2.0);
    if (pressed[BN_RT_KEY_EQUAL])
        s->exposure *= sqrt(2.0);
    if (pressed[BN_RT_KEY_H])
        s->overlay = !s->overlay;
    if (pressed[BN_RT_KEY_L])
        s->headlight_on = s->headlight_on > 0.0 ? 0.0 : s->headlight;
    if (pressed[BN_RT_KEY_R])
        *reset = 1;
    if (pressed[BN_RT_KEY_C] && cameras > 0)
        *next_cam = 1;
}

int bn_cmd_view(int argc, char **argv)
{
    static const struct option opts[] = {
        BN_CLI_VIEW_OPTIONS,
        {"method", required_argument, 0, BN_CLI_O_METHOD}, {"fresnel", required_argument, 0, BN_CLI_O_FRESNEL},
        {"debug", required_argument, 0, BN_CLI_O_DEBUG}, {"linear", required_argument, 0, O_LINEAR},
        {"secant", required_argument, 0, O_SECANT}, {"exposure", required_argument, 0, O_EXPOSURE},
        {"frames", required_argument, 0, O_FRAMES}, {"keys", required_argument, 0, O_KEYS},
        {"paused", no_argument, 0, O_PAUSED},    {"headlight", required_argument, 0, O_HEADLIGHT},    {"allow-outside-uris", no_argument, 0, O_OUTSIDE},
        {"max-memory", required_argument, 0, O_MAXMEM}, {"fallback", no_argument, 0, O_FALLBACK},
        {"quiet", no_argument, 0, 'q'},          {"help", no_argument, 0, 'h'},
        BN_CLI_SHADING_OPTIONS,
        {0, 0, 0, 0},
    };
    const char *cmd = "view", *keys = "";
    int w = 1280, h = 720, frames = 0, quiet = 0, outside = 0, v;
    uint64_t max_memory = 0; /* also set for bn_cli_io()'s loads by bn_cli_parse_memory */
    bn_cli_fallback = 0;
    double headlight = -1.0; /* -1: by the asset */
    bn_bench_camera_opts cam_opts;
    memset(&cam_opts, 0, sizeof cam_opts);
    cam_opts.camera = -1;
    view_state s;
    memset(&s, 0, sizeof s);
    s.linear = BN_RT_DEFAULT_LINEAR;
    s.secant = BN_RT_DEFAULT_SECANT;
    s.exposure = 1.0;
    s.playing = 1;
    s.overlay = 1;
    s.fd.method = BN_RT_METHOD_LOCALIZED;
    s.fd.fresnel = BN_RT_FRESNEL_FITTED;
    int c;
    optind = 0; /* glibc: 0 also drops a previous parse's state (bn_cli_parse_only) */
    while ((c = getopt_long(argc, argv, "qh", opts, NULL)) != -1) {
        switch (c) {
        case O_LINEAR: if (!bn_cli_parse_int(cmd, "--linear", optarg, 1, 1024, &s.linear)) return BN_EXIT_USAGE; break;
        case O_SECANT: if (!bn_cli_parse_int(cmd, "--secant", optarg, 0, 64, &s.secant)) return BN_EXIT_USAGE; break;
        case O_EXPOSURE: if (!bn_cli_parse_double(cmd, "--exposure", optarg, 1e-9, 1e9, &s.exposure)) return BN_EXIT_USAGE; break;
        case O_FRAMES: if (!bn_cli_parse_int(cmd, "--frames", optarg, 1, 1024, &frames)) return BN_EXIT_USAGE; break;
        case O_KEYS:
            keys = optarg;
            for (const char *p = keys; *p; p++)
                if (script_key(*p) < 0) {
                    bn_cli_error(cmd, "--keys: '%c' is not a key (see burnish view --help)", *p);
                    return BN_EXIT_USAGE;
                }
            break;
        case O_PAUSED: s.playing = 0; break;
        case O_HEADLIGHT: if (!bn_cli_parse_double(cmd, "--headlight", optarg, 0.0, 1e9, &headlight)) return BN_EXIT_USAGE; break;
        case O_OUTSIDE: outside = 1; break;
        case O_MAXMEM: if (!bn_cli_parse_memory(cmd, optarg, &max_memory)) return BN_EXIT_USAGE; break;
        case O_FALLBACK: bn_cli_fallback = 1; break;
        case 'q': quiet = 1; break;
        case 'h': fputs(help, stdout); return BN_EXIT_OK;
        default:
            v = bn_cli_parse_view_opt(cmd, c, optarg, &w, &h, &cam_opts, &s.fd.time);
            if (v == 0)
                v = bn_cli_parse_frame_opt(cmd, c, optarg, &s.fd);
            if (v == 0)
                v = bn_cli_parse_shading(cmd, c, optarg, &s.fd);
            if (v > 0)
                break;
            if (v == 0)
                fputs(help, stderr);
            return BN_EXIT_USAGE;
        }
    }
    const char *file = bn_cli_render_operands(cmd, argc, argv, optind, NULL, 0, &cam_opts, NULL);
    if (!file)
        return BN_EXIT_USAGE;
    if (bn_cli_parse_only)
        return BN_EXIT_OK;

    int rc = BN_EXIT_INTERNAL;
    bn_error err = {0};
    bn_rt_context *ctx = NULL;
    bn_rt_asset *asset = NULL;
    bn_rt_frames *fr = NULL;
    double times[64];
    double *all = frames > 0 ? malloc((size_t)frames * sizeof *all) : NULL;
    int nt = 0, nall = 0;
    bn_rt_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.backend = BN_RT_BACKEND_GLFW;
    cd.width = w;
    cd.height = h;
    cd.visible = 1;
    cd.title = "burnish view";
    bn_result r = bn_rt_context_create(&cd, &ctx, &err);
    if (r != BN_OK) {
        bn_cli_error(cmd, "no window: %s", err.msg);
        goto done;
    }
    bn_bench_warn_ctx wc = {cmd, quiet, 0, NULL};
    bn_rt_camera cam, home;
    if ((rc = bn_cli_load_view(cmd, ctx, file, outside, &wc, &asset, &cam_opts, s.fd.time, (double)w / (double)h,
                               &cam)) != BN_EXIT_OK)
        goto done;
    rc = BN_EXIT_INTERNAL;
    bn_rt_asset_info info;
    bn_rt_asset_get_info(asset, &info);
    home = cam;
    s.headlight = headlight > 0.0 ? headlight : 2.0;
    s.headlight_on = headlight >= 0.0 ? headlight : (info.lights == 0 ? 2.0 : 0.0);
    s.camera_index = cam_opts.camera >= 0 ? cam_opts.camera : 0;
    /* the orbit's pivot: the first dynamic metal, else the scene's centre */
    double mn[3], mx[3];
    int metal = bn_rt_asset_first_metal_node(asset);
    if (!(metal >= 0 && bn_rt_asset_node_bounds(asset, metal, s.fd.time, mn, mx))) {
        memcpy(mn, info.bounds_min, sizeof mn);
        memcpy(mx, info.bounds_max, sizeof mx);
    }
    double diag = 0.0;
    for (int k = 0; k < 3; k++) {
        s.pivot[k] = 0.5 * (mn[k] + mx[k]);
        diag += (info.bounds_max[k] - info.bounds_min[k]) * (info.bounds_max[k] - info.bounds_min[k]);
    }
    s.speed = diag > 0.0 ? 0.25 * sqrt(diag) : 1.0; /* world units per second */
    r = bn_rt_frames_create(ctx, NULL, &fr, &err);
    if (r != BN_OK) {
        bn_cli_error(cmd, "%s", err.msg);
        goto done;
    }
    bn_rt_input in;
    memset(&in, 0, sizeof in);
    double last = bn_time_now(), mx0 = 0.0, my0 = 0.0, frame_ms = 0.0;
    int have_mouse = 0, frame = 0;
    for (;;) {
        if ((r = bn_rt_poll(ctx, &in, &err)) != BN_OK) {
            bn_cli_error(cmd, "%s", err.msg);
            goto done;
        }
        if (in.should_close || in.pressed[BN_RT_KEY_ESCAPE])
            break;
        double now = bn_time_now(), dt = now - last;
        last = now;
        unsigned char pressed[BN_RT_KEY_COUNT];
        memcpy(pressed, in.pressed, sizeof pressed);
        if ((size_t)frame < strlen(keys))
            pressed[script_key(keys[frame])] = 1;
        int fly = (in.buttons & 2) != 0, reset = 0, next_cam = 0;
        apply_keys(&s, pressed, fly, info.cameras, &reset, &next_cam);
        if (next_cam) {
            s.camera_index = (s.camera_index + 1) % info.cameras;
            bn_error e2 = {0};
            if (bn_rt_camera_from_asset(asset, s.camera_index, s.fd.time, &cam, &e2) != BN_OK && !quiet)
                fprintf(stderr, "burnish view: %s\n", e2.msg);
        }
        if (reset)
            cam = home;
        /* mouse: left drag orbits, right drag looks (fly), scroll zooms */
        double dx = have_mouse ? in.mouse_x - mx0 : 0.0, dy = have_mouse ? in.mouse_y - my0 : 0.0;
        mx0 = in.mouse_x;
        my0 = in.mouse_y;
        have_mouse = 1;
        if ((in.buttons & 1) && !fly)
            bn_rt_camera_orbit(&cam, s.pivot, -0.005 * dx, 0.005 * dy, 1.0);
        if (in.scroll != 0.0)
            bn_rt_camera_orbit(&cam, s.pivot, 0.0, 0.0, pow(0.9, in.scroll));
        if (fly) {
            double sp = s.speed * dt * (in.down[BN_RT_KEY_LEFT_SHIFT] ? 4.0 : 1.0);
            double move[3] = {sp * (in.down[BN_RT_KEY_D] - in.down[BN_RT_KEY_A]),
                              sp * (in.down[BN_RT_KEY_E] - in.down[BN_RT_KEY_Q]),
                              sp * (in.down[BN_RT_KEY_W] - in.down[BN_RT_KEY_S])};
            bn_rt_camera_fly(&cam, move, -0.003 * dx, -0.003 * dy);
        }
        if (s.playing && info.duration > 0.0)
            s.fd.time = fmod(s.fd.time + dt, info.duration);
        if (in.width < 1 || in.height < 1)
            continue; /* minimized */
        s.fd.camera = &cam;
        s.fd.width = in.width;
        s.fd.height = in.height;
        s.fd.linear_steps = s.linear;
        s.fd.secant_steps = s.secant == 0 ? BN_RT_SECANT_NONE : s.secant;
        s.fd.exposure = s.exposure;
        s.fd.headlight = s.headlight_on;
        double t0 = bn_time_now();
        bn_rt_frame_stats st;
        r = bn_rt_render_frame(fr, asset, &s.fd, &st, &err);
        if (r != BN_OK) {
            bn_cli_error(cmd, "%s: %s", file, err.msg);
            goto done;
        }
        if (s.overlay) {
            char text[1024];
            snprintf(text, sizeof text,
                     "frame %.2f ms (median of %d)  cpu %.2f ms  %dx%d\n"
                     "method %s  fresnel %s  debug %s\n"
                     "glossy %s  vpl %s (%d)\n"
                     "linear %d  secant %d  exposure %.2f  headlight %.1f lx\n"
                     "time %.2f s%s  draws %d (%d metal)\n"
                     "H: hide   1-5 M F D: methods, views",
                     frame_ms, nt, st.cpu_ms, in.width, in.height, bn_rt_method_name(s.fd.method),
                     bn_rt_fresnel_name(s.fd.fresnel), bn_rt_debug_name(s.fd.debug), bn_rt_glossy_name(s.fd.glossy),
                     info.vpls > 0 ? bn_vpl_mode_name(s.fd.vpl ? s.fd.vpl : BN_RT_VPL_DYNAMIC_DEFAULT) : "none", info.vpls, s.linear, s.secant, s.exposure,
                     s.headlight_on, s.fd.time, info.duration > 0.0 ? (s.playing ? " playing" : " paused") : "",
                     st.draws, st.draws_metal);
            int scale = in.height >= 1000 ? 2 : 1;
            if ((r = bn_rt_draw_text(fr, 8, 8, scale, text, &err)) != BN_OK) {
                bn_cli_error(cmd, "%s", err.msg);
                goto done;
            }
        }
        if ((r = bn_rt_swap(ctx, &err)) != BN_OK) {
            bn_cli_error(cmd, "%s", err.msg);
            goto done;
        }
        /* frame time: from the start of the frame to the end of the swap */
        double ms = (bn_time_now() - t0) * 1e3;
        times[nt < 64 ? nt : frame % 64] = ms;
        nt = nt < 64 ? nt + 1 : 64;
        frame_ms = bn_median(times, nt);
        if (all && nall < frames)
            all[nall++] = ms;
        char title[256];
        snprintf(title, sizeof title, "burnish view - %s - %.2f ms", file, frame_ms);
        bn_rt_set_title(ctx, title);
        frame++;
        if (frames > 0 && frame >= frames)
            break;
    }
    if (all && nall > 0)
        printf("%s: %d frames of %dx%d on %s: median %.3f ms (render + swap, wall clock)\n", file, nall, in.width,
               in.height, bn_rt_renderer(ctx), bn_median(all, nall));
    rc = BN_EXIT_OK;
done:
    free(all);
    bn_rt_frames_destroy(fr);
    bn_rt_asset_free(asset);
    bn_rt_context_destroy(ctx);
    return rc;
}
