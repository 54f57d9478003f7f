// The plain-C++ image evaluator (image_net.h) on Kitchen 3D: its outputs equal libtorch's
// (models::Predictor) within 1e-5 for every model kind on real rendered observations, for
// freshly initialised networks and for a network trained at tiny scale inside the test; the crop
// cache re-encodes only changed crops and returns bit-identical features; whole RPN episodes make
// the same decisions with either evaluator.

#include "rpn/planning/learned/image_net.h"

#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>

#include "rpn/data/recorder.h"
#include "rpn/data/step_store.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/kitchen/kitchen_env.h"
#include "rpn/eval/episode.h"
#include "rpn/models/predictor.h"
#include "rpn/planning/learned/learned_planners.h"
#include "rpn/train/trainer.h"
#include "support/learned_fixtures.h"
#include "test_util.h"

namespace rpn::planning::learned {
namespace {

using models::ModelKind;
using namespace rpn::testing;  // NOLINT: the learned fixtures

std::unique_ptr<envs::kitchen::KitchenEnv> make_kitchen(int ingredients, int dishes) {
  envs::kitchen::KitchenEnvOptions o;
  o.task = envs::kitchen::KitchenTaskSpec{
      .ingredients = ingredients, .dishes = dishes, .max_per_dish = ingredients};
  o.controller.teleport = true;
  auto env = envs::kitchen::KitchenEnv::create(o);
  EXPECT_TRUE(env.ok()) << (env.ok() ? "" : env.error().message);
  return std::move(*env);
}

// Observations along an expert demonstration (one per recorded step: the initial state, then
// the state after each primitive action); the env is left at that demonstration's problem.
std::vector<envs::Observation> expert_states(envs::Env& env, uint64_t seed, int max_states) {
  std::vector<envs::Observation> out;
  auto ep = data::record_demonstration(env, seed, 0);
  EXPECT_TRUE(ep.ok()) << (ep.ok() ? "" : ep.error().message);
  if (!ep.ok()) return out;
  for (const auto& step : ep->steps) {
    if (static_cast<int>(out.size()) >= max_states) break;
    envs::Observation o;
    o.shape = ep->observation_shape;
    o.data = step.observation;
    out.push_back(std::move(o));
  }
  return out;
}

// Every head of `path`'s model, libtorch against the image evaluator, on `states`.
void expect_parity(const std::filesystem::path& path, const envs::Env& env,
                   const std::vector<envs::Observation>& states, uint64_t seed) {
  auto pred = models::Predictor::load(path);
  ASSERT_TRUE(pred.ok()) << pred.error().message;
  const ModelKind kind = pred->kind();
  auto fw = make_image_fast_weights(pred->config(), pred->state_dict());
  ASSERT_TRUE(fw.ok()) << fw.error().message;
  ImageFastNet fast(*fw);
  const auto& d = *env.domain();
  Rng rng(derive_seed(seed, "image-net-test", static_cast<uint64_t>(kind)));
  const auto goal_classes = symbolic::Goal::make(d, env.problem().goal)->to_classes(d);
  for (const auto& obs : states) {
    ASSERT_TRUE(pred->set_state(obs).ok());
    ASSERT_TRUE(fast.set_state(obs).ok());
    for (int q = 0; q < 3; ++q) {
      // The task's goal, then sparse random goals (a kitchen goal has a few of its 1710 cells).
      const auto classes = q == 0 ? goal_classes : random_classes(rng, d.num_cells(), 0.004 * q);
      expect_heads_match(*pred, fast, d, classes);
    }
  }
}

TEST(ImageNet, MatchesLibtorchForEveryKind) {
  rpn::testing::TempDir dir;
  auto env = make_kitchen(3, 2);
  const auto states = expert_states(*env, 3, 4);
  ASSERT_GE(states.size(), 3u);
  for (ModelKind kind :
       {ModelKind::kRpn, ModelKind::kSsOnly, ModelKind::kRpOnly, ModelKind::kE2e}) {
    SCOPED_TRACE(models::model_kind_name(kind));
    expect_parity(save_model(dir, kind, *env, 7, 1.0f), *env, states, 1);
  }
}

TEST(ImageNet, CropCacheReencodesOnlyChangedCropsAndIsExact) {
  rpn::testing::TempDir dir;
  auto env = make_kitchen(3, 2);
  const auto states = expert_states(*env, 5, 6);
  ASSERT_GE(states.size(), 4u);
  auto pred = models::Predictor::load(save_model(dir, ModelKind::kRpn, *env, 3, 1.0f));
  ASSERT_TRUE(pred.ok());
  auto fw = make_image_fast_weights(pred->config(), pred->state_dict());
  ASSERT_TRUE(fw.ok());
  ImageFastNet cached(*fw);
  const int n = env->domain()->num_objects();
  const size_t crop = 24 * 24 * 3;
  for (size_t s = 0; s < states.size(); ++s) {
    ASSERT_TRUE(cached.set_state(states[s]).ok());
    // Distinct crops not seen in earlier states are exactly the ones encoded.
    auto crop_of = [&](size_t t, int o) {
      return std::string(reinterpret_cast<const char*>(states[t].data.data()) + o * crop, crop);
    };
    std::set<std::string> seen, fresh;
    for (size_t t = 0; t < s; ++t) {
      for (int o = 0; o < n; ++o) seen.insert(crop_of(t, o));
    }
    for (int o = 0; o < n; ++o) {
      if (!seen.count(crop_of(s, o))) fresh.insert(crop_of(s, o));
    }
    EXPECT_EQ(cached.last_encoded(), static_cast<int>(fresh.size())) << "state " << s;
    if (s > 0) {
      EXPECT_LT(cached.last_encoded(), n) << "state " << s;
    }
    // Bit-identical to an evaluator without history.
    ImageFastNet clean(*fw);
    ASSERT_TRUE(clean.set_state(states[s]).ok());
    const auto a = cached.object_features();
    const auto b = clean.object_features();
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << "state " << s;
  }
}

// A network trained for two epochs on a few kitchen-i1-d1 demonstrations: parity of every head,
// then identical RPN episodes with either evaluator.
TEST(ImageNet, TrainedModelMatchesLibtorchAndEpisodesAgree) {
  rpn::testing::TempDir dir;
  auto env = make_kitchen(1, 1);
  const auto& dom = *env->domain();
  auto demos = [&](uint64_t seed, int count) {
    auto out = std::make_shared<std::vector<data::Episode>>();
    for (int i = 0; i < count; ++i) {
      auto ep = data::record_demonstration(*env, derive_seed(seed, "demo", i), i);
      EXPECT_TRUE(ep.ok()) << ep.error().message;
      out->push_back(std::move(*ep));
    }
    return out;
  };
  train::TrainInputs in;
  in.train =
      *data::StepStore::from_episodes(*demos(0, 6), dom.num_entities(), dom.num_predicates());
  in.val =
      *data::StepStore::from_episodes(*demos(1000000, 2), dom.num_entities(), dom.num_predicates());
  in.domain = dom.name();
  in.task = env->task().name;
  in.num_objects = dom.num_objects();
  in.num_entities = dom.num_entities();
  in.num_predicates = dom.num_predicates();
  train::TrainOptions o;
  o.out = dir / "run";
  o.epochs = 2;
  o.batch_size = 8;
  o.workers = 0;
  o.quiet = true;
  auto r = train::train_model(o, in);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto path = dir / "run" / "epoch_2.pt";

  auto bigger = make_kitchen(3, 2);
  expect_parity(path, *bigger, expert_states(*bigger, 9, 4), 2);

  auto fast = load_planner_model(path, *env, false);
  auto slow = load_planner_model(path, *env, true);
  ASSERT_TRUE(fast.ok() && slow.ok());
  expect_same_episodes(*fast, *slow, *env, {.seeds = 2, .tries = 50, .max_planner_calls = 4});
}

TEST(ImageNet, RejectsWrongObservations) {
  rpn::testing::TempDir dir;
  auto env = make_kitchen(1, 1);
  env->reset(0);
  auto pred = models::Predictor::load(save_model(dir, ModelKind::kE2e, *env, 1));
  ASSERT_TRUE(pred.ok());
  auto fw = make_image_fast_weights(pred->config(), pred->state_dict());
  ASSERT_TRUE(fw.ok());
  ImageFastNet net(*fw);
  envs::Observation bad = env->observe();
  bad.data.resize(bad.data.size() - 3);
  auto st = net.set_state(bad);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message.find('\n'), std::string::npos);
  // A state dict with a missing parameter names it.
  auto sd = pred->state_dict();
  sd.erase(sd.begin());
  auto missing = make_image_fast_weights(pred->config(), sd);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("encoder.conv1"), std::string::npos)
      << missing.error().message;
}

}  // namespace
}  // namespace rpn::planning::learned
