#pragma once
// A plain-C++ float evaluator of the grid planner networks at batch size 1 (docs/decisions.md
// E-8): libtorch costs ~10 us per op, a whole RPN plan is a few hundred ops, so the trained
// weights are copied once into these dense layers.
//
// Supported: raw-row observations (N x D, 0/1; the grid) without symbol encoders, every model
// kind (RPN: preimage, flat or pooled reachable, satisfied, dependency; SS-only: subgoal,
// satisfied, dependency; RP-only: focus, preimage, pooled reachable; E2E: subgoal). Image
// models (kitchen) go through libtorch (models::Predictor) instead.
//
// Every first-layer input of these heads is 0/1 (feature rows, one-hot goals, atom symbols), so a
// first layer is its bias plus the weight rows of the active inputs, and the state's part of the
// goal heads' first layers is computed once per set_state. Later layers are dense (in x out
// transposed weights, axpy form, skipping zero activations). Outputs equal libtorch's up to float
// rounding (tests/planning/learned_test.cc checks 1e-5).

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/models/model_config.h"
#include "rpn/models/predictor.h"
#include "rpn/symbolic/goal.h"

namespace rpn::planning::learned {

// A dense layer with transposed weights: y = b + sum_i x_i * wt[i*out .. i*out + out).
struct DenseLayer {
  int in = 0;
  int out = 0;
  std::vector<float> wt;    // (in x out)
  std::vector<float> bias;  // (out)
};

// Linear / ReLU / ... / Linear (ReLU on the output when output_relu).
struct DenseMlp {
  std::vector<DenseLayer> layers;
  bool output_relu = false;
  bool empty() const { return layers.empty(); }
  int in() const { return layers.front().in; }
  int out() const { return layers.back().out; }
};

// A checkpoint's parameters by name.
using WeightMap = std::map<std::string, const models::NamedWeights*>;
WeightMap weight_map(const std::vector<models::NamedWeights>& state_dict);

// The Linear layers "prefix.<i>.weight" / ".bias", i = 0.. until absent, transposed. Error (one
// line) when none exists, a bias is missing or the shapes do not chain.
Result<DenseMlp> read_dense_mlp(const WeightMap& w, const std::string& prefix, bool output_relu);

// The weights of one checkpoint, immutable and shared by every worker's FastNet.
struct FastWeights {
  models::ModelConfig config;
  DenseMlp preimage, reachable, satisfied, dependency, subgoal, focus;
  DenseMlp reachable_encoder, reachable_output;  // pooled reachable (RP-only)
};

// Whether the fast path supports a model (raw rows, no symbol encoders).
bool fast_net_supports(const models::ModelConfig& config);

// Copies and checks the weights (names and shapes of models/modules.h). Error (one line) for a
// missing or mis-shaped parameter or an unsupported model.
Result<std::shared_ptr<const FastWeights>> make_fast_weights(
    const models::ModelConfig& config, const std::vector<models::NamedWeights>& state_dict);

// Batch-1 heads on shared weights, with per-instance scratch (not thread-safe; one per worker).
// Output layouts are models::Predictor's.
class FastNet {
 public:
  explicit FastNet(std::shared_ptr<const FastWeights> weights);
  const models::ModelConfig& config() const { return w_->config; }

  // Error: wrong observation shape.
  Status set_state(const envs::Observation& observation);
  void satisfied(std::span<const symbolic::Atom> atoms, std::span<float> logits);   // (K x 2)
  void dependency(std::span<const symbolic::Atom> atoms, std::span<float> logits);  // (K(K-1) x 2)
  // classes (E x P) in {0,1,2} -> preimage (E x P x 3), reachable (2).
  void preimage_reachable(std::span<const uint8_t> classes, std::span<float> preimage,
                          std::span<float> reachable);
  void subgoal(std::span<const uint8_t> classes, std::span<float> logits);  // (E x P x 3)
  void focus(std::span<const uint8_t> classes, std::span<float> logits);    // (E x P x 3)

 private:
  // Goal head: the state part of layer 0 (cached per state) + the goal's one-hot rows.
  void goal_head(const DenseMlp& mlp, const std::vector<float>& state_part,
                 std::span<const uint8_t> classes, std::span<float> out);
  void state_part(const DenseMlp& mlp, std::vector<float>& out) const;
  // Layers 1.. of an MLP from layer 0's pre-activation h0 (modified in place).
  void finish(const DenseMlp& mlp, std::vector<float>& h0, std::span<float> out);

  std::shared_ptr<const FastWeights> w_;
  int n_ = 0, d_ = 0, p_ = 0, e_ = 0;
  std::vector<int> active_;                   // active (1) inputs of the flattened state
  std::vector<std::vector<int>> row_active_;  // (N) active inputs of each object row
  std::vector<float> pre_state_, reach_state_, subgoal_state_, focus_state_;
  std::vector<float> enc_state_;  // pooled reachable: (E x h1) per entity row part
  std::vector<float> h_, g_;      // scratch
};

}  // namespace rpn::planning::learned
