/* The scaling study behind docs/scaling.md: liblpm_mpi on 1 and 2 ranks, what each rank sends per
 * step, and a performance model calibrated by those measurements.
 *
 *   mpirun -np 2 mpi_scaling [--size-2d N] [--size-3d N] [--steps S] [--docs FILE] [--smoke]
 *
 * Scenes: an N^2 (N^3) lattice, every side periodic, every cell occupied by two parcels, Stokes
 * drag, gravity along the last axis, collisions (kinetic model) and conservative dispersion, one
 * thread per rank. Strong scaling: the N^D lattice on 1 rank and on 2 ranks (slabs cut across the
 * last axis). Weak scaling: N^D cells per rank, the lattice doubled along one axis and cut across
 * it, for each axis. Each 2-rank run is interleaved step by step with a 1-rank run of the N^D
 * lattice made at the same time (rank 0 alone on MPI_COMM_SELF while rank 1 sleeps), so both see
 * the same physics at the same step and the machine's drifts alike; times are medians over the
 * timed steps, ratios medians of the per-step ratios. The weak tilings are run once more with rank 1's
 * half empty (across x and across the last axis): rank 0's compute then is that of a cut box without a
 * second busy rank on the memory bus, which the model takes for every box of a grid decomposition.
 *
 * What crosses ranks is counted without touching the library: this executable defines the MPI
 * functions liblpm_mpi calls (MPI_Issend, MPI_Allreduce, MPI_Allgather, ...) and forwards them to
 * the profiling interface (PMPI_*), counting calls and bytes per kind and the time spent inside
 * them ("communication and waiting"; the rest of the step is compute). The harness itself calls
 * PMPI_* directly, so only the library's traffic is counted.
 *
 * The model (docs/scaling.md explains it): T_step = cells t_cell + messages alpha + bytes/beta +
 * the collectives (ceil(log2 P) stages of alpha each, plus their bytes), with t_cell, the bytes per
 * boundary cell and the collectives' calls and sizes taken from the measurements, and alpha, beta
 * stated assumptions for a cluster interconnect.
 *
 * --docs FILE writes the whole doc (needs 2 ranks); without it the report goes to stdout.
 * --smoke: tiny lattices, two timed steps, to stdout (ctest mpi_scaling_smoke). Under -np 1 only
 * the 1-rank runs are made. */
#include "options.h"
#include "timing.h"

#include <lpm/lpm_mpi.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define CHECK(call)                                                                                \
    do {                                                                                           \
        lpm_status s_ = (call);                                                                    \
        if (s_ != LPM_OK) {                                                                        \
            fprintf(stderr, "mpi_scaling: %s: %s\n", #call, lpm_last_error());                     \
            PMPI_Abort(MPI_COMM_WORLD, 1);                                                         \
        }                                                                                          \
    } while (0)

/* ---- the interposed MPI functions ------------------------------------------------------------ */

enum { K_SEND, K_ALLREDUCE, K_ALLGATHER, K_ALLGATHERV, K_IBARRIER, K_BCAST, K_GATHER, K_OTHER, K_POLL, KINDS };
static const char *kind_names[KINDS] = {
    "point-to-point sends (`MPI_Issend`, `MPI_Isend`, `MPI_Send`)",
    "`MPI_Allreduce`",
    "`MPI_Allgather`",
    "`MPI_Allgatherv`",
    "`MPI_Ibarrier`",
    "`MPI_Bcast`",
    "`MPI_Gather`, `MPI_Gatherv`",
    "other collectives (`MPI_Reduce`, `MPI_Barrier`, `MPI_Alltoall(v)`)",
    "receives and polls (`MPI_Recv`, `MPI_Irecv`, `MPI_Iprobe`, `MPI_Probe`, `MPI_Test(all)`, `MPI_Wait(all)`; bytes received)"};

typedef struct {
    double calls, bytes, seconds;
} tally;
static tally tallies[KINDS];
static int counting; /* only while the library steps a simulation being measured */

static double type_bytes(MPI_Datatype type, long count) {
    int size = 0;
    PMPI_Type_size(type, &size);
    return (double)size * (double)count;
}
static void count(int kind, double bytes, double t0) {
    if (!counting) return;
    tallies[kind].calls += 1;
    tallies[kind].bytes += bytes;
    tallies[kind].seconds += now() - t0;
}

int MPI_Issend(const void *buf, int n, MPI_Datatype type, int dest, int tag, MPI_Comm comm, MPI_Request *request) {
    const double t0 = now();
    const int r = PMPI_Issend(buf, n, type, dest, tag, comm, request);
    count(K_SEND, type_bytes(type, n), t0);
    return r;
}
int MPI_Isend(const void *buf, int n, MPI_Datatype type, int dest, int tag, MPI_Comm comm, MPI_Request *request) {
    const double t0 = now();
    const int r = PMPI_Isend(buf, n, type, dest, tag, comm, request);
    count(K_SEND, type_bytes(type, n), t0);
    return r;
}
int MPI_Send(const void *buf, int n, MPI_Datatype type, int dest, int tag, MPI_Comm comm) {
    const double t0 = now();
    const int r = PMPI_Send(buf, n, type, dest, tag, comm);
    count(K_SEND, type_bytes(type, n), t0);
    return r;
}
int MPI_Recv(void *buf, int n, MPI_Datatype type, int source, int tag, MPI_Comm comm, MPI_Status *status) {
    const double t0 = now();
    const int r = PMPI_Recv(buf, n, type, source, tag, comm, status);
    count(K_POLL, type_bytes(type, n), t0);
    return r;
}
int MPI_Irecv(void *buf, int n, MPI_Datatype type, int source, int tag, MPI_Comm comm, MPI_Request *request) {
    const double t0 = now();
    const int r = PMPI_Irecv(buf, n, type, source, tag, comm, request);
    count(K_POLL, type_bytes(type, n), t0);
    return r;
}
int MPI_Iprobe(int source, int tag, MPI_Comm comm, int *flag, MPI_Status *status) {
    const double t0 = now();
    const int r = PMPI_Iprobe(source, tag, comm, flag, status);
    count(K_POLL, 0, t0);
    return r;
}
int MPI_Probe(int source, int tag, MPI_Comm comm, MPI_Status *status) {
    const double t0 = now();
    const int r = PMPI_Probe(source, tag, comm, status);
    count(K_POLL, 0, t0);
    return r;
}
int MPI_Test(MPI_Request *request, int *flag, MPI_Status *status) {
    const double t0 = now();
    const int r = PMPI_Test(request, flag, status);
    count(K_POLL, 0, t0);
    return r;
}
int MPI_Testall(int n, MPI_Request requests[], int *flag, MPI_Status statuses[]) {
    const double t0 = now();
    const int r = PMPI_Testall(n, requests, flag, statuses);
    count(K_POLL, 0, t0);
    return r;
}
int MPI_Wait(MPI_Request *request, MPI_Status *status) {
    const double t0 = now();
    const int r = PMPI_Wait(request, status);
    count(K_POLL, 0, t0);
    return r;
}
int MPI_Waitall(int n, MPI_Request requests[], MPI_Status statuses[]) {
    const double t0 = now();
    const int r = PMPI_Waitall(n, requests, statuses);
    count(K_POLL, 0, t0);
    return r;
}
int MPI_Ibarrier(MPI_Comm comm, MPI_Request *request) {
    const double t0 = now();
    const int r = PMPI_Ibarrier(comm, request);
    count(K_IBARRIER, 0, t0);
    return r;
}
int MPI_Barrier(MPI_Comm comm) {
    const double t0 = now();
    const int r = PMPI_Barrier(comm);
    count(K_OTHER, 0, t0);
    return r;
}
int MPI_Allreduce(const void *send, void *recv, int n, MPI_Datatype type, MPI_Op op, MPI_Comm comm) {
    const double t0 = now();
    const int r = PMPI_Allreduce(send, recv, n, type, op, comm);
    count(K_ALLREDUCE, type_bytes(type, n), t0);
    return r;
}
int MPI_Reduce(const void *send, void *recv, int n, MPI_Datatype type, MPI_Op op, int root, MPI_Comm comm) {
    const double t0 = now();
    const int r = PMPI_Reduce(send, recv, n, type, op, root, comm);
    count(K_OTHER, type_bytes(type, n), t0);
    return r;
}
int MPI_Allgather(const void *send, int n, MPI_Datatype type, void *recv, int rn, MPI_Datatype rtype, MPI_Comm comm) {
    const double t0 = now();
    const int r = PMPI_Allgather(send, n, type, recv, rn, rtype, comm);
    count(K_ALLGATHER, send == MPI_IN_PLACE ? type_bytes(rtype, rn) : type_bytes(type, n), t0);
    return r;
}
int MPI_Allgatherv(const void *send, int n, MPI_Datatype type, void *recv, const int rn[], const int displs[],
                   MPI_Datatype rtype, MPI_Comm comm) {
    const double t0 = now();
    int rank = 0;
    PMPI_Comm_rank(comm, &rank);
    const int r = PMPI_Allgatherv(send, n, type, recv, rn, displs, rtype, comm);
    count(K_ALLGATHERV, send == MPI_IN_PLACE ? type_bytes(rtype, rn[rank]) : type_bytes(type, n), t0);
    return r;
}
int MPI_Gather(const void *send, int n, MPI_Datatype type, void *recv, int rn, MPI_Datatype rtype, int root,
               MPI_Comm comm) {
    const double t0 = now();
    const int r = PMPI_Gather(send, n, type, recv, rn, rtype, root, comm);
    count(K_GATHER, type_bytes(type, n), t0);
    return r;
}
int MPI_Gatherv(const void *send, int n, MPI_Datatype type, void *recv, const int rn[], const int displs[],
                MPI_Datatype rtype, int root, MPI_Comm comm) {
    const double t0 = now();
    const int r = PMPI_Gatherv(send, n, type, recv, rn, displs, rtype, root, comm);
    count(K_GATHER, type_bytes(type, n), t0);
    return r;
}
int MPI_Bcast(void *buf, int n, MPI_Datatype type, int root, MPI_Comm comm) {
    const double t0 = now();
    const int r = PMPI_Bcast(buf, n, type, root, comm);
    count(K_BCAST, type_bytes(type, n), t0);
    return r;
}
int MPI_Alltoall(const void *send, int n, MPI_Datatype type, void *recv, int rn, MPI_Datatype rtype, MPI_Comm comm) {
    const double t0 = now();
    int size = 1;
    PMPI_Comm_size(comm, &size);
    const int r = PMPI_Alltoall(send, n, type, recv, rn, rtype, comm);
    count(K_OTHER, type_bytes(type, (long)n * size), t0);
    return r;
}
int MPI_Alltoallv(const void *send, const int n[], const int sdispls[], MPI_Datatype type, void *recv,
                  const int rn[], const int rdispls[], MPI_Datatype rtype, MPI_Comm comm) {
    const double t0 = now();
    int size = 1;
    PMPI_Comm_size(comm, &size);
    long total = 0;
    for (int i = 0; i < size; ++i) total += n[i];
    const int r = PMPI_Alltoallv(send, n, sdispls, type, recv, rn, rdispls, rtype, comm);
    count(K_OTHER, type_bytes(type, total), t0);
    return r;
}

/* ---- scenes ---------------------------------------------------------------------------------- */

static int world_rank, world_size;

static uint64_t mix(uint64_t z) { /* splitmix64's finaliser */
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
static double uniform(uint64_t key) { return (double)(mix(key) >> 11) * 0x1.0p-53; }

/* The scene of a lattice[0] x lattice[1] (x lattice[2]) lattice, all sides periodic. */
static lpm_scene *make_scene(int dim, const long lattice[3]) {
    lpm_scene *scene = NULL;
    CHECK(lpm_scene_create(&scene));
    const char *n[3] = {"lattice.nx", "lattice.ny", "lattice.nz"}, *d[3] = {"lattice.dx", "lattice.dy", "lattice.dz"};
    const char *lo[3] = {"boundary.xlo", "boundary.ylo", "boundary.zlo"};
    const char *hi[3] = {"boundary.xhi", "boundary.yhi", "boundary.zhi"};
    for (int a = 0; a < dim; ++a) {
        CHECK(lpm_scene_set_real(scene, n[a], (double)lattice[a]));
        CHECK(lpm_scene_set_real(scene, d[a], 0.01));
        CHECK(lpm_scene_set(scene, lo[a], "periodic"));
        CHECK(lpm_scene_set(scene, hi[a], "periodic"));
    }
    CHECK(lpm_scene_set_real(scene, "time.dt", 0.01));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", 1e-3));
    CHECK(lpm_scene_set_real(scene, "particle.density", 2500));
    CHECK(lpm_scene_set_real(scene, "threads", 1));
    /* no memory.limit: the automatic one is half the machine's memory over the ranks, and the
     * bound counts every piece of a step as filed (docs/memory.md), so the 2000 x 1000 box of a
     * 2-rank weak run bounds at 5.9 GiB against 5.9 GiB while its step uses about 1 GiB */
    CHECK(lpm_scene_set_real(scene, "memory.limit", 1e15));
    CHECK(lpm_scene_set(scene, "drag", "stokes"));
    CHECK(lpm_scene_set(scene, "gravity", "on"));
    CHECK(lpm_scene_set_real(scene, dim == 3 ? "gravity.z" : "gravity.y", -0.5));
    CHECK(lpm_scene_set(scene, "collisions", "on"));
    CHECK(lpm_scene_set(scene, "collision.model", "kinetic"));
    CHECK(lpm_scene_set(scene, "dispersion", "conservative"));
    return scene;
}

/* This rank's part of the lattice on `comm` (box lo..hi), every cell holding two parcels whose
 * places in the cell and velocities depend on the cell's position modulo `period` (so a lattice
 * doubled along an axis holds two copies of the N^D one): 0.2-0.4 cells a step along x, up to
 * +-0.2 along the others, so pieces cross every face in every step. */
static lpm_sim *make_sim(int dim, const long lattice[3], MPI_Comm comm, const long lo[3], const long hi[3], long period,
                         int empty) {
    lpm_scene *scene = make_scene(dim, lattice);
    lpm_sim *sim = NULL;
    CHECK(lpm_sim_create_mpi(scene, comm, lo, hi, &sim));
    lpm_scene_destroy(scene);
    long box_lo[3], box_hi[3];
    CHECK(lpm_sim_get_box(sim, box_lo, box_hi));
    const size_t cells = empty ? 0 : (size_t)(box_hi[0] - box_lo[0]) * (size_t)(box_hi[1] - box_lo[1]) * (size_t)(box_hi[2] - box_lo[2]);
    const size_t count = 2 * cells;
    double *v[7];
    for (int k = 0; k < 7; ++k)
        if (!(v[k] = malloc((count ? count : 1) * sizeof(double)))) PMPI_Abort(MPI_COMM_WORLD, 1);
    double *x = v[0], *y = v[1], *z = v[2], *vx = v[3], *vy = v[4], *vz = v[5], *w = v[6];
    size_t at = 0;
    for (long k = box_lo[2]; k < (empty ? box_lo[2] : box_hi[2]); ++k)
        for (long j = box_lo[1]; j < box_hi[1]; ++j)
            for (long i = box_lo[0]; i < box_hi[0]; ++i) {
                const uint64_t key = (uint64_t)((k % period) * period + j % period) * (uint64_t)period + (uint64_t)(i % period);
                for (int p = 0; p < 2; ++p) {
                    const uint64_t kp = 16 * key + 8 * (uint64_t)p;
                    x[at] = ((double)i + uniform(kp + 3)) * 0.01;
                    y[at] = ((double)j + uniform(kp + 4)) * 0.01;
                    z[at] = ((double)k + uniform(kp + 5)) * 0.01;
                    vx[at] = 0.2 + 0.2 * uniform(kp);
                    vy[at] = 0.2 * (uniform(kp + 1) - 0.5) * 2;
                    vz[at] = 0.2 * (uniform(kp + 2) - 0.5) * 2;
                    w[at] = 3.0;
                    ++at;
                }
            }
    if (dim == 3) CHECK(lpm_sim_add_parcels(sim, at, x, y, z, vx, vy, vz, w));
    else CHECK(lpm_sim_add_parcels(sim, at, x, y, NULL, vx, vy, NULL, w));
    for (int k = 0; k < 7; ++k) free(v[k]);
    return sim;
}

/* ---- one step, measured ---------------------------------------------------------------------- */

typedef struct {
    double step, comm;  /* this rank: the step's wall time, the time inside MPI calls */
    tally t[KINDS];
} sample;

static sample measured_step(lpm_sim *sim, MPI_Comm comm) {
    sample s;
    PMPI_Barrier(comm);
    memset(tallies, 0, sizeof tallies);
    counting = 1;
    const double t0 = now();
    CHECK(lpm_sim_step(sim, 1));
    s.step = now() - t0;
    counting = 0;
    memcpy(s.t, tallies, sizeof tallies);
    s.comm = 0;
    for (int k = 0; k < KINDS; ++k) s.comm += tallies[k].seconds;
    return s;
}

/* Every rank of the world meets here without spinning (a sleeping poll of a non-blocking
 * barrier), so that rank 1 leaves rank 0 its core while rank 0 steps alone. */
static void meet_sleeping(void) {
    MPI_Request request;
    PMPI_Ibarrier(MPI_COMM_WORLD, &request);
    for (int done = 0;;) {
        PMPI_Test(&request, &done, MPI_STATUS_IGNORE);
        if (done) break;
        const struct timespec pause = {0, 200000};
        nanosleep(&pause, NULL);
    }
}

enum { MAX_STEPS = 64 };

/* One configuration: the 1-rank N^D run and (with 2 ranks) a 2-rank run, interleaved step by step. */
typedef struct {
    int dim, kind; /* kind: 0 strong (lattice N^D cut across the last axis), 1 + a: weak, doubled along axis a */
    int alone;     /* weak tiling, but rank 1's half empty: rank 0's cut box computes without a second busy rank */
    long lattice[3], box_cells, boundary_cells;
    int steps;
    double t1[MAX_STEPS];                   /* 1 rank: seconds per step */
    double t2[MAX_STEPS], c2[MAX_STEPS];    /* 2 ranks: the slowest rank's step, the slowest rank's compute */
    double ratio[MAX_STEPS];                /* t1 / t2 */
    tally per_step[KINDS];                  /* 2 ranks: the larger rank's calls, bytes and seconds, mean per step */
    tally per_step_1[KINDS];                /* 1 rank, the same */
    double t1_med, t2_med, c2_med, comm2_med, ratio_med;
    double compute_ratio_med; /* median of the per-step ratios of the 2-rank slowest compute to the 1-rank step */
} config;

static void run_config(config *c, long n, int steps, int two) {
    const int dim = c->dim;
    long base[3] = {n, n, dim == 3 ? n : 1};
    long lattice[3] = {base[0], base[1], base[2]};
    const int cut = c->kind == 0 ? dim - 1 : c->kind - 1;
    if (c->kind > 0) lattice[cut] *= 2;
    memcpy(c->lattice, lattice, sizeof lattice);
    c->steps = steps;
    long lo[3] = {0, 0, 0}, hi[3] = {lattice[0], lattice[1], lattice[2]};
    if (two) {
        const long half = lattice[cut] / 2;
        if (world_rank == 0) hi[cut] = half;
        else lo[cut] = half;
    }
    c->box_cells = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    c->boundary_cells = two ? 2 * c->box_cells / (hi[cut] - lo[cut]) : 0; /* both faces across the cut */
    lpm_sim *one = NULL, *pair = NULL;
    const double t_create = now();
    if (world_rank == 0) one = make_sim(dim, base, MPI_COMM_SELF, NULL, NULL, n, 0);
    if (two) pair = make_sim(dim, lattice, MPI_COMM_WORLD, lo, hi, n, c->alone && world_rank == 1);
    if (world_rank == 0) fprintf(stderr, "mpi_scaling: made in %.1f s; ", now() - t_create);
    memset(c->per_step, 0, sizeof c->per_step);
    memset(c->per_step_1, 0, sizeof c->per_step_1);
    double comm2[MAX_STEPS], compute_ratio[MAX_STEPS];
    for (int s = -1; s < steps; ++s) { /* s = -1: the warm-up step (scratch allocated, pages touched) */
        sample a = {0, 0, {{0, 0, 0}}}, b = {0, 0, {{0, 0, 0}}};
        if (world_rank == 0) a = measured_step(one, MPI_COMM_SELF);
        meet_sleeping();
        if (two) b = measured_step(pair, MPI_COMM_WORLD);
        if (s < 0) continue;
        /* the slowest rank's step and compute, the larger rank's traffic */
        double mine[3 + 3 * KINDS], most[3 + 3 * KINDS];
        mine[0] = b.step;
        mine[1] = b.step - b.comm;
        mine[2] = b.comm;
        for (int k = 0; k < KINDS; ++k) {
            mine[3 + 3 * k] = b.t[k].calls;
            mine[4 + 3 * k] = b.t[k].bytes;
            mine[5 + 3 * k] = b.t[k].seconds;
        }
        PMPI_Reduce(mine, most, 3 + 3 * KINDS, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
        if (world_rank != 0) continue;
        c->t1[s] = a.step;
        for (int k = 0; k < KINDS; ++k) {
            c->per_step_1[k].calls += a.t[k].calls / steps;
            c->per_step_1[k].bytes += a.t[k].bytes / steps;
            c->per_step_1[k].seconds += a.t[k].seconds / steps;
        }
        if (two) {
            c->t2[s] = most[0];
            c->c2[s] = most[1];
            comm2[s] = most[0] - most[1]; /* the step of the slowest rank beyond the slowest compute */
            c->ratio[s] = a.step / most[0];
            compute_ratio[s] = most[1] / a.step;
            for (int k = 0; k < KINDS; ++k) {
                c->per_step[k].calls += most[3 + 3 * k] / steps;
                c->per_step[k].bytes += most[4 + 3 * k] / steps;
                c->per_step[k].seconds += most[5 + 3 * k] / steps;
            }
        }
    }
    if (one) lpm_sim_destroy(one);
    if (pair) lpm_sim_destroy(pair);
    if (world_rank != 0) return;
    double tmp[MAX_STEPS];
    memcpy(tmp, c->t1, sizeof tmp);
    c->t1_med = median(tmp, steps);
    if (two) {
        memcpy(tmp, c->t2, sizeof tmp);
        c->t2_med = median(tmp, steps);
        memcpy(tmp, c->c2, sizeof tmp);
        c->c2_med = median(tmp, steps);
        c->comm2_med = median(comm2, steps);
        memcpy(tmp, c->ratio, sizeof tmp);
        c->ratio_med = median(tmp, steps);
        c->compute_ratio_med = median(compute_ratio, steps);
    }
}

/* ---- the model ------------------------------------------------------------------------------- */

/* Stated assumptions for a cluster interconnect (docs/scaling.md says where they come from). */
static const double kAlpha = 2.0e-6;       /* s per point-to-point message */
static const double kAlphaColl = 2.0e-6;   /* s per stage of a collective */
static const double kNodeBandwidth = 25e9; /* B/s injected per node: InfiniBand HDR, 200 Gb/s */
static const double kRanksPerNode = 64;    /* ranks sharing a node's link */

typedef struct {
    double t_cell;               /* s per cell, 1 rank */
    double t_cell_cut;           /* s per cell of a box cut across x, alone (the boxes of a grid decomposition) */
    double bytes_per_face_cell[3]; /* per axis: bytes a rank sends per step per boundary cell of a face across it */
    double calls[KINDS], bytes_per_call[KINDS]; /* per step, from the 2-rank runs */
    double jitter;               /* robust relative step-to-step spread of the 1-rank steps */
    double op_per_rank;          /* s per step per rank of the world (the exchange's loops over every rank) */
    int dim;
} calibration;

typedef struct {
    double compute, serial, p2p, coll, op, jitter, total, efficiency, efficiency_jitter, network_efficiency;
    double bytes, messages, global_cells;
} prediction;

static double stages(double ranks) { return ceil(log2(ranks)); }

static prediction predict(const calibration *cal, double cells, double ranks, double alpha, double alpha_coll,
                          double beta) {
    prediction p;
    const int dim = cal->dim;
    const double side = pow(cells, 1.0 / dim), face = cells / side;
    p.compute = cells * cal->t_cell_cut;
    p.serial = cells * cal->t_cell;
    p.bytes = 0;
    for (int a = 0; a < dim; ++a) p.bytes += cal->bytes_per_face_cell[a] * 2 * face;
    p.messages = dim == 3 ? 26 : 8;
    p.p2p = p.messages * alpha + p.bytes / beta;
    const double L = stages(ranks);
    p.coll = 0;
    for (int k = 0; k < KINDS; ++k) {
        const double c = cal->calls[k], m = cal->bytes_per_call[k];
        switch (k) {
        case K_ALLREDUCE: case K_BCAST: p.coll += c * L * (alpha_coll + m / beta); break;
        case K_ALLGATHER: case K_ALLGATHERV: case K_GATHER: p.coll += c * (L * alpha_coll + (ranks - 1) * m / beta); break;
        case K_IBARRIER: case K_OTHER: p.coll += c * L * alpha_coll; break;
        default: break; /* sends are p2p; polls are the waiting the model's terms stand for */
        }
    }
    p.op = cal->op_per_rank * ranks;
    p.jitter = cal->jitter * p.compute * sqrt(2 * log(ranks));
    p.total = p.compute + p.p2p + p.coll + p.op;
    p.efficiency = p.serial / p.total;
    p.network_efficiency = p.compute / p.total;
    p.efficiency_jitter = p.serial / (p.total + p.jitter);
    p.global_cells = cells * ranks;
    return p;
}

/* The exchange's per-step loops over every rank of the communicator (clear each send buffer,
 * look at each for a message, read each receive buffer), as a C loop of the same shape over P
 * three-pointer vectors: seconds per step per rank of the world. */
typedef struct {
    char *begin, *end, *capacity;
} vec;
static double op_loop_cost(void) {
    const int P = 10000, reps = 200;
    vec *send = calloc((size_t)P, sizeof *send), *recv = calloc((size_t)P, sizeof *recv);
    if (!send || !recv) PMPI_Abort(MPI_COMM_WORLD, 1);
    double t[9];
    volatile long sink = 0;
    for (int r = 0; r < 9; ++r) {
        const double t0 = now();
        for (int rep = 0; rep < reps; ++rep) {
            long found = 0;
            for (int i = 0; i < P; ++i) send[i].end = send[i].begin;   /* clear */
            for (int i = 0; i < P; ++i) found += send[i].end != send[i].begin; /* messages to send */
            for (int i = 0; i < P; ++i) recv[i].end = recv[i].begin;   /* clear what arrives */
            for (int i = 0; i < P; ++i) found += (recv[i].end - recv[i].begin) / 56; /* read it */
            sink += found;
        }
        t[r] = (now() - t0) / reps / P;
    }
    (void)sink;
    free(send);
    free(recv);
    return median(t, 9);
}

/* A robust relative spread of step times: the median absolute difference of consecutive steps,
 * as a standard deviation (1.4826 / sqrt 2), over the median step. */
static double relative_jitter(const double *t, int n) {
    double d[MAX_STEPS], tmp[MAX_STEPS];
    if (n < 3) return 0;
    for (int i = 0; i + 1 < n; ++i) d[i] = fabs(t[i + 1] - t[i]);
    memcpy(tmp, t, (size_t)n * sizeof *t);
    return 1.4826 / sqrt(2.0) * median(d, n - 1) / median(tmp, n);
}

/* ---- the report ------------------------------------------------------------------------------ */

static const char *axis_name(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

static void lattice_text(char *out, size_t size, const long lattice[3], int dim) {
    if (dim == 3) snprintf(out, size, "%ld×%ld×%ld", lattice[0], lattice[1], lattice[2]);
    else snprintf(out, size, "%ld×%ld", lattice[0], lattice[1]);
}

static double cells_for_efficiency(const calibration *cal, double ranks, double target, double beta) {
    double lo = 1, hi = 1e9; /* efficiency grows with the cells per rank */
    if (predict(cal, lo, ranks, kAlpha, kAlphaColl, beta).network_efficiency >= target) return lo;
    if (predict(cal, hi, ranks, kAlpha, kAlphaColl, beta).network_efficiency < target) return INFINITY;
    for (int i = 0; i < 200; ++i) {
        const double mid = sqrt(lo * hi);
        if (predict(cal, mid, ranks, kAlpha, kAlphaColl, beta).network_efficiency >= target) hi = mid;
        else lo = mid;
    }
    return hi;
}

static double alpha_for_efficiency(const calibration *cal, double cells, double ranks, double target, double beta) {
    double lo = 1e-9, hi = 1; /* efficiency falls as alpha grows */
    if (predict(cal, cells, ranks, hi, hi, beta).network_efficiency >= target) return INFINITY;
    for (int i = 0; i < 200; ++i) {
        const double mid = sqrt(lo * hi);
        if (predict(cal, cells, ranks, mid, mid, beta).network_efficiency >= target) lo = mid;
        else hi = mid;
    }
    return lo;
}

int main(int argc, char **argv) {
    static const char usage[] =
        "usage: mpirun -np 2 mpi_scaling [--size-2d N] [--size-3d N] [--steps S] [--docs FILE] [--smoke]\n"
        "Strong and weak scaling of liblpm_mpi on 1 and 2 ranks (one thread each), the bytes and messages\n"
        "each rank sends per step (counted through the MPI profiling interface), and a latency-bandwidth\n"
        "model calibrated by them that predicts the weak-scaling efficiency at 10^2-10^4 ranks.\n"
        "  --size-2d N  2-D lattice N x N per rank (default 1000; 0 skips 2-D)\n"
        "  --size-3d N  3-D lattice N^3 per rank (default 100; 0 skips 3-D)\n"
        "  --steps S    timed steps per configuration (default 7, at most 64), after one warm-up step\n"
        "  --docs FILE  write the whole report (docs/scaling.md) to FILE (needs -np 2)\n"
        "  --smoke      tiny lattices, 2 timed steps, report to stdout (for CI)\n";
    long n2 = 1000, n3 = 100;
    int steps = 7, smoke = 0;
    const char *docs = NULL;
    program_options o = options_start(argc, argv, "mpi_scaling", usage);
    for (const char *arg; (arg = options_next(&o));) {
        if (!strcmp(arg, "--size-2d")) n2 = options_long(&o, 0, 40000);
        else if (!strcmp(arg, "--size-3d")) n3 = options_long(&o, 0, 1000);
        else if (!strcmp(arg, "--steps")) steps = (int)options_long(&o, 1, MAX_STEPS);
        else if (!strcmp(arg, "--docs")) docs = options_value(&o);
        else if (!strcmp(arg, "--smoke")) smoke = 1;
        else options_unknown(&o);
    }
    if (smoke) {
        n2 = 32;
        n3 = 8;
        steps = 2;
        docs = NULL;
    }
    MPI_Init(&argc, &argv);
    PMPI_Comm_rank(MPI_COMM_WORLD, &world_rank);
    PMPI_Comm_size(MPI_COMM_WORLD, &world_size);
    if (world_size > 2 || (docs && world_size != 2)) {
        if (world_rank == 0)
            fprintf(stderr, "mpi_scaling: runs on 1 or 2 ranks (--docs on 2), not %d\n", world_size);
        PMPI_Finalize();
        return 2;
    }
    const int two = world_size == 2;
    FILE *md = stdout;
    if (world_rank == 0 && docs && !(md = fopen(docs, "w"))) {
        fprintf(stderr, "mpi_scaling: cannot write %s\n", docs);
        PMPI_Abort(MPI_COMM_WORLD, 2);
    }

    /* the measurements */
    config configs[2][4], alone[2][2];
    int nconfigs[2] = {0, 0};
    for (int d = 0; d < 2; ++d) {
        const int dim = d ? 3 : 2;
        const long n = d ? n3 : n2;
        if (n == 0) continue;
        for (int kind = 0; kind <= (two ? dim : 0); ++kind) {
            config *c = &configs[d][nconfigs[d]++];
            memset(c, 0, sizeof *c);
            c->dim = dim;
            c->kind = kind;
            const double t0 = now();
            run_config(c, n, steps, two);
            if (world_rank == 0)
                fprintf(stderr, "mpi_scaling: %d-D, N = %ld, %s: %.1f s\n", dim, n, kind ? "weak" : "strong", now() - t0);
        }
        /* the cut box alone, across x (no box holds a whole block of the global lattice) and across
         * the last axis (boxes hold whole blocks but the ones at the cut) */
        for (int i = 0; i < 2 && two; ++i) {
            config *c = &alone[d][i];
            memset(c, 0, sizeof *c);
            c->dim = dim;
            c->kind = 1 + (i ? dim - 1 : 0);
            c->alone = 1;
            const double t0 = now();
            run_config(c, n, steps, two);
            if (world_rank == 0)
                fprintf(stderr, "mpi_scaling: %d-D, N = %ld, cut box alone: %.1f s\n", dim, n, now() - t0);
        }
    }
    const double op_per_rank = op_loop_cost();
    if (world_rank != 0) {
        PMPI_Finalize();
        return 0;
    }

    /* the counting must have reached the library: every 2-rank step sends pieces and sums */
    for (int d = 0; d < 2 && two; ++d)
        for (int i = 0; i < nconfigs[d]; ++i)
            if (configs[d][i].per_step[K_SEND].calls == 0 || configs[d][i].per_step[K_ALLREDUCE].calls == 0) {
                fprintf(stderr, "mpi_scaling: no piece messages or sums of liblpm_mpi were counted in a 2-rank run: "
                                "the interposed MPI functions do not reach the library\n");
                PMPI_Abort(MPI_COMM_WORLD, 1);
            }

    /* the report */
    char version[MPI_MAX_LIBRARY_VERSION_STRING] = "";
    int version_length = 0;
    MPI_Get_library_version(version, &version_length);
    version[strcspn(version, ",\n")] = 0;
    char cpu[256] = "unknown CPU";
    FILE *info = fopen("/proc/cpuinfo", "r");
    if (info) {
        char line[512];
        while (fgets(line, sizeof line, info))
            if (!strncmp(line, "model name", 10) && strchr(line, ':')) {
                snprintf(cpu, sizeof cpu, "%s", strchr(line, ':') + 2);
                cpu[strcspn(cpu, "\n")] = 0;
                break;
            }
        fclose(info);
    }
    const long cores = sysconf(_SC_NPROCESSORS_ONLN);

    fprintf(md, "# Scaling over MPI\n\n");
    if (docs)
        fprintf(md, "Generated by `mpirun -np 2 build/default/bench/mpi_scaling --size-2d %ld --size-3d %ld --steps %d "
                    "--docs %s` (bench/mpi_scaling.c, the Release build of `cmake --preset default`) on this "
                    "project's %ld-core machine (%s; %s), one thread per rank; do not edit.\n\n",
                n2, n3, steps, docs, cores, cpu, version);
    else
        fprintf(md, "mpi_scaling%s on %d rank(s), %ld cores (%s; %s).\n\n", smoke ? " --smoke" : "", world_size,
                cores, cpu, version);
    fprintf(md,
            "**What these measurements are.** Both ranks run on one machine and share its memory: "
            "\"communication\" here is Open MPI's shared-memory transport, not a network, so the measured "
            "runs calibrate the per-cell compute and the *volume* of what crosses ranks (bytes and messages "
            "per boundary cell, collectives per step), never a network's latency or bandwidth. Those come "
            "from the stated assumptions of the model below. The machine is shared with other work, "
            "so the 2-rank times also contain the two ranks competing for one memory bus (and the "
            "machine's other load).\n\n"
            "**Scene.** Every side periodic, every cell occupied by two parcels (weight 3) at random places in it, moving 0.2–0.4 "
            "cells a step along x and up to ±0.2 along the other axes (from a hash of the cell's "
            "position modulo N, so a lattice doubled along an axis holds two copies of the N^D one), Stokes "
            "drag, gravity along the last axis, collisions (`collision.model = kinetic`), conservative "
            "dispersion, `threads = 1` (one thread per rank). One warm-up step, then %d timed steps; "
            "each 2-rank run is interleaved step by step with a 1-rank run of the N^D lattice made "
            "alongside it (rank 0 alone on `MPI_COMM_SELF` while rank 1 sleeps), so both are at the same "
            "step of the same physics. Times are medians over the timed steps; a 2-rank step is the "
            "slowest rank's; efficiencies are medians of the per-step ratios. \"Compute\" is the slowest "
            "rank's step less its time inside MPI calls; \"communication and waiting\" is the rest of the "
            "slowest rank's step (on two ranks mostly one rank waiting for the other in the exchange and the "
            "agreements).\n\n"
            "**Counting.** `mpi_scaling` defines the MPI functions that liblpm_mpi calls and forwards them to "
            "the profiling interface (`PMPI_*`), counting calls, bytes and the time inside them, only "
            "while the library steps the measured simulation; the library is not changed. Bytes are what "
            "the calling rank puts in: a send's message, an all-reduce's vector, an all-gather's own "
            "contribution.\n\n",
            steps);

    /* scaling tables */
    for (int d = 0; d < 2; ++d) {
        if (!nconfigs[d]) continue;
        const int dim = d ? 3 : 2;
        const long n = d ? n3 : n2;
        fprintf(md, "## %d-D, N = %ld\n\n", dim, n);
        fprintf(md, "| run | lattice | ranks | cells per rank | s/step | compute s/step | communication and waiting s/step | "
                    "speed-up | efficiency |\n|---|---|---|---|---|---|---|---|---|\n");
        for (int i = 0; i < nconfigs[d]; ++i) {
            const config *c = &configs[d][i];
            char base[64], lat[64];
            const long b[3] = {n, n, dim == 3 ? n : 1};
            lattice_text(base, sizeof base, b, dim);
            lattice_text(lat, sizeof lat, c->lattice, dim);
            char what[96];
            if (c->kind == 0) snprintf(what, sizeof what, "strong");
            else snprintf(what, sizeof what, "weak (doubled along %s)", axis_name(c->kind - 1));
            double inside1 = 0; /* 1 rank: the mean time per step inside the library's MPI calls */
            for (int k = 0; k < KINDS; ++k) inside1 += c->per_step_1[k].seconds;
            fprintf(md, "| %s | %s | 1 | %ld | %.4g | %.4g | %.3g | | |\n", what, base, b[0] * b[1] * b[2], c->t1_med,
                    c->t1_med - inside1, inside1);
            if (two) {
                if (c->kind == 0)
                    fprintf(md, "| %s | %s | 2 | %ld | %.4g | %.4g | %.3g | %.2f× | %.0f %% |\n", what, lat, c->box_cells,
                            c->t2_med, c->c2_med, c->comm2_med, c->ratio_med, 50 * c->ratio_med);
                else
                    fprintf(md, "| %s | %s | 2 | %ld | %.4g | %.4g | %.3g | | %.0f %% |\n", what, lat, c->box_cells,
                            c->t2_med, c->c2_med, c->comm2_med, 100 * c->ratio_med);
            }
        }
        fprintf(md, "\nOn 1 rank, the \"communication\" column is the time inside the library's MPI calls on a "
                    "1-rank communicator (the agreements and the sums still run). Strong efficiency is "
                    "T₁ / (2 T₂), weak efficiency T₁ / T₂.\n\n");
        if (!two) continue;
        fprintf(md, "What the larger rank sends per step in each 2-rank run (mean over the timed steps):\n\n"
                    "| run | MPI call | calls per step | bytes per step | bytes per call | s per step inside |\n"
                    "|---|---|---|---|---|---|\n");
        for (int i = 0; i < nconfigs[d]; ++i) {
            const config *c = &configs[d][i];
            char what[96];
            if (c->kind == 0) snprintf(what, sizeof what, "strong");
            else snprintf(what, sizeof what, "weak, %s", axis_name(c->kind - 1));
            for (int k = 0; k < KINDS; ++k) {
                const tally *t = &c->per_step[k];
                if (t->calls == 0) continue;
                char per_call[32] = "—"; /* polls: bytes received over polls means nothing */
                if (k != K_POLL) snprintf(per_call, sizeof per_call, "%.4g", t->bytes / t->calls);
                fprintf(md, "| %s | %s | %.3g | %.4g | %s | %.3g |\n", what, kind_names[k], t->calls, t->bytes,
                        per_call, t->seconds);
            }
        }
        fprintf(md, "\nThe time inside a call includes waiting for the other rank: the step's first agreement "
                    "(an `MPI_Allreduce`) is where the rank that finished its cells first waits for the other.\n");
        fprintf(md, "\nThe pieces that cross the cut, per boundary cell (the cells on the box's two faces across "
                    "the cut; the lattice is periodic, so both faces of each box border the other rank):\n\n"
                    "| run | cut across | boundary cells per rank | piece bytes per step | messages per step | "
                    "bytes per boundary cell per step |\n|---|---|---|---|---|---|\n");
        for (int i = 0; i < nconfigs[d]; ++i) {
            const config *c = &configs[d][i];
            const int cut = c->kind == 0 ? dim - 1 : c->kind - 1;
            fprintf(md, "| %s | %s | %ld | %.4g | %.3g | %.3g |\n", c->kind ? "weak" : "strong", axis_name(cut),
                    c->boundary_cells, c->per_step[K_SEND].bytes, c->per_step[K_SEND].calls,
                    c->per_step[K_SEND].bytes / (double)c->boundary_cells);
        }
        fprintf(md, "\n**The compute of a cut box.** The same weak tilings with rank 1's half left empty, so that "
                    "rank 0 computes its full box while rank 1 has almost nothing to do (no second busy rank on the "
                    "memory bus). The library's canonical order is fixed by blocks of consecutive cells of the "
                    "*global* lattice (engine/schedule.hpp): a piece goes straight into the sums only where its "
                    "target's whole block lies in the box; every other piece is filed, and sorted before the "
                    "recombination. A box cut across x (or any axis but the last) holds no whole block, so all "
                    "its pieces take the filed path; slabs across the last axis hold whole blocks but at the cut.\n\n"
                    "| cut across | 1 rank s/step | the cut box's compute s/step | per-step ratio (median) |\n"
                    "|---|---|---|---|\n");
        for (int i = 0; i < 2; ++i) {
            const config *c = &alone[d][i];
            fprintf(md, "| %s | %.4g | %.4g | %.2f× |\n", axis_name(c->kind - 1), c->t1_med, c->c2_med,
                    c->compute_ratio_med);
        }
        fprintf(md, "\n");
    }
    if (!two) {
        fprintf(md, "(1 rank only: no traffic between ranks, no model.)\n");
        if (md != stdout) fclose(md);
        PMPI_Finalize();
        return 0;
    }

    /* the model */
    const double beta = kNodeBandwidth / kRanksPerNode;
    fprintf(md,
            "## The model\n\n"
            "Per step and rank, with P ranks, each holding a box of C cells (a cube of side s = C^(1/D)) of a "
            "grid decomposition with every face cut:\n\n"
            "    T_step = C t_cut                                    compute of a cut box\n"
            "           + m α + B / β                                point-to-point: m messages, B bytes\n"
            "           + Σ_collectives calls × (⌈log₂ P⌉ α_c + bytes / β)   (all-gathers: (P − 1) × their bytes)\n"
            "           + P t_P                                      the exchange's loops over every rank\n\n"
            "    weak-scaling efficiency E(P) = C t_cell / T_step     (t_cell: the 1-rank box's compute per cell)\n"
            "    the network's share           C t_cut / T_step\n\n"
            "Nothing overlaps: the step advances every cell, agrees on success, exchanges the pieces, "
            "recombines, agrees again and sums the totals, so every term adds.\n\n"
            "**Calibrated from the runs above** (this machine, one thread per rank):\n\n");
    calibration cal[2];
    for (int d = 0; d < 2; ++d) {
        if (!nconfigs[d]) continue;
        const int dim = d ? 3 : 2;
        calibration *k = &cal[d];
        memset(k, 0, sizeof *k);
        k->dim = dim;
        double t1[4 * MAX_STEPS];
        int m = 0;
        double cells = 0, jitter[4];
        for (int i = 0; i < nconfigs[d]; ++i) {
            const config *c = &configs[d][i];
            for (int s = 0; s < c->steps; ++s) t1[m++] = c->t1[s];
            cells = (double)c->lattice[0] * c->lattice[1] * c->lattice[2] / (c->kind ? 2 : 1);
            jitter[i] = relative_jitter(c->t1, c->steps);
        }
        k->t_cell = median(t1, m) / cells;
        k->t_cell_cut = k->t_cell * alone[d][0].compute_ratio_med;
        k->jitter = median(jitter, nconfigs[d]);
        for (int i = 0; i < nconfigs[d]; ++i) {
            const config *c = &configs[d][i];
            if (c->kind == 0) continue;
            k->bytes_per_face_cell[c->kind - 1] = c->per_step[K_SEND].bytes / (double)c->boundary_cells;
        }
        /* the collectives' calls and sizes: the weak runs' mean */
        int weak = 0;
        for (int i = 0; i < nconfigs[d]; ++i) {
            const config *c = &configs[d][i];
            if (c->kind == 0) continue;
            ++weak;
            for (int q = 0; q < KINDS; ++q) {
                k->calls[q] += c->per_step[q].calls;
                k->bytes_per_call[q] += c->per_step[q].calls ? c->per_step[q].bytes / c->per_step[q].calls : 0;
            }
        }
        for (int q = 0; q < KINDS; ++q) {
            k->calls[q] /= weak;
            k->bytes_per_call[q] /= weak;
        }
        k->op_per_rank = op_per_rank;
        fprintf(md, "- %d-D: t_cell = **%.0f ns** per cell and step (median of the 1-rank steps, %.0f cells); "
                    "t_cut = **%.0f ns** (t_cell × the cut-across-x box's compute ratio, %.2f×: every box of a grid "
                    "decomposition is cut across x); bytes sent per boundary cell per step across a face normal to ",
                dim, 1e9 * k->t_cell, cells, 1e9 * k->t_cell_cut, alone[d][0].compute_ratio_med);
        for (int a = 0; a < dim; ++a)
            fprintf(md, "%s%s: **%.3g**", a ? (a + 1 == dim ? " and " : ", ") : "", axis_name(a),
                    k->bytes_per_face_cell[a]);
        fprintf(md, "; collectives per step:");
        int first = 1;
        for (int q = K_ALLREDUCE; q <= K_OTHER; ++q) {
            if (k->calls[q] == 0) continue;
            fprintf(md, "%s %.3g × %s of %.4g bytes", first ? "" : ",", k->calls[q], kind_names[q], k->bytes_per_call[q]);
            first = 0;
        }
        fprintf(md, "; step-to-step spread of the 1-rank steps (median absolute difference of consecutive steps, "
                    "as a standard deviation) %.2g %% of the step.\n", 100 * k->jitter);
    }
    fprintf(md, "- t_P = %.3g ns per rank of the world per step: a C loop of the shape of the exchange's loops over "
                "every rank (clear each rank's send buffer, look at each for a message, clear and read each "
                "receive buffer), timed here at P = 10⁴; a proxy, not the library's own code.\n\n",
            1e9 * op_per_rank);
    fprintf(md,
            "**Assumed for a cluster interconnect** (stated, not measured: two ranks on one machine cannot "
            "measure a network, and no network is reachable from here to check them):\n\n"
            "- α = %.1f µs per point-to-point message and α_c = %.1f µs per stage of a collective. Published "
            "MPI small-message latencies (OSU micro-benchmark ping-pong between two nodes) are about 1 µs "
            "or below for InfiniBand HDR and NDR (the MVAPICH/OSU and NVIDIA figures) and one to a few µs "
            "for HPE Slingshot 11 (De Sensi et al., \"An In-Depth Analysis of the Slingshot Interconnect\", "
            "SC20, arXiv:2008.08886: at most three switch-to-switch hops); α takes 2 µs, above both, for a "
            "large machine's extra hops and the synchronous send's acknowledgement. "
            "Charging α to each of the m messages is pessimistic: the NBX exchange has them all in flight at "
            "once.\n"
            "- m = 3^D − 1 messages per step (8 in 2-D, 26 in 3-D): every neighbouring box, across faces, "
            "edges and corners, gets pieces. The 2-rank runs send 1 message a step, to the one neighbour "
            "across both faces.\n"
            "- B = Σ over the axes of (bytes per boundary cell across that axis) × 2 s^(D−1): the measured "
            "bytes per boundary cell of each axis's cut, on both faces of each axis. Pieces that cross an edge "
            "or a corner are counted once per axis they cross, so B is slightly high.\n"
            "- β = %.0f GB/s / %.0f ranks = %.2f GB/s per rank: an InfiniBand HDR link (200 Gb/s = 25 GB/s "
            "per direction) shared by all ranks of a %.0f-core node, as if every neighbour were on another "
            "node (pessimistic: most neighbours of a rank are on its own node).\n"
            "- Collectives: recursive-doubling all-reduce and all-gather, dissemination barrier: ⌈log₂ P⌉ "
            "stages of α_c; an all-gather moves (P − 1) × each rank's bytes.\n"
            "- Jitter (a second efficiency column): with a global agreement in every step, each step lasts "
            "as long as the slowest rank's. If each rank's step time varied independently with this "
            "machine's measured spread σ, the slowest of P would take about σ √(2 ln P) longer. This "
            "machine is shared with other work, so its σ is a pessimistic stand-in for a cluster node's.\n\n",
            1e6 * kAlpha, 1e6 * kAlphaColl, kNodeBandwidth / 1e9, kRanksPerNode, beta / 1e9, kRanksPerNode);

    fprintf(md, "## Predicted weak scaling: 10⁶ cells per rank\n\n"
                "| box per rank | ranks | lattice cells | compute ms | point-to-point ms (messages, bytes) | "
                "collectives ms | loops over ranks ms | efficiency E | the network's share | E with jitter |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n");
    const double ranks_list[3] = {1e2, 1e3, 1e4};
    prediction at_1e4[2];
    for (int d = 0; d < 2; ++d) {
        if (!nconfigs[d]) continue;
        const int dim = d ? 3 : 2;
        for (int r = 0; r < 3; ++r) {
            const prediction p = predict(&cal[d], 1e6, ranks_list[r], kAlpha, kAlphaColl, beta);
            if (r == 2) at_1e4[d] = p;
            fprintf(md, "| %s | 10^%d | %.0e%s | %.4g | %.3g (%.0f, %.3g B) | %.3g | %.3g | **%.1f %%** | %.1f %% | %.1f %% |\n",
                    dim == 3 ? "100³" : "1000²", 2 + r, p.global_cells,
                    p.global_cells > 2147483648.0 ? " (over the 2³¹ limit)" : "", 1e3 * p.compute, 1e3 * p.p2p,
                    p.messages, p.bytes, 1e3 * p.coll, 1e3 * p.op, 100 * p.efficiency, 100 * p.network_efficiency,
                    100 * p.efficiency_jitter);
        }
    }
    fprintf(md, "\n**Target: at least 90 %% at 10⁴ ranks.**");
    for (int d = 0; d < 2; ++d) {
        if (!nconfigs[d]) continue;
        const int dim = d ? 3 : 2;
        const prediction *p = &at_1e4[d];
        const char *largest = p->p2p >= p->coll && p->p2p >= p->op ? "the point-to-point exchange"
                              : p->coll >= p->op ? "the collectives" : "the loops over every rank";
        const double alpha90 = alpha_for_efficiency(&cal[d], 1e6, 1e4, 0.9, beta);
        const double cells90 = cells_for_efficiency(&cal[d], 1e4, 0.9, beta);
        fprintf(md, " %d-D: the model gives **%.1f %%** (%.1f %% with this machine's jitter). Of the %.4g ms step, "
                    "%.4g ms are the 1-rank box's compute, %.4g ms more the cut box's filed and sorted pieces, and "
                    "%.3g ms the network, whose largest part is %s (%.3g ms); the network alone would leave %.1f %%, "
                    "and stays at 90 %% up to α = α_c = %.3g µs, and down to %.3g cells per rank (at the assumed α, β).",
                dim, 100 * p->efficiency, 100 * p->efficiency_jitter, 1e3 * p->total, 1e3 * p->serial,
                1e3 * (p->compute - p->serial), 1e3 * (p->total - p->compute), largest,
                1e3 * (p->p2p >= p->coll && p->p2p >= p->op ? p->p2p : p->coll >= p->op ? p->coll : p->op),
                100 * p->network_efficiency, 1e6 * alpha90, cells90);
    }
    fprintf(md, "\n\n");
    /* what dominates, from the numbers */
    int all_reach = 1;
    double most_bytes = 0, least_tcell = INFINITY;
    for (int d = 0; d < 2; ++d) {
        if (!nconfigs[d]) continue;
        all_reach = all_reach && at_1e4[d].efficiency >= 0.9;
        for (int a = 0; a < cal[d].dim; ++a)
            if (cal[d].bytes_per_face_cell[a] > most_bytes) most_bytes = cal[d].bytes_per_face_cell[a];
        if (cal[d].t_cell < least_tcell) least_tcell = cal[d].t_cell;
    }
    int network_reaches = 1;
    for (int d = 0; d < 2; ++d)
        if (nconfigs[d]) network_reaches = network_reaches && at_1e4[d].network_efficiency >= 0.9;
    if (all_reach)
        fprintf(md,
                "The model reaches the target: at most %.3g bytes cross a face per boundary cell and step, against "
                "at least %.0f ns of compute per cell, so at 10⁶ cells per rank the exchange and the collectives "
                "are a small fraction of the step even at the assumed, pessimistic α and β, and a cut box computes "
                "close enough to the 1-rank box. ",
                most_bytes, 1e9 * least_tcell);
    else if (network_reaches)
        fprintf(md,
                "**The design misses the target, and not because of the network**: at most %.3g bytes cross a face "
                "per boundary cell and step, against at least %.0f ns of compute per cell, so the exchange and the "
                "collectives stay a small fraction of the step at 10⁴ ranks even at the assumed, pessimistic α and "
                "β. What costs the efficiency is the compute of a cut box: its pieces go the filed and sorted way "
                "because the canonical order's blocks are runs of consecutive cells of the global lattice, which "
                "no box of a grid decomposition holds whole. To reach 90 %%, a cut box's compute per cell has to "
                "come within about %.0f %% of the 1-rank box's. What would do it: blocks that are boxes of the "
                "global lattice (tiles of, say, 16^D or 32^D cells, in tile order) instead of runs of consecutive "
                "cells, so that a box made of whole tiles holds whole blocks and only the pieces that cross its "
                "faces are filed; the canonical order, and so the serial library's bits, would change once. "
                "Alternatively, a cheaper filed path, if the sort is what costs (this study does not separate "
                "filing from sorting): a box makes its pieces in source order and each neighbour's message "
                "arrives in source order, so a merge could replace the sort. ",
                most_bytes, 1e9 * least_tcell, 100 * (1 / 0.9 - 1));
    else
        fprintf(md,
                "The model misses the target at 10⁴ ranks, and the network's share alone is below 90 %%; the terms "
                "above say which part would have to shrink (fewer, larger messages; the agreements as one small "
                "all-reduce; more cells per rank; and a cut box's compute per cell closer to the 1-rank box's). ");
    fprintf(md, "What the latency-bandwidth model cannot see is load imbalance and noise, which every step's "
                "agreements turn into waiting. With independent per-rank spreads, the network's share and the "
                "jitter together stay at 90 %% of the cut box's compute at 10⁴ ranks only while a rank's "
                "step-to-step spread stays below");
    for (int d = 0, first = 1; d < 2; ++d) {
        if (!nconfigs[d]) continue;
        const prediction *p = &at_1e4[d];
        const double room = p->compute / 0.9 - p->total; /* seconds the slowest rank may add */
        fprintf(md, "%s %.2g %% (%d-D)", first ? "" : " and", room > 0 ? 100 * room / p->compute / sqrt(2 * log(1e4)) : 0.0,
                cal[d].dim);
        first = 0;
    }
    fprintf(md, " of the step. This shared machine's measured spread, which the jitter column uses, is");
    for (int d = 0, first = 1; d < 2; ++d) {
        if (!nconfigs[d]) continue;
        fprintf(md, "%s %.2g %% (%d-D)", first ? "" : " and", 100 * cal[d].jitter, cal[d].dim);
        first = 0;
    }
    fprintf(md, ": other work shares its two cores, so that column is a pessimistic bound for a dedicated "
                "node, and a cluster run has to measure its own nodes' spread. ");
    fprintf(md, "The 2-rank runs on this machine are a check on the counts, not on a network: their "
                "efficiency is set by the cut box's compute (above), the two ranks sharing one memory bus and the "
                "machine's other load. (Slabs across the last axis alone avoid most of the cut box's cost, as its "
                "last-axis row shows, but at 10⁴ ranks slabs of 10⁶ cells would be 10⁴ slabs of one lattice.)\n\n");

    fprintf(md,
            "## What grows with P in this version\n\n"
            "| what | per rank | in the step? | at 10⁴ ranks × 10⁶ cells |\n|---|---|---|---|\n"
            "| the agreements on failure (twice a step): an `MPI_Allreduce` (minimum) of one int64, and only "
            "when a rank failed an all-gather of the failures' records | ⌈log₂ P⌉ stages; O(P) bytes only "
            "in a failing call | yes | modelled above (collectives) |\n"
            "| the exchange's send and receive buffers, one per rank, looped over each step | O(P) memory and "
            "time | yes | modelled above (t_P); a list of the neighbours' ranks would make it O(neighbours) |\n"
            "| every rank's box, and the owner table over the slabs the boxes' faces cut | O(P) memory | a "
            "table lookup per leaving piece on a grid of boxes; on a tiling that is not a grid (its table would "
            "pass 16 P + 4096 entries) a scan over all P boxes per leaving piece | a grid: small |\n"
            "| creation: every rank's box all-gathered, the tiling checked for overlaps pair by pair | O(P²) "
            "box pairs on every rank | no (once) | %.3g pairs |\n"
            "| the global solid mask (1 byte per lattice cell, on every rank) | O(global cells) memory | read by "
            "walks around solid cells | %.3g GB per rank |\n"
            "| checkpoints: gathered to rank 0 on save, broadcast whole on load | O(global cells) on rank 0 "
            "(and every rank at load) | no | |\n"
            "| particle additions: every rank's arrays gathered on every rank | O(all particles added) | no | |\n"
            "| the lattice: `nx·ny·nz ≤ 2³¹` cells (scene check) | | | 10¹⁰ cells are refused |\n\n"
            "**So 10⁴ ranks × 10⁶ cells cannot run in this version**: the scene refuses lattices above 2³¹ "
            "= %.0f cells (at 10⁶ cells per rank, %.0f ranks), and below that the global solid "
            "mask costs a byte per lattice cell on every rank. The prediction for 10⁴ ranks is what the design "
            "would give with both lifted: a larger limit in the scene check (and whatever 32-bit cell counts "
            "it protects widened), and the solid mask kept for "
            "each box and a halo as deep as the longest jump (docs/mpi.md, \"Limits\"). Neither is in the step's "
            "time, so the model's efficiency does not depend on them. The two O(P) terms in the step "
            "(the collectives' stages, and the loops over every rank) are in the "
            "model; at 10⁴ ranks they are",
            1e4 * (1e4 - 1) / 2, 1e4 * 1e6 / 1e9, 2147483648.0, floor(2147483648.0 / 1e6));
    for (int d = 0, first = 1; d < 2; ++d) {
        if (!nconfigs[d]) continue;
        const calibration *k = &cal[d];
        const double allgathers = k->calls[K_ALLGATHER] * (stages(1e4) * kAlphaColl + (1e4 - 1) * k->bytes_per_call[K_ALLGATHER] / beta) +
                                  k->calls[K_ALLGATHERV] * (stages(1e4) * kAlphaColl + (1e4 - 1) * k->bytes_per_call[K_ALLGATHERV] / beta);
        fprintf(md, "%s %.3g ms and %.3g ms of a %.4g ms step (%d-D)", first ? "" : ",", 1e3 * allgathers,
                1e3 * at_1e4[d].op, 1e3 * at_1e4[d].total, k->dim);
        first = 0;
    }
    fprintf(md, ".\n");
    if (md != stdout) {
        fclose(md);
        printf("wrote %s\n", docs);
    } else if (smoke) {
        printf("smoke run done\n");
    }
    PMPI_Finalize();
    return 0;
}
