#pragma once
// Dataset generation (`rpn generate`): expert demonstrations of a task written to one HDF5 file.
//
// Demonstration i (0-based) has base seed derive_seed(seed, "demo", i) (D-4) and is the first
// expert-solvable instance among attempt_seed(base, 0), attempt_seed(base, 1), ... (D-4). Work is
// split into fixed shards of `shard_size` demonstrations, written atomically as
// "<out>.parts/shard-NNNNN.h5" by `workers` threads (each with its own Env), then merged in shard
// order into `out` atomically; the parts directory is removed afterwards. A rerun after an
// interruption reuses every finished shard whose configuration matches and whose bytes have the
// SHA-256 recorded beside it ("shard-NNNNN.h5.sha256") when it was finished; other shards are
// regenerated. The output bytes do not depend on `workers`.

#include <cstdint>
#include <filesystem>
#include <string>

#include "rpn/base/result.h"
#include "rpn/envs/task_registry.h"

namespace rpn::data {

struct GenerateOptions {
  std::string task;           // a registered task name, "doorkey-d2"
  int64_t demos = 0;          // demonstrations, >= 1
  uint64_t seed = 0;          // base seed; validation sets use a disjoint range (D-5)
  int workers = 1;            // threads, 1..256
  std::filesystem::path out;  // the dataset file
  bool force = false;         // overwrite `out` and discard earlier shards
  int shard_size = 250;       // demonstrations per shard, >= 1 (D-6)
  int max_tries = 1000;       // instances drawn per demonstration before giving up, >= 1
  bool quiet = false;         // no progress bar
  bool teleport = false;      // Env::set_teleport: kitchen without motion planning (K-12)
  // Ablation switches (grid only, docs/decisions.md ); recorded in the generator config
  // when set, so default datasets are unchanged.
  bool freeze_distractors = false;  // the reference's frozen distractor doors (G-1)
  // > 0: the reference's tasks x episodes structure: demonstration i belongs to task
  // i / (demos / tasks), whose task draw comes from derive_seed(seed, "task", k); demos must be
  // a multiple of tasks. 0: every demonstration draws its own task (D-17).
  int64_t tasks = 0;

  Status validate() const;
};

struct GenerateStats {
  int64_t demos = 0;
  int64_t steps = 0;     // recorded steps, done records included
  int64_t actions = 0;   // primitive actions (steps minus one done record per demo)
  int64_t rejected = 0;  // unsolvable instances drawn and discarded (D-4)
  int shards = 0;
  int shards_reused = 0;  // finished shards of an earlier run that were kept
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;  // process CPU time of the whole job
  double mean_actions() const { return demos > 0 ? static_cast<double>(actions) / demos : 0.0; }
};

// Errors (one line): invalid options, an unknown task, an existing `out` without `force`, an
// unwritable location, an unsolvable task, an I/O failure.
Result<GenerateStats> generate_dataset(const envs::TaskRegistry& registry,
                                       const GenerateOptions& options);

}  // namespace rpn::data
