// libenvmap_oiio.so: the library's OpenImageIO code (every file format but OpenEXR, and the
// text and figure drawing of plots and preview sheets), loaded on first use (src/oiio/api.h).
// It links OpenImageIO and nothing of the library; errors are returned, never thrown.
#include "oiio/api.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/oiioversion.h>

#include <memory>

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
    if (!out->open(path, spec)) return fail(WriteStage::Create);
    if (!out->write_image(r.type == PixelType::Uint8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT, r.pixels))
        return fail(WriteStage::Pixels);
    if (!out->close()) return fail(WriteStage::Finish);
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
