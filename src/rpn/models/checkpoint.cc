#include "rpn/models/checkpoint.h"

#include <caffe2/serialize/inline_container.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/csrc/jit/serialization/pickler.h>
#include <torch/serialize.h>
#include <torch/torch.h>

#include <cstdio>
#include <functional>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"

namespace rpn::models {

namespace {

using GenericDict = c10::Dict<c10::IValue, c10::IValue>;

GenericDict string_dict() { return GenericDict(c10::StringType::get(), c10::AnyType::get()); }

GenericDict tensor_dict(const std::map<std::string, torch::Tensor>& tensors) {
  GenericDict d(c10::StringType::get(), c10::AnyType::get());
  for (const auto& [name, t] : tensors) d.insert(name, t.detach().clone().contiguous());
  return d;
}

std::string shape_text(c10::IntArrayRef s) { return fmt::format("({})", fmt::join(s, " x ")); }

// name -> tensor from a pickled dict of tensors.
Result<std::map<std::string, torch::Tensor>> read_tensor_dict(const c10::IValue& v,
                                                              const std::string& what) {
  if (!v.isGenericDict()) return Error{fmt::format("'{}' is not a dict", what)};
  std::map<std::string, torch::Tensor> out;
  for (const auto& kv : v.toGenericDict()) {
    if (!kv.key().isString() || !kv.value().isTensor()) {
      return Error{fmt::format("'{}' holds a non-tensor entry", what)};
    }
    out[kv.key().toStringRef()] = kv.value().toTensor();
  }
  return out;
}

// The bytes of torch.save's zip layout (archive/data.pkl + archive/data/<i> + archive/version)
// holding `root` as plain pickle: dicts, strings, ints and tensors rebuilt by
// torch._utils._rebuild_tensor_v2 from torch.FloatStorage records, with no TorchScript type tags
// (torch.jit._pickle.restore_type_tag), so PyTorch's weights_only unpickler accepts the file
// (docs/decisions.md P-1). torch::pickle_load reads it like the older tagged files.
std::vector<char> save_plain_pickle(const c10::IValue& root) {
  std::vector<char> pickle;
  torch::jit::Pickler pickler(
      [&](const char* buf, size_t n) { pickle.insert(pickle.end(), buf, buf + n); },
      /*tensor_table=*/nullptr, /*type_renamer=*/nullptr, /*memoized_class_types=*/nullptr,
      /*get_tensor_id=*/nullptr, /*tag_aggregates=*/false);
  pickler.protocol();
  pickler.pushIValue(root);
  pickler.stop();

  std::vector<char> out;
  caffe2::serialize::PyTorchStreamWriter writer([&](const void* buf, size_t n) -> size_t {
    const char* c = static_cast<const char*>(buf);
    out.insert(out.end(), c, c + n);
    return n;
  });
  writer.writeRecord("data.pkl", pickle.data(), pickle.size());
  const auto& tensors = pickler.tensorData();
  for (size_t i = 0; i < tensors.size(); ++i) {
    const auto data = torch::jit::getWriteableTensorData(tensors[i]);
    writer.writeRecord("data/" + std::to_string(i), data.data(), data.sizeInBytes());
  }
  writer.writeEndOfFile();
  return out;
}

// The checksum of a checkpoint's content (docs/data-format.md "Checkpoints"): SHA-256 over a
// tag, the metadata string and every tensor (parameters, then Adam's step and moments when
// present), each tensor as name, rank, dims and its float32 little-endian bytes, every string and
// byte run prefixed by its length (u64 little-endian). rpn.torch computes the same bytes.
class ContentDigest {
 public:
  void u64(uint64_t v) { buf_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void bytes(const void* p, size_t n) {
    u64(n);
    buf_.append(static_cast<const char*>(p), n);
  }
  void str(std::string_view s) { bytes(s.data(), s.size()); }
  // Precondition: float32 tensors.
  void tensors(const std::map<std::string, torch::Tensor>& m) {
    u64(m.size());
    for (const auto& [name, t] : m) {
      const torch::Tensor c = t.contiguous();
      str(name);
      u64(static_cast<uint64_t>(c.dim()));
      for (int64_t d : c.sizes()) u64(static_cast<uint64_t>(d));
      bytes(c.data_ptr(), static_cast<size_t>(c.numel()) * sizeof(float));
    }
  }
  std::string hex() const {
    return "sha256:" + sha256_hex({reinterpret_cast<const uint8_t*>(buf_.data()), buf_.size()});
  }

 private:
  std::string buf_;
};

std::string content_checksum(const std::string& metadata,
                             const std::map<std::string, torch::Tensor>& params,
                             const OptimizerState* optimizer) {
  ContentDigest d;
  d.str("rpn-checkpoint/2");
  d.str(metadata);
  d.tensors(params);
  d.u64(optimizer != nullptr ? 1 : 0);
  if (optimizer != nullptr) {
    d.u64(static_cast<uint64_t>(optimizer->step));
    d.tensors(optimizer->exp_avg);
    d.tensors(optimizer->exp_avg_sq);
  }
  return d.hex();
}

// Named tensor maps ("parameter", "exp_avg", ...); a null map is skipped.
using NamedTensors = std::pair<const std::map<std::string, torch::Tensor>*, const char*>;

// "<group> '<name>'" of the first tensor for which `bad` holds.
std::optional<std::string> find_tensor(const std::vector<NamedTensors>& groups,
                                       const std::function<bool(const torch::Tensor&)>& bad) {
  for (const auto& [tensors, group] : groups) {
    if (tensors == nullptr) continue;
    for (const auto& [name, t] : *tensors) {
      if (bad(t)) return fmt::format("{} '{}'", group, name);
    }
  }
  return std::nullopt;
}

// The optimizer state of a checkpoint: {step, exp_avg, exp_avg_sq}.
Result<OptimizerState> read_optimizer_state(const c10::IValue& opt) {
  if (!opt.isGenericDict()) return Error{"optimizer state is not a dict"};
  const GenericDict od = opt.toGenericDict();
  auto step = od.find(std::string("step"));
  auto m1 = od.find(std::string("exp_avg"));
  auto m2 = od.find(std::string("exp_avg_sq"));
  if (step == od.end() || !step->value().isInt() || m1 == od.end() || m2 == od.end()) {
    return Error{"optimizer state is incomplete"};
  }
  OptimizerState os;
  os.step = step->value().toInt();
  if (os.step < 0) return Error{fmt::format("optimizer step {} is negative", os.step)};
  auto a = read_tensor_dict(m1->value(), "exp_avg");
  auto b = read_tensor_dict(m2->value(), "exp_avg_sq");
  if (!a.ok()) return a.error();
  if (!b.ok()) return b.error();
  os.exp_avg = std::move(*a);
  os.exp_avg_sq = std::move(*b);
  return os;
}

// Copies the state dict into the net's parameters: exactly the model's names and shapes.
Status copy_parameters(const std::map<std::string, torch::Tensor>& sd, PlannerNet& net) {
  torch::NoGradGuard no_grad;
  size_t matched = 0;
  for (auto& p : net->named_parameters()) {
    auto it = sd.find(p.key());
    if (it == sd.end()) return Error{fmt::format("parameter '{}' is missing", p.key())};
    if (it->second.sizes() != p.value().sizes() || it->second.scalar_type() != torch::kFloat32) {
      return Error{fmt::format("parameter '{}' has shape {}, the model needs {}", p.key(),
                               shape_text(it->second.sizes()), shape_text(p.value().sizes()))};
    }
    p.value().copy_(it->second);
    ++matched;
  }
  if (matched != sd.size()) {
    return Error{fmt::format("state_dict has {} parameters, the model has {}", sd.size(), matched)};
  }
  return ok_status();
}

}  // namespace

nlohmann::json CheckpointMeta::to_json() const {
  return {{"model", model.to_json()},
          {"train", train},
          {"data_sha256", data_sha256},
          {"val_sha256", val_sha256},
          {"git_revision", git_revision},
          {"epoch", epoch},
          {"extra", extra}};
}

Result<CheckpointMeta> CheckpointMeta::from_json(const nlohmann::json& j) {
  CheckpointMeta m;
  try {
    if (!j.is_object() || !j.contains("model")) return Error{"metadata has no model config"};
    auto model = ModelConfig::from_json(j.at("model"));
    if (!model.ok()) return model.error();
    m.model = *model;
    m.train = j.value("train", nlohmann::json::object());
    m.data_sha256 = j.value("data_sha256", "");
    m.val_sha256 = j.value("val_sha256", "");
    m.git_revision = j.value("git_revision", "");
    m.epoch = j.value("epoch", 0);
    m.extra = j.value("extra", nlohmann::json::object());
  } catch (const nlohmann::json::exception& e) {
    return Error{fmt::format("metadata has a wrong field type ({})", e.what())};
  }
  return m;
}

Status save_checkpoint(const std::filesystem::path& path, const CheckpointMeta& meta,
                       PlannerNet& net, const OptimizerState* optimizer) {
  std::map<std::string, torch::Tensor> params;
  for (const auto& p : net->named_parameters()) params[p.key()] = p.value();
  const std::string metadata = meta.to_json().dump();
  GenericDict root = string_dict();
  root.insert("format", std::string("rpn-checkpoint"));
  root.insert("version", static_cast<int64_t>(kCheckpointVersion));
  root.insert("metadata", metadata);
  root.insert("checksum", content_checksum(metadata, params, optimizer));
  root.insert("state_dict", tensor_dict(params));
  if (optimizer != nullptr) {
    GenericDict opt = string_dict();
    opt.insert("step", optimizer->step);
    opt.insert("exp_avg", tensor_dict(optimizer->exp_avg));
    opt.insert("exp_avg_sq", tensor_dict(optimizer->exp_avg_sq));
    root.insert("optimizer", opt);
  }
  const std::vector<char> bytes = save_plain_pickle(c10::IValue(root));
  return write_file_atomic(path, std::string_view(bytes.data(), bytes.size()));
}

Result<LoadedModel> load_checkpoint(const std::filesystem::path& path,
                                    std::optional<ModelKind> expect_kind) {
  auto fail = [&](const std::string& why) {
    return Error{fmt::format("checkpoint {}: {}", path.string(), why)};
  };
  auto text = read_file(path);
  if (!text.ok()) return fail(text.error().message);
  const std::vector<char> bytes(text->begin(), text->end());

  // The pickled dict.
  c10::IValue root_value;
  try {
    root_value = torch::pickle_load(bytes);
  } catch (const std::exception& e) {
    return fail("not a readable checkpoint (corrupt or truncated file)");
  }
  if (!root_value.isGenericDict()) return fail("not an rpn checkpoint (no top-level dict)");
  const GenericDict root = root_value.toGenericDict();
  auto get = [&](const char* key) -> std::optional<c10::IValue> {
    auto it = root.find(std::string(key));
    if (it == root.end()) return std::nullopt;
    return it->value();
  };
  const auto format = get("format");
  if (!format || !format->isString() || format->toStringRef() != "rpn-checkpoint") {
    return fail("not an rpn checkpoint (missing format tag)");
  }
  const auto version = get("version");
  if (!version || !version->isInt() || version->toInt() < kOldestCheckpointVersion ||
      version->toInt() > kCheckpointVersion) {
    return fail(fmt::format("unsupported checkpoint version (this build reads {} to {})",
                            kOldestCheckpointVersion, kCheckpointVersion));
  }

  // The content as read: metadata, parameters, optimizer state.
  const auto meta_value = get("metadata");
  if (!meta_value || !meta_value->isString()) return fail("no metadata");
  const auto sd_value = get("state_dict");
  if (!sd_value) return fail("no state_dict");
  auto sd = read_tensor_dict(*sd_value, "state_dict");
  if (!sd.ok()) return fail(sd.error().message);
  std::optional<OptimizerState> optimizer;
  if (const auto opt = get("optimizer"); opt.has_value()) {
    auto os = read_optimizer_state(*opt);
    if (!os.ok()) return fail(os.error().message);
    optimizer = std::move(*os);
  }
  const std::vector<NamedTensors> groups = {
      {&*sd, "parameter"},
      {optimizer ? &optimizer->exp_avg : nullptr, "exp_avg"},
      {optimizer ? &optimizer->exp_avg_sq : nullptr, "exp_avg_sq"}};
  if (auto name = find_tensor(
          groups, [](const torch::Tensor& t) { return t.scalar_type() != torch::kFloat32; })) {
    return fail(*name + " is not float32");
  }

  // The checksum over that content (version 2 on); version 1 files load with a warning
  // (docs/decisions.md RL-3).
  if (version->toInt() >= 2) {
    const auto stored = get("checksum");
    if (!stored || !stored->isString()) return fail("no checksum (corrupt file)");
    const std::string want =
        content_checksum(meta_value->toStringRef(), *sd, optimizer ? &*optimizer : nullptr);
    if (stored->toStringRef() != want) {
      return fail(
          "checksum mismatch: the file is corrupt (its content differs from what was "
          "written)");
    }
  } else {
    std::fprintf(stderr,
                 "rpn: warning: checkpoint %s is version 1 and has no checksum: corruption "
                 "cannot be detected (re-save it to add one)\n",
                 path.string().c_str());
  }
  // Finite values only (a checksum does not catch NaN written by a diverged run).
  if (auto name = find_tensor(
          groups, [](const torch::Tensor& t) { return !torch::isfinite(t).all().item<bool>(); })) {
    return fail(*name + " holds NaN or infinite values");
  }

  // Metadata.
  nlohmann::json meta_json;
  try {
    meta_json = nlohmann::json::parse(meta_value->toStringRef());
  } catch (const nlohmann::json::exception&) {
    return fail("metadata is not valid JSON");
  }
  auto meta = CheckpointMeta::from_json(meta_json);
  if (!meta.ok()) return fail(meta.error().message);
  if (expect_kind.has_value() && meta->model.kind != *expect_kind) {
    return fail(fmt::format("it is a '{}' model, expected '{}'", model_kind_name(meta->model.kind),
                            model_kind_name(*expect_kind)));
  }

  // Parameters: exactly the model's names and shapes.
  LoadedModel out;
  out.meta = *meta;
  out.net = make_planner_net(meta->model, std::nullopt);
  if (Status copied = copy_parameters(*sd, out.net); !copied.ok()) {
    return fail(copied.error().message);
  }

  out.optimizer = std::move(optimizer);  // resume only
  out.file_sha256 = sha256_hex(
      std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
  out.net->eval();
  return out;
}

}  // namespace rpn::models
