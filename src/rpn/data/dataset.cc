#include "rpn/data/dataset.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <unordered_map>
#include <utility>

#include "rpn/base/check.h"
#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/base/write_error.h"
#include "rpn/data/layout.h"

namespace rpn::data {

// ---------------------------------------------------------------------------------------------
// Dataset in memory

int64_t DatasetInfo::observation_size() const {
  int64_t n = 1;
  for (int64_t d : observation_shape) n *= d;
  return n;
}

int64_t DatasetInfo::crop_size() const {
  return has_images() ? observation_shape[1] * observation_shape[2] * observation_shape[3] : 0;
}

void build_crop_table(std::span<const uint8_t> observations, int64_t steps, int64_t objects,
                      int64_t crop_size, int64_t base, CropTable* out) {
  RPN_CHECK(static_cast<int64_t>(observations.size()) == steps * objects * crop_size,
            "crop table of {} bytes for {} x {} x {}", observations.size(), steps, objects,
            crop_size);
  const size_t cs = static_cast<size_t>(crop_size);
  out->crops.clear();
  out->count = 0;
  out->index.resize(static_cast<size_t>(steps * objects));
  // Byte hash -> first local row with that hash; collisions chain through `next`.
  std::unordered_map<uint64_t, int64_t> first;
  std::vector<int64_t> next;
  first.reserve(static_cast<size_t>(objects) * 4);
  for (int64_t k = 0; k < steps * objects; ++k) {
    const uint8_t* c = observations.data() + static_cast<size_t>(k) * cs;
    Hasher h;
    h.add_bytes(c, cs);
    const uint64_t key = h.digest();
    int64_t row = -1;
    auto it = first.find(key);
    if (it != first.end()) {
      for (int64_t r = it->second; r >= 0; r = next[static_cast<size_t>(r)]) {
        if (std::memcmp(out->crops.data() + static_cast<size_t>(r) * cs, c, cs) == 0) {
          row = r;
          break;
        }
      }
    }
    if (row < 0) {
      row = out->count++;
      out->crops.insert(out->crops.end(), c, c + cs);
      if (it == first.end()) {
        first.emplace(key, row);
        next.push_back(-1);
      } else {
        next.push_back(it->second);  // chain: the new row first
        it->second = row;
      }
    }
    RPN_CHECK(base + row < INT32_MAX, "more than 2^31 crops");
    out->index[static_cast<size_t>(k)] = static_cast<int32_t>(base + row);
  }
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

// No HDF5 cleanup at process exit, registered before the library's first use (this TU holds
// every HDF5 call): after a failed H5Fclose (a full disk) HDF5 keeps the file's id with a
// half-closed file, and its exit-time cleanup closes that id again and crashes (SIGSEGV in
// H5F__close_cb). Our handles are each closed once by their owner, so the cleanup has nothing
// left to do (docs/decisions.md RL-6).
[[maybe_unused]] const bool kNoHdf5AtExit = H5dont_atexit() >= 0;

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
  crops += o.crops;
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
  if (info.has_images()) {
    CropTable t;
    const int64_t n = info.observation_shape[0], obs = info.observation_size();
    for (int64_t e = 0; e < num_episodes(); ++e) {
      const int64_t b = episode_offset[u(e)], steps = episode_offset[u(e) + 1] - b;
      build_crop_table({observation.data() + u(b * obs), u(steps * obs)}, steps, n,
                       info.crop_size(), 0, &t);
      s.crops += t.count;
    }
  }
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
  Handle groups[6];
  Column step_offset, seed, index, rejected, goal_offset, goal_atoms, crop_offset;
  Column crop_index, crop_pixels;  // image datasets (format 2): instead of `observation`
  CropTable crop_table;            // scratch
  Column action, observation, symbolic, level_offset, satisfied_offset, dependency_offset;
  Column goal, goal_mask, focus, reachable, satisfied, dependency;
  std::vector<Column> extra_cols;
  bool finished = false;

  // Image observations as a crop table (format 2; a format-1 info writes the dense layout).
  bool crop_layout() const { return info.has_images() && info.format_version >= 2; }

  Status open(bool compress) {
    Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    H5Pset_obj_track_times(fcpl.get(), 0);
    // HDF5 1.8+ file format: every metadata block carries a checksum, so a corrupt file is
    // reported instead of misread (readers: HDF5 >= 1.10, h5py 3).
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110);
    errno = 0;
    file = Handle(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
    if (!file.valid()) {
      // The superblock is written at creation: a full disk fails here (a write failure, exit 1,
      // RL-6); anything else (permissions, a missing directory) is the system's reason.
      const int err = errno;
      if (err == ENOSPC || err == EDQUOT || err == EIO || err == EFBIG) {
        return Error{fmt::format("cannot create file: {}", kWriteFailure)};
      }
      return Error{fmt::format("cannot create file: {}",
                               err != 0 ? std::strerror(err) : "unknown reason")};
    }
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
    const bool images = crop_layout();
    if (images) RPN_RETURN_IF_ERROR(attr_scalar<int64_t>(root, "num_crops", total.crops));
    // Self-describing files, format 3 (docs/data-format.md "Names, columns and units").
    if (info.format_version >= 3) {
      const DatasetNames names = dataset_names(info);
      if (!names.entities.empty()) {
        RPN_RETURN_IF_ERROR(attr_strings(root, "entity_names", names.entities, false));
        RPN_RETURN_IF_ERROR(attr_strings(root, "predicate_names", names.predicates, false));
      }
      RPN_RETURN_IF_ERROR(attr_string(root, "layout", dataset_layout_json(info, extras)));
    }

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
    if (images) {
      const hsize_t N = static_cast<hsize_t>(info.num_objects);
      RPN_RETURN_IF_ERROR(make_column<int64_t>(&crop_offset, e, "crop_offset", {NE + 1}, z));
      RPN_RETURN_IF_ERROR(make_column<int32_t>(&crop_index, s, "crop_index", {S, N}, z));
    } else {
      std::vector<hsize_t> obs_dims{S};
      for (int64_t x : info.observation_shape) obs_dims.push_back(static_cast<hsize_t>(x));
      RPN_RETURN_IF_ERROR(make_column<uint8_t>(&observation, s, "observation", obs_dims, z));
    }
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
    if (images) {
      groups[5] = make_group(root, "crops");
      std::vector<hsize_t> dims{static_cast<hsize_t>(total.crops)};
      for (size_t k = 1; k < 4; ++k) dims.push_back(static_cast<hsize_t>(info.observation_shape[k]));
      RPN_RETURN_IF_ERROR(make_column<uint8_t>(&crop_pixels, groups[5].get(), "pixels", dims, z));
    }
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
    if (images) RPN_RETURN_IF_ERROR(crop_offset.append_offsets(zero, 0, true));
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
    DatasetSizes n;
    n.episodes = d.num_episodes();
    n.steps = d.num_steps();
    n.levels = d.num_levels_total();
    n.satisfied_rows = d.satisfied_offset.back();
    n.dependency_rows = d.dependency_offset.back();
    n.goal_atoms = d.goal_offset.back();
    RPN_RETURN_IF_ERROR(step_offset.append_offsets(d.episode_offset, written.steps, false));
    RPN_RETURN_IF_ERROR(seed.append_vec(d.episode_seed));
    RPN_RETURN_IF_ERROR(index.append_vec(d.episode_index));
    RPN_RETURN_IF_ERROR(rejected.append_vec(d.episode_rejected));
    RPN_RETURN_IF_ERROR(goal_offset.append_offsets(d.goal_offset, written.goal_atoms, false));
    RPN_RETURN_IF_ERROR(goal_atoms.append_vec(d.goal_atoms));
    RPN_RETURN_IF_ERROR(action.append_vec(d.action));
    if (crop_layout()) {
      // Each episode's distinct crops once, plus N crop rows per step (format 2).
      const int64_t obs = info.observation_size();
      int64_t crops = written.crops;
      for (int64_t e = 0; e < d.num_episodes(); ++e) {
        const int64_t i0 = d.episode_offset[u(e)], steps = d.episode_offset[u(e) + 1] - i0;
        build_crop_table({d.observation.data() + u(i0 * obs), u(steps * obs)}, steps,
                         info.num_objects, info.crop_size(), crops, &crop_table);
        RPN_RETURN_IF_ERROR(crop_pixels.append_vec(crop_table.crops));
        RPN_RETURN_IF_ERROR(crop_index.append_vec(crop_table.index));
        crops += crop_table.count;
        const std::vector<int64_t> end{crops};
        RPN_RETURN_IF_ERROR(crop_offset.append(end.data(), 1));
      }
      n.crops = crops - written.crops;
    } else {
      RPN_RETURN_IF_ERROR(observation.append_vec(d.observation));
    }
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
          written.goal_atoms == total.goal_atoms &&
          (!crop_layout() || written.crops == total.crops))) {
      return Error{"fewer rows were appended than the file was sized for"};
    }
    for (Column* c : all_columns()) c->ds.reset();
    for (auto& g : groups) g.reset();
    // Closed exactly once whatever the outcome (the id is released before the call).
    if (H5Fclose(file.release()) < 0) return write_failure("the file's metadata");
    RPN_RETURN_IF_ERROR(commit_atomic(tmp, path));
    finished = true;
    return ok_status();
  }

  std::vector<Column*> all_columns() {
    std::vector<Column*> v = {
        &step_offset, &seed,        &index,       &rejected,    &goal_offset,      &goal_atoms,
        &action,      &observation, &symbolic,    &level_offset, &satisfied_offset,
        &dependency_offset,         &goal,        &goal_mask,   &focus,            &reachable,
        &satisfied,   &dependency,  &crop_offset, &crop_index,  &crop_pixels};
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
  uint64_t max_bytes() const { return max_bytes_; }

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
    // The file's character set (ours UTF-8; h5py's numpy bytes are ASCII): HDF5 converts
    // neither way, and the bytes are read as they are.
    H5Tset_cset(type.get(), H5Tget_cset(ftype.get()) == H5T_CSET_ASCII ? H5T_CSET_ASCII
                                                                         : H5T_CSET_UTF8);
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
  if (info.format_version < kOldestReadableFormatVersion || info.format_version > kFormatVersion) {
    return r.error(fmt::format("format version {} is not supported (this build reads {} to {})",
                               info.format_version, kOldestReadableFormatVersion,
                               kFormatVersion));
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

// An opened bulk array: its dims (checked at open) and a row-range reader.
struct Bulk {
  Handle ds;
  std::vector<hsize_t> dims;
  hsize_t row_elems = 1;
};

bool looks_like_hdf5(const std::filesystem::path& path) { return H5Fis_hdf5(path.c_str()) > 0; }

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

}  // namespace

struct DatasetReader::Impl {
  Handle file;
  std::unique_ptr<Reader> r;
  Dataset t;  // small tables only
  DatasetSizes sizes;
  bool crop_table = false;
  Handle groups[6];
  Bulk observation, crop_index, crops, symbolic, goal, goal_mask, focus, satisfied, dependency;

  // Opens `name` in `loc`, checks its rank and total size, records its dims.
  template <typename T>
  Status open_bulk(hid_t loc, const char* name, int rank, Bulk* b) {
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) return r->error(fmt::format("no dataset '{}'", name));
    Handle dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
    H5Pset_chunk_cache(dapl.get(), 521, kChunkCacheBytes, 1.0);
    b->ds = Handle(H5Dopen2(loc, name, dapl.get()), H5Dclose);
    if (!b->ds.valid()) return r->error(fmt::format("cannot open dataset '{}'", name));
    Handle space(H5Dget_space(b->ds.get()), H5Sclose);
    const int got = H5Sget_simple_extent_ndims(space.get());
    if (got != rank) return r->error(fmt::format("dataset '{}' has rank {}, want {}", name, got, rank));
    b->dims.assign(static_cast<size_t>(rank), 0);
    H5Sget_simple_extent_dims(space.get(), b->dims.data(), nullptr);
    hsize_t total = 1;
    for (hsize_t d : b->dims) total *= d;
    if (total > (hsize_t{1} << 40) || total * sizeof(T) > r->max_bytes()) {
      return r->error(fmt::format("dataset '{}' is implausibly large (corrupt file?)", name));
    }
    b->row_elems = 1;
    for (size_t k = 1; k < b->dims.size(); ++k) b->row_elems *= b->dims[k];
    return ok_status();
  }

  // Rows [first, first + count) of a bulk array; with `max_value`, every value must be at most
  // that (0/1 flags).
  template <typename T>
  Status rows(Bulk& b, const char* name, int64_t first, int64_t count, std::vector<T>* out,
              std::optional<T> max_value = std::nullopt) {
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
    if (H5Dread(b.ds.get(), H5Types<T>::mem(), mspace.get(), fspace.get(), H5P_DEFAULT,
                out->data()) < 0) {
      return r->error(fmt::format("cannot read dataset '{}' (corrupt or truncated file)", name));
    }
    if (max_value.has_value()) {
      const auto bad = std::find_if(out->begin(), out->end(), [&](T v) { return v > *max_value; });
      if (bad != out->end()) {
        const int64_t at = first + (bad - out->begin()) / static_cast<int64_t>(b.row_elems);
        return r->error(fmt::format("{} row {} holds the value {} (at most {} allowed)", name, at,
                                    +*bad, +*max_value));
      }
    }
    return ok_status();
  }

  Status open_tables() {
    auto info = read_info(*r);
    if (!info.ok()) return info.error();
    t.info = std::move(*info);
    auto z = read_sizes(*r);
    if (!z.ok()) return z.error();
    sizes = *z;
    Dataset* d = &t;
    const int64_t num_episodes = sizes.episodes, num_steps = sizes.steps;
    const hsize_t NE = static_cast<hsize_t>(num_episodes), S = static_cast<hsize_t>(num_steps);
    const hsize_t cells = static_cast<hsize_t>(d->info.num_cells());
    crop_table = d->info.format_version >= 2 && d->info.has_images();
    std::vector<hsize_t> dims;

    // Episodes.
    auto eg = r->open_group("episodes");
    if (!eg.ok()) return eg.error();
    groups[0] = std::move(*eg);
    const hid_t e = groups[0].get();
    RPN_RETURN_IF_ERROR(r->vector<int64_t>(e, "step_offset", NE + 1, &d->episode_offset));
    RPN_RETURN_IF_ERROR(r->vector<uint64_t>(e, "seed", NE, &d->episode_seed));
    RPN_RETURN_IF_ERROR(r->vector<int32_t>(e, "index", NE, &d->episode_index));
    RPN_RETURN_IF_ERROR(r->vector<int32_t>(e, "rejected", NE, &d->episode_rejected));
    RPN_RETURN_IF_ERROR(r->vector<int64_t>(e, "goal_offset", NE + 1, &d->goal_offset));
    RPN_RETURN_IF_ERROR(r->array<int32_t>(e, "goal_atoms", 2, &dims, &d->goal_atoms));
    if (dims[1] != 3) return r->error("goal_atoms is not (G x 3)");
    for (size_t k = 0; k < d->goal_atoms.size(); k += 3) {
      const int32_t* a = &d->goal_atoms[k];
      if (a[0] < 0 || a[0] >= d->info.num_entities || a[1] < 0 || a[1] >= d->info.num_predicates ||
          a[2] < 0 || a[2] > 1) {
        return r->error(fmt::format("goal atom {} ({}, {}, {}) is out of range (entity < E = {}, "
                                    "predicate < P = {}, value 0 or 1)",
                                    k / 3, a[0], a[1], a[2], d->info.num_entities,
                                    d->info.num_predicates));
      }
    }
    RPN_RETURN_IF_ERROR(check_offsets(*r, "episodes/step_offset", d->episode_offset, num_steps));
    RPN_RETURN_IF_ERROR(
        check_offsets(*r, "episodes/goal_offset", d->goal_offset, static_cast<int64_t>(dims[0])));
    for (int64_t k = 0; k < num_episodes; ++k) {
      if (d->episode_offset[u(k) + 1] == d->episode_offset[u(k)]) {
        return r->error(fmt::format("episode {} has no steps", k));
      }
    }

    // Steps.
    auto sg = r->open_group("steps");
    if (!sg.ok()) return sg.error();
    groups[1] = std::move(*sg);
    const hid_t s = groups[1].get();
    RPN_RETURN_IF_ERROR(r->vector<int32_t>(s, "action", S, &d->action));
    if (crop_table) {
      // Format 2 images: episodes/crop_offset, steps/crop_index (S x N), crops/pixels.
      std::vector<int64_t> crop_offset;
      RPN_RETURN_IF_ERROR(r->vector<int64_t>(e, "crop_offset", NE + 1, &crop_offset));
      auto z2 = r->attr_scalar<int64_t>("num_crops");
      if (!z2.ok()) return z2.error();
      sizes.crops = *z2;
      if (sizes.crops < 0) return r->error("bad size attributes");
      RPN_RETURN_IF_ERROR(check_offsets(*r, "episodes/crop_offset", crop_offset, sizes.crops));
      crop_offset_ = std::move(crop_offset);
      RPN_RETURN_IF_ERROR(open_bulk<int32_t>(s, "crop_index", 2, &crop_index));
      if (crop_index.dims[0] != S ||
          crop_index.dims[1] != static_cast<hsize_t>(d->info.num_objects)) {
        return r->error("steps/crop_index is not (S x N)");
      }
      auto cg = r->open_group("crops");
      if (!cg.ok()) return cg.error();
      groups[5] = std::move(*cg);
      RPN_RETURN_IF_ERROR(open_bulk<uint8_t>(groups[5].get(), "pixels", 4, &crops));
      if (crops.dims[0] != static_cast<hsize_t>(sizes.crops)) {
        return r->error("crops/pixels differs from num_crops");
      }
      for (size_t k = 1; k < 4; ++k) {
        if (crops.dims[k] != static_cast<hsize_t>(d->info.observation_shape[k])) {
          return r->error("crops/pixels shape differs from the observation_shape attribute");
        }
      }
    } else {
      sizes.crops = d->info.has_images() ? -1 : 0;
      const int obs_rank = static_cast<int>(d->info.observation_shape.size()) + 1;
      RPN_RETURN_IF_ERROR(open_bulk<uint8_t>(s, "observation", obs_rank, &observation));
      if (observation.dims[0] != S) return r->error("observation has the wrong number of steps");
      for (size_t k = 1; k < observation.dims.size(); ++k) {
        if (observation.dims[k] != static_cast<hsize_t>(d->info.observation_shape[k - 1])) {
          return r->error("observation shape differs from the observation_shape attribute");
        }
      }
    }
    RPN_RETURN_IF_ERROR(open_bulk<uint8_t>(s, "symbolic", 3, &symbolic));
    if (symbolic.dims[0] != S || symbolic.dims[1] * symbolic.dims[2] != cells) {
      return r->error("symbolic is not (S x E x P)");
    }
    RPN_RETURN_IF_ERROR(r->vector<int64_t>(s, "level_offset", S + 1, &d->level_offset));
    RPN_RETURN_IF_ERROR(r->vector<int64_t>(s, "satisfied_offset", S + 1, &d->satisfied_offset));
    RPN_RETURN_IF_ERROR(r->vector<int64_t>(s, "dependency_offset", S + 1, &d->dependency_offset));
    const int na = static_cast<int>(d->info.action_names.size());
    for (int32_t a : d->action) {
      if (a < 0 || a >= na) return r->error(fmt::format("action {} is not an action index", a));
    }

    // Levels.
    auto lg = r->open_group("levels");
    if (!lg.ok()) return lg.error();
    groups[2] = std::move(*lg);
    const hid_t l = groups[2].get();
    RPN_RETURN_IF_ERROR(r->array<uint8_t>(l, "reachable", 1, &dims, &d->reachable));
    const hsize_t TL = dims[0];
    for (size_t k = 0; k < d->reachable.size(); ++k) {
      if (d->reachable[k] > 1) {
        return r->error(fmt::format("levels/reachable row {} holds the value {} (0 or 1)", k,
                                    +d->reachable[k]));
      }
    }
    for (auto [name, b] :
         {std::pair{"goal", &goal}, std::pair{"goal_mask", &goal_mask}, std::pair{"focus", &focus}}) {
      RPN_RETURN_IF_ERROR(open_bulk<uint8_t>(l, name, 3, b));
      if (b->dims[0] != TL || b->dims[1] * b->dims[2] != cells) {
        return r->error(fmt::format("levels/{} is not (TL x E x P)", name));
      }
    }
    if (static_cast<int64_t>(TL) != sizes.levels) return r->error("levels differ from num_levels");
    RPN_RETURN_IF_ERROR(
        check_offsets(*r, "steps/level_offset", d->level_offset, static_cast<int64_t>(TL)));
    for (int64_t i = 0; i < num_steps; ++i) {
      if (d->num_levels(i) < 1) return r->error(fmt::format("step {} has no levels", i));
    }

    // Label rows.
    auto rg = r->open_group("labels");
    if (!rg.ok()) return rg.error();
    groups[3] = std::move(*rg);
    const hid_t lab = groups[3].get();
    RPN_RETURN_IF_ERROR(open_bulk<int32_t>(lab, "satisfied", 2, &satisfied));
    if (satisfied.dims[1] != static_cast<hsize_t>(d->info.satisfied_width())) {
      return r->error("labels/satisfied has the wrong row width");
    }
    RPN_RETURN_IF_ERROR(check_offsets(*r, "steps/satisfied_offset", d->satisfied_offset,
                                      static_cast<int64_t>(satisfied.dims[0])));
    RPN_RETURN_IF_ERROR(open_bulk<int32_t>(lab, "dependency", 2, &dependency));
    if (dependency.dims[1] != static_cast<hsize_t>(d->info.dependency_width())) {
      return r->error("labels/dependency has the wrong row width");
    }
    RPN_RETURN_IF_ERROR(check_offsets(*r, "steps/dependency_offset", d->dependency_offset,
                                      static_cast<int64_t>(dependency.dims[0])));
    auto xg = r->open_group("extras");
    if (!xg.ok()) return xg.error();
    groups[4] = std::move(*xg);
    return ok_status();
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
                                     offset.begin()) - 1;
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
        return r->error(fmt::format("{} row {} of step {} is out of range", what,
                                    row - offset[u(i)], i));
      }
    }
    return ok_status();
  }

  std::vector<int64_t> crop_offset_;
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
  return impl_->rows(impl_->observation, "observation", first, count, out);
}

Status DatasetReader::read_crop_index(int64_t first, int64_t count, std::vector<int32_t>* out) {
  quiet_hdf5();
  Impl& m = *impl_;
  RPN_CHECK(m.crop_table, "read_crop_index on a file without a crop table");
  RPN_RETURN_IF_ERROR(m.rows(m.crop_index, "crop_index", first, count, out));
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
  return impl_->rows(impl_->symbolic, "symbolic", first, count, out, std::optional<uint8_t>(1));
}

Status DatasetReader::read_crops(int64_t first, int64_t count, std::vector<uint8_t>* out) {
  quiet_hdf5();
  RPN_CHECK(impl_->crop_table, "read_crops on a file without a crop table");
  return impl_->rows(impl_->crops, "pixels", first, count, out);
}

Status DatasetReader::read_levels(LevelArray which, int64_t first, int64_t count,
                                  std::vector<uint8_t>* out) {
  constexpr std::optional<uint8_t> kMaxFlag = 1;
  quiet_hdf5();
  Impl& m = *impl_;
  switch (which) {
    // Atom values, masks and focus cells are 0 or 1 (the class of a cell is derived from them).
    case LevelArray::kGoal: return m.rows(m.goal, "goal", first, count, out, kMaxFlag);
    case LevelArray::kGoalMask: return m.rows(m.goal_mask, "goal_mask", first, count, out, kMaxFlag);
    case LevelArray::kFocus: return m.rows(m.focus, "focus", first, count, out, kMaxFlag);
  }
  return ok_status();
}

Status DatasetReader::read_satisfied(int64_t first, int64_t count, std::vector<int32_t>* out) {
  quiet_hdf5();
  Impl& m = *impl_;
  RPN_RETURN_IF_ERROR(m.rows(m.satisfied, "satisfied", first, count, out));
  return m.check_rows("satisfied", m.t.satisfied_offset, first, *out,
                      u(m.t.info.satisfied_width()), 1);
}

Status DatasetReader::read_dependency(int64_t first, int64_t count, std::vector<int32_t>* out) {
  quiet_hdf5();
  Impl& m = *impl_;
  RPN_RETURN_IF_ERROR(m.rows(m.dependency, "dependency", first, count, out));
  return m.check_rows("dependency", m.t.dependency_offset, first, *out,
                      u(m.t.info.dependency_width()), 2);
}

Status DatasetReader::read_extras(std::vector<ExtraArray>* out) {
  quiet_hdf5();
  Impl& m = *impl_;
  const Reader& r = *m.r;
  const hid_t xg = m.groups[4].get();
  const hsize_t S = static_cast<hsize_t>(m.sizes.steps);
  std::vector<hsize_t> dims;
  // Every dataset of the group, in name order (HDF5 keeps links sorted by name).
  H5G_info_t ginfo;
  if (H5Gget_info(xg, &ginfo) < 0) return r.error("cannot list extras");
  for (hsize_t k = 0; k < ginfo.nlinks; ++k) {
    char name[256];
    const ssize_t len = H5Lget_name_by_idx(xg, ".", H5_INDEX_NAME, H5_ITER_INC, k, name,
                                           sizeof(name), H5P_DEFAULT);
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

Status write_dataset(const std::filesystem::path& path, const Dataset& dataset,
                     const WriteOptions& options) {
  auto w =
      DatasetWriter::create(path, dataset.info, dataset.sizes(), dataset.extra_specs(), options);
  if (!w.ok()) return w.error();
  RPN_RETURN_IF_ERROR((*w)->append(dataset));
  return (*w)->finish();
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
    if (info->format_version >= 2) {
      auto c = r.attr_scalar<int64_t>("num_crops");
      if (!c.ok()) return c.error();
      z->crops = *c;
    } else {
      z->crops = -1;
    }
  }
  return z;
}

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
  const json cells = {"entity", "predicate"};
  json j = json::object();
  j["episodes/goal_atoms"] = {{"columns", {"entity", "predicate", "value"}}};
  j["steps/action"] = {{"meaning", "index into the action_names attribute"}};
  j["steps/symbolic"] = {{"axes", cat({"step"}, cells)}, {"values", "0 false, 1 true"}};
  for (const char* k : {"levels/goal", "levels/goal_mask", "levels/focus"}) {
    j[k] = {{"axes", cat({"level"}, cells)}};
  }
  j["labels/satisfied"] = {
      {"columns", cat(cat(cat({"level", "entity"}, per_predicate("value")), per_predicate("mask")),
                      json::array({"label"}))}};
  j["labels/dependency"] = {
      {"columns", cat(cat(cat(cat(cat({"level", "entity_1", "entity_2"}, per_predicate("value_1")),
                                  per_predicate("mask_1")),
                              per_predicate("value_2")),
                          per_predicate("mask_2")),
                      json::array({"label"}))}};
  if (info.has_images()) {
    j["observation"] = {{"axes", {"object", "row", "column", "channel"}},
                        {"values", "RGB 0..255 object crops"},
                        {"stored_as", "crops/pixels[steps/crop_index[step]]"}};
    j["crops/pixels"] = {{"axes", {"crop", "row", "column", "channel"}}, {"values", "RGB 0..255"}};
    j["steps/crop_index"] = {{"axes", {"step", "object"}}, {"meaning", "row of crops/pixels"}};
  } else {
    j["steps/observation"] = {{"axes", {"step", "object", "feature"}},
                              {"values", "0/1 object feature rows (docs/data-format.md)"}};
  }
  for (const auto& x : extras) {
    const std::string k = fmt::format("extras/{}", x.name);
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
  d.episode_offset = t.episode_offset;
  d.episode_seed = t.episode_seed;
  d.episode_index = t.episode_index;
  d.episode_rejected = t.episode_rejected;
  d.goal_offset = t.goal_offset;
  d.goal_atoms = t.goal_atoms;
  d.action = t.action;
  d.level_offset = t.level_offset;
  d.reachable = t.reachable;
  d.satisfied_offset = t.satisfied_offset;
  d.dependency_offset = t.dependency_offset;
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
