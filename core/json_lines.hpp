// Where each value of a JSON text sits: key path -> line number, for error messages that name
// "file:line". nlohmann-json 3.11 keeps no positions, so this light scanner walks the same text
// (comments allowed) once. It also reports duplicate keys, which the parser would silently merge,
// and nesting deeper than kMaxJsonNesting levels, which hcsl refuses.
//
// Cost: one pass, no recursion, memory linear in the text size. The index is a tree of nodes
// (one per value), each stored once with its parent, its line and its own key or index; a key
// path is never stored whole, so deep nesting costs no more than flat text of the same size.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace hcsl {

// Deepest nesting of arrays/objects a configuration file may have ("[[1]]" is 2 levels).
inline constexpr int kMaxJsonNesting = 256;

class JsonLineIndex {
 public:
  // 1-based line of the value at `path` ("volume.planes[1].thickness_mm"; "" is the root): the
  // line of the member's key (objects) or of the element's first character (arrays). 0 when the
  // path is not in the text.
  int line(std::string_view path) const;

  // First duplicated key path and its line, if any (empty when there is none).
  std::string duplicate_key_path;
  int duplicate_line = 0;
  // Line of the first bracket that opens nesting level kMaxJsonNesting + 1 (0 when none). The
  // scan stops there, so the index is then incomplete.
  int too_deep_line = 0;

  // Number of values indexed (the root included).
  std::size_t size() const { return m_line.size(); }

 private:
  friend class JsonLineScanner;
  // Node id of the child of `parent` named by `component` ('.' + key or '[' + index), or -1.
  int child(int parent, std::string_view component) const;
  // Finds `path` below `node`; backtracks over keys that contain '.' or '['.
  int find(int node, std::string_view path) const;

  std::vector<int> m_line;  // node id -> line
  // (parent id as 4 bytes) + component -> node id
  std::unordered_map<std::string, int> m_children;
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
