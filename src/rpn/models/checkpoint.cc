#include "rpn/models/checkpoint.h"

#include <caffe2/serialize/inline_container.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/csrc/jit/serialization/pickler.h>
#include <torch/serialize.h>
#include <torch/torch.h>

#include "rpn/base/files.h"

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
  GenericDict root = string_dict();
  root.insert("format", std::string("rpn-checkpoint"));
  root.insert("version", static_cast<int64_t>(kCheckpointVersion));
  root.insert("metadata", meta.to_json().dump());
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
  if (!version || !version->isInt() || version->toInt() != kCheckpointVersion) {
    return fail(
        fmt::format("unsupported checkpoint version (this build reads {})", kCheckpointVersion));
  }

  // Metadata.
  const auto meta_value = get("metadata");
  if (!meta_value || !meta_value->isString()) return fail("no metadata");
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
  const auto sd_value = get("state_dict");
  if (!sd_value) return fail("no state_dict");
  auto sd = read_tensor_dict(*sd_value, "state_dict");
  if (!sd.ok()) return fail(sd.error().message);
  LoadedModel out;
  out.meta = *meta;
  out.net = PlannerNet(meta->model);
  {
    torch::NoGradGuard no_grad;
    size_t matched = 0;
    for (auto& p : out.net->named_parameters()) {
      auto it = sd->find(p.key());
      if (it == sd->end()) return fail(fmt::format("parameter '{}' is missing", p.key()));
      if (it->second.sizes() != p.value().sizes() || it->second.scalar_type() != torch::kFloat32) {
        return fail(fmt::format("parameter '{}' has shape {}, the model needs {}", p.key(),
                                shape_text(it->second.sizes()), shape_text(p.value().sizes())));
      }
      p.value().copy_(it->second);
      ++matched;
    }
    if (matched != sd->size()) {
      return fail(
          fmt::format("state_dict has {} parameters, the model has {}", sd->size(), matched));
    }
  }

  // Optimizer state (resume only).
  if (const auto opt = get("optimizer"); opt.has_value()) {
    if (!opt->isGenericDict()) return fail("optimizer state is not a dict");
    const GenericDict od = opt->toGenericDict();
    auto step = od.find(std::string("step"));
    auto m1 = od.find(std::string("exp_avg"));
    auto m2 = od.find(std::string("exp_avg_sq"));
    if (step == od.end() || !step->value().isInt() || m1 == od.end() || m2 == od.end()) {
      return fail("optimizer state is incomplete");
    }
    OptimizerState os;
    os.step = step->value().toInt();
    auto a = read_tensor_dict(m1->value(), "exp_avg");
    auto b = read_tensor_dict(m2->value(), "exp_avg_sq");
    if (!a.ok()) return fail(a.error().message);
    if (!b.ok()) return fail(b.error().message);
    os.exp_avg = std::move(*a);
    os.exp_avg_sq = std::move(*b);
    out.optimizer = std::move(os);
  }
  out.net->eval();
  return out;
}

}  // namespace rpn::models
