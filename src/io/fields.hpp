// Fields and scalars by name: what the host reads (lpm_sim_get_field, lpm_sim_get_real) and the
// host-given fields it sets (lpm_sim_set_field). A new field is one line in get_field (and, if it
// is a new per-cell diagnostic, an array in engine/diagnostics.hpp): docs/architecture.md.
#pragma once

#include "engine/simulation.hpp"

#include <string>

namespace lpm {

// `values` holds one value per cell; all or nothing.
template <int D>
void set_field(Simulation<D>& simulation, const std::string& name, const double* values);
// `out` receives one value per cell.
template <int D>
void get_field(const Simulation<D>& simulation, const std::string& name, double* out);
template <int D>
double get_real(const Simulation<D>& simulation, const std::string& name);

}  // namespace lpm
