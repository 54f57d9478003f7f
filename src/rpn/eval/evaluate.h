#pragma once
// Seeded evaluation of a planner on a task (docs/decisions.md E-6, E-7, D-4): `seeds` evaluation
// seeds x `trials` fresh expert-solvable instances each, run on `workers` threads, aggregated into
// an EvalReport (success rate and subgoal completion as mean and standard error over the seeds, the
// error breakdown, primitive actions, planner calls, per-decision latency, expert rejections). A
// library call (EvalOptions -> EvalReport) so that `rpn eval` and `rpn reproduce` share it.
//
// Seed scheme (docs/decisions.md E-6): trial t of evaluation seed s starts from
//   base = derive_seed(s, "eval", t)
// and draws instances attempt_seed(base, 0), attempt_seed(base, 1), ... until the expert solves
// one (envs::draw_solvable). Training data uses other streams, so evaluation instances are
// disjoint from training ones. The numbers depend only on (task, planner, seeds, trials), never
// on the number of workers or on scheduling; only the latencies vary run to run.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/base/stats.h"
#include "rpn/envs/env.h"
#include "rpn/envs/expert.h"
#include "rpn/eval/episode.h"
#include "rpn/planning/planner.h"

namespace rpn::eval {

struct EvalOptions {
  int trials = 1000;            // trials per evaluation seed (E-6: 1000); in [1, 10^7]
  int seeds = 5;                // number of evaluation seeds (E-6: 5); in [1, 1000]
  uint64_t first_seed = 0;      // evaluation seeds are first_seed .. first_seed + seeds - 1
  int workers = 1;              // threads, each with its own env and planner; in [1, 256]
  int max_planner_calls = 0;    // 0 = the task's limit (E-7: 100 for the grid)
  int max_expert_tries = 1000;  // instances drawn per trial before giving up (D-4); >= 1
  bool progress = false;        // a progress bar on stderr
  // Grid ablation (docs/decisions.md A-1): the reference's frozen distractor doors on every env;
  // an error for other domains. Recorded in the results' config when set.
  bool freeze_distractors = false;
  Status validate() const;
};

using EnvFactory = std::function<Result<std::unique_ptr<envs::Env>>()>;
using PlannerFactory = std::function<Result<std::unique_ptr<planning::Planner>>()>;

using MeanSe = rpn::MeanSe;  // over the seeds: sample std / sqrt(seeds); 0 for one seed

struct SeedStats {
  uint64_t seed = 0;
  int trials = 0;
  double success_rate = 0.0;                 // fraction in [0, 1]
  double subgoal_completion = 0.0;           // mean fraction of final-goal atoms holding at the end
  std::array<int, kNumOutcomes> outcomes{};  // episode counts per Outcome
  double mean_primitive_actions = 0.0;
  double mean_planner_calls = 0.0;
  int64_t expert_rejections = 0;
};

// An unsuccessful episode, for replay with `rpn plan --seed S --trial T` (E-12).
struct FailedTrial {
  uint64_t seed = 0;
  int trial = 0;
  Outcome outcome = Outcome::kMaxStep;
  std::string detail;  // the episode's reason (e.g. the controller's)
};

struct EvalReport {
  static constexpr size_t kMaxListedFailures = 100;

  std::string task;
  std::string planner;
  EvalOptions options;
  int max_planner_calls = 0;  // the limit in force
  std::vector<SeedStats> per_seed;
  MeanSe success_rate;
  MeanSe subgoal_completion;
  std::array<MeanSe, kNumOutcomes> outcome_rate{};  // fraction of episodes per Outcome
  MeanSe primitive_actions;                         // per episode
  MeanSe primitive_actions_success;  // per successful episode (mean over all of them; se 0)
  MeanSe planner_calls;              // per episode
  int64_t decisions = 0;             // planner calls in total
  double latency_p50_ms = 0.0;       // per planner call
  double latency_p99_ms = 0.0;
  int64_t expert_rejections = 0;
  std::string outcomes_hash;  // hash of every episode's (seed, trial, instance, outcome,
                              // calls, actions): equal runs have equal hashes
  // The first kMaxListedFailures unsuccessful episodes in (seed, trial) order (all counts are in
  // per_seed[].outcomes).
  std::vector<FailedTrial> failures;
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;
};

// The instance of trial `trial` of evaluation seed `seed` (the seed scheme above, E-6): the first
// expert-solvable draw from derive_seed(seed, "eval", trial), left reset at its initial state.
// `rpn eval` and `rpn plan --seed S --trial T` draw it here. Error: none in max_tries draws.
Result<envs::SolvableInstance> draw_trial(envs::Env& env, uint64_t seed, uint64_t trial,
                                          int max_tries);

// Errors: invalid options, an env or planner factory error, or a trial with no solvable
// instance in max_expert_tries draws.
Result<EvalReport> evaluate(const EvalOptions& options, const EnvFactory& make_env,
                            const PlannerFactory& make_planner);

// The results JSON (docs/data-format.md "Evaluation results"); `provenance` and `model` are
// stored as given.
nlohmann::json report_to_json(const EvalReport& report, const nlohmann::json& provenance,
                              const nlohmann::json& model);

// A readable table for stdout.
std::string format_report(const EvalReport& report);

}  // namespace rpn::eval
