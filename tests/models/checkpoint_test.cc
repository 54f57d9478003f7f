// Checkpoints: round trip, refusal of other kinds / corrupt files, and interchange with Debian's
// python3-torch (torch.load + plain torch MLPs reproduce the C++ outputs).

#include "rpn/models/checkpoint.h"

#include <gtest/gtest.h>
#include <torch/serialize.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include "rpn/base/files.h"
#include "test_util.h"

namespace rpn::models {
namespace {

ModelConfig doorkey(ModelKind kind) {
  return default_model_config(kind, "doorkey", "doorkey-d2", 12, 12, 5, {12, 69});
}

CheckpointMeta meta_for(const ModelConfig& c) {
  CheckpointMeta m;
  m.model = c;
  m.train = {{"seed", 3}};
  m.data_sha256 = std::string(64, 'a');
  m.epoch = 2;
  return m;
}

TEST(Checkpoint, RoundTripGivesIdenticalOutputs) {
  rpn::testing::TempDir dir;
  torch::manual_seed(1);
  PlannerNet net(doorkey(ModelKind::kRpn));
  OptimizerState opt;
  opt.step = 17;
  for (const auto& p : net->named_parameters()) {
    opt.exp_avg[p.key()] = torch::full(p.value().sizes(), 0.5);
    opt.exp_avg_sq[p.key()] = torch::full(p.value().sizes(), 0.25);
  }
  ASSERT_TRUE(save_checkpoint(dir / "a.pt", meta_for(net->config()), net, &opt).ok());
  auto loaded = load_checkpoint(dir / "a.pt", ModelKind::kRpn);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->meta.epoch, 2);
  EXPECT_EQ(loaded->meta.data_sha256, std::string(64, 'a'));
  EXPECT_EQ(loaded->meta.model.to_json(), net->config().to_json());
  ASSERT_TRUE(loaded->optimizer.has_value());
  EXPECT_EQ(loaded->optimizer->step, 17);
  EXPECT_TRUE(loaded->optimizer->exp_avg_sq.begin()->second.equal(
      torch::full(loaded->optimizer->exp_avg_sq.begin()->second.sizes(), 0.25)));

  torch::NoGradGuard no_grad;
  auto states = torch::rand({4, 12, 69});
  auto focus = torch::zeros({4, 12, 5, 3});
  focus.select(3, 2).fill_(1);
  net->eval();
  auto f1 = net->encode(states);
  auto f2 = loaded->net->encode(states);
  EXPECT_TRUE(net->preimage(f1, focus).equal(loaded->net->preimage(f2, focus)));
  EXPECT_TRUE(net->reachable(f1, focus).equal(loaded->net->reachable(f2, focus)));
}

TEST(Checkpoint, RefusesOtherKindsAndBrokenFiles) {
  rpn::testing::TempDir dir;
  torch::manual_seed(1);
  PlannerNet net(doorkey(ModelKind::kSsOnly));
  ASSERT_TRUE(save_checkpoint(dir / "ss.pt", meta_for(net->config()), net).ok());
  auto wrong = load_checkpoint(dir / "ss.pt", ModelKind::kRpn);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("'ss-only' model, expected 'rpn'"), std::string::npos)
      << wrong.error().message;
  EXPECT_EQ(wrong.error().message.find('\n'), std::string::npos);

  // Truncated, garbage and missing files.
  auto bytes = read_file(dir / "ss.pt");
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(write_file_atomic(dir / "cut.pt", bytes->substr(0, bytes->size() / 2)).ok());
  auto cut = load_checkpoint(dir / "cut.pt");
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.error().message.find("cut.pt"), std::string::npos);
  ASSERT_TRUE(write_file_atomic(dir / "junk.pt", "not a checkpoint at all").ok());
  EXPECT_FALSE(load_checkpoint(dir / "junk.pt").ok());
  EXPECT_FALSE(load_checkpoint(dir / "missing.pt").ok());

  // A pickled dict that is not ours, and one whose state dict misses a parameter.
  c10::Dict<c10::IValue, c10::IValue> other(c10::StringType::get(), c10::AnyType::get());
  other.insert("format", std::string("something-else"));
  auto other_bytes = torch::pickle_save(c10::IValue(other));
  ASSERT_TRUE(
      write_file_atomic(dir / "other.pt", std::string(other_bytes.begin(), other_bytes.end()))
          .ok());
  EXPECT_FALSE(load_checkpoint(dir / "other.pt").ok());

  // Feature size mismatch: metadata says n_in = 70 but tensors are for 69.
  auto meta = meta_for(net->config());
  meta.model.observation_shape = {12, 70};
  ASSERT_TRUE(save_checkpoint(dir / "mismatch.pt", meta, net).ok());
  auto mm = load_checkpoint(dir / "mismatch.pt");
  ASSERT_FALSE(mm.ok());
  EXPECT_NE(mm.error().message.find("has shape"), std::string::npos) << mm.error().message;
}

// Checkpoints written before weights_only support: torch::pickle_save of TorchScript-typed dicts
// (Dict[str, Tensor] tagged with torch.jit._pickle.restore_type_tag). They still load.
TEST(Checkpoint, LoadsTheOlderTaggedLayout) {
  rpn::testing::TempDir dir;
  torch::manual_seed(2);
  PlannerNet net(doorkey(ModelKind::kE2e));
  using Dict = c10::Dict<c10::IValue, c10::IValue>;
  Dict sd(c10::StringType::get(), c10::TensorType::get());
  for (const auto& p : net->named_parameters()) sd.insert(p.key(), p.value().detach().clone());
  Dict root(c10::StringType::get(), c10::AnyType::get());
  root.insert("format", std::string("rpn-checkpoint"));
  root.insert("version", int64_t{1});
  root.insert("metadata", meta_for(net->config()).to_json().dump());
  root.insert("state_dict", sd);
  const auto bytes = torch::pickle_save(c10::IValue(root));
  const std::string text(bytes.begin(), bytes.end());
  ASSERT_NE(text.find("restore_type_tag"), std::string::npos);  // really the old layout
  ASSERT_TRUE(write_file_atomic(dir / "old.pt", text).ok());
  auto loaded = load_checkpoint(dir / "old.pt", ModelKind::kE2e);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  for (const auto& p : net->named_parameters()) {
    EXPECT_TRUE(p.value().equal(loaded->net->named_parameters()[p.key()])) << p.key();
  }
  // What we write now has no type tags (PyTorch's weights_only unpickler refuses them).
  ASSERT_TRUE(save_checkpoint(dir / "new.pt", meta_for(net->config()), net).ok());
  auto now = read_file(dir / "new.pt");
  ASSERT_TRUE(now.ok());
  EXPECT_EQ(now->find("restore_type_tag"), std::string::npos);
  EXPECT_NE(now->find("_rebuild_tensor_v2"), std::string::npos);
}

// A checkpoint with optimizer state, its bytes, and whether a load of `path` gives exactly its
// content (parameters, optimizer moments and step, metadata).
struct Reference {
  PlannerNet net{nullptr};
  OptimizerState opt;
  CheckpointMeta meta;
  std::string bytes;
};

Reference write_reference(const std::filesystem::path& path) {
  torch::manual_seed(7);
  Reference r;
  r.net = PlannerNet(doorkey(ModelKind::kRpn));
  r.opt.step = 40;
  for (const auto& p : r.net->named_parameters()) {
    r.opt.exp_avg[p.key()] = torch::randn(p.value().sizes()) * 0.01;
    r.opt.exp_avg_sq[p.key()] = torch::rand(p.value().sizes()) * 0.001;
  }
  r.meta = meta_for(r.net->config());
  EXPECT_TRUE(save_checkpoint(path, r.meta, r.net, &r.opt).ok());
  r.bytes = *read_file(path);
  return r;
}

bool same_content(const LoadedModel& m, const Reference& r) {
  if (m.meta.to_json() != r.meta.to_json() || !m.optimizer || m.optimizer->step != r.opt.step) {
    return false;
  }
  auto mine = m.net->named_parameters();
  for (const auto& p : r.net->named_parameters()) {
    const auto& k = p.key();
    if (!mine[k].equal(p.value()) || !m.optimizer->exp_avg.at(k).equal(r.opt.exp_avg.at(k)) ||
        !m.optimizer->exp_avg_sq.at(k).equal(r.opt.exp_avg_sq.at(k))) {
      return false;
    }
  }
  return true;
}

// Every mutation of a checkpoint is either refused with one line or loads to exactly the
// original content (a flip in bytes nothing reads): 0 silent acceptances of changed content.
// 300 mutations: single bit flips at 200 random positions, 50 random 4 kB-aligned blocks zeroed
// and 50 overwritten with random bytes.
TEST(Checkpoint, EveryCorruptionIsDetected) {
  rpn::testing::TempDir dir;
  const Reference ref = write_reference(dir / "ref.pt");
  const size_t n = ref.bytes.size();
  ASSERT_GT(n, 16384u);
  std::vector<std::string> mutants;
  std::mt19937_64 gen(11);
  for (int i = 0; i < 200; ++i) {
    std::string m = ref.bytes;
    const size_t at = static_cast<size_t>(gen() % n);
    m[at] = static_cast<char>(m[at] ^ (1 << (gen() % 8)));
    mutants.push_back(std::move(m));
  }
  for (int i = 0; i < 50; ++i) {
    const size_t at = static_cast<size_t>(gen() % (n / 4096 + 1)) * 4096;
    std::string zero = ref.bytes, noise = ref.bytes;
    for (size_t k = at; k < std::min(n, at + 4096); ++k) {
      zero[k] = 0;
      noise[k] = static_cast<char>(gen());
    }
    mutants.push_back(std::move(zero));
    mutants.push_back(std::move(noise));
  }
  int refused = 0, intact = 0, silent = 0;
  for (size_t i = 0; i < mutants.size(); ++i) {
    if (mutants[i] == ref.bytes) continue;
    ASSERT_TRUE(write_file_atomic(dir / "m.pt", mutants[i]).ok());
    auto loaded = load_checkpoint(dir / "m.pt");
    if (!loaded.ok()) {
      ++refused;
      EXPECT_EQ(loaded.error().message.find('\n'), std::string::npos) << loaded.error().message;
    } else if (same_content(*loaded, ref)) {
      ++intact;
    } else {
      ++silent;
      ADD_FAILURE() << "mutant " << i << " loaded with changed content";
    }
  }
  EXPECT_EQ(silent, 0);
  EXPECT_GT(refused, static_cast<int>(mutants.size()) / 2) << "intact: " << intact;
}

TEST(Checkpoint, RefusesNonFiniteWeightsAbsurdSizesAndNegativeSteps) {
  rpn::testing::TempDir dir;
  torch::manual_seed(3);
  PlannerNet net(doorkey(ModelKind::kRpn));
  auto expect_refused = [&](const std::string& file, const std::string& why) {
    auto loaded = load_checkpoint(dir / file);
    ASSERT_FALSE(loaded.ok()) << file;
    EXPECT_NE(loaded.error().message.find(why), std::string::npos) << loaded.error().message;
    EXPECT_EQ(loaded.error().message.find('\n'), std::string::npos);
  };
  // Metadata asking for a 2e9-wide layer: refused before the model is built.
  auto meta = meta_for(net->config());
  meta.model.hidden = {2000000000};
  ASSERT_TRUE(save_checkpoint(dir / "wide.pt", meta, net).ok());
  expect_refused("wide.pt", "hidden width 2000000000 exceeds the limit");
  meta = meta_for(net->config());
  meta.model.num_objects = meta.model.num_entities = 100000;
  ASSERT_TRUE(save_checkpoint(dir / "many.pt", meta, net).ok());
  expect_refused("many.pt", "exceed the limits");
  // A negative optimizer step.
  OptimizerState opt;
  opt.step = -5;
  for (const auto& p : net->named_parameters()) {
    opt.exp_avg[p.key()] = torch::zeros(p.value().sizes());
    opt.exp_avg_sq[p.key()] = torch::zeros(p.value().sizes());
  }
  ASSERT_TRUE(save_checkpoint(dir / "step.pt", meta_for(net->config()), net, &opt).ok());
  expect_refused("step.pt", "optimizer step -5 is negative");
  // NaN and infinite weights (a diverged run): the checksum matches, the values are refused.
  {
    torch::NoGradGuard no_grad;
    net->named_parameters()["preimage.mlp.0.weight"].fill_(std::nanf(""));
  }
  ASSERT_TRUE(save_checkpoint(dir / "nan.pt", meta_for(net->config()), net).ok());
  expect_refused("nan.pt", "parameter 'preimage.mlp.0.weight' holds NaN or infinite values");
}

TEST(Checkpoint, PythonTorchLoadsItAndReproducesOutputs) {
  if (std::system("/usr/bin/python3 -c 'import torch' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 with torch is not available";
  }
  rpn::testing::TempDir dir;
  torch::manual_seed(5);
  PlannerNet net(doorkey(ModelKind::kRpn));
  OptimizerState opt;
  for (const auto& p : net->named_parameters()) {
    opt.exp_avg[p.key()] = torch::zeros(p.value().sizes());
    opt.exp_avg_sq[p.key()] = torch::zeros(p.value().sizes());
  }
  ASSERT_TRUE(save_checkpoint(dir / "rpn.pt", meta_for(net->config()), net, &opt).ok());

  // Fixed inputs and the C++ outputs, pickled for the script.
  torch::NoGradGuard no_grad;
  net->eval();
  const int64_t b = 6;
  auto states = torch::randint(0, 2, {b, 12, 69}).to(torch::kFloat32);
  auto focus = torch::zeros({b, 12, 5, 3});
  focus.select(3, 2).fill_(1);
  focus[0][3][1] = torch::tensor({0.0f, 1.0f, 0.0f});
  auto sat_entity = torch::tensor({0, 3, 5, 7, 11, 2}, torch::kInt64);
  auto sat_symbols = torch::randint(0, 2, {b, 10}).to(torch::kFloat32);
  auto dep_src = torch::tensor({1, 2, 3, 4, 5, 6}, torch::kInt64);
  auto dep_tgt = torch::tensor({0, 11, 10, 9, 8, 7}, torch::kInt64);
  auto dep_symbols = torch::randint(0, 2, {b, 20}).to(torch::kFloat32);
  auto f = net->encode(states);
  c10::Dict<std::string, torch::Tensor> c;
  c.insert("states", states);
  c.insert("focus", focus);
  c.insert("sat_entity", sat_entity);
  c.insert("sat_symbols", sat_symbols);
  c.insert("dep_src", dep_src);
  c.insert("dep_tgt", dep_tgt);
  c.insert("dep_symbols", dep_symbols);
  c.insert("preimage", net->preimage(f, focus));
  c.insert("reachable", net->reachable(f, focus));
  c.insert("satisfied", net->satisfied(f, sat_entity, sat_symbols));
  c.insert("dependency", net->dependency(f, dep_src, dep_tgt, dep_symbols));
  auto case_bytes = torch::pickle_save(c10::IValue(c));
  ASSERT_TRUE(
      write_file_atomic(dir / "case.pt", std::string(case_bytes.begin(), case_bytes.end())).ok());

  const auto script = rpn::testing::source_dir() / "tests/models/check_checkpoint.py";
  const std::string cmd = "/usr/bin/python3 " + script.string() + " " + (dir / "rpn.pt").string() +
                          " " + (dir / "case.pt").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

}  // namespace
}  // namespace rpn::models
