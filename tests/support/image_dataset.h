#pragma once
// A toy dataset with image observations (N x 4 x 4 x 3): the toy env's labels with crops that
// repeat from step to step as kitchen crops do (object o's crop changes every o + 1 steps), and
// object 0's crop equal in every episode (a byte-identical crop shared across episodes).

#include <cstdint>
#include <vector>

#include "rpn/data/dataset.h"
#include "rpn/envs/env.h"

namespace rpn::testing {

// The toy env's dataset attributes with the given per-step observation shape.
data::DatasetInfo toy_info_with_shape(const envs::Env& env, std::vector<int64_t> shape);
// ... with the image shape (ToyDoorsEnv::kObjects x 4 x 4 x 3).
data::DatasetInfo toy_image_info(const envs::Env& env);
// `episodes` demonstrations of ToyDoorsEnv(3) (demo seeds derived from `seed`) with image crops.
data::Dataset toy_image_dataset(int episodes, uint64_t seed = 11);

}  // namespace rpn::testing
