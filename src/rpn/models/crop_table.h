#pragma once
// The crop table of an image batch (docs/decisions.md TF-1): each distinct crop once plus the
// per-sample index, from a batch that carries the expanded `states`. The batch builder can fill
// the table directly from the recorded bytes; this conversion serves batches built without it
// (tests, benchmarks) and checks the encoder's exactness against the expanded path.
//
// Includes torch (via batch.h): include only from models/, train/ and planning/learned/.

#include "rpn/models/batch.h"

namespace rpn::models {

// A copy of `batch` (tensors shared) with `states` (B x N x 3 x 24 x 24) replaced by
// crops (U x 3 x 24 x 24) and crop_index (B x N) int64: crops equal in every byte share one
// row, rows in order of first use (sample-major). Precondition: states is a defined image batch.
Batch with_crop_table(const Batch& batch);

}  // namespace rpn::models
