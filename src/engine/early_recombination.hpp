// Recombining a block of the canonical order (engine/schedule.hpp) as soon as no piece can reach
// it any more, while its sums are still in cache, instead of after every source has moved: on one
// thread, a whole box and no diffusion (whose passes read every cell's sums), from the second step
// of a simulation on.
//
// A cell still gets its pieces in the canonical order: those of its own block's sources while
// that block advances, then the filed ones (the pieces that left their block), which are kept by
// target block in source order and added just before the block is recombined. A block is
// recombined once the sources `lag` blocks past it have moved, where `lag` is the deepest
// backward reach (in blocks) of the last steps, at least 1; the first `deferred` blocks, which the
// pieces wrapping around a periodic side reach from the far end, wait for the end of the advance.
// A piece that lands in a block already recombined (a flow that sped up) makes the step a late
// one: the schedule discards it and steps again the usual way, which gives the same bits.
#pragma once

#include "engine/lump_state.hpp"
#include "engine/piece.hpp"
#include "engine/recombiner.hpp"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace lpm {

// How deep the pieces that left their block reached back: measured on every step, early or not,
// for the next one's plan.
// Counted in cells, so that a piece costs no division.
struct BackwardReach {
    long deepest = 0;        // the most cells a piece landed below its source block's first cell (no wrap)
    long wrapped_last = -1;  // the highest cell a piece reached by wrapping around a periodic side
    long half = 0;           // half the box's cells: a piece that lands further back wrapped around

    void reset(long box_cells) {
        deepest = 0;
        wrapped_last = -1;
        half = box_cells / 2;
    }
    // a piece into cell `target` from a source whose block begins at cell `block_first`
    LPM_HOT_INLINE void note(long block_first, long target) {
        const long back = block_first - target;
        if (back > half) wrapped_last = std::max(wrapped_last, target);
        else deepest = std::max(deepest, back);
    }
    // in blocks of `block` cells: how many blocks below its source's a piece landed (a piece
    // `back` cells below its block's first cell lands ceil(back / block) blocks below it), and one
    // past the highest block reached around a periodic side
    long lag(long block) const { return (deepest + block - 1) / block; }
    long wrapped_end(long block) const { return wrapped_last < 0 ? 0 : wrapped_last / block + 1; }
};

template <int D>
class EarlyRecombination {
public:
    // The smallest box (in blocks) for which it is tried: on fewer, every block is near the
    // periodic sides and the sums are in cache anyway.
    static constexpr long kLeastBlocks = 8;
    // The steps whose reach a plan takes the deepest of.
    static constexpr int kHistory = 8;

    // Whether the coming step recombines early: the step before measured its reach (`known`), and
    // the sums of the blocks in flight fit in a window of at most half the recombiner's words,
    // which it opens (closed again by finish and discard).
    bool plan(bool eligible, long blocks, long block, bool known, const BackwardReach& last,
              Recombiner<D>& recombiner) {
        early_ = false;
        if (!eligible || !known || blocks < kLeastBlocks) return false;
        // the deepest reach of the last kHistory steps (a flow's reach may alternate from step to step)
        seen_[seen_next_] = last;
        seen_next_ = (seen_next_ + 1) % kHistory;
        seen_count_ = std::min(seen_count_ + 1, kHistory);
        long deepest = 0, wrapped_end = 0;
        for (int s = 0; s < seen_count_; ++s) {
            deepest = std::max(deepest, seen_[s].lag(block));
            wrapped_end = std::max(wrapped_end, seen_[s].wrapped_end(block));
        }
        lag_ = std::max(1L, deepest);
        deferred_ = wrapped_end == 0 ? 0 : wrapped_end + 1;
        if (deferred_ + lag_ + 1 >= blocks) return false;
        // the window: the deferred blocks, and a ring for the lag + 1 blocks whose sources may
        // still add to them (the block being advanced and the lag below it)
        const std::size_t words_per_block = static_cast<std::size_t>(block) / 64;
        std::size_t ring = 1;
        while (ring < static_cast<std::size_t>(lag_ + 1) * words_per_block) ring *= 2;
        const std::size_t fixed = static_cast<std::size_t>(deferred_) * words_per_block;
        if (2 * (fixed + ring) > recombiner.sums_words()) return false;
        files_.resize(static_cast<std::size_t>(blocks));  // (before the window opens: it may throw)
        recombiner.open_window(fixed, ring);
        blocks_ = blocks;
        block_ = block;
        done_ = deferred_;
        late_ = false;
        early_ = true;
        return true;
    }
    bool early() const { return early_; }
    bool late() const { return late_; }

    // A piece that left its block, into block `target`.
    LPM_HOT_INLINE void file(long target, const Piece<D>& piece) {
        late_ = late_ | ((target >= deferred_) & (target < done_));
        files_[static_cast<std::size_t>(target)].push_back(piece);
    }

    // The sources below block `source` have moved: the blocks no piece can reach any more are
    // recombined into `next`, their cells appended to `occupied`.
    void sources_done_below(long source, Recombiner<D>& recombiner, LumpState<D>& next, std::vector<long>& occupied,
                            double step_number, long& at) {
        if (late_) return;  // (the step is stepped again)
        recombine_blocks(std::min(source - lag_, blocks_), recombiner, next, occupied, step_number, at);
    }

    // Every source has moved: the rest of the blocks, the deferred ones first in the list.
    void finish(Recombiner<D>& recombiner, LumpState<D>& next, std::vector<long>& occupied, double step_number,
                long& at) {
        if (late_) return;
        recombine_blocks(blocks_, recombiner, next, occupied, step_number, at);
        if (deferred_ == 0) return recombiner.close_window();
        head_.clear();
        done_ = 0;
        recombine_blocks(deferred_, recombiner, next, head_, step_number, at);
        occupied.insert(occupied.begin(), head_.begin(), head_.end());
        recombiner.close_window();  // (every sum is zero again)
    }

    // After a late step or a failure: the files emptied and the recombiner reset, its window
    // closed (`next` is cleared by the schedule).
    void discard(Recombiner<D>& recombiner) {
        for (auto& file : files_) file.clear();
        recombiner.reset();
        recombiner.close_window();
        early_ = false;
    }

    // The storage the files keep from earlier steps, in pieces.
    double retained_pieces() const {
        double pieces = static_cast<double>(head_.capacity()) * sizeof(long) / sizeof(Piece<D>);
        for (const auto& file : files_) pieces += static_cast<double>(file.capacity());
        return pieces;
    }

private:
    // Blocks [done_, end): each one's filed pieces in source order, then the block recombined.
    void recombine_blocks(long end, Recombiner<D>& recombiner, LumpState<D>& next, std::vector<long>& occupied,
                          double step_number, long& at) {
        const long cells = next.cells;
        for (; done_ < end; ++done_) {
            std::vector<Piece<D>>& file = files_[static_cast<std::size_t>(done_)];
            for (const Piece<D>& piece : file) recombiner.collect(piece.cell, piece.particles, piece.velocity, piece.offset);
            file.clear();
            const long begin = done_ * block_, stop = std::min(cells, begin + block_);
            const long* listed = next.occupied.data();
            const long* stale = std::lower_bound(listed, listed + next.occupied.size(), begin);
            const long* stale_end = std::lower_bound(stale, listed + next.occupied.size(), stop);
            recombiner.recombine_range(begin, stop, stale, stale_end, next, occupied, step_number, at);
        }
    }

    BackwardReach seen_[kHistory];  // the last steps' reach, the latest at seen_next_ - 1
    int seen_next_ = 0, seen_count_ = 0;
    bool early_ = false, late_ = false;
    long lag_ = 1, deferred_ = 0, blocks_ = 0, block_ = 0;
    long done_ = 0;  // the blocks below it are recombined (from deferred_ on)
    std::vector<std::vector<Piece<D>>> files_;  // [target block]: the pieces filed for it, in source order
    std::vector<long> head_;                    // the deferred blocks' occupied cells
};

}  // namespace lpm
