/* The paper's own accounting of the collision work (docs/model.md §4, collision_work.accounting):
 * `estimate` books W_c = (N_c/2) x one pair's loss with N_c as the rate predicts, not capped at N;
 * the state is updated exactly as under `applied`; collision_work_excess says, per cell, how far
 * |W_c| exceeds the kinetic energy the cell held before its collisions. */
#include "support.h"

static const double diameter = 0.004, density = 2630;

/* One 0.1 m x 0.1 m cell (walls all round), dt = 1 s, frictionless pairs with the `averaged` normal, so that
 * one pair's loss has a closed form; `count` particles with two velocities. */
static lpm_sim *one_cell(const char *accounting, int count, double restitution) {
    lpm_scene *scene = make_scene(1, 1, 0.1, 0.1, 1.0);
    set_all_sides(scene, "wall");
    set_text(scene, "collisions", "on");
    set_text(scene, "collision.normal", "averaged");
    set_real(scene, "collision.friction", 0);
    set_real(scene, "collision.restitution", restitution);
    set_text(scene, "collision_work.accounting", accounting);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x[400], y[400], vx[400], vy[400];
    assert_true(count <= 400);
    for (int p = 0; p < count; ++p) {
        x[p] = 0.01 + 0.08 * (p % 20) / 19.0;
        y[p] = 0.01 + 0.08 * (p / 20) / 19.0;
        vx[p] = p % 2 ? 0.3 : -0.1;
        vy[p] = p % 3 ? 0.05 : 0.2;
    }
    OK(lpm_sim_add_particles(sim, (size_t)count, x, y, NULL, vx, vy, NULL));
    return sim;
}

static double field_at(const lpm_sim *sim, const char *name, size_t cell) {
    double *values = get_field(sim, name);
    const double value = values[cell];
    free(values);
    return value;
}

/* The cell's W_c computed by hand from its lump [2.13-2.18], the rate [3.12]-[3.13] with g0_a
 * [3.5], and the averaged pair loss: c6,7 = c-bar -+ (1/2) sqrt(1 - lambda) g, so one pair loses
 * (m/4) lambda |g|^2, with lambda = (2/3)(1 - e^2) for frictionless spheres in 2-D. */
static double hand_work(const lpm_sim *sim, double restitution, int capped, double *predicted_out) {
    const double V[2] = {field_at(sim, "velocity_x", 0), field_at(sim, "velocity_y", 0)};
    const double sigma[2] = {field_at(sim, "sigma_x", 0), field_at(sim, "sigma_y", 0)};
    const double N = field_at(sim, "count", 0);
    const double speed = sqrt(V[0] * V[0] + V[1] * V[1]);
    double c[2][2];
    for (int k = 0; k < 2; ++k) { /* c1 = V + sigma, c2 = V - sigma, each rescaled to |V| [2.18] */
        const double sign = k == 0 ? 1.0 : -1.0;
        const double d[2] = {V[0] + sign * sigma[0], V[1] + sign * sigma[1]};
        const double length = sqrt(d[0] * d[0] + d[1] * d[1]);
        c[k][0] = d[0] * speed / length;
        c[k][1] = d[1] * speed / length;
    }
    const double g2 = (c[0][0] - c[1][0]) * (c[0][0] - c[1][0]) + (c[0][1] - c[1][1]) * (c[0][1] - c[1][1]);
    const double area = 0.1 * 0.1, dt = 1.0, n = N / area;
    const double phi = N * M_PI * diameter * diameter / (4 * area);
    const double g0 = 1.0 / (1.0 - cbrt(phi / 0.64));
    const double theta = (sigma[0] * sigma[0] + sigma[1] * sigma[1]) / 2;
    const double rate = 2 * n * n * diameter * diameter * g0 * sqrt(2 * M_PI * 2 * theta); /* [3.12] */
    const double predicted = rate * area * dt;                                           /* [3.13] */
    if (predicted_out) *predicted_out = predicted;
    const double colliding = capped && predicted > N ? N : predicted;
    const double mass = density * M_PI * diameter * diameter * diameter / 6;
    const double lambda = (2.0 / 3.0) * (1 - restitution * restitution);
    return -(colliding / 2) * (mass / 4) * lambda * g2;
}

static void test_estimate_is_the_uncapped_pair_loss(void **state) {
    (void)state;
    const double e = 0.1;
    lpm_sim *estimate = one_cell("estimate", 400, e), *applied = one_cell("applied", 400, e);
    double predicted = 0;
    const double by_hand = hand_work(estimate, e, 0, &predicted);
    const double by_hand_capped = hand_work(applied, e, 1, NULL);
    const double N = field_at(estimate, "count", 0);
    const double energy_before = field_at(estimate, "kinetic_energy", 0);
    assert_true(predicted > 2 * N); /* a dense cell: the rate predicts more colliding particles than N */
    assert_true(-by_hand > energy_before); /* and books more energy than the cell holds */
    OK(lpm_sim_step(estimate, 1));
    OK(lpm_sim_step(applied, 1));
    ASSERT_NEAR(field_at(estimate, "collision_work", 0), by_hand, 1e-12 * fabs(by_hand));
    ASSERT_NEAR(field_at(applied, "collision_work", 0), by_hand_capped, 1e-12 * fabs(by_hand_capped));
    /* the state used N_c = N in both; only the booked work differs, by predicted / N */
    assert_true(field_at(estimate, "collision_count", 0) == N);
    ASSERT_NEAR(field_at(estimate, "collision_work", 0) / field_at(applied, "collision_work", 0), predicted / N,
                1e-12 * predicted / N);
    ASSERT_NEAR(field_at(estimate, "collision_work_excess", 0), -by_hand - energy_before, 1e-12 * -by_hand);
    assert_true(field_at(applied, "collision_work_excess", 0) == 0);
    assert_true(-field_at(applied, "collision_work", 0) <= energy_before);
    lpm_sim_destroy(estimate);
    lpm_sim_destroy(applied);
}

static void test_estimate_equals_applied_when_the_cap_does_not_bind(void **state) {
    (void)state;
    lpm_sim *estimate = one_cell("estimate", 6, 0.5), *applied = one_cell("applied", 6, 0.5);
    double predicted = 0;
    hand_work(estimate, 0.5, 0, &predicted);
    assert_true(predicted > 0 && predicted < field_at(estimate, "count", 0));
    OK(lpm_sim_step(estimate, 1));
    OK(lpm_sim_step(applied, 1));
    const double a = field_at(estimate, "collision_work", 0), b = field_at(applied, "collision_work", 0);
    assert_true(a < 0);
    assert_memory_equal(&a, &b, sizeof a); /* the same bits */
    assert_true(field_at(estimate, "collision_work_excess", 0) == 0);
    lpm_sim_destroy(estimate);
    lpm_sim_destroy(applied);
}

/* A dense patch on a lattice, as in the paper's experiment: several cells above and below the cap. */
static lpm_sim *patch(const char *accounting) {
    lpm_scene *scene = make_scene(24, 24, 5.0 / 151, 5.0 / 151, 1.0);
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", 2.34);
    set_text(scene, "integrator", "euler");
    set_text(scene, "collisions", "on");
    set_text(scene, "collision_work.accounting", accounting);
    set_real(scene, "collision.restitution", 0.3);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    enum { COUNT = 7600 }; /* phi about 0.6 in the patch's inner cells */
    static double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
    uint64_t seed = 3;
    for (int p = 0; p < COUNT; ++p) {
        x[p] = 0.2 + 0.4 * test_random(&seed);
        y[p] = 0.2 + 0.4 * test_random(&seed);
        const double psi = (2 * test_random(&seed) - 1) * M_PI / 3;
        vx[p] = 0.1 * cos(psi);
        vy[p] = 0.1 * sin(psi);
    }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
    return sim;
}

static void test_state_is_the_same_and_the_excess_is_what_the_cell_lacked(void **state) {
    (void)state;
    lpm_sim *estimate = patch("estimate"), *applied = patch("applied");
    const size_t n = cell_count(estimate);
    for (int step = 0; step < 3; ++step) {
        double *energy_before = get_field(applied, "kinetic_energy");
        OK(lpm_sim_step(estimate, 1));
        OK(lpm_sim_step(applied, 1));
        /* every field but the booked work has the same bits */
        for (size_t f = 0; f < ALL_FIELDS_COUNT; ++f) {
            if (!strcmp(all_fields[f], "collision_work")) continue;
            double *a = get_field(estimate, all_fields[f]), *b = get_field(applied, all_fields[f]);
            if (memcmp(a, b, n * sizeof *a) != 0) fail_msg("step %d: field %s differs", step, all_fields[f]);
            free(a);
            free(b);
        }
        double *we = get_field(estimate, "collision_work"), *wa = get_field(applied, "collision_work");
        double *excess = get_field(estimate, "collision_work_excess");
        double *applied_excess = get_field(applied, "collision_work_excess");
        int exceeding = 0, colliding = 0;
        for (size_t c = 0; c < n; ++c) {
            assert_true(applied_excess[c] == 0);
            /* applied: the collisions never remove more than the cell held */
            assert_true(-wa[c] <= energy_before[c] * (1 + 1e-12));
            assert_true(we[c] <= wa[c]); /* |estimate| >= |applied| */
            const double expected = fmax(-we[c] - energy_before[c], 0);
            ASSERT_NEAR(excess[c], expected, 1e-12 * energy_before[c] + 1e-300);
            colliding += wa[c] < 0;
            exceeding += excess[c] > 0;
        }
        assert_true(colliding > 20);
        print_message("step %d: %d colliding cells, %d with excess\n", step, colliding, exceeding);
        assert_true(exceeding > 0); /* the dense cells: the estimate books more than they had */
        assert_true(exceeding < colliding);
        free(energy_before); free(we); free(wa); free(excess); free(applied_excess);
        /* the totals book the same sums as the fields */
        assert_true(get_real(estimate, "collision_work_total") < get_real(applied, "collision_work_total"));
    }
    lpm_sim_destroy(estimate);
    lpm_sim_destroy(applied);
}

static void test_estimate_survives_a_restart(void **state) {
    (void)state;
    lpm_sim *sim = patch("estimate");
    OK(lpm_sim_step(sim, 1));
    size_t size = 0;
    OK(lpm_sim_save(sim, NULL, 0, &size));
    void *bytes = malloc(size);
    OK(lpm_sim_save(sim, bytes, size, &size));
    lpm_sim *loaded = NULL;
    OK(lpm_sim_load(bytes, size, &loaded));
    double *a = get_field(sim, "collision_work_excess"), *b = get_field(loaded, "collision_work_excess");
    assert_memory_equal(a, b, cell_count(sim) * sizeof *a);
    free(a);
    free(b);
    OK(lpm_sim_step(sim, 2));
    OK(lpm_sim_step(loaded, 2));
    size_t length = 0;
    double *expected = snapshot(sim, &length);
    assert_unchanged(loaded, expected, length);
    free(bytes);
    lpm_sim_destroy(sim);
    lpm_sim_destroy(loaded);
}

static void test_refused_with_the_kinetic_model(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(4, 4, 0.1, 0.1, 0.01);
    set_text(scene, "collisions", "on");
    set_text(scene, "collision.model", "kinetic");
    set_text(scene, "collision_work.accounting", "estimate");
    lpm_sim *sim = NULL;
    REFUSED(LPM_ERROR_INCOMPATIBLE, "collision_work.accounting", lpm_sim_create(scene, &sim));
    assert_null(sim);
    set_text(scene, "collision_work.accounting", "applied");
    OK(lpm_sim_create(scene, &sim));
    double *excess = get_field(sim, "collision_work_excess");
    for (size_t c = 0; c < cell_count(sim); ++c) assert_true(excess[c] == 0);
    free(excess);
    lpm_sim_destroy(sim);
    REFUSED(LPM_ERROR_INVALID_VALUE, "collision_work.accounting",
            lpm_scene_set(scene, "collision_work.accounting", "uncapped"));
    lpm_scene_destroy(scene);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_estimate_is_the_uncapped_pair_loss),
        cmocka_unit_test(test_estimate_equals_applied_when_the_cap_does_not_bind),
        cmocka_unit_test(test_state_is_the_same_and_the_excess_is_what_the_cell_lacked),
        cmocka_unit_test(test_estimate_survives_a_restart),
        cmocka_unit_test(test_refused_with_the_kinetic_model),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
