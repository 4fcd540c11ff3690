// The ladder: every model choice of the twin as a named knob with a measured cost, and the
// measurement behind `hcsl tradeoff SCENE -o OUT`.
//
// Knobs and their values, coarsest first; the last value is the knob's finest:
//   integrator           aligned (aligned layouts only), ray-march
//   attenuation          off (thesis eq. 8, dilute), on
//   light-transmittance  cached-grid, shadow-ray              (ray-march only)
//   subpixel-samples     1, 2, 4, 8 rays per superpixel side  (ray-march only)
//   accumulation         float (StripeBasis::render_weighted), double (StripeBasis::render)
//   scattering-order     1 (single scattering), monte-carlo (every order: twin/path_tracer.hpp
//                        with forced collisions, N paths per superpixel; grey scenes only)
//   spectral-bins        the full projector model's wavelength step (projector.design's
//                        wavelengths.step_nm) the band-effective values are integrated on:
//                        20, 10, 5, 2 nm, then the design file's own step (scenes with
//                        projector.design only; the scene is reloaded at each step, and these
//                        rows' seconds are load_scene + simulate_frames, the band integrals
//                        being computed while loading)
//   surfaces             off (the scene's surfaces removed), on (scenes with surfaces only)
//   stripe-filter        point (the stripe at each sub-pixel ray's hit), box (each stripe's
//                        exact share of the ray's square of the footprint, twin/stripe_filter.hpp)
//                        on opaque surfaces (ray-march scenes with surfaces only)
// The reference setting R is the finest value of every knob except the scattering order, held
// at 1 (single scattering is the twin's model; the path tracer is the reference for that knob
// only). For knob k and value v, with F(.) the frames of every pattern of every set (camera
// noise off) and F_k = F(R with k at its finest value),
//   frame error e(k, v) = ||F(R with k = v) - F_k||_2 / ||F_k||_2   (over all frames' pixels),
// and the wall time t(k, v) of simulate_frames for that setting (seconds, this machine, the
// median of `repeats` runs; one for Monte Carlo). For the Monte Carlo rows the path tracer's own
// noise in the frames is reported with them, from a second run with the next seed:
// ||F_1 - F_2|| / (sqrt 2 ||F_1||); an error below it is not resolved.
// A row is on the Pareto front when no other row is both no slower and no less accurate (and
// better in one), over all rows (each knob's finest value has error 0 by definition, so the
// fastest finest value is always on it). Optionally the reconstruction error: each setting's frames
// reconstructed (recon is not used here; tools/cmd_tradeoff.cpp passes a callback) against the
// reconstruction of F_k, relative L2 over the voxels.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"

namespace hcsl::twin {

enum class Knob {
  integrator,
  attenuation,
  light_transmittance,
  subpixel_samples,
  accumulation,
  scattering_order,
  spectral_bins,
  surfaces,
  stripe_filter
};
const char* to_string(Knob k);
Knob knob_from_string(const std::string& text);  // ValueError

struct TradeoffRow {
  Knob knob = Knob::integrator;
  std::string value;
  bool finest = false;  // this knob's finest value (its error is 0 by definition)
  double frame_error = 0.0;
  double seconds = 0.0;
  std::optional<double> reconstruction_error;
  std::optional<double> reference_noise;  // Monte Carlo rows: relative noise of the estimate
  bool pareto = false;
};

struct TradeoffReport {
  std::string scene;
  std::string reference;  // the reference setting R in words
  std::vector<TradeoffRow> rows;
  std::vector<std::string> notes;  // knobs left out and why
  double seconds = 0.0;            // the whole measurement
};

struct TradeoffOptions {
  int monte_carlo_samples = 1024;  // paths per superpixel for the scattering-order knob
  int repeats = 3;  // timed runs per setting, the median reported (Monte Carlo: one run)
  bool include_monte_carlo = true;
  // Reconstructs one setting's frames (the capture as simulated) and returns the volume
  // (voxels, any layout as long as it is the same for every call); empty: no reconstruction.
  std::function<std::vector<float>(const scene::Scene&, const SimulatedFrames&)> reconstruct;
  // Called before each setting is simulated: (knob, value, index, total).
  std::function<void(const std::string&, const std::string&, int, int)> progress;
};

// Measures every applicable knob of the scene (camera noise is switched off).
TradeoffReport measure_tradeoff(const scene::Scene& scene, const TradeoffOptions& options);

// Marks rows[i].pareto (lower error and time are better).
void mark_pareto_front(std::vector<TradeoffRow>& rows);

// Relative L2 difference of two frame lists (same sizes), ||a - b|| / ||b||; 0 when both are 0.
double relative_frame_error(const std::vector<Image>& a, const std::vector<Image>& b);

}  // namespace hcsl::twin
