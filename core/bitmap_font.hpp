// Built-in 5 x 7 dot-matrix font (the classic HD44780 LCD character style), the one font of hcsl:
// glyphs cut into or standing out of scene planes (scene/shapes), the labels of the
// reconstruction figures (recon/figures) and the counts of the confusion-matrix PNGs
// (nn/confusion). Covers 'A'-'Z', '0'-'9', space and - . , : / + = ( ) ! ? %; lowercase letters
// use the uppercase glyphs.
#pragma once

#include <string>

namespace hcsl {

inline constexpr int kGlyphColumns = 5;
inline constexpr int kGlyphRows = 7;

// True when the font has a glyph for c.
bool font_has_glyph(char c);

// Whether the dot at (column 0..4 from the left, row 0..6 from the TOP) of c's glyph is set.
// Throws hcsl::ValueError naming the character when the font has no glyph for c, and when column
// or row is out of range.
bool glyph_dot(char c, int column, int row);

// Text layout: glyphs advance by 6 columns (1 column gap); the text box of n characters is
// (6n - 1) columns x 7 rows. Whether the point (u, v) in text-box units, u in [0, 6n-1) from the
// left, v in [0, 7) from the top, lies on a set dot (each dot is the full unit square
// [col, col+1) x [row, row+1)). Points outside the box (and NaN) are false; empty text covers
// nothing. Throws hcsl::ValueError naming the first character of text that has no glyph, whatever
// the point.
bool text_covers(const std::string& text, double u, double v);

}  // namespace hcsl
