#pragma once
// The two grid domains as fixed symbolic::Domains (docs/decisions.md G-14, G-16): DoorKey (N = 12:
// door_c, key_c for c in red, green, blue, yellow, purple, grey) and RoomGoal (N = 18: door_c,
// key_c, floor_c). Predicates, all unary, in axis order [Locked, Open, On, Holding, Missing] (code
// names is_locked, is_open, on, holding, missing). Object types: door, key, floor.

#include "rpn/symbolic/domain.h"

namespace rpn::envs::grid {

enum class Layout : uint8_t { kDoorKey, kRoomGoal };

// Predicate axis (G-16).
inline constexpr symbolic::PredicateId kLocked = 0;
inline constexpr symbolic::PredicateId kOpen = 1;
inline constexpr symbolic::PredicateId kOn = 2;
inline constexpr symbolic::PredicateId kHolding = 3;
inline constexpr symbolic::PredicateId kMissing = 4;
inline constexpr int kNumPredicates = 5;

// Built once and shared.
const symbolic::DomainPtr& doorkey_domain();
const symbolic::DomainPtr& roomgoal_domain();
const symbolic::DomainPtr& domain_for(Layout layout);

// Objects per colour (2 for DoorKey, 3 for RoomGoal) and the object (= entity) index of the
// door / key / floor of task colour t (0..5 in the order red, green, blue, yellow, purple, grey).
inline int objects_per_colour(Layout l) { return l == Layout::kDoorKey ? 2 : 3; }
inline int door_object(Layout l, int t) { return objects_per_colour(l) * t; }
inline int key_object(Layout l, int t) { return objects_per_colour(l) * t + 1; }
inline int floor_object(int t) { return 3 * t + 2; }  // RoomGoal only

// MAX_FOV and the feature width F = 10 + 6 + 3 + 4 * MAX_FOV + 2 (G-16): 69 / 101.
inline int max_fov(Layout l) { return l == Layout::kDoorKey ? 12 : 20; }
inline int feature_width(Layout l) { return 10 + 6 + 3 + 4 * max_fov(l) + 2; }

}  // namespace rpn::envs::grid
