/* gltf_save_edit.cpp: the edit of bn_gltf_save (bn_gltf_edit) applied to
 * the model copy: JSON text to tinygltf::Value, base colours, generator, new
 * accessors. */
#include <climits>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "bn/bn_checked.h"
#include "gltf_doc.hpp"
#include "gltf_save.hpp"

namespace bn_gltf_internal {

namespace {

using json = nlohmann::json;

/* Strict UTF-8 check (no overlongs, no surrogates), for strings the caller
 * gives to the writer: nlohmann refuses to serialize invalid UTF-8. */
bool valid_utf8(const char *s)
{
    const unsigned char *p = reinterpret_cast<const unsigned char *>(s);
    while (*p) {
        unsigned c = *p++;
        int n;
        unsigned cp;
        if (c < 0x80)
            continue;
        if ((c & 0xE0) == 0xC0) {
            n = 1;
            cp = c & 0x1F;
        } else if ((c & 0xF0) == 0xE0) {
            n = 2;
            cp = c & 0x0F;
        } else if ((c & 0xF8) == 0xF0) {
            n = 3;
            cp = c & 0x07;
        } else {
            return false;
        }
        for (int i = 0; i < n; i++) {
            if ((*p & 0xC0) != 0x80)
                return false;
            cp = (cp << 6) | (*p++ & 0x3F);
        }
        if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) || cp > 0x10FFFF ||
            (cp >= 0xD800 && cp <= 0xDFFF))
            return false;
    }
    return true;
}

int type_for_components(int n)
{
    switch (n) {
    case 1: return TINYGLTF_TYPE_SCALAR;
    case 2: return TINYGLTF_TYPE_VEC2;
    case 3: return TINYGLTF_TYPE_VEC3;
    default: return TINYGLTF_TYPE_VEC4;
    }
}

/* nlohmann JSON -> tinygltf::Value with the explicit constructors. tinygltf
 * writes NaN/Inf, null and empty arrays/objects as null (which a reader then
 * drops), so those are refused; integers outside int32 become REAL (exact up
 * to 2^53, beyond which they are refused). */
tinygltf::Value to_value(const json &j, const std::string &where, bool top)
{
    switch (j.type()) {
    case json::value_t::boolean: return tinygltf::Value(j.get<bool>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: {
        const bool uns = j.is_number_unsigned();
        const unsigned long long u = uns ? j.get<unsigned long long>() : 0;
        const long long s = uns ? 0 : j.get<long long>();
        if (uns ? u <= static_cast<unsigned long long>(INT_MAX) : (s >= INT_MIN && s <= INT_MAX))
            return tinygltf::Value(static_cast<int>(uns ? static_cast<long long>(u) : s));
        const long long lim = 1LL << 53; /* doubles hold every integer up to 2^53 exactly */
        if (uns ? u > static_cast<unsigned long long>(lim) : (s > lim || s < -lim))
            fail(BN_ERR_INVALID, where + ": integer beyond 2^53 cannot be written exactly");
        return tinygltf::Value(uns ? static_cast<double>(u) : static_cast<double>(s));
    }
    case json::value_t::number_float: {
        const double d = j.get<double>();
        if (!std::isfinite(d))
            fail(BN_ERR_INVALID, where + ": NaN or infinity");
        return tinygltf::Value(d);
    }
    case json::value_t::string: return tinygltf::Value(j.get<std::string>());
    case json::value_t::array: {
        if (j.empty())
            fail(BN_ERR_INVALID, where + ": empty array (tinygltf would write null)");
        tinygltf::Value::Array a;
        a.reserve(j.size());
        size_t i = 0;
        for (const json &c : j)
            a.push_back(to_value(c, where + "/" + num(i++), false));
        return tinygltf::Value(std::move(a));
    }
    case json::value_t::object: {
        if (j.empty() && !top)
            fail(BN_ERR_INVALID, where + ": empty object (tinygltf would write null)");
        tinygltf::Value::Object o;
        for (auto it = j.begin(); it != j.end(); ++it)
            o.emplace(it.key(), to_value(*it, where + "/" + ptr_token(it.key()), false));
        return tinygltf::Value(std::move(o));
    }
    case json::value_t::null: fail(BN_ERR_INVALID, where + ": null (tinygltf drops it)");
    default: fail(BN_ERR_INVALID, where + ": unsupported JSON value");
    }
}

tinygltf::Value parse_edit_json(const char *text, const std::string &where)
{
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception &e) {
        /* nlohmann refuses NaN/Infinity literals and numbers that overflow a
         * double (1e400: "number overflow", error 406). */
        fail(BN_ERR_INVALID, where + ": invalid JSON: " + e.what());
    }
    if (!j.is_object())
        fail(BN_ERR_INVALID, where + ": the " + kExtName + " value must be a JSON object");
    return to_value(j, where, true);
}

} // namespace

void apply_edit(SaveCtx *ctx, const bn_gltf_edit *edit)
{
    const tinygltf::Model &M = ctx->doc->model;
    tinygltf::Model &S = ctx->S;
    if (edit->root_extension_json) {
        S.extensions[kExtName] = parse_edit_json(edit->root_extension_json, "edit: root " + std::string(kExtName));
        ctx->edited_root = ctx->any_burnish = true;
    }
    /* the BURNISH_metals objects of materials or nodes: texts[i] for items[i] */
    auto objects = [&](const char *const *texts, size_t n, auto &items, const char *array, std::vector<char> &edited) {
        if (!texts)
            return;
        for (size_t i = 0; i < n; i++)
            if (const char *t = texts[i]) {
                items[i].extensions[kExtName] =
                    parse_edit_json(t, "edit: /" + std::string(array) + "/" + num(i) + "/extensions/" + kExtName);
                edited[i] = 1;
                ctx->any_burnish = true;
            }
    };
    objects(edit->material_extension_json, M.materials.size(), S.materials, "materials", ctx->edited_mat);
    objects(edit->node_extension_json, M.nodes.size(), S.nodes, "nodes", ctx->edited_node);
    if (edit->base_color)
        for (size_t i = 0; i < M.materials.size(); i++) {
            if (edit->base_color_set && !edit->base_color_set[i])
                continue;
            std::vector<double> c(edit->base_color[i], edit->base_color[i] + 4);
            for (double x : c)
                if (!std::isfinite(x) || x < 0.0 || x > 1.0)
                    fail(BN_ERR_INVALID, "edit: base colour of material " + num(i) + " is not finite in [0, 1]");
            S.materials[i].pbrMetallicRoughness.baseColorFactor = c;
        }
    if (edit->generator) {
        if (!valid_utf8(edit->generator))
            fail(BN_ERR_INVALID, "edit: generator is not valid UTF-8");
        S.asset.generator = edit->generator;
    }
    if (edit->new_accessor_count && !edit->new_accessors)
        fail(BN_ERR_INVALID_ARG, "edit: new_accessors is NULL");
}

void add_new_accessors(SaveCtx *ctx, const bn_gltf_edit *edit)
{
    tinygltf::Model &S = ctx->S;
    for (size_t k = 0; k < edit->new_accessor_count; k++) {
        const bn_gltf_new_accessor &na = edit->new_accessors[k];
        const std::string where = "edit: new accessor " + num(k);
        if (na.components < 1 || na.components > 4 || na.count == 0 || !na.data)
            fail(BN_ERR_INVALID_ARG, where + ": needs data, count >= 1 and 1..4 components");
        size_t n;
        if (!bn_size_mul(na.count, size_t(na.components), &n) || n > kHardMaxBytes / 4)
            fail(BN_ERR_OVERFLOW, where + ": too large");
        for (size_t j = 0; j < n; j++)
            if (!std::isfinite(na.data[j]))
                fail(BN_ERR_INVALID, where + ": value " + num(j) + " is NaN or infinite");
        if (na.name && !valid_utf8(na.name))
            fail(BN_ERR_INVALID, where + ": name is not valid UTF-8");
        tinygltf::Accessor a;
        a.bufferView = ctx->add_view(le_bytes(na.data, n), 0);
        a.byteOffset = 0;
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.count = na.count;
        a.type = type_for_components(na.components);
        a.normalized = false;
        if (na.name)
            a.name = na.name;
        minmax_of(na.data, na.count, na.components, &a.minValues, &a.maxValues);
        S.accessors.push_back(a);
    }
}

} // namespace bn_gltf_internal
