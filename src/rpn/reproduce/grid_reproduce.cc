#include "rpn/reproduce/grid_reproduce.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/base/provenance.h"
#include "rpn/base/timer.h"
#include "rpn/data/dataset.h"
#include "rpn/data/generate.h"
#include "rpn/eval/evaluate.h"
#include "rpn/models/model_config.h"
#include "rpn/planning/ground_truth_oracle.h"
#include "rpn/planning/learned/learned_planners.h"
#include "rpn/reproduce/paper.h"
#include "rpn/reproduce/tables.h"
#include "rpn/train/train_data.h"
#include "rpn/train/trainer.h"

namespace rpn::reproduce {

namespace fs = std::filesystem;
using nlohmann::json;

ReproduceScale full_scale() { return {"full", 5000, 500, train::kDefaultEpochs, 1000, 5}; }
ReproduceScale quick_scale() { return {"quick", 1000, 200, 16, 100, 2}; }
ReproduceScale tiny_scale() { return {"tiny", 40, 20, 1, 6, 1}; }

json ReproduceScale::to_json() const {
  return {{"name", name},     {"train_demos", train_demos}, {"val_demos", val_demos},
          {"epochs", epochs}, {"trials", trials},           {"seeds", seeds}};
}

Status ReproduceOptions::validate() const {
  if (out.empty()) return Error{"--out: the results directory is required"};
  if (scale.train_demos < 1 || scale.val_demos < 1 || scale.epochs < 1 || scale.trials < 1 ||
      scale.seeds < 1) {
    return Error{fmt::format("scale '{}': every size must be >= 1", scale.name)};
  }
  if (workers < 1 || workers > 64)
    return Error{fmt::format("--workers {}: must be in 1..64", workers)};
  if (seed > (uint64_t{1} << 62)) return Error{fmt::format("--seed {}: must be < 2^62", seed)};
  if (paper.empty()) return Error{"the paper numbers file is required"};
  return ok_status();
}

namespace {

constexpr uint64_t kValSeedOffset = 1000000;  // docs/decisions.md D-5
constexpr int kMaxTries = 1000;
constexpr int kShardSize = 250;

struct DomainPlan {
  const char* name;
  const char* train_task;
};
constexpr DomainPlan kDomains[] = {{"doorkey", "doorkey-d2"}, {"roomgoal", "roomgoal-train"}};

fs::path record_of(const fs::path& output) { return fs::path(output.string() + ".stage.json"); }
fs::path pending_of(const fs::path& output) {
  return fs::path(output.string() + ".stage.pending.json");
}

class Pipeline {
 public:
  Pipeline(const envs::TaskRegistry& registry, const ReproduceOptions& options, PaperGrid paper)
      : registry_(registry), o_(options), paper_(std::move(paper)) {}

  Result<ReproduceResult> run();

 private:
  void log(const std::string& line) const {
    if (o_.log) {
      o_.log(line);
    } else {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    }
  }
  std::string rel(const fs::path& p) const { return fs::relative(p, o_.out).generic_string(); }
  std::string tag() const { return fmt::format("[{:2d}/{}]", stage_index_, total_stages_); }

  // A stage: reused when its record matches `config` and every output's sha256; else `work`
  // runs and the record is written. Returns the record's "info".
  Result<json> stage(const std::string& name, const fs::path& output,
                     const std::vector<fs::path>& outputs, const json& config,
                     const std::function<Result<json>()>& work);
  std::optional<json> finished_record(const fs::path& output, const json& config) const;

  Result<json> data_stage(const DomainPlan& d, bool validation);
  Result<json> train_stage(const DomainPlan& d, const std::string& kind);
  Result<json> eval_stage(const GridColumn& col, const std::string& planner);

  const envs::TaskRegistry& registry_;
  const ReproduceOptions& o_;
  PaperGrid paper_;
  ReproduceResult result_;
  int stage_index_ = 0;
  int total_stages_ = 0;
  std::map<std::string, json> data_info_;     // "doorkey-train" -> record info + sha
  std::map<std::string, json> model_info_;    // "doorkey-rpn" -> record info + sha
  std::map<std::string, json> eval_files_;    // "doorkey-d6 rpn" -> results JSON
};

std::optional<json> Pipeline::finished_record(const fs::path& output, const json& config) const {
  if (o_.force) return std::nullopt;
  auto text = read_file(record_of(output));
  if (!text.ok()) return std::nullopt;
  json rec;
  try {
    rec = json::parse(*text);
  } catch (const json::exception&) {
    return std::nullopt;
  }
  if (!rec.is_object() || rec.value("config", json()) != config) return std::nullopt;
  const json outs = rec.value("outputs", json::object());
  if (!outs.is_object() || outs.empty()) return std::nullopt;
  for (const auto& [path, sha] : outs.items()) {
    const fs::path p = o_.out / path;
    if (!fs::is_regular_file(p) || !sha.is_string()) return std::nullopt;
    auto actual = sha256_file(p);
    if (!actual.ok() || *actual != sha.get<std::string>()) return std::nullopt;
  }
  return rec;
}

Result<json> Pipeline::stage(const std::string& name, const fs::path& output,
                             const std::vector<fs::path>& outputs, const json& config,
                             const std::function<Result<json>()>& work) {
  ++stage_index_;
  Stopwatch clock;
  StageResult sr{name, false, 0.0, output};
  if (auto rec = finished_record(output, config)) {
    sr.reused = true;
    sr.seconds = clock.seconds();
    result_.stages.push_back(sr);
    log(fmt::format("{} {}: reused {} (recorded config matches)", tag(), name, rel(output)));
    json info = rec->value("info", json::object());
    info["outputs"] = rec->value("outputs", json::object());
    return info;
  }
  log(fmt::format("{} {}: running", tag(), name));
  std::error_code ec;
  fs::remove(record_of(output), ec);
  auto info = work();
  if (!info.ok()) return Error{fmt::format("{}: {}", name, info.error().message)};
  json outs = json::object();
  for (const auto& p : outputs) {
    auto sha = sha256_file(p);
    if (!sha.ok()) return Error{fmt::format("{}: {}", name, sha.error().message)};
    outs[rel(p)] = *sha;
  }
  sr.seconds = clock.seconds();
  json rec = {{"stage", name},         {"config", config},
              {"outputs", outs},       {"info", *info},
              {"seconds", sr.seconds}, {"provenance", provenance_json(o_.command_line)}};
  RPN_RETURN_IF_ERROR(write_file_atomic(record_of(output), rec.dump(2) + "\n"));
  fs::remove(pending_of(output), ec);
  result_.stages.push_back(sr);
  log(fmt::format("{} {}: done in {:.1f} s -> {}", tag(), name, sr.seconds, rel(output)));
  json out = *info;
  out["outputs"] = outs;
  return out;
}

// ---- data ----------------------------------------------------------------------------------

Result<json> Pipeline::data_stage(const DomainPlan& d, bool validation) {
  const std::string key = fmt::format("{}-{}", d.name, validation ? "val" : "train");
  const fs::path out = o_.out / "data" / (key + ".h5");
  const uint64_t seed = validation ? o_.seed + kValSeedOffset : o_.seed;
  const int64_t demos = validation ? o_.scale.val_demos : o_.scale.train_demos;
  const json config = {{"stage", "data"},
                       {"task", d.train_task},
                       {"demos", demos},
                       {"seed", seed},
                       {"max_tries", kMaxTries},
                       {"shard_size", kShardSize},
                       {"format_version", data::kFormatVersion}};
  auto info = stage(fmt::format("data {}", key), out, {out}, config, [&]() -> Result<json> {
    std::error_code ec;
    fs::remove(out, ec);  // a stale or foreign file; matching shards of an interrupted run stay
    data::GenerateOptions g;
    g.task = d.train_task;
    g.demos = demos;
    g.seed = seed;
    g.workers = o_.workers;
    g.out = out;
    g.force = o_.force;
    g.shard_size = kShardSize;
    g.max_tries = kMaxTries;
    g.quiet = o_.quiet;
    RPN_RETURN_IF_ERROR(g.validate());
    auto stats = data::generate_dataset(registry_, g);
    if (!stats.ok()) return stats.error();
    json j = {{"demos", stats->demos},
              {"steps", stats->steps},
              {"actions", stats->actions},
              {"rejected", stats->rejected},
              {"mean_actions", stats->mean_actions()}};
    // The k-d / d-g mix of roomgoal-train (docs/decisions.md G-2: a fair coin per seed): a d-g
    // goal has an On(floor) atom, a k-d goal has none.
    if (std::string(d.name) == "roomgoal") {
      auto ds = data::read_dataset(out);
      if (!ds.ok()) return ds.error();
      auto domain = registry_.domain(d.name);
      if (!domain.ok()) return domain.error();
      const auto on = (*domain)->find_predicate("On");
      if (!on) return Error{"roomgoal has no On predicate"};
      int64_t dg = 0;
      for (int64_t e = 0; e < ds->num_episodes(); ++e) {
        bool has_on = false;
        for (int64_t r = ds->goal_offset[e]; r < ds->goal_offset[e + 1]; ++r) {
          has_on |= ds->goal_atoms[3 * r + 1] == *on && ds->goal_atoms[3 * r + 2] != 0;
        }
        dg += has_on ? 1 : 0;
      }
      j["mix"] = {{"k-d", ds->num_episodes() - dg}, {"d-g", dg}};
    }
    return j;
  });
  if (!info.ok()) return info.error();
  (*info)["path"] = rel(out);
  (*info)["sha256"] = (*info)["outputs"][rel(out)];
  (*info)["seed"] = seed;
  (*info)["task"] = d.train_task;
  data_info_[key] = *info;
  return info;
}

// ---- train ---------------------------------------------------------------------------------

Result<json> Pipeline::train_stage(const DomainPlan& d, const std::string& kind_name) {
  auto kind = models::parse_model_kind(kind_name);
  if (!kind.ok()) return kind.error();
  const std::string key = fmt::format("{}-{}", d.name, kind_name);
  const fs::path dir = o_.out / "runs" / key;
  const fs::path best = dir / "best.pt", metrics = dir / "metrics.jsonl";
  const json& tr = data_info_.at(fmt::format("{}-train", d.name));
  const json& va = data_info_.at(fmt::format("{}-val", d.name));

  train::TrainOptions t;
  t.kind = *kind;
  t.out = dir;
  t.epochs = o_.scale.epochs;
  t.seed = o_.seed;
  t.workers = o_.workers > 1 ? o_.workers - 1 : 0;
  t.quiet = o_.quiet;
  // Results do not depend on workers/threads (trainer.h), so the config leaves them out.
  json config = t.to_json();
  config.erase("workers");
  config.erase("threads");
  config["stage"] = "train";
  config["domain"] = d.name;
  config["train_sha256"] = tr["sha256"];
  config["val_sha256"] = va["sha256"];

  auto info = stage(
      fmt::format("train {} {}", d.name, kind_name), best, {best, metrics}, config,
      [&]() -> Result<json> {
        auto in = train::open_train_inputs(o_.out / tr["path"].get<std::string>(),
                                           o_.out / va["path"].get<std::string>());
        if (!in.ok()) return in.error();
        // An interrupted run with this config resumes; anything else in `dir` is replaced.
        bool resumable = false;
        if (fs::exists(dir) && !o_.force) {
          auto pending = read_file(pending_of(best));
          if (pending.ok()) {
            try {
              resumable = json::parse(*pending) == config;
            } catch (const json::exception&) {
            }
          }
        }
        RPN_RETURN_IF_ERROR(write_file_atomic(pending_of(best), config.dump(2) + "\n"));
        Result<train::TrainReport> report = Error{""};
        if (resumable) {
          t.resume = true;
          report = train::train_model(t, *in);
          if (!report.ok())
            log(fmt::format("{}   resume failed ({}); retraining", tag(), report.error().message));
        }
        if (!resumable || !report.ok()) {
          t.resume = false;
          t.force = fs::exists(dir);
          RPN_RETURN_IF_ERROR(t.validate());
          report = train::train_model(t, *in);
        }
        if (!report.ok()) return report.error();
        return json{{"epochs_done", report->epochs_done},
                    {"best_epoch", report->best_epoch},
                    {"best_val_loss", report->best_val_loss},
                    {"steps", report->steps},
                    {"train_seconds", report->train_seconds},
                    {"train_cpu_seconds", report->train_cpu_seconds}};
      });
  if (!info.ok()) return info.error();
  (*info)["path"] = rel(best);
  (*info)["sha256"] = (*info)["outputs"][rel(best)];
  (*info)["metrics"] = rel(metrics);
  model_info_[key] = *info;
  return info;
}

// ---- eval ----------------------------------------------------------------------------------

Result<json> Pipeline::eval_stage(const GridColumn& col, const std::string& planner) {
  const bool oracle = planner == "oracle";
  const std::string model_key = fmt::format("{}-{}", col.domain, planner);
  const fs::path out = o_.out / "evals" / fmt::format("{}-{}.json", col.task, planner);
  planning::PlanOptions plan;
  plan.serialize.mode = planning::SerializationMode::kPaper;
  eval::EvalOptions e;
  e.trials = o_.scale.trials;
  e.seeds = o_.scale.seeds;
  e.first_seed = o_.seed;
  e.workers = o_.workers;
  e.progress = !o_.quiet;
  const json config = {
      {"stage", "eval"},
      {"task", col.task},
      {"planner", planner},
      {"model_sha256", oracle ? json(nullptr) : model_info_.at(model_key)["sha256"]},
      {"trials", e.trials},
      {"seeds", e.seeds},
      {"first_seed", e.first_seed},
      {"max_planner_calls", e.max_planner_calls},
      {"max_expert_tries", e.max_expert_tries},
      {"serialization", "paper"},
      {"max_depth", plan.max_depth}};
  auto info = stage(
      fmt::format("eval {} {}", col.task, planner), out, {out}, config, [&]() -> Result<json> {
        RPN_RETURN_IF_ERROR(e.validate());
        RPN_RETURN_IF_ERROR(plan.validate());
        auto probe = registry_.make(col.task);
        if (!probe.ok()) return probe.error();
        (*probe)->reset(0);
        eval::PlannerFactory factory;
        json model = nullptr;
        if (oracle) {
          const symbolic::DomainPtr domain = (*probe)->domain();
          factory = [domain, plan]() { return planning::make_oracle_planner(domain, plan); };
        } else {
          const fs::path path = o_.out / model_info_.at(model_key)["path"].get<std::string>();
          auto loaded = planning::learned::load_planner_model(path, **probe);
          if (!loaded.ok()) return loaded.error();
          if (loaded->planner_name != planner) {
            return Error{fmt::format("{} holds a '{}' model, expected '{}'", path.string(),
                                     loaded->planner_name, planner)};
          }
          model = loaded->provenance;
          model["path"] = rel(path);
          model["sha256"] = model_info_.at(model_key)["sha256"];
          auto shared = loaded->model;
          factory = [shared, plan]() {
            return planning::learned::make_learned_planner(shared, plan);
          };
        }
        const std::string task = col.task;
        const auto& registry = registry_;
        auto report = eval::evaluate(
            e, [&registry, task]() { return registry.make(task); }, factory);
        if (!report.ok()) return report.error();
        const json j = eval::report_to_json(*report, provenance_json(o_.command_line), model);
        RPN_RETURN_IF_ERROR(write_file_atomic(out, j.dump(2) + "\n"));
        return json{{"success_rate", j["success_rate"]}, {"wall_seconds", report->wall_seconds}};
      });
  if (!info.ok()) return info.error();
  auto text = read_file(out);
  if (!text.ok()) return text.error();
  try {
    eval_files_[fmt::format("{} {}", col.key, planner)] = json::parse(*text);
  } catch (const json::exception& ex) {
    return Error{fmt::format("{}: not JSON ({})", out.string(), ex.what())};
  }
  eval_files_[fmt::format("{} {}", col.key, planner)]["path"] = rel(out);
  eval_files_[fmt::format("{} {}", col.key, planner)]["sha256"] = (*info)["outputs"][rel(out)];
  return info;
}

// ---- the whole pipeline --------------------------------------------------------------------

Result<ReproduceResult> Pipeline::run() {
  Stopwatch clock;
  const auto& columns = grid_columns();
  const auto& planners = learned_planners();
  // Every paper column and planner must be ours (the file could be edited).
  if (paper_.columns.size() != columns.size()) {
    return Error{fmt::format("paper numbers: {} columns, expected {}", paper_.columns.size(),
                             columns.size())};
  }
  for (size_t c = 0; c < columns.size(); ++c) {
    if (paper_.columns[c] != columns[c].key) {
      return Error{fmt::format("paper numbers: column {} is '{}', expected '{}'", c,
                               paper_.columns[c], columns[c].key)};
    }
  }
  for (const auto& p : planners) {
    if (!paper_.success.count(p))
      return Error{fmt::format("paper numbers: no success row '{}'", p)};
  }
  for (const auto& c : columns) {
    if (!registry_.find(c.task)) return Error{fmt::format("task '{}' is not registered", c.task)};
  }
  total_stages_ = 2 * 2 + 2 * static_cast<int>(planners.size()) +
                  static_cast<int>(columns.size()) * static_cast<int>(planners.size() + 1);
  std::error_code ec;
  fs::create_directories(o_.out, ec);
  if (ec) return Error{fmt::format("--out {}: {}", o_.out.string(), ec.message())};
  log(fmt::format("reproduce grid ({} scale) into {}: {} stages", o_.scale.name, o_.out.string(),
                  total_stages_));

  for (const auto& d : kDomains) {
    for (bool validation : {false, true}) {
      auto r = data_stage(d, validation);
      if (!r.ok()) return r.error();
    }
  }
  for (const auto& d : kDomains) {
    for (const auto& p : planners) {
      auto r = train_stage(d, p);
      if (!r.ok()) return r.error();
    }
  }
  for (const auto& col : columns) {
    for (const auto& p : planners) {
      auto r = eval_stage(col, p);
      if (!r.ok()) return r.error();
    }
    auto r = eval_stage(col, "oracle");
    if (!r.ok()) return r.error();
  }

  // The tables and the report, rebuilt from the stage outputs every time.
  TableInputs in;
  in.scale = o_.scale;
  in.paper = paper_;
  in.evals = eval_files_;
  in.data = data_info_;
  in.models = model_info_;
  in.stages = result_.stages;
  json prov = provenance_json(o_.command_line);
  std::vector<uint64_t> eval_seeds;
  for (int s = 0; s < o_.scale.seeds; ++s) eval_seeds.push_back(o_.seed + static_cast<uint64_t>(s));
  prov["seeds"] = {{"train_data", o_.seed},
                   {"val_data", o_.seed + kValSeedOffset},
                   {"training", o_.seed},
                   {"eval", eval_seeds}};
  in.provenance = prov;
  for (const auto& d : kDomains) {
    for (const auto& p : planners) {
      const std::string key = fmt::format("{}-{}", d.name, p);
      auto text = read_file(o_.out / model_info_.at(key)["metrics"].get<std::string>());
      if (!text.ok()) return text.error();
      std::vector<json> lines;
      std::istringstream ss(*text);
      std::string line;
      while (std::getline(ss, line)) {
        if (line.empty()) continue;
        try {
          lines.push_back(json::parse(line));
        } catch (const json::exception&) {
          return Error{fmt::format("{}: a line is not JSON", key)};
        }
      }
      in.metrics[key] = std::move(lines);
    }
  }
  auto tables = build_tables(in);
  if (!tables.ok()) return tables.error();
  result_.table = tables->table;
  result_.table_text = tables->markdown;
  result_.table_md = o_.out / "table.md";
  result_.table_json = o_.out / "table.json";
  result_.report_html = o_.out / "report.html";
  result_.wall_seconds = clock.seconds();
  int reused = 0;
  for (const auto& s : result_.stages) reused += s.reused ? 1 : 0;
  result_.table["timing"] = {{"wall_seconds", result_.wall_seconds}, {"reused_stages", reused}};
  RPN_RETURN_IF_ERROR(write_file_atomic(result_.table_md, tables->markdown));
  RPN_RETURN_IF_ERROR(write_file_atomic(result_.table_json, result_.table.dump(2) + "\n"));
  RPN_RETURN_IF_ERROR(write_file_atomic(result_.report_html, tables->html));
  log(fmt::format("wrote {}, {}, {} ({} of {} stages reused, {:.1f} s)", result_.table_md.string(),
                  result_.table_json.string(), result_.report_html.string(), reused,
                  result_.stages.size(), result_.wall_seconds));
  return result_;
}

}  // namespace

Result<ReproduceResult> reproduce_grid(const envs::TaskRegistry& registry,
                                       const ReproduceOptions& options) {
  RPN_RETURN_IF_ERROR(options.validate());
  auto paper = load_paper_grid(options.paper);
  if (!paper.ok()) return paper.error();
  Pipeline p(registry, options, std::move(*paper));
  return p.run();
}

}  // namespace rpn::reproduce
