#include "core/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace hcsl {
namespace {
std::atomic<bool> g_enabled{true};
}

void Progress::set_enabled(bool enabled) {
  g_enabled = enabled;
}

Progress::Progress(std::string label, std::int64_t total)
    : m_label(std::move(label)),
      m_total(total > 0 ? total : 1),
      m_active(g_enabled && isatty(STDERR_FILENO)),
      m_start(std::chrono::steady_clock::now()),
      m_last_draw(m_start) {}

Progress::~Progress() {
  finish();
}

void Progress::step(std::int64_t count) {
  std::int64_t done = m_done += count;
  if (!m_active) return;
  auto now = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(m_mutex, std::try_to_lock);
  if (!lock.owns_lock() || now - m_last_draw < std::chrono::milliseconds(100)) return;
  m_last_draw = now;
  draw(done, false);
}

void Progress::finish() {
  if (!m_active || m_finished) return;
  std::lock_guard<std::mutex> lock(m_mutex);
  m_finished = true;
  draw(m_done, true);
}

void Progress::draw(std::int64_t done, bool final) {
  constexpr int kWidth = 30;
  double fraction = static_cast<double>(done) / static_cast<double>(m_total);
  if (fraction > 1.0) fraction = 1.0;
  int filled = static_cast<int>(fraction * kWidth);
  double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
  std::fprintf(stderr, "\r%-24s [", m_label.c_str());
  for (int i = 0; i < kWidth; ++i) std::fputc(i < filled ? '#' : '.', stderr);
  std::fprintf(stderr, "] %3d%% %6.1fs", static_cast<int>(fraction * 100.0), seconds);
  // Remaining time at the mean rate so far.
  if (!final && fraction > 0.0 && fraction < 1.0)
    std::fprintf(stderr, " eta %6.1fs", seconds * (1.0 - fraction) / fraction);
  else if (!final)
    std::fputs("            ", stderr);
  if (final) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace hcsl
