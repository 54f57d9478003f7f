#pragma once
// Regression planning (docs/decisions.md E-17, the paper's Algorithm 1 with Algorithm 2 as the
// serializer): starting from the task goal, serialize, pick the focus block, ask whether it is
// reachable now; if so it is the subgoal for the controller, else regress to its predicted
// precondition and repeat, up to depth M = 10 (E-17).
//
// Exits (E-18, the network half of the paper's error table): a subgoal; All Sat (serialization
// found no block, cause kept in the detail: "all satisfied" or "cycle"); No Prec (the current goal
// is empty, i.e. the previous precondition prediction was all Null); Max Iter (M rounds without a
// reachable block). Every outcome is a value; the trace records every round.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/planning/oracle.h"
#include "rpn/planning/serialize.h"
#include "rpn/symbolic/goal.h"

namespace rpn::planning {

// The one budget/threshold object of a planner.
struct PlanOptions {
  int max_depth = 10;                // M (E-17): rounds of serialize + reachable; in [1, 1000]
  float reachable_threshold = 0.5f;  // reachable iff p > threshold (E-4); in (0, 1)
  // A predicted precondition with more atoms ends the plan as No Prec (E-16): serializing K atoms
  // costs K^2 dependency predictions, and an untrained network predicts hundreds. The largest
  // real goal (kitchen I=6, D=3) has 15. In [1, 100000].
  int max_precondition_atoms = 100;
  SerializeOptions serialize;        // satisfied / dependency thresholds, paper or reference
  Status validate() const;
};

enum class PlanStatus : uint8_t {
  kSubgoal,  // a subgoal for the controller
  kAllSat,   // the paper's "All Sat"
  kNoPrec,   // the paper's "No Prec"
  kMaxIter,  // the paper's "Max Iter"
};
std::string_view plan_status_name(PlanStatus status);

// One round of the regression loop.
struct PlanRound {
  int depth = 0;
  symbolic::Goal goal;          // the goal serialized in this round
  Serialization serialization;  // atoms, satisfied, blocks, focus (empty for RP-only)
  symbolic::Goal focus;         // the focus block (set when serialization succeeded)
  bool regressed = false;       // the precondition/reachable heads ran this round
  symbolic::Goal precondition;  // their prediction
  float p_reachable = 0.0f;
  bool reachable = false;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kMaxIter;
  symbolic::Goal subgoal;        // set iff status == kSubgoal
  std::string detail;            // e.g. "cycle", "all satisfied", "depth 10 reached"
  std::vector<PlanRound> trace;  // every round, depth 0 first
};

// A planner: the RPN regression planner, or a baseline (planning/learned/). Not thread-safe; one
// per worker.
class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string_view name() const = 0;
  // Plans from the env's current state towards `goal`. Precondition: goal non-empty.
  virtual PlanResult plan(const envs::Env& env, const symbolic::Goal& goal) = 0;
};

// Regression planning against a SubgoalOracle. With an oracle that has a focus head and
// use_focus_head set, the focus head replaces serialization (the RP-only baseline, E-11).
class RegressionPlanner final : public Planner {
 public:
  struct Config {
    std::string name = "rpn";
    PlanOptions options;
    bool use_focus_head = false;
  };
  // Errors: invalid options, or use_focus_head with an oracle that has no focus head.
  static Result<std::unique_ptr<RegressionPlanner>> create(std::unique_ptr<SubgoalOracle> oracle,
                                                           Config config);

  std::string_view name() const override { return config_.name; }
  PlanResult plan(const envs::Env& env, const symbolic::Goal& goal) override;
  // Plans on the state the oracle has already observed (tests with hand-made oracles).
  PlanResult plan_observed(const symbolic::Goal& goal);
  SubgoalOracle& oracle() { return *oracle_; }

 private:
  RegressionPlanner(std::unique_ptr<SubgoalOracle> oracle, Config config)
      : oracle_(std::move(oracle)), config_(std::move(config)) {}
  std::unique_ptr<SubgoalOracle> oracle_;
  Config config_;
};

// Multi-line human-readable trace of a plan (used by `rpn plan`).
std::string format_plan(const symbolic::Domain& domain, const PlanResult& result);

}  // namespace rpn::planning
