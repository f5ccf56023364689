// surface_vpl.glsl: the VPL term of a surface (Thesis IV): the asset's
// virtual point lights (three std430 SSBOs of common_vpl.glsl) gathered with
// vpl_shade, shadow rays traced in a probe's distance impostor only where
// the permutation's priority scheme asks for them. Included by
// surface_static.frag and surface_metal.frag when BN_HAS_VPL is defined
// (runtime/src/rt_render_program.c: an asset with VPLs and a frame with the term on).
//
// Permutation defines:
//   BN_VPL_MODE        vpl_shade's mode (VPL_UNSHADOWED, FULL, WARD, ROULETTE);
//                      UNSHADOWED where no probe gives visibility
//   BN_VPL_LOBES       VPL_LOBES_ALL, or VPL_LOBES_DIFFUSE for a dynamic metal
//                      (spec #glossy-reflections: its probe has the specular lobes)
//   BN_VPL_STATS       count the active VPLs and the tests per draw (atomics)
// Uniforms: u_vpl_count (VPLs read, the first of the set: it is sorted by
// flux), u_vpl_clamp (the set's clamp), u_vpl_tau (the priority threshold),
// u_vpl_fresnel, u_vpl_f0, u_vpl_fa, u_vpl_fb (the metal lobe's Fresnel as
// bn_vpl_material takes it), u_draw_index (the stats' slot).

#ifndef SURFACE_VPL_GLSL
#define SURFACE_VPL_GLSL

#include "common_vpl.glsl"
#include "surface_material.glsl"

#ifndef BN_VPL_MODE
#define BN_VPL_MODE 0
#endif
#ifndef BN_VPL_LOBES
#define BN_VPL_LOBES 0
#endif

uniform int u_vpl_count;
uniform float u_vpl_clamp, u_vpl_tau;
uniform int u_vpl_fresnel;
uniform vec3 u_vpl_f0, u_vpl_fa, u_vpl_fb;
uniform int u_draw_index;

#if defined(BN_VPL_STATS)
// Per draw BN_VPL_STAT_WORDS words (injected by rt_render_program.c): active VPLs
// (low word, carry), tests (low word, carry), fragments whose sum
// llvmpipe's loop limit cut short (vpl_result.cut; low word, carry).
const int SURFACE_VPL_STAT_WORDS = BN_VPL_STAT_WORDS;
layout(std430, binding = BN_BINDING_VPL_STATS) buffer surface_vpl_stats_block { uint u_vpl_stats[]; };

void surface__vpl_count(int slot, uint n)
{
    if (n == 0u)
        return;
    uint old = atomicAdd(u_vpl_stats[slot], n);
    if (old > 0xFFFFFFFFu - n)
        atomicAdd(u_vpl_stats[slot + 1], 1u);
}
#endif

// The VPL term at the fragment: x = v_world, the shading normal, v the unit
// direction to the viewer; visibility in the impostor `dist` of the probe at
// o with far value `far` (unused by BN_VPL_MODE 0). The roulette's seed is
// the pixel.
vpl_result surface_vpl(surface s, vec3 v, samplerCube dist, vec3 o, float far)
{
    vpl_material m = vpl_material(s.base, s.metallic, s.roughness, u_vpl_fresnel, u_vpl_f0, u_vpl_fa, u_vpl_fb,
                                  BN_VPL_LOBES);
    // bn_vpl.h: 10 - 30 linear samples and 4 secant steps measured best for the fetches
    vpl_probe probe = vpl_probe(o, far, 10, 30, 4);
    uint seed = uint(gl_FragCoord.y) * 65536u + uint(gl_FragCoord.x);
    vpl_result r = vpl_shade(vpl_set(u_vpl_count, u_vpl_clamp), dist, probe, m, v_world, s.n, v, BN_VPL_MODE,
                             u_vpl_tau, seed);
#if defined(BN_VPL_STATS)
    surface__vpl_count(SURFACE_VPL_STAT_WORDS * u_draw_index, uint(r.contributing));
    surface__vpl_count(SURFACE_VPL_STAT_WORDS * u_draw_index + 2, uint(r.tested));
    surface__vpl_count(SURFACE_VPL_STAT_WORDS * u_draw_index + 4, uint(r.cut));
#endif
    return r;
}

#endif
