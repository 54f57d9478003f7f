#include "rpn/data/hdf5_reader.h"

#include <type_traits>
#include <variant>

#include "rpn/base/files.h"
#include "rpn/data/dataset_schema.h"

namespace rpn::data {

Result<Handle> Reader::open_group(const char* name) const {
  if (H5Lexists(file_, name, H5P_DEFAULT) <= 0) return error(fmt::format("no group '{}'", name));
  Handle g(H5Gopen2(file_, name, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) return error(fmt::format("cannot open group '{}'", name));
  return g;
}

Result<Handle> Reader::open_dataset(hid_t loc, const char* name, int rank, size_t elem_bytes,
                                    hid_t dapl, std::vector<hsize_t>* dims) const {
  if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) return error(fmt::format("no dataset '{}'", name));
  Handle ds(H5Dopen2(loc, name, dapl), H5Dclose);
  if (!ds.valid()) return error(fmt::format("cannot open dataset '{}'", name));
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int got = H5Sget_simple_extent_ndims(space.get());
  if (got != rank) return error(fmt::format("dataset '{}' has rank {}, want {}", name, got, rank));
  dims->assign(static_cast<size_t>(rank), 0);
  H5Sget_simple_extent_dims(space.get(), dims->data(), nullptr);
  hsize_t total = 1;
  for (hsize_t d : *dims) total *= d;
  if (total > (hsize_t{1} << 40) || total * elem_bytes > max_bytes_) {
    return error(fmt::format("dataset '{}' is implausibly large (corrupt file?)", name));
  }
  return ds;
}

Result<hid_t> Reader::attr(const char* name, Handle* h) const {
  if (H5Aexists(file_, name) <= 0) return error(fmt::format("no attribute '{}'", name));
  *h = Handle(H5Aopen(file_, name, H5P_DEFAULT), H5Aclose);
  if (!h->valid()) return error(fmt::format("cannot open attribute '{}'", name));
  return h->get();
}

Result<std::vector<int64_t>> Reader::attr_i64_vector(const char* name) const {
  Handle h;
  auto a = attr(name, &h);
  if (!a.ok()) return a.error();
  Handle space(H5Aget_space(h.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0 || n > 16) return error(fmt::format("attribute '{}' has a bad size", name));
  std::vector<int64_t> v(static_cast<size_t>(n));
  if (n > 0 && H5Aread(h.get(), H5T_NATIVE_INT64, v.data()) < 0) {
    return error(fmt::format("cannot read attribute '{}'", name));
  }
  return v;
}

Result<std::vector<std::string>> Reader::attr_strings(const char* name) const {
  Handle h;
  auto a = attr(name, &h);
  if (!a.ok()) return a.error();
  Handle ftype(H5Aget_type(h.get()), H5Tclose);
  if (H5Tget_class(ftype.get()) != H5T_STRING || H5Tis_variable_str(ftype.get()) != 0) {
    return error(fmt::format("attribute '{}' is not a fixed-length string", name));
  }
  const size_t width = H5Tget_size(ftype.get());
  Handle space(H5Aget_space(h.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0 || width == 0 || width > (1u << 20) || static_cast<size_t>(n) * width > (1u << 24)) {
    return error(fmt::format("attribute '{}' has a bad size", name));
  }
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), width);
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  // The file's character set (ours UTF-8; h5py's numpy bytes are ASCII): HDF5 converts
  // neither way, and the bytes are read as they are.
  H5Tset_cset(type.get(),
              H5Tget_cset(ftype.get()) == H5T_CSET_ASCII ? H5T_CSET_ASCII : H5T_CSET_UTF8);
  std::string buf(static_cast<size_t>(n) * width, '\0');
  if (n > 0 && H5Aread(h.get(), type.get(), buf.data()) < 0) {
    return error(fmt::format("cannot read attribute '{}'", name));
  }
  std::vector<std::string> out;
  for (hssize_t k = 0; k < n; ++k) {
    std::string x = buf.substr(static_cast<size_t>(k) * width, width);
    x.resize(std::min(x.size(), x.find('\0')));
    out.push_back(std::move(x));
  }
  return out;
}

Result<std::string> Reader::attr_string(const char* name) const {
  auto v = attr_strings(name);
  if (!v.ok()) return v.error();
  if (v->size() != 1) return error(fmt::format("attribute '{}' is not a single string", name));
  return (*v)[0];
}

namespace {

template <typename T>
Status take(Result<T> r, T* out) {
  if (!r.ok()) return r.error();
  *out = std::move(*r);
  return ok_status();
}

// One DatasetInfo attribute, typed by its field (dataset_schema.h).
struct InfoAttributeReader {
  const Reader& r;
  const char* name;
  DatasetInfo* info;
  Status operator()(int DatasetInfo::*f) const {
    static_assert(std::is_same_v<int, int32_t>);
    return take(r.attr_scalar<int32_t>(name), &(info->*f));
  }
  Status operator()(uint64_t DatasetInfo::*f) const {
    return take(r.attr_scalar<uint64_t>(name), &(info->*f));
  }
  Status operator()(std::string DatasetInfo::*f) const {
    return take(r.attr_string(name), &(info->*f));
  }
  Status operator()(std::vector<std::string> DatasetInfo::*f) const {
    return take(r.attr_strings(name), &(info->*f));
  }
  Status operator()(std::vector<int64_t> DatasetInfo::*f) const {
    return take(r.attr_i64_vector(name), &(info->*f));
  }
};

bool looks_like_hdf5(const std::filesystem::path& path) { return H5Fis_hdf5(path.c_str()) > 0; }

}  // namespace

Result<DatasetInfo> read_info(const Reader& r) {
  DatasetInfo info;
  const auto attributes = info_attributes();
  for (size_t k = 0; k < attributes.size(); ++k) {
    const InfoAttribute& a = attributes[k];
    RPN_RETURN_IF_ERROR(std::visit(InfoAttributeReader{r, a.name, &info}, a.field));
    // The first attribute is the format version: nothing else is read from an unknown format.
    if (k == 0 && (info.format_version < kOldestReadableFormatVersion ||
                   info.format_version > kFormatVersion)) {
      return r.error(fmt::format("format version {} is not supported (this build reads {} to {})",
                                 info.format_version, kOldestReadableFormatVersion,
                                 kFormatVersion));
    }
  }
  if (info.num_objects <= 0 || info.num_entities < info.num_objects || info.num_predicates <= 0 ||
      info.num_entities > (1 << 20) || info.num_predicates > 64) {
    return r.error("bad N, E or P attributes");
  }
  for (int64_t x : info.observation_shape) {
    if (x <= 0 || x > (1 << 20)) return r.error("bad observation_shape attribute");
  }
  if (info.done_action < 0 || info.done_action >= static_cast<int>(info.action_names.size())) {
    return r.error("done_action is not an action index");
  }
  return info;
}

Result<DatasetSizes> read_sizes(const Reader& r) {
  DatasetSizes z;
  for (const SizeAttribute& a : size_attributes()) {
    if (a.layout != Layout::kAny) continue;  // num_crops: read with the crop table
    RPN_RETURN_IF_ERROR(take(r.attr_scalar<int64_t>(a.name), &(z.*a.field)));
  }
  if (z.episodes < 0 || z.steps < z.episodes || z.levels < z.steps || z.satisfied_rows < 0 ||
      z.dependency_rows < 0 || z.goal_atoms < 0) {
    return r.error("bad size attributes");
  }
  return z;
}

Status check_offsets(const Reader& r, const std::string& name, const std::vector<int64_t>& off,
                     int64_t total) {
  if (off.empty() || off.front() != 0 || off.back() != total ||
      !std::is_sorted(off.begin(), off.end())) {
    return r.error(fmt::format("offset table '{}' is inconsistent", name));
  }
  return ok_status();
}

uint64_t file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  return ec ? 0 : static_cast<uint64_t>(n);
}

Result<Handle> open_for_read(const std::filesystem::path& path) {
  quiet_hdf5();
  RPN_RETURN_IF_ERROR(check_input_file(path));
  if (!looks_like_hdf5(path)) {
    return Error{
        fmt::format("{}: not an HDF5 dataset file (corrupt or truncated?)", path.string())};
  }
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) {
    return Error{fmt::format("{}: cannot open (corrupt or truncated file)", path.string())};
  }
  return file;
}

}  // namespace rpn::data
