// Where each value of a JSON text sits: key path -> line number, for error messages that name
// "file:line". nlohmann-json 3.11 keeps no positions, so this light scanner walks the same text
// (comments allowed) once. It also reports duplicate keys, which the parser would silently merge.
#pragma once

#include <map>
#include <string>

namespace hcsl {

struct JsonLineIndex {
  // Key path ("volume.planes[1].thickness_mm"; "" is the root) -> 1-based line of the member's
  // key (objects) or of the element's first character (arrays).
  std::map<std::string, int> line_of;
  // First duplicated key path and its line, if any (empty when there is none).
  std::string duplicate_key_path;
  int duplicate_line = 0;
};

// Builds the index. The text is assumed to parse as JSON with comments; on malformed text the
// index is simply incomplete (the parser reports the real error).
JsonLineIndex index_json_lines(const std::string& text);

// 1-based line of a byte offset in text.
int line_of_offset(const std::string& text, std::size_t offset);

// Joins key paths: append_key("a", "b") = "a.b", append_index("a", 2) = "a[2]".
std::string append_key(const std::string& path, const std::string& key);
std::string append_index(const std::string& path, std::size_t index);

}  // namespace hcsl
