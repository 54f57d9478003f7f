#include "rpn/viz/gif.h"

#include <fmt/format.h>
#include <gif_lib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <string_view>

#include "rpn/base/check.h"
#include "rpn/base/files.h"
#include "rpn/viz/gif_palette.h"
#include "rpn/viz/png.h"
#include "rpn/viz/read_decoded.h"

namespace rpn::viz {
namespace {

// giflib writes the container and the LZW data (docs/decisions.md V-11); the palette and the
// blocks' contents are ours (V-2).

std::string gif_error(int code) {
  const char* text = GifErrorString(code);
  return fmt::format("gif: {}", text != nullptr ? text : "unknown giflib error");
}

// ---- encoder ----

int append_output(GifFileType* gif, const GifByteType* data, int n) {
  static_cast<std::string*>(gif->UserData)
      ->append(reinterpret_cast<const char*>(data), static_cast<size_t>(n));
  return n;
}

struct EncoderClose {
  void operator()(GifFileType* gif) const { EGifCloseFile(gif, nullptr); }
};
using Encoder = std::unique_ptr<GifFileType, EncoderClose>;

struct MapFree {
  void operator()(ColorMapObject* map) const { GifFreeMapObject(map); }
};

std::array<GifByteType, 2> u16(int v) {
  return {static_cast<GifByteType>(v & 0xFF), static_cast<GifByteType>(v >> 8 & 0xFF)};
}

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

// Header, logical screen with the 256-entry global table and the Netscape looping block.
Status put_header(GifFileType* gif, int w, int h, const GifPalette& palette, int loop_count) {
  std::unique_ptr<ColorMapObject, MapFree> map(GifMakeMapObject(256, nullptr));
  if (!map) return Error{"gif: cannot allocate the colour table"};
  for (size_t i = 0; i < 256; ++i) {
    const uint32_t c = palette.colours()[i];
    map->Colors[i] =
        GifColorType{static_cast<GifByteType>(c >> 16), static_cast<GifByteType>(c >> 8 & 0xFF),
                     static_cast<GifByteType>(c & 0xFF)};
  }
  EGifSetGifVersion(gif, true);
  if (EGifPutScreenDesc(gif, w, h, 8, 0, map.get()) == GIF_ERROR)
    return Error{gif_error(gif->Error)};
  const auto loops = u16(loop_count);
  const GifByteType sub[3] = {1, loops[0], loops[1]};
  if (EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
      EGifPutExtensionBlock(gif, 11, "NETSCAPE2.0") == GIF_ERROR ||
      EGifPutExtensionBlock(gif, 3, sub) == GIF_ERROR ||
      EGifPutExtensionTrailer(gif) == GIF_ERROR) {
    return Error{gif_error(gif->Error)};
  }
  return ok_status();
}

// One frame: a graphic control extension (disposal none, no transparency, the delay) and a full
// frame image without a local table, not interlaced.
Status put_frame(GifFileType* gif, std::vector<GifPixelType>& indices, int delay_cs) {
  const auto delay = u16(delay_cs);
  const GifByteType control[4] = {0, delay[0], delay[1], 0};
  const int w = gif->SWidth, h = gif->SHeight;
  if (EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, 4, control) == GIF_ERROR ||
      EGifPutImageDesc(gif, 0, 0, w, h, false, nullptr) == GIF_ERROR ||
      EGifPutLine(gif, indices.data(), w * h) == GIF_ERROR) {
    return Error{gif_error(gif->Error)};
  }
  return ok_status();
}

}  // namespace

Result<std::string> encode_gif(const std::vector<Image>& frames, const GifOptions& options) {
  RPN_RETURN_IF_ERROR(check_frames(frames, options));
  const int w = frames[0].width;
  const int h = frames[0].height;
  const GifPalette palette(frames);

  std::string out;
  int error = 0;
  Encoder gif(EGifOpen(&out, append_output, &error));
  if (!gif) return Error{gif_error(error)};
  RPN_RETURN_IF_ERROR(put_header(gif.get(), w, h, palette, options.loop_count));
  std::vector<GifPixelType> indices(static_cast<size_t>(w) * h);
  for (const Image& frame : frames) {
    for (size_t i = 0; i < indices.size(); ++i) indices[i] = palette.index(&frame.rgb[i * 3]);
    RPN_RETURN_IF_ERROR(put_frame(gif.get(), indices, options.delay_cs));
  }
  // Closing writes the trailer.
  if (EGifCloseFile(gif.release(), &error) == GIF_ERROR) return Error{gif_error(error)};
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

// ---- decoder ----

namespace {

struct Source {
  std::string_view bytes;
  size_t pos = 0;
};

int read_input(GifFileType* gif, GifByteType* data, int n) {
  auto* src = static_cast<Source*>(gif->UserData);
  const size_t take = std::min(static_cast<size_t>(n), src->bytes.size() - src->pos);
  std::copy_n(src->bytes.data() + src->pos, take, data);
  src->pos += take;
  return static_cast<int>(take);
}

struct DecoderClose {
  void operator()(GifFileType* gif) const { DGifCloseFile(gif, nullptr); }
};
using Decoder = std::unique_ptr<GifFileType, DecoderClose>;

// The state carried from an extension to the next image.
struct PendingControl {
  int delay = 0;
  int transparent = -1;
};

// Reads one extension: graphic control and Netscape looping are interpreted, others skipped.
Status read_extension(GifFileType* gif, GifAnimation& anim, PendingControl& control) {
  int code = 0;
  GifByteType* block = nullptr;
  if (DGifGetExtension(gif, &code, &block) == GIF_ERROR) return Error{gif_error(gif->Error)};
  bool netscape = false;
  for (int i = 0; block != nullptr; ++i) {
    const int n = block[0];
    const GifByteType* b = block + 1;
    if (code == GRAPHICS_EXT_FUNC_CODE && i == 0) {
      if (n < 4) return Error{"gif: short graphic control extension"};
      control.delay = b[1] | b[2] << 8;
      control.transparent = (b[0] & 1) ? b[3] : -1;
    } else if (code == APPLICATION_EXT_FUNC_CODE && i == 0) {
      netscape = n == 11 && std::string_view(reinterpret_cast<const char*>(b), 11) == "NETSCAPE2.0";
    } else if (netscape && i == 1 && n >= 3 && b[0] == 1) {
      anim.loop_count = b[1] | b[2] << 8;
    }
    if (DGifGetExtensionNext(gif, &block) == GIF_ERROR) return Error{gif_error(gif->Error)};
  }
  return ok_status();
}

// Reads one image and composites it onto the canvas (de-interlaced when flagged).
Status read_image(GifFileType* gif, const PendingControl& control, Image& canvas) {
  if (DGifGetImageDesc(gif) == GIF_ERROR) return Error{gif_error(gif->Error)};
  const GifImageDesc& d = gif->Image;
  const int w = d.Width, h = d.Height, left = d.Left, top = d.Top;
  if (w <= 0 || h <= 0 || left < 0 || top < 0 || left + w > canvas.width ||
      top + h > canvas.height) {
    return Error{fmt::format("gif: frame {} x {} at ({}, {}) outside the {} x {} screen", w, h,
                             left, top, canvas.width, canvas.height)};
  }
  const ColorMapObject* table = d.ColorMap != nullptr ? d.ColorMap : gif->SColorMap;
  if (table == nullptr) return Error{"gif: image without a colour table"};
  std::vector<int> rows;  // in storage order
  if (d.Interlace) {
    for (int pass = 0; pass < 4; ++pass) {
      static constexpr int kStart[4] = {0, 4, 2, 1};
      static constexpr int kStep[4] = {8, 8, 4, 2};
      for (int y = kStart[pass]; y < h; y += kStep[pass]) rows.push_back(y);
    }
  } else {
    for (int y = 0; y < h; ++y) rows.push_back(y);
  }
  std::vector<GifPixelType> line(static_cast<size_t>(w));
  for (int y : rows) {
    if (DGifGetLine(gif, line.data(), w) == GIF_ERROR) return Error{gif_error(gif->Error)};
    for (int x = 0; x < w; ++x) {
      const int idx = line[static_cast<size_t>(x)];
      if (idx == control.transparent) continue;
      if (idx >= table->ColorCount) {
        return Error{fmt::format("gif: colour index {} outside the table", idx)};
      }
      uint8_t* px = canvas.at(left + x, top + y);
      px[0] = table->Colors[idx].Red;
      px[1] = table->Colors[idx].Green;
      px[2] = table->Colors[idx].Blue;
    }
  }
  return ok_status();
}

}  // namespace

Result<GifAnimation> decode_gif(std::string_view bytes) {
  // giflib checks only the "GIF" prefix.
  const std::string_view sig = bytes.substr(0, 6);
  if (bytes.size() >= 6 && sig != "GIF87a" && sig != "GIF89a") {
    return Error{"gif: not a GIF file (bad signature)"};
  }
  Source src{bytes};
  int error = 0;
  Decoder gif(DGifOpen(&src, read_input, &error));
  if (!gif) return Error{gif_error(error)};
  GifAnimation anim;
  anim.width = gif->SWidth;
  anim.height = gif->SHeight;
  if (anim.width <= 0 || anim.height <= 0 ||
      static_cast<long long>(anim.width) * anim.height > kMaxPixels) {
    return Error{fmt::format("gif: {} x {} screen is empty or too large", anim.width, anim.height)};
  }
  Image canvas(anim.width, anim.height);
  PendingControl control;
  while (true) {
    GifRecordType type = UNDEFINED_RECORD_TYPE;
    if (DGifGetRecordType(gif.get(), &type) == GIF_ERROR) return Error{gif_error(gif->Error)};
    if (type == TERMINATE_RECORD_TYPE) break;
    if (type == EXTENSION_RECORD_TYPE) {
      RPN_RETURN_IF_ERROR(read_extension(gif.get(), anim, control));
    } else if (type == IMAGE_DESC_RECORD_TYPE) {
      RPN_RETURN_IF_ERROR(read_image(gif.get(), control, canvas));
      anim.frames.push_back(canvas);
      anim.delays_cs.push_back(control.delay);
      control = PendingControl{};
    } else {
      return Error{"gif: unknown block"};
    }
  }
  if (anim.frames.empty()) return Error{"gif: no frames"};
  return anim;
}

Result<GifAnimation> read_gif(const std::filesystem::path& path) {
  return read_decoded<GifAnimation>(path, "gif", decode_gif);
}

}  // namespace rpn::viz
