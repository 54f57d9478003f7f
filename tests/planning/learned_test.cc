// The learned planners: the plain-C++ evaluator reproduces libtorch's outputs (1e-5, relative
// above 1) for every model kind on real DoorKey / RoomGoal observations, and whole RPN plans and
// episodes agree between the two evaluators. Networks are freshly initialised (libtorch
// defaults, seeded) and saved as real checkpoints.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>

#include "rpn/base/rng.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/eval/episode.h"
#include "rpn/models/checkpoint.h"
#include "rpn/models/predictor.h"
#include "rpn/planning/learned/fast_net.h"
#include "rpn/planning/learned/learned_planners.h"
#include "support/learned_fixtures.h"
#include "test_util.h"

namespace rpn::planning::learned {
namespace {

using models::ModelKind;
using namespace rpn::testing;  // NOLINT: the learned fixtures

// The grid env of the parameter's task, reset to seed 1, and a temp dir for checkpoints.
class LearnedTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    auto env = envs::grid::make_grid_env(GetParam());
    ASSERT_TRUE(env.ok());
    env_ = std::move(*env);
    env_->reset(1);
  }
  rpn::testing::TempDir dir;
  std::unique_ptr<envs::Env> env_;
};

TEST_P(LearnedTest, FastEvaluatorMatchesLibtorch) {
  envs::Env& env = *env_;
  const auto& d = *env.domain();
  for (ModelKind kind :
       {ModelKind::kRpn, ModelKind::kSsOnly, ModelKind::kRpOnly, ModelKind::kE2e}) {
    const auto path = save_model(dir, kind, env, 7);
    auto pred = models::Predictor::load(path);
    ASSERT_TRUE(pred.ok()) << pred.error().message;
    auto fw = make_fast_weights(pred->config(), pred->state_dict());
    ASSERT_TRUE(fw.ok()) << fw.error().message;
    FastNet fast(*fw);
    Rng rng(derive_seed(5, "learned-test", static_cast<uint64_t>(kind)));
    for (int s = 0; s < 4; ++s) {
      env.reset(100 + s);
      const auto obs = env.observe();
      ASSERT_TRUE(pred->set_state(obs).ok());
      ASSERT_TRUE(fast.set_state(obs).ok());
      for (int q = 0; q < 3; ++q) {
        const auto classes = random_classes(rng, d.num_cells(), q == 0 ? 0.05 : 0.3);
        expect_heads_match(*pred, fast, d, classes);
      }
    }
  }
}

TEST_P(LearnedTest, EpisodesAgreeBetweenEvaluators) {
  envs::Env& env = *env_;
  for (ModelKind kind :
       {ModelKind::kRpn, ModelKind::kSsOnly, ModelKind::kRpOnly, ModelKind::kE2e}) {
    const auto path = save_model(dir, kind, env, 11);
    auto fast = load_planner_model(path, env, false);
    auto slow = load_planner_model(path, env, true);
    ASSERT_TRUE(fast.ok() && slow.ok());
    EXPECT_EQ(fast->provenance["data_sha256"], std::string(64, 'd'));
    EXPECT_EQ(fast->planner_name, models::model_kind_name(kind));
    expect_same_episodes(*fast, *slow, env, {.seeds = 3, .tries = 100, .max_planner_calls = 10});
  }
}

TEST(LearnedLoad, ErrorsAreOneLine) {
  rpn::testing::TempDir dir;
  auto dk = envs::grid::make_grid_env("doorkey-d2");
  auto rg = envs::grid::make_grid_env("roomgoal-kd");
  ASSERT_TRUE(dk.ok() && rg.ok());
  (*dk)->reset(1);
  (*rg)->reset(1);
  // A DoorKey checkpoint on a RoomGoal env: another domain.
  const auto path = save_model(dir, ModelKind::kRpn, **dk, 3);
  auto wrong = load_planner_model(path, **rg);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().message.find('\n'), std::string::npos);
  // A missing file.
  auto missing = load_planner_model(dir / "nope.pt", **dk);
  ASSERT_FALSE(missing.ok());
  // A truncated file.
  {
    std::ofstream out(dir / "trunc.pt", std::ios::binary);
    out << "PK\x03\x04 not a checkpoint";
  }
  EXPECT_FALSE(load_planner_model(dir / "trunc.pt", **dk).ok());
  // SS-only / E2E models have no oracle.
  auto e2e = load_planner_model(save_model(dir, ModelKind::kE2e, **dk, 3), **dk);
  ASSERT_TRUE(e2e.ok());
  EXPECT_FALSE(make_learned_oracle(e2e->model).ok());
}

INSTANTIATE_TEST_SUITE_P(Grid, LearnedTest, ::testing::Values("doorkey-d6", "roomgoal-kdg"));

}  // namespace
}  // namespace rpn::planning::learned
