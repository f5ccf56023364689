/* gltf_ext.cpp: what burnish does with each glTF extension it knows
 * (bn_gltf_extension_support, bn_gltf_extension_note). The table is the one
 * place that says it; the loader's extensionsRequired check, the validator
 * and the runtime's and baker's messages read it. */
#include <cstring>

#include "gltf_doc.hpp"

namespace bn_gltf_internal {

namespace {

struct ExtInfo {
    const char *name;
    bn_gltf_ext_support support;
    const char *note;
};

const ExtInfo kExtensions[] = {
    /* decoded: read and honoured */
    {"KHR_mesh_quantization", BN_GLTF_EXT_DECODED,
     "quantized attributes read as floats (normalized integers mapped to [0,1] / [-1,1])"},
    {"KHR_draco_mesh_compression", BN_GLTF_EXT_DECODED, "Draco primitives decoded at load"},
    {"EXT_meshopt_compression", BN_GLTF_EXT_DECODED, "meshopt bufferViews decoded at load (libmeshoptimizer)"},
    {"KHR_texture_transform", BN_GLTF_EXT_DECODED, "texture coordinates mapped by offset/rotation/scale"},
    {"EXT_mesh_gpu_instancing", BN_GLTF_EXT_DECODED, "one mesh instance per TRANSLATION/ROTATION/SCALE element"},
    {"KHR_lights_punctual", BN_GLTF_EXT_DECODED, "point, spot and directional lights"},
    {"KHR_materials_emissive_strength", BN_GLTF_EXT_DECODED, "emissive factor multiplied by the strength"},
    {"BURNISH_metals", BN_GLTF_EXT_DECODED, "burnish's own metal, probe and VPL data"},
    /* approximated: kept untouched, the core material is used */
    {"KHR_materials_clearcoat", BN_GLTF_EXT_APPROXIMATED, "clearcoat layer not drawn: core metal/roughness"},
    {"KHR_materials_sheen", BN_GLTF_EXT_APPROXIMATED, "sheen layer not drawn: core metal/roughness"},
    {"KHR_materials_transmission", BN_GLTF_EXT_APPROXIMATED,
     "transmission not drawn: the surface is opaque core metal/roughness"},
    {"KHR_materials_volume", BN_GLTF_EXT_APPROXIMATED, "volume attenuation not drawn: core surface only"},
    {"KHR_materials_specular", BN_GLTF_EXT_APPROXIMATED,
     "specular factor/colour ignored: core dielectric F0 of 0.04"},
    {"KHR_materials_ior", BN_GLTF_EXT_APPROXIMATED, "ior ignored: core dielectric F0 of 0.04 (ior 1.5)"},
    {"KHR_materials_iridescence", BN_GLTF_EXT_APPROXIMATED, "thin-film iridescence not drawn: core metal/roughness"},
    {"KHR_materials_anisotropy", BN_GLTF_EXT_APPROXIMATED, "anisotropy ignored: isotropic core roughness"},
    {"KHR_materials_dispersion", BN_GLTF_EXT_APPROXIMATED, "dispersion ignored: one ior for all wavelengths"},
    {"KHR_materials_unlit", BN_GLTF_EXT_APPROXIMATED, "unlit not honoured: shaded with the core material"},
    {"KHR_materials_variants", BN_GLTF_EXT_APPROXIMATED, "variants ignored: each primitive's default material"},
    {"KHR_materials_pbrSpecularGlossiness", BN_GLTF_EXT_APPROXIMATED,
     "specular-glossiness ignored: the core metal/roughness fallback"},
    {"KHR_animation_pointer", BN_GLTF_EXT_APPROXIMATED,
     "pointer animations ignored: only node TRS and weights channels"},
    {"KHR_xmp_json_ld", BN_GLTF_EXT_APPROXIMATED, "XMP metadata kept untouched, not read"},
    {"KHR_xmp", BN_GLTF_EXT_APPROXIMATED, "XMP metadata kept untouched, not read"},
    {"EXT_lights_image_based", BN_GLTF_EXT_APPROXIMATED,
     "image-based light ignored: burnish's own environment (the sky given to it)"},
    /* image formats burnish cannot decode */
    {"KHR_texture_basisu", BN_GLTF_EXT_FALLBACK_ONLY,
     "KTX2/Basis images not decoded: the texture's core (PNG/JPEG) source is used when present"},
    {"EXT_texture_webp", BN_GLTF_EXT_FALLBACK_ONLY,
     "WebP images not decoded: the texture's core (PNG/JPEG) source is used when present"},
    {"EXT_texture_avif", BN_GLTF_EXT_FALLBACK_ONLY,
     "AVIF images not decoded: the texture's core (PNG/JPEG) source is used when present"},
    {"MSFT_texture_dds", BN_GLTF_EXT_FALLBACK_ONLY,
     "DDS images not decoded: the texture's core (PNG/JPEG) source is used when present"},
};

const ExtInfo *find_ext(const char *name)
{
    if (!name)
        return nullptr;
    for (const ExtInfo &e : kExtensions)
        if (std::strcmp(e.name, name) == 0)
            return &e;
    return nullptr;
}

} // namespace

} // namespace bn_gltf_internal

using namespace bn_gltf_internal;

extern "C" bn_gltf_ext_support bn_gltf_extension_support(const char *name)
{
    const ExtInfo *e = find_ext(name);
    return e ? e->support : BN_GLTF_EXT_UNKNOWN;
}

extern "C" const char *bn_gltf_extension_note(const char *name)
{
    const ExtInfo *e = find_ext(name);
    return e ? e->note : "not known to burnish: kept in the output untouched, not interpreted";
}
