/* bn_runtime.h: burnish's real-time side, the GL foundation: a context with
 * an OpenGL 4.5 core function table, on OSMesa (headless, llvmpipe) or in a
 * GLFW window; pixel readback; image output.
 *
 * Usage:
 *   bn_rt_context_desc d = {0};          // OSMesa, 256 x 256, RGBA8 buffer
 *   d.width = 64; d.height = 64;
 *   bn_rt_context *ctx; bn_error e;
 *   if (bn_rt_context_create(&d, &ctx, &e) != BN_OK) { fputs(e.msg, stderr); ... }
 *   const bn_gl *gl = bn_rt_gl(ctx);     // struct in runtime/src/rt_gl.h
 *   gl->Clear(GL_COLOR_BUFFER_BIT);
 *   bn_rt_read_pixels_rgba32f(ctx, 0, 0, 64, 64, pixels, &e);
 *   bn_rt_context_destroy(ctx);
 *
 * Shaders: the context knows its shader directory (bn_rt_shader_dir); the
 * loader, with #include and #define permutations, is runtime/src/rt_shader.h.
 *
 * Rules:
 *   - The library never prints. Failures return a bn_result and fill the
 *     bn_error (when not NULL) with one line naming the backend, or the
 *     shader file and line where that is known.
 *   - A context is used from the thread that created it. A context's GL
 *     table is valid while that context is current: after making another
 *     context current, call bn_rt_make_current(ctx) before using it again.
 *   - GLFW is initialised by the first GLFW context and terminated with the
 *     last one; the library installs no GLFW callbacks.
 *
 * Assets and frames (part 1 of the renderer; the API is below the context's):
 *   bn_rt_asset *a;                       // baked glTF -> GPU (NULL ctx: CPU only)
 *   bn_rt_asset_desc ad = {0}; ad.path = "level.gltf"; ad.warn = my_warn;
 *   bn_rt_asset_load(ctx, &ad, &a, &e);
 *   bn_rt_frames *r; bn_rt_frames_create(ctx, NULL, &r, &e);
 *   bn_rt_camera cam; bn_rt_camera_from_asset(a, 0, 0.0, &cam);
 *   bn_rt_frame_desc f = {0}; f.camera = &cam; f.time = 1.5;
 *   f.method = BN_RT_METHOD_LOCALIZED; f.fresnel = BN_RT_FRESNEL_FITTED;
 *   bn_rt_render_frame(r, a, &f, &stats, &e); // HDR target, then the default framebuffer
 *   bn_rt_frame_read_rgba32f(r, pixels, NULL, NULL, &e); // linear radiance of that frame
 *   bn_rt_frames_destroy(r); bn_rt_asset_free(a);
 * The static scene is shaded with core glTF PBR (punctual lights, emissive)
 * and the indirect light of the asset's VPLs (Thesis IV, priority
 * visibility in a probe's distance impostor); meshes with a BURNISH_metals
 * material and a probe ("dynamic metals") with the material's fitted Fresnel
 * (Thesis I) and a probe term chosen per material (spec #glossy-reflections):
 * the reflection ray's lookup (classical, box-projected, or the localized
 * distance-impostor search: Thesis II) for mirror-like metals, the GGX chain
 * x the material's own E_F table (split sum) for smooth ones, the localized
 * light clusters of Thesis III for rough ones; the VPLs light their diffuse
 * lobe. Fallbacks (no extension, missing or corrupt probe or VPLs) render
 * core PBR and report a warning through the asset desc's callback.
 * docs/runtime.md.
 *
 * DOES NOT (yet): skins and morph targets (ignored with a warning), a null
 * (GL-free) backend, several probes blended, the clamp's energy
 * compensation of the VPLs.
 */
#ifndef BN_RUNTIME_H
#define BN_RUNTIME_H

#include <stddef.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum bn_rt_backend {
    BN_RT_BACKEND_DEFAULT = 0, /* = OSMESA */
    BN_RT_BACKEND_OSMESA,      /* headless: OSMesa (llvmpipe), OpenGL 4.5 core */
    BN_RT_BACKEND_GLFW,        /* a GLFW window (X11; Xvfb in tests), OpenGL 4.5 core */
    BN_RT_BACKEND_COUNT
} bn_rt_backend;

/* OSMesa's default framebuffer (the buffer OSMesa renders into). */
typedef enum bn_rt_color {
    BN_RT_COLOR_DEFAULT = 0, /* = RGBA8 */
    BN_RT_COLOR_RGBA8,
    BN_RT_COLOR_RGBA32F,
    BN_RT_COLOR_COUNT
} bn_rt_color;

/* Optional message sink: GL debug output (when debug is set). level: 0 info,
 * 1 warning (performance, portability, deprecated), 2 error. */
typedef void (*bn_rt_log_fn)(void *user, int level, const char *msg);

/* Context description; {0} is valid. Defaults:
 *   backend     BN_RT_BACKEND_OSMESA
 *   width       256, height 256 (the default framebuffer / window)
 *   visible     0: GLFW window hidden (ignored by OSMesa)
 *   debug       0: when 1, a debug context (GLFW) and synchronous
 *               KHR_debug output: messages go to log; the first GL error
 *               message is kept for bn_rt_get_error
 *   color       BN_RT_COLOR_RGBA8 (OSMesa only)
 *   shader_dir  NULL: $BURNISH_SHADER_DIR when set and not empty, else the
 *               source tree's shaders/ compiled in (BN_SHADER_DIR)
 *   title       "burnish" (GLFW window title)
 *   log, log_user   NULL: messages dropped */
typedef struct bn_rt_context_desc {
    bn_rt_backend backend;
    int width, height;
    int visible;
    int debug;
    bn_rt_color color;
    const char *shader_dir;
    const char *title;
    bn_rt_log_fn log;
    void *log_user;
} bn_rt_context_desc;

typedef struct bn_rt_context bn_rt_context;
/* The GL function table (definition: runtime/src/rt_gl.h). */
typedef struct bn_gl bn_gl;

/* Short stable name of a backend: "osmesa", "glfw". */
const char *bn_rt_backend_name(bn_rt_backend b);

/* Create a context and make it current. On failure *out is NULL; errors:
 * BN_ERR_INVALID_ARG (bad desc), BN_ERR_UNSUPPORTED (no display, no 4.5
 * core, a missing GL entry point), BN_ERR_OUT_OF_MEMORY. */
bn_result bn_rt_context_create(const bn_rt_context_desc *desc, bn_rt_context **out, bn_error *err);
/* Destroy (NULL is fine). The context need not be current. */
void bn_rt_context_destroy(bn_rt_context *ctx);

bn_result bn_rt_make_current(bn_rt_context *ctx, bn_error *err);
/* Present: glfwSwapBuffers for GLFW; glFinish for OSMesa. */
bn_result bn_rt_swap(bn_rt_context *ctx, bn_error *err);

const bn_gl *bn_rt_gl(const bn_rt_context *ctx);
bn_rt_backend bn_rt_context_backend(const bn_rt_context *ctx);
/* Default framebuffer size in pixels. */
void bn_rt_size(const bn_rt_context *ctx, int *width, int *height);
/* The directory shaders are loaded from (see the desc defaults). */
const char *bn_rt_shader_dir(const bn_rt_context *ctx);
/* GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)". */
const char *bn_rt_renderer(const bn_rt_context *ctx);
const char *bn_rt_version(const bn_rt_context *ctx);

/* First GL error reported by debug output since the last call (read and
 * clear): BN_OK when none. Only with desc.debug. */
bn_result bn_rt_get_error(bn_rt_context *ctx, bn_error *err);

/* Read a w x h rectangle at (x, y) of the read framebuffer bound now
 * (GL_READ_FRAMEBUFFER: 0 = the default one; the colour attachment named by
 * glReadBuffer). out holds w * h * 4 values; rows bottom to top as GL
 * numbers them (row 0 = y), tightly packed. Checks the framebuffer and GL
 * errors. rgba8 reads GL_UNSIGNED_BYTE (normalized, clamped by GL). */
bn_result bn_rt_read_pixels_rgba32f(bn_rt_context *ctx, int x, int y, int w, int h, float *out, bn_error *err);
bn_result bn_rt_read_pixels_rgba8(bn_rt_context *ctx, int x, int y, int w, int h, unsigned char *out,
                                  bn_error *err);

/* Image output, atomic (a temp file next to the target, then rename). The
 * pixels are as read back (rows bottom to top); the files are top to bottom.
 * PNG: 8-bit RGBA (stb_image_write). EXR: FLOAT RGB (bn_exr_write_rgb),
 * alpha dropped. */
bn_result bn_rt_write_png_rgba8(const char *path, int w, int h, const unsigned char *rgba, bn_error *err);
bn_result bn_rt_write_exr_rgba32f(const char *path, int w, int h, const float *rgba, bn_error *err);

/* ==== input (windows) ====================================================
 * The library installs no GLFW callbacks of its own except the scroll
 * callback it needs for bn_rt_poll; polling keys uses GLFW's sticky keys, so
 * a key pressed and released between two polls still counts once. */

typedef enum bn_rt_key {
    BN_RT_KEY_ESCAPE = 0, BN_RT_KEY_SPACE, BN_RT_KEY_TAB,
    BN_RT_KEY_W, BN_RT_KEY_A, BN_RT_KEY_S, BN_RT_KEY_D, BN_RT_KEY_Q, BN_RT_KEY_E,
    BN_RT_KEY_M, BN_RT_KEY_F, BN_RT_KEY_V, BN_RT_KEY_C, BN_RT_KEY_R, BN_RT_KEY_H, BN_RT_KEY_P, BN_RT_KEY_L,
    BN_RT_KEY_0, BN_RT_KEY_1, BN_RT_KEY_2, BN_RT_KEY_3, BN_RT_KEY_4, BN_RT_KEY_5, BN_RT_KEY_6,
    BN_RT_KEY_7, BN_RT_KEY_8, BN_RT_KEY_9,
    BN_RT_KEY_MINUS, BN_RT_KEY_EQUAL, BN_RT_KEY_LEFT_BRACKET, BN_RT_KEY_RIGHT_BRACKET,
    BN_RT_KEY_COMMA, BN_RT_KEY_PERIOD, BN_RT_KEY_LEFT_SHIFT,
    BN_RT_KEY_COUNT
} bn_rt_key;

/* What bn_rt_poll saw. `down` is the state now; `pressed` counts the
 * presses since the previous poll. Mouse position in window pixels, origin
 * at the top left; buttons bit 0 left, 1 right, 2 middle; scroll in lines
 * since the previous poll. */
typedef struct bn_rt_input {
    int should_close;          /* the window's close button, or the OSMesa backend: never */
    int width, height;         /* framebuffer size in pixels now */
    double mouse_x, mouse_y;
    int buttons;
    double scroll;
    unsigned char down[BN_RT_KEY_COUNT];
    unsigned char pressed[BN_RT_KEY_COUNT];
} bn_rt_input;

/* Process window events and fill *in (GLFW); OSMesa fills a still input of
 * the context's size. in must be kept between calls (pressed is computed
 * from it). */
bn_result bn_rt_poll(bn_rt_context *ctx, bn_rt_input *in, bn_error *err);
/* Set the window title (GLFW; ignored by OSMesa). */
void bn_rt_set_title(bn_rt_context *ctx, const char *title);

/* ==== assets ==============================================================
 * bn_rt_asset_load: a glTF 2.0 file (.gltf / .glb) -> GPU buffers, vertex
 * arrays, textures, materials, probes; with the scene graph, animations,
 * lights and cameras kept on the CPU.
 *
 * FEATURES
 *  - meshes of TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN primitives
 *    (KHR_draco_mesh_compression decoded by bn_gltf); missing normals become
 *    flat normals; missing tangents are derived per pixel in the shader;
 *  - core PBR materials: factors and textures (base colour and emissive as
 *    sRGB, the others linear; TEXCOORD_0/1), alpha modes, double-sided,
 *    KHR_materials_emissive_strength;
 *  - BURNISH_metals: the material block (bn_ext_parse_material; a lut model's
 *    table becomes a 1D texture), probes (radiance chain a cube texture with
 *    every level, RGB16F for HALF data and RGBA32F for FLOAT; distance a
 *    separate R32F cube with its levels; the optional GGX chain), nodes
 *    (dynamic, probe; a mesh takes the probe of its nearest ancestor);
 *  - KHR_lights_punctual, cameras, the default scene's node hierarchy and
 *    animations (translation, rotation, scale; LINEAR, STEP, CUBICSPLINE).
 * FALLBACKS (each reported once through desc.warn, the load succeeds)
 *  - no BURNISH_metals at all, or a root version of another major: core PBR
 *    for every mesh (BN_RT_WARN_NO_EXTENSION, BN_RT_WARN_EXTENSION_VERSION);
 *  - a material whose block is invalid: core PBR (BN_RT_WARN_MATERIAL);
 *  - a probe whose image is missing, unreadable or breaks the probe-image
 *    rules: its objects render core PBR (BN_RT_WARN_PROBE);
 *  - a metal mesh without a probe: core PBR (BN_RT_WARN_NO_PROBE);
 *  - what is not supported (skins, morph targets, points and lines,
 *    textures that did not decode): skipped (BN_RT_WARN_UNSUPPORTED).
 * Errors (the load fails): the file cannot be read or parsed, an accessor
 * is out of bounds, GL errors, out of memory.
 */

typedef enum bn_rt_warning {
    BN_RT_WARN_NONE = 0,
    BN_RT_WARN_NO_EXTENSION,      /* no BURNISH_metals: core PBR only */
    BN_RT_WARN_EXTENSION_VERSION, /* root version major != 1: the extension is ignored */
    BN_RT_WARN_EXTENSION_INVALID, /* the root object has errors (the parts that parse are used) */
    BN_RT_WARN_MATERIAL,          /* a material's block is invalid: core PBR for it */
    BN_RT_WARN_PROBE,             /* a probe is missing, unreadable or invalid: core PBR for its objects */
    BN_RT_WARN_NO_PROBE,          /* a metal mesh has no probe: core PBR for it */
    BN_RT_WARN_UNSUPPORTED,       /* a feature the runtime skips */
    BN_RT_WARN_GLTF,              /* a warning of the glTF loader (an image that did not decode, ...) */
    BN_RT_WARN_VPL,               /* the VPL set is unusable: no VPL term */
    BN_RT_WARN_COUNT
} bn_rt_warning;

/* Short stable name of a warning code ("probe", "no-extension", ...). */
const char *bn_rt_warning_name(bn_rt_warning w);

/* One warning: a code and one line naming the file and object. */
typedef void (*bn_rt_warn_fn)(void *user, bn_rt_warning code, const char *message);

/* Asset description; {0} plus a path is valid.
 *   path                .gltf or .glb
 *   allow_outside_uris  0: URIs may not leave the asset's folder
 *   warn, warn_user     NULL: warnings dropped */
typedef struct bn_rt_asset_desc {
    const char *path;
    int allow_outside_uris;
    bn_rt_warn_fn warn;
    void *warn_user;
} bn_rt_asset_desc;

typedef struct bn_rt_asset bn_rt_asset;

/* Load an asset. ctx NULL: CPU only (scene graph, animations, materials,
 * cameras, lights; no GL objects, probe images not read), for tools and
 * tests; such an asset cannot be rendered. Otherwise ctx must be current.
 * Errors: BN_ERR_IO / BN_ERR_PARSE (the glTF), BN_ERR_INVALID (bad data the
 * renderer cannot skip), BN_ERR_INTERNAL (GL), BN_ERR_OUT_OF_MEMORY. */
bn_result bn_rt_asset_load(bn_rt_context *ctx, const bn_rt_asset_desc *desc, bn_rt_asset **out, bn_error *err);
/* Free (NULL is fine). The asset's context must be current. */
void bn_rt_asset_free(bn_rt_asset *a);

typedef struct bn_rt_asset_info {
    int has_extension;        /* BURNISH_metals root, material or node blocks are used */
    int nodes, meshes, primitives, triangles;
    int materials, metal_materials; /* metal: a usable BURNISH_metals block */
    int probes, probes_loaded;      /* probes of the root; those whose images loaded */
    int lights, cameras, animations;
    int draws_static, draws_metal, draws_fallback; /* draw items of the default scene */
    int vpls;                 /* VPLs of the set on the GPU (0: none, or unusable) */
    double duration;          /* longest animation, seconds (0: none) */
    double bounds_min[3], bounds_max[3]; /* world bounds of the default scene at t = 0 */
} bn_rt_asset_info;

void bn_rt_asset_get_info(const bn_rt_asset *a, bn_rt_asset_info *info);

/* World matrix (column-major, m[col * 4 + row]) of node `node` at time t
 * (seconds, clamped to each animation's key range; animations are not
 * looped: a viewer wraps t itself). BN_ERR_INVALID_ARG for a bad node. */
bn_result bn_rt_asset_node_world(const bn_rt_asset *a, int node, double t, double m[16], bn_error *err);
/* Node index by name (-1 when none). */
int bn_rt_asset_find_node(const bn_rt_asset *a, const char *name);
/* A node's name ("" when it has none; NULL for a bad index), a material's
 * name (-1: the default material's "(default)"; NULL for no asset). */
const char *bn_rt_asset_node_name(const bn_rt_asset *a, int node);
const char *bn_rt_asset_material_name(const bn_rt_asset *a, int material);
/* World-space bounds of node `node`'s subtree at time t (its meshes'
 * accessor min/max, transformed); 0 when the subtree has no mesh. */
int bn_rt_asset_node_bounds(const bn_rt_asset *a, int node, double t, double mn[3], double mx[3]);
/* The Fresnel model of a material's BURNISH_metals block ("lazanyi", ...;
 * bn_fresnel_kind_name), or NULL when the material is not a usable metal. */
const char *bn_rt_asset_material_fresnel(const bn_rt_asset *a, int material);
/* The first node (in index order) that renders as a dynamic metal: its own
 * mesh has a usable metal material and a loaded probe; -1 when none. */
int bn_rt_asset_first_metal_node(const bn_rt_asset *a);

/* ==== cameras ============================================================= */

/* A camera in world space. forward and up are unit and orthogonal.
 * yfov in radians; aspect 0: the frame's width / height; zfar 0: infinite. */
typedef struct bn_rt_camera {
    double position[3];
    double forward[3];
    double up[3];
    double yfov;
    double aspect;
    double znear, zfar;
    int orthographic;       /* 1: xmag/ymag half-extents instead of yfov */
    double xmag, ymag;
} bn_rt_camera;

/* glTF camera `index` (in the order of the document's cameras) as placed by
 * the first node that references it, at time t. BN_ERR_INVALID_ARG when the
 * asset has no such camera or no node places it. */
bn_result bn_rt_camera_from_asset(const bn_rt_asset *a, int index, double t, bn_rt_camera *cam, bn_error *err);
/* A camera at eye looking at target, up hint (NULL: +Y; a hint parallel to
 * the view picks +Z), yfov radians (0: 45 degrees), znear 0.05, zfar 0. */
void bn_rt_camera_look_at(bn_rt_camera *cam, const double eye[3], const double target[3], const double up[3],
                          double yfov);
/* Keep the camera's orientation and field of view and move it back along
 * its forward axis so that the sphere around [mn, mx] spans `fill` of the
 * smaller field of view, looking at the sphere's centre: fill in (0, 1]
 * shows all of it; up to 2 crops it (the sphere around a box is larger than
 * what is in the box). Out of range: 0.8. */
void bn_rt_camera_frame_bounds(bn_rt_camera *cam, const double mn[3], const double mx[3], double fill, double aspect);
/* Orbit about pivot: yaw about world +Y, pitch about the camera's right axis
 * (radians; pitch is kept within 89 degrees of the poles); zoom multiplies the
 * distance to the pivot (1: unchanged). */
void bn_rt_camera_orbit(bn_rt_camera *cam, const double pivot[3], double yaw, double pitch, double zoom);
/* Fly: move by (right, up, forward) in camera axes (world units), then turn
 * by yaw (about +Y) and pitch (about the right axis). */
void bn_rt_camera_fly(bn_rt_camera *cam, const double move[3], double yaw, double pitch);
/* The matrices of the camera for a frame of the given aspect (used when
 * cam->aspect is 0): world -> view, and view -> clip (GL conventions,
 * clip z in [-w, w]). Column-major. */
void bn_rt_camera_view_matrix(const bn_rt_camera *cam, double m[16]);
void bn_rt_camera_proj_matrix(const bn_rt_camera *cam, double aspect, double m[16]);
/* The world-space ray through pixel centre (px + 0.5, py + 0.5) of a w x h
 * frame, py counted from the bottom row (GL window coordinates). dir is unit. */
void bn_rt_camera_ray(const bn_rt_camera *cam, int w, int h, double px, double py, double origin[3], double dir[3]);

/* ==== frames ============================================================== */

/* The probe term of dynamic metals. */
typedef enum bn_rt_method {
    BN_RT_METHOD_DEFAULT = 0,   /* = LOCALIZED */
    BN_RT_METHOD_NONE,          /* no probe term: metals lit by the punctual lights only */
    BN_RT_METHOD_CLASSICAL,     /* environment mapping: radiance(R), exact only at the probe position */
    BN_RT_METHOD_BOX,           /* box projection on the probe's influence box (classical without one) */
    BN_RT_METHOD_LOCALIZED,     /* Thesis II: the distance-impostor search (linear + secant) */
    BN_RT_METHOD_REFERENCE,     /* the same search converged: 4 x probe size linear samples, 8 secant
                                   steps: the impostor's exact answer, for comparisons */
    BN_RT_METHOD_COUNT
} bn_rt_method;

/* The Fresnel term of dynamic metals. */
typedef enum bn_rt_fresnel {
    BN_RT_FRESNEL_DEFAULT = 0,  /* = FITTED */
    BN_RT_FRESNEL_FITTED,       /* the material's fitted model, as written (Thesis I) */
    BN_RT_FRESNEL_EXACT,        /* debug: exact conductor Fresnel of the material's ior, extinction */
    BN_RT_FRESNEL_SCHLICK,      /* baseline: Schlick from the model's F0 */
    BN_RT_FRESNEL_COUNT
} bn_rt_fresnel;

/* Debug views. Metals show the quantity; static surfaces a dim grey. */
typedef enum bn_rt_debug {
    BN_RT_DEBUG_NONE = 0,
    BN_RT_DEBUG_FRESNEL,        /* F(n.v) per channel */
    BN_RT_DEBUG_REFLECTION,     /* the probe radiance alone (before Fresnel) */
    BN_RT_DEBUG_ITERATIONS,     /* heat map of the texture reads of the lookup (blue 0 .. red the maximum) */
    BN_RT_DEBUG_HIT_DISTANCE,   /* distance from x to the hit along R, log-scaled to [0, far]; magenta: fallback */
    BN_RT_DEBUG_PATH,           /* each metal's glossy path: mirror blue, prefiltered green, clusters orange,
                                   VPL magenta; VPL-lit static surfaces violet grey */
    BN_RT_DEBUG_VPL,            /* heat map of the share of active VPLs whose visibility was tested */
    BN_RT_DEBUG_COUNT
} bn_rt_debug;

/* The probe term of dynamic metals per material (spec #glossy-reflections). */
typedef enum bn_rt_glossy {
    BN_RT_GLOSSY_DEFAULT = 0,   /* = AUTO */
    BN_RT_GLOSSY_AUTO,          /* the spec's rule from the roughness: mirror < 0.2 <= prefiltered (with a
                                   GGX chain) < 0.39 <= clusters (bn_glossy_choose_path) */
    BN_RT_GLOSSY_MIRROR,        /* every metal: the reflection ray's lookup of the method (part 1) */
    BN_RT_GLOSSY_PREFILTERED,   /* every metal with a GGX chain: the chain x E_F along the method's direction */
    BN_RT_GLOSSY_CLUSTERS,      /* every metal: the Thesis III cluster sum (no reflection ray) */
    BN_RT_GLOSSY_VPL,           /* every metal: no probe term, the VPLs light every lobe (an asset without
                                   VPLs: no environment term) */
    BN_RT_GLOSSY_COUNT
} bn_rt_glossy;

/* The VPL term (Thesis IV) of the static scene and of dynamic objects. */
typedef enum bn_rt_vpl {
    BN_RT_VPL_DEFAULT = 0,      /* = WARD (dynamic objects), UNSHADOWED (the static scene) */
    BN_RT_VPL_OFF,              /* no VPL term (no VPL code compiled) */
    BN_RT_VPL_UNSHADOWED,       /* every VPL, visibility 1 */
    BN_RT_VPL_FULL,             /* every active VPL tested (the reference) */
    BN_RT_VPL_WARD,             /* priority: tests in decreasing contribution until the rest is below tau
                                   times the tested sum, the rest scaled by the visible share (Ward 1991) */
    BN_RT_VPL_ROULETTE,         /* priority: a test with p = min(1, c / (tau C)), weight 1 / p (unbiased) */
    BN_RT_VPL_COUNT
} bn_rt_vpl;

/* Options of the localized search (bn_rt_frame_desc.search_flags). */
enum {
    BN_RT_SEARCH_NO_END_BRACKET = 1 /* do not close a final undershoot with the classical distance
                                       (bn_reflect.h BN_REFLECT_OPT_END_BRACKET, on by default) */
};

/* Frame description; {0} plus a camera is valid. Defaults:
 *   camera          required
 *   width, height   0: the context's size
 *   time            0 s (animations)
 *   method          LOCALIZED;  fresnel FITTED;  debug NONE
 *   linear_steps    0: 16: linear-search samples of rays through the probe position
 *   linear_min      0: = linear_steps (a fixed count); less: rays heading away from the
 *                   probe position take fewer, down to this (2007: 10 of 30)
 *   secant_steps    0: 1; BN_RT_SECANT_NONE for none
 *   search_flags    0: BN_RT_SEARCH_*
 *   exposure        0: 1 (the present pass multiplies by it before the sRGB encoding)
 *   clear           background radiance (linear RGB), default black
 *   headlight       0: none; else the illuminance (lux) of a white directional light
 *                   shining along the camera's view, added to the asset's lights (for
 *                   looking at assets without lights; not part of any asset)
 *   present         0: tonemap (clamp + sRGB) into the default framebuffer after the HDR pass;
 *                   1: do not (the HDR target only)
 *   count_samples   1: an occlusion query per draw (bn_rt_draw_stats.samples; stalls)
 *   glossy          AUTO (bn_rt_glossy)
 *   cluster_face    0: the level rule's face size (bn_glossy_cluster_facef); 2, 4, 8 or 16:
 *                   the clusters read the level with faces of that size (6 x face^2 lights)
 *   cluster_mode    0: AUTO (disc within 8 projected radii, far field beyond); 1 far field,
 *                   2 disc, 3 unlocalized (bn_glossy_mode)
 *   vpl             WARD (bn_rt_vpl): the VPL term of dynamic objects (those near a probe);
 *                   ignored for an asset without VPLs
 *   vpl_static      UNSHADOWED: the VPL term of the static scene (bn_vpl.h measured what
 *                   impostor visibility buys on walls far from the probe: rel RMSE 0.27
 *                   against 0.28 without it, for about 18 fetches per test)
 *   vpl_threshold   0: BN_RT_DEFAULT_VPL_TAU; the priority threshold tau (a uniform)
 *   vpl_count       0: every VPL of the set; else the first vpl_count (the set is sorted by
 *                   flux: the strongest)
 *   count_vpl       1: count, per draw, the active VPLs and the visibility tests of its
 *                   fragments (bn_rt_draw_stats.vpl_*; atomics in a permutation of their own) */
enum { BN_RT_SECANT_NONE = -1, BN_RT_DEFAULT_LINEAR = 16, BN_RT_DEFAULT_SECANT = 1 };
/* Ward's classic 10 % (Ward 1991; METHODS.md 4.3). */
#define BN_RT_DEFAULT_VPL_TAU 0.1
typedef struct bn_rt_frame_desc {
    const bn_rt_camera *camera;
    int width, height;
    double time;
    bn_rt_method method;
    bn_rt_fresnel fresnel;
    bn_rt_debug debug;
    int linear_steps, linear_min, secant_steps;
    int search_flags;
    double exposure;
    double clear[3];
    double headlight;
    int present;
    int count_samples;
    bn_rt_glossy glossy;
    int cluster_face, cluster_mode;
    bn_rt_vpl vpl, vpl_static;
    double vpl_threshold;
    int vpl_count;
    int count_vpl;
} bn_rt_frame_desc;

typedef enum bn_rt_draw_kind {
    BN_RT_DRAW_STATIC = 0,      /* core PBR */
    BN_RT_DRAW_METAL,           /* fitted Fresnel + probe */
    BN_RT_DRAW_FALLBACK         /* a metal without a usable probe: core PBR */
} bn_rt_draw_kind;

/* The probe term a metal draw used (bn_rt_draw_stats.path). */
typedef enum bn_rt_path {
    BN_RT_PATH_NONE = 0,        /* not a metal, or no probe term (method none) */
    BN_RT_PATH_MIRROR,          /* the reflection ray's lookup (Thesis II or a baseline) */
    BN_RT_PATH_PREFILTERED,     /* the GGX chain x E_F */
    BN_RT_PATH_CLUSTERS,        /* the Thesis III cluster sum */
    BN_RT_PATH_VPL,             /* the VPLs, every lobe */
    BN_RT_PATH_COUNT
} bn_rt_path;

typedef struct bn_rt_draw_stats {
    int node, mesh, primitive, material;
    bn_rt_draw_kind kind;
    int triangles;
    int program;                /* index into the renderer's programs (bn_rt_frames_program_name) */
    long long samples;          /* samples passed (count_samples), else -1 */
    bn_rt_path path;            /* METAL: the probe term */
    int cluster_face;           /* CLUSTERS: the level's face size (6 x face^2 lights), else 0 */
    bn_rt_vpl vpl;              /* the VPL term of the draw: OFF, or the mode it ran (UNSHADOWED where
                                   no probe gives visibility) */
    int vpl_diffuse_only;       /* the VPLs lit the diffuse lobe only (a dynamic metal) */
    int vpl_probe;              /* the probe whose impostor gave visibility, -1: none */
    long long vpl_active, vpl_tested; /* count_vpl: active VPLs and tests summed over the draw's
                                         fragments; else -1 */
    long long vpl_cut;                /* count_vpl: fragments whose VPL sum llvmpipe's loop limit
                                         (65535 loop iterations per shader invocation, all loops
                                         together) ended early: a short sum, not the scheme's
                                         result; 0 on a GPU; else -1 */
} bn_rt_draw_stats;

typedef struct bn_rt_frame_stats {
    int draws, triangles;
    int draws_static, draws_metal, draws_fallback;
    int programs_built;         /* permutations compiled during this frame */
    double cpu_ms;              /* CPU time of the call (not the GPU's) */
    const bn_rt_draw_stats *draw; /* draws entries, owned by the renderer, valid until the next frame */
} bn_rt_frame_stats;

typedef struct bn_rt_frames bn_rt_frames;

/* Renderer description; {0} is valid (nothing to set yet but the log).
 *   log, log_user   shader compiler warnings (level 1); NULL: dropped */
typedef struct bn_rt_frames_desc {
    bn_rt_log_fn log;
    void *log_user;
} bn_rt_frames_desc;

/* The frame renderer (bn_rt_frames): shader permutations (compiled on first use, cached), the
 * HDR target, the present pass. One per context; the context must be current. */
bn_result bn_rt_frames_create(bn_rt_context *ctx, const bn_rt_frames_desc *desc, bn_rt_frames **out,
                                bn_error *err);
void bn_rt_frames_destroy(bn_rt_frames *r);

/* Render one frame of the asset (see bn_rt_frame_desc): the HDR pass into the
 * renderer's RGBA32F target, then (unless desc.present) the present pass into
 * the default framebuffer. stats may be NULL. Compile and link errors name
 * the shader file and line (BN_ERR_PARSE / BN_ERR_INVALID); GL errors are
 * BN_ERR_INTERNAL. */
bn_result bn_rt_render_frame(bn_rt_frames *r, const bn_rt_asset *a, const bn_rt_frame_desc *desc,
                             bn_rt_frame_stats *stats, bn_error *err);
/* Compile every permutation the asset needs for the frame desc's method,
 * Fresnel mode and debug view now (so that the first frame is not slower). */
bn_result bn_rt_frames_prepare(bn_rt_frames *r, const bn_rt_asset *a, const bn_rt_frame_desc *desc,
                                 bn_error *err);
/* The last frame's linear radiance (HDR target): w * h * 4 floats, rows
 * bottom to top; w, h receive the size (may be NULL). out NULL: only the size. */
bn_result bn_rt_frame_read_rgba32f(bn_rt_frames *r, float *out, int *w, int *h, bn_error *err);
/* Name of a compiled permutation ("surface_metal FRESNEL_MODEL_LAZANYI REFLECT_METHOD_LOCALIZED ..."). */
const char *bn_rt_frames_program_name(const bn_rt_frames *r, int program);

/* Text drawn into the default framebuffer (after present) at pixel (x, y)
 * from the top left, with an 8 x 8 built-in bitmap font scaled by `scale`:
 * ASCII 32..126 (lower case drawn as upper case). */
bn_result bn_rt_draw_text(bn_rt_frames *r, int x, int y, int scale, const char *text, bn_error *err);

/* Short names for the CLI: "none", "classical", "box", "localized", "reference";
 * "fitted", "exact", "schlick"; "none", "fresnel", "reflection", "iterations",
 * "distance", "path", "vpl"; "auto", "mirror", "prefiltered", "clusters", "vpl";
 * "off", "unshadowed", "full", "ward", "roulette"; paths "none", "mirror",
 * "prefiltered", "clusters", "vpl". *_from_name returns -1 for an unknown name. */
const char *bn_rt_method_name(bn_rt_method m);
const char *bn_rt_fresnel_name(bn_rt_fresnel f);
const char *bn_rt_debug_name(bn_rt_debug d);
const char *bn_rt_glossy_name(bn_rt_glossy g);
const char *bn_rt_vpl_name(bn_rt_vpl v);
const char *bn_rt_path_name(bn_rt_path p);
int bn_rt_method_from_name(const char *s);
int bn_rt_fresnel_from_name(const char *s);
int bn_rt_debug_from_name(const char *s);
int bn_rt_glossy_from_name(const char *s);
int bn_rt_vpl_from_name(const char *s);

#ifdef __cplusplus
}
#endif
#endif
