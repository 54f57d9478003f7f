#include "rpn/models/batch.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/torch.h>

#include <algorithm>

#include "rpn/base/check.h"
#include "rpn/base/rng.h"

namespace rpn::models {

namespace {

constexpr uint8_t kFalse = 0, kTrue = 1, kNull = 2;

int64_t numel(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

}  // namespace

Result<SampleSet> SampleSet::create(std::shared_ptr<const std::vector<data::Episode>> episodes,
                                    int num_entities, int num_predicates) {
  SampleSet s;
  s.episodes_ = std::move(episodes);
  s.num_entities_ = num_entities;
  s.num_predicates_ = num_predicates;
  const int e = num_entities, p = num_predicates;
  const size_t cells = static_cast<size_t>(e) * static_cast<size_t>(p);
  const auto& eps = *s.episodes_;
  for (size_t ei = 0; ei < eps.size(); ++ei) {
    const auto& ep = eps[ei];
    if (ei == 0) s.observation_shape_ = ep.observation_shape;
    if (ep.observation_shape != s.observation_shape_) {
      return Error{fmt::format("episode {}: observation shape ({}) differs from ({})", ei,
                               fmt::join(ep.observation_shape, " x "),
                               fmt::join(s.observation_shape_, " x "))};
    }
    const auto obs_numel = static_cast<size_t>(numel(ep.observation_shape));
    // Every step but the last (done) one is trainable.
    for (size_t si = 0; si + 1 < ep.steps.size(); ++si) {
      const auto& st = ep.steps[si];
      const auto& lab = st.labels;
      const size_t l = static_cast<size_t>(lab.num_levels);
      auto bad = [&](std::string_view what) {
        return Error{fmt::format("episode {} step {}: {}", ei, si, what)};
      };
      if (st.observation.size() != obs_numel) return bad("observation has the wrong size");
      if (l < 1) return bad("no label levels");
      if (lab.goal.size() != l * cells || lab.goal_mask.size() != l * cells ||
          lab.focus.size() != l * cells || lab.reachable.size() != l) {
        return bad(fmt::format("label arrays do not match L={} E={} P={}", l, e, p));
      }
      const size_t sat_w = 3 + 2 * static_cast<size_t>(p), dep_w = 4 + 4 * static_cast<size_t>(p);
      if (lab.satisfied.empty() || lab.satisfied.size() % sat_w != 0) {
        return bad("satisfied rows are missing or have the wrong width");
      }
      if (lab.dependency.size() % dep_w != 0) return bad("dependency rows have the wrong width");
      for (size_t r = 0; r < lab.satisfied.size(); r += sat_w) {
        if (lab.satisfied[r + 1] < 0 || lab.satisfied[r + 1] >= e) return bad("satisfied entity");
      }
      for (size_t r = 0; r < lab.dependency.size(); r += dep_w) {
        if (lab.dependency[r + 1] < 0 || lab.dependency[r + 1] >= e || lab.dependency[r + 2] < 0 ||
            lab.dependency[r + 2] >= e) {
          return bad("dependency entity");
        }
      }
      s.steps_.emplace_back(static_cast<int32_t>(ei), static_cast<int32_t>(si));
    }
  }
  if (s.steps_.empty()) return Error{"no trainable steps (every episode has only its done step)"};
  const auto& shape = s.observation_shape_;
  if (shape.size() != 2 && !(shape.size() == 4 && shape[3] == 3)) {
    return Error{fmt::format("observation shape ({}) is neither (N x D) nor (N x H x W x 3)",
                             fmt::join(shape, " x "))};
  }
  return s;
}

const data::Step& SampleSet::step(int64_t i) const {
  const auto [e, s] = steps_[static_cast<size_t>(i)];
  return (*episodes_)[static_cast<size_t>(e)].steps[static_cast<size_t>(s)];
}

Batch SampleSet::make_batch(std::span<const int64_t> samples, uint64_t seed) const {
  const int64_t b = static_cast<int64_t>(samples.size());
  const int64_t e = num_entities_, p = num_predicates_, cells = e * p;
  const auto& shape = observation_shape_;
  const bool images = shape.size() == 4;
  const int64_t obs = numel(shape);
  Rng rng(seed);

  // Allocate every tensor of the batch.
  Batch out;
  const auto f32 = torch::kFloat32;
  const auto i64 = torch::kInt64;
  std::vector<int64_t> state_shape = {b};
  if (images) {
    state_shape.insert(state_shape.end(), {shape[0], shape[3], shape[1], shape[2]});
  } else {
    state_shape.insert(state_shape.end(), shape.begin(), shape.end());
  }
  out.states = torch::empty(state_shape, f32);
  out.goal = torch::zeros({b, e, p, 3}, f32);
  out.focus = torch::zeros({b, e, p, 3}, f32);
  out.focus_classes = torch::empty({b, e, p}, i64);
  out.preimage_classes = torch::empty({b, e, p}, i64);
  out.preimage_mask = torch::empty({b}, f32);
  out.reachable = torch::empty({b}, i64);
  out.subgoal_classes = torch::empty({b, e, p}, i64);
  out.sat_entity = torch::empty({b}, i64);
  out.sat_symbols = torch::empty({b, 2 * p}, f32);
  out.sat_label = torch::empty({b}, i64);
  out.dep_src = torch::zeros({b}, i64);
  out.dep_tgt = torch::zeros({b}, i64);
  out.dep_symbols = torch::zeros({b, 4 * p}, f32);
  out.dep_label = torch::zeros({b}, i64);
  out.dep_mask = torch::empty({b}, f32);

  float* states = out.states.data_ptr<float>();
  float* goal = out.goal.data_ptr<float>();
  float* focus = out.focus.data_ptr<float>();
  int64_t* focus_cls = out.focus_classes.data_ptr<int64_t>();
  int64_t* pre_cls = out.preimage_classes.data_ptr<int64_t>();
  float* pre_mask = out.preimage_mask.data_ptr<float>();
  int64_t* reach = out.reachable.data_ptr<int64_t>();
  int64_t* sub_cls = out.subgoal_classes.data_ptr<int64_t>();
  int64_t* sat_ent = out.sat_entity.data_ptr<int64_t>();
  float* sat_sym = out.sat_symbols.data_ptr<float>();
  int64_t* sat_lab = out.sat_label.data_ptr<int64_t>();
  int64_t* dep_src = out.dep_src.data_ptr<int64_t>();
  int64_t* dep_tgt = out.dep_tgt.data_ptr<int64_t>();
  float* dep_sym = out.dep_symbols.data_ptr<float>();
  int64_t* dep_lab = out.dep_label.data_ptr<int64_t>();
  float* dep_mask = out.dep_mask.data_ptr<float>();

  const size_t sat_w = 3 + 2 * static_cast<size_t>(p), dep_w = 4 + 4 * static_cast<size_t>(p);
  for (int64_t i = 0; i < b; ++i) {
    const data::Step& st = step(samples[static_cast<size_t>(i)]);
    const auto& lab = st.labels;
    const int64_t l_count = lab.num_levels;

    // State: raw rows as floats, or (N x H x W x 3) crops -> (N x 3 x H x W) in [0, 1].
    float* s_out = states + i * obs;
    const uint8_t* s_in = st.observation.data();
    if (images) {
      const int64_t n = shape[0], hgt = shape[1], wid = shape[2], hw = hgt * wid;
      for (int64_t o = 0; o < n; ++o) {
        for (int64_t px = 0; px < hw; ++px) {
          for (int64_t c = 0; c < 3; ++c) {
            s_out[(o * 3 + c) * hw + px] = static_cast<float>(s_in[(o * hw + px) * 3 + c]) / 255.0f;
          }
        }
      }
    } else {
      for (int64_t k = 0; k < obs; ++k) s_out[k] = static_cast<float>(s_in[k]);
    }

    // Level l ~ U{0..L-1}: goal, focus, preimage (level l+1), reachable.
    const int64_t l = static_cast<int64_t>(rng.below(static_cast<uint64_t>(l_count)));
    const uint8_t* g_val = lab.goal.data() + l * cells;
    const uint8_t* g_mask = lab.goal_mask.data() + l * cells;
    const uint8_t* g_focus = lab.focus.data() + l * cells;
    const bool has_pre = l + 1 < l_count;
    const uint8_t* pv = lab.goal.data() + (l + 1) * cells;
    const uint8_t* pm = lab.goal_mask.data() + (l + 1) * cells;
    const uint8_t* leaf_val = lab.goal.data() + (l_count - 1) * cells;
    const uint8_t* leaf_focus = lab.focus.data() + (l_count - 1) * cells;
    for (int64_t c = 0; c < cells; ++c) {
      const int64_t k = i * cells + c;
      const uint8_t value = g_val[c] ? kTrue : kFalse;
      goal[k * 3 + (g_mask[c] ? value : kNull)] = 1.0f;
      const uint8_t fc = (g_mask[c] && g_focus[c]) ? value : kNull;
      focus[k * 3 + fc] = 1.0f;
      focus_cls[k] = fc;
      pre_cls[k] = has_pre ? (pm[c] ? (pv[c] ? kTrue : kFalse) : kNull) : kFalse;
      sub_cls[k] = leaf_focus[c] ? (leaf_val[c] ? kTrue : kFalse) : kNull;
    }
    pre_mask[i] = has_pre ? 1.0f : 0.0f;
    reach[i] = lab.reachable[static_cast<size_t>(l)] ? 1 : 0;

    // One random satisfied row, pooled over levels: [level, entity, value P, mask P, label].
    const size_t s_rows = lab.satisfied.size() / sat_w;
    const int32_t* sr = lab.satisfied.data() + rng.below(s_rows) * sat_w;
    sat_ent[i] = sr[1];
    for (int64_t k = 0; k < 2 * p; ++k) sat_sym[i * 2 * p + k] = static_cast<float>(sr[2 + k]);
    sat_lab[i] = sr[sat_w - 1] ? 1 : 0;

    // One random dependency row: [level, e1, e2, 4P symbols, label]; none -> loss mask 0 (L3).
    const size_t d_rows = lab.dependency.size() / dep_w;
    if (d_rows > 0) {
      const int32_t* dr = lab.dependency.data() + rng.below(d_rows) * dep_w;
      dep_src[i] = dr[1];
      dep_tgt[i] = dr[2];
      for (int64_t k = 0; k < 4 * p; ++k) dep_sym[i * 4 * p + k] = static_cast<float>(dr[3 + k]);
      dep_lab[i] = dr[dep_w - 1] ? 1 : 0;
      dep_mask[i] = 1.0f;
    } else {
      dep_mask[i] = 0.0f;
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// BatchLoader

BatchLoader::BatchLoader(const SampleSet& set, std::vector<int64_t> order, int batch_size,
                         uint64_t pass_seed, int workers)
    : set_(set),
      order_(std::move(order)),
      batch_size_(batch_size),
      pass_seed_(pass_seed),
      workers_(workers) {
  RPN_CHECK(batch_size_ > 0 && workers_ >= 0, "batch size {} workers {}", batch_size_, workers_);
  const auto n = static_cast<int64_t>(order_.size());
  num_batches_ = (n + batch_size_ - 1) / batch_size_;
  ready_.resize(static_cast<size_t>(num_batches_));
  for (int w = 0; w < workers_; ++w) threads_.emplace_back([this, w] { work(w); });
}

BatchLoader::~BatchLoader() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

Batch BatchLoader::build(int64_t b) const {
  const int64_t begin = b * batch_size_;
  const int64_t end = std::min<int64_t>(begin + batch_size_, static_cast<int64_t>(order_.size()));
  return set_.make_batch(std::span<const int64_t>(order_.data() + begin, order_.data() + end),
                         derive_seed(pass_seed_, "batch", static_cast<uint64_t>(b)));
}

void BatchLoader::work(int worker) {
  // Worker w builds batches w, w + W, w + 2W, ... staying at most 2W batches ahead of next().
  for (int64_t b = worker; b < num_batches_; b += workers_) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stop_ || b < next_ + 2 * workers_; });
      if (stop_) return;
    }
    Batch batch = build(b);
    {
      std::lock_guard<std::mutex> lock(mu_);
      ready_[static_cast<size_t>(b)] = std::move(batch);
    }
    cv_.notify_all();
  }
}

std::optional<Batch> BatchLoader::next() {
  if (next_ >= num_batches_) return std::nullopt;
  const int64_t b = next_;
  if (workers_ == 0) {
    ++next_;
    return build(b);
  }
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return ready_[static_cast<size_t>(b)].has_value(); });
  Batch out = std::move(*ready_[static_cast<size_t>(b)]);
  ready_[static_cast<size_t>(b)].reset();
  ++next_;
  lock.unlock();
  cv_.notify_all();
  return out;
}

}  // namespace rpn::models
