#pragma once
// The paper's numbers, loaded from files, never compiled in: the grid table
// (configs/paper/grid.json: success per planner and column, the DoorKey D=6 error breakdown) and
// the kitchen table (configs/paper/kitchen.json: success ± s.e. and subgoal completion per planner
// and task).

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rpn/base/result.h"

namespace rpn::reproduce {

struct PaperGrid {
  std::string source;                                  // citation text
  std::vector<std::string> columns;                    // "doorkey-d2", ...
  std::map<std::string, std::vector<double>> success;  // planner -> % per column
  std::vector<std::string> breakdown_columns;          // "success", "all_sat", ...
  // planner -> % per breakdown column; nullopt = "/" (the model cannot raise it).
  std::map<std::string, std::vector<std::optional<double>>> doorkey_d6_breakdown;
};

// Errors (one line): unreadable file, not JSON, a missing key, a row whose length differs from
// its columns, a value outside [0, 100].
Result<PaperGrid> load_paper_grid(const std::filesystem::path& path);

// configs/paper/grid.json in the source tree this binary was built from.
std::filesystem::path default_paper_grid_path();

// A number as the paper prints it: a value, or a bound "<0.1" (below = true, value = 0.1). In the
// file a number, or a string "<x".
struct PaperNumber {
  double value = 0.0;              // %
  bool below = false;              // "< value"
  std::string text() const;        // "98.5", "<0.1" (one decimal, as printed)
  nlohmann::json to_json() const;  // a number, or the string "<0.1"
};

struct PaperKitchen {
  std::string source;                // citation text
  int trials = 0;                    // trials per task the paper states
  int seeds = 0;                     // evaluation seeds its s.e. is over
  std::vector<std::string> columns;  // "kitchen-i3-d2", ...
  // planner -> per column: success %, its s.e., subgoal completion %.
  std::map<std::string, std::vector<PaperNumber>> success, success_se, completion;
};

// Errors (one line) as load_paper_grid, and a planner missing from one of the three tables.
Result<PaperKitchen> load_paper_kitchen(const std::filesystem::path& path);

// configs/paper/kitchen.json in the source tree this binary was built from.
std::filesystem::path default_paper_kitchen_path();

}  // namespace rpn::reproduce
