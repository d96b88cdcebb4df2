/* The collision issue's reference scenes, through the C API:
 * - the paper's hindered-settling experiment (docs/model.md §7): the fitted n for one fixed seed is
 *   reproduced exactly, and the mean n over realisations agrees with a long reference run within
 *   a tolerance that follows from the measured spread;
 * - homogeneous cooling (Haff's law), coarse: with the kinetic model the count-weighted granular
 *   temperature of a uniform gas follows T0/(1 + t/t0)^2 with Enskog's t0, for every radial
 *   function, e in {0.8, 0.9}, phi in {0.1, 0.3} and dt from 0.01 t0 to 10 t0; with Coulomb friction
 *   mu_c = 0.1 in 2-D and 3-D, against the t0 of Walton's lambda-bar with friction (bench/haff_gas.c). */
#include "support.h"

#include "experiment.h"
#include "haff_gas.h"

static void test_hindered_regression_value(void **state) {
    (void)state;
    hs_settings settings = hs_default_settings();
    hs_result result;
    OK(hs_realisation(&settings, 1, &result));
    /* recorded from this code; any change to the step's arithmetic shows up here */
    print_message("seed 1: n = %.17g, C = %.17g, r = %.17g, %d cells\n", result.n, result.C, result.r, result.cells);
    assert_true(result.n == 0.28332538522042161);
    assert_int_equal(result.cells, 961);
    assert_int_equal(result.classes_used, 15);
}

/* The covered-cell classes span the paper's quoted range (phi = 0.21-0.58), the classes over every
 * colliding cell reach down to the edge cells' phi near 0; both fits come from the same run, and
 * the `all` fit is the default experiment's, bit for bit. */
static void test_hindered_covered_classes(void **state) {
    (void)state;
    hs_settings settings = hs_default_settings();
    hs_result all, covered, plain;
    OK(hs_realisation_both(&settings, 1, &all, &covered));
    OK(hs_realisation(&settings, 1, &plain));
    assert_true(all.n == plain.n && all.C == plain.C && all.r == plain.r);
    print_message("all: phi %.3f..%.3f in %d cells; covered: phi %.3f..%.3f in %d cells, n = %.4f\n", all.phi_min,
                  all.phi_max, all.cells, covered.phi_min, covered.phi_max, covered.cells, covered.n);
    assert_true(all.phi_min < 0.1);
    assert_true(covered.phi_min > 0.15 && covered.phi_max < 0.7);
    assert_true(covered.cells > 700 && covered.cells <= 29 * 29); /* 29 x 29 cells lie inside [1, 2]^2 */
    assert_true(covered.cells < all.cells);
    settings.covered = 1;
    OK(hs_realisation(&settings, 1, &plain));
    assert_true(plain.n == covered.n);
    /* under `applied` no cell is booked more than it holds */
    assert_true(all.excess_cells == 0 && all.excess_work == 0);
}

static void test_hindered_mean_over_realisations(void **state) {
    (void)state;
    /* reference: 1000 realisations, seeds 100000..100999: mean n = 0.262284, standard deviation
     * 0.034663 (hindered_settling --realisations 1000 --seed 100000 --no-plot) */
    const double reference_mean = 0.262284, reference_sd = 0.034663;
    enum { R = 30 };
    hs_settings settings = hs_default_settings();
    double sum = 0, sum2 = 0;
    for (int i = 0; i < R; ++i) {
        hs_result result;
        OK(hs_realisation(&settings, 500 + (uint64_t)i, &result));
        sum += result.n;
        sum2 += result.n * result.n;
    }
    const double mean = sum / R, sd = sqrt((sum2 - sum * sum / R) / (R - 1));
    /* four standard errors of the difference of the two means */
    const double tolerance = 4 * sqrt(sd * sd / R + reference_sd * reference_sd / 1000);
    print_message("%d realisations: n = %.4f +- %.4f (sd), reference %.4f, tolerance %.4f\n", R, mean, sd,
                  reference_mean, tolerance);
    ASSERT_NEAR(mean, reference_mean, tolerance);
    /* the spread itself is what the reference run measured (ratio of sds within sampling error) */
    assert_true(sd > 0.5 * reference_sd && sd < 1.5 * reference_sd);
}

static void test_haff_uniform_gas(void **state) {
    (void)state;
    const char *radials[] = {"g0_a", "g0_b", "g0_c", "g0_h"};
    const double es[] = {0.8, 0.9}, phis[] = {0.1, 0.3}, steps[] = {0.01, 1, 10};
    double worst = 0;
    for (int g = 0; g < 4; ++g)
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 3; ++k) {
                    haff_case c = {radials[g], "kinetic", "paper", "conservative", es[i], phis[j], steps[k], 1, 3, 20, 3, 2, 0, 0, NULL, NULL, NULL};
                    haff_result r;
                    OK(haff_run(&c, &r, NULL));
                    assert_true(r.finite);
                    const double error = fabs(r.t0_measured / r.t0_theory - 1);
                    if (error > worst) worst = error;
                    if (!(error < 0.1 && r.worst_deviation < 1e-9))
                        fail_msg("%s e=%g phi=%g dt/t0=%g: t0/t0_theory = %.6f, worst deviation %.3g", radials[g],
                                 es[i], phis[j], steps[k], r.t0_measured / r.t0_theory, r.worst_deviation);
                }
    print_message("Haff, uniform gas: largest |t0/t0_theory - 1| = %.3g\n", worst);
}

/* With friction (mu_c = 0.1, beta at the scene's default), identical cells in 2-D and 3-D: the fitted t0 is
 * the theory's with Walton's lambda-bar of that dimension, within 0.5 %. Without the friction in the
 * library's lambda-bar the ratio would be the frictionless lambda-bar over the frictional one (checked
 * here to be more than 5 % away from 1), so the test would fail. */
static void test_haff_friction(void **state) {
    (void)state;
    const char *radials[2][2] = {{"g0_h", "g0_a"}, {"g0_cs", "g0_a"}};
    const double es[] = {0.8, 0.9}, phis[] = {0.1, 0.3}, steps[] = {0.01, 1, 10};
    double worst = 0;
    for (int dim = 3; dim >= 2; --dim)
        for (int g = 0; g < 2; ++g)
            for (int i = 0; i < 2; ++i)
                for (int j = 0; j < 2; ++j)
                    for (int k = 0; k < 3; ++k) {
                        haff_case c = {radials[dim - 2][g], "kinetic", "paper", "conservative", es[i], phis[j], steps[k], 1,
                                       dim == 3 ? 2 : 3, 20, 3, dim, 0, 0.1, NULL, NULL, NULL};
                        haff_result r;
                        OK(haff_run(&c, &r, NULL));
                        assert_true(r.finite);
                        assert_true(r.tangential == 0.1); /* the scene's default */
                        const double frictionless = haff_mean_loss(dim, es[i], r.tangential, 0);
                        assert_true(haff_mean_loss(dim, es[i], r.tangential, 0.1) / frictionless > 1.05);
                        const double error = fabs(r.t0_measured / r.t0_theory - 1);
                        if (error > worst) worst = error;
                        if (!(error < 0.005 && r.worst_deviation < 1e-9))
                            fail_msg("%d-D %s e=%g phi=%g dt/t0=%g, mu_c = 0.1: t0/t0_theory = %.6f, worst deviation %.3g",
                                     dim, radials[dim - 2][g], es[i], phis[j], steps[k], r.t0_measured / r.t0_theory,
                                     r.worst_deviation);
                    }
    print_message("Haff with friction, uniform gas: largest |t0/t0_theory - 1| = %.3g\n", worst);
}

/* The paper's procedure on the same gas cools too, stays finite and never heats it. */
static void test_haff_paper_procedure_cools(void **state) {
    (void)state;
    const char *rates[] = {"paper", "kinetic"};
    for (int q = 0; q < 2; ++q)
        for (int k = 0; k < 2; ++k) {
            haff_case c = {"g0_a", "paper", rates[q], "paper", 0.8, 0.3, k ? 10 : 0.1, 0, 4, 20, 3, 2, 0, 0, NULL, NULL, NULL};
            haff_result r;
            OK(haff_run(&c, &r, NULL));
            assert_true(r.finite && r.t0_measured > 0);
            print_message("paper procedure, rate %s, dt/t0 = %g: t0/t0_theory = %.3f\n", rates[q], c.dt_over_t0,
                          r.t0_measured / r.t0_theory);
        }
}

/* A random gas in 3-D (each cell its own 1024 particles) at dt = t0, where the thermal sigma points
 * travel about a cell a step: with collision.transport = collisional (their travel limited by the
 * collisions, docs/model.md §3) it follows Haff's law within 2 % (docs/haff-3d.md); with the
 * ballistic transport of the paper, part of the cells' theta becomes cell mean velocities and it
 * cools about 20 % too fast (printed, not asserted). */
static void test_haff_random_gas_3d(void **state) {
    (void)state;
    const char *transports[] = {"collisional", "ballistic"};
    for (int t = 0; t < 2; ++t) {
        haff_case c = {"g0_cs", "kinetic", "paper", "conservative", 0.9, 0.1, 1, 0, 4, 20, 7, 3, 1024, 0, NULL, transports[t], NULL};
        haff_result r;
        OK(haff_run(&c, &r, NULL));
        assert_true(r.finite);
        const double ratio = r.t0_measured / r.t0_theory, whole = r.t0_total / r.t0_theory;
        print_message("Haff, random 3-D gas, collision.transport = %s: t0/t0_theory = %.4f (whole gas %.4f)\n",
                      transports[t], ratio, whole);
        if (t == 0 && !(fabs(ratio - 1) < 0.02 && fabs(whole - 1) < 0.02))
            fail_msg("collisional transport: t0/t0_theory = %.4f, whole gas %.4f (criterion 2 %%)", ratio, whole);
    }
}

/* The same random gas with a few hundred particles per cell (256, larger particles: t0 is longer
 * against the cell size and the sigma points travel 1.6 cells a step at dt = t0) and
 * landing = cell (docs/model.md §2.3), at dt = t0 and 10 t0, e = 0.9 and 0.8, phi = 0.1 and 0.3:
 * within 2 % of Haff's law with the collisional transport (docs/haff-3d.md); and with landing =
 * point at dt = t0, where whole pieces land unevenly, more than 2 % off (the effect the slab
 * removes). */
static void test_haff_random_gas_slab_landing_3d(void **state) {
    (void)state;
    const double steps[] = {1, 10}, es[] = {0.9, 0.8}, phis[] = {0.1, 0.3};
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 2; ++i) {
            haff_case c = {"g0_cs", "kinetic", "paper", "conservative", es[i], phis[i], steps[k], 0, 4, 20, 7, 3, 256, 0,
                           NULL, "collisional", "cell"};
            haff_result r;
            OK(haff_run(&c, &r, NULL));
            assert_true(r.finite);
            const double ratio = r.t0_measured / r.t0_theory;
            print_message("Haff, random 3-D gas, 256 per cell, landing = cell, dt/t0 = %g, e = %g, phi = %g: "
                          "t0/t0_theory = %.4f\n", steps[k], es[i], phis[i], ratio);
            if (!(fabs(ratio - 1) < 0.02)) fail_msg("t0/t0_theory = %.4f (criterion 2 %%)", ratio);
        }
    haff_case c = {"g0_cs", "kinetic", "paper", "conservative", 0.9, 0.1, 1, 0, 4, 20, 7, 3, 256, 0, NULL, "collisional",
                   "point"};
    haff_result r;
    OK(haff_run(&c, &r, NULL));
    print_message("the same with landing = point, dt = t0: t0/t0_theory = %.4f\n", r.t0_measured / r.t0_theory);
    assert_true(fabs(r.t0_measured / r.t0_theory - 1) > 0.02);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hindered_regression_value),
        cmocka_unit_test(test_hindered_covered_classes),
        cmocka_unit_test(test_hindered_mean_over_realisations),
        cmocka_unit_test(test_haff_uniform_gas),
        cmocka_unit_test(test_haff_friction),
        cmocka_unit_test(test_haff_paper_procedure_cools),
        cmocka_unit_test(test_haff_random_gas_3d),
        cmocka_unit_test(test_haff_random_gas_slab_landing_3d),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
