// Fuzz target: PNG frames (core/image.hpp read_png, through read_frame as a capture loads
// them). libpng itself is not instrumented for coverage; hcsl's setup, the conversion to one
// gray channel and the row copy are, and ASan checks every access to hcsl's buffers.
#include <cstdint>

#include "core/image.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = hcsl::fuzz::ScratchDir::path() / "frame.png";
  hcsl::fuzz::write_bytes(path, data, size);
  hcsl::fuzz::refused_only_by_hcsl_error(size, [&] {
    int bits = 0;
    hcsl::Image image = hcsl::read_png(path, &bits);
    if (image.data.size() != static_cast<std::size_t>(image.width) * image.height) std::abort();
  });
  hcsl::fuzz::refused_only_by_hcsl_error(size, [&] { (void)hcsl::read_frame(path); });
  return 0;
}
