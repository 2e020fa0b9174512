// Atomic file output: a reader (or a crash) sees the previous file or the whole new one, never a
// half-written file.
#pragma once

#include <string>
#include <string_view>

namespace bipedlqr::report {

/// Writes `contents` to `path`: into a temporary file beside it (temporary_path, same directory, so
/// the rename cannot cross file systems), flushed and closed, then renamed over `path` (POSIX rename
/// is atomic). The stale temporaries of `path` are removed first (remove_stale_temporaries). The directory must exist.
/// No fsync: atomic against readers and process crashes, not against power loss. Throws InvalidArgument if `path` is
/// empty or is a directory; IoError naming the path and the OS error if the temporary cannot be created, written or
/// renamed (the temporary is removed then).
void write_file_atomic(const std::string& path, std::string_view contents);

/// `<path>.tmp.<pid>.<n>`: a name beside `path` unique to this process and call, so that concurrent
/// writers of one path never share a temporary, and a dead writer's can be told from a live one's.
std::string temporary_path(const std::string& path);

/// Removes the temporaries `<path>.tmp.<pid>.<n>` beside `path`, files or directories, whose
/// process is gone (kill(pid, 0) fails with ESRCH): what a killed write_file_atomic or OutputSet
/// left. Those of a live process (or of one of another user, EPERM), and this process', stay.
/// Returns how many it removed; never throws (one it cannot remove stays). A pid reused by a new
/// process keeps its temporary until that process ends.
int remove_stale_temporaries(const std::string& path);

/// Creates `directory` and its parents if missing. Throws InvalidArgument if `directory` is empty,
/// IoError if it cannot be created or exists as a non-directory.
void ensure_directory(const std::string& directory);

}  // namespace bipedlqr::report
