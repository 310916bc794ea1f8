// SPDX-License-Identifier: Apache-2.0
// Whole-file reading and atomic writing (temporary file in the target folder + rename).
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "ptm/error.hpp"
#include "format/codec.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"

namespace ptm {

std::vector<std::uint8_t> readFileBytes(const std::string& path) {
    std::uint64_t size = 0;
    return detail::readFilePrefix(path, std::numeric_limits<std::size_t>::max(), size);
}

namespace detail {

std::vector<std::uint8_t> readFilePrefix(const std::string& path, std::size_t maxBytes, std::uint64_t& fileSize) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw Error("is a folder, not a file", path);
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw Error(std::string("cannot open: ") + std::strerror(errno), path);
    const std::streamoff size = in.tellg();
    if (size < 0) throw Error("cannot determine the file size", path);
    fileSize = std::uint64_t(size);
    const std::size_t n = std::size_t(std::min<std::uint64_t>(fileSize, maxBytes));
    std::vector<std::uint8_t> bytes;
    allocateOrRefuse([&] { bytes.resize(n); }, n, "the file", path);
    in.seekg(0);
    if (n > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(n))) throw Error("read error", path);
    return bytes;
}

}  // namespace detail

namespace {
// The temporary files being written, for removePendingTemporaryFiles(), which a signal handler
// calls: fixed slots (no allocation), published through an atomic state. A write that finds no
// free slot (more than kSlots at once) or a longer path still works, it is just not covered.
constexpr int kSlots = 32;
constexpr std::size_t kSlotPath = 4096;
enum SlotState : int { kFree, kFilling, kPending };
struct PendingSlot {
    std::atomic<int> state{kFree};
    char path[kSlotPath];
};
PendingSlot pendingSlots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free, "signal handlers need lock-free atomics");

int registerPending(const std::string& path) {
    if (path.size() >= kSlotPath) return -1;
    for (int i = 0; i < kSlots; ++i) {
        int expected = kFree;
        if (!pendingSlots[i].state.compare_exchange_strong(expected, kFilling)) continue;
        std::memcpy(pendingSlots[i].path, path.c_str(), path.size() + 1);
        pendingSlots[i].state.store(kPending);
        return i;
    }
    return -1;
}

void releasePending(int slot) {
    if (slot >= 0) pendingSlots[slot].state.store(kFree);
}

// Closes and removes the temporary file unless it was renamed into place.
struct TempFile {
    std::string path;
    int fd = -1;
    int slot = -1;
    bool keep = false;
    ~TempFile() {
        if (fd >= 0) ::close(fd);
        if (!keep && !path.empty()) ::unlink(path.c_str());
        releasePending(slot);
    }
};
}  // namespace

void removePendingTemporaryFiles() noexcept {
    for (auto& s : pendingSlots)
        if (s.state.load() == kPending) ::unlink(s.path);
}

namespace detail {

void writeFileAtomically(const std::string& path, const std::function<void(const ByteSink&)>& produce) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    if (target.filename().empty()) throw Error("not a file name", path);
    const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
    // Same folder as the target, so the final rename never crosses file systems.
    // O_EXCL on a fresh name instead of mkstemp: the kernel then applies the umask to 0666,
    // so the result gets the permissions any other new file would.
    static std::atomic<unsigned> counter{0};
    TempFile tmp;
    for (int attempt = 0; tmp.fd < 0; ++attempt) {
        // Built piecewise: GCC 12 warns falsely (-Wrestrict) on "." + std::string.
        std::string leaf = ".";
        leaf += target.filename().string();
        leaf += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
        tmp.path = (folder / leaf).string();
        // Registered before it exists, so a signal between open() and here cannot miss it.
        tmp.slot = registerPending(tmp.path);
        tmp.fd = ::open(tmp.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (tmp.fd < 0) {
            const int err = errno;
            releasePending(tmp.slot);  // a leftover of an earlier process with our pid: try the next name
            tmp.slot = -1;
            if (err == EEXIST && attempt <= 100) continue;
            tmp.path.clear();
            throw Error("cannot create a file in folder '" + folder.string() + "': " + std::strerror(err), path);
        }
    }

    produce([&](std::span<const std::uint8_t> bytes) {
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::write(tmp.fd, bytes.data() + done, bytes.size() - done);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) throw Error(std::string("write failed: ") + std::strerror(errno), path);
            done += std::size_t(n);
        }
    });
    const int fd = tmp.fd;
    tmp.fd = -1;
    if (::close(fd) != 0) throw Error(std::string("write failed: ") + std::strerror(errno), path);
    if (::rename(tmp.path.c_str(), path.c_str()) != 0)
        throw Error(std::string("cannot replace the file: ") + std::strerror(errno), path);
    tmp.keep = true;
}

}  // namespace detail

void writeFileAtomically(const std::string& path, std::span<const std::uint8_t> bytes) {
    detail::writeFileAtomically(path, [&](const detail::ByteSink& sink) { sink(bytes); });
}

}  // namespace ptm
