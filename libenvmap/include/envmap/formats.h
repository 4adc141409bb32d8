// The format registry: the one place where a runtime envmap::Format becomes the type that
// holds its facts (the `Mapping` struct of mapping/<format>.h).
//
//     visit(format, [&](auto m) { using M = decltype(m); ... M::toFace(d) ... });
//
// runs a generic lambda with that type, so per-format code is written once, as a template,
// and each instantiation keeps only its format's arithmetic. forEachFormat visits them all
// in registry order. A new format is one header in mapping/, one GLSL file in
// shaders/mapping/, its enumerator in Format and its Mapping in `Formats` below; nothing
// else in the library, the CLI or the tests switches on Format.
//
// What every Mapping provides (mapping/cube.h documents each member):
//   format, names, label, faces, disk, rowsAlike       identity and symmetry
//   seams, exrEnvmap                                   continuity rule, OpenEXR's name for it
//   dims(size), validSize(size), sizeRule              what --size means
//   toFace, toDirection, inDomain                      the mapping (float or double)
//   solidAngleDensity, texelDensity                    local measures (area filter)
//   texelSolidAngle, centreTexelAngle                  exact measures (analysis, bakers)
//   smallestLevel                                      the end of a mip chain
//   cubeEquivalent, sizeForCubeEquivalent              the default size rule
//   shapeLayouts, otherLayouts, detectedByShape,
//   defaultLayout(exr), faceNames, shapes              file layouts (layout.h)
// Formats with Seams::CubeEdges: extendedPoint (the texels beyond an edge). Optional:
// glCubeTexture (cube.h), Rows (directions of whole rows at once, see latlong.h), smoothPiece (for formats
// with kinks inside a face: which smooth piece (u, v) is in, see octahedral.h) and, for disk
// formats, anisotropyFromOneMinusRho2.
#pragma once

#include "envmap/error.h"
#include "envmap/mapping/cube.h"
#include "envmap/mapping/eac.h"
#include "envmap/mapping/latlong.h"
#include "envmap/mapping/octahedral.h"
#include "envmap/mapping/octahedral_equal_area.h"
#include "envmap/mapping/paraboloid.h"
#include "envmap/mapping/sphere.h"
#include "envmap/modes.h"

#include <array>
#include <span>
#include <string>
#include <vector>

namespace envmap {

template <class... M> struct FormatList {
    static constexpr std::size_t size = sizeof...(M);
};

// The registry, in Format's order.
using Formats = FormatList<cube::Mapping, latlong::Mapping, sphere::Mapping, paraboloid::Mapping,
                           octahedral_equal_area::Mapping, octahedral::Mapping, eac::Mapping>;

namespace detail {

template <class R, class F, class M, class... Rest> R visitFormat(Format f, F& fn) {
    if constexpr (sizeof...(Rest) == 0) {
        return fn(M{});
    } else {
        if (f == M::format) return fn(M{});
        return visitFormat<R, F, Rest...>(f, fn);
    }
}

template <class F, class... M> decltype(auto) visitIn(FormatList<M...>, Format f, F&& fn) {
    using R = std::common_type_t<decltype(fn(M{}))...>;
    return visitFormat<R, F, M...>(f, fn);
}

template <class F, class... M> void forEachIn(FormatList<M...>, F&& fn) { (fn(M{}), ...); }

template <class... M> constexpr bool inEnumOrder(FormatList<M...>) {
    int i = 0;
    return ((int(M::format) == i++) && ...);
}
static_assert(inEnumOrder(Formats{}), "Formats lists every Format in enum order");

template <class... M> constexpr auto formatNames(FormatList<M...>) {
    std::array<ModeName<Format>, (M::names.size() + ...)> r{};
    std::size_t i = 0;
    auto add = [&](auto m) {
        for (std::string_view n : decltype(m)::names) r[i++] = {n, decltype(m)::format};
    };
    (add(M{}), ...);
    return r;
}

inline constexpr auto kFormatNames = formatNames(Formats{});

}  // namespace detail

// Calls fn(M{}) with the Mapping of `f`; every call must return the same type (or void).
// A value outside the enum (only reachable through a cast) is treated as the last format.
template <class F> decltype(auto) visit(Format f, F&& fn) { return detail::visitIn(Formats{}, f, fn); }

template <class F> void forEachFormat(F&& fn) { detail::forEachIn(Formats{}, fn); }

constexpr std::span<const ModeName<Format>> modeNames(Format) { return detail::kFormatNames; }
constexpr std::string_view modeKind(Format) { return "format"; }

// Directions of the texel centres of whole rows of a face whose columns sit at u[0..n-1]:
// M::Rows where the format has a faster way (lat-long), else M::toDirection per texel.
template <class M> class GenericRows {
public:
    GenericRows() = default;
    GenericRows(const double* u, int n) { assign(u, n); }
    void assign(const double* u, int n) { u_.assign(u, u + n); }
    void directions(int face, double v, Vec3d* out) const {
        for (std::size_t i = 0; i < u_.size(); ++i) out[i] = M::toDirection(face, u_[i], v);
    }

private:
    std::vector<double> u_;
};

namespace detail {
template <class M> struct RowsSelect {
    using type = GenericRows<M>;
};
template <class M>
    requires requires { typename M::Rows; }
struct RowsSelect<M> {
    using type = typename M::Rows;
};
}  // namespace detail
template <class M> using RowsOf = typename detail::RowsSelect<M>::type;

// Facts of a format at run time (each one read from its Mapping).
inline int faceCount(Format f) {
    return visit(f, [](auto m) { return decltype(m)::faces; });
}
inline bool isDisk(Format f) {
    return visit(f, [](auto m) { return decltype(m)::disk; });
}
inline Seams seamsOf(Format f) {
    return visit(f, [](auto m) { return decltype(m)::seams; });
}
// Whether a GL cube texture samples the format's faces as they are (Mapping::glCubeTexture).
inline bool isGlCubeTexture(Format f) {
    return visit(f, [](auto m) {
        if constexpr (requires { decltype(m)::glCubeTexture; }) return decltype(m)::glCubeTexture;
        else return false;
    });
}
inline std::string_view exrEnvmapOf(Format f) {
    return visit(f, [](auto m) { return std::string_view(decltype(m)::exrEnvmap); });
}
// The format whose OpenEXR `envmap` attribute is `value` ("latlong", "cube"), if any.
inline std::optional<Format> formatOfExrEnvmap(std::string_view value) {
    std::optional<Format> r;
    forEachFormat([&](auto m) {
        if (!r && !value.empty() && value == decltype(m)::exrEnvmap) r = decltype(m)::format;
    });
    return r;
}
// dOmega / (du dv) of a face at (u, v) (0 outside a disk).
inline double solidAngleDensity(Format f, double u, double v) {
    return visit(f, [&](auto m) { return decltype(m)::solidAngleDensity(u, v); });
}
// Texels per radian of a w x h face at (u, v), along its densest and sparsest directions.
inline TexelDensity texelDensity(Format f, int w, int h, double u, double v) {
    return visit(f, [&](auto m) { return decltype(m)::texelDensity(w, h, u, v); });
}
// The name for plots and tables ("lat-long").
inline std::string formatLabel(Format f) {
    return visit(f, [](auto m) { return std::string(decltype(m)::label); });
}

// Every format, in registry order.
namespace detail {
template <class... M> constexpr std::array<Format, sizeof...(M)> formatsOf(FormatList<M...>) { return {M::format...}; }
}  // namespace detail
inline constexpr std::array<Format, Formats::size> kAllFormats = detail::formatsOf(Formats{});

}  // namespace envmap
