// A hyperspectral stripe projector design (thesis ch. 3): halogen lamp (+ fiber) -> slit ->
// collimator -> transmission grating -> achromat -> DMD -> (back through achromat and grating) ->
// lens 2 -> Dove prism -> cylindrical lens. Read from a projector file (JSON, docs/optics.md);
// design-space sweeps override any number in it by key path.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "optics/achromat.hpp"
#include "optics/dmd.hpp"
#include "optics/dove_prism.hpp"
#include "optics/grating.hpp"
#include "optics/halogen.hpp"
#include "optics/spectrum.hpp"

namespace hcsl::optics {

struct ProjectorDesign {
  std::string name = "projector";
  std::string source_file;  // the projector file (with any sweep overrides), for messages
  HalogenSource source;
  // source.type "table": a measured spectral radiance (W / (m^2 sr nm)) replaces the lamp model.
  SampledSpectrum measured_source_radiance;
  double source_numerical_aperture = 0.22;  // of the light delivered to the slit (fiber NA)
  double slit_width_um = 50.0;
  double slit_height_mm = 3.0;
  double collimator_focal_length_mm = 50.0;
  double collimator_diameter_mm = 25.4;
  double collimator_transmission = 0.98;
  Grating grating;
  Achromat achromat;
  Dmd dmd;
  // Wavelength at the DMD centre; 0 = centre the band [band_min_nm, band_max_nm] (in angle).
  double center_wavelength_nm = 0.0;
  double lens2_transmission = 0.98;
  DovePrism dove_prism;
  double cylindrical_transmission = 0.98;
  double stripe_length_mm = 50.0;  // stripe length at the scene (the cylindrical lens' spread)
  double field_width_mm = 50.0;    // width across all stripes at the scene
  double order_sorting_filter_nm = 0.0;  // long-pass cut-on (0 = none): removes second order
  SampledSpectrum filter_transmission;   // optional measured filter in the beam (0-1)
  // The wavelengths the model samples (must include second-order light to track it).
  WavelengthGrid grid = WavelengthGrid::covering(340.0, 800.0, 1.0);
  double band_min_nm = 400.0;  // the band the design is meant to put on the DMD
  double band_max_nm = 750.0;

  // Numerical aperture the system accepts: the source NA, limited by the collimator aperture.
  double accepted_numerical_aperture() const;
  // Diameter of the collimated beam (sets the achromat's defocus blur), mm.
  double beam_diameter_mm() const;
  // Spectral radiance at the slit, W / (m^2 sr nm): the measured table, or the lamp model.
  double source_radiance_w_per_m2_sr_nm(double wavelength_nm) const;
  // Transmission of the filters (ideal long-pass cut-on x measured table), in [0, 1].
  double filter_transmission_at(double wavelength_nm) const;
  // "FILE (name)" for messages.
  std::string label() const;
};

// Key-path overrides: {"grating.grooves_per_mm", 600} sets that member before parsing.
using DesignOverrides = std::vector<std::pair<std::string, nlohmann::json>>;

// "grating.grooves_per_mm" -> the JSON pointer /grating/grooves_per_mm.
nlohmann::json::json_pointer key_path_pointer(const std::string& key_path);

// Reads a projector file. Every key is checked (unknown keys are errors with did-you-mean);
// overrides must name keys that exist in the file. `label` describes the overrides in errors.
ProjectorDesign load_projector_file(const std::filesystem::path& path,
                                    const DesignOverrides& overrides = {});
// The same from an already parsed document (the sweep parses the file once).
ProjectorDesign parse_projector(const nlohmann::json& document, const std::string& file_name,
                                const std::string& base_dir, const DesignOverrides& overrides = {});

}  // namespace hcsl::optics
