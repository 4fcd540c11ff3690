#include "study/key_path.hpp"

#include <cstdlib>

#include "core/errors.hpp"

namespace hcsl::study {

namespace {

std::vector<std::string> split(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (parts.back().empty())
      throw ValueError("key path '" + path + "': empty segment (expected \"a.b.c\")");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

void set_at(nlohmann::json& node, const std::vector<std::string>& parts, std::size_t i,
            const std::string& path, const nlohmann::json& value) {
  const std::string& key = parts[i];
  const bool last = i + 1 == parts.size();
  auto descend = [&](nlohmann::json& child) {
    if (last)
      child = value;
    else
      set_at(child, parts, i + 1, path, value);
  };
  if (key == "*") {
    if (!(node.is_array() || node.is_object()) || node.empty())
      throw ValueError("key path '" + path + "': '*' needs a non-empty list or object there");
    for (auto& child : node) descend(child);
    return;
  }
  if (node.is_array()) {
    if (!is_index(key))
      throw ValueError("key path '" + path + "': '" + key +
                       "' is not an index into the list there (expected 0, 1, ... or *)");
    const auto index = std::strtoull(key.c_str(), nullptr, 10);
    if (index >= node.size())
      throw ValueError("key path '" + path + "': index " + key + " names nothing (the list has " +
                       std::to_string(node.size()) + " elements)");
    descend(node[index]);
    return;
  }
  if (node.is_null()) node = nlohmann::json::object();
  if (!node.is_object())
    throw ValueError("key path '" + path + "': '" + key + "' names nothing (the value there is " +
                     std::string(node.type_name()) + ", not an object)");
  descend(node[key]);
}

}  // namespace

KeyPath parse_key_path(const std::string& path) {
  const auto parts = split(path);
  KeyPath k;
  k.path = path;
  auto rest_after = [&](std::size_t n) {
    std::string r;
    for (std::size_t i = n; i < parts.size(); ++i) r += (r.empty() ? "" : ".") + parts[i];
    return r;
  };
  if (parts.size() == 1 && parts[0] == "scene") {
    k.target = KeyTarget::kSceneFile;
  } else if (parts[0] == "solver") {
    if (parts.size() != 2)
      throw ValueError("key path '" + path + "': expected solver.KEY (one key, e.g. solver.name)");
    k.target = KeyTarget::kSolver;
    k.rest = parts[1];
  } else if (parts.size() > 2 && parts[0] == "projector" && parts[1] == "design") {
    k.target = KeyTarget::kProjectorDesign;
    k.rest = rest_after(2);
  } else {
    k.target = KeyTarget::kScene;
    k.rest = path;
  }
  return k;
}

void set_key_path(nlohmann::json& document, const std::string& path, const nlohmann::json& value) {
  set_at(document, split(path), 0, path, value);
}

std::string value_text(const nlohmann::json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

std::string changes_label(const Changes& changes) {
  std::string out;
  for (const auto& [k, v] : changes) {
    if (!out.empty()) out += ", ";
    out.append(k).append("=").append(value_text(v));
  }
  return out;
}

}  // namespace hcsl::study
