#include "rpn/viz/png.h"

#include <fmt/format.h>
#include <png.h>

#include <cstring>

#include "rpn/base/files.h"
#include "rpn/viz/read_decoded.h"

namespace rpn::viz {

Status validate_image(const Image& image) {
  if (image.width <= 0 || image.height <= 0) {
    return Error{fmt::format("image: empty ({} x {})", image.width, image.height)};
  }
  const size_t expected = static_cast<size_t>(image.width) * image.height * 3;
  if (image.rgb.size() != expected) {
    return Error{fmt::format("image: {} x {} needs {} bytes of RGB, has {}", image.width,
                             image.height, expected, image.rgb.size())};
  }
  return ok_status();
}

Result<std::string> encode_png(const Image& image) {
  RPN_RETURN_IF_ERROR(validate_image(image));
  png_image info;
  std::memset(&info, 0, sizeof(info));
  info.version = PNG_IMAGE_VERSION;
  info.width = static_cast<png_uint_32>(image.width);
  info.height = static_cast<png_uint_32>(image.height);
  info.format = PNG_FORMAT_RGB;
  const auto stride = static_cast<png_int_32>(image.width * 3);

  // First the size, then the bytes.
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&info, nullptr, &size, 0, image.rgb.data(), stride, nullptr)) {
    return Error{fmt::format("png: cannot encode: {}", info.message)};
  }
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&info, out.data(), &size, 0, image.rgb.data(), stride, nullptr)) {
    return Error{fmt::format("png: cannot encode: {}", info.message)};
  }
  out.resize(size);
  return out;
}

Result<Image> decode_png(std::string_view bytes) {
  png_image info;
  std::memset(&info, 0, sizeof(info));
  info.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&info, bytes.data(), bytes.size())) {
    return Error{fmt::format("png: {}", info.message)};
  }
  // From here on the png_image must be freed on every early exit.
  const long long pixels = static_cast<long long>(info.width) * info.height;
  if (info.width == 0 || info.height == 0 || pixels > kMaxPixels) {
    const auto w = info.width;
    const auto h = info.height;
    png_image_free(&info);
    return Error{fmt::format("png: {} x {} image is empty or over {} pixels", w, h, kMaxPixels)};
  }
  info.format = PNG_FORMAT_RGB;
  Image image(static_cast<int>(info.width), static_cast<int>(info.height));
  if (PNG_IMAGE_SIZE(info) != image.rgb.size()) {
    png_image_free(&info);
    return Error{"png: unexpected buffer size"};
  }
  // finish_read frees the png_image on success and on failure.
  if (!png_image_finish_read(&info, nullptr, image.rgb.data(), 0, nullptr)) {
    return Error{fmt::format("png: {}", info.message)};
  }
  return image;
}

Status write_png(const Image& image, const std::filesystem::path& path) {
  Result<std::string> bytes = encode_png(image);
  if (!bytes.ok()) return Error{fmt::format("'{}': {}", path.string(), bytes.error().message)};
  return write_file_atomic(path, *bytes);
}

Result<Image> read_png(const std::filesystem::path& path) {
  return read_decoded<Image>(path, "png", decode_png);
}

}  // namespace rpn::viz
