// Programs run by the runtime (bipedgen, the C++ compiler), their output captured in a file: a
// handful of POSIX calls behind a small interface, so that the model cache reads as what it does.
#pragma once

#include <string>
#include <vector>

namespace bipedlqr {

/// A started child process. argv[0] is looked up in PATH when it holds no '/'.
class ChildProcess {
 public:
  /// Starts argv with stdout and stderr appended to `log_path` (created) and stdin from /dev/null.
  /// Throws InvalidArgument naming the program when it cannot be started.
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path);
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// Waits for a child not yet waited for, so that none outlives its owner.
  ~ChildProcess();

  /// Waits for the process to end: its exit status, or 128 + the signal that ended it.
  int wait();
  /// Whether it has ended (then wait() returns at once), without blocking.
  bool ended();

 private:
  int pid_ = -1;
  bool waited_ = false;
  int status_ = 0;
};

/// Waits for whichever of `running` (not empty) ends first and returns its index. It polls each
/// child's own pid, so children the caller's program started elsewhere are left alone.
std::size_t wait_any(const std::vector<ChildProcess*>& running);

/// The first `max_bytes` of a file, "" when it cannot be read.
std::string read_head(const std::string& path, std::size_t max_bytes);

}  // namespace bipedlqr
