#pragma once
// `rpn reproduce kitchen`: the paper's Kitchen 3D table from scratch in one call, with the same
// stage cache, provenance, resume and report as `rpn reproduce grid` (grid_reproduce.h).
// Stages, each a library call in process, outputs under `out`:
//   data/   kitchen-train.h5, kitchen-val.h5       kitchen-i3-d2 teleport demonstrations
//                                                  (validation seed + 1000000, same tasks)
//   runs/   kitchen-<kind>/best.pt, metrics.jsonl  rpn, ss-only, rp-only, e2e (CNN encoder)
//   evals/  <task>-<planner>-s<seed>.json          one shard per evaluation seed: the six paper
//                                                  tasks x (four models + oracle), with motion
//                                                  planning; then the RPN sweep over every other
//                                                  kitchen-iI-dD (I 1..6, D 1..3)
//   table.md, table.json, report.html              rebuilt from the eval files on every run
//
//   reproduce::ReproduceOptions o;
//   o.out = "results/kitchen";
//   const auto scale = reproduce::kitchen_scale("quick");
//   auto result = reproduce::reproduce_kitchen(registry, o, *scale);

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/task_registry.h"
#include "rpn/reproduce/grid_reproduce.h"

namespace rpn::reproduce {

// The RPN sweep over the tasks the paper does not report.
struct SweepScale {
  int trials = 0;  // trials per evaluation seed
  int seeds = 0;   // evaluation seeds (the first `seeds` of the run's)
};

struct KitchenScale {
  ReproduceScale scale;  // demos, epochs, trials x seeds of the six paper tasks
  SweepScale sweep;
  // Every model's image encoder is frozen after this many epochs, the heads train on to
  // scale.epochs (docs/decisions.md T-13); 0: never.
  int freeze_encoder_after = 0;
  // > 0: the Adam learning rate of those frozen epochs (T-16); 0: the joint epochs' rate.
  double frozen_lr = 0;
  // scale.to_json() plus sweep_trials, sweep_seeds[, freeze_encoder_after, frozen_lr]
  nlohmann::json to_json() const;
};

// "full", "quick" or "tiny" (docs/cli.md "rpn reproduce kitchen" states the sizes and why);
// the error names the valid scales.
Result<KitchenScale> kitchen_scale(const std::string& name);

// A column of the paper's kitchen table: "kitchen-i3-d2" (the training task) first, then
// kitchen-i2-d1, -i4-d1, -i4-d3, -i6-d1, -i6-d3.
struct KitchenColumn {
  std::string task;   // the registered task, also the paper file's column name
  std::string title;  // "I=3, D=2 (train)"
  int ingredients = 0, dishes = 0;
};
const std::vector<KitchenColumn>& kitchen_columns();
// kitchen-iI-dD for I 1..6, D 1..3 that are not columns, I-major.
std::vector<std::string> kitchen_sweep_tasks();

// Errors (one line): invalid options, unreadable paper numbers, kitchen tasks missing from the
// registry, a stage's failure (naming the stage), an I/O error.
// `kitchen` sizes the run (its `scale` replaces options.scale).
Result<ReproduceResult> reproduce_kitchen(const envs::TaskRegistry& registry,
                                          const ReproduceOptions& options,
                                          const KitchenScale& kitchen);

}  // namespace rpn::reproduce
