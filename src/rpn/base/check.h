#pragma once
// Invariant checks. A failed check is a bug in this program (never bad user input), so it throws
// rpn::InvariantError, which the CLI maps to exit code 70 with the message.

#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace rpn {

class InvariantError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] void fail_check(const char* file, int line, const char* cond, const std::string& msg);

}  // namespace rpn

#define RPN_CHECK(cond, ...)                                                             \
  do {                                                                                   \
    if (!(cond)) ::rpn::fail_check(__FILE__, __LINE__, #cond, ::fmt::format(__VA_ARGS__)); \
  } while (0)
