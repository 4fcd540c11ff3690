// A configuration given from Python either as a path or as a dict (the parsed JSON of a scene,
// projector or sweep file). The library reads configuration files only, so a dict is written as
// JSON text (json.dumps(d, indent=2): line N of an error is line N of that text) to a private
// temporary file that is removed when the ConfigInput goes away. Relative file names inside the
// dict (a .vdb grid, a projector design, codes_file) resolve against `base_dir`: the temporary
// file is created there (a hidden .hcsl-dict-*.json, removed at once), else in a private
// temporary directory, where relative names find nothing.
// Errors about the temporary file are re-raised naming `name` instead (default "<dict>"), so a
// dict's error reads "<dict>:12: volume.voxels: ...".
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>

#include "core/errors.hpp"

namespace hcsl::python {

class ConfigInput {
 public:
  ConfigInput(const pybind11::handle& source, const std::optional<std::filesystem::path>& base_dir,
              std::string name);
  ~ConfigInput();
  ConfigInput(const ConfigInput&) = delete;
  ConfigInput& operator=(const ConfigInput&) = delete;

  const std::filesystem::path& path() const { return m_path; }
  bool from_dict() const { return m_from_dict; }
  // The name a Scene or report should carry: the file, or `name` for a dict.
  std::string display_name() const { return m_from_dict ? m_name : m_path.string(); }
  // Runs f(path()) and re-raises errors about the temporary file under display_name().
  template <class F>
  auto load(F&& f) const {
    try {
      return f(m_path);
    } catch (const ConfigError& e) {
      rethrow_named(e);
    } catch (const IoError& e) {
      rethrow_named(e);
    }
  }

 private:
  [[noreturn]] void rethrow_named(const ConfigError& e) const;
  [[noreturn]] void rethrow_named(const IoError& e) const;

  std::filesystem::path m_path;
  std::filesystem::path m_temp_dir;  // created by us, removed with the file
  std::string m_name;
  bool m_from_dict = false;
};

}  // namespace hcsl::python
