#pragma once
// Write failures (a full disk, an I/O error while writing an output) carry one marker phrase, so
// that the process edge maps them to one exit code whatever the command (docs/cli.md "Exit
// codes": 1) while their messages still name the file.

#include <string>
#include <string_view>

#include "rpn/base/result.h"

namespace rpn {

inline constexpr std::string_view kWriteFailure = "disk full or I/O error";

// "cannot write <what>: disk full or I/O error".
inline Error write_failure(std::string_view what) {
  return Error{"cannot write " + std::string(what) + ": " + std::string(kWriteFailure)};
}

// Whether `e` (possibly prefixed by callers) is a write failure.
inline bool is_write_failure(const Error& e) {
  return e.message.find(kWriteFailure) != std::string::npos;
}

}  // namespace rpn
