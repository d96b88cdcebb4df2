// The batched stages 2-3 (CellStep::advance_batch, model/kick_batch.hpp) against the one-cell
// path (CellStep::advance) through whole steps: the same scene, the same particles and fluid,
// stepped with the batch and with Config::batch_kicks off, must give the same bits in every
// field and every scalar. The scenes cover what the batch takes (drag off and Stokes, each
// integrator, both drag bases and work displacements, the paper's and the kinetic collisions,
// 2-D and 3-D) and what it hands back to the one-cell code (pieces that jump half a cell or
// more, open sides, walls, periodic sides).
#include "engine/simulation.hpp"
#include "io/binning.hpp"
#include "io/fields.hpp"
#include "scene/config.hpp"
#include "scene/scene.hpp"
#include "unit_simulations_support.hpp"

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace lpm;

namespace {

template <int D>
Scene scene_of(const Case& c) {
    Scene scene;
    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < D; ++a) {
        scene.set(std::string("lattice.n") + axes[a], std::to_string(9 + 2 * a));
        scene.set(std::string("lattice.d") + axes[a], "0.01");
    }
    scene.set("time.dt", "0.01");
    scene.set("particle.diameter", "1e-3");
    scene.set("particle.density", "2500");
    for (const auto& [name, value] : c.settings) scene.set(name, value);
    return scene;
}

// Every field and scalar of `a` and `b` compared bit for bit.
template <int D>
void compare(const Simulation<D>& a, const Simulation<D>& b, const char* name) {
    compare_bits(a, b, name, "batch", "one cell");
}

template <int D>
void check_case(const Case& c) {
    const Scene scene = scene_of<D>(c);
    Config batched = make_config(scene), one_cell = batched;
    one_cell.batch_kicks = false;
    Simulation<D> a(scene, batched), b(scene, one_cell);
    if (!a.batches_kicks() || b.batches_kicks()) fail_msg("%s: the batch is not what the case compares", c.name);
    std::mt19937_64 random(7);
    const std::size_t cells = static_cast<std::size_t>(a.lattice().size());
    std::vector<double> fluid(cells);
    for (int axis = 0; axis < D; ++axis) {
        for (std::size_t cell = 0; cell < cells; ++cell) fluid[cell] = 0.05 * std::sin(0.3 * static_cast<double>(cell) + axis);
        a.set_fluid_velocity(axis, fluid.data());
        b.set_fluid_velocity(axis, fluid.data());
    }
    // particles in most cells, some fast enough to jump a cell or more in a step
    add_to_both(a, b, 4 * cells, random, 0.4, 3.0, 17);
    for (int step = 0; step < 4; ++step) {
        a.step(1);
        b.step(1);
        compare(a, b, c.name);
    }
    assert_true(get_real(a, "particles") > 0);
}

const std::vector<Case>& cases() {
    static const std::vector<Case> all = {
        {"free flight, open sides", {}},
        {"free flight, walls", {{"boundary.xlo", "wall"}, {"boundary.xhi", "wall"}, {"boundary.ylo", "wall"},
                                {"boundary.yhi", "wall"}, {"boundary.restitution", "0.7"}}},
        {"gravity, periodic x", {{"gravity", "on"}, {"gravity.y", "-9.81"}, {"boundary.xlo", "periodic"},
                                 {"boundary.xhi", "periodic"}}},
        {"Stokes, exponential", {{"drag", "stokes"}, {"gravity", "on"}, {"gravity.y", "-9.81"}}},
        {"Stokes, euler", {{"drag", "stokes"}, {"integrator", "euler"}, {"gravity", "on"}, {"gravity.x", "2"}}},
        {"Stokes, verlet, quasi basis", {{"drag", "stokes"}, {"integrator", "verlet"}, {"drag.basis", "quasi"}}},
        {"Stokes, drag part of the work", {{"drag", "stokes"}, {"drag_work.displacement", "drag"},
                                           {"boundary.ylo", "wall"}, {"boundary.yhi", "wall"}}},
        {"paper collisions", {{"collisions", "on"}, {"drag", "stokes"}, {"collision.restitution", "0.8"},
                              {"collision_work.accounting", "estimate"}}},
        {"kinetic collisions, conservative", {{"collisions", "on"}, {"collision.model", "kinetic"},
                                              {"dispersion", "conservative"}, {"drag", "stokes"}}},
        {"paper collisions, paper normal", {{"collisions", "on"}, {"collision.normal", "paper"}}},
    };
    return all;
}

void test_batch_matches_one_cell_2d(void**) {
    for (const Case& c : cases()) check_case<2>(c);
}

void test_batch_matches_one_cell_3d(void**) {
    for (const Case& c : cases()) {
        Case three = c;
        for (auto& setting : three.settings)
            if (std::string(setting.first) == "gravity.y") setting.first = "gravity.z";
        check_case<3>(three);
    }
}

// A smooth flow, whose runs of cells the batch adds at once (Recombiner::collect_batch): every
// cell holds the same particles, their mean moving slowly towards -x and their spread wide,
// offset by `offset` cells, so that the quasi-particles heading for the near face land one cell
// over and the others stay (slot shifts such as -1, 0, -1). A target then gets pieces from two
// sources through different slots, and only the slots taken by shift (KickBatch::uniform_shifts'
// order) add them by source, as the one-cell code does.
// `at_rest`: the particles' mean velocity is zero, so that the paper's dispersion gives the
// first slot no particles in any lane (no piece: it must not become a target's first).
void check_uniform_flow(double offset, bool at_rest, const char* name) {
    Case c{name, {}};
    Scene scene = scene_of<2>(c);
    scene.set("lattice.nx", "96");  // three batches a row: the middle one has no side
    scene.set("lattice.ny", "3");
    Config batched = make_config(scene), one_cell = batched;
    one_cell.batch_kicks = false;
    Simulation<2> a(scene, batched), b(scene, one_cell);
    const std::size_t cells = static_cast<std::size_t>(a.lattice().size());
    const double drifting[] = {-0.4, 0.0, 0.4, -0.2};  // m/s along x: c dt = -0.4 ... 0.4 cells
    const double resting[] = {-0.4, 0.2, 0.4, -0.2};
    const double* speeds = at_rest ? resting : drifting;
    const std::size_t per_cell = sizeof drifting / sizeof *drifting;
    std::vector<double> position[2], velocity[2];
    for (int axis = 0; axis < 2; ++axis) {
        position[axis].resize(cells * per_cell);
        velocity[axis].resize(cells * per_cell);
    }
    for (std::size_t cell = 0; cell < cells; ++cell)
        for (std::size_t p = 0; p < per_cell; ++p) {
            const std::size_t at = cell * per_cell + p;
            position[0][at] = 0.01 * (static_cast<double>(cell % 96) + 0.5 + offset);
            position[1][at] = 0.01 * (static_cast<double>(cell / 96) + 0.5);
            velocity[0][at] = speeds[p];
            velocity[1][at] = at_rest ? 0.0 : 0.01 * static_cast<double>(p);
        }
    const double* positions[2] = {position[0].data(), position[1].data()};
    const double* velocities[2] = {velocity[0].data(), velocity[1].data()};
    add_particles(a, cells * per_cell, positions, velocities, nullptr);
    add_particles(b, cells * per_cell, positions, velocities, nullptr);
    for (int step = 0; step < 3; ++step) {
        a.step(1);
        b.step(1);
        compare(a, b, name);
    }
}

void test_batch_collects_a_smooth_flow_in_order(void**) {
    check_uniform_flow(0.3, false, "smooth flow, offset towards +x");
    check_uniform_flow(-0.3, false, "smooth flow, offset towards -x");
    check_uniform_flow(-0.3, true, "smooth flow, at rest on average");
}

}  // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_batch_matches_one_cell_2d),
        cmocka_unit_test(test_batch_matches_one_cell_3d),
        cmocka_unit_test(test_batch_collects_a_smooth_flow_in_order),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
