// Dense packing (packing = on; docs/dense-beds.md): no cell holds more than the packing limit
// Phi_p. Two parts, both local to a cell and its face neighbours:
//  - contact, in the displacement stage: a side of a cell that leads into a packed cell (or, for
//    a packed cell, into a wall or a solid cell) is closed to the cell's particles; their
//    centroid stops where a layer of that fill resting on the side has its centroid, and their
//    velocity towards the side is removed (a perfectly inelastic contact whose reaction the
//    packed region carries to its support);
//  - overflow, after the recombination: what a cell holds above the limit moves to face
//    neighbours with room, the lowest (along the gravity-buoyancy acceleration) first, carrying
//    its own momentum (engine/packer.hpp).
#pragma once

#include "base/vec.hpp"
#include "model/lattice.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace lpm {

// A cell counts as packed within this relative distance of its capacity (the overflow leaves
// cells at their capacity to round-off).
constexpr double kPackedTolerance = 1e-9;

// Particles a cell holds at the limit: Phi_p over one particle's share of the cell.
template <int D>
double packing_capacity(double limit, double diameter, double cell_volume) {
    return limit / volume_fraction<D>(1.0, diameter, cell_volume);
}

inline bool is_packed(double count, double capacity) { return count >= capacity * (1.0 - kPackedTolerance); }

// The contact of one source cell with its sides.
template <int D>
struct Contact {
    std::array<std::array<bool, 2>, D> closed{};  // [axis][0 lower, 1 upper]
    Vec<D> resting = Vec<D>::Zero();              // how far from the centre the centroid may go
    bool any = false;
};

// A fill f = N / capacity (at most 1) resting on a side occupies the fraction f of the cell next
// to it: its centroid lies (1 - f) h / 2 from the cell's centre.
inline double resting_offset(double count, double capacity, double spacing) {
    const double fill = std::min(count / capacity, 1.0);
    return 0.5 * (1.0 - fill) * spacing;
}

// One quasi-particle's displacement and velocity at the contact: a path that would take the
// centroid beyond the resting offset towards a closed side ends there, and the velocity
// component towards that side is removed.
template <int D>
LPM_HOT_INLINE void stop_at_contact(const Contact<D>& contact, const Vec<D>& offset, Vec<D>& displacement,
                                    Vec<D>& velocity) {
    for (int a = 0; a < D; ++a) {
        const double end = offset[a] + displacement[a];
        if (displacement[a] > 0 && contact.closed[a][1] && end > contact.resting[a]) {
            displacement[a] = std::max(contact.resting[a] - offset[a], 0.0);
            velocity[a] = std::min(velocity[a], 0.0);
        } else if (displacement[a] < 0 && contact.closed[a][0] && end < -contact.resting[a]) {
            displacement[a] = std::min(-contact.resting[a] - offset[a], 0.0);
            velocity[a] = std::max(velocity[a], 0.0);
        }
    }
}

// The change of potential energy per unit mass of a move by `cells` whole cells along the
// acceleration a: -a . (cells h). Negative: downhill.
template <int D>
double potential_change(const Vec<D>& acceleration, const Vec<D>& spacing, const std::array<int, D>& cells) {
    double change = 0;
    for (int a = 0; a < D; ++a) change -= acceleration[a] * spacing[a] * cells[a];
    return change;
}

}  // namespace lpm
