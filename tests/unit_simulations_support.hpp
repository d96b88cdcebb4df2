// What the unit tests that step one scene twice, with an internal switch flipped, and compare
// the two simulations bit for bit share (unit_kick_batch.cpp, unit_early_recombination.cpp).
#pragma once

#include "engine/simulation.hpp"
#include "io/binning.hpp"
#include "io/fields.hpp"

#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>  // Debian's cmocka 1.1 header has no extern "C" of its own
}

// A named scene: its settings on top of the test's own.
struct Case {
    const char* name;
    std::vector<std::pair<const char*, const char*>> settings;
};

// Every field and scalar of `a` and `b` (but `skipped`, a scalar that may differ) compared bit for
// bit; a difference fails the test, naming `what`, the entry and both values (`a_is`, `b_is`:
// what each simulation is).
template <int D>
void compare_bits(const lpm::Simulation<D>& a, const lpm::Simulation<D>& b, const std::string& what, const char* a_is,
                  const char* b_is, const char* skipped = nullptr) {
    const std::size_t cells = static_cast<std::size_t>(a.lattice().size());
    std::vector<double> x(cells), y(cells);
    for (const std::string& field : lpm::field_names<D>()) {
        lpm::get_field(a, field, x.data());
        lpm::get_field(b, field, y.data());
        for (std::size_t c = 0; c < cells; ++c)
            if (std::memcmp(&x[c], &y[c], sizeof(double)) != 0)
                fail_msg("%s: %s in cell %zu: %.17g (%s) vs %.17g (%s)", what.c_str(), field.c_str(), c, x[c], a_is, y[c],
                         b_is);
    }
    for (const std::string& scalar : lpm::scalar_names<D>()) {
        if (skipped && scalar == skipped) continue;
        const double u = lpm::get_real(a, scalar), v = lpm::get_real(b, scalar);
        if (std::memcmp(&u, &v, sizeof u) != 0)
            fail_msg("%s: %s: %.17g (%s) vs %.17g (%s)", what.c_str(), scalar.c_str(), u, a_is, v, b_is);
    }
}

// `count` particles added to both simulations (cells of 0.01 m): positions uniform over the
// lattice, each velocity component (u - 1/2) times `fast` for every `fast_every`-th particle and
// `slow` for the others, u uniform on [0, 1), drawn from `random` axis by axis.
template <int D>
void add_to_both(lpm::Simulation<D>& a, lpm::Simulation<D>& b, std::size_t count, std::mt19937_64& random, double slow,
                 double fast, std::size_t fast_every) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<double> position[D], velocity[D];
    const double* positions[D];
    const double* velocities[D];
    for (int axis = 0; axis < D; ++axis) {
        position[axis].resize(count);
        velocity[axis].resize(count);
        const double length = 0.01 * static_cast<double>(a.lattice().cells[axis]);
        for (std::size_t p = 0; p < count; ++p) {
            position[axis][p] = length * unit(random);
            velocity[axis][p] = (p % fast_every == 0 ? fast : slow) * (unit(random) - 0.5);
        }
        positions[axis] = position[axis].data();
        velocities[axis] = velocity[axis].data();
    }
    lpm::add_particles(a, count, positions, velocities, nullptr);
    lpm::add_particles(b, count, positions, velocities, nullptr);
}
