#pragma once
// Internal to rpn_viz: read_png and read_gif, a file read and decoded by a decoder whose error
// messages start with "<kind>: "; errors name the file.

#include <fmt/format.h>

#include <filesystem>
#include <string>
#include <string_view>

#include "rpn/base/files.h"
#include "rpn/base/result.h"

namespace rpn::viz {

template <typename T, typename Decode>
Result<T> read_decoded(const std::filesystem::path& path, std::string_view kind, Decode decode) {
  Result<std::string> bytes = read_file(path);
  if (!bytes.ok()) return Error{fmt::format("{}: {}", kind, bytes.error().message)};
  Result<T> decoded = decode(*bytes);
  if (!decoded.ok()) {
    return Error{fmt::format("{}: '{}': {}", kind, path.string(),
                             decoded.error().message.substr(kind.size() + 2))};
  }
  return decoded;
}

}  // namespace rpn::viz
