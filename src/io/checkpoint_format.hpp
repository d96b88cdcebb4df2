// Checkpoint format: a self-describing, versioned byte string with a checksum.
//
//   magic "LPMCHKPT" | u32 format version | u32 byte-order mark 0x01020304 | u64 payload bytes |
//   payload | u64 FNV-1a checksum of everything before it
//
// The payload is the scene as text ("name = value" lines) followed by the simulation state as
// length-prefixed arrays, in native byte order (the mark tells a reader of the other order).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace lpm {

constexpr std::uint32_t kCheckpointVersion = 1;

class ByteWriter {
public:
    template <class T>
    void put(const T& value) {
        const auto* raw = reinterpret_cast<const std::uint8_t*>(&value);
        bytes_.insert(bytes_.end(), raw, raw + sizeof value);
    }
    void put_text(const std::string& text) {
        put<std::uint64_t>(text.size());
        bytes_.insert(bytes_.end(), text.begin(), text.end());
    }
    template <class T, class Allocator>
    void put_array(const std::vector<T, Allocator>& values) {
        put<std::uint64_t>(values.size());
        const auto* raw = reinterpret_cast<const std::uint8_t*>(values.data());
        bytes_.insert(bytes_.end(), raw, raw + values.size() * sizeof(T));
    }
    std::vector<std::uint8_t>& bytes() { return bytes_; }

private:
    std::vector<std::uint8_t> bytes_;
};

// Reads what ByteWriter wrote; every read past the end, or an array of an unexpected length,
// throws Errc::corrupt.
class ByteReader {
public:
    ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), left_(size) {}
    template <class T>
    T get() {
        T value;
        std::memcpy(&value, take(sizeof value), sizeof value);
        return value;
    }
    std::string get_text();
    // fills `values` (already sized as the state needs) from an array of exactly that length
    template <class T, class Allocator>
    void get_array(std::vector<T, Allocator>& values, const char* what) {
        const auto count = get<std::uint64_t>();
        check_length(count, values.size(), what);
        if (count) std::memcpy(values.data(), take(count * sizeof(T)), count * sizeof(T));
    }
    std::size_t left() const { return left_; }

private:
    const std::uint8_t* take(std::size_t bytes);
    static void check_length(std::uint64_t found, std::size_t expected, const char* what);
    const std::uint8_t* data_;
    std::size_t left_;
};

std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size);

// Wraps a payload in the header and checksum.
std::vector<std::uint8_t> frame_checkpoint(const std::vector<std::uint8_t>& payload);
// Checks header and checksum (throws CORRUPT / VERSION) and returns a reader of the payload.
ByteReader open_checkpoint(const void* buffer, std::size_t size);

// Writes to `path` + a unique suffix, flushes it to disk, then renames it over `path`.
void write_file_atomically(const std::string& path, const std::vector<std::uint8_t>& bytes);
std::vector<std::uint8_t> read_file(const std::string& path);

}  // namespace lpm
