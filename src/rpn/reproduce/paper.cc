#include "rpn/reproduce/paper.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "rpn/base/files.h"

#ifndef RPN_SOURCE_DIR
#define RPN_SOURCE_DIR "."
#endif

namespace rpn::reproduce {

namespace {

Result<std::vector<std::string>> string_list(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_array() || j[key].empty()) {
    return Error{fmt::format("'{}' is missing or not a non-empty list", key)};
  }
  std::vector<std::string> out;
  for (const auto& v : j[key]) {
    if (!v.is_string()) return Error{fmt::format("'{}' holds a non-string", key)};
    out.push_back(v.get<std::string>());
  }
  return out;
}

Result<std::optional<double>> percent(const nlohmann::json& v, bool allow_null,
                                      const std::string& where) {
  if (v.is_null() && allow_null) return std::optional<double>{};
  if (!v.is_number()) return Error{fmt::format("{}: expected a number", where)};
  const double d = v.get<double>();
  if (!(d >= 0.0 && d <= 100.0)) return Error{fmt::format("{}: {} is outside [0, 100]", where, d)};
  return std::optional<double>{d};
}

Result<PaperGrid> parse(const nlohmann::json& j) {
  if (!j.is_object()) return Error{"not a JSON object"};
  PaperGrid g;
  if (j.contains("source") && j["source"].is_string()) g.source = j["source"].get<std::string>();
  auto cols = string_list(j, "columns");
  if (!cols.ok()) return cols.error();
  g.columns = *cols;
  auto bcols = string_list(j, "breakdown_columns");
  if (!bcols.ok()) return bcols.error();
  g.breakdown_columns = *bcols;
  for (const char* table : {"success", "doorkey_d6_breakdown"}) {
    if (!j.contains(table) || !j[table].is_object() || j[table].empty()) {
      return Error{fmt::format("'{}' is missing or not a non-empty object", table)};
    }
    const bool breakdown = std::string(table) != "success";
    const size_t width = breakdown ? g.breakdown_columns.size() : g.columns.size();
    for (const auto& [planner, row] : j[table].items()) {
      if (!row.is_array() || row.size() != width) {
        return Error{fmt::format("'{}.{}' must be a list of {} values", table, planner, width)};
      }
      std::vector<std::optional<double>> values;
      for (size_t c = 0; c < row.size(); ++c) {
        auto v = percent(row[c], breakdown, fmt::format("'{}.{}'[{}]", table, planner, c));
        if (!v.ok()) return v.error();
        values.push_back(*v);
      }
      if (breakdown) {
        g.doorkey_d6_breakdown[planner] = values;
      } else {
        auto& out = g.success[planner];
        for (const auto& v : values) out.push_back(*v);
      }
    }
  }
  return g;
}

}  // namespace

Result<PaperGrid> load_paper_grid(const std::filesystem::path& path) {
  auto text = read_file(path);
  if (!text.ok())
    return Error{fmt::format("paper numbers '{}': {}", path.string(), text.error().message)};
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    return Error{fmt::format("paper numbers '{}': not JSON ({})", path.string(), e.what())};
  }
  auto g = parse(j);
  if (!g.ok())
    return Error{fmt::format("paper numbers '{}': {}", path.string(), g.error().message)};
  return g;
}

std::filesystem::path default_paper_grid_path() {
  return std::filesystem::path(RPN_SOURCE_DIR) / "configs" / "paper" / "grid.json";
}

}  // namespace rpn::reproduce
