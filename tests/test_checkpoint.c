/* Checkpoints: a run saved at step k and restarted continues bit-identically; damaged,
 * truncated, other-version and other-byte-order data are refused and touch nothing. */
#include "support.h"

#include <unistd.h>

static lpm_sim *busy_sim(void) {
    lpm_scene *scene = make_scene(24, 16, 0.1, 0.1, 0.05);
    set_text(scene, "gravity", "on");
    set_text(scene, "drag", "schiller-naumann");
    set_text(scene, "boundary.xlo", "periodic");
    set_text(scene, "boundary.xhi", "periodic");
    set_text(scene, "boundary.ylo", "wall");
    set_real(scene, "boundary.restitution", 0.8);
    set_real(scene, "lattice.x0", -0.3);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    size_t n = cell_count(sim);
    double *u = calloc(n, sizeof *u), *w = calloc(n, sizeof *w), *solid = calloc(n, sizeof *solid);
    for (size_t c = 0; c < n; ++c) { u[c] = 0.2 * sin((double)c); w[c] = 0.1 * cos((double)c); }
    solid[3 + 24 * 2] = 1;
    OK(lpm_sim_set_fluid_velocity(sim, n, u, w, NULL));
    OK(lpm_sim_set_field(sim, "solid", n, solid));
    free(u); free(w); free(solid);
    uint64_t seed = 11;
    enum { COUNT = 800 };
    double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
    for (int p = 0; p < COUNT; ++p) {
        x[p] = -0.3 + 2.4 * test_random(&seed);
        y[p] = 0.8 + 0.7 * test_random(&seed);
        vx[p] = test_random(&seed) - 0.5;
        vy[p] = test_random(&seed) - 0.5;
        if ((int)((x[p] + 0.3) / 0.1) == 3 && (int)(y[p] / 0.1) == 2) x[p] += 0.1;
    }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
    return sim;
}

static void test_restart_is_bit_identical(void **state) {
    (void)state;
    lpm_sim *straight = busy_sim();
    lpm_sim *saved = busy_sim();
    OK(lpm_sim_step(straight, 37));
    OK(lpm_sim_step(saved, 20));
    size_t size = 0;
    unsigned char *buffer = save(saved, &size);
    lpm_sim_destroy(saved);
    lpm_sim *restarted = NULL;
    OK(lpm_sim_load(buffer, size, &restarted));
    OK(lpm_sim_step(restarted, 17));
    size_t length = 0;
    double *expected = snapshot(straight, &length);
    assert_unchanged(restarted, expected, length);
    print_message("checkpoint of a 24 x 16 lattice: %zu bytes\n", size);
    free(buffer);
    lpm_sim_destroy(straight);
    lpm_sim_destroy(restarted);
}

static void test_too_small_buffer(void **state) {
    (void)state;
    lpm_sim *sim = busy_sim();
    size_t size = 0;
    OK(lpm_sim_save(sim, NULL, 0, &size));
    unsigned char *buffer = malloc(size);
    size_t reported = 0;
    REFUSED(LPM_ERROR_SIZE_MISMATCH, "too small", lpm_sim_save(sim, buffer, size - 1, &reported));
    REFUSED(LPM_ERROR_NULL_ARGUMENT, "size", lpm_sim_save(sim, buffer, size, NULL));
    free(buffer);
    lpm_sim_destroy(sim);
}

static uint64_t fnv1a(const unsigned char *data, size_t size) {
    uint64_t hash = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < size; ++i) { hash ^= data[i]; hash *= 0x100000001b3ull; }
    return hash;
}

/* Rewrites the trailing checksum, so that only the deliberate change is wrong. */
static void reseal(unsigned char *buffer, size_t size) {
    uint64_t hash = fnv1a(buffer, size - 8);
    memcpy(buffer + size - 8, &hash, 8);
}

static void test_damaged_data_refused(void **state) {
    (void)state;
    lpm_sim *sim = busy_sim();
    OK(lpm_sim_step(sim, 5));
    size_t size = 0;
    unsigned char *good = save(sim, &size);
    unsigned char *bad = malloc(size);
    lpm_sim *untouched = (lpm_sim *)0x1;
    /* truncated: every short length near the ends, and a stride through the middle */
    for (size_t length = 0; length < size; length += (length < 64 || length > size - 64) ? 1 : 97) {
        lpm_status status = lpm_sim_load(good, length, &untouched);
        assert_int_equal(status, LPM_ERROR_CORRUPT);
        assert_true(untouched == (lpm_sim *)0x1);
    }
    /* one flipped bit anywhere */
    for (size_t byte = 0; byte < size; byte += byte < 64 ? 1 : 13) {
        memcpy(bad, good, size);
        bad[byte] ^= (unsigned char)(1u << (byte % 8));
        lpm_status status = lpm_sim_load(bad, size, &untouched);
        if (status != LPM_ERROR_CORRUPT && status != LPM_ERROR_VERSION)
            fail_msg("bit flip at byte %zu: %s", byte, lpm_status_name(status));
        assert_true(untouched == (lpm_sim *)0x1);
    }
    /* another format version, correctly sealed */
    memcpy(bad, good, size);
    bad[8] += 1;
    reseal(bad, size);
    REFUSED(LPM_ERROR_VERSION, "version", lpm_sim_load(bad, size, &untouched));
    /* the other byte order: the mark reads reversed */
    memcpy(bad, good, size);
    for (int i = 0; i < 4; ++i) bad[12 + i] = good[15 - i];
    reseal(bad, size);
    REFUSED(LPM_ERROR_VERSION, "byte order", lpm_sim_load(bad, size, &untouched));
    /* a sealed checkpoint whose scene text is not a scene */
    memcpy(bad, good, size);
    bad[24 + 8] = '!';
    reseal(bad, size);
    REFUSED(LPM_ERROR_CORRUPT, "scene", lpm_sim_load(bad, size, &untouched));
    assert_true(untouched == (lpm_sim *)0x1);
    /* sealed, but holding values no step produces: a negative count, NaN totals */
    uint64_t text_length = 0;
    memcpy(&text_length, good + 24, 8);
    const size_t counts = 24 + 8 + (size_t)text_length + 4 + 8 + 4 + 8; /* first count value */
    memcpy(bad, good, size);
    const double negative = -1.0;
    memcpy(bad + counts, &negative, 8);
    reseal(bad, size);
    REFUSED(LPM_ERROR_CORRUPT, "invalid particle count", lpm_sim_load(bad, size, &untouched));
    memcpy(bad, good, size);
    const double nan = NAN;
    memcpy(bad + size - 8 - 8 * 11, &nan, 8); /* Totals: time, steps, ... (11 doubles at the end) */
    reseal(bad, size);
    REFUSED(LPM_ERROR_CORRUPT, "invalid totals", lpm_sim_load(bad, size, &untouched));
    assert_true(untouched == (lpm_sim *)0x1);
    /* the original still loads */
    lpm_sim *loaded = NULL;
    OK(lpm_sim_load(good, size, &loaded));
    lpm_sim_destroy(loaded);
    free(good);
    free(bad);
    lpm_sim_destroy(sim);
}

/* A sealed checkpoint may hold what no step leaves in an empty cell, here a count of -0.0 on a
 * lattice large enough for its arrays to be mappings of their own: it loads, the cell reads +0,
 * saved again it holds +0, and it steps. The load makes the state zero outside its occupied
 * cells, which the simulation's end relies on when it frees its arrays unread (the ci build reads
 * them all the same and aborts on a nonzero byte). */
static void test_empty_cell_values_loaded_as_zero(void **state) {
    (void)state;
    enum { SIDE = 100, COUNT = 500 };
    lpm_scene *scene = make_scene(SIDE, SIDE, 0.01, 0.01, 0.001);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    uint64_t seed = 5;
    double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
    for (int p = 0; p < COUNT; ++p) { /* the lowest fifth of the lattice only */
        x[p] = test_random(&seed);
        y[p] = 0.2 * test_random(&seed);
        vx[p] = test_random(&seed) - 0.5;
        vy[p] = test_random(&seed) - 0.5;
    }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
    OK(lpm_sim_step(sim, 2));
    size_t size = 0;
    unsigned char *buffer = save(sim, &size);
    uint64_t text_length = 0;
    memcpy(&text_length, buffer + 24, 8);
    const size_t empty = 24 + 8 + (size_t)text_length + 4 + 8 + 4 + 8 + 8 * (SIDE * SIDE - 1); /* the last cell's count */
    double held = 1;
    memcpy(&held, buffer + empty, 8);
    assert_true(held == 0 && !signbit(held));
    const double negative_zero = -0.0;
    memcpy(buffer + empty, &negative_zero, 8);
    reseal(buffer, size);
    lpm_sim *loaded = NULL;
    OK(lpm_sim_load(buffer, size, &loaded));
    double *count = calloc(SIDE * SIDE, sizeof *count);
    OK(lpm_sim_get_field(loaded, "count", SIDE * SIDE, count));
    assert_true(count[SIDE * SIDE - 1] == 0 && !signbit(count[SIDE * SIDE - 1]));
    size_t again_size = 0;
    unsigned char *again = save(loaded, &again_size);
    assert_int_equal(again_size, size);
    memcpy(&held, again + empty, 8);
    assert_true(held == 0 && !signbit(held));
    OK(lpm_sim_step(loaded, 1));
    free(count);
    free(again);
    free(buffer);
    lpm_sim_destroy(loaded);
    lpm_sim_destroy(sim);
}

static void test_checkpoint_files(void **state) {
    (void)state;
    lpm_sim *sim = busy_sim();
    OK(lpm_sim_step(sim, 3));
    char path[256];
    snprintf(path, sizeof path, "%s/lpm-test-%d.checkpoint", P_tmpdir, (int)getpid());
    OK(lpm_sim_save_file(sim, path));
    OK(lpm_sim_step(sim, 2));
    OK(lpm_sim_save_file(sim, path)); /* replaces the previous one */
    lpm_sim *loaded = NULL;
    OK(lpm_sim_load_file(path, &loaded));
    size_t length = 0;
    double *expected = snapshot(sim, &length);
    assert_unchanged(loaded, expected, length);
    unlink(path);
    REFUSED(LPM_ERROR_IO, "cannot", lpm_sim_save_file(sim, "/nonexistent-dir/x.checkpoint"));
    REFUSED(LPM_ERROR_IO, "cannot open", lpm_sim_load_file("/nonexistent-dir/x.checkpoint", &loaded));
    lpm_sim_destroy(loaded);
    lpm_sim_destroy(sim);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_restart_is_bit_identical),
        cmocka_unit_test(test_too_small_buffer),
        cmocka_unit_test(test_damaged_data_refused),
        cmocka_unit_test(test_empty_cell_values_loaded_as_zero),
        cmocka_unit_test(test_checkpoint_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
