#pragma once
// Planners backed by a trained checkpoint (docs/decisions.md E-17, E-11): RPN (regression planning
// with the learned SubgoalOracle), SS-only (serialize once, then the subgoal head on the focus
// block), RP-only (regression planning with the focus head instead of serialization) and E2E (the
// subgoal head on the whole goal, one step). The networks run through a plain-C++ evaluator
// (fast_net.h for raw rows, image_net.h for crops) when the model allows it, else through libtorch
// (models::Predictor); the `plain_torch` switch forces libtorch.
//
// Decisions are argmax with ties to class 0 (E-4): satisfied / dependency /
// reachable iff logit[1] > logit[0] (p > 0.5), each predicted goal cell takes its largest logit
// (first index on ties), Null cells leave the goal.

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <vector>
#include <string>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/models/model_config.h"
#include "rpn/planning/oracle.h"
#include "rpn/planning/planner.h"

namespace rpn::planning::learned {

struct FastWeights;
struct ImageFastWeights;

// A checkpoint loaded once, shared by the workers' planners.
struct PlannerModel {
  std::filesystem::path path;
  symbolic::DomainPtr domain;
  models::ModelConfig config;
  // At most one is set; both null: every planner loads its own Predictor (libtorch).
  std::shared_ptr<const FastWeights> fast;             // raw-row models (fast_net.h)
  std::shared_ptr<const ImageFastWeights> fast_image;  // image models (image_net.h)
  int epoch = 0;
};

struct LoadedPlannerModel {
  std::shared_ptr<const PlannerModel> model;
  std::string sha256;         // of the checkpoint file, from the one read that loaded it
  std::string planner_name;   // "rpn", "ss-only", "rp-only", "e2e"
  nlohmann::json provenance;  // {"kind", "epoch", "data_sha256", "val_sha256", "git_revision",
                              //  "config", "evaluator"}
};

// Loads and checks a checkpoint against the env's domain and observation shape, reading the file
// once. Errors are one line (missing or corrupt file, another domain, another feature width).
Result<LoadedPlannerModel> load_planner_model(const std::filesystem::path& path,
                                              const envs::Env& env, bool plain_torch = false);

// How the learned heads' outputs are read, beyond PlanOptions.
struct DecodeOptions {
  // RP-only: a focus head whose per-cell argmax is all Null (an empty focus, which the
  // reference passes on as is, E-11) gives instead the goal atom most likely in focus, with its
  // more likely class (docs/decisions.md A-7). Off: the reference's decoding.
  bool nonempty_focus = false;
};

// The focus classes (E x P; 0 False, 1 True, 2 Null) of focus-head logits (E x P x 3): the
// per-cell argmax, first index on ties; with decode.nonempty_focus an all-Null argmax becomes the
// non-Null cell of `goal` (E x P classes) with the highest max(l0, l1) - l2, in its likelier
// class (all Null still when the goal is empty).
std::vector<uint8_t> decode_focus(std::span<const float> logits, std::span<const uint8_t> goal,
                                  DecodeOptions decode);

// A new planner (own scratch / own Predictor) on a loaded model.
Result<std::unique_ptr<Planner>> make_learned_planner(std::shared_ptr<const PlannerModel> model,
                                                      PlanOptions options = {},
                                                      DecodeOptions decode = {});

// The learned SubgoalOracle of an RPN or RP-only model (for tests and tools).
Result<std::unique_ptr<SubgoalOracle>> make_learned_oracle(
    std::shared_ptr<const PlannerModel> model);

}  // namespace rpn::planning::learned
