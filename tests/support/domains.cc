#include "support/domains.h"

#include <stdexcept>

#include "rpn/symbolic/goal_text.h"

namespace rpn::testing {

std::vector<symbolic::PredicateDef> doorkey_predicates() {
  return {{"Locked", "is_locked", 1},
          {"Open", "is_open", 1},
          {"On", "on", 1},
          {"Holding", "holding", 1},
          {"Missing", "missing", 1}};
}

std::vector<symbolic::PredicateDef> kitchen_predicates() {
  return {{"Grasped", "grasped", 1},
          {"Cooked", "cooked", 1},
          {"Cleaned", "cleaned", 1},
          {"Activated", "activated", 1},
          {"On", "on", 2}};
}

std::vector<symbolic::ObjectDef> door_key_objects(const std::vector<std::string>& colours) {
  std::vector<symbolic::ObjectDef> objects;
  for (const auto& c : colours) {
    objects.push_back({"door_" + c, "door"});
    objects.push_back({"key_" + c, "key"});
  }
  return objects;
}

symbolic::DomainPtr make_domain(const symbolic::DomainSpec& spec) {
  auto d = symbolic::Domain::create(spec);
  if (!d.ok()) throw std::runtime_error(d.error().message);
  return *d;
}

symbolic::DomainPtr doorkey_domain() {
  return make_domain(
      {.name = "doorkey",
       .types = {"door", "key"},
       .objects = door_key_objects({"red", "green", "blue", "yellow", "purple", "grey"}),
       .predicates = doorkey_predicates()});
}

symbolic::DomainPtr doors_domain(const std::vector<std::string>& colours) {
  return make_domain({.name = "doors",
                      .types = {"door", "key"},
                      .objects = door_key_objects(colours),
                      .predicates = doorkey_predicates()});
}

symbolic::DomainPtr kitchenette_domain() {
  return make_domain({.name = "kitchenette",
                      .types = {"food", "cookware", "surface"},
                      .objects = {{"tomato", "food"}, {"pot", "cookware"}, {"stove", "surface"}},
                      .predicates = kitchen_predicates()});
}

symbolic::DomainPtr mini_kitchen_domain() {
  return make_domain({.name = "kitchen-mini",
                      .types = {"food", "appliance", "cookware", "plate", "serving"},
                      .objects = {{"x", "food"},
                                  {"y", "food"},
                                  {"sink", "appliance"},
                                  {"stove", "appliance"},
                                  {"pot", "cookware"},
                                  {"plate", "plate"},
                                  {"serv", "serving"}},
                      .predicates = kitchen_predicates()});
}

symbolic::Goal goal(const symbolic::Domain& d, const std::string& text) {
  auto g = symbolic::parse_goal(d, text);
  if (!g.ok()) throw std::runtime_error(g.error().message);
  return *g;
}

std::vector<symbolic::Atom> atoms(const symbolic::Domain& d, const std::string& text) {
  return goal(d, text).atoms();
}

symbolic::Atom atom(const symbolic::Domain& d, const std::string& text) {
  return goal(d, text).atoms().at(0);
}

}  // namespace rpn::testing
