// eval::select_planner on a real checkpoint (torch builds): the checkpoint's planner and
// provenance from one read of the file, whose SHA-256 is the file's.

#include <gtest/gtest.h>

#include "support/learned_fixtures.h"
#include "rpn/base/hash.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/eval/select/planner_select.h"
#include "test_util.h"

namespace rpn::eval {
namespace {

TEST(SelectModelPlanner, PlannerAndProvenanceFromTheCheckpoint) {
  rpn::testing::TempDir dir;
  auto env = envs::grid::make_grid_env("doorkey-d2");
  ASSERT_TRUE(env.ok());
  (*env)->reset(0);
  const auto path = rpn::testing::save_model(dir, models::ModelKind::kSsOnly, **env, 3);
  PlannerChoice c;
  c.model = path;
  auto sel = select_planner(c, **env);
  ASSERT_TRUE(sel.ok()) << sel.error().message;
  EXPECT_EQ(sel->name, "ss-only");
  auto sha = sha256_file(path);
  ASSERT_TRUE(sha.ok());
  EXPECT_EQ(sel->model.at("sha256"), *sha);
  EXPECT_EQ(sel->model.at("path"), path.string());
  EXPECT_EQ(sel->model.at("kind"), "ss-only");
  EXPECT_EQ(sel->model.at("epoch"), 1);
  EXPECT_EQ(sel->model.at("data_sha256"), std::string(64, 'd'));
  EXPECT_EQ(sel->model.at("evaluator"), "plain-c++");
  auto planner = sel->factory();
  ASSERT_TRUE(planner.ok()) << planner.error().message;
  EXPECT_EQ((*planner)->name(), "ss-only");

  c.plain_torch = true;
  auto torch_sel = select_planner(c, **env);
  ASSERT_TRUE(torch_sel.ok()) << torch_sel.error().message;
  EXPECT_EQ(torch_sel->model.at("evaluator"), "libtorch");
  EXPECT_EQ(torch_sel->model.at("sha256"), *sha);

  c.model = dir / "none.pt";
  auto missing = select_planner(c, **env);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "checkpoint " + (dir / "none.pt").string() +
                                         ": cannot read '" + (dir / "none.pt").string() +
                                         "': no such file");
}

}  // namespace
}  // namespace rpn::eval
