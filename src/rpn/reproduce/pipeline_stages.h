#pragma once
// The data, training, evaluation and example-episode stages that `rpn reproduce grid` and `rpn
// reproduce kitchen` share, each one StageCache stage around a library call
// (data::generate_dataset, train::train_model, eval::evaluate, eval::record_episode). The pipelines
// only choose tasks, sizes and file names.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/task_registry.h"
#include "rpn/eval/evaluate.h"
#include "rpn/planning/serialize.h"
#include "rpn/reproduce/grid_reproduce.h"
#include "rpn/reproduce/stage_cache.h"
#include "rpn/train/trainer.h"

namespace rpn::reproduce {

// ---- data -------------------------------------------------------------------------------------

struct DataStage {
  std::string key;        // "doorkey-train": the file data/<key>.h5 and the stage name
  std::string task;       // the registered task generated
  int64_t demos = 0;      // demonstrations
  uint64_t seed = 0;      // generation seed
  bool teleport = false;  // kitchen: no motion planning (recorded in the config when set)
  // Grid ablation switches (data::GenerateOptions; in the config when set).
  bool freeze_distractors = false;
  int64_t tasks = 0;
  // Optional: adds fields to the stage info from the finished file (the RoomGoal mix).
  std::function<Status(const std::filesystem::path&, nlohmann::json&)> annotate;
};

// Returns the stage info plus "path" (relative), "sha256", "seed" and "task".
Result<nlohmann::json> run_data_stage(StageCache& cache, const envs::TaskRegistry& registry,
                                      const ReproduceOptions& options, const DataStage& stage);

// ---- training ---------------------------------------------------------------------------------

// Training inputs opened once for the several models trained on them (streamed step stores,
// train::open_train_inputs); the one place where dataset files become train::TrainInputs.
// Thread-safe (parallel training stages share it; the step stores' reads are thread-safe).
class TrainData {
 public:
  // `train` / `val`: data stage infos (path relative to `out`, sha256, task). Errors: the
  // reader's, a file of another task than its stage recorded, or hashes that differ from the
  // stage records.
  Result<train::TrainInputs> inputs(const std::filesystem::path& out, const nlohmann::json& train,
                                    const nlohmann::json& val);
  void clear() {
    std::lock_guard<std::mutex> lock(mu_);
    opened_.clear();
  }

 private:
  std::mutex mu_;
  std::map<std::string, train::TrainInputs> opened_;  // "<train path> <val path>" -> inputs
};

struct TrainStage {
  std::string name;           // "train doorkey rpn"
  std::string dir;            // run directory under runs/: "doorkey-rpn"
  std::string kind;           // "rpn", "ss-only", "rp-only", "e2e"
  std::string domain;         // recorded in the config
  nlohmann::json train, val;  // data stage infos
  int batch_workers = -1;     // batch-building threads; -1: options.workers - 1
  int threads = 1;            // torch intra-op threads
  // Set: goal inputs with / without their Null channel (T-12), recorded in the config.
  std::optional<bool> goal_null_input;
  std::optional<uint64_t> seed;  // training seed; unset: options.seed
  // Ablation switches (train::TrainOptions; in the config, via to_json, when set).
  train::PreimageLoss preimage_loss = train::PreimageLoss::kMasked;
  bool dummy_dependency_rows = false;
  // > 0: the image encoder is frozen from epoch K + 1 on (docs/decisions.md T-13).
  int freeze_encoder_after = 0;
  double frozen_lr = 0;  // > 0: the frozen epochs' learning rate (T-16)

  // "train <domain> <kind>" into runs/<domain>-<kind>, on the data stages "<domain>-train" and
  // "<domain>-val" of `data` (stage infos by key).
  static TrainStage of(const std::string& domain, const std::string& kind,
                       const std::map<std::string, nlohmann::json>& data);
};

// Trains into runs/<dir> (best.pt, metrics.jsonl); an interrupted run of the same config resumes
// from its last epoch checkpoint. Returns the stage info plus "path" (best.pt), "sha256",
// "metrics".
Result<nlohmann::json> run_train_stage(StageCache& cache, const ReproduceOptions& options,
                                       TrainData& data, const TrainStage& stage);

// Every stage, up to options.train_jobs (default options.workers) of them at once, each with
// max(1, workers / jobs) torch threads (docs/decisions.md R-13): a model's weights do not depend on
// the threads, so the results are those of the stages run one after another. Returns the infos by
// TrainStage::dir; on an error, the running stages finish (their work is kept) and the first error
// in stage order is returned.
Result<std::map<std::string, nlohmann::json>> run_train_stages(
    StageCache& cache, const ReproduceOptions& options, TrainData& data,
    const std::vector<TrainStage>& stages);

// The metrics.jsonl lines of every trained model (train stage infos by key), by the same keys.
Result<std::map<std::string, std::vector<nlohmann::json>>> read_metrics(
    const std::filesystem::path& out, const std::map<std::string, nlohmann::json>& models);

// ---- evaluation -------------------------------------------------------------------------------

struct EvalStage {
  std::string name;             // "eval doorkey-d6 rpn"
  std::string task;             // the registered task
  std::string planner;          // "rpn", ..., or "oracle"
  std::filesystem::path out;    // the results JSON
  nlohmann::json model;         // train stage info of the model; null for the oracle
  eval::EvalOptions eval;       // trials, seeds, first seed, workers, progress
  nlohmann::json extra_config;  // fields added to the stage config (e.g. the controller)
  // Serialization (E-1, E-2, A-3); the tie-break is in the config when not the default.
  planning::SerializationMode serialization = planning::SerializationMode::kPaper;
  planning::TieBreak tie_break = planning::TieBreak::kLowest;
};

// Returns the results JSON (eval::report_to_json) plus "path" (relative) and "sha256".
Result<nlohmann::json> run_eval_stage(StageCache& cache, const envs::TaskRegistry& registry,
                                      const ReproduceOptions& options, const EvalStage& stage);

// ---- example episodes -------------------------------------------------------------------------

// A trial to show: evaluation seed, trial, and the outcome the evaluation recorded ("success",
// "no_prec", ...).
struct EpisodePick {
  uint64_t seed = 0;
  int trial = 0;
  std::string expected;
};

// From one task's evaluation results (eval::report_to_json files, in seed order): the first
// success, then the first listed trial of each failure kind in eval::kAllOutcomes order. A
// success is a trial absent from the `failures` list; when that list was cut short
// (EvalReport::kMaxListedFailures), only trials before its last entry count.
std::vector<EpisodePick> pick_episodes(const std::vector<nlohmann::json>& evals);

struct EpisodeStage {
  std::string task;                   // the registered task
  std::string planner;                // "rpn", ... or "oracle"
  nlohmann::json model;               // train stage info; null for the oracle
  std::vector<nlohmann::json> evals;  // its results JSONs (run_eval_stage), seed order
  int max_frames = 150;               // per episode (eval::RecordOptions::max_frames)
  // The evaluations' tie-break (EvalStage::tie_break): a replay must plan as they did.
  planning::TieBreak tie_break = planning::TieBreak::kLowest;
};

// "episodes <task> <planner>": every pick replayed with eval::record_episode into
// episodes/<task>-<planner>/s<seed>-t<trial>/ (frames and index.html, a viewer), listed in
// episodes/<task>-<planner>/index.json (docs/data-format.md). Returns that index plus "path".
Result<nlohmann::json> run_episode_stage(StageCache& cache, const envs::TaskRegistry& registry,
                                         const ReproduceOptions& options,
                                         const EpisodeStage& stage);
// Every stage in order; their indexes as a JSON array (the tables' `episodes`).
Result<nlohmann::json> run_episode_stages(StageCache& cache, const envs::TaskRegistry& registry,
                                          const ReproduceOptions& options,
                                          const std::vector<EpisodeStage>& stages);

}  // namespace rpn::reproduce

namespace rpn::reproduce {

// ---- the end of a pipeline ----------------------------------------------------------------------

// Validation data seed = seed + kValSeedOffset (docs/decisions.md D-5, R-2).
inline constexpr uint64_t kValSeedOffset = 1000000;

// The paper file's columns must be `expected` in order, with a success row for every learned
// planner (`rows`: the planners it has); the file could be edited.
Status check_paper_layout(const std::vector<std::string>& columns,
                          const std::vector<std::string>& expected,
                          const std::vector<std::string>& rows);

// provenance_json plus "seeds" {train_data, val_data, training, eval [...]}.
nlohmann::json run_provenance(const ReproduceOptions& options);

// The tables of a finished pipeline: fills `result` (stages, tables, timing) and writes
// table.md, table.json, report.html and paper.json (a copy of options.paper, which the report
// links) atomically into options.out.
struct Tables;
Status write_tables(const ReproduceOptions& options, const StageCache& cache, const Tables& tables,
                    double wall_seconds, ReproduceResult& result);

}  // namespace rpn::reproduce
