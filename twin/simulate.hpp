// hcsl simulate: scene -> capture directory (frames + capture.json + ground truth .vdb), the
// same directory layout a real acquisition writes (docs/capture-format.md).
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "core/capture.hpp"
#include "core/image.hpp"
#include "scene/scene_file.hpp"
#include "twin/path_tracer.hpp"
#include "twin/ray_march.hpp"
#include "twin/stripe_basis.hpp"

namespace hcsl::twin {

struct SimulatedFrames {
  Capture capture;                            // capture.json content (directory unset)
  std::vector<Image> frames;                  // one per capture.frames entry, in DN
  std::vector<Image> dark_frames;             // noisy cameras only, set by set
  std::vector<std::string> dark_frame_files;  // their files (also in capture.pattern_sets)
  double integrator_seconds = 0.0;            // basis + all patterns
  double basis_seconds = 0.0;                 // the pattern-independent part
  double patterns_seconds = 0.0;              // combination of the basis with every pattern
  std::size_t basis_nonzeros = 0;
  double camera_seconds = 0.0;  // noise model and dark frames
  int width = 0, height = 0;    // superpixel columns and rows
  RayMarchStats ray_march;      // ray-march integrator only
  PathTracerStats path_tracer;  // multiple scattering only
};

// Ideal DN per unit scattering depth for one pattern set: K eta E Omega A_px t / (4 pi).
double dn_per_unit_scattering_depth(const scene::Scene& scene, double exposure_s);
// The same for one pattern set (its own stripe irradiance when the full projector set it).
double dn_per_unit_scattering_depth(const scene::Scene& scene, const optics::PatternSetSpec& set);

// Model choices beyond the scene file's simulation options (the ladder, twin/tradeoff.hpp).
struct SimulateExtras {
  // Set: every scattering order, the basis from the Monte Carlo path tracer (grey materials
  // only: multiple scattering is not linear in each material's sigma_s); its seed is used.
  std::optional<PathTracerOptions> multiple_scattering;
  // Patterns combined with the basis in double (StripeBasis::render) instead of float.
  bool double_accumulation = false;
};

// Runs the aligned integrator and the camera for every pattern of every set: the per-stripe
// basis once, then every pattern of every set in one pass over it. Deterministic for a given
// scene and seed whatever the thread count.
SimulatedFrames simulate_frames(const scene::Scene& scene);
SimulatedFrames simulate_frames(const scene::Scene& scene, const SimulateExtras& extras);

// The aligned camera's view of the truth with every stripe lit and no attenuation: the line
// integral of sigma_s along x (dimensionless scattering depth), one value per superpixel
// (column y, row z).
Image truth_projection(const scene::Volume& volume);

// Whether a pattern set carries band-effective extinction (materials with extinction spectra):
// such scenes are simulated per set (each set's bases attenuate with its band's extinction),
// by either integrator.
bool has_spectral_extinction(const scene::Scene& scene);

// The per-stripe bases simulate_frames combines the patterns with: one for a grey scene, one
// per material (that material's scattering alone) when a material is spectral, then the
// surfaces' own basis (spectral materials or spectral albedos with surfaces). A basis that
// depends on the band is built once per pattern set: every basis with spectral extinction or a
// glass index that follows the band (basis-major: basis 0 for sets 0..J-1, then basis 1, ...),
// the surfaces' basis alone with spectral albedos. In memory, for the Python module (python/);
// simulate_frames builds the same bases itself.
std::vector<StripeBasis> stripe_bases(const scene::Scene& scene);

// Writes the capture directory atomically: nothing is left at `out_dir` if anything fails.
// Also writes preview.png (the first frames side by side) and truth_projection.png (the line
// integral of sigma_s along the line of sight: the image with every stripe lit, no attenuation).
void write_simulated_capture(const scene::Scene& scene, const SimulatedFrames& simulated,
                             const std::filesystem::path& out_dir, bool overwrite);

}  // namespace hcsl::twin
