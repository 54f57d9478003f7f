#include "rpn/base/provenance.h"

#include <unistd.h>

#include <ctime>

#include <nlohmann/json.hpp>

#include "rpn_git_revision.h"  // generated at build time: RPN_GIT_REVISION

namespace rpn {

const char* git_revision() { return RPN_GIT_REVISION; }

nlohmann::json provenance_json(const std::string& command_line) {
  char host[256] = {0};
  gethostname(host, sizeof(host) - 1);
  std::time_t now = std::time(nullptr);
  char stamp[64];
  std::strftime(stamp, sizeof(stamp), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return {{"git_revision", git_revision()},
          {"host", host},
          {"time_utc", stamp},
          {"command", command_line}};
}

}  // namespace rpn
