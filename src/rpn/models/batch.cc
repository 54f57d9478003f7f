#include "rpn/models/batch.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstring>
#include <unordered_map>

#include "rpn/base/check.h"
#include "rpn/base/hash.h"
#include "rpn/base/rng.h"
#include "rpn/models/modules.h"

namespace rpn::models {

namespace {

constexpr uint8_t kFalse = 0, kTrue = 1, kNull = 2;

int64_t numel(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

// One crop (H x W x 3 bytes, row-major) as (3 x H x W) floats in [0, 1]; hw = H * W.
void crop_to_chw(const uint8_t* in, int64_t hw, float* dst) {
  for (int64_t px = 0; px < hw; ++px) {
    for (int64_t ch = 0; ch < 3; ++ch) dst[ch * hw + px] = static_cast<float>(in[px * 3 + ch]) / 255.0f;
  }
}

// Every tensor of a batch of b samples, E entities and P predicates, allocated (zeroed where the
// filling only sets some entries).
Batch allocate_batch(int64_t b, int64_t e, int64_t p, const std::vector<int64_t>& shape,
                     bool image_states) {
  const bool images = shape.size() == 4;
  Batch out;
  const auto f32 = torch::kFloat32;
  const auto i64 = torch::kInt64;
  std::vector<int64_t> state_shape = {b};
  if (images) {
    state_shape.insert(state_shape.end(), {shape[0], shape[3], shape[1], shape[2]});
  } else {
    state_shape.insert(state_shape.end(), shape.begin(), shape.end());
  }
  if (!images || image_states) out.states = torch::empty(state_shape, f32);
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
  return out;
}

// Distinct crops of the batch's image observations: first by store row, then by bytes (rows of
// different episodes may hold equal crops), in order of first appearance; fills crop_index,
// crop_rows, crops and, with image_states, states.
Status fill_crops(const data::StepStore& st, const std::vector<int64_t>& steps,
                  const std::vector<int64_t>& shape, bool image_states,
                  std::vector<uint8_t>& scratch, Batch& out) {
  const auto f32 = torch::kFloat32;
  const auto i64 = torch::kInt64;
  const int64_t b = static_cast<int64_t>(steps.size());
  const int64_t n = shape[0], hgt = shape[1], wid = shape[2], hw = hgt * wid;
  const size_t cs = static_cast<size_t>(hw * 3);
  out.crop_index = torch::empty({b, n}, i64);
  int64_t* cidx = out.crop_index.data_ptr<int64_t>();
  std::unordered_map<int32_t, int64_t> by_row;
  std::vector<int32_t> rows;  // store row of each candidate
  for (int64_t i = 0; i < b; ++i) {
    const auto r = st.crop_rows(steps[static_cast<size_t>(i)]);
    for (int64_t o = 0; o < n; ++o) {
      auto [it, fresh] =
          by_row.emplace(r[static_cast<size_t>(o)], static_cast<int64_t>(rows.size()));
      if (fresh) rows.push_back(r[static_cast<size_t>(o)]);
      cidx[i * n + o] = it->second;
    }
  }
  std::vector<uint8_t> bytes(rows.size() * cs);
  std::vector<int64_t> remap(rows.size());
  std::unordered_map<uint64_t, std::vector<int64_t>> by_hash;
  int64_t distinct = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    auto px = st.crop(rows[k], &scratch);
    if (!px.ok()) return px.error();
    Hasher h;
    h.add_bytes(*px, cs);
    auto& same = by_hash[h.digest()];
    int64_t u = -1;
    for (int64_t c : same) {
      if (std::memcmp(bytes.data() + static_cast<size_t>(c) * cs, *px, cs) == 0) u = c;
    }
    if (u < 0) {
      u = distinct++;
      std::memcpy(bytes.data() + static_cast<size_t>(u) * cs, *px, cs);
      same.push_back(u);
    }
    remap[k] = u;
  }
  for (int64_t k = 0; k < b * n; ++k) cidx[k] = remap[static_cast<size_t>(cidx[k])];
  out.crop_rows = torch::full({distinct}, -1, i64);
  int64_t* crow = out.crop_rows.data_ptr<int64_t>();
  for (size_t k = 0; k < rows.size(); ++k) {
    if (crow[remap[k]] < 0) crow[remap[k]] = rows[k];  // the first row showing it
  }
  // (U x H x W x 3) bytes -> (U x 3 x H x W) in [0, 1].
  out.crops = torch::empty({distinct, 3, hgt, wid}, f32);
  float* cp = out.crops.data_ptr<float>();
  for (int64_t c = 0; c < distinct; ++c) {
    crop_to_chw(bytes.data() + static_cast<size_t>(c) * cs, hw, cp + c * 3 * hw);
  }
  if (image_states) {
    float* states = out.states.data_ptr<float>();
    for (int64_t k = 0; k < b * n; ++k) {
      std::memcpy(states + k * 3 * hw, cp + cidx[k] * 3 * hw, static_cast<size_t>(3 * hw) * 4);
    }
  }
  return ok_status();
}

// The labels of sample i (store step si): a level l ~ U{0..L-1} with its goal, focus,
// preimage (level l+1) and reachable; one random satisfied row; one random dependency row.
Status fill_sample(const data::StepStore& st, int64_t si, int64_t i, int64_t e, int64_t p,
                   bool dummy_dependency_rows, Rng& rng, std::vector<uint8_t> (&scratch)[4],
                   Batch& out) {
  using data::StepStore;
  const int64_t cells = e * p;
  const size_t sat_w = 3 + 2 * static_cast<size_t>(p), dep_w = 4 + 4 * static_cast<size_t>(p);
  const size_t part = st.level_part_bytes();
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
  const int64_t l_count = st.num_levels(si);

  // Level l ~ U{0..L-1}: goal, focus, preimage (level l+1), reachable.
  const int64_t l = static_cast<int64_t>(rng.below(static_cast<uint64_t>(l_count)));
  const bool has_pre = l + 1 < l_count;
  auto lv = st.level(si, static_cast<int>(l), &scratch[1]);
  if (!lv.ok()) return lv.error();
  auto pre = has_pre ? st.level(si, static_cast<int>(l + 1), &scratch[2]) : lv;
  if (!pre.ok()) return pre.error();
  auto leaf = st.level(si, static_cast<int>(l_count - 1), &scratch[3]);
  if (!leaf.ok()) return leaf.error();
  const uint8_t* g_val = *lv;
  const uint8_t* g_mask = *lv + part;
  const uint8_t* g_focus = *lv + 2 * part;
  const uint8_t* pv = *pre;
  const uint8_t* pm = *pre + part;
  const uint8_t* leaf_val = *leaf;
  const uint8_t* leaf_focus = *leaf + 2 * part;
  for (int64_t c = 0; c < cells; ++c) {
    const int64_t k = i * cells + c;
    const bool mask = StepStore::bit(g_mask, c);
    const uint8_t value = StepStore::bit(g_val, c) ? kTrue : kFalse;
    goal[k * 3 + (mask ? value : kNull)] = 1.0f;
    const uint8_t fc = (mask && StepStore::bit(g_focus, c)) ? value : kNull;
    focus[k * 3 + fc] = 1.0f;
    focus_cls[k] = fc;
    pre_cls[k] = has_pre
                     ? (StepStore::bit(pm, c) ? (StepStore::bit(pv, c) ? kTrue : kFalse) : kNull)
                     : kFalse;
    sub_cls[k] =
        StepStore::bit(leaf_focus, c) ? (StepStore::bit(leaf_val, c) ? kTrue : kFalse) : kNull;
  }
  pre_mask[i] = has_pre ? 1.0f : 0.0f;
  reach[i] = st.reachable(si, static_cast<int>(l)) ? 1 : 0;

  // One random satisfied row, pooled over levels: [level, entity, value P, mask P, label].
  const auto s_rows = static_cast<uint64_t>(st.num_satisfied_rows(si));
  auto sr = st.satisfied_row(si, static_cast<int64_t>(rng.below(s_rows)), &scratch[0]);
  if (!sr.ok()) return sr.error();
  sat_ent[i] = (*sr)[1];
  for (int64_t k = 0; k < 2 * p; ++k) sat_sym[i * 2 * p + k] = static_cast<float>((*sr)[2 + k]);
  sat_lab[i] = (*sr)[sat_w - 1] ? 1 : 0;

  // One random dependency row: [level, e1, e2, 4P symbols, label]; none -> loss mask 0 (D-3).
  const auto d_rows = static_cast<uint64_t>(st.num_dependency_rows(si));
  if (d_rows > 0) {
    auto dr = st.dependency_row(si, static_cast<int64_t>(rng.below(d_rows)), &scratch[0]);
    if (!dr.ok()) return dr.error();
    dep_src[i] = (*dr)[1];
    dep_tgt[i] = (*dr)[2];
    for (int64_t k = 0; k < 4 * p; ++k) dep_sym[i * 4 * p + k] = static_cast<float>((*dr)[3 + k]);
    dep_lab[i] = (*dr)[dep_w - 1] ? 1 : 0;
    dep_mask[i] = 1.0f;
  } else if (dummy_dependency_rows) {
    dep_src[i] = 0;
    dep_tgt[i] = 0;
    for (int64_t k = 0; k < 4 * p; ++k) dep_sym[i * 4 * p + k] = 0.0f;
    dep_lab[i] = 0;
    dep_mask[i] = 1.0f;
  } else {
    dep_mask[i] = 0.0f;
  }
  return ok_status();
}

}  // namespace

Result<torch::Tensor> encode_all_crops(PlannerNetImpl& net, const data::StepStore& store,
                                       int64_t chunk,
                                       const std::function<void(int64_t, int64_t)>& progress) {
  if (!store.images()) return Error{"encode_all_crops: the dataset holds no image crops"};
  RPN_CHECK(chunk >= 1, "encode_all_crops: chunk {} must be >= 1", chunk);
  const auto& shape = store.info().observation_shape;  // (N x H x W x 3)
  const int64_t hgt = shape[1], wid = shape[2], hw = hgt * wid;
  const int64_t rows = store.num_crops();
  torch::NoGradGuard no_grad;
  torch::Tensor table;  // (R x D), allocated once D is known
  torch::Tensor floats = torch::empty({std::min(chunk, std::max<int64_t>(rows, 1)), 3, hgt, wid});
  std::vector<uint8_t> scratch;
  for (int64_t r0 = 0; r0 < rows; r0 += chunk) {
    const int64_t m = std::min(chunk, rows - r0);
    float* dst = floats.data_ptr<float>();
    for (int64_t k = 0; k < m; ++k) {
      auto px = store.crop(r0 + k, &scratch);
      if (!px.ok()) return px.error();
      crop_to_chw(*px, hw, dst + k * 3 * hw);
    }
    torch::Tensor e = net.embed_crops(floats.narrow(0, 0, m));  // (m x D)
    if (!table.defined()) table = torch::empty({rows, e.size(1)});
    table.narrow(0, r0, m).copy_(e);
    if (progress) progress(r0 + m, rows);
  }
  if (!table.defined()) table = torch::empty({0, 0});
  return table;
}

Result<SampleSet> SampleSet::create(std::shared_ptr<const std::vector<data::Episode>> episodes,
                                    int num_entities, int num_predicates,
                                    const SampleOptions& options) {
  const int e = num_entities, p = num_predicates;
  const auto& eps = *episodes;
  // Entity indices of the label rows (the store checks shapes and sizes).
  const size_t sat_w = 3 + 2 * static_cast<size_t>(p), dep_w = 4 + 4 * static_cast<size_t>(p);
  for (size_t ei = 0; ei < eps.size(); ++ei) {
    for (size_t si = 0; si + 1 < eps[ei].steps.size(); ++si) {
      const auto& lab = eps[ei].steps[si].labels;
      auto bad = [&](std::string_view what) {
        return Error{fmt::format("episode {} step {}: {}", ei, si, what)};
      };
      if (lab.satisfied.size() % sat_w != 0 || lab.dependency.size() % dep_w != 0) continue;
      for (size_t r = 0; r < lab.satisfied.size(); r += sat_w) {
        if (lab.satisfied[r + 1] < 0 || lab.satisfied[r + 1] >= e) return bad("satisfied entity");
      }
      for (size_t r = 0; r < lab.dependency.size(); r += dep_w) {
        if (lab.dependency[r + 1] < 0 || lab.dependency[r + 1] >= e || lab.dependency[r + 2] < 0 ||
            lab.dependency[r + 2] >= e) {
          return bad("dependency entity");
        }
      }
    }
  }
  auto store = data::StepStore::from_episodes(eps, num_entities, num_predicates);
  if (!store.ok()) return store.error();
  return create(std::move(*store), options);
}

Result<SampleSet> SampleSet::create(std::shared_ptr<const data::StepStore> store,
                                    const SampleOptions& options) {
  SampleSet s;
  s.store_ = std::move(store);
  s.options_ = options;
  const data::StepStore& st = *s.store_;
  const auto& shape = st.info().observation_shape;
  if (shape.size() != 2 && !(shape.size() == 4 && shape[3] == 3)) {
    return Error{fmt::format("observation shape ({}) is neither (N x D) nor (N x H x W x 3)",
                             fmt::join(shape, " x "))};
  }
  s.episode_samples_.push_back(0);
  for (int64_t ep = 0; ep < st.num_episodes(); ++ep) {
    // Every step but the last (done) one is trainable.
    for (int64_t i = st.episode_begin(ep); i + 1 < st.episode_end(ep); ++i) {
      if (st.num_satisfied_rows(i) < 1) {
        return Error{fmt::format("episode {} step {}: satisfied rows are missing", ep,
                                 i - st.episode_begin(ep))};
      }
      s.steps_.push_back(i);
    }
    s.episode_samples_.push_back(static_cast<int64_t>(s.steps_.size()));
  }
  if (s.steps_.empty()) return Error{"no trainable steps (every episode has only its done step)"};
  return s;
}

Batch SampleSet::make_batch(std::span<const int64_t> samples, uint64_t seed) const {
  auto b = try_make_batch(samples, seed);
  RPN_CHECK(b.ok(), "{}", b.ok() ? "" : b.error().message);
  return std::move(*b);
}

Result<Batch> SampleSet::try_make_batch(std::span<const int64_t> samples, uint64_t seed) const {
  const data::StepStore& st = *store_;
  const int64_t b = static_cast<int64_t>(samples.size());
  const int64_t e = num_entities(), p = num_predicates();
  const auto& shape = observation_shape();
  const bool images = shape.size() == 4;
  const int64_t obs = numel(shape);
  Rng rng(seed);
  std::vector<int64_t> steps(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) steps[i] = step_of(samples[i]);

  Batch out = allocate_batch(b, e, p, shape, options_.image_states);
  std::vector<uint8_t> scratch[4];
  if (images) {
    RPN_RETURN_IF_ERROR(fill_crops(st, steps, shape, options_.image_states, scratch[0], out));
  } else {
    // Raw rows as floats.
    float* states = out.states.data_ptr<float>();
    for (int64_t i = 0; i < b; ++i) {
      auto s_in = st.observation(steps[static_cast<size_t>(i)], &scratch[0]);
      if (!s_in.ok()) return s_in.error();
      float* s_out = states + i * obs;
      for (int64_t k = 0; k < obs; ++k) s_out[k] = static_cast<float>((*s_in)[k]);
    }
  }
  for (int64_t i = 0; i < b; ++i) {
    RPN_RETURN_IF_ERROR(fill_sample(st, steps[static_cast<size_t>(i)], i, e, p,
                                    options_.dummy_dependency_rows, rng, scratch, out));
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

Result<Batch> BatchLoader::build(int64_t b) const {
  const int64_t begin = b * batch_size_;
  const int64_t end = std::min<int64_t>(begin + batch_size_, static_cast<int64_t>(order_.size()));
  return set_.try_make_batch(std::span<const int64_t>(order_.data() + begin, order_.data() + end),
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
    Result<Batch> batch = build(b);
    {
      std::lock_guard<std::mutex> lock(mu_);
      ready_[static_cast<size_t>(b)] = std::move(batch);
    }
    cv_.notify_all();
  }
}

std::optional<Batch> BatchLoader::next() {
  if (next_ >= num_batches_ || error_) return std::nullopt;
  const int64_t b = next_;
  std::optional<Result<Batch>> out;
  if (workers_ == 0) {
    out = build(b);
  } else {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return ready_[static_cast<size_t>(b)].has_value(); });
    out = std::move(ready_[static_cast<size_t>(b)]);
    ready_[static_cast<size_t>(b)].reset();
  }
  ++next_;
  cv_.notify_all();
  if (!out->ok()) {
    error_ = out->error();
    return std::nullopt;
  }
  return std::move(**out);
}

Status BatchLoader::status() const {
  if (error_) return *error_;
  return ok_status();
}

}  // namespace rpn::models
