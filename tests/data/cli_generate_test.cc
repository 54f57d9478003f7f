// `rpn generate` end to end: the same bytes for 1, 2 and 3 workers on doorkey-d2, the summary
// line, and one-line errors with exit code 2 for bad input.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <tuple>

#include "rpn/base/hash.h"
#include "rpn/data/dataset.h"
#include "support/cli_util.h"

namespace rpn::testing {
namespace {

TEST(CliGenerate, WorkersGiveIdenticalFiles) {
  TempDir tmp;
  std::vector<std::string> hashes;
  for (const char* w : {"1", "2", "3"}) {
    const std::string out = (tmp / fmt::format("w{}.h5", w)).string();
    auto r = run_rpn({"generate", "--task", "doorkey-d2", "--demos", "120", "--seed", "7",
                      "--workers", w, "--shard-size", "25", "--out", out, "--quiet"},
                     tmp);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("120 demos"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("mean actions per demo"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("rejected instances"), std::string::npos) << r.out;
    hashes.push_back(*sha256_file(out));
  }
  EXPECT_EQ(hashes[0], hashes[1]);
  EXPECT_EQ(hashes[0], hashes[2]);
  auto d = data::read_dataset(tmp / "w1.h5");
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(d->num_episodes(), 120);
  EXPECT_EQ(d->info.observation_shape, (std::vector<int64_t>{12, 69}));
  EXPECT_EQ(d->info.num_entities, 12);
  ASSERT_EQ(d->extras.size(), 1u);
  EXPECT_EQ(d->extras[0].name, "grid_state");
  EXPECT_EQ(d->extras[0].shape, (std::vector<int64_t>{11, 11, 3}));
}

TEST(CliGenerate, BadInputIsOneLineAndExitTwo) {
  TempDir tmp;
  const std::string out = (tmp / "a.h5").string();
  const std::vector<std::vector<std::string>> cases = {
      {"generate", "--task", "nope", "--demos", "3", "--out", out},
      {"generate", "--task", "doorkey-d2", "--demos", "0", "--out", out},
      {"generate", "--task", "doorkey-d2", "--demos", "-5", "--out", out},
      {"generate", "--task", "doorkey-d2", "--demos", "3", "--workers", "0", "--out", out},
      {"generate", "--task", "doorkey-d2", "--demos", "3"},
      {"generate", "--demos", "3", "--out", out},
      {"generate", "--task", "doorkey-d2", "--demos", "3", "--out", "/proc/rpn/x.h5"},
      {"generate", "--task", "doorkey-d2", "--demos", "3", "--out", out, "--bogus"},
  };
  for (const auto& args : cases) {
    auto r = run_rpn(args, tmp);
    EXPECT_EQ(r.exit_code, 2) << args[2] << " " << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_EQ(r.err.rfind("rpn generate: ", 0), 0u) << r.err;
  }
  // An existing output needs --force.
  ASSERT_EQ(
      run_rpn({"generate", "--task", "doorkey-d2", "--demos", "3", "--out", out, "--quiet"}, tmp)
          .exit_code,
      0);
  auto again = run_rpn({"generate", "--task", "doorkey-d2", "--demos", "3", "--out", out}, tmp);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(run_rpn({"generate", "--task", "doorkey-d2", "--demos", "3", "--out", out, "--force",
                     "--quiet"},
                    tmp)
                .exit_code,
            0);
  EXPECT_EQ(run_rpn({"generate", "--help"}, tmp).exit_code, 0);
}

// An --out that is not a regular file (a FIFO here; a device node alike) is refused with one line,
// with or without --force, and never replaced; --force keeps files in the parts directory that
// generate did not write.
TEST(CliGenerate, ForceNeverReplacesSpecialFilesOrForeignParts) {
  TempDir tmp;
  namespace fs = std::filesystem;
  const auto fifo = tmp / "fifo.h5";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (bool force : {false, true}) {
    std::vector<std::string> args = {"generate", "--task", "doorkey-d2", "--demos", "3",
                                     "--out",    fifo.string(), "--quiet"};
    if (force) args.push_back("--force");
    auto r = run_rpn(args, tmp);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_fifo(fifo));
  }
  const auto out = tmp / "a.h5";
  fs::create_directories(tmp / "a.h5.parts");
  std::ofstream(tmp / "a.h5.parts" / "mine.txt") << "mine";
  auto r = run_rpn({"generate", "--task", "doorkey-d2", "--demos", "3", "--out", out.string(),
                    "--force", "--quiet"},
                   tmp);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(is_one_line(r.err)) << r.err;
  EXPECT_EQ(slurp(tmp / "a.h5.parts" / "mine.txt"), "mine");
}

// On a full disk, shard writing (a 2 MB tmpfs: the first 50-demo shard, ~2.9 MB uncompressed,
// does not fit) and the final merge (5960 KiB: the two shards of 100 demos, ~5.7 MiB, fit, the
// compressed ~0.37 MB output does not) fail with one line and exit 1 (docs/cli.md "Exit codes"):
// no crash at exit (HDF5's exit-time cleanup crashed with SIGSEGV), no temporary left beside the
// output, finished shards kept for a rerun.
TEST(CliGenerate, DiskFullIsOneLineExitOne) {
  TempDir tmp;
  for (const auto& [bytes, demos, stage] :
       {std::tuple{size_t{2} << 20, "100", "shard"}, std::tuple{size_t{5960} << 10, "100", "merge"}}) {
    SmallTmpfs disk(tmp, stage, bytes);
    if (!disk.ok()) GTEST_SKIP() << disk.why();
    const auto out = disk / "a.h5";
    auto r = run_rpn({"generate", "--task", "doorkey-d2", "--demos", demos, "--shard-size", "50",
                      "--out", out.string(), "--quiet"},
                     tmp);
    EXPECT_EQ(r.exit_code, 1) << stage << ": " << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("disk full"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
    for (const auto& e : std::filesystem::recursive_directory_iterator(disk.path())) {
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
    }
    if (std::string(stage) == "merge") {
      EXPECT_NE(r.err.find(out.string() + ": "), std::string::npos) << r.err;  // the merge failed
      EXPECT_TRUE(std::filesystem::exists(disk / "a.h5.parts/shard-00001.h5.sha256"));
    }
  }
}

}  // namespace
}  // namespace rpn::testing
