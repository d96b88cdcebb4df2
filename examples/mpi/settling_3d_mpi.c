/* A C MPI host in 3-D (liblpm_mpi, docs/mpi.md): particles settling through a steady 3-D
 * Taylor-Green flow in a box periodic in x and y, with a wall below and the top open. The ranks
 * ask for the balanced tiling (lo = hi = NULL) and read their boxes back with lpm_sim_get_box;
 * rank 0 prints every rank's box. Each rank hands the library the flow on its own box (x fastest
 * within the box) and adds its share of the cloud (particle p on rank p mod N: any rank may add
 * any particle). Every 10 steps rank 0 prints the global totals (lpm_sim_get_real, collective);
 * at the end rank 0 runs the same scene in the serial library (the particles in rank order, as
 * the distributed call concatenates them) and checks that every total is bit-identical. Exit
 * status 1 on every rank when one differs.
 *
 *   mpirun -np N settling_3d_mpi */
#include <lpm/lpm_mpi.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(call)                                                                                \
    do {                                                                                           \
        lpm_status status_ = (call);                                                               \
        if (status_ != LPM_OK) {                                                                   \
            fprintf(stderr, "settling_3d_mpi: %s: %s (%s)\n", #call, lpm_status_name(status_),   \
                    lpm_last_error());                                                             \
            MPI_Abort(MPI_COMM_WORLD, 1); /* the other ranks may wait in a collective call */      \
        }                                                                                          \
    } while (0)

/* A cube of side 1 m, 12 cells a side; one period of the flow across it. */
enum { N = 12, PARTICLES = 2000, STEPS = 30, TOTALS = 8 };
static const double SIDE = 1.0, DT = 0.05, AMPLITUDE = 0.05, WAVENUMBER = 6.283185307179586; /* 2 pi / SIDE */
static const char *const TOTAL_NAMES[TOTALS] = {"time",       "particles",  "particles_out", "kinetic_energy",
                                                "momentum_x", "momentum_y", "momentum_z",    "drag_work_total"};

static double frac(double a) { return a - floor(a); }

static lpm_scene *make_scene(void) {
    const double h = SIDE / N;
    lpm_scene *scene = NULL;
    CHECK(lpm_scene_create(&scene));
    CHECK(lpm_scene_set_real(scene, "lattice.nx", N));
    CHECK(lpm_scene_set_real(scene, "lattice.ny", N));
    CHECK(lpm_scene_set_real(scene, "lattice.nz", N));
    CHECK(lpm_scene_set_real(scene, "lattice.dx", h));
    CHECK(lpm_scene_set_real(scene, "lattice.dy", h));
    CHECK(lpm_scene_set_real(scene, "lattice.dz", h));
    CHECK(lpm_scene_set_real(scene, "time.dt", DT));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", 5e-4));
    CHECK(lpm_scene_set_real(scene, "particle.density", 2500));
    CHECK(lpm_scene_set(scene, "drag", "schiller-naumann"));
    CHECK(lpm_scene_set(scene, "gravity", "on"));
    CHECK(lpm_scene_set(scene, "collisions", "on"));
    CHECK(lpm_scene_set(scene, "boundary.xlo", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.xhi", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.ylo", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.yhi", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.zlo", "wall"));
    CHECK(lpm_scene_set(scene, "boundary.zhi", "open"));
    CHECK(lpm_scene_set_real(scene, "boundary.restitution", 0.2));
    return scene;
}

/* The Taylor-Green flow u = A (sin kx cos ky cos kz, cos kx sin ky cos kz, -2 cos kx cos ky sin kz)
 * (divergence-free) at the centres of cells lo <= (i, j, k) < hi, x fastest. */
static void taylor_green(const long lo[3], const long hi[3], double *ux, double *uy, double *uz) {
    const double h = SIDE / N;
    size_t cell = 0;
    for (long k = lo[2]; k < hi[2]; ++k)
        for (long j = lo[1]; j < hi[1]; ++j)
            for (long i = lo[0]; i < hi[0]; ++i, ++cell) {
                const double x = WAVENUMBER * ((double)i + 0.5) * h, y = WAVENUMBER * ((double)j + 0.5) * h,
                             z = WAVENUMBER * ((double)k + 0.5) * h;
                ux[cell] = AMPLITUDE * sin(x) * cos(y) * cos(z);
                uy[cell] = AMPLITUDE * cos(x) * sin(y) * cos(z);
                uz[cell] = -2 * AMPLITUDE * cos(x) * cos(y) * sin(z);
            }
}

/* Particle p of the cloud (at rest in the upper half of the box). */
static void particle(int p, double *x, double *y, double *z) {
    *x = SIDE * frac(p * 0.6180339887498949);
    *y = SIDE * frac(p * 0.7548776662466927);
    *z = SIDE * (0.5 + 0.45 * frac(p * 0.5698402909980532));
}

/* The particles of ranks `first` to `last`, in rank order (rank r's: p mod ranks = r); the
 * arrays hold PARTICLES. Returns how many. */
static size_t cloud(int first, int last, int ranks, double *x, double *y, double *z) {
    size_t n = 0;
    for (int r = first; r <= last; ++r)
        for (int p = r; p < PARTICLES; p += ranks, ++n) particle(p, &x[n], &y[n], &z[n]);
    return n;
}

/* Steps a simulation of box lo..hi (the whole lattice for the serial one) with its flow. */
static void run(lpm_sim *sim, int rank, int report) {
    long lo[3], hi[3];
    CHECK(lpm_sim_get_box(sim, lo, hi));
    const size_t cells = (size_t)((hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]));
    double *u = malloc(3 * (cells ? cells : 1) * sizeof *u);
    if (!u) MPI_Abort(MPI_COMM_WORLD, 1);
    taylor_green(lo, hi, u, u + cells, u + 2 * cells);
    for (int step = 1; step <= STEPS; ++step) {
        CHECK(lpm_sim_set_fluid_velocity(sim, cells, u, u + cells, u + 2 * cells)); /* local: my box */
        CHECK(lpm_sim_step(sim, 1));                                                  /* collective */
        if (report && step % 10 == 0) {
            double t, particles, out, energy, momentum;
            CHECK(lpm_sim_get_real(sim, "time", &t)); /* collective: global totals */
            CHECK(lpm_sim_get_real(sim, "particles", &particles));
            CHECK(lpm_sim_get_real(sim, "particles_out", &out));
            CHECK(lpm_sim_get_real(sim, "kinetic_energy", &energy));
            CHECK(lpm_sim_get_real(sim, "momentum_z", &momentum));
            if (rank == 0)
                printf("t = %.2f s: %.1f particles in the box, %.1f out, kinetic energy %.6e J, momentum_z %.6e\n", t,
                       particles, out, energy, momentum);
        }
    }
    free(u);
}

int main(int argc, char **argv) {
    MPI_Init(&argc, &argv);
    int rank, ranks;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    lpm_scene *scene = make_scene();

    lpm_sim *sim = NULL;
    CHECK(lpm_sim_create_mpi(scene, MPI_COMM_WORLD, NULL, NULL, &sim)); /* the balanced tiling */
    long box[6];
    CHECK(lpm_sim_get_box(sim, box, box + 3));
    long *boxes = rank == 0 ? malloc((size_t)ranks * sizeof box) : NULL;
    MPI_Gather(box, 6, MPI_LONG, boxes, 6, MPI_LONG, 0, MPI_COMM_WORLD);
    if (rank == 0) {
        printf("settling_3d_mpi: %d ranks, the balanced tiling of the %d^3 lattice:\n", ranks, N);
        for (int r = 0; r < ranks; ++r) {
            const long *b = boxes + 6 * r;
            printf("  rank %d: cells [%ld, %ld) x [%ld, %ld) x [%ld, %ld)\n", r, b[0], b[3], b[1], b[4], b[2], b[5]);
        }
        free(boxes);
    }

    static double x[PARTICLES], y[PARTICLES], z[PARTICLES], v[PARTICLES];
    const size_t mine = cloud(rank, rank, ranks, x, y, z);
    CHECK(lpm_sim_add_particles(sim, mine, x, y, z, v, v, v)); /* collective */
    run(sim, rank, 1);
    double totals[TOTALS];
    for (int t = 0; t < TOTALS; ++t) CHECK(lpm_sim_get_real(sim, TOTAL_NAMES[t], &totals[t]));
    lpm_sim_destroy(sim); /* collective, before MPI_Finalize */

    /* the serial library on rank 0: the same totals, to the bit */
    int differ = 0;
    if (rank == 0) {
        lpm_sim *serial = NULL;
        CHECK(lpm_sim_create(scene, &serial));
        const size_t all = cloud(0, ranks - 1, ranks, x, y, z);
        CHECK(lpm_sim_add_particles(serial, all, x, y, z, v, v, v));
        run(serial, rank, 0);
        for (int t = 0; t < TOTALS; ++t) {
            double expected;
            CHECK(lpm_sim_get_real(serial, TOTAL_NAMES[t], &expected));
            if (memcmp(&expected, &totals[t], sizeof expected) != 0) {
                printf("settling_3d_mpi: %s = %.17g differs from the serial run's %.17g\n", TOTAL_NAMES[t], totals[t],
                       expected);
                differ = 1;
            }
        }
        lpm_sim_destroy(serial);
        if (!differ) printf("settling_3d_mpi: the %d totals are bit-identical to the serial run\n", TOTALS);
    }
    MPI_Bcast(&differ, 1, MPI_INT, 0, MPI_COMM_WORLD);
    lpm_scene_destroy(scene);
    MPI_Finalize();
    return differ;
}
