// rpn train: train a planner network on a dataset file, validating on a held-out file.

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "commands.h"
#include "flags.h"
#include "rpn/train/train_data.h"
#include "rpn/train/trainer.h"

namespace rpn::cli {

namespace {

Result<std::vector<int>> parse_widths(const std::string& text) {
  std::vector<int> out;
  for (const std::string& item : split_list(text)) {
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

// The flags of `rpn train`, in the order --help lists them.
FlagParser train_parser() {
  FlagParser parser(
      "train", "--model rpn|ss-only|rp-only|e2e --data D.h5 --val V.h5 --out DIR [options]",
      "Train a planner network (docs/decisions.md T-9, T-17): Adam, per-epoch validation on the held-out "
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
  return parser;
}

// Flags -> TrainOptions, validated once, the data options and the two datasets' paths. Errors
// in the order read.
Status read_train_flags(const Flags& flags, train::TrainOptions& opts,
                        train::TrainDataOptions& data_opts, std::filesystem::path& data,
                        std::filesystem::path& val) {
  auto kind = models::parse_model_kind(*flags.get("model"));
  if (!kind.ok()) return Error{"--model: " + kind.error().message};
  opts.kind = *kind;
  int64_t data_mib = 0;
  FlagReader r(flags);
  r.require("data", data)
      .require("val", val)
      .require("out", opts.out)
      .read("epochs", opts.epochs, 1, 100000)
      .read("batch", opts.batch_size, 1, 65536)
      .read("workers", opts.workers, 0, 64)
      .read("threads", opts.threads, 1, 64)
      .read("stop-after", opts.stop_after, 0, 100000)
      .read("data-memory-mib", data_mib, 0, 1 << 20)
      .read("freeze-encoder-after", opts.freeze_encoder_after, 0, 100000)
      .read("resume-from", opts.resume_from, 0, 100000)
      .read_seed("seed", opts.seed)
      .read("lr", opts.lr, 1e-9, 10.0)
      .read("frozen-lr", opts.frozen_lr, 0.0, 10.0);
  if (!r.ok()) return r.error();
  opts.resume = flags.has("resume") || opts.resume_from > 0;
  opts.force = flags.has("force");
  opts.quiet = flags.has("quiet");
  if (flags.has("hidden")) {
    auto w = parse_widths(*flags.get("hidden"));
    if (!w.ok()) return w.error();
    opts.hidden = *w;
  }
  const std::string null_input = *flags.get("goal-null-input");
  if (null_input == "on" || null_input == "off") {
    opts.goal_null_input = null_input == "on";
  } else if (null_input != "auto") {
    return Error{"--goal-null-input: '" + null_input + "' is not one of on, off, auto"};
  }
  auto sampler = train::parse_sampler(*flags.get("sampler"));
  if (!sampler.ok()) return sampler.error();
  opts.sampler = *sampler;
  auto preimage_loss = train::parse_preimage_loss(*flags.get("preimage-loss"));
  if (!preimage_loss.ok()) return preimage_loss.error();
  opts.preimage_loss = *preimage_loss;
  opts.dummy_dependency_rows = flags.has("dummy-dependency-rows");
  RPN_RETURN_IF_ERROR(opts.validate());
  if (flags.has("cache-dir")) data_opts.store.cache_dir = *flags.get("cache-dir");
  data_opts.store.quiet = opts.quiet;
  data_opts.store.memory_limit_bytes = data_mib << 20;
  return ok_status();
}

}  // namespace

int cmd_train(const Context& ctx) {
  const FlagParser parser = train_parser();
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  train::TrainOptions opts;
  train::TrainDataOptions data_opts;
  std::filesystem::path data, val;
  if (auto st = read_train_flags(*flags, opts, data_opts, data, val); !st.ok()) {
    return report_error("train", st.error());
  }

  // Datasets, streamed: same domain and sizes.
  auto in = train::open_train_inputs(data, val, data_opts);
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
