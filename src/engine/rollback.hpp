// The three state buffers that make every call all or nothing without copying the state:
// `now` is what the host sees, `next` the step being built, and `parked` holds the state at the
// start of a multi-step call, which the later steps of the call never write (they alternate
// between the other two). A failed step leaves `now` as it was; a failed multi-step call swaps
// the parked start back.
#pragma once

#include "engine/diagnostics.hpp"
#include "engine/lump_state.hpp"
#include "engine/totals.hpp"

#include <utility>

namespace lpm {

// What a failed call must restore.
template <int D>
struct SimulationState {
    LumpState<D> lumps;
    StepDiagnostics<D> diagnostics;
    Totals totals;
};

template <int D>
struct StateBuffers {
    SimulationState<D> now;
    LumpState<D> next;
    StepDiagnostics<D> next_diagnostics;
    SimulationState<D> parked;  // totals unused: the call keeps its starting totals itself

    void resize(long cells, int slots, bool with_normal, bool with_excess) {
        for (LumpState<D>* lumps : {&now.lumps, &next, &parked.lumps}) lumps->resize(cells, slots, with_normal);
        for (StepDiagnostics<D>* d : {&now.diagnostics, &next_diagnostics, &parked.diagnostics})
            d->resize(cells, with_excess);
    }
    // The step built in `next` becomes the state.
    void commit(const Totals& totals) {
        std::swap(now.lumps, next);
        std::swap(now.diagnostics, next_diagnostics);
        now.totals = totals;
    }
    // After the first step of a multi-step call, `next` holds the call's start: park it.
    void park_start() {
        std::swap(next, parked.lumps);
        std::swap(next_diagnostics, parked.diagnostics);
    }
    // A later step of the call failed: back to the parked start.
    void restore_start(const Totals& totals_at_start) {
        std::swap(now.lumps, parked.lumps);
        std::swap(now.diagnostics, parked.diagnostics);
        now.totals = totals_at_start;
    }
    // At the simulation's end: every buffer freed, its mappings kept without being read.
    void release_zeroed() noexcept {
        for (LumpState<D>* lumps : {&now.lumps, &next, &parked.lumps}) lumps->release_zeroed();
        for (StepDiagnostics<D>* d : {&now.diagnostics, &next_diagnostics, &parked.diagnostics}) d->release_zeroed();
    }
    // After a failed step: the step's buffers back to all zero (rare, so a full pass).
    void clear_next() {
        next.clear_all();
        next_diagnostics.clear_all();
    }
};

}  // namespace lpm
