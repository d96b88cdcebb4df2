// CellStep::advance_batch's gathering of a run of consecutive source cells into the kicks' batch
// (model/kick_batch.hpp), array by array: in a fully occupied box the occupied cells come in
// such runs, and copying each array's stretch took 29 instructions per cell update off
// advection's step against loading cell by cell (callgrind, bench/profile_step.sh's set 0).
#pragma once

#include "engine/host_fields.hpp"
#include "engine/lump_state.hpp"
#include "model/kick_batch.hpp"

#include <algorithm>
#include <cstddef>

namespace lpm {

// The count, offset, lump velocity and fluid velocity of the cells `cells[0 .. size)` (ascending,
// without repeats) into lanes [0, size) of `batch`, and with `quasi` their slots' fractions and
// velocities: a run of consecutive cells array by array, other cells one by one.
template <int D>
void gather_cells(const long* cells, int size, const LumpState<D>& from, const HostFields<D>& host, bool quasi,
                  KickBatch<D>& batch) {
    if (cells[size - 1] - cells[0] == size - 1) {  // consecutive
        const long first = cells[0];
        const std::size_t at = static_cast<std::size_t>(first);
        std::copy_n(&from.count[at], size, batch.count);
        for (int a = 0; a < D; ++a) {
            std::copy_n(&from.offset[a][at], size, batch.offset[a]);
            std::copy_n(&from.velocity[a][at], size, batch.lump_velocity[a]);
            std::copy_n(&host.fluid_velocity[a][at], size, batch.fluid[a]);
        }
        for (int k = 0; quasi && k < from.slots; ++k) {
            std::copy_n(&from.fraction[from.slot(first, k)], size, batch.fraction[k]);
            for (int a = 0; a < D; ++a) std::copy_n(&from.quasi_velocity[a][from.slot(first, k)], size, batch.velocity[k][a]);
        }
        return;
    }
    for (int i = 0; i < size; ++i) {
        const long cell = cells[i];
        batch.count[i] = from.count[cell];
        for (int a = 0; a < D; ++a) {
            batch.offset[a][i] = from.offset[a][cell];
            batch.lump_velocity[a][i] = from.velocity[a][cell];
            batch.fluid[a][i] = host.fluid_velocity[a][cell];
        }
        for (int k = 0; quasi && k < from.slots; ++k) {
            batch.fraction[k][i] = from.fraction[from.slot(cell, k)];
            for (int a = 0; a < D; ++a) batch.velocity[k][a][i] = from.quasi_velocity[a][from.slot(cell, k)];
        }
    }
}

}  // namespace lpm
