// liblpm_mpi: the Communicator of engine/communicator.hpp over MPI, and the entry points of
// lpm/lpm_mpi.h, which hand it to liblpm through its versioned hook (api/distributed_hook.hpp).
// MPI stays in this library: liblpm and lpm/lpm.h never see it.
#include "lpm/lpm_mpi.h"

#include "api/distributed_hook.hpp"
#include "engine/communicator.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <new>
#include <stdexcept>
#include <vector>

namespace {

// MPI counts are int: larger messages go as that many MPI_BYTE blocks of 2^30
constexpr std::size_t kChunk = std::size_t{1} << 30;

class MpiCommunicator final : public lpm::Communicator {
public:
    explicit MpiCommunicator(MPI_Comm comm) {
        MPI_Comm_dup(comm, &comm_);
        MPI_Comm_rank(comm_, &rank_);
        MPI_Comm_size(comm_, &size_);
    }
    ~MpiCommunicator() override { MPI_Comm_free(&comm_); }

    int rank() const override { return rank_; }
    int size() const override { return size_; }

    void all_gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                    std::vector<std::size_t>& sizes) override {
        std::vector<int> counts, displacements;
        const bool fits = gather_sizes(mine, sizes, counts, displacements, true);
        bool allocated = fits;
        try {
            if (fits) all.resize(total(sizes));
        } catch (const std::bad_alloc&) {
            allocated = false;
        }
        // one rank short of memory: every rank fails alike, none waits in the gather
        if (!everywhere(allocated)) {
            if (!fits) throw std::length_error("a gather of more than 2 GB");
            throw std::bad_alloc();
        }
        MPI_Allgatherv(mine.data(), static_cast<int>(mine.size()), MPI_BYTE, all.data(), counts.data(),
                       displacements.data(), MPI_BYTE, comm_);
        bytes_sent += mine.size() * static_cast<std::uint64_t>(size_ - 1);
        bytes_received += all.size() - mine.size();
    }

    void gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                std::vector<std::size_t>& sizes) override {
        std::vector<int> counts, displacements;
        const bool fits = gather_sizes(mine, sizes, counts, displacements, false);
        bool allocated = fits;
        try {
            if (fits) all.assign(rank_ == 0 ? total(sizes) : 0, 0);
        } catch (const std::bad_alloc&) {
            allocated = false;
        }
        if (!everywhere(allocated)) {
            if (!everywhere(fits)) throw std::length_error("a gather of more than 2 GB");
            throw std::bad_alloc();
        }
        MPI_Gatherv(mine.data(), static_cast<int>(mine.size()), MPI_BYTE, all.data(), counts.data(),
                    displacements.data(), MPI_BYTE, 0, comm_);
        if (rank_ != 0) {
            sizes.clear();
            bytes_sent += mine.size();
        }
    }

    // The sparse exchange (NBX, Hoefler et al. 2010): synchronous sends to the ranks that get
    // data, receives of whatever is probed, and a non-blocking barrier entered once this rank's
    // sends were received; when the barrier completes, every message has arrived. No rank
    // learns about ranks it exchanges nothing with, so the cost grows with the neighbours.
    void exchange(const std::vector<std::vector<std::uint8_t>>& send,
                  std::vector<std::vector<std::uint8_t>>& recv) override {
        const int tag = kTags[round_++ % 2];  // consecutive exchanges cannot mix their messages
        std::vector<MPI_Request> sends;
        for (int r = 0; r < size_; ++r) {
            const std::vector<std::uint8_t>& message = send[static_cast<std::size_t>(r)];
            if (message.empty()) continue;
            if (message.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
                throw std::length_error("a piece message of more than 2 GB");
            sends.emplace_back();
            MPI_Issend(message.data(), static_cast<int>(message.size()), MPI_BYTE, r, tag, comm_, &sends.back());
            bytes_sent += message.size();
            messages_sent += 1;
        }
        recv.resize(static_cast<std::size_t>(size_));
        for (auto& message : recv) message.clear();
        MPI_Request barrier = MPI_REQUEST_NULL;
        bool in_barrier = false, short_of_memory = false;
        for (;;) {
            int arrived = 0;
            MPI_Status status;
            MPI_Iprobe(MPI_ANY_SOURCE, tag, comm_, &arrived, &status);
            if (arrived) {
                int count = 0;
                MPI_Get_count(&status, MPI_BYTE, &count);
                std::vector<std::uint8_t>& into = recv[static_cast<std::size_t>(status.MPI_SOURCE)];
                try {
                    into.resize(static_cast<std::size_t>(count));
                    MPI_Recv(into.data(), count, MPI_BYTE, status.MPI_SOURCE, tag, comm_, MPI_STATUS_IGNORE);
                } catch (const std::bad_alloc&) {
                    // no room for it: receive it into nothing (a truncation, reported, not fatal)
                    // so that the exchange still completes everywhere, and fail after it
                    short_of_memory = true;
                    std::uint8_t none = 0;
                    MPI_Comm_set_errhandler(comm_, MPI_ERRORS_RETURN);
                    MPI_Recv(&none, 0, MPI_BYTE, status.MPI_SOURCE, tag, comm_, MPI_STATUS_IGNORE);
                    MPI_Comm_set_errhandler(comm_, MPI_ERRORS_ARE_FATAL);
                }
                bytes_received += static_cast<std::uint64_t>(count);
            }
            if (!in_barrier) {
                int sent = 0;
                MPI_Testall(static_cast<int>(sends.size()), sends.data(), &sent, MPI_STATUSES_IGNORE);
                if (sent) {
                    MPI_Ibarrier(comm_, &barrier);
                    in_barrier = true;
                }
            } else {
                int done = 0;
                MPI_Test(&barrier, &done, MPI_STATUS_IGNORE);
                if (done) break;
            }
        }
        if (short_of_memory) throw std::bad_alloc();  // this rank only: the caller agrees on it
    }

    void sum(std::int64_t* values, std::size_t count) override {
        MPI_Allreduce(MPI_IN_PLACE, values, static_cast<int>(count), MPI_INT64_T, MPI_SUM, comm_);
    }

    void min(std::int64_t* values, std::size_t count) override {
        MPI_Allreduce(MPI_IN_PLACE, values, static_cast<int>(count), MPI_INT64_T, MPI_MIN, comm_);
    }

    void broadcast(std::vector<std::uint8_t>& bytes) override {
        std::uint64_t length = bytes.size();
        MPI_Bcast(&length, 1, MPI_UINT64_T, 0, comm_);
        bytes.resize(static_cast<std::size_t>(length));
        for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
            const std::size_t n = std::min(kChunk, bytes.size() - at);
            MPI_Bcast(bytes.data() + at, static_cast<int>(n), MPI_BYTE, 0, comm_);
        }
    }

private:
    static constexpr int kTags[2] = {7301, 7302};

    static std::size_t total(const std::vector<std::size_t>& sizes) {
        std::size_t sum = 0;
        for (std::size_t s : sizes) sum += s;
        return sum;
    }
    // Whether `ok` holds on every rank.
    bool everywhere(bool ok) {
        int flag = ok ? 1 : 0;
        MPI_Allreduce(MPI_IN_PLACE, &flag, 1, MPI_INT, MPI_MIN, comm_);
        return flag == 1;
    }
    // every rank's size (on every rank, or on rank 0 only), and MPI's int counts for them;
    // false where the total does not fit MPI's int counts
    bool gather_sizes(const std::vector<std::uint8_t>& mine, std::vector<std::size_t>& sizes,
                      std::vector<int>& counts, std::vector<int>& displacements, bool on_every_rank) {
        std::uint64_t length = mine.size();
        std::vector<std::uint64_t> lengths(static_cast<std::size_t>(size_));
        if (on_every_rank) MPI_Allgather(&length, 1, MPI_UINT64_T, lengths.data(), 1, MPI_UINT64_T, comm_);
        else MPI_Gather(&length, 1, MPI_UINT64_T, lengths.data(), 1, MPI_UINT64_T, 0, comm_);
        sizes.assign(lengths.begin(), lengths.end());
        counts.resize(sizes.size());
        displacements.resize(sizes.size());
        std::uint64_t at = 0;
        for (std::size_t r = 0; r < sizes.size(); ++r) {
            if (at + sizes[r] > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) return false;
            counts[r] = static_cast<int>(sizes[r]);
            displacements[r] = static_cast<int>(at);
            at += sizes[r];
        }
        return true;
    }

    MPI_Comm comm_ = MPI_COMM_NULL;
    int rank_ = 0, size_ = 1;
    std::uint64_t round_ = 0;
};

constexpr int MpiCommunicator::kTags[2];

lpm_status distributed(const char* function, MPI_Comm comm, int from, const lpm_scene* scene, const void* buffer,
                       std::size_t size, const char* path, const long* lo, const long* hi, lpm_sim** sim) {
    // owned by liblpm from here on, whatever the outcome
    auto* communicator = new MpiCommunicator(comm);
    return lpm_internal_distributed_sim(lpm::Communicator::kVersion, function, communicator, from, scene, buffer,
                                        size, path, lo, hi, sim);
}

}  // namespace

extern "C" {

lpm_status lpm_sim_create_mpi(const lpm_scene* scene, MPI_Comm comm, const long lo[3], const long hi[3],
                              lpm_sim** sim) {
    return distributed("lpm_sim_create_mpi", comm, LPM_INTERNAL_FROM_SCENE, scene, nullptr, 0, nullptr, lo, hi, sim);
}

lpm_status lpm_sim_create_mpi_f(const lpm_scene* scene, MPI_Fint comm, const long lo[3], const long hi[3],
                                lpm_sim** sim) {
    return distributed("lpm_sim_create_mpi_f", MPI_Comm_f2c(comm), LPM_INTERNAL_FROM_SCENE, scene, nullptr, 0,
                       nullptr, lo, hi, sim);
}

lpm_status lpm_sim_load_mpi(const void* buffer, size_t size, MPI_Comm comm, const long lo[3], const long hi[3],
                            lpm_sim** sim) {
    return distributed("lpm_sim_load_mpi", comm, LPM_INTERNAL_FROM_BUFFER, nullptr, buffer, size, nullptr, lo, hi,
                       sim);
}

lpm_status lpm_sim_load_file_mpi(const char* path, MPI_Comm comm, const long lo[3], const long hi[3],
                                 lpm_sim** sim) {
    return distributed("lpm_sim_load_file_mpi", comm, LPM_INTERNAL_FROM_FILE, nullptr, nullptr, 0, path, lo, hi,
                       sim);
}

}  // extern "C"
