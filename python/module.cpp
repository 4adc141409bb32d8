// The Python module `envmap` (docs/python.md): the public API of libenvmap through pybind11.
//
//   maps      envmap.EnvMap owns a C++ EnvMap; its pixels are one float32 NumPy array shaped
//             (faces, height, width, channels) over the map's own storage (buffer protocol and
//             EnvMap.pixels), so nothing is copied on the way out, and a map passed back in is
//             the same C++ object. EnvMap.from_array copies an array in once (envmap::Image
//             owns its pixels and cannot borrow memory).
//   options   keyword arguments named after the CLI's options, enums as strings parsed by
//             parseModeOrThrow (envmap/modes.h), so names and aliases equal the CLI's.
//   errors    envmap::Error becomes envmap.Error (attribute `kind`: "usage", "input", ...) or
//             its subclass for the kind; a progress callback returning False raises
//             envmap.CancelledError (an OutputError, as the library reports a cancel).
//   threads   long calls release the GIL; the progress callback takes it back to run, and
//             checks for signals (Ctrl-C cancels the work and raises KeyboardInterrupt).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/eval.h>
#include <pybind11/stl.h>

#include <envmap/analyze.h>
#include <envmap/bake.h>
#include <envmap/convention.h>
#include <envmap/convert.h>
#include <envmap/envmap.h>
#include <envmap/error.h>
#include <envmap/features.h>
#include <envmap/formats.h>
#include <envmap/gpu.h>
#include <envmap/io.h>
#include <envmap/modes.h>
#include <envmap/preview.h>
#include <envmap/scene.h>

#include <array>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace py = pybind11;
using namespace py::literals;

namespace envmap::python {

namespace {

// ---------------------------------------------------------------------------------------------
// Errors

constexpr std::array<std::pair<Error::Kind, const char*>, 6> kKinds{{
    {Error::Kind::Usage, "usage"},
    {Error::Kind::Input, "input"},
    {Error::Kind::Output, "output"},
    {Error::Kind::Unsupported, "unsupported"},
    {Error::Kind::Numeric, "numeric"},
    {Error::Kind::Internal, "internal"},
}};

const char* kindName(Error::Kind k) {
    for (const auto& [kind, name] : kKinds)
        if (kind == k) return name;
    return "internal";
}

// The Python classes, defined in Python at import (so that they are ordinary exceptions with
// an __init__ taking (message, kind)). Held for the life of the process: the translator may
// run until the interpreter shuts down.
constexpr const char* kErrorClasses = R"(
class Error(Exception):
    """An error of libenvmap: `kind` is "usage", "input", "output", "unsupported", "numeric"
    or "internal" (the CLI's exit codes 2, 3, 4, 5, 6 and 1); str(e) is the library's message,
    naming the file and the problem."""
    def __init__(self, message, kind="internal"):
        super().__init__(message)
        self.kind = kind
        self.message = message

class UsageError(Error, ValueError):
    """An invalid argument or option (bad size, unknown format name, ...)."""

class InputError(Error):
    """An input file is missing, unreadable, corrupt or of the wrong shape."""

class OutputError(Error):
    """An output could not be written (an existing file is left untouched), or work was cancelled."""

class UnsupportedError(Error):
    """A valid request this build or machine cannot serve (no GL context, no Embree)."""

class NumericError(Error):
    """The NaN/Inf policy "error" tripped, or a result is not representable."""

class InternalError(Error):
    """A bug: an invariant of the library failed."""

class CancelledError(OutputError):
    """The progress callback returned False."""
)";

PyObject* gErrorClass[kKinds.size()] = {};
PyObject* gCancelledClass = nullptr;

[[noreturn]] void raise(PyObject* cls, const std::string& message, const char* kind) {
    py::object e = py::reinterpret_borrow<py::object>(cls)(message, kind);
    PyErr_SetObject(cls, e.ptr());
    throw py::error_already_set();
}

void translate(std::exception_ptr p) {
    try {
        if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
        std::size_t i = 0;
        while (i + 1 < kKinds.size() && kKinds[i].first != e.kind()) ++i;
        py::object inst = py::reinterpret_borrow<py::object>(gErrorClass[i])(e.what(), kindName(e.kind()));
        PyErr_SetObject(gErrorClass[i], inst.ptr());
    }
}

// ---------------------------------------------------------------------------------------------
// Progress and the GIL

// The library's progress callback (a fraction done; false cancels), bridged to an optional
// Python callable. The library may call it from any of its threads: each call takes the GIL.
// A callable returning None continues; otherwise its truth value decides. An exception from
// the callable (or a pending signal, e.g. Ctrl-C) cancels the work and is raised afterwards.
class Progress {
public:
    explicit Progress(py::object callback) : callback_(std::move(callback)) {
        if (!callback_.is_none() && !PyCallable_Check(callback_.ptr()))
            throw Error(Error::Kind::Usage, "progress must be callable (fraction) -> bool or None");
    }

    std::function<bool(double)> function() {
        return [this](double fraction) { return call(fraction); };
    }

    // Runs `work` without the GIL. A cancel the callback asked for becomes CancelledError,
    // an exception it raised is raised again (also when the work had already finished);
    // other errors pass.
    template <class F> auto run(F&& work) -> decltype(work()) {
        try {
            auto result = [&] {
                py::gil_scoped_release release;
                return work();
            }();
            if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
            return result;
        } catch (const Error&) {
            rethrowCallbackOutcome();
            throw;
        }
    }

private:
    bool call(double fraction) {
        py::gil_scoped_acquire gil;
        if (error_ || cancelled_) return false;
        try {
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
            if (callback_.is_none()) return true;
            py::object r = callback_(fraction);
            if (!r.is_none() && !PyObject_IsTrue(r.ptr())) cancelled_ = true;
            if (PyErr_Occurred()) throw py::error_already_set();
        } catch (...) {
            error_ = std::current_exception();
            return false;
        }
        return !cancelled_;
    }

    void rethrowCallbackOutcome() {
        if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
        if (cancelled_) raise(gCancelledClass, "cancelled by the progress callback", "output");
    }

    py::object callback_;
    std::exception_ptr error_;  // touched only with the GIL held
    bool cancelled_ = false;
};

// Runs work without the GIL and without a progress callback.
template <class F> auto released(F&& work) -> decltype(work()) {
    py::gil_scoped_release release;
    return work();
}

// ---------------------------------------------------------------------------------------------
// Argument conversions

template <class E> E mode(const std::string& s, const char* option) { return parseModeOrThrow<E>(s, option); }
template <class E> std::string name(E e) { return std::string(modeName(e)); }

std::optional<Grid> optionalGrid(const std::optional<std::string>& s, const char* option) {
    if (!s || *s == "auto") return std::nullopt;
    return mode<Grid>(*s, option);
}

// rotate=(yaw, pitch, roll) in degrees or matrix=(9 numbers row-major, or 3x3), as the CLI's
// --rotate and --matrix (docs/conventions.md, "Rotation").
Mat3d rotationFrom(const std::optional<std::vector<double>>& rotate, const py::object& matrix) {
    if (rotate && !matrix.is_none()) throw Error(Error::Kind::Usage, "rotate and matrix cannot be combined");
    if (rotate) {
        if (rotate->size() != 3) throw Error(Error::Kind::Usage, "rotate: expected (yaw, pitch, roll) in degrees");
        for (double x : *rotate)
            if (!std::isfinite(x)) throw Error(Error::Kind::Usage, "rotate: angles must be finite");
        return rotationFromYawPitchRoll((*rotate)[0], (*rotate)[1], (*rotate)[2]);
    }
    if (matrix.is_none()) return Mat3d(1.0);
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(matrix);
    if (!a || a.size() != 9)
        throw Error(Error::Kind::Usage, "matrix: expected 9 numbers, row-major (or a 3x3 array)");
    Mat3d m;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[c][r] = a.data()[r * 3 + c];
    const Mat3d e = glm::transpose(m) * m - Mat3d(1.0);
    double err = 0;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) err = std::max(err, std::abs(e[c][r]));
    // A rotation or a reflection (determinant -1, as the CLI's --matrix): the conversion
    // reads out(d) = in(M^T d), which needs M^T = M^-1 only.
    if (!(err < 1e-6)) throw Error(Error::Kind::Usage, "matrix is not orthonormal (a rotation or a reflection: M^T M = I)");
    return m;
}

int nonNegativeThreads(int threads) {
    if (threads < 0) throw Error(Error::Kind::Usage, "threads must be 0 (all cores) or positive");
    return threads;
}

// ---------------------------------------------------------------------------------------------
// Arrays over library memory

using MapPtr = std::shared_ptr<EnvMap>;

// The map's pixels as (faces, height, width, channels), sharing memory with the map; `base`
// (the Python EnvMap) is kept alive by the array.
py::array pixelsOf(EnvMap& m, py::handle base) {
    const py::ssize_t f = m.faceCount(), h = m.faceHeight(), w = m.faceWidth(), c = m.channels();
    const py::ssize_t s = sizeof(float);
    return py::array(py::dtype::of<float>(), {f, h, w, c}, {h * w * c * s, w * c * s, c * s, s},
                     m.storage().data(), base);
}

// An Image moved to the heap and handed to NumPy as (height, width, channels): no copy; the
// capsule frees the image with the last array that views it.
py::array imageToArray(Image&& image) {
    auto* owned = new Image(std::move(image));
    py::capsule free(owned, [](void* p) { delete static_cast<Image*>(p); });
    const py::ssize_t h = owned->height(), w = owned->width(), c = owned->channels(), s = sizeof(float);
    return py::array(py::dtype::of<float>(), {h, w, c}, {w * c * s, c * s, s}, owned->data(), free);
}

// The one copy on the way in: a float32 array (faces, h, w, c), or (h, w, c) for the one-face
// formats, into a new map whose --size is the face width.
MapPtr fromArray(const py::array& input, const std::string& format, const std::string& grid,
                 const std::string& layout) {
    const Format f = mode<Format>(format, "format");
    const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(input);
    if (!a) throw Error(Error::Kind::Usage, "from_array: expected an array of numbers");
    const int faces = faceCount(f);
    std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
    if (shape.size() == 3 && faces == 1) shape.insert(shape.begin(), 1);
    auto shapeText = [&] {
        std::string t = "(";
        for (py::ssize_t i = 0; i < a.ndim(); ++i) t += (i ? ", " : "") + std::to_string(a.shape(i));
        return t + ")";
    };
    if (shape.size() != 4 || shape[0] != faces)
        throw Error(Error::Kind::Usage, "from_array: a " + std::string(toString(f)) + " map is an array (" +
                                            std::to_string(faces) + ", height, width, channels), got " + shapeText());
    if (shape[3] < 1 || shape[3] > 4)
        throw Error(Error::Kind::Usage, "from_array: 1 to 4 channels, got " + shapeText());
    if (shape[2] <= 0 || shape[2] > (py::ssize_t(1) << 30))
        throw Error(Error::Kind::Usage, "from_array: bad face width in " + shapeText());
    const int size = int(shape[2]);
    const FaceDims d = faceDims(f, size);  // Error(Usage) for a width the format refuses
    if (d.width != shape[2] || d.height != shape[1])
        throw Error(Error::Kind::Usage, "from_array: a " + std::string(toString(f)) + " face of width " +
                                            std::to_string(size) + " is " + std::to_string(d.width) + " x " +
                                            std::to_string(d.height) + " (width x height), got " + shapeText());
    auto m = std::make_shared<EnvMap>(f, size, int(shape[3]), mode<Grid>(grid, "grid"));
    m->setLayout(mode<Layout>(layout, "layout"));
    std::memcpy(m->storage().data(), a.data(), std::size_t(a.size()) * sizeof(float));
    return m;
}

py::dict fileInfoDict(const FileInfo& fi) {
    py::dict d;
    d["path"] = fi.path;
    d["file_format"] = fi.fileFormat;
    d["width"] = fi.width;
    d["height"] = fi.height;
    d["channels"] = fi.channels;
    d["pixel_type"] = fi.pixelType;
    d["colorspace"] = fi.colorspace;
    d["exr_envmap"] = fi.exrEnvmap;
    d["format"] = fi.taggedFormat ? py::object(py::str(name(*fi.taggedFormat))) : py::object(py::none());
    d["layout"] = fi.taggedLayout ? py::object(py::str(name(*fi.taggedLayout))) : py::object(py::none());
    d["grid"] = fi.taggedGrid ? py::object(py::str(name(*fi.taggedGrid))) : py::object(py::none());
    d["convention"] = fi.taggedConvention ? py::object(py::str(name(*fi.taggedConvention))) : py::object(py::none());
    d["warnings"] = fi.warnings;
    // How each was decided: option, tag, envmap-attribute, file-name, aspect-ratio or default
    // (for info(), what the header says; for read(..., with_info=True), the map's own).
    d["decided"] = py::dict("format"_a = name(fi.decided.format), "layout"_a = name(fi.decided.layout),
                            "grid"_a = name(fi.decided.grid), "convention"_a = name(fi.decided.convention),
                            "face_naming"_a = fi.faceNaming ? py::object(py::str(name(*fi.faceNaming))) : py::object(py::none()));
    return d;
}

py::dict histogramDict(const Histogram& h) {
    return py::dict("lo"_a = h.lo, "hi"_a = h.hi, "log_scale"_a = h.logScale,
                    "counts"_a = py::array_t<double>(py::ssize_t(h.counts.size()), h.counts.data()));
}

py::dict statsDict(const SamplingStats& s) {
    py::dict d;
    d["format"] = name(s.format);
    d["grid"] = name(s.grid);
    d["size"] = s.size;
    d["face_width"] = s.faceWidth;
    d["face_height"] = s.faceHeight;
    d["faces"] = s.faces;
    d["texels"] = s.texels;
    d["used_texels"] = s.usedTexels;
    d["inside_texels"] = s.insideTexels;
    d["partial_texels"] = s.partialTexels;
    d["total_solid_angle"] = s.totalSolidAngle;
    d["min_solid_angle"] = s.minSolidAngle;
    d["max_solid_angle"] = s.maxSolidAngle;
    d["mean_solid_angle"] = s.meanSolidAngle;
    d["ratio_max_min"] = s.ratioMaxMin;
    d["cv"] = s.cv;
    d["unused_fraction"] = s.unusedFraction;
    d["anisotropy_max"] = s.anisotropyMax;
    d["anisotropy_median"] = s.anisotropyMedian;
    d["anisotropy_max_in_texel"] = s.anisotropyMaxInTexel;
    d["max_angular_size"] = s.maxAngularSize;
    d["max_angular_size_inside"] = s.maxAngularSizeInside;
    d["ideal_angular_size"] = s.idealAngularSize;
    d["effective_texels_solid_angle"] = s.effectiveTexelsSolidAngle;
    d["efficiency_solid_angle"] = s.efficiencySolidAngle;
    d["effective_texels_angular"] = s.effectiveTexelsAngular;
    d["efficiency_angular"] = s.efficiencyAngular;
    if (!s.solidAngleHistogram.counts.empty()) d["solid_angle_histogram"] = histogramDict(s.solidAngleHistogram);
    if (!s.anisotropyHistogram.counts.empty()) d["anisotropy_histogram"] = histogramDict(s.anisotropyHistogram);
    return d;
}

Vec3d vec3(const std::vector<double>& v, const char* what) {
    if (v.size() != 3) throw Error(Error::Kind::Usage, std::string(what) + ": expected three numbers");
    for (double x : v)
        if (!std::isfinite(x)) throw Error(Error::Kind::Usage, std::string(what) + ": numbers must be finite");
    return Vec3d(v[0], v[1], v[2]);
}

// ---------------------------------------------------------------------------------------------
// The functions

py::object readMap(const std::string& path, const std::optional<std::string>& format, const std::string& layout,
                   const std::optional<std::string>& grid, const std::string& colorspace, int threads, bool withInfo,
                   const std::optional<std::string>& convention) {
    ReadOptions ro;
    if (format) ro.format = mode<Format>(*format, "format");
    if (convention) ro.convention = mode<Convention>(*convention, "convention");
    ro.layout = mode<Layout>(layout, "layout");
    ro.grid = optionalGrid(grid, "grid");
    ro.colorspace = colorspace;
    ro.threads = nonNegativeThreads(threads);
    FileInfo fi;
    MapPtr m = released([&] { return std::make_shared<EnvMap>(readEnvMap(path, ro, &fi)); });
    if (!withInfo) return py::cast(m);
    return py::make_tuple(m, fileInfoDict(fi));
}

py::dict writeMap(const EnvMap& map, const std::string& path, const std::string& layout, bool half,
                  const std::string& compression, const std::string& colorspace, int threads,
                  const std::optional<std::string>& faceNames) {
    WriteOptions wo;
    wo.layout = mode<Layout>(layout, "layout");
    // Unset: the names of the map's convention (its --convention's, as the CLI writes them).
    wo.faceNaming = faceNames ? mode<FaceNaming>(*faceNames, "face_names") : conventionFacts(map.convention()).faceNaming;
    wo.half = half;
    wo.compression = mode<ExrCompression>(compression, "compression");
    wo.colorspace = colorspace;
    wo.threads = nonNegativeThreads(threads);
    const WriteReport r = released([&] { return writeEnvMap(map, path, wo); });
    return py::dict("files"_a = r.files, "clamped_half"_a = r.clampedHalf, "clipped_ldr"_a = r.clampedLdr,
                    "alpha_dropped"_a = r.alphaDropped, "stale_temps_removed"_a = r.staleTempsRemoved,
                    "negative_zeroed"_a = r.negativeZeroed, "clamped_rgbe"_a = r.clampedRgbe,
                    "nonfinite_zeroed"_a = r.nonFiniteZeroed);
}

MapPtr convertMap(const EnvMap& src, const std::string& to, int size, const std::string& filter,
                  const std::string& outside, const std::string& nan, const std::string& device, int threads,
                  const std::optional<std::vector<double>>& rotate, const py::object& matrix,
                  const std::string& grid, const std::string& layout, const std::string& convention,
                  const py::object& progress) {
    if (src.empty()) throw Error(Error::Kind::Usage, "convert: the map is empty");
    ConvertOptions co;
    co.convention = mode<Convention>(convention, "convention");
    co.to = mode<Format>(to, "to");
    if (size < 0) throw Error(Error::Kind::Usage, "size must be positive (or 0: matched to the source)");
    co.size = size;
    co.filter = mode<Filter>(filter, "filter");
    co.outside = mode<Outside>(outside, "outside");
    co.nan = mode<NanPolicy>(nan, "nan");
    co.threads = nonNegativeThreads(threads);
    co.rotation = rotationFrom(rotate, matrix);
    co.grid = mode<Grid>(grid, "grid");
    const Layout l = mode<Layout>(layout, "layout");
    if (l != Layout::Auto && !layoutValidFor(co.to, l))
        throw Error(Error::Kind::Usage, "layout: " + std::string(toString(l)) + " does not suit a " +
                                            std::string(toString(co.to)) + " map");
    const Device dev = mode<Device>(device, "device");
    Progress p(progress);
    co.progress = p.function();
    auto dst = p.run([&] {
        const bool gpu = dev == Device::Gpu || (dev == Device::Auto && gpuAvailable());
        return std::make_shared<EnvMap>(gpu ? convertGpu(src, co) : convert(src, co));
    });
    dst->setLayout(l);
    return dst;
}

py::dict analyzeFormat(const std::string& format, int size, const std::string& grid, int threads, int bins) {
    AnalyzeOptions ao;
    ao.threads = nonNegativeThreads(threads);
    if (bins < 0) throw Error(Error::Kind::Usage, "bins must be 0 (no histograms) or positive");
    ao.histogramBins = bins;
    const Format f = mode<Format>(format, "format");
    const Grid g = mode<Grid>(grid, "grid");
    const SamplingStats s = released([&] { return analyzeSampling(f, size, g, ao); });
    return statsDict(s);
}

MapPtr samplingMapOf(const std::string& format, int size, const std::string& quantity, const std::string& grid,
                     int threads) {
    const Format f = mode<Format>(format, "format");
    const Grid g = mode<Grid>(grid, "grid");
    const SamplingQuantity q = mode<SamplingQuantity>(quantity, "quantity");
    nonNegativeThreads(threads);
    return released([&] { return std::make_shared<EnvMap>(samplingMap(f, size, g, q, threads)); });
}

double solidAngleOf(const std::string& format, int size, int face, int x, int y, const std::string& grid) {
    const Format f = mode<Format>(format, "format");
    const FaceDims d = faceDims(f, size);
    if (face < 0 || face >= faceCount(f) || x < 0 || y < 0 || x >= d.width || y >= d.height)
        throw Error(Error::Kind::Usage, "texel (" + std::to_string(face) + ", " + std::to_string(x) + ", " +
                                            std::to_string(y) + ") lies outside a " + std::string(toString(f)) +
                                            " map of size " + std::to_string(size));
    return texelSolidAngle(f, mode<Grid>(grid, "grid"), size, face, x, y);
}

MapPtr bakeScene(const std::string& scenePath, const std::optional<std::vector<double>>& at,
                 const std::optional<std::string>& probe, int size, const std::string& method, int spp, bool jitter,
                 std::uint32_t seed, bool shadows, double nearPlane, const std::optional<std::string>& background,
                 bool sceneBackground, bool textures, const std::string& grid, int threads,
                 const py::object& progress) {
    if (at && probe) throw Error(Error::Kind::Usage, "at and probe cannot be combined");
    BakeOptions bo;
    bo.method = mode<BakeMethod>(method, "method");
    bo.size = size;
    bo.spp = spp;
    bo.jitter = jitter;
    bo.seed = seed;
    bo.shadows = shadows;
    bo.nearPlane = nearPlane;
    bo.grid = mode<Grid>(grid, "grid");
    bo.threads = nonNegativeThreads(threads);
    SceneOptions so;
    if (background) so.background = *background;
    so.sceneBackground = sceneBackground;
    so.textures = textures;
    Progress p(progress);
    bo.progress = p.function();
    if (at) bo.position = vec3(*at, "at");
    return p.run([&] {
        const Scene scene = loadScene(scenePath, so);
        if (probe) bo.position = findNode(scene, *probe);
        return std::make_shared<EnvMap>(bake(scene, bo));
    });
}

py::array previewMap(const EnvMap& env, const py::object& size, const std::string& object,
                     const std::string& material, const std::vector<double>& baseColor, double roughness,
                     const std::vector<double>& camera, double fov, double exposure, const std::string& device,
                     bool skybox, int threads) {
    PreviewOptions o;
    if (py::isinstance<py::int_>(size)) o.width = o.height = size.cast<int>();
    else {
        const auto wh = size.cast<std::vector<int>>();
        if (wh.size() != 2) throw Error(Error::Kind::Usage, "size: expected N or (width, height)");
        o.width = wh[0];
        o.height = wh[1];
    }
    if (auto ob = parsePreviewObject(object)) o.object = *ob;
    else {
        o.object = PreviewObject::Mesh;  // a mesh file (.obj, .gltf, .glb), as the CLI's --object
        o.meshPath = object;
    }
    o.material = mode<PreviewMaterial>(material, "material");
    o.baseColor = vec3(baseColor, "base_color");
    o.roughness = roughness;
    const Vec3d c = vec3(camera, "camera");
    o.camera.yaw = c.x;
    o.camera.pitch = c.y;
    o.camera.distance = c.z;
    o.camera.fov = fov;
    o.skybox = skybox;
    o.threads = nonNegativeThreads(threads);
    const Device dev = mode<Device>(device, "device");
    Image img = released([&] {
        const bool gpu = dev == Device::Gpu || (dev == Device::Auto && gpuAvailable());
        Image r = renderPreview(env, o, gpu ? PreviewDevice::Gpu : PreviewDevice::Cpu);
        toneMap(r, exposure, ToneCurve::Clamp);  // as the CLI's .exr output: the exposure; negatives and NaN become 0
        return r;
    });
    return imageToArray(std::move(img));
}

// Docstrings that list the formats: the registry's names (formats.h), never a copy.
const std::string& formatDoc() {
    static const std::string doc = modeList<Format>() + ".";
    return doc;
}
const std::string& convertDoc() {
    static const std::string doc = std::string(R"(Resamples a map into another format, as `envmap convert`.

to: )") + modeList<Format>() + R"(. size: the output --size (0: matched to the source).
filter: nearest, bilinear, bicubic or area. outside: extend or zero (texels outside a disk).
nan: repair, keep or error (NumericError). device: cpu, gpu or auto. threads: 0 = all cores (the
output is identical for any count). rotate=(yaw, pitch, roll) in degrees or matrix (9 numbers
row-major, or 3x3) rotate the environment. grid: the output's texel grid (cell or node; the CLI
takes node for OpenEXR envmaps, see output_target). layout: stored on the result for write().
convention: the convention the result is stored in, as the CLI's --convention: )" + modeList<Convention>() +
                                          R"(; the source's is map.convention (docs/conventions.md).
progress: called with the fraction done from the library's threads (holding the GIL); returning
False cancels with CancelledError, an exception it raises cancels and is raised. The GIL is
released while converting.)";
    return doc;
}

}  // namespace

}  // namespace envmap::python

PYBIND11_MODULE(envmap, m) {
    using namespace envmap;
    using namespace envmap::python;

    m.doc() = "libenvmap: environment maps (cube, lat-long, sphere map, dual paraboloid) - read, write,\n"
              "convert, analyse, bake and preview. Pixels are float32 NumPy arrays shaped\n"
              "(faces, height, width, channels) over the library's own memory. See docs/python.md.";

    // Error classes, defined in Python inside the module's namespace.
    py::dict scope;
    scope["__name__"] = "envmap";
    py::exec(kErrorClasses, scope);
    for (std::size_t i = 0; i < kKinds.size(); ++i) {
        std::string cls = kKinds[i].second;
        cls[0] = char(cls[0] - 'a' + 'A');
        cls += "Error";
        py::object c = scope[cls.c_str()];
        m.attr(cls.c_str()) = c;
        gErrorClass[i] = c.inc_ref().ptr();  // kept for the translator, for the life of the process
    }
    m.attr("Error") = scope["Error"];
    m.attr("CancelledError") = scope["CancelledError"];
    gCancelledClass = py::object(scope["CancelledError"]).inc_ref().ptr();
    py::register_exception_translator(&translate);

    const BuildFeatures bf = buildFeatures();
    m.attr("__version__") = bf.version;

    py::class_<EnvMap, MapPtr>(m, "EnvMap", py::buffer_protocol(), R"(An environment map in memory.

Its pixels are one float32 array shaped (faces, height, width, channels), scene-linear, rows top
to bottom: a cube's six faces +X -X +Y -Y +Z -Z in OpenGL orientation, a paraboloid's front
(+Z) and back (-Z), one face otherwise (docs/conventions.md). numpy.asarray(map) and
map.pixels view that memory without a copy; writing to them changes the map.)")
        .def(py::init([](const std::string& format, int size, int channels, const std::string& grid) {
                 return std::make_shared<EnvMap>(mode<Format>(format, "format"), size, channels,
                                                 mode<Grid>(grid, "grid"));
             }),
             "format"_a, "size"_a, "channels"_a = 3, "grid"_a = "cell",
             "A zero-filled map of this format and --size (cube face edge, lat-long width, sphere edge, "
             "paraboloid half edge).")
        .def_static("from_array", &fromArray, "array"_a, "format"_a, "grid"_a = "cell", "layout"_a = "auto",
                    R"(A map holding a copy of `array` (the one copy on the way in: the library's images own
their pixels). `array` is (faces, height, width, channels), or (height, width, channels) for a
one-face format, with 1 to 4 channels; its width is the map's size and its height must be the
format's for that size (a lat-long map is twice as wide as high). Other dtypes are converted to
float32.)")
        .def_buffer([](EnvMap& e) {
            const py::ssize_t f = e.faceCount(), h = e.faceHeight(), w = e.faceWidth(), c = e.channels();
            const py::ssize_t s = sizeof(float);
            return py::buffer_info(e.storage().data(), s, py::format_descriptor<float>::format(), 4,
                                   {f, h, w, c}, {h * w * c * s, w * c * s, c * s, s});
        })
        .def_property_readonly(
            "pixels", [](py::object self) { return pixelsOf(self.cast<EnvMap&>(), self); },
            "The pixels as a float32 array (faces, height, width, channels) sharing the map's memory.")
        .def_property_readonly("format", [](const EnvMap& e) { return name(e.format()); },
                               formatDoc().c_str())
        .def_property(
            "grid", [](const EnvMap& e) { return name(e.grid()); },
            [](EnvMap& e, const std::string& g) { e.setGrid(mode<Grid>(g, "grid")); },
            "Texel grid: cell (OpenGL: texel edges on the face boundary) or node (OpenEXR's envmap).")
        .def_property(
            "layout", [](const EnvMap& e) { return name(e.layout()); },
            [](EnvMap& e, const std::string& l) { e.setLayout(mode<Layout>(l, "layout")); },
            "The layout the map was read with (auto if none); write() decides its own from the path.")
        .def_property(
            "convention", [](const EnvMap& e) { return name(e.convention()); },
            [](EnvMap& e, const std::string& c) { e.setConvention(mode<Convention>(c, "convention")); },
            "The convention its texels are stored in (opengl, three, unity, ...; docs/conventions.md): read() "
            "takes it from the convention keyword or the file's envmap:convention tag, convert() from its own "
            "convention keyword; setting it relabels the texels without moving them.")
        .def_property_readonly("size", &EnvMap::size, "The --size of the map.")
        .def_property_readonly("channels", &EnvMap::channels, "Channels per texel (1 to 4).")
        .def_property_readonly("faces", &EnvMap::faceCount, "Number of faces (cube 6, paraboloid 2, else 1).")
        .def_property_readonly("face_width", &EnvMap::faceWidth, "Width of a face in texels.")
        .def_property_readonly("face_height", &EnvMap::faceHeight, "Height of a face in texels.")
        .def_property_readonly(
            "shape",
            [](const EnvMap& e) { return py::make_tuple(e.faceCount(), e.faceHeight(), e.faceWidth(), e.channels()); },
            "(faces, height, width, channels).")
        .def(
            "copy", [](const EnvMap& e) { return std::make_shared<EnvMap>(e); }, "A deep copy.")
        .def(
            "texel_in_domain", [](const EnvMap& e, int face, int x, int y) { return e.texelInDomain(face, x, y); },
            "face"_a, "x"_a, "y"_a, "Whether texel (x, y) of `face` holds data (inside the disk of a sphere or paraboloid map).")
        .def("__repr__", [](const EnvMap& e) {
            return "<envmap.EnvMap " + name(e.format()) + " size " + std::to_string(e.size()) + ", " +
                   std::to_string(e.channels()) + " channels, " + name(e.grid()) + " grid>";
        });

    m.def("read", &readMap, "path"_a, py::kw_only(), "format"_a = py::none(), "layout"_a = "auto",
          "grid"_a = py::none(), "colorspace"_a = "", "threads"_a = 0, "with_info"_a = false,
          "convention"_a = py::none(),
          R"(Reads an environment map file (OpenEXR, KTX2, DDS, and through OpenImageIO HDR, PNG, JPEG, TIFF, ...).

A '%' in the path reads one file per face. The CLI's --from, --in-layout, --in-grid,
--in-colorspace and --in-convention are format, layout, grid, colorspace and convention here: each
forces what would otherwise come from the file's tags, the OpenEXR envmap attribute or the
aspect ratio. 8/16-bit files are decoded to scene-linear. Raises InputError for a missing or
malformed file. With with_info=True it returns (map, info): info() of the file, its "decided"
saying how the map's format, layout, grid and convention were decided (option, tag,
envmap-attribute, file-name, aspect-ratio or default).)");

    m.def("write", &writeMap, "map"_a, "path"_a, py::kw_only(), "layout"_a = "auto", "half"_a = false,
          "compression"_a = "zip", "colorspace"_a = "", "threads"_a = 0, "face_names"_a = py::none(),
          R"(Writes a map atomically (a temporary file, then rename), as `envmap convert` writes its output.

layout auto is output_target's choice for the map's format and grid (OpenEXR's cube for a
node-grid cube in .exr, hcross for other cube files, ...). half writes 16-bit EXR halves;
compression is an OpenEXR method (none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab);
colorspace the encoding of 8/16-bit outputs (default sRGB); face_names the names a '%' becomes
for one file per face: signed (+X..-Z), short (px..nz), long (posx..negz) or words (right left
top bottom front back; paraboloids keep front and back); unset, the naming of the map's
convention (short for three and filament, else signed). Returns a dict: files, clamped_half,
clipped_ldr, alpha_dropped, stale_temps_removed, negative_zeroed, clamped_rgbe,
nonfinite_zeroed. Raises OutputError if it cannot be written.)");

    m.def(
        "output_target",
        [](const std::string& format, const std::string& path, const std::string& layout,
           const std::optional<std::string>& grid, const std::string& convention) {
            const OutputTarget t = outputTarget(mode<Format>(format, "format"), path, mode<Layout>(layout, "layout"),
                                                optionalGrid(grid, "grid"), mode<Convention>(convention, "convention"));
            return py::make_tuple(name(t.layout), name(t.grid));
        },
        "format"_a, "path"_a, "layout"_a = "auto", "grid"_a = "auto", "convention"_a = "opengl",
        R"(The (layout, grid) that `envmap convert --to FORMAT ... PATH [--convention C]` gives its
output: convert with grid=that grid (and convention=C) and write with layout=that layout to get
the CLI's file.)");

    m.def("convert", &convertMap, "map"_a, py::kw_only(), "to"_a, "size"_a = 0, "filter"_a = "bilinear",
          "outside"_a = "extend", "nan"_a = "repair", "device"_a = "cpu", "threads"_a = 0,
          "rotate"_a = py::none(), "matrix"_a = py::none(), "grid"_a = "cell", "layout"_a = "auto",
          "convention"_a = "opengl", "progress"_a = py::none(),
          convertDoc().c_str());

    m.def("analyze", &analyzeFormat, "format"_a, "size"_a, py::kw_only(), "grid"_a = "cell", "threads"_a = 0,
          "bins"_a = 0,
          R"(Sampling statistics of a format at a --size, as `envmap analyze --format F --size N`: a dict
of texel counts, solid angles (steradians; total 4 pi), their extremes, ratio and coefficient of
variation, anisotropy, angular sizes (radians) and effective resolutions (analyze.h). bins > 0
adds solid_angle_histogram and anisotropy_histogram.)");

    m.def("sampling_map", &samplingMapOf, "format"_a, "size"_a, "quantity"_a = "solid_angle", py::kw_only(),
          "grid"_a = "cell", "threads"_a = 0,
          R"(A one-channel map of a per-texel quantity in the format's own faces: solid_angle
(steradians), anisotropy (at the texel centre, 0 outside the domain), anisotropy_worst,
angular_size (radians) or coverage (1 inside, 0.5 cut by the rim, 0 outside).)");

    m.def("texel_solid_angle", &solidAngleOf, "format"_a, "size"_a, "face"_a, "x"_a, "y"_a, py::kw_only(),
          "grid"_a = "cell", "The exact solid angle (steradians) of one texel of a map of this format and size.");

    m.def(
        "face_to_direction",
        [](const std::string& format, int face, double u, double v) {
            const Format f = mode<Format>(format, "format");
            if (face < 0 || face >= faceCount(f))
                throw Error(Error::Kind::Usage, "face " + std::to_string(face) + " of a " +
                                                    std::string(toString(f)) + " map");
            const Vec3d d = faceToDirection(f, face, u, v);
            return py::make_tuple(d.x, d.y, d.z);
        },
        "format"_a, "face"_a, "u"_a, "v"_a,
        "The unit direction of face coordinates (u, v) in [0, 1] (u right, v down; docs/conventions.md).");
    m.def(
        "direction_to_face",
        [](const std::string& format, double x, double y, double z) {
            const FaceUV<double> f = directionToFace(mode<Format>(format, "format"), Vec3d(x, y, z));
            return py::make_tuple(f.face, f.u, f.v);
        },
        "format"_a, "x"_a, "y"_a, "z"_a, "The (face, u, v) of a direction: the inverse of face_to_direction.");

    m.def("bake", &bakeScene, "scene"_a, py::kw_only(), "at"_a = py::none(), "probe"_a = py::none(),
          "size"_a = 256, "method"_a = "embree", "spp"_a = 1, "jitter"_a = false, "seed"_a = 0,
          "shadows"_a = false, "near"_a = 1e-3, "background"_a = py::none(), "scene_background"_a = true,
          "textures"_a = true, "grid"_a = "cell", "threads"_a = 0, "progress"_a = py::none(),
          R"(Bakes an RGB cube map at a point of a glTF or OBJ scene, as `envmap bake` (docs/baking.md).

at=(x, y, z) or probe (a named node) place the probe (default the origin). method: embree (CPU
rays) or raster (GPU). spp: samples per texel, a square. jitter, seed, shadows: Embree only.
near: the near plane. background: an environment map file for rays that miss (overrides the
scene's); scene_background=False ignores one named in the scene (--no-scene-background);
textures=False uses material factors only (--no-textures). progress as in convert().)");

    m.def("preview", &previewMap, "map"_a, py::kw_only(), "size"_a = 512, "object"_a = "sphere",
          "material"_a = "mirror", "base_color"_a = std::vector<double>{0.04, 0.04, 0.04}, "roughness"_a = 0.3,
          "camera"_a = std::vector<double>{0.0, 15.0, 3.0}, "fov"_a = 45.0, "exposure"_a = 0.0,
          "device"_a = "auto", "skybox"_a = true, "threads"_a = 0,
          R"(Renders a reflective object lit by the map, as `envmap preview` (docs/preview.md).

Returns linear RGB, float32 (height, width, 3), with the exposure (stops) applied and no tone
curve (what the CLI writes to .exr). size: N or (width, height). object: sphere, torus, teapot
or a mesh file. material: mirror, fresnel (base_color is F0), glossy (roughness), matcap or ggx (roughness;
the GGX chain computed from the map, the radiance alone).
camera=(yaw, pitch, distance) in degrees and object radii; fov vertical, degrees. device: gpu,
cpu or auto (gpu if a context can be made). skybox=False: black behind the object.)");

    m.def(
        "read_image",
        [](const std::string& path, const std::string& colorspace) {
            return imageToArray(released([&] { return readImage(path, colorspace); }));
        },
        "path"_a, py::kw_only(), "colorspace"_a = "",
        "Reads any image file as linear float32 (height, width, channels), without a copy out of the "
        "library: no layout or format is assumed (see read() for maps).");

    m.def(
        "info",
        [](const std::string& path) { return fileInfoDict(released([&] { return readFileInfo(path); })); },
        "path"_a,
        "A file's header, as a dict (no pixels read): file_format, width, height, channels, pixel_type, "
        "colorspace, exr_envmap, the tagged format, layout, grid and convention (None when untagged), and warnings: what "
        "reading the file takes that it does not say (the part of a multi-part OpenEXR file, a data window "
        "other than the display window, channels filled in or left out).");

    m.def(
        "features",
        []() {
            const BuildFeatures f = buildFeatures();
            return py::dict("version"_a = f.version, "ocio"_a = f.ocio, "gl"_a = f.gl, "embree"_a = f.embree,
                            "oiio_version"_a = f.oiioVersion);
        },
        "What this build carries, as `envmap --version` reports it: version, ocio, gl, embree (compiled in) "
        "and oiio_version (of the OpenImageIO module, or why it cannot be loaded).");
    m.def(
        "gpu_available", []() { return released([] { return gpuAvailable(); }); },
        "Whether a headless OpenGL 4.5 context can be made (made on the first call).");
    m.def(
        "default_size",
        [](const std::string& from, int size, const std::string& to) {
            return defaultSize(mode<Format>(from, "from"), size, mode<Format>(to, "to"));
        },
        "from_format"_a, "size"_a, "to"_a,
        "The output --size convert() takes for size=0: the one that keeps the angular resolution at "
        "the centre of the source's faces.");
    m.def(
        "face_dims",
        [](const std::string& format, int size) {
            const FaceDims d = faceDims(mode<Format>(format, "format"), size);
            return py::make_tuple(d.width, d.height);
        },
        "format"_a, "size"_a, "(width, height) of a face of a map of this format and --size.");
    m.def(
        "mode_names",
        [](const std::string& kind) -> std::vector<std::string> {
            auto list = [](auto e) {
                std::vector<std::string> r;
                for (const auto& n : modeNames(e))
                    if (modeName(n.value) == n.name) r.emplace_back(n.name);
                return r;
            };
            if (kind == "format") return list(Format{});
            if (kind == "layout") return list(Layout{});
            if (kind == "grid") return list(Grid{});
            if (kind == "filter") return list(Filter{});
            if (kind == "outside") return list(Outside{});
            if (kind == "nan") return list(NanPolicy{});
            if (kind == "device") return list(Device{});
            if (kind == "compression") return list(ExrCompression{});
            if (kind == "method") return list(BakeMethod{});
            if (kind == "material") return list(PreviewMaterial{});
            if (kind == "quantity") return list(SamplingQuantity{});
            if (kind == "convention") return list(Convention{});
            throw Error(Error::Kind::Usage, "mode_names: unknown option '" + kind +
                                                "'; expected format, layout, grid, filter, outside, nan, device, "
                                                "compression, method, material, quantity or convention");
        },
        "option"_a, "The canonical names an option accepts (aliases also parse), e.g. mode_names('filter').");
}
