#pragma once
// Subgoal serialization (docs/decisions.md E-1, the paper's Algorithm 2): split a goal into
// blocks of mutually dependent atoms, order the blocks dependencies-first, and pick the
// block to work on now.
//
// kPaper (the default, E-1):
//   1. atoms = the goal's atoms in canonical (entity, predicate) order: K atoms;
//   2. satisfied head on all K atoms; drop those with p > threshold;
//   3. dependency head on all ordered pairs of the remaining K' atoms; edge r -> c iff p > thr;
//   4. maximal cliques of the mutual-edge graph (singletons included) are the blocks;
//   5. block DAG, dependencies-first order, ties to the block with the lowest atom index, i.e.
//      the lowest (entity, predicate) cell (graph::dependencies_first_order with that tie key);
//   6. the focus is the first block of that order (it depends on no other remaining block).
//   No atom left -> All Sat, cause kAllSatisfied. A cyclic block graph (which includes
//   overlapping cliques, E-3) -> All Sat, cause kCycle.
// kReference (the reference code's variant, an explicit option, docs/decisions.md E-2):
//   build the graph over all K atoms and take the first block, in the same order, none of whose
//   members is predicted satisfied; a cycle or no such block -> All Sat.

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/planning/oracle.h"
#include "rpn/symbolic/goal.h"

namespace rpn::planning {

enum class SerializationMode : uint8_t { kPaper, kReference };

// Which ready block goes first (docs/decisions.md A-3). kLowest (the default, E-1): the block with
// the lowest atom index. kNetworkx: the reference's networkx 2.8 order over the cliques in
// lexicographic order (graph::networkx_dependencies_first_order): among independent blocks the
// one with the highest atom indices. kHighest: the block with the highest atom index
// (docs/decisions.md T-14). kProgress (T-15): finish what was started first. A remaining atom is
// *started* when it depends (predicted edge) on a goal atom already satisfied; a block is active
// when it holds a started atom or is a dependency, directly or not, of an active block; among
// ready blocks those holding a started atom go first, then the other active ones, then the
// rest, each group by lowest atom index. Costs one dependency
// call over all K atoms instead of the K' remaining ones.
enum class TieBreak : uint8_t { kLowest, kNetworkx, kHighest, kProgress };

// "lowest", "networkx", "highest", "progress", and back (nullopt for any other name).
std::string_view tie_break_name(TieBreak t);
std::optional<TieBreak> parse_tie_break(std::string_view name);

// The tie-break `auto` resolves to (docs/decisions.md T-15): kProgress for the kitchen, whose
// demonstrations finish each ingredient before the next, kLowest (E-1) elsewhere (the grid tables
// were measured with it).
TieBreak default_tie_break(std::string_view domain);

struct SerializeOptions {
  SerializationMode mode = SerializationMode::kPaper;
  TieBreak tie_break = TieBreak::kLowest;
  float satisfied_threshold = 0.5f;   // satisfied iff p > threshold (E-4); in (0, 1)
  float dependency_threshold = 0.5f;  // edge iff p > threshold (E-4); in (0, 1)
  Status validate() const;
};

// Why serialization gave no focus block.
enum class SerializeCause : uint8_t {
  kOk,            // a focus block was chosen
  kAllSatisfied,  // every atom (kPaper) or every block (kReference) is predicted satisfied
  kCycle,         // the predicted block graph is cyclic (overlapping cliques included)
};
std::string_view serialize_cause_name(SerializeCause cause);

struct Serialization {
  std::vector<symbolic::Atom> atoms;  // (K) the goal's atoms, canonical order
  std::vector<uint8_t> satisfied;     // (K) 1 = predicted satisfied
  std::vector<float> p_satisfied;     // (K) the satisfied head's probabilities
  // Blocks as indices into `atoms`, each ascending. Dependencies-first order when the block
  // graph is acyclic, else the clique order (lexicographic). kPaper: satisfied atoms are in no
  // block.
  std::vector<std::vector<int>> blocks;
  int focus_block = -1;  // index into `blocks`, -1 when cause != kOk
  SerializeCause cause = SerializeCause::kOk;
  symbolic::Goal focus;  // the goal restricted to the focus block's atoms

  bool ok() const { return cause == SerializeCause::kOk; }
};

// Precondition: options.validate() is ok; the oracle observed the current state.
Serialization serialize_subgoals(SubgoalOracle& oracle, const symbolic::Goal& goal,
                                 const SerializeOptions& options);

}  // namespace rpn::planning
