#include "rpn/symbolic/goal.h"

#include <gtest/gtest.h>

#include "support/domains.h"

namespace rpn::symbolic {
namespace {

TEST(Goal, CanonicalOrderAndErrors) {
  auto d = rpn::testing::doors_domain({"red", "blue"});
  auto g = Goal::make(*d, {{2, 1, true}, {0, 1, true}, {0, 0, false}});
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->atoms()[0], (Atom{0, 0, false}));
  EXPECT_EQ(g->atoms()[2], (Atom{2, 1, true}));
  EXPECT_FALSE(Goal::make(*d, {{0, 1, true}, {0, 1, true}}).ok());   // duplicate
  EXPECT_FALSE(Goal::make(*d, {{0, 1, true}, {0, 1, false}}).ok());  // contradiction
  EXPECT_FALSE(Goal::make(*d, {{9, 1, true}}).ok());                 // no such entity
}

TEST(Goal, ThreeClassEncodingAndBack) {
  auto d = rpn::testing::doors_domain({"red", "blue"});
  auto g = *Goal::make(*d, {{0, 1, true}, {0, 0, false}});
  const auto classes = g.to_classes(*d);
  ASSERT_EQ(classes.size(), 20u);
  EXPECT_EQ(classes[0], kFalse);  // Locked(door_red) = False
  EXPECT_EQ(classes[1], kTrue);   // Open(door_red) = True
  for (size_t i = 2; i < classes.size(); ++i) EXPECT_EQ(classes[i], kNull);
  EXPECT_EQ(Goal::from_classes(*d, classes), g);

  const auto oh = g.to_one_hot(*d);
  ASSERT_EQ(oh.size(), 60u);
  EXPECT_EQ(oh[0 * 3 + 0], 1.0f);  // cell 0 class False
  EXPECT_EQ(oh[1 * 3 + 1], 1.0f);  // cell 1 class True
  EXPECT_EQ(oh[2 * 3 + 2], 1.0f);  // cell 2 Null
  EXPECT_EQ(Goal::from_one_hot(*d, oh), g);

  EXPECT_EQ(Goal::from_values_mask(*d, g.to_values(*d), g.to_mask(*d)), g);
}

TEST(Goal, DecodeScoresUsesTrueChannelAndNullChannel) {
  auto d = rpn::testing::doors_domain({"red", "blue"});
  std::vector<float> scores(60, 0.0f);
  for (size_t c = 0; c < 20; ++c) scores[3 * c + 2] = 1.0f;  // all Null
  scores[5 * 3 + 0] = 0.1f;  // cell 5 = (entity 1, Locked): mask 0.9, value 0.2 -> False
  scores[5 * 3 + 1] = 0.2f;
  scores[5 * 3 + 2] = 0.1f;
  auto g = Goal::from_one_hot(*d, scores);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g.atoms()[0], (Atom{1, 0, false}));
}

TEST(Goal, HoldsOnState) {
  auto d = rpn::testing::doors_domain({"red", "blue"});
  SymbolicState s(20, 0);
  auto g = *Goal::make(*d, {{0, 1, true}, {0, 0, false}});
  EXPECT_FALSE(g.holds(s, *d));
  s[1] = 1;
  EXPECT_TRUE(g.holds(s, *d));
  s[0] = 1;
  EXPECT_FALSE(g.holds(s, *d));
  EXPECT_TRUE(Goal().holds(s, *d));
}

}  // namespace
}  // namespace rpn::symbolic
