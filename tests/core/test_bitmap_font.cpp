#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "core/bitmap_font.hpp"
#include "core/errors.hpp"

using hcsl::font_has_glyph;
using hcsl::glyph_dot;
using hcsl::kGlyphColumns;
using hcsl::kGlyphRows;
using hcsl::text_covers;

namespace {

using Pattern = std::array<std::string, kGlyphRows>;

const std::string kCharset = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 -.,:/+=()!?%";

// The glyph as 7 strings of '#' (set) and '.' (clear), top row first.
Pattern glyph_pattern(char c) {
  Pattern pattern;
  for (int row = 0; row < kGlyphRows; ++row) {
    for (int column = 0; column < kGlyphColumns; ++column) {
      pattern[static_cast<std::size_t>(row)] += glyph_dot(c, column, row) ? '#' : '.';
    }
  }
  return pattern;
}

void check_pattern(char c, const Pattern& expected) {
  CAPTURE(c);
  const Pattern actual = glyph_pattern(c);
  for (std::size_t row = 0; row < expected.size(); ++row) {
    CAPTURE(row);
    CHECK(actual[row] == expected[row]);
  }
}

}  // namespace

TEST_CASE("bitmap font: C, E and V have the expected dots") {
  check_pattern('C', {".###.",  //
                      "#...#",  //
                      "#....",  //
                      "#....",  //
                      "#....",  //
                      "#...#",  //
                      ".###."});
  check_pattern('E', {"#####",  //
                      "#....",  //
                      "#....",  //
                      "####.",  //
                      "#....",  //
                      "#....",  //
                      "#####"});
  check_pattern('V', {"#...#",  //
                      "#...#",  //
                      "#...#",  //
                      "#...#",  //
                      "#...#",  //
                      ".#.#.",  //
                      "..#.."});
}

TEST_CASE("bitmap font: a few more letters and digits") {
  check_pattern('A', {".###.", "#...#", "#...#", "#...#", "#####", "#...#", "#...#"});
  check_pattern('S', {".####", "#....", "#....", ".###.", "....#", "....#", "####."});
  check_pattern('0', {".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."});
  check_pattern('7', {"#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."});
  // HD44780 A00 0x25, drawn by the confusion-matrix PNGs (nn/confusion).
  check_pattern('%', {"##...", "##..#", "...#.", "..#..", ".#...", "#..##", "...##"});
}

TEST_CASE("bitmap font: coverage of the character set") {
  for (const char c : kCharset) {
    CAPTURE(c);
    CHECK(font_has_glyph(c));
  }
  for (char c = 'a'; c <= 'z'; ++c) {
    CAPTURE(c);
    REQUIRE(font_has_glyph(c));
    const char upper = static_cast<char>(c - 'a' + 'A');
    CHECK(glyph_pattern(c) == glyph_pattern(upper));
  }
  for (const char c : {'#', '@', '_', '~', '\n', '\0', '*', ';'}) {
    CAPTURE(static_cast<int>(c));
    CHECK_FALSE(font_has_glyph(c));
  }
}

TEST_CASE("bitmap font: every glyph but space has dots") {
  for (const char c : kCharset) {
    CAPTURE(c);
    int set = 0;
    for (int row = 0; row < kGlyphRows; ++row) {
      for (int column = 0; column < kGlyphColumns; ++column) set += glyph_dot(c, column, row);
    }
    if (c == ' ') {
      CHECK(set == 0);
    } else {
      CHECK(set > 0);
    }
  }
}

TEST_CASE("bitmap font: all glyphs are pairwise distinct") {
  std::set<Pattern> seen;
  for (const char c : kCharset) {
    CAPTURE(c);
    CHECK(seen.insert(glyph_pattern(c)).second);
  }
  CHECK(seen.size() == kCharset.size());
}

TEST_CASE("bitmap font: unknown characters and bad dots throw ValueError") {
  CHECK_THROWS_AS(glyph_dot('#', 0, 0), hcsl::ValueError);
  CHECK_THROWS_WITH_AS(glyph_dot('@', 0, 0), doctest::Contains("'@'"), hcsl::ValueError);
  CHECK_THROWS_WITH_AS(glyph_dot('\t', 0, 0), doctest::Contains("0x09"), hcsl::ValueError);
  CHECK_THROWS_AS(glyph_dot('A', 5, 0), hcsl::ValueError);
  CHECK_THROWS_AS(glyph_dot('A', -1, 0), hcsl::ValueError);
  CHECK_THROWS_AS(glyph_dot('A', 0, 7), hcsl::ValueError);
  CHECK_THROWS_AS(glyph_dot('A', 0, -1), hcsl::ValueError);
  CHECK_THROWS_WITH_AS(text_covers("A#B", 0.5, 0.5), doctest::Contains("'#'"), hcsl::ValueError);
  // Even where the point is outside the box.
  CHECK_THROWS_AS(text_covers("A#B", -10.0, -10.0), hcsl::ValueError);
}

TEST_CASE("bitmap font: text_covers lays out CV") {
  const std::string text = "CV";
  // C: left stroke at column 0 rows 1..5, corners clear.
  CHECK(text_covers(text, 0.5, 3.5));
  CHECK(text_covers(text, 0.0, 1.0));
  CHECK(text_covers(text, 0.999, 5.999));
  CHECK_FALSE(text_covers(text, 0.5, 0.5));
  CHECK_FALSE(text_covers(text, 0.5, 6.5));
  CHECK(text_covers(text, 2.5, 0.5));
  CHECK_FALSE(text_covers(text, 4.5, 3.5));
  CHECK(text_covers(text, 4.5, 1.5));
  // The gap column u in [5, 6) is never set.
  for (double v = 0.05; v < 7.0; v += 0.1) {
    for (double u = 5.0; u < 6.0; u += 0.1) {
      CAPTURE(u);
      CAPTURE(v);
      CHECK_FALSE(text_covers(text, u, v));
    }
  }
  // V starts at u = 6: column 0 set in rows 0..4, the point at the bottom centre.
  CHECK(text_covers(text, 6.5, 0.5));
  CHECK(text_covers(text, 6.5, 4.5));
  CHECK_FALSE(text_covers(text, 6.5, 5.5));
  CHECK(text_covers(text, 7.5, 5.5));
  CHECK(text_covers(text, 8.5, 6.5));
  CHECK_FALSE(text_covers(text, 8.5, 5.5));
  CHECK(text_covers(text, 10.5, 0.5));
  CHECK(text_covers(text, 10.999, 4.5));
  // Every dot of the box agrees with glyph_dot.
  for (int column = 0; column < 11; ++column) {
    for (int row = 0; row < kGlyphRows; ++row) {
      CAPTURE(column);
      CAPTURE(row);
      const double u = column + 0.5;
      const double v = row + 0.5;
      const bool expected = column < 5   ? glyph_dot('C', column, row)
                            : column < 6 ? false
                                         : glyph_dot('V', column - 6, row);
      CHECK(text_covers(text, u, v) == expected);
    }
  }
  // Outside the 11 x 7 box.
  CHECK_FALSE(text_covers(text, 11.0, 0.5));
  CHECK_FALSE(text_covers(text, 11.5, 4.5));
  CHECK_FALSE(text_covers(text, -0.001, 3.5));
  CHECK_FALSE(text_covers(text, 0.5, -0.001));
  CHECK_FALSE(text_covers(text, 0.5, 7.0));
  CHECK_FALSE(text_covers(text, 10.5, 7.0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(text_covers(text, nan, 3.5));
  CHECK_FALSE(text_covers(text, 0.5, nan));
  CHECK_FALSE(text_covers(text, std::numeric_limits<double>::infinity(), 3.5));
  CHECK_FALSE(text_covers("", 0.0, 0.0));
}

TEST_CASE("bitmap font: lowercase text covers like uppercase") {
  for (int column = 0; column < 11; ++column) {
    for (int row = 0; row < kGlyphRows; ++row) {
      CHECK(text_covers("cv", column + 0.5, row + 0.5) ==
            text_covers("CV", column + 0.5, row + 0.5));
    }
  }
}
