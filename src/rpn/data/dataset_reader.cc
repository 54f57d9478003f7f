// DatasetReader, read_dataset and the attribute-only readers: each column opened and checked
// from its entry in dataset_schema.h (docs/data-format.md, docs/decisions.md D-10, D-11, D-12).

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <type_traits>
#include <variant>

#include "rpn/base/check.h"
#include "rpn/data/dataset.h"
#include "rpn/data/dataset_schema.h"
#include "rpn/data/hdf5_handles.h"
#include "rpn/data/hdf5_reader.h"

namespace rpn::data {
namespace {

size_t u(int64_t v) { return static_cast<size_t>(v); }

// An opened bulk array: its dims (checked at open), read as row ranges.
struct Bulk {
  Handle ds;
  std::vector<hsize_t> dims;
  hsize_t row_elems = 1;
};

}  // namespace

struct DatasetReader::Impl {
  Handle file;
  std::unique_ptr<Reader> r;
  Dataset t;  // small tables only
  DatasetSizes sizes;
  bool crop_table = false;
  Handle groups[kNumGroups];
  Bulk bulk[kNumColumns];  // by ColumnId, the kBulk columns
  // Row counts taken from the file (RowCheck::kFile), by Rows, once a column with them is read.
  std::array<std::optional<hsize_t>, kNumRowRules> file_rows;
  std::vector<int64_t> crop_offset_;

  Status open_group(Group g) {
    auto h = r->open_group(group_name(g));
    if (!h.ok()) return h.error();
    groups[index_of(g)] = std::move(*h);
    return ok_status();
  }

  // A column's dims against its schema entry: the row count (from the size attributes, or the
  // first column read with that count), then the row shape.
  Status check_dims(const ColumnSpec& c, const std::vector<hsize_t>& dims) {
    std::optional<hsize_t> want;
    if (c.row_check == RowCheck::kAttributes) {
      want = static_cast<hsize_t>(row_count(c.rows, sizes));
    } else {
      auto& known = file_rows[index_of(c.rows)];
      if (!known.has_value()) known = dims[0];
      want = known;
    }
    if (dims[0] != *want) {
      if (c.rows_error != nullptr) return r->error(c.rows_error);
      return r->error(fmt::format("dataset '{}' has {} entries, want {}", c.name, dims[0], *want));
    }
    const std::vector<int64_t> shape = row_shape(c.shape, t.info);
    bool same = true;
    if (c.shape == RowShape::kCells) {
      same = dims[1] * dims[2] == static_cast<hsize_t>(t.info.num_cells());
    } else {
      for (size_t k = 0; k < shape.size(); ++k) {
        same &= dims[k + 1] == static_cast<hsize_t>(shape[k]);
      }
    }
    if (!same) return r->error(c.shape_error);
    return ok_status();
  }

  // A small table, read whole into *out and checked (0/1 flags included).
  template <typename T>
  Status read_table(const ColumnSpec& c, std::vector<T>* out) {
    const hid_t loc = groups[index_of(c.group)].get();
    const int rank = 1 + static_cast<int>(row_shape(c.shape, t.info).size());
    std::vector<hsize_t> dims;
    RPN_RETURN_IF_ERROR(r->array<T>(loc, c.name, rank, &dims, out));
    RPN_RETURN_IF_ERROR(check_dims(c, dims));
    for (size_t k = 0; c.flags && k < out->size(); ++k) {
      if ((*out)[k] > 1) {
        return r->error(
            fmt::format("{} row {} holds the value {} (0 or 1)", column_path(c), k, +(*out)[k]));
      }
    }
    return ok_status();
  }

  // A bulk array opened: rank, total size and dims checked.
  Status open_bulk(const ColumnSpec& c) {
    Bulk* b = &bulk[index_of(c.id)];
    const int rank = 1 + static_cast<int>(row_shape(c.shape, t.info).size());
    Handle dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
    H5Pset_chunk_cache(dapl.get(), 521, kChunkCacheBytes, 1.0);
    auto ds = r->open_dataset(groups[index_of(c.group)].get(), c.name, rank, dtype_bytes(c.dtype),
                              dapl.get(), &b->dims);
    if (!ds.ok()) return ds.error();
    b->ds = std::move(*ds);
    b->row_elems = 1;
    for (size_t k = 1; k < b->dims.size(); ++k) b->row_elems *= b->dims[k];
    return check_dims(c, b->dims);
  }

  // Reads a small table into its Dataset array (crop_offset: into crop_offset_), or opens a bulk
  // array.
  Status open_column(ColumnId id) {
    const ColumnSpec& c = column(id);
    if (c.access == Access::kBulk) return open_bulk(c);
    return std::visit(
        [&](auto field) -> Status {
          if constexpr (std::is_same_v<decltype(field), std::monostate>) {
            RPN_CHECK(id == ColumnId::kCropOffset, "table column '{}' has no array", c.name);
            return read_table(c, &crop_offset_);
          } else {
            return read_table(c, &(t.*field));
          }
        },
        c.field);
  }

  // An offset table against the rows of the column it counts.
  Status check_offset_table(ColumnId id) {
    const ColumnSpec& c = column(id);
    const ColumnSpec& target = column(c.counts);
    const int64_t total = target.row_check == RowCheck::kAttributes
                              ? row_count(target.rows, sizes)
                              : static_cast<int64_t>(file_rows[index_of(target.rows)].value());
    const std::vector<int64_t>& off = id == ColumnId::kCropOffset
                                          ? crop_offset_
                                          : t.*std::get<std::vector<int64_t> Dataset::*>(c.field);
    return check_offsets(*r, column_path(c), off, total);
  }

  Status open_columns(std::initializer_list<ColumnId> ids) {
    for (ColumnId id : ids) RPN_RETURN_IF_ERROR(open_column(id));
    return ok_status();
  }

  // Rows [first, first + count) of a bulk array (0/1 flags checked).
  template <typename T>
  Status rows(ColumnId id, int64_t first, int64_t count, std::vector<T>* out) {
    const ColumnSpec& c = column(id);
    const Bulk& b = bulk[index_of(id)];
    const char* name = c.name;
    RPN_CHECK(first >= 0 && count >= 0 && static_cast<hsize_t>(first + count) <= b.dims[0],
              "rows [{}, +{}) of '{}' ({} rows)", first, count, name, b.dims[0]);
    out->resize(static_cast<size_t>(static_cast<hsize_t>(count) * b.row_elems));
    if (count == 0 || b.row_elems == 0) return ok_status();
    Handle fspace(H5Dget_space(b.ds.get()), H5Sclose);
    std::vector<hsize_t> start(b.dims.size(), 0), cnt = b.dims;
    start[0] = static_cast<hsize_t>(first);
    cnt[0] = static_cast<hsize_t>(count);
    H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, cnt.data(), nullptr);
    Handle mspace(H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr), H5Sclose);
    if (H5Dread(b.ds.get(), mem_type_of<T>(), mspace.get(), fspace.get(), H5P_DEFAULT,
                out->data()) < 0) {
      return r->error(fmt::format("cannot read dataset '{}' (corrupt or truncated file)", name));
    }
    if (c.flags) {
      const T max_value = 1;
      const auto bad = std::find_if(out->begin(), out->end(), [&](T v) { return v > max_value; });
      if (bad != out->end()) {
        const int64_t at = first + (bad - out->begin()) / static_cast<int64_t>(b.row_elems);
        return r->error(fmt::format("{} row {} holds the value {} (at most {} allowed)", name, at,
                                    +*bad, +max_value));
      }
    }
    return ok_status();
  }

  // The order below decides which message a file with several faults gets; each column's own
  // checks come from its schema entry.
  Status open_tables() {
    auto info = read_info(*r);
    if (!info.ok()) return info.error();
    t.info = std::move(*info);
    auto z = read_sizes(*r);
    if (!z.ok()) return z.error();
    sizes = *z;
    crop_table = uses_crop_table(t.info);
    RPN_RETURN_IF_ERROR(open_episodes());
    RPN_RETURN_IF_ERROR(open_steps());
    RPN_RETURN_IF_ERROR(open_levels());
    RPN_RETURN_IF_ERROR(open_labels());
    return open_group(Group::kExtras);
  }

  Status open_episodes() {
    using enum ColumnId;
    RPN_RETURN_IF_ERROR(open_group(Group::kEpisodes));
    RPN_RETURN_IF_ERROR(
        open_columns({kStepOffset, kSeed, kIndex, kRejected, kGoalOffset, kGoalAtoms}));
    const Dataset* d = &t;
    for (size_t k = 0; k < d->goal_atoms.size(); k += 3) {
      const int32_t* a = &d->goal_atoms[k];
      if (a[0] < 0 || a[0] >= d->info.num_entities || a[1] < 0 || a[1] >= d->info.num_predicates ||
          a[2] < 0 || a[2] > 1) {
        return r->error(
            fmt::format("goal atom {} ({}, {}, {}) is out of range (entity < E = {}, "
                        "predicate < P = {}, value 0 or 1)",
                        k / 3, a[0], a[1], a[2], d->info.num_entities, d->info.num_predicates));
      }
    }
    RPN_RETURN_IF_ERROR(check_offset_table(kStepOffset));
    RPN_RETURN_IF_ERROR(check_offset_table(kGoalOffset));
    for (int64_t k = 0; k < sizes.episodes; ++k) {
      if (d->episode_offset[u(k) + 1] == d->episode_offset[u(k)]) {
        return r->error(fmt::format("episode {} has no steps", k));
      }
    }
    return ok_status();
  }

  // Format 2 images: episodes/crop_offset, the num_crops attribute, steps/crop_index (S x N),
  // crops/pixels.
  Status open_crop_table() {
    using enum ColumnId;
    RPN_RETURN_IF_ERROR(open_column(kCropOffset));
    auto z2 = r->attr_scalar<int64_t>(crops_attribute().name);
    if (!z2.ok()) return z2.error();
    sizes.*crops_attribute().field = *z2;
    if (sizes.crops < 0) return r->error("bad size attributes");
    RPN_RETURN_IF_ERROR(check_offset_table(kCropOffset));
    RPN_RETURN_IF_ERROR(open_column(kCropIndex));
    RPN_RETURN_IF_ERROR(open_group(Group::kCrops));
    return open_column(kCropPixels);
  }

  Status open_steps() {
    using enum ColumnId;
    RPN_RETURN_IF_ERROR(open_group(Group::kSteps));
    RPN_RETURN_IF_ERROR(open_column(kAction));
    if (crop_table) {
      RPN_RETURN_IF_ERROR(open_crop_table());
    } else {
      sizes.crops = t.info.has_images() ? -1 : 0;
      RPN_RETURN_IF_ERROR(open_column(kObservation));
    }
    RPN_RETURN_IF_ERROR(
        open_columns({kSymbolic, kLevelOffset, kSatisfiedOffset, kDependencyOffset}));
    const int na = static_cast<int>(t.info.action_names.size());
    for (int32_t a : t.action) {
      if (a < 0 || a >= na) return r->error(fmt::format("action {} is not an action index", a));
    }
    return ok_status();
  }

  // reachable first: the level arrays must have its row count.
  Status open_levels() {
    using enum ColumnId;
    RPN_RETURN_IF_ERROR(open_group(Group::kLevels));
    RPN_RETURN_IF_ERROR(open_columns({kReachable, kGoal, kGoalMask, kFocus}));
    if (static_cast<int64_t>(*file_rows[index_of(Rows::kTL)]) != sizes.levels) {
      return r->error("levels differ from num_levels");
    }
    RPN_RETURN_IF_ERROR(check_offset_table(kLevelOffset));
    for (int64_t i = 0; i < sizes.steps; ++i) {
      if (t.num_levels(i) < 1) return r->error(fmt::format("step {} has no levels", i));
    }
    return ok_status();
  }

  Status open_labels() {
    using enum ColumnId;
    RPN_RETURN_IF_ERROR(open_group(Group::kLabels));
    RPN_RETURN_IF_ERROR(open_column(kSatisfied));
    RPN_RETURN_IF_ERROR(check_offset_table(kSatisfiedOffset));
    RPN_RETURN_IF_ERROR(open_column(kDependency));
    return check_offset_table(kDependencyOffset);
  }

  // Label rows [first, first + count) of width w (satisfied: 1 entity column from 1, dependency:
  // 2) against their steps' level counts and E; every later column (values, masks, the label) is
  // 0 or 1.
  Status check_rows(const char* what, const std::vector<int64_t>& offset, int64_t first,
                    const std::vector<int32_t>& rows, size_t w, int entity_columns) const {
    const int64_t count = static_cast<int64_t>(rows.size() / w);
    if (count == 0) return ok_status();
    const int E = t.info.num_entities;
    // The step of row `first`: the last step whose first row is <= first (skipping empty ones).
    int64_t i = static_cast<int64_t>(std::upper_bound(offset.begin(), offset.end(), first) -
                                     offset.begin()) -
                1;
    for (int64_t k = 0; k < count; ++k) {
      const int64_t row = first + k;
      while (offset[u(i) + 1] <= row) ++i;
      const int32_t* x = rows.data() + u(k) * w;
      bool bad = x[0] < 0 || x[0] >= t.num_levels(i);
      for (int c = 1; c <= entity_columns; ++c) bad |= x[c] < 0 || x[c] >= E;
      for (size_t c = static_cast<size_t>(entity_columns) + 1; c < w; ++c) {
        bad |= x[c] < 0 || x[c] > 1;
      }
      if (bad) {
        return r->error(
            fmt::format("{} row {} of step {} is out of range", what, row - offset[u(i)], i));
      }
    }
    return ok_status();
  }
};

DatasetReader::DatasetReader() = default;
DatasetReader::~DatasetReader() = default;

Result<std::unique_ptr<DatasetReader>> DatasetReader::open(const std::filesystem::path& path) {
  auto file = open_for_read(path);
  if (!file.ok()) return file.error();
  std::unique_ptr<DatasetReader> out(new DatasetReader());
  out->impl_ = std::make_unique<Impl>();
  Impl& m = *out->impl_;
  m.file = std::move(*file);
  m.r = std::make_unique<Reader>(m.file.get(), path.string(), file_bytes(path));
  RPN_RETURN_IF_ERROR(m.open_tables());
  return out;
}

const DatasetInfo& DatasetReader::info() const { return impl_->t.info; }
const DatasetSizes& DatasetReader::sizes() const { return impl_->sizes; }
const Dataset& DatasetReader::tables() const { return impl_->t; }
bool DatasetReader::has_crop_table() const { return impl_->crop_table; }
const std::vector<int64_t>& DatasetReader::crop_offset() const { return impl_->crop_offset_; }

Status DatasetReader::read_observation(int64_t first, int64_t count, std::vector<uint8_t>* out) {
  quiet_hdf5();
  RPN_CHECK(!impl_->crop_table, "read_observation on a file with a crop table");
  return impl_->rows(ColumnId::kObservation, first, count, out);
}

Status DatasetReader::read_crop_index(int64_t first, int64_t count, std::vector<int32_t>* out) {
  quiet_hdf5();
  Impl& m = *impl_;
  RPN_CHECK(m.crop_table, "read_crop_index on a file without a crop table");
  RPN_RETURN_IF_ERROR(m.rows(ColumnId::kCropIndex, first, count, out));
  // Every crop row lies in its episode's range.
  const auto& eo = m.t.episode_offset;
  const int64_t n = m.t.info.num_objects;
  int64_t e = m.t.episode_of(first);
  for (int64_t k = 0; k < count; ++k) {
    const int64_t i = first + k;
    while (eo[u(e) + 1] <= i) ++e;
    for (int64_t o = 0; o < n; ++o) {
      const int32_t c = (*out)[u(k * n + o)];
      if (c < m.crop_offset_[u(e)] || c >= m.crop_offset_[u(e) + 1]) {
        return m.r->error(fmt::format("crop_index of step {} is outside its episode's crops", i));
      }
    }
  }
  return ok_status();
}

Status DatasetReader::read_symbolic(int64_t first, int64_t count, std::vector<uint8_t>* out) {
  quiet_hdf5();
  return impl_->rows(ColumnId::kSymbolic, first, count, out);
}

Status DatasetReader::read_crops(int64_t first, int64_t count, std::vector<uint8_t>* out) {
  quiet_hdf5();
  RPN_CHECK(impl_->crop_table, "read_crops on a file without a crop table");
  return impl_->rows(ColumnId::kCropPixels, first, count, out);
}

Status DatasetReader::read_levels(LevelArray which, int64_t first, int64_t count,
                                  std::vector<uint8_t>* out) {
  quiet_hdf5();
  Impl& m = *impl_;
  switch (which) {
    // Atom values, masks and focus cells are 0 or 1 (the class of a cell is derived from them).
    case LevelArray::kGoal:
      return m.rows(ColumnId::kGoal, first, count, out);
    case LevelArray::kGoalMask:
      return m.rows(ColumnId::kGoalMask, first, count, out);
    case LevelArray::kFocus:
      return m.rows(ColumnId::kFocus, first, count, out);
  }
  return ok_status();
}

Status DatasetReader::read_satisfied(int64_t first, int64_t count, std::vector<int32_t>* out) {
  quiet_hdf5();
  Impl& m = *impl_;
  RPN_RETURN_IF_ERROR(m.rows(ColumnId::kSatisfied, first, count, out));
  return m.check_rows("satisfied", m.t.satisfied_offset, first, *out, u(m.t.info.satisfied_width()),
                      1);
}

Status DatasetReader::read_dependency(int64_t first, int64_t count, std::vector<int32_t>* out) {
  quiet_hdf5();
  Impl& m = *impl_;
  RPN_RETURN_IF_ERROR(m.rows(ColumnId::kDependency, first, count, out));
  return m.check_rows("dependency", m.t.dependency_offset, first, *out,
                      u(m.t.info.dependency_width()), 2);
}

Status DatasetReader::read_extras(std::vector<ExtraArray>* out) {
  quiet_hdf5();
  Impl& m = *impl_;
  const Reader& r = *m.r;
  const hid_t xg = m.groups[index_of(Group::kExtras)].get();
  const hsize_t S = static_cast<hsize_t>(m.sizes.steps);
  std::vector<hsize_t> dims;
  // Every dataset of the group, in name order (HDF5 keeps links sorted by name).
  H5G_info_t ginfo;
  if (H5Gget_info(xg, &ginfo) < 0) return r.error("cannot list extras");
  for (hsize_t k = 0; k < ginfo.nlinks; ++k) {
    char name[256];
    const ssize_t len =
        H5Lget_name_by_idx(xg, ".", H5_INDEX_NAME, H5_ITER_INC, k, name, sizeof(name), H5P_DEFAULT);
    if (len <= 0 || len >= static_cast<ssize_t>(sizeof(name))) return r.error("bad extra name");
    if (out->size() <= k) out->emplace_back();
    ExtraArray& x = (*out)[static_cast<size_t>(k)];
    x.name = name;
    x.shape.clear();
    Handle ds(H5Dopen2(xg, name, H5P_DEFAULT), H5Dclose);
    if (!ds.valid()) return r.error(fmt::format("cannot open extra '{}'", name));
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1 || rank > 8) return r.error(fmt::format("extra '{}' has a bad rank", name));
    ds.reset();
    RPN_RETURN_IF_ERROR(r.array<float>(xg, name, rank, &dims, &x.data));
    if (dims[0] != S) return r.error(fmt::format("extra '{}' has the wrong number of steps", name));
    for (int q = 1; q < rank; ++q)
      x.shape.push_back(static_cast<int64_t>(dims[static_cast<size_t>(q)]));
  }
  out->resize(static_cast<size_t>(ginfo.nlinks));
  return ok_status();
}

Result<DatasetInfo> read_dataset_info(const std::filesystem::path& path) {
  auto file = open_for_read(path);
  if (!file.ok()) return file.error();
  return read_info(Reader(file->get(), path.string(), file_bytes(path)));
}

Result<DatasetSizes> read_dataset_sizes(const std::filesystem::path& path) {
  auto file = open_for_read(path);
  if (!file.ok()) return file.error();
  Reader r(file->get(), path.string(), file_bytes(path));
  auto info = read_info(r);
  if (!info.ok()) return info.error();
  auto z = read_sizes(r);
  if (!z.ok()) return z.error();
  if (info->has_images()) {
    if (uses_crop_table(*info)) {
      auto c = r.attr_scalar<int64_t>(crops_attribute().name);
      if (!c.ok()) return c.error();
      z->crops = *c;
    } else {
      z->crops = -1;
    }
  }
  return z;
}

Result<Dataset> read_dataset(const std::filesystem::path& path) {
  Dataset d;
  RPN_RETURN_IF_ERROR(read_dataset_into(path, &d));
  return d;
}

Status read_dataset_into(const std::filesystem::path& path, Dataset* out) {
  auto reader = DatasetReader::open(path);
  if (!reader.ok()) return reader.error();
  DatasetReader& rd = **reader;
  const Dataset& t = rd.tables();
  const DatasetSizes& z = rd.sizes();
  Dataset& d = *out;
  // The small tables (copy-assignment reuses the arrays' capacity).
  d.info = t.info;
  d.info.format_version = kFormatVersion;  // in memory: the current layout
  for (const ColumnSpec& c : columns()) {
    if (c.access != Access::kTable) continue;
    std::visit(
        [&](auto field) {
          if constexpr (!std::is_same_v<decltype(field), std::monostate>) d.*field = t.*field;
        },
        c.field);
  }
  // The bulk arrays, whole.
  if (rd.has_crop_table()) {
    std::vector<uint8_t> crops;
    std::vector<int32_t> index;
    RPN_RETURN_IF_ERROR(rd.read_crops(0, z.crops, &crops));
    RPN_RETURN_IF_ERROR(rd.read_crop_index(0, z.steps, &index));
    const size_t cs = u(t.info.crop_size());
    d.observation.resize(index.size() * cs);
    for (size_t k = 0; k < index.size(); ++k) {
      std::memcpy(d.observation.data() + k * cs, crops.data() + u(index[k]) * cs, cs);
    }
  } else {
    RPN_RETURN_IF_ERROR(rd.read_observation(0, z.steps, &d.observation));
  }
  RPN_RETURN_IF_ERROR(rd.read_symbolic(0, z.steps, &d.symbolic));
  RPN_RETURN_IF_ERROR(rd.read_levels(DatasetReader::LevelArray::kGoal, 0, z.levels, &d.goal));
  RPN_RETURN_IF_ERROR(
      rd.read_levels(DatasetReader::LevelArray::kGoalMask, 0, z.levels, &d.goal_mask));
  RPN_RETURN_IF_ERROR(rd.read_levels(DatasetReader::LevelArray::kFocus, 0, z.levels, &d.focus));
  RPN_RETURN_IF_ERROR(rd.read_satisfied(0, t.satisfied_offset.back(), &d.satisfied));
  RPN_RETURN_IF_ERROR(rd.read_dependency(0, t.dependency_offset.back(), &d.dependency));
  return rd.read_extras(&d.extras);
}

}  // namespace rpn::data
