/* The smallest complete host: create a scene and a simulation, add particles, step, read a field
 * and a scalar, destroy everything. Every status is checked. */
#include "options.h"

#include <lpm/lpm.h>

#include <stdio.h>

static const char usage[] =
    "usage: minimal\n"
    "\n"
    "The smallest complete host of lumped: a 16 x 16 lattice, three particles, 100 steps with Stokes\n"
    "drag and gravity; prints the particle count and the time. Takes no options, writes no file.\n";

static int failed(lpm_status status, const char *what) {
    if (status == LPM_OK) return 0;
    fprintf(stderr, "minimal: %s failed: %s: %s\n", what, lpm_status_name(status), lpm_last_error());
    return 1;
}

int main(int argc, char **argv) {
    program_options o = options_start(argc, argv, "minimal", usage);
    if (options_next(&o)) options_unknown(&o);
    enum { NX = 16, NY = 16 };
    lpm_scene *scene = NULL;
    lpm_sim *sim = NULL;
    int error = failed(lpm_scene_create(&scene), "lpm_scene_create");
    const char *settings[][2] = {{"lattice.nx", "16"}, {"lattice.ny", "16"}, {"lattice.dx", "0.01"},
                                 {"lattice.dy", "0.01"}, {"time.dt", "0.001"}, {"particle.diameter", "1e-4"},
                                 {"particle.density", "2500"}, {"drag", "stokes"}, {"gravity", "on"},
                                 {"boundary.ylo", "wall"}};
    for (size_t i = 0; !error && i < sizeof settings / sizeof *settings; ++i)
        error = failed(lpm_scene_set(scene, settings[i][0], settings[i][1]), settings[i][0]);
    if (!error) error = failed(lpm_sim_create(scene, &sim), "lpm_sim_create");
    lpm_scene_destroy(scene); /* the simulation keeps its own copy */

    double x[3] = {0.05, 0.08, 0.11}, y[3] = {0.12, 0.12, 0.13}, vx[3] = {0.1, 0.0, -0.1}, vy[3] = {0, 0, 0};
    if (!error) error = failed(lpm_sim_add_particles(sim, 3, x, y, NULL, vx, vy, NULL), "lpm_sim_add_particles");
    if (!error) error = failed(lpm_sim_step(sim, 100), "lpm_sim_step");
    double count[NX * NY], particles = 0, time = 0;
    if (!error) error = failed(lpm_sim_get_field(sim, "count", NX * NY, count), "lpm_sim_get_field");
    if (!error) error = failed(lpm_sim_get_real(sim, "particles", &particles), "lpm_sim_get_real");
    if (!error) error = failed(lpm_sim_get_real(sim, "time", &time), "lpm_sim_get_real");
    if (!error) printf("minimal: lumped %s, %g particles after %g s\n", lpm_version_string(), particles, time);
    lpm_sim_destroy(sim);
    return error;
}
