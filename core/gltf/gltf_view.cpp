/* gltf_view.cpp: the plain C views of bn_gltf.h (bn_gltf_view and the
 * arrays it points into), built once after a load from the tinygltf model,
 * with the extensions the views interpret (KHR_texture_transform,
 * EXT_mesh_gpu_instancing, the image-format extensions of textures). */
#include <cctype>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf_accessor.hpp"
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

using json = nlohmann::json;

/* The member `name` of an object's raw "extensions" JSON text (null when absent). */
json extension_of(const std::string &extensions_json, const char *name)
{
    if (is_null_json_text(extensions_json))
        return json();
    json e = json::parse(extensions_json, nullptr, false);
    if (!e.is_object())
        return json();
    auto it = e.find(name);
    return it == e.end() ? json() : *it;
}

/* A number array member of exactly n numbers into out (absent: false). */
bool numbers(const json &o, const char *k, size_t n, double *out, const std::string &where)
{
    auto it = o.find(k);
    if (it == o.end())
        return false;
    if (!it->is_array() || it->size() != n)
        fail(BN_ERR_INVALID, where + "/" + k + ": must be an array of " + num(n) + " numbers");
    for (size_t i = 0; i < n; i++) {
        if (!(*it)[i].is_number() || !std::isfinite((*it)[i].get<double>()))
            fail(BN_ERR_INVALID, where + "/" + k + "/" + num(i) + ": not a finite number");
        out[i] = (*it)[i].get<double>();
    }
    return true;
}

/* A texture reference with KHR_texture_transform applied: the 2x3 map
 * T(offset) R(rotation) S(scale) of the extension (docs/ecosystem.md
 * §7.2), and its texCoord override. where is the JSON pointer
 * of the textureInfo object. */
bn_gltf_texture_ref tex_ref(const bn_gltf_doc *doc, int index, int texcoord, double scale,
                            const std::string &extensions_json, const std::string &where)
{
    bn_gltf_texture_ref r;
    r.texture = index;
    r.texcoord = texcoord;
    r.scale = scale;
    r.has_transform = 0;
    const double identity[6] = {1, 0, 0, 0, 1, 0};
    std::memcpy(r.uv_transform, identity, sizeof identity);
    if (index < 0)
        return r;
    const json t = extension_of(extensions_json, "KHR_texture_transform");
    if (t.is_null())
        return r;
    const std::string w = doc->name + ": " + where + "/extensions/KHR_texture_transform";
    if (!t.is_object())
        fail(BN_ERR_INVALID, w + ": not an object");
    double off[2] = {0, 0}, sc[2] = {1, 1}, rot = 0;
    numbers(t, "offset", 2, off, w);
    numbers(t, "scale", 2, sc, w);
    auto ri = t.find("rotation");
    if (ri != t.end()) {
        if (!ri->is_number() || !std::isfinite(ri->get<double>()))
            fail(BN_ERR_INVALID, w + "/rotation: not a finite number");
        rot = ri->get<double>();
    }
    auto tc = t.find("texCoord");
    if (tc != t.end()) {
        if (!tc->is_number_integer() || tc->get<long long>() < 0 || tc->get<long long>() > INT_MAX)
            fail(BN_ERR_INVALID, w + "/texCoord: not a non-negative integer");
        r.texcoord = static_cast<int>(tc->get<long long>());
    }
    const double c = std::cos(rot), s = std::sin(rot);
    r.uv_transform[0] = c * sc[0];
    r.uv_transform[1] = s * sc[1];
    r.uv_transform[2] = off[0];
    r.uv_transform[3] = -s * sc[0];
    r.uv_transform[4] = c * sc[1];
    r.uv_transform[5] = off[1];
    r.has_transform = 1;
    return r;
}

/* The image-format extensions of a texture, in the order they are looked
 * for (bn_gltf_extension_support: FALLBACK_ONLY). */
const char *const kImageExts[] = {"KHR_texture_basisu", "EXT_texture_webp", "EXT_texture_avif", "MSFT_texture_dds"};

bool ends_with_nocase(const std::string &s, const char *suffix)
{
    const size_t n = std::strlen(suffix);
    if (s.size() < n)
        return false;
    for (size_t i = 0; i < n; i++)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i])
            return false;
    return true;
}

/* The image-format extension whose format a core image is in (by mimeType
 * or the URI's file extension), or nullptr for PNG/JPEG/anything else. */
const char *image_format_extension(const tinygltf::Image &im)
{
    const std::string &mt = im.mimeType;
    const std::string path = im.uri.substr(0, im.uri.find_first_of("?#"));
    if (mt == "image/ktx2" || (!bn_uri_is_data(im.uri.c_str()) && ends_with_nocase(path, ".ktx2")))
        return kImageExts[0];
    if (mt == "image/webp" || (!bn_uri_is_data(im.uri.c_str()) && ends_with_nocase(path, ".webp")))
        return kImageExts[1];
    if (mt == "image/avif" || (!bn_uri_is_data(im.uri.c_str()) && ends_with_nocase(path, ".avif")))
        return kImageExts[2];
    if (mt == "image/vnd-ms.dds" || (!bn_uri_is_data(im.uri.c_str()) && ends_with_nocase(path, ".dds")))
        return kImageExts[3];
    return nullptr;
}

/* The texture's view: its image-format extension and that extension's
 * image; a core source that is itself in such a format (a KTX2 image named
 * as the core source, as some exporters write) is no fallback: it moves to
 * image_extension_source and source becomes -1. */
bn_gltf_texture texture_view(bn_gltf_doc *doc, size_t i)
{
    const tinygltf::Texture &t = doc->model.textures[i];
    bn_gltf_texture v;
    v.source = t.source;
    v.sampler = t.sampler;
    v.image_extension = "";
    v.image_extension_source = -1;
    for (const char *name : kImageExts) {
        const json e = extension_of(t.extensions_json_string, name);
        if (e.is_null())
            continue;
        const std::string w = doc->name + ": /textures/" + num(i) + "/extensions/" + name;
        if (!e.is_object())
            fail(BN_ERR_INVALID, w + ": not an object");
        auto src = e.find("source");
        if (src != e.end()) {
            if (!src->is_number_integer() || src->get<long long>() < 0 ||
                src->get<long long>() >= static_cast<long long>(doc->model.images.size()))
                fail(BN_ERR_INVALID, w + "/source: not an image index (" + num(doc->model.images.size()) +
                                         " images)");
            v.image_extension_source = static_cast<int>(src->get<long long>());
        }
        doc->tex_image_ext[i] = name;
        v.image_extension = doc->tex_image_ext[i].c_str();
        break;
    }
    if (v.source >= 0 && size_t(v.source) < doc->model.images.size()) {
        const char *fmt = image_format_extension(doc->model.images[size_t(v.source)]);
        if (fmt) {
            if (v.image_extension_source < 0) {
                doc->tex_image_ext[i] = fmt;
                v.image_extension = doc->tex_image_ext[i].c_str();
                v.image_extension_source = v.source;
            }
            doc->warning("/textures/" + num(i) + "/source: image " + num(v.source) + " is in the format of " + fmt +
                         ", not a core (PNG/JPEG) fallback; the texture has no core source");
            v.source = -1;
        }
    }
    return v;
}

/* EXT_mesh_gpu_instancing of node i: the accessor counts agree, the
 * TRANSLATION/ROTATION/SCALE types are those the extension allows, and their
 * values are decoded into doc->instances[i]. */
void node_instancing(bn_gltf_doc *doc, size_t i, bn_gltf_node *v)
{
    v->instance_count = 0;
    v->instance_translation = v->instance_rotation = v->instance_scale = -1;
    const tinygltf::Model &m = doc->model;
    const json e = extension_of(m.nodes[i].extensions_json_string, "EXT_mesh_gpu_instancing");
    if (e.is_null())
        return;
    const std::string w = doc->name + ": /nodes/" + num(i) + "/extensions/EXT_mesh_gpu_instancing";
    if (!e.is_object())
        fail(BN_ERR_INVALID, w + ": not an object");
    auto at = e.find("attributes");
    if (at == e.end() || !at->is_object() || at->empty())
        fail(BN_ERR_INVALID, w + "/attributes: missing or empty");
    bool have_count = false;
    size_t count = 0;
    for (auto it = at->begin(); it != at->end(); ++it) {
        const std::string aw = w + "/attributes/" + ptr_token(it.key());
        if (!it->is_number_integer() || it->get<long long>() < 0 ||
            it->get<long long>() >= static_cast<long long>(m.accessors.size()))
            fail(BN_ERR_INVALID, aw + ": not an accessor index (" + num(m.accessors.size()) + " accessors)");
        const int ai = static_cast<int>(it->get<long long>());
        const tinygltf::Accessor &a = m.accessors[size_t(ai)];
        if (have_count && a.count != count)
            fail(BN_ERR_INVALID, aw + ": accessor " + num(ai) + " has " + num(a.count) + " elements, another " +
                                     num(count) + " (the counts must agree)");
        have_count = true;
        count = a.count;
        const bool is_float = a.componentType == BN_GLTF_FLOAT;
        const bool norm8_16 = a.normalized && (a.componentType == BN_GLTF_BYTE || a.componentType == BN_GLTF_SHORT);
        const bool int8_16 = a.componentType == BN_GLTF_BYTE || a.componentType == BN_GLTF_UNSIGNED_BYTE ||
                             a.componentType == BN_GLTF_SHORT || a.componentType == BN_GLTF_UNSIGNED_SHORT;
        if (it.key() == "TRANSLATION" || it.key() == "SCALE") {
            /* float, or (KHR_mesh_quantization) 8/16-bit integers, normalized or not */
            if (a.type != TINYGLTF_TYPE_VEC3 || !(is_float || int8_16))
                fail(BN_ERR_INVALID, aw + ": accessor " + num(ai) + " must be a float (or quantized) VEC3");
            (it.key() == "TRANSLATION" ? v->instance_translation : v->instance_scale) = ai;
        } else if (it.key() == "ROTATION") {
            if (a.type != TINYGLTF_TYPE_VEC4 || !(is_float || norm8_16))
                fail(BN_ERR_INVALID, aw + ": accessor " + num(ai) +
                                         " must be a VEC4 of floats or normalized bytes/shorts");
            v->instance_rotation = ai;
        }
    }
    if (count == 0)
        fail(BN_ERR_INVALID, w + ": the attribute accessors have no elements");
    bn_gltf_doc::Instances &in = doc->instances[i];
    if (v->instance_translation >= 0)
        in.t = read_floats(doc, v->instance_translation);
    if (v->instance_rotation >= 0)
        in.r = read_floats(doc, v->instance_rotation);
    if (v->instance_scale >= 0)
        in.s = read_floats(doc, v->instance_scale);
    v->instance_count = count;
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
    doc->v_targets.resize(m.meshes.size());
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        doc->v_targets[mi].resize(m.meshes[mi].primitives.size());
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
            for (int t = 0; t < BN_GLTF_MAX_TEXCOORD; t++)
                v.texcoord[t] = attr(("TEXCOORD_" + num(t)).c_str());
            v.texcoord0 = v.texcoord[0];
            v.texcoord1 = v.texcoord[1];
            v.color0 = attr("COLOR_0");
            v.joints0 = attr("JOINTS_0");
            v.weights0 = attr("WEIGHTS_0");
            v.material = p.material;
            v.was_draco = doc->was_draco[mi][pi];
            std::vector<bn_gltf_morph_target> &tg = doc->v_targets[mi][pi];
            for (const auto &t : p.targets) {
                auto tattr = [&](const char *k) {
                    auto it = t.find(k);
                    return it == t.end() ? -1 : it->second;
                };
                bn_gltf_morph_target mt;
                mt.position = tattr("POSITION");
                mt.normal = tattr("NORMAL");
                mt.tangent = tattr("TANGENT");
                tg.push_back(mt);
            }
            v.targets = tg.empty() ? nullptr : tg.data();
            v.target_count = tg.size();
            /* was_meshopt: any accessor of the primitive reads a decoded bufferView */
            v.was_meshopt = 0;
            auto meshopt_acc = [&](int a) {
                if (a < 0 || size_t(a) >= m.accessors.size())
                    return;
                const int bv = m.accessors[size_t(a)].bufferView;
                if (bv >= 0 && size_t(bv) < doc->view_meshopt.size() && doc->view_meshopt[size_t(bv)])
                    v.was_meshopt = 1;
            };
            meshopt_acc(p.indices);
            for (const auto &at : p.attributes)
                meshopt_acc(at.second);
            for (const auto &t : p.targets)
                for (const auto &at : t)
                    meshopt_acc(at.second);
            doc->v_prims[mi].push_back(v);
        }
    }
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        bn_gltf_mesh v;
        v.name = cstr(m.meshes[mi].name);
        v.primitives = doc->v_prims[mi].data();
        v.primitive_count = doc->v_prims[mi].size();
        v.weights = m.meshes[mi].weights.empty() ? nullptr : m.meshes[mi].weights.data();
        v.weight_count = m.meshes[mi].weights.size();
        doc->v_meshes.push_back(v);
    }
    for (size_t i = 0; i < m.materials.size(); i++) {
        const tinygltf::Material &mt = m.materials[i];
        const std::string w = "/materials/" + num(i);
        bn_gltf_material v;
        std::memset(&v, 0, sizeof v);
        v.name = cstr(mt.name);
        const auto &pbr = mt.pbrMetallicRoughness;
        for (int c = 0; c < 4; c++)
            v.base_color[c] = pbr.baseColorFactor.size() == 4 ? pbr.baseColorFactor[size_t(c)] : 1.0;
        v.metallic = pbr.metallicFactor;
        v.roughness = pbr.roughnessFactor;
        v.base_color_texture = tex_ref(doc, pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, 1.0,
                                       pbr.baseColorTexture.extensions_json_string,
                                       w + "/pbrMetallicRoughness/baseColorTexture");
        v.metallic_roughness_texture =
            tex_ref(doc, pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, 1.0,
                    pbr.metallicRoughnessTexture.extensions_json_string,
                    w + "/pbrMetallicRoughness/metallicRoughnessTexture");
        v.normal_texture = tex_ref(doc, mt.normalTexture.index, mt.normalTexture.texCoord, mt.normalTexture.scale,
                                   mt.normalTexture.extensions_json_string, w + "/normalTexture");
        v.occlusion_texture =
            tex_ref(doc, mt.occlusionTexture.index, mt.occlusionTexture.texCoord, mt.occlusionTexture.strength,
                    mt.occlusionTexture.extensions_json_string, w + "/occlusionTexture");
        v.emissive_texture = tex_ref(doc, mt.emissiveTexture.index, mt.emissiveTexture.texCoord, 1.0,
                                     mt.emissiveTexture.extensions_json_string, w + "/emissiveTexture");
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
    doc->instances.assign(m.nodes.size(), bn_gltf_doc::Instances());
    for (size_t ni = 0; ni < m.nodes.size(); ni++) {
        const tinygltf::Node &n = m.nodes[ni];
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
        if (v.has_matrix)
            std::memcpy(v.local, v.matrix, sizeof v.local);
        else
            trs_matrix(v.translation, v.rotation, v.scale, v.local);
        v.weights = n.weights.empty() ? nullptr : n.weights.data();
        v.weight_count = n.weights.size();
        node_instancing(doc, ni, &v);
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
    doc->tex_image_ext.assign(m.textures.size(), std::string());
    for (size_t i = 0; i < m.textures.size(); i++)
        doc->v_textures.push_back(texture_view(doc, i));
    for (const auto &sk : m.skins) {
        bn_gltf_skin v;
        v.name = cstr(sk.name);
        v.joints = sk.joints.empty() ? nullptr : sk.joints.data();
        v.joint_count = sk.joints.size();
        v.inverse_bind_matrices = sk.inverseBindMatrices;
        v.skeleton = sk.skeleton;
        doc->v_skins.push_back(v);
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
    w.skins = doc->v_skins.data();
    w.skin_count = doc->v_skins.size();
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
