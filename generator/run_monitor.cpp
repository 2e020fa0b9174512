#include "generator/run_monitor.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace bipedlqr::gen {

namespace {

// The process's resident memory, MiB, from /proc/self/statm (0 where it cannot be read).
double resident_mb() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

}  // namespace

RunMonitor::RunMonitor(const Options& options)
    : options_(options), start_(Clock::now()), terminal_(::isatty(STDERR_FILENO) == 1) {
  watcher_ = std::thread([this] { watch(); });
}

RunMonitor::~RunMonitor() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ending_ = true;
    clear_status_locked();
  }
  changed_.notify_all();
  watcher_.join();
}

double RunMonitor::elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

bool RunMonitor::step(const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex_);
  step_ = what;
  step_printed_ = false;
  if (elapsed() >= options_.max_seconds) {
    stopped_ = true;  // the caller reports it; the watcher leaves the process alone
    return false;
  }
  if (!options_.quiet && elapsed() >= options_.progress_after) print_step_locked();
  changed_.notify_all();
  return true;
}

void RunMonitor::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  finished_ = true;
  clear_status_locked();
  changed_.notify_all();
}

std::string RunMonitor::stop_message() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stop_message_locked();
}

std::string RunMonitor::stop_message_locked() const {
  char b[160];
  std::snprintf(b, sizeof b, "stopped after %.2f s, at the time limit (--max-seconds %g), while ", elapsed(),
                options_.max_seconds);
  return b + (step_.empty() ? std::string("starting") : step_) + "; nothing was written";
}

std::string RunMonitor::memory_message_locked(double resident) const {
  char b[200];
  std::snprintf(b, sizeof b,
                "stopped after %.2f s: its resident memory, %.0f MiB, passed the limit (--max-memory-mb %g), while ",
                elapsed(), resident, options_.max_memory_mb);
  return b + (step_.empty() ? std::string("starting") : step_) + "; nothing was written";
}

void RunMonitor::print_step_locked() {
  if (terminal_)
    std::fprintf(stderr, "\rbipedgen: %.1f s: %s\033[K", elapsed(), step_.c_str());
  else
    std::fprintf(stderr, "bipedgen: %.1f s: %s\n", elapsed(), step_.c_str());
  std::fflush(stderr);
  step_printed_ = true;
  status_shown_ = terminal_;
}

void RunMonitor::clear_status_locked() {
  if (!status_shown_) return;
  std::fputs("\r\033[K", stderr);
  std::fflush(stderr);
  status_shown_ = false;
}

void RunMonitor::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!ending_) {
    const double now = elapsed();
    if (!finished_ && !stopped_ && now >= options_.max_seconds) {
      // A step outlasted the limit: nothing has been written yet, so the process may end here.
      clear_status_locked();
      std::fprintf(stderr, "bipedgen: %s\n", stop_message_locked().c_str());
      std::fflush(stderr);
      std::_Exit(3);
    }
    if (!finished_ && !stopped_) {
      if (const double mb = resident_mb(); mb > options_.max_memory_mb) {
        clear_status_locked();
        std::fprintf(stderr, "bipedgen: %s\n", memory_message_locked(mb).c_str());
        std::fflush(stderr);
        std::_Exit(3);
      }
    }
    // Progress for a step that has lasted past the threshold; on a terminal, its clock each second.
    if (!finished_ && !options_.quiet && now >= options_.progress_after && !step_.empty() &&
        (!step_printed_ || terminal_))
      print_step_locked();
    double next = finished_ ? 3600 : std::min(options_.max_seconds, now + 0.25);  // the memory's next sample
    if (!finished_ && !options_.quiet) {
      if (now < options_.progress_after)
        next = std::min(next, options_.progress_after);
      else if (terminal_)
        next = std::min(next, now + 1);
    }
    changed_.wait_for(lock, std::chrono::duration<double>(std::max(next - now, 0.001)));
  }
}

}  // namespace bipedlqr::gen
