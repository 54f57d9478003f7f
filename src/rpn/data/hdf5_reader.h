#pragma once
// Reading primitives of the dataset reader (internal to rpn_data): typed root attributes and
// whole arrays, every allocation bounded by the file's size, every failure one line naming the
// file (docs/decisions.md D-10); the root attributes of dataset_schema.h read and validated.

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/data/dataset.h"
#include "rpn/data/hdf5_handles.h"

namespace rpn::data {

class Reader {
 public:
  // `file_bytes` bounds what a dataset may decompress to (deflate expands at most ~1032x), so a
  // corrupt size field fails cleanly instead of exhausting memory.
  Reader(hid_t file, std::string what, uint64_t file_bytes)
      : file_(file), what_(std::move(what)), max_bytes_(std::max<uint64_t>(file_bytes, 1) * 1100) {}

  Error error(const std::string& msg) const { return Error{fmt::format("{}: {}", what_, msg)}; }
  uint64_t max_bytes() const { return max_bytes_; }

  Result<Handle> open_group(const char* name) const;

  // Opens dataset `name` of `loc` with access properties `dapl`, checks its rank and that its
  // elements (of elem_bytes each) fit the bound; its dims go to *dims.
  Result<Handle> open_dataset(hid_t loc, const char* name, int rank, size_t elem_bytes, hid_t dapl,
                              std::vector<hsize_t>* dims) const;

  // Reads a dataset of the expected rank into *out (reusing its capacity); dims go to *dims.
  template <typename T>
  Status array(hid_t loc, const char* name, int rank, std::vector<hsize_t>* dims,
               std::vector<T>* out) const {
    auto ds = open_dataset(loc, name, rank, sizeof(T), H5P_DEFAULT, dims);
    if (!ds.ok()) return ds.error();
    hsize_t total = 1;
    for (hsize_t d : *dims) total *= d;
    out->resize(static_cast<size_t>(total));
    if (total > 0 &&
        H5Dread(ds->get(), mem_type_of<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out->data()) < 0) {
      return error(fmt::format("cannot read dataset '{}' (corrupt or truncated file)", name));
    }
    return ok_status();
  }

  Result<hid_t> attr(const char* name, Handle* h) const;
  template <typename T>
  Result<T> attr_scalar(const char* name) const {
    Handle h;
    auto a = attr(name, &h);
    if (!a.ok()) return a.error();
    T v{};
    if (H5Aread(h.get(), mem_type_of<T>(), &v) < 0) {
      return error(fmt::format("cannot read attribute '{}'", name));
    }
    return v;
  }
  Result<std::vector<int64_t>> attr_i64_vector(const char* name) const;
  Result<std::vector<std::string>> attr_strings(const char* name) const;
  Result<std::string> attr_string(const char* name) const;

 private:
  hid_t file_;
  std::string what_;
  uint64_t max_bytes_;
};

// The root attributes (dataset_schema.h), validated: a supported format version, plausible N, E,
// P and observation shape, done_action an action index; non-negative, consistent sizes.
Result<DatasetInfo> read_info(const Reader& r);
Result<DatasetSizes> read_sizes(const Reader& r);

// An offset table: n + 1 entries, starting at 0, non-decreasing, ending at `total`.
Status check_offsets(const Reader& r, const std::string& name, const std::vector<int64_t>& off,
                     int64_t total);

// The file opened read-only (errors: missing, not HDF5, unreadable), and its size in bytes.
Result<Handle> open_for_read(const std::filesystem::path& path);
uint64_t file_bytes(const std::filesystem::path& path);

}  // namespace rpn::data
