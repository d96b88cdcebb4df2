/* The conservation audit [MODEL §6]: particles in the lattice + particles that left through open
 * sides = particles added, to round-off, at every step. With only walls and periodic sides,
 * nothing is ever lost. */
#include "support.h"

enum { NX = 48, NY = 40 };

/* A cellular (Taylor-Green) flow that keeps the cloud moving about. */
static void set_cellular_flow(lpm_sim *sim, double speed) {
    static double u[NX * NY], w[NX * NY];
    for (int j = 0; j < NY; ++j)
        for (int i = 0; i < NX; ++i) {
            const double x = (i + 0.5) / NX * 2 * M_PI, y = (j + 0.5) / NY * 2 * M_PI;
            u[i + NX * j] = speed * sin(x) * cos(y);
            w[i + NX * j] = -speed * cos(x) * sin(y);
        }
    OK(lpm_sim_set_fluid_velocity(sim, NX * NY, u, w, NULL));
}

static void add_cloud(lpm_sim *sim, uint64_t *seed, int count, double spread) {
    double *x = malloc(count * sizeof *x), *y = malloc(count * sizeof *y);
    double *vx = malloc(count * sizeof *vx), *vy = malloc(count * sizeof *vy);
    for (int p = 0; p < count; ++p) {
        x[p] = 0.5 * NX * 0.1 + (test_random(seed) - 0.5) * 2.0;
        y[p] = 0.5 * NY * 0.1 + (test_random(seed) - 0.5) * 1.5;
        vx[p] = spread * (test_random(seed) - 0.5);
        vy[p] = spread * (test_random(seed) - 0.5);
    }
    OK(lpm_sim_add_particles(sim, (size_t)count, x, y, NULL, vx, vy, NULL));
    free(x); free(y); free(vx); free(vy);
}

static lpm_sim *audit_sim(const char *xlo, const char *xhi, const char *ylo, const char *yhi) {
    lpm_scene *scene = make_scene(NX, NY, 0.1, 0.1, 0.02);
    set_sides(scene, xlo, xhi, ylo, yhi);
    set_real(scene, "boundary.restitution", 0.9);
    set_text(scene, "gravity", "on");
    set_real(scene, "gravity.x", 0.4);
    set_real(scene, "gravity.y", -1.0);
    set_text(scene, "drag", "stokes");
    set_real(scene, "drag.tau", 0.3);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    return sim;
}

/* Runs `steps` steps, adding particles now and then; returns the worst audit residual. */
static double run_audit(lpm_sim *sim, int steps, double *out_fraction) {
    uint64_t seed = 7;
    set_cellular_flow(sim, 1.5);
    add_cloud(sim, &seed, 2000, 2.0);
    double worst = 0;
    for (int step = 1; step <= steps; ++step) {
        OK(lpm_sim_step(sim, 1));
        if (step % 1000 == 0) add_cloud(sim, &seed, 300, 3.0); /* sources at any time */
        const double in = cells_total(sim), out = get_real(sim, "particles_out"),
                     added = get_real(sim, "particles_added");
        const double residual = fabs(in + out - added) / added;
        if (residual > worst) worst = residual;
        if (!(residual <= 1e-12)) fail_msg("step %d: in %.17g + out %.17g != added %.17g", step, in, out, added);
    }
    *out_fraction = get_real(sim, "particles_out") / get_real(sim, "particles_added");
    return worst;
}

static void test_open_and_wall_sides(void **state) {
    (void)state;
    lpm_sim *sim = audit_sim("open", "wall", "wall", "open");
    double out_fraction = 0;
    const double worst = run_audit(sim, 10000, &out_fraction);
    /* the per-side outflow adds up, and only open sides let anything through */
    const double sides = get_real(sim, "particles_out_xlo") + get_real(sim, "particles_out_xhi") +
                         get_real(sim, "particles_out_ylo") + get_real(sim, "particles_out_yhi");
    ASSERT_NEAR(sides, get_real(sim, "particles_out"), 1e-12 * get_real(sim, "particles_added"));
    assert_true(get_real(sim, "particles_out_xhi") == 0 && get_real(sim, "particles_out_ylo") == 0);
    assert_true(get_real(sim, "particles_out_xlo") > 0 && get_real(sim, "particles_out_yhi") > 0);
    print_message("open/wall: %.1f%% left, worst residual %.3g over 10000 steps\n", 100 * out_fraction, worst);
    lpm_sim_destroy(sim);
}

static void test_closed_box_loses_nothing(void **state) {
    (void)state;
    const char *sides[][4] = {{"wall", "wall", "wall", "wall"},
                              {"periodic", "periodic", "wall", "wall"},
                              {"wall", "wall", "periodic", "periodic"},
                              {"periodic", "periodic", "periodic", "periodic"}};
    for (int s = 0; s < 4; ++s) {
        lpm_sim *sim = audit_sim(sides[s][0], sides[s][1], sides[s][2], sides[s][3]);
        double out_fraction = 0;
        const double worst = run_audit(sim, s == 0 ? 10000 : 2500, &out_fraction);
        assert_true(get_real(sim, "particles_out") == 0);
        ASSERT_NEAR(cells_total(sim), get_real(sim, "particles_added"), 1e-12 * get_real(sim, "particles_added"));
        assert_true(get_real(sim, "particles") == get_real(sim, "particles_added"));
        print_message("%s/%s/%s/%s: nothing lost, worst residual %.3g\n", sides[s][0], sides[s][1],
                      sides[s][2], sides[s][3], worst);
        lpm_sim_destroy(sim);
    }
}

/* Whole particles read back whole: the `particles` scalar is a ledger (added - out), so 2000
 * particles in a closed box read exactly 2000 after any number of steps, every stage on; the count
 * field, a sum of fractions, agrees within round-off. */
static void test_whole_particles_read_back_whole(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(NX, NY, 0.1, 0.1, 0.02);
    set_all_sides(scene, "wall");
    set_text(scene, "collisions", "on");
    set_text(scene, "diffusion", "on");
    set_real(scene, "diffusion.coefficient", 1e-3);
    set_text(scene, "drag", "schiller-naumann");
    set_text(scene, "gravity", "on");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    set_cellular_flow(sim, 1.5);
    uint64_t seed = 11;
    add_cloud(sim, &seed, 2000, 2.0);
    assert_true(get_real(sim, "particles") == 2000);
    double worst = 0;
    for (int step = 0; step < 200; ++step) {
        OK(lpm_sim_step(sim, 1));
        if (get_real(sim, "particles") != 2000) fail_msg("step %d: particles = %.17g", step, get_real(sim, "particles"));
        worst = fmax(worst, fabs(cells_total(sim) - 2000));
    }
    print_message("200 steps: particles = %.17g, the count field sums to 2000 within %.3g\n",
                  get_real(sim, "particles"), worst);
    assert_true(worst <= 64 * NX * NY * 2000 * 0x1p-52); /* a few ulp per cell */
    lpm_sim_destroy(sim);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open_and_wall_sides),
        cmocka_unit_test(test_closed_box_loses_nothing),
        cmocka_unit_test(test_whole_particles_read_back_whole),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
