#include "runtime/report/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>
#include <vector>

#include "runtime/common/error.h"

namespace bipedlqr::report {

namespace {

std::string os_error(int err) { return std::strerror(err); }

}  // namespace

void write_file_atomic(const std::string& path, std::string_view contents) {
  if (path.empty()) throw InvalidArgument("write_file_atomic: the path is empty");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InvalidArgument("write_file_atomic: '" + path + "' is a directory");
  remove_stale_temporaries(path);
  const std::string tmp = temporary_path(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw IoError("write_file_atomic: cannot create '" + tmp + "' for '" + path + "': " + os_error(errno));
  bool ok = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size();
  int err = ok ? 0 : errno;
  if (std::fflush(f) != 0 && ok) ok = false, err = errno;
  if (std::fclose(f) != 0 && ok) ok = false, err = errno;
  if (!ok) {
    std::remove(tmp.c_str());
    throw IoError("write_file_atomic: cannot write '" + path + "': " + os_error(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    std::remove(tmp.c_str());
    throw IoError("write_file_atomic: cannot rename the temporary to '" + path + "': " + os_error(err));
  }
}

std::string temporary_path(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

namespace {

// The pid of `name` if it is `<base>.tmp.<pid>.<n>`, else 0.
pid_t temporary_pid(const std::string& name, const std::string& base) {
  const std::string prefix = base + ".tmp.";
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return 0;
  const std::string rest = name.substr(prefix.size());
  const auto dot = rest.find('.');
  const auto digits = [](const std::string& t) {
    return !t.empty() && t.size() <= 18 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  if (dot == std::string::npos || !digits(rest.substr(0, dot)) || !digits(rest.substr(dot + 1))) return 0;
  const long long pid = std::stoll(rest.substr(0, dot));
  return pid > 0 && pid <= std::numeric_limits<pid_t>::max() ? static_cast<pid_t>(pid) : 0;
}

}  // namespace

int remove_stale_temporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p = fs::path(path).lexically_normal();
  std::string base = p.filename().string();
  fs::path parent = p.parent_path();
  if (base.empty()) {  // "dir/": the directory's own name
    base = parent.filename().string();
    parent = parent.parent_path();
  }
  if (base.empty() || base == "." || base == "..") return 0;
  if (parent.empty()) parent = ".";
  std::error_code ec;
  std::vector<fs::path> stale;  // collected first: removing entries while reading the directory may skip some
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const pid_t pid = temporary_pid(it->path().filename().string(), base);
    if (pid == 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge (EPERM)
    stale.push_back(it->path());
  }
  int removed = 0;
  for (const fs::path& t : stale) {
    std::error_code remove_ec;
    fs::remove_all(t, remove_ec);
    removed += !remove_ec;
  }
  return removed;
}

void ensure_directory(const std::string& directory) {
  if (directory.empty()) throw InvalidArgument("ensure_directory: the directory is empty");
  std::error_code ec;
  if (std::filesystem::exists(directory, ec) && !std::filesystem::is_directory(directory, ec))
    throw IoError("ensure_directory: '" + directory + "' exists and is not a directory");
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory))
    throw IoError("ensure_directory: cannot create '" + directory + "': " + (ec ? ec.message() : "not a directory"));
}

}  // namespace bipedlqr::report
