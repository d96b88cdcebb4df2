// Stage 5, recombination [2.11-2.18], [MODEL §3]: the pieces that land in a cell are summed (in
// the canonical order the schedule gives them), and each reached cell's sums become its new lump
// and quasi-particles. A bit per cell marks the cells that hold sums, so that nothing is done
// where no piece landed.
#pragma once

#include "base/error.hpp"
#include "base/vec.hpp"
#include "engine/box.hpp"
#include "engine/lump_state.hpp"
#include "model/dispersion.hpp"
#include "model/kick_batch.hpp"
#include "model/recombination.hpp"
#include "scene/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace lpm {

template <int D>
class Recombiner {
public:
    // `track_normal`: collision.normal = paper also keeps the impact normal of [3.19].
    Recombiner(const Box<D>& box, bool track_normal, const Vec<D>& half_spacing, Dispersion dispersion,
               SigmaAxes sigma_axes)
        : box_(box), sums_(static_cast<std::size_t>(box.size())), reached_((static_cast<std::size_t>(box.size()) + 63) / 64),
          track_normal_(track_normal), half_spacing_(half_spacing), dispersion_(dispersion),
          sigma_axes_(sigma_axes) {
        if (track_normal_) normal_sums_ = CellArray<NormalSums<D>>(static_cast<std::size_t>(box.size()));
    }

    // A piece for `cell` enters its sums and marks the cell as reached. Two threads may call
    // this at once only for cells of different 64-cell words.
    LPM_HOT_INLINE void collect(long cell, double particles, const Vec<D>& velocity, const Vec<D>& offset) {
        sums_.add(cell, particles, velocity, offset);
        if (track_normal_) normal_sums_[cell].add(particles, offset);
        reached_[static_cast<std::size_t>(cell) >> 6] |= std::uint64_t{1} << (cell & 63);
    }

    // The pieces of a kick batch whose lanes are the consecutive sources first, first + 1, ...,
    // with uniform shifts (KickBatch::uniform_shifts: slot k's pieces land at shift[k]), slot by
    // slot in `order`: each target's pieces in the canonical order, as collect() one by one.
    // The targets must be this box's cells (a whole box: global indices are local ones).
    LPM_HOT_INLINE void collect_batch(long first, const KickBatch<D>& batch, const long* shift, const int* order) {
        if (track_normal_) collect_slots<true>(first, batch, shift, order);
        else collect_slots<false>(first, batch, shift, order);
    }

    // Recombines the cells [begin, end) of `next` (begin a multiple of 64): the cells that held a
    // lump and that no piece reaches are emptied; each reached cell gets its new lump, its sums
    // are reset, and it is appended to `occupied` (ascending). `stale` lists the cells of `next` that still
    // hold a lump from two steps ago, ascending, within [begin, end). `at`: the cell it is at
    // (where it failed, when it throws).
    void recombine_range(long begin, long end, const long* stale, const long* stale_end, LumpState<D>& next,
                         std::vector<long>& occupied, double step_number, long& at) {
        for (; stale != stale_end; ++stale)
            if (!is_reached(*stale)) next.clear_cell(*stale);
        const std::size_t first_word = static_cast<std::size_t>(begin) >> 6;
        const std::size_t last_word = (static_cast<std::size_t>(end) + 63) >> 6;
        LumpBatch<D> batch;  // a word's reached cells at once (model/recombination.hpp)
        for (std::size_t w = first_word; w < last_word; ++w) {
            if (reached_[w] == 0) continue;
            recombine_word(w, batch, next, occupied, step_number, at);
            reached_[w] = 0;
        }
    }

    // The collected sums, for diffusion's passes (engine/diffusion_passes.hpp), which gather
    // them into a second set and swap that in before the recombination.
    struct Collected {
        SumsArray<D>& sums;
        CellArray<NormalSums<D>>& normal_sums;
        CellArray<std::uint64_t>& reached;
    };
    Collected collected() { return {sums_, normal_sums_, reached_}; }

    // Between steps every sum is zero, and binning (io/binning.cpp) collects the host's particles
    // into the same sums: `visit(cell, sums, normal_sums)` for each reached cell, ascending, each
    // cell's sums and mark reset after its visit. A visit that throws leaves the cells after it
    // to `forget`.
    template <class Visit>
    void drain(Visit&& visit) {
        for (std::size_t w = 0; w < reached_.size(); ++w)
            while (reached_[w] != 0) {
                const std::uint64_t bits = reached_[w];
                const long cell = static_cast<long>(w * 64 + static_cast<std::size_t>(__builtin_ctzll(bits)));
                const PieceSums<D> sums = sums_.get(cell);
                visit(cell, sums, track_normal_ ? normal_sums_[cell] : NormalSums<D>{});
                sums_.clear(cell);
                if (track_normal_) normal_sums_[cell] = NormalSums<D>{};
                reached_[w] = bits & (bits - 1);
            }
    }
    // Every reached cell's sums and mark back to zero (after a failed binning).
    void forget() {
        drain([](long, const PieceSums<D>&, const NormalSums<D>&) {});
    }

    // The sums' window (model/piece_sums.hpp, SumsArray), for engine/early_recombination.hpp.
    std::size_t sums_words() const { return sums_.words(); }
    void open_window(std::size_t fixed, std::size_t ring) { sums_.open_window(fixed, ring); }
    void close_window() { sums_.close_window(); }

    bool is_reached(long cell) const { return is_marked(reached_, cell); }
    // How many cells are reached.
    std::size_t reached_cells() const {
        std::size_t reached = 0;
        for (const std::uint64_t word : reached_) reached += static_cast<std::size_t>(__builtin_popcountll(word));
        return reached;
    }

    // At the simulation's end: the sums and marks, zero between steps, freed without being read.
    void release_zeroed() noexcept {
        sums_.release_zeroed();
        free_zeroed(normal_sums_);
        free_zeroed(reached_);
    }

    // After a failed step: every sum and mark back to zero (rare, so a full pass).
    void reset() {
        sums_.reset();
        if (track_normal_) std::fill(normal_sums_.begin(), normal_sums_.end(), NormalSums<D>{});
        std::fill(reached_.begin(), reached_.end(), std::uint64_t{0});
    }

private:
    // The reached cells of word w as one batch, then stored in order (a
    // cell that needs a special case, or fails, goes through recombine_cell, which says why).
    void recombine_word(std::size_t w, LumpBatch<D>& batch, LumpState<D>& next, std::vector<long>& occupied,
                        double step_number, long& at) {
        long cells[LumpBatch<D>::kSize];
        batch.size = 0;
        const bool full = reached_[w] == ~std::uint64_t{0};  // every cell of the word (a smooth flow's)
        if (full) {  // its sums read where they are
            const long word_first = static_cast<long>(w * 64);
            for (; batch.size < LumpBatch<D>::kSize; ++batch.size) cells[batch.size] = word_first + batch.size;
        }
        for (std::uint64_t bits = full ? 0 : reached_[w]; bits != 0; bits &= bits - 1) {
            const long cell = static_cast<long>(w * 64 + static_cast<std::size_t>(__builtin_ctzll(bits)));
            cells[batch.size] = cell;
            batch.load(batch.size++, sums_.get(cell));
        }
        // a full word straight into its cells (a lane left to the one-cell code is rewritten below)
        const typename LumpBatch<D>::Outputs out = full ? next.run_outputs(cells[0], batch) : batch.own_outputs();
        batch.finish(full ? sums_.block(w) : batch.gathered, out, half_spacing_, dispersion_ == Dispersion::Conservative,
                     sigma_axes_);
        if (full && batch.ordinary()) {  // 64 consecutive cells
            const long first = cells[0];
            at = first;
            next.clear_slots_of_run(first, batch.quasi);
            if (track_normal_)
                for (long cell = first; cell < first + LumpBatch<D>::kSize; ++cell)
                    next.put(next.impact_normal, cell, normal_sums_[cell].normal(sums_.get(cell)));
            sums_.clear_block(w);
            if (track_normal_) std::fill_n(&normal_sums_[first], LumpBatch<D>::kSize, NormalSums<D>{});
            const std::size_t held = occupied.size();
            occupied.resize(held + LumpBatch<D>::kSize);
            long* listed = occupied.data() + held;  // (a loop the compiler vectorises; std::iota is not)
            for (int i = 0; i < LumpBatch<D>::kSize; ++i) listed[i] = first + i;
            return;
        }
        for (int i = 0; i < batch.size; ++i) {
            const long cell = cells[i];
            at = cell;
            if (batch.special[i] != 0 || batch.nonfinite[i] != 0) recombine_cell(cell, next, step_number);
            else next.store(cell, out, batch.quasi, i, track_normal_ ? normal_sums_[cell].normal(sums_.get(cell)) : Vec<D>::Zero());
            recombined(cell, occupied);
        }
    }

    template <bool TrackNormal>
    LPM_HOT_INLINE void collect_slots(long first, const KickBatch<D>& batch, const long* shift, const int* order) {
        static_assert(KickBatch<D>::kSize <= SumsBlock<D>::kLanes, "a slot's targets span at most two blocks");
        for (int o = 0; o < batch.quasi; ++o) {
            const int k = order[o];
            const long base = first + shift[k];
            const double* particles = batch.particles[k];
            const std::size_t word = static_cast<std::size_t>(base) >> 6;
            const int bit = static_cast<int>(base & 63);
            std::uint64_t lanes = 0;  // bit i: lane i has a piece
            if (batch.gaps[k] == 0) {  // a piece in every lane: the targets' sums as one loop per block
                // (the slot's components lie KickBatch::kSize entries apart)
                PieceLanes pieces{particles, batch.landed_velocity[k][0], batch.landed_offset[k][0], KickBatch<D>::kSize};
                const int in_first = std::min(batch.size, SumsBlock<D>::kLanes - bit);
                add_lanes(sums_.block(word), bit, in_first, pieces);
                if (in_first < batch.size) {  // the rest, into the next block
                    pieces.particles += in_first;
                    pieces.velocity += in_first;
                    pieces.offset += in_first;
                    add_lanes(sums_.block(word + 1), 0, batch.size - in_first, pieces);
                }
                lanes = batch.size == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << batch.size) - 1;
            } else {
                for (int i = 0; i < batch.size; ++i) {
                    if (!(particles[i] > 0)) continue;
                    Vec<D> velocity, offset;
                    for (int a = 0; a < D; ++a) {
                        velocity[a] = batch.landed_velocity[k][a][i];
                        offset[a] = batch.landed_offset[k][a][i];
                    }
                    sums_.add(base + i, particles[i], velocity, offset);
                    lanes |= std::uint64_t{1} << i;
                }
            }
            if (TrackNormal)
                for (int i = 0; i < batch.size; ++i) {
                    if (!(particles[i] > 0)) continue;
                    Vec<D> offset;
                    for (int a = 0; a < D; ++a) offset[a] = batch.landed_offset[k][a][i];
                    normal_sums_[static_cast<std::size_t>(base + i)].add(particles[i], offset);
                }
            // the marks of the targets base + i, at most two words
            reached_[word] |= lanes << bit;
            if (bit != 0 && (lanes >> (64 - bit)) != 0) reached_[word + 1] |= lanes >> (64 - bit);
        }
    }

    // A recombined cell: its sums back to zero, and it joins the occupied cells.
    void recombined(long cell, std::vector<long>& occupied) {
        sums_.clear(cell);
        if (track_normal_) normal_sums_[cell] = NormalSums<D>{};
        occupied.push_back(cell);
    }

    void recombine_cell(long cell, LumpState<D>& next, double step_number) const {
        const PieceSums<D> sums = sums_.get(cell);
        const LumpMoments<D> lump = finish(sums, half_spacing_);
        if (!std::isfinite(lump.count) || !std::isfinite(lump.rms_speed) || !lump.mean.allFinite() ||
            !lump.covariance.allFinite() || !lump.offset.allFinite())
            fail(Errc::numerical, "a non-finite value arose in cell ", box_.global_index(cell), " during step ", step_number,
                 " (the step was rolled back)");
        next.store(cell, lump, disperse(dispersion_, sigma_axes_, lump),
                   track_normal_ ? normal_sums_[cell].normal(sums) : Vec<D>::Zero());
    }

    Box<D> box_;
    // zero pages until a piece lands (base/cell_array.hpp)
    SumsArray<D> sums_;
    CellArray<NormalSums<D>> normal_sums_;  // only for collision.normal = paper
    CellArray<std::uint64_t> reached_;      // a bit per cell: its sums hold a piece
    bool track_normal_;
    Vec<D> half_spacing_;
    Dispersion dispersion_;
    SigmaAxes sigma_axes_;
};

}  // namespace lpm
