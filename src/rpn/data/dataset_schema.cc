#include "rpn/data/dataset_schema.h"

#include <array>

#include "rpn/base/check.h"

namespace rpn::data {
namespace {

using enum Dtype;
using enum Group;
using enum Rows;
using enum RowCheck;
using enum RowShape;
using enum Layout;
using enum Access;
using C = ColumnId;
using D = Dataset;

// Every column of a file. The order is the writer's creation order and so part of the file's
// bytes: new columns go where they were added, never in between.
const std::array<ColumnSpec, kNumColumns> kColumns = {{
    // episodes/: per-episode tables (NE rows) and their offset tables (NE + 1).
    {C::kStepOffset, kEpisodes, "step_offset", kI64, kNEPlusOne, kAttributes, kScalar, kAny, kTable,
     &D::episode_offset, C::kAction},
    {C::kSeed, kEpisodes, "seed", kU64, kNE, kAttributes, kScalar, kAny, kTable, &D::episode_seed},
    {C::kIndex, kEpisodes, "index", kI32, kNE, kAttributes, kScalar, kAny, kTable,
     &D::episode_index},
    {C::kRejected, kEpisodes, "rejected", kI32, kNE, kAttributes, kScalar, kAny, kTable,
     &D::episode_rejected},
    {C::kGoalOffset, kEpisodes, "goal_offset", kI64, kNEPlusOne, kAttributes, kScalar, kAny, kTable,
     &D::goal_offset, C::kGoalAtoms},
    {C::kGoalAtoms, kEpisodes, "goal_atoms", kI32, kG, kFile, kAtom, kAny, kTable, &D::goal_atoms,
     C::kNone, false, nullptr, "goal_atoms is not (G x 3)"},
    // steps/: per-step arrays (S rows) and the offset tables into levels/ and labels/ (S + 1).
    {C::kAction, kSteps, "action", kI32, kS, kAttributes, kScalar, kAny, kTable, &D::action},
    {C::kCropOffset, kEpisodes, "crop_offset", kI64, kNEPlusOne, kAttributes, kScalar, kCropTable,
     kTable, std::monostate{}, C::kCropPixels},
    {C::kCropIndex, kSteps, "crop_index", kI32, kS, kAttributes, kObjects, kCropTable, kBulk,
     std::monostate{}, C::kNone, false, "steps/crop_index is not (S x N)",
     "steps/crop_index is not (S x N)"},
    {C::kObservation, kSteps, "observation", kU8, kS, kAttributes, kObservation, kDense, kBulk,
     &D::observation, C::kNone, false, "observation has the wrong number of steps",
     "observation shape differs from the observation_shape attribute"},
    {C::kSymbolic, kSteps, "symbolic", kU8, kS, kAttributes, kCells, kAny, kBulk, &D::symbolic,
     C::kNone, true, "symbolic is not (S x E x P)", "symbolic is not (S x E x P)"},
    {C::kLevelOffset, kSteps, "level_offset", kI64, kSPlusOne, kAttributes, kScalar, kAny, kTable,
     &D::level_offset, C::kReachable},
    {C::kSatisfiedOffset, kSteps, "satisfied_offset", kI64, kSPlusOne, kAttributes, kScalar, kAny,
     kTable, &D::satisfied_offset, C::kSatisfied},
    {C::kDependencyOffset, kSteps, "dependency_offset", kI64, kSPlusOne, kAttributes, kScalar, kAny,
     kTable, &D::dependency_offset, C::kDependency},
    // levels/: per-level arrays (TL rows).
    {C::kGoal, kLevels, "goal", kU8, kTL, kFile, kCells, kAny, kBulk, &D::goal, C::kNone, true,
     "levels/goal is not (TL x E x P)", "levels/goal is not (TL x E x P)"},
    {C::kGoalMask, kLevels, "goal_mask", kU8, kTL, kFile, kCells, kAny, kBulk, &D::goal_mask,
     C::kNone, true, "levels/goal_mask is not (TL x E x P)",
     "levels/goal_mask is not (TL x E x P)"},
    {C::kFocus, kLevels, "focus", kU8, kTL, kFile, kCells, kAny, kBulk, &D::focus, C::kNone, true,
     "levels/focus is not (TL x E x P)", "levels/focus is not (TL x E x P)"},
    {C::kReachable, kLevels, "reachable", kU8, kTL, kFile, kScalar, kAny, kTable, &D::reachable,
     C::kNone, true},
    // labels/: label rows (R and Q rows).
    {C::kSatisfied, kLabels, "satisfied", kI32, kR, kFile, kSatisfied, kAny, kBulk, &D::satisfied,
     C::kNone, false, nullptr, "labels/satisfied has the wrong row width"},
    {C::kDependency, kLabels, "dependency", kI32, kQ, kFile, kDependency, kAny, kBulk,
     &D::dependency, C::kNone, false, nullptr, "labels/dependency has the wrong row width"},
    // crops/: each episode's distinct object crops (C rows).
    {C::kCropPixels, kCrops, "pixels", kU8, kC, kAttributes, kCrop, kCropTable, kBulk,
     std::monostate{}, C::kNone, false, "crops/pixels differs from num_crops",
     "crops/pixels shape differs from the observation_shape attribute"},
}};

const InfoAttribute kInfoAttributes[] = {
    {"format_version", &DatasetInfo::format_version},
    {"task", &DatasetInfo::task},
    {"domain", &DatasetInfo::domain},
    {"N", &DatasetInfo::num_objects},
    {"E", &DatasetInfo::num_entities},
    {"P", &DatasetInfo::num_predicates},
    {"observation_shape", &DatasetInfo::observation_shape},
    {"action_names", &DatasetInfo::action_names},
    {"done_action", &DatasetInfo::done_action},
    {"seed", &DatasetInfo::seed},
    {"generator_config", &DatasetInfo::generator_config},
    {"git_revision", &DatasetInfo::git_revision},
};

const SizeAttribute kSizeAttributes[] = {
    {"num_episodes", &DatasetSizes::episodes, kAny},
    {"num_steps", &DatasetSizes::steps, kAny},
    {"num_levels", &DatasetSizes::levels, kAny},
    {"num_satisfied_rows", &DatasetSizes::satisfied_rows, kAny},
    {"num_dependency_rows", &DatasetSizes::dependency_rows, kAny},
    {"num_goal_atoms", &DatasetSizes::goal_atoms, kAny},
    {"num_crops", &DatasetSizes::crops, kCropTable},
};

}  // namespace

size_t dtype_bytes(Dtype dtype) {
  switch (dtype) {
    case kU8:
      return 1;
    case kI32:
      return 4;
    case kF32:
      return 4;
    case kI64:
      return 8;
    case kU64:
      return 8;
  }
  return 0;
}

const char* group_name(Group group) {
  switch (group) {
    case kEpisodes:
      return "episodes";
    case kSteps:
      return "steps";
    case kLevels:
      return "levels";
    case kLabels:
      return "labels";
    case kCrops:
      return "crops";
    case kExtras:
      return "extras";
  }
  return "";
}

int64_t row_count(Rows rows, const DatasetSizes& z) {
  switch (rows) {
    case kNEPlusOne:
      return z.episodes + 1;
    case kNE:
      return z.episodes;
    case kG:
      return z.goal_atoms;
    case kS:
      return z.steps;
    case kSPlusOne:
      return z.steps + 1;
    case kTL:
      return z.levels;
    case kR:
      return z.satisfied_rows;
    case kQ:
      return z.dependency_rows;
    case kC:
      return z.crops;
  }
  return 0;
}

std::vector<int64_t> row_shape(RowShape shape, const DatasetInfo& info) {
  switch (shape) {
    case kScalar:
      return {};
    case kAtom:
      return {3};
    case kObjects:
      return {info.num_objects};
    case kCells:
      return {info.num_entities, info.num_predicates};
    case kObservation:
      return info.observation_shape;
    case kCrop:
      return {info.observation_shape.begin() + 1, info.observation_shape.end()};
    case kSatisfied:
      return {info.satisfied_width()};
    case kDependency:
      return {info.dependency_width()};
  }
  return {};
}

std::span<const ColumnSpec> columns() { return kColumns; }

const ColumnSpec& column(ColumnId id) {
  RPN_CHECK(id != ColumnId::kNone, "column(kNone)");
  const ColumnSpec& c = kColumns[index_of(id)];
  RPN_CHECK(c.id == id, "the column table is not in ColumnId order");
  return c;
}

std::string column_path(const ColumnSpec& c) {
  return std::string(group_name(c.group)) + "/" + c.name;
}

bool has_column(const ColumnSpec& c, bool crop_table) {
  switch (c.layout) {
    case kAny:
      return true;
    case kDense:
      return !crop_table;
    case kCropTable:
      return crop_table;
  }
  return false;
}

std::vector<ColumnId> flush_order() {
  std::vector<ColumnId> out;
  for (bool crop : {false, true}) {
    for (const ColumnSpec& c : kColumns) {
      if ((c.layout == kCropTable) == crop) out.push_back(c.id);
    }
  }
  return out;
}

Dtype extra_dtype(const std::string& name) { return name == "grid_state" ? kU8 : kF32; }

std::span<const InfoAttribute> info_attributes() { return kInfoAttributes; }
std::span<const SizeAttribute> size_attributes() { return kSizeAttributes; }
const SizeAttribute& crops_attribute() { return kSizeAttributes[6]; }

}  // namespace rpn::data
