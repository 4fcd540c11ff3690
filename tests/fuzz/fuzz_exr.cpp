// Fuzz target: EXR frames (core/image.hpp read_exr). OpenEXR is not instrumented for
// coverage; hcsl's checks (one channel, no subsampling, data window = display window, size)
// and the read into hcsl's buffer are, and ASan checks every write into it.
#include <cstdint>

#include "core/image.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = hcsl::fuzz::ScratchDir::path() / "frame.exr";
  hcsl::fuzz::write_bytes(path, data, size);
  hcsl::fuzz::refused_only_by_hcsl_error(size, [&] {
    hcsl::Image image = hcsl::read_exr(path);
    if (image.data.size() != static_cast<std::size_t>(image.width) * image.height) std::abort();
  });
  return 0;
}
