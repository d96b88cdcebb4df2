#include "io/checkpoint_format.hpp"

#include "base/error.hpp"

#include <cerrno>
#include <cstdio>
#include <fcntl.h>
#include <unistd.h>

namespace lpm {
namespace {

constexpr char kMagic[8] = {'L', 'P', 'M', 'C', 'H', 'K', 'P', 'T'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;
constexpr std::size_t kHeaderBytes = sizeof kMagic + 4 + 4 + 8;

std::uint32_t swapped(std::uint32_t v) {
    return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
}

}  // namespace

std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size) {
    std::uint64_t hash = 0xcbf29ce484222325ull;
    for (std::size_t i = 0; i < size; ++i) {
        hash ^= data[i];
        hash *= 0x100000001b3ull;
    }
    return hash;
}

const std::uint8_t* ByteReader::take(std::size_t bytes) {
    if (bytes > left_)
        fail(Errc::corrupt, "checkpoint is truncated: ", bytes, " bytes needed, ", left_, " left");
    const std::uint8_t* at = data_;
    data_ += bytes;
    left_ -= bytes;
    return at;
}

std::string ByteReader::get_text() {
    const auto length = get<std::uint64_t>();
    if (length > left_) fail(Errc::corrupt, "checkpoint text of ", length, " bytes overruns the buffer");
    const auto* at = take(static_cast<std::size_t>(length));
    return std::string(reinterpret_cast<const char*>(at), static_cast<std::size_t>(length));
}

void ByteReader::check_length(std::uint64_t found, std::size_t expected, const char* what) {
    if (found != expected)
        fail(Errc::corrupt, "checkpoint array '", what, "' has ", found, " entries, the scene needs ", expected);
}

std::vector<std::uint8_t> frame_checkpoint(const std::vector<std::uint8_t>& payload) {
    ByteWriter out;
    for (char c : kMagic) out.put(c);
    out.put<std::uint32_t>(kCheckpointVersion);
    out.put<std::uint32_t>(kByteOrderMark);
    out.put<std::uint64_t>(payload.size());
    auto& bytes = out.bytes();
    bytes.insert(bytes.end(), payload.begin(), payload.end());
    out.put<std::uint64_t>(fnv1a(bytes.data(), bytes.size()));
    return std::move(bytes);
}

ByteReader open_checkpoint(const void* buffer, std::size_t size) {
    const auto* bytes = static_cast<const std::uint8_t*>(buffer);
    if (size < kHeaderBytes + 8 || std::memcmp(bytes, kMagic, sizeof kMagic) != 0)
        fail(Errc::corrupt, "not an lpm checkpoint (", size, " bytes, no 'LPMCHKPT' header)");
    ByteReader header(bytes + sizeof kMagic, kHeaderBytes - sizeof kMagic);
    const auto version = header.get<std::uint32_t>();
    const auto mark = header.get<std::uint32_t>();
    const auto payload = header.get<std::uint64_t>();
    if (mark != kByteOrderMark) {
        if (mark == swapped(kByteOrderMark))
            fail(Errc::version, "checkpoint was written on a machine of the other byte order");
        fail(Errc::corrupt, "checkpoint header is damaged (byte-order mark ", mark, ")");
    }
    if (version != kCheckpointVersion)
        fail(Errc::version, "checkpoint format version ", version, " is not supported (this library reads version ",
             kCheckpointVersion, ")");
    if (payload != size - kHeaderBytes - 8)
        fail(Errc::corrupt, "checkpoint is ", size, " bytes but its header announces ",
             payload + kHeaderBytes + 8, " (truncated or padded)");
    std::uint64_t stored;
    std::memcpy(&stored, bytes + size - 8, 8);
    if (stored != fnv1a(bytes, size - 8))
        fail(Errc::corrupt, "checkpoint checksum does not match: the data is damaged");
    return ByteReader(bytes + kHeaderBytes, static_cast<std::size_t>(payload));
}

void write_file_atomically(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    const std::string temporary = path + ".tmp." + std::to_string(::getpid());
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail(Errc::io, "cannot create '", temporary, "': ", std::strerror(errno));
    std::size_t written = 0;
    while (written < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int error = errno;
            ::close(fd);
            ::unlink(temporary.c_str());
            fail(Errc::io, "cannot write '", temporary, "': ", std::strerror(error));
        }
        written += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0) {
        const int error = errno;
        ::unlink(temporary.c_str());
        fail(Errc::io, "cannot flush '", temporary, "': ", std::strerror(error));
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0) {
        const int error = errno;
        ::unlink(temporary.c_str());
        fail(Errc::io, "cannot rename '", temporary, "' to '", path, "': ", std::strerror(error));
    }
}

std::vector<std::uint8_t> read_file(const std::string& path) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) fail(Errc::io, "cannot open '", path, "': ", std::strerror(errno));
    std::vector<std::uint8_t> bytes;
    std::uint8_t chunk[65536];
    std::size_t n;
    while ((n = std::fread(chunk, 1, sizeof chunk, file)) > 0) bytes.insert(bytes.end(), chunk, chunk + n);
    const bool failed = std::ferror(file) != 0;
    std::fclose(file);
    if (failed) fail(Errc::io, "cannot read '", path, "'");
    return bytes;
}

}  // namespace lpm
