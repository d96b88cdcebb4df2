// The table of every scene parameter: name, kind, range, default and meaning. A new parameter
// is one line here (and its typed field in config.hpp, checked in config.cpp).
#include "scene/parameters.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace lpm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Integers travel through doubles: keep them exactly representable.
constexpr double kMaxInteger = 9007199254740992.0;  // 2^53

ParamSpec real(const char* name, double lower, bool lower_open, double upper, bool has_default,
               double default_value, const char* meaning) {
    return {name, ParamKind::Real, lower, upper, lower_open, has_default, default_value, {}, meaning};
}
ParamSpec integer(const char* name, double lower, double upper, bool has_default,
                  double default_value, const char* meaning) {
    return {name, ParamKind::Integer, lower, upper, false, has_default, default_value, {}, meaning};
}
ParamSpec choice(const char* name, std::vector<const char*> choices, const char* meaning) {
    return {name, ParamKind::Choice, 0, 0, false, true, 0, std::move(choices), meaning};
}

std::vector<ParamSpec> make_table() {
    const std::vector<const char*> side{"open", "wall", "periodic"};
    return {
        integer("lattice.nx", 1, 1 << 30, false, 0, "cells along x (nx * ny * nz <= 2^31)"),
        integer("lattice.ny", 1, 1 << 30, false, 0, "cells along y (nx * ny * nz <= 2^31)"),
        integer("lattice.nz", 1, 1 << 30, false, 0, "cells along z; set: the scene is 3-D (unset: 2-D)"),
        real("lattice.dx", 0, true, kInf, false, 0, "cell spacing along x, m"),
        real("lattice.dy", 0, true, kInf, false, 0, "cell spacing along y, m"),
        real("lattice.dz", 0, true, kInf, false, 0, "cell spacing along z, m (3-D only, needed there)"),
        real("lattice.x0", -kInf, false, kInf, true, 0, "lower corner x, m"),
        real("lattice.y0", -kInf, false, kInf, true, 0, "lower corner y, m"),
        real("lattice.z0", -kInf, false, kInf, true, 0, "lower corner z, m (3-D only)"),
        real("time.dt", 0, true, kInf, false, 0, "time step, s"),
        real("particle.diameter", 0, true, kInf, false, 0, "particle diameter, m"),
        real("particle.density", 0, true, kInf, false, 0, "particle density, kg/m^3"),
        real("fluid.density", 0, false, kInf, true, 1000, "fluid density, kg/m^3 (> 0 for drag = schiller-naumann)"),
        real("fluid.viscosity", 0, true, kInf, true, 1e-3, "fluid dynamic viscosity, Pa s"),
        choice("gravity", {"off", "on"}, "gravity and buoyancy"),
        real("gravity.x", -kInf, false, kInf, true, 0, "gravity x, m/s^2"),
        real("gravity.y", -kInf, false, kInf, true, -9.81, "gravity y, m/s^2 (default -9.81 in 2-D, 0 in 3-D)"),
        real("gravity.z", -kInf, false, kInf, true, -9.81, "gravity z, m/s^2 (3-D only)"),
        choice("drag", {"off", "stokes", "schiller-naumann", "hindered"}, "drag law"),
        real("drag.tau", 0, true, kInf, false, 0,
             "particle relaxation time tau_p, s; unset: rho_p d^2 / (18 mu) (Stokes); not with "
             "drag = schiller-naumann"),
        real("drag.exponent", 0, false, kInf, true, 4.65, "exponent n of the hindered closure"),
        choice("drag.basis", {"lump", "quasi"}, "velocity the drag acts on"),
        choice("integrator", {"exponential", "euler", "verlet"}, "time integrator of the forces"),
        choice("dispersion", {"paper", "conservative"}, "quasi-particles of a lump"),
        choice("dispersion.axes", {"principal", "symmetric"},
               "directions of the conservative sigma points: the eigenvectors of Sigma, or the columns of "
               "its symmetric square root (dispersion = paper ignores it)"),
        choice("collisions", {"off", "on"}, "particle-particle collisions"),
        choice("collision.model", {"paper", "kinetic"}, "collision procedure (paper needs dispersion = paper)"),
        real("collision.restitution", 0, false, 1, true, 0.8, "normal restitution e"),
        real("collision.tangential_restitution", 0, false, 1, true, 0.1,
             "tangential restitution beta"),
        real("collision.friction", 0, false, kInf, true, 0.1, "Coulomb friction mu_c"),
        choice("collision.radial", {"g0_a", "g0_b", "g0_c", "g0_h", "g0_cs"}, "radial distribution function"),
        real("collision.max_packing", 0, true, 1, true, 0.64, "maximum packing fraction Phi"),
        choice("collision.rate", {"paper", "kinetic"}, "collision number reading (A2)"),
        choice("collision.normal", {"paper", "averaged"}, "impact normal reading (A5)"),
        choice("collision.transport", {"ballistic", "collisional"},
               "how far the quasi-particles spread about their mean in a step: each at its own velocity "
               "(ballistic), or as far as the collisions let them (collisional: Enskog self-diffusion, "
               "collision.model = kinetic)"),
        choice("landing", {"point", "cell"},
               "where a quasi-particle lands: whole in the cell its end point falls in (point, the "
               "paper's), or as a slab around its end point, the widest in its lump's cell, shared "
               "among the cells it overlaps (cell: area weighting)"),
        choice("drag_work.displacement", {"full", "drag"}, "displacement in drag_work (A6)"),
        choice("collision_work.accounting", {"applied", "estimate"},
               "collision_work: energy removed, or the paper's uncapped pair estimate"),
        choice("packing", {"off", "on"}, "dense packing: no cell holds more than packing.limit"),
        real("packing.limit", 0, true, 1, false, 0,
             "packing limit Phi_p, the largest volume_fraction of a cell; unset: "
             "collision.max_packing (at most that)"),
        choice("diffusion", {"off", "on"}, "symmetric spreading (Brownian motion)"),
        real("diffusion.coefficient", 0, false, kInf, false, 0, "diffusivity D_B, m^2/s; needed when diffusion = on"),
        choice("boundary.xlo", side, "lower x side (periodic only with boundary.xhi)"),
        choice("boundary.xhi", side, "upper x side (periodic only with boundary.xlo)"),
        choice("boundary.ylo", side, "lower y side (periodic only with boundary.yhi)"),
        choice("boundary.yhi", side, "upper y side (periodic only with boundary.ylo)"),
        choice("boundary.zlo", side, "lower z side (3-D only; periodic only with boundary.zhi)"),
        choice("boundary.zhi", side, "upper z side (3-D only; periodic only with boundary.zlo)"),
        real("boundary.restitution", 0, false, 1, true, 1, "wall restitution"),
        integer("threads", 0, 4096, true, 0, "threads inside a call, 0 = all cores"),
        integer("threads.serial_below", 0, kMaxInteger, true, 2048,
                "a step with fewer occupied cells runs on the calling thread alone (the same bits; there a "
                "thread team costs the host more than it saves); 0 = always the team"),
        integer("seed", 0, kMaxInteger, true, 0, "seed for anything random"),
        integer("memory.limit", 0, kMaxInteger, true, 0,
                "bytes a step may need on this rank (docs/memory.md); 0 = half of the smallest of the "
                "cgroup limit, RLIMIT_AS and the physical memory, over the ranks; not kept in checkpoints"),
    };
}

// The shortest %g text that reads back as the same double, without an exponent between 1e-4
// and 1e16 (e.g. "1073741824", "0.64", "1000" rather than "1e+03").
std::string shortest_text(double value) {
    const double size = std::fabs(value);
    char text[32];
    for (int digits = 1; digits <= 17; ++digits) {
        std::snprintf(text, sizeof text, "%.*g", digits, value);
        const bool exponent = std::strchr(text, 'e') != nullptr;
        if (std::strtod(text, nullptr) == value && !(exponent && size >= 1e-4 && size < 1e16)) break;
    }
    return text;
}

}  // namespace

const char* kind_name(ParamKind kind) {
    switch (kind) {
        case ParamKind::Real: return "real";
        case ParamKind::Integer: return "integer";
        case ParamKind::Choice: return "choice";
    }
    return "unknown";
}

std::string allowed_text(const ParamSpec& spec) {
    if (spec.kind == ParamKind::Choice) {
        std::string text;
        for (const char* choice : spec.choices) text += (text.empty() ? "" : "|") + std::string(choice);
        return text;
    }
    const bool bounded_below = spec.lower > -kInf, bounded_above = spec.upper < kInf;
    if (!bounded_below && !bounded_above) return "finite";
    if (!bounded_above) return (spec.lower_open ? "> " : ">= ") + shortest_text(spec.lower);
    if (!bounded_below) return "<= " + shortest_text(spec.upper);
    return (spec.lower_open ? "(" : "[") + shortest_text(spec.lower) + ", " + shortest_text(spec.upper) + "]";
}

const std::vector<ParamSpec>& parameter_table() {
    static const std::vector<ParamSpec> table = make_table();
    return table;
}

const ParamSpec* find_parameter(const std::string& name) {
    for (const auto& spec : parameter_table())
        if (name == spec.name) return &spec;
    return nullptr;
}

}  // namespace lpm
