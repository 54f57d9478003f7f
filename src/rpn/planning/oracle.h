#pragma once
// The SubgoalOracle seam (docs/ARCHITECTURE.md): what answers the four questions of regression
// planning about the current state. The ground-truth oracle (ground_truth_oracle.h) answers from
// the env's symbolic state and the task's known structure; the learned oracle
// (planning/learned/) answers with the trained networks. Queries are batched per call: all K
// atoms of a goal at once, all K(K-1) ordered pairs at once.
//
// Not thread-safe: one oracle per worker.

#include <span>
#include <stdexcept>

#include "rpn/envs/env.h"
#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal.h"

namespace rpn::planning {

// The answer for one focus block: its predicted precondition (the goal to regress to, all cells
// decided by argmax in the learned case) and the probability that the block is reachable now,
// i.e. that the low-level controller can achieve it from the current state.
struct Regression {
  symbolic::Goal precondition;
  float p_reachable = 0.0f;  // in [0, 1]
};

class SubgoalOracle {
 public:
  virtual ~SubgoalOracle() = default;

  virtual const symbolic::Domain& domain() const = 0;

  // Captures the state every following query is about: whatever the env observes (feature rows,
  // crops, or the symbolic state for the ground truth). Called once per planner call.
  virtual void observe(const envs::Env& env) = 0;

  // p_out[k] = p(atoms[k] holds now).                           atoms (K), p_out (K)
  virtual void satisfied(std::span<const symbolic::Atom> atoms, std::span<float> p_out) = 0;

  // p_out[r*K + c] = p(atoms[r] depends on atoms[c]), i.e. atoms[c] must be achieved before
  // atoms[r]; r != c. The diagonal is set to 0.                  atoms (K), p_out (K x K)
  virtual void dependency(std::span<const symbolic::Atom> atoms, std::span<float> p_out) = 0;

  // Precondition and reachability of a focus block (a non-empty goal).
  virtual Regression regress(const symbolic::Goal& focus) = 0;

  // The RP-only baseline's focus head: the block to work on next, predicted from the whole goal.
  // Oracles without one (the RPN networks, the ground truth) do not override it; asking them is
  // a configuration bug.
  virtual bool has_focus_head() const { return false; }
  virtual symbolic::Goal predict_focus(const symbolic::Goal& goal) {
    throw std::logic_error("this oracle has no focus head");
  }
};

}  // namespace rpn::planning
