#include "spc/spc_output.hpp"

#include <algorithm>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/bitmap_font.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "core/version.hpp"

namespace hcsl::spc {

namespace {

nlohmann::json result_json(const SpcSolveResult& r) {
  nlohmann::json j;
  j["solver"] = std::string(to_string(r.solver));
  j["algorithm"] = r.algorithm;
  j["data_residual"] = r.data_residual;
  j["total_variation"] = r.total_variation;
  if (r.solver == SpcSolver::kLeastSquares) {
    j["iterations"] = r.cgls.iterations;
    j["seconds"] = r.cgls.seconds;
    j["relative_normal_residual"] = r.cgls.relative_normal_residual;
    j["converged"] = r.cgls.converged;
  } else {
    j["lambda"] = r.lambda;
    j["iterations"] = r.pdhg.iterations;
    j["seconds"] = r.pdhg.seconds;
    j["relative_duality_gap"] = r.pdhg.relative_gap;
    j["converged"] = r.pdhg.converged;
    j["objective"] = r.pdhg.primal;
    j["box_upper"] = r.pdhg.box_upper;
    j["box_active"] = r.pdhg.box_active;
  }
  if (r.relative_error) j["relative_error_vs_truth"] = *r.relative_error;
  return j;
}

}  // namespace

nlohmann::json to_json(const SpcReconstruction& rec) {
  nlohmann::json j;
  j["hcsl_version"] = kVersion;
  j["image"] = {{"width_px", rec.width}, {"height_px", rec.height}};
  j["effective_readings"] = rec.readings;
  j["operator"] = rec.operator_name;
  j["offset_dn_subtracted"] = rec.offset_dn;
  j["noise_sigma_per_reading"] = rec.noise_sigma;
  j["noise_source"] = rec.noise_source;
  j["pattern_column_norm"] = rec.pattern_column_norm;
  j["l1_basis"] = std::string(to_string(rec.l1_basis));
  j["lambda_rule"] =
      "lambda = c sigma g (c = 1 for tv and l1; g = pattern_column_norm), or 1e-4 ||A^T y||_inf "
      "when sigma = 0, unless --tv-weight gives it";
  nlohmann::json results = nlohmann::json::array();
  for (const auto& r : rec.results) results.push_back(result_json(r));
  j["results"] = results;
  return j;
}

void write_side_by_side_png(const std::filesystem::path& path,
                            const std::vector<const Eigen::VectorXd*>& images,
                            const std::vector<std::string>& labels, int width, int height) {
  const int zoom = std::max(1, 128 / std::max(width, height));
  const int gap = 4, label_h = 11;
  const int panel_w = width * zoom, panel_h = height * zoom;
  const int n = static_cast<int>(images.size());
  Image fig(n * panel_w + (n + 1) * gap, panel_h + label_h + 2 * gap, 0.0f);
  for (int p = 0; p < n; ++p) {
    const Eigen::VectorXd& im = *images[static_cast<std::size_t>(p)];
    const double hi = std::max(im.maxCoeff(), 1e-300);
    const int x0 = gap + p * (panel_w + gap), y0 = label_h + gap;
    for (int r = 0; r < panel_h; ++r)
      for (int q = 0; q < panel_w; ++q) {
        const double v = im[Eigen::Index{r / zoom} * width + q / zoom] / hi;
        fig.at(y0 + r, x0 + q) = static_cast<float>(std::clamp(v, 0.0, 1.0) * 255.0);
      }
    const std::string& text = labels[static_cast<std::size_t>(p)];
    for (int v = 0; v < 7; ++v)
      for (int u = 0; u < 6 * static_cast<int>(text.size()); ++u)
        if (x0 + u < fig.width && text_covers(text, u + 0.5, v + 0.5))
          fig.at(2 + v, x0 + u) = 255.0f;
  }
  write_png(path, fig, 8);
}

void write_spc_reconstruction(const std::filesystem::path& out, const SpcCapture& capture,
                              const SpcReconstruction& rec, bool overwrite) {
  (void)capture;
  if (rec.results.empty()) throw ValueError("write_spc_reconstruction: nothing was solved");
  StagedDirectory staged(out, overwrite);
  const auto& dir = staged.staging();
  const Eigen::VectorXd& x = rec.results.front().image;
  Image img(rec.width, rec.height);
  for (Eigen::Index i = 0; i < x.size(); ++i)
    img.data[static_cast<std::size_t>(i)] = static_cast<float>(x[i]);
  write_exr(dir / "image.exr", img);
  const double hi = std::max(x.maxCoeff(), 0.0);
  const double scale = hi > 0.0 ? 65535.0 / hi : 0.0;
  Image png(rec.width, rec.height);
  for (Eigen::Index i = 0; i < x.size(); ++i)
    png.data[static_cast<std::size_t>(i)] = static_cast<float>(std::max(x[i], 0.0) * scale);
  write_png(dir / "image.png", png, 16);
  nlohmann::json j = to_json(rec);
  j["image_png_dn_per_unit"] = scale;
  write_text_file(dir / "spc_reconstruction.json", j.dump(2) + "\n");
  std::vector<const Eigen::VectorXd*> panels;
  std::vector<std::string> labels;
  for (SpcSolver s : {SpcSolver::kLeastSquares, SpcSolver::kL1, SpcSolver::kTv})
    for (const auto& r : rec.results)
      if (r.solver == s) {
        panels.push_back(&r.image);
        labels.emplace_back(s == SpcSolver::kLeastSquares ? "LS"
                            : s == SpcSolver::kL1         ? "L1"
                                                          : "TV");
      }
  write_side_by_side_png(dir / "figure.png", panels, labels, rec.width, rec.height);
  staged.commit();
}

}  // namespace hcsl::spc
