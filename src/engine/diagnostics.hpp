// What a step reports per cell besides the lumps: the work done and the force on the fluid. A
// new per-cell diagnostic is one array here, filled in engine/cell_step.hpp and named in
// io/fields.cpp (docs/architecture.md, "adding a field").
#pragma once

#include "base/cell_array.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace lpm {

// Per-cell results of the last step, attributed to the cell where the lump started it.
template <int D>
struct StepDiagnostics {
    CellValues drag_work;       // [4.3], J
    CellValues collision_work;  // <= 0, J
    CellValues collision_count;  // N_c: colliding particles during the step
    std::array<CellValues, D> fluid_force;  // N, on the fluid, averaged over the step
    // J >= 0: how far |W_c| exceeds the kinetic energy the cell held before its collisions; kept
    // only under collision_work.accounting = estimate (else empty, and the field reads 0)
    CellValues collision_work_excess;
    // the cells whose entries may be nonzero (the sources of the step), ascending
    std::vector<long> written;

    void resize(long cells, bool with_excess) {
        const auto zeros = [](long n) { return CellValues(static_cast<std::size_t>(n)); };  // untouched pages
        drag_work = zeros(cells);
        collision_work = zeros(cells);
        collision_count = zeros(cells);
        for (auto& a : fluid_force) a = zeros(cells);
        collision_work_excess = zeros(with_excess ? cells : 0);
        written.clear();
    }
    bool has_excess() const { return !collision_work_excess.empty(); }
    // Every entry zero, in place (a rollback must not allocate).
    void clear_all() {
        const auto zero = [](CellValues& a) { std::fill(a.begin(), a.end(), 0.0); };
        zero(drag_work);
        zero(collision_work);
        zero(collision_count);
        for (auto& a : fluid_force) zero(a);
        zero(collision_work_excess);
        written.clear();
    }
    // Zero the entries of the listed cells (all the nonzero ones when the list is `written`).
    template <class Iterator>
    void clear(Iterator first, Iterator last) {
        for (; first != last; ++first) {
            const long c = *first;
            drag_work[c] = collision_work[c] = collision_count[c] = 0;
            for (auto& a : fluid_force) a[c] = 0;
            if (has_excess()) collision_work_excess[c] = 0;
        }
    }
    // Frees the arrays, every one zero again: only the `written` cells hold nonzero entries, so
    // they are cleared and the freed mappings kept unread (base/cell_array.hpp).
    void release_zeroed() noexcept {
        clear(written.begin(), written.end());
        free_zeroed(drag_work);
        free_zeroed(collision_work);
        free_zeroed(collision_count);
        for (auto& a : fluid_force) free_zeroed(a);
        free_zeroed(collision_work_excess);
        written.clear();
    }
    // The cells with any entry other than +0 (a -0.0 counts: get_field reads the listed cells and
    // gives +0 elsewhere, and a step's work can be -0.0).
    void rebuild_written() {
        written.clear();
        const auto set = [](double x) { return x != 0 || std::signbit(x); };
        for (long c = 0; c < static_cast<long>(drag_work.size()); ++c) {
            bool any = set(drag_work[c]) || set(collision_work[c]) || set(collision_count[c]);
            for (const auto& a : fluid_force) any = any || set(a[c]);
            any = any || (has_excess() && set(collision_work_excess[c]));
            if (any) written.push_back(c);
        }
    }
};

}  // namespace lpm
