// Step semantics of the grid world (docs/decisions.md G-13).

#include "rpn/envs/grid/world.h"

#include <gtest/gtest.h>

#include "envs/grid/grid_test_util.h"

namespace rpn::envs::grid {
namespace {

using namespace testing;  // NOLINT
constexpr Layout kDK = Layout::kDoorKey;

TEST(GridWorld, TurnsAndForward) {
  GridWorld w = blank_world(kDK);
  w.set_agent(5, 5, 0);
  w.step(kRight);
  EXPECT_EQ(w.agent_dir(), 1);
  w.step(kLeft);
  w.step(kLeft);
  EXPECT_EQ(w.agent_dir(), 3);
  EXPECT_FALSE(w.step(kForward).stuck);
  EXPECT_EQ(w.agent_y(), 4);
  EXPECT_EQ(w.step_count(), 4);
  // Into the border wall: stuck, no move.
  w.set_agent(1, 1, 3);
  EXPECT_TRUE(w.step(kForward).stuck);
  EXPECT_EQ(w.agent_y(), 1);
}

TEST(GridWorld, KeysAndClosedDoorsBlockOpenDoorsDoNot) {
  GridWorld w = blank_world(kDK);
  put_key(w, kDK, kRed, 6, 5);
  w.set_agent(5, 5, 0);
  EXPECT_TRUE(w.step(kForward).stuck);  // a key is an obstacle
  put_door(w, kDK, kBlue, 5, 6, /*open=*/false, /*locked=*/false);
  w.set_agent(5, 5, 1);
  EXPECT_TRUE(w.step(kForward).stuck);
  EXPECT_FALSE(w.step(kToggle).stuck);  // opens
  EXPECT_TRUE(w.object(door_object(kDK, kBlue)).is_open);
  EXPECT_FALSE(w.step(kForward).stuck);  // stand in the open door
  EXPECT_EQ(w.agent_y(), 6);
}

TEST(GridWorld, PickupRules) {
  GridWorld w = blank_world(kDK);
  put_key(w, kDK, kRed, 6, 5);
  put_key(w, kDK, kBlue, 5, 6);
  w.set_agent(5, 5, 0);
  EXPECT_FALSE(w.step(kPickup).stuck);
  EXPECT_EQ(w.carrying(), key_object(kDK, kRed));
  EXPECT_TRUE(w.object(key_object(kDK, kRed)).carried);
  EXPECT_EQ(w.object(key_object(kDK, kRed)).x, -1);
  EXPECT_TRUE(w.is_empty(6, 5));
  // A full hand: nothing happens and NOT stuck.
  w.set_agent(5, 5, 1);
  EXPECT_FALSE(w.step(kPickup).stuck);
  EXPECT_EQ(w.carrying(), key_object(kDK, kRed));
  EXPECT_EQ(w.object_at(5, 6), key_object(kDK, kBlue));
  // Nothing pickable in front: stuck.
  w.set_agent(5, 5, 2);
  EXPECT_TRUE(w.step(kPickup).stuck);
}

TEST(GridWorld, DropRules) {
  GridWorld w = blank_world(kDK);
  put_key(w, kDK, kRed, 6, 5);
  w.set_agent(5, 5, 0);
  EXPECT_TRUE(w.step(kDrop).stuck);  // nothing carried... and the cell is occupied
  w.step(kPickup);
  w.set_agent(5, 5, 1);
  EXPECT_FALSE(w.step(kDrop).stuck);
  EXPECT_EQ(w.object_at(5, 6), key_object(kDK, kRed));
  EXPECT_EQ(w.carrying(), -1);
}

TEST(GridWorld, ToggleLockedDoorNeedsTheSameColourKeyWhichIsDeleted) {
  GridWorld w = blank_world(kDK);
  put_door(w, kDK, kRed, 6, 5, false, true);
  put_key(w, kDK, kBlue, 5, 6);
  put_key(w, kDK, kRed, 4, 5);
  w.set_agent(5, 5, 0);
  // No key: nothing.
  EXPECT_FALSE(w.step(kToggle).stuck);
  EXPECT_TRUE(w.object(door_object(kDK, kRed)).is_locked);
  // Wrong key: nothing.
  w.set_agent(5, 5, 1);
  w.step(kPickup);
  w.set_agent(5, 5, 0);
  w.step(kToggle);
  EXPECT_TRUE(w.object(door_object(kDK, kRed)).is_locked);
  EXPECT_FALSE(w.object(door_object(kDK, kRed)).is_open);
  EXPECT_EQ(w.carrying(), key_object(kDK, kBlue));
  // Right key: unlocked AND open in one step; the key is gone from grid and hand.
  w.set_agent(5, 5, 1);
  w.step(kDrop);
  w.set_agent(5, 5, 2);
  w.step(kPickup);
  ASSERT_EQ(w.carrying(), key_object(kDK, kRed));
  w.set_agent(5, 5, 0);
  w.step(kToggle);
  const GridObject& door = w.object(door_object(kDK, kRed));
  EXPECT_FALSE(door.is_locked);
  EXPECT_TRUE(door.is_open);
  EXPECT_EQ(w.carrying(), -1);
  EXPECT_TRUE(w.object(key_object(kDK, kRed)).missing);
  EXPECT_FALSE(w.object(key_object(kDK, kRed)).carried);
  // An unlocked door flips open <-> closed, whatever is held.
  w.step(kToggle);
  EXPECT_FALSE(door.is_open);
  EXPECT_FALSE(door.is_locked);
  w.step(kToggle);
  EXPECT_TRUE(door.is_open);
}

TEST(GridWorld, ToggleWallKeyOrNothing) {
  GridWorld w = blank_world(kDK);
  put_key(w, kDK, kRed, 2, 1);
  w.set_agent(1, 1, 3);
  EXPECT_FALSE(w.step(kToggle).stuck);  // wall: nothing, not stuck
  w.set_agent(1, 1, 0);
  EXPECT_FALSE(w.step(kToggle).stuck);  // key: nothing, not stuck
  w.set_agent(1, 1, 1);
  EXPECT_TRUE(w.step(kToggle).stuck);  // empty cell: stuck
  EXPECT_FALSE(w.step(kDone).stuck);
  EXPECT_EQ(w.step_count(), 4);
}

}  // namespace
}  // namespace rpn::envs::grid
