// serialize_trace (docs/decisions.md D-16) and the expert recorder on the toy env.

#include "rpn/data/labels.h"

#include <gtest/gtest.h>

#include "rpn/data/recorder.h"
#include "support/domains.h"
#include "support/toy_env.h"

namespace rpn::data {
namespace {

using symbolic::Atom;
using testing::atoms;

constexpr int P = 5;
constexpr int kSatW = 3 + 2 * P;  // 13
constexpr int kDepW = 4 + 4 * P;  // 24

// A D=2 example of the reference tracer (D-15): grey unlocked then blue locked.
std::vector<symbolic::ExtendedTrace> grey_blue_traces(const symbolic::Domain& d) {
  const std::vector<std::vector<Atom>> steps = {atoms(d, "Open(door_grey)"),
                                                atoms(d, "Holding(key_blue)"),
                                                atoms(d, "Open(door_blue) & !Locked(door_blue)"),
                                                atoms(d, "Open(door_grey) & Open(door_blue)")};
  return *symbolic::parse_plan(steps);
}

std::vector<std::pair<Atom, Atom>> blue_deps(const symbolic::Domain& d) {
  const Atom open_b = atoms(d, "Open(door_blue)")[0];
  const Atom unl_b = atoms(d, "!Locked(door_blue)")[0];
  return {{open_b, unl_b}, {unl_b, open_b}};
}

int rows(const std::vector<int32_t>& v, int width) { return static_cast<int>(v.size()) / width; }

// The grey-blue example on the DoorKey domain: its traces, blue's dependencies and an all-zero
// state.
class SerializeGreyBlue : public ::testing::Test {
 protected:
  symbolic::DomainPtr d_ = testing::doorkey_domain();
  std::vector<symbolic::ExtendedTrace> traces_ = grey_blue_traces(*d_);
  std::vector<std::pair<Atom, Atom>> deps_ = blue_deps(*d_);
  symbolic::SymbolicState state_ = symbolic::SymbolicState(static_cast<size_t>(d_->num_cells()));
};

TEST_F(SerializeGreyBlue, FirstTrace) {
  // Trace 0: L=1, level 0 = [Open(grey)] [Open(blue)] focus grey.
  const StepLabels l = serialize_trace(*d_, traces_[0], deps_, state_);
  ASSERT_EQ(l.num_levels, 1);
  EXPECT_EQ(l.reachable, std::vector<uint8_t>({1}));
  const int grey = 10, blue = 4;
  EXPECT_EQ(l.goal[static_cast<size_t>(d_->cell(grey, 1))], 1);
  EXPECT_EQ(l.goal_mask[static_cast<size_t>(d_->cell(blue, 1))], 1);
  EXPECT_EQ(l.focus[static_cast<size_t>(d_->cell(grey, 1))], 1);
  EXPECT_EQ(l.focus[static_cast<size_t>(d_->cell(blue, 1))], 0);
  int mask_cells = 0;
  for (uint8_t m : l.goal_mask) mask_cells += m;
  EXPECT_EQ(mask_cells, 2);
  // Satisfied rows: [0, grey, v(Open)=1, m(Open)=1, label 0], then blue.
  ASSERT_EQ(rows(l.satisfied, kSatW), 2);
  const std::vector<int32_t> row0(l.satisfied.begin(), l.satisfied.begin() + kSatW);
  EXPECT_EQ(row0, std::vector<int32_t>({0, grey, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0}));
  EXPECT_EQ(l.satisfied[kSatW + 1], blue);
  // Dependency rows: the two Open atoms are in different groups: 0 both ways.
  ASSERT_EQ(rows(l.dependency, kDepW), 2);
  EXPECT_EQ(l.dependency[kDepW - 1], 0);
  EXPECT_EQ(l.dependency[2 * kDepW - 1], 0);
  const std::vector<int32_t> dep0(l.dependency.begin(), l.dependency.begin() + kDepW);
  EXPECT_EQ(dep0, std::vector<int32_t>({0, grey, blue, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0,  // g1
                                        0, 1,    0,    0, 0, 0, 1, 0, 0, 0,           // g2
                                        0}));

  // rec_success: the grey door open in the state makes the leaf atom's label 1, not blue's.
  state_[static_cast<size_t>(d_->cell(grey, 1))] = 1;
  state_[static_cast<size_t>(d_->cell(blue, 1))] = 1;
  const StepLabels done = serialize_trace(*d_, traces_[0], deps_, state_);
  EXPECT_EQ(done.satisfied[kSatW - 1], 1);
  EXPECT_EQ(done.satisfied[2 * kSatW - 1], 0);
}

TEST_F(SerializeGreyBlue, KeyTrace) {
  // Trace 1: L=3; top grey flagged; {!L(blue), O(blue)} focused at L1; H(key_blue) leaf.
  const StepLabels l = serialize_trace(*d_, traces_[1], deps_, state_);
  ASSERT_EQ(l.num_levels, 3);
  EXPECT_EQ(l.reachable, std::vector<uint8_t>({0, 0, 1}));
  ASSERT_EQ(rows(l.satisfied, kSatW), 2 + 2 + 1);
  // Level 0: grey flagged satisfied (tracer flag), blue not.
  EXPECT_EQ(l.satisfied[kSatW - 1], 1);
  EXPECT_EQ(l.satisfied[2 * kSatW - 1], 0);
  for (int r = 2; r < 5; ++r) EXPECT_EQ(l.satisfied[static_cast<size_t>((r + 1) * kSatW - 1)], 0);
  // Level 1: !Locked(blue) is stored with value 0 and mask at Locked.
  EXPECT_EQ(l.satisfied[2 * kSatW + 0], 1);
  EXPECT_EQ(l.satisfied[2 * kSatW + 2 + 0], 0);
  EXPECT_EQ(l.satisfied[2 * kSatW + 2 + P + 0], 1);
  // Dependencies: level 0 two cross-group zeros, level 1 the pair 1 both ways; level 2 none.
  ASSERT_EQ(rows(l.dependency, kDepW), 4);
  std::vector<std::pair<int, int>> level_label;
  for (int r = 0; r < 4; ++r) {
    level_label.emplace_back(l.dependency[static_cast<size_t>(r * kDepW)],
                             l.dependency[static_cast<size_t>((r + 1) * kDepW - 1)]);
  }
  EXPECT_EQ(level_label, (std::vector<std::pair<int, int>>{{0, 0}, {0, 0}, {1, 1}, {1, 1}}));
  // Goal level 1 = its whole level, focus = the pair, goal level 2 = Holding.
  const size_t cells = static_cast<size_t>(d_->num_cells());
  EXPECT_EQ(l.goal_mask[cells + static_cast<size_t>(d_->cell(4, 0))], 1);
  EXPECT_EQ(l.goal[cells + static_cast<size_t>(d_->cell(4, 0))], 0);
  EXPECT_EQ(l.focus[cells + static_cast<size_t>(d_->cell(4, 1))], 1);
  EXPECT_EQ(l.goal[2 * cells + static_cast<size_t>(d_->cell(5, 3))], 1);
}

TEST_F(SerializeGreyBlue, ExternalDependencyForcesCrossGroupLabel) {
  const Atom open_g = atoms(*d_, "Open(door_grey)")[0];
  const Atom open_b = atoms(*d_, "Open(door_blue)")[0];
  const std::vector<std::pair<Atom, Atom>> deps = {{open_b, open_g}};  // blue depends on grey
  const StepLabels l = serialize_trace(*d_, traces_[0], deps, state_);
  ASSERT_EQ(rows(l.dependency, kDepW), 2);
  EXPECT_EQ(l.dependency[kDepW - 1], 0);      // (grey, blue)
  EXPECT_EQ(l.dependency[2 * kDepW - 1], 1);  // (blue, grey)
}

TEST(SerializeTrace, NoDummyDependencyRow) {
  // k-d: every level of [O], [{O,!L}], [H] ... the leaf trace [O] alone has one atom: Q = 0.
  auto d = testing::doorkey_domain();
  const std::vector<std::vector<Atom>> steps = {atoms(*d, "Open(door_red)"),
                                                atoms(*d, "Open(door_red)")};
  const auto traces = *symbolic::parse_plan(steps);
  ASSERT_EQ(traces.size(), 1u);
  symbolic::SymbolicState state(static_cast<size_t>(d->num_cells()), 0);
  const StepLabels l = serialize_trace(*d, traces[0], {}, state);
  EXPECT_TRUE(l.dependency.empty());
  EXPECT_EQ(rows(l.satisfied, kSatW), 1);
}

// K-22's worked example: its first extended trace, on the 18-object kitchen: shapes
// goal (4 x 342 x 5), satisfied (14 x 13), dependency (64 x 24).
TEST(SerializeTrace, KitchenFirstTraceShapes) {
  std::vector<symbolic::ObjectDef> objects;
  for (const char* o :
       {"table", "cabbage", "tomato", "pumpkin", "i3", "i4", "i5", "plate_0", "plate_1", "plate_2",
        "stove", "sink", "pot", "pan", "serving1", "serving2", "serving3", "tray"}) {
    objects.push_back({o, "thing"});
  }
  auto d = testing::make_domain({.name = "kitchen18",
                                 .types = {"thing"},
                                 .objects = objects,
                                 .predicates = testing::kitchen_predicates()});
  ASSERT_EQ(d->num_entities(), 342);
  auto group = [&](const std::string& text) { return atoms(*d, text); };
  symbolic::ExtendedTrace t;
  symbolic::TraceLevel l0;
  for (const char* g : {"Cooked(cabbage)", "On(plate_2, serving1)", "On(cabbage, plate_2)",
                        "Cooked(tomato)", "On(plate_0, serving2)", "On(tomato, plate_0)",
                        "Cooked(pumpkin)", "On(pumpkin, plate_0)"}) {
    l0.groups.push_back(group(g));
  }
  l0.satisfied.assign(8, 0);
  symbolic::TraceLevel l1{
      {group("Cleaned(cabbage)"), group("Cooked(cabbage) & Activated(stove)")}, 0, {0, 0}};
  symbolic::TraceLevel l2{{group("Cleaned(cabbage) & Activated(sink)")}, 0, {0}};
  symbolic::TraceLevel l3{{group("On(cabbage, sink)")}, 0, {0}};
  t.levels = {l0, l1, l2, l3};
  symbolic::SymbolicState state(static_cast<size_t>(d->num_cells()), 0);
  const StepLabels l = serialize_trace(*d, t, {}, state);
  EXPECT_EQ(l.goal.size(), 4u * 342 * 5);
  EXPECT_EQ(rows(l.satisfied, kSatW), 14);
  EXPECT_EQ(rows(l.dependency, kDepW), 64);
  EXPECT_EQ(l.reachable, std::vector<uint8_t>({0, 0, 0, 1}));
  // The pair entity (cabbage, sink) sits at row N + i*N + j.
  EXPECT_EQ(l.satisfied[static_cast<size_t>(13 * kSatW + 1)], 18 + 1 * 18 + 11);
}

TEST(Recorder, ToyEpisodeStructure) {
  testing::ToyDoorsEnv env(2);
  int checked = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    auto ep = record_demonstration(env, seed, static_cast<int>(seed));
    ASSERT_TRUE(ep.ok()) << ep.error().message;
    const Episode& e = *ep;
    EXPECT_EQ(e.index, static_cast<int>(seed));
    EXPECT_EQ(e.seed, envs::attempt_seed(seed, e.rejected));
    EXPECT_EQ(e.observation_shape, (std::vector<int64_t>{12, 8}));
    ASSERT_GE(e.steps.size(), 2u);
    // The last step is `done` with the last trace's labels: L = 1, every atom satisfied.
    const Step& last = e.steps.back();
    EXPECT_EQ(last.action, env.done_action());
    EXPECT_EQ(last.labels.num_levels, 1);
    for (size_t r = 0; r < last.labels.satisfied.size() / kSatW; ++r) {
      EXPECT_EQ(last.labels.satisfied[(r + 1) * kSatW - 1], 1);
    }
    for (size_t i = 0; i + 1 < e.steps.size(); ++i) {
      const Step& s = e.steps[i];
      EXPECT_NE(s.action, env.done_action());
      EXPECT_EQ(s.observation.size(), 96u);
      EXPECT_EQ(s.symbolic.size(), 60u);
      ASSERT_EQ(s.extras.size(), 1u);
      EXPECT_EQ(s.labels.reachable.back(), 1);
      EXPECT_EQ(s.labels.goal.size(), static_cast<size_t>(s.labels.num_levels) * 60);
    }
    // Replaying the actions from the accepted seed reproduces the episode's states.
    env.reset(e.seed);
    auto replay = record_expert(env);
    ASSERT_TRUE(replay.expert.ok());
    ASSERT_EQ(replay.episode.steps.size(), e.steps.size());
    for (size_t i = 0; i < e.steps.size(); ++i) {
      EXPECT_EQ(replay.episode.steps[i].symbolic, e.steps[i].symbolic);
      EXPECT_EQ(replay.episode.steps[i].labels.satisfied, e.steps[i].labels.satisfied);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 50);
}

TEST(Recorder, LockedDoorLevelsAndSatisfiedFlags) {
  // A D=1 toy instance with a locked door: key fetch steps have L=3, door steps L=2.
  testing::ToyDoorsEnv env(1);
  for (uint64_t seed = 0; seed < 100; ++seed) {
    auto ep = record_demonstration(env, seed, 0);
    ASSERT_TRUE(ep.ok());
    if (env.problem().steps.size() != 3) continue;  // unlocked door
    std::vector<int> levels;
    for (const Step& s : ep->steps) levels.push_back(s.labels.num_levels);
    // L=3 while walking to the key and picking it up, L=2 to the door and toggling, then done.
    const size_t n = levels.size();
    EXPECT_EQ(levels.back(), 1);
    EXPECT_EQ(levels.front(), 3);
    EXPECT_EQ(levels[n - 2], 2);
    // Monotone: 3...3 2...2 1.
    for (size_t i = 1; i < n; ++i) EXPECT_LE(levels[i], levels[i - 1]);
    // The pickup is the last L=3 step; the toggle the last L=2 step.
    size_t last3 = 0;
    while (levels[last3 + 1] == 3) ++last3;
    EXPECT_EQ(ep->steps[last3].action, 2);
    EXPECT_EQ(ep->steps[n - 2].action, 3);
    // Dependency rows at the door steps: the {Open, !Locked} pair, 1 both ways.
    const auto& dep = ep->steps[n - 2].labels.dependency;
    ASSERT_EQ(dep.size(), 2u * kDepW);
    EXPECT_EQ(dep[kDepW - 1], 1);
    EXPECT_EQ(dep[2 * kDepW - 1], 1);
    return;
  }
  FAIL() << "no locked instance";
}

}  // namespace
}  // namespace rpn::data
