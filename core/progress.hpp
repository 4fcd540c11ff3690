// A progress bar for long work (fraction done, elapsed time and, while running, the remaining
// time at the mean rate so far: "eta"), drawn on stderr only when stderr is a terminal (and not
// disabled); silent otherwise, so logs and CI output stay clean. Thread-safe: step() may be
// called from TBB workers.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace hcsl {

class Progress {
 public:
  Progress(std::string label, std::int64_t total);
  ~Progress();
  void step(std::int64_t count = 1);
  void finish();

  // Globally disables drawing (e.g. --quiet).
  static void set_enabled(bool enabled);

 private:
  void draw(std::int64_t done, bool final);
  std::string m_label;
  std::int64_t m_total;
  std::atomic<std::int64_t> m_done{0};
  bool m_active;
  bool m_finished = false;
  std::mutex m_mutex;
  std::chrono::steady_clock::time_point m_start;
  std::chrono::steady_clock::time_point m_last_draw;
};

}  // namespace hcsl
