#pragma once
// `rpn reproduce ablations`: why the grid table departs from the paper, measured one switch at a
// time (docs/decisions.md A-1 .. A-6). DoorKey only: RPN and SS-only trained on doorkey-d2 under
// each setting with several training seeds, evaluated on doorkey-d2 .. doorkey-d6.
//   data/   doorkey-{train,val}[-frozen][-tasks].h5     one pair per data switch combination
//   runs/   <kind>-s<seed>[-frozen][-tasks][-refloss][-dummy]/   shared by the settings using it
//   evals/  <setting>/<kind>-s<seed>-<task>.json; evals/epochs/<setting>-rpn-s0-e<n>-<task>.json
//   ablations.md, ablations.json, report.html          rebuilt after every setting
// Every stage goes through the StageCache of `rpn reproduce grid` (stage_cache.h): a setting that
// shares data or models with an earlier one reuses them, and a rerun resumes where it stopped.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/task_registry.h"
#include "rpn/reproduce/grid_reproduce.h"

namespace rpn::reproduce {

// One setting: the reference's behaviour for the switches that are on, ours for the rest.
struct AblationSetting {
  std::string name;         // "default", "freeze-distractors", ..., "reference"
  std::string description;  // one line
  bool freeze_distractors = false;  // data and evaluation
  bool tasks = false;               // tasks x episodes data, demos / 5 tasks
  bool reference_loss = false;      // preimage loss form
  bool dummy_rows = false;          // dummy dependency rows
  bool tie_break = false;           // networkx tie-break at evaluation
  bool reference_serialization = false;  // the reference's serialization variant (E-2) at eval
};
// default, then the reference-compatible setting (every switch), then one switch at a time.
const std::vector<AblationSetting>& ablation_settings();

struct AblationOptions {
  ReproduceOptions base;          // out, scale, seed, workers, train_jobs, force, log, paper
  int train_seeds = 3;            // training seeds base.seed .. base.seed + train_seeds - 1
  std::vector<std::string> only;  // setting names to run (empty: all), in ablation_settings order
  Status validate() const;
};

struct AblationResult {
  std::vector<StageResult> stages;
  nlohmann::json table;    // ablations.json
  std::string table_text;  // ablations.md
  double wall_seconds = 0;
};

// Errors (one line): invalid options, an unknown setting name, a stage's failure.
Result<AblationResult> reproduce_ablations(const envs::TaskRegistry& registry,
                                           const AblationOptions& options);

}  // namespace rpn::reproduce
