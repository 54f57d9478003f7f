#include "rpn/reproduce/pipeline_stages.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>

#include "rpn/base/files.h"
#include "rpn/base/provenance.h"
#include "rpn/data/dataset.h"
#include "rpn/data/generate.h"
#include "rpn/models/model_config.h"
#include "rpn/reproduce/tables.h"
#include "rpn/train/train_data.h"

namespace rpn::reproduce {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr int kMaxTries = 1000;
constexpr int kShardSize = 250;
}  // namespace

// ---- data -------------------------------------------------------------------------------------

Result<json> run_data_stage(StageCache& cache, const envs::TaskRegistry& registry,
                            const ReproduceOptions& o, const DataStage& d) {
  const fs::path out = o.out / "data" / (d.key + ".h5");
  json config = {{"stage", "data"},
                 {"task", d.task},
                 {"demos", d.demos},
                 {"seed", d.seed},
                 {"max_tries", kMaxTries},
                 {"shard_size", kShardSize},
                 {"format_version", data::kFormatVersion}};
  if (d.teleport) config["teleport"] = true;
  if (d.freeze_distractors) config["freeze_distractors"] = true;
  if (d.tasks > 0) config["tasks"] = d.tasks;
  // Absent for version 1, so the records of earlier runs stay valid (D-14).
  if (const envs::TaskInfo* t = registry.find(d.task); t && t->generator_version != 1) {
    config["generator_version"] = t->generator_version;
  }
  auto info =
      cache.run({fmt::format("data {}", d.key), out, {out}, config, {}}, [&]() -> Result<json> {
        std::error_code ec;
        fs::remove(out, ec);  // a stale or foreign file; matching shards of an interrupted run stay
        data::GenerateOptions g;
        g.task = d.task;
        g.demos = d.demos;
        g.seed = d.seed;
        g.workers = o.workers;
        g.out = out;
        g.force = o.force;
        g.shard_size = kShardSize;
        g.max_tries = kMaxTries;
        g.quiet = o.quiet;
        g.teleport = d.teleport;
        g.freeze_distractors = d.freeze_distractors;
        g.tasks = d.tasks;
        RPN_RETURN_IF_ERROR(g.validate());
        auto stats = data::generate_dataset(registry, g);
        if (!stats.ok()) return stats.error();
        json j = {{"demos", stats->demos},
                  {"steps", stats->steps},
                  {"actions", stats->actions},
                  {"rejected", stats->rejected},
                  {"mean_actions", stats->mean_actions()}};
        if (d.annotate) RPN_RETURN_IF_ERROR(d.annotate(out, j));
        return j;
      });
  if (!info.ok()) return info.error();
  const std::string rel = cache.rel(out);
  (*info)["path"] = rel;
  (*info)["sha256"] = (*info)["outputs"][rel];
  (*info)["seed"] = d.seed;
  (*info)["task"] = d.task;
  return info;
}

// ---- training ---------------------------------------------------------------------------------

Result<train::TrainInputs> TrainData::inputs(const fs::path& out, const json& train,
                                             const json& val) {
  const fs::path tp = out / train["path"].get<std::string>();
  const fs::path vp = out / val["path"].get<std::string>();
  const std::string key = tp.string() + " " + vp.string();
  std::lock_guard<std::mutex> lock(mu_);
  if (auto it = opened_.find(key); it != opened_.end()) return it->second;
  auto in = train::open_train_inputs(tp, vp);
  if (!in.ok()) return in.error();
  // The stage records pin the bytes; this guards against a file changed since its stage.
  const std::string task = train["task"].get<std::string>();
  if (in->task != task) {
    return Error{fmt::format("{}: holds task '{}', expected '{}'", tp.string(), in->task, task)};
  }
  if (in->train_sha256 != train["sha256"].get<std::string>() ||
      in->val_sha256 != val["sha256"].get<std::string>()) {
    return Error{fmt::format("{} or {} changed since its data stage", tp.string(), vp.string())};
  }
  opened_[key] = *in;
  return in;
}

namespace {

// How many finished epochs of the run `before` recorded are also the first epochs of the run
// `now` asks for; 0: none, retrain. Epoch e's order and draws depend only on (seed, e)
// (T-2) and nothing depends on the total, so a run asking only for more epochs reuses them all.
// The freeze epoch and the frozen epochs' learning rate (T-13, T-16) only act on the epochs
// after the freeze: changing them keeps the epochs before both freezes.
int reusable_epochs(const json& before, const json& now) {
  if (!before.is_object() || !now.is_object() || !before.contains("epochs") ||
      !before["epochs"].is_number_integer() || !now.contains("epochs") ||
      !now["epochs"].is_number_integer()) {
    return 0;
  }
  json a = before, b = now;
  for (const char* key : {"epochs", "freeze_encoder_after", "frozen_lr"}) {
    a.erase(key);
    b.erase(key);
  }
  if (a != b) return 0;
  int kept = before["epochs"].get<int>();
  // Epochs up to a freeze epoch (absent: never) are joint epochs in both runs.
  const int never = std::numeric_limits<int>::max();
  auto freeze = [&](const json& j) {
    const int f = j.value("freeze_encoder_after", 0);
    return f > 0 ? f : never;
  };
  const int fa = freeze(before), fb = freeze(now);
  if (fa != fb || before.value("frozen_lr", 0.0) != now.value("frozen_lr", 0.0)) {
    kept = std::min(kept, std::min(fa, fb));
  }
  // Fewer epochs than finished retrains (best.pt is picked over the epochs a run holds).
  return kept < now["epochs"].get<int>() ? std::max(kept, 0) : 0;
}

json train_report_json(const train::TrainReport& r) {
  return json{{"epochs_done", r.epochs_done},     {"best_epoch", r.best_epoch},
              {"best_val_loss", r.best_val_loss}, {"steps", r.steps},
              {"train_seconds", r.train_seconds}, {"train_cpu_seconds", r.train_cpu_seconds}};
}

}  // namespace

Result<json> run_train_stage(StageCache& cache, const ReproduceOptions& o, TrainData& data,
                             const TrainStage& s) {
  auto kind = models::parse_model_kind(s.kind);
  if (!kind.ok()) return kind.error();
  const fs::path dir = o.out / "runs" / s.dir;
  const fs::path best = dir / "best.pt", metrics = dir / "metrics.jsonl";

  train::TrainOptions t;
  t.kind = *kind;
  t.out = dir;
  t.epochs = o.scale.epochs;
  t.seed = s.seed.value_or(o.seed);
  t.preimage_loss = s.preimage_loss;
  t.dummy_dependency_rows = s.dummy_dependency_rows;
  t.freeze_encoder_after = s.freeze_encoder_after;
  t.frozen_lr = s.frozen_lr;
  t.workers = s.batch_workers >= 0 ? s.batch_workers : (o.workers > 1 ? o.workers - 1 : 0);
  t.threads = s.threads;
  t.quiet = o.quiet;
  t.label = s.dir;
  t.stop_after = o.train_stop_after;
  t.goal_null_input = s.goal_null_input;
  // Results do not depend on workers/threads (trainer.h), so the config leaves them out.
  json config = t.to_json();
  config.erase("workers");
  config.erase("threads");
  config["stage"] = "train";
  config["domain"] = s.domain;
  config["train_sha256"] = s.train["sha256"];
  config["val_sha256"] = s.val["sha256"];

  // Read before the stage runs (running it removes the record).
  const auto before = StageCache::recorded_config(best);
  auto work = [&]() -> Result<json> {
    auto in = data.inputs(o.out, s.train, s.val);
    if (!in.ok()) return in.error();
    // An interrupted run of this config resumes, and so does a finished run of the same config
    // with fewer epochs; anything else in `dir` is replaced. The marker lives beside
    // `dir`, so replacing `dir` keeps it.
    const bool interrupted = cache.can_resume(dir, config);
    const int reuse = !interrupted && !cache.options().force && fs::is_directory(dir) && before
                          ? reusable_epochs(*before, config)
                          : 0;
    const bool extending = reuse > 0;
    const bool resumable = interrupted || extending;
    const int finished = extending ? (*before)["epochs"].get<int>() : 0;
    RPN_RETURN_IF_ERROR(cache.mark_pending(dir, config));
    Result<train::TrainReport> report = Error{""};
    if (resumable) {
      t.resume = true;
      t.resume_from = reuse < finished ? reuse : 0;  // 0: the last epoch
      report = train::train_model(t, *in);
      t.resume_from = 0;
      if (report.ok()) {
        const std::string how =
            reuse < finished ? fmt::format("epochs 1-{} of the finished {}-epoch run", reuse,
                                           finished)
                             : fmt::format("the finished {}-epoch run", finished);
        cache.log(extending ? fmt::format("        {}: extended {} in {} to {} epochs", s.name,
                                          how, cache.rel(dir), t.epochs)
                            : fmt::format("        {}: resumed the interrupted run in {}",
                                          s.name, cache.rel(dir)));
      } else {
        cache.log(fmt::format("        {}: resume failed ({}); retraining", s.name,
                              report.error().message));
      }
    }
    if (!resumable || !report.ok()) {
      t.resume = false;
      t.force = fs::exists(dir);
      RPN_RETURN_IF_ERROR(t.validate());
      report = train::train_model(t, *in);
    }
    if (!report.ok()) return report.error();
    if (report->epochs_done < t.epochs) {
      return Error{fmt::format("stopped after epoch {} of {} (a rerun resumes)",
                               report->epochs_done, t.epochs)};
    }
    return train_report_json(*report);
  };
  auto info = cache.run({s.name, best, {best, metrics}, config, dir}, work);
  if (!info.ok()) return info.error();
  (*info)["path"] = cache.rel(best);
  (*info)["sha256"] = (*info)["outputs"][cache.rel(best)];
  (*info)["metrics"] = cache.rel(metrics);
  return info;
}

TrainStage TrainStage::of(const std::string& domain, const std::string& kind,
                          const std::map<std::string, json>& data) {
  TrainStage s;
  s.name = fmt::format("train {} {}", domain, kind);
  s.dir = fmt::format("{}-{}", domain, kind);
  s.kind = kind;
  s.domain = domain;
  s.train = data.at(domain + "-train");
  s.val = data.at(domain + "-val");
  return s;
}

Result<std::map<std::string, json>> run_train_stages(StageCache& cache, const ReproduceOptions& o,
                                                     TrainData& data,
                                                     const std::vector<TrainStage>& stages) {
  const int n = static_cast<int>(stages.size());
  const int jobs = std::clamp(o.train_jobs > 0 ? o.train_jobs : o.workers, 1, std::max(n, 1));
  const int threads = std::max(1, o.workers / jobs);
  std::vector<std::optional<Result<json>>> results(stages.size());
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  auto job = [&]() {
    for (int i = next++; i < n; i = next++) {
      if (failed) return;  // an earlier stage failed: start nothing new
      TrainStage s = stages[static_cast<size_t>(i)];
      s.threads = threads;
      if (jobs > 1) s.batch_workers = 0;  // batches on the training thread
      results[static_cast<size_t>(i)] = run_train_stage(cache, o, data, s);
      if (!results[static_cast<size_t>(i)]->ok()) failed = true;
    }
  };
  if (jobs == 1) {
    job();
  } else {
    const train::SharedHeap heap;  // before the threads exist (TF-2, R-13)
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(job);
    for (auto& t : pool) t.join();
  }
  std::map<std::string, json> infos;
  for (size_t i = 0; i < stages.size(); ++i) {
    if (!results[i]) continue;  // not started after a failure
    if (!results[i]->ok()) return results[i]->error();
    infos[stages[i].dir] = **results[i];
  }
  return infos;
}

Result<std::map<std::string, std::vector<json>>> read_metrics(
    const fs::path& out, const std::map<std::string, json>& models) {
  std::map<std::string, std::vector<json>> all;
  for (const auto& [key, model] : models) {
    const std::string path = model["metrics"].get<std::string>();
    auto text = read_file(out / path);
    if (!text.ok()) return Error{fmt::format("{}: {}", key, text.error().message)};
    std::vector<json>& lines = all[key];
    std::istringstream ss(*text);
    std::string line;
    while (std::getline(ss, line)) {
      if (line.empty()) continue;
      try {
        lines.push_back(json::parse(line));
      } catch (const json::exception&) {
        return Error{fmt::format("{}: {}: a line is not JSON", key, path)};
      }
    }
  }
  return all;
}

// ---- the end of a pipeline ------------------------------------------------------------------

Status check_paper_layout(const std::vector<std::string>& columns,
                          const std::vector<std::string>& expected,
                          const std::vector<std::string>& rows) {
  if (columns.size() != expected.size()) {
    return Error{
        fmt::format("paper numbers: {} columns, expected {}", columns.size(), expected.size())};
  }
  for (size_t c = 0; c < columns.size(); ++c) {
    if (columns[c] != expected[c]) {
      return Error{fmt::format("paper numbers: column {} is '{}', expected '{}'", c, columns[c],
                               expected[c])};
    }
  }
  for (const auto& p : learned_planners()) {
    if (std::find(rows.begin(), rows.end(), p) == rows.end()) {
      return Error{fmt::format("paper numbers: no success row '{}'", p)};
    }
  }
  return ok_status();
}

nlohmann::json run_provenance(const ReproduceOptions& o) {
  json prov = provenance_json(o.command_line);
  std::vector<uint64_t> eval_seeds;
  for (int s = 0; s < o.scale.seeds; ++s) eval_seeds.push_back(o.seed + static_cast<uint64_t>(s));
  prov["seeds"] = {{"train_data", o.seed},
                   {"val_data", o.seed + kValSeedOffset},
                   {"training", o.seed},
                   {"eval", eval_seeds}};
  return prov;
}

Status write_tables(const ReproduceOptions& o, const StageCache& cache, const Tables& tables,
                    double wall_seconds, ReproduceResult& result) {
  result.stages = cache.stages();
  result.table = tables.table;
  result.table_text = tables.markdown;
  result.table_md = o.out / "table.md";
  result.table_json = o.out / "table.json";
  result.report_html = o.out / "report.html";
  result.wall_seconds = wall_seconds;
  const int reused = cache.reused();
  result.table["timing"] = {{"wall_seconds", result.wall_seconds}, {"reused_stages", reused}};
  RPN_RETURN_IF_ERROR(write_file_atomic(result.table_md, tables.markdown));
  RPN_RETURN_IF_ERROR(write_file_atomic(result.table_json, result.table.dump(2) + "\n"));
  RPN_RETURN_IF_ERROR(write_file_atomic(result.report_html, tables.html));
  // The paper's numbers beside the report, so that its links resolve wherever DIR is moved.
  auto paper = read_file(o.paper);
  if (!paper.ok()) return paper.error();
  RPN_RETURN_IF_ERROR(write_file_atomic(o.out / "paper.json", *paper));
  cache.log(fmt::format("wrote {}, {}, {} ({} of {} stages reused, {:.1f} s)",
                        result.table_md.string(), result.table_json.string(),
                        result.report_html.string(), reused, result.stages.size(),
                        result.wall_seconds));
  return ok_status();
}

}  // namespace rpn::reproduce
