#pragma once
// Domains written inline for the data-module tests: the DoorKey entity layout of G-14 / G-16
// (12 objects, P = [Locked, Open, On, Holding, Missing]) and a one-kitchen-counter domain with the
// kitchen predicates (binary On, E = N + N*N) for the trace examples of D-15 and K-22
// (docs/decisions.md).

#include <string>

#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::data::testing {

inline symbolic::DomainPtr doorkey_domain() {
  symbolic::DomainSpec s;
  s.name = "doorkey";
  s.types = {"door", "key"};
  for (const char* c : {"red", "green", "blue", "yellow", "purple", "grey"}) {
    s.objects.push_back({std::string("door_") + c, "door"});
    s.objects.push_back({std::string("key_") + c, "key"});
  }
  s.predicates = {{"Locked", "is_locked", 1},
                  {"Open", "is_open", 1},
                  {"On", "on", 1},
                  {"Holding", "holding", 1},
                  {"Missing", "missing", 1}};
  return *symbolic::Domain::create(s);
}

inline symbolic::DomainPtr kitchen_domain() {
  symbolic::DomainSpec s;
  s.name = "kitchen-mini";
  s.types = {"food", "appliance", "cookware", "plate", "serving"};
  s.objects = {{"x", "food"},          {"y", "food"},       {"sink", "appliance"},
               {"stove", "appliance"}, {"pot", "cookware"}, {"plate", "plate"},
               {"serv", "serving"}};
  s.predicates = {{"Grasped", "grasped", 1},
                  {"Cooked", "cooked", 1},
                  {"Cleaned", "cleaned", 1},
                  {"Activated", "activated", 1},
                  {"On", "on", 2}};
  return *symbolic::Domain::create(s);
}

// The atoms of a goal text, in canonical order ("Open(door_red) & Holding(key_red)").
inline std::vector<symbolic::Atom> atoms(const symbolic::Domain& d, const std::string& text) {
  auto g = symbolic::parse_goal(d, text);
  if (!g.ok()) throw std::runtime_error(g.error().message);
  return g->atoms();
}

}  // namespace rpn::data::testing
