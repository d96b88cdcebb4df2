// Errors inside the library are exceptions carrying a status; the C boundary (capi.cpp)
// converts each one into a status code and a thread-local message. Nothing else catches them.
#pragma once

#include "lpm/lpm.h"

#include <sstream>
#include <stdexcept>
#include <string>

namespace lpm {

class Error : public std::runtime_error {
public:
    Error(lpm_status status, const std::string& message)
        : std::runtime_error(message), status_(status) {}
    lpm_status status() const noexcept { return status_; }

private:
    lpm_status status_;
};

// fail(LPM_ERROR_INVALID_VALUE, "time.dt must be > 0, got ", dt): message from parts.
template <class... Parts>
[[noreturn]] void fail(lpm_status status, const Parts&... parts) {
    std::ostringstream text;
    text.precision(17);
    (text << ... << parts);
    throw Error(status, text.str());
}

}  // namespace lpm
