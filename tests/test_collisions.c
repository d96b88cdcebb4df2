/* Collisions through the C API [MODEL §4]: N_c = 0 is bit-identical to no collisions, the
 * collision work is exactly the kinetic energy lost, the kinetic form keeps momentum, capped and
 * overpacked cells stay finite and never go negative. */
#include "support.h"

/* A random cloud in [0.5, 1.5]^2 with velocity spread `spread` about (0.1, 0), or all particles
 * at exactly that velocity when spread = 0. */
static void add_cloud(lpm_sim *sim, int count, double spread, uint64_t seed) {
    double *x = malloc(count * sizeof *x), *y = malloc(count * sizeof *y);
    double *vx = malloc(count * sizeof *vx), *vy = malloc(count * sizeof *vy);
    for (int p = 0; p < count; ++p) {
        x[p] = 0.5 + test_random(&seed);
        y[p] = 0.5 + test_random(&seed);
        vx[p] = 0.1 + spread * (test_random(&seed) - 0.5);
        vy[p] = spread * (test_random(&seed) - 0.5);
    }
    OK(lpm_sim_add_particles(sim, (size_t)count, x, y, NULL, vx, vy, NULL));
    free(x); free(y); free(vx); free(vy);
}

static lpm_scene *cloud_scene(double dt) {
    lpm_scene *scene = make_scene(20, 20, 0.1, 0.1, dt);
    set_all_sides(scene, "periodic");
    return scene;
}

/* No spread anywhere: theta = 0, N_c = 0, and the step is the collision-free one, bit for bit. */
static void test_no_collisions_is_bit_identical(void **state) {
    (void)state;
    const char *models[] = {"paper", "kinetic"};
    for (int m = 0; m < 2; ++m) {
        lpm_scene *off = cloud_scene(0.1), *on = cloud_scene(0.1);
        for (int i = 0; i < 2; ++i) {
            lpm_scene *scene = i ? on : off;
            set_text(scene, "gravity", "on");
            set_text(scene, "drag", "stokes");
            set_real(scene, "drag.tau", 0.2);
        }
        set_text(on, "collisions", "on");
        set_text(on, "collision.model", models[m]);
        lpm_sim *a = make_sim(off), *b = make_sim(on);
        add_cloud(a, 3000, 0.0, 3);
        add_cloud(b, 3000, 0.0, 3);
        OK(lpm_sim_step(a, 25));
        OK(lpm_sim_step(b, 25));
        size_t length = 0;
        double *expected = snapshot(a, &length);
        assert_unchanged(b, expected, length);
        lpm_sim_destroy(a); lpm_sim_destroy(b);
        lpm_scene_destroy(off); lpm_scene_destroy(on);
    }
}

static double sum_field(const lpm_sim *sim, const char *name) {
    double *values = get_field(sim, name), total = 0;
    for (size_t c = 0; c < cell_count(sim); ++c) total += values[c];
    free(values);
    return total;
}

/* With no forces and periodic sides, the kinetic energy changes only by the collision work:
 * E(after) - E(before) = sum of collision_work, every step, for every model and reading. */
static void test_collision_work_is_energy_lost(void **state) {
    (void)state;
    const char *settings[][5] = {{"paper", "paper", "paper", "paper", "ballistic"},
                                 {"paper", "kinetic", "paper", "paper", "ballistic"},
                                 {"paper", "paper", "averaged", "paper", "ballistic"},
                                 {"kinetic", "paper", "paper", "paper", "ballistic"},
                                 {"kinetic", "paper", "paper", "conservative", "ballistic"},
                                 {"kinetic", "paper", "paper", "conservative", "collisional"},
                                 {"kinetic", "paper", "paper", "paper", "collisional"}};
    for (int s = 0; s < 7; ++s) {
        lpm_scene *scene = cloud_scene(0.05);
        set_text(scene, "collisions", "on");
        set_text(scene, "collision.model", settings[s][0]);
        set_text(scene, "collision.rate", settings[s][1]);
        set_text(scene, "collision.normal", settings[s][2]);
        set_text(scene, "dispersion", settings[s][3]);
        set_text(scene, "collision.transport", settings[s][4]);
        lpm_sim *sim = make_sim(scene);
        add_cloud(sim, 20000, 0.2, 4);
        double lost = 0;
        for (int step = 0; step < 30; ++step) {
            const double before = get_real(sim, "kinetic_energy");
            OK(lpm_sim_step(sim, 1));
            const double after = get_real(sim, "kinetic_energy"), work = sum_field(sim, "collision_work");
            if (!(fabs(after - before - work) <= 1e-12 * before))
                fail_msg("%s/%s/%s/%s step %d: dE = %.17g, W_c = %.17g", settings[s][0], settings[s][1],
                         settings[s][2], settings[s][3], step, after - before, work);
            assert_true(work <= 0 && after <= before * (1 + 1e-15));
            lost += work;
        }
        ASSERT_NEAR(get_real(sim, "collision_work_total"), lost, 1e-12 * fabs(lost));
        assert_true(lost < 0);
        print_message("%s model, rate %s, normal %s, %s dispersion, %s transport: %.3g J lost in 30 steps\n",
                      settings[s][0], settings[s][1], settings[s][2], settings[s][3], settings[s][4], -lost);
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
}

/* The kinetic form with conservative dispersion keeps momentum exactly (cell by cell in the
 * collision stage, and through the recombination). */
static void test_kinetic_form_keeps_momentum(void **state) {
    (void)state;
    lpm_scene *scene = cloud_scene(0.05);
    set_text(scene, "collisions", "on");
    set_text(scene, "collision.model", "kinetic");
    set_text(scene, "dispersion", "conservative");
    lpm_sim *sim = make_sim(scene);
    add_cloud(sim, 20000, 0.3, 5);
    const double px = get_real(sim, "momentum_x"), py = get_real(sim, "momentum_y");
    const double scale = fabs(px) + fabs(py);
    for (int step = 0; step < 50; ++step) {
        OK(lpm_sim_step(sim, 1));
        ASSERT_NEAR(get_real(sim, "momentum_x"), px, 1e-12 * scale);
        ASSERT_NEAR(get_real(sim, "momentum_y"), py, 1e-12 * scale);
    }
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* collision.transport = collisional draws each quasi-particle's displacement towards the cell's
 * mean one by sqrt(2 (x - 1 + e^-x)) / x, x = (1 + e) omega dt / D (docs/model.md §3). One hot,
 * collisional cell (e = 1 and no friction, so theta is not cooled) in an open lattice, one step:
 * its 2D+1 pieces land in cells of their own, so the mass's second moment about its centroid is
 * exactly the pieces' spread: the collisional one is the ballistic one times the factor squared,
 * the centroid and the momentum are the same. A paper-model scene is refused. */
static void cloud_moments(const lpm_sim *sim, double h, double centroid[2], double *spread) {
    double *count = get_field(sim, "count"), *ox = get_field(sim, "offset_x"), *oy = get_field(sim, "offset_y");
    const size_t nx = (size_t)get_real(sim, "nx");
    double n = 0, sx = 0, sy = 0;
    for (size_t c = 0; c < cell_count(sim); ++c) {
        n += count[c];
        sx += count[c] * ((double)(c % nx) * h + ox[c]);
        sy += count[c] * ((double)(c / nx) * h + oy[c]);
    }
    centroid[0] = sx / n;
    centroid[1] = sy / n;
    double sxx = 0;
    for (size_t c = 0; c < cell_count(sim); ++c) {
        const double x = (double)(c % nx) * h + ox[c] - centroid[0], y = (double)(c / nx) * h + oy[c] - centroid[1];
        sxx += count[c] * (x * x + y * y);
    }
    *spread = sxx / n;
    free(count); free(ox); free(oy);
}

static void test_collisional_transport(void **state) {
    (void)state;
    const char *transports[] = {"ballistic", "collisional"};
    const double h = 0.01, e = 1.0;
    enum { COUNT = 1000, SIDE = 81 };
    static double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
    uint64_t seed = 17;
    for (int p = 0; p < COUNT; ++p) { /* in the centre cell, velocity spread about 1 m/s */
        x[p] = (SIDE / 2 + 0.05 + 0.9 * test_random(&seed)) * h;
        y[p] = (SIDE / 2 + 0.05 + 0.9 * test_random(&seed)) * h;
        vx[p] = 0.2 + 3.4 * (test_random(&seed) - 0.5);
        vy[p] = -0.1 + 3.4 * (test_random(&seed) - 0.5);
    }
    double centroid[2][2], spread[2], colliding = 0, momentum[2] = {0, 0};
    for (int t = 0; t < 2; ++t) {
        lpm_scene *scene = make_scene(SIDE, SIDE, h, h, 0.2);
        set_all_sides(scene, "open");
        set_real(scene, "particle.diameter", 1e-4);
        set_text(scene, "collisions", "on");
        set_text(scene, "collision.model", "kinetic");
        set_real(scene, "collision.restitution", e);
        set_real(scene, "collision.friction", 0);
        set_text(scene, "dispersion", "conservative");
        set_text(scene, "collision.transport", transports[t]);
        lpm_sim *sim = make_sim(scene);
        OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
        OK(lpm_sim_step(sim, 1));
        ASSERT_NEAR(cells_total(sim), COUNT, 1e-9); /* nothing left the lattice */
        double *count = get_field(sim, "collision_count"), total = 0;
        for (size_t c = 0; c < cell_count(sim); ++c) total += count[c];
        free(count);
        if (t == 1) ASSERT_NEAR(total, colliding, 1e-12 * colliding); /* the same collision stage */
        colliding = total;
        cloud_moments(sim, h, centroid[t], &spread[t]);
        if (t == 1) {
            ASSERT_NEAR(get_real(sim, "momentum_x"), momentum[0], 1e-13 * fabs(momentum[0]));
            ASSERT_NEAR(get_real(sim, "momentum_y"), momentum[1], 1e-13 * fabs(momentum[1]));
        }
        momentum[0] = get_real(sim, "momentum_x");
        momentum[1] = get_real(sim, "momentum_y");
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
    const double xx = (1 + e) / 2 * colliding / COUNT; /* omega dt = N_c / N in the kinetic model */
    const double factor = sqrt(2 * (xx - 1 + exp(-xx))) / xx;
    print_message("omega_D dt = %.4g: spread %.6g m^2 (ballistic), %.6g (collisional), ratio %.12f against %.12f\n", xx,
                  spread[0], spread[1], spread[1] / spread[0], factor * factor);
    assert_true(xx > 10 && factor < 0.5); /* a collisional cell: the test means something */
    ASSERT_NEAR(spread[1] / spread[0], factor * factor, 1e-9);
    ASSERT_NEAR(centroid[1][0], centroid[0][0], 1e-13);
    ASSERT_NEAR(centroid[1][1], centroid[0][1], 1e-13);
    lpm_scene *scene = cloud_scene(0.05);
    set_text(scene, "collisions", "on");
    set_text(scene, "collision.model", "paper");
    set_text(scene, "collision.transport", "collisional");
    lpm_sim *sim = NULL;
    assert_int_equal(lpm_sim_create(scene, &sim), LPM_ERROR_INCOMPATIBLE);
    assert_non_null(strstr(lpm_last_error(), "collision.transport"));
    assert_null(sim);
    lpm_scene_destroy(scene);
}

/* Dense and overpacked cells (phi far beyond Phi, g0 at its clamp, N_c capped at N): every field
 * stays finite, no count goes negative, nothing is lost. */
static void test_overpacked_cells_stay_defined(void **state) {
    (void)state;
    const char *radials[] = {"g0_a", "g0_b", "g0_c", "g0_h", "g0_cs"};
    const char *models[] = {"paper", "kinetic"};
    for (int r = 0; r < 5; ++r)
        for (int m = 0; m < 2; ++m) {
            lpm_scene *scene = make_scene(4, 4, 0.01, 0.01, 0.01); /* 1 cm cells */
            set_all_sides(scene, "periodic");
            set_text(scene, "collisions", "on");
            set_text(scene, "collision.radial", radials[r]);
            set_text(scene, "collision.model", models[m]);
            set_text(scene, "drag", "stokes");
            lpm_sim *sim = make_sim(scene);
            enum { COUNT = 4000 }; /* phi up to ~20 in the fullest cell */
            static double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
            uint64_t seed = 6;
            for (int p = 0; p < COUNT; ++p) {
                x[p] = 0.015 + 0.01 * test_random(&seed);
                y[p] = 0.015 + 0.01 * test_random(&seed) * (p % 2);
                vx[p] = test_random(&seed) - 0.5;
                vy[p] = test_random(&seed) - 0.5;
            }
            OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
            /* the most colliding particles of a cell over the steps: a stiff g0 (g0_cs reaches
             * 5e17 at its clamp) cools a cell to theta = 0 exactly within a step, and a cold cell
             * has no collisions in the steps that follow */
            double most = 0;
            for (int step = 0; step < 5; ++step) {
                OK(lpm_sim_step(sim, 1));
                double *colliding = get_field(sim, "collision_count");
                for (int c = 0; c < 16; ++c) if (colliding[c] > most) most = colliding[c];
                free(colliding);
                for (size_t f = 0; f < ALL_FIELDS_COUNT; ++f) {
                    double *values = get_field(sim, all_fields[f]);
                    for (int c = 0; c < 16; ++c) {
                        if (!isfinite(values[c])) fail_msg("%s/%s: %s not finite", radials[r], models[m], all_fields[f]);
                        if (f == 0 && values[c] < 0) fail_msg("negative count");
                    }
                    free(values);
                }
                ASSERT_NEAR(get_real(sim, "particles"), COUNT, 1e-12 * COUNT);
            }
            if (!(most > 0)) fail_msg("%s/%s: no collisions", radials[r], models[m]);
            lpm_sim_destroy(sim);
            lpm_scene_destroy(scene);
        }
}

/* The same scene and seed give bit-identical results. */
static void test_repeatable(void **state) {
    (void)state;
    lpm_scene *scene = cloud_scene(0.05);
    set_text(scene, "collisions", "on");
    lpm_sim *a = make_sim(scene), *b = make_sim(scene);
    add_cloud(a, 5000, 0.2, 8);
    add_cloud(b, 5000, 0.2, 8);
    OK(lpm_sim_step(a, 20));
    OK(lpm_sim_step(b, 20));
    size_t length = 0;
    double *expected = snapshot(a, &length);
    assert_unchanged(b, expected, length);
    lpm_sim_destroy(a); lpm_sim_destroy(b);
    lpm_scene_destroy(scene);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_no_collisions_is_bit_identical),
        cmocka_unit_test(test_collision_work_is_energy_lost),
        cmocka_unit_test(test_kinetic_form_keeps_momentum),
        cmocka_unit_test(test_collisional_transport),
        cmocka_unit_test(test_overpacked_cells_stay_defined),
        cmocka_unit_test(test_repeatable),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
