// Waiting on MPI by testing and sleeping, not in a blocking call: Open MPI's blocking calls spin on a
// core, which the rank's own threads (and rank 0's chunk) need. The sleep grows while nothing comes.
#pragma once

#include <algorithm>
#include <chrono>
#include <thread>

namespace bipedlqr::distributed {

class Backoff {
 public:
  void reset() { sleep_us_ = 20; }
  void wait() {
    std::this_thread::sleep_for(std::chrono::microseconds(sleep_us_));
    sleep_us_ = std::min(sleep_us_ * 2, 2000);
  }

 private:
  int sleep_us_ = 20;
};

}  // namespace bipedlqr::distributed
