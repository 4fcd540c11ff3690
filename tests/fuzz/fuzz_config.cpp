// Fuzz target: the JSON configuration reader (core/config.hpp). Parses the input as a config
// file, then walks the whole document with the typed getters (each key read as one of: a number,
// a number or integer in a range, an integer, a boolean, a string, a choice; objects and arrays
// as children and elements, arrays also as number arrays), asks for a missing key (the typo
// hint), and finishes with
// reject_unknown_keys(), which re-finds each object reached.
#include <cstdint>
#include <string>

#include "core/config.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using hcsl::ConfigNode;

template <typename F>
void getter(std::size_t size, F&& f) {
  hcsl::fuzz::refused_only_by_hcsl_error(size, f);
}

void walk(const ConfigNode& node, std::size_t size, int depth) {
  if (depth > 512) return;  // the harness' own recursion; deeper nesting is the parser's
  if (node.is_object()) {
    std::vector<std::string> keys;
    for (const auto& item : node.json().items()) keys.push_back(item.key());
    // One getter per key (which one: from the key and the depth, so every getter is tried
    // across inputs): a refusal is an exception, and exceptions dominate the cost of a run.
    for (const auto& key : keys) {
      switch ((key.size() + static_cast<std::size_t>(depth)) % 8) {
        case 0:
          getter(size, [&] { node.number(key, 0.0); });
          break;
        case 1:
          getter(size, [&] { node.number_in(key, -1.0, 1.0, 0.0); });
          break;
        case 2:
          getter(size, [&] { node.integer(key, 0); });
          break;
        case 3:
          getter(size, [&] { node.integer_in(key, -1000, 1000, 0); });
          break;
        case 4:
          getter(size, [&] { node.boolean(key, false); });
          break;
        case 5:
          getter(size, [&] { node.string(key, ""); });
          break;
        case 6:
          getter(size, [&] { node.choice(key, {"x", "y", "z"}, "x"); });
          break;
        default:
          (void)node.line_of(key);
          break;
      }
      if (node.json().at(key).is_structured())
        getter(size, [&] { walk(node.child(key), size, depth + 1); });
    }
    if (depth <= 1) {
      getter(size, [&] { node.child("voxel_size_mm"); });  // absent or present: hint path
      getter(size, [&] { node.optional_child("materials"); });
    }
  } else if (node.is_array()) {
    getter(size, [&] {
      for (const auto& element : node.elements()) walk(element, size, depth + 1);
    });
    if (depth % 2)
      getter(size, [&] { node.as_numbers(3); });
    else
      getter(size, [&] { node.as_integers(); });
  } else {
    switch (depth % 4) {
      case 0:
        getter(size, [&] { node.as_number(); });
        break;
      case 1:
        getter(size, [&] { node.as_integer(); });
        break;
      case 2:
        getter(size, [&] { node.as_string(); });
        break;
      default:
        getter(size, [&] { node.as_boolean(); });
        break;
    }
  }
  if (depth == 0) getter(size, [&] { node.number("version"); });  // "expected an object"?
  (void)node.line();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hcsl::fuzz::refused_only_by_hcsl_error(size, [&] {
    ConfigNode root = ConfigNode::parse(text, "fuzz.json");
    walk(root, size, 0);
    root.reject_unknown_keys();
  });
  return 0;
}
