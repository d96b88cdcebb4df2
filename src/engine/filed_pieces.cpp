// The pieces a band filed (those that left their block, and on a distributed lattice those that
// arrived from other boxes) added to the sums in the canonical order of engine/schedule.hpp.
#include "engine/schedule.hpp"

#include <algorithm>

namespace lpm {

// The filed pieces of band t in the canonical order: a counting sort by target (linear; the
// comparison sort of every piece made a box cut across x 2.3 times slower per cell), then each
// target's few pieces by (own block first, source, sequence). They were filed by source within
// each band and each sending box, so a target's group is nearly in order already.
template <int D>
const std::vector<const typename Schedule<D>::Keyed*>& Schedule<D>::sort_filed(int t, const std::vector<Keyed>& order) {
    const std::size_t mine = static_cast<std::size_t>(t);
    const long first = band_begin(t), cells = band_begin(t + 1) - first;
    std::vector<std::size_t>& start = group_start_[mine].value;
    std::vector<const Keyed*>& sorted = sorted_[mine].value;
    start.assign(static_cast<std::size_t>(cells) + 1, 0);
    for (const Keyed& keyed : order) ++start[static_cast<std::size_t>(keyed.target - first) + 1];
    for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    sorted.resize(order.size());
    for (const Keyed& keyed : order) sorted[start[static_cast<std::size_t>(keyed.target - first)]++] = &keyed;
    const auto by_key = [](const Keyed* a, const Keyed* b) { return *a < *b; };
    for (std::size_t begin = 0, end = 0; begin < sorted.size(); begin = end) {
        for (end = begin + 1; end < sorted.size() && sorted[end]->target == sorted[begin]->target;) ++end;
        if (end - begin > 32) {
            std::sort(sorted.begin() + static_cast<std::ptrdiff_t>(begin), sorted.begin() + static_cast<std::ptrdiff_t>(end), by_key);
            continue;
        }
        for (std::size_t i = begin + 1; i < end; ++i)  // insertion: the group is short and nearly sorted
            for (std::size_t j = i; j > begin && by_key(sorted[j], sorted[j - 1]); --j) std::swap(sorted[j], sorted[j - 1]);
    }
    return sorted;
}

// The filed pieces of band t added to its sums in the canonical order.
template <int D>
void Schedule<D>::collect_band(int t, Recombiner<D>& recombiner) {
    const std::size_t mine = static_cast<std::size_t>(t);
    const std::size_t bands = static_cast<std::size_t>(bands_);
    try {
        if (!distributed_) {
            for (std::size_t source = 0; source < bands; ++source)
                for (const Piece<D>& piece : pieces_[source * bands + mine].value)
                    recombiner.collect(piece.cell, piece.particles, piece.velocity, piece.offset);
        } else {
            std::vector<Keyed>& order = order_[mine].value;
            order.clear();
            std::size_t sequence = 0;
            auto file = [&](const Piece<D>& piece) {
                const long target = box_.global_index(piece.cell);
                order.push_back({piece.cell, target / block_ != piece.source / block_, piece.source, sequence++, &piece});
            };
            for (std::size_t source = 0; source < bands; ++source)
                for (const Piece<D>& piece : pieces_[source * bands + mine].value) file(piece);
            for (const Piece<D>& piece : arriving_)
                if (band_of(piece.cell) == mine) file(piece);
            for (const Keyed* keyed : sort_filed(t, order))
                recombiner.collect(keyed->target, keyed->piece->particles, keyed->piece->velocity, keyed->piece->offset);
        }
    } catch (...) {
        keep_failure(mine, box_.global_index(band_begin(t)));
    }
}

template const std::vector<const Schedule<2>::Keyed*>& Schedule<2>::sort_filed(int, const std::vector<Keyed>&);
template const std::vector<const Schedule<3>::Keyed*>& Schedule<3>::sort_filed(int, const std::vector<Keyed>&);
template void Schedule<2>::collect_band(int, Recombiner<2>&);
template void Schedule<3>::collect_band(int, Recombiner<3>&);

}  // namespace lpm
