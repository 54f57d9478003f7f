#pragma once
// What the batch builder reads of a dataset, step by step, without holding the dataset in memory
// (docs/decisions.md D-12). Small per-step tables live in memory (episode, level, satisfied and
// dependency offsets, reachable flags, the crop rows of every step); the bulk lives in one flat
// "blob" with this layout:
//   levels      (TL x 3 x ceil(E*P / 8)) bit-packed goal | goal mask | focus (bit = value != 0)
//   satisfied   (R x (3 + 2P)) int32, as in the file
//   dependency  (Q x (4 + 4P)) int32
//   observation (S x prod(observation_shape)) uint8   -- non-image datasets
//   crops       (C x H x W x 3) uint8, each episode's distinct crops once -- image datasets
// The blob is a byte vector when it is small (<= StoreOptions::memory_limit_bytes) and otherwise a
// one-time local cache file (<cache_dir>/<sha256 of the dataset file>.rpnstore, written atomically
// with a checked header) read with pread: the page cache holds it, not the process.
//
// Opening a file reads it once, in bounded row blocks (DatasetReader), so peak memory does not
// grow with the file. Every read is thread-safe (batch workers share one store).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/data/dataset.h"
#include "rpn/data/records.h"

namespace rpn::data {

struct StoreOptions {
  std::filesystem::path cache_dir;           // cache files; empty = default_cache_dir()
  int64_t memory_limit_bytes = int64_t{256} << 20;  // a bulk this small stays in memory
  int64_t block_steps = 2048;                // steps per read block while opening a file
  bool quiet = true;  // no progress line while building a cache file (in-memory builds: never)

  Status validate() const;
};

// $RPN_CACHE_DIR, else $XDG_CACHE_HOME/rpn, else $HOME/.cache/rpn, else /tmp/rpn-cache.
std::filesystem::path default_cache_dir();

class StepStore {
 public:
  // A dataset file (one pass over it; the cache file is reused when it matches the file's hash).
  // `sha256` is the file's SHA-256 when the caller has it (else it is computed).
  static Result<std::shared_ptr<const StepStore>> open(const std::filesystem::path& path,
                                                       const StoreOptions& options,
                                                       std::string sha256 = "");
  // A dataset in memory (the blob stays in memory).
  static std::shared_ptr<const StepStore> from_dataset(const Dataset& dataset);
  // Episodes in memory, with E and P given (records need not carry symbolic states). Errors:
  // episodes whose observation shape differs from the first, label arrays of the wrong size.
  static Result<std::shared_ptr<const StepStore>> from_episodes(const std::vector<Episode>& eps,
                                                                int num_entities,
                                                                int num_predicates);
  ~StepStore();
  StepStore(const StepStore&) = delete;
  StepStore& operator=(const StepStore&) = delete;

  const DatasetInfo& info() const { return info_; }
  bool images() const { return info_.has_images(); }
  bool file_backed() const { return fd_ >= 0; }
  const std::filesystem::path& cache_path() const { return cache_path_; }  // empty in memory
  int64_t num_episodes() const { return static_cast<int64_t>(episode_offset_.size()) - 1; }
  int64_t num_steps() const { return static_cast<int64_t>(level_offset_.size()) - 1; }
  int64_t episode_begin(int64_t e) const { return episode_offset_[static_cast<size_t>(e)]; }
  int64_t episode_end(int64_t e) const { return episode_offset_[static_cast<size_t>(e) + 1]; }
  int64_t num_crops() const { return num_crops_; }
  int64_t blob_bytes() const { return blob_bytes_; }

  // Step i (0 <= i < num_steps()).
  int num_levels(int64_t i) const {
    return static_cast<int>(level_offset_[static_cast<size_t>(i) + 1] -
                            level_offset_[static_cast<size_t>(i)]);
  }
  bool reachable(int64_t i, int level) const {
    return reachable_[static_cast<size_t>(level_offset_[static_cast<size_t>(i)] + level)] != 0;
  }
  int64_t num_satisfied_rows(int64_t i) const {
    return satisfied_offset_[static_cast<size_t>(i) + 1] - satisfied_offset_[static_cast<size_t>(i)];
  }
  int64_t num_dependency_rows(int64_t i) const {
    return dependency_offset_[static_cast<size_t>(i) + 1] -
           dependency_offset_[static_cast<size_t>(i)];
  }
  // Image datasets: the N crop rows of step i's objects.
  std::span<const int32_t> crop_rows(int64_t i) const {
    const size_t n = static_cast<size_t>(info_.num_objects);
    return {crop_index_.data() + static_cast<size_t>(i) * n, n};
  }

  // Bulk reads. Each returns a pointer to the bytes: into the in-memory blob, or into `scratch`
  // (resized) after a pread. Errors only for a failing cache file read.
  size_t level_part_bytes() const { return level_part_bytes_; }  // ceil(E*P / 8)
  // Packed level `level` of step i: 3 parts (goal, goal mask, focus) of level_part_bytes().
  Result<const uint8_t*> level(int64_t i, int level, std::vector<uint8_t>* scratch) const;
  Result<const int32_t*> satisfied_row(int64_t i, int64_t r, std::vector<uint8_t>* scratch) const;
  Result<const int32_t*> dependency_row(int64_t i, int64_t r, std::vector<uint8_t>* scratch) const;
  Result<const uint8_t*> observation(int64_t i, std::vector<uint8_t>* scratch) const;  // non-image
  Result<const uint8_t*> crop(int64_t row, std::vector<uint8_t>* scratch) const;       // images

  static bool bit(const uint8_t* part, int64_t cell) { return (part[cell >> 3] >> (cell & 7)) & 1; }

 private:
  StepStore() = default;
  Result<const uint8_t*> bytes(uint64_t offset, size_t n, std::vector<uint8_t>* scratch) const;
  friend struct StoreBuilder;

  DatasetInfo info_;
  std::vector<int64_t> episode_offset_{0}, level_offset_{0}, satisfied_offset_{0},
      dependency_offset_{0};
  std::vector<uint8_t> reachable_;
  std::vector<int32_t> crop_index_;  // (S x N) images
  int64_t num_crops_ = 0;
  size_t level_part_bytes_ = 0;
  // Blob regions (byte offsets).
  uint64_t levels_at_ = 0, satisfied_at_ = 0, dependency_at_ = 0, observation_at_ = 0,
           crops_at_ = 0;
  int64_t blob_bytes_ = 0;
  std::vector<uint8_t> memory_;  // the blob when in memory
  int fd_ = -1;                  // the cache file when file-backed
  std::filesystem::path cache_path_;
};

}  // namespace rpn::data
