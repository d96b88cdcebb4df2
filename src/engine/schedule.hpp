// The parallel schedule of a step: which thread does which cells, and the canonical order in
// which a cell receives its pieces, so that any thread count gives the same bits.
//
// The order is fixed by the lattice alone: the lattice is cut into blocks of consecutive cells
// (multiples of 64, about 128 of them on a large lattice); a target cell first receives the
// pieces from sources in its own block, by source cell (then quasi-particle, then diffusion
// shift), then the pieces from other blocks, by source cell. A band is a run of whole blocks,
// one per thread (so no two threads share a word of the recombiner's marks): thread t advances
// the occupied cells of band t in cell order; a piece that stays in its block goes straight into
// the sums, which only thread t touches; a piece that leaves its block is filed under the band
// of its target. After a barrier, thread u adds the pieces filed for band u, those of band 0's
// sources first, then band 1's, ... (source order), and recombines its band. Totals are summed
// per block. The first failure in cell order is the one reported.
#pragma once

#include "base/error.hpp"
#include "engine/cell_step.hpp"
#include "engine/diagnostics.hpp"
#include "engine/lump_state.hpp"
#include "engine/piece.hpp"
#include "engine/recombiner.hpp"
#include "engine/totals.hpp"
#include "engine/transport.hpp"

#include <memory>
#include <vector>

namespace lpm {

// threads = 0: every core OpenMP offers; without OpenMP always one.
int resolve_threads(int requested);

template <int D>
class Schedule {
public:
    Schedule(long cells, int threads);

    // Stages 1-4 for every occupied cell of `from`, the pieces that leave the box handed to
    // `transport`, then stage 5 into `next`; the diagnostics of the step go to `diagnostics`.
    // Throws the first failure in cell order (after every thread has stopped).
    void run(const LumpState<D>& from, double step_number, const CellStep<D>& cell_step, Recombiner<D>& recombiner,
             LumpState<D>& next, StepDiagnostics<D>& diagnostics, Transport<D>& transport);

    // The last run's totals, per block, in block order.
    const std::vector<CellTotals<D>>& block_totals() const { return block_totals_; }
    int threads() const { return threads_; }

private:
    // Each thread's entries on cache lines of their own: vector headers that two threads update
    // side by side (every push_back) would bounce one line between the cores.
    template <class T>
    struct alignas(64) Padded {
        T value;
    };

    long cells_;
    int threads_;
    long block_;  // cells per block of the canonical piece order
    std::vector<Padded<std::vector<Piece<D>>>> pieces_;     // [source band][target band]: pieces leaving their block
    std::vector<CellTotals<D>> block_totals_;               // [block]: its source cells' totals, in cell order
    std::vector<Padded<std::vector<long>>> band_occupied_;  // [band]: the next occupied cells
    std::vector<Padded<std::unique_ptr<Error>>> failure_;   // [band]: the first failure of its thread
    std::vector<Piece<D>> leaving_;                         // pieces for other boxes (none on a serial lattice)
    std::vector<Piece<D>> arriving_;                        // pieces from other boxes
};

}  // namespace lpm
