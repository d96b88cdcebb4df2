#include "engine/distributed_transport.hpp"

#include "base/bytes.hpp"

#include <algorithm>
#include <exception>
#include <limits>
#include <string>

namespace lpm {
namespace {

template <int D>
constexpr std::size_t kPieceBytes = sizeof(long) * 2 + sizeof(double) * (1 + 2 * D);

}  // namespace

template <int D>
DistributedTransport<D>::DistributedTransport(std::shared_ptr<Communicator> communicator, std::vector<Box<D>> boxes)
    : communicator_(std::move(communicator)), boxes_(std::move(boxes)) {
    const std::size_t ranks = boxes_.size();
    send_.resize(ranks);
    receive_.resize(ranks);
    double table = 1;
    for (int a = 0; a < D; ++a) {
        std::vector<long>& cuts = cuts_[a];
        for (const Box<D>& box : boxes_) {
            cuts.push_back(box.lo[a]);
            cuts.push_back(box.lo[a] + box.extent[a]);
        }
        std::sort(cuts.begin(), cuts.end());
        cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
        table *= static_cast<double>(cuts.size() - 1);
    }
    if (table <= 16.0 * static_cast<double>(ranks) + 4096) {
        owner_table_.assign(static_cast<std::size_t>(table), -1);
        for (std::size_t r = 0; r < ranks; ++r) {
            const Box<D>& box = boxes_[r];
            if (box.size() == 0) continue;
            std::array<std::size_t, D> first{}, last{};
            for (int a = 0; a < D; ++a) {
                const std::vector<long>& cuts = cuts_[a];
                first[a] = static_cast<std::size_t>(std::lower_bound(cuts.begin(), cuts.end(), box.lo[a]) - cuts.begin());
                last[a] = static_cast<std::size_t>(
                    std::lower_bound(cuts.begin(), cuts.end(), box.lo[a] + box.extent[a]) - cuts.begin());
            }
            std::array<std::size_t, D> slab = first;
            for (;;) {
                std::size_t index = 0;
                for (int a = D - 1; a >= 0; --a) index = index * (cuts_[a].size() - 1) + slab[a];
                owner_table_[index] = static_cast<int>(r);
                int a = 0;
                while (a < D && ++slab[a] >= last[a]) {
                    slab[a] = first[a];
                    ++a;
                }
                if (a == D) break;
            }
        }
    }
}

template <int D>
int DistributedTransport<D>::owner(long cell) const {
    const std::array<long, D>& cells = boxes_.front().lattice;
    std::array<long, D> at{};
    for (int a = 0; a < D; ++a) {
        at[a] = cell % cells[a];
        cell /= cells[a];
    }
    if (!owner_table_.empty()) {
        std::size_t index = 0;
        for (int a = D - 1; a >= 0; --a) {
            const std::vector<long>& cuts = cuts_[a];
            const std::size_t slab = static_cast<std::size_t>(std::upper_bound(cuts.begin(), cuts.end(), at[a]) - cuts.begin()) - 1;
            index = index * (cuts.size() - 1) + slab;
        }
        return owner_table_[index];
    }
    for (std::size_t r = 0; r < boxes_.size(); ++r) {
        const Box<D>& box = boxes_[r];
        bool inside = true;
        for (int a = 0; a < D; ++a) inside = inside && at[a] >= box.lo[a] && at[a] < box.lo[a] + box.extent[a];
        if (inside) return static_cast<int>(r);
    }
    return -1;
}

template <int D>
void DistributedTransport<D>::exchange_pieces(std::vector<Piece<D>>& leaving, std::vector<Piece<D>>& arriving) {
    for (auto& message : send_) message.clear();
    // a failure here must not keep this rank out of the exchange: the others would wait for it
    std::exception_ptr failed;
    try {
        for (const Piece<D>& piece : leaving) {
            const int to = owner(piece.cell);
            if (to < 0 || to == rank()) fail(Errc::internal, "a piece for cell ", piece.cell, " has no other owner");
            std::vector<std::uint8_t>& out = send_[static_cast<std::size_t>(to)];
            put(out, piece.cell);
            put(out, piece.source);
            put(out, piece.particles);
            for (int a = 0; a < D; ++a) put(out, piece.velocity[a]);
            for (int a = 0; a < D; ++a) put(out, piece.offset[a]);
        }
    } catch (...) {
        failed = std::current_exception();
        for (auto& message : send_) std::vector<std::uint8_t>().swap(message);
    }
    communicator_->exchange(send_, receive_);
    if (failed) std::rethrow_exception(failed);  // this rank only: the schedule agrees on it
    arriving.clear();
    const Box<D>& mine = box();
    for (const auto& message : receive_) {  // in rank order: sources ascend within each
        const std::uint8_t* in = message.data();
        for (std::size_t n = message.size() / kPieceBytes<D>; n > 0; --n) {
            Piece<D> piece;
            piece.cell = mine.local_index(take<long>(in));
            piece.source = take<long>(in);
            piece.particles = take<double>(in);
            for (int a = 0; a < D; ++a) piece.velocity[a] = take<double>(in);
            for (int a = 0; a < D; ++a) piece.offset[a] = take<double>(in);
            if (piece.cell < 0) fail(Errc::internal, "a piece arrived for a cell outside this box");
            arriving.push_back(piece);
        }
    }
}

template <int D>
void DistributedTransport<D>::sum_words(std::vector<std::int64_t>& words) {
    communicator_->sum(words.data(), words.size());
}

std::unique_ptr<Error> agree_over(Communicator& communicator, const Error* local, long key) {
    // the common case in one small reduction (log P): did any rank fail?
    std::int64_t lowest = local ? static_cast<std::int64_t>(key) : std::numeric_limits<std::int64_t>::max();
    communicator.min(&lowest, 1);
    if (lowest == std::numeric_limits<std::int64_t>::max()) return nullptr;
    // a failure: every rank's record, so that every rank picks the same one (rare: O(P) is fine)
    std::vector<std::uint8_t> mine, all;
    std::vector<std::size_t> sizes;
    put(mine, static_cast<std::uint8_t>(local != nullptr));
    if (local) {
        put(mine, key);
        put(mine, static_cast<std::int32_t>(local->code()));
        const std::string message = local->what();
        put(mine, static_cast<std::uint64_t>(message.size()));
        mine.insert(mine.end(), message.begin(), message.end());
    }
    communicator.all_gather(mine, all, sizes);
    std::unique_ptr<Error> agreed;
    long best = std::numeric_limits<long>::max();
    const std::uint8_t* in = all.data();
    for (std::size_t r = 0; r < sizes.size(); ++r) {
        const std::uint8_t* next = in + sizes[r];
        if (take<std::uint8_t>(in) != 0) {
            const long at = take<long>(in);
            const auto code = static_cast<Errc>(take<std::int32_t>(in));
            const auto length = take<std::uint64_t>(in);
            if (!agreed || at < best) {  // the lowest cell, then the lowest rank
                agreed = std::make_unique<Error>(code, std::string(reinterpret_cast<const char*>(in), length));
                best = at;
            }
        }
        in = next;
    }
    return agreed;
}

template <int D>
const Error* DistributedTransport<D>::agree(const Error* local, long key) {
    agreed_ = agree_over(*communicator_, local, key);
    return agreed_.get();
}

template <int D>
void DistributedTransport<D>::all_gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                                         std::vector<std::size_t>* sizes) {
    std::vector<std::size_t> each;
    communicator_->all_gather(mine, all, each);
    if (sizes) *sizes = std::move(each);
}

template <int D>
void DistributedTransport<D>::gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                                     std::vector<std::size_t>* sizes) {
    std::vector<std::size_t> each;
    communicator_->gather(mine, all, each);
    if (sizes) *sizes = std::move(each);
}

template <int D>
void DistributedTransport<D>::broadcast(std::vector<std::uint8_t>& bytes) {
    communicator_->broadcast(bytes);
}

template <int D>
void check_tiling(const std::vector<Box<D>>& boxes, const std::array<long, D>& cells) {
    const char* axes = "xyz";
    double total = 0, lattice_cells = 1;
    for (int a = 0; a < D; ++a) lattice_cells *= static_cast<double>(cells[a]);
    for (std::size_t r = 0; r < boxes.size(); ++r) {
        const Box<D>& box = boxes[r];
        for (int a = 0; a < D; ++a)
            if (box.lo[a] < 0 || box.extent[a] < 0 || box.lo[a] + box.extent[a] > cells[a])
                fail(Errc::invalid_value, "rank ", r, "'s box [", box.lo[a], ", ", box.lo[a] + box.extent[a],
                     ") on axis ", axes[a], " is not within the lattice's 0..", cells[a]);
        total += static_cast<double>(box.size());
    }
    for (std::size_t r = 0; r < boxes.size(); ++r) {
        if (boxes[r].size() == 0) continue;
        for (std::size_t s = r + 1; s < boxes.size(); ++s) {
            if (boxes[s].size() == 0) continue;
            bool overlap = true;
            for (int a = 0; a < D; ++a)
                overlap = overlap && boxes[r].lo[a] < boxes[s].lo[a] + boxes[s].extent[a] &&
                          boxes[s].lo[a] < boxes[r].lo[a] + boxes[r].extent[a];
            if (overlap) fail(Errc::invalid_value, "the boxes of ranks ", r, " and ", s, " overlap");
        }
    }
    if (total != lattice_cells)
        fail(Errc::invalid_value, "the ranks' boxes hold ", total, " cells, the lattice ", lattice_cells,
             ": they leave a gap");
}

template <int D>
std::vector<Box<D>> balanced_tiling(const Lattice<D>& lattice, int ranks) {
    // the grid p_0 x ... x p_{D-1} = ranks with the least cut surface, sum_a p_a prod_{b != a} n_b
    std::array<int, D> best{};
    double best_surface = INFINITY;
    std::array<int, D> p{};
    auto search = [&](auto&& self, int axis, int left) -> void {
        if (axis == D - 1) {
            p[axis] = left;
            double surface = 0;
            for (int a = 0; a < D; ++a) {
                double face = 1;
                for (int b = 0; b < D; ++b)
                    if (b != a) face *= static_cast<double>(lattice.cells[b]);
                surface += static_cast<double>(p[a] - 1) * face;
            }
            if (surface < best_surface) {
                best_surface = surface;
                best = p;
            }
            return;
        }
        for (int f = 1; f <= left; ++f)
            if (left % f == 0) {
                p[axis] = f;
                self(self, axis + 1, left / f);
            }
    };
    search(search, 0, ranks);
    std::vector<Box<D>> boxes(static_cast<std::size_t>(ranks));
    for (int r = 0; r < ranks; ++r) {
        std::array<long, D> lo{}, hi{};
        int rest = r;
        for (int a = 0; a < D; ++a) {  // rank order: x fastest
            const long i = rest % best[a];
            rest /= best[a];
            lo[a] = lattice.cells[a] * i / best[a];
            hi[a] = lattice.cells[a] * (i + 1) / best[a];
        }
        boxes[static_cast<std::size_t>(r)] = Box<D>::part_of(lattice, lo, hi);
    }
    return boxes;
}

template class DistributedTransport<2>;
template class DistributedTransport<3>;
template void check_tiling<2>(const std::vector<Box<2>>&, const std::array<long, 2>&);
template void check_tiling<3>(const std::vector<Box<3>>&, const std::array<long, 3>&);
template std::vector<Box<2>> balanced_tiling<2>(const Lattice<2>&, int);
template std::vector<Box<3>> balanced_tiling<3>(const Lattice<3>&, int);

}  // namespace lpm
