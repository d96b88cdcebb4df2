/* liblpm_mpi against the serial library, byte for byte: every rank builds the serial simulation
 * of a scene and its own box of the distributed one, steps both, and compares every field of its
 * box, every scalar and (on rank 0) the checkpoint's bytes. Scenes switch on every effect the MPI
 * library takes (drag laws, gravity, both collision models, diffusion, weighted parcels, threads,
 * open, wall and periodic sides, solid cells, jumps of over 100 cells across several ranks), in 2-D
 * and 3-D, on balanced, uneven, grid and non-grid tilings with an empty box. Then checkpoints
 * written on all ranks restart on fewer (and in the serial library), and collective failures
 * fail on every rank with the same status and message and change nothing.
 *
 *   mpirun -np N test_mpi        (run by ctest for N = 1, 2, 3, 4) */
#include "lpm/lpm_mpi.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

static int rank, ranks;

#define CHECK(cond, ...)                                                                         \
    do {                                                                                         \
        if (!(cond)) {                                                                           \
            fprintf(stderr, "rank %d of %d: FAILED at %s:%d: ", rank, ranks, __FILE__, __LINE__); \
            fprintf(stderr, __VA_ARGS__);                                                        \
            fprintf(stderr, "\n");                                                               \
            MPI_Abort(MPI_COMM_WORLD, 1);                                                        \
        }                                                                                        \
    } while (0)
#define OK(call)                                                                                 \
    do {                                                                                         \
        lpm_status status_ = (call);                                                             \
        CHECK(status_ == LPM_OK, "%s -> %s: %s", #call, lpm_status_name(status_), lpm_last_error()); \
    } while (0)

typedef struct scene_case {
    const char *name;
    int nx, ny, nz; /* nz = 0: 2-D */
    const char *settings;
    int solid;    /* a short solid wall */
    int weighted; /* parcels of different weights */
    int jump;     /* speeds of 100-130 cells a step along x */
} scene_case;

static const scene_case cases[] = {
    {"2-D paper collisions, Schiller-Naumann, walls, open side, solids, 2 threads", 29, 21, 0,
     "collisions=on;collision.model=paper;drag=schiller-naumann;gravity=on;boundary.ylo=wall;"
     "boundary.xlo=wall;boundary.xhi=open;threads=2;threads.serial_below=0", 1, 0, 0},
    {"2-D paper collisions, averaged normal, kinetic rate, periodic x, parcels, 3 threads", 29, 21, 0,
     "collisions=on;collision.model=paper;collision.normal=averaged;collision.rate=kinetic;"
     "collision.radial=g0_c;drag=stokes;gravity=on;boundary.ylo=wall;boundary.xlo=periodic;"
     "boundary.xhi=periodic;threads=3;threads.serial_below=0", 0, 1, 0},
    {"2-D kinetic collisions, hindered drag, verlet, periodic box", 29, 21, 0,
     "collisions=on;collision.model=kinetic;collision.radial=g0_h;drag=hindered;drag.basis=quasi;"
     "integrator=verlet;gravity=on;boundary.xlo=periodic;boundary.xhi=periodic;boundary.ylo=periodic;"
     "boundary.yhi=periodic", 0, 0, 0},
    {"2-D conservative dispersion, diffusion, euler, inelastic walls, solids, 2 threads", 29, 21, 0,
     "dispersion=conservative;diffusion=on;diffusion.coefficient=2e-4;drag=stokes;integrator=euler;"
     "gravity=on;boundary.ylo=wall;boundary.xlo=wall;boundary.xhi=wall;boundary.restitution=0.7;threads=2;threads.serial_below=0",
     1, 1, 0},
    /* D_B dt / dx^2 = 3: 13 cells each way, wider than most boxes, so a pass fetches from boxes
     * beyond its neighbours; paper collisions carry the impact normal's reference piece */
    {"2-D wide diffusion, paper collisions, wall, open top, periodic x, solids, 2 threads", 29, 21, 0,
     "diffusion=on;diffusion.coefficient=0.375;collisions=on;collision.model=paper;drag=stokes;gravity=on;"
     "boundary.ylo=wall;boundary.yhi=open;boundary.xlo=periodic;boundary.xhi=periodic;"
     "boundary.restitution=0.8;threads=2;threads.serial_below=0", 1, 1, 0},
    /* no solid cells and no impact normal: the passes' vectorised runs (merge_lanes), whose
     * sources reach across the boxes (D_B dt / dx^2 = 3) */
    {"2-D wide diffusion, kinetic collisions, conservative dispersion, walls, periodic x, 2 threads", 29, 21, 0,
     "diffusion=on;diffusion.coefficient=0.375;collisions=on;collision.model=kinetic;dispersion=conservative;"
     "drag=stokes;gravity=on;boundary.ylo=wall;boundary.yhi=wall;boundary.xlo=periodic;boundary.xhi=periodic;"
     "threads=2;threads.serial_below=0", 0, 1, 0},
    {"2-D free flight, jumps of 100-130 cells across the ranks, periodic x, open y", 240, 6, 0,
     "boundary.xlo=periodic;boundary.xhi=periodic;boundary.ylo=open;boundary.yhi=open", 0, 0, 1},
    {"3-D kinetic collisions, conservative dispersion, diffusion, Stokes drag, walls, 2 threads", 10, 8, 6,
     "collisions=on;collision.model=kinetic;collision.radial=g0_cs;dispersion=conservative;diffusion=on;"
     "diffusion.coefficient=1e-4;drag=stokes;gravity=on;boundary.zlo=wall;boundary.xlo=periodic;"
     "boundary.xhi=periodic;boundary.ylo=open;threads=2;threads.serial_below=0", 0, 1, 0},
    {"2-D packing, a bed settling on the bottom wall and a solid wall, 2 threads", 29, 21, 0,
     "packing=on;particle.diameter=0.012;drag=stokes;gravity=on;boundary.ylo=wall;boundary.xlo=wall;"
     "boundary.xhi=wall;threads=2;threads.serial_below=0", 1, 1, 0},
    {"2-D packing, hindered drag in a cellular flow, kinetic collisions, periodic x", 29, 21, 0,
     "packing=on;particle.diameter=0.012;drag=hindered;gravity=on;collisions=on;collision.model=kinetic;"
     "boundary.ylo=wall;boundary.xlo=periodic;boundary.xhi=periodic", 0, 1, 0},
    {"3-D packing, a bed on the bottom wall, periodic x and y", 10, 8, 6,
     "packing=on;particle.diameter=0.02;drag=stokes;gravity=on;boundary.zlo=wall;boundary.xlo=periodic;"
     "boundary.xhi=periodic;boundary.ylo=periodic;boundary.yhi=periodic", 0, 1, 0},
    {"3-D kinetic collisions, collisional transport, landing = cell, solids, walls, open and periodic sides", 10, 8, 6,
     "collisions=on;collision.model=kinetic;collision.transport=collisional;landing=cell;dispersion=conservative;"
     "drag=stokes;gravity=on;boundary.zlo=wall;boundary.zhi=open;boundary.xlo=periodic;boundary.xhi=periodic;"
     "boundary.ylo=wall;boundary.yhi=wall;threads=2;threads.serial_below=0", 1, 1, 0},
    {"3-D paper collisions, solid cells, walls on every side", 10, 8, 6,
     "collisions=on;collision.model=paper;drag=schiller-naumann;gravity=on;boundary.xlo=wall;"
     "boundary.xhi=wall;boundary.ylo=wall;boundary.yhi=wall;boundary.zlo=wall;boundary.zhi=wall", 1, 0, 0},
};
#define CASES (sizeof cases / sizeof cases[0])

enum { COUNT = 2400, STEPS = 15 };

static void set(lpm_scene *scene, const char *name, const char *value) {
    OK(lpm_scene_set(scene, name, value));
}
static void set_number(lpm_scene *scene, const char *name, double value) {
    char text[64];
    snprintf(text, sizeof text, "%.17g", value);
    set(scene, name, text);
}

static lpm_scene *scene_of(const scene_case *c) {
    lpm_scene *scene = NULL;
    OK(lpm_scene_create(&scene));
    set_number(scene, "lattice.nx", c->nx);
    set_number(scene, "lattice.ny", c->ny);
    set_number(scene, "lattice.dx", 0.05);
    set_number(scene, "lattice.dy", 0.05);
    if (c->nz) {
        set_number(scene, "lattice.nz", c->nz);
        set_number(scene, "lattice.dz", 0.05);
    }
    set_number(scene, "time.dt", 0.02);
    set_number(scene, "particle.diameter", 0.004);
    set_number(scene, "particle.density", 2630);
    char buffer[1024];
    snprintf(buffer, sizeof buffer, "%s", c->settings);
    for (char *item = strtok(buffer, ";"); item; item = strtok(NULL, ";")) {
        char *equals = strchr(item, '=');
        *equals = '\0';
        set(scene, item, equals + 1);
    }
    return scene;
}

static double uniform(uint64_t *state) { /* splitmix64 */
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return (double)((z ^ (z >> 31)) >> 11) / 9007199254740992.0;
}

static long cells_of(const scene_case *c) { return (long)c->nx * c->ny * (c->nz ? c->nz : 1); }
static int is_solid(const scene_case *c, long cell) {
    const long i = cell % c->nx, j = (cell / c->nx) % c->ny;
    return c->solid && i == c->nx / 2 && j >= 2 && j < 6;
}

/* The global fields and particles of a case (the same on every rank). */
typedef struct inputs {
    double *solid, *u[3];
    double *position[3], *velocity[3], *weight;
} inputs;

static inputs inputs_of(const scene_case *c) {
    inputs in;
    const long cells = cells_of(c);
    in.solid = malloc(sizeof(double) * cells);
    for (int a = 0; a < 3; ++a) in.u[a] = malloc(sizeof(double) * cells);
    for (long cell = 0; cell < cells; ++cell) {
        in.solid[cell] = is_solid(c, cell);
        in.u[0][cell] = 0.05 * sin(0.3 * (cell % c->nx));
        in.u[1][cell] = 0.08 * cos(0.2 * ((cell / c->nx) % c->ny));
        in.u[2][cell] = 0.03 * sin(0.5 * (cell / ((long)c->nx * c->ny)));
    }
    for (int a = 0; a < 3; ++a) {
        in.position[a] = malloc(sizeof(double) * COUNT);
        in.velocity[a] = malloc(sizeof(double) * COUNT);
    }
    in.weight = malloc(sizeof(double) * COUNT);
    uint64_t seed = 5;
    const double extent[3] = {0.05 * c->nx, 0.05 * c->ny, 0.05 * (c->nz ? c->nz : 1)};
    for (int p = 0; p < COUNT; ++p) {
        long cell;
        do {
            for (int a = 0; a < 3; ++a) in.position[a][p] = extent[a] * (0.05 + 0.9 * uniform(&seed));
            cell = (long)(in.position[0][p] / 0.05) + c->nx * ((long)(in.position[1][p] / 0.05) +
                                                               c->ny * (long)(c->nz ? in.position[2][p] / 0.05 : 0));
        } while (is_solid(c, cell));
        for (int a = 0; a < 3; ++a) in.velocity[a][p] = uniform(&seed) - 0.5;
        if (c->jump) in.velocity[0][p] = (uniform(&seed) < 0.5 ? -1 : 1) * (100 + 30 * uniform(&seed)) * 0.05 / 0.02;
        in.weight[p] = 0.5 + 3.0 * uniform(&seed);
    }
    return in;
}

static void free_inputs(inputs *in) {
    free(in->solid);
    free(in->weight);
    for (int a = 0; a < 3; ++a) {
        free(in->u[a]);
        free(in->position[a]);
        free(in->velocity[a]);
    }
}

/* The global index of each cell of this rank's box. */
static long *box_cells(const scene_case *c, const lpm_sim *sim, long *count) {
    long lo[3], hi[3];
    OK(lpm_sim_get_box(sim, lo, hi));
    long n = 1;
    for (int a = 0; a < 3; ++a) n *= hi[a] - lo[a];
    long *global = malloc(sizeof(long) * (n > 0 ? n : 1));
    long at = 0;
    for (long k = lo[2]; k < hi[2]; ++k)
        for (long j = lo[1]; j < hi[1]; ++j)
            for (long i = lo[0]; i < hi[0]; ++i) global[at++] = i + c->nx * (j + (long)c->ny * k);
    *count = n;
    return global;
}

/* The serial simulation of a case (sim_box NULL), or this rank's box of it over `comm`. */
static lpm_sim *build(const scene_case *c, const inputs *in, MPI_Comm comm, const long *lo, const long *hi,
                      int distributed) {
    lpm_scene *scene = scene_of(c);
    lpm_sim *sim = NULL;
    if (distributed) OK(lpm_sim_create_mpi(scene, comm, lo, hi, &sim));
    else OK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);
    long n = 0;
    long *global = box_cells(c, sim, &n);
    double *values = malloc(sizeof(double) * (n > 0 ? n : 1) * 4);
    double *u[3] = {values + n, values + 2 * n, values + 3 * n};
    for (long b = 0; b < n; ++b) {
        values[b] = in->solid[global[b]];
        for (int a = 0; a < 3; ++a) u[a][b] = in->u[a][global[b]];
    }
    OK(lpm_sim_set_field(sim, "solid", (size_t)n, values));
    OK(lpm_sim_set_fluid_velocity(sim, (size_t)n, u[0], u[1], c->nz ? u[2] : NULL));
    /* each rank passes its share of the particles, in order: rank order is the serial order */
    int share = distributed ? rank : 0, shares = distributed ? ranks : 1;
    if (comm != MPI_COMM_WORLD && distributed) {
        MPI_Comm_rank(comm, &share);
        MPI_Comm_size(comm, &shares);
    }
    const long first = (long)COUNT * share / shares, last = (long)COUNT * (share + 1) / shares;
    const double *x = in->position[0] + first, *y = in->position[1] + first, *z = in->position[2] + first;
    const double *vx = in->velocity[0] + first, *vy = in->velocity[1] + first, *vz = in->velocity[2] + first;
    if (c->weighted)
        OK(lpm_sim_add_parcels(sim, (size_t)(last - first), x, y, c->nz ? z : NULL, vx, vy, c->nz ? vz : NULL,
                               in->weight + first));
    else
        OK(lpm_sim_add_particles(sim, (size_t)(last - first), x, y, c->nz ? z : NULL, vx, vy, c->nz ? vz : NULL));
    free(values);
    free(global);
    return sim;
}

static const char *const fields[] = {
    "count", "volume_fraction", "velocity_x", "velocity_y", "velocity_z", "mean_velocity_x", "mean_velocity_y",
    "mean_velocity_z", "offset_x", "offset_y", "offset_z", "sigma_x", "sigma_y", "sigma_z",
    "granular_temperature", "drag_work", "collision_work", "collision_count", "fluid_force_x", "fluid_force_y",
    "fluid_force_z", "kinetic_energy", "solid", "fluid_velocity_x", "fluid_velocity_y", "fluid_velocity_z"};
static const char *const scalars[] = {
    "time", "steps", "particles", "particles_added", "particles_out", "particles_out_xlo", "particles_out_xhi",
    "particles_out_ylo", "particles_out_yhi", "kinetic_energy", "momentum_x", "momentum_y", "momentum_z",
    "drag_work_total", "collision_work_total", "nx", "ny"};

/* Every field of this rank's box, every scalar and the checkpoint: the same bytes as serial's. */
static void compare(const scene_case *c, const lpm_sim *serial, const lpm_sim *part, const char *what) {
    const long cells = cells_of(c);
    long n = 0;
    long *global = box_cells(c, part, &n);
    double *whole = malloc(sizeof(double) * cells), *mine = malloc(sizeof(double) * (n > 0 ? n : 1));
    for (size_t f = 0; f < sizeof fields / sizeof fields[0]; ++f) {
        if (!c->nz && strchr(fields[f], '_') && fields[f][strlen(fields[f]) - 1] == 'z' &&
            strcmp(fields[f], "granular_temperature") != 0)
            continue;
        OK(lpm_sim_get_field(serial, fields[f], (size_t)cells, whole));
        OK(lpm_sim_get_field(part, fields[f], (size_t)n, mine));
        for (long b = 0; b < n; ++b)
            CHECK(memcmp(&mine[b], &whole[global[b]], sizeof(double)) == 0,
                  "%s, %s: field %s at cell %ld: %.17g, serial %.17g", c->name, what, fields[f], global[b], mine[b],
                  whole[global[b]]);
    }
    for (size_t k = 0; k < sizeof scalars / sizeof scalars[0]; ++k) {
        if (!c->nz && strcmp(scalars[k], "momentum_z") == 0) continue;
        double a = 0, b = 0;
        OK(lpm_sim_get_real(serial, scalars[k], &a));
        OK(lpm_sim_get_real(part, scalars[k], &b));
        CHECK(memcmp(&a, &b, sizeof a) == 0, "%s, %s: scalar %s %.17g, serial %.17g", c->name, what, scalars[k], b,
              a);
    }
    double local_cells = 0;
    OK(lpm_sim_get_real(part, "ncells", &local_cells));
    CHECK(local_cells == (double)n, "ncells %g, box %ld", local_cells, n);
    size_t serial_size = 0, size = 0;
    OK(lpm_sim_save(serial, NULL, 0, &serial_size));
    OK(lpm_sim_save(part, NULL, 0, &size));
    unsigned char *serial_bytes = malloc(serial_size), *bytes = malloc(size > 0 ? size : 1);
    OK(lpm_sim_save(serial, serial_bytes, serial_size, &serial_size));
    OK(lpm_sim_save(part, bytes, size, &size));
    int part_rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &part_rank);
    if (size > 0)
        CHECK(size == serial_size && memcmp(bytes, serial_bytes, size) == 0,
              "%s, %s: the checkpoint differs from the serial one (%zu bytes, serial %zu)", c->name, what, size,
              serial_size);
    free(serial_bytes);
    free(bytes);
    free(whole);
    free(mine);
    free(global);
}

static void step_both(lpm_sim *serial, lpm_sim *part) {
    OK(lpm_sim_step(serial, 10)); /* a multi-step call, then single steps */
    OK(lpm_sim_step(part, 10));
    for (int s = 10; s < STEPS; ++s) {
        OK(lpm_sim_step(serial, 1));
        OK(lpm_sim_step(part, 1));
    }
}

/* This rank's box under tiling `kind` of `comm_ranks` ranks (0: balanced, NULL lo and hi). */
static int tiling(int kind, const scene_case *c, int me, int comm_ranks, long lo[3], long hi[3]) {
    const long n[3] = {c->nx, c->ny, c->nz ? c->nz : 1};
    const int last = c->nz ? 2 : 1;
    for (int a = 0; a < 3; ++a) {
        lo[a] = 0;
        hi[a] = n[a];
    }
    const long r = me, p = comm_ranks;
    switch (kind) {
        case 0: return 0;
        case 1: /* uneven slabs along x: r^2 */
            lo[0] = n[0] * r * r / (p * p);
            hi[0] = n[0] * (r + 1) * (r + 1) / (p * p);
            return 1;
        case 2: { /* slabs along the last axis, rank 1's empty */
            const long m = n[last] / 3;
            if (p == 1) return 1;
            if (r == 0) hi[last] = m;
            else if (r == 1) lo[last] = hi[last] = m;
            else {
                lo[last] = m + (n[last] - m) * (r - 2) / (p - 2);
                hi[last] = m + (n[last] - m) * (r - 1) / (p - 2);
            }
            if (p == 2 && r == 1) { /* two ranks: rank 1 takes the rest, rank 0 stays small */
                lo[last] = m;
                hi[last] = n[last];
            }
            return 1;
        }
        default: /* not a grid: rank 0 the first third along x, the others the rest cut along y */
            if (p == 1) return 1;
            if (r == 0) hi[0] = n[0] / 3;
            else {
                lo[0] = n[0] / 3;
                lo[1] = n[1] * (r - 1) / (p - 1);
                hi[1] = n[1] * r / (p - 1);
            }
            return 1;
    }
}

/* Every rank holds the same text. */
static void same_everywhere(const char *text, const char *what) {
    char mine[1024] = {0};
    snprintf(mine, sizeof mine, "%s", text);
    char *all = malloc(sizeof mine * (size_t)ranks);
    MPI_Allgather(mine, sizeof mine, MPI_CHAR, all, sizeof mine, MPI_CHAR, MPI_COMM_WORLD);
    for (int r = 0; r < ranks; ++r)
        CHECK(strcmp(all + sizeof mine * (size_t)r, mine) == 0, "%s: rank %d says '%s', this rank '%s'", what, r,
              all + sizeof mine * (size_t)r, mine);
    free(all);
}

static void test_every_case_on_every_tiling(void) {
    const char *only = getenv("LPM_TEST_SETTINGS"); /* debugging: one scene of the given settings */
    for (size_t k = 0; k < CASES; ++k) {
        scene_case custom = cases[k];
        if (only) {
            if (k > 0) break;
            custom.settings = only;
        }
        const scene_case *c = &custom;
        inputs in = inputs_of(c);
        lpm_sim *serial = build(c, &in, MPI_COMM_WORLD, NULL, NULL, 0);
        OK(lpm_sim_step(serial, STEPS));
        /* what the scene exercised, so that a reader sees it is not empty: cells at the packing
         * limit, the largest volume fraction, particles out */
        const long cells = cells_of(c);
        double *phi = malloc(sizeof(double) * cells), largest = 0, out = 0;
        OK(lpm_sim_get_field(serial, "volume_fraction", (size_t)cells, phi));
        long at_limit = 0;
        for (long cell = 0; cell < cells; ++cell) {
            largest = fmax(largest, phi[cell]);
            at_limit += phi[cell] >= 0.64 * (1 - 1e-9);
        }
        OK(lpm_sim_get_real(serial, "particles_out", &out));
        free(phi);
        for (int kind = 0; kind < 4; ++kind) {
            long lo[3], hi[3];
            const int given = tiling(kind, c, rank, ranks, lo, hi);
            lpm_sim *part = build(c, &in, MPI_COMM_WORLD, given ? lo : NULL, given ? hi : NULL, 1);
            lpm_sim *fresh = build(c, &in, MPI_COMM_WORLD, NULL, NULL, 0);
            char what[64];
            snprintf(what, sizeof what, "tiling %d, %d ranks", kind, ranks);
            step_both(fresh, part);
            compare(c, serial, part, what);
            lpm_sim_destroy(fresh);
            lpm_sim_destroy(part);
        }
        lpm_sim_destroy(serial);
        free_inputs(&in);
        if (rank == 0)
            printf("ok: %s (4 tilings, %d ranks; max phi %.3g, %ld cells at 0.64, %.4g particles out)\n", c->name,
                   ranks, largest, at_limit, out);
    }
}

/* A checkpoint written on every rank restarts on fewer ranks, on one, and in the serial library. */
static void test_checkpoints_across_rank_counts(void) {
    const scene_case *c = &cases[0];
    inputs in = inputs_of(c);
    lpm_sim *serial = build(c, &in, MPI_COMM_WORLD, NULL, NULL, 0);
    OK(lpm_sim_step(serial, 2 * STEPS));
    long lo[3], hi[3];
    tiling(3, c, rank, ranks, lo, hi);
    lpm_sim *part = build(c, &in, MPI_COMM_WORLD, lo, hi, 1);
    OK(lpm_sim_step(part, STEPS));
    char path[256];
    long id = rank == 0 ? (long)getpid() : 0;
    MPI_Bcast(&id, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    snprintf(path, sizeof path, "/tmp/lpm_test_mpi_%ld_%d.lpmc", id, ranks);
    OK(lpm_sim_save_file(part, path));
    lpm_sim_destroy(part);
    /* on ranks - 1 ranks (or all of them, alone) and on one, balanced tilings */
    const int counts[2] = {ranks > 1 ? ranks - 1 : 1, 1};
    for (int t = 0; t < 2; ++t) {
        MPI_Comm sub;
        MPI_Comm_split(MPI_COMM_WORLD, rank < counts[t] ? 0 : MPI_UNDEFINED, rank, &sub);
        if (sub != MPI_COMM_NULL) {
            lpm_sim *loaded = NULL;
            OK(lpm_sim_load_file_mpi(path, sub, NULL, NULL, &loaded));
            OK(lpm_sim_step(loaded, STEPS));
            char what[64];
            snprintf(what, sizeof what, "written on %d ranks, restarted on %d", ranks, counts[t]);
            compare(c, serial, loaded, what);
            lpm_sim_destroy(loaded);
            MPI_Comm_free(&sub);
        }
    }
    /* the serial library loads it too, and a serial checkpoint restarts on every rank */
    lpm_sim *alone = NULL;
    OK(lpm_sim_load_file(path, &alone));
    OK(lpm_sim_step(alone, STEPS));
    compare(c, serial, alone, "restarted in the serial library");
    size_t size = 0;
    lpm_sim *half = build(c, &in, MPI_COMM_WORLD, NULL, NULL, 0);
    OK(lpm_sim_step(half, STEPS));
    OK(lpm_sim_save(half, NULL, 0, &size));
    unsigned char *bytes = malloc(size);
    OK(lpm_sim_save(half, bytes, size, &size));
    lpm_sim *spread = NULL;
    OK(lpm_sim_load_mpi(rank == 0 ? bytes : NULL, rank == 0 ? size : 0, MPI_COMM_WORLD, NULL, NULL, &spread));
    OK(lpm_sim_step(spread, STEPS));
    compare(c, serial, spread, "a serial checkpoint restarted on every rank");
    lpm_sim_destroy(spread);
    lpm_sim_destroy(half);
    lpm_sim_destroy(alone);
    free(bytes);
    lpm_sim_destroy(serial);
    MPI_Barrier(MPI_COMM_WORLD);
    if (rank == 0) {
        remove(path);
        printf("ok: a checkpoint of %d ranks restarts on %d, on 1 and in the serial library\n", ranks, counts[0]);
    }
    free_inputs(&in);
}

/* The status and message of a failed call: the same on every rank, and the serial library's. */
static void failed_alike(lpm_status status, lpm_status expected, const char *serial_message, const char *what) {
    CHECK(status == expected, "%s: %s (expected %s): %s", what, lpm_status_name(status), lpm_status_name(expected),
          lpm_last_error());
    same_everywhere(lpm_last_error(), what);
    if (serial_message) {
        /* the serial call names lpm_sim_step as the distributed one does */
        CHECK(strcmp(serial_message, lpm_last_error()) == 0, "%s: '%s', serial '%s'", what, lpm_last_error(),
              serial_message);
    }
}

/* A fluid velocity set on the last rank's box only makes a step fail there: every rank fails
 * with the serial library's status and message, and nothing changed anywhere. */
static void failing_step(const scene_case *c, double speed, lpm_status expected, const char *what) {
    inputs in = inputs_of(c);
    long lo[3], hi[3];
    tiling(1, c, rank, ranks, lo, hi);
    lpm_sim *part = build(c, &in, MPI_COMM_WORLD, lo, hi, 1);
    lpm_sim *serial = build(c, &in, MPI_COMM_WORLD, NULL, NULL, 0);
    step_both(serial, part);
    long last_lo[3], last_hi[3];
    tiling(1, c, ranks - 1, ranks, last_lo, last_hi);
    const long cells = cells_of(c);
    for (long cell = 0; cell < cells; ++cell) {
        const long i = cell % c->nx;
        if (i >= last_lo[0] && i < last_hi[0]) in.u[0][cell] = speed;
    }
    long n = 0;
    long *global = box_cells(c, part, &n);
    double *mine = malloc(sizeof(double) * (n > 0 ? n : 1) * 3);
    for (long b = 0; b < n; ++b)
        for (int a = 0; a < 3; ++a) mine[a * n + b] = in.u[a][global[b]];
    OK(lpm_sim_set_fluid_velocity(serial, (size_t)cells, in.u[0], in.u[1], c->nz ? in.u[2] : NULL));
    OK(lpm_sim_set_fluid_velocity(part, (size_t)n, mine, mine + n, c->nz ? mine + 2 * n : NULL));
    CHECK(lpm_sim_step(serial, 3) == expected, "%s: the serial step gives %s", what, lpm_last_error());
    char serial_message[1024];
    snprintf(serial_message, sizeof serial_message, "%s", lpm_last_error());
    failed_alike(lpm_sim_step(part, 3), expected, serial_message, what);
    compare(c, serial, part, what); /* both as before the call (and the fluid velocity as set) */
    free(mine);
    free(global);
    lpm_sim_destroy(part);
    lpm_sim_destroy(serial);
    free_inputs(&in);
    if (rank == 0) printf("ok: %s fails alike on %d ranks\n", what, ranks);
}

static void test_collective_failures(void) {
    failing_step(&cases[3], 1e300, LPM_ERROR_NUMERICAL, "an overflow in one box");
    static const scene_case unstable = {"2-D euler with Schiller-Naumann", 29, 21, 0,
                                        "drag=schiller-naumann;integrator=euler;gravity=on;boundary.ylo=wall", 0, 0, 0};
    failing_step(&unstable, 1e6, LPM_ERROR_UNSTABLE, "an unstable euler step in one box");

    const scene_case *c = &cases[0];
    lpm_scene *scene = scene_of(c);
    long lo[3], hi[3];
    lpm_sim *sim = NULL;
    /* a gap, then an overlap: refused on every rank alike */
    tiling(1, c, rank, ranks, lo, hi);
    if (rank == ranks - 1) hi[0] -= 1;
    failed_alike(lpm_sim_create_mpi(scene, MPI_COMM_WORLD, lo, hi, &sim), LPM_ERROR_INVALID_VALUE, NULL,
                 "a tiling with a gap");
    CHECK(sim == NULL, "a refused create set sim");
    if (ranks > 1) {
        tiling(1, c, rank, ranks, lo, hi);
        if (rank == ranks - 1) lo[0] -= 1;
        failed_alike(lpm_sim_create_mpi(scene, MPI_COMM_WORLD, lo, hi, &sim), LPM_ERROR_INVALID_VALUE, NULL,
                     "a tiling with an overlap");
        /* a box on some ranks, none on others */
        tiling(1, c, rank, ranks, lo, hi);
        failed_alike(lpm_sim_create_mpi(scene, MPI_COMM_WORLD, rank == 0 ? NULL : lo, rank == 0 ? NULL : hi, &sim),
                     LPM_ERROR_NULL_ARGUMENT, NULL, "lo and hi on some ranks only");
    }
    /* particles with a NULL array on the last rank only: refused everywhere, nothing added */
    OK(lpm_sim_create_mpi(scene, MPI_COMM_WORLD, NULL, NULL, &sim));
    double x[1] = {0.5}, y[1] = {0.5}, v[1] = {0};
    failed_alike(lpm_sim_add_particles(sim, 1, x, rank == ranks - 1 ? NULL : y, NULL, v, v, NULL),
                 LPM_ERROR_NULL_ARGUMENT, NULL, "particles with a NULL array on one rank");
    double added = -1;
    OK(lpm_sim_get_real(sim, "particles_added", &added));
    CHECK(added == 0, "a refused addition added %g particles", added);
    /* a solid mask of the wrong length on one rank: refused everywhere */
    double box_cells_now = 0;
    OK(lpm_sim_get_real(sim, "ncells", &box_cells_now));
    const size_t own = (size_t)box_cells_now;
    double *solid = calloc(own + 1, sizeof(double));
    failed_alike(lpm_sim_set_field(sim, "solid", rank == ranks - 1 ? own + 1 : own, solid), LPM_ERROR_SIZE_MISMATCH,
                 NULL, "a solid mask of the wrong length on one rank");
    free(solid);
    /* an allocation that fails on the last rank only (its address space capped): the addition
     * fails on every rank with the same status, and nothing was added anywhere */
    if (!getenv("LPM_TEST_NO_RLIMIT")) {
        enum { MANY = 2000000 };
        double *xs = NULL, *ys = NULL, *vs = NULL;
        if (rank == 0) {
            xs = malloc(sizeof(double) * MANY);
            ys = malloc(sizeof(double) * MANY);
            vs = calloc(MANY, sizeof(double));
            CHECK(xs && ys && vs, "no memory for the test's own particles");
            for (int p = 0; p < MANY; ++p) {
                xs[p] = 0.05 + 1.3 * (p % 1000) / 1000.0;
                ys[p] = 0.05 + 0.9 * (p / 1000 % 1000) / 1000.0;
            }
        }
        struct rlimit before;
        getrlimit(RLIMIT_AS, &before);
        if (rank == ranks - 1) { /* room for 32 MB more, less than the gathered 80 MB */
            long pages = 0;
            FILE *statm = fopen("/proc/self/statm", "r");
            CHECK(statm && fscanf(statm, "%ld", &pages) == 1, "cannot read /proc/self/statm");
            fclose(statm);
            struct rlimit capped = before;
            capped.rlim_cur = (rlim_t)pages * (rlim_t)sysconf(_SC_PAGESIZE) + ((rlim_t)32 << 20);
            CHECK(setrlimit(RLIMIT_AS, &capped) == 0, "cannot cap the address space");
        }
        const size_t mine = rank == 0 ? MANY : 0;
        failed_alike(lpm_sim_add_particles(sim, mine, xs, ys, NULL, vs, vs, NULL), LPM_ERROR_OUT_OF_MEMORY, NULL,
                     "an allocation failing on one rank");
        if (rank == ranks - 1) CHECK(setrlimit(RLIMIT_AS, &before) == 0, "cannot lift the cap");
        added = -1;
        OK(lpm_sim_get_real(sim, "particles_added", &added));
        CHECK(added == 0, "a failed addition added %g particles", added);
        free(xs);
        free(ys);
        free(vs);
    }
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
    if (rank == 0) printf("ok: refused tilings and arguments, and an allocation failure, fail alike on %d ranks\n", ranks);
}

/* memory.limit (docs/memory.md): a step that could need more than the last rank's limit (the
 * others' are high) is refused on every rank alike, with the state as it was; memory_bound is
 * read collectively. */
/* The wide-diffusion scene of tests/test_memory.c on every rank, under `limit` bytes here. */
static lpm_sim *wide_diffusion(double limit, lpm_scene **scene_out) {
    const double dx = 0.01, dt = 0.01;
    lpm_scene *scene = NULL;
    OK(lpm_scene_create(&scene));
    const char *texts[][2] = {{"boundary.xlo", "open"}, {"boundary.xhi", "open"}, {"boundary.ylo", "open"},
                              {"boundary.yhi", "open"}, {"diffusion", "on"}};
    for (size_t t = 0; t < sizeof texts / sizeof texts[0]; ++t) OK(lpm_scene_set(scene, texts[t][0], texts[t][1]));
    const char *names[] = {"lattice.nx", "lattice.ny", "lattice.dx", "lattice.dy", "time.dt", "particle.diameter",
                           "particle.density", "diffusion.coefficient", "memory.limit"};
    /* D_B dt / dx^2 = 10: 47 cells an axis; after one step every cell is occupied */
    const double values[] = {24, 24, dx, dx, dt, 0.004, 2630, 10 * dx * dx / dt, limit};
    for (size_t n = 0; n < sizeof names / sizeof names[0]; ++n) OK(lpm_scene_set_real(scene, names[n], values[n]));
    lpm_sim *sim = NULL;
    OK(lpm_sim_create_mpi(scene, MPI_COMM_WORLD, NULL, NULL, &sim));
    *scene_out = scene;
    return sim;
}

/* Rank 0 adds one particle at rest at the centre of each of the first `cells` cells. */
static void add_to_cells(lpm_sim *sim, size_t cells) {
    double x[24 * 24], y[24 * 24], v[24 * 24] = {0};
    for (size_t c = 0; c < cells; ++c) {
        x[c] = 0.01 * ((double)(c % 24) + 0.5);
        y[c] = 0.01 * ((double)(c / 24) + 0.5);
    }
    OK(lpm_sim_add_particles(sim, rank == 0 ? cells : 0, x, y, NULL, v, v, NULL));
}

/* One rank's limit between its bounds with one and with every cell occupied: the step after the
 * one that spreads a single particle over the lattice is refused on every rank alike. */
static void test_memory_refusal(void) {
    const double mib = 1024.0 * 1024.0;
    lpm_scene *scene = NULL;
    lpm_sim *sim = wide_diffusion(4096 * mib, &scene);
    double one = 0, full = 0, steps = -1;
    add_to_cells(sim, 1);
    OK(lpm_sim_get_real(sim, "memory_bound", &one));
    add_to_cells(sim, 24 * 24);
    OK(lpm_sim_get_real(sim, "memory_bound", &full));
    CHECK(one > 0 && one < full, "memory_bound %g with one cell, %g with all", one, full);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);

    sim = wide_diffusion(rank == ranks - 1 ? floor(0.5 * (one + full)) : 4096 * mib, &scene);
    add_to_cells(sim, 1);
    failed_alike(lpm_sim_step(sim, 3), LPM_ERROR_OUT_OF_MEMORY, NULL, "a step over the last rank's memory.limit");
    CHECK(strstr(lpm_last_error(), "memory.limit") != NULL, "message '%s' does not name memory.limit", lpm_last_error());
    OK(lpm_sim_get_real(sim, "steps", &steps));
    CHECK(steps == 0, "a refused call took %g steps", steps);
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
    if (rank == 0) printf("ok: a step over one rank's memory.limit is refused on all %d ranks\n", ranks);
}

int main(int argc, char **argv) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    test_every_case_on_every_tiling();
    test_checkpoints_across_rank_counts();
    test_collective_failures();
    test_memory_refusal();
    MPI_Finalize();
    return 0;
}
