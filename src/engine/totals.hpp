// The run's cumulative totals (the conservation audit, [MODEL §6]), what one source cell adds
// to them in one step, and the step's sums over cells: exact (base/exact_sum.hpp), so that
// they have the same bits for any thread count, rank count and tiling.
#pragma once

#include "base/exact_sum.hpp"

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

// What one source cell adds to the run's totals in one step.
template <int D>
struct CellTotals {
    double drag_work = 0;
    double collision_work = 0;
    std::array<std::array<double, 2>, D> out{};  // [axis][lower/upper]: particles that left
};

// What a step adds to the run's totals, summed exactly over its source cells.
template <int D>
struct StepSums {
    static constexpr int kSums = 2 + 2 * D;
    std::array<ExactSum, kSums> sum;  // drag work, collision work, then out [axis][end]

    void add(const CellTotals<D>& cell) {
        sum[0].add(cell.drag_work);
        sum[1].add(cell.collision_work);
        for (int a = 0; a < D; ++a)
            for (int e = 0; e < 2; ++e) sum[2 + 2 * a + e].add(cell.out[a][e]);
    }
    // A cell whose particles all stay in the lattice: its work alone (the same sums as add's).
    void add_work(double drag_work, double collision_work) {
        sum[0].add(drag_work);
        sum[1].add(collision_work);
    }
    // The same for the cells [0, n) of a batch at once, but those with skip[i] != 0 (no skip: none).
    void add_work(const double* drag_work, const double* collision_work, const double* skip, int n) {
        if (skip == nullptr) {
            sum[0].add_terms(drag_work, n);
            sum[1].add_terms(collision_work, n);
            return;
        }
        double drag[64], collision[64];
        for (int begin = 0; begin < n; begin += 64) {
            const int size = n - begin < 64 ? n - begin : 64;
            for (int i = 0; i < size; ++i) {  // (a skipped cell adds 0, which changes no sum)
                const bool kept = skip[begin + i] == 0;
                drag[i] = kept ? drag_work[begin + i] : 0.0;
                collision[i] = kept ? collision_work[begin + i] : 0.0;
            }
            sum[0].add_terms(drag, size);
            sum[1].add_terms(collision, size);
        }
    }
    void add(const StepSums& other) {
        for (int k = 0; k < kSums; ++k) sum[k].add(other.sum[k]);
    }
};

// The step's sums into the run's totals.
template <int D>
void accumulate(Totals& totals, const StepSums<D>& step) {
    totals.drag_work += step.sum[0].value();
    totals.collision_work += step.sum[1].value();
    for (int a = 0; a < D; ++a)
        for (int e = 0; e < 2; ++e) totals.particles_out[a][e] += step.sum[2 + 2 * a + e].value();
}

}  // namespace lpm
