#include <fmt/format.h>

#include <optional>
#include <set>
#include <utility>

#include "rpn/base/files.h"
#include "rpn/base/provenance.h"
#include "rpn/eval/episode_record.h"
#include "rpn/planning/ground_truth_oracle.h"
#include "rpn/planning/learned/learned_planners.h"
#include "rpn/reproduce/pipeline_stages.h"

// The stages that run planners: evaluations and the replayed example episodes (pipeline_stages.h;
// data and training stages are pipeline_stages.cc).

namespace rpn::reproduce {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- evaluation -------------------------------------------------------------------------------

namespace {

// The planner factory of `planner` on `task`: the oracle, or the trained model of `model_info`
// (a train stage info); `model` receives the model's provenance.
Result<eval::PlannerFactory> planner_factory(const envs::TaskRegistry& registry,
                                             const fs::path& out, const std::string& task,
                                             const std::string& planner, const json& model_info,
                                             const planning::PlanOptions& plan, json& model) {
  auto probe = registry.make(task);
  if (!probe.ok()) return probe.error();
  (*probe)->reset(0);
  if (planner == "oracle") {
    const symbolic::DomainPtr domain = (*probe)->domain();
    return eval::PlannerFactory(
        [domain, plan]() { return planning::make_oracle_planner(domain, plan); });
  }
  const fs::path path = out / model_info["path"].get<std::string>();
  auto loaded = planning::learned::load_planner_model(path, **probe);
  if (!loaded.ok()) return loaded.error();
  if (loaded->planner_name != planner) {
    return Error{fmt::format("{} holds a '{}' model, expected '{}'", path.string(),
                             loaded->planner_name, planner)};
  }
  model = loaded->provenance;
  model["path"] = model_info["path"];
  model["sha256"] = model_info["sha256"];
  auto shared = loaded->model;
  return eval::PlannerFactory(
      [shared, plan]() { return planning::learned::make_learned_planner(shared, plan); });
}

// A stage's JSON output, read back after the stage (run or reused).
Result<json> read_json(const fs::path& path) {
  auto text = read_file(path);
  if (!text.ok()) return text.error();
  try {
    return json::parse(*text);
  } catch (const json::exception& ex) {
    return Error{fmt::format("{}: not JSON ({})", path.string(), ex.what())};
  }
}

// The evaluations' planner options: the paper's serialization, M = 10.
planning::PlanOptions eval_plan_options() {
  planning::PlanOptions plan;
  plan.serialize.mode = planning::SerializationMode::kPaper;
  return plan;
}

}  // namespace

Result<json> run_eval_stage(StageCache& cache, const envs::TaskRegistry& registry,
                            const ReproduceOptions& o, const EvalStage& s) {
  const bool oracle = s.planner == "oracle";
  planning::PlanOptions plan = eval_plan_options();
  plan.serialize.mode = s.serialization;
  plan.serialize.tie_break = s.tie_break;
  const eval::EvalOptions& e = s.eval;
  json config = {{"stage", "eval"},
                 {"task", s.task},
                 {"planner", s.planner},
                 {"model_sha256", oracle ? json(nullptr) : s.model["sha256"]},
                 {"trials", e.trials},
                 {"seeds", e.seeds},
                 {"first_seed", e.first_seed},
                 {"max_planner_calls", e.max_planner_calls},
                 {"max_expert_tries", e.max_expert_tries},
                 {"serialization",
                  s.serialization == planning::SerializationMode::kPaper ? "paper" : "reference"},
                 {"max_depth", plan.max_depth}};
  // Absent at their defaults, so earlier records stay valid.
  if (s.tie_break != planning::TieBreak::kLowest) {
    config["tie_break"] = planning::tie_break_name(s.tie_break);
  }
  if (e.freeze_distractors) config["freeze_distractors"] = true;
  for (const auto& [k, v] : s.extra_config.items()) config[k] = v;
  auto info = cache.run({s.name, s.out, {s.out}, config, {}}, [&]() -> Result<json> {
    RPN_RETURN_IF_ERROR(e.validate());
    RPN_RETURN_IF_ERROR(plan.validate());
    json model = nullptr;
    auto factory = planner_factory(registry, o.out, s.task, s.planner, s.model, plan, model);
    if (!factory.ok()) return factory.error();
    const std::string task = s.task;
    auto report = eval::evaluate(
        e, [&registry, task]() { return registry.make(task); }, *factory);
    if (!report.ok()) return report.error();
    const json j = eval::report_to_json(*report, provenance_json(o.command_line), model);
    RPN_RETURN_IF_ERROR(write_file_atomic(s.out, j.dump(2) + "\n"));
    return json{{"success_rate", j["success_rate"]}, {"wall_seconds", report->wall_seconds}};
  });
  if (!info.ok()) return info.error();
  auto read = read_json(s.out);
  if (!read.ok()) return read.error();
  json results = std::move(*read);
  results["path"] = cache.rel(s.out);
  results["sha256"] = (*info)["outputs"][cache.rel(s.out)];
  return results;
}

// ---- example episodes -------------------------------------------------------------------------

std::vector<EpisodePick> pick_episodes(const std::vector<json>& evals) {
  std::optional<EpisodePick> success;
  std::map<std::string, EpisodePick> failure;  // by outcome key, the first listed
  for (const auto& e : evals) {
    const json config = e.value("config", json::object());
    const json seeds = config.value("seeds", json::array());
    const int trials = config.value("trials", 0);
    const json listed = e.value("failures", json::array());
    std::set<std::pair<uint64_t, int>> failed;
    for (const auto& f : listed) {
      const std::pair<uint64_t, int> key{f.value("seed", uint64_t{0}), f.value("trial", 0)};
      failed.insert(key);
      const std::string kind = f.value("outcome", "");
      if (!kind.empty() && !failure.count(kind)) failure[kind] = {key.first, key.second, kind};
    }
    // Whether the list holds every failure, else where its knowledge ends.
    int64_t failures = 0;
    for (const auto& s : e.value("per_seed", json::array())) {
      failures += s.value("trials", 0) -
                  s.value("outcomes", json::object()).value(std::string("success"), 0);
    }
    const bool complete = failures == static_cast<int64_t>(listed.size());
    std::pair<uint64_t, int> last{0, -1};
    if (!listed.empty())
      last = {listed.back().value("seed", uint64_t{0}), listed.back().value("trial", 0)};
    for (size_t k = 0; k < seeds.size() && !success; ++k) {
      const uint64_t seed = seeds[k].get<uint64_t>();
      for (int t = 0; t < trials && !success; ++t) {
        if (failed.count({seed, t})) continue;
        if (!complete && !(std::pair<uint64_t, int>{seed, t} < last)) break;
        success = EpisodePick{seed, t, "success"};
      }
    }
  }
  std::vector<EpisodePick> picks;
  if (success) picks.push_back(*success);
  for (eval::Outcome o : eval::kAllOutcomes) {
    auto it = failure.find(std::string(eval::outcome_key(o)));
    if (it != failure.end()) picks.push_back(it->second);
  }
  return picks;
}

namespace {

// Replays one pick with eval::record_episode into dir/s<seed>-t<trial>/; its index.json entry.
Result<json> replay_pick(const StageCache& cache, envs::Env& env, planning::Planner& planner,
                         const EpisodeStage& s, const EpisodePick& p, int max_calls,
                         const fs::path& dir) {
  eval::RecordOptions r;
  r.seed = p.seed;
  r.trial = p.trial;
  r.max_planner_calls = max_calls;
  r.dir = dir / fmt::format("s{}-t{}", p.seed, p.trial);
  r.gif = false;  // the viewer shows the frames; a GIF would double the bytes
  r.html = true;
  r.max_frames = s.max_frames;
  r.title = fmt::format("{}  {}  seed {}  trial {}", s.task, s.planner, p.seed, p.trial);
  auto rec = eval::record_episode(env, planner, r);
  if (!rec.ok()) {
    return Error{fmt::format("seed {} trial {}: {}", p.seed, p.trial, rec.error().message)};
  }
  const eval::EpisodeResult& ep = rec->result;
  const std::string outcome(eval::outcome_key(ep.outcome));
  if (outcome != p.expected) {  // e.g. a motion plan cut by its wall-time cap (K-16)
    cache.log(fmt::format("        episodes {} {}: seed {} trial {} replayed to {}, the "
                          "evaluation recorded {}",
                          s.task, s.planner, p.seed, p.trial, outcome, p.expected));
  }
  return json{{"seed", p.seed},
              {"trial", p.trial},
              {"expected", p.expected},
              {"outcome", outcome},
              {"detail", ep.detail},
              {"planner_calls", ep.planner_calls},
              {"macros", ep.macros},
              {"primitive_actions", ep.primitive_actions},
              {"subgoal_completion", ep.subgoal_completion},
              {"instance_seed", rec->instance_seed},
              {"frames", rec->frames},
              {"page", cache.rel(rec->page)}};
}

}  // namespace

Result<json> run_episode_stage(StageCache& cache, const envs::TaskRegistry& registry,
                               const ReproduceOptions& o, const EpisodeStage& s) {
  const bool oracle = s.planner == "oracle";
  const std::string name = fmt::format("{}-{}", s.task, s.planner);
  const fs::path dir = o.out / "episodes" / name;
  const fs::path index = dir / "index.json";
  const std::vector<EpisodePick> picks = pick_episodes(s.evals);
  planning::PlanOptions plan = eval_plan_options();
  plan.serialize.tie_break = s.tie_break;
  json jpicks = json::array();
  std::vector<fs::path> outputs = {index};
  for (const auto& p : picks) {
    jpicks.push_back({{"seed", p.seed}, {"trial", p.trial}, {"expected", p.expected}});
    outputs.push_back(dir / fmt::format("s{}-t{}", p.seed, p.trial) / "index.html");
  }
  const int max_calls =
      s.evals.empty()
          ? 0
          : s.evals.front().value("config", json::object()).value("max_planner_calls", 0);
  json config = {{"stage", "episodes"},
                 {"task", s.task},
                 {"planner", s.planner},
                 {"model_sha256", oracle ? json(nullptr) : s.model["sha256"]},
                 {"picks", jpicks},
                 {"max_planner_calls", max_calls},
                 {"max_frames", s.max_frames},
                 {"serialization", "paper"},
                 {"max_depth", plan.max_depth}};
  if (s.tie_break != planning::TieBreak::kLowest) {
    config["tie_break"] = planning::tie_break_name(s.tie_break);
  }
  auto info = cache.run(
      {fmt::format("episodes {} {}", s.task, s.planner), index, outputs, config, {}},
      [&]() -> Result<json> {
        std::error_code ec;
        fs::remove_all(dir, ec);  // pages of earlier picks
        json model = nullptr;
        auto factory = planner_factory(registry, o.out, s.task, s.planner, s.model, plan, model);
        if (!factory.ok()) return factory.error();
        auto env = registry.make(s.task);
        if (!env.ok()) return env.error();
        json list = json::array();
        for (const auto& p : picks) {
          auto planner = (*factory)();
          if (!planner.ok()) return planner.error();
          auto entry = replay_pick(cache, **env, **planner, s, p, max_calls, dir);
          if (!entry.ok()) return entry.error();
          list.push_back(std::move(*entry));
        }
        json eval_paths = json::array();
        for (const auto& e : s.evals) eval_paths.push_back(e.value("path", ""));
        const json j = {{"format", "rpn-reproduce-episodes"},
                        {"version", 1},
                        {"task", s.task},
                        {"planner", s.planner},
                        {"evals", eval_paths},
                        {"episodes", list}};
        RPN_RETURN_IF_ERROR(write_file_atomic(index, j.dump(2) + "\n"));
        return json{{"episodes", list.size()}};
      });
  if (!info.ok()) return info.error();
  auto read = read_json(index);
  if (!read.ok()) return read.error();
  json j = std::move(*read);
  j["path"] = cache.rel(index);
  return j;
}

Result<json> run_episode_stages(StageCache& cache, const envs::TaskRegistry& registry,
                                const ReproduceOptions& o,
                                const std::vector<EpisodeStage>& stages) {
  json all = json::array();
  for (const auto& s : stages) {
    auto r = run_episode_stage(cache, registry, o, s);
    if (!r.ok()) return r.error();
    all.push_back(std::move(*r));
  }
  return all;
}

}  // namespace rpn::reproduce
