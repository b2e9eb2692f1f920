// Files that are either wholly written or not there: each is written to a
// temporary file in the same folder and renamed over the destination only
// when every byte reached the disk, so a full disk or a crash mid-write never
// leaves a half-written lightmap, scene or image behind.
#pragma once

#include <filesystem>
#include <functional>
#include <span>

namespace lc {

// Calls `write(temporary)`, which must throw on failure; then renames the
// temporary over `path`. On any failure the temporary is removed and the
// exception passes on; `path` keeps its old content.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path& temporary)>& write);

// `bytes` to `path` atomically; throws std::runtime_error naming the file and
// the system's reason (e.g. "No space left on device").
void write_bytes_atomically(const std::filesystem::path& path, std::span<const char> bytes);

// The same without the rename, for writers that stage many files (throws as above).
void write_bytes(const std::filesystem::path& path, std::span<const char> bytes);

}  // namespace lc
