#pragma once
// Small domains written inline for the symbolic tests: a DoorKey-like one with unary predicates
// only (E = N) and a kitchen-like one with a binary On (E = N + N*N).

#include "rpn/symbolic/domain.h"

namespace rpn::symbolic::testing {

inline DomainPtr doors_domain() {
  DomainSpec s;
  s.name = "doors";
  s.types = {"door", "key"};
  s.objects = {{"door_red", "door"}, {"key_red", "key"}, {"door_blue", "door"}, {"key_blue", "key"}};
  s.predicates = {{"Locked", "is_locked", 1}, {"Open", "is_open", 1}, {"On", "on", 1},
                  {"Holding", "holding", 1}, {"Missing", "missing", 1}};
  return *Domain::create(s);
}

inline DomainPtr kitchen_like_domain() {
  DomainSpec s;
  s.name = "kitchenette";
  s.types = {"food", "cookware", "surface"};
  s.objects = {{"tomato", "food"}, {"pot", "cookware"}, {"stove", "surface"}};
  s.predicates = {{"Grasped", "grasped", 1}, {"Cooked", "cooked", 1}, {"Cleaned", "cleaned", 1},
                  {"Activated", "activated", 1}, {"On", "on", 2}};
  return *Domain::create(s);
}

}  // namespace rpn::symbolic::testing
