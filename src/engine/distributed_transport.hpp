// The transport of one box of a distributed lattice, over a Communicator (engine/communicator.hpp):
// pieces go to the rank that owns their target cell however far they jump (one message per
// rank that receives any), exact sums travel as integer words, and a failure on one rank
// becomes every rank's failure. Owned by the simulation; destroying it is collective.
#pragma once

#include "engine/box.hpp"
#include "engine/communicator.hpp"
#include "engine/transport.hpp"

#include <array>
#include <memory>
#include <vector>

namespace lpm {

template <int D>
class DistributedTransport final : public Transport<D> {
public:
    // `boxes`: every rank's box, in rank order (a checked tiling of the lattice).
    DistributedTransport(std::shared_ptr<Communicator> communicator, std::vector<Box<D>> boxes);

    bool distributed() const override { return true; }
    int rank() const override { return communicator_->rank(); }
    int ranks() const override { return communicator_->size(); }
    void exchange_pieces(std::vector<Piece<D>>& leaving, std::vector<Piece<D>>& arriving) override;
    void sum_words(std::vector<std::int64_t>& words) override;
    const Error* agree(const Error* local, long key) override;
    void all_gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                    std::vector<std::size_t>* sizes) override;
    void gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                std::vector<std::size_t>* sizes) override;
    void broadcast(std::vector<std::uint8_t>& bytes) override;

    const Box<D>& box() const { return boxes_[static_cast<std::size_t>(rank())]; }
    const std::vector<Box<D>>* boxes() const override { return &boxes_; }
    const Communicator& communicator() const { return *communicator_; }
    // The rank whose box holds global cell `cell`.
    int owner(long cell) const override;
    void exchange_bytes(const std::vector<std::vector<std::uint8_t>>& send,
                        std::vector<std::vector<std::uint8_t>>& recv) override {
        communicator_->exchange(send, recv);
    }
    void min_words(std::vector<std::int64_t>& words) override { communicator_->min(words.data(), words.size()); }
    double retained_bytes() const override {
        double bytes = 0;
        for (const auto* messages : {&send_, &receive_})
            for (const auto& message : *messages) bytes += static_cast<double>(message.capacity());
        return bytes;
    }

private:
    std::shared_ptr<Communicator> communicator_;
    std::vector<Box<D>> boxes_;
    // owner lookup: the boxes' faces cut each axis into slabs; a table over the slabs' product
    // gives the owner (where it is small enough, as for any grid of boxes), else a scan
    std::array<std::vector<long>, D> cuts_;
    std::vector<int> owner_table_;
    std::unique_ptr<Error> agreed_;
    std::vector<std::vector<std::uint8_t>> send_, receive_;
};

// The failure every rank reports when `local` is this rank's (or nullptr): that with the lowest
// `key` (a global cell), then the lowest rank; nullptr where no rank failed. Collective.
std::unique_ptr<Error> agree_over(Communicator& communicator, const Error* local, long key);

// Checks that `boxes` tile a lattice of `cells` exactly (same answer on every rank, since every
// rank checks the same list).
template <int D>
void check_tiling(const std::vector<Box<D>>& boxes, const std::array<long, D>& cells);

// A balanced tiling of the lattice for `ranks` ranks: a grid of boxes whose counts per axis
// divide `ranks` with the cut closest to the lattice's shape.
template <int D>
std::vector<Box<D>> balanced_tiling(const Lattice<D>& lattice, int ranks);

}  // namespace lpm
