// Typed errors of hcsl. Each `hcsl` command catches hcsl::Error once, prints what() as one line
// and exits non-zero. Messages are complete sentences a user can act on.
#pragma once

#include <stdexcept>
#include <string>

namespace hcsl {

// Base of every error hcsl throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A configuration file (scene, capture.json, ...) is wrong. what() reads
// "FILE:LINE: KEY.PATH: MESSAGE" (line 0 = unknown, then "FILE: KEY.PATH: MESSAGE").
class ConfigError : public Error {
 public:
  ConfigError(std::string file, int line, std::string key_path, std::string message);
  const std::string& file() const { return m_file; }
  int line() const { return m_line; }
  const std::string& key_path() const { return m_key_path; }
  const std::string& message() const { return m_message; }

 private:
  std::string m_file;
  int m_line;
  std::string m_key_path;
  std::string m_message;
};

// Reading or writing a file failed. what() reads "PATH: MESSAGE".
class IoError : public Error {
 public:
  IoError(std::string path, std::string message);
  const std::string& path() const { return m_path; }

 private:
  std::string m_path;
};

// A value is out of its valid range (not tied to a file).
class ValueError : public Error {
 public:
  using Error::Error;
};

}  // namespace hcsl
