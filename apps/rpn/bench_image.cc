// rpn bench image: PNG and GIF encoding throughput (src/rpn/viz) on grid-render-like frames
// (few flat colours, labelled) and on noisy frames (over 256 colours: the colour cube).

#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "rpn/base/rng.h"
#include "rpn/base/timer.h"
#include "rpn/viz/gif.h"
#include "rpn/viz/png.h"
#include "rpn/viz/raster.h"

namespace rpn::cli {

namespace {

// Frame i of a grid-like animation: 10 x 10 tiles of 32 px, a moving agent and a label.
Image grid_frame(int i) {
  Image im = viz::filled(320, 320, viz::Rgb{40, 40, 40});
  for (int t = 0; t < 10; ++t) {
    viz::fill_rect(im, t * 32, 0, 32, 32, viz::Rgb{128, 128, 128});
    viz::fill_rect(im, t * 32, 288, 32, 32, viz::Rgb{128, 128, 128});
  }
  viz::fill_rect(im, 32 + (i % 8) * 32 + 4, 160 + 4, 24, 24, viz::Rgb{255, 0, 0});
  viz::draw_text(im, 4, 4, "step " + std::to_string(i) + ": Open(door_red)", viz::kWhite);
  return im;
}

Image noise_frame(uint64_t seed) {
  Rng rng(seed);
  Image im(320, 320);
  for (auto& b : im.rgb) b = static_cast<uint8_t>(rng.below(256));
  return im;
}

}  // namespace

int bench_image(const Context& ctx) {
  FlagParser parser("bench image", "[--frames N]",
                    "PNG and GIF encoding per CPU-second on 320 x 320 frames: grid-like\n"
                    "(flat colours, exact palette) and noise (colour cube).");
  parser.value("frames", "frames per measurement", "50");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  int n = 0;
  FlagReader r(*flags);
  if (!r.read("frames", n, 1, 100'000).ok()) return report_error("bench image", r.error());

  for (const bool noisy : {false, true}) {
    std::vector<Image> frames;
    for (int i = 0; i < n; ++i) {
      frames.push_back(noisy ? noise_frame(derive_seed(0, "bench-image", i)) : grid_frame(i));
    }
    // PNG, one frame per call.
    size_t png_bytes = 0;
    double t0 = thread_cpu_seconds();
    for (const auto& f : frames) {
      auto b = viz::encode_png(f);
      if (!b.ok()) return report_error("bench image", b.error());
      png_bytes += b->size();
    }
    const double png_s = thread_cpu_seconds() - t0;
    // GIF, all frames in one animation.
    t0 = thread_cpu_seconds();
    auto gif = viz::encode_gif(frames);
    const double gif_s = thread_cpu_seconds() - t0;
    if (!gif.ok()) return report_error("bench image", gif.error());
    std::printf(
        "  %-5s png %7.0f frames/cpu-s (%6.1f KiB/frame)   gif %7.0f frames/cpu-s "
        "(%6.1f KiB/frame)\n",
        noisy ? "noise" : "grid", n / png_s, png_bytes / 1024.0 / n, n / gif_s,
        gif->size() / 1024.0 / n);
  }
  return kExitOk;
}

}  // namespace rpn::cli
