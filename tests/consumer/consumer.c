/* A host built out of tree against the installed library. */
#include <lpm/lpm.h>

#include <stdio.h>

int main(void) {
    lpm_scene *scene = NULL;
    lpm_sim *sim = NULL;
    if (lpm_scene_create(&scene) != LPM_OK) return 1;
    const char *lines[][2] = {{"lattice.nx", "8"}, {"lattice.ny", "8"}, {"lattice.dx", "0.1"},
                              {"lattice.dy", "0.1"}, {"time.dt", "0.1"},
                              {"particle.diameter", "1e-3"}, {"particle.density", "2500"}};
    for (int i = 0; i < 7; ++i)
        if (lpm_scene_set(scene, lines[i][0], lines[i][1]) != LPM_OK) return 2;
    if (lpm_sim_create(scene, &sim) != LPM_OK) {
        fprintf(stderr, "%s\n", lpm_last_error());
        return 3;
    }
    double x = 0.41, y = 0.42, vx = 0.1, vy = 0.0, particles = 0;
    if (lpm_sim_add_particles(sim, 1, &x, &y, NULL, &vx, &vy, NULL) != LPM_OK) return 4;
    if (lpm_sim_step(sim, 3) != LPM_OK) return 5;
    if (lpm_sim_get_real(sim, "particles", &particles) != LPM_OK || particles != 1.0) return 6;
    printf("consumer: lumped %s, %g particle after 3 steps\n", lpm_version_string(), particles);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
    return 0;
}
