#pragma once
// Object boxes and crops (docs/decisions.md K-21, K-10): the modal box of each body's visible
// pixels in the id pass, squared and expanded x1.1 around its centre, cut out with black padding
// and area-averaged down to 24 x 24 uint8.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "rpn/base/image.h"

namespace rpn::envs::kitchen {

inline constexpr int kCropSize = 24;
inline constexpr double kCropExpand = 1.1;

// (r1, c1, r2, c2), inclusive; all zero when the body has no visible pixel.
using Box = std::array<int, 4>;

// Boxes of bodies 0..num_bodies-1 from an id image (H x W, -1 = background).
std::vector<Box> boxes_from_ids(std::span<const int32_t> ids, int width, int height,
                                int num_bodies);

// The crop of one box: (24 x 24 x 3) appended to `out`. An all-zero box gives a black crop.
// The square is centre +- max(r2 - r1, c2 - c1) / 2 * 1.1, each edge rounded half to even; pixels
// outside the image are black; the resize averages the covered area of every output pixel.
void crop_box(const Image& image, const Box& box, std::vector<uint8_t>& out);

// All crops: (num_boxes x 24 x 24 x 3).
std::vector<uint8_t> crop_all(const Image& image, std::span<const Box> boxes);

// One body's crop window in the previous frame, its horizontal-pass rows (h x 24 x 3) and crop.
struct CropWindowCache {
  int x0 = 0, y0 = 0, w = -1, h = -1;
  std::vector<float> tmp;
  std::vector<uint8_t> crop;
};

// crop_all for a sequence of frames, with the same bytes: a body whose crop window is unchanged
// recomputes only the rows of its horizontal pass whose pixels differ from the previous frame
// (usually the rows around the one body that moved), and reuses its crop when none do.
class Cropper {
 public:
  // (num_boxes x 24 x 24 x 3) into `out` (replaced).
  void crop(const Image& image, std::span<const Box> boxes, std::vector<uint8_t>& out);

 private:
  Image prev_;  // the previous frame (empty before the first)
  std::vector<CropWindowCache> cache_;
  std::vector<std::array<int, 2>> changed_;  // (H) per row: first, last changed column
};

// Area-averaging resize of an (h x w x 3) block to (oh x ow x 3), rounding to nearest.
std::vector<uint8_t> resize_area(std::span<const uint8_t> rgb, int w, int h, int ow, int oh);

}  // namespace rpn::envs::kitchen
