/* Exact translation [MODEL §2.2, §3]: a lump with sigma = 0 in a uniform flow, drag off, moves its
 * centroid (cell centre + offset) by V dt every step, for displacements shorter than, equal to
 * and much longer than a cell, and never spreads into a second cell. */
#include "support.h"

enum { STEPS = 1000 };

/* Index of the one occupied cell; fails if the lump occupies none or several. */
static size_t only_occupied_cell(const double *count, size_t n) {
    size_t found = n;
    for (size_t c = 0; c < n; ++c) {
        if (count[c] != 0) {
            if (found != n) fail_msg("the lump spread into cells %zu and %zu", found, c);
            found = c;
        }
    }
    if (found == n) fail_msg("the lump vanished");
    return found;
}

/* cells_per_step along x (and cells_y along y) on an open lattice long enough for all steps,
 * or a periodic one when `periodic`. */
static void translate(double cells_x, double cells_y, int periodic) {
    const double dx = 0.05, dy = 0.04, dt = 0.5, x0 = -1.25, y0 = 3.5;
    const int nx = periodic ? 37 : (int)(fabs(cells_x) * STEPS) + 8;
    const int ny = periodic ? 23 : (int)(fabs(cells_y) * STEPS) + 8;
    lpm_scene *scene = make_scene(nx, ny, dx, dy, dt);
    set_real(scene, "lattice.x0", x0);
    set_real(scene, "lattice.y0", y0);
    if (periodic) {
        set_all_sides(scene, "periodic");
    }
    lpm_sim *sim = make_sim(scene);
    const double vx = cells_x * dx / dt, vy = cells_y * dy / dt;
    /* a uniform flow, which with drag off must change nothing */
    size_t n = cell_count(sim);
    double *u = calloc(n, sizeof *u), *w = calloc(n, sizeof *w);
    for (size_t c = 0; c < n; ++c) { u[c] = vx; w[c] = vy; }
    OK(lpm_sim_set_fluid_velocity(sim, n, u, w, NULL));
    /* five identical particles: one lump with sigma = 0 */
    /* start near the side the lump moves away from */
    const double start_x = x0 + (cells_x >= 0 ? 3.3 : nx - 3.3) * dx;
    const double start_y = y0 + (cells_y >= 0 ? 2.71 : ny - 2.71) * dy;
    double px[5], py[5], pvx[5], pvy[5];
    for (int p = 0; p < 5; ++p) { px[p] = start_x; py[p] = start_y; pvx[p] = vx; pvy[p] = vy; }
    OK(lpm_sim_add_particles(sim, 5, px, py, NULL, pvx, pvy, NULL));
    double *count = malloc(n * sizeof *count), *ox = malloc(n * sizeof *ox), *oy = malloc(n * sizeof *oy);
    double *sx = malloc(n * sizeof *sx);
    double worst = 0;
    for (int step = 1; step <= STEPS; ++step) {
        OK(lpm_sim_step(sim, 1));
        OK(lpm_sim_get_field(sim, "count", n, count));
        OK(lpm_sim_get_field(sim, "offset_x", n, ox));
        OK(lpm_sim_get_field(sim, "offset_y", n, oy));
        OK(lpm_sim_get_field(sim, "sigma_x", n, sx));
        const size_t cell = only_occupied_cell(count, n);
        ASSERT_NEAR(count[cell], 5.0, 1e-15 * 5.0 * step); /* mass: round-off only */
        assert_true(sx[cell] == 0.0);
        const size_t i = cell % (size_t)nx, j = cell / (size_t)nx;
        const double cx = x0 + ((double)i + 0.5) * dx + ox[cell];
        const double cy = y0 + ((double)j + 0.5) * dy + oy[cell];
        double ex = start_x + vx * dt * step, ey = start_y + vy * dt * step;
        if (periodic) { /* compare modulo the lattice size */
            const double lx = nx * dx, ly = ny * dy;
            ex = x0 + fmod(fmod(ex - x0, lx) + lx, lx);
            ey = y0 + fmod(fmod(ey - y0, ly) + ly, ly);
            if (fabs(cx - ex) > 0.5 * lx) ex += cx > ex ? lx : -lx;
            if (fabs(cy - ey) > 0.5 * ly) ey += cy > ey ? ly : -ly;
        }
        const double error = hypot(cx - ex, cy - ey);
        const double travelled = hypot(vx, vy) * dt * step;
        if (error > worst) worst = error;
        if (!(error <= 1e-12 * travelled && error <= 1e-12))
            fail_msg("step %d: centroid off by %.3g m after %.6g m", step, error, travelled);
    }
    print_message("%.1f x %.1f cells/step%s: worst centroid error %.3g m over %.6g m\n", cells_x,
                  cells_y, periodic ? " (periodic)" : "", worst, hypot(vx, vy) * dt * STEPS);
    free(count); free(ox); free(oy); free(sx); free(u); free(w);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

static void test_short_displacement(void **state) { (void)state; translate(0.3, 0.0, 0); }
static void test_one_cell_displacement(void **state) { (void)state; translate(1.0, 0.0, 0); }
static void test_long_displacement(void **state) { (void)state; translate(7.6, 0.0, 0); }
static void test_backwards_long_displacement(void **state) { (void)state; translate(-7.6, 0.0, 0); }
static void test_diagonal_periodic(void **state) {
    (void)state;
    translate(0.3, -1.0, 1);
    translate(7.6, 0.3, 1);
    translate(-1.0, 7.6, 1);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_short_displacement),
        cmocka_unit_test(test_one_cell_displacement),
        cmocka_unit_test(test_long_displacement),
        cmocka_unit_test(test_backwards_long_displacement),
        cmocka_unit_test(test_diagonal_periodic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
