#pragma once
// Demonstration datasets in memory and on disk (HDF5, layout in docs/data-format.md).
//
// In memory a Dataset is a flat struct of arrays: every per-step quantity is concatenated over
// all steps of all episodes, ragged ones (levels, satisfied rows, dependency rows) with an offset
// table of S + 1 entries, so step i's observation and labels are found in O(1):
//   observation  [i * obs_size, (i + 1) * obs_size)
//   levels       [level_offset[i], level_offset[i + 1])       (L_i levels of E x P cells)
//   satisfied    rows [satisfied_offset[i], satisfied_offset[i + 1])
//   dependency   rows [dependency_offset[i], dependency_offset[i + 1])
// The last step of every episode is the end-of-sequence `done` record; trainable_steps() leaves
// it out (docs/decisions.md D-9).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/data/records.h"

namespace rpn::data {

// Bumped whenever the on-disk layout changes. Version 2 stores image observations as a per-episode
// crop table (docs/data-format.md); readers accept versions 1 and 2 and reject others.
inline constexpr int kFormatVersion = 3;
inline constexpr int kOldestReadableFormatVersion = 1;

// Per-dataset metadata (HDF5 attributes of the root group).
struct DatasetInfo {
  int format_version = kFormatVersion;
  std::string task;                        // "doorkey-d2"
  std::string domain;                      // "doorkey"
  int num_objects = 0;                     // N
  int num_entities = 0;                    // E
  int num_predicates = 0;                  // P
  std::vector<int64_t> observation_shape;  // per step, e.g. (N x F)
  std::vector<std::string> action_names;   // `action` values index this
  int done_action = 0;                     // the end-of-sequence action id
  uint64_t seed = 0;                       // the generator's base seed
  std::string generator_config;            // JSON object text (docs/data-format.md)
  std::string git_revision;                // of the binary that generated the data

  int64_t observation_size() const;  // prod(observation_shape)
  int num_cells() const { return num_entities * num_predicates; }
  int satisfied_width() const { return 3 + 2 * num_predicates; }
  int dependency_width() const { return 4 + 4 * num_predicates; }
  // Image observations (N x H x W x 3): stored as a crop table from format version 2 on.
  bool has_images() const { return observation_shape.size() == 4 && observation_shape[3] == 3; }
  int64_t crop_size() const;  // H * W * 3 bytes per object crop (images only)
  bool operator==(const DatasetInfo&) const = default;
};

// Row counts of a dataset (also stored as root attributes).
struct DatasetSizes {
  int64_t episodes = 0;
  int64_t steps = 0;            // S, done records included
  int64_t levels = 0;           // TL = sum of L over steps
  int64_t satisfied_rows = 0;   // R
  int64_t dependency_rows = 0;  // Q
  int64_t goal_atoms = 0;       // G = sum of final-goal atoms over episodes
  int64_t crops = 0;            // C = distinct object crops per episode, summed (images only)
  DatasetSizes& operator+=(const DatasetSizes& o);
  bool operator==(const DatasetSizes&) const = default;
};

// The distinct object crops of one episode, in order of first appearance (step-major, object-minor),
// and for every step the N crop rows its objects show: step s object n = crops row
// index[s * N + n] - base. Byte-exact: two crops share a row iff their bytes are equal.
struct CropTable {
  std::vector<uint8_t> crops;  // (count x crop_size)
  int64_t count = 0;
  std::vector<int32_t> index;  // (steps x N), base + local row
};
// Builds the table of `steps` consecutive observations ((steps x N x crop_size) bytes).
void build_crop_table(std::span<const uint8_t> observations, int64_t steps, int64_t objects,
                      int64_t crop_size, int64_t base, CropTable* out);

// Name and per-step shape of an extra array.
struct ExtraSpec {
  std::string name;
  std::vector<int64_t> shape;
};

// A per-step array besides the observation ("grid_state", ...): (S x prod(shape)) values. On
// disk "grid_state" is uint8, every other extra float32 (docs/data-format.md).
struct ExtraArray {
  std::string name;
  std::vector<int64_t> shape;  // per step
  std::vector<float> data;     // (S x prod(shape))
};

struct Dataset {
  DatasetInfo info;

  // Episodes (num_episodes()).
  std::vector<int64_t> episode_offset{0};  // (num_episodes + 1) first step of each episode
  std::vector<uint64_t> episode_seed;      // accepted instance seed
  std::vector<int32_t> episode_index;      // demonstration index (D-17)
  std::vector<int32_t> episode_rejected;   // unsolvable instances drawn before it (D-4)
  std::vector<int64_t> goal_offset{0};     // (num_episodes + 1) rows into goal_atoms
  std::vector<int32_t> goal_atoms;         // (G x 3): entity, predicate, value

  // Steps (num_steps()).
  std::vector<int32_t> action;                // (S)
  std::vector<uint8_t> observation;           // (S x observation_size)
  std::vector<uint8_t> symbolic;              // (S x E x P) symbolic state before the action
  std::vector<int64_t> level_offset{0};       // (S + 1) into the level arrays
  std::vector<uint8_t> goal;                  // (TL x E x P) level goal values
  std::vector<uint8_t> goal_mask;             // (TL x E x P)
  std::vector<uint8_t> focus;                 // (TL x E x P)
  std::vector<uint8_t> reachable;             // (TL)
  std::vector<int64_t> satisfied_offset{0};   // (S + 1) rows into satisfied
  std::vector<int32_t> satisfied;             // (R x (3 + 2P))
  std::vector<int64_t> dependency_offset{0};  // (S + 1) rows into dependency
  std::vector<int32_t> dependency;            // (Q x (4 + 4P))
  std::vector<ExtraArray> extras;             // same names and shapes for every step

  int64_t num_episodes() const { return static_cast<int64_t>(episode_offset.size()) - 1; }
  int64_t num_steps() const { return static_cast<int64_t>(action.size()); }
  int64_t num_levels_total() const { return static_cast<int64_t>(reachable.size()); }
  DatasetSizes sizes() const;
  std::vector<ExtraSpec> extra_specs() const;

  // O(1) views of step i (precondition: 0 <= i < num_steps()).
  int num_levels(int64_t i) const {
    return static_cast<int>(level_offset[static_cast<size_t>(i) + 1] -
                            level_offset[static_cast<size_t>(i)]);
  }
  std::span<const uint8_t> observation_of(int64_t i) const;
  std::span<const uint8_t> symbolic_of(int64_t i) const;
  // Level `level` of step i (0 = final-goal level): (E x P) cells.
  std::span<const uint8_t> goal_of(int64_t i, int level) const;
  std::span<const uint8_t> goal_mask_of(int64_t i, int level) const;
  std::span<const uint8_t> focus_of(int64_t i, int level) const;
  bool reachable_of(int64_t i, int level) const;
  int64_t num_satisfied_rows(int64_t i) const;
  int64_t num_dependency_rows(int64_t i) const;
  std::span<const int32_t> satisfied_row(int64_t i, int64_t r) const;   // (3 + 2P)
  std::span<const int32_t> dependency_row(int64_t i, int64_t r) const;  // (4 + 4P)

  // The episode a step belongs to (binary search) and whether it is that episode's last step.
  int64_t episode_of(int64_t i) const;
  bool is_last_step(int64_t i) const;
  // Every step except each episode's last (the `done` record), ascending.
  std::vector<int64_t> trainable_steps() const;

  // Removes every episode (keeps `info` and the arrays' capacity, for reuse).
  void clear();
  // Appends a recorded episode; its shapes must match `info` (checked: a mismatch is a bug).
  void append(const Episode& episode);
  // Appends every episode of `other`. Error when the infos differ (other than seed/config).
  Status append(const Dataset& other);
  // Rebuilds episode e as records (precondition: 0 <= e < num_episodes()).
  Episode episode(int64_t e) const;
};

struct WriteOptions {
  // Chunked + shuffle + deflate(1) when true; contiguous and uncompressed otherwise (fast
  // intermediate files such as generation shards).
  bool compress = true;
};

// Writes a file in parts, for datasets larger than memory: the file is sized for `total` rows up
// front, parts are appended in order, finish() checks the counts and renames the temporary
// sibling into place (atomic). Destroying an unfinished writer removes the temporary. The bytes
// depend only on the appended data, `total`, `extras` and the options (no timestamps).
class DatasetWriter {
 public:
  static Result<std::unique_ptr<DatasetWriter>> create(const std::filesystem::path& path,
                                                       const DatasetInfo& info,
                                                       const DatasetSizes& total,
                                                       const std::vector<ExtraSpec>& extras,
                                                       const WriteOptions& options = {});
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // Error when the part's info (other than seed and generator_config) or extras differ, or the
  // file would overflow.
  Status append(const Dataset& part);
  Status finish();

 private:
  DatasetWriter();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes a whole dataset atomically (DatasetWriter with one part). Deterministic bytes.
Status write_dataset(const std::filesystem::path& path, const Dataset& dataset,
                     const WriteOptions& options = {});

// A dataset file opened for reading in parts (streaming): the root attributes and the small
// per-episode / per-step tables are read and validated at open (episode, goal, level, satisfied
// and dependency offsets, goal atoms, seeds, actions, reachable); the bulk arrays are read as row
// ranges on demand, each range checked like the whole-file reader checks the whole array. Reading
// ranges in ascending order decompresses every chunk once. Not thread-safe (HDF5).
class DatasetReader {
 public:
  static Result<std::unique_ptr<DatasetReader>> open(const std::filesystem::path& path);
  ~DatasetReader();
  DatasetReader(const DatasetReader&) = delete;
  DatasetReader& operator=(const DatasetReader&) = delete;

  const DatasetInfo& info() const;
  const DatasetSizes& sizes() const;  // crops = -1 for a format-1 image file (no crop table)
  // The small tables in a Dataset whose bulk arrays (observation, symbolic, goal, goal_mask,
  // focus, satisfied, dependency, extras) are empty.
  const Dataset& tables() const;
  bool has_crop_table() const;  // format >= 2 with image observations
  const std::vector<int64_t>& crop_offset() const;  // (NE + 1) crop rows per episode (crop table)

  // Steps [first, first + count): observations (files without a crop table), crop rows.
  Status read_observation(int64_t first, int64_t count, std::vector<uint8_t>* out);
  Status read_crop_index(int64_t first, int64_t count, std::vector<int32_t>* out);
  Status read_symbolic(int64_t first, int64_t count, std::vector<uint8_t>* out);
  // Crop rows [first, first + count) (files with a crop table): (count x crop_size).
  Status read_crops(int64_t first, int64_t count, std::vector<uint8_t>* out);
  // Level rows [first, first + count) of levels/goal, levels/goal_mask or levels/focus.
  enum class LevelArray { kGoal, kGoalMask, kFocus };
  Status read_levels(LevelArray which, int64_t first, int64_t count, std::vector<uint8_t>* out);
  // Label rows [first, first + count), range-checked against their step's levels and E.
  Status read_satisfied(int64_t first, int64_t count, std::vector<int32_t>* out);
  Status read_dependency(int64_t first, int64_t count, std::vector<int32_t>* out);
  // Every extra array, whole.
  Status read_extras(std::vector<ExtraArray>* out);

 private:
  DatasetReader();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads and validates a whole file. Errors (one line, naming the file): not an HDF5 file,
// truncated or corrupt data, a wrong format version, missing or inconsistent arrays.
Result<Dataset> read_dataset(const std::filesystem::path& path);
// The same into an existing Dataset, reusing its arrays' capacity.
Status read_dataset_into(const std::filesystem::path& path, Dataset* out);
// Only the root attributes (cheap; used to check a shard's configuration and size a merge).
Result<DatasetInfo> read_dataset_info(const std::filesystem::path& path);
Result<DatasetSizes> read_dataset_sizes(const std::filesystem::path& path);

// A 16-hex-digit hash of the recorded content (episode offsets and seeds, actions, observations,
// symbolic states, levels, goals, masks, focus, reachable, satisfied and dependency rows), not of
// the file: equal for equal data whatever the git revision recorded in the file's attributes.
std::string content_hash(const Dataset& dataset);

}  // namespace rpn::data
