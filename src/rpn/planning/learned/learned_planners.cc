#include "rpn/planning/learned/learned_planners.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "rpn/base/check.h"
#include "rpn/models/checkpoint.h"
#include "rpn/models/predictor.h"
#include "rpn/planning/learned/fast_net.h"
#include "rpn/planning/learned/image_net.h"

namespace rpn::planning::learned {

namespace {

// The batch-1 heads, either evaluator.
class Net {
 public:
  virtual ~Net() = default;
  virtual Status set_state(const envs::Observation& obs) = 0;
  virtual void satisfied(std::span<const symbolic::Atom> atoms, std::vector<float>& logits) = 0;
  virtual void dependency(std::span<const symbolic::Atom> atoms, std::vector<float>& logits) = 0;
  virtual void preimage_reachable(std::span<const uint8_t> classes, std::vector<float>& preimage,
                                  std::array<float, 2>& reachable) = 0;
  virtual void subgoal(std::span<const uint8_t> classes, std::vector<float>& logits) = 0;
  virtual void focus(std::span<const uint8_t> classes, std::vector<float>& logits) = 0;
};

// FastNet (raw rows) or ImageFastNet (crops).
template <typename FastNetT>
class FastBackend final : public Net {
 public:
  template <typename Weights>
  explicit FastBackend(std::shared_ptr<const Weights> w) : net_(std::move(w)) {}
  Status set_state(const envs::Observation& obs) override { return net_.set_state(obs); }
  void satisfied(std::span<const symbolic::Atom> atoms, std::vector<float>& l) override {
    l.resize(2 * atoms.size());
    net_.satisfied(atoms, l);
  }
  void dependency(std::span<const symbolic::Atom> atoms, std::vector<float>& l) override {
    l.resize(2 * atoms.size() * (atoms.empty() ? 0 : atoms.size() - 1));
    net_.dependency(atoms, l);
  }
  void preimage_reachable(std::span<const uint8_t> classes, std::vector<float>& pre,
                          std::array<float, 2>& reach) override {
    pre.resize(3 * classes.size());
    net_.preimage_reachable(classes, pre, reach);
  }
  void subgoal(std::span<const uint8_t> classes, std::vector<float>& l) override {
    l.resize(3 * classes.size());
    net_.subgoal(classes, l);
  }
  void focus(std::span<const uint8_t> classes, std::vector<float>& l) override {
    l.resize(3 * classes.size());
    net_.focus(classes, l);
  }

 private:
  FastNetT net_;
};

class TorchBackend final : public Net {
 public:
  explicit TorchBackend(models::Predictor p) : p_(std::move(p)) {}
  Status set_state(const envs::Observation& obs) override { return p_.set_state(obs); }
  void satisfied(std::span<const symbolic::Atom> atoms, std::vector<float>& l) override {
    l = p_.satisfied(atoms);
  }
  void dependency(std::span<const symbolic::Atom> atoms, std::vector<float>& l) override {
    l = atoms.size() < 2 ? std::vector<float>() : p_.dependency(atoms);
  }
  void preimage_reachable(std::span<const uint8_t> classes, std::vector<float>& pre,
                          std::array<float, 2>& reach) override {
    auto r = p_.preimage_reachable(classes);
    pre = std::move(r.preimage);
    reach = r.reachable;
  }
  void subgoal(std::span<const uint8_t> classes, std::vector<float>& l) override {
    l = p_.subgoal(classes);
  }
  void focus(std::span<const uint8_t> classes, std::vector<float>& l) override {
    l = p_.focus(classes);
  }

 private:
  models::Predictor p_;
};

Result<std::unique_ptr<Net>> make_net(const PlannerModel& m) {
  if (m.fast != nullptr) {
    return std::unique_ptr<Net>(std::make_unique<FastBackend<FastNet>>(m.fast));
  }
  if (m.fast_image != nullptr) {
    return std::unique_ptr<Net>(std::make_unique<FastBackend<ImageFastNet>>(m.fast_image));
  }
  auto p = models::Predictor::load(m.path, m.config.kind);
  if (!p.ok()) return p.error();
  return std::unique_ptr<Net>(std::make_unique<TorchBackend>(std::move(*p)));
}

// p(class 1) of a 2-way softmax; > 0.5 exactly when logit 1 > logit 0.
float p_true(float l0, float l1) { return 1.0f / (1.0f + std::exp(l0 - l1)); }

// Argmax per cell of (E x P x 3) logits, first index on ties -> classes (E x P).
std::vector<uint8_t> argmax_classes(std::span<const float> logits) {
  std::vector<uint8_t> c(logits.size() / 3);
  for (size_t i = 0; i < c.size(); ++i) {
    const float* l = &logits[3 * i];
    uint8_t best = 0;
    if (l[1] > l[best]) best = 1;
    if (l[2] > l[best]) best = 2;
    c[i] = best;
  }
  return c;
}

}  // namespace

std::vector<uint8_t> decode_focus(std::span<const float> logits, std::span<const uint8_t> goal,
                                  DecodeOptions decode) {
  RPN_CHECK(logits.size() == 3 * goal.size(), "decode_focus: {} logits for {} cells",
            logits.size(), goal.size());
  std::vector<uint8_t> c = argmax_classes(logits);
  if (!decode.nonempty_focus || std::any_of(c.begin(), c.end(), [](uint8_t k) { return k != 2; }))
    return c;
  size_t best = c.size();
  float best_margin = -std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < c.size(); ++i) {
    if (goal[i] == 2) continue;
    const float* l = &logits[3 * i];
    const float margin = std::max(l[0], l[1]) - l[2];
    if (margin > best_margin) best_margin = margin, best = i;
  }
  if (best < c.size()) c[best] = logits[3 * best + 1] > logits[3 * best] ? 1 : 0;
  return c;
}

namespace {

class LearnedOracle final : public SubgoalOracle {
 public:
  LearnedOracle(symbolic::DomainPtr domain, std::unique_ptr<Net> net, bool has_focus,
                bool nonempty_focus = false)
      : domain_(std::move(domain)),
        net_(std::move(net)),
        has_focus_(has_focus),
        nonempty_focus_(nonempty_focus) {}
  const symbolic::Domain& domain() const override { return *domain_; }
  void observe(const envs::Env& env) override {
    auto st = net_->set_state(env.observe());
    RPN_CHECK(st.ok(), "learned oracle: {}", st.ok() ? "" : st.error().message);
  }
  void satisfied(std::span<const symbolic::Atom> atoms, std::span<float> p) override {
    net_->satisfied(atoms, logits_);
    for (size_t k = 0; k < atoms.size(); ++k) p[k] = p_true(logits_[2 * k], logits_[2 * k + 1]);
  }
  void dependency(std::span<const symbolic::Atom> atoms, std::span<float> p) override {
    const size_t k = atoms.size();
    std::fill(p.begin(), p.end(), 0.0f);
    if (k < 2) return;
    net_->dependency(atoms, logits_);
    size_t row = 0;
    for (size_t r = 0; r < k; ++r) {
      for (size_t c = 0; c < k; ++c) {
        if (r == c) continue;
        p[r * k + c] = p_true(logits_[2 * row], logits_[2 * row + 1]);
        ++row;
      }
    }
  }
  Regression regress(const symbolic::Goal& focus) override {
    net_->preimage_reachable(focus.to_classes(*domain_), logits_, reach_);
    Regression r;
    r.precondition = symbolic::Goal::from_classes(*domain_, argmax_classes(logits_));
    r.p_reachable = p_true(reach_[0], reach_[1]);
    return r;
  }
  bool has_focus_head() const override { return has_focus_; }
  symbolic::Goal predict_focus(const symbolic::Goal& goal) override {
    const std::vector<uint8_t> in = goal.to_classes(*domain_);
    net_->focus(in, logits_);
    return symbolic::Goal::from_classes(*domain_,
                                        decode_focus(logits_, in, {.nonempty_focus = nonempty_focus_}));
  }
  Net& net() { return *net_; }

 private:
  symbolic::DomainPtr domain_;
  std::unique_ptr<Net> net_;
  bool has_focus_;
  bool nonempty_focus_;
  std::vector<float> logits_;
  std::array<float, 2> reach_{};
};

// SS-only (E-11): serialize the task goal once; the subgoal head maps the focus block to the
// subgoal. Only All Sat can end it from the network side.
class SsOnlyPlanner final : public Planner {
 public:
  SsOnlyPlanner(std::unique_ptr<LearnedOracle> oracle, PlanOptions options)
      : oracle_(std::move(oracle)), options_(options) {}
  std::string_view name() const override { return "ss-only"; }
  PlanResult plan(const envs::Env& env, const symbolic::Goal& goal) override {
    oracle_->observe(env);
    PlanResult r;
    PlanRound& round = r.trace.emplace_back();
    round.goal = goal;
    round.serialization = serialize_subgoals(*oracle_, goal, options_.serialize);
    if (!round.serialization.ok()) {
      r.status = PlanStatus::kAllSat;
      r.detail = std::string(serialize_cause_name(round.serialization.cause));
      return r;
    }
    round.focus = round.serialization.focus;
    oracle_->net().subgoal(round.focus.to_classes(oracle_->domain()), logits_);
    r.status = PlanStatus::kSubgoal;
    r.subgoal = symbolic::Goal::from_classes(oracle_->domain(), argmax_classes(logits_));
    return r;
  }

 private:
  std::unique_ptr<LearnedOracle> oracle_;
  PlanOptions options_;
  std::vector<float> logits_;
};

// E2E (E-11): the subgoal head on [state, whole goal]; never a network error.
class E2ePlanner final : public Planner {
 public:
  E2ePlanner(symbolic::DomainPtr domain, std::unique_ptr<Net> net)
      : domain_(std::move(domain)), net_(std::move(net)) {}
  std::string_view name() const override { return "e2e"; }
  PlanResult plan(const envs::Env& env, const symbolic::Goal& goal) override {
    auto st = net_->set_state(env.observe());
    RPN_CHECK(st.ok(), "e2e planner: {}", st.ok() ? "" : st.error().message);
    PlanResult r;
    PlanRound& round = r.trace.emplace_back();
    round.goal = goal;
    net_->subgoal(goal.to_classes(*domain_), logits_);
    r.status = PlanStatus::kSubgoal;
    r.subgoal = symbolic::Goal::from_classes(*domain_, argmax_classes(logits_));
    return r;
  }

 private:
  symbolic::DomainPtr domain_;
  std::unique_ptr<Net> net_;
  std::vector<float> logits_;
};

}  // namespace

Result<LoadedPlannerModel> load_planner_model(const std::filesystem::path& path,
                                              const envs::Env& env, bool plain_torch) {
  auto p = models::Predictor::load(path);
  if (!p.ok()) return p.error();
  RPN_RETURN_IF_ERROR(p->check(*env.domain(), env.observe().shape));
  auto m = std::make_shared<PlannerModel>();
  m->path = path;
  m->domain = env.domain();
  m->config = p->config();
  m->epoch = p->epoch();
  if (!plain_torch && fast_net_supports(m->config)) {
    auto fw = make_fast_weights(m->config, p->state_dict());
    if (!fw.ok()) return fw.error();
    m->fast = std::move(*fw);
  } else if (!plain_torch && image_net_supports(m->config)) {
    auto fw = make_image_fast_weights(m->config, p->state_dict());
    if (!fw.ok()) return fw.error();
    m->fast_image = std::move(*fw);
  }
  // The checkpoint's metadata, for the results' provenance (training data hashes, revision),
  // from the same read.
  const models::CheckpointMeta& meta = p->meta();
  LoadedPlannerModel out;
  out.sha256 = p->file_sha256();
  out.planner_name = std::string(models::model_kind_name(m->config.kind));
  out.provenance = {
      {"kind", out.planner_name},
      {"epoch", m->epoch},
      {"data_sha256", meta.data_sha256},
      {"val_sha256", meta.val_sha256},
      {"train_git_revision", meta.git_revision},
      {"train", meta.train},
      {"config", m->config.to_json()},
      {"evaluator", m->fast != nullptr || m->fast_image != nullptr ? "plain-c++" : "libtorch"}};
  out.model = std::move(m);
  return out;
}

Result<std::unique_ptr<SubgoalOracle>> make_learned_oracle(
    std::shared_ptr<const PlannerModel> model) {
  const auto kind = model->config.kind;
  if (kind != models::ModelKind::kRpn && kind != models::ModelKind::kRpOnly) {
    return Error{fmt::format("a {} model has no precondition and reachable heads",
                             models::model_kind_name(kind))};
  }
  auto net = make_net(*model);
  if (!net.ok()) return net.error();
  return std::unique_ptr<SubgoalOracle>(std::make_unique<LearnedOracle>(
      model->domain, std::move(*net), kind == models::ModelKind::kRpOnly));
}

Result<std::unique_ptr<Planner>> make_learned_planner(std::shared_ptr<const PlannerModel> model,
                                                      PlanOptions options, DecodeOptions decode) {
  RPN_RETURN_IF_ERROR(options.validate());
  auto net = make_net(*model);
  if (!net.ok()) return net.error();
  switch (model->config.kind) {
    case models::ModelKind::kRpn:
    case models::ModelKind::kRpOnly: {
      const bool rp = model->config.kind == models::ModelKind::kRpOnly;
      RegressionPlanner::Config c;
      c.name = rp ? "rp-only" : "rpn";
      c.options = options;
      c.use_focus_head = rp;
      auto p = RegressionPlanner::create(
          std::make_unique<LearnedOracle>(model->domain, std::move(*net), rp,
                                          rp && decode.nonempty_focus),
          std::move(c));
      if (!p.ok()) return p.error();
      return std::unique_ptr<Planner>(std::move(*p));
    }
    case models::ModelKind::kSsOnly:
      return std::unique_ptr<Planner>(std::make_unique<SsOnlyPlanner>(
          std::make_unique<LearnedOracle>(model->domain, std::move(*net), false), options));
    case models::ModelKind::kE2e:
      return std::unique_ptr<Planner>(std::make_unique<E2ePlanner>(model->domain, std::move(*net)));
  }
  return Error{"unknown model kind"};
}

}  // namespace rpn::planning::learned
