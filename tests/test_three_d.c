/* Three-dimensional lattices through the C API (docs/model.md §1; a scene is 3-D when
 * lattice.nz is set): exact translation along each axis and a diagonal, exact exponential
 * settling, recombination that keeps N and the kinetic energy, the conservation audit with every
 * kind of side on all three axes, solid cells, restart and thread counts bit for bit, the hindered
 * closure's 3-D voidage, dense packing, and the refusals of a 3-D scene and of z arguments. */
#include "support.h"

static const char *const fields_3d[] = {
    "count", "volume_fraction", "velocity_x", "velocity_y", "velocity_z", "mean_velocity_x", "mean_velocity_y",
    "mean_velocity_z", "offset_x", "offset_y", "offset_z", "sigma_x", "sigma_y", "sigma_z",
    "granular_temperature", "drag_work", "collision_work", "collision_count", "fluid_force_x", "fluid_force_y",
    "fluid_force_z", "kinetic_energy", "solid", "fluid_velocity_x", "fluid_velocity_y", "fluid_velocity_z"};
enum { FIELDS_3D = sizeof fields_3d / sizeof fields_3d[0] };
static const char *const scalars_3d[] = {"time", "steps", "particles", "particles_added", "particles_out",
                                         "kinetic_energy", "momentum_x", "momentum_y", "momentum_z",
                                         "drag_work_total", "collision_work_total", "particles_out_zlo",
                                         "particles_out_zhi"};
enum { SCALARS_3D = sizeof scalars_3d / sizeof scalars_3d[0] };


/* Every field and scalar of a 3-D simulation, concatenated. */
static double *snapshot_3d(const lpm_sim *sim, size_t *length) {
    const size_t n = cell_count(sim), total = n * FIELDS_3D + SCALARS_3D;
    double *values = malloc(total * sizeof *values);
    assert_non_null(values);
    for (size_t f = 0; f < FIELDS_3D; ++f) OK(lpm_sim_get_field(sim, fields_3d[f], n, values + f * n));
    for (size_t s = 0; s < SCALARS_3D; ++s) OK(lpm_sim_get_real(sim, scalars_3d[s], values + n * FIELDS_3D + s));
    *length = total;
    return values;
}

static void assert_same_3d(const lpm_sim *a, const lpm_sim *b, const char *what) {
    size_t la = 0, lb = 0;
    double *va = snapshot_3d(a, &la), *vb = snapshot_3d(b, &lb);
    assert_int_equal(la, lb);
    const size_t n = cell_count(a);
    for (size_t i = 0; i < la; ++i)
        if (memcmp(&va[i], &vb[i], sizeof *va) != 0) {
            if (i < n * FIELDS_3D)
                fail_msg("%s: field %s, cell %zu: %.17g vs %.17g", what, fields_3d[i / n], i % n, va[i], vb[i]);
            fail_msg("%s: scalar %s: %.17g vs %.17g", what, scalars_3d[i - n * FIELDS_3D], va[i], vb[i]);
        }
    free(va);
    free(vb);
}

/* Parcels at random places and velocities in every cell of the k-layers [k0, k1). */
static void add_random_3d(lpm_sim *sim, int nx, int ny, int k0, int k1, double h, int per_cell, double speed,
                          uint64_t seed) {
    const size_t count = (size_t)nx * ny * (k1 - k0) * per_cell;
    double *p[6], *w = malloc(count * sizeof *w);
    for (int a = 0; a < 6; ++a) p[a] = malloc(count * sizeof *p[a]);
    size_t q = 0;
    for (int k = k0; k < k1; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                for (int m = 0; m < per_cell; ++m, ++q) {
                    p[0][q] = (i + 0.02 + 0.96 * test_random(&seed)) * h;
                    p[1][q] = (j + 0.02 + 0.96 * test_random(&seed)) * h;
                    p[2][q] = (k + 0.02 + 0.96 * test_random(&seed)) * h;
                    for (int a = 3; a < 6; ++a) p[a][q] = speed * (test_random(&seed) - 0.5);
                    w[q] = 1 + 3 * test_random(&seed);
                }
    OK(lpm_sim_add_parcels(sim, count, p[0], p[1], p[2], p[3], p[4], p[5], w));
    for (int a = 0; a < 6; ++a) free(p[a]);
    free(w);
}

/* ---- translation ---------------------------------------------------------------------------- */

/* A lump with sigma = 0, drag off, moving (cx, cy, cz) cells a step on a periodic 37 x 23 x 19
 * lattice: its centroid moves by V dt every step, to round-off, and it never occupies a second
 * cell. */
static void translate_3d(double cx, double cy, double cz) {
    const int nx = 37, ny = 23, nz = 19, steps = getenv("LPM_TEST_QUICK") ? 60 : 300;
    const double h[3] = {0.05, 0.04, 0.03}, dt = 0.5, origin[3] = {-1.25, 3.5, 0.75};
    lpm_scene *scene = make_scene_3d(nx, ny, nz, h[0], h[1], h[2], dt);
    set_real(scene, "lattice.x0", origin[0]);
    set_real(scene, "lattice.y0", origin[1]);
    set_real(scene, "lattice.z0", origin[2]);
    set_sides_3d(scene, "periodic", "periodic", "periodic");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    const int cells[3] = {nx, ny, nz};
    const double v[3] = {cx * h[0] / dt, cy * h[1] / dt, cz * h[2] / dt};
    const double start[3] = {origin[0] + 3.3 * h[0], origin[1] + 2.71 * h[1], origin[2] + 4.45 * h[2]};
    double x[3] = {start[0], start[0], start[0]}, y[3] = {start[1], start[1], start[1]};
    double z[3] = {start[2], start[2], start[2]}, vx[3] = {v[0], v[0], v[0]}, vy[3] = {v[1], v[1], v[1]};
    double vz[3] = {v[2], v[2], v[2]};
    OK(lpm_sim_add_particles(sim, 3, x, y, z, vx, vy, vz));
    const size_t n = cell_count(sim);
    assert_int_equal(n, (size_t)nx * ny * nz);
    const char *offsets[3] = {"offset_x", "offset_y", "offset_z"};
    double worst = 0;
    for (int step = 1; step <= steps; ++step) {
        OK(lpm_sim_step(sim, 1));
        double *count = get_field(sim, "count");
        size_t cell = n;
        for (size_t c = 0; c < n; ++c)
            if (count[c] != 0) {
                if (cell != n) fail_msg("step %d: the lump spread into cells %zu and %zu", step, cell, c);
                cell = c;
            }
        if (cell == n) fail_msg("step %d: the lump vanished", step);
        ASSERT_NEAR(count[cell], 3.0, 1e-14);
        free(count);
        const size_t index[3] = {cell % nx, (cell / nx) % ny, cell / ((size_t)nx * ny)};
        for (int a = 0; a < 3; ++a) {
            double *offset = get_field(sim, offsets[a]);
            const double at = origin[a] + ((double)index[a] + 0.5) * h[a] + offset[cell];
            free(offset);
            const double length = cells[a] * h[a];
            double expected = start[a] + v[a] * dt * step;
            expected = origin[a] + fmod(fmod(expected - origin[a], length) + length, length);
            double error = fabs(at - expected);
            error = fmin(error, fabs(error - length));
            worst = fmax(worst, error);
            if (!(error <= 1e-11)) fail_msg("step %d, axis %d: centroid off by %.3g m", step, a, error);
        }
    }
    print_message("3-D translation (%.1f, %.1f, %.1f) cells/step: worst centroid error %.3g m in %d steps\n", cx, cy,
                  cz, worst, steps);
    lpm_sim_destroy(sim);
}

static void test_translation_along_each_axis(void **state) {
    (void)state;
    for (int a = 0; a < 3; ++a)
        for (int s = 0; s < 3; ++s) {
            const double speeds[3] = {0.3, 1.0, 7.6};
            double c[3] = {0, 0, 0};
            c[a] = speeds[s];
            translate_3d(c[0], c[1], c[2]);
        }
}

static void test_translation_along_a_diagonal(void **state) {
    (void)state;
    translate_3d(0.3, -0.3, 0.3);
    translate_3d(1.0, 1.0, -1.0);
    translate_3d(7.6, -7.6, 7.6);
}

/* ---- settling ------------------------------------------------------------------------------- */

/* Stokes drag, gravity on (default (0, 0, -9.81) in 3-D): a lump released at rest has
 * w(t) = -v_t (1 - exp(-t / tau_p)) exactly along z, and nothing along x and y. */
static void test_exponential_settling_is_exact(void **state) {
    (void)state;
    const double tau = 0.02, dt = 0.013;
    lpm_scene *scene = make_scene_3d(3, 3, 400, 0.01, 0.01, 0.01, dt);
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", tau);
    set_text(scene, "gravity", "on");
    set_sides_3d(scene, "periodic", "periodic", "open");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x = 0.015, y = 0.015, z = 3.9, v = 0;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, &z, &v, &v, &v));
    const double terminal = tau * (1 - 1000.0 / 2630) * 9.81;
    double worst = 0;
    for (int step = 1; step <= 40; ++step) {
        OK(lpm_sim_step(sim, 1));
        const double expected = -terminal * -expm1(-step * dt / tau);
        const double mz = get_real(sim, "momentum_z") / (2630 * M_PI * pow(0.004, 3) / 6);
        const double mx = get_real(sim, "momentum_x"), my = get_real(sim, "momentum_y");
        worst = fmax(worst, fabs(mz - expected) / terminal);
        assert_true(mx == 0 && my == 0);
    }
    print_message("3-D exponential settling: worst |w - w_exact| / v_t = %.3g over 40 steps\n", worst);
    assert_true(worst <= 1e-13);
    lpm_sim_destroy(sim);
}

/* The hindered closure takes eps = 1 - phi in 3-D (a volume fraction; the pseudo-3-D
 * 1 - (2/3) phi belongs to 2-D): one cell's lump settles at v_t (1 - phi)^n. */
static void test_hindered_closure_uses_the_volume_fraction(void **state) {
    (void)state;
    const double h = 0.01, d = 1e-3, phi = 0.2;
    lpm_scene *scene = make_scene_3d(1, 1, 200, h, h, h, 0.05);
    set_real(scene, "particle.diameter", d);
    set_text(scene, "drag", "hindered");
    set_text(scene, "gravity", "on");
    set_sides_3d(scene, "periodic", "periodic", "open");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x = 0.5 * h, y = 0.5 * h, z = 195.5 * h, v = 0, w = phi * h * h * h / (M_PI * d * d * d / 6);
    OK(lpm_sim_add_parcels(sim, 1, &x, &y, &z, &v, &v, &v, &w));
    OK(lpm_sim_step(sim, 50)); /* 50 relaxation times of the hindered tau_p */
    double *phi_now = get_field(sim, "volume_fraction"), *vz = get_field(sim, "velocity_z");
    size_t cell = 0;
    while (!(phi_now[cell] > 0)) ++cell;
    const double tau = 2630 * d * d / (18 * 1e-3), v_t = tau * (1 - 1000.0 / 2630) * 9.81;
    print_message("hindered in 3-D: phi %.6g, w = %.9g, v_t (1 - phi)^n = %.9g\n", phi_now[cell], vz[cell],
                  -v_t * pow(1 - phi, 4.65));
    ASSERT_NEAR(phi_now[cell], phi, 1e-12);
    ASSERT_NEAR(vz[cell], -v_t * pow(1 - phi, 4.65), 1e-9 * v_t);
    free(phi_now);
    free(vz);
    lpm_sim_destroy(sim);
}

/* Richardson-Zaki in 3-D: identical lumps at phi in every cell of a periodic box settle together
 * at v_t (1 - phi)^n, to round-off, with packing off and on (between equal cells the face fluxes
 * change nothing). */
static void test_identical_lumps_settle_at_richardson_zaki(void **state) {
    (void)state;
    const double h = 0.01, d = 1e-3, phi = 0.3;
    for (int packing = 0; packing < 2; ++packing) {
        lpm_scene *scene = make_scene_3d(4, 4, 4, h, h, h, 0.02);
        set_real(scene, "particle.diameter", d);
        set_text(scene, "drag", "hindered");
        set_text(scene, "gravity", "on");
        set_text(scene, "packing", packing ? "on" : "off");
        set_sides_3d(scene, "periodic", "periodic", "periodic");
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        double x[64], y[64], z[64], v[64] = {0}, w[64];
        for (int c = 0; c < 64; ++c) {
            x[c] = (c % 4 + 0.5) * h;
            y[c] = (c / 4 % 4 + 0.5) * h;
            z[c] = (c / 16 + 0.5) * h;
            w[c] = phi * h * h * h / (M_PI * d * d * d / 6);
        }
        OK(lpm_sim_add_parcels(sim, 64, x, y, z, v, v, v, w));
        OK(lpm_sim_step(sim, 200)); /* 80 hindered relaxation times */
        const double tau = 2630 * d * d / (18 * 1e-3), v_t = tau * (1 - 1000.0 / 2630) * 9.81;
        const double law = -v_t * pow(1 - phi, 4.65);
        const double mean = get_real(sim, "momentum_z") / (2630 * M_PI * d * d * d / 6 * get_real(sim, "particles"));
        double *phi_now = get_field(sim, "volume_fraction");
        for (int c = 0; c < 64; ++c) ASSERT_NEAR(phi_now[c], phi, 1e-12);
        free(phi_now);
        print_message("identical lumps in 3-D, packing %s: %.15g m/s against v_t (1 - phi)^n = %.15g\n",
                      packing ? "on" : "off", mean, law);
        ASSERT_NEAR(mean, law, 1e-12 * v_t);
        lpm_sim_destroy(sim);
    }
}

/* ---- recombination and the audit ----------------------------------------------------------- */

/* Two lumps of different velocities meeting in one cell (conservative dispersion): N and the
 * kinetic energy are kept to round-off. */
static void test_recombination_keeps_count_and_energy(void **state) {
    (void)state;
    lpm_scene *scene = make_scene_3d(5, 5, 5, 0.1, 0.1, 0.1, 1.0);
    set_text(scene, "dispersion", "conservative");
    set_sides_3d(scene, "periodic", "periodic", "periodic");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x[2] = {0.05, 0.25}, y[2] = {0.25, 0.25}, z[2] = {0.25, 0.15};
    double vx[2] = {0.2, 0}, vy[2] = {0.03, -0.02}, vz[2] = {0, 0.1}, w[2] = {3, 5};
    OK(lpm_sim_add_parcels(sim, 2, x, y, z, vx, vy, vz, w));
    const double energy = get_real(sim, "kinetic_energy");
    OK(lpm_sim_step(sim, 1));
    double *count = get_field(sim, "count");
    int occupied = 0;
    for (size_t c = 0; c < cell_count(sim); ++c) occupied += count[c] > 0;
    free(count);
    assert_int_equal(occupied, 1);
    ASSERT_NEAR(cells_total(sim), 8.0, 1e-14);
    ASSERT_NEAR(get_real(sim, "kinetic_energy"), energy, 1e-15 * energy);
    for (int k = 0; k < 20; ++k) OK(lpm_sim_step(sim, 1));
    ASSERT_NEAR(get_real(sim, "kinetic_energy"), energy, 1e-14 * energy);
    lpm_sim_destroy(sim);
}

/* The conservation audit: 10 000 steps (300 under LPM_TEST_QUICK) of a random suspension with
 * gravity and drag, sides open on x, walls on y, periodic on z (and each permutation): the cells
 * hold particles_added - particles_out to round-off, and what left went out through open sides. */
static void audit(const char *x, const char *y, const char *z) {
    const int steps = getenv("LPM_TEST_QUICK") ? 300 : 10000;
    lpm_scene *scene = make_scene_3d(4, 4, 4, 0.01, 0.01, 0.01, 0.002);
    set_sides_3d(scene, x, y, z);
    set_text(scene, "drag", "stokes");
    set_text(scene, "gravity", "on");
    set_real(scene, "gravity.x", 0.3);
    set_real(scene, "gravity.y", -0.2);
    set_text(scene, "dispersion", "conservative");
    set_real(scene, "threads", 1);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    add_random_3d(sim, 4, 4, 0, 4, 0.01, 3, 0.4, 7);
    double worst = 0;
    for (int s = 0; s < steps; s += 100) {
        OK(lpm_sim_step(sim, 100));
        const double added = get_real(sim, "particles_added"), out = get_real(sim, "particles_out");
        worst = fmax(worst, fabs(cells_total(sim) - (added - out)) / added);
    }
    double per_side = 0;
    const char *sides[] = {"particles_out_xlo", "particles_out_xhi", "particles_out_ylo",
                           "particles_out_yhi", "particles_out_zlo", "particles_out_zhi"};
    const char *kinds[] = {x, x, y, y, z, z};
    for (int s = 0; s < 6; ++s) {
        const double out = get_real(sim, sides[s]);
        if (strcmp(kinds[s], "open") != 0) assert_true(out == 0);
        per_side += out;
    }
    ASSERT_NEAR(per_side, get_real(sim, "particles_out"), 1e-12 * get_real(sim, "particles_added"));
    print_message("audit x %s, y %s, z %s: %d steps, worst ledger error %.3g, %.4g of %.4g out\n", x, y, z, steps,
                  worst, get_real(sim, "particles_out"), get_real(sim, "particles_added"));
    assert_true(worst <= 1e-12);
    lpm_sim_destroy(sim);
}

static void test_audit_with_every_kind_of_side(void **state) {
    (void)state;
    audit("open", "wall", "periodic");
    audit("periodic", "open", "wall");
    audit("wall", "periodic", "open");
}

/* ---- solid cells ----------------------------------------------------------------------------- */

/* A lump moving along z into a solid cell is reflected off it (walls all round, e = 1): it never
 * enters a solid cell and keeps its speed. */
static void test_solid_cells_reflect(void **state) {
    (void)state;
    lpm_scene *scene = make_scene_3d(3, 3, 10, 0.01, 0.01, 0.01, 0.01);
    set_sides_3d(scene, "wall", "wall", "wall");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double solid[90] = {0};
    solid[1 + 3 * (1 + 3 * 7)] = 1; /* cell (1, 1, 7) */
    OK(lpm_sim_set_field(sim, "solid", 90, solid));
    double x = 0.015, y = 0.015, z = 0.025, v = 0, vz = 0.37;
    OK(lpm_sim_add_particles(sim, 1, &x, &y, &z, &v, &v, &vz));
    for (int step = 0; step < 60; ++step) {
        OK(lpm_sim_step(sim, 1));
        double *count = get_field(sim, "count");
        assert_true(count[1 + 3 * (1 + 3 * 7)] == 0);
        free(count);
        ASSERT_NEAR(fabs(get_real(sim, "momentum_z")), 0.37 * 2630 * M_PI * pow(0.004, 3) / 6, 1e-15);
    }
    lpm_sim_destroy(sim);
}

/* ---- bits: restart and threads ------------------------------------------------------------- */

static lpm_sim *busy_scene(int threads) {
    lpm_scene *scene = make_scene_3d(6, 5, 7, 0.01, 0.01, 0.01, 0.003);
    set_sides_3d(scene, "periodic", "wall", "open");
    set_text(scene, "drag", "schiller-naumann");
    set_text(scene, "gravity", "on");
    set_text(scene, "diffusion", "on");
    set_real(scene, "diffusion.coefficient", 2e-3);
    set_text(scene, "collisions", "on"); /* the paper's procedure, with its impact normal [3.19] */
    set_real(scene, "threads", threads);
    set_real(scene, "threads.serial_below", 0); /* a thread team even on this small lattice */
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    const size_t n = 6 * 5 * 7;
    double u[6 * 5 * 7], v[6 * 5 * 7], w[6 * 5 * 7];
    for (size_t c = 0; c < n; ++c) {
        u[c] = 0.05 * sin(0.7 * (double)(c % 6));
        v[c] = 0.02 * cos(0.5 * (double)(c / 6 % 5));
        w[c] = 0.1 * sin(0.3 * (double)(c / 30));
    }
    OK(lpm_sim_set_fluid_velocity(sim, n, u, v, w));
    add_random_3d(sim, 6, 5, 2, 6, 0.01, 2, 0.5, 3);
    return sim;
}

static void test_thread_counts_give_the_same_bits(void **state) {
    (void)state;
    lpm_sim *one = busy_scene(1), *many[3] = {busy_scene(2), busy_scene(3), busy_scene(5)};
    for (int k = 0; k < 5; ++k) {
        OK(lpm_sim_step(one, 8));
        for (int m = 0; m < 3; ++m) {
            OK(lpm_sim_step(many[m], 8));
            assert_same_3d(one, many[m], "threads");
        }
    }
    lpm_sim_destroy(one);
    for (int m = 0; m < 3; ++m) lpm_sim_destroy(many[m]);
}

static void test_restart_is_bit_identical(void **state) {
    (void)state;
    lpm_sim *straight = busy_scene(1);
    OK(lpm_sim_step(straight, 15));
    size_t size = 0;
    unsigned char *bytes = save(straight, &size);
    lpm_sim *loaded = NULL;
    OK(lpm_sim_load(bytes, size, &loaded));
    free(bytes);
    assert_same_3d(straight, loaded, "just loaded");
    OK(lpm_sim_step(straight, 25));
    OK(lpm_sim_step(loaded, 25));
    assert_same_3d(straight, loaded, "after 25 more steps");
    lpm_sim_destroy(straight);
    lpm_sim_destroy(loaded);
}

/* ---- dense packing ------------------------------------------------------------------------- */

/* A suspension settling onto a wall in 3-D with packing = on: no cell ever above Phi_p, mass kept,
 * and a bed at Phi_p forms. */
static void test_packing_holds_the_limit(void **state) {
    (void)state;
    const double h = 0.01, d = 1e-3;
    lpm_scene *scene = make_scene_3d(3, 3, 12, h, h, h, 0.01);
    set_real(scene, "particle.diameter", d);
    set_sides_3d(scene, "periodic", "periodic", "wall");
    set_text(scene, "drag", "hindered");
    set_text(scene, "gravity", "on");
    set_text(scene, "packing", "on");
    set_real(scene, "threads", 1);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    const double per_cell = 0.4 * h * h * h / (M_PI * d * d * d / 6);
    double x[54], y[54], z[54], v[54] = {0}, w[54];
    int q = 0;
    for (int k = 6; k < 12; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i, ++q) {
                x[q] = (i + 0.5) * h;
                y[q] = (j + 0.5) * h;
                z[q] = (k + 0.5) * h;
                w[q] = per_cell;
            }
    OK(lpm_sim_add_parcels(sim, 54, x, y, z, v, v, v, w));
    double largest = 0;
    for (int step = 0; step < 400; ++step) {
        OK(lpm_sim_step(sim, 1));
        double *phi = get_field(sim, "volume_fraction");
        for (size_t c = 0; c < cell_count(sim); ++c) largest = fmax(largest, phi[c]);
        free(phi);
    }
    double *phi = get_field(sim, "volume_fraction");
    print_message("3-D packing: largest phi %.17g over 400 steps, bottom cell %.6g\n", largest, phi[0]);
    assert_true(largest <= 0.64 * (1 + 1e-12));
    ASSERT_NEAR(phi[0], 0.64, 1e-9);
    free(phi);
    ASSERT_NEAR(cells_total(sim), 54 * per_cell, 1e-12 * 54 * per_cell);
    lpm_sim_destroy(sim);
}

/* ---- refusals ------------------------------------------------------------------------------ */

static void test_refusals(void **state) {
    (void)state;
    /* z names in a 2-D scene, a 3-D scene without lattice.dz */
    lpm_scene *flat = make_scene(4, 4, 0.01, 0.01, 0.01);
    set_real(flat, "lattice.dz", 0.01);
    lpm_sim *sim = NULL;
    REFUSED(LPM_ERROR_INCOMPATIBLE, "lattice.nz", lpm_sim_create(flat, &sim));
    lpm_scene_destroy(flat);
    flat = make_scene(4, 4, 0.01, 0.01, 0.01);
    set_text(flat, "boundary.zlo", "wall");
    REFUSED(LPM_ERROR_INCOMPATIBLE, "3-D", lpm_sim_create(flat, &sim));
    lpm_scene_destroy(flat);
    lpm_scene *deep = make_scene(4, 4, 0.01, 0.01, 0.01);
    set_real(deep, "lattice.nz", 3);
    REFUSED(LPM_ERROR_MISSING_PARAMETER, "lattice.dz", lpm_sim_create(deep, &sim));
    set_real(deep, "lattice.dz", 0.01);
    set_text(deep, "boundary.zlo", "periodic");
    REFUSED(LPM_ERROR_INCOMPATIBLE, "boundary.zhi", lpm_sim_create(deep, &sim));
    set_text(deep, "boundary.zhi", "periodic");
    sim = make_sim(deep);
    lpm_scene_destroy(deep);
    assert_true(get_real(sim, "nz") == 3 && get_real(sim, "ncells") == 48);
    /* z arguments: required in 3-D */
    double x = 0.005, y = 0.005, z = 0.005, v = 0, u[48] = {0};
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "z", lpm_sim_add_particles(sim, 1, &x, &y, NULL, &v, &v, &v));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "vz", lpm_sim_add_particles(sim, 1, &x, &y, &z, &v, &v, NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "uz", lpm_sim_set_fluid_velocity(sim, 48, u, u, NULL));
    REFUSED(LPM_ERROR_SIZE_MISMATCH, "48", lpm_sim_set_fluid_velocity(sim, 16, u, u, u));
    double bad[48] = {0};
    bad[47] = NAN;
    REFUSED(LPM_ERROR_INVALID_VALUE, "uz", lpm_sim_set_fluid_velocity(sim, 48, u, u, bad));
    OK(lpm_sim_get_field(sim, "fluid_velocity_z", 48, bad));
    assert_true(bad[47] == 0); /* the refused call changed nothing */
    z = 0.031;
    REFUSED(LPM_ERROR_OUTSIDE_LATTICE, "z", lpm_sim_add_particles(sim, 1, &x, &y, &z, &v, &v, &v));
    assert_true(get_real(sim, "particles") == 0);
    lpm_sim_destroy(sim);
    /* and the _z names are unknown in 2-D */
    lpm_scene *plane = make_scene(4, 4, 0.01, 0.01, 0.01);
    lpm_sim *flat_sim = make_sim(plane);
    lpm_scene_destroy(plane);
    double out[16];
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "velocity_z", lpm_sim_get_field(flat_sim, "velocity_z", 16, out));
    double value = 0;
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "momentum_z", lpm_sim_get_real(flat_sim, "momentum_z", &value));
    lpm_sim_destroy(flat_sim);
}

/* The misuse suite's refusals on a 3-D simulation, each changing nothing (every field and scalar
 * compared bit for bit): NULL arrays, wrong cell counts, non-finite values in z components,
 * particles outside along z (the whole call refused), a solid mask over particles, unknown names. */
static void test_misuse_changes_nothing(void **state) {
    (void)state;
    lpm_sim *sim = busy_scene(1);
    OK(lpm_sim_step(sim, 3));
    const size_t n = cell_count(sim);
    size_t length = 0;
    double *before = snapshot_3d(sim, &length);
    double *a = calloc(n + 1, sizeof *a), value = 0;
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "x", lpm_sim_add_particles(sim, 1, NULL, a, a, a, a, a));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "z", lpm_sim_add_parcels(sim, 1, a, a, NULL, a, a, a, NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "uz", lpm_sim_set_fluid_velocity(sim, n, a, a, NULL));
    REFUSED(LPM_ERROR_SIZE_MISMATCH, "ncells", lpm_sim_set_field(sim, "fluid_velocity_z", n + 1, a));
    REFUSED(LPM_ERROR_SIZE_MISMATCH, "ncells", lpm_sim_get_field(sim, "velocity_z", n - 1, a));
    double x[3] = {0.01, 0.02, 0.03}, y[3] = {0.01, 0.02, 0.03}, z[3] = {0.01, 0.02, NAN}, v[3] = {0};
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_sim_add_particles(sim, 3, x, y, z, v, v, v));
    z[2] = 0.0700001; /* just above the top face at nz dz = 0.07 */
    REFUSED(LPM_ERROR_OUTSIDE_LATTICE, "particle 2", lpm_sim_add_particles(sim, 3, x, y, z, v, v, v));
    z[2] = 0.03;
    v[1] = INFINITY;
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_sim_add_parcels(sim, 3, x, y, z, v, v, v, NULL));
    v[1] = 0;
    double *u = calloc(n, sizeof *u);
    u[n - 1] = -INFINITY;
    REFUSED(LPM_ERROR_INVALID_VALUE, "uz", lpm_sim_set_fluid_velocity(sim, n, a, a, u));
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_sim_set_field(sim, "fluid_velocity_z", n, u));
    double *count = get_field(sim, "count");
    for (size_t c = 0; c < n; ++c) u[c] = count[c] > 0;
    REFUSED(LPM_ERROR_INVALID_VALUE, "cannot be made solid", lpm_sim_set_field(sim, "solid", n, u));
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "velocity_w", lpm_sim_get_field(sim, "velocity_w", n, a));
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "momentum_w", lpm_sim_get_real(sim, "momentum_w", &value));
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "velocity_z", lpm_sim_set_field(sim, "velocity_z", n, a));
    REFUSED(LPM_ERROR_INVALID_VALUE, "nsteps", lpm_sim_step(sim, -1));
    free(count); free(u); free(a);
    size_t after_length = 0;
    double *after = snapshot_3d(sim, &after_length);
    assert_int_equal(after_length, length);
    assert_memory_equal(before, after, length * sizeof *before);
    free(before); free(after);
    lpm_sim_destroy(sim);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_translation_along_each_axis),
        cmocka_unit_test(test_translation_along_a_diagonal),
        cmocka_unit_test(test_exponential_settling_is_exact),
        cmocka_unit_test(test_hindered_closure_uses_the_volume_fraction),
        cmocka_unit_test(test_identical_lumps_settle_at_richardson_zaki),
        cmocka_unit_test(test_recombination_keeps_count_and_energy),
        cmocka_unit_test(test_audit_with_every_kind_of_side),
        cmocka_unit_test(test_solid_cells_reflect),
        cmocka_unit_test(test_thread_counts_give_the_same_bits),
        cmocka_unit_test(test_restart_is_bit_identical),
        cmocka_unit_test(test_packing_holds_the_limit),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_misuse_changes_nothing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
