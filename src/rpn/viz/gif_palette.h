#pragma once
// The GIF palette (docs/decisions.md V-2), internal to rpn_viz: one 256-entry table for all frames
// of an animation and the mapping of a pixel to its entry. Our own code, not giflib's
// GifQuantizeBuffer: the exact palette for <= 256 colours and the deterministic median cut are
// choices the renders depend on (flat regions stay flat, no dithering).

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rpn/base/image.h"

namespace rpn::viz {

class GifPalette {
 public:
  // Exactly the colours used when all frames together use at most 256 distinct colours (in
  // ascending 0xRRGGBB order, unused entries 0), otherwise a median cut of all frames.
  explicit GifPalette(const std::vector<Image>& frames);

  // The entry of the pixel p (3 bytes, RGB).
  uint8_t index(const uint8_t* p) const;
  // The 256 entries as 0xRRGGBB.
  const std::array<uint32_t, 256>& colours() const { return colours_; }

 private:
  static constexpr int kBits = 5;  // histogram bins per channel: 32
  static constexpr int kBins = 1 << (3 * kBits);

  struct Bin {
    uint64_t count = 0;
    uint64_t sum[3] = {0, 0, 0};  // of the full 8-bit values
  };
  struct Box {
    std::vector<int> bins;
    uint64_t pixels = 0;
    int axis = 0, span = 0;  // the longest axis and its extent in bins
  };

  static int bin_of(const uint8_t* p) {
    return (p[0] >> (8 - kBits)) << (2 * kBits) | (p[1] >> (8 - kBits)) << kBits |
           (p[2] >> (8 - kBits));
  }
  static int channel(int bin, int c) { return (bin >> (kBits * (2 - c))) & ((1 << kBits) - 1); }

  void median_cut(const std::vector<Image>& frames);
  Box make_box(const std::vector<Bin>& hist, std::vector<int> bins) const;
  std::vector<Box> cut_boxes(const std::vector<Bin>& hist, const std::vector<int>& used) const;
  void map_bins(const std::vector<Bin>& hist, const std::vector<int>& used,
                const std::vector<Box>& boxes);

  bool exact_ = true;
  std::vector<uint32_t> exact_colours_;  // ascending
  std::array<uint32_t, 256> colours_{};
  std::vector<uint8_t> lut_;  // histogram bin -> entry (median cut)
};

}  // namespace rpn::viz
