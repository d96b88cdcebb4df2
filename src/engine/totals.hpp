// The run's cumulative totals (the conservation audit, [MODEL §6]) and what one source cell, or
// one block of cells, adds to them in one step.
#pragma once

#include <array>

namespace lpm {

// Cumulative totals of the conservation audit [MODEL §6].
struct Totals {
    double time = 0;
    double steps = 0;
    double particles_added = 0;
    std::array<std::array<double, 2>, 3> particles_out{};  // [axis][lower/upper]
    double drag_work = 0;
    double collision_work = 0;

    double particles_out_total() const {
        double total = 0;
        for (const auto& axis : particles_out) total += axis[0] + axis[1];
        return total;
    }
};

// What one source cell adds to the run's totals in one step (and, summed, one block of cells).
template <int D>
struct CellTotals {
    double drag_work = 0;
    double collision_work = 0;
    std::array<std::array<double, 2>, D> out{};  // [axis][lower/upper]: particles that left

    void add(const CellTotals& cell) {
        drag_work += cell.drag_work;
        collision_work += cell.collision_work;
        for (int a = 0; a < D; ++a)
            for (int e = 0; e < 2; ++e) out[a][e] += cell.out[a][e];
    }
};

// A block's totals into the run's totals (in block order, whatever the thread count).
template <int D>
void accumulate(Totals& totals, const CellTotals<D>& block) {
    totals.drag_work += block.drag_work;
    totals.collision_work += block.collision_work;
    for (int a = 0; a < D; ++a)
        for (int e = 0; e < 2; ++e) totals.particles_out[a][e] += block.out[a][e];
}

}  // namespace lpm
