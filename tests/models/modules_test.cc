// Shape tests for every module and head of docs/decisions.md T-9, with the concrete sizes
// (DoorKey N=12, n_in=69; RoomGoal N=18, n_in=101; kitchen N=18, E=342, F=64).

#include "rpn/models/modules.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <map>
#include <nlohmann/json.hpp>

#include "rpn/base/check.h"
#include "rpn/models/batch.h"
#include "support/synthetic.h"

namespace rpn::models {
namespace {

int64_t linear_in(torch::nn::Module& m, const std::string& name) {
  for (const auto& p : m.named_parameters()) {
    if (p.key() == name) return p.value().size(1);
  }
  return -1;
}

int64_t linear_out(torch::nn::Module& m, const std::string& name) {
  for (const auto& p : m.named_parameters()) {
    if (p.key() == name) return p.value().size(0);
  }
  return -1;
}

ModelConfig doorkey(ModelKind kind) {
  return default_model_config(kind, "doorkey", "doorkey-d2", 12, 12, 5, {12, 69});
}

ModelConfig kitchen(ModelKind kind) {
  return default_model_config(kind, "kitchen", "kitchen-i3-d2", 18, 342, 5, {18, 24, 24, 3});
}

TEST(Mlp, LayersAndNoOutputActivation) {
  torch::manual_seed(0);
  Mlp mlp(MlpOptions{10, 3, {8, 7}});
  EXPECT_EQ(mlp->named_parameters().size(), 6u);  // 3 Linear layers, weight + bias each
  EXPECT_EQ(linear_in(*mlp, "0.weight"), 10);
  EXPECT_EQ(linear_out(*mlp, "1.weight"), 7);
  EXPECT_EQ(linear_out(*mlp, "2.weight"), 3);
  auto y = mlp->forward(torch::randn({64, 10}) * 10);
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{64, 3}));
  EXPECT_LT(y.min().item<float>(), 0.0f);  // no ReLU on the output
  // libtorch default init: |w| <= 1/sqrt(fan_in) (kaiming-uniform a=sqrt(5)).
  const std::map<char, float> fan_in = {{'0', 10.0f}, {'1', 8.0f}, {'2', 7.0f}};
  for (const auto& p : mlp->named_parameters()) {
    EXPECT_LE(p.value().abs().max().item<float>(), 1.0f / std::sqrt(fan_in.at(p.key()[0])) + 1e-6f)
        << p.key();
  }
  EXPECT_THROW(mlp->forward(torch::zeros({2, 9})), InvariantError);
}

TEST(ImageEncoder, CropToEncoding) {
  torch::manual_seed(0);
  ImageEncoder enc(32);
  auto y = enc->forward(torch::rand({5, 3, 24, 24}));
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{5, 32}));
  EXPECT_GE(y.min().item<float>(), 0.0f);  // final ReLU
  EXPECT_EQ(linear_in(*enc, "fc.weight"), 288);
  try {
    enc->forward(torch::rand({5, 3, 32, 32}));
    FAIL() << "expected a shape error";
  } catch (const InvariantError& e) {
    EXPECT_NE(std::string(e.what()).find("(5 x 3 x 32 x 32)"), std::string::npos) << e.what();
  }
}

TEST(EntityFeatures, PairsFollowObjectsIMajor) {
  auto obj = torch::arange(2 * 3 * 2, torch::kFloat32).view({2, 3, 2});  // B=2 N=3 D=2
  auto ent = entity_features(obj, 3 + 9);
  ASSERT_EQ(ent.sizes(), (std::vector<int64_t>{2, 12, 4}));
  // unary entity 1 of batch 1: [f_1, 0]
  EXPECT_TRUE(ent[1][1].equal(torch::cat({obj[1][1], torch::zeros({2})})));
  // pair (i=2, j=0) at row N + i*N + j = 9: [f_2, f_0]
  EXPECT_TRUE(ent[0][9].equal(torch::cat({obj[0][2], obj[0][0]})));
  EXPECT_TRUE(entity_features(obj, 3).equal(obj));  // grid: E = N
  EXPECT_THROW(entity_features(obj, 5), InvariantError);
  // Kitchen size: [B, 342, 64].
  EXPECT_EQ(entity_features(torch::zeros({2, 18, 32}), 342).sizes(),
            (std::vector<int64_t>{2, 342, 64}));
}

TEST(GatherRows, PicksRowPerBatchElement) {
  auto x = torch::arange(2 * 3 * 2, torch::kFloat32).view({2, 3, 2});
  auto g = gather_rows(x, torch::tensor({2, 0}, torch::kInt64));
  EXPECT_TRUE(g.equal(torch::stack({x[0][2], x[1][0]})));
}

TEST(PlannerNet, GridRpnSizesOfSpec22) {
  torch::manual_seed(0);
  PlannerNet net(doorkey(ModelKind::kRpn));
  EXPECT_EQ(linear_in(*net, "preimage.mlp.0.weight"), 1008);
  EXPECT_EQ(linear_out(*net, "preimage.mlp.0.weight"), 64);
  EXPECT_EQ(linear_out(*net, "preimage.mlp.3.weight"), 180);
  EXPECT_EQ(linear_in(*net, "reachable.mlp.0.weight"), 1008);
  EXPECT_EQ(linear_out(*net, "reachable.mlp.3.weight"), 2);
  EXPECT_EQ(linear_in(*net, "satisfied.mlp.0.weight"), 79);
  EXPECT_EQ(linear_in(*net, "dependency.mlp.0.weight"), 158);
  EXPECT_TRUE(net->has_preimage() && net->has_reachable() && net->has_satisfied() &&
              net->has_dependency());
  EXPECT_FALSE(net->has_subgoal() || net->has_focus());

  const int64_t b = 3;
  auto f = net->encode(torch::rand({b, 12, 69}));
  auto goal = torch::zeros({b, 12, 5, 3});
  EXPECT_EQ(net->preimage(f, goal).sizes(), (std::vector<int64_t>{b, 12, 5, 3}));
  EXPECT_EQ(net->reachable(f, goal).sizes(), (std::vector<int64_t>{b, 2}));
  EXPECT_EQ(net->satisfied(f, torch::zeros({b}, torch::kInt64), torch::zeros({b, 10})).sizes(),
            (std::vector<int64_t>{b, 2}));
  EXPECT_EQ(net->dependency(f, torch::zeros({b}, torch::kInt64), torch::ones({b}, torch::kInt64),
                            torch::zeros({b, 20}))
                .sizes(),
            (std::vector<int64_t>{b, 2}));
  EXPECT_THROW(net->subgoal(f, goal), InvariantError);
  EXPECT_THROW(net->encode(torch::rand({b, 12, 70})), InvariantError);
  EXPECT_THROW(net->preimage(f, torch::zeros({b, 12, 4, 3})), InvariantError);
}

TEST(PlannerNet, GridBaselinesSizes) {
  torch::manual_seed(0);
  PlannerNet ss(doorkey(ModelKind::kSsOnly));
  EXPECT_EQ(linear_in(*ss, "subgoal.mlp.0.weight"), 1008);
  EXPECT_EQ(linear_in(*ss, "satisfied.mlp.0.weight"), 79);
  EXPECT_FALSE(ss->has_preimage());

  // RP-only: per-entity reachable n_in + 3P = 84 -> 128 -> 64, max, 64 -> 64 -> 2.
  PlannerNet rp(doorkey(ModelKind::kRpOnly));
  EXPECT_EQ(linear_in(*rp, "focus.mlp.0.weight"), 1008);
  EXPECT_EQ(linear_in(*rp, "reachable.encoder.0.weight"), 84);
  EXPECT_EQ(linear_out(*rp, "reachable.encoder.0.weight"), 128);
  EXPECT_EQ(linear_out(*rp, "reachable.encoder.1.weight"), 64);
  EXPECT_EQ(linear_out(*rp, "reachable.output.0.weight"), 64);
  EXPECT_EQ(linear_out(*rp, "reachable.output.1.weight"), 2);
  auto f = rp->encode(torch::rand({2, 12, 69}));
  EXPECT_EQ(rp->reachable(f, torch::zeros({2, 12, 5, 3})).sizes(), (std::vector<int64_t>{2, 2}));
  EXPECT_EQ(rp->focus(f, torch::zeros({2, 12, 5, 3})).sizes(), (std::vector<int64_t>{2, 12, 5, 3}));
  EXPECT_FALSE(rp->has_satisfied());

  // E2E: hidden 128.
  PlannerNet e2e(doorkey(ModelKind::kE2e));
  EXPECT_EQ(linear_out(*e2e, "subgoal.mlp.0.weight"), 128);
  EXPECT_EQ(e2e->named_parameters().size(), 8u);

  // RoomGoal: N=18, n_in=101 -> 2088 / 111 / 222 / 116.
  auto rg = [](ModelKind k) {
    return default_model_config(k, "roomgoal", "roomgoal-train", 18, 18, 5, {18, 101});
  };
  PlannerNet r(rg(ModelKind::kRpn));
  EXPECT_EQ(linear_in(*r, "preimage.mlp.0.weight"), 2088);
  EXPECT_EQ(linear_in(*r, "satisfied.mlp.0.weight"), 111);
  EXPECT_EQ(linear_in(*r, "dependency.mlp.0.weight"), 222);
  PlannerNet rr(rg(ModelKind::kRpOnly));
  EXPECT_EQ(linear_in(*rr, "reachable.encoder.0.weight"), 116);
}

TEST(PlannerNet, KitchenPiecesOfSpec23) {
  torch::manual_seed(0);
  PlannerNet net(kitchen(ModelKind::kRpn));
  // preimage on object features: 18*32 + 5130 = 5706 -> 128^3 -> 5130.
  EXPECT_EQ(linear_in(*net, "preimage.mlp.0.weight"), 5706);
  EXPECT_EQ(linear_out(*net, "preimage.mlp.0.weight"), 128);
  EXPECT_EQ(linear_out(*net, "preimage.mlp.3.weight"), 5130);
  // ReachableNet: symbols 15 -> 32, concat 64 -> 96 -> 128 -> 64, max, 64 -> 64 -> 2.
  EXPECT_EQ(linear_in(*net, "reachable.symbols.weight"), 15);
  EXPECT_EQ(linear_out(*net, "reachable.symbols.weight"), 32);
  EXPECT_EQ(linear_in(*net, "reachable.encoder.0.weight"), 96);
  // SatisfiedNet: 10 -> 32, concat 64 -> 96 -> 128^3 -> 2. DependencyNet: 20 -> 32, 160.
  EXPECT_EQ(linear_in(*net, "satisfied.encoder.weight"), 10);
  EXPECT_EQ(linear_in(*net, "satisfied.mlp.0.weight"), 96);
  EXPECT_EQ(linear_out(*net, "satisfied.mlp.0.weight"), 128);
  EXPECT_EQ(linear_in(*net, "dependency.encoder.weight"), 20);
  EXPECT_EQ(linear_in(*net, "dependency.mlp.0.weight"), 160);
  EXPECT_EQ(linear_in(*net, "encoder.fc.weight"), 288);

  const int64_t b = 2;
  auto f = net->encode(torch::rand({b, 18, 3, 24, 24}));
  EXPECT_EQ(f.objects.sizes(), (std::vector<int64_t>{b, 18, 32}));
  EXPECT_EQ(f.entities.sizes(), (std::vector<int64_t>{b, 342, 64}));
  auto focus = torch::zeros({b, 342, 5, 3});
  EXPECT_EQ(net->preimage(f, focus).sizes(), (std::vector<int64_t>{b, 342, 5, 3}));
  EXPECT_EQ(net->reachable(f, focus).sizes(), (std::vector<int64_t>{b, 2}));
  EXPECT_EQ(net->satisfied(f, torch::full({b}, 341, torch::kInt64), torch::zeros({b, 10})).sizes(),
            (std::vector<int64_t>{b, 2}));
  EXPECT_EQ(net->dependency(f, torch::zeros({b}, torch::kInt64),
                            torch::full({b}, 20, torch::kInt64), torch::zeros({b, 20}))
                .sizes(),
            (std::vector<int64_t>{b, 2}));
  EXPECT_THROW(net->encode(torch::rand({b, 18, 24, 24, 3})), InvariantError);

  // VSG: hidden 256 on [O, Gg]. VMonoBP: focus head + ReachableNet.
  PlannerNet vsg(kitchen(ModelKind::kE2e));
  EXPECT_EQ(linear_in(*vsg, "subgoal.mlp.0.weight"), 5706);
  EXPECT_EQ(linear_out(*vsg, "subgoal.mlp.0.weight"), 256);
  PlannerNet vmbp(kitchen(ModelKind::kRpOnly));
  EXPECT_EQ(linear_in(*vmbp, "reachable.symbols.weight"), 15);
  EXPECT_EQ(linear_in(*vmbp, "focus.mlp.0.weight"), 5706);
}

// T-12 (an option): goal one-hots without their Null channel. The first layers' Null weights
// are 0, the heads do not depend on what the Null channel holds, and a training step leaves
// those weights at 0; the default keeps the reference's input.
TEST(PlannerNet, GoalInputsWithoutTheNullChannelIgnoreIt) {
  EXPECT_TRUE(doorkey(ModelKind::kRpn).goal_null_input);
  EXPECT_TRUE(kitchen(ModelKind::kRpn).goal_null_input);
  EXPECT_FALSE(kitchen(ModelKind::kRpn).to_json().contains("goal_null_input"));
  ModelConfig config = kitchen(ModelKind::kRpn);
  config.goal_null_input = false;
  EXPECT_EQ(config.to_json().at("goal_null_input"), false);
  torch::manual_seed(0);
  PlannerNet net(config);
  auto null_cols = [](const torch::Tensor& w, int64_t first, int64_t cells) {
    return w.index_select(1, torch::arange(cells, torch::kLong) * 3 + (first + 2));
  };
  auto params = net->named_parameters();
  EXPECT_EQ(null_cols(params["preimage.mlp.0.weight"], 576, 1710).abs().max().item<float>(), 0.0f);
  EXPECT_EQ(null_cols(params["reachable.symbols.weight"], 0, 5).abs().max().item<float>(), 0.0f);
  EXPECT_GT(params["preimage.mlp.0.weight"].narrow(1, 0, 576).abs().max().item<float>(), 0.0f);

  const int64_t b = 2;
  auto f = net->encode(torch::rand({b, 18, 3, 24, 24}));
  auto focus = torch::zeros({b, 342, 5, 3});
  focus.select(3, 2).fill_(1.0f);
  focus[0][1][2] = torch::tensor({0.0f, 1.0f, 0.0f});  // Cleaned(cabbage), the rest Null
  auto other = focus.clone();
  other.select(3, 2).uniform_(-3.0, 3.0);  // anything in the Null channel
  EXPECT_TRUE(torch::equal(net->preimage(f, focus), net->preimage(f, other)));
  EXPECT_TRUE(torch::equal(net->reachable(f, focus), net->reachable(f, other)));

  // A gradient step keeps the Null weights at 0 (they get no gradient).
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  auto loss = net->preimage(f, focus).sum() + net->reachable(f, focus).sum();
  loss.backward();
  adam.step();
  EXPECT_EQ(null_cols(params["preimage.mlp.0.weight"], 576, 1710).abs().max().item<float>(), 0.0f);
  EXPECT_EQ(null_cols(params["reachable.symbols.weight"], 0, 5).abs().max().item<float>(), 0.0f);

  // The grid's heads do read the Null channel (the reference's input, unchanged).
  torch::manual_seed(0);
  PlannerNet grid(doorkey(ModelKind::kRpn));
  auto g = grid->encode(torch::rand({b, 12, 69}));
  auto gf = torch::zeros({b, 12, 5, 3});
  gf.select(3, 2).fill_(1.0f);
  auto gother = gf.clone();
  gother.select(3, 2).fill_(2.0f);
  EXPECT_FALSE(torch::equal(grid->preimage(g, gf), grid->preimage(g, gother)));
}

TEST(PlannerNet, TrainingForwardPerKindOnABatch) {
  testing::SyntheticSpec spec;
  auto eps = testing::shared_episodes(spec);
  auto set = SampleSet::create(eps, testing::synthetic_entities(spec), spec.predicates);
  ASSERT_TRUE(set.ok()) << set.error().message;
  std::vector<int64_t> idx = {0, 1, 2, 3};
  Batch batch = set->make_batch(idx, 7);
  for (ModelKind k : {ModelKind::kRpn, ModelKind::kSsOnly, ModelKind::kRpOnly, ModelKind::kE2e}) {
    torch::manual_seed(0);
    PlannerNet net(default_model_config(k, "synthetic", "synthetic", spec.num_objects,
                                        spec.num_objects, spec.predicates,
                                        set->observation_shape()));
    Outputs out = net->forward(batch);
    EXPECT_EQ(out.preimage.defined(), k == ModelKind::kRpn || k == ModelKind::kRpOnly);
    EXPECT_EQ(out.reachable.defined(), k == ModelKind::kRpn || k == ModelKind::kRpOnly);
    EXPECT_EQ(out.satisfied.defined(), k == ModelKind::kRpn || k == ModelKind::kSsOnly);
    EXPECT_EQ(out.dependency.defined(), k == ModelKind::kRpn || k == ModelKind::kSsOnly);
    EXPECT_EQ(out.subgoal.defined(), k == ModelKind::kSsOnly || k == ModelKind::kE2e);
    EXPECT_EQ(out.focus.defined(), k == ModelKind::kRpOnly);
  }
}

TEST(ModelConfig, ValidatesAndRoundTrips) {
  auto c = doorkey(ModelKind::kRpOnly);
  ASSERT_TRUE(c.validate().ok());
  EXPECT_EQ(c.object_features(), 69);
  EXPECT_EQ(c.entity_features(), 69);
  EXPECT_TRUE(c.pooled_reachable);
  auto back = ModelConfig::from_json(c.to_json());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->to_json(), c.to_json());
  auto k = kitchen(ModelKind::kRpn);
  EXPECT_EQ(k.entity_features(), 64);
  EXPECT_EQ(k.symbol_encoder, 32);

  auto bad = c;
  bad.num_entities = 13;
  EXPECT_FALSE(bad.validate().ok());
  bad = c;
  bad.observation_shape = {11, 69};
  EXPECT_FALSE(bad.validate().ok());
  auto j = c.to_json();
  j["bogus"] = 1;
  EXPECT_FALSE(ModelConfig::from_json(j).ok());
  EXPECT_FALSE(parse_model_kind("rnp").ok());
  EXPECT_EQ(*parse_model_kind("ss-only"), ModelKind::kSsOnly);

  EXPECT_TRUE(check_compatible(c, ModelKind::kRpOnly, "doorkey", 12, 12, 5, {12, 69}).ok());
  EXPECT_FALSE(check_compatible(c, ModelKind::kRpn, "doorkey", 12, 12, 5, {12, 69}).ok());
  EXPECT_FALSE(check_compatible(c, std::nullopt, "roomgoal", 12, 12, 5, {12, 69}).ok());
  EXPECT_FALSE(check_compatible(c, std::nullopt, "doorkey", 12, 12, 5, {12, 70}).ok());
}

}  // namespace
}  // namespace rpn::models
