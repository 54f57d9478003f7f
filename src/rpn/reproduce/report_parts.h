#pragma once
// The pieces the grid and kitchen tables share (tables.h, kitchen_tables.h): percent cells from
// eval results, Markdown tables from the report's HTML tables (one row list feeds both), the
// error breakdown, provenance and stage summaries, and the figures (success against difficulty,
// the breakdown as stacked bars, training curves) with their captions and data links.

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/reproduce/stage_cache.h"
#include "rpn/viz/report.h"

namespace rpn::reproduce {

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

// The colour of a planner in every figure ("rpn" blue, ...; "oracle" grey).
std::string planner_color(const std::string& planner);

// One curve of success against a difficulty axis: ours (mean ± se) joined by a line, and where
// known the paper's value (± its se, 0 when it gives none) as a hollow diamond in the same colour.
struct SuccessCurve {
  std::string name;  // "RPN", "I=3"
  std::string color;
  std::vector<double> x;                   // category index, or D
  std::vector<Cell> ours;                  // one per x
  std::vector<std::optional<Cell>> paper;  // empty or one per x
};
// All curves in one chart (0..100 %), offset sideways so that error bars at one x stay apart;
// `categories` empty: a numeric x axis.
viz::LineChart success_chart(const std::string& title, const std::string& x_label,
                             const std::vector<std::string>& categories,
                             const std::vector<SuccessCurve>& curves);

// What the failure categories mean, for captions: "All Sat (serialization found no block), ...".
std::string outcome_legend();
// The outcome breakdown (`columns`, "success" first, as breakdown_cells) as one stacked bar per
// planner, the paper's beside ours (faded) when `paper` holds it.
viz::StackedBarChart breakdown_chart(
    const std::string& title, const std::vector<std::string>& columns,
    const std::vector<std::string>& planners, const std::map<std::string, std::vector<Cell>>& ours,
    const std::map<std::string, std::vector<std::optional<double>>>& paper);

// "Training curves": the figures of each model group ("doorkey" -> runs "doorkey-<planner>"): the
// loss per epoch on a log axis (training solid, validation dashed, the chosen epoch ringed) and the
// per-head validation accuracies of each planner, each captioned with `command`.
void training_figures(viz::HtmlReport& report,
                      const std::map<std::string, std::vector<nlohmann::json>>& metrics,
                      const std::map<std::string, nlohmann::json>& models,
                      const std::vector<std::string>& groups,
                      const std::vector<std::string>& planners, const std::string& command);

// "Made by `command`." for figure captions.
std::string made_by(const nlohmann::json& provenance);

// The report's opening line: the command, revision and time.
void report_head(viz::HtmlReport& report, const nlohmann::json& provenance);

// "Example episodes": `what` (what a viewer shows), then per episode set (run_episode_stage's
// indexes) a list of links to its viewer pages. Nothing when `episodes` is empty.
void episode_section(viz::HtmlReport& report, const nlohmann::json& episodes,
                     const std::string& what);

// Every file a report is built from, relative to it: table.json, paper.json, `evals`, each
// model's metrics.jsonl and each episode set's index.
std::vector<viz::Link> source_links(const std::vector<std::string>& evals,
                                    const std::map<std::string, nlohmann::json>& models,
                                    const nlohmann::json& episodes);

// The report's closing sections: notes, the stage list, links to every file the page was built
// from (`sources`, relative to the report), the provenance.
void report_tail(viz::HtmlReport& report, const std::vector<std::string>& notes,
                 const std::vector<StageResult>& stages, const std::vector<viz::Link>& sources,
                 const nlohmann::json& provenance);

}  // namespace rpn::reproduce
