// Everything that crosses the box of a lattice goes through a Transport: the pieces that leave
// the box, the step's exact sums, the agreement on whether a call succeeded, and the bytes that
// collective calls gather (particles, the solid mask, checkpoints). A serial lattice is the
// whole lattice, so SerialTransport hands nothing over; a distributed lattice plugs in
// DistributedTransport (engine/distributed_transport.hpp) over a Communicator that the MPI
// library supplies, and nothing else in the engine needs to know how many boxes there are.
#pragma once

#include "base/error.hpp"
#include "base/exact_sum.hpp"
#include "engine/box.hpp"
#include "engine/piece.hpp"

#include <cstddef>
#include <array>
#include <cstdint>
#include <memory>
#include <new>
#include <vector>

namespace lpm {

template <int D>
class Transport {
public:
    virtual ~Transport() = default;
    // More than one box: the schedule then keys every piece by its source (engine/schedule.hpp).
    virtual bool distributed() const = 0;
    virtual int rank() const = 0;
    virtual int ranks() const = 0;
    // Hands over the pieces that left this box (`leaving`, in the order of their sources, target
    // cells in the global lattice's numbering) and fills `arriving` with the pieces other boxes
    // sent here (target cells in this box's numbering).
    virtual void exchange_pieces(std::vector<Piece<D>>& leaving, std::vector<Piece<D>>& arriving) = 0;
    // The words of exact sums (base/exact_sum.hpp), summed word by word over every box.
    virtual void sum_words(std::vector<std::int64_t>& words) = 0;
    // Whether every box's part of a collective call succeeded: returns the failure that every
    // box then reports (that with the lowest `key`, a global cell, then the lowest rank), or
    // nullptr. The pointer stays valid until the next call.
    virtual const Error* agree(const Error* local, long key) = 0;
    // Every box's bytes, concatenated in rank order, on every box; `sizes` (if given): each box's.
    virtual void all_gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                            std::vector<std::size_t>* sizes) = 0;
    // Every box's bytes, concatenated in rank order, on rank 0 only (elsewhere: empty).
    virtual void gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                        std::vector<std::size_t>* sizes) = 0;
    // Rank 0's bytes to every box.
    virtual void broadcast(std::vector<std::uint8_t>& bytes) = 0;
    // Every rank's box in rank order (nullptr: one box, the whole lattice).
    virtual const std::vector<Box<D>>* boxes() const { return nullptr; }
    // The rank whose box holds global cell `cell`.
    virtual int owner(long cell) const = 0;
    // send[r] to rank r (empty: none), recv[r] from rank r.
    virtual void exchange_bytes(const std::vector<std::vector<std::uint8_t>>& send,
                                std::vector<std::vector<std::uint8_t>>& recv) = 0;
    // Element-wise integer minimum over every box, in place.
    virtual void min_words(std::vector<std::int64_t>& words) = 0;
    // The bytes its message buffers keep from earlier steps (engine/memory_bound.hpp).
    virtual double retained_bytes() const { return 0; }
};

template <int D>
class SerialTransport final : public Transport<D> {
public:
    bool distributed() const override { return false; }
    int rank() const override { return 0; }
    int ranks() const override { return 1; }
    void exchange_pieces(std::vector<Piece<D>>& leaving, std::vector<Piece<D>>& arriving) override {
        // the boundaries keep every piece inside the one box (or count it out of an open side)
        if (!leaving.empty()) fail(Errc::internal, "a piece left a serial lattice's box");
        arriving.clear();
    }
    void sum_words(std::vector<std::int64_t>&) override {}
    const Error* agree(const Error* local, long) override { return local; }
    void all_gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                    std::vector<std::size_t>* sizes) override {
        all = mine;
        if (sizes) sizes->assign(1, mine.size());
    }
    void gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                std::vector<std::size_t>* sizes) override {
        all_gather(mine, all, sizes);
    }
    void broadcast(std::vector<std::uint8_t>&) override {}
    int owner(long) const override { return 0; }
    void exchange_bytes(const std::vector<std::vector<std::uint8_t>>& send,
                        std::vector<std::vector<std::uint8_t>>& recv) override {
        recv = send;
    }
    void min_words(std::vector<std::int64_t>&) override {}
};

// Exact sums (base/exact_sum.hpp) summed over every box, in place: an integer sum of their words,
// so the result has the same bits for any tiling. Collective; nothing to do on one box.
template <int D, std::size_t N>
void sum_over_boxes(Transport<D>& transport, std::array<ExactSum, N>& sums) {
    if (!transport.distributed()) return;
    std::vector<std::int64_t> words;
    words.reserve(N * ExactSum::kWords);
    for (const ExactSum& sum : sums) {
        const auto w = sum.words();
        words.insert(words.end(), w.begin(), w.end());
    }
    transport.sum_words(words);
    for (std::size_t k = 0; k < N; ++k) sums[k] = ExactSum::from_words(words.data() + k * ExactSum::kWords);
}

// A byte per cell of this box (`mine`, in the box's order) made the whole lattice's (`cells`
// global cells) from every box's. Collective.
template <int D>
std::vector<std::uint8_t> gather_lattice_bytes(Transport<D>& transport, const std::vector<std::uint8_t>& mine,
                                               long cells) {
    const std::vector<Box<D>>* boxes = transport.boxes();
    if (!boxes) return mine;  // one box: the whole lattice
    std::vector<std::uint8_t> all, lattice(static_cast<std::size_t>(cells), 0);
    transport.all_gather(mine, all, nullptr);
    std::size_t at = 0;
    for (const Box<D>& box : *boxes)
        for (long c = 0; c < box.size(); ++c) lattice[static_cast<std::size_t>(box.global_index(c))] = all[at++];
    return lattice;
}

// The failure a caught exception stands for (an allocation failure keeps its kind).
inline std::unique_ptr<Error> current_failure() {
    try {
        throw;
    } catch (const Error& error) {
        return std::make_unique<Error>(error);
    } catch (const std::bad_alloc&) {
        return std::make_unique<Error>(Errc::out_of_memory, "an allocation failed");
    } catch (...) {
        return std::make_unique<Error>(Errc::internal, "an unexpected exception");
    }
}

// Runs `work` on every box and fails on every box if it failed on one (with the agreed failure).
// `work` must change nothing when it throws; what may change state comes after this returns.
template <int D, class Work>
void collectively(Transport<D>& transport, Work&& work) {
    std::unique_ptr<Error> local;
    try {
        work();
    } catch (...) {
        local = current_failure();
    }
    if (const Error* agreed = transport.agree(local.get(), 0)) throw Error(*agreed);
}

}  // namespace lpm
