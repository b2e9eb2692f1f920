#include "engine/atomic_file.h"

#include "engine/log.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace lc {
namespace {

std::filesystem::path temporary_for(const std::filesystem::path& path) {
    static std::atomic<unsigned> counter{0};
    return path.parent_path() / cat(".", path.filename().string(), ".tmp-", ::getpid(), "-", counter++);
}

[[noreturn]] void fail(const std::filesystem::path& path, const char* what, int error) {
    throw std::runtime_error(cat(path.string(), ": ", what, " (", std::strerror(error), ")"));
}

}  // namespace

void write_bytes(const std::filesystem::path& path, std::span<const char> bytes) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail(path, "cannot create", errno);
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int error = n < 0 ? errno : ENOSPC;
            ::close(fd);
            fail(path, "cannot write", error);
        }
        done += static_cast<std::size_t>(n);
    }
    // Delayed allocation can report a full disk only here.
    if (::fsync(fd) != 0 && errno != EINVAL) {
        const int error = errno;
        ::close(fd);
        fail(path, "cannot write", error);
    }
    if (::close(fd) != 0) fail(path, "cannot write", errno);
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path& temporary)>& write) {
    const std::filesystem::path temporary = temporary_for(path);
    try {
        write(temporary);
        std::error_code ec;
        std::filesystem::rename(temporary, path, ec);
        if (ec) throw std::runtime_error(cat(path.string(), ": cannot replace (", ec.message(), ")"));
    } catch (...) {
        std::error_code ignored;
        std::filesystem::remove(temporary, ignored);
        throw;
    }
}

void write_bytes_atomically(const std::filesystem::path& path, std::span<const char> bytes) {
    write_file_atomically(path, [&](const std::filesystem::path& temporary) { write_bytes(temporary, bytes); });
}

}  // namespace lc
