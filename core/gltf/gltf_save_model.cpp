/* gltf_save_model.cpp: the model copy that bn_gltf_save writes and the
 * buffer views added to it: sparse accessors written dense, Draco-decoded
 * primitives written plain, and the optional Draco encoding
 * (bn_draco_enc.cpp). */
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "bn_draco_enc.h"
#include "gltf_accessor.hpp"
#include "gltf_doc.hpp"
#include "gltf_save.hpp"

namespace bn_gltf_internal {

namespace {

std::vector<uint8_t> le_u16(const uint32_t *v, size_t n)
{
    std::vector<uint8_t> out(n * 2);
    for (size_t i = 0; i < n; i++) {
        out[2 * i] = static_cast<uint8_t>(v[i] & 0xFF);
        out[2 * i + 1] = static_cast<uint8_t>((v[i] >> 8) & 0xFF);
    }
    return out;
}

/* How many core references each accessor has (attributes, indices, targets,
 * animation samplers, skins). */
std::vector<int> accessor_refs(const tinygltf::Model &S)
{
    std::vector<int> r(S.accessors.size(), 0);
    auto add = [&](int a) {
        if (a >= 0 && size_t(a) < r.size())
            r[size_t(a)]++;
    };
    for (const auto &m : S.meshes)
        for (const auto &p : m.primitives) {
            add(p.indices);
            for (const auto &at : p.attributes)
                add(at.second);
            for (const auto &t : p.targets)
                for (const auto &at : t)
                    add(at.second);
        }
    for (const auto &an : S.animations)
        for (const auto &s : an.samplers) {
            add(s.input);
            add(s.output);
        }
    for (const auto &s : S.skins)
        add(s.inverseBindMatrices);
    return r;
}

const char *const kDracoAttrs[4] = {"POSITION", "NORMAL", "TEXCOORD_0", "TANGENT"};
const int kDracoComps[4] = {3, 3, 2, 4};

/* Can this primitive be Draco-encoded? Then its key: the accessors it uses
 * (primitives with the same key share one encoding and one set of accessors,
 * e.g. the 98 spheres of MetalRoughSpheres that reuse one sphere). */
bool draco_key(const tinygltf::Primitive &p, std::string *key)
{
    if (p.mode != TINYGLTF_MODE_TRIANGLES || !p.targets.empty() || !p.attributes.count("POSITION"))
        return false;
    for (const auto &at : p.attributes)
        if (std::find_if(std::begin(kDracoAttrs), std::end(kDracoAttrs),
                         [&](const char *n) { return at.first == n; }) == std::end(kDracoAttrs))
            return false;
    *key = num(p.indices);
    for (const char *n : kDracoAttrs) {
        auto it = p.attributes.find(n);
        *key += "," + num(it == p.attributes.end() ? -1 : it->second);
    }
    return true;
}

bool kept_draco(const SaveCtx &ctx, size_t mi, size_t pi)
{
    return mi < ctx.keep_draco.size() && pi < ctx.keep_draco[mi].size() && ctx.keep_draco[mi][pi];
}

struct DracoDone {
    std::map<std::string, int> attributes;
    int indices;
    tinygltf::Value ext;
};

} // namespace

void copy_model(const tinygltf::Model &M, tinygltf::Model *S)
{
    S->accessors = M.accessors;
    S->animations = M.animations;
    S->bufferViews = M.bufferViews;
    S->materials = M.materials;
    S->meshes = M.meshes;
    S->nodes = M.nodes;
    S->textures = M.textures;
    S->skins = M.skins;
    S->samplers = M.samplers;
    S->cameras = M.cameras;
    S->scenes = M.scenes;
    S->lights = M.lights;
    S->defaultScene = M.defaultScene;
    S->extensionsUsed = M.extensionsUsed;
    S->extensionsRequired = M.extensionsRequired;
    S->asset = M.asset;
    S->extras = M.extras;
    S->extensions = M.extensions;
    S->extras_json_string = M.extras_json_string;
    S->extensions_json_string = M.extensions_json_string;
    /* Images without their decoded pixels; buffers are written by the
     * post-pass from SaveCtx::src. */
    for (const tinygltf::Image &src : M.images) {
        tinygltf::Image im;
        im.name = src.name;
        im.width = src.width;
        im.height = src.height;
        im.component = src.component;
        im.bits = src.bits;
        im.pixel_type = src.pixel_type;
        im.bufferView = src.bufferView;
        im.mimeType = src.mimeType;
        im.uri = src.uri;
        im.extras = src.extras;
        im.extensions = src.extensions;
        im.extras_json_string = src.extras_json_string;
        im.extensions_json_string = src.extensions_json_string;
        im.as_is = src.as_is;
        S->images.push_back(std::move(im));
    }
}

void minmax_of(const float *v, size_t count, int nc, std::vector<double> *mn, std::vector<double> *mx)
{
    mn->assign(size_t(nc), 0.0);
    mx->assign(size_t(nc), 0.0);
    for (int c = 0; c < nc; c++) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (size_t i = 0; i < count; i++) {
            const double x = v[i * size_t(nc) + size_t(c)];
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
        (*mn)[size_t(c)] = lo;
        (*mx)[size_t(c)] = hi;
    }
}

/* Sparse accessors are written dense (bn_gltf.h RESTRICTIONS). */
void dense_sparse_accessors(SaveCtx *ctx)
{
    const bn_gltf_doc *doc = ctx->doc;
    tinygltf::Model &S = ctx->S;
    for (size_t i = 0; i < S.accessors.size(); i++) {
        tinygltf::Accessor &a = S.accessors[i];
        if (!a.sparse.isSparse)
            continue;
        a.bufferView = ctx->add_view(read_raw(doc, int(i)), 0);
        a.byteOffset = 0;
        a.sparse = tinygltf::Accessor().sparse;
    }
}

void keep_input_draco(SaveCtx *ctx, bool fallback)
{
    tinygltf::Model &S = ctx->S;
    std::set<int> accs;
    for (size_t mi = 0; mi < S.meshes.size(); mi++)
        for (size_t pi = 0; pi < S.meshes[mi].primitives.size(); pi++) {
            if (!kept_draco(*ctx, mi, pi))
                continue;
            const tinygltf::Primitive &p = S.meshes[mi].primitives[pi];
            const auto ext = p.extensions.find(kDraco);
            if (ext == p.extensions.end() || !ext->second.IsObject())
                fail(BN_ERR_INTERNAL, ctx->doc->name + ": " + prim_ptr(mi, pi) + ": the Draco object was not kept");
            if (p.indices >= 0)
                accs.insert(p.indices);
            /* only the attributes the Draco object names are in its bytes */
            const tinygltf::Value &names = ext->second.Get("attributes");
            for (const auto &at : p.attributes)
                if (names.IsObject() && names.Has(at.first))
                    accs.insert(at.second);
            ctx->draco_kept++;
        }
    /* the accessors hold the decoded data (tinygltf's decoded views): that
     * is the fallback, or no bufferView at all */
    if (!fallback)
        for (int a : accs) {
            S.accessors[size_t(a)].bufferView = -1;
            S.accessors[size_t(a)].byteOffset = 0;
        }
    else
        for (int a : accs) {
            tinygltf::Accessor &acc = S.accessors[size_t(a)];
            if (acc.bufferView >= 0)
                S.bufferViews[size_t(acc.bufferView)].byteStride = 0; /* decoded data is tightly packed */
            /* the fallback is the decoded data, which validators check min/max
             * against (the file's describe the data before quantization) */
            if (acc.minValues.empty() && acc.maxValues.empty())
                continue;
            const size_t nc = size_t(type_components(acc.type));
            acc.minValues.assign(nc, std::numeric_limits<double>::infinity());
            acc.maxValues.assign(nc, -std::numeric_limits<double>::infinity());
            for_each_value(ctx->doc, a, [&](size_t, int c, double x) {
                acc.minValues[size_t(c)] = std::min(acc.minValues[size_t(c)], x);
                acc.maxValues[size_t(c)] = std::max(acc.maxValues[size_t(c)], x);
            });
            if (acc.count == 0) {
                acc.minValues.clear();
                acc.maxValues.clear();
            }
        }
    if (ctx->draco_kept && !fallback)
        ctx->draco_required = true;
}

/* Draco-decoded primitives are written from their decoded data, with
 * min/max of that data (the file's min/max describe the data before
 * quantization; the glTF-Validator checks them against the data). */
void plain_decoded_draco(SaveCtx *ctx)
{
    const bn_gltf_doc *doc = ctx->doc;
    tinygltf::Model &S = ctx->S;
    std::set<int> decoded_acc;
    for (size_t mi = 0; mi < S.meshes.size(); mi++)
        for (size_t pi = 0; pi < S.meshes[mi].primitives.size(); pi++) {
            tinygltf::Primitive &p = S.meshes[mi].primitives[pi];
            if (kept_draco(*ctx, mi, pi))
                continue;
            p.extensions.erase(kDraco);
            if (!doc->was_draco[mi][pi])
                continue;
            if (p.indices >= 0)
                decoded_acc.insert(p.indices);
            for (const auto &at : p.attributes)
                decoded_acc.insert(at.second);
        }
    for (int ai : decoded_acc) {
        tinygltf::Accessor &a = S.accessors[size_t(ai)];
        if (a.minValues.empty() && a.maxValues.empty())
            continue;
        const size_t nc = size_t(type_components(a.type));
        a.minValues.assign(nc, std::numeric_limits<double>::infinity());
        a.maxValues.assign(nc, -std::numeric_limits<double>::infinity());
        for_each_value(doc, ai, [&](size_t, int c, double x) {
            a.minValues[size_t(c)] = std::min(a.minValues[size_t(c)], x);
            a.maxValues[size_t(c)] = std::max(a.maxValues[size_t(c)], x);
        });
        if (a.count == 0) {
            a.minValues.clear();
            a.maxValues.clear();
        }
    }
}

void draco_encode_all(SaveCtx *ctx, bool fallback)
{
    const bn_gltf_doc *doc = ctx->doc;
    tinygltf::Model &S = ctx->S;
    std::vector<int> refs = accessor_refs(S);
    /* references to each accessor from primitives of each key: an accessor
     * is changed in place only when nothing else uses it */
    std::map<std::string, std::map<int, int>> key_refs;
    for (size_t mi = 0; mi < S.meshes.size(); mi++)
        for (size_t pi = 0; pi < S.meshes[mi].primitives.size(); pi++) {
            const tinygltf::Primitive &p = S.meshes[mi].primitives[pi];
            std::string key;
            if (kept_draco(*ctx, mi, pi) || !draco_key(p, &key))
                continue;
            if (p.indices >= 0)
                key_refs[key][p.indices]++;
            for (const auto &at : p.attributes)
                key_refs[key][at.second]++;
        }
    std::map<std::string, DracoDone> done;
    for (size_t mi = 0; mi < S.meshes.size(); mi++) {
        for (size_t pi = 0; pi < S.meshes[mi].primitives.size(); pi++) {
            tinygltf::Primitive &p = S.meshes[mi].primitives[pi];
            const std::string where = prim_ptr(mi, pi);
            std::string key;
            if (kept_draco(*ctx, mi, pi))
                continue; /* its input Draco bytes are written again */
            if (!draco_key(p, &key)) {
                if (p.mode == TINYGLTF_MODE_TRIANGLES)
                    doc->warning("save: " + where + " not Draco-encoded (it has no POSITION, attributes other than "
                                                    "POSITION, NORMAL, TEXCOORD_0, TANGENT, or morph targets)");
                continue;
            }
            auto hit = done.find(key);
            if (hit != done.end()) {
                for (const auto &at : hit->second.attributes)
                    p.attributes[at.first] = at.second;
                p.indices = hit->second.indices;
                p.extensions[kDraco] = hit->second.ext;
                continue;
            }
            const std::map<int, int> &mine = key_refs[key];
            auto in_place = [&](int acc) {
                auto it = mine.find(acc);
                return acc >= 0 && it != mine.end() && refs[size_t(acc)] == it->second;
            };
            int accs[4];
            std::vector<float> data[4];
            size_t nv = 0;
            bool ok = true;
            for (int k = 0; k < 4 && ok; k++) {
                auto it = p.attributes.find(kDracoAttrs[k]);
                accs[k] = it == p.attributes.end() ? -1 : it->second;
                if (accs[k] < 0)
                    continue;
                const tinygltf::Accessor &acc = doc->model.accessors[size_t(accs[k])];
                if (type_components(acc.type) != kDracoComps[k] || acc.type == TINYGLTF_TYPE_MAT2) {
                    ok = false;
                    break;
                }
                data[k] = read_floats(doc, accs[k]);
                if (k == 0)
                    nv = acc.count;
                else if (acc.count != nv)
                    ok = false;
                for (float f : data[k])
                    if (!std::isfinite(f))
                        ok = false;
            }
            if (!ok || nv == 0) {
                doc->warning("save: " + where + " not Draco-encoded (attribute types or counts do not fit)");
                continue;
            }
            std::vector<uint32_t> idx;
            if (p.indices >= 0) {
                idx.resize(doc->model.accessors[size_t(p.indices)].count);
                read_index_impl(doc, p.indices, idx.data(), idx.size());
            } else {
                idx.resize(nv);
                for (size_t i = 0; i < nv; i++)
                    idx[i] = static_cast<uint32_t>(i);
            }
            if (idx.size() < 3 || idx.size() % 3 != 0) {
                doc->warning("save: " + where + " not Draco-encoded (no whole triangles)");
                continue;
            }
            for (uint32_t v : idx)
                if (v >= nv)
                    fail(BN_ERR_INVALID, doc->name + ": " + where + ": index " + num(size_t(v)) + " out of range (" +
                                             num(nv) + " vertices)");
            DracoInput in;
            in.num_points = nv;
            in.position = data[0].data();
            in.normal = accs[1] >= 0 ? data[1].data() : nullptr;
            in.texcoord = accs[2] >= 0 ? data[2].data() : nullptr;
            in.tangent = accs[3] >= 0 ? data[3].data() : nullptr;
            in.num_faces = idx.size() / 3;
            in.indices = idx.data();
            DracoOutput out;
            const std::string why = bn_gltf_internal::draco_encode_mesh(in, &out);
            if (!why.empty())
                fail(BN_ERR_UNSUPPORTED, doc->name + ": " + where + ": Draco encoding failed: " + why);

            const int enc_view = ctx->add_view(std::move(out.bytes), 0);
            DracoDone rec;
            tinygltf::Value::Object dattrs;
            const int ids[4] = {out.id_position, out.id_normal, out.id_texcoord, out.id_tangent};
            const std::vector<float> *dec[4] = {&out.position, &out.normal, &out.texcoord, &out.tangent};
            for (int k = 0; k < 4; k++) {
                if (accs[k] < 0)
                    continue;
                dattrs[kDracoAttrs[k]] = tinygltf::Value(ids[k]);
                const tinygltf::Accessor orig = S.accessors[size_t(accs[k])];
                /* POSITION needs min/max (glTF 2.0); others keep them if they had them */
                const bool minmax = !orig.minValues.empty() || k == 0;
                int ai = accs[k];
                if (!in_place(ai)) {
                    S.accessors.push_back(orig);
                    ai = int(S.accessors.size() - 1);
                    refs.push_back(0);
                }
                tinygltf::Accessor &acc = S.accessors[size_t(ai)];
                acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
                acc.normalized = false;
                acc.count = out.num_points;
                acc.byteOffset = 0;
                acc.sparse = tinygltf::Accessor().sparse;
                acc.minValues.clear();
                acc.maxValues.clear();
                if (minmax)
                    minmax_of(dec[k]->data(), out.num_points, kDracoComps[k], &acc.minValues, &acc.maxValues);
                acc.bufferView = fallback ? ctx->add_view(le_bytes(dec[k]->data(), dec[k]->size()),
                                                          TINYGLTF_TARGET_ARRAY_BUFFER)
                                          : -1;
                p.attributes[kDracoAttrs[k]] = ai;
                rec.attributes[kDracoAttrs[k]] = ai;
            }
            /* indices: 16-bit when every index fits below 65535 (the largest
             * value of a type is reserved as a primitive restart index) */
            const bool u16 = out.num_points < 65535;
            int ii = p.indices;
            if (!in_place(ii)) {
                tinygltf::Accessor na;
                if (ii >= 0)
                    na = S.accessors[size_t(ii)];
                S.accessors.push_back(na);
                ii = int(S.accessors.size() - 1);
                refs.push_back(0);
            }
            tinygltf::Accessor &ia = S.accessors[size_t(ii)];
            const bool had_minmax = !ia.minValues.empty();
            ia.componentType = u16 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
            ia.type = TINYGLTF_TYPE_SCALAR;
            ia.normalized = false;
            ia.count = out.indices.size();
            ia.byteOffset = 0;
            ia.sparse = tinygltf::Accessor().sparse;
            ia.minValues.clear();
            ia.maxValues.clear();
            if (had_minmax && !out.indices.empty()) {
                const auto mm = std::minmax_element(out.indices.begin(), out.indices.end());
                ia.minValues.push_back(*mm.first);
                ia.maxValues.push_back(*mm.second);
            }
            if (fallback) {
                std::vector<uint8_t> ib = u16 ? le_u16(out.indices.data(), out.indices.size())
                                              : le_bytes(out.indices.data(), out.indices.size());
                ia.bufferView = ctx->add_view(std::move(ib), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
            } else {
                ia.bufferView = -1;
            }
            p.indices = ii;
            rec.indices = ii;
            tinygltf::Value::Object ext;
            ext["bufferView"] = tinygltf::Value(enc_view);
            ext["attributes"] = tinygltf::Value(std::move(dattrs));
            rec.ext = tinygltf::Value(std::move(ext));
            p.extensions[kDraco] = rec.ext;
            done.emplace(key, std::move(rec));
            ctx->draco_encoded++;
            if (!fallback)
                ctx->draco_required = true;
        }
    }
}

} // namespace bn_gltf_internal
