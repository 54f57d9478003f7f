// Checkpoints: round trip, refusal of other kinds / corrupt files, and interchange with Debian's
// python3-torch (torch.load + plain torch MLPs reproduce the C++ outputs).

#include "rpn/models/checkpoint.h"

#include <gtest/gtest.h>
#include <torch/serialize.h>
#include <torch/torch.h>

#include <cstdlib>
#include <fstream>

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
