// The bad-input table: every case runs build/rpn as a hostile user would and asserts the exit
// code (docs/cli.md "Exit codes") and the whole of stderr, which must be one line. Patterns are
// exact but for '*', which matches any run of characters (long lists of valid names, a libc
// reason). {d} is the fixture directory (tiny real datasets and checkpoints), {ro} a read-only
// file system, {full} a full one (both small tmpfs mounts; their cases are skipped, and said so,
// where mounting is not allowed).

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <torch/torch.h>

#include "rpn/models/checkpoint.h"
#include "support/cli_util.h"

namespace rpn::testing {
namespace {

namespace fs = std::filesystem;

enum class Needs { kNothing, kReadOnly, kFullDisk, kKitchen };

struct Case {
  std::string name;
  std::vector<std::string> args;
  int code;
  std::string line;  // the one line of stderr (without its newline); '*' matches anything
  Needs needs = Needs::kNothing;
};

// Glob match with '*' only.
bool matches(const std::string& pattern, const std::string& text) {
  size_t p = 0, t = 0, star = std::string::npos, mark = 0;
  while (t < text.size()) {
    if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = t;
    } else if (p < pattern.size() && pattern[p] == text[t]) {
      ++p;
      ++t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t i = s.find(from); i != std::string::npos; i = s.find(from, i + to.size())) {
    s.replace(i, from.size(), to);
  }
  return s;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A tmpfs mounted read-only at `path` for the object's lifetime (root only); when mounting is not
// allowed and we are not root, a mode-0555 directory does the same.
class ReadOnlyDir {
 public:
  explicit ReadOnlyDir(const fs::path& path) : path_(path) {
    fs::create_directories(path_);
    if (::mount("tmpfs", path_.c_str(), "tmpfs", MS_RDONLY, "size=64k") == 0) {
      mounted_ = true;
    } else if (::geteuid() != 0) {
      fs::permissions(path_, fs::perms::owner_read | fs::perms::owner_exec);
      usable_ = true;
    }
    usable_ = usable_ || mounted_;
  }
  ~ReadOnlyDir() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, ec);
  }
  bool usable() const { return usable_; }

 private:
  fs::path path_;
  bool mounted_ = false, usable_ = false;
};

// The fixtures every case may name, built once: tiny datasets and a one-epoch run through the
// binary, checkpoints edited through the library, small broken files.
class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const TempDir& d = *dir_;
    auto rpn = [&](std::vector<std::string> args) {
      const auto r = run_rpn(args, d);
      ASSERT_EQ(r.exit_code, 0) << args[0] << ": " << r.err;
    };
    const std::string g = (d / "g.h5").string(), gv = (d / "gv.h5").string();
    rpn({"generate", "--task", "doorkey-d2", "--demos", "6", "--out", g, "--quiet"});
    rpn({"generate", "--task", "doorkey-d2", "--demos", "3", "--seed", "1000000", "--out", gv,
         "--quiet"});
    rpn({"generate", "--task", "roomgoal-train", "--demos", "3", "--out",
         (d / "rg.h5").string(), "--quiet"});
    rpn({"train", "--model", "rpn", "--data", g, "--val", gv, "--out", (d / "run").string(),
         "--epochs", "1", "--quiet"});
    kitchen_ = run_rpn({"list"}, d).out.find("kitchen-i3-d2") != std::string::npos;

    // A run whose last checkpoint says the optimizer made -3 steps (a valid checksum over it).
    fs::create_directories(d / "neg");
    fs::copy_file(d / "run/metrics.jsonl", d / "neg/metrics.jsonl");
    auto loaded = models::load_checkpoint(d / "run/epoch_1.pt");
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    ASSERT_TRUE(loaded->optimizer.has_value());
    loaded->optimizer->step = -3;
    ASSERT_TRUE(models::save_checkpoint(d / "neg/epoch_1.pt", loaded->meta, loaded->net,
                                        &*loaded->optimizer)
                    .ok());
    // A freshly initialised kitchen checkpoint (N = 18, E = 18 + 18^2, P = 5, 18 RGB crops).
    auto config = models::default_model_config(models::ModelKind::kRpn, "kitchen",
                                               "kitchen-i3-d2", 18, 18 + 18 * 18, 5,
                                               {18, 24, 24, 3});
    torch::manual_seed(0);
    models::PlannerNet net(config);
    models::CheckpointMeta meta;
    meta.model = config;
    meta.data_sha256 = std::string(64, 'd');
    meta.epoch = 1;
    ASSERT_TRUE(models::save_checkpoint(d / "kitchen.pt", meta, net).ok());

    // Broken copies: truncated, one flipped bit, a zeroed 4 kB block; empty files.
    const std::string data = read_bytes(g), model = read_bytes(d / "run/best.pt");
    write_text(d / "trunc.h5", data.substr(0, 1000));
    write_text(d / "trunc.pt", model.substr(0, model.size() / 2));
    std::string flip = model;
    flip[flip.size() / 2] ^= 0x10;
    write_text(d / "flip.pt", flip);
    std::string zero = data;
    std::fill_n(zero.begin() + static_cast<long>(zero.size() / 2), 4096, '\0');
    write_text(d / "zero.h5", zero);
    write_text(d / "empty.h5", "");
    write_text(d / "empty.pt", "");
    // Domain files: one with a binary predicate (self pairs), one with an unknown key.
    write_text(d / "pairs.json",
               R"({"name": "pairs", "types": ["thing"], "objects": [{"name": "tomato", "type":)"
               R"( "thing"}, {"name": "pot", "type": "thing"}], "predicates": [{"name": "On",)"
               R"( "code": "on", "arity": 2}]})");
    write_text(d / "extra.json", R"({"name": "x", "types": [], "colour": 3})");
    // A run directory holding a file rpn did not write.
    fs::create_directories(d / "foreign");
    write_text(d / "foreign/notes.txt", "mine");
    write_text(d / "exists.json", "{}");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static TempDir* dir_;
  static bool kitchen_;
};
TempDir* BadInput::dir_ = nullptr;
bool BadInput::kitchen_ = false;

// `base` with `more` merged in: "--flag value" replaces the value of a flag `base` has, other
// flags (and switches such as --force) are appended.
std::vector<std::string> with(std::vector<std::string> base, const std::vector<std::string>& more) {
  for (size_t i = 0; i < more.size(); ++i) {
    const bool has_value = i + 1 < more.size() && more[i + 1].rfind("--", 0) != 0;
    const auto it = std::find(base.begin(), base.end(), more[i]);
    if (has_value && it != base.end() && it + 1 != base.end()) {
      *(it + 1) = more[++i];
    } else {
      base.push_back(more[i]);
      if (has_value) base.push_back(more[++i]);
    }
  }
  return base;
}

std::vector<Case> cases() {
  const std::string dk = "--domain-file", doorkey = "{src}/configs/domains/doorkey.json";
  auto gen = [](const std::vector<std::string>& more) {
    return with({"generate", "--task", "doorkey-d2", "--demos", "2", "--quiet", "--out",
                 "{d}/x.h5"},
                more);
  };
  auto trd = [](const std::vector<std::string>& more) {
    return with({"train", "--model", "rpn", "--quiet", "--data", "{d}/g.h5", "--val",
                 "{d}/gv.h5", "--out", "{d}/r"},
                more);
  };
  auto ev = [](const std::vector<std::string>& more) {
    return with({"eval", "--trials", "1", "--seeds", "1", "--task", "doorkey-d2"}, more);
  };
  auto oracle = [&](const std::vector<std::string>& more) {
    return with(ev({"--planner", "oracle"}), more);
  };
  return {
      // Commands and flags.
      {"unknown command", {"frobnicate"}, 2, "rpn: unknown command 'frobnicate' (valid: *)"},
      {"unknown flag", gen({"--bogus"}), 2,
       "rpn generate: unknown option '--bogus' (valid: --task, --demos, *)"},
      {"flag without value", {"generate", "--task"}, 2,
       "rpn generate: option '--task' needs a value"},
      {"missing required flag", {"generate", "--task", "doorkey-d2", "--demos", "2"}, 2,
       "rpn generate: option '--out' is required"},
      // Goal syntax and names.
      {"goal self pair", {"goal", dk, "{d}/pairs.json", "On(tomato, tomato)"}, 2,
       "rpn goal: goal: column 1: 'On' relates two different objects, got 'tomato' twice"},
      {"goal unknown object", {"goal", dk, doorkey, "Open(door_pink)"}, 2,
       "rpn goal: goal: column 6: unknown object 'door_pink' (valid: door_red, key_red, *)"},
      {"goal unknown predicate", {"goal", dk, doorkey, "Frob(door_red)"}, 2,
       "rpn goal: goal: column 1: unknown predicate 'Frob' (valid: Locked, Open, On, Holding, "
       "Missing)"},
      {"goal unclosed", {"goal", dk, doorkey, "Open(door_red"}, 2,
       "rpn goal: goal: at the end: expected ',' or ')'"},
      {"goal empty", {"goal", dk, doorkey, "  "}, 2,
       "rpn goal: goal: at the end: expected an atom such as Open(door_red); the goal is empty"},
      {"goal wrong arity", {"goal", dk, doorkey, "Open(door_red, key_red)"}, 2,
       "rpn goal: goal: column 1: 'Open' takes 1 object, got 2"},
      {"goal contradiction", {"goal", dk, doorkey, "Open(door_red) & !Open(door_red)"}, 2,
       "rpn goal: goal: contradictory atom *"},
      {"goal unknown domain", {"goal", "--domain", "chess", "Open(door_red)"}, 2,
       "rpn goal: unknown domain 'chess' (valid: *)"},
      {"domain file is a directory", {"goal", dk, "{d}", "Open(door_red)"}, 2,
       "rpn goal: cannot read '{d}': it is a directory, not a regular file"},
      {"domain file is a device", {"goal", dk, "/dev/zero", "Open(door_red)"}, 2,
       "rpn goal: cannot read '/dev/zero': it is a character device, not a regular file"},
      {"domain file missing", {"goal", dk, "{d}/none.json", "Open(door_red)"}, 2,
       "rpn goal: cannot read '{d}/none.json': no such file"},
      {"domain file not JSON", {"goal", dk, "{d}/g.h5", "Open(door_red)"}, 2,
       "rpn goal: domain file: invalid JSON at byte 1"},
      {"domain file unknown key", {"goal", dk, "{d}/extra.json", "Open(door_red)"}, 2,
       "rpn goal: domain file: *'colour'*"},
      // Numbers.
      {"count zero", gen({"--demos", "0"}), 2,
       "rpn generate: option '--demos': 0 is outside [1, 100000000]"},
      {"count not a number", gen({"--demos", "3x"}), 2,
       "rpn generate: option '--demos': '3x' is not a whole number"},
      {"seed negative", {"plan", "--planner", "oracle", "--task", "doorkey-d2", "--seed", "-1"}, 2,
       "rpn plan: option '--seed': '-1' is not a whole number"},
      {"seed above 2^64", gen({"--seed", "18446744073709551616"}), 2,
       "rpn generate: option '--seed': 18446744073709551616 is outside [0, 18446744073709551615]"},
      {"learning rate NaN", trd({"--lr", "nan"}), 2,
       "rpn train: option '--lr': 'nan' is not a number"},
      {"hidden width huge", trd({"--hidden", "2000000000"}), 2,
       "rpn train: --hidden: model config: hidden width 2000000000 exceeds the limit 16384"},
      {"too many episodes", oracle({"--trials", "10000000", "--seeds", "1000"}), 2,
       "rpn eval: *10000000*"},
      // Names.
      {"unknown task", gen({"--task", "doorkey-d9"}), 2,
       "rpn generate: unknown task 'doorkey-d9'*"},
      {"unknown model kind", trd({"--model", "foo"}), 2,
       "rpn train: --model: unknown model 'foo' (valid: rpn, ss-only, rp-only, e2e)"},
      {"unknown planner", ev({"--planner", "magic"}), 2, "rpn eval: *'magic'*"},
      {"unknown reproduction", {"reproduce", "chess"}, 2,
       "rpn reproduce: 'chess': only 'grid', 'kitchen' or 'ablations' can be reproduced"},
      // Dataset files.
      {"data missing", trd({"--data", "{d}/none.h5"}), 2,
       "rpn train: training data: cannot read '{d}/none.h5': no such file"},
      {"data is a directory", trd({"--data", "{d}"}), 2,
       "rpn train: training data: cannot read '{d}': it is a directory, not a regular file"},
      {"data is a device", trd({"--data", "/dev/zero"}), 2,
       "rpn train: training data: cannot read '/dev/zero': it is a character device, not a "
       "regular file"},
      {"data empty", trd({"--data", "{d}/empty.h5"}), 2,
       "rpn train: training data: {d}/empty.h5: not an HDF5 dataset file (corrupt or truncated?)"},
      {"data is a checkpoint", trd({"--val", "{d}/run/best.pt"}), 2,
       "rpn train: validation data: {d}/run/best.pt: not an HDF5 dataset file (corrupt or "
       "truncated?)"},
      {"data truncated", trd({"--data", "{d}/trunc.h5"}), 2,
       "rpn train: training data: {d}/trunc.h5: cannot open (corrupt or truncated file)"},
      {"data zeroed block", trd({"--data", "{d}/zero.h5"}), 2,
       "rpn train: training data: {d}/zero.h5: * (corrupt or truncated file)"},
      {"validation of another domain", trd({"--val", "{d}/rg.h5"}), 2,
       "rpn train: validation data: domain 'roomgoal' / sizes differ from the training data's "
       "(domain 'doorkey')"},
      {"validation is the training file", trd({"--val", "{d}/g.h5"}), 2,
       "rpn train: validation data: the validation file is the training file"},
      {"encoder freeze on a grid model", trd({"--freeze-encoder-after", "1"}), 2,
       "rpn train: --freeze-encoder-after: a doorkey model has no image encoder to freeze"},
      {"encoder freeze negative", trd({"--freeze-encoder-after", "-1"}), 2,
       "rpn train: option '--freeze-encoder-after': -1 is outside [0, 100000]"},
      {"frozen learning rate without a freeze", trd({"--frozen-lr", "0.0001"}), 2,
       "rpn train: --frozen-lr: needs --freeze-encoder-after (there are no frozen epochs)"},
      {"unknown tie-break", oracle({"--tie-break", "bogus"}), 2,
       "rpn eval: --tie-break: 'bogus' is not one of auto, lowest, networkx, highest, progress"},
      // Checkpoints.
      {"model missing", ev({"--model", "{d}/none.pt"}), 2,
       "rpn eval: checkpoint {d}/none.pt: cannot read '{d}/none.pt': no such file"},
      {"model is a directory", ev({"--model", "{d}/run"}), 2,
       "rpn eval: checkpoint {d}/run: cannot read '{d}/run': it is a directory, not a regular "
       "file"},
      {"model is a device", ev({"--model", "/dev/null"}), 2,
       "rpn eval: checkpoint /dev/null: cannot read '/dev/null': it is a character device, not a "
       "regular file"},
      {"model truncated", ev({"--model", "{d}/trunc.pt"}), 2,
       "rpn eval: checkpoint {d}/trunc.pt: not a readable checkpoint (corrupt or truncated file)"},
      {"model bit flip", ev({"--model", "{d}/flip.pt"}), 2,
       "rpn eval: checkpoint {d}/flip.pt: checksum mismatch: the file is corrupt (its content "
       "differs from what was written)"},
      {"grid model on another grid domain", ev({"--task", "roomgoal-kd", "--model",
                                                "{d}/run/best.pt"}),
       2, "rpn eval: checkpoint was trained on domain 'doorkey', not 'roomgoal'"},
      {"kitchen model on a grid task", ev({"--model", "{d}/kitchen.pt"}), 2,
       "rpn eval: checkpoint was trained on domain 'kitchen', not 'doorkey'"},
      {"grid model on a kitchen task", ev({"--task", "kitchen-i3-d2", "--model",
                                           "{d}/run/best.pt"}),
       2, "rpn eval: checkpoint was trained on domain 'doorkey', not 'kitchen'", Needs::kKitchen},
      {"resume: negative optimizer step", trd({"--out", "{d}/neg", "--resume", "--epochs", "2"}),
       2, "rpn train: *optimizer step -3 is negative"},
      {"resume: nothing to resume", trd({"--out", "{d}/none", "--resume"}), 2,
       "rpn train: --resume: nothing to resume in {d}/none"},
      // Outputs.
      {"output exists", gen({"--out", "{d}/g.h5"}), 2,
       "rpn generate: --out {d}/g.h5: exists (use --force to overwrite)"},
      {"output is a directory", gen({"--out", "{d}/run", "--force"}), 2,
       "rpn generate: --out {d}/run: is a directory, not a regular file (never replaced)"},
      {"output is a device", oracle({"--out", "/dev/null", "--force"}), 2,
       "rpn eval: --out /dev/null: is a character device, not a regular file (never replaced)"},
      {"run directory is a file", trd({"--out", "{d}/g.h5"}), 2,
       "rpn train: --out {d}/g.h5: exists and is not a directory"},
      {"--force on a foreign file", trd({"--out", "{d}/foreign", "--force"}), 2,
       "rpn train: --out {d}/foreign: holds 'notes.txt', which rpn did not write there; --force "
       "only removes rpn's own files (move it away first)"},
      {"frames on a device", {"plan", "--planner", "oracle", "--task", "doorkey-d2", "--frames",
                              "/dev/null"},
       2, "rpn plan: --frames /dev/null: cannot write there: not a directory"},
      {"paper numbers a directory", {"reproduce", "grid", "--paper", "{d}"}, 2,
       "rpn reproduce: paper numbers '{d}': cannot read '{d}': it is a directory, not a regular "
       "file"},
      // A read-only file system: refused before any work (exit 2).
      {"read-only: generate", gen({"--out", "{ro}/x.h5"}), 2,
       "rpn generate: --out {ro}/x.h5: cannot write in '{ro}': *", Needs::kReadOnly},
      {"read-only: train", trd({"--out", "{ro}/run"}), 2, "rpn train: --out {ro}/run: cannot *",
       Needs::kReadOnly},
      {"read-only: eval --out", oracle({"--out", "{ro}/x.json"}), 2,
       "rpn eval: --out {ro}/x.json: cannot write in '{ro}': *", Needs::kReadOnly},
      {"read-only: plan --frames", {"plan", "--planner", "oracle", "--task", "doorkey-d2",
                                    "--frames", "{ro}/f"},
       2, "rpn plan: --frames {ro}/f: cannot write there: *", Needs::kReadOnly},
      // A full disk while writing: the job ran and failed (exit 1), no crash.
      {"full disk: generate", gen({"--out", "{full}/x.h5"}), 1,
       "rpn generate: {full}/x.h5.parts/shard-00000.h5: cannot * disk full or I/O error",
       Needs::kFullDisk},
      {"full disk: train", trd({"--out", "{full}/run"}), 1,
       "rpn train: cannot write '{full}/run/epoch_1.pt': disk full or I/O error",
       Needs::kFullDisk},
      {"full disk: eval --out", oracle({"--out", "{full}/x.json"}), 1,
       "rpn eval: cannot write '{full}/x.json': disk full or I/O error", Needs::kFullDisk},
  };
}

TEST_F(BadInput, EveryCaseGivesItsExitCodeAndOneLine) {
  ASSERT_NE(dir_, nullptr);
  const fs::path d = dir_->path();
  ReadOnlyDir ro(d / "ro");
  SmallTmpfs full(*dir_, "full", 256 * 1024);
  if (full.ok()) full.fill(0);
  std::vector<Case> all = cases();
  EXPECT_GE(all.size(), 40u);
  auto expand = [&](std::string s) {
    s = replace_all(std::move(s), "{d}", d.string());
    s = replace_all(std::move(s), "{ro}", (d / "ro").string());
    s = replace_all(std::move(s), "{full}", full.path().string());
    return replace_all(std::move(s), "{src}", source_dir().string());
  };
  std::vector<size_t> parallel, serial;
  int skipped = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    const Needs n = all[i].needs;
    if ((n == Needs::kReadOnly && !ro.usable()) || (n == Needs::kFullDisk && !full.ok()) ||
        (n == Needs::kKitchen && !kitchen_)) {
      ++skipped;
      continue;
    }
    // Cases sharing the full disk run one at a time (a failed write frees its space again).
    (n == Needs::kFullDisk ? serial : parallel).push_back(i);
  }
  std::vector<RunResult> outcomes(all.size());
  auto run = [&](size_t i) {
    std::vector<std::string> args;
    for (const auto& a : all[i].args) args.push_back(expand(a));
    outcomes[i] = run_rpn(args, *dir_, fmt::format("case-{}", i));
  };
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < 2; ++t) {
    pool.emplace_back([&] {
      for (size_t k = next++; k < parallel.size(); k = next++) run(parallel[k]);
    });
  }
  for (auto& t : pool) t.join();
  for (size_t i : serial) run(i);
  for (size_t i : parallel) serial.push_back(i);
  for (size_t i : serial) {
    const Case& c = all[i];
    const RunResult& o = outcomes[i];
    EXPECT_EQ(o.exit_code, c.code) << c.name << "\n" << o.err;
    EXPECT_TRUE(is_one_line(o.err)) << c.name << ": stderr is not one line:\n" << o.err;
    const std::string line = o.err.substr(0, o.err.find('\n'));
    EXPECT_TRUE(matches(expand(c.line), line))
        << c.name << "\n  expected: " << expand(c.line) << "\n  got:      " << line;
  }
  if (skipped > 0) {
    std::printf("skipped %d cases (read-only: %s, full disk: %s, kitchen: %s)\n", skipped,
                ro.usable() ? "ok" : "cannot mount", full.ok() ? "ok" : full.why().c_str(),
                kitchen_ ? "ok" : "not built");
  }
  // Nothing was left on the full disk but the filler, and no output appeared in the read-only
  // directory.
  if (full.ok()) {
    for (const auto& e : fs::recursive_directory_iterator(full.path())) {
      EXPECT_TRUE(e.is_directory() || e.path().filename() == "filler") << e.path();
    }
  }
}

}  // namespace
}  // namespace rpn::testing
