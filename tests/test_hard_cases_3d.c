/* The hard-case catalogue's rows that have a 3-D meaning (docs/hard-cases.md), on 3-D lattices:
 * stiff drag, all particles in one cell, huge velocities through every kind of side, bounces out
 * of the 8 corners, tiny lattices, a NaN/Inf arising in a step (rolled back), and dense packing
 * (100 Phi_p in one cell, a bed hit at 10 m/s, packing with collisions in both models). */
#include "support.h"

static int quick(void) { return getenv("LPM_TEST_QUICK") != NULL; } /* shorter runs, under valgrind */

static const char *const fields_3d[] = {"count", "volume_fraction", "velocity_x", "velocity_y", "velocity_z",
                                        "offset_x", "offset_y", "offset_z", "sigma_x", "sigma_y", "sigma_z",
                                        "granular_temperature", "drag_work", "fluid_force_z", "kinetic_energy"};
enum { FIELDS_3D = sizeof fields_3d / sizeof fields_3d[0] };

/* A cubic-celled 3-D scene with every side of one kind. */
static lpm_scene *scene_3d(int nx, int ny, int nz, double h, double dt, const char *sides) {
    lpm_scene *scene = make_scene_3d(nx, ny, nz, h, h, h, dt);
    set_sides_3d(scene, sides, sides, sides);
    return scene;
}

static void assert_sane_3d(const lpm_sim *sim, const char *what) {
    const size_t n = cell_count(sim);
    for (size_t f = 0; f < FIELDS_3D; ++f) {
        double *values = get_field(sim, fields_3d[f]);
        for (size_t c = 0; c < n; ++c) {
            if (!isfinite(values[c])) fail_msg("%s: %s[%zu] = %g", what, fields_3d[f], c, values[c]);
            if (f == 0 && values[c] < 0) fail_msg("%s: negative count", what);
        }
        free(values);
    }
    const double in = cells_total(sim), out = get_real(sim, "particles_out"), added = get_real(sim, "particles_added");
    if (!(fabs(in + out - added) <= 1e-12 * added))
        fail_msg("%s: in %.17g + out %.17g != added %.17g", what, in, out, added);
}

static double largest(const lpm_sim *sim, const char *field) {
    double *values = get_field(sim, field), most = 0;
    for (size_t c = 0; c < cell_count(sim); ++c) most = fmax(most, values[c]);
    free(values);
    return most;
}

/* dt = 100 to 10^4 tau_p: after one step a lump moves at u + tau_p g' exactly. */
static void test_stiff_drag(void **state) {
    (void)state;
    for (double ratio = 1e2; ratio <= 1e4; ratio *= 10) {
        const double tau = 0.01;
        lpm_scene *scene = scene_3d(6, 6, 6, 1, ratio * tau, "periodic");
        set_text(scene, "drag", "stokes");
        set_real(scene, "drag.tau", tau);
        set_text(scene, "gravity", "on");
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        const size_t n = cell_count(sim);
        double *u = calloc(n, sizeof *u), *zero = calloc(n, sizeof *zero);
        for (size_t c = 0; c < n; ++c) u[c] = 0.02;
        OK(lpm_sim_set_fluid_velocity(sim, n, zero, u, zero));
        double x[3] = {3.2, 3.4, 1.1}, y[3] = {3.3, 3.3, 2.2}, z[3] = {0.5, 4.5, 5.5};
        double vx[3] = {5, -4, 1}, vy[3] = {-2, 7, 0}, vz[3] = {3, 0, -9};
        OK(lpm_sim_add_particles(sim, 3, x, y, z, vx, vy, vz));
        OK(lpm_sim_step(sim, 5));
        assert_sane_3d(sim, "stiff drag");
        double *count = get_field(sim, "count"), *wy = get_field(sim, "velocity_y"), *wz = get_field(sim, "velocity_z");
        const double settling = (1 - 1000.0 / 2630) * -9.81 * tau;
        for (size_t c = 0; c < n; ++c)
            if (count[c] > 0) {
                ASSERT_NEAR(wy[c], 0.02, 1e-15);
                ASSERT_NEAR(wz[c], settling, 1e-15);
            }
        free(count); free(wy); free(wz); free(u); free(zero);
        lpm_sim_destroy(sim);
    }
}

/* 20 000 particles in one cell of a closed box, collisions in either model: nothing non-finite,
 * the energy never grows, the ledger holds. */
static void all_particles_in_one_cell(const char *model) {
    lpm_scene *scene = scene_3d(6, 6, 6, 0.01, 0.01, "wall");
    set_text(scene, "collisions", "on");
    set_text(scene, "collision.model", model);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    enum { COUNT = 20000 };
    static double p[6][COUNT];
    uint64_t seed = 9;
    for (int q = 0; q < COUNT; ++q) {
        for (int a = 0; a < 3; ++a) p[a][q] = 0.03 + 0.0099 * test_random(&seed);
        for (int a = 3; a < 6; ++a) p[a][q] = test_random(&seed) - 0.5;
    }
    OK(lpm_sim_add_particles(sim, COUNT, p[0], p[1], p[2], p[3], p[4], p[5]));
    assert_true(largest(sim, "count") == COUNT);
    double previous = get_real(sim, "kinetic_energy");
    for (int step = 0; step < (quick() ? 8 : 30); ++step) {
        OK(lpm_sim_step(sim, 1));
        assert_sane_3d(sim, "one cell");
        const double energy = get_real(sim, "kinetic_energy");
        assert_true(energy <= previous * (1 + 1e-12));
        previous = energy;
    }
    lpm_sim_destroy(sim);
}

static void test_all_particles_in_one_cell(void **state) {
    (void)state;
    all_particles_in_one_cell("paper");
    all_particles_in_one_cell("kinetic");
}

/* 10^6 m/s (10^8 cells a step) through periodic, wall and open sides, with a denormal. */
static void test_huge_velocities(void **state) {
    (void)state;
    const char *sides[] = {"periodic", "wall", "open"};
    for (int s = 0; s < 3; ++s) {
        lpm_scene *scene = scene_3d(7, 6, 5, 0.01, 0.01, sides[s]);
        set_real(scene, "boundary.restitution", s == 1 ? 0.999 : 1.0);
        set_text(scene, "drag", "stokes");
        set_text(scene, "collisions", "on");
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        double x[4] = {0.005, 0.005, 0.015, 0.01}, y[4] = {0.005, 0.005, 0.012, 0.01}, z[4] = {0.03, 0.01, 0.04, 0.02};
        double vx[4] = {1e6, -3e5, 7e5, 0}, vy[4] = {2e5, 1e6, -1e6, 1e-310}, vz[4] = {-1e6, 4e5, 1e6, 0};
        OK(lpm_sim_add_particles(sim, 4, x, y, z, vx, vy, vz));
        for (int step = 0; step < 5; ++step) {
            OK(lpm_sim_step(sim, 1));
            assert_sane_3d(sim, sides[s]);
        }
        lpm_sim_destroy(sim);
    }
}

/* Elastic walls, 200 cells a step along the body diagonals out of each of the 8 corner cells:
 * after 20 lattice lengths on every axis each lump is back in its corner, velocity unchanged. */
static void test_corner_bounces(void **state) {
    (void)state;
    lpm_scene *scene = scene_3d(10, 10, 10, 0.1, 1.0, "wall");
    set_real(scene, "boundary.restitution", 1.0);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    for (int k = 0; k < 8; ++k) {
        double x = k & 1 ? 0.95 : 0.05, y = k & 2 ? 0.95 : 0.05, z = k & 4 ? 0.95 : 0.05;
        double vx = k & 1 ? -20.0 : 20.0, vy = k & 2 ? -20.0 : 20.0, vz = k & 4 ? -20.0 : 20.0;
        OK(lpm_sim_add_particles(sim, 1, &x, &y, &z, &vx, &vy, &vz));
    }
    OK(lpm_sim_step(sim, 1));
    double *count = get_field(sim, "count"), *vz = get_field(sim, "velocity_z");
    for (int k = 0; k < 8; ++k) {
        const int cell = (k & 1 ? 9 : 0) + 10 * ((k & 2 ? 9 : 0) + 10 * (k & 4 ? 9 : 0));
        if (count[cell] != 1) fail_msg("corner %d: count %g", k, count[cell]);
        assert_true(vz[cell] == (k & 4 ? -20.0 : 20.0));
    }
    free(count); free(vz);
    lpm_sim_destroy(sim);
}

/* Lattices of one cell, and one cell thick along each axis, with each kind of side. */
static void test_tiny_lattices(void **state) {
    (void)state;
    const int shapes[][3] = {{1, 1, 1}, {1, 1, 17}, {17, 1, 1}, {1, 17, 1}};
    const char *kinds[] = {"periodic", "wall", "open"};
    for (int s = 0; s < 4; ++s)
        for (int k = 0; k < 3; ++k) {
            lpm_scene *scene = make_scene_3d(shapes[s][0], shapes[s][1], shapes[s][2], 0.1, 0.1, 0.1, 0.05);
            set_sides_3d(scene, kinds[k], kinds[(k + 1) % 3], kinds[(k + 2) % 3]);
            set_text(scene, "drag", "stokes");
            set_text(scene, "gravity", "on");
            set_text(scene, "diffusion", "on");
            set_real(scene, "diffusion.coefficient", 0.3);
            lpm_sim *sim = make_sim(scene);
            lpm_scene_destroy(scene);
            double x = 0.05, y = 0.05, z = 0.05, vx = 3, vy = -2, vz = 1;
            OK(lpm_sim_add_particles(sim, 1, &x, &y, &z, &vx, &vy, &vz));
            OK(lpm_sim_step(sim, 40));
            assert_sane_3d(sim, "tiny lattice");
            lpm_sim_destroy(sim);
        }
}

/* A fluid velocity whose u dt overflows: the step fails with LPM_ERROR_NUMERICAL and nothing changes. */
static void test_overflow_rolls_back(void **state) {
    (void)state;
    lpm_scene *scene = scene_3d(5, 4, 3, 0.1, 1.0, "periodic");
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", 1e-3);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x = 0.35, y = 0.25, z = 0.15, vx = 0.1, v = 0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, &z, &vx, &v, &v));
    OK(lpm_sim_step(sim, 2));
    const size_t n = cell_count(sim);
    double u[60], w[60];
    for (size_t c = 0; c < n; ++c) { u[c] = 1.7e308; w[c] = -1.7e308; }
    OK(lpm_sim_set_fluid_velocity(sim, n, u, u, w));
    double *before = get_field(sim, "offset_z"), *count = get_field(sim, "count");
    REFUSED(LPM_ERROR_NUMERICAL, "rolled back", lpm_sim_step(sim, 3));
    double *after = get_field(sim, "offset_z"), *count_after = get_field(sim, "count");
    assert_memory_equal(before, after, n * sizeof *before);
    assert_memory_equal(count, count_after, n * sizeof *count);
    assert_true(get_real(sim, "steps") == 2);
    free(before); free(after); free(count); free(count_after);
    lpm_sim_destroy(sim);
}

/* ---- dense packing ----------------------------------------------------------------------------- */

/* 1 mm beads in 1 cm cells: a cell holds 0.64 / (pi 1e-9 / 6 / 1e-6) = 1222 particles at Phi_p. */
static double capacity_3d(void) { return 0.64 / (M_PI * 1e-9 / 6 / 1e-6); }

static lpm_scene *packing_scene_3d(int nx, int ny, int nz, double dt) {
    lpm_scene *scene = scene_3d(nx, ny, nz, 0.01, dt, "wall");
    set_real(scene, "particle.diameter", 1e-3);
    set_text(scene, "packing", "on");
    set_text(scene, "drag", "stokes");
    return scene;
}

static void run_packed_3d(lpm_sim *sim, int steps, const char *what) {
    for (int step = 0; step < steps; ++step) {
        OK(lpm_sim_step(sim, 1));
        const double phi = largest(sim, "volume_fraction");
        if (!(phi <= 0.64 * (1 + 1e-12))) fail_msg("%s, step %d: phi %.17g above the limit", what, step, phi);
        assert_sane_3d(sim, what);
    }
}

/* 100 Phi_p put into one cell (with and without gravity): below the limit from the next step on. */
static void test_packing_hundred_times_the_limit(void **state) {
    (void)state;
    for (int gravity = 0; gravity < 2; ++gravity) {
        lpm_scene *scene = packing_scene_3d(10, 10, 10, 0.01);
        if (gravity) set_text(scene, "gravity", "on");
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        double x = 0.055, y = 0.055, z = 0.055, vx = 0.1, vy = 0, vz = -0.05, w = 100 * capacity_3d();
        OK(lpm_sim_add_parcels(sim, 1, &x, &y, &z, &vx, &vy, &vz, &w));
        run_packed_3d(sim, 10, gravity ? "100 Phi_p, gravity" : "100 Phi_p");
        lpm_sim_destroy(sim);
    }
}

/* A bed at Phi_p on the bottom wall hit by a cloud thrown down at 10 m/s, 2 and 10 cells a step. */
static void test_packing_bed_hit_at_10_m_per_s(void **state) {
    (void)state;
    const double steps_dt[] = {0.002, 0.01};
    for (int k = 0; k < 2; ++k) {
        lpm_scene *scene = packing_scene_3d(6, 6, 16, steps_dt[k]);
        set_text(scene, "gravity", "on");
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        enum { BED = 6 * 6 * 3, CLOUD = 6 * 6 * 3 };
        double x[BED + CLOUD], y[BED + CLOUD], z[BED + CLOUD], v[BED + CLOUD], vz[BED + CLOUD], w[BED + CLOUD];
        for (int q = 0; q < BED + CLOUD; ++q) {
            const int layer = q / 36 + (q < BED ? 0 : 9);
            x[q] = (q % 6 + 0.5) * 0.01;
            y[q] = (q / 6 % 6 + 0.5) * 0.01;
            z[q] = (layer + 0.5) * 0.01;
            v[q] = 0;
            vz[q] = q < BED ? 0 : -10;
            w[q] = q < BED ? capacity_3d() : 0.3 * capacity_3d();
        }
        OK(lpm_sim_add_parcels(sim, BED + CLOUD, x, y, z, v, v, vz, w));
        run_packed_3d(sim, quick() ? 15 : 60, k ? "bed hit at 10 m/s, 10 cells a step" : "bed hit at 10 m/s, 2 cells a step");
        lpm_sim_destroy(sim);
    }
}

/* A suspension at phi = 0.35 settling onto the bottom wall with collisions, in both models
 * (the paper's with paper dispersion, the kinetic form with conservative dispersion). */
static void test_packing_with_collisions(void **state) {
    (void)state;
    const char *models[] = {"paper", "kinetic"}, *dispersions[] = {"paper", "conservative"};
    for (int m = 0; m < 2; ++m) {
        lpm_scene *scene = packing_scene_3d(5, 5, 12, 0.004);
        set_text(scene, "gravity", "on");
        set_text(scene, "drag", "schiller-naumann");
        set_real(scene, "boundary.restitution", 0.8);
        set_text(scene, "collisions", "on");
        set_text(scene, "collision.model", models[m]);
        set_text(scene, "dispersion", dispersions[m]);
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        enum { COUNT = 5 * 5 * 6 * 4 };
        double p[6][COUNT], w[COUNT];
        uint64_t seed = 17;
        for (int q = 0; q < COUNT; ++q) {
            const int cell = q / 4;
            p[0][q] = (cell % 5 + 0.02 + 0.96 * test_random(&seed)) * 0.01;
            p[1][q] = (cell / 5 % 5 + 0.02 + 0.96 * test_random(&seed)) * 0.01;
            p[2][q] = (cell / 25 + 6 + 0.02 + 0.96 * test_random(&seed)) * 0.01;
            for (int a = 3; a < 6; ++a) p[a][q] = 0.4 * (test_random(&seed) - 0.5);
            w[q] = 0.35 / 0.64 * capacity_3d() / 4;
        }
        OK(lpm_sim_add_parcels(sim, COUNT, p[0], p[1], p[2], p[3], p[4], p[5], w));
        run_packed_3d(sim, quick() ? 30 : 150, models[m]);
        assert_true(get_real(sim, "collision_work_total") < 0);
        lpm_sim_destroy(sim);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stiff_drag),
        cmocka_unit_test(test_all_particles_in_one_cell),
        cmocka_unit_test(test_huge_velocities),
        cmocka_unit_test(test_corner_bounces),
        cmocka_unit_test(test_tiny_lattices),
        cmocka_unit_test(test_overflow_rolls_back),
        cmocka_unit_test(test_packing_hundred_times_the_limit),
        cmocka_unit_test(test_packing_bed_hit_at_10_m_per_s),
        cmocka_unit_test(test_packing_with_collisions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
