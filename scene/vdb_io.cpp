#include "scene/vdb_io.hpp"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/log.hpp"

namespace hcsl::scene {
namespace {

void ensure_initialized() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::GridPtrVecPtr read_all(const std::filesystem::path& path) {
  ensure_initialized();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw IoError(path.string(), "file not found");
  try {
    openvdb::io::File file(path.string());
    file.open();
    auto grids = file.getGrids();
    file.close();
    return grids;
  } catch (const std::exception& e) {
    throw IoError(path.string(), std::string("cannot read OpenVDB file: ") + e.what());
  }
}

}  // namespace

void write_vdb(const std::filesystem::path& path, const std::vector<NamedGrid>& grids,
               double voxel_size_mm) {
  ensure_initialized();
  openvdb::GridPtrVec out;
  for (const auto& named : grids) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName(named.name);
    // hcsl's voxel (i, j, k) covers [i h, (i+1) h]: its centre is at (i + 1/2) h in world mm.
    auto transform = openvdb::math::Transform::createLinearTransform(voxel_size_mm);
    transform->postTranslate(openvdb::Vec3d(voxel_size_mm / 2));
    grid->setTransform(transform);
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    grid->insertMeta("unit_of_length", openvdb::StringMetadata("mm"));
    grid->insertMeta("hcsl_voxels", openvdb::Vec3IMetadata(openvdb::Vec3i(
                                        named.grid->size[0], named.grid->size[1], named.grid->size[2])));
    auto accessor = grid->getAccessor();
    const DenseGrid& g = *named.grid;
    for (int k = 0; k < g.size[2]; ++k)
      for (int j = 0; j < g.size[1]; ++j)
        for (int i = 0; i < g.size[0]; ++i) {
          float v = g.at(i, j, k);
          if (v != 0.0f) accessor.setValue(openvdb::Coord(i, j, k), v);
        }
    out.push_back(grid);
  }
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    try {
      openvdb::io::File file(tmp.string());
      file.write(out);
      file.close();
    } catch (const std::exception& e) {
      throw IoError(path.string(), std::string("cannot write OpenVDB file: ") + e.what());
    }
  });
}

VdbGridInfo vdb_grid_info(const std::filesystem::path& path, const std::string& name) {
  auto grids = read_all(path);
  for (const auto& grid : *grids) {
    if (grid->getName() != name) continue;
    auto fgrid = openvdb::gridPtrCast<openvdb::FloatGrid>(grid);
    if (!fgrid) break;
    VdbGridInfo info;
    info.voxel_size_mm = fgrid->voxelSize()[0];
    auto meta = fgrid->getMetadata<openvdb::Vec3IMetadata>("hcsl_voxels");
    if (meta) {
      info.voxels = {meta->value()[0], meta->value()[1], meta->value()[2]};
    } else {
      auto box = fgrid->evalActiveVoxelBoundingBox();
      for (int a = 0; a < 3; ++a) info.voxels[a] = std::max(1, box.max()[a] + 1);
    }
    return info;
  }
  throw ValueError(path.string() + ": no float grid named '" + name + "'");
}

std::vector<std::string> vdb_grid_names(const std::filesystem::path& path) {
  std::vector<std::string> names;
  auto grids = read_all(path);  // keep the pointer alive across the loop
  for (const auto& grid : *grids) names.push_back(grid->getName());
  return names;
}

DenseGrid read_vdb_grid(const std::filesystem::path& path, const std::string& name,
                        std::array<int, 3> voxels, double voxel_size_mm) {
  auto grids = read_all(path);
  openvdb::FloatGrid::Ptr found;
  std::string available;
  for (const auto& grid : *grids) {
    available += (available.empty() ? "'" : ", '") + grid->getName() + "' (" + grid->type() + ")";
    if (grid->getName() == name) found = openvdb::gridPtrCast<openvdb::FloatGrid>(grid);
  }
  if (!found)
    throw ValueError(path.string() + ": no float grid named '" + name + "' (the file has " +
                     (available.empty() ? std::string("no grids") : available) + ")");
  double file_voxel = found->voxelSize()[0];
  if (std::fabs(file_voxel - voxel_size_mm) > 1e-6 * voxel_size_mm)
    throw ValueError(path.string() + ": grid '" + name + "' has voxel size " +
                     std::to_string(file_voxel) + " mm, the scene expects " +
                     std::to_string(voxel_size_mm) + " mm");
  DenseGrid dense(voxels);
  std::size_t outside = 0;
  for (auto it = found->cbeginValueOn(); it; ++it) {
    openvdb::CoordBBox box;
    it.getBoundingBox(box);
    for (auto c = box.begin(); c; ++c) {
      const auto& ijk = *c;
      if (ijk.x() < 0 || ijk.y() < 0 || ijk.z() < 0 || ijk.x() >= voxels[0] ||
          ijk.y() >= voxels[1] || ijk.z() >= voxels[2]) {
        ++outside;
        continue;
      }
      dense.at(ijk.x(), ijk.y(), ijk.z()) = *it;
    }
  }
  if (outside)
    log_warning(path.string() + ": grid '" + name + "' has " + std::to_string(outside) +
                " active voxels outside the scene's volume; they are ignored");
  return dense;
}

}  // namespace hcsl::scene
