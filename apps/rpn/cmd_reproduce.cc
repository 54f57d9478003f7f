// rpn reproduce grid|kitchen: datasets, the four models per domain, every column of the paper's
// grid or kitchen table and the oracle row, then table.md / table.json / report.html
// (docs/cli.md).

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "commands.h"
#include "flags.h"
#include "rpn/base/files.h"
#include "rpn/reproduce/ablations.h"
#include "rpn/reproduce/grid_reproduce.h"
#include "rpn/reproduce/kitchen_reproduce.h"
#include "rpn/reproduce/paper.h"

namespace rpn::cli {

namespace {

struct Target {
  reproduce::ReproduceScale scale;
  reproduce::KitchenScale kitchen;  // kitchen only: the sweep and the encoder freeze epoch
};

// The scale of `what` named by --scale / --quick.
Result<Target> pick_scale(const std::string& what, const Flags& flags) {
  std::string scale = *flags.get("scale");
  if (flags.has("quick")) {
    if (flags.has("scale") && scale != "quick") {
      return Error{"--quick and --scale " + scale + " contradict"};
    }
    scale = "quick";
  }
  if (what == "kitchen") {
    auto k = reproduce::kitchen_scale(scale);
    if (!k.ok()) return k.error();
    return Target{k->scale, *k};
  }
  if (scale == "full") return Target{reproduce::full_scale(), {}};
  if (scale == "quick") return Target{reproduce::quick_scale(), {}};
  if (scale == "tiny") return Target{reproduce::tiny_scale(), {}};
  return Error{"--scale: '" + scale + "' is not one of full, quick, tiny"};
}

// `rpn reproduce ablations` after the shared flags are read into `o`.
int run_ablations(const Context& ctx, const Flags& flags, const reproduce::ReproduceOptions& o) {
  reproduce::AblationOptions a;
  a.base = o;
  FlagReader r(flags);
  if (!r.read("train-seeds", a.train_seeds, 1, 100).ok()) {
    return report_error("reproduce", r.error());
  }
  if (flags.has("settings")) {
    std::string list = *flags.get("settings");
    for (size_t start = 0; start <= list.size();) {
      const size_t comma = std::min(list.find(',', start), list.size());
      a.only.push_back(list.substr(start, comma - start));
      start = comma + 1;
    }
  }
  if (auto st = a.validate(); !st.ok()) return report_error("reproduce", st.error());
  auto result = reproduce::reproduce_ablations(ctx.tasks, a);
  if (!result.ok()) return report_error("reproduce", result.error(), kExitFailure);
  std::printf("\n%s", result->table_text.c_str());
  return kExitOk;
}

}  // namespace

int cmd_reproduce(const Context& ctx) {
  FlagParser parser(
      "reproduce", "grid|kitchen|ablations --out DIR [--quick] [--workers 2] [--seed 0] [--force]",
      "Reproduce one of the paper's tables in one command: generate the training and validation\n"
      "datasets, train rpn, ss-only, rp-only and e2e, evaluate every column and the oracle row,\n"
      "and write DIR/table.md, DIR/table.json and DIR/report.html with the paper's numbers\n"
      "beside ours. grid: DoorKey D=2/4/6 and RoomGoal k-d/d-g/k-d-g. kitchen: kitchen-i3-d2\n"
      "(train) and I2D1, I4D1, I4D3, I6D1, I6D3 with motion planning, the I6D3 error\n"
      "breakdown, and an RPN sweep over every I in 1..6, D in 1..3. Stage outputs live in\n"
      "DIR/data, DIR/runs, DIR/evals, and DIR/episodes (viewers of example RPN episodes on\n"
      "DoorKey D=6 / I6D3 that report.html links); a rerun reuses every stage whose recorded\n"
      "config and output hashes match and resumes an interrupted training. ablations: DoorKey\n"
      "RPN and SS-only under each of the reference's departures from ours, one at a time and\n"
      "all together, over several training seeds (DIR/ablations.md, .json, report.html).");
  parser.positional(1, 1, "what to reproduce: grid, kitchen or ablations")
      .value("out", "results directory (default results/grid or results/kitchen)")
      .toggle("quick",
              "small scale, a smoke test: grid <= 10 minutes, kitchen <= 15 minutes on 2 cores "
              "(same as --scale quick)")
      .value("scale", "full (the paper's data; docs/cli.md gives the sizes), quick or tiny", "full")
      .value("workers",
             "threads for generation, batch building and evaluation (results do not "
             "depend on it)",
             "2")
      .value("train-jobs",
             "models trained at once, each with max(1, workers / jobs) threads (0: --workers; "
             "results do not depend on it)",
             "0")
      .value("epochs",
             "training epochs per model instead of the scale's (0: the scale's); a finished run "
             "with fewer epochs is extended, not retrained",
             "0")
      .value("seed", "data / training seed; evaluation seeds seed .. seed + seeds - 1", "0")
      .value("paper", "the paper's numbers (JSON; default configs/paper/<what>.json)")
      .value("train-seeds", "ablations: training seeds seed .. seed + N - 1", "3")
      .value("settings",
             "ablations: comma-separated settings to run (default all: default, reference, "
             "freeze-distractors, tasks, preimage-loss, dummy-rows, tie-break, serialization)")
      .toggle("force", "redo every stage")
      .toggle("quiet", "no progress bars (stage lines are still printed)");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  const std::string what = flags->positional()[0];
  if (what != "grid" && what != "kitchen" && what != "ablations") {
    return report_error(
        "reproduce",
        Error{fmt::format("'{}': only 'grid', 'kitchen' or 'ablations' can be reproduced", what)});
  }
  if (what != "ablations" && (flags->has("train-seeds") || flags->has("settings"))) {
    return report_error("reproduce", Error{"--train-seeds and --settings are for 'ablations'"});
  }
  const bool kitchen = what == "kitchen";
  auto target = pick_scale(what, *flags);
  if (!target.ok()) return report_error("reproduce", target.error());
  reproduce::ReproduceOptions o;
  o.out = flags->has("out") ? *flags->get("out") : "results/" + what;
  o.scale = target->scale;
  int epochs = 0;
  FlagReader r(*flags);
  r.read("workers", o.workers, 1, 64)
      .read_seed("seed", o.seed)
      .read("train-jobs", o.train_jobs, 0, 64)
      .read("epochs", epochs, 0, 1000);
  if (!r.ok()) return report_error("reproduce", r.error());
  if (epochs > 0) o.scale.epochs = epochs;
  o.paper = flags->has("paper") ? std::filesystem::path(*flags->get("paper"))
            : kitchen           ? reproduce::default_paper_kitchen_path()
                                : reproduce::default_paper_grid_path();
  o.force = flags->has("force");
  o.quiet = flags->has("quiet");
  o.command_line = ctx.command_line;
  if (auto st = o.validate(); !st.ok()) return report_error("reproduce", st.error());
  // Bad input (exit 2) before any work; failures of the stages are exit 1.
  if (kitchen) {
    if (auto paper = reproduce::load_paper_kitchen(o.paper); !paper.ok()) {
      return report_error("reproduce", paper.error());
    }
  } else if (auto paper = reproduce::load_paper_grid(o.paper); !paper.ok()) {
    return report_error("reproduce", paper.error());
  }
  if (kitchen && !ctx.tasks.find(reproduce::kitchen_columns()[0].task)) {
    return report_error("reproduce", Error{"kitchen: this build has no kitchen tasks (Bullet)"});
  }

  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return report_error("reproduce", Error{"--out " + o.out.string() + ": " + ec.message()});
  // One reproduce per directory: a second one would race this one's stages.
  auto lock = DirectoryLock::acquire(o.out, "rpn reproduce");
  if (!lock.ok()) return report_error("reproduce", lock.error(), kExitFailure);

  if (what == "ablations") return run_ablations(ctx, *flags, o);
  reproduce::KitchenScale kitchen_scale = target->kitchen;
  kitchen_scale.scale = o.scale;  // with --epochs applied
  auto result = kitchen ? reproduce::reproduce_kitchen(ctx.tasks, o, kitchen_scale)
                        : reproduce::reproduce_grid(ctx.tasks, o);
  if (!result.ok()) return report_error("reproduce", result.error(), kExitFailure);
  std::printf("\n%s", result->table_text.c_str());
  if (o.scale.name != "full") {
    std::printf("\n(%s scale: a smoke test of the pipeline, not the paper's numbers)\n",
                o.scale.name.c_str());
  }
  return kExitOk;
}

}  // namespace rpn::cli
