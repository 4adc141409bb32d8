// Modes as data: every enum that the library or the CLI parses from text (format, layout,
// grid, filter, device, outside and NaN policies, bake method, preview object, material,
// tone curve) has one table of names, declared beside the enum as
//
//     constexpr std::span<const ModeName<E>> modeNames(E);   // found by argument-dependent lookup
//     constexpr std::string_view modeKind(E);                // "filter", for messages
//
// and one generic parse/name pair reads every table. Names compare case-insensitively with
// '-' and '_' ignored ("Lat-Long" is "latlong"). The first name listed for a value is its
// canonical name (what toString gives); later ones are aliases.
#pragma once

#include "envmap/error.h"

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace envmap {

template <class E> struct ModeName {
    std::string_view name;
    E value;
};

namespace detail {

// Case-insensitive comparison that skips '-' and '_'.
constexpr bool modeNameEquals(std::string_view a, std::string_view b) {
    auto skip = [](char c) { return c == '-' || c == '_'; };
    auto low = [](char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; };
    std::size_t i = 0, j = 0;
    for (;;) {
        while (i < a.size() && skip(a[i])) ++i;
        while (j < b.size() && skip(b[j])) ++j;
        if (i == a.size() || j == b.size()) return i == a.size() && j == b.size();
        if (low(a[i]) != low(b[j])) return false;
        ++i, ++j;
    }
}

}  // namespace detail

template <class E> constexpr std::optional<E> parseMode(std::string_view s) {
    for (const ModeName<E>& m : modeNames(E{}))
        if (detail::modeNameEquals(s, m.name)) return m.value;
    return std::nullopt;
}

// The canonical name of a value ("?" for a value outside the table).
template <class E> constexpr std::string_view modeName(E e) {
    for (const ModeName<E>& m : modeNames(E{}))
        if (m.value == e) return m.name;
    return "?";
}

// The canonical names, in table order.
template <class E> std::vector<std::string_view> canonicalModeNames() {
    std::vector<std::string_view> names;
    for (const ModeName<E>& m : modeNames(E{}))
        if (modeName(m.value) == m.name) names.push_back(m.name);
    return names;
}

// "a, b, c or d": the canonical names, in table order.
template <class E> std::string modeList() {
    const std::vector<std::string_view> names = canonicalModeNames<E>();
    std::string r;
    for (std::size_t i = 0; i < names.size(); ++i)
        r += std::string(i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i]);
    return r;
}

// "a|b|c|d": the canonical names, in table order (for help texts).
template <class E> std::string modeChoices() {
    std::string r;
    for (std::string_view n : canonicalModeNames<E>()) {
        if (!r.empty()) r += '|';
        r += n;
    }
    return r;
}

// parseMode, or Error(Usage) "CONTEXT: unknown KIND 'S'; expected a, b or c".
template <class E> E parseModeOrThrow(std::string_view s, std::string_view context = {}) {
    if (auto e = parseMode<E>(s)) return *e;
    std::string msg = context.empty() ? std::string() : std::string(context) + ": ";
    msg += "unknown " + std::string(modeKind(E{})) + " '" + std::string(s) + "'; expected " + modeList<E>();
    throw Error(Error::Kind::Usage, msg);
}

}  // namespace envmap
