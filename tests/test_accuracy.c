/* Accuracy against exact answers (issue: what accuracy costs): diffusion adds exactly 2 D_B dt of
 * variance per axis and step to a point release, conserving mass and keeping counts positive,
 * for any D_B dt / dx^2; `verlet` converges at second order; in uniform flow a spread cloud's
 * centroid converges at the integrator's order (exact for `exponential`) under `conservative`
 * dispersion; `conservative` dispersion keeps momentum and energy; steps far beyond tau_p stay
 * bounded in every integrator that accepts them. */
#include "support.h"

/* Variance per axis of the count field about the release point (cell centres, offsets 0). */
static void field_variance(const lpm_sim *sim, int nx, int ny, double dx, double x0, double y0, double *vx,
                           double *vy, double *mass, double *lowest) {
    double *count = get_field(sim, "count"), *ox = get_field(sim, "offset_x"), *oy = get_field(sim, "offset_y");
    double m = 0, sx = 0, sy = 0;
    *lowest = INFINITY;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const double n = count[i + nx * j];
            if (n < *lowest) *lowest = n;
            const double x = (i + 0.5) * dx + ox[i + nx * j] - x0, y = (j + 0.5) * dx + oy[i + nx * j] - y0;
            m += n;
            sx += n * x * x;
            sy += n * y * y;
        }
    *vx = sx / m;
    *vy = sy / m;
    *mass = m;
    free(count); free(ox); free(oy);
}

static void point_release(double number, int steps) { /* number = D_B dt / dx^2 */
    const int n = 181;
    const double dx = 0.01, dt = 0.1, diffusivity = number * dx * dx / dt;
    lpm_scene *scene = make_scene(n, n, dx, dx, dt);
    set_all_sides(scene, "periodic");
    set_text(scene, "diffusion", "on");
    set_real(scene, "diffusion.coefficient", diffusivity);
    lpm_sim *sim = make_sim(scene);
    const double x0 = 90.5 * dx, y0 = 90.5 * dx, zero = 0; /* the centre of cell (90, 90) */
    double x = x0, y = y0, weight = 1e6;
    OK(lpm_sim_add_parcels(sim, 1, &x, &y, NULL, &zero, &zero, NULL, &weight));
    double worst = 0;
    for (int step = 1; step <= steps; ++step) {
        OK(lpm_sim_step(sim, 1));
        double vx, vy, mass, lowest;
        field_variance(sim, n, n, dx, x0, y0, &vx, &vy, &mass, &lowest);
        const double exact = 2 * diffusivity * step * dt;
        const double error = fmax(fabs(vx - exact), fabs(vy - exact)) / exact;
        if (error > worst) worst = error;
        if (!(error < 1e-12)) fail_msg("D dt/dx^2 = %g, step %d: variance %.17g / %.17g, exact %.17g", number, step, vx, vy, exact);
        ASSERT_NEAR(mass, 1e6, 1e-13 * 1e6);
        assert_true(lowest >= 0);
    }
    print_message("D dt/dx^2 = %g: variance exact to %.2g over %d steps\n", number, worst, steps);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

static void test_diffusion_three_point(void **state) { (void)state; point_release(0.2, 40); }
static void test_diffusion_half(void **state) { (void)state; point_release(0.5, 20); }
static void test_diffusion_wide_stencil(void **state) { (void)state; point_release(3.0, 3); point_release(20.0, 1); }

/* The spread profile approaches the Gaussian: L1 distance of the x-marginal shrinks. */
static void test_diffusion_is_gaussian(void **state) {
    (void)state;
    const int n = 201, steps = 200;
    const double dx = 0.01, dt = 0.1, diffusivity = 0.25 * dx * dx / dt;
    lpm_scene *scene = make_scene(n, 1, dx, dx, dt);
    set_all_sides(scene, "periodic");
    set_text(scene, "diffusion", "on");
    set_real(scene, "diffusion.coefficient", diffusivity);
    lpm_sim *sim = make_sim(scene);
    double x = 100.5 * dx, y = 0.5 * dx, zero = 0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &zero, &zero, NULL));
    OK(lpm_sim_step(sim, steps));
    double *count = get_field(sim, "count"), l1 = 0;
    const double variance = 2 * diffusivity * steps * dt;
    for (int i = 0; i < n; ++i) {
        const double xi = (i - 100) * dx;
        const double gauss = dx * exp(-xi * xi / (2 * variance)) / sqrt(2 * M_PI * variance);
        l1 += fabs(count[i] - gauss);
    }
    print_message("after %d steps: L1 distance to the Gaussian %.3g\n", steps, l1);
    assert_true(l1 < 0.01);
    free(count);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* Walls reflect the spread pieces: nothing is lost, mass stays in the box. */
static void test_diffusion_against_walls(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(9, 5, 0.01, 0.01, 0.1);
    set_sides(scene, "wall", "open", "wall", "wall");
    set_text(scene, "diffusion", "on");
    set_real(scene, "diffusion.coefficient", 2.0 * 1e-4 / 0.1);
    lpm_sim *sim = make_sim(scene);
    double x = 0.005, y = 0.005, zero = 0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &zero, &zero, NULL));
    for (int step = 0; step < 30; ++step) {
        OK(lpm_sim_step(sim, 1));
        ASSERT_NEAR(cells_total(sim) + get_real(sim, "particles_out"), 1.0, 1e-12);
    }
    assert_true(get_real(sim, "particles_out_xhi") > 0 && get_real(sim, "particles_out_xlo") == 0);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* One step of a point release at the centre of cell `at` of a row of n cells (ny = 1) with the
 * given x sides and optional solid cell; the counts (length n) and the totals out of x. */
static void row_step(int n, double number, int at, const char *xlo, const char *xhi, int solid_at, double restitution,
                     double *count, double *out_lo, double *out_hi) {
    const double dx = 0.01, dt = 0.1;
    lpm_scene *scene = make_scene(n, 1, dx, dx, dt);
    set_sides(scene, xlo, xhi, "periodic", "periodic");
    set_real(scene, "boundary.restitution", restitution);
    set_text(scene, "diffusion", "on");
    set_real(scene, "diffusion.coefficient", number * dx * dx / dt);
    lpm_sim *sim = make_sim(scene);
    if (solid_at >= 0) {
        double *solid = calloc((size_t)n, sizeof *solid);
        solid[solid_at] = 1;
        OK(lpm_sim_set_field(sim, "solid", (size_t)n, solid));
        free(solid);
    }
    double x = (at + 0.5) * dx, y = 0.5 * dx, zero = 0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &zero, &zero, NULL));
    OK(lpm_sim_step(sim, 1));
    double *c = get_field(sim, "count");
    memcpy(count, c, (size_t)n * sizeof *count);
    free(c);
    *out_lo = get_real(sim, "particles_out_xlo");
    *out_hi = get_real(sim, "particles_out_xhi");
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* A wall, an open side and a solid cell against the free stencil (w_j read off a release in the
 * middle of a periodic row): a wall and a solid face fold the stencil back onto the release side
 * (count_i = w_(i-a) + w_(mirror)), whatever the restitution, and keep the mass; an open side
 * counts the stencil's tail beyond it in particles_out. D_B dt / dx^2 = 0.3 and 3. */
static void test_diffusion_folds_at_walls_and_solids(void **state) {
    (void)state;
    const double numbers[] = {0.3, 3.0};
    enum { N = 61, MID = 30 };
    for (int k = 0; k < 2; ++k) {
        double free_row[N], row[N], lo, hi;
        row_step(N, numbers[k], MID, "periodic", "periodic", -1, 1, free_row, &lo, &hi);
        double w[N]; /* w[j + MID] */
        for (int i = 0; i < N; ++i) w[i] = free_row[i];
        /* lower wall, release in cell 0: w_i + w_(-1-i) */
        row_step(N, numbers[k], 0, "wall", "open", -1, 0.5, row, &lo, &hi);
        double total = 0;
        for (int i = 0; i < N; ++i) {
            const double expected = (i <= MID ? w[i + MID] : 0) + (-1 - i >= -MID ? w[-1 - i + MID] : 0);
            ASSERT_NEAR(row[i], expected, 1e-15);
            total += row[i];
        }
        ASSERT_NEAR(total, 1.0, 1e-14);
        assert_true(lo == 0 && hi == 0);
        /* open upper side, release in the last cell: the tail beyond leaves */
        row_step(N, numbers[k], N - 1, "wall", "open", -1, 1, row, &lo, &hi);
        double tail = 0;
        for (int j = 1; j <= MID; ++j) tail += w[j + MID];
        ASSERT_NEAR(hi, tail, 1e-15);
        total = hi;
        for (int i = 0; i < N; ++i) total += row[i];
        ASSERT_NEAR(total, 1.0, 1e-14);
        /* a solid cell at 31 next to the release in 30: folded at its face, nothing in it */
        row_step(N, numbers[k], MID, "periodic", "periodic", MID + 1, 1, row, &lo, &hi);
        assert_true(row[MID + 1] == 0);
        for (int i = 0; i <= MID; ++i) {
            const int mirrored = 2 * MID + 1 - i; /* the shift that lands in i after the face */
            const double expected = w[i] + (mirrored - MID <= MID ? w[mirrored] : 0);
            ASSERT_NEAR(row[i], expected, 1e-15);
        }
    }
}

/* A symmetric release between two walls stays symmetric: the profile mirrors about the centre. */
static void test_diffusion_between_walls_is_symmetric(void **state) {
    (void)state;
    enum { N = 21 };
    double row[N], lo, hi;
    row_step(N, 40.0, N / 2, "wall", "wall", -1, 1, row, &lo, &hi); /* wider than the row: folded often */
    double total = 0;
    for (int i = 0; i < N; ++i) {
        ASSERT_NEAR(row[i], row[N - 1 - i], 1e-15);
        assert_true(row[i] > 0);
        total += row[i];
    }
    ASSERT_NEAR(total, 1.0, 1e-14);
}

/* Settling from (v0x, v0y) towards V_inf; error of V at t = tau for a given step. */
static double settling_error(const char *integrator, double dt) {
    const double tau = 0.5, g_b = (1 - 1000.0 / 2630) * -9.81;
    lpm_scene *scene = make_scene(4, 4, 100, 100, dt);
    set_all_sides(scene, "periodic");
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", tau);
    set_text(scene, "integrator", integrator);
    lpm_sim *sim = make_sim(scene);
    double x = 150, y = 150, vx = 0.3, vy = 0.2;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
    OK(lpm_sim_step(sim, (int)lround(tau / dt)));
    double *count = get_field(sim, "count"), *u = get_field(sim, "velocity_x"), *w = get_field(sim, "velocity_y");
    double error = -1;
    for (int c = 0; c < 16; ++c)
        if (count[c] > 0) error = hypot(u[c] - 0.3 * exp(-1.0), w[c] - (g_b * tau + (0.2 - g_b * tau) * exp(-1.0)));
    free(count); free(u); free(w);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
    return error;
}

static void test_convergence_orders(void **state) {
    (void)state;
    const char *integrators[] = {"euler", "verlet"};
    const double orders[] = {1, 2};
    for (int k = 0; k < 2; ++k) {
        double previous = settling_error(integrators[k], 0.05);
        for (int level = 1; level <= 3; ++level) {
            const double error = settling_error(integrators[k], 0.05 / (1 << level));
            const double order = log2(previous / error);
            print_message("%s, dt = 0.05/%d: error %.4g, order %.3f\n", integrators[k], 1 << level, error, order);
            assert_true(fabs(order - orders[k]) < 0.1);
            previous = error;
        }
    }
    /* exponential: exact in uniform flow at any step */
    assert_true(settling_error("exponential", 0.05) < 1e-14 && settling_error("exponential", 0.5) < 1e-14);
}

/* A cloud with a velocity spread settling through a uniform stream, on a lattice fine enough that
 * the quasi-particles' pieces cross cells and recombine with other lumps. Recombination conserves
 * the centroid [2.14] and `conservative` dispersion the momentum, so the cloud's centroid follows
 * the integrator alone: error against the particles in closed form [2.1-2.2] of first order for
 * `euler`, second for `verlet`, round-off for `exponential` (either drag basis). */
enum { CLOUD = 400 };
static double cloud_x[CLOUD], cloud_y[CLOUD], cloud_vx[CLOUD], cloud_vy[CLOUD];
static const double stream_x = 0.3, stream_y = 0.3, cloud_tau = 0.1, cloud_t = 1.0;

static void make_settling_cloud(double *cx, double *cy) { /* the exact centroid at cloud_t */
    const double g_b = (1 - 1000.0 / 2630) * -9.81, lag = cloud_tau * -expm1(-cloud_t / cloud_tau);
    uint64_t seed = 6;
    *cx = *cy = 0;
    for (int p = 0; p < CLOUD; ++p) {
        cloud_x[p] = 0.2 + 0.2 * test_random(&seed);
        cloud_y[p] = 0.55 + 0.2 * test_random(&seed);
        cloud_vx[p] = stream_x + 0.2 * (test_random(&seed) - 0.5);
        cloud_vy[p] = stream_y + 0.2 * (test_random(&seed) - 0.5);
        const double vinf_x = stream_x, vinf_y = stream_y + cloud_tau * g_b; /* V_inf = u + tau_p g_b */
        *cx += cloud_x[p] + vinf_x * cloud_t + (cloud_vx[p] - vinf_x) * lag;
        *cy += cloud_y[p] + vinf_y * cloud_t + (cloud_vy[p] - vinf_y) * lag;
    }
    *cx /= CLOUD;
    *cy /= CLOUD;
}

static double cloud_centroid_error(const char *integrator, const char *basis, int steps) {
    enum { N = 32 };
    double cx, cy;
    make_settling_cloud(&cx, &cy);
    lpm_scene *scene = make_scene(N, N, 1.0 / N, 1.0 / N, cloud_t / steps);
    set_all_sides(scene, "periodic");
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", cloud_tau);
    set_text(scene, "integrator", integrator);
    set_text(scene, "drag.basis", basis);
    set_text(scene, "dispersion", "conservative");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    static double ux[N * N], uy[N * N];
    for (int c = 0; c < N * N; ++c) { ux[c] = stream_x; uy[c] = stream_y; }
    OK(lpm_sim_set_fluid_velocity(sim, N * N, ux, uy, NULL));
    OK(lpm_sim_add_particles(sim, CLOUD, cloud_x, cloud_y, NULL, cloud_vx, cloud_vy, NULL));
    OK(lpm_sim_step(sim, steps));
    double *count = get_field(sim, "count"), *ox = get_field(sim, "offset_x"), *oy = get_field(sim, "offset_y");
    double m = 0, mx = 0, my = 0;
    int occupied = 0;
    for (int c = 0; c < N * N; ++c) {
        m += count[c];
        mx += count[c] * ((c % N + 0.5) / N + ox[c]);
        my += count[c] * ((c / N + 0.5) / N + oy[c]);
        occupied += count[c] > 0;
    }
    assert_true(occupied > 10); /* the cloud is spread over many lumps */
    ASSERT_NEAR(m, CLOUD, 1e-10);
    free(count); free(ox); free(oy);
    lpm_sim_destroy(sim);
    return hypot(mx / m - cx, my / m - cy);
}

static void test_uniform_flow_centroid_orders(void **state) {
    (void)state;
    const char *bases[] = {"lump", "quasi"}, *integrators[] = {"euler", "verlet"};
    const double orders[] = {1, 2};
    for (int b = 0; b < 2; ++b) {
        for (int k = 0; k < 2; ++k) {
            double previous = cloud_centroid_error(integrators[k], bases[b], 40);
            for (int steps = 80; steps <= 320; steps *= 2) {
                const double error = cloud_centroid_error(integrators[k], bases[b], steps), order = log2(previous / error);
                print_message("%s/%s/conservative, %d steps: centroid error %.4g m, order %.3f\n", integrators[k], bases[b],
                              steps, error, order);
                assert_true(fabs(order - orders[k]) < 0.1);
                previous = error;
            }
        }
        const double coarse = cloud_centroid_error("exponential", bases[b], 10), fine = cloud_centroid_error("exponential", bases[b], 320);
        print_message("exponential/%s/conservative: centroid error %.3g m (10 steps), %.3g m (320 steps)\n", bases[b], coarse, fine);
        assert_true(coarse < 1e-13 && fine < 1e-13);
    }
}

/* Both readings of dispersion.axes keep momentum and kinetic energy over 100 steps. */
static void test_conservative_dispersion_keeps_moments(void **state) {
    (void)state;
    const char *axes[] = {"principal", "symmetric"};
    for (int a = 0; a < 2; ++a) {
        lpm_scene *scene = make_scene(24, 24, 0.05, 0.05, 0.02);
        set_all_sides(scene, "periodic");
        set_text(scene, "dispersion", "conservative");
        set_text(scene, "dispersion.axes", axes[a]);
        lpm_sim *sim = make_sim(scene);
        enum { COUNT = 5000 };
        static double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
        uint64_t seed = 21;
        for (int p = 0; p < COUNT; ++p) {
            x[p] = 1.2 * test_random(&seed);
            y[p] = 1.2 * test_random(&seed);
            vx[p] = 0.3 + test_random(&seed) - 0.5;
            vy[p] = -0.1 + 0.5 * (test_random(&seed) - 0.5) + 0.3 * (vx[p] - 0.3); /* correlated */
        }
        OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
        const double px = get_real(sim, "momentum_x"), py = get_real(sim, "momentum_y"), e = get_real(sim, "kinetic_energy");
        for (int step = 0; step < 100; ++step) {
            OK(lpm_sim_step(sim, 1));
            ASSERT_NEAR(get_real(sim, "momentum_x"), px, 1e-13 * fabs(px));
            ASSERT_NEAR(get_real(sim, "momentum_y"), py, 1e-12 * fabs(px));
            ASSERT_NEAR(get_real(sim, "kinetic_energy"), e, 1e-13 * e);
        }
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
}

static void test_huge_steps_bounded(void **state) {
    (void)state;
    const char *integrators[] = {"exponential", "verlet"};
    for (int k = 0; k < 2; ++k) {
        lpm_scene *scene = make_scene(8, 8, 1000, 1000, 1e3 * 0.01);
        set_all_sides(scene, "periodic");
        set_text(scene, "drag", "stokes");
        set_real(scene, "drag.tau", 0.01);
        set_text(scene, "gravity", "on");
        set_text(scene, "drag.basis", k ? "lump" : "quasi");
        set_text(scene, "integrator", integrators[k]);
        lpm_sim *sim = make_sim(scene);
        double x[2] = {10, 20}, y[2] = {10, 10}, vx[2] = {50, -30}, vy[2] = {5, 0};
        OK(lpm_sim_add_particles(sim, 2, x, y, NULL, vx, vy, NULL));
        for (int step = 0; step < 200; ++step) {
            OK(lpm_sim_step(sim, 1));
            const double e = get_real(sim, "kinetic_energy");
            assert_true(isfinite(e) && e <= 0.5 * 2630 * M_PI * 6.4e-8 / 6 * 2 * (50 * 50 + 25));
        }
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_diffusion_three_point),
        cmocka_unit_test(test_diffusion_half),
        cmocka_unit_test(test_diffusion_wide_stencil),
        cmocka_unit_test(test_diffusion_is_gaussian),
        cmocka_unit_test(test_diffusion_against_walls),
        cmocka_unit_test(test_diffusion_folds_at_walls_and_solids),
        cmocka_unit_test(test_diffusion_between_walls_is_symmetric),
        cmocka_unit_test(test_convergence_orders),
        cmocka_unit_test(test_uniform_flow_centroid_orders),
        cmocka_unit_test(test_conservative_dispersion_keeps_moments),
        cmocka_unit_test(test_huge_steps_bounded),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
