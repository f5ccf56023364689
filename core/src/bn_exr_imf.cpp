// bn_exr_imf.cpp: RGB images through OpenEXR's C++ API (Imf::InputFile), for
// what the OpenEXR 3.1.5 C core cannot decode (DWAA, DWAB; B44 with FLOAT
// channels: docs/ecosystem.md §6; bn_exr_imf.h). The
// caller (bn_exr.c) has already parsed the header with the C core, checked the
// sizes against its budget and allocated the output; this file only decodes.
// Every library call runs inside one try block: no exception crosses into C,
// and the library's message is handed back, never printed.
#include "bn_exr_imf.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <Iex.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <unistd.h>

namespace {

// The file's bytes, read from memory or with pread; every read is bounded by
// `size`, and a read past the end throws (the library's own convention).
class SrcStream final : public Imf::IStream {
  public:
    SrcStream(const char *name, const unsigned char *data, int fd, uint64_t size, int *io_errno)
        : Imf::IStream(name), data_(data), fd_(fd), size_(size), io_errno_(io_errno)
    {
    }

    bool read(char c[], int n) override
    {
        if (n < 0 || pos_ > size_ || static_cast<uint64_t>(n) > size_ - pos_)
            throw Iex::InputExc("unexpected end of file");
        if (data_) {
            std::memcpy(c, data_ + pos_, static_cast<size_t>(n));
        } else {
            size_t done = 0;
            while (done < static_cast<size_t>(n)) {
                ssize_t r = pread(fd_, c + done, static_cast<size_t>(n) - done, static_cast<off_t>(pos_ + done));
                if (r < 0 && errno == EINTR)
                    continue;
                if (r < 0) {
                    *io_errno_ = errno;
                    throw Iex::InputExc("read error");
                }
                if (r == 0)
                    throw Iex::InputExc("unexpected end of file");
                done += static_cast<size_t>(r);
            }
        }
        pos_ += static_cast<uint64_t>(n);
        return pos_ < size_;
    }

    uint64_t tellg() override { return pos_; }
    void seekg(uint64_t pos) override { pos_ = pos; }

  private:
    const unsigned char *data_;
    int fd_;
    uint64_t size_;
    uint64_t pos_ = 0;
    int *io_errno_;
};

void set_msg(char *msg, size_t cap, const char *text)
{
    if (msg && cap)
        std::snprintf(msg, cap, "%s", text && *text ? text : "unknown error");
}

} // namespace

extern "C" int bn_exr_imf_read_rgb(const unsigned char *data, int fd, size_t size, const char *name, int min_x,
                                   int min_y, int width, int height, float *rgb, int *io_errno, char *msg,
                                   size_t msg_cap)
{
    if (!rgb || width < 1 || height < 1 || !io_errno) {
        set_msg(msg, msg_cap, "bad arguments");
        return -1;
    }
    *io_errno = 0;
    try {
        SrcStream in(name ? name : "", data, fd, size, io_errno);
        // No worker threads: the decode runs on the calling thread, as the C
        // core path does.
        Imf::InputFile file(in, 0);
        const Imath::Box2i &dw = file.header().dataWindow();
        if (dw.min.x != min_x || dw.min.y != min_y || static_cast<int64_t>(dw.max.x) - dw.min.x + 1 != width ||
            static_cast<int64_t>(dw.max.y) - dw.min.y + 1 != height) {
            set_msg(msg, msg_cap, "the C++ library reads a different data window");
            return -1;
        }
        const Imf::ChannelList &cl = file.header().channels();
        static const char *const names[3] = {"R", "G", "B"};
        Imf::FrameBuffer fb;
        const size_t xs = 3 * sizeof(float), ys = xs * static_cast<size_t>(width);
        for (int c = 0; c < 3; c++) {
            const Imf::Channel *ch = cl.findChannel(names[c]);
            if (!ch || ch->xSampling != 1 || ch->ySampling != 1) {
                char m[64];
                std::snprintf(m, sizeof m, "channel %s is missing or subsampled", names[c]);
                set_msg(msg, msg_cap, m);
                return -1;
            }
            // Slice::Make places the data window's origin at rgb + c without
            // forming an out-of-range pointer for a window that does not
            // start at (0, 0).
            fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, rgb + c, dw, xs, ys));
        }
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        return 0;
    } catch (const std::exception &e) {
        set_msg(msg, msg_cap, e.what());
    } catch (...) {
        set_msg(msg, msg_cap, "unknown exception");
    }
    return -1;
}
