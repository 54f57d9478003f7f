#include "support/learned_fixtures.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "rpn/envs/expert.h"
#include "rpn/models/checkpoint.h"
#include "rpn/models/modules.h"

namespace rpn::testing {

std::filesystem::path save_model(const TempDir& dir, models::ModelKind kind, const envs::Env& env,
                                 uint64_t seed, float spread) {
  const auto obs = env.observe();
  const auto& d = *env.domain();
  auto config = models::default_model_config(kind, d.name(), env.task().name, d.num_objects(),
                                             d.num_entities(), d.num_predicates(), obs.shape);
  torch::manual_seed(seed);
  models::PlannerNet net(config);
  {
    torch::NoGradGuard g;
    for (auto& p : net->parameters()) p.mul_(spread);
  }
  models::CheckpointMeta meta;
  meta.model = config;
  meta.data_sha256 = std::string(64, 'd');
  meta.epoch = 1;
  const auto path = dir / fmt::format("{}-{}.pt", models::model_kind_name(kind), seed);
  EXPECT_TRUE(models::save_checkpoint(path, meta, net).ok());
  return path;
}

std::vector<uint8_t> random_classes(Rng& rng, int cells, double atom_rate) {
  std::vector<uint8_t> c(static_cast<size_t>(cells), symbolic::kNull);
  for (auto& x : c) {
    if (rng.bernoulli(atom_rate)) x = static_cast<uint8_t>(rng.below(2));
  }
  return c;
}

void expect_close(const std::vector<float>& a, std::span<const float> b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) {
    const double tolerance = 1e-5 * std::max(1.0, std::abs(static_cast<double>(a[i])));
    ASSERT_NEAR(a[i], b[i], tolerance) << what << " [" << i << "]";
  }
}

void expect_same_episodes(const planning::learned::LoadedPlannerModel& fast,
                          const planning::learned::LoadedPlannerModel& slow, envs::Env& env,
                          const EpisodePairOptions& o) {
  EXPECT_EQ(fast.provenance.value("evaluator", ""), "plain-c++");
  EXPECT_EQ(slow.provenance.value("evaluator", ""), "libtorch");
  auto pf = planning::learned::make_learned_planner(fast.model);
  auto ps = planning::learned::make_learned_planner(slow.model);
  ASSERT_TRUE(pf.ok() && ps.ok());
  // One episode of `planner` from the draw of `seed`, with the plan text of every decision.
  auto run = [&](planning::Planner& planner, uint64_t seed, std::vector<std::string>& decisions) {
    eval::EpisodeOptions eo;
    eo.max_planner_calls = o.max_planner_calls;
    eo.on_decision = [&](const eval::Decision& dec) {
      decisions.push_back(planning::format_plan(*env.domain(), dec.plan));
    };
    EXPECT_TRUE(envs::draw_solvable(env, seed, o.tries).ok()) << "seed " << seed;
    return eval::run_episode(env, planner, eo);
  };
  for (uint64_t seed = 0; seed < static_cast<uint64_t>(o.seeds); ++seed) {
    std::vector<std::string> a, b;
    const auto ra = run(**pf, seed, a);
    const auto rb = run(**ps, seed, b);
    EXPECT_EQ(ra.outcome, rb.outcome) << fast.planner_name << " seed " << seed;
    EXPECT_EQ(ra.primitive_actions, rb.primitive_actions) << fast.planner_name << " seed " << seed;
    EXPECT_EQ(a, b) << fast.planner_name << " seed " << seed;
  }
}

}  // namespace rpn::testing
