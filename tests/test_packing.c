/* Dense packing (packing = on, packing.limit Phi_p; issue 13): no cell's volume_fraction exceeds
 * Phi_p after any step, over the drag laws, integrators, dispersions and step lengths; nothing is
 * lost; the contact rule in single steps; packing = off changes no bit; the thread count changes
 * no bit; a checkpoint continues bit-identically; a bed at rest stays at rest, with the limit
 * reached next to the walls; particles arriving on a bed spread along it; a bed the fluid lifts; the overflow moves momentum with the mass;
 * additions, solid masks and sealed regions beyond the capacity are refused with the state
 * unchanged, and a lattice filled to exactly its capacity is accepted and steps. Set
 * LPM_TEST_QUICK=1 to shorten the runs (used under valgrind). */
#include "support.h"

#include <time.h>

/* 1 mm beads in 1 cm cells: one particle is phi = pi d^2 / (4 dx dy) = 7.85e-3 of a cell, so a
 * cell holds about 81 particles at Phi_p = 0.64. */
enum { NX = 16, NY = 24 };
static const double H = 0.01, D = 1e-3;

static double phi_of_one(void) { return M_PI * D * D / (4.0 * (H * H)); }
static double capacity(double limit) { return limit / phi_of_one(); }

static int quick(void) { return getenv("LPM_TEST_QUICK") != NULL; }

static lpm_scene *packing_scene(int nx, int ny, double dt) {
    lpm_scene *scene = make_scene(nx, ny, H, H, dt);
    set_real(scene, "particle.diameter", D);
    set_text(scene, "packing", "on");
    set_real(scene, "threads", 1); /* the small lattices here step fastest on one thread */
    return scene;
}

/* A suspension in the upper part of the box: rows [from, to) at volume fraction phi, four
 * parcels per cell at random places with random velocities of size `speed` (plus vy0). */
static void add_suspension(lpm_sim *sim, int nx, int from, int to, double phi, double speed, double vy0,
                           uint64_t seed) {
    const int per_cell = 4, count = nx * (to - from) * per_cell;
    double *x = malloc(count * sizeof *x), *y = malloc(count * sizeof *y), *vx = malloc(count * sizeof *vx),
           *vy = malloc(count * sizeof *vy), *w = malloc(count * sizeof *w);
    int p = 0;
    for (int j = from; j < to; ++j)
        for (int i = 0; i < nx; ++i)
            for (int k = 0; k < per_cell; ++k, ++p) {
                x[p] = (i + 0.02 + 0.96 * test_random(&seed)) * H;
                y[p] = (j + 0.02 + 0.96 * test_random(&seed)) * H;
                vx[p] = speed * (test_random(&seed) - 0.5);
                vy[p] = vy0 + speed * (test_random(&seed) - 0.5);
                w[p] = phi / phi_of_one() / per_cell;
            }
    OK(lpm_sim_add_parcels(sim, (size_t)count, x, y, NULL, vx, vy, NULL, w));
    free(x); free(y); free(vx); free(vy); free(w);
}

/* One parcel of `weight` particles at the centre of cell (i, j), velocity (vx, vy). */
static void add_lump(lpm_sim *sim, int i, int j, double weight, double vx, double vy) {
    double x = (i + 0.5) * H, y = (j + 0.5) * H;
    OK(lpm_sim_add_parcels(sim, 1, &x, &y, NULL, &vx, &vy, NULL, &weight));
}

static double max_fraction(const lpm_sim *sim) {
    double *phi = get_field(sim, "volume_fraction"), worst = 0;
    for (size_t c = 0; c < cell_count(sim); ++c) worst = fmax(worst, phi[c]);
    free(phi);
    return worst;
}

/* Every field finite; returns |sum of count - (added - out)| / added. */
static double check_state(const lpm_sim *sim, const char *what, int step) {
    const size_t n = cell_count(sim);
    for (size_t f = 0; f < ALL_FIELDS_COUNT; ++f) {
        double *values = get_field(sim, all_fields[f]);
        for (size_t c = 0; c < n; ++c)
            if (!isfinite(values[c])) fail_msg("%s, step %d: %s[%zu] = %g", what, step, all_fields[f], c, values[c]);
        free(values);
    }
    const double added = get_real(sim, "particles_added"), out = get_real(sim, "particles_out");
    const double error = fabs(cells_total(sim) - (added - out)) / added;
    if (!(error <= 1e-12))
        fail_msg("%s, step %d: the cells hold %.17g, the ledger says %.17g (relative %.3g)", what, step,
                 cells_total(sim), added - out, error);
    return error;
}

/* Steps one at a time, checking the limit, finiteness and the ledger after every step; returns
 * the largest phi / Phi_p seen and the largest mass error. */
static void run_checked(lpm_sim *sim, int steps, double limit, const char *what, double *worst_ratio,
                        double *worst_mass) {
    for (int step = 1; step <= steps; ++step) {
        const lpm_status status = lpm_sim_step(sim, 1);
        if (status != LPM_OK) fail_msg("%s, step %d: %s: %s", what, step, lpm_status_name(status), lpm_last_error());
        const double phi = max_fraction(sim);
        if (!(phi <= limit * (1 + 1e-12)))
            fail_msg("%s, step %d: max volume_fraction %.17g > Phi_p = %.17g (by %.3g)", what, step, phi, limit,
                     phi / limit - 1);
        *worst_ratio = fmax(*worst_ratio, phi / limit);
        *worst_mass = fmax(*worst_mass, check_state(sim, what, step));
    }
}

/* Fields only (the scalars time and steps move on while a bed rests). */
static double *field_snapshot(const lpm_sim *sim, size_t *length) {
    const size_t n = cell_count(sim);
    double *values = malloc(n * ALL_FIELDS_COUNT * sizeof *values);
    assert_non_null(values);
    for (size_t f = 0; f < ALL_FIELDS_COUNT; ++f) OK(lpm_sim_get_field(sim, all_fields[f], n, values + f * n));
    *length = n * ALL_FIELDS_COUNT;
    return values;
}

static void assert_fields_unchanged(const lpm_sim *sim, double *before, size_t length, const char *what) {
    size_t now_length = 0;
    double *now = field_snapshot(sim, &now_length);
    assert_int_equal(now_length, length);
    const size_t n = cell_count(sim);
    for (size_t i = 0; i < length; ++i)
        if (memcmp(&now[i], &before[i], sizeof *now) != 0)
            fail_msg("%s: field %s, cell %zu (%zu, %zu): %.17g -> %.17g", what, all_fields[i / n], i % n, i % n % NX,
                     i % n / NX, before[i], now[i]);
    free(now);
    free(before);
}

/* ---- never above the limit ------------------------------------------------------------------- */

/* A settling suspension in a closed box (walls of restitution 0.5) over the step lengths, drag
 * laws, integrators and dispersions. dt = 0.01 s and tau_St = dt / ratio (drag.tau, or for
 * Schiller-Naumann the viscosity that gives it); gravity is raised with the ratio (to 80 ratio
 * m/s^2 when that exceeds g) so that the terminal velocity stays near half a cell per step and
 * the stiff runs pack a bed too. */
static void settle(double ratio, const char *drag, const char *integrator, const char *dispersion, double limit,
                   int steps, double *worst_ratio, double *worst_mass) {
    const double dt = 0.01, tau = dt / ratio;
    lpm_scene *scene = packing_scene(NX, NY, dt);
    set_all_sides(scene, "wall");
    set_real(scene, "boundary.restitution", 0.5);
    set_text(scene, "gravity", "on");
    set_real(scene, "gravity.y", -fmax(9.81, 80 * ratio));
    set_text(scene, "drag", drag);
    if (strcmp(drag, "schiller-naumann") == 0) set_real(scene, "fluid.viscosity", 2630 * D * D / (18 * tau));
    else set_real(scene, "drag.tau", tau);
    set_text(scene, "integrator", integrator);
    set_text(scene, "dispersion", dispersion);
    if (limit > 0) set_real(scene, "packing.limit", limit);
    else limit = 0.64;
    set_real(scene, "threads", 1);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    add_suspension(sim, NX, 8, 21, 0.3, 0.4, -0.2, 3);
    char what[160];
    snprintf(what, sizeof what, "dt/tau %g, %s, %s, %s, Phi_p %g", ratio, drag, integrator, dispersion, limit);
    double reached = 0;
    run_checked(sim, steps, limit, what, &reached, worst_mass);
    /* not vacuous: the run did pack cells to the limit (the shortened runs need not) */
    if (!quick() && !(reached >= 1 - 1e-9)) fail_msg("%s: max volume_fraction only %.6g Phi_p", what, reached);
    *worst_ratio = fmax(*worst_ratio, reached);
    lpm_sim_destroy(sim);
}

/* euler only where dt <= 2 tau_p holds in every cell: Stokes up to dt/tau_St = 1, hindered (tau_p
 * down to 0.075 tau_St at Phi) up to 0.1, Schiller-Naumann (tau_p < tau_St/(1 + 0.15 Re^0.687))
 * up to 0.1. */
static int euler_stable(const char *drag, double ratio) {
    if (strcmp(drag, "stokes") == 0) return ratio <= 1;
    return ratio <= 0.1;
}

static void never_above(double limit) {
    const double ratios[] = {1e-3, 1e-1, 1, 10, 1e2, 1e4};
    const char *drags[] = {"stokes", "hindered", "schiller-naumann"};
    const char *integrators[] = {"exponential", "verlet", "euler"};
    const char *dispersions[] = {"paper", "conservative"};
    const int steps = quick() ? 20 : 80;
    double worst_ratio = 0, worst_mass = 0;
    int runs = 0;
    const clock_t start = clock();
    for (int r = 0; r < 6; ++r)
        for (int d = 0; d < 3; ++d)
            for (int i = 0; i < 3; ++i) {
                if (i == 2 && !euler_stable(drags[d], ratios[r])) continue;
                for (int s = 0; s < 2; ++s, ++runs)
                    settle(ratios[r], drags[d], integrators[i], dispersions[s], limit, steps, &worst_ratio,
                           &worst_mass);
            }
    print_message("Phi_p = %g: %d runs of %d steps, max phi/Phi_p - 1 = %.3g, worst mass error %.3g (%.2f s)\n",
                  limit > 0 ? limit : 0.64, runs, steps, worst_ratio - 1, worst_mass,
                  (double)(clock() - start) / CLOCKS_PER_SEC);
}

static void test_never_above_the_limit(void **state) {
    (void)state;
    never_above(0); /* packing.limit unset: collision.max_packing, 0.64 */
}

static void test_never_above_a_lower_limit(void **state) {
    (void)state;
    never_above(0.5);
}

/* ---- contact ------------------------------------------------------------------------------------ */

static double cell_value(const lpm_sim *sim, const char *field, int cell) {
    double *values = get_field(sim, field), value = values[cell];
    free(values);
    return value;
}

/* The contact rule, one step at a time (no drag, 1 m/s = one cell a step, identical
 * quasi-particles): a packed cell moving into a wall stops at the resting offset
 * (1 - f) h / 2 = 0, its centre, with its velocity towards the wall removed; half a cell's fill
 * moving into a packed cell at rest stops a quarter cell from its centre; with gravity the packed
 * cell with room under it lets the particles in, and the overflow takes them down. */
static void test_contact_stops_at_the_resting_offset(void **state) {
    (void)state;
    const double full = capacity(0.64);
    for (int gravity = 0; gravity < 2; ++gravity) {
        lpm_scene *scene = packing_scene(8, 4, 0.01);
        set_all_sides(scene, "wall");
        if (gravity) set_text(scene, "gravity", "on");
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        const int against_wall = 0 + 8 * 1, packed = 4 + 8 * 2, moving = 5 + 8 * 2, under = 4 + 8 * 1;
        add_lump(sim, 0, 1, full, -1, 0); /* into the xlo wall */
        add_lump(sim, 4, 2, full, 0, 0);
        add_lump(sim, 5, 2, 0.5 * full, -1, 0);
        OK(lpm_sim_step(sim, 1));
        if (!gravity) {
            assert_true(cell_value(sim, "count", against_wall) == full);
            assert_true(cell_value(sim, "velocity_x", against_wall) == 0);
            assert_true(cell_value(sim, "offset_x", against_wall) == 0);
            assert_true(cell_value(sim, "count", moving) == 0.5 * full);
            assert_true(cell_value(sim, "velocity_x", moving) == 0);
            ASSERT_NEAR(cell_value(sim, "offset_x", moving), -0.25 * H, 1e-15);
            assert_true(cell_value(sim, "count", packed) == full);
            assert_true(cell_value(sim, "velocity_x", packed) == 0);
        } else {
            assert_true(cell_value(sim, "count", moving) == 0);
            ASSERT_NEAR(cell_value(sim, "count", packed), full, 1e-12 * full);
            ASSERT_NEAR(cell_value(sim, "count", under), 0.5 * full, 1e-12 * full);
        }
        print_message("gravity %s: against the wall v_x %g, offset_x %g h; half fill into the packed cell: count %.6g, "
                      "offset_x %.6g h; the cell under the packed one holds %.6g\n", gravity ? "on" : "off",
                      cell_value(sim, "velocity_x", against_wall), cell_value(sim, "offset_x", against_wall) / H,
                      cell_value(sim, "count", moving) / full, cell_value(sim, "offset_x", moving) / H,
                      cell_value(sim, "count", under) / full);
        assert_true(max_fraction(sim) <= 0.64 * (1 + 1e-12));
        lpm_sim_destroy(sim);
    }
}

/* ---- packing = off, threads ------------------------------------------------------------------ */

/* A settling bed with a solid block and a fluid flow: every stage of the packing at work. */
static lpm_sim *suspension_scene_with(const char *packing, double limit, int threads, double phi, const char *drag) {
    lpm_scene *scene = make_scene(NX, NY, H, H, 0.005);
    set_real(scene, "particle.diameter", D);
    if (packing) set_text(scene, "packing", packing);
    if (limit > 0) set_real(scene, "packing.limit", limit);
    set_sides(scene, "wall", "wall", "wall", "open");
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", drag);
    set_text(scene, "dispersion", "conservative");
    set_real(scene, "threads", threads);
    set_real(scene, "threads.serial_below", 0); /* a thread team even on this small lattice */
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double solid[NX * NY] = {0}, u[NX * NY], w[NX * NY];
    for (int j = 2; j < 5; ++j) solid[7 + NX * j] = solid[8 + NX * j] = 1;
    OK(lpm_sim_set_field(sim, "solid", NX * NY, solid));
    for (int c = 0; c < NX * NY; ++c) {
        u[c] = 0.05 * sin(0.4 * (c % NX));
        w[c] = 0.03 * cos(0.3 * (c / NX));
    }
    OK(lpm_sim_set_fluid_velocity(sim, NX * NY, u, w, NULL));
    add_suspension(sim, NX, 6, 22, phi, 0.6, -0.5, 11);
    return sim;
}

static lpm_sim *suspension_scene(const char *packing, double limit, int threads, double phi) {
    return suspension_scene_with(packing, limit, threads, phi, "schiller-naumann");
}
static lpm_sim *bed_scene(const char *packing, int threads) { return suspension_scene(packing, 0, threads, 0.35); }

static void test_packing_off_changes_nothing(void **state) {
    (void)state;
    /* packing unset, off, and off with a packing.limit (which then means nothing) */
    lpm_sim *unset = bed_scene(NULL, 1), *off = bed_scene("off", 1), *on = bed_scene("on", 1);
    lpm_sim *off_limit = suspension_scene("off", 0.5, 1, 0.35);
    for (int k = 0; k < 6; ++k) {
        OK(lpm_sim_step(unset, 20));
        OK(lpm_sim_step(off, 20));
        OK(lpm_sim_step(off_limit, 20));
        OK(lpm_sim_step(on, 20));
        size_t length = 0;
        double *expected = snapshot(unset, &length);
        assert_unchanged(off, expected, length);
        expected = snapshot(unset, &length);
        assert_unchanged(off_limit, expected, length);
    }
    /* and the scene is one where packing = on does matter */
    const double phi_off = max_fraction(off), phi_on = max_fraction(on);
    print_message("after 120 steps: max phi %.4g with packing off, %.4g with packing on\n", phi_off, phi_on);
    assert_true(phi_off > 0.64 * 1.01);
    assert_true(phi_on <= 0.64 * (1 + 1e-12));
    lpm_sim_destroy(unset);
    lpm_sim_destroy(off);
    lpm_sim_destroy(off_limit);
    lpm_sim_destroy(on);
}

/* packing = on leaves a flow that stays below the limit alone, bit for bit: no side closes and
 * nothing overflows unless a cell is packed. */
static void test_packing_on_leaves_dilute_flow_alone(void **state) {
    (void)state;
    lpm_sim *off = suspension_scene("off", 0, 1, 0.08), *on = suspension_scene("on", 0, 1, 0.08);
    double largest = 0;
    for (int k = 0; k < 60; ++k) {
        OK(lpm_sim_step(off, 1));
        OK(lpm_sim_step(on, 1));
        largest = fmax(largest, max_fraction(off));
    }
    print_message("dilute suspension: max phi %.4g over 60 steps; packing on and off the same bits\n", largest);
    assert_true(largest < 0.64 * (1 - 1e-9));
    size_t length = 0;
    double *expected = snapshot(off, &length);
    assert_unchanged(on, expected, length);
    lpm_sim_destroy(off);
    lpm_sim_destroy(on);
}

/* With either drag basis of the packing rules (a slab or a point for Schiller-Naumann, Kynch's
 * face fluxes and fans for the hindered closure). */
static void thread_count_changes_no_bit(const char *drag) {
    lpm_sim *one = suspension_scene_with("on", 0, 1, 0.35, drag);
    lpm_sim *many[2] = {suspension_scene_with("on", 0, 2, 0.35, drag), suspension_scene_with("on", 0, 3, 0.35, drag)};
    for (int k = 0; k < 12; ++k) {
        OK(lpm_sim_step(one, 10));
        for (int m = 0; m < 2; ++m) {
            OK(lpm_sim_step(many[m], 10));
            size_t length = 0;
            double *expected = snapshot(one, &length);
            assert_unchanged(many[m], expected, length);
        }
    }
    assert_true(max_fraction(one) >= 0.64 * (1 - 1e-9)); /* a bed did form */
    lpm_sim_destroy(one);
    lpm_sim_destroy(many[0]);
    lpm_sim_destroy(many[1]);
}

static void test_thread_count_changes_no_bit(void **state) {
    (void)state;
    thread_count_changes_no_bit("schiller-naumann");
    thread_count_changes_no_bit("hindered");
}

/* A packing run saved while the bed forms and loaded again continues bit-identically (the
 * checkpoint keeps packing = on and packing.limit), and the loaded simulation still refuses what
 * would exceed the capacity. */
static void test_checkpoint_continues(void **state) {
    (void)state;
    lpm_sim *straight = bed_scene("on", 1), *saved = bed_scene("on", 1);
    OK(lpm_sim_step(straight, 60));
    OK(lpm_sim_step(saved, 25));
    size_t size = 0;
    unsigned char *bytes = save(saved, &size);
    lpm_sim_destroy(saved);
    lpm_sim *loaded = NULL;
    OK(lpm_sim_load(bytes, size, &loaded));
    free(bytes);
    OK(lpm_sim_step(loaded, 35));
    size_t length = 0;
    double *expected = snapshot(straight, &length);
    assert_unchanged(loaded, expected, length);
    double x = 0.005, y = 0.235, v = 0, weight = 1e6;
    REFUSED(LPM_ERROR_INVALID_VALUE, "packing.limit", lpm_sim_add_parcels(loaded, 1, &x, &y, NULL, &v, &v, NULL, &weight));
    lpm_sim_destroy(loaded);
    lpm_sim_destroy(straight);
}

/* ---- a bed at rest ----------------------------------------------------------------------------- */

static lpm_sim *resting_box(double dt) {
    lpm_scene *scene = packing_scene(NX, NY, dt);
    set_all_sides(scene, "wall");
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "stokes");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    return sim;
}

static void assert_rests(lpm_sim *sim, int steps, const char *what) {
    size_t length = 0;
    double *before = field_snapshot(sim, &length);
    const double particles = get_real(sim, "particles");
    OK(lpm_sim_step(sim, steps));
    assert_fields_unchanged(sim, before, length, what);
    assert_true(get_real(sim, "particles") == particles);
    const double energy = get_real(sim, "kinetic_energy");
    if (!(energy < 1e-300)) fail_msg("%s: kinetic energy %.17g after %d steps at rest", what, energy, steps);
}

/* A bed placed at Phi_p on the bottom wall, five full rows and a partial sixth, at rest: once the
 * partial layer has come to rest on the bed, nothing changes by one bit. */
static void test_placed_bed_stays_at_rest(void **state) {
    (void)state;
    lpm_sim *sim = resting_box(0.005);
    const double full = capacity(0.64);
    for (int j = 0; j < 6; ++j)
        for (int i = 0; i < NX; ++i) add_lump(sim, i, j, j < 5 ? full : 0.4 * full, 0, 0);
    OK(lpm_sim_step(sim, 20));
    double *offset = get_field(sim, "offset_y");
    print_message("placed bed: the partial layer rests at offset_y %.6g h (resting offset -(1 - 0.4)/2 = -0.3)\n",
                  offset[NX * 5] / H);
    ASSERT_NEAR(offset[NX * 5], -0.3 * H, 1e-12);
    free(offset);
    assert_rests(sim, 500, "placed bed");
    lpm_sim_destroy(sim);
}

/* A column settled into a bed (walls all round). With `stiff` drag (tau_p = dt / 10, gravity
 * raised to 160 m/s^2 so that it falls a cell per step) the velocities left in the bed underflow
 * to exactly 0 within a hundred steps; with the default Stokes tau_p (0.146 s = 15 dt) they decay
 * by e^-0.07 a step and never reach 0 in such a run. */
static lpm_sim *settled_column(int stiff, int settle_steps) {
    lpm_scene *scene = packing_scene(NX, NY, 0.01);
    set_all_sides(scene, "wall");
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "stokes");
    if (stiff) {
        set_real(scene, "drag.tau", 1e-3);
        set_real(scene, "gravity.y", -160);
    }
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    add_suspension(sim, NX, 8, 21, 0.3, 0.2, 0, 5);
    OK(lpm_sim_step(sim, settle_steps));
    return sim;
}

static void test_settled_column_stays_at_rest(void **state) {
    (void)state;
    lpm_sim *sim = settled_column(1, 400);
    print_message("settled column after 400 steps: kinetic energy %.3g J, max phi %.17g\n",
                  get_real(sim, "kinetic_energy"), max_fraction(sim));
    assert_rests(sim, 500, "settled column");
    lpm_sim_destroy(sim);
}

/* In a settled column the cells next to the bottom wall, and those next to the side walls that
 * lie under the bed's surface (the cell above holds at least 1 % of a full cell), hold Phi_p
 * within 1 %. */
static void limit_next_to_the_walls(int stiff) {
    lpm_sim *sim = settled_column(stiff, 400);
    double *phi = get_field(sim, "volume_fraction");
    double lowest_bottom = 1, lowest_side = 1, surface_side = 1;
    int covered = 0;
    for (int i = 0; i < NX; ++i) {
        lowest_bottom = fmin(lowest_bottom, phi[i] / 0.64);
        if (!(phi[i] >= 0.99 * 0.64)) fail_msg("bottom cell %d: phi %.6g < 0.99 Phi_p", i, phi[i]);
    }
    for (int e = 0; e < 2; ++e) {
        const int i = e ? NX - 1 : 0;
        int j = 0;
        for (; j + 1 < NY && phi[i + NX * (j + 1)] >= 0.01 * 0.64; ++j, ++covered) {
            lowest_side = fmin(lowest_side, phi[i + NX * j] / 0.64);
            if (!(phi[i + NX * j] >= 0.99 * 0.64))
                fail_msg("side cell (%d, %d) under the surface: phi %.6g < 0.99 Phi_p", i, j, phi[i + NX * j]);
        }
        surface_side = fmin(surface_side, phi[i + NX * j] / 0.64);
    }
    int full_rows = 0;
    for (int j = 0; j < NY; ++j) {
        int full = 1;
        for (int i = 0; i < NX; ++i) full = full && phi[i + NX * j] >= 0.64 * (1 - 1e-9);
        if (!full) break;
        ++full_rows;
    }
    print_message("%s drag: %d rows full all across; lowest phi/Phi_p next to the bottom wall %.6f, next to the side "
                  "walls under the surface %.6f (%d cells), at the surface %.3f\n", stiff ? "stiff" : "default",
                  full_rows, lowest_bottom, lowest_side, covered, surface_side);
    free(phi);
    lpm_sim_destroy(sim);
}

static void test_limit_next_to_the_walls(void **state) {
    (void)state;
    limit_next_to_the_walls(1);
    limit_next_to_the_walls(0);
}

/* A bed the fluid lifts: a closed box, a bed at Phi_p on the bottom wall and the fluid moving up
 * at three times the particles' terminal speed (Stokes, tau_p = 0.146 s, w_t = 0.89 m/s). The
 * drift of resting particles, u + tau_p a, points up: the bed leaves the bottom and packs under
 * the top wall, never above the limit, nothing lost. */
static void test_bed_lifted_by_the_fluid(void **state) {
    (void)state;
    lpm_scene *scene = packing_scene(NX, NY, 0.005);
    set_all_sides(scene, "wall");
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "stokes");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    const size_t n = NX * NY;
    double *u = calloc(n, sizeof *u), *w = malloc(n * sizeof *w);
    const double terminal = 2630 * D * D / (18 * 1e-3) * (1 - 1000.0 / 2630) * 9.81;
    for (size_t c = 0; c < n; ++c) w[c] = 3 * terminal;
    OK(lpm_sim_set_fluid_velocity(sim, n, u, w, NULL));
    free(u);
    free(w);
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < NX; ++i) add_lump(sim, i, j, capacity(0.64), 0, 0);
    double worst_ratio = 0, worst_mass = 0;
    run_checked(sim, quick() ? 40 : 150, 0.64, "bed lifted by the fluid", &worst_ratio, &worst_mass);
    double *count = get_field(sim, "count");
    double bottom = 0, top = 0, total = 0, height = 0;
    for (int i = 0; i < NX; ++i) {
        bottom += count[i];
        top += count[i + NX * (NY - 1)];
    }
    for (size_t c = 0; c < n; ++c) {
        total += count[c];
        height += count[c] * ((double)(c / NX) + 0.5);
    }
    free(count);
    print_message("bed lifted by the fluid: centroid at %.3g cells (was 2), bottom row %.3g, top row %.3g of a full "
                  "row; max phi/Phi_p - 1 = %.3g, mass error %.3g\n", height / total, bottom / (NX * capacity(0.64)),
                  top / (NX * capacity(0.64)), worst_ratio - 1, worst_mass);
    if (!quick()) {
        assert_true(height / total > 12); /* the bed has left the bottom */
        assert_true(top >= 0.99 * NX * capacity(0.64)); /* and packs under the top wall */
    }
    lpm_sim_destroy(sim);
}

/* ---- the hindered suspension: Kynch's face fluxes (model/settling_flux.hpp) ------------------- */

/* Water, d = 1 mm, rho_p = 2630: tau_p and v_t of one particle (Stokes). */
static double test_tau_p(void) { return 2630 * D * D / (18 * 1e-3); }
static double test_v_t(void) { return test_tau_p() * (1 - 1000.0 / 2630) * 9.81; }
static double hindered_speed(double phi) { return test_v_t() * pow(1 - 2.0 / 3.0 * phi, 4.65); }

static lpm_sim *hindered_column(int nx, int ny, double dt) {
    lpm_scene *scene = packing_scene(nx, ny, dt);
    set_sides(scene, "periodic", "periodic", "wall", "wall");
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "hindered");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    return sim;
}

static double row_fraction(const double *phi, int nx, int j) {
    double sum = 0;
    for (int i = 0; i < nx; ++i) sum += phi[i + nx * j];
    return sum / nx;
}

/* A uniform suspension at phi0 = 0.3 settling in a closed column stays uniform between the bed
 * and the top front (Kynch): past the maximum of phi v(phi) the kinematic waves run upwards, and a
 * donor cell made the rows cluster (by 27 % in 6 tau_p, before the face fluxes). Every row that
 * the theory still has in the suspension, 3 cells clear of the bed and 4 of the front, is at phi0
 * within 0.5 % after 6 tau_p at dt = tau_p / 20 (the rows far from the front, within 1e-5; the
 * front's own transient reaches a few cells below it). */
static void test_hindered_suspension_settles_uniformly(void **state) {
    (void)state;
    const int nx = 2, ny = 128, steps = 120;
    const double phi0 = 0.3, dt = 0.05 * test_tau_p();
    lpm_sim *sim = hindered_column(nx, ny, dt);
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) add_lump(sim, i, j, phi0 / phi_of_one(), 0, 0);
    double worst_ratio = 0, worst_mass = 0;
    run_checked(sim, steps, 0.64, "uniform hindered suspension", &worst_ratio, &worst_mass);
    const double v_s = hindered_speed(phi0), t = steps * dt, rise = phi0 * v_s / (0.64 - phi0);
    const int lowest = (int)ceil(rise * t / H) + 3, highest = (int)floor(ny - v_s * t / H) - 4;
    double *phi = get_field(sim, "volume_fraction"), worst = 0;
    for (int j = lowest; j <= highest; ++j) worst = fmax(worst, fabs(row_fraction(phi, nx, j) / phi0 - 1));
    free(phi);
    print_message("uniform hindered suspension: rows %d-%d after %d steps (%.1f cells a step), "
                  "max |phi/phi0 - 1| = %.3g\n", lowest, highest, steps, v_s * dt / H, worst);
    assert_true(highest - lowest > 40);
    assert_true(worst <= 5e-3);
    lpm_sim_destroy(sim);
}

/* A layer at phi = 0.3 held by an upward fluid velocity equal to its own hindered settling speed
 * has no drift, but its dilute lower edge does: in Kynch's picture the layer rains out of its
 * bottom (a rarefaction fan), and its top stays (a shock at rest). After 40 steps most of the
 * layer has left through its lower face, none of it through its upper face. */
static void test_layer_held_by_the_fluid_rains_out(void **state) {
    (void)state;
    const int nx = 2, ny = 40, row = 30, steps = 40;
    const double phi0 = 0.3;
    lpm_sim *sim = hindered_column(nx, ny, 0.005);
    const size_t n = (size_t)nx * ny;
    double *u = calloc(n, sizeof *u), *w = malloc(n * sizeof *w);
    for (size_t c = 0; c < n; ++c) w[c] = hindered_speed(phi0);
    OK(lpm_sim_set_fluid_velocity(sim, n, u, w, NULL));
    free(u);
    free(w);
    for (int i = 0; i < nx; ++i) add_lump(sim, i, row, phi0 / phi_of_one(), 0, 0);
    double worst_ratio = 0, worst_mass = 0;
    run_checked(sim, steps, 0.64, "layer held by the fluid", &worst_ratio, &worst_mass);
    double *count = get_field(sim, "count"), below = 0, above = 0, total = 0;
    for (size_t c = 0; c < n; ++c) {
        const int j = (int)(c / nx);
        total += count[c];
        below += j < row ? count[c] : 0;
        above += j > row ? count[c] : 0;
    }
    free(count);
    print_message("layer held by the fluid: after %d steps %.3g of it below, %.3g above\n", steps, below / total,
                  above / total);
    assert_true(below / total > 0.5);
    assert_true(above == 0);
    lpm_sim_destroy(sim);
}

/* ---- momentum ---------------------------------------------------------------------------------- */

/* No gravity, no drag, periodic all round, conservative dispersion: one cell holds 10 Phi_p
 * moving at (0.3, 0.1). The overflow moves the excess with its momentum: the total momentum after
 * the first step is the momentum before, to round-off. */
static void test_overflow_carries_momentum(void **state) {
    (void)state;
    lpm_scene *scene = packing_scene(16, 16, 0.01);
    set_all_sides(scene, "periodic");
    set_text(scene, "dispersion", "conservative");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    add_lump(sim, 7, 7, 10 * capacity(0.64), 0.3, 0.1);
    const double px = get_real(sim, "momentum_x"), py = get_real(sim, "momentum_y");
    const double e0 = get_real(sim, "kinetic_energy");
    OK(lpm_sim_step(sim, 1));
    const double px1 = get_real(sim, "momentum_x"), py1 = get_real(sim, "momentum_y");
    print_message("momentum before (%.17g, %.17g), after 1 step (%.17g, %.17g): relative change (%.3g, %.3g)\n", px,
                  py, px1, py1, px1 / px - 1, py1 / py - 1);
    ASSERT_NEAR(px1, px, 1e-12 * fabs(px));
    ASSERT_NEAR(py1, py, 1e-12 * fabs(py));
    assert_true(max_fraction(sim) <= 0.64 * (1 + 1e-12));
    double worst_ratio = 0, worst_mass = 0;
    run_checked(sim, 50, 0.64, "overfilled cell", &worst_ratio, &worst_mass);
    const double px51 = get_real(sim, "momentum_x"), py51 = get_real(sim, "momentum_y");
    print_message("after 50 more steps: momentum (%.17g, %.17g), relative change (%.3g, %.3g); kinetic energy "
                  "%.6g of %.6g J\n", px51, py51, px51 / px - 1, py51 / py - 1, get_real(sim, "kinetic_energy"), e0);
    lpm_sim_destroy(sim);
}

/* ---- refusals ---------------------------------------------------------------------------------- */

/* Particles arriving on a bed spread along it rather than stacking in one column: a stream
 * rained onto a flat bed at one place builds a mound whose flanks are no steeper than one cell
 * per cell (the overflow fills the room beside a packed cell before the room above it). */
static void test_arrivals_spread_along_the_bed(void **state) {
    (void)state;
    enum { SX = 32, SY = 24, BED = 3 };
    const double tau = 2500 * D * D / (18 * 1e-3);
    lpm_scene *scene = packing_scene(SX, SY, 0.1 * tau);
    set_real(scene, "particle.density", 2500);
    set_text(scene, "drag", "stokes");
    set_text(scene, "gravity", "on");
    set_text(scene, "dispersion", "conservative");
    const char *sides[] = {"boundary.xlo", "boundary.xhi", "boundary.ylo", "boundary.yhi"};
    for (int s = 0; s < 4; ++s) set_text(scene, sides[s], "wall");
    lpm_sim *sim = NULL;
    OK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);
    for (int j = 0; j < BED; ++j)
        for (int i = 0; i < SX; ++i) add_lump(sim, i, j, capacity(0.64), 0, 0);
    const int rain = quick() ? 600 : 1500;
    for (int s = 0; s < rain; ++s) {
        add_lump(sim, SX / 2, SY - 4, 0.05 * capacity(0.64), 0, -0.2);
        OK(lpm_sim_step(sim, 1));
    }
    OK(lpm_sim_step(sim, 300));
    check_state(sim, "arrivals on a bed", rain + 300);
    double *phi = get_field(sim, "volume_fraction");
    int height = 0, width = 0;
    for (int j = BED; j < SY; ++j)
        for (int i = 0; i < SX; ++i)
            if (phi[i + SX * j] > 0.3 && j - BED + 1 > height) height = j - BED + 1;
    for (int i = 0; i < SX; ++i) width += phi[i + SX * BED] > 0.3;
    for (int j = BED + height; j >= 0; --j) {
        for (int i = 0; i < SX; ++i) putchar(phi[i + SX * j] > 0.63 ? '#' : phi[i + SX * j] > 0.3 ? '+' : phi[i + SX * j] > 0.01 ? '.' : ' ');
        putchar('\n');
    }
    const double deposited = 0.05 * rain; /* in cells at the limit */
    printf("arrivals on a bed: %.0f cells' worth deposited: a mound %d cells high and %d wide at its foot\n",
           deposited, height, width);
    free(phi);
    assert_true(height > 0);
    assert_true(width >= 2 * height - 1);   /* flanks no steeper than one cell per cell */
    assert_true(height < deposited / 3.0); /* not a column: far lower than its volume in cells */
    assert_true(max_fraction(sim) <= 0.64 * (1 + 1e-12));
    lpm_sim_destroy(sim);
}

static void test_limit_above_max_packing_is_refused(void **state) {
    (void)state;
    lpm_scene *scene = packing_scene(8, 8, 0.01);
    set_real(scene, "packing.limit", 0.7);
    lpm_sim *sim = NULL;
    REFUSED(LPM_ERROR_INCOMPATIBLE, "packing.limit", lpm_sim_create(scene, &sim));
    assert_non_null(strstr(lpm_last_error(), "collision.max_packing"));
    assert_null(sim);
    set_real(scene, "collision.max_packing", 0.7); /* raised with it: accepted */
    OK(lpm_sim_create(scene, &sim));
    lpm_sim_destroy(sim);
    sim = NULL;
    set_real(scene, "packing.limit", 0.64); /* the default's value, below max_packing: accepted */
    OK(lpm_sim_create(scene, &sim));
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* Refused: more particles than the lattice holds at the limit, and a solid mask that leaves too
 * little room; nothing changes, bit for bit (the checkpoint bytes and every field and scalar). */
static void assert_refusals_change_nothing(lpm_sim *sim, double room) {
    size_t size = 0, length = 0;
    unsigned char *bytes = save(sim, &size);
    double *before = snapshot(sim, &length);
    const double full = capacity(0.64);
    double x = 0.045, y = 0.035, v = 0, weight = (room + 0.5) * full;
    REFUSED(LPM_ERROR_INVALID_VALUE, "packing.limit", lpm_sim_add_parcels(sim, 1, &x, &y, NULL, &v, &v, NULL, &weight));
    const size_t many = (size_t)ceil((room + 0.01) * full);
    double *xs = malloc(many * sizeof *xs), *ys = malloc(many * sizeof *ys), *vs = calloc(many, sizeof *vs);
    for (size_t p = 0; p < many; ++p) { xs[p] = 0.005 + 0.01 * (double)(p % 8); ys[p] = 0.035; }
    REFUSED(LPM_ERROR_INVALID_VALUE, "adding these particles is refused",
            lpm_sim_add_particles(sim, many, xs, ys, NULL, vs, vs, NULL));
    free(xs); free(ys); free(vs);
    assert_unchanged(sim, before, length);
    size_t size_after = 0;
    unsigned char *after = save(sim, &size_after);
    assert_int_equal(size_after, size);
    assert_memory_equal(after, bytes, size);
    free(after);
    free(bytes);
}

static void test_beyond_capacity_is_refused(void **state) {
    (void)state;
    lpm_scene *scene = packing_scene(8, 8, 0.01);
    set_all_sides(scene, "wall");
    set_text(scene, "gravity", "on");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    const double full = capacity(0.64);
    add_lump(sim, 3, 0, 30 * full, 0.2, -0.1); /* 30 of the 64 cells' room, in one cell */
    assert_refusals_change_nothing(sim, 34);
    /* 35 solid cells would leave 29 cells for 30 cells' worth (the cells are empty: only the
     * capacity stands in the way) */
    double solid[64] = {0};
    for (int c = 29; c < 64; ++c) solid[c] = 1;
    size_t size = 0, length = 0;
    unsigned char *bytes = save(sim, &size);
    double *before = snapshot(sim, &length);
    REFUSED(LPM_ERROR_INVALID_VALUE, "packing.limit", lpm_sim_set_field(sim, "solid", 64, solid));
    assert_non_null(strstr(lpm_last_error(), "solid mask"));
    assert_unchanged(sim, before, length);
    size_t size_after = 0;
    unsigned char *after = save(sim, &size_after);
    assert_int_equal(size_after, size);
    assert_memory_equal(after, bytes, size);
    free(after);
    free(bytes);
    /* three cells fewer fit: 32 cells for 30 */
    solid[29] = solid[30] = solid[31] = 0;
    OK(lpm_sim_set_field(sim, "solid", 64, solid));
    double worst_ratio = 0, worst_mass = 0;
    run_checked(sim, 10, 0.64, "30 cells' worth in 32 cells", &worst_ratio, &worst_mass);
    assert_refusals_change_nothing(sim, 2); /* after steps too */
    lpm_sim_destroy(sim);
}

/* A two-cell pocket enclosed by solid cells, 3 Phi_p put into one of its cells while the lattice
 * as a whole has room: the overflow cannot leave the pocket, so the step fails (rolled back, a
 * message that says why), the state is unchanged and the simulation usable: opening the pocket
 * lets the next step spread the excess. */
static void test_sealed_full_region_fails_the_step(void **state) {
    (void)state;
    lpm_scene *scene = packing_scene(8, 8, 0.01);
    set_all_sides(scene, "wall");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double solid[64] = {0};
    /* the pocket is cells (3, 3) and (4, 3); the ring around it is solid */
    for (int j = 2; j <= 4; ++j)
        for (int i = 2; i <= 5; ++i) solid[i + 8 * j] = !(j == 3 && (i == 3 || i == 4));
    OK(lpm_sim_set_field(sim, "solid", 64, solid));
    add_lump(sim, 3, 3, 3 * capacity(0.64), 0, 0);
    add_lump(sim, 0, 7, 5, 0.1, 0); /* something elsewhere too */
    size_t size = 0, length = 0;
    unsigned char *bytes = save(sim, &size);
    double *before = snapshot(sim, &length);
    REFUSED(LPM_ERROR_INVALID_VALUE, "rolled back", lpm_sim_step(sim, 1));
    print_message("sealed pocket: %s\n", lpm_last_error());
    assert_non_null(strstr(lpm_last_error(), "capacity"));
    assert_unchanged(sim, before, length);
    size_t size_after = 0;
    unsigned char *after = save(sim, &size_after);
    assert_int_equal(size_after, size);
    assert_memory_equal(after, bytes, size);
    free(after);
    free(bytes);
    before = snapshot(sim, &length);
    REFUSED(LPM_ERROR_INVALID_VALUE, "rolled back", lpm_sim_step(sim, 5)); /* a multi-step call too */
    assert_unchanged(sim, before, length);
    /* opened (the ring's right-hand side removed), the excess spreads */
    solid[5 + 8 * 3] = 0;
    OK(lpm_sim_set_field(sim, "solid", 64, solid));
    double worst_ratio = 0, worst_mass = 0;
    run_checked(sim, 10, 0.64, "opened pocket", &worst_ratio, &worst_mass);
    lpm_sim_destroy(sim);
}

/* ---- a lattice at its capacity ----------------------------------------------------------------- */

/* A closed n x n box with every cell given exactly its capacity (one parcel of Phi_p / phi_1, the
 * engine's own capacity, at the centre of each cell), moving at random velocities of up to
 * `speed`. */
static lpm_sim *full_box(int n, double speed, int *refused, char *first_refusal, size_t size) {
    lpm_scene *scene = packing_scene(n, n, 0.01);
    set_all_sides(scene, "wall");
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "stokes");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    uint64_t seed = 1;
    *refused = 0;
    for (int c = 0; c < n * n; ++c) {
        double x = (c % n + 0.5) * H, y = (c / n + 0.5) * H, weight = capacity(0.64);
        double vx = speed * (test_random(&seed) - 0.5), vy = speed * (test_random(&seed) - 0.5);
        if (lpm_sim_add_parcels(sim, 1, &x, &y, NULL, &vx, &vy, NULL, &weight) != LPM_OK && (*refused)++ == 0)
            snprintf(first_refusal, size, "cell %d: %s", c, lpm_last_error());
    }
    return sim;
}

/* The lattice may hold exactly its capacity: filling every cell to Phi_p, one cell at a time, is
 * not refused (the ledger's round-off is not an excess). */
static void test_lattice_filled_to_capacity_is_accepted(void **state) {
    (void)state;
    const int sizes[] = {4, 8, 16};
    for (int k = 0; k < 3; ++k) {
        int refused = 0;
        char message[512] = "";
        lpm_sim *sim = full_box(sizes[k], 0, &refused, message, sizeof message);
        double *count = get_field(sim, "count");
        assert_true(count[0] == capacity(0.64)); /* the weight is the engine's capacity, bit for bit */
        free(count);
        print_message("%dx%d cells filled to Phi_p one by one: %d refused; ledger %.17g, capacity x cells %.17g\n",
                      sizes[k], sizes[k], refused, get_real(sim, "particles"),
                      sizes[k] * sizes[k] * capacity(0.64));
        if (refused) fail_msg("%dx%d lattice filled to its capacity: %d additions refused, the first %s", sizes[k],
                              sizes[k], refused, message);
        lpm_sim_destroy(sim);
    }
}

/* A box full to its capacity, its lumps moving: a step rounds one cell an ulp above its capacity,
 * and that must not fail the step as a "full sealed region". */
static void test_full_lattice_steps(void **state) {
    (void)state;
    const int sizes[] = {4, 8};
    for (int k = 0; k < 2; ++k) {
        int refused = 0;
        char message[512] = "";
        lpm_sim *sim = full_box(sizes[k], 0.5, &refused, message, sizeof message);
        assert_int_equal(refused, 0);
        double worst_ratio = 0, worst_mass = 0;
        char what[64];
        snprintf(what, sizeof what, "%dx%d box full to Phi_p, moving", sizes[k], sizes[k]);
        run_checked(sim, 20, 0.64, what, &worst_ratio, &worst_mass);
        print_message("%s: 20 steps, max phi/Phi_p - 1 = %.3g, mass error %.3g\n", what, worst_ratio - 1, worst_mass);
        lpm_sim_destroy(sim);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_never_above_the_limit),
        cmocka_unit_test(test_never_above_a_lower_limit),
        cmocka_unit_test(test_contact_stops_at_the_resting_offset),
        cmocka_unit_test(test_packing_off_changes_nothing),
        cmocka_unit_test(test_packing_on_leaves_dilute_flow_alone),
        cmocka_unit_test(test_thread_count_changes_no_bit),
        cmocka_unit_test(test_checkpoint_continues),
        cmocka_unit_test(test_placed_bed_stays_at_rest),
        cmocka_unit_test(test_settled_column_stays_at_rest),
        cmocka_unit_test(test_limit_next_to_the_walls),
        cmocka_unit_test(test_bed_lifted_by_the_fluid),
        cmocka_unit_test(test_hindered_suspension_settles_uniformly),
        cmocka_unit_test(test_layer_held_by_the_fluid_rains_out),
        cmocka_unit_test(test_overflow_carries_momentum),
        cmocka_unit_test(test_arrivals_spread_along_the_bed),
        cmocka_unit_test(test_limit_above_max_packing_is_refused),
        cmocka_unit_test(test_beyond_capacity_is_refused),
        cmocka_unit_test(test_sealed_full_region_fails_the_step),
        cmocka_unit_test(test_lattice_filled_to_capacity_is_accepted),
        cmocka_unit_test(test_full_lattice_steps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
