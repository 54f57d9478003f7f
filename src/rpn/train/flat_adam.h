#pragma once
// Adam (Kingma & Ba) with PyTorch 1.13's exact update (torch.optim.Adam, amsgrad off, no weight
// decay), applied to all parameters of a module at once: the parameters and their gradients are
// re-seated as views into one contiguous buffer each, so one step is a handful of vector ops
// instead of ~10 small ops per parameter (libtorch's per-op overhead dominates grid-sized MLPs).
// A test checks equality with torch::optim::Adam. Kept instead of torch::optim::Adam for that
// speed (docs/decisions.md T-4).
//
//   step t += 1; m = b1 m + (1-b1) g; v = b2 v + (1-b2) g^2;
//   p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)

#include <torch/nn/module.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rpn/models/checkpoint.h"

namespace rpn::train {

struct AdamOptions {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
};

class FlatAdam {
 public:
  // Re-seats every parameter of `module` (and its gradient) into flat buffers; the module keeps
  // working as before. Precondition: float32 CPU parameters.
  FlatAdam(torch::nn::Module& module, AdamOptions options);

  void zero_grad() { grads_.zero_(); }
  // Updates every parameter not frozen; frozen ones keep their values and moments (the step
  // count, and with it the bias correction, advances for all).
  void step();
  // Freezes (or, with false, unfreezes) the parameters whose names start with `prefix`
  // (docs/decisions.md T-13). Returns how many parameters matched.
  int set_frozen(const std::string& prefix, bool frozen);

  // The learning rate of the following steps (> 0).
  void set_lr(double lr) { options_.lr = lr; }
  double lr() const { return options_.lr; }

  int64_t steps() const { return step_; }
  // Moments by parameter name (copies), and restoring them (errors name a missing or misshapen
  // parameter).
  models::OptimizerState state() const;
  Status load_state(const models::OptimizerState& state);

 private:
  AdamOptions options_;
  std::vector<std::string> names_;
  std::vector<int64_t> offsets_, numels_;
  std::vector<std::vector<int64_t>> shapes_;
  std::vector<bool> frozen_;
  // Maximal runs [offset, offset + numel) of trainable parameters in the flat buffers.
  std::vector<std::pair<int64_t, int64_t>> active_;
  torch::Tensor params_, grads_, exp_avg_, exp_avg_sq_;  // (total)
  int64_t step_ = 0;
};

}  // namespace rpn::train
