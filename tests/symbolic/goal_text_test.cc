#include "rpn/symbolic/goal_text.h"

#include <gtest/gtest.h>

#include "rpn/base/rng.h"
#include "support/domains.h"

namespace rpn::symbolic {
namespace {

TEST(GoalText, ParsesThePapersNotation) {
  auto d = rpn::testing::doors_domain({"red", "blue"});
  auto g = parse_goal(*d, "Open(door_red) & !Locked(door_red)");
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_EQ(g->size(), 2u);
  EXPECT_EQ(format_goal(*d, *g), "!Locked(door_red) & Open(door_red)");
  // Unicode connectives and free whitespace.
  auto u = parse_goal(*d, "  Open( door_red )\u2227\u00acLocked(door_red)\n");
  ASSERT_TRUE(u.ok()) << u.error().message;
  EXPECT_EQ(*u, *g);
  // Code names are accepted too.
  EXPECT_TRUE(parse_goal(*d, "is_open(door_red)").ok());
}

TEST(GoalText, BinaryPredicatesTakeOrderedPairs) {
  auto d = rpn::testing::kitchenette_domain();
  auto g = parse_goal(*d, "On(tomato, pot) & Cooked(tomato)");
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_EQ(format_goal(*d, *g), "Cooked(tomato) & On(tomato, pot)");
  EXPECT_EQ(g->atoms()[1].entity, d->pair_entity(0, 1));
}

void expect_error(const Domain& d, const std::string& text, const std::string& fragment) {
  auto g = parse_goal(d, text);
  ASSERT_FALSE(g.ok()) << text;
  EXPECT_NE(g.error().message.find(fragment), std::string::npos)
      << "'" << text << "' gave: " << g.error().message;
  EXPECT_EQ(g.error().message.find('\n'), std::string::npos);
}

TEST(GoalText, ErrorsNameThePositionAndTheProblem) {
  auto d = rpn::testing::doors_domain({"red", "blue"});
  expect_error(*d, "", "empty");
  expect_error(*d, "Open door_red", "column 6: expected '(' after 'Open'");
  expect_error(*d, "Opn(door_red)", "unknown predicate 'Opn' (valid: Locked, Open, On, Holding");
  expect_error(*d, "Open(door_pink)", "unknown object 'door_pink' (valid: door_red, key_red");
  expect_error(*d, "Open(door_red, key_red)", "'Open' takes 1 object, got 2");
  expect_error(*d, "Open(door_red) & Open(door_red)", "duplicate atom Open(door_red)");
  expect_error(*d, "Open(door_red) & !Open(door_red)", "contradictory atom");
  expect_error(*d, "Open(door_red) &", "at the end: expected a predicate name");
  expect_error(*d, "Open(door_red) Open(key_red)", "column 16: expected '&'");
  expect_error(*d, "Open(door_red", "at the end: expected ',' or ')'");
  auto k = rpn::testing::kitchenette_domain();
  expect_error(*k, "On(tomato)", "'On' takes 2 objects, got 1");
  expect_error(*k, "On(tomato, tomato)",
               "column 1: 'On' relates two different objects, got 'tomato' twice");
}

TEST(GoalText, RandomGoalsRoundTrip) {
  for (const auto& d : {rpn::testing::doors_domain({"red", "blue"}), rpn::testing::kitchenette_domain()}) {
    Rng rng(11);
    for (int trial = 0; trial < 2000; ++trial) {
      std::vector<uint8_t> classes(static_cast<size_t>(d->num_cells()), kNull);
      const int atoms = 1 + static_cast<int>(rng.below(6));
      for (int i = 0; i < atoms; ++i) {
        const auto p = static_cast<PredicateId>(rng.below(static_cast<uint64_t>(d->num_predicates())));
        const int arity = d->predicate(p).arity;
        const auto a = static_cast<ObjectId>(rng.below(static_cast<uint64_t>(d->num_objects())));
        // A pair of two different objects (the parser refuses a self pair).
        auto b = static_cast<ObjectId>(rng.below(static_cast<uint64_t>(d->num_objects() - 1)));
        if (b >= a) ++b;
        const EntityId e = arity == 1 ? d->unary_entity(a) : d->pair_entity(a, b);
        classes[static_cast<size_t>(d->cell(e, p))] = rng.bernoulli(0.5) ? kTrue : kFalse;
      }
      const Goal g = Goal::from_classes(*d, classes);
      const std::string text = format_goal(*d, g);
      auto back = parse_goal(*d, text);
      ASSERT_TRUE(back.ok()) << text << ": " << back.error().message;
      EXPECT_EQ(*back, g) << text;
    }
  }
}

}  // namespace
}  // namespace rpn::symbolic
