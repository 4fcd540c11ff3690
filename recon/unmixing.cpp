#include "recon/unmixing.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "recon/set_operators.hpp"
#include "recon/unmixing_operator.hpp"
#include "recon/volume_solvers.hpp"

namespace hcsl::recon {

namespace {

// D A M: measurements without a valid pixel zeroed (valid[i] = 0), columns scaled by d (x = D z).
class MaskedScaledOperator final : public MeasurementOperator {
 public:
  MaskedScaledOperator(const MeasurementOperator& a, std::vector<std::uint8_t> valid, Vector d)
      : m_a(a), m_valid(std::move(valid)), m_d(std::move(d)) {}
  Eigen::Index measurements() const override { return m_a.measurements(); }
  Eigen::Index voxels() const override { return m_a.voxels(); }
  Eigen::Index group_size() const override { return m_a.group_size(); }
  void apply(const Vector& z, Vector& y) const override {
    m_a.apply(Vector(m_d.cwiseProduct(z)), y);
    mask(y);
  }
  void adjoint(const Vector& y, Vector& z) const override {
    Vector masked = y;
    mask(masked);
    m_a.adjoint(masked, z);
    z = z.cwiseProduct(m_d);
  }
  Vector gram_diagonal() const override {  // an upper bound when measurements are masked
    return m_a.gram_diagonal().cwiseProduct(m_d.cwiseAbs2());
  }
  std::size_t memory_bytes() const override {
    return m_a.memory_bytes() + m_valid.size() + sizeof(double) * m_d.size();
  }

 private:
  void mask(Vector& y) const {
    if (m_valid.empty()) return;
    for (Eigen::Index i = 0; i < y.size(); ++i)
      if (!m_valid[static_cast<std::size_t>(i)]) y[i] = 0.0;
  }
  const MeasurementOperator& m_a;
  std::vector<std::uint8_t> m_valid;
  Vector m_d;
};

std::vector<std::string> set_names(const Capture& c, const std::vector<std::string>& sets) {
  std::vector<std::string> names = sets;
  if (names.empty())
    for (const auto& s : c.pattern_sets) names.push_back(s.name);
  return names;
}

}  // namespace

bool can_unmix(const Capture& capture, const std::vector<std::string>& sets) {
  const auto r = read_response_matrix(capture, set_names(capture, sets));
  return r && r->scattering_per_mm.rows() >= r->scattering_per_mm.cols();
}

UnmixingResult unmix_capture(const Capture& capture, const UnmixingOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::string file = (capture.directory / "capture.json").string();
  const std::vector<std::string> names = set_names(capture, options.sets);
  const auto response = read_response_matrix(capture, names);
  if (!response)
    throw ValueError(file +
                     ": unmixing needs the materials' spectral responses "
                     "(pattern_sets[].material_responses); this capture carries none");
  const Separability sep = analyse_separability(*response, options.max_condition);
  const Eigen::Index j_count = response->scattering_per_mm.rows();
  const Eigen::Index k_count = response->scattering_per_mm.cols();
  if (j_count < k_count) throw ValueError(file + ": cannot unmix: " + sep.reason);

  UnmixingResult out;
  UnmixingReport& rep = out.report;
  rep.sets = names;
  rep.materials = response->materials;
  rep.scattering_per_mm = response->scattering_per_mm;
  rep.condition_number = sep.condition_number;
  rep.separable = sep.separable;
  if (!sep.separable) {
    rep.warnings.push_back("unmixing: " + sep.reason);
    log_warning(rep.warnings.back());
  }
  if (capture.provenance && capture.provenance->attenuation) {
    rep.warnings.push_back(
        "unmixing: the capture is attenuated and joint unmixing does not correct attenuation "
        "(the densities are those of the dilute model)");
    log_warning(rep.warnings.back());
  }

  const auto& v = capture.geometry.volume_voxels;
  const int nx = v[0], ny = v[1], nz = v[2];
  const double h = capture.geometry.voxel_size_mm;
  const Matrix r_depth = response->scattering_per_mm * h;  // scattering depth per unit density

  // Per set: the operator A_j, the measurements y_j and their validity.
  std::vector<SetOperator> loaded = load_set_operators(capture, names, options.preprocess);
  std::vector<std::shared_ptr<const MeasurementOperator>> ops;
  std::vector<AlignedProblem> problems;
  for (auto& l : loaded) {
    ops.push_back(l.a);
    problems.push_back(std::move(l.problem));
  }
  double variance = 0.0;  // per voxel row: sum_j M_j sigma_j^2
  bool missing = false;
  for (const auto& p : problems) {
    variance += p.patterns() * p.noise_sigma * p.noise_sigma;
    missing = missing || !p.valid.empty();
    rep.warnings.insert(rep.warnings.end(), p.warnings.begin(), p.warnings.end());
  }
  const UnmixingOperator u(ops, r_depth);

  SolveOptions solve;
  solve.tolerance = options.tolerance;
  solve.max_iterations = options.max_iterations;
  Matrix x_joint;  // K nx x R, material k in rows [k nx, (k+1) nx)
  Vector y_all(u.measurements());
  for (std::size_t j = 0; j < problems.size(); ++j)
    y_all.segment(u.measurement_offset(j), problems[j].y.size()) =
        Eigen::Map<const Vector>(problems[j].y.data(), problems[j].y.size());
  const std::optional<Matrix> phi = u.joint_phi();
  if (phi && !missing) {
    rep.solver = "joint-rows-nonneg-l1";
    solve.epsilon = options.epsilon.value_or(std::sqrt(variance));
    // Ill-conditioned bands amplify the model's fit error: insist on exact fits there.
    solve.tolerance = sep.separable ? options.row_fit_tolerance : options.tolerance;
    const Eigen::Index rows = problems[0].rows();
    Matrix y_joint(phi->rows(), rows);
    Eigen::Index row = 0;
    for (const auto& p : problems) {
      y_joint.middleRows(row, p.patterns()) = p.y;
      row += p.patterns();
    }
    x_joint = solve_nonneg_l1(*phi, y_joint, solve, &rep.solve);
  } else {
    rep.solver = "joint-fista-nnls";
    solve.epsilon = options.epsilon.value_or(std::sqrt(variance * ny * nz));
    std::vector<std::uint8_t> valid;
    if (missing) {
      valid.assign(static_cast<std::size_t>(u.measurements()), 1);
      for (std::size_t j = 0; j < problems.size(); ++j)
        for (std::size_t i = 0; i < problems[j].valid.size(); ++i)
          valid[static_cast<std::size_t>(u.measurement_offset(j)) + i] = problems[j].valid[i];
    }
    const Vector gram = u.gram_diagonal();
    Vector d(gram.size());
    for (Eigen::Index i = 0; i < gram.size(); ++i)
      d[i] = gram[i] > 0.0 ? 1.0 / std::sqrt(gram[i]) : 0.0;
    const MaskedScaledOperator scaled(u, valid, d);
    const Vector z = solve_nnls_fista(scaled, y_all, solve, &rep.solve);
    const Vector x = z.cwiseProduct(d);
    // Vector layout [x_1; ...; x_K], each nx R -> K nx x R.
    x_joint.resize(k_count * nx, static_cast<Eigen::Index>(ny) * nz);
    for (Eigen::Index k = 0; k < k_count; ++k)
      x_joint.middleRows(k * nx, nx) = Eigen::Map<const Matrix>(
          x.data() + k * u.volume_voxels(), nx, static_cast<Eigen::Index>(ny) * nz);
  }
  rep.epsilon = solve.epsilon;
  // Residual of the joint model.
  {
    Vector x(u.voxels());
    for (Eigen::Index k = 0; k < k_count; ++k)
      Eigen::Map<Matrix>(x.data() + k * u.volume_voxels(), nx, static_cast<Eigen::Index>(ny) * nz) =
          x_joint.middleRows(k * nx, nx);
    Vector predicted;
    u.apply(x, predicted);
    const double y_norm = y_all.norm();
    rep.relative_residual = y_norm > 0.0 ? (predicted - y_all).norm() / y_norm : 0.0;
  }
  for (Eigen::Index k = 0; k < k_count; ++k)
    out.materials.push_back({response->materials[static_cast<std::size_t>(k)],
                             to_grid(x_joint.middleRows(k * nx, nx), nx, ny, nz)});
  char text[300];
  std::snprintf(text, sizeof text,
                "unmixing %d materials from %d sets (%s): condition number %.4g, relative "
                "residual %.3g",
                static_cast<int>(k_count), static_cast<int>(j_count), rep.solver.c_str(),
                rep.condition_number, rep.relative_residual);
  log_info(text);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

nlohmann::json to_json(const UnmixingReport& r) {
  nlohmann::json responses = nlohmann::json::array();
  for (Eigen::Index j = 0; j < r.scattering_per_mm.rows(); ++j) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < r.scattering_per_mm.cols(); ++k)
      row.push_back(r.scattering_per_mm(j, k));
    responses.push_back(row);
  }
  nlohmann::json j = {{"sets", r.sets},
                      {"materials", r.materials},
                      {"scattering_per_mm", responses},
                      {"separable", r.separable},
                      {"solver", r.solver},
                      {"epsilon", r.epsilon},
                      {"relative_residual", r.relative_residual},
                      {"iterations", r.solve.iterations},
                      {"warnings", r.warnings},
                      {"seconds", r.seconds}};
  // +inf (rank deficient) is written as null.
  j["condition_number"] = std::isfinite(r.condition_number) ? nlohmann::json(r.condition_number)
                                                            : nlohmann::json(nullptr);
  return j;
}

}  // namespace hcsl::recon
