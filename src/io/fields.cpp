#include "io/fields.hpp"

#include "base/error.hpp"
#include "base/exact_sum.hpp"
#include "base/names.hpp"

#include <algorithm>
#include <cmath>

namespace lpm {
namespace {

// name + "x", name + "y" (, name + "z"): one per axis
void per_axis(std::vector<std::string>& names, int dimension, const std::string& name) {
    const char* axes = "xyz";
    for (int a = 0; a < dimension; ++a) names.push_back(name + axes[a]);
}

bool listed(const std::string& name, const std::vector<std::string>& names) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

template <int D>
const std::vector<std::string>& field_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> list{"count", "volume_fraction"};
        for (const char* name : {"velocity_", "mean_velocity_", "offset_", "sigma_"}) per_axis(list, D, name);
        list.insert(list.end(), {"granular_temperature", "drag_work", "collision_work", "collision_count",
                                 "collision_work_excess"});
        per_axis(list, D, "fluid_force_");
        list.insert(list.end(), {"kinetic_energy", "solid"});
        per_axis(list, D, "fluid_velocity_");
        return list;
    }();
    return names;
}

template <int D>
const std::vector<std::string>& host_field_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> list{"solid"};
        per_axis(list, D, "fluid_velocity_");
        return list;
    }();
    return names;
}

template <int D>
const std::vector<std::string>& scalar_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> list{"time", "steps", "particles", "particles_added", "particles_out"};
        const char* axes = "xyz";
        for (int a = 0; a < D; ++a)
            for (const char* end : {"lo", "hi"}) list.push_back(std::string("particles_out_") + axes[a] + end);
        list.push_back("kinetic_energy");
        per_axis(list, D, "momentum_");
        list.insert(list.end(), {"collision_work_total", "drag_work_total"});
        per_axis(list, D, "n");
        list.insert(list.end(), {"ncells", "memory_bound", "memory_limit"});
        return list;
    }();
    return names;
}

template <int D>
void set_field(Simulation<D>& simulation, const std::string& name, const double* values) {
    const long cells = simulation.box().size();
    auto check_finite = [&] {
        for (long c = 0; c < cells; ++c)
            if (!std::isfinite(values[c]))
                fail(Errc::invalid_value, "field '", name, "': value ", values[c], " at cell ",
                     simulation.box().global_index(c), " is not finite");
    };
    if (name == "solid") {  // collective: every rank checks its box first
        collectively(simulation.transport(), check_finite);
        return simulation.set_solid(values);
    }
    check_finite();
    const char* velocity_names[] = {"fluid_velocity_x", "fluid_velocity_y", "fluid_velocity_z"};
    for (int a = 0; a < D; ++a)
        if (name == velocity_names[a]) return simulation.set_fluid_velocity(a, values);
    const std::string closest = closest_name(name, host_field_names<D>());
    std::string settable;
    for (const std::string& each : host_field_names<D>()) settable += (settable.empty() ? "" : ", ") + each;
    fail(Errc::unknown_name, "unknown host field '", name, "' (",
         closest.empty() ? "" : "did you mean '" + closest + "'? ", "settable: ", settable, ")");
}

template <int D>
void get_field(const Simulation<D>& simulation, const std::string& name, double* out) {
    if (!listed(name, field_names<D>()))
        fail(Errc::unknown_name, "unknown field '", name, "'", did_you_mean(name, field_names<D>()));
    const long cells = simulation.box().size();
    const LumpState<D>& lumps = simulation.state().lumps;
    const StepDiagnostics<D>& diagnostics = simulation.state().diagnostics;
    const HostFields<D>& host = simulation.host();
    const Config& config = simulation.config();
    // `value(c)` at the listed cells (ascending), 0 elsewhere. A short list is read alone, so
    // that the pages of the cells it leaves out are not touched (an untouched page costs its
    // first touch; a kept one its zeroing, base/kept_mappings.hpp).
    auto at_listed = [&](const std::vector<long>& listed, auto value) {
        if (static_cast<long>(listed.size()) >= cells / 4) {
            for (long c = 0; c < cells; ++c) out[c] = value(c);
            return;
        }
        std::fill(out, out + cells, 0.0);
        for (long c : listed) out[c] = value(c);
    };
    // empty cells read 0 in every field; only the occupied ones hold a lump
    auto each = [&](auto value) {
        at_listed(lumps.occupied, [&](long c) { return lumps.count[c] > 0 ? value(c) : 0.0; });
    };
    // a field that is zero outside `listed`
    auto copy = [&](const CellValues& field, const std::vector<long>& listed) {
        at_listed(listed, [&](long c) { return field[c]; });
    };
    const char* axes = "xyz";
    if (name == "count") return copy(lumps.count, lumps.occupied);
    if (name == "volume_fraction")
        return each([&](long c) {
            return volume_fraction<D>(lumps.count[c], config.diameter, simulation.lattice().cell_volume());
        });
    if (name == "granular_temperature")
        return each([&](long c) { return lumps.covariance_matrix(c).trace() / D; });  // tr Sigma / D
    if (name == "kinetic_energy")
        return each([&](long c) { return 0.5 * config.particle_mass * lumps.count[c] * lumps.mean_square_speed(c); });
    if (name == "drag_work") return copy(diagnostics.drag_work, diagnostics.written);
    if (name == "collision_work") return copy(diagnostics.collision_work, diagnostics.written);
    if (name == "collision_count") return copy(diagnostics.collision_count, diagnostics.written);
    if (name == "collision_work_excess") {  // kept only where the work is estimated; else 0
        if (diagnostics.has_excess()) return copy(diagnostics.collision_work_excess, diagnostics.written);
        return std::fill(out, out + cells, 0.0);
    }
    if (name == "solid") {
        for (long c = 0; c < cells; ++c) out[c] = host.solid[static_cast<std::size_t>(simulation.box().global_index(c))];
        return;
    }
    for (int a = 0; a < D; ++a) {
        const std::string axis(1, axes[a]);
        if (name == "velocity_" + axis) return each([&](long c) { return lumps.velocity[a][c]; });
        if (name == "mean_velocity_" + axis) return each([&](long c) { return lumps.mean_velocity[a][c]; });
        if (name == "offset_" + axis) return each([&](long c) { return lumps.offset[a][c]; });
        if (name == "sigma_" + axis)
            return each([&](long c) { return std::sqrt(lumps.covariance[packed_index<D>(a, a)][c]); });
        if (name == "fluid_force_" + axis) return copy(diagnostics.fluid_force[a], diagnostics.written);
        if (name == "fluid_velocity_" + axis) {
            std::copy(host.fluid_velocity[a].begin(), host.fluid_velocity[a].end(), out);
            return;
        }
    }
    fail(Errc::internal, "field '", name, "' is listed in field_names but not read");
}

template <int D>
double get_real(const Simulation<D>& simulation, const std::string& name) {
    if (!listed(name, scalar_names<D>()))
        fail(Errc::unknown_name, "unknown scalar '", name, "'", did_you_mean(name, scalar_names<D>()));
    const LumpState<D>& lumps = simulation.state().lumps;
    const Totals& totals = simulation.state().totals;
    const Lattice<D>& lattice = simulation.lattice();
    if (name == "time") return totals.time;
    if (name == "steps") return totals.steps;
    // a ledger, not a sum over the cells' fractions: 2000 particles added to a closed box read
    // 2000 exactly after any number of steps (the count field sums to it within round-off)
    if (name == "particles") return std::max(totals.particles_added - totals.particles_out_total(), 0.0);
    if (name == "particles_added") return totals.particles_added;
    if (name == "particles_out") return totals.particles_out_total();
    if (name == "drag_work_total") return totals.drag_work;
    if (name == "collision_work_total") return totals.collision_work;
    if (name == "ncells") return static_cast<double>(simulation.box().size());  // this box's
    if (name == "memory_limit") return simulation.memory_limit();  // this rank's
    if (name == "memory_bound") return simulation.memory_bound().total();  // this box's (collective)
    const char* axes = "xyz";
    const char* ends[] = {"lo", "hi"};
    for (int a = 0; a < D; ++a) {
        const std::string axis(1, axes[a]);
        if (name == "n" + axis) return static_cast<double>(lattice.cells[a]);
        for (int e = 0; e < 2; ++e)
            if (name == "particles_out_" + axis + ends[e]) return totals.particles_out[a][e];
    }
    if (name == "kinetic_energy" || name.rfind("momentum_", 0) == 0) {
        // exact sums (base/exact_sum.hpp): the same bits for any tiling of the lattice
        std::array<ExactSum, 1 + D> sums;  // sum N q |c|^2, then sum N q c per axis
        for (const long c : lumps.occupied) {
            for (int k = 0; k < lumps.slots; ++k) {
                const double particles = lumps.count[c] * lumps.fraction[lumps.slot(c, k)];
                const Vec<D> v = lumps.quasi(c, k);
                sums[0].add(particles * v.squaredNorm());
                for (int a = 0; a < D; ++a) sums[1 + static_cast<std::size_t>(a)].add(particles * v[a]);
            }
        }
        sum_over_boxes(simulation.transport(), sums);
        if (name == "kinetic_energy") return 0.5 * simulation.config().particle_mass * sums[0].value();
        for (int a = 0; a < D; ++a)
            if (name == std::string("momentum_") + axes[a])
                return simulation.config().particle_mass * sums[1 + static_cast<std::size_t>(a)].value();
    }
    fail(Errc::internal, "scalar '", name, "' is listed in scalar_names but not read");
}

template const std::vector<std::string>& field_names<2>();
template const std::vector<std::string>& host_field_names<2>();
template const std::vector<std::string>& scalar_names<2>();
template void set_field<2>(Simulation<2>&, const std::string&, const double*);
template void get_field<2>(const Simulation<2>&, const std::string&, double*);
template double get_real<2>(const Simulation<2>&, const std::string&);

template const std::vector<std::string>& field_names<3>();
template const std::vector<std::string>& host_field_names<3>();
template const std::vector<std::string>& scalar_names<3>();
template void set_field<3>(Simulation<3>&, const std::string&, const double*);
template void get_field<3>(const Simulation<3>&, const std::string&, double*);
template double get_real<3>(const Simulation<3>&, const std::string&);

}  // namespace lpm
