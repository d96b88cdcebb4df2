// Errors inside the library: exceptions that carry the library's own error code. Nothing below
// the C boundary knows the C API's status values; src/api/status.cpp maps each code to one
// lpm_status, and the boundary (src/api/capi.cpp) is the only place that catches.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace lpm {

// What went wrong, as the library sees it. Each code has exactly one lpm_status (api/status.cpp).
enum class Errc {
    null_argument,      // a required pointer is NULL
    invalid_value,      // a value out of its range, non-finite, or not allowed here
    unknown_name,       // a parameter, field or scalar name the library does not know
    parse,              // text that does not read as the value it should be
    missing_parameter,  // a required scene parameter was never set
    incompatible,       // parameters that cannot go together
    unstable,           // a step that the chosen integrator cannot take stably
    size_mismatch,      // an array or buffer of the wrong length
    outside_lattice,    // a particle outside the lattice or in a solid cell
    numerical,          // a non-finite or unrepresentable value arose (the step was rolled back)
    io,                 // a file could not be read or written
    out_of_memory,      // an allocation or a memory bound failed
    corrupt,            // a checkpoint that is damaged or holds impossible values
    version,            // a checkpoint of another format version or byte order
    unsupported,        // a valid request this build does not implement
    internal,           // a bug: should never happen
};

class Error : public std::runtime_error {
public:
    Error(Errc code, const std::string& message) : std::runtime_error(message), code_(code) {}
    Errc code() const noexcept { return code_; }

private:
    Errc code_;
};

// fail(Errc::invalid_value, "time.dt must be > 0, got ", dt): message from parts.
template <class... Parts>
[[noreturn]] void fail(Errc code, const Parts&... parts) {
    std::ostringstream text;
    text.precision(17);
    (text << ... << parts);
    throw Error(code, text.str());
}

}  // namespace lpm
