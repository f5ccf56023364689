// exr_fixture.cpp: test fixtures through OpenEXR's C++ API (exr_fixture.h).
#include "exr_fixture.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>
#include <half.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <vector>

namespace {

const char *const codec_names[EXR_FIXTURE_CODECS] = {"NONE", "RLE",  "ZIPS", "ZIP",  "PIZ",
                                                     "PXR24", "B44", "B44A", "DWAA", "DWAB"};

void set_msg(char *msg, size_t cap, const char *text)
{
    if (msg && cap)
        std::snprintf(msg, cap, "%s", text);
}

} // namespace

extern "C" const char *exr_fixture_codec_name(int comp)
{
    return comp >= 0 && comp < EXR_FIXTURE_CODECS ? codec_names[comp] : nullptr;
}

extern "C" int exr_fixture_codec_by_name(const char *name)
{
    for (int c = 0; name && c < EXR_FIXTURE_CODECS; c++)
        if (std::strcmp(name, codec_names[c]) == 0)
            return c;
    return -1;
}

extern "C" float exr_fixture_to_half(float v) { return static_cast<float>(half(v)); }

extern "C" unsigned exr_fixture_half_bits(float v) { return half(v).bits(); }

extern "C" int exr_fixture_write(const char *path, int comp, int half_type, int tiled, int ox, int oy, int width,
                                 int height, const float *rgb, char *msg, size_t msg_cap)
{
    if (!path || !rgb || comp < 0 || comp >= EXR_FIXTURE_CODECS || width < 1 || height < 1) {
        set_msg(msg, msg_cap, "bad arguments");
        return -1;
    }
    try {
        Imath::Box2i dw(Imath::V2i(ox, oy), Imath::V2i(ox + width - 1, oy + height - 1));
        Imf::Header h(dw, dw, 1.0f, Imath::V2f(0, 0), 1.0f, Imf::INCREASING_Y, static_cast<Imf::Compression>(comp));
        // OutputFile does not convert: a HALF channel needs a half buffer.
        const Imf::PixelType t = half_type ? Imf::HALF : Imf::FLOAT;
        const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height) * 3;
        std::vector<half> hv(half_type ? n : 0);
        for (size_t i = 0; i < hv.size(); i++)
            hv[i] = half(rgb[i]);
        static const char *const names[3] = {"R", "G", "B"};
        Imf::FrameBuffer fb;
        const size_t es = half_type ? sizeof(half) : sizeof(float);
        const size_t xs = 3 * es, ys = xs * static_cast<size_t>(width);
        for (int c = 0; c < 3; c++) {
            h.channels().insert(names[c], Imf::Channel(t));
            const void *base =
                half_type ? static_cast<const void *>(hv.data() + c) : static_cast<const void *>(rgb + c);
            fb.insert(names[c], Imf::Slice::Make(t, base, dw, xs, ys));
        }
        if (tiled) {
            h.setTileDescription(Imf::TileDescription(32, 32, Imf::ONE_LEVEL));
            Imf::TiledOutputFile out(path, h, 0);
            out.setFrameBuffer(fb);
            out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
        } else {
            Imf::OutputFile out(path, h, 0);
            out.setFrameBuffer(fb);
            out.writePixels(height);
        }
        return 0;
    } catch (const std::exception &e) {
        set_msg(msg, msg_cap, e.what());
    } catch (...) {
        set_msg(msg, msg_cap, "unknown exception");
    }
    return -1;
}

extern "C" int exr_fixture_read(const char *path, int *width, int *height, float **rgb, char *msg, size_t msg_cap)
{
    *rgb = nullptr;
    try {
        Imf::InputFile in(path, 0);
        const Imath::Box2i dw = in.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        const size_t npx = static_cast<size_t>(w) * static_cast<size_t>(h);
        float *px = static_cast<float *>(std::calloc(npx, 3 * sizeof(float)));
        if (!px) {
            set_msg(msg, msg_cap, "out of memory");
            return -1;
        }
        static const char *const names[3] = {"R", "G", "B"};
        Imf::FrameBuffer fb;
        const size_t xs = 3 * sizeof(float), ys = xs * static_cast<size_t>(w);
        for (int c = 0; c < 3; c++)
            fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, px + c, dw, xs, ys));
        in.setFrameBuffer(fb);
        try {
            in.readPixels(dw.min.y, dw.max.y);
        } catch (...) {
            std::free(px);
            throw;
        }
        *width = w;
        *height = h;
        *rgb = px;
        return 0;
    } catch (const std::exception &e) {
        set_msg(msg, msg_cap, e.what());
    } catch (...) {
        set_msg(msg, msg_cap, "unknown exception");
    }
    return -1;
}
