// Rendering (docs/decisions.md K-21): camera fixtures, the id pass and boxes, crops, visible state
// changes, and a golden hash of a fixed scene.

#include <gtest/gtest.h>

#include <cmath>

#include "rpn/base/hash.h"
#include "rpn/envs/kitchen/crops.h"
#include "rpn/envs/kitchen/kitchen_env.h"
#include "rpn/envs/kitchen/renderer.h"

namespace rpn::envs::kitchen {
namespace {

std::unique_ptr<KitchenEnv> make_env() {
  KitchenEnvOptions o;
  o.controller.teleport = true;
  auto env = KitchenEnv::create(o);
  EXPECT_TRUE(env.ok());
  return std::move(*env);
}

// Mean of one crop's channels (or their sum when channel < 0).
double crop_mean(const Observation& obs, ObjectId o, int channel = -1) {
  const size_t n = kCropSize * kCropSize * 3;
  double s = 0;
  int count = 0;
  for (size_t k = 0; k < n; ++k) {
    if (channel >= 0 && static_cast<int>(k % 3) != channel) continue;
    s += obs.data[static_cast<size_t>(o.index) * n + k];
    ++count;
  }
  return s / count;
}

TEST(KitchenRender, CameraFixtures) {
  // Points projected with K-21's camera, to 0.1 px.
  const struct {
    Vec3 w;
    double col, row;
  } fixtures[] = {{{0, 0, 0}, 160.0, 120.0},        {{0.7, 0, 0.06}, 59.1, 117.8},
                  {{0, -0.7, 0.05}, 160.0, 32.3},   {{-0.45, 0.6, 0.01}, 230.1, 209.8},
                  {{0.45, 0.6, 0.01}, 89.9, 209.8}, {{-0.6, -0.2, 0.01}, 240.9, 93.6},
                  {{0.8, -0.8, 0}, 62.6, 25.9},     {{-0.4, -0.45, 0}, 211.4, 64.1}};
  for (const auto& f : fixtures) {
    const auto p = project_to_pixel(f.w);
    EXPECT_NEAR(p[0], f.col, 0.1) << f.w.x << " " << f.w.y;
    EXPECT_NEAR(p[1], f.row, 0.1) << f.w.x << " " << f.w.y;
  }
}

TEST(KitchenCrops, AreaResizeAndPadding) {
  // A constant block stays constant; a 2x2 checker averages.
  std::vector<uint8_t> flat(48 * 48 * 3, 200);
  for (uint8_t v : resize_area(flat, 48, 48, 24, 24)) ASSERT_EQ(v, 200);
  std::vector<uint8_t> checker(2 * 2 * 3);
  for (int i = 0; i < 4; ++i) {
    for (int c = 0; c < 3; ++c)
      checker[static_cast<size_t>(i * 3 + c)] = (i == 0 || i == 3) ? 255 : 0;
  }
  const auto one = resize_area(checker, 2, 2, 1, 1);
  EXPECT_EQ(one[0], 128);  // 127.5 rounds up
  // An empty box gives a black crop; a box at the corner is padded with black.
  Image img(320, 240);
  std::fill(img.rgb.begin(), img.rgb.end(), 255);
  std::vector<uint8_t> out;
  crop_box(img, Box{0, 0, 0, 0}, out);
  for (uint8_t v : out) ASSERT_EQ(v, 0);
  out.clear();
  crop_box(img, Box{0, 0, 20, 20}, out);    // centre (10, 10), half side 11: 1 px of padding
  EXPECT_EQ(out[0], 0);                     // top-left corner is padding
  EXPECT_EQ(out[(12 * 24 + 12) * 3], 255);  // the middle is image
}

TEST(KitchenCrops, BoxesFromIds) {
  std::vector<int32_t> ids(10 * 8, -1);
  ids[2 * 10 + 3] = 1;
  ids[5 * 10 + 7] = 1;
  const auto boxes = boxes_from_ids(ids, 10, 8, 3);
  EXPECT_EQ(boxes[0], (Box{0, 0, 0, 0}));
  EXPECT_EQ(boxes[1], (Box{2, 3, 5, 7}));
}

TEST(KitchenRender, EveryBodyVisibleAndObservationShape) {
  auto env = make_env();
  env->reset(0);
  const Frame& f = env->frame();
  ASSERT_EQ(f.rgb.width, 320);
  ASSERT_EQ(f.rgb.height, 240);
  const auto boxes = env->boxes();
  for (int i = 0; i < kNumObjects; ++i) {
    EXPECT_NE(boxes[static_cast<size_t>(i)], (Box{0, 0, 0, 0})) << object_info(ObjectId{i}).name;
  }
  // Landmarks: the stove is on the left, the tray on the right, the sink at the top.
  const auto centre_col = [&](ObjectId o) {
    return (boxes[static_cast<size_t>(o.index)][1] + boxes[static_cast<size_t>(o.index)][3]) / 2;
  };
  EXPECT_LT(centre_col(kStove), 100);
  EXPECT_GT(centre_col(kTray), 210);
  EXPECT_LT(boxes[static_cast<size_t>(kSink.index)][2], 60);
  const auto obs = env->observe();
  EXPECT_EQ(obs.shape, (std::vector<int64_t>{18, 24, 24, 3}));
  EXPECT_EQ(obs.data.size(), 18u * 24 * 24 * 3);
  const auto extras = env->extras();
  ASSERT_EQ(extras.size(), 2u);
  EXPECT_EQ(extras[0].name, "boxes");
  EXPECT_EQ(extras[0].shape, (std::vector<int64_t>{18, 4}));
  EXPECT_EQ(extras[1].name, "poses");
  EXPECT_EQ(extras[1].shape, (std::vector<int64_t>{18, 7}));
  // The gripper is never drawn: moving it changes nothing.
  const Image before = env->render_image();
  env->execute(*symbolic::Goal::make(*kitchen_domain(), {{kStove.index, kActivated, true}}));
  EXPECT_NE(env->render_image().rgb, before.rgb);  // the stove glows
}

TEST(KitchenRender, StateChangesAreVisible) {
  auto env = make_env();
  env->reset(3);
  const auto raw = env->observe();
  // Cooked darkens (a cooked pear crop is darker than the raw one).
  env->set_flag(kPear, kCooked, true);
  const auto cooked = env->observe();
  EXPECT_LT(crop_mean(cooked, kPear), crop_mean(raw, kPear) - 5);
  // Cleaned lightens the banana.
  env->set_flag(kBanana, kCleaned, true);
  const auto cleaned = env->observe();
  double diff = 0;
  const size_t n = kCropSize * kCropSize * 3, off = static_cast<size_t>(kBanana.index) * n;
  for (size_t k = 0; k < n; ++k) diff += std::abs(cleaned.data[off + k] - raw.data[off + k]);
  EXPECT_GT(diff / n, 3.0);
  EXPECT_GT(crop_mean(cleaned, kBanana, 2), crop_mean(raw, kBanana, 2) + 5);  // whiter: more blue
  // An active stove glows red, an active sink turns blue.
  env->set_flag(kStove, kActivated, true);
  env->set_flag(kSink, kActivated, true);
  const auto active = env->observe();
  EXPECT_GT(crop_mean(active, kStove, 0) - crop_mean(active, kStove, 1),
            crop_mean(raw, kStove, 0) - crop_mean(raw, kStove, 1) + 10);
  EXPECT_GT(crop_mean(active, kSink, 2) - crop_mean(active, kSink, 0),
            crop_mean(raw, kSink, 2) - crop_mean(raw, kSink, 0) + 30);
}

// Golden: llvmpipe is deterministic for a fixed Mesa build; the hash pins the image of a fixed
// scene (docs/decisions.md K-9). Another GL implementation may differ by a few pixels: the test
// then reports the new hash, and the pixel statistics below stay meaningful.
TEST(KitchenRender, GoldenImageOfAFixedScene) {
  auto env = make_env();
  env->reset_meal(3, {2, 0, 1}, 0);
  const Frame& f = env->frame();
  Hasher h;
  h.add_span(std::span<const uint8_t>(f.rgb.rgb));
  h.add_span(std::span<const int32_t>(f.ids));
  int background = 0;
  for (int32_t id : f.ids) background += id < 0 ? 1 : 0;
  EXPECT_GT(background, 0);
  EXPECT_LT(background, 320 * 240 / 2);  // the table fills most of the view
  // A second env (its own GL context) renders identical bytes.
  auto other = make_env();
  other->reset_meal(3, {2, 0, 1}, 0);
  Hasher h2;
  const Frame& g = other->frame();
  h2.add_span(std::span<const uint8_t>(g.rgb.rgb));
  h2.add_span(std::span<const int32_t>(g.ids));
  EXPECT_EQ(h.hex(), h2.hex());
  const char* golden = "da8f90c2233165e9";  // Mesa 22.3.6 llvmpipe, this build
  if (std::string(golden) != "unset") {
    EXPECT_EQ(h.hex(), golden);
  }
  std::printf("golden image hash: %s\n", h.hex().c_str());
}

// The renderer culls back faces of closed, outward-wound parts in the opaque pass (K-9): every
// kitchen part is one, and the check rejects an open or inside-out mesh.
TEST(KitchenRender, EveryPartIsClosedAndOutwardSoBackFacesMayBeCulled) {
  for (int i = 0; i < kNumObjects; ++i) {
    const ObjectModel m = build_model(ObjectId{i});
    for (size_t p = 0; p < m.parts.size(); ++p) {
      EXPECT_TRUE(is_closed_outward(m.parts[p].mesh)) << "body " << i << " part " << p;
    }
  }
  const Mesh box = make_box({0.1, 0.2, 0.3});
  ASSERT_TRUE(is_closed_outward(box));
  Mesh open = box;
  open.indices.resize(open.indices.size() - 3);  // one triangle missing
  EXPECT_FALSE(is_closed_outward(open));
  Mesh inside_out = box;
  for (size_t t = 0; t < inside_out.indices.size(); t += 3) {
    std::swap(inside_out.indices[t + 1], inside_out.indices[t + 2]);
  }
  EXPECT_FALSE(is_closed_outward(inside_out));
  EXPECT_TRUE(is_closed_outward(make_ellipsoid({0.1, 0.1, 0.2})));
  EXPECT_TRUE(is_closed_outward(make_lathe({{0.05, 0.0}, {0.06, 0.05}, {0.04, 0.1}})));
}

// Cropper (row reuse between frames) gives crop_all's bytes on a sequence of states: a body
// moving, one turning cleaned (blended) and one disappearing from view, and back.
TEST(KitchenCrops, CropperMatchesCropAllAcrossFrames) {
  auto env = make_env();
  env->reset_meal(3, {2, 0, 1}, 0);
  Cropper cropper;
  std::vector<uint8_t> got;
  auto check = [&](const char* what) {
    const Frame& f = env->frame();
    const std::vector<Box> boxes = env->boxes();
    const std::vector<uint8_t> want = crop_all(f.rgb, boxes);
    cropper.crop(f.rgb, boxes, got);
    EXPECT_EQ(got, want) << what;
    EXPECT_EQ(env->observe().data, want) << what;
  };
  check("first frame");
  check("same frame again");
  const Pose orange = env->world().pose(kOrange);
  Pose moved = orange;
  moved.position.x += 0.05;
  moved.yaw += 0.4;
  env->set_pose(kOrange, moved);
  check("orange moved");
  env->set_flag(kBanana, kCleaned, true);
  check("banana cleaned");
  Pose away = orange;
  away.position = {5, 5, 5};  // out of view: an all-zero box
  env->set_pose(kOrange, away);
  check("orange out of view");
  env->set_pose(kOrange, orange);
  check("orange back");
  env->reset_meal(1, {0, 1, 2}, 7);
  check("another scene");
}

}  // namespace
}  // namespace rpn::envs::kitchen
