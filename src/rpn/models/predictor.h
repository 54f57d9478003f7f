#pragma once
// Batch-1 inference on a trained checkpoint, for the planner (planning/learned). Torch-free
// header (PIMPL): including it costs nothing.
//
// How to call:
//   auto p = rpn::models::Predictor::load("runs/x/best.pt", rpn::models::ModelKind::kRpn);
//   if (!p.ok()) return p.error();                       // one line naming the file and problem
//   RPN_RETURN_IF_ERROR(p->check(*env.domain(), env.observe().shape));  // domain / feature size
//   RPN_RETURN_IF_ERROR(p->set_state(env.observe()));    // once per decision (encodes images)
//   auto sat = p->satisfied(atoms);          // K x 2 logits [not, yes], row k = atoms[k]
//   auto dep = p->dependency(atoms);         // K(K-1) x 2 logits, pairs (r, c), r != c,
//                                            // row-major; "r depends on c"
//   auto reg = p->preimage_reachable(focus); // focus: E*P classes {0 False, 1 True, 2 Null}
//                                            // -> preimage E*P*3 logits, reachable 2 logits
//   auto sg = p->subgoal(classes);           // SS-only (input: the focus) / E2E (the goal)
//   auto fo = p->focus(classes);             // RP-only (input: the current goal)
// Logit layouts are row-major: cell (e, p) class c at (e*P + p)*3 + c. Decisions are argmax with
// ties to class 0 (docs/decisions.md E-4). A Predictor (and its copies, which share state) is not
// thread-safe: load one per thread.
//
// state_dict() exposes the raw weights so a plain-C++ evaluator can copy them; parameter names
// are those of models/modules.h ("preimage.mlp.0.weight" is (out x in), row-major).

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/models/model_config.h"
#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal.h"

namespace rpn::models {

struct CheckpointMeta;  // rpn/models/checkpoint.h

struct NamedWeights {
  std::string name;
  std::vector<int64_t> shape;
  std::vector<float> values;  // row-major
};

class Predictor {
 public:
  // Loads and checks the checkpoint (models/checkpoint.h); with `kind`, refuses other kinds.
  static Result<Predictor> load(const std::filesystem::path& path,
                                std::optional<ModelKind> kind = std::nullopt);

  const ModelConfig& config() const;
  ModelKind kind() const { return config().kind; }
  int epoch() const;  // epochs trained
  // The checkpoint's metadata (training data hashes, revision; include rpn/models/checkpoint.h,
  // a torch header, to read it) and the SHA-256 of the file as loaded.
  const CheckpointMeta& meta() const;
  const std::string& file_sha256() const;

  // Error (one line) when the checkpoint was trained for another domain, sizes or observation.
  Status check(const symbolic::Domain& domain, const std::vector<int64_t>& observation_shape) const;

  // Sets the state the following queries refer to. Error: wrong shape.
  Status set_state(const envs::Observation& observation);

  // Heads (precondition: set_state called; the kind has the head, else an invariant error).
  std::vector<float> satisfied(std::span<const symbolic::Atom> atoms);   // (K x 2)
  std::vector<float> dependency(std::span<const symbolic::Atom> atoms);  // (K(K-1) x 2)
  struct Regression {
    std::vector<float> preimage;  // (E x P x 3)
    std::array<float, 2> reachable{};
  };
  Regression preimage_reachable(std::span<const uint8_t> focus_classes);
  std::vector<float> subgoal(std::span<const uint8_t> classes);  // (E x P x 3)
  std::vector<float> focus(std::span<const uint8_t> classes);    // (E x P x 3)

  std::vector<NamedWeights> state_dict() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace rpn::models
