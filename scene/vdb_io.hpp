// Reading and writing density grids as OpenVDB files (one float grid per material). The grid's
// index space is the voxel index: VDB voxel (i, j, k) is voxel (i, j, k) of the volume; its
// transform carries the voxel size in mm and puts voxel centres at (i + 1/2) h, so world
// coordinates are hcsl's mm coordinates (voxel i covers [i h, (i+1) h]). OpenVDB is kept out of
// this header.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "scene/volume.hpp"

namespace hcsl::scene {

// Every read checks the file before OpenVDB parses it: at most kMaxVdbFileBytes, read whole into
// memory; the header, metadata and grid descriptors walked with every length and offset checked
// against the bytes there are; then OpenVDB reads from that memory through a stream that throws
// at the first read past the end. A truncated or corrupt file is thus an IoError naming the file
// (and the byte offset where it can), of at most about kMaxVdbErrorChars characters, in well
// under a second; never a hang or an allocation the file's size does not justify.
inline constexpr std::uintmax_t kMaxVdbFileBytes = std::uintmax_t{4} << 30;  // 4 GiB
inline constexpr std::size_t kMaxVdbErrorChars = 300;

struct NamedGrid {
  std::string name;
  const DenseGrid* grid;
};

// Writes the grids (zero voxels inactive) atomically. Throws IoError.
void write_vdb(const std::filesystem::path& path, const std::vector<NamedGrid>& grids,
               double voxel_size_mm);

// Reads the float grid `name` into a dense grid of `voxels`. Active voxels outside [0, n) are
// ignored (a warning says how many). Throws IoError for a missing/unreadable file, and
// ValueError naming the file, the grid and the grids it has when there is no such float grid,
// or when its voxel size differs from voxel_size_mm by more than 1e-6 relative.
DenseGrid read_vdb_grid(const std::filesystem::path& path, const std::string& name,
                        std::array<int, 3> voxels, double voxel_size_mm);

struct VdbGridInfo {
  std::array<int, 3> voxels{0, 0, 0};  // the volume size written by hcsl, else bbox max + 1
  double voxel_size_mm = 0.0;
};
// Size and voxel size of a grid (ValueError when there is no such float grid).
VdbGridInfo vdb_grid_info(const std::filesystem::path& path, const std::string& name);

// Names of the grids in a file.
std::vector<std::string> vdb_grid_names(const std::filesystem::path& path);

}  // namespace hcsl::scene
