// Dense packing (packing = on; docs/model.md §8, docs/dense-beds.md): no cell holds more than
// the packing limit Phi_p. The rules, each local to a cell and its face neighbours:
//  - contact, in the displacement stage: a side of a cell that leads into a packed cell (or, for
//    a packed cell, into a wall or a solid cell) is closed to the cell's particles; their
//    centroid stops where a layer of that fill resting on the side has its centroid, and their
//    velocity towards the side is cut to the side's own (a perfectly inelastic contact that
//    stops the approach only);
//  - slab: a piece lands as a slab of its lump's width, split where it straddles a face;
//  - a packed cell's quasi-particles move as one body;
//  - overflow, after the recombination: what a cell holds above the limit moves to face
//    neighbours with room, the most downstream (along the drift of resting particles) first,
//    carrying its own momentum (engine/packer.hpp).
#pragma once

#include "base/vec.hpp"
#include "model/dispersion.hpp"
#include "model/forces.hpp"
#include "model/lattice.hpp"
#include "scene/config.hpp"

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

// Round-off: sums of the same particles in another order differ in their last bits. A cell (or a
// lattice) counts as over its capacity only beyond this relative margin, which no physical
// excess is as small as.
constexpr double kRoundOff = 1e-12;
inline bool is_over(double count, double capacity) { return count > capacity * (1.0 + kRoundOff); }

// The contact of one source cell with its sides.
// Left uninitialised until the contact is worked out (packing = on only: a step without packing
// must not pay for zeroing it in every cell).
template <int D>
struct Contact {
    std::array<std::array<bool, 2>, D> closed;     // [axis][0 lower, 1 upper]
    std::array<std::array<double, 2>, D> recede;  // how fast a closed side moves away (>= 0, m/s)
    Vec<D> resting;                                // how far from the centre the centroid may go
    bool any;
};

// A fill f = N / capacity (at most 1) resting on a side occupies the fraction f of the cell next
// to it (the slab below, touching the face): its centroid lies (1 - f) h / 2 from the centre.
inline double resting_offset(double count, double capacity, double spacing) {
    const double fill = std::min(count / capacity, 1.0);
    return 0.5 * (1.0 - fill) * spacing;
}

// A lump of fill f = N / capacity is, for the packing, a slab f h wide on each axis around its
// centroid: its particles at the limit, as closely as they can be (a full cell is filled, a
// dilute lump is nearly a point, as in the model without packing).
inline double slab_width(double count, double capacity) { return std::min(count / capacity, 1.0); }

// landing = cell [MODEL §2.3]: a lump's particles as the widest uniform slab that has the lump's
// centroid and lies in its cell, h - 2 |offset| per axis (the whole cell for a centred lump): a
// lump that does not move then stays whole, in its cell, whatever sides or solid cells are next
// to it, and only a slab that travels crosses a face.
template <int D>
Vec<D> in_cell_slab(const Vec<D>& offset, const Vec<D>& spacing) {
    Vec<D> width;
    for (int a = 0; a < D; ++a) width[a] = std::max(spacing[a] - 2.0 * std::fabs(offset[a]), 0.0);
    return width;
}

// The slab of width w whose centroid ends at `end` (relative to the source cell's centre, in the
// source's coordinates) on one axis of spacing h: one part, or two on either side of the face
// it straddles, each with its share and its centroid. Shares below kSlabSliver stay with the
// rest (round-off at a resting slab's face must not move mass).
struct SlabParts {
    int count = 1;
    std::array<double, 2> fraction{1.0, 0.0};
    std::array<double, 2> centroid{0.0, 0.0};
};
constexpr double kSlabSliver = 1e-9;

inline SlabParts slab_parts(double end, double width, double h) {
    SlabParts parts;
    parts.centroid[0] = end;
    if (!(width > 0)) return parts;
    const double low = end - 0.5 * width, high = end + 0.5 * width;
    const double face = (std::floor(high / h - 0.5) + 0.5) * h;  // the highest face below `high`
    if (!(face > low)) return parts;
    const double below_share = (face - low) / width;
    if (below_share < kSlabSliver || below_share > 1.0 - kSlabSliver) return parts;
    parts.count = 2;
    parts.fraction = {below_share, 1.0 - below_share};
    parts.centroid = {0.5 * (low + face), 0.5 * (face + high)};
    return parts;
}

// A piece as a slab `width` wide whose centroid moves by `displacement` from `offset`: where the
// slab straddles cell faces, each side's part, as `part(displacement of its centroid, share)`
// (x fastest; mass and centroid are kept), and true; false, with no part, where it lies in one cell.
template <int D, class Part>
LPM_HOT_INLINE bool for_each_slab_part(const Vec<D>& offset, const Vec<D>& width, const Vec<D>& displacement,
                                       const Vec<D>& spacing, Part&& part) {
    std::array<SlabParts, D> parts;
    int split_axes = 0;
    for (int a = 0; a < D; ++a) {
        parts[a] = slab_parts(offset[a] + displacement[a], width[a], spacing[a]);
        split_axes += parts[a].count == 2;
    }
    if (split_axes == 0) return false;
    std::array<int, D> choice{};
    for (;;) {
        double fraction = 1;
        Vec<D> part_displacement;
        for (int a = 0; a < D; ++a) {
            fraction *= parts[a].fraction[choice[a]];
            part_displacement[a] = parts[a].centroid[choice[a]] - offset[a];
        }
        part(part_displacement, fraction);
        int a = 0;  // next combination of parts, x fastest
        while (a < D && ++choice[a] >= parts[a].count) {
            choice[a] = 0;
            ++a;
        }
        if (a == D) return true;
    }
}

// The shares `fan[axis][end]` of a lump that leave as fans: each lands just across its face (a
// uniform slab, share h wide, past the face), with the displacement along the other axes, as
// `part(displacement, share)`.
template <int D, class Part>
LPM_HOT_INLINE void for_each_fan(const std::array<std::array<double, 2>, D>& fan, const Vec<D>& offset,
                                 const Vec<D>& displacement, const Vec<D>& spacing, Part&& part) {
    for (int a = 0; a < D; ++a)
        for (int end = 0; end < 2; ++end) {
            const double share = fan[a][end];
            if (!(share > 0)) continue;
            Vec<D> across = displacement;
            across[a] = (end ? 1 : -1) * 0.5 * (1.0 + share) * spacing[a] - offset[a];
            part(across, share);
        }
}

// Where particles at rest in a cell are driven: the terminal velocity u + tau_p a of a particle
// at rest (tau_p at the slip |u| and the cell's phi), or a alone without drag. The overflow
// and the contact take particles "downstream" along it: downhill in a settling bed, upwards in
// a bed the fluid lifts.
template <int D>
Vec<D> resting_drift(const Config& config, const Vec<D>& fluid, double phi, const Vec<D>& acceleration) {
    if (config.drag == Drag::Off) return acceleration;
    return fluid + relaxation_time(config, fluid.norm(), phi) * acceleration;
}

// A packed cell's particles touch: they move as one body. Its quasi-particles all take their mean
// velocity sum_k q_k c_k (momentum kept; the spread's energy is lost, as in the contacts that stop
// it), so no part of a packed lump moves against the rest.
template <int D>
void move_as_one(QuasiParticles<D>& quasi) {
    Vec<D> mean = Vec<D>::Zero();
    for (int k = 0; k < quasi.size; ++k) mean += quasi.fraction[k] * quasi.velocity[k];
    for (int k = 0; k < quasi.size; ++k) quasi.velocity[k] = mean;
}

// One quasi-particle's displacement and velocity at the contact: a path that would take the
// centroid beyond the resting offset towards a closed side (plus how far that side recedes in the
// step: a packed neighbour moving away makes room as it goes) ends there, and the velocity
// component towards the side is cut to the side's own: a perfectly inelastic contact.
template <int D>
LPM_HOT_INLINE void stop_at_contact(const Contact<D>& contact, const Vec<D>& offset, double dt, Vec<D>& displacement,
                                    Vec<D>& velocity) {
    for (int a = 0; a < D; ++a) {
        const double end = offset[a] + displacement[a];
        if (displacement[a] > 0 && contact.closed[a][1]) {
            const double limit = contact.resting[a] + contact.recede[a][1] * dt;
            if (end > limit) {
                displacement[a] = std::max(limit - offset[a], 0.0);
                velocity[a] = std::min(velocity[a], contact.recede[a][1]);
            }
        } else if (displacement[a] < 0 && contact.closed[a][0]) {
            const double limit = -contact.resting[a] - contact.recede[a][0] * dt;
            if (end < limit) {
                displacement[a] = std::min(limit - offset[a], 0.0);
                velocity[a] = std::max(velocity[a], -contact.recede[a][0]);
            }
        }
    }
}

// How far a move by `cells` whole cells goes against the drift: -drift . (cells h). Negative:
// downstream.
template <int D>
double potential_change(const Vec<D>& drift, const Vec<D>& spacing, const std::array<int, D>& cells) {
    double change = 0;
    for (int a = 0; a < D; ++a) change -= drift[a] * spacing[a] * cells[a];
    return change;
}

}  // namespace lpm
