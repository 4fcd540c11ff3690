// hcsl.optics_report and hcsl.optics_sweep: projector design figures (optics/design_metrics.hpp)
// and design-space sweeps (optics/design_sweep.hpp) as dicts, with the keys of the sweep's
// sweep.json (docs/optics.md). Numbers are Python floats (an evanescent goal's span is inf).
#include <optional>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "optics/design_metrics.hpp"
#include "optics/design_sweep.hpp"
#include "optics/projector_design.hpp"
#include "python/bindings.hpp"
#include "python/config_input.hpp"
#include "python/conversions.hpp"

namespace hcsl::python {

namespace {

py::dict summary_dict(const optics::DesignSummary& s) {
  py::dict d;
  d["goal_fits"] = s.goal_fits;
  d["goal_span_mm"] = s.goal_span_mm;
  d["dmd_axis_mm"] = s.dmd_axis_mm;
  d["band_on_dmd_nm"] = py::make_tuple(s.band_on_dmd_min_nm, s.band_on_dmd_max_nm);
  d["nm_per_column_pitch"] = s.nm_per_column_pitch;
  d["nm_per_row_pitch"] = s.nm_per_row_pitch;
  d["slit_limited_nm"] = s.slit_limited_nm;
  d["blur_limited_max_nm"] = s.blur_limited_max_nm;
  d["resolution_median_nm"] = s.resolution_median_nm;
  d["resolution_max_nm"] = s.resolution_max_nm;
  d["throughput_min"] = s.throughput_min;
  d["throughput_mean"] = s.throughput_mean;
  d["spectral_channels"] = s.spectral_channels;
  d["stripes"] = s.stripes;
  d["second_order_nm"] = py::make_tuple(s.second_order_min_nm, s.second_order_max_nm);
  d["second_order_fraction"] = s.second_order_fraction;
  d["power_w"] = s.power_w;
  return d;
}

py::dict curves_dict(const optics::DesignCurves& c) {
  py::dict d;
  d["wavelength_nm"] = c.wavelength_nm;
  d["position_mm"] = c.position_mm;
  d["resolution_nm"] = c.resolution_nm;
  d["slit_limited_nm"] = c.slit_limited_nm;
  d["blur_limited_nm"] = c.blur_limited_nm;
  d["mirror_limited_nm"] = c.mirror_limited_nm;
  d["throughput"] = c.throughput;
  d["photons_per_s_nm"] = c.photons_per_s_nm;
  return d;
}

}  // namespace

void bind_optics(py::module_& m) {
  m.def(
      "optics_report",
      [](const py::handle& source, std::optional<std::filesystem::path> base_dir,
         const std::string& name, bool curves) {
        ConfigInput input(source, base_dir, name);
        optics::ProjectorDesign design;
        optics::DesignReport report;
        {
          py::gil_scoped_release release;
          design = input.load(
              [](const std::filesystem::path& p) { return optics::load_projector_file(p); });
          report = optics::evaluate_design(design);
        }
        py::dict d = summary_dict(report.summary);
        d["name"] = design.name;
        d["goal_band_nm"] = py::make_tuple(design.band_min_nm, design.band_max_nm);
        if (curves) d["curves"] = curves_dict(report.curves);
        return d;
      },
      py::arg("projector"), py::kw_only(), py::arg("base_dir") = py::none(),
      py::arg("name") = "<dict>", py::arg("curves") = true,
      "optics_report(projector, *, base_dir=None, curves=True) -> dict: the figures of hcsl "
      "optics report (a projector file path or dict), plus the per-wavelength curves.");
  m.def(
      "optics_sweep",
      [](const py::handle& source, std::optional<std::filesystem::path> base_dir,
         const std::string& name, bool curves) {
        ConfigInput input(source, base_dir, name);
        optics::SweepSpec spec;
        optics::SweepResult result;
        {
          py::gil_scoped_release release;
          spec = input.load([](const std::filesystem::path& p) { return optics::load_sweep(p); });
          result = optics::run_sweep(spec);
        }
        std::vector<int> rank_of(result.reports.size(), 0);
        for (std::size_t r = 0; r < result.ranking.size(); ++r)
          rank_of[result.ranking[r]] = static_cast<int>(r) + 1;
        py::list out;
        for (std::size_t i = 0; i < result.reports.size(); ++i) {
          py::dict d;
          d["design"] = i;
          py::dict params;
          for (const auto& [key, value] : result.designs[i])
            params[py::str(key)] = json_to_python(value);
          d["parameters"] = params;
          for (auto item : summary_dict(result.reports[i].summary)) d[item.first] = item.second;
          d["rank"] = rank_of[i];
          if (curves) d["curves"] = curves_dict(result.reports[i].curves);
          out.append(d);
        }
        return out;
      },
      py::arg("sweep"), py::kw_only(), py::arg("base_dir") = py::none(), py::arg("name") = "<dict>",
      py::arg("curves") = false,
      "optics_sweep(sweep, *, base_dir=None, curves=False) -> list of dicts, one per design in "
      "design order: design, parameters, the summary figures and rank (1 = best for the goal), "
      "as hcsl optics sweep's sweep.json. A dict sweep names its projector file relative to "
      "base_dir. Releases the GIL.");
}

}  // namespace hcsl::python
