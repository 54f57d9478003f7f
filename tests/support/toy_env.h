#pragma once
// A small but complete Env for the data and envs tests: "toy doors", a 1-D corridor version of
// DoorKey. It uses the DoorKey domain (12 objects, doorkey_domain()) and the grid's DoorKey
// problem draw (D target doors of distinct colours, each locked with p 1/2; distractors locked
// p 1/2, else open p 1/2), on a corridor of kCells cells where every object sits on its own cell.
//
// Actions: 0 left, 1 right, 2 pickup, 3 toggle, 4 done. The controller walks to the object's cell
// (one action per cell) and picks it up (Holding) or toggles it (Open, optionally with !Locked).
// Toggling a locked door while holding its key unlocks and opens it and consumes the key
// ("missing"). With probability kBlockedP a key of a locked target door lies behind a wall: the
// Holding macro then fails with a controller failure, so the instance is unsolvable.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "rpn/base/check.h"
#include "rpn/base/rng.h"
#include "rpn/envs/env.h"
#include "support/domains.h"

namespace rpn::testing {

class ToyDoorsEnv : public envs::Env {
 public:
  static constexpr int kCells = 16;
  static constexpr int kObjects = 12;
  static constexpr int kFeatures = 8;  // type door/key, locked, open, held, missing, dx sign -,0,+
  static constexpr double kBlockedP = 0.1;

  explicit ToyDoorsEnv(int num_doors) : num_doors_(num_doors), domain_(doorkey_domain()) {
    info_.name = fmt::format("toy-d{}", num_doors);
    info_.domain = "doorkey";
    info_.description = "toy corridor DoorKey for tests";
    actions_ = {"left", "right", "pickup", "toggle", "done"};
  }

  const envs::TaskInfo& task() const override { return info_; }
  const symbolic::DomainPtr& domain() const override { return domain_; }

  // When set and returning true, reset() produces an invalid problem (no steps), which fails the
  // expert with a plan error: used to interrupt a generation run mid-way.
  std::function<bool()> sabotage;

  const envs::Problem& reset(uint64_t seed) override {
    Rng rng(seed);
    problem_ = {};
    if (sabotage && sabotage()) return problem_;
    // Task draw: D distinct colours in random order, each locked with p 1/2.
    std::vector<int> colours = rng.permutation(6);
    colours.resize(static_cast<size_t>(num_doors_));
    std::array<bool, 6> is_task{};
    std::array<bool, 6> locked{}, open{};
    for (int c : colours) {
      is_task[static_cast<size_t>(c)] = true;
      locked[static_cast<size_t>(c)] = rng.bernoulli(0.5);
    }
    for (int c = 0; c < 6; ++c) {
      if (is_task[static_cast<size_t>(c)]) continue;
      locked[static_cast<size_t>(c)] = rng.bernoulli(0.5);
      open[static_cast<size_t>(c)] = !locked[static_cast<size_t>(c)] && rng.bernoulli(0.5);
    }
    for (int c : colours) {
      const symbolic::Atom open_atom{door(c), kOpen, true};
      const symbolic::Atom unlocked{door(c), kLocked, false};
      if (locked[static_cast<size_t>(c)]) {
        problem_.steps.push_back({symbolic::Atom{key(c), kHolding, true}});
        problem_.steps.push_back({open_atom, unlocked});
        problem_.dependencies.push_back({open_atom, unlocked});
        problem_.dependencies.push_back({unlocked, open_atom});
      } else {
        problem_.steps.push_back({open_atom});
      }
      problem_.goal.push_back(open_atom);
    }
    problem_.steps.push_back(problem_.goal);
    // Layout: every object on its own corridor cell, the agent on a random cell.
    std::vector<int> cells = rng.permutation(kCells);
    for (int o = 0; o < kObjects; ++o) pos_[static_cast<size_t>(o)] = cells[static_cast<size_t>(o)];
    agent_ = static_cast<int>(rng.below(kCells));
    for (int c = 0; c < 6; ++c) {
      locked_[static_cast<size_t>(c)] = locked[static_cast<size_t>(c)];
      open_[static_cast<size_t>(c)] = open[static_cast<size_t>(c)];
    }
    held_ = -1;
    missing_.fill(false);
    blocked_.fill(false);
    for (int c : colours) {
      if (locked[static_cast<size_t>(c)] && rng.bernoulli(kBlockedP)) {
        blocked_[static_cast<size_t>(key(c))] = true;
      }
    }
    return problem_;
  }
  const envs::Problem& problem() const override { return problem_; }

  symbolic::SymbolicState symbolic_state() const override {
    symbolic::SymbolicState s(static_cast<size_t>(domain_->num_cells()), 0);
    for (int o = 0; o < kObjects; ++o) {
      auto cell = [&](int p) -> uint8_t& { return s[static_cast<size_t>(domain_->cell(o, p))]; };
      if (missing_[static_cast<size_t>(o)]) {
        cell(kMissing) = 1;
        continue;
      }
      if (is_door(o)) {
        cell(kLocked) = locked_[static_cast<size_t>(o / 2)] ? 1 : 0;
        cell(kOpen) = open_[static_cast<size_t>(o / 2)] ? 1 : 0;
      }
      cell(kOn) = held_ != o && pos_[static_cast<size_t>(o)] == agent_ ? 1 : 0;
      cell(kHolding) = held_ == o ? 1 : 0;
    }
    return s;
  }

  envs::Observation observe() const override {
    envs::Observation obs;
    obs.shape = {kObjects, kFeatures};
    obs.data.assign(kObjects * kFeatures, 0);
    for (int o = 0; o < kObjects; ++o) {
      uint8_t* row = &obs.data[static_cast<size_t>(o * kFeatures)];
      if (missing_[static_cast<size_t>(o)]) continue;  // all-zero row, as in the grid
      row[is_door(o) ? 0 : 1] = 1;
      if (is_door(o)) {
        row[2] = locked_[static_cast<size_t>(o / 2)] ? 1 : 0;
        row[3] = open_[static_cast<size_t>(o / 2)] ? 1 : 0;
      }
      row[4] = held_ == o ? 1 : 0;
      if (held_ != o) {
        const int d = pos_[static_cast<size_t>(o)] - agent_;
        row[d < 0 ? 5 : (d == 0 ? 6 : 7)] = 1;
      }
    }
    return obs;
  }

  std::vector<envs::NamedArray> extras() const override {
    envs::NamedArray a;
    a.name = "agent_cell";
    a.shape = {1};
    a.data = {static_cast<float>(agent_)};
    return {a};
  }

  envs::MacroOutcome execute(const symbolic::Goal& subgoal,
                             const envs::BeforeActionHook& before_action) override {
    envs::MacroOutcome out;
    const auto& atoms = subgoal.atoms();
    // Holding(key) alone, or Open(door) optionally with !Locked(same door).
    int target = -1;
    bool pick = false;
    if (atoms.size() == 1 && atoms[0].predicate == kHolding && atoms[0].value &&
        !is_door(atoms[0].entity)) {
      target = atoms[0].entity;
      pick = true;
    } else {
      for (const auto& a : atoms) {
        if (a.predicate == kOpen && a.value && is_door(a.entity)) target = a.entity;
      }
      for (const auto& a : atoms) {
        const bool ok = (a.predicate == kOpen && a.value && a.entity == target) ||
                        (a.predicate == kLocked && !a.value && a.entity == target);
        if (!ok) target = -1;
      }
    }
    if (target < 0 || missing_[static_cast<size_t>(target)] || (pick && held_ >= 0)) {
      out.status = envs::MacroStatus::kBadGoal;
      out.detail = "unsupported subgoal";
      return out;
    }
    if (blocked_[static_cast<size_t>(target)]) {
      out.status = envs::MacroStatus::kControllerFailure;
      out.detail = fmt::format("{} is behind a wall", domain_->object(target).name);
      return out;
    }
    // Plan: walk, then pickup or toggle; executed open loop.
    std::vector<int> plan;
    const int goal_cell = pos_[static_cast<size_t>(target)];
    for (int x = agent_; x != goal_cell; x += goal_cell > x ? 1 : -1)
      plan.push_back(goal_cell > x ? 1 : 0);
    plan.push_back(pick ? 2 : 3);
    for (int a : plan) {
      if (before_action) before_action(a);
      step(a);
      ++out.primitive_actions;
    }
    return out;
  }

  std::span<const std::string> action_names() const override { return actions_; }
  int done_action() const override { return 4; }

  std::string render_text() const override {
    std::string s(kCells, '.');
    for (int o = 0; o < kObjects; ++o) {
      if (held_ != o && !missing_[static_cast<size_t>(o)]) {
        s[static_cast<size_t>(pos_[static_cast<size_t>(o)])] = is_door(o) ? 'D' : 'K';
      }
    }
    s[static_cast<size_t>(agent_)] = '@';
    return s;
  }
  Image render_image() const override { return Image(kCells, 1); }

 private:
  static constexpr int kLocked = 0, kOpen = 1, kOn = 2, kHolding = 3, kMissing = 4;
  static int door(int c) { return 2 * c; }
  static int key(int c) { return 2 * c + 1; }
  static bool is_door(int o) { return o % 2 == 0; }

  void step(int a) {
    if (a == 0) agent_ = std::max(0, agent_ - 1);
    if (a == 1) agent_ = std::min(kCells - 1, agent_ + 1);
    if (a == 2 && held_ < 0) {
      for (int o = 1; o < kObjects; o += 2) {
        if (!missing_[static_cast<size_t>(o)] && pos_[static_cast<size_t>(o)] == agent_) held_ = o;
      }
    }
    if (a == 3) {
      for (int o = 0; o < kObjects; o += 2) {
        if (pos_[static_cast<size_t>(o)] != agent_) continue;
        const size_t c = static_cast<size_t>(o / 2);
        if (locked_[c]) {
          if (held_ == key(o / 2)) {
            locked_[c] = false;
            open_[c] = true;
            missing_[static_cast<size_t>(held_)] = true;
            held_ = -1;
          }
        } else {
          open_[c] = !open_[c];
        }
      }
    }
  }

  int num_doors_;
  symbolic::DomainPtr domain_;
  envs::TaskInfo info_;
  std::vector<std::string> actions_;
  envs::Problem problem_;
  std::array<int, kObjects> pos_{};
  std::array<bool, 6> locked_{}, open_{};
  std::array<bool, kObjects> missing_{}, blocked_{};
  int held_ = -1;
  int agent_ = 0;
};

}  // namespace rpn::testing
