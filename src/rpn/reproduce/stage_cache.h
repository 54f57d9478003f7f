#pragma once
// The stage cache shared by `rpn reproduce grid` and `rpn reproduce kitchen` (docs/decisions.md
// A stage is a unit of work with a config (everything its outputs depend on) and
// output files. Each finished stage leaves a record "<output>.stage.json" = {stage, config,
// outputs with sha256, info, seconds, provenance}; a rerun reuses the stage when the record's
// config equals this run's and every output still has its recorded sha256, and redoes it
// otherwise. `force` redoes every stage.
//
// A stage that can resume partial work (training) marks itself pending with its config in a file
// *beside* its work directory ("<dir>.stage.pending.json"), never inside it: the work may replace
// that directory, and a marker inside it would be deleted with it (issue 13).
//
//   StageCache cache({.out = "results/grid", .command_line = "rpn reproduce grid"});
//   auto info = cache.run({"data doorkey-train", out, {out}, config}, [&] { return generate(); });

#include <filesystem>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rpn/base/result.h"

namespace rpn::reproduce {

struct StageResult {
  std::string name;              // "data doorkey-train", "train doorkey rpn", "eval doorkey-d6 rpn"
  bool reused = false;           // finished by an earlier run with the same config
  double seconds = 0.0;          // wall time in this run
  std::filesystem::path output;  // the stage's main output file
};

struct StageCacheOptions {
  std::filesystem::path out;  // results directory; stage paths are recorded relative to it
  bool force = false;         // redo every stage, never resume
  std::string command_line;   // for the records' provenance
  std::function<void(const std::string&)> log;  // one line per stage event; null: stdout
};

struct StageSpec {
  std::string name;                            // shown in the log, "train doorkey rpn"
  std::filesystem::path output;                // the main output; its record is beside it
  std::vector<std::filesystem::path> outputs;  // every output file (hashed), incl. `output`
  nlohmann::json config;                       // everything the outputs depend on
  std::filesystem::path resumable_dir;         // work dir of a resumable stage (empty: none)
};

// Thread-safe: stages may run concurrently (parallel training, R-13); the bookkeeping (stage
// numbers, log lines, the list of results) is serialised, the work itself is not.
class StageCache {
 public:
  explicit StageCache(StageCacheOptions options) : o_(std::move(options)) {}

  // Sets the stage count shown as "[ i/n]".
  void set_total(int total) { total_ = total; }

  // Reuses the stage when its record matches, else runs `work` and writes the record. Returns
  // the record's info plus "outputs" {relative path: sha256}. Errors name the stage.
  Result<nlohmann::json> run(const StageSpec& spec,
                             const std::function<Result<nlohmann::json>()>& work);

  // Resumable work in `dir`: true when an earlier, interrupted run of the same config left its
  // pending marker and `dir` (never with `force`). mark_pending() writes the marker (atomically);
  // run() removes the marker of spec.resumable_dir once the stage's record is written.
  bool can_resume(const std::filesystem::path& dir, const nlohmann::json& config) const;
  Status mark_pending(const std::filesystem::path& dir, const nlohmann::json& config) const;
  static std::filesystem::path pending_of(const std::filesystem::path& dir);
  // The config recorded for `output` by a finished stage (none without a readable record).
  static std::optional<nlohmann::json> recorded_config(const std::filesystem::path& output);

  void log(const std::string& line) const;
  std::string tag() const;                                // "[ 5/42]": the latest stage number
  std::string rel(const std::filesystem::path& p) const;  // relative to `out`, generic
  const StageCacheOptions& options() const { return o_; }
  // Call when no stage is running.
  const std::vector<StageResult>& stages() const { return stages_; }
  int reused() const;

 private:
  std::optional<nlohmann::json> finished_record(const StageSpec& spec) const;
  std::string tag_of(int index) const;
  void add_result(const StageResult& result);

  StageCacheOptions o_;
  mutable std::mutex mu_;  // guards index_, stages_ and the log
  int index_ = 0;
  int total_ = 0;
  std::vector<StageResult> stages_;
};

}  // namespace rpn::reproduce
