#pragma once
// The paper's grid numbers (configs/paper/grid.json; grid.md 10): the success table per planner
// and column, and the DoorKey D=6 error breakdown. Loaded from the file, never compiled in.

#include <filesystem>
#include <map>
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

}  // namespace rpn::reproduce
