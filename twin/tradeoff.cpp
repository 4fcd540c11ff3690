#include "twin/tradeoff.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace hcsl::twin {

const char* to_string(Knob k) {
  switch (k) {
    case Knob::integrator:
      return "integrator";
    case Knob::attenuation:
      return "attenuation";
    case Knob::light_transmittance:
      return "light-transmittance";
    case Knob::subpixel_samples:
      return "subpixel-samples";
    case Knob::accumulation:
      return "accumulation";
    case Knob::scattering_order:
      return "scattering-order";
    case Knob::spectral_bins:
      return "spectral-bins";
    case Knob::surfaces:
      return "surfaces";
    case Knob::stripe_filter:
      return "stripe-filter";
  }
  return "?";
}

Knob knob_from_string(const std::string& text) {
  for (Knob k : {Knob::integrator, Knob::attenuation, Knob::light_transmittance,
                 Knob::subpixel_samples, Knob::accumulation, Knob::scattering_order,
                 Knob::spectral_bins, Knob::surfaces, Knob::stripe_filter})
    if (text == to_string(k)) return k;
  throw ValueError("unknown knob \"" + text +
                   "\" (expected integrator, attenuation, light-transmittance, subpixel-samples, "
                   "accumulation, scattering-order, spectral-bins, surfaces or stripe-filter)");
}

double relative_frame_error(const std::vector<Image>& a, const std::vector<Image>& b) {
  if (a.size() != b.size()) throw ValueError("relative_frame_error: frame counts differ");
  double num = 0.0, den = 0.0;
  for (std::size_t f = 0; f < a.size(); ++f) {
    if (a[f].data.size() != b[f].data.size())
      throw ValueError("relative_frame_error: frame sizes differ");
    for (std::size_t i = 0; i < a[f].data.size(); ++i) {
      const double d = static_cast<double>(a[f].data[i]) - b[f].data[i];
      num += d * d;
      den += static_cast<double>(b[f].data[i]) * b[f].data[i];
    }
  }
  if (den == 0.0) return num == 0.0 ? 0.0 : 1.0;
  return std::sqrt(num / den);
}

void mark_pareto_front(std::vector<TradeoffRow>& rows) {
  for (auto& r : rows) {
    r.pareto = true;
    for (const auto& o : rows) {
      if (&o == &r) continue;
      const bool no_worse = o.seconds <= r.seconds && o.frame_error <= r.frame_error;
      const bool better = o.seconds < r.seconds || o.frame_error < r.frame_error;
      if (no_worse && better) {
        r.pareto = false;
        break;
      }
    }
  }
}

namespace {

// One setting of every knob.
struct Setting {
  scene::Integrator integrator = scene::Integrator::ray_march;
  bool attenuation = true;
  scene::LightTransmittance light = scene::LightTransmittance::shadow_ray;
  int subpixel = 8;
  bool double_accumulation = true;
  bool multiple_scattering = false;
  double spectral_step_nm = 0.0;  // > 0: the scene reloaded at this wavelength step
  bool surfaces = true;
  scene::StripeFilter stripe_filter = scene::StripeFilter::box;
};

struct Measured {
  SimulatedFrames frames;
  double seconds = 0.0;
  std::vector<float> volume;    // reconstruction, when asked
  std::optional<double> noise;  // Monte Carlo: relative noise of the frames
};

double relative_l2(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    num += d * d;
    den += static_cast<double>(b[i]) * b[i];
  }
  if (den == 0.0) return num == 0.0 ? 0.0 : 1.0;
  return std::sqrt(num / den);
}

}  // namespace

TradeoffReport measure_tradeoff(const scene::Scene& input, const TradeoffOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  scene::Scene scene = input;
  scene.camera.noise = false;
  TradeoffReport report;
  report.scene = scene.name;
  bool spectral = false;
  for (const auto& m : scene.volume.materials)
    spectral = spectral || !m.material.scattering_spectrum.empty();

  struct Value {
    std::string name;
    Setting setting;
  };
  struct KnobValues {
    Knob knob;
    std::vector<Value> values;  // coarsest first, the finest last
  };
  // Spectral extinction: the ray-marcher does not apply, R is the aligned closed form.
  const bool aligned_only = scene.aligned_layout && has_spectral_extinction(scene);
  Setting R;
  if (aligned_only) R.integrator = scene::Integrator::aligned;
  std::vector<KnobValues> knobs;
  if (aligned_only) {
    report.notes.push_back(
        "integrator, light-transmittance, subpixel-samples: left out (spectral extinction: the "
        "aligned integrator only)");
  } else {
    KnobValues k{Knob::integrator, {}};
    if (scene.aligned_layout && scene.surfaces.empty()) {
      Setting s = R;
      s.integrator = scene::Integrator::aligned;
      k.values.push_back({"aligned", s});
    } else {
      report.notes.push_back(scene.aligned_layout
                                 ? "integrator: aligned left out (the scene has surfaces)"
                                 : "integrator: aligned left out (the rig is not the aligned "
                                   "layout)");
    }
    k.values.push_back({"ray-march", R});
    knobs.push_back(k);
  }
  {
    Setting off = R;
    off.attenuation = false;
    knobs.push_back({Knob::attenuation, {{"off", off}, {"on", R}}});
  }
  if (!aligned_only) {
    Setting cached = R;
    cached.light = scene::LightTransmittance::cached_grid;
    knobs.push_back({Knob::light_transmittance, {{"cached-grid", cached}, {"shadow-ray", R}}});
    KnobValues k{Knob::subpixel_samples, {}};
    for (int s : {1, 2, 4}) {
      Setting v = R;
      v.subpixel = s;
      k.values.push_back({std::to_string(s), v});
    }
    k.values.push_back({"8", R});
    knobs.push_back(k);
  }
  {
    Setting f = R;
    f.double_accumulation = false;
    knobs.push_back({Knob::accumulation, {{"float", f}, {"double", R}}});
  }
  // The full projector model set per-stripe irradiances: the scene has projector.design.
  bool full_projector = false;
  for (const auto& set : scene.projector.pattern_sets)
    full_projector = full_projector || !set.stripe_irradiance_relative.empty();
  if (full_projector && !scene.file.empty()) {
    KnobValues k{Knob::spectral_bins, {}};
    for (double step : {20.0, 10.0, 5.0, 2.0}) {
      Setting v = R;
      v.spectral_step_nm = step;
      k.values.push_back({fmt::format("{:g}nm", step), v});
    }
    Setting design = R;
    design.spectral_step_nm = -1.0;  // reloaded without a change: the design file's own step
    k.values.push_back({"design", design});
    knobs.push_back(k);
  } else {
    report.notes.push_back(
        "spectral-bins: left out (no full projector model: the white projector has no spectrum)");
  }
  if (!scene.surfaces.empty()) {
    Setting off = R;
    off.surfaces = false;
    knobs.push_back({Knob::surfaces, {{"off", off}, {"on", R}}});
    if (!aligned_only) {
      Setting point = R;
      point.stripe_filter = scene::StripeFilter::point;
      knobs.push_back({Knob::stripe_filter, {{"point", point}, {"box", R}}});
    }
  } else {
    report.notes.push_back("surfaces: left out (the scene has none)");
  }
  if (spectral) {
    report.notes.push_back(
        "scattering-order: left out (spectral materials: the path tracer needs grey ones)");
  } else if (aligned_only) {
    report.notes.push_back(
        "scattering-order: left out (spectral extinction: the path tracer needs grey extinction)");
  } else if (!options.include_monte_carlo) {
    report.notes.push_back("scattering-order: left out (Monte Carlo switched off)");
  } else {
    Setting mc = R;
    mc.multiple_scattering = true;
    knobs.push_back(
        {Knob::scattering_order,
         {{"1", R}, {"monte-carlo-" + std::to_string(options.monte_carlo_samples), mc}}});
  }
  report.reference = fmt::format(
      "integrator {}, attenuation on, light-transmittance shadow-ray, subpixel-samples 8, "
      "accumulation double, scattering-order 1{}{}",
      scene::to_string(R.integrator), full_projector ? ", spectral-bins design" : "",
      scene.surfaces.empty() ? "" : ", surfaces on, stripe-filter box");

  int total = 0;
  for (const auto& k : knobs) total += static_cast<int>(k.values.size());
  auto run = [&](const Setting& s) {
    scene::Scene sc = scene;
    auto configure = [&] {
      if (!s.surfaces) sc.surfaces = scene::Surfaces{};
      sc.simulation.integrator = s.integrator;
      sc.simulation.attenuation = s.attenuation;
      sc.simulation.light_transmittance = s.light;
      sc.simulation.subpixel_samples = s.subpixel;
      sc.simulation.stripe_filter = s.stripe_filter;
    };
    configure();
    // The spectral-bins knob: the scene reloaded at that wavelength step (timed with the run).
    auto reload = [&] {
      if (s.spectral_step_nm == 0.0) return;
      scene::SceneOverrides o;
      o.noise = false;
      o.seed = input.simulation.seed;
      o.attenuation = input.simulation.attenuation;
      if (s.spectral_step_nm > 0.0)
        o.projector_design.push_back({"wavelengths.step_nm", s.spectral_step_nm});
      sc = scene::load_scene(scene.file, o);
      configure();
    };
    SimulateExtras extras;
    extras.double_accumulation = s.double_accumulation;
    if (s.multiple_scattering) {
      PathTracerOptions p;
      p.samples_per_superpixel = options.monte_carlo_samples;
      p.seed = scene.simulation.seed;
      p.free_flight = FreeFlight::forced_collision;  // thin media: far less noise per path
      extras.multiple_scattering = p;
    }
    Measured m;
    std::vector<double> times;
    // Monte Carlo runs once (it is the slow one, and its noise needs a second run anyway).
    const int repeats = s.multiple_scattering ? 1 : std::max(1, options.repeats);
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      reload();
      m.frames = simulate_frames(sc, extras);  // deterministic: the same frames every time
      times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    m.seconds = times[times.size() / 2];
    if (s.multiple_scattering) {
      // The noise of the Monte Carlo frames: a second seed, ||F1 - F2|| / (sqrt 2 ||F1||).
      extras.multiple_scattering->seed += 1;
      const SimulatedFrames again = simulate_frames(sc, extras);
      m.noise = relative_frame_error(again.frames, m.frames.frames) / std::sqrt(2.0);
    }
    if (options.reconstruct) m.volume = options.reconstruct(sc, m.frames);
    return m;
  };

  // The reference R is simulated once and shared by every knob whose finest value it is.
  int index = 0;
  std::optional<Measured> reference;
  for (const auto& k : knobs) {
    std::vector<Measured> measured;
    for (const auto& v : k.values) {
      if (options.progress) options.progress(to_string(k.knob), v.name, index, total);
      ++index;
      const bool is_reference = !v.setting.multiple_scattering &&
                                v.setting.integrator == R.integrator &&
                                v.setting.attenuation == R.attenuation &&
                                v.setting.light == R.light && v.setting.subpixel == R.subpixel &&
                                v.setting.double_accumulation == R.double_accumulation &&
                                v.setting.spectral_step_nm == 0.0 && v.setting.surfaces &&
                                v.setting.stripe_filter == R.stripe_filter;
      if (is_reference && reference) {
        measured.push_back(*reference);
        continue;
      }
      measured.push_back(run(v.setting));
      if (is_reference) reference = measured.back();
    }
    const Measured& finest = measured.back();
    for (std::size_t i = 0; i < measured.size(); ++i) {
      TradeoffRow row;
      row.knob = k.knob;
      row.value = k.values[i].name;
      row.finest = i + 1 == measured.size();
      row.frame_error = relative_frame_error(measured[i].frames.frames, finest.frames.frames);
      row.seconds = measured[i].seconds;
      if (options.reconstruct)
        row.reconstruction_error = relative_l2(measured[i].volume, finest.volume);
      if (finest.noise) row.reference_noise = finest.noise;
      report.rows.push_back(row);
    }
  }
  mark_pareto_front(report.rows);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace hcsl::twin
