#include "core/errors.hpp"

namespace hcsl {
namespace {
std::string format_config(const std::string& file, int line, const std::string& key,
                          const std::string& message) {
  std::string out = file;
  if (line > 0) out.append(":").append(std::to_string(line));
  out += ": ";
  if (!key.empty()) out += key + ": ";
  return out + message;
}
}  // namespace

ConfigError::ConfigError(std::string file, int line, std::string key_path, std::string message)
    : Error(format_config(file, line, key_path, message)),
      m_file(std::move(file)),
      m_line(line),
      m_key_path(std::move(key_path)),
      m_message(std::move(message)) {}

IoError::IoError(std::string path, std::string message)
    : Error(path + ": " + message), m_path(std::move(path)) {}

}  // namespace hcsl
