// hcsl.load_scene / hcsl.validate_scene and the Scene object.
#include <memory>
#include <optional>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "core/config.hpp"
#include "python/bindings.hpp"
#include "python/config_input.hpp"
#include "python/conversions.hpp"

namespace hcsl::python {

namespace {

std::shared_ptr<scene::Scene> load(const py::handle& source, std::optional<bool> noise,
                                   std::optional<bool> attenuation,
                                   std::optional<std::uint64_t> seed,
                                   std::optional<std::filesystem::path> base_dir,
                                   const std::string& name) {
  scene::SceneOverrides overrides;
  overrides.noise = noise;
  overrides.attenuation = attenuation;
  overrides.seed = seed;
  ConfigInput input(source, base_dir, name);
  auto scene = std::make_shared<scene::Scene>();
  {
    py::gil_scoped_release release;
    *scene =
        input.load([&](const std::filesystem::path& p) { return scene::load_scene(p, overrides); });
  }
  if (input.from_dict()) scene->file = input.display_name();
  return scene;
}

py::dict pattern_set_dict(const optics::PatternSetSpec& set, int stripes) {
  py::dict d;
  d["name"] = set.name;
  py::array_t<std::uint8_t> codes(
      {static_cast<py::ssize_t>(set.codes.size()), static_cast<py::ssize_t>(stripes)});
  auto c = codes.mutable_unchecked<2>();
  for (std::size_t m = 0; m < set.codes.size(); ++m)
    for (int s = 0; s < stripes; ++s)
      c(static_cast<py::ssize_t>(m), s) = set.codes[m][static_cast<std::size_t>(s)];
  d["codes"] = codes;
  d["exposure_s"] = set.exposure_s;
  d["band_nm"] = py::make_tuple(set.band_min_nm, set.band_max_nm);
  return d;
}

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<scene::Scene, std::shared_ptr<scene::Scene>> cls(
      m, "Scene",
      "A loaded, validated scene (scene/scene_file.hpp). truth holds read-only float32 views "
      "(no copy) of the density grids, shape (nz, ny, nx), a[k, j, i] = voxel (i, j, k).");
  cls.def_property_readonly("name", [](const scene::Scene& s) { return s.name; })
      .def_property_readonly("description", [](const scene::Scene& s) { return s.description; })
      .def_property_readonly("file", [](const scene::Scene& s) { return s.file.string(); })
      .def_property_readonly("voxels", [](const scene::Scene& s) { return s.volume.voxels; })
      .def_property_readonly("voxel_size_mm",
                             [](const scene::Scene& s) { return s.volume.voxel_size_mm; })
      .def_property_readonly("stripes", [](const scene::Scene& s) { return s.projector.stripes; })
      .def_property_readonly("noise", [](const scene::Scene& s) { return s.camera.noise; })
      .def_property_readonly("attenuation",
                             [](const scene::Scene& s) { return s.simulation.attenuation; })
      .def_property_readonly("seed", [](const scene::Scene& s) { return s.simulation.seed; })
      .def_property_readonly("integrator",
                             [](const scene::Scene& s) {
                               return std::string(scene::to_string(s.simulation.integrator));
                             })
      .def_property_readonly("aligned_layout",
                             [](const scene::Scene& s) { return s.aligned_layout; })
      .def_property_readonly("materials",
                             [](const scene::Scene& s) {
                               py::list out;
                               for (const auto& g : s.volume.materials) {
                                 py::dict d;
                                 d["name"] = g.material.name;
                                 d["scattering_per_mm"] = g.material.scattering_per_mm;
                                 d["absorption_per_mm"] = g.material.absorption_per_mm;
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("pattern_sets",
                             [](const scene::Scene& s) {
                               py::list out;
                               for (const auto& set : s.projector.pattern_sets)
                                 out.append(pattern_set_dict(set, s.projector.stripes));
                               return out;
                             })
      .def_property_readonly(
          "truth",
          [](py::object self) {
            const auto& s = self.cast<const scene::Scene&>();
            py::dict out;
            for (const auto& g : s.volume.materials)
              out[py::str(g.material.name)] = grid_view(g.density, self);
            return out;
          },
          "dict material name -> density grid (read-only view, no copy)")
      .def("__repr__", [](const scene::Scene& s) {
        return "<hcsl.Scene '" + s.name + "' " + std::to_string(s.volume.voxels[0]) + "x" +
               std::to_string(s.volume.voxels[1]) + "x" + std::to_string(s.volume.voxels[2]) + ">";
      });

  const char* load_doc =
      "load_scene(source, *, noise=None, attenuation=None, seed=None, base_dir=None, "
      "name='<dict>') -> Scene\n\n"
      "source: a scene file path, or a dict (the parsed JSON of one). noise, attenuation, seed "
      "override the file as hcsl simulate's --no-noise, --no-attenuation, --seed do. Relative "
      "file names in a dict resolve against base_dir. Raises hcsl.ConfigError "
      "('FILE:LINE: KEY: MESSAGE', the command line's text; a dict's lines are those of "
      "json.dumps(source, indent=2) and FILE is `name`), hcsl.IoError, hcsl.ValueError.";
  m.def("load_scene", &load, py::arg("source"), py::kw_only(), py::arg("noise") = py::none(),
        py::arg("attenuation") = py::none(), py::arg("seed") = py::none(),
        py::arg("base_dir") = py::none(), py::arg("name") = "<dict>", load_doc);
  m.def(
      "read_config",
      [](const py::handle& path) {
        const auto p = to_path(path);
        return json_to_python(ConfigNode::load_file(p).json());
      },
      py::arg("path"),
      "read_config(path) -> dict: a JSON configuration file (scene, projector, sweep, "
      "capture.json) "
      "read as hcsl reads it (// comments allowed), to change keys and pass to load_scene etc.");
  m.def(
      "validate_scene",
      [](const py::handle& source, std::optional<std::filesystem::path> base_dir,
         const std::string& name) {
        auto s = load(source, std::nullopt, std::nullopt, std::nullopt, base_dir, name);
        py::dict d;
        d["name"] = s->name;
        d["voxels"] = s->volume.voxels;
        d["materials"] = s->volume.materials.size();
        std::size_t patterns = 0;
        for (const auto& set : s->projector.pattern_sets) patterns += set.codes.size();
        d["patterns"] = patterns;
        d["integrator"] = std::string(scene::to_string(s->simulation.integrator));
        return d;
      },
      py::arg("source"), py::kw_only(), py::arg("base_dir") = py::none(),
      py::arg("name") = "<dict>",
      "Loads and validates a scene as load_scene does; returns a summary dict (name, voxels, "
      "materials, patterns, integrator) or raises the same errors.");
}

}  // namespace hcsl::python
