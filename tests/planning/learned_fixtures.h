#pragma once
// Shared by the learned-planner tests: checkpoints of freshly initialised networks (libtorch
// defaults, seeded) saved as real files, random goal classes and a 1e-5 comparison.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <span>
#include <vector>

#include "rpn/base/rng.h"
#include "rpn/envs/env.h"
#include "rpn/models/checkpoint.h"
#include "rpn/models/modules.h"
#include "rpn/models/predictor.h"
#include "rpn/symbolic/goal.h"
#include "test_util.h"

namespace rpn::planning::learned {

// A checkpoint of a `kind` network for the env's domain; weights scaled by `spread` (so that
// ReLUs switch and logits differ clearly).
inline std::filesystem::path save_model(const rpn::testing::TempDir& dir, models::ModelKind kind,
                                        const envs::Env& env, uint64_t seed, float spread = 2.0f) {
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

// E*P goal classes, each cell an atom (False / True) with probability `atom_rate`, else Null.
inline std::vector<uint8_t> random_classes(Rng& rng, int cells, double atom_rate) {
  std::vector<uint8_t> c(static_cast<size_t>(cells), symbolic::kNull);
  for (auto& x : c) {
    if (rng.bernoulli(atom_rate)) x = static_cast<uint8_t>(rng.below(2));
  }
  return c;
}

// |a - b| <= 1e-5 * max(1, |a|): 1e-5 absolute for logits up to 1, relative beyond (a trained
// kitchen logit of 30 carries float rounding of ~1e-5 in either evaluator).
inline void expect_close(const std::vector<float>& a, std::span<const float> b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) {
    const double tolerance = 1e-5 * std::max(1.0, std::abs(static_cast<double>(a[i])));
    ASSERT_NEAR(a[i], b[i], tolerance) << what << " [" << i << "]";
  }
}

// Every head of `kind` on one goal-class vector (set_state already called on both): the plain-C++
// evaluator `fast` (FastNet or ImageFastNet) against libtorch's `pred`.
template <typename FastNetT>
void expect_heads_match(models::Predictor& pred, FastNetT& fast, const symbolic::Domain& d,
                        const std::vector<uint8_t>& classes) {
  using models::ModelKind;
  const ModelKind kind = pred.kind();
  if (kind == ModelKind::kRpn || kind == ModelKind::kRpOnly) {
    auto ref = pred.preimage_reachable(classes);
    std::vector<float> pre(ref.preimage.size()), reach(2);
    fast.preimage_reachable(classes, pre, reach);
    expect_close(ref.preimage, pre, "preimage");
    expect_close({ref.reachable[0], ref.reachable[1]}, reach, "reachable");
  }
  if (kind == ModelKind::kSsOnly || kind == ModelKind::kE2e) {
    auto ref = pred.subgoal(classes);
    std::vector<float> out(ref.size());
    fast.subgoal(classes, out);
    expect_close(ref, out, "subgoal");
  }
  if (kind == ModelKind::kRpOnly) {
    auto ref = pred.focus(classes);
    std::vector<float> out(ref.size());
    fast.focus(classes, out);
    expect_close(ref, out, "focus");
  }
  if (kind == ModelKind::kRpn || kind == ModelKind::kSsOnly) {
    const auto goal = symbolic::Goal::from_classes(d, classes);
    if (goal.size() < 2) return;
    auto ref_s = pred.satisfied(goal.atoms());
    std::vector<float> sat(ref_s.size());
    fast.satisfied(goal.atoms(), sat);
    expect_close(ref_s, sat, "satisfied");
    auto ref_d = pred.dependency(goal.atoms());
    std::vector<float> dep(ref_d.size());
    fast.dependency(goal.atoms(), dep);
    expect_close(ref_d, dep, "dependency");
  }
}

}  // namespace rpn::planning::learned
