// The C boundary's shared machinery (capi.cpp, distributed_hook.cpp): every entry point runs
// its body in guarded(), so that no exception crosses the C interface; each failure becomes a
// status and a thread-local message for lpm_last_error().
#pragma once

#include "api/handles.hpp"
#include "api/status.hpp"
#include "base/error.hpp"
#include "engine/transport.hpp"
#include "lpm/lpm.h"

#include <cstddef>
#include <memory>
#include <new>
#include <string>

namespace lpm::api {

extern thread_local std::string last_error_message;

// Keeps the message of a failure for lpm_last_error(); never throws (if even this allocation
// fails, the previous message stays).
inline void remember(const char* function, const char* kind, const char* what) noexcept {
    try {
        last_error_message = std::string(function) + ": " + kind + what;
    } catch (...) {
    }
}

template <class Body>
lpm_status guarded(const char* function, Body&& body) noexcept {
    try {
        body();
        return LPM_OK;
    } catch (const lpm::Error& error) {
        remember(function, "", error.what());
        return lpm::to_status(error.code());
    } catch (const std::bad_alloc&) {
        remember(function, "", "out of memory");
        return LPM_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception& error) {
        remember(function, "internal error: ", error.what());
        return LPM_ERROR_INTERNAL;
    } catch (...) {
        remember(function, "internal error", "");
        return LPM_ERROR_INTERNAL;
    }
}

inline void require(const void* pointer, const char* what) {
    if (!pointer) lpm::fail(lpm::Errc::null_argument, what, " is NULL");
}

// Argument checks of a call that is collective on a distributed lattice: a failure on one rank
// is every rank's (with the same status and message), so no rank goes on into the collective
// part alone.
template <class Checks>
void checked_everywhere(const lpm_sim* sim, Checks&& checks) {
    std::unique_ptr<lpm::Error> local;
    try {
        checks();
    } catch (...) {
        local = lpm::current_failure();
    }
    if (sim->impl->distributed()) sim->impl->agree(local.get());
    else if (local) throw lpm::Error(*local);
}

inline void require_cells(const lpm_sim* sim, std::size_t ncells) {
    const long cells = sim->impl->cell_count();
    if (ncells != static_cast<std::size_t>(cells))
        lpm::fail(lpm::Errc::size_mismatch, "ncells = ", ncells, " but the lattice has ", cells, " cells");
}

}  // namespace lpm::api
