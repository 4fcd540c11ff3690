// The twin's single-pixel camera: a scene image on the DMD (twin/dmd_footprint.hpp), each
// pattern's reflected light collected onto one photodiode with the throughput T, and the
// detector (nn/detector_model.hpp) -> an SPC capture (spc/spc_capture.hpp, the format
// `hcsl reconstruct` reads). Per pattern k, with phi_j = v_j F (w h) / (W h_img) the photons
// image pixel j carries and z = E phi the photons each logical pattern pixel's mirrors reflect:
//   photons_k = T sum_l P_kl z_l,   reading_k = detector(photons_k)   (DN)
// P_kl the 0/1 mirror state of logical pixel l in pattern k: the double-permuted Walsh-Hadamard
// rows (H + 1) / 2 (and, complementary, 1 - that, readings interleaved +, -) applied by FWHT, or
// the rows of a 0/1 matrix. Noise: reading k of sample s draws from Rng(seed, kSpcNoiseStream, s)
// in reading order, the dark readings after the pattern readings.
// The capture's truth image is what an ideal square-pixel DMD would let the recon find:
//   x_l = K eta T F fill mean_{l}(v)  (reading units: reading_k = sum_l P_kl x_l without noise)
// so that a reconstruction's error against it includes the diamond layout's effect.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <filesystem>

#include "core/image.hpp"
#include "spc/spc_capture.hpp"
#include "twin/spc_scene.hpp"

namespace hcsl::twin {

inline constexpr std::uint64_t kSpcNoiseStream = 0x53504321;  // "SPC!"

struct SpcSimulation {
  spc::SpcCapture capture;   // directory unset
  Eigen::MatrixXd patterns;  // matrix source only: the rows shown (complementary: 2 per row)
  Image truth;               // x in reading units, pattern width x height
  Image effective_photons;   // z: photons per logical pixel with every mirror on
};

// The pattern size the scene resolves to for an image of this size (patterns.width_px or the
// image's width; the same for the height).
void spc_pattern_size(const SpcScene& scene, const Image& image, int& width, int& height);

// The footprint matrices (twin/dmd_footprint.hpp) of the scene's layout and of ideal square
// pixels for images of one size: computed once for a folder of same-size images.
struct SpcFootprints {
  int image_width_px = 0, image_height_px = 0;
  Eigen::SparseMatrix<double, Eigen::RowMajor> layout, square;
};
SpcFootprints spc_footprints(const SpcScene& scene, int image_width, int image_height);

// Simulates one capture of `image` (values in [0, 1]); `sample_id` selects the noise stream.
// `footprints` (optional) for this image size saves recomputing them.
// ValueError / ConfigError for patterns that do not fit (M > N, N not a power of two for
// Walsh-Hadamard, a matrix of the wrong size or with entries other than 0 and 1, a pattern larger
// than the DMD).
SpcSimulation simulate_spc(const SpcScene& scene, const Image& image, std::uint64_t sample_id = 0,
                           const SpcFootprints* footprints = nullptr);

// Writes capture.json, truth.exr, effective_photons.exr (and patterns.npy for matrix patterns)
// into the existing directory `dir` (each file atomically).
void write_spc_files(const SpcSimulation& simulation, const std::filesystem::path& dir);
// The same as a whole directory, staged and renamed into place (nothing left on failure).
void write_spc_simulation(const SpcSimulation& simulation, const std::filesystem::path& out,
                          bool overwrite);

}  // namespace hcsl::twin
