#include "rpn/reproduce/report_parts.h"

#include <fmt/format.h>

namespace rpn::reproduce {

using nlohmann::json;

namespace {

std::string md_row(const std::vector<std::string>& cells) {
  std::string out = "|";
  for (const auto& c : cells) out += " " + c + " |";
  return out + "\n";
}
}  // namespace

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

Result<Cell> percent_of(const json& ms, const std::string& where) {
  if (!ms.is_object() || !ms.contains("mean") || !ms["mean"].is_number() || !ms.contains("se") ||
      !ms["se"].is_number()) {
    return Error{fmt::format("{}: no mean/se", where)};
  }
  return Cell{100.0 * ms["mean"].get<double>(), 100.0 * ms["se"].get<double>()};
}

std::string pm(const Cell& c) { return fmt::format("{:.1f} ± {:.1f}", c.mean, c.se); }

std::string markdown_table(const viz::HtmlTable& table) {
  std::string md = md_row(table.header);
  md += "|---|";
  for (size_t c = 1; c < table.header.size(); ++c) md += "---:|";
  md += "\n";
  for (const auto& r : table.rows) md += md_row(r);
  return md;
}

std::string breakdown_title(const std::string& key) {
  static const std::map<std::string, std::string> names = {
      {"success", "Success"},   {"all_sat", "All Sat"},       {"no_prec", "No Prec"},
      {"max_iter", "Max Iter"}, {"controller", "Controller"}, {"bad_goal", "Bad Goal"},
      {"max_step", "Max Step"}};
  auto it = names.find(key);
  return it == names.end() ? key : it->second;
}

Result<std::vector<Cell>> breakdown_cells(const json& e, const std::vector<std::string>& columns,
                                          const std::string& where) {
  std::vector<Cell> out;
  for (const auto& b : columns) {
    auto cell = b == "success" ? percent_of(e.value("success_rate", json()), where)
                               : percent_of(e.value("errors", json::object()).value(b, json()),
                                            where + " " + b);
    if (!cell.ok()) return cell.error();
    out.push_back(*cell);
  }
  return out;
}

json data_summary(const std::map<std::string, json>& in) {
  json data = json::object();
  for (const auto& [k, v] : in) {
    data[k] = {{"path", v.value("path", "")},  {"sha256", v.value("sha256", "")},
               {"task", v.value("task", "")},  {"seed", v.value("seed", 0)},
               {"demos", v.value("demos", 0)}, {"rejected", v.value("rejected", 0)}};
    if (v.contains("mix")) data[k]["mix"] = v["mix"];
  }
  return data;
}

json model_summary(const std::map<std::string, json>& in) {
  json models = json::object();
  for (const auto& [k, v] : in) {
    models[k] = {{"path", v.value("path", "")},
                 {"sha256", v.value("sha256", "")},
                 {"epochs", v.value("epochs_done", 0)},
                 {"best_epoch", v.value("best_epoch", 0)},
                 {"best_val_loss", v.value("best_val_loss", 0.0)}};
  }
  return models;
}

json stages_json(const std::vector<StageResult>& in) {
  json stages = json::array();
  for (const auto& s : in) {
    stages.push_back({{"name", s.name}, {"reused", s.reused}, {"seconds", s.seconds}});
  }
  return stages;
}

void add_json_tail(json& j, const std::vector<std::string>& notes, const json& provenance,
                   const std::map<std::string, json>& data,
                   const std::map<std::string, json>& models,
                   const std::vector<StageResult>& stages) {
  j["notes"] = notes;
  j["provenance"] = provenance;
  j["provenance"]["data"] = data_summary(data);
  j["provenance"]["models"] = model_summary(models);
  j["stages"] = stages_json(stages);
}

std::vector<std::string> breakdown_header(const std::vector<std::string>& columns) {
  std::vector<std::string> header = {"planner"};
  for (const auto& b : columns) header.push_back(breakdown_title(b));
  return header;
}

std::string markdown_notes_and_provenance(const std::vector<std::string>& notes,
                                          const json& provenance) {
  std::string md = "\n## Notes\n\n";
  for (const auto& n : notes) md += "- " + n + "\n";
  md += "\n## Provenance\n\n";
  md += fmt::format("- revision `{}`, host `{}`, {}\n", provenance.value("git_revision", "unknown"),
                    provenance.value("host", ""), provenance.value("time_utc", ""));
  md += fmt::format("- seeds: {}\n", provenance.value("seeds", json::object()).dump());
  const json data = provenance.value("data", json::object());
  const json models = provenance.value("models", json::object());
  for (const auto& [k, v] : data.items()) {
    md += fmt::format("- data `{}`: sha256 `{}`\n", v["path"].get<std::string>(),
                      v["sha256"].get<std::string>());
  }
  for (const auto& [k, v] : models.items()) {
    md += fmt::format("- model `{}` (best epoch {} of {}): sha256 `{}`\n",
                      v["path"].get<std::string>(), v["best_epoch"].get<int>(),
                      v["epochs"].get<int>(), v["sha256"].get<std::string>());
  }
  return md;
}

namespace {
// The colour `table` gives `key`, else `fallback`.
std::string color_in(const std::map<std::string, std::string>& table, const std::string& key,
                     const char* fallback) {
  auto it = table.find(key);
  return it == table.end() ? fallback : it->second;
}
}  // namespace

std::string planner_color(const std::string& planner) {
  static const std::map<std::string, std::string> colors = {
      {"rpn", "#1f77b4"}, {"ss-only", "#2ca02c"}, {"rp-only", "#d62728"}, {"e2e", "#9467bd"}};
  return color_in(colors, planner, "#7f7f7f");  // the oracle, anything else: grey
}

viz::LineChart success_chart(const std::string& title, const std::string& x_label,
                             const std::vector<std::string>& categories,
                             const std::vector<SuccessCurve>& curves) {
  viz::LineChart chart;
  chart.title = title;
  chart.x_label = x_label;
  chart.y_label = "success (%)";
  chart.x_categories = categories;
  chart.y_min = 0.0;
  chart.y_max = 100.0;
  chart.dodge = 7.0;
  chart.x_integer = true;  // D, or category indices
  chart.plot_width = 470;
  chart.plot_height = 240;
  bool any_paper = false;
  for (size_t k = 0; k < curves.size(); ++k) {
    const SuccessCurve& c = curves[k];
    viz::LineSeries ours{c.name, c.color, {}, {}};
    ours.slot = static_cast<int>(k);
    ours.marker_size = 3.0;
    viz::LineSeries paper{c.name + " (paper)", c.color, {}, {}};
    paper.line = false;
    paper.marker = viz::Marker::kDiamond;
    paper.marker_size = 4.5;
    paper.in_legend = false;
    paper.slot = static_cast<int>(k);
    for (size_t i = 0; i < c.x.size() && i < c.ours.size(); ++i) {
      ours.points.emplace_back(c.x[i], c.ours[i].mean);
      ours.errors.push_back(c.ours[i].se);
      if (i < c.paper.size() && c.paper[i]) {
        paper.points.emplace_back(c.x[i], c.paper[i]->mean);
        paper.errors.push_back(c.paper[i]->se);
      }
    }
    any_paper |= !paper.points.empty();
    chart.series.push_back(std::move(ours));
    if (!paper.points.empty()) chart.series.push_back(std::move(paper));
  }
  chart.extra_legend.push_back({"ours (± se)", "#444", viz::Marker::kCircle, true, false});
  if (any_paper) chart.extra_legend.push_back({"paper", "#444", viz::Marker::kDiamond});
  return chart;
}

namespace {
// Outcome colours: success green, then the failure categories (breakdown_title order).
std::string outcome_color(const std::string& key) {
  static const std::map<std::string, std::string> colors = {
      {"success", "#2ca02c"},  {"all_sat", "#8c564b"},    {"no_prec", "#d62728"},
      {"max_iter", "#ff7f0e"}, {"controller", "#9467bd"}, {"bad_goal", "#e377c2"},
      {"max_step", "#7f7f7f"}};
  return color_in(colors, key, "#bcbd22");
}
}  // namespace

std::string outcome_legend() {
  return "All Sat (the serialization found no block to plan for), No Prec (an empty predicted "
         "precondition), Max Iter (M regression rounds without a reachable subgoal), Controller "
         "(the controller found no path or placement), Bad Goal (the controller does not accept "
         "the subgoal's form), Max Step (the planner-call limit ran out).";
}

viz::StackedBarChart breakdown_chart(
    const std::string& title, const std::vector<std::string>& columns,
    const std::vector<std::string>& planners, const std::map<std::string, std::vector<Cell>>& ours,
    const std::map<std::string, std::vector<std::optional<double>>>& paper) {
  viz::StackedBarChart chart;
  chart.title = title;
  chart.y_label = "% of episodes";
  for (const auto& c : columns) {
    chart.segments.push_back(breakdown_title(c));
    chart.colors.push_back(outcome_color(c));
  }
  for (const auto& p : planners) {
    auto it = ours.find(p);
    if (it == ours.end()) continue;
    const bool has_paper = paper.count(p) > 0;
    viz::StackedBar bar{planner_title(p), has_paper ? "ours" : "", {}, {}, false};
    for (const auto& c : it->second) {
      bar.values.push_back(c.mean);
      bar.errors.push_back(c.se);
    }
    chart.bars.push_back(std::move(bar));
    if (has_paper) chart.bars.push_back({planner_title(p), "paper", paper.at(p), {}, true});
  }
  return chart;
}

namespace {

// Per-head colours, fixed so a head looks the same in every planner's chart.
std::string head_color(const std::string& head) {
  static const std::map<std::string, std::string> colors = {
      {"satisfied", "#1f77b4"},  {"reachable", "#ff7f0e"},     {"dependency", "#2ca02c"},
      {"preimage", "#d62728"},   {"preimage_null", "#9467bd"}, {"focus", "#8c564b"},
      {"focus_null", "#e377c2"}, {"subgoal", "#17becf"},       {"subgoal_null", "#bcbd22"}};
  return color_in(colors, head, "#7f7f7f");
}

std::optional<double> number_at(const json& obj, const std::string& key) {
  if (obj.is_object() && obj.contains(key) && obj[key].is_number()) return obj[key].get<double>();
  return std::nullopt;
}

}  // namespace

std::string made_by(const json& provenance) {
  return fmt::format("Made by `{}`.", provenance.value("command", "rpn reproduce"));
}

void training_figures(viz::HtmlReport& r, const std::map<std::string, std::vector<json>>& metrics,
                      const std::map<std::string, json>& models,
                      const std::vector<std::string>& groups,
                      const std::vector<std::string>& planners, const std::string& command) {
  r.heading("Training curves");
  for (const std::string& group : groups) {
    r.heading(fmt::format("{} models", group), 3);
    r.begin_row();
    // The loss: train solid, validation dashed, the chosen epoch ringed on the validation curve.
    viz::LineChart loss;
    loss.title = fmt::format("{} models: loss per epoch (log scale)", group);
    loss.x_label = "epoch";
    loss.y_label = "loss (sum of head means)";
    loss.log_y = true;
    loss.x_integer = true;
    loss.plot_width = 420;
    loss.plot_height = 220;
    std::vector<viz::Link> files;
    std::vector<std::string> chosen;
    for (const auto& p : planners) {
      const std::string key = group + "-" + p;
      auto it = metrics.find(key);
      if (it == metrics.end()) continue;
      const std::string name = planner_title(p);
      const std::string color = planner_color(p);
      viz::LineSeries tr{name, color, {}, {}};
      tr.marker_size = 2.0;
      viz::LineSeries va{name + " validation", color, {}, {}};
      va.dashed = true;
      va.in_legend = false;
      va.marker_size = 2.0;
      viz::LineSeries best{name + " chosen epoch", color, {}, {}};
      best.line = false;
      best.marker = viz::Marker::kRing;
      best.marker_size = 6.0;
      best.in_legend = false;
      const json model = models.count(key) ? models.at(key) : json::object();
      const int best_epoch = model.value("best_epoch", 0);
      for (const auto& line : it->second) {
        const double epoch = line.value("epoch", 0);
        if (auto v = number_at(line.value("train", json::object()), "loss"))
          tr.points.emplace_back(epoch, *v);
        if (auto v = number_at(line.value("val", json::object()), "loss")) {
          va.points.emplace_back(epoch, *v);
          if (static_cast<int>(epoch) == best_epoch) best.points.emplace_back(epoch, *v);
        }
      }
      if (!best.points.empty()) {
        chosen.push_back(
            fmt::format("{} {} (val loss {:.4g})", name, best_epoch, best.points.front().second));
      }
      loss.series.push_back(std::move(tr));
      loss.series.push_back(std::move(va));
      loss.series.push_back(std::move(best));
      if (model.contains("metrics")) files.push_back({model["metrics"].get<std::string>(), ""});
    }
    loss.extra_legend.push_back({"validation", "#444", viz::Marker::kNone, true, true});
    loss.extra_legend.push_back({"chosen epoch", "#444", viz::Marker::kRing});
    std::string chosen_text;
    for (size_t i = 0; i < chosen.size(); ++i) chosen_text += (i ? ", " : "") + chosen[i];
    r.figure(viz::line_chart_svg(loss),
             fmt::format("Training (solid) and held-out validation (dashed) loss per epoch of "
                         "the {} models, from each run's metrics.jsonl; the ring marks the "
                         "epoch kept as best.pt, the lowest validation loss: {}. The loss sums "
                         "the means of a model's heads, so models with other heads differ in "
                         "scale. {}",
                         group, chosen_text.empty() ? "none" : chosen_text, command),
             files);
    // Per-head validation accuracy, one chart per planner.
    for (const auto& p : planners) {
      const std::string key = group + "-" + p;
      auto it = metrics.find(key);
      if (it == metrics.end()) continue;
      std::map<std::string, viz::LineSeries> heads;
      for (const auto& line : it->second) {
        const json val = line.value("val", json::object());
        if (!val.is_object()) continue;
        for (const auto& [k, v] : val.items()) {
          if (k.rfind("acc/", 0) != 0 || !v.is_number()) continue;
          const std::string head = k.substr(4);
          auto [h, fresh] =
              heads.try_emplace(head, viz::LineSeries{head, head_color(head), {}, {}});
          h->second.marker_size = 2.0;
          h->second.points.emplace_back(line.value("epoch", 0), 100.0 * v.get<double>());
        }
      }
      viz::LineChart acc;
      acc.title = fmt::format("{} {}: validation accuracy per head", group, planner_title(p));
      acc.x_label = "epoch";
      acc.y_label = "accuracy (%)";
      acc.y_min = 0.0;
      acc.y_max = 100.0;
      acc.x_integer = true;
      acc.plot_width = 300;
      acc.plot_height = 150;
      for (auto& [head, s] : heads) acc.series.push_back(std::move(s));
      const json model = models.count(key) ? models.at(key) : json::object();
      std::vector<viz::Link> file;
      if (model.contains("metrics")) file.push_back({model["metrics"].get<std::string>(), ""});
      r.figure(viz::line_chart_svg(acc),
               fmt::format("Validation accuracy of each output head of {} {} per epoch "
                           "(metrics.jsonl val acc/<head>; *_null = predicting \"none\"); chosen "
                           "epoch {}. {}",
                           group, planner_title(p), model.value("best_epoch", 0), command),
               file);
    }
    r.end_row();
  }
}

void report_head(viz::HtmlReport& r, const json& provenance) {
  r.paragraph(fmt::format(
      "{} — revision {}, {}. A rerun of the command reuses every finished stage and rebuilds "
      "this page.",
      provenance.value("command", ""), provenance.value("git_revision", "unknown"),
      provenance.value("time_utc", "")));
}

void episode_section(viz::HtmlReport& r, const json& episodes, const std::string& what) {
  if (!episodes.is_array() || episodes.empty()) return;
  r.heading("Example episodes");
  r.paragraph(what);
  for (const auto& set : episodes) {
    r.heading(fmt::format("{} {}", set.value("task", ""), planner_title(set.value("planner", ""))),
              3);
    std::vector<std::pair<viz::Link, std::string>> items;
    for (const auto& e : set.value("episodes", json::array())) {
      const std::string outcome = e.value("outcome", "");
      const std::string detail = e.value("detail", "");
      std::string note = breakdown_title(outcome) + (detail.empty() ? "" : " (" + detail + ")") +
                         fmt::format(": {} planner calls, {} primitive actions",
                                     e.value("planner_calls", 0), e.value("primitive_actions", 0));
      if (e.value("expected", outcome) != outcome) {
        note +=
            fmt::format(" — the evaluation recorded {}", breakdown_title(e.value("expected", "")));
      }
      items.push_back({{e.value("page", ""),
                        fmt::format("seed {} trial {}", e.value("seed", 0), e.value("trial", 0))},
                       note});
    }
    r.links(items);
    std::string evals;
    for (const auto& e : set.value("evals", json::array())) {
      evals += (evals.empty() ? "" : ", ") + e.get<std::string>();
    }
    r.paragraph(fmt::format(
        "The first success and the first listed failure of each kind in {}; the list is {}.", evals,
        set.value("path", "")));
  }
}

std::vector<viz::Link> source_links(const std::vector<std::string>& evals,
                                    const std::map<std::string, json>& models,
                                    const json& episodes) {
  std::vector<viz::Link> out = {{"table.json", ""}, {"paper.json", ""}};
  auto add = [&out](const std::string& path) {
    if (!path.empty()) out.push_back({path, ""});
  };
  for (const auto& e : evals) add(e);
  for (const auto& [key, m] : models) add(m.value("metrics", ""));
  for (const auto& set : episodes) add(set.value("path", ""));
  return out;
}

void report_tail(viz::HtmlReport& r, const std::vector<std::string>& notes,
                 const std::vector<StageResult>& stages, const std::vector<viz::Link>& sources,
                 const json& provenance) {
  r.heading("Notes");
  for (const auto& n : notes) r.paragraph(n);
  r.heading("Stages");
  viz::HtmlTable st{"", {"stage", "reused", "seconds"}, {}};
  for (const auto& s : stages) {
    st.rows.push_back({s.name, s.reused ? "yes" : "no", fmt::format("{:.1f}", s.seconds)});
  }
  r.table(st);
  r.heading("Files this page was built from");
  std::vector<std::pair<viz::Link, std::string>> items;
  for (const auto& l : sources) items.push_back({l, ""});
  r.links(items);
  r.heading("Provenance");
  r.preformatted(provenance.dump(2));
}

}  // namespace rpn::reproduce
