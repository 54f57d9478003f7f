#pragma once
// Checkpoints: one file readable by libtorch (torch::pickle_load) and by Python
// (torch.load(path, weights_only=True), Debian python3-torch 1.13 and PyTorch >= 2.6, whose
// default that is; rpn.torch.load builds the nn.Module). torch.save's zip layout with untagged
// plain dicts; files written before (TorchScript-tagged dicts) still load here. Layout
// (docs/data-format.md "Checkpoints"): a dict
//   {"format": "rpn-checkpoint", "version": 2,
//    "metadata": JSON string (model config, training config, data sha256, git revision, epoch),
//    "checksum": "sha256:<hex>" over the metadata and every tensor (verified on every load),
//    "state_dict": {parameter name: float32 tensor},
//    "optimizer": {"step": int, "exp_avg": {name: tensor}, "exp_avg_sq": {name: tensor}}
//    (optional)}
// Includes torch: for models/, train/ and planning/learned/ only. The torch-free batch-1 API for
// the planner is rpn/models/predictor.h.

#include <torch/types.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "rpn/base/result.h"
#include "rpn/models/model_config.h"
#include "rpn/models/modules.h"

namespace rpn::models {

inline constexpr int kCheckpointVersion = 2;        // written (with a checksum)
inline constexpr int kOldestCheckpointVersion = 1;  // read: version 1 has no checksum (RL-3)

struct CheckpointMeta {
  ModelConfig model;
  nlohmann::json train = nlohmann::json::object();  // TrainOptions as JSON (informational)
  std::string data_sha256;                          // training file
  std::string val_sha256;                           // validation file
  std::string git_revision;
  int epoch = 0;                                    // epochs completed (1-based)
  nlohmann::json extra = nlohmann::json::object();  // trainer state: best epoch, losses, ...

  nlohmann::json to_json() const;
  static Result<CheckpointMeta> from_json(const nlohmann::json& j);
};

// Adam moments by parameter name, and the step count.
struct OptimizerState {
  int64_t step = 0;
  std::map<std::string, torch::Tensor> exp_avg, exp_avg_sq;
};

struct LoadedModel {
  CheckpointMeta meta;
  PlannerNet net{nullptr};
  std::optional<OptimizerState> optimizer;
  std::string file_sha256;  // SHA-256 of the file's bytes as read (provenance without a re-read)
};

// Writes the checkpoint atomically (temporary sibling + rename).
Status save_checkpoint(const std::filesystem::path& path, const CheckpointMeta& meta,
                       PlannerNet& net, const OptimizerState* optimizer = nullptr);

// Reads and checks a checkpoint: the file, format and version, the checksum over its content
// (version 2; a version-1 file loads with a warning on stderr), finite float32 tensors, the
// metadata (sizes within ModelConfig's bounds before anything is allocated), and that the state
// dict has exactly the parameters (names and shapes) of the model its config builds. With
// `expect_kind`, a checkpoint of another kind is refused. Errors are one line naming the file.
Result<LoadedModel> load_checkpoint(const std::filesystem::path& path,
                                    std::optional<ModelKind> expect_kind = std::nullopt);

}  // namespace rpn::models
