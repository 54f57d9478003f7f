#pragma once
// libtorch modules of docs/decisions.md T-9 (Options/Impl/TORCH_MODULE style). Includes torch:
// include this only from .cc files of models/, train/ and planning/learned/.
//
// Notation: B batch, N objects, D per-object features, E entities, F per-entity features,
// P predicates. Goal tensors are one-hot (B x E x P x 3) in class order (False, True, Null).

#include <torch/nn/module.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "rpn/models/model_config.h"

namespace rpn::models {

// MLP(in, out, hidden) (T-9): Linear(in, h1), ReLU, ..., Linear(h_last, out); no output
// activation unless requested; libtorch default init (the same as PyTorch's).
struct MlpOptions {
  int in = 0;
  int out = 0;
  std::vector<int> hidden;
  bool output_relu = false;
};

class MlpImpl : public torch::nn::Module {
 public:
  explicit MlpImpl(MlpOptions options);
  // x (... x in) -> (... x out).
  torch::Tensor forward(const torch::Tensor& x);
  const MlpOptions& options() const { return options_; }
  torch::nn::Linear& first() { return layers_.front(); }

 private:
  MlpOptions options_;
  std::vector<torch::nn::Linear> layers_;  // registered as "0", "1", ... (Linear layers only)
};
TORCH_MODULE(Mlp);

// ImageEncoder (rpn_pb.py:15-38): (M x 3 x 24 x 24) in [0,1] -> (M x out).
// Conv3x3(3->64), pool, ReLU; Conv3x3(64->128), pool, ReLU; Conv3x3(128->32), pool, ReLU;
// flatten 288, Linear(288->out), ReLU.
class ImageEncoderImpl : public torch::nn::Module {
 public:
  explicit ImageEncoderImpl(int out = 32);
  torch::Tensor forward(const torch::Tensor& images);

 private:
  torch::nn::Conv2d conv1_{nullptr}, conv2_{nullptr}, conv3_{nullptr};
  torch::nn::Linear fc_{nullptr};
};
TORCH_MODULE(ImageEncoder);

// Entity features (rpn_pb.py:94-110): objects (B x N x D) -> (B x N(N+1) x 2D): unary entity i
// is [f_i, 0], pair (i, j) at row N + i*N + j is [f_i, f_j]. With E = N the objects are returned
// unchanged (grid).
torch::Tensor entity_features(const torch::Tensor& objects, int num_entities);

// Rows idx[b] of x[b]: x (B x E x F), idx (B) int64 -> (B x F) (gather_sequence).
torch::Tensor gather_rows(const torch::Tensor& x, const torch::Tensor& idx);

// Goal one-hots as network input (docs/decisions.md T-12). With `null_input` false the Null
// channel (class 2) of every cell is fed as 0 and the first layer's weights on it are 0 from
// construction on (they then get no gradient and stay 0): the same function class as the
// reference's full one-hot (Null = 1 - False - True is affine in the other two), without the
// constant inputs that make the Null weights act as one bias with a learning rate of
// (Null cells) x lr under Adam. Checkpoints keep the full layout, so any evaluator that adds the
// Null rows computes the same function.
struct GoalInput {
  bool null_input = true;
  // goal (... x 3) -> the network's input (the Null channel zeroed unless null_input).
  torch::Tensor operator()(const torch::Tensor& goal) const;
  // Zeroes `layer`'s weight columns first + 3c + 2 (c < cells) unless null_input.
  void zero_null_weights(torch::nn::Linear& layer, int first, int cells) const;
};

// Goal-to-goal head (preimage, subgoal, focus): MLP(N*D + 3EP -> hidden -> 3EP) on
// [flatten(objects), flatten(goal one-hot)].
class GoalHeadImpl : public torch::nn::Module {
 public:
  GoalHeadImpl(int object_inputs, int cells, const std::vector<int>& hidden, GoalInput input);
  // objects (B x N x D), goal (B x E x P x 3) -> logits (B x E x P x 3).
  torch::Tensor forward(const torch::Tensor& objects, const torch::Tensor& goal);

 private:
  int object_inputs_, cells_;
  GoalInput input_;
  Mlp mlp_{nullptr};
};
TORCH_MODULE(GoalHead);

// The grid RPN's flat reachable head: MLP(N*D + 3EP -> hidden -> 2).
class FlatReachableImpl : public torch::nn::Module {
 public:
  FlatReachableImpl(int object_inputs, int cells, const std::vector<int>& hidden,
                    GoalInput input);
  // objects (B x N x D), focus (B x E x P x 3) -> logits (B x 2).
  torch::Tensor forward(const torch::Tensor& objects, const torch::Tensor& focus);

 private:
  int object_inputs_, cells_;
  GoalInput input_;
  Mlp mlp_{nullptr};
};
TORCH_MODULE(FlatReachable);

// Per-entity reachable with max pooling (ReachableNet rpn_pb.py:41-52; MonoBP grid :503-524):
// per entity [feature (F), symbols] where symbols = focus one-hot of the entity (3P), encoded by
// Linear(3P -> S)+ReLU when S > 0; Linear(->h1), ReLU, Linear(h1->h2), ReLU; max over E;
// Linear(h2->h2), ReLU, Linear(h2->2).
class PooledReachableImpl : public torch::nn::Module {
 public:
  PooledReachableImpl(int entity_features, int num_predicates, int symbol_encoder, int h1, int h2,
                      GoalInput input);
  // entities (B x E x F), focus (B x E x P x 3) -> logits (B x 2).
  torch::Tensor forward(const torch::Tensor& entities, const torch::Tensor& focus);

 private:
  int entity_features_, num_predicates_;
  GoalInput input_;
  torch::nn::Linear symbols_{nullptr};  // absent when symbol_encoder == 0
  Mlp encoder_{nullptr};                // (F [+S | 3P]) -> h1 -> h2, ReLU output
  Mlp output_{nullptr};                 // h2 -> h2 -> 2
};
TORCH_MODULE(PooledReachable);

// Satisfied / dependency head on gathered entity features plus atom symbols
// (grid: raw concat; kitchen SatisfiedNet/DependencyNet: Linear(sym -> S)+ReLU first).
class AtomHeadImpl : public torch::nn::Module {
 public:
  // `entity_inputs` = F (satisfied) or 2F (dependency); `symbols` = 2P or 4P.
  AtomHeadImpl(int entity_inputs, int symbols, int symbol_encoder, const std::vector<int>& hidden);
  // entities (B x entity_inputs), symbols (B x symbols) -> logits (B x 2).
  torch::Tensor forward(const torch::Tensor& entities, const torch::Tensor& symbols);

 private:
  int entity_inputs_, symbols_in_;
  torch::nn::Linear encoder_{nullptr};
  Mlp mlp_{nullptr};
};
TORCH_MODULE(AtomHead);

// Object and entity features of a batch of observations.
struct Features {
  torch::Tensor objects;   // (B x N x D)
  torch::Tensor entities;  // (B x E x F)
};

// All logits one training forward produces; heads the model lacks stay undefined.
struct Outputs {
  torch::Tensor preimage;    // (B x E x P x 3)
  torch::Tensor reachable;   // (B x 2)
  torch::Tensor satisfied;   // (B x 2)
  torch::Tensor dependency;  // (B x 2)
  torch::Tensor subgoal;     // (B x E x P x 3)  SS-only, E2E
  torch::Tensor focus;       // (B x E x P x 3)  RP-only
};

struct Batch;  // rpn/models/batch.h

// One planner network of any kind (T-9), built from a validated ModelConfig.
// Parameter names (state dict keys) are stable: "encoder.*", "preimage.mlp.<i>.weight",
// "reachable.*", "satisfied.*", "dependency.*", "subgoal.*", "focus.*".
class PlannerNetImpl : public torch::nn::Module {
 public:
  // Precondition: config.validate() is ok.
  explicit PlannerNetImpl(ModelConfig config);
  const ModelConfig& config() const { return config_; }

  // states: raw (B x N x D) floats, or images (B x N x 3 x 24 x 24) in [0,1].
  Features encode(const torch::Tensor& states);
  // Image models only: the image encoder runs once on the U distinct crops (U x 3 x 24 x 24)
  // and object n of sample b takes the embedding of crops[crop_index[b][n]], crop_index (B x N)
  // int64 in [0, U). Equal to encode() on the expanded states; the gather's backward sums the
  // gradients of every use of a crop (docs/decisions.md TF-1).
  Features encode_crops(const torch::Tensor& crops, const torch::Tensor& crop_index);
  // Image models only: the image encoder on crops (U x 3 x 24 x 24) -> (U x D).
  torch::Tensor embed_crops(const torch::Tensor& crops);
  // encode_crops() when the batch carries a crop table (crop_index defined), else encode(). A
  // batch with crop_embeddings (U x D) uses them in place of the encoder's output on its crops.
  Features encode(const Batch& batch);

  // Heads; each checks its shapes. Calling a head the kind does not have is an invariant error.
  torch::Tensor preimage(const Features& f, const torch::Tensor& focus);   // (B x E x P x 3)
  torch::Tensor reachable(const Features& f, const torch::Tensor& focus);  // (B x 2)
  torch::Tensor subgoal(const Features& f, const torch::Tensor& goal);     // (B x E x P x 3)
  torch::Tensor focus(const Features& f, const torch::Tensor& goal);       // (B x E x P x 3)
  // entity (B) int64 in [0, E), symbols (B x 2P) [value, mask] -> (B x 2).
  torch::Tensor satisfied(const Features& f, const torch::Tensor& entity,
                          const torch::Tensor& symbols);
  // src, tgt (B) int64, symbols (B x 4P) [value_src, mask_src, value_tgt, mask_tgt] -> (B x 2).
  torch::Tensor dependency(const Features& f, const torch::Tensor& src, const torch::Tensor& tgt,
                           const torch::Tensor& symbols);

  bool has_preimage() const { return !preimage_.is_empty(); }
  bool has_reachable() const {
    return !flat_reachable_.is_empty() || !pooled_reachable_.is_empty();
  }
  bool has_satisfied() const { return !satisfied_.is_empty(); }
  bool has_dependency() const { return !dependency_.is_empty(); }
  bool has_subgoal() const { return !subgoal_.is_empty(); }
  bool has_focus() const { return !focus_.is_empty(); }

  // The training forward (teacher forcing: the ground-truth focus feeds preimage and
  // reachable).
  Outputs forward(const Batch& batch);

 private:
  // crop_index must be (B x N) int64 with values in [0, u) (an invariant error otherwise).
  void check_crop_index(const torch::Tensor& crop_index, int64_t u) const;
  // Object n of sample b takes embeddings[crop_index[b][n]]: (U x D), (B x N) -> Features.
  Features gather_embeddings(const torch::Tensor& embeddings, const torch::Tensor& crop_index);

  ModelConfig config_;
  ImageEncoder encoder_{nullptr};
  GoalHead preimage_{nullptr}, subgoal_{nullptr}, focus_{nullptr};
  FlatReachable flat_reachable_{nullptr};
  PooledReachable pooled_reachable_{nullptr};
  AtomHead satisfied_{nullptr}, dependency_{nullptr};
};
TORCH_MODULE(PlannerNet);

// A PlannerNet with libtorch's default initialisation drawn from its one global generator, seeded
// with `seed` first. Every construction goes through a process-wide lock, so models built on
// several threads at once (parallel trainings, docs/decisions.md R-13) get exactly the weights of
// a construction alone; without `seed` (weights about to be loaded) the lock still keeps its
// draws out of a seeded construction.
PlannerNet make_planner_net(const ModelConfig& config, std::optional<uint64_t> seed);

}  // namespace rpn::models
