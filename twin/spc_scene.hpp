// A single-pixel-camera scene (`"instrument": "single-pixel"`, docs/twin.md "Single-pixel
// camera" lists every key): the image imaged onto the DMD, the patterns the DMD shows, the DMD's
// mirror layout, the collection optics onto one photodiode and the detector. Signal chain per
// pattern k (twin/spc_simulate.hpp):
//   photons_k = F T sum_m on_k(m) int_{mirror m} v(x, y) dA / A_pixel,
//   reading_k = detector(photons_k)                                      (nn/detector_model.hpp)
// v the image (values in [0, 1]) stretched over the pattern's w x h logical pixels, F the photons
// one logical pixel's area receives per exposure at v = 1 (image.photons_per_pixel), T the
// throughput (DMD window twice, mirror reflectivity, diffraction efficiency, collection lens
// transmission, collected fraction), on_k(m) the state of mirror m in pattern k.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "core/image.hpp"
#include "nn/detector_model.hpp"
#include "optics/dmd.hpp"

namespace hcsl::twin {

// png: a grey PNG; vehicle-chip: a chip of the vehicles module; volume-projection: a camera-stack
// scene's volume seen along the aligned camera's line of sight (x): the line integral of sigma_s,
// image (row k, column j) = sum_i sum_materials density sigma_s voxel_size, divided by its maximum.
enum class SpcImageSource { kPng, kVehicleChip, kVolumeProjection };
std::string_view to_string(SpcImageSource source);  // "png", "vehicle-chip", "volume-projection"

enum class SpcPatternSource { kWalshHadamard, kMatrix };
std::string_view to_string(SpcPatternSource source);  // "walsh-hadamard", "matrix"

// How each logical pattern pixel is realised on the DMD:
//   square:  an ideal square mirror area of the pixel's size (fill_factor of it reflects);
//   diamond: the DLP4500's diamond array (optics/dmd.hpp): a logical pixel is a square of
//            lines_per_pixel x lines_per_pixel mirror lines (side L p / sqrt 2) and owns the
//            mirrors whose centres lie in it; each mirror reflects the image over its own diamond,
//            which crosses the square's edges.
enum class DmdLayout { kSquare, kDiamond };
std::string_view to_string(DmdLayout layout);             // "square", "diamond"
DmdLayout dmd_layout_from_string(std::string_view text);  // ValueError naming the choices

struct SpcImageSpec {
  SpcImageSource source = SpcImageSource::kPng;
  std::filesystem::path file;  // png, or the volume-projection's scene (resolved against the
                               // scene file's directory)
  // vehicle-chip: class index (vehicles/vehicle_mesh.hpp order), image index, data-set seed, size
  int vehicle_class = 0;
  int index = 0;
  std::uint64_t seed = 1;
  int size_px = 64;
  double photons_per_pixel = 1e4;  // F: photons on one logical pixel's area per pattern, v = 1
};

struct SpcPatternSpec {
  SpcPatternSource source = SpcPatternSource::kWalshHadamard;
  int width_px = 0, height_px = 0;  // logical pattern pixels (0: the image's size)
  // walsh-hadamard: the double-permuted rows of nn/measurement.hpp
  std::uint64_t seed = 1;
  std::int64_t measurements = 0;  // M (0: from fraction)
  double fraction = 0.0;          // M = round(fraction N)
  bool exclude_dc = false;
  bool complementary = false;  // each pattern and its complement (2 readings per pattern)
  // matrix: a K x N .npy of 0/1 mirror states (resolved against the scene file's directory)
  std::filesystem::path file;
};

struct SpcDmdSpec {
  DmdLayout layout = DmdLayout::kDiamond;
  int lines_per_pixel = 4;  // diamond: mirror lines per logical pixel side
  optics::Dmd dmd;          // pitch, fill factor, window, reflectivity, diffraction efficiency
};

struct SpcCollectionSpec {
  double lens_transmission = 0.9;   // the collection lens onto the photodiode
  double collected_fraction = 1.0;  // of the on-state light the photodiode accepts
};

struct SpcScene {
  std::string name, description;
  std::filesystem::path file;
  std::string file_fnv1a64;
  std::optional<SpcImageSpec> image;  // absent only where allowed (hcsl dataset spc)
  SpcPatternSpec patterns;
  SpcDmdSpec dmd;
  SpcCollectionSpec collection;
  nn::DetectorModel detector;
  std::uint64_t seed = 1;  // the detector noise
  int dark_readings = 8;   // readings with every mirror off (physical noise only)

  // T: window^2 x reflectivity x diffraction efficiency x lens transmission x collected fraction.
  double throughput() const;
};

struct SpcSceneOverrides {
  std::optional<bool> noise;  // false: ideal detector
  std::optional<std::uint64_t> seed;
};

// Reads and validates a single-pixel scene; ConfigError naming file:line and the key for every
// bad or unknown key. require_image: the "image" block must be there.
SpcScene load_spc_scene(const std::filesystem::path& path, const SpcSceneOverrides& overrides = {},
                        bool require_image = true);

// The image v of the scene (values in [0, 1], row-major), PNG or vehicle chip.
Image load_spc_image(const SpcScene& scene);

}  // namespace hcsl::twin
