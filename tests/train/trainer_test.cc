// The training loop on small hand-built datasets: outputs of a run directory, determinism for a
// seed and any worker count, resume == uninterrupted, run-directory protection, all four kinds.

#include "rpn/train/trainer.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <fstream>

#include "rpn/models/batch.h"
#include "rpn/models/checkpoint.h"
#include "rpn/models/modules.h"
#include "rpn/train/losses.h"
#include "support/synthetic.h"
#include "test_util.h"

namespace rpn::train {
namespace {

using models::ModelKind;

TrainInputs inputs(bool images = false) {
  rpn::testing::SyntheticSpec spec;
  spec.images = images;
  spec.pairs = images;
  spec.episodes = images ? 6 : 24;
  spec.steps = 8;
  TrainInputs in;
  in.train = *data::StepStore::from_episodes(rpn::testing::synthetic_episodes(spec),
                                             rpn::testing::synthetic_entities(spec),
                                             spec.predicates);
  spec.seed = 2;
  spec.episodes = 6;
  in.val = *data::StepStore::from_episodes(rpn::testing::synthetic_episodes(spec),
                                           rpn::testing::synthetic_entities(spec),
                                           spec.predicates);
  in.domain = "synthetic";
  in.task = "synthetic";
  in.num_objects = spec.num_objects;
  in.num_entities = rpn::testing::synthetic_entities(spec);
  in.num_predicates = spec.predicates;
  in.train_sha256 = "t";
  in.val_sha256 = "v";
  return in;
}

TrainOptions options(const std::filesystem::path& out, int epochs) {
  TrainOptions o;
  o.out = out;
  o.epochs = epochs;
  o.batch_size = 16;
  o.quiet = true;
  return o;
}

std::map<std::string, torch::Tensor> weights(const std::filesystem::path& ckpt) {
  auto m = models::load_checkpoint(ckpt);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
  std::map<std::string, torch::Tensor> out;
  if (!m.ok()) return out;
  for (const auto& p : m->net->named_parameters()) out[p.key()] = p.value().clone();
  return out;
}

bool same(const std::map<std::string, torch::Tensor>& a,
          const std::map<std::string, torch::Tensor>& b) {
  if (a.size() != b.size() || a.empty()) return false;
  for (const auto& [k, v] : a) {
    if (!b.count(k) || !v.equal(b.at(k))) return false;
  }
  return true;
}

TEST(Trainer, WritesMetricsAndCheckpoints) {
  rpn::testing::TempDir dir;
  auto report = train_model(options(dir / "run", 3), inputs());
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_EQ(report->epochs_done, 3);
  EXPECT_GT(report->steps, 0);
  for (const char* f : {"epoch_1.pt", "epoch_2.pt", "epoch_3.pt", "best.pt", "metrics.jsonl"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "run" / f)) << f;
  }
  std::ifstream in(dir / "run" / "metrics.jsonl");
  std::string line;
  int lines = 0;
  double first_loss = 0, last_loss = 0;
  while (std::getline(in, line)) {
    auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["epoch"].get<int>(), lines + 1);
    for (const char* k : {"loss/preimage", "loss/reachable", "loss/satisfied", "loss/dependency",
                          "acc/preimage", "acc/preimage_null", "acc/reachable", "pos/satisfied"}) {
      EXPECT_TRUE(j["val"].contains(k)) << k;
      EXPECT_TRUE(j["train"].contains(k)) << k;
    }
    EXPECT_TRUE(j["seconds"].contains("train_cpu"));
    if (lines == 0) first_loss = j["train"]["loss"].get<double>();
    last_loss = j["train"]["loss"].get<double>();
    ++lines;
  }
  EXPECT_EQ(lines, 3);
  EXPECT_LT(last_loss, first_loss);
  auto best = models::load_checkpoint(dir / "run" / "best.pt", ModelKind::kRpn);
  ASSERT_TRUE(best.ok());
  EXPECT_EQ(best->meta.epoch, report->best_epoch);
  EXPECT_EQ(best->meta.data_sha256, "t");
}

TEST(Trainer, SameSeedSameWeightsForAnyWorkerCount) {
  rpn::testing::TempDir dir;
  auto o = options(dir / "a", 2);
  o.workers = 0;
  ASSERT_TRUE(train_model(o, inputs()).ok());
  o.out = dir / "b";
  o.workers = 2;
  ASSERT_TRUE(train_model(o, inputs()).ok());
  o.out = dir / "c";
  o.workers = 1;
  o.seed = 1;
  ASSERT_TRUE(train_model(o, inputs()).ok());
  const auto a = weights(dir / "a" / "epoch_2.pt");
  EXPECT_TRUE(same(a, weights(dir / "b" / "epoch_2.pt")));
  EXPECT_FALSE(same(a, weights(dir / "c" / "epoch_2.pt")));
}

TEST(Trainer, ResumeEqualsUninterrupted) {
  rpn::testing::TempDir dir;
  ASSERT_TRUE(train_model(options(dir / "full", 3), inputs()).ok());
  auto o = options(dir / "parts", 3);
  o.stop_after = 1;
  auto first = train_model(o, inputs());
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->epochs_done, 1);
  EXPECT_FALSE(std::filesystem::exists(dir / "parts" / "epoch_2.pt"));
  o.stop_after = 0;
  o.resume = true;
  auto rest = train_model(o, inputs());
  ASSERT_TRUE(rest.ok()) << rest.error().message;
  EXPECT_EQ(rest->epochs_done, 3);
  EXPECT_EQ(rest->epochs.size(), 3u);
  EXPECT_TRUE(same(weights(dir / "full" / "epoch_3.pt"), weights(dir / "parts" / "epoch_3.pt")));
  EXPECT_TRUE(same(weights(dir / "full" / "best.pt"), weights(dir / "parts" / "best.pt")));
  // Same metrics except timings.
  std::ifstream a(dir / "full" / "metrics.jsonl"), b(dir / "parts" / "metrics.jsonl");
  std::string la, lb;
  while (std::getline(a, la)) {
    ASSERT_TRUE(std::getline(b, lb));
    auto ja = nlohmann::json::parse(la), jb = nlohmann::json::parse(lb);
    EXPECT_EQ(ja["val"], jb["val"]);
    EXPECT_EQ(ja["train"], jb["train"]);
  }
}

TEST(Trainer, ProtectsRunDirectories) {
  rpn::testing::TempDir dir;
  ASSERT_TRUE(train_model(options(dir / "run", 1), inputs()).ok());
  auto again = train_model(options(dir / "run", 1), inputs());
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().message.find("--force"), std::string::npos) << again.error().message;
  auto o = options(dir / "run", 1);
  o.force = true;
  EXPECT_TRUE(train_model(o, inputs()).ok());
  o = options(dir / "run", 2);
  o.resume = true;
  o.lr = 2e-3;
  EXPECT_FALSE(train_model(o, inputs()).ok());  // other learning rate
  o = options(dir / "empty", 2);
  o.resume = true;
  EXPECT_FALSE(train_model(o, inputs()).ok());  // nothing to resume
  o = options(dir / "x", 0);
  EXPECT_FALSE(train_model(o, inputs()).ok());  // bad option
  auto in = inputs();
  in.num_predicates = 4;
  EXPECT_FALSE(train_model(options(dir / "y", 1), in).ok());  // labels do not fit P
}

TEST(Trainer, EveryKindTrains) {
  rpn::testing::TempDir dir;
  for (ModelKind k : {ModelKind::kSsOnly, ModelKind::kRpOnly, ModelKind::kE2e}) {
    auto o = options(dir / std::string(models::model_kind_name(k)), 1);
    o.kind = k;
    auto r = train_model(o, inputs());
    ASSERT_TRUE(r.ok()) << r.error().message;
    const auto& val = r->epochs.back().json["val"];
    if (k == ModelKind::kRpOnly) EXPECT_TRUE(val.contains("loss/focus"));
    if (k != ModelKind::kRpOnly) EXPECT_TRUE(val.contains("loss/subgoal"));
    EXPECT_TRUE(models::load_checkpoint(o.out / "best.pt", k).ok());
  }
}

// The reference's preimage loss form: logits and classes multiplied by the sample mask and
// the CE averaged over all cells, so a masked-out sample adds ln 3 per cell and no gradient; ours
// averages over the masked-in samples only.
TEST(Losses, ReferencePreimageFormCountsMaskedSamplesAsLn3) {
  torch::manual_seed(3);
  models::Outputs out;
  out.preimage = torch::randn({2, 4, 5, 3}).requires_grad_(true);  // (B x E x P x 3)
  models::Batch batch;
  batch.preimage_classes = torch::randint(0, 3, {2, 4, 5}, torch::kInt64);
  batch.preimage_mask = torch::tensor({1.0f, 0.0f});
  const auto masked = compute_losses(out, batch, PreimageLoss::kMasked).terms[0].loss;
  const auto ref = compute_losses(out, batch, PreimageLoss::kReference).terms[0].loss;
  const double ln3 = std::log(3.0);
  EXPECT_NEAR(ref.item<double>(), (masked.item<double>() + ln3) / 2, 1e-5);
  ref.backward();
  const auto grad = out.preimage.grad();
  EXPECT_EQ(grad.select(0, 1).abs().sum().item<double>(), 0.0);  // the masked sample
  EXPECT_GT(grad.select(0, 0).abs().sum().item<double>(), 0.0);
}

// Both switches are recorded in the checkpoint's train config only when set, and a resume
// refuses another form (the defaults' checkpoints are unchanged: no new keys).
TEST(Trainer, AblationSwitchesAreRecordedAndChecked) {
  rpn::testing::TempDir dir;
  auto o = options(dir / "ref", 2);
  o.preimage_loss = PreimageLoss::kReference;
  o.dummy_dependency_rows = true;
  o.stop_after = 1;
  ASSERT_TRUE(train_model(o, inputs()).ok());
  auto m = models::load_checkpoint(o.out / "epoch_1.pt");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->meta.train["preimage_loss"], "reference");
  EXPECT_EQ(m->meta.train["dummy_dependency_rows"], true);
  auto d = options(dir / "def", 1);
  ASSERT_TRUE(train_model(d, inputs()).ok());
  auto dm = models::load_checkpoint(d.out / "best.pt");
  ASSERT_TRUE(dm.ok());
  EXPECT_FALSE(dm->meta.train.contains("preimage_loss"));
  EXPECT_FALSE(dm->meta.train.contains("dummy_dependency_rows"));
  o.stop_after = 0;
  o.resume = true;
  o.preimage_loss = PreimageLoss::kMasked;
  auto r = train_model(o, inputs());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("another loss form"), std::string::npos);
}

// T-13: after the freeze epoch the image encoder keeps its weights while the heads train on; the
// run equals one extended with the freeze later (the freeze had not taken effect), a resume that
// would change a freeze already in effect is refused, and a raw-row model has nothing to freeze.
TEST(Trainer, FreezeEncoderAfterKeepsTheEncoderAndResumesExactly) {
  rpn::testing::TempDir dir;
  const TrainInputs in = inputs(/*images=*/true);
  auto o = options(dir / "frozen", 3);
  o.batch_size = 8;
  o.freeze_encoder_after = 1;
  ASSERT_TRUE(train_model(o, in).ok());
  auto e1 = weights(o.out / "epoch_1.pt"), e3 = weights(o.out / "epoch_3.pt");
  int encoder = 0, heads_moved = 0;
  for (const auto& [k, v] : e1) {
    if (k.rfind("encoder.", 0) == 0) {
      ++encoder;
      EXPECT_TRUE(v.equal(e3.at(k))) << k;
    } else if (!v.equal(e3.at(k))) {
      ++heads_moved;
    }
  }
  EXPECT_EQ(encoder, 8);  // 3 convolutions + the linear layer, weight and bias each
  EXPECT_GT(heads_moved, 0);
  auto m = models::load_checkpoint(o.out / "epoch_3.pt");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->meta.train["freeze_encoder_after"], 1);

  // One epoch without a freeze, then resumed with it: the same weights.
  auto p = options(dir / "later", 1);
  p.batch_size = 8;
  ASSERT_TRUE(train_model(p, in).ok());
  p.epochs = 3;
  p.resume = true;
  p.freeze_encoder_after = 1;
  ASSERT_TRUE(train_model(p, in).ok());
  EXPECT_TRUE(same(e3, weights(p.out / "epoch_3.pt")));

  // TF-6: the frozen epochs read a table of the frozen encoder's embeddings; running the
  // encoder on every batch instead gives the same weights up to float summation order.
  auto q = options(dir / "no-table", 3);
  q.batch_size = 8;
  q.freeze_encoder_after = 1;
  q.frozen_feature_table = false;
  ASSERT_TRUE(train_model(q, in).ok());
  const auto eq = weights(q.out / "epoch_3.pt");
  for (const auto& [k, v] : e3) {
    const double scale = std::max(v.abs().max().item<double>(), 1e-3);
    EXPECT_LE((v - eq.at(k)).abs().max().item<double>(), 1e-4 * scale) << k;
  }

  // Epoch 2 of `frozen` was trained frozen: resuming it unfrozen is refused.
  o.epochs = 4;
  o.resume = true;
  o.freeze_encoder_after = 0;
  auto r = train_model(o, in);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("froze its encoder after epoch 1"), std::string::npos)
      << r.error().message;

  auto g = options(dir / "grid", 2);
  g.freeze_encoder_after = 1;
  auto gr = train_model(g, inputs());
  ASSERT_FALSE(gr.ok());
  EXPECT_NE(gr.error().message.find("no image encoder to freeze"), std::string::npos);
}

// resume_from rewinds a run: changing --frozen-lr after frozen epochs were trained, resumed from
// the last joint epoch, gives the weights, metrics and best.pt of a run trained so from the
// start; the later checkpoints are gone, and a bad epoch is refused.
TEST(Trainer, ResumeFromRewindsToAnEarlierEpoch) {
  rpn::testing::TempDir dir;
  const TrainInputs in = inputs(/*images=*/true);
  auto fresh = options(dir / "fresh", 3);
  fresh.batch_size = 8;
  fresh.freeze_encoder_after = 1;
  fresh.frozen_lr = 1e-4;
  ASSERT_TRUE(train_model(fresh, in).ok());

  auto o = options(dir / "rewound", 4);
  o.batch_size = 8;
  o.freeze_encoder_after = 1;  // frozen epochs 2-4 at --lr
  ASSERT_TRUE(train_model(o, in).ok());
  o.epochs = 3;
  o.frozen_lr = 1e-4;
  o.resume = true;
  auto refused = train_model(o, in);  // from epoch 4: its frozen epochs used another rate
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("--frozen-lr"), std::string::npos);
  o.resume_from = 7;
  auto missing = train_model(o, in);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message.rfind("--resume-from 7: no epoch_7.pt in", 0), 0u)
      << missing.error().message;
  o.resume_from = 1;
  auto r = train_model(o, in);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->epochs_done, 3);
  EXPECT_TRUE(same(weights(fresh.out / "epoch_3.pt"), weights(o.out / "epoch_3.pt")));
  EXPECT_TRUE(same(weights(fresh.out / "best.pt"), weights(o.out / "best.pt")));
  EXPECT_FALSE(std::filesystem::exists(o.out / "epoch_4.pt"));
  auto a = models::load_checkpoint(fresh.out / "best.pt"), b = models::load_checkpoint(o.out / "best.pt");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->meta.epoch, b->meta.epoch);
  std::ifstream metrics(o.out / "metrics.jsonl");
  int lines = 0;
  for (std::string line; std::getline(metrics, line);) lines += !line.empty();
  EXPECT_EQ(lines, 3);

  auto bad = options(dir / "bad", 2);
  bad.resume_from = 1;
  ASSERT_FALSE(bad.validate().ok());
  EXPECT_EQ(bad.validate().error().message, "--resume-from: needs --resume");
}

}  // namespace
}  // namespace rpn::train
