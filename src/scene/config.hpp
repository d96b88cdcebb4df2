// The typed, checked form of a scene that a simulation runs from. Built once, at
// lpm_sim_create; every combination the model rules out is refused here.
#pragma once

#include "scene/scene.hpp"

#include <array>
#include <cstdint>

namespace lpm {

enum class Drag { Off, Stokes, SchillerNaumann, Hindered };
enum class DragBasis { Lump, Quasi };
enum class Integrator { Exponential, Euler, Verlet };
enum class Dispersion { Paper, Conservative };
enum class SigmaAxes { Principal, Symmetric };  // conservative sigma points: eigenvectors or Sigma^(1/2)
enum class CollisionTransport { Ballistic, Collisional };  // how far a lump's spread travels in a step
enum class LandingShape { Point, Cell };  // a piece lands whole at its end point, or as a slab
enum class Side { Open, Wall, Periodic };
enum class CollisionModel { Paper, Kinetic };
enum class Radial { A, B, C, H, CS };  // g0_h: disks; g0_cs: spheres
enum class CollisionRate { Paper, Kinetic };
enum class ImpactNormal { Paper, Averaged };
enum class DragWorkDisplacement { Full, Drag };
// `applied`: W_c is the kinetic energy the collision step removed; `estimate`: (N_c/2) x one
// pair's loss with N_c as the rate predicts, not capped at N (a diagnostic only).
enum class CollisionWorkAccounting { Applied, Estimate };

constexpr int kMaxDim = 3;

struct Config {
    int dim = 2;
    std::array<long, kMaxDim> cells{1, 1, 1};
    std::array<double, kMaxDim> spacing{1, 1, 1};
    std::array<double, kMaxDim> origin{0, 0, 0};
    // side[axis][0] lower, side[axis][1] upper
    std::array<std::array<Side, 2>, kMaxDim> side{};
    double wall_restitution = 1;

    double dt = 0;

    double diameter = 0;
    double particle_density = 0;
    double particle_mass = 0;  // m_p = rho_p pi d^3 / 6
    double fluid_density = 1000;
    double viscosity = 1e-3;

    bool gravity = false;
    std::array<double, kMaxDim> acceleration{0, 0, 0};  // (1 - rho_f/rho_p) g [2.1], or 0

    Drag drag = Drag::Off;
    DragBasis drag_basis = DragBasis::Lump;
    double tau_stokes = 0;  // [2.3], or drag.tau when given
    bool tau_given = false;
    double hindered_exponent = 4.65;
    Integrator integrator = Integrator::Exponential;
    Dispersion dispersion = Dispersion::Paper;
    SigmaAxes sigma_axes = SigmaAxes::Principal;

    bool collisions = false;
    CollisionModel collision_model = CollisionModel::Paper;
    double restitution = 0.8;
    double tangential_restitution = 0.1;
    double friction = 0.1;
    Radial radial = Radial::A;
    double max_packing = 0.64;
    CollisionRate collision_rate = CollisionRate::Paper;
    ImpactNormal impact_normal = ImpactNormal::Paper;
    CollisionTransport collision_transport = CollisionTransport::Ballistic;
    LandingShape landing = LandingShape::Point;
    DragWorkDisplacement drag_work_displacement = DragWorkDisplacement::Full;
    CollisionWorkAccounting collision_work_accounting = CollisionWorkAccounting::Applied;

    // dense packing: no cell holds more than packing_limit (a volume fraction)
    bool packing = false;
    double packing_limit = 0.64;

    bool diffusion = false;
    double diffusion_coefficient = 0;

    int threads = 0;
    long serial_below = 2048;  // threads.serial_below: fewer occupied cells, no thread team
    std::uint64_t seed = 0;
    double memory_limit = 0;  // bytes; 0: automatic (engine/memory_bound.hpp)

    long cell_count() const {
        long count = 1;
        for (int axis = 0; axis < dim; ++axis) count *= cells[axis];
        return count;
    }
    double cell_volume() const {  // cell area in 2-D
        double volume = 1;
        for (int axis = 0; axis < dim; ++axis) volume *= spacing[axis];
        return volume;
    }
    // Not a scene parameter: off, every cell goes through the one-cell stages 2-3 (engine/cell_step.hpp),
    // which tests/unit_kick_batch.cpp compares with the batch.
    bool batch_kicks = true;
    // Not a scene parameter: off, a step on one thread recombines after every source has moved
    // (engine/early_recombination.hpp), which tests/unit_early_recombination.cpp compares with it.
    bool early_recombination = true;

    // tau_p depends on the velocity (Schiller-Naumann) or on the cell (hindered).
    bool tau_varies() const { return drag == Drag::SchillerNaumann || drag == Drag::Hindered; }
    // The step keeps collision_work_excess per cell (collisions on, estimated work).
    bool tracks_work_excess() const {
        return collisions && collision_work_accounting == CollisionWorkAccounting::Estimate;
    }
};

// Throws lpm::Error (missing, incompatible, unstable, unsupported) on a scene that cannot run.
Config make_config(const Scene& scene);

}  // namespace lpm
