#pragma once
// The training loop (docs/decisions.md T-17): Adam, lr 1e-3, batch 128; per epoch train on a
// fresh permutation, validate on the held-out set, append per-head losses, accuracies and timings
// to <out>/metrics.jsonl, checkpoint epoch_<n>.pt and best.pt (lowest validation loss) atomically.
// Deterministic for a seed, for any number of batch workers; --resume continues from the last
// epoch checkpoint (model, optimizer moments and step, epoch, best-so-far) and ends with the same
// weights as an uninterrupted run.
//
//   auto opts = TrainOptions{.kind = ModelKind::kRpn, .out = "runs/x", .epochs = 8};
//   RPN_RETURN_IF_ERROR(opts.validate());
//   auto report = train_model(opts, inputs);   // inputs: open_train_inputs (train_data.h)

#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/data/step_store.h"
#include "rpn/models/model_config.h"

namespace rpn::train {

// Default epoch count (docs/decisions.md T-5).
inline constexpr int kDefaultEpochs = 10;

// How an epoch's training order is drawn (docs/decisions.md D-13).
// * kIid: a uniform permutation of all trainable steps (the grid's default; its results are
//   unchanged by the run sampler's introduction).
// * kRuns: each episode's trainable steps cut into runs of kRunLength consecutive steps, the runs
//   permuted: a batch of 128 holds 16 runs, whose object crops repeat from step to step, so the
//   image encoder sees each distinct crop once (the default for image data).
// * kAuto: kRuns for image observations, else kIid.
enum class Sampler { kAuto, kIid, kRuns };
inline constexpr int kRunLength = 8;
std::string_view sampler_name(Sampler s);
Result<Sampler> parse_sampler(std::string_view name);  // "auto", "iid", "runs"

// The preimage loss (docs/decisions.md T-1, A-4). kMasked (T-1, the default): the mean over the
// cells of the samples whose preimage mask is 1. kReference: the reference's form, the logits and
// targets multiplied by the mask and the mean over all B*E*P cells (a masked sample adds ln 3 per
// cell and no gradient, so the term's gradient shrinks by the fraction of masked-in samples).
enum class PreimageLoss { kMasked, kReference };
std::string_view preimage_loss_name(PreimageLoss l);
Result<PreimageLoss> parse_preimage_loss(std::string_view name);  // "masked", "reference"
struct TrainOptions {
  models::ModelKind kind = models::ModelKind::kRpn;
  std::filesystem::path out;    // run directory
  int epochs = kDefaultEpochs;  // total epochs, >= 1
  uint64_t seed = 0;            // model init and all sampling
  int batch_size = 128;         // samples per step
  double lr = 1e-3;             // Adam learning rate
  int workers = 1;              // batch-building threads (0 = build on the training thread)
  int threads = 1;              // torch intra-op threads
  bool resume = false;          // continue the run in `out` from its last checkpoint
  // With resume, > 0: continue from epoch_<n>.pt instead of the last one; the run's later
  // epochs are discarded first (their checkpoints and metrics lines; best.pt is restored from
  // the best epoch up to n). For a change that only affects later epochs (T-16, R-15).
  int resume_from = 0;
  bool force = false;           // replace an existing run in `out`
  int stop_after = 0;           // > 0: stop after this many epochs in this call (tests, resume)
  std::vector<int> hidden;      // override the default hidden widths (empty = default)
  bool quiet = false;           // no progress bar
  std::string label;            // progress-bar prefix ("kitchen-rpn"); display only, not recorded
  Sampler sampler = Sampler::kAuto;  // training order (validation is always in file order)
  // Goal inputs with or without their Null channel (docs/decisions.md T-12); unset = the
  // model's default (with it, the reference's input).
  std::optional<bool> goal_null_input;
  // Ablation switches (docs/decisions.md ); in the checkpoint's train config when set.
  PreimageLoss preimage_loss = PreimageLoss::kMasked;
  // The reference's dummy dependency row: a step without atom pairs trains the dependency head
  // on an all-zero row (entities 0 and 0, no symbols) labelled 0, instead of no row (D-3).
  bool dummy_dependency_rows = false;
  // > 0: from epoch K + 1 on, the image encoder is frozen (no gradient, no Adam update) and only
  // the heads train, on fixed features (docs/decisions.md T-13). 0: never. Image models only.
  int freeze_encoder_after = 0;
  // > 0: the Adam learning rate of the frozen epochs (T-16); 0: `lr` throughout. Needs
  // freeze_encoder_after > 0. In the train config when set.
  double frozen_lr = 0;
  // Frozen epochs read the encoder's embeddings from a table computed once per call over every
  // crop of the training set (models::encode_all_crops, TF-6) instead of running the encoder on
  // each batch. Off: the encoder runs per batch (the same numbers up to float summation order;
  // for tests). Not recorded in the train config.
  bool frozen_feature_table = true;

  // One line naming the bad field.
  Status validate() const;
  nlohmann::json to_json() const;
};

// What the trainer reads: two step stores (streamed from files: open_train_inputs in
// train_data.h; or records: data::StepStore::from_episodes) plus the domain sizes and provenance.
struct TrainInputs {
  std::shared_ptr<const data::StepStore> train, val;
  std::string domain;  // "doorkey"
  std::string task;    // "doorkey-d2"
  int num_objects = 0, num_entities = 0, num_predicates = 0;
  std::string train_sha256, val_sha256;
};

struct EpochLog {
  int epoch = 0;
  nlohmann::json json;  // the metrics.jsonl line
};

struct TrainReport {
  int epochs_done = 0;  // total epochs in the run directory
  int best_epoch = 0;   // by validation loss
  double best_val_loss = 0;
  int64_t steps = 0;             // optimizer steps in this call
  double train_seconds = 0;      // wall time of the training passes in this call
  double train_cpu_seconds = 0;  // process CPU time of the training passes in this call
  std::vector<EpochLog> epochs;  // every epoch of the run (including resumed ones)
};

Result<TrainReport> train_model(const TrainOptions& options, const TrainInputs& inputs);

// Keeps freed tensor buffers in the heap instead of returning them to the OS (glibc: no mmap'd
// blocks, trim threshold 1 GiB): every training step allocates and frees the same buffers (a
// few MiB on the grid, hundreds on kitchen images), and re-faulting fresh pages cost ~30 % of a
// grid step (docs/decisions.md T-8, TF-2). Process-wide; called by train_model and `rpn bench
// train`. Returns whether glibc accepted every setting.
bool tune_allocator_for_training();

// While alive, threads started after its construction allocate from the main heap tuned above
// (one malloc arena); other arenas always grow by mmap, so trainings on threads of their own
// re-faulted their buffers every step (docs/decisions.md R-13). Construct before starting
// parallel training threads, destroy after joining them.
class SharedHeap {
 public:
  SharedHeap();
  ~SharedHeap();
  SharedHeap(const SharedHeap&) = delete;
  SharedHeap& operator=(const SharedHeap&) = delete;
};

}  // namespace rpn::train
