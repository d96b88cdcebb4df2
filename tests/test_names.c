/* Every name discoverable: the closest known name suggested for a mistyped parameter, field,
 * scalar or host field (none for a name far from all of them). */
#include "support.h"

#include <unistd.h>

/* The call fails with LPM_ERROR_UNKNOWN_NAME and exactly this message. */
#define MESSAGE(expected, call)                                                                 \
    do {                                                                                        \
        lpm_status status_ = (call);                                                            \
        if (status_ != LPM_ERROR_UNKNOWN_NAME)                                                  \
            fail_msg("%s -> %s, expected ERROR_UNKNOWN_NAME", #call, lpm_status_name(status_)); \
        assert_string_equal(lpm_last_error(), (expected));                                      \
    } while (0)

static void test_parameter_suggestions(void **state) {
    (void)state;
    lpm_scene *scene = make_scene(6, 5, 0.1, 0.1, 0.01);
    MESSAGE("lpm_scene_set: unknown scene parameter 'lattice.nxx' (did you mean 'lattice.nx'?)",
            lpm_scene_set(scene, "lattice.nxx", "4"));
    MESSAGE("lpm_scene_set_real: unknown scene parameter 'time.td' (did you mean 'time.dt'?)",
            lpm_scene_set_real(scene, "time.td", 1)); /* two letters swapped: one edit */
    MESSAGE("lpm_scene_set: unknown scene parameter 'colision.restitusion' (did you mean "
            "'collision.restitution'?)",
            lpm_scene_set(scene, "colision.restitusion", "0.5"));
    char text[32];
    MESSAGE("lpm_scene_get: unknown scene parameter 'Gravity' (did you mean 'gravity'?)",
            lpm_scene_get(scene, "Gravity", text, sizeof text, NULL));
    /* far from every name: no suggestion */
    MESSAGE("lpm_scene_set: unknown scene parameter 'temperature'", lpm_scene_set(scene, "temperature", "1"));
    MESSAGE("lpm_scene_set: unknown scene parameter 'xy'", lpm_scene_set(scene, "xy", "1"));
    /* from a scene file: the line, then the same hint */
    char path[256];
    snprintf(path, sizeof path, "%s/lpm-test-%d-names.scene", P_tmpdir, (int)getpid());
    FILE *file = fopen(path, "w");
    assert_non_null(file);
    fputs("time.dt = 0.5\nparticle.diamater = 1e-3\n", file);
    fclose(file);
    lpm_status status = lpm_scene_load(scene, path);
    assert_int_equal(status, LPM_ERROR_UNKNOWN_NAME);
    assert_non_null(strstr(lpm_last_error(), ":2: unknown scene parameter 'particle.diamater' (did you mean "
                                             "'particle.diameter'?)"));
    remove(path);
    /* nothing changed */
    OK(lpm_scene_get(scene, "time.dt", text, sizeof text, NULL));
    assert_string_equal(text, "0.01");
    lpm_scene_destroy(scene);
}

static lpm_sim *small_sim(void) {
    lpm_scene *scene = make_scene(6, 5, 0.1, 0.1, 0.01);
    set_text(scene, "drag", "stokes");
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    double x[2] = {0.12, 0.33}, y[2] = {0.15, 0.22}, vx[2] = {0.1, -0.2}, vy[2] = {0, 0.1};
    OK(lpm_sim_add_particles(sim, 2, x, y, NULL, vx, vy, NULL));
    OK(lpm_sim_step(sim, 1));
    return sim;
}

static void test_field_and_scalar_suggestions(void **state) {
    (void)state;
    lpm_sim *sim = small_sim();
    size_t length = 0, n = cell_count(sim);
    double *before = snapshot(sim, &length);
    double a[30] = {0}, value = 0;
    MESSAGE("lpm_sim_get_field: unknown field 'velocty_x' (did you mean 'velocity_x'?)",
            lpm_sim_get_field(sim, "velocty_x", n, a));
    MESSAGE("lpm_sim_get_field: unknown field 'granular_temprature' (did you mean 'granular_temperature'?)",
            lpm_sim_get_field(sim, "granular_temprature", n, a));
    MESSAGE("lpm_sim_get_field: unknown field 'sigma_z' (did you mean 'sigma_x'?)",
            lpm_sim_get_field(sim, "sigma_z", n, a)); /* a 2-D lattice has no z */
    MESSAGE("lpm_sim_get_field: unknown field 'temperature'", lpm_sim_get_field(sim, "temperature", n, a));
    MESSAGE("lpm_sim_get_real: unknown scalar 'partciles' (did you mean 'particles'?)",
            lpm_sim_get_real(sim, "partciles", &value));
    MESSAGE("lpm_sim_get_real: unknown scalar 'particles_out_xl' (did you mean 'particles_out_xlo'?)",
            lpm_sim_get_real(sim, "particles_out_xl", &value));
    MESSAGE("lpm_sim_get_real: unknown scalar 'energy'", lpm_sim_get_real(sim, "energy", &value));
    MESSAGE("lpm_sim_set_field: unknown host field 'solidd' (did you mean 'solid'? settable: solid, "
            "fluid_velocity_x, fluid_velocity_y)",
            lpm_sim_set_field(sim, "solidd", n, a));
    MESSAGE("lpm_sim_set_field: unknown host field 'fluid_velocityx' (did you mean 'fluid_velocity_x'? "
            "settable: solid, fluid_velocity_x, fluid_velocity_y)",
            lpm_sim_set_field(sim, "fluid_velocityx", n, a));
    MESSAGE("lpm_sim_set_field: unknown host field 'count' (settable: solid, fluid_velocity_x, fluid_velocity_y)",
            lpm_sim_set_field(sim, "count", n, a));
    assert_unchanged(sim, before, length);
    lpm_sim_destroy(sim);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parameter_suggestions),
        cmocka_unit_test(test_field_and_scalar_suggestions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
