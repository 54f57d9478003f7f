#pragma once
// The Env seam: what the planner, the expert and the dataset recorder act on. A domain module
// (envs/grid, envs/kitchen) implements it; nothing above envs/ knows which domain it drives.
//
// One Env object is reused across episodes: reset(seed) draws a fresh instance (task draw and
// layout, D-17) from that seed alone, so episode i is the same whichever worker runs it.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rpn/base/image.h"
#include "rpn/envs/oracle_rules.h"
#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal.h"

namespace rpn::envs {

// A task instance as the problem generators give it (D-15): the final goal, the
// expert's ordered intermediate steps (the last step is the goal itself) and extra ordered
// dependency pairs (first depends on second). Atom order inside a step is the task's order.
struct Problem {
  std::vector<symbolic::Atom> goal;
  std::vector<std::vector<symbolic::Atom>> steps;
  std::vector<std::pair<symbolic::Atom, symbolic::Atom>> dependencies;
};

// Outcome of running a controller macro on a subgoal (G-17, K-6).
enum class MacroStatus : uint8_t {
  kOk,                 // executed to completion (the subgoal may still not hold)
  kControllerFailure,  // the paper's "Controller": no path / no placement
  kBadGoal,            // the subgoal has no form the controller accepts
};

struct MacroOutcome {
  MacroStatus status = MacroStatus::kOk;
  int primitive_actions = 0;  // actions executed
  std::string detail;         // why, for traces ("no pose facing key_red is reachable")
};

// The network-facing observation: grid (N x F) 0/1 feature rows; kitchen (N x 24 x 24 x 3)
// RGB crops.
struct Observation {
  std::vector<int64_t> shape;
  std::vector<uint8_t> data;  // row-major, prod(shape) entries
};

// A named per-step array recorded in datasets besides the observation, e.g. the grid's
// "grid_state" (W x H x 3) uint8 or the kitchen's "boxes" (N x 4).
struct NamedArray {
  std::string name;
  std::vector<int64_t> shape;
  std::vector<float> data;  // stored as the dtype the dataset layer chooses per name
};

// Called with the env in the state *before* each primitive action, and the action id.
using BeforeActionHook = std::function<void(int action)>;

struct TaskInfo {
  std::string name;         // "doorkey-d6", "kitchen-i3-d2"
  std::string domain;       // "doorkey", "roomgoal", "kitchen"
  std::string description;  // one line for `rpn list`
  int max_planner_calls = 100;  // episode limit (E-7: grid 100, kitchen 10 x I)
  // What a seed generates (docs/decisions.md D-14): bumped whenever a change to the env, its
  // expert or its controllers changes the demonstrations of some seed. Recorded in datasets and
  // shard and stage configs, so work of an older generator is redone, not reused.
  int generator_version = 1;
};

class Env {
 public:
  virtual ~Env() = default;

  virtual const TaskInfo& task() const = 0;
  virtual const symbolic::DomainPtr& domain() const = 0;

  // Draws a fresh instance from `seed` and returns its problem (valid until the next reset).
  virtual const Problem& reset(uint64_t seed) = 0;
  virtual const Problem& problem() const = 0;

  virtual symbolic::SymbolicState symbolic_state() const = 0;  // (E x P) 0/1
  virtual Observation observe() const = 0;
  virtual std::vector<NamedArray> extras() const { return {}; }

  // Controller fidelity: teleport = skip motion planning (K-20, for fast dataset
  // generation; grasp and placement poses are still collision-checked). Domains whose
  // controllers do not plan motions ignore it.
  virtual void set_teleport(bool /*teleport*/) {}

  // Ablation switches of the grid's task draw (docs/decisions.md ); other domains refuse
  // them (an error naming the task) and accept the defaults.
  // * freeze distractors: the reference's accidental freeze of distractor door states (G-1);
  // * task seed: the next resets draw the task (not the layout) from this seed, the reference's
  //   tasks x episodes structure; nullopt: from each reset's seed (the default, D-17).
  virtual Status set_freeze_distractors(bool freeze) {
    return freeze ? Error{"task '" + task().name + "' has no distractors to freeze (grid only)"}
                  : ok_status();
  }
  virtual Status set_task_seed(std::optional<uint64_t> task_seed) {
    return task_seed ? Error{"task '" + task().name + "' has no tasks x episodes draw (grid only)"}
                     : ok_status();
  }

  // Runs the domain's controller on `subgoal` to completion (no replanning inside, E-7).
  virtual MacroOutcome execute(const symbolic::Goal& subgoal,
                               const BeforeActionHook& before_action = {}) = 0;

  // Primitive action names (dataset `actions` are indices into this) and the end-of-sequence one.
  virtual std::span<const std::string> action_names() const = 0;
  virtual int done_action() const = 0;

  // The domain's rules for the ground-truth oracle (oracle_rules.h), or null: the oracle then
  // answers from the problem's regression traces (the grid, whose traces are exact). The object
  // lives as long as the env.
  virtual const OracleRules* oracle_rules() const { return nullptr; }

  // Viewable state: an ASCII picture and an RGB image.
  virtual std::string render_text() const = 0;
  virtual Image render_image() const = 0;

  bool holds(const symbolic::Goal& goal) const {
    return goal.holds(symbolic_state(), *domain());
  }
};

}  // namespace rpn::envs
