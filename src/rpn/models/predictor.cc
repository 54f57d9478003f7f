#include "rpn/models/predictor.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include "rpn/base/check.h"
#include "rpn/models/checkpoint.h"
#include "rpn/models/modules.h"

namespace rpn::models {

struct Predictor::Impl {
  LoadedModel model;
  Features features;  // of the current state (1 x ...)
  bool has_state = false;

  torch::Tensor one_hot(std::span<const uint8_t> classes) const {
    const auto& c = model.meta.model;
    RPN_CHECK(static_cast<int>(classes.size()) == c.cells(),
              "goal classes: {} cells, expected E*P={}", classes.size(), c.cells());
    auto t = torch::zeros({1, c.num_entities, c.num_predicates, 3});
    float* d = t.data_ptr<float>();
    for (size_t i = 0; i < classes.size(); ++i) {
      RPN_CHECK(classes[i] <= 2, "goal class {} at cell {}", classes[i], i);
      d[i * 3 + classes[i]] = 1.0f;
    }
    return t;
  }
  void require_state() const { RPN_CHECK(has_state, "Predictor: set_state() was not called"); }
};

namespace {

std::vector<float> to_vector(const torch::Tensor& t) {
  auto c = t.contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

// value-vector then mask-vector of an atom (docs/decisions.md S5).
void put_symbols(float* out, const symbolic::Atom& a, int p) {
  out[a.predicate] = a.value ? 1.0f : 0.0f;
  out[p + a.predicate] = 1.0f;
}

}  // namespace

Result<Predictor> Predictor::load(const std::filesystem::path& path,
                                  std::optional<ModelKind> kind) {
  auto m = load_checkpoint(path, kind);
  if (!m.ok()) return m.error();
  Predictor p;
  p.impl_ = std::make_shared<Impl>();
  p.impl_->model = std::move(*m);
  p.impl_->model.optimizer.reset();
  p.impl_->model.net->eval();
  return p;
}

const ModelConfig& Predictor::config() const { return impl_->model.meta.model; }
int Predictor::epoch() const { return impl_->model.meta.epoch; }
const CheckpointMeta& Predictor::meta() const { return impl_->model.meta; }
const std::string& Predictor::file_sha256() const { return impl_->model.file_sha256; }

Status Predictor::check(const symbolic::Domain& domain,
                        const std::vector<int64_t>& observation_shape) const {
  return check_compatible(config(), std::nullopt, domain.name(), domain.num_objects(),
                          domain.num_entities(), domain.num_predicates(), observation_shape);
}

Status Predictor::set_state(const envs::Observation& observation) {
  const auto& c = config();
  if (observation.shape != c.observation_shape ||
      static_cast<int64_t>(observation.data.size()) != c.observation_numel()) {
    return Error{fmt::format("observation of {} values does not match the checkpoint's shape",
                             observation.data.size())};
  }
  torch::InferenceMode guard;
  torch::Tensor states;
  if (c.observation_kind() == ObservationKind::kImages) {
    const int64_t n = c.observation_shape[0];
    states = torch::from_blob(const_cast<uint8_t*>(observation.data.data()), {1, n, 24, 24, 3},
                              torch::kUInt8)
                 .permute({0, 1, 4, 2, 3})
                 .to(torch::kFloat32)
                 .div(255.0f)
                 .contiguous();
  } else {
    states = torch::from_blob(const_cast<uint8_t*>(observation.data.data()),
                              {1, c.observation_shape[0], c.observation_shape[1]}, torch::kUInt8)
                 .to(torch::kFloat32);
  }
  impl_->features = impl_->model.net->encode(states);
  impl_->has_state = true;
  return ok_status();
}

std::vector<float> Predictor::satisfied(std::span<const symbolic::Atom> atoms) {
  impl_->require_state();
  const int p = config().num_predicates;
  const int64_t k = static_cast<int64_t>(atoms.size());
  if (k == 0) return {};
  torch::InferenceMode guard;
  auto entity = torch::empty({k}, torch::kInt64);
  auto symbols = torch::zeros({k, 2 * p});
  int64_t* ent = entity.data_ptr<int64_t>();
  for (int64_t i = 0; i < k; ++i) {
    ent[i] = atoms[static_cast<size_t>(i)].entity;
    put_symbols(symbols.data_ptr<float>() + i * 2 * p, atoms[static_cast<size_t>(i)], p);
  }
  Features f{impl_->features.objects.expand({k, -1, -1}),
             impl_->features.entities.expand({k, -1, -1})};
  return to_vector(impl_->model.net->satisfied(f, entity, symbols));
}

std::vector<float> Predictor::dependency(std::span<const symbolic::Atom> atoms) {
  impl_->require_state();
  const int p = config().num_predicates;
  const int64_t k = static_cast<int64_t>(atoms.size());
  if (k < 2) return {};
  const int64_t pairs = k * (k - 1);
  torch::InferenceMode guard;
  auto src = torch::empty({pairs}, torch::kInt64);
  auto tgt = torch::empty({pairs}, torch::kInt64);
  auto symbols = torch::zeros({pairs, 4 * p});
  int64_t* sp = src.data_ptr<int64_t>();
  int64_t* tp = tgt.data_ptr<int64_t>();
  int64_t row = 0;
  for (int64_t r = 0; r < k; ++r) {
    for (int64_t c = 0; c < k; ++c) {
      if (r == c) continue;
      const auto& a = atoms[static_cast<size_t>(r)];
      const auto& b = atoms[static_cast<size_t>(c)];
      sp[row] = a.entity;
      tp[row] = b.entity;
      float* s = symbols.data_ptr<float>() + row * 4 * p;
      put_symbols(s, a, p);
      put_symbols(s + 2 * p, b, p);
      ++row;
    }
  }
  Features f{impl_->features.objects.expand({pairs, -1, -1}),
             impl_->features.entities.expand({pairs, -1, -1})};
  return to_vector(impl_->model.net->dependency(f, src, tgt, symbols));
}

Predictor::Regression Predictor::preimage_reachable(std::span<const uint8_t> focus_classes) {
  impl_->require_state();
  torch::InferenceMode guard;
  auto focus = impl_->one_hot(focus_classes);
  Regression r;
  r.preimage = to_vector(impl_->model.net->preimage(impl_->features, focus));
  const auto reach = to_vector(impl_->model.net->reachable(impl_->features, focus));
  r.reachable = {reach[0], reach[1]};
  return r;
}

std::vector<float> Predictor::subgoal(std::span<const uint8_t> classes) {
  impl_->require_state();
  torch::InferenceMode guard;
  return to_vector(impl_->model.net->subgoal(impl_->features, impl_->one_hot(classes)));
}

std::vector<float> Predictor::focus(std::span<const uint8_t> classes) {
  impl_->require_state();
  torch::InferenceMode guard;
  return to_vector(impl_->model.net->focus(impl_->features, impl_->one_hot(classes)));
}

std::vector<NamedWeights> Predictor::state_dict() const {
  std::vector<NamedWeights> out;
  for (const auto& p : impl_->model.net->named_parameters()) {
    auto t = p.value().detach().contiguous();
    out.push_back({p.key(), t.sizes().vec(), to_vector(t)});
  }
  return out;
}

}  // namespace rpn::models
