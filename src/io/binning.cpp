#include "io/binning.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

namespace lpm {

template <int D>
void add_particles(Simulation<D>& simulation, std::size_t count, const double* const* position,
                   const double* const* velocity, const double* weight) {
    if (count == 0) return;
    const Lattice<D>& lattice = simulation.lattice();
    const bool track_normal = simulation.tracks_normal();
    struct Placed {
        long cell;
        double weight;
        Vec<D> offset;
        Vec<D> velocity;
    };
    std::vector<Placed> placed(count);
    const char* axis_name = "xyz";
    double added = 0;
    for (std::size_t p = 0; p < count; ++p) {
        placed[p].weight = weight ? weight[p] : 1.0;
        if (!(std::isfinite(placed[p].weight) && placed[p].weight > 0))
            fail(Errc::invalid_value, "parcel ", p, ": weight ", placed[p].weight, " must be finite and > 0");
        added += placed[p].weight;
        std::array<long, D> cell{};
        for (int a = 0; a < D; ++a) {
            const double x = position[a][p];
            const double v = velocity[a][p];
            if (!std::isfinite(x) || !std::isfinite(v))
                fail(Errc::invalid_value, "particle ", p, ": ", axis_name[a], " = ", x, ", v", axis_name[a],
                     " = ", v, " (positions and velocities must be finite)");
            const double low = lattice.origin[a];
            const double high = low + static_cast<double>(lattice.cells[a]) * lattice.spacing[a];
            if (!(x >= low && x < high))
                fail(Errc::outside_lattice, "particle ", p, " at ", axis_name[a], " = ", x,
                     " is outside the lattice [", low, ", ", high, ")");
            double index = std::floor((x - low) / lattice.spacing[a]);
            index = std::min(std::max(index, 0.0), static_cast<double>(lattice.cells[a] - 1));
            cell[a] = static_cast<long>(index);
            double offset = x - lattice.centre(a, cell[a]);
            const double half = 0.5 * lattice.spacing[a];
            if (offset >= half) offset = below(half);  // rounding on the wrong side of a face
            if (offset < -half) offset = -half;
            placed[p].offset[a] = offset;
            placed[p].velocity[a] = v;
        }
        placed[p].cell = lattice.index(cell);
        if (simulation.host().solid[placed[p].cell])
            fail(Errc::outside_lattice, "particle ", p, " is in solid cell ", placed[p].cell);
    }
    // group by cell, keeping input order within a cell
    std::vector<std::size_t> order(count);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return placed[a].cell < placed[b].cell; });

    std::vector<PlacedLump<D>> results;
    const Vec<D> half = 0.5 * lattice.spacing;
    const LumpState<D>& lumps = simulation.state().lumps;
    for (std::size_t first = 0; first < count;) {
        const long cell = placed[order[first]].cell;
        PieceSums<D> sums;
        NormalSums<D> normal;
        // what the cell holds comes first: its quasi-particles, at its offset
        const Vec<D> held_offset = lumps.get(lumps.offset, cell);
        for (int k = 0; k < lumps.slots; ++k) {
            const double particles = lumps.count[cell] * lumps.fraction[lumps.slot(cell, k)];
            sums.add(particles, lumps.quasi(cell, k), held_offset);
            if (track_normal) normal.add(particles, held_offset);
        }
        std::size_t last = first;
        for (; last < count && placed[order[last]].cell == cell; ++last) {
            const Placed& piece = placed[order[last]];
            sums.add(piece.weight, piece.velocity, piece.offset);
            if (track_normal) normal.add(piece.weight, piece.offset);
        }
        const LumpMoments<D> lump = finish(sums, half);
        if (!std::isfinite(lump.rms_speed) || !lump.covariance.allFinite() || !std::isfinite(lump.count))
            fail(Errc::numerical, "binning the particles of cell ", cell, " overflows (velocities too large to square)");
        results.push_back({cell, lump, track_normal ? normal.normal(sums) : Vec<D>::Zero()});
        first = last;
    }
    simulation.place_lumps(results, added);
}

template void add_particles<2>(Simulation<2>&, std::size_t, const double* const*, const double* const*,
                               const double*);
template void add_particles<3>(Simulation<3>&, std::size_t, const double* const*, const double* const*,
                               const double*);

}  // namespace lpm
