/* Boundaries [MODEL §6] through the C API: walls mirror the path and reverse the normal velocity
 * times the restitution, open sides count what leaves (on the side the path meets first), and
 * solid cells reflect like walls, for jumps of any length. */
#include "support.h"

static lpm_scene *scene_with_sides(int nx, int ny, const char *xlo, const char *xhi, const char *ylo,
                                   const char *yhi, double dt) {
    lpm_scene *scene = make_scene(nx, ny, 0.1, 0.1, dt);
    set_sides(scene, xlo, xhi, ylo, yhi);
    return scene;
}

static size_t only_cell(const lpm_sim *sim) {
    size_t n = cell_count(sim), found = n;
    double *count = get_field(sim, "count");
    for (size_t c = 0; c < n; ++c) if (count[c] > 0) { assert_int_equal(found, n); found = c; }
    free(count);
    assert_true(found < n);
    return found;
}

static double field_at(const lpm_sim *sim, const char *name, size_t cell) {
    double *values = get_field(sim, name);
    double value = values[cell];
    free(values);
    return value;
}

static void test_wall_restitution(void **state) {
    (void)state;
    lpm_scene *scene = scene_with_sides(10, 3, "wall", "wall", "wall", "wall", 0.1);
    set_real(scene, "boundary.restitution", 0.5);
    lpm_sim *sim = make_sim(scene);
    /* from x = 0.85 at 2 m/s: 0.2 m in a step, 0.05 past the wall at 1.0, mirrored to 1 - 0.025 */
    double x = 0.85, y = 0.15, vx = 2.0, vy = 0.0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
    OK(lpm_sim_step(sim, 1));
    const size_t c = only_cell(sim);
    assert_int_equal(c, 9 + 10 * 1);
    ASSERT_NEAR(field_at(sim, "velocity_x", c), -1.0, 1e-15);
    ASSERT_NEAR(0.95 + field_at(sim, "offset_x", c), 0.975, 1e-15);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

static void test_corner_exit_side(void **state) {
    (void)state;
    lpm_scene *scene = scene_with_sides(10, 10, "open", "open", "open", "open", 1.0);
    lpm_sim *sim = make_sim(scene);
    /* from (0.95, 0.75) moving (1, 0.5) m/s: meets x = 1 after 0.05 m, y = 1 after 0.5 s */
    double x[2] = {0.95, 0.05}, y[2] = {0.75, 0.05}, vx[2] = {1.0, -0.1}, vy[2] = {0.5, -1.0};
    OK(lpm_sim_add_particles(sim, 2, x, y, NULL, vx, vy, NULL));
    OK(lpm_sim_step(sim, 1));
    assert_true(get_real(sim, "particles_out_xhi") == 1.0);
    assert_true(get_real(sim, "particles_out_ylo") == 1.0);
    assert_true(get_real(sim, "particles") == 0.0);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* A lattice with a solid block: jumps of up to 100 cells per step, in every direction, never end
 * inside a solid cell and lose nothing. */
static void test_long_jumps_around_solids(void **state) {
    (void)state;
    const char *kinds[][4] = {{"periodic", "periodic", "periodic", "periodic"},
                              {"wall", "wall", "wall", "wall"},
                              {"periodic", "periodic", "wall", "wall"}};
    for (int k = 0; k < 3; ++k) {
        enum { NX = 30, NY = 20 };
        lpm_scene *scene = scene_with_sides(NX, NY, kinds[k][0], kinds[k][1], kinds[k][2], kinds[k][3], 1.0);
        set_real(scene, "boundary.restitution", 0.9);
        lpm_sim *sim = make_sim(scene);
        double solid[NX * NY] = {0};
        for (int j = 6; j < 12; ++j) for (int i = 10; i < 13; ++i) solid[i + NX * j] = 1; /* a block */
        for (int i = 0; i < NX; i += 4) solid[i + NX * 17] = 1;                               /* posts */
        OK(lpm_sim_set_field(sim, "solid", NX * NY, solid));
        uint64_t seed = 5;
        enum { COUNT = 400 };
        double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
        for (int p = 0; p < COUNT; ++p) {
            do {
                x[p] = NX * 0.1 * test_random(&seed);
                y[p] = NY * 0.1 * test_random(&seed);
            } while (solid[(int)(x[p] / 0.1) + NX * (int)(y[p] / 0.1)]);
            const double angle = 2 * M_PI * test_random(&seed), speed = 10.0 * test_random(&seed);
            vx[p] = speed * cos(angle); /* up to 100 cells per step */
            vy[p] = speed * sin(angle);
        }
        OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
        for (int step = 0; step < 50; ++step) {
            OK(lpm_sim_step(sim, 1));
            double *count = get_field(sim, "count");
            for (int c = 0; c < NX * NY; ++c)
                if (solid[c] && count[c] != 0) fail_msg("%s: particles in solid cell %d", kinds[k][0], c);
            free(count);
            ASSERT_NEAR(get_real(sim, "particles"), COUNT, 1e-12 * COUNT);
        }
        lpm_sim_destroy(sim);
        lpm_scene_destroy(scene);
    }
}

static void test_solid_cell_reflects_lump(void **state) {
    (void)state;
    lpm_scene *scene = scene_with_sides(10, 3, "open", "open", "open", "open", 0.1);
    lpm_sim *sim = make_sim(scene);
    double solid[30] = {0};
    solid[6 + 10] = 1;
    OK(lpm_sim_set_field(sim, "solid", 30, solid));
    /* from x = 0.45 at 2 m/s: reaches the solid face at 0.6 after 0.15 m, mirrored to 0.55 */
    double x = 0.45, y = 0.15, vx = 2.0, vy = 0.0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
    OK(lpm_sim_step(sim, 1));
    const size_t c = only_cell(sim);
    assert_int_equal(c, 5 + 10);
    ASSERT_NEAR(field_at(sim, "velocity_x", c), -2.0, 1e-15);
    ASSERT_NEAR(0.55 + field_at(sim, "offset_x", c), 0.55, 1e-15);
    /* adding a particle into a solid cell is refused */
    x = 0.65;
    REFUSED(LPM_ERROR_OUTSIDE_LATTICE, "solid", lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL));
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wall_restitution),
        cmocka_unit_test(test_corner_exit_side),
        cmocka_unit_test(test_long_jumps_around_solids),
        cmocka_unit_test(test_solid_cell_reflects_lump),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
