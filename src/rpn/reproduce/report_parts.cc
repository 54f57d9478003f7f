#include "rpn/reproduce/report_parts.h"

#include <fmt/format.h>

namespace rpn::reproduce {

using nlohmann::json;

namespace {
const char* kRunColors[] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd"};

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

void bar_chart_row(viz::HtmlReport& r, const std::vector<std::string>& groups,
                   const std::string& y_label, const std::vector<BarRow>& rows) {
  r.begin_row();
  for (const auto& row : rows) {
    viz::BarChart chart;
    chart.title = row.title;
    chart.y_label = y_label;
    chart.groups = groups;
    viz::BarSeries o{"ours (± se)", kOursColor, {}, {}};
    for (const auto& c : row.ours) {
      o.values.push_back(c.mean);
      o.errors.push_back(c.se);
    }
    chart.series.push_back(o);
    if (row.paper) chart.series.push_back({"paper", kPaperColor, *row.paper, {}});
    r.bar_chart(chart);
  }
  r.end_row();
}

void training_curves(viz::HtmlReport& r, const std::map<std::string, std::vector<json>>& metrics,
                     const std::vector<std::string>& groups,
                     const std::vector<std::string>& planners) {
  r.begin_row();
  for (const std::string& group : groups) {
    viz::LineChart chart;
    chart.title = fmt::format("{} models: loss per epoch", group);
    chart.x_label = "epoch";
    chart.y_label = "loss";
    size_t color = 0;
    for (const auto& p : planners) {
      auto it = metrics.find(group + "-" + p);
      if (it == metrics.end()) continue;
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
}

void report_tail(viz::HtmlReport& r, const std::vector<std::string>& notes,
                 const std::vector<StageResult>& stages, const json& provenance) {
  r.heading("Notes");
  for (const auto& n : notes) r.paragraph(n);
  r.heading("Stages");
  viz::HtmlTable st{"", {"stage", "reused", "seconds"}, {}};
  for (const auto& s : stages) {
    st.rows.push_back({s.name, s.reused ? "yes" : "no", fmt::format("{:.1f}", s.seconds)});
  }
  r.table(st);
  r.heading("Provenance");
  r.preformatted(provenance.dump(2));
}

}  // namespace rpn::reproduce
