#include "rpn/models/model_config.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <nlohmann/json.hpp>

namespace rpn::models {

namespace {

constexpr int kImageSize = 24;  // IMAGE_SIZE (rpn_pb.py:12)

// Upper bounds on sizes, checked before anything is allocated (docs/decisions.md RL-4): far above
// any domain we build (grid N = 12, kitchen N = 18; widths 64 .. 256) and low enough that a model
// of maximal sizes still fits in memory.
constexpr int kMaxObjects = 256;             // N
constexpr int kMaxPredicates = 1024;         // P
constexpr int64_t kMaxRowWidth = 1 << 16;    // D of raw observation rows
constexpr int kMaxWidth = 16384;             // every hidden / encoder width
constexpr size_t kMaxHiddenLayers = 16;
constexpr int64_t kMaxLayerWeights = 1 << 28;  // inputs x width of the widest first layer (1 GiB)

std::string shape_text(const std::vector<int64_t>& shape) {
  return fmt::format("({})", fmt::join(shape, " x "));
}

}  // namespace

std::string_view model_kind_name(ModelKind kind) {
  switch (kind) {
    case ModelKind::kRpn:
      return "rpn";
    case ModelKind::kSsOnly:
      return "ss-only";
    case ModelKind::kRpOnly:
      return "rp-only";
    case ModelKind::kE2e:
      return "e2e";
  }
  return "?";
}

Result<ModelKind> parse_model_kind(std::string_view name) {
  for (ModelKind k : {ModelKind::kRpn, ModelKind::kSsOnly, ModelKind::kRpOnly, ModelKind::kE2e}) {
    if (model_kind_name(k) == name) return k;
  }
  return Error{fmt::format("unknown model '{}' (valid: rpn, ss-only, rp-only, e2e)", name)};
}

int ModelConfig::object_features() const {
  if (observation_kind() == ObservationKind::kImages) return image_encoding;
  return observation_shape.size() == 2 ? static_cast<int>(observation_shape[1]) : 0;
}

int ModelConfig::entity_features() const {
  return num_entities == num_objects ? object_features() : 2 * object_features();
}

int64_t ModelConfig::observation_numel() const {
  int64_t n = 1;
  for (int64_t d : observation_shape) n *= d;
  return n;
}

Status ModelConfig::validate() const {
  if (num_objects <= 0 || num_predicates <= 0) {
    return Error{fmt::format("model config: N = {} and P = {} must be positive", num_objects,
                             num_predicates)};
  }
  if (num_objects > kMaxObjects || num_predicates > kMaxPredicates) {
    return Error{fmt::format("model config: N = {} and P = {} exceed the limits {} and {}",
                             num_objects, num_predicates, kMaxObjects, kMaxPredicates)};
  }
  if (num_entities != num_objects && num_entities != num_objects + num_objects * num_objects) {
    return Error{fmt::format("model config: E = {} is neither N = {} nor N + N^2 = {}",
                             num_entities, num_objects, num_objects + num_objects * num_objects)};
  }
  const auto& s = observation_shape;
  if (s.size() != 2 && s.size() != 4) {
    return Error{
        fmt::format("model config: observation shape {} is neither (N x D) nor "
                    "(N x 24 x 24 x 3)",
                    shape_text(s))};
  }
  if (s[0] != num_objects) {
    return Error{fmt::format("model config: observation shape {} has {} rows, expected N = {}",
                             shape_text(s), s[0], num_objects)};
  }
  if (s.size() == 2 && s[1] <= 0) return Error{"model config: empty observation rows"};
  if (s.size() == 2 && s[1] > kMaxRowWidth) {
    return Error{fmt::format("model config: observation rows of {} exceed the limit {}", s[1],
                             kMaxRowWidth)};
  }
  if (s.size() == 4 && (s[1] != kImageSize || s[2] != kImageSize || s[3] != 3)) {
    return Error{fmt::format("model config: image observations must be (N x 24 x 24 x 3), got {}",
                             shape_text(s))};
  }
  if (hidden.empty()) return Error{"model config: no hidden layers"};
  if (hidden.size() > kMaxHiddenLayers) {
    return Error{fmt::format("model config: {} hidden layers exceed the limit {}", hidden.size(),
                             kMaxHiddenLayers)};
  }
  for (int h : hidden) {
    if (h <= 0) return Error{fmt::format("model config: hidden width {} is not positive", h)};
    if (h > kMaxWidth) {
      return Error{fmt::format("model config: hidden width {} exceeds the limit {}", h, kMaxWidth)};
    }
  }
  if (symbol_encoder < 0 || image_encoding <= 0 || reachable_hidden1 <= 0 ||
      reachable_hidden2 <= 0) {
    return Error{"model config: encoder widths must be positive (symbol_encoder >= 0)"};
  }
  for (int w : {symbol_encoder, image_encoding, reachable_hidden1, reachable_hidden2}) {
    if (w > kMaxWidth) {
      return Error{fmt::format("model config: encoder width {} exceeds the limit {}", w, kMaxWidth)};
    }
  }
  // The widest first layer: a flat head's input [objects N*D, goal E*P*3] times its width.
  const int64_t inputs = int64_t{num_objects} * object_features() + int64_t{cells()} * 3;
  const int64_t width = *std::max_element(hidden.begin(), hidden.end());
  if (inputs * width > kMaxLayerWeights) {
    return Error{fmt::format("model config: a first layer of {} x {} weights exceeds the limit {}",
                             inputs, width, kMaxLayerWeights)};
  }
  return ok_status();
}

nlohmann::json ModelConfig::to_json() const {
  nlohmann::json j = {{"kind", model_kind_name(kind)},
          {"domain", domain},
          {"task", task},
          {"num_objects", num_objects},
          {"num_entities", num_entities},
          {"num_predicates", num_predicates},
          {"observation_shape", observation_shape},
          {"hidden", hidden},
          {"symbol_encoder", symbol_encoder},
          {"image_encoding", image_encoding},
          {"pooled_reachable", pooled_reachable},
          {"reachable_hidden1", reachable_hidden1},
          {"reachable_hidden2", reachable_hidden2}};
  // Written only when it departs from the reference, so earlier checkpoints read the same.
  if (!goal_null_input) j["goal_null_input"] = false;
  return j;
}

Result<ModelConfig> ModelConfig::from_json(const nlohmann::json& j) {
  ModelConfig c;
  try {
    if (!j.is_object()) return Error{"model config: expected a JSON object"};
    for (auto it = j.begin(); it != j.end(); ++it) {
      const auto& k = it.key();
      const auto& v = it.value();
      if (k == "kind") {
        auto kind = parse_model_kind(v.get<std::string>());
        if (!kind.ok()) return Error{"model config: " + kind.error().message};
        c.kind = *kind;
      } else if (k == "domain") {
        c.domain = v.get<std::string>();
      } else if (k == "task") {
        c.task = v.get<std::string>();
      } else if (k == "num_objects") {
        c.num_objects = v.get<int>();
      } else if (k == "num_entities") {
        c.num_entities = v.get<int>();
      } else if (k == "num_predicates") {
        c.num_predicates = v.get<int>();
      } else if (k == "observation_shape") {
        c.observation_shape = v.get<std::vector<int64_t>>();
      } else if (k == "hidden") {
        c.hidden = v.get<std::vector<int>>();
      } else if (k == "symbol_encoder") {
        c.symbol_encoder = v.get<int>();
      } else if (k == "image_encoding") {
        c.image_encoding = v.get<int>();
      } else if (k == "pooled_reachable") {
        c.pooled_reachable = v.get<bool>();
      } else if (k == "reachable_hidden1") {
        c.reachable_hidden1 = v.get<int>();
      } else if (k == "reachable_hidden2") {
        c.reachable_hidden2 = v.get<int>();
      } else if (k == "goal_null_input") {
        c.goal_null_input = v.get<bool>();
      } else {
        return Error{fmt::format("model config: unknown key '{}'", k)};
      }
    }
  } catch (const nlohmann::json::exception& e) {
    return Error{fmt::format("model config: wrong field type ({})", e.what())};
  }
  RPN_RETURN_IF_ERROR(c.validate());
  return c;
}

ModelConfig default_model_config(ModelKind kind, std::string domain, std::string task,
                                 int num_objects, int num_entities, int num_predicates,
                                 std::vector<int64_t> observation_shape) {
  ModelConfig c;
  c.kind = kind;
  c.domain = std::move(domain);
  c.task = std::move(task);
  c.num_objects = num_objects;
  c.num_entities = num_entities;
  c.num_predicates = num_predicates;
  c.observation_shape = std::move(observation_shape);
  const bool images = c.observation_kind() == ObservationKind::kImages;
  const int width =
      images ? (kind == ModelKind::kE2e ? 256 : 128) : (kind == ModelKind::kE2e ? 128 : 64);
  c.hidden = {width, width, width};
  c.symbol_encoder = images ? 32 : 0;
  c.image_encoding = 32;
  c.pooled_reachable = images || kind == ModelKind::kRpOnly;
  return c;
}

Status check_compatible(const ModelConfig& trained, std::optional<ModelKind> kind,
                        std::string_view domain, int num_objects, int num_entities,
                        int num_predicates, const std::vector<int64_t>& observation_shape) {
  if (kind.has_value() && *kind != trained.kind) {
    return Error{fmt::format("checkpoint is a '{}' model, expected '{}'",
                             model_kind_name(trained.kind), model_kind_name(*kind))};
  }
  if (trained.domain != domain) {
    return Error{
        fmt::format("checkpoint was trained on domain '{}', not '{}'", trained.domain, domain)};
  }
  if (trained.num_objects != num_objects || trained.num_entities != num_entities ||
      trained.num_predicates != num_predicates) {
    return Error{fmt::format("checkpoint sizes N={} E={} P={} do not match N={} E={} P={}",
                             trained.num_objects, trained.num_entities, trained.num_predicates,
                             num_objects, num_entities, num_predicates)};
  }
  if (trained.observation_shape != observation_shape) {
    return Error{fmt::format("checkpoint observation shape {} does not match {}",
                             shape_text(trained.observation_shape), shape_text(observation_shape))};
  }
  return ok_status();
}

}  // namespace rpn::models
