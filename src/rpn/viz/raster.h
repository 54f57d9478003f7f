#pragma once
// Small raster operations on rpn::Image for frames and contact sheets: solid fills, nearest-
// neighbour scaling, tiling, and a 5x7 bitmap font for labels. Everything clips at the image
// border; nothing allocates except the functions returning a new Image.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/base/image.h"

namespace rpn::viz {

struct Rgb {
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
  bool operator==(const Rgb&) const = default;
};

inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kWhite{255, 255, 255};

// A w x h image of one colour. Precondition: w, h >= 0.
Image filled(int w, int h, Rgb colour);
// The pixel at (x, y). Precondition: inside the image.
Rgb pixel(const Image& image, int x, int y);
// Fills the rectangle [x, x+w) x [y, y+h), clipped.
void fill_rect(Image& image, int x, int y, int w, int h, Rgb colour);
// Copies `src` with its top-left corner at (x, y), clipped.
void blit(Image& dst, const Image& src, int x, int y);

// Each pixel becomes a factor x factor square. Precondition: factor >= 1.
Image scale_nearest(const Image& image, int factor);

// A contact sheet: images in row-major cells of `columns` columns, each cell as large as the
// largest image (smaller ones sit at the cell's top-left), `pad` pixels of background between
// cells and around the border. An empty list gives an empty (0 x 0) image.
// Precondition: columns >= 1, pad >= 0.
Image tile(const std::vector<Image>& images, int columns, int pad, Rgb background = kWhite);

// The 5x7 font: glyphs for printable ASCII (32..126) in 6 x 8 cells (one column and one row of
// spacing), so a line of n characters is 6n - 1 pixels wide and 7 high. '\n' starts a new line
// 8 pixels lower; any other byte draws as '?'.
inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;
inline constexpr int kLineAdvance = 8;

// Draws `text` with its top-left at (x, y), scaled by `scale` (>= 1), clipped.
void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale = 1);

// What a contact sheet shows under one crop: a few text lines (e.g. the planner's predictions
// about the goal atoms of that object) and whether to frame the crop (e.g. it is in the subgoal).
struct CropNote {
  std::vector<std::string> lines;  // drawn under the crop, cut to its width
  bool highlight = false;          // a 2-pixel red frame around the crop
};
inline constexpr Rgb kHighlight{220, 30, 30};

// A labelled contact sheet of n image crops (h x w x 3 each, row-major, back to back in `data`):
// each crop scaled x4 under its name, 6 columns (kitchen observations: rpn render, rpn plan).
// notes[i], when given, is drawn under crop i; every cell gets room for the longest note.
Image crop_sheet(const uint8_t* data, int n, int h, int w, const std::vector<std::string>& names,
                 const std::vector<CropNote>& notes = {});
// The size draw_text covers (the widest line; 0 x 0 for empty text).
struct TextSize {
  int width = 0;
  int height = 0;
};
TextSize text_size(std::string_view text, int scale = 1);
// `text` cut at the end to the longest prefix draw_text covers in at most `width` pixels.
std::string fit_text(std::string text, int width, int scale = 1);
// Column bitmaps of one glyph: bit r of column c (0..4) is row r (0 = top).
const uint8_t* glyph_columns(char c);

}  // namespace rpn::viz
