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
 * The API in headers of one concern each, all included here:
 *   bn/bn_rt_context.h  contexts, the GL function table, presenting, GL errors
 *   bn/bn_rt_image.h    pixel readback, PNG and EXR output
 *   bn/bn_rt_input.h    window input, the window title
 *   bn/bn_rt_asset.h    assets: load, fallbacks and warnings, nodes, materials
 *   bn/bn_rt_camera.h   cameras
 *   bn/bn_rt_frame.h    the frame renderer: frame desc, statistics, names
 *   bn/bn_rt_text.h     on-screen text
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
 * Assets and frames:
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

#include "bn/bn_rt_asset.h"
#include "bn/bn_rt_camera.h"
#include "bn/bn_rt_context.h"
#include "bn/bn_rt_frame.h"
#include "bn/bn_rt_image.h"
#include "bn/bn_rt_input.h"
#include "bn/bn_rt_text.h"

#endif
