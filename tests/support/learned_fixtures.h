#pragma once
// Shared by the learned-planner tests (needs libtorch): checkpoints of freshly initialised
// networks (libtorch defaults, seeded) saved as real files, random goal classes, a 1e-5
// comparison of every head, and episodes of both evaluators from the same draws.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "rpn/base/rng.h"
#include "rpn/envs/env.h"
#include "rpn/eval/episode.h"
#include "rpn/models/model_config.h"
#include "rpn/models/predictor.h"
#include "rpn/planning/learned/learned_planners.h"
#include "rpn/symbolic/goal.h"
#include "test_util.h"

namespace rpn::testing {

// A checkpoint of a `kind` network for the env's domain; weights scaled by `spread` (so that
// ReLUs switch and logits differ clearly).
std::filesystem::path save_model(const TempDir& dir, models::ModelKind kind, const envs::Env& env,
                                 uint64_t seed, float spread = 2.0f);

// E*P goal classes, each cell an atom (False / True) with probability `atom_rate`, else Null.
std::vector<uint8_t> random_classes(Rng& rng, int cells, double atom_rate);

// |a - b| <= 1e-5 * max(1, |a|): 1e-5 absolute for logits up to 1, relative beyond (a trained
// kitchen logit of 30 carries float rounding of ~1e-5 in either evaluator).
void expect_close(const std::vector<float>& a, std::span<const float> b, const char* what);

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

// What expect_same_episodes runs: episodes from seeds 0 .. seeds - 1, each drawn with
// envs::draw_solvable(env, seed, tries), of at most max_planner_calls decisions.
struct EpisodePairOptions {
  int seeds = 2;
  int tries = 50;
  int max_planner_calls = 4;
};

// The learned planners of `fast` (plain-C++ evaluator) and `slow` (libtorch) on the same draws:
// expects their provenance to name the evaluators, and per episode the same outcome, the same
// number of primitive actions and the same decisions (plans as printed, p(reachable) to 3
// decimals).
void expect_same_episodes(const planning::learned::LoadedPlannerModel& fast,
                          const planning::learned::LoadedPlannerModel& slow, envs::Env& env,
                          const EpisodePairOptions& o);

}  // namespace rpn::testing
