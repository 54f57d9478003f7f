// Raster helpers: scaling, tiling, clipping, and the 5x7 font against hand-drawn glyphs.

#include "rpn/viz/raster.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "rpn/base/check.h"

namespace rpn::viz {
namespace {

// The image as rows of '#' (colour == ink) and '.'.
std::vector<std::string> ascii(const Image& im, Rgb ink) {
  std::vector<std::string> rows;
  for (int y = 0; y < im.height; ++y) {
    std::string row;
    for (int x = 0; x < im.width; ++x) row += pixel(im, x, y) == ink ? '#' : '.';
    rows.push_back(row);
  }
  return rows;
}

TEST(Raster, ScaleNearest) {
  Image im(2, 1);
  im.at(1, 0)[0] = 200;
  const Image s = scale_nearest(im, 3);
  ASSERT_EQ(s.width, 6);
  ASSERT_EQ(s.height, 3);
  EXPECT_EQ(ascii(s, Rgb{200, 0, 0}), (std::vector<std::string>{"...###", "...###", "...###"}));
  EXPECT_EQ(scale_nearest(im, 1).rgb, im.rgb);
  EXPECT_THROW(scale_nearest(im, 0), InvariantError);
}

TEST(Raster, TileLayout) {
  const Rgb red{255, 0, 0};
  std::vector<Image> images{filled(2, 2, red), filled(1, 1, red), filled(2, 1, red)};
  const Image sheet = tile(images, 2, 1, kWhite);
  // Cells are 2 x 2, 2 columns, 2 rows, 1 px padding: (2*2 + 3) x (2*2 + 3).
  ASSERT_EQ(sheet.width, 7);
  ASSERT_EQ(sheet.height, 7);
  EXPECT_EQ(ascii(sheet, red), (std::vector<std::string>{".......",  //
                                                         ".##.#..",  //
                                                         ".##....",  //
                                                         ".......",  //
                                                         ".##....",  //
                                                         ".......",  //
                                                         "......."}));
  EXPECT_EQ(pixel(sheet, 0, 0), kWhite);
  // Fewer images than columns: the sheet is only as wide as needed.
  EXPECT_EQ(tile({filled(3, 3, red)}, 4, 0).width, 3);
  EXPECT_EQ(tile({}, 3, 2).width, 0);
  EXPECT_THROW(tile(images, 0, 1), InvariantError);
}

TEST(Raster, FillAndBlitClip) {
  Image im = filled(4, 3, kBlack);
  fill_rect(im, -2, 1, 4, 10, kWhite);
  EXPECT_EQ(ascii(im, kWhite), (std::vector<std::string>{"....", "##..", "##.."}));
  Image dst = filled(3, 3, kBlack);
  blit(dst, filled(2, 2, kWhite), 2, -1);
  EXPECT_EQ(ascii(dst, kWhite), (std::vector<std::string>{"..#", "...", "..."}));
  blit(dst, filled(2, 2, kWhite), 5, 5);  // fully outside: nothing
  blit(dst, filled(2, 2, kWhite), -7, 0);
  EXPECT_EQ(ascii(dst, kWhite), (std::vector<std::string>{"..#", "...", "..."}));
}

TEST(Font, GlyphsMatchHandDrawnBitmaps) {
  Image im = filled(17, 7, kBlack);
  draw_text(im, 0, 0, "A1g", kWhite);
  // A, 1 and g as drawn by hand from the classic 5x7 font, one blank column between glyphs.
  EXPECT_EQ(ascii(im, kWhite), (std::vector<std::string>{".###....#........",  //
                                                         "#...#..##....####",  //
                                                         "#...#...#...#...#",  //
                                                         "#...#...#...#...#",  //
                                                         "#####...#....####",  //
                                                         "#...#...#.......#",  //
                                                         "#...#..###...###."}));
}

TEST(Font, TextSizeAndLines) {
  EXPECT_EQ(text_size("").width, 0);
  EXPECT_EQ(text_size("ab").width, 11);
  EXPECT_EQ(text_size("ab").height, 7);
  EXPECT_EQ(text_size("abc\nd", 2).width, 34);
  EXPECT_EQ(text_size("abc\nd", 2).height, 30);
  // A second line starts 8 px lower at the same x.
  Image im = filled(6, 16, kBlack);
  draw_text(im, 0, 0, "|\n|", kWhite);
  for (int y : {0, 6, 8, 14}) EXPECT_EQ(pixel(im, 2, y), kWhite) << y;
  EXPECT_EQ(pixel(im, 2, 7), kBlack);
}

TEST(Font, UnknownBytesDrawAsQuestionMarksAndTextClips) {
  EXPECT_EQ(glyph_columns('\x01'), glyph_columns('?'));
  EXPECT_EQ(glyph_columns('\xFF'), glyph_columns('?'));
  Image im = filled(3, 3, kBlack);
  draw_text(im, -2, -3, "W~", kWhite, 3);  // clipped, no crash
  draw_text(im, 100, 100, "far away", kWhite);
}

TEST(Font, EveryPrintableGlyphIsDistinctAndFitsItsBox) {
  // Each glyph is unique (except space) and leaves the spacing column empty.
  for (int a = 33; a <= 126; ++a) {
    const uint8_t* ga = glyph_columns(static_cast<char>(a));
    bool ink = false;
    for (int c = 0; c < 5; ++c) {
      ink |= ga[c] != 0;
      EXPECT_EQ(ga[c] & 0x80, 0) << static_cast<char>(a);  // 7 rows only
    }
    EXPECT_TRUE(ink) << static_cast<char>(a);
    for (int b = a + 1; b <= 126; ++b) {
      EXPECT_NE(std::string(reinterpret_cast<const char*>(ga), 5),
                std::string(reinterpret_cast<const char*>(glyph_columns(static_cast<char>(b))), 5))
          << static_cast<char>(a) << " and " << static_cast<char>(b);
    }
  }
}

TEST(Raster, CropSheetNotesAndHighlight) {
  // Two 2x2 crops, black and white; the second with two note lines and a frame.
  std::vector<uint8_t> data(2 * 2 * 2 * 3, 0);
  std::fill(data.begin() + 12, data.end(), 255);
  const Image plain = crop_sheet(data.data(), 2, 2, 2, {"a", "b"});
  const Image noted =
      crop_sheet(data.data(), 2, 2, 2, {"a", "b"}, {{}, {{"x 0.5", "y"}, true}});
  // Cells are 8 wide; the notes add 2 lines of 8 px plus 2 px under every crop.
  EXPECT_EQ(noted.width, plain.width);
  EXPECT_EQ(noted.height, plain.height + 2 * kLineAdvance + 2);
  // The second cell starts at x = 4 + 8 + 4 = 16; its crop at y = 4 + 12.
  EXPECT_EQ(pixel(noted, 16, 16), kHighlight);
  EXPECT_EQ(pixel(noted, 17, 19), kHighlight);  // the frame is 2 px wide: x 16-17, 22-23
  EXPECT_EQ(pixel(noted, 19, 19), kWhite);      // inside it, the white crop
  EXPECT_EQ(pixel(plain, 17, 19), kWhite);
  EXPECT_EQ(pixel(noted, 4, 16), kBlack);       // the first crop: no frame
  // Ink under the second crop (the note), none under the first.
  bool ink_second = false, ink_first = false;
  for (int y = 16 + 8 + 2; y < noted.height - 4; ++y) {
    for (int x = 0; x < 8; ++x) {
      ink_first |= pixel(noted, 4 + x, y) == kBlack;
      ink_second |= pixel(noted, 16 + x, y) == kBlack;
    }
  }
  EXPECT_TRUE(ink_second);
  EXPECT_FALSE(ink_first);
}

}  // namespace
}  // namespace rpn::viz
