#include "rpn/viz/gif_palette.h"

#include <algorithm>
#include <cstddef>
#include <utility>

namespace rpn::viz {
namespace {

uint32_t pack(const uint8_t* p) { return uint32_t{p[0]} << 16 | uint32_t{p[1]} << 8 | p[2]; }

}  // namespace

GifPalette::GifPalette(const std::vector<Image>& frames) {
  // Exact palette when at most 256 distinct colours occur.
  std::vector<uint32_t> seen;  // ascending
  uint32_t last = 0xFFFFFFFF;  // the previous pixel: runs are common
  exact_ = true;
  for (const Image& f : frames) {
    for (size_t i = 0; i < f.rgb.size() && exact_; i += 3) {
      const uint32_t c = pack(&f.rgb[i]);
      if (c == last) continue;
      last = c;
      auto it = std::lower_bound(seen.begin(), seen.end(), c);
      if (it != seen.end() && *it == c) continue;
      if (seen.size() == 256) {
        exact_ = false;
        break;
      }
      seen.insert(it, c);
    }
  }
  colours_.fill(0);
  if (exact_) {
    for (size_t i = 0; i < seen.size(); ++i) colours_[i] = seen[i];
    exact_colours_ = std::move(seen);
    return;
  }
  median_cut(frames);
}

uint8_t GifPalette::index(const uint8_t* p) const {
  if (exact_) {
    const uint32_t c = pack(p);
    auto it = std::lower_bound(exact_colours_.begin(), exact_colours_.end(), c);
    return static_cast<uint8_t>(it - exact_colours_.begin());
  }
  return lut_[static_cast<size_t>(bin_of(p))];
}

// Median cut over a 15-bit histogram of every frame (Heckbert): the box with the most pixels
// among those spanning more than one bin is split at the pixel median of its longest axis, until
// 256 boxes; each palette entry is the mean colour of its box's pixels. A pixel maps to the entry
// nearest to its bin's mean colour. Deterministic: ties go to the lowest box/entry.
void GifPalette::median_cut(const std::vector<Image>& frames) {
  std::vector<Bin> hist(kBins);
  for (const Image& f : frames) {
    for (size_t i = 0; i < f.rgb.size(); i += 3) {
      Bin& b = hist[static_cast<size_t>(bin_of(&f.rgb[i]))];
      ++b.count;
      for (int c = 0; c < 3; ++c) b.sum[c] += f.rgb[i + static_cast<size_t>(c)];
    }
  }
  std::vector<int> used;  // occupied bins
  for (int b = 0; b < kBins; ++b) {
    if (hist[static_cast<size_t>(b)].count > 0) used.push_back(b);
  }
  map_bins(hist, used, cut_boxes(hist, used));
}

GifPalette::Box GifPalette::make_box(const std::vector<Bin>& hist, std::vector<int> bins) const {
  Box box;
  int lo[3] = {99, 99, 99}, hi[3] = {-1, -1, -1};
  for (int b : bins) {
    box.pixels += hist[static_cast<size_t>(b)].count;
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], channel(b, c));
      hi[c] = std::max(hi[c], channel(b, c));
    }
  }
  for (int c = 0; c < 3; ++c) {
    if (hi[c] - lo[c] > box.span) {
      box.span = hi[c] - lo[c];
      box.axis = c;
    }
  }
  box.bins = std::move(bins);
  return box;
}

std::vector<GifPalette::Box> GifPalette::cut_boxes(const std::vector<Bin>& hist,
                                                   const std::vector<int>& used) const {
  std::vector<Box> boxes;
  boxes.push_back(make_box(hist, used));
  while (boxes.size() < 256) {
    int pick = -1;
    for (size_t i = 0; i < boxes.size(); ++i) {
      if (boxes[i].span > 0 && (pick < 0 || boxes[i].pixels > boxes[size_t(pick)].pixels)) {
        pick = static_cast<int>(i);
      }
    }
    if (pick < 0) break;  // every box is one bin
    Box& box = boxes[static_cast<size_t>(pick)];
    const int axis = box.axis;
    std::stable_sort(box.bins.begin(), box.bins.end(),
                     [&](int a, int b) { return channel(a, axis) < channel(b, axis); });
    // Cut after the bin where half the pixels are reached, moved to the nearest change of the
    // axis value (one exists: the span is > 0), forward first, so both halves are non-empty.
    const size_t n = box.bins.size();
    auto value = [&](size_t i) { return channel(box.bins[i], axis); };
    uint64_t acc = 0;
    size_t mid = 1;
    for (size_t i = 0; i + 1 < n; ++i) {
      acc += hist[static_cast<size_t>(box.bins[i])].count;
      mid = i + 1;
      if (2 * acc >= box.pixels) break;
    }
    size_t cut = mid;
    while (cut < n && value(cut) == value(cut - 1)) ++cut;
    if (cut == n) {
      cut = mid;
      while (value(cut) == value(cut - 1)) --cut;
    }
    std::vector<int> upper(box.bins.begin() + static_cast<std::ptrdiff_t>(cut), box.bins.end());
    box.bins.resize(cut);
    Box lower = make_box(hist, std::move(box.bins));
    boxes[static_cast<size_t>(pick)] = std::move(lower);
    boxes.push_back(make_box(hist, std::move(upper)));
  }
  return boxes;
}

// Entries are the boxes' mean colours; every occupied bin maps to the entry nearest its mean.
void GifPalette::map_bins(const std::vector<Bin>& hist, const std::vector<int>& used,
                          const std::vector<Box>& boxes) {
  std::vector<std::array<int, 3>> entries;
  for (size_t i = 0; i < boxes.size(); ++i) {
    uint64_t sum[3] = {0, 0, 0};
    for (int b : boxes[i].bins) {
      for (int c = 0; c < 3; ++c) sum[c] += hist[static_cast<size_t>(b)].sum[c];
    }
    std::array<int, 3> rgb{};
    for (int c = 0; c < 3; ++c) {
      rgb[static_cast<size_t>(c)] =
          static_cast<int>((sum[c] + boxes[i].pixels / 2) / boxes[i].pixels);
    }
    entries.push_back(rgb);
    colours_[i] = uint32_t(rgb[0]) << 16 | uint32_t(rgb[1]) << 8 | uint32_t(rgb[2]);
  }
  lut_.assign(kBins, 0);
  for (int b : used) {
    const Bin& h = hist[static_cast<size_t>(b)];
    int mean[3];
    for (int c = 0; c < 3; ++c) mean[c] = static_cast<int>((h.sum[c] + h.count / 2) / h.count);
    int best = 0;
    long best_d = -1;
    for (size_t e = 0; e < entries.size(); ++e) {
      long d = 0;
      for (int c = 0; c < 3; ++c) {
        const long x = mean[c] - entries[e][static_cast<size_t>(c)];
        d += x * x;
      }
      if (best_d < 0 || d < best_d) {
        best_d = d;
        best = static_cast<int>(e);
      }
    }
    lut_[static_cast<size_t>(b)] = static_cast<uint8_t>(best);
  }
}

}  // namespace rpn::viz
