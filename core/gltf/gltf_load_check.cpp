/* gltf_load_check.cpp: the checks after tinygltf (see gltf_doc.hpp, load
 * step 4): every index in range, the node hierarchy a forest, every Draco
 * primitive decoded and its buffer views repaired. */
#include <string>
#include <utility>
#include <vector>

#include "bn/bn_checked.h"
#include "gltf_doc.hpp"
#include "gltf_load.hpp"

namespace bn_gltf_internal {

namespace {

void check_ref(int v, size_t n, bool optional, const std::string &where)
{
    if (optional && v == -1)
        return;
    if (v < 0 || size_t(v) >= n)
        fail(BN_ERR_INVALID, where + ": index " + num(v) + " out of range (" + num(n) + ")");
}

/* The bytes of a bufferView an accessor-like block of `count` elements of
 * `elem` bytes at `offset` with `stride` (0: elem) needs, within the view. */
void check_in_view(const tinygltf::Model &m, int view, size_t offset, uint64_t count, size_t elem, size_t stride,
                   const std::string &w)
{
    if (view < 0 || size_t(view) >= m.bufferViews.size() || count == 0)
        return;
    const tinygltf::BufferView &v = m.bufferViews[size_t(view)];
    const uint64_t st = stride ? stride : elem;
    uint64_t need;
    if (__builtin_mul_overflow(count - 1, st, &need) || __builtin_add_overflow(need, uint64_t(offset) + elem, &need) ||
        need > v.byteLength)
        fail(BN_ERR_INVALID, w + ": count " + num(size_t(count)) + " needs " +
                                 (need == 0 ? std::string("more than 2^64") : num(size_t(need))) +
                                 " bytes of bufferView " + num(view) + ", which holds " + num(v.byteLength));
}

/* An accessor's declared count against its bufferView (and its sparse
 * storage against theirs), then its decoded size against the budget: an
 * accessor without a bufferView is legal (zeros) and only the budget bounds
 * it. */
void check_accessor_size(const bn_gltf_doc *doc, size_t i, const std::string &w)
{
    const tinygltf::Model &m = doc->model;
    const tinygltf::Accessor &a = m.accessors[i];
    const int comps = type_components(a.type);
    const size_t csize = size_t(component_size(a.componentType));
    if (comps <= 0)
        return; /* tinygltf refused the type already */
    const size_t elem = csize * size_t(comps);
    size_t stride = 0;
    if (a.bufferView >= 0 && m.bufferViews[size_t(a.bufferView)].byteStride > 0)
        stride = size_t(m.bufferViews[size_t(a.bufferView)].byteStride);
    check_in_view(m, a.bufferView, a.byteOffset, a.count, elem, stride, w + "/count");
    if (a.sparse.isSparse) {
        const uint64_t sc = uint64_t(a.sparse.count);
        if (a.sparse.count < 1 || sc > a.count)
            fail(BN_ERR_INVALID, w + "/sparse/count: " + num(a.sparse.count) + " is not in [1, count " +
                                     num(a.count) + "]");
        const int ict = a.sparse.indices.componentType;
        if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail(BN_ERR_INVALID, w + "/sparse/indices/componentType: " + num(ict) + " is not an unsigned type");
        check_in_view(m, a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), sc,
                      size_t(component_size(ict)), 0, w + "/sparse/count");
        check_in_view(m, a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), sc, elem, 0,
                      w + "/sparse/count");
    }
    doc->take(bn_budget_accessor_bytes(a.count, unsigned(comps)), w + "/count",
              a.bufferView < 0 ? "accessor data without a bufferView, read as floats" : "accessor data read as floats");
}

} // namespace

void check_placed_meshes(const bn_gltf_doc *doc)
{
    const tinygltf::Model &m = doc->model;
    /* bytes of each mesh: the accessors its primitives read */
    std::vector<uint64_t> mesh_bytes(m.meshes.size(), 0);
    auto acc = [&](int ai) -> uint64_t {
        if (ai < 0 || size_t(ai) >= m.accessors.size())
            return 0;
        const int c = type_components(m.accessors[size_t(ai)].type);
        return bn_budget_accessor_bytes(m.accessors[size_t(ai)].count, unsigned(c > 0 ? c : 0));
    };
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        uint64_t b = 0;
        for (const tinygltf::Primitive &p : m.meshes[mi].primitives) {
            bn_budget_add(&b, acc(p.indices), UINT64_MAX);
            for (const auto &at : p.attributes)
                bn_budget_add(&b, acc(at.second), UINT64_MAX);
            for (const auto &t : p.targets)
                for (const auto &at : t)
                    bn_budget_add(&b, acc(at.second), UINT64_MAX);
        }
        mesh_bytes[mi] = b;
    }
    const bn_gltf_view &v = doc->view;
    for (size_t ni = 0; ni < v.node_count; ni++) {
        const bn_gltf_node &n = v.nodes[ni];
        if (n.mesh < 0 || size_t(n.mesh) >= mesh_bytes.size())
            continue;
        uint64_t b = mesh_bytes[size_t(n.mesh)];
        const uint64_t copies = n.instance_count > 0 ? uint64_t(n.instance_count) : 1;
        if (__builtin_mul_overflow(b, copies, &b))
            b = UINT64_MAX;
        doc->take(b, doc->name + ": /nodes/" + num(ni) + "/mesh",
                  copies > 1 ? "the world-space copies of its mesh, one per instance" : "the world-space copy of its mesh");
    }
}

int node_light(const tinygltf::Node &n)
{
    auto it = n.extensions.find("KHR_lights_punctual");
    if (it == n.extensions.end() || !it->second.IsObject())
        return -1;
    const tinygltf::Value &l = it->second.Get("light");
    return l.IsInt() ? l.GetNumberAsInt() : -2;
}

void check_references(const bn_gltf_doc *doc)
{
    const tinygltf::Model &m = doc->model;
    const std::string pre = doc->name + ": ";
    for (size_t i = 0; i < m.bufferViews.size(); i++) {
        const tinygltf::BufferView &v = m.bufferViews[i];
        const std::string w = pre + "/bufferViews/" + num(i);
        check_ref(v.buffer, m.buffers.size(), false, w + "/buffer");
        size_t end;
        if (!bn_size_add(v.byteOffset, v.byteLength, &end) || end > m.buffers[size_t(v.buffer)].data.size())
            fail(BN_ERR_INVALID, w + ": exceeds its buffer");
    }
    for (size_t i = 0; i < m.accessors.size(); i++) {
        const tinygltf::Accessor &a = m.accessors[i];
        const std::string w = pre + "/accessors/" + num(i);
        check_ref(a.bufferView, m.bufferViews.size(), true, w + "/bufferView");
        if (a.sparse.isSparse) {
            check_ref(a.sparse.indices.bufferView, m.bufferViews.size(), false, w + "/sparse/indices/bufferView");
            check_ref(a.sparse.values.bufferView, m.bufferViews.size(), false, w + "/sparse/values/bufferView");
        }
        if (!component_size(a.componentType))
            fail(BN_ERR_INVALID, w + "/componentType: " + num(a.componentType) + " is not a glTF 2.0 type");
        check_accessor_size(doc, i, w);
    }
    for (size_t i = 0; i < m.images.size(); i++)
        check_ref(m.images[i].bufferView, m.bufferViews.size(), true, pre + "/images/" + num(i) + "/bufferView");
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); pi++) {
            const tinygltf::Primitive &p = m.meshes[mi].primitives[pi];
            const std::string w = pre + prim_ptr(mi, pi);
            check_ref(p.indices, m.accessors.size(), true, w + "/indices");
            check_ref(p.material, m.materials.size(), true, w + "/material");
            for (const auto &at : p.attributes)
                check_ref(at.second, m.accessors.size(), false, w + "/attributes/" + ptr_token(at.first));
            for (size_t t = 0; t < p.targets.size(); t++)
                for (const auto &at : p.targets[t])
                    check_ref(at.second, m.accessors.size(), false,
                              w + "/targets/" + num(t) + "/" + ptr_token(at.first));
        }
    }
    std::vector<int> parent(m.nodes.size(), -1);
    for (size_t i = 0; i < m.nodes.size(); i++) {
        const tinygltf::Node &n = m.nodes[i];
        const std::string w = pre + "/nodes/" + num(i);
        check_ref(n.mesh, m.meshes.size(), true, w + "/mesh");
        check_ref(n.camera, m.cameras.size(), true, w + "/camera");
        check_ref(n.skin, m.skins.size(), true, w + "/skin");
        check_ref(node_light(n), m.lights.size(), true, w + "/extensions/KHR_lights_punctual/light");
        if (!n.matrix.empty() && n.matrix.size() != 16)
            fail(BN_ERR_INVALID, w + "/matrix: must have 16 numbers");
        if ((!n.translation.empty() && n.translation.size() != 3) || (!n.rotation.empty() && n.rotation.size() != 4) ||
            (!n.scale.empty() && n.scale.size() != 3))
            fail(BN_ERR_INVALID, w + ": translation/rotation/scale has the wrong length");
        for (size_t c = 0; c < n.children.size(); c++) {
            const int ch = n.children[c];
            check_ref(ch, m.nodes.size(), false, w + "/children/" + num(c));
            if (parent[size_t(ch)] != -1 || size_t(ch) == i)
                fail(BN_ERR_INVALID, w + "/children/" + num(c) + ": node " + num(ch) + " has more than one parent");
            parent[size_t(ch)] = int(i);
        }
    }
    /* With one parent each, a cycle is a chain of parents that comes back to
     * itself: walk up from each node, marking the path, until a root or a
     * node already known to be fine (linear time). */
    std::vector<char> state(m.nodes.size(), 0); /* 0 unseen, 1 on the current path, 2 fine */
    std::vector<size_t> path;
    for (size_t i = 0; i < m.nodes.size(); i++) {
        path.clear();
        int n = int(i);
        while (n != -1 && state[size_t(n)] == 0) {
            state[size_t(n)] = 1;
            path.push_back(size_t(n));
            n = parent[size_t(n)];
        }
        if (n != -1 && state[size_t(n)] == 1)
            fail(BN_ERR_INVALID, pre + "/nodes/" + num(n) + ": the node hierarchy has a cycle");
        for (size_t k : path)
            state[k] = 2;
    }
    for (size_t i = 0; i < m.scenes.size(); i++)
        for (size_t k = 0; k < m.scenes[i].nodes.size(); k++)
            check_ref(m.scenes[i].nodes[k], m.nodes.size(), false, pre + "/scenes/" + num(i) + "/nodes/" + num(k));
    check_ref(m.defaultScene, m.scenes.size(), true, pre + "/scene");
    for (size_t i = 0; i < m.textures.size(); i++) {
        check_ref(m.textures[i].source, m.images.size(), true, pre + "/textures/" + num(i) + "/source");
        check_ref(m.textures[i].sampler, m.samplers.size(), true, pre + "/textures/" + num(i) + "/sampler");
    }
    for (size_t i = 0; i < m.materials.size(); i++) {
        const tinygltf::Material &mt = m.materials[i];
        const std::string w = pre + "/materials/" + num(i);
        const size_t nt = m.textures.size();
        check_ref(mt.pbrMetallicRoughness.baseColorTexture.index, nt, true,
                  w + "/pbrMetallicRoughness/baseColorTexture/index");
        check_ref(mt.pbrMetallicRoughness.metallicRoughnessTexture.index, nt, true,
                  w + "/pbrMetallicRoughness/metallicRoughnessTexture/index");
        check_ref(mt.normalTexture.index, nt, true, w + "/normalTexture/index");
        check_ref(mt.occlusionTexture.index, nt, true, w + "/occlusionTexture/index");
        check_ref(mt.emissiveTexture.index, nt, true, w + "/emissiveTexture/index");
    }
    for (size_t i = 0; i < m.animations.size(); i++) {
        const tinygltf::Animation &an = m.animations[i];
        const std::string w = pre + "/animations/" + num(i);
        for (size_t c = 0; c < an.channels.size(); c++) {
            check_ref(an.channels[c].sampler, an.samplers.size(), false, w + "/channels/" + num(c) + "/sampler");
            check_ref(an.channels[c].target_node, m.nodes.size(), true, w + "/channels/" + num(c) + "/target/node");
        }
        for (size_t s = 0; s < an.samplers.size(); s++) {
            check_ref(an.samplers[s].input, m.accessors.size(), false, w + "/samplers/" + num(s) + "/input");
            check_ref(an.samplers[s].output, m.accessors.size(), false, w + "/samplers/" + num(s) + "/output");
        }
    }
    for (size_t i = 0; i < m.skins.size(); i++) {
        const tinygltf::Skin &s = m.skins[i];
        const std::string w = pre + "/skins/" + num(i);
        check_ref(s.inverseBindMatrices, m.accessors.size(), true, w + "/inverseBindMatrices");
        check_ref(s.skeleton, m.nodes.size(), true, w + "/skeleton");
        for (size_t j = 0; j < s.joints.size(); j++)
            check_ref(s.joints[j], m.nodes.size(), false, w + "/joints/" + num(j));
    }
}

/* tinygltf ignores ParseDracoExtension's result: confirm that every Draco
 * primitive's accessors were repointed at decoded data, then repair what it
 * wrote (targets swapped; Draco's byte offset and stride copied although the
 * decoded data is tightly packed from offset 0). */
void finish_draco(bn_gltf_doc *doc)
{
    tinygltf::Model &m = doc->model;
    doc->was_draco.assign(m.meshes.size(), std::vector<char>());
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        doc->was_draco[mi].assign(m.meshes[mi].primitives.size(), 0);
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); pi++) {
            tinygltf::Primitive &p = m.meshes[mi].primitives[pi];
            auto ext = p.extensions.find(kDraco);
            if (ext == p.extensions.end())
                continue;
            const std::string where = doc->name + ": " + prim_ptr(mi, pi);
            const tinygltf::Value &attrs = ext->second.Get("attributes");
            std::vector<std::pair<int, int>> acc_target; /* accessor, target */
            if (p.indices >= 0)
                acc_target.emplace_back(p.indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
            if (attrs.IsObject()) {
                for (const std::string &k : attrs.Keys()) {
                    auto at = p.attributes.find(k);
                    if (at != p.attributes.end())
                        acc_target.emplace_back(at->second, TINYGLTF_TARGET_ARRAY_BUFFER);
                }
            }
            if (acc_target.empty() || (p.indices >= 0 && acc_target.size() < 2))
                fail(BN_ERR_PARSE, where + ": KHR_draco_mesh_compression was not decoded (no attributes)");
            for (const auto &at : acc_target) {
                if (at.first < 0 || size_t(at.first) >= m.accessors.size())
                    fail(BN_ERR_PARSE, where + ": KHR_draco_mesh_compression: accessor out of range");
                tinygltf::Accessor &a = m.accessors[size_t(at.first)];
                if (a.bufferView < 0 || size_t(a.bufferView) < doc->json_buffer_views ||
                    size_t(a.bufferView) >= m.bufferViews.size())
                    fail(BN_ERR_PARSE, where + ": KHR_draco_mesh_compression was not decoded (accessor " +
                                           num(at.first) + " still has no decoded data)");
                tinygltf::BufferView &v = m.bufferViews[size_t(a.bufferView)];
                v.target = at.second;
                v.byteOffset = 0;
                v.byteStride = 0;
                a.byteOffset = 0;
                a.sparse = tinygltf::Accessor().sparse;
            }
            doc->was_draco[mi][pi] = 1;
        }
    }
}

} // namespace bn_gltf_internal
