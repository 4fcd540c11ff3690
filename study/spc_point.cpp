#include "study/spc_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/errors.hpp"
#include "core/image.hpp"
#include "core/random.hpp"
#include "nn/fwht.hpp"
#include "spc/spc_problem.hpp"

namespace hcsl::study {

namespace fs = std::filesystem;

SpcSetup parse_spc_setup(const ConfigNode& root, const fs::path& base, std::uint64_t seed) {
  if (!root.is_object()) root.fail("expected an object with image, patterns, detector, solver");
  SpcSetup s;
  const fs::path image_path = base / root.string("image");
  int bits = 0;
  const Image png = read_png(image_path, &bits);
  s.width = png.width;
  s.height = png.height;
  const std::int64_t pixels = std::int64_t{s.width} * s.height;
  if (!nn::is_power_of_two(static_cast<std::size_t>(pixels)))
    root.fail_key("image", image_path.string() + ": " + std::to_string(s.width) + " x " +
                               std::to_string(s.height) +
                               " pixels; Walsh-Hadamard patterns need a power-of-two count");
  s.image.resize(pixels);
  const double full = std::ldexp(1.0, bits) - 1.0;
  for (std::int64_t i = 0; i < pixels; ++i)
    s.image[i] = static_cast<double>(png.data[static_cast<std::size_t>(i)]) / full;

  const ConfigNode patterns = root.child("patterns");
  if (patterns.has("fraction") && patterns.has("measurements"))
    patterns.fail_key("measurements", "give either fraction or measurements, not both");
  if (patterns.has("measurements")) {
    s.measurements = patterns.integer_in("measurements", 1, pixels);
  } else {
    const double fraction = patterns.number_in("fraction", 1e-9, 1.0);
    s.measurements = std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::llround(fraction * static_cast<double>(pixels))), 1, pixels);
  }
  s.pattern_seed = static_cast<std::uint64_t>(patterns.integer_in("seed", 0, INT64_MAX, 1));

  if (auto d = root.optional_child("detector")) {
    s.noise = d->boolean("noise", true);
    s.electrons_per_pixel_per_s =
        d->number_in("electrons_per_pixel_per_s", 1e-300, 1e300, s.electrons_per_pixel_per_s);
    s.exposure_s = d->number_in("exposure_s", 1e-300, 1e6, s.exposure_s);
    s.read_noise_electrons =
        d->number_in("read_noise_electrons", 0.0, 1e12, s.read_noise_electrons);
    s.gain_dn_per_electron = d->number_in("gain_dn_per_electron", 1e-300, 1e12, 1.0);
    s.bits = static_cast<int>(d->integer_in("bits", 0, 32, 0));
  }
  if (auto o = root.optional_child("solver")) {
    try {
      s.solver.solver = spc::spc_solver_from_string(o->string("name", "tv"));
    } catch (const ValueError& e) {
      o->fail_key("name", e.what());
    }
    try {
      s.solver.basis = spc::sparsity_basis_from_string(o->string("basis", "haar"));
    } catch (const ValueError& e) {
      o->fail_key("basis", e.what());
    }
    if (o->has("lambda")) s.solver.lambda = o->number_in("lambda", 1e-300, 1e300);
    s.solver.tolerance = o->number_in("tolerance", 1e-12, 1.0, s.solver.tolerance);
    s.solver.max_iterations =
        static_cast<int>(o->integer_in("max_iterations", 1, 100000000, s.solver.max_iterations));
  }
  s.solver.all_solvers = false;
  s.noise_seed = seed;
  return s;
}

SpcSetup parse_spc_setup(const nlohmann::json& document, const std::string& label,
                         const fs::path& base, std::uint64_t seed) {
  const ConfigNode root = ConfigNode::parse(document.dump(2), label);
  SpcSetup s = parse_spc_setup(root, base, seed);
  root.reject_unknown_keys();
  return s;
}

spc::SpcCapture simulate_spc_capture(const SpcSetup& setup) {
  spc::SpcCapture c;
  c.width_px = setup.width;
  c.height_px = setup.height;
  c.pixel_order = spc::PixelOrder::kRowMajor;
  c.patterns.source = spc::PatternSource::kWalshHadamard;
  c.patterns.seed = setup.pattern_seed;
  c.patterns.measurements = setup.measurements;
  c.patterns.form = spc::HadamardForm::kZeroOne;
  c.readings.assign(static_cast<std::size_t>(setup.measurements), 0.0);
  c.detector.noise_stated = setup.noise;
  c.detector.gain_dn_per_electron = setup.gain_dn_per_electron;
  c.detector.read_noise_electrons = setup.noise ? setup.read_noise_electrons : 0.0;
  c.detector.bits = setup.bits;
  // The patterns' operator (0/1 mirror frames) applied to the image in electrons.
  const spc::SpcProblem problem = spc::build_spc_problem(c);
  Eigen::VectorXd electrons(problem.op->measurements());
  problem.op->apply(setup.image * (setup.electrons_per_pixel_per_s * setup.exposure_s), electrons);
  Rng rng(setup.noise_seed, 0x5bc);  // one stream for the readings, in order
  const double full_scale = setup.bits > 0 ? std::ldexp(1.0, setup.bits) - 1.0 : 0.0;
  for (Eigen::Index k = 0; k < electrons.size(); ++k) {
    double e = std::max(electrons[k], 0.0);
    if (setup.noise) e += std::sqrt(e) * rng.normal() + setup.read_noise_electrons * rng.normal();
    double dn = setup.gain_dn_per_electron * e;
    if (setup.bits > 0) dn = std::clamp(std::round(dn), 0.0, full_scale);
    c.readings[static_cast<std::size_t>(k)] = dn;
  }
  return c;
}

SpcFigures run_spc(const SpcSetup& setup) {
  const spc::SpcCapture capture = simulate_spc_capture(setup);
  const spc::SpcProblem problem = spc::build_spc_problem(capture);
  // The noise radius from the stated detector (as `hcsl reconstruct`); noise off: 0, the
  // noise-free rule.
  const double sigma =
      problem.sigma.size() > 0
          ? std::sqrt(problem.sigma.squaredNorm() / static_cast<double>(problem.sigma.size()))
          : 0.0;
  // Started from the least-squares image, as `hcsl reconstruct` does (spc/spc_reconstruct.cpp).
  const Eigen::VectorXd ls = spc::solve_least_squares_cgls(*problem.op, problem.y, 1e-10, 2000);
  const spc::SpcSolveResult r =
      spc::solve_spc(problem, setup.solver.solver, setup.solver, setup.noise ? sigma : 0.0, &ls);
  const Eigen::VectorXd truth = setup.image * (setup.electrons_per_pixel_per_s * setup.exposure_s *
                                               setup.gain_dn_per_electron);
  SpcFigures f;
  const double norm = truth.norm();
  f.relative_l2 = norm > 0.0 ? (r.image - truth).norm() / norm : (r.image - truth).norm();
  const double rmse = (r.image - truth).norm() / std::sqrt(static_cast<double>(truth.size()));
  const double peak = truth.maxCoeff();
  f.psnr_db = rmse > 0.0 && peak > 0.0 ? 20.0 * std::log10(peak / rmse)
                                       : std::numeric_limits<double>::max();
  f.psnr_db = std::min(f.psnr_db, 1e300);
  f.acquisition_s = static_cast<double>(setup.measurements) * setup.exposure_s;
  f.algorithm = r.algorithm;
  return f;
}

}  // namespace hcsl::study
