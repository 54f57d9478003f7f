// rpn._core: pybind11 bindings of the torch-free public APIs (docs/python.md). The Gymnasium
// shape of rpn.make() lives here too, in C++, so that a primitive step costs one call: the
// observation is handed to numpy without a copy (the array owns the C++ buffer), the info dict
// carries the symbolic state and the goal. Long calls (reset of a kitchen scene, macros, planning,
// evaluation, dataset reading, checkpoint loading) release the GIL. Errors that the CLI reports
// as a usage or input error raise rpn.Error (a ValueError) with the CLI's message; broken
// invariants raise RuntimeError.

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <time.h>

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rpn/base/provenance.h"
#include "rpn/base/rng.h"
#include "rpn/data/dataset.h"
#include "rpn/data/layout.h"
#include "rpn/envs/env.h"
#include "rpn/envs/grid/grid_env.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/envs/task_registry.h"
#include "rpn/eval/evaluate.h"
#include "rpn/eval/select/planner_select.h"
#include "rpn/planning/planner.h"
#include "rpn/planning/serialize.h"
#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal.h"
#include "rpn/symbolic/goal_text.h"
#ifdef RPN_WITH_BULLET
#include "rpn/envs/kitchen/task_registration.h"
#endif
#ifdef RPN_WITH_TORCH
#include "rpn/models/predictor.h"
#endif

namespace py = pybind11;

namespace rpn::python {

namespace {

// rpn.Error: the Python face of an rpn::Error (a ValueError).
py::object& error_type() {
  static py::object type;
  return type;
}

[[noreturn]] void raise(const Error& e) {
  PyErr_SetString(error_type().ptr(), e.message.c_str());
  throw py::error_already_set();
}

template <typename T>
T take(Result<T> r) {
  if (!r.ok()) raise(r.error());
  return std::move(r).value();
}

void check(const Status& s) {
  if (!s.ok()) raise(s.error());
}

// The task registry of the rpn binary (main.cc builds the same one).
const envs::TaskRegistry& registry() {
  static const envs::TaskRegistry r = [] {
    envs::TaskRegistry reg;
    envs::grid::register_grid_tasks(reg);
#ifdef RPN_WITH_BULLET
    envs::kitchen::register_kitchen_tasks(reg);
#endif
    return reg;
  }();
  return r;
}

// A numpy array that owns `values` (moved, not copied) with the given shape.
template <typename T>
py::array_t<T> to_numpy(std::vector<T>&& values, const std::vector<int64_t>& shape) {
  auto* owner = new std::vector<T>(std::move(values));
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  std::vector<py::ssize_t> dims(shape.begin(), shape.end());
  return py::array_t<T>(dims, owner->data(), free_when_done);
}

// A read-only numpy view of `data` kept alive by `base`.
template <typename T>
py::array_t<T> view(const std::vector<T>& data, std::vector<py::ssize_t> shape, py::handle base) {
  py::array_t<T> a(shape, data.data(), base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// ---------------------------------------------------------------------------------------------
// Domains and goals

using symbolic::Atom;
using symbolic::Domain;
using symbolic::DomainPtr;
using symbolic::Goal;

// pybind11 holders cannot be shared_ptr<const T>: Python sees shared_ptr<Domain>, always used
// const.
using DomainHolder = std::shared_ptr<Domain>;
DomainHolder hold(const DomainPtr& d) { return std::const_pointer_cast<Domain>(d); }

// A goal with the domain it belongs to.
struct PyGoal {
  DomainPtr domain;
  Goal goal;
  std::string text() const { return symbolic::format_goal(*domain, goal); }
};

PyGoal parse(const DomainPtr& domain, const std::string& text) {
  return PyGoal{domain, take(symbolic::parse_goal(*domain, text))};
}

py::array_t<uint8_t> goal_classes(const PyGoal& g) {
  return to_numpy(g.goal.to_classes(*g.domain),
                  {g.domain->num_entities(), g.domain->num_predicates()});
}

py::array_t<float> goal_one_hot(const PyGoal& g) {
  return to_numpy(g.goal.to_one_hot(*g.domain),
                  {g.domain->num_entities(), g.domain->num_predicates(), 3});
}

PyGoal goal_from_classes(const DomainHolder& domain, py::array_t<uint8_t, py::array::c_style> a) {
  if (a.size() != domain->num_cells()) {
    raise(Error{"goal classes: " + std::to_string(a.size()) +
                " cells, the domain has E*P = " + std::to_string(domain->num_cells())});
  }
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (a.data()[i] > 2) raise(Error{"goal classes: values must be 0 (False), 1 (True), 2 (Null)"});
  }
  return PyGoal{domain, Goal::from_classes(*domain, std::span(a.data(), size_t(a.size())))};
}

// A goal given as text or as a Goal of the right domain.
Goal to_goal(const DomainPtr& domain, const py::handle& g) {
  if (py::isinstance<py::str>(g)) return take(symbolic::parse_goal(*domain, g.cast<std::string>()));
  const auto& pg = g.cast<const PyGoal&>();
  if (pg.domain->name() != domain->name()) {
    raise(Error{"the goal belongs to the '" + pg.domain->name() + "' domain, not '" +
                domain->name() + "'"});
  }
  return pg.goal;
}

py::list atom_list(const Domain& d, const std::vector<Atom>& atoms) {
  py::list out;
  for (const auto& a : atoms) out.append(symbolic::format_atom(d, a));
  return out;
}

// ---------------------------------------------------------------------------------------------
// The Gymnasium-shaped env

class PyEnv {
 public:
  PyEnv(std::unique_ptr<envs::Env> env) : env_(std::move(env)) {
    grid_ = dynamic_cast<envs::grid::GridEnv*>(env_.get());
    domain_ = env_->domain();
  }

  envs::Env& env() { return *env_; }
  const envs::Env& env() const { return *env_; }
  const DomainPtr& domain() const { return domain_; }
  bool has_primitive_actions() const { return grid_ != nullptr; }
  bool has_reset() const { return has_reset_; }

  // Gymnasium reset: a given seed restarts the seed sequence, none continues it.
  py::tuple reset(std::optional<uint64_t> seed, const py::object& options) {
    if (!options.is_none() && py::len(options) > 0) {
      raise(Error{"reset: options are not supported (got " + py::str(options).cast<std::string>() +
                  ")"});
    }
    if (seed.has_value()) {
      base_seed_ = *seed;
      resets_ = 0;
      episode_seed_ = *seed;
    } else {
      episode_seed_ = derive_seed(base_seed_, "python-reset", resets_);
    }
    ++resets_;
    {
      py::gil_scoped_release release;
      env_->reset(episode_seed_);
    }
    has_reset_ = true;
    macros_ = 0;
    primitive_steps_ = 0;
    goal_ = take(Goal::make(*domain_, env_->problem().goal));
    goal_text_ = py::str(symbolic::format_goal(*domain_, goal_));
    goal_classes_ =
        to_numpy(goal_.to_classes(*domain_), {domain_->num_entities(), domain_->num_predicates()});
    py::dict info = base_info();
    info["seed"] = episode_seed_;
    return py::make_tuple(observation(), info);
  }

  // A primitive action (int) or a macro step (a subgoal as text or Goal).
  py::tuple step(const py::handle& action) {
    require_reset();
    if (py::isinstance<py::int_>(action) && !py::isinstance<py::bool_>(action)) {
      return primitive_step(action.cast<int>());
    }
    if (py::isinstance<py::str>(action) || py::isinstance<PyGoal>(action)) {
      return macro_step(to_goal(domain_, action));
    }
    raise(
        Error{"step: the action must be an int (a primitive action) or a subgoal (str or "
              "rpn.Goal), got " +
              py::repr(action).cast<std::string>()});
  }

  py::array_t<uint8_t> observation() const {
    auto o = env_->observe();
    return to_numpy(std::move(o.data), o.shape);
  }

  py::array_t<uint8_t> symbolic_state() const {
    return to_numpy(env_->symbolic_state(), {domain_->num_entities(), domain_->num_predicates()});
  }

  py::array_t<uint8_t> render() const {
    Image img;
    {
      py::gil_scoped_release release;
      img = env_->render_image();
    }
    return to_numpy(std::move(img.rgb), {img.height, img.width, 3});
  }

  py::dict extras() const {
    py::dict out;
    for (auto& a : env_->extras()) out[py::str(a.name)] = to_numpy(std::move(a.data), a.shape);
    return out;
  }

  PyGoal goal() const {
    require_reset();
    return PyGoal{domain_, goal_};
  }
  uint64_t episode_seed() const { return episode_seed_; }
  int max_primitive_steps() const { return grid_ != nullptr ? grid_->max_steps() : 0; }

 private:
  void require_reset() const {
    if (!has_reset_) raise(Error{"call reset() first"});
  }

  py::dict base_info() const {
    py::dict info;
    info["symbolic_state"] = symbolic_state();
    info["goal"] = goal_text_;
    info["goal_classes"] = goal_classes_;
    return info;
  }

  py::tuple primitive_step(int action) {
    if (grid_ == nullptr) {
      raise(Error{"step: the '" + env_->task().domain +
                  "' domain has no primitive actions here; step with a subgoal (a macro)"});
    }
    if (action < 0 || action >= static_cast<int>(grid_->action_names().size())) {
      raise(Error{"step: action " + std::to_string(action) + " is outside [0, " +
                  std::to_string(grid_->action_names().size()) + ")"});
    }
    auto s = grid_->step(action);
    ++primitive_steps_;
    py::dict info = base_info();
    info["stuck"] = s.info.stuck;
    info["step_count"] = s.info.step_count;
    return py::make_tuple(to_numpy(std::move(s.observation.data), s.observation.shape),
                          s.terminated ? 1.0 : 0.0, s.terminated, s.truncated, info);
  }

  py::tuple macro_step(const Goal& subgoal) {
    if (subgoal.empty()) raise(Error{"step: the subgoal is empty"});
    envs::MacroOutcome m;
    bool done = false;
    {
      py::gil_scoped_release release;
      m = env_->execute(subgoal);
      done = env_->holds(goal_);
    }
    ++macros_;
    const bool truncated = !done && macros_ >= env_->task().max_planner_calls;
    py::dict info = base_info();
    const char* status = m.status == envs::MacroStatus::kOk                  ? "ok"
                         : m.status == envs::MacroStatus::kControllerFailure ? "controller_failure"
                                                                             : "bad_goal";
    info["macro_status"] = status;
    info["macro_detail"] = m.detail;
    info["primitive_actions"] = m.primitive_actions;
    info["subgoal_holds"] = env_->holds(subgoal);
    info["macros"] = macros_;
    return py::make_tuple(observation(), done ? 1.0 : 0.0, done, truncated, info);
  }

  std::unique_ptr<envs::Env> env_;
  envs::grid::GridEnv* grid_ = nullptr;
  DomainPtr domain_;
  bool has_reset_ = false;
  uint64_t base_seed_ = 0;
  uint64_t resets_ = 0;
  uint64_t episode_seed_ = 0;
  int macros_ = 0;
  int64_t primitive_steps_ = 0;
  Goal goal_;
  py::str goal_text_;
  py::array_t<uint8_t> goal_classes_;
};

// The C++ side of the step-overhead benchmark (bench/python_bench.py): `steps` primitive steps of a
// grid env with actions cycling through `actions`, resetting from seed, seed+1, ... whenever an
// episode terminates or truncates. Returns the loop's CPU seconds (this thread's).
double bench_cpp_steps(const std::string& task, const std::vector<int>& actions, int64_t steps,
                       uint64_t seed) {
  auto env = take(envs::grid::make_grid_env(task));
  py::gil_scoped_release release;
  env->gym_reset(seed);
  timespec t0{}, t1{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
  int64_t sink = 0;
  for (int64_t i = 0; i < steps; ++i) {
    auto s = env->step(actions[static_cast<size_t>(i) % actions.size()]);
    sink += s.observation.data[0];
    if (s.terminated || s.truncated) env->gym_reset(++seed);
  }
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
  (void)sink;
  return static_cast<double>(t1.tv_sec - t0.tv_sec) +
         1e-9 * static_cast<double>(t1.tv_nsec - t0.tv_nsec);
}

std::unique_ptr<PyEnv> make_env(const std::string& task, bool teleport) {
  std::unique_ptr<envs::Env> env;
  {
    py::gil_scoped_release release;
    auto r = registry().make(task);
    if (r.ok()) env = std::move(*r);
    if (!r.ok()) {
      py::gil_scoped_acquire acquire;
      raise(r.error());
    }
  }
  env->set_teleport(teleport);
  return std::make_unique<PyEnv>(std::move(env));
}

// ---------------------------------------------------------------------------------------------
// Planners

struct PyPlanner {
  std::string name;
  eval::PlannerFactory factory;                // new planners for evaluate()'s workers
  nlohmann::json model;                        // provenance, null for the oracle
  std::string task;                            // the task the planner was checked against
  std::unique_ptr<planning::Planner> planner;  // for plan()
};

py::dict round_dict(const Domain& d, const planning::PlanRound& r) {
  py::dict out;
  out["depth"] = r.depth;
  out["goal"] = symbolic::format_goal(d, r.goal);
  const auto& s = r.serialization;
  py::list blocks;
  for (const auto& b : s.blocks) {
    py::list atoms;
    for (int i : b) atoms.append(symbolic::format_atom(d, s.atoms[static_cast<size_t>(i)]));
    blocks.append(atoms);
  }
  py::list satisfied;
  for (size_t k = 0; k < s.atoms.size(); ++k) {
    if (k < s.satisfied.size() && s.satisfied[k] != 0) {
      satisfied.append(symbolic::format_atom(d, s.atoms[k]));
    }
  }
  out["atoms"] = atom_list(d, s.atoms);
  out["satisfied"] = satisfied;
  out["blocks"] = blocks;
  out["focus_block"] = s.focus_block;
  out["serialization"] = std::string(planning::serialize_cause_name(s.cause));
  out["focus"] =
      r.focus.empty() ? py::object(py::none()) : py::object(py::str(format_goal(d, r.focus)));
  out["regressed"] = r.regressed;
  out["precondition"] =
      r.regressed ? py::object(py::str(format_goal(d, r.precondition))) : py::object(py::none());
  out["p_reachable"] = r.p_reachable;
  out["reachable"] = r.reachable;
  return out;
}

py::dict plan_dict(const DomainPtr& domain, const planning::PlanResult& r) {
  py::dict out;
  out["status"] = std::string(planning::plan_status_name(r.status));
  out["subgoal"] = r.status == planning::PlanStatus::kSubgoal
                       ? py::object(py::cast(PyGoal{domain, r.subgoal}))
                       : py::object(py::none());
  out["detail"] = r.detail;
  py::list trace;
  for (const auto& round : r.trace) trace.append(round_dict(*domain, round));
  out["trace"] = trace;
  out["text"] = planning::format_plan(*domain, r);
  return out;
}

eval::PlannerChoice choice(std::string planner, std::optional<std::string> model,
                           std::string serialization, int max_depth, bool plain_torch) {
  eval::PlannerChoice c;
  c.planner = std::move(planner);
  if (model) c.model = std::filesystem::path(*model);
  c.serialization = std::move(serialization);
  c.max_depth = max_depth;
  c.plain_torch = plain_torch;
  return c;
}

std::unique_ptr<PyPlanner> make_planner(const eval::PlannerChoice& c, const std::string& task) {
  auto out = std::make_unique<PyPlanner>();
  {
    py::gil_scoped_release release;
    Result<eval::PlannerSelection> sel = Error{""};
    auto probe = registry().make(task);
    if (probe.ok()) {
      (*probe)->reset(0);  // a valid state for the checkpoint's observation-shape check
      sel = eval::select_planner(c, **probe);
    }
    Result<std::unique_ptr<planning::Planner>> p = Error{""};
    if (probe.ok() && sel.ok()) p = sel->factory();
    py::gil_scoped_acquire acquire;
    if (!probe.ok()) raise(probe.error());
    if (!sel.ok()) raise(sel.error());
    if (!p.ok()) raise(p.error());
    out->name = sel->name;
    out->factory = sel->factory;
    out->model = sel->model;
    out->planner = std::move(*p);
  }
  out->task = task;
  return out;
}

py::object json_to_py(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

py::dict evaluate(PyPlanner& planner, const std::string& task, int trials, int seeds, uint64_t seed,
                  int workers, int max_calls, bool progress) {
  eval::EvalOptions options;
  options.trials = trials;
  options.seeds = seeds;
  options.first_seed = seed;
  options.workers = workers;
  options.max_planner_calls = max_calls;
  options.progress = progress;
  Result<eval::EvalReport> report = Error{""};
  {
    py::gil_scoped_release release;
    const auto* reg = &registry();
    report = eval::evaluate(
        options, [reg, task]() { return reg->make(task); }, planner.factory);
  }
  if (!report.ok()) raise(report.error());
  nlohmann::json prov = provenance_json("python: rpn.evaluate(" + task + ")");
  py::dict out = json_to_py(eval::report_to_json(*report, prov, planner.model)).cast<py::dict>();
  out["text"] = eval::format_report(*report);
  out["wall_seconds"] = report->wall_seconds;
  out["cpu_seconds"] = report->cpu_seconds;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Datasets: the C++ reader, its arrays as numpy views

struct PyDataset {
  data::Dataset d;
};

py::dict dataset_arrays(py::object self) {
  const data::Dataset& d = self.cast<const PyDataset&>().d;
  const auto& info = d.info;
  const py::ssize_t s = d.num_steps(), e = info.num_entities, p = info.num_predicates;
  const py::ssize_t tl = d.num_levels_total();
  std::vector<py::ssize_t> obs{s};
  for (auto x : info.observation_shape) obs.push_back(x);
  py::dict a;
  a["episodes/step_offset"] = view(d.episode_offset, {d.num_episodes() + 1}, self);
  a["episodes/seed"] = view(d.episode_seed, {d.num_episodes()}, self);
  a["episodes/index"] = view(d.episode_index, {d.num_episodes()}, self);
  a["episodes/rejected"] = view(d.episode_rejected, {d.num_episodes()}, self);
  a["episodes/goal_offset"] = view(d.goal_offset, {d.num_episodes() + 1}, self);
  a["episodes/goal_atoms"] =
      view(d.goal_atoms, {static_cast<py::ssize_t>(d.goal_atoms.size() / 3), 3}, self);
  a["steps/action"] = view(d.action, {s}, self);
  a["steps/observation"] = view(d.observation, obs, self);
  a["steps/symbolic"] = view(d.symbolic, {s, e, p}, self);
  a["steps/level_offset"] = view(d.level_offset, {s + 1}, self);
  a["levels/goal"] = view(d.goal, {tl, e, p}, self);
  a["levels/goal_mask"] = view(d.goal_mask, {tl, e, p}, self);
  a["levels/focus"] = view(d.focus, {tl, e, p}, self);
  a["levels/reachable"] = view(d.reachable, {tl}, self);
  a["steps/satisfied_offset"] = view(d.satisfied_offset, {s + 1}, self);
  a["labels/satisfied"] =
      view(d.satisfied,
           {static_cast<py::ssize_t>(d.satisfied.size()) / info.satisfied_width(),
            info.satisfied_width()},
           self);
  a["steps/dependency_offset"] = view(d.dependency_offset, {s + 1}, self);
  a["labels/dependency"] =
      view(d.dependency,
           {static_cast<py::ssize_t>(d.dependency.size()) / info.dependency_width(),
            info.dependency_width()},
           self);
  for (const auto& x : d.extras) {
    std::vector<py::ssize_t> shape{s};
    for (auto v : x.shape) shape.push_back(v);
    a[py::str("extras/" + x.name)] = view(x.data, shape, self);
  }
  return a;
}

py::dict dataset_info(const data::DatasetInfo& i) {
  py::dict out;
  out["format_version"] = i.format_version;
  out["task"] = i.task;
  out["domain"] = i.domain;
  out["num_objects"] = i.num_objects;
  out["num_entities"] = i.num_entities;
  out["num_predicates"] = i.num_predicates;
  out["observation_shape"] = i.observation_shape;
  out["action_names"] = i.action_names;
  out["done_action"] = i.done_action;
  out["seed"] = i.seed;
  out["generator_config"] = i.generator_config;
  out["git_revision"] = i.git_revision;
  const data::DatasetNames names = data::dataset_names(i);
  out["entity_names"] = names.entities;
  out["predicate_names"] = names.predicates;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Raw network outputs of a checkpoint through libtorch (models::Predictor), for parity checks

#ifdef RPN_WITH_TORCH
struct PyPredictor {
  models::Predictor p;
  DomainPtr domain;
};

std::vector<Atom> atoms_of(const PyPredictor& p,
                           const std::vector<std::tuple<int, int, bool>>& in) {
  const auto& c = p.p.config();
  std::vector<Atom> out;
  for (const auto& [e, pr, v] : in) {
    if (e < 0 || e >= c.num_entities || pr < 0 || pr >= c.num_predicates) {
      raise(Error{"atom (" + std::to_string(e) + ", " + std::to_string(pr) +
                  ") is outside the model's E x P"});
    }
    out.push_back(Atom{e, pr, v});
  }
  return out;
}

std::vector<uint8_t> classes_of(const PyPredictor& p, py::array_t<uint8_t, py::array::c_style> a) {
  if (a.size() != p.p.config().cells()) {
    raise(Error{"goal classes: " + std::to_string(a.size()) +
                " cells, the model has E*P = " + std::to_string(p.p.config().cells())});
  }
  std::vector<uint8_t> out(a.data(), a.data() + a.size());
  for (auto c : out) {
    if (c > 2) raise(Error{"goal classes: values must be 0 (False), 1 (True), 2 (Null)"});
  }
  return out;
}
#endif

}  // namespace

}  // namespace rpn::python

PYBIND11_MODULE(_core, m) {
  using namespace rpn;
  using namespace rpn::python;
  m.doc() = "rpn: Regression Planning Networks (C++ core bindings; see docs/python.md)";
  error_type() = py::reinterpret_borrow<py::object>(
      PyErr_NewException("rpn.Error", PyExc_ValueError, nullptr));
  m.attr("Error") = error_type();
  m.attr("__version__") = RPN_VERSION;
  m.attr("git_revision") = git_revision();
#ifdef RPN_WITH_TORCH
  m.attr("with_torch") = true;
#else
  m.attr("with_torch") = false;
#endif
#ifdef RPN_WITH_BULLET
  m.attr("with_kitchen") = true;
#else
  m.attr("with_kitchen") = false;
#endif

  // Tasks and domains.
  m.def("tasks", [] {
    py::list out;
    for (const auto& t : registry().tasks()) {
      py::dict d;
      d["name"] = t.name;
      d["domain"] = t.domain;
      d["description"] = t.description;
      d["max_planner_calls"] = t.max_planner_calls;
      out.append(d);
    }
    return out;
  });
  m.def(
      "domain", [](const std::string& name) { return hold(take(registry().domain(name))); },
      py::arg("name"));

  py::class_<Domain, DomainHolder>(m, "Domain")
      .def_property_readonly("name", &Domain::name)
      .def_property_readonly("num_objects", &Domain::num_objects)
      .def_property_readonly("num_entities", &Domain::num_entities)
      .def_property_readonly("num_predicates", &Domain::num_predicates)
      .def_property_readonly("objects",
                             [](const Domain& d) {
                               std::vector<std::string> out;
                               for (const auto& o : d.spec().objects) out.push_back(o.name);
                               return out;
                             })
      .def_property_readonly("object_types",
                             [](const Domain& d) {
                               std::vector<std::string> out;
                               for (const auto& o : d.spec().objects) out.push_back(o.type);
                               return out;
                             })
      .def_property_readonly("predicates",
                             [](const Domain& d) {
                               std::vector<std::string> out;
                               for (const auto& p : d.spec().predicates) out.push_back(p.name);
                               return out;
                             })
      .def_property_readonly("predicate_arities",
                             [](const Domain& d) {
                               std::vector<int> out;
                               for (const auto& p : d.spec().predicates) out.push_back(p.arity);
                               return out;
                             })
      .def_property_readonly("entities",
                             [](const Domain& d) {
                               std::vector<std::string> out;
                               for (int e = 0; e < d.num_entities(); ++e) {
                                 out.push_back(d.entity_name(e));
                               }
                               return out;
                             })
      .def(
          "parse_goal", [](const DomainHolder& d, const std::string& t) { return parse(d, t); },
          py::arg("text"))
      .def("goal_from_classes", &goal_from_classes, py::arg("classes"))
      .def("__repr__", [](const Domain& d) {
        return "<rpn.Domain '" + d.name() + "': " + std::to_string(d.num_objects()) + " objects, " +
               std::to_string(d.num_entities()) + " entities, " +
               std::to_string(d.num_predicates()) + " predicates>";
      });

  py::class_<PyGoal>(m, "Goal")
      .def_property_readonly("domain", [](const PyGoal& g) { return hold(g.domain); })
      .def_property_readonly("text", &PyGoal::text)
      .def_property_readonly("atoms",
                             [](const PyGoal& g) {
                               std::vector<std::tuple<int, int, bool>> out;
                               for (const auto& a : g.goal.atoms()) {
                                 out.emplace_back(a.entity, a.predicate, a.value);
                               }
                               return out;
                             })
      .def_property_readonly("atom_texts",
                             [](const PyGoal& g) { return atom_list(*g.domain, g.goal.atoms()); })
      .def("classes", &goal_classes, "(E x P) uint8: 0 False, 1 True, 2 Null")
      .def("one_hot", &goal_one_hot, "(E x P x 3) float32 one-hot in class order")
      .def(
          "holds",
          [](const PyGoal& g, py::array_t<uint8_t, py::array::c_style> state) {
            if (state.size() != g.domain->num_cells()) {
              raise(Error{"state: " + std::to_string(state.size()) +
                          " cells, expected E*P = " + std::to_string(g.domain->num_cells())});
            }
            symbolic::SymbolicState s(state.data(), state.data() + state.size());
            return g.goal.holds(s, *g.domain);
          },
          py::arg("symbolic_state"))
      .def("__len__", [](const PyGoal& g) { return g.goal.size(); })
      .def("__str__", &PyGoal::text)
      .def("__repr__", [](const PyGoal& g) { return "rpn.Goal('" + g.text() + "')"; })
      .def("__eq__", [](const PyGoal& a, const PyGoal& b) {
        return a.domain->name() == b.domain->name() && a.goal == b.goal;
      });

  // Envs.
  py::class_<PyEnv>(m, "Env", py::dynamic_attr())
      .def("reset", &PyEnv::reset, py::kw_only(), py::arg("seed") = py::none(),
           py::arg("options") = py::none())
      .def("step", &PyEnv::step, py::arg("action"))
      .def("render", &PyEnv::render, "(H x W x 3) uint8 RGB frame")
      .def("render_text", [](const PyEnv& e) { return e.env().render_text(); })
      .def("observe", &PyEnv::observation)
      .def("symbolic_state", &PyEnv::symbolic_state)
      .def("extras", &PyEnv::extras)
      .def("holds", [](const PyEnv& e,
                       const py::handle& g) { return e.env().holds(to_goal(e.domain(), g)); })
      .def("close", [](PyEnv&) {})
      .def_property_readonly("goal", &PyEnv::goal)
      .def_property_readonly("episode_seed", &PyEnv::episode_seed)
      .def_property_readonly("domain", [](const PyEnv& e) { return hold(e.domain()); })
      .def_property_readonly("task", [](const PyEnv& e) { return e.env().task().name; })
      .def_property_readonly("domain_name", [](const PyEnv& e) { return e.env().task().domain; })
      .def_property_readonly("max_planner_calls",
                             [](const PyEnv& e) { return e.env().task().max_planner_calls; })
      .def_property_readonly("max_primitive_steps", &PyEnv::max_primitive_steps)
      .def_property_readonly("has_primitive_actions", &PyEnv::has_primitive_actions)
      .def_property_readonly("action_names",
                             [](const PyEnv& e) {
                               auto n = e.env().action_names();
                               return std::vector<std::string>(n.begin(), n.end());
                             })
      .def_property_readonly("done_action", [](const PyEnv& e) { return e.env().done_action(); })
      .def_property_readonly("observation_shape",
                             [](const PyEnv& e) { return e.env().observe().shape; })
      .def_property_readonly("problem_steps", [](const PyEnv& e) {
        py::list out;
        for (const auto& s : e.env().problem().steps) out.append(atom_list(*e.domain(), s));
        return out;
      });
  m.def("_make_env", &make_env, py::arg("task"), py::arg("teleport") = false);
  m.def("_bench_cpp_steps", &bench_cpp_steps, py::arg("task"), py::arg("actions"), py::arg("steps"),
        py::arg("seed"));

  // Planners.
  py::class_<PyPlanner>(m, "Planner")
      .def_readonly("name", &PyPlanner::name)
      .def_readonly("task", &PyPlanner::task)
      .def_property_readonly("model", [](const PyPlanner& p) { return json_to_py(p.model); })
      .def(
          "plan",
          [](PyPlanner& p, PyEnv& env, const py::object& goal) {
            Goal g = goal.is_none() ? env.goal().goal : to_goal(env.domain(), goal);
            if (g.empty()) raise(Error{"plan: the goal is empty"});
            planning::PlanResult r;
            {
              py::gil_scoped_release release;
              r = p.planner->plan(env.env(), g);
            }
            return plan_dict(env.domain(), r);
          },
          py::arg("env"), py::arg("goal") = py::none());
  m.def(
      "_make_planner",
      [](const std::string& planner, std::optional<std::string> model, const std::string& task,
         const std::string& serialization, int max_depth, bool plain_torch) {
        return make_planner(choice(planner, model, serialization, max_depth, plain_torch), task);
      },
      py::arg("planner"), py::arg("model"), py::arg("task"), py::arg("serialization") = "paper",
      py::arg("max_depth") = 10, py::arg("plain_torch") = false);
  m.def("_evaluate", &evaluate, py::arg("planner"), py::arg("task"), py::arg("trials"),
        py::arg("seeds"), py::arg("seed"), py::arg("workers"), py::arg("max_calls"),
        py::arg("progress"));

  // Datasets.
  py::class_<PyDataset>(m, "_Dataset")
      .def_property_readonly("info", [](const PyDataset& d) { return dataset_info(d.d.info); })
      .def_property_readonly("num_episodes", [](const PyDataset& d) { return d.d.num_episodes(); })
      .def_property_readonly("num_steps", [](const PyDataset& d) { return d.d.num_steps(); })
      .def("arrays", &dataset_arrays)
      .def_property_readonly("layout",
                             [](const PyDataset& d) {
                               return py::module_::import("json").attr("loads")(
                                   data::dataset_layout_json(d.d.info, d.d.extra_specs()));
                             })
      .def("content_hash", [](const PyDataset& d) { return data::content_hash(d.d); });
  m.def("_read_dataset", [](const std::string& path) {
    auto out = std::make_unique<PyDataset>();
    Status st = ok_status();
    {
      py::gil_scoped_release release;
      st = data::read_dataset_into(path, &out->d);
    }
    check(st);
    return out;
  });

#ifdef RPN_WITH_TORCH
  py::class_<PyPredictor>(m, "_Predictor")
      .def_property_readonly(
          "config", [](const PyPredictor& p) { return json_to_py(p.p.config().to_json()); })
      .def("set_state",
           [](PyPredictor& p, py::array_t<uint8_t, py::array::c_style> obs) {
             envs::Observation o;
             for (py::ssize_t i = 0; i < obs.ndim(); ++i) o.shape.push_back(obs.shape(i));
             o.data.assign(obs.data(), obs.data() + obs.size());
             check(p.p.set_state(o));
           })
      .def("satisfied",
           [](PyPredictor& p, const std::vector<std::tuple<int, int, bool>>& atoms) {
             auto a = atoms_of(p, atoms);
             return to_numpy(p.p.satisfied(a), {static_cast<int64_t>(a.size()), 2});
           })
      .def("dependency",
           [](PyPredictor& p, const std::vector<std::tuple<int, int, bool>>& atoms) {
             auto a = atoms_of(p, atoms);
             const int64_t k = static_cast<int64_t>(a.size());
             return to_numpy(p.p.dependency(a), {k < 2 ? 0 : k * (k - 1), 2});
           })
      .def("preimage_reachable",
           [](PyPredictor& p, py::array_t<uint8_t, py::array::c_style> classes) {
             const auto& c = p.p.config();
             auto r = p.p.preimage_reachable(classes_of(p, classes));
             return py::make_tuple(
                 to_numpy(std::move(r.preimage), {c.num_entities, c.num_predicates, 3}),
                 to_numpy(std::vector<float>{r.reachable[0], r.reachable[1]}, {2}));
           })
      .def("subgoal",
           [](PyPredictor& p, py::array_t<uint8_t, py::array::c_style> classes) {
             const auto& c = p.p.config();
             return to_numpy(p.p.subgoal(classes_of(p, classes)),
                             {c.num_entities, c.num_predicates, 3});
           })
      .def("focus", [](PyPredictor& p, py::array_t<uint8_t, py::array::c_style> classes) {
        const auto& c = p.p.config();
        return to_numpy(p.p.focus(classes_of(p, classes)), {c.num_entities, c.num_predicates, 3});
      });
  m.def("_load_predictor", [](const std::string& path) {
    Result<models::Predictor> r = Error{""};
    {
      py::gil_scoped_release release;
      r = models::Predictor::load(path);
    }
    return std::make_unique<PyPredictor>(PyPredictor{take(std::move(r)), nullptr});
  });
#endif
}
