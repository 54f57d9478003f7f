#pragma once
// The pieces the grid and kitchen tables share (tables.h, kitchen_tables.h): percent cells from
// eval results, Markdown tables from the report's HTML tables (one row list feeds both), the
// error breakdown, provenance and stage summaries, bar charts of ours beside the paper's, and
// training curves.

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/reproduce/stage_cache.h"
#include "rpn/viz/report.h"

namespace rpn::reproduce {

inline constexpr const char* kOursColor = "#1f77b4";
inline constexpr const char* kPaperColor = "#ff7f0e";

// The learned rows in the paper's order: e2e, rp-only, ss-only, rpn.
const std::vector<std::string>& learned_planners();
// "RPN", "SS-only", "RP-only", "E2E", "Oracle".
std::string planner_title(const std::string& planner);

struct Cell {
  double mean = 0, se = 0;  // %
};

// A {"mean", "se"} fraction of an eval results JSON as percent; the error names `where`.
Result<Cell> percent_of(const nlohmann::json& mean_se, const std::string& where);
// "98.5 ± 0.1".
std::string pm(const Cell& c);
// "| a | b |" lines: the header, "|---|---:|...", then every row.
std::string markdown_table(const viz::HtmlTable& table);
// "all_sat" -> "All Sat" (the paper's category names).
std::string breakdown_title(const std::string& key);
// The outcome rates of one eval results JSON in `columns` order ("success", "all_sat", ...).
Result<std::vector<Cell>> breakdown_cells(const nlohmann::json& eval,
                                          const std::vector<std::string>& columns,
                                          const std::string& where);

// table.json's closing fields: notes, provenance (+ data and model summaries) and stages.
void add_json_tail(nlohmann::json& table, const std::vector<std::string>& notes,
                   const nlohmann::json& provenance,
                   const std::map<std::string, nlohmann::json>& data,
                   const std::map<std::string, nlohmann::json>& models,
                   const std::vector<StageResult>& stages);
// {"planner", "Success", "All Sat", ...}: the header of a breakdown table over `columns`.
std::vector<std::string> breakdown_header(const std::vector<std::string>& columns);
// table.json's provenance.data / provenance.models / stages from the stage infos.
nlohmann::json data_summary(const std::map<std::string, nlohmann::json>& data);
nlohmann::json model_summary(const std::map<std::string, nlohmann::json>& models);
nlohmann::json stages_json(const std::vector<StageResult>& stages);

// table.md's "## Notes" and "## Provenance" sections; `provenance` holds "data" and "models".
std::string markdown_notes_and_provenance(const std::vector<std::string>& notes,
                                          const nlohmann::json& provenance);

// One bar chart per row, side by side: ours (± se) and, when known, the paper's per group.
struct BarRow {
  std::string title;  // "RPN: success (%)"
  std::vector<Cell> ours;
  std::optional<std::vector<std::optional<double>>> paper;
};
void bar_chart_row(viz::HtmlReport& report, const std::vector<std::string>& groups,
                   const std::string& y_label, const std::vector<BarRow>& rows);

// One loss-per-epoch chart per model group ("doorkey" -> metrics "doorkey-<planner>"), train
// solid and validation dashed, side by side.
void training_curves(viz::HtmlReport& report,
                     const std::map<std::string, std::vector<nlohmann::json>>& metrics,
                     const std::vector<std::string>& groups,
                     const std::vector<std::string>& planners);

// The report's closing sections: notes, the stage list, the provenance.
void report_tail(viz::HtmlReport& report, const std::vector<std::string>& notes,
                 const std::vector<StageResult>& stages, const nlohmann::json& provenance);

}  // namespace rpn::reproduce
