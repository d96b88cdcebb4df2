#include "io/binning.hpp"

#include "base/batch_loops.hpp"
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

// The lattice along one axis, read once (the sums' stores could alias it).
struct Axis {
    double low, high, spacing, half, below_half;
    long last;
};

// A chunk of particles located at once: each one's weight, its cell's global index (exact in a
// double), its offset from the cell's centre, and 1 where it cannot be binned (a weight, a
// position or a velocity refused: bin() then says why, in input order).
template <int D>
struct ParticleChunk {
    static constexpr int kSize = 64;
    double weight[kSize], index[kSize], offset[D][kSize], refused[kSize];
};

// The cells and offsets of particles [first, first + size), in a loop the compiler vectorises
// (this file is compiled with -fno-math-errno -fno-trapping-math, so that a selection is a
// blend; no value changes). The cell's index on an axis is the truncation of q = (x - x0)/h,
// 0 <= q < 2^52, which is its floor (base/batch_loops.hpp), the same as through a long.

template <int D>
LPM_HOT_INLINE void locate_chunk(ParticleChunk<D>& chunk, std::size_t first, int size, const std::array<Axis, D>& axes,
                                 const std::array<double, D>& stride, const double* const* position,
                                 const double* const* velocity, const double* weight) {
    for (int j = 0; j < size; ++j) chunk.weight[j] = weight ? weight[first + j] : 1.0;
    // locals, per axis (a conversion or a load through a pointer inside stops the vectoriser)
    double low[D], high[D], spacing[D], half[D], below_half[D], last[D];
    const double* x_of[D];
    const double* v_of[D];
    for (int a = 0; a < D; ++a) {
        low[a] = axes[a].low;
        high[a] = axes[a].high;
        spacing[a] = axes[a].spacing;
        half[a] = axes[a].half;
        below_half[a] = axes[a].below_half;
        last[a] = static_cast<double>(axes[a].last);
        x_of[a] = position[a] + first;
        v_of[a] = velocity[a] + first;
    }
    LPM_SIMD
    for (int j = 0; j < size; ++j) {
        const double w = chunk.weight[j];
        double refused = ((w - w == 0) & (w > 0)) ? 0.0 : 1.0;  // finite and positive
        double index = 0;
        LPM_UNROLL
        for (int a = 0; a < D; ++a) {
            const double x = x_of[a][j], v = v_of[a][j];
            const bool inside = (x >= low[a]) & (x < high[a]);
            refused += (inside & (v - v == 0)) ? 0.0 : 1.0;
            // x - x0 >= 0, so truncation is the floor; rounding may give the last cell + 1
            const double quotient = inside ? (x - low[a]) / spacing[a] : 0.0;
            const double cell = std::min(floor_below_2_52(quotient), last[a]);
            const double offset = x - (low[a] + (cell + 0.5) * spacing[a]);  // from the centre (Lattice::centre)
            const double below = offset >= half[a] ? below_half[a] : offset;  // rounding on the wrong side of a face
            chunk.offset[a][j] = below < -half[a] ? -half[a] : below;
            index += cell * stride[a];
        }
        chunk.index[j] = index;
        chunk.refused[j] = refused;
    }
}

template <int D>
LPM_TARGET_AVX2 void locate_chunk_avx2(ParticleChunk<D>& chunk, std::size_t first, int size,
                                       const std::array<Axis, D>& axes, const std::array<double, D>& stride,
                                       const double* const* position, const double* const* velocity,
                                       const double* weight) {
    locate_chunk<D>(chunk, first, size, axes, stride, position, velocity, weight);
}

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
    std::array<Axis, D> axes;
    std::array<double, D> stride;  // Lattice::index's, exact in a double for any lattice we allocate
    for (int a = 0; a < D; ++a) {
        const double low = lattice.origin[a], h = lattice.spacing[a];
        axes[a] = {low, low + static_cast<double>(lattice.cells[a]) * h, h, 0.5 * h, below(0.5 * h), lattice.cells[a] - 1};
        stride[a] = a == 0 ? 1.0 : stride[a - 1] * static_cast<double>(lattice.cells[a - 1]);
    }
    // Why particle p's position or velocity cannot be binned, checked in the order of the messages
    // (out of line: locate_chunk tests every axis at once, and this runs only when one fails).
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
        // one particle into its cell's sums: what the cell holds comes first, its quasi-particles at its offset
        // (a state with no occupied cell holds nothing: its arrays are not read, nor their pages touched)
        const bool holds_lumps = !lumps.occupied.empty();
        const auto collect = [&](long global, double w, const Vec<D>& v, const Vec<D>& offset) {
            const long local = box.local_index(global);
            if (local < 0) return;  // another box's
            if (holds_lumps && !sums.is_reached(local)) {
                const Vec<D> held_offset = lumps.get(lumps.offset, local);
                for (int k = 0; k < lumps.slots; ++k)
                    sums.collect(local, lumps.count[local] * lumps.fraction[lumps.slot(local, k)], lumps.quasi(local, k),
                                 held_offset);
            }
            sums.collect(local, w, v, offset);
        };
        ParticleChunk<D> chunk;
        const bool avx2 = has_avx2();
        for (std::size_t p = 0; p < count; p += ParticleChunk<D>::kSize) {
            const int size = static_cast<int>(std::min<std::size_t>(ParticleChunk<D>::kSize, count - p));
            if (avx2) locate_chunk_avx2<D>(chunk, p, size, axes, stride, position, velocity, weight);
            else locate_chunk<D>(chunk, p, size, axes, stride, position, velocity, weight);
            for (int j = 0; j < size; ++j) {  // in input order: the first refusal is the one reported
                const std::size_t particle = p + static_cast<std::size_t>(j);
                const double w = chunk.weight[j];
                if (chunk.refused[j] != 0) {
                    if (!(std::isfinite(w) && w > 0))
                        fail(Errc::invalid_value, "parcel ", particle, ": weight ", w, " must be finite and > 0");
                    refuse(particle);
                }
                added += w;
                const long global = static_cast<long>(chunk.index[j]);
                if (solid[global]) fail(Errc::outside_lattice, "particle ", particle, " is in solid cell ", global);
                Vec<D> v, offset;
                for (int a = 0; a < D; ++a) {
                    v[a] = velocity[a][particle];
                    offset[a] = chunk.offset[a][j];
                }
                collect(global, w, v, offset);
            }
        }
        const Vec<D> half = 0.5 * lattice.spacing;
        results.reserve(sums.reached_cells());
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
