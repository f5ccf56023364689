/* gltf_common.cpp: the helpers of gltf_doc.hpp that several parts of the
 * glTF shim use (JSON pointers, paths, whole-file reads, data: URIs,
 * component sizes). */
#include <sys/stat.h>
#include <sys/types.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "bn/bn_fs.h"
#include "bn/bn_uri.h"
#include "gltf_doc.hpp"

namespace bn_gltf_internal {

std::string ptr_token(const std::string &k)
{
    std::string o;
    for (char c : k) {
        if (c == '~')
            o += "~0";
        else if (c == '/')
            o += "~1";
        else
            o += c;
    }
    return o;
}

std::string path_dirname(const std::string &p)
{
    std::vector<char> buf(p.size() + 2);
    bn_path_dirname(p.c_str(), buf.data(), buf.size());
    return std::string(buf.data());
}

bool file_id(const std::string &path, FileId *id)
{
    struct stat st;
    if (stat(path.c_str(), &st) != 0)
        return false;
    id->dev = st.st_dev;
    id->ino = st.st_ino;
    return true;
}

void read_file(const std::string &path, size_t max, std::vector<unsigned char> *out, FileId *id,
               const std::string &what, const char *folder, bool allow_outside)
{
    bn_input_file f;
    bn_error e;
    bn_error_clear(&e);
    /* the size limit is applied below, with the 2 GiB message */
    const bn_result r = bn_input_open(path.c_str(), folder, allow_outside ? 1 : 0, 0, &f, &e);
    if (r != BN_OK)
        fail(r, what + ": " + e.msg);
    struct Closer {
        bn_input_file *f;
        ~Closer() { bn_input_close(f); }
    } closer{&f};
    if (id) {
        id->dev = static_cast<dev_t>(f.dev);
        id->ino = static_cast<ino_t>(f.ino);
    }
    const unsigned long long sz = f.size;
    if (sz > max) {
        if (sz > kHardMaxBytes)
            fail(BN_ERR_UNSUPPORTED, what + ": " + path + " is " + std::to_string(sz) +
                                         " bytes; files of 2 GiB and more are not supported (tinygltf sizes are 32-bit)");
        fail(BN_ERR_INVALID, what + ": " + path + " is " + std::to_string(sz) + " bytes, over the limit of " +
                                 num(max));
    }
    out->resize(static_cast<size_t>(sz));
    if (sz && bn_input_read(&f, path.c_str(), out->data(), &e) != BN_OK)
        fail(BN_ERR_IO, what + ": " + e.msg);
}

std::vector<unsigned char> data_uri_bytes(const std::string &uri, size_t max, std::string *mime,
                                          const std::string &where)
{
    uint8_t *dd = nullptr;
    size_t dl = 0;
    char dmime[128];
    bn_error e;
    bn_error_clear(&e);
    const bn_result r =
        bn_data_uri_decode(uri.c_str(), max, mime ? dmime : nullptr, mime ? sizeof dmime : 0, &dd, &dl, &e);
    if (r != BN_OK)
        fail(r, where + "/uri: " + e.msg);
    std::unique_ptr<uint8_t, void (*)(void *)> hold(dd, std::free);
    std::vector<unsigned char> bytes(dd, dd + dl);
    if (mime)
        *mime = dmime;
    return bytes;
}

int component_size(int ct)
{
    switch (ct) {
    case BN_GLTF_BYTE:
    case BN_GLTF_UNSIGNED_BYTE: return 1;
    case BN_GLTF_SHORT:
    case BN_GLTF_UNSIGNED_SHORT: return 2;
    case BN_GLTF_UNSIGNED_INT:
    case BN_GLTF_FLOAT: return 4;
    default: return 0;
    }
}

int type_components(int type)
{
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
    }
}

} // namespace bn_gltf_internal
