// Sources: the host's particles (or weighted parcels) binned into lumps [MODEL §1].
#pragma once

#include "engine/simulation.hpp"

#include <cstddef>

namespace lpm {

// `position[a]` and `velocity[a]` hold component a of `count` particles; `weight` (or nullptr:
// one real particle each) their weights. Each particle becomes a piece of its cell, recombined
// with what the cell holds, in input order. All or nothing.
template <int D>
void add_particles(Simulation<D>& simulation, std::size_t count, const double* const* position,
                   const double* const* velocity, const double* weight);

}  // namespace lpm
