// Fuzz target: CSV datasets (nn/dataset.hpp read_csv; plain or gzip, read through zlib).
#include <cstdint>

#include "nn/dataset.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = hcsl::fuzz::ScratchDir::path() / "data.csv";
  hcsl::fuzz::write_bytes(path, data, size);
  hcsl::fuzz::refused_only_by_hcsl_error(size, [&] {
    hcsl::nn::Dataset d = hcsl::nn::read_csv(path);
    if (d.labels.size() != static_cast<std::size_t>(d.size())) std::abort();
  });
  return 0;
}
