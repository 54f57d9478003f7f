// FlatAdam performs torch::optim::Adam's update exactly, on re-seated flat parameter buffers.

#include "rpn/train/flat_adam.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "rpn/models/modules.h"

namespace rpn::train {
namespace {

// b's parameters := a's (two MLPs of one shape).
void copy_parameters(models::Mlp& a, models::Mlp& b) {
  torch::NoGradGuard no_grad;
  auto pa = a->parameters(), pb = b->parameters();
  for (size_t i = 0; i < pa.size(); ++i) pb[i].copy_(pa[i]);
}

// One cross-entropy step of `net` under `opt` on x (B x in) and y (B class indices).
template <typename Optimizer>
void train_step(models::Mlp& net, Optimizer& opt, const torch::Tensor& x, const torch::Tensor& y) {
  opt.zero_grad();
  torch::nn::functional::cross_entropy(net->forward(x), y).backward();
  opt.step();
}

TEST(FlatAdam, MatchesTorchAdam) {
  torch::manual_seed(3);
  models::Mlp a(models::MlpOptions{7, 3, {16, 16}});
  models::Mlp b(models::MlpOptions{7, 3, {16, 16}});
  copy_parameters(a, b);
  torch::optim::Adam ref(a->parameters(), torch::optim::AdamOptions(1e-3));
  FlatAdam flat(*b, AdamOptions{.lr = 1e-3});
  for (int step = 0; step < 30; ++step) {
    auto x = torch::randn({32, 7});
    auto y = torch::randint(0, 3, {32});
    train_step(a, ref, x, y);
    train_step(b, flat, x, y);
  }
  auto pa = a->parameters(), pb = b->parameters();
  double worst = 0;
  for (size_t i = 0; i < pa.size(); ++i) {
    worst = std::max(worst, (pa[i] - pb[i]).abs().max().item<double>());
  }
  EXPECT_LT(worst, 1e-7);
  EXPECT_EQ(flat.steps(), 30);
}

// Frozen parameters keep their values and moments; the others move exactly as an Adam over them
// alone would (the step count, and so the bias correction, is shared).
TEST(FlatAdam, FrozenParametersStayPut) {
  torch::manual_seed(4);
  models::Mlp a(models::MlpOptions{5, 3, {8}});
  models::Mlp b(models::MlpOptions{5, 3, {8}});
  copy_parameters(a, b);
  FlatAdam flat(*a, AdamOptions{.lr = 1e-2});
  EXPECT_EQ(flat.set_frozen("0.", true), 2);
  auto first = b->named_parameters();
  torch::optim::Adam ref({first["1.weight"], first["1.bias"]}, torch::optim::AdamOptions(1e-2));
  const auto w0 = a->named_parameters()["0.weight"].clone();
  for (int step = 0; step < 5; ++step) {
    auto x = torch::randn({16, 5});
    auto y = torch::randint(0, 3, {16});
    train_step(a, flat, x, y);
    train_step(b, ref, x, y);
  }
  auto pa = a->named_parameters();
  EXPECT_TRUE(pa["0.weight"].equal(w0));
  EXPECT_TRUE(flat.state().exp_avg.at("0.weight").abs().max().item<double>() == 0.0);
  EXPECT_LT((pa["1.weight"] - first["1.weight"]).abs().max().item<double>(), 1e-7);
  EXPECT_EQ(flat.set_frozen("0.", false), 2);
  flat.zero_grad();
  a->forward(torch::randn({4, 5})).sum().backward();
  flat.step();
  EXPECT_FALSE(a->named_parameters()["0.weight"].equal(w0));
}

TEST(FlatAdam, StateRoundTrip) {
  torch::manual_seed(3);
  models::Mlp a(models::MlpOptions{4, 2, {5}});
  FlatAdam opt(*a, AdamOptions{});
  auto x = torch::randn({8, 4});
  opt.zero_grad();
  a->forward(x).sum().backward();
  opt.step();
  const auto s = opt.state();
  EXPECT_EQ(s.step, 1);
  EXPECT_EQ(s.exp_avg.size(), 4u);
  models::Mlp b(models::MlpOptions{4, 2, {5}});
  FlatAdam other(*b, AdamOptions{});
  ASSERT_TRUE(other.load_state(s).ok());
  EXPECT_EQ(other.steps(), 1);
  EXPECT_TRUE(other.state().exp_avg_sq.at("0.weight").equal(s.exp_avg_sq.at("0.weight")));
  auto broken = s;
  broken.exp_avg.erase("0.bias");
  EXPECT_FALSE(other.load_state(broken).ok());
}

}  // namespace
}  // namespace rpn::train
