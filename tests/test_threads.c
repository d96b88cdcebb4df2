/* Distinct simulations may be stepped from different threads at the same time: two simulations
 * stepped concurrently give bit-identical results to the same two stepped one after the other.
 * Error messages are per thread. */
#include "support.h"

#include <pthread.h>

static lpm_sim *busy(uint64_t seed, const char *model) {
    lpm_scene *scene = make_scene(48, 32, 0.05, 0.05, 0.02);
    set_text(scene, "collisions", "on");
    set_text(scene, "collision.model", model);
    set_text(scene, "drag", "schiller-naumann");
    set_text(scene, "gravity", "on");
    set_text(scene, "boundary.ylo", "wall");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    enum { COUNT = 6000 };
    static __thread double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
    for (int p = 0; p < COUNT; ++p) {
        x[p] = 2.4 * test_random(&seed);
        y[p] = 0.5 + 1.0 * test_random(&seed);
        vx[p] = test_random(&seed) - 0.5;
        vy[p] = test_random(&seed) - 0.5;
    }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
    return sim;
}

typedef struct job {
    lpm_sim *sim;
    lpm_status status;
    char message[256];
} job;

static void *run(void *argument) {
    job *j = argument;
    for (int i = 0; i < 60 && j->status == LPM_OK; ++i) j->status = lpm_sim_step(j->sim, 1);
    /* a failure on this thread leaves its own message only */
    lpm_sim_get_field(j->sim, j->sim == NULL ? "x" : "not_a_field", 1, NULL);
    snprintf(j->message, sizeof j->message, "%s", lpm_last_error());
    return NULL;
}

static void test_concurrent_equals_sequential(void **state) {
    (void)state;
    lpm_sim *a = busy(1, "paper"), *b = busy(2, "kinetic");
    lpm_sim *a2 = busy(1, "paper"), *b2 = busy(2, "kinetic");
    for (int i = 0; i < 60; ++i) OK(lpm_sim_step(a, 1));
    for (int i = 0; i < 60; ++i) OK(lpm_sim_step(b, 1));
    job ja = {a2, LPM_OK, ""}, jb = {b2, LPM_OK, ""};
    pthread_t ta, tb;
    assert_int_equal(pthread_create(&ta, NULL, run, &ja), 0);
    assert_int_equal(pthread_create(&tb, NULL, run, &jb), 0);
    pthread_join(ta, NULL);
    pthread_join(tb, NULL);
    assert_int_equal(ja.status, LPM_OK);
    assert_int_equal(jb.status, LPM_OK);
    size_t length = 0;
    double *expected = snapshot(a, &length);
    assert_unchanged(a2, expected, length);
    expected = snapshot(b, &length);
    assert_unchanged(b2, expected, length);
    assert_non_null(strstr(ja.message, "out"));
    /* this thread's last error is its own, not the threads' */
    lpm_scene *scene = NULL;
    OK(lpm_scene_create(&scene));
    REFUSED(LPM_ERROR_UNKNOWN_NAME, "main-thread-name", lpm_scene_set(scene, "main-thread-name", "1"));
    lpm_scene_destroy(scene);
    lpm_sim_destroy(a); lpm_sim_destroy(b); lpm_sim_destroy(a2); lpm_sim_destroy(b2);
}

/* The `threads` parameter changes nothing but the speed: 1, 2, 3 and 5 threads give the same
 * bits, with every stage on (collisions, drag, gravity, diffusion, walls, open sides, solids),
 * and so does threads.serial_below. */
static lpm_sim *every_stage(int threads, double serial_below, const char *model, double diffusivity,
                            const char *landing) {
    lpm_scene *scene = make_scene(37, 23, 0.05, 0.05, 0.02);
    set_real(scene, "threads", threads);
    set_real(scene, "threads.serial_below", serial_below); /* 0: a team even on this small lattice */
    set_text(scene, "collisions", "on");
    set_text(scene, "collision.model", model);
    set_text(scene, "drag", "schiller-naumann");
    set_text(scene, "gravity", "on");
    set_text(scene, "diffusion", "on");
    set_real(scene, "diffusion.coefficient", diffusivity);
    set_text(scene, "landing", landing);
    set_text(scene, "boundary.ylo", "wall");
    set_text(scene, "boundary.xlo", "periodic");
    set_text(scene, "boundary.xhi", "periodic");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double solid[37 * 23] = {0};
    for (int j = 3; j < 7; ++j) solid[18 + 37 * j] = 1;
    OK(lpm_sim_set_field(sim, "solid", 37 * 23, solid));
    enum { COUNT = 4000 };
    static __thread double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT];
    uint64_t seed = 17;
    for (int p = 0; p < COUNT; ++p) {
        do {
            x[p] = 1.85 * test_random(&seed);
            y[p] = 0.4 + 0.7 * test_random(&seed);
        } while (solid[(int)(x[p] / 0.05) + 37 * (int)(y[p] / 0.05)]);
        vx[p] = test_random(&seed) - 0.5;
        vy[p] = test_random(&seed) - 0.5;
    }
    OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
    return sim;
}

static void test_thread_count_changes_no_bit(void **state) {
    (void)state;
    const char *models[] = {"paper", "kinetic"};
    /* D_B dt / dx^2 = 0.008 (three points) and 3 (13 cells each way, wider than the gap under
     * the solid wall) */
    const double diffusivities[] = {1e-3, 0.375};
    for (int m = 0; m < 6; ++m) { /* the last two: landing = cell, up to 4 parts a piece */
        const char *model = models[m % 2];
        const double diffusivity = diffusivities[m / 2 % 2];
        const char *landing = m < 4 ? "point" : "cell";
        lpm_sim *one = every_stage(1, 0, model, diffusivity, landing);
        OK(lpm_sim_step(one, 30));
        size_t length = 0;
        /* a team of 2, 3 and 5 threads; and 3 bands on the calling thread alone, as a step with
         * fewer occupied cells than threads.serial_below runs them (851 cells here) */
        const int counts[] = {2, 3, 5, 3};
        const double serial_below[] = {0, 0, 0, 2048};
        for (int k = 0; k < 4; ++k) {
            lpm_sim *many = every_stage(counts[k], serial_below[k], model, diffusivity, landing);
            OK(lpm_sim_step(many, 30));
            double *expected = snapshot(one, &length);
            assert_unchanged(many, expected, length);
            lpm_sim_destroy(many);
        }
        lpm_sim_destroy(one);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_thread_count_changes_no_bit),
        cmocka_unit_test(test_concurrent_equals_sequential),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
