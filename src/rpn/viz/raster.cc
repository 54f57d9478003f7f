#include "rpn/viz/raster.h"

#include <algorithm>
#include <array>

#include "rpn/base/check.h"

namespace rpn::viz {
namespace {

// The classic public-domain 5x7 font (HD44780 style), printable ASCII 32..126, five column bytes
// per glyph, bit 0 = top row.
constexpr std::array<uint8_t, 95 * 5> kFont = {
    0x00, 0x00, 0x00, 0x00, 0x00,  // ' '
    0x00, 0x00, 0x5F, 0x00, 0x00,  // !
    0x00, 0x07, 0x00, 0x07, 0x00,  // "
    0x14, 0x7F, 0x14, 0x7F, 0x14,  // #
    0x24, 0x2A, 0x7F, 0x2A, 0x12,  // $
    0x23, 0x13, 0x08, 0x64, 0x62,  // %
    0x36, 0x49, 0x55, 0x22, 0x50,  // &
    0x00, 0x05, 0x03, 0x00, 0x00,  // '
    0x00, 0x1C, 0x22, 0x41, 0x00,  // (
    0x00, 0x41, 0x22, 0x1C, 0x00,  // )
    0x14, 0x08, 0x3E, 0x08, 0x14,  // *
    0x08, 0x08, 0x3E, 0x08, 0x08,  // +
    0x00, 0x50, 0x30, 0x00, 0x00,  // ,
    0x08, 0x08, 0x08, 0x08, 0x08,  // -
    0x00, 0x60, 0x60, 0x00, 0x00,  // .
    0x20, 0x10, 0x08, 0x04, 0x02,  // /
    0x3E, 0x51, 0x49, 0x45, 0x3E,  // 0
    0x00, 0x42, 0x7F, 0x40, 0x00,  // 1
    0x42, 0x61, 0x51, 0x49, 0x46,  // 2
    0x21, 0x41, 0x45, 0x4B, 0x31,  // 3
    0x18, 0x14, 0x12, 0x7F, 0x10,  // 4
    0x27, 0x45, 0x45, 0x45, 0x39,  // 5
    0x3C, 0x4A, 0x49, 0x49, 0x30,  // 6
    0x01, 0x71, 0x09, 0x05, 0x03,  // 7
    0x36, 0x49, 0x49, 0x49, 0x36,  // 8
    0x06, 0x49, 0x49, 0x29, 0x1E,  // 9
    0x00, 0x36, 0x36, 0x00, 0x00,  // :
    0x00, 0x56, 0x36, 0x00, 0x00,  // ;
    0x08, 0x14, 0x22, 0x41, 0x00,  // <
    0x14, 0x14, 0x14, 0x14, 0x14,  // =
    0x00, 0x41, 0x22, 0x14, 0x08,  // >
    0x02, 0x01, 0x51, 0x09, 0x06,  // ?
    0x32, 0x49, 0x79, 0x41, 0x3E,  // @
    0x7E, 0x11, 0x11, 0x11, 0x7E,  // A
    0x7F, 0x49, 0x49, 0x49, 0x36,  // B
    0x3E, 0x41, 0x41, 0x41, 0x22,  // C
    0x7F, 0x41, 0x41, 0x22, 0x1C,  // D
    0x7F, 0x49, 0x49, 0x49, 0x41,  // E
    0x7F, 0x09, 0x09, 0x09, 0x01,  // F
    0x3E, 0x41, 0x49, 0x49, 0x7A,  // G
    0x7F, 0x08, 0x08, 0x08, 0x7F,  // H
    0x00, 0x41, 0x7F, 0x41, 0x00,  // I
    0x20, 0x40, 0x41, 0x3F, 0x01,  // J
    0x7F, 0x08, 0x14, 0x22, 0x41,  // K
    0x7F, 0x40, 0x40, 0x40, 0x40,  // L
    0x7F, 0x02, 0x0C, 0x02, 0x7F,  // M
    0x7F, 0x04, 0x08, 0x10, 0x7F,  // N
    0x3E, 0x41, 0x41, 0x41, 0x3E,  // O
    0x7F, 0x09, 0x09, 0x09, 0x06,  // P
    0x3E, 0x41, 0x51, 0x21, 0x5E,  // Q
    0x7F, 0x09, 0x19, 0x29, 0x46,  // R
    0x46, 0x49, 0x49, 0x49, 0x31,  // S
    0x01, 0x01, 0x7F, 0x01, 0x01,  // T
    0x3F, 0x40, 0x40, 0x40, 0x3F,  // U
    0x1F, 0x20, 0x40, 0x20, 0x1F,  // V
    0x3F, 0x40, 0x38, 0x40, 0x3F,  // W
    0x63, 0x14, 0x08, 0x14, 0x63,  // X
    0x07, 0x08, 0x70, 0x08, 0x07,  // Y
    0x61, 0x51, 0x49, 0x45, 0x43,  // Z
    0x00, 0x7F, 0x41, 0x41, 0x00,  // [
    0x02, 0x04, 0x08, 0x10, 0x20,  // backslash
    0x00, 0x41, 0x41, 0x7F, 0x00,  // ]
    0x04, 0x02, 0x01, 0x02, 0x04,  // ^
    0x40, 0x40, 0x40, 0x40, 0x40,  // _
    0x00, 0x01, 0x02, 0x04, 0x00,  // `
    0x20, 0x54, 0x54, 0x54, 0x78,  // a
    0x7F, 0x48, 0x44, 0x44, 0x38,  // b
    0x38, 0x44, 0x44, 0x44, 0x20,  // c
    0x38, 0x44, 0x44, 0x48, 0x7F,  // d
    0x38, 0x54, 0x54, 0x54, 0x18,  // e
    0x08, 0x7E, 0x09, 0x01, 0x02,  // f
    0x0C, 0x52, 0x52, 0x52, 0x3E,  // g
    0x7F, 0x08, 0x04, 0x04, 0x78,  // h
    0x00, 0x44, 0x7D, 0x40, 0x00,  // i
    0x20, 0x40, 0x44, 0x3D, 0x00,  // j
    0x7F, 0x10, 0x28, 0x44, 0x00,  // k
    0x00, 0x41, 0x7F, 0x40, 0x00,  // l
    0x7C, 0x04, 0x18, 0x04, 0x78,  // m
    0x7C, 0x08, 0x04, 0x04, 0x78,  // n
    0x38, 0x44, 0x44, 0x44, 0x38,  // o
    0x7C, 0x14, 0x14, 0x14, 0x08,  // p
    0x08, 0x14, 0x14, 0x18, 0x7C,  // q
    0x7C, 0x08, 0x04, 0x04, 0x08,  // r
    0x48, 0x54, 0x54, 0x54, 0x20,  // s
    0x04, 0x3F, 0x44, 0x40, 0x20,  // t
    0x3C, 0x40, 0x40, 0x20, 0x7C,  // u
    0x1C, 0x20, 0x40, 0x20, 0x1C,  // v
    0x3C, 0x40, 0x30, 0x40, 0x3C,  // w
    0x44, 0x28, 0x10, 0x28, 0x44,  // x
    0x0C, 0x50, 0x50, 0x50, 0x3C,  // y
    0x44, 0x64, 0x54, 0x4C, 0x44,  // z
    0x00, 0x08, 0x36, 0x41, 0x00,  // {
    0x00, 0x00, 0x7F, 0x00, 0x00,  // |
    0x00, 0x41, 0x36, 0x08, 0x00,  // }
    0x08, 0x04, 0x08, 0x10, 0x08,  // ~
};

}  // namespace

Image filled(int w, int h, Rgb colour) {
  RPN_CHECK(w >= 0 && h >= 0, "filled: negative size {} x {}", w, h);
  Image image(w, h);
  for (size_t i = 0; i < image.rgb.size(); i += 3) {
    image.rgb[i] = colour.r;
    image.rgb[i + 1] = colour.g;
    image.rgb[i + 2] = colour.b;
  }
  return image;
}

Rgb pixel(const Image& image, int x, int y) {
  RPN_CHECK(x >= 0 && x < image.width && y >= 0 && y < image.height,
            "pixel: ({}, {}) outside {} x {}", x, y, image.width, image.height);
  const uint8_t* p = image.at(x, y);
  return Rgb{p[0], p[1], p[2]};
}

void fill_rect(Image& image, int x, int y, int w, int h, Rgb colour) {
  const int x0 = std::max(x, 0);
  const int y0 = std::max(y, 0);
  const int x1 = std::min(x + w, image.width);
  const int y1 = std::min(y + h, image.height);
  for (int yy = y0; yy < y1; ++yy) {
    for (int xx = x0; xx < x1; ++xx) {
      uint8_t* p = image.at(xx, yy);
      p[0] = colour.r;
      p[1] = colour.g;
      p[2] = colour.b;
    }
  }
}

void blit(Image& dst, const Image& src, int x, int y) {
  const int x0 = std::max(x, 0);
  const int x1 = std::min(x + src.width, dst.width);
  if (x1 <= x0) return;
  for (int sy = 0; sy < src.height; ++sy) {
    const int dy = y + sy;
    if (dy < 0 || dy >= dst.height) continue;
    std::copy_n(src.at(x0 - x, sy), static_cast<size_t>(x1 - x0) * 3, dst.at(x0, dy));
  }
}

Image scale_nearest(const Image& image, int factor) {
  RPN_CHECK(factor >= 1, "scale_nearest: factor {} < 1", factor);
  Image out(image.width * factor, image.height * factor);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      std::copy_n(image.at(x / factor, y / factor), 3, out.at(x, y));
    }
  }
  return out;
}

Image tile(const std::vector<Image>& images, int columns, int pad, Rgb background) {
  RPN_CHECK(columns >= 1 && pad >= 0, "tile: columns {} must be >= 1 and pad {} >= 0", columns,
            pad);
  if (images.empty()) return Image();
  int cell_w = 0;
  int cell_h = 0;
  for (const Image& im : images) {
    cell_w = std::max(cell_w, im.width);
    cell_h = std::max(cell_h, im.height);
  }
  const int n = static_cast<int>(images.size());
  const int cols = std::min(columns, n);
  const int rows = (n + cols - 1) / cols;
  Image sheet =
      filled(cols * cell_w + (cols + 1) * pad, rows * cell_h + (rows + 1) * pad, background);
  for (int i = 0; i < n; ++i) {
    const int cx = pad + (i % cols) * (cell_w + pad);
    const int cy = pad + (i / cols) * (cell_h + pad);
    blit(sheet, images[static_cast<size_t>(i)], cx, cy);
  }
  return sheet;
}

const uint8_t* glyph_columns(char c) {
  const auto u = static_cast<unsigned char>(c);
  const int index = (u >= 32 && u <= 126) ? u - 32 : '?' - 32;
  return &kFont[static_cast<size_t>(index) * 5];
}

void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale) {
  RPN_CHECK(scale >= 1, "draw_text: scale {} < 1", scale);
  int cx = x;
  int cy = y;
  for (char c : text) {
    if (c == '\n') {
      cx = x;
      cy += kLineAdvance * scale;
      continue;
    }
    const uint8_t* cols = glyph_columns(c);
    for (int col = 0; col < kGlyphWidth; ++col) {
      for (int row = 0; row < kGlyphHeight; ++row) {
        if ((cols[col] >> row) & 1) {
          fill_rect(image, cx + col * scale, cy + row * scale, scale, scale, colour);
        }
      }
    }
    cx += kGlyphAdvance * scale;
  }
}

TextSize text_size(std::string_view text, int scale) {
  RPN_CHECK(scale >= 1, "text_size: scale {} < 1", scale);
  if (text.empty()) return {};
  int lines = 1;
  int longest = 0;
  int current = 0;
  for (char c : text) {
    if (c == '\n') {
      ++lines;
      current = 0;
    } else {
      longest = std::max(longest, ++current);
    }
  }
  const int width = longest == 0 ? 0 : (longest * kGlyphAdvance - 1) * scale;
  return {width, ((lines - 1) * kLineAdvance + kGlyphHeight) * scale};
}

std::string fit_text(std::string text, int width, int scale) {
  while (!text.empty() && text_size(text, scale).width > width) text.pop_back();
  return text;
}

Image crop_sheet(const uint8_t* data, int n, int h, int w, const std::vector<std::string>& names,
                 const std::vector<CropNote>& notes) {
  size_t note_lines = 0;
  for (const CropNote& note : notes) note_lines = std::max(note_lines, note.lines.size());
  constexpr int kName = 12;  // the name strip above the crop
  std::vector<Image> cells;
  for (int i = 0; i < n; ++i) {
    Image crop(w, h);
    const size_t bytes = static_cast<size_t>(h) * static_cast<size_t>(w) * 3;
    std::copy(data + static_cast<size_t>(i) * bytes, data + static_cast<size_t>(i + 1) * bytes,
              crop.rgb.begin());
    const Image big = scale_nearest(crop, 4);
    const int notes_h = note_lines > 0 ? static_cast<int>(note_lines) * kLineAdvance + 2 : 0;
    Image cell = filled(big.width, big.height + kName + notes_h, kWhite);
    blit(cell, big, 0, kName);
    if (static_cast<size_t>(i) < names.size()) draw_text(cell, 1, 2, names[size_t(i)], kBlack);
    if (static_cast<size_t>(i) < notes.size()) {
      const CropNote& note = notes[static_cast<size_t>(i)];
      if (note.highlight) {
        for (int t = 0; t < 2; ++t) {  // a frame inside the crop's area
          fill_rect(cell, 0, kName + t, big.width, 1, kHighlight);
          fill_rect(cell, 0, kName + big.height - 1 - t, big.width, 1, kHighlight);
          fill_rect(cell, t, kName, 1, big.height, kHighlight);
          fill_rect(cell, big.width - 1 - t, kName, 1, big.height, kHighlight);
        }
      }
      int y = kName + big.height + 2;
      for (const std::string& line : note.lines) {
        draw_text(cell, 1, y, fit_text(line, big.width - 1), kBlack);
        y += kLineAdvance;
      }
    }
    cells.push_back(std::move(cell));
  }
  return tile(cells, 6, 4);
}

}  // namespace rpn::viz
