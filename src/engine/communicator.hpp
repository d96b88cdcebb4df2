// What a distributed lattice needs of a message-passing library: a handful of collectives over
// bytes and integers. The MPI library (src/mpi/) implements it over its duplicated
// communicator; the engine (engine/distributed_transport.hpp) builds everything it exchanges on
// these calls, so liblpm itself never depends on MPI. Every call is collective over all ranks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lpm {

class Communicator {
public:
    // The interface's version: the MPI library refuses to plug into a liblpm of another one.
    static constexpr int kVersion = 1;

    virtual ~Communicator() = default;  // collective: frees the duplicated communicator
    virtual int rank() const = 0;
    virtual int size() const = 0;
    // Every rank's bytes, concatenated in rank order, on every rank, with each rank's size.
    virtual void all_gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                            std::vector<std::size_t>& sizes) = 0;
    // The same, on rank 0 only (elsewhere `all` and `sizes` are left empty).
    virtual void gather(const std::vector<std::uint8_t>& mine, std::vector<std::uint8_t>& all,
                        std::vector<std::size_t>& sizes) = 0;
    // send[r] goes to rank r (empty: no message); recv[r] is what rank r sent here. Only
    // non-empty messages travel, and a rank learns who sends to it without an all-to-all.
    virtual void exchange(const std::vector<std::vector<std::uint8_t>>& send,
                          std::vector<std::vector<std::uint8_t>>& recv) = 0;
    // Element-wise integer sum over all ranks, in place (exact: integers).
    virtual void sum(std::int64_t* values, std::size_t count) = 0;
    // Element-wise minimum over all ranks, in place.
    virtual void min(std::int64_t* values, std::size_t count) = 0;
    // Rank 0's bytes to every rank.
    virtual void broadcast(std::vector<std::uint8_t>& bytes) = 0;
    // Bytes this rank sent and received, and messages it sent, since it was created.
    std::uint64_t bytes_sent = 0, bytes_received = 0, messages_sent = 0;
};

}  // namespace lpm
