// The JSON line index and the limits of ConfigNode::parse/load_file on hostile text: deep
// nesting, huge tokens, huge files. Every check states the exact line or bound expected.
#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/json_lines.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using hcsl::ConfigNode;
using hcsl::index_json_lines;
using hcsl::kMaxJsonNesting;
using hcsl::test::config_error_of;

namespace {

// `depth` nested arrays around `inner`, one bracket per line: bracket d (1-based) on line d.
std::string nested_arrays(int depth, const std::string& inner = "0") {
  std::string text;
  for (int d = 0; d < depth; ++d) text += "[\n";
  text += inner;
  for (int d = 0; d < depth; ++d) text += "]";
  return text;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

TEST_CASE("json_lines: lines of keys and elements, nested and escaped") {
  const std::string text =
      "{\n"                                // 1
      "  \"volume\": {\n"                  // 2
      "    \"planes\": [\n"                // 3
      "      {\"name\": \"a\"},\n"         // 4
      "      {\n"                          // 5
      "        \"thickness_mm\": 2\n"      // 6
      "      }\n"                          // 7
      "    ]\n"                            // 8
      "  },\n"                             // 9
      "  \"a.b\": {\"c[0]\": [[1], [2,\n"  // 10
      "   3]]},\n"                         // 11
      "  \"q\\\"u\\u00e9\": 1\n"           // 12
      "}\n";
  const auto index = index_json_lines(text);
  CHECK(index.line("") == 1);
  CHECK(index.line("volume") == 2);
  CHECK(index.line("volume.planes") == 3);
  CHECK(index.line("volume.planes[0]") == 4);
  CHECK(index.line("volume.planes[0].name") == 4);
  CHECK(index.line("volume.planes[1]") == 5);
  CHECK(index.line("volume.planes[1].thickness_mm") == 6);
  // Keys holding '.' and '[' are found by backtracking over the possible splits.
  CHECK(index.line("a.b") == 10);
  CHECK(index.line("a.b.c[0]") == 10);
  CHECK(index.line("a.b.c[0][1][1]") == 11);
  // Escapes decode as the parser decodes them.
  CHECK(index.line("q\"u\xc3\xa9") == 12);
  CHECK(index.line("volume.planes[2]") == 0);
  CHECK(index.line("nope") == 0);
  CHECK(index.duplicate_key_path.empty());
  CHECK(index.too_deep_line == 0);
  // One node per value: root, volume, planes, 2 planes, name, thickness, a.b, c[0], [1], 1,
  // [2, 3], 2, 3, q"ue = 15.
  CHECK(index.size() == 15);
}

TEST_CASE("json_lines: a duplicate key deep inside is found with its full path and line") {
  const auto index = index_json_lines("{\"a\": [{}, {\"b\": {\"x\": 1,\n\"x\": 2}}]}");
  CHECK(index.duplicate_key_path == "a[1].b.x");
  CHECK(index.duplicate_line == 2);
  CHECK(index.line("a[1].b.x") == 2);  // the parser keeps the last value; so does the index
}

TEST_CASE("json_lines: 256 levels are indexed, level 257 stops the scan at its line") {
  const auto ok = index_json_lines(nested_arrays(kMaxJsonNesting));
  CHECK(ok.too_deep_line == 0);
  CHECK(ok.size() == static_cast<std::size_t>(kMaxJsonNesting) + 1);  // the arrays and the 0
  std::string deepest;
  for (int d = 1; d < kMaxJsonNesting; ++d) deepest += "[0]";
  CHECK(ok.line(deepest) == kMaxJsonNesting);
  CHECK(ok.line(deepest + "[0]") == kMaxJsonNesting + 1);  // the 0, on the line after the last [

  const auto deep = index_json_lines(nested_arrays(kMaxJsonNesting + 1));
  CHECK(deep.too_deep_line == kMaxJsonNesting + 1);
}

TEST_CASE("json_lines: memory is one node per value, whatever the depth") {
  // 256 levels of objects with 1000-character keys around 20 000 elements: storing each
  // element's full key path would take 256 000 * 20 000 bytes (5 GB); the index holds one node
  // per value.
  const std::string key(1000, 'k');
  std::string text;
  for (int d = 0; d < kMaxJsonNesting - 1; ++d) text += "{\"" + key + "\":";
  text += "[";
  for (int i = 0; i < 20000; ++i) text += i ? ",0" : "0";
  text += "]";
  for (int d = 0; d < kMaxJsonNesting - 1; ++d) text += "}";
  const auto start = std::chrono::steady_clock::now();
  const auto index = index_json_lines(text);
  CHECK(seconds_since(start) < 5.0);
  CHECK(index.too_deep_line == 0);
  CHECK(index.size() == 1 + static_cast<std::size_t>(kMaxJsonNesting - 1) + 20000);
  std::string path = key;
  for (int d = 1; d < kMaxJsonNesting - 1; ++d) path += "." + key;
  CHECK(index.line(path + "[19999]") == 1);
}

TEST_CASE("config: 100 000 nested arrays are refused at the first bracket too deep") {
  // The defect: 200 KB of '[' crashed `hcsl simulate` (recursion, memory ~ depth^2).
  const auto start = std::chrono::steady_clock::now();
  auto e = config_error_of([] { (void)ConfigNode::parse(nested_arrays(100000), "deep.json"); });
  CHECK(seconds_since(start) < 5.0);
  CHECK(std::string(e.what()) == "deep.json:257: nesting deeper than 256 levels");
  CHECK(e.line() == kMaxJsonNesting + 1);

  // Objects count too: 300 nested {"a": ...} on one line.
  std::string objects;
  for (int d = 0; d < 300; ++d) objects += "{\"a\":";
  objects += "1" + std::string(300, '}');
  CHECK(std::string(config_error_of([&] { (void)ConfigNode::parse(objects, "o.json"); }).what()) ==
        "o.json:1: nesting deeper than 256 levels");
  // Unbalanced: 100 000 '[' and nothing else is refused the same way, before the parser.
  CHECK(std::string(config_error_of([] {
                      (void)ConfigNode::parse(std::string(100000, '['), "open.json");
                    }).what()) == "open.json:1: nesting deeper than 256 levels");
  // Exactly 256 levels parse.
  CHECK_NOTHROW((void)ConfigNode::parse(nested_arrays(kMaxJsonNesting), "ok.json"));
}

TEST_CASE("config: parse errors on huge tokens are one bounded line") {
  // An unterminated 10 MB string and a 1 MB number: nlohmann quotes the token it stopped at.
  const std::string unterminated = "{\"a\": \"" + std::string(10u << 20, 'x');
  auto e1 = config_error_of([&] { (void)ConfigNode::parse(unterminated, "s.json"); });
  const std::string w1 = e1.what();
  CHECK(w1.rfind("s.json:1: invalid JSON (", 0) == 0);
  CHECK(w1.size() < 400);
  CHECK(w1.find('\n') == std::string::npos);

  const std::string big_number = "{\"a\": 1" + std::string(1u << 20, '0') + "e400000}";
  auto e2 = config_error_of([&] { (void)ConfigNode::parse(big_number, "n.json"); });
  const std::string w2 = e2.what();
  CHECK(w2.rfind("n.json:", 0) == 0);
  CHECK(w2.find("invalid JSON") != std::string::npos);
  CHECK(w2.size() < 400);
}

TEST_CASE("config: load_file refuses a file over 64 MiB before reading it") {
  hcsl::test::TempDir dir;
  const fs::path path = dir.path / "huge.json";
  hcsl::test::write_text(path, "{}");
  fs::resize_file(path, hcsl::kMaxConfigFileBytes + 1);  // sparse: costs no disk
  try {
    (void)ConfigNode::load_file(path);
    FAIL("expected IoError");
  } catch (const hcsl::IoError& e) {
    CHECK(std::string(e.what()) == path.string() + ": is 67108865 bytes; a JSON configuration " +
                                       "file may have at most 67108864 bytes");
  }
}
