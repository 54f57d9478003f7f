// `rpn train` end to end through the binary: generate two tiny datasets, train, refuse to
// overwrite, resume, and one-line errors with exit code 2 for bad input.

#include <gtest/gtest.h>

#include "cli/cli_util.h"
#include "rpn/models/checkpoint.h"

namespace rpn::testing {
namespace {

bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

TEST(TrainCli, GenerateTrainResumeAndErrors) {
  TempDir dir;
  const auto data = (dir / "d.h5").string(), val = (dir / "v.h5").string();
  ASSERT_EQ(run_rpn({"generate", "--task", "doorkey-d2", "--demos", "20", "--seed", "0", "--out",
                     data, "--quiet"},
                    dir)
                .exit_code,
            0);
  ASSERT_EQ(run_rpn({"generate", "--task", "doorkey-d2", "--demos", "5", "--seed", "1000000",
                     "--out", val, "--quiet"},
                    dir)
                .exit_code,
            0);
  const auto run = (dir / "run").string();
  auto r = run_rpn({"train", "--model", "rpn", "--data", data, "--val", val, "--out", run,
                    "--epochs", "2", "--stop-after", "1", "--quiet"},
                   dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("best epoch 1"), std::string::npos) << r.out;

  // An existing run is never overwritten without --force.
  r = run_rpn({"train", "--data", data, "--val", val, "--out", run, "--quiet"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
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
       }) {
    r = run_rpn(args, dir);
    EXPECT_EQ(r.exit_code, 2) << args[2] << ": " << r.err;
    EXPECT_TRUE(one_line(r.err)) << r.err;
  }
  // A truncated dataset file.
  {
    auto bytes = slurp(data);
    std::ofstream(dir / "cut.h5") << bytes.substr(0, bytes.size() / 3);
  }
  r = run_rpn(
      {"train", "--data", (dir / "cut.h5").string(), "--val", val, "--out", (dir / "g").string()},
      dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(one_line(r.err)) << r.err;
}

}  // namespace
}  // namespace rpn::testing
