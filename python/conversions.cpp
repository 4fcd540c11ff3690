#include "python/conversions.hpp"

#include <string>

#include "core/errors.hpp"

namespace hcsl::python {

py::object json_to_python(const nlohmann::json& value) {
  static py::object* loads = new py::object(py::module_::import("json").attr("loads"));
  return (*loads)(value.dump());
}

nlohmann::json python_to_json(const py::handle& value) {
  static py::object* dumps = new py::object(py::module_::import("json").attr("dumps"));
  return nlohmann::json::parse((*dumps)(value).cast<std::string>());
}

bool is_path_like(const py::handle& value) {
  return py::isinstance<py::str>(value) || py::hasattr(value, "__fspath__");
}

std::filesystem::path to_path(const py::handle& value) {
  if (!is_path_like(value)) throw py::type_error("expected a str or an os.PathLike path");
  static py::object* fspath = new py::object(py::module_::import("os").attr("fspath"));
  return std::filesystem::path((*fspath)(value).cast<std::string>());
}

py::array_t<float> image_view(const Image& image, const py::handle& owner) {
  py::array_t<float> a(
      {static_cast<py::ssize_t>(image.height), static_cast<py::ssize_t>(image.width)},
      image.data.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array_t<float> grid_view(const scene::DenseGrid& grid, const py::handle& owner) {
  py::array_t<float> a(
      {static_cast<py::ssize_t>(grid.size[2]), static_cast<py::ssize_t>(grid.size[1]),
       static_cast<py::ssize_t>(grid.size[0])},
      grid.values.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array_t<float> image_copy(const Image& image) {
  py::array_t<float> a(
      {static_cast<py::ssize_t>(image.height), static_cast<py::ssize_t>(image.width)});
  std::copy(image.data.begin(), image.data.end(), a.mutable_data());
  return a;
}

py::array_t<float> images_copy(const std::vector<Image>& images) {
  const int h = images.empty() ? 0 : images[0].height;
  const int w = images.empty() ? 0 : images[0].width;
  py::array_t<float> a({static_cast<py::ssize_t>(images.size()), static_cast<py::ssize_t>(h),
                        static_cast<py::ssize_t>(w)});
  float* out = a.mutable_data();
  const std::size_t n = static_cast<std::size_t>(h) * static_cast<std::size_t>(w);
  for (std::size_t f = 0; f < images.size(); ++f) {
    if (images[f].width != w || images[f].height != h)
      throw ValueError("images of different sizes cannot be stacked");
    std::copy(images[f].data.begin(), images[f].data.end(), out + f * n);
  }
  return a;
}

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

FloatArray as_float_array(const py::handle& value, const std::string& what) {
  try {
    return FloatArray::ensure(value);
  } catch (const py::error_already_set&) {
    throw ValueError(what + ": expected an array of numbers");
  }
}

}  // namespace

Image image_from_array(const py::handle& array, const std::string& what) {
  FloatArray a = as_float_array(array, what);
  if (!a || a.ndim() != 2)
    throw ValueError(what + ": expected a 2-D array (height, width), got " +
                     (a ? std::to_string(a.ndim()) + " dimensions" : std::string("no array")));
  Image image(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::copy(a.data(), a.data() + a.size(), image.data.begin());
  return image;
}

std::vector<Image> images_from_array(const py::handle& arrays, const std::string& what) {
  std::vector<Image> images;
  if (py::isinstance<py::list>(arrays) || py::isinstance<py::tuple>(arrays)) {
    std::size_t i = 0;
    for (auto item : arrays)
      images.push_back(image_from_array(item, what + "[" + std::to_string(i++) + "]"));
    return images;
  }
  FloatArray a = as_float_array(arrays, what);
  if (!a || a.ndim() != 3)
    throw ValueError(what + ": expected a 3-D array (count, height, width), got " +
                     (a ? std::to_string(a.ndim()) + " dimensions" : std::string("no array")));
  const std::size_t n = static_cast<std::size_t>(a.shape(1) * a.shape(2));
  for (py::ssize_t f = 0; f < a.shape(0); ++f) {
    Image image(static_cast<int>(a.shape(2)), static_cast<int>(a.shape(1)));
    std::copy(a.data() + static_cast<std::size_t>(f) * n,
              a.data() + static_cast<std::size_t>(f + 1) * n, image.data.begin());
    images.push_back(std::move(image));
  }
  return images;
}

scene::DenseGrid grid_from_array(const py::handle& array, const std::string& what) {
  FloatArray a = as_float_array(array, what);
  if (!a || a.ndim() != 3)
    throw ValueError(what + ": expected a 3-D array (nz, ny, nx), got " +
                     (a ? std::to_string(a.ndim()) + " dimensions" : std::string("no array")));
  scene::DenseGrid grid(
      {static_cast<int>(a.shape(2)), static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0))});
  std::copy(a.data(), a.data() + a.size(), grid.values.begin());
  return grid;
}

}  // namespace hcsl::python
