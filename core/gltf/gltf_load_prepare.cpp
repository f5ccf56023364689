/* gltf_load_prepare.cpp: the JSON prepared for tinygltf (see gltf_doc.hpp,
 * load step 2): GLB container, depth and integer range, buffers and images
 * read and handed over under tokens, bufferViews within their buffers, Draco
 * primitives checked and decoded once. */
#include <climits>
#include <initializer_list>
#include <cstring>
#include <memory>
#include <string>
#include <unordered_set>
#include <vector>

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>

#include <nlohmann/json.hpp>

#include "bn/bn_fs.h"
#include "bn/bn_uri.h"
#include "gltf_doc.hpp"
#include "gltf_load.hpp"

namespace bn_gltf_internal {

namespace {

using json = nlohmann::json;

/* Deepest JSON nesting accepted: tinygltf converts extensions and extras to
 * its Value recursively; a glTF core object is about 6 levels deep. */
const int kMaxJsonDepth = 128;

const json *member(const json &o, const char *k)
{
    if (!o.is_object())
        return nullptr;
    auto it = o.find(k);
    return it == o.end() ? nullptr : &*it;
}

/* Integer member of an object: absent -> false; not an integer in [lo, hi] -> Fail. */
bool int_member(const json &o, const char *k, long long lo, long long hi, long long *out, const std::string &where)
{
    const json *v = member(o, k);
    if (!v)
        return false;
    if (v->is_number_unsigned()) {
        const unsigned long long u = v->get<unsigned long long>();
        if (u > static_cast<unsigned long long>(hi) || static_cast<long long>(u) < lo)
            fail(BN_ERR_INVALID, where + "/" + k + ": " + std::to_string(u) + " out of range");
        *out = static_cast<long long>(u);
        return true;
    }
    if (v->is_number_integer()) {
        const long long s = v->get<long long>();
        if (s < lo || s > hi)
            fail(BN_ERR_INVALID, where + "/" + k + ": " + std::to_string(s) + " out of range");
        *out = s;
        return true;
    }
    fail(BN_ERR_INVALID, where + "/" + k + ": not an integer");
}

/* A member name repeated in an object is an error (docs/conventions.md §4):
 * nlohmann would keep the last value, the validator's reader sees both; no
 * reading of such a file is safe to pick. Checked by a SAX pass of its own
 * before the DOM parse: nlohmann's parse with a callback is quadratic in an
 * array of objects (its end_object scans the whole enclosing container for
 * a discarded value after every member object: docs/ecosystem.md), so the
 * DOM parse runs without one (docs/conventions.md, "Linear in the node
 * graph"). A syntax error ends the pass; the DOM parse then reports it. */
struct DupKeys {
    const std::string &nm;
    std::vector<std::unordered_set<std::string>> keys;
    bool null() { return true; }
    bool boolean(bool) { return true; }
    bool number_integer(json::number_integer_t) { return true; }
    bool number_unsigned(json::number_unsigned_t) { return true; }
    bool number_float(json::number_float_t, const json::string_t &) { return true; }
    bool string(json::string_t &) { return true; }
    bool binary(json::binary_t &) { return true; }
    bool start_object(std::size_t)
    {
        keys.emplace_back();
        return true;
    }
    bool key(json::string_t &k)
    {
        if (k.find('\0') != std::string::npos)
            fail(BN_ERR_PARSE, nm + ": JSON: a member name holds U+0000");
        if (!keys.empty() && !keys.back().insert(k).second)
            fail(BN_ERR_PARSE, nm + ": JSON: member \"" + k + "\" appears twice in one object"
                                    " (duplicate member names are an error)");
        return true;
    }
    bool end_object()
    {
        if (!keys.empty())
            keys.pop_back();
        return true;
    }
    bool start_array(std::size_t) { return true; }
    bool end_array() { return true; }
    bool parse_error(std::size_t, const std::string &, const nlohmann::detail::exception &) { return false; }
};

/* Depth bound, and integers that tinygltf stores in an int must fit one
 * (it casts silently). byteLength/byteOffset/count are size_t there; min/max
 * are doubles; extensions/extras are kept raw (and truncated only in Value). */
void walk_json(const json &v, const std::string &ptr, int depth, bool raw, const std::string &key, bool in_sparse,
               bool in_minmax)
{
    if (depth > kMaxJsonDepth)
        fail(BN_ERR_INVALID, ptr + ": JSON nested deeper than " + num(kMaxJsonDepth) + " levels");
    if (v.is_object()) {
        for (auto it = v.begin(); it != v.end(); ++it) {
            const std::string &k = it.key();
            walk_json(*it, ptr + "/" + ptr_token(k), depth + 1, raw || k == "extensions" || k == "extras", k,
                      in_sparse || k == "sparse", k == "min" || k == "max");
        }
    } else if (v.is_array()) {
        size_t i = 0;
        for (const json &c : v)
            walk_json(c, ptr + "/" + num(i++), depth + 1, raw, key, in_sparse, in_minmax);
    } else if ((v.is_number_integer() || v.is_number_unsigned()) && !raw && !in_minmax) {
        const bool big_ok = !in_sparse && (key == "byteLength" || key == "byteOffset" || key == "count");
        if (!big_ok) {
            bool out_of_int;
            if (v.is_number_unsigned())
                out_of_int = v.get<unsigned long long>() > static_cast<unsigned long long>(INT_MAX);
            else
                out_of_int = v.get<long long>() > INT_MAX || v.get<long long>() < INT_MIN;
            if (out_of_int)
                fail(BN_ERR_INVALID, (ptr.empty() ? "/" : ptr) + ": integer out of the 32-bit range");
        }
    }
}

struct GlbParts {
    const uint8_t *json = nullptr;
    size_t json_len = 0;
    const uint8_t *bin = nullptr;
    size_t bin_len = 0;
    bool has_bin = false;
};

GlbParts parse_glb(const uint8_t *d, size_t size, const bn_gltf_doc *doc)
{
    const std::string &nm = doc->name;
    if (size < 12)
        fail(BN_ERR_PARSE, nm + ": GLB header truncated (" + num(size) + " of 12 bytes)");
    const uint32_t version = rd32(d + 4), length = rd32(d + 8);
    if (version != 2)
        fail(BN_ERR_UNSUPPORTED, nm + ": GLB version " + std::to_string(version) + " (only 2 is supported)");
    if (length > size)
        fail(BN_ERR_PARSE, nm + ": GLB truncated: the header says " + std::to_string(length) + " bytes, the data has " +
                               num(size));
    if (length < size)
        doc->warning(num(size - length) + " bytes after the end of the GLB ignored");
    if (length < 20)
        fail(BN_ERR_PARSE, nm + ": GLB has no JSON chunk");
    GlbParts g;
    const uint32_t jlen = rd32(d + 12), jtype = rd32(d + 16);
    if (jtype != 0x4E4F534Au)
        fail(BN_ERR_PARSE, nm + ": GLB: the first chunk is not JSON");
    if (uint64_t(jlen) + 20u > length)
        fail(BN_ERR_PARSE, nm + ": GLB: the JSON chunk (" + std::to_string(jlen) + " bytes) exceeds the file");
    g.json = d + 20;
    g.json_len = jlen;
    uint64_t off = 20u + uint64_t(jlen);
    while (off < length) {
        if (off + 8u > length)
            fail(BN_ERR_PARSE, nm + ": GLB: truncated chunk header at byte " + std::to_string(off));
        const uint32_t clen = rd32(d + off), ctype = rd32(d + off + 4);
        if (off + 8u + clen > length)
            fail(BN_ERR_PARSE, nm + ": GLB: chunk at byte " + std::to_string(off) + " (" + std::to_string(clen) +
                                   " bytes) exceeds the file");
        if (ctype == 0x004E4942u && !g.has_bin) {
            g.bin = d + off + 8;
            g.bin_len = clen;
            g.has_bin = true;
        }
        off += 8u + clen;
    }
    return g;
}

/* Check a Draco primitive before tinygltf decodes it (see gltf_doc.hpp, load
 * step 2). */
void check_draco(const json &root, const json &prim, size_t mi, size_t pi, const std::vector<std::string> &buf_token,
                 const LoadCtx &ctx, const bn_gltf_doc *doc)
{
    const std::string where = doc->name + ": " + prim_ptr(mi, pi) + "/extensions/" + kDraco;
    const json *ext = member(*member(prim, "extensions"), kDraco);
    auto bad = [&](const std::string &why) { fail(BN_ERR_PARSE, where + ": " + why); };
    if (!ext->is_object())
        bad("not an object");
    const json *views = member(root, "bufferViews");
    const json *accs = member(root, "accessors");
    const json *attrs = member(prim, "attributes");
    const json *dattrs = member(*ext, "attributes");
    const json *bvj = member(*ext, "bufferView");
    if (!bvj || !bvj->is_number_integer())
        bad("bufferView missing or not an integer");
    const long long bv = bvj->get<long long>();
    if (!views || bv < 0 || size_t(bv) >= views->size())
        bad("bufferView " + num(bv) + " out of range");
    if (!dattrs || !dattrs->is_object() || dattrs->empty())
        bad("attributes missing or empty");
    if (!attrs || !attrs->is_object())
        bad("primitive has no attributes");
    auto accessor_of = [&](const json &idxj, const std::string &what) -> const json & {
        if (!idxj.is_number_integer())
            bad(what + ": accessor index not an integer");
        const long long a = idxj.get<long long>();
        if (!accs || a < 0 || size_t(a) >= accs->size() || !(*accs)[size_t(a)].is_object())
            bad(what + ": accessor " + num(a) + " out of range");
        return (*accs)[size_t(a)];
    };
    const json &view = (*views)[size_t(bv)];
    long long b = -1, boff = 0, blen = 0;
    int_member(view, "buffer", 0, INT_MAX, &b, where);
    int_member(view, "byteOffset", 0, LLONG_MAX, &boff, where);
    int_member(view, "byteLength", 0, LLONG_MAX, &blen, where);
    if (b < 0 || size_t(b) >= buf_token.size())
        bad("bufferView's buffer out of range");
    auto rit = ctx.res.find(buf_token[size_t(b)]);
    if (rit == ctx.res.end() || uint64_t(boff) + uint64_t(blen) > rit->second.bytes.size())
        bad("bufferView exceeds its buffer");

    draco::DecoderBuffer db;
    db.Init(reinterpret_cast<const char *>(rit->second.bytes.data()) + boff, static_cast<size_t>(blen));
    draco::Decoder dec;
    auto res = dec.DecodeMeshFromBuffer(&db);
    if (!res.ok())
        bad(std::string("Draco decode failed: ") + res.status().error_msg_string());
    const std::unique_ptr<draco::Mesh> &mesh = res.value();
    if (!mesh)
        bad("Draco decode returned no mesh");
    for (auto it = dattrs->begin(); it != dattrs->end(); ++it) {
        const json *glt = member(*attrs, it.key().c_str());
        if (!glt)
            bad("attribute " + it.key() + " is not an attribute of the primitive");
        const json &acc = accessor_of(*glt, it.key());
        if (!it->is_number_integer() || it->get<long long>() < 0 || it->get<long long>() > INT_MAX)
            bad("attribute " + it.key() + ": Draco id not a non-negative integer");
        const draco::PointAttribute *pa = mesh->GetAttributeByUniqueId(static_cast<uint32_t>(it->get<long long>()));
        if (!pa)
            bad("attribute " + it.key() + ": no Draco attribute with id " + num(it->get<long long>()));
        const json *ct = member(acc, "componentType");
        const json *ty = member(acc, "type");
        if (!ct || !ct->is_number_integer() || !component_size(ct->get<int>()))
            bad("attribute " + it.key() + ": accessor componentType invalid");
        int nc = 0;
        if (ty && ty->is_string()) {
            const std::string t = ty->get<std::string>();
            nc = t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : t == "VEC4" ? 4 : 0;
        }
        if (!nc)
            bad("attribute " + it.key() + ": accessor type must be SCALAR or VEC2..VEC4");
        if (pa->num_components() != nc)
            bad("attribute " + it.key() + ": Draco has " + num(int(pa->num_components())) +
                " components, the accessor " + num(nc));
    }
    if (const json *ind = member(prim, "indices")) {
        const json &acc = accessor_of(*ind, "indices");
        const json *ct = member(acc, "componentType");
        const int c = ct && ct->is_number_integer() ? ct->get<int>() : 0;
        if (c != BN_GLTF_UNSIGNED_BYTE && c != BN_GLTF_UNSIGNED_SHORT && c != BN_GLTF_UNSIGNED_INT)
            bad("indices accessor is not unsigned byte/short/int");
        if (mesh->num_faces() == 0)
            bad("Draco mesh has no faces");
        const uint64_t maxv = c == BN_GLTF_UNSIGNED_BYTE ? 256u : c == BN_GLTF_UNSIGNED_SHORT ? 65536u : 1ull << 32;
        if (uint64_t(mesh->num_points()) > maxv)
            bad("the indices' component type cannot address " + num(size_t(mesh->num_points())) + " vertices");
    }
}

/* asset.version and asset.minVersion: "<major>.<minor>"; burnish reads
 * major version 2 (a missing version is left to tinygltf's REQUIRE_VERSION). */
void check_asset_version(const json &root, const std::string &pre)
{
    const json *asset = member(root, "asset");
    if (!asset)
        return;
    if (!asset->is_object())
        fail(BN_ERR_INVALID, pre + "/asset is not an object");
    for (const char *k : {"version", "minVersion"}) {
        const json *v = member(*asset, k);
        if (!v)
            continue;
        if (!v->is_string())
            fail(BN_ERR_INVALID, pre + "/asset/" + k + " is not a string");
        const std::string s = v->get<std::string>();
        const size_t dot = s.find('.');
        const std::string major = s.substr(0, dot);
        bool digits = !major.empty() && dot != std::string::npos && dot + 1 < s.size();
        for (char c : major)
            digits = digits && c >= '0' && c <= '9';
        if (!digits || major.find_first_not_of('0') == std::string::npos ||
            major.substr(major.find_first_not_of('0')) != "2")
            fail(BN_ERR_INVALID, pre + "asset." + k + " " + s + ": burnish reads glTF 2.x (/asset/" + k + ")");
    }
}

/* The file an external (not data:) URI names, resolved against the
 * document's folder with bn_uri_resolve. */
std::string external_path(const bn_gltf_doc *doc, bool base_dir_given, const std::string &uri,
                          const std::string &where)
{
    if (!base_dir_given)
        fail(BN_ERR_INVALID, where + ": external URI \"" + uri + "\" but no base folder was given");
    char path[4096];
    bn_error e;
    bn_error_clear(&e);
    const bn_result r =
        bn_uri_resolve(doc->base_dir.c_str(), uri.c_str(), doc->allow_outside_uris, path, sizeof path, &e);
    if (r != BN_OK)
        fail(r, where + "/uri: " + e.msg);
    return path;
}

} // namespace

Prepared prepare(const uint8_t *data, size_t size, bool glb, const bn_gltf_doc *doc, bool base_dir_given,
                 bool skip_images, LoadCtx *ctx, std::vector<FileId> *inputs, std::vector<std::string> *image_path,
                 std::vector<char> *image_missing)
{
    (void)skip_images; /* images are read either way: the hook decodes or only checks them */
    const std::string &nm = doc->name;
    Prepared P;
    GlbParts g;
    const uint8_t *jb = data;
    size_t jl = size;
    if (glb) {
        g = parse_glb(data, size, doc);
        jb = g.json;
        jl = g.json_len;
        while (jl && (jb[jl - 1] == ' ' || jb[jl - 1] == '\0' || jb[jl - 1] == '\n' || jb[jl - 1] == '\r' ||
                      jb[jl - 1] == '\t'))
            jl--;
    }
    json root;
    try {
        /* A member name repeated in an object is an error (docs/conventions.md
         * §4): nlohmann would keep the last value, the validator's reader
         * sees both; no reading of such a file is safe to pick. */
        DupKeys dk{nm, {}};
        json::sax_parse(jb, jb + jl, &dk);
        root = json::parse(jb, jb + jl);
    } catch (const json::exception &e) {
        fail(BN_ERR_PARSE, nm + ": JSON: " + e.what());
    }
    if (!root.is_object())
        fail(BN_ERR_PARSE, nm + ": the JSON root is not an object");
    walk_json(root, "", 0, false, "", false, false);
    const std::string pre = nm + ": ";
    check_asset_version(root, pre);

    /* buffers */
    std::vector<std::string> buf_token;
    std::vector<unsigned long long> buf_len;
    if (json *bufs = root.contains("buffers") ? &root["buffers"] : nullptr) {
        if (!bufs->is_array())
            fail(BN_ERR_INVALID, pre + "/buffers is not an array");
        for (size_t i = 0; i < bufs->size(); i++) {
            json &b = (*bufs)[i];
            const std::string where = pre + "/buffers/" + num(i);
            if (!b.is_object())
                fail(BN_ERR_INVALID, where + " is not an object");
            long long bl = 0;
            if (!int_member(b, "byteLength", 0, LLONG_MAX, &bl, where))
                fail(BN_ERR_INVALID, where + ": byteLength missing");
            std::string uri;
            if (const json *u = member(b, "uri")) {
                if (!u->is_string())
                    fail(BN_ERR_INVALID, where + "/uri is not a string");
                uri = u->get<std::string>();
            }
            std::vector<unsigned char> bytes;
            if (uri.empty() && member(b, "uri"))
                fail(BN_ERR_INVALID, where + ": empty uri");
            if (uri.empty() && !(glb && i == 0 && g.has_bin) && is_meshopt_fallback_buffer(root, i)) {
                /* EXT_meshopt_compression fallback without data: the decoded
                 * bufferViews are written into it (decode_meshopt) */
                if (static_cast<unsigned long long>(bl) > doc->max_file_bytes)
                    fail(BN_ERR_INVALID, where + ": byteLength " + num(bl) + " (meshopt fallback) over the limit of " +
                                             num(doc->max_file_bytes));
                doc->take(static_cast<uint64_t>(bl), where + "/byteLength",
                          "EXT_meshopt_compression fallback buffer, filled by decoding");
                bytes.assign(static_cast<size_t>(bl), 0);
            } else if (uri.empty()) {
                if (!(glb && i == 0 && g.has_bin))
                    fail(BN_ERR_INVALID, where + ": no uri" + (glb ? " and no GLB BIN chunk" : ""));
                if (static_cast<unsigned long long>(bl) > g.bin_len)
                    fail(BN_ERR_INVALID, where + ": byteLength " + num(bl) + " exceeds the BIN chunk (" +
                                             num(g.bin_len) + " bytes)");
                bytes.assign(g.bin, g.bin + bl);
                P.glb_bin_buffer0 = true;
            } else if (bn_uri_is_data(uri.c_str())) {
                bytes = data_uri_bytes(uri, doc->max_data_uri_bytes, nullptr, where);
                if (bytes.size() < static_cast<unsigned long long>(bl))
                    fail(BN_ERR_INVALID, where + ": data: URI holds " + num(bytes.size()) + " bytes, byteLength is " +
                                             num(bl));
                bytes.resize(static_cast<size_t>(bl));
            } else {
                const std::string path = external_path(doc, base_dir_given, uri, where);
                FileId id;
                read_file(path, doc->max_file_bytes, &bytes, &id, where, doc->base_dir.c_str(), doc->allow_outside_uris);
                inputs->push_back(id);
                if (bytes.size() < static_cast<unsigned long long>(bl))
                    fail(BN_ERR_INVALID, where + ": " + path + " has " + num(bytes.size()) + " bytes, byteLength is " +
                                             num(bl));
                bytes.resize(static_cast<size_t>(bl));
            }
            if (bytes.empty())
                fail(BN_ERR_INVALID, where + ": byteLength is 0");
            const std::string token = "bn-resource-b" + num(i);
            P.buffer_uri.push_back(uri);
            buf_token.push_back(token);
            buf_len.push_back(static_cast<unsigned long long>(bl));
            add_resource(ctx, token, uri.empty() ? "(GLB BIN chunk)" : uri, std::move(bytes));
            b["uri"] = token;
        }
    }
    P.n_buffers = buf_token.size();

    /* bufferViews: within their buffers (tinygltf does not check) */
    if (const json *views = member(root, "bufferViews")) {
        if (!views->is_array())
            fail(BN_ERR_INVALID, pre + "/bufferViews is not an array");
        for (size_t i = 0; i < views->size(); i++) {
            const json &v = (*views)[i];
            const std::string where = pre + "/bufferViews/" + num(i);
            if (!v.is_object())
                fail(BN_ERR_INVALID, where + " is not an object");
            long long b = -1, off = 0, len = -1;
            int_member(v, "buffer", 0, INT_MAX, &b, where);
            int_member(v, "byteOffset", 0, LLONG_MAX, &off, where);
            int_member(v, "byteLength", 1, LLONG_MAX, &len, where);
            if (b < 0 || size_t(b) >= buf_len.size())
                fail(BN_ERR_INVALID, where + ": buffer " + num(b) + " out of range");
            if (len < 0)
                fail(BN_ERR_INVALID, where + ": byteLength missing");
            if (static_cast<unsigned long long>(off) + static_cast<unsigned long long>(len) > buf_len[size_t(b)])
                fail(BN_ERR_INVALID, where + ": byteOffset + byteLength (" + num(off) + " + " + num(len) +
                                         ") exceeds buffer " + num(b) + " (" + num(size_t(buf_len[size_t(b)])) +
                                         " bytes)");
        }
        P.n_views = views->size();
    }

    /* EXT_meshopt_compression: decoded into the fallback buffers' bytes */
    decode_meshopt(root, buf_token, ctx, doc, &P.view_meshopt);

    /* images */
    if (json *imgs = root.contains("images") ? &root["images"] : nullptr) {
        if (!imgs->is_array())
            fail(BN_ERR_INVALID, pre + "/images is not an array");
        ctx->image_skip.assign(imgs->size(), 0);
        image_path->assign(imgs->size(), std::string());
        image_missing->assign(imgs->size(), 0);
        for (size_t i = 0; i < imgs->size(); i++) {
            json &im = (*imgs)[i];
            const std::string where = pre + "/images/" + num(i);
            if (!im.is_object())
                fail(BN_ERR_INVALID, where + " is not an object");
            std::string mime, data_mime, uri;
            if (const json *m = member(im, "mimeType"))
                if (m->is_string())
                    mime = m->get<std::string>();
            long long bv = -1;
            if (int_member(im, "bufferView", 0, INT_MAX, &bv, where) && size_t(bv) >= P.n_views)
                fail(BN_ERR_INVALID, where + ": bufferView " + num(bv) + " out of range");
            if (const json *u = member(im, "uri")) {
                if (!u->is_string() || u->get<std::string>().empty())
                    fail(BN_ERR_INVALID, where + "/uri is not a non-empty string");
                uri = u->get<std::string>();
                std::vector<unsigned char> bytes;
                if (bn_uri_is_data(uri.c_str())) {
                    bytes = data_uri_bytes(uri, doc->max_data_uri_bytes, &data_mime, where);
                } else {
                    const std::string path = external_path(doc, base_dir_given, uri, where);
                    (*image_path)[i] = path;
                    /* read also when images are not decoded: the hook checks
                     * their headers' sizes against the budget either way, so
                     * that the validator (which skips decoding) refuses what
                     * the loaders refuse */
                    try {
                        FileId id;
                        read_file(path, doc->max_file_bytes, &bytes, &id, where, doc->base_dir.c_str(),
                                  doc->allow_outside_uris);
                        inputs->push_back(id);
                    } catch (const Fail &f) {
                        if (f.code != BN_ERR_IO)
                            throw;
                        doc->warning(f.msg + "; image kept undecoded");
                        (*image_missing)[i] = 1;
                        bytes.clear();
                    }
                }
                if (bytes.empty()) {
                    /* tinygltf refuses an empty resource: hand it one byte
                     * that the hook ignores. */
                    bytes.assign(1, 0);
                    ctx->image_skip[i] = 1;
                }
                const std::string token = "bn-resource-i" + num(i);
                add_resource(ctx, token, uri, std::move(bytes));
                im["uri"] = token;
            }
            P.image_uri.push_back(uri);
            P.image_mime.push_back(mime);
            P.image_data_mime.push_back(data_mime);
        }
        P.n_images = imgs->size();
    }

    /* Draco primitives */
    if (const json *meshes = member(root, "meshes")) {
        if (meshes->is_array()) {
            for (size_t mi = 0; mi < meshes->size(); mi++) {
                const json *prims = member((*meshes)[mi], "primitives");
                if (!prims || !prims->is_array())
                    continue;
                for (size_t pi = 0; pi < prims->size(); pi++) {
                    const json &pr = (*prims)[pi];
                    const json *ex = member(pr, "extensions");
                    if (ex && member(*ex, kDraco))
                        check_draco(root, pr, mi, pi, buf_token, *ctx, doc);
                }
            }
        }
    }

    P.text = root.dump();
    if (P.text.size() >= size_t(UINT_MAX))
        fail(BN_ERR_UNSUPPORTED, pre + "JSON too large for tinygltf (4 GiB)");
    return P;
}

} // namespace bn_gltf_internal
