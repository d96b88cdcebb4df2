#include "engine/schedule.hpp"

#include <algorithm>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace lpm {
namespace {

int thread_index() {
#ifdef _OPENMP
    return omp_get_thread_num();
#else
    return 0;
#endif
}

int team_size() {
#ifdef _OPENMP
    return omp_get_num_threads();
#else
    return 1;
#endif
}

}  // namespace

int resolve_threads(int requested) {
#ifdef _OPENMP
    return requested > 0 ? requested : std::max(1, omp_get_num_procs());
#else
    (void)requested;
    return 1;
#endif
}

template <int D>
Schedule<D>::Schedule(long cells, int threads)
    : cells_(cells), threads_(resolve_threads(threads)),
      // fixed by the lattice alone: multiples of 64 cells, about 128 of them on a large lattice
      block_(std::min(32768L, std::max(64L, (cells / 128) & ~63L))) {
    block_totals_.resize(static_cast<std::size_t>((cells + block_ - 1) / block_));
    const std::size_t bands = static_cast<std::size_t>(threads_);  // allocated once; the files grow to their need
    pieces_.resize(bands * bands);
    band_occupied_.resize(bands);
    failure_.resize(bands);
}

template <int D>
void Schedule<D>::run(const LumpState<D>& from, double step_number, const CellStep<D>& cell_step,
                      Recombiner<D>& recombiner, LumpState<D>& next, StepDiagnostics<D>& diagnostics,
                      Transport<D>& transport) {
    const long cells = cells_;
    const int threads = threads_;
    const std::size_t bands = static_cast<std::size_t>(threads);
    const long blocks = (cells + block_ - 1) / block_;
    auto band_begin = [&](long band) { return std::min(cells, (blocks * band / threads) * block_); };
    // the band of a cell: the t with band_begin(t) <= cell < band_begin(t + 1)
    auto band_of = [&](long cell) {
        const long block = cell / block_;
        long band = (block * threads) / blocks;
        while (band + 1 < threads && band_begin(band + 1) <= cell) ++band;
        while (band > 0 && band_begin(band) > cell) --band;
        return static_cast<std::size_t>(band);
    };
    // where each band starts in an ascending cell list
    auto slice = [&](const std::vector<long>& list, long band) {
        return std::lower_bound(list.begin(), list.end(), band_begin(band)) - list.begin();
    };
    std::fill(block_totals_.begin(), block_totals_.end(), CellTotals<D>{});
    for (auto& f : failure_) f.value.reset();
    auto keep_failure = [&](std::size_t band) {
        try {
            throw;
        } catch (const Error& error) {
            failure_[band].value = std::make_unique<Error>(error);
        } catch (...) {
            failure_[band].value = std::make_unique<Error>(Errc::internal, "a thread of the step failed");
        }
    };

    // stages 1-4 of the occupied cells of band t
    auto advance_band = [&](int t) {
        const std::size_t mine = static_cast<std::size_t>(t);
        for (std::size_t u = 0; u < bands; ++u) pieces_[mine * bands + u].value.clear();
        try {
            // the diagnostics of the step before last, then this step's sources, of band t
            const std::vector<long>& written = diagnostics.written;
            diagnostics.clear(written.begin() + slice(written, t), written.begin() + slice(written, t + 1));
            long block_first = -1, block_end = -1;
            CellTotals<D> block_sum;  // of the current block, stored when the block ends
            auto emit = [&](const Landing<D>& landing, double particles) LPM_HOT_LAMBDA {
                if (landing.cell >= block_first && landing.cell < block_end)
                    recombiner.collect(landing.cell, particles, landing.velocity, landing.offset);
                else
                    pieces_[mine * bands + band_of(landing.cell)].value.push_back(
                        {landing.cell, particles, landing.velocity, landing.offset});
            };
            const long* first = from.occupied.data() + slice(from.occupied, t);
            const long* last = from.occupied.data() + slice(from.occupied, t + 1);
            for (const long* cell = first; cell != last; ++cell) {
                if (*cell >= block_end) {
                    if (block_first >= 0) block_totals_[static_cast<std::size_t>(block_first / block_)] = block_sum;
                    block_first = *cell / block_ * block_;
                    block_end = block_first + block_;
                    block_sum = CellTotals<D>{};
                }
                block_sum.add(cell_step.advance(*cell, from, step_number, diagnostics, emit));
            }
            if (block_first >= 0) block_totals_[static_cast<std::size_t>(block_first / block_)] = block_sum;
        } catch (...) {
            keep_failure(mine);
        }
    };
    // stage 5 of band t: the filed pieces added in source order, then those from other boxes
    auto recombine_band = [&](int t) {
        const std::size_t mine = static_cast<std::size_t>(t);
        try {
            for (std::size_t source = 0; source < bands; ++source)
                for (const Piece<D>& piece : pieces_[source * bands + mine].value)
                    recombiner.collect(piece.cell, piece.particles, piece.velocity, piece.offset);
            for (const Piece<D>& piece : arriving_)
                if (band_of(piece.cell) == mine)
                    recombiner.collect(piece.cell, piece.particles, piece.velocity, piece.offset);
            const long* stale = next.occupied.data();
            recombiner.recombine_range(band_begin(t), band_begin(t + 1), stale + slice(next.occupied, t),
                                       stale + slice(next.occupied, t + 1), next, band_occupied_[mine].value,
                                       step_number);
        } catch (...) {
            keep_failure(mine);
        }
    };
    // the first failure in cell order: bands are in cell order
    auto first_failure = [&]() -> const Error* {
        for (const auto& f : failure_)
            if (f.value) return f.value.get();
        return nullptr;
    };
    // between the stages: agree on success with the other boxes, hand over the leaving pieces
    bool failed = false;
    auto hand_over = [&] {
        failed = transport.agree(first_failure()) != nullptr;
        if (!failed) transport.exchange_pieces(leaving_, arriving_);
    };
    if (threads == 1) {
        advance_band(0);
        hand_over();
        if (!failed) recombine_band(0);
    } else {
        // OpenMP may grant fewer threads than asked (OMP_THREAD_LIMIT, OMP_DYNAMIC, a call from
        // inside the host's own parallel region): each thread then takes every team-th band, so
        // every band runs and the bits stay those of the band order
        #pragma omp parallel num_threads(threads)
        {
            const int t = thread_index(), team = team_size();
            for (int band = t; band < threads; band += team) advance_band(band);
            #pragma omp barrier
            #pragma omp single
            {
                try {
                    hand_over();
                } catch (...) {
                    keep_failure(0);
                    failed = true;
                }
            }  // (implicit barrier)
            if (!failed)
                for (int band = t; band < threads; band += team) recombine_band(band);
        }
    }
    if (const Error* failure = transport.agree(first_failure())) throw *failure;
    diagnostics.written.assign(from.occupied.begin(), from.occupied.end());
    if (threads == 1) {
        next.occupied.swap(band_occupied_[0].value);
    } else {
        next.occupied.clear();
        for (const auto& band : band_occupied_)
            next.occupied.insert(next.occupied.end(), band.value.begin(), band.value.end());
    }
}

template class Schedule<2>;
template class Schedule<3>;

}  // namespace lpm
