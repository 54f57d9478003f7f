#include "rpn/symbolic/regression.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "rpn/base/check.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::symbolic {

int TraceLevel::num_atoms() const {
  int n = 0;
  for (const auto& g : groups) n += static_cast<int>(g.size());
  return n;
}

namespace {

// A group refers to atoms of one step by their positions in that step (positions sorted so that
// the atoms are in canonical order).
struct GroupRef {
  int step = 0;
  std::vector<int> positions;
};

// One level of the trace under construction: the step whose atoms form the level, its groups and
// the focus index.
struct LevelRef {
  int step = 0;
  std::vector<std::vector<int>> groups;
  int focus = 0;
};

class Parser {
 public:
  explicit Parser(std::span<const std::vector<Atom>> steps) : steps_(steps.begin(), steps.end()) {
    // A. Alias marking: an atom of step j equal to an atom of a later step i is an alias.
    alias_.resize(steps_.size());
    satisfied_.resize(steps_.size());
    for (size_t j = 0; j < steps_.size(); ++j) {
      alias_[j].assign(steps_[j].size(), 0);
      satisfied_[j].assign(steps_[j].size(), 0);
      for (size_t a = 0; a < steps_[j].size(); ++a) {
        for (size_t i = j + 1; i < steps_.size() && alias_[j][a] == 0; ++i) {
          if (std::find(steps_[i].begin(), steps_[i].end(), steps_[j][a]) != steps_[i].end()) {
            alias_[j][a] = 1;
          }
        }
      }
    }
  }

  Status run() { return helper(static_cast<int>(steps_.size())); }
  std::vector<ExtendedTrace> take() { return std::move(out_); }

 private:
  std::vector<Atom> atoms_of(int step, const std::vector<int>& positions) const {
    std::vector<Atom> out;
    out.reserve(positions.size());
    for (int p : positions)
      out.push_back(steps_[static_cast<size_t>(step)][static_cast<size_t>(p)]);
    return out;
  }

  // B. helper(plan = steps[0 .. plan_len-1], trace_, ext_).
  Status helper(int plan_len) {
    // 1. Nothing to do for an empty plan or a satisfied last step.
    if (plan_len == 0) return ok_status();
    const int k = plan_len - 1;
    const auto& goals = steps_[static_cast<size_t>(k)];
    const auto& sat = satisfied_[static_cast<size_t>(k)];
    const bool all_sat = std::all_of(sat.begin(), sat.end(), [](uint8_t s) { return s != 0; });
    const bool any_sat = std::any_of(sat.begin(), sat.end(), [](uint8_t s) { return s != 0; });
    if (all_sat) return ok_status();
    if (any_sat) {
      return Error{fmt::format("parse_plan: step {} is revisited with mixed satisfied flags", k)};
    }

    // 3. Prune: an aliased atom of `goals` that is not in the previous level's focus group.
    if (!trace_.empty()) {
      const std::vector<Atom> last = atoms_of(trace_.back().step, trace_.back().positions);
      for (size_t a = 0; a < goals.size(); ++a) {
        if (alias_[static_cast<size_t>(k)][a] != 0 &&
            std::find(last.begin(), last.end(), goals[a]) == last.end()) {
          return ok_status();
        }
      }
    }

    // 4. Group the atoms by preimage index: the unique earlier step holding an equal atom, else k.
    std::map<int, std::vector<int>> by_index;
    for (size_t a = 0; a < goals.size(); ++a) {
      int idx = k;
      for (int j = 0; j < k; ++j) {
        const auto& s = steps_[static_cast<size_t>(j)];
        if (std::find(s.begin(), s.end(), goals[a]) == s.end()) continue;
        if (idx != k) {
          return Error{
              fmt::format("parse_plan: atom {} of step {} occurs in two earlier steps ({} and {})",
                          a, k, idx, j)};
        }
        idx = j;
      }
      by_index[idx].push_back(static_cast<int>(a));
    }
    std::vector<int> indices;
    std::vector<std::vector<int>> groups;
    for (auto& [idx, positions] : by_index) {
      // Canonical atom order inside a group (decisions D-1).
      std::sort(positions.begin(), positions.end(), [&](int x, int y) {
        return goals[static_cast<size_t>(x)] < goals[static_cast<size_t>(y)];
      });
      indices.push_back(idx);
      groups.push_back(positions);
    }

    // 5. Regress each group in order.
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const std::vector<Atom> gg = atoms_of(k, groups[gi]);
      // 5.1 An alias step repeats the previous level's focus group: the level is skipped.
      const bool alias_step =
          !trace_.empty() && atoms_of(trace_.back().step, trace_.back().positions) == gg;
      if (!alias_step) {
        trace_.push_back(GroupRef{k, groups[gi]});
        ext_.push_back(LevelRef{k, groups, static_cast<int>(gi)});
      }
      // 5.3 The step holding the group's earlier occurrence becomes the next goal (or the step
      // just before when there is none).
      const int child_len = std::min(indices[gi], k - 1) + 1;
      RPN_RETURN_IF_ERROR(helper(child_len));
      // 5.4 Snapshot, then flag the group satisfied.
      if (!alias_step) {
        out_.push_back(snapshot());
        trace_.pop_back();
        ext_.pop_back();
        for (int p : groups[gi]) satisfied_[static_cast<size_t>(k)][static_cast<size_t>(p)] = 1;
      }
    }
    return ok_status();
  }

  ExtendedTrace snapshot() const {
    ExtendedTrace t;
    t.levels.reserve(ext_.size());
    for (const LevelRef& l : ext_) {
      TraceLevel level;
      level.focus = l.focus;
      for (const auto& g : l.groups) {
        level.groups.push_back(atoms_of(l.step, g));
        // All atoms of a group share their flag: groups are flagged as a whole.
        const auto& sat = satisfied_[static_cast<size_t>(l.step)];
        const uint8_t flag = sat[static_cast<size_t>(g.front())];
        for (int p : g) RPN_CHECK(sat[static_cast<size_t>(p)] == flag, "mixed flags in a group");
        level.satisfied.push_back(flag);
      }
      t.levels.push_back(std::move(level));
    }
    return t;
  }

  std::vector<std::vector<Atom>> steps_;
  std::vector<std::vector<uint8_t>> alias_;      // per step, per atom
  std::vector<std::vector<uint8_t>> satisfied_;  // per step, per atom (shared across visits)
  std::vector<GroupRef> trace_;
  std::vector<LevelRef> ext_;
  std::vector<ExtendedTrace> out_;
};

}  // namespace

Result<std::vector<ExtendedTrace>> parse_plan(std::span<const std::vector<Atom>> steps) {
  if (steps.empty()) return Error{"parse_plan: the step list is empty"};
  for (size_t i = 0; i < steps.size(); ++i) {
    if (steps[i].empty()) return Error{fmt::format("parse_plan: step {} is empty", i)};
  }
  Parser parser(steps);
  RPN_RETURN_IF_ERROR(parser.run());
  return parser.take();
}

std::string format_trace(const Domain& domain, const ExtendedTrace& trace) {
  std::string out;
  for (int li = 0; li < trace.num_levels(); ++li) {
    const TraceLevel& level = trace.levels[static_cast<size_t>(li)];
    if (li > 0) out += "\n";
    out += fmt::format("L{}", li);
    for (size_t g = 0; g < level.groups.size(); ++g) {
      out += " [";
      for (size_t a = 0; a < level.groups[g].size(); ++a) {
        if (a > 0) out += ", ";
        out += format_atom(domain, level.groups[g][a]);
      }
      out += "]";
      if (level.satisfied[g] != 0) out += "*";
    }
    out += fmt::format(" f={}", level.focus);
  }
  return out;
}

}  // namespace rpn::symbolic
