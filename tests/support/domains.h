#pragma once
// The symbolic domains the tests write inline, built in one place: DoorKey-like domains (a door
// and a key per colour, the grid predicates P = [Locked, Open, On, Holding, Missing], E = N) and
// kitchen-like ones (P = [Grasped, Cooked, Cleaned, Activated, On] with a binary On, E = N + N*N),
// plus goal-text helpers that throw on a parse error.

#include <string>
#include <vector>

#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal.h"

namespace rpn::testing {

// [Locked, Open, On, Holding, Missing], all unary (the grid's predicate axis).
std::vector<symbolic::PredicateDef> doorkey_predicates();
// [Grasped, Cooked, Cleaned, Activated, On], On binary (the kitchen's predicate axis).
std::vector<symbolic::PredicateDef> kitchen_predicates();
// door_<c> ("door") then key_<c> ("key") for every colour, in the given order.
std::vector<symbolic::ObjectDef> door_key_objects(const std::vector<std::string>& colours);
// Domain::create(spec); throws std::runtime_error when the spec is invalid.
symbolic::DomainPtr make_domain(const symbolic::DomainSpec& spec);

// "doorkey": the grid's DoorKey entity layout, door and key of red, green, blue, yellow, purple,
// grey (12 objects).
symbolic::DomainPtr doorkey_domain();
// "doors" with the DoorKey predicates on door_key_objects(colours).
symbolic::DomainPtr doors_domain(const std::vector<std::string>& colours);
// "kitchenette": tomato (food), pot (cookware), stove (surface); E = 3 + 9.
symbolic::DomainPtr kitchenette_domain();
// "kitchen-mini": x, y (food), sink, stove (appliance), pot, plate, serv; E = 7 + 49.
symbolic::DomainPtr mini_kitchen_domain();

// The goal of a goal text ("Open(door_red) & Holding(key_red)"), its atoms in canonical order,
// and the first of them.
symbolic::Goal goal(const symbolic::Domain& d, const std::string& text);
std::vector<symbolic::Atom> atoms(const symbolic::Domain& d, const std::string& text);
symbolic::Atom atom(const symbolic::Domain& d, const std::string& text);

}  // namespace rpn::testing
