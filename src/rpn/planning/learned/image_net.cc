#include "rpn/planning/learned/image_net.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "rpn/base/check.h"
#include "rpn/planning/learned/kernels.h"

namespace rpn::planning::learned {

namespace {

constexpr int kCropBytes = kImageCrop * kImageCrop * 3;  // (24 x 24 x 3) uint8
constexpr size_t kMaxCachedCrops = 4096;  // per instance; the cache is cleared when full

void relu(float* v, size_t n) {
  for (size_t i = 0; i < n; ++i) v[i] = v[i] > 0.0f ? v[i] : 0.0f;
}

}  // namespace

ImageFastNet::ImageFastNet(std::shared_ptr<const ImageFastWeights> weights)
    : w_(std::move(weights)) {
  RPN_CHECK(w_ != nullptr, "ImageFastNet without weights");
  n_ = w_->config.num_objects;
  d_ = w_->config.object_features();
  p_ = w_->config.num_predicates;
  e_ = w_->config.num_entities;
  objects_.resize(static_cast<size_t>(n_) * d_);
}

namespace {

// 3x3 / pad 1 convolution of a zero-padded ((h+2) x (w+2) x Cin) input, then 2x2 max pool and
// ReLU into `out`: ((h/2 + 2) x (w/2 + 2) x Cout) zero-padded when `pad_out`, else
// (h/2 x w/2 x Cout).
void conv_pool_relu(const ConvLayer& l, int h, int w, const float* in, std::vector<float>& col,
                    std::vector<float>& act, float* out, bool pad_out) {
  const int cin = l.cin, cout = l.cout, k = 9 * cin;
  // im2col: row (y*w + x) = the 3 x 3 x Cin window around (y, x).
  col.resize(static_cast<size_t>(h) * w * k);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float* row = &col[(static_cast<size_t>(y) * w + x) * k];
      for (int ky = 0; ky < 3; ++ky) {
        for (int kx = 0; kx < 3; ++kx) {
          std::memcpy(row + (ky * 3 + kx) * cin,
                      in + (static_cast<size_t>(y + ky) * (w + 2) + (x + kx)) * cin,
                      sizeof(float) * static_cast<size_t>(cin));
        }
      }
    }
  }
  act.resize(static_cast<size_t>(h) * w * cout);
  kernels::gemm(h * w, cout, k, col.data(), k, l.wt.data(), cout, l.bias.data(), act.data(), cout,
                false);
  // 2x2 max pool, ReLU.
  const int oh = h / 2, ow = w / 2, pad = pad_out ? 1 : 0, ostride = ow + 2 * pad;
  if (pad_out) {
    std::fill(out, out + static_cast<size_t>(oh + 2) * (ow + 2) * cout, 0.0f);
  }
  for (int y = 0; y < oh; ++y) {
    for (int x = 0; x < ow; ++x) {
      const float* a = &act[(static_cast<size_t>(2 * y) * w + 2 * x) * cout];
      const float* b = a + cout;
      const float* c = a + static_cast<size_t>(w) * cout;
      const float* d = c + cout;
      float* o = out + (static_cast<size_t>(y + pad) * ostride + (x + pad)) * cout;
      for (int ch = 0; ch < cout; ++ch) {
        const float m = std::max(std::max(a[ch], b[ch]), std::max(c[ch], d[ch]));
        o[ch] = m > 0.0f ? m : 0.0f;
      }
    }
  }
}

}  // namespace

void ImageFastNet::encode_crop(std::span<const uint8_t> crop, std::span<float> out) {
  RPN_CHECK(crop.size() == static_cast<size_t>(kCropBytes) && out.size() == static_cast<size_t>(d_),
            "encode_crop: {} bytes -> {} features", crop.size(), out.size());
  const auto& w = *w_;
  // (24 x 24 x 3) uint8 -> zero-padded (26 x 26 x 3) floats in [0, 1].
  x0_.assign(static_cast<size_t>(kImageCrop + 2) * (kImageCrop + 2) * 3, 0.0f);
  for (int y = 0; y < kImageCrop; ++y) {
    for (int x = 0; x < kImageCrop; ++x) {
      for (int c = 0; c < 3; ++c) {
        x0_[(static_cast<size_t>(y + 1) * (kImageCrop + 2) + (x + 1)) * 3 + c] =
            static_cast<float>(crop[(static_cast<size_t>(y) * kImageCrop + x) * 3 + c]) / 255.0f;
      }
    }
  }
  // conv1 -> (14 x 14 x 64) padded, conv2 -> (8 x 8 x 128) padded, conv3 -> (3 x 3 x 32).
  std::vector<float>& a1 = h_;
  std::vector<float>& a2 = g_;
  a1.resize(static_cast<size_t>(14) * 14 * 64);
  conv_pool_relu(w.conv1, 24, 24, x0_.data(), col_, act_, a1.data(), true);
  a2.resize(static_cast<size_t>(8) * 8 * 128);
  conv_pool_relu(w.conv2, 12, 12, a1.data(), col_, act_, a2.data(), true);
  std::vector<float> a3(288);
  conv_pool_relu(w.conv3, 6, 6, a2.data(), col_, act_, a3.data(), false);
  // fc 288 -> D, ReLU.
  std::copy(w.fc.bias.begin(), w.fc.bias.end(), out.begin());
  kernels::gemv_acc(d_, 288, a3.data(), w.fc.wt.data(), out.data());
  relu(out.data(), out.size());
}

Status ImageFastNet::set_state(const envs::Observation& obs) {
  const auto& c = w_->config;
  if (obs.shape != c.observation_shape ||
      static_cast<int64_t>(obs.data.size()) != c.observation_numel()) {
    return Error{fmt::format("observation of {} values does not match the checkpoint's shape",
                             obs.data.size())};
  }
  // 1. Object features: crops seen before come from the cache.
  last_encoded_ = 0;
  for (int o = 0; o < n_; ++o) {
    const auto* crop = &obs.data[static_cast<size_t>(o) * kCropBytes];
    std::string key(reinterpret_cast<const char*>(crop), kCropBytes);
    auto it = cache_.find(key);
    if (it == cache_.end()) {
      if (cache_.size() >= kMaxCachedCrops) cache_.clear();
      std::vector<float> f(static_cast<size_t>(d_));
      encode_crop({crop, static_cast<size_t>(kCropBytes)}, f);
      ++last_encoded_;
      it = cache_.emplace(std::move(key), std::move(f)).first;
    }
    std::copy(it->second.begin(), it->second.end(), &objects_[static_cast<size_t>(o) * d_]);
  }
  const auto& w = *w_;
  // 2. Per-object partial products of the entity heads' first layers: (N x D) x (D x slots*h1).
  auto parts = [&](const ImageEntityHead& h, std::vector<float>& out) {
    if (h.empty()) return;
    const int cols = h.slots * h.mlp.layers.front().out;
    out.resize(static_cast<size_t>(n_) * cols);
    kernels::gemm(n_, cols, d_, objects_.data(), d_, h.objects.data(), cols, nullptr, out.data(),
                  cols, false);
  };
  parts(w.satisfied, sat_parts_);
  parts(w.dependency, dep_parts_);
  parts(w.reachable, reach_parts_);
  // 3. The state's share of the goal heads' first layers (+ bias + the all-Null goal).
  auto state = [&](const ImageGoalHead& h, std::vector<float>& out) {
    if (h.empty()) return;
    const DenseLayer& l0 = h.mlp.layers.front();
    out.resize(static_cast<size_t>(l0.out));
    for (int o = 0; o < l0.out; ++o) {
      out[static_cast<size_t>(o)] =
          l0.bias[static_cast<size_t>(o)] + h.null_goal[static_cast<size_t>(o)];
    }
    kernels::gemv_acc(l0.out, n_ * d_, objects_.data(), l0.wt.data(), out.data());
  };
  state(w.preimage, pre_state_);
  state(w.subgoal, subgoal_state_);
  state(w.focus, focus_state_);
  state(w.flat_reachable, flat_reach_state_);
  // 4. Pooled reachable: the encoder on every entity with an all-Null focus.
  if (!w.reachable.empty()) {
    const int h1 = w.reachable.mlp.layers.front().out;
    int null_combo = 0;
    for (int q = p_ - 1; q >= 0; --q) null_combo = null_combo * 3 + symbolic::kNull;
    std::vector<float>& h0 = rows_h0_;  // (E x h1); a member: 175 KB would be mmap'ed each time
    h0.resize(static_cast<size_t>(e_) * h1);
    for (int e = 0; e < e_; ++e) {
      float* y = &h0[static_cast<size_t>(e) * h1];
      const float* b = w.reachable.mlp.layers.front().bias.data();
      const float* s = &w.reachable.symbols[static_cast<size_t>(null_combo) * h1];
      for (int o = 0; o < h1; ++o) y[o] = b[o] + s[o];
      add_entity(w.reachable, 0, e, y);
    }
    reach_null_.resize(static_cast<size_t>(e_) * w.reachable.mlp.out());
    finish_rows(w.reachable.mlp, e_, h0, reach_null_);
  }
  return ok_status();
}

void ImageFastNet::add_entity(const ImageEntityHead& head, int first_slot, int entity,
                              float* y) const {
  const int h1 = head.mlp.layers.front().out;
  const int cols = head.slots * h1;
  const std::vector<float>& parts = &head == &w_->satisfied    ? sat_parts_
                                    : &head == &w_->dependency ? dep_parts_
                                                               : reach_parts_;
  if (entity < n_) {
    kernels::add(h1, &parts[static_cast<size_t>(entity) * cols + first_slot * h1], y);
    return;
  }
  const int pair = entity - n_, i = pair / n_, j = pair % n_;
  kernels::add(h1, &parts[static_cast<size_t>(i) * cols + first_slot * h1], y);
  kernels::add(h1, &parts[static_cast<size_t>(j) * cols + (first_slot + 1) * h1], y);
}

void ImageFastNet::finish_rows(const DenseMlp& mlp, int m, std::vector<float>& h0,
                               std::span<float> out) {
  const size_t nl = mlp.layers.size();
  RPN_CHECK(out.size() == static_cast<size_t>(m) * mlp.out(), "head output {} != {} x {}",
            out.size(), m, mlp.out());
  if (nl == 1) {
    if (mlp.output_relu) relu(h0.data(), h0.size());
    std::copy_n(h0.begin(), out.size(), out.begin());
    return;
  }
  relu(h0.data(), h0.size());
  std::vector<float>* x = &h0;
  for (size_t li = 1; li < nl; ++li) {
    const DenseLayer& l = mlp.layers[li];
    const bool last = li + 1 == nl;
    const bool r = !last || mlp.output_relu;
    std::vector<float>& y = (x == &h_) ? g_ : h_;
    y.resize(static_cast<size_t>(m) * l.out);
    if (m == 1) {
      // One row: axpy form, skipping the ReLU zeros.
      std::copy(l.bias.begin(), l.bias.end(), y.begin());
      kernels::gemv_acc(l.out, l.in, x->data(), l.wt.data(), y.data());
      if (r) relu(y.data(), y.size());
    } else {
      kernels::gemm(m, l.out, l.in, x->data(), l.in, l.wt.data(), l.out, l.bias.data(), y.data(),
                    l.out, r);
    }
    x = &y;
  }
  std::copy_n(x->begin(), out.size(), out.begin());
}

void ImageFastNet::goal_head(const ImageGoalHead& head, const std::vector<float>& state_part,
                             std::span<const uint8_t> classes, std::span<float> out) {
  const int cells = e_ * p_;
  RPN_CHECK(static_cast<int>(classes.size()) == cells, "goal classes {} != E*P {}", classes.size(),
            cells);
  const DenseLayer& l0 = head.mlp.layers.front();
  const int h1 = l0.out, base = n_ * d_;
  std::vector<float> h0 = state_part;  // (h1): bias + objects + all-Null goal
  for (int c = 0; c < cells; ++c) {
    const int k = classes[static_cast<size_t>(c)];
    RPN_CHECK(k <= 2, "goal class {} is not 0, 1 or 2", k);
    if (k == symbolic::kNull) continue;
    const float* row = &l0.wt[static_cast<size_t>(base + 3 * c + k) * h1];
    const float* null_row = &l0.wt[static_cast<size_t>(base + 3 * c + symbolic::kNull) * h1];
    for (int o = 0; o < h1; ++o) h0[static_cast<size_t>(o)] += row[o] - null_row[o];
  }
  finish_rows(head.mlp, 1, h0, out);
}

void ImageFastNet::satisfied(std::span<const symbolic::Atom> atoms, std::span<float> logits) {
  const ImageEntityHead& head = w_->satisfied;
  RPN_CHECK(!head.empty(), "this model has no satisfied head");
  RPN_CHECK(logits.size() == 2 * atoms.size(), "satisfied: {} logits for {} atoms", logits.size(),
            atoms.size());
  if (atoms.empty()) return;
  const DenseLayer& l0 = head.mlp.layers.front();
  const int h1 = l0.out, k = static_cast<int>(atoms.size());
  // Layer 0 per atom: bias + entity slots + the (predicate, value) table row.
  std::vector<float> h0(static_cast<size_t>(k) * h1);
  for (int r = 0; r < k; ++r) {
    const auto& a = atoms[static_cast<size_t>(r)];
    RPN_CHECK(a.entity >= 0 && a.entity < e_ && a.predicate >= 0 && a.predicate < p_,
              "atom outside the model");
    float* y = &h0[static_cast<size_t>(r) * h1];
    const float* s = &head.symbols[static_cast<size_t>(2 * a.predicate + (a.value ? 1 : 0)) * h1];
    for (int o = 0; o < h1; ++o) y[o] = l0.bias[static_cast<size_t>(o)] + s[o];
    add_entity(head, 0, a.entity, y);
  }
  finish_rows(head.mlp, k, h0, logits);
}

void ImageFastNet::dependency(std::span<const symbolic::Atom> atoms, std::span<float> logits) {
  const ImageEntityHead& head = w_->dependency;
  RPN_CHECK(!head.empty(), "this model has no dependency head");
  const size_t k = atoms.size();
  RPN_CHECK(logits.size() == 2 * k * (k > 0 ? k - 1 : 0), "dependency: {} logits for {} atoms",
            logits.size(), k);
  if (k < 2) return;
  const DenseLayer& l0 = head.mlp.layers.front();
  const int h1 = l0.out;
  // Per atom, its share of layer 0 as the source (slots 0, 1) and as the target (slots 2, 3).
  std::vector<float> src(k * h1, 0.0f), tgt(k * h1, 0.0f);
  for (size_t i = 0; i < k; ++i) {
    const auto& a = atoms[i];
    RPN_CHECK(a.entity >= 0 && a.entity < e_ && a.predicate >= 0 && a.predicate < p_,
              "atom outside the model");
    add_entity(head, 0, a.entity, &src[i * h1]);
    add_entity(head, 2, a.entity, &tgt[i * h1]);
  }
  std::vector<float>& h0 = rows_h0_;  // (K(K-1) x h1)
  h0.resize(k * (k - 1) * h1);
  size_t row = 0;
  for (size_t r = 0; r < k; ++r) {
    const auto& a = atoms[r];
    for (size_t c = 0; c < k; ++c) {
      if (r == c) continue;
      const auto& b = atoms[c];
      const int combo =
          ((a.predicate * 2 + (a.value ? 1 : 0)) * p_ + b.predicate) * 2 + (b.value ? 1 : 0);
      const float* s = &head.symbols[static_cast<size_t>(combo) * h1];
      float* y = &h0[row * h1];
      for (int o = 0; o < h1; ++o) {
        y[o] = l0.bias[static_cast<size_t>(o)] + src[r * h1 + o] + tgt[c * h1 + o] + s[o];
      }
      ++row;
    }
  }
  finish_rows(head.mlp, static_cast<int>(row), h0, logits);
}

void ImageFastNet::preimage_reachable(std::span<const uint8_t> classes, std::span<float> preimage,
                                      std::span<float> reachable) {
  const auto& w = *w_;
  RPN_CHECK(!w.preimage.empty(), "this model has no preimage head");
  goal_head(w.preimage, pre_state_, classes, preimage);
  if (!w.flat_reachable.empty()) {
    goal_head(w.flat_reachable, flat_reach_state_, classes, reachable);
    return;
  }
  const ImageEntityHead& head = w.reachable;
  RPN_CHECK(!head.empty(), "this model has no reachable head");
  const int h1 = head.mlp.layers.front().out, h2 = head.mlp.out();
  // 1. The entities the focus mentions, with their focus combination.
  rows_.assign(static_cast<size_t>(e_), -1);
  std::vector<int> mentioned, combos;
  for (int e = 0; e < e_; ++e) {
    int combo = 0, non_null = 0;
    for (int q = p_ - 1; q >= 0; --q) {
      const int k = classes[static_cast<size_t>(e * p_ + q)];
      RPN_CHECK(k <= 2, "goal class {} is not 0, 1 or 2", k);
      combo = combo * 3 + k;
      non_null += k != symbolic::kNull ? 1 : 0;
    }
    if (non_null == 0) continue;
    rows_[static_cast<size_t>(e)] = static_cast<int>(mentioned.size());
    mentioned.push_back(e);
    combos.push_back(combo);
  }
  // 2. The encoder on those entities.
  const int m = static_cast<int>(mentioned.size());
  std::vector<float> hm(static_cast<size_t>(m) * h2);
  if (m > 0) {
    std::vector<float> h0(static_cast<size_t>(m) * h1);
    for (int r = 0; r < m; ++r) {
      float* y = &h0[static_cast<size_t>(r) * h1];
      const float* b = head.mlp.layers.front().bias.data();
      const float* s = &head.symbols[static_cast<size_t>(combos[static_cast<size_t>(r)]) * h1];
      for (int o = 0; o < h1; ++o) y[o] = b[o] + s[o];
      add_entity(head, 0, mentioned[static_cast<size_t>(r)], y);
    }
    finish_rows(head.mlp, m, h0, hm);
  }
  // 3. Max over entities, then the output MLP.
  std::vector<float> pooled(static_cast<size_t>(h2), -std::numeric_limits<float>::infinity());
  for (int e = 0; e < e_; ++e) {
    const int r = rows_[static_cast<size_t>(e)];
    kernels::max_into(
        h2, r >= 0 ? &hm[static_cast<size_t>(r) * h2] : &reach_null_[static_cast<size_t>(e) * h2],
        pooled.data());
  }
  const DenseMlp& out = w.reachable_output;
  const DenseLayer& o0 = out.layers.front();
  std::vector<float> h0 = o0.bias;
  kernels::gemv_acc(o0.out, o0.in, pooled.data(), o0.wt.data(), h0.data());
  finish_rows(out, 1, h0, reachable);
}

void ImageFastNet::subgoal(std::span<const uint8_t> classes, std::span<float> logits) {
  RPN_CHECK(!w_->subgoal.empty(), "this model has no subgoal head");
  goal_head(w_->subgoal, subgoal_state_, classes, logits);
}

void ImageFastNet::focus(std::span<const uint8_t> classes, std::span<float> logits) {
  RPN_CHECK(!w_->focus.empty(), "this model has no focus head");
  goal_head(w_->focus, focus_state_, classes, logits);
}

}  // namespace rpn::planning::learned
