/* A host with its own fluid: a rotating flow whose rate changes every step, particles stepped
 * with drag and collisions in a walled box. The same scene is written in Fortran
 * (examples/fortran/rotating_flow.f90) and Python (examples/python/rotating_flow.py); all three
 * write the count and velocity_x fields after the last step as raw doubles, and a test checks
 * that they agree bit for bit.
 *
 *   rotating_flow OUTPUT_FILE */
#include "options.h"

#include <lpm/lpm.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define CHECK(call)                                                                                \
    do {                                                                                           \
        lpm_status status_ = (call);                                                               \
        if (status_ != LPM_OK) {                                                                   \
            fprintf(stderr, "rotating_flow: %s: %s (%s)\n", #call, lpm_status_name(status_), lpm_last_error()); \
            return 1;                                                                              \
        }                                                                                          \
    } while (0)

enum { NX = 40, NY = 30, PARTICLES = 3000, STEPS = 100 };

static double frac(double a) { return a - floor(a); }

static const char usage[] =
    "usage: rotating_flow OUTPUT_FILE\n"
    "\n"
    "3000 particles with Stokes drag and collisions in a walled box, stepped 100 times through a\n"
    "rotating flow whose rate changes every step. Writes the count and velocity_x fields after the\n"
    "last step to OUTPUT_FILE as raw doubles (the same as rotating_flow_f and rotating_flow.py).\n";

int main(int argc, char **argv) {
    program_options o = options_start(argc, argv, "rotating_flow", usage);
    const char *output = NULL;
    for (const char *arg; (arg = options_next(&o));) {
        if (options_is_option(&o) || output) options_unknown(&o);
        output = arg;
    }
    if (!output) options_fail(&o, "no OUTPUT_FILE");
    const double dx = 0.05, xc = 1.0, yc = 0.75;
    lpm_scene *scene = NULL;
    lpm_sim *sim = NULL;
    CHECK(lpm_scene_create(&scene));
    CHECK(lpm_scene_set_real(scene, "lattice.nx", NX));
    CHECK(lpm_scene_set_real(scene, "lattice.ny", NY));
    CHECK(lpm_scene_set_real(scene, "lattice.dx", dx));
    CHECK(lpm_scene_set_real(scene, "lattice.dy", dx));
    CHECK(lpm_scene_set_real(scene, "time.dt", 0.02));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", 1e-3));
    CHECK(lpm_scene_set_real(scene, "particle.density", 2500));
    CHECK(lpm_scene_set(scene, "drag", "stokes"));
    CHECK(lpm_scene_set(scene, "collisions", "on"));
    CHECK(lpm_scene_set(scene, "boundary.xlo", "wall"));
    CHECK(lpm_scene_set(scene, "boundary.xhi", "wall"));
    CHECK(lpm_scene_set(scene, "boundary.ylo", "wall"));
    CHECK(lpm_scene_set(scene, "boundary.yhi", "wall"));
    CHECK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);

    static double x[PARTICLES], y[PARTICLES], vx[PARTICLES], vy[PARTICLES];
    for (int p = 0; p < PARTICLES; ++p) {
        x[p] = 0.2 + 1.6 * frac(p * 0.6180339887498949);
        y[p] = 0.2 + 1.1 * frac(p * 0.7548776662466927);
        vx[p] = 0.3 * (frac(p * 0.5698402909980532) - 0.5);
        vy[p] = 0.3 * (frac(p * 0.3819660112501051) - 0.5);
    }
    CHECK(lpm_sim_add_particles(sim, PARTICLES, x, y, NULL, vx, vy, NULL));
    static double u[NX * NY], w[NX * NY];
    for (int step = 0; step < STEPS; ++step) {
        const double omega = 2.0 * (1.0 + 0.5 * step / STEPS);
        for (int j = 0; j < NY; ++j)
            for (int i = 0; i < NX; ++i) {
                u[i + NX * j] = -omega * ((j + 0.5) * dx - yc);
                w[i + NX * j] = omega * ((i + 0.5) * dx - xc);
            }
        CHECK(lpm_sim_set_fluid_velocity(sim, NX * NY, u, w, NULL));
        CHECK(lpm_sim_step(sim, 1));
    }
    static double count[NX * NY], velocity[NX * NY];
    CHECK(lpm_sim_get_field(sim, "count", NX * NY, count));
    CHECK(lpm_sim_get_field(sim, "velocity_x", NX * NY, velocity));
    FILE *out = fopen(output, "wb");
    if (!out || fwrite(count, sizeof count, 1, out) != 1 || fwrite(velocity, sizeof velocity, 1, out) != 1 ||
        fclose(out) != 0) {
        fprintf(stderr, "rotating_flow: cannot write %s\n", output);
        return 1;
    }
    double particles = 0;
    CHECK(lpm_sim_get_real(sim, "particles", &particles));
    printf("rotating_flow (C): %d steps, %.6f particles in the box\n", STEPS, particles);
    lpm_sim_destroy(sim);
    return 0;
}
