#include "rpn/data/step_store.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <functional>

#include "rpn/base/check.h"
#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/base/progress.h"
#include "rpn/base/write_error.h"

namespace rpn::data {

namespace fs = std::filesystem;

namespace {

size_t u(int64_t v) { return static_cast<size_t>(v); }

// Cache file: a fixed header, then the blob.
constexpr char kMagic[8] = {'R', 'P', 'N', 'S', 'T', 'O', 'R', '1'};
constexpr uint64_t kHeaderBytes = 4096;

struct Header {
  char magic[8];
  char sha256[64];
  uint64_t steps, levels, satisfied_rows, dependency_rows, crops, objects, cells, blob_bytes;
};
static_assert(sizeof(Header) <= kHeaderBytes);

// Full pread / pwrite (retrying short transfers and EINTR).
bool pread_all(int fd, void* dst, size_t n, uint64_t off) {
  auto* p = static_cast<uint8_t*>(dst);
  while (n > 0) {
    const ssize_t got = ::pread(fd, p, n, static_cast<off_t>(off));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    p += got;
    n -= static_cast<size_t>(got);
    off += static_cast<uint64_t>(got);
  }
  return true;
}

bool pwrite_all(int fd, const void* src, size_t n, uint64_t off) {
  const auto* p = static_cast<const uint8_t*>(src);
  while (n > 0) {
    const ssize_t put = ::pwrite(fd, p, n, static_cast<off_t>(off));
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) return false;
    p += put;
    n -= static_cast<size_t>(put);
    off += static_cast<uint64_t>(put);
  }
  return true;
}

// The bulk rows of a range of whole episodes [e0, e1) (steps [s0, s1)).
struct Block {
  std::vector<uint8_t> goal, goal_mask, focus;  // the steps' level rows (x E*P)
  std::vector<int32_t> satisfied, dependency;   // the steps' label rows
  std::vector<uint8_t> observation;             // non-image or format-1 image files
  std::vector<int32_t> crop_index;              // format-2 image files: file crop rows (x N)
  std::vector<uint8_t> crops;                   // format-2: crops [crop_offset[e0], ..[e1])
};
using BlockReader = std::function<Status(int64_t e0, int64_t e1, Block*)>;

}  // namespace

Status StoreOptions::validate() const {
  if (memory_limit_bytes < 0) return Error{"store: memory limit must be >= 0"};
  if (block_steps < 1) return Error{"store: block steps must be >= 1"};
  return ok_status();
}

fs::path default_cache_dir() {
  if (const char* d = std::getenv("RPN_CACHE_DIR"); d != nullptr && *d != '\0') return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d != nullptr && *d != '\0') {
    return fs::path(d) / "rpn";
  }
  if (const char* d = std::getenv("HOME"); d != nullptr && *d != '\0') {
    return fs::path(d) / ".cache" / "rpn";
  }
  return "/tmp/rpn-cache";
}

StepStore::~StepStore() {
  if (fd_ >= 0) ::close(fd_);
}

Result<const uint8_t*> StepStore::bytes(uint64_t offset, size_t n,
                                        std::vector<uint8_t>* scratch) const {
  if (fd_ < 0) return memory_.data() + offset;
  if (scratch->size() < n) scratch->resize(n);
  if (!pread_all(fd_, scratch->data(), n, kHeaderBytes + offset)) {
    return Error{fmt::format("{}: cannot read the cache file ({})", cache_path_.string(),
                             std::strerror(errno))};
  }
  return scratch->data();
}

Result<const uint8_t*> StepStore::level(int64_t i, int lvl, std::vector<uint8_t>* scratch) const {
  const uint64_t row = static_cast<uint64_t>(level_offset_[u(i)] + lvl);
  return bytes(levels_at_ + row * 3 * level_part_bytes_, 3 * level_part_bytes_, scratch);
}

Result<const int32_t*> StepStore::satisfied_row(int64_t i, int64_t r,
                                                std::vector<uint8_t>* scratch) const {
  const size_t w = u(info_.satisfied_width()) * sizeof(int32_t);
  auto p = bytes(satisfied_at_ + static_cast<uint64_t>(satisfied_offset_[u(i)] + r) * w, w,
                 scratch);
  if (!p.ok()) return p.error();
  return reinterpret_cast<const int32_t*>(*p);
}

Result<const int32_t*> StepStore::dependency_row(int64_t i, int64_t r,
                                                 std::vector<uint8_t>* scratch) const {
  const size_t w = u(info_.dependency_width()) * sizeof(int32_t);
  auto p = bytes(dependency_at_ + static_cast<uint64_t>(dependency_offset_[u(i)] + r) * w, w,
                 scratch);
  if (!p.ok()) return p.error();
  return reinterpret_cast<const int32_t*>(*p);
}

Result<const uint8_t*> StepStore::observation(int64_t i, std::vector<uint8_t>* scratch) const {
  const size_t n = u(info_.observation_size());
  return bytes(observation_at_ + static_cast<uint64_t>(i) * n, n, scratch);
}

Result<const uint8_t*> StepStore::crop(int64_t row, std::vector<uint8_t>* scratch) const {
  const size_t n = u(info_.crop_size());
  return bytes(crops_at_ + static_cast<uint64_t>(row) * n, n, scratch);
}

// ---------------------------------------------------------------------------------------------
// Building

// Writes the blob of a store from its small tables and a block reader, into memory or a file.
struct StoreBuilder {
  StepStore& s;
  int fd = -1;  // the cache file being written, else memory

  Status write(uint64_t off, const void* data, size_t n) {
    if (n == 0) return ok_status();
    if (fd < 0) {
      if (s.memory_.size() < off + n) s.memory_.resize(off + n);
      std::memcpy(s.memory_.data() + off, data, n);
      return ok_status();
    }
    if (!pwrite_all(fd, data, n, kHeaderBytes + off)) {
      return write_failure(fmt::format("the cache file ({})", std::strerror(errno)));
    }
    return ok_status();
  }

  // Region offsets from the tables (crops last: their count may be known only at the end).
  void layout() {
    const DatasetInfo& in = s.info_;
    s.level_part_bytes_ = u((in.num_cells() + 7) / 8);
    const uint64_t tl = static_cast<uint64_t>(s.level_offset_.back());
    const uint64_t r = static_cast<uint64_t>(s.satisfied_offset_.back());
    const uint64_t q = static_cast<uint64_t>(s.dependency_offset_.back());
    const uint64_t steps = static_cast<uint64_t>(s.num_steps());
    s.levels_at_ = 0;
    s.satisfied_at_ = tl * 3 * s.level_part_bytes_;
    s.dependency_at_ = s.satisfied_at_ + r * static_cast<uint64_t>(in.satisfied_width()) * 4;
    s.observation_at_ = s.dependency_at_ + q * static_cast<uint64_t>(in.dependency_width()) * 4;
    s.crops_at_ = s.observation_at_ +
                  (in.has_images() ? 0 : steps * static_cast<uint64_t>(in.observation_size()));
  }

  // Reads the file in blocks of whole episodes and fills every region.
  Status fill(const BlockReader& read, const std::vector<int64_t>* file_crop_offset,
              int64_t block_steps, bool quiet) {
    layout();
    const DatasetInfo& in = s.info_;
    const int64_t cells = in.num_cells();
    const size_t part = s.level_part_bytes_;
    const bool images = in.has_images();
    const int64_t n_obj = in.num_objects, cs = in.crop_size(), obs = in.observation_size();
    if (images) s.crop_index_.resize(u(s.num_steps() * n_obj));
    Block b;
    CropTable table;
    std::vector<uint8_t> packed;
    int64_t crops = 0;
    Progress progress("caching dataset", s.num_steps(), quiet);
    for (int64_t e0 = 0; e0 < s.num_episodes();) {
      int64_t e1 = e0 + 1;
      while (e1 < s.num_episodes() && s.episode_end(e1) - s.episode_begin(e0) <= block_steps) ++e1;
      RPN_RETURN_IF_ERROR(read(e0, e1, &b));
      const int64_t s0 = s.episode_begin(e0), step_end = s.episode_begin(e1);
      // Levels: three bit-packed parts per row.
      const int64_t l0 = s.level_offset_[u(s0)], l1 = s.level_offset_[u(step_end)];
      packed.assign(u(l1 - l0) * 3 * part, 0);
      for (int64_t r = 0; r < l1 - l0; ++r) {
        uint8_t* dst = packed.data() + u(r) * 3 * part;
        const std::vector<uint8_t>* src[3] = {&b.goal, &b.goal_mask, &b.focus};
        for (int k = 0; k < 3; ++k) {
          const uint8_t* x = src[k]->data() + u(r * cells);
          uint8_t* d = dst + u(k) * part;
          for (int64_t c = 0; c < cells; ++c) {
            if (x[c] != 0) d[c >> 3] |= static_cast<uint8_t>(1u << (c & 7));
          }
        }
      }
      RPN_RETURN_IF_ERROR(write(s.levels_at_ + static_cast<uint64_t>(l0) * 3 * part, packed.data(),
                                packed.size()));
      const uint64_t sw = static_cast<uint64_t>(in.satisfied_width()) * 4;
      const uint64_t dw = static_cast<uint64_t>(in.dependency_width()) * 4;
      RPN_RETURN_IF_ERROR(
          write(s.satisfied_at_ + static_cast<uint64_t>(s.satisfied_offset_[u(s0)]) * sw,
                b.satisfied.data(), b.satisfied.size() * 4));
      RPN_RETURN_IF_ERROR(
          write(s.dependency_at_ + static_cast<uint64_t>(s.dependency_offset_[u(s0)]) * dw,
                b.dependency.data(), b.dependency.size() * 4));
      if (!images) {
        RPN_RETURN_IF_ERROR(write(s.observation_at_ + static_cast<uint64_t>(s0 * obs),
                                  b.observation.data(), b.observation.size()));
      } else if (file_crop_offset != nullptr) {
        // Format 2: the file's crop table as it is.
        const int64_t c0 = (*file_crop_offset)[u(e0)];
        RPN_RETURN_IF_ERROR(
            write(s.crops_at_ + static_cast<uint64_t>(c0 * cs), b.crops.data(), b.crops.size()));
        std::copy(b.crop_index.begin(), b.crop_index.end(),
                  s.crop_index_.begin() + static_cast<std::ptrdiff_t>(s0 * n_obj));
        crops = (*file_crop_offset)[u(e1)];
      } else {
        // Format 1 or records: each episode's distinct crops, as the writer stores them.
        for (int64_t e = e0; e < e1; ++e) {
          const int64_t i0 = s.episode_begin(e), steps = s.episode_end(e) - i0;
          build_crop_table({b.observation.data() + u((i0 - s0) * obs), u(steps * obs)}, steps,
                           n_obj, cs, crops, &table);
          RPN_RETURN_IF_ERROR(write(s.crops_at_ + static_cast<uint64_t>(crops * cs),
                                    table.crops.data(), table.crops.size()));
          std::copy(table.index.begin(), table.index.end(),
                    s.crop_index_.begin() + static_cast<std::ptrdiff_t>(i0 * n_obj));
          crops += table.count;
        }
      }
      progress.advance(step_end - s0);
      e0 = e1;
    }
    progress.finish();
    s.num_crops_ = images ? crops : 0;
    s.blob_bytes_ = static_cast<int64_t>(s.crops_at_ + static_cast<uint64_t>(crops * cs));
    if (fd < 0) s.memory_.resize(u(s.blob_bytes_));
    return ok_status();
  }
};

namespace {

// The store's small tables from a dataset's.
void take_tables(const Dataset& t, DatasetInfo* info,
                 std::vector<int64_t>* episode_offset, std::vector<int64_t>* level_offset,
                 std::vector<int64_t>* satisfied_offset, std::vector<int64_t>* dependency_offset,
                 std::vector<uint8_t>* reachable) {
  *info = t.info;
  *episode_offset = t.episode_offset;
  *level_offset = t.level_offset;
  *satisfied_offset = t.satisfied_offset;
  *dependency_offset = t.dependency_offset;
  *reachable = t.reachable;
}

// Block reader over a dataset in memory.
BlockReader memory_blocks(const Dataset& d) {
  return [&d](int64_t e0, int64_t e1, Block* b) -> Status {
    const int64_t s0 = d.episode_offset[u(e0)], s1 = d.episode_offset[u(e1)];
    const size_t cells = u(d.info.num_cells());
    const size_t l0 = u(d.level_offset[u(s0)]), l1 = u(d.level_offset[u(s1)]);
    b->goal.assign(d.goal.begin() + static_cast<std::ptrdiff_t>(l0 * cells),
                   d.goal.begin() + static_cast<std::ptrdiff_t>(l1 * cells));
    b->goal_mask.assign(d.goal_mask.begin() + static_cast<std::ptrdiff_t>(l0 * cells),
                        d.goal_mask.begin() + static_cast<std::ptrdiff_t>(l1 * cells));
    b->focus.assign(d.focus.begin() + static_cast<std::ptrdiff_t>(l0 * cells),
                    d.focus.begin() + static_cast<std::ptrdiff_t>(l1 * cells));
    const size_t sw = u(d.info.satisfied_width()), dw = u(d.info.dependency_width());
    b->satisfied.assign(
        d.satisfied.begin() + static_cast<std::ptrdiff_t>(u(d.satisfied_offset[u(s0)]) * sw),
        d.satisfied.begin() + static_cast<std::ptrdiff_t>(u(d.satisfied_offset[u(s1)]) * sw));
    b->dependency.assign(
        d.dependency.begin() + static_cast<std::ptrdiff_t>(u(d.dependency_offset[u(s0)]) * dw),
        d.dependency.begin() + static_cast<std::ptrdiff_t>(u(d.dependency_offset[u(s1)]) * dw));
    const size_t obs = u(d.info.observation_size());
    b->observation.assign(d.observation.begin() + static_cast<std::ptrdiff_t>(u(s0) * obs),
                          d.observation.begin() + static_cast<std::ptrdiff_t>(u(s1) * obs));
    return ok_status();
  };
}

}  // namespace

std::shared_ptr<const StepStore> StepStore::from_dataset(const Dataset& d) {
  std::shared_ptr<StepStore> s(new StepStore());
  take_tables(d, &s->info_, &s->episode_offset_, &s->level_offset_, &s->satisfied_offset_,
              &s->dependency_offset_, &s->reachable_);
  StoreBuilder b{*s};
  Status st = b.fill(memory_blocks(d), nullptr, StoreOptions{}.block_steps, true);
  RPN_CHECK(st.ok(), "in-memory store: {}", st.ok() ? "" : st.error().message);
  return s;
}

Result<std::shared_ptr<const StepStore>> StepStore::from_episodes(const std::vector<Episode>& eps,
                                                                  int num_entities,
                                                                  int num_predicates) {
  if (eps.empty()) return Error{"no episodes"};
  Dataset d;
  d.info.task = eps.front().task;
  d.info.observation_shape = eps.front().observation_shape;
  d.info.num_objects =
      d.info.observation_shape.empty() ? 0 : static_cast<int>(d.info.observation_shape[0]);
  d.info.num_entities = num_entities;
  d.info.num_predicates = num_predicates;
  const size_t cells = u(d.info.num_cells());
  const size_t obs = u(d.info.observation_size());
  const size_t sw = u(d.info.satisfied_width()), dw = u(d.info.dependency_width());
  for (size_t ei = 0; ei < eps.size(); ++ei) {
    const Episode& ep = eps[ei];
    if (ep.observation_shape != d.info.observation_shape) {
      return Error{fmt::format("episode {}: observation shape ({}) differs from ({})", ei,
                               fmt::join(ep.observation_shape, " x "),
                               fmt::join(d.info.observation_shape, " x "))};
    }
    for (size_t si = 0; si < ep.steps.size(); ++si) {
      const Step& st = ep.steps[si];
      const StepLabels& lab = st.labels;
      const size_t l = u(lab.num_levels);
      auto bad = [&](std::string_view what) {
        return Error{fmt::format("episode {} step {}: {}", ei, si, what)};
      };
      if (st.observation.size() != obs) return bad("observation has the wrong size");
      if (l < 1) return bad("no label levels");
      if (lab.goal.size() != l * cells || lab.goal_mask.size() != l * cells ||
          lab.focus.size() != l * cells || lab.reachable.size() != l) {
        return bad(fmt::format("label arrays do not match L={} E={} P={}", l, num_entities,
                               num_predicates));
      }
      if (lab.satisfied.size() % sw != 0) return bad("satisfied rows have the wrong width");
      if (lab.dependency.size() % dw != 0) return bad("dependency rows have the wrong width");
      d.observation.insert(d.observation.end(), st.observation.begin(), st.observation.end());
      d.goal.insert(d.goal.end(), lab.goal.begin(), lab.goal.end());
      d.goal_mask.insert(d.goal_mask.end(), lab.goal_mask.begin(), lab.goal_mask.end());
      d.focus.insert(d.focus.end(), lab.focus.begin(), lab.focus.end());
      d.reachable.insert(d.reachable.end(), lab.reachable.begin(), lab.reachable.end());
      d.level_offset.push_back(static_cast<int64_t>(d.reachable.size()));
      d.satisfied.insert(d.satisfied.end(), lab.satisfied.begin(), lab.satisfied.end());
      d.satisfied_offset.push_back(static_cast<int64_t>(d.satisfied.size() / sw));
      d.dependency.insert(d.dependency.end(), lab.dependency.begin(), lab.dependency.end());
      d.dependency_offset.push_back(static_cast<int64_t>(d.dependency.size() / dw));
      d.action.push_back(st.action);
    }
    if (ep.steps.empty()) return Error{fmt::format("episode {}: no steps", ei)};
    d.episode_offset.push_back(static_cast<int64_t>(d.action.size()));
  }
  return from_dataset(d);
}

namespace {

// The cache file matches when its header names this file's hash and the tables' sizes.
bool cache_matches(int fd, const std::string& sha, int64_t steps, int64_t levels, int64_t sat,
                   int64_t dep, Header* h) {
  if (!pread_all(fd, h, sizeof(Header), 0)) return false;
  if (std::memcmp(h->magic, kMagic, sizeof(kMagic)) != 0) return false;
  if (std::string(h->sha256, 64) != sha) return false;
  struct stat st;
  if (::fstat(fd, &st) != 0) return false;
  return h->steps == static_cast<uint64_t>(steps) && h->levels == static_cast<uint64_t>(levels) &&
         h->satisfied_rows == static_cast<uint64_t>(sat) &&
         h->dependency_rows == static_cast<uint64_t>(dep) &&
         static_cast<uint64_t>(st.st_size) == kHeaderBytes + h->blob_bytes;
}

}  // namespace

Result<std::shared_ptr<const StepStore>> StepStore::open(const fs::path& path,
                                                         const StoreOptions& options,
                                                         std::string sha256) {
  RPN_RETURN_IF_ERROR(options.validate());
  auto reader = DatasetReader::open(path);
  if (!reader.ok()) return reader.error();
  DatasetReader& rd = **reader;
  std::shared_ptr<StepStore> s(new StepStore());
  const Dataset& t = rd.tables();
  take_tables(t, &s->info_, &s->episode_offset_, &s->level_offset_, &s->satisfied_offset_,
              &s->dependency_offset_, &s->reachable_);
  const bool crop_table = rd.has_crop_table();
  std::vector<int64_t> crop_offset;
  if (crop_table) crop_offset = rd.crop_offset();

  // Block reader over the file: chunk-friendly ascending row ranges.
  BlockReader read = [&](int64_t e0, int64_t e1, Block* b) -> Status {
    const int64_t s0 = t.episode_offset[u(e0)], s1 = t.episode_offset[u(e1)];
    const int64_t l0 = t.level_offset[u(s0)], l1 = t.level_offset[u(s1)];
    using LA = DatasetReader::LevelArray;
    RPN_RETURN_IF_ERROR(rd.read_levels(LA::kGoal, l0, l1 - l0, &b->goal));
    RPN_RETURN_IF_ERROR(rd.read_levels(LA::kGoalMask, l0, l1 - l0, &b->goal_mask));
    RPN_RETURN_IF_ERROR(rd.read_levels(LA::kFocus, l0, l1 - l0, &b->focus));
    const int64_t r0 = t.satisfied_offset[u(s0)], r1 = t.satisfied_offset[u(s1)];
    RPN_RETURN_IF_ERROR(rd.read_satisfied(r0, r1 - r0, &b->satisfied));
    const int64_t q0 = t.dependency_offset[u(s0)], q1 = t.dependency_offset[u(s1)];
    RPN_RETURN_IF_ERROR(rd.read_dependency(q0, q1 - q0, &b->dependency));
    if (crop_table) {
      RPN_RETURN_IF_ERROR(rd.read_crop_index(s0, s1 - s0, &b->crop_index));
      const int64_t c0 = crop_offset[u(e0)], c1 = crop_offset[u(e1)];
      RPN_RETURN_IF_ERROR(rd.read_crops(c0, c1 - c0, &b->crops));
    } else {
      RPN_RETURN_IF_ERROR(rd.read_observation(s0, s1 - s0, &b->observation));
    }
    return ok_status();
  };

  // Small enough: in memory. The estimate counts crops as stored (format 2) or at most S*N.
  StoreBuilder probe{*s};
  probe.layout();
  const int64_t crop_rows =
      crop_table ? rd.sizes().crops : (s->images() ? s->num_steps() * s->info_.num_objects : 0);
  const int64_t estimate = static_cast<int64_t>(s->crops_at_) + crop_rows * s->info_.crop_size();
  const std::vector<int64_t>* file_crops = crop_table ? &crop_offset : nullptr;
  if (estimate <= options.memory_limit_bytes) {
    StoreBuilder b{*s};  // small: quick, no progress line
    RPN_RETURN_IF_ERROR(b.fill(read, file_crops, options.block_steps, true));
    return std::shared_ptr<const StepStore>(std::move(s));
  }

  // File-backed: reuse a matching cache file, else build one (temporary sibling, then rename).
  if (sha256.empty()) {
    auto sha = sha256_file(path);
    if (!sha.ok()) return sha.error();
    sha256 = *sha;
  }
  const fs::path dir = options.cache_dir.empty() ? default_cache_dir() : options.cache_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Error{fmt::format("cache directory {}: {}", dir.string(), ec.message())};
  s->cache_path_ = dir / (sha256 + ".rpnstore");
  const int64_t steps = s->num_steps(), levels = s->level_offset_.back();
  const int64_t sat = s->satisfied_offset_.back(), dep = s->dependency_offset_.back();
  Header h{};
  int fd = ::open(s->cache_path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0 && !cache_matches(fd, sha256, steps, levels, sat, dep, &h)) {
    ::close(fd);
    fd = -1;
  }
  if (fd < 0) {
    const fs::path tmp = temp_path_for(s->cache_path_);
    const int wfd = ::open(tmp.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (wfd < 0) {
      return Error{fmt::format("{}: cannot create the cache file: {}", tmp.string(),
                               std::strerror(errno))};
    }
    StoreBuilder b{*s, wfd};
    Status st = b.fill(read, file_crops, options.block_steps, options.quiet);
    if (st.ok()) {
      std::memcpy(h.magic, kMagic, sizeof(kMagic));
      std::memcpy(h.sha256, sha256.data(), std::min<size_t>(64, sha256.size()));
      h.steps = static_cast<uint64_t>(steps);
      h.levels = static_cast<uint64_t>(levels);
      h.satisfied_rows = static_cast<uint64_t>(sat);
      h.dependency_rows = static_cast<uint64_t>(dep);
      h.crops = static_cast<uint64_t>(s->num_crops_);
      h.objects = static_cast<uint64_t>(s->info_.num_objects);
      h.cells = static_cast<uint64_t>(s->info_.num_cells());
      h.blob_bytes = static_cast<uint64_t>(s->blob_bytes_);
      // The crop rows of every step follow the blob (reloaded on reuse); the header goes last.
      const uint64_t idx_at = kHeaderBytes + h.blob_bytes;
      h.blob_bytes += s->crop_index_.size() * 4;
      if (!pwrite_all(wfd, s->crop_index_.data(), s->crop_index_.size() * 4, idx_at) ||
          !pwrite_all(wfd, &h, sizeof(h), 0) || ::fsync(wfd) != 0) {
        st = write_failure(fmt::format("the cache file {}", tmp.string()));
      }
    }
    ::close(wfd);
    if (st.ok()) st = commit_atomic(tmp, s->cache_path_);
    if (!st.ok()) {
      fs::remove(tmp, ec);
      return st.error();
    }
    fd = ::open(s->cache_path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || !cache_matches(fd, sha256, steps, levels, sat, dep, &h)) {
      if (fd >= 0) ::close(fd);
      return Error{fmt::format("{}: the cache file just written does not read back",
                               s->cache_path_.string())};
    }
  } else {
    // Reused: the regions from the tables and the header, the crop rows from the file.
    StoreBuilder b{*s};
    b.layout();
    s->num_crops_ = static_cast<int64_t>(h.crops);
    const uint64_t idx_bytes = s->images() ? u(steps * s->info_.num_objects) * 4 : 0;
    s->blob_bytes_ = static_cast<int64_t>(h.blob_bytes - idx_bytes);
    const uint64_t want = s->crops_at_ + h.crops * static_cast<uint64_t>(s->info_.crop_size());
    if (want != static_cast<uint64_t>(s->blob_bytes_) || h.objects != u(s->info_.num_objects) ||
        h.cells != u(s->info_.num_cells())) {
      ::close(fd);
      return Error{fmt::format("{}: the cache file does not match the dataset (remove it)",
                               s->cache_path_.string())};
    }
    s->crop_index_.resize(idx_bytes / 4);
    if (!pread_all(fd, s->crop_index_.data(), idx_bytes, kHeaderBytes + u(s->blob_bytes_))) {
      ::close(fd);
      return Error{fmt::format("{}: cannot read the cache file", s->cache_path_.string())};
    }
  }
  s->fd_ = fd;
  return std::shared_ptr<const StepStore>(std::move(s));
}

}  // namespace rpn::data
