#include "python/config_input.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "core/atomic_file.hpp"
#include "python/conversions.hpp"

namespace fs = std::filesystem;
namespace py = pybind11;

namespace hcsl::python {

namespace {

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  if (from.empty()) return text;
  for (std::size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

}  // namespace

ConfigInput::ConfigInput(const py::handle& source, const std::optional<fs::path>& base_dir,
                         std::string name)
    : m_name(std::move(name)) {
  if (!py::isinstance<py::dict>(source)) {
    if (!is_path_like(source))
      throw py::type_error("expected a path (str or os.PathLike) or a dict, got " +
                           py::str(py::type::of(source)).cast<std::string>());
    m_path = to_path(source);
    return;
  }
  m_from_dict = true;
  const std::string text =
      py::module_::import("json").attr("dumps")(source, py::arg("indent") = 2).cast<std::string>() +
      "\n";
  fs::path dir;
  if (base_dir) {
    dir = *base_dir;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw IoError(dir.string(), "base_dir: not a directory");
  } else {
    std::string pattern = (fs::temp_directory_path() / "hcsl-dict-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw IoError(pattern,
                    std::string("cannot create a temporary directory: ") + std::strerror(errno));
    m_temp_dir = dir = pattern;
  }
  std::string file = (dir / ".hcsl-dict-XXXXXX.json").string();
  int fd = mkstemps(file.data(), 5);
  if (fd < 0) {
    if (!m_temp_dir.empty()) fs::remove_all(m_temp_dir);
    throw IoError(file, std::string("cannot create a temporary file: ") + std::strerror(errno));
  }
  close(fd);
  m_path = file;
  try {
    write_text_file(m_path, text);
  } catch (...) {
    std::error_code ec;
    fs::remove(m_path, ec);
    if (!m_temp_dir.empty()) fs::remove_all(m_temp_dir, ec);
    throw;
  }
}

ConfigInput::~ConfigInput() {
  if (!m_from_dict) return;
  std::error_code ec;
  fs::remove(m_path, ec);
  if (!m_temp_dir.empty()) fs::remove_all(m_temp_dir, ec);
}

void ConfigInput::rethrow_named(const ConfigError& e) const {
  if (!m_from_dict || e.file() != m_path.string()) throw e;
  throw ConfigError(m_name, e.line(), e.key_path(),
                    replace_all(e.message(), m_path.string(), m_name));
}

void ConfigInput::rethrow_named(const IoError& e) const {
  if (!m_from_dict || e.path() != m_path.string()) throw e;
  throw IoError(m_name, replace_all(std::string(e.what()).substr(e.path().size() + 2),
                                    m_path.string(), m_name));
}

}  // namespace hcsl::python
