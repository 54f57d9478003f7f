#include "rpn/reproduce/tables.h"

#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "rpn/viz/report.h"

namespace rpn::reproduce {

using nlohmann::json;

const std::vector<GridColumn>& grid_columns() {
  static const std::vector<GridColumn> columns = {
      {"doorkey-d2", "doorkey-d2", "doorkey", "DoorKey D=2 (train)", "DK D=2"},
      {"doorkey-d4", "doorkey-d4", "doorkey", "DoorKey D=4", "DK D=4"},
      {"doorkey-d6", "doorkey-d6", "doorkey", "DoorKey D=6", "DK D=6"},
      {"roomgoal-kd", "roomgoal-kd", "roomgoal", "RoomGoal k-d (train)", "RG k-d"},
      {"roomgoal-dg", "roomgoal-dg", "roomgoal", "RoomGoal d-g (train)", "RG d-g"},
      {"roomgoal-kdg", "roomgoal-kdg", "roomgoal", "RoomGoal k-d-g", "RG k-d-g"},
  };
  return columns;
}

const std::vector<std::string>& learned_planners() {
  static const std::vector<std::string> planners = {"e2e", "rp-only", "ss-only", "rpn"};
  return planners;
}

std::string planner_title(const std::string& planner) {
  if (planner == "rpn") return "RPN";
  if (planner == "ss-only") return "SS-only";
  if (planner == "rp-only") return "RP-only";
  if (planner == "e2e") return "E2E";
  if (planner == "oracle") return "Oracle";
  return planner;
}

bool departs(double ours, double se, double paper) { return std::abs(ours - paper) > se + 0.05; }

namespace {

constexpr const char* kOurs = "#1f77b4";
constexpr const char* kPaper = "#ff7f0e";
const char* kRunColors[] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd"};

struct Cell {
  double mean = 0, se = 0;  // %
};

Result<Cell> percent_of(const json& ms, const std::string& where) {
  if (!ms.is_object() || !ms.contains("mean") || !ms["mean"].is_number() || !ms.contains("se") ||
      !ms["se"].is_number()) {
    return Error{fmt::format("{}: no mean/se", where)};
  }
  return Cell{100.0 * ms["mean"].get<double>(), 100.0 * ms["se"].get<double>()};
}

std::string pm(const Cell& c) { return fmt::format("{:.1f} ± {:.1f}", c.mean, c.se); }
std::string opt_pct(const std::optional<double>& v) {
  return v ? fmt::format("{:.1f}", *v) : std::string("/");
}

std::string breakdown_title(const std::string& key) {
  static const std::map<std::string, std::string> names = {
      {"success", "Success"},   {"all_sat", "All Sat"},       {"no_prec", "No Prec"},
      {"max_iter", "Max Iter"}, {"controller", "Controller"}, {"bad_goal", "Bad Goal"},
      {"max_step", "Max Step"}};
  auto it = names.find(key);
  return it == names.end() ? key : it->second;
}

std::string md_row(const std::vector<std::string>& cells) {
  std::string out = "|";
  for (const auto& c : cells) out += " " + c + " |";
  return out + "\n";
}

}  // namespace

Result<Tables> build_tables(const TableInputs& in) {
  const auto& cols = grid_columns();
  std::vector<std::string> rows = learned_planners();
  rows.push_back("oracle");
  const int trials = in.scale.trials, seeds = in.scale.seeds;

  // Success per planner and column.
  std::map<std::string, std::vector<Cell>> ours;
  for (const auto& p : rows) {
    for (const auto& c : cols) {
      const std::string key = c.key + " " + p;
      auto it = in.evals.find(key);
      if (it == in.evals.end()) return Error{fmt::format("no evaluation of {} on {}", p, c.task)};
      auto cell = percent_of(it->second.value("success_rate", json()), key);
      if (!cell.ok()) return cell.error();
      ours[p].push_back(*cell);
    }
  }
  // The D=6 breakdown.
  std::map<std::string, std::vector<Cell>> breakdown;
  for (const auto& p : rows) {
    const std::string key = "doorkey-d6 " + p;
    const json& e = in.evals.at(key);
    for (const auto& b : in.paper.breakdown_columns) {
      auto cell = b == "success" ? percent_of(e.value("success_rate", json()), key)
                                 : percent_of(e.value("errors", json::object()).value(b, json()),
                                              key + " " + b);
      if (!cell.ok()) return cell.error();
      breakdown[p].push_back(*cell);
    }
  }

  // ---- table.json ----
  Tables t;
  json& j = t.table;
  j["format"] = "rpn-reproduce-grid";
  j["version"] = 1;
  j["scale"] = in.scale.to_json();
  j["units"] = "percent; mean and standard error over the evaluation seeds";
  json jcols = json::array();
  for (const auto& c : cols) {
    jcols.push_back({{"key", c.key}, {"task", c.task}, {"domain", c.domain}, {"title", c.title}});
  }
  j["columns"] = jcols;
  j["planners"] = rows;
  json departures = json::array();
  for (const auto& p : rows) {
    json o = json::array();
    for (size_t c = 0; c < cols.size(); ++c) {
      json cell = {{"mean", ours[p][c].mean}, {"se", ours[p][c].se}};
      auto pit = in.paper.success.find(p);
      if (pit != in.paper.success.end()) {
        const double paper = pit->second[c];
        cell["paper"] = paper;
        cell["departs"] = departs(ours[p][c].mean, ours[p][c].se, paper);
        if (cell["departs"].get<bool>()) {
          departures.push_back({{"planner", p},
                                {"column", cols[c].key},
                                {"ours", ours[p][c].mean},
                                {"se", ours[p][c].se},
                                {"paper", paper}});
        }
      } else {
        cell["paper"] = nullptr;
      }
      cell["eval"] = in.evals.at(cols[c].key + " " + p)["path"];
      o.push_back(cell);
    }
    j["success"][p] = o;
  }
  j["departures"] = departures;
  json jb = {{"task", "doorkey-d6"}, {"columns", in.paper.breakdown_columns}};
  for (const auto& p : rows) {
    json o = json::array();
    auto pit = in.paper.doorkey_d6_breakdown.find(p);
    for (size_t b = 0; b < in.paper.breakdown_columns.size(); ++b) {
      json cell = {{"mean", breakdown[p][b].mean}, {"se", breakdown[p][b].se}};
      cell["paper"] = pit != in.paper.doorkey_d6_breakdown.end() && pit->second[b]
                          ? json(*pit->second[b])
                          : json(nullptr);
      o.push_back(cell);
    }
    jb["rows"][p] = o;
  }
  j["doorkey_d6_breakdown"] = jb;

  std::vector<std::string> notes;
  notes.push_back(fmt::format(
      "Scale '{}': {} training + {} validation demonstrations per domain, {} epochs, {} trials x "
      "{} evaluation seeds per column{}.",
      in.scale.name, in.scale.train_demos, in.scale.val_demos, in.scale.epochs, trials, seeds,
      in.scale.name == "full" ? " (the paper's scale)"
                              : " (NOT the paper's scale: the numbers are a smoke test)"));
  notes.push_back(
      "Evaluation (grid.md 9, G3, G4): fresh expert-solvable instances only, at most 100 planner "
      "calls per episode, no replanning inside a macro, regression depth M = 10, the paper's "
      "serialization (learning.md L1). Numbers are % of episodes, mean ± standard error over the "
      "evaluation seeds.");
  notes.push_back(
      "Models: DoorKey columns use the models trained on doorkey-d2 demonstrations; RoomGoal "
      "columns use the models trained on roomgoal-train. best.pt = the epoch with the lowest "
      "loss on held-out data of the training task (evaluation tasks never pick checkpoints). "
      "Adam 1e-3, batch 128.");
  if (auto it = in.data.find("roomgoal-train"); it != in.data.end() && it->second.contains("mix")) {
    const json& mix = it->second["mix"];
    notes.push_back(fmt::format(
        "RoomGoal training data is the roomgoal-train task: a fair coin per demonstration seed "
        "picks k-d or d-g (docs/decisions.md G-2), giving {} k-d + {} d-g of {} here; the paper "
        "used exactly half of each (2500 + 2500 of 5000, sharing room maps between the halves).",
        mix.value("k-d", 0), mix.value("d-g", 0), mix.value("k-d", 0) + mix.value("d-g", 0)));
  }
  notes.push_back(
      "Oracle: the same regression planner over the ground-truth SubgoalOracle (the upper bound; "
      "the paper has no such row).");
  notes.push_back(
      "† marks a cell whose difference from the paper exceeds its error bar (|ours - paper| > "
      "se + 0.05, the paper rounding to 0.1).");
  notes.push_back(
      "Breakdown '/' = a category the paper's model cannot raise (grid.md 10); ours shows the "
      "measured 0.0 there.");
  j["notes"] = notes;

  json data = json::object(), models = json::object();
  for (const auto& [k, v] : in.data) {
    data[k] = {{"path", v.value("path", "")},  {"sha256", v.value("sha256", "")},
               {"task", v.value("task", "")},  {"seed", v.value("seed", 0)},
               {"demos", v.value("demos", 0)}, {"rejected", v.value("rejected", 0)}};
    if (v.contains("mix")) data[k]["mix"] = v["mix"];
  }
  for (const auto& [k, v] : in.models) {
    models[k] = {{"path", v.value("path", "")},
                 {"sha256", v.value("sha256", "")},
                 {"epochs", v.value("epochs_done", 0)},
                 {"best_epoch", v.value("best_epoch", 0)},
                 {"best_val_loss", v.value("best_val_loss", 0.0)}};
  }
  json stages = json::array();
  for (const auto& s : in.stages) {
    stages.push_back({{"name", s.name}, {"reused", s.reused}, {"seconds", s.seconds}});
  }
  j["provenance"] = in.provenance;
  j["provenance"]["data"] = data;
  j["provenance"]["models"] = models;
  j["stages"] = stages;

  // ---- table.md ----
  const std::string revision = in.provenance.value("git_revision", "unknown");
  const std::string when = in.provenance.value("time_utc", "");
  const std::string command = in.provenance.value("command", "");
  std::string md;
  md += fmt::format("# Grid table: ours beside the paper's ({} scale)\n\n", in.scale.name);
  md += fmt::format("`{}` at revision `{}`, {}.\n\n", command, revision, when);
  md += fmt::format(
      "Success rate in %, mean ± standard error over {} evaluation seeds x {} trials; the "
      "paper's number on the row below ours.\n\n",
      seeds, trials);
  std::vector<std::string> header = {"planner"};
  for (const auto& c : cols) header.push_back(c.title);
  md += md_row(header);
  md += "|---|" + [&] {
    std::string s;
    for (size_t c = 0; c < cols.size(); ++c) s += "---:|";
    return s;
  }() + "\n";
  viz::HtmlTable success_html{"Success rate (%): ours (mean ± se) and the paper's", header, {}};
  for (const auto& p : rows) {
    std::vector<std::string> r = {planner_title(p)}, rp = {planner_title(p) + " (paper)"};
    auto pit = in.paper.success.find(p);
    for (size_t c = 0; c < cols.size(); ++c) {
      std::string cell = pm(ours[p][c]);
      if (pit != in.paper.success.end()) {
        if (departs(ours[p][c].mean, ours[p][c].se, pit->second[c])) cell += " †";
        rp.push_back(fmt::format("{:.1f}", pit->second[c]));
      }
      r.push_back(cell);
    }
    md += md_row(r);
    success_html.rows.push_back(r);
    if (pit != in.paper.success.end()) {
      md += md_row(rp);
      success_html.rows.push_back(rp);
    }
  }
  md += "\n## DoorKey D=6 error breakdown (% of episodes)\n\n";
  std::vector<std::string> bheader = {"planner"};
  for (const auto& b : in.paper.breakdown_columns) bheader.push_back(breakdown_title(b));
  md += md_row(bheader);
  md += "|---|" + [&] {
    std::string s;
    for (size_t b = 0; b < in.paper.breakdown_columns.size(); ++b) s += "---:|";
    return s;
  }() + "\n";
  viz::HtmlTable breakdown_html{"DoorKey D=6 error breakdown (% of episodes)", bheader, {}};
  for (const auto& p : rows) {
    std::vector<std::string> r = {planner_title(p)}, rp = {planner_title(p) + " (paper)"};
    auto pit = in.paper.doorkey_d6_breakdown.find(p);
    for (size_t b = 0; b < in.paper.breakdown_columns.size(); ++b) {
      r.push_back(pm(breakdown[p][b]));
      if (pit != in.paper.doorkey_d6_breakdown.end()) rp.push_back(opt_pct(pit->second[b]));
    }
    md += md_row(r);
    breakdown_html.rows.push_back(r);
    if (pit != in.paper.doorkey_d6_breakdown.end()) {
      md += md_row(rp);
      breakdown_html.rows.push_back(rp);
    }
  }
  md += "\n## Notes\n\n";
  for (const auto& n : notes) md += "- " + n + "\n";
  md += "\n## Provenance\n\n";
  md += fmt::format("- revision `{}`, host `{}`, {}\n", revision, in.provenance.value("host", ""),
                    when);
  md += fmt::format("- seeds: {}\n", in.provenance.value("seeds", json::object()).dump());
  for (const auto& [k, v] : data.items()) {
    md += fmt::format("- data `{}`: sha256 `{}`\n", v["path"].get<std::string>(),
                      v["sha256"].get<std::string>());
  }
  for (const auto& [k, v] : models.items()) {
    md += fmt::format("- model `{}` (best epoch {} of {}): sha256 `{}`\n",
                      v["path"].get<std::string>(), v["best_epoch"].get<int>(),
                      v["epochs"].get<int>(), v["sha256"].get<std::string>());
  }
  t.markdown = md;

  // ---- report.html ----
  viz::HtmlReport r(fmt::format("rpn reproduce grid: {} scale", in.scale.name));
  r.paragraph(fmt::format("{} — revision {}, {}.", command, revision, when));
  r.heading("Success rate per column");
  r.table(success_html);
  r.begin_row();
  std::vector<std::string> groups;
  for (const auto& c : cols) groups.push_back(c.short_title);
  for (const auto& p : rows) {
    viz::BarChart chart;
    chart.title = planner_title(p) + ": success (%)";
    chart.y_label = "success %";
    chart.groups = groups;
    viz::BarSeries o{"ours (± se)", kOurs, {}, {}};
    for (const auto& c : ours[p]) {
      o.values.push_back(c.mean);
      o.errors.push_back(c.se);
    }
    chart.series.push_back(o);
    if (auto pit = in.paper.success.find(p); pit != in.paper.success.end()) {
      viz::BarSeries ps{"paper", kPaper, {}, {}};
      for (double v : pit->second) ps.values.push_back(v);
      chart.series.push_back(ps);
    }
    r.bar_chart(chart);
  }
  r.end_row();
  r.heading("DoorKey D=6 error breakdown");
  r.table(breakdown_html);
  r.begin_row();
  std::vector<std::string> bgroups;
  for (const auto& b : in.paper.breakdown_columns) bgroups.push_back(breakdown_title(b));
  for (const auto& p : rows) {
    viz::BarChart chart;
    chart.title = planner_title(p) + ": D=6 outcomes (%)";
    chart.y_label = "% of episodes";
    chart.groups = bgroups;
    viz::BarSeries o{"ours (± se)", kOurs, {}, {}};
    for (const auto& c : breakdown[p]) {
      o.values.push_back(c.mean);
      o.errors.push_back(c.se);
    }
    chart.series.push_back(o);
    if (auto pit = in.paper.doorkey_d6_breakdown.find(p);
        pit != in.paper.doorkey_d6_breakdown.end()) {
      chart.series.push_back({"paper", kPaper, pit->second, {}});
    }
    r.bar_chart(chart);
  }
  r.end_row();
  r.heading("Training curves");
  r.paragraph(
      "Loss (sum of the head means) per epoch from each run's metrics.jsonl: training solid, "
      "held-out validation dashed (same colour). DK = DoorKey, RG = RoomGoal in the charts.");
  r.begin_row();
  for (const std::string domain : {"doorkey", "roomgoal"}) {
    viz::LineChart chart;
    chart.title = fmt::format("{} models: loss per epoch", domain);
    chart.x_label = "epoch";
    chart.y_label = "loss";
    size_t color = 0;
    for (const auto& p : learned_planners()) {
      auto it = in.metrics.find(domain + "-" + p);
      if (it == in.metrics.end()) continue;
      viz::LineSeries tr{planner_title(p), kRunColors[color % 4], {}, false, true};
      viz::LineSeries va{planner_title(p) + " validation", kRunColors[color % 4], {}, true, false};
      for (const auto& line : it->second) {
        const double epoch = line.value("epoch", 0);
        const json train = line.value("train", json::object());
        const json val = line.value("val", json::object());
        if (train.contains("loss") && train["loss"].is_number()) {
          tr.points.emplace_back(epoch, train["loss"].get<double>());
        }
        if (val.contains("loss") && val["loss"].is_number()) {
          va.points.emplace_back(epoch, val["loss"].get<double>());
        }
      }
      chart.series.push_back(tr);
      chart.series.push_back(va);
      ++color;
    }
    r.line_chart(chart);
  }
  r.end_row();
  r.heading("Notes");
  for (const auto& n : notes) r.paragraph(n);
  r.heading("Stages");
  viz::HtmlTable st{"", {"stage", "reused", "seconds"}, {}};
  for (const auto& s : in.stages) {
    st.rows.push_back({s.name, s.reused ? "yes" : "no", fmt::format("{:.1f}", s.seconds)});
  }
  r.table(st);
  r.heading("Provenance");
  r.preformatted(j["provenance"].dump(2));
  t.html = r.html();
  return t;
}

}  // namespace rpn::reproduce
