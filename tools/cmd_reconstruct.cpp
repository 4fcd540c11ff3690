// hcsl reconstruct CAPTURE_DIR -o OUT: volumes from a capture (real or simulated).
#include <cstdio>
#include <memory>
#include <optional>

#include "core/capture.hpp"
#include "core/errors.hpp"
#include "recon/reconstruct.hpp"
#include "spc/spc_capture.hpp"
#include "spc/spc_output.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"

namespace hcsl::tools {

namespace {

struct ReconstructArgs {
  std::string capture;
  std::string out;
  std::string solver = "l1";
  std::string epsilon = "auto";
  std::string correction = "auto";
  std::optional<double> ratio;      // default: from the capture's ground truth, else 1
  std::optional<double> tolerance;  // default: recon::default_tolerance(solver)
  double tv_weight = 0.0;
  std::optional<std::string> basis;  // single-pixel captures: haar (default), cdf97, dct
  std::vector<std::string> sets;
  bool overwrite = false;
  bool flat_field = false;
  bool no_dark = false;
  bool mask_non_finite = false;
  bool keep_saturated = false;
  bool unmix = false, no_unmix = false;  // neither: auto (recon/reconstruct.hpp)
  std::string footprint = "auto";        // calibrated captures: the operator's footprint model
  int operator_samples = 4;              // point-samples: S x S rays per superpixel
};

// A single-pixel capture (spc/spc_capture.hpp): an image, not volumes (docs/spc.md).
void run_spc(const ReconstructArgs& args) {
  spc::SpcReconstructOptions o;
  o.solver = spc::spc_solver_from_string(args.solver);
  if (args.basis) o.basis = spc::sparsity_basis_from_string(*args.basis);
  if (args.tv_weight != 0.0) o.lambda = args.tv_weight;
  if (args.tolerance) o.tolerance = *args.tolerance;
  const spc::SpcCapture capture = spc::read_spc_capture(args.capture);
  const spc::SpcReconstruction r = spc::reconstruct_spc(capture, o);
  spc::write_spc_reconstruction(args.out, capture, r, args.overwrite);
  for (const auto& s : r.results)
    std::printf("%s: %s (%s), %d iterations, residual %.4g (noise %.4g per reading)%s\n",
                args.capture.c_str(), std::string(spc::to_string(s.solver)).c_str(),
                s.algorithm.c_str(),
                s.solver == spc::SpcSolver::kLeastSquares ? s.cgls.iterations : s.pdhg.iterations,
                s.data_residual, r.noise_sigma,
                s.solver == spc::SpcSolver::kLeastSquares
                    ? ""
                    : (", relative gap " + std::to_string(s.pdhg.relative_gap)).c_str());
}

void run(const ReconstructArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  if (spc::is_spc_capture(args.capture)) return run_spc(args);
  if (args.basis)
    throw ValueError(args.capture +
                     ": --basis applies to single-pixel captures only (this is a camera capture)");
  Capture capture = read_capture(args.capture);
  recon::ReconstructOptions o;
  o.solver = recon::solver_from_string(args.solver);
  if (args.epsilon != "auto") {
    try {
      o.epsilon = std::stod(args.epsilon);
    } catch (const std::exception&) {
      throw ValueError("--epsilon: expected a number or 'auto', got '" + args.epsilon + "'");
    }
  }
  o.attenuation_correction = recon::attenuation_mode_from_string(args.correction);
  o.extinction_per_scattering = args.ratio;
  o.tolerance = args.tolerance;
  if (args.tv_weight != 0.0) o.tv_weight = args.tv_weight;  // 0: from the noise level
  o.sets = args.sets;
  o.preprocess.flat_field = args.flat_field;
  o.preprocess.subtract_dark = !args.no_dark;
  o.preprocess.mask_non_finite = args.mask_non_finite;
  o.preprocess.censor_saturated = !args.keep_saturated;
  if (args.unmix) o.unmix = true;
  if (args.no_unmix) o.unmix = false;
  if (args.footprint != "auto")
    o.light_transport_footprint = recon::footprint_model_from_string(args.footprint);
  o.light_transport_samples = args.operator_samples;
  for (const auto& s : o.sets) {  // an unknown set: a clear error now, naming what there is
    bool found = false;
    std::string names;
    for (const auto& set : capture.pattern_sets) {
      found |= set.name == s;
      names += (names.empty() ? "'" : ", '") + set.name + "'";
    }
    if (!found)
      throw ValueError(args.capture + "/capture.json: --set: no pattern set named '" + s +
                       "' (the capture has " + names + ")");
  }
  recon::Reconstruction r = recon::reconstruct_capture(capture, o);
  std::string table = recon::write_reconstruction(args.out, capture, r, args.overwrite);
  // The attenuation decision and, when it ran, how the fixed point ended.
  auto attenuation_line = [](const std::string& decision, const recon::AttenuationReport& a) {
    std::string line = "attenuation correction " + decision;
    if (a.iterations > 0 || a.diverged)
      line += ": " + a.stop_reason + " after " + std::to_string(a.iterations) + " iterations";
    return line;
  };
  for (const auto& set : r.report.sets) {
    std::printf("%s: set '%s', %s, %d patterns, %.3f s, max residual %.3g -> %s\n",
                args.capture.c_str(), set.set.c_str(), args.solver.c_str(), set.patterns,
                set.seconds, set.solve.max_residual, args.out.c_str());
    if (!set.attenuation_decision.empty())
      std::printf("  %s\n", attenuation_line(set.attenuation_decision, set.attenuation).c_str());
  }
  if (r.unmixing) {
    const auto& u = r.unmixing->report;
    std::printf(
        "%s: unmixed %zu materials from %zu sets (%s), condition number %.4g, %.3f s -> "
        "%s\n",
        args.capture.c_str(), u.materials.size(), u.sets.size(), u.solver.c_str(),
        u.condition_number, u.seconds, args.out.c_str());
    std::printf("  %s\n", attenuation_line(u.attenuation_decision.text, u.attenuation).c_str());
    for (const auto& w : u.warnings) std::printf("warning: %s\n", w.c_str());
  }
  if (!table.empty()) std::printf("%s", table.c_str());
}

}  // namespace

void add_reconstruct_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ReconstructArgs>();
  CLI::App* cmd = app.add_subcommand("reconstruct", "reconstruct volumes from a capture directory");
  cmd->footer(
      "Writes OUT: volume.vdb (per set: scattering depth per voxel, and <set>_density when the\n"
      "capture names the material), reconstruction.json, slices_{x,y,z}.png, mip_x.png,\n"
      "view3d.png, and evaluation.json when the capture has a ground truth. A capture with\n"
      "material responses for K materials and J >= K sets is unmixed: one density grid per\n"
      "material, named after it (docs/reconstruction.md, Unmixing).\n"
      "A single-pixel capture (docs/spc.md) gives image.png, image.exr, spc_reconstruction.json\n"
      "and figure.png (LS / L1 / TV); --solver ls, l1 or tv, --basis haar, cdf97 or dct (the\n"
      "l1 transform), --tv-weight sets lambda.\n"
      "Example: hcsl reconstruct out/bw-two-planes-32 -o out/bw32-recon");
  cmd->add_option("capture", args->capture, "capture directory (capture.json + frames)")
      ->required();
  cmd->add_option("-o,--output", args->out, "output directory")->required();
  with_range(cmd->add_option("--solver", args->solver,
                             "l1 (non-negative L1, thesis eq. 11), ls, nnls, tv (per row), tv3d, "
                             "l1-constrained (eq. 11 with one ball per superpixel over the whole "
                             "volume, calibrated captures)"),
             one_of({"l1", "ls", "nnls", "tv", "tv3d", "l1-constrained"}))
      ->capture_default_str();
  with_range(cmd->add_option("--epsilon", args->epsilon,
                             "data-fit radius per row in scattering depth, or auto (from the "
                             "camera model)"),
             or_word(number_at_least(0.0), "auto"))
      ->capture_default_str();
  with_range(cmd->add_option("--attenuation-correction", args->correction, "auto, on or off"),
             one_of({"auto", "on", "off"}))
      ->capture_default_str();
  with_range(cmd->add_option("--extinction-ratio", args->ratio,
                             "(sigma_s + sigma_a) / sigma_s for the correction (default: from the "
                             "capture's ground truth, else 1)"),
             number_at_least(1.0));
  with_range(cmd->add_option("--tolerance", args->tolerance,
                             "relative solver tolerance (default: 1e-6, or 1e-4 for tv, tv3d and "
                             "l1-constrained)"),
             number_above(0.0));
  with_range(cmd->add_option("--tv-weight", args->tv_weight, "TV lambda (0: from the noise level)"),
             number_at_least(0.0));
  with_range(cmd->add_option("--basis", args->basis,
                             "single-pixel captures: the l1 sparsity transform, haar (default), "
                             "cdf97 or dct"),
             one_of({"haar", "cdf97", "dct"}));
  cmd->add_option("--set", args->sets, "pattern set(s) to reconstruct (default: all)");
  cmd->add_flag("--flat-field", args->flat_field, "divide by the capture's flat frames");
  cmd->add_flag("--no-dark", args->no_dark, "do not subtract dark frames or the camera offset");
  cmd->add_flag("--mask-non-finite", args->mask_non_finite,
                "exclude NaN/Inf pixels from the fit (default: refuse the capture)");
  cmd->add_flag("--keep-saturated", args->keep_saturated,
                "fit pixels at the ADC ceiling or full well too (default: exclude them)");
  auto* unmix = cmd->add_flag("--unmix", args->unmix,
                              "joint spectral unmixing: one density per material (default when "
                              "the capture carries material responses and J >= K sets)");
  cmd->add_flag("--no-unmix", args->no_unmix, "per-set volumes even when unmixing is possible")
      ->excludes(unmix);
  with_range(cmd->add_option("--operator-footprint", args->footprint,
                             "calibrated (v2) captures: how the light-transport operator "
                             "integrates a superpixel's footprint: frustum (exact overlaps) or "
                             "point-samples (S x S rays, --operator-samples); auto: frustum"),
             one_of({"auto", "frustum", "point-samples"}))
      ->capture_default_str();
  with_range(cmd->add_option("--operator-samples", args->operator_samples,
                             "S for --operator-footprint point-samples"),
             integer_in(1, 16))
      ->capture_default_str();
  cmd->add_flag("--overwrite", args->overwrite, "replace OUT if it exists");
  cmd->callback([args, &global] { run(*args, global); });
}

}  // namespace hcsl::tools
