// Batching (docs/decisions.md T-2, D-16): the DoorKey D=2 worked example of D-15
// (trace T1: levels [[open_r],[open_b]] f0; [[open_r, !locked_r]] f0; [[hold key_r]] f0) turned
// into samples, done-step exclusion, dependency masking, image layout, and worker-count
// independence.

#include "rpn/models/batch.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "rpn/base/rng.h"
#include "support/image_dataset.h"
#include "support/synthetic.h"
#include "test_util.h"

namespace rpn::models {
namespace {

// doors domain: entities door_red 0, key_red 1, door_blue 2, key_blue 3;
// predicates Locked 0, Open 1, On 2, Holding 3, Missing 4.
constexpr int kN = 4, kP = 5, kCells = kN * kP;
constexpr int kLocked = 0, kOpen = 1, kHolding = 3;
constexpr int kDoorRed = 0, kKeyRed = 1, kDoorBlue = 2;

int cell(int e, int p) { return e * kP + p; }

std::vector<int32_t> sat_row(int level, int e, int p, bool value, bool label) {
  std::vector<int32_t> r(3 + 2 * kP, 0);
  r[0] = level;
  r[1] = e;
  r[2 + p] = value ? 1 : 0;
  r[2 + kP + p] = 1;
  r.back() = label ? 1 : 0;
  return r;
}

std::vector<int32_t> dep_row(int level, int e1, int p1, bool v1, int e2, int p2, bool v2,
                             bool label) {
  std::vector<int32_t> r(4 + 4 * kP, 0);
  r[0] = level;
  r[1] = e1;
  r[2] = e2;
  r[3 + p1] = v1;
  r[3 + kP + p1] = 1;
  r[3 + 2 * kP + p2] = v2;
  r[3 + 3 * kP + p2] = 1;
  r.back() = label ? 1 : 0;
  return r;
}

// One T1 step of the worked example, plus a done step.
std::shared_ptr<const std::vector<data::Episode>> worked_example() {
  data::StepLabels lab;
  lab.num_levels = 3;
  lab.goal.assign(3 * kCells, 0);
  lab.goal_mask.assign(3 * kCells, 0);
  lab.focus.assign(3 * kCells, 0);
  auto set = [&](int level, int e, int p, bool v, bool focus) {
    lab.goal[level * kCells + cell(e, p)] = v;
    lab.goal_mask[level * kCells + cell(e, p)] = 1;
    lab.focus[level * kCells + cell(e, p)] = focus;
  };
  set(0, kDoorRed, kOpen, true, true);
  set(0, kDoorBlue, kOpen, true, false);
  set(1, kDoorRed, kOpen, true, true);
  set(1, kDoorRed, kLocked, false, true);
  set(2, kKeyRed, kHolding, true, true);
  lab.reachable = {0, 0, 1};
  for (const auto& r :
       {sat_row(0, kDoorRed, kOpen, true, false), sat_row(0, kDoorBlue, kOpen, true, false),
        sat_row(1, kDoorRed, kLocked, false, false), sat_row(1, kDoorRed, kOpen, true, false),
        sat_row(2, kKeyRed, kHolding, true, false)}) {
    lab.satisfied.insert(lab.satisfied.end(), r.begin(), r.end());
  }
  for (const auto& r : {dep_row(0, kDoorRed, kOpen, true, kDoorBlue, kOpen, true, false),
                        dep_row(0, kDoorBlue, kOpen, true, kDoorRed, kOpen, true, false),
                        dep_row(1, kDoorRed, kLocked, false, kDoorRed, kOpen, true, true),
                        dep_row(1, kDoorRed, kOpen, true, kDoorRed, kLocked, false, true)}) {
    lab.dependency.insert(lab.dependency.end(), r.begin(), r.end());
  }
  data::Episode ep;
  ep.task = "doorkey-d2";
  ep.observation_shape = {kN, 3};
  data::Step step;
  step.observation = {1, 0, 1, 0, 1, 0, 1, 1, 0, 0, 0, 1};
  step.labels = lab;
  ep.steps.push_back(step);
  data::Step done = step;
  done.observation.assign(12, 9);  // must never be sampled
  ep.steps.push_back(done);
  return std::make_shared<const std::vector<data::Episode>>(std::vector<data::Episode>{ep});
}

int64_t cls(const torch::Tensor& onehot, int64_t i, int c) {
  return onehot[i].view({kCells, 3})[c].argmax().item<int64_t>();
}

TEST(SampleSet, WorkedExampleLabelsPerLevel) {
  auto set = SampleSet::create(worked_example(), kN, kP);
  ASSERT_TRUE(set.ok()) << set.error().message;
  ASSERT_EQ(set->size(), 1);  // the done step is excluded

  std::vector<int64_t> idx(300, 0);
  Batch b = set->make_batch(idx, 42);
  ASSERT_EQ(b.size(), 300);
  EXPECT_EQ(b.states.sizes(), (std::vector<int64_t>{300, kN, 3}));
  EXPECT_FLOAT_EQ(b.states[5][2][1].item<float>(), 1.0f);  // not the done step (9s)
  EXPECT_LE(b.states.max().item<float>(), 1.0f);
  int seen[3] = {0, 0, 0};
  int sat_rows[5] = {0, 0, 0, 0, 0};
  int dep_pos = 0;
  for (int64_t i = 0; i < 300; ++i) {
    const bool level0 = cls(b.goal, i, cell(kDoorBlue, kOpen)) == 1;
    const bool level1 = cls(b.goal, i, cell(kDoorRed, kLocked)) == 0;
    const bool level2 = cls(b.goal, i, cell(kKeyRed, kHolding)) == 1;
    ASSERT_EQ(level0 + level1 + level2, 1);
    // Subgoal = the leaf block whatever the level.
    EXPECT_EQ(b.subgoal_classes[i].view({-1})[cell(kKeyRed, kHolding)].item<int64_t>(), 1);
    EXPECT_EQ((b.subgoal_classes[i] != 2).sum().item<int64_t>(), 1);
    if (level0) {
      ++seen[0];
      // focus {open_r}; open_b is Null in the focus but part of the goal.
      EXPECT_EQ(cls(b.focus, i, cell(kDoorRed, kOpen)), 1);
      EXPECT_EQ(cls(b.focus, i, cell(kDoorBlue, kOpen)), 2);
      EXPECT_EQ(b.focus_classes[i].view({-1})[cell(kDoorBlue, kOpen)].item<int64_t>(), 2);
      // preimage {open_r = T, locked_r = F}; not reachable.
      auto pre = b.preimage_classes[i].view({-1});
      EXPECT_EQ(pre[cell(kDoorRed, kOpen)].item<int64_t>(), 1);
      EXPECT_EQ(pre[cell(kDoorRed, kLocked)].item<int64_t>(), 0);
      EXPECT_EQ((pre != 2).sum().item<int64_t>(), 2);
      EXPECT_EQ(b.preimage_mask[i].item<float>(), 1.0f);
      EXPECT_EQ(b.reachable[i].item<int64_t>(), 0);
    } else if (level1) {
      ++seen[1];
      auto pre = b.preimage_classes[i].view({-1});
      EXPECT_EQ(pre[cell(kKeyRed, kHolding)].item<int64_t>(), 1);
      EXPECT_EQ((pre != 2).sum().item<int64_t>(), 1);
      EXPECT_EQ(b.preimage_mask[i].item<float>(), 1.0f);
      EXPECT_EQ(b.reachable[i].item<int64_t>(), 0);
    } else {
      ++seen[2];
      EXPECT_EQ(b.preimage_mask[i].item<float>(), 0.0f);  // no preimage at the leaf
      EXPECT_EQ(b.reachable[i].item<int64_t>(), 1);
    }
    // Satisfied: one of the 5 rows, level column dropped.
    const int64_t e = b.sat_entity[i].item<int64_t>();
    const auto sym = b.sat_symbols[i];
    if (e == kKeyRed) ++sat_rows[4];
    if (e == kDoorBlue) ++sat_rows[1];
    if (e == kDoorRed && sym[kP + kLocked].item<float>() == 1.0f) ++sat_rows[2];
    EXPECT_EQ(sym.sum().item<float>() >= 1.0f, true);
    EXPECT_EQ(b.dep_mask[i].item<float>(), 1.0f);
    dep_pos += static_cast<int>(b.dep_label[i].item<int64_t>());
    if (b.dep_label[i].item<int64_t>() == 1) {
      EXPECT_EQ(b.dep_src[i].item<int64_t>(), kDoorRed);
      EXPECT_EQ(b.dep_tgt[i].item<int64_t>(), kDoorRed);
    }
  }
  // Levels and rows are drawn uniformly: every outcome occurs (300 draws, p >= 1/5 each).
  EXPECT_GT(seen[0], 60);
  EXPECT_GT(seen[1], 60);
  EXPECT_GT(seen[2], 60);
  EXPECT_GT(sat_rows[1], 25);
  EXPECT_GT(sat_rows[2], 25);
  EXPECT_GT(sat_rows[4], 25);
  EXPECT_GT(dep_pos, 100);
  EXPECT_LT(dep_pos, 200);
}

TEST(SampleSet, NoAtomPairsMeansNoDependencyLoss) {
  testing::SyntheticSpec spec;
  spec.episodes = 3;
  auto set = SampleSet::create(testing::shared_episodes(spec), spec.num_objects, spec.predicates);
  ASSERT_TRUE(set.ok());
  EXPECT_EQ(set->size(), 3 * (spec.steps - 1));
  std::vector<int64_t> all;
  for (int64_t i = 0; i < set->size(); ++i) all.push_back(i);
  Batch b = set->make_batch(all, 3);
  for (int64_t i = 0; i < set->size(); ++i) {
    const bool has_pairs = set->store().num_dependency_rows(set->step_of(i)) > 0;
    EXPECT_EQ(b.dep_mask[i].item<float>(), has_pairs ? 1.0f : 0.0f);
  }
}

TEST(SampleSet, ImagesBecomeChannelsFirstInUnitRange) {
  testing::SyntheticSpec spec;
  spec.images = true;
  spec.pairs = true;
  spec.num_objects = 2;
  spec.episodes = 1;
  auto episodes = testing::shared_episodes(spec);
  auto set = SampleSet::create(episodes, testing::synthetic_entities(spec), spec.predicates,
                               SampleOptions{.image_states = true});
  ASSERT_TRUE(set.ok()) << set.error().message;
  std::vector<int64_t> idx = {0};
  Batch b = set->make_batch(idx, 1);
  ASSERT_EQ(b.states.sizes(), (std::vector<int64_t>{1, 2, 3, 24, 24}));
  const auto& obs = (*episodes)[0].steps[0].observation;  // (N x 24 x 24 x 3)
  // object 1, pixel (y=3, x=5), channel 2
  const size_t at = ((1 * 24 + 3) * 24 + 5) * 3 + 2;
  EXPECT_FLOAT_EQ(b.states[0][1][2][3][5].item<float>(), obs[at] / 255.0f);
  EXPECT_EQ(b.goal.sizes(), (std::vector<int64_t>{1, 6, 5, 3}));
  // The crop table holds the same values: object n of sample 0 = crops[crop_index[0][n]].
  ASSERT_EQ(b.crop_index.sizes(), (std::vector<int64_t>{1, 2}));
  for (int64_t n = 0; n < 2; ++n) {
    EXPECT_TRUE(torch::equal(b.crops[b.crop_index[0][n].item<int64_t>()], b.states[0][n]));
  }
  // By default image batches carry only the crop table.
  auto lean = SampleSet::create(episodes, testing::synthetic_entities(spec), spec.predicates);
  ASSERT_TRUE(lean.ok());
  Batch c = lean->make_batch(idx, 1);
  EXPECT_FALSE(c.states.defined());
  EXPECT_EQ(c.size(), 1);
  EXPECT_TRUE(torch::equal(c.crops, b.crops));
  EXPECT_TRUE(torch::equal(c.crop_index, b.crop_index));
  EXPECT_TRUE(torch::equal(c.goal, b.goal));
}

TEST(SampleSet, RejectsInconsistentRecords) {
  auto eps = testing::synthetic_episodes({});
  eps[1].steps[2].labels.goal.pop_back();
  auto r = SampleSet::create(std::make_shared<const std::vector<data::Episode>>(eps), 4, 5);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("episode 1 step 2"), std::string::npos) << r.error().message;
  EXPECT_FALSE(SampleSet::create(testing::shared_episodes({}), 4, 6).ok());  // wrong P
  auto shape = testing::synthetic_episodes({});
  shape[3].observation_shape = {4, 7};
  EXPECT_FALSE(
      SampleSet::create(std::make_shared<const std::vector<data::Episode>>(shape), 4, 5).ok());
}

TEST(BatchLoader, SameBatchesForAnyWorkerCount) {
  testing::SyntheticSpec spec;
  spec.episodes = 20;
  auto set = SampleSet::create(testing::shared_episodes(spec), spec.num_objects, spec.predicates);
  ASSERT_TRUE(set.ok());
  std::vector<int64_t> order;
  for (int64_t i = set->size() - 1; i >= 0; --i) order.push_back(i);
  auto run = [&](int workers) {
    BatchLoader loader(*set, order, 16, 99, workers);
    std::vector<Batch> out;
    while (auto b = loader.next()) out.push_back(std::move(*b));
    return out;
  };
  const auto ref = run(0);
  ASSERT_EQ(ref.size(), static_cast<size_t>((set->size() + 15) / 16));
  EXPECT_EQ(ref.back().size(), set->size() % 16 == 0 ? 16 : set->size() % 16);
  for (int w : {1, 2, 3}) {
    const auto got = run(w);
    ASSERT_EQ(got.size(), ref.size());
    for (size_t i = 0; i < ref.size(); ++i) {
      EXPECT_TRUE(got[i].states.equal(ref[i].states)) << w << " " << i;
      EXPECT_TRUE(got[i].focus.equal(ref[i].focus));
      EXPECT_TRUE(got[i].preimage_classes.equal(ref[i].preimage_classes));
      EXPECT_TRUE(got[i].sat_entity.equal(ref[i].sat_entity));
      EXPECT_TRUE(got[i].dep_label.equal(ref[i].dep_label));
    }
  }
  // Another seed draws other levels.
  BatchLoader other(*set, order, 16, 100, 0);
  auto first = other.next();
  EXPECT_FALSE(first->focus.equal(ref[0].focus) && first->sat_entity.equal(ref[0].sat_entity));
}

// Every tensor of two batches is equal (undefined in both or equal values).
void expect_same_batch(const Batch& a, const Batch& b, const std::string& what) {
  const std::pair<const char*, const torch::Tensor Batch::*> fields[] = {
      {"states", &Batch::states},
      {"crops", &Batch::crops},
      {"crop_index", &Batch::crop_index},
      {"goal", &Batch::goal},
      {"focus", &Batch::focus},
      {"focus_classes", &Batch::focus_classes},
      {"preimage_classes", &Batch::preimage_classes},
      {"preimage_mask", &Batch::preimage_mask},
      {"reachable", &Batch::reachable},
      {"subgoal_classes", &Batch::subgoal_classes},
      {"sat_entity", &Batch::sat_entity},
      {"sat_symbols", &Batch::sat_symbols},
      {"sat_label", &Batch::sat_label},
      {"dep_src", &Batch::dep_src},
      {"dep_tgt", &Batch::dep_tgt},
      {"dep_symbols", &Batch::dep_symbols},
      {"dep_label", &Batch::dep_label},
      {"dep_mask", &Batch::dep_mask}};
  for (const auto& [name, f] : fields) {
    const torch::Tensor& x = a.*f;
    const torch::Tensor& y = b.*f;
    ASSERT_EQ(x.defined(), y.defined()) << what << " " << name;
    if (x.defined()) EXPECT_TRUE(x.equal(y)) << what << " " << name;
  }
}

// The streamed reader (a file-backed store: cache file + pread) yields exactly the batches of the
// whole-file reader (read_dataset -> records), in the same order for the same seed, for image
// and row observations, any worker count.
TEST(SampleSet, StreamedFileGivesTheWholeFileBatches) {
  rpn::testing::TempDir tmp;
  for (bool images : {true, false}) {
    data::Dataset d = rpn::testing::toy_image_dataset(12);
    if (!images) {
      d.info.observation_shape = {d.info.num_objects, 4};
      d.observation.resize(static_cast<size_t>(d.num_steps() * d.info.num_objects * 4));
    }
    const auto path = tmp / (images ? "img.h5" : "rows.h5");
    ASSERT_TRUE(data::write_dataset(path, d).ok());
    auto whole = data::read_dataset(path);
    ASSERT_TRUE(whole.ok()) << whole.error().message;
    auto eps = std::make_shared<std::vector<data::Episode>>();
    for (int64_t e = 0; e < whole->num_episodes(); ++e) eps->push_back(whole->episode(e));
    auto a = SampleSet::create(eps, d.info.num_entities, d.info.num_predicates);
    ASSERT_TRUE(a.ok()) << a.error().message;
    data::StoreOptions o;
    o.cache_dir = tmp / "cache";
    o.memory_limit_bytes = 0;
    auto store = data::StepStore::open(path, o);
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE((*store)->file_backed());
    auto b = SampleSet::create(*store);
    ASSERT_TRUE(b.ok()) << b.error().message;
    ASSERT_EQ(a->size(), b->size());
    std::vector<int64_t> order;
    Rng rng(5);
    for (int v : rng.permutation(static_cast<int>(a->size()))) order.push_back(v);
    BatchLoader la(*a, order, 16, 77, 0);
    BatchLoader lb(*b, order, 16, 77, 2);
    int64_t n = 0;
    while (auto x = la.next()) {
      auto y = lb.next();
      ASSERT_TRUE(y.has_value());
      expect_same_batch(*x, *y, fmt::format("images {} batch {}", images, n++));
    }
    EXPECT_FALSE(lb.next().has_value());
    EXPECT_TRUE(lb.status().ok());
  }
}

// Image batches hand each distinct crop once: rows equal in bytes share one crop, also across
// episodes (object 0's crop is the same in every episode of the toy image data).
TEST(SampleSet, ImageBatchesCarryEachDistinctCropOnce) {
  const data::Dataset d = rpn::testing::toy_image_dataset(4);
  auto set = SampleSet::create(data::StepStore::from_dataset(d));
  ASSERT_TRUE(set.ok()) << set.error().message;
  std::vector<int64_t> all;
  for (int64_t i = 0; i < set->size(); ++i) all.push_back(i);
  Batch b = set->make_batch(all, 3);
  const int64_t n = d.info.num_objects, u = b.crops.size(0);
  ASSERT_EQ(b.crop_index.sizes(), (std::vector<int64_t>{set->size(), n}));
  EXPECT_LT(u, set->size() * n / 2);
  // Distinct rows, each used, in order of first appearance; object 0 -> row 0 everywhere.
  auto flat = b.crops.reshape({u, -1});
  for (int64_t x = 0; x < u; ++x) {
    for (int64_t y = x + 1; y < u; ++y) EXPECT_FALSE(flat[x].equal(flat[y])) << x << " " << y;
  }
  auto idx = b.crop_index.flatten();
  int64_t next_new = 0;
  for (int64_t k = 0; k < idx.size(0); ++k) {
    const int64_t c = idx[k].item<int64_t>();
    ASSERT_LE(c, next_new);
    if (c == next_new) ++next_new;
  }
  EXPECT_EQ(next_new, u);
  EXPECT_TRUE(b.crop_index.select(1, 0).eq(0).all().item<bool>());
  // Each sample's objects are its observation's crops.
  for (int64_t i = 0; i < set->size(); i += 7) {
    const auto obs = d.observation_of(set->step_of(i));
    for (int64_t o = 0; o < n; ++o) {
      const auto crop = b.crops[b.crop_index[i][o].item<int64_t>()];  // (3 x 4 x 4)
      EXPECT_FLOAT_EQ(crop[1][2][3].item<float>(), obs[static_cast<size_t>(((o * 4 + 2) * 4 + 3) * 3 + 1)] / 255.0f);
    }
  }
}

}  // namespace
}  // namespace rpn::models
