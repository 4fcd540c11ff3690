// Conversions at the Python edge: JSON <-> Python objects, paths, and numpy arrays over hcsl's
// images and grids.
// Layouts (C order, no stride tricks):
//   Image (row-major, data[row * width + col])     -> float32 array of shape (height, width)
//   DenseGrid (x fastest, i + nx (j + ny k))       -> float32 array of shape (nz, ny, nx):
//                                                     a[k, j, i] is voxel (i, j, k)
// *_view functions share memory with the C++ object: the array's base is `owner`, the Python
// object that keeps the C++ data alive, and the view is read-only (the C++ side owns it).
// *_copy / *_from_array copy.
#pragma once

#include <filesystem>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <nlohmann/json.hpp>

#include "core/image.hpp"
#include "scene/volume.hpp"

namespace hcsl::python {

namespace py = pybind11;

// JSON text through Python's json module: numbers keep every bit (both sides round-trip
// doubles exactly); NaN/Inf become null on the way in (nlohmann's dump).
py::object json_to_python(const nlohmann::json& value);
nlohmann::json python_to_json(const py::handle& value);

// A str or an os.PathLike (os.fspath); TypeError otherwise.
std::filesystem::path to_path(const py::handle& value);
bool is_path_like(const py::handle& value);

py::array_t<float> image_view(const Image& image, const py::handle& owner);
py::array_t<float> grid_view(const scene::DenseGrid& grid, const py::handle& owner);
py::array_t<float> image_copy(const Image& image);
// A stack of equal-size images as one (count, height, width) array (a copy).
py::array_t<float> images_copy(const std::vector<Image>& images);
// One image from a 2-D array; a stack from a 3-D array (or a sequence of 2-D arrays). Copies;
// any real dtype is converted to float32. ValueError naming `what` for a wrong shape.
Image image_from_array(const py::handle& array, const std::string& what);
std::vector<Image> images_from_array(const py::handle& arrays, const std::string& what);
// A 3-D (nz, ny, nx) array as a DenseGrid (a copy).
scene::DenseGrid grid_from_array(const py::handle& array, const std::string& what);

}  // namespace hcsl::python
