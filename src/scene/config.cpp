#include "scene/config.hpp"

#include "base/error.hpp"

#include <cmath>

namespace lpm {
namespace {

template <class Enum>
Enum pick(const Scene& scene, const char* name) {
    const ParamSpec* spec = find_parameter(name);
    const std::string value = scene.choice(name);
    for (std::size_t i = 0; i < spec->choices.size(); ++i)
        if (value == spec->choices[i]) return static_cast<Enum>(i);
    fail(Errc::internal, "choice '", value, "' of '", name, "' has no meaning");
}

bool on(const Scene& scene, const char* name) { return scene.choice(name) == "on"; }

}  // namespace

Config make_config(const Scene& scene) {
    Config config;
    // a scene is 3-D when lattice.nz is set; a 2-D scene refuses the z names
    config.dim = scene.is_set("lattice.nz") ? 3 : 2;
    const char* cell_names[] = {"lattice.nx", "lattice.ny", "lattice.nz"};
    const char* spacing_names[] = {"lattice.dx", "lattice.dy", "lattice.dz"};
    const char* origin_names[] = {"lattice.x0", "lattice.y0", "lattice.z0"};
    const char* side_names[][2] = {
        {"boundary.xlo", "boundary.xhi"}, {"boundary.ylo", "boundary.yhi"}, {"boundary.zlo", "boundary.zhi"}};
    const char* gravity_names[] = {"gravity.x", "gravity.y", "gravity.z"};
    if (config.dim == 2)
        for (const char* name : {"lattice.dz", "lattice.z0", "boundary.zlo", "boundary.zhi", "gravity.z"})
            if (scene.is_set(name))
                fail(Errc::incompatible, name, " is for 3-D scenes; set lattice.nz to make the scene 3-D");
    if (config.dim == 3 && !scene.is_set("lattice.dz"))
        fail(Errc::missing_parameter, "a 3-D scene (lattice.nz set) needs lattice.dz");
    for (int axis = 0; axis < config.dim; ++axis) {
        config.cells[axis] = static_cast<long>(scene.number(cell_names[axis]));
        config.spacing[axis] = scene.number(spacing_names[axis]);
        config.origin[axis] = scene.number(origin_names[axis]);
        for (int end = 0; end < 2; ++end) config.side[axis][end] = pick<Side>(scene, side_names[axis][end]);
        if ((config.side[axis][0] == Side::Periodic) != (config.side[axis][1] == Side::Periodic))
            fail(Errc::incompatible, side_names[axis][0], " and ", side_names[axis][1],
                 " must both be periodic or neither");
    }
    constexpr long kMaxCells = 1L << 31;
    if (config.cells[0] > kMaxCells / config.cells[1] ||
        config.cells[0] * config.cells[1] > kMaxCells / config.cells[2]) {
        if (config.dim == 2)
            fail(Errc::invalid_value, "lattice of ", config.cells[0], " x ", config.cells[1],
                 " cells is larger than the supported 2^31 cells");
        fail(Errc::invalid_value, "lattice of ", config.cells[0], " x ", config.cells[1], " x ", config.cells[2],
             " cells is larger than the supported 2^31 cells");
    }
    config.wall_restitution = scene.number("boundary.restitution");
    config.dt = scene.number("time.dt");

    config.diameter = scene.number("particle.diameter");
    config.particle_density = scene.number("particle.density");
    config.particle_mass = config.particle_density * M_PI * std::pow(config.diameter, 3) / 6.0;
    config.fluid_density = scene.number("fluid.density");
    config.viscosity = scene.number("fluid.viscosity");

    config.gravity = on(scene, "gravity");
    if (config.gravity) {
        const double buoyancy = 1.0 - config.fluid_density / config.particle_density;  // [2.1]
        for (int axis = 0; axis < config.dim; ++axis) {
            // gravity points down the last axis by default: (0, -9.81) in 2-D, (0, 0, -9.81) in 3-D
            const bool defaulted_y = axis == 1 && config.dim == 3 && !scene.is_set("gravity.y");
            config.acceleration[axis] = defaulted_y ? 0.0 : buoyancy * scene.number(gravity_names[axis]);
        }
    }

    config.drag = pick<Drag>(scene, "drag");
    config.drag_basis = pick<DragBasis>(scene, "drag.basis");
    config.tau_given = scene.is_set("drag.tau");
    config.tau_stokes = config.tau_given
                            ? scene.number("drag.tau")
                            : config.particle_density * config.diameter * config.diameter /
                                  (18.0 * config.viscosity);  // [2.3]
    if (config.tau_given && config.drag == Drag::SchillerNaumann)
        fail(Errc::incompatible,
             "drag.tau cannot be combined with drag = schiller-naumann (tau_p depends on the slip "
             "velocity there)");
    if (config.drag == Drag::SchillerNaumann && config.fluid_density == 0)
        fail(Errc::incompatible, "drag = schiller-naumann needs fluid.density > 0");
    config.hindered_exponent = scene.number("drag.exponent");
    config.integrator = pick<Integrator>(scene, "integrator");
    config.dispersion = pick<Dispersion>(scene, "dispersion");
    config.sigma_axes = pick<SigmaAxes>(scene, "dispersion.axes");

    config.collisions = on(scene, "collisions");
    config.collision_model = pick<CollisionModel>(scene, "collision.model");
    config.restitution = scene.number("collision.restitution");
    config.tangential_restitution = scene.number("collision.tangential_restitution");
    config.friction = scene.number("collision.friction");
    config.radial = pick<Radial>(scene, "collision.radial");
    config.max_packing = scene.number("collision.max_packing");
    config.collision_rate = pick<CollisionRate>(scene, "collision.rate");
    config.impact_normal = pick<ImpactNormal>(scene, "collision.normal");
    config.collision_transport = pick<CollisionTransport>(scene, "collision.transport");
    config.landing = pick<LandingShape>(scene, "landing");
    config.drag_work_displacement = pick<DragWorkDisplacement>(scene, "drag_work.displacement");
    config.collision_work_accounting = pick<CollisionWorkAccounting>(scene, "collision_work.accounting");

    config.packing = on(scene, "packing");
    config.packing_limit = scene.is_set("packing.limit") ? scene.number("packing.limit") : config.max_packing;
    if (config.packing_limit > config.max_packing)
        fail(Errc::incompatible, "packing.limit = ", config.packing_limit, " is above collision.max_packing = ",
             config.max_packing,
             " (the hindered closure and g0 are clamped at collision.max_packing; to pack above it, "
             "raise collision.max_packing too)");

    config.diffusion = on(scene, "diffusion");
    if (config.diffusion && !scene.is_set("diffusion.coefficient"))
        fail(Errc::missing_parameter, "diffusion = on needs diffusion.coefficient");
    config.diffusion_coefficient = config.diffusion ? scene.number("diffusion.coefficient") : 0.0;

    config.threads = static_cast<int>(scene.number("threads"));
    config.serial_below = static_cast<long>(scene.number("threads.serial_below"));
    config.seed = static_cast<std::uint64_t>(scene.number("seed"));
    config.memory_limit = scene.number("memory.limit");

    if (config.collisions && config.collision_model == CollisionModel::Paper &&
        config.dispersion == Dispersion::Conservative)
        fail(Errc::incompatible,
             "collision.model = paper needs dispersion = paper (it splits the quasi-particles "
             "c1 = V + sigma and c2 = V - sigma, which conservative dispersion does not have); use "
             "collision.model = kinetic");
    if (config.collisions && config.collision_model == CollisionModel::Paper &&
        config.collision_transport == CollisionTransport::Collisional)
        fail(Errc::incompatible,
             "collision.transport = collisional needs collision.model = kinetic (it limits the spread's "
             "travel by the kinetic model's collision frequency)");
    if (config.collision_work_accounting == CollisionWorkAccounting::Estimate &&
        config.collision_model == CollisionModel::Kinetic)
        fail(Errc::incompatible,
             "collision_work.accounting = estimate needs collision.model = paper (it counts the "
             "paper's colliding pairs; the kinetic model has none)");
    if (config.integrator == Integrator::Euler && config.drag != Drag::Off && !config.tau_varies() &&
        config.dt > 2.0 * config.tau_stokes)
        fail(Errc::unstable, "integrator = euler is unstable for time.dt > 2 tau_p: time.dt = ",
             config.dt, " s, tau_p = ", config.tau_stokes,
             " s (use integrator = exponential, or a step <= ", 2.0 * config.tau_stokes, " s)");

    return config;
}

}  // namespace lpm
