#pragma once
// Training batches from demonstration records (docs/decisions.md T-2, D-16).
//
// A SampleSet indexes every trainable step (each episode's last, done step is excluded). A sample
// draws, from its batch's own Rng: a level l ~ U{0..L-1}; then goal / goal mask / focus of level
// l, the preimage = level l+1 (loss mask 0 at the leaf), reachable[l], subgoal = leaf goal masked
// by the leaf focus, one random satisfied row and one random dependency row (pooled over levels;
// Q = 0 gives dependency loss mask 0). Batch b of a pass is built from
// Rng(derive_seed(pass_seed, "batch", b)), so the batches are identical for any worker count.
//
// Includes torch (tensors in Batch): include only from models/, train/ and planning/learned/.

#include <torch/types.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/data/records.h"
#include "rpn/data/step_store.h"

namespace rpn::models {

// One batch as tensors. Float32 unless noted; B = number of samples in the batch.
struct Batch {
  torch::Tensor states;            // (B x N x D) or (B x N x 3 x 24 x 24) in [0,1]
  // Image batches may instead carry each distinct crop once (docs/decisions.md, crop dedup):
  // then `states` is undefined and object n of sample b is crops[crop_index[b][n]]. Encoding
  // the U distinct crops once and gathering their embeddings is exact (backward sums the
  // gradients of every use).
  torch::Tensor crops;             // (U x 3 x 24 x 24) in [0,1], U <= B*N distinct crops
  torch::Tensor crop_index;        // (B x N) int64 in [0, U)
  torch::Tensor crop_rows;         // (U) int64: a store row (StepStore::crop) of each crop
  // Optional (U x D): the image encoder's embeddings of `crops`, precomputed while the encoder
  // is frozen (encode_all_crops, docs/decisions.md TF-6); PlannerNet then skips the encoder.
  torch::Tensor crop_embeddings;
  torch::Tensor goal;              // (B x E x P x 3) one-hot of level l's goal
  torch::Tensor focus;             // (B x E x P x 3) one-hot of level l's goal outside focus Null
  torch::Tensor focus_classes;     // (B x E x P) int64 classes of `focus` (RP-only target)
  torch::Tensor preimage_classes;  // (B x E x P) int64 classes of level l+1
  torch::Tensor preimage_mask;     // (B) 1 where l < L-1
  torch::Tensor reachable;         // (B) int64 0/1
  torch::Tensor subgoal_classes;   // (B x E x P) int64 leaf goal masked by the leaf focus
  torch::Tensor sat_entity;        // (B) int64
  torch::Tensor sat_symbols;       // (B x 2P) [value, mask]
  torch::Tensor sat_label;         // (B) int64
  torch::Tensor dep_src;           // (B) int64
  torch::Tensor dep_tgt;           // (B) int64
  torch::Tensor dep_symbols;       // (B x 4P)
  torch::Tensor dep_label;         // (B) int64
  torch::Tensor dep_mask;          // (B) 1 where the step has a dependency row
  int64_t size() const {
    return states.defined() ? states.size(0) : (crop_index.defined() ? crop_index.size(0) : 0);
  }
};

class PlannerNetImpl;  // rpn/models/modules.h

// The image encoder's embeddings (R x D, float32, no autograd) of every crop row of an image
// store, row r = store.crop(r), encoded in row order in chunks of `chunk` rows, so the table is
// the same whoever asks and however batches are drawn. `progress(done, total)` is called after
// each chunk. Errors: a non-image store, a failing cache-file read.
Result<torch::Tensor> encode_all_crops(PlannerNetImpl& net, const data::StepStore& store,
                                       int64_t chunk = 1024,
                                       const std::function<void(int64_t, int64_t)>& progress = {});

// Image batches: each distinct crop once (`crops` + `crop_index`); `states` only on request.
struct SampleOptions {
  // Also fill `states` for image data (B x N x 3 x H x W). Off by default: consumers encode the
  // distinct crops once (docs/decisions.md D-11).
  bool image_states = false;
  // A step without dependency rows gets the reference's dummy row (entities 0 and 0, all-zero
  // symbols, label 0, loss mask 1) instead of loss mask 0 (docs/decisions.md A-5). No extra
  // random draw, so every other sample of a batch is unchanged.
  bool dummy_dependency_rows = false;
};

// The trainable steps of a step store (every step but each episode's last, done one), in store
// order, checked once against (E, P, observation shape).
class SampleSet {
 public:
  // Errors (one line): episodes whose observation shape differs from the first, label arrays of
  // the wrong size, entity indices outside [0, E), no trainable step.
  static Result<SampleSet> create(std::shared_ptr<const std::vector<data::Episode>> episodes,
                                  int num_entities, int num_predicates,
                                  const SampleOptions& options = {});
  // A store (a dataset file or records). Errors: a trainable step without satisfied rows, an
  // observation shape that is neither (N x D) nor (N x H x W x 3), no trainable step.
  static Result<SampleSet> create(std::shared_ptr<const data::StepStore> store,
                                  const SampleOptions& options = {});

  int64_t size() const { return static_cast<int64_t>(steps_.size()); }
  const std::vector<int64_t>& observation_shape() const { return store_->info().observation_shape; }
  int num_entities() const { return store_->info().num_entities; }
  int num_predicates() const { return store_->info().num_predicates; }
  const data::StepStore& store() const { return *store_; }
  // The store step of sample i.
  int64_t step_of(int64_t i) const { return steps_[static_cast<size_t>(i)]; }
  // Samples of episode e are [episode_samples()[e], episode_samples()[e + 1]) (consecutive steps).
  const std::vector<int64_t>& episode_samples() const { return episode_samples_; }

  // Builds the batch of `samples` (indices into this set) with the given seed. Image batches
  // carry each distinct crop once, in order of first appearance (sample-major, object-minor),
  // deduplicated by bytes. Errors only when a file-backed store cannot be read.
  Result<Batch> try_make_batch(std::span<const int64_t> samples, uint64_t seed) const;
  // The same; a read error is fatal (in-memory stores never fail).
  Batch make_batch(std::span<const int64_t> samples, uint64_t seed) const;

 private:
  std::shared_ptr<const data::StepStore> store_;
  std::vector<int64_t> steps_;            // store step of every trainable step
  std::vector<int64_t> episode_samples_;  // (NE + 1)
  SampleOptions options_;
};

// Builds the batches of one pass over `order` in worker threads, handing them out in order.
// workers = 0 builds each batch on the calling thread inside next(). At most 2 x workers batches
// are queued ahead. Batch b covers order[b*batch_size, ...) (the last one may be short).
class BatchLoader {
 public:
  BatchLoader(const SampleSet& set, std::vector<int64_t> order, int batch_size, uint64_t pass_seed,
              int workers);
  ~BatchLoader();
  BatchLoader(const BatchLoader&) = delete;
  BatchLoader& operator=(const BatchLoader&) = delete;

  int64_t num_batches() const { return num_batches_; }
  // The next batch in order, or nullopt after the last or after a read error (then status()).
  std::optional<Batch> next();
  Status status() const;

 private:
  Result<Batch> build(int64_t b) const;
  void work(int worker);

  const SampleSet& set_;
  std::vector<int64_t> order_;
  int batch_size_;
  uint64_t pass_seed_;
  int workers_;
  int64_t num_batches_;
  int64_t next_ = 0;  // next batch handed out

  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::optional<Result<Batch>>> ready_;  // indexed by batch
  std::optional<Error> error_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace rpn::models
