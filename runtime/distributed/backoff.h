// Waiting on MPI by testing and sleeping, not in a blocking call: Open MPI's blocking calls spin on a
// core, which the rank's own threads (and rank 0's chunk) need. The sleep grows while nothing comes.
#pragma once

#include <algorithm>
#include <chrono>
#include <thread>

namespace bipedlqr::distributed {

class Backoff {
 public:
  /// Sleeps grow from 20 µs to max_us (what a message may wait unnoticed).
  explicit Backoff(int max_us = 2000) : max_us_(max_us) {}
  void reset() { sleep_us_ = 20; }
  /// The next sleep's length (it grows).
  std::chrono::microseconds next() {
    const int us = sleep_us_;
    sleep_us_ = std::min(sleep_us_ * 2, max_us_);
    return std::chrono::microseconds(us);
  }
  void wait() { std::this_thread::sleep_for(next()); }

 private:
  int max_us_;
  int sleep_us_ = 20;
};

}  // namespace bipedlqr::distributed
