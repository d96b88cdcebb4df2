// Plain values in and out of a byte message (what travels between the processes of one machine
// architecture: the distributed transport's pieces and failures, diffusion's fetched sums).
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

namespace lpm {

template <class T>
void put(std::vector<std::uint8_t>& out, const T& value) {
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(&value);
    out.insert(out.end(), bytes, bytes + sizeof(T));
}

// The next value at `in`, which moves past it.
template <class T>
T take(const std::uint8_t*& in) {
    T value;
    std::memcpy(&value, in, sizeof(T));
    in += sizeof(T);
    return value;
}

}  // namespace lpm
