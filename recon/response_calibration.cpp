#include "recon/response_calibration.hpp"

#include <cmath>

#include <Eigen/QR>

#include "core/errors.hpp"
#include "recon/set_operators.hpp"
#include "scene/vdb_io.hpp"

namespace hcsl::recon {

ResponseCalibration calibrate_response(const Capture& capture,
                                       const std::vector<ReferenceDensity>& reference,
                                       const std::vector<std::string>& sets,
                                       const PreprocessOptions& preprocess) {
  const std::string file = (capture.directory / "capture.json").string();
  if (reference.empty()) throw ValueError(file + ": calibrate-response needs reference densities");
  ResponseCalibration out;
  out.sets = sets;
  if (out.sets.empty())
    for (const auto& s : capture.pattern_sets) out.sets.push_back(s.name);
  const auto& v = capture.geometry.volume_voxels;
  const std::size_t voxels = static_cast<std::size_t>(v[0]) * v[1] * v[2];
  for (const auto& r : reference) {
    if (r.density.values.size() != voxels)
      throw ValueError(file + ": the reference density of '" + r.material + "' has " +
                       std::to_string(r.density.values.size()) + " voxels, the capture's volume " +
                       std::to_string(voxels));
    out.materials.push_back(r.material);
  }
  const auto k_count = static_cast<Eigen::Index>(reference.size());
  const auto j_count = static_cast<Eigen::Index>(out.sets.size());
  out.scattering_per_mm.resize(j_count, k_count);
  out.standard_error_per_mm.resize(j_count, k_count);
  const double h = capture.geometry.voxel_size_mm;
  const std::vector<SetOperator> loaded = load_set_operators(capture, out.sets, preprocess);
  for (Eigen::Index j = 0; j < j_count; ++j) {
    const SetOperator& s = loaded[static_cast<std::size_t>(j)];
    const AlignedProblem& p = s.problem;
    const Eigen::Index n = p.y.size();
    Vector y = Eigen::Map<const Vector>(p.y.data(), n);
    Matrix b(n, k_count);
    for (Eigen::Index k = 0; k < k_count; ++k) {
      const auto& d = reference[static_cast<std::size_t>(k)].density.values;
      Vector x(static_cast<Eigen::Index>(d.size()));
      for (std::size_t i = 0; i < d.size(); ++i) x[static_cast<Eigen::Index>(i)] = h * d[i];
      Vector bk;
      s.a->apply(x, bk);
      b.col(k) = bk;
    }
    // Measurements without a valid pixel drop out of the fit.
    if (!p.valid.empty())
      for (Eigen::Index i = 0; i < n; ++i)
        if (!p.valid[static_cast<std::size_t>(i)]) {
          b.row(i).setZero();
          y[i] = 0.0;
        }
    for (Eigen::Index k = 0; k < k_count; ++k)
      if (!(b.col(k).norm() > 0.0))
        throw ValueError(file + ": set '" + out.sets[static_cast<std::size_t>(j)] +
                         "' does not see the reference of material '" +
                         out.materials[static_cast<std::size_t>(k)] +
                         "' (zero density, or outside the lit volume)");
    Eigen::ColPivHouseholderQR<Matrix> qr(b);
    qr.setThreshold(1e-10);
    if (qr.rank() < k_count)
      throw ValueError(file + ": in set '" + out.sets[static_cast<std::size_t>(j)] +
                       "' the reference samples cannot separate the materials (their images are "
                       "linearly dependent): use samples with different distributions");
    const Vector r = qr.solve(y);
    const double residual = (b * r - y).norm();
    out.relative_residual.push_back(y.norm() > 0.0 ? residual / y.norm() : 0.0);
    const double dof = std::max<double>(1.0, static_cast<double>(n - k_count));
    const double sigma = p.noise_sigma > 0.0 ? p.noise_sigma : residual / std::sqrt(dof);
    out.noise_sigma.push_back(sigma);
    const Matrix cov = (b.transpose() * b).inverse() * (sigma * sigma);
    out.scattering_per_mm.row(j) = r.transpose();
    for (Eigen::Index k = 0; k < k_count; ++k)
      out.standard_error_per_mm(j, k) = std::sqrt(std::max(0.0, cov(k, k)));
  }
  return out;
}

std::vector<ReferenceDensity> read_reference_volumes(const std::filesystem::path& vdb,
                                                     const Capture& capture,
                                                     const std::vector<std::string>& materials) {
  std::vector<std::string> names = materials;
  if (names.empty()) names = scene::vdb_grid_names(vdb);
  std::vector<ReferenceDensity> out;
  for (const auto& name : names)
    out.push_back({name, scene::read_vdb_grid(vdb, name, capture.geometry.volume_voxels,
                                              capture.geometry.voxel_size_mm)});
  return out;
}

}  // namespace hcsl::recon
