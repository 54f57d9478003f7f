// FlatAdam performs torch::optim::Adam's update exactly, on re-seated flat parameter buffers.

#include "rpn/train/flat_adam.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "rpn/models/modules.h"

namespace rpn::train {
namespace {

TEST(FlatAdam, MatchesTorchAdam) {
  torch::manual_seed(3);
  models::Mlp a(models::MlpOptions{7, 3, {16, 16}});
  models::Mlp b(models::MlpOptions{7, 3, {16, 16}});
  {
    torch::NoGradGuard no_grad;
    auto pa = a->parameters(), pb = b->parameters();
    for (size_t i = 0; i < pa.size(); ++i) pb[i].copy_(pa[i]);
  }
  torch::optim::Adam ref(a->parameters(), torch::optim::AdamOptions(1e-3));
  FlatAdam flat(*b, AdamOptions{.lr = 1e-3});
  for (int step = 0; step < 30; ++step) {
    auto x = torch::randn({32, 7});
    auto y = torch::randint(0, 3, {32});
    ref.zero_grad();
    torch::nn::functional::cross_entropy(a->forward(x), y).backward();
    ref.step();
    flat.zero_grad();
    torch::nn::functional::cross_entropy(b->forward(x), y).backward();
    flat.step();
  }
  auto pa = a->parameters(), pb = b->parameters();
  double worst = 0;
  for (size_t i = 0; i < pa.size(); ++i) {
    worst = std::max(worst, (pa[i] - pb[i]).abs().max().item<double>());
  }
  EXPECT_LT(worst, 1e-7);
  EXPECT_EQ(flat.steps(), 30);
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
