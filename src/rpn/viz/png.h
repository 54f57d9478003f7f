#pragma once
// PNG output and input for rpn::Image (8-bit RGB), through libpng's simplified API.
// Files are written atomically (base/files.h); the encoding is deterministic (no timestamps), so
// the same image always gives the same bytes.

#include <filesystem>
#include <string>
#include <string_view>

#include "rpn/base/image.h"
#include "rpn/base/result.h"

namespace rpn::viz {

// The PNG bytes of an image. Errors: an empty image or a pixel buffer of the wrong size.
Result<std::string> encode_png(const Image& image);
// Any PNG libpng reads (grey, palette, alpha, 16-bit) converted to 8-bit RGB; alpha is composited
// onto black. Errors name the problem ("not a PNG file", a truncated stream, an image over
// kMaxPixels).
Result<Image> decode_png(std::string_view bytes);

// encode_png + an atomic write to `path` (parent directories are created).
[[nodiscard]] Status write_png(const Image& image, const std::filesystem::path& path);
// read_file + decode_png; errors start with "png: '<path>': ".
Result<Image> read_png(const std::filesystem::path& path);

// The largest image read_png accepts, in pixels (a guard against corrupt headers).
inline constexpr long long kMaxPixels = 1ll << 26;

// Checks the shape invariants of an Image: width, height > 0 and rgb.size() == width*height*3.
[[nodiscard]] Status validate_image(const Image& image);

}  // namespace rpn::viz
