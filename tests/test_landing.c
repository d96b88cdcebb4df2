/* landing = cell (docs/model.md §2.3): a quasi-particle lands as a slab around its end point (the
 * widest that has the lump's centroid and lies in its cell), shared among the up to 2^D cells it
 * overlaps in proportion to the overlap, each share at the centroid of its part. Checked here:
 * the shares and centroids of one lump in 2-D and 3-D against the overlap computed by hand; a
 * lump whose slab covers a cell exactly stays whole; lumps at rest beside a wall, an open side and
 * a solid cell stay put, a cold lump moving away from a wall stays cold, the upwind share through
 * an open face; mass and the whole cloud's centroid kept; the audit with walls, open and periodic
 * sides and solid cells; the memory bound counting the parts. */
#include "support.h"

/* One lump of 6 identical particles (sigma = 0) starting at `start` (in cells from the lower
 * corner) and moving `move` cells in one step on a periodic lattice of 9 x 8 (x 7) cells: the
 * counts and offsets of the cells it lands in against the overlap with each of its slab, the
 * widest that has the lump's centroid and lies in its cell (1 - 2 |offset| cells per axis). */
static void check_split(int dim, const double start[3], const double move[3]) {
    const int n[3] = {9, 8, dim == 3 ? 7 : 1};
    const double h[3] = {0.05, 0.04, 0.03}, dt = 0.5;
    lpm_scene *scene = dim == 3 ? make_scene_3d(n[0], n[1], n[2], h[0], h[1], h[2], dt)
                                : make_scene(n[0], n[1], h[0], h[1], dt);
    if (dim == 3) set_sides_3d(scene, "periodic", "periodic", "periodic");
    else set_all_sides(scene, "periodic");
    set_text(scene, "landing", "cell");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double p[3][6], v[3][6];
    for (int k = 0; k < 6; ++k)
        for (int a = 0; a < 3; ++a) {
            p[a][k] = start[a] * h[a];
            v[a][k] = move[a] * h[a] / dt;
        }
    OK(lpm_sim_add_particles(sim, 6, p[0], p[1], dim == 3 ? p[2] : NULL, v[0], v[1], dim == 3 ? v[2] : NULL));
    OK(lpm_sim_step(sim, 1));
    double *count = get_field(sim, "count");
    const char *offset_names[3] = {"offset_x", "offset_y", "offset_z"};
    double *offset[3] = {NULL, NULL, NULL};
    for (int a = 0; a < dim; ++a) offset[a] = get_field(sim, offset_names[a]);
    /* per axis: the slab [end - w/2, end + w/2] over the one or two cells it overlaps */
    int parts[3] = {1, 1, 1};
    long cell[3][2];
    double share[3][2], centroid[3][2]; /* centroid relative to that cell's centre, in cells */
    for (int a = 0; a < dim; ++a) {
        const double width = 1 - 2 * fabs(start[a] - (floor(start[a]) + 0.5));
        const double end = start[a] + move[a], low = end - 0.5 * width, high = end + 0.5 * width;
        const double face = floor(high);
        cell[a][0] = (long)floor(low);
        if (face > low) { /* straddles the face: two parts */
            parts[a] = 2;
            cell[a][1] = (long)face;
            share[a][0] = (face - low) / width;
            share[a][1] = 1 - share[a][0];
            centroid[a][0] = 0.5 * (low + face) - ((double)cell[a][0] + 0.5);
            centroid[a][1] = 0.5 * (face + high) - ((double)cell[a][1] + 0.5);
        } else {
            share[a][0] = 1;
            centroid[a][0] = end - ((double)cell[a][0] + 0.5);
        }
    }
    double expected_total = 0;
    const int combinations = parts[0] * parts[1] * parts[2];
    for (int m = 0; m < combinations; ++m) {
        long index = 0, stride = 1;
        double expected = 6;
        int side[3], rest = m;
        for (int a = 0; a < dim; ++a) {
            side[a] = rest % parts[a];
            rest /= parts[a];
            const long i = ((cell[a][side[a]] % n[a]) + n[a]) % n[a];
            index += i * stride;
            stride *= n[a];
            expected *= share[a][side[a]];
        }
        expected_total += expected;
        ASSERT_NEAR(count[index], expected, 1e-12);
        for (int a = 0; a < dim; ++a) ASSERT_NEAR(offset[a][index] / h[a], centroid[a][side[a]], 1e-11);
    }
    ASSERT_NEAR(cells_total(sim), 6.0, 1e-13);
    ASSERT_NEAR(expected_total, 6.0, 1e-13);
    size_t occupied = 0;
    for (size_t c = 0; c < cell_count(sim); ++c) occupied += count[c] > 0;
    assert_int_equal(occupied, (size_t)combinations);
    free(count);
    for (int a = 0; a < dim; ++a) free(offset[a]);
    lpm_sim_destroy(sim);
}

static void test_split_2d(void **state) {
    (void)state;
    check_split(2, (const double[3]){4.6, 4.3, 0}, (const double[3]){1.3, -0.45, 0});
    check_split(2, (const double[3]){0.2, 7.9, 0}, (const double[3]){-0.35, 0.35, 0}); /* across the wrap */
}

static void test_split_3d(void **state) {
    (void)state;
    check_split(3, (const double[3]){4.6, 4.3, 3.2}, (const double[3]){1.3, -0.45, 2.7});
    check_split(3, (const double[3]){0.2, 7.9, 6.8}, (const double[3]){-0.35, 0.35, 0.6});
}

/* A lump at a cell's centre moving a whole number of cells a step: its slab covers one cell
 * exactly, so it stays whole, as with landing = point. */
static void test_whole_cells_stay_whole(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(12, 5, 0.05, 0.04, 0.5);
    set_all_sides(scene, "periodic");
    set_text(scene, "landing", "cell");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x[4], y[4], vx[4], vy[4];
    for (int k = 0; k < 4; ++k) {
        x[k] = 2.5 * 0.05;
        y[k] = 1.5 * 0.04;
        vx[k] = 3 * 0.05 / 0.5;
        vy[k] = -1 * 0.04 / 0.5;
    }
    OK(lpm_sim_add_particles(sim, 4, x, y, NULL, vx, vy, NULL));
    for (int step = 1; step <= 20; ++step) {
        OK(lpm_sim_step(sim, 1));
        double *count = get_field(sim, "count");
        size_t occupied = 0;
        for (size_t c = 0; c < cell_count(sim); ++c) occupied += count[c] > 0;
        assert_int_equal(occupied, 1);
        const size_t expected = (size_t)((2 + 3 * step) % 12) + 12 * (size_t)(((1 - step) % 5 + 5) % 5);
        ASSERT_NEAR(count[expected], 4.0, 1e-14);
        free(count);
    }
    lpm_sim_destroy(sim);
}

/* Next to a wall, an open side and a solid cell: lumps at rest off their cells' centres stay
 * whole where they are (their slabs lie in their cells), a cold lump moving away from a wall keeps
 * its momentum and stays cold (no part is reflected), and a lump moving 0.3 cells a step from
 * its cell's centre across an open face sends 30 % of itself out, the share its slab carries
 * past the face. */
static void test_sides_and_solids(void **state) {
    (void)state;
    const int nx = 6, ny = 3;
    const double dx = 0.05, dy = 0.04, dt = 0.5;
    lpm_scene *scene = make_scene(nx, ny, dx, dy, dt);
    set_sides(scene, "wall", "open", "periodic", "periodic");
    set_text(scene, "landing", "cell");
    set_text(scene, "dispersion", "conservative");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double solid[6 * 3] = {0};
    solid[3 + nx * 2] = 1;
    OK(lpm_sim_set_field(sim, "solid", nx * ny, solid));
    /* at rest: at 5.8 cells (offset +0.3, by the open side), at 0.2 (offset -0.3, by the wall),
     * at 2.7 cells in row 2 (offset +0.2, by the solid cell) */
    double x[12], y[12], vx[12] = {0}, vy[12] = {0};
    const double at[3][2] = {{5.8, 0.5}, {0.2, 1.5}, {2.7, 2.5}};
    for (int k = 0; k < 12; ++k) {
        x[k] = at[k / 4][0] * dx;
        y[k] = at[k / 4][1] * dy;
    }
    OK(lpm_sim_add_particles(sim, 12, x, y, NULL, vx, vy, NULL));
    OK(lpm_sim_step(sim, 10));
    double *count = get_field(sim, "count"), *ox = get_field(sim, "offset_x");
    const size_t cells[3] = {5, 0 + nx, 2 + 2 * nx};
    for (int k = 0; k < 3; ++k) {
        ASSERT_NEAR(count[cells[k]], 4.0, 1e-14);
        ASSERT_NEAR(ox[cells[k]] / dx, at[k][0] - floor(at[k][0]) - 0.5, 1e-12);
    }
    assert_true(get_real(sim, "particles_out_xhi") == 0);
    free(count);
    free(ox);
    lpm_sim_destroy(sim);

    /* a cold lump at 5.8 cells moving away from a wall on xhi at 0.1 cells a step */
    scene = make_scene(nx, ny, dx, dy, dt);
    set_sides(scene, "open", "wall", "periodic", "periodic");
    set_text(scene, "landing", "cell");
    set_text(scene, "dispersion", "conservative");
    sim = make_sim(scene);
    lpm_scene_destroy(scene);
    for (int k = 0; k < 4; ++k) {
        x[k] = 5.8 * dx;
        y[k] = 1.5 * dy;
        vx[k] = -0.1 * dx / dt;
        vy[k] = 0;
    }
    OK(lpm_sim_add_particles(sim, 4, x, y, NULL, vx, vy, NULL));
    const double momentum = get_real(sim, "momentum_x");
    for (int step = 0; step < 5; ++step) {
        OK(lpm_sim_step(sim, 1));
        ASSERT_NEAR(get_real(sim, "momentum_x"), momentum, 1e-15 * fabs(momentum));
        double *theta = get_field(sim, "granular_temperature");
        for (size_t c = 0; c < (size_t)(nx * ny); ++c) assert_true(theta[c] < 1e-30);
        free(theta);
    }
    lpm_sim_destroy(sim);

    /* from the centre of the last cell across the open side at 0.3 cells a step */
    scene = make_scene(nx, ny, dx, dy, dt);
    set_sides(scene, "wall", "open", "periodic", "periodic");
    set_text(scene, "landing", "cell");
    sim = make_sim(scene);
    lpm_scene_destroy(scene);
    for (int k = 0; k < 4; ++k) {
        x[k] = 5.5 * dx;
        vx[k] = 0.3 * dx / dt;
    }
    OK(lpm_sim_add_particles(sim, 4, x, y, NULL, vx, vy, NULL));
    OK(lpm_sim_step(sim, 1));
    ASSERT_NEAR(get_real(sim, "particles_out_xhi"), 0.3 * 4, 1e-13);
    ASSERT_NEAR(cells_total(sim), 0.7 * 4, 1e-13);
    lpm_sim_destroy(sim);
}

/* A cloud with a spread of velocities and conservative dispersion (which keeps each cell's
 * momentum) on a lattice large enough that nothing leaves: after every step the cells hold the
 * cloud's particles, and their count-weighted centroid is where the cloud's momentum carries it. */
static void test_mass_and_centroid_kept(void **state) {
    (void)state;
    const int nx = 60, ny = 50;
    const double dx = 0.05, dy = 0.04, dt = 0.1;
    lpm_scene *scene = make_scene(nx, ny, dx, dy, dt);
    set_text(scene, "landing", "cell");
    set_text(scene, "dispersion", "conservative");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    enum { COUNT = 3000 };
    static double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
    uint64_t seed = 5;
    double mx = 0, my = 0, px = 0, py = 0;
    for (int p = 0; p < COUNT; ++p) {
        x[p] = (25 + 10 * test_random(&seed)) * dx;
        y[p] = (20 + 10 * test_random(&seed)) * dy;
        vx[p] = 0.2 * (test_random(&seed) - 0.4);
        vy[p] = 0.2 * (test_random(&seed) - 0.5);
        mx += x[p];
        my += y[p];
        px += vx[p];
        py += vy[p];
    }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
    const size_t n = cell_count(sim);
    for (int step = 1; step <= 25; ++step) {
        OK(lpm_sim_step(sim, 1));
        double *count = get_field(sim, "count"), *ox = get_field(sim, "offset_x"), *oy = get_field(sim, "offset_y");
        double total = 0, cx = 0, cy = 0;
        for (size_t c = 0; c < n; ++c) {
            total += count[c];
            cx += count[c] * (((double)(c % (size_t)nx) + 0.5) * dx + ox[c]);
            cy += count[c] * (((double)(c / (size_t)nx) + 0.5) * dy + oy[c]);
        }
        ASSERT_NEAR(total, COUNT, 1e-10);
        ASSERT_NEAR(cx / total, (mx + px * dt * step) / COUNT, 1e-12);
        ASSERT_NEAR(cy / total, (my + py * dt * step) / COUNT, 1e-12);
        free(count);
        free(ox);
        free(oy);
    }
    lpm_sim_destroy(sim);
}

/* The audit (the cells hold what was added less what left) after many steps with walls, open
 * and periodic sides and solid cells in 3-D, with drag, gravity and kinetic collisions. */
static void test_audit_3d(void **state) {
    (void)state;
    const int nx = 8, ny = 7, nz = 6;
    lpm_scene *scene = make_scene_3d(nx, ny, nz, 0.02, 0.02, 0.02, 0.004);
    set_sides_3d(scene, "wall", "open", "periodic");
    set_real(scene, "boundary.restitution", 0.7);
    const char *texts[][2] = {{"landing", "cell"}, {"dispersion", "conservative"}, {"collisions", "on"},
                              {"collision.model", "kinetic"}, {"collision.transport", "collisional"},
                              {"drag", "stokes"}, {"gravity", "on"}};
    for (size_t i = 0; i < sizeof texts / sizeof *texts; ++i) set_text(scene, texts[i][0], texts[i][1]);
    set_real(scene, "gravity.x", -3);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    const size_t n = cell_count(sim);
    double *solid = calloc(n, sizeof *solid);
    for (int k = 0; k < nz; ++k) solid[4 + (size_t)nx * (3 + (size_t)ny * (size_t)k)] = 1;
    OK(lpm_sim_set_field(sim, "solid", n, solid));
    enum { COUNT = 2000 };
    static double x[COUNT], y[COUNT], z[COUNT], vx[COUNT], vy[COUNT], vz[COUNT];
    uint64_t seed = 9;
    for (int p = 0; p < COUNT; ++p) {
        do {
            x[p] = 0.16 * test_random(&seed);
            y[p] = 0.14 * test_random(&seed);
            z[p] = 0.12 * test_random(&seed);
        } while (solid[(size_t)(x[p] / 0.02) + (size_t)nx * ((size_t)(y[p] / 0.02) + (size_t)ny * (size_t)(z[p] / 0.02))]);
        vx[p] = 3 * (test_random(&seed) - 0.5);
        vy[p] = 0.5 * (test_random(&seed) - 0.5);
        vz[p] = 3 * (test_random(&seed) - 0.5);
    }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, z, vx, vy, vz));
    OK(lpm_sim_step(sim, 400));
    const double held = cells_total(sim), ledger = get_real(sim, "particles");
    const double out = get_real(sim, "particles_out_ylo") + get_real(sim, "particles_out_yhi");
    print_message("landing = cell, 3-D audit: cells hold %.12g, ledger %.12g, %.6g left through the open sides\n", held,
                  ledger, out);
    assert_true(out > 0 && held > 0);
    ASSERT_NEAR(held, ledger, 1e-9 * COUNT);
    ASSERT_NEAR(ledger, COUNT - out, 1e-9 * COUNT);
    double *count = get_field(sim, "count");
    for (size_t c = 0; c < n; ++c)
        if (solid[c] != 0) assert_true(count[c] == 0);
    free(count);
    free(solid);
    lpm_sim_destroy(sim);
}

/* The memory bound counts up to 2^D parts a piece under landing = cell. */
static void test_memory_bound_counts_parts(void **state) {
    (void)state;
    double bound[2];
    const char *landings[] = {"point", "cell"};
    for (int l = 0; l < 2; ++l) {
        lpm_scene *scene = make_scene_3d(20, 20, 20, 0.01, 0.01, 0.01, 0.01);
        set_text(scene, "landing", landings[l]);
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        double x[1] = {0.1}, y[1] = {0.1}, z[1] = {0.1}, v[1] = {0};
        OK(lpm_sim_add_particles(sim, 1, x, y, z, v, v, v));
        bound[l] = get_real(sim, "memory_bound");
        lpm_sim_destroy(sim);
    }
    assert_true(bound[1] > bound[0]);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_split_2d),
        cmocka_unit_test(test_split_3d),
        cmocka_unit_test(test_whole_cells_stay_whole),
        cmocka_unit_test(test_sides_and_solids),
        cmocka_unit_test(test_mass_and_centroid_kept),
        cmocka_unit_test(test_audit_3d),
        cmocka_unit_test(test_memory_bound_counts_parts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
