// Fuzz target: `.vdb` files through hcsl's wrapper (scene/vdb_io.hpp): the grid names, the
// size and voxel size of the first grid, then that grid read into a dense grid of (at most)
// 32^3 voxels. OpenVDB itself is not instrumented for coverage; the wrapper is.
#include <algorithm>
#include <cstdint>

#include "scene/vdb_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"

// One-time setup (OpenVDB's registries, through a read of a missing file) outside the 1 s per
// input.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  try {
    (void)hcsl::scene::vdb_grid_names(hcsl::fuzz::ScratchDir::path() / "missing.vdb");
  } catch (const hcsl::Error&) {
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = hcsl::fuzz::ScratchDir::path() / "grids.vdb";
  hcsl::fuzz::write_bytes(path, data, size);
  hcsl::fuzz::refused_only_by_hcsl_error(size, [&] {
    auto names = hcsl::scene::vdb_grid_names(path);
    if (names.empty()) return;
    auto info = hcsl::scene::vdb_grid_info(path, names.front());
    std::array<int, 3> voxels{};
    for (int a = 0; a < 3; ++a) voxels[a] = std::clamp(info.voxels[a], 1, 32);
    (void)hcsl::scene::read_vdb_grid(path, names.front(), voxels, info.voxel_size_mm);
  });
  return 0;
}
