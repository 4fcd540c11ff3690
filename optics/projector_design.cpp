#include "optics/projector_design.hpp"

#include <algorithm>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"

namespace hcsl::optics {

double ProjectorDesign::accepted_numerical_aperture() const {
  return std::min(source_numerical_aperture,
                  0.5 * collimator_diameter_mm / collimator_focal_length_mm);
}

double ProjectorDesign::source_radiance_w_per_m2_sr_nm(double nm) const {
  if (!measured_source_radiance.empty()) return std::max(0.0, measured_source_radiance.at(nm));
  return halogen_radiance_w_per_m2_sr_nm(source, nm);
}

double ProjectorDesign::filter_transmission_at(double nm) const {
  if (order_sorting_filter_nm > 0.0 && nm < order_sorting_filter_nm) return 0.0;
  return filter_transmission.empty() ? 1.0 : std::clamp(filter_transmission.at(nm), 0.0, 1.0);
}

std::string ProjectorDesign::label() const {
  return source_file.empty() ? name : source_file + " (" + name + ")";
}

double ProjectorDesign::beam_diameter_mm() const {
  return 2.0 * collimator_focal_length_mm * accepted_numerical_aperture();
}

nlohmann::json::json_pointer key_path_pointer(const std::string& key_path) {
  std::string p = "/" + key_path;
  std::replace(p.begin(), p.end(), '.', '/');
  return nlohmann::json::json_pointer(p);
}

namespace {

SampledSpectrum optional_table(const ConfigNode& node, const std::string& key,
                               const std::string& base_dir) {
  if (!node.has(key)) return {};
  return read_spectrum_csv(std::filesystem::path(base_dir) / node.string(key));
}

ProjectorDesign parse(const ConfigNode& root, const std::string& base_dir) {
  ProjectorDesign d;
  d.source_file = root.file_name();
  d.name = root.string("name", "projector");
  if (auto s = root.optional_child("source")) {
    if (s->choice("type", {"halogen", "table"}, "halogen") == "table") {
      d.measured_source_radiance = optional_table(*s, "radiance_csv", base_dir);
      if (d.measured_source_radiance.empty())
        s->fail_key("type", "\"table\" needs radiance_csv (wavelength_nm, W / (m^2 sr nm))");
    }
    d.source.filament_temperature_k =
        s->number_in("filament_temperature_k", 1000.0, 3700.0, 3000.0);
    d.source.recycling_factor = s->number_in("recycling_factor", 0.0, 0.99, 0.5);
    d.source.quartz_envelope = s->boolean("quartz_envelope", true);
    d.source.fiber_transmission = optional_table(*s, "fiber_transmission_csv", base_dir);
    d.source.fiber_coupling = s->number_in("fiber_coupling", 0.0, 1.0, 1.0);
    d.source_numerical_aperture = s->number_in("numerical_aperture", 1e-4, 1.0, 0.22);
  }
  if (auto s = root.optional_child("slit")) {
    d.slit_width_um = s->number_in("width_um", 0.1, 1e4, 50.0);
    d.slit_height_mm = s->number_in("height_mm", 1e-3, 100.0, 3.0);
  }
  if (auto c = root.optional_child("collimator")) {
    d.collimator_focal_length_mm = c->number_in("focal_length_mm", 1.0, 1e4, 50.0);
    d.collimator_diameter_mm = c->number_in("diameter_mm", 0.1, 1e3, 25.4);
    d.collimator_transmission = c->number_in("transmission", 0.0, 1.0, 0.98);
  }
  if (auto g = root.optional_child("grating")) {
    d.grating.grooves_per_mm = g->number_in("grooves_per_mm", 1.0, 1e4, 300.0);
    d.grating.incidence_deg = g->number_in("incidence_deg", -89.0, 89.0, 0.0);
    d.grating.order = static_cast<int>(g->integer_in("order", -5, 5, 1));
    if (d.grating.order == 0)
      g->fail_key("order", "the projector needs a diffracted order (not 0)");
    d.grating.blaze_wavelength_nm = g->number_in("blaze_wavelength_nm", 100.0, 5000.0, 530.0);
    d.grating.measured_first_order_efficiency = optional_table(*g, "efficiency_csv", base_dir);
  }
  if (auto a = root.optional_child("achromat")) {
    d.achromat.focal_length_mm = a->number_in("focal_length_mm", 1.0, 1e4, 100.0);
    d.achromat.focus_wavelength_nm = a->number_in("focus_wavelength_nm", 300.0, 2000.0, 550.0);
    d.achromat.transmission = a->number_in("transmission", 0.0, 1.0, 0.98);
    d.achromat.chromatic_model =
        a->choice("chromatic_model", {"prescription", "table", "ideal"}, "prescription");
    if (auto p = a->optional_child("prescription")) {
      auto& rx = d.achromat.prescription;
      rx.r1_mm = p->number("r1_mm", rx.r1_mm);
      rx.r2_mm = p->number("r2_mm", rx.r2_mm);
      rx.r3_mm = p->number("r3_mm", rx.r3_mm);
      rx.t1_mm = p->number_in("t1_mm", 0.0, 100.0, rx.t1_mm);
      rx.t2_mm = p->number_in("t2_mm", 0.0, 100.0, rx.t2_mm);
      rx.glass1 = p->choice("glass1", {"N-BK7", "SF5", "fused-silica"}, rx.glass1);
      rx.glass2 = p->choice("glass2", {"N-BK7", "SF5", "fused-silica"}, rx.glass2);
    }
    d.achromat.focal_shift_table_um = optional_table(*a, "focal_shift_csv", base_dir);
    if (d.achromat.chromatic_model == "table" && d.achromat.focal_shift_table_um.empty())
      a->fail_key("chromatic_model", "\"table\" needs focal_shift_csv (wavelength_nm,shift_um)");
  }
  if (auto m = root.optional_child("dmd")) {
    m->choice("model", {"DLP4500"}, "DLP4500");
    d.dmd.columns = static_cast<int>(m->integer_in("columns", 1, 1 << 14, 912));
    d.dmd.rows = static_cast<int>(m->integer_in("rows", 1, 1 << 14, 1140));
    d.dmd.pitch_um = m->number_in("pitch_um", 0.1, 1e3, 7.637);
    d.dmd.fill_factor = m->number_in("fill_factor", 0.0, 1.0, 0.92);
    d.dmd.window_transmission = m->number_in("window_transmission", 0.0, 1.0, 0.96);
    d.dmd.mirror_reflectivity = m->number_in("mirror_reflectivity", 0.0, 1.0, 0.89);
    d.dmd.diffraction_efficiency = m->number_in("diffraction_efficiency", 0.0, 1.0, 0.86);
    d.dmd.dispersion_axis =
        dispersion_axis_from_string(m->choice("dispersion_axis", {"columns", "rows"}, "columns"));
    d.dmd.array_tilt_deg = m->number_in("array_tilt_deg", -45.0, 45.0, 0.0);
    d.center_wavelength_nm = m->number_in("center_wavelength_nm", 0.0, 5000.0, 0.0);
  }
  if (auto l = root.optional_child("lens2"))
    d.lens2_transmission = l->number_in("transmission", 0.0, 1.0, 0.98);
  if (auto p = root.optional_child("dove_prism")) {
    d.dove_prism.enabled = p->boolean("enabled", true);
    d.dove_prism.rotation_deg = p->number_in("rotation_deg", -360.0, 360.0, 0.0);
    d.dove_prism.glass = p->choice("glass", {"N-BK7", "SF5", "fused-silica"}, "N-BK7");
  }
  if (auto c = root.optional_child("cylindrical_lens")) {
    d.cylindrical_transmission = c->number_in("transmission", 0.0, 1.0, 0.98);
    d.stripe_length_mm = c->number_in("stripe_length_mm", 1e-3, 1e5, 50.0);
    d.field_width_mm = c->number_in("field_width_mm", 1e-3, 1e5, 50.0);
  }
  d.order_sorting_filter_nm = root.number_in("order_sorting_filter_nm", 0.0, 5000.0, 0.0);
  d.filter_transmission = optional_table(root, "filter_csv", base_dir);
  if (auto w = root.optional_child("wavelengths")) {
    double lo = w->number_in("min_nm", 100.0, 5000.0, 340.0);
    double hi = w->number_in("max_nm", 100.0, 5000.0, 800.0);
    double step = w->number_in("step_nm", 0.01, 100.0, 1.0);
    if (!(hi > lo)) w->fail_key("max_nm", "must exceed min_nm");
    d.grid = WavelengthGrid::covering(lo, hi, step);
  }
  if (auto b = root.optional_child("band")) {
    auto v = b->as_numbers(2);
    if (!(v[1] > v[0])) b->fail("expected [min_nm, max_nm] with min_nm < max_nm");
    d.band_min_nm = v[0];
    d.band_max_nm = v[1];
  }
  root.reject_unknown_keys();
  return d;
}

}  // namespace

ProjectorDesign parse_projector(const nlohmann::json& document, const std::string& file_name,
                                const std::string& base_dir, const DesignOverrides& overrides) {
  if (overrides.empty()) {
    ConfigNode root = ConfigNode::parse(document.dump(2), file_name);
    return parse(root, base_dir);
  }
  nlohmann::json doc = document;
  std::string label;
  for (const auto& [path, value] : overrides) {
    auto ptr = key_path_pointer(path);
    if (!doc.contains(ptr))
      throw ValueError(file_name + ": the sweep parameter '" + path +
                       "' names no key of the projector file (write the key into the file first)");
    doc[ptr] = value;
    if (!label.empty()) label += ", ";
    label.append(path).append("=").append(value.dump());
  }
  ConfigNode root = ConfigNode::parse(doc.dump(2), file_name + " [" + label + "]");
  return parse(root, base_dir);
}

ProjectorDesign load_projector_file(const std::filesystem::path& path,
                                    const DesignOverrides& overrides) {
  if (overrides.empty()) {
    ConfigNode root = ConfigNode::load_file(path);
    return parse(root, path.parent_path().string());
  }
  ConfigNode raw = ConfigNode::load_file(path);  // reports syntax errors with file:line
  return parse_projector(raw.json(), path.string(), path.parent_path().string(), overrides);
}

}  // namespace hcsl::optics
