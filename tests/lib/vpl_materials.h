/* vpl_materials.h: the seven receiver materials of the VPL tests
 * (unit_vpl, test_parity_vpl): one per Fresnel model of bn_vpl.h, a core
 * metal, a dielectric and a half metal. F0 and fitted parameters from
 * docs/fresnel.md and spec/BURNISH_metals/examples/fresnel_models.gltf;
 * silver's n, k near 630/532/465 nm (pbrt-v4's Ag). */
#ifndef VPL_MATERIALS_H
#define VPL_MATERIALS_H

#include <string.h>

#include "bn/bn_vpl.h"

enum { VPL_NMAT = 7 };

static inline bn_vpl_material vpl_mat(bn_vec3f base, float m, float r, int fr, bn_vec3f f0, bn_vec3f fa, bn_vec3f fb)
{
    bn_vpl_material a;
    memset(&a, 0, sizeof a);
    a.base_color = base, a.metallic = m, a.roughness = r, a.fresnel = fr, a.f0 = f0, a.fa = fa, a.fb = fb;
    return a;
}

static inline void vpl_materials_init(bn_vpl_material mats[VPL_NMAT])
{
    bn_vec3f z = bn_v3f(0, 0, 0);
    mats[0] = vpl_mat(bn_v3f(1.0f, 0.728f, 0.365f), 1, 0.35f, BN_VPL_FRESNEL_RATIONAL, bn_v3f(1.0376f, 0.72835f, 0.36459f),
                      bn_v3f(3.6122f, 4.4167f, 5.4305f), bn_v3f(0.25085f, 0.16803f, 0.03227f));
    mats[1] = vpl_mat(bn_v3f(0.93f, 0.62f, 0.52f), 1, 0.5f, BN_VPL_FRESNEL_F82TINT, bn_v3f(0.93171f, 0.62265f, 0.52231f),
                      bn_v3f(0.98192f, 0.94692f, 0.94495f), z);
    mats[2] = vpl_mat(bn_v3f(0.91f, 0.92f, 0.92f), 1, 0.25f, BN_VPL_FRESNEL_LAZANYI, bn_v3f(0.90734f, 0.91586f, 0.92234f),
                      bn_v3f(2.5065f, 1.6633f, 0.98123f), bn_v3f(6.881f, 6.1223f, 5.2618f));
    mats[3] = vpl_mat(bn_v3f(0.97f, 0.96f, 0.95f), 1, 0.6f, BN_VPL_FRESNEL_CONDUCTOR, bn_v3f(0.134f, 0.130f, 0.140f),
                      bn_v3f(3.963f, 3.194f, 2.50f), z);
    mats[4] = vpl_mat(bn_v3f(0.95f, 0.64f, 0.54f), 1, 0.8f, BN_VPL_FRESNEL_CORE, z, z, z);
    mats[5] = vpl_mat(bn_v3f(0.8f, 0.8f, 0.7f), 0, 0.7f, BN_VPL_FRESNEL_CORE, z, z, z);
    mats[6] = vpl_mat(bn_v3f(0.5f, 0.6f, 0.9f), 0.5f, 0.4f, BN_VPL_FRESNEL_SCHLICK, bn_v3f(0.56f, 0.57f, 0.58f), z, z);
}

#endif
