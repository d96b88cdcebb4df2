// What the unit tests of the collision stage share (unit_collisions.cpp, unit_collisions_3d.cpp).
#pragma once

#include "scene/config.hpp"

#include <cmath>

// The configuration of a collision test: 4 mm particles of 2630 kg/m^3 (the paper's experiment,
// docs/model.md §7), a 1 s step.
inline lpm::Config collision_config(lpm::CollisionRate rate, lpm::ImpactNormal normal) {
    lpm::Config config;
    config.diameter = 0.004;
    config.particle_mass = 2630 * M_PI * std::pow(0.004, 3) / 6;
    config.dt = 1.0;
    config.collisions = true;
    config.collision_rate = rate;
    config.impact_normal = normal;
    return config;
}
