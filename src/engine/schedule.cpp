#include "engine/schedule.hpp"

#include <algorithm>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace lpm {

int resolve_threads(int requested) {
#ifdef _OPENMP
    return requested > 0 ? requested : std::max(1, omp_get_num_procs());
#else
    (void)requested;
    return 1;
#endif
}

template <int D>
Schedule<D>::Schedule(const Box<D>& box, long lattice_cells, int threads, long serial_below, bool early)
    : box_(box), distributed_(!box.whole), cells_(box.size()), threads_(resolve_threads(threads)),
      bands_(bands_for_threads(threads_)), serial_below_(serial_below),
      // fixed by the lattice alone: multiples of 64 cells, about 128 of them on a large lattice
      block_(std::min(32768L, std::max(64L, (lattice_cells / 128) & ~63L))),
      blocks_((cells_ + block_ - 1) / block_), early_allowed_(early) {
    for (long band = 0; band <= bands_; ++band) band_starts_.push_back(first_cell_of_band(band));
    const std::size_t bands = static_cast<std::size_t>(bands_);  // allocated once; the files grow to their need
    pieces_.resize(bands * bands);
    band_sums_.resize(bands);
    band_occupied_.resize(bands);
    failure_.resize(bands);
    spare_failure_.resize(bands);
    failure_key_.resize(bands);
    leaving_.resize(bands);
    order_.resize(bands);
    group_start_.resize(bands);
    sorted_.resize(bands);
    if (distributed_) {
        const long lattice_blocks = (lattice_cells + block_ - 1) / block_;
        clean_band_.assign(static_cast<std::size_t>(lattice_blocks), -1);
        for (long b = 0; b < lattice_blocks; ++b) {
            const long first = b * block_, end = std::min(first + block_, lattice_cells);
            if (box_.count_below(end) - box_.count_below(first) != end - first) continue;  // not all in the box
            const std::size_t band = band_of(box_.local_index(first));
            if (band == band_of(box_.local_index(end - 1))) clean_band_[static_cast<std::size_t>(b)] = static_cast<int>(band);
        }
    }
}

template <int D>
long Schedule<D>::first_cell_of_band(long band) const {
    if (distributed_) {
        const long words = (cells_ + 63) / 64;
        return std::min(cells_, (words * band / bands_) * 64);
    }
    return std::min(cells_, (blocks_ * band / bands_) * block_);
}

template <int D>
std::size_t Schedule<D>::band_of(long cell) const {
    // the t with band_begin(t) <= cell < band_begin(t + 1): the last band that begins at or before it
    if (bands_ == 1) return 0;
    const auto after = std::upper_bound(band_starts_.begin() + 1, band_starts_.end() - 1, cell);
    return static_cast<std::size_t>(after - band_starts_.begin()) - 1;
}

template <int D>
std::ptrdiff_t Schedule<D>::slice(const std::vector<long>& list, long band) const {
    return std::lower_bound(list.begin(), list.end(), band_begin(band)) - list.begin();
}

template <int D>
StepSums<D> Schedule<D>::step_sums() const {
    StepSums<D> sums;
    for (const auto& band : band_sums_) sums.add(band.value);
    return sums;
}

template <int D>
double Schedule<D>::retained_bytes() const {
    double pieces = static_cast<double>(all_leaving_.capacity() + arriving_.capacity()) + early_.retained_pieces();
    for (const auto& file : pieces_) pieces += static_cast<double>(file.value.capacity());
    for (const auto& file : leaving_) pieces += static_cast<double>(file.value.capacity());
    double keyed = 0;
    for (const auto& file : order_) keyed += static_cast<double>(file.value.capacity());
    return pieces * static_cast<double>(sizeof(Piece<D>)) + keyed * static_cast<double>(sizeof(Keyed));  // (the cell lists: a fixed term)
}

// Stages 1-4 of the occupied cells of band t.
template <int D>
template <bool Distributed>
void Schedule<D>::advance_band(int t, const LumpState<D>& from, double step_number, const CellStep<D>& cell_step,
                               Recombiner<D>& recombiner, StepDiagnostics<D>& diagnostics, LumpState<D>& next) {
    const std::size_t mine = static_cast<std::size_t>(t);
    const bool early = !Distributed && early_.early(), single = bands_ == 1;
    const std::size_t bands = static_cast<std::size_t>(bands_);
    for (std::size_t u = 0; u < bands; ++u) pieces_[mine * bands + u].value.clear();
    leaving_[mine].value.clear();
    StepSums<D>& sums = band_sums_[mine].value;
    sums = StepSums<D>{};
    long current = -1;
    try {
        // the diagnostics of the step before last, then this step's sources, of band t
        const std::vector<long>& written = diagnostics.written;
        diagnostics.clear(written.begin() + slice(written, t), written.begin() + slice(written, t + 1));
        long block_first = -1, block_end = -1;  // whole box: the source's block
        long source = -1, source_block = -1;    // the source's global cell and block
        long recombined_at = 0;                  // (early recombination: a failure steps again)
        auto emit = [&](const Landing<D>& landing, double particles) LPM_HOT_LAMBDA {
            if (!Distributed) {
                if (landing.cell >= block_first && landing.cell < block_end) {
                    recombiner.collect(landing.cell, particles, landing.velocity, landing.offset);
                    return;
                }
                if (single) reach_.note(block_first, landing.cell);
                if (early) {  // its target's block: most often the next one down or up (no division)
                    const long below = block_first - block_, above = block_end + block_;
                    const long target_block = landing.cell < block_first
                                                  ? (landing.cell >= below ? source_block - 1 : landing.cell / block_)
                                                  : (landing.cell < above ? source_block + 1 : landing.cell / block_);
                    early_.file(target_block, {landing.cell, particles, landing.velocity, landing.offset, source});
                } else
                    pieces_[mine * bands + band_of(landing.cell)].value.push_back(
                        {landing.cell, particles, landing.velocity, landing.offset, source});
                return;
            }
            const long target = box_.local_index(landing.cell);
            if (target < 0)
                leaving_[mine].value.push_back({landing.cell, particles, landing.velocity, landing.offset, source});
            else if (landing.cell / block_ == source_block && clean_band_[static_cast<std::size_t>(source_block)] == t)
                recombiner.collect(target, particles, landing.velocity, landing.offset);
            else
                pieces_[mine * bands + band_of(target)].value.push_back(
                    {target, particles, landing.velocity, landing.offset, source});
        };
        const long* first = from.occupied.data() + slice(from.occupied, t);
        const long* last = from.occupied.data() + slice(from.occupied, t + 1);
        auto enter = [&](long cell) LPM_HOT_LAMBDA {  // a source cell's pieces come next
            current = cell;
            if (Distributed) {
                source = box_.global_index(cell);
                source_block = source / block_;
            } else {
                source = cell;
                if (cell >= block_end) {  // the sources of the blocks below have moved
                    source_block = cell / block_;
                    block_first = source_block * block_;
                    block_end = block_first + block_;
                    if (early) early_.sources_done_below(source_block, recombiner, next, band_occupied_[mine].value,
                                                         step_number, recombined_at);
                }
            }
        };
        // a whole box's batch of consecutive sources in one block whose pieces all land in that
        // block: into the sums at once (Recombiner::collect_batch), as emit would one by one
        auto collect_run = [&](long first_cell, const KickBatch<D>& batch, const long* shift,
                               const int* order) LPM_HOT_LAMBDA {
            if (Distributed || first_cell + batch.size > block_end) return false;
            const long* lowest = std::min_element(shift, shift + batch.quasi);
            const long* highest = std::max_element(shift, shift + batch.quasi);
            if (first_cell + *lowest < block_first || first_cell + batch.size - 1 + *highest >= block_end) return false;
            recombiner.collect_batch(first_cell, batch, shift, order);
            return true;
        };
        auto one_by_one = [&](const long* begin, const long* end) {
            for (const long* cell = begin; cell != end; ++cell) {
                enter(*cell);
                sums.add(cell_step.advance(*cell, from, step_number, diagnostics, emit));
            }
        };
        if (cell_step.batched()) {  // the same pieces in the same order, a batch of cells at a time
            KickBatch<D> batch;
            // Where a batch leaves more than a quarter of its cells to the one-cell code, the
            // pieces jump half a cell or more (as in the paper's reference scene, v dt ~ 3 dx):
            // the batches land them by the general formula from then on. Where such a batch
            // still leaves that many (the sides of a small lattice), it only adds its own work:
            // the next 8 batches' worth of cells go one by one, twice as many after each such
            // batch in a row.
            std::ptrdiff_t backoff = 0;
            for (const long* cell = first; cell != last;) {
                const int size = static_cast<int>(std::min<std::ptrdiff_t>(last - cell, KickBatch<D>::kSize));
                const int left = cell_step.advance_batch(cell, size, from, step_number, diagnostics, batch, enter, emit,
                                                              collect_run, sums);
                cell += size;
                if (!(4 * left > size)) {
                    backoff = 0;
                    continue;
                }
                if (!batch.long_jumps) {
                    batch.long_jumps = true;
                    continue;
                }
                backoff = backoff == 0 ? 8 * KickBatch<D>::kSize : std::min<std::ptrdiff_t>(2 * backoff, 1 << 20);
                const long* end = cell + std::min<std::ptrdiff_t>(backoff, last - cell);
                one_by_one(cell, end);
                cell = end;
            }
        } else {
            one_by_one(first, last);
        }
    } catch (...) {
        keep_failure(mine, current < 0 ? -1 : box_.global_index(current));
    }
}

// Stage 5 of band t: the band recombined.
template <int D>
void Schedule<D>::recombine_band(int t, double step_number, Recombiner<D>& recombiner, LumpState<D>& next) {
    const std::size_t mine = static_cast<std::size_t>(t);
    if (failure_[mine].value) return;
    long at = band_begin(t);
    try {
        const long* stale = next.occupied.data();
        band_occupied_[mine].value.clear();
        recombiner.recombine_range(band_begin(t), band_begin(t + 1), stale + slice(next.occupied, t),
                                   stale + slice(next.occupied, t + 1), next, band_occupied_[mine].value,
                                   step_number, at);
    } catch (...) {
        keep_failure(mine, box_.global_index(at));
    }
}

// One thread: band 0 advanced, its blocks recombined early where the last step's reach allows
// it (engine/early_recombination.hpp). A late piece or a failure there discards that attempt and
// advances the band again the usual way (the same bits, or the failure in cell order). Returns
// whether the band was recombined.
template <int D>
bool Schedule<D>::advance_alone(const LumpState<D>& from, double step_number, const CellStep<D>& cell_step,
                                Recombiner<D>& recombiner, DiffusionPasses<D>& passes, LumpState<D>& next,
                                StepDiagnostics<D>& diagnostics) {
    const bool early =
        early_.plan(early_allowed_ && !distributed_ && !passes.on(), blocks_, block_, reach_known_, reach_, recombiner);
    reach_.reset(cells_);
    band_occupied_[0].value.clear();
    if (distributed_) advance_band<true>(0, from, step_number, cell_step, recombiner, diagnostics, next);
    else advance_band<false>(0, from, step_number, cell_step, recombiner, diagnostics, next);
    reach_known_ = !distributed_;
    if (!early) return false;
    long at = 0;
    try {
        if (!failure_[0].value) early_.finish(recombiner, next, band_occupied_[0].value, step_number, at);
    } catch (...) {
        keep_failure(0, -1);
    }
    if (!failure_[0].value && !early_.late()) {
        ++early_steps_;
        return true;
    }
    if (!failure_[0].value) ++late_steps_;
    early_.discard(recombiner);  // (its sums and marks reset)
    next.clear_all();
    diagnostics.clear_all();
    failure_[0].value.reset();
    if (!spare_failure_[0].value) spare_failure_[0].value = std::make_unique<Error>(Errc::out_of_memory, "an allocation failed");
    band_occupied_[0].value.clear();
    reach_.reset(cells_);
    advance_band<false>(0, from, step_number, cell_step, recombiner, diagnostics, next);
    return false;
}

template <int D>
void Schedule<D>::run(const LumpState<D>& from, double step_number, const CellStep<D>& cell_step,
                      Recombiner<D>& recombiner, DiffusionPasses<D>& passes, LumpState<D>& next,
                      StepDiagnostics<D>& diagnostics, Transport<D>& transport) {
    const int threads = threads_;
    for (auto& f : failure_) f.value.reset();
    for (auto& spare : spare_failure_)
        if (!spare.value) spare.value = std::make_unique<Error>(Errc::out_of_memory, "an allocation failed");
    // each band's next list as long as its list now: a steady flow's lists do not regrow
    for (int t = 0; t < bands_; ++t) band_occupied_[t].value.reserve(slice(from.occupied, t + 1) - slice(from.occupied, t));
    auto advance = [&](int band) {
        if (distributed_) advance_band<true>(band, from, step_number, cell_step, recombiner, diagnostics, next);
        else advance_band<false>(band, from, step_number, cell_step, recombiner, diagnostics, next);
    };
    // the first failure in cell order: bands are in cell order
    auto first_failure = [&](long& key) -> const Error* {
        for (std::size_t b = 0; b < failure_.size(); ++b)
            if (failure_[b].value) {
                key = failure_key_[b].value;
                return failure_[b].value.get();
            }
        return nullptr;
    };
    // between the stages: agree on success with the other boxes, hand over the leaving pieces
    bool failed = false;
    auto hand_over = [&] {
        long key = 0;
        const Error* local = first_failure(key);
        failed = transport.agree(local, key) != nullptr;
        if (failed) return;
        all_leaving_.clear();
        for (const auto& band : leaving_) all_leaving_.insert(all_leaving_.end(), band.value.begin(), band.value.end());
        transport.exchange_pieces(all_leaving_, arriving_);
    };
    // stage 4 [MODEL §5]: before pass `axis`, a distributed box fetches the sums it reads
    auto fetch = [&](int axis) {
        if (failed || !distributed_) return;
        try {
            passes.fetch(axis, recombiner, transport);
        } catch (...) {
            keep_failure(0, -1);
            failed = true;
        }
    };
    auto pass = [&](int axis, int band) {
        passes.gather(axis, band_begin(band), band_begin(band + 1), band, recombiner,
                      band_sums_[static_cast<std::size_t>(band)].value);
    };
    if (threads == 1) {
        const bool early = advance_alone(from, step_number, cell_step, recombiner, passes, next, diagnostics);
        try {
            hand_over();
        } catch (...) {
            keep_failure(0, -1);
            failed = true;
        }
        if (!failed && !early) collect_band(0, recombiner);
        for (int axis = 0; passes.on() && axis < D; ++axis) {
            fetch(axis);
            if (failed) break;
            pass(axis, 0);
            passes.swap(recombiner);
        }
        if (!failed && !early) recombine_band(0, step_number, recombiner, next);
    } else {
        // The bands (bands_for_threads: more than the threads) go to threads as they come free (OpenMP's
        // dynamic schedule): a slower thread, or one whose bands hold more occupied cells, takes fewer, and
        // any grant of threads (OMP_THREAD_LIMIT, OMP_DYNAMIC, a call from the host's parallel region) runs
        // every band, with the band order's bits. A small step takes no team: a second thread, even one that
        // waits, slows the host's work between steps (bench/step_benchmark times the reference both ways).
        const int bands = bands_;
        const bool with_team = static_cast<long>(from.occupied.size()) >= serial_below_;
        #pragma omp parallel num_threads(threads) if (with_team)
        {
            #pragma omp for schedule(dynamic, 1)
            for (int band = 0; band < bands; ++band) advance(band);
            // (implicit barrier)
            #pragma omp single
            {
                try {
                    hand_over();
                } catch (...) {
                    keep_failure(0, -1);
                    failed = true;
                }
            }  // (implicit barrier)
            if (!failed && !passes.on()) {
                // a band's collection and recombination touch its own cells only: one after the other
                #pragma omp for schedule(dynamic, 1)
                for (int band = 0; band < bands; ++band) {
                    collect_band(band, recombiner);
                    recombine_band(band, step_number, recombiner, next);
                }
            } else if (!failed) {
                #pragma omp for schedule(dynamic, 1)
                for (int band = 0; band < bands; ++band) collect_band(band, recombiner);
                // a pass reads its neighbours' sums: every band's collection (or pass) done first
                // (the loops' implicit barriers)
                for (int axis = 0; axis < D; ++axis) {
                    #pragma omp single
                    fetch(axis);  // (implicit barrier)
                    if (failed) break;
                    #pragma omp for schedule(dynamic, 1)
                    for (int band = 0; band < bands; ++band) pass(axis, band);
                    #pragma omp single
                    passes.swap(recombiner);  // (implicit barrier)
                }
                if (!failed) {
                    #pragma omp for schedule(dynamic, 1)
                    for (int band = 0; band < bands; ++band) recombine_band(band, step_number, recombiner, next);
                }
            }
        }
    }
    long key = 0;
    const Error* local = first_failure(key);
    if (const Error* failure = transport.agree(local, key)) throw Error(*failure);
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
