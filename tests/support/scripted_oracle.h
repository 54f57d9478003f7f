#pragma once
// A SubgoalOracle written out by hand for the planning tests: the answers are tables given by
// the test (which atoms are satisfied, which ordered pairs depend, and per focus block its
// precondition and reachability). It records how it was queried so tests can check batching.

#include <map>
#include <set>
#include <utility>
#include <vector>

#include "rpn/planning/oracle.h"
#include "support/domains.h"

namespace rpn::testing {

class ScriptedOracle final : public planning::SubgoalOracle {
 public:
  explicit ScriptedOracle(symbolic::DomainPtr d) : domain_(std::move(d)) {}
  const symbolic::Domain& domain() const override { return *domain_; }
  void observe(const envs::Env&) override { ++observed; }

  void satisfied(std::span<const symbolic::Atom> atoms, std::span<float> p) override {
    ++satisfied_calls;
    for (size_t k = 0; k < atoms.size(); ++k) p[k] = sat.count(atoms[k]) ? 0.9f : 0.1f;
  }
  void dependency(std::span<const symbolic::Atom> atoms, std::span<float> p) override {
    ++dependency_calls;
    last_dependency_atoms.assign(atoms.begin(), atoms.end());
    const size_t k = atoms.size();
    for (size_t r = 0; r < k; ++r) {
      for (size_t c = 0; c < k; ++c) {
        p[r * k + c] = (r != c && dep.count({atoms[r], atoms[c]})) ? 0.8f : 0.2f;
      }
    }
  }
  planning::Regression regress(const symbolic::Goal& focus) override {
    ++regress_calls;
    auto it = rules.find(focus);
    if (it == rules.end()) return {};
    return it->second;
  }
  bool has_focus_head() const override { return !focus_rules.empty(); }
  symbolic::Goal predict_focus(const symbolic::Goal& g) override {
    auto it = focus_rules.find(g);
    return it == focus_rules.end() ? symbolic::Goal() : it->second;
  }

  // Helpers to fill the tables from goal text.
  void set_sat(const char* a) { sat.insert(atom(*domain_, a)); }
  void set_dep(const char* from, const char* to) {
    dep.insert({atom(*domain_, from), atom(*domain_, to)});
  }
  void set_mutual(const char* a, const char* b) {
    set_dep(a, b);
    set_dep(b, a);
  }
  void set_rule(const char* focus, const char* precondition, float p_reachable) {
    planning::Regression r;
    if (precondition != nullptr) r.precondition = goal(*domain_, precondition);
    r.p_reachable = p_reachable;
    rules[goal(*domain_, focus)] = r;
  }

  symbolic::DomainPtr domain_;
  std::set<symbolic::Atom> sat;
  std::set<std::pair<symbolic::Atom, symbolic::Atom>> dep;
  std::map<symbolic::Goal, planning::Regression> rules;
  std::map<symbolic::Goal, symbolic::Goal> focus_rules;
  int observed = 0, satisfied_calls = 0, dependency_calls = 0, regress_calls = 0;
  std::vector<symbolic::Atom> last_dependency_atoms;
};

}  // namespace rpn::testing
