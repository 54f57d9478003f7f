#include "rpn/train/flat_adam.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cmath>

#include "rpn/base/check.h"

namespace rpn::train {

FlatAdam::FlatAdam(torch::nn::Module& module, AdamOptions options) : options_(options) {
  auto named = module.named_parameters();
  int64_t total = 0;
  for (const auto& p : named) {
    RPN_CHECK(p.value().scalar_type() == torch::kFloat32 && p.value().device().is_cpu(),
              "FlatAdam: parameter {} is not a float32 CPU tensor", p.key());
    names_.push_back(p.key());
    offsets_.push_back(total);
    numels_.push_back(p.value().numel());
    shapes_.push_back(p.value().sizes().vec());
    total += p.value().numel();
  }
  frozen_.assign(names_.size(), false);
  active_ = {{0, total}};
  params_ = torch::empty({total}, torch::kFloat32);
  grads_ = torch::zeros({total}, torch::kFloat32);
  exp_avg_ = torch::zeros({total}, torch::kFloat32);
  exp_avg_sq_ = torch::zeros({total}, torch::kFloat32);
  // Re-seat each parameter and its gradient as views of the flat buffers; autograd then
  // accumulates straight into grads_ (the gradient stays defined, so accumulation is in place).
  torch::NoGradGuard no_grad;
  size_t i = 0;
  for (auto& p : named) {
    auto view = params_.narrow(0, offsets_[i], numels_[i]).view(shapes_[i]);
    view.copy_(p.value());
    p.value().set_data(view);
    p.value().mutable_grad() = grads_.narrow(0, offsets_[i], numels_[i]).view(shapes_[i]);
    ++i;
  }
}

void FlatAdam::step() {
  torch::NoGradGuard no_grad;
  ++step_;
  const double b1 = options_.beta1, b2 = options_.beta2;
  const double bias_correction1 = 1.0 - std::pow(b1, static_cast<double>(step_));
  const double bias_correction2 = 1.0 - std::pow(b2, static_cast<double>(step_));
  for (const auto& [offset, numel] : active_) {
    auto m = exp_avg_.narrow(0, offset, numel), v = exp_avg_sq_.narrow(0, offset, numel);
    auto g = grads_.narrow(0, offset, numel);
    m.mul_(b1).add_(g, 1.0 - b1);
    v.mul_(b2).addcmul_(g, g, 1.0 - b2);
    auto denom = (v.sqrt() / std::sqrt(bias_correction2)).add_(options_.eps);
    params_.narrow(0, offset, numel).addcdiv_(m, denom, -options_.lr / bias_correction1);
  }
}

int FlatAdam::set_frozen(const std::string& prefix, bool frozen) {
  int matched = 0;
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i].compare(0, prefix.size(), prefix) == 0) {
      frozen_[i] = frozen;
      ++matched;
    }
  }
  active_.clear();
  for (size_t i = 0; i < names_.size(); ++i) {
    if (frozen_[i]) continue;
    if (!active_.empty() && active_.back().first + active_.back().second == offsets_[i]) {
      active_.back().second += numels_[i];
    } else {
      active_.emplace_back(offsets_[i], numels_[i]);
    }
  }
  return matched;
}

models::OptimizerState FlatAdam::state() const {
  models::OptimizerState s;
  s.step = step_;
  for (size_t i = 0; i < names_.size(); ++i) {
    s.exp_avg[names_[i]] = exp_avg_.narrow(0, offsets_[i], numels_[i]).view(shapes_[i]).clone();
    s.exp_avg_sq[names_[i]] =
        exp_avg_sq_.narrow(0, offsets_[i], numels_[i]).view(shapes_[i]).clone();
  }
  return s;
}

Status FlatAdam::load_state(const models::OptimizerState& state) {
  torch::NoGradGuard no_grad;
  if (state.exp_avg.size() != names_.size() || state.exp_avg_sq.size() != names_.size()) {
    return Error{fmt::format("optimizer state has {} parameters, the model has {}",
                             state.exp_avg.size(), names_.size())};
  }
  for (size_t i = 0; i < names_.size(); ++i) {
    auto a = state.exp_avg.find(names_[i]);
    auto b = state.exp_avg_sq.find(names_[i]);
    if (a == state.exp_avg.end() || b == state.exp_avg_sq.end() ||
        a->second.sizes().vec() != shapes_[i] || b->second.sizes().vec() != shapes_[i]) {
      return Error{fmt::format("optimizer state for '{}' is missing or misshapen", names_[i])};
    }
    exp_avg_.narrow(0, offsets_[i], numels_[i]).copy_(a->second.flatten());
    exp_avg_sq_.narrow(0, offsets_[i], numels_[i]).copy_(b->second.flatten());
  }
  step_ = state.step;
  return ok_status();
}

}  // namespace rpn::train
