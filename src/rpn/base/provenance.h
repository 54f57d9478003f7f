#pragma once
// Provenance stamped into every result file: git revision, host, time, and the command line.

#include <string>

#include <nlohmann/json_fwd.hpp>

namespace rpn {

// The git revision the binary was configured from ("unknown" outside a checkout); a "-dirty"
// suffix is not tracked.
const char* git_revision();

// {"git_revision", "host", "time_utc", "command"}.
nlohmann::json provenance_json(const std::string& command_line);

}  // namespace rpn
