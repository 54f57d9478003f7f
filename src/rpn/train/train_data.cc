#include "rpn/train/train_data.h"

#include <fmt/format.h>

#include "rpn/base/hash.h"

namespace rpn::train {

namespace {

struct Opened {
  std::shared_ptr<const data::StepStore> store;
  std::string sha256;
};

Result<Opened> open_one(const char* what, const std::filesystem::path& path,
                        const TrainDataOptions& options) {
  auto prefix = [&](const Error& e) { return Error{fmt::format("{}: {}", what, e.message)}; };
  // The header first: a bad file is reported before hashing it.
  auto info = data::read_dataset_info(path);
  if (!info.ok()) return prefix(info.error());
  auto sha = sha256_file(path);
  if (!sha.ok()) return prefix(sha.error());
  auto store = data::StepStore::open(path, options.store, *sha);
  if (!store.ok()) return prefix(store.error());
  return Opened{std::move(*store), std::move(*sha)};
}

}  // namespace

Result<TrainInputs> open_train_inputs(const std::filesystem::path& train,
                                      const std::filesystem::path& val,
                                      const TrainDataOptions& options) {
  RPN_RETURN_IF_ERROR(options.validate());
  auto tr = open_one("training data", train, options);
  if (!tr.ok()) return tr.error();
  auto va = open_one("validation data", val, options);
  if (!va.ok()) return va.error();
  const auto& ti = tr->store->info();
  const auto& vi = va->store->info();
  if (ti.domain != vi.domain || ti.num_objects != vi.num_objects ||
      ti.num_entities != vi.num_entities || ti.num_predicates != vi.num_predicates ||
      ti.observation_shape != vi.observation_shape) {
    return Error{fmt::format(
        "validation data: domain '{}' / sizes differ from the training data's (domain '{}')",
        vi.domain, ti.domain)};
  }
  // best.pt is picked on held-out demonstrations of the training task (T-6), never on another
  // task's: a validation file of another task is a mix-up, not a choice.
  if (ti.task != vi.task) {
    return Error{fmt::format(
        "validation data: task '{}' differs from the training data's task '{}' (validation must "
        "hold demonstrations of the training task)",
        vi.task, ti.task)};
  }
  if (tr->sha256 == va->sha256) {
    return Error{"validation data: the validation file is the training file"};
  }
  TrainInputs in;
  in.train = std::move(tr->store);
  in.val = std::move(va->store);
  in.domain = ti.domain;
  in.task = ti.task;
  in.num_objects = ti.num_objects;
  in.num_entities = ti.num_entities;
  in.num_predicates = ti.num_predicates;
  in.train_sha256 = std::move(tr->sha256);
  in.val_sha256 = std::move(va->sha256);
  return in;
}

}  // namespace rpn::train
