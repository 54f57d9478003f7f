#include "rpn/reproduce/paper.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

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

Result<PaperNumber> paper_number(const nlohmann::json& v, const std::string& where) {
  PaperNumber n;
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    double x = 0;
    size_t used = 0;
    try {
      if (s.size() < 2 || s[0] != '<') throw std::invalid_argument(s);
      x = std::stod(s.substr(1), &used);
    } catch (const std::exception&) {
      return Error{fmt::format("{}: '{}' is neither a number nor a bound like \"<0.1\"", where, s)};
    }
    if (used != s.size() - 1) {
      return Error{fmt::format("{}: '{}' is neither a number nor a bound like \"<0.1\"", where, s)};
    }
    n = {x, true};
  } else {
    auto p = percent(v, false, where);
    if (!p.ok()) return p.error();
    n = {**p, false};
  }
  if (!(n.value >= 0.0 && n.value <= 100.0)) {
    return Error{fmt::format("{}: {} is outside [0, 100]", where, n.value)};
  }
  return n;
}

Result<PaperKitchen> parse_kitchen(const nlohmann::json& j) {
  if (!j.is_object()) return Error{"not a JSON object"};
  PaperKitchen k;
  if (j.contains("source") && j["source"].is_string()) k.source = j["source"].get<std::string>();
  const std::pair<const char*, int*> counts[] = {{"trials_per_task", &k.trials},
                                                 {"seeds", &k.seeds}};
  for (const auto& [key, field] : counts) {
    if (!j.contains(key) || !j[key].is_number_integer() || j[key].get<int>() < 1) {
      return Error{fmt::format("'{}' is missing or not a positive integer", key)};
    }
    *field = j[key].get<int>();
  }
  auto cols = string_list(j, "columns");
  if (!cols.ok()) return cols.error();
  k.columns = *cols;
  using Table = std::map<std::string, std::vector<PaperNumber>>;
  const std::pair<const char*, Table*> tables[] = {
      {"success", &k.success}, {"success_se", &k.success_se}, {"completion", &k.completion}};
  for (const auto& [name, table] : tables) {
    if (!j.contains(name) || !j[name].is_object() || j[name].empty()) {
      return Error{fmt::format("'{}' is missing or not a non-empty object", name)};
    }
    for (const auto& [planner, row] : j[name].items()) {
      if (!row.is_array() || row.size() != k.columns.size()) {
        return Error{
            fmt::format("'{}.{}' must be a list of {} values", name, planner, k.columns.size())};
      }
      auto& out = (*table)[planner];
      for (size_t c = 0; c < row.size(); ++c) {
        auto n = paper_number(row[c], fmt::format("'{}.{}'[{}]", name, planner, c));
        if (!n.ok()) return n.error();
        out.push_back(*n);
      }
    }
  }
  for (const auto& [planner, row] : k.success) {
    for (const Table* t : {&k.success_se, &k.completion}) {
      if (!t->count(planner)) {
        return Error{
            fmt::format("planner '{}' has success numbers but not all three tables", planner)};
      }
    }
  }
  return k;
}

// The file as JSON, then `parse`; every error names the file.
template <typename T, typename Parse>
Result<T> load_paper(const std::filesystem::path& path, Parse parse_fn) {
  auto text = read_file(path);
  if (!text.ok())
    return Error{fmt::format("paper numbers '{}': {}", path.string(), text.error().message)};
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    return Error{fmt::format("paper numbers '{}': not JSON ({})", path.string(), e.what())};
  }
  Result<T> g = parse_fn(j);
  if (!g.ok())
    return Error{fmt::format("paper numbers '{}': {}", path.string(), g.error().message)};
  return g;
}

}  // namespace

std::string PaperNumber::text() const { return fmt::format("{}{:.1f}", below ? "<" : "", value); }

nlohmann::json PaperNumber::to_json() const {
  if (below) return nlohmann::json("<" + fmt::format("{:g}", value));
  return nlohmann::json(value);
}

Result<PaperGrid> load_paper_grid(const std::filesystem::path& path) {
  return load_paper<PaperGrid>(path, parse);
}

Result<PaperKitchen> load_paper_kitchen(const std::filesystem::path& path) {
  return load_paper<PaperKitchen>(path, parse_kitchen);
}

std::filesystem::path default_paper_kitchen_path() {
  return std::filesystem::path(RPN_SOURCE_DIR) / "configs" / "paper" / "kitchen.json";
}

std::filesystem::path default_paper_grid_path() {
  return std::filesystem::path(RPN_SOURCE_DIR) / "configs" / "paper" / "grid.json";
}

}  // namespace rpn::reproduce
