#pragma once
// Shared by `rpn eval`, `rpn plan` and `rpn bench eval`: the planner flags
// (--planner, --model, --serialization, --max-depth) and the planner factory they select.

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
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
      .value("tie-break",
             "which independent block goes first: auto (progress for the kitchen, else "
             "lowest; T-15), lowest (atom index, L1), networkx (the "
             "reference's networkx 2.8 order, docs/decisions.md A-3), highest (atom index, "
             "T-14) or progress (finish what was started first, T-15)",
             "auto")
      .value("max-depth", "regression depth M", "10")
      .toggle("nonempty-focus",
              "RP-only: decode an all-Null focus as the goal atom most likely in focus "
              "(docs/decisions.md A-7; default: the reference's argmax)")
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

// What the planner flags say, as values (the Python module builds one from keyword arguments).
struct PlannerChoice {
  std::string planner = "model";               // "model" (the checkpoint's planner) or "oracle"
  std::optional<std::filesystem::path> model;  // checkpoint; required for "model"
  std::string serialization = "paper";         // "paper" or "reference"
  std::string tie_break = "auto";              // auto, lowest, networkx, highest, progress
  int max_depth = 10;                          // M, in [1, 1000]
  bool plain_torch = false;                    // libtorch instead of the plain-C++ evaluator
  bool nonempty_focus = false;                 // RP-only focus decoding
};

// `probe` is an env of the task (its domain and observation shape check the checkpoint).
inline Result<PlannerSelection> select_planner(const PlannerChoice& choice,
                                               const envs::Env& probe) {
  const symbolic::DomainPtr domain = probe.domain();
  planning::PlanOptions options;
  const std::string& ser = choice.serialization;
  if (ser == "paper") {
    options.serialize.mode = planning::SerializationMode::kPaper;
  } else if (ser == "reference") {
    options.serialize.mode = planning::SerializationMode::kReference;
  } else {
    return Error{"--serialization: '" + ser + "' is not one of paper, reference"};
  }
  if (choice.tie_break == "auto") {
    options.serialize.tie_break = planning::default_tie_break(domain->name());
  } else if (auto t = planning::parse_tie_break(choice.tie_break)) {
    options.serialize.tie_break = *t;
  } else {
    return Error{"--tie-break: '" + choice.tie_break +
                 "' is not one of auto, lowest, networkx, highest, progress"};
  }
  if (choice.max_depth < 1 || choice.max_depth > 1000) {
    return Error{"option '--max-depth': " + std::to_string(choice.max_depth) +
                 " is outside [1, 1000]"};
  }
  options.max_depth = choice.max_depth;
  RPN_RETURN_IF_ERROR(options.validate());

  const std::string& planner = choice.planner;
  PlannerSelection sel;
  if (planner == "oracle") {
    if (choice.model.has_value()) return Error{"--planner oracle takes no --model"};
    sel.name = "oracle";
    sel.model = nullptr;
    sel.factory = [domain, options]() { return planning::make_oracle_planner(domain, options); };
    return sel;
  }
  if (planner != "model") {
    return Error{"--planner: '" + planner + "' is not one of model, oracle"};
  }
  if (!choice.model.has_value()) return Error{"--model is required (or use --planner oracle)"};
  const std::filesystem::path path = *choice.model;
#ifdef RPN_WITH_TORCH
  auto loaded = planning::learned::load_planner_model(path, probe, choice.plain_torch);
  if (!loaded.ok()) return loaded.error();
  auto sha = sha256_file(path);
  if (!sha.ok()) return sha.error();
  sel.name = loaded->planner_name;
  sel.model = loaded->provenance;
  sel.model["path"] = path.string();
  sel.model["sha256"] = *sha;
  auto shared = loaded->model;
  planning::learned::DecodeOptions decode;
  decode.nonempty_focus = choice.nonempty_focus;
  if (decode.nonempty_focus) sel.model["nonempty_focus"] = true;
  sel.factory = [shared, options, decode]() {
    return planning::learned::make_learned_planner(shared, options, decode);
  };
  return sel;
#else
  (void)path;
  return Error{
      "this rpn was built without libtorch (RPN_WITH_TORCH=OFF): --model is "
      "unavailable; use --planner oracle"};
#endif
}

// The same from the command line's flags.
inline Result<PlannerSelection> select_planner(const Flags& flags, const envs::Env& probe) {
  PlannerChoice choice;
  choice.planner = *flags.get("planner");
  if (flags.has("model")) choice.model = std::filesystem::path(*flags.get("model"));
  choice.serialization = *flags.get("serialization");
  choice.tie_break = *flags.get("tie-break");
  auto depth = flags.get_int("max-depth", 1, 1000);
  if (!depth.ok()) return depth.error();
  choice.max_depth = static_cast<int>(*depth);
  choice.plain_torch = flags.has("plain-torch");
  choice.nonempty_focus = flags.has("nonempty-focus");
  return select_planner(choice, probe);
}

}  // namespace rpn::cli
