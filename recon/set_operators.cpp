#include "recon/set_operators.hpp"

#include <optional>

#include "core/errors.hpp"
#include "geometry/capture_rig.hpp"
#include "recon/light_transport.hpp"

namespace hcsl::recon {

std::vector<SetOperator> load_set_operators(const Capture& capture,
                                            const std::vector<std::string>& sets,
                                            const PreprocessOptions& preprocess) {
  const std::string file = (capture.directory / "capture.json").string();
  const bool aligned = is_aligned_capture(capture);
  std::vector<SetOperator> out;
  std::optional<LightTransport> transport;
  for (const auto& name : sets) {
    SetOperator s;
    if (aligned) {
      s.problem = load_aligned_problem(capture, name, preprocess);
      s.a = std::make_shared<AlignedOperator>(s.problem.phi, s.problem.rows());
      out.push_back(std::move(s));
      continue;
    }
    s.problem = load_calibrated_measurements(capture, name, preprocess);
    const PatternSet& set = capture.pattern_set(name);
    try {
      if (!transport)
        transport =
            LightTransport::build(geometry::rig_from_capture(capture.geometry, set.stripes));
      s.a = std::make_shared<LightTransportOperator>(*transport, set.codes,
                                                     set.stripe_irradiance_relative);
    } catch (const ValueError& e) {
      throw ValueError(file + ": pattern set '" + name + "': " + e.what());
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace hcsl::recon
