#pragma once
// Goal text in the paper's notation:
//   goal  := atom { "&" atom }          ("∧" is accepted for "&")
//   atom  := [ "!" ] Name "(" object [ "," object ] ")"   ("¬" is accepted for "!")
// e.g. "Open(door_red) & !Locked(door_red)", "On(tomato, pot)". Whitespace is free. A unary
// predicate takes one object, a binary one an ordered pair of two different objects. The printer
// writes atoms in canonical order (entity, then predicate index) joined by " & ";
// parse(print(g)) == g.

#include <string>
#include <string_view>

#include "rpn/base/result.h"
#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal.h"

namespace rpn::symbolic {

// Errors name the 1-based column and what was expected ("goal: column 6: expected '(' after
// 'Open'"), list the valid names for an unknown predicate or object, and reject a wrong arity, a
// binary atom naming one object twice ("On(tomato, tomato)"), a duplicate or a contradictory
// atom, or an empty goal.
Result<Goal> parse_goal(const Domain& domain, std::string_view text);

std::string format_atom(const Domain& domain, const Atom& atom);
std::string format_goal(const Domain& domain, const Goal& goal);

}  // namespace rpn::symbolic
