/* Every name discoverable: the scene parameters listed through lpm_scene_parameter_count() and
 * lpm_scene_parameter_info(), and the closest known name suggested for a mistyped parameter,
 * field, scalar or host field (none for a name far from all of them). */
#include "support.h"

#include <stdint.h>
#include <unistd.h>

/* The index of a parameter by name, or count if the list lacks it. */
static size_t index_of(const char *wanted) {
    size_t count = lpm_scene_parameter_count();
    for (size_t i = 0; i < count; ++i) {
        const char *name = NULL;
        OK(lpm_scene_parameter_info(i, &name, NULL, NULL, NULL, NULL));
        if (strcmp(name, wanted) == 0) return i;
    }
    return count;
}

static void expect_info(const char *name, const char *kind, const char *default_value, const char *allowed) {
    size_t index = index_of(name);
    if (index == lpm_scene_parameter_count()) fail_msg("'%s' is not listed", name);
    const char *got_kind = NULL, *got_default = NULL, *got_allowed = NULL;
    OK(lpm_scene_parameter_info(index, NULL, &got_kind, &got_default, &got_allowed, NULL));
    assert_string_equal(got_kind, kind);
    assert_string_equal(got_default, default_value);
    assert_string_equal(got_allowed, allowed);
}

static void test_every_parameter_is_listed_consistently(void **state) {
    (void)state;
    size_t count = lpm_scene_parameter_count();
    assert_true(count >= 39);
    lpm_scene *fresh = NULL;
    OK(lpm_scene_create(&fresh));
    for (size_t i = 0; i < count; ++i) {
        const char *name = NULL, *kind = NULL, *default_value = NULL, *allowed = NULL, *description = NULL;
        OK(lpm_scene_parameter_info(i, &name, &kind, &default_value, &allowed, &description));
        assert_non_null(name);
        assert_non_null(kind);
        assert_non_null(default_value);
        assert_non_null(allowed);
        assert_non_null(description);
        assert_true(strlen(name) > 0 && strlen(allowed) > 0 && strlen(description) > 0);
        for (size_t j = 0; j < i; ++j) { /* names are unique */
            const char *other = NULL;
            OK(lpm_scene_parameter_info(j, &other, NULL, NULL, NULL, NULL));
            if (strcmp(name, other) == 0) fail_msg("'%s' is listed twice", name);
        }
        /* the default is the text a new scene reads */
        char text[64];
        OK(lpm_scene_get(fresh, name, text, sizeof text, NULL));
        assert_string_equal(default_value, text);
        /* the strings are static: a second call gives the same pointers */
        const char *again = NULL, *again_default = NULL;
        OK(lpm_scene_parameter_info(i, &again, NULL, &again_default, NULL, NULL));
        assert_ptr_equal(again, name);
        assert_ptr_equal(again_default, default_value);
        lpm_scene *scene = NULL;
        OK(lpm_scene_create(&scene));
        if (strcmp(kind, "choice") == 0) {
            /* default first, and every listed choice is accepted */
            size_t length = strlen(default_value);
            assert_true(length > 0 && strncmp(allowed, default_value, length) == 0 &&
                        (allowed[length] == '|' || allowed[length] == '\0'));
            char choices[128];
            assert_true(strlen(allowed) < sizeof choices);
            strcpy(choices, allowed);
            for (char *choice = strtok(choices, "|"); choice; choice = strtok(NULL, "|"))
                OK(lpm_scene_set(scene, name, choice));
            REFUSED(LPM_ERROR_INVALID_VALUE, name, lpm_scene_set(scene, name, "no-such-choice"));
        } else {
            if (strcmp(kind, "real") != 0 && strcmp(kind, "integer") != 0) fail_msg("'%s': kind '%s'", name, kind);
            if (default_value[0] != '\0') OK(lpm_scene_set(scene, name, default_value));
            REFUSED(LPM_ERROR_PARSE, name, lpm_scene_set(scene, name, "not-a-number"));
        }
        lpm_scene_destroy(scene);
    }
    lpm_scene_destroy(fresh);
}

static void test_parameter_info_values(void **state) {
    (void)state;
    expect_info("lattice.nx", "integer", "", "[1, 1073741824]");
    expect_info("time.dt", "real", "", "> 0");
    expect_info("fluid.density", "real", "1000", ">= 0");
    expect_info("fluid.viscosity", "real", "0.001", "> 0");
    expect_info("gravity", "choice", "off", "off|on");
    expect_info("gravity.y", "real", "-9.8100000000000005", "finite");
    expect_info("drag", "choice", "off", "off|stokes|schiller-naumann|hindered");
    expect_info("collision.restitution", "real", "0.80000000000000004", "[0, 1]");
    expect_info("collision.max_packing", "real", "0.64000000000000001", "(0, 1]");
    expect_info("boundary.xlo", "choice", "open", "open|wall|periodic");
    expect_info("seed", "integer", "0", "[0, 9007199254740992]");
    const char *description = NULL;
    OK(lpm_scene_parameter_info(index_of("time.dt"), NULL, NULL, NULL, NULL, &description));
    assert_string_equal(description, "time step, s");
    /* the first is the first row of docs/parameters.md */
    const char *first = NULL;
    OK(lpm_scene_parameter_info(0, &first, NULL, NULL, NULL, NULL));
    assert_string_equal(first, "lattice.nx");
}

static void test_parameter_info_out_of_range_writes_nothing(void **state) {
    (void)state;
    size_t count = lpm_scene_parameter_count();
    OK(lpm_scene_parameter_info(0, NULL, NULL, NULL, NULL, NULL)); /* every out-pointer may be NULL */
    OK(lpm_scene_parameter_info(count - 1, NULL, NULL, NULL, NULL, NULL));
    const char *sentinel = "untouched";
    const char *name = sentinel, *kind = sentinel, *default_value = sentinel, *allowed = sentinel,
               *description = sentinel;
    size_t bad[] = {count, count + 1, SIZE_MAX};
    for (size_t b = 0; b < sizeof bad / sizeof bad[0]; ++b) {
        REFUSED(LPM_ERROR_INVALID_VALUE, "out of range",
                lpm_scene_parameter_info(bad[b], &name, &kind, &default_value, &allowed, &description));
        assert_ptr_equal(name, sentinel);
        assert_ptr_equal(kind, sentinel);
        assert_ptr_equal(default_value, sentinel);
        assert_ptr_equal(allowed, sentinel);
        assert_ptr_equal(description, sentinel);
    }
}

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
        cmocka_unit_test(test_every_parameter_is_listed_consistently),
        cmocka_unit_test(test_parameter_info_values),
        cmocka_unit_test(test_parameter_info_out_of_range_writes_nothing),
        cmocka_unit_test(test_parameter_suggestions),
        cmocka_unit_test(test_field_and_scalar_suggestions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
