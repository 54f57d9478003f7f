// decode_focus (docs/decisions.md A-7): the reference's per-cell argmax by default, and with
// nonempty_focus an all-Null argmax replaced by the goal cell most likely in focus.

#include <gtest/gtest.h>

#include <vector>

#include "rpn/planning/learned/learned_planners.h"

namespace rpn::planning::learned {
namespace {

// Three cells; cell logits (False, True, Null).
const std::vector<float> kAllNull = {0.0f, 1.0f, 3.0f,    // goal True, margin -2
                                     2.5f, 0.0f, 3.0f,    // goal False, margin -0.5
                                     0.0f, 2.9f, 3.0f};   // not in the goal, margin -0.1
const std::vector<uint8_t> kGoal = {1, 0, 2};

TEST(DecodeFocus, ArgmaxByDefault) {
  EXPECT_EQ(decode_focus(kAllNull, kGoal, {}), (std::vector<uint8_t>{2, 2, 2}));
  const std::vector<float> mixed = {0.0f, 4.0f, 3.0f, 2.5f, 0.0f, 3.0f, 0.0f, 2.9f, 3.0f};
  EXPECT_EQ(decode_focus(mixed, kGoal, {.nonempty_focus = true}),
            (std::vector<uint8_t>{1, 2, 2}));  // not empty: kept as it is
}

TEST(DecodeFocus, NonEmptyPicksTheLikeliestGoalCell) {
  // Cell 2 has the highest margin but is not a goal atom; cell 1 wins, in its class False.
  EXPECT_EQ(decode_focus(kAllNull, kGoal, {.nonempty_focus = true}),
            (std::vector<uint8_t>{2, 0, 2}));
  // An empty goal stays empty.
  EXPECT_EQ(decode_focus(kAllNull, std::vector<uint8_t>{2, 2, 2}, {.nonempty_focus = true}),
            (std::vector<uint8_t>{2, 2, 2}));
}

}  // namespace
}  // namespace rpn::planning::learned
