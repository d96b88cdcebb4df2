// Per-cell state of the lattice, as structure-of-arrays: every quantity is one contiguous array
// over cells (quasi-particle slot k of cell c at k*cells + c), so the loops over cells can later
// run unchanged on a GPU and a checkpoint is a list of arrays [MODEL §1].
#pragma once

#include "vec.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace lpm {

template <int D>
struct LumpState {
    long cells = 0;
    int slots = 0;  // quasi-particle slots per cell

    std::vector<double> count;                                   // N
    std::array<std::vector<double>, D> offset;                   // ds [2.14]
    std::array<std::vector<double>, D> mean_velocity;            // v-bar [2.12]
    std::array<std::vector<double>, D> velocity;                 // V [2.13] (paper), v-bar (conservative)
    std::array<std::vector<double>, kSymmetricEntries<D>> covariance;  // Sigma [2.15], packed
    std::vector<double> fraction;                                // q_k
    std::array<std::vector<double>, D> quasi_velocity;           // c_k
    // unit impact normal of [3.19] (zero: none); only for collision.normal = paper, else empty
    std::array<std::vector<double>, D> impact_normal;
    // the cells with N > 0, ascending: the only cells a step visits (every other cell is all 0)
    std::vector<long> occupied;

    void resize(long cell_count, int slot_count, bool with_normal) {
        cells = cell_count;
        slots = slot_count;
        count.assign(cells, 0.0);
        for (auto& a : offset) a.assign(cells, 0.0);
        for (auto& a : mean_velocity) a.assign(cells, 0.0);
        for (auto& a : velocity) a.assign(cells, 0.0);
        for (auto& a : covariance) a.assign(cells, 0.0);
        fraction.assign(static_cast<std::size_t>(cells) * slots, 0.0);
        for (auto& a : quasi_velocity) a.assign(static_cast<std::size_t>(cells) * slots, 0.0);
        for (auto& a : impact_normal) a.assign(with_normal ? cells : 0, 0.0);
        occupied.clear();
    }
    // Every cell empty again, keeping the storage (after a failed step: rare, so a full pass).
    void clear_all() {
        resize(cells, slots, has_normal());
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
    Vec<D> get(const std::array<std::vector<double>, D>& field, long cell) const {
        Vec<D> v;
        for (int a = 0; a < D; ++a) v[a] = field[a][cell];
        return v;
    }
    static void put(std::array<std::vector<double>, D>& field, long cell, const Vec<D>& v) {
        for (int a = 0; a < D; ++a) field[a][cell] = v[a];
    }
    Mat<D> covariance_matrix(long cell) const {
        Mat<D> sigma;
        for (int a = 0; a < D; ++a)
            for (int b = 0; b < D; ++b) sigma(a, b) = covariance[packed_index<D>(a, b)][cell];
        return sigma;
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

// Per-cell results of the last step, attributed to the cell where the lump started it.
template <int D>
struct StepDiagnostics {
    std::vector<double> drag_work;       // [4.3], J
    std::vector<double> collision_work;  // <= 0, J
    std::vector<double> collision_count;  // N_c: colliding particles during the step
    std::array<std::vector<double>, D> fluid_force;  // N, on the fluid, averaged over the step
    // the cells whose entries may be nonzero (the sources of the step), ascending
    std::vector<long> written;

    void resize(long cells) {
        drag_work.assign(cells, 0.0);
        collision_work.assign(cells, 0.0);
        collision_count.assign(cells, 0.0);
        for (auto& a : fluid_force) a.assign(cells, 0.0);
        written.clear();
    }
    // Zero the entries of the listed cells (all the nonzero ones when the list is `written`).
    template <class Iterator>
    void clear(Iterator first, Iterator last) {
        for (; first != last; ++first) {
            const long c = *first;
            drag_work[c] = collision_work[c] = collision_count[c] = 0;
            for (auto& a : fluid_force) a[c] = 0;
        }
    }
    void rebuild_written() {
        written.clear();
        for (long c = 0; c < static_cast<long>(drag_work.size()); ++c) {
            bool any = drag_work[c] != 0 || collision_work[c] != 0 || collision_count[c] != 0;
            for (const auto& a : fluid_force) any = any || a[c] != 0;
            if (any) written.push_back(c);
        }
    }
};

// Fields the host gives.
template <int D>
struct HostFields {
    std::array<std::vector<double>, D> fluid_velocity;
    std::vector<std::uint8_t> solid;
    long solid_cells = 0;

    void resize(long cells) {
        for (auto& a : fluid_velocity) a.assign(cells, 0.0);
        solid.assign(cells, 0);
        solid_cells = 0;
    }
};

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

}  // namespace lpm
