#include <doctest/doctest.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using hcsl::ConfigError;
using hcsl::ConfigNode;

using hcsl::test::config_error_of;
using hcsl::test::TempDir;
using hcsl::test::write_text;

namespace {

// Line 12 holds "thickness_mm": "2" inside volume.planes[1].
const char* const kPlanes = R"({
  // a scene
  "volume": {
    "size_mm": 10,
    "planes": [
      {
        "name": "front",
        "thickness_mm": 1.5
      },
      {
        "name": "back",
        "thickness_mm": "2"
      }
    ]
  }
}
)";

}  // namespace

TEST_CASE("config: text with // and /* */ comments parses") {
  const std::string text =
      "// leading line comment\n"                          // 1
      "/* a block comment { \"not\": \"a key\" }\n"        // 2
      "   spanning lines */\n"                             // 3
      "{\n"                                                // 4
      "  \"a\": 1.25, // trailing comment\n"               // 5
      "  /* before a key */ \"b\": \"x // y /* z */\",\n"  // 6
      "  \"c\" /* between */ : /* value */ 7,\n"           // 7
      "  \"d\": [1, /* in an array */ 2,\n"                // 8
      "         3] // end\n"                               // 9
      "}\n"                                                // 10
      "/* trailing */\n";
  auto root = ConfigNode::parse(text, "c.json");
  CHECK(root.number("a") == 1.25);
  CHECK(root.string("b") == "x // y /* z */");
  CHECK(root.integer("c") == 7);
  auto d = root.child("d");
  CHECK(d.as_integers(3) == std::vector<std::int64_t>{1, 2, 3});
  CHECK(d.elements()[2].line() == 9);
  CHECK(root.line_of("a") == 5);
  CHECK(root.line_of("b") == 6);
  CHECK(root.line_of("c") == 7);
  CHECK(root.line_of("d") == 8);
  CHECK(root.file_name() == "c.json");
  CHECK(root.key_path().empty());
  CHECK_NOTHROW(root.reject_unknown_keys());
  // The block comment's fake key is not a key.
  CHECK_FALSE(root.has("not"));
}

TEST_CASE("config: a wrong type names the file, the line and the key path") {
  auto root = ConfigNode::parse(kPlanes, "scenes/x.json");
  auto planes = root.child("volume").child("planes").elements();
  REQUIRE(planes.size() == 2);
  CHECK(planes[0].number("thickness_mm") == 1.5);
  CHECK(planes[1].string("name") == "back");
  CHECK(planes[1].key_path() == "volume.planes[1]");
  CHECK(planes[1].line() == 10);
  CHECK(planes[1].line_of("thickness_mm") == 12);

  auto e = config_error_of([&] { (void)planes[1].number("thickness_mm"); });
  CHECK(std::string(e.what()) ==
        "scenes/x.json:12: volume.planes[1].thickness_mm: expected a number, got a string");
  CHECK(e.file() == "scenes/x.json");
  CHECK(e.line() == 12);
  CHECK(e.key_path() == "volume.planes[1].thickness_mm");
  CHECK(e.message() == "expected a number, got a string");

  // The exact chain of the brief, from a fresh parse.
  auto e2 = config_error_of([&] {
    (void)ConfigNode::parse(kPlanes, "scenes/x.json")
        .child("volume")
        .child("planes")
        .elements()[1]
        .number("thickness_mm");
  });
  CHECK(std::string(e2.what()) ==
        "scenes/x.json:12: volume.planes[1].thickness_mm: expected a number, got a string");

  // Other type errors.
  auto e3 = config_error_of([&] { (void)root.child("volume").string("size_mm"); });
  CHECK(std::string(e3.what()) ==
        "scenes/x.json:4: volume.size_mm: expected a string, got a number");
  auto e4 = config_error_of([&] { (void)root.child("volume").child("planes").number("x"); });
  CHECK(std::string(e4.what()) ==
        "scenes/x.json:5: volume.planes: expected an object, got an array");
  auto e5 = config_error_of([&] { (void)root.child("volume").child("size_mm").elements(); });
  CHECK(std::string(e5.what()) ==
        "scenes/x.json:4: volume.size_mm: expected an array, got a number");
}

TEST_CASE("config: json_type_name") {
  CHECK(hcsl::json_type_name(nlohmann::json(nullptr)) == "null");
  CHECK(hcsl::json_type_name(nlohmann::json::object()) == "an object");
  CHECK(hcsl::json_type_name(nlohmann::json::array()) == "an array");
  CHECK(hcsl::json_type_name(nlohmann::json("s")) == "a string");
  CHECK(hcsl::json_type_name(nlohmann::json(true)) == "a boolean");
  CHECK(hcsl::json_type_name(nlohmann::json(-3)) == "a number");
  CHECK(hcsl::json_type_name(nlohmann::json(3u)) == "a number");
  CHECK(hcsl::json_type_name(nlohmann::json(0.5)) == "a number");
}

TEST_CASE("config: an unknown key is rejected with the closest known key") {
  const std::string text = R"({
  "volume": {
    "planes": [
      { "name": "front", "thickness_mm": 1 },
      {
        "name": "back",
        "thikness_mm": 2
      }
    ]
  }
})";
  SUBCASE("reject_unknown_keys names the typo, its line and the suggestion") {
    auto root = ConfigNode::parse(text, "scenes/x.json");
    for (const auto& plane : root.child("volume").child("planes").elements()) {
      (void)plane.string("name");
      (void)plane.number("thickness_mm", 1.0);  // optional: counts as known even when absent
    }
    auto e = config_error_of([&] { root.reject_unknown_keys(); });
    CHECK(e.file() == "scenes/x.json");
    CHECK(e.line() == 7);
    CHECK(e.key_path() == "volume.planes[1].thikness_mm");
    CHECK(std::string(e.what()).find("did you mean 'thickness_mm'") != std::string::npos);
    CHECK(std::string(e.what()) ==
          "scenes/x.json:7: volume.planes[1].thikness_mm: unknown key (did you mean "
          "'thickness_mm'?); expected one of: name, thickness_mm");
  }
  SUBCASE("a missing required key mentions the close typo found") {
    auto root = ConfigNode::parse(text, "scenes/x.json");
    auto planes = root.child("volume").child("planes").elements();
    CHECK(planes[0].number("thickness_mm") == 1.0);
    auto e = config_error_of([&] { (void)planes[1].number("thickness_mm"); });
    CHECK(e.line() == 5);
    CHECK(e.key_path() == "volume.planes[1]");
    CHECK(std::string(e.what()) ==
          "scenes/x.json:5: volume.planes[1]: missing required key 'thickness_mm' (found "
          "'thikness_mm': a typo?)");
  }
  SUBCASE("the hint of a missing key is the closest key, not the last close one") {
    auto root = ConfigNode::parse(R"({"sise": 1, "type": "box"})", "s.json");
    auto e = config_error_of([&] { (void)root.number("size"); });
    CHECK(e.message() == "missing required key 'size' (found 'sise': a typo?)");
  }
  SUBCASE("no hint when nothing is close") {
    auto root = ConfigNode::parse(R"({"completely_different": 1})", "s.json");
    auto e = config_error_of([&] { (void)root.number("ab"); });
    CHECK(e.message() == "missing required key 'ab'");
    CHECK(e.line() == 1);
  }
  SUBCASE("an unknown key with nothing close gets no suggestion") {
    auto root = ConfigNode::parse("{\n  \"alpha\": 1,\n  \"zzzzzzzz\": 2\n}", "s.json");
    CHECK(root.number("alpha") == 1.0);
    auto e = config_error_of([&] { root.reject_unknown_keys(); });
    CHECK(std::string(e.what()) == "s.json:3: zzzzzzzz: unknown key; expected one of: alpha");
  }
  SUBCASE("all keys read: nothing to reject; untouched objects are not checked") {
    auto root = ConfigNode::parse(R"({"a": 1, "b": {"anything": 2}})", "s.json");
    CHECK(root.number("a") == 1.0);
    CHECK(root.has("b"));
    CHECK_NOTHROW(root.reject_unknown_keys());
    // Once reached, b is checked: it has no known keys.
    (void)root.child("b");
    auto e = config_error_of([&] { root.reject_unknown_keys(); });
    CHECK(e.key_path() == "b.anything");
    CHECK(e.message() == "unknown key");
  }
}

TEST_CASE("config: a duplicated key is an error at its second line") {
  const std::string text =
      "{\n"                        // 1
      "  \"outer\": {\n"           // 2
      "    \"a\": 1,\n"            // 3
      "    \"b\": 2,\n"            // 4
      "    \"a\": 3\n"             // 5
      "  },\n"                     // 6
      "  \"other\": {\"a\": 4}\n"  // 7: same key in another object is fine
      "}\n";
  auto e = config_error_of([&] { (void)ConfigNode::parse(text, "d.json"); });
  CHECK(e.line() == 5);
  CHECK(e.key_path() == "outer.a");
  CHECK(std::string(e.what()) == "d.json:5: outer.a: key appears twice in the same object");

  // The same key in different objects (and in array elements) is not a duplicate.
  CHECK_NOTHROW(
      ConfigNode::parse(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})", "ok.json"));
  // Duplicates inside array elements are found too.
  auto e2 = config_error_of([&] {
    (void)ConfigNode::parse("[\n  {\"x\": 1},\n  {\"x\": 1,\n   \"x\": 2}\n]", "a.json");
  });
  CHECK(e2.line() == 4);
  CHECK(e2.key_path() == "[1].x");
}

TEST_CASE("config: invalid JSON is an error with the right line") {
  SUBCASE("missing comma") {
    auto e = config_error_of(
        [&] { (void)ConfigNode::parse("{\n  \"a\": 1\n  \"b\": 2\n}\n", "bad.json"); });
    CHECK(e.line() == 3);
    CHECK(e.file() == "bad.json");
    CHECK(std::string(e.what()).rfind("bad.json:3: invalid JSON (", 0) == 0);
  }
  SUBCASE("bad literal after comments") {
    auto e = config_error_of([&] {
      (void)ConfigNode::parse("// one\n/* two\n three */\n{\n  \"a\": tru\n}\n", "bad.json");
    });
    CHECK(e.line() == 5);
  }
  SUBCASE("trailing comma") {
    auto e = config_error_of(
        [&] { (void)ConfigNode::parse("{\n  \"a\": 1,\n  \"b\": [1, 2,]\n}\n", "bad.json"); });
    CHECK(e.line() == 3);
  }
  SUBCASE("unterminated string") {
    auto e =
        config_error_of([&] { (void)ConfigNode::parse("{\n\n  \"a\": \"abc\n}\n", "bad.json"); });
    CHECK(e.line() == 3);
  }
  SUBCASE("empty text") {
    auto e = config_error_of([&] { (void)ConfigNode::parse("", "empty.json"); });
    CHECK(e.line() == 1);
    CHECK(e.file() == "empty.json");
  }
  SUBCASE("a number too large for a double is a ConfigError too") {
    auto e = config_error_of(
        [&] { (void)ConfigNode::parse("{\n  \"a\": 1,\n  \"b\": 1e400\n}\n", "big.json"); });
    CHECK(e.line() == 3);
    CHECK(std::string(e.what()).find("1e400") != std::string::npos);
    CHECK(std::string(e.what()).rfind("big.json:3: invalid JSON (", 0) == 0);
  }
}

TEST_CASE("config: integer() accepts integral numbers only") {
  const std::string text = R"({
  "three": 3.0,
  "half": 3.5,
  "plain": 3,
  "negative": -7,
  "text": "3",
  "max": 9223372036854775807,
  "too_big": 18446744073709551615,
  "list": [1, 2.0, 3],
  "mixed": [1, 2.5]
})";
  auto root = ConfigNode::parse(text, "i.json");
  CHECK(root.integer("three") == 3);
  CHECK(root.integer("plain") == 3);
  CHECK(root.integer("negative") == -7);
  CHECK(root.integer("max") == std::numeric_limits<std::int64_t>::max());
  CHECK(root.number("half") == 3.5);
  auto e = config_error_of([&] { (void)root.integer("half"); });
  CHECK(std::string(e.what()) == "i.json:3: half: expected an integer, got 3.5");
  auto e2 = config_error_of([&] { (void)root.integer("text"); });
  CHECK(std::string(e2.what()) == "i.json:6: text: expected an integer, got a string");
  auto e3 = config_error_of([&] { (void)root.integer("too_big"); });
  CHECK(std::string(e3.what()) == "i.json:8: too_big: integer is too large");
  // Just above INT64_MAX: refused too, never wrapped to a negative number.
  auto e3b = config_error_of([&] {
    (void)ConfigNode::parse(R"({"seed": 9223372036854775808})", "s.json").integer("seed");
  });
  CHECK(e3b.message() == "integer is too large");
  CHECK(ConfigNode::parse(R"({"v": -9223372036854775808})", "s.json").integer("v") ==
        std::numeric_limits<std::int64_t>::min());
  CHECK(root.child("list").as_integers() == std::vector<std::int64_t>{1, 2, 3});
  CHECK(root.child("list").as_numbers(3) == std::vector<double>{1.0, 2.0, 3.0});
  auto e4 = config_error_of([&] { (void)root.child("mixed").as_integers(); });
  CHECK(e4.key_path() == "mixed[1]");
  CHECK(e4.message() == "expected an integer, got 2.5");
  auto e5 = config_error_of([&] { (void)root.child("mixed").as_numbers(3); });
  CHECK(std::string(e5.what()) ==
        "i.json:10: mixed: expected an array of 3 numbers, got 2 elements");
  auto e6 = config_error_of([&] { (void)root.child("list").as_integers(2); });
  CHECK(e6.message() == "expected an array of 2 integers, got 3 elements");
  CHECK(root.child("three").as_integer() == 3);
  CHECK(root.child("half").as_number() == 3.5);
}

TEST_CASE("config: range-checked getters state the range") {
  const std::string text = R"({
  "p": 0.25,
  "q": 1.5,
  "n": 7,
  "m": 3
})";
  auto root = ConfigNode::parse(text, "r.json");
  CHECK(root.number_in("p", 0.0, 1.0) == 0.25);
  CHECK(root.number_in("p", 0.25, 0.25) == 0.25);  // inclusive
  auto e = config_error_of([&] { (void)root.number_in("q", 0.0, 1.0); });
  CHECK(std::string(e.what()) == "r.json:3: q: expected a number in [0, 1], got 1.5");
  CHECK(e.line() == 3);
  CHECK(e.key_path() == "q");
  CHECK(root.integer_in("m", 3, 3) == 3);
  CHECK(root.integer_in("n", 1, 10) == 7);
  auto e2 = config_error_of([&] { (void)root.integer_in("n", 1, 5); });
  CHECK(std::string(e2.what()) == "r.json:4: n: expected an integer in [1, 5], got 7");
  auto e3 = config_error_of([&] { (void)root.number_in("p", 0.5, 2.5); });
  CHECK(e3.message() == "expected a number in [0.5, 2.5], got 0.25");
  // Fallbacks when absent, the range check when present.
  CHECK(root.number_in("absent", 0.0, 1.0, 0.5) == 0.5);
  CHECK(root.integer_in("absent", 1, 5, 4) == 4);
  CHECK(root.integer_in("n", 1, 10, 4) == 7);
  auto e4 = config_error_of([&] { (void)root.integer_in("n", 1, 5, 4); });
  CHECK(e4.message() == "expected an integer in [1, 5], got 7");
  // A float that is integral is fine for integer_in; one that is not is refused.
  CHECK_THROWS_AS((void)root.integer_in("p", 0, 1), ConfigError);
}

TEST_CASE("config: choice lists the choices") {
  auto root = ConfigNode::parse("{\n  \"mode\": \"fast\",\n  \"n\": 1\n}", "m.json");
  CHECK(root.choice("mode", {"slow", "fast"}) == "fast");
  auto e = config_error_of([&] { (void)root.choice("mode", {"slow", "exact"}); });
  CHECK(std::string(e.what()) == "m.json:2: mode: expected one of 'slow', 'exact', got 'fast'");
  CHECK(root.choice("absent", {"a", "b"}, "b") == "b");
  CHECK(root.choice("mode", {"fast", "b"}, "b") == "fast");
  auto e2 = config_error_of([&] { (void)root.choice("mode", {"a"}, "a"); });
  CHECK(e2.message() == "expected one of 'a', got 'fast'");
  auto e3 = config_error_of([&] { (void)root.choice("n", {"a"}); });
  CHECK(e3.message() == "expected a string, got a number");
  CHECK(e3.line() == 3);
}

TEST_CASE("config: booleans, defaults and optional children") {
  const std::string text = R"({
  "on": true,
  "off": false,
  "word": "true",
  "x": 2,
  "name": "n",
  "opt": {
    "v": 4.5
  },
  "null_value": null
})";
  auto root = ConfigNode::parse(text, "b.json");
  CHECK(root.boolean("on") == true);
  CHECK(root.boolean("off") == false);
  CHECK(root.boolean("off", true) == false);
  CHECK(root.boolean("absent", true) == true);
  CHECK(root.boolean("absent", false) == false);
  auto e = config_error_of([&] { (void)root.boolean("word"); });
  CHECK(std::string(e.what()) == "b.json:4: word: expected true or false, got a string");
  auto e2 = config_error_of([&] { (void)root.boolean("null_value"); });
  CHECK(e2.message() == "expected true or false, got null");

  CHECK(root.number("absent", 2.5) == 2.5);
  CHECK(root.number("x", 2.5) == 2.0);
  CHECK(root.integer("absent", 9) == 9);
  CHECK(root.integer("x", 9) == 2);
  CHECK(root.string("absent", "dflt") == "dflt");
  CHECK(root.string("name", "dflt") == "n");
  CHECK_FALSE(root.has("absent"));
  CHECK(root.has("x"));
  auto e3 = config_error_of([&] { (void)root.number("absent"); });
  CHECK(e3.message() == "missing required key 'absent'");

  auto opt = root.optional_child("opt");
  REQUIRE(opt.has_value());
  CHECK(opt->is_object());
  CHECK(opt->key_path() == "opt");
  CHECK(opt->line() == 7);
  CHECK(opt->number("v") == 4.5);
  CHECK(opt->line_of("v") == 8);
  CHECK_FALSE(root.optional_child("missing").has_value());
  CHECK(root.child("name").is_string());
  CHECK(root.child("name").as_string() == "n");
  CHECK(root.child("on").as_boolean());
  CHECK_FALSE(root.child("x").is_array());
  CHECK(root.child("x").json() == nlohmann::json(2));

  // Everything was asked for (the word "true" and null included), so nothing is unknown.
  CHECK_NOTHROW(root.reject_unknown_keys());
}

TEST_CASE("config: reject_unknown_keys reaches optional children") {
  auto root = ConfigNode::parse("{\n  \"opt\": {\n    \"v\": 1,\n    \"vv\": 2\n  }\n}", "o.json");
  auto opt = root.optional_child("opt");
  REQUIRE(opt);
  CHECK(opt->number("v") == 1.0);
  auto e = config_error_of([&] { root.reject_unknown_keys(); });
  CHECK(std::string(e.what()) ==
        "o.json:4: opt.vv: unknown key (did you mean 'v'?); expected one of: v");
}

TEST_CASE("config: fail and fail_key") {
  auto root = ConfigNode::parse("{\n  \"a\": {\n    \"b\": 1\n  }\n}", "f.json");
  auto a = root.child("a");
  auto e = config_error_of([&] { a.fail("bad object"); });
  CHECK(std::string(e.what()) == "f.json:2: a: bad object");
  auto e2 = config_error_of([&] { a.fail_key("b", "bad member"); });
  CHECK(std::string(e2.what()) == "f.json:3: a.b: bad member");
  auto e3 = config_error_of([&] { a.fail_key("zz", "absent member"); });
  CHECK(std::string(e3.what()) == "f.json:2: a.zz: absent member");  // the object's line
  auto e4 = config_error_of([&] { root.fail("root problem"); });
  CHECK(std::string(e4.what()) == "f.json:1: root problem");
}

TEST_CASE("config: load_file") {
  TempDir dir;
  SUBCASE("a missing path is an IoError naming the path") {
    fs::path missing = dir.path / "no-such-dir" / "scene.json";
    try {
      (void)ConfigNode::load_file(missing);
      FAIL("expected hcsl::IoError");
    } catch (const hcsl::IoError& e) {
      CHECK(e.path() == missing.string());
      CHECK(std::string(e.what()).find(missing.string()) != std::string::npos);
      CHECK(std::string(e.what()) == missing.string() + ": file not found");
    }
  }
  SUBCASE("a directory is an IoError") {
    CHECK_THROWS_AS((void)ConfigNode::load_file(dir.path), hcsl::IoError);
  }
  SUBCASE("a file reads, and its path names the errors") {
    fs::path file = dir.path / "scene.json";
    write_text(file, "{\n  // comment\n  \"a\": \"x\"\n}\n");
    auto root = ConfigNode::load_file(file);
    CHECK(root.file_name() == file.string());
    auto e = config_error_of([&] { (void)root.number("a"); });
    CHECK(std::string(e.what()) == file.string() + ":3: a: expected a number, got a string");
  }
  SUBCASE("invalid JSON in a file is a ConfigError naming the file") {
    fs::path file = dir.path / "bad.json";
    write_text(file, "{\n  \"a\": [1, 2\n}\n");
    auto e = config_error_of([&] { (void)ConfigNode::load_file(file); });
    CHECK(e.file() == file.string());
    CHECK(e.line() == 3);
  }
}
