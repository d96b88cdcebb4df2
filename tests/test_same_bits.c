/* The same bits, release after release: a set of scenes that together switch on every stage and
 * every reading (both collision models, all drag laws and integrators, both dispersions, both
 * normals and rates, diffusion, walls, open and periodic sides, solid cells, weighted parcels,
 * several threads) is stepped, and the FNV-1a hashes of every field and scalar and of the
 * checkpoint bytes are compared with values recorded before the engine was split into parts.
 *
 * A change that is allowed to change the bits (a new summation order, say) re-records them with
 *   test_same_bits --print
 * and says why in its commit. Any other change must leave every hash as it is.
 *
 * Re-recorded once (issue 15, MPI): the step's totals (drag and collision work, particles out)
 * and the kinetic_energy and momentum scalars became exact sums (base/exact_sum.hpp), so that
 * any tiling over MPI ranks gives the same bits; every field kept its bits (checked against the
 * previous library with the scalars left out of the hash), the scalars and the checkpoints'
 * totals changed in their last bits. In the same change the packing overflow's transfers got a
 * canonical order where two of them had the same (target, source, side) (one into room next to
 * the source, one towards the nearest room, in one pass): std::sort had left their order to its
 * own algorithm, which a distributed lattice (other lists) does not reproduce; the three packing
 * cases' hashes changed with it.
 *
 * Re-recorded for issue 16 (performance): in 2-D the conservative dispersion's eigenpairs of
 * Sigma come from one Jacobi rotation (model/dispersion.hpp, symmetric_eigen) instead of Eigen's
 * iterative solver, a quarter of the recombination's instructions; the eigenvalues agree to
 * round-off (tests/unit_core.cpp) and the eigenvectors' signs may differ, which swaps the two
 * points of a pair: the one conservative 2-D case changed.
 *
 * In the same issue, diffusion became per-axis passes over the collected sums (docs/diffusion.md):
 * the diffusion case's sums are merged cell by cell, axis by axis, instead of piece by shifted
 * piece, and an inelastic wall mirrors a diffusive shift without shortening it. That case is
 * also the conservative one: its hashes are those of both changes; every other case kept its
 * bits. */
#include "support.h"

typedef struct bits_case {
    const char *name;
    const char *settings; /* "name=value;name=value;..." */
    int solid;            /* a short solid wall in the middle of the lattice */
    int weighted;         /* parcels of different weights instead of single particles */
    uint64_t fields_hash; /* every field and scalar after the steps */
    uint64_t checkpoint_hash;
} bits_case;

static bits_case cases[] = {
    {"paper collisions, paper normal, Schiller-Naumann, walls and solids",
     "collisions=on;collision.model=paper;drag=schiller-naumann;gravity=on;boundary.ylo=wall;"
     "boundary.xlo=wall;boundary.xhi=open;threads=2",
     1, 0, 0x9fbf08013ca96d0aull, 0xb819857990caee45ull},
    {"paper collisions, averaged normal, kinetic rate, g0_c, drag work of the drag displacement",
     "collisions=on;collision.model=paper;collision.normal=averaged;collision.rate=kinetic;"
     "collision.radial=g0_c;drag=stokes;drag_work.displacement=drag;gravity=on;boundary.ylo=wall;"
     "boundary.xlo=periodic;boundary.xhi=periodic;threads=3",
     0, 1, 0xc97c7e0610cc569full, 0x0da31262276bf1f7ull},
    {"kinetic collisions, hindered drag, verlet, quasi basis, periodic box",
     "collisions=on;collision.model=kinetic;collision.radial=g0_h;drag=hindered;drag.basis=quasi;"
     "integrator=verlet;gravity=on;boundary.xlo=periodic;boundary.xhi=periodic;"
     "boundary.ylo=periodic;boundary.yhi=periodic;threads=1",
     0, 0, 0x09699a57c0355c85ull, 0x8750adddbb5864a5ull},
    {"conservative dispersion, diffusion, euler, inelastic walls, open top",
     "dispersion=conservative;diffusion=on;diffusion.coefficient=2e-4;drag=stokes;integrator=euler;"
     "gravity=on;boundary.ylo=wall;boundary.xlo=wall;boundary.xhi=wall;boundary.restitution=0.7;"
     "threads=2",
     1, 1, 0x997dd22773e3f367ull, 0x4b0058bf044eb176ull},
    {"no forces at all: free flight through open sides",
     "boundary.xlo=open;boundary.xhi=open;boundary.ylo=open;boundary.yhi=open", 0, 0,
     0x3ee7da4d129ea99full, 0x3261777182c1bc89ull},
    /* packing = on: 12 mm beads (14.1 per cell at Phi_p), the weighted cloud starts above the
     * limit (overflow) and falls onto the bottom wall and the solid wall (contact): 343 cells at
     * the limit after the steps; threads 1, 2 and 3 give the same field bits (the checkpoints
     * differ by the scene's `threads`) */
    {"packing, a bed settling on the bottom wall and a solid wall, 1 thread",
     "packing=on;particle.diameter=0.012;drag=stokes;gravity=on;boundary.ylo=wall;boundary.xlo=wall;"
     "boundary.xhi=wall;threads=1",
     1, 1, 0x6e2118b28a35fa07ull, 0xd1860f657fbdd077ull},
    {"packing, a bed settling on the bottom wall and a solid wall, 2 threads",
     "packing=on;particle.diameter=0.012;drag=stokes;gravity=on;boundary.ylo=wall;boundary.xlo=wall;"
     "boundary.xhi=wall;threads=2",
     1, 1, 0x6e2118b28a35fa07ull, 0x74fe7aa45bee4772ull},
    {"packing, a bed settling on the bottom wall and a solid wall, 3 threads",
     "packing=on;particle.diameter=0.012;drag=stokes;gravity=on;boundary.ylo=wall;boundary.xlo=wall;"
     "boundary.xhi=wall;threads=3",
     1, 1, 0x6e2118b28a35fa07ull, 0xccff778b48f897a7ull},
};
#define CASE_COUNT (sizeof cases / sizeof cases[0])

static uint64_t fnv1a(const void *data, size_t size, uint64_t hash) {
    const unsigned char *bytes = data;
    for (size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 0x100000001b3ull;
    return hash;
}
static const uint64_t fnv_basis = 0xcbf29ce484222325ull;

static void apply_settings(lpm_scene *scene, const char *settings) {
    char buffer[1024];
    snprintf(buffer, sizeof buffer, "%s", settings);
    for (char *item = strtok(buffer, ";"); item; item = strtok(NULL, ";")) {
        char *equals = strchr(item, '=');
        assert_non_null(equals);
        *equals = '\0';
        set_text(scene, item, equals + 1);
    }
}

enum { NX = 29, NY = 21, COUNT = 2500, STEPS = 25 };

/* The fields and scalars hashed: the ones that existed when the hashes were recorded (a field
 * added later changes no hash; the checkpoint hash changes when the format gains an array). */
static const char *const hashed_fields[] = {
    "count", "volume_fraction", "velocity_x", "velocity_y", "mean_velocity_x", "mean_velocity_y",
    "offset_x", "offset_y", "sigma_x", "sigma_y", "granular_temperature", "drag_work",
    "collision_work", "collision_count", "fluid_force_x", "fluid_force_y", "kinetic_energy", "solid",
    "fluid_velocity_x", "fluid_velocity_y"};
static const char *const hashed_scalars[] = {
    "time", "steps", "particles", "particles_added", "particles_out", "kinetic_energy",
    "momentum_x", "momentum_y", "drag_work_total", "collision_work_total"};

static uint64_t fields_hash(const lpm_sim *sim) {
    uint64_t hash = fnv_basis;
    double values[NX * NY];
    for (size_t f = 0; f < sizeof hashed_fields / sizeof hashed_fields[0]; ++f) {
        OK(lpm_sim_get_field(sim, hashed_fields[f], NX * NY, values));
        hash = fnv1a(values, sizeof values, hash);
    }
    for (size_t k = 0; k < sizeof hashed_scalars / sizeof hashed_scalars[0]; ++k) {
        /* `particles` was the sum of the count field when the hashes were recorded; it is now the
         * ledger added - out, so the sum stands in for it (the same bits: cell order, +0 for empty) */
        values[0] = strcmp(hashed_scalars[k], "particles") ? get_real(sim, hashed_scalars[k]) : cells_total(sim);
        hash = fnv1a(values, sizeof values[0], hash);
    }
    return hash;
}

static lpm_sim *build(const bits_case *c) {
    lpm_scene *scene = make_scene(NX, NY, 0.05, 0.05, 0.02);
    apply_settings(scene, c->settings);
    lpm_sim *sim = make_sim(scene);
    lpm_scene_destroy(scene);
    static double solid[NX * NY], ux[NX * NY], uy[NX * NY];
    for (int cell = 0; cell < NX * NY; ++cell) {
        solid[cell] = c->solid && cell % NX == 14 && cell / NX >= 2 && cell / NX < 6;
        ux[cell] = 0.05 * sin(0.3 * (cell % NX));
        uy[cell] = 0.08 * cos(0.2 * (cell / NX));
    }
    OK(lpm_sim_set_field(sim, "solid", NX * NY, solid));
    OK(lpm_sim_set_fluid_velocity(sim, NX * NY, ux, uy, NULL));
    static double x[COUNT], y[COUNT], vx[COUNT], vy[COUNT], weight[COUNT];
    uint64_t seed = 5;
    for (int p = 0; p < COUNT; ++p) {
        do {
            x[p] = 0.05 + 1.3 * test_random(&seed);
            y[p] = 0.3 + 0.6 * test_random(&seed);
        } while (solid[(int)(x[p] / 0.05) + NX * (int)(y[p] / 0.05)]);
        vx[p] = test_random(&seed) - 0.5;
        vy[p] = test_random(&seed) - 0.5;
        weight[p] = 0.5 + 3.0 * test_random(&seed);
    }
    if (c->weighted) OK(lpm_sim_add_parcels(sim, COUNT, x, y, NULL, vx, vy, NULL, weight));
    else OK(lpm_sim_add_particles(sim, COUNT, x, y, NULL, vx, vy, NULL));
    return sim;
}

static void hashes(const bits_case *c, uint64_t *fields, uint64_t *checkpoint, int verbose) {
    lpm_sim *sim = build(c);
    OK(lpm_sim_step(sim, 10)); /* a multi-step call (the rollback buffer) and single steps */
    for (int s = 10; s < STEPS; ++s) OK(lpm_sim_step(sim, 1));
    *fields = fields_hash(sim);
    size_t size = 0;
    OK(lpm_sim_save(sim, NULL, 0, &size));
    void *bytes = malloc(size);
    assert_non_null(bytes);
    OK(lpm_sim_save(sim, bytes, size, &size));
    *checkpoint = fnv1a(bytes, size, fnv_basis);
    free(bytes);
    if (verbose) { /* what the case exercised, so that a reader sees it is not empty */
        double phi[NX * NY], largest = 0;
        OK(lpm_sim_get_field(sim, "volume_fraction", NX * NY, phi));
        int at_limit = 0;
        for (int cell = 0; cell < NX * NY; ++cell) {
            largest = fmax(largest, phi[cell]);
            at_limit += phi[cell] >= 0.64 * (1 - 1e-9);
        }
        printf("%s\n  particles %.6g of %.6g, out %.6g, drag work %.6g J, collision work %.6g J, max phi %.6g "
               "(%d cells at 0.64 or more)\n", c->name, get_real(sim, "particles"), get_real(sim, "particles_added"),
               get_real(sim, "particles_out"), get_real(sim, "drag_work_total"), get_real(sim, "collision_work_total"),
               largest, at_limit);
    }
    lpm_sim_destroy(sim);
}

static void test_every_case_keeps_its_bits(void **state) {
    (void)state;
    for (size_t k = 0; k < CASE_COUNT; ++k) {
        uint64_t fields = 0, checkpoint = 0;
        hashes(&cases[k], &fields, &checkpoint, 0);
        if (fields != cases[k].fields_hash || checkpoint != cases[k].checkpoint_hash)
            fail_msg("%s: fields 0x%016llx (recorded 0x%016llx), checkpoint 0x%016llx (recorded 0x%016llx)",
                     cases[k].name, (unsigned long long)fields, (unsigned long long)cases[k].fields_hash,
                     (unsigned long long)checkpoint, (unsigned long long)cases[k].checkpoint_hash);
    }
}

int main(int argc, char **argv) {
    if (argc > 1 && strcmp(argv[1], "--print") == 0) {
        for (size_t k = 0; k < CASE_COUNT; ++k) {
            uint64_t fields = 0, checkpoint = 0;
            hashes(&cases[k], &fields, &checkpoint, 1);
            printf("  0x%016llxull, 0x%016llxull\n", (unsigned long long)fields,
                   (unsigned long long)checkpoint);
        }
        return 0;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_case_keeps_its_bits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
