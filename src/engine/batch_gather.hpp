// CellStep::advance_batch's gathering of source cells, and of where they lie, into the kicks'
// batch (model/kick_batch.hpp). The fields are listed once (gathered_fields); a run of consecutive
// cells, as a fully occupied box's batches are, is copied array by array, which took 29
// instructions per cell update off advection's step against loading cell by cell (callgrind,
// bench/profile_step.sh's set 0); other cells are taken one by one.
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

// move(cell_values, lanes) for every field the batch takes from the cells: cell_values is the
// field's array over cells (for quasi-particle slot k, the slot's stretch: slot c at index c),
// lanes the batch's array for it. Fractions and quasi-particle velocities only with `quasi`.
template <int D, class Move>
void gathered_fields(const LumpState<D>& from, const HostFields<D>& host, bool quasi, KickBatch<D>& batch,
                     Move&& move) {
    move(from.count.data(), batch.count);
    for (int a = 0; a < D; ++a) {
        move(from.offset[a].data(), batch.offset[a]);
        move(from.velocity[a].data(), batch.lump_velocity[a]);
        move(host.fluid_velocity[a].data(), batch.fluid[a]);
    }
    for (int k = 0; quasi && k < from.slots; ++k) {
        move(from.fraction.data() + from.slot(0, k), batch.fraction[k]);
        for (int a = 0; a < D; ++a) move(from.quasi_velocity[a].data() + from.slot(0, k), batch.velocity[k][a]);
    }
}

// Whether the cells `cells[0 .. size)` (ascending, without repeats) are consecutive.
inline bool consecutive(const long* cells, int size) { return cells[size - 1] - cells[0] == size - 1; }

// The cells `cells[0 .. size)` (ascending, without repeats; `run`: consecutive) into lanes
// [0, size) of `batch`.
template <int D>
void gather_cells(const long* cells, int size, bool run, const LumpState<D>& from, const HostFields<D>& host,
                  bool quasi, KickBatch<D>& batch) {
    if (run) {
        const std::size_t first = static_cast<std::size_t>(cells[0]);
        gathered_fields<D>(from, host, quasi, batch, [&](const double* values, double* lanes) {
            std::copy_n(values + first, size, lanes);
        });
        return;
    }
    gathered_fields<D>(from, host, quasi, batch, [&](const double* values, double* lanes) {
        for (int i = 0; i < size; ++i) lanes[i] = values[cells[i]];
    });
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
    if (run && first[0] + size <= lattice.cells[0]) {
        for (int i = 0; i < size; ++i) {
            global[i] = cells[0] + i;
            batch.coordinate[0][i] = static_cast<double>(first[0] + i);
            for (int a = 1; a < D; ++a) batch.coordinate[a][i] = static_cast<double>(first[a]);
        }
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
