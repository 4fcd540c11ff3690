// The capture format: the contract between the instrument, the digital twin and the
// reconstruction (docs/capture-format.md documents every field). A capture is a directory with
// capture.json and one image per pattern (float EXR from the twin, 16-bit PNG from a camera).
// Version 1: geometry.model "aligned-orthographic" (orthographic camera and collimated light
// along volume axes). Version 2: geometry.model "calibrated" (posed volume, pinhole or
// orthographic camera, collimated or divergent projector with a Dove angle;
// core/capture_geometry.hpp) and optional per-stripe spectra. A v1 file reads and means what it
// always meant; the writer writes v1 unless the capture needs v2 (capture_format_version).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/capture_geometry.hpp"
#include "core/image.hpp"

namespace hcsl {

inline constexpr const char* kCaptureFormatName = "hcsl-capture";
inline constexpr int kCaptureFormatVersion = 2;  // the newest version this hcsl reads and writes

// How the volume, the light and the camera are laid out. Axes are "x", "y", "z"; directions
// carry a sign ("+z": light travels towards increasing z).
// model "aligned-orthographic" (version 1): every field but `calibrated` is used.
// model "calibrated" (version 2): `calibrated` holds the poses and models; volume_voxels,
// voxel_size_mm, binning, frame_width_px and frame_height_px keep their meaning (the frame is
// the camera's sensor, width x height px, binning divides both), and the five axis fields are
// unused (the v2 writer ignores them).
struct CaptureGeometry {
  std::string model = "aligned-orthographic";  // or "calibrated" (then `calibrated` is set)
  std::array<int, 3> volume_voxels{0, 0, 0};   // nx, ny, nz
  double voxel_size_mm = 1.0;
  std::string light_direction = "+z";  // projector light travels along this direction
  std::string view_direction = "+x";   // camera line of sight (from camera into the volume)
  std::string stripe_axis = "x";       // stripes are numbered along this axis
  std::string frame_rows_axis = "z";   // frame row index increases along this volume axis
  std::string frame_cols_axis = "y";   // frame column index increases along this volume axis
  int binning = 1;                     // camera pixels per superpixel side (b x b -> 1 voxel)
  int frame_width_px = 0;              // = voxels along frame_cols_axis * binning
  int frame_height_px = 0;             // = voxels along frame_rows_axis * binning
  std::optional<CalibratedGeometry> calibrated;  // set exactly when model == "calibrated"
};

// What the camera did; lets a reconstruction subtract the offset and estimate the noise.
struct CaptureCamera {
  bool noise = false;                 // false: frames are ideal linear signal (no offset)
  int bits = 16;                      // ADC bit depth (saturation at 2^bits - 1 DN)
  double gain_dn_per_electron = 1.0;  // K of EMVA 1288
  double quantum_efficiency = 1.0;    // eta
  double dark_offset_dn = 0.0;        // mu_y.dark
  double read_noise_electrons = 0.0;  // sigma_d
  double dark_current_electrons_per_s = 0.0;
  double full_well_electrons = 0.0;  // 0 = not stated
};

// The spectral response of one material to one pattern set (the capture's own calibration, no
// ground truth needed): the band-integrated effective scattering and extinction coefficients
// per unit density (1/mm), i.e. the material's sigma_s(lambda) and sigma_t(lambda) weighted by
// the set's photon spectrum. The set measures sum_k scattering_per_mm_k density_k h (times the
// stripe coverage and codes); light in this band decays with sum_k extinction_per_mm_k density_k.
// Validated: finite, 0 <= scattering_per_mm <= extinction_per_mm.
struct MaterialResponse {
  std::string material;  // the material's name (its density grid in volume.vdb)
  double scattering_per_mm = 0.0;
  double extinction_per_mm = 0.0;
};

// One set of patterns sharing a spectral band (black-and-white captures have one set).
struct PatternSet {
  std::string name;
  int stripes = 0;                               // N
  std::vector<std::vector<std::uint8_t>> codes;  // M codes of N entries, 0 or 1
  double band_min_nm = 0.0;                      // spectral band; 0 and 0 = full (white)
  double band_max_nm = 0.0;
  double exposure_s = 0.0;
  // Ideal DN that one superpixel records when a fully lit stripe crosses a unit scattering
  // depth (integral of sigma_s dx = 1) without attenuation: the forward model's scale.
  double dn_per_unit_scattering_depth = 1.0;
  // Dark frames taken at this set's exposure (light off). The capture-level dark_frames apply
  // to every set; these take precedence for their set.
  std::vector<std::string> dark_frames;
  // Optional ground-truth side information of a simulated spectral capture: per ground-truth
  // grid, the factor on its scattering_per_mm that this set's band sees (a spectral material).
  // The set measures sum_g density_g * scattering_per_mm_g * factor_g * voxel size.
  std::vector<double> scattering_factors;
  // Optional (versions 1 and 2): the response of each named material to this set's band. Either
  // every set carries responses for the same materials in the same order, or none does.
  std::vector<MaterialResponse> material_responses;
  // Version 2 only, optional. Per-stripe spectra: stripe s's lit irradiance divided by the
  // irradiance behind dn_per_unit_scattering_depth (N values >= 0; empty = all 1), and, per
  // ground-truth grid, the factor on its scattering_per_mm that stripe s's light sees (one list
  // of N values in [0, 1] per grid). The frame of code c is D * sum_s c_s g_s B_s.
  std::vector<double> stripe_irradiance_relative;
  std::vector<std::vector<double>> stripe_scattering_factors;
};

struct CaptureFrame {
  std::string file;  // relative to the capture directory
  std::string set;   // pattern set name
  int pattern = 0;   // index into the set's codes
};

struct CaptureGroundTruth {
  std::string file;                // .vdb relative to the capture directory
  std::vector<std::string> grids;  // one density grid per material
  // Per grid: sigma_s and sigma_a at unit density (1/mm), so that density converts to the
  // per-voxel scattering depth a reconstruction estimates (sigma_s * density * voxel size).
  std::vector<double> scattering_per_mm;
  std::vector<double> absorption_per_mm;
};

struct CaptureProvenance {
  std::string hcsl_version;
  std::string scene_file;
  std::string scene_fnv1a64;
  std::uint64_t seed = 0;
  std::string integrator;  // e.g. "aligned"
  bool attenuation = true;
  // `hcsl simulate --fidelity auto[:TOL]`: "auto:TOL" and one "knob=value" per choice, e.g.
  // "auto:0.001 integrator=aligned attenuation=on accumulation=float"; empty: none.
  std::string fidelity;
  // Ray-march with surfaces: the stripe filter on the boards, "point" or "box"
  // (scene/simulation_options.hpp); empty: none applied.
  std::string stripe_filter;
};

struct Capture {
  std::filesystem::path directory;  // where it was read from (not stored in the JSON)
  CaptureGeometry geometry;
  CaptureCamera camera;
  std::vector<PatternSet> pattern_sets;
  std::vector<CaptureFrame> frames;
  std::vector<std::string> dark_frames;  // optional, averaged by consumers
  std::vector<std::string> flat_frames;  // optional
  // Optional dead-pixel mask: an image (PNG or EXR) of the frame's size, relative to the
  // directory; a nonzero pixel is dead (excluded from every fit). Empty = none.
  std::string dead_pixel_mask;
  std::optional<CaptureGroundTruth> ground_truth;
  std::optional<CaptureProvenance> provenance;

  const PatternSet& pattern_set(const std::string& name) const;  // throws ValueError
};

// The version write_capture_json writes: 2 when the geometry is calibrated or a pattern set has
// a per-stripe key, else 1 (byte for byte what a version-1 hcsl wrote).
int capture_format_version(const Capture& capture);

// For code that implements only the aligned-orthographic layout of version 1: throws one
// ConfigError naming <directory>/capture.json, geometry.model and what `who` needs.
void require_aligned_geometry(const Capture& capture, const std::string& who);

// Checks a capture's internal consistency (sizes, codes, one frame per pattern, axes; in
// version 2 the poses, models and per-stripe sizes, core/capture_geometry.hpp).
// Throws ConfigError naming `source_name` (capture.json's path) and the offending key.
void validate_capture(const Capture& capture, const std::string& source_name);

// Writes <directory>/capture.json atomically (validating first).
void write_capture_json(const std::filesystem::path& directory, const Capture& capture);
// Reads and validates <directory>/capture.json; checks that every referenced file exists.
Capture read_capture(const std::filesystem::path& directory);

// Loads frame i as stored (DN); throws IoError naming the file when its size differs from the
// geometry's frame size.
Image load_capture_frame(const Capture& capture, std::size_t frame_index);
// Any image file of the capture (dark, flat), with the same size check.
Image load_capture_image(const Capture& capture, const std::string& relative_file);

// The dead-pixel mask (capture.dead_pixel_mask) as frame_width_px x frame_height_px bytes,
// row-major, 1 = dead (the image's pixel is nonzero or not finite); empty when the capture has
// none. Throws ConfigError naming capture.json, the key dead_pixel_mask and the mask's path when
// its size differs from the frames' (IoError naming the file when it cannot be read).
std::vector<std::uint8_t> load_dead_pixel_mask(const Capture& capture);

// Mean over b x b pixel blocks: a (H x W) frame becomes (H/b x W/b) superpixels. H and W must
// be multiples of b (ValueError otherwise).
Image bin_superpixels(const Image& frame, int binning);

// Pattern set names become part of frame file names: 1-64 characters of A-Z a-z 0-9 _ - .
bool is_valid_set_name(const std::string& name);

// "0110..." <-> codes (ValueError naming the character on anything but 0/1).
std::string code_to_string(const std::vector<std::uint8_t>& code);
std::vector<std::uint8_t> code_from_string(const std::string& text);

}  // namespace hcsl
