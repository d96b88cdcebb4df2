// CellStep::advance_batch's gathering of source cells, and of where they lie, into the kicks'
// batch (model/kick_batch.hpp). The fields are listed once (gathered_fields). A run of
// consecutive cells, as a fully occupied box's batches are, is read where it lies: copying it
// array by array cost advection's step 14.5 instructions per cell update (callgrind,
// bench/profile_step.sh's set 0 on 128²), and cell by cell 29 more. Other cells are copied one by one.
#pragma once

#include "engine/box.hpp"
#include "engine/host_fields.hpp"
#include "engine/lump_state.hpp"
#include "model/kick_batch.hpp"
#include "model/lattice.hpp"

#include <algorithm>
#include <array>
#include <cstddef>

namespace lpm {

// How a batch takes its cells' quasi-particles (q_k, c_k): where they lie, copied into its own
// arrays with the counts (the kinetic collisions rewrite them there, model/collision_batch.hpp),
// or not at all (the caller fills its arrays: the paper's collisions, cell by cell).
enum class QuasiInputs { in_place, copied, by_caller };

// move(cell_values, lanes, source, owned) for every field the batch takes from the cells:
// cell_values is the field's array over cells (for quasi-particle slot k, the slot's stretch: slot
// c at index c), lanes the batch's own array for it, source where the kicks will read it (a
// Sources pointer), owned whether it must be the batch's own array; the quasi-particles' fields
// only unless `quasi` is by_caller (then their sources are the batch's arrays).
template <int D, class Move>
void gathered_fields(const LumpState<D>& from, const HostFields<D>& host, QuasiInputs quasi, KickBatch<D>& batch,
                     typename KickBatch<D>::Sources& in, Move&& move) {
    const bool quasi_owned = quasi != QuasiInputs::in_place;
    move(from.count.data(), batch.count, in.count, quasi == QuasiInputs::copied);
    for (int a = 0; a < D; ++a) {
        move(from.offset[a].data(), batch.offset[a], in.offset[a], false);
        move(from.velocity[a].data(), batch.lump_velocity[a], in.lump_velocity[a], false);
        move(host.fluid_velocity[a].data(), batch.fluid[a], in.fluid[a], false);
    }
    for (int k = 0; k < from.slots; ++k) {
        if (quasi == QuasiInputs::by_caller) {
            in.fraction[k] = batch.fraction[k];
            for (int a = 0; a < D; ++a) in.velocity[k][a] = batch.velocity[k][a];
            continue;
        }
        move(from.fraction.data() + from.slot(0, k), batch.fraction[k], in.fraction[k], quasi_owned);
        for (int a = 0; a < D; ++a)
            move(from.quasi_velocity[a].data() + from.slot(0, k), batch.velocity[k][a], in.velocity[k][a], quasi_owned);
    }
}

// Whether the cells `cells[0 .. size)` (ascending, without repeats) are consecutive.
inline bool consecutive(const long* cells, int size) { return cells[size - 1] - cells[0] == size - 1; }

// The cells `cells[0 .. size)` (ascending, without repeats; `run`: consecutive) as the inputs of
// lanes [0, size) of `batch`: where the kicks read them. A run's fields are read where they lie,
// but those the batch must own, which are copied array by array; other cells' fields are copied
// one by one into the batch's arrays.
template <int D>
typename KickBatch<D>::Sources gather_cells(const long* cells, int size, bool run, const LumpState<D>& from,
                                            const HostFields<D>& host, QuasiInputs quasi, KickBatch<D>& batch) {
    typename KickBatch<D>::Sources in = batch.own_sources();
    if (run) {
        const std::size_t first = static_cast<std::size_t>(cells[0]);
        gathered_fields<D>(from, host, quasi, batch, in,
                           [&](const double* values, double* lanes, const double*& source, bool owned) {
                               if (owned) std::copy_n(values + first, size, lanes);
                               else source = values + first;
                           });
        return in;
    }
    gathered_fields<D>(from, host, quasi, batch, in, [&](const double* values, double* lanes, const double*&, bool) {
        for (int i = 0; i < size; ++i) lanes[i] = values[cells[i]];
    });
    return in;
}

// Each cell's global index and coordinates in the global `lattice` (doubles, as the batch
// compares them), into `global` and the batch: a whole box's run within one row along x
// without a division, other cells from their predecessor where they follow it (`run`: the
// cells are consecutive).
template <int D>
void locate_cells(const long* cells, int size, bool run, const Box<D>& box, const Lattice<D>& lattice,
                  KickBatch<D>& batch, long* global) {
    run = run && box.whole;
    const std::array<long, D> first = run ? lattice.coordinates(cells[0]) : std::array<long, D>{};
    if (run && first[0] + size <= lattice.cells[0]) {  // (a loop per array, without conversions per cell)
        const long first_cell = cells[0];
        for (int i = 0; i < size; ++i) global[i] = first_cell + i;
        const double first_x = static_cast<double>(first[0]);
        for (int i = 0; i < size; ++i) batch.coordinate[0][i] = first_x + static_cast<double>(i);  // (exact)
        for (int a = 1; a < D; ++a) std::fill_n(batch.coordinate[a], size, static_cast<double>(first[a]));
        return;
    }
    std::array<long, D> coordinates{};
    for (int i = 0; i < size; ++i) {
        const long cell = cells[i];
        global[i] = box.global_index(cell);
        if (box.whole && i > 0 && cell == cells[i - 1] + 1)  // the next cell: no division
            for (int a = 0; a < D && ++coordinates[a] == lattice.cells[a]; ++a) coordinates[a] = 0;
        else
            coordinates = box.whole ? lattice.coordinates(cell) : box.global_coordinates(cell);
        for (int a = 0; a < D; ++a) batch.coordinate[a][i] = static_cast<double>(coordinates[a]);
    }
}

}  // namespace lpm
