// Unit tests of a lattice's boxes (engine/box.hpp) and tilings (engine/distributed_transport.hpp),
// without MPI: the box numbering against the global one, counting a box's cells below a global
// index (which decides where a block of the canonical order lies wholly in a box), the checks of
// a tiling, and the balanced tiling.
#include "engine/box.hpp"
#include "engine/distributed_transport.hpp"
#include "scene/config.hpp"

#include <array>
#include <vector>

#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

using namespace lpm;

static Lattice<3> lattice_of(long nx, long ny, long nz) {
    Config config;
    config.dim = 3;
    config.cells = {nx, ny, nz};
    config.spacing = {1, 1, 1};
    config.origin = {0, 0, 0};
    return Lattice<3>(config);
}

static void test_box_numbering_agrees_with_the_lattice(void**) {
    const Lattice<3> lattice = lattice_of(7, 5, 4);
    const Box<3> box = Box<3>::part_of(lattice, {2, 1, 1}, {6, 4, 3});
    assert_int_equal(box.size(), 4 * 3 * 2);
    long previous = -1;
    for (long local = 0; local < box.size(); ++local) {
        const long global = box.global_index(local);
        assert_true(global > previous);  // the box's order ascends with the global one
        previous = global;
        assert_int_equal(box.local_index(global), local);
        const std::array<long, 3> at = lattice.coordinates(global);
        const std::array<long, 3> same = box.global_coordinates(local);
        for (int a = 0; a < 3; ++a) assert_int_equal(at[a], same[a]);
    }
    long inside = 0;
    for (long global = 0; global <= lattice.size(); ++global) {
        // count_below(g): the box's cells with a global index below g
        assert_int_equal(box.count_below(global), inside);
        if (global < lattice.size() && box.local_index(global) >= 0) ++inside;
    }
    assert_int_equal(inside, box.size());
    const Box<3> whole = Box<3>::of_lattice(lattice);
    assert_true(whole.whole);
    assert_int_equal(whole.global_index(37), 37);
    const Box<3> empty = Box<3>::part_of(lattice, {3, 0, 0}, {3, 5, 4});
    assert_int_equal(empty.size(), 0);
    assert_int_equal(empty.count_below(lattice.size()), 0);
}

static void test_tilings_are_checked(void**) {
    const Lattice<3> lattice = lattice_of(6, 4, 2);
    std::vector<Box<3>> boxes = {Box<3>::part_of(lattice, {0, 0, 0}, {3, 4, 2}),
                                 Box<3>::part_of(lattice, {3, 0, 0}, {6, 4, 2}),
                                 Box<3>::part_of(lattice, {2, 2, 0}, {2, 4, 2})};  // empty
    check_tiling<3>(boxes, lattice.cells);
    boxes[1] = Box<3>::part_of(lattice, {3, 0, 0}, {6, 3, 2});  // a gap
    bool refused = false;
    try {
        check_tiling<3>(boxes, lattice.cells);
    } catch (const Error& error) {
        refused = error.code() == Errc::invalid_value;
    }
    assert_true(refused);
    boxes[1] = Box<3>::part_of(lattice, {2, 0, 0}, {6, 4, 2});  // an overlap (and as many cells too many)
    boxes[0] = Box<3>::part_of(lattice, {0, 0, 0}, {3, 4, 1});
    refused = false;
    try {
        check_tiling<3>(boxes, lattice.cells);
    } catch (const Error& error) {
        refused = error.code() == Errc::invalid_value;
    }
    assert_true(refused);
}

static void test_balanced_tiling_tiles_with_the_least_cut(void**) {
    const Lattice<3> lattice = lattice_of(40, 10, 10);
    for (int ranks = 1; ranks <= 12; ++ranks) {
        const std::vector<Box<3>> boxes = balanced_tiling(lattice, ranks);
        assert_int_equal(static_cast<long>(boxes.size()), ranks);
        check_tiling<3>(boxes, lattice.cells);
        long largest = 0, smallest = lattice.size();
        for (const Box<3>& box : boxes) {
            largest = std::max(largest, box.size());
            smallest = std::min(smallest, box.size());
        }
        assert_true(largest - smallest <= largest / 2 + 100);  // balanced to within a slab
    }
    // 4 ranks on a long lattice: cut across the long axis only (the least surface)
    const std::vector<Box<3>> four = balanced_tiling(lattice, 4);
    for (const Box<3>& box : four) {
        assert_int_equal(box.extent[0], 10);
        assert_int_equal(box.extent[1], 10);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_numbering_agrees_with_the_lattice),
        cmocka_unit_test(test_tilings_are_checked),
        cmocka_unit_test(test_balanced_tiling_tiles_with_the_least_cut),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
