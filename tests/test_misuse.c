/* Misuse is refused with a clear status and message, and changes nothing: NULL handles and arrays,
 * wrong ncells, NaN/Inf, negative sizes or densities, unknown names, malformed scene files. */
#include "support.h"

#include <unistd.h>

static lpm_sim *small_sim(void) {
    lpm_scene *scene = make_scene(6, 5, 0.1, 0.1, 0.01);
    set_text(scene, "drag", "stokes");
    set_text(scene, "gravity", "on");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x[3] = {0.12, 0.33, 0.41}, y[3] = {0.15, 0.22, 0.31}, vx[3] = {0.1, -0.2, 0.3}, vy[3] = {0, 0.1, -0.1};
    OK(lpm_sim_add_particles(sim, 3, x, y, NULL, vx, vy, NULL));
    OK(lpm_sim_step(sim, 2));
    return sim;
}

static void test_null_handles(void **state) {
    (void)state;
    double value = 0, field[30] = {0};
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "scene", lpm_scene_create(NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "scene", lpm_scene_set(NULL, "time.dt", "1"));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "scene", lpm_scene_set_real(NULL, "time.dt", 1));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "scene", lpm_scene_load(NULL, "x"));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "scene", lpm_sim_create(NULL, (lpm_sim **)&value));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "sim", lpm_sim_step(NULL, 1));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "sim", lpm_sim_get_field(NULL, "count", 30, field));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "sim", lpm_sim_get_real(NULL, "time", &value));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "sim", lpm_sim_set_field(NULL, "solid", 30, field));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "sim", lpm_sim_set_fluid_velocity(NULL, 30, field, field, NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "sim", lpm_sim_add_particles(NULL, 1, field, field, NULL, field, field, NULL));
    size_t size = 0;
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "sim", lpm_sim_save(NULL, NULL, 0, &size));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "buffer", lpm_sim_load(NULL, 10, (lpm_sim **)&value));
    lpm_scene *scene = make_scene(6, 5, 0.1, 0.1, 0.01);
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "sim", lpm_sim_create(scene, NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "name", lpm_scene_set(scene, NULL, "1"));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "value", lpm_scene_set(scene, "time.dt", NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "path", lpm_scene_load(scene, NULL));
    lpm_scene_destroy(scene);
    lpm_scene_destroy(NULL); /* fine */
    lpm_sim_destroy(NULL);
}

static void test_null_arrays_and_names(void **state) {
    (void)state;
    lpm_sim *sim = small_sim();
    size_t length = 0, n = cell_count(sim);
    double *before = snapshot(sim, &length);
    double a[30] = {0}, value = 0;
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "x", lpm_sim_add_particles(sim, 1, NULL, a, NULL, a, a, NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "vy", lpm_sim_add_particles(sim, 1, a, a, NULL, a, NULL, NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "uy", lpm_sim_set_fluid_velocity(sim, n, a, NULL, NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "values", lpm_sim_set_field(sim, "solid", n, NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "field", lpm_sim_set_field(sim, NULL, n, a));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "out", lpm_sim_get_field(sim, "count", n, NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "field", lpm_sim_get_field(sim, NULL, n, a));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "value", lpm_sim_get_real(sim, "time", NULL));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "name", lpm_sim_get_real(sim, NULL, &value));
    /* z components on a 2-D lattice */
    REFUSED(LPM_ERROR_INVALID_VALUE, "2-D", lpm_sim_add_particles(sim, 1, a, a, a, a, a, NULL));
    REFUSED(LPM_ERROR_INVALID_VALUE, "2-D", lpm_sim_set_fluid_velocity(sim, n, a, a, a));
    /* unknown names */
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "temperature", lpm_sim_get_field(sim, "temperature", n, a));
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "energy", lpm_sim_get_real(sim, "energy", &value));
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "count", lpm_sim_set_field(sim, "count", n, a));
    REFUSED(LPM_ERROR_INVALID_VALUE, "nsteps", lpm_sim_step(sim, -1));
    assert_unchanged(sim, before, length);
    lpm_sim_destroy(sim);
}

/* The entry point names itself once: the message is exactly the function, then what is wrong. */
static void test_message_names_the_function_once(void **state) {
    (void)state;
    lpm_sim *sim = small_sim();
    assert_int_equal(lpm_sim_step(sim, -1), LPM_ERROR_INVALID_VALUE);
    assert_string_equal(lpm_last_error(), "lpm_sim_step: nsteps must be >= 0, got -1");
    lpm_sim_destroy(sim);
}

static void test_wrong_cell_counts(void **state) {
    (void)state;
    lpm_sim *sim = small_sim();
    size_t length = 0, n = cell_count(sim);
    double *before = snapshot(sim, &length);
    double *a = calloc(n + 1, sizeof *a);
    REFUSED(LPM_ERROR_SIZE_MISMATCH, "30", lpm_sim_set_fluid_velocity(sim, n - 1, a, a, NULL));
    REFUSED(LPM_ERROR_SIZE_MISMATCH, "ncells", lpm_sim_set_field(sim, "solid", n + 1, a));
    REFUSED(LPM_ERROR_SIZE_MISMATCH, "ncells", lpm_sim_get_field(sim, "count", 0, a));
    for (size_t c = 0; c <= n; ++c) a[c] = -7;
    REFUSED(LPM_ERROR_SIZE_MISMATCH, "ncells", lpm_sim_get_field(sim, "count", n + 1, a));
    for (size_t c = 0; c <= n; ++c) assert_true(a[c] == -7); /* nothing written */
    assert_unchanged(sim, before, length);
    free(a);
    lpm_sim_destroy(sim);
}

static void test_non_finite_values(void **state) {
    (void)state;
    lpm_sim *sim = small_sim();
    size_t length = 0, n = cell_count(sim);
    double *before = snapshot(sim, &length);
    double x[2] = {0.2, 0.3}, y[2] = {0.2, 0.3}, vx[2] = {0, 0}, vy[2] = {0, 0};
    x[1] = NAN;
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_sim_add_particles(sim, 2, x, y, NULL, vx, vy, NULL));
    x[1] = 0.3;
    vy[1] = INFINITY;
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_sim_add_particles(sim, 2, x, y, NULL, vx, vy, NULL));
    double *u = calloc(n, sizeof *u), *w = calloc(n, sizeof *w);
    u[3] = 1.0; /* valid values before the bad one must not be applied either */
    w[7] = NAN;
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_sim_set_fluid_velocity(sim, n, u, w, NULL));
    w[7] = 0;
    u[5] = -INFINITY;
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_sim_set_field(sim, "fluid_velocity_x", n, u));
    u[5] = NAN;
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_sim_set_field(sim, "solid", n, u));
    u[5] = 0.5;
    u[3] = 0;
    REFUSED(LPM_ERROR_INVALID_VALUE, "0 or 1", lpm_sim_set_field(sim, "solid", n, u));
    /* a cell holding particles cannot become solid */
    double *count = get_field(sim, "count");
    for (size_t c = 0; c < n; ++c) u[c] = count[c] > 0 ? 1 : 0;
    REFUSED(LPM_ERROR_INVALID_VALUE, "cannot be made solid", lpm_sim_set_field(sim, "solid", n, u));
    free(count); free(u); free(w);
    assert_unchanged(sim, before, length);
    lpm_sim_destroy(sim);
}

static void test_particles_outside_refused_whole(void **state) {
    (void)state;
    lpm_sim *sim = small_sim();
    size_t length = 0;
    double *before = snapshot(sim, &length);
    /* five good particles, then one just past the upper x face: none is added */
    double x[6] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.61}, y[6] = {0.1, 0.1, 0.2, 0.2, 0.3, 0.3}, v[6] = {0};
    REFUSED(LPM_ERROR_OUTSIDE_LATTICE, "outside", lpm_sim_add_particles(sim, 6, x, y, NULL, v, v, NULL));
    x[5] = 0.55;
    y[5] = -1e-17;
    REFUSED(LPM_ERROR_OUTSIDE_LATTICE, "particle 5", lpm_sim_add_particles(sim, 6, x, y, NULL, v, v, NULL));
    assert_unchanged(sim, before, length);
    /* the refused particles left nothing behind for later calls either: an addition and two steps
     * give the bits of a simulation that never saw them (binning sums where the step does) */
    lpm_sim *twin = small_sim();
    y[5] = 0.3;
    double vx[6] = {0.1, -0.2, 0.3, 0, 0.05, -0.1};
    OK(lpm_sim_add_particles(sim, 6, x, y, NULL, vx, v, NULL));
    OK(lpm_sim_add_particles(twin, 6, x, y, NULL, vx, v, NULL));
    OK(lpm_sim_step(sim, 2));
    OK(lpm_sim_step(twin, 2));
    before = snapshot(twin, &length);
    assert_unchanged(sim, before, length);
    lpm_sim_destroy(twin);
    lpm_sim_destroy(sim);
}

/* Binning locates its particles in chunks of 64 (src/io/binning.cpp): the refusal reported is
 * still the first in input order, whichever chunk holds it and whatever the reason (a weight, a
 * position or velocity, a solid cell), and nothing is added. */
static void test_particle_refusals_in_input_order(void **state) {
    (void)state;
    enum { n = 200 };
    static double x[n], y[n], vx[n], vy[n], w[n];
    const struct {
        int particle;
        int kind; /* 0 weight NaN, 1 weight 0, 2 outside, 3 velocity inf, 4 in the solid cell */
    } cases[][2] = {
        {{130, 0}, {150, 2}}, /* both in the third chunk */
        {{64, 1}, {70, 3}},   /* the weight, first of a chunk */
        {{70, 3}, {64 + 63, 0}},
        {{100, 4}, {120, 2}}, /* a solid cell before an outside particle of the same chunk */
        {{5, 3}, {10, 4}},
        {{199, 2}, {199, 2}}, /* the last particle, in a chunk of 8 */
        {{80, 2}, {80, 0}},   /* one particle outside with a NaN weight: the weight is named */
    };
    const char *words[][2] = {{"parcel 130", "weight"}, {"parcel 64", "weight"}, {"particle 70", "finite"},
                              {"particle 100", "solid"}, {"particle 5", "finite"}, {"particle 199", "outside"},
                              {"parcel 80", "weight"}};
    const lpm_status statuses[] = {LPM_ERROR_INVALID_VALUE,   LPM_ERROR_INVALID_VALUE, LPM_ERROR_INVALID_VALUE,
                                   LPM_ERROR_OUTSIDE_LATTICE, LPM_ERROR_INVALID_VALUE, LPM_ERROR_OUTSIDE_LATTICE,
                                   LPM_ERROR_INVALID_VALUE};
    lpm_sim *sim = small_sim();
    const size_t cells = cell_count(sim);
    double *solid = calloc(cells, sizeof *solid);
    solid[cells - 1] = 1; /* the corner cell [0.5, 0.6) x [0.4, 0.5): empty */
    OK(lpm_sim_set_field(sim, "solid", cells, solid));
    size_t length = 0;
    double *before = snapshot(sim, &length);
    for (size_t c = 0; c < sizeof cases / sizeof *cases; ++c) {
        for (int p = 0; p < n; ++p) { /* good particles everywhere but the solid corner */
            x[p] = 0.005 + 0.59 * (double)((p * 37) % 97) / 97.0;
            y[p] = 0.005 + 0.39 * (double)((p * 53) % 89) / 89.0;
            vx[p] = 0.01 * (double)(p % 7);
            vy[p] = -0.02 * (double)(p % 5);
            w[p] = 1.0 + (double)(p % 3);
        }
        for (int k = 0; k < 2; ++k) {
            const int p = cases[c][k].particle;
            switch (cases[c][k].kind) {
                case 0: w[p] = NAN; break;
                case 1: w[p] = 0; break;
                case 2: x[p] = 0.7; break;
                case 3: vy[p] = INFINITY; break;
                default: x[p] = 0.55; y[p] = 0.45; break;
            }
        }
        REFUSED(statuses[c], words[c][0], lpm_sim_add_parcels(sim, n, x, y, NULL, vx, vy, NULL, w));
        if (strstr(lpm_last_error(), words[c][1]) == NULL) fail_msg("case %zu: '%s'", c, lpm_last_error());
        assert_unchanged(sim, before, length);
        before = snapshot(sim, &length);
    }
    /* nothing of the refused calls is left in the binning's sums either: good particles added
     * and two steps give the bits of a twin that never saw the refusals */
    lpm_sim *twin = small_sim();
    OK(lpm_sim_set_field(twin, "solid", cells, solid));
    for (int p = 0; p < n; ++p) {
        x[p] = 0.005 + 0.49 * (double)((p * 37) % 97) / 97.0;
        vy[p] = 0;
        w[p] = 1.5;
    }
    OK(lpm_sim_add_parcels(sim, n, x, y, NULL, vx, vy, NULL, w));
    OK(lpm_sim_add_parcels(twin, n, x, y, NULL, vx, vy, NULL, w));
    OK(lpm_sim_step(sim, 2));
    OK(lpm_sim_step(twin, 2));
    free(before);
    before = snapshot(twin, &length);
    assert_unchanged(sim, before, length);
    lpm_sim_destroy(twin);
    free(solid);
    lpm_sim_destroy(sim);
}

/* A particle on or next to a cell face lands in cell floor((x - x0)/h) (the last one where rounding
 * gives one more) at its offset from that cell's centre, kept within [-h/2, h/2): checked one
 * particle per cell, so that the offset field is the particle's own, exactly. */
static void test_particles_on_faces(void **state) {
    (void)state;
    enum { nx = 30, ny = 5 };
    /* (origin -2.1: x - x0 rounds up to a whole cell just below some faces, e.g. x = -1.4) */
    const double h = 0.1, origin = -2.1, half = 0.5 * h;
    for (int variant = 0; variant < 5; ++variant) {
        lpm_scene *scene = make_scene(nx, ny, h, h, 0.01);
        set_real(scene, "lattice.x0", origin);
        lpm_sim *sim = make_sim(scene);
        lpm_scene_destroy(scene);
        double x[nx], y[nx], v[nx] = {0};
        for (int i = 0; i < nx; ++i) {
            const double face = origin + i * h, next = origin + (i + 1) * h;
            x[i] = variant == 0   ? face                          /* on the lower face */
                   : variant == 1 ? nextafter(next, -INFINITY)    /* just below the upper face */
                   : variant == 2 ? nextafter(face, INFINITY)     /* just above the lower face */
                   : variant == 3 ? origin + (i + 0.5) * h        /* the centre */
                                  : (i == 0 ? origin : nextafter(origin + nx * h, -INFINITY));
            y[i] = 0.05 + 0.1 * (i % ny);
        }
        const int particles = variant == 4 ? 2 : nx; /* the lattice's two ends */
        OK(lpm_sim_add_particles(sim, (size_t)particles, x, y, NULL, v, v, NULL));
        double *count = get_field(sim, "count"), *offset = get_field(sim, "offset_x");
        int clamped = 0;
        double seen = 0;
        for (int i = 0; i < particles; ++i) {
            long cell = (long)((x[i] - origin) / h);
            if (cell > nx - 1) cell = nx - 1;
            volatile double from_origin = ((double)cell + 0.5) * h; /* (volatile: no fused multiply-add) */
            double expected = x[i] - (origin + from_origin);
            if (expected >= half) {
                expected = nextafter(half, -INFINITY);
                ++clamped;
            }
            if (expected < -half) expected = -half;
            const size_t index = (size_t)cell + nx * (size_t)(i % ny);
            if (count[index] != 1) fail_msg("variant %d, x = %.17g: count %g in cell %zu", variant, x[i], count[index], index);
            if (offset[index] != expected)
                fail_msg("variant %d, x = %.17g: offset %.17g, expected %.17g", variant, x[i], offset[index], expected);
            if (!(offset[index] >= -half && offset[index] < half)) fail_msg("offset %.17g outside the cell", offset[index]);
        }
        if (variant == 1 && clamped == 0) fail_msg("no particle needed the clamp below the upper face");
        for (size_t c = 0; c < nx * ny; ++c) seen += count[c];
        assert_true(seen == particles);
        free(count);
        free(offset);
        lpm_sim_destroy(sim);
    }
}

/* The text of a scene parameter. */
static const char *scene_text(const lpm_scene *scene, const char *name) {
    static char buffer[64];
    OK(lpm_scene_get(scene, name, buffer, sizeof buffer, NULL));
    return buffer;
}

static void test_scene_values_refused(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(6, 5, 0.1, 0.1, 0.01);
    REFUSED(LPM_ERROR_INVALID_VALUE, "lattice.dx", lpm_scene_set_real(scene, "lattice.dx", -0.1));
    REFUSED(LPM_ERROR_INVALID_VALUE, "lattice.dx", lpm_scene_set_real(scene, "lattice.dx", 0));
    REFUSED(LPM_ERROR_INVALID_VALUE, "particle.density", lpm_scene_set_real(scene, "particle.density", -2630));
    REFUSED(LPM_ERROR_INVALID_VALUE, "particle.diameter", lpm_scene_set(scene, "particle.diameter", "-4e-3"));
    REFUSED(LPM_ERROR_INVALID_VALUE, "fluid.density", lpm_scene_set_real(scene, "fluid.density", -1));
    REFUSED(LPM_ERROR_INVALID_VALUE, "fluid.viscosity", lpm_scene_set_real(scene, "fluid.viscosity", 0));
    REFUSED(LPM_ERROR_INVALID_VALUE, "lattice.nx", lpm_scene_set_real(scene, "lattice.nx", 0));
    REFUSED(LPM_ERROR_INVALID_VALUE, "integer", lpm_scene_set_real(scene, "lattice.nx", 2.5));
    REFUSED(LPM_ERROR_INVALID_VALUE, "integer", lpm_scene_set(scene, "lattice.ny", "7.5"));
    REFUSED(LPM_ERROR_INVALID_VALUE, "time.dt", lpm_scene_set_real(scene, "time.dt", -1));
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_scene_set_real(scene, "time.dt", NAN));
    REFUSED(LPM_ERROR_INVALID_VALUE, "finite", lpm_scene_set_real(scene, "gravity.y", INFINITY));
    REFUSED(LPM_ERROR_PARSE, "number", lpm_scene_set(scene, "time.dt", "nan"));
    REFUSED(LPM_ERROR_PARSE, "number", lpm_scene_set(scene, "time.dt", "inf"));
    REFUSED(LPM_ERROR_PARSE, "number", lpm_scene_set(scene, "time.dt", "1e999"));
    REFUSED(LPM_ERROR_PARSE, "number", lpm_scene_set(scene, "time.dt", "0.5 s"));
    REFUSED(LPM_ERROR_PARSE, "number", lpm_scene_set(scene, "time.dt", ""));
    REFUSED(LPM_ERROR_INVALID_VALUE, "collision.restitution", lpm_scene_set_real(scene, "collision.restitution", 1.5));
    REFUSED(LPM_ERROR_INVALID_VALUE, "one of", lpm_scene_set(scene, "drag", "newton"));
    REFUSED(LPM_ERROR_INVALID_VALUE, "choice", lpm_scene_set_real(scene, "drag", 1));
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "lattice.nw", lpm_scene_set(scene, "lattice.nw", "4"));
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "Time.dt", lpm_scene_set_real(scene, "Time.dt", 1));
    /* nothing above changed the scene */
    assert_string_equal(scene_text(scene, "time.dt"), "0.01");
    assert_string_equal(scene_text(scene, "lattice.nx"), "6");
    assert_string_equal(scene_text(scene, "drag"), "off");
    assert_string_equal(scene_text(scene, "fluid.density"), "1000");
    char tiny[3];
    REFUSED(LPM_ERROR_SIZE_MISMATCH, "too small", lpm_scene_get(scene, "time.dt", tiny, sizeof tiny, NULL));
    lpm_scene_destroy(scene);
}

static void test_scene_combinations_refused(void **state) {
    (void)state;
    lpm_sim *sim = NULL;
    lpm_scene *scene = NULL;
    OK(lpm_scene_create(&scene));
    REFUSED(LPM_ERROR_MISSING_PARAMETER, "lattice.nx", lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);
    scene = make_scene(6, 5, 0.1, 0.1, 0.01);
    set_text(scene, "boundary.xlo", "periodic");
    REFUSED(LPM_ERROR_INCOMPATIBLE, "periodic", lpm_sim_create(scene, &sim));
    set_text(scene, "boundary.xlo", "open");
    set_text(scene, "drag", "schiller-naumann");
    set_real(scene, "drag.tau", 1.0);
    REFUSED(LPM_ERROR_INCOMPATIBLE, "drag.tau", lpm_sim_create(scene, &sim));
    set_text(scene, "drag", "off");
    set_text(scene, "collisions", "on");
    set_text(scene, "dispersion", "conservative");
    REFUSED(LPM_ERROR_INCOMPATIBLE, "collision.model", lpm_sim_create(scene, &sim));
    set_text(scene, "collisions", "off");
    set_text(scene, "diffusion", "on");
    REFUSED(LPM_ERROR_MISSING_PARAMETER, "diffusion.coefficient", lpm_sim_create(scene, &sim));
    assert_null(sim);
    lpm_scene_destroy(scene);
}

static const char *write_file(const char *name, const char *text) {
    static char path[256];
    snprintf(path, sizeof path, "%s/lpm-test-%d-%s", P_tmpdir, (int)getpid(), name);
    FILE *file = fopen(path, "wb");
    assert_non_null(file);
    fputs(text, file);
    fclose(file);
    return path;
}

static void test_scene_files(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(6, 5, 0.1, 0.1, 0.01);
    const char *good = write_file("good.scene",
                                  "# a comment\n\n  time.dt = 0.25   # trailing comment\n"
                                  "drag=stokes\r\nboundary.xlo = wall\n");
    OK(lpm_scene_load(scene, good));
    assert_string_equal(scene_text(scene, "time.dt"), "0.25");
    assert_string_equal(scene_text(scene, "drag"), "stokes");
    assert_string_equal(scene_text(scene, "boundary.xlo"), "wall");
    unlink(good);
    /* every malformed file leaves the scene exactly as it was, even its good lines */
    struct { const char *text, *word; lpm_status status; } bad[] = {
        {"time.dt = 0.5\njust some words\n", ":2:", LPM_ERROR_PARSE},
        {"time.dt = 0.5\nlattice.nw = 3\n", "lattice.nw", LPM_ERROR_UNKNOWN_NAME},
        {"time.dt = 0.5\ndrag = sometimes\n", ":2:", LPM_ERROR_PARSE},
        {"time.dt = -0.5\n", "time.dt", LPM_ERROR_PARSE},
        {"time.dt = \n", ":1:", LPM_ERROR_PARSE},
        {"= 3\n", ":1:", LPM_ERROR_UNKNOWN_NAME},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; ++i) {
        const char *path = write_file("bad.scene", bad[i].text);
        REFUSED(bad[i].status, bad[i].word, lpm_scene_load(scene, path));
        assert_string_equal(scene_text(scene, "time.dt"), "0.25");
        assert_string_equal(scene_text(scene, "drag"), "stokes");
        unlink(path);
    }
    const char *binary_path = write_file("binary.scene", "");
    FILE *binary = fopen(binary_path, "wb");
    fwrite("time.dt = 1\n\0\x01\x02", 1, 15, binary);
    fclose(binary);
    REFUSED(LPM_ERROR_PARSE, "NUL", lpm_scene_load(scene, binary_path));
    unlink(binary_path);
    REFUSED(LPM_ERROR_IO, "cannot open", lpm_scene_load(scene, "/nonexistent/dir/none.scene"));
    assert_string_equal(scene_text(scene, "time.dt"), "0.25");
    lpm_scene_destroy(scene);
}

static void test_status_names(void **state) {
    (void)state;
    assert_string_equal(lpm_status_name(LPM_OK), "OK");
    assert_string_equal(lpm_status_name(LPM_ERROR_UNSTABLE), "ERROR_UNSTABLE");
    assert_string_equal(lpm_status_name(LPM_ERROR_INTERNAL), "ERROR_INTERNAL");
    assert_string_equal(lpm_status_name((lpm_status)999), "UNKNOWN_STATUS");
    for (int s = 0; s <= LPM_ERROR_INTERNAL; ++s)
        assert_string_not_equal(lpm_status_name((lpm_status)s), "UNKNOWN_STATUS");
    assert_non_null(lpm_version_string());
    assert_non_null(lpm_last_error());
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_null_handles),
        cmocka_unit_test(test_null_arrays_and_names),
        cmocka_unit_test(test_message_names_the_function_once),
        cmocka_unit_test(test_wrong_cell_counts),
        cmocka_unit_test(test_non_finite_values),
        cmocka_unit_test(test_particles_outside_refused_whole),
        cmocka_unit_test(test_particle_refusals_in_input_order),
        cmocka_unit_test(test_particles_on_faces),
        cmocka_unit_test(test_scene_values_refused),
        cmocka_unit_test(test_scene_combinations_refused),
        cmocka_unit_test(test_scene_files),
        cmocka_unit_test(test_status_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
