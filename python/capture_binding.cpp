// hcsl.read_capture, hcsl.make_capture, hcsl.write_capture and the Capture object
// (core/capture.hpp; docs/capture-format.md).
#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <optional>

#include <pybind11/stl.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "python/bindings.hpp"
#include "python/conversions.hpp"
#include "scene/vdb_io.hpp"

namespace fs = std::filesystem;

namespace hcsl::python {

TempDirectory::TempDirectory() {
  std::string pattern = (fs::temp_directory_path() / "hcsl-python-XXXXXX").string();
  if (!mkdtemp(pattern.data()))
    throw IoError(pattern,
                  std::string("cannot create a temporary directory: ") + std::strerror(errno));
  path = pattern;
}

TempDirectory::~TempDirectory() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

Image CaptureObject::frame(std::size_t i) const {
  if (i >= capture.frames.size())
    throw py::index_error("frame " + std::to_string(i) + " of " +
                          std::to_string(capture.frames.size()));
  if (!frames.empty()) return frames[i];
  if (simulation) return simulation->frames.frames[i];
  return load_capture_frame(capture, i);
}

std::vector<Image> CaptureObject::all_frames() const {
  std::vector<Image> out;
  for (std::size_t i = 0; i < capture.frames.size(); ++i) out.push_back(frame(i));
  return out;
}

namespace {

// Every dark frame file of a capture, in the order make_capture and write_capture take arrays:
// the capture-level ones, then each set's in set order.
std::vector<std::string> dark_files(const Capture& c) {
  std::vector<std::string> files = c.dark_frames;
  for (const auto& set : c.pattern_sets)
    files.insert(files.end(), set.dark_frames.begin(), set.dark_frames.end());
  return files;
}

void write_image(const fs::path& path, const Image& image) {
  fs::create_directories(path.parent_path());
  if (path.extension() == ".png")
    write_png(path, image, 16);
  else
    write_exr(path, image);
}

void copy_capture_file(const fs::path& from, const fs::path& to) {
  fs::create_directories(to.parent_path());
  std::error_code ec;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw IoError(from.string(), "cannot copy to " + to.string() + ": " + ec.message());
}

// A file name from a dict, relative and inside the capture (before anything is written there).
fs::path inside(const fs::path& dir, const std::string& file, const std::string& key) {
  const fs::path rel(file);
  bool escapes = rel.empty() || rel.is_absolute();
  for (const auto& part : rel) escapes = escapes || part == "..";
  if (escapes)
    throw ConfigError("<dict>", 0, key,
                      "expected a file name inside the capture directory, got '" + file + "'");
  return dir / rel;
}

void check_count(std::size_t have, std::size_t want, const std::string& what) {
  if (have != want)
    throw ValueError(what + ": the capture lists " + std::to_string(want) + ", got " +
                     std::to_string(have) + " arrays");
}

}  // namespace

void write_capture_directory(const CaptureObject& c, const fs::path& dir, bool overwrite) {
  if (c.simulation && c.frames.empty() && c.dark_frames.empty()) {
    twin::write_simulated_capture(*c.simulation->scene, c.simulation->frames, dir, overwrite);
    return;
  }
  StagedDirectory staged(dir, overwrite);
  const fs::path& out = staged.staging();
  for (std::size_t i = 0; i < c.capture.frames.size(); ++i)
    write_image(out / c.capture.frames[i].file, c.frame(i));
  const auto darks = dark_files(c.capture);
  for (std::size_t d = 0; d < darks.size(); ++d) {
    if (!c.dark_frames.empty()) {
      write_image(out / darks[d], c.dark_frames[d]);
    } else if (c.simulation) {
      const auto& sim = c.simulation->frames;
      for (std::size_t k = 0; k < sim.dark_frame_files.size(); ++k)
        if (sim.dark_frame_files[k] == darks[d]) write_image(out / darks[d], sim.dark_frames[k]);
    } else {
      copy_capture_file(c.capture.directory / darks[d], out / darks[d]);
    }
  }
  for (const auto& flat : c.capture.flat_frames)
    copy_capture_file(c.capture.directory / flat, out / flat);
  if (c.capture.ground_truth) {
    const fs::path truth = out / c.capture.ground_truth->file;
    if (c.simulation) {
      std::vector<scene::NamedGrid> grids;
      for (const auto& g : c.simulation->scene->volume.materials)
        grids.push_back({g.material.name, &g.density});
      fs::create_directories(truth.parent_path());
      scene::write_vdb(truth, grids, c.simulation->scene->volume.voxel_size_mm);
    } else {
      copy_capture_file(c.capture.directory / c.capture.ground_truth->file, truth);
    }
  }
  write_capture_json(out, c.capture);
  staged.commit();
}

namespace {

std::shared_ptr<CaptureObject> read(const py::handle& dir) {
  const fs::path path = to_path(dir);
  auto c = std::make_shared<CaptureObject>();
  c->capture = read_capture(path);
  c->on_disk = true;
  return c;
}

// A capture from its capture.json content and the frames as arrays: written to a private
// temporary directory and read back, so it is validated exactly as a capture on disk is.
std::shared_ptr<CaptureObject> make(const py::dict& description, const py::handle& frames,
                                    const py::handle& dark_frames) {
  // The text json.dumps(description, indent=2) writes: error lines are lines of it.
  const std::string text = py::module_::import("json")
                               .attr("dumps")(description, py::arg("indent") = 2)
                               .cast<std::string>();
  nlohmann::json json = nlohmann::json::parse(text);
  std::vector<Image> images = images_from_array(frames, "frames");
  std::vector<Image> darks;
  if (!dark_frames.is_none()) darks = images_from_array(dark_frames, "dark_frames");
  auto temp = std::make_shared<TempDirectory>();
  const fs::path dir = temp->path / "capture";
  fs::create_directories(dir);
  const std::string name = "<dict>";
  try {
    if (!json.is_object() || !json.contains("frames") || !json["frames"].is_array())
      throw ConfigError(name, 0, "frames", "expected an array of frame entries");
    check_count(images.size(), json["frames"].size(), "frames");
    for (std::size_t i = 0; i < images.size(); ++i) {
      const auto& entry = json["frames"][i];
      if (!entry.is_object() || !entry.contains("file") || !entry["file"].is_string())
        throw ConfigError(name, 0, "frames[" + std::to_string(i) + "].file", "expected a string");
      write_image(
          inside(dir, entry["file"].get<std::string>(), "frames[" + std::to_string(i) + "].file"),
          images[i]);
    }
    write_text_file(dir / "capture.json", text + "\n");
    // Dark frames, named as capture.json lists them (capture level, then set by set).
    std::vector<std::string> files;
    if (json.contains("dark_frames") && json["dark_frames"].is_array())
      for (const auto& f : json["dark_frames"])
        if (f.is_string()) files.push_back(f.get<std::string>());
    if (json.contains("pattern_sets") && json["pattern_sets"].is_array())
      for (const auto& set : json["pattern_sets"])
        if (set.is_object() && set.contains("dark_frames") && set["dark_frames"].is_array())
          for (const auto& f : set["dark_frames"])
            if (f.is_string()) files.push_back(f.get<std::string>());
    if (!darks.empty() || !files.empty()) check_count(darks.size(), files.size(), "dark_frames");
    for (std::size_t d = 0; d < darks.size(); ++d)
      write_image(inside(dir, files[d], "dark_frames"), darks[d]);
    auto c = std::make_shared<CaptureObject>();
    c->capture = read_capture(dir);
    c->on_disk = true;
    c->temp = temp;
    return c;
  } catch (const ConfigError& e) {
    const std::string file = e.file() == (dir / "capture.json").string() ? name : e.file();
    throw ConfigError(file, e.line(), e.key_path(), e.message());
  }
}

py::dict pattern_set_dict(const PatternSet& set) {
  py::dict d;
  d["name"] = set.name;
  d["stripes"] = set.stripes;
  py::array_t<std::uint8_t> codes(
      {static_cast<py::ssize_t>(set.codes.size()), static_cast<py::ssize_t>(set.stripes)});
  std::uint8_t* out = codes.mutable_data();
  for (const auto& code : set.codes) out = std::copy(code.begin(), code.end(), out);
  d["codes"] = codes;
  d["band_nm"] = py::make_tuple(set.band_min_nm, set.band_max_nm);
  d["exposure_s"] = set.exposure_s;
  d["dn_per_unit_scattering_depth"] = set.dn_per_unit_scattering_depth;
  d["dark_frames"] = set.dark_frames;
  return d;
}

}  // namespace

void bind_capture(py::module_& m) {
  py::class_<CaptureObject, std::shared_ptr<CaptureObject>> cls(
      m, "Capture",
      "A capture (docs/capture-format.md): read from a directory (frames loaded on demand), a "
      "simulation's (frames in memory), or built by make_capture. frame(i) of an in-memory "
      "capture is a read-only view; of a capture on disk a fresh array. frames and dark_frames "
      "are (count, height, width) float32 copies.");
  cls.def_property_readonly("directory",
                            [](const CaptureObject& c) -> py::object {
                              if (!c.on_disk) return py::none();
                              return py::str(c.capture.directory.string());
                            })
      .def_property_readonly("frame_count",
                             [](const CaptureObject& c) { return c.capture.frames.size(); })
      .def(
          "frame",
          [](py::object self, std::size_t i) -> py::array_t<float> {
            const auto& c = self.cast<const CaptureObject&>();
            if (i < c.capture.frames.size() && c.frames.empty() && c.simulation)
              return image_view(c.simulation->frames.frames[i], self);
            if (i < c.frames.size()) return image_view(c.frames[i], self);
            Image image;
            {
              py::gil_scoped_release release;
              image = c.frame(i);
            }
            return image_copy(image);
          },
          py::arg("index"), "frame i in DN, (height, width) float32")
      .def_property_readonly("frames",
                             [](const CaptureObject& c) {
                               std::vector<Image> all;
                               {
                                 py::gil_scoped_release release;
                                 all = c.all_frames();
                               }
                               return images_copy(all);
                             })
      .def_property_readonly(
          "dark_frames",
          [](const CaptureObject& c) {
            std::vector<Image> all;
            const auto files = dark_files(c.capture);
            if (!c.dark_frames.empty()) {
              all = c.dark_frames;
            } else if (c.simulation) {
              all = c.simulation->frames.dark_frames;
            } else {
              py::gil_scoped_release release;
              for (const auto& f : files) all.push_back(load_capture_image(c.capture, f));
            }
            return images_copy(all);
          },
          "every dark frame (the capture's, then each set's), (count, height, width) copies")
      .def_property_readonly("frame_info",
                             [](const CaptureObject& c) {
                               py::list out;
                               for (const auto& f : c.capture.frames) {
                                 py::dict d;
                                 d["file"] = f.file;
                                 d["set"] = f.set;
                                 d["pattern"] = f.pattern;
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("pattern_sets",
                             [](const CaptureObject& c) {
                               py::list out;
                               for (const auto& s : c.capture.pattern_sets)
                                 out.append(pattern_set_dict(s));
                               return out;
                             })
      .def_property_readonly(
          "voxels", [](const CaptureObject& c) { return c.capture.geometry.volume_voxels; })
      .def_property_readonly(
          "version", [](const CaptureObject& c) { return capture_format_version(c.capture); })
      .def(
          "to_dict",
          [](const CaptureObject& c) {
            TempDirectory temp;
            write_capture_json(temp.path, c.capture);
            return json_to_python(
                nlohmann::json::parse(read_text_file(temp.path / "capture.json")));
          },
          "capture.json's content as a dict (what write() would write)")
      .def(
          "with_frames",
          [](const CaptureObject& c, const py::handle& frames, const py::handle& dark_frames) {
            auto out = std::make_shared<CaptureObject>(c);
            out->frames = images_from_array(frames, "frames");
            check_count(out->frames.size(), c.capture.frames.size(), "frames");
            if (!dark_frames.is_none()) {
              out->dark_frames = images_from_array(dark_frames, "dark_frames");
              check_count(out->dark_frames.size(), dark_files(c.capture).size(), "dark_frames");
            }
            return out;
          },
          py::arg("frames"), py::arg("dark_frames") = py::none(),
          "A copy of this capture with its frames (and dark frames) replaced by arrays (copied).")
      .def(
          "write",
          [](const CaptureObject& c, const py::handle& dir, bool overwrite) {
            const fs::path path = to_path(dir);
            py::gil_scoped_release release;
            write_capture_directory(c, path, overwrite);
          },
          py::arg("directory"), py::kw_only(), py::arg("overwrite") = false,
          "Writes the capture directory atomically (a simulation's exactly as hcsl simulate).");

  m.def("read_capture", &read, py::arg("directory"),
        "read_capture(directory) -> Capture: reads and validates capture.json (frames are "
        "loaded when asked for).");
  m.def("make_capture", &make, py::arg("description"), py::arg("frames"),
        py::arg("dark_frames") = py::none(),
        "make_capture(description, frames, dark_frames=None) -> Capture: a capture from "
        "capture.json's content (a dict) and the frames as a (count, height, width) array, "
        "validated as read_capture validates (errors name '<dict>'). Kept in a private "
        "temporary directory while the Capture lives.");
  m.def(
      "write_capture",
      [](const py::handle& dir, std::shared_ptr<CaptureObject> c, bool overwrite) {
        const fs::path path = to_path(dir);
        py::gil_scoped_release release;
        write_capture_directory(*c, path, overwrite);
      },
      py::arg("directory"), py::arg("capture"), py::kw_only(), py::arg("overwrite") = false,
      "write_capture(directory, capture, overwrite=False): capture.write(directory).");
  m.def(
      "read_volume",
      [](const py::handle& file) {
        const fs::path path = to_path(file);
        std::vector<std::pair<std::string, scene::DenseGrid>> grids;
        {
          py::gil_scoped_release release;
          for (const auto& name : scene::vdb_grid_names(path)) {
            const auto info = scene::vdb_grid_info(path, name);
            grids.emplace_back(name,
                               scene::read_vdb_grid(path, name, info.voxels, info.voxel_size_mm));
          }
        }
        py::dict out;
        for (auto& [name, grid] : grids) {
          auto owner = std::make_unique<scene::DenseGrid>(std::move(grid));
          const scene::DenseGrid* g = owner.get();
          py::capsule base(owner.release(),
                           [](void* p) { delete static_cast<scene::DenseGrid*>(p); });
          out[py::str(name)] = grid_view(*g, base);
        }
        return out;
      },
      py::arg("path"),
      "read_volume(path) -> dict grid name -> float32 array (nz, ny, nx) of a .vdb file "
      "(volume.vdb, truth.vdb); read-only arrays owning their data (no further copy).");
}

}  // namespace hcsl::python
