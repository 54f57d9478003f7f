#pragma once
// Shared by `rpn eval`, `rpn plan` and `rpn bench eval`: the planner flags
// (--planner, --model, --serialization, --max-depth) and the planner factory they select.

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "flags.h"
#include "rpn/base/hash.h"
#include "rpn/eval/evaluate.h"
#include "rpn/planning/ground_truth_oracle.h"
#include "rpn/symbolic/domain.h"

#ifdef RPN_WITH_TORCH
#include "rpn/planning/learned/learned_planners.h"
#endif

namespace rpn::cli {

inline void add_planner_flags(FlagParser& p) {
  p.value("planner",
          "model (the checkpoint's planner: rpn, ss-only, rp-only or e2e) or oracle (ground "
          "truth, no --model)",
          "model")
      .value("model", "checkpoint file (rpn train's best.pt)")
      .value("serialization", "paper (learning.md L1) or reference (the reference code's variant)",
             "paper")
      .value("max-depth", "regression depth M", "10")
      .toggle("plain-torch",
              "run the networks through libtorch instead of the plain-C++ "
              "evaluator (slower; for checking)");
}

// The planner the flags select, as a factory (one planner per worker) plus a description of the
// model for the results' provenance ({"path", "sha256", "kind", "data_sha256", ...}; null for
// the oracle).
struct PlannerSelection {
  eval::PlannerFactory factory;
  nlohmann::json model;
  std::string name;
};

// `probe` is an env of the task (its domain and observation shape check the checkpoint).
inline Result<PlannerSelection> select_planner(const Flags& flags, const envs::Env& probe) {
  const symbolic::DomainPtr domain = probe.domain();
  planning::PlanOptions options;
  const std::string ser = *flags.get("serialization");
  if (ser == "paper") {
    options.serialize.mode = planning::SerializationMode::kPaper;
  } else if (ser == "reference") {
    options.serialize.mode = planning::SerializationMode::kReference;
  } else {
    return Error{"--serialization: '" + ser + "' is not one of paper, reference"};
  }
  auto depth = flags.get_int("max-depth", 1, 1000);
  if (!depth.ok()) return depth.error();
  options.max_depth = static_cast<int>(*depth);
  RPN_RETURN_IF_ERROR(options.validate());

  const std::string planner = *flags.get("planner");
  PlannerSelection sel;
  if (planner == "oracle") {
    if (flags.has("model")) return Error{"--planner oracle takes no --model"};
    sel.name = "oracle";
    sel.model = nullptr;
    sel.factory = [domain, options]() { return planning::make_oracle_planner(domain, options); };
    return sel;
  }
  if (planner != "model") {
    return Error{"--planner: '" + planner + "' is not one of model, oracle"};
  }
  if (!flags.has("model")) return Error{"--model is required (or use --planner oracle)"};
  const std::filesystem::path path = *flags.get("model");
#ifdef RPN_WITH_TORCH
  auto loaded = planning::learned::load_planner_model(path, probe, flags.has("plain-torch"));
  if (!loaded.ok()) return loaded.error();
  auto sha = sha256_file(path);
  if (!sha.ok()) return sha.error();
  sel.name = loaded->planner_name;
  sel.model = loaded->provenance;
  sel.model["path"] = path.string();
  sel.model["sha256"] = *sha;
  auto shared = loaded->model;
  sel.factory = [shared, options]() {
    return planning::learned::make_learned_planner(shared, options);
  };
  return sel;
#else
  (void)path;
  return Error{
      "this rpn was built without libtorch (RPN_WITH_TORCH=OFF): --model is "
      "unavailable; use --planner oracle"};
#endif
}

}  // namespace rpn::cli
