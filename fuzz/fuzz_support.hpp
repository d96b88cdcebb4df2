// Shared by the fuzz targets: make a simulation from an accepted scene (small lattices only, so
// a fuzzed lattice.nx = 2^30 does not exhaust the machine) and step it once.
#pragma once

#include "api/handles.hpp"

#include <cstdlib>

namespace lpm_fuzz {

inline void try_simulation(const lpm::Scene& scene) {
    try {
        if (scene.number("lattice.nx") * scene.number("lattice.ny") > 4096) return;
    } catch (...) {
        return;  // required parameters missing: lpm_sim_create would refuse it anyway
    }
    lpm_scene* handle = nullptr;
    if (lpm_scene_create(&handle) != LPM_OK) std::abort();
    handle->scene = scene;
    lpm_sim* sim = nullptr;
    if (lpm_sim_create(handle, &sim) == LPM_OK) {
        const double v[2] = {0.1, -0.3};
        const double x0 = scene.number("lattice.x0"), y0 = scene.number("lattice.y0");
        const double px[2] = {x0, x0}, py[2] = {y0, y0};
        lpm_sim_add_particles(sim, 2, px, py, nullptr, v, v, nullptr);
        lpm_sim_step(sim, 2);
        lpm_sim_destroy(sim);
    } else if (lpm_last_error()[0] == '\0') {
        std::abort();
    }
    lpm_scene_destroy(handle);
}

}  // namespace lpm_fuzz
