#include "geometry/voxel_transmittance.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>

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

double box_decay_average(double sigma, double h, const Vec3& direction) {
  const double len = glm::length(direction);
  if (!(sigma * h > 0.0) || !(len > 0.0)) return 1.0;
  const double a[3] = {std::abs(direction.x) / (len * h), std::abs(direction.y) / (len * h),
                       std::abs(direction.z) / (len * h)};
  const double s_max = 1.0 / std::max({a[0], a[1], a[2]});
  // P(t) = (1 - a0 t)(1 - a1 t)(1 - a2 t) = c0 + c1 t + c2 t^2 + c3 t^3.
  const double c[4] = {1.0, -(a[0] + a[1] + a[2]), a[0] * a[1] + a[0] * a[2] + a[1] * a[2],
                       -a[0] * a[1] * a[2]};
  const double x_max = sigma * s_max;
  double integral = 0.0;  // sigma int_0^s_max e^(-sigma t) P(t) dt
  if (x_max > 2.0) {
    // Closed form: sigma int_0^T t^k e^(-sigma t) dt = k! / sigma^k (1 - e^-x sum_j<=k x^j / j!).
    double term = 1.0, partial = 0.0, factorial = 1.0, inv_sigma_k = 1.0;
    const double e = std::exp(-x_max);
    for (int k = 0; k < 4; ++k) {
      if (k > 0) {
        term *= x_max / k;
        factorial *= k;
        inv_sigma_k /= sigma;
      }
      partial += term;
      integral += c[k] * factorial * inv_sigma_k * (1.0 - e * partial);
    }
  } else {
    // 16-point Gauss-Legendre (the integrand is smooth on [0, s_max] at sigma s_max <= 2).
    static constexpr double x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                                    0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                                    0.9445750230732326, 0.9894009349916499};
    static constexpr double w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                                    0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                                    0.0622535239386479, 0.0271524594117541};
    for (int q = 0; q < 16; ++q) {
      const double xi = q < 8 ? -x[q] : x[q - 8], wi = q < 8 ? w[q] : w[q - 8];
      const double t = 0.5 * s_max * (xi + 1.0);
      integral += wi * std::exp(-sigma * t) * (c[0] + t * (c[1] + t * (c[2] + t * c[3])));
    }
    integral *= 0.5 * s_max * sigma;
  }
  return std::clamp(1.0 - integral, std::exp(-x_max), 1.0);
}

template <typename Real>
std::vector<Real> voxel_transmittance_grid(const VolumePlacement& volume, const BlockMask& mask,
                                           const std::vector<Real>& extinction,
                                           const TowardsSource& towards,
                                           const std::function<bool(std::size_t)>& wanted,
                                           std::atomic<std::uint64_t>& rays,
                                           std::atomic<std::uint64_t>& steps, InVoxelDecay decay) {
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
        const double in_voxel =
            decay == InVoxelDecay::central_chord
                ? decay_average(extinction[v] * 2.0 * chord)
                : box_decay_average(extinction[v], h, volume.to_local(ray).direction);
        t[v] = static_cast<Real>(std::exp(-tau) * in_voxel);
      }
    rays += local_rays;
    steps += local_steps;
  });
  return t;
}

template std::vector<float> voxel_transmittance_grid<float>(
    const VolumePlacement&, const BlockMask&, const std::vector<float>&, const TowardsSource&,
    const std::function<bool(std::size_t)>&, std::atomic<std::uint64_t>&,
    std::atomic<std::uint64_t>&, InVoxelDecay);
template std::vector<double> voxel_transmittance_grid<double>(
    const VolumePlacement&, const BlockMask&, const std::vector<double>&, const TowardsSource&,
    const std::function<bool(std::size_t)>&, std::atomic<std::uint64_t>&,
    std::atomic<std::uint64_t>&, InVoxelDecay);

}  // namespace hcsl::geometry
