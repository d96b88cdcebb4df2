#include "io/binning.hpp"

#include "base/error.hpp"
#include "model/displacement.hpp"

#include <algorithm>
#include <cstring>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <utility>
#include <vector>

namespace lpm {

namespace {

// Sorts `order` by key(p) < cells, keeping the input order of equal keys: a least-significant-digit
// radix sort, 11 bits a pass (linear in the particles, where a comparison sort took most of a
// realisation's time).
template <class Key>
void sort_by_cell(std::vector<std::size_t>& order, Key key, long cells) {
    constexpr int kBits = 11;
    constexpr std::size_t kBuckets = std::size_t{1} << kBits;
    std::vector<std::size_t> sorted(order.size());
    std::vector<std::size_t> start(kBuckets);
    for (int shift = 0; cells > 1 && (static_cast<std::size_t>(cells - 1) >> shift) != 0; shift += kBits) {
        std::fill(start.begin(), start.end(), std::size_t{0});
        for (std::size_t p : order) ++start[(key(p) >> shift) & (kBuckets - 1)];
        std::size_t total = 0;
        for (std::size_t& bucket : start) total += std::exchange(bucket, total);
        for (std::size_t p : order) sorted[start[(key(p) >> shift) & (kBuckets - 1)]++] = p;
        order.swap(sorted);
    }
}

// The lumps that host particles make in this box's cells (every particle is checked; those of
// other boxes are left to them), and how many particles they add to the whole lattice. Each
// particle's cell and offset are kept between the check and the sums (24 bytes a particle in
// 2-D; with its velocity and weight as well, 48): the sums read those from the host's arrays.
template <int D>
std::vector<PlacedLump<D>> bin(const Simulation<D>& simulation, std::size_t count, const double* const* position,
                               const double* const* velocity, const double* weight, double& added) {
    const Lattice<D>& lattice = simulation.lattice();
    const Box<D>& box = simulation.box();
    const bool track_normal = simulation.tracks_normal();
    // every entry is written below (no zeroing pass)
    std::unique_ptr<long[]> placed(new long[count]);  // this box's cell, or -1
    std::unique_ptr<Vec<D>[]> offsets(new Vec<D>[count]);
    const auto weight_of = [weight](std::size_t p) { return weight ? weight[p] : 1.0; };
    const char* axis_name = "xyz";
    added = 0;
    std::size_t mine = 0;
    for (std::size_t p = 0; p < count; ++p) {
        const double w = weight_of(p);
        if (!(std::isfinite(w) && w > 0)) fail(Errc::invalid_value, "parcel ", p, ": weight ", w, " must be finite and > 0");
        added += w;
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
            double index = exact_floor((x - low) / lattice.spacing[a]);
            index = std::min(std::max(index, 0.0), static_cast<double>(lattice.cells[a] - 1));
            cell[a] = static_cast<long>(index);
            double offset = x - lattice.centre(a, cell[a]);
            const double half = 0.5 * lattice.spacing[a];
            if (offset >= half) offset = below(half);  // rounding on the wrong side of a face
            if (offset < -half) offset = -half;
            offsets[p][a] = offset;
        }
        const long global = lattice.index(cell);
        if (simulation.host().solid[static_cast<std::size_t>(global)])
            fail(Errc::outside_lattice, "particle ", p, " is in solid cell ", global);
        placed[p] = box.local_index(global);  // -1: another box's
        mine += placed[p] >= 0;
    }
    // group by cell, keeping input order within a cell
    std::vector<std::size_t> order;
    order.reserve(mine);
    for (std::size_t p = 0; p < count; ++p)
        if (placed[p] >= 0) order.push_back(p);
    sort_by_cell(order, [&](std::size_t p) { return static_cast<std::size_t>(placed[p]); }, box.size());

    std::vector<PlacedLump<D>> results;
    const Vec<D> half = 0.5 * lattice.spacing;
    const LumpState<D>& lumps = simulation.state().lumps;
    for (std::size_t first = 0; first < mine;) {
        const long cell = placed[order[first]];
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
        for (; last < mine && placed[order[last]] == cell; ++last) {
            const std::size_t p = order[last];
            Vec<D> v;
            for (int a = 0; a < D; ++a) v[a] = velocity[a][p];
            const double w = weight_of(p);
            sums.add(w, v, offsets[p]);
            if (track_normal) normal.add(w, offsets[p]);
        }
        const LumpMoments<D> lump = finish(sums, half);
        if (!std::isfinite(lump.rms_speed) || !lump.covariance.allFinite() || !std::isfinite(lump.count))
            fail(Errc::numerical, "binning the particles of cell ", box.global_index(cell),
                 " overflows (velocities too large to square)");
        results.push_back({cell, lump, track_normal ? normal.normal(sums) : Vec<D>::Zero()});
        first = last;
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
