#pragma once
// Recording expert demonstrations (docs/decisions.md D-17): one Step per primitive action
// with the state *before* it (observation, symbolic state, extras) and the labels of the trace
// being executed, then the end-of-sequence `done` step with the labels of the last extended trace
// in the final state.

#include <cstdint>
#include <string>

#include "rpn/base/result.h"
#include "rpn/data/records.h"
#include "rpn/envs/env.h"
#include "rpn/envs/expert.h"

namespace rpn::data {

// Runs the expert on `env`, which has just been reset, and records it. On an expert failure the
// returned ExpertResult says why and `episode` holds what was recorded up to the failure.
struct Recording {
  envs::ExpertResult expert;
  Episode episode;
};
Recording record_expert(envs::Env& env);

struct DemoOptions {
  int max_tries = 1000;  // instances drawn per demonstration before giving up (D-4), >= 1
};

// Demonstration `index` with base seed `base_seed`: draws instances attempt_seed(base_seed, t),
// t = 0, 1, ..., records the expert on each and keeps the first one it solves (D-4). The episode's
// `seed` is the accepted instance seed, `rejected` the number of unsolvable draws before it.
// Error (one line) when max_tries instances in a row are unsolvable or the task's plan is invalid.
Result<Episode> record_demonstration(envs::Env& env, uint64_t base_seed, int index,
                                     const DemoOptions& options = {});

}  // namespace rpn::data
