#pragma once
// What makes a dataset file self-describing (docs/data-format.md "Names, columns and units"):
// entity and predicate names (recorded by rpn generate in generator_config, written by the
// dataset writer as the entity_names / predicate_names attributes) and the `layout` attribute,
// JSON naming every array's axes, label-table columns, units and the observation layout.

#include <string>
#include <vector>

#include "rpn/data/dataset.h"

namespace rpn::data {

struct DatasetNames {
  std::vector<std::string> entities;    // (E), empty when the file does not name them
  std::vector<std::string> predicates;  // (P)
};

// The names recorded in info.generator_config (empty when absent or not of sizes E and P).
DatasetNames dataset_names(const DatasetInfo& info);

// The `layout` attribute's JSON for a file with this info and these extras.
std::string dataset_layout_json(const DatasetInfo& info, const std::vector<ExtraSpec>& extras);

}  // namespace rpn::data
