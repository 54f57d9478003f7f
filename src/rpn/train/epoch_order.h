#pragma once
// The trainer's training order (docs/decisions.md D-13), shared by `rpn train` and
// `rpn bench train` so the benchmark times the batches a real run builds.

#include <cstdint>
#include <vector>

#include "rpn/train/trainer.h"

namespace rpn::models {
class SampleSet;  // rpn/models/batch.h (torch)
}  // namespace rpn::models

namespace rpn::train {

// The sampler `requested` means for the data: kAuto -> kRuns for images, else kIid.
Sampler resolve_sampler(Sampler requested, bool images);

// The training order of epoch `epoch` (1-based) over `set` for a resolved sampler (not kAuto):
// indices into the set, each sample once.
std::vector<int64_t> epoch_order(const models::SampleSet& set, Sampler sampler, uint64_t seed,
                                 int epoch);

}  // namespace rpn::train
