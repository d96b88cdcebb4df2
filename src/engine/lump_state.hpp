// The lumps of a lattice, as structure-of-arrays: every quantity is one contiguous array over
// cells (quasi-particle slot k of cell c at k*cells + c), so the loops over cells can later run
// unchanged on a GPU and a checkpoint is a list of arrays [MODEL §1].
#pragma once

#include "base/cell_array.hpp"
#include "base/vec.hpp"
#include "model/dispersion.hpp"
#include "model/recombination.hpp"

#include <algorithm>
#include <array>
#include <initializer_list>
#include <cstdint>
#include <vector>

namespace lpm {

template <int D>
struct LumpState {
    long cells = 0;
    int slots = 0;  // quasi-particle slots per cell

    CellValues count;                                   // N
    std::array<CellValues, D> offset;                   // ds [2.14]
    std::array<CellValues, D> mean_velocity;            // v-bar [2.12]
    std::array<CellValues, D> velocity;                 // V [2.13] (paper), v-bar (conservative)
    std::array<CellValues, kSymmetricEntries<D>> covariance;  // Sigma [2.15], packed
    CellValues fraction;                                // q_k
    std::array<CellValues, D> quasi_velocity;           // c_k
    // unit impact normal of [3.19] (zero: none); only for collision.normal = paper, else empty
    std::array<CellValues, D> impact_normal;
    // the cells with N > 0, ascending: the only cells a step visits (every other cell is all 0)
    std::vector<long> occupied;

    void resize(long cell_count, int slot_count, bool with_normal) {
        cells = cell_count;
        slots = slot_count;
        // fresh zero pages (base/cell_array.hpp): only the cells a step reaches are ever touched
        const auto zeros = [](std::size_t n) { return CellValues(n); };
        const std::size_t per_slot = static_cast<std::size_t>(cells) * static_cast<std::size_t>(slots);
        count = zeros(cells);
        for (auto& a : offset) a = zeros(cells);
        for (auto& a : mean_velocity) a = zeros(cells);
        for (auto& a : velocity) a = zeros(cells);
        for (auto& a : covariance) a = zeros(cells);
        fraction = zeros(per_slot);
        for (auto& a : quasi_velocity) a = zeros(per_slot);
        for (auto& a : impact_normal) a = zeros(with_normal ? cells : 0);
        occupied.clear();
    }
    // Every cell empty again, keeping the storage (after a failed step: rare, so a full pass).
    // In place: a rollback must not allocate (it runs where an allocation has just failed).
    void clear_all() {
        const auto zero = [](CellValues& a) { std::fill(a.begin(), a.end(), 0.0); };
        zero(count);
        for (auto* group : {&offset, &mean_velocity, &velocity, &quasi_velocity, &impact_normal})
            for (auto& a : *group) zero(a);
        for (auto& a : covariance) zero(a);
        zero(fraction);
        occupied.clear();
    }
    // Frees the arrays, every one zero again: the cells outside `occupied` hold zeros (the step
    // and binning keep that; a loaded checkpoint is made to, Simulation::restore), so clearing
    // the listed cells is enough, and the freed mappings are kept unread (base/cell_array.hpp).
    void release_zeroed() noexcept {
        const auto release = [this](CellValues& a, int slot_count) {
            for (int k = 0; k < slot_count; ++k)
                for (const long c : occupied) a[static_cast<std::size_t>(k) * cells + c] = 0;
            free_zeroed(a);
        };
        release(count, 1);
        for (auto* group : {&offset, &mean_velocity, &velocity, &impact_normal})
            for (auto& a : *group) release(a, a.empty() ? 0 : 1);
        for (auto& a : covariance) release(a, 1);
        release(fraction, slots);
        for (auto& a : quasi_velocity) release(a, slots);
        occupied.clear();
    }
    // Every cell that holds no particles (a count of +0 or -0) all zero, as the step leaves it.
    void clear_empty_cells() {
        for (long c = 0; c < cells; ++c)
            if (!(count[c] > 0)) clear_cell(c);
    }
    void rebuild_occupied() {
        occupied.clear();
        for (long c = 0; c < cells; ++c)
            if (count[c] > 0) occupied.push_back(c);
    }
    bool has_normal() const { return !impact_normal[0].empty(); }
    std::size_t slot(long cell, int k) const { return static_cast<std::size_t>(k) * cells + cell; }

    Vec<D> quasi(long cell, int k) const {
        Vec<D> c;
        for (int a = 0; a < D; ++a) c[a] = quasi_velocity[a][slot(cell, k)];
        return c;
    }
    // The cell's quasi-particles, every slot of them, into `quasi` (in place: the hot path's copy).
    void load_quasi(long cell, QuasiParticles<D>& quasi) const {
        quasi.size = slots;
        for (int k = 0; k < slots; ++k) {
            quasi.fraction[k] = fraction[slot(cell, k)];
            quasi.velocity[k] = this->quasi(cell, k);
        }
    }
    Vec<D> get(const std::array<CellValues, D>& field, long cell) const {
        Vec<D> v;
        for (int a = 0; a < D; ++a) v[a] = field[a][cell];
        return v;
    }
    static void put(std::array<CellValues, D>& field, long cell, const Vec<D>& v) {
        for (int a = 0; a < D; ++a) field[a][cell] = v[a];
    }
    // sum_k q_k |c_k|^2: the mean square speed of the cell's particles (its kinetic energy is
    // 1/2 m_p N times this)
    double mean_square_speed(long cell) const {
        double sum = 0;
        for (int k = 0; k < slots; ++k) sum += fraction[slot(cell, k)] * quasi(cell, k).squaredNorm();
        return sum;
    }
    Mat<D> covariance_matrix(long cell) const {
        Mat<D> sigma;
        for (int a = 0; a < D; ++a)
            for (int b = 0; b < D; ++b) sigma(a, b) = covariance[packed_index<D>(a, b)][cell];
        return sigma;
    }
    // A recombined lump and its quasi-particles into cell `cell` [2.11-2.18]; `normal` is the
    // impact normal of [3.19], kept only when the state tracks it.
    void store(long cell, const LumpMoments<D>& lump, const QuasiParticles<D>& quasi, const Vec<D>& normal) {
        count[cell] = lump.count;
        if (has_normal()) put(impact_normal, cell, normal);
        put(offset, cell, lump.offset);
        put(mean_velocity, cell, lump.mean);
        put(velocity, cell, quasi.lump_velocity);
        for (int a = 0; a < D; ++a)
            for (int b = a; b < D; ++b) covariance[packed_index<D>(a, b)][cell] = lump.covariance(a, b);
        for (int k = 0; k < slots; ++k) {
            const bool used = k < quasi.size;
            fraction[slot(cell, k)] = used ? quasi.fraction[k] : 0.0;
            for (int a = 0; a < D; ++a) quasi_velocity[a][slot(cell, k)] = used ? quasi.velocity[k][a] : 0.0;
        }
    }
    // The same for lane i of a recombined batch (model/recombination.hpp) whose lanes lie at
    // `lanes` (for a batch recombined into its own cells, there: then only the impact normal and
    // the slots beyond its quasi-particles change).
    void store(long cell, const typename LumpBatch<D>::Outputs& lanes, int quasi, int i, const Vec<D>& normal) {
        if (has_normal()) put(impact_normal, cell, normal);
        count[cell] = lanes.count[i];
        for (int a = 0; a < D; ++a) {
            offset[a][cell] = lanes.offset[a][i];
            mean_velocity[a][cell] = lanes.mean[a][i];
            velocity[a][cell] = lanes.lump_velocity[a][i];
            for (int b = a; b < D; ++b) covariance[packed_index<D>(a, b)][cell] = lanes.covariance[a][b][i];
        }
        for (int k = 0; k < slots; ++k) {
            const bool used = k < quasi;
            fraction[slot(cell, k)] = used ? lanes.fraction[k][i] : 0.0;
            for (int a = 0; a < D; ++a) quasi_velocity[a][slot(cell, k)] = used ? lanes.quasi_velocity[k][a][i] : 0.0;
        }
    }
    // Where a batch recombines the cells [first, first + LumpBatch::kSize) straight into this
    // state: their stretches of its arrays, but Sigma's lower triangle (the state keeps the upper
    // one) and the quasi-particles beyond its slots, which stay in the batch.
    typename LumpBatch<D>::Outputs run_outputs(long first, LumpBatch<D>& batch) {
        typename LumpBatch<D>::Outputs out = batch.own_outputs();
        const auto at = [&](CellValues& values, std::size_t base) { return &values[base + static_cast<std::size_t>(first)]; };
        out.count = at(count, 0);
        for (int a = 0; a < D; ++a) {
            out.offset[a] = at(offset[a], 0);
            out.mean[a] = at(mean_velocity[a], 0);
            out.lump_velocity[a] = at(velocity[a], 0);
            for (int b = a; b < D; ++b) out.covariance[a][b] = at(covariance[packed_index<D>(a, b)], 0);
        }
        for (int k = 0; k < slots && k < LumpBatch<D>::kMaxQuasi; ++k) {
            out.fraction[k] = at(fraction, slot(0, k));
            for (int a = 0; a < D; ++a) out.quasi_velocity[k][a] = at(quasi_velocity[a], slot(0, k));
        }
        return out;
    }
    // After a batch recombined into [first, first + LumpBatch::kSize) with `quasi`
    // quasi-particles: the slots beyond them zero, as store() leaves them.
    void clear_slots_of_run(long first, int quasi) {
        for (int k = quasi; k < slots; ++k) {
            std::fill_n(&fraction[slot(first, k)], LumpBatch<D>::kSize, 0.0);
            for (int a = 0; a < D; ++a) std::fill_n(&quasi_velocity[a][slot(first, k)], LumpBatch<D>::kSize, 0.0);
        }
    }
    void clear_cell(long cell) {
        count[cell] = 0;
        for (int a = 0; a < D; ++a) {
            offset[a][cell] = mean_velocity[a][cell] = velocity[a][cell] = 0;
            if (has_normal()) impact_normal[a][cell] = 0;
            for (int k = 0; k < slots; ++k) quasi_velocity[a][slot(cell, k)] = 0;
        }
        for (auto& entry : covariance) entry[cell] = 0;
        for (int k = 0; k < slots; ++k) fraction[slot(cell, k)] = 0;
    }
};

}  // namespace lpm
