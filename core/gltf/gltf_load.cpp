/* gltf_load.cpp: the load (see gltf_doc.hpp, load pipeline) and its C API:
 * bn_gltf_load, bn_gltf_load_memory, bn_gltf_free, bn_gltf_get_view. */
#include <algorithm>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "gltf_doc.hpp"
#include "gltf_load.hpp"

namespace bn_gltf_internal {

namespace {

std::vector<std::string> split_lines(const std::string &s)
{
    std::vector<std::string> out;
    std::string cur;
    std::istringstream is(s);
    while (std::getline(is, cur))
        if (!cur.empty())
            out.push_back(cur);
    return out;
}

struct Options {
    bool allow_outside = false, skip_images = false, allow_unsupported_required = false, skip_bounds = false;
    size_t max_file = kHardMaxBytes, max_data = BN_DATA_URI_MAX;
    uint64_t max_memory = BN_MAX_MEMORY_DEFAULT;
    void (*warn)(void *, const char *) = nullptr;
    void *warn_user = nullptr;
};

Options options_of(const bn_gltf_load_options *o)
{
    Options r;
    if (!o)
        return r;
    r.allow_outside = o->allow_outside_uris != 0;
    r.skip_images = o->skip_images != 0;
    r.allow_unsupported_required = o->allow_unsupported_required != 0;
    r.skip_bounds = o->skip_bounds_check != 0;
    if (o->max_file_bytes)
        r.max_file = std::min(o->max_file_bytes, kHardMaxBytes);
    if (o->max_data_uri_bytes)
        r.max_data = std::min(o->max_data_uri_bytes, kHardMaxBytes);
    r.max_memory = bn_budget_limit(o->max_memory);
    r.warn = o->warn;
    r.warn_user = o->warn_user;
    return r;
}

/* extensionsRequired: each entry must be DECODED, or FALLBACK_ONLY with a
 * core source on every texture that uses it (bn_gltf_extension_support). */
void check_required_extensions(const bn_gltf_doc *doc)
{
    const tinygltf::Model &m = doc->model;
    for (size_t i = 0; i < m.extensionsRequired.size(); i++) {
        const std::string &name = m.extensionsRequired[i];
        const bn_gltf_ext_support s = bn_gltf_extension_support(name.c_str());
        bool ok = s == BN_GLTF_EXT_DECODED;
        if (s == BN_GLTF_EXT_FALLBACK_ONLY) {
            ok = true;
            for (const bn_gltf_texture &t : doc->v_textures)
                if (name == t.image_extension && t.source < 0)
                    ok = false;
        }
        if (!ok)
            fail(BN_ERR_UNSUPPORTED, doc->name + ": extension " + name +
                                         " is required by the asset and burnish cannot honour it (/extensionsRequired/" +
                                         num(i) + ")");
    }
}

std::unique_ptr<bn_gltf_doc> load_impl(const uint8_t *data, size_t size, const std::string &name,
                                       const std::string &base_dir, bool base_dir_given, const Options &o,
                                       const FileId *source)
{
    std::unique_ptr<bn_gltf_doc> doc(new bn_gltf_doc());
    doc->name = name;
    doc->base_dir = base_dir;
    doc->allow_outside_uris = o.allow_outside;
    doc->max_file_bytes = o.max_file;
    doc->max_data_uri_bytes = o.max_data;
    doc->max_memory = o.max_memory;
    doc->warn = o.warn;
    doc->warn_user = o.warn_user;
    if (source)
        doc->inputs.push_back(*source);
    if (size > o.max_file)
        fail(size > kHardMaxBytes ? BN_ERR_UNSUPPORTED : BN_ERR_INVALID,
             name + ": " + num(size) + " bytes, over the limit of " + num(o.max_file));
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    doc->is_binary = glb;

    LoadCtx ctx;
    ctx.doc = doc.get();
    ctx.skip_images = o.skip_images;
    Prepared P = prepare(data, size, glb, doc.get(), base_dir_given, o.skip_images, &ctx, &doc->inputs,
                         &doc->image_path, &doc->image_missing);
    doc->json_buffer_views = P.n_views;
    doc->view_meshopt = P.view_meshopt;

    tinygltf::TinyGLTF loader;
    loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
    hand_resources(&loader, &ctx);
    std::string terr, twarn;
    const bool ok = loader.LoadASCIIFromString(&doc->model, &terr, &twarn, P.text.data(),
                                               static_cast<unsigned int>(P.text.size()), "",
                                               tinygltf::REQUIRE_VERSION);
    for (const std::string &w : split_lines(untoken(twarn, ctx)))
        doc->warning(w);
    if (!ctx.budget_error.empty())
        fail(BN_ERR_INVALID, ctx.budget_error);
    if (!ok) {
        std::string msg;
        for (const std::string &l : split_lines(untoken(terr, ctx)))
            msg += (msg.empty() ? "" : "; ") + l;
        fail(BN_ERR_PARSE, name + ": " + (msg.empty() ? "tinygltf could not load the document" : msg));
    }
    for (const std::string &w : split_lines(untoken(terr, ctx)))
        doc->warning(w);

    tinygltf::Model &m = doc->model;
    if (m.buffers.size() < P.n_buffers || m.images.size() != P.n_images || m.bufferViews.size() < P.n_views)
        fail(BN_ERR_INTERNAL, name + ": tinygltf returned an unexpected document");
    for (size_t i = 0; i < P.n_buffers; i++)
        m.buffers[i].uri = P.buffer_uri[i];
    for (size_t i = 0; i < P.n_images; i++) {
        tinygltf::Image &im = m.images[i];
        im.uri = P.image_uri[i];
        if (!P.image_mime[i].empty())
            im.mimeType = P.image_mime[i];
        else if (!P.image_data_mime[i].empty())
            im.mimeType = P.image_data_mime[i];
    }
    finish_draco(doc.get());
    check_references(doc.get());
    build_views(doc.get());
    check_placed_meshes(doc.get());
    check_geometry(doc.get());
    if (!o.skip_bounds) {
        bn_error e;
        if (bn_gltf_check_bounds(doc.get(), &e) != BN_OK)
            fail(e.code, e.msg);
    }
    if (!o.allow_unsupported_required)
        check_required_extensions(doc.get());
    return doc;
}

} // namespace

} // namespace bn_gltf_internal

using namespace bn_gltf_internal;

extern "C" bn_result bn_gltf_load(const char *path, const bn_gltf_load_options *opt, bn_gltf_doc **out,
                                  bn_error *err)
{
    if (out)
        *out = nullptr;
    if (!path || !out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_load: path and out are required");
    return guard(err, [&]() -> bn_result {
        const Options o = options_of(opt);
        std::vector<unsigned char> bytes;
        FileId id;
        read_file(path, o.max_file, &bytes, &id, "bn_gltf_load");
        std::unique_ptr<bn_gltf_doc> doc =
            load_impl(bytes.data(), bytes.size(), path, path_dirname(path), true, o, &id);
        bytes.clear();
        bytes.shrink_to_fit();
        *out = doc.release();
        return BN_OK;
    });
}

extern "C" bn_result bn_gltf_load_memory(const void *data, size_t size, const char *base_dir,
                                         const bn_gltf_load_options *opt, bn_gltf_doc **out, bn_error *err)
{
    if (out)
        *out = nullptr;
    if ((!data && size) || !out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_load_memory: data and out are required");
    return guard(err, [&]() -> bn_result {
        const Options o = options_of(opt);
        const bool given = base_dir && *base_dir;
        std::unique_ptr<bn_gltf_doc> doc =
            load_impl(static_cast<const uint8_t *>(data), size, "<memory>", given ? base_dir : "", given, o, nullptr);
        *out = doc.release();
        return BN_OK;
    });
}

extern "C" void bn_gltf_free(bn_gltf_doc *doc) { delete doc; }

extern "C" const bn_gltf_view *bn_gltf_get_view(const bn_gltf_doc *doc) { return doc ? &doc->view : nullptr; }
