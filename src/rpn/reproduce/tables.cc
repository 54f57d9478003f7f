#include "rpn/reproduce/tables.h"

#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "rpn/viz/report.h"

namespace rpn::reproduce {

using nlohmann::json;

const std::vector<GridColumn>& grid_columns() {
  static const std::vector<GridColumn> columns = {
      {"doorkey-d2", "doorkey-d2", "doorkey", "DoorKey D=2 (train)", "2", 2},
      {"doorkey-d4", "doorkey-d4", "doorkey", "DoorKey D=4", "4", 4},
      {"doorkey-d6", "doorkey-d6", "doorkey", "DoorKey D=6", "6", 6},
      {"roomgoal-kd", "roomgoal-kd", "roomgoal", "RoomGoal k-d (train)", "k-d (train)", 0},
      {"roomgoal-dg", "roomgoal-dg", "roomgoal", "RoomGoal d-g (train)", "d-g (train)", 0},
      {"roomgoal-kdg", "roomgoal-kdg", "roomgoal", "RoomGoal k-d-g", "k-d-g", 0},
  };
  return columns;
}

bool departs(double ours, double se, double paper) { return std::abs(ours - paper) > se + 0.05; }

bool departs(double ours, double se, const PaperNumber& paper, double paper_se) {
  const double bar = se + paper_se + 0.05;
  if (paper.below) return ours - paper.value > bar;  // [0, value): only above can depart
  return std::abs(ours - paper.value) > bar;
}

namespace {

std::string opt_pct(const std::optional<double>& v) {
  return v ? fmt::format("{:.1f}", *v) : std::string("/");
}

// Our numbers: success per planner and column, and the D=6 breakdown per planner.
struct GridCells {
  std::vector<std::string> rows;  // learned planners, then "oracle"
  std::map<std::string, std::vector<Cell>> success, breakdown;
};

Result<GridCells> grid_cells(const TableInputs& in) {
  GridCells g;
  g.rows = learned_planners();
  g.rows.push_back("oracle");
  for (const auto& p : g.rows) {
    for (const auto& c : grid_columns()) {
      const std::string key = c.key + " " + p;
      auto it = in.evals.find(key);
      if (it == in.evals.end()) return Error{fmt::format("no evaluation of {} on {}", p, c.task)};
      auto cell = percent_of(it->second.value("success_rate", json()), key);
      if (!cell.ok()) return cell.error();
      g.success[p].push_back(*cell);
    }
    const std::string key = "doorkey-d6 " + p;
    auto b = breakdown_cells(in.evals.at(key), in.paper.breakdown_columns, key);
    if (!b.ok()) return b.error();
    g.breakdown[p] = *b;
  }
  return g;
}

std::vector<std::string> grid_notes(const TableInputs& in) {
  const int trials = in.scale.trials, seeds = in.scale.seeds;
  std::vector<std::string> notes;
  notes.push_back(fmt::format(
      "Scale '{}': {} training + {} validation demonstrations per domain, {} epochs, {} trials x "
      "{} evaluation seeds per column{}.",
      in.scale.name, in.scale.train_demos, in.scale.val_demos, in.scale.epochs, trials, seeds,
      in.scale.name == "full" ? " (the paper's scale)"
                              : " (NOT the paper's scale: the numbers are a smoke test)"));
  notes.push_back(
      "Evaluation (docs/decisions.md E-6, E-7, D-4): fresh expert-solvable instances only, at "
      "most 100 planner calls per episode, no replanning inside a macro, regression depth M = "
      "10, the paper's serialization (docs/decisions.md E-1). Numbers are % of episodes, mean ± "
      "standard error over the evaluation seeds.");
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
      "Breakdown '/' = a category the paper's model cannot raise (docs/decisions.md R-17); ours "
      "shows the measured 0.0 there.");
  return notes;
}

json grid_json(const TableInputs& in, const GridCells& g, const std::vector<std::string>& notes) {
  const auto& cols = grid_columns();
  json j;
  j["format"] = "rpn-reproduce-grid";
  j["version"] = 1;
  j["scale"] = in.scale.to_json();
  j["units"] = "percent; mean and standard error over the evaluation seeds";
  json jcols = json::array();
  for (const auto& c : cols) {
    jcols.push_back({{"key", c.key}, {"task", c.task}, {"domain", c.domain}, {"title", c.title}});
  }
  j["columns"] = jcols;
  j["planners"] = g.rows;
  json departures = json::array();
  for (const auto& p : g.rows) {
    json o = json::array();
    for (size_t c = 0; c < cols.size(); ++c) {
      const Cell& ours = g.success.at(p)[c];
      json cell = {{"mean", ours.mean}, {"se", ours.se}};
      auto pit = in.paper.success.find(p);
      if (pit != in.paper.success.end()) {
        const double paper = pit->second[c];
        cell["paper"] = paper;
        cell["departs"] = departs(ours.mean, ours.se, paper);
        if (cell["departs"].get<bool>()) {
          departures.push_back({{"planner", p},
                                {"column", cols[c].key},
                                {"ours", ours.mean},
                                {"se", ours.se},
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
  for (const auto& p : g.rows) {
    json o = json::array();
    auto pit = in.paper.doorkey_d6_breakdown.find(p);
    for (size_t b = 0; b < in.paper.breakdown_columns.size(); ++b) {
      json cell = {{"mean", g.breakdown.at(p)[b].mean}, {"se", g.breakdown.at(p)[b].se}};
      cell["paper"] = pit != in.paper.doorkey_d6_breakdown.end() && pit->second[b]
                          ? json(*pit->second[b])
                          : json(nullptr);
      o.push_back(cell);
    }
    jb["rows"][p] = o;
  }
  j["doorkey_d6_breakdown"] = jb;
  add_json_tail(j, notes, in.provenance, in.data, in.models, in.stages);
  return j;
}

// The success table: ours (mean ± se, † on a departure), the paper's row below each of ours.
viz::HtmlTable success_table(const TableInputs& in, const GridCells& g) {
  const auto& cols = grid_columns();
  std::vector<std::string> header = {"planner"};
  for (const auto& c : cols) header.push_back(c.title);
  viz::HtmlTable t{"Success rate (%): ours (mean ± se) and the paper's", header, {}};
  for (const auto& p : g.rows) {
    std::vector<std::string> r = {planner_title(p)}, rp = {planner_title(p) + " (paper)"};
    auto pit = in.paper.success.find(p);
    for (size_t c = 0; c < cols.size(); ++c) {
      const Cell& ours = g.success.at(p)[c];
      std::string cell = pm(ours);
      if (pit != in.paper.success.end()) {
        if (departs(ours.mean, ours.se, pit->second[c])) cell += " †";
        rp.push_back(fmt::format("{:.1f}", pit->second[c]));
      }
      r.push_back(cell);
    }
    t.rows.push_back(r);
    if (pit != in.paper.success.end()) t.rows.push_back(rp);
  }
  return t;
}

viz::HtmlTable breakdown_table(const TableInputs& in, const GridCells& g) {
  const auto header = breakdown_header(in.paper.breakdown_columns);
  viz::HtmlTable t{"DoorKey D=6 error breakdown (% of episodes)", header, {}};
  for (const auto& p : g.rows) {
    std::vector<std::string> r = {planner_title(p)}, rp = {planner_title(p) + " (paper)"};
    auto pit = in.paper.doorkey_d6_breakdown.find(p);
    for (size_t b = 0; b < in.paper.breakdown_columns.size(); ++b) {
      r.push_back(pm(g.breakdown.at(p)[b]));
      if (pit != in.paper.doorkey_d6_breakdown.end()) rp.push_back(opt_pct(pit->second[b]));
    }
    t.rows.push_back(r);
    if (pit != in.paper.doorkey_d6_breakdown.end()) t.rows.push_back(rp);
  }
  return t;
}

std::string grid_markdown(const TableInputs& in, const json& j, const viz::HtmlTable& success,
                          const viz::HtmlTable& breakdown, const std::vector<std::string>& notes) {
  std::string md;
  md += fmt::format("# Grid table: ours beside the paper's ({} scale)\n\n", in.scale.name);
  md += fmt::format("`{}` at revision `{}`, {}.\n\n", in.provenance.value("command", ""),
                    in.provenance.value("git_revision", "unknown"),
                    in.provenance.value("time_utc", ""));
  md += fmt::format(
      "Success rate in %, mean ± standard error over {} evaluation seeds x {} trials; the "
      "paper's number on the row below ours.\n\n",
      in.scale.seeds, in.scale.trials);
  md += markdown_table(success);
  md += "\n## DoorKey D=6 error breakdown (% of episodes)\n\n";
  md += markdown_table(breakdown);
  md += markdown_notes_and_provenance(notes, j["provenance"]);
  return md;
}

std::string grid_html(const TableInputs& in, const GridCells& g, const json& j,
                      const viz::HtmlTable& success, const viz::HtmlTable& breakdown,
                      const std::vector<std::string>& notes) {
  const auto& cols = grid_columns();
  const std::string cmd = made_by(in.provenance);
  viz::HtmlReport r(fmt::format("rpn reproduce grid: {} scale", in.scale.name));
  report_head(r, in.provenance);
  // Success against difficulty: one figure per domain, every planner, the paper's markers.
  r.heading("Success against task difficulty");
  r.begin_row();
  for (const char* domain : {"doorkey", "roomgoal"}) {
    const bool doorkey = std::string(domain) == "doorkey";
    std::vector<SuccessCurve> curves;
    std::vector<std::string> categories;
    std::vector<viz::Link> files = {{"paper.json", ""}};
    for (const auto& p : g.rows) {
      SuccessCurve c{planner_title(p), planner_color(p), {}, {}, {}};
      auto pit = in.paper.success.find(p);
      for (size_t k = 0; k < cols.size(); ++k) {
        if (cols[k].domain != domain) continue;
        c.x.push_back(doorkey ? cols[k].doors : static_cast<double>(c.x.size()));
        c.ours.push_back(g.success.at(p)[k]);
        c.paper.push_back(pit == in.paper.success.end()
                              ? std::nullopt
                              : std::optional<Cell>(Cell{pit->second[k], 0.0}));
        files.push_back({in.evals.at(cols[k].key + " " + p)["path"].get<std::string>(), ""});
      }
      curves.push_back(std::move(c));
    }
    for (const auto& c : cols) {
      if (c.domain == domain && !doorkey) categories.push_back(c.axis);
    }
    const std::string title =
        doorkey ? "DoorKey: success against doors to open D" : "RoomGoal: success per task";
    const std::string what =
        doorkey ? fmt::format(
                      "Success rate on DoorKey with D doors to open (models trained on "
                      "D=2 only), every planner: ours as mean ± standard error over {} "
                      "evaluation seeds x {} trials (dots, joined), the paper's value as "
                      "a hollow diamond of the same colour (the paper gives no error "
                      "bars). The oracle is the ground-truth upper bound.",
                      in.scale.seeds, in.scale.trials)
                : fmt::format(
                      "Success rate on the RoomGoal tasks (models trained on a k-d / d-g "
                      "mix; k-d-g composes both), ours mean ± se over {} seeds x {} "
                      "trials, the paper's value as a hollow diamond.",
                      in.scale.seeds, in.scale.trials);
    r.figure(viz::line_chart_svg(
                 success_chart(title, doorkey ? "doors to open D" : "task", categories, curves)),
             what + " " + cmd, files);
  }
  r.end_row();
  r.table(success);
  // The D=6 breakdown as stacked bars, ours beside the paper's.
  r.heading("DoorKey D=6: how episodes end");
  {
    std::vector<viz::Link> files = {{"paper.json", ""}};
    for (const auto& p : g.rows) {
      files.push_back({in.evals.at("doorkey-d6 " + p)["path"].get<std::string>(), ""});
    }
    r.figure(viz::stacked_bar_chart_svg(breakdown_chart(
                 "DoorKey D=6: outcome of every episode", in.paper.breakdown_columns, g.rows,
                 g.breakdown, in.paper.doorkey_d6_breakdown)),
             fmt::format("Share of DoorKey D=6 episodes per outcome, per planner: ours (solid, "
                         "mean over the seeds; the tooltip gives ± se) beside the paper's "
                         "(faded; a category the paper's model cannot raise counts 0). Success, "
                         "then the failure kinds: {} {}",
                         outcome_legend(), cmd),
             files);
  }
  r.table(breakdown);
  episode_section(
      r, in.episodes,
      "Episode viewers (frames, and beside each planner call its regression trace, subgoal "
      "and the controller's outcome) for one success and one episode of each failure kind "
      "that occurred, replayed from the evaluation (same seed and trial; a replay ending "
      "otherwise than the evaluation recorded says so).");
  training_figures(r, in.metrics, in.models, {"doorkey", "roomgoal"}, learned_planners(), cmd);
  std::vector<std::string> evals;
  for (const auto& [key, e] : in.evals) evals.push_back(e["path"].get<std::string>());
  report_tail(r, notes, in.stages, source_links(evals, in.models, in.episodes), j["provenance"]);
  return r.html();
}

}  // namespace

Result<Tables> build_tables(const TableInputs& in) {
  auto g = grid_cells(in);
  if (!g.ok()) return g.error();
  const auto notes = grid_notes(in);
  Tables t;
  t.table = grid_json(in, *g, notes);
  const auto success = success_table(in, *g);
  const auto breakdown = breakdown_table(in, *g);
  t.markdown = grid_markdown(in, t.table, success, breakdown, notes);
  t.html = grid_html(in, *g, t.table, success, breakdown, notes);
  return t;
}

}  // namespace rpn::reproduce
