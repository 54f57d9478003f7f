#pragma once
// The grid table of `rpn reproduce grid`: our evaluation results beside the paper's numbers, as
// table.json, table.md and a self-contained report.html (layout: docs/data-format.md
// "Reproduction results"). Pure functions of their inputs, so they are rebuilt on every run.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/reproduce/grid_reproduce.h"
#include "rpn/reproduce/paper.h"
#include "rpn/reproduce/report_parts.h"

namespace rpn::reproduce {

// A column of the paper's grid table and the task that measures it.
struct GridColumn {
  std::string key;     // the paper file's column name, "doorkey-d6"
  std::string task;    // the registered task
  std::string domain;  // whose models it evaluates: "doorkey" / "roomgoal"
  std::string title;   // "DoorKey D=6"
  std::string axis;    // its label on the success figure's x axis: "6", "k-d (train)"
  int doors = 0;       // DoorKey: D, the figure's x; RoomGoal: 0 (a categorical axis)
};
// doorkey-d2, -d4, -d6, roomgoal-kd, -dg, -kdg (docs/decisions.md R-17).
const std::vector<GridColumn>& grid_columns();

struct TableInputs {
  ReproduceScale scale;
  PaperGrid paper;
  // "<column key> <planner>" -> the eval results JSON (eval::report_to_json) plus "path" and
  // "sha256"; planners are learned_planners() and "oracle".
  std::map<std::string, nlohmann::json> evals;
  std::map<std::string, nlohmann::json> data;    // "doorkey-train" -> stage info (path, sha256)
  std::map<std::string, nlohmann::json> models;  // "doorkey-rpn" -> stage info (path, sha256)
  std::map<std::string, std::vector<nlohmann::json>> metrics;  // "doorkey-rpn" -> metrics.jsonl
  std::vector<StageResult> stages;
  nlohmann::json provenance;                          // provenance_json + "seeds"
  nlohmann::json episodes = nlohmann::json::array();  // example episode sets (episodes.h)
};

struct Tables {
  nlohmann::json table;  // table.json
  std::string markdown;  // table.md
  std::string html;      // report.html
};

// Ours beside the paper's: |ours - paper| > se + 0.05 (the paper rounds to 0.1) is a departure,
// marked in the markdown and listed in the JSON.
bool departs(double ours, double se, double paper);
// The same rule against a paper number with its own standard error and possibly a bound
// ("<0.1": the interval [0, 0.1)): a departure when ours is farther than se + paper_se + 0.05
// from the paper's interval.
bool departs(double ours, double se, const PaperNumber& paper, double paper_se);

// Errors: an eval file missing for a column and planner, or without the expected fields.
Result<Tables> build_tables(const TableInputs& in);

}  // namespace rpn::reproduce
