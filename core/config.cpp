#include "core/config.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/json_lines.hpp"

namespace hcsl {

struct ConfigSource {
  std::string name;
  nlohmann::json document;
  JsonLineIndex lines;
  // Each object reached through a getter -> its key path and the keys asked for (present or
  // not). Only objects here are checked for unknown keys. Keyed by the object itself: a key
  // path is ambiguous ("a.b" is also the member "a.b" of the root) and may not resolve back.
  struct Asked {
    std::string path;
    std::set<std::string> keys;
  };
  std::map<const nlohmann::json*, Asked> asked;
  void reach(const nlohmann::json* object, const std::string& path) {
    asked.try_emplace(object, Asked{path, {}});
  }
};

std::string json_type_name(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::boolean:
      return "a boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string join(const std::set<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// The parser quotes the token it stopped at, which may be megabytes long: keep messages to one
// readable line.
std::string bounded(const std::string& message) {
  constexpr std::size_t kMax = 300;
  if (message.size() <= kMax) return message;
  return message.substr(0, kMax) + "... (" + std::to_string(message.size() - kMax) +
         " more characters)";
}

std::string format_number(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

}  // namespace

ConfigNode::ConfigNode(std::shared_ptr<ConfigSource> source, const nlohmann::json* value,
                       std::string path)
    : m_source(std::move(source)), m_value(value), m_path(std::move(path)) {}

ConfigNode ConfigNode::load_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw IoError(path.string(), "file not found");
  if (std::filesystem::is_directory(path, ec))
    throw IoError(path.string(), "is a directory, expected a JSON file");
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > kMaxConfigFileBytes)
    throw IoError(path.string(), "is " + std::to_string(bytes) +
                                     " bytes; a JSON configuration file may have at most " +
                                     std::to_string(kMaxConfigFileBytes) + " bytes");
  return parse(read_text_file(path), path.string());
}

ConfigNode ConfigNode::parse(const std::string& text, const std::string& name) {
  auto source = std::make_shared<ConfigSource>();
  source->name = name;
  // The line index first: it refuses deep nesting before anything walks the document.
  source->lines = index_json_lines(text);
  if (source->lines.too_deep_line > 0)
    throw ConfigError(name, source->lines.too_deep_line, "",
                      "nesting deeper than " + std::to_string(kMaxJsonNesting) + " levels");
  try {
    source->document = nlohmann::json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line 3, column 5: ..."
    auto colon = what.find("parse error");
    std::string message = colon == std::string::npos ? what : what.substr(colon);
    throw ConfigError(name, line_of_offset(text, e.byte > 0 ? e.byte - 1 : 0), "",
                      "invalid JSON (" + bounded(message) + ")");
  } catch (const nlohmann::json::exception& e) {
    // e.g. out_of_range.406 "number overflow parsing '1e400'": no position, so find the token.
    std::string what = e.what();
    auto bracket = what.find("] ");
    std::string message = bracket == std::string::npos ? what : what.substr(bracket + 2);
    auto open = message.find('\''), close = message.rfind('\'');
    std::size_t at = open != std::string::npos && close > open
                         ? text.find(message.substr(open + 1, close - open - 1))
                         : std::string::npos;
    throw ConfigError(name, at == std::string::npos ? 0 : line_of_offset(text, at), "",
                      "invalid JSON (" + bounded(message) + ")");
  }
  if (!source->lines.duplicate_key_path.empty())
    throw ConfigError(name, source->lines.duplicate_line, source->lines.duplicate_key_path,
                      "key appears twice in the same object");
  const nlohmann::json* root = &source->document;
  return ConfigNode(std::move(source), root, "");
}

const std::string& ConfigNode::file_name() const {
  return m_source->name;
}

int ConfigNode::line() const {
  return m_source->lines.line(m_path);
}

int ConfigNode::line_of(const std::string& key) const {
  const int line = m_source->lines.line(append_key(m_path, key));
  return line > 0 ? line : this->line();
}

void ConfigNode::fail(const std::string& message) const {
  throw ConfigError(m_source->name, line(), m_path, message);
}

void ConfigNode::fail_key(const std::string& key, const std::string& message) const {
  throw ConfigError(m_source->name, line_of(key), append_key(m_path, key), message);
}

void ConfigNode::require_object() const {
  if (!m_value->is_object()) fail("expected an object, got " + json_type_name(*m_value));
}

void ConfigNode::note_key(const std::string& key) const {
  m_source->reach(m_value, m_path);
  m_source->asked.at(m_value).keys.insert(key);
}

bool ConfigNode::has(const std::string& key) const {
  require_object();
  note_key(key);
  return m_value->contains(key);
}

const nlohmann::json& ConfigNode::member(const std::string& key) const {
  return m_value->at(key);
}

ConfigNode ConfigNode::member_node(const std::string& key) const {
  if (!has(key)) {
    std::string hint;
    std::size_t best_distance = 4;
    for (const auto& item : m_value->items())
      if (std::size_t d = edit_distance(item.key(), key); d < best_distance)
        best_distance = d, hint = " (found '" + item.key() + "': a typo?)";
    fail("missing required key '" + key + "'" + hint);
  }
  return ConfigNode(m_source, &member(key), append_key(m_path, key));
}

ConfigNode ConfigNode::child(const std::string& key) const {
  ConfigNode node = member_node(key);
  if (node.m_value->is_object())
    m_source->reach(node.m_value, node.m_path);  // checked for unknowns
  return node;
}

std::optional<ConfigNode> ConfigNode::optional_child(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

bool ConfigNode::is_object() const {
  return m_value->is_object();
}
bool ConfigNode::is_array() const {
  return m_value->is_array();
}
bool ConfigNode::is_string() const {
  return m_value->is_string();
}

double ConfigNode::as_number() const {
  if (!m_value->is_number()) fail("expected a number, got " + json_type_name(*m_value));
  double v = m_value->get<double>();
  if (!std::isfinite(v)) fail("expected a finite number");
  return v;
}

std::int64_t ConfigNode::as_integer() const {
  // Unsigned first: nlohmann's is_number_integer() is true for unsigned values too.
  if (m_value->is_number_unsigned()) {
    auto u = m_value->get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(INT64_MAX)) fail("integer is too large");
    return static_cast<std::int64_t>(u);
  }
  if (m_value->is_number_integer()) return m_value->get<std::int64_t>();
  if (m_value->is_number_float()) {
    double v = m_value->get<double>();
    if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9.0e15)
      return static_cast<std::int64_t>(v);
    fail("expected an integer, got " + format_number(v));
  }
  fail("expected an integer, got " + json_type_name(*m_value));
}

std::string ConfigNode::as_string() const {
  if (!m_value->is_string()) fail("expected a string, got " + json_type_name(*m_value));
  return m_value->get<std::string>();
}

bool ConfigNode::as_boolean() const {
  if (!m_value->is_boolean()) fail("expected true or false, got " + json_type_name(*m_value));
  return m_value->get<bool>();
}

std::vector<ConfigNode> ConfigNode::elements() const {
  if (!m_value->is_array()) fail("expected an array, got " + json_type_name(*m_value));
  std::vector<ConfigNode> out;
  out.reserve(m_value->size());
  for (std::size_t i = 0; i < m_value->size(); ++i) {
    ConfigNode node(m_source, &(*m_value)[i], append_index(m_path, i));
    if (node.m_value->is_object()) m_source->reach(node.m_value, node.m_path);
    out.push_back(std::move(node));
  }
  return out;
}

std::vector<double> ConfigNode::as_numbers(std::size_t expected_size) const {
  auto items = elements();
  if (expected_size && items.size() != expected_size)
    fail("expected an array of " + std::to_string(expected_size) + " numbers, got " +
         std::to_string(items.size()) + " elements");
  std::vector<double> out;
  for (const auto& item : items) out.push_back(item.as_number());
  return out;
}

std::vector<std::int64_t> ConfigNode::as_integers(std::size_t expected_size) const {
  auto items = elements();
  if (expected_size && items.size() != expected_size)
    fail("expected an array of " + std::to_string(expected_size) + " integers, got " +
         std::to_string(items.size()) + " elements");
  std::vector<std::int64_t> out;
  for (const auto& item : items) out.push_back(item.as_integer());
  return out;
}

double ConfigNode::number(const std::string& key) const {
  return member_node(key).as_number();
}
double ConfigNode::number(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}
std::int64_t ConfigNode::integer(const std::string& key) const {
  return member_node(key).as_integer();
}
std::int64_t ConfigNode::integer(const std::string& key, std::int64_t fallback) const {
  return has(key) ? integer(key) : fallback;
}
bool ConfigNode::boolean(const std::string& key) const {
  return member_node(key).as_boolean();
}
bool ConfigNode::boolean(const std::string& key, bool fallback) const {
  return has(key) ? boolean(key) : fallback;
}
std::string ConfigNode::string(const std::string& key) const {
  return member_node(key).as_string();
}
std::string ConfigNode::string(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string ConfigNode::choice(const std::string& key,
                               const std::vector<std::string>& choices) const {
  std::string value = string(key);
  if (std::find(choices.begin(), choices.end(), value) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "'" : ", '") + c + "'";
    fail_key(key, "expected one of " + list + ", got '" + value + "'");
  }
  return value;
}

std::string ConfigNode::choice(const std::string& key, const std::vector<std::string>& choices,
                               const std::string& fallback) const {
  return has(key) ? choice(key, choices) : fallback;
}

double ConfigNode::number_in(const std::string& key, double lo, double hi) const {
  double v = number(key);
  if (v < lo || v > hi)
    fail_key(key, "expected a number in [" + format_number(lo) + ", " + format_number(hi) +
                      "], got " + format_number(v));
  return v;
}

double ConfigNode::number_in(const std::string& key, double lo, double hi, double fallback) const {
  return has(key) ? number_in(key, lo, hi) : fallback;
}

std::int64_t ConfigNode::integer_in(const std::string& key, std::int64_t lo,
                                    std::int64_t hi) const {
  std::int64_t v = integer(key);
  if (v < lo || v > hi)
    fail_key(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "], got " + std::to_string(v));
  return v;
}

std::int64_t ConfigNode::integer_in(const std::string& key, std::int64_t lo, std::int64_t hi,
                                    std::int64_t fallback) const {
  return has(key) ? integer_in(key, lo, hi) : fallback;
}

void ConfigNode::reject_unknown_keys() const {
  // In key path order (objects sharing a path: by address), so the first unknown key reported
  // is stable.
  std::vector<std::pair<const nlohmann::json*, const ConfigSource::Asked*>> objects;
  for (const auto& [object, asked] : m_source->asked) objects.emplace_back(object, &asked);
  std::sort(objects.begin(), objects.end(), [](const auto& a, const auto& b) {
    return a.second->path != b.second->path ? a.second->path < b.second->path : a.first < b.first;
  });
  for (const auto& [object, asked] : objects) {
    const std::string& object_path = asked->path;
    const std::set<std::string>& known = asked->keys;
    if (!object->is_object()) continue;
    for (const auto& item : object->items()) {
      if (known.count(item.key())) continue;
      std::string best;
      std::size_t best_distance = 4;
      for (const auto& k : known) {
        std::size_t d = edit_distance(item.key(), k);
        if (d < best_distance) best_distance = d, best = k;
      }
      std::string message = "unknown key";
      if (!best.empty()) message += " (did you mean '" + best + "'?)";
      if (!known.empty()) message += "; expected one of: " + join(known);
      std::string path = append_key(object_path, item.key());
      throw ConfigError(m_source->name, m_source->lines.line(path), path, message);
    }
  }
}

}  // namespace hcsl
