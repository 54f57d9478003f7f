#include "rpn/base/check.h"

namespace rpn {

void fail_check(const char* file, int line, const char* cond, const std::string& msg) {
  throw InvariantError(fmt::format("internal check failed at {}:{}: {} ({})", file, line, cond, msg));
}

}  // namespace rpn
