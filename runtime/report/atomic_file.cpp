#include "runtime/report/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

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
  // Unique per process and call, so concurrent writers of the same path never share a temporary.
  static std::atomic<unsigned long> counter{0};
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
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
