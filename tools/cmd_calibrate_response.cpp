// hcsl calibrate-response CAPTURE --reference VOLUMES.vdb: the J x K spectral response matrix
// from a capture of samples of known density (recon/response_calibration.hpp), with its
// standard errors; -o writes it as JSON (the values of pattern_sets[].material_responses).
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/capture.hpp"
#include "recon/response_calibration.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"

namespace hcsl::tools {

namespace {

struct CalibrateResponseArgs {
  std::string capture, reference, json;
  std::vector<std::string> materials, sets;
};

void run(const CalibrateResponseArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  const Capture capture = read_capture(args.capture);
  const auto reference = recon::read_reference_volumes(args.reference, capture, args.materials);
  const recon::ResponseCalibration cal = recon::calibrate_response(capture, reference, args.sets);
  std::printf("%-16s", "set \\ material");
  for (const auto& m : cal.materials) std::printf(" %24s", m.c_str());
  std::printf(" %12s\n", "rel. resid.");
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t j = 0; j < cal.sets.size(); ++j) {
    std::printf("%-16s", cal.sets[j].c_str());
    nlohmann::json responses = nlohmann::json::array();
    for (std::size_t k = 0; k < cal.materials.size(); ++k) {
      const auto jj = static_cast<Eigen::Index>(j), kk = static_cast<Eigen::Index>(k);
      std::printf(" %12.6g +- %9.3g", cal.scattering_per_mm(jj, kk),
                  cal.standard_error_per_mm(jj, kk));
      responses.push_back({{"material", cal.materials[k]},
                           {"scattering_per_mm", cal.scattering_per_mm(jj, kk)},
                           {"standard_error_per_mm", cal.standard_error_per_mm(jj, kk)}});
    }
    std::printf(" %12.3g\n", cal.relative_residual[j]);
    rows.push_back({{"set", cal.sets[j]},
                    {"material_responses", responses},
                    {"relative_residual", cal.relative_residual[j]},
                    {"noise_sigma", cal.noise_sigma[j]}});
  }
  if (!args.json.empty())
    write_text_file(args.json, nlohmann::json{{"pattern_sets", rows}}.dump(2) + "\n");
}

}  // namespace

void add_calibrate_response_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<CalibrateResponseArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate-response",
      "estimate the spectral response matrix from a capture of samples of known density");
  cmd->footer(
      "Least squares per set, y_j = sum_k R_jk A_j (h x_k), with standard errors from the\n"
      "camera model (docs/reconstruction.md). Example:\n"
      "  hcsl calibrate-response out/rc --reference out/rc/truth.vdb -o response.json");
  cmd->add_option("capture", args->capture, "capture directory of the reference samples")
      ->required();
  cmd->add_option("--reference", args->reference,
                  ".vdb with one density grid per material (the samples' known densities)")
      ->required();
  cmd->add_option("--material", args->materials,
                  "reference grid(s) to use, in this order (default: every grid of the file)");
  cmd->add_option("--set", args->sets, "pattern set(s) (default: all)");
  cmd->add_option("-o,--output", args->json, "write the estimate as JSON");
  cmd->callback([args, &global] { run(*args, global); });
}

}  // namespace hcsl::tools
