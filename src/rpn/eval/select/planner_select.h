#pragma once
// The planner that a PlannerChoice selects, as a factory (one planner per worker) plus the
// model's provenance: `rpn eval`, `rpn plan`, `rpn bench eval` and the Python module build a
// PlannerChoice and call select_planner, so they share every check and message (PY-5).
//
//   eval::PlannerChoice c;  // planner "model"
//   c.model = "runs/rpn/best.pt";
//   env->reset(0);          // a valid state for the checkpoint's observation-shape check
//   auto sel = eval::select_planner(c, *env);  // reads the checkpoint once
//   auto report = eval::evaluate(options, make_env, sel->factory);

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/eval/evaluate.h"
#include "rpn/planning/planner.h"

namespace rpn::eval {

// What the planner flags say, as values.
struct PlannerChoice {
  std::string planner = "model";               // "model" (the checkpoint's planner) or "oracle"
  std::optional<std::filesystem::path> model;  // checkpoint; required for "model"
  std::string serialization = "paper";         // "paper" or "reference"
  std::string tie_break = "auto";              // auto, lowest, networkx, highest, progress
  int max_depth = 10;                          // M, in [1, 1000]
  bool plain_torch = false;                    // libtorch instead of the plain-C++ evaluator
  bool nonempty_focus = false;                 // RP-only focus decoding (docs/decisions.md A-7)
};

struct PlannerSelection {
  PlannerFactory factory;
  // The model for the results' provenance: the checkpoint's {"kind", "epoch", "data_sha256",
  // ..., "path", "sha256"}; null for the oracle.
  nlohmann::json model;
  std::string name;  // "oracle", "rpn", "ss-only", "rp-only", "e2e"
};

// `probe`: an env of the task, reset (its domain and observation shape check the checkpoint).
// Errors (one line, naming the flag): an unknown serialization, tie-break or planner, a depth
// outside [1, 1000], --model with the oracle or missing for a model, the checkpoint loader's
// (missing or corrupt file, another domain or observation), a build without libtorch.
Result<PlannerSelection> select_planner(const PlannerChoice& choice, const envs::Env& probe);

}  // namespace rpn::eval
