// The parallel schedule of a step: which thread does which cells, and the canonical order in
// which a cell receives its pieces, so that any thread count, rank count and tiling give the
// same bits.
//
// The order is fixed by the global lattice alone: the lattice is cut into blocks of consecutive
// cells (multiples of 64, about 128 of them on a large lattice); a target cell first receives
// the pieces from sources in its own block, by source cell (then quasi-particle, then diffusion
// shift), then the pieces from other blocks, by source cell. The step's totals are exact sums
// (base/exact_sum.hpp), so their order does not matter. The first failure in cell order is the
// one reported.
//
// On a box that is the whole lattice, a band is a run of whole blocks (so no two threads share
// a word of the recombiner's marks), four per thread (bands_for_threads), which the threads take
// one at a time as they come free: the thread that takes band t advances its occupied cells in
// cell order; a piece that stays in its block goes straight into the sums, which only that thread
// touches; a piece that leaves its block is filed under the band of its target. After a barrier,
// the thread that takes band u adds the pieces filed for it, those of band 0's sources first, then
// band 1's, ... (source order), and recombines the band.
//
// On a box of a distributed lattice the bands are runs of 64 of the box's cells, and a piece
// goes straight into the sums only where its target's whole block lies in the source's band
// (then every piece of the first kind comes from that thread, in order); every other piece is
// filed with its source, the pieces that leave the box go to their owners (the transport), and
// before recombining, each band sorts what it received by (target, own block first, source)
// (a source's pieces to one target stay in the order it sent them).
#pragma once

#include "base/error.hpp"
#include "engine/box.hpp"
#include "engine/cell_step.hpp"
#include "engine/diagnostics.hpp"
#include "engine/diffusion_passes.hpp"
#include "engine/early_recombination.hpp"
#include "engine/lump_state.hpp"
#include "engine/piece.hpp"
#include "engine/recombiner.hpp"
#include "engine/totals.hpp"
#include "engine/transport.hpp"

#include <cstddef>
#include <memory>
#include <vector>

namespace lpm {

// threads = 0: every core OpenMP offers; without OpenMP always one.
int resolve_threads(int requested);

// The bands a step of `threads` threads is cut into: one for one thread; else four a thread, which
// the threads take as they come free, so that a slower thread, or a band with more of the occupied
// cells, does not hold the others up at the barrier that follows.
inline int bands_for_threads(int threads) { return threads == 1 ? 1 : 4 * threads; }

template <int D>
class Schedule {
public:
    // `box`: the cells this schedule steps, of a lattice of `lattice_cells` cells.
    // `serial_below`: a step with fewer occupied cells runs every band on the calling thread.
    // `early`: a step on one thread may recombine blocks early (engine/early_recombination.hpp).
    Schedule(const Box<D>& box, long lattice_cells, int threads, long serial_below, bool early);

    // Stages 1-3 for every occupied cell of `from`, the pieces that leave the box handed to
    // `transport`, stage 4 (diffusion's passes, where on) and stage 5 into `next`; the
    // diagnostics of the step go to `diagnostics`. Throws the first failure in cell order
    // (after every thread has stopped).
    void run(const LumpState<D>& from, double step_number, const CellStep<D>& cell_step, Recombiner<D>& recombiner,
             DiffusionPasses<D>& passes, LumpState<D>& next, StepDiagnostics<D>& diagnostics,
             Transport<D>& transport);

    // The last run's exact sums of its source cells' totals (this box's part).
    StepSums<D> step_sums() const;
    int threads() const { return threads_; }
    long early_steps() const { return early_steps_; }
    long late_steps() const { return late_steps_; }
    int bands() const { return bands_; }
    // The storage its files keep from earlier steps (they are cleared, not freed), in bytes.
    double retained_bytes() const;
    static constexpr std::size_t keyed_bytes() { return sizeof(Keyed); }
    // What a band keeps besides its files (for the memory bound): its entries in the per-band
    // lists below and its start.
    static constexpr std::size_t band_bytes() {
        return sizeof(Padded<StepSums<D>>) + sizeof(Padded<PieceList<D>>) +
               sizeof(Padded<std::vector<long>>) + 2 * sizeof(Padded<std::unique_ptr<Error>>) + sizeof(Padded<long>) +
               sizeof(Padded<std::vector<Keyed>>) + sizeof(Padded<std::vector<std::size_t>>) +
               sizeof(Padded<std::vector<const Keyed*>>) + sizeof(long);
    }

private:
    // Each thread's entries on cache lines of their own: vector headers that two threads update
    // side by side (every push_back) would bounce one line between the cores.
    template <class T>
    struct alignas(64) Padded {
        T value;
    };

    // Where a band begins (band `bands_` begins at the box's end), and in which band a cell lies.
    long first_cell_of_band(long band) const;
    long band_begin(long band) const { return band_starts_[static_cast<std::size_t>(band)]; }
    std::size_t band_of(long cell) const;
    // where band `band` starts in an ascending list of this box's cells
    std::ptrdiff_t slice(const std::vector<long>& list, long band) const;
    template <bool Distributed>
    void advance_band(int t, const LumpState<D>& from, double step_number, const CellStep<D>& cell_step,
                      Recombiner<D>& recombiner, StepDiagnostics<D>& diagnostics, LumpState<D>& next);
    bool advance_alone(const LumpState<D>& from, double step_number, const CellStep<D>& cell_step,
                       Recombiner<D>& recombiner, DiffusionPasses<D>& passes, LumpState<D>& next,
                       StepDiagnostics<D>& diagnostics);
    void collect_band(int t, Recombiner<D>& recombiner);
    void recombine_band(int t, double step_number, Recombiner<D>& recombiner, LumpState<D>& next);
    // The exception being handled as band `band`'s failure. Where the address space is exhausted
    // even its message may not be allocated: then the band's spare out-of-memory failure, made
    // before the step (an exception must not leave a thread of the team: the host would abort).
    void keep_failure(std::size_t band, long key) {
        try {
            failure_[band].value = current_failure();
        } catch (const std::bad_alloc&) {
            failure_[band].value = std::move(spare_failure_[band].value);
        }
        failure_key_[band].value = key;
    }
    struct Keyed;
    const std::vector<const Keyed*>& sort_filed(int t, const std::vector<Keyed>& order);

    // A filed piece in the order a distributed box adds it (engine/schedule.hpp, above).
    struct Keyed {
        long target;
        int foreign;  // 0: its source lies in the target's block
        long source;
        std::size_t sequence;
        const Piece<D>* piece;
        bool operator<(const Keyed& o) const {
            if (target != o.target) return target < o.target;
            if (foreign != o.foreign) return foreign < o.foreign;
            if (source != o.source) return source < o.source;
            return sequence < o.sequence;
        }
    };

    Box<D> box_;
    bool distributed_;  // the box is part of a distributed lattice
    long cells_;        // the box's cells
    int threads_;
    int bands_;         // bands_for_threads(threads_)
    long serial_below_;
    long block_;        // global cells per block of the canonical piece order
    long blocks_;       // blocks of the box (whole lattice) used for its bands
    std::vector<long> band_starts_;  // [band]: band_begin, and one more: the box's end
    std::vector<int> clean_band_;  // distributed: [global block] the band that holds all of it, or -1
    std::vector<Padded<PieceList<D>>> pieces_;             // [source band][target band]: pieces leaving their block
    std::vector<Padded<StepSums<D>>> band_sums_;            // [band]: its source cells' totals
    std::vector<Padded<std::vector<long>>> band_occupied_;  // [band]: the next occupied cells
    std::vector<Padded<std::unique_ptr<Error>>> failure_;   // [band]: the first failure of its thread
    std::vector<Padded<std::unique_ptr<Error>>> spare_failure_;  // [band]: keep_failure's, made at each step's start
    std::vector<Padded<long>> failure_key_;                 // [band]: the global cell it failed at
    std::vector<Padded<std::vector<Piece<D>>>> leaving_;    // [band]: pieces for other boxes
    std::vector<Padded<std::vector<Keyed>>> order_;         // [band]: distributed: what it adds
    std::vector<Padded<std::vector<std::size_t>>> group_start_;  // [band]: distributed: the counting sort's
    std::vector<Padded<std::vector<const Keyed*>>> sorted_;      // [band]: distributed: order_ sorted
    std::vector<Piece<D>> all_leaving_;                     // every band's, in band order
    std::vector<Piece<D>> arriving_;                        // pieces from other boxes
    // one thread: how deep the last step's pieces reached back, and its blocks recombined early
    BackwardReach reach_;
    bool reach_known_ = false;
    bool early_allowed_;
    long early_steps_ = 0, late_steps_ = 0;
    EarlyRecombination<D> early_;
};

}  // namespace lpm
