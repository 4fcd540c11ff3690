// Fuzz target: capture.json (core/capture.hpp). The input is written as <scratch>/capture.json
// and read with read_capture(), which parses, validates the geometry, camera, pattern sets and
// frames, and checks that every referenced file exists (the frames do not: an accepted input
// ends with that error).
#include <cstdint>

#include "core/capture.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = hcsl::fuzz::ScratchDir::path();
  hcsl::fuzz::write_bytes(dir / "capture.json", data, size);
  hcsl::fuzz::refused_only_by_hcsl_error(size, [&] { (void)hcsl::read_capture(dir); });
  return 0;
}
