#include "runtime/report/output_set.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE (glibc ≥ 2.28)

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "runtime/common/error.h"

namespace bipedlqr::report {

namespace fs = std::filesystem;

namespace {

// "out/", "out/." and "out" are one target: its temporaries and its rename need the last name.
std::string normal_target(const std::string& target) {
  fs::path p = fs::path(target).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.string();
}

int exchange(const std::string& a, const std::string& b) {
#ifdef RENAME_EXCHANGE
  return ::renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE);
#else
  errno = ENOSYS;
  return -1;
#endif
}

}  // namespace

std::string output_set_refusal(const std::string& directory) {
  std::error_code ec;
  const fs::file_status st = fs::status(directory, ec);
  if (!fs::exists(st)) return "";
  if (!fs::is_directory(st)) return "'" + directory + "' exists and is not a directory";
  if (fs::exists(fs::path(directory) / kOutputSetMarker, ec)) return "";
  if (fs::is_empty(directory, ec) && !ec) return "";
  return "'" + directory + "' holds files that bipedlqr did not write (it replaces an output directory as a whole); " +
         "name a new or empty directory";
}

OutputSet::OutputSet(const std::string& target) {
  if (target.empty()) throw InvalidArgument("OutputSet: the target directory is empty");
  target_ = normal_target(target);
  const std::string why = output_set_refusal(target_);
  if (!why.empty()) throw InvalidArgument(why);
  remove_stale_temporaries(target_);
  const fs::path parent = fs::path(target_).parent_path();
  std::error_code ec;
  if (!parent.empty()) fs::create_directories(parent, ec);
  if (ec) throw IoError("cannot create '" + parent.string() + "' for '" + target_ + "': " + ec.message());
  temporary_ = temporary_path(target_);
  if (!fs::create_directory(temporary_, ec) || ec)
    throw IoError("cannot create the temporary directory '" + temporary_ + "' for '" + target_ +
                  "': " + (ec ? ec.message() : "it exists"));
  try {
    write_file_atomic((fs::path(temporary_) / kOutputSetMarker).string(),
                      "A set of bipedlqr's output files: a later run replaces this directory as a whole.\n");
  } catch (...) {
    fs::remove_all(temporary_, ec);  // the destructor does not run for a constructor that throws
    throw;
  }
}

OutputSet::~OutputSet() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temporary_, ec);  // a destructor does not throw: a temporary left is removed by the next set
}

void OutputSet::write(const std::string& name, std::string_view contents) {
  if (committed_) throw InvalidArgument("OutputSet: '" + target_ + "' is already committed");
  const fs::path rel(name);
  if (name.empty() || rel.is_absolute()) throw InvalidArgument("OutputSet: '" + name + "' is not a relative path");
  for (const fs::path& part : rel)
    if (part == ".." || part == "." || part.empty())
      throw InvalidArgument("OutputSet: '" + name + "' has a '" + part.string() + "' part");
  if (name == kOutputSetMarker) throw InvalidArgument("OutputSet: '" + name + "' is the set's marker");
  const fs::path file = fs::path(temporary_) / rel;
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) throw IoError("cannot create '" + file.parent_path().string() + "': " + ec.message());
  write_file_atomic(file.string(), contents);
}

void OutputSet::commit() {
  if (committed_) return;
  const std::string why = output_set_refusal(target_);
  if (!why.empty()) throw InvalidArgument(why);
  std::error_code ec;
  if (!fs::exists(target_, ec)) {
    if (std::rename(temporary_.c_str(), target_.c_str()) != 0)
      throw IoError("cannot rename '" + temporary_ + "' to '" + target_ + "': " + std::strerror(errno));
    committed_ = true;
    return;
  }
  // After the exchange (or the two renames) the previous set lies at a temporary's name: removed
  // here, or, if this process is killed first, by the next set's remove_stale_temporaries.
  std::string previous = temporary_;
  if (exchange(temporary_, target_) != 0) {
    if (errno != EINVAL && errno != ENOSYS)
      throw IoError("cannot exchange '" + temporary_ + "' and '" + target_ + "': " + std::strerror(errno));
    previous = temporary_path(target_);
    if (std::rename(target_.c_str(), previous.c_str()) != 0)
      throw IoError("cannot rename '" + target_ + "' aside: " + std::strerror(errno));
    if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
      const int err = errno;
      std::rename(previous.c_str(), target_.c_str());  // the previous set back in place
      throw IoError("cannot rename '" + temporary_ + "' to '" + target_ + "': " + std::strerror(err));
    }
  }
  committed_ = true;
  fs::remove_all(previous, ec);
}

}  // namespace bipedlqr::report
