// What OpenEXR alone needs for a conversion's I/O: read IN and write OUT's pixels to TARGET
// as the converter writes them (scanline, the same channels, pixel type and compression),
// on a thread pool of THREADS. Pixels for OUT are read first and not timed, so the two timed
// stages are exactly the converter's read and write. Prints "read_s write_s" on stdout.
//
//   envmap_exr_io_reference IN OUT TARGET THREADS
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfThreading.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

struct Pixels {
    Imf::Header header;
    std::vector<char> data;
    Imf::FrameBuffer frame;
};

// Reads every channel of `path` in its own pixel type into one interleaved buffer.
Pixels readAll(const char* path) {
    Imf::InputFile in(path, Imf::globalThreadCount());
    Pixels p{in.header(), {}, {}};
    const Imath::Box2i dw = in.header().dataWindow();
    const long w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    std::size_t px = 0;
    for (auto c = in.header().channels().begin(); c != in.header().channels().end(); ++c)
        px += c.channel().type == Imf::HALF ? 2 : 4;
    p.data.resize(px * std::size_t(w) * std::size_t(h));
    std::size_t offset = 0;
    for (auto c = in.header().channels().begin(); c != in.header().channels().end(); ++c) {
        char* base = p.data.data() + offset - (long(dw.min.x) + long(dw.min.y) * w) * long(px);
        p.frame.insert(c.name(), Imf::Slice(c.channel().type, base, px, px * std::size_t(w)));
        offset += c.channel().type == Imf::HALF ? 2 : 4;
    }
    in.setFrameBuffer(p.frame);
    in.readPixels(dw.min.y, dw.max.y);
    return p;
}

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: %s IN OUT TARGET THREADS\n", argv[0]);
        return 2;
    }
    try {
        Imf::setGlobalThreadCount(std::atoi(argv[4]));
        const Pixels out = readAll(argv[2]);  // not timed: the pixels to write
        auto t0 = std::chrono::steady_clock::now();
        const Pixels in = readAll(argv[1]);
        const double read = since(t0);
        Imf::Header header(out.header.dataWindow(), out.header.displayWindow());
        header.channels() = out.header.channels();
        header.compression() = out.header.compression();
        header.zipCompressionLevel() = out.header.zipCompressionLevel();
        t0 = std::chrono::steady_clock::now();
        {
            Imf::OutputFile file(argv[3], header, Imf::globalThreadCount());
            file.setFrameBuffer(out.frame);
            const Imath::Box2i dw = header.dataWindow();
            file.writePixels(dw.max.y - dw.min.y + 1);
        }
        const double write = since(t0);
        std::printf("%.6f %.6f\n", read, write);
        return in.data.empty() ? 1 : 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
}
