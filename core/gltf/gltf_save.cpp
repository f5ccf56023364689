/* gltf_save.cpp: the save (see gltf_doc.hpp, save pipeline) and its C API,
 * bn_gltf_save: the edited copy serialized by tinygltf, post-passed, and
 * written as .gltf + .bin (+ copied images) or one .glb through bn_atomic. */
#include <sys/stat.h>
#include <sys/types.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bn/bn_atomic.h"
#include "bn/bn_uri.h"
#include "gltf_doc.hpp"
#include "gltf_save.hpp"

namespace bn_gltf_internal {

namespace {

using json = nlohmann::json;

bool ends_with_nocase(const std::string &s, const char *suffix)
{
    const size_t n = std::strlen(suffix);
    if (s.size() < n)
        return false;
    for (size_t i = 0; i < n; i++) {
        char a = s[s.size() - n + i], b = suffix[i];
        if (a >= 'A' && a <= 'Z')
            a = static_cast<char>(a + 32);
        if (a != b)
            return false;
    }
    return true;
}

/* Percent-encode a relative path for a URI (keeps unreserved bytes and '/'). */
std::string pct_encode(const std::string &s)
{
    static const char hex[] = "0123456789ABCDEF";
    std::string o;
    for (unsigned char c : s) {
        if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '.' ||
            c == '_' || c == '~' || c == '/') {
            o += static_cast<char>(c);
        } else {
            o += '%';
            o += hex[c >> 4];
            o += hex[c & 15];
        }
    }
    return o;
}

std::string path_basename(const std::string &p)
{
    const size_t s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

void wr32(std::string *s, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        s->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

bool keep_uri_writer(const std::string *, const std::string *, const tinygltf::Image *image, bool, std::string *out_uri,
                     void *)
{
    /* Never let tinygltf re-encode or write an image: the uri is kept. */
    *out_uri = image->uri;
    return true;
}

std::string sniff_mime(const std::vector<uint8_t> &b, const std::string &declared, const std::string &uri)
{
    static const uint8_t png[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    static const uint8_t ktx2[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    if (b.size() >= 8 && std::memcmp(b.data(), png, 8) == 0)
        return "image/png";
    if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF)
        return "image/jpeg";
    if (b.size() >= 12 && std::memcmp(b.data(), "RIFF", 4) == 0 && std::memcmp(b.data() + 8, "WEBP", 4) == 0)
        return "image/webp";
    if (b.size() >= 12 && std::memcmp(b.data(), ktx2, 12) == 0)
        return "image/ktx2";
    if (b.size() >= 4 && std::memcmp(b.data(), kExrMagic, 4) == 0)
        return "image/x-exr";
    if (!declared.empty())
        return declared;
    if (ends_with_nocase(uri, ".png"))
        return "image/png";
    if (ends_with_nocase(uri, ".jpg") || ends_with_nocase(uri, ".jpeg"))
        return "image/jpeg";
    return "application/octet-stream";
}

void mkdirs_under(const std::string &base, const std::string &rel_dir)
{
    std::string cur = base;
    size_t pos = 0;
    while (pos < rel_dir.size()) {
        size_t slash = rel_dir.find('/', pos);
        if (slash == std::string::npos)
            slash = rel_dir.size();
        const std::string seg = rel_dir.substr(pos, slash - pos);
        pos = slash + 1;
        if (seg.empty() || seg == ".")
            continue;
        cur += "/" + seg;
        if (mkdir(cur.c_str(), 0777) != 0 && errno != EEXIST)
            fail(BN_ERR_IO, cur + ": cannot create the folder: " + std::strerror(errno));
    }
}

std::string decoded_rel(const std::string &uri)
{
    char out[4096];
    bn_error e;
    bn_error_clear(&e);
    if (bn_uri_resolve("", uri.c_str(), 0, out, sizeof out, &e) != BN_OK)
        return std::string();
    return out;
}

/* Do both paths name one existing file (to is looked at first)? */
bool same_file(const std::string &to, const std::string &from)
{
    FileId a, b;
    return file_id(to, &b) && file_id(from, &a) && a == b;
}

struct Copy {
    std::string from, rel; /* source file; destination relative to the output folder */
};

/* Is the raw "extensions" text absent, or an object with `name` alone? */
bool only_extension(const std::string &raw, const char *name)
{
    if (is_null_json_text(raw))
        return true;
    const json j = json::parse(raw, nullptr, false);
    return j.is_object() && (j.empty() || (j.size() == 1 && j.contains(name)));
}

/* Did a mesh of the input come from EXT_meshopt_compression (a primitive
 * with was_meshopt: one of its accessors read a decoded bufferView)? */
bool input_meshopt(const bn_gltf_doc *doc)
{
    const bn_gltf_view &v = doc->view;
    for (size_t m = 0; m < v.mesh_count; m++)
        for (size_t p = 0; p < v.meshes[m].primitive_count; p++)
            if (v.meshes[m].primitives[p].was_meshopt)
                return true;
    return false;
}

/* KEEP resolved: what the input used (Draco when a primitive was Draco,
 * meshopt when one came from EXT_meshopt_compression, else NONE); edit.draco
 * is DRACO. */
bn_gltf_compression effective_compression(const bn_gltf_doc *doc, const bn_gltf_edit *edit)
{
    bn_gltf_compression c = edit->compression;
    if (c < BN_GLTF_COMPRESS_KEEP || c > BN_GLTF_COMPRESS_MESHOPT)
        fail(BN_ERR_INVALID_ARG, "edit: unknown compression " + num(int(c)));
    if (c == BN_GLTF_COMPRESS_KEEP && edit->draco)
        c = BN_GLTF_COMPRESS_DRACO;
    if (c != BN_GLTF_COMPRESS_KEEP)
        return c;
    bool draco = false;
    for (const std::vector<char> &m : doc->was_draco)
        for (char d : m)
            draco = draco || d;
    const bool meshopt = input_meshopt(doc);
    /* Draco primitives are kept compressed under KEEP (ctx.keep_draco, even
     * beside meshopt); the rest follows meshopt when the input used it */
    if (meshopt)
        return BN_GLTF_COMPRESS_MESHOPT;
    return draco ? BN_GLTF_COMPRESS_KEEP : BN_GLTF_COMPRESS_NONE;
}

/* 64-bit FNV-1a of the bytes as 16 hex digits (docs/conventions.md
 * "Output files": content-addressed names). */
std::string content_hash16(const uint8_t *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    char out[17];
    std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
    return out;
}

void write_atomic(const std::string &path, const void *data, size_t len)
{
    bn_error e;
    bn_error_clear(&e);
    const bn_result r = bn_atomic_write(path.c_str(), data, len, &e);
    if (r != BN_OK)
        fail(r, e.msg);
}

bn_result save_impl(const bn_gltf_doc *doc, const bn_gltf_edit *edit, const std::string &path)
{
    static const bn_gltf_edit no_edit = bn_gltf_edit();
    if (!edit)
        edit = &no_edit;
    const bool glb = ends_with_nocase(path, ".glb");
    if (!glb && !ends_with_nocase(path, ".gltf"))
        fail(BN_ERR_INVALID_ARG, path + ": the output name must end in .gltf or .glb");
    const std::string out_dir = path_dirname(path);
    const std::string file = path_basename(path);
    const std::string stem = file.substr(0, file.size() - (glb ? 4 : 5));
    if (stem.empty())
        fail(BN_ERR_INVALID_ARG, path + ": empty file name");
    const tinygltf::Model &M = doc->model;

    auto is_input = [&](const std::string &p) {
        FileId id;
        if (!file_id(p, &id))
            return false;
        for (const FileId &in : doc->inputs)
            if (in == id)
                return true;
        return false;
    };
    if (is_input(path))
        fail(BN_ERR_INVALID, path + ": is the document's input (or one of its resources); refusing to overwrite it");
    /* EXT_meshopt_compression was decoded at load: its objects are dropped
     * (the save encodes again when asked). Any other extension on a buffer or
     * bufferView would not survive the merge into one buffer. */
    for (size_t i = 0; i < M.buffers.size(); i++)
        if (!only_extension(M.buffers[i].extensions_json_string, kMeshopt))
            fail(BN_ERR_UNSUPPORTED, doc->name + ": /buffers/" + num(i) +
                                         " has extensions; buffers are merged on save, which would break them");
    for (size_t i = 0; i < M.bufferViews.size(); i++)
        if (!only_extension(M.bufferViews[i].extensions_json_string, kMeshopt))
            fail(BN_ERR_UNSUPPORTED, doc->name + ": /bufferViews/" + num(i) +
                                         " has extensions other than EXT_meshopt_compression, which tinygltf cannot write");
    if (edit->new_blob_count && !edit->new_blobs)
        fail(BN_ERR_INVALID_ARG, "edit: new_blobs is NULL");
    for (size_t b = 0; b < edit->new_blob_count; b++)
        if (!edit->new_blobs[b].data || edit->new_blobs[b].size == 0 || edit->new_blobs[b].size > kHardMaxBytes)
            fail(BN_ERR_INVALID_ARG, "edit: new blob " + num(b) + " needs data and 1 .. 2^31-1 bytes");
    const bn_gltf_compression comp = effective_compression(doc, edit);
    const bool fallback = edit->draco_fallback != 0;

    SaveCtx ctx;
    ctx.doc = doc;
    copy_model(M, &ctx.S);
    tinygltf::Model &S = ctx.S;
    for (const tinygltf::Buffer &b : M.buffers)
        ctx.src.push_back(Span{b.data.data(), b.data.size()});
    ctx.edited_mat.assign(M.materials.size(), 0);
    ctx.edited_node.assign(M.nodes.size(), 0);
    ctx.blobs = edit->new_blobs;
    ctx.blob_count = edit->new_blob_count;
    /* Draco primitives of the input stay compressed with their own bytes
     * under KEEP and DRACO (a fallback when asked, or when the input had one) */
    const bool keep_asked = edit->compression == BN_GLTF_COMPRESS_KEEP && !edit->draco;
    ctx.keep_draco.resize(M.meshes.size());
    for (size_t mi = 0; mi < M.meshes.size(); mi++) {
        ctx.keep_draco[mi].assign(M.meshes[mi].primitives.size(), 0);
        for (size_t pi = 0; pi < M.meshes[mi].primitives.size(); pi++)
            ctx.keep_draco[mi][pi] = (keep_asked || comp == BN_GLTF_COMPRESS_DRACO) && doc->was_draco[mi][pi];
    }
    const bool input_draco_required =
        std::find(M.extensionsRequired.begin(), M.extensionsRequired.end(), kDraco) != M.extensionsRequired.end();

    /* 1. the edit, validated before anything is written */
    apply_edit(&ctx, edit);
    /* 2. sparse accessors are written dense (bn_gltf.h RESTRICTIONS) */
    dense_sparse_accessors(&ctx);
    /* 3. Draco-decoded primitives are written from their decoded data, or
     *    kept compressed */
    plain_decoded_draco(&ctx);
    keep_input_draco(&ctx, fallback || !input_draco_required);
    /* 4. new float accessors: indices accessor_count + i */
    add_new_accessors(&ctx, edit);
    /* 5. Draco encoding of the other primitives, or meshopt */
    if (comp == BN_GLTF_COMPRESS_DRACO)
        draco_encode_all(&ctx, fallback);
    if (comp == BN_GLTF_COMPRESS_MESHOPT) {
        /* a fallback when asked, or when the input's meshopt had one (not required) */
        ctx.meshopt_fallback = fallback || (input_meshopt(doc) && std::find(M.extensionsRequired.begin(),
                                                                            M.extensionsRequired.end(),
                                                                            kMeshopt) == M.extensionsRequired.end());
        meshopt_plan(&ctx);
    }

    /* 6. images: GLB embeds them; .gltf copies external files next to it.
     * An external image that a texture names as its core `source` in a
     * format core glTF does not allow there (not PNG or JPEG: a KTX2 file
     * some assets name directly) stays a file next to the .glb too: as a
     * bufferView it would need that format as its mimeType, which makes the
     * asset invalid (the Khronos validator's TEXTURE_INVALID_IMAGE_MIME_TYPE),
     * where its uri is only an unrecognized image. */
    std::set<int> core_sources;
    for (const tinygltf::Texture &t : S.textures)
        if (t.source >= 0)
            core_sources.insert(t.source);
    std::vector<Copy> copies;
    std::set<std::string> taken = {stem + ".bin"};
    for (size_t i = 0; i < S.images.size(); i++) {
        tinygltf::Image &im = S.images[i];
        if (im.uri.empty())
            continue;
        const bool data_uri = bn_uri_is_data(im.uri.c_str()) != 0;
        bool embed = glb;
        std::vector<uint8_t> bytes; /* read once: to sniff the format, then to embed */
        if (glb && !data_uri && core_sources.count((int)i) && !doc->image_path[i].empty() && !doc->image_missing[i]) {
            read_file(doc->image_path[i], doc->max_file_bytes, &bytes, nullptr, doc->name + ": /images/" + num(i),
                      doc->base_dir.c_str(), doc->allow_outside_uris);
            std::string mime = sniff_mime(bytes, im.mimeType, im.uri);
            embed = mime == "image/png" || mime == "image/jpeg";
        }
        if (embed) {
            if (data_uri) {
                std::string dmime;
                bytes = data_uri_bytes(im.uri, doc->max_data_uri_bytes, &dmime, doc->name + ": /images/" + num(i));
                if (im.mimeType.empty())
                    im.mimeType = dmime;
            } else {
                if (doc->image_path[i].empty())
                    fail(BN_ERR_INVALID, doc->name + ": /images/" + num(i) + ": no source file to embed");
                if (bytes.empty())
                    read_file(doc->image_path[i], doc->max_file_bytes, &bytes, nullptr, doc->name + ": /images/" + num(i),
                      doc->base_dir.c_str(), doc->allow_outside_uris);
            }
            if (bytes.empty())
                fail(BN_ERR_INVALID, doc->name + ": /images/" + num(i) + ": empty image data");
            im.mimeType = sniff_mime(bytes, im.mimeType, im.uri);
            im.bufferView = ctx.add_view(std::move(bytes), 0);
            im.uri.clear();
        } else if (!data_uri) {
            const std::string &from = doc->image_path[i];
            if (from.empty())
                continue;
            std::string rel = decoded_rel(im.uri);
            if (rel.empty()) {
                /* escapes the output folder (allowed at load): copy by name */
                std::string base = path_basename(from), cand = base;
                for (int k = 1; taken.count(cand); k++)
                    cand = std::to_string(k) + "-" + base;
                rel = cand;
                im.uri = pct_encode(cand);
            }
            if (taken.count(rel) && rel != stem + ".bin")
                continue; /* the same file referenced twice */
            if (rel == stem + ".bin")
                fail(BN_ERR_INVALID, path + ": an image uses the name of the output's .bin file");
            taken.insert(rel);
            if (doc->image_missing[i]) {
                doc->warning("save: image " + num(i) + " (" + from + ") could not be read; its uri is kept");
                continue;
            }
            copies.push_back(Copy{from, rel});
        }
    }

    /* 7. tinygltf serializes; our post-pass fixes what it loses */
    S.buffers.clear();
    tinygltf::TinyGLTF writer;
    writer.SetImageWriter(&keep_uri_writer, nullptr);
    std::ostringstream os;
    if (!writer.WriteGltfSceneToStream(&S, os, false, false))
        fail(BN_ERR_INTERNAL, path + ": tinygltf could not serialize the document");
    json J = json::parse(os.str());
    restore_all(J, ctx);
    fix_extension_lists(J, &ctx);
    std::vector<uint8_t> bin = merge_views(J, ctx);
    std::string bin_name = stem + ".bin";
    if (edit->content_names && !bin.empty()) {
        /* the plain name, unless a file there holds other bytes (the
         * previous output's) or is the input's: then the content-addressed
         * name */
        std::vector<unsigned char> there;
        const std::string plain = out_dir + "/" + bin_name;
        struct stat st;
        if (stat(plain.c_str(), &st) == 0) {
            bool same = false;
            if (S_ISREG(st.st_mode) && static_cast<unsigned long long>(st.st_size) == bin.size()) {
                try {
                    read_file(plain, bin.size(), &there, nullptr, "save");
                    same = there.size() == bin.size() && std::memcmp(there.data(), bin.data(), bin.size()) == 0;
                } catch (const Fail &) {
                    same = false;
                }
            }
            if (!same || is_input(plain))
                bin_name = stem + "." + content_hash16(bin.data(), bin.size()) + ".bin";
        }
    }
    if (bin.empty()) {
        J.erase("buffers");
    } else {
        json b = json::object();
        b["byteLength"] = bin.size();
        if (!glb)
            b["uri"] = pct_encode(bin_name);
        J["buffers"] = json::array({b});
        if (ctx.meshopt_placeholder_bytes) {
            /* buffer 1: the uncompressed layout of the meshopt views, no bytes */
            json fb = json::object();
            fb["byteLength"] = ctx.meshopt_placeholder_bytes;
            fb["extensions"][kMeshopt]["fallback"] = true;
            J["buffers"].push_back(fb);
        }
    }

    /* 8. write: .bin and images first, the document last */
    auto check_copies = [&]() {
        for (const Copy &c : copies) {
            const std::string to = out_dir + "/" + c.rel;
            if (same_file(to, c.from))
                continue;
            if (is_input(to))
                fail(BN_ERR_INVALID, to + ": is one of the document's inputs; refusing to overwrite it");
        }
    };
    auto write_copies = [&]() {
        for (const Copy &c : copies) {
            const std::string to = out_dir + "/" + c.rel;
            if (same_file(to, c.from))
                continue; /* saving next to the input: the image is already there */
            std::vector<unsigned char> bytes;
            read_file(c.from, doc->max_file_bytes, &bytes, nullptr, "image", doc->base_dir.c_str(), doc->allow_outside_uris);
            const std::string sub = path_dirname(c.rel);
            if (sub != ".")
                mkdirs_under(out_dir, sub);
            write_atomic(to, bytes.data(), bytes.size());
        }
    };
    if (glb) {
        std::string text = J.dump();
        while (text.size() % 4)
            text += ' ';
        const size_t binpad = (4 - bin.size() % 4) % 4;
        const uint64_t total = 12u + 8u + text.size() + (bin.empty() ? 0u : 8u + bin.size() + binpad);
        if (total > 0xFFFFFFFFull)
            fail(BN_ERR_UNSUPPORTED, path + ": a GLB holds at most 4 GiB");
        std::string out;
        out.reserve(static_cast<size_t>(total));
        out += "glTF";
        wr32(&out, 2);
        wr32(&out, static_cast<uint32_t>(total));
        wr32(&out, static_cast<uint32_t>(text.size()));
        wr32(&out, 0x4E4F534Au);
        out += text;
        if (!bin.empty()) {
            wr32(&out, static_cast<uint32_t>(bin.size() + binpad));
            wr32(&out, 0x004E4942u);
            out.append(reinterpret_cast<const char *>(bin.data()), bin.size());
            out.append(binpad, '\0');
        }
        check_copies(); /* the images a .glb cannot hold (step 6) */
        write_copies();
        write_atomic(path, out.data(), out.size());
        return BN_OK;
    }
    const std::string bin_path = out_dir + "/" + bin_name;
    if (!bin.empty() && is_input(bin_path))
        fail(BN_ERR_INVALID, bin_path + ": is one of the document's inputs; refusing to overwrite it");
    check_copies();
    const std::string text = J.dump(2) + "\n";
    if (!bin.empty())
        write_atomic(bin_path, bin.data(), bin.size());
    write_copies();
    write_atomic(path, text.data(), text.size());
    return BN_OK;
}

} // namespace

} // namespace bn_gltf_internal

using namespace bn_gltf_internal;

extern "C" int bn_gltf_blob_view_index(const bn_gltf_doc *doc, const bn_gltf_edit *edit, size_t blob)
{
    if (!doc || !edit || blob >= edit->new_blob_count || blob > size_t(INT_MAX))
        return -1;
    return int(blob);
}

extern "C" bn_result bn_gltf_save(const bn_gltf_doc *doc, const bn_gltf_edit *edit, const char *path, bn_error *err)
{
    if (!doc || !path || !*path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_save: doc and path are required");
    return guard(err, [&]() -> bn_result { return save_impl(doc, edit, path); });
}
