// libenvmap_oiio.so: the library's OpenImageIO code (every file format but OpenEXR, and the
// text and figure drawing of plots and preview sheets), loaded on first use (src/oiio/api.h).
// It links OpenImageIO and nothing of the library; errors are returned, never thrown.
#include "oiio/api.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/oiioversion.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <sys/stat.h>
#include <unistd.h>

namespace envmap::oiio {

namespace {

namespace IBA = OIIO::ImageBufAlgo;

const char* version() { return OIIO_VERSION_STRING; }

bool read(const std::string& path, Header& h, const Allocate& allocate, bool& opened, std::string& error) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // keep PNG/TIFF alpha as stored
    auto in = OIIO::ImageInput::open(path, &config);
    opened = bool(in);
    if (!in) {
        error = OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    h.fileFormat = in->format_name();
    h.width = spec.width;
    h.height = spec.height;
    h.depth = spec.depth;
    h.deep = spec.deep;
    for (int c = 0; c < spec.nchannels; ++c)
        h.channelNames.push_back(c < int(spec.channelnames.size()) ? spec.channelnames[std::size_t(c)] : "");
    h.pixelType = spec.format.c_str();
    h.bitsPerSample = spec.get_int_attribute("oiio:BitsPerSample", 0);
    const auto b = spec.format.basetype;
    h.integer = b != OIIO::TypeDesc::FLOAT && b != OIIO::TypeDesc::HALF && b != OIIO::TypeDesc::DOUBLE;
    for (const OIIO::ParamValue& p : spec.extra_attribs)
        if (p.type() == OIIO::TypeDesc::STRING) h.strings.emplace_back(p.name().string(), p.get_string());
    int channels = 0;
    float* data = allocate(h, channels);
    if (!data) return true;
    const bool ok = in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, data);
    if (!ok || in->has_error()) {
        error = in->geterror();
        return false;
    }
    in->close();
    return true;
}

// Writes to a descriptor the library opened, every byte or the first error. It reports every
// write as complete to the codec: libjpeg's default error handler calls exit() on a short
// write, and OpenImageIO's PNG writer ignores the count. The error is read back after close().
class FdOutput final : public OIIO::Filesystem::IOProxy {
public:
    FdOutput(const std::string& name, int fd) : IOProxy(name, Write), fd_(fd) {}
    const char* proxytype() const override { return "envmap-fd"; }
    size_t write(const void* buf, size_t size) override {
        const size_t n = pwrite(buf, size, m_pos);
        m_pos += int64_t(n);
        return n;
    }
    size_t pwrite(const void* buf, size_t size, int64_t offset) override {
        const char* p = static_cast<const char*>(buf);
        size_t done = 0;
        while (done < size && !errno_) {
            const ssize_t n = ::pwrite(fd_, p + done, size - done, off_t(offset) + off_t(done));
            if (n > 0) done += size_t(n);
            else if (n < 0 && errno == EINTR) continue;
            else errno_ = n < 0 ? errno : ENOSPC;  // 0 bytes written for a non-empty request
        }
        return size;
    }
    size_t read(void* buf, size_t size) override {
        const size_t n = pread(buf, size, m_pos);
        m_pos += int64_t(n);
        return n;
    }
    size_t pread(void* buf, size_t size, int64_t offset) override {
        const ssize_t n = ::pread(fd_, buf, size, off_t(offset));
        return n > 0 ? size_t(n) : 0;
    }
    size_t size() const override {
        struct stat st {};
        return ::fstat(fd_, &st) == 0 ? size_t(st.st_size) : 0;
    }
    int error() const { return errno_; }

private:
    int fd_;
    int errno_ = 0;
};

std::string writerFormat(const std::string& path, std::string& error) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        error = OIIO::geterror();
        return "";
    }
    return out->format_name();
}

WriteStage write(const std::string& path, const WriteRequest& r, std::string& error) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        error = OIIO::geterror();
        return WriteStage::Create;
    }
    const OIIO::TypeDesc type = r.type == PixelType::Half    ? OIIO::TypeDesc::HALF
                                : r.type == PixelType::Float ? OIIO::TypeDesc::FLOAT
                                                             : OIIO::TypeDesc::UINT8;
    OIIO::ImageSpec spec(r.width, r.height, r.channels, type);
    for (const auto& [k, v] : r.attributes) spec.attribute(k, v);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    auto fail = [&](WriteStage stage) {
        error = out->geterror();
        return stage;
    };
    std::unique_ptr<FdOutput> proxy;
    if (r.fd >= 0 && out->supports("ioproxy")) {
        proxy = std::make_unique<FdOutput>(r.name, r.fd);
        if (!out->set_ioproxy(proxy.get())) proxy.reset();
    }
    if (proxy) {  // open() takes the proxy from the spec as well (ioproxy_retrieve_from_config)
        OIIO::Filesystem::IOProxy* p = proxy.get();
        spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &p);
    }
    if (r.wroteFd) *r.wroteFd = bool(proxy);
    if (!out->open(proxy ? r.name : path, spec)) return fail(WriteStage::Create);
    if (!out->write_image(r.type == PixelType::Uint8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT, r.pixels))
        return fail(WriteStage::Pixels);
    if (!out->close()) return fail(WriteStage::Finish);
    if (proxy && proxy->error()) {
        error = std::strerror(proxy->error());
        return WriteStage::Finish;
    }
    return WriteStage::Done;
}

OIIO::ImageBuf wrap(float* rgb, int w, int h) { return OIIO::ImageBuf(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT), rgb); }

TextBox textSize(const std::string& text, int size, const std::string& font) {
    const OIIO::ROI r = IBA::text_size(text, size, font);
    return {r.xbegin, r.xend, r.ybegin, r.yend, r.defined()};
}

void renderText(float* rgb, int w, int h, int x, int y, const std::string& text, int size, const std::string& font,
                const float* colour) {
    OIIO::ImageBuf buf = wrap(rgb, w, h);
    IBA::render_text(buf, x, y, text, size, font, {colour[0], colour[1], colour[2]});  // a failure only loses the label
}

void renderBox(float* rgb, int w, int h, int x0, int y0, int x1, int y1, const float* colour, bool fill) {
    OIIO::ImageBuf buf = wrap(rgb, w, h);
    IBA::render_box(buf, x0, y0, x1, y1, {colour[0], colour[1], colour[2]}, fill);
}

void renderLine(float* rgb, int w, int h, int x0, int y0, int x1, int y1, const float* colour) {
    OIIO::ImageBuf buf = wrap(rgb, w, h);
    IBA::render_line(buf, x0, y0, x1, y1, {colour[0], colour[1], colour[2]});
}

const Api kApi{kAbi, version, read, writerFormat, write, textSize, renderText, renderBox, renderLine};

}  // namespace

}  // namespace envmap::oiio

extern "C" __attribute__((visibility("default"))) const envmap::oiio::Api* envmap_oiio_api() {
    return &envmap::oiio::kApi;
}
