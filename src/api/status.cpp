#include "api/status.hpp"

namespace lpm {

lpm_status to_status(Errc code) noexcept {
    switch (code) {  // no default: -Wswitch names a code added without its status
        case Errc::null_argument: return LPM_ERROR_NULL_ARGUMENT;
        case Errc::invalid_value: return LPM_ERROR_INVALID_VALUE;
        case Errc::unknown_name: return LPM_ERROR_UNKNOWN_NAME;
        case Errc::parse: return LPM_ERROR_PARSE;
        case Errc::missing_parameter: return LPM_ERROR_MISSING_PARAMETER;
        case Errc::incompatible: return LPM_ERROR_INCOMPATIBLE;
        case Errc::unstable: return LPM_ERROR_UNSTABLE;
        case Errc::size_mismatch: return LPM_ERROR_SIZE_MISMATCH;
        case Errc::outside_lattice: return LPM_ERROR_OUTSIDE_LATTICE;
        case Errc::numerical: return LPM_ERROR_NUMERICAL;
        case Errc::io: return LPM_ERROR_IO;
        case Errc::out_of_memory: return LPM_ERROR_OUT_OF_MEMORY;
        case Errc::corrupt: return LPM_ERROR_CORRUPT;
        case Errc::version: return LPM_ERROR_VERSION;
        case Errc::unsupported: return LPM_ERROR_UNSUPPORTED;
        case Errc::internal: return LPM_ERROR_INTERNAL;
    }
    return LPM_ERROR_INTERNAL;
}

}  // namespace lpm
