/* A cloud of glass beads settling through a cellular flow of water: the reference job of the core
 * library. It bins 20 000 particles into lumps, steps with Stokes drag, gravity and buoyancy
 * (exponential integrator), lets the cloud leave through the open bottom, and prints the
 * conservation totals (particles in the lattice + particles out = particles added) as it goes.
 *
 *   settling_cloud [--steps N] [--particles N] [--seed S]
 */
#include "options.h"

#include <lpm/lpm.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(call)                                                                              \
    do {                                                                                         \
        lpm_status status_ = (call);                                                             \
        if (status_ != LPM_OK) {                                                                 \
            fprintf(stderr, "settling_cloud: %s failed: %s (%s)\n", #call,                       \
                    lpm_status_name(status_), lpm_last_error());                                 \
            exit(1);                                                                             \
        }                                                                                        \
    } while (0)

enum { NX = 100, NY = 100 };
static const double L = 1.0;           /* box side, m */
static const double diameter = 2e-4;   /* glass beads, m */
static const double density = 2630;    /* kg/m^3 */
static const double flow_speed = 0.05; /* cellular flow amplitude, m/s */

static double uniform(uint64_t *state) { /* splitmix64, in [0, 1) */
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

static double scalar(const lpm_sim *sim, const char *name) {
    double value = 0;
    CHECK(lpm_sim_get_real(sim, name, &value));
    return value;
}

static const char usage[] =
    "usage: settling_cloud [--steps N] [--particles N] [--seed S]\n"
    "\n"
    "A cloud of glass beads settling through a cellular flow of water on a 100 x 100 lattice;\n"
    "prints the conservation totals as it goes. Writes no file.\n"
    "\n"
    "  --steps N      steps of 0.01 s (default 3000)\n"
    "  --particles N  beads in the cloud (default 20000)\n"
    "  --seed S       seed of their random positions (default 1)\n";

int main(int argc, char **argv) {
    int steps = 3000;
    long count = 20000;
    uint64_t seed = 1;
    program_options o = options_start(argc, argv, "settling_cloud", usage);
    for (const char *arg; (arg = options_next(&o));) {
        if (!strcmp(arg, "--steps")) steps = (int)options_long(&o, 1, 100000000);
        else if (!strcmp(arg, "--particles")) count = options_long(&o, 1, 100000000);
        else if (!strcmp(arg, "--seed")) seed = options_unsigned(&o);
        else options_unknown(&o);
    }

    lpm_scene *scene = NULL;
    CHECK(lpm_scene_create(&scene));
    CHECK(lpm_scene_set_real(scene, "lattice.nx", NX));
    CHECK(lpm_scene_set_real(scene, "lattice.ny", NY));
    CHECK(lpm_scene_set_real(scene, "lattice.dx", L / NX));
    CHECK(lpm_scene_set_real(scene, "lattice.dy", L / NY));
    CHECK(lpm_scene_set_real(scene, "time.dt", 0.01));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", diameter));
    CHECK(lpm_scene_set_real(scene, "particle.density", density));
    CHECK(lpm_scene_set(scene, "gravity", "on"));
    CHECK(lpm_scene_set(scene, "drag", "stokes"));
    CHECK(lpm_scene_set(scene, "integrator", "exponential"));
    CHECK(lpm_scene_set(scene, "boundary.xlo", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.xhi", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.ylo", "open"));
    CHECK(lpm_scene_set(scene, "boundary.yhi", "wall"));
    lpm_sim *sim = NULL;
    CHECK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);

    /* the host's fluid: a steady cellular flow, u = U sin(kx) cos(ky), v = -U cos(kx) sin(ky) */
    static double ux[NX * NY], uy[NX * NY];
    const double k = 2 * M_PI / (L / 2);
    for (int j = 0; j < NY; ++j)
        for (int i = 0; i < NX; ++i) {
            const double x = (i + 0.5) * L / NX, y = (j + 0.5) * L / NY;
            ux[i + NX * j] = flow_speed * sin(k * x) * cos(k * y);
            uy[i + NX * j] = -flow_speed * cos(k * x) * sin(k * y);
        }
    CHECK(lpm_sim_set_fluid_velocity(sim, NX * NY, ux, uy, NULL));

    /* the cloud: a disk of beads near the top, at rest */
    double *x = malloc(count * sizeof *x), *y = malloc(count * sizeof *y);
    double *vx = calloc(count, sizeof *vx), *vy = calloc(count, sizeof *vy);
    if (!x || !y || !vx || !vy) {
        fprintf(stderr, "settling_cloud: out of memory\n");
        return 1;
    }
    for (long p = 0; p < count; ++p) {
        const double r = 0.15 * sqrt(uniform(&seed)), angle = 2 * M_PI * uniform(&seed);
        x[p] = 0.5 + r * cos(angle);
        y[p] = 0.75 + r * sin(angle);
    }
    CHECK(lpm_sim_add_particles(sim, (size_t)count, x, y, NULL, vx, vy, NULL));
    free(x); free(y); free(vx); free(vy);

    const double tau = density * diameter * diameter / (18 * 1e-3); /* [2.3] */
    const double v_terminal = (1 - 1000 / density) * 9.81 * tau;
    printf("lumped %s: %ld glass beads (d = %.1f mm) settling through a cellular flow of water\n",
           lpm_version_string(), count, diameter * 1e3);
    printf("lattice %d x %d over %.1f m, dt = 0.01 s, tau_p = %.4g s, terminal velocity %.4g m/s\n\n",
           NX, NY, L, tau, v_terminal);
    printf("%8s %14s %14s %14s %12s %14s\n", "time/s", "in lattice", "out (bottom)", "added",
           "audit", "kinetic/J");
    const int report = steps / 10 > 0 ? steps / 10 : 1;
    static double cells[NX * NY];
    double worst = 0;
    for (int done = 0; done < steps;) {
        const int chunk = done + report <= steps ? report : steps - done;
        CHECK(lpm_sim_step(sim, chunk));
        done += chunk;
        /* in the cells: the count field's sum (the `particles` scalar is the ledger added - out) */
        CHECK(lpm_sim_get_field(sim, "count", NX * NY, cells));
        double in = 0;
        for (int c = 0; c < NX * NY; ++c) in += cells[c];
        const double out = scalar(sim, "particles_out"), added = scalar(sim, "particles_added");
        const double audit = (in + out - added) / added;
        if (fabs(audit) > worst) worst = fabs(audit);
        printf("%8.2f %14.6f %14.6f %14.1f %12.2e %14.6e\n", scalar(sim, "time"), in, out, added,
               audit, scalar(sim, "kinetic_energy"));
    }
    printf("\nconservation: in + out - added = %.3g of added at worst (round-off); out through "
           "bottom %.6f, other sides %.6f\n",
           worst, scalar(sim, "particles_out_ylo"),
           scalar(sim, "particles_out") - scalar(sim, "particles_out_ylo"));
    lpm_sim_destroy(sim);
    return worst <= 1e-12 ? 0 : 1;
}
