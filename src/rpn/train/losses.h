#pragma once
// Per-head losses and accuracies (docs/decisions.md T-1, T-17): cross-entropy per head as a true
// masked mean over the cells / samples whose loss mask is 1, summed without weights.
//   preimage   CE over all E*P cells of the samples with preimage_mask 1 (not the leaf)
//   reachable  CE over the batch            satisfied  CE over the batch
//   dependency CE over samples with dep_mask 1 (a step without atom pairs has none, D-3)
//   subgoal    CE over all cells (SS-only target from the focus, E2E from the full goal)
//   focus      CE over all cells (RP-only; the reference logs it as "subgoal")
// Includes torch.

#include <torch/types.h>

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rpn/models/batch.h"
#include "rpn/models/modules.h"

namespace rpn::train {

struct LossTerm {
  std::string head;    // "preimage", ...
  torch::Tensor loss;  // scalar
  double weight = 0;   // samples (or cells / E*P) the mean ran over, for epoch averages
};

struct Losses {
  torch::Tensor total;  // scalar: sum of the terms
  std::vector<LossTerm> terms;
};

// `preimage`: the form of the preimage term (trainer.h PreimageLoss; kMasked is the true masked
// mean above); every other term is the same in both forms.
enum class PreimageLoss;
Losses compute_losses(const models::Outputs& out, const models::Batch& batch,
                      PreimageLoss preimage);
Losses compute_losses(const models::Outputs& out, const models::Batch& batch);

// Epoch accumulator of losses and accuracies. Accuracies: binary heads "acc/<head>" (argmax,
// ties -> class 0) and "pos/<head>" (rate of label 1, so the majority baseline is
// max(pos, 1-pos)); goal heads "acc/<head>" on cells whose label is not Null and
// "acc/<head>_null" on Null-labelled cells (masked-out preimage samples excluded).
class Metrics {
 public:
  void add(const models::Outputs& out, const models::Batch& batch, const Losses& losses);
  // {"loss": total, "loss/<head>": .., "acc/<head>": .., ...}; means over everything added.
  nlohmann::json summary() const;
  double total_loss() const;

 private:
  struct Sum {
    double num = 0, den = 0;
  };
  void add_sum(const std::string& key, double num, double den);
  std::map<std::string, Sum> sums_;
};

}  // namespace rpn::train
