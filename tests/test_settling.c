/* Terminal settling [2.1-2.9]: with drag and gravity a lump relaxes to V_inf = u + (1 - rho_f/rho_p)
 * g tau_p. `exponential` is exact for any dt/tau_p; `euler` converges at first order, is refused
 * at creation beyond dt = 2 tau_p when tau_p is constant, and fails a step (state unchanged) when a
 * velocity-dependent tau_p makes it unstable. */
#include "support.h"

static const double g = -9.81, rho_f = 1000, rho_p = 2630, tau = 0.5;
static const double v0x = 0.3, v0y = 0.2, ux = 0.1;

static double buoyant_g(void) { return (1 - rho_f / rho_p) * g; }

/* One particle at (1, 1) with (v0x, v0y) in fluid moving at (ux, 0), periodic 20 m x 20 m. */
static lpm_sim *settling_sim(const char *integrator, double dt) {
    lpm_scene *scene = make_scene(40, 40, 0.5, 0.5, dt);
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", tau);
    set_text(scene, "integrator", integrator);
    set_all_sides(scene, "periodic");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    size_t n = cell_count(sim);
    double *u = calloc(n, sizeof *u), *w = calloc(n, sizeof *w);
    for (size_t c = 0; c < n; ++c) u[c] = ux;
    OK(lpm_sim_set_fluid_velocity(sim, n, u, w, NULL));
    free(u);
    free(w);
    double x = 1, y = 1, vx = v0x, vy = v0y;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
    return sim;
}

/* The lump's velocity and centroid (there is exactly one occupied cell). */
static void lump(const lpm_sim *sim, double *vx, double *vy, double *cx, double *cy) {
    size_t n = cell_count(sim);
    double *count = get_field(sim, "count"), *fvx = get_field(sim, "velocity_x"),
           *fvy = get_field(sim, "velocity_y"), *ox = get_field(sim, "offset_x"),
           *oy = get_field(sim, "offset_y");
    size_t found = n;
    for (size_t c = 0; c < n; ++c) if (count[c] > 0) { assert_int_equal(found, n); found = c; }
    assert_true(found < n);
    *vx = fvx[found];
    *vy = fvy[found];
    *cx = ((double)(found % 40) + 0.5) * 0.5 + ox[found];
    *cy = ((double)(found / 40) + 0.5) * 0.5 + oy[found];
    free(count); free(fvx); free(fvy); free(ox); free(oy);
}

static double wrap_difference(double a, double b, double length) {
    double d = fmod(a - b, length);
    if (d > 0.5 * length) d -= length;
    if (d < -0.5 * length) d += length;
    return d;
}

static void exponential_is_exact(double ratio) {
    const double dt = ratio * tau;
    const int steps = ratio < 0.1 ? 600 : 12;
    lpm_sim *sim = settling_sim("exponential", dt);
    const double vinf_x = ux, vinf_y = buoyant_g() * tau;
    double worst_v = 0, worst_x = 0;
    for (int step = 1; step <= steps; ++step) {
        OK(lpm_sim_step(sim, 1));
        const double t = step * dt, decay = exp(-t / tau);
        const double ex_vx = vinf_x + (v0x - vinf_x) * decay, ex_vy = vinf_y + (v0y - vinf_y) * decay;
        const double ex_x = 1 + vinf_x * t + (v0x - vinf_x) * tau * -expm1(-t / tau);
        const double ex_y = 1 + vinf_y * t + (v0y - vinf_y) * tau * -expm1(-t / tau);
        double vx, vy, cx, cy;
        lump(sim, &vx, &vy, &cx, &cy);
        const double dv = hypot(vx - ex_vx, vy - ex_vy);
        const double dxy = hypot(wrap_difference(cx, ex_x, 20), wrap_difference(cy, ex_y, 20));
        const double travelled = hypot(ex_x - 1, ex_y - 1);
        if (dv > worst_v) worst_v = dv;
        if (dxy / travelled > worst_x) worst_x = dxy / travelled;
        if (!(dv <= 1e-12 * fabs(vinf_y))) fail_msg("dt/tau %g step %d: velocity off by %.3g", ratio, step, dv);
        if (!(dxy <= 1e-12 * travelled)) fail_msg("dt/tau %g step %d: position off by %.3g", ratio, step, dxy);
    }
    print_message("exponential, dt/tau_p = %g: worst velocity error %.3g m/s, position %.3g (relative)\n",
                  ratio, worst_v, worst_x);
    lpm_sim_destroy(sim);
}

static void test_exponential_exact_small_step(void **state) { (void)state; exponential_is_exact(0.01); }
static void test_exponential_exact_step_tau(void **state) { (void)state; exponential_is_exact(1); }
static void test_exponential_exact_huge_step(void **state) { (void)state; exponential_is_exact(100); }

static void test_terminal_velocity(void **state) {
    (void)state;
    for (int i = 0; i < 2; ++i) {
        lpm_sim *sim = settling_sim(i == 0 ? "exponential" : "euler", 0.5 * tau);
        OK(lpm_sim_step(sim, 400));
        double vx, vy, cx, cy;
        lump(sim, &vx, &vy, &cx, &cy);
        ASSERT_NEAR(vx, ux, 1e-12);
        ASSERT_NEAR(vy, buoyant_g() * tau, 1e-12);  /* V_inf = (1 - rho_f/rho_p) g tau_p */
        lpm_sim_destroy(sim);
    }
}

/* Euler's error in V at t = tau_p, for step dt. */
static double euler_error(double dt) {
    lpm_sim *sim = settling_sim("euler", dt);
    const int steps = (int)lround(tau / dt);
    OK(lpm_sim_step(sim, steps));
    double vx, vy, cx, cy;
    lump(sim, &vx, &vy, &cx, &cy);
    const double decay = exp(-1.0), vinf_y = buoyant_g() * tau;
    const double error = hypot(vx - (ux + (v0x - ux) * decay), vy - (vinf_y + (v0y - vinf_y) * decay));
    lpm_sim_destroy(sim);
    return error;
}

static void test_euler_first_order(void **state) {
    (void)state;
    double previous = euler_error(tau / 10);
    for (int level = 1; level <= 3; ++level) {
        const double dt = tau / (10 << level);
        const double error = euler_error(dt);
        const double ratio = previous / error;
        print_message("euler dt = tau/%d: error %.4g, ratio %.4f\n", 10 << level, error, ratio);
        assert_true(ratio > 1.9 && ratio < 2.1); /* halving dt halves the error */
        previous = error;
    }
}

static void test_euler_refused_beyond_two_tau(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(4, 4, 1, 1, 2.01 * tau);
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", tau);
    set_text(scene, "integrator", "euler");
    lpm_sim *sim = (lpm_sim *)0x1;
    REFUSED(LPM_ERROR_UNSTABLE, "unstable", lpm_sim_create(scene, &sim));
    assert_true(sim == (lpm_sim *)0x1); /* output untouched */
    assert_non_null(strstr(lpm_last_error(), "tau_p"));
    /* at exactly 2 tau_p it is (marginally) stable and accepted */
    set_real(scene, "time.dt", 2 * tau);
    sim = make_sim(scene);
    lpm_sim_destroy(sim);
    /* the computed Stokes tau_p counts too: 4 mm beads in water, tau_p = 2.34 s */
    lpm_scene_destroy(scene);
    scene = make_scene(4, 4, 1, 1, 5.0);
    set_text(scene, "drag", "stokes");
    set_text(scene, "integrator", "euler");
    REFUSED(LPM_ERROR_UNSTABLE, "unstable", lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);
}

/* Schiller-Naumann: tau_p falls as the slip grows, so a step can become unstable on the way. */
static lpm_sim *falling_steel(const char *integrator) {
    lpm_scene *scene = make_scene(4, 400, 1, 1, 0.2);
    set_real(scene, "particle.density", 8000);
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "schiller-naumann");
    set_text(scene, "integrator", integrator);
    set_text(scene, "boundary.ylo", "periodic");
    set_text(scene, "boundary.yhi", "periodic");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x = 2.5, y = 200, vx = 0, vy = 0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
    return sim;
}

static void test_euler_unstable_step_rolls_back(void **state) {
    (void)state;
    lpm_sim *sim = falling_steel("euler");
    OK(lpm_sim_step(sim, 1)); /* at rest: tau_p = tau_Stokes, stable */
    size_t length = 0;
    double *before = snapshot(sim, &length);
    REFUSED(LPM_ERROR_UNSTABLE, "unstable", lpm_sim_step(sim, 1));
    assert_unchanged(sim, before, length);
    lpm_sim_destroy(sim);
    /* the same failure inside a multi-step call rolls back every step of the call */
    sim = falling_steel("euler");
    before = snapshot(sim, &length);
    REFUSED(LPM_ERROR_UNSTABLE, "unstable", lpm_sim_step(sim, 5));
    assert_unchanged(sim, before, length);
    lpm_sim_destroy(sim);
}

/* With `exponential` the same fall reaches the Schiller-Naumann terminal velocity:
 * |V| = a tau_p(|V|) with tau_p = tau_St / (1 + 0.15 Re^0.687) [2.6]. */
static void test_schiller_naumann_terminal(void **state) {
    (void)state;
    lpm_sim *sim = falling_steel("exponential");
    OK(lpm_sim_step(sim, 400));
    size_t n = cell_count(sim);
    double *count = get_field(sim, "count"), *vy = get_field(sim, "velocity_y");
    double v = 0;
    for (size_t c = 0; c < n; ++c) if (count[c] > 0) v = vy[c];
    const double a = (1 - 1000.0 / 8000) * 9.81, tau_st = 8000 * 0.004 * 0.004 / (18 * 1e-3);
    const double re = 1000 * fabs(v) * 0.004 / 1e-3;
    const double tau_sn = re < 1000 ? tau_st / (1 + 0.15 * pow(re, 0.687)) : tau_st * 24 / (0.44 * re);
    print_message("Schiller-Naumann terminal velocity %.6f m/s, Re_p %.1f\n", v, re);
    ASSERT_NEAR(-v, a * tau_sn, 1e-9);
    free(count);
    free(vy);
    lpm_sim_destroy(sim);
}

/* Quasi basis: every quasi-particle relaxes on its own, so the velocity spread decays as
 * e^(-t/tau_p) and theta as e^(-2t/tau_p); `conservative` dispersion keeps the covariance. One big
 * cell keeps every piece in the same lump. */
static void test_quasi_basis_spread_decays(void **state) {
    (void)state;
    const double dt = 0.3 * tau;
    lpm_scene *scene = make_scene(1, 1, 1000, 1000, dt);
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", tau);
    set_text(scene, "drag.basis", "quasi");
    set_text(scene, "dispersion", "conservative");
    set_real(scene, "lattice.x0", -500);
    set_real(scene, "lattice.y0", -500);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x[3] = {0, 1, 2}, y[3] = {0, -1, 3}, vx[3] = {1, -0.5, 0.2}, vy[3] = {0.3, 0.9, -0.6};
    OK(lpm_sim_add_particles(sim, 3, x, y, NULL, vx, vy, NULL));
    double theta0, theta, px0 = get_real(sim, "momentum_x");
    OK(lpm_sim_get_field(sim, "granular_temperature", 1, &theta0));
    for (int step = 1; step <= 20; ++step) {
        OK(lpm_sim_step(sim, 1));
        OK(lpm_sim_get_field(sim, "granular_temperature", 1, &theta));
        ASSERT_NEAR(theta, theta0 * exp(-2 * step * dt / tau), 1e-13 * theta0);
        ASSERT_NEAR(get_real(sim, "momentum_x"), px0 * exp(-step * dt / tau), 1e-13 * fabs(px0));
    }
    lpm_sim_destroy(sim);
}

/* Hindered drag: a uniform suspension settles at v_t eps^n with eps = eps_3D [4.7]. */
static void test_hindered_settling(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(1, 1, 0.2, 0.2, 0.1); /* phi = 0.314 */
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "hindered");
    set_real(scene, "drag.exponent", 4.65);
    set_text(scene, "boundary.ylo", "periodic");
    set_text(scene, "boundary.yhi", "periodic");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    enum { COUNT = 1000 };
    static double x[COUNT], y[COUNT], v[COUNT];
    for (int p = 0; p < COUNT; ++p) { x[p] = 0.1; y[p] = 0.1; }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, v, v, NULL));
    double phi, vy;
    OK(lpm_sim_get_field(sim, "volume_fraction", 1, &phi));
    OK(lpm_sim_step(sim, 500));
    OK(lpm_sim_get_field(sim, "velocity_y", 1, &vy));
    const double tau_st = 2630 * 0.004 * 0.004 / (18 * 1e-3);
    const double eps = 1 - 2.0 / 3.0 * phi;
    const double v_single = (1 - 1000.0 / 2630) * -9.81 * tau_st;
    print_message("hindered: phi = %.4f, v = %.6f m/s = %.4f v_t\n", phi, vy, vy / v_single);
    ASSERT_NEAR(vy, v_single * pow(eps, 4.65), 1e-12 * fabs(v_single));
    lpm_sim_destroy(sim);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exponential_exact_small_step),
        cmocka_unit_test(test_exponential_exact_step_tau),
        cmocka_unit_test(test_exponential_exact_huge_step),
        cmocka_unit_test(test_terminal_velocity),
        cmocka_unit_test(test_euler_first_order),
        cmocka_unit_test(test_euler_refused_beyond_two_tau),
        cmocka_unit_test(test_euler_unstable_step_rolls_back),
        cmocka_unit_test(test_schiller_naumann_terminal),
        cmocka_unit_test(test_quasi_basis_spread_decays),
        cmocka_unit_test(test_hindered_settling),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
