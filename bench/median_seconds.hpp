// The benches' timing rule: the median wall time of `repeats` runs of `work` (the machine is
// shared and noisy, so medians, not means or minima).
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

namespace hcsl::bench {

inline double median_seconds(int repeats, const std::function<void()>& work) {
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    work();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace hcsl::bench
