#pragma once
// The kitchen table of `rpn reproduce kitchen`: success and subgoal completion per planner on the
// six paper tasks beside the paper's, the I=6, D=3 error breakdown, and the RPN sweep (success
// against I and D), as table.json, table.md and report.html (layout: docs/data-format.md
// "Reproduction results"). Pure functions of their inputs; the writers are report_parts.h's.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/reproduce/kitchen_reproduce.h"
#include "rpn/reproduce/paper.h"
#include "rpn/reproduce/tables.h"

namespace rpn::reproduce {

struct KitchenTableInputs {
  KitchenScale scale;
  PaperKitchen paper;
  // "<task> <planner>" -> the evaluation over all its seed shards: "success_rate",
  // "subgoal_completion", "errors" ({mean, se} fractions, as eval::report_to_json), "trials"
  // (per seed), "seeds", "evals" (the shard paths). Planners: learned_planners() and "oracle" on
  // every column; "rpn" on every sweep task.
  std::map<std::string, nlohmann::json> evals;
  std::map<std::string, nlohmann::json> data;                  // "kitchen-train" -> stage info
  std::map<std::string, nlohmann::json> models;                // "kitchen-rpn" -> stage info
  std::map<std::string, std::vector<nlohmann::json>> metrics;  // "kitchen-rpn" -> metrics.jsonl
  std::vector<StageResult> stages;
  nlohmann::json provenance;                          // provenance_json + "seeds"
  nlohmann::json episodes = nlohmann::json::array();  // example episode sets (episodes.h)
};

// The shards of one (task, planner), each an eval results JSON of one seed, as one evaluation:
// mean and standard error over the seeds (sample std / sqrt(seeds), 0 for one seed; the
// definition of eval::evaluate). Errors: no shard, a shard without per_seed counts.
Result<nlohmann::json> combine_seed_shards(const std::vector<nlohmann::json>& shards);

// Errors: an evaluation missing for a column / sweep task and planner, or without its fields.
Result<Tables> build_kitchen_tables(const KitchenTableInputs& in);

}  // namespace rpn::reproduce
