// End to end through build/rpn: `rpn render` for a kitchen task (image, crop contact sheet,
// episode GIF), `rpn generate --teleport` with the same bytes for 1 and 2 workers (P3), and
// one-line errors with exit code 2.

#include <gtest/gtest.h>

#include <cmath>

#include "rpn/base/files.h"
#include "rpn/data/dataset.h"
#include "rpn/viz/gif.h"
#include "rpn/viz/png.h"
#include "support/cli_util.h"

namespace rpn::testing {
namespace {

// `rpn render --episode` of kitchen-i3-d2 at `seed` to dir/<name>.png (with <name>-crops.png and
// <name>.gif beside it), expected to succeed.
RunResult render_episode(const TempDir& dir, const std::string& seed, const std::string& name) {
  const auto out = (dir / (name + ".png")).string();
  auto r = run_rpn({"render", "--task", "kitchen-i3-d2", "--seed", seed, "--out", out, "--episode"},
                   dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r;
}

TEST(KitchenCli, RenderWritesImageCropsAndEpisode) {
  TempDir dir;
  render_episode(dir, "0", "scene");
  auto img = viz::read_png(dir / "scene.png");
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img->width, 320);
  EXPECT_EQ(img->height, 240);
  auto sheet = viz::read_png(dir / "scene-crops.png");
  ASSERT_TRUE(sheet.ok());
  EXPECT_GT(sheet->width, 6 * 96);
  auto gif = viz::read_gif(dir / "scene.gif");
  ASSERT_TRUE(gif.ok()) << gif.error().message;
  // 24, 26 or 28 primitive actions plus the final state.
  const size_t n = gif->frames.size();
  EXPECT_TRUE(n == 25 || n == 27 || n == 29) << n;
  EXPECT_NE(gif->frames.front().rgb, gif->frames.back().rgb);
}

// Seed 2's own instance is unsolvable for the expert: the printout, the PNG and the crop
// sheet show the redrawn instance that the GIF animates, and the final crops differ.
TEST(KitchenCli, RenderEpisodeShowsTheInstanceItAnimates) {
  TempDir dir;
  const auto r = render_episode(dir, "2", "r");
  EXPECT_NE(r.out.find("(1 unsolvable instance redrawn first)"), std::string::npos) << r.out;
  auto img = viz::read_png(dir / "r.png");
  auto gif = viz::read_gif(dir / "r.gif");
  ASSERT_TRUE(img.ok() && gif.ok());
  // The GIF's palette is lossy (> 256 colours): compare the first frame to the PNG loosely, and
  // to the last frame, which must differ more.
  auto distance = [](const Image& a, const Image& b) {
    double d = 0;
    for (size_t i = 0; i < a.rgb.size(); ++i) d += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
    return d / static_cast<double>(a.rgb.size());
  };
  const double first = distance(*img, gif->frames.front());
  const double last = distance(*img, gif->frames.back());
  EXPECT_LT(first, 3.0);
  EXPECT_GT(last, 3 * first);
  auto initial = viz::read_png(dir / "r-crops.png");
  auto final_sheet = viz::read_png(dir / "r-crops-final.png");
  ASSERT_TRUE(initial.ok() && final_sheet.ok());
  EXPECT_EQ(initial->width, final_sheet->width);
  EXPECT_NE(initial->rgb, final_sheet->rgb);
}

TEST(KitchenCli, BadInputIsAOneLineUsageError) {
  TempDir dir;
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"render", "--task", "kitchen-i9-d1"},
           {"render", "--task", "kitchen-i3-d2", "--episode"},
           {"goal", "--domain", "kitchen", "On(plate_7, serving1)"},
           {"goal", "--domain", "kitchen", "On(cabbage)"}}) {
    const auto r = run_rpn(args, dir);
    EXPECT_EQ(r.exit_code, 2) << args[2] << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  const auto ok = run_rpn({"goal", "--domain", "kitchen",
                           "On(plate_0, serving1) & On(cabbage, plate_0) & Cooked(cabbage)"},
                          dir);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST(KitchenCli, GenerateTeleportIsWorkerIndependent) {
  TempDir dir;
  const auto a = (dir / "a.h5").string(), b = (dir / "b.h5").string();
  const auto ra = run_rpn({"generate", "--task", "kitchen-i3-d2", "--demos", "4", "--teleport",
                           "--workers", "1", "--shard-size", "2", "--quiet", "--out", a},
                          dir);
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  const auto rb = run_rpn({"generate", "--task", "kitchen-i3-d2", "--demos", "4", "--teleport",
                           "--workers", "2", "--shard-size", "2", "--quiet", "--out", b},
                          dir);
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  EXPECT_EQ(*read_file(a), *read_file(b));
  auto d = data::read_dataset(a);
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(d->info.observation_shape, (std::vector<int64_t>{18, 24, 24, 3}));
  EXPECT_EQ(d->info.num_entities, 342);
  ASSERT_EQ(d->num_episodes(), 4);
  for (int64_t e = 0; e < 4; ++e) {
    const int64_t records =
        d->episode_offset[static_cast<size_t>(e) + 1] - d->episode_offset[static_cast<size_t>(e)];
    EXPECT_TRUE(records == 25 || records == 27 || records == 29) << records;
  }
  bool boxes = false, poses = false;
  for (const auto& x : d->extras) {
    boxes = boxes || (x.name == "boxes" && x.shape == std::vector<int64_t>{18, 4});
    poses = poses || (x.name == "poses" && x.shape == std::vector<int64_t>{18, 7});
  }
  EXPECT_TRUE(boxes);
  EXPECT_TRUE(poses);
  EXPECT_NE(d->info.generator_config.find("teleport"), std::string::npos);
}

}  // namespace
}  // namespace rpn::testing
