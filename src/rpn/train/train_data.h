#pragma once
// Training inputs from dataset files (`rpn train`, the reproduce pipeline): both files opened as
// streamed step stores (data/step_store.h: never the whole set in memory), checked to agree, and
// hashed for provenance.
//
//   auto in = open_train_inputs("train.h5", "val.h5", {});
//   if (!in.ok()) return in.error();           // "training data: <file>: ..." (one line)
//   auto report = train_model(options, *in);

#include <filesystem>

#include "rpn/base/result.h"
#include "rpn/data/step_store.h"
#include "rpn/train/trainer.h"

namespace rpn::train {

struct TrainDataOptions {
  data::StoreOptions store;  // cache directory, in-memory limit

  Status validate() const { return store.validate(); }
};

// Errors (one line, prefixed "training data: " / "validation data: "): a missing, bad or
// truncated file (the dataset reader's message), files of different domains or shapes, the same
// file twice.
Result<TrainInputs> open_train_inputs(const std::filesystem::path& train,
                                      const std::filesystem::path& val,
                                      const TrainDataOptions& options = {});

}  // namespace rpn::train
