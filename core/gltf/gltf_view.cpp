/* gltf_view.cpp: the plain C views of bn_gltf.h (bn_gltf_view and the
 * arrays it points into), built once after a load from the tinygltf model. */
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "gltf_doc.hpp"
#include "gltf_load.hpp"

namespace bn_gltf_internal {

namespace {

const char *cstr(const std::string &s) { return s.c_str(); }
const char *json_or_null(const std::string &s) { return is_null_json_text(s) ? nullptr : s.c_str(); }

/* The enum value a glTF string names, otherwise when it names none. */
template <class E> E named(const std::string &s, std::initializer_list<std::pair<const char *, E>> names, E otherwise)
{
    for (const auto &n : names)
        if (s == n.first)
            return n.second;
    return otherwise;
}

bn_gltf_texture_ref tex_ref(int index, int texcoord, double scale)
{
    bn_gltf_texture_ref r;
    r.texture = index;
    r.texcoord = texcoord;
    r.scale = scale;
    return r;
}

} // namespace

void build_views(bn_gltf_doc *doc)
{
    const tinygltf::Model &m = doc->model;
    for (const auto &b : m.buffers) {
        bn_gltf_buffer v;
        v.data = b.data.data();
        v.size = b.data.size();
        v.uri = cstr(b.uri);
        doc->v_buffers.push_back(v);
    }
    for (const auto &bv : m.bufferViews) {
        bn_gltf_buffer_view v;
        v.buffer = bv.buffer;
        v.offset = bv.byteOffset;
        v.length = bv.byteLength;
        v.stride = bv.byteStride;
        v.target = bv.target;
        doc->v_views.push_back(v);
    }
    for (const auto &a : m.accessors) {
        bn_gltf_accessor v;
        std::memset(&v, 0, sizeof v);
        v.buffer_view = a.bufferView;
        v.offset = a.byteOffset;
        v.count = a.count;
        v.component_type = a.componentType;
        v.components = type_components(a.type);
        v.normalized = a.normalized ? 1 : 0;
        v.has_min_max = v.components > 0 && a.minValues.size() == size_t(v.components) &&
                        a.maxValues.size() == size_t(v.components);
        if (v.has_min_max)
            for (int c = 0; c < v.components; c++) {
                v.min[c] = a.minValues[size_t(c)];
                v.max[c] = a.maxValues[size_t(c)];
            }
        v.sparse = a.sparse.isSparse ? 1 : 0;
        v.name = cstr(a.name);
        doc->v_accessors.push_back(v);
    }
    doc->v_prims.resize(m.meshes.size());
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); pi++) {
            const tinygltf::Primitive &p = m.meshes[mi].primitives[pi];
            bn_gltf_primitive v;
            v.mode = p.mode;
            v.indices = p.indices;
            auto attr = [&](const char *k) {
                auto it = p.attributes.find(k);
                return it == p.attributes.end() ? -1 : it->second;
            };
            v.position = attr("POSITION");
            v.normal = attr("NORMAL");
            v.tangent = attr("TANGENT");
            v.texcoord0 = attr("TEXCOORD_0");
            v.texcoord1 = attr("TEXCOORD_1");
            v.color0 = attr("COLOR_0");
            v.material = p.material;
            v.was_draco = doc->was_draco[mi][pi];
            doc->v_prims[mi].push_back(v);
        }
    }
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        bn_gltf_mesh v;
        v.name = cstr(m.meshes[mi].name);
        v.primitives = doc->v_prims[mi].data();
        v.primitive_count = doc->v_prims[mi].size();
        doc->v_meshes.push_back(v);
    }
    for (const auto &mt : m.materials) {
        bn_gltf_material v;
        std::memset(&v, 0, sizeof v);
        v.name = cstr(mt.name);
        const auto &pbr = mt.pbrMetallicRoughness;
        for (int c = 0; c < 4; c++)
            v.base_color[c] = pbr.baseColorFactor.size() == 4 ? pbr.baseColorFactor[size_t(c)] : 1.0;
        v.metallic = pbr.metallicFactor;
        v.roughness = pbr.roughnessFactor;
        v.base_color_texture = tex_ref(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, 1.0);
        v.metallic_roughness_texture =
            tex_ref(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, 1.0);
        v.normal_texture = tex_ref(mt.normalTexture.index, mt.normalTexture.texCoord, mt.normalTexture.scale);
        v.occlusion_texture =
            tex_ref(mt.occlusionTexture.index, mt.occlusionTexture.texCoord, mt.occlusionTexture.strength);
        v.emissive_texture = tex_ref(mt.emissiveTexture.index, mt.emissiveTexture.texCoord, 1.0);
        for (int c = 0; c < 3; c++)
            v.emissive[c] = mt.emissiveFactor.size() == 3 ? mt.emissiveFactor[size_t(c)] : 0.0;
        v.emissive_strength = 1.0;
        auto es = mt.extensions.find("KHR_materials_emissive_strength");
        if (es != mt.extensions.end() && es->second.IsObject()) {
            const tinygltf::Value &s = es->second.Get("emissiveStrength");
            if (s.IsNumber())
                v.emissive_strength = s.GetNumberAsDouble();
        }
        v.alpha_mode = named(mt.alphaMode, {{"MASK", BN_ALPHA_MASK}, {"BLEND", BN_ALPHA_BLEND}}, BN_ALPHA_OPAQUE);
        v.alpha_cutoff = mt.alphaCutoff;
        v.double_sided = mt.doubleSided ? 1 : 0;
        v.extensions_json = json_or_null(mt.extensions_json_string);
        doc->v_materials.push_back(v);
    }
    for (const auto &n : m.nodes) {
        bn_gltf_node v;
        std::memset(&v, 0, sizeof v);
        v.name = cstr(n.name);
        v.mesh = n.mesh;
        v.camera = n.camera;
        v.light = node_light(n);
        v.skin = n.skin;
        v.children = n.children.data();
        v.child_count = n.children.size();
        v.has_matrix = n.matrix.size() == 16;
        for (int k = 0; k < 16; k++)
            v.matrix[k] = v.has_matrix ? n.matrix[size_t(k)] : (k % 5 == 0 ? 1.0 : 0.0);
        for (int k = 0; k < 3; k++) {
            v.translation[k] = n.translation.size() == 3 ? n.translation[size_t(k)] : 0.0;
            v.scale[k] = n.scale.size() == 3 ? n.scale[size_t(k)] : 1.0;
        }
        for (int k = 0; k < 4; k++)
            v.rotation[k] = n.rotation.size() == 4 ? n.rotation[size_t(k)] : (k == 3 ? 1.0 : 0.0);
        v.extensions_json = json_or_null(n.extensions_json_string);
        doc->v_nodes.push_back(v);
    }
    for (const auto &s : m.scenes) {
        bn_gltf_scene v;
        v.name = cstr(s.name);
        v.nodes = s.nodes.data();
        v.node_count = s.nodes.size();
        doc->v_scenes.push_back(v);
    }
    for (const auto &l : m.lights) {
        bn_gltf_light v;
        std::memset(&v, 0, sizeof v);
        v.name = cstr(l.name);
        v.type = named(l.type,
                       {{"point", BN_LIGHT_POINT}, {"spot", BN_LIGHT_SPOT}, {"directional", BN_LIGHT_DIRECTIONAL}},
                       static_cast<bn_gltf_light_type>(0));
        for (int c = 0; c < 3; c++)
            v.color[c] = l.color.size() == 3 ? l.color[size_t(c)] : 1.0;
        v.intensity = l.intensity;
        v.range = l.range;
        v.inner_cone = l.spot.innerConeAngle;
        v.outer_cone = l.spot.outerConeAngle;
        doc->v_lights.push_back(v);
    }
    for (const auto &c : m.cameras) {
        bn_gltf_camera v;
        std::memset(&v, 0, sizeof v);
        v.name = cstr(c.name);
        v.perspective = c.type != "orthographic";
        if (v.perspective) {
            v.yfov = c.perspective.yfov;
            v.aspect = c.perspective.aspectRatio;
            v.znear = c.perspective.znear;
            v.zfar = c.perspective.zfar;
        } else {
            v.xmag = c.orthographic.xmag;
            v.ymag = c.orthographic.ymag;
            v.znear = c.orthographic.znear;
            v.zfar = c.orthographic.zfar;
        }
        doc->v_cameras.push_back(v);
    }
    for (const auto &im : m.images) {
        bn_gltf_image v;
        v.name = cstr(im.name);
        v.uri = cstr(im.uri);
        v.mime_type = cstr(im.mimeType);
        v.buffer_view = im.bufferView;
        const bool decoded = !im.image.empty();
        v.width = decoded ? im.width : 0;
        v.height = decoded ? im.height : 0;
        v.rgba8 = decoded ? im.image.data() : nullptr;
        doc->v_images.push_back(v);
    }
    for (const auto &s : m.samplers) {
        bn_gltf_sampler v;
        v.mag_filter = s.magFilter < 0 ? 0 : s.magFilter;
        v.min_filter = s.minFilter < 0 ? 0 : s.minFilter;
        v.wrap_s = s.wrapS;
        v.wrap_t = s.wrapT;
        doc->v_samplers.push_back(v);
    }
    for (const auto &t : m.textures) {
        bn_gltf_texture v;
        v.source = t.source;
        v.sampler = t.sampler;
        doc->v_textures.push_back(v);
    }
    doc->v_channels.resize(m.animations.size());
    doc->v_asamplers.resize(m.animations.size());
    for (size_t i = 0; i < m.animations.size(); i++) {
        const tinygltf::Animation &an = m.animations[i];
        for (const auto &c : an.channels) {
            bn_gltf_anim_channel v;
            v.sampler = c.sampler;
            v.node = c.target_node;
            v.path = named(c.target_path,
                           {{"translation", BN_ANIM_TRANSLATION},
                            {"rotation", BN_ANIM_ROTATION},
                            {"scale", BN_ANIM_SCALE},
                            {"weights", BN_ANIM_WEIGHTS}},
                           static_cast<bn_gltf_anim_path>(0));
            doc->v_channels[i].push_back(v);
        }
        for (const auto &s : an.samplers) {
            bn_gltf_anim_sampler v;
            v.input = s.input;
            v.output = s.output;
            v.interpolation = named(s.interpolation, {{"STEP", BN_INTERP_STEP}, {"CUBICSPLINE", BN_INTERP_CUBICSPLINE}},
                                    BN_INTERP_LINEAR);
            doc->v_asamplers[i].push_back(v);
        }
        bn_gltf_animation v;
        v.name = cstr(an.name);
        v.channels = doc->v_channels[i].data();
        v.channel_count = doc->v_channels[i].size();
        v.samplers = doc->v_asamplers[i].data();
        v.sampler_count = doc->v_asamplers[i].size();
        doc->v_animations.push_back(v);
    }
    for (const auto &s : m.extensionsUsed)
        doc->v_used.push_back(s.c_str());
    for (const auto &s : m.extensionsRequired)
        doc->v_required.push_back(s.c_str());

    bn_gltf_view &w = doc->view;
    w.buffers = doc->v_buffers.data();
    w.buffer_count = doc->v_buffers.size();
    w.buffer_views = doc->v_views.data();
    w.buffer_view_count = doc->v_views.size();
    w.accessors = doc->v_accessors.data();
    w.accessor_count = doc->v_accessors.size();
    w.meshes = doc->v_meshes.data();
    w.mesh_count = doc->v_meshes.size();
    w.materials = doc->v_materials.data();
    w.material_count = doc->v_materials.size();
    w.nodes = doc->v_nodes.data();
    w.node_count = doc->v_nodes.size();
    w.scenes = doc->v_scenes.data();
    w.scene_count = doc->v_scenes.size();
    w.lights = doc->v_lights.data();
    w.light_count = doc->v_lights.size();
    w.cameras = doc->v_cameras.data();
    w.camera_count = doc->v_cameras.size();
    w.images = doc->v_images.data();
    w.image_count = doc->v_images.size();
    w.samplers = doc->v_samplers.data();
    w.sampler_count = doc->v_samplers.size();
    w.textures = doc->v_textures.data();
    w.texture_count = doc->v_textures.size();
    w.animations = doc->v_animations.data();
    w.animation_count = doc->v_animations.size();
    w.default_scene = m.defaultScene;
    w.extensions_used = doc->v_used.data();
    w.extensions_used_count = doc->v_used.size();
    w.extensions_required = doc->v_required.data();
    w.extensions_required_count = doc->v_required.size();
    w.generator = cstr(m.asset.generator);
    w.extensions_json = json_or_null(m.extensions_json_string);
    w.base_dir = cstr(doc->base_dir);
    w.is_binary = doc->is_binary ? 1 : 0;
}

} // namespace bn_gltf_internal
