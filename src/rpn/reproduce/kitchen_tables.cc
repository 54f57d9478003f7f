#include "rpn/reproduce/kitchen_tables.h"

#include <fmt/format.h>

#include <cmath>
#include <tuple>

#include "rpn/base/stats.h"
#include "rpn/eval/episode.h"
#include "rpn/viz/report.h"

namespace rpn::reproduce {

using nlohmann::json;

namespace {

constexpr const char* kBreakdownTask = "kitchen-i6-d3";
constexpr double kCompletionPaperSe = 0.1;  // the paper: every completion s.e. is <= 0.1

// {mean, se} over per-seed values (eval::evaluate's definition).
json mean_se(const std::vector<double>& v) {
  const MeanSe m = rpn::mean_se(v);
  return {{"mean", m.mean}, {"se", m.se}};
}

std::vector<std::string> breakdown_columns() {
  std::vector<std::string> cols;
  for (eval::Outcome o : eval::kAllOutcomes) cols.emplace_back(eval::outcome_key(o));
  return cols;
}

}  // namespace

Result<json> combine_seed_shards(const std::vector<json>& shards) {
  if (shards.empty()) return Error{"no evaluation shards"};
  std::vector<double> success, completion;
  std::map<std::string, std::vector<double>> errors;
  json paths = json::array();
  int trials = 0;
  for (const auto& shard : shards) {
    const json seeds = shard.value("per_seed", json::array());
    if (!seeds.is_array() || seeds.empty()) {
      return Error{fmt::format("{}: no per_seed results", shard.value("path", "an eval file"))};
    }
    for (const auto& s : seeds) {
      trials = s.value("trials", 0);
      if (trials < 1)
        return Error{fmt::format("{}: a seed without trials", shard.value("path", ""))};
      success.push_back(s.value("success_rate", 0.0));
      completion.push_back(s.value("subgoal_completion", 0.0));
      const json counts = s.value("outcomes", json::object());
      for (const auto& key : breakdown_columns()) {
        if (key == "success") continue;
        errors[key].push_back(counts.value(key, 0) / static_cast<double>(trials));
      }
    }
    paths.push_back(shard.value("path", ""));
  }
  json errs = json::object();
  for (const auto& [k, v] : errors) errs[k] = mean_se(v);
  return json{{"success_rate", mean_se(success)},
              {"subgoal_completion", mean_se(completion)},
              {"errors", errs},
              {"trials", trials},
              {"seeds", success.size()},
              {"evals", paths}};
}

namespace {

// Our numbers per planner: success and completion per column, the I=6, D=3 breakdown; and the
// RPN's success per (I, D).
struct KitchenCells {
  std::vector<std::string> rows;  // learned planners, then "oracle"
  std::map<std::string, std::vector<Cell>> success, completion, breakdown;
  std::vector<std::vector<Cell>> sweep;  // [I - 1][D - 1]
  std::vector<std::vector<std::string>> sweep_tasks;
};

Result<Cell> eval_cell(const KitchenTableInputs& in, const std::string& key, const char* field) {
  auto it = in.evals.find(key);
  if (it == in.evals.end()) return Error{fmt::format("no evaluation of {}", key)};
  return percent_of(it->second.value(field, json()), key + " " + field);
}

Result<KitchenCells> kitchen_cells(const KitchenTableInputs& in) {
  KitchenCells k;
  k.rows = learned_planners();
  k.rows.push_back("oracle");
  for (const auto& p : k.rows) {
    for (const auto& c : kitchen_columns()) {
      auto s = eval_cell(in, c.task + " " + p, "success_rate");
      if (!s.ok()) return s.error();
      auto m = eval_cell(in, c.task + " " + p, "subgoal_completion");
      if (!m.ok()) return m.error();
      k.success[p].push_back(*s);
      k.completion[p].push_back(*m);
    }
    const std::string key = std::string(kBreakdownTask) + " " + p;
    auto b = breakdown_cells(in.evals.at(key), breakdown_columns(), key);
    if (!b.ok()) return b.error();
    k.breakdown[p] = *b;
  }
  for (int i = 1; i <= 6; ++i) {
    k.sweep.emplace_back();
    k.sweep_tasks.emplace_back();
    for (int d = 1; d <= 3; ++d) {
      const std::string task = fmt::format("kitchen-i{}-d{}", i, d);
      auto s = eval_cell(in, task + " rpn", "success_rate");
      if (!s.ok()) return s.error();
      k.sweep.back().push_back(*s);
      k.sweep_tasks.back().push_back(task);
    }
  }
  return k;
}

std::vector<std::string> kitchen_notes(const KitchenTableInputs& in) {
  const auto& s = in.scale.scale;
  std::vector<std::string> notes;
  notes.push_back(fmt::format(
      "Scale '{}': {} training + {} validation demonstrations of kitchen-i3-d2 (teleport), {} "
      "epochs, {} trials x {} evaluation seeds per task, the sweep {} trials x {} seeds{}.",
      s.name, s.train_demos, s.val_demos, s.epochs, s.trials, s.seeds, in.scale.sweep.trials,
      in.scale.sweep.seeds,
      s.name == "full" ? " (the paper's data; fewer epochs and trials, docs/decisions.md R-10)"
                       : " (NOT the paper's scale: a smoke test, the numbers mean nothing)"));
  notes.push_back(fmt::format(
      "The paper reports {} trials per task with the s.e. over {} evaluation seeds; we ran {} "
      "per task ({} x {}), what fits the 6-hour budget on 2 cores (docs/decisions.md R-10).",
      in.paper.trials, in.paper.seeds, s.trials * s.seeds, s.trials, s.seeds));
  notes.push_back(
      "Evaluation: fresh expert-solvable scenes, motion planning on (no teleport), at most 10 x I "
      "planner calls, the paper's serialization with the kitchen's `progress` tie-break "
      "(docs/decisions.md T-15), M = 10. Success and subgoal completion (the fraction of goal "
      "atoms holding at the end) are % of episodes, mean ± s.e. over the seeds.");
  std::string freeze;
  if (in.scale.freeze_encoder_after > 0) {
    freeze = fmt::format("; the image encoder frozen after epoch {} (T-13)",
                         in.scale.freeze_encoder_after);
    if (in.scale.frozen_lr > 0) freeze += fmt::format(", the frozen epochs at {:g} (T-16)",
                                                      in.scale.frozen_lr);
  }
  notes.push_back(fmt::format(
      "Models: the four kinds with the CNN image encoder, trained on kitchen-i3-d2; best.pt = "
      "the epoch with the lowest loss on the validation set (same tasks, another seed). Adam "
      "1e-3, batch 128{}.",
      freeze));
  notes.push_back(
      "Oracle: the same regression planner over the ground-truth subgoal oracle (the paper has "
      "no such row).");
  notes.push_back(
      "† marks a number whose difference from the paper's exceeds the error bars: |ours - "
      "paper| > our se + the paper's se + 0.05 (completion: the paper's se taken as 0.1, its "
      "stated bound); a paper bound \"<0.1\" departs only when ours is above it by more.");
  notes.push_back(
      "Sweep: the RPN's success on every kitchen-iI-dD; the six paper tasks come from the main "
      "evaluation, the others from the sweep's seeds.");
  return notes;
}

// "98.5 ± 0.1" with a dagger when it departs from `paper`.
std::string cell_text(const Cell& c, const PaperNumber* paper, double paper_se) {
  std::string t = pm(c);
  if (paper && departs(c.mean, c.se, *paper, paper_se)) t += " †";
  return t;
}

json paper_cell(const PaperKitchen& paper, const std::string& p, size_t c) {
  if (!paper.success.count(p)) return nullptr;
  return {{"success", paper.success.at(p)[c].to_json()},
          {"se", paper.success_se.at(p)[c].to_json()},
          {"completion", paper.completion.at(p)[c].to_json()}};
}

// The success / completion cells of one planner, with departures appended to `departures`.
json planner_json(const KitchenTableInputs& in, const KitchenCells& k, const std::string& p,
                  json& departures) {
  const auto& cols = kitchen_columns();
  const bool has_paper = in.paper.success.count(p) > 0;
  json o = json::array();
  for (size_t c = 0; c < cols.size(); ++c) {
    const Cell& s = k.success.at(p)[c];
    const Cell& m = k.completion.at(p)[c];
    json cell = {{"success", {{"mean", s.mean}, {"se", s.se}}},
                 {"completion", {{"mean", m.mean}, {"se", m.se}}},
                 {"paper", paper_cell(in.paper, p, c)},
                 {"evals", in.evals.at(cols[c].task + " " + p)["evals"]}};
    if (has_paper) {
      const PaperNumber& ps = in.paper.success.at(p)[c];
      const PaperNumber& pse = in.paper.success_se.at(p)[c];
      const PaperNumber& pc = in.paper.completion.at(p)[c];
      const bool ds = departs(s.mean, s.se, ps, pse.value);
      const bool dc = departs(m.mean, m.se, pc, kCompletionPaperSe);
      cell["departs"] = {{"success", ds}, {"completion", dc}};
      for (const auto& [metric, d, ours, paper] :
           {std::tuple{"success", ds, s, ps}, std::tuple{"completion", dc, m, pc}}) {
        if (!d) continue;
        departures.push_back({{"planner", p},
                              {"column", cols[c].task},
                              {"metric", metric},
                              {"ours", ours.mean},
                              {"se", ours.se},
                              {"paper", paper.to_json()}});
      }
    }
    o.push_back(cell);
  }
  return o;
}

json kitchen_json(const KitchenTableInputs& in, const KitchenCells& k,
                  const std::vector<std::string>& notes) {
  json j;
  j["format"] = "rpn-reproduce-kitchen";
  j["version"] = 1;
  j["scale"] = in.scale.to_json();
  j["units"] = "percent; mean and standard error over the evaluation seeds";
  json cols = json::array();
  for (const auto& c : kitchen_columns()) {
    cols.push_back({{"task", c.task},
                    {"title", c.title},
                    {"ingredients", c.ingredients},
                    {"dishes", c.dishes}});
  }
  j["columns"] = cols;
  j["planners"] = k.rows;
  j["paper"] = {{"trials_per_task", in.paper.trials}, {"seeds", in.paper.seeds}};
  json departures = json::array();
  for (const auto& p : k.rows) j["results"][p] = planner_json(in, k, p, departures);
  j["departures"] = departures;
  json jb = {{"task", kBreakdownTask}, {"columns", breakdown_columns()}};
  for (const auto& p : k.rows) {
    json o = json::array();
    for (const auto& c : k.breakdown.at(p)) o.push_back({{"mean", c.mean}, {"se", c.se}});
    jb["rows"][p] = o;
  }
  j["breakdown"] = jb;
  json sweep = {{"planner", "rpn"}, {"ingredients", {1, 2, 3, 4, 5, 6}}, {"dishes", {1, 2, 3}}};
  for (size_t i = 0; i < k.sweep.size(); ++i) {
    json row = json::array();
    for (size_t d = 0; d < k.sweep[i].size(); ++d) {
      const json& e = in.evals.at(k.sweep_tasks[i][d] + " rpn");
      row.push_back({{"task", k.sweep_tasks[i][d]},
                     {"mean", k.sweep[i][d].mean},
                     {"se", k.sweep[i][d].se},
                     {"trials", e["trials"]},
                     {"seeds", e["seeds"]}});
    }
    sweep["success"].push_back(row);
  }
  j["sweep"] = sweep;
  add_json_tail(j, notes, in.provenance, in.data, in.models, in.stages);
  return j;
}

// Ours "success ± se / completion ± se" (†), the paper's row below each of ours.
viz::HtmlTable kitchen_success_table(const KitchenTableInputs& in, const KitchenCells& k) {
  const auto& cols = kitchen_columns();
  std::vector<std::string> header = {"planner"};
  for (const auto& c : cols) header.push_back(c.title);
  viz::HtmlTable t{
      "Success % (mean ± se) / subgoal completion % (mean ± se): ours and the paper's", header, {}};
  for (const auto& p : k.rows) {
    std::vector<std::string> r = {planner_title(p)}, rp = {planner_title(p) + " (paper)"};
    const bool has_paper = in.paper.success.count(p) > 0;
    for (size_t c = 0; c < cols.size(); ++c) {
      const PaperNumber* ps = has_paper ? &in.paper.success.at(p)[c] : nullptr;
      const PaperNumber* pc = has_paper ? &in.paper.completion.at(p)[c] : nullptr;
      const double pse = has_paper ? in.paper.success_se.at(p)[c].value : 0.0;
      r.push_back(cell_text(k.success.at(p)[c], ps, pse) + " / " +
                  cell_text(k.completion.at(p)[c], pc, kCompletionPaperSe));
      if (has_paper) {
        rp.push_back(fmt::format("{} ± {} / {}", ps->text(), in.paper.success_se.at(p)[c].text(),
                                 pc->text()));
      }
    }
    t.rows.push_back(r);
    if (has_paper) t.rows.push_back(rp);
  }
  return t;
}

viz::HtmlTable kitchen_breakdown_table(const KitchenCells& k) {
  const auto header = breakdown_header(breakdown_columns());
  viz::HtmlTable t{"I=6, D=3 error breakdown (% of episodes)", header, {}};
  for (const auto& p : k.rows) {
    std::vector<std::string> r = {planner_title(p)};
    for (const auto& c : k.breakdown.at(p)) r.push_back(pm(c));
    t.rows.push_back(r);
  }
  return t;
}

viz::HtmlTable sweep_table(const KitchenCells& k) {
  viz::HtmlTable t{
      "RPN success (%) against ingredients I and dish slots D", {"I", "D=1", "D=2", "D=3"}, {}};
  for (size_t i = 0; i < k.sweep.size(); ++i) {
    std::vector<std::string> r = {fmt::format("{}", i + 1)};
    for (const auto& c : k.sweep[i]) r.push_back(pm(c));
    t.rows.push_back(r);
  }
  return t;
}

struct KitchenTablesText {
  viz::HtmlTable success, breakdown, sweep;
};

std::string kitchen_markdown(const KitchenTableInputs& in, const json& j,
                             const KitchenTablesText& t, const std::vector<std::string>& notes) {
  const auto& s = in.scale.scale;
  std::string md;
  md += fmt::format("# Kitchen table: ours beside the paper's ({} scale)\n\n", s.name);
  if (s.name != "full") {
    md += fmt::format(
        "**A smoke test at the '{}' scale, not a reproduction: the numbers mean nothing.**\n\n",
        s.name);
  }
  md += fmt::format("`{}` at revision `{}`, {}.\n\n", in.provenance.value("command", ""),
                    in.provenance.value("git_revision", "unknown"),
                    in.provenance.value("time_utc", ""));
  md += fmt::format(
      "Success % ± standard error / subgoal completion % ± standard error over {} evaluation "
      "seeds x {} trials; the paper's numbers on the row below ours ({} trials per task, s.e. "
      "over {} seeds).\n\n",
      s.seeds, s.trials, in.paper.trials, in.paper.seeds);
  md += markdown_table(t.success);
  md += "\n## I=6, D=3 error breakdown (% of episodes)\n\n";
  md += markdown_table(t.breakdown);
  md += fmt::format("\n## RPN sweep: success (%) against I and D\n\n");
  md += markdown_table(t.sweep);
  md += markdown_notes_and_provenance(notes, j["provenance"]);
  return md;
}

// The evaluation shards of "<task> <planner>" as links.
void add_shard_links(const KitchenTableInputs& in, const std::string& key,
                     std::vector<viz::Link>& out) {
  for (const auto& p : in.evals.at(key).value("evals", json::array())) {
    out.push_back({p.get<std::string>(), ""});
  }
}

std::string kitchen_html(const KitchenTableInputs& in, const KitchenCells& k, const json& j,
                         const KitchenTablesText& t, const std::vector<std::string>& notes) {
  const auto& cols = kitchen_columns();
  const auto& s = in.scale.scale;
  const std::string cmd = made_by(in.provenance);
  viz::HtmlReport r(fmt::format("rpn reproduce kitchen: {} scale", s.name));
  report_head(r, in.provenance);
  r.heading("Success per task");
  r.begin_row();
  {
    std::vector<std::string> categories;
    for (const auto& c : cols) {
      categories.push_back(fmt::format("I{}D{}{}", c.ingredients, c.dishes,
                                       c.task == cols.front().task ? " (train)" : ""));
    }
    std::vector<SuccessCurve> curves;
    std::vector<viz::Link> files = {{"paper.json", ""}};
    for (const auto& p : k.rows) {
      SuccessCurve c{planner_title(p), planner_color(p), {}, k.success.at(p), {}};
      auto it = in.paper.success.find(p);
      for (size_t i = 0; i < cols.size(); ++i) {
        c.x.push_back(static_cast<double>(i));
        if (it != in.paper.success.end()) {
          c.paper.push_back(Cell{it->second[i].value, in.paper.success_se.at(p)[i].value});
        }
        add_shard_links(in, cols[i].task + " " + p, files);
      }
      curves.push_back(std::move(c));
    }
    r.figure(viz::line_chart_svg(success_chart("Kitchen: success per task (I ingredients, D "
                                               "dishes)",
                                               "task", categories, curves)),
             fmt::format("Success rate on the six paper tasks (models trained on I=3, D=2 "
                         "teleport demonstrations; evaluation plans motions), every planner: "
                         "ours mean ± se over {} seeds x {} trials (dots, joined), the paper's "
                         "value ± its se as a hollow diamond of the same colour (\"<0.1\" drawn "
                         "at 0.1). {}",
                         s.seeds, s.trials, cmd),
             files);
  }
  {
    // The RPN sweep: success against D, one line per I; the paper's RPN on its six tasks.
    static const char* kIColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c",
                                     "#d62728", "#9467bd", "#8c564b"};
    std::vector<SuccessCurve> curves;
    std::vector<viz::Link> files = {{"paper.json", ""}};
    const auto prs = in.paper.success.find("rpn");
    for (size_t i = 0; i < k.sweep.size(); ++i) {
      SuccessCurve c{fmt::format("I={}", i + 1), kIColors[i % 6], {}, k.sweep[i], {}};
      for (size_t d = 0; d < k.sweep[i].size(); ++d) {
        c.x.push_back(static_cast<double>(d + 1));
        std::optional<Cell> paper;
        for (size_t col = 0; col < cols.size(); ++col) {
          if (cols[col].ingredients == static_cast<int>(i + 1) &&
              cols[col].dishes == static_cast<int>(d + 1) && prs != in.paper.success.end()) {
            paper = Cell{prs->second[col].value, in.paper.success_se.at("rpn")[col].value};
          }
        }
        c.paper.push_back(paper);
        add_shard_links(in, k.sweep_tasks[i][d] + " rpn", files);
      }
      curves.push_back(std::move(c));
    }
    r.figure(viz::line_chart_svg(success_chart("Kitchen RPN: success against D, one line per I",
                                               "dishes D", {}, curves)),
             fmt::format("The RPN's success on every kitchen-iI-dD (I ingredients, D dishes): "
                         "mean ± se, the six paper tasks over {} seeds x {} trials, the others "
                         "over {} x {}; hollow diamonds: the paper's RPN on its six tasks. {}",
                         s.seeds, s.trials, in.scale.sweep.seeds, in.scale.sweep.trials, cmd),
             files);
  }
  r.end_row();
  r.table(t.success);
  r.table(t.sweep);
  r.heading("I=6, D=3: how episodes end");
  {
    std::vector<viz::Link> files;
    for (const auto& p : k.rows) add_shard_links(in, std::string(kBreakdownTask) + " " + p, files);
    r.figure(
        viz::stacked_bar_chart_svg(breakdown_chart("Kitchen I=6, D=3: outcome of every "
                                                   "episode",
                                                   breakdown_columns(), k.rows, k.breakdown, {})),
        fmt::format("Share of kitchen-i6-d3 episodes per outcome, per planner (mean over "
                    "the seeds; the tooltip gives ± se; the paper reports no kitchen "
                    "breakdown). Success, then the failure kinds: {} {}",
                    outcome_legend(), cmd),
        files);
  }
  r.table(t.breakdown);
  episode_section(
      r, in.episodes,
      "Episode viewers (the 320x240 frames and, beside each planner call, its regression "
      "trace, subgoal, the controller's outcome and the 18 object crops the call saw) for one "
      "success and one episode of each failure kind that occurred, replayed from the "
      "evaluation (same seed and trial; a replay ending otherwise than the evaluation "
      "recorded says so).");
  training_figures(r, in.metrics, in.models, {"kitchen"}, learned_planners(), cmd);
  std::vector<std::string> evals;
  for (const auto& [key, e] : in.evals) {
    for (const auto& p : e.value("evals", json::array())) evals.push_back(p.get<std::string>());
  }
  report_tail(r, notes, in.stages, source_links(evals, in.models, in.episodes), j["provenance"]);
  return r.html();
}

}  // namespace

Result<Tables> build_kitchen_tables(const KitchenTableInputs& in) {
  auto k = kitchen_cells(in);
  if (!k.ok()) return k.error();
  const auto notes = kitchen_notes(in);
  Tables t;
  t.table = kitchen_json(in, *k, notes);
  const KitchenTablesText text{kitchen_success_table(in, *k), kitchen_breakdown_table(*k),
                               sweep_table(*k)};
  t.markdown = kitchen_markdown(in, t.table, text, notes);
  t.html = kitchen_html(in, *k, t.table, text, notes);
  return t;
}

}  // namespace rpn::reproduce
