#include "scene/volume.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace hcsl::scene {

DenseGrid::DenseGrid(std::array<int, 3> voxels, float fill)
    : size(voxels), values(static_cast<std::size_t>(voxels[0]) * voxels[1] * voxels[2], fill) {}

std::uint64_t available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::uint64_t value = 0;
  std::string unit;
  while (in >> key >> value >> unit)
    if (key == "MemAvailable:") return value * 1024;
  return 0;
}

std::string format_bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 6) bytes /= 1024.0, ++u;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
  return buffer;
}

}  // namespace hcsl::scene
