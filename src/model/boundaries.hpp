// Boundaries [MODEL §6]: where a displaced piece ends up when its path meets a side of the
// lattice (open, wall, periodic) or a host-masked solid cell.
//
// Without solid cells the axes are independent: a wall mirrors only the normal component of the
// path (times the restitution) and a periodic side only shifts it, so each axis is resolved on
// its own and the result is the same as following the straight path face by face. With solid
// cells the path is walked cell by cell (cost proportional to the cells it crosses).
#pragma once

#include "base/cell_array.hpp"
#include "model/displacement.hpp"
#include "model/lattice.hpp"
#include "base/vec.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace lpm {

template <int D>
struct Landing {
    bool inside = true;
    long cell = 0;
    Vec<D> offset;    // set wherever inside (left unset here: a landing is made per piece)
    Vec<D> velocity;
    int exit_axis = -1;  // when !inside: the open side the path left through
    int exit_end = 0;    // 0 lower, 1 upper
};

// A wall or solid face mirrors the normal component of what remains of the path and of the
// velocity, both times the restitution r (once per crossing).
inline void reflect(double& remaining, double& velocity, double restitution) {
    remaining = -restitution * remaining;
    velocity = -restitution * velocity;
}

inline double below(double x) { return std::nextafter(x, -INFINITY); }

// Bounds on the work of one piece's path (documented in docs/hard-cases.md).
constexpr int kMaxBounces = 100000;           // wall hits along one axis in one step
constexpr double kMaxWalkedFaces = 4.0e6;     // faces crossed by one walked path (solid cells)
constexpr double kMaxJumpCells = 4503599627370496.0;  // 2^52: a longer jump fails the step

struct AxisResult {
    bool inside = true;
    long index = 0;
    double offset = 0;
    double velocity = 0;
    int exit_end = 0;
    double exit_fraction = 0;  // fraction of the step at which it left
};

// The part of one axis's landing where the target lies beyond the lattice's ends (rare: kept out
// of line so that the common case stays a few instructions).
AxisResult land_axis_outside(long j, double ds, double s, double v, long n, double h,
                             const std::array<Side, 2>& side, double restitution, double target,
                             double offset);

// One axis without solid cells: source index j, offset ds, displacement s, velocity v.
inline AxisResult land_axis(long j, double ds, double s, double v, long n, double h,
                            const std::array<Side, 2>& side, double restitution) {
    const AxisLanding moved = displace_axis(ds, s, h);  // [2.10]
    const double target = static_cast<double>(j) + moved.shift;
    if (target >= 0 && target < static_cast<double>(n)) {
        AxisResult result;
        result.velocity = v;
        result.offset = moved.offset;
        result.index = static_cast<long>(target);
        return result;
    }
    return land_axis_outside(j, ds, s, v, n, h, side, restitution, target, moved.offset);
}

template <int D>
class Boundaries {
public:
    Boundaries(const Lattice<D>& lattice, const CellArray<std::uint8_t>& solid, const long& solid_cells)
        : lattice_(lattice), solid_(solid), solid_cells_(solid_cells) {}

    // Where a piece that starts in `source` at `offset` and moves by `s` with velocity `v` lands.
    // The common case first: no solid cells and a target inside the lattice on every axis.
    LPM_HOT_INLINE Landing<D> land(const std::array<long, D>& source, const Vec<D>& offset, const Vec<D>& s,
                                   const Vec<D>& v) const {
        if (solid_cells_ > 0) return walk(source, offset, s, v);
        Landing<D> landing;
        long index = 0, stride = 1;  // Lattice::index, built axis by axis
        for (int a = 0; a < D; ++a) {
            const AxisLanding moved = displace_axis(offset[a], s[a], lattice_.spacing[a]);  // [2.10]
            const double target = static_cast<double>(source[a]) + moved.shift;
            if (!(target >= 0 && target < static_cast<double>(lattice_.cells[a]))) return land_across(source, offset, s, v);
            index += static_cast<long>(target) * stride;
            stride *= lattice_.cells[a];
            landing.offset[a] = moved.offset;
        }
        landing.cell = index;
        landing.velocity = v;
        return landing;
    }

    // A path that leaves the lattice's ends on some axis: the side rules, axis by axis.
    Landing<D> land_across(const std::array<long, D>& source, const Vec<D>& offset, const Vec<D>& s,
                           const Vec<D>& v) const {
        Landing<D> landing;
        std::array<long, D> target{};
        double first_exit = INFINITY;
        for (int a = 0; a < D; ++a) {
            const AxisResult axis = land_axis(source[a], offset[a], s[a], v[a], lattice_.cells[a],
                                              lattice_.spacing[a], lattice_.side[a],
                                              lattice_.wall_restitution);
            target[a] = axis.index;
            landing.offset[a] = axis.offset;
            landing.velocity[a] = axis.velocity;
            if (!axis.inside && axis.exit_fraction < first_exit) {
                // leaving through two open sides: it is the side the path meets first
                first_exit = axis.exit_fraction;
                landing.inside = false;
                landing.exit_axis = a;
                landing.exit_end = axis.exit_end;
            }
        }
        if (landing.inside) landing.cell = lattice_.index(target);
        return landing;
    }

    // Face by face along the straight path, reflecting off lattice walls and solid cells. Used
    // where the lattice has solid cells; public so the tests can check it against the per-axis
    // rule on lattices without them.
    Landing<D> walk(std::array<long, D> cell, Vec<D> offset, Vec<D> remaining, Vec<D> velocity) const {
        Landing<D> landing;
        const Vec<D> half = 0.5 * lattice_.spacing;
        double budget = 16;  // faces the path may cross: its length in cells, plus reflections
        for (int a = 0; a < D; ++a) budget += 4.0 * std::fabs(remaining[a]) / lattice_.spacing[a];
        budget = std::min(budget, kMaxWalkedFaces);  // then it stops where it has got to
        for (double crossing = 0; crossing < budget; crossing += 1) {
            int axis = -1;
            double fraction = INFINITY;
            for (int a = 0; a < D; ++a) {
                const double end = offset[a] + remaining[a];
                double f = INFINITY;
                if (remaining[a] > 0 && end >= half[a]) f = (half[a] - offset[a]) / remaining[a];
                else if (remaining[a] < 0 && end < -half[a]) f = (-half[a] - offset[a]) / remaining[a];
                if (f < fraction) {
                    fraction = f;
                    axis = a;
                }
            }
            if (axis < 0) {
                offset += remaining;
                break;
            }
            fraction = std::min(std::max(fraction, 0.0), 1.0);
            const int end = remaining[axis] > 0 ? 1 : 0;
            offset += fraction * remaining;
            remaining *= 1.0 - fraction;
            offset[axis] = end ? half[axis] : -half[axis];
            std::array<long, D> next = cell;
            next[axis] += end ? 1 : -1;
            bool blocked = false;
            if (next[axis] < 0 || next[axis] >= lattice_.cells[axis]) {
                const Side side = lattice_.side[axis][end];
                if (side == Side::Open) {
                    landing.inside = false;
                    landing.exit_axis = axis;
                    landing.exit_end = end;
                    return landing;
                }
                if (side == Side::Periodic) next[axis] = end ? 0 : lattice_.cells[axis] - 1;
                else blocked = true;
            }
            if (!blocked && solid_[lattice_.index(next)]) blocked = true;
            if (blocked) {
                reflect(remaining[axis], velocity[axis], lattice_.wall_restitution);
            } else {
                cell = next;
                offset[axis] = end ? -half[axis] : half[axis];
            }
        }
        // the end point may sit exactly on an upper face it could not cross: keep it inside
        for (int a = 0; a < D; ++a) {
            if (offset[a] >= half[a]) offset[a] = below(half[a]);
            if (offset[a] < -half[a]) offset[a] = -half[a];
        }
        landing.cell = lattice_.index(cell);
        landing.offset = offset;
        landing.velocity = velocity;
        return landing;
    }

    // Whether the host has masked any cell solid (then every path is walked).
    bool has_solid_cells() const { return solid_cells_ > 0; }

private:
    const Lattice<D>& lattice_;
    const CellArray<std::uint8_t>& solid_;
    const long& solid_cells_;
};

}  // namespace lpm
