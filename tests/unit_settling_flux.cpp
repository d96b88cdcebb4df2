// Unit tests of Godunov's face flux for Kynch's flux function (model/settling_flux.hpp): the
// extremum it takes over the interval between two states, the displacement scale and the fan
// share built on it, and the flux of the hindered closure itself.
#include "model/settling_flux.hpp"

#include <cmath>

// cmocka.h last: its macros (fail, ...) would clash with the C++ headers
#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>  // Debian's cmocka 1.1 header has no extern "C" of its own
}

using namespace lpm;

static void assert_close(double value, double expected, double tolerance, const char* what) {
    if (!(std::fabs(value - expected) <= tolerance))
        fail_msg("%s: %.17g, expected %.17g (tolerance %.3g)", what, value, expected, tolerance);
}

// A concave flux g = p (1 - p), its maximum 1/4 at p = 1/2: towards a denser state Godunov's
// flux is the smaller end's value (a shock), towards a lighter one across the maximum it is the
// maximum (a transonic rarefaction), and between equal states the state's own flux.
static void test_concave_flux(void**) {  // an interior extremum to ~1e-10 (golden sections)
    const auto g = [](double p) { return p * (1 - p); };
    assert_close(godunov_flux(g, 0.2, 0.8), 0.16, 1e-15, "shock 0.2 -> 0.8");
    assert_close(godunov_flux(g, 0.1, 0.3), 0.09, 1e-15, "0.1 -> 0.3: min at the left end");
    assert_close(godunov_flux(g, 0.8, 0.2), 0.25, 1e-10, "rarefaction across the maximum");
    assert_close(godunov_flux(g, 0.3, 0.1), 0.21, 1e-15, "0.3 -> 0.1: max at the left end");
    assert_close(godunov_flux(g, 0.4, 0.4), 0.24, 1e-15, "equal states");
}

// A flux with two interior extrema, g = sin(3 pi p) on [0, 1] (max 1 at 1/6 and 5/6, min -1 at
// 1/2): the extremum is found whichever sample it lies near.
static void test_non_convex_flux(void**) {
    const auto g = [](double p) { return std::sin(3 * M_PI * p); };
    assert_close(godunov_flux(g, 0.0, 1.0), -1.0, 1e-10, "min over [0, 1]");
    assert_close(godunov_flux(g, 1.0, 0.0), 1.0, 1e-10, "max over [0, 1]");
    assert_close(godunov_flux(g, 0.6, 0.05), 1.0, 1e-10, "max near 1/6");
    assert_close(godunov_flux(g, 0.61, 0.99), std::sin(3 * M_PI * 0.61), 1e-15, "min at an end");
}

// The scale: 1 for a lump drifting away (g <= 0) or crossing more than a cell a step, 0 where the
// face sends nothing this way, F / g otherwise, capped at 1 / courant.
static void test_face_flux_scale(void**) {
    const auto g = [](double p) { return p * (1 - p); };
    assert_close(face_flux_scale(g, 0.8, 0.9, 0.5), 0.09 / 0.16, 1e-15, "towards a denser cell past the maximum");
    assert_close(face_flux_scale(g, 0.8, 0.2, 0.5), 0.25 / 0.16, 1e-9, "towards a lighter cell");
    assert_close(face_flux_scale(g, 0.8, 0.2, 0.9), 1 / 0.9, 1e-15, "capped at one cell");
    assert_close(face_flux_scale(g, 0.8, 0.2, 1.0), 1.0, 0, "beyond a cell a step: no change");
    assert_close(face_flux_scale(g, 0.5, 0.5, 0.5), 1.0, 0, "equal states: the lump's own flux");
    const auto down = [](double p) { return -p * (1 - p); };
    assert_close(face_flux_scale(down, 0.3, 0.6, 0.5), 1.0, 0, "drifting away");
    const auto blocked = [](double p) { return p * (0.5 - p); };  // positive below 1/2 only
    assert_close(face_flux_scale(blocked, 0.2, 0.7, 0.5), 0.0, 0, "the face sends nothing this way");
}

// The fan: a layer whose own flux towards the face is zero (p = 1/2 for g = p (1/2 - p) with
// the sign that makes dilute particles leave) sends Godunov's flux, the maximum 1/16 at 1/4.
static void test_fan_share(void**) {
    const auto g = [](double p) { return p * (0.5 - p); };
    assert_close(fan_share(g, 0.5, 0.0, 2.0), 2.0 / 16, 1e-10, "a layer at rest over a void");
    assert_close(fan_share(g, 0.5, 0.0, 100.0), 1.0, 0, "at most the whole lump");
    const auto up = [](double p) { return -p * (0.5 - p); };
    assert_close(fan_share(up, 0.5, 0.0, 2.0), 0.0, 0, "nothing leaves against the drift of dilute particles");
}

// The hindered closure's flux along gravity: phi v_t eps^n, eps = 1 - (2/3) phi [4.7], so that
// Godunov's flux between two settling states of a closed column is Kynch's.
static void test_hindered_drift_flux(void**) {
    Config config;
    config.drag = Drag::Hindered;
    config.tau_stokes = 0.03;
    config.hindered_exponent = 4.65;
    config.max_packing = 0.64;
    const Vec<2> fluid(0.0, 0.1), acceleration(0.0, -6.0);
    for (double phi : {0.0, 0.1, 0.3, 0.64}) {
        const double settling = 0.03 * std::pow(1 - 2.0 / 3.0 * phi, 4.65) * -6.0;
        assert_close(drift_flux<2>(config, fluid, acceleration, phi, 1), phi * (0.1 + settling), 1e-15,
                     "flux along y");
        assert_close(drift_flux<2>(config, fluid, acceleration, phi, 0), 0.0, 0, "flux across gravity");
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_concave_flux),
        cmocka_unit_test(test_non_convex_flux),
        cmocka_unit_test(test_face_flux_scale),
        cmocka_unit_test(test_fan_share),
        cmocka_unit_test(test_hindered_drift_flux),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
