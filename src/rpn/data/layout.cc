// The self-description of a dataset file (layout.h): entity and predicate names and the
// `layout` attribute's JSON, keyed by the schema's column paths.

#include "rpn/data/layout.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "rpn/data/dataset_schema.h"

namespace rpn::data {

DatasetNames dataset_names(const DatasetInfo& info) {
  DatasetNames out;
  const auto j = nlohmann::json::parse(info.generator_config, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("entity_names") || !j.contains("predicate_names")) return out;
  const auto& e = j["entity_names"];
  const auto& p = j["predicate_names"];
  if (!e.is_array() || !p.is_array() || e.size() != static_cast<size_t>(info.num_entities) ||
      p.size() != static_cast<size_t>(info.num_predicates)) {
    return out;
  }
  for (const auto& x : e) out.entities.push_back(x.is_string() ? x.get<std::string>() : "");
  for (const auto& x : p) out.predicates.push_back(x.is_string() ? x.get<std::string>() : "");
  return out;
}

std::string dataset_layout_json(const DatasetInfo& info, const std::vector<ExtraSpec>& extras) {
  using nlohmann::json;
  const DatasetNames names = dataset_names(info);
  // Per-predicate column names of the label tables: value[Open], ..., or value[p0] unnamed.
  auto per_predicate = [&](const std::string& what) {
    json cols = json::array();
    for (int p = 0; p < info.num_predicates; ++p) {
      // fmt, not operator+: GCC 12 warns falsely (-Wrestrict) on string concatenation here.
      cols.push_back(names.predicates.empty()
                         ? fmt::format("{}[p{}]", what, p)
                         : fmt::format("{}[{}]", what, names.predicates[size_t(p)]));
    }
    return cols;
  };
  auto cat = [](json a, const json& b) {
    for (const auto& x : b) a.push_back(x);
    return a;
  };
  auto path = [](ColumnId id) { return column_path(column(id)); };
  const json cells = {"entity", "predicate"};
  json j = json::object();
  j[path(ColumnId::kGoalAtoms)] = {{"columns", {"entity", "predicate", "value"}}};
  j[path(ColumnId::kAction)] = {{"meaning", "index into the action_names attribute"}};
  j[path(ColumnId::kSymbolic)] = {{"axes", cat({"step"}, cells)}, {"values", "0 false, 1 true"}};
  for (ColumnId id : {ColumnId::kGoal, ColumnId::kGoalMask, ColumnId::kFocus}) {
    j[path(id)] = {{"axes", cat({"level"}, cells)}};
  }
  j[path(ColumnId::kSatisfied)] = {
      {"columns", cat(cat(cat({"level", "entity"}, per_predicate("value")), per_predicate("mask")),
                      json::array({"label"}))}};
  j[path(ColumnId::kDependency)] = {
      {"columns", cat(cat(cat(cat(cat({"level", "entity_1", "entity_2"}, per_predicate("value_1")),
                                  per_predicate("mask_1")),
                              per_predicate("value_2")),
                          per_predicate("mask_2")),
                      json::array({"label"}))}};
  if (info.has_images()) {
    j["observation"] = {{"axes", {"object", "row", "column", "channel"}},
                        {"values", "RGB 0..255 object crops"},
                        {"stored_as", fmt::format("{}[{}[step]]", path(ColumnId::kCropPixels),
                                                  path(ColumnId::kCropIndex))}};
    j[path(ColumnId::kCropPixels)] = {{"axes", {"crop", "row", "column", "channel"}},
                                      {"values", "RGB 0..255"}};
    j[path(ColumnId::kCropIndex)] = {
        {"axes", {"step", "object"}},
        {"meaning", fmt::format("row of {}", path(ColumnId::kCropPixels))}};
  } else {
    j[path(ColumnId::kObservation)] = {{"axes", {"step", "object", "feature"}},
                                       {"values", "0/1 object feature rows (docs/data-format.md)"}};
  }
  for (const auto& x : extras) {
    const std::string k = fmt::format("{}/{}", group_name(Group::kExtras), x.name);
    if (x.name == "poses") {
      j[k] = {{"axes", {"step", "object", "component"}},
              {"columns", {"x", "y", "z", "qx", "qy", "qz", "qw"}},
              {"units", {"m", "m", "m", "1", "1", "1", "1"}}};
    } else if (x.name == "boxes") {
      j[k] = {{"axes", {"step", "object", "component"}},
              {"columns", {"r1", "c1", "r2", "c2"}},
              {"units", "px"}};
    } else if (x.name == "grid_state") {
      j[k] = {{"axes", {"step", "x", "y", "channel"}},
              {"columns", {"object_type", "colour", "state"}}};
    } else {
      j[k] = json::object();
    }
  }
  if (!names.entities.empty()) {
    j["names"] = "entity axes index the entity_names attribute, predicate axes predicate_names";
  }
  return j.dump();
}

}  // namespace rpn::data
