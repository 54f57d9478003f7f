#include "rpn/envs/kitchen/kitchen_rules.h"

#include <algorithm>
#include <optional>

#include "rpn/base/check.h"
#include "rpn/envs/kitchen/objects.h"

namespace rpn::envs::kitchen {

namespace {

using symbolic::Atom;
using symbolic::SymbolicState;

const symbolic::Domain& dom() { return *kitchen_domain(); }

// A decoded atom: predicate, its object(s) (b only for On) and value.
struct Fact {
  int predicate = 0;
  ObjectId a, b;
  bool value = true;
};

Fact decode(const Atom& x) {
  const symbolic::Domain& d = dom();
  Fact f;
  f.predicate = x.predicate;
  f.value = x.value;
  if (d.is_pair(x.entity)) {
    const int p = x.entity - d.num_objects();
    f.a = ObjectId{p / d.num_objects()};
    f.b = ObjectId{p % d.num_objects()};
  } else {
    f.a = ObjectId{x.entity};
  }
  return f;
}

Atom unary(ObjectId o, int predicate) { return {dom().unary_entity(o.index), predicate, true}; }
Atom on(ObjectId a, ObjectId b) { return {dom().pair_entity(a.index, b.index), kOn, true}; }

bool holds(const SymbolicState& s, const Atom& x) {
  return (s[static_cast<size_t>(dom().cell(x.entity, x.predicate))] != 0) == x.value;
}
bool flag(const SymbolicState& s, ObjectId o, int predicate) {
  return holds(s, unary(o, predicate));
}
bool is_on(const SymbolicState& s, ObjectId a, ObjectId b) { return holds(s, on(a, b)); }
void set(SymbolicState& s, const Atom& x, bool v) {
  s[static_cast<size_t>(dom().cell(x.entity, x.predicate))] = v ? 1 : 0;
}

bool is_action(const Fact& f) { return f.predicate == kOn || f.predicate == kActivated; }

ObjectId cookware_of(ObjectId ingredient) {
  return object_info(ingredient).category == Category::kFruit ? kPan : kPot;
}

// A positive unary fact about an ingredient (Cooked(i), Cleaned(i)).
bool ingredient_fact(const Fact& f, int predicate) {
  return f.predicate == predicate && f.value && is_ingredient(f.a);
}

// The state rules of K-19 after an action: cooking, then cleaning.
void update(SymbolicState& s) {
  if (flag(s, kStove, kActivated)) {
    for (const auto cw : {kPot, kPan}) {
      if (!is_on(s, cw, kStove)) continue;
      for (int k = 0; k < kNumObjects; ++k) {
        const ObjectId i{k};
        if (is_ingredient(i) && cookware_of(i) == cw && is_on(s, i, cw) && flag(s, i, kCleaned)) {
          set(s, unary(i, kCooked), true);
        }
      }
    }
  }
  if (flag(s, kSink, kActivated)) {
    for (int k = 0; k < kNumObjects; ++k) {
      const ObjectId i{k};
      if (is_ingredient(i) && is_on(s, i, kSink)) set(s, unary(i, kCleaned), true);
    }
  }
}

// The state after the controller's macro for the action atom `action`, or nullopt when the macro
// is not applicable (K-19, K-6).
std::optional<SymbolicState> simulate(const Atom& action, SymbolicState s) {
  const Fact f = decode(action);
  if (!f.value) return std::nullopt;
  if (f.predicate == kActivated) {
    const auto cat = object_info(f.a).category;
    if ((cat != Category::kStove && cat != Category::kSink) || flag(s, f.a, kActivated)) {
      return std::nullopt;
    }
    set(s, action, true);
  } else {
    RPN_CHECK(f.predicate == kOn, "simulate: not an action atom");
    if (f.a == f.b || !is_graspable(f.a)) return std::nullopt;
    for (int k = 0; k < kNumObjects; ++k) {
      const ObjectId x{k};
      if (is_on(s, x, f.a)) return std::nullopt;                        // something on it
      if (x != f.a && flag(s, x, kGrasped)) return std::nullopt;        // the hand is full
    }
    for (int k = 0; k < kNumObjects; ++k) set(s, on(f.a, ObjectId{k}), false);
    set(s, action, true);
    set(s, unary(f.a, kGrasped), false);
  }
  update(s);
  return s;
}

// The controller form (K-6): 1-2 atoms, exactly one of them a positive On / Activated. Returns
// the index of that atom, or -1.
int action_index(std::span<const Atom> focus) {
  if (focus.empty() || focus.size() > 2) return -1;
  int index = -1;
  for (size_t k = 0; k < focus.size(); ++k) {
    if (!is_action(decode(focus[k]))) continue;
    if (index >= 0) return -1;
    index = static_cast<int>(k);
  }
  if (index >= 0 && !focus[static_cast<size_t>(index)].value) return -1;
  return index;
}

// What a call on `action` needs in order to make the side-effect atom `x` true as well, appended
// to `out`. False when that call cannot make `x` true at all.
bool side_effect_conditions(const Atom& x, const Atom& action, std::vector<Atom>& out) {
  const Fact fx = decode(x);
  const Fact fa = decode(action);
  if (ingredient_fact(fx, kCleaned)) {
    const ObjectId i = fx.a;
    if (fa.predicate == kOn && fa.a == i && fa.b == kSink) {
      out.push_back(unary(kSink, kActivated));
      return true;
    }
    if (fa.predicate == kActivated && fa.a == kSink) {
      out.push_back(on(i, kSink));
      return true;
    }
    return false;
  }
  if (ingredient_fact(fx, kCooked)) {
    const ObjectId i = fx.a, cw = cookware_of(i);
    if (fa.predicate == kOn && fa.a == i && fa.b == cw) {
      out.insert(out.end(), {unary(i, kCleaned), on(cw, kStove), unary(kStove, kActivated)});
      return true;
    }
    if (fa.predicate == kActivated && fa.a == kStove) {
      out.insert(out.end(), {unary(i, kCleaned), on(i, cw), on(cw, kStove)});
      return true;
    }
    return false;
  }
  return false;
}

// The call that achieves `x` on its own in `state`: cleaning on an active sink is putting the
// ingredient on it, else activating the sink; cooking likewise with the cookware and the stove.
std::optional<Atom> natural_action(const Atom& x, const SymbolicState& state) {
  const Fact f = decode(x);
  if (ingredient_fact(f, kCleaned)) {
    return flag(state, kSink, kActivated) ? on(f.a, kSink) : unary(kSink, kActivated);
  }
  if (ingredient_fact(f, kCooked)) {
    return flag(state, kStove, kActivated) ? on(f.a, cookware_of(f.a))
                                           : unary(kStove, kActivated);
  }
  return std::nullopt;
}

}  // namespace

bool KitchenOracleRules::depends(const Atom& a, const Atom& b, const SymbolicState& state) const {
  const Fact fa = decode(a), fb = decode(b);
  if (!fa.value || !fb.value || a == b) return false;
  const bool stove_on = flag(state, kStove, kActivated);
  const bool sink_on = flag(state, kSink, kActivated);
  auto is = [](const Atom& x, const Atom& y) { return x == y; };
  if (ingredient_fact(fa, kCooked)) {
    const ObjectId i = fa.a, cw = cookware_of(i);
    if (is(b, unary(i, kCleaned)) || is(b, on(cw, kStove)) || is(b, on(i, cw))) return true;
    if (is(b, unary(kStove, kActivated))) return !stove_on;
    return false;
  }
  if (ingredient_fact(fa, kCleaned)) {
    const ObjectId i = fa.a;
    if (is(b, on(i, kSink))) return true;
    if (is(b, unary(kSink, kActivated))) return !sink_on;
    return false;
  }
  if (fa.predicate == kActivated) {
    if (fa.a == kStove && ingredient_fact(fb, kCooked)) return !stove_on;
    if (fa.a == kSink && ingredient_fact(fb, kCleaned)) return !sink_on;
    return false;
  }
  if (fa.predicate == kOn) {
    // A support is placed before anything goes on it.
    if (fb.predicate == kOn && fb.a == fa.b) return true;
    if (!is_ingredient(fa.a) || fb.a != fa.a) return false;
    const ObjectId i = fa.a, cw = cookware_of(i);
    if (fa.b == kSink) return ingredient_fact(fb, kCleaned) && sink_on;
    if (fa.b == cw) {
      if (ingredient_fact(fb, kCleaned)) return true;
      return ingredient_fact(fb, kCooked) && stove_on;
    }
    return ingredient_fact(fb, kCooked);  // served cooked
  }
  return false;
}

RuleRegression KitchenOracleRules::regress(std::span<const Atom> focus,
                                           const SymbolicState& state) const {
  RPN_CHECK(!focus.empty(), "regress: empty focus block");
  RuleRegression r;
  // Reachable: the controller accepts the block and its call leaves every atom true.
  const int act = action_index(focus);
  if (const auto after = after_call(focus, state)) {
    r.reachable =
        std::all_of(focus.begin(), focus.end(), [&](const Atom& x) { return holds(*after, x); });
  }
  // Precondition: the block, the call for each of its atoms and what that call needs.
  std::vector<Atom> pre(focus.begin(), focus.end());
  for (size_t k = 0; k < focus.size(); ++k) {
    const Atom& x = focus[k];
    if (is_action(decode(x))) continue;
    if (act >= 0 && side_effect_conditions(x, focus[static_cast<size_t>(act)], pre)) continue;
    if (const auto m = natural_action(x, state)) {
      pre.push_back(*m);
      side_effect_conditions(x, *m, pre);
    }
  }
  std::sort(pre.begin(), pre.end());
  pre.erase(std::unique(pre.begin(), pre.end()), pre.end());
  // A precondition that asks for nothing beyond the block cannot make it reachable.
  const bool adds = std::any_of(pre.begin(), pre.end(), [&](const Atom& x) {
    return !holds(state, x) && std::find(focus.begin(), focus.end(), x) == focus.end();
  });
  if (adds) r.precondition = std::move(pre);
  return r;
}

std::optional<SymbolicState> KitchenOracleRules::after_call(std::span<const Atom> subgoal,
                                                           const SymbolicState& state) const {
  const int act = action_index(subgoal);
  if (act < 0) return std::nullopt;
  return simulate(subgoal[static_cast<size_t>(act)], state);
}

const KitchenOracleRules& kitchen_oracle_rules() {
  static const KitchenOracleRules rules;
  return rules;
}

}  // namespace rpn::envs::kitchen
