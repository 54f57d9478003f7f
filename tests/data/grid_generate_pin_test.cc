// Determinism pin (issue "Grid World": "a hash of the first 100 generated episodes is pinned"):
// `rpn generate`'s library call on the real doorkey-d2 and roomgoal-train tasks, read back, and a
// content hash of every recorded array. File bytes are not pinned because the file records the
// git revision; the content is. A change here means the instance sampler, the expert, the labels
// or rpn::Rng changed: update the pin deliberately and say why in the commit.

#include <gtest/gtest.h>

#include "rpn/data/dataset.h"
#include "rpn/data/generate.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/envs/task_registry.h"
#include "test_util.h"

namespace rpn::data {
namespace {

std::string content_hash(const std::string& task, int workers) {
  rpn::testing::TempDir tmp;
  envs::TaskRegistry reg;
  envs::grid::register_grid_tasks(reg);
  GenerateOptions o;
  o.task = task;
  o.demos = 100;
  o.seed = 0;
  o.workers = workers;
  o.out = tmp / "pin.h5";
  o.quiet = true;
  auto stats = generate_dataset(reg, o);
  EXPECT_TRUE(stats.ok()) << stats.error().message;
  auto d = read_dataset(o.out);
  EXPECT_TRUE(d.ok());
  if (!d.ok()) return "";
  return content_hash(*d);
}

TEST(GridGeneratePin, FirstHundredDoorKeyEpisodes) {
  const std::string one = content_hash("doorkey-d2", 1);
  EXPECT_EQ(one, content_hash("doorkey-d2", 2));
  EXPECT_EQ(one, "495770a8bf7b1e16");
}

TEST(GridGeneratePin, FirstHundredRoomGoalEpisodes) {
  EXPECT_EQ(content_hash("roomgoal-train", 2), "bbfb93dd07a2a619");
}

}  // namespace
}  // namespace rpn::data
