#pragma once
// An 8-bit RGB image, row-major, top row first: pixel (x, y) channel c at rgb[(y*width + x)*3 + c].

#include <cstdint>
#include <vector>

namespace rpn {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // (height x width x 3)

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0) {}
  uint8_t* at(int x, int y) { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
  const uint8_t* at(int x, int y) const { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
};

}  // namespace rpn
