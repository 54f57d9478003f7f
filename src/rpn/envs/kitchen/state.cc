#include "rpn/envs/kitchen/state.h"

#include <fmt/format.h>

#include <cmath>

#include "rpn/base/check.h"

namespace rpn::envs::kitchen {

namespace {
size_t idx(ObjectId o) { return static_cast<size_t>(o.index); }
std::string oname(ObjectId o) { return std::string(object_info(o).name); }
}  // namespace

bool on_rule(const Aabb& a, const Aabb& b) {
  const Vec3 c = a.center();
  return std::abs(a.lo.z - b.hi.z) < kOnTolerance && c.x >= b.lo.x && c.x <= b.hi.x &&
         c.y >= b.lo.y && c.y <= b.hi.y;
}

void KitchenState::clear() {
  grasped = {};
  cooked = {};
  cleaned = {};
  activated = {};
  tint = {};
  held.reset();
}

bool KitchenState::flag(ObjectId o, int predicate) const {
  switch (predicate) {
    case kGrasped:
      return grasped[idx(o)];
    case kCooked:
      return cooked[idx(o)];
    case kCleaned:
      return cleaned[idx(o)];
    case kActivated:
      return activated[idx(o)];
    default:
      RPN_CHECK(false, "flag: predicate {} is not unary", predicate);
  }
  return false;
}

void KitchenState::set_flag(ObjectId o, int predicate, bool value) {
  switch (predicate) {
    case kGrasped:
      grasped[idx(o)] = value;
      break;
    case kCooked:
      cooked[idx(o)] = value;
      if (value) tint[idx(o)] = BodyLook::Tint::kCooked;
      break;
    case kCleaned:
      cleaned[idx(o)] = value;
      if (value && !cooked[idx(o)]) tint[idx(o)] = BodyLook::Tint::kCleaned;
      break;
    case kActivated:
      activated[idx(o)] = value;
      break;
    default:
      RPN_CHECK(false, "set_flag: predicate {} is not unary", predicate);
  }
}

std::string KitchenState::integrity_violation() const {
  for (int a = 0; a < kNumObjects; ++a) {
    int supports = 0, first = -1;
    for (int b = 0; b < kNumObjects; ++b) {
      if (!on[static_cast<size_t>(a)][static_cast<size_t>(b)]) continue;
      if (++supports == 1) {
        first = b;
      } else {
        return fmt::format("{} is on both {} and {}", oname(ObjectId{a}), oname(ObjectId{first}),
                           oname(ObjectId{b}));
      }
    }
  }
  return "";
}

symbolic::SymbolicState KitchenState::symbolic() const {
  const auto& d = *kitchen_domain();
  symbolic::SymbolicState s(static_cast<size_t>(d.num_cells()), 0);
  for (int i = 0; i < kNumObjects; ++i) {
    const auto u = static_cast<size_t>(i);
    const auto e = d.unary_entity(i);
    s[static_cast<size_t>(d.cell(e, kGrasped))] = grasped[u];
    s[static_cast<size_t>(d.cell(e, kCooked))] = cooked[u];
    s[static_cast<size_t>(d.cell(e, kCleaned))] = cleaned[u];
    s[static_cast<size_t>(d.cell(e, kActivated))] = activated[u];
    for (int j = 0; j < kNumObjects; ++j) {
      s[static_cast<size_t>(d.cell(d.pair_entity(i, j), kOn))] = on[u][static_cast<size_t>(j)];
    }
  }
  return s;
}

std::string KitchenState::facts(ObjectId o) const {
  std::string out;
  for (int j = 0; j < kNumObjects; ++j) {
    if (on[idx(o)][static_cast<size_t>(j)]) out += " on " + oname(ObjectId{j});
  }
  if (grasped[idx(o)]) out += " grasped";
  if (cleaned[idx(o)]) out += " cleaned";
  if (cooked[idx(o)]) out += " cooked";
  if (activated[idx(o)]) out += " activated";
  return out;
}

void update_predicates(const CollisionWorld& world, KitchenState& s) {
  std::array<Aabb, kNumObjects> box;
  for (int i = 0; i < kNumObjects; ++i) box[static_cast<size_t>(i)] = world.aabb(ObjectId{i});
  // 1. on(a, b) by the support rule.
  for (size_t a = 0; a < kNumObjects; ++a) {
    for (size_t b = 0; b < kNumObjects; ++b) s.on[a][b] = a != b && on_rule(box[a], box[b]);
  }
  // 2. Cooking: on an active stove, cleaned veggies in the pot and cleaned fruits in the pan.
  if (s.activated[idx(kStove)]) {
    for (const auto cw : {kPot, kPan}) {
      if (!s.on[idx(cw)][idx(kStove)]) continue;
      for (int i = 0; i < kNumObjects; ++i) {
        const ObjectId ing{i};
        if (!is_ingredient(ing) || !s.on[idx(ing)][idx(cw)]) continue;
        const bool right = (cw == kPan) == (object_info(ing).category == Category::kFruit);
        if (right && s.cleaned[idx(ing)]) {
          s.cooked[idx(ing)] = true;
          s.tint[idx(ing)] = BodyLook::Tint::kCooked;
        }
      }
    }
  }
  // 3. Cleaning: every ingredient on an active sink.
  if (s.activated[idx(kSink)]) {
    for (int i = 0; i < kNumObjects; ++i) {
      const ObjectId ing{i};
      if (is_ingredient(ing) && s.on[idx(ing)][idx(kSink)]) {
        s.cleaned[idx(ing)] = true;
        s.tint[idx(ing)] = BodyLook::Tint::kCleaned;
      }
    }
  }
  // 4. Activation colours come from `activated` at render time.
  ++s.version;
}

}  // namespace rpn::envs::kitchen
