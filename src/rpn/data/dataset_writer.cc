// DatasetWriter and write_dataset: the columns of dataset_schema.h created, filled part by part
// and flushed in table order (docs/data-format.md, docs/decisions.md D-6, D-7, D-10).

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "rpn/base/check.h"
#include "rpn/base/files.h"
#include "rpn/base/write_error.h"
#include "rpn/data/dataset.h"
#include "rpn/data/dataset_schema.h"
#include "rpn/data/hdf5_handles.h"
#include "rpn/data/layout.h"

namespace rpn::data {
namespace {

size_t u(int64_t v) { return static_cast<size_t>(v); }

constexpr int kDeflateLevel = 1;
constexpr size_t kChunkBytes = size_t{512} << 10;

Handle make_group(hid_t loc, const char* name) {
  Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  H5Pset_obj_track_times(gcpl.get(), 0);
  return Handle(H5Gcreate2(loc, name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
}

template <typename T>
Status attr_scalar(hid_t loc, const char* name, T value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(loc, name, file_type(dtype_of<T>()), space.get(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!a.valid() || H5Awrite(a.get(), mem_type_of<T>(), &value) < 0) {
    return Error{fmt::format("cannot write attribute '{}'", name)};
  }
  return ok_status();
}

Status attr_i64_vector(hid_t loc, const char* name, const std::vector<int64_t>& v) {
  const hsize_t n = v.size();
  Handle space(n == 0 ? H5Screate(H5S_NULL) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a(H5Acreate2(loc, name, H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || (n > 0 && H5Awrite(a.get(), H5T_NATIVE_INT64, v.data()) < 0)) {
    return Error{fmt::format("cannot write attribute '{}'", name)};
  }
  return ok_status();
}

// Strings are fixed-length, NUL-padded UTF-8, stored inside the (checksummed) attribute message;
// variable-length strings would live in the global heap, which has no checksum.
Status attr_strings(hid_t loc, const char* name, const std::vector<std::string>& v, bool scalar) {
  size_t width = 1;
  for (const auto& x : v) width = std::max(width, x.size());
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), width);
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const hsize_t n = v.size();
  Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  std::string buf(width * v.size(), '\0');
  for (size_t k = 0; k < v.size(); ++k)
    std::copy(v[k].begin(), v[k].end(), buf.begin() + k * width);
  Handle a(H5Acreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || (n > 0 && H5Awrite(a.get(), type.get(), buf.data()) < 0)) {
    return Error{fmt::format("cannot write attribute '{}'", name)};
  }
  return ok_status();
}

Status attr_string(hid_t loc, const char* name, const std::string& s) {
  return attr_strings(loc, name, {s}, true);
}

// One DatasetInfo attribute, typed by its field (dataset_schema.h).
struct InfoAttributeWriter {
  hid_t loc;
  const char* name;
  const DatasetInfo& info;
  Status operator()(int DatasetInfo::*f) const { return attr_scalar<int32_t>(loc, name, info.*f); }
  Status operator()(uint64_t DatasetInfo::*f) const {
    return attr_scalar<uint64_t>(loc, name, info.*f);
  }
  Status operator()(std::string DatasetInfo::*f) const { return attr_string(loc, name, info.*f); }
  Status operator()(std::vector<std::string> DatasetInfo::*f) const {
    return attr_strings(loc, name, info.*f, false);
  }
  Status operator()(std::vector<int64_t> DatasetInfo::*f) const {
    return attr_i64_vector(loc, name, info.*f);
  }
};

// One on-disk array of fixed total size, filled by successive row appends.
struct Column {
  std::string name;
  Handle ds;
  hid_t mem_type = -1;
  std::vector<hsize_t> dims;  // total dims; dims[0] = rows
  hsize_t row_elems = 1;      // elements per row
  hsize_t cursor = 0;         // rows written so far

  // Creates the dataset: contiguous when uncompressed, else chunked along rows and deflated.
  Status create(hid_t loc, const char* ds_name, Dtype dtype, std::vector<hsize_t> total_dims,
                bool compress) {
    name = ds_name;
    mem_type = data::mem_type(dtype);
    const size_t elem_bytes = dtype_bytes(dtype);
    dims = std::move(total_dims);
    row_elems = 1;
    for (size_t k = 1; k < dims.size(); ++k) row_elems *= dims[k];
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_obj_track_times(dcpl.get(), 0);
    Handle dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
    if (compress && dims[0] > 0 && row_elems > 0) {
      std::vector<hsize_t> chunk = dims;
      const hsize_t row_bytes = row_elems * elem_bytes;
      chunk[0] = std::clamp<hsize_t>(kChunkBytes / row_bytes, 1, dims[0]);
      H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
      if (elem_bytes > 1) H5Pset_shuffle(dcpl.get());
      H5Pset_deflate(dcpl.get(), kDeflateLevel);
      H5Pset_fletcher32(dcpl.get());  // per-chunk checksum of the stored bytes
      // Keep the partially filled chunk cached between appends: each chunk is compressed once.
      H5Pset_chunk_cache(dapl.get(), 521, kChunkCacheBytes, 1.0);
    } else {
      H5Pset_layout(dcpl.get(), H5D_CONTIGUOUS);
      H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY);
      H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER);
    }
    ds = Handle(H5Dcreate2(loc, ds_name, file_type(dtype), space.get(), H5P_DEFAULT, dcpl.get(),
                           dapl.get()),
                H5Dclose);
    if (!ds.valid()) return Error{fmt::format("cannot create dataset '{}'", name)};
    return ok_status();
  }

  // Writes `rows` rows from `data` at the cursor.
  Status append(const void* data, hsize_t rows) {
    if (rows == 0) return ok_status();
    if (cursor + rows > dims[0]) {
      return Error{fmt::format("dataset '{}' overflows its {} rows", name, dims[0])};
    }
    Handle fspace(H5Dget_space(ds.get()), H5Sclose);
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = cursor;
    count[0] = rows;
    H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                  H5Sclose);
    if (H5Dwrite(ds.get(), mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, data) < 0) {
      return write_failure(fmt::format("dataset '{}'", name));
    }
    cursor += rows;
    return ok_status();
  }
  template <typename T>
  Status append_vec(const std::vector<T>& v) {
    return append(v.data(), row_elems == 0 ? 0 : v.size() / row_elems);
  }
  // An offset table part (n + 1 entries from 0): entries 1..n shifted by `base`. The table's first
  // entry (0) is written by the first call with `first` set.
  Status append_offsets(const std::vector<int64_t>& off, int64_t base, bool first) {
    std::vector<int64_t> shifted;
    shifted.reserve(off.size());
    for (size_t k = first ? 0 : 1; k < off.size(); ++k) shifted.push_back(base + off[k]);
    return append(shifted.data(), shifted.size());
  }
};

// The total dims of a column in a file of these sizes.
std::vector<hsize_t> column_dims(const ColumnSpec& c, const DatasetInfo& info,
                                 const DatasetSizes& total) {
  std::vector<hsize_t> dims{static_cast<hsize_t>(row_count(c.rows, total))};
  for (int64_t d : row_shape(c.shape, info)) dims.push_back(static_cast<hsize_t>(d));
  return dims;
}

// A part's row counts (its crop count is added as its crop table is built).
DatasetSizes part_sizes(const Dataset& d) {
  DatasetSizes n;
  n.episodes = d.num_episodes();
  n.steps = d.num_steps();
  n.levels = d.num_levels_total();
  n.satisfied_rows = d.satisfied_offset.back();
  n.dependency_rows = d.dependency_offset.back();
  n.goal_atoms = d.goal_offset.back();
  return n;
}

}  // namespace

struct DatasetWriter::Impl {
  std::filesystem::path path, tmp;
  DatasetInfo info;
  DatasetSizes total, written;
  std::vector<ExtraSpec> extras;
  Handle file;
  Handle groups[kNumGroups];
  Column cols[kNumColumns];  // by ColumnId; a column the layout lacks stays closed
  CropTable crop_table;      // scratch
  std::vector<Column> extra_cols;
  bool finished = false;

  // Image observations as a crop table (format 2; a format-1 info writes the dense layout).
  bool crop_layout() const { return uses_crop_table(info); }
  Column& col(ColumnId id) { return cols[index_of(id)]; }

  Status create_file() {
    Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    H5Pset_obj_track_times(fcpl.get(), 0);
    // HDF5 1.8+ file format: every metadata block carries a checksum, so a corrupt file is
    // reported instead of misread (readers: HDF5 >= 1.10, h5py 3).
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110);
    errno = 0;
    file = Handle(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
    if (file.valid()) return ok_status();
    // The superblock is written at creation: a full disk fails here (a write failure, exit 1,
    // RL-6); anything else (permissions, a missing directory) is the system's reason.
    const int err = errno;
    if (err == ENOSPC || err == EDQUOT || err == EIO || err == EFBIG) {
      return Error{fmt::format("cannot create file: {}", kWriteFailure)};
    }
    return Error{
        fmt::format("cannot create file: {}", err != 0 ? std::strerror(err) : "unknown reason")};
  }

  // The root attributes: the info, the sizes and, from format 3 on, the self-description
  // (docs/data-format.md "Names, columns and units").
  Status write_attributes() {
    const hid_t root = file.get();
    for (const InfoAttribute& a : info_attributes()) {
      RPN_RETURN_IF_ERROR(std::visit(InfoAttributeWriter{root, a.name, info}, a.field));
    }
    for (const SizeAttribute& a : size_attributes()) {
      if (a.layout == Layout::kCropTable && !crop_layout()) continue;
      RPN_RETURN_IF_ERROR(attr_scalar<int64_t>(root, a.name, total.*a.field));
    }
    if (info.format_version >= 3) {
      const DatasetNames names = dataset_names(info);
      if (!names.entities.empty()) {
        RPN_RETURN_IF_ERROR(attr_strings(root, "entity_names", names.entities, false));
        RPN_RETURN_IF_ERROR(attr_strings(root, "predicate_names", names.predicates, false));
      }
      RPN_RETURN_IF_ERROR(attr_string(root, "layout", dataset_layout_json(info, extras)));
    }
    return ok_status();
  }

  // Every column of the layout in table order (each group created before its first column),
  // then the extras group and its columns; the offset tables start with 0.
  Status open(bool compress) {
    RPN_RETURN_IF_ERROR(create_file());
    RPN_RETURN_IF_ERROR(write_attributes());
    const hid_t root = file.get();
    for (const ColumnSpec& c : columns()) {
      if (!has_column(c, crop_layout())) continue;
      Handle& g = groups[index_of(c.group)];
      if (!g.valid()) g = make_group(root, group_name(c.group));
      RPN_RETURN_IF_ERROR(
          col(c.id).create(g.get(), c.name, c.dtype, column_dims(c, info, total), compress));
    }
    Handle& xg = groups[index_of(Group::kExtras)];
    xg = make_group(root, group_name(Group::kExtras));
    extra_cols.resize(extras.size());
    for (size_t k = 0; k < extras.size(); ++k) {
      std::vector<hsize_t> dims{static_cast<hsize_t>(total.steps)};
      for (int64_t v : extras[k].shape) dims.push_back(static_cast<hsize_t>(v));
      RPN_RETURN_IF_ERROR(extra_cols[k].create(xg.get(), extras[k].name.c_str(),
                                               extra_dtype(extras[k].name), dims, compress));
    }
    const std::vector<int64_t> zero{0};
    for (ColumnId id : flush_order()) {
      const ColumnSpec& c = column(id);
      if (c.counts == ColumnId::kNone || !has_column(c, crop_layout())) continue;
      RPN_RETURN_IF_ERROR(col(id).append_offsets(zero, 0, true));
    }
    return ok_status();
  }

  // Each episode's distinct crops once, plus N crop rows per step (format 2); returns the crops
  // appended.
  Result<int64_t> append_crop_table(const Dataset& d) {
    const int64_t obs = info.observation_size();
    int64_t crops = written.crops;
    for (int64_t e = 0; e < d.num_episodes(); ++e) {
      const int64_t i0 = d.episode_offset[u(e)], steps = d.episode_offset[u(e) + 1] - i0;
      build_crop_table({d.observation.data() + u(i0 * obs), u(steps * obs)}, steps,
                       info.num_objects, info.crop_size(), crops, &crop_table);
      RPN_RETURN_IF_ERROR(col(ColumnId::kCropPixels).append_vec(crop_table.crops));
      RPN_RETURN_IF_ERROR(col(ColumnId::kCropIndex).append_vec(crop_table.index));
      crops += crop_table.count;
      const std::vector<int64_t> end{crops};
      RPN_RETURN_IF_ERROR(col(ColumnId::kCropOffset).append(end.data(), 1));
    }
    return crops - written.crops;
  }

  // The extras of a part (uint8 extras must hold integers 0..255).
  Status append_extras(const Dataset& d) {
    for (size_t k = 0; k < extra_cols.size() && d.num_steps() > 0; ++k) {
      const auto& v = d.extras[k].data;
      if (extra_dtype(extras[k].name) != Dtype::kU8) {
        RPN_RETURN_IF_ERROR(extra_cols[k].append_vec(v));
        continue;
      }
      std::vector<uint8_t> bytes(v.size());
      for (size_t q = 0; q < v.size(); ++q) {
        if (!(v[q] >= 0.0f && v[q] <= 255.0f && std::floor(v[q]) == v[q])) {
          return Error{fmt::format("extra '{}' value {} does not fit uint8", extras[k].name, v[q])};
        }
        bytes[q] = static_cast<uint8_t>(v[q]);
      }
      RPN_RETURN_IF_ERROR(extra_cols[k].append_vec(bytes));
    }
    return ok_status();
  }

  Status check_part(const Dataset& d) const {
    DatasetInfo a = info, b = d.info;
    a.generator_config = b.generator_config = "";
    a.seed = b.seed = 0;
    if (!(a == b)) return Error{"a part differs in task, domain, shapes or provenance"};
    if (d.num_steps() > 0) {
      if (d.extras.size() != extras.size()) return Error{"a part differs in its extra arrays"};
      for (size_t k = 0; k < extras.size(); ++k) {
        if (d.extras[k].name != extras[k].name || d.extras[k].shape != extras[k].shape) {
          return Error{"a part differs in its extra arrays"};
        }
      }
    }
    return ok_status();
  }

  // The part's rows of every column in table order: offset tables shifted by the rows written
  // before, the crop table (no Dataset array) built at its first column, then the extras.
  Status append(const Dataset& d) {
    RPN_RETURN_IF_ERROR(check_part(d));
    DatasetSizes n = part_sizes(d);
    bool crops_done = false;
    for (const ColumnSpec& c : columns()) {
      if (!has_column(c, crop_layout())) continue;
      Column& out = col(c.id);
      if (std::holds_alternative<std::monostate>(c.field)) {
        if (crops_done) continue;
        auto crops = append_crop_table(d);
        if (!crops.ok()) return crops.error();
        n.crops = *crops;
        crops_done = true;
      } else if (c.counts != ColumnId::kNone) {
        const int64_t base = row_count(column(c.counts).rows, written);
        RPN_RETURN_IF_ERROR(
            out.append_offsets(d.*std::get<std::vector<int64_t> Dataset::*>(c.field), base, false));
      } else {
        RPN_RETURN_IF_ERROR(std::visit(
            [&](auto field) -> Status {
              if constexpr (std::is_same_v<decltype(field), std::monostate>) {
                return ok_status();
              } else {
                return out.append_vec(d.*field);
              }
            },
            c.field));
      }
    }
    RPN_RETURN_IF_ERROR(append_extras(d));
    written += n;
    return ok_status();
  }

  // Closes the columns (flush order), the groups and the file, and renames it into place.
  Status finish() {
    if (!(written.episodes == total.episodes && written.steps == total.steps &&
          written.levels == total.levels && written.satisfied_rows == total.satisfied_rows &&
          written.dependency_rows == total.dependency_rows &&
          written.goal_atoms == total.goal_atoms &&
          (!crop_layout() || written.crops == total.crops))) {
      return Error{"fewer rows were appended than the file was sized for"};
    }
    close_columns();
    // Closed exactly once whatever the outcome (the id is released before the call).
    if (H5Fclose(file.release()) < 0) return write_failure("the file's metadata");
    RPN_RETURN_IF_ERROR(commit_atomic(tmp, path));
    finished = true;
    return ok_status();
  }

  void close_columns() {
    for (ColumnId id : flush_order()) col(id).ds.reset();
    for (auto& c : extra_cols) c.ds.reset();
    for (auto& g : groups) g.reset();
  }

  ~Impl() {
    if (finished) return;
    close_columns();
    file.reset();
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
  }
};

Result<std::unique_ptr<DatasetWriter>> DatasetWriter::create(const std::filesystem::path& path,
                                                             const DatasetInfo& info,
                                                             const DatasetSizes& total,
                                                             const std::vector<ExtraSpec>& extras,
                                                             const WriteOptions& options) {
  quiet_hdf5();
  std::unique_ptr<DatasetWriter> w(new DatasetWriter());
  w->impl_ = std::make_unique<Impl>();
  Impl& m = *w->impl_;
  m.path = path;
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  m.tmp = temp_path_for(path);
  m.info = info;
  m.total = total;
  m.extras = extras;
  Status st = m.open(options.compress);
  if (!st.ok()) return Error{fmt::format("{}: {}", path.string(), st.error().message)};
  return w;
}

DatasetWriter::DatasetWriter() = default;
DatasetWriter::~DatasetWriter() = default;

Status DatasetWriter::append(const Dataset& part) {
  quiet_hdf5();
  Status st = impl_->append(part);
  if (!st.ok()) return Error{fmt::format("{}: {}", impl_->path.string(), st.error().message)};
  return ok_status();
}

Status DatasetWriter::finish() {
  quiet_hdf5();
  Status st = impl_->finish();
  if (!st.ok()) return Error{fmt::format("{}: {}", impl_->path.string(), st.error().message)};
  return ok_status();
}

Status write_dataset(const std::filesystem::path& path, const Dataset& dataset,
                     const WriteOptions& options) {
  auto w =
      DatasetWriter::create(path, dataset.info, dataset.sizes(), dataset.extra_specs(), options);
  if (!w.ok()) return w.error();
  RPN_RETURN_IF_ERROR((*w)->append(dataset));
  return (*w)->finish();
}

}  // namespace rpn::data
