#pragma once
// `rpn reproduce grid`: the paper's grid table from scratch in one call (issue "Reproduction";
// docs/decisions.md R-17). Stages, each a library call in process, outputs under `out`:
//   data/    <domain>-train.h5, <domain>-val.h5     data::generate_dataset (doorkey-d2,
//                                                   roomgoal-train; validation seed + 1000000)
//   runs/    <domain>-<kind>/best.pt, metrics.jsonl train::train_model for rpn, ss-only,
//                                                   rp-only, e2e per domain
//   evals/   <task>-<planner>.json                  eval::evaluate of every column with the
//                                                   domain's four models and the oracle
//   table.md, table.json, report.html               always rebuilt from the eval files
// Stages go through the StageCache (stage_cache.h): a rerun reuses a stage whose record matches
// (config and output sha256s) and redoes it otherwise (and every stage fed by its outputs, since
// their configs hold the input hashes); an interrupted training resumes. `force` redoes
// everything. The data, training and evaluation stages are pipeline_stages.h's, shared with
// `rpn reproduce kitchen` (kitchen_reproduce.h).
//
//   reproduce::ReproduceOptions o;
//   o.out = "results/grid";
//   o.scale = reproduce::quick_scale();
//   auto result = reproduce::reproduce_grid(registry, o);

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/task_registry.h"
#include "rpn/reproduce/stage_cache.h"

namespace rpn::reproduce {

// How big each stage is.
struct ReproduceScale {
  std::string name;         // "full", "quick", "tiny"
  int64_t train_demos = 0;  // per domain
  int64_t val_demos = 0;    // per domain
  int epochs = 0;           // training epochs per model
  int trials = 0;           // evaluation trials per seed
  int seeds = 0;            // evaluation seeds
  nlohmann::json to_json() const;
};
// The scale: 5000 + 500 demos, the trainer's default epochs, 1000 trials x 5 seeds.
ReproduceScale full_scale();
// <= 10 minutes on 2 cores (~2 CPU-minutes): 1000 + 200 demos, 16 epochs, 100 trials x 2 seeds.
ReproduceScale quick_scale();
// Seconds, for the end-to-end test: 40 + 20 demos, 1 epoch, 6 trials x 1 seed.
ReproduceScale tiny_scale();

struct ReproduceOptions {
  std::filesystem::path out;  // results directory
  ReproduceScale scale = full_scale();
  uint64_t seed = 0;            // training data and training seed; validation data seed + 1000000
                                // (D-5); evaluation seeds seed .. seed + scale.seeds - 1
  int workers = 1;              // threads for generation, batch building and evaluation; 1..64
  int train_jobs = 0;           // models trained at once; 0 = workers; each gets
                                // max(1, workers / jobs) torch threads
  bool force = false;           // redo every stage
  std::filesystem::path paper;  // the paper's numbers (configs/paper/grid.json)
  std::string command_line;     // for provenance
  bool quiet = false;           // no progress bars (stage lines still go to `log`)
  std::function<void(const std::string&)> log;  // one line per stage event; null: stdout
  // Tests: every training stage stops after this many epochs and the run fails as interrupted
  // (a rerun without it resumes). 0 = off.
  int train_stop_after = 0;
  Status validate() const;
};

struct ReproduceResult {
  std::vector<StageResult> stages;
  std::filesystem::path table_md, table_json, report_html;
  nlohmann::json table;    // the contents of table.json
  std::string table_text;  // the contents of table.md
  double wall_seconds = 0.0;
};

// Errors (one line): invalid options, unreadable paper numbers, a stage's failure (naming the
// stage), an I/O error.
Result<ReproduceResult> reproduce_grid(const envs::TaskRegistry& registry,
                                       const ReproduceOptions& options);

}  // namespace rpn::reproduce
