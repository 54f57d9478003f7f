#include "rpn/viz/gif.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdint>

#include "rpn/base/check.h"
#include "rpn/base/files.h"
#include "rpn/viz/png.h"

namespace rpn::viz {
namespace {

constexpr int kMaxCodes = 4096;  // 12-bit LZW codes
constexpr int kMinCodeSize = 8;  // 256-entry palette

uint32_t pack(const uint8_t* p) { return uint32_t{p[0]} << 16 | uint32_t{p[1]} << 8 | p[2]; }

// The palette and a pixel -> index mapping (see gif.h).
class Palette {
 public:
  explicit Palette(const std::vector<Image>& frames) {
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

  uint8_t index(const uint8_t* p) const {
    if (exact_) {
      const uint32_t c = pack(p);
      auto it = std::lower_bound(exact_colours_.begin(), exact_colours_.end(), c);
      return static_cast<uint8_t>(it - exact_colours_.begin());
    }
    return lut_[bin_of(p)];
  }

  void append_table(std::string& out) const {
    for (uint32_t c : colours_) {
      out.push_back(static_cast<char>(c >> 16));
      out.push_back(static_cast<char>(c >> 8 & 0xFF));
      out.push_back(static_cast<char>(c & 0xFF));
    }
  }

 private:
  static constexpr int kBits = 5;  // histogram bins per channel: 32
  static constexpr int kBins = 1 << (3 * kBits);

  static int bin_of(const uint8_t* p) {
    return (p[0] >> (8 - kBits)) << (2 * kBits) | (p[1] >> (8 - kBits)) << kBits |
           (p[2] >> (8 - kBits));
  }

  struct Bin {
    uint64_t count = 0;
    uint64_t sum[3] = {0, 0, 0};  // of the full 8-bit values
  };

  // Median cut over a 15-bit histogram of every frame (Heckbert): the box with the most pixels
  // among those spanning more than one bin is split at the pixel median of its longest axis,
  // until 256 boxes; each palette entry is the mean colour of its box's pixels. A pixel maps to
  // the entry nearest to its bin's mean colour. Deterministic: ties go to the lowest box/entry.
  void median_cut(const std::vector<Image>& frames) {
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
    auto channel = [](int bin, int c) { return (bin >> (kBits * (2 - c))) & ((1 << kBits) - 1); };
    struct Box {
      std::vector<int> bins;
      uint64_t pixels = 0;
      int axis = 0, span = 0;  // the longest axis and its extent in bins
    };
    auto make_box = [&](std::vector<int> bins) {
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
    };
    std::vector<Box> boxes;
    boxes.push_back(make_box(used));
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
      std::stable_sort(box.bins.begin(), box.bins.end(), [&](int a, int b) {
        return channel(a, axis) < channel(b, axis);
      });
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
      Box lower = make_box(std::move(box.bins));
      boxes[static_cast<size_t>(pick)] = std::move(lower);
      boxes.push_back(make_box(std::move(upper)));
    }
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

  bool exact_ = true;
  std::vector<uint32_t> exact_colours_;  // ascending
  std::array<uint32_t, 256> colours_{};
  std::vector<uint8_t> lut_;  // histogram bin -> entry (median cut)
};

void put_u16(std::string& out, int v) {
  out.push_back(static_cast<char>(v & 0xFF));
  out.push_back(static_cast<char>(v >> 8 & 0xFF));
}

// LSB-first bit packing into data sub-blocks of at most 255 bytes.
class BitWriter {
 public:
  void put(int code, int width) {
    acc_ |= static_cast<uint64_t>(code) << bits_;
    bits_ += width;
    while (bits_ >= 8) {
      bytes_.push_back(static_cast<char>(acc_ & 0xFF));
      acc_ >>= 8;
      bits_ -= 8;
    }
  }
  void flush_into(std::string& out) {
    if (bits_ > 0) bytes_.push_back(static_cast<char>(acc_ & 0xFF));
    acc_ = 0;
    bits_ = 0;
    for (size_t i = 0; i < bytes_.size(); i += 255) {
      const size_t n = std::min<size_t>(255, bytes_.size() - i);
      out.push_back(static_cast<char>(n));
      out.append(bytes_, i, n);
    }
    out.push_back('\0');  // block terminator
    bytes_.clear();
  }

 private:
  uint64_t acc_ = 0;
  int bits_ = 0;
  std::string bytes_;
};

// LZW with 8-bit symbols: clear = 256, end = 257, codes up to 12 bits, a clear code when the
// table is full. The code width grows exactly when a decoder's table reaches 2^width entries
// (the decoder adds its entry one code later than the encoder).
class LzwEncoder {
 public:
  LzwEncoder() : child_(static_cast<size_t>(kMaxCodes) * 256, 0) {}

  void encode(const std::vector<uint8_t>& pixels, std::string& out) {
    RPN_CHECK(!pixels.empty(), "lzw: no pixels");
    const int clear = 1 << kMinCodeSize;
    const int end = clear + 1;
    BitWriter bits;
    int width = kMinCodeSize + 1;
    int next = end + 1;
    bits.put(clear, width);
    int current = pixels[0];
    for (size_t i = 1; i < pixels.size(); ++i) {
      const int p = pixels[i];
      const size_t slot = static_cast<size_t>(current) * 256 + static_cast<size_t>(p);
      if (child_[slot] != 0) {
        current = child_[slot];
        continue;
      }
      bits.put(current, width);
      child_[slot] = static_cast<uint16_t>(next);
      used_.push_back(slot);
      ++next;
      if (next - 1 == (1 << width) && width < 12) ++width;
      if (next == kMaxCodes) {
        bits.put(clear, width);
        reset();
        width = kMinCodeSize + 1;
        next = end + 1;
      }
      current = p;
    }
    bits.put(current, width);
    // The decoder adds an entry after the last code too.
    if (next == (1 << width) && width < 12) ++width;
    bits.put(end, width);
    reset();
    bits.flush_into(out);
  }

 private:
  void reset() {
    for (size_t s : used_) child_[s] = 0;
    used_.clear();
  }
  std::vector<uint16_t> child_;  // (codes x 256): code of (prefix code, symbol), 0 = none
  std::vector<size_t> used_;
};

Status check_frames(const std::vector<Image>& frames, const GifOptions& options) {
  if (frames.empty()) return Error{"gif: no frames"};
  if (options.delay_cs < 0 || options.delay_cs > 65535) {
    return Error{fmt::format("gif: delay {} cs outside 0..65535", options.delay_cs)};
  }
  if (options.loop_count < 0 || options.loop_count > 65535) {
    return Error{fmt::format("gif: loop count {} outside 0..65535", options.loop_count)};
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    Status s = validate_image(frames[i]);
    if (!s.ok()) return Error{fmt::format("gif: frame {}: {}", i, s.error().message)};
    if (frames[i].width != frames[0].width || frames[i].height != frames[0].height) {
      return Error{fmt::format("gif: frame {} is {} x {}, frame 0 is {} x {}", i, frames[i].width,
                               frames[i].height, frames[0].width, frames[0].height)};
    }
  }
  if (frames[0].width > 65535 || frames[0].height > 65535) {
    return Error{fmt::format("gif: {} x {} is over 65535 pixels on a side", frames[0].width,
                             frames[0].height)};
  }
  return ok_status();
}

}  // namespace

Result<std::string> encode_gif(const std::vector<Image>& frames, const GifOptions& options) {
  RPN_RETURN_IF_ERROR(check_frames(frames, options));
  const int w = frames[0].width;
  const int h = frames[0].height;
  const Palette palette(frames);

  // Header, logical screen descriptor with a 256-entry global colour table.
  std::string out = "GIF89a";
  put_u16(out, w);
  put_u16(out, h);
  out.push_back(static_cast<char>(0xF7));  // global table, 8-bit resolution, 2^(7+1) entries
  out.push_back('\0');                     // background colour index
  out.push_back('\0');                     // pixel aspect ratio: unspecified
  palette.append_table(out);

  // Netscape looping block.
  out += "\x21\xFF\x0B";
  out += "NETSCAPE2.0";
  out += "\x03\x01";
  put_u16(out, options.loop_count);
  out.push_back('\0');

  LzwEncoder lzw;
  std::vector<uint8_t> indices(static_cast<size_t>(w) * h);
  for (const Image& frame : frames) {
    // Graphic control extension: disposal none, no transparency, the delay.
    out += "\x21\xF9\x04";
    out.push_back('\0');
    put_u16(out, options.delay_cs);
    out.push_back('\0');  // transparent index (unused)
    out.push_back('\0');
    // Image descriptor: full frame, no local table, not interlaced.
    out.push_back(',');
    put_u16(out, 0);
    put_u16(out, 0);
    put_u16(out, w);
    put_u16(out, h);
    out.push_back('\0');
    // Pixels.
    for (size_t i = 0; i < indices.size(); ++i) indices[i] = palette.index(&frame.rgb[i * 3]);
    out.push_back(static_cast<char>(kMinCodeSize));
    lzw.encode(indices, out);
  }
  out.push_back(';');
  return out;
}

Status write_gif(const std::vector<Image>& frames, const GifOptions& options,
                 const std::filesystem::path& path) {
  Result<std::string> bytes = encode_gif(frames, options);
  if (!bytes.ok()) return Error{fmt::format("'{}': {}", path.string(), bytes.error().message)};
  return write_file_atomic(path, *bytes);
}

Status write_gif(const std::vector<Image>& frames, int delay_cs,
                 const std::filesystem::path& path) {
  return write_gif(frames, GifOptions{.delay_cs = delay_cs}, path);
}

Status GifWriter::add(const Image& frame) {
  Status s = validate_image(frame);
  if (!s.ok()) return Error{fmt::format("gif: frame {}: {}", frames_.size(), s.error().message)};
  if (!frames_.empty() && (frame.width != frames_[0].width || frame.height != frames_[0].height)) {
    return Error{fmt::format("gif: frame {} is {} x {}, frame 0 is {} x {}", frames_.size(),
                             frame.width, frame.height, frames_[0].width, frames_[0].height)};
  }
  frames_.push_back(frame);
  return ok_status();
}

Status GifWriter::write(const std::filesystem::path& path) const {
  return write_gif(frames_, options_, path);
}

// ---------------------------------------------------------------------------------------------
// Decoder.

namespace {

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  bool has(size_t n) const { return bytes_.size() - pos_ >= n; }
  size_t pos() const { return pos_; }
  // Precondition: has(1) / has(2) / has(n).
  int u8() { return static_cast<uint8_t>(bytes_[pos_++]); }
  int u16() {
    const int lo = u8();
    return lo | u8() << 8;
  }
  std::string_view take(size_t n) {
    std::string_view s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  std::string_view bytes_;
  size_t pos_ = 0;
};

Error truncated(const Reader& r, const char* what) {
  return Error{fmt::format("gif: truncated at byte {} ({})", r.pos(), what)};
}

// Concatenated data sub-blocks up to and including the terminator.
Result<std::string> read_sub_blocks(Reader& r) {
  std::string data;
  while (true) {
    if (!r.has(1)) return truncated(r, "sub-block size");
    const int n = r.u8();
    if (n == 0) return data;
    if (!r.has(static_cast<size_t>(n))) return truncated(r, "sub-block");
    data.append(r.take(static_cast<size_t>(n)));
  }
}

// LZW-decodes exactly `count` indices.
Result<std::vector<uint8_t>> lzw_decode(std::string_view data, int min_code_size, size_t count) {
  if (min_code_size < 2 || min_code_size > 8) {
    return Error{fmt::format("gif: LZW minimum code size {} outside 2..8", min_code_size)};
  }
  const int clear = 1 << min_code_size;
  const int end = clear + 1;
  std::vector<uint16_t> prefix(kMaxCodes, 0);
  std::vector<uint8_t> suffix(kMaxCodes, 0);
  std::vector<uint8_t> first(kMaxCodes, 0);  // first symbol of each string
  std::vector<uint16_t> length(kMaxCodes, 0);
  for (int c = 0; c < clear; ++c) {
    suffix[c] = static_cast<uint8_t>(c);
    first[c] = static_cast<uint8_t>(c);
    length[c] = 1;
  }
  std::vector<uint8_t> out;
  out.reserve(count);
  std::vector<uint8_t> scratch(kMaxCodes);

  int width = min_code_size + 1;
  int next = end + 1;
  int prev = -1;
  size_t bitpos = 0;
  const size_t total_bits = data.size() * 8;
  while (true) {
    if (bitpos + static_cast<size_t>(width) > total_bits) {
      return Error{"gif: LZW data ends without an end code"};
    }
    int code = 0;
    for (int b = 0; b < width; ++b, ++bitpos) {
      code |= ((static_cast<uint8_t>(data[bitpos >> 3]) >> (bitpos & 7)) & 1) << b;
    }
    if (code == clear) {
      width = min_code_size + 1;
      next = end + 1;
      prev = -1;
      continue;
    }
    if (code == end) break;
    if (prev < 0) {
      if (code >= clear) return Error{fmt::format("gif: LZW code {} after a clear", code)};
    } else if (code < next) {
      if (next < kMaxCodes) {
        prefix[next] = static_cast<uint16_t>(prev);
        suffix[next] = first[code];
        first[next] = first[prev];
        length[next] = static_cast<uint16_t>(length[prev] + 1);
        ++next;
      }
    } else if (code == next && next < kMaxCodes) {
      prefix[next] = static_cast<uint16_t>(prev);
      suffix[next] = first[prev];
      first[next] = first[prev];
      length[next] = static_cast<uint16_t>(length[prev] + 1);
      ++next;
    } else {
      return Error{fmt::format("gif: bad LZW code {} (next free {})", code, next)};
    }
    // Expand the string of `code` back to front.
    const int len = length[code];
    if (out.size() + static_cast<size_t>(len) > count) return Error{"gif: too many pixels"};
    int c = code;
    for (int i = len - 1; i >= 0; --i) {
      scratch[static_cast<size_t>(i)] = suffix[c];
      c = prefix[c];
    }
    out.insert(out.end(), scratch.begin(), scratch.begin() + len);
    prev = code;
    if (next == (1 << width) && width < 12) ++width;
  }
  if (out.size() != count) {
    return Error{fmt::format("gif: {} pixels decoded, {} expected", out.size(), count)};
  }
  return out;
}

}  // namespace

Result<GifAnimation> decode_gif(std::string_view bytes) {
  Reader r(bytes);
  if (!r.has(13)) return truncated(r, "header");
  const std::string_view sig = r.take(6);
  if (sig != "GIF89a" && sig != "GIF87a") return Error{"gif: not a GIF file (bad signature)"};
  GifAnimation anim;
  anim.width = r.u16();
  anim.height = r.u16();
  if (anim.width == 0 || anim.height == 0 ||
      static_cast<long long>(anim.width) * anim.height > kMaxPixels) {
    return Error{fmt::format("gif: {} x {} screen is empty or too large", anim.width, anim.height)};
  }
  const int flags = r.u8();
  r.u8();  // background index
  r.u8();  // aspect
  std::vector<uint8_t> global;
  if (flags & 0x80) {
    const size_t n = size_t{3} << ((flags & 7) + 1);
    if (!r.has(n)) return truncated(r, "global colour table");
    const std::string_view t = r.take(n);
    global.assign(t.begin(), t.end());
  }

  Image canvas(anim.width, anim.height);
  int delay = 0;
  int transparent = -1;
  while (true) {
    if (!r.has(1)) return truncated(r, "block introducer");
    const int intro = r.u8();
    if (intro == ';') break;
    if (intro == '!') {
      // Extensions: graphic control and Netscape looping are interpreted, others skipped.
      if (!r.has(1)) return truncated(r, "extension label");
      const int label = r.u8();
      Result<std::string> body = read_sub_blocks(r);
      if (!body.ok()) return body.error();
      const std::string& b = *body;
      if (label == 0xF9) {
        if (b.size() < 4) return Error{"gif: short graphic control extension"};
        delay = static_cast<uint8_t>(b[1]) | static_cast<uint8_t>(b[2]) << 8;
        transparent = (b[0] & 1) ? static_cast<uint8_t>(b[3]) : -1;
      } else if (label == 0xFF && b.size() >= 14 && b.compare(0, 11, "NETSCAPE2.0") == 0 &&
                 b[11] == 1) {
        anim.loop_count = static_cast<uint8_t>(b[12]) | static_cast<uint8_t>(b[13]) << 8;
      }
      continue;
    }
    if (intro != ',') return Error{fmt::format("gif: unknown block 0x{:02x}", intro)};

    // Image descriptor and optional local colour table.
    if (!r.has(9)) return truncated(r, "image descriptor");
    const int left = r.u16();
    const int top = r.u16();
    const int w = r.u16();
    const int h = r.u16();
    const int iflags = r.u8();
    if (w == 0 || h == 0 || left + w > anim.width || top + h > anim.height) {
      return Error{fmt::format("gif: frame {} x {} at ({}, {}) outside the {} x {} screen", w, h,
                               left, top, anim.width, anim.height)};
    }
    std::vector<uint8_t> local;
    if (iflags & 0x80) {
      const size_t n = size_t{3} << ((iflags & 7) + 1);
      if (!r.has(n)) return truncated(r, "local colour table");
      const std::string_view t = r.take(n);
      local.assign(t.begin(), t.end());
    }
    const std::vector<uint8_t>& table = local.empty() ? global : local;
    if (table.empty()) return Error{"gif: image without a colour table"};
    if (!r.has(1)) return truncated(r, "LZW code size");
    const int min_code_size = r.u8();
    Result<std::string> data = read_sub_blocks(r);
    if (!data.ok()) return data.error();
    Result<std::vector<uint8_t>> indices =
        lzw_decode(*data, min_code_size, static_cast<size_t>(w) * h);
    if (!indices.ok()) return indices.error();

    // Rows in storage order, de-interlaced when flagged.
    std::vector<int> rows;
    if (iflags & 0x40) {
      for (int pass = 0; pass < 4; ++pass) {
        static constexpr int kStart[4] = {0, 4, 2, 1};
        static constexpr int kStep[4] = {8, 8, 4, 2};
        for (int y = kStart[pass]; y < h; y += kStep[pass]) rows.push_back(y);
      }
    } else {
      for (int y = 0; y < h; ++y) rows.push_back(y);
    }
    for (int i = 0; i < h; ++i) {
      for (int x = 0; x < w; ++x) {
        const int idx = (*indices)[static_cast<size_t>(i) * w + x];
        if (idx == transparent) continue;
        if (static_cast<size_t>(idx) * 3 + 2 >= table.size()) {
          return Error{fmt::format("gif: colour index {} outside the table", idx)};
        }
        uint8_t* px = canvas.at(left + x, top + rows[static_cast<size_t>(i)]);
        px[0] = table[idx * 3];
        px[1] = table[idx * 3 + 1];
        px[2] = table[idx * 3 + 2];
      }
    }
    anim.frames.push_back(canvas);
    anim.delays_cs.push_back(delay);
    delay = 0;
    transparent = -1;
  }
  if (anim.frames.empty()) return Error{"gif: no frames"};
  return anim;
}

Result<GifAnimation> read_gif(const std::filesystem::path& path) {
  Result<std::string> bytes = read_file(path);
  if (!bytes.ok()) return Error{fmt::format("gif: {}", bytes.error().message)};
  Result<GifAnimation> anim = decode_gif(*bytes);
  if (!anim.ok()) {
    return Error{fmt::format("gif: '{}': {}", path.string(), anim.error().message.substr(5))};
  }
  return anim;
}

}  // namespace rpn::viz
