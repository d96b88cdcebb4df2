#include "io/binning.hpp"

#include "base/error.hpp"
#include "model/displacement.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <cmath>
#include <vector>

namespace lpm {

namespace {

// The lumps that host particles make in this box's cells (every particle is checked; those of
// other boxes are left to them), and how many particles they add to the whole lattice. Each
// particle goes straight into its cell's sums in the (idle) recombiner, in input order, after
// what the cell holds, which enters when the cell's first particle arrives: the order a sort by
// cell gave, with no per-particle storage and no sort. The sums are left zero, on failure too.
template <int D>
std::vector<PlacedLump<D>> bin(Simulation<D>& simulation, std::size_t count, const double* const* position,
                               const double* const* velocity, const double* weight, double& added) {
    const Lattice<D>& lattice = simulation.lattice();
    const Box<D>& box = simulation.box();
    const bool track_normal = simulation.tracks_normal();
    const LumpState<D>& lumps = simulation.state().lumps;
    Recombiner<D>& sums = simulation.idle_recombiner();
    const char* axis_name = "xyz";
    struct Axis {  // the lattice along one axis, read once (the sums' stores could alias it)
        double low, high, spacing, half, below_half;
        long last;
    };
    std::array<Axis, D> axes;
    for (int a = 0; a < D; ++a) {
        const double low = lattice.origin[a], h = lattice.spacing[a];
        axes[a] = {low, low + static_cast<double>(lattice.cells[a]) * h, h, 0.5 * h, below(0.5 * h), lattice.cells[a] - 1};
    }
    // Why particle p cannot be binned, checked in the order of the messages (out of line: the
    // loop below tests every axis at once and calls this only when one fails).
    const auto refuse = [&](std::size_t p) LPM_COLD_LAMBDA {
        for (int a = 0; a < D; ++a) {
            const double x = position[a][p], v = velocity[a][p];
            if (!std::isfinite(x) || !std::isfinite(v))
                fail(Errc::invalid_value, "particle ", p, ": ", axis_name[a], " = ", x, ", v", axis_name[a],
                     " = ", v, " (positions and velocities must be finite)");
            if (!(x >= axes[a].low && x < axes[a].high))
                fail(Errc::outside_lattice, "particle ", p, " at ", axis_name[a], " = ", x,
                     " is outside the lattice [", axes[a].low, ", ", axes[a].high, ")");
        }
        fail(Errc::internal, "particle ", p, " was refused without a reason");
    };
    const std::uint8_t* solid = simulation.host().solid.data();
    std::vector<PlacedLump<D>> results;
    try {
        added = 0;
        for (std::size_t p = 0; p < count; ++p) {
            const double w = weight ? weight[p] : 1.0;
            if (!(std::isfinite(w) && w > 0)) fail(Errc::invalid_value, "parcel ", p, ": weight ", w, " must be finite and > 0");
            added += w;
            std::array<long, D> cell{};
            Vec<D> offset, v;
            bool usable = true;  // inside the lattice (so finite) with a finite velocity, on every axis
            for (int a = 0; a < D; ++a) {
                const Axis& axis = axes[a];
                const double x = position[a][p];
                v[a] = velocity[a][p];
                const bool inside = x >= axis.low && x < axis.high;
                usable &= inside & std::isfinite(v[a]);
                if (!inside) break;
                // x - x0 >= 0, so truncation is the floor; rounding may give the last cell + 1
                cell[a] = std::min(static_cast<long>((x - axis.low) / axis.spacing), axis.last);
                const double index = static_cast<double>(cell[a]);
                offset[a] = x - (axis.low + (index + 0.5) * axis.spacing);  // from the centre (Lattice::centre)
                if (offset[a] >= axis.half) offset[a] = axis.below_half;  // rounding on the wrong side of a face
                if (offset[a] < -axis.half) offset[a] = -axis.half;
            }
            if (!usable) refuse(p);
            const long global = lattice.index(cell);
            if (solid[global])
                fail(Errc::outside_lattice, "particle ", p, " is in solid cell ", global);
            const long local = box.local_index(global);
            if (local < 0) continue;  // another box's
            if (!sums.is_reached(local)) {  // what the cell holds comes first: its quasi-particles, at its offset
                const Vec<D> held_offset = lumps.get(lumps.offset, local);
                for (int k = 0; k < lumps.slots; ++k)
                    sums.collect(local, lumps.count[local] * lumps.fraction[lumps.slot(local, k)], lumps.quasi(local, k),
                                 held_offset);
            }
            sums.collect(local, w, v, offset);
        }
        const Vec<D> half = 0.5 * lattice.spacing;
        sums.drain([&](long cell, const PieceSums<D>& cell_sums, const NormalSums<D>& normal) {
            const LumpMoments<D> lump = finish(cell_sums, half);
            if (!std::isfinite(lump.rms_speed) || !lump.covariance.allFinite() || !std::isfinite(lump.count))
                fail(Errc::numerical, "binning the particles of cell ", box.global_index(cell),
                     " overflows (velocities too large to square)");
            results.push_back({cell, lump, track_normal ? normal.normal(cell_sums) : Vec<D>::Zero()});
        });
    } catch (...) {
        sums.forget();
        throw;
    }
    return results;
}

}  // namespace

template <int D>
void add_particles(Simulation<D>& simulation, std::size_t count, const double* const* position,
                   const double* const* velocity, const double* weight) {
    Transport<D>& transport = simulation.transport();
    if (!transport.distributed()) {
        if (count == 0) return;
        double added = 0;
        const std::vector<PlacedLump<D>> results = bin(simulation, count, position, velocity, weight, added);
        return simulation.place_lumps(results, added);
    }
    // collective: the serial call on every rank's particles, concatenated in rank order
    std::vector<double> mine;
    mine.reserve(count * (2 * D + 1));
    for (int a = 0; a < D; ++a) mine.insert(mine.end(), position[a], position[a] + count);
    for (int a = 0; a < D; ++a) mine.insert(mine.end(), velocity[a], velocity[a] + count);
    for (std::size_t p = 0; p < count; ++p) mine.push_back(weight ? weight[p] : 1.0);
    std::vector<std::uint8_t> bytes(mine.size() * sizeof(double)), all;
    if (!mine.empty()) std::memcpy(bytes.data(), mine.data(), bytes.size());
    std::vector<std::size_t> sizes;
    transport.all_gather(bytes, all, &sizes);
    std::size_t total = 0;
    for (std::size_t size : sizes) total += size / sizeof(double) / (2 * D + 1);
    if (total == 0) return;
    // column by column: positions, velocities, weights, each over every rank's particles
    std::vector<double> columns((2 * D + 1) * total);
    std::size_t at = 0, offset = 0;
    for (std::size_t size : sizes) {
        const std::size_t n = size / sizeof(double) / (2 * D + 1);
        for (int k = 0; k < 2 * D + 1; ++k)
            std::memcpy(columns.data() + static_cast<std::size_t>(k) * total + at,
                        all.data() + offset + static_cast<std::size_t>(k) * n * sizeof(double), n * sizeof(double));
        at += n;
        offset += size;
    }
    const double* positions[3] = {nullptr, nullptr, nullptr};
    const double* velocities[3] = {nullptr, nullptr, nullptr};
    for (int a = 0; a < D; ++a) {
        positions[a] = columns.data() + static_cast<std::size_t>(a) * total;
        velocities[a] = columns.data() + static_cast<std::size_t>(D + a) * total;
    }
    const double* weights = columns.data() + static_cast<std::size_t>(2 * D) * total;
    double added = 0;
    std::vector<PlacedLump<D>> results;
    collectively(transport, [&] { results = bin(simulation, total, positions, velocities, weights, added); });
    simulation.place_lumps(results, added);
}

template void add_particles<2>(Simulation<2>&, std::size_t, const double* const*, const double* const*,
                               const double*);
template void add_particles<3>(Simulation<3>&, std::size_t, const double* const*, const double* const*,
                               const double*);

}  // namespace lpm
