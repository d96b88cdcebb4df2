/* Recombination [2.11-2.18], `paper` reading, through the C API: mass and kinetic energy are
 * conserved to round-off, identical velocities give sigma = 0 exactly, and the singular cases of
 * docs/model.md §3 give exactly what it defines. */
#include "support.h"

static const double mass = 2630 * M_PI * 0.004 * 0.004 * 0.004 / 6; /* m_p */

static lpm_scene *box_scene(int n, double dt) {
    lpm_scene *scene = make_scene(n, n, 0.1, 0.1, dt);
    set_all_sides(scene, "periodic");
    return scene;
}

static double sum(const double *values, size_t n) {
    double total = 0;
    for (size_t i = 0; i < n; ++i) total += values[i];
    return total;
}

/* A random cloud, binned and then stepped ballistically: N and 1/2 m sum N q |c|^2 stay put. */
static void test_mass_and_energy_conserved(void **state) {
    (void)state;
    lpm_scene *scene = box_scene(32, 0.05);
    lpm_sim *sim = make_sim(scene);
    enum { COUNT = 5000 };
    static double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
    uint64_t seed = 42;
    double energy = 0;
    for (int p = 0; p < COUNT; ++p) {
        x[p] = 0.8 + 1.2 * test_random(&seed);
        y[p] = 0.6 + 1.5 * test_random(&seed);
        vx[p] = 0.4 * (test_random(&seed) - 0.3);
        vy[p] = 0.3 * (test_random(&seed) - 0.6);
        energy += 0.5 * mass * (vx[p] * vx[p] + vy[p] * vy[p]);
    }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
    /* binning: every particle counted, and the kinetic energy of the particles kept [2.11, 2.18] */
    ASSERT_NEAR(get_real(sim, "particles"), COUNT, 1e-12 * COUNT);
    ASSERT_NEAR(get_real(sim, "kinetic_energy"), energy, 1e-13 * energy);
    double *ke = get_field(sim, "kinetic_energy");
    ASSERT_NEAR(sum(ke, cell_count(sim)), energy, 1e-13 * energy);
    free(ke);
    for (int step = 0; step < 200; ++step) {
        OK(lpm_sim_step(sim, 1));
        ASSERT_NEAR(get_real(sim, "particles"), COUNT, 1e-12 * COUNT);
        ASSERT_NEAR(get_real(sim, "kinetic_energy"), energy, 1e-12 * energy);
    }
    print_message("after 200 steps: N = %.17g (of %d), E/E0 - 1 = %.3g\n", get_real(sim, "particles"),
                  COUNT, get_real(sim, "kinetic_energy") / energy - 1);
    /* the paper's recombination does not conserve momentum [2.13]; it must still be finite */
    assert_true(isfinite(get_real(sim, "momentum_x")));
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* Index of cell (i, j) on an n x n lattice of 0.1 m cells. */
static size_t cell_at(double x, double y, int n) {
    return (size_t)floor(x / 0.1 + 1e-9) + (size_t)n * (size_t)floor(y / 0.1 + 1e-9);
}

static void test_identical_velocities_give_zero_sigma(void **state) {
    (void)state;
    lpm_scene *scene = box_scene(8, 0.05);
    lpm_sim *sim = make_sim(scene);
    double x[4] = {0.31, 0.33, 0.35, 0.3999}, y[4] = {0.41, 0.47, 0.43, 0.4}, vx[4], vy[4];
    for (int p = 0; p < 4; ++p) { vx[p] = 0.123456789; vy[p] = -0.987654321; }
    OK(lpm_sim_add_particles(sim, 4, x, y, NULL, vx, vy, NULL));
    OK(lpm_sim_add_particles(sim, 1, x, y, NULL, vx, vy, NULL)); /* and again, into the held lump */
    const size_t c = cell_at(0.35, 0.45, 8);
    double *sx = get_field(sim, "sigma_x"), *sy = get_field(sim, "sigma_y"),
           *v = get_field(sim, "velocity_x"), *w = get_field(sim, "velocity_y"),
           *mx = get_field(sim, "mean_velocity_x"), *theta = get_field(sim, "granular_temperature"),
           *ox = get_field(sim, "offset_x"), *n = get_field(sim, "count");
    assert_true(sx[c] == 0.0 && sy[c] == 0.0 && theta[c] == 0.0);
    assert_true(v[c] == 0.123456789 && w[c] == -0.987654321 && mx[c] == 0.123456789);
    assert_true(n[c] == 5.0);
    /* [2.14] the centroid is the mean position */
    const double mean_x = (0.31 + 0.33 + 0.35 + 0.3999 + 0.31) / 5;
    ASSERT_NEAR(0.35 + ox[c], mean_x, 1e-15);
    free(sx); free(sy); free(v); free(w); free(mx); free(theta); free(ox); free(n);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* Two particles with opposite velocities: v-bar = 0, |V| > 0. docs/model.md §3: V := 0, q = (0, 1/2, 1/2),
 * c1,2 = +-|V| sigma/|sigma|. Here sigma = (1, 0.5) and |V| = |sigma|, so c1,2 = +-(1, 0.5). */
static void test_zero_mean_velocity(void **state) {
    (void)state;
    const int n = 40;
    lpm_scene *scene = box_scene(n, 0.08); /* one step moves c1,2 by +-(0.8, 0.4) cells */
    lpm_sim *sim = make_sim(scene);
    double x[2] = {2.05, 2.05}, y[2] = {2.05, 2.05}, vx[2] = {1, -1}, vy[2] = {0.5, -0.5};
    OK(lpm_sim_add_particles(sim, 2, x, y, NULL, vx, vy, NULL));
    const size_t c = cell_at(2.05, 2.05, n);
    double *v = get_field(sim, "velocity_x"), *w = get_field(sim, "velocity_y"),
           *mx = get_field(sim, "mean_velocity_x"), *sx = get_field(sim, "sigma_x"),
           *sy = get_field(sim, "sigma_y"), *ke = get_field(sim, "kinetic_energy");
    assert_true(v[c] == 0.0 && w[c] == 0.0 && mx[c] == 0.0);
    assert_true(sx[c] == 1.0 && sy[c] == 0.5);
    ASSERT_NEAR(ke[c], 0.5 * mass * 2 * 1.25, 1e-15 * mass);
    assert_true(get_real(sim, "momentum_x") == 0.0 && get_real(sim, "momentum_y") == 0.0);
    free(v); free(w); free(mx); free(sx); free(sy); free(ke);
    OK(lpm_sim_step(sim, 1));
    double *count = get_field(sim, "count");
    /* q0 = 0: nothing stays; one particle each at (2.05, 2.05) +- (0.08, 0.04) m */
    ASSERT_NEAR(count[21 + (size_t)n * 20], 1.0, 1e-15);
    ASSERT_NEAR(count[19 + (size_t)n * 20], 1.0, 1e-15);
    assert_true(count[c] == 0.0);
    ASSERT_NEAR(sum(count, (size_t)n * n), 2.0, 1e-15);
    free(count);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* All velocities zero: q = 1/3 each, all c_k = 0; nothing moves, every velocity field is 0. */
static void test_all_at_rest(void **state) {
    (void)state;
    lpm_scene *scene = box_scene(8, 0.1);
    lpm_sim *sim = make_sim(scene);
    double x[3] = {0.21, 0.25, 0.29}, y[3] = {0.22, 0.24, 0.28}, vx[3] = {0, 0, 0}, vy[3] = {0, -0.0, 0};
    OK(lpm_sim_add_particles(sim, 3, x, y, NULL, vx, vy, NULL));
    size_t length = 0;
    OK(lpm_sim_step(sim, 3));
    double *before = snapshot(sim, &length);
    OK(lpm_sim_step(sim, 1));
    /* only time and steps move */
    const size_t n = cell_count(sim);
    before[n * ALL_FIELDS_COUNT + 0] = get_real(sim, "time");
    before[n * ALL_FIELDS_COUNT + 1] = get_real(sim, "steps");
    assert_unchanged(sim, before, length);
    const size_t c = cell_at(0.25, 0.25, 8);
    double *count = get_field(sim, "count"), *ke = get_field(sim, "kinetic_energy"),
           *theta = get_field(sim, "granular_temperature");
    ASSERT_NEAR(count[c], 3.0, 1e-15);
    assert_true(ke[c] == 0.0 && theta[c] == 0.0);
    free(count); free(ke); free(theta);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* N = 0: every field of an empty cell reads 0, also after a lump has passed through it. */
static void test_empty_cells_read_zero(void **state) {
    (void)state;
    lpm_scene *scene = box_scene(8, 0.1);
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "stokes");
    lpm_sim *sim = make_sim(scene);
    double x[2] = {0.25, 0.26}, y[2] = {0.35, 0.36}, vx[2] = {1.0, 0.7}, vy[2] = {0.3, -0.2};
    OK(lpm_sim_add_particles(sim, 2, x, y, NULL, vx, vy, NULL));
    OK(lpm_sim_step(sim, 2));
    const size_t n = cell_count(sim);
    double *count = get_field(sim, "count");
    const char *lump_fields[] = {"volume_fraction", "velocity_x", "velocity_y", "mean_velocity_x",
                                 "mean_velocity_y", "offset_x", "offset_y", "sigma_x", "sigma_y",
                                 "granular_temperature", "kinetic_energy"};
    for (size_t f = 0; f < sizeof lump_fields / sizeof *lump_fields; ++f) {
        double *values = get_field(sim, lump_fields[f]);
        for (size_t c = 0; c < n; ++c)
            if (count[c] == 0 && values[c] != 0) fail_msg("empty cell %zu: %s = %g", c, lump_fields[f], values[c]);
        free(values);
    }
    free(count);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mass_and_energy_conserved),
        cmocka_unit_test(test_identical_velocities_give_zero_sigma),
        cmocka_unit_test(test_zero_mean_velocity),
        cmocka_unit_test(test_all_at_rest),
        cmocka_unit_test(test_empty_cells_read_zero),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
