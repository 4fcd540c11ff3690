// Fuzz target: IDX datasets (nn/dataset.hpp read_idx; MNIST ubyte, plain or gzip). One input
// holds both files: its first two bytes (little-endian) give the labels file's length L (taken
// modulo the bytes left + 1), the next L bytes are the labels file and the rest the images file.
// tests/fuzz/make_seeds.py writes the seeds in this layout.
#include <cstdint>

#include "nn/dataset.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::size_t rest = size - 2;
  const std::size_t labels_size = (std::size_t{data[0]} | std::size_t{data[1]} << 8) % (rest + 1);
  const auto& dir = hcsl::fuzz::ScratchDir::path();
  hcsl::fuzz::write_bytes(dir / "labels.idx", data + 2, labels_size);
  hcsl::fuzz::write_bytes(dir / "images.idx", data + 2 + labels_size, rest - labels_size);
  hcsl::fuzz::refused_only_by_hcsl_error(size, [&] {
    hcsl::nn::Dataset d = hcsl::nn::read_idx(dir / "images.idx", dir / "labels.idx");
    if (d.labels.size() != static_cast<std::size_t>(d.size())) std::abort();
    for (int label : d.labels)
      if (label < 0 || label >= d.classes()) std::abort();
  });
  return 0;
}
