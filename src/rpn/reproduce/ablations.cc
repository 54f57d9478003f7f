#include "rpn/reproduce/ablations.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <map>
#include <set>
#include <utility>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/base/stats.h"
#include "rpn/base/timer.h"
#include "rpn/reproduce/paper.h"
#include "rpn/reproduce/pipeline_stages.h"
#include "rpn/reproduce/report_parts.h"
#include "rpn/viz/report.h"

namespace rpn::reproduce {

namespace fs = std::filesystem;
using nlohmann::json;

const std::vector<AblationSetting>& ablation_settings() {
  static const std::vector<AblationSetting> settings = [] {
    std::vector<AblationSetting> v;
    v.push_back({"default", "ours: every switch off (G-1, D-17, T-1, D-3, E-1)"});
    AblationSetting ref{"reference", "reference-compatible: every switch below on"};
    ref.freeze_distractors = ref.tasks = ref.reference_loss = ref.dummy_rows = ref.tie_break =
        ref.reference_serialization = true;
    v.push_back(ref);
    // One switch at a time.
    auto one = [&v](std::string name, std::string description, bool AblationSetting::*on) {
      AblationSetting s{std::move(name), std::move(description)};
      s.*on = true;
      v.push_back(std::move(s));
    };
    one("freeze-distractors",
        "distractor doors frozen per task colour set, in data and evaluation (A-1)",
        &AblationSetting::freeze_distractors);
    one("tasks", "tasks x episodes data: demos / 5 task draws, 5 layouts each (A-2)",
        &AblationSetting::tasks);
    one("preimage-loss", "the reference's logit-zeroing preimage loss over all cells (A-4)",
        &AblationSetting::reference_loss);
    one("dummy-rows", "the reference's all-zero dependency row for steps without pairs (A-5)",
        &AblationSetting::dummy_rows);
    one("tie-break", "evaluation: the networkx 2.8 block order (A-3), default models",
        &AblationSetting::tie_break);
    one("serialization",
        "evaluation: the reference's serialization variant (E-2), default models",
        &AblationSetting::reference_serialization);
    return v;
  }();
  return settings;
}

Status AblationOptions::validate() const {
  RPN_RETURN_IF_ERROR(base.validate());
  if (train_seeds < 1 || train_seeds > 100) {
    return Error{fmt::format("--train-seeds {}: must be in 1..100", train_seeds)};
  }
  for (const auto& name : only) {
    const auto& all = ablation_settings();
    if (std::none_of(all.begin(), all.end(), [&](const auto& s) { return s.name == name; })) {
      std::string names;
      for (const auto& s : all) names += (names.empty() ? "" : ", ") + s.name;
      return Error{fmt::format("--settings: unknown setting '{}' (valid: {})", name, names)};
    }
  }
  return ok_status();
}

namespace {

constexpr const char* kTrainTask = "doorkey-d2";
const std::vector<std::string>& eval_tasks() {
  static const std::vector<std::string> t = {"doorkey-d2", "doorkey-d3", "doorkey-d4",
                                             "doorkey-d5", "doorkey-d6"};
  return t;
}
const std::vector<std::string>& kinds() {
  static const std::vector<std::string> k = {"rpn", "ss-only"};
  return k;
}
// The last-epochs check: these tasks, the last five epochs of training seed 0's RPN.
const std::vector<std::string>& epoch_tasks() {
  static const std::vector<std::string> t = {"doorkey-d4", "doorkey-d6"};
  return t;
}
const std::vector<std::string>& breakdown_keys() {
  static const std::vector<std::string> k = {"success",    "all_sat",  "no_prec", "max_iter",
                                             "controller", "bad_goal", "max_step"};
  return k;
}
constexpr int kEpisodesPerTask = 5;  // tasks x episodes: demos / 5 task draws

std::string data_suffix(const AblationSetting& s) {
  return std::string(s.freeze_distractors ? "-frozen" : "") + (s.tasks ? "-tasks" : "");
}
std::string run_dir(const AblationSetting& s, const std::string& kind, uint64_t seed) {
  return fmt::format("{}-s{}{}{}{}", kind, seed, data_suffix(s), s.reference_loss ? "-refloss" : "",
                     s.dummy_rows ? "-dummy" : "");
}
std::string d_of(const std::string& task) { return task.substr(task.size() - 1); }  // "6"

// The tables of the settings finished so far (Ablations::write).
struct AblationTables {
  nlohmann::json settings = nlohmann::json::array();  // ablations.json "settings"
  viz::HtmlTable success, breakdown, last;            // success, D=6 breakdown, last epochs
};

class Ablations {
 public:
  Ablations(const envs::TaskRegistry& registry, const AblationOptions& o, PaperGrid paper)
      : registry_(registry),
        o_(o),
        b_(o.base),
        paper_(std::move(paper)),
        cache_({b_.out, b_.force, b_.command_line, b_.log}) {}

  Result<AblationResult> run();

 private:
  Status run_setting(const AblationSetting& s);
  Result<json> eval(const std::string& name, const fs::path& out, const std::string& task,
                    const std::string& kind, const json& model, const AblationSetting& s);
  Result<AblationTables> tables() const;
  Status setting_rows(const AblationSetting& s, AblationTables& t) const;
  void paper_rows(viz::HtmlTable& success) const;
  viz::HtmlTable last_epochs_table() const;
  Status write(double seconds, AblationResult& result);

  const envs::TaskRegistry& registry_;
  const AblationOptions& o_;
  const ReproduceOptions& b_;
  PaperGrid paper_;
  StageCache cache_;
  TrainData train_data_;
  std::map<std::string, json> data_info_;   // "doorkey-train-frozen" -> stage info
  std::map<std::string, json> model_info_;  // run dir -> stage info
  // setting -> kind -> task -> per training seed results JSON
  std::map<std::string, std::map<std::string, std::map<std::string, std::vector<json>>>> evals_;
  std::vector<json> epochs_;  // the last-epochs rows
  std::vector<std::string> done_;
};

Result<json> Ablations::eval(const std::string& name, const fs::path& out, const std::string& task,
                             const std::string& kind, const json& model,
                             const AblationSetting& s) {
  EvalStage e;
  e.name = name;
  e.task = task;
  e.planner = kind;
  e.out = out;
  e.model = model;
  e.eval.trials = b_.scale.trials;
  e.eval.seeds = b_.scale.seeds;
  e.eval.first_seed = b_.seed;
  e.eval.workers = b_.workers;
  e.eval.progress = !b_.quiet;
  e.eval.freeze_distractors = s.freeze_distractors;
  if (s.reference_serialization) e.serialization = planning::SerializationMode::kReference;
  if (s.tie_break) e.tie_break = planning::TieBreak::kNetworkx;
  return run_eval_stage(cache_, registry_, b_, e);
}

Status Ablations::run_setting(const AblationSetting& s) {
  // Data: the training and validation files of this setting's data switches.
  const std::string suffix = data_suffix(s);
  for (bool validation : {false, true}) {
    DataStage d;
    d.key = fmt::format("doorkey-{}{}", validation ? "val" : "train", suffix);
    d.task = kTrainTask;
    d.demos = validation ? b_.scale.val_demos : b_.scale.train_demos;
    d.seed = validation ? b_.seed + kValSeedOffset : b_.seed;
    d.freeze_distractors = s.freeze_distractors;
    if (s.tasks) d.tasks = std::max<int64_t>(1, d.demos / kEpisodesPerTask);
    if (s.tasks && d.demos % d.tasks != 0) d.tasks = d.demos;  // tiny sizes: one layout per task
    auto r = run_data_stage(cache_, registry_, b_, d);
    if (!r.ok()) return r.error();
    data_info_[d.key] = *r;
  }
  // Training: every kind x training seed (shared with other settings that use the same model).
  std::vector<TrainStage> stages;
  for (const auto& kind : kinds()) {
    for (int t = 0; t < o_.train_seeds; ++t) {
      TrainStage ts;
      ts.dir = run_dir(s, kind, b_.seed + static_cast<uint64_t>(t));
      ts.name = "train " + ts.dir;
      ts.kind = kind;
      ts.domain = "doorkey";
      ts.train = data_info_.at("doorkey-train" + suffix);
      ts.val = data_info_.at("doorkey-val" + suffix);
      ts.seed = b_.seed + static_cast<uint64_t>(t);
      if (s.reference_loss) ts.preimage_loss = train::PreimageLoss::kReference;
      ts.dummy_dependency_rows = s.dummy_rows;
      stages.push_back(ts);
    }
  }
  auto trained = run_train_stages(cache_, b_, train_data_, stages);
  if (!trained.ok()) return trained.error();
  for (auto& [k, v] : *trained) model_info_[k] = v;
  train_data_.clear();
  // Evaluation: each model on every task.
  for (const auto& kind : kinds()) {
    for (int t = 0; t < o_.train_seeds; ++t) {
      const uint64_t seed = b_.seed + static_cast<uint64_t>(t);
      const json& model = model_info_.at(run_dir(s, kind, seed));
      for (const auto& task : eval_tasks()) {
        const std::string file = fmt::format("{}-s{}-{}.json", kind, seed, task);
        auto r = eval(fmt::format("eval {} {} s{} {}", s.name, kind, seed, task),
                      b_.out / "evals" / s.name / file, task, kind, model, s);
        if (!r.ok()) return r.error();
        evals_[s.name][kind][task].push_back(*r);
      }
    }
  }
  // The last epochs of training seed 0's RPN, for the default and reference settings.
  if (s.name == "default" || s.name == "reference") {
    const std::string dir = run_dir(s, "rpn", b_.seed);
    for (int epoch = std::max(1, b_.scale.epochs - 4); epoch <= b_.scale.epochs; ++epoch) {
      const fs::path ckpt = b_.out / "runs" / dir / fmt::format("epoch_{}.pt", epoch);
      auto sha = sha256_file(ckpt);
      if (!sha.ok()) return sha.error();
      const json model = {{"path", cache_.rel(ckpt)}, {"sha256", *sha}};
      for (const auto& task : epoch_tasks()) {
        const std::string file = fmt::format("{}-rpn-s{}-e{}-{}.json", s.name, b_.seed, epoch, task);
        auto r = eval(fmt::format("eval {} rpn s{} epoch {} {}", s.name, b_.seed, epoch, task),
                      b_.out / "evals" / "epochs" / file, task, "rpn", model, s);
        if (!r.ok()) return r.error();
        auto cell = percent_of(r->value("success_rate", json()), file);
        if (!cell.ok()) return cell.error();
        epochs_.push_back({{"setting", s.name},
                           {"planner", "rpn"},
                           {"training_seed", b_.seed},
                           {"epoch", epoch},
                           {"task", task},
                           {"success", {{"mean", cell->mean}, {"se", cell->se}}}});
      }
    }
  }
  done_.push_back(s.name);
  return ok_status();
}

// Success against D for every setting, one line chart per planner (A-6's figure). Self-contained
// on purpose: the report's shared chart helper can take it over as is.
void success_by_d_figure(viz::HtmlReport& report, const json& settings) {
  static const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                  "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
  report.begin_row();
  for (const auto& kind : kinds()) {
    viz::LineChart chart;
    chart.title = planner_title(kind) + ": success (%) against D";
    chart.x_label = "doors D (trained on D=2)";
    chart.y_label = "success (%)";
    size_t i = 0;
    for (const auto& s : settings) {
      viz::LineSeries line;
      line.name = s["name"].get<std::string>();
      line.color = kColors[i++ % (sizeof(kColors) / sizeof(kColors[0]))];
      for (const auto& task : eval_tasks()) {
        const json& c = s["planners"][kind]["tasks"][task];
        line.points.emplace_back(std::stod(d_of(task)), c["mean"].get<double>());
      }
      chart.series.push_back(std::move(line));
    }
    chart.x_integer = true;
    chart.y_min = 0.0;
    chart.y_max = 100.0;
    report.figure(viz::line_chart_svg(chart),
                  planner_title(kind) + ": DoorKey success against D under each setting (mean over "
                  "training seeds; trained on D=2). Made by `rpn reproduce ablations`.",
                  {{"ablations.json", "ablations.json"}});
  }
  report.end_row();
}

// The settings' JSON and the success and D=6 breakdown tables (a row per setting and planner),
// then the paper's success rows and the last-epochs table.
Result<AblationTables> Ablations::tables() const {
  AblationTables t;
  t.success = {"Success (%): mean ± s.e. over training seeds [min-max]", {}, {}};
  t.success.header = {"setting", "planner"};
  for (const auto& task : eval_tasks()) {
    t.success.header.push_back("D=" + d_of(task) + (task == kTrainTask ? " (train)" : ""));
  }
  t.breakdown = {"DoorKey D=6 error breakdown (% of episodes, mean over training seeds)",
                 breakdown_header(breakdown_keys()),
                 {}};
  t.breakdown.header[0] = "setting";
  t.breakdown.header.insert(t.breakdown.header.begin() + 1, "planner");
  for (const auto& s : ablation_settings()) {
    if (std::find(done_.begin(), done_.end(), s.name) == done_.end()) continue;
    RPN_RETURN_IF_ERROR(setting_rows(s, t));
  }
  paper_rows(t.success);
  t.last = last_epochs_table();
  return t;
}

Status Ablations::setting_rows(const AblationSetting& s, AblationTables& t) const {
  json js = {{"name", s.name},
             {"description", s.description},
             {"switches",
              {{"freeze_distractors", s.freeze_distractors},
               {"tasks", s.tasks},
               {"preimage_loss", s.reference_loss ? "reference" : "masked"},
               {"dummy_dependency_rows", s.dummy_rows},
               {"tie_break", s.tie_break ? "networkx" : "lowest"},
               {"serialization", s.reference_serialization ? "reference" : "paper"}}}};
  for (const auto& kind : kinds()) {
    std::vector<std::string> row = {s.name, planner_title(kind)};
    json jk = json::object();
    for (const auto& task : eval_tasks()) {
      std::vector<double> per_seed;
      for (const auto& e : evals_.at(s.name).at(kind).at(task)) {
        auto c = percent_of(e.value("success_rate", json()), e.value("path", task));
        if (!c.ok()) return c.error();
        per_seed.push_back(c->mean);
      }
      const MeanSe m = mean_se(per_seed);
      const auto [lo, hi] = std::minmax_element(per_seed.begin(), per_seed.end());
      jk["tasks"][task] = {
          {"per_seed", per_seed}, {"mean", m.mean}, {"se", m.se}, {"min", *lo}, {"max", *hi}};
      row.push_back(fmt::format("{} [{:.1f}-{:.1f}]", pm({m.mean, m.se}), *lo, *hi));
    }
    t.success.rows.push_back(row);
    // D=6 breakdown: each category's mean over the training seeds.
    std::vector<std::string> brow = {s.name, planner_title(kind)};
    const auto& d6 = evals_.at(s.name).at(kind).at(eval_tasks().back());
    for (size_t c = 0; c < breakdown_keys().size(); ++c) {
      std::vector<double> v;
      for (const auto& e : d6) {
        auto cells = breakdown_cells(e, breakdown_keys(), e.value("path", "d6"));
        if (!cells.ok()) return cells.error();
        v.push_back((*cells)[c].mean);
      }
      const MeanSe m = mean_se(v);
      jk["d6_breakdown"][breakdown_keys()[c]] = {{"mean", m.mean}, {"se", m.se}};
      brow.push_back(pm({m.mean, m.se}));
    }
    t.breakdown.rows.push_back(brow);
    js["planners"][kind] = jk;
  }
  t.settings.push_back(js);
  return ok_status();
}

// The paper's DoorKey numbers for reference.
void Ablations::paper_rows(viz::HtmlTable& success) const {
  for (const auto& kind : kinds()) {
    std::vector<std::string> row = {"paper", planner_title(kind)};
    for (const auto& task : eval_tasks()) {
      const auto col = std::find(paper_.columns.begin(), paper_.columns.end(), task);
      const auto it = paper_.success.find(kind);
      row.push_back(col == paper_.columns.end() || it == paper_.success.end()
                        ? "-"
                        : fmt::format("{:.1f}", it->second[static_cast<size_t>(
                                                    col - paper_.columns.begin())]));
    }
    success.rows.push_back(row);
  }
}

viz::HtmlTable Ablations::last_epochs_table() const {
  viz::HtmlTable last{"RPN over its last epochs (training seed " + std::to_string(b_.seed) +
                          "): success (%), mean ± s.e. over evaluation seeds",
                      {"setting", "epoch"},
                      {}};
  for (const auto& task : epoch_tasks()) last.header.push_back("D=" + d_of(task));
  for (size_t i = 0; i < epochs_.size(); i += epoch_tasks().size()) {
    std::vector<std::string> row = {epochs_[i]["setting"].get<std::string>(),
                                    std::to_string(epochs_[i]["epoch"].get<int>())};
    for (size_t k = 0; k < epoch_tasks().size(); ++k) {
      const json& c = epochs_[i + k]["success"];
      row.push_back(pm({c["mean"].get<double>(), c["se"].get<double>()}));
    }
    last.rows.push_back(row);
  }
  return last;
}

Status Ablations::write(double seconds, AblationResult& result) {
  auto tables = this->tables();
  if (!tables.ok()) return tables.error();
  const json& settings = tables->settings;
  const viz::HtmlTable& success = tables->success;
  const viz::HtmlTable& breakdown = tables->breakdown;
  const viz::HtmlTable& last = tables->last;

  std::vector<uint64_t> train_seeds, eval_seeds;
  for (int t = 0; t < o_.train_seeds; ++t) train_seeds.push_back(b_.seed + static_cast<uint64_t>(t));
  for (int t = 0; t < b_.scale.seeds; ++t) eval_seeds.push_back(b_.seed + static_cast<uint64_t>(t));
  const std::string scale_line = fmt::format(
      "{} scale{}: {} + {} doorkey-d2 demonstrations (data seed {}, validation {}), {} epochs, "
      "training seeds {}, {} trials x {} evaluation seeds per task.",
      b_.scale.name, b_.scale.name == "full" ? "" : " (a smoke test, not a measurement)",
      b_.scale.train_demos, b_.scale.val_demos, b_.seed, b_.seed + kValSeedOffset,
      b_.scale.epochs, fmt::join(train_seeds, ", "), b_.scale.trials, b_.scale.seeds);

  json table = {{"format", "rpn-ablations"},
                {"version", 1},
                {"scale", b_.scale.to_json()},
                {"train_seeds", train_seeds},
                {"eval_seeds", eval_seeds},
                {"tasks", eval_tasks()},
                {"settings", settings},
                {"epochs", epochs_},
                {"provenance", run_provenance(b_)},
                {"stages", stages_json(cache_.stages())},
                {"timing", {{"wall_seconds", seconds}, {"reused_stages", cache_.reused()}}}};
  std::string md = "# Grid ablations (DoorKey: RPN and SS-only trained on D=2)\n\n" + scale_line +
                   "\n\n## Success\n\n" + markdown_table(success) +
                   "\n## DoorKey D=6 error breakdown (% of episodes, mean ± s.e. over training "
                   "seeds)\n\n" +
                   markdown_table(breakdown);
  if (!last.rows.empty()) md += "\n## RPN over its last epochs\n\n" + markdown_table(last);
  md += "\n## Settings\n\n";
  for (const auto& s : ablation_settings()) md += "- `" + s.name + "`: " + s.description + "\n";

  viz::HtmlReport report("rpn grid ablations");
  report.heading("Grid ablations (DoorKey)", 1);
  report.paragraph(scale_line);
  report.table(success);
  if (!settings.empty()) success_by_d_figure(report, settings);
  report.table(breakdown);
  if (!last.rows.empty()) report.table(last);
  std::vector<std::string> notes;
  for (const auto& s : ablation_settings()) notes.push_back(s.name + ": " + s.description);
  report_tail(report, notes, cache_.stages(), {{"ablations.json", "ablations.json"}},
              table["provenance"]);

  result.stages = cache_.stages();
  result.table = table;
  result.table_text = md;
  result.wall_seconds = seconds;
  RPN_RETURN_IF_ERROR(write_file_atomic(b_.out / "ablations.md", md));
  RPN_RETURN_IF_ERROR(write_file_atomic(b_.out / "ablations.json", table.dump(2) + "\n"));
  return write_file_atomic(b_.out / "report.html", report.html());
}

Result<AblationResult> Ablations::run() {
  Stopwatch clock;
  std::error_code ec;
  fs::create_directories(b_.out, ec);
  if (ec) return Error{fmt::format("--out {}: {}", b_.out.string(), ec.message())};
  std::vector<AblationSetting> todo;
  for (const auto& s : ablation_settings()) {
    if (o_.only.empty() || std::find(o_.only.begin(), o_.only.end(), s.name) != o_.only.end()) {
      todo.push_back(s);
    }
  }
  cache_.log(fmt::format("reproduce ablations ({} scale, {} training seeds) into {}: {} settings",
                         b_.scale.name, o_.train_seeds, b_.out.string(), todo.size()));
  // Stage count: data 2, trainings and evaluations per setting, the last-epochs evaluations.
  const int per_setting = 2 + static_cast<int>(kinds().size()) * o_.train_seeds *
                                  (1 + static_cast<int>(eval_tasks().size()));
  int total = 0;
  for (const auto& s : todo) {
    total += per_setting;
    if (s.name == "default" || s.name == "reference") {
      total += (b_.scale.epochs - std::max(1, b_.scale.epochs - 4) + 1) *
               static_cast<int>(epoch_tasks().size());
    }
  }
  cache_.set_total(total);
  AblationResult result;
  for (const auto& s : todo) {
    RPN_RETURN_IF_ERROR(run_setting(s));
    RPN_RETURN_IF_ERROR(write(clock.seconds(), result));  // partial tables after each setting
    cache_.log(fmt::format("setting '{}' done ({:.0f} s)", s.name, clock.seconds()));
  }
  return result;
}

}  // namespace

Result<AblationResult> reproduce_ablations(const envs::TaskRegistry& registry,
                                           const AblationOptions& options) {
  RPN_RETURN_IF_ERROR(options.validate());
  auto paper = load_paper_grid(options.base.paper);
  if (!paper.ok()) return paper.error();
  Ablations a(registry, options, std::move(*paper));
  return a.run();
}

}  // namespace rpn::reproduce
