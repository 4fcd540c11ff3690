#include "geometry/voxel_transmittance.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

namespace hcsl::geometry {

TowardsSource towards_light(const ProjectorGeometry& projector) {
  return [&projector](const Vec3& world, double* max_t) {
    return projector.towards_source(world, max_t);
  };
}

TowardsSource towards_camera(const CameraGeometry& camera) {
  return
      [&camera](const Vec3& world, double* max_t) { return camera.towards_camera(world, max_t); };
}

template <typename Real>
std::vector<Real> voxel_transmittance_grid(const VolumePlacement& volume, const BlockMask& mask,
                                           const std::vector<Real>& extinction,
                                           const TowardsSource& towards,
                                           const std::function<bool(std::size_t)>& wanted,
                                           std::atomic<std::uint64_t>& rays,
                                           std::atomic<std::uint64_t>& steps) {
  const std::array<int, 3> n = volume.voxels;
  auto index = [&](int i, int j, int k) {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n[0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(n[1]) * k);
  };
  std::vector<Real> t(extinction.size(), Real(0));
  const double h = volume.voxel_size_mm;
  tbb::enumerable_thread_specific<std::vector<VoxelSegment>> buffers;
  tbb::parallel_for(0, n[2], [&](int k) {
    auto& buffer = buffers.local();
    std::uint64_t local_steps = 0, local_rays = 0;
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const std::size_t v = index(i, j, k);
        if (!wanted(v)) continue;
        const Vec3 centre = volume.to_world(Vec3(i + 0.5, j + 0.5, k + 0.5) * h);
        double max_t = 0.0;
        const Ray ray = towards(centre, &max_t);
        buffer.clear();
        walk_voxels(volume, &mask, ray, 0.0, max_t, buffer);
        ++local_rays;
        local_steps += buffer.size();
        double tau = 0.0, chord = 0.0;
        for (const auto& s : buffer) {
          if (s.i == i && s.j == j && s.k == k) {
            chord += s.t1 - s.t0;  // the half chord from the centre to the face it leaves by
            continue;
          }
          tau += extinction[index(s.i, s.j, s.k)] * (s.t1 - s.t0);
        }
        t[v] = static_cast<Real>(std::exp(-tau) * decay_average(extinction[v] * 2.0 * chord));
      }
    rays += local_rays;
    steps += local_steps;
  });
  return t;
}

template std::vector<float> voxel_transmittance_grid<float>(
    const VolumePlacement&, const BlockMask&, const std::vector<float>&, const TowardsSource&,
    const std::function<bool(std::size_t)>&, std::atomic<std::uint64_t>&,
    std::atomic<std::uint64_t>&);
template std::vector<double> voxel_transmittance_grid<double>(
    const VolumePlacement&, const BlockMask&, const std::vector<double>&, const TowardsSource&,
    const std::function<bool(std::size_t)>&, std::atomic<std::uint64_t>&,
    std::atomic<std::uint64_t>&);

}  // namespace hcsl::geometry
