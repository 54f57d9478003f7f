// Format 2 (crop table) and the streamed step store: a file-backed store (cache file + pread)
// holds exactly what the in-memory store of the same data holds; format-1 files still read;
// cache files are reused and bad files give one-line errors.

#include "rpn/data/step_store.h"

#include <gtest/gtest.h>

#include <cstring>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/data/recorder.h"
#include "support/image_dataset.h"
#include "support/toy_env.h"
#include "test_util.h"

namespace rpn::data {
namespace {

Dataset toy_dataset(int n) {
  testing::ToyDoorsEnv env(3);
  Dataset d;
  d.info = testing::toy_image_info(env);
  d.info.observation_shape = {testing::ToyDoorsEnv::kObjects, testing::ToyDoorsEnv::kFeatures};
  for (int i = 0; i < n; ++i) {
    d.append(*record_demonstration(env, derive_seed(11, "demo", static_cast<uint64_t>(i)), i));
  }
  return d;
}

StoreOptions on_disk(const std::filesystem::path& cache) {
  StoreOptions o;
  o.cache_dir = cache;
  o.memory_limit_bytes = 0;
  o.block_steps = 7;  // many blocks, episodes split across HDF5 chunks
  return o;
}

// Every step's view of two stores is identical.
void expect_same(const StepStore& a, const StepStore& b) {
  ASSERT_EQ(a.num_episodes(), b.num_episodes());
  ASSERT_EQ(a.num_steps(), b.num_steps());
  ASSERT_EQ(a.images(), b.images());
  ASSERT_EQ(a.level_part_bytes(), b.level_part_bytes());
  std::vector<uint8_t> sa, sb;
  const size_t cs = static_cast<size_t>(a.info().crop_size());
  for (int64_t e = 0; e < a.num_episodes(); ++e) {
    ASSERT_EQ(a.episode_begin(e), b.episode_begin(e));
    ASSERT_EQ(a.episode_end(e), b.episode_end(e));
  }
  for (int64_t i = 0; i < a.num_steps(); ++i) {
    ASSERT_EQ(a.num_levels(i), b.num_levels(i)) << i;
    for (int l = 0; l < a.num_levels(i); ++l) {
      EXPECT_EQ(a.reachable(i, l), b.reachable(i, l));
      auto x = a.level(i, l, &sa);
      auto y = b.level(i, l, &sb);
      ASSERT_TRUE(x.ok() && y.ok());
      EXPECT_EQ(std::memcmp(*x, *y, 3 * a.level_part_bytes()), 0) << "step " << i << " level " << l;
    }
    ASSERT_EQ(a.num_satisfied_rows(i), b.num_satisfied_rows(i));
    for (int64_t r = 0; r < a.num_satisfied_rows(i); ++r) {
      auto x = a.satisfied_row(i, r, &sa);
      auto y = b.satisfied_row(i, r, &sb);
      ASSERT_TRUE(x.ok() && y.ok());
      EXPECT_EQ(std::memcmp(*x, *y, 4 * static_cast<size_t>(a.info().satisfied_width())), 0);
    }
    ASSERT_EQ(a.num_dependency_rows(i), b.num_dependency_rows(i));
    for (int64_t r = 0; r < a.num_dependency_rows(i); ++r) {
      auto x = a.dependency_row(i, r, &sa);
      auto y = b.dependency_row(i, r, &sb);
      ASSERT_TRUE(x.ok() && y.ok());
      EXPECT_EQ(std::memcmp(*x, *y, 4 * static_cast<size_t>(a.info().dependency_width())), 0);
    }
    if (a.images()) {
      // Same crop rows, and the same bytes behind them.
      const auto ra = a.crop_rows(i), rb = b.crop_rows(i);
      ASSERT_TRUE(std::equal(ra.begin(), ra.end(), rb.begin(), rb.end())) << i;
      for (int32_t c : ra) {
        auto x = a.crop(c, &sa);
        auto y = b.crop(c, &sb);
        ASSERT_TRUE(x.ok() && y.ok());
        EXPECT_EQ(std::memcmp(*x, *y, cs), 0);
      }
    } else {
      auto x = a.observation(i, &sa);
      auto y = b.observation(i, &sb);
      ASSERT_TRUE(x.ok() && y.ok());
      EXPECT_EQ(std::memcmp(*x, *y, static_cast<size_t>(a.info().observation_size())), 0);
    }
  }
}

TEST(CropTable, DistinctCropsOnceInOrderOfFirstAppearance) {
  // 2 steps x 3 objects of 2-byte crops: A B A / B C A.
  const std::vector<uint8_t> obs = {1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 1, 1};
  CropTable t;
  build_crop_table(obs, 2, 3, 2, 10, &t);
  EXPECT_EQ(t.count, 3);
  EXPECT_EQ(t.crops, (std::vector<uint8_t>{1, 1, 2, 2, 3, 3}));
  EXPECT_EQ(t.index, (std::vector<int32_t>{10, 11, 10, 11, 12, 10}));
}

TEST(CropTable, ImageFilesStoreEachEpisodesCropsOnceAndRoundTrip) {
  rpn::testing::TempDir tmp;
  const Dataset d = testing::toy_image_dataset(6);
  const DatasetSizes z = d.sizes();
  EXPECT_GT(z.crops, 0);
  EXPECT_LT(z.crops, d.num_steps() * d.info.num_objects / 2);  // repeated crops stored once
  ASSERT_TRUE(write_dataset(tmp / "img.h5", d).ok());
  auto sizes = read_dataset_sizes(tmp / "img.h5");
  ASSERT_TRUE(sizes.ok());
  EXPECT_EQ(sizes->crops, z.crops);
  auto r = read_dataset(tmp / "img.h5");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->observation, d.observation);
  EXPECT_EQ(content_hash(*r), content_hash(d));
  // A format-1 file of the same data (dense observations) and a format-2 file (crop table, no
  // name or layout attributes) read to the same dataset, in memory in the current layout.
  for (int version : {1, 2}) {
    Dataset old = d;
    old.info.format_version = version;
    const auto path = tmp / ("v" + std::to_string(version) + ".h5");
    ASSERT_TRUE(write_dataset(path, old).ok());
    auto info = read_dataset_info(path);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->format_version, version);
    auto back = read_dataset(path);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(content_hash(*back), content_hash(d));
    EXPECT_EQ(back->info.format_version, kFormatVersion);
  }
}

TEST(StepStore, StreamedEqualsInMemoryForImagesGridRowsAndFormatOne) {
  rpn::testing::TempDir tmp;
  for (int kind = 0; kind < 3; ++kind) {
    Dataset d = kind == 1 ? toy_dataset(9) : testing::toy_image_dataset(9);
    if (kind == 2) d.info.format_version = 1;
    const auto path = tmp / fmt::format("d{}.h5", kind);
    ASSERT_TRUE(write_dataset(path, d).ok());
    auto whole = read_dataset(path);
    ASSERT_TRUE(whole.ok());
    auto mem = StepStore::from_dataset(*whole);
    EXPECT_FALSE(mem->file_backed());
    auto disk = StepStore::open(path, on_disk(tmp / "cache"));
    ASSERT_TRUE(disk.ok()) << disk.error().message;
    EXPECT_TRUE((*disk)->file_backed());
    expect_same(*mem, **disk);
    // Small files stay in memory by default, with the same contents.
    auto small = StepStore::open(path, StoreOptions{.cache_dir = tmp / "cache"});
    ASSERT_TRUE(small.ok());
    EXPECT_FALSE((*small)->file_backed());
    expect_same(*mem, **small);
  }
}

TEST(StepStore, CacheFileIsReusedAndRebuiltWhenItDoesNotMatch) {
  rpn::testing::TempDir tmp;
  const auto path = tmp / "img.h5";
  ASSERT_TRUE(write_dataset(path, testing::toy_image_dataset(5)).ok());
  auto a = StepStore::open(path, on_disk(tmp / "cache"));
  ASSERT_TRUE(a.ok()) << a.error().message;
  const auto cache = (*a)->cache_path();
  ASSERT_TRUE(std::filesystem::exists(cache));
  EXPECT_EQ(cache.filename().string(), *sha256_file(path) + ".rpnstore");
  const auto bytes = *read_file(cache);
  auto b = StepStore::open(path, on_disk(tmp / "cache"));  // reused
  ASSERT_TRUE(b.ok()) << b.error().message;
  expect_same(**a, **b);
  // A truncated cache file is rebuilt, to the same bytes.
  ASSERT_TRUE(write_file_atomic(cache, bytes.substr(0, bytes.size() / 2)).ok());
  auto c = StepStore::open(path, on_disk(tmp / "cache"));
  ASSERT_TRUE(c.ok()) << c.error().message;
  expect_same(**a, **c);
  EXPECT_EQ(*read_file(cache), bytes);
}

TEST(StepStore, BadFilesGiveOneLineErrors) {
  rpn::testing::TempDir tmp;
  const auto good = tmp / "good.h5";
  ASSERT_TRUE(write_dataset(good, testing::toy_image_dataset(6)).ok());
  const std::string bytes = *read_file(good);
  auto expect_error = [&](const std::filesystem::path& p) {
    auto r = StepStore::open(p, on_disk(tmp / "cache"));
    ASSERT_FALSE(r.ok()) << p;
    EXPECT_NE(r.error().message.find(p.string()), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
  };
  expect_error(tmp / "missing.h5");
  for (double frac : {0.1, 0.5, 0.9, 0.99}) {
    const auto p = tmp / fmt::format("trunc{}.h5", frac);
    ASSERT_TRUE(
        write_file_atomic(p, bytes.substr(0, static_cast<size_t>(frac * bytes.size()))).ok());
    expect_error(p);
  }
  std::string corrupt = bytes;
  for (size_t k = corrupt.size() / 3; k < 2 * corrupt.size() / 3; ++k) corrupt[k] = '\xAB';
  ASSERT_TRUE(write_file_atomic(tmp / "corrupt.h5", corrupt).ok());
  expect_error(tmp / "corrupt.h5");
}

}  // namespace
}  // namespace rpn::data
