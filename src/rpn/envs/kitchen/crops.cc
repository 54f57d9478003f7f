#include "rpn/envs/kitchen/crops.h"

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstring>

#include "rpn/base/check.h"

namespace rpn::envs::kitchen {

std::vector<Box> boxes_from_ids(std::span<const int32_t> ids, int width, int height,
                                int num_bodies) {
  RPN_CHECK(ids.size() == static_cast<size_t>(width) * height, "id image size {} != {} x {}",
            ids.size(), width, height);
  std::vector<Box> boxes(static_cast<size_t>(num_bodies), Box{height, width, -1, -1});
  // Scan each row as runs of equal ids; a run [c0, c1] of body id extends its box once.
  auto extend = [&](int32_t id, int r, int c0, int c1) {
    if (id < 0 || id >= num_bodies) return;
    Box& b = boxes[static_cast<size_t>(id)];
    b[0] = std::min(b[0], r);
    b[1] = std::min(b[1], c0);
    b[2] = std::max(b[2], r);
    b[3] = std::max(b[3], c1);
  };
  for (int r = 0; r < height; ++r) {
    const int32_t* row = ids.data() + static_cast<size_t>(r) * width;
    int start = 0;
    int c = 1;
    while (c < width) {
      // Skip four equal ids at a time (most of a row is long runs).
      const int32_t id = row[start];
      while (c + 4 <= width && row[c] == id && row[c + 1] == id && row[c + 2] == id &&
             row[c + 3] == id) {
        c += 4;
      }
      for (; c < width && row[c] == id; ++c) {
      }
      if (c < width) {
        extend(id, r, start, c - 1);
        start = c;
        ++c;
      }
    }
    extend(row[start], r, start, width - 1);
  }
  for (auto& b : boxes) {
    if (b[2] < 0) b = Box{0, 0, 0, 0};
  }
  return boxes;
}

namespace {

// Box-filter taps of an area resize from `in` to `out` samples: output i covers the input span
// [i * in / out, (i + 1) * in / out); tap weights are the covered fractions over the span length.
struct Taps {
  std::vector<int> first;      // (out) first input index
  std::vector<int> count;      // (out)
  std::vector<float> weights;  // (out x max_taps)
  int max_taps = 0;
};

Taps area_taps(int in, int out) {
  Taps t;
  const double scale = static_cast<double>(in) / out;
  t.max_taps = static_cast<int>(std::ceil(scale)) + 1;
  t.first.resize(static_cast<size_t>(out));
  t.count.resize(static_cast<size_t>(out));
  t.weights.assign(static_cast<size_t>(out) * t.max_taps, 0.0f);
  for (int i = 0; i < out; ++i) {
    const double lo = i * scale, hi = (i + 1) * scale;
    const int k0 = static_cast<int>(std::floor(lo));
    int n = 0;
    for (int k = k0; k < static_cast<int>(std::ceil(hi)) && n < t.max_taps; ++k) {
      const double cover = std::min(hi, k + 1.0) - std::max(lo, static_cast<double>(k));
      t.weights[static_cast<size_t>(i) * t.max_taps + n++] = static_cast<float>(cover / scale);
    }
    t.first[static_cast<size_t>(i)] = k0;
    t.count[static_cast<size_t>(i)] = n;
  }
  return t;
}

// Area resize of the window [x0, x0 + w) x [y0, y0 + h) of an (iw x ih x 3) image, pixels outside
// the image counting as black, to (ow x oh x 3), appended to `out`.
//
// Every output value is the same float sum as the plain definition (acc = 0; acc += w_j * p_j over
// the taps in order): taps past a span's end have weight 0 and pixels outside the image read a
// black pixel, and adding w * 0 = +0 leaves a non-negative sum unchanged. The loops only change
// which independent sums advance together (four outputs per row in the horizontal pass, a whole
// output row in the vertical one), so the bytes are identical and the CPU keeps several
// accumulation chains in flight.
//
// With a `cache` (the same body's window in the previous frame) and `changed` (per image row, the
// first and last column that differ from the previous frame; first > last when none), rows of
// the horizontal pass whose pixels did not change are kept from the cache, and a crop whose rows
// all stayed is the cached crop: the same bytes without the work.
void resize_window(const uint8_t* rgb, int iw, int ih, int x0, int y0, int w, int h, int ow, int oh,
                   std::vector<uint8_t>& out, CropWindowCache* cache = nullptr,
                   const std::vector<std::array<int, 2>>* changed = nullptr) {
  const bool same_window = cache != nullptr && changed != nullptr && cache->x0 == x0 &&
                           cache->y0 == y0 && cache->w == w && cache->h == h;
  auto row_changed = [&](int sy) {
    if (!same_window) return true;
    const auto& span = (*changed)[static_cast<size_t>(sy)];
    return span[0] <= span[1] && span[1] >= x0 && span[0] < x0 + w;
  };
  if (same_window) {
    bool any = false;
    for (int y = 0; y < h && !any; ++y) {
      const int sy = y0 + y;
      any = sy >= 0 && sy < ih && row_changed(sy);
    }
    if (!any) {
      out.insert(out.end(), cache->crop.begin(), cache->crop.end());
      return;
    }
  }
  const Taps tx = area_taps(w, ow), ty = area_taps(h, oh);
  const int nt = tx.max_taps;
  // Byte offset of every horizontal tap inside a row, or -1 (black) outside the image.
  thread_local std::vector<int> offs;
  offs.assign(static_cast<size_t>(ow) * nt, -1);
  for (int x = 0; x < ow; ++x) {
    const int k0 = tx.first[static_cast<size_t>(x)], n = tx.count[static_cast<size_t>(x)];
    for (int j = 0; j < n; ++j) {
      const int sx = x0 + k0 + j;
      if (sx >= 0 && sx < iw) offs[static_cast<size_t>(x) * nt + j] = sx * 3;
    }
  }
  static const uint8_t kBlack[3] = {0, 0, 0};
  // Horizontal pass: (h x ow x 3) floats.
  thread_local std::vector<float> local_tmp;
  std::vector<float>& tmp = cache != nullptr ? cache->tmp : local_tmp;
  if (!same_window) tmp.assign(static_cast<size_t>(h) * ow * 3, 0.0f);
  for (int y = 0; y < h; ++y) {
    const int sy = y0 + y;
    if (sy < 0 || sy >= ih) continue;  // a black row
    if (!row_changed(sy)) continue;    // the cached row
    const uint8_t* row = rgb + static_cast<size_t>(sy) * iw * 3;
    float* dst = &tmp[static_cast<size_t>(y) * ow * 3];
    auto px = [&](int o) { return o < 0 ? kBlack : row + o; };
    int x = 0;
    for (; x + 4 <= ow; x += 4) {
      float acc[4][3] = {};
      const float* wt = &tx.weights[static_cast<size_t>(x) * nt];
      const int* of = &offs[static_cast<size_t>(x) * nt];
      for (int j = 0; j < nt; ++j) {
        for (int q = 0; q < 4; ++q) {
          const float wq = wt[q * nt + j];
          const uint8_t* p = px(of[q * nt + j]);
          acc[q][0] += wq * p[0];
          acc[q][1] += wq * p[1];
          acc[q][2] += wq * p[2];
        }
      }
      for (int q = 0; q < 4; ++q) {
        for (size_t c = 0; c < 3; ++c) dst[static_cast<size_t>(x + q) * 3 + c] = acc[q][c];
      }
    }
    for (; x < ow; ++x) {
      float acc[3] = {0, 0, 0};
      const float* wt = &tx.weights[static_cast<size_t>(x) * nt];
      const int* of = &offs[static_cast<size_t>(x) * nt];
      for (int j = 0; j < nt; ++j) {
        const uint8_t* p = px(of[j]);
        acc[0] += wt[j] * p[0];
        acc[1] += wt[j] * p[1];
        acc[2] += wt[j] * p[2];
      }
      for (size_t c = 0; c < 3; ++c) dst[static_cast<size_t>(x) * 3 + c] = acc[c];
    }
  }
  // Vertical pass, rounding to nearest; a whole output row of sums advances tap by tap.
  const int rw = ow * 3;
  thread_local std::vector<float> acc;
  for (int y = 0; y < oh; ++y) {
    const int k0 = ty.first[static_cast<size_t>(y)], n = ty.count[static_cast<size_t>(y)];
    const float* wt = &ty.weights[static_cast<size_t>(y) * ty.max_taps];
    acc.assign(static_cast<size_t>(rw), 0.0f);
    for (int j = 0; j < n; ++j) {
      const float wj = wt[j];
      const float* src = &tmp[static_cast<size_t>(k0 + j) * rw];
      for (int x = 0; x < rw; ++x) acc[static_cast<size_t>(x)] += wj * src[x];
    }
    for (int x = 0; x < rw; ++x) {
      out.push_back(static_cast<uint8_t>(
          std::clamp(std::floor(acc[static_cast<size_t>(x)] + 0.5f), 0.0f, 255.0f)));
    }
  }
  if (cache != nullptr) {
    cache->x0 = x0;
    cache->y0 = y0;
    cache->w = w;
    cache->h = h;
    cache->crop.assign(out.end() - static_cast<std::ptrdiff_t>(rw) * oh, out.end());
  }
}

// The crop window of a non-empty box: (left, upper, w, h).
std::array<int, 4> crop_window(const Box& box) {
  // Square box around the centre, x1.1, edges rounded half to even (Python's round).
  const double rc = (box[0] + box[2]) / 2.0, cc = (box[1] + box[3]) / 2.0;
  const double s = std::max(box[2] - box[0], box[3] - box[1]) / 2.0 * kCropExpand;
  RPN_CHECK(std::fegetround() == FE_TONEAREST, "crop_box needs round-to-nearest-even");
  const int left = static_cast<int>(std::nearbyint(cc - s));
  const int upper = static_cast<int>(std::nearbyint(rc - s));
  const int right = static_cast<int>(std::nearbyint(cc + s));
  const int lower = static_cast<int>(std::nearbyint(rc + s));
  return {left, upper, std::max(1, right - left), std::max(1, lower - upper)};
}

}  // namespace

std::vector<uint8_t> resize_area(std::span<const uint8_t> rgb, int w, int h, int ow, int oh) {
  RPN_CHECK(rgb.size() == static_cast<size_t>(w) * h * 3 && w > 0 && h > 0,
            "resize_area: {} bytes for {} x {}", rgb.size(), w, h);
  std::vector<uint8_t> out;
  out.reserve(static_cast<size_t>(ow) * oh * 3);
  resize_window(rgb.data(), w, h, 0, 0, w, h, ow, oh, out);
  return out;
}

void crop_box(const Image& image, const Box& box, std::vector<uint8_t>& out) {
  const size_t crop_bytes = static_cast<size_t>(kCropSize) * kCropSize * 3;
  if (box == Box{0, 0, 0, 0}) {
    out.insert(out.end(), crop_bytes, 0);
    return;
  }
  // Cut out with black padding and area-average to 24 x 24.
  const auto [left, upper, w, h] = crop_window(box);
  resize_window(image.rgb.data(), image.width, image.height, left, upper, w, h, kCropSize,
                kCropSize, out);
}

std::vector<uint8_t> crop_all(const Image& image, std::span<const Box> boxes) {
  std::vector<uint8_t> out;
  out.reserve(boxes.size() * kCropSize * kCropSize * 3);
  for (const auto& b : boxes) crop_box(image, b, out);
  return out;
}

void Cropper::crop(const Image& image, std::span<const Box> boxes, std::vector<uint8_t>& out) {
  const size_t crop_bytes = static_cast<size_t>(kCropSize) * kCropSize * 3;
  out.clear();
  out.reserve(boxes.size() * crop_bytes);
  const bool have_prev = prev_.width == image.width && prev_.height == image.height;
  if (!have_prev) {
    cache_.assign(boxes.size(), CropWindowCache{});  // nothing to reuse
  } else {
    cache_.resize(boxes.size());
    // Per row, the span of columns that differ from the previous frame.
    changed_.assign(static_cast<size_t>(image.height), {image.width, -1});
    const size_t stride = static_cast<size_t>(image.width) * 3;
    for (int r = 0; r < image.height; ++r) {
      const uint8_t* a = image.rgb.data() + r * stride;
      const uint8_t* b = prev_.rgb.data() + r * stride;
      if (std::memcmp(a, b, stride) == 0) continue;
      int lo = 0, hi = image.width - 1;
      while (std::memcmp(a + lo * 3, b + lo * 3, 3) == 0) ++lo;
      while (std::memcmp(a + hi * 3, b + hi * 3, 3) == 0) --hi;
      changed_[static_cast<size_t>(r)] = {lo, hi};
    }
  }
  for (size_t i = 0; i < boxes.size(); ++i) {
    const Box& box = boxes[i];
    if (box == Box{0, 0, 0, 0}) {
      out.insert(out.end(), crop_bytes, 0);
      cache_[i] = CropWindowCache{};
      continue;
    }
    const auto [left, upper, w, h] = crop_window(box);
    resize_window(image.rgb.data(), image.width, image.height, left, upper, w, h, kCropSize,
                  kCropSize, out, &cache_[i], have_prev ? &changed_ : nullptr);
  }
  prev_.width = image.width;
  prev_.height = image.height;
  prev_.rgb.assign(image.rgb.begin(), image.rgb.end());
}

}  // namespace rpn::envs::kitchen
