#include "core/log.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace hcsl {
namespace {
std::atomic<bool> g_verbose{false};
std::atomic<int> g_warnings{0};
std::mutex g_mutex;
}  // namespace

void log_warning(const std::string& message) {
  ++g_warnings;
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "hcsl: warning: %s\n", message.c_str());
}

void log_info(const std::string& message) {
  if (!g_verbose) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "hcsl: %s\n", message.c_str());
}

void set_verbose(bool verbose) {
  g_verbose = verbose;
}
bool is_verbose() {
  return g_verbose;
}
int warning_count() {
  return g_warnings;
}

}  // namespace hcsl
