#include "rpn/models/modules.h"

#include <mutex>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/nn/functional/activation.h>
#include <torch/nn/functional/pooling.h>
#include <torch/utils.h>

#include "rpn/base/check.h"
#include "rpn/models/batch.h"

namespace rpn::models {

namespace {

std::string dims(const torch::Tensor& t) {
  if (!t.defined()) return "(undefined)";
  return fmt::format("({})", fmt::join(t.sizes(), " x "));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// MLP

MlpImpl::MlpImpl(MlpOptions options) : options_(std::move(options)) {
  RPN_CHECK(options_.in > 0 && options_.out > 0, "MLP sizes in={} out={}", options_.in,
            options_.out);
  int prev = options_.in;
  std::vector<int> widths = options_.hidden;
  widths.push_back(options_.out);
  for (size_t i = 0; i < widths.size(); ++i) {
    layers_.push_back(register_module(std::to_string(i), torch::nn::Linear(prev, widths[i])));
    prev = widths[i];
  }
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) {
  RPN_CHECK(x.dim() >= 1 && x.size(-1) == options_.in, "MLP input {} must end in in={}", dims(x),
            options_.in);
  torch::Tensor h = x;
  for (size_t i = 0; i < layers_.size(); ++i) {
    h = layers_[i]->forward(h);
    if (i + 1 < layers_.size() || options_.output_relu) h = torch::relu(h);
  }
  return h;
}

// ---------------------------------------------------------------------------------------------
// Image encoder

ImageEncoderImpl::ImageEncoderImpl(int out) {
  namespace nn = torch::nn;
  conv1_ = register_module("conv1", nn::Conv2d(nn::Conv2dOptions(3, 64, 3).stride(1).padding(1)));
  conv2_ = register_module("conv2", nn::Conv2d(nn::Conv2dOptions(64, 128, 3).stride(1).padding(1)));
  conv3_ = register_module("conv3", nn::Conv2d(nn::Conv2dOptions(128, 32, 3).stride(1).padding(1)));
  fc_ = register_module("fc", nn::Linear(288, out));
}

torch::Tensor ImageEncoderImpl::forward(const torch::Tensor& images) {
  RPN_CHECK(
      images.dim() == 4 && images.size(1) == 3 && images.size(2) == 24 && images.size(3) == 24,
      "image encoder input {} must be (M x 3 x 24 x 24)", dims(images));
  // Channels-last activations let oneDNN's convolutions skip the layout reorders of every call
  // (docs/decisions.md TF-3); the weights stay contiguous (FlatAdam views them) and the values
  // are the same up to float rounding.
  const auto x = images.contiguous(torch::MemoryFormat::ChannelsLast);
  auto h = torch::relu(torch::max_pool2d(conv1_->forward(x), 2, 2));  // (M x 64 x 12 x 12)
  h = torch::relu(torch::max_pool2d(conv2_->forward(h), 2, 2));            // (M x 128 x 6 x 6)
  h = torch::relu(torch::max_pool2d(conv3_->forward(h), 2, 2));            // (M x 32 x 3 x 3)
  return torch::relu(fc_->forward(h.flatten(1)));                          // (M x out)
}

// ---------------------------------------------------------------------------------------------
// Entity features and gathering

torch::Tensor entity_features(const torch::Tensor& objects, int num_entities) {
  RPN_CHECK(objects.dim() == 3, "entity features: objects {} must be (B x N x D)", dims(objects));
  const int64_t b = objects.size(0), n = objects.size(1), d = objects.size(2);
  if (num_entities == n) return objects;
  RPN_CHECK(num_entities == n + n * n, "entity features: E={} is neither N={} nor N+N^2",
            num_entities, n);
  // Unary entity i: [f_i, 0].
  auto unary = torch::cat({objects, torch::zeros_like(objects)}, 2);  // (B x N x 2D)
  // Pair (i, j), i-major: [f_i, f_j].
  auto fi = objects.unsqueeze(2).expand({b, n, n, d});
  auto fj = objects.unsqueeze(1).expand({b, n, n, d});
  auto pairs = torch::cat({fi, fj}, 3).reshape({b, n * n, 2 * d});  // (B x N^2 x 2D)
  return torch::cat({unary, pairs}, 1);                             // (B x E x 2D)
}

torch::Tensor gather_rows(const torch::Tensor& x, const torch::Tensor& idx) {
  RPN_CHECK(x.dim() == 3 && idx.dim() == 1 && idx.size(0) == x.size(0),
            "gather rows: x {} must be (B x E x F) and idx {} (B)", dims(x), dims(idx));
  auto index = idx.view({-1, 1, 1}).expand({x.size(0), 1, x.size(2)});
  return x.gather(1, index).squeeze(1);  // (B x F)
}

// ---------------------------------------------------------------------------------------------
// Heads

torch::Tensor GoalInput::operator()(const torch::Tensor& goal) const {
  if (null_input) return goal;
  return goal * torch::tensor({1.0f, 1.0f, 0.0f}, goal.options());
}

void GoalInput::zero_null_weights(torch::nn::Linear& layer, int first, int cells) const {
  if (null_input) return;
  torch::NoGradGuard no_grad;
  auto cols = torch::arange(cells, torch::kLong) * 3 + (first + 2);
  layer->weight.index_fill_(1, cols, 0.0);
}

GoalHeadImpl::GoalHeadImpl(int object_inputs, int cells, const std::vector<int>& hidden,
                           GoalInput input)
    : object_inputs_(object_inputs), cells_(cells), input_(input) {
  mlp_ = register_module("mlp", Mlp(MlpOptions{object_inputs + 3 * cells, 3 * cells, hidden}));
  input_.zero_null_weights(mlp_->first(), object_inputs, cells);
}

torch::Tensor GoalHeadImpl::forward(const torch::Tensor& objects, const torch::Tensor& goal) {
  const int64_t b = objects.size(0);
  RPN_CHECK(objects.dim() == 3 && objects.size(1) * objects.size(2) == object_inputs_,
            "goal head: objects {} must be (B x N x D) with N*D={}", dims(objects), object_inputs_);
  RPN_CHECK(goal.dim() == 4 && goal.size(0) == b && goal.size(1) * goal.size(2) == cells_ &&
                goal.size(3) == 3,
            "goal head: goal {} must be (B x E x P x 3) with B={} and E*P={}", dims(goal), b,
            cells_);
  auto x = torch::cat({objects.reshape({b, -1}), input_(goal).reshape({b, -1})}, 1);  // (B x ND+3EP)
  return mlp_->forward(x).view(goal.sizes());  // (B x E x P x 3)
}

FlatReachableImpl::FlatReachableImpl(int object_inputs, int cells, const std::vector<int>& hidden,
                                     GoalInput input)
    : object_inputs_(object_inputs), cells_(cells), input_(input) {
  mlp_ = register_module("mlp", Mlp(MlpOptions{object_inputs + 3 * cells, 2, hidden}));
  input_.zero_null_weights(mlp_->first(), object_inputs, cells);
}

torch::Tensor FlatReachableImpl::forward(const torch::Tensor& objects, const torch::Tensor& focus) {
  const int64_t b = objects.size(0);
  RPN_CHECK(objects.dim() == 3 && objects.size(1) * objects.size(2) == object_inputs_,
            "reachable: objects {} must be (B x N x D) with N*D={}", dims(objects), object_inputs_);
  RPN_CHECK(focus.dim() == 4 && focus.size(0) == b && focus.size(1) * focus.size(2) == cells_ &&
                focus.size(3) == 3,
            "reachable: focus {} must be (B x E x P x 3) with B={} and E*P={}", dims(focus), b,
            cells_);
  auto x = torch::cat({objects.reshape({b, -1}), input_(focus).reshape({b, -1})}, 1);
  return mlp_->forward(x);  // (B x 2)
}

PooledReachableImpl::PooledReachableImpl(int entity_features, int num_predicates,
                                         int symbol_encoder, int h1, int h2, GoalInput input)
    : entity_features_(entity_features), num_predicates_(num_predicates), input_(input) {
  int sym = 3 * num_predicates;
  if (symbol_encoder > 0) {
    symbols_ = register_module("symbols", torch::nn::Linear(sym, symbol_encoder));
    input_.zero_null_weights(symbols_, 0, num_predicates);
    sym = symbol_encoder;
  }
  encoder_ = register_module("encoder", Mlp(MlpOptions{entity_features + sym, h2, {h1}, true}));
  if (symbol_encoder == 0) input_.zero_null_weights(encoder_->first(), entity_features, num_predicates);
  output_ = register_module("output", Mlp(MlpOptions{h2, 2, {h2}}));
}

torch::Tensor PooledReachableImpl::forward(const torch::Tensor& entities,
                                           const torch::Tensor& focus) {
  RPN_CHECK(entities.dim() == 3 && entities.size(2) == entity_features_,
            "reachable: entities {} must be (B x E x F) with F={}", dims(entities),
            entity_features_);
  const int64_t b = entities.size(0), e = entities.size(1);
  RPN_CHECK(focus.dim() == 4 && focus.size(0) == b && focus.size(1) == e &&
                focus.size(2) == num_predicates_ && focus.size(3) == 3,
            "reachable: focus {} must be (B x E x P x 3) with B={} E={} P={}", dims(focus), b, e,
            num_predicates_);
  auto sym = input_(focus).reshape({b, e, 3 * num_predicates_});        // (B x E x 3P)
  if (!symbols_.is_empty()) sym = torch::relu(symbols_->forward(sym));  // (B x E x S)
  auto h = encoder_->forward(torch::cat({entities, sym}, 2));           // (B x E x h2)
  return output_->forward(std::get<0>(h.max(1)));                       // (B x 2)
}

AtomHeadImpl::AtomHeadImpl(int entity_inputs, int symbols, int symbol_encoder,
                           const std::vector<int>& hidden)
    : entity_inputs_(entity_inputs), symbols_in_(symbols) {
  int sym = symbols;
  if (symbol_encoder > 0) {
    encoder_ = register_module("encoder", torch::nn::Linear(symbols, symbol_encoder));
    sym = symbol_encoder;
  }
  mlp_ = register_module("mlp", Mlp(MlpOptions{entity_inputs + sym, 2, hidden}));
}

torch::Tensor AtomHeadImpl::forward(const torch::Tensor& entities, const torch::Tensor& symbols) {
  RPN_CHECK(entities.dim() == 2 && entities.size(1) == entity_inputs_,
            "atom head: entity features {} must be (B x {})", dims(entities), entity_inputs_);
  RPN_CHECK(
      symbols.dim() == 2 && symbols.size(0) == entities.size(0) && symbols.size(1) == symbols_in_,
      "atom head: symbols {} must be (B x {}) with B={}", dims(symbols), symbols_in_,
      entities.size(0));
  auto sym = encoder_.is_empty() ? symbols : torch::relu(encoder_->forward(symbols));
  return mlp_->forward(torch::cat({entities, sym}, 1));  // (B x 2)
}

// ---------------------------------------------------------------------------------------------
// PlannerNet

PlannerNetImpl::PlannerNetImpl(ModelConfig config) : config_(std::move(config)) {
  const auto st = config_.validate();
  RPN_CHECK(st.ok(), "{}", st.ok() ? "" : st.error().message);
  const int n = config_.num_objects, p = config_.num_predicates, cells = config_.cells();
  const int d = config_.object_features(), f = config_.entity_features();
  const int objects_in = n * d;
  const auto& hidden = config_.hidden;
  const GoalInput in{config_.goal_null_input};
  if (config_.observation_kind() == ObservationKind::kImages) {
    encoder_ = register_module("encoder", ImageEncoder(config_.image_encoding));
  }
  auto reachable = [&] {
    if (config_.pooled_reachable) {
      pooled_reachable_ = register_module(
          "reachable", PooledReachable(f, p, config_.symbol_encoder, config_.reachable_hidden1,
                                       config_.reachable_hidden2, in));
    } else {
      flat_reachable_ = register_module("reachable", FlatReachable(objects_in, cells, hidden, in));
    }
  };
  auto atom_heads = [&] {
    satisfied_ = register_module("satisfied", AtomHead(f, 2 * p, config_.symbol_encoder, hidden));
    dependency_ =
        register_module("dependency", AtomHead(2 * f, 4 * p, config_.symbol_encoder, hidden));
  };
  switch (config_.kind) {
    case ModelKind::kRpn:
      preimage_ = register_module("preimage", GoalHead(objects_in, cells, hidden, in));
      reachable();
      atom_heads();
      break;
    case ModelKind::kSsOnly:
      subgoal_ = register_module("subgoal", GoalHead(objects_in, cells, hidden, in));
      atom_heads();
      break;
    case ModelKind::kRpOnly:
      focus_ = register_module("focus", GoalHead(objects_in, cells, hidden, in));
      preimage_ = register_module("preimage", GoalHead(objects_in, cells, hidden, in));
      reachable();
      break;
    case ModelKind::kE2e:
      subgoal_ = register_module("subgoal", GoalHead(objects_in, cells, hidden, in));
      break;
  }
}

Features PlannerNetImpl::encode(const torch::Tensor& states) {
  const int n = config_.num_objects;
  Features f;
  if (config_.observation_kind() == ObservationKind::kImages) {
    RPN_CHECK(states.dim() == 5 && states.size(1) == n && states.size(2) == 3 &&
                  states.size(3) == 24 && states.size(4) == 24,
              "encode: states {} must be (B x N x 3 x 24 x 24) with N={}", dims(states), n);
    const int64_t b = states.size(0);
    // time_distributed: one encoder over all B*N crops.
    f.objects = encoder_->forward(states.reshape({b * n, 3, 24, 24})).view({b, n, -1});
  } else {
    RPN_CHECK(
        states.dim() == 3 && states.size(1) == n && states.size(2) == config_.object_features(),
        "encode: states {} must be (B x N x D) with N={} D={}", dims(states), n,
        config_.object_features());
    f.objects = states;
  }
  f.entities = entity_features(f.objects, config_.num_entities);  // (B x E x F)
  return f;
}

Features PlannerNetImpl::encode_crops(const torch::Tensor& crops, const torch::Tensor& crop_index) {
  RPN_CHECK(config_.observation_kind() == ObservationKind::kImages,
            "encode: a crop table needs an image model, not one on raw (N x D) states");
  RPN_CHECK(crops.dim() == 4 && crops.size(1) == 3 && crops.size(2) == 24 && crops.size(3) == 24,
            "encode: crops {} must be (U x 3 x 24 x 24)", dims(crops));
  check_crop_index(crop_index, crops.size(0));  // before the encoder runs
  return gather_embeddings(embed_crops(crops), crop_index);
}

torch::Tensor PlannerNetImpl::embed_crops(const torch::Tensor& crops) {
  RPN_CHECK(config_.observation_kind() == ObservationKind::kImages,
            "embed_crops: needs an image model, not one on raw (N x D) states");
  return encoder_->forward(crops);  // (U x out)
}

void PlannerNetImpl::check_crop_index(const torch::Tensor& crop_index, int64_t u) const {
  const int n = config_.num_objects;
  RPN_CHECK(crop_index.dim() == 2 && crop_index.size(1) == n &&
                crop_index.scalar_type() == torch::kInt64,
            "encode: crop_index {} must be (B x N) int64 with N={}", dims(crop_index), n);
  if (crop_index.numel() > 0) {
    const auto [lo, hi] = torch::aminmax(crop_index);
    RPN_CHECK(lo.item<int64_t>() >= 0 && hi.item<int64_t>() < u,
              "encode: crop_index values [{}, {}] outside [0, U={})", lo.item<int64_t>(),
              hi.item<int64_t>(), u);
  }
}

Features PlannerNetImpl::gather_embeddings(const torch::Tensor& embeddings,
                                           const torch::Tensor& crop_index) {
  const int64_t b = crop_index.size(0);
  Features f;
  f.objects = embeddings.index_select(0, crop_index.reshape({-1}))
                  .view({b, config_.num_objects, -1});                    // (B x N x out)
  f.entities = entity_features(f.objects, config_.num_entities);  // (B x E x F)
  return f;
}

Features PlannerNetImpl::encode(const Batch& batch) {
  if (batch.crop_index.defined() && batch.crop_embeddings.defined()) {
    RPN_CHECK(batch.crops.defined() && batch.crop_embeddings.dim() == 2 &&
                  batch.crop_embeddings.size(0) == batch.crops.size(0),
              "encode: crop_embeddings {} must be (U x D), one row per crop",
              dims(batch.crop_embeddings));
    check_crop_index(batch.crop_index, batch.crop_embeddings.size(0));
    return gather_embeddings(batch.crop_embeddings, batch.crop_index);
  }
  if (batch.crop_index.defined()) return encode_crops(batch.crops, batch.crop_index);
  return encode(batch.states);
}

torch::Tensor PlannerNetImpl::preimage(const Features& f, const torch::Tensor& focus) {
  RPN_CHECK(has_preimage(), "the {} model has no preimage head", model_kind_name(config_.kind));
  return preimage_->forward(f.objects, focus);
}

torch::Tensor PlannerNetImpl::reachable(const Features& f, const torch::Tensor& focus) {
  RPN_CHECK(has_reachable(), "the {} model has no reachable head", model_kind_name(config_.kind));
  if (!pooled_reachable_.is_empty()) return pooled_reachable_->forward(f.entities, focus);
  return flat_reachable_->forward(f.objects, focus);
}

torch::Tensor PlannerNetImpl::subgoal(const Features& f, const torch::Tensor& goal) {
  RPN_CHECK(has_subgoal(), "the {} model has no subgoal head", model_kind_name(config_.kind));
  return subgoal_->forward(f.objects, goal);
}

torch::Tensor PlannerNetImpl::focus(const Features& f, const torch::Tensor& goal) {
  RPN_CHECK(has_focus(), "the {} model has no focus head", model_kind_name(config_.kind));
  return focus_->forward(f.objects, goal);
}

torch::Tensor PlannerNetImpl::satisfied(const Features& f, const torch::Tensor& entity,
                                        const torch::Tensor& symbols) {
  RPN_CHECK(has_satisfied(), "the {} model has no satisfied head", model_kind_name(config_.kind));
  return satisfied_->forward(gather_rows(f.entities, entity), symbols);
}

torch::Tensor PlannerNetImpl::dependency(const Features& f, const torch::Tensor& src,
                                         const torch::Tensor& tgt, const torch::Tensor& symbols) {
  RPN_CHECK(has_dependency(), "the {} model has no dependency head", model_kind_name(config_.kind));
  auto pair = torch::cat({gather_rows(f.entities, src), gather_rows(f.entities, tgt)}, 1);
  return dependency_->forward(pair, symbols);
}

Outputs PlannerNetImpl::forward(const Batch& batch) {
  Features f = encode(batch);
  Outputs out;
  switch (config_.kind) {
    case ModelKind::kRpn:
      out.preimage = preimage(f, batch.focus);
      out.reachable = reachable(f, batch.focus);
      out.satisfied = satisfied(f, batch.sat_entity, batch.sat_symbols);
      out.dependency = dependency(f, batch.dep_src, batch.dep_tgt, batch.dep_symbols);
      break;
    case ModelKind::kSsOnly:
      out.subgoal = subgoal(f, batch.focus);
      out.satisfied = satisfied(f, batch.sat_entity, batch.sat_symbols);
      out.dependency = dependency(f, batch.dep_src, batch.dep_tgt, batch.dep_symbols);
      break;
    case ModelKind::kRpOnly:
      out.focus = focus(f, batch.goal);
      out.preimage = preimage(f, batch.focus);
      out.reachable = reachable(f, batch.focus);
      break;
    case ModelKind::kE2e:
      out.subgoal = subgoal(f, batch.goal);
      break;
  }
  return out;
}

PlannerNet make_planner_net(const ModelConfig& config, std::optional<uint64_t> seed) {
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  if (seed) torch::manual_seed(*seed);
  return PlannerNet(config);
}

}  // namespace rpn::models
