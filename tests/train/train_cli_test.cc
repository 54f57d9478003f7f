// `rpn train` end to end through the binary: generate two tiny datasets, train, refuse to
// overwrite, resume, and one-line errors with exit code 2 for bad input.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <tuple>
#include <utility>

#include <torch/torch.h>

#include "rpn/models/checkpoint.h"
#include "support/cli_util.h"

namespace rpn::testing {
namespace {

// Generates a doorkey-d2 training set of `demos` demonstrations and a 5-demonstration validation
// set from a disjoint seed range into `dir`; returns their paths.
std::pair<std::string, std::string> generate_data(const TempDir& dir, int demos) {
  const auto data = (dir / "d.h5").string(), val = (dir / "v.h5").string();
  EXPECT_EQ(run_rpn({"generate", "--task", "doorkey-d2", "--demos", std::to_string(demos), "--seed",
                     "0", "--out", data, "--quiet"},
                    dir)
                .exit_code,
            0);
  EXPECT_EQ(run_rpn({"generate", "--task", "doorkey-d2", "--demos", "5", "--seed", "1000000",
                     "--out", val, "--quiet"},
                    dir)
                .exit_code,
            0);
  return {data, val};
}

TEST(TrainCli, GenerateTrainResumeAndErrors) {
  TempDir dir;
  const auto [data, val] = generate_data(dir, 20);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const auto run = (dir / "run").string();
  auto r = run_rpn({"train", "--model", "rpn", "--data", data, "--val", val, "--out", run,
                    "--epochs", "2", "--stop-after", "1", "--quiet"},
                   dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("best epoch 1"), std::string::npos) << r.out;

  // An existing run is never overwritten without --force.
  r = run_rpn({"train", "--data", data, "--val", val, "--out", run, "--quiet"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;

  // Resume to epoch 2.
  r = run_rpn({"train", "--model", "rpn", "--data", data, "--val", val, "--out", run, "--epochs",
               "2", "--resume", "--quiet"},
              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto ck = models::load_checkpoint(dir / "run" / "epoch_2.pt", models::ModelKind::kRpn);
  ASSERT_TRUE(ck.ok()) << ck.error().message;
  EXPECT_EQ(ck->meta.model.domain, "doorkey");
  EXPECT_EQ(ck->meta.model.observation_shape, (std::vector<int64_t>{12, 69}));
  EXPECT_EQ(ck->meta.data_sha256.size(), 64u);

  // Bad input: one line, exit 2.
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"train", "--model", "rnn", "--data", data, "--val", val, "--out", run},
           {"train", "--data", data, "--val", val, "--out", (dir / "b").string(), "--batch", "0"},
           {"train", "--data", (dir / "missing.h5").string(), "--val", val, "--out",
            (dir / "c").string()},
           {"train", "--data", data, "--val", data, "--out", (dir / "d").string()},
           {"train", "--data", data, "--out", (dir / "e").string()},
           {"train", "--data", data, "--val", val, "--out", (dir / "f").string(), "--bogus"},
           {"train", "--data", data, "--val", val, "--out", run, "--resume", "--lr", "0.01"},
           // Sizes that would reach the allocator (docs/decisions.md RL-4).
           {"train", "--data", data, "--val", val, "--out", (dir / "h").string(), "--hidden",
            "2000000000"},
           {"train", "--data", data, "--val", val, "--out", (dir / "i").string(), "--hidden",
            "64,64,64,64,64,64,64,64,64,64,64,64,64,64,64,64,64"},
       }) {
    r = run_rpn(args, dir);
    EXPECT_EQ(r.exit_code, 2) << args[2] << ": " << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
  }
  // Validation data of another task of the same domain: refused, naming both tasks.
  const auto other = (dir / "v3.h5").string();
  ASSERT_EQ(run_rpn({"generate", "--task", "doorkey-d3", "--demos", "3", "--seed", "1000000",
                     "--out", other, "--quiet"},
                    dir)
                .exit_code,
            0);
  r = run_rpn({"train", "--data", data, "--val", other, "--out", (dir / "t").string()}, dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("task 'doorkey-d3' differs from the training data's task 'doorkey-d2'"),
            std::string::npos)
      << r.err;
  // A truncated dataset file.
  {
    auto bytes = slurp(data);
    std::ofstream(dir / "cut.h5") << bytes.substr(0, bytes.size() / 3);
  }
  r = run_rpn(
      {"train", "--data", (dir / "cut.h5").string(), "--val", val, "--out", (dir / "g").string()},
      dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
}

// --force only ever removes what a previous run wrote: a run directory holding the --data file or
// any other foreign file is refused with one line (exit 2) and left as it was; a directory of an
// earlier run is cleared and retrained; --out on a FIFO is refused and the FIFO stays.
TEST(TrainCli, ForceNeverRemovesInputsOrForeignFiles) {
  TempDir dir;
  const auto [data, val] = generate_data(dir, 20);
  ASSERT_FALSE(::testing::Test::HasFailure());
  namespace fs = std::filesystem;
  const auto run = dir / "run";
  fs::create_directories(run);
  const auto inside = run / "train.h5";
  fs::copy_file(data, inside);
  std::ofstream(run / "notes.txt") << "mine";
  auto train = [&](const std::string& data_path, const fs::path& out) {
    return run_rpn({"train", "--data", data_path, "--val", val, "--out", out.string(), "--epochs",
                    "1", "--force", "--quiet"},
                   dir);
  };
  auto r = train(inside.string(), run);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("rpn did not write"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(inside));
  EXPECT_EQ(slurp(run / "notes.txt"), "mine");

  // An earlier run's directory (with a stale temporary of a killed writer) is replaced.
  const auto old = dir / "old";
  ASSERT_EQ(train(data, old).exit_code, 0);
  std::ofstream(old / ".epoch_7.pt.tmp.4000000") << "partial";
  std::ofstream(old / "epoch_9.pt") << "stale";
  r = train(data, old);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(old / "epoch_1.pt"));
  EXPECT_FALSE(fs::exists(old / "epoch_9.pt"));
  EXPECT_FALSE(fs::exists(old / ".epoch_7.pt.tmp.4000000"));

  // Not a directory: refused, never replaced.
  const auto fifo = dir / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  r = train(data, fifo);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
}

// A corrupted checkpoint (bit flips or a zeroed 4 kB block in the middle of the weights) is refused
// by `rpn eval` with one line and exit 2; a corrupted epoch checkpoint stops --resume alike.
TEST(TrainCli, CorruptCheckpointIsOneLineExitTwo) {
  TempDir dir;
  const auto [data, val] = generate_data(dir, 20);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const auto run = dir / "run";
  ASSERT_EQ(run_rpn({"train", "--data", data, "--val", val, "--out", run.string(), "--epochs", "2",
                     "--stop-after", "1", "--quiet"},
                    dir)
                .exit_code,
            0);
  const std::string good = slurp(run / "best.pt");
  ASSERT_GT(good.size(), 3 * 4096u);
  auto eval = [&](const std::string& bytes) {
    std::ofstream(dir / "bad.pt", std::ios::binary) << bytes;
    return run_rpn({"eval", "--task", "doorkey-d2", "--model", (dir / "bad.pt").string(),
                    "--trials", "1", "--seeds", "1"},
                   dir);
  };
  std::string zeroed = good, flipped = good;
  const size_t mid = good.size() / 2 / 4096 * 4096;
  std::fill(zeroed.begin() + static_cast<long>(mid), zeroed.begin() + static_cast<long>(mid + 4096),
            '\0');
  flipped[mid + 123] = static_cast<char>(flipped[mid + 123] ^ 0x10);
  for (const std::string* bytes : {&zeroed, &flipped}) {
    auto r = eval(*bytes);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("corrupt"), std::string::npos) << r.err;
  }
  // The same corruption of the resume checkpoint stops --resume with one line.
  {
    std::string e = slurp(run / "epoch_1.pt");
    e[e.size() / 2] = static_cast<char>(e[e.size() / 2] ^ 0x01);
    std::ofstream(run / "epoch_1.pt", std::ios::binary) << e;
  }
  auto r = run_rpn({"train", "--data", data, "--val", val, "--out", run.string(), "--epochs", "2",
                    "--resume", "--quiet"},
                   dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
}

// A full disk while writing checkpoints: one line, exit 1 (the exit code of every command's write
// failures, docs/cli.md), and no temporary left in the run directory.
TEST(TrainCli, DiskFullIsOneLineExitOne) {
  TempDir dir;
  SmallTmpfs disk(dir, "disk", 1 << 20);
  if (!disk.ok()) GTEST_SKIP() << disk.why();
  const auto [data, val] = generate_data(dir, 20);
  ASSERT_FALSE(::testing::Test::HasFailure());
  disk.fill(8192);
  auto r = run_rpn({"train", "--data", data, "--val", val, "--out", (disk / "run").string(),
                    "--epochs", "1", "--quiet"},
                   dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("disk full"), std::string::npos) << r.err;
  for (const auto& e : std::filesystem::directory_iterator(disk / "run")) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

// The parameters of two checkpoints are equal.
void expect_same_weights(const std::filesystem::path& x, const std::filesystem::path& y) {
  auto a = models::load_checkpoint(x);
  auto b = models::load_checkpoint(y);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  const auto pa = a->net->named_parameters();
  const auto pb = b->net->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& item : pa) {
    EXPECT_TRUE(torch::equal(item.value(), pb[item.key()])) << item.key();
  }
}

// Runs `train_args(run)` in the background, kills it with SIGKILL as soon as its first epoch
// checkpoint exists, resumes it and expects the weights of the uninterrupted run in `ref`.
void expect_killed_run_resumes(const TempDir& dir,
                               const std::function<std::vector<std::string>(std::string)>& args,
                               const std::filesystem::path& ref, const std::string& epochs) {
  const auto run = dir / "run";
  std::string cmd = shell_quote((binary_dir() / "rpn").string());
  for (const auto& a : args(run.string())) cmd.append(" ").append(shell_quote(a));
  cmd.append(" </dev/null >/dev/null 2>&1 & echo $!");
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  long pid = 0;
  ASSERT_EQ(std::fscanf(p, "%ld", &pid), 1);
  pclose(p);
  for (int i = 0; i < 600000 && !std::filesystem::exists(run / "epoch_1.pt"); ++i) {
    usleep(1000);
  }
  ASSERT_TRUE(std::filesystem::exists(run / "epoch_1.pt"));
  ASSERT_EQ(kill(static_cast<pid_t>(pid), SIGKILL), 0);
  while (kill(static_cast<pid_t>(pid), 0) == 0) usleep(1000);  // gone (reaped by init)
  ASSERT_FALSE(std::filesystem::exists(run / ("epoch_" + epochs + ".pt")))
      << "the run finished before it was killed";

  auto resumed = args(run.string());
  resumed.push_back("--resume");
  auto r = run_rpn(resumed, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_weights(ref / ("epoch_" + epochs + ".pt"), run / ("epoch_" + epochs + ".pt"));
}

// A run killed with SIGKILL mid-training resumes from its last complete epoch and ends with the
// same weights as an uninterrupted run.
TEST(TrainCli, KilledRunResumesToTheSameWeights) {
  TempDir dir;
  const auto [data, val] = generate_data(dir, 100);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string epochs = "12";
  auto train_args = [&](const std::string& out) {
    return std::vector<std::string>{"train", "--model", "rpn", "--data", data, "--val", val,
                                    "--out", out, "--epochs", epochs, "--quiet"};
  };
  const auto ref = (dir / "ref").string();
  ASSERT_EQ(run_rpn(train_args(ref), dir).exit_code, 0);
  expect_killed_run_resumes(dir, train_args, ref, epochs);
}

// Kitchen at tiny scale, streamed from the on-disk cache (--data-memory-mib 0): training runs,
// gives the weights of the in-memory path, is deterministic, and a killed run resumes to the
// uninterrupted weights.
TEST(TrainCli, KitchenStreamedTrainingIsDeterministicAndResumes) {
  TempDir dir;
  const auto data = (dir / "k.h5").string(), val = (dir / "kv.h5").string();
  for (const auto& [out, demos, seed] :
       {std::tuple{data, "6", "0"}, std::tuple{val, "2", "1000000"}}) {
    auto g = run_rpn({"generate", "--task", "kitchen-i3-d2", "--demos", demos, "--seed", seed,
                      "--teleport", "--out", out, "--quiet"},
                     dir);
    ASSERT_EQ(g.exit_code, 0) << g.err;
  }
  const std::string epochs = "4";
  const auto cache = (dir / "cache").string();
  auto streamed = [&](const std::string& out) {
    return std::vector<std::string>{"train", "--model", "rpn", "--data", data, "--val", val,
                                    "--out", out, "--epochs", epochs, "--batch", "16", "--quiet",
                                    "--data-memory-mib", "0", "--cache-dir", cache};
  };
  const auto ref = dir / "ref";
  auto r = run_rpn(streamed(ref.string()), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int cached = 0;
  for (const auto& e : std::filesystem::directory_iterator(cache)) {
    cached += e.path().extension() == ".rpnstore" ? 1 : 0;
  }
  EXPECT_EQ(cached, 2);
  // The same run again (reusing the cache files) and in memory: the same weights.
  ASSERT_EQ(run_rpn(streamed((dir / "again").string()), dir).exit_code, 0);
  expect_same_weights(ref / ("epoch_" + epochs + ".pt"), dir / "again" / ("epoch_" + epochs + ".pt"));
  auto in_memory = streamed((dir / "mem").string());
  in_memory.resize(in_memory.size() - 4);
  ASSERT_EQ(run_rpn(in_memory, dir).exit_code, 0);
  expect_same_weights(ref / ("epoch_" + epochs + ".pt"), dir / "mem" / ("epoch_" + epochs + ".pt"));
  expect_killed_run_resumes(dir, streamed, ref, epochs);
}

}  // namespace
}  // namespace rpn::testing
