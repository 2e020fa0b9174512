// Watches one bipedgen run from a second thread: progress on stderr once the run has taken a while,
// a time limit and a memory limit. The run announces each step (reading the table, deriving a phase, emitting a
// variant); step() reports when the limit has passed, so that the run stops between steps and
// writes nothing. A single step that outlasts the limit (a derivation that does not end) is stopped
// by the watcher: it prints the same message and ends the process with status 3 — safe, because
// nothing is written before finish(), after which the watcher no longer intervenes. The watcher
// samples the resident memory four times a second and stops the run the same way once it passes
// the memory limit (a model whose derivation swells stops before the machine swaps).
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace bipedlqr::gen {

class RunMonitor {
 public:
  struct Options {
    double max_seconds = 600;     ///< the time limit (--max-seconds)
    double progress_after = 1;    ///< no progress before this many seconds (--progress-after)
    double max_memory_mb = 8192;  ///< the resident-memory limit, MiB (--max-memory-mb)
    bool quiet = false;           ///< no progress at all (--quiet)
  };

  /// Starts the clock and the watcher.
  explicit RunMonitor(const Options& options);
  /// Stops the watcher (and clears a status line it left on a terminal).
  ~RunMonitor();
  RunMonitor(const RunMonitor&) = delete;
  RunMonitor& operator=(const RunMonitor&) = delete;

  /// The run starts `what` ("deriving the right_ssp support phase (1 of 2)"). False when the time
  /// limit has passed: the caller stops, reports stop_message() and writes nothing.
  bool step(const std::string& what);
  /// The run is done with its work and starts writing: the watcher no longer stops it.
  void finish();
  /// Why the run stopped, for stderr: the elapsed time, the limit and the step.
  std::string stop_message() const;

 private:
  using Clock = std::chrono::steady_clock;
  double elapsed() const;
  std::string stop_message_locked() const;
  std::string memory_message_locked(double resident_mb) const;
  void print_step_locked();  // the current step as progress, with mutex_ held
  void clear_status_locked();
  void watch();

  Options options_;
  Clock::time_point start_;
  bool terminal_;  ///< stderr is a terminal: one status line rewritten with '\r'
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::string step_;  ///< "" before the first step
  bool step_printed_ = false, status_shown_ = false, finished_ = false, stopped_ = false, ending_ = false;
  std::thread watcher_;
};

}  // namespace bipedlqr::gen
