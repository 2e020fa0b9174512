// The benchmarks' timing: the median wall time of repeated runs of a piece of work.
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

namespace bipedlqr::bench {

/// The median over `repeats` (≥ 1) runs of f's wall time, s.
inline double median_time(const std::function<void()>& f, int repeats) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) {
    const auto a = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace bipedlqr::bench
