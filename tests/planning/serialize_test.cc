// Subgoal serialization worked examples (docs/decisions.md E-1, E-3, GR-1..GR-5).

#include "rpn/planning/serialize.h"

#include <gtest/gtest.h>

#include "rpn/symbolic/goal_text.h"
#include "support/scripted_oracle.h"

namespace rpn::planning {
namespace {

using testing::ScriptedOracle;

class SerializeTest : public ::testing::Test {
 protected:
  std::string text(const symbolic::Goal& g) { return symbolic::format_goal(*d_, g); }
  // Blocks as text, "[a & b] [c]".
  std::string blocks(const Serialization& s) {
    std::string out;
    for (const auto& b : s.blocks) {
      std::string block;
      for (int i : b) {
        block += (block.empty() ? "" : " & ") +
                 symbolic::format_atom(*d_, s.atoms[static_cast<size_t>(i)]);
      }
      out += (out.empty() ? "[" : " [") + block + "]";
    }
    return out;
  }
  symbolic::Goal g(const char* t) { return testing::goal(*d_, t); }
  // The blocks of serializing `goal` under `options` and its focus, "[a] [b] focus a".
  std::string order(const char* goal, const SerializeOptions& options) {
    auto s = serialize_subgoals(o_, g(goal), options);
    EXPECT_TRUE(s.ok()) << goal;
    return blocks(s) + " focus " + text(s.focus);
  }
  // The orders under `options` of three independent doors, then of red, green and blue once
  // `from` depends on `to`.
  std::vector<std::string> two_orders(const SerializeOptions& options, const char* from,
                                      const char* to) {
    std::vector<std::string> out = {
        order("Open(door_blue) & Open(door_yellow) & Open(door_red)", options)};
    o_.set_dep(from, to);
    out.push_back(order("Open(door_red) & Open(door_green) & Open(door_blue)", options));
    return out;
  }

  symbolic::DomainPtr d_ = rpn::testing::doors_domain({"red", "green", "blue", "yellow"});
  ScriptedOracle o_{d_};
  SerializeOptions paper_;
  SerializeOptions reference_{.mode = SerializationMode::kReference};
};

TEST_F(SerializeTest, IndependentAtomsGoLowestEntityFirst) {
  // Three independent doors: the tie-break takes the lowest (entity, predicate) cell first,
  // whatever order the goal was written in.
  auto s =
      serialize_subgoals(o_, g("Open(door_blue) & Open(door_yellow) & Open(door_red)"), paper_);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(blocks(s), "[Open(door_red)] [Open(door_blue)] [Open(door_yellow)]");
  EXPECT_EQ(s.focus_block, 0);
  EXPECT_EQ(text(s.focus), "Open(door_red)");
  // One batched satisfied call and one batched dependency call.
  EXPECT_EQ(o_.satisfied_calls, 1);
  EXPECT_EQ(o_.dependency_calls, 1);
}

TEST_F(SerializeTest, TieBreakPinnedWithADependency) {
  // red depends on blue (one-way): blue must come before red; green is free. Ready at the start:
  // green and blue; green (entity 2) < blue (entity 4), so green goes first, then blue, then red.
  o_.set_dep("Open(door_red)", "Open(door_blue)");
  EXPECT_EQ(order("Open(door_red) & Open(door_green) & Open(door_blue)", paper_),
            "[Open(door_green)] [Open(door_blue)] [Open(door_red)] focus Open(door_green)");
}

TEST_F(SerializeTest, NetworkxTieBreakGoesHighestFirst) {
  // The reference's networkx 2.8 order: independent doors go highest entity first; with
  // red -> blue, blue still precedes red, and the free green door (generation 0, like red) comes
  // between them: [red, green] then [blue], reversed.
  EXPECT_EQ(two_orders({.tie_break = TieBreak::kNetworkx}, "Open(door_red)", "Open(door_blue)"),
            (std::vector<std::string>{
                "[Open(door_yellow)] [Open(door_blue)] [Open(door_red)] focus Open(door_yellow)",
                "[Open(door_blue)] [Open(door_green)] [Open(door_red)] focus Open(door_blue)"}));
}

TEST_F(SerializeTest, HighestTieBreakTakesTheHighestReadyBlock) {
  // T-13's option: among the blocks whose dependencies are done, the one with the highest atom
  // index goes first. With blue -> red, blue waits for red: ready are red and green; green is
  // higher.
  EXPECT_EQ(two_orders({.tie_break = TieBreak::kHighest}, "Open(door_blue)", "Open(door_red)"),
            (std::vector<std::string>{
                "[Open(door_yellow)] [Open(door_blue)] [Open(door_red)] focus Open(door_yellow)",
                "[Open(door_green)] [Open(door_red)] [Open(door_blue)] focus Open(door_green)"}));
}

TEST_F(SerializeTest, ProgressTieBreakFinishesWhatWasStarted) {
  // T-15. Yellow depends on red, which is satisfied: yellow is started and goes first, ahead of
  // the lower green and blue (the default's order).
  const SerializeOptions pr{.tie_break = TieBreak::kProgress};
  o_.set_sat("Open(door_red)");
  o_.set_dep("Open(door_yellow)", "Open(door_red)");
  const char* goal = "Open(door_red) & Open(door_green) & Open(door_blue) & Open(door_yellow)";
  auto s = serialize_subgoals(o_, g(goal), pr);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(blocks(s), "[Open(door_yellow)] [Open(door_green)] [Open(door_blue)]");
  EXPECT_EQ(text(s.focus), "Open(door_yellow)");
  EXPECT_EQ(o_.dependency_calls, 1);  // one call, over all four atoms
  s = serialize_subgoals(o_, g(goal), paper_);
  EXPECT_EQ(blocks(s), "[Open(door_green)] [Open(door_blue)] [Open(door_yellow)]");
}

TEST_F(SerializeTest, ProgressTieBreakTakesTheStartedBlocksDependenciesNext) {
  // Yellow depends on the satisfied red and on blue: yellow is started but not ready, so its
  // dependency blue (active) goes before green (neither started nor needed by a started block),
  // although green is lower than blue.
  const SerializeOptions pr{.tie_break = TieBreak::kProgress};
  o_.set_sat("Open(door_red)");
  o_.set_dep("Open(door_yellow)", "Open(door_red)");
  o_.set_dep("Open(door_yellow)", "Open(door_blue)");
  auto s = serialize_subgoals(
      o_, g("Open(door_red) & Open(door_green) & Open(door_blue) & Open(door_yellow)"), pr);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(blocks(s), "[Open(door_blue)] [Open(door_yellow)] [Open(door_green)]");
  s = serialize_subgoals(
      o_, g("Open(door_red) & Open(door_green) & Open(door_blue) & Open(door_yellow)"), paper_);
  EXPECT_EQ(blocks(s), "[Open(door_green)] [Open(door_blue)] [Open(door_yellow)]");
  EXPECT_EQ(default_tie_break("kitchen"), TieBreak::kProgress);
  EXPECT_EQ(default_tie_break("doorkey"), TieBreak::kLowest);
}

TEST_F(SerializeTest, DependencyComesFirst) {
  o_.set_dep("Open(door_red)", "Holding(key_blue)");
  EXPECT_EQ(order("Open(door_red) & Holding(key_blue)", paper_),
            "[Holding(key_blue)] [Open(door_red)] focus Holding(key_blue)");
}

TEST_F(SerializeTest, MutualEdgesFormOneBlock) {
  o_.set_mutual("Open(door_red)", "!Locked(door_red)");
  EXPECT_EQ(order("Open(door_red) & !Locked(door_red) & Open(door_green)", paper_),
            "[!Locked(door_red) & Open(door_red)] [Open(door_green)] focus !Locked(door_red) & "
            "Open(door_red)");
}

TEST_F(SerializeTest, MixedSatisfiedBlockPaperKeepsTheRest) {
  // The red door block {Open, !Locked} has its !Locked member satisfied. The paper drops that
  // atom first and keeps the rest of the block: the focus is Open(door_red) alone.
  o_.set_mutual("Open(door_red)", "!Locked(door_red)");
  o_.set_sat("!Locked(door_red)");
  const auto goal = g("Open(door_red) & !Locked(door_red) & Open(door_green)");
  auto s = serialize_subgoals(o_, goal, paper_);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(blocks(s), "[Open(door_red)] [Open(door_green)]");
  EXPECT_EQ(text(s.focus), "Open(door_red)");
  // The dependency head saw only the two unsatisfied atoms.
  EXPECT_EQ(o_.last_dependency_atoms.size(), 2u);
  // The reference variant skips the whole mixed block and takes the green door.
  auto r = serialize_subgoals(o_, goal, reference_);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(blocks(r), "[!Locked(door_red) & Open(door_red)] [Open(door_green)]");
  EXPECT_EQ(r.focus_block, 1);
  EXPECT_EQ(text(r.focus), "Open(door_green)");
  EXPECT_EQ(o_.last_dependency_atoms.size(), 3u);
}

TEST_F(SerializeTest, SatisfiedDependencyIsDroppedSoTheDependentIsReady) {
  // red depends on the blue key, which is already held: the paper drops it and red is the focus.
  o_.set_dep("Open(door_red)", "Holding(key_blue)");
  o_.set_sat("Holding(key_blue)");
  auto s = serialize_subgoals(o_, g("Open(door_red) & Holding(key_blue)"), paper_);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(text(s.focus), "Open(door_red)");
  // The reference skips the satisfied block and also arrives at red.
  auto r = serialize_subgoals(o_, g("Open(door_red) & Holding(key_blue)"), reference_);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(blocks(r), "[Holding(key_blue)] [Open(door_red)]");
  EXPECT_EQ(text(r.focus), "Open(door_red)");
}

TEST_F(SerializeTest, AllSatisfiedIsAllSat) {
  o_.set_sat("Open(door_red)");
  o_.set_sat("Open(door_blue)");
  auto s = serialize_subgoals(o_, g("Open(door_red) & Open(door_blue)"), paper_);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.cause, SerializeCause::kAllSatisfied);
  EXPECT_EQ(s.focus_block, -1);
  EXPECT_TRUE(s.focus.empty());
  // No dependency query when nothing is left.
  EXPECT_EQ(o_.dependency_calls, 0);
  auto r = serialize_subgoals(o_, g("Open(door_red) & Open(door_blue)"), reference_);
  EXPECT_EQ(r.cause, SerializeCause::kAllSatisfied);
}

TEST_F(SerializeTest, CycleIsAllSatWithCauseCycle) {
  // red -> green -> blue -> red, all one-way: three singleton blocks in a cycle.
  o_.set_dep("Open(door_red)", "Open(door_green)");
  o_.set_dep("Open(door_green)", "Open(door_blue)");
  o_.set_dep("Open(door_blue)", "Open(door_red)");
  auto s = serialize_subgoals(o_, g("Open(door_red) & Open(door_green) & Open(door_blue)"), paper_);
  EXPECT_EQ(s.cause, SerializeCause::kCycle);
  EXPECT_EQ(serialize_cause_name(s.cause), "cycle");
  EXPECT_EQ(s.focus_block, -1);
  EXPECT_EQ(s.blocks.size(), 3u);  // kept (clique order) for the trace
}

TEST_F(SerializeTest, OverlappingCliquesAreACycle) {
  // red <-> green and green <-> blue but not red <-> blue: maximal cliques {red, green} and
  // {green, blue} overlap in green, which always makes a 2-cycle in the block graph (GR-4).
  o_.set_mutual("Open(door_red)", "Open(door_green)");
  o_.set_mutual("Open(door_green)", "Open(door_blue)");
  auto s = serialize_subgoals(o_, g("Open(door_red) & Open(door_green) & Open(door_blue)"), paper_);
  EXPECT_EQ(s.cause, SerializeCause::kCycle);
  EXPECT_EQ(blocks(s), "[Open(door_red) & Open(door_green)] [Open(door_green) & Open(door_blue)]");
  // If green is satisfied (and dropped) the remaining two are independent: no cycle any more.
  o_.set_sat("Open(door_green)");
  auto t = serialize_subgoals(o_, g("Open(door_red) & Open(door_green) & Open(door_blue)"), paper_);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(blocks(t), "[Open(door_red)] [Open(door_blue)]");
}

TEST_F(SerializeTest, ThresholdIsStrict) {
  // p = 0.5 exactly is "not satisfied" (argmax ties go to class 0, E-4).
  SerializeOptions o = paper_;
  o.satisfied_threshold = 0.9f;  // the scripted oracle answers 0.9 for satisfied atoms
  o_.set_sat("Open(door_red)");
  auto s = serialize_subgoals(o_, g("Open(door_red) & Open(door_blue)"), o);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(text(s.focus), "Open(door_red)");
}

TEST(SerializeOptionsTest, Validate) {
  EXPECT_TRUE(SerializeOptions{}.validate().ok());
  EXPECT_FALSE(SerializeOptions{.satisfied_threshold = 1.0f}.validate().ok());
  EXPECT_FALSE(SerializeOptions{.dependency_threshold = 0.0f}.validate().ok());
}

}  // namespace
}  // namespace rpn::planning
