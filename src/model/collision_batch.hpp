// Stage 1 in its kinetic moment form [docs/model.md §4.2] for a batch of source cells at once:
// kinetic_collisions (model/collisions.hpp) entry by entry over the arrays of a KickBatch, which
// then kicks the cells' rewritten quasi-particles. The operations are kinetic_collisions', in the
// same order, and each of its early returns is a selection at the end, so the same bits
// (tests/unit_collision_batch.cpp compares them, special values included). The radial function
// g0 of the batch's cells comes first, from radial_distribution_batch.
#pragma once

#include "base/batch_loops.hpp"
#include "model/collision_law.hpp"
#include "model/kick_batch.hpp"
#include "scene/config.hpp"

namespace lpm {

// What the kinetic collisions of every cell of a batch share.
struct KineticCollisionParameters {
    double diameter = 0;
    double mean_loss = 0;  // lambda-bar
    double dt = 0;
    double particle_mass = 0;
    double cell_volume = 0;
};

inline KineticCollisionParameters kinetic_collision_parameters(const Config& config, const CollisionLaw& law,
                                                               double cell_volume) {
    return {config.diameter, law.mean_loss, config.dt, config.particle_mass, cell_volume};
}

// Whether a step's collisions may run as a batch: the kinetic form, whose cells keep their slots,
// and no estimate of the work beyond what a cell holds (that reads the energy before).
inline bool collides_as_batch(const Config& config) {
    return config.collisions && config.collision_model == CollisionModel::Kinetic && !config.tracks_work_excess();
}

// radial_distribution (model/collision_law.hpp) at the volume fractions phi[0, n) into g, the
// same bits: for g0_a and g0_b [3.5-3.6] in a vectorised loop with cube_root's operations
// (base/cube_root.hpp), a zero, subnormal or non-finite argument of the root one by one; the other
// radial functions one by one.
void radial_distribution_batch(Radial radial, const double* phi, int n, double max_packing, double* g,
                               BatchCode code = BatchCode::best);

// kinetic_collisions for cells [0, batch.size), each with its batch.quasi slots held: rewrites
// batch.velocity; `radial` is each cell's g0; writes each cell's work W_c and colliding
// particles N_c (0 where kinetic_collisions returns early). Out of line (model/collision_batch.cpp),
// compiled there with the flags its vectorised loops need.
template <int D>
void collide_kinetic_batch(KickBatch<D>& batch, const double* radial, const KineticCollisionParameters& parameters,
                           double* work, double* colliding, BatchCode code = BatchCode::best);

}  // namespace lpm
