#include "vehicles/dataset_options.hpp"

#include <cmath>
#include <cstdio>

#include "core/errors.hpp"
#include "core/version.hpp"
#include "vehicles/vehicle_mesh.hpp"

namespace hcsl::vehicles {

const char* kind_name(DatasetKind kind) {
  switch (kind) {
    case DatasetKind::Chips:
      return "chips";
    case DatasetKind::Video:
      return "video";
    case DatasetKind::Composite:
      return "composite";
  }
  return "unknown";
}

DatasetKind parse_kind(const std::string& name) {
  if (name == "chips") return DatasetKind::Chips;
  if (name == "video") return DatasetKind::Video;
  if (name == "composite" || name == "composites") return DatasetKind::Composite;
  throw ValueError("unknown dataset kind '" + name + "'; expected chips, video or composite");
}

DatasetOptions resolve(const DatasetOptions& options) {
  DatasetOptions r = options;
  const bool video = r.kind == DatasetKind::Video;
  if (r.counts.empty())
    r.counts = video ? std::vector<int>{2752, 3598, 2155} : std::vector<int>{196, 86, 82};
  if (r.size == 0) r.size = r.kind == DatasetKind::Composite ? 256 : 64;
  if (r.pixel_size_m == 0.0 && r.size > 0) {
    const double field_m = r.kind == DatasetKind::Chips ? 7.04 : video ? 9.6 : 28.16;
    r.pixel_size_m = field_m / r.size;
  }
  if (r.snr_db) r.netd_mk = 0.0;  // the SNR noise replaces the NETD noise
  return r;
}

namespace {
bool power_of_two(int n) {
  return n > 0 && (n & (n - 1)) == 0;
}
void require(bool ok, const std::string& message) {
  if (!ok) throw ValueError(message);
}
std::string num(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.2f", v);
  std::string s = buffer;
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}
}  // namespace

void validate(const DatasetOptions& o) {
  const std::string kind = kind_name(o.kind);
  require(o.shard_count >= 1 && o.shard_index >= 1 && o.shard_index <= o.shard_count,
          "--shard must be K/N with 1 <= K <= N (got " + std::to_string(o.shard_index) + "/" +
              std::to_string(o.shard_count) + ")");
  require(o.counts.size() == kVehicleClassCount,
          "--counts needs 3 numbers (full_size_pickup, compact_sedan, mid_size_pickup), got " +
              std::to_string(o.counts.size()));
  long total = 0;
  for (int c : o.counts) {
    require(c >= 0, "--counts must not be negative (got " + std::to_string(c) + ")");
    require(c <= 1000000,
            "--counts: at most 1000000 images per class (got " + std::to_string(c) + ")");
    total += c;
  }
  require(total > 0, "--counts: the data set would be empty");
  require(o.size > 0, "--size must be positive (got " + std::to_string(o.size) + ")");
  require(power_of_two(o.size) && o.size >= 8 && o.size <= 4096,
          "--size must be a power of two from 8 to 4096 (the Walsh-Hadamard measurement needs "
          "one), got " +
              std::to_string(o.size));
  require(o.pixel_size_m > 0.0 && std::isfinite(o.pixel_size_m), "--pixel-m must be positive");
  require(o.supersampling >= 1 && o.supersampling <= 16, "--supersampling must be 1..16");
  require(o.elevation_jitter_deg >= 0.0, "--elevation-jitter must not be negative");
  require(o.elevation_deg - o.elevation_jitter_deg >= 10.0 &&
              o.elevation_deg + o.elevation_jitter_deg <= 90.0,
          "--elevation +- --elevation-jitter must stay within 10..90 degrees (got " +
              num(o.elevation_deg) + " +- " + num(o.elevation_jitter_deg) + ")");
  require(o.scale_jitter >= 0.0 && o.scale_jitter <= 0.2, "--scale-jitter must be 0..0.2");
  require(o.dims_jitter >= 0.0 && o.dims_jitter <= 0.2, "--dims-jitter must be 0..0.2");
  require(o.thermal.ambient_sigma_k >= 0 && o.thermal.part_sigma_k >= 0 &&
              o.thermal.engine_sigma_k >= 0,
          "temperature jitters must not be negative");
  require(o.band_lo_um > 0.0 && o.band_hi_um > o.band_lo_um,
          "--band needs 0 < LO < HI micrometres");
  require(o.sky_temperature_k >= 0.0, "--sky-k must not be negative");
  require(o.ground.temperature_k > 0.0 && o.ground.amplitude_k >= 0.0 &&
              o.ground.amplitude_k < o.ground.temperature_k,
          "the ground temperature must be positive and its amplitude smaller");
  require(o.ground.emissivity >= 0.0 && o.ground.emissivity <= 1.0,
          "the ground emissivity must be 0..1");
  require(o.netd_mk >= 0.0 && std::isfinite(o.netd_mk), "--netd-mk must not be negative");
  require(o.fpn_mk >= 0.0 && std::isfinite(o.fpn_mk), "--fpn-mk must not be negative");
  if (o.snr_db) require(std::isfinite(*o.snr_db), "--snr-db must be a finite number");
  const bool composite = o.kind == DatasetKind::Composite;
  require(composite || o.translate_px == 0.0,
          "--translate applies to composites only (not " + kind + ")");
  require(composite || o.occlusion == 0.0,
          "--occlusion applies to composites only (not " + kind + ")");
  require(composite || o.vehicles_per_image == 1,
          "--vehicles applies to composites only (not " + kind + ")");
  require(o.translate_px >= 0.0, "--translate must not be negative");
  require(o.occlusion >= 0.0 && o.occlusion <= 0.9, "--occlusion must be a fraction from 0 to 0.9");
  require(o.vehicles_per_image >= 1 && o.vehicles_per_image <= 8, "--vehicles must be 1..8");
  require(o.frames_per_lap >= 8, "--frames-per-lap must be at least 8");

  // The largest vehicle must fit at every heading.
  const VehicleDims big = nominal_dims(VehicleClass::FullSizePickup);
  const double need_m =
      std::hypot(big.length_m, big.width_m) * (1.0 + o.dims_jitter) * (1.0 + o.scale_jitter);
  const double field_m = o.size * o.pixel_size_m;
  if (o.kind == DatasetKind::Chips)
    require(field_m >= need_m, "the " + std::to_string(o.size) + " px chip covers " + num(field_m) +
                                   " m, too small for a " + num(need_m) +
                                   " m vehicle diagonal at all headings; use a larger --pixel-m");
  if (composite) {
    require(field_m >= need_m + 2.0 * o.translate_px * o.pixel_size_m,
            "the composite (" + num(field_m) +
                " m) cannot hold the vehicle with a translation of " + num(o.translate_px) +
                " px; lower --translate or raise --pixel-m");
  }
  if (o.kind == DatasetKind::Video)
    require(field_m >= 0.5 * (big.length_m * 1.05) + big.height_m + 1.0,
            "the video patch height (" + num(field_m) +
                " m) is too small for the route; raise --pixel-m");
}

int image_width_px(const DatasetOptions& o) {
  return o.kind == DatasetKind::Video ? 4 * o.size : o.size;
}
int image_height_px(const DatasetOptions& o) {
  return o.size;
}

nlohmann::json generator_json(const DatasetOptions& o) {
  nlohmann::json g;
  g["program"] = "hcsl dataset vehicles";
  g["hcsl_version"] = kVersion;
  g["kind"] = kind_name(o.kind);
  g["seed"] = o.seed;
  g["counts"] = o.counts;
  g["size"] = o.size;
  g["pixel_size_m"] = o.pixel_size_m;
  g["supersampling"] = o.supersampling;
  g["camera"] = {{"projection", "orthographic"},
                 {"elevation_deg", o.elevation_deg},
                 {"elevation_jitter_deg", o.elevation_jitter_deg},
                 {"scale_jitter", o.scale_jitter}};
  g["dims_jitter"] = o.dims_jitter;
  g["temperature_jitter_k"] = {{"ambient_sigma", o.thermal.ambient_sigma_k},
                               {"part_sigma", o.thermal.part_sigma_k},
                               {"engine_sigma", o.thermal.engine_sigma_k}};
  g["band_um"] = {o.band_lo_um, o.band_hi_um};
  g["sky_temperature_k"] = o.sky_temperature_k;
  g["ground"] = {{"temperature_k", o.ground.temperature_k},
                 {"amplitude_k", o.ground.amplitude_k},
                 {"feature_size_m", o.ground.feature_size_m},
                 {"octaves", o.ground.octaves},
                 {"emissivity", o.ground.emissivity}};
  g["noise"] = {{"netd_mk", o.netd_mk}, {"fpn_mk", o.fpn_mk}};
  g["noise"]["snr_db"] = o.snr_db ? nlohmann::json(*o.snr_db) : nlohmann::json(nullptr);
  if (o.kind == DatasetKind::Composite)
    g["composite"] = {{"translate_px", o.translate_px},
                      {"occlusion", o.occlusion},
                      {"vehicles_per_image", o.vehicles_per_image}};
  if (o.kind == DatasetKind::Video) g["video"] = {{"frames_per_lap", o.frames_per_lap}};
  nlohmann::json classes = nlohmann::json::array();
  for (int c = 0; c < kVehicleClassCount; ++c) {
    const VehicleDims d = nominal_dims(vehicle_class(c));
    const ThermalSignature s = nominal_signature(vehicle_class(c));
    nlohmann::json parts;
    for (int p = 0; p < kPartCount; ++p)
      parts[part_name(static_cast<Part>(p))] = {{"temperature_k", s.parts[p].temperature_k},
                                                {"emissivity", s.parts[p].emissivity}};
    classes.push_back({{"name", class_name(vehicle_class(c))},
                       {"length_m", d.length_m},
                       {"width_m", d.width_m},
                       {"height_m", d.height_m},
                       {"parts", parts}});
  }
  g["nominal_classes"] = classes;
  return g;
}

}  // namespace hcsl::vehicles
