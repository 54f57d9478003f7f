#include "rpn/data/dataset.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <utility>

#include "rpn/base/check.h"
#include "rpn/base/files.h"
#include "rpn/base/hash.h"

namespace rpn::data {

// ---------------------------------------------------------------------------------------------
// Dataset in memory

int64_t DatasetInfo::observation_size() const {
  int64_t n = 1;
  for (int64_t d : observation_shape) n *= d;
  return n;
}

namespace {

size_t u(int64_t v) { return static_cast<size_t>(v); }

}  // namespace

std::span<const uint8_t> Dataset::observation_of(int64_t i) const {
  const size_t n = u(info.observation_size());
  return {observation.data() + u(i) * n, n};
}

std::span<const uint8_t> Dataset::symbolic_of(int64_t i) const {
  const size_t n = u(info.num_cells());
  return {symbolic.data() + u(i) * n, n};
}

std::span<const uint8_t> Dataset::goal_of(int64_t i, int level) const {
  const size_t n = u(info.num_cells());
  return {goal.data() + u(level_offset[u(i)] + level) * n, n};
}

std::span<const uint8_t> Dataset::goal_mask_of(int64_t i, int level) const {
  const size_t n = u(info.num_cells());
  return {goal_mask.data() + u(level_offset[u(i)] + level) * n, n};
}

std::span<const uint8_t> Dataset::focus_of(int64_t i, int level) const {
  const size_t n = u(info.num_cells());
  return {focus.data() + u(level_offset[u(i)] + level) * n, n};
}

bool Dataset::reachable_of(int64_t i, int level) const {
  return reachable[u(level_offset[u(i)] + level)] != 0;
}

int64_t Dataset::num_satisfied_rows(int64_t i) const {
  return satisfied_offset[u(i) + 1] - satisfied_offset[u(i)];
}

int64_t Dataset::num_dependency_rows(int64_t i) const {
  return dependency_offset[u(i) + 1] - dependency_offset[u(i)];
}

std::span<const int32_t> Dataset::satisfied_row(int64_t i, int64_t r) const {
  const size_t w = u(info.satisfied_width());
  return {satisfied.data() + u(satisfied_offset[u(i)] + r) * w, w};
}

std::span<const int32_t> Dataset::dependency_row(int64_t i, int64_t r) const {
  const size_t w = u(info.dependency_width());
  return {dependency.data() + u(dependency_offset[u(i)] + r) * w, w};
}

int64_t Dataset::episode_of(int64_t i) const {
  auto it = std::upper_bound(episode_offset.begin(), episode_offset.end(), i);
  return static_cast<int64_t>(it - episode_offset.begin()) - 1;
}

bool Dataset::is_last_step(int64_t i) const {
  return episode_offset[u(episode_of(i)) + 1] == i + 1;
}

std::vector<int64_t> Dataset::trainable_steps() const {
  std::vector<int64_t> out;
  out.reserve(u(num_steps() - num_episodes()));
  for (int64_t e = 0; e < num_episodes(); ++e) {
    for (int64_t i = episode_offset[u(e)]; i + 1 < episode_offset[u(e) + 1]; ++i) out.push_back(i);
  }
  return out;
}

void Dataset::clear() {
  episode_offset.assign(1, 0);
  goal_offset.assign(1, 0);
  level_offset.assign(1, 0);
  satisfied_offset.assign(1, 0);
  dependency_offset.assign(1, 0);
  for (auto* v :
       {&episode_index, &episode_rejected, &goal_atoms, &action, &satisfied, &dependency}) {
    v->clear();
  }
  episode_seed.clear();
  for (auto* v : {&observation, &symbolic, &goal, &goal_mask, &focus, &reachable}) v->clear();
  for (auto& x : extras) x.data.clear();
}

void Dataset::append(const Episode& ep) {
  const size_t cells = u(info.num_cells());
  RPN_CHECK(ep.observation_shape == info.observation_shape,
            "episode observation shape differs from the dataset's");
  RPN_CHECK(!ep.steps.empty(), "an episode has at least its done step");
  // Extras: fixed by the first step ever appended.
  if (num_steps() == 0) {
    const auto& first = ep.steps.front().extras;
    extras.resize(first.size());
    for (size_t k = 0; k < first.size(); ++k) {
      extras[k].name = first[k].name;
      extras[k].shape = first[k].shape;
      extras[k].data.clear();
    }
  }
  episode_seed.push_back(ep.seed);
  episode_index.push_back(ep.index);
  episode_rejected.push_back(ep.rejected);
  for (const auto& a : ep.goal) {
    goal_atoms.insert(goal_atoms.end(), {a.entity, a.predicate, a.value ? 1 : 0});
  }
  goal_offset.push_back(static_cast<int64_t>(goal_atoms.size() / 3));
  for (const Step& s : ep.steps) {
    RPN_CHECK(s.observation.size() == u(info.observation_size()), "observation size {}",
              s.observation.size());
    RPN_CHECK(s.symbolic.size() == cells, "symbolic size {}", s.symbolic.size());
    RPN_CHECK(s.extras.size() == extras.size(), "extras count differs between steps");
    const StepLabels& l = s.labels;
    RPN_CHECK(l.goal.size() == u(l.num_levels) * cells && l.goal_mask.size() == l.goal.size() &&
                  l.focus.size() == l.goal.size() && l.reachable.size() == u(l.num_levels),
              "label level arrays do not match num_levels {}", l.num_levels);
    RPN_CHECK(l.satisfied.size() % u(info.satisfied_width()) == 0, "satisfied row width");
    RPN_CHECK(l.dependency.size() % u(info.dependency_width()) == 0, "dependency row width");
    action.push_back(s.action);
    observation.insert(observation.end(), s.observation.begin(), s.observation.end());
    symbolic.insert(symbolic.end(), s.symbolic.begin(), s.symbolic.end());
    goal.insert(goal.end(), l.goal.begin(), l.goal.end());
    goal_mask.insert(goal_mask.end(), l.goal_mask.begin(), l.goal_mask.end());
    focus.insert(focus.end(), l.focus.begin(), l.focus.end());
    reachable.insert(reachable.end(), l.reachable.begin(), l.reachable.end());
    level_offset.push_back(static_cast<int64_t>(reachable.size()));
    satisfied.insert(satisfied.end(), l.satisfied.begin(), l.satisfied.end());
    satisfied_offset.push_back(static_cast<int64_t>(satisfied.size() / u(info.satisfied_width())));
    dependency.insert(dependency.end(), l.dependency.begin(), l.dependency.end());
    dependency_offset.push_back(
        static_cast<int64_t>(dependency.size() / u(info.dependency_width())));
    for (size_t k = 0; k < extras.size(); ++k) {
      RPN_CHECK(s.extras[k].name == extras[k].name && s.extras[k].shape == extras[k].shape,
                "extra '{}' differs between steps", s.extras[k].name);
      extras[k].data.insert(extras[k].data.end(), s.extras[k].data.begin(), s.extras[k].data.end());
    }
  }
  episode_offset.push_back(num_steps());
}

namespace {

template <typename T>
void append_vec(std::vector<T>& dst, const std::vector<T>& src) {
  dst.insert(dst.end(), src.begin(), src.end());
}

// dst (n + 1 offsets, last = total) += src offsets shifted by dst's total.
void append_offsets(std::vector<int64_t>& dst, const std::vector<int64_t>& src) {
  const int64_t base = dst.back();
  for (size_t k = 1; k < src.size(); ++k) dst.push_back(base + src[k]);
}

}  // namespace

Status Dataset::append(const Dataset& other) {
  DatasetInfo a = info, b = other.info;
  a.generator_config = b.generator_config = "";
  if (!(a == b)) {
    return Error{fmt::format("datasets differ in task, domain, shapes or provenance ('{}' vs '{}')",
                             info.task, other.info.task)};
  }
  if (num_steps() > 0 && other.num_steps() > 0) {
    bool same = extras.size() == other.extras.size();
    for (size_t k = 0; same && k < extras.size(); ++k) {
      same = extras[k].name == other.extras[k].name && extras[k].shape == other.extras[k].shape;
    }
    if (!same) return Error{"datasets differ in their extra arrays"};
  } else if (num_steps() == 0) {
    extras.clear();
    for (const auto& x : other.extras) extras.push_back({x.name, x.shape, {}});
  }
  append_offsets(episode_offset, other.episode_offset);
  append_vec(episode_seed, other.episode_seed);
  append_vec(episode_index, other.episode_index);
  append_vec(episode_rejected, other.episode_rejected);
  append_offsets(goal_offset, other.goal_offset);
  append_vec(goal_atoms, other.goal_atoms);
  append_vec(action, other.action);
  append_vec(observation, other.observation);
  append_vec(symbolic, other.symbolic);
  append_offsets(level_offset, other.level_offset);
  append_vec(goal, other.goal);
  append_vec(goal_mask, other.goal_mask);
  append_vec(focus, other.focus);
  append_vec(reachable, other.reachable);
  append_offsets(satisfied_offset, other.satisfied_offset);
  append_vec(satisfied, other.satisfied);
  append_offsets(dependency_offset, other.dependency_offset);
  append_vec(dependency, other.dependency);
  for (size_t k = 0; k < other.extras.size(); ++k) append_vec(extras[k].data, other.extras[k].data);
  return ok_status();
}

Episode Dataset::episode(int64_t e) const {
  Episode ep;
  ep.task = info.task;
  ep.seed = episode_seed[u(e)];
  ep.index = episode_index[u(e)];
  ep.rejected = episode_rejected[u(e)];
  ep.observation_shape = info.observation_shape;
  for (int64_t g = goal_offset[u(e)]; g < goal_offset[u(e) + 1]; ++g) {
    ep.goal.push_back(
        {goal_atoms[u(3 * g)], goal_atoms[u(3 * g + 1)], goal_atoms[u(3 * g + 2)] != 0});
  }
  const size_t cells = u(info.num_cells());
  for (int64_t i = episode_offset[u(e)]; i < episode_offset[u(e) + 1]; ++i) {
    Step s;
    s.action = action[u(i)];
    auto obs = observation_of(i);
    s.observation.assign(obs.begin(), obs.end());
    auto sym = symbolic_of(i);
    s.symbolic.assign(sym.begin(), sym.end());
    for (const auto& x : extras) {
      int64_t n = 1;
      for (int64_t d : x.shape) n *= d;
      envs::NamedArray a;
      a.name = x.name;
      a.shape = x.shape;
      a.data.assign(x.data.begin() + static_cast<std::ptrdiff_t>(u(i) * u(n)),
                    x.data.begin() + static_cast<std::ptrdiff_t>(u(i + 1) * u(n)));
      s.extras.push_back(std::move(a));
    }
    StepLabels& l = s.labels;
    l.num_levels = num_levels(i);
    const size_t l0 = u(level_offset[u(i)]), l1 = u(level_offset[u(i) + 1]);
    l.goal.assign(goal.begin() + static_cast<std::ptrdiff_t>(l0 * cells),
                  goal.begin() + static_cast<std::ptrdiff_t>(l1 * cells));
    l.goal_mask.assign(goal_mask.begin() + static_cast<std::ptrdiff_t>(l0 * cells),
                       goal_mask.begin() + static_cast<std::ptrdiff_t>(l1 * cells));
    l.focus.assign(focus.begin() + static_cast<std::ptrdiff_t>(l0 * cells),
                   focus.begin() + static_cast<std::ptrdiff_t>(l1 * cells));
    l.reachable.assign(reachable.begin() + static_cast<std::ptrdiff_t>(l0),
                       reachable.begin() + static_cast<std::ptrdiff_t>(l1));
    const size_t sw = u(info.satisfied_width()), dw = u(info.dependency_width());
    l.satisfied.assign(
        satisfied.begin() + static_cast<std::ptrdiff_t>(u(satisfied_offset[u(i)]) * sw),
        satisfied.begin() + static_cast<std::ptrdiff_t>(u(satisfied_offset[u(i) + 1]) * sw));
    l.dependency.assign(
        dependency.begin() + static_cast<std::ptrdiff_t>(u(dependency_offset[u(i)]) * dw),
        dependency.begin() + static_cast<std::ptrdiff_t>(u(dependency_offset[u(i) + 1]) * dw));
    ep.steps.push_back(std::move(s));
  }
  return ep;
}

// ---------------------------------------------------------------------------------------------
// HDF5

namespace {

// HDF5 keeps an error stack per thread; automatic printing is switched off on every entry.
void quiet_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

// An owned HDF5 id, closed with the function matching its kind.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = std::exchange(o.id_, -1);
    close_ = o.close_;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && close_ != nullptr) close_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  hid_t release() { return std::exchange(id_, -1); }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

template <typename T>
struct H5Types;
template <>
struct H5Types<uint8_t> {
  static hid_t mem() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
};
template <>
struct H5Types<int32_t> {
  static hid_t mem() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
};
template <>
struct H5Types<int64_t> {
  static hid_t mem() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
};
template <>
struct H5Types<uint64_t> {
  static hid_t mem() { return H5T_NATIVE_UINT64; }
  static hid_t file() { return H5T_STD_U64LE; }
};
template <>
struct H5Types<float> {
  static hid_t mem() { return H5T_NATIVE_FLOAT; }
  static hid_t file() { return H5T_IEEE_F32LE; }
};

// ----- writing

constexpr int kDeflateLevel = 1;
constexpr size_t kChunkBytes = size_t{512} << 10;
constexpr size_t kChunkCacheBytes = size_t{4} << 20;

// Extras stored as uint8 (by name; every other extra is float32). Values must fit.
bool extra_is_u8(const std::string& name) { return name == "grid_state"; }

Handle make_group(hid_t loc, const char* name) {
  Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  H5Pset_obj_track_times(gcpl.get(), 0);
  return Handle(H5Gcreate2(loc, name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
}

template <typename T>
Status attr_scalar(hid_t loc, const char* name, T value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(loc, name, H5Types<T>::file(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!a.valid() || H5Awrite(a.get(), H5Types<T>::mem(), &value) < 0) {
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

// One on-disk array of fixed total size, filled by successive row appends.
struct Column {
  std::string name;
  Handle ds;
  hid_t mem_type = -1;
  std::vector<hsize_t> dims;  // total dims; dims[0] = rows
  hsize_t row_elems = 1;      // elements per row
  hsize_t cursor = 0;         // rows written so far

  // Creates the dataset: contiguous when uncompressed, else chunked along rows and deflated.
  Status create(hid_t loc, const char* ds_name, hid_t file_type, hid_t mtype, size_t elem_bytes,
                std::vector<hsize_t> total_dims, bool compress) {
    name = ds_name;
    mem_type = mtype;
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
    ds = Handle(
        H5Dcreate2(loc, ds_name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), dapl.get()),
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
      return Error{fmt::format("cannot write dataset '{}' (disk full?)", name)};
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
  bool full() const { return cursor == dims[0]; }
};

template <typename T>
Status make_column(Column* c, hid_t loc, const char* name, std::vector<hsize_t> dims,
                   bool compress) {
  return c->create(loc, name, H5Types<T>::file(), H5Types<T>::mem(), sizeof(T), std::move(dims),
                   compress);
}

}  // namespace

DatasetSizes& DatasetSizes::operator+=(const DatasetSizes& o) {
  episodes += o.episodes;
  steps += o.steps;
  levels += o.levels;
  satisfied_rows += o.satisfied_rows;
  dependency_rows += o.dependency_rows;
  goal_atoms += o.goal_atoms;
  return *this;
}

DatasetSizes Dataset::sizes() const {
  DatasetSizes s;
  s.episodes = num_episodes();
  s.steps = num_steps();
  s.levels = num_levels_total();
  s.satisfied_rows = satisfied_offset.back();
  s.dependency_rows = dependency_offset.back();
  s.goal_atoms = goal_offset.back();
  return s;
}

std::vector<ExtraSpec> Dataset::extra_specs() const {
  std::vector<ExtraSpec> out;
  for (const auto& x : extras) out.push_back({x.name, x.shape});
  return out;
}

struct DatasetWriter::Impl {
  std::filesystem::path path, tmp;
  DatasetInfo info;
  DatasetSizes total, written;
  std::vector<ExtraSpec> extras;
  Handle file;
  Handle groups[5];
  Column step_offset, seed, index, rejected, goal_offset, goal_atoms;
  Column action, observation, symbolic, level_offset, satisfied_offset, dependency_offset;
  Column goal, goal_mask, focus, reachable, satisfied, dependency;
  std::vector<Column> extra_cols;
  bool finished = false;

  Status open(bool compress) {
    Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    H5Pset_obj_track_times(fcpl.get(), 0);
    // HDF5 1.8+ file format: every metadata block carries a checksum, so a corrupt file is
    // reported instead of misread (readers: HDF5 >= 1.10, h5py 3).
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110);
    file = Handle(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
    if (!file.valid()) return Error{"cannot create file"};
    const hid_t root = file.get();
    RPN_RETURN_IF_ERROR(attr_scalar<int32_t>(root, "format_version", info.format_version));
    RPN_RETURN_IF_ERROR(attr_string(root, "task", info.task));
    RPN_RETURN_IF_ERROR(attr_string(root, "domain", info.domain));
    RPN_RETURN_IF_ERROR(attr_scalar<int32_t>(root, "N", info.num_objects));
    RPN_RETURN_IF_ERROR(attr_scalar<int32_t>(root, "E", info.num_entities));
    RPN_RETURN_IF_ERROR(attr_scalar<int32_t>(root, "P", info.num_predicates));
    RPN_RETURN_IF_ERROR(attr_i64_vector(root, "observation_shape", info.observation_shape));
    RPN_RETURN_IF_ERROR(attr_strings(root, "action_names", info.action_names, false));
    RPN_RETURN_IF_ERROR(attr_scalar<int32_t>(root, "done_action", info.done_action));
    RPN_RETURN_IF_ERROR(attr_scalar<uint64_t>(root, "seed", info.seed));
    RPN_RETURN_IF_ERROR(attr_string(root, "generator_config", info.generator_config));
    RPN_RETURN_IF_ERROR(attr_string(root, "git_revision", info.git_revision));
    RPN_RETURN_IF_ERROR(attr_scalar<int64_t>(root, "num_episodes", total.episodes));
    RPN_RETURN_IF_ERROR(attr_scalar<int64_t>(root, "num_steps", total.steps));
    RPN_RETURN_IF_ERROR(attr_scalar<int64_t>(root, "num_levels", total.levels));
    RPN_RETURN_IF_ERROR(attr_scalar<int64_t>(root, "num_satisfied_rows", total.satisfied_rows));
    RPN_RETURN_IF_ERROR(attr_scalar<int64_t>(root, "num_dependency_rows", total.dependency_rows));
    RPN_RETURN_IF_ERROR(attr_scalar<int64_t>(root, "num_goal_atoms", total.goal_atoms));

    const hsize_t NE = static_cast<hsize_t>(total.episodes), S = static_cast<hsize_t>(total.steps);
    const hsize_t TL = static_cast<hsize_t>(total.levels);
    const hsize_t E = static_cast<hsize_t>(info.num_entities);
    const hsize_t P = static_cast<hsize_t>(info.num_predicates);
    const bool z = compress;
    groups[0] = make_group(root, "episodes");
    const hid_t e = groups[0].get();
    RPN_RETURN_IF_ERROR(make_column<int64_t>(&step_offset, e, "step_offset", {NE + 1}, z));
    RPN_RETURN_IF_ERROR(make_column<uint64_t>(&seed, e, "seed", {NE}, z));
    RPN_RETURN_IF_ERROR(make_column<int32_t>(&index, e, "index", {NE}, z));
    RPN_RETURN_IF_ERROR(make_column<int32_t>(&rejected, e, "rejected", {NE}, z));
    RPN_RETURN_IF_ERROR(make_column<int64_t>(&goal_offset, e, "goal_offset", {NE + 1}, z));
    RPN_RETURN_IF_ERROR(make_column<int32_t>(&goal_atoms, e, "goal_atoms",
                                             {static_cast<hsize_t>(total.goal_atoms), 3}, z));
    groups[1] = make_group(root, "steps");
    const hid_t s = groups[1].get();
    RPN_RETURN_IF_ERROR(make_column<int32_t>(&action, s, "action", {S}, z));
    std::vector<hsize_t> obs_dims{S};
    for (int64_t x : info.observation_shape) obs_dims.push_back(static_cast<hsize_t>(x));
    RPN_RETURN_IF_ERROR(make_column<uint8_t>(&observation, s, "observation", obs_dims, z));
    RPN_RETURN_IF_ERROR(make_column<uint8_t>(&symbolic, s, "symbolic", {S, E, P}, z));
    RPN_RETURN_IF_ERROR(make_column<int64_t>(&level_offset, s, "level_offset", {S + 1}, z));
    RPN_RETURN_IF_ERROR(make_column<int64_t>(&satisfied_offset, s, "satisfied_offset", {S + 1}, z));
    RPN_RETURN_IF_ERROR(
        make_column<int64_t>(&dependency_offset, s, "dependency_offset", {S + 1}, z));
    groups[2] = make_group(root, "levels");
    const hid_t l = groups[2].get();
    RPN_RETURN_IF_ERROR(make_column<uint8_t>(&goal, l, "goal", {TL, E, P}, z));
    RPN_RETURN_IF_ERROR(make_column<uint8_t>(&goal_mask, l, "goal_mask", {TL, E, P}, z));
    RPN_RETURN_IF_ERROR(make_column<uint8_t>(&focus, l, "focus", {TL, E, P}, z));
    RPN_RETURN_IF_ERROR(make_column<uint8_t>(&reachable, l, "reachable", {TL}, z));
    groups[3] = make_group(root, "labels");
    const hid_t lab = groups[3].get();
    RPN_RETURN_IF_ERROR(make_column<int32_t>(
        &satisfied, lab, "satisfied",
        {static_cast<hsize_t>(total.satisfied_rows), static_cast<hsize_t>(info.satisfied_width())},
        z));
    RPN_RETURN_IF_ERROR(make_column<int32_t>(&dependency, lab, "dependency",
                                             {static_cast<hsize_t>(total.dependency_rows),
                                              static_cast<hsize_t>(info.dependency_width())},
                                             z));
    groups[4] = make_group(root, "extras");
    extra_cols.resize(extras.size());
    for (size_t k = 0; k < extras.size(); ++k) {
      std::vector<hsize_t> dims{S};
      for (int64_t v : extras[k].shape) dims.push_back(static_cast<hsize_t>(v));
      if (extra_is_u8(extras[k].name)) {
        RPN_RETURN_IF_ERROR(
            make_column<uint8_t>(&extra_cols[k], groups[4].get(), extras[k].name.c_str(), dims, z));
      } else {
        RPN_RETURN_IF_ERROR(
            make_column<float>(&extra_cols[k], groups[4].get(), extras[k].name.c_str(), dims, z));
      }
    }
    // The offset tables start with 0.
    const std::vector<int64_t> zero{0};
    for (Column* c :
         {&step_offset, &goal_offset, &level_offset, &satisfied_offset, &dependency_offset}) {
      RPN_RETURN_IF_ERROR(c->append_offsets(zero, 0, true));
    }
    return ok_status();
  }

  Status append(const Dataset& d) {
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
    const DatasetSizes n = d.sizes();
    RPN_RETURN_IF_ERROR(step_offset.append_offsets(d.episode_offset, written.steps, false));
    RPN_RETURN_IF_ERROR(seed.append_vec(d.episode_seed));
    RPN_RETURN_IF_ERROR(index.append_vec(d.episode_index));
    RPN_RETURN_IF_ERROR(rejected.append_vec(d.episode_rejected));
    RPN_RETURN_IF_ERROR(goal_offset.append_offsets(d.goal_offset, written.goal_atoms, false));
    RPN_RETURN_IF_ERROR(goal_atoms.append_vec(d.goal_atoms));
    RPN_RETURN_IF_ERROR(action.append_vec(d.action));
    RPN_RETURN_IF_ERROR(observation.append_vec(d.observation));
    RPN_RETURN_IF_ERROR(symbolic.append_vec(d.symbolic));
    RPN_RETURN_IF_ERROR(level_offset.append_offsets(d.level_offset, written.levels, false));
    RPN_RETURN_IF_ERROR(
        satisfied_offset.append_offsets(d.satisfied_offset, written.satisfied_rows, false));
    RPN_RETURN_IF_ERROR(
        dependency_offset.append_offsets(d.dependency_offset, written.dependency_rows, false));
    RPN_RETURN_IF_ERROR(goal.append_vec(d.goal));
    RPN_RETURN_IF_ERROR(goal_mask.append_vec(d.goal_mask));
    RPN_RETURN_IF_ERROR(focus.append_vec(d.focus));
    RPN_RETURN_IF_ERROR(reachable.append_vec(d.reachable));
    RPN_RETURN_IF_ERROR(satisfied.append_vec(d.satisfied));
    RPN_RETURN_IF_ERROR(dependency.append_vec(d.dependency));
    for (size_t k = 0; k < extra_cols.size() && d.num_steps() > 0; ++k) {
      const auto& v = d.extras[k].data;
      if (extra_is_u8(extras[k].name)) {
        std::vector<uint8_t> bytes(v.size());
        for (size_t q = 0; q < v.size(); ++q) {
          if (!(v[q] >= 0.0f && v[q] <= 255.0f && std::floor(v[q]) == v[q])) {
            return Error{
                fmt::format("extra '{}' value {} does not fit uint8", extras[k].name, v[q])};
          }
          bytes[q] = static_cast<uint8_t>(v[q]);
        }
        RPN_RETURN_IF_ERROR(extra_cols[k].append_vec(bytes));
      } else {
        RPN_RETURN_IF_ERROR(extra_cols[k].append_vec(v));
      }
    }
    written += n;
    return ok_status();
  }

  Status finish() {
    if (!(written.episodes == total.episodes && written.steps == total.steps &&
          written.levels == total.levels && written.satisfied_rows == total.satisfied_rows &&
          written.dependency_rows == total.dependency_rows &&
          written.goal_atoms == total.goal_atoms)) {
      return Error{"fewer rows were appended than the file was sized for"};
    }
    for (Column* c : all_columns()) c->ds.reset();
    for (auto& g : groups) g.reset();
    if (H5Fclose(file.release()) < 0) return Error{"cannot finish writing (disk full?)"};
    RPN_RETURN_IF_ERROR(commit_atomic(tmp, path));
    finished = true;
    return ok_status();
  }

  std::vector<Column*> all_columns() {
    std::vector<Column*> v = {
        &step_offset, &seed,        &index,    &rejected,     &goal_offset,      &goal_atoms,
        &action,      &observation, &symbolic, &level_offset, &satisfied_offset, &dependency_offset,
        &goal,        &goal_mask,   &focus,    &reachable,    &satisfied,        &dependency};
    for (auto& c : extra_cols) v.push_back(&c);
    return v;
  }

  ~Impl() {
    if (finished) return;
    for (Column* c : all_columns()) c->ds.reset();
    for (auto& g : groups) g.reset();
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

namespace {

// ----- reading

class Reader {
 public:
  // `file_bytes` bounds what a dataset may decompress to (deflate expands at most ~1032x), so a
  // corrupt size field fails cleanly instead of exhausting memory.
  Reader(hid_t file, std::string what, uint64_t file_bytes)
      : file_(file), what_(std::move(what)), max_bytes_(std::max<uint64_t>(file_bytes, 1) * 1100) {}

  Error error(const std::string& msg) const { return Error{fmt::format("{}: {}", what_, msg)}; }

  Result<Handle> open_group(const char* name) const {
    if (H5Lexists(file_, name, H5P_DEFAULT) <= 0) return error(fmt::format("no group '{}'", name));
    Handle g(H5Gopen2(file_, name, H5P_DEFAULT), H5Gclose);
    if (!g.valid()) return error(fmt::format("cannot open group '{}'", name));
    return g;
  }

  // Reads a dataset of the expected rank into *out (reusing its capacity); dims go to *dims.
  template <typename T>
  Status array(hid_t loc, const char* name, int rank, std::vector<hsize_t>* dims,
               std::vector<T>* out) const {
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) return error(fmt::format("no dataset '{}'", name));
    Handle ds(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
    if (!ds.valid()) return error(fmt::format("cannot open dataset '{}'", name));
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    const int r = H5Sget_simple_extent_ndims(space.get());
    if (r != rank) return error(fmt::format("dataset '{}' has rank {}, want {}", name, r, rank));
    dims->assign(static_cast<size_t>(rank), 0);
    H5Sget_simple_extent_dims(space.get(), dims->data(), nullptr);
    hsize_t total = 1;
    for (hsize_t d : *dims) total *= d;
    if (total > (hsize_t{1} << 40) || total * sizeof(T) > max_bytes_) {
      return error(fmt::format("dataset '{}' is implausibly large (corrupt file?)", name));
    }
    out->resize(static_cast<size_t>(total));
    if (total > 0 &&
        H5Dread(ds.get(), H5Types<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out->data()) < 0) {
      return error(fmt::format("cannot read dataset '{}' (corrupt or truncated file)", name));
    }
    return ok_status();
  }
  template <typename T>
  Status vector(hid_t loc, const char* name, hsize_t want, std::vector<T>* out) const {
    std::vector<hsize_t> dims;
    RPN_RETURN_IF_ERROR(array<T>(loc, name, 1, &dims, out));
    if (dims[0] != want) {
      return error(fmt::format("dataset '{}' has {} entries, want {}", name, dims[0], want));
    }
    return ok_status();
  }

  Result<hid_t> attr(const char* name, Handle* h) const {
    if (H5Aexists(file_, name) <= 0) return error(fmt::format("no attribute '{}'", name));
    *h = Handle(H5Aopen(file_, name, H5P_DEFAULT), H5Aclose);
    if (!h->valid()) return error(fmt::format("cannot open attribute '{}'", name));
    return h->get();
  }
  template <typename T>
  Result<T> attr_scalar(const char* name) const {
    Handle h;
    auto a = attr(name, &h);
    if (!a.ok()) return a.error();
    T v{};
    if (H5Aread(h.get(), H5Types<T>::mem(), &v) < 0) {
      return error(fmt::format("cannot read attribute '{}'", name));
    }
    return v;
  }
  Result<std::vector<int64_t>> attr_i64_vector(const char* name) const {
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
  Result<std::vector<std::string>> attr_strings(const char* name) const {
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
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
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
  Result<std::string> attr_string(const char* name) const {
    auto v = attr_strings(name);
    if (!v.ok()) return v.error();
    if (v->size() != 1) return error(fmt::format("attribute '{}' is not a single string", name));
    return (*v)[0];
  }

 private:
  hid_t file_;
  std::string what_;
  uint64_t max_bytes_;
};

template <typename T>
Status take(Result<T> r, T* out) {
  if (!r.ok()) return r.error();
  *out = std::move(*r);
  return ok_status();
}

Result<DatasetInfo> read_info(const Reader& r) {
  DatasetInfo info;
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int32_t>("format_version"), &info.format_version));
  if (info.format_version != kFormatVersion) {
    return r.error(fmt::format("format version {} is not supported (this build reads {})",
                               info.format_version, kFormatVersion));
  }
  RPN_RETURN_IF_ERROR(take(r.attr_string("task"), &info.task));
  RPN_RETURN_IF_ERROR(take(r.attr_string("domain"), &info.domain));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int32_t>("N"), &info.num_objects));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int32_t>("E"), &info.num_entities));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int32_t>("P"), &info.num_predicates));
  RPN_RETURN_IF_ERROR(take(r.attr_i64_vector("observation_shape"), &info.observation_shape));
  RPN_RETURN_IF_ERROR(take(r.attr_strings("action_names"), &info.action_names));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int32_t>("done_action"), &info.done_action));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<uint64_t>("seed"), &info.seed));
  RPN_RETURN_IF_ERROR(take(r.attr_string("generator_config"), &info.generator_config));
  RPN_RETURN_IF_ERROR(take(r.attr_string("git_revision"), &info.git_revision));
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
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int64_t>("num_episodes"), &z.episodes));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int64_t>("num_steps"), &z.steps));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int64_t>("num_levels"), &z.levels));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int64_t>("num_satisfied_rows"), &z.satisfied_rows));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int64_t>("num_dependency_rows"), &z.dependency_rows));
  RPN_RETURN_IF_ERROR(take(r.attr_scalar<int64_t>("num_goal_atoms"), &z.goal_atoms));
  if (z.episodes < 0 || z.steps < z.episodes || z.levels < z.steps || z.satisfied_rows < 0 ||
      z.dependency_rows < 0 || z.goal_atoms < 0) {
    return r.error("bad size attributes");
  }
  return z;
}

// An offset table: n + 1 entries, starting at 0, non-decreasing, ending at `total`.
Status check_offsets(const Reader& r, const char* name, const std::vector<int64_t>& off,
                     int64_t total) {
  if (off.empty() || off.front() != 0 || off.back() != total ||
      !std::is_sorted(off.begin(), off.end())) {
    return r.error(fmt::format("offset table '{}' is inconsistent", name));
  }
  return ok_status();
}

Status read_contents(const Reader& r, hid_t file, Dataset* d) {
  auto info = read_info(r);
  if (!info.ok()) return info.error();
  d->info = std::move(*info);
  auto sizes = read_sizes(r);
  if (!sizes.ok()) return sizes.error();
  const int64_t num_episodes = sizes->episodes, num_steps = sizes->steps;
  const hsize_t NE = static_cast<hsize_t>(num_episodes), S = static_cast<hsize_t>(num_steps);
  const hsize_t cells = static_cast<hsize_t>(d->info.num_cells());
  std::vector<hsize_t> dims;

  // Episodes.
  auto eg = r.open_group("episodes");
  if (!eg.ok()) return eg.error();
  const hid_t e = eg->get();
  RPN_RETURN_IF_ERROR(r.vector<int64_t>(e, "step_offset", NE + 1, &d->episode_offset));
  RPN_RETURN_IF_ERROR(r.vector<uint64_t>(e, "seed", NE, &d->episode_seed));
  RPN_RETURN_IF_ERROR(r.vector<int32_t>(e, "index", NE, &d->episode_index));
  RPN_RETURN_IF_ERROR(r.vector<int32_t>(e, "rejected", NE, &d->episode_rejected));
  RPN_RETURN_IF_ERROR(r.vector<int64_t>(e, "goal_offset", NE + 1, &d->goal_offset));
  RPN_RETURN_IF_ERROR(r.array<int32_t>(e, "goal_atoms", 2, &dims, &d->goal_atoms));
  if (dims[1] != 3) return r.error("goal_atoms is not (G x 3)");
  RPN_RETURN_IF_ERROR(check_offsets(r, "episodes/step_offset", d->episode_offset, num_steps));
  RPN_RETURN_IF_ERROR(
      check_offsets(r, "episodes/goal_offset", d->goal_offset, static_cast<int64_t>(dims[0])));
  for (int64_t k = 0; k < num_episodes; ++k) {
    if (d->episode_offset[static_cast<size_t>(k) + 1] ==
        d->episode_offset[static_cast<size_t>(k)]) {
      return r.error(fmt::format("episode {} has no steps", k));
    }
  }

  // Steps.
  auto sg = r.open_group("steps");
  if (!sg.ok()) return sg.error();
  const hid_t s = sg->get();
  RPN_RETURN_IF_ERROR(r.vector<int32_t>(s, "action", S, &d->action));
  const int obs_rank = static_cast<int>(d->info.observation_shape.size()) + 1;
  RPN_RETURN_IF_ERROR(r.array<uint8_t>(s, "observation", obs_rank, &dims, &d->observation));
  if (dims[0] != S) return r.error("observation has the wrong number of steps");
  for (size_t k = 1; k < dims.size(); ++k) {
    if (dims[k] != static_cast<hsize_t>(d->info.observation_shape[k - 1])) {
      return r.error("observation shape differs from the observation_shape attribute");
    }
  }
  RPN_RETURN_IF_ERROR(r.array<uint8_t>(s, "symbolic", 3, &dims, &d->symbolic));
  if (dims[0] != S || dims[1] * dims[2] != cells) return r.error("symbolic is not (S x E x P)");
  RPN_RETURN_IF_ERROR(r.vector<int64_t>(s, "level_offset", S + 1, &d->level_offset));
  RPN_RETURN_IF_ERROR(r.vector<int64_t>(s, "satisfied_offset", S + 1, &d->satisfied_offset));
  RPN_RETURN_IF_ERROR(r.vector<int64_t>(s, "dependency_offset", S + 1, &d->dependency_offset));
  const int na = static_cast<int>(d->info.action_names.size());
  for (int32_t a : d->action) {
    if (a < 0 || a >= na) return r.error(fmt::format("action {} is not an action index", a));
  }

  // Levels.
  auto lg = r.open_group("levels");
  if (!lg.ok()) return lg.error();
  const hid_t l = lg->get();
  RPN_RETURN_IF_ERROR(r.array<uint8_t>(l, "reachable", 1, &dims, &d->reachable));
  const hsize_t TL = dims[0];
  for (auto [name, dst] : {std::pair{"goal", &d->goal}, std::pair{"goal_mask", &d->goal_mask},
                           std::pair{"focus", &d->focus}}) {
    RPN_RETURN_IF_ERROR(r.array<uint8_t>(l, name, 3, &dims, dst));
    if (dims[0] != TL || dims[1] * dims[2] != cells) {
      return r.error(fmt::format("levels/{} is not (TL x E x P)", name));
    }
  }
  if (static_cast<int64_t>(TL) != sizes->levels) return r.error("levels differ from num_levels");
  RPN_RETURN_IF_ERROR(
      check_offsets(r, "steps/level_offset", d->level_offset, static_cast<int64_t>(TL)));
  for (int64_t i = 0; i < num_steps; ++i) {
    if (d->num_levels(i) < 1) return r.error(fmt::format("step {} has no levels", i));
  }

  // Label rows.
  auto rg = r.open_group("labels");
  if (!rg.ok()) return rg.error();
  const hid_t lab = rg->get();
  RPN_RETURN_IF_ERROR(r.array<int32_t>(lab, "satisfied", 2, &dims, &d->satisfied));
  if (dims[1] != static_cast<hsize_t>(d->info.satisfied_width())) {
    return r.error("labels/satisfied has the wrong row width");
  }
  RPN_RETURN_IF_ERROR(check_offsets(r, "steps/satisfied_offset", d->satisfied_offset,
                                    static_cast<int64_t>(dims[0])));
  RPN_RETURN_IF_ERROR(r.array<int32_t>(lab, "dependency", 2, &dims, &d->dependency));
  if (dims[1] != static_cast<hsize_t>(d->info.dependency_width())) {
    return r.error("labels/dependency has the wrong row width");
  }
  RPN_RETURN_IF_ERROR(check_offsets(r, "steps/dependency_offset", d->dependency_offset,
                                    static_cast<int64_t>(dims[0])));
  // Row contents index entities and levels: range-check them so consumers can trust them.
  const int E = d->info.num_entities;
  for (int64_t i = 0; i < num_steps; ++i) {
    const int L = d->num_levels(i);
    for (int64_t k = 0; k < d->num_satisfied_rows(i); ++k) {
      auto row = d->satisfied_row(i, k);
      if (row[0] < 0 || row[0] >= L || row[1] < 0 || row[1] >= E) {
        return r.error(fmt::format("satisfied row {} of step {} is out of range", k, i));
      }
    }
    for (int64_t k = 0; k < d->num_dependency_rows(i); ++k) {
      auto row = d->dependency_row(i, k);
      if (row[0] < 0 || row[0] >= L || row[1] < 0 || row[1] >= E || row[2] < 0 || row[2] >= E) {
        return r.error(fmt::format("dependency row {} of step {} is out of range", k, i));
      }
    }
  }

  // Extras: every dataset of the group, in name order (HDF5 keeps links sorted by name).
  auto xg = r.open_group("extras");
  if (!xg.ok()) return xg.error();
  H5G_info_t ginfo;
  if (H5Gget_info(xg->get(), &ginfo) < 0) return r.error("cannot list extras");
  for (hsize_t k = 0; k < ginfo.nlinks; ++k) {
    char name[256];
    const ssize_t len = H5Lget_name_by_idx(xg->get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, name,
                                           sizeof(name), H5P_DEFAULT);
    if (len <= 0 || len >= static_cast<ssize_t>(sizeof(name))) return r.error("bad extra name");
    if (d->extras.size() <= k) d->extras.emplace_back();
    ExtraArray& x = d->extras[static_cast<size_t>(k)];
    x.name = name;
    x.shape.clear();
    Handle ds(H5Dopen2(xg->get(), name, H5P_DEFAULT), H5Dclose);
    if (!ds.valid()) return r.error(fmt::format("cannot open extra '{}'", name));
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1 || rank > 8) return r.error(fmt::format("extra '{}' has a bad rank", name));
    ds.reset();
    RPN_RETURN_IF_ERROR(r.array<float>(xg->get(), name, rank, &dims, &x.data));
    if (dims[0] != S) return r.error(fmt::format("extra '{}' has the wrong number of steps", name));
    for (int q = 1; q < rank; ++q)
      x.shape.push_back(static_cast<int64_t>(dims[static_cast<size_t>(q)]));
  }
  d->extras.resize(static_cast<size_t>(ginfo.nlinks));
  (void)file;
  return ok_status();
}

bool looks_like_hdf5(const std::filesystem::path& path) { return H5Fis_hdf5(path.c_str()) > 0; }

}  // namespace

Status write_dataset(const std::filesystem::path& path, const Dataset& dataset,
                     const WriteOptions& options) {
  auto w =
      DatasetWriter::create(path, dataset.info, dataset.sizes(), dataset.extra_specs(), options);
  if (!w.ok()) return w.error();
  RPN_RETURN_IF_ERROR((*w)->append(dataset));
  return (*w)->finish();
}

namespace {

uint64_t file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  return ec ? 0 : static_cast<uint64_t>(n);
}

Result<Handle> open_for_read(const std::filesystem::path& path) {
  quiet_hdf5();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return Error{fmt::format("{}: no such file", path.string())};
  }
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

}  // namespace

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
  return read_sizes(r);
}

Result<Dataset> read_dataset(const std::filesystem::path& path) {
  Dataset d;
  RPN_RETURN_IF_ERROR(read_dataset_into(path, &d));
  return d;
}

Status read_dataset_into(const std::filesystem::path& path, Dataset* out) {
  auto file = open_for_read(path);
  if (!file.ok()) return file.error();
  Reader r(file->get(), path.string(), file_bytes(path));
  return read_contents(r, file->get(), out);
}

std::string content_hash(const Dataset& d) {
  Hasher h;
  h.add_span<int64_t>(d.episode_offset);
  h.add_span<uint64_t>(d.episode_seed);
  h.add_span<int32_t>(d.action);
  h.add_span<uint8_t>(d.observation);
  h.add_span<uint8_t>(d.symbolic);
  h.add_span<int64_t>(d.level_offset);
  h.add_span<uint8_t>(d.goal);
  h.add_span<uint8_t>(d.goal_mask);
  h.add_span<uint8_t>(d.focus);
  h.add_span<uint8_t>(d.reachable);
  h.add_span<int32_t>(d.satisfied);
  h.add_span<int32_t>(d.dependency);
  return h.hex();
}

}  // namespace rpn::data
