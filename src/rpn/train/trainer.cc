#include "rpn/train/trainer.h"

#include <fmt/format.h>
#include <malloc.h>
#include <unistd.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>

#include "rpn/base/files.h"
#include "rpn/base/progress.h"
#include "rpn/base/provenance.h"
#include "rpn/base/rng.h"
#include "rpn/base/timer.h"
#include "rpn/models/batch.h"
#include "rpn/models/checkpoint.h"
#include "rpn/models/modules.h"
#include "rpn/train/epoch_order.h"
#include "rpn/train/flat_adam.h"
#include "rpn/train/losses.h"

namespace rpn::train {

namespace fs = std::filesystem;

Status TrainOptions::validate() const {
  if (out.empty()) return Error{"--out: the run directory is required"};
  if (epochs < 1 || epochs > 100000)
    return Error{fmt::format("--epochs {}: must be in 1..100000", epochs)};
  if (batch_size < 1 || batch_size > 65536) {
    return Error{fmt::format("--batch {}: must be in 1..65536", batch_size)};
  }
  if (!(lr > 0) || !std::isfinite(lr)) return Error{fmt::format("--lr {}: must be positive", lr)};
  if (workers < 0 || workers > 64)
    return Error{fmt::format("--workers {}: must be in 0..64", workers)};
  if (threads < 1 || threads > 64)
    return Error{fmt::format("--threads {}: must be in 1..64", threads)};
  if (stop_after < 0) return Error{"--stop-after: must be >= 0"};
  if (resume && force) return Error{"--resume and --force exclude each other"};
  if (resume_from < 0 || resume_from > 100000) {
    return Error{fmt::format("--resume-from {}: must be in 1..100000", resume_from)};
  }
  if (resume_from > 0 && !resume) return Error{"--resume-from: needs --resume"};
  if (freeze_encoder_after < 0 || freeze_encoder_after > 100000) {
    return Error{fmt::format("--freeze-encoder-after {}: must be in 0..100000",
                             freeze_encoder_after)};
  }
  if (frozen_lr < 0 || !std::isfinite(frozen_lr)) {
    return Error{fmt::format("--frozen-lr {}: must be positive (or 0: --lr)", frozen_lr)};
  }
  if (frozen_lr > 0 && freeze_encoder_after == 0) {
    return Error{"--frozen-lr: needs --freeze-encoder-after (there are no frozen epochs)"};
  }
  for (int h : hidden) {
    if (h <= 0) return Error{fmt::format("--hidden: width {} is not positive", h)};
  }
  return ok_status();
}

nlohmann::json TrainOptions::to_json() const {
  nlohmann::json j = {{"model", models::model_kind_name(kind)},
                      {"epochs", epochs},
                      {"seed", seed},
                      {"batch_size", batch_size},
                      {"lr", lr},
                      {"workers", workers},
                      {"threads", threads},
                      {"hidden", hidden}};
  // Absent = auto, so the configs of earlier runs (and reproduce stages) stay valid.
  if (sampler != Sampler::kAuto) j["sampler"] = sampler_name(sampler);
  if (goal_null_input) j["goal_null_input"] = *goal_null_input;  // absent: the model default
  // Likewise absent at their defaults.
  if (preimage_loss != PreimageLoss::kMasked) j["preimage_loss"] = preimage_loss_name(preimage_loss);
  if (dummy_dependency_rows) j["dummy_dependency_rows"] = true;
  if (freeze_encoder_after > 0) j["freeze_encoder_after"] = freeze_encoder_after;
  if (frozen_lr > 0) j["frozen_lr"] = frozen_lr;
  return j;
}

std::string_view preimage_loss_name(PreimageLoss l) {
  return l == PreimageLoss::kReference ? "reference" : "masked";
}

Result<PreimageLoss> parse_preimage_loss(std::string_view name) {
  for (PreimageLoss l : {PreimageLoss::kMasked, PreimageLoss::kReference}) {
    if (name == preimage_loss_name(l)) return l;
  }
  return Error{fmt::format("--preimage-loss '{}': expected masked or reference", name)};
}

std::string_view sampler_name(Sampler s) {
  switch (s) {
    case Sampler::kAuto: return "auto";
    case Sampler::kIid: return "iid";
    case Sampler::kRuns: return "runs";
  }
  return "auto";
}

Result<Sampler> parse_sampler(std::string_view name) {
  for (Sampler s : {Sampler::kAuto, Sampler::kIid, Sampler::kRuns}) {
    if (name == sampler_name(s)) return s;
  }
  return Error{fmt::format("--sampler '{}': expected auto, iid or runs", name)};
}

namespace {

// The files a run writes into its directory: epoch_<n>.pt, best.pt, metrics.jsonl (their
// temporaries are counted by clear_owned_directory).
bool is_run_file(std::string_view name) {
  static const std::regex re("epoch_[0-9]+\\.pt|best\\.pt|metrics\\.jsonl");
  return std::regex_match(name.begin(), name.end(), re);
}

// The highest n with <dir>/epoch_<n>.pt, or 0.
int last_epoch_checkpoint(const fs::path& dir) {
  int best = 0;
  const std::regex re("epoch_([0-9]+)\\.pt");
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, m, re)) best = std::max(best, std::stoi(m[1].str()));
  }
  return best;
}

std::string metrics_text(const std::vector<EpochLog>& logs) {
  std::string out;
  for (const auto& l : logs) out += l.json.dump() + "\n";
  return out;
}

// Earlier epochs' lines of metrics.jsonl (resume), up to and including `last_epoch`.
Result<std::vector<EpochLog>> read_metrics(const fs::path& path, int last_epoch) {
  std::vector<EpochLog> logs;
  if (!fs::exists(path)) return logs;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      auto j = nlohmann::json::parse(line);
      const int e = j.at("epoch").get<int>();
      if (e <= last_epoch) logs.push_back({e, j});
    } catch (const nlohmann::json::exception&) {
      return Error{fmt::format("{}: a line is not a metrics record", path.string())};
    }
  }
  return logs;
}

// Rewinds the run in `dir` to epoch `kept.meta.epoch` (its loaded checkpoint): removes the later
// epoch_<n>.pt, cuts metrics.jsonl after it and rewrites best.pt from the best epoch up to it
// (kept.meta.extra["best_epoch"]). Every step leaves a resumable directory.
Status discard_epochs_after(const fs::path& dir, models::LoadedModel& kept) {
  const int last = kept.meta.epoch;
  const int best = kept.meta.extra.value("best_epoch", 0);
  if (best < 1 || best > last) {
    return Error{fmt::format("--resume-from {}: epoch_{}.pt names no best epoch up to it", last,
                             last)};
  }
  // best.pt first: while later epochs remain, a rerun still resumes correctly from them.
  if (best == last) {
    RPN_RETURN_IF_ERROR(models::save_checkpoint(dir / "best.pt", kept.meta, kept.net));
  } else {
    auto b = models::load_checkpoint(dir / fmt::format("epoch_{}.pt", best));
    if (!b.ok()) return Error{fmt::format("--resume-from {}: {}", last, b.error().message)};
    RPN_RETURN_IF_ERROR(models::save_checkpoint(dir / "best.pt", b->meta, b->net));
  }
  auto logs = read_metrics(dir / "metrics.jsonl", last);
  if (!logs.ok()) return logs.error();
  RPN_RETURN_IF_ERROR(write_file_atomic(dir / "metrics.jsonl", metrics_text(*logs)));
  for (int e = last_epoch_checkpoint(dir); e > last; e = last_epoch_checkpoint(dir)) {
    std::error_code ec;
    fs::remove(dir / fmt::format("epoch_{}.pt", e), ec);
    if (ec) return Error{fmt::format("--resume-from {}: cannot remove epoch_{}.pt: {}", last, e,
                                     ec.message())};
  }
  return ok_status();
}

struct PassResult {
  Metrics metrics;
  int64_t steps = 0;
  double seconds = 0, cpu_seconds = 0;
};

}  // namespace

Sampler resolve_sampler(Sampler requested, bool images) {
  if (requested != Sampler::kAuto) return requested;
  return images ? Sampler::kRuns : Sampler::kIid;
}

// The training order of one epoch (docs/decisions.md D-13).
std::vector<int64_t> epoch_order(const models::SampleSet& set, Sampler sampler, uint64_t seed,
                                 int epoch) {
  Rng rng(derive_seed(seed, "epoch", static_cast<uint64_t>(epoch)));
  std::vector<int64_t> order;
  order.reserve(static_cast<size_t>(set.size()));
  if (sampler == Sampler::kIid) {
    for (int v : rng.permutation(static_cast<int>(set.size()))) order.push_back(v);
    return order;
  }
  // Runs of kRunLength consecutive samples of one episode (the last run of an episode shorter).
  std::vector<int64_t> starts;
  const auto& es = set.episode_samples();
  for (size_t e = 0; e + 1 < es.size(); ++e) {
    for (int64_t a = es[e]; a < es[e + 1]; a += kRunLength) starts.push_back(a);
  }
  for (int r : rng.permutation(static_cast<int>(starts.size()))) {
    const int64_t a = starts[static_cast<size_t>(r)];
    const int64_t end = *std::upper_bound(es.begin(), es.end(), a);
    for (int64_t i = a; i < std::min<int64_t>(a + kRunLength, end); ++i) order.push_back(i);
  }
  return order;
}

bool tune_allocator_for_training() {
  // Any mmap threshold leaves the blocks above it (a kitchen batch's conv1 activation is ~340 MiB)
  // to be mmapped and faulted in afresh every step; M_MMAP_MAX = 0 serves every block from the
  // heap and the trim threshold keeps freed ones mapped (docs/decisions.md TF-2).
  const bool no_mmap = mallopt(M_MMAP_MAX, 0) == 1;
  const bool no_trim = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  const bool top_pad = mallopt(M_TOP_PAD, 64 << 20) == 1;
  return no_mmap && no_trim && top_pad;
}

SharedHeap::SharedHeap() {
  // Threads other than the main one get their own arenas, which glibc always grows by mmap
  // (heaps of 64 MiB, larger blocks mmapped directly), so two trainings on two threads faulted
  // their buffers in afresh every step (29 % system time, R-13). With one arena every thread
  // started from now on allocates from the tuned sbrk heap.
  tune_allocator_for_training();
  mallopt(M_ARENA_MAX, 1);
}

SharedHeap::~SharedHeap() {
  // glibc's default limit (8 arenas per core on 64-bit) for the threads started later, e.g.
  // evaluation workers, which allocate often and would contend for one arena.
  const long cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
  mallopt(M_ARENA_MAX, static_cast<int>(8 * cores));
}

namespace {

// Both step stores are non-empty and of the inputs' domain sizes.
Status check_inputs(const TrainInputs& inputs) {
  if (!inputs.train || inputs.train->num_episodes() == 0) {
    return Error{"training data: no episodes"};
  }
  if (!inputs.val || inputs.val->num_episodes() == 0) return Error{"validation data: no episodes"};
  for (const auto* s : {inputs.train.get(), inputs.val.get()}) {
    if (s->info().num_entities != inputs.num_entities ||
        s->info().num_predicates != inputs.num_predicates) {
      return Error{fmt::format("{} data: E/P differ from the inputs' domain sizes",
                               s == inputs.train.get() ? "training" : "validation")};
    }
  }
  return ok_status();
}

// The model config: defaults for the kind and sizes, optional hidden widths.
Result<models::ModelConfig> training_config(const TrainOptions& options, const TrainInputs& inputs,
                                            const std::vector<int64_t>& observation_shape) {
  auto config =
      models::default_model_config(options.kind, inputs.domain, inputs.task, inputs.num_objects,
                                   inputs.num_entities, inputs.num_predicates, observation_shape);
  if (auto st = config.validate(); !st.ok()) return Error{"training data: " + st.error().message};
  if (options.goal_null_input) config.goal_null_input = *options.goal_null_input;
  if (options.freeze_encoder_after > 0 &&
      config.observation_kind() != models::ObservationKind::kImages) {
    return Error{fmt::format("--freeze-encoder-after: a {} model has no image encoder to freeze",
                             inputs.domain)};
  }
  if (!options.hidden.empty()) {
    config.hidden = options.hidden;
    if (auto st = config.validate(); !st.ok()) return Error{"--hidden: " + st.error().message};
  }
  return config;
}

// Whether the checkpoint of epoch start_epoch in `dir` continues this run: the same model, data,
// seed, batch size, learning rate, sampler and loss form, and a freeze that has not taken effect
// differently.
Status check_resumable(const models::LoadedModel& loaded, const models::ModelConfig& config,
                       const TrainOptions& options, const TrainInputs& inputs, const fs::path& dir,
                       int start_epoch) {
  const auto& m = loaded.meta;
  if (m.model.to_json() != config.to_json()) {
    return Error{fmt::format("--resume: {} holds a different model config", dir.string())};
  }
  if (m.data_sha256 != inputs.train_sha256 || m.val_sha256 != inputs.val_sha256) {
    return Error{fmt::format("--resume: {} was trained on different data files", dir.string())};
  }
  const auto& t = m.train;
  if (t.value("seed", uint64_t{0}) != options.seed ||
      t.value("batch_size", 0) != options.batch_size || t.value("lr", 0.0) != options.lr) {
    return Error{
        fmt::format("--resume: {} used another seed, batch size or learning rate", dir.string())};
  }
  if (t.value("sampler", std::string("auto")) != sampler_name(options.sampler)) {
    return Error{fmt::format("--resume: {} used another sampler", dir.string())};
  }
  if (t.value("preimage_loss", std::string("masked")) !=
          preimage_loss_name(options.preimage_loss) ||
      t.value("dummy_dependency_rows", false) != options.dummy_dependency_rows) {
    return Error{
        fmt::format("--resume: {} used another loss form or dependency rows", dir.string())};
  }
  // The freeze epoch may change while it has not taken effect in the epochs done (T-13): a run
  // extended with a freeze, or with a later one, equals one trained so from the start.
  const int old_freeze = t.value("freeze_encoder_after", 0);
  const bool old_took_effect = old_freeze > 0 && old_freeze < start_epoch;
  const bool new_takes_effect =
      options.freeze_encoder_after > 0 && options.freeze_encoder_after < start_epoch;
  if ((old_took_effect || new_takes_effect) && old_freeze != options.freeze_encoder_after) {
    return Error{
        fmt::format("--resume: {} froze its encoder after epoch {}, not {}, in the epochs it holds",
                    dir.string(), old_freeze, options.freeze_encoder_after)};
  }
  // Likewise the frozen epochs' learning rate (T-16): fixed once a frozen epoch is done.
  const double old_frozen_lr = t.value("frozen_lr", 0.0);
  if (old_took_effect && old_frozen_lr != options.frozen_lr) {
    return Error{fmt::format("--resume: {} trained its frozen epochs with --frozen-lr {}, not {}",
                             dir.string(), old_frozen_lr, options.frozen_lr)};
  }
  if (!loaded.optimizer.has_value()) {
    return Error{fmt::format("--resume: epoch_{}.pt has no optimizer state", start_epoch)};
  }
  return ok_status();
}

// Where a run starts: epoch 0, or the checkpoint it resumes from.
struct RunStart {
  int start_epoch = 0;
  std::optional<models::LoadedModel> resumed;
};

// The run directory: fresh, cleared of an earlier run's files (--force) or resumed (--resume).
Result<RunStart> prepare_run_dir(const TrainOptions& options, const TrainInputs& inputs,
                                 const models::ModelConfig& config) {
  const fs::path& dir = options.out;
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir, ec)) && !fs::is_directory(dir, ec)) {
    return Error{fmt::format("--out {}: exists and is not a directory", dir.string())};
  }
  const bool exists = fs::exists(dir, ec) && !fs::is_empty(dir, ec);
  RunStart run;
  int& start_epoch = run.start_epoch;
  std::optional<models::LoadedModel>& resumed = run.resumed;
  int last_epoch = 0;
  if (exists && options.resume) {
    last_epoch = last_epoch_checkpoint(dir);
    if (last_epoch == 0) {
      return Error{fmt::format("--resume: no epoch_<n>.pt checkpoint in {}", dir.string())};
    }
    start_epoch = options.resume_from > 0 ? options.resume_from : last_epoch;
    if (!fs::exists(dir / fmt::format("epoch_{}.pt", start_epoch))) {
      return Error{fmt::format("--resume-from {}: no epoch_{}.pt in {}", start_epoch, start_epoch,
                               dir.string())};
    }
    auto loaded = models::load_checkpoint(dir / fmt::format("epoch_{}.pt", start_epoch));
    if (!loaded.ok()) return loaded.error();
    RPN_RETURN_IF_ERROR(check_resumable(*loaded, config, options, inputs, dir, start_epoch));
    resumed = std::move(*loaded);
    if (start_epoch < last_epoch) RPN_RETURN_IF_ERROR(discard_epochs_after(dir, *resumed));
  } else if (exists && !options.force) {
    return Error{fmt::format(
        "--out {}: the run directory exists (use --force to replace it or --resume to continue)",
        dir.string())};
  } else if (options.resume) {
    return Error{fmt::format("--resume: nothing to resume in {}", dir.string())};
  } else if (exists) {
    RPN_RETURN_IF_ERROR(clear_owned_directory(dir, is_run_file));
  }
  fs::create_directories(dir, ec);
  if (ec) return Error{fmt::format("--out {}: cannot create: {}", dir.string(), ec.message())};
  return run;
}

// The frozen encoder's embeddings of every crop row of the training set, (R x D).
Result<torch::Tensor> encode_feature_table(const TrainOptions& options, models::PlannerNet& net,
                                           const models::SampleSet& train_set) {
  const int64_t rows = train_set.store().num_crops();
  Progress progress(fmt::format("{}{}encoding {} crops for the frozen epochs", options.label,
                                options.label.empty() ? "" : " ", rows),
                    rows, options.quiet);
  int64_t shown = 0;
  auto table = models::encode_all_crops(*net, train_set.store(), 1024, [&](int64_t done, int64_t) {
    progress.advance(done - shown);
    shown = done;
  });
  if (!table.ok()) return table.error();
  progress.finish();
  return std::move(*table);
}

// One training epoch: a fresh permutation per epoch; batch b seeded by (seed, epoch, b).
Result<PassResult> train_pass(const TrainOptions& options, const models::SampleSet& train_set,
                              Sampler sampler, int epoch, models::PlannerNet& net,
                              FlatAdam& optimizer, torch::Tensor& feature_table) {
  PassResult tr;
  std::vector<int64_t> order = epoch_order(train_set, sampler, options.seed, epoch);
  net->train();
  // T-13: from epoch K + 1 on, the encoder neither gets a gradient (its backward is skipped)
  // nor an update.
  const bool frozen = options.freeze_encoder_after > 0 && epoch > options.freeze_encoder_after;
  for (auto& p : net->named_parameters()) {
    if (p.key().rfind("encoder.", 0) == 0) p.value().set_requires_grad(!frozen);
  }
  optimizer.set_frozen("encoder.", frozen);
  optimizer.set_lr(frozen && options.frozen_lr > 0 ? options.frozen_lr : options.lr);
  const Stopwatch wall;
  const double cpu0 = process_cpu_seconds();
  if (frozen && options.frozen_feature_table && train_set.store().images() &&
      !feature_table.defined()) {
    auto table = encode_feature_table(options, net, train_set);
    if (!table.ok()) return table.error();
    feature_table = std::move(*table);
  }
  models::BatchLoader loader(train_set, std::move(order), options.batch_size,
                             derive_seed(options.seed, "train", static_cast<uint64_t>(epoch)),
                             options.workers);
  Progress progress(fmt::format("{}{}epoch {}/{}", options.label, options.label.empty() ? "" : " ",
                                epoch, options.epochs),
                    loader.num_batches(), options.quiet);
  while (auto batch = loader.next()) {
    if (frozen && feature_table.defined()) {
      batch->crop_embeddings = feature_table.index_select(0, batch->crop_rows);  // (U x D)
    }
    auto out = net->forward(*batch);
    auto losses = compute_losses(out, *batch, options.preimage_loss);
    optimizer.zero_grad();
    losses.total.backward();
    optimizer.step();
    tr.metrics.add(out, *batch, losses);
    ++tr.steps;
    progress.advance();
  }
  RPN_RETURN_IF_ERROR(loader.status());
  progress.finish();
  tr.seconds = wall.seconds();
  tr.cpu_seconds = process_cpu_seconds() - cpu0;
  return tr;
}

// Validation on the held-out file, every epoch, with the same draws each time.
Result<PassResult> validate_pass(const TrainOptions& options, const models::SampleSet& val_set,
                                 const std::vector<int64_t>& val_order, models::PlannerNet& net) {
  PassResult va;
  net->eval();
  torch::NoGradGuard no_grad;
  const Stopwatch wall;
  models::BatchLoader loader(val_set, val_order, options.batch_size,
                             derive_seed(options.seed, "val", 0), options.workers);
  while (auto batch = loader.next()) {
    auto out = net->forward(*batch);
    va.metrics.add(out, *batch, compute_losses(out, *batch, options.preimage_loss));
    ++va.steps;
  }
  RPN_RETURN_IF_ERROR(loader.status());
  va.seconds = wall.seconds();
  return va;
}

}  // namespace

Result<TrainReport> train_model(const TrainOptions& options, const TrainInputs& inputs) {
  RPN_RETURN_IF_ERROR(options.validate());
  tune_allocator_for_training();
  torch::set_num_threads(options.threads);
  RPN_RETURN_IF_ERROR(check_inputs(inputs));

  // Samples of both files. Image batches carry only the crop table (PlannerNet::encode encodes
  // each distinct crop once).
  const models::SampleOptions sample_options{
      .image_states = false, .dummy_dependency_rows = options.dummy_dependency_rows};
  auto train_set = models::SampleSet::create(inputs.train, sample_options);
  if (!train_set.ok()) return Error{"training data: " + train_set.error().message};
  auto val_set = models::SampleSet::create(inputs.val, sample_options);
  if (!val_set.ok()) return Error{"validation data: " + val_set.error().message};
  if (val_set->observation_shape() != train_set->observation_shape()) {
    return Error{"validation data: its observation shape differs from the training data's"};
  }
  const Sampler sampler = resolve_sampler(options.sampler, inputs.train->images());

  auto configured = training_config(options, inputs, train_set->observation_shape());
  if (!configured.ok()) return configured.error();
  const models::ModelConfig& config = *configured;

  auto run = prepare_run_dir(options, inputs, *configured);
  if (!run.ok()) return run.error();
  const fs::path& dir = options.out;
  const int start_epoch = run->start_epoch;
  std::optional<models::LoadedModel>& resumed = run->resumed;

  // Model (libtorch default init from a derived seed) and optimizer.
  models::PlannerNet net = models::make_planner_net(config, derive_seed(options.seed, "init", 0));
  if (resumed) {
    torch::NoGradGuard no_grad;
    auto src = resumed->net->named_parameters();
    for (auto& p : net->named_parameters()) p.value().copy_(*src.find(p.key()));
  }
  FlatAdam optimizer(*net, AdamOptions{.lr = options.lr});
  if (resumed) RPN_RETURN_IF_ERROR(optimizer.load_state(*resumed->optimizer));

  // History (resume) and best-so-far.
  TrainReport report;
  double best_val = std::numeric_limits<double>::infinity();
  int best_epoch = 0;
  if (resumed) {
    auto logs = read_metrics(dir / "metrics.jsonl", start_epoch);
    if (!logs.ok()) return logs.error();
    report.epochs = std::move(*logs);
    best_val = resumed->meta.extra.value("best_val_loss", best_val);
    best_epoch = resumed->meta.extra.value("best_epoch", 0);
  }

  models::CheckpointMeta meta;
  meta.model = config;
  meta.train = options.to_json();
  meta.data_sha256 = inputs.train_sha256;
  meta.val_sha256 = inputs.val_sha256;
  meta.git_revision = git_revision();

  std::vector<int64_t> val_order(static_cast<size_t>(val_set->size()));
  for (size_t i = 0; i < val_order.size(); ++i) val_order[i] = static_cast<int64_t>(i);

  torch::Tensor feature_table;  // (R x D) the frozen encoder's embeddings of every crop row
  int ran = 0;
  for (int epoch = start_epoch + 1; epoch <= options.epochs; ++epoch) {
    if (options.stop_after > 0 && ran >= options.stop_after) break;
    ++ran;

    // Train: a fresh permutation per epoch; batch b seeded by (seed, epoch, b).
    auto trained = train_pass(options, *train_set, sampler, epoch, net, optimizer, feature_table);
    if (!trained.ok()) return trained.error();
    const PassResult& tr = *trained;
    auto validated = validate_pass(options, *val_set, val_order, net);
    if (!validated.ok()) return validated.error();
    const PassResult& va = *validated;
    report.steps += tr.steps;
    report.train_seconds += tr.seconds;
    report.train_cpu_seconds += tr.cpu_seconds;

    // Log line, checkpoints, metrics file.
    const double val_loss = va.metrics.total_loss();
    const bool is_best = val_loss < best_val;
    if (is_best) {
      best_val = val_loss;
      best_epoch = epoch;
    }
    nlohmann::json line = {
        {"epoch", epoch},
        {"train", tr.metrics.summary()},
        {"val", va.metrics.summary()},
        {"steps", optimizer.steps()},
        {"seconds", {{"train", tr.seconds}, {"train_cpu", tr.cpu_seconds}, {"val", va.seconds}}},
        {"steps_per_cpu_second", tr.cpu_seconds > 0 ? tr.steps / tr.cpu_seconds : 0.0},
        {"best_epoch", best_epoch}};
    report.epochs.push_back({epoch, line});

    meta.epoch = epoch;
    meta.extra = {{"val_loss", val_loss}, {"best_val_loss", best_val}, {"best_epoch", best_epoch}};
    const auto opt_state = optimizer.state();
    RPN_RETURN_IF_ERROR(
        models::save_checkpoint(dir / fmt::format("epoch_{}.pt", epoch), meta, net, &opt_state));
    if (is_best) RPN_RETURN_IF_ERROR(models::save_checkpoint(dir / "best.pt", meta, net));
    RPN_RETURN_IF_ERROR(write_file_atomic(dir / "metrics.jsonl", metrics_text(report.epochs)));
    if (!options.quiet) {
      std::fprintf(stderr, "epoch %d: train loss %.4f  val loss %.4f%s  (%.1f steps/CPU-s)\n",
                   epoch, tr.metrics.total_loss(), val_loss, is_best ? " (best)" : "",
                   line["steps_per_cpu_second"].get<double>());
    }
  }
  report.epochs_done = report.epochs.empty() ? start_epoch : report.epochs.back().epoch;
  report.best_epoch = best_epoch;
  report.best_val_loss = best_val;
  return report;
}

}  // namespace rpn::train
