// The crop table (docs/decisions.md TF-1): PlannerNet encoding each distinct crop once gives the
// same losses and the same gradients as encoding the expanded states, for every kind and head.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstring>

#include "rpn/base/check.h"
#include "rpn/models/batch.h"
#include "rpn/models/modules.h"
#include "rpn/train/losses.h"
#include "support/synthetic.h"

namespace rpn::models {
namespace {

constexpr size_t kCropBytes = 24 * 24 * 3;

// Synthetic image episodes in which object 1 always shows object 0's crop.
std::shared_ptr<const std::vector<data::Episode>> episodes_with_repeats(
    const testing::SyntheticSpec& spec) {
  auto eps = testing::synthetic_episodes(spec);
  for (auto& ep : eps) {
    for (auto& st : ep.steps) {
      std::memcpy(st.observation.data() + kCropBytes, st.observation.data(), kCropBytes);
    }
  }
  return std::make_shared<const std::vector<data::Episode>>(std::move(eps));
}

// One batch in both forms: `plain` carries only the expanded states, `dedup` only the crop table.
// Samples 0 and 2 appear twice.
struct TwoForms {
  Batch plain, dedup;
};

TwoForms two_forms(const SampleSet& set) {
  const std::vector<int64_t> idx = {0, 1, 0, 2, 3, 2, 5, 7};
  Batch both = set.make_batch(idx, 11);
  TwoForms f{both, both};
  f.plain.crops = torch::Tensor();
  f.plain.crop_index = torch::Tensor();
  f.dedup.states = torch::Tensor();
  return f;
}

testing::SyntheticSpec image_spec() {
  testing::SyntheticSpec spec;
  spec.images = true;
  spec.pairs = true;
  return spec;
}

Result<SampleSet> image_set(const testing::SyntheticSpec& spec) {
  return SampleSet::create(episodes_with_repeats(spec), testing::synthetic_entities(spec),
                           spec.predicates, SampleOptions{.image_states = true});
}

struct Pass {
  std::vector<std::pair<std::string, double>> losses;
  std::vector<std::pair<std::string, torch::Tensor>> grads;
};

Pass run(PlannerNet& net, const Batch& batch) {
  for (auto& p : net->parameters()) p.mutable_grad() = torch::Tensor();
  auto out = net->forward(batch);
  auto losses = train::compute_losses(out, batch);
  losses.total.backward();
  Pass pass;
  for (const auto& t : losses.terms) pass.losses.emplace_back(t.head, t.loss.item<double>());
  for (const auto& p : net->named_parameters()) {
    pass.grads.emplace_back(p.key(), p.value().grad().defined() ? p.value().grad().clone()
                                                                : torch::Tensor());
  }
  return pass;
}

TEST(CropTable, BatchesShareRepeatedCrops) {
  const auto spec = image_spec();
  auto set = image_set(spec);
  ASSERT_TRUE(set.ok()) << set.error().message;
  const auto f = two_forms(*set);
  EXPECT_EQ(f.dedup.size(), f.plain.size());
  const int64_t b = f.plain.states.size(0), n = f.plain.states.size(1);
  ASSERT_EQ(f.dedup.crop_index.sizes(), (std::vector<int64_t>{b, n}));
  // 8 samples of 6 distinct steps, objects 0 and 1 equal: at most 6 * (N - 1) distinct crops.
  EXPECT_LE(f.dedup.crops.size(0), 6 * (n - 1));
  auto expanded = f.dedup.crops.index_select(0, f.dedup.crop_index.reshape({-1}));
  EXPECT_TRUE(expanded.equal(f.plain.states.reshape({b * n, 3, 24, 24})));
}

TEST(CropTable, SameLossesAndGradientsAsTheExpandedBatch) {
  const auto spec = image_spec();
  auto set = image_set(spec);
  ASSERT_TRUE(set.ok()) << set.error().message;
  const auto [plain, dedup] = two_forms(*set);
  ASSERT_LT(dedup.crops.size(0), plain.states.size(0) * plain.states.size(1));
  for (ModelKind k : {ModelKind::kRpn, ModelKind::kSsOnly, ModelKind::kRpOnly, ModelKind::kE2e}) {
    SCOPED_TRACE(std::string(model_kind_name(k)));
    torch::manual_seed(3);
    PlannerNet net(default_model_config(k, "synthetic", "synthetic", spec.num_objects,
                                        testing::synthetic_entities(spec), spec.predicates,
                                        set->observation_shape()));
    const Pass a = run(net, plain), c = run(net, dedup);
    ASSERT_EQ(a.losses.size(), c.losses.size());
    for (size_t i = 0; i < a.losses.size(); ++i) {
      EXPECT_EQ(a.losses[i].first, c.losses[i].first);
      EXPECT_NEAR(a.losses[i].second, c.losses[i].second, 1e-5 * std::abs(a.losses[i].second))
          << a.losses[i].first;
    }
    ASSERT_EQ(a.grads.size(), c.grads.size());
    int encoder_grads = 0;
    for (size_t i = 0; i < a.grads.size(); ++i) {
      const auto& [name, ga] = a.grads[i];
      const auto& gc = c.grads[i].second;
      ASSERT_EQ(ga.defined(), gc.defined()) << name;
      if (!ga.defined()) continue;
      const double scale = ga.abs().max().item<double>();
      const double diff = (ga - gc).abs().max().item<double>();
      EXPECT_LE(diff, 1e-5 * scale) << name << " max |grad| " << scale;
      if (name.rfind("encoder.", 0) == 0) {
        EXPECT_GT(scale, 0) << name;
        ++encoder_grads;
      }
    }
    EXPECT_EQ(encoder_grads, 8);  // conv1-3 and fc, weight and bias
  }
}

// TF-6: the table of every crop row's embedding, read through a batch's crop_rows, gives the
// encoder's output on the batch's crops; the rows name the batch's crops.
TEST(CropTable, EmbeddingTableMatchesTheEncoder) {
  const auto spec = image_spec();
  auto set = image_set(spec);
  ASSERT_TRUE(set.ok()) << set.error().message;
  torch::manual_seed(5);
  PlannerNet net(default_model_config(ModelKind::kRpn, "synthetic", "synthetic", spec.num_objects,
                                      testing::synthetic_entities(spec), spec.predicates,
                                      set->observation_shape()));
  const data::StepStore& store = set->store();
  int64_t calls = 0;
  auto table = encode_all_crops(*net, store, 3, [&](int64_t done, int64_t total) {
    ++calls;
    EXPECT_EQ(total, store.num_crops());
    EXPECT_LE(done, total);
  });
  ASSERT_TRUE(table.ok()) << table.error().message;
  ASSERT_EQ(table->sizes(), (std::vector<int64_t>{store.num_crops(), 32}));
  EXPECT_EQ(calls, (store.num_crops() + 2) / 3);
  // Chunking does not matter.
  auto whole = encode_all_crops(*net, store, 1 << 20);
  ASSERT_TRUE(whole.ok());
  EXPECT_TRUE(torch::allclose(*table, *whole, 1e-5, 1e-6));

  const auto [plain, dedup] = two_forms(*set);
  ASSERT_EQ(dedup.crop_rows.sizes(), (std::vector<int64_t>{dedup.crops.size(0)}));
  std::vector<uint8_t> scratch;
  for (int64_t u = 0; u < dedup.crops.size(0); ++u) {
    auto px = store.crop(dedup.crop_rows[u].item<int64_t>(), &scratch);
    ASSERT_TRUE(px.ok());
    // Channel 0 of pixel (0, 0) and channel 2 of the last pixel.
    EXPECT_FLOAT_EQ(dedup.crops[u][0][0][0].item<float>(), (*px)[0] / 255.0f) << u;
    EXPECT_FLOAT_EQ(dedup.crops[u][2][23][23].item<float>(), (*px)[kCropBytes - 1] / 255.0f) << u;
  }
  torch::NoGradGuard no_grad;
  Batch cached = dedup;
  cached.crop_embeddings = table->index_select(0, dedup.crop_rows);
  const Outputs a = net->forward(dedup), c = net->forward(cached);
  for (const auto& [name, x, y] : {std::tuple{"preimage", a.preimage, c.preimage},
                                   std::tuple{"reachable", a.reachable, c.reachable},
                                   std::tuple{"satisfied", a.satisfied, c.satisfied},
                                   std::tuple{"dependency", a.dependency, c.dependency}}) {
    EXPECT_TRUE(torch::allclose(x, y, 1e-5, 1e-6)) << name;
  }
  // A table of the wrong length is refused.
  Batch bad = dedup;
  bad.crop_embeddings = cached.crop_embeddings.narrow(0, 0, cached.crop_embeddings.size(0) - 1);
  EXPECT_THROW(net->forward(bad), InvariantError);
}

TEST(CropTable, EncodeChecksTheTable) {
  const auto spec = image_spec();
  torch::manual_seed(0);
  PlannerNet net(default_model_config(ModelKind::kRpn, "synthetic", "synthetic", spec.num_objects,
                                      testing::synthetic_entities(spec), spec.predicates,
                                      {spec.num_objects, 24, 24, 3}));
  auto crops = torch::rand({3, 3, 24, 24});
  auto index = torch::tensor({0, 1, 2, 1, 2, 2, 0, 0}, torch::kInt64).view({2, 4});
  auto f = net->encode_crops(crops, index);
  EXPECT_EQ(f.objects.sizes(), (std::vector<int64_t>{2, 4, 32}));
  EXPECT_TRUE(f.objects[1][2].equal(f.objects[0][0]));
  try {
    net->encode_crops(crops, index + 1);
    FAIL() << "expected an index error";
  } catch (const InvariantError& e) {
    EXPECT_NE(std::string(e.what()).find("outside [0, U=3)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(net->encode_crops(crops, index.view({4, 2})), InvariantError);
}

}  // namespace
}  // namespace rpn::models
