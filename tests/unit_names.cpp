// Unit tests of the names: the edit distance and the closest-name rule behind every "did you
// mean" hint (base/names.hpp), and the name lists of io/fields.hpp, which gate get_field,
// get_real and set_field: every listed name is read or set, and nothing else is.
#include "base/error.hpp"
#include "base/names.hpp"
#include "io/fields.hpp"
#include "scene/config.hpp"
#include "scene/scene.hpp"

#include <algorithm>
#include <string>
#include <vector>

// cmocka.h last: its macros (fail, ...) would clash with the C++ headers
#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>  // Debian's cmocka 1.1 header has no extern "C" of its own
}

using namespace lpm;

static void test_edit_distance(void**) {
    assert_int_equal(edit_distance("", ""), 0);
    assert_int_equal(edit_distance("abc", ""), 3);
    assert_int_equal(edit_distance("", "abc"), 3);
    assert_int_equal(edit_distance("same", "same"), 0);
    assert_int_equal(edit_distance("kitten", "sitting"), 3);  // 2 substitutions, 1 insertion
    assert_int_equal(edit_distance("flaw", "lawn"), 2);
    assert_int_equal(edit_distance("time.td", "time.dt"), 1);  // an adjacent swap is one edit
    assert_int_equal(edit_distance("ab", "ba"), 1);
    assert_int_equal(edit_distance("ca", "abc"), 3);  // optimal string alignment, not full Damerau
    assert_int_equal(edit_distance("Count", "count"), 1);
    const std::vector<std::string> words{"lattice.nx", "velocity_x", "a", "particles_out_xlo", "", "xy"};
    for (const auto& a : words)
        for (const auto& b : words) {
            assert_int_equal(edit_distance(a, b), edit_distance(b, a));
            assert_true(edit_distance(a, b) <= std::max(a.size(), b.size()));
            assert_true((edit_distance(a, b) == 0) == (a == b));
        }
}

static void test_closest_name(void**) {
    const std::vector<std::string> known{"nx", "ny", "velocity_x", "velocity_y", "granular_temperature"};
    assert_string_equal(closest_name("velocty_x", known).c_str(), "velocity_x");
    assert_string_equal(closest_name("velocity_z", known).c_str(), "velocity_x");  // ties: the first
    assert_string_equal(closest_name("nz", known).c_str(), "nx");
    assert_string_equal(closest_name("n", known).c_str(), "");  // 1 edit, all of its letters
    assert_string_equal(closest_name("ab", known).c_str(), "");  // 2 edits, all of its letters
    assert_string_equal(closest_name("temperature", known).c_str(), "");  // 9 edits
    assert_string_equal(closest_name("", known).c_str(), "");
    assert_string_equal(closest_name("velocity_x", {}).c_str(), "");
    // the limit: max(2, size / 4) edits
    assert_string_equal(closest_name("granular_temp_rature", known).c_str(), "granular_temperature");
    assert_string_equal(closest_name("granlar_tmperatur", known).c_str(), "granular_temperature");  // 3 <= 17/4
    assert_string_equal(closest_name("gran_tmp_ratur", known).c_str(), "");  // 7 > 14/4
    assert_string_equal(did_you_mean("ny_", known).c_str(), " (did you mean 'ny'?)");
    assert_string_equal(did_you_mean("elsewhere", known).c_str(), "");
}

static Scene small_scene() {
    Scene scene;
    scene.set("lattice.nx", "4");
    scene.set("lattice.ny", "3");
    scene.set("lattice.dx", "0.1");
    scene.set("lattice.dy", "0.1");
    scene.set("time.dt", "0.01");
    scene.set("particle.diameter", "1e-3");
    scene.set("particle.density", "2500");
    return scene;
}

static Errc error_of(void (*call)(const std::string&), const std::string& name) {
    try {
        call(name);
    } catch (const Error& error) {
        return error.code();
    }
    return Errc::internal;  // "no error": never asked for below
}

static void test_every_listed_name_is_read(void**) {
    const Scene scene = small_scene();
    Simulation<2> simulation(scene, make_config(scene));
    std::vector<double> cells(static_cast<std::size_t>(simulation.lattice().size()), 0.0);
    assert_int_equal(field_names<2>().size(), 21);
    assert_int_equal(scalar_names<2>().size(), 19);
    assert_int_equal(host_field_names<2>().size(), 3);
    for (const std::string& name : field_names<2>()) get_field(simulation, name, cells.data());  // no throw
    for (const std::string& name : scalar_names<2>()) get_real(simulation, name);
    for (const std::string& name : host_field_names<2>()) {
        set_field(simulation, name, cells.data());
        assert_true(std::count(field_names<2>().begin(), field_names<2>().end(), name) == 1);  // readable too
    }
    // names are unique
    for (const auto* list : {&field_names<2>(), &scalar_names<2>(), &host_field_names<2>()}) {
        std::vector<std::string> sorted = *list;
        std::sort(sorted.begin(), sorted.end());
        assert_true(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
    }
}

static const Simulation<2>* reading = nullptr;
static Simulation<2>* writing = nullptr;

static void test_unlisted_names_are_unknown(void**) {
    const Scene scene = small_scene();
    Simulation<2> simulation(scene, make_config(scene));
    reading = writing = &simulation;
    static std::vector<double> cells;
    cells.assign(static_cast<std::size_t>(simulation.lattice().size()), 0.0);
    const auto field = [](const std::string& name) { get_field(*reading, name, cells.data()); };
    const auto scalar = [](const std::string& name) { get_real(*reading, name); };
    const auto host = [](const std::string& name) { set_field(*writing, name, cells.data()); };
    for (const char* name : {"velocity_z", "fluid_velocity_z", "momentum_x", "nx", "", "count "})
        assert_true(error_of(field, name) == Errc::unknown_name);
    for (const char* name : {"momentum_z", "nz", "particles_out_zlo", "count", "velocity_x", "ncells\n"})
        assert_true(error_of(scalar, name) == Errc::unknown_name);
    for (const char* name : {"fluid_velocity_z", "count", "Solid"})
        assert_true(error_of(host, name) == Errc::unknown_name);
    reading = writing = nullptr;
}

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edit_distance),
        cmocka_unit_test(test_closest_name),
        cmocka_unit_test(test_every_listed_name_is_read),
        cmocka_unit_test(test_unlisted_names_are_unknown),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
