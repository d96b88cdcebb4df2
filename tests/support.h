/* Helpers shared by the C API tests. Include after <cmocka.h>'s prerequisites. */
#ifndef LPM_TEST_SUPPORT_H
#define LPM_TEST_SUPPORT_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "lpm/lpm.h"

/* A call that must succeed; on failure the message says why. */
#define OK(call)                                                                                \
    do {                                                                                        \
        lpm_status status_ = (call);                                                            \
        if (status_ != LPM_OK)                                                                  \
            fail_msg("%s -> %s: %s", #call, lpm_status_name(status_), lpm_last_error());        \
    } while (0)

/* Whether a message names a function twice, "lpm_f: lpm_f: ..." (the entry point prefixes its
 * name; the message behind it must not start with one again). */
static inline int doubled_prefix(const char *message) {
    const char *colon = strstr(message, ": ");
    return colon && strncmp(colon + 2, "lpm_", 4) == 0;
}

/* A call that must fail with `expected`, with a message that mentions `word` and names the
 * function once. */
#define REFUSED(expected, word, call)                                                           \
    do {                                                                                        \
        lpm_status status_ = (call);                                                            \
        if (status_ != (expected))                                                              \
            fail_msg("%s -> %s, expected %s (%s)", #call, lpm_status_name(status_),            \
                     lpm_status_name(expected), lpm_last_error());                              \
        if (strstr(lpm_last_error(), (word)) == NULL)                                           \
            fail_msg("%s: message '%s' does not mention '%s'", #call, lpm_last_error(), (word)); \
        if (doubled_prefix(lpm_last_error()))                                                   \
            fail_msg("%s: message '%s' names the function twice", #call, lpm_last_error());     \
    } while (0)

#define ASSERT_NEAR(a, b, tolerance)                                                            \
    do {                                                                                        \
        double a_ = (a), b_ = (b), t_ = (tolerance);                                            \
        if (!(fabs(a_ - b_) <= t_))                                                             \
            fail_msg("%s = %.17g, %s = %.17g: differ by %.3g > %.3g", #a, a_, #b, b_,           \
                     fabs(a_ - b_), t_);                                                        \
    } while (0)

static inline void set_text(lpm_scene *scene, const char *name, const char *value) {
    OK(lpm_scene_set(scene, name, value));
}
static inline void set_real(lpm_scene *scene, const char *name, double value) {
    OK(lpm_scene_set_real(scene, name, value));
}

/* A scene with every required parameter: nx x ny cells of dx x dy, step dt, 4 mm glass beads. */
static inline lpm_scene *make_scene(int nx, int ny, double dx, double dy, double dt) {
    lpm_scene *scene = NULL;
    OK(lpm_scene_create(&scene));
    set_real(scene, "lattice.nx", nx);
    set_real(scene, "lattice.ny", ny);
    set_real(scene, "lattice.dx", dx);
    set_real(scene, "lattice.dy", dy);
    set_real(scene, "time.dt", dt);
    set_real(scene, "particle.diameter", 0.004);
    set_real(scene, "particle.density", 2630);
    return scene;
}

/* The four sides of the lattice: open, wall or periodic. */
static inline void set_sides(lpm_scene *scene, const char *xlo, const char *xhi, const char *ylo, const char *yhi) {
    set_text(scene, "boundary.xlo", xlo);
    set_text(scene, "boundary.xhi", xhi);
    set_text(scene, "boundary.ylo", ylo);
    set_text(scene, "boundary.yhi", yhi);
}
static inline void set_all_sides(lpm_scene *scene, const char *kind) { set_sides(scene, kind, kind, kind, kind); }

/* A 3-D scene: make_scene's with lattice.nz and lattice.dz. */
static inline lpm_scene *make_scene_3d(int nx, int ny, int nz, double dx, double dy, double dz, double dt) {
    lpm_scene *scene = make_scene(nx, ny, dx, dy, dt);
    set_real(scene, "lattice.nz", nz);
    set_real(scene, "lattice.dz", dz);
    return scene;
}

/* The six sides of a 3-D lattice, both ends of an axis alike. */
static inline void set_sides_3d(lpm_scene *scene, const char *x, const char *y, const char *z) {
    set_sides(scene, x, x, y, y);
    set_text(scene, "boundary.zlo", z);
    set_text(scene, "boundary.zhi", z);
}

static inline lpm_sim *make_sim(const lpm_scene *scene) {
    lpm_sim *sim = NULL;
    OK(lpm_sim_create(scene, &sim));
    return sim;
}

static inline double get_real(const lpm_sim *sim, const char *name) {
    double value = NAN;
    OK(lpm_sim_get_real(sim, name, &value));
    return value;
}

static inline size_t cell_count(const lpm_sim *sim) { return (size_t)get_real(sim, "ncells"); }

/* A field as a fresh array (free it). */
static inline double *get_field(const lpm_sim *sim, const char *name) {
    size_t n = cell_count(sim);
    double *values = malloc(n * sizeof *values);
    assert_non_null(values);
    OK(lpm_sim_get_field(sim, name, n, values));
    return values;
}

/* The particles the cells hold: the sum of the count field (the `particles` scalar is the ledger
 * added - out, so the conservation audit compares this sum with it). */
static inline double cells_total(const lpm_sim *sim) {
    double *count = get_field(sim, "count");
    double sum = 0;
    for (size_t c = 0; c < cell_count(sim); ++c) sum += count[c];
    free(count);
    return sum;
}

/* Every readable field, concatenated: a fingerprint of the state, compared bit for bit. */
static const char *const all_fields[] = {
    "count", "volume_fraction", "velocity_x", "velocity_y", "mean_velocity_x", "mean_velocity_y",
    "offset_x", "offset_y", "sigma_x", "sigma_y", "granular_temperature", "drag_work",
    "collision_work", "collision_count", "fluid_force_x", "fluid_force_y", "kinetic_energy", "solid",
    "fluid_velocity_x", "fluid_velocity_y"};
#define ALL_FIELDS_COUNT (sizeof all_fields / sizeof all_fields[0])
static const char *const all_scalars[] = {
    "time", "steps", "particles", "particles_added", "particles_out", "kinetic_energy",
    "momentum_x", "momentum_y", "drag_work_total", "collision_work_total"};
#define ALL_SCALARS_COUNT (sizeof all_scalars / sizeof all_scalars[0])

static inline double *snapshot(const lpm_sim *sim, size_t *length) {
    size_t n = cell_count(sim);
    size_t total = n * ALL_FIELDS_COUNT + ALL_SCALARS_COUNT;
    double *values = malloc(total * sizeof *values);
    assert_non_null(values);
    for (size_t f = 0; f < ALL_FIELDS_COUNT; ++f) OK(lpm_sim_get_field(sim, all_fields[f], n, values + f * n));
    for (size_t s = 0; s < ALL_SCALARS_COUNT; ++s)
        OK(lpm_sim_get_real(sim, all_scalars[s], values + n * ALL_FIELDS_COUNT + s));
    *length = total;
    return values;
}

/* The state now is bit-identical to `before` (and frees it). */
static inline void assert_unchanged(const lpm_sim *sim, double *before, size_t length) {
    size_t now_length = 0;
    double *now = snapshot(sim, &now_length);
    assert_int_equal(now_length, length);
    if (memcmp(now, before, length * sizeof *now) != 0) {
        for (size_t i = 0; i < length; ++i)
            if (memcmp(&now[i], &before[i], sizeof *now) != 0)
            {
                size_t n = cell_count(sim), field = i / n;
                if (field < ALL_FIELDS_COUNT)
                    fail_msg("state changed: field %s, cell %zu: %.17g -> %.17g", all_fields[field],
                             i % n, before[i], now[i]);
                fail_msg("state changed: scalar %s: %.17g -> %.17g",
                         all_scalars[i - n * ALL_FIELDS_COUNT], before[i], now[i]);
            }
    }
    free(now);
    free(before);
}

/* Deterministic uniform numbers in [0, 1) for test data (splitmix64). */
/* The simulation's checkpoint bytes (lpm_sim_save), in a buffer the caller frees. */
static inline unsigned char *save(const lpm_sim *sim, size_t *size) {
    OK(lpm_sim_save(sim, NULL, 0, size));
    unsigned char *buffer = malloc(*size);
    assert_non_null(buffer);
    size_t written = 0;
    OK(lpm_sim_save(sim, buffer, *size, &written));
    assert_int_equal(written, *size);
    return buffer;
}

static inline double test_random(uint64_t *state) {
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

#endif
