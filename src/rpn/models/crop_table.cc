#include "rpn/models/crop_table.h"

#include <cstring>
#include <unordered_map>
#include <vector>

#include "rpn/base/check.h"
#include "rpn/base/hash.h"

namespace rpn::models {

namespace {

// A 64-bit key of a crop's bytes, word by word (equal keys are confirmed with memcmp).
uint64_t crop_key(const float* crop, size_t bytes) {
  uint64_t h = kFnvOffset;
  for (size_t off = 0; off + 8 <= bytes; off += 8) {
    uint64_t w;
    std::memcpy(&w, reinterpret_cast<const char*>(crop) + off, 8);
    h = (h ^ w) * 0x9e3779b97f4a7c15ull;
    h ^= h >> 29;
  }
  return h;
}

}  // namespace

Batch with_crop_table(const Batch& batch) {
  const auto& s = batch.states;
  RPN_CHECK(s.defined() && s.dim() == 5 && s.size(2) == 3 && s.size(3) == 24 && s.size(4) == 24 &&
                s.scalar_type() == torch::kFloat32,
            "crop table: states must be (B x N x 3 x 24 x 24) float");
  const int64_t b = s.size(0), n = s.size(1), m = b * n;
  const auto states = s.contiguous();
  const float* data = states.data_ptr<float>();
  const size_t crop_floats = 3 * 24 * 24, crop_bytes = crop_floats * sizeof(float);

  auto index = torch::empty({b, n}, torch::kInt64);
  int64_t* idx = index.data_ptr<int64_t>();
  std::vector<int64_t> first;  // first use of each distinct crop, in order
  std::unordered_multimap<uint64_t, int64_t> by_hash;  // hash -> distinct crop id
  by_hash.reserve(static_cast<size_t>(m));
  for (int64_t i = 0; i < m; ++i) {
    const float* crop = data + static_cast<size_t>(i) * crop_floats;
    const uint64_t key = crop_key(crop, crop_bytes);
    int64_t id = -1;
    for (auto [it, end] = by_hash.equal_range(key); it != end; ++it) {
      const float* other = data + static_cast<size_t>(first[static_cast<size_t>(it->second)]) *
                                      crop_floats;
      if (std::memcmp(crop, other, crop_bytes) == 0) {
        id = it->second;
        break;
      }
    }
    if (id < 0) {
      id = static_cast<int64_t>(first.size());
      first.push_back(i);
      by_hash.emplace(key, id);
    }
    idx[i] = id;
  }
  Batch out = batch;
  out.states = torch::Tensor();
  const auto rows = torch::from_blob(first.data(), {static_cast<int64_t>(first.size())},
                                     torch::kInt64);
  out.crops = states.view({m, 3, 24, 24}).index_select(0, rows);  // (U x 3 x 24 x 24)
  out.crop_index = index;
  return out;
}

}  // namespace rpn::models
