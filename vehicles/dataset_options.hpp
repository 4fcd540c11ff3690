// Everything that defines a synthetic vehicle data set: its kind (chips, video patches or
// composites), class counts, image size, camera, jitters, thermal model and noise. The resolved
// options are recorded in dataset.json ("generator") so a data set can be regenerated.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vehicles/background.hpp"
#include "vehicles/thermal.hpp"

namespace hcsl::vehicles {

enum class DatasetKind { Chips, Video, Composite };
const char* kind_name(DatasetKind kind);  // "chips", "video", "composite"
// Throws ValueError naming the accepted kinds.
DatasetKind parse_kind(const std::string& name);

struct DatasetOptions {
  DatasetKind kind = DatasetKind::Chips;
  // Images per class in class-index order; empty: the thesis counts (chips and composites
  // 196/86/82, video 2752/3598/2155).
  std::vector<int> counts;
  // Chips and composites: the side (a power of two); video: the height (a power of two), the
  // width is 4 x the height. 0: 64 (chips, video) or 256 (composite).
  int size = 0;
  // Image-plane pixel size; 0: 7.04 m / size for chips (0.11 m at 64), 9.6 m / size for video
  // (0.15 m at 64), 28.16 m / size for composites (0.11 m at 256).
  double pixel_size_m = 0.0;
  std::uint64_t seed = 1;
  int supersampling = 3;  // s x s samples per pixel

  // Pose and shape variation.
  double elevation_deg = 60.0;        // camera elevation above the horizon
  double elevation_jitter_deg = 5.0;  // uniform +- per image (per lap for video)
  double scale_jitter = 0.03;         // pixel size x (1 +- scale_jitter), uniform
  double dims_jitter = 0.03;          // vehicle length/width/height x (1 +- dims_jitter)
  ThermalJitter thermal;

  // Thermal model.
  double band_lo_um = 8.0, band_hi_um = 14.0;
  double sky_temperature_k = 250.0;  // reflected by the non-black surfaces; 0: none
  GroundModel ground;

  // Sensor noise: NETD (temporal, in mK at the ground temperature), or an SNR in dB on the stored
  // image values (replaces the NETD noise), and a fixed-pattern offset (mK) per sensor.
  double netd_mk = 50.0;
  std::optional<double> snr_db;
  double fpn_mk = 0.0;

  // Composites only.
  double translate_px = 0.0;   // vehicle centre offset uniform in +-translate_px per axis
  double occlusion = 0.0;      // fraction of the (first) vehicle hidden by an occluder
  int vehicles_per_image = 1;  // all of the image's class, not overlapping
  // Video only.
  int frames_per_lap = 360;  // frames per lap of the elliptical route (one vehicle per lap)

  // One shard K/N of the data set (--shard, study/shard.hpp): only the images k (class by class,
  // in index order) with k mod N = K - 1 are rendered and listed; each keeps the name and bytes
  // it has in the whole data set, so the shards' images together are the whole set's.
  int shard_index = 1;  // K, 1 <= K <= N
  int shard_count = 1;  // N >= 1
};

// Fills the defaults (counts, size, pixel size) for the kind. Does not validate.
DatasetOptions resolve(const DatasetOptions& options);
// Throws ValueError with one clear sentence for anything out of range (call on resolved options).
void validate(const DatasetOptions& resolved);
int image_width_px(const DatasetOptions& resolved);
int image_height_px(const DatasetOptions& resolved);
// The "generator" block of dataset.json: every resolved option, the seed and the hcsl version.
nlohmann::json generator_json(const DatasetOptions& resolved);

}  // namespace hcsl::vehicles
