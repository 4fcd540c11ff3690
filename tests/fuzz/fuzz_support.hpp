// What every fuzz harness (tests/fuzz/fuzz_*.cpp) holds hcsl to: an input, however hostile, is
// either accepted or refused by throwing hcsl::Error with a bounded message (at most
// kMaxMessageBytes + 2 x the input's size, so a message can quote what it refuses but never
// grow beyond it). Any other exception (std::bad_alloc, a library's own exception type), a
// crash, a sanitizer report, a leak, a hang over 1 s or more than 2 GB of memory is a bug.
// The readers under test take paths, so each harness writes its input into a per-process
// scratch directory (in /dev/shm when it is writable: no disk I/O per execution).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.hpp"

namespace hcsl::fuzz {

inline constexpr std::size_t kMaxMessageBytes = 4096;

// A scratch directory, created on first use, removed with everything in it at exit.
class ScratchDir {
 public:
  static const std::filesystem::path& path() {
    static ScratchDir dir;
    return dir.m_path;
  }

 private:
  ScratchDir() {
    std::error_code ec;
    std::filesystem::path base = "/dev/shm";
    if (::access(base.c_str(), W_OK) != 0) base = std::filesystem::temp_directory_path(ec);
    m_path = base / ("hcsl-fuzz-" + std::to_string(::getpid()));
    std::filesystem::remove_all(m_path, ec);
    std::filesystem::create_directories(m_path);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
  }
  std::filesystem::path m_path;
};

// Replaces `path` with exactly these bytes.
inline void write_bytes(const std::filesystem::path& path, const std::uint8_t* data,
                        std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz harness: cannot write %s\n", path.c_str());
    std::abort();
  }
}

// Runs `read`; an hcsl::Error is a refusal (its message must be bounded), anything else that
// escapes is left to propagate: libFuzzer reports it as a crash.
template <typename F>
void refused_only_by_hcsl_error(std::size_t input_size, F&& read) {
  try {
    read();
  } catch (const hcsl::Error& e) {
    const std::size_t length = std::char_traits<char>::length(e.what());
    if (length > kMaxMessageBytes + 2 * input_size) {
      std::fprintf(stderr, "fuzz harness: a %zu-byte error message for a %zu-byte input: %.200s\n",
                   length, input_size, e.what());
      std::abort();
    }
  }
}

}  // namespace hcsl::fuzz
