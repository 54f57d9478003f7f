#include "rpn/symbolic/goal.h"

#include <algorithm>

#include <fmt/format.h>

#include "rpn/base/check.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::symbolic {

Result<Goal> Goal::make(const Domain& domain, std::vector<Atom> atoms) {
  for (const Atom& a : atoms) {
    if (a.entity < 0 || a.entity >= domain.num_entities() || a.predicate < 0 ||
        a.predicate >= domain.num_predicates()) {
      return Error{fmt::format("goal: atom (entity {}, predicate {}) is outside domain '{}'",
                               a.entity, a.predicate, domain.name())};
    }
  }
  std::sort(atoms.begin(), atoms.end());
  for (size_t i = 1; i < atoms.size(); ++i) {
    const Atom& p = atoms[i - 1];
    const Atom& a = atoms[i];
    if (p.entity == a.entity && p.predicate == a.predicate) {
      return Error{fmt::format("goal: {} atom {}", p.value == a.value ? "duplicate" : "contradictory",
                               format_atom(domain, a))};
    }
  }
  Goal g;
  g.atoms_ = std::move(atoms);
  return g;
}

bool Goal::contains(const Atom& a) const {
  return std::binary_search(atoms_.begin(), atoms_.end(), a);
}

bool Goal::holds(const SymbolicState& state, const Domain& domain) const {
  RPN_CHECK(state.size() == static_cast<size_t>(domain.num_cells()), "state has {} cells, want {}",
            state.size(), domain.num_cells());
  for (const Atom& a : atoms_) {
    if ((state[static_cast<size_t>(domain.cell(a.entity, a.predicate))] != 0) != a.value) {
      return false;
    }
  }
  return true;
}

std::vector<uint8_t> Goal::to_classes(const Domain& domain) const {
  std::vector<uint8_t> c(static_cast<size_t>(domain.num_cells()), kNull);
  for (const Atom& a : atoms_) {
    c[static_cast<size_t>(domain.cell(a.entity, a.predicate))] = a.value ? kTrue : kFalse;
  }
  return c;
}

std::vector<uint8_t> Goal::to_values(const Domain& domain) const {
  std::vector<uint8_t> v(static_cast<size_t>(domain.num_cells()), 0);
  for (const Atom& a : atoms_) {
    v[static_cast<size_t>(domain.cell(a.entity, a.predicate))] = a.value ? 1 : 0;
  }
  return v;
}

std::vector<uint8_t> Goal::to_mask(const Domain& domain) const {
  std::vector<uint8_t> m(static_cast<size_t>(domain.num_cells()), 0);
  for (const Atom& a : atoms_) m[static_cast<size_t>(domain.cell(a.entity, a.predicate))] = 1;
  return m;
}

std::vector<float> classes_to_one_hot(std::span<const uint8_t> classes) {
  std::vector<float> out(classes.size() * 3, 0.0f);
  for (size_t i = 0; i < classes.size(); ++i) {
    RPN_CHECK(classes[i] <= kNull, "class {} at cell {}", classes[i], i);
    out[3 * i + classes[i]] = 1.0f;
  }
  return out;
}

std::vector<float> Goal::to_one_hot(const Domain& domain) const {
  return classes_to_one_hot(to_classes(domain));
}

Goal Goal::from_classes(const Domain& domain, std::span<const uint8_t> classes) {
  RPN_CHECK(classes.size() == static_cast<size_t>(domain.num_cells()), "{} classes, want {}",
            classes.size(), domain.num_cells());
  Goal g;
  const int p_count = domain.num_predicates();
  for (size_t i = 0; i < classes.size(); ++i) {
    RPN_CHECK(classes[i] <= kNull, "class {} at cell {}", classes[i], i);
    if (classes[i] == kNull) continue;
    g.atoms_.push_back({static_cast<EntityId>(static_cast<int>(i) / p_count),
                        static_cast<PredicateId>(static_cast<int>(i) % p_count),
                        classes[i] == kTrue});
  }
  return g;  // already canonical: cells are scanned in (entity, predicate) order
}

Goal Goal::from_values_mask(const Domain& domain, std::span<const uint8_t> values,
                            std::span<const uint8_t> mask) {
  RPN_CHECK(values.size() == mask.size(), "values {} vs mask {}", values.size(), mask.size());
  std::vector<uint8_t> classes(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    classes[i] = mask[i] == 0 ? kNull : (values[i] != 0 ? kTrue : kFalse);
  }
  return from_classes(domain, classes);
}

Goal Goal::from_one_hot(const Domain& domain, std::span<const float> one_hot) {
  RPN_CHECK(one_hot.size() == static_cast<size_t>(3 * domain.num_cells()),
            "one-hot has {} numbers, want E*P*3 = {}", one_hot.size(), 3 * domain.num_cells());
  std::vector<uint8_t> classes(static_cast<size_t>(domain.num_cells()));
  for (size_t i = 0; i < classes.size(); ++i) {
    const float value = one_hot[3 * i + 1];
    const float mask = 1.0f - one_hot[3 * i + 2];
    classes[i] = mask > 0.5f ? (value > 0.5f ? kTrue : kFalse) : kNull;
  }
  return from_classes(domain, classes);
}

}  // namespace rpn::symbolic
