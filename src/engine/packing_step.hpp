// What packing = on works out for one source cell before its quasi-particles move
// (model/packing.hpp, model/settling_flux.hpp; docs/model.md §8), from the counts at the start of
// the step and the face neighbours only (a halo of two cells: a side's contact looks one cell
// past the neighbour):
//  - the contact with each side and the slab the lump lands as;
//  - under the hindered closure, Kynch's flux at each open face: a free lump drifting towards a
//    face has its displacement towards it scaled to Godunov's flux, and where Godunov's flux
//    leaves through a face the lump does not drift towards (a fan: the dilute edge of a dense
//    layer falling out of it), that share of the lump crosses the face as a piece of its own.
#pragma once

#include "base/vec.hpp"
#include "engine/box.hpp"
#include "engine/halo.hpp"
#include "engine/host_fields.hpp"
#include "engine/lump_state.hpp"
#include "model/lattice.hpp"
#include "model/packing.hpp"
#include "model/settling_flux.hpp"
#include "scene/config.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace lpm {

// One source cell's packing. Left uninitialised with packing = off (the step does not pay for it).
template <int D>
struct SourcePacking {
    Contact<D> contact;
    Vec<D> slab;  // the lump's width per axis (model/packing.hpp)
    bool packed;  // the cell is at the limit
    // hindered closure only: a free lump's displacement towards [axis][0 lower, 1 upper] is
    // scaled by face_scale; fan is the share of the lump that crosses that face as a fan
    std::array<std::array<double, 2>, D> face_scale;
    std::array<std::array<double, 2>, D> fan;
    bool any_fan;
};

template <int D>
class PackingStep {
public:
    // `box` and `halo`: where the neighbours' values are (engine/halo.hpp)
    PackingStep(const Config& config, const Lattice<D>& lattice, const Box<D>& box, const Halo<D>& halo,
                const HostFields<D>& host, const Vec<D>& acceleration)
        : config_(config), lattice_(lattice), view_{&box, &halo}, host_(host), acceleration_(acceleration) {
        if (config.packing)
            capacity_ = packing_capacity<D>(config.packing_limit, config.diameter, lattice.cell_volume());
    }

    // The source's contact, slab and faces; `offset` is clamped to where a lump at a contact may lie.
    void prepare(SourcePacking<D>& packing, const std::array<long, D>& at, double count, const Vec<D>& fluid,
                 Vec<D>& offset, const LumpState<D>& from) const {
        packing.contact = contact_of(at, count, fluid, from);
        packing.packed = is_packed(count, capacity_);
        packing.any_fan = false;
        const bool hindered = config_.drag == Drag::Hindered;
        if (hindered && !packing.contact.any) {
            // a free lump under the hindered closure (which gives every particle of a cell the
            // cell's mean phi) is its cell's uniform suspension: a slab one cell wide, centred on
            // the cell (the cell's state is its mean, as in a finite-volume scheme; a centroid kept
            // off the centre would make the face fluxes depend on it and the suspension cluster)
            packing.slab = lattice_.spacing;
            offset = Vec<D>::Zero();
        } else if (packing.contact.any) {
            // a lump at a contact is a compact layer, f h wide, that lies in its cell: its
            // centroid at most (1 - f) h / 2 from the centre (a packed cell's at the centre)
            packing.slab = slab_width(count, capacity_) * lattice_.spacing;
            for (int a = 0; a < D; ++a)
                offset[a] = std::min(std::max(offset[a], -packing.contact.resting[a]), packing.contact.resting[a]);
        } else {
            // otherwise a packed lump fills its cell and any other lands as without packing: a
            // point, or the widest slab in its cell under landing = cell
            if (packing.packed) packing.slab = lattice_.spacing;
            else if (config_.landing == LandingShape::Cell) packing.slab = in_cell_slab(offset, lattice_.spacing);
            else packing.slab = Vec<D>::Zero();
        }
        if (hindered) faces(packing, at, count, fluid, from);
    }

    double capacity() const { return capacity_; }

private:
    // Kynch's flux at each open face (model/settling_flux.hpp), with the face's fluid velocity the
    // mean of the two cells'. Walls, solid faces and closed sides keep their own rules.
    void faces(SourcePacking<D>& packing, const std::array<long, D>& at, double count, const Vec<D>& fluid,
               const LumpState<D>& from) const {
        const double phi = fraction_of(std::min(count, capacity_));
        const bool free = !packing.contact.any;
        for (int a = 0; a < D; ++a) {
            double fans = 0;
            for (int end = 0; end < 2; ++end) {
                packing.face_scale[a][end] = 1.0;
                packing.fan[a][end] = 0.0;
                const int dir = end ? 1 : -1;
                const long next = lattice_.neighbour(at, a, dir);
                if (next < 0 || host_.solid[next] || packing.contact.closed[a][end] || !(phi > 0)) continue;
                const Vec<D> face_fluid = 0.5 * (fluid + view_.fluid(host_, next));
                if (face_fluid[a] == 0 && acceleration_[a] == 0) continue;  // no flux along this axis
                const auto flux = [&](double p) { return dir * drift_flux<D>(config_, face_fluid, acceleration_, p, a); };
                const double next_phi = fraction_of(std::min(view_.count(from, next), capacity_));
                const double own = flux(phi);
                const double to_cells = config_.dt / (phi * lattice_.spacing[a]);  // a flux's crossing share
                if (own > 0) {
                    if (free) packing.face_scale[a][end] = face_flux_scale(flux, phi, next_phi, own * to_cells);
                } else if (next_phi < phi) {  // only a denser cell fans out into a lighter one
                    packing.fan[a][end] = fan_share(flux, phi, next_phi, to_cells);
                    fans += packing.fan[a][end];
                }
            }
            if (fans > 1.0)  // both ends of an axis cannot send more than the lump
                for (int end = 0; end < 2; ++end) packing.fan[a][end] /= fans;
            packing.any_fan = packing.any_fan || fans > 0;
        }
    }

    // Packing contact (model/packing.hpp), from the counts at the start of the step: a side into a
    // packed neighbour is closed unless that neighbour has room downstream next to it (then the
    // particles pass on, and the overflow takes them downhill: a bed is filled level, not in one
    // column); a wall or solid side is closed to a packed cell; open sides never close.
    Contact<D> contact_of(const std::array<long, D>& at, double count, const Vec<D>& fluid,
                          const LumpState<D>& from) const {
        Contact<D> contact;
        contact.any = false;
        const bool packed = is_packed(count, capacity_);
        const Vec<D> drift = resting_drift<D>(config_, fluid, fraction_of(std::min(count, capacity_)), acceleration_);
        for (int a = 0; a < D; ++a) {
            contact.resting[a] = resting_offset(count, capacity_, lattice_.spacing[a]);
            for (int end = 0; end < 2; ++end) {
                const int dir = end ? 1 : -1;
                const long next = lattice_.neighbour(at, a, dir);
                contact.recede[a][end] = 0;
                bool closed;
                if (next < 0) closed = packed && lattice_.side[a][end] == Side::Wall;
                else if (host_.solid[next]) closed = packed;
                else {
                    closed = is_packed(view_.count(from, next), capacity_) && !room_below(at, a, dir, drift, from);
                    if (closed)  // a packed neighbour moving away along this axis makes room as it goes
                        contact.recede[a][end] = std::max(dir * view_.mean_velocity(from, a, next), 0.0);
                }
                contact.closed[a][end] = closed;
                contact.any = contact.any || closed;
            }
        }
        return contact;
    }

    // Whether the neighbour one step along (axis, dir) of `at` has a face neighbour with room
    // that lies downstream of `at` along the drift of `at`'s particles (model/packing.hpp).
    bool room_below(const std::array<long, D>& at, int axis, int dir, const Vec<D>& drift,
                    const LumpState<D>& from) const {
        const double margin = 1e-9 * drift.norm() * lattice_.spacing.minCoeff();
        const long middle = lattice_.neighbour(at, axis, dir);
        const std::array<long, D> mid = lattice_.coordinates(middle);
        for (int b = 0; b < D; ++b)
            for (int dir2 = -1; dir2 <= 1; dir2 += 2) {
                if (b == axis && dir2 == -dir) continue;  // back to the source
                std::array<int, D> steps{};
                steps[axis] += dir;
                steps[b] += dir2;
                if (!(potential_change<D>(drift, lattice_.spacing, steps) < -margin)) continue;
                const long beyond = lattice_.neighbour(mid, b, dir2);
                if (beyond >= 0 && !host_.solid[beyond] && !is_packed(view_.count(from, beyond), capacity_)) return true;
            }
        return false;
    }

    double fraction_of(double count) const {
        return volume_fraction<D>(count, config_.diameter, lattice_.cell_volume());
    }

    const Config& config_;
    const Lattice<D>& lattice_;
    CellView<D> view_;
    const HostFields<D>& host_;
    Vec<D> acceleration_;
    double capacity_ = 0;  // particles a cell holds at the packing limit
};

}  // namespace lpm
