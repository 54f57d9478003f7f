#pragma once
// The schema of a dataset file (layout in docs/data-format.md), declared once: the root
// attributes and every column (group, name, dtype, shape rule, which observation layout holds
// it, the Dataset array it stores, value range, the reader's messages). The writer creates,
// fills and flushes the columns by walking this table; the reader opens and checks each column
// from its entry. Internal to rpn_data (no HDF5 types here).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "rpn/data/dataset.h"

namespace rpn::data {

// Element types on disk (little-endian; the reader converts to the in-memory type).
enum class Dtype { kU8, kI32, kI64, kU64, kF32 };
size_t dtype_bytes(Dtype dtype);

// The file's groups. The writer creates each before its first column (extras last) and closes
// them in this order (part of the file's bytes).
enum class Group { kEpisodes, kSteps, kLevels, kLabels, kExtras, kCrops };
inline constexpr size_t kNumGroups = 6;
const char* group_name(Group group);

// A column's row count, from the dataset's sizes.
enum class Rows {
  kNEPlusOne,  // NE + 1: an offset table over episodes
  kNE,         // episodes
  kG,          // goal atoms
  kS,          // steps
  kSPlusOne,   // S + 1: an offset table over steps
  kTL,         // levels
  kR,          // satisfied rows
  kQ,          // dependency rows
  kC,          // crops
};
inline constexpr size_t kNumRowRules = 9;
int64_t row_count(Rows rows, const DatasetSizes& sizes);

// How the reader checks a column's row count: against the size attributes (kAttributes), or as
// found in the file (kFile: the first column read with that count defines it, later ones must
// agree, and the offset table over it must end there).
enum class RowCheck { kAttributes, kFile };

// The shape of one row.
enum class RowShape {
  kScalar,       // ()
  kAtom,         // (3): entity, predicate, value
  kObjects,      // (N)
  kCells,        // (E x P); the reader checks the product E * P
  kObservation,  // observation_shape
  kCrop,         // (H x W x 3) = observation_shape[1..3]
  kSatisfied,    // (3 + 2P)
  kDependency,   // (4 + 4P)
};
std::vector<int64_t> row_shape(RowShape shape, const DatasetInfo& info);

// Which observation layout has the column: every file, files with dense observations, or image
// files from format version 2 on (the crop table, docs/decisions.md D-11).
enum class Layout { kAny, kDense, kCropTable };

// Read whole when the reader opens the file (the small tables), or as row ranges on demand.
enum class Access { kTable, kBulk };

// Columns, in table order (the writer's creation order).
enum class ColumnId {
  kStepOffset,
  kSeed,
  kIndex,
  kRejected,
  kGoalOffset,
  kGoalAtoms,
  kAction,
  kCropOffset,
  kCropIndex,
  kObservation,
  kSymbolic,
  kLevelOffset,
  kSatisfiedOffset,
  kDependencyOffset,
  kGoal,
  kGoalMask,
  kFocus,
  kReachable,
  kSatisfied,
  kDependency,
  kCropPixels,
  kNone,  // not a column: the `counts` of a column that is no offset table
};
inline constexpr size_t kNumColumns = static_cast<size_t>(ColumnId::kNone);

// The Dataset array a column stores (monostate: computed when written, the crop table).
using DatasetField =
    std::variant<std::monostate, std::vector<uint8_t> Dataset::*, std::vector<int32_t> Dataset::*,
                 std::vector<int64_t> Dataset::*, std::vector<uint64_t> Dataset::*>;

struct ColumnSpec {
  ColumnId id;
  Group group;
  const char* name;
  Dtype dtype;
  Rows rows;
  RowCheck row_check;
  RowShape shape;
  Layout layout;
  Access access;
  DatasetField field;
  // An offset table (n + 1 entries from 0, non-decreasing) over the rows of this column.
  ColumnId counts = ColumnId::kNone;
  // Every value is 0 or 1.
  bool flags = false;
  // The reader's one-line reasons when the row count / the row shape differ (nullptr: the
  // generic "dataset 'x' has n entries, want m").
  const char* rows_error = nullptr;
  const char* shape_error = nullptr;
};

// The table, in ColumnId order.
std::span<const ColumnSpec> columns();
const ColumnSpec& column(ColumnId id);
inline size_t index_of(ColumnId id) { return static_cast<size_t>(id); }
inline size_t index_of(Group g) { return static_cast<size_t>(g); }
inline size_t index_of(Rows r) { return static_cast<size_t>(r); }
// "group/name".
std::string column_path(const ColumnSpec& c);
// Whether a file of this layout has the column.
bool has_column(const ColumnSpec& c, bool crop_table);
// Whether image observations are stored as a crop table (format >= 2).
inline bool uses_crop_table(const DatasetInfo& info) {
  return info.has_images() && info.format_version >= 2;
}
// The order the writer flushes and closes columns in (part of the file's bytes): the table
// order with the crop-table columns last.
std::vector<ColumnId> flush_order();

// Extras ("extras/<name>", rows S, row shape ExtraSpec::shape): "grid_state" is uint8 (values must
// fit), every other extra float32 (docs/decisions.md D-7).
Dtype extra_dtype(const std::string& name);

// Root attributes of DatasetInfo, in the order they are written and read. int fields are int32
// scalars, uint64_t fields uint64 scalars, strings fixed-length UTF-8 strings, vectors 1-D.
using InfoField =
    std::variant<int DatasetInfo::*, uint64_t DatasetInfo::*, std::string DatasetInfo::*,
                 std::vector<std::string> DatasetInfo::*, std::vector<int64_t> DatasetInfo::*>;
struct InfoAttribute {
  const char* name;
  InfoField field;
};
// The first is format_version (the reader checks it before reading the others).
std::span<const InfoAttribute> info_attributes();

// Root attributes of DatasetSizes (int64 scalars), written after the info attributes.
struct SizeAttribute {
  const char* name;
  int64_t DatasetSizes::*field;
  Layout layout;
};
std::span<const SizeAttribute> size_attributes();
// The num_crops attribute (crop-table files only).
const SizeAttribute& crops_attribute();

}  // namespace rpn::data
