#include "study/solver_options.hpp"

#include "core/config.hpp"
#include "core/errors.hpp"

namespace hcsl::study {

recon::ReconstructOptions parse_solver_options(const nlohmann::json& solver,
                                               const std::string& source_name) {
  ConfigNode root = ConfigNode::parse(solver.dump(2), source_name);
  if (!root.is_object()) root.fail("expected an object of solver options");
  recon::ReconstructOptions o;
  o.solver = recon::solver_from_string(
      root.choice("name", {"l1", "ls", "nnls", "tv", "tv3d", "l1-constrained"}, "l1"));
  if (root.has("epsilon")) {
    ConfigNode e = root.child("epsilon");
    if (e.is_string()) {
      if (e.as_string() != "auto") root.fail_key("epsilon", "expected a number >= 0 or \"auto\"");
    } else {
      o.epsilon = root.number_in("epsilon", 0.0, 1e300);
    }
  }
  if (root.has("tolerance")) o.tolerance = root.number_in("tolerance", 1e-300, 1.0);
  if (root.has("tv_weight")) o.tv_weight = root.number_in("tv_weight", 1e-300, 1e300);
  o.max_iterations = static_cast<int>(root.integer_in("max_iterations", 1, 100000000, 5000));
  o.attenuation_correction = recon::attenuation_mode_from_string(
      root.choice("attenuation_correction", {"auto", "on", "off"}, "auto"));
  if (root.has("extinction_ratio"))
    o.extinction_per_scattering = root.number_in("extinction_ratio", 1.0, 1e300);
  // A capture with material responses is reconstructed per set (per-set figures) unless the
  // study asks for joint unmixing (per-material figures, unmixing_error, response_condition).
  o.unmix = root.boolean("unmix", false);
  root.reject_unknown_keys();
  recon::validate(o);
  return o;
}

}  // namespace hcsl::study
