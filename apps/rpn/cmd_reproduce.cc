// rpn reproduce grid: datasets, the four models per domain, every column of the paper's grid
// table and the oracle row, then table.md / table.json / report.html (docs/cli.md).

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "commands.h"
#include "flags.h"
#include "rpn/reproduce/grid_reproduce.h"
#include "rpn/reproduce/paper.h"

namespace rpn::cli {

int cmd_reproduce(const Context& ctx) {
  FlagParser parser(
      "reproduce", "grid --out DIR [--quick] [--workers 2] [--seed 0] [--force]",
      "Reproduce the paper's grid table in one command: generate the DoorKey and RoomGoal\n"
      "datasets (training + validation), train rpn, ss-only, rp-only and e2e per domain,\n"
      "evaluate every column (DoorKey D=2/4/6, RoomGoal k-d/d-g/k-d-g) and the oracle row, and\n"
      "write DIR/table.md, DIR/table.json and DIR/report.html with the paper's numbers beside\n"
      "ours. Stage outputs live in DIR/data, DIR/runs, DIR/evals; a rerun reuses every stage\n"
      "whose recorded config and output hashes match.");
  parser.positional(1, 1, "what to reproduce: grid")
      .value("out", "results directory", "results/grid")
      .toggle("quick", "small scale, <= 10 minutes on 2 cores (same as --scale quick)")
      .value("scale", "full (the paper's: 5000 demos, 1000 trials x 5 seeds), quick or tiny",
             "full")
      .value("workers",
             "threads for generation, batch building and evaluation (results do not "
             "depend on it)",
             "2")
      .value("seed", "data / training seed; evaluation seeds seed .. seed + seeds - 1", "0")
      .value("paper", "the paper's numbers (JSON)", reproduce::default_paper_grid_path().string())
      .toggle("force", "redo every stage")
      .toggle("quiet", "no progress bars (stage lines are still printed)");
  int exit_code = kExitOk;
  auto flags = parse_or_exit(parser, ctx, exit_code);
  if (!flags) return exit_code;
  const std::string what = flags->positional()[0];
  if (what != "grid") {
    return report_error("reproduce",
                        Error{fmt::format("'{}': only 'grid' can be reproduced", what)});
  }
  reproduce::ReproduceOptions o;
  o.out = *flags->get("out");
  std::string scale = *flags->get("scale");
  if (flags->has("quick")) {
    if (flags->has("scale") && scale != "quick") {
      return report_error("reproduce", Error{"--quick and --scale " + scale + " contradict"});
    }
    scale = "quick";
  }
  if (scale == "full") {
    o.scale = reproduce::full_scale();
  } else if (scale == "quick") {
    o.scale = reproduce::quick_scale();
  } else if (scale == "tiny") {
    o.scale = reproduce::tiny_scale();
  } else {
    return report_error("reproduce",
                        Error{"--scale: '" + scale + "' is not one of full, quick, tiny"});
  }
  auto workers = flags->get_int("workers", 1, 64);
  if (!workers.ok()) return report_error("reproduce", workers.error());
  auto seed = flags->get_int("seed", 0, int64_t{1} << 62);
  if (!seed.ok()) return report_error("reproduce", seed.error());
  o.workers = static_cast<int>(*workers);
  o.seed = static_cast<uint64_t>(*seed);
  o.paper = *flags->get("paper");
  o.force = flags->has("force");
  o.quiet = flags->has("quiet");
  o.command_line = ctx.command_line;
  if (auto st = o.validate(); !st.ok()) return report_error("reproduce", st.error());
  // Bad input (exit 2) before any work; failures of the stages are exit 1.
  if (auto paper = reproduce::load_paper_grid(o.paper); !paper.ok()) {
    return report_error("reproduce", paper.error());
  }

  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return report_error("reproduce", Error{"--out " + o.out.string() + ": " + ec.message()});

  auto result = reproduce::reproduce_grid(ctx.tasks, o);
  if (!result.ok()) return report_error("reproduce", result.error(), kExitFailure);
  std::printf("\n%s", result->table_text.c_str());
  return kExitOk;
}

}  // namespace rpn::cli
