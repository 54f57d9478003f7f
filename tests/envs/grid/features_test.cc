// Feature rows and symbolic state (docs/decisions.md G-16, incl. its worked check), goal
// encodings of hand-made states (S3), grid_state (G-9) and the ASCII render (G-11).

#include "rpn/envs/grid/features.h"

#include <gtest/gtest.h>

#include <set>

#include "envs/grid/grid_test_util.h"
#include "rpn/envs/grid/domains.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::envs::grid {
namespace {

using namespace testing;  // NOLINT
constexpr Layout kDK = Layout::kDoorKey;
constexpr Layout kRG = Layout::kRoomGoal;

std::set<int> bits(const std::vector<uint8_t>& rows, int f, int i) {
  std::set<int> out;
  for (int k = 0; k < f; ++k) {
    if (rows[static_cast<size_t>(i * f + k)] != 0) out.insert(k);
  }
  return out;
}

TEST(GridFeatures, Widths) {
  EXPECT_EQ(feature_width(kDK), 69);
  EXPECT_EQ(feature_width(kRG), 101);
  std::vector<uint8_t> rows;
  feature_rows(blank_world(kDK), 12, &rows);
  EXPECT_EQ(rows.size(), 12u * 69u);
  feature_rows(blank_world(kRG), 20, &rows);
  EXPECT_EQ(rows.size(), 18u * 101u);
}

TEST(GridFeatures, SpecWorkedCheck) {
  // G-16: a closed unlocked red door at (L, Fw) = (-5, -1) sets bits {4, 10, 26, 55}.
  // Facing south (dir 1), (L, Fw) = (dx, dy): agent (6, 6), door (1, 5).
  GridWorld w = blank_world(kDK);
  w.set_agent(6, 6, 1);
  put_door(w, kDK, kRed, 1, 5, false, false);
  EXPECT_EQ(ego_offset(w, 1, 5).left, -5);
  EXPECT_EQ(ego_offset(w, 1, 5).forward, -1);
  put_door(w, kDK, kBlue, 9, 5, false, true);    // locked blue: {4, 12, 17, ...}
  put_door(w, kDK, kYellow, 3, 1, true, false);  // open yellow: {4, 14, 16, ...}
  std::vector<uint8_t> rows;
  feature_rows(w, 12, &rows);
  EXPECT_EQ(bits(rows, 69, door_object(kDK, kRed)), (std::set<int>{4, 10, 26, 55}));
  const auto blue = bits(rows, 69, door_object(kDK, kBlue));
  EXPECT_EQ(blue.size(), 5u);
  EXPECT_TRUE(blue.count(4) && blue.count(12) && blue.count(17));
  const auto yellow = bits(rows, 69, door_object(kDK, kYellow));
  EXPECT_EQ(yellow.size(), 5u);
  EXPECT_TRUE(yellow.count(4) && yellow.count(14) && yellow.count(16));
  // Yellow is minigrid colour 4 and purple 3, although yellow comes first in entity order.
  put_door(w, kDK, kPurple, 7, 1, false, false);
  feature_rows(w, 12, &rows);
  EXPECT_TRUE(bits(rows, 69, door_object(kDK, kPurple)).count(13));
}

TEST(GridFeatures, EgoFrameAllDirections) {
  // Facing east, one cell east is (L, Fw) = (0, +1) and one cell south is (-1, 0).
  GridWorld w = blank_world(kDK);
  w.set_agent(5, 5, 0);
  EXPECT_EQ(ego_offset(w, 6, 5).left, 0);
  EXPECT_EQ(ego_offset(w, 6, 5).forward, 1);
  EXPECT_EQ(ego_offset(w, 5, 6).left, -1);
  EXPECT_EQ(ego_offset(w, 5, 6).forward, 0);
  // For every direction, the cell in front is (0, 1) and the cell to the left is (1, 0).
  for (int d = 0; d < 4; ++d) {
    w.set_agent(5, 5, d);
    const EgoOffset front = ego_offset(w, w.front_x(), w.front_y());
    EXPECT_EQ(front.left, 0);
    EXPECT_EQ(front.forward, 1);
    const int ld = (d + 3) % 4;
    const EgoOffset left = ego_offset(w, 5 + kDirDx[ld], 5 + kDirDy[ld]);
    EXPECT_EQ(left.left, 1) << d;
    EXPECT_EQ(left.forward, 0) << d;
  }
}

TEST(GridFeatures, HeldAndMissingRows) {
  GridWorld w = blank_world(kRG);
  put_key(w, kRG, kGreen, 6, 2);
  w.set_agent(6, 3, 3);
  w.step(kPickup);
  std::vector<uint8_t> rows;
  feature_rows(w, 20, &rows);
  EXPECT_EQ(bits(rows, 101, key_object(kRG, kGreen)), (std::set<int>{5, 11, 18}));
  EXPECT_TRUE(bits(rows, 101, key_object(kRG, kRed)).empty());  // missing: all zero
  w.place_object(floor_object(kGrey), 10, 6);
  feature_rows(w, 20, &rows);
  // Facing north at (6, 3): the tile is 4 right (L = -4) and 3 behind (Fw = -3).
  EXPECT_EQ(bits(rows, 101, floor_object(kGrey)), (std::set<int>{3, 15, 19 + 20 - 4, 20 + 60 - 3}));
}

TEST(GridSymbolic, StateRows) {
  GridWorld w = blank_world(kDK);
  put_door(w, kDK, kRed, 6, 5, true, false);
  put_door(w, kDK, kGreen, 6, 7, false, true);
  put_key(w, kDK, kBlue, 4, 5);
  w.set_agent(6, 5, 0);  // standing in the open red door
  std::vector<uint8_t> s;
  symbolic_state(w, &s);
  ASSERT_EQ(s.size(), 60u);
  const auto row = [&](int i) {
    return std::vector<uint8_t>(s.begin() + i * 5, s.begin() + i * 5 + 5);
  };
  EXPECT_EQ(row(door_object(kDK, kRed)), (std::vector<uint8_t>{0, 1, 1, 0, 0}));
  EXPECT_EQ(row(door_object(kDK, kGreen)), (std::vector<uint8_t>{1, 0, 0, 0, 0}));
  EXPECT_EQ(row(key_object(kDK, kBlue)), (std::vector<uint8_t>{0, 0, 0, 0, 0}));
  EXPECT_EQ(row(key_object(kDK, kRed)), (std::vector<uint8_t>{0, 0, 0, 0, 1}));
  w.set_agent(5, 5, 2);
  w.step(kPickup);
  symbolic_state(w, &s);
  EXPECT_EQ(row(key_object(kDK, kBlue)), (std::vector<uint8_t>{0, 0, 0, 1, 0}));
}

TEST(GridSymbolic, GoalEncodingsOnHandMadeStates) {
  const auto& d = *doorkey_domain();
  GridWorld w = locked_door_world(kRed, 6, 5, 4, 5);
  auto goal = symbolic::parse_goal(d, "Open(door_red) & !Locked(door_red)");
  ASSERT_TRUE(goal.ok());
  // Classes: door_red is entity 0, Locked predicate 0 -> class 0, Open predicate 1 -> class 1.
  const auto classes = goal->to_classes(d);
  EXPECT_EQ(classes[0], symbolic::kFalse);
  EXPECT_EQ(classes[1], symbolic::kTrue);
  int nulls = 0;
  for (uint8_t c : classes) nulls += c == symbolic::kNull;
  EXPECT_EQ(nulls, 60 - 2);
  std::vector<uint8_t> s;
  symbolic_state(w, &s);
  EXPECT_FALSE(goal->holds(s, d));
  // Fetch the key and open the door: the goal holds; Holding(key_red) no longer does.
  auto holding = symbolic::parse_goal(d, "Holding(key_red)");
  ASSERT_TRUE(holding.ok());
  w.set_agent(5, 5, 2);
  w.step(kPickup);
  symbolic_state(w, &s);
  EXPECT_TRUE(holding->holds(s, d));
  w.set_agent(5, 5, 0);
  w.step(kToggle);
  symbolic_state(w, &s);
  EXPECT_TRUE(goal->holds(s, d));
  EXPECT_FALSE(holding->holds(s, d));
  EXPECT_EQ(s[static_cast<size_t>(d.cell(key_object(kDK, kRed), kMissing))], 1);
}

TEST(GridEncoding, GridStateAndAscii) {
  GridWorld w = blank_world(kDK);
  put_door(w, kDK, kRed, 1, 5, false, true);
  put_door(w, kDK, kGreen, 9, 5, true, false);
  put_door(w, kDK, kBlue, 3, 1, false, false);
  put_key(w, kDK, kGrey, 4, 4);
  w.set_agent(5, 5, 1);
  const auto enc = grid_encoding(w);
  ASSERT_EQ(enc.size(), 11u * 11u * 3u);
  const auto at = [&](int x, int y) {
    const size_t i = (static_cast<size_t>(x) * 11 + y) * 3;
    return std::vector<int>{enc[i], enc[i + 1], enc[i + 2]};
  };
  EXPECT_EQ(at(0, 0), (std::vector<int>{2, 5, 0}));
  EXPECT_EQ(at(2, 2), (std::vector<int>{1, 0, 0}));
  EXPECT_EQ(at(1, 5), (std::vector<int>{4, 0, 2}));  // locked
  EXPECT_EQ(at(9, 5), (std::vector<int>{4, 1, 0}));  // open
  EXPECT_EQ(at(3, 1), (std::vector<int>{4, 2, 1}));  // closed
  EXPECT_EQ(at(4, 4), (std::vector<int>{5, 5, 0}));
  EXPECT_EQ(at(5, 5), (std::vector<int>{255, 1, 0}));
  const std::string ascii = render_ascii(w);
  std::vector<std::string> lines;
  for (size_t pos = 0; pos < ascii.size();) {
    const size_t nl = ascii.find('\n', pos);
    lines.push_back(ascii.substr(pos, nl - pos));
    pos = nl + 1;
  }
  ASSERT_EQ(lines.size(), 11u);
  EXPECT_EQ(lines[0], "WGWGWGWGWGWGWGWGWGWGWG");
  EXPECT_EQ(lines[1], "WG    DB            WG");
  EXPECT_EQ(lines[4], "WG      KG          WG");  // green and grey both print as G
  EXPECT_EQ(lines[5], "WGLR      VV      __WG");
}

}  // namespace
}  // namespace rpn::envs::grid
