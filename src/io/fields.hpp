// Fields and scalars by name: what the host reads (lpm_sim_get_field, lpm_sim_get_real) and the
// host-given fields it sets (lpm_sim_set_field). A new field is its name in field_names and one
// line in get_field (and, if it is a new per-cell diagnostic, an array in
// engine/diagnostics.hpp): docs/architecture.md.
#pragma once

#include "engine/simulation.hpp"

#include <string>
#include <vector>

namespace lpm {

// Every name get_field, set_field and get_real know for dimension D, in lpm.h's order. A name
// not listed is refused (with the closest listed one as a hint) before anything is read.
template <int D>
const std::vector<std::string>& field_names();
template <int D>
const std::vector<std::string>& host_field_names();
template <int D>
const std::vector<std::string>& scalar_names();

// `values` holds one value per cell; all or nothing.
template <int D>
void set_field(Simulation<D>& simulation, const std::string& name, const double* values);
// `out` receives one value per cell.
template <int D>
void get_field(const Simulation<D>& simulation, const std::string& name, double* out);
template <int D>
double get_real(const Simulation<D>& simulation, const std::string& name);

}  // namespace lpm
