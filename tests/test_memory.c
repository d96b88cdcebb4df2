/* memory.limit and the memory bound (docs/memory.md): a scene whose step could need more than
 * the limit is refused with LPM_ERROR_OUT_OF_MEMORY and nothing changed, at create, at an
 * addition of particles and at a step; the scalars memory_bound and memory_limit; and an
 * allocation that fails inside a thread of the step comes out as LPM_ERROR_OUT_OF_MEMORY. */
#include "support.h"

#include <math.h>
#include <sys/resource.h>
#include <unistd.h>

#define SIDE 24
#define MiB (1024.0 * 1024.0)

/* SIDE x SIDE open cells of 1 cm with diffusion at D_B dt / dx^2 = `width` (10: a stencil of 47
 * cells along each axis). */
static lpm_scene *diffusion_scene(double width, double limit) {
    const double dx = 0.01, dt = 0.01;
    lpm_scene *scene = make_scene(SIDE, SIDE, dx, dx, dt);
    set_all_sides(scene, "open");
    set_text(scene, "diffusion", "on");
    set_real(scene, "diffusion.coefficient", width * dx * dx / dt);
    if (limit > 0) set_real(scene, "memory.limit", limit);
    return scene;
}

static lpm_scene *wide_diffusion_scene(double limit) { return diffusion_scene(10, limit); }

/* One particle at rest at the centre of each of the first `cells` cells (row by row). */
static lpm_status add_to_cells(lpm_sim *sim, size_t cells) {
    double x[SIDE * SIDE], y[SIDE * SIDE], v[SIDE * SIDE] = {0};
    for (size_t c = 0; c < cells; ++c) {
        x[c] = 0.01 * ((double)(c % SIDE) + 0.5);
        y[c] = 0.01 * ((double)(c / SIDE) + 0.5);
    }
    return lpm_sim_add_particles(sim, cells, x, y, NULL, v, v, NULL);
}

static void assert_same_count(const lpm_sim *sim, const double *before) {
    double *after = get_field(sim, "count");
    assert_memory_equal(before, after, cell_count(sim) * sizeof *after);
    free(after);
}

/* memory_bound of the wide scene with no particles and with every cell occupied (a limit far
 * above both). */
static void wide_bounds(double *empty, double *full) {
    lpm_scene *scene = wide_diffusion_scene(4096 * MiB);
    lpm_sim *sim = make_sim(scene);
    *empty = get_real(sim, "memory_bound");
    OK(add_to_cells(sim, SIDE * SIDE));
    *full = get_real(sim, "memory_bound");
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* A wide-stencil diffusion scene beyond memory.limit: refused at create (the state with no
 * particles already exceeds it), and at a step whose sources could need more than the limit (one
 * occupied cell fits; the first step spreads it over the whole lattice, whose next step does
 * not), with the state as it was; the same scene under a higher limit runs. */
static void test_wide_step_refused(void **state) {
    (void)state;
    double empty = 0, full = 0;
    wide_bounds(&empty, &full);
    assert_true(empty < full);
    lpm_scene *scene = wide_diffusion_scene(0.5 * empty);
    lpm_sim *sim = NULL;
    REFUSED(LPM_ERROR_OUT_OF_MEMORY, "memory.limit", lpm_sim_create(scene, &sim));
    assert_null(sim);
    lpm_scene_destroy(scene);

    scene = wide_diffusion_scene(floor(0.5 * (empty + full)));
    sim = make_sim(scene);
    OK(lpm_sim_add_particles(sim, 1, (double[]){0.125}, (double[]){0.125}, NULL, (double[]){0}, (double[]){0}, NULL));
    double *count = get_field(sim, "count");
    REFUSED(LPM_ERROR_OUT_OF_MEMORY, "memory.limit", lpm_sim_step(sim, 3));
    assert_non_null(strstr(lpm_last_error(), "step 2"));
    assert_true(get_real(sim, "steps") == 0);
    assert_same_count(sim, count);
    OK(lpm_sim_step(sim, 1)); /* the first step alone fits */
    REFUSED(LPM_ERROR_OUT_OF_MEMORY, "memory.limit", lpm_sim_step(sim, 1));
    assert_true(get_real(sim, "steps") == 1);
    free(count);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);

    scene = wide_diffusion_scene(full);
    sim = make_sim(scene);
    OK(add_to_cells(sim, SIDE * SIDE));
    OK(lpm_sim_step(sim, 2));
    assert_true(get_real(sim, "steps") == 2);
    assert_true(get_real(sim, "memory_bound") <= full);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* The scalars: the bound grows with the occupied cells, by at least the pieces a cell may file
 * and not with the stencil's width (the passes merge sums: D K work per cell, no K^D pieces); the
 * limit reads back, or is resolved. */
static void test_scalars(void **state) {
    (void)state;
    lpm_scene *scene = wide_diffusion_scene(4096 * MiB);
    OK(lpm_scene_set_real(scene, "threads", 2)); /* the same bands on every machine (below) */
    lpm_sim *sim = make_sim(scene);
    assert_true(get_real(sim, "memory_limit") == 4096 * MiB);
    const double empty = get_real(sim, "memory_bound");
    assert_true(empty > 0);
    OK(add_to_cells(sim, 1));
    const double one = get_real(sim, "memory_bound");
    OK(add_to_cells(sim, SIDE));
    const double row = get_real(sim, "memory_bound");
    assert_true(empty < one && one < row);
    assert_true(row - empty >= SIDE * 3.0 * 8); /* 3 quasi-particles' pieces per cell */
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
    /* the 3-point stencil's scene: the wide one's bound is larger only by its scratch lists,
     * 2K + 1 entries a band (four bands a thread: 8 here), nothing per cell */
    scene = diffusion_scene(0.2, 4096 * MiB);
    OK(lpm_scene_set_real(scene, "threads", 2));
    sim = make_sim(scene);
    const double narrow = get_real(sim, "memory_bound");
    assert_true(narrow <= empty && empty - narrow < 8 * 1024);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
    scene = wide_diffusion_scene(0); /* automatic: at most the physical memory */
    sim = make_sim(scene);
    const double physical = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGE_SIZE);
    const double automatic = get_real(sim, "memory_limit");
    assert_true(automatic > 0 && automatic <= physical);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* The bytes of address space this process uses now (/proc/self/statm). */
static rlim_t address_space_in_use(void) {
    long pages = 0;
    FILE *statm = fopen("/proc/self/statm", "r");
    assert_non_null(statm);
    assert_int_equal(fscanf(statm, "%ld", &pages), 1);
    fclose(statm);
    return (rlim_t)pages * (rlim_t)sysconf(_SC_PAGESIZE);
}

/* The automatic limit reads the cgroup's limit and the physical memory at most once a second, but
 * RLIMIT_AS every time: a process that lowers its address space between two creations, well
 * within that second, gets half of the new cap at once, and the old limit back when it lifts it. */
static void test_automatic_limit_follows_the_address_space(void **state) {
    (void)state;
    if (getenv("LPM_TEST_NO_RLIMIT")) skip(); /* the sanitizers' shadow memory: no cap below the limit */
    lpm_scene *scene = wide_diffusion_scene(0);
    lpm_sim *sim = make_sim(scene);
    const double automatic = get_real(sim, "memory_limit");
    lpm_sim_destroy(sim);
    struct rlimit before;
    assert_int_equal(getrlimit(RLIMIT_AS, &before), 0);
    /* the address space in use and 256 MiB more (room for the small simulation) */
    struct rlimit capped = before;
    capped.rlim_cur = address_space_in_use() + ((rlim_t)256 << 20);
    if (before.rlim_cur != RLIM_INFINITY && capped.rlim_cur > before.rlim_cur) capped.rlim_cur = before.rlim_cur;
    const double expected = floor(0.5 * (double)capped.rlim_cur);
    assert_true(expected < automatic); /* (this machine has more than twice its address space in use) */
    assert_int_equal(setrlimit(RLIMIT_AS, &capped), 0);
    lpm_sim *under_cap = NULL;
    const lpm_status status = lpm_sim_create(scene, &under_cap);
    const double limit = status == LPM_OK ? get_real(under_cap, "memory_limit") : -1;
    lpm_sim_destroy(under_cap);
    assert_int_equal(setrlimit(RLIMIT_AS, &before), 0);
    OK(status);
    assert_true(limit == expected);
    sim = make_sim(scene);
    assert_true(get_real(sim, "memory_limit") == automatic);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* A checkpoint keeps no memory.limit: the loaded simulation resolves it again. */
static void test_checkpoint_leaves_the_limit_out(void **state) {
    (void)state;
    lpm_scene *scene = wide_diffusion_scene(4096 * MiB);
    lpm_sim *sim = make_sim(scene);
    OK(add_to_cells(sim, 3));
    size_t size = 0;
    OK(lpm_sim_save(sim, NULL, 0, &size));
    char *bytes = malloc(size);
    assert_non_null(bytes);
    OK(lpm_sim_save(sim, bytes, size, &size));
    for (size_t at = 0; at + 12 <= size; ++at) assert_false(memcmp(bytes + at, "memory.limit", 12) == 0);
    lpm_sim *loaded = NULL;
    OK(lpm_sim_load(bytes, size, &loaded));
    lpm_scene *automatic_scene = wide_diffusion_scene(0);
    lpm_sim *automatic = make_sim(automatic_scene);
    assert_true(get_real(loaded, "memory_limit") == get_real(automatic, "memory_limit"));
    assert_true(get_real(loaded, "memory_bound") == get_real(sim, "memory_bound"));
    lpm_sim_destroy(automatic);
    lpm_scene_destroy(automatic_scene);
    lpm_sim_destroy(loaded);
    free(bytes);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* The state with no particles already above the limit: refused at create. An addition whose next
 * step could exceed it: refused, nothing added. */
static void test_create_and_addition_refused(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(1000, 1000, 0.01, 0.01, 0.001);
    set_real(scene, "memory.limit", 1 * MiB);
    lpm_sim *sim = NULL;
    REFUSED(LPM_ERROR_OUT_OF_MEMORY, "memory.limit", lpm_sim_create(scene, &sim));
    assert_null(sim);
    lpm_scene_destroy(scene);

    double empty = 0, full = 0;
    wide_bounds(&empty, &full);
    scene = wide_diffusion_scene(floor(0.5 * (empty + full)));
    sim = make_sim(scene);
    OK(add_to_cells(sim, 2));
    double *count = get_field(sim, "count");
    REFUSED(LPM_ERROR_OUT_OF_MEMORY, "memory.limit", add_to_cells(sim, SIDE * SIDE));
    assert_true(get_real(sim, "particles_added") == 2);
    assert_same_count(sim, count);
    free(count);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

/* An allocation that fails inside one of the step's threads (the address space capped just above
 * what the process holds, memory.limit out of the way): LPM_ERROR_OUT_OF_MEMORY, state as it was.
 * Every particle of a 512^2 periodic lattice jumps 10 rows a step, so every piece leaves its block
 * of the canonical order and is filed by the thread that made it: 3 x 512^2 pieces of 56 bytes,
 * 44 MB, where the threads' files have grown for one cell only. */
static void test_thread_allocation_failure(void **state) {
    (void)state;
    if (getenv("LPM_TEST_NO_RLIMIT")) skip(); /* no cap to set under the sanitizers (shadow memory) or valgrind */
    enum { N = 512 };
    lpm_scene *scene = make_scene(N, N, 0.01, 0.01, 0.01);
    set_all_sides(scene, "periodic");
    set_real(scene, "threads", 2);
    set_real(scene, "threads.serial_below", 0);
    set_real(scene, "memory.limit", 1e15);
    lpm_sim *sim = make_sim(scene);
    const size_t cells = (size_t)N * N;
    double *x = malloc(cells * sizeof *x), *y = malloc(cells * sizeof *y);
    double *vx = calloc(cells, sizeof *vx), *vy = malloc(cells * sizeof *vy);
    assert_true(x && y && vx && vy);
    for (size_t c = 0; c < cells; ++c) {
        x[c] = 0.01 * ((double)(c % N) + 0.5);
        y[c] = 0.01 * ((double)(c / N) + 0.5);
        vy[c] = 10.0; /* m/s: 10 cells a step */
    }
    OK(lpm_sim_add_particles(sim, 1, x, y, NULL, vx, vy, NULL));
    OK(lpm_sim_step(sim, 1)); /* the team of threads is started before the cap */
    OK(lpm_sim_add_particles(sim, cells - 1, x + 1, y + 1, NULL, vx + 1, vy + 1, NULL));
    double *count = get_field(sim, "count");
    const double steps = get_real(sim, "steps");

    struct rlimit before;
    assert_int_equal(getrlimit(RLIMIT_AS, &before), 0);
    /* 16 MiB more: less than the step's filed pieces; then 64 KiB more, a tighter cap under which
     * a thread's failure may find no room even for its message (Schedule::keep_failure's spare) */
    const rlim_t headrooms[] = {(rlim_t)16 << 20, (rlim_t)64 << 10};
    for (int h = 0; h < 2; ++h) {
        struct rlimit capped = before;
        capped.rlim_cur = address_space_in_use() + headrooms[h];
        assert_int_equal(setrlimit(RLIMIT_AS, &capped), 0);
        const lpm_status status = lpm_sim_step(sim, 1);
        assert_int_equal(setrlimit(RLIMIT_AS, &before), 0);
        if (status != LPM_ERROR_OUT_OF_MEMORY)
            fail_msg("a step under %lu more bytes of address space -> %s: %s", (unsigned long)headrooms[h],
                     lpm_status_name(status), status == LPM_OK ? "" : lpm_last_error());
        if (!strstr(lpm_last_error(), "allocation failed")) fail_msg("not the allocation's failure: %s", lpm_last_error());
        assert_true(get_real(sim, "steps") == steps);
        double *after = get_field(sim, "count");
        assert_memory_equal(count, after, cells * sizeof *after);
        free(after);
    }
    OK(lpm_sim_step(sim, 1)); /* and with the cap lifted, it steps */
    free(count);
    free(x); free(y); free(vx); free(vy);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wide_step_refused),
        cmocka_unit_test(test_scalars),
        cmocka_unit_test(test_automatic_limit_follows_the_address_space),
        cmocka_unit_test(test_checkpoint_leaves_the_limit_out),
        cmocka_unit_test(test_create_and_addition_refused),
        cmocka_unit_test(test_thread_allocation_failure),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
