/* gltf_save_json.cpp: the post-pass on the JSON tinygltf serialized (see
 * gltf_doc.hpp, save pipeline): raw extensions/extras and integer min/max
 * restored, extensionsUsed/Required maintained, buffer views compacted and
 * merged into one buffer. */
#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bn/bn_checked.h"
#include "gltf_doc.hpp"
#include "gltf_save.hpp"

namespace bn_gltf_internal {

namespace {

using json = nlohmann::json;

/* Put back an object's raw "extensions"/"extras" (lost partly in tinygltf's
 * Value); keys in `skip` keep what tinygltf wrote (our own edits). */
void restore_raw(json *obj, const std::string &ext_raw, const std::string &extras_raw,
                 const std::set<std::string> &skip)
{
    const bool has_ext = !is_null_json_text(ext_raw), has_extras = !is_null_json_text(extras_raw);
    if (!has_ext && !has_extras)
        return;
    if (obj->is_null())
        *obj = json::object();
    if (!obj->is_object())
        return;
    if (has_ext) {
        const json raw = json::parse(ext_raw);
        if (raw.is_object()) {
            json ext = obj->contains("extensions") && (*obj)["extensions"].is_object() ? (*obj)["extensions"]
                                                                                        : json::object();
            for (auto it = raw.begin(); it != raw.end(); ++it)
                if (!skip.count(it.key()))
                    ext[it.key()] = *it;
            if (ext.empty())
                obj->erase("extensions");
            else
                (*obj)["extensions"] = ext;
        }
    }
    if (has_extras)
        (*obj)["extras"] = json::parse(extras_raw);
}

json *array_item(json &J, const char *key, size_t i)
{
    if (!J.contains(key) || !J[key].is_array() || i >= J[key].size())
        return nullptr;
    return &J[key][i];
}

template <class T> void restore_array(json &J, const char *key, const std::vector<T> &items, size_t n)
{
    for (size_t i = 0; i < std::min(n, items.size()); i++)
        if (json *o = array_item(J, key, i))
            restore_raw(o, items[i].extensions_json_string, items[i].extras_json_string, {});
}

bool has_key_deep(const json &j, const char *key)
{
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            if (it.key() == key || has_key_deep(*it, key))
                return true;
    } else if (j.is_array()) {
        for (const json &c : j)
            if (has_key_deep(c, key))
                return true;
    }
    return false;
}

/* Does any extension or extras (except a primitive's Draco object) name a
 * bufferView? Then bufferViews keep their indices. */
bool extensions_reference_views(const json &j, bool in_prim)
{
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (it.key() == "extensions" && it->is_object()) {
                for (auto e = it->begin(); e != it->end(); ++e) {
                    if (in_prim && e.key() == kDraco)
                        continue;
                    if (has_key_deep(*e, "bufferView"))
                        return true;
                }
            } else if (it.key() == "extras") {
                if (has_key_deep(*it, "bufferView"))
                    return true;
            } else if (extensions_reference_views(*it, it.key() == "primitives")) {
                return true;
            }
        }
    } else if (j.is_array()) {
        for (const json &c : j)
            if (extensions_reference_views(c, in_prim))
                return true;
    }
    return false;
}

void set_list(json &J, const char *key, const std::vector<std::string> &v)
{
    if (v.empty())
        J.erase(key);
    else
        J[key] = v;
}

/* Calls f(o) for every object o of J whose integer "bufferView" names a
 * buffer view: accessors, their sparse indices and values, images, and the
 * Draco objects of primitives. */
template <class F> void for_each_view_ref(json &J, F &&f)
{
    auto at = [&](json &o) {
        if (o.is_object() && o.contains("bufferView") && o["bufferView"].is_number_integer())
            f(o);
    };
    if (J.contains("accessors"))
        for (json &a : J["accessors"]) {
            at(a);
            if (a.contains("sparse")) {
                if (a["sparse"].contains("indices"))
                    at(a["sparse"]["indices"]);
                if (a["sparse"].contains("values"))
                    at(a["sparse"]["values"]);
            }
        }
    if (J.contains("images"))
        for (json &im : J["images"])
            at(im);
    if (J.contains("meshes"))
        for (json &m : J["meshes"])
            if (m.contains("primitives"))
                for (json &p : m["primitives"])
                    if (p.contains("extensions") && p["extensions"].contains(kDraco))
                        at(p["extensions"][kDraco]);
}

} // namespace

void restore_all(json &J, const SaveCtx &ctx)
{
    const tinygltf::Model &M = ctx.doc->model;
    const std::set<std::string> burnish = {kExtName}, none;
    restore_raw(&J, M.extensions_json_string, M.extras_json_string, ctx.edited_root ? burnish : none);
    if (J.contains("asset"))
        restore_raw(&J["asset"], M.asset.extensions_json_string, M.asset.extras_json_string, none);
    restore_array(J, "accessors", M.accessors, M.accessors.size());
    restore_array(J, "images", M.images, M.images.size());
    restore_array(J, "textures", M.textures, M.textures.size());
    restore_array(J, "samplers", M.samplers, M.samplers.size());
    restore_array(J, "scenes", M.scenes, M.scenes.size());
    restore_array(J, "cameras", M.cameras, M.cameras.size());
    restore_array(J, "animations", M.animations, M.animations.size());
    restore_array(J, "skins", M.skins, M.skins.size());
    for (size_t i = 0; i < M.bufferViews.size(); i++)
        if (json *o = array_item(J, "bufferViews", i))
            restore_raw(o, std::string(), M.bufferViews[i].extras_json_string, none);
    for (size_t i = 0; i < M.materials.size(); i++) {
        json *o = array_item(J, "materials", i);
        if (!o)
            continue;
        const tinygltf::Material &mt = M.materials[i];
        restore_raw(o, mt.extensions_json_string, mt.extras_json_string, ctx.edited_mat[i] ? burnish : none);
        auto sub = [&](const char *k, const std::string &e, const std::string &x) {
            if (is_null_json_text(e) && is_null_json_text(x))
                return;
            restore_raw(&(*o)[k], e, x, none);
        };
        const auto &pbr = mt.pbrMetallicRoughness;
        sub("pbrMetallicRoughness", pbr.extensions_json_string, pbr.extras_json_string);
        /* a texture reference (TextureInfo, NormalTextureInfo, ...) */
        auto tex = [&](json &parent, const char *k, const auto &t) {
            if (parent.contains(k))
                restore_raw(&parent[k], t.extensions_json_string, t.extras_json_string, none);
        };
        if (o->contains("pbrMetallicRoughness")) {
            json &pj = (*o)["pbrMetallicRoughness"];
            tex(pj, "baseColorTexture", pbr.baseColorTexture);
            tex(pj, "metallicRoughnessTexture", pbr.metallicRoughnessTexture);
        }
        tex(*o, "normalTexture", mt.normalTexture);
        tex(*o, "occlusionTexture", mt.occlusionTexture);
        tex(*o, "emissiveTexture", mt.emissiveTexture);
    }
    for (size_t i = 0; i < M.nodes.size(); i++)
        if (json *o = array_item(J, "nodes", i))
            restore_raw(o, M.nodes[i].extensions_json_string, M.nodes[i].extras_json_string,
                        ctx.edited_node[i] ? burnish : none);
    const std::set<std::string> draco = {kDraco};
    for (size_t mi = 0; mi < M.meshes.size(); mi++) {
        json *mo = array_item(J, "meshes", mi);
        if (!mo)
            continue;
        restore_raw(mo, M.meshes[mi].extensions_json_string, M.meshes[mi].extras_json_string, none);
        for (size_t pi = 0; pi < M.meshes[mi].primitives.size(); pi++) {
            if (!mo->contains("primitives") || pi >= (*mo)["primitives"].size())
                continue;
            const tinygltf::Primitive &p = M.meshes[mi].primitives[pi];
            restore_raw(&(*mo)["primitives"][pi], p.extensions_json_string, p.extras_json_string, draco);
        }
    }
    /* tinygltf writes an empty scene as null, which is not valid glTF. */
    if (J.contains("scenes") && J["scenes"].is_array())
        for (json &s : J["scenes"])
            if (s.is_null())
                s = json::object();
    /* tinygltf casts integer min/max through int: write them from the model. */
    for (size_t i = 0; i < ctx.S.accessors.size(); i++) {
        const tinygltf::Accessor &a = ctx.S.accessors[i];
        json *o = array_item(J, "accessors", i);
        if (!o || a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
            continue;
        if (!a.minValues.empty()) {
            json mn = json::array(), mx = json::array();
            for (double v : a.minValues)
                mn.push_back(static_cast<long long>(std::llround(v)));
            for (double v : a.maxValues)
                mx.push_back(static_cast<long long>(std::llround(v)));
            (*o)["min"] = mn;
            (*o)["max"] = mx;
        }
    }
}

void fix_extension_lists(json &J, SaveCtx *ctx)
{
    std::vector<std::string> used, req;
    auto add = [](std::vector<std::string> &v, const std::string &s) {
        if (std::find(v.begin(), v.end(), s) == v.end())
            v.push_back(s);
    };
    auto read_list = [&](const char *key, std::vector<std::string> &v) {
        if (J.contains(key) && J[key].is_array())
            for (const json &s : J[key])
                if (s.is_string())
                    add(v, s.get<std::string>());
    };
    read_list("extensionsUsed", used);
    read_list("extensionsRequired", req);
    auto has_ext = [](const json &o, const char *name) {
        return o.is_object() && o.contains("extensions") && o["extensions"].is_object() &&
               o["extensions"].contains(name);
    };
    bool burnish = ctx->any_burnish || has_ext(J, kExtName);
    for (const char *arr : {"materials", "nodes"})
        if (J.contains(arr) && J[arr].is_array())
            for (const json &o : J[arr])
                burnish = burnish || has_ext(o, kExtName);
    bool draco = false;
    if (J.contains("meshes") && J["meshes"].is_array())
        for (const json &m : J["meshes"])
            if (m.contains("primitives") && m["primitives"].is_array())
                for (const json &p : m["primitives"])
                    draco = draco || has_ext(p, kDraco);
    auto drop = [](std::vector<std::string> &v, const std::string &s) { v.erase(std::remove(v.begin(), v.end(), s), v.end()); };
    if (burnish)
        add(used, kExtName);
    drop(req, kExtName);
    drop(used, kDraco);
    drop(req, kDraco);
    if (draco) {
        add(used, kDraco);
        if (ctx->draco_required)
            add(req, kDraco);
    }
    /* meshopt: the views the post-pass encodes (merge_views, after this) */
    drop(used, kMeshopt);
    drop(req, kMeshopt);
    if (!ctx->meshopt.empty()) {
        add(used, kMeshopt);
        if (!ctx->meshopt_fallback)
            add(req, kMeshopt);
    }
    for (const std::string &r : req) /* extensionsRequired must be a subset */
        add(used, r);
    set_list(J, "extensionsUsed", used);
    set_list(J, "extensionsRequired", req);
}

namespace {

/* Calls f(o) for every object o with an integer "bufferView" inside an
 * "extensions" or "extras" member of J (except the primitives' Draco objects,
 * which for_each_view_ref visits, and the root BURNISH_metals object when the
 * edit wrote it: that one names the output's indices already). */
template <class F> void for_each_extension_view_ref(json &j, bool in_ext, bool in_prim, F &&f)
{
    if (j.is_object()) {
        if (in_ext && j.contains("bufferView") && j["bufferView"].is_number_integer())
            f(j);
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (!in_ext && it.key() == "extensions" && it->is_object()) {
                for (auto e = it->begin(); e != it->end(); ++e)
                    if (!(in_prim && e.key() == kDraco))
                        for_each_extension_view_ref(*e, true, false, f);
            } else if (!in_ext && it.key() == "extras") {
                for_each_extension_view_ref(*it, true, false, f);
            } else {
                for_each_extension_view_ref(*it, in_ext, !in_ext && it.key() == "primitives", f);
            }
        }
    } else if (j.is_array()) {
        for (json &c : j)
            for_each_extension_view_ref(c, in_ext, in_prim, f);
    }
}

/* The root's BURNISH_metals object, taken out of J while f runs when the edit
 * wrote it (its bufferView numbers are the output's own). */
template <class F> void without_edited_root(json &J, const SaveCtx &ctx, F &&f)
{
    json saved;
    const bool take = ctx.edited_root && J.contains("extensions") && J["extensions"].is_object() &&
                      J["extensions"].contains(kExtName);
    if (take) {
        saved = std::move(J["extensions"][kExtName]);
        J["extensions"].erase(kExtName);
    }
    f();
    if (take)
        J["extensions"][kExtName] = std::move(saved);
}

} // namespace

/* Compact and merge: every bufferView kept goes into one buffer, each at an
 * offset with the same remainder mod 4 as before (so every alignment rule
 * that held still holds); views no core object uses are dropped unless an
 * extension might reference bufferViews by index (then every view is kept
 * and the references inside extensions are renumbered by the blobs' shift).
 * The edit's blobs come first (bufferViews 0 .. n-1, bn_gltf_blob_view_index);
 * views planned for EXT_meshopt_compression are encoded into the buffer, and
 * their uncompressed bytes go either there too (fallback) or nowhere (the
 * placeholder buffer 1). */
std::vector<uint8_t> merge_views(json &J, SaveCtx &ctx)
{
    const tinygltf::Model &S = ctx.S;
    const size_t n = S.bufferViews.size();
    std::vector<char> used(n, 0);
    auto mark = [&](json &o) {
        const long long v = o["bufferView"].get<long long>();
        if (v >= 0 && size_t(v) < n)
            used[size_t(v)] = 1;
    };
    bool keep_all = false;
    without_edited_root(J, ctx, [&] { keep_all = extensions_reference_views(J, false); });
    if (keep_all)
        std::fill(used.begin(), used.end(), 1);
    for_each_view_ref(J, mark);
    std::vector<long long> remap(n, -1);
    std::vector<uint8_t> bin;
    json views = json::array();
    auto align4 = [&] {
        while (bin.size() % 4)
            bin.push_back(0);
    };
    for (size_t b = 0; b < ctx.blob_count; b++) {
        const bn_gltf_new_blob &blob = ctx.blobs[b];
        align4();
        json jv = json::object();
        jv["buffer"] = 0;
        jv["byteLength"] = blob.size;
        if (!bin.empty())
            jv["byteOffset"] = bin.size();
        if (blob.name)
            jv["name"] = blob.name;
        const uint8_t *p = static_cast<const uint8_t *>(blob.data);
        bin.insert(bin.end(), p, p + blob.size);
        views.push_back(jv);
    }
    size_t placeholder = 0;
    for (size_t i = 0; i < n; i++) {
        if (!used[i])
            continue;
        const tinygltf::BufferView &v = S.bufferViews[i];
        if (v.buffer < 0 || size_t(v.buffer) >= ctx.src.size())
            fail(BN_ERR_INTERNAL, "bufferView " + num(i) + " has no buffer");
        const Span &s = ctx.src[size_t(v.buffer)];
        size_t end;
        if (!bn_size_add(v.byteOffset, v.byteLength, &end) || end > s.n)
            fail(BN_ERR_INVALID, ctx.doc->name + ": /bufferViews/" + num(i) + " exceeds its buffer");
        json jv = (J.contains("bufferViews") && i < J["bufferViews"].size()) ? J["bufferViews"][i] : json::object();
        /* the input's EXT_meshopt_compression object described bytes the load
         * decoded (into this view's own buffer): it is not carried over */
        if (jv.contains("extensions") && jv["extensions"].is_object()) {
            jv["extensions"].erase(kMeshopt);
            if (jv["extensions"].empty())
                jv.erase("extensions");
        }
        auto mo = ctx.meshopt.find(int(i));
        if (mo != ctx.meshopt.end()) {
            const MeshoptView &mv = mo->second;
            const std::vector<uint8_t> enc =
                meshopt_encode(mv, s.p + v.byteOffset, v.byteLength, ctx.doc->name + ": bufferView " + num(i));
            align4();
            json ext = json::object();
            ext["buffer"] = 0;
            if (!bin.empty())
                ext["byteOffset"] = bin.size();
            ext["byteLength"] = enc.size();
            ext["byteStride"] = mv.stride;
            ext["count"] = mv.count;
            ext["mode"] = meshopt_mode_name(mv.mode);
            bin.insert(bin.end(), enc.begin(), enc.end());
            jv.erase("extensions");
            jv["extensions"][kMeshopt] = ext;
            jv["byteLength"] = v.byteLength;
            if (ctx.meshopt_fallback) {
                align4();
                jv["buffer"] = 0;
                if (!bin.empty())
                    jv["byteOffset"] = bin.size();
                else
                    jv.erase("byteOffset");
                bin.insert(bin.end(), s.p + v.byteOffset, s.p + end);
            } else {
                placeholder = (placeholder + 3) / 4 * 4;
                jv["buffer"] = 1;
                if (placeholder)
                    jv["byteOffset"] = placeholder;
                else
                    jv.erase("byteOffset");
                placeholder += v.byteLength;
            }
        } else {
            while (bin.size() % 4 != v.byteOffset % 4)
                bin.push_back(0);
            const size_t off = bin.size();
            bin.insert(bin.end(), s.p + v.byteOffset, s.p + end);
            jv["buffer"] = 0;
            jv["byteLength"] = v.byteLength;
            if (off)
                jv["byteOffset"] = off;
            else
                jv.erase("byteOffset");
        }
        remap[i] = static_cast<long long>(views.size());
        views.push_back(jv);
    }
    ctx.meshopt_placeholder_bytes = placeholder;
    auto fix = [&](json &o) {
        const long long v = o["bufferView"].get<long long>();
        if (v >= 0 && size_t(v) < n)
            o["bufferView"] = remap[size_t(v)];
    };
    for_each_view_ref(J, fix);
    if (keep_all && ctx.blob_count)
        without_edited_root(J, ctx, [&] { for_each_extension_view_ref(J, false, false, fix); });
    if (views.empty())
        J.erase("bufferViews");
    else
        J["bufferViews"] = views;
    return bin;
}

} // namespace bn_gltf_internal
