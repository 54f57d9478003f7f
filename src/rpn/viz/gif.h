#pragma once
// Animated GIF (GIF89a) output and a decoder for tests and golden checks, both through giflib
// (docs/decisions.md V-11); the palette is ours (V-2, gif_palette.h).
//
// Layout written: header "GIF89a", logical screen = frame size, one global colour table of 256
// entries, the Netscape 2.0 looping block, then per frame a graphic control extension (delay,
// no transparency, disposal "none") and one full-size, non-interlaced image with LZW minimum code
// size 8 (giflib's LZW); trailer 0x3B.
//
// Palette (deterministic): when all frames together use at most 256 distinct colours the palette
// is exactly those colours in ascending 0xRRGGBB order (lossless, the usual case for grid renders
// and labels); otherwise a median cut of all frames' colours, each pixel mapped to the entry
// nearest its bin's mean, no dithering.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/base/image.h"
#include "rpn/base/result.h"

namespace rpn::viz {

struct GifOptions {
  int delay_cs = 20;   // delay after each frame, in 1/100 s; 0..65535
  int loop_count = 0;  // Netscape loop count: 0 = forever, 1..65535 = that many repeats
};

// The GIF bytes of an animation. Errors: no frames, an empty or malformed frame, frames of
// different sizes, a frame over 65535 pixels wide or high, options out of range.
Result<std::string> encode_gif(const std::vector<Image>& frames, const GifOptions& options = {});

// encode_gif + an atomic write (parent directories are created).
[[nodiscard]] Status write_gif(const std::vector<Image>& frames, int delay_cs,
                               const std::filesystem::path& path);
[[nodiscard]] Status write_gif(const std::vector<Image>& frames, const GifOptions& options,
                               const std::filesystem::path& path);

// Collects frames (e.g. one per primitive step of an episode) and writes them at the end. The
// palette needs all frames, so they are kept in memory.
class GifWriter {
 public:
  explicit GifWriter(GifOptions options = {}) : options_(options) {}
  // Errors: a malformed frame or one whose size differs from the first.
  [[nodiscard]] Status add(const Image& frame);
  int num_frames() const { return static_cast<int>(frames_.size()); }
  [[nodiscard]] Status write(const std::filesystem::path& path) const;

 private:
  GifOptions options_;
  std::vector<Image> frames_;
};

// A decoded GIF: every frame composited onto the logical screen.
struct GifAnimation {
  int width = 0;
  int height = 0;
  std::vector<Image> frames;   // each (height x width x 3)
  std::vector<int> delays_cs;  // one per frame (0 without a graphic control extension)
  int loop_count = -1;         // the Netscape loop count, -1 when the block is absent
};

// A decoder for GIF87a/89a (giflib): global/local colour tables, transparency, non-interlaced and
// interlaced images. Errors name the problem (giflib's message for a bad signature, truncated
// data or a bad LZW code; ours for a frame outside the screen or a bad colour index).
Result<GifAnimation> decode_gif(std::string_view bytes);
Result<GifAnimation> read_gif(const std::filesystem::path& path);

}  // namespace rpn::viz
