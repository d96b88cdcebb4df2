// Per-cell arrays whose storage starts as the operating system's zero pages: creating an array
// of n cells writes nothing, and a page costs its first touch only where a step or the host
// first writes a cell of it. A realisation of the reference scene occupies 4 % of its cells; a
// zero-filled simulation paid for every cell of every array before its first step.
#pragma once

#include "base/kept_mappings.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include <sys/mman.h>

namespace lpm {

// Whether a T whose bytes are all zero is a value-initialised T (true of arithmetic types;
// structs of doubles that are zero-initialised say so by specialising it).
template <class T>
struct ZeroBytesAreValue : std::is_arithmetic<T> {};

// Where the next per-cell array starts in its first page. Mappings start on a page, so the same
// cell of every array would fall in one set of the L1 cache (indexed by the address's bits 6-11),
// and a step that reads and writes some twenty arrays at a cell evicts its own lines. The k-th
// array starts 7 k mod 64 cache lines in, which cycles through all 64 sets' offsets. One counter
// for every element type: the arrays a step uses together are made together.
inline std::size_t next_array_stagger() {
    static std::atomic<unsigned> arrays{0};
    return (arrays.fetch_add(1, std::memory_order_relaxed) * 7u % 64u) * 64u;
}

// Set by free_zeroed (below) around the one deallocation it makes.
inline thread_local bool deallocating_zeroed = false;

// `mapped` bytes of whole pages: `kept` (a kept mapping of that size, or nullptr), or else a
// fresh anonymous mapping; std::bad_alloc where there is none.
inline void* kept_or_fresh_mapping(void* kept, std::size_t mapped) {
    void* p = kept ? kept : mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    return p;
}

template <class T>
struct ZeroPageAllocator {
    using value_type = T;
    // below this, calloc (its small blocks come from the heap and are zeroed there)
    static constexpr std::size_t kPages = std::size_t{64} << 10;
    // the mappings' unit (a multiple of it on every Linux target); each gets one more
    static constexpr std::size_t kPage = 4096;

    // the array, one page more for its stagger, in whole pages
    static constexpr std::size_t mapped_bytes(std::size_t bytes) { return (bytes + 2 * kPage - 1) / kPage * kPage; }

    ZeroPageAllocator() = default;
    template <class U>
    ZeroPageAllocator(const ZeroPageAllocator<U>&) {}

    T* allocate(std::size_t n) {
        if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
        const std::size_t bytes = n * sizeof(T);
        if (bytes >= kPages) {
            if (bytes > static_cast<std::size_t>(-1) - 2 * kPage) throw std::bad_alloc();
            const std::size_t mapped = mapped_bytes(bytes);
            // a kept one holds zeros, as a fresh one (base/kept_mappings.hpp)
            void* p = kept_or_fresh_mapping(take_kept_mapping(mapped), mapped);
#ifdef MADV_HUGEPAGE
            // a large array (never a kept one) in 2 MiB pages where the system allows it
            // (transparent_hugepage = madvise): hundreds of times fewer faults and TLB misses
            // for a step that streams some fifty arrays; only advice, so a refusal changes nothing
            if (mapped > kMaxKeptMapping) madvise(p, mapped, MADV_HUGEPAGE);
#endif
            return reinterpret_cast<T*>(static_cast<char*>(p) + next_array_stagger());
        }
        void* p = std::calloc(n == 0 ? 1 : n, sizeof(T));
        if (!p) throw std::bad_alloc();
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) noexcept {
        if (n * sizeof(T) >= kPages) {
            const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(p);  // the mapping starts at its page
            void* base = reinterpret_cast<void*>(at - at % kPage);
            const std::size_t mapped = mapped_bytes(n * sizeof(T));
            if (!(deallocating_zeroed ? keep_zero_mapping(base, mapped) : keep_mapping(base, mapped)))
                munmap(base, mapped);
        } else {
            std::free(p);
        }
    }
    // value-initialisation: the storage is zero already (nothing to write, no page touched)
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        if constexpr (!ZeroBytesAreValue<U>::value) ::new (static_cast<void*>(p)) U();
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const ZeroPageAllocator<U>&) const { return true; }
    template <class U>
    bool operator!=(const ZeroPageAllocator<U>&) const { return false; }
};

// An allocator for scratch lists whose contents need no zeros (the step's filed pieces): from
// 16 KiB on, whole pages of a mapping that is kept as it is when freed (base/kept_mappings.hpp,
// take_kept_scratch) for the next list of its size; below that, the heap. Not the heap for
// larger lists: the ones a simulation frees at its end can leave the heap's top free beyond
// glibc's trim threshold, which hands those pages back to the system, and the next short
// simulation's step first-touched them again (the reference experiment's realisations, where
// the host keeps its buffers: some 40 page faults a step at about 13 µs each on this project's
// machine). Lower than ZeroPageAllocator's threshold: a list needs no page of stagger, and the
// heap blocks of per-cell arrays below 64 KiB are freed once, not regrown every step.
template <class T>
struct ScratchAllocator {
    static_assert(alignof(T) <= __STDCPP_DEFAULT_NEW_ALIGNMENT__, "operator new(bytes) aligns T");
    using value_type = T;
    static constexpr std::size_t kMapped = std::size_t{16} << 10;
    static constexpr std::size_t kPage = ZeroPageAllocator<T>::kPage;
    static constexpr std::size_t mapped_bytes(std::size_t bytes) { return (bytes + kPage - 1) / kPage * kPage; }

    ScratchAllocator() = default;
    template <class U>
    ScratchAllocator(const ScratchAllocator<U>&) {}

    T* allocate(std::size_t n) {
        if (n > (static_cast<std::size_t>(-1) - kPage) / sizeof(T)) throw std::bad_alloc();
        const std::size_t bytes = n * sizeof(T);
        if (bytes < kMapped) return static_cast<T*>(::operator new(bytes));
        const std::size_t mapped = mapped_bytes(bytes);
        return static_cast<T*>(kept_or_fresh_mapping(take_kept_scratch(mapped), mapped));
    }
    void deallocate(T* p, std::size_t n) noexcept {
        const std::size_t bytes = n * sizeof(T);
        if (bytes < kMapped) return ::operator delete(p);
        const std::size_t mapped = mapped_bytes(bytes);
        if (!keep_scratch_mapping(p, mapped)) munmap(p, mapped);
    }
    template <class U>
    bool operator==(const ScratchAllocator<U>&) const { return true; }
    template <class U>
    bool operator!=(const ScratchAllocator<U>&) const { return false; }
};

// A per-cell array. Build a zeroed one as CellArray<T>(n) (no writes), not with assign(n, 0),
// which writes every entry.
template <class T>
using CellArray = std::vector<T, ZeroPageAllocator<T>>;

// Frees `array`, whose owner knows that every entry is zero (an invariant it keeps, such as the
// recombiner's sums between steps, or a state it has just cleared at its listed cells): its
// mapping is kept without reading its pages for written bytes (base/kept_mappings.hpp).
template <class T>
void free_zeroed(CellArray<T>& array) noexcept {
    deallocating_zeroed = true;
    CellArray<T>().swap(array);  // the old storage is freed as the temporary goes
    deallocating_zeroed = false;
}

// The lattice's real-valued per-cell quantities.
using CellValues = CellArray<double>;

// A bit per cell in 64-bit words (the cells a step's pieces reached): whether `cell`'s is set.
inline bool is_marked(const CellArray<std::uint64_t>& marks, long cell) {
    return (marks[static_cast<std::size_t>(cell) >> 6] >> (cell & 63)) & 1;
}
// The marks of cells [first, first + count) (count <= 64), bit i for cell first + i.
inline std::uint64_t marks_of(const std::uint64_t* marks, long first, int count) {
    const std::size_t word = static_cast<std::size_t>(first) >> 6;
    const int shift = static_cast<int>(first & 63);
    std::uint64_t bits = marks[word] >> shift;
    if (shift > 0 && shift + count > 64) bits |= marks[word + 1] << (64 - shift);
    return count == 64 ? bits : bits & ((std::uint64_t{1} << count) - 1);
}

}  // namespace lpm
