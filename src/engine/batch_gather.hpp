// CellStep::advance_batch's gathering of source cells into the kicks' batch
// (model/kick_batch.hpp). The fields are listed once (gathered_fields); a run of consecutive
// cells, as a fully occupied box's batches are, is copied array by array, which took 29
// instructions per cell update off advection's step against loading cell by cell (callgrind,
// bench/profile_step.sh's set 0); other cells are taken one by one.
#pragma once

#include "engine/host_fields.hpp"
#include "engine/lump_state.hpp"
#include "model/kick_batch.hpp"

#include <algorithm>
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

// The cells `cells[0 .. size)` (ascending, without repeats) into lanes [0, size) of `batch`.
template <int D>
void gather_cells(const long* cells, int size, const LumpState<D>& from, const HostFields<D>& host, bool quasi,
                  KickBatch<D>& batch) {
    if (cells[size - 1] - cells[0] == size - 1) {  // consecutive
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

}  // namespace lpm
