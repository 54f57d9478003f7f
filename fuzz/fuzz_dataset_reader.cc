// libFuzzer target for the dataset reader (data/dataset.h): every input is written to a file and
// read the two ways rpn reads datasets, streamed (DatasetReader: rpn train; every bulk array in
// one range, then the steps one by one) and, when its tables open, whole (read_dataset:
// generate's merge, rpn.read_dataset). Properties checked on every input:
//   * no crash, no sanitizer report, no exception escapes;
//   * every error is one non-empty line.
// Seeds: with RPN_FUZZ_SEEDS=DIR the target first writes real small files into DIR (a DoorKey
// and a RoomGoal dataset from `generate_dataset`, 2 demonstrations each), which scripts/fuzz
// passes as the corpus; nothing binary is committed.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/data/dataset.h"
#include "rpn/data/generate.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/envs/task_registry.h"

namespace {

namespace fs = std::filesystem;
using rpn::data::DatasetReader;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_dataset_reader: %s\n  %s\n", what, detail.c_str());
  std::abort();
}

void check_message(const rpn::Error& e) {
  if (e.message.empty() || e.message.find('\n') != std::string::npos) {
    fail("bad error message", e.message);
  }
}

void check(const rpn::Status& st) {
  if (!st.ok()) check_message(st.error());
}

void write_seeds(const fs::path& dir) {
  fs::create_directories(dir);
  rpn::envs::TaskRegistry registry;
  rpn::envs::grid::register_grid_tasks(registry);
  for (const char* task : {"doorkey-d2", "roomgoal-train"}) {
    rpn::data::GenerateOptions o;
    o.task = task;
    o.demos = 2;
    o.out = dir / (std::string(task) + ".h5");
    o.force = true;
    o.quiet = true;
    auto r = rpn::data::generate_dataset(registry, o);
    if (!r.ok()) fail("cannot write a seed", r.error().message);
  }
}

// The file every input is written to (on a tmpfs where there is one), removed after each input
// (libFuzzer ends without running atexit handlers).
const fs::path& scratch_path() {
  static const fs::path path = [] {
    const char* tmp = std::getenv("TMPDIR");
    const fs::path dir =
        fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::path(tmp ? tmp : "/tmp");
    return dir / ("rpn-fuzz-dataset-" + std::to_string(::getpid()) + ".h5");
  }();
  return path;
}


void read_streamed(DatasetReader& r) {
  const auto& z = r.sizes();
  std::vector<uint8_t> bytes;
  std::vector<int32_t> rows;
  if (r.has_crop_table()) {
    check(r.read_crop_index(0, z.steps, &rows));
    check(r.read_crops(0, z.crops, &bytes));
  } else {
    check(r.read_observation(0, z.steps, &bytes));
  }
  check(r.read_symbolic(0, z.steps, &bytes));
  for (auto which : {DatasetReader::LevelArray::kGoal, DatasetReader::LevelArray::kGoalMask,
                     DatasetReader::LevelArray::kFocus}) {
    check(r.read_levels(which, 0, z.levels, &bytes));
  }
  check(r.read_satisfied(0, z.satisfied_rows, &rows));
  check(r.read_dependency(0, z.dependency_rows, &rows));
  std::vector<rpn::data::ExtraArray> extras;
  check(r.read_extras(&extras));
  // Row by row as well (another code path through the range checks), for small files.
  for (int64_t s = 0; s < z.steps && s < 64; ++s) check(r.read_symbolic(s, 1, &bytes));
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seeds = std::getenv("RPN_FUZZ_SEEDS")) write_seeds(seeds);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fs::path& path = scratch_path();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto reader = DatasetReader::open(path);
  if (reader.ok()) {
    read_streamed(**reader);
    reader->reset();
    // The whole-file reader shares the open and the range checks; it adds the dense
    // observations rebuilt from a crop table. Only worth its cost when the tables opened.
    auto whole = rpn::data::read_dataset(path);
    if (!whole.ok()) check_message(whole.error());
  } else {
    check_message(reader.error());
  }
  std::error_code ec;
  fs::remove(path, ec);
  return 0;
}
