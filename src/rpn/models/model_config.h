#pragma once
// What a planner network is built from: the model kind and the sizes of its domain and dataset.
// Torch-free, so the CLI, the planner and checkpoint metadata can share it.
//
// Every layer size derives from (N, E, P) of the domain and the dataset's observation shape
// (docs/decisions.md T-9); only the free hyperparameters (hidden widths, encoder widths) are
// configurable, and their defaults follow the reference configs:
//   raw object rows (grid, observation N x n_in):  hidden [64,64,64], E2E [128,128,128],
//     satisfied/dependency take the raw symbols, RPN reachable is a flat MLP, RP-only reachable
//     is per-entity 128 -> 64, max over entities, 64 -> 2;
//   images (kitchen, observation N x 24 x 24 x 3): ImageEncoder -> 32 per object, entity features
//     [f_i, f_j] (2D), hidden [128,128,128], E2E [256,256,256], 32-d symbol encoders, pooled
//     ReachableNet for RPN and RP-only.

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/base/result.h"

namespace rpn::models {

enum class ModelKind : uint8_t {
  kRpn,     // BCBP / VBP: preimage, reachable, satisfied, dependency
  kSsOnly,  // GreedyBP: subgoal (from the focus), satisfied, dependency
  kRpOnly,  // MonoBP: focus (from the goal), preimage, pooled reachable
  kE2e,     // BCSubGoal / VSG: subgoal from the full goal
};

// "rpn", "ss-only", "rp-only", "e2e".
std::string_view model_kind_name(ModelKind kind);
// Error names the valid kinds.
Result<ModelKind> parse_model_kind(std::string_view name);

// How object observations become per-object features.
enum class ObservationKind : uint8_t {
  kRawRows,  // (N x D) 0/1 rows used directly as features (grid)
  kImages,   // (N x 24 x 24 x 3) RGB crops through the shared ImageEncoder (kitchen)
};

struct ModelConfig {
  ModelKind kind = ModelKind::kRpn;
  std::string domain;                      // "doorkey"; checked when a checkpoint is loaded
  std::string task;                        // training task, informational ("doorkey-d2")
  int num_objects = 0;                     // N
  int num_entities = 0;                    // E: N (objects only) or N + N*N (with pairs)
  int num_predicates = 0;                  // P
  std::vector<int64_t> observation_shape;  // per sample: (N x D) or (N x 24 x 24 x 3)
  std::vector<int> hidden;                 // MLP hidden widths (heads of T-9)
  int symbol_encoder = 0;                  // 0: raw symbols; > 0: Linear+ReLU symbol encoders
  int image_encoding = 32;                 // ImageEncoder output width (images only)
  bool pooled_reachable = false;           // per-entity + max reachable (ReachableNet)
  int reachable_hidden1 = 128;             // pooled reachable widths (hard-coded in the reference)
  int reachable_hidden2 = 64;
  // Whether goal one-hots feed their Null channel (the reference, the default) or 0 there (an
  // option, docs/decisions.md T-12; measured, not better).
  bool goal_null_input = true;

  ObservationKind observation_kind() const {
    return observation_shape.size() == 4 ? ObservationKind::kImages : ObservationKind::kRawRows;
  }
  // D: per-object feature width (raw row width, or the image encoding).
  int object_features() const;
  // F: per-entity feature width: D when E = N, 2D when pairs exist.
  int entity_features() const;
  int cells() const { return num_entities * num_predicates; }  // E*P
  int64_t observation_numel() const;

  // Checks the sizes against each other (E = N or N + N^2, shape rank 2 or 4 with N rows,
  // images 24 x 24 x 3, positive widths).
  Status validate() const;

  nlohmann::json to_json() const;
  static Result<ModelConfig> from_json(const nlohmann::json& j);
};

// The defaults above for a kind, domain sizes and an observation shape.
ModelConfig default_model_config(ModelKind kind, std::string domain, std::string task,
                                 int num_objects, int num_entities, int num_predicates,
                                 std::vector<int64_t> observation_shape);

// One line naming the first mismatch between what a checkpoint was trained for and what the
// caller needs (kind, domain, N, E, P, observation shape), or ok.
Status check_compatible(const ModelConfig& trained, std::optional<ModelKind> kind,
                        std::string_view domain, int num_objects, int num_entities,
                        int num_predicates, const std::vector<int64_t>& observation_shape);

}  // namespace rpn::models
