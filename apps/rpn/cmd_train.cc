// rpn train: train a planner network on a dataset file, validating on a held-out file.

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <sstream>

#include "commands.h"
#include "flags.h"
#include "rpn/train/train_data.h"
#include "rpn/train/trainer.h"

namespace rpn::cli {

namespace {

Result<std::vector<int>> parse_widths(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      const int v = std::stoi(item, &used);
      if (used != item.size() || v <= 0) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      return Error{fmt::format("--hidden '{}': expected positive widths like 64,64,64", text)};
    }
  }
  if (out.empty()) return Error{"--hidden: no widths"};
  return out;
}

}  // namespace

int cmd_train(const Context& ctx) {
  FlagParser parser(
      "train", "--model rpn|ss-only|rp-only|e2e --data D.h5 --val V.h5 --out DIR [options]",
      "Train a planner network (learning.md 2-4): Adam, per-epoch validation on the held-out "
      "file,\n"
      "per-head losses and accuracies in DIR/metrics.jsonl, checkpoints DIR/epoch_<n>.pt and\n"
      "DIR/best.pt (lowest validation loss). An existing DIR is never replaced without --force;\n"
      "--resume continues from its last epoch checkpoint with identical results.");
  parser.value("model", "rpn, ss-only, rp-only or e2e", "rpn")
      .value("data", "training dataset (rpn generate)")
      .value("val", "held-out validation dataset (another seed range)")
      .value("out", "run directory")
      .value("epochs", "total epochs", std::to_string(train::kDefaultEpochs))
      .value("seed", "model init and sampling seed", "0")
      .value("batch", "samples per step", "128")
      .value("lr", "Adam learning rate", "0.001")
      .value("workers", "batch-building threads (0 = on the training thread)", "1")
      .value("threads", "torch intra-op threads", "1")
      .value("hidden", "hidden widths, e.g. 64,64,64 (default: per kind and domain)")
      .value("goal-null-input",
             "on: goal inputs feed their Null channel (the reference, the default), off: 0 "
             "there (docs/decisions.md T-12), auto: the default",
             "auto")
      .value("preimage-loss",
             "masked (mean over the masked-in samples, T-1) or reference (the reference's "
             "logit-zeroing mean over all cells, docs/decisions.md A-4)",
             "masked")
      .toggle("dummy-dependency-rows",
              "train a step without atom pairs on the reference's all-zero dependency row "
              "(label 0) instead of none (A-5)")
      .value("freeze-encoder-after",
             "image models: from epoch K+1 on, train the heads only, on the frozen encoder's "
             "features (docs/decisions.md T-13); 0: never",
             "0")
      .value("frozen-lr",
             "the learning rate of the frozen epochs (docs/decisions.md T-16); 0: --lr", "0")
      .value("sampler", "training order: auto (runs for image data, else iid), iid or runs",
             "auto")
      .value("cache-dir", "where large datasets are cached uncompressed (default "
                          "$RPN_CACHE_DIR or ~/.cache/rpn)")
      .value("data-memory-mib", "datasets whose bulk exceeds this many MiB are read through "
                                "the on-disk cache", "256")
      .value("stop-after", "stop after this many epochs in this call (then --resume)", "0")
      .toggle("resume", "continue the run in --out from its last checkpoint")
      .value("resume-from",
             "continue from epoch N's checkpoint instead (implies --resume): the later epochs "
             "are discarded and retrained, e.g. after changing --frozen-lr; 0: the last",
             "0")
      .toggle("force", "replace an existing run directory")
      .toggle("quiet", "no progress bar");
  int exit_code = kExitOk;
  auto flags = parse_or_exit(parser, ctx, exit_code);
  if (!flags) return exit_code;

  // Flags -> TrainOptions, validated once.
  train::TrainOptions opts;
  auto kind = models::parse_model_kind(*flags->get("model"));
  if (!kind.ok()) return report_error("train", Error{"--model: " + kind.error().message});
  opts.kind = *kind;
  auto data_path = flags->require("data");
  if (!data_path.ok()) return report_error("train", data_path.error());
  auto val_path = flags->require("val");
  if (!val_path.ok()) return report_error("train", val_path.error());
  auto out = flags->require("out");
  if (!out.ok()) return report_error("train", out.error());
  opts.out = *out;
  auto epochs = flags->get_int("epochs", 1, 100000);
  auto seed = flags->get_seed("seed");
  auto batch = flags->get_int("batch", 1, 65536);
  auto lr = flags->get_double("lr", 1e-9, 10.0);
  auto workers = flags->get_int("workers", 0, 64);
  auto threads = flags->get_int("threads", 1, 64);
  auto stop = flags->get_int("stop-after", 0, 100000);
  auto data_mib = flags->get_int("data-memory-mib", 0, 1 << 20);
  auto freeze = flags->get_int("freeze-encoder-after", 0, 100000);
  auto resume_from = flags->get_int("resume-from", 0, 100000);
  auto frozen_lr = flags->get_double("frozen-lr", 0.0, 10.0);
  for (const auto* r : {&epochs, &batch, &workers, &threads, &stop, &data_mib, &freeze,
                        &resume_from}) {
    if (!r->ok()) return report_error("train", r->error());
  }
  if (!seed.ok()) return report_error("train", seed.error());
  if (!lr.ok()) return report_error("train", lr.error());
  if (!frozen_lr.ok()) return report_error("train", frozen_lr.error());
  opts.epochs = static_cast<int>(*epochs);
  opts.seed = *seed;
  opts.batch_size = static_cast<int>(*batch);
  opts.lr = *lr;
  opts.workers = static_cast<int>(*workers);
  opts.threads = static_cast<int>(*threads);
  opts.stop_after = static_cast<int>(*stop);
  opts.freeze_encoder_after = static_cast<int>(*freeze);
  opts.frozen_lr = *frozen_lr;
  opts.resume_from = static_cast<int>(*resume_from);
  opts.resume = flags->has("resume") || opts.resume_from > 0;
  opts.force = flags->has("force");
  opts.quiet = flags->has("quiet");
  if (flags->has("hidden")) {
    auto w = parse_widths(*flags->get("hidden"));
    if (!w.ok()) return report_error("train", w.error());
    opts.hidden = *w;
  }
  const std::string null_input = *flags->get("goal-null-input");
  if (null_input == "on" || null_input == "off") {
    opts.goal_null_input = null_input == "on";
  } else if (null_input != "auto") {
    return report_error("train", Error{"--goal-null-input: '" + null_input +
                                       "' is not one of on, off, auto"});
  }
  auto sampler = train::parse_sampler(*flags->get("sampler"));
  if (!sampler.ok()) return report_error("train", sampler.error());
  opts.sampler = *sampler;
  auto preimage_loss = train::parse_preimage_loss(*flags->get("preimage-loss"));
  if (!preimage_loss.ok()) return report_error("train", preimage_loss.error());
  opts.preimage_loss = *preimage_loss;
  opts.dummy_dependency_rows = flags->has("dummy-dependency-rows");
  if (auto st = opts.validate(); !st.ok()) return report_error("train", st.error());
  train::TrainDataOptions data_opts;
  if (flags->has("cache-dir")) data_opts.store.cache_dir = *flags->get("cache-dir");
  data_opts.store.quiet = opts.quiet;
  data_opts.store.memory_limit_bytes = *data_mib << 20;

  // Datasets, streamed: same domain and sizes.
  auto in = train::open_train_inputs(*data_path, *val_path, data_opts);
  if (!in.ok()) return report_error("train", in.error());

  auto report = train::train_model(opts, *in);
  if (!report.ok()) return report_error("train", report.error());
  std::printf(
      "trained %s on %s: %d epochs, best epoch %d (val loss %.4f), %lld steps in this "
      "call, %.1f steps/CPU-s\nrun: %s\n",
      std::string(models::model_kind_name(opts.kind)).c_str(), in->task.c_str(), report->epochs_done,
      report->best_epoch, report->best_val_loss, static_cast<long long>(report->steps),
      report->train_cpu_seconds > 0 ? report->steps / report->train_cpu_seconds : 0.0,
      opts.out.string().c_str());
  return kExitOk;
}

}  // namespace rpn::cli
