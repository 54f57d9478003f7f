#pragma once
// Command-line flags for the subcommands: "--name value", "--name=value", boolean "--name".
// Unknown flags, missing values and out-of-range numbers are errors that name the flag; the
// command maps them to exit code 2. Flags parse into the library's Options structs at the edge.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/base/result.h"

namespace rpn::cli {

class Flags;

class FlagParser {
 public:
  FlagParser(std::string command, std::string usage, std::string summary);

  // A flag taking a value; `default_value` empty means "no default" (get() is nullopt).
  FlagParser& value(std::string name, std::string help, std::string default_value = "");
  // A boolean switch.
  FlagParser& toggle(std::string name, std::string help);
  // Positional arguments accepted: between min and max.
  FlagParser& positional(int min, int max, std::string help);

  // "--help" anywhere returns a Flags with help_requested().
  Result<Flags> parse(const std::vector<std::string>& args) const;
  std::string help() const;
  const std::string& command() const { return command_; }

 private:
  struct Spec {
    std::string name, help, default_value;
    bool takes_value;
  };
  const Spec* find(std::string_view name) const;
  std::string command_, usage_, summary_, positional_help_;
  int min_positional_ = 0, max_positional_ = 0;
  std::vector<Spec> specs_;
};

class Flags {
 public:
  bool help_requested() const { return help_; }
  bool has(std::string_view name) const;  // given on the command line (or a toggle set)
  std::optional<std::string> get(std::string_view name) const;  // value or default
  // Errors when missing (no default) or malformed / out of [min, max].
  Result<std::string> require(std::string_view name) const;
  Result<int64_t> get_int(std::string_view name, int64_t min, int64_t max) const;
  Result<double> get_double(std::string_view name, double min, double max) const;
  // A seed: any whole number in [0, 2^64 - 1] (datasets record instance seeds over that range).
  Result<uint64_t> get_seed(std::string_view name) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  friend class FlagParser;
  std::string command_;
  bool help_ = false;
  std::vector<std::pair<std::string, std::string>> given_;     // name -> value ("" for toggles)
  std::vector<std::pair<std::string, std::string>> defaults_;  // name -> default
  std::vector<std::string> positional_;
};

}  // namespace rpn::cli
