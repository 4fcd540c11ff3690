// Helpers of the spc tests: a fresh temporary directory, the Rice Mug32 file's location.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace hcsl::spc::test {

inline std::filesystem::path fresh_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() /
           ("hcsl-test-spc-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The real Rice single-pixel-camera data (never copied into the repository).
inline std::filesystem::path mug32_path() {
  return std::filesystem::path(HCSL_SOURCE_DIR) / ".." / "shared" / "data" / "spc" /
         "Mug32_singlepixcam.mat";
}
inline std::filesystem::path mug32_file() {
  if (const char* env = std::getenv("HCSL_MUG32")) return env;
  return mug32_path();
}
inline bool have_mug32() {
  std::error_code ec;
  return std::filesystem::exists(mug32_file(), ec);
}

}  // namespace hcsl::spc::test
