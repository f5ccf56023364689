/* gltf_load_resources.cpp: the resources of a document handed to tinygltf
 * from memory (tinygltf never touches the file system), and the image
 * loader hook. */
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <stb_image.h>

#include "bn/bn_checked.h"
#include "gltf_doc.hpp"
#include "gltf_load.hpp"

namespace bn_gltf_internal {

namespace {

bool fs_exists(const std::string &path, void *user)
{
    const LoadCtx *ctx = static_cast<const LoadCtx *>(user);
    return ctx->res.count(path) != 0;
}

std::string fs_expand(const std::string &path, void *) { return path; }

bool fs_read(std::vector<unsigned char> *out, std::string *err, const std::string &path, void *user)
{
    LoadCtx *ctx = static_cast<LoadCtx *>(user);
    auto it = ctx->res.find(path);
    if (it == ctx->res.end()) {
        if (err)
            *err = "not a resource of this document";
        return false;
    }
    out->swap(it->second.bytes); /* each token is read once */
    return true;
}

bool fs_write(std::string *err, const std::string &, const std::vector<unsigned char> &, void *)
{
    if (err)
        *err = "writing through tinygltf is disabled";
    return false;
}

/* The width and height an image's header declares: a PNG's IHDR read
 * directly (stb's info refuses sizes over 2^30 bytes as "too large" without
 * giving them, and those are exactly the ones the budget must name), else
 * stb's header parse (JPEG, BMP, ...). */
bool image_size(const unsigned char *b, int size, int *w, int *h)
{
    static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (size >= 24 && std::memcmp(b, png, 8) == 0 && std::memcmp(b + 12, "IHDR", 4) == 0) {
        const uint32_t W = uint32_t(b[16]) << 24 | uint32_t(b[17]) << 16 | uint32_t(b[18]) << 8 | b[19];
        const uint32_t H = uint32_t(b[20]) << 24 | uint32_t(b[21]) << 16 | uint32_t(b[22]) << 8 | b[23];
        if (W == 0 || H == 0 || W > 0x7fffffffu || H > 0x7fffffffu)
            return false;
        *w = int(W);
        *h = int(H);
        return true;
    }
    int comp = 0;
    return stbi_info_from_memory(b, size, w, h, &comp) != 0;
}

/* Image loader hook: never fails the load. EXR (magic 76 2F 31 01) and data
 * stb cannot decode stay undecoded (uri/bufferView kept) with a warning;
 * decoded images are always 8-bit RGBA. */
bool image_hook(tinygltf::Image *img, const int idx, std::string *, std::string *, int, int,
                const unsigned char *bytes, int size, void *user)
{
    LoadCtx *ctx = static_cast<LoadCtx *>(user);
    if (!ctx->budget_error.empty()) { /* the load fails after tinygltf returns */
        img->as_is = true;
        return true;
    }
    if (idx >= 0 && size_t(idx) < ctx->image_skip.size() && ctx->image_skip[size_t(idx)])
        return true;
    const std::string label = "image " + num(idx) + (img->name.empty() ? "" : " (\"" + img->name + "\")");
    if (size >= 4 && std::memcmp(bytes, kExrMagic, 4) == 0) {
        img->as_is = true;
        ctx->doc->warning(label + ": OpenEXR data is not decoded (kept as is)");
        return true;
    }
    int w = 0, h = 0, comp = 0;
    /* the header's dimensions against the budget before decoding: the decode
     * holds stb's RGBA pixels and their copy (2 x w x h x 4 bytes); also when
     * images are not decoded (skip_images: the validator), so that both
     * refuse the same files */
    if (image_size(bytes, size, &w, &h) && w > 0 && h > 0) {
        const uint64_t need = bn_budget_image_bytes(uint64_t(w), uint64_t(h), 4, 2);
        try {
            ctx->doc->take(need, ctx->doc->name + ": /images/" + num(idx), "decoded RGBA8 pixels and their copy");
        } catch (const Fail &f) {
            ctx->budget_error = f.msg;
            img->as_is = true;
            return true;
        }
    }
    if (ctx->skip_images) {
        img->as_is = true;
        return true;
    }
    w = h = comp = 0;
    unsigned char *px = stbi_load_from_memory(bytes, size, &w, &h, &comp, 4);
    if (!px || w < 1 || h < 1) {
        if (px)
            stbi_image_free(px);
        const char *why = stbi_failure_reason();
        img->as_is = true;
        ctx->doc->warning(label + ": cannot decode (" + (why ? why : "unknown format") + "); kept undecoded");
        return true;
    }
    size_t n;
    if (!bn_size_mul(size_t(w), size_t(h), &n) || !bn_size_mul(n, 4, &n)) {
        stbi_image_free(px);
        ctx->doc->warning(label + ": image too large; kept undecoded");
        return true;
    }
    try {
        img->image.assign(px, px + n);
    } catch (...) {
        stbi_image_free(px);
        throw;
    }
    stbi_image_free(px);
    img->width = w;
    img->height = h;
    img->component = 4;
    img->bits = 8;
    img->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    return true;
}

} // namespace

void hand_resources(tinygltf::TinyGLTF *loader, LoadCtx *ctx)
{
    tinygltf::FsCallbacks fs;
    fs.FileExists = &fs_exists;
    fs.ExpandFilePath = &fs_expand;
    fs.ReadWholeFile = &fs_read;
    fs.WriteWholeFile = &fs_write;
    fs.user_data = ctx;
    loader->SetFsCallbacks(fs);
    loader->SetImageLoader(&image_hook, ctx);
}

void add_resource(LoadCtx *ctx, const std::string &token, const std::string &uri, std::vector<unsigned char> &&bytes)
{
    ctx->res[token].bytes = std::move(bytes);
    ctx->token_uri.emplace_back(token, uri.size() > 80 ? uri.substr(0, 77) + "..." : uri);
}

std::string untoken(std::string s, const LoadCtx &ctx)
{
    for (const auto &tu : ctx.token_uri) {
        size_t pos = 0;
        while ((pos = s.find(tu.first, pos)) != std::string::npos) {
            s.replace(pos, tu.first.size(), tu.second);
            pos += tu.second.size();
        }
    }
    return s;
}

} // namespace bn_gltf_internal
