// Atomic file output: a reader (or a crash) sees the previous file or the whole new one, never a
// half-written file.
#pragma once

#include <string>
#include <string_view>

namespace bipedlqr::report {

/// Writes `contents` to `path`: into a temporary file beside it (`<path>.tmp.<pid>.<n>`, same
/// directory, so the rename cannot cross file systems), flushed and closed, then renamed over
/// `path` (POSIX rename is atomic). The directory must exist. No fsync: atomic against readers and
/// process crashes, not against power loss.
/// Throws InvalidArgument if `path` is empty or is a directory; IoError naming the path and the OS
/// error if the temporary cannot be created, written or renamed (the temporary is removed then).
void write_file_atomic(const std::string& path, std::string_view contents);

/// Creates `directory` and its parents if missing. Throws InvalidArgument if `directory` is empty,
/// IoError if it cannot be created or exists as a non-directory.
void ensure_directory(const std::string& directory);

}  // namespace bipedlqr::report
