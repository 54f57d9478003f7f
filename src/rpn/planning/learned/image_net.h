#pragma once
// A plain-C++ float evaluator of the image (kitchen) planner networks at batch size 1
// (docs/decisions.md E-14). A kitchen observation is N crops (N x 24 x 24 x 3 uint8) through the
// shared ImageEncoder, N x D object features, E = N + N^2 entities ([f_i, 0] unary, [f_i, f_j]
// pairs), 32-d symbol encoders and the pooled reachable head (models/modules.h). What it saves
// over libtorch, all exact up to float rounding (tests/planning/image_net_test.cc checks 1e-5,
// relative for logits above 1):
//   - crops: a crop whose bytes were seen before is not re-encoded (a per-instance cache keyed by
//     the crop bytes; each crop is encoded alone, so its features do not depend on the others);
//   - first layers: a head's first Linear on [f_i, f_j, symbols] is split into per-object partial
//     products (computed once per observation) plus a symbol table (every symbol input of these
//     heads is a one-hot combination, so the symbol encoder and its share of the first layer are
//     tabulated once per checkpoint);
//   - goal heads: the goal one-hot's share is the all-Null sum (per checkpoint) plus, per non-Null
//     cell, the difference of two weight rows;
//   - pooled reachable: the per-entity encoder of every entity with an all-Null focus is computed
//     once per observation; a query recomputes only the entities its focus mentions.
// Convolutions are im2col + a blocked matrix product (kernels.h).
// Kept beside libtorch on purpose (speed, E-14): planning calls the networks at batch size 1, where
// libtorch's per-op dispatch dominates. Weights are read in image_net_weights.cc, the evaluator is
// image_net.cc.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/models/model_config.h"
#include "rpn/models/predictor.h"
#include "rpn/planning/learned/fast_net.h"
#include "rpn/symbolic/goal.h"

namespace rpn::planning::learned {

inline constexpr int kImageCrop = 24;  // crop side (pixels)

// One 3x3 / stride 1 / pad 1 convolution as a matrix: wt is (9 Cin x Cout), row (ky*3+kx)*Cin+ci.
struct ConvLayer {
  int cin = 0, cout = 0;
  std::vector<float> wt;    // (9 Cin x Cout)
  std::vector<float> bias;  // (Cout)
};

// A goal-to-goal (or flat reachable) head: MLP on [flatten(objects) (N*D), goal one-hot (3EP)].
struct ImageGoalHead {
  DenseMlp mlp;
  std::vector<float> null_goal;  // (h1) layer 0's share of an all-Null goal (without the bias)
  bool empty() const { return mlp.empty(); }
};

// A head whose first layer sees entity features and an atom / focus symbol combination.
struct ImageEntityHead {
  DenseMlp mlp;                // layers after the symbol encoder
  int slots = 0;               // object feature slots of layer 0 (2 per entity input)
  std::vector<float> objects;  // (D x slots*h1) layer-0 weights of the slots, slot-major columns
  std::vector<float> symbols;  // (combinations x h1) symbol encoder + layer-0 share, per combo
  bool empty() const { return mlp.empty(); }
};

struct ImageFastWeights {
  models::ModelConfig config;
  ConvLayer conv1, conv2, conv3;
  DenseLayer fc;  // (288 x D), rows in (y, x, c) order of the last 3 x 3 x 32 activation
  ImageGoalHead preimage, subgoal, focus, flat_reachable;
  // satisfied: slots [f_i | f_j], combos (pred, value) at 2 pred + value.
  // dependency: slots [src f_i | src f_j | tgt f_i | tgt f_j], combos
  //   ((pred_src * 2 + value_src) * P + pred_tgt) * 2 + value_tgt.
  // pooled reachable encoder: slots [f_i | f_j], combos sum_p class_p 3^p of the entity's focus.
  ImageEntityHead satisfied, dependency, reachable;
  DenseMlp reachable_output;  // pooled (h2) -> h2 -> 2
};

// Whether the image evaluator supports a model (images, E = N + N^2, 3^P symbol combinations
// small enough to tabulate).
bool image_net_supports(const models::ModelConfig& config);

// Copies, repacks and tabulates the weights (names and shapes of models/modules.h). Error (one
// line) for a missing or mis-shaped parameter or an unsupported model.
Result<std::shared_ptr<const ImageFastWeights>> make_image_fast_weights(
    const models::ModelConfig& config, const std::vector<models::NamedWeights>& state_dict);

// Batch-1 heads with per-instance scratch and crop cache (not thread-safe; one per worker).
// Output layouts are models::Predictor's.
class ImageFastNet {
 public:
  explicit ImageFastNet(std::shared_ptr<const ImageFastWeights> weights);
  const models::ModelConfig& config() const { return w_->config; }

  // Error: wrong observation shape.
  Status set_state(const envs::Observation& observation);
  void satisfied(std::span<const symbolic::Atom> atoms, std::span<float> logits);   // (K x 2)
  void dependency(std::span<const symbolic::Atom> atoms, std::span<float> logits);  // (K(K-1) x 2)
  void preimage_reachable(std::span<const uint8_t> classes, std::span<float> preimage,
                          std::span<float> reachable);
  void subgoal(std::span<const uint8_t> classes, std::span<float> logits);  // (E x P x 3)
  void focus(std::span<const uint8_t> classes, std::span<float> logits);    // (E x P x 3)

  // The current object features (N x D) and how many crops the last set_state encoded.
  std::span<const float> object_features() const { return objects_; }
  int last_encoded() const { return last_encoded_; }

  // One crop (24 x 24 x 3 uint8) -> D features, no cache.
  void encode_crop(std::span<const uint8_t> crop, std::span<float> out);

 private:
  void goal_head(const ImageGoalHead& head, const std::vector<float>& state_part,
                 std::span<const uint8_t> classes, std::span<float> out);
  // Layers 1.. of an MLP on M rows of layer-0 pre-activations (M x h1), ReLU applied here.
  void finish_rows(const DenseMlp& mlp, int m, std::vector<float>& h0, std::span<float> out);
  // Entity e's share of an entity head's layer 0 from slots [first, first + 2).
  void add_entity(const ImageEntityHead& head, int first_slot, int entity, float* y) const;

  std::shared_ptr<const ImageFastWeights> w_;
  int n_ = 0, d_ = 0, p_ = 0, e_ = 0;
  // Crop bytes -> features; bounded (cleared when full).
  std::unordered_map<std::string, std::vector<float>> cache_;
  int last_encoded_ = 0;
  std::vector<float> objects_;                              // (N x D)
  std::vector<float> sat_parts_, dep_parts_, reach_parts_;  // (N x slots*h1) per entity head
  std::vector<float> pre_state_, subgoal_state_, focus_state_, flat_reach_state_;  // (h1)
  std::vector<float> reach_null_;  // (E x h2) encoder output of each entity with a Null focus
  // Scratch.
  std::vector<float> x0_, col_, act_, h_, g_, rows_h0_;
  std::vector<int> rows_;
};

}  // namespace rpn::planning::learned
