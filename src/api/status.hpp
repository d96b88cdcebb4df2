// The library's error codes as the C API's status values: the one place that knows both.
#pragma once

#include "base/error.hpp"
#include "lpm/lpm.h"

namespace lpm {

lpm_status to_status(Errc code) noexcept;

}  // namespace lpm
