// generate_dataset on the toy env: byte-identical output for any number of workers, reuse of
// finished shards after an interruption, and the one-line errors for bad input.

#include "rpn/data/generate.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/data/dataset.h"
#include "rpn/envs/expert.h"
#include "support/toy_env.h"
#include "test_util.h"

namespace rpn::data {
namespace {

namespace fs = std::filesystem;

// A registry with "toy-d2"; when `fail_after` is set, every env of the registry sabotages the
// resets after that many calls in total (an interruption).
envs::TaskRegistry toy_registry(std::shared_ptr<std::atomic<int>> resets = nullptr,
                                int fail_after = -1) {
  envs::TaskRegistry reg;
  envs::TaskInfo info{"toy-d2", "doorkey", "toy corridor", 100};
  reg.add(info, [resets, fail_after]() -> Result<std::unique_ptr<envs::Env>> {
    auto env = std::make_unique<testing::ToyDoorsEnv>(2);
    if (resets) {
      env->sabotage = [resets, fail_after] { return resets->fetch_add(1) >= fail_after; };
    }
    return std::unique_ptr<envs::Env>(std::move(env));
  });
  return reg;
}

GenerateOptions options(const fs::path& out, int workers) {
  GenerateOptions o;
  o.task = "toy-d2";
  o.demos = 230;
  o.seed = 5;
  o.workers = workers;
  o.out = out;
  o.shard_size = 40;
  o.quiet = true;
  return o;
}

TEST(Generate, SameBytesForAnyNumberOfWorkers) {
  rpn::testing::TempDir tmp;
  const auto reg = toy_registry();
  std::vector<std::string> hashes;
  for (int w : {1, 2, 3}) {
    const auto out = tmp / fmt::format("w{}.h5", w);
    auto stats = generate_dataset(reg, options(out, w));
    ASSERT_TRUE(stats.ok()) << stats.error().message;
    EXPECT_EQ(stats->demos, 230);
    EXPECT_EQ(stats->shards, 6);
    EXPECT_EQ(stats->shards_reused, 0);
    EXPECT_EQ(stats->actions, stats->steps - 230);
    EXPECT_FALSE(fs::exists(out.string() + ".parts"));
    hashes.push_back(*sha256_file(out));
  }
  EXPECT_EQ(hashes[0], hashes[1]);
  EXPECT_EQ(hashes[0], hashes[2]);

  // The contents: demonstration i from derive_seed(5, "demo", i), in order.
  auto d = read_dataset(tmp / "w2.h5");
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->num_episodes(), 230);
  int64_t rejected = 0;
  for (int64_t e = 0; e < 230; ++e) {
    EXPECT_EQ(d->episode_index[static_cast<size_t>(e)], e);
    const uint64_t base = derive_seed(5, "demo", static_cast<uint64_t>(e));
    EXPECT_EQ(d->episode_seed[static_cast<size_t>(e)],
              envs::attempt_seed(base, d->episode_rejected[static_cast<size_t>(e)]));
    rejected += d->episode_rejected[static_cast<size_t>(e)];
  }
  EXPECT_GT(rejected, 0);  // about 10 % of toy instances are unsolvable
  EXPECT_EQ(d->info.task, "toy-d2");
  EXPECT_NE(d->info.generator_config.find("\"demos\":230"), std::string::npos);

  // A different seed gives a different dataset.
  auto o = options(tmp / "s6.h5", 2);
  o.seed = 6;
  ASSERT_TRUE(generate_dataset(reg, o).ok());
  EXPECT_NE(*sha256_file(tmp / "s6.h5"), hashes[0]);
}

TEST(Generate, ResumesFromFinishedShards) {
  rpn::testing::TempDir tmp;
  const auto out = tmp / "r.h5";
  ASSERT_TRUE(generate_dataset(toy_registry(), options(tmp / "clean.h5", 1)).ok());

  // Interrupted: the envs break after ~100 resets, i.e. inside the third shard.
  auto resets = std::make_shared<std::atomic<int>>(0);
  auto first = generate_dataset(toy_registry(resets, 100), options(out, 1));
  ASSERT_FALSE(first.ok());
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::exists(tmp / "r.h5.parts" / "shard-00000.h5"));
  EXPECT_TRUE(fs::exists(tmp / "r.h5.parts" / "shard-00001.h5"));

  // A temporary left by the interruption is cleaned up by the rerun.
  ASSERT_TRUE(write_file_atomic(tmp / "r.h5.parts" / ".shard-00002.h5.tmp.1", "partial").ok());
  // The rerun keeps the finished shards and produces the same bytes as a clean run.
  auto second = generate_dataset(toy_registry(), options(out, 2));
  ASSERT_TRUE(second.ok()) << second.error().message;
  EXPECT_GE(second->shards_reused, 2);
  EXPECT_EQ(*sha256_file(out), *sha256_file(tmp / "clean.h5"));

  // A shard written under another configuration is not reused.
  auto o = options(tmp / "x.h5", 1);
  ASSERT_FALSE(generate_dataset(toy_registry(std::make_shared<std::atomic<int>>(0), 100), o).ok());
  o.seed = 99;
  auto other = generate_dataset(toy_registry(), o);
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(other->shards_reused, 0);
}

// Flips one bit in the middle of `path` (or zeroes `block` bytes there).
void corrupt(const fs::path& path, size_t block = 0) {
  auto bytes = read_file(path);
  ASSERT_TRUE(bytes.ok());
  const size_t mid = bytes->size() / 2;
  if (block == 0) {
    (*bytes)[mid] = static_cast<char>((*bytes)[mid] ^ 0x04);
  } else {
    std::fill(bytes->begin() + static_cast<long>(mid - block / 2),
              bytes->begin() + static_cast<long>(mid + block / 2), '\0');
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(std::fwrite(bytes->data(), 1, bytes->size(), f), bytes->size());
  std::fclose(f);
}

// A rerun verifies each finished shard against the checksum recorded when it was finished: a
// shard with a flipped bit, a zeroed block or no checksum is regenerated (not merged, not an
// error), and the final file equals a clean run's; a temporary of the output left by a killed
// merge (a dead pid) is removed.
TEST(Generate, ResumeRegeneratesCorruptShards) {
  rpn::testing::TempDir tmp;
  const auto out = tmp / "r.h5";
  auto o = options(out, 1);
  o.shard_size = 25;
  auto clean = options(tmp / "clean.h5", 1);
  clean.shard_size = 25;
  ASSERT_TRUE(generate_dataset(toy_registry(), clean).ok());
  // Interrupted inside the fifth shard (about 10 % of toy instances are rejected).
  ASSERT_FALSE(generate_dataset(toy_registry(std::make_shared<std::atomic<int>>(0), 118), o).ok());
  const auto parts = tmp / "r.h5.parts";
  for (const char* s : {"shard-00000.h5", "shard-00001.h5", "shard-00002.h5", "shard-00003.h5"}) {
    ASSERT_TRUE(fs::exists(parts / s)) << s;
  }
  corrupt(parts / "shard-00000.h5");
  corrupt(parts / "shard-00001.h5", 4096);
  fs::remove(parts / "shard-00002.h5.sha256");
  // A killed merge's temporary (a pid that no longer runs).
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);
  const auto stale = tmp / (".r.h5.tmp." + std::to_string(child));
  ASSERT_TRUE(write_file_atomic(stale, std::string(100000, 'x')).ok());

  auto rerun = generate_dataset(toy_registry(), o);
  ASSERT_TRUE(rerun.ok()) << rerun.error().message;
  EXPECT_EQ(rerun->shards_reused, 1);  // shard 3 only
  EXPECT_EQ(*sha256_file(out), *sha256_file(tmp / "clean.h5"));
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(parts));
}

TEST(Generate, BadInput) {
  rpn::testing::TempDir tmp;
  const auto reg = toy_registry();
  auto expect_error = [&](GenerateOptions o, const std::string& needle) {
    auto r = generate_dataset(reg, o);
    ASSERT_FALSE(r.ok()) << needle;
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
  };
  auto o = options(tmp / "a.h5", 1);
  o.task = "nope";
  expect_error(o, "unknown task 'nope'");
  o = options(tmp / "a.h5", 1);
  o.demos = 0;
  expect_error(o, "--demos");
  o = options(tmp / "a.h5", 0);
  expect_error(o, "--workers");
  o = options("", 1);
  expect_error(o, "--out");
  // An existing output needs --force.
  o = options(tmp / "a.h5", 1);
  o.demos = 3;
  ASSERT_TRUE(generate_dataset(reg, o).ok());
  expect_error(o, "exists (use --force");
  o.force = true;
  EXPECT_TRUE(generate_dataset(reg, o).ok());
  // Unwritable location.
  fs::create_directories(tmp / "ro");
  ::chmod((tmp / "ro").c_str(), 0555);
  o = options(tmp / "ro" / "sub" / "a.h5", 1);
  if (::geteuid() != 0) expect_error(o, "cannot write in");
  o = options("/proc/rpn-test/a.h5", 1);
  expect_error(o, "cannot write in");
  ::chmod((tmp / "ro").c_str(), 0755);
}

}  // namespace
}  // namespace rpn::data
