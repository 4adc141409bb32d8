// The library's one error type. Policy (docs/architecture.md): libenvmap never prints and
// never exits; every failure is thrown as envmap::Error, whose message names the file (if
// any), the problem and what was expected. The CLI maps Error::Kind to its exit codes.
#pragma once

#include "envmap/export.h"

#include <cstddef>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>

namespace envmap {

class ENVMAP_API Error : public std::runtime_error {
public:
    enum class Kind {
        Usage,        // an argument or option is invalid (bad size, unknown format name, ...)
        Input,        // an input file is missing, unreadable, corrupt or of the wrong shape
        Output,       // an output could not be written
        Unsupported,  // a valid request this build or machine cannot serve (no GL, no Embree)
        Numeric,      // NaN/Inf policy "error" tripped, or a result is not representable
        Internal,     // a bug: an invariant of the library failed
    };
    Error(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
    Kind kind() const noexcept { return kind_; }

private:
    Kind kind_;
};

// A failed allocation whose size is known: a std::bad_alloc (callers that catch that still
// do), carrying the bytes asked for and what they were for ("a 12000x72000x3 float image"),
// so that a caller can say which request was too large (the CLI: the input or the options).
class ENVMAP_API OutOfMemory : public std::bad_alloc {
public:
    OutOfMemory(std::size_t bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}
    std::size_t bytes() const noexcept { return bytes_; }
    const std::string& purpose() const noexcept { return what_; }
    const char* what() const noexcept override { return "out of memory"; }

private:
    std::size_t bytes_;
    std::string what_;
};

}  // namespace envmap
