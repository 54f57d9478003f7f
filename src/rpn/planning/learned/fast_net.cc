#include "rpn/planning/learned/fast_net.h"

#include <fmt/format.h>

#include <algorithm>

#include "rpn/base/check.h"

namespace rpn::planning::learned {

namespace {

// y += x * row for a row of `out` floats.
inline void axpy(float x, const float* row, float* y, int out) {
  for (int o = 0; o < out; ++o) y[o] += x * row[o];
}
inline void add_row(const float* row, float* y, int out) {
  for (int o = 0; o < out; ++o) y[o] += row[o];
}

}  // namespace

WeightMap weight_map(const std::vector<models::NamedWeights>& state_dict) {
  WeightMap w;
  for (const auto& p : state_dict) w[p.name] = &p;
  return w;
}

Result<DenseMlp> read_dense_mlp(const WeightMap& w, const std::string& prefix, bool output_relu) {
  DenseMlp mlp;
  mlp.output_relu = output_relu;
  for (int i = 0;; ++i) {
    auto wi = w.find(fmt::format("{}.{}.weight", prefix, i));
    auto bi = w.find(fmt::format("{}.{}.bias", prefix, i));
    if (wi == w.end()) break;
    if (bi == w.end()) return Error{fmt::format("checkpoint: '{}.{}.bias' is missing", prefix, i)};
    const auto& W = *wi->second;
    const auto& B = *bi->second;
    if (W.shape.size() != 2 || B.shape.size() != 1 || B.shape[0] != W.shape[0]) {
      return Error{fmt::format("checkpoint: '{}.{}' has mis-shaped weights", prefix, i)};
    }
    DenseLayer layer;
    layer.out = static_cast<int>(W.shape[0]);
    layer.in = static_cast<int>(W.shape[1]);
    if (!mlp.layers.empty() && mlp.layers.back().out != layer.in) {
      return Error{fmt::format("checkpoint: '{}.{}' input {} does not follow {}", prefix, i,
                               layer.in, mlp.layers.back().out)};
    }
    // (out x in) row-major -> (in x out).
    layer.wt.resize(static_cast<size_t>(layer.in) * layer.out);
    for (int o = 0; o < layer.out; ++o) {
      for (int j = 0; j < layer.in; ++j) {
        layer.wt[static_cast<size_t>(j) * layer.out + o] =
            W.values[static_cast<size_t>(o) * layer.in + j];
      }
    }
    layer.bias = B.values;
    mlp.layers.push_back(std::move(layer));
  }
  if (mlp.layers.empty()) return Error{fmt::format("checkpoint: no '{}.0.weight'", prefix)};
  return mlp;
}

bool fast_net_supports(const models::ModelConfig& c) {
  return c.observation_kind() == models::ObservationKind::kRawRows && c.symbol_encoder == 0 &&
         c.num_entities == c.num_objects;
}

Result<std::shared_ptr<const FastWeights>> make_fast_weights(
    const models::ModelConfig& config, const std::vector<models::NamedWeights>& state_dict) {
  if (!fast_net_supports(config)) {
    return Error{"the plain-C++ evaluator supports raw-row models without symbol encoders only"};
  }
  const WeightMap w = weight_map(state_dict);
  auto fw = std::make_shared<FastWeights>();
  fw->config = config;
  const int n = config.num_objects, d = config.object_features(), p = config.num_predicates;
  const int cells = config.cells();
  const int goal_in = n * d + 3 * cells;
  auto head = [&](DenseMlp& dst, const char* name, int in, int out) -> Status {
    auto m = read_dense_mlp(w, name, false);
    if (!m.ok()) return m.error();
    if (m->in() != in || m->out() != out) {
      return Error{fmt::format("checkpoint: head '{}' is {} -> {}, expected {} -> {}", name,
                               m->in(), m->out(), in, out)};
    }
    dst = std::move(*m);
    return ok_status();
  };
  using K = models::ModelKind;
  const K kind = config.kind;
  if (kind == K::kRpn || kind == K::kRpOnly) {
    RPN_RETURN_IF_ERROR(head(fw->preimage, "preimage.mlp", goal_in, 3 * cells));
    if (config.pooled_reachable) {
      auto enc = read_dense_mlp(w, "reachable.encoder", true);
      if (!enc.ok()) return enc.error();
      auto out = read_dense_mlp(w, "reachable.output", false);
      if (!out.ok()) return out.error();
      if (enc->in() != d + 3 * p || out->in() != enc->out() || out->out() != 2) {
        return Error{"checkpoint: pooled reachable head has unexpected sizes"};
      }
      fw->reachable_encoder = std::move(*enc);
      fw->reachable_output = std::move(*out);
    } else {
      RPN_RETURN_IF_ERROR(head(fw->reachable, "reachable.mlp", goal_in, 2));
    }
  }
  if (kind == K::kRpn || kind == K::kSsOnly) {
    RPN_RETURN_IF_ERROR(head(fw->satisfied, "satisfied.mlp", d + 2 * p, 2));
    RPN_RETURN_IF_ERROR(head(fw->dependency, "dependency.mlp", 2 * d + 4 * p, 2));
  }
  if (kind == K::kSsOnly || kind == K::kE2e) {
    RPN_RETURN_IF_ERROR(head(fw->subgoal, "subgoal.mlp", goal_in, 3 * cells));
  }
  if (kind == K::kRpOnly) RPN_RETURN_IF_ERROR(head(fw->focus, "focus.mlp", goal_in, 3 * cells));
  return std::shared_ptr<const FastWeights>(std::move(fw));
}

FastNet::FastNet(std::shared_ptr<const FastWeights> weights) : w_(std::move(weights)) {
  RPN_CHECK(w_ != nullptr, "FastNet without weights");
  n_ = w_->config.num_objects;
  d_ = w_->config.object_features();
  p_ = w_->config.num_predicates;
  e_ = w_->config.num_entities;
  row_active_.resize(static_cast<size_t>(n_));
}

void FastNet::state_part(const DenseMlp& mlp, std::vector<float>& out) const {
  const DenseLayer& l0 = mlp.layers.front();
  out = l0.bias;
  for (int j : active_) add_row(&l0.wt[static_cast<size_t>(j) * l0.out], out.data(), l0.out);
}

Status FastNet::set_state(const envs::Observation& obs) {
  const auto& c = w_->config;
  if (obs.shape != c.observation_shape ||
      static_cast<int64_t>(obs.data.size()) != c.observation_numel()) {
    return Error{fmt::format("observation of {} values does not match the checkpoint's shape",
                             obs.data.size())};
  }
  // Active inputs: the 0/1 feature rows are sparse.
  active_.clear();
  for (int o = 0; o < n_; ++o) {
    auto& ra = row_active_[static_cast<size_t>(o)];
    ra.clear();
    for (int j = 0; j < d_; ++j) {
      const uint8_t v = obs.data[static_cast<size_t>(o) * d_ + j];
      RPN_CHECK(v <= 1, "raw observation value {} is not 0/1", v);
      if (v != 0) {
        ra.push_back(j);
        active_.push_back(o * d_ + j);
      }
    }
  }
  // The state's share of every goal head's first layer.
  if (!w_->preimage.empty()) state_part(w_->preimage, pre_state_);
  if (!w_->reachable.empty()) state_part(w_->reachable, reach_state_);
  if (!w_->subgoal.empty()) state_part(w_->subgoal, subgoal_state_);
  if (!w_->focus.empty()) state_part(w_->focus, focus_state_);
  if (!w_->reachable_encoder.empty()) {
    // Pooled reachable: each entity row's share of the encoder's first layer.
    const DenseLayer& l0 = w_->reachable_encoder.layers.front();
    enc_state_.assign(static_cast<size_t>(e_) * l0.out, 0.0f);
    for (int e = 0; e < e_; ++e) {
      float* y = &enc_state_[static_cast<size_t>(e) * l0.out];
      std::copy(l0.bias.begin(), l0.bias.end(), y);
      for (int j : row_active_[static_cast<size_t>(e)]) {
        add_row(&l0.wt[static_cast<size_t>(j) * l0.out], y, l0.out);
      }
    }
  }
  return ok_status();
}

void FastNet::finish(const DenseMlp& mlp, std::vector<float>& h0, std::span<float> out) {
  const size_t nl = mlp.layers.size();
  auto relu = [](std::vector<float>& v) {
    for (float& x : v) x = x > 0.0f ? x : 0.0f;
  };
  if (nl == 1) {
    if (mlp.output_relu) relu(h0);
    std::copy(h0.begin(), h0.end(), out.begin());
    return;
  }
  relu(h0);
  std::vector<float>* x = &h0;
  for (size_t li = 1; li < nl; ++li) {
    const DenseLayer& l = mlp.layers[li];
    const bool last = li + 1 == nl;
    std::vector<float>& y = (x == &h_) ? g_ : h_;
    y.assign(l.bias.begin(), l.bias.end());
    for (int i = 0; i < l.in; ++i) {
      const float xi = (*x)[static_cast<size_t>(i)];
      if (xi != 0.0f) axpy(xi, &l.wt[static_cast<size_t>(i) * l.out], y.data(), l.out);
    }
    if (!last || mlp.output_relu) relu(y);
    x = &y;
  }
  RPN_CHECK(out.size() == x->size(), "head output {} != {}", out.size(), x->size());
  std::copy(x->begin(), x->end(), out.begin());
}

void FastNet::goal_head(const DenseMlp& mlp, const std::vector<float>& state_part,
                        std::span<const uint8_t> classes, std::span<float> out) {
  const int cells = e_ * p_;
  RPN_CHECK(static_cast<int>(classes.size()) == cells, "goal classes {} != E*P {}", classes.size(),
            cells);
  const DenseLayer& l0 = mlp.layers.front();
  std::vector<float> h0 = state_part;  // (h1)
  const int base = n_ * d_;
  for (int c = 0; c < cells; ++c) {
    const int k = classes[static_cast<size_t>(c)];
    RPN_CHECK(k <= 2, "goal class {} is not 0, 1 or 2", k);
    add_row(&l0.wt[static_cast<size_t>(base + 3 * c + k) * l0.out], h0.data(), l0.out);
  }
  finish(mlp, h0, out);
}

void FastNet::satisfied(std::span<const symbolic::Atom> atoms, std::span<float> logits) {
  const DenseMlp& mlp = w_->satisfied;
  RPN_CHECK(!mlp.empty(), "this model has no satisfied head");
  RPN_CHECK(logits.size() == 2 * atoms.size(), "satisfied: {} logits for {} atoms", logits.size(),
            atoms.size());
  const DenseLayer& l0 = mlp.layers.front();
  for (size_t k = 0; k < atoms.size(); ++k) {
    const auto& a = atoms[k];
    RPN_CHECK(a.entity >= 0 && a.entity < e_ && a.predicate >= 0 && a.predicate < p_,
              "atom outside the model");
    // [entity row (D), value (P), mask (P)]
    std::vector<float> h0 = l0.bias;
    for (int j : row_active_[static_cast<size_t>(a.entity)]) {
      add_row(&l0.wt[static_cast<size_t>(j) * l0.out], h0.data(), l0.out);
    }
    if (a.value) add_row(&l0.wt[static_cast<size_t>(d_ + a.predicate) * l0.out], h0.data(), l0.out);
    add_row(&l0.wt[static_cast<size_t>(d_ + p_ + a.predicate) * l0.out], h0.data(), l0.out);
    finish(mlp, h0, logits.subspan(2 * k, 2));
  }
}

void FastNet::dependency(std::span<const symbolic::Atom> atoms, std::span<float> logits) {
  const DenseMlp& mlp = w_->dependency;
  RPN_CHECK(!mlp.empty(), "this model has no dependency head");
  const size_t k = atoms.size();
  RPN_CHECK(logits.size() == 2 * k * (k > 0 ? k - 1 : 0), "dependency: {} logits for {} atoms",
            logits.size(), k);
  const DenseLayer& l0 = mlp.layers.front();
  // Per atom, its share of layer 0 as the source and as the target (rows + symbols).
  std::vector<float> src(k * l0.out, 0.0f), tgt(k * l0.out, 0.0f);
  const int sym = 2 * d_;
  for (size_t i = 0; i < k; ++i) {
    const auto& a = atoms[i];
    float* s = &src[i * l0.out];
    float* t = &tgt[i * l0.out];
    for (int j : row_active_[static_cast<size_t>(a.entity)]) {
      add_row(&l0.wt[static_cast<size_t>(j) * l0.out], s, l0.out);
      add_row(&l0.wt[static_cast<size_t>(d_ + j) * l0.out], t, l0.out);
    }
    // [value_src (P), mask_src (P), value_tgt (P), mask_tgt (P)]
    if (a.value) add_row(&l0.wt[static_cast<size_t>(sym + a.predicate) * l0.out], s, l0.out);
    add_row(&l0.wt[static_cast<size_t>(sym + p_ + a.predicate) * l0.out], s, l0.out);
    if (a.value)
      add_row(&l0.wt[static_cast<size_t>(sym + 2 * p_ + a.predicate) * l0.out], t, l0.out);
    add_row(&l0.wt[static_cast<size_t>(sym + 3 * p_ + a.predicate) * l0.out], t, l0.out);
  }
  size_t row = 0;
  std::vector<float> h0(static_cast<size_t>(l0.out));
  for (size_t r = 0; r < k; ++r) {
    for (size_t c = 0; c < k; ++c) {
      if (r == c) continue;
      for (int o = 0; o < l0.out; ++o) {
        h0[static_cast<size_t>(o)] =
            l0.bias[static_cast<size_t>(o)] + src[r * l0.out + o] + tgt[c * l0.out + o];
      }
      finish(mlp, h0, logits.subspan(2 * row, 2));
      ++row;
    }
  }
}

void FastNet::preimage_reachable(std::span<const uint8_t> classes, std::span<float> preimage,
                                 std::span<float> reachable) {
  RPN_CHECK(!w_->preimage.empty(), "this model has no preimage head");
  goal_head(w_->preimage, pre_state_, classes, preimage);
  if (!w_->reachable.empty()) {
    goal_head(w_->reachable, reach_state_, classes, reachable);
    return;
  }
  // Pooled reachable: per entity [row, focus one-hot (3P)] -> encoder, max over entities, output.
  const DenseMlp& enc = w_->reachable_encoder;
  RPN_CHECK(!enc.empty(), "this model has no reachable head");
  const DenseLayer& l0 = enc.layers.front();
  std::vector<float> pooled;
  std::vector<float> he(static_cast<size_t>(enc.out()));
  for (int e = 0; e < e_; ++e) {
    std::vector<float> h0(enc_state_.begin() + static_cast<ptrdiff_t>(e) * l0.out,
                          enc_state_.begin() + static_cast<ptrdiff_t>(e + 1) * l0.out);
    for (int p = 0; p < p_; ++p) {
      const int k = classes[static_cast<size_t>(e * p_ + p)];
      add_row(&l0.wt[static_cast<size_t>(d_ + 3 * p + k) * l0.out], h0.data(), l0.out);
    }
    finish(enc, h0, he);
    if (e == 0) {
      pooled = he;
    } else {
      for (size_t i = 0; i < he.size(); ++i) pooled[i] = std::max(pooled[i], he[i]);
    }
  }
  // Output MLP from the pooled vector: its layer 0 is dense.
  const DenseMlp& out = w_->reachable_output;
  const DenseLayer& o0 = out.layers.front();
  std::vector<float> h0 = o0.bias;
  for (int i = 0; i < o0.in; ++i) {
    if (pooled[static_cast<size_t>(i)] != 0.0f) {
      axpy(pooled[static_cast<size_t>(i)], &o0.wt[static_cast<size_t>(i) * o0.out], h0.data(),
           o0.out);
    }
  }
  finish(out, h0, reachable);
}

void FastNet::subgoal(std::span<const uint8_t> classes, std::span<float> logits) {
  RPN_CHECK(!w_->subgoal.empty(), "this model has no subgoal head");
  goal_head(w_->subgoal, subgoal_state_, classes, logits);
}

void FastNet::focus(std::span<const uint8_t> classes, std::span<float> logits) {
  RPN_CHECK(!w_->focus.empty(), "this model has no focus head");
  goal_head(w_->focus, focus_state_, classes, logits);
}

}  // namespace rpn::planning::learned
