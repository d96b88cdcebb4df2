// Geometry of a regular lattice block: cell indexing (x fastest), centres, sides [MODEL §1].
#pragma once

#include "scene/config.hpp"
#include "base/vec.hpp"

#include <array>
#include <cmath>

namespace lpm {

template <int D>
struct Lattice {
    std::array<long, D> cells{};
    Vec<D> spacing = Vec<D>::Ones();
    Vec<D> origin = Vec<D>::Zero();
    std::array<std::array<Side, 2>, D> side{};
    double wall_restitution = 1;

    explicit Lattice(const Config& config) {
        for (int axis = 0; axis < D; ++axis) {
            cells[axis] = config.cells[axis];
            spacing[axis] = config.spacing[axis];
            origin[axis] = config.origin[axis];
            side[axis] = config.side[axis];
        }
        wall_restitution = config.wall_restitution;
    }

    long size() const {
        long count = 1;
        for (int axis = 0; axis < D; ++axis) count *= cells[axis];
        return count;
    }
    // Cell (i, j, ...) is element i + nx*(j + ny*k).
    long index(const std::array<long, D>& cell) const {
        long index = 0;
        for (int axis = D - 1; axis >= 0; --axis) index = index * cells[axis] + cell[axis];
        return index;
    }
    std::array<long, D> coordinates(long index) const {
        std::array<long, D> cell{};
        for (int axis = 0; axis < D; ++axis) {
            cell[axis] = index % cells[axis];
            index /= cells[axis];
        }
        return cell;
    }
    // The face neighbour of `cell` one step along `axis` (dir = -1 or +1), across a periodic side
    // if need be; -1 beyond a wall or an open side.
    long neighbour(const std::array<long, D>& cell, int axis, int dir) const {
        std::array<long, D> next = cell;
        next[axis] += dir;
        if (next[axis] < 0 || next[axis] >= cells[axis]) {
            if (side[axis][dir > 0 ? 1 : 0] != Side::Periodic) return -1;
            next[axis] = dir > 0 ? 0 : cells[axis] - 1;
        }
        return index(next);
    }
    // x_p = x0 + (i + 1/2) dx
    double centre(int axis, long i) const {
        return origin[axis] + (static_cast<double>(i) + 0.5) * spacing[axis];
    }
    double cell_volume() const { return spacing.prod(); }
};

// The solids' share of a cell holding `count` particles of diameter d: in 2-D the area fraction
// N pi d^2 / (4 dx dy) [MODEL §1, A8], in 3-D N (pi d^3 / 6) / (dx dy dz).
// `cube`: d^3 as std::pow gives it, for a caller that computes it once (pow is a library call).
template <int D>
double volume_fraction(double count, double diameter, double cell_volume, double cube) {
    if (D == 2) return count * M_PI * diameter * diameter / (4.0 * cell_volume);
    return count * M_PI * cube / (6.0 * cell_volume);
}
template <int D>
double volume_fraction(double count, double diameter, double cell_volume) {
    return volume_fraction<D>(count, diameter, cell_volume, D == 3 ? std::pow(diameter, 3) : 0.0);
}

}  // namespace lpm
