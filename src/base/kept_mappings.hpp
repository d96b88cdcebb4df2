// Freed per-cell mappings kept for the next arrays of the same size (base/cell_array.hpp).
//
// A host that runs many short simulations (the reference experiment's realisations: create,
// fill, one step, read, destroy) first-touches every page it writes, every time: on this
// machine a first touch costs about 1 µs, writing zeros over a page about a tenth of that
// (bench/step_benchmark). So a freed mapping of at most kMaxKeptMapping bytes is not unmapped:
// the pages that were written are zeroed again (the resident pages that hold a non-zero byte)
// and the mapping waits for the next array of exactly its size, at most kMaxKeptBytes of them
// in all (the oldest are unmapped first). A kept mapping is all zeros, as a fresh one is, but for
// the scratch lists' (below), which are kept as they are and go to scratch lists only.
#pragma once

#include <cstddef>

namespace lpm {

constexpr std::size_t kMaxKeptMapping = std::size_t{4} << 20;  // bytes of one kept mapping
constexpr std::size_t kMaxKeptBytes = std::size_t{64} << 20;   // bytes of all kept mappings

// A kept mapping of exactly `bytes` (all zeros), or nullptr when none is kept.
void* take_kept_mapping(std::size_t bytes) noexcept;
// Zeroes the written pages of the mapping at `base` (`bytes` long, page-aligned) and keeps it;
// false where it is not kept (too large, or no room left): the caller unmaps it.
bool keep_mapping(void* base, std::size_t bytes) noexcept;
// The same for a mapping whose owner vouches that every byte is zero (an invariant it keeps):
// no page is read. Built with LPM_CHECK_VOUCHED_ZEROS (the ci and sanitize presets), the pages
// are read all the same and a nonzero byte aborts the process, so that the tests catch an owner
// that vouches wrongly.
bool keep_zero_mapping(void* base, std::size_t bytes) noexcept;
// Scratch mappings, whose contents do not matter (the step's lists of pieces): a kept mapping of
// exactly `bytes`, zeros or not, or nullptr; and keeping one as it is, without writing a byte
// (false where it is not kept: the caller unmaps it). They share the kept mappings' room.
void* take_kept_scratch(std::size_t bytes) noexcept;
bool keep_scratch_mapping(void* base, std::size_t bytes) noexcept;
// Unmaps every kept mapping (tests; a host that wants the address space back).
void release_kept_mappings() noexcept;
// The bytes of the mappings kept now.
std::size_t kept_mapping_bytes() noexcept;

}  // namespace lpm
