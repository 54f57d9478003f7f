// parse_plan against the worked examples of the reference tracer (D-15, K-22). Traces are compared
// through format_trace, whose groups are in canonical atom order (docs/decisions.md D-1), so the
// expected strings below list each group's atoms by (entity, predicate) index: for a door,
// !Locked (predicate 0) comes before Open (predicate 1).

#include "rpn/symbolic/regression.h"

#include <gtest/gtest.h>

#include "support/domains.h"

namespace rpn::symbolic {
namespace {

using rpn::testing::atoms;

std::vector<std::string> traces_text(const Domain& d, const std::vector<std::vector<Atom>>& steps) {
  auto traces = parse_plan(steps);
  EXPECT_TRUE(traces.ok()) << (traces.ok() ? "" : traces.error().message);
  std::vector<std::string> out;
  if (!traces.ok()) return out;
  for (const auto& t : *traces) out.push_back(format_trace(d, t));
  return out;
}

// traces_text for steps written as goal texts, one a step.
std::vector<std::string> step_traces(const Domain& d, const std::vector<std::string>& steps) {
  std::vector<std::vector<Atom>> atom_steps;
  for (const auto& step : steps) atom_steps.push_back(atoms(d, step));
  return traces_text(d, atom_steps);
}

TEST(ParsePlan, DoorKeyRedLockedBlueUnlocked) {
  // D-15: steps [hold key_r], [open_r, unlocked_r], [open_b], final [open_r, open_b].
  auto d = rpn::testing::doorkey_domain();
  const std::vector<std::vector<Atom>> steps = {
      atoms(*d, "Holding(key_red)"), atoms(*d, "Open(door_red) & !Locked(door_red)"),
      atoms(*d, "Open(door_blue)"), atoms(*d, "Open(door_red) & Open(door_blue)")};
  const auto t = traces_text(*d, steps);
  ASSERT_EQ(t.size(), 4u);
  // T1: fetch the key.
  EXPECT_EQ(t[0],
            "L0 [Open(door_red)] [Open(door_blue)] f=0\n"
            "L1 [!Locked(door_red), Open(door_red)] f=0\n"
            "L2 [Holding(key_red)] f=0");
  // T2: the first two levels of T1 (toggle the door).
  EXPECT_EQ(t[1],
            "L0 [Open(door_red)] [Open(door_blue)] f=0\n"
            "L1 [!Locked(door_red), Open(door_red)] f=0");
  // T3: [open_r] (already true when executed, so skipped by the expert).
  EXPECT_EQ(t[2], "L0 [Open(door_red)] [Open(door_blue)] f=0");
  // T4: open blue, with open_r flagged satisfied.
  EXPECT_EQ(t[3], "L0 [Open(door_red)]* [Open(door_blue)] f=1");

  auto parsed = *parse_plan(steps);
  EXPECT_EQ(parsed[0].num_levels(), 3);
  EXPECT_EQ(parsed[0].leaf(), atoms(*d, "Holding(key_red)"));
  EXPECT_EQ(parsed[3].leaf(), atoms(*d, "Open(door_blue)"));
  EXPECT_EQ(parsed[0].levels[1].num_atoms(), 2);
}

TEST(ParsePlan, DoorKeyGreyUnlockedThenBlueLocked) {
  // D-15's reference run: task colours [grey, blue], grey unlocked, blue locked.
  auto d = rpn::testing::doorkey_domain();
  const auto t = step_traces(
      *d, {"Open(door_grey)", "Holding(key_blue)", "Open(door_blue) & !Locked(door_blue)",
           "Open(door_grey) & Open(door_blue)"});
  ASSERT_EQ(t.size(), 4u);
  // Level-0 groups are sorted by preimage index (grey's step 0 before blue's step 2), not by
  // entity index.
  EXPECT_EQ(t, (std::vector<std::string>{
                   "L0 [Open(door_grey)] [Open(door_blue)] f=0",
                   "L0 [Open(door_grey)]* [Open(door_blue)] f=1\n"
                   "L1 [!Locked(door_blue), Open(door_blue)] f=0\n"
                   "L2 [Holding(key_blue)] f=0",
                   "L0 [Open(door_grey)]* [Open(door_blue)] f=1\n"
                   "L1 [!Locked(door_blue), Open(door_blue)] f=0",
                   "L0 [Open(door_grey)]* [Open(door_blue)] f=1",
               }));
}

// RoomGoal examples in a RoomGoal-like domain: door, key, floor of one colour.
DomainPtr room_domain() {
  return rpn::testing::make_domain(
      {.name = "roomgoal-mini",
       .types = {"door", "key", "floor"},
       .objects = {{"door_red", "door"}, {"key_red", "key"}, {"floor_red", "floor"}},
       .predicates = rpn::testing::doorkey_predicates()});
}

// The traces of fetching key_red and opening the locked door_red below the top level `l0`.
std::vector<std::string> key_door_traces(const std::string& l0) {
  const std::string l1 = l0 + "\nL1 [!Locked(door_red), Open(door_red)] f=0";
  return {l1 + "\nL2 [Holding(key_red)] f=0", l1, l0};
}

TEST(ParsePlan, RoomGoalKeyDoor) {
  auto d = room_domain();
  const auto t =
      step_traces(*d, {"Holding(key_red)", "Open(door_red) & !Locked(door_red)", "Open(door_red)"});
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t, key_door_traces("L0 [Open(door_red)] f=0"));
}

TEST(ParsePlan, RoomGoalDoorGoalSkipsAliasStep) {
  // Steps [open d], [on floor], final [on floor]: the step-1 [On] is an alias, skipped, so the
  // precondition of On(floor) is Open(door).
  auto d = room_domain();
  const auto t = step_traces(*d, {"Open(door_red)", "On(floor_red)", "On(floor_red)"});
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t, (std::vector<std::string>{
                   "L0 [On(floor_red)] f=0\nL1 [Open(door_red)] f=0",
                   "L0 [On(floor_red)] f=0",
               }));
}

TEST(ParsePlan, RoomGoalKeyDoorGoal) {
  auto d = room_domain();
  const auto t = step_traces(*d, {"Holding(key_red)", "Open(door_red) & !Locked(door_red)",
                                  "On(floor_red)", "On(floor_red)"});
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t, key_door_traces("L0 [On(floor_red)] f=0"));
}

// The kitchen steps of K-22 for x (and optionally a second ingredient y).
std::vector<std::vector<Atom>> kitchen_steps(const Domain& d, bool with_y) {
  std::vector<std::vector<Atom>> s = {
      atoms(d, "On(x, sink)"),                                // s0
      atoms(d, "Cleaned(x) & Activated(sink)"),               // s1
      atoms(d, "On(pot, stove)"),                             // s2
      atoms(d, "On(x, pot)"),                                 // s3
      atoms(d, "Cleaned(x) & Cooked(x) & Activated(stove)"),  // s4
      atoms(d, "On(plate, serv)"),                            // s5
      atoms(d, "On(x, plate)"),                               // s6
  };
  if (!with_y) {
    s.push_back(atoms(d, "On(plate, serv) & On(x, plate) & Cooked(x)"));
  } else {
    s.push_back(atoms(d, "Cleaned(y) & On(y, sink)"));             // s7
    s.push_back(atoms(d, "Cleaned(y) & Cooked(y) & On(y, pot)"));  // s8
    s.push_back(atoms(d, "On(y, plate)"));                         // s9
    s.push_back(atoms(d, "On(plate, serv) & On(x, plate) & Cooked(x) & On(y, plate) & Cooked(y)"));
  }
  return s;
}

TEST(ParsePlan, KitchenOneDishTable) {
  auto d = rpn::testing::mini_kitchen_domain();
  const auto t = traces_text(*d, kitchen_steps(*d, false));
  ASSERT_EQ(t.size(), 9u);
  const std::string l0 = "L0 [Cooked(x)] [On(plate, serv)] [On(x, plate)] f=0";
  EXPECT_EQ(t,
            (std::vector<std::string>{
                // T1: pick+place x to the sink.
                l0 + "\nL1 [Cleaned(x)] [Cooked(x), Activated(stove)] f=0"
                     "\nL2 [Cleaned(x), Activated(sink)] f=0"
                     "\nL3 [On(x, sink)] f=0",
                // T2: T1 without L3 (activate the sink).
                l0 + "\nL1 [Cleaned(x)] [Cooked(x), Activated(stove)] f=0"
                     "\nL2 [Cleaned(x), Activated(sink)] f=0",
                // T3: L0, L1 only (skipped when run: cleaned already true).
                l0 + "\nL1 [Cleaned(x)] [Cooked(x), Activated(stove)] f=0",
                // T4: cleaned is flagged, the focus moves to [cooked, act stove]; pot to the stove.
                l0 + "\nL1 [Cleaned(x)]* [Cooked(x), Activated(stove)] f=1"
                     "\nL2 [On(x, pot)] f=0"
                     "\nL3 [On(pot, stove)] f=0",
                // T5: x into the pot.
                l0 + "\nL1 [Cleaned(x)]* [Cooked(x), Activated(stove)] f=1"
                     "\nL2 [On(x, pot)] f=0",
                // T6: activate the stove.
                l0 + "\nL1 [Cleaned(x)]* [Cooked(x), Activated(stove)] f=1",
                // T7: [[cooked]] (skipped when run).
                l0,
                // T8: plate to serving.
                "L0 [Cooked(x)]* [On(plate, serv)] [On(x, plate)] f=1",
                // T9: x onto the plate.
                "L0 [Cooked(x)]* [On(plate, serv)]* [On(x, plate)] f=2",
            }));
}

TEST(ParsePlan, KitchenSecondIngredient) {
  auto d = rpn::testing::mini_kitchen_domain();
  const auto t = traces_text(*d, kitchen_steps(*d, true));
  ASSERT_EQ(t.size(), 14u);
  const std::string groups0 =
      "L0 [Cooked(x)]* [On(plate, serv)]* [On(x, plate)]* [Cooked(y)] [On(y, plate)]";
  // The first nine traces are x's, then y adds [cooked y],[cleaned y],[cleaned y, on(y,sink)],
  // then [cooked y],[cooked y, on(y,pot)], then [on(y,plate)].
  EXPECT_EQ(t[9], groups0 +
                      " f=3\nL1 [Cleaned(y)] [Cooked(y), On(y, pot)] f=0"
                      "\nL2 [Cleaned(y), On(y, sink)] f=0");
  EXPECT_EQ(t[10], groups0 + " f=3\nL1 [Cleaned(y)] [Cooked(y), On(y, pot)] f=0");
  EXPECT_EQ(t[11], groups0 + " f=3\nL1 [Cleaned(y)]* [Cooked(y), On(y, pot)] f=1");
  EXPECT_EQ(t[12], groups0 + " f=3");
  EXPECT_EQ(t[13],
            "L0 [Cooked(x)]* [On(plate, serv)]* [On(x, plate)]* [Cooked(y)]* [On(y, plate)] f=4");
  EXPECT_EQ(t[0].substr(0, t[0].find('\n')),
            "L0 [Cooked(x)] [On(plate, serv)] [On(x, plate)] [Cooked(y)] [On(y, plate)] f=0");
}

TEST(ParsePlan, AtomOrderInsideStepsIsIrrelevant) {
  auto d = rpn::testing::doorkey_domain();
  auto a = atoms(*d, "Open(door_red) & !Locked(door_red)");
  std::vector<Atom> reversed(a.rbegin(), a.rend());
  const std::vector<std::vector<Atom>> s1 = {atoms(*d, "Holding(key_red)"), a,
                                             atoms(*d, "Open(door_red)")};
  const std::vector<std::vector<Atom>> s2 = {atoms(*d, "Holding(key_red)"), reversed,
                                             atoms(*d, "Open(door_red)")};
  EXPECT_EQ(traces_text(*d, s1), traces_text(*d, s2));
}

TEST(ParsePlan, Errors) {
  auto d = rpn::testing::doorkey_domain();
  EXPECT_FALSE(parse_plan({}).ok());
  const std::vector<std::vector<Atom>> empty_step = {{}, atoms(*d, "Open(door_red)")};
  EXPECT_FALSE(parse_plan(empty_step).ok());
  // Open(door_red) of the goal occurs in two earlier steps: no unique preimage index.
  const std::vector<std::vector<Atom>> twice = {atoms(*d, "Open(door_red)"),
                                                atoms(*d, "Open(door_red) & Open(door_blue)"),
                                                atoms(*d, "Open(door_red)")};
  auto r = parse_plan(twice);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("two earlier steps"), std::string::npos);
}

}  // namespace
}  // namespace rpn::symbolic
