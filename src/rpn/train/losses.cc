#include "rpn/train/losses.h"

#include <torch/torch.h>

#include "rpn/train/trainer.h"

namespace rpn::train {

namespace {

namespace F = torch::nn::functional;

// Masked mean CE of goal logits (B x E x P x 3) against classes (B x E x P); `mask` (B) or
// undefined for all samples.
LossTerm goal_term(const std::string& head, const torch::Tensor& logits,
                   const torch::Tensor& classes, const torch::Tensor& mask) {
  const int64_t b = logits.size(0);
  auto ce = F::cross_entropy(logits.reshape({-1, 3}), classes.reshape({-1}),
                             F::CrossEntropyFuncOptions().reduction(torch::kNone))
                .view({b, -1});  // (B x EP)
  const int64_t cells = ce.size(1);
  if (!mask.defined()) return {head, ce.mean(), static_cast<double>(b)};
  const double n = mask.sum().item<double>();
  auto sum = (ce * mask.unsqueeze(1)).sum();
  return {head, sum / static_cast<double>(std::max<double>(n, 1.0) * cells), n};
}

// The reference's preimage form: logits and classes multiplied by the sample mask, CE mean
// over all B x E x P cells; a masked sample contributes ln 3 per cell and no gradient.
LossTerm reference_goal_term(const std::string& head, const torch::Tensor& logits,
                             const torch::Tensor& classes, const torch::Tensor& mask) {
  const int64_t b = logits.size(0);
  auto m = mask.view({b, 1, 1, 1});
  auto zeroed = logits * m;                                             // (B x E x P x 3)
  auto cls = classes * mask.view({b, 1, 1}).to(classes.scalar_type());  // (B x E x P)
  auto ce = F::cross_entropy(zeroed.reshape({-1, 3}), cls.reshape({-1}));
  return {head, ce, static_cast<double>(b)};
}

LossTerm binary_term(const std::string& head, const torch::Tensor& logits,
                     const torch::Tensor& labels, const torch::Tensor& mask) {
  const int64_t b = logits.size(0);
  if (!mask.defined()) return {head, F::cross_entropy(logits, labels), static_cast<double>(b)};
  auto ce = F::cross_entropy(logits, labels, F::CrossEntropyFuncOptions().reduction(torch::kNone));
  const double n = mask.sum().item<double>();
  return {head, (ce * mask).sum() / std::max<double>(n, 1.0), n};
}

}  // namespace

Losses compute_losses(const models::Outputs& out, const models::Batch& batch) {
  return compute_losses(out, batch, PreimageLoss::kMasked);
}

Losses compute_losses(const models::Outputs& out, const models::Batch& batch,
                      PreimageLoss preimage) {
  Losses l;
  if (out.preimage.defined()) {
    l.terms.push_back(preimage == PreimageLoss::kReference
                          ? reference_goal_term("preimage", out.preimage, batch.preimage_classes,
                                                batch.preimage_mask)
                          : goal_term("preimage", out.preimage, batch.preimage_classes,
                                      batch.preimage_mask));
  }
  if (out.reachable.defined()) {
    l.terms.push_back(binary_term("reachable", out.reachable, batch.reachable, {}));
  }
  if (out.satisfied.defined()) {
    l.terms.push_back(binary_term("satisfied", out.satisfied, batch.sat_label, {}));
  }
  if (out.dependency.defined()) {
    l.terms.push_back(binary_term("dependency", out.dependency, batch.dep_label, batch.dep_mask));
  }
  if (out.subgoal.defined()) {
    l.terms.push_back(goal_term("subgoal", out.subgoal, batch.subgoal_classes, {}));
  }
  if (out.focus.defined()) {
    l.terms.push_back(goal_term("focus", out.focus, batch.focus_classes, {}));
  }
  l.total = l.terms.front().loss;
  for (size_t i = 1; i < l.terms.size(); ++i) l.total = l.total + l.terms[i].loss;
  return l;
}

void Metrics::add_sum(const std::string& key, double num, double den) {
  auto& s = sums_[key];
  s.num += num;
  s.den += den;
}

void Metrics::add(const models::Outputs& out, const models::Batch& batch, const Losses& losses) {
  torch::NoGradGuard no_grad;
  for (const auto& t : losses.terms) {
    add_sum("loss/" + t.head, t.loss.item<double>() * t.weight, t.weight);
  }
  auto binary = [&](const std::string& head, const torch::Tensor& logits,
                    const torch::Tensor& labels, const torch::Tensor& mask) {
    if (!logits.defined()) return;
    // argmax with ties to class 0: predict 1 only when logit 1 > logit 0.
    auto pred = (logits.select(1, 1) > logits.select(1, 0)).to(torch::kInt64);
    auto w = mask.defined() ? mask : torch::ones({logits.size(0)});
    const double n = w.sum().item<double>();
    add_sum("acc/" + head, ((pred == labels).to(torch::kFloat32) * w).sum().item<double>(), n);
    add_sum("pos/" + head, (labels.to(torch::kFloat32) * w).sum().item<double>(), n);
  };
  auto goal = [&](const std::string& head, const torch::Tensor& logits,
                  const torch::Tensor& classes, const torch::Tensor& mask) {
    if (!logits.defined()) return;
    auto pred = logits.argmax(3);  // (B x E x P); first index wins on ties
    auto w = mask.defined() ? mask.view({-1, 1, 1}).expand_as(classes)
                            : torch::ones(classes.sizes(), torch::kFloat32);
    auto correct = (pred == classes).to(torch::kFloat32) * w;
    auto is_null = (classes == 2).to(torch::kFloat32);
    add_sum("acc/" + head, (correct * (1 - is_null)).sum().item<double>(),
            (w * (1 - is_null)).sum().item<double>());
    add_sum("acc/" + head + "_null", (correct * is_null).sum().item<double>(),
            (w * is_null).sum().item<double>());
  };
  goal("preimage", out.preimage, batch.preimage_classes, batch.preimage_mask);
  binary("reachable", out.reachable, batch.reachable, {});
  binary("satisfied", out.satisfied, batch.sat_label, {});
  binary("dependency", out.dependency, batch.dep_label, batch.dep_mask);
  goal("subgoal", out.subgoal, batch.subgoal_classes, {});
  goal("focus", out.focus, batch.focus_classes, {});
}

double Metrics::total_loss() const {
  double total = 0;
  for (const auto& [k, s] : sums_) {
    if (k.rfind("loss/", 0) == 0 && s.den > 0) total += s.num / s.den;
  }
  return total;
}

nlohmann::json Metrics::summary() const {
  nlohmann::json j = nlohmann::json::object();
  j["loss"] = total_loss();
  for (const auto& [k, s] : sums_) {
    if (s.den > 0) j[k] = s.num / s.den;
  }
  return j;
}

}  // namespace rpn::train
