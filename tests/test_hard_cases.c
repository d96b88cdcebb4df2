/* Hard cases stay numerically stable (docs/hard-cases.md): stiff and nonlinear drag, dense and
 * overpacked cells, degenerate and huge velocities, long displacements, extreme scales and tiny
 * lattices, long dissipative runs; a NaN/Inf arising inside a step fails the call and rolls it
 * back; dense packing (packing = on) at its edges. Set LPM_TEST_QUICK=1 to shorten the long run (used under valgrind). */
#include "support.h"

static void walls(lpm_scene *scene, double restitution) {
    set_all_sides(scene, "wall");
    set_real(scene, "boundary.restitution", restitution);
}

/* Every field finite, counts >= 0, collision work <= 0. */
static void assert_sane(const lpm_sim *sim, const char *what) {
    const size_t n = cell_count(sim);
    for (size_t f = 0; f < ALL_FIELDS_COUNT; ++f) {
        double *values = get_field(sim, all_fields[f]);
        for (size_t c = 0; c < n; ++c) {
            if (!isfinite(values[c])) fail_msg("%s: %s[%zu] = %g", what, all_fields[f], c, values[c]);
            if (!strcmp(all_fields[f], "count") && values[c] < 0) fail_msg("%s: negative count", what);
            if (!strcmp(all_fields[f], "collision_work") && values[c] > 0) fail_msg("%s: W_c > 0", what);
        }
        free(values);
    }
    for (size_t s = 0; s < ALL_SCALARS_COUNT; ++s)
        if (!isfinite(get_real(sim, all_scalars[s]))) fail_msg("%s: scalar %s not finite", what, all_scalars[s]);
}

static void assert_audit(const lpm_sim *sim, const char *what) {
    const double in = cells_total(sim), out = get_real(sim, "particles_out"),
                 added = get_real(sim, "particles_added");
    if (!(fabs(in + out - added) <= 1e-12 * added))
        fail_msg("%s: in %.17g + out %.17g != added %.17g", what, in, out, added);
}

/* ---- stiff and nonlinear drag ---------------------------------------------------------------- */

static void test_stiff_drag(void **state) {
    (void)state;
    for (double ratio = 1e2; ratio <= 1e4; ratio *= 10) {
        const double tau = 0.01;
        lpm_scene *scene = make_scene(16, 16, 1, 1, ratio * tau);
        set_all_sides(scene, "periodic");
        set_text(scene, "drag", "stokes");
        set_real(scene, "drag.tau", tau);
        set_text(scene, "gravity", "on");
        set_text(scene, "collisions", "on");
        lpm_sim *sim = make_sim(scene);
        size_t n = cell_count(sim);
        double *u = calloc(n, sizeof *u), *w = calloc(n, sizeof *w);
        for (size_t c = 0; c < n; ++c) u[c] = 0.02;
        OK(lpm_sim_set_fluid_velocity(sim, n, u, w, NULL));
        double x[3] = {3.2, 3.4, 8.1}, y[3] = {3.3, 3.3, 2.2}, vx[3] = {5, -4, 1}, vy[3] = {-2, 7, 0};
        OK(lpm_sim_add_particles(sim, 3, x, y, NULL, vx, vy, NULL));
        OK(lpm_sim_step(sim, 5));
        assert_sane(sim, "stiff drag");
        /* after one step of 100 tau or more the lump moves at V_inf = u + tau g_b exactly */
        double *count = get_field(sim, "count"), *v = get_field(sim, "velocity_x"), *vy2 = get_field(sim, "velocity_y");
        const double vinf_y = (1 - 1000.0 / 2630) * -9.81 * tau;
        for (size_t c = 0; c < n; ++c) {
            if (count[c] == 0) continue;
            ASSERT_NEAR(v[c], 0.02, 1e-12);
            ASSERT_NEAR(vy2[c], vinf_y, 1e-12);
        }
        free(count); free(v); free(vy2); free(u); free(w);
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
}

/* The second-order scheme at dt/tau_p = 1e4: A-stable, the velocity error flips sign each step
 * but its size never grows (factor (1 - h)/(1 + h), h = dt/(2 tau_p)). */
static void test_stiff_drag_verlet(void **state) {
    (void)state;
    const double tau = 0.01, dt = 1e4 * tau;
    lpm_scene *scene = make_scene(8, 8, 1e4, 1e4, dt);
    set_all_sides(scene, "periodic");
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", tau);
    set_text(scene, "integrator", "verlet");
    lpm_sim *sim = make_sim(scene);
    double x = 5e3, y = 5e3, vx = 3.0, vy = -2.0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
    double previous = hypot(vx, vy);
    for (int step = 0; step < 100; ++step) {
        OK(lpm_sim_step(sim, 1));
        double *count = get_field(sim, "count"), *u = get_field(sim, "velocity_x"), *w = get_field(sim, "velocity_y");
        double speed = -1;
        for (int c = 0; c < 64; ++c) if (count[c] > 0) speed = hypot(u[c], w[c]);
        free(count); free(u); free(w);
        assert_true(speed >= 0 && speed <= previous);
        previous = speed;
    }
    assert_sane(sim, "verlet, dt = 1e4 tau");
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

static void test_drag_beyond_schiller_naumann(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(8, 8, 10, 10, 0.01);
    set_all_sides(scene, "periodic");
    set_text(scene, "drag", "schiller-naumann");
    set_text(scene, "drag.basis", "quasi");
    lpm_sim *sim = make_sim(scene);
    /* slip of 500 m/s: Re_p = 2e6, far beyond the correlation's 1000 */
    double x[2] = {5, 6}, y[2] = {5, 5}, vx[2] = {500, 480}, vy[2] = {0, 10};
    OK(lpm_sim_add_particles(sim, 2, x, y, NULL, vx, vy, NULL));
    const double initial = get_real(sim, "kinetic_energy");
    double previous = initial;
    for (int step = 0; step < 200; ++step) {
        OK(lpm_sim_step(sim, 1));
        const double energy = get_real(sim, "kinetic_energy");
        assert_true(energy <= previous); /* drag only takes energy away, never overshoots */
        previous = energy;
    }
    assert_true(previous < 1e-6 * initial);
    assert_sane(sim, "Re_p > 1000");
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* ---- dense cells --------------------------------------------------------------------------- */

static void test_dense_cells(void **state) {
    (void)state;
    const char *radials[] = {"g0_a", "g0_b", "g0_c", "g0_h", "g0_cs"}, *models[] = {"paper", "kinetic"};
    /* N for phi = Phi (1 - 1e-9), Phi, 1.5 Phi, 50 Phi in a 1 cm cell of 1 mm particles */
    const double phi_of_one = M_PI * 1e-6 / (4 * 1e-4);
    const double phis[] = {0.64 * (1 - 1e-9), 0.64, 0.96, 32};
    for (int r = 0; r < 5; ++r)
        for (int m = 0; m < 2; ++m) {
            lpm_scene *scene = make_scene(4, 1, 0.01, 0.01, 1.0); /* long step: N_c >> N */
            walls(scene, 0.5);
            set_real(scene, "particle.diameter", 1e-3);
            set_text(scene, "collisions", "on");
            set_text(scene, "collision.radial", radials[r]);
            set_text(scene, "collision.model", models[m]);
            set_text(scene, "collision.rate", "kinetic");
            set_text(scene, "drag", "stokes");
            lpm_sim *sim = make_sim(scene);
            for (int k = 0; k < 4; ++k) {
                double x[2] = {0.005 + 0.01 * k, 0.0051 + 0.01 * k}, y[2] = {0.005, 0.005};
                double vx[2] = {0.1, -0.1}, vy[2] = {0.05, -0.07}, weight[2];
                weight[0] = weight[1] = 0.5 * phis[k] / phi_of_one;
                OK(lpm_sim_add_parcels(sim, 2, x, y, NULL, vx, vy, NULL, weight));
            }
            double *phi = get_field(sim, "volume_fraction");
            ASSERT_NEAR(phi[1], 0.64, 1e-12);
            assert_true(phi[3] > 30);
            free(phi);
            for (int step = 0; step < 20; ++step) {
                OK(lpm_sim_step(sim, 1));
                assert_sane(sim, radials[r]);
                assert_audit(sim, radials[r]);
            }
            lpm_sim_destroy(sim);
            lpm_scene_destroy(scene);
        }
}

static void test_all_particles_in_one_cell(void **state) {
    (void)state;
    const char *models[] = {"paper", "kinetic"};
    for (int m = 0; m < 2; ++m) {
        lpm_scene *scene = make_scene(10, 10, 0.01, 0.01, 0.01);
        walls(scene, 1.0);
        set_text(scene, "collisions", "on");
        set_text(scene, "collision.model", models[m]);
        lpm_sim *sim = make_sim(scene);
        enum { COUNT = 20000 };
        static double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
        uint64_t seed = 9;
        for (int p = 0; p < COUNT; ++p) {
            x[p] = 0.05 + 0.0099 * test_random(&seed);
            y[p] = 0.05 + 0.0099 * test_random(&seed);
            vx[p] = test_random(&seed) - 0.5;
            vy[p] = test_random(&seed) - 0.5;
        }
        OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
        double *count = get_field(sim, "count");
        assert_true(count[5 + 10 * 5] == COUNT);
        free(count);
        double previous = get_real(sim, "kinetic_energy");
        for (int step = 0; step < 30; ++step) {
            OK(lpm_sim_step(sim, 1));
            assert_sane(sim, "one cell");
            assert_audit(sim, "one cell");
            const double energy = get_real(sim, "kinetic_energy");
            assert_true(energy <= previous * (1 + 1e-12));
            previous = energy;
        }
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
}

/* ---- degenerate and huge velocities --------------------------------------------------------- */

static void test_degenerate_velocities(void **state) {
    (void)state;
    const char *models[] = {"paper", "kinetic"};
    for (int m = 0; m < 2; ++m) {
        lpm_scene *scene = make_scene(12, 12, 0.1, 0.1, 0.01);
        set_all_sides(scene, "periodic");
        set_text(scene, "collisions", "on");
        set_text(scene, "collision.model", models[m]);
        set_text(scene, "drag", "stokes");
        lpm_sim *sim = make_sim(scene);
        /* v-bar = 0 with |V| > 0; sigma = 0 (identical); all at rest */
        double x[7] = {0.25, 0.25, 0.55, 0.56, 0.57, 0.85, 0.86}, y[7] = {0.25, 0.25, 0.55, 0.55, 0.55, 0.85, 0.85};
        double vx[7] = {1, -1, 0.3, 0.3, 0.3, 0, 0}, vy[7] = {0.5, -0.5, -0.2, -0.2, -0.2, 0, 0};
        OK(lpm_sim_add_particles(sim, 7, x, y, NULL, vx, vy, NULL));
        for (int step = 0; step < 50; ++step) {
            OK(lpm_sim_step(sim, 1));
            assert_sane(sim, "degenerate");
        }
        assert_audit(sim, "degenerate");
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
}

static void test_huge_velocities(void **state) {
    (void)state;
    const char *sides[] = {"periodic", "wall", "open"};
    for (int s = 0; s < 3; ++s) {
        lpm_scene *scene = make_scene(20, 20, 0.01, 0.01, 0.01);
        set_all_sides(scene, sides[s]);
        set_real(scene, "boundary.restitution", s == 1 ? 0.999 : 1.0);
        set_text(scene, "collisions", "on");
        set_text(scene, "drag", "stokes");
        lpm_sim *sim = make_sim(scene);
        /* 1e6 m/s: 1e6 cells per step */
        double x[4] = {0.05, 0.05, 0.15, 0.1}, y[4] = {0.05, 0.05, 0.12, 0.1};
        double vx[4] = {1e6, -3e5, 7e5, 0}, vy[4] = {2e5, 1e6, -1e6, 1e-310}; /* and a denormal */
        OK(lpm_sim_add_particles(sim, 4, x, y, NULL, vx, vy, NULL));
        for (int step = 0; step < 5; ++step) {
            OK(lpm_sim_step(sim, 1));
            assert_sane(sim, sides[s]);
            assert_audit(sim, sides[s]);
        }
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
}

/* A kick the lattice cannot hold fails the step with the reason, naming the axis's displacement,
 * and changes nothing: a jump beyond 2^52 cells along x or along y, and a velocity change that
 * gravity over a long step overflows to infinity. */
static void test_unusable_kicks_refused(void **state) {
    (void)state;
    for (int axis = 0; axis < 3; ++axis) {
        lpm_scene *scene = make_scene(8, 8, 0.1, 0.1, axis == 2 ? 10.0 : 1.0);
        set_all_sides(scene, "periodic");
        if (axis == 2) {
            set_text(scene, "gravity", "on");
            set_real(scene, "gravity.y", -1.7e308);
        }
        lpm_sim *sim = make_sim(scene);
        double x = 0.35, y = 0.45, vx = axis == 0 ? 1e20 : 0.5, vy = axis == 1 ? -2e19 : 0.25;
        OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
        size_t length = 0;
        double *before = snapshot(sim, &length);
        if (axis < 2)
            REFUSED(LPM_ERROR_NUMERICAL, axis == 0 ? "displacement of 1e+20 m (more than 2^52 cells)"
                                                   : "displacement of -2e+19 m (more than 2^52 cells)",
                    lpm_sim_step(sim, 1));
        else
            REFUSED(LPM_ERROR_NUMERICAL, "non-finite velocity or displacement", lpm_sim_step(sim, 1));
        assert_unchanged(sim, before, length); /* (frees before) */
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
}

/* ---- long displacements into corners --------------------------------------------------------- */

static void test_corner_bounces(void **state) {
    (void)state;
    /* elastic walls, 100 cells per step along both diagonals out of each corner cell: after an
     * even number of lattice lengths the lump is back where it started, velocity unchanged */
    lpm_scene *scene = make_scene(10, 10, 0.1, 0.1, 1.0);
    walls(scene, 1.0);
    lpm_sim *sim = make_sim(scene);
    const double corner_x[4] = {0.05, 0.95, 0.05, 0.95}, corner_y[4] = {0.05, 0.05, 0.95, 0.95};
    for (int k = 0; k < 4; ++k) {
        double x = corner_x[k], y = corner_y[k], vx = k % 2 ? -20.0 : 20.0, vy = k < 2 ? 20.0 : -20.0;
        OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
    }
    OK(lpm_sim_step(sim, 1)); /* 20 m = 20 lattice lengths on both axes */
    double *count = get_field(sim, "count"), *v = get_field(sim, "velocity_x");
    assert_true(count[0] == 1 && count[9] == 1 && count[90] == 1 && count[99] == 1);
    assert_true(v[0] == 20.0 && v[9] == -20.0);
    free(count); free(v);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* ---- scale ----------------------------------------------------------------------------------- */

static void test_extreme_counts_in_one_lattice(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(25, 1, 0.1, 0.1, 0.01);
    set_all_sides(scene, "periodic");
    set_text(scene, "collisions", "on");
    set_text(scene, "collision.model", "kinetic");
    set_text(scene, "drag", "stokes");
    set_text(scene, "gravity", "on");
    lpm_sim *sim = make_sim(scene);
    double x[25], y[25], vx[25], vy[25], weight[25];
    for (int k = 0; k < 25; ++k) { /* N from 1e-12 to 1e12, one decade per cell */
        x[k] = 0.1 * k + 0.05;
        y[k] = 0.05;
        vx[k] = 0.01 * (k % 3 - 1);
        vy[k] = 4.9e-324 * k; /* denormal velocities */
        weight[k] = pow(10.0, k - 12);
    }
    OK(lpm_sim_add_parcels(sim, 25, x, y, NULL, vx, vy, NULL, weight));
    OK(lpm_sim_add_parcels(sim, 25, x, y, NULL, vy, vx, NULL, weight)); /* a second, crossing parcel */
    double *before = get_field(sim, "count");
    OK(lpm_sim_step(sim, 20));
    assert_sane(sim, "1e-12..1e12");
    double *after = get_field(sim, "count");
    double total_before = 0, total_after = 0;
    for (int c = 0; c < 25; ++c) { total_before += before[c]; total_after += after[c]; }
    ASSERT_NEAR(total_after, total_before, 1e-12 * total_before);
    free(before); free(after);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

static void test_tiny_lattices(void **state) {
    (void)state;
    const int shapes[][2] = {{1, 1}, {1, 17}, {17, 1}};
    const char *kinds[] = {"periodic", "wall", "open"};
    for (int s = 0; s < 3; ++s)
        for (int k = 0; k < 3; ++k) {
            lpm_scene *scene = make_scene(shapes[s][0], shapes[s][1], 0.1, 0.1, 0.05);
            set_sides(scene, kinds[k], kinds[k], kinds[(k + 1) % 3], kinds[(k + 1) % 3]);
            set_text(scene, "collisions", "on");
            set_text(scene, "drag", "stokes");
            set_text(scene, "gravity", "on");
            lpm_sim *sim = make_sim(scene);
            double x[3] = {0.01, 0.05, 0.09}, y[3] = {0.02, 0.05, 0.08}, vx[3] = {1, -2, 0.5}, vy[3] = {3, -1, 0};
            OK(lpm_sim_add_particles(sim, 3, x, y, NULL, vx, vy, NULL));
            for (int step = 0; step < 40; ++step) OK(lpm_sim_step(sim, 1));
            assert_sane(sim, "tiny lattice");
            assert_audit(sim, "tiny lattice");
            lpm_sim_destroy(sim);
            lpm_scene_destroy(scene);
        }
}

/* ---- long run -------------------------------------------------------------------------------- */

static void long_run(const char *model, const char *dispersion, const char *basis, int steps) {
    lpm_scene *scene = make_scene(6, 6, 0.01, 0.01, 0.002);
    walls(scene, 0.9);
    set_text(scene, "collisions", "on");
    set_text(scene, "collision.model", model);
    set_text(scene, "dispersion", dispersion);
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", 50.0); /* weak drag: the energy lasts the whole run */
    set_text(scene, "drag.basis", basis);
    set_real(scene, "particle.diameter", 5e-4);
    lpm_sim *sim = make_sim(scene);
    enum { COUNT = 3000 };
    static double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
    uint64_t seed = 12;
    for (int p = 0; p < COUNT; ++p) {
        x[p] = 0.06 * test_random(&seed);
        y[p] = 0.06 * test_random(&seed);
        vx[p] = 2 * (test_random(&seed) - 0.5);
        vy[p] = 2 * (test_random(&seed) - 0.5);
    }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
    double previous = get_real(sim, "kinetic_energy"), worst_rise = 0;
    for (int step = 1; step <= steps; ++step) {
        OK(lpm_sim_step(sim, 1));
        const double energy = get_real(sim, "kinetic_energy");
        if (!isfinite(energy)) fail_msg("step %d: kinetic energy %g", step, energy);
        if (energy > previous) worst_rise = fmax(worst_rise, energy / previous - 1);
        if (!(energy <= previous * (1 + 1e-13) + 1e-300))
            fail_msg("%s/%s/%s step %d: kinetic energy rose by %.3g", model, dispersion, basis, step, energy / previous - 1);
        previous = energy;
        if (step % 5000 == 0 || step == steps) {
            assert_sane(sim, "long run");
            ASSERT_NEAR(get_real(sim, "particles"), COUNT, 1e-12 * COUNT);
            double *count = get_field(sim, "count");
            for (int c = 0; c < 36; ++c) assert_true(count[c] <= COUNT * (1 + 1e-12));
            free(count);
        }
    }
    print_message("%s/%s/%s: %d steps, E/E0 = %.3g, largest round-off rise %.2g\n", model, dispersion, basis, steps,
                  previous / (0.5 * 2630 * M_PI * pow(5e-4, 3) / 6 * COUNT * (2.0 / 3.0)), worst_rise);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

static void test_long_dissipative_run(void **state) {
    (void)state;
    const int steps = getenv("LPM_TEST_QUICK") ? 2000 : 100000;
    long_run("kinetic", "conservative", "quasi", steps);
    long_run("paper", "paper", "lump", steps);
}

/* ---- NaN/Inf inside a step ------------------------------------------------------------------- */

static void test_overflow_rolls_back(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(8, 8, 0.1, 0.1, 1.0);
    set_all_sides(scene, "periodic");
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", 1e-3);
    lpm_sim *sim = make_sim(scene);
    double x = 0.35, y = 0.45, vx = 0.1, vy = 0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
    OK(lpm_sim_step(sim, 2));
    size_t n = cell_count(sim), length = 0;
    double *u = calloc(n, sizeof *u), *w = calloc(n, sizeof *w);
    for (size_t c = 0; c < n; ++c) { u[c] = 1.7e308; w[c] = -1.7e308; } /* finite, but u dt overflows on the way */
    OK(lpm_sim_set_fluid_velocity(sim, n, u, w, NULL));
    double *before = snapshot(sim, &length);
    REFUSED(LPM_ERROR_NUMERICAL, "rolled back", lpm_sim_step(sim, 1));
    assert_unchanged(sim, before, length);
    before = snapshot(sim, &length);
    REFUSED(LPM_ERROR_NUMERICAL, "rolled back", lpm_sim_step(sim, 4));
    assert_unchanged(sim, before, length);
    free(u); free(w);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* ---- dense packing (packing = on) ------------------------------------------------------------ */

/* 1 mm beads in 1 cm cells: a cell holds 0.64 / 7.85e-3 = 81.5 particles at Phi_p = 0.64. */
static const double pack_h = 0.01, pack_d = 1e-3;
static double pack_capacity(void) { return 0.64 / (M_PI * pack_d * pack_d / (4.0 * pack_h * pack_h)); }

static lpm_scene *packing_scene(int nx, int ny, double dt) {
    lpm_scene *scene = make_scene(nx, ny, pack_h, pack_h, dt);
    set_real(scene, "particle.diameter", pack_d);
    set_text(scene, "packing", "on");
    return scene;
}

static void add_lump_at(lpm_sim *sim, int i, int j, double weight, double vx, double vy) {
    double x = (i + 0.5) * pack_h, y = (j + 0.5) * pack_h;
    OK(lpm_sim_add_parcels(sim, 1, &x, &y, NULL, &vx, &vy, NULL, &weight));
}

/* Rows [from, to) of columns [i0, i1) at volume fraction phi: four parcels a cell at random places,
 * velocity (vx, vy) plus a random part of size `speed`. */
static void add_cloud_rows(lpm_sim *sim, int i0, int i1, int from, int to, double phi, double vx, double vy,
                           double speed, uint64_t seed) {
    const int count = 4 * (i1 - i0) * (to - from);
    double *x = malloc(count * sizeof *x), *y = malloc(count * sizeof *y), *u = malloc(count * sizeof *u),
           *w = malloc(count * sizeof *w), *weight = malloc(count * sizeof *weight);
    int p = 0;
    for (int j = from; j < to; ++j)
        for (int i = i0; i < i1; ++i)
            for (int k = 0; k < 4; ++k, ++p) {
                x[p] = (i + 0.02 + 0.96 * test_random(&seed)) * pack_h;
                y[p] = (j + 0.02 + 0.96 * test_random(&seed)) * pack_h;
                u[p] = vx + speed * (test_random(&seed) - 0.5);
                w[p] = vy + speed * (test_random(&seed) - 0.5);
                weight[p] = phi / 0.64 * pack_capacity() / 4;
            }
    OK(lpm_sim_add_parcels(sim, (size_t)count, x, y, NULL, u, w, NULL, weight));
    free(x); free(y); free(u); free(w); free(weight);
}

static double largest_fraction(const lpm_sim *sim) {
    double *phi = get_field(sim, "volume_fraction"), largest = 0;
    for (size_t c = 0; c < cell_count(sim); ++c) largest = fmax(largest, phi[c]);
    free(phi);
    return largest;
}

static double mass_error(const lpm_sim *sim) {
    const double added = get_real(sim, "particles_added");
    return fabs(cells_total(sim) + get_real(sim, "particles_out") - added) / added;
}

/* Steps one at a time: after every step no cell above Phi_p (to 1e-12), every field finite, the
 * audit to 1e-12; prints the largest phi / Phi_p - 1 and mass error seen. */
static void run_packed(lpm_sim *sim, int steps, const char *what) {
    double worst_phi = 0, worst_mass = 0;
    for (int step = 1; step <= steps; ++step) {
        const lpm_status status = lpm_sim_step(sim, 1);
        if (status != LPM_OK) fail_msg("%s, step %d: %s: %s", what, step, lpm_status_name(status), lpm_last_error());
        const double phi = largest_fraction(sim);
        if (!(phi <= 0.64 * (1 + 1e-12))) fail_msg("%s, step %d: max phi %.17g > Phi_p", what, step, phi);
        worst_phi = fmax(worst_phi, phi);
        assert_sane(sim, what);
        assert_audit(sim, what);
        worst_mass = fmax(worst_mass, mass_error(sim));
    }
    print_message("%s: %d steps, max phi/Phi_p - 1 = %.3g, worst mass error %.3g, out %.6g of %.6g\n", what, steps,
                  worst_phi / 0.64 - 1, worst_mass, get_real(sim, "particles_out"), get_real(sim, "particles_added"));
}

/* 100 Phi_p in one cell (lpm_sim_add_parcels): after the next step every cell is at or below the
 * limit and nothing is lost; the overflow moves the excess one cell per pass, so the farthest
 * cell reached shows how many passes the step took at least. */
static void test_packing_hundred_times_the_limit(void **state) {
    (void)state;
    for (int gravity = 0; gravity < 2; ++gravity) {
        lpm_scene *scene = packing_scene(24, 24, 0.01);
        walls(scene, 0.5);
        if (gravity) set_text(scene, "gravity", "on");
        set_text(scene, "drag", "stokes");
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        add_lump_at(sim, 12, 12, 100 * pack_capacity(), 0.1, -0.05);
        OK(lpm_sim_step(sim, 1));
        const double phi = largest_fraction(sim);
        assert_true(phi <= 0.64 * (1 + 1e-12));
        assert_sane(sim, "100 Phi_p");
        assert_audit(sim, "100 Phi_p");
        double *count = get_field(sim, "count");
        int reach = 0, occupied = 0;
        for (int c = 0; c < 24 * 24; ++c)
            if (count[c] > 0) {
                ++occupied;
                reach = fmax(reach, abs(c % 24 - 12) + abs(c / 24 - 12));
            }
        free(count);
        print_message("100 Phi_p in one cell, gravity %s: after one step max phi/Phi_p - 1 = %.3g, mass error %.3g, "
                      "%d cells hold particles, the farthest %d cells away (>= %d passes)\n", gravity ? "on" : "off",
                      phi / 0.64 - 1, mass_error(sim), occupied, reach, reach);
        run_packed(sim, 20, gravity ? "100 Phi_p, gravity on, 20 more steps" : "100 Phi_p, 20 more steps");
        lpm_sim_destroy(sim);
    }
}

/* A bed at Phi_p on the bottom wall (rows 0-3) hit by a cloud thrown down at 10 m/s: 2 cells a
 * step (dt = 2 ms) and 10 cells a step (dt = 10 ms, the cloud's path ends inside the bed and the
 * overflow pushes the excess back up). */
static void test_packing_bed_hit_at_10_m_per_s(void **state) {
    (void)state;
    const double steps_dt[] = {0.002, 0.01};
    for (int k = 0; k < 2; ++k) {
        lpm_scene *scene = packing_scene(16, 24, steps_dt[k]);
        walls(scene, 0.5);
        set_text(scene, "gravity", "on");
        set_text(scene, "drag", "stokes");
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 16; ++i) add_lump_at(sim, i, j, pack_capacity(), 0, 0);
        add_cloud_rows(sim, 0, 16, 14, 20, 0.3, 0, -10, 1.0, 21);
        char what[96];
        snprintf(what, sizeof what, "bed hit at 10 m/s, %g cells a step", 10 * steps_dt[k] / pack_h);
        run_packed(sim, 100, what);
        lpm_sim_destroy(sim);
    }
}

/* A bed in the corner of a cup of solid cells (open sides round the lattice), gravity into the
 * corner, and a cloud thrown into the cup. */
static void test_packing_bed_in_a_solid_corner(void **state) {
    (void)state;
    lpm_scene *scene = packing_scene(16, 16, 0.005);
    set_text(scene, "gravity", "on");
    set_real(scene, "gravity.x", -5);
    set_real(scene, "gravity.y", -8);
    set_text(scene, "drag", "stokes");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double solid[256] = {0};
    for (int k = 3; k <= 12; ++k) solid[3 + 16 * k] = solid[12 + 16 * k] = solid[k + 16 * 3] = 1;
    OK(lpm_sim_set_field(sim, "solid", 256, solid));
    for (int j = 4; j < 7; ++j)
        for (int i = 4; i < 7; ++i) add_lump_at(sim, i, j, pack_capacity(), 0, 0);
    add_cloud_rows(sim, 4, 12, 9, 14, 0.4, -1, -2, 0.5, 33);
    run_packed(sim, 150, "bed in a solid corner");
    double *phi = get_field(sim, "volume_fraction");
    print_message("bed in a solid corner: the corner cell (4, 4) at phi/Phi_p %.6f\n", phi[4 + 16 * 4] / 0.64);
    assert_true(phi[4 + 16 * 4] >= 0.64 * (1 - 1e-9));
    free(phi);
    lpm_sim_destroy(sim);
}

/* Packing with collisions on: the paper's procedure (paper dispersion) and the kinetic model
 * (conservative dispersion), a suspension settling onto the bottom wall. */
static void test_packing_with_collisions(void **state) {
    (void)state;
    const char *models[] = {"paper", "kinetic"}, *dispersions[] = {"paper", "conservative"};
    for (int m = 0; m < 2; ++m) {
        lpm_scene *scene = packing_scene(16, 24, 0.005);
        walls(scene, 0.8);
        set_text(scene, "gravity", "on");
        set_text(scene, "drag", "schiller-naumann");
        set_text(scene, "collisions", "on");
        set_text(scene, "collision.model", models[m]);
        set_text(scene, "dispersion", dispersions[m]);
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        add_cloud_rows(sim, 0, 16, 4, 20, 0.35, 0, -0.5, 1.0, 44);
        char what[96];
        snprintf(what, sizeof what, "packing with %s collisions", models[m]);
        run_packed(sim, 150, what);
        print_message("%s: collision work %.6g J\n", what, get_real(sim, "collision_work_total"));
        assert_true(get_real(sim, "collision_work_total") < 0);
        lpm_sim_destroy(sim);
    }
}

/* A lattice too small to hold the particles at Phi_p refuses lpm_sim_add_particles, changing
 * nothing; so it does after solid cells have taken part of it. */
static void test_packing_lattice_too_small(void **state) {
    (void)state;
    lpm_scene *scene = packing_scene(4, 4, 0.01);
    walls(scene, 1.0);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    enum { COUNT = 1400 }; /* 16 cells hold 1303.8 */
    static double x[COUNT], y[COUNT], v[COUNT];
    uint64_t seed = 3;
    for (int p = 0; p < COUNT; ++p) {
        x[p] = 0.02 + 0.0199 * test_random(&seed);
        y[p] = 0.04 * test_random(&seed);
    }
    size_t length = 0;
    double *before = snapshot(sim, &length);
    REFUSED(LPM_ERROR_INVALID_VALUE, "packing.limit", lpm_sim_add_particles(sim, COUNT, x, y, NULL, v, v, NULL));
    print_message("1400 particles into 16 cells of 81.5: %s\n", lpm_last_error());
    assert_unchanged(sim, before, length);
    double solid[16] = {0};
    for (int c = 0; c < 8; ++c) solid[c] = 1; /* the lower half: 8 cells left, 651.9 particles */
    OK(lpm_sim_set_field(sim, "solid", 16, solid));
    for (int p = 0; p < COUNT; ++p) y[p] = 0.02 + 0.0199 * test_random(&seed);
    before = snapshot(sim, &length);
    REFUSED(LPM_ERROR_INVALID_VALUE, "packing.limit", lpm_sim_add_particles(sim, 652, x, y, NULL, v, v, NULL));
    assert_unchanged(sim, before, length);
    OK(lpm_sim_add_particles(sim, 651, x, y, NULL, v, v, NULL));
    OK(lpm_sim_step(sim, 5));
    assert_true(largest_fraction(sim) <= 0.64 * (1 + 1e-12));
    assert_audit(sim, "8 cells, 651 particles");
    lpm_sim_destroy(sim);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stiff_drag),
        cmocka_unit_test(test_stiff_drag_verlet),
        cmocka_unit_test(test_drag_beyond_schiller_naumann),
        cmocka_unit_test(test_dense_cells),
        cmocka_unit_test(test_all_particles_in_one_cell),
        cmocka_unit_test(test_degenerate_velocities),
        cmocka_unit_test(test_huge_velocities),
        cmocka_unit_test(test_unusable_kicks_refused),
        cmocka_unit_test(test_corner_bounces),
        cmocka_unit_test(test_extreme_counts_in_one_lattice),
        cmocka_unit_test(test_tiny_lattices),
        cmocka_unit_test(test_long_dissipative_run),
        cmocka_unit_test(test_overflow_rolls_back),
        cmocka_unit_test(test_packing_hundred_times_the_limit),
        cmocka_unit_test(test_packing_bed_hit_at_10_m_per_s),
        cmocka_unit_test(test_packing_bed_in_a_solid_corner),
        cmocka_unit_test(test_packing_with_collisions),
        cmocka_unit_test(test_packing_lattice_too_small),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
