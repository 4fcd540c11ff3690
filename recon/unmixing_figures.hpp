// Figures and tables of a joint spectral unmixing (recon/unmixing.hpp, issue 13): the response
// matrix as an image with its condition number, and the crosstalk table.
//
// Crosstalk: how much of material k the unmixing puts where another material l is. With S_l the
// support of material l's truth (voxels above half its maximum),
//   C_kk = mean_{S_k} x_k / mean_{S_k} t_k                (1 = the level is recovered)
//   C_kl = mean_{S_l \ S_k} x_k / mean_{S_k} t_k   l != k (0 = nothing of k leaks into l)
// x_k the recovered density, t_k the truth (both dimensionless). An entry whose region is empty
// (S_l inside S_k, or material k has no truth above 0) is NaN, written as null / "-".
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "recon/problem.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

struct CrosstalkTable {
  std::vector<std::string> materials;   // K
  std::vector<std::vector<double>> of;  // of[k][l] = C_kl
};

// recovered[k] and truth[k] are material k's grids (same size; ValueError otherwise).
CrosstalkTable unmixing_crosstalk(const std::vector<std::string>& materials,
                                  const std::vector<const scene::DenseGrid*>& recovered,
                                  const std::vector<const scene::DenseGrid*>& truth);

// Fixed-width text: one row per recovered material, one column per support.
std::string crosstalk_text(const CrosstalkTable& table);

// The J x K response matrix R (1/mm) as a grey-level table: one cell per set (row) and material
// (column), grey linear from 0 (black) to max R (white) with its value printed in it, set names
// on the left, material names on top, and a title with the condition number of the
// unit-column R ("inf" when singular). 8-bit PNG, written atomically. ValueError when the name
// counts do not match R.
void write_response_matrix_figure(const std::filesystem::path& path, const Matrix& r_per_mm,
                                  const std::vector<std::string>& sets,
                                  const std::vector<std::string>& materials,
                                  double condition_number);

}  // namespace hcsl::recon
