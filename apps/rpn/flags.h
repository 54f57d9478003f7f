#pragma once
// Command-line flags for the subcommands: "--name value", "--name=value", boolean "--name".
// Unknown flags, missing values and out-of-range numbers are errors that name the flag; the
// command maps them to exit code 2. Flags parse into the library's Options structs at the edge.

#include <concepts>
#include <cstdint>
#include <filesystem>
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

// A comma-separated flag value as std::getline splits it: "a,,b," -> {"a", "", "b"} (a trailing
// comma adds no empty item; "" gives none).
std::vector<std::string> split_list(const std::string& text);

// Typed reads of flags into an options struct (docs/decisions.md CLI-1): each read parses and
// range-checks with the messages of require / get_int / get_double / get_seed, then assigns.
// After the first error the later reads are skipped, so the error reported is the first in
// reading order.
//
//   FlagReader r(*flags);
//   r.read("epochs", opts.epochs, 1, 100000).read_seed("seed", opts.seed).require("out", opts.out);
//   if (!r.ok()) return report_error("train", r.error());
class FlagReader {
 public:
  explicit FlagReader(const Flags& flags) : flags_(flags) {}

  template <std::integral T>
  FlagReader& read(std::string_view name, T& field, int64_t min, int64_t max) {
    if (auto v = step(flags_.get_int(name, min, max))) field = static_cast<T>(*v);
    return *this;
  }
  FlagReader& read(std::string_view name, double& field, double min, double max);
  FlagReader& read_seed(std::string_view name, uint64_t& field);
  // The flag's value, which must be non-empty.
  FlagReader& require(std::string_view name, std::string& field);
  FlagReader& require(std::string_view name, std::filesystem::path& field);

  bool ok() const { return !error_.has_value(); }
  const Error& error() const { return *error_; }

 private:
  // The value of `r`, or nullopt after keeping its error (or after an earlier one).
  template <typename T>
  std::optional<T> step(Result<T> r) {
    if (error_) return std::nullopt;
    if (!r.ok()) {
      error_ = r.error();
      return std::nullopt;
    }
    return std::move(r).value();
  }

  const Flags& flags_;
  std::optional<Error> error_;
};

}  // namespace rpn::cli
