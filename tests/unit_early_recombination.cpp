// Early recombination (engine/early_recombination.hpp) against the recombination after every
// source has moved, through whole steps on one thread: the same scene, particles and fluid,
// stepped with Config::early_recombination on and off, must give the same bits in every field and
// every scalar after every step. The scenes make pieces leave their block both ways, wrap around
// periodic sides (the deferred blocks), cross open sides and walls, and land as slabs; fast
// particles added mid-run make a step late (a piece lands in a block already recombined), which
// is stepped again the usual way. The counters say that each path was taken.
#include "engine/simulation.hpp"
#include "io/binning.hpp"
#include "io/fields.hpp"
#include "scene/config.hpp"
#include "scene/scene.hpp"
#include "unit_simulations_support.hpp"

#include <random>
#include <string>
#include <vector>

using namespace lpm;

namespace {

// Every field and scalar of `a` and `b` compared bit for bit, but the memory bound (it counts the
// storage the files keep, which differs).
template <int D>
void compare(const Simulation<D>& a, const Simulation<D>& b, const char* name, int step) {
    compare_bits(a, b, std::string(name) + ", step " + std::to_string(step), "early", "after every source",
                 "memory_bound");
}

// Steps the case with early recombination on and off; returns the early steps and late attempts.
template <int D>
void check_case(const Case& c, const int (&cells)[3], long& early, long& late, double per_cell = 3) {
    Scene scene;
    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < D; ++a) {
        scene.set(std::string("lattice.n") + axes[a], std::to_string(cells[a]));
        scene.set(std::string("lattice.d") + axes[a], "0.01");
        scene.set(std::string("boundary.") + axes[a] + "lo", "periodic");
        scene.set(std::string("boundary.") + axes[a] + "hi", "periodic");
    }
    scene.set("time.dt", "0.01");
    scene.set("particle.diameter", "1e-3");
    scene.set("particle.density", "2500");
    scene.set("threads", "1");
    for (const auto& [name, value] : c.settings) scene.set(name, value);
    Config config = make_config(scene), after_every_source = config;
    after_every_source.early_recombination = false;
    Simulation<D> a(scene, config), b(scene, after_every_source);
    const std::size_t lattice_cells = static_cast<std::size_t>(a.lattice().size());
    // per_cell particles a cell (3: most cells occupied); c dt up to 1.6 cells a step
    std::mt19937_64 random(11);
    add_to_both(a, b, static_cast<std::size_t>(per_cell * static_cast<double>(lattice_cells)), random, 0.8, 3.2, 13);
    for (int step = 1; step <= 8; ++step) {
        if (step == 5) add_to_both(a, b, lattice_cells / 4, random, 12.0, 48.0, 13);  // up to 24 cells a step: late
        a.step(1);
        b.step(1);
        compare(a, b, c.name, step);
    }
    if (b.early_steps() != 0 || b.late_steps() != 0) fail_msg("%s: recombined early with it off", c.name);
    early += a.early_steps();
    late += a.late_steps();
}

const std::vector<Case>& cases() {
    static const std::vector<Case> all = {
        {"advection", {}},
        {"Stokes drag and gravity", {{"drag", "stokes"}, {"gravity", "on"}, {"gravity.y", "-9.81"}}},
        {"paper collisions", {{"collisions", "on"}, {"drag", "stokes"}, {"collision.restitution", "0.8"}}},
        {"paper collisions, paper normal", {{"collisions", "on"}, {"collision.normal", "paper"}}},
        {"kinetic collisions, conservative", {{"collisions", "on"}, {"collision.model", "kinetic"},
                                              {"dispersion", "conservative"}, {"drag", "stokes"}}},
        {"walls and open sides", {{"boundary.ylo", "wall"}, {"boundary.yhi", "open"}, {"drag", "stokes"}}},
        {"landing on cells", {{"landing", "cell"}, {"drag", "stokes"}}},
        {"packing", {{"packing", "on"}, {"drag", "stokes"}, {"gravity", "on"}, {"gravity.y", "-9.81"}}},
    };
    return all;
}

void test_early_matches_after_every_source_2d(void**) {
    long early = 0, late = 0;
    for (const Case& c : cases()) check_case<2>(c, {40, 30, 1}, early, late);
    // blocks of 128 cells (two words each: the ring rounded up to a power of two of words, the
    // deferred blocks' fixed slots two words each)
    check_case<2>(cases()[1], {128, 130, 1}, early, late);
    check_case<2>(cases()[2], {128, 130, 1}, early, late, 0.05);  // sparse: blocks with no source between others
    // steps 2-4 of every case recombine early; the fast particles make step 5 late (and the steps
    // after it reach too far for a window of half the lattice)
    if (early < 3 * static_cast<long>(cases().size())) fail_msg("only %ld steps recombined early", early);
    if (late == 0) fail_msg("no step was late");
}

void test_early_matches_after_every_source_3d(void**) {
    long early = 0, late = 0;
    for (const Case& c : cases()) {
        Case three = c;
        for (auto& setting : three.settings)
            if (std::string(setting.first) == "gravity.y") setting.first = "gravity.z";
        check_case<3>(three, {16, 16, 12}, early, late);
    }
    if (early < 2 * static_cast<long>(cases().size())) fail_msg("only %ld steps recombined early", early);
    if (late == 0) fail_msg("no step was late");
}

// A lattice of fewer blocks than EarlyRecombination::kLeastBlocks, and a step with diffusion,
// recombine after every source.
void test_small_lattices_and_diffusion_do_not(void**) {
    long early = 0, late = 0;
    check_case<2>({"small", {}}, {20, 20, 1}, early, late);  // 400 cells: 7 blocks
    check_case<2>({"diffusion", {{"diffusion", "on"}, {"diffusion.coefficient", "1e-3"}}}, {40, 30, 1}, early, late);
    if (early != 0) fail_msg("%ld steps recombined early", early);
}

}  // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_early_matches_after_every_source_2d),
        cmocka_unit_test(test_early_matches_after_every_source_3d),
        cmocka_unit_test(test_small_lattices_and_diffusion_do_not),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
