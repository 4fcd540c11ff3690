// Reading JSON configuration files (scene files, capture.json) with typed getters that name the
// file, the line and the key path in every error, and that reject unknown keys:
//   scenes/x.json:12: volume.planes[1].thickness_mm: expected a number, got a string
// Usage: auto root = ConfigNode::load_file(path); ... read everything ...;
// root.reject_unknown_keys(); Every key asked for (even an optional one that was absent) counts as
// known for its object.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hcsl {

// Largest configuration file load_file reads (64 MiB; shipped scenes are a few KB). Larger files
// are refused before they are read, so a wrong file cannot exhaust memory.
inline constexpr std::uintmax_t kMaxConfigFileBytes = 64u << 20;

struct ConfigSource;  // the parsed document, its line index and the keys asked for

class ConfigNode {
 public:
  // Parses a file (comments allowed). Throws IoError when unreadable or larger than
  // kMaxConfigFileBytes, ConfigError (with line) when it is not valid JSON, has a duplicated
  // key or nests arrays/objects deeper than kMaxJsonNesting levels. Messages are one line of
  // at most a few hundred characters, whatever the input.
  static ConfigNode load_file(const std::filesystem::path& path);
  // Parses text; `name` stands for the file name in messages.
  static ConfigNode parse(const std::string& text, const std::string& name);

  // -- objects --------------------------------------------------------------------------------
  bool has(const std::string& key) const;
  ConfigNode child(const std::string& key) const;  // required; any JSON type
  std::optional<ConfigNode> optional_child(const std::string& key) const;

  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  std::int64_t integer(const std::string& key) const;
  std::int64_t integer(const std::string& key, std::int64_t fallback) const;
  bool boolean(const std::string& key) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  // A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::vector<std::string>& choices) const;
  std::string choice(const std::string& key, const std::vector<std::string>& choices,
                     const std::string& fallback) const;

  // Range-checked getters: [lo, hi] inclusive; the message states the range.
  double number_in(const std::string& key, double lo, double hi) const;
  double number_in(const std::string& key, double lo, double hi, double fallback) const;
  std::int64_t integer_in(const std::string& key, std::int64_t lo, std::int64_t hi) const;
  std::int64_t integer_in(const std::string& key, std::int64_t lo, std::int64_t hi,
                          std::int64_t fallback) const;

  // -- this node's own value ------------------------------------------------------------------
  bool is_object() const;
  bool is_array() const;
  bool is_string() const;
  double as_number() const;
  std::int64_t as_integer() const;
  std::string as_string() const;
  bool as_boolean() const;
  // Elements of an array node (error if not an array).
  std::vector<ConfigNode> elements() const;
  // Fixed-length number arrays, e.g. [nx, ny, nz].
  std::vector<double> as_numbers(std::size_t expected_size = 0) const;
  std::vector<std::int64_t> as_integers(std::size_t expected_size = 0) const;

  const nlohmann::json& json() const { return *m_value; }
  const std::string& key_path() const { return m_path; }
  const std::string& file_name() const;
  int line() const;
  // Line of a member key of this object (this node's line if the key is absent).
  int line_of(const std::string& key) const;

  // Throws ConfigError for this node, or for its member `key`.
  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail_key(const std::string& key, const std::string& message) const;

  // Walks every object reached through this document's getters and throws ConfigError for the
  // first member that no getter asked for, suggesting the closest known key.
  void reject_unknown_keys() const;

 private:
  ConfigNode(std::shared_ptr<ConfigSource> source, const nlohmann::json* value, std::string path);
  const nlohmann::json& member(const std::string& key) const;  // requires has(key)
  void note_key(const std::string& key) const;
  ConfigNode member_node(const std::string& key) const;
  void require_object() const;

  std::shared_ptr<ConfigSource> m_source;
  const nlohmann::json* m_value;
  std::string m_path;
};

// "a number", "a string", "an object", ... for messages.
std::string json_type_name(const nlohmann::json& value);

}  // namespace hcsl
