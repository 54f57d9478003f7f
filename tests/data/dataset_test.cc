// The HDF5 dataset format: round trip, O(1) step views, deterministic bytes, bad files, and a
// cross-check with h5py (/usr/bin/python3).

#include "rpn/data/dataset.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <functional>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/data/recorder.h"
#include "support/image_dataset.h"
#include "support/toy_env.h"
#include "test_util.h"

namespace rpn::data {
namespace {

DatasetInfo toy_info(const envs::Env& env) {
  return testing::toy_info_with_shape(
      env, {testing::ToyDoorsEnv::kObjects, testing::ToyDoorsEnv::kFeatures});
}

std::vector<Episode> toy_episodes(int n) {
  testing::ToyDoorsEnv env(3);
  std::vector<Episode> out;
  for (int i = 0; i < n; ++i) {
    out.push_back(*record_demonstration(env, derive_seed(11, "demo", static_cast<uint64_t>(i)), i));
  }
  return out;
}

Dataset toy_dataset(int n) {
  testing::ToyDoorsEnv env(3);
  Dataset d;
  d.info = toy_info(env);
  for (const Episode& e : toy_episodes(n)) d.append(e);
  return d;
}

void expect_same_episode(const Episode& a, const Episode& b) {
  EXPECT_EQ(a.task, b.task);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.rejected, b.rejected);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_EQ(a.observation_shape, b.observation_shape);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) {
    const Step& x = a.steps[i];
    const Step& y = b.steps[i];
    EXPECT_EQ(x.action, y.action);
    EXPECT_EQ(x.observation, y.observation);
    EXPECT_EQ(x.symbolic, y.symbolic);
    ASSERT_EQ(x.extras.size(), y.extras.size());
    for (size_t k = 0; k < x.extras.size(); ++k) {
      EXPECT_EQ(x.extras[k].name, y.extras[k].name);
      EXPECT_EQ(x.extras[k].shape, y.extras[k].shape);
      EXPECT_EQ(x.extras[k].data, y.extras[k].data);
    }
    EXPECT_EQ(x.labels.num_levels, y.labels.num_levels);
    EXPECT_EQ(x.labels.goal, y.labels.goal);
    EXPECT_EQ(x.labels.goal_mask, y.labels.goal_mask);
    EXPECT_EQ(x.labels.focus, y.labels.focus);
    EXPECT_EQ(x.labels.reachable, y.labels.reachable);
    EXPECT_EQ(x.labels.satisfied, y.labels.satisfied);
    EXPECT_EQ(x.labels.dependency, y.labels.dependency);
  }
}

TEST(Dataset, RoundTripAndStepViews) {
  rpn::testing::TempDir tmp;
  const auto episodes = toy_episodes(20);
  testing::ToyDoorsEnv env(3);
  Dataset d;
  d.info = toy_info(env);
  for (const Episode& e : episodes) d.append(e);
  ASSERT_EQ(d.num_episodes(), 20);

  const auto path = tmp / "toy.h5";
  ASSERT_TRUE(write_dataset(path, d).ok());
  auto r = read_dataset(path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->info, d.info);
  EXPECT_EQ(r->num_steps(), d.num_steps());
  for (int64_t e = 0; e < r->num_episodes(); ++e) {
    expect_same_episode(r->episode(e), episodes[static_cast<size_t>(e)]);
  }

  // Step views agree with the records.
  int64_t i = 0;
  for (const Episode& e : episodes) {
    for (size_t k = 0; k < e.steps.size(); ++k, ++i) {
      const Step& s = e.steps[k];
      EXPECT_EQ(r->episode_of(i), static_cast<int64_t>(&e - episodes.data()));
      EXPECT_EQ(r->is_last_step(i), k + 1 == e.steps.size());
      const auto obs = r->observation_of(i);
      EXPECT_TRUE(std::equal(obs.begin(), obs.end(), s.observation.begin()));
      ASSERT_EQ(r->num_levels(i), s.labels.num_levels);
      const int L = s.labels.num_levels;
      const auto g = r->goal_of(i, L - 1);
      EXPECT_TRUE(std::equal(g.begin(), g.end(), s.labels.goal.begin() + (L - 1) * 60));
      EXPECT_TRUE(r->reachable_of(i, L - 1));
      ASSERT_EQ(r->num_satisfied_rows(i), static_cast<int64_t>(s.labels.satisfied.size() / 13));
      const auto row = r->satisfied_row(i, r->num_satisfied_rows(i) - 1);
      EXPECT_TRUE(std::equal(row.begin(), row.end(), s.labels.satisfied.end() - 13));
      ASSERT_EQ(r->num_dependency_rows(i), static_cast<int64_t>(s.labels.dependency.size() / 24));
    }
  }
  // Trainable steps: all but each episode's last.
  const auto train = r->trainable_steps();
  EXPECT_EQ(static_cast<int64_t>(train.size()), r->num_steps() - r->num_episodes());
  for (int64_t t : train) EXPECT_FALSE(r->is_last_step(t));
}

TEST(Dataset, AppendDatasetsEqualsAppendEpisodes) {
  const auto episodes = toy_episodes(12);
  testing::ToyDoorsEnv env(3);
  Dataset all, a, b;
  all.info = a.info = b.info = toy_info(env);
  for (size_t k = 0; k < episodes.size(); ++k) {
    all.append(episodes[k]);
    (k < 5 ? a : b).append(episodes[k]);
  }
  Dataset merged;
  merged.info = toy_info(env);
  ASSERT_TRUE(merged.append(a).ok());
  ASSERT_TRUE(merged.append(b).ok());
  EXPECT_EQ(merged.episode_offset, all.episode_offset);
  EXPECT_EQ(merged.level_offset, all.level_offset);
  EXPECT_EQ(merged.satisfied_offset, all.satisfied_offset);
  EXPECT_EQ(merged.dependency_offset, all.dependency_offset);
  EXPECT_EQ(merged.goal_offset, all.goal_offset);
  EXPECT_EQ(merged.dependency, all.dependency);
  EXPECT_EQ(merged.observation, all.observation);
  ASSERT_EQ(merged.extras.size(), 1u);
  EXPECT_EQ(merged.extras[0].data, all.extras[0].data);
  // A different task does not merge.
  Dataset other;
  other.info = toy_info(env);
  other.info.task = "toy-d4";
  EXPECT_FALSE(merged.append(other).ok());
}

TEST(Dataset, DeterministicBytes) {
  rpn::testing::TempDir tmp;
  ASSERT_TRUE(write_dataset(tmp / "a.h5", toy_dataset(8)).ok());
  ASSERT_TRUE(write_dataset(tmp / "b.h5", toy_dataset(8)).ok());
  EXPECT_EQ(*sha256_file(tmp / "a.h5"), *sha256_file(tmp / "b.h5"));
}

TEST(Dataset, EmptyDependencyTableRoundTrips) {
  // D=1 unlocked instances have one atom per level: no dependency rows at all.
  rpn::testing::TempDir tmp;
  testing::ToyDoorsEnv env(1);
  Dataset d;
  d.info = toy_info(env);
  for (uint64_t s = 0; d.num_episodes() < 3 && s < 100; ++s) {
    auto ep = record_demonstration(env, s, 0);
    if (ep.ok() && env.problem().steps.size() == 2) d.append(*ep);
  }
  ASSERT_EQ(d.num_episodes(), 3);
  ASSERT_TRUE(d.dependency.empty());
  ASSERT_TRUE(write_dataset(tmp / "e.h5", d).ok());
  auto r = read_dataset(tmp / "e.h5");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->num_dependency_rows(0), 0);
}

// Determinism pin: a content hash of a small toy dataset after a write/read round trip. It
// changes when recording, labels, the toy env or rpn::Rng change; update it deliberately.
TEST(Dataset, ContentHashPin) {
  rpn::testing::TempDir tmp;
  ASSERT_TRUE(write_dataset(tmp / "pin.h5", toy_dataset(8)).ok());
  auto d = read_dataset(tmp / "pin.h5");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(content_hash(*d), "d57e9d59c6f4c016") << "steps " << d->num_steps();
}

// Bad files give one-line errors naming the file, never a crash.
TEST(Dataset, BadFiles) {
  rpn::testing::TempDir tmp;
  const auto good = tmp / "good.h5";
  ASSERT_TRUE(write_dataset(good, toy_dataset(10)).ok());
  const std::string bytes = *read_file(good);

  auto expect_error = [](const std::filesystem::path& p, const std::string& needle) {
    auto r = read_dataset(p);
    ASSERT_FALSE(r.ok()) << p;
    EXPECT_NE(r.error().message.find(p.string()), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
    if (!needle.empty()) {
      EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
    }
  };
  expect_error(tmp / "missing.h5", "no such file");

  ASSERT_TRUE(write_file_atomic(tmp / "text.h5", "hello, not hdf5\n").ok());
  expect_error(tmp / "text.h5", "not an HDF5");

  // Truncations at several points.
  for (double frac : {0.1, 0.5, 0.9, 0.99}) {
    const auto p = tmp / fmt::format("trunc{}.h5", frac);
    ASSERT_TRUE(
        write_file_atomic(p, bytes.substr(0, static_cast<size_t>(frac * bytes.size()))).ok());
    expect_error(p, "");
  }
  // Overwritten middle third.
  std::string corrupt = bytes;
  for (size_t k = corrupt.size() / 3; k < 2 * corrupt.size() / 3; ++k) corrupt[k] = '\xAB';
  ASSERT_TRUE(write_file_atomic(tmp / "corrupt.h5", corrupt).ok());
  expect_error(tmp / "corrupt.h5", "");

  // Random byte corruptions: each read either fails with a one-line error or succeeds (metadata
  // and chunks carry checksums, so almost all fail); none may crash.
  Rng rng(derive_seed(1, "corrupt", 0));
  int detected = 0;
  for (int t = 0; t < 150; ++t) {
    std::string c = bytes;
    const int n = 1 + static_cast<int>(rng.below(8));
    for (int k = 0; k < n; ++k) c[rng.below(c.size())] = static_cast<char>(rng.below(256));
    const auto p = tmp / "random.h5";
    ASSERT_TRUE(write_file_atomic(p, c).ok());
    auto r = read_dataset(p);
    if (!r.ok()) {
      ++detected;
      EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
    }
  }
  EXPECT_GT(detected, 140);

  // Wrong format version.
  Dataset v = toy_dataset(2);
  v.info.format_version = 99;
  ASSERT_TRUE(write_dataset(tmp / "v99.h5", v).ok());
  expect_error(tmp / "v99.h5", "format version 99");
  EXPECT_FALSE(read_dataset_info(tmp / "v99.h5").ok());
}

// Values outside their ranges (edited files, a writer bug) are refused on read with one line
// naming the array: a goal atom entity >= E, a goal value, mask, focus or reachable flag above 1,
// a satisfied label or dependency flag outside 0/1, a symbolic value above 1.
TEST(Dataset, OutOfRangeValuesAreRefused) {
  rpn::testing::TempDir tmp;
  int n = 0;
  auto expect_refused = [&](const std::function<void(Dataset&)>& edit, const std::string& needle) {
    Dataset d = toy_dataset(3);
    edit(d);
    const auto p = tmp / fmt::format("bad{}.h5", n++);
    ASSERT_TRUE(write_dataset(p, d).ok());
    auto r = read_dataset(p);
    ASSERT_FALSE(r.ok()) << needle;
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
  };
  expect_refused([](Dataset& d) { d.goal_atoms[0] = 9999; }, "goal atom 0 (9999");
  expect_refused([](Dataset& d) { d.goal_atoms[1] = -1; }, "goal atom 0");
  expect_refused([](Dataset& d) { d.goal_atoms[2] = 5; }, "goal atom 0");
  expect_refused([](Dataset& d) { d.goal[3] = 7; }, "goal row 0 holds the value 7");
  expect_refused([](Dataset& d) { d.goal_mask.back() = 2; }, "goal_mask row");
  expect_refused([](Dataset& d) { d.focus[0] = 9; }, "focus row 0");
  expect_refused([](Dataset& d) { d.reachable[0] = 3; }, "levels/reachable row 0");
  expect_refused([](Dataset& d) { d.symbolic[1] = 4; }, "symbolic row 0");
  expect_refused([](Dataset& d) { d.satisfied[d.info.satisfied_width() - 1] = 5; },
                 "satisfied row");
  ASSERT_FALSE(toy_dataset(3).dependency.empty());
  expect_refused([](Dataset& d) { d.dependency[d.info.dependency_width() - 1] = -2; },
                 "dependency row");
  // The unedited file reads.
  ASSERT_TRUE(write_dataset(tmp / "good.h5", toy_dataset(3)).ok());
  EXPECT_TRUE(read_dataset(tmp / "good.h5").ok());
}

TEST(Dataset, ReadableByH5py) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 with h5py is not available";
  }
  rpn::testing::TempDir tmp;
  const Dataset d = toy_dataset(6);
  ASSERT_TRUE(write_dataset(tmp / "py.h5", d).ok());
  // Expected values, checked by the script.
  const int64_t S = d.num_steps();
  const int64_t TL = d.num_levels_total();
  const int64_t R = static_cast<int64_t>(d.satisfied.size() / 13);
  const int64_t Q = static_cast<int64_t>(d.dependency.size() / 24);
  const std::string script = fmt::format(R"(
import sys, json, h5py, numpy as np
f = h5py.File(sys.argv[1], 'r')
a = f.attrs
assert a['format_version'] == 3 and a['task'].decode() == 'toy-d3', dict(a)
assert a['E'] == 12 and a['P'] == 5 and a['num_steps'] == {S}
assert list(a['observation_shape']) == [12, 8]
assert [x.decode() for x in a['action_names']] == ['left', 'right', 'pickup', 'toggle', 'done']
assert json.loads(a['generator_config'].decode())['demos'] == 20
assert f['steps/observation'].shape == ({S}, 12, 8)
assert f['steps/observation'].dtype == np.uint8
assert f['steps/symbolic'].shape == ({S}, 12, 5)
assert f['levels/goal'].shape == ({TL}, 12, 5)
assert f['levels/reachable'].shape == ({TL},)
assert f['labels/satisfied'].shape == ({R}, 13)
assert f['labels/dependency'].shape == ({Q}, 24)
assert f['episodes/step_offset'][-1] == {S} and len(f['episodes/seed']) == 6
assert f['steps/action'][{last}] == 4
lo = f['steps/level_offset'][:]
re = f['levels/reachable'][:]
assert all(re[lo[i + 1] - 1] == 1 for i in range({S}))
assert f['extras/agent_cell'].shape == ({S}, 1)
print('ok')
)",
                                         fmt::arg("S", S), fmt::arg("TL", TL), fmt::arg("R", R),
                                         fmt::arg("Q", Q), fmt::arg("last", S - 1));
  ASSERT_TRUE(write_file_atomic(tmp / "check.py", script).ok());
  const std::string cmd =
      fmt::format("/usr/bin/python3 {} {} > {} 2>&1", (tmp / "check.py").string(),
                  (tmp / "py.h5").string(), (tmp / "out.txt").string());
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << *read_file(tmp / "out.txt");
}

}  // namespace
}  // namespace rpn::data
