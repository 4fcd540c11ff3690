// What `hcsl reconstruct` writes for an SPC capture (docs/spc.md), atomically (a staged
// directory renamed into place when complete):
//   image.exr                 the chosen solver's image, float, reading units per unit weight
//   image.png                 the same, 16-bit, scaled so that its maximum is 65535 (negative
//                             values clipped; the scale is in the report)
//   spc_reconstruction.json   the report: noise, lambda and its rule, iterations, duality gap,
//                             residual, TV, error against the truth when the capture has one,
//                             for every solver run
//   figure.png                LS / L1 / TV side by side (8-bit, each panel scaled from 0 to its
//                             own maximum, enlarged to >= 128 px, labelled)
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "spc/spc_reconstruct.hpp"

namespace hcsl::spc {

nlohmann::json to_json(const SpcReconstruction& reconstruction);

// An 8-bit figure of the given images (row-major, width x height) side by side with labels.
void write_side_by_side_png(const std::filesystem::path& path,
                            const std::vector<const Eigen::VectorXd*>& images,
                            const std::vector<std::string>& labels, int width, int height);

void write_spc_reconstruction(const std::filesystem::path& out, const SpcCapture& capture,
                              const SpcReconstruction& reconstruction, bool overwrite);

}  // namespace hcsl::spc
